//! [`SphWithBodies`] as a semi-discrete system and a scheme (see the module documentation of
//! [`super`] for the state layout and the equations).

use super::super::rhs::{fill_rates, write_derivative};
use super::attitude::{orientation_rate, rotational_energy};
use super::coupling::{BodyLoad, FREE_BODY_PASSES};
use super::rigid::{Attitude, Motion, RigidBody};
use super::SphWithBodies;
use crate::scheme::{Fields, Scheme, Totals};
use pmol_integrators::{
    AfterStep, Partition, SemiDiscreteSystem, SparsityPattern, StableStep, SystemError,
};

impl<const D: usize> SphWithBodies<D> {
    /// Pass 1 of the SPH right-hand side on the placed state, then the moving-wall state of
    /// every body's boundary particles and the loads (`coupling.rs`), for the body states of
    /// x. False when the positions cannot be binned.
    fn evaluate_coupling(&mut self, x: &[f64]) -> bool {
        if !self.sph.evaluate_properties(&self.placed) {
            return false;
        }
        let gravity = self.sph.config.gravity.unwrap_or([0.0; D]);
        let mut props = std::mem::take(&mut self.sph.properties);
        let view = self.sph.view(&self.sph.neighbors);
        for (b, body) in self.bodies.iter().enumerate() {
            let passes = match body.motion {
                Motion::Free { .. } => FREE_BODY_PASSES,
                Motion::Prescribed => 1,
            };
            let pose = self.pose(x, b);
            // First pass: the acceleration without the fluid force (gravity, gyroscopic term).
            let mut acceleration = body.acceleration(&[0.0; D], &[0.0; 3], &gravity, &pose);
            for _ in 0..passes {
                for (k, w) in body.particles.clone().enumerate() {
                    let arm = pose.arm(&body.offsets[k]);
                    let a_w = RigidBody::particle_acceleration(&arm, &pose, &acceleration);
                    let own = props[w];
                    props[w] = view.wall_properties(&self.placed, &props, w, &a_w, own);
                }
                let (force, torque) = view.load_on(&self.placed, &props, body, &pose.centre);
                acceleration = body.acceleration(&force, &torque, &gravity, &pose);
                self.loads[b] = BodyLoad {
                    force,
                    torque,
                    acceleration,
                };
            }
        }
        self.sph.properties = props;
        true
    }

    fn check_len(&self, x: &[f64]) {
        assert_eq!(
            x.len(),
            self.initial.len(),
            "state vector length does not match the SPH particles and bodies"
        );
    }
}

impl<const D: usize> SemiDiscreteSystem for SphWithBodies<D> {
    fn len(&self) -> usize {
        self.initial.len()
    }

