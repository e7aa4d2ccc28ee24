//! The `bodies` effect: rigid bodies moved by the SPH fluid, advanced in the same ODE system
//! dX/dt = F(X) (seed eq. 2.9) as the particles, so that every integrator — explicit or
//! diffsol implicit — advances fluid and bodies together.
//!
//! [`SphWithBodies`] wraps an [`SphScheme`] whose particle set holds, after the fluid and the
//! fixed walls/buffers, the *boundary particles* of each body (frozen particles of the SPH
//! layout). Its state is the SPH state with the body unknowns inserted next to the particle
//! positions and velocities, and, in 3D, the bodies' rotation unknowns appended:
//!
//! ```text
//!     X = [ particle positions (n·D) | body drift (B·q) | particle velocities (n·D) |
//!           body velocities (B·q) | ρ (continuity) | u (ideal gas) | body attitudes (B·a) ]
//! ```
//!
//! with q = D + 1 unknowns per body in 2D (`rigid.rs`: centre and angle, velocity and angular
//! velocity), q = D in 1D and 3D, and a = 7 in 3D (orientation quaternion and world-frame
//! angular velocity, `attitude.rs`), a = 0 otherwise — so the 1D and 2D layouts are those of
//! the translation-and-angle bodies.
//!
//! **Leapfrog.** Its [`Partition`](pmol_integrators::Partition) requires
//! `F(X)[drift] = X[velocity]` component by component: the drift block (particle positions, then
//! body centres and 2D angles) is moved by the velocity block (particle velocities, then body
//! velocities and 2D angular velocities) and every other component is kicked. The 3D
//! orientation cannot be a drift unknown with ω as velocity unknown: dq/dt = ½ ω ⊗ q is not a
//! copy of any unknown (and q has 4 components, ω 3). So q and ω sit in the attitude block
//! outside both ranges and are *kicked* like the densities, which leapfrog allows; the
//! rotation is then advanced by the kicks' trapezoidal rule (consistent, first order, as every
//! kicked quantity whose rate depends on kicked ones, e.g. the gyroscopic term), while the
//! translation keeps leapfrog's drift.
//!
//! Every evaluation of F copies X into the SPH layout with the boundary particles placed
//! rigidly from the body unknowns (the boundary-particle slots of X are not used and have zero
//! derivative), evaluates the SPH passes with the moving-wall state of `coupling.rs` for the
//! boundary particles, and appends the bodies' equations of motion
//!
//! ```text
//!     dc/dt = V,   dθ/dt = ω,   M dV/dt = F_b + M g,   I dω/dt = τ_b     (free bodies, 2D)
//!     dq/dt = ½ ω ⊗ q,   dω/dt = I_w⁻¹ (τ_b − ω × I_w ω)                 (free bodies, 3D)
//!     dV/dt = 0,   dω/dt = 0                                            (prescribed)
//! ```
//!
//! with F_b, τ_b the exact negative of the pair forces the body exerts on the fluid
//! (`coupling.rs`), so total momentum of fluid + free bodies is conserved to round-off when
//! nothing else (walls, gravity) acts; as the SPH pair forces are central, so is the angular
//! momentum Σ m x × v + Σ_b (M c × V + I_w ω) of the semi-discrete system
//! ([`SphWithBodies::angular_momentum`]). Locked degrees of freedom keep their initial velocity.
//!
//! Limits: bodies interact with the fluid only (not with walls or each other: a body that
//! leaves the domain stops the run); boxes only; a fluid particle found deeper inside a body
//! than its first boundary-particle layer stops the run with an error naming it, as at the
//! fixed walls.
//!
//! Validation: a floating box (scenes/floating_box_sph.toml, tests/fsi_floating_box.rs) — a
//! free 0.4 × 0.4 box of density ρ₀/2, heave only, in a Tait tank filled to 0.6 at 20
//! particles per unit length — settles to a time-averaged draft 0.19997 against Archimedes'
//! 0.19967 (Tait water; 0.2 incompressible), an error of 0.15 %, with the surface level taken
//! from the fluid's mass; the surface read off the particles lies ≈ 0.005 higher, as in the
//! box-free tank (an SPH free-surface offset, not a body effect). 3D rotation:
//! tests/fsi_rotation_3d.rs (torque-free tops against the exact solution, momentum and angular
//! momentum of fluid + box, a prescribed spin about z giving the 2D angle, a free spin in an
//! extruded slab staying about z and slowed by the gas as in 2D, a box at rest in a gas at
//! rest staying at rest to round-off).
//!
//! | concept | file |
//! | --- | --- |
//! | one body: unknowns, kinematics | `rigid.rs` |
//! | 3D orientation, Euler's equations | `attitude.rs` |
//! | moving-wall state, forces on the body | `coupling.rs` |
//! | the coupled system (F, partition, sparsity, checks) | `system.rs` |
//! | scene assembly (`[[bodies]]`) | `scene.rs` |

