//! Particle shifting as a transport velocity (the `particle_shifting` scheme option): particles
//! drift with v_i + δv_i instead of v_i, which spreads them from crowded to sparse regions and
//! keeps the distribution close to a lattice (weakly compressible SPH otherwise lets particles
//! pair and cluster along the stretching directions of a flow such as the Taylor–Green vortex,
//! and the pressure and viscous sums degrade with the distribution).
//!
//! The shift is the δ⁺-SPH one of Sun et al. (2017, eq. 12), δr_i = −C_fl Ma (2h)² Σ_j
//! [1 + R (W_ij/W(Δp))ⁿ] V_j ∇W_ij with R = 0.2, n = 4, written as a velocity by dividing by the
//! step Δt = C_fl h/c₀ it was designed for (Ma c₀ = U, the velocity scale of the scene):
//!
//! ```text
//!     δv_i = −4 U h_i Σ_j [1 + R (W(r_ij, h_i)/W(Δp_i, h_i))ⁿ] V_j ∇W_ij ,   V_j = m/ρ_j ,
//! ```
//!
//! with Δp_i = V_i^{1/d} the local spacing. The R term repels close pairs (it counters the
//! pairing instability). So that F stays a pure function of the state, δv is a velocity of the
//! semi-discrete system rather than a position update after each step (Lind et al. 2012).
//! Because a particle no longer follows the fluid, its velocity and density are those of the
//! fluid at a moving point: the ALE terms (Oger et al. 2016)
//!
//! ```text
//!     dv_i/dt += (δv_i·∇) v_i ,   dρ_i/dt += δv_i·∇ρ_i ,
//!     ∇φ_i ≈ Σ_j V_j (φ_j − φ_i) ∇W_ij ,
//! ```
//!
//! are added (the first-order consistent gradient). The shift and these terms are not
//! antisymmetric pair forces: with shifting, total momentum is conserved only up to the
//! truncation error. Leapfrog's drift uses the velocities themselves, so a scheme with shifting
//! offers no leapfrog partition.

use super::pair::Pair;

/// R of the δ⁺-SPH shift (Sun et al. 2017).
pub const PAIR_REPULSION: f64 = 0.2;

/// 4 = (2h)²/h² × C_fl Ma / (C_fl Ma): the coefficient of U h in δv (see the module doc).
pub const SHIFT_COEFFICIENT: f64 = 4.0;

/// The per-particle sums of the shift and of the gradients its ALE terms need.
#[derive(Clone, Copy, Debug)]
pub struct ShiftSums<const D: usize> {
    /// Σ_j [1 + R (W_ij/W(Δp))⁴] V_j ∇W_ij.
    pub shift: [f64; D],
    /// Σ_j V_j (v_i − v_j) ⊗ ∇W_ij = −∇v_i (row a: component a of v).
    pub minus_velocity_gradient: [[f64; D]; D],
    /// Σ_j V_j (ρ_j − ρ_i) ∇W_ij = ∇ρ_i.
    pub density_gradient: [f64; D],
}

impl<const D: usize> Default for ShiftSums<D> {
    fn default() -> Self {
        Self {
            shift: [0.0; D],
            minus_velocity_gradient: [[0.0; D]; D],
            density_gradient: [0.0; D],
        }
    }
}

impl<const D: usize> ShiftSums<D> {
    /// Adds neighbour j: `volume_j` = m/ρ_j, `w_ratio` = W(r_ij, h_i)/W(Δp_i, h_i).
    #[inline]
    pub fn add(&mut self, pair: &Pair<D>, volume_j: f64, w_ratio: f64, rho_i: f64, rho_j: f64) {
        let w2 = w_ratio * w_ratio;
        let weight = volume_j * (1.0 + PAIR_REPULSION * w2 * w2);
        for k in 0..D {
            self.shift[k] += weight * pair.grad[k];
            self.density_gradient[k] += volume_j * (rho_j - rho_i) * pair.grad[k];
        }
        for (row, dv) in self.minus_velocity_gradient.iter_mut().zip(&pair.dv) {
            for (g, grad) in row.iter_mut().zip(&pair.grad) {
                *g += volume_j * dv * grad;
            }
        }
    }

    /// δv_i = −4 U h_i × shift, and adds the ALE terms to the acceleration and density rate.
    #[inline]
    pub fn finish(
        &self,
        velocity_scale: f64,
        h_i: f64,
        acceleration: &mut [f64; D],
        density_rate: &mut f64,
    ) -> [f64; D] {
        let scale = -SHIFT_COEFFICIENT * velocity_scale * h_i;
        let delta_v: [f64; D] = self.shift.map(|s| scale * s);
        for (a, row) in acceleration.iter_mut().zip(&self.minus_velocity_gradient) {
            let mut advection = 0.0;
            for (g, d) in row.iter().zip(&delta_v) {
                advection -= g * d;
            }
            *a += advection;
        }
        for (g, d) in self.density_gradient.iter().zip(&delta_v) {
            *density_rate += g * d;
        }
        delta_v
    }
}
