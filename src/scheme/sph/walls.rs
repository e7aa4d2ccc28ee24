//! Solid walls by fixed boundary particles (Adami, Hu & Adams 2012, J. Comput. Phys. 231,
//! 7057–7075, "A generalized wall boundary condition for smoothed particle hydrodynamics").
//!
//! Beyond each wall the particle lattice is continued by frozen *wall particles* (layers at
//! least one kernel support deep, built by `scene.rs`). They keep their positions and their
//! velocity (zero: the wall is at rest), so they are part of every fluid particle's
//! neighbourhood like any other particle: they contribute m W to the summation density (2.6)
//! and (v_i − v_w)·∇W to the continuity rate (2.7), and the pressure term of (2.5) between a
//! fluid particle and a wall particle is what keeps the fluid out of the wall.
//!
//! Their pressure is not prescribed but extrapolated from the fluid at every evaluation of F
//! (Adami et al. 2012, eq. 27, with the wall acceleration a_w = 0):
//!
//! ```text
//!     P_w = ( Σ_f P_f W_wf + g · Σ_f ρ_f (x_w − x_f) W_wf ) / Σ_f W_wf
//! ```
//!
//! summed over the fluid particles f near w (W_wf = W(|x_w − x_f|, h_w)); the gravity term
//! makes the wall pressure continue the hydrostatic gradient, so that a fluid at rest under
//! gravity is in equilibrium against the wall. The wall density is the equation of state
//! inverted at P_w (Adami eq. 28) for the barotropic laws, and the Shepard average
//! Σ_f ρ_f W_wf / Σ_f W_wf for the ideal gas (whose P(ρ, u) has no inverse without u); the
//! sound speed is the Shepard average of the fluid's. A wall particle with no fluid within its
//! support keeps its prescribed state; it then has no fluid neighbour to act on.
//!
//! Wall particles keep their initial smoothing length (with variable h only the fluid's is
//! updated), so the exact rest equilibrium of a lattice next to a wall holds for fixed h.
//!
//! Viscous terms (artificial and Morris) see the wall particles' zero velocity: a no-slip
//! wall of first order (Adami's extrapolated wall velocity, eq. 22, is not implemented).
//! Walls are not a hard constraint. The wall face lies half a lattice spacing before the first
//! wall layer, and the pressure term does not hold a fluid particle exactly at the face: in
//! an impact it may enter this gap by a small fraction of the spacing (the tests measure how
//! much). A fluid particle that reaches the first wall layer (too large a step, too weak a
//! pressure) stops the run with an error naming it (`after_step`).
//!
//! Known limit (measured, not fixed): a strong shock running along a wall pushes fluid particles
//! through it. The Sedov blast on a quadrant with walls on the symmetry axes (ideal gas,
//! 40 particles per unit length) stops at t ≈ 0.17 with a fluid particle at the first wall
//! layer, half a spacing beyond the face; the shipped Sedov scenes therefore use the open full
//! plane. The Adami wall velocity for the viscous terms and a deeper look at the ideal-gas wall
//! density are the next steps.

use super::eos::EquationOfState;
use super::momentum::pressure_over_rho_squared;
use super::rhs::{Properties, View};
use crate::euler::dot;
use crate::kernel::Kernel;

/// Width of the wall-particle layers beyond a wall, in kernel supports of the initial h
/// (Adami et al. 2012 need at least one support; the margin covers a growing variable h).
pub const WALL_SUPPORTS: f64 = 1.5;

impl EquationOfState {
    /// The density at which a barotropic law gives pressure `p` (`None` for the ideal gas,
    /// and for a pressure the law cannot reach: below −ρ₀c₀²/γ for Tait, negative for the
    /// isentropic gas).
    pub fn density_at_pressure(&self, p: f64) -> Option<f64> {
        match *self {
            Self::IdealGas { .. } => None,
            Self::Isentropic { k, gamma } => {
                (p >= 0.0 && k > 0.0).then(|| (p / k).powf(1.0 / gamma))
            }
            Self::WeaklyCompressible { rho0, c0, gamma } => {
                let ratio = 1.0 + gamma * p / (rho0 * c0 * c0);
                if gamma == 1.0 {
                    Some(rho0 + p / (c0 * c0)).filter(|&r| r > 0.0)
                } else {
                    (ratio > 0.0).then(|| rho0 * ratio.powf(1.0 / gamma))
                }
            }
        }
    }
}

/// Whether particle position `x` lies beyond a wall of the box (outside [lo, hi] on an axis
/// flagged in `walls`).
pub fn beyond_wall<const D: usize>(
    x: &[f64; D],
    lo: &[f64; D],
    hi: &[f64; D],
    walls: &[bool; D],
) -> bool {
    (0..D).any(|k| walls[k] && (x[k] < lo[k] || x[k] > hi[k]))
}

