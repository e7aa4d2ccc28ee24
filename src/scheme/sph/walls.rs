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
//! # Wall velocity of the viscous terms
//! The continuity rate (2.7) and the pressure term always see the wall particle's own velocity
//! (zero for the fixed walls). What the viscous terms — the artificial viscosity (2.12) and the
//! Morris term — see is [`WallSlip`] (scene key `scheme.wall_slip`):
//!
//! - `frozen` (default): the own velocity too. Then a fluid sliding along a wall at speed U
//!   has v_ij·x_ij < 0 with the wall particles ahead of it, and the artificial viscosity acts
//!   as a friction of the order of α c h U / r²: a no-slip wall of first order.
//! - `no_slip`: Adami et al. (2012, sec. 3.2, the extrapolated wall velocity of their eqs. 22–23)
//!
//!   ```text
//!       ṽ_w = Σ_f v_f W_wf / Σ_f W_wf ,      v_w = 2 v_wall − ṽ_w ,
//!   ```
//!
//!   so that the velocity interpolated between fluid and wall particles vanishes (relative to
//!   the wall) at the wall face: the viscous stress of a no-slip wall, of second order.
//! - `free_slip`: v_w = 2 v_wall − ṽ_w on the wall-normal axes of the wall particle (the axes
//!   on which it lies beyond the box: one for a face, two or three in a corner) and v_w = ṽ_w
//!   on the tangential ones. A fluid sliding along the wall then has no relative tangential
//!   velocity to the wall particles on average (no shear, no artificial friction), while a
//!   fluid approaching the wall meets the reflected normal velocity: the artificial viscosity
//!   resists the approach twice as strongly as with `frozen`. Adami et al. (2012) instead drop
//!   the viscous wall interaction for a free-slip wall; keeping the reflected normal part keeps
//!   the damping of impacts. The axes are those of the box walls, so `free_slip` is defined
//!   for the fixed box walls only; the boundary particles of rigid bodies (`bodies/`) keep
//!   their own (rigid-body) velocity in every case.
//!
//! The pressure term alone is not a hard constraint. The wall face lies half a lattice
//! spacing before the first wall layer, and the pressure term does not hold a fluid particle
//! exactly at the face: in an impact it may enter this gap by a small fraction of the spacing.
//! So after every accepted step a fluid particle found in the gap is reflected back into the
//! box, position mirrored in the face and outward normal velocity reversed
//! ([`reflect_at_faces`]; counted as `wall_reflections` in the run summary), and no fluid
//! particle is beyond a wall face at the end of any step. A fluid particle that has reached
//! the first wall layer itself (too large a step, too weak a pressure) stops the run with an
//! error naming it (`after_step`): mirroring it would place it in the fluid by more than the
//! gap, across the wall particles' own kernel support.
//!
//! Measured (`tests/sph_walls.rs`, `tests/sph_dam_break.rs`, every accepted step checked): in
//! the dam break (`scenes/dam_break_sph.toml` at 20 per m, free slip) no fluid particle comes
//! closer than 0.19 spacings to a wall face and none is reflected; a fluid block thrown at a
//! wall at c₀/10 (no gravity) stays 0.07 (frozen), 0.25 (no slip) and 0.19 (free slip)
//! spacings inside the wall it hits, by the pressure term alone. With free slip, the thin
//! splash film that then runs along the floor and ceiling, undamped and with near-zero
//! pressure, crept 0.03 spacings beyond those faces before the reflection; now 2 reflections
//! keep it inside (frozen and no-slip walls keep it 0.2 spacings inside with none). A gas
//! sloshing in a closed 2D box (20², Mach 0.2) needs 13 reflections in 0.6 time units, where
//! a particle reached 0.15 spacings into the gap before.
//!
//! Known limit (measured): a strong shock running along a wall pushes fluid particles into
//! it. Before the reflection, the Sedov blast on a quadrant with walls on the symmetry axes
//! (ideal gas, 40 particles per unit length) stopped at t ≈ 0.17 with a fluid particle at the
//! first wall layer; with it, the run reaches t = 0.5 after 76 reflections (not validated
//! against the exact solution: the shipped Sedov scenes use the open full plane).

