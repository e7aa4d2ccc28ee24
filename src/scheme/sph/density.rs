//! Particle densities: by summation (seed eq. 2.6) or by the continuity equation (seed eq. 2.7).

use super::pair::Pair;
use crate::kernel::Kernel;
use crate::neighbors::{Domain, NeighborList};

/// ρ_i = Σ_j m W(|x_i − x_j|, h_i) over j ∈ {i} ∪ N(i) (seed eq. 2.6, equal masses m), the
/// self term first, then the neighbours in ascending index (a fixed order, so the result does
/// not depend on the thread count or on which vanishing terms the list holds).
///
/// The "gather" form with the particle's own h_i; with a fixed h it is exactly eq. 2.6.
#[inline]
pub fn summation_density<const D: usize, K: Kernel>(
    kernel: &K,
    domain: &Domain<D>,
    neighbors: &NeighborList<D>,
    positions: &[[f64; D]],
    mass: f64,
    h_i: f64,
    i: usize,
) -> f64 {
    let x_i = &positions[i];
    let reach = kernel.support() * h_i;
    let mut rho = mass * kernel.value::<D>(0.0, h_i);
    for &j in neighbors.neighbors_of(i) {
        let dx = domain.displacement(x_i, &positions[j as usize]);
        let r2 = crate::euler::dot(&dx, &dx);
        if r2 < reach * reach {
            rho += mass * kernel.value::<D>(r2.sqrt(), h_i);
        }
    }
    rho
}

/// The pair's contribution m (v_i − v_j)·∇W_ij to dρ_i/dt (seed eq. 2.7).
#[inline]
pub fn continuity_rate<const D: usize>(mass: f64, pair: &Pair<D>) -> f64 {
    mass * pair.dv_dot_grad
}

/// The pair's contribution ρ_i (m/ρ_j) (v_i − v_j)·∇W_ij to dρ_i/dt: eq. 2.7 with the
/// neighbour's volume m/ρ_j in place of its mass, i.e. dρ_i/dt = ρ_i Σ_j V_j v_ij·∇W_ij, ρ_i
/// times the SPH estimate of −∇·v (Monaghan 1992, sec. 2.3; Colagrossi & Landrini 2003,
/// eq. 11). At a density jump with equal masses the mass form weights the sparse side's
/// particles by m instead of by the volume they stand for, so it misjudges ∇·v there (on Sod
/// the density of the particles that start at the contact drifts 7 % below m/Δx); the volume
/// form does not.
#[inline]
pub fn continuity_rate_volume<const D: usize>(
    mass: f64,
    rho_i: f64,
    rho_j: f64,
    pair: &Pair<D>,
) -> f64 {
    rho_i * (mass / rho_j) * pair.dv_dot_grad
}