pub mod attitude;
mod coupling;
mod rigid;
pub mod scene;
mod system;

pub use coupling::{BodyLoad, FREE_BODY_PASSES};
pub use rigid::{
    attitude_unknowns, planar_angles, rotations, Attitude, BodyAcceleration, BodyState, Dofs,
    Motion, Pose, RigidBody,
};
pub use scene::build_coupled;

use super::SphScheme;

/// SPH fluid and rigid bodies as one semi-discrete system (see the module documentation).
#[derive(Clone, Debug)]
pub struct SphWithBodies<const D: usize> {
    sph: SphScheme<D>,
    bodies: Vec<RigidBody<D>>,
    /// The SPH-layout state of the current evaluation (boundary particles placed).
    placed: Vec<f64>,
    /// Its derivative in the SPH layout.
    placed_rate: Vec<f64>,
    /// Load of each body at the last evaluation of F.
    loads: Vec<BodyLoad<D>>,
    initial: Vec<f64>,
    evaluations: u64,
}

impl<const D: usize> SphWithBodies<D> {
    /// Couples `bodies` to `sph`, whose particle set holds their boundary particles at the
    /// indices each body names, with the initial body states `states`.
    pub fn new(
        sph: SphScheme<D>,
        bodies: Vec<RigidBody<D>>,
        states: &[BodyState<D>],
    ) -> Result<Self, super::SphError> {
        if states.len() != bodies.len() {
            return Err(super::SphError::InconsistentParticleSet(format!(
                "{} bodies, {} initial states",
                bodies.len(),
                states.len()
            )));
        }
        let n = sph.layout.particles;
        for b in &bodies {
            if b.particles.start < sph.moving
                || b.particles.end > n
                || b.particles.len() != b.offsets.len()
                || b.particles.is_empty()
            {
                return Err(super::SphError::InconsistentParticleSet(format!(
                    "body '{}' names boundary particles {:?} ({} offsets) of {n} particles, \
                     {} moving",
                    b.name,
                    b.particles,
                    b.offsets.len(),
                    sph.moving
                )));
            }
        }
        let s = sph.initial_state();
        let mut system = Self {
            placed: vec![0.0; s.len()],
            placed_rate: vec![0.0; s.len()],
            loads: vec![BodyLoad::default(); bodies.len()],
            bodies,
            initial: Vec::new(),
            evaluations: 0,
            sph,
        };
        let mut x = vec![
            0.0;
            s.len()
                + 2 * system.body_unknowns()
                + system.bodies.len() * RigidBody::<D>::ATTITUDE
        ];
        system.scatter(&s, &mut x);
        for (b, state) in states.iter().enumerate() {
            let (drift, velocity) = system.body_offsets(b);
            state.position.write(&mut x[drift..]);
            state.velocity.write(&mut x[velocity..]);
            if let Some(a) = system.attitude_offset(b) {
                state.attitude.write(&mut x[a..]);
            }
        }
        // The boundary-particle slots of X are not used: zero velocity, zero derivative.
        let v = system.velocity_offset();
        for body in &system.bodies {
            x[v + body.particles.start * D..v + body.particles.end * D].fill(0.0);
        }
        system.initial = x;
        Ok(system)
    }

    pub fn sph(&self) -> &SphScheme<D> {
        &self.sph
    }

    pub fn bodies(&self) -> &[RigidBody<D>] {
        &self.bodies
    }

    /// The state at t = 0.
    pub fn initial_state(&self) -> Vec<f64> {
        self.initial.clone()
    }

    /// Body unknowns in each of the drift and velocity blocks (B·q).
    pub fn body_unknowns(&self) -> usize {
        self.bodies.len() * RigidBody::<D>::DOFS
    }

    fn particle_block(&self) -> usize {
        self.sph.layout.velocities()
    }

    /// Offset of the particle velocities in X.
    fn velocity_offset(&self) -> usize {
        self.particle_block() + self.body_unknowns()
    }

    /// Offsets in X of body b's drift and velocity unknowns.
    pub fn body_offsets(&self, b: usize) -> (usize, usize) {
        let q = RigidBody::<D>::DOFS;
        let nd = self.particle_block();
        (nd + b * q, 2 * nd + self.body_unknowns() + b * q)
    }

    /// Offset in X of body b's attitude unknowns (q, ω), in 3D.
    ///
    /// From the SPH layout, not from the length of the `placed` buffer: `rhs` and
    /// `stable_step` take that buffer out of `self` while they gather into it.
    pub fn attitude_offset(&self, b: usize) -> Option<usize> {
        let a = RigidBody::<D>::ATTITUDE;
        (a > 0).then(|| self.sph.layout.len() + 2 * self.body_unknowns() + b * a)
    }

