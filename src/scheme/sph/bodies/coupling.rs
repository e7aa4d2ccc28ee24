//! The two-way coupling of fluid and bodies through the bodies' boundary particles.
//!
//! **Fluid → boundary particles.** A boundary particle w of a body takes the Adami et al. (2012,
//! eq. 27) wall state extrapolated from the fluid in the body's accelerating frame:
//!
//! ```text
//!     P_w = ( Σ_f P_f W_wf + (g − a_w) · Σ_f ρ_f (x_w − x_f) W_wf ) / Σ_f W_wf ,
//! ```
//!
//! with a_w the rigid acceleration of w (`rigid.rs`); ρ_w from the inverted barotropic law, or
//! the Shepard average for the ideal gas, as for the fixed walls of `walls.rs`. Its velocity is
//! the rigid velocity, so the fluid sees a moving no-penetration wall through the pressure term
//! of seed eq. 2.5, the artificial viscosity (2.12), the continuity rate (2.7) and the Morris
//! viscous term.
//!
//! **Boundary particles → body.** The body receives exactly the negative of every pair force it
//! exerts on the fluid: with the pair (i, w) evaluated by the same functions as the fluid's sum
//! (`rhs.rs`),
//!
//! ```text
//!     F_b = Σ_{w ∈ b} Σ_{i fluid} m_i m_w (P_i/ρ_i² + P_w/ρ_w² + Π_iw) ∇W_iw  [− m_i m_w K_iw v_iw],
//!     τ_b = Σ_{w ∈ b} (x_w − c_b) × F_iw     (a 3-vector in 3D, its z component in 2D),
//! ```
//!
//! so that fluid + bodies conserve momentum to round-off (the sums run in another order).
//!
//! **The implicit a_w.** For a free body a_w depends on F_b, which depends on P_w. F must be a
//! pure function of the state, so the wall state is evaluated [`FREE_BODY_PASSES`] times within
//! one right-hand side: first with the body's acceleration without fluid force (gravity, and in 3D
//! the gyroscopic α = −I_w⁻¹ ω × I_w ω), then with the acceleration of the previous pass. The fluid and the
//! body see the wall state of the last pass, so action equals reaction exactly.
//!
//! Thermal energy keeps the symmetric form of seed eq. 2.8 for fluid–body pairs (half of the
//! pair's work goes to the boundary particle, which stores none), so total energy of fluid +
//! bodies is conserved only up to the O(h) wall error, like at the fixed walls of `walls.rs`.

use super::super::momentum::add_pressure_force;
use super::super::rhs::{Properties, View};
use super::super::viscosity::{add_viscous_force, morris_factor};
use super::rigid::{torque, BodyAcceleration, RigidBody};

/// Evaluations of the wall state of a free body per right-hand side (see the module
/// documentation): 2 is one fixed-point update of a_w.
pub const FREE_BODY_PASSES: usize = 2;

/// Force and torque (about the centre, world frame; 2D: only z) of the fluid on one body,
/// and the body's resulting acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyLoad<const D: usize> {
    pub force: [f64; D],
    pub torque: [f64; 3],
    pub acceleration: BodyAcceleration<D>,
}

impl<const D: usize> Default for BodyLoad<D> {
    fn default() -> Self {
        Self {
            force: [0.0; D],
            torque: [0.0; 3],
            acceleration: BodyAcceleration::default(),
        }
    }
}

impl<const D: usize> View<'_, D> {
    /// The force and torque (about `centre`) of the fluid on the boundary particles `body`,
    /// the exact negative of their pair terms in the fluid's rates (module documentation).
    pub fn load_on(
        &self,
        x: &[f64],
        props: &[Properties],
        body: &RigidBody<D>,
        centre: &[f64; D],
    ) -> ([f64; D], [f64; 3]) {
        let positions = x[..self.layout.velocities()].as_chunks::<D>().0;
        let av = self.config.artificial_viscosity.as_ref();
        let m = self.mass;
        let mut force = [0.0; D];
        let mut torque_sum = [0.0; 3];
        for w in body.particles.clone() {
            let p_w = &props[w];
            let arm = self.domain.displacement(&positions[w], centre);
            let mut on_particle = [0.0; D];
            for &i in self.neighbors.neighbors_of(w) {
                let i = i as usize;
                if i >= self.moving {
                    continue;
                }
                let Some(pair) = self.pair(x, i, w) else {
                    continue;
                };
                let p_i = &props[i];
                let mut factor = p_i.pressure_over_rho2 + p_w.pressure_over_rho2;
                if let Some(av) = av {
                    factor += av.pi(
                        &pair,
                        0.5 * (p_i.sound_speed + p_w.sound_speed),
                        0.5 * (p_i.rho + p_w.rho),
                    );
                }
                // The acceleration of fluid particle i due to w, exactly as `View::rates` adds it.
                let mut a_i = [0.0; D];
                add_pressure_force(&mut a_i, m, factor, &pair);
                if let Some(nu) = self.config.viscosity {
                    let k = morris_factor(
                        nu,
                        p_i.inverse_rho,
                        p_w.inverse_rho,
                        &pair,
                        pair.inverse_regularised_r2(),
                    );
                    add_viscous_force(&mut a_i, m, k, &pair);
                }
                for (f, a) in on_particle.iter_mut().zip(&a_i) {
                    *f -= m * a;
                }
            }
            for (f, g) in force.iter_mut().zip(&on_particle) {
                *f += g;
            }
            for (t, r) in torque_sum.iter_mut().zip(torque(&arm, &on_particle)) {
                *t += r;
            }
        }
        (force, torque_sum)
    }
}