use super::eos::EquationOfState;
use super::pair::Pair;
use super::rhs::{Properties, View};
use crate::euler::dot;
use crate::kernel::Kernel;
use rayon::prelude::*;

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

/// Reflects every fluid particle that ended a step beyond a wall face but short of the first
/// wall layer (`0 < d < gaps[k]` past the face) back into the box: its position is mirrored
/// in the face, x_k → 2 lo_k − x_k (or 2 hi_k − x_k), and an outward normal velocity is
/// reversed (an elastic bounce: |v| and so the kinetic energy are kept; the wall takes the
/// normal momentum, as a wall does). `positions` and `velocities` hold the fluid particles
/// only (`D` components each); a particle at or beyond the first layer is left for
/// `after_step`'s check to report. Returns the number of particles reflected.
///
/// Why: the pressure term of (2.5) against the Adami wall particles keeps the fluid out of
/// the wall, but not exactly at the face (module documentation), and a wall the fluid may
/// enter is not a wall. The bounce is a guard applied after an accepted step, not a force: it
/// changes nothing in a run whose particles stay inside, and its count is reported
/// ([`super::SphScheme::wall_reflections`], `wall_reflections` in the run summary).
pub fn reflect_at_faces<const D: usize>(
    positions: &mut [f64],
    velocities: &mut [f64],
    lo: &[f64; D],
    hi: &[f64; D],
    walls: &[bool; D],
    gaps: &[f64; D],
) -> usize {
    let reflect = |(position, velocity): (&mut [f64], &mut [f64])| -> usize {
        let mut reflected = false;
        for k in (0..D).filter(|&k| walls[k]) {
            let (below, above) = (lo[k] - position[k], position[k] - hi[k]);
            if below > 0.0 && below < gaps[k] {
                position[k] = lo[k] + below;
                velocity[k] = velocity[k].abs();
                reflected = true;
            } else if above > 0.0 && above < gaps[k] {
                position[k] = hi[k] - above;
                velocity[k] = -velocity[k].abs();
                reflected = true;
            }
        }
        usize::from(reflected)
    };
    let particles = positions.len() / D;
    if particles >= super::PARALLEL_MIN_PARTICLES {
        positions
            .par_chunks_mut(D)
            .zip(velocities.par_chunks_mut(D))
            .with_min_len(crate::parallel::ITEMS_PER_TASK)
            .map(reflect)
            .sum()
    } else {
        positions
            .chunks_mut(D)
            .zip(velocities.chunks_mut(D))
            .map(reflect)
            .sum()
    }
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
        self.wall_state(x, props, w, a_w, own).0
    }

    /// [`wall_properties`](Self::wall_properties) and the smoothed fluid velocity
    /// ṽ_w = Σ_f v_f W_wf / Σ_f W_wf at wall particle w (`None` without fluid neighbours), from
    /// one pass over w's neighbours.
    fn wall_state(
        &self,
        x: &[f64],
        props: &[Properties],
        w: usize,
        a_w: &[f64; D],
        own: Properties,
    ) -> (Properties, Option<[f64; D]>) {
        let kernel = &self.config.kernel;
        let n_d = self.layout.velocities();
        let positions = x[..n_d].as_chunks::<D>().0;
        let velocities = x[n_d..2 * n_d].as_chunks::<D>().0;
        let h = self.h[w];
        let mut velocity = [0.0; D];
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
            for (v, v_f) in velocity.iter_mut().zip(&velocities[f]) {
                *v += v_f * wf;
            }
        }
        if weight <= 0.0 {
            return (own, None);
        }
        let pressure = (pressure + hydrostatic) / weight;
        let shepard_rho = rho / weight;
        let rho = self
            .config
            .eos
            .density_at_pressure(pressure)
            .unwrap_or(shepard_rho)
            .max(self.config.positivity_floor);
        let properties = Properties::new(rho, pressure, sound / weight);
        (properties, Some(velocity.map(|v| v / weight)))
    }

    /// The pair (i, j) as the viscous terms see it when j is a frozen particle with a wall
    /// velocity of its own ([`WallSlip::NoSlip`] or [`WallSlip::FreeSlip`]): v_ij = v_i − v_w
    /// with the v_w of [`fill_wall_properties`]. `None` (use the pair itself) for a fluid
    /// neighbour or with [`WallSlip::Frozen`].
    #[inline]
    pub fn viscous_wall_pair(&self, pair: &Pair<D>, v_i: &[f64; D], j: usize) -> Option<Pair<D>> {
        if j < self.moving || self.wall_velocities.is_empty() {
            return None;
        }
        let v_w = &self.wall_velocities[j - self.moving];
        let dv: [f64; D] = std::array::from_fn(|k| v_i[k] - v_w[k]);
        Some(Pair {
            dv,
            dv_dot_grad: dot(&dv, &pair.grad),
            ..*pair
        })
    }
}