    /// The state of body b in X.
    pub fn body_state(&self, x: &[f64], b: usize) -> BodyState<D> {
        let (drift, velocity) = self.body_offsets(b);
        BodyState {
            position: Dofs::read(&x[drift..]),
            velocity: Dofs::read(&x[velocity..]),
            attitude: self
                .attitude_offset(b)
                .map_or_else(Attitude::default, |a| Attitude::read(&x[a..])),
        }
    }

    /// The pose of body b in X.
    pub fn pose(&self, x: &[f64], b: usize) -> Pose<D> {
        Pose::of(&self.body_state(x, b))
    }

    /// Force, torque and acceleration of each body at the last evaluation of F.
    pub fn loads(&self) -> &[BodyLoad<D>] {
        &self.loads
    }

    /// The index in X of SPH-layout index `s`.
    fn x_index(&self, s: usize) -> usize {
        let nd = self.particle_block();
        let bq = self.body_unknowns();
        if s < nd {
            s
        } else if s < 2 * nd {
            s + bq
        } else {
            s + 2 * bq
        }
    }

    /// SPH layout → X (body unknowns untouched).
    fn scatter(&self, s: &[f64], x: &mut [f64]) {
        let nd = self.particle_block();
        let bq = self.body_unknowns();
        x[..nd].copy_from_slice(&s[..nd]);
        x[nd + bq..2 * nd + bq].copy_from_slice(&s[nd..2 * nd]);
        x[2 * nd + 2 * bq..s.len() + 2 * bq].copy_from_slice(&s[2 * nd..]);
    }

    /// X → SPH layout `s`, with every body's boundary particles placed rigidly.
    fn gather(&self, x: &[f64], s: &mut [f64]) {
        let nd = self.particle_block();
        let bq = self.body_unknowns();
        s[..nd].copy_from_slice(&x[..nd]);
        s[nd..2 * nd].copy_from_slice(&x[nd + bq..2 * nd + bq]);
        let end = s.len() + 2 * bq;
        s[2 * nd..].copy_from_slice(&x[2 * nd + 2 * bq..end]);
        for (b, body) in self.bodies.iter().enumerate() {
            let pose = self.pose(x, b);
            for (k, w) in body.particles.clone().enumerate() {
                let (position, velocity, _) = body.place(k, &pose);
                s[w * D..(w + 1) * D].copy_from_slice(&position);
                s[nd + w * D..nd + (w + 1) * D].copy_from_slice(&velocity);
            }
        }
    }

    /// How deep the deepest fluid particle lies inside body b (negative: none inside the
    /// box), at state x.
    pub fn deepest_fluid_particle(&self, x: &[f64], b: usize) -> (f64, usize) {
        let body = &self.bodies[b];
        let pose = self.pose(x, b);
        let positions = x[..self.particle_block()].as_chunks::<D>().0;
        let mut deepest = (f64::NEG_INFINITY, 0);
        for (i, p) in positions.iter().enumerate().take(self.sph.moving) {
            let dx = self.sph.domain.displacement(p, &pose.centre);
            let depth = body.depth(&pose, &dx);
            if depth > deepest.0 {
                deepest = (depth, i);
            }
        }
        deepest
    }

    /// Angular momentum about the origin of the fluid particles and the free bodies,
    /// Σ_i m x_i × v_i + Σ_b (M c_b × V_b + I_w ω_b), from the positions as stored (meaningful
    /// when no pair acts across a periodic boundary); 2D: z component only.
    pub fn angular_momentum(&self, x: &[f64]) -> [f64; 3] {
        let nd = self.particle_block();
        let v0 = self.velocity_offset();
        let positions = x[..nd].as_chunks::<D>().0;
        let velocities = x[v0..v0 + nd].as_chunks::<D>().0;
        let mut total = [0.0; 3];
        let add = |total: &mut [f64; 3], m: f64, r: &[f64; D], v: &[f64; D]| {
            for (t, l) in total.iter_mut().zip(rigid::torque(r, v)) {
                *t += m * l;
            }
        };
        for i in 0..self.sph.moving {
            add(&mut total, self.sph.mass, &positions[i], &velocities[i]);
        }
        for (b, body) in self.bodies.iter().enumerate() {
            if let Motion::Free { mass, inertia } = body.motion {
                let pose = self.pose(x, b);
                add(&mut total, mass, &pose.centre, &pose.velocity);
                let spin = match D {
                    2 => [0.0, 0.0, inertia[2] * pose.omega[2]],
                    3 => attitude::spin_momentum(&pose.rotation, &inertia, &pose.omega),
                    _ => [0.0; 3],
                };
                for (t, l) in total.iter_mut().zip(spin) {
                    *t += l;
                }
            }
        }
        total
    }
}