/// Per axis, the smallest distance from a wall face to a frozen particle beyond it (0 on axes
/// without walls or without wall particles).
pub fn wall_gaps<const D: usize>(
    particles: &super::ParticleSet<D>,
    lo: &[f64; D],
    hi: &[f64; D],
    walls: &[bool; D],
) -> [f64; D] {
    std::array::from_fn(|k| {
        if !walls[k] {
            return 0.0;
        }
        let gap = particles.positions[particles.moving..]
            .iter()
            .map(|x| (lo[k] - x[k]).max(x[k] - hi[k]))
            .filter(|&d| d > 0.0)
            .fold(f64::INFINITY, f64::min);
        if gap.is_finite() {
            gap
        } else {
            0.0
        }
    })
}

impl<const D: usize> View<'_, D> {
    /// The Adami properties of wall particle w from the fluid properties `props[..moving]`
    /// (see the module documentation), for a wall accelerating with `a_w` (zero for the fixed
    /// walls; a rigid body's boundary particles, `bodies/`, pass their own): the hydrostatic
    /// term of Adami et al. (2012, eq. 27) uses g − a_w. `own` is its prescribed state, kept
    /// without fluid neighbours.
    pub fn wall_properties(
        &self,
        x: &[f64],
        props: &[Properties],
        w: usize,
        a_w: &[f64; D],
        own: Properties,
    ) -> Properties {
        let kernel = &self.config.kernel;
        let positions = x[..self.layout.velocities()].as_chunks::<D>().0;
        let h = self.h[w];
        let reach2 = (kernel.support() * h).powi(2);
        let g = self.config.gravity.unwrap_or([0.0; D]);
        let effective: [f64; D] = std::array::from_fn(|k| g[k] - a_w[k]);
        let (mut weight, mut pressure, mut hydrostatic, mut rho, mut sound) =
            (0.0, 0.0, 0.0, 0.0, 0.0);
        for &f in self.neighbors.neighbors_of(w) {
            let f = f as usize;
            if f >= self.moving {
                continue;
            }
            let dx = self.domain.displacement(&positions[w], &positions[f]);
            let r2 = dot(&dx, &dx);
            if r2 >= reach2 {
                continue;
            }
            let wf = kernel.value::<D>(r2.sqrt(), h);
            let p_f = &props[f];
            weight += wf;
            pressure += p_f.pressure * wf;
            rho += p_f.rho * wf;
            sound += p_f.sound_speed * wf;
            hydrostatic += p_f.rho * dot(&effective, &dx) * wf;
        }
        if weight <= 0.0 {
            return own;
        }
        let pressure = (pressure + hydrostatic) / weight;
        let shepard_rho = rho / weight;
        let rho = self
            .config
            .eos
            .density_at_pressure(pressure)
            .unwrap_or(shepard_rho)
            .max(self.config.positivity_floor);
        Properties {
            rho,
            pressure,
            sound_speed: sound / weight,
            pressure_over_rho2: pressure_over_rho_squared(pressure, rho),
        }
    }
}

/// Pass 1b: overwrites the properties of the wall particles (`wall_particles`, all frozen)
/// from the fluid properties of pass 1. Serial, in index order (each entry depends only on
/// fluid entries, so the order does not change the result).
pub fn fill_wall_properties<const D: usize>(
    view: &View<D>,
    x: &[f64],
    props: &mut [Properties],
    wall_particles: &[usize],
) {
    for &w in wall_particles {
        let own = props[w];
        props[w] = view.wall_properties(x, props, w, &[0.0; D], own);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_equations_of_state_return_the_density() {
        let laws = [
            EquationOfState::WeaklyCompressible {
                rho0: 1000.0,
                c0: 20.0,
                gamma: 7.0,
            },
            EquationOfState::WeaklyCompressible {
                rho0: 1.0,
                c0: 10.0,
                gamma: 1.0,
            },
            EquationOfState::Isentropic { k: 0.7, gamma: 1.4 },
        ];
        for eos in laws {
            for rho in [0.98, 1.0, 1.03] {
                let rho = rho
                    * if matches!(eos, EquationOfState::WeaklyCompressible { rho0, .. } if rho0 > 1.0)
                    {
                        1000.0
                    } else {
                        1.0
                    };
                let back = eos.density_at_pressure(eos.pressure(rho, 0.0)).unwrap();
                assert!(
                    (back - rho).abs() <= 1e-12 * rho,
                    "{eos:?}: {back} vs {rho}"
                );
            }
        }
        let tait = EquationOfState::WeaklyCompressible {
            rho0: 1.0,
            c0: 1.0,
            gamma: 7.0,
        };
        assert_eq!(tait.density_at_pressure(-1.0 / 7.0 - 1e-9), None);
        assert_eq!(
            EquationOfState::IdealGas { gamma: 1.4 }.density_at_pressure(1.0),
            None
        );
    }
}