/// The velocity the viscous terms see at a wall particle (module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WallSlip {
    /// The wall particle's own velocity (zero): a first-order no-slip wall.
    #[default]
    Frozen,
    /// Adami et al. (2012): v_w = 2 v_wall − ṽ_w on every axis.
    NoSlip,
    /// v_w = 2 v_wall − ṽ_w on the wall-normal axes, ṽ_w on the tangential ones.
    FreeSlip,
}

impl WallSlip {
    /// The variant of a scene name (`frozen`, `no_slip`, `free_slip`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "frozen" => Some(Self::Frozen),
            "no_slip" => Some(Self::NoSlip),
            "free_slip" => Some(Self::FreeSlip),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Frozen => "frozen",
            Self::NoSlip => "no_slip",
            Self::FreeSlip => "free_slip",
        }
    }
}

/// v_w of a wall particle at `x_w` (beyond the box on the wall axes it is normal to) from the
/// smoothed fluid velocity ṽ_w, for a wall at rest (v_wall = 0).
pub fn wall_velocity<const D: usize>(
    slip: WallSlip,
    smoothed: &[f64; D],
    x_w: &[f64; D],
    lo: &[f64; D],
    hi: &[f64; D],
    walls: &[bool; D],
) -> [f64; D] {
    std::array::from_fn(|k| match slip {
        WallSlip::Frozen => 0.0,
        WallSlip::NoSlip => -smoothed[k],
        WallSlip::FreeSlip => {
            if walls[k] && (x_w[k] < lo[k] || x_w[k] > hi[k]) {
                -smoothed[k]
            } else {
                smoothed[k]
            }
        }
    })
}

