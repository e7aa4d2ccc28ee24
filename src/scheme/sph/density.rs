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

/// The δ-SPH density diffusion of Molteni & Colagrossi (2009), the pair's contribution to
/// dρ_i/dt (density by continuity only):
///
/// ```text
///     D_i = −2 δ h c_ij Σ_j (ρ_j − ρ_i) (x_ij·∇W_ij) / (r_ij² + 0.01 h²) · m/ρ_j ,
/// ```
///
/// (x_ij·∇W_ij ≤ 0, so mass diffuses from dense to sparse particles). Weakly compressible
/// continuity densities accumulate high-frequency noise that the equation of state turns into
/// pressure noise of size c₀² δρ, which grows as Ma → 0; the term damps it on the acoustic time
/// scale (it scales with c), while it is O(h²) for a smooth field. `delta` ≈ 0.1 (Antuono et
/// al. 2010). The regularisation 0.01 h² is Morris's (`viscosity.rs`).
#[inline]
pub fn diffusion_rate<const D: usize>(
    delta: f64,
    sound_speed: f64,
    mass: f64,
    rho_i: f64,
    rho_j: f64,
    pair: &Pair<D>,
) -> f64 {
    let x_dot_grad = crate::euler::dot(&pair.dx, &pair.grad);
    -2.0 * delta * pair.h * sound_speed * (rho_j - rho_i) * x_dot_grad * mass
        / (rho_j * (pair.r2 + super::viscosity::MORRIS_REGULARISATION * pair.h * pair.h))
}
