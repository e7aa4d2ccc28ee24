//! Physical viscosity (the `viscosity` effect) in the form of Morris, Fox & Zhu (1997, eq. 8):
//!
//! ```text
//!     dv_i/dt += Σ_j m_j (μ_i + μ_j) / (ρ_i ρ_j) · (x_ij·∇W_ij) / (r_ij² + 0.01 h²) · v_ij ,
//! ```
//!
//! with dynamic viscosity μ = ρν for the kinematic ν of the scene. The bracket is a
//! second-difference approximation of ∇·(μ∇v) that avoids second kernel derivatives. The
//! matching heating, du_i/dt += −½ Σ_j m_j K_ij |v_ij|² with K_ij the scalar factor above
//! (K_ij ≤ 0 because x_ij·∇W_ij ≤ 0), makes the total energy a constant again: the kinetic
//! energy rate of the term is ½ Σ_ij m_i m_j K_ij |v_ij|².

use super::pair::Pair;
use crate::euler::dot;

/// The factor 0.01 of the 0.01 h² that keeps the term finite as r → 0 (Morris et al. 1997;
/// shared with the δ-SPH diffusion, `pair::REGULARISATION`).
pub const MORRIS_REGULARISATION: f64 = super::pair::REGULARISATION;

/// K_ij = ν (1/ρ_i + 1/ρ_j) · (x_ij·∇W_ij) / (r² + 0.01 h²), symmetric in (i, j), from the
/// particles' 1/ρ and the pair's `inverse_r2` = [`Pair::inverse_regularised_r2`] (no division
/// of its own; ν (ρ_i + ρ_j)/(ρ_i ρ_j) = ν (1/ρ_i + 1/ρ_j)).
#[inline]
pub fn morris_factor<const D: usize>(
    nu: f64,
    inverse_rho_i: f64,
    inverse_rho_j: f64,
    pair: &Pair<D>,
    inverse_r2: f64,
) -> f64 {
    nu * (inverse_rho_i + inverse_rho_j) * dot(&pair.dx, &pair.grad) * inverse_r2
}

/// Adds m_j K_ij v_ij to the acceleration and returns the heating −½ m_j K_ij |v_ij|².
#[inline]
pub fn add_viscous_force<const D: usize>(
    acceleration: &mut [f64; D],
    mass: f64,
    factor: f64,
    pair: &Pair<D>,
) -> f64 {
    for (a, dv) in acceleration.iter_mut().zip(&pair.dv) {
        *a += mass * factor * dv;
    }
    -0.5 * mass * factor * dot(&pair.dv, &pair.dv)
}
