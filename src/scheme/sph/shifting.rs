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
//! Because a particle no longer follows the fluid, its velocity is that of the fluid at a
//! moving point, and the ALE term (Oger et al. 2016) with the first-order consistent gradient
//!
//! ```text
//!     dv_i/dt += (δv_i·∇) v_i ,   ∇v_i ≈ Σ_j V_j (v_j − v_i) ⊗ ∇W_ij ,
//! ```
//!
//! is added. With density by continuity the particles carry their mass with the transport
//! velocity, dρ_i/dt = Σ_j m (ṽ_i − ṽ_j)·∇W_ij with ṽ = v + δv (as the transport-velocity
//! formulation of Adami, Hu & Adams 2013 does through its summation density), so that m/ρ_i
//! stays the particle's volume: with the fluid's Dρ/Dt + δv·∇ρ instead, the particle volumes
//! and ρ drift apart and the error is amplified to c₀² δρ in the pressure, which ruins low-Mach
//! runs. The shift is computed for every particle in a pass of its own (the continuity term
//! needs δv_j of the neighbours). The shift and these terms are not antisymmetric pair forces:
//! with shifting, total momentum is conserved only up to the truncation error. Leapfrog's
//! drift uses the velocities themselves, so a scheme with shifting as a transport velocity
//! offers no leapfrog partition.
//!
//! # Post-step shifting (`mode = "post_step"`, [`ShiftingMode::PostStep`])
//! The same shift applied to the positions between steps (Xu, Stansby & Laurence 2009; Lind
//! et al. 2012), which works with every integrator, leapfrog included: after every `every`-th
//! accepted step, with Δt the time since the last shift,
//!
//! ```text
//!     x_i ← x_i + Δt δv_i ,
//!     v_i ← v_i + Δt (δv_i·∇) v_i ,                      ∇v_i ≈ Σ_j V_j (v_j − v_i) ⊗ ∇W_ij ,
//!     ρ_i ← ρ_i + Δt Σ_j m (δv_i − δv_j)·∇W_ij          (density by continuity),
//! ```
//!
//! with δv_i of the formula above at the state after the step. This is one forward-Euler
//! step of the transport-velocity terms, split off from the right-hand side: Δt δv_i is Sun
//! et al.'s δr_i = −C_fl Ma (2h)² Σ_j […] V_j ∇W_ij (their form, applied after each step) when
//! Δt = C_fl h/c₀, the velocity gets the first-order Taylor correction to the particle's new
//! point (the ALE term), and the density the change of the particle's volume (the transport
//! continuity term), for the reason given above. The cost is one shift pass and one
//! correction pass per shift, plus the integrator's restart (the state changed:
//! `AfterStep::state_modified`; leapfrog then evaluates F once more). Measured on the
//! Taylor–Green vortex (`benches/sph_taylor_green_accuracy.rs`, CFL 0.5, KE error at t = 0.5,
//! leapfrog with the closing kick at the predicted kicked components): 32² −1.51e-2, 50²
//! −2.55e-2, 100² +1.11e-2 (leapfrog without shifting −0.20, −0.30 at 32², 50²; RK4 with
//! transport-velocity shifting −1.18e-2, −8.5e-3, +9.07e-3 with the session-6 build of
//! 2026-12-13; at 50² −1.24e-2 with the session-13 build, scenes/README.md), at two
//! right-hand sides per step. Shifting only every fifth step
//! (`every = 5`, five steps' shift at once) went unstable at 50² (ρ < 0 at t = 0.17). The
//! cheaper accurate choice on that case is transport-velocity shifting with
//! `modified_euler_reuse` (one right-hand side and one shift pass per step).

use pmol_integrators::SystemError;

use super::config::ShiftingMode;
use super::pair::Pair;
use super::rhs::{self, Rates};
use super::SphScheme;

/// R of the δ⁺-SPH shift (Sun et al. 2017).
pub const PAIR_REPULSION: f64 = 0.2;

/// 4 = (2h)²/h² × C_fl Ma / (C_fl Ma): the coefficient of U h in δv (see the module doc).
pub const SHIFT_COEFFICIENT: f64 = 4.0;