    /// F of the module documentation. Positions that cannot be binned give a NaN derivative.
    ///
    /// Panics if `x` or `dxdt` does not have [`len`](Self::len) components.
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.check_len(x);
        self.check_len(dxdt);
        let mut placed = std::mem::take(&mut self.placed);
        self.gather(x, &mut placed);
        self.placed = placed;
        if !self.evaluate_coupling(x) {
            dxdt.fill(f64::NAN);
            return;
        }
        let sph = &mut self.sph;
        let mut rates = std::mem::take(&mut sph.rates);
        fill_rates(
            &sph.view(&sph.neighbors),
            &self.placed,
            &sph.properties,
            &mut rates,
        );
        // Particle shifting is refused with bodies (`scene.rs`), so no shift pass and `false`.
        // Frozen particles do not drift here (`particles::drift_frozen` of the plain scheme):
        // the body particles are placed from the body state, and the buffers of a uniform
        // [initial] at rest (the only lattice bodies accept) have no velocity to drift with.
        write_derivative(
            sph.layout,
            sph.moving,
            false,
            &self.placed,
            &rates,
            &mut self.placed_rate,
        );
        sph.rates = rates;
        let enabled = sph.enabled_effects();
        for (count, on) in sph.effect_counts.iter_mut().zip(enabled) {
            if on {
                count.1 += 1;
            }
        }
        self.evaluations += 1;
        self.scatter(&self.placed_rate, dxdt);
        for (b, load) in self.loads.iter().enumerate() {
            let (drift, velocity) = self.body_offsets(b);
            let state = self.body_state(x, b);
            state.velocity.write(&mut dxdt[drift..]);
            let a = &load.acceleration;
            for (d, l) in dxdt[velocity..velocity + D].iter_mut().zip(&a.linear) {
                *d = *l;
            }
            if D == 2 {
                dxdt[velocity + D] = a.angular[2];
            }
            if let Some(o) = self.attitude_offset(b) {
                let attitude = &state.attitude;
                Attitude {
                    orientation: orientation_rate(
                        &attitude.orientation,
                        &attitude.angular_velocity,
                    ),
                    angular_velocity: a.angular,
                }
                .write(&mut dxdt[o..]);
            }
        }
    }

    /// The SPH stable step at the placed state (the boundary particles' state in its force
    /// bound is their prescribed one: the bound is an estimate).
    fn stable_step(&mut self, t: f64, x: &[f64]) -> Option<StableStep> {
        self.check_len(x);
        let mut placed = std::mem::take(&mut self.placed);
        self.gather(x, &mut placed);
        let step = self.sph.stable_step_at(t, &placed);
        self.placed = placed;
        Some(step)
    }

    /// The SPH pattern mapped into X, plus: every unknown of a body couples to its own
    /// unknowns and to every unknown of each fluid particle listed as a neighbour of one of its
    /// boundary particles (the list's skin is the margin), and those fluid unknowns to the
    /// body's. Dependences through two hops (fluid → boundary-particle state → fluid, and
    /// through a free body's acceleration) are not in the pattern, as for the fixed walls of
    /// the SPH pattern: the coloured finite-difference Jacobian is then approximate (Newton
    /// converges more slowly), the residual stays exact.
    fn sparsity(&self) -> Option<SparsityPattern> {
        let base = self.sph.sparsity_pattern().ok()?;
        let layout = self.sph.layout;
        let q = RigidBody::<D>::DOFS;
        let mut entries: Vec<(usize, usize)> = base
            .entries()
            .map(|(r, c)| (self.x_index(r), self.x_index(c)))
            .collect();
        let mut fluid = Vec::with_capacity(layout.per_particle());
        let a = RigidBody::<D>::ATTITUDE;
        for (b, body) in self.bodies.iter().enumerate() {
            let (drift, velocity) = self.body_offsets(b);
            let attitude = self.attitude_offset(b).map_or(0..0, |o| o..o + a);
            let own: Vec<usize> = (drift..drift + q)
                .chain(velocity..velocity + q)
                .chain(attitude)
                .collect();
            for &r in &own {
                for &c in &own {
                    entries.push((r, c));
                }
            }
            let mut near: Vec<usize> = body
                .particles
                .clone()
                .flat_map(|w| self.sph.neighbors.neighbors_of(w).iter())
                .map(|&i| i as usize)
                .filter(|&i| i < self.sph.moving)
                .collect();
            near.sort_unstable();
            near.dedup();
            for i in near {
                layout.indices_of(i, &mut fluid);
                for &f in &fluid {
                    let f = self.x_index(f);
                    for &o in &own {
                        entries.push((f, o));
                        entries.push((o, f));
                    }
                }
            }
        }
        SparsityPattern::from_entries(self.len(), entries).ok()
    }

    /// Drift: particle positions then body centres and 2D angles; velocity: particle
    /// velocities then body velocities and 2D angular velocities. The 3D attitudes are kicked
    /// (module documentation of [`super`]).
    fn partition(&self) -> Option<Partition> {
        let drift = self.particle_block() + self.body_unknowns();
        Some(Partition {
            drift: 0..drift,
            velocity: drift..2 * drift,
        })
    }

    /// The SPH checks and updates on the placed state (periodic wrapping is copied back to X),
    /// then: every body stays inside the domain on its non-periodic axes, and no fluid
    /// particle lies deeper inside a body than its first boundary-particle layer.
    fn after_step(&mut self, t: f64, dt: f64, x: &mut [f64]) -> Result<AfterStep, SystemError> {
        self.check_len(x);
        let mut placed = std::mem::take(&mut self.placed);
        self.gather(x, &mut placed);
        let after = self.sph.after_step(t, dt, &mut placed);
        if let Ok(a) = &after {
            if a.state_modified {
                let moving = self.sph.moving * D;
                x[..moving].copy_from_slice(&placed[..moving]);
            }
        }
        self.placed = placed;
        let after = after?;
        let config = &self.sph.config;
        for (b, body) in self.bodies.iter().enumerate() {
            let state = self.body_state(x, b);
            let c = &state.position.linear;
            if let Some(axis) = (0..D)
                .find(|&k| !(config.periodic[k] || (config.lo[k] <= c[k] && c[k] <= config.hi[k])))
            {
                return Err(SystemError(format!(
                    "body '{}' left the domain on axis {axis} (centre {c:?}) at t = {t:.6e}",
                    body.name
                )));
            }
            let (depth, i) = self.deepest_fluid_particle(x, b);
            if depth > body.gap {
                return Err(SystemError(format!(
                    "SPH particle {i} entered body '{}' ({depth:e} inside its faces, first \
                     boundary-particle layer {:e} deep) at t = {t:.6e}",
                    body.name, body.gap
                )));
            }
        }
        Ok(after)
    }
}

