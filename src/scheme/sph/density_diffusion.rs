//! Density diffusion for density by continuity: the δ-SPH term of Molteni & Colagrossi
//! (2009, Comput. Phys. Commun. 180, 861–872, eq. 8), added to seed eq. 2.7:
//!
//! ```text
//!     dρ_i/dt += δ h_ij c_ij Σ_j (m/ρ_j) ψ_ij·∇W_ij,
//!     ψ_ij = 2 (ρ_j − ρ_i) (x_j − x_i) / (|x_i − x_j|² + ε h_ij²),
//! ```
//!
//! with c_ij, h_ij the pair means and ε = 0.01 (`pair::REGULARISATION`, the ε h² of seed eq. 2.12,
//! for the same reason: no singularity as x_j → x_i). Since (x_j − x_i)·∇W_ij ≥ 0 for a radial kernel, the term
//! is a discrete Laplacian of ρ with diffusivity ~ δ h c: it damps the spurious density
//! oscillations that eq. 2.7 accumulates (it has no restoring term of its own, while the
//! summation density 2.6 is re-smoothed at every evaluation). Mass is untouched (the particles
//! keep their masses); momentum and energy conservation do not involve it. Scene key
//! `scheme.density_diffusion = δ` (absent: off); Molteni & Colagrossi use δ = 0.1.

use super::pair::Pair;
use crate::euler::dot;

/// The pair's contribution δ h c V_j ψ_ij·∇W_ij to dρ_i/dt, with V_j = m/ρ_j and
/// `inverse_r2` = [`Pair::inverse_regularised_r2`], 1/(|x_i − x_j|² + ε h_ij²) with the ε
/// (`pair::REGULARISATION`) above.
#[inline]
pub fn diffusion_rate<const D: usize>(
    delta: f64,
    rho_i: f64,
    rho_j: f64,
    volume_j: f64,
    c_mean: f64,
    pair: &Pair<D>,
    inverse_r2: f64,
) -> f64 {
    // x_j − x_i = −dx.
    let psi_dot_grad = -2.0 * (rho_j - rho_i) * dot(&pair.dx, &pair.grad) * inverse_r2;
    delta * pair.h * c_mean * volume_j * psi_dot_grad
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;

    #[test]
    fn diffusion_raises_the_lower_density_and_is_zero_for_equal_ones() {
        let pair = Pair::new(&CubicSpline, [0.05], [0.0], 0.1, 0.1).unwrap();
        let inverse_r2 = pair.inverse_regularised_r2();
        assert!(diffusion_rate(0.1, 1.0, 2.0, 0.5, 1.0, &pair, inverse_r2) > 0.0);
        assert!(diffusion_rate(0.1, 2.0, 1.0, 1.0, 1.0, &pair, inverse_r2) < 0.0);
        assert_eq!(
            diffusion_rate(0.1, 1.5, 1.5, 1.0 / 1.5, 1.0, &pair, inverse_r2),
            0.0
        );
    }
}