/// The weight [1 + R (W_ij/W(Δp))⁴] V_j of neighbour j in the shift sum, from `volume_j` = m/ρ_j
/// and `w_ratio` = W(r_ij, h_i)/W(Δp_i, h_i).
#[inline]
pub fn shift_weight(volume_j: f64, w_ratio: f64) -> f64 {
    let w2 = w_ratio * w_ratio;
    volume_j * (1.0 + PAIR_REPULSION * w2 * w2)
}

/// δv_i = −4 U h_i Σ_j weight_j ∇W_ij from the sum Σ_j weight_j ∇W_ij.
#[inline]
pub fn shift_velocity<const D: usize>(velocity_scale: f64, h_i: f64, sum: &[f64; D]) -> [f64; D] {
    let scale = -SHIFT_COEFFICIENT * velocity_scale * h_i;
    sum.map(|s| scale * s)
}

/// Σ_j V_j (v_i − v_j) ⊗ ∇W_ij = −∇v_i (row a: component a of v), for the ALE term.
#[derive(Clone, Copy, Debug)]
pub struct MinusVelocityGradient<const D: usize>(pub [[f64; D]; D]);

impl<const D: usize> Default for MinusVelocityGradient<D> {
    fn default() -> Self {
        Self([[0.0; D]; D])
    }
}

impl<const D: usize> MinusVelocityGradient<D> {
    #[inline]
    pub fn add(&mut self, pair: &Pair<D>, volume_j: f64) {
        for (row, dv) in self.0.iter_mut().zip(&pair.dv) {
            for (g, grad) in row.iter_mut().zip(&pair.grad) {
                *g += volume_j * dv * grad;
            }
        }
    }

    /// Adds (δv·∇)v = −(−∇v)·δv to the acceleration.
    #[inline]
    pub fn add_advection(&self, delta_v: &[f64; D], acceleration: &mut [f64; D]) {
        for (a, row) in acceleration.iter_mut().zip(&self.0) {
            let mut advection = 0.0;
            for (g, d) in row.iter().zip(delta_v) {
                advection -= g * d;
            }
            *a += advection;
        }
    }
}

/// The bookkeeping of post-step shifting between two shifts, and the buffer of its corrections.
#[derive(Clone, Debug, Default)]
pub struct PostStepShift<const D: usize> {
    steps: usize,
    elapsed: f64,
    corrections: Vec<Rates<D>>,
}

impl<const D: usize> SphScheme<D> {
    /// Post-step shifting ([`ShiftingMode::PostStep`], module documentation) after an accepted
    /// step of size `dt` at the finite state x; returns whether x was shifted.
    pub(super) fn shift_after_step(&mut self, dt: f64, x: &mut [f64]) -> Result<bool, SystemError> {
        let ShiftingMode::PostStep { every } = self.config.shifting_mode else {
            return Ok(false);
        };
        if self.config.particle_shifting.is_none() {
            return Ok(false);
        }
        self.post_step_shift.steps += 1;
        self.post_step_shift.elapsed += dt;
        if self.post_step_shift.steps < every {
            return Ok(false);
        }
        let interval = self.post_step_shift.elapsed;
        self.post_step_shift.steps = 0;
        self.post_step_shift.elapsed = 0.0;
        if !self.evaluate_properties(x) {
            return Err(SystemError(
                "post-step shifting: the positions cannot be binned".into(),
            ));
        }
        let mut shifts = std::mem::take(&mut self.shifts);
        let mut scales = std::mem::take(&mut self.pair_scales);
        scales.resize(self.neighbors.neighbors().len(), f64::NAN);
        rhs::fill_shifts(
            &self.view(&self.neighbors),
            x,
            &self.properties,
            &mut shifts,
            &mut scales,
        );
        self.shifts = shifts;
        let mut corrections = std::mem::take(&mut self.post_step_shift.corrections);
        corrections.resize(self.moving, Rates::default());
        rhs::fill_shift_corrections(
            &self.view(&self.neighbors),
            x,
            &self.properties,
            &scales,
            &mut corrections,
        );
        self.pair_scales = scales;
        let layout = self.layout;
        let v = layout.velocities();
        for (i, c) in corrections.iter().enumerate() {
            for k in 0..D {
                x[i * D + k] += interval * c.shift[k];
                x[v + i * D + k] += interval * c.acceleration[k];
            }
        }
        if let Some(o) = layout.densities() {
            for (i, c) in corrections.iter().enumerate() {
                x[o + i] += interval * c.density;
            }
        }
        self.post_step_shift.corrections = corrections;
        Ok(true)
    }
}