impl<const D: usize> Scheme for SphWithBodies<D> {
    fn dimension(&self) -> usize {
        D
    }

    fn kind(&self) -> &'static str {
        "sph"
    }

    /// The fluid particles' fields (as [`super::SphScheme`]'s).
    fn fields(&self, x: &[f64]) -> Fields {
        let mut placed = vec![0.0; self.placed.len()];
        self.gather(x, &mut placed);
        self.sph.fields(&placed)
    }

    /// The fluid's totals plus, for free bodies, M V (momentum) and ½ M |V|² + ½ I ω²
    /// (energy; ½ ω · I_w ω in 3D); the mass is the fluid's.
    fn totals(&self, x: &[f64]) -> Totals {
        let mut placed = vec![0.0; self.placed.len()];
        self.gather(x, &mut placed);
        let mut totals = self.sph.totals(&placed);
        for (b, body) in self.bodies.iter().enumerate() {
            if let Motion::Free { mass, inertia } = body.motion {
                let v = self.body_state(x, b).velocity;
                let mut speed2 = 0.0;
                for (k, c) in v.linear.iter().enumerate() {
                    totals.momentum[k] += mass * c;
                    speed2 += c * c;
                }
                let spin = if D == 3 {
                    let pose = self.pose(x, b);
                    rotational_energy(&pose.rotation, &inertia, &pose.omega)
                } else {
                    0.5 * inertia[2] * v.angular * v.angular
                };
                totals.energy += 0.5 * mass * speed2 + spin;
            }
        }
        totals
    }

    fn active_effects(&self) -> Vec<String> {
        let mut effects = self.sph.active_effects();
        effects.push(format!("bodies ({})", self.bodies.len()));
        effects
    }

    fn state_layout(&self) -> Vec<(String, usize)> {
        let mut layout = self.sph.state_layout();
        let bq = self.body_unknowns();
        layout.insert(1, ("body centres and angles".to_string(), bq));
        layout.insert(3, ("body velocities".to_string(), bq));
        let a = self.bodies.len() * RigidBody::<D>::ATTITUDE;
        if a > 0 {
            layout.push(("body orientations and angular velocities".to_string(), a));
        }
        layout
    }

    fn effect_evaluations(&self) -> Vec<(String, u64)> {
        let mut counts = self.sph.declared_effect_evaluations();
        counts.push(("bodies".to_string(), self.evaluations));
        counts
    }

    fn state_corrections(&self) -> Vec<(String, u64)> {
        Scheme::state_corrections(&self.sph)
    }
}