/// Pass 1b: overwrites the properties of the wall particles (`wall_particles`, all frozen)
/// from the fluid properties of pass 1. Serial, in index order (each entry depends only on
/// fluid entries, so the order does not change the result).
///
/// `wall_velocities` is empty with [`WallSlip::Frozen`]; otherwise it has one entry per
/// frozen particle (`moving..`), filled with the velocity the viscous terms see: the state's
/// own velocity for frozen particles that are not wall particles (the boundary particles of
/// rigid bodies), v_w of [`wall_velocity`] for wall particles (their own, zero, velocity when
/// no fluid particle is within their support).
pub fn fill_wall_properties<const D: usize>(
    view: &View<D>,
    x: &[f64],
    props: &mut [Properties],
    wall_particles: &[usize],
    wall_velocities: &mut [[f64; D]],
) {
    let config = view.config;
    let moving = view.moving;
    if !wall_velocities.is_empty() {
        let n_d = view.layout.velocities();
        let velocities = x[n_d..2 * n_d].as_chunks::<D>().0;
        wall_velocities.copy_from_slice(&velocities[moving..]);
    }
    let positions = x[..view.layout.velocities()].as_chunks::<D>().0;
    for &w in wall_particles {
        let own = props[w];
        let (properties, smoothed) = view.wall_state(x, props, w, &[0.0; D], own);
        props[w] = properties;
        if let (false, Some(smoothed)) = (wall_velocities.is_empty(), smoothed) {
            wall_velocities[w - moving] = wall_velocity(
                config.wall_slip,
                &smoothed,
                &positions[w],
                &config.lo,
                &config.hi,
                &config.walls,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Pair2 = [f64; 2];

    /// In the gap: mirrored in the face, outward normal velocity reversed, an inward one and
    /// the tangential one kept; at or beyond the first layer, inside the box, or on an axis
    /// without walls: untouched. Serial and parallel paths agree.
    #[test]
    fn particles_in_the_gap_are_mirrored_back_and_bounce() {
        let (lo, hi, gaps) = ([0.0, 0.0], [1.0, 1.0], [0.05, 0.05]);
        #[rustfmt::skip]
        let cases: [(Pair2, Pair2, [bool; 2], Pair2, Pair2); 6] = [
            // position, velocity, walls → position, velocity
            ([0.5, -0.02], [0.3, -2.0], [true, true], [0.5, 0.02], [0.3, 2.0]),
            ([1.01, 0.5], [0.5, 0.1], [true, true], [0.99, 0.5], [-0.5, 0.1]),
            ([1.01, -0.01], [-0.5, -0.1], [true, true], [0.99, 0.01], [-0.5, 0.1]),
            ([0.5, -0.05], [0.0, -1.0], [true, true], [0.5, -0.05], [0.0, -1.0]),
            ([0.5, 0.5], [1.0, 1.0], [true, true], [0.5, 0.5], [1.0, 1.0]),
            ([1.01, 0.5], [0.5, 0.0], [false, true], [1.01, 0.5], [0.5, 0.0]),
        ];
        for (position, velocity, walls, expected_position, expected_velocity) in cases {
            let (mut x, mut v) = (position, velocity);
            let reflected = reflect_at_faces(&mut x, &mut v, &lo, &hi, &walls, &gaps);
            assert_eq!(
                (x, v),
                (expected_position, expected_velocity),
                "{position:?}"
            );
            assert_eq!(reflected, usize::from(x != position), "{position:?}");
        }
        let n = super::super::PARALLEL_MIN_PARTICLES + 5;
        let walls = [true, true];
        let mut x: Vec<f64> = (0..2 * n)
            .map(|k| -0.06 + 1.12 * (k as f64 / (2 * n) as f64))
            .collect();
        let mut v: Vec<f64> = (0..2 * n)
            .map(|k| if k % 3 == 0 { -1.0 } else { 1.0 })
            .collect();
        let (mut x_serial, mut v_serial) = (x.clone(), v.clone());
        let mut serial = 0;
        for (p, u) in x_serial.chunks_mut(2).zip(v_serial.chunks_mut(2)) {
            serial += reflect_at_faces(p, u, &lo, &hi, &walls, &gaps);
        }
        let parallel = reflect_at_faces(&mut x, &mut v, &lo, &hi, &walls, &gaps);
        assert_eq!((parallel, &x, &v), (serial, &x_serial, &v_serial));
        assert!(serial > 0);
    }

    #[test]
    fn wall_velocities_reflect_the_normal_and_keep_or_reflect_the_tangential_part() {
        let (lo, hi, walls) = ([0.0, 0.0], [1.0, 1.0], [true, true]);
        let smoothed = [0.3, -0.2];
        let floor = [0.5, -0.02];
        let corner = [1.02, -0.02];
        for x_w in [floor, corner] {
            assert_eq!(
                wall_velocity(WallSlip::Frozen, &smoothed, &x_w, &lo, &hi, &walls),
                [0.0, 0.0]
            );
            assert_eq!(
                wall_velocity(WallSlip::NoSlip, &smoothed, &x_w, &lo, &hi, &walls),
                [-0.3, 0.2]
            );
        }
        // Below the floor: y is normal (reflected), x tangential (kept); in a corner both are
        // normal.
        assert_eq!(
            wall_velocity(WallSlip::FreeSlip, &smoothed, &floor, &lo, &hi, &walls),
            [0.3, 0.2]
        );
        assert_eq!(
            wall_velocity(WallSlip::FreeSlip, &smoothed, &corner, &lo, &hi, &walls),
            [-0.3, 0.2]
        );
        for slip in [WallSlip::Frozen, WallSlip::NoSlip, WallSlip::FreeSlip] {
            assert_eq!(WallSlip::from_name(slip.name()), Some(slip));
        }
        assert_eq!(WallSlip::from_name("partial"), None);
    }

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
