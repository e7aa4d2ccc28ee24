//! Smoothed particle hydrodynamics (seed sec. 2, eqs. 2.1–2.12) as a semi-discrete system
//! dX/dt = F(X) (seed eq. 2.9), in one, two or three dimensions (const generic `D`).
//!
//! Equal-mass particles carry x_i, v_i and, depending on the scene, ρ_i and u_i:
//!
//! ```text
//!     dx_i/dt = v_i                                                        (2.4)
//!     dv_i/dt = − Σ_j m (P_i/ρ_i² + P_j/ρ_j² + Π_ij) ∇W_ij  [+ Morris viscosity] [+ g]   (2.5, 2.12)
//!     ρ_i     = Σ_j m W_ij                     (summation, 2.6)   or
//!     dρ_i/dt = (1/Ω_i) Σ_j m (v_i − v_j)·∇_i W(h_i)   (continuity, 2.7; Ω_i = 1 with a fixed h)
//!     du_i/dt = ½ Σ_j m (P_i/ρ_i² + P_j/ρ_j² + Π_ij) (v_i − v_j)·∇W_ij   [+ viscous heating]   (2.8)
//! ```
//!
//! The state is `[positions (n·D) | velocities (n·D) | ρ (n, continuity only) | u (n, ideal gas
//! only)]`, so [`partition`](SemiDiscreteSystem::partition) gives leapfrog its drift/kick split.
//! An effect the configuration does not enable is `None` and its code is never run; the
//! per-effect counters of [`SphScheme::effect_evaluations`] prove it.
//!
//! | concept | file |
//! | --- | --- |
//! | configuration and errors | `config.rs` |
//! | particle sets, lattices, buffer particles | `particles.rs` |
//! | pair geometry, symmetrised ∇W_ij | `pair.rs` |
//! | density by summation / continuity (2.6, 2.7) | `density.rs` |
//! | δ-SPH density diffusion (Molteni & Colagrossi 2009) | `density_diffusion.rs` |
//! | pressure force (2.5) | `momentum.rs` |
//! | artificial viscosity (2.12) | `artificial_viscosity.rs` |
//! | thermal energy, symmetric form (2.8) | `thermal_energy.rs` |
//! | equations of state | `eos.rs` |
//! | physical viscosity (Morris et al. 1997) | `viscosity.rs` |
//! | particle shifting as a transport velocity or after the steps (Sun et al. 2017) | `shifting.rs` |
//! | box-volume constraint of density by continuity (periodic boxes) | `volume_constraint.rs` |
//! | gravity | `gravity.rs` |
//! | walls: Adami boundary particles | `walls.rs` |
//! | rigid bodies moved by the fluid (FSI) | `bodies/` |
//! | the two passes of F | `rhs.rs` |
//! | stable step | `timestep.rs` |
//! | Jacobian sparsity | `sparsity.rs` |
//! | analytic Jacobian (weakly compressible, density by continuity) | `jacobian.rs` |
//! | scene assembly | `scene.rs` |
//!
//! # Neighbours
//! One [`NeighborList`] with a Verlet skin and interaction radius support·max_i h_i. The right-
//! hand side first checks (O(n + cells), allocation-free) whether the list is still complete
//! for the positions it is given — every particle within skin/2 of where the list was built,
//! or, past that, no two particles moved apart or together by more than the skin (a bound
//! from the mean displacements of the list's cells, [`NeighborList::needs_rebuild`]); either
//! guarantees by the triangle inequality that every pair closer than the radius is listed —
//! and only rebuilds otherwise. Integrator stages therefore always use a complete list, and the result
//! does not depend on when the list was built (pairs beyond the support are skipped exactly).
//! [`after_step`](SemiDiscreteSystem::after_step) reports `sparsity_changed` whenever the list
//! was rebuilt since the last report, and, once an integrator has asked for the pattern, when
//! a particle has moved half the skin from where the truncated pattern of the analytic
//! Jacobian was drawn (`sparsity.rs`), so diffsol solvers are rebuilt with the new pattern.
//!
//! # Smoothing length
//! Fixed, or h_i = η (m/ρ_i)^{1/d}. Variable h is *lagged*: it is held constant during a step
//! (so F is a pure function of X within a step and the pair terms, with the symmetrised
//! gradient of `pair.rs`, stay antisymmetric) and updated in `after_step` from the accepted
//! state's density (summation: ρ_i with the previous h_i, one fixed-point iteration per step;
//! continuity: ρ_i of the state). The lag is an operator splitting of first order in time:
//! whatever the integrator, the time error of a variable-h run converges at order one
//! (measured on Sod with the time error against an RK4 reference run: 0.97–1.16 for leapfrog,
//! modified Euler and RK4 with η = 1.2, 2.06–2.30 with a fixed h;
//! `scenes/studies/sod_sph_integrators.toml`, paper section 3). At the scenes' Courant
//! numbers this time error stays well below the spatial one: RK4 at CFL 0.5 with 100
//! particles per unit length has a time error of 5.6e-4 and an L1 error of 1.92e-2. At construction, for summation and for continuity started
//! from the summation density, three fixed-point iterations ρ_i = Σ m W(h_i),
//! h_i = η (m/ρ_i)^{1/d} start from the prescribed densities. This is not the
//! "grad-h" formulation (Springel & Hernquist 2002): the ∂h/∂ρ terms are absent from the
//! forces. Density by continuity does use them: its rate is the gather derivative of eq. 2.6
//! divided by the grad-h factor Ω_i (`density.rs`), so that it follows the summation density.
//!
//! # Boundaries
//! Periodic axes use the minimum image of the neighbour search; positions are wrapped back in
//! `after_step` only once a particle is more than half a period outside the box (the search
//! bins any position, so earlier wrapping would only restart multistep integrators needlessly).
//! Transmissive ends are frozen buffer particles beyond the box (`particles.rs`), at their
//! initial state, drifting with their initial velocity. Walls are frozen boundary particles too, whose
//! pressure and density are extrapolated from the fluid at every evaluation (Adami et al.
//! 2012; `walls.rs`); a fluid particle that ends a step between a wall face and the first wall
//! layer is reflected back into the box, and one that reached the layer stops the run with an
//! error.

mod artificial_viscosity;
pub mod bodies;
mod config;
mod density;
mod density_diffusion;
mod eos;
mod gravity;
mod jacobian;
mod momentum;
mod pair;
mod particles;
mod rhs;
mod scene;
mod shifting;
mod sparsity;
mod symmetric;
mod thermal_energy;
mod timestep;
mod viscosity;
mod volume_constraint;
mod walls;

pub use artificial_viscosity::ArtificialViscosity;
pub use config::{
    ContinuityForm, DensityMethod, InitialDensity, JacobianSource, ShiftingMode, SmoothingLength,
    SphConfig, SphError, DEFAULT_POSITIVITY_FLOOR, DEFAULT_SKIN_FRACTION,
};
pub use eos::EquationOfState;
pub use particles::ParticleSet;
pub use rhs::{Layout, PARALLEL_MIN_PARTICLES};
pub use scene::{build_from_scene, build_scheme, BUFFER_SUPPORTS, DEFAULT_ETA};
pub use thermal_energy::EnergyForm;
pub use walls::{WallSlip, WALL_SUPPORTS};

use super::{Fields, Scheme, Totals};
use crate::kernel::Kernel;
use crate::neighbors::{Domain, NeighborList};
use crate::parallel;
use pmol_integrators::{
    AfterStep, Partition, SemiDiscreteSystem, SparsityPattern, StableStep, SystemError,
};
use rayon::prelude::*;
use rhs::{Properties, Rates, View};

/// Interaction radius = support·max h × this with a variable h, so that a moderate growth of h
/// does not force a new list every step (with a fixed h the radius is support·h: headroom
/// would only add list entries whose terms vanish).
const CUTOFF_HEADROOM: f64 = 1.2;

/// Fixed-point iterations of the initial summation density with variable h.
const INITIAL_H_ITERATIONS: usize = 3;

/// The terms a right-hand side can evaluate, in the order of the counters.
pub const EFFECT_NAMES: [&str; 7] = [
    "pressure_force",
    "summation_density",
    "continuity_density",
    "thermal_energy",
    "artificial_viscosity",
    "viscosity",
    "gravity",
];

/// The SPH scheme in `D` dimensions (see the module documentation).
#[derive(Clone, Debug)]
pub struct SphScheme<const D: usize> {
    config: SphConfig<D>,
    domain: Domain<D>,
    layout: Layout,
    mass: f64,
    moving: usize,
    /// Frozen particles beyond a wall (Adami wall state of `walls.rs`), in index order.
    wall_particles: Vec<usize>,
    /// The velocity the viscous terms see at each frozen particle (`walls.rs`; empty with
    /// [`WallSlip::Frozen`]).
    wall_velocities: Vec<[f64; D]>,
    /// Per wall axis, the distance from the wall face to the nearest wall-particle layer (half
    /// the lattice spacing): a fluid particle this far beyond the face has reached the wall
    /// particles themselves and is reported as having crossed the wall; one within it is
    /// reflected (`walls::reflect_at_faces`).
    wall_gap: [f64; D],
    /// Fluid particles reflected back into the box at a wall face so far
    /// (`walls::reflect_at_faces`).
    wall_reflections: u64,
    particles: ParticleSet<D>,
    h: Vec<f64>,
    neighbors: NeighborList<D>,
    /// Builds of lists that were replaced by a larger interaction radius.
    builds_of_replaced_lists: u64,
    reported_builds: u64,
    properties: Vec<Properties>,
    rates: Vec<Rates<D>>,
    /// Shifting velocities of every particle (empty without particle shifting).
    shifts: Vec<[f64; D]>,
    /// Per neighbour-list entry, the kernel gradient factor of the last shift pass (particle
    /// shifting only; `rhs::fill_shifts`).
    pair_scales: Vec<f64>,
    /// Mirrors and pair terms of the rates pass that evaluates each pair once
    /// (`symmetric.rs`), for the configurations it applies to.
    symmetric: symmetric::SymmetricPairs<D>,
    /// Whether the rates pass may evaluate each pair once ([`Self::set_symmetric_pairs`]).
    symmetric_enabled: bool,
    /// Whether the neighbour list runs its relative-displacement test
    /// ([`NeighborList::needs_rebuild`]; default true).
    relative_neighbor_test: bool,
    scratch: Vec<f64>,
    /// The box-volume ratio s of the last evaluation with s free, and the value s is held at
    /// while the couplings outside the sparsity pattern are frozen (`volume_constraint.rs`).
    volume_ratio: f64,
    frozen_volume_ratio: Option<f64>,
    /// Steps since the last post-step shift and its buffers (`shifting.rs`).
    post_step_shift: shifting::PostStepShift<D>,
    /// Whether `rates` holds the rates of a right-hand side (read by the force condition of
    /// the stable step, `timestep.rs`).
    rates_evaluated: bool,
    effect_counts: Vec<(String, u64)>,
    initial: Vec<f64>,
    /// The positions at the last pattern change reported to the integrator, where the
    /// truncated Jacobian pattern of the analytic Jacobian is drawn (`sparsity.rs`).
    pattern_positions: Vec<[f64; D]>,
    /// Whether an integrator has asked for the Jacobian pattern (`sparsity`): only then does
    /// `after_step` watch how far the particles moved from `pattern_positions`.
    pattern_requested: QueryFlag,
}

/// A flag that a `&self` query sets (the `sparsity` of an integrator) and a clone keeps.
#[derive(Debug, Default)]
struct QueryFlag(std::sync::atomic::AtomicBool);

impl QueryFlag {
    fn set(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    fn get(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl Clone for QueryFlag {
    fn clone(&self) -> Self {
        Self(std::sync::atomic::AtomicBool::new(self.get()))
    }
}

pub type Sph1 = SphScheme<1>;
pub type Sph2 = SphScheme<2>;
pub type Sph3 = SphScheme<3>;

impl<const D: usize> SphScheme<D> {
    /// Checks the configuration and the particles, builds the neighbour list and the initial
    /// smoothing lengths and state (see the module documentation).
    /// Frozen particles beyond a wall are given zero velocity (the wall is at rest).
    pub fn new(config: SphConfig<D>, mut particles: ParticleSet<D>) -> Result<Self, SphError> {
        config.validate()?;
        check_particles(&config, &particles)?;
        if config.volume_constraint && particles.moving != particles.len() {
            return Err(SphError::InconsistentParticleSet(
                "the volume constraint needs a fully periodic box without frozen particles".into(),
            ));
        }
        for i in particles.moving..particles.len() {
            if walls::beyond_wall(
                &particles.positions[i],
                &config.lo,
                &config.hi,
                &config.walls,
            ) {
                particles.velocities[i] = [0.0; D];
            }
        }
        let n = particles.len();
        let layout = Layout {
            particles: n,
            dimension: D,
            continuity: config.density == DensityMethod::Continuity,
            energy: config.eos.has_energy(),
        };
        let h: Vec<f64> = match config.smoothing_length {
            SmoothingLength::Fixed(h) => vec![h; n],
            SmoothingLength::Variable { eta } => particles
                .densities
                .iter()
                .map(|&rho| eta * (particles.mass / rho).powf(1.0 / D as f64))
                .collect(),
        };
        let domain = search_domain(&config, &particles)?;
        // Replaced by `replace_list` below; any admissible radius will do.
        let shortest = domain
            .lengths()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let placeholder = NeighborList::new(domain, 0.25 * shortest, 0.0)?;
        let mut scheme = Self {
            config,
            domain,
            layout,
            mass: particles.mass,
            moving: particles.moving,
            wall_particles: (particles.moving..n)
                .filter(|&i| {
                    walls::beyond_wall(
                        &particles.positions[i],
                        &config.lo,
                        &config.hi,
                        &config.walls,
                    )
                })
                .collect(),
            wall_gap: walls::wall_gaps(&particles, &config.lo, &config.hi, &config.walls),
            wall_reflections: 0,
            wall_velocities: match config.wall_slip {
                WallSlip::Frozen => Vec::new(),
                _ => vec![[0.0; D]; n - particles.moving],
            },
            h,
            neighbors: placeholder,
            builds_of_replaced_lists: 0,
            reported_builds: 0,
            properties: vec![Properties::default(); n],
            rates: vec![Rates::default(); particles.moving],
            shifts: if config.particle_shifting.is_some() {
                vec![[0.0; D]; n]
            } else {
                Vec::new()
            },
            pair_scales: Vec::new(),
            symmetric: Default::default(),
            symmetric_enabled: true,
            relative_neighbor_test: true,
            scratch: vec![0.0; layout.len()],
            rates_evaluated: false,
            post_step_shift: Default::default(),
            volume_ratio: 1.0,
            frozen_volume_ratio: None,
            effect_counts: EFFECT_NAMES.iter().map(|s| (s.to_string(), 0)).collect(),
            initial: Vec::new(),
            pattern_positions: Vec::new(),
            pattern_requested: QueryFlag::default(),
            particles,
        };
        scheme.replace_list()?;
        let mut x = scheme.prescribed_state();
        if let SmoothingLength::Variable { eta } = config.smoothing_length {
            if config.density == DensityMethod::Summation {
                for _ in 0..INITIAL_H_ITERATIONS {
                    scheme.update_smoothing_lengths(&x, eta)?;
                }
            }
        }
        if let (Some(o), InitialDensity::Summation) = (layout.densities(), config.initial_density) {
            // Continuity starts from the summation density of the same particles (seed: both
            // formulations agree when the initial ρ is consistent with eq. 2.6), or from the
            // prescribed one (`InitialDensity::Prescribed`, already in x).
            // With a variable h, the same fixed-point iterations as for summation, so that the
            // state starts with the summation scheme's ρ_i and h_i: one pass leaves ρ_i summed
            // with the h_i of the prescribed density, which at Sod's contact is 8× too wide for
            // the first right particle (Sod, own-h gradient without Ω_i: L1 1.21e-2 → 1.12e-2
            // with three passes).
            let passes = match config.smoothing_length {
                SmoothingLength::Variable { .. } => INITIAL_H_ITERATIONS,
                SmoothingLength::Fixed(_) => 1,
            };
            for _ in 0..passes {
                let summed = scheme.summation_densities(&x)?;
                x[o..o + scheme.moving].copy_from_slice(&summed[..scheme.moving]);
                if let SmoothingLength::Variable { eta } = config.smoothing_length {
                    scheme.update_smoothing_lengths(&x, eta)?;
                }
            }
        }
        if config.jacobian == JacobianSource::Analytic {
            if let Some(gap) = scheme.analytic_jacobian_gap() {
                return Err(SphError::AnalyticJacobianNotCovered(gap));
            }
        }
        scheme.initial = x;
        scheme.reported_builds = scheme.total_builds();
        scheme.pattern_positions = scheme.positions(&scheme.initial).to_vec();
        Ok(scheme)
    }

    pub fn config(&self) -> &SphConfig<D> {
        &self.config
    }

    /// The state at t = 0 (positions, velocities, ρ, u as the layout says).
    pub fn initial_state(&self) -> Vec<f64> {
        self.initial.clone()
    }

    pub fn layout(&self) -> Layout {
        self.layout
    }

    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Particles that move (the others are frozen buffers, indices `moving()..`).
    pub fn moving(&self) -> usize {
        self.moving
    }

    pub fn smoothing_lengths(&self) -> &[f64] {
        &self.h
    }

    pub fn neighbor_list(&self) -> &NeighborList<D> {
        &self.neighbors
    }

    /// The entries (i, j) of the current list's rows of the moving particles with
    /// r_ij < support · max(h_i, h_j) at state x (both directions of a pair): the pairs a
    /// right-hand side interacts, the other entries being the list's skin. For the pair
    /// rates that the benchmarks report; serial, O(entries).
    pub fn interacting_pairs(&self, x: &[f64]) -> usize {
        let view = self.view(&self.neighbors);
        let positions = view.positions(x);
        let support = self.config.kernel.support();
        (0..self.moving)
            .map(|i| {
                self.neighbors
                    .neighbors_of(i)
                    .iter()
                    .filter(|&&j| {
                        let j = j as usize;
                        let dx = self.domain.displacement(&positions[i], &positions[j]);
                        let reach = support * self.h[i].max(self.h[j]);
                        crate::euler::dot(&dx, &dx) < reach * reach
                    })
                    .count()
            })
            .sum()
    }

    /// Sets whether the rates pass evaluates each pair once where the configuration allows it
    /// (`symmetric.rs`; the default), or every pair from both sides as the general gather
    /// pass does. The two agree to round-off; the switch is for comparing them (the tests
    /// and `benches/sph_taylor_green.rs`).
    pub fn set_symmetric_pairs(&mut self, enabled: bool) {
        self.symmetric_enabled = enabled;
    }

    /// Sets whether the neighbour list may keep its rows past Verlet's skin/2 by its
    /// relative-displacement test ([`NeighborList::needs_rebuild`]; the default), or rebuilds
    /// at skin/2. The results do not depend on it, only the number of list builds (and of
    /// implicit solver rebuilds); the switch is for comparing them
    /// (`benches/sph_taylor_green.rs`).
    pub fn set_relative_neighbor_test(&mut self, enabled: bool) {
        self.relative_neighbor_test = enabled;
        self.neighbors.set_relative_test(enabled);
    }

    /// Whether the right-hand side evaluates each pair once: the configuration allows it
    /// (`symmetric::SymmetricPairs::applies`) and [`Self::set_symmetric_pairs`] has not turned
    /// it off.
    pub fn uses_symmetric_pairs(&self) -> bool {
        self.symmetric_enabled && symmetric::SymmetricPairs::applies(&self.view(&self.neighbors))
    }

    /// Neighbour-list builds so far (a measure of search work).
    pub fn total_builds(&self) -> u64 {
        self.builds_of_replaced_lists + self.neighbors.builds()
    }

    /// Fluid particles reflected back into the box at a wall face since construction
    /// (`walls::reflect_at_faces`; each particle counts once per step it was reflected).
    pub fn wall_reflections(&self) -> u64 {
        self.wall_reflections
    }

    /// For each term of [`EFFECT_NAMES`], the number of right-hand-side evaluations in which
    /// it was evaluated. A term the configuration does not enable stays at 0.
    pub fn effect_evaluations(&self) -> &[(String, u64)] {
        &self.effect_counts
    }

    /// [`Self::effect_evaluations`] of the terms the configuration enables only.
    pub fn declared_effect_evaluations(&self) -> Vec<(String, u64)> {
        self.effect_counts
            .iter()
            .zip(self.enabled_effects())
            .filter(|(_, on)| *on)
            .map(|(count, _)| count.clone())
            .collect()
    }

    fn enabled_effects(&self) -> [bool; 7] {
        [
            true,
            self.config.density == DensityMethod::Summation,
            self.config.density == DensityMethod::Continuity,
            self.layout.energy,
            self.config.artificial_viscosity.is_some(),
            self.config.viscosity.is_some(),
            self.config.gravity.is_some(),
        ]
    }

    fn prescribed_state(&self) -> Vec<f64> {
        let p = &self.particles;
        let mut x = vec![0.0; self.layout.len()];
        let v = self.layout.velocities();
        for i in 0..p.len() {
            x[i * D..(i + 1) * D].copy_from_slice(&p.positions[i]);
            x[v + i * D..v + (i + 1) * D].copy_from_slice(&p.velocities[i]);
        }
        if let Some(o) = self.layout.densities() {
            x[o..o + p.len()].copy_from_slice(&p.densities);
        }
        if let (Some(o), EquationOfState::IdealGas { gamma }) =
            (self.layout.energies(), self.config.eos)
        {
            for i in 0..p.len() {
                x[o + i] = p.pressures[i] / ((gamma - 1.0) * p.densities[i]);
            }
        }
        x
    }

    fn view<'a>(&'a self, neighbors: &'a NeighborList<D>) -> View<'a, D> {
        View {
            config: &self.config,
            domain: &self.domain,
            neighbors,
            layout: self.layout,
            mass: self.mass,
            moving: self.moving,
            h: &self.h,
            prescribed_density: &self.particles.densities,
            shifts: &self.shifts,
            wall_velocities: &self.wall_velocities,
        }
    }

    fn positions<'x>(&self, x: &'x [f64]) -> &'x [[f64; D]] {
        x[..self.layout.velocities()].as_chunks::<D>().0
    }

    /// A new list for the current h (radius support·max h·headroom, skin a fixed fraction),
    /// built at the initial positions.
    fn replace_list(&mut self) -> Result<(), SphError> {
        let h_max = self.h.iter().copied().fold(0.0, f64::max);
        let headroom = match self.config.smoothing_length {
            SmoothingLength::Fixed(_) => 1.0,
            SmoothingLength::Variable { .. } => CUTOFF_HEADROOM,
        };
        let cutoff = self.config.kernel.support() * h_max * headroom;
        let positions = if self.initial.is_empty() {
            self.particles.positions.clone()
        } else {
            self.positions(&self.initial).to_vec()
        };
        self.replace_list_at(cutoff, &positions)
    }

    fn replace_list_at(&mut self, cutoff: f64, positions: &[[f64; D]]) -> Result<(), SphError> {
        let mut list = NeighborList::new(self.domain, cutoff, self.config.skin_fraction * cutoff)?;
        list.set_relative_test(self.relative_neighbor_test);
        list.update(positions)?;
        self.builds_of_replaced_lists += self.neighbors.builds();
        self.neighbors = list;
        Ok(())
    }

    /// Summation densities ρ_i = Σ m W(h_i) of the moving particles at x (prescribed for the
    /// frozen ones), with a complete list.
    fn summation_densities(&mut self, x: &[f64]) -> Result<Vec<f64>, SphError> {
        self.neighbors.update_if_needed(self.positions(x))?;
        let view = self.view(&self.neighbors);
        let positions = view.positions_of(x);
        Ok((0..self.layout.particles)
            .map(|i| {
                if i < self.moving {
                    density::summation_density(
                        &self.config.kernel,
                        &self.domain,
                        &self.neighbors,
                        positions,
                        self.mass,
                        self.h[i],
                        i,
                    )
                } else {
                    self.particles.densities[i]
                }
            })
            .collect())
    }

    /// h_i = η (m/ρ_i)^{1/d} for the moving particles from the density at x; a new list when
    /// the interaction radius no longer covers support·max h.
    fn update_smoothing_lengths(&mut self, x: &[f64], eta: f64) -> Result<(), SphError> {
        let rho = match self.layout.densities() {
            Some(o) => x[o..o + self.layout.particles].to_vec(),
            None => self.summation_densities(x)?,
        };
        let mut h_max: f64 = 0.0;
        for (h, &rho) in self.h[..self.moving].iter_mut().zip(&rho) {
            *h = eta * (self.mass / rho).powf(1.0 / D as f64);
            h_max = h_max.max(*h);
        }
        for &h in &self.h[self.moving..] {
            h_max = h_max.max(h);
        }
        let needed = self.config.kernel.support() * h_max;
        if needed > self.neighbors.cutoff() {
            let positions = self.positions(x).to_vec();
            self.replace_list_at(needed * CUTOFF_HEADROOM, &positions)?;
        }
        Ok(())
    }

    /// Pass 1 at state x into the properties buffer, with a complete list. Returns false (and
    /// leaves the buffers) when the positions cannot be binned (non-finite).
    fn evaluate_properties(&mut self, x: &[f64]) -> bool {
        let (positions, _) = x[..self.layout.velocities()].as_chunks::<D>();
        if self.neighbors.update_if_needed(positions).is_err() {
            return false;
        }
        let mut props = std::mem::take(&mut self.properties);
        let mut wall_velocities = std::mem::take(&mut self.wall_velocities);
        let view = self.view(&self.neighbors);
        rhs::fill_properties(&view, x, &mut props);
        walls::fill_wall_properties(
            &view,
            x,
            &mut props,
            &self.wall_particles,
            &mut wall_velocities,
        );
        if self.config.volume_constraint {
            let energies = self
                .layout
                .energies()
                .map(|o| &x[o..o + self.layout.particles]);
            let s = self.frozen_volume_ratio.unwrap_or_else(|| {
                volume_constraint::volume_ratio(&self.config, self.mass, &props)
            });
            self.volume_ratio = s;
            volume_constraint::apply(&self.config, s, energies, &mut props);
        }
        self.properties = props;
        self.wall_velocities = wall_velocities;
        true
    }

    fn check_length(&self, x: &[f64]) {
        assert_eq!(
            x.len(),
            self.layout.len(),
            "state vector length does not match the {} SPH particles",
            self.layout.particles
        );
    }

    /// Densities of every particle at x (fresh list; for output).
    fn densities_for_output(&self, x: &[f64]) -> Vec<f64> {
        let positions = self.positions(x);
        let radius = self.neighbors.cutoff();
        match NeighborList::build(positions, self.domain, radius) {
            Ok(list) => {
                let view = self.view(&list);
                let props: Vec<Properties> = (0..self.layout.particles)
                    .map(|i| view.properties(x, i))
                    .collect();
                let s = if self.config.volume_constraint {
                    volume_constraint::volume_ratio(&self.config, self.mass, &props)
                } else {
                    1.0
                };
                props.iter().map(|p| s * p.rho).collect()
            }
            Err(_) => vec![f64::NAN; self.layout.particles],
        }
    }

    /// Specific internal energy of particle i at density rho.
    fn internal_energy(&self, x: &[f64], rho: f64, i: usize) -> f64 {
        let u = self.layout.energies().map_or(0.0, |o| x[o + i]);
        self.config.eos.internal_energy(rho, u)
    }
}

impl<const D: usize> View<'_, D> {
    fn positions_of<'x>(&self, x: &'x [f64]) -> &'x [[f64; D]] {
        x[..self.layout.velocities()].as_chunks::<D>().0
    }
}

fn check_particles<const D: usize>(
    config: &SphConfig<D>,
    p: &ParticleSet<D>,
) -> Result<(), SphError> {
    if !(p.mass.is_finite() && p.mass > 0.0) {
        return Err(SphError::InvalidMass(p.mass));
    }
    let n = p.positions.len();
    if p.velocities.len() != n || p.densities.len() != n || p.pressures.len() != n {
        return Err(SphError::InconsistentParticleSet(format!(
            "{n} positions, {} velocities, {} densities, {} pressures",
            p.velocities.len(),
            p.densities.len(),
            p.pressures.len()
        )));
    }
    if p.moving == 0 {
        return Err(SphError::EmptyParticleSet);
    }
    if p.moving > n {
        return Err(SphError::InconsistentParticleSet(format!(
            "{} moving particles of {n}",
            p.moving
        )));
    }
    for i in 0..n {
        let bad = if p.positions[i].iter().any(|c| !c.is_finite()) {
            Some(("a position component", f64::NAN))
        } else if p.velocities[i].iter().any(|c| !c.is_finite()) {
            Some(("a velocity component", f64::NAN))
        } else if !(p.densities[i].is_finite() && p.densities[i] > 0.0) {
            Some(("density", p.densities[i]))
        } else if !(p.pressures[i].is_finite()
            && (p.pressures[i] >= 0.0 || !config.eos.has_energy()))
        {
            Some(("pressure", p.pressures[i]))
        } else {
            None
        };
        if let Some((quantity, value)) = bad {
            return Err(SphError::NonPhysicalParticle {
                index: i,
                quantity,
                value,
            });
        }
        for axis in 0..D {
            if (config.periodic[axis] || (config.walls[axis] && i < p.moving))
                && !(config.lo[axis] <= p.positions[i][axis]
                    && p.positions[i][axis] < config.hi[axis])
            {
                return Err(SphError::NonPhysicalParticle {
                    index: i,
                    quantity: "a position outside the periodic or walled box",
                    value: p.positions[i][axis],
                });
            }
        }
    }
    Ok(())
}

/// The box of the neighbour search: the configured box on periodic axes; on open axes the box
/// grown to hold every particle (buffers lie outside the physical box).
fn search_domain<const D: usize>(
    config: &SphConfig<D>,
    p: &ParticleSet<D>,
) -> Result<Domain<D>, SphError> {
    let mut lo = config.lo;
    let mut hi = config.hi;
    for axis in 0..D {
        if !config.periodic[axis] {
            for x in &p.positions {
                lo[axis] = lo[axis].min(x[axis]);
                hi[axis] = hi[axis].max(x[axis]);
            }
            let pad = 1e-9 * (hi[axis] - lo[axis]);
            lo[axis] -= pad;
            hi[axis] += pad;
        }
    }
    Ok(Domain::new(lo, hi, config.periodic)?)
}

impl<const D: usize> SemiDiscreteSystem for SphScheme<D> {
    fn len(&self) -> usize {
        self.layout.len()
    }

    /// The two passes of `rhs.rs`. Trial states with ρ or u below the floor are evaluated with
    /// the floor; positions that cannot be binned (non-finite) give a NaN derivative.
    ///
    /// Panics if `x` or `dxdt` does not have [`len`](Self::len) components.
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.check_length(x);
        self.check_length(dxdt);
        if !self.evaluate_properties(x) {
            dxdt.fill(f64::NAN);
            return;
        }
        let mut rates = std::mem::take(&mut self.rates);
        if self.config.transport_shifting().is_some() {
            // One kernel evaluation per list entry: the shift pass caches the gradient factors
            // that the rates pass (which needs every δv_j) reads back.
            let mut shifts = std::mem::take(&mut self.shifts);
            let mut scales = std::mem::take(&mut self.pair_scales);
            scales.resize(self.neighbors.neighbors().len(), f64::NAN);
            let view = self.view(&self.neighbors);
            rhs::fill_shifts(&view, x, &self.properties, &mut shifts, &mut scales);
            self.shifts = shifts;
            let view = self.view(&self.neighbors);
            rhs::fill_rates_cached(&view, x, &self.properties, &scales, &mut rates);
            self.pair_scales = scales;
        } else {
            let mut symmetric = std::mem::take(&mut self.symmetric);
            let view = self.view(&self.neighbors);
            if self.symmetric_enabled && symmetric::SymmetricPairs::applies(&view) {
                rhs::fill_rates_symmetric(&view, x, &self.properties, &mut symmetric, &mut rates);
            } else {
                rhs::fill_rates(&view, x, &self.properties, &mut rates);
            }
            self.symmetric = symmetric;
        }
        let shifting = self.config.transport_shifting().is_some();
        rhs::write_derivative(self.layout, self.moving, shifting, x, &rates, dxdt);
        particles::drift_frozen(self.layout, self.moving, x, dxdt);
        self.rates = rates;
        self.rates_evaluated = true;
        let enabled = self.enabled_effects();
        for (count, on) in self.effect_counts.iter_mut().zip(enabled) {
            if on {
                count.1 += 1;
            }
        }
    }

    fn stable_step(&mut self, t: f64, x: &[f64]) -> Option<StableStep> {
        Some(self.stable_step_at(t, x))
    }

    fn sparsity(&self) -> Option<SparsityPattern> {
        self.sparsity_pattern().ok()
    }

    /// The analytic Jacobian of `jacobian.rs` when it covers the configuration
    /// ([`SphScheme::analytic_jacobian_gap`]), else `false` (coloured finite differences).
    fn jacobian_values(
        &mut self,
        t: f64,
        x: &[f64],
        pattern: &SparsityPattern,
        values: &mut [f64],
    ) -> bool {
        self.fill_jacobian_values(t, x, pattern, values)
    }

    /// Holds the box-volume ratio s of the volume constraint, the one coupling of every particle
    /// to every other, at its value of the last free evaluation (`volume_constraint.rs`). The
    /// other coupling outside the pattern, shifting's two-hop one (`sparsity.rs`), stays free.
    fn freeze_couplings_outside_pattern(&mut self, frozen: bool) {
        self.frozen_volume_ratio = frozen.then_some(self.volume_ratio);
    }

    /// Positions drift with the velocities (seed eq. 2.4); none with particle shifting as a
    /// transport velocity, whose positions drift with v + δv (`shifting.rs`).
    fn partition(&self) -> Option<Partition> {
        if self.config.transport_shifting().is_some() {
            return None;
        }
        let v = self.layout.velocities();
        Some(Partition {
            drift: 0..v,
            velocity: v..2 * v,
        })
    }

    /// Wraps periodic positions that are more than half a period outside the box and reflects
    /// fluid particles found between a wall face and the first wall layer back into the box
    /// (either: `state_modified`), rejects non-finite states and, for the moving particles, ρ ≤ 0 or
    /// u < 0 of the state (naming particle, position and time); applies post-step particle
    /// shifting when due (`shifting.rs`, then `state_modified`); updates a variable h; rebuilds
    /// the neighbour list if due and reports `sparsity_changed` when it was rebuilt since the
    /// last report (also by a right-hand side) or the Jacobian pattern is due to be redrawn
    /// (module documentation).
    fn after_step(&mut self, t: f64, dt: f64, x: &mut [f64]) -> Result<AfterStep, SystemError> {
        let mut after = AfterStep::default();
        let config = &self.config;
        // Wraps a position back into the box on periodic axes once it is half a box out;
        // whether it did.
        let wrap = |position: &mut [f64]| {
            let mut wrapped = false;
            for (axis, c) in position.iter_mut().enumerate() {
                let (lo, hi) = (config.lo[axis], config.hi[axis]);
                let length = hi - lo;
                if config.periodic[axis] && (*c < lo - 0.5 * length || *c >= hi + 0.5 * length) {
                    *c -= length * ((*c - lo) / length).floor();
                    wrapped = true;
                }
            }
            wrapped
        };
        let positions = &mut x[..self.moving * D];
        after.state_modified = if self.moving >= PARALLEL_MIN_PARTICLES {
            positions
                .par_chunks_mut(D)
                .with_min_len(parallel::ITEMS_PER_TASK)
                .map(wrap)
                .reduce(|| false, |a, b| a || b)
        } else {
            // Every position is wrapped (no short circuit).
            let mut wrapped = false;
            for position in positions.chunks_mut(D) {
                wrapped |= wrap(position);
            }
            wrapped
        };
        if config.walls.contains(&true) {
            let (positions, rest) = x.split_at_mut(self.layout.velocities());
            let reflected = walls::reflect_at_faces(
                &mut positions[..self.moving * D],
                &mut rest[..self.moving * D],
                &config.lo,
                &config.hi,
                &config.walls,
                &self.wall_gap,
            );
            if reflected > 0 {
                self.wall_reflections += reflected as u64;
                after.state_modified = true;
            }
        }
        // The first particle with a non-finite position, a density ≤ 0 or u < 0, or beyond
        // a wall (the first, so the message does not depend on the thread count).
        let x_now: &[f64] = x;
        let (layout, wall_gap) = (self.layout, &self.wall_gap);
        let check = |i: usize| -> Option<String> {
            let position = &x_now[i * D..(i + 1) * D];
            let bad = if position.iter().any(|c| !c.is_finite()) {
                Some(("position", f64::NAN))
            } else {
                let rho = layout.densities().map(|o| x_now[o + i]);
                let u = layout.energies().map(|o| x_now[o + i]);
                match (rho, u) {
                    (Some(r), _) if r.is_nan() || r <= 0.0 => Some(("density", r)),
                    (_, Some(u)) if u.is_nan() || u < 0.0 => Some((
                        match config.energy_form {
                            EnergyForm::Symmetric => {
                                "specific internal energy (the symmetric energy equation can \
                                 cool a particle next to a much higher pressure below zero, \
                                 e.g. at a pressure jump of 10⁵; scheme.energy = \"one_sided\" \
                                 keeps u > 0 there)"
                            }
                            EnergyForm::OneSided => "specific internal energy",
                        },
                        u,
                    )),
                    _ => None,
                }
            };
            if let Some((quantity, value)) = bad {
                return Some(format!(
                    "SPH particle {i} at {position:?} has {quantity} = {value:e} at t = {t:.6e}"
                ));
            }
            (0..D)
                .find(|&k| {
                    let gap = wall_gap[k];
                    config.walls[k]
                        && !(config.lo[k] - gap < position[k] && position[k] < config.hi[k] + gap)
                })
                .map(|axis| {
                    format!(
                        "SPH particle {i} at {position:?} crossed the wall on axis {axis} \
                         (box [{}, {}], first wall-particle layer {:e} beyond) at t = {t:.6e}",
                        config.lo[axis], config.hi[axis], wall_gap[axis]
                    )
                })
        };
        let first_bad = parallel::reduce_ranges(
            self.moving,
            parallel::ITEMS_PER_TASK,
            None,
            |range| range.into_iter().find_map(|i| check(i).map(|e| (i, e))),
            |a: Option<(usize, String)>, b| match (a, b) {
                (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
                (a, b) => a.or(b),
            },
        );
        if let Some((_, message)) = first_bad {
            return Err(SystemError(message));
        }
        if self
            .shift_after_step(dt, x)
            .map_err(|e| SystemError(format!("at t = {t:.6e}: {}", e.0)))?
        {
            after.state_modified = true;
        }
        if let SmoothingLength::Variable { eta } = self.config.smoothing_length {
            self.update_smoothing_lengths(x, eta)
                .map_err(|e| SystemError(format!("at t = {t:.6e}: {e}")))?;
        }
        let (positions, _) = x[..self.layout.velocities()].as_chunks::<D>();
        self.neighbors
            .update_if_needed(positions)
            .map_err(|e| SystemError(format!("neighbour search at t = {t:.6e}: {e}")))?;
        let builds = self.total_builds();
        // The truncated pattern of the analytic Jacobian is drawn at `pattern_positions`, so
        // it is redrawn when a particle has moved half the skin from there (Verlet's test), as
        // when every list build came at that test: the list's relative test keeps the rows
        // complete for longer, while the pattern's pairs drift by up to the whole skin (at
        // 25², Ma = 0.003, t = 0.1, with the pattern redrawn only at list builds BDF took 298
        // steps and 278 LUs against 134 and 92, `taylor_green_low_mach`).
        let pattern_moved =
            self.pattern_requested.get() && self.pattern_positions.len() == positions.len() && {
                let limit_squared = 0.25 * self.neighbors.skin() * self.neighbors.skin();
                positions
                    .iter()
                    .zip(&self.pattern_positions)
                    .any(|(now, then)| {
                        let d = self.domain.displacement(now, then);
                        crate::euler::dot(&d, &d) > limit_squared
                    })
            };
        after.sparsity_changed = builds != self.reported_builds || pattern_moved;
        self.reported_builds = builds;
        if after.sparsity_changed {
            self.pattern_positions.clear();
            self.pattern_positions.extend_from_slice(positions);
        }
        Ok(after)
    }
}

impl<const D: usize> Scheme for SphScheme<D> {
    fn dimension(&self) -> usize {
        D
    }

    /// The declared effects' counters of [`SphScheme::effect_evaluations`] (the others are
    /// absent, not 0).
    fn effect_evaluations(&self) -> Vec<(String, u64)> {
        self.declared_effect_evaluations()
    }

    fn state_corrections(&self) -> Vec<(String, u64)> {
        if self.config.walls.contains(&true) {
            vec![("wall_reflections".to_string(), self.wall_reflections)]
        } else {
            Vec::new()
        }
    }

    fn kind(&self) -> &'static str {
        "sph"
    }

    /// The moving particles only (buffer particles are not part of the solution): positions
    /// (wrapped into the box on periodic axes), volume m/ρ_i, ρ_i, v_i, P_i, u_i.
    fn fields(&self, x: &[f64]) -> Fields {
        let rho = self.densities_for_output(x);
        let n = self.moving;
        let v = self.layout.velocities();
        let mut fields = Fields {
            dimension: D,
            position: Vec::with_capacity(n * D),
            volume: Vec::with_capacity(n),
            rho: Vec::with_capacity(n),
            velocity: x[v..v + n * D].to_vec(),
            p: Vec::with_capacity(n),
            e: Vec::with_capacity(n),
            extras: vec![("h".to_string(), self.h[..n].to_vec())],
        };
        for (i, &rho_i) in rho.iter().enumerate().take(n) {
            for axis in 0..D {
                let mut c = x[i * D + axis];
                if self.config.periodic[axis] {
                    let (lo, hi) = (self.config.lo[axis], self.config.hi[axis]);
                    c -= (hi - lo) * ((c - lo) / (hi - lo)).floor();
                }
                fields.position.push(c);
            }
            let u = self.layout.energies().map_or(0.0, |o| x[o + i]);
            fields.volume.push(self.mass / rho_i);
            fields.rho.push(rho_i);
            fields
                .p
                .push(self.config.eos.pressure(rho_i, u) + self.config.background_pressure);
            fields.e.push(self.internal_energy(x, rho_i, i));
        }
        fields
    }

    /// Σ m, Σ m v_i, Σ m (½|v_i|² + u_i) over the moving particles, in index order.
    fn totals(&self, x: &[f64]) -> Totals {
        let rho = self.densities_for_output(x);
        let v = self.layout.velocities();
        let mut totals = Totals::default();
        for i in 0..self.moving {
            let velocity = &x[v + i * D..v + (i + 1) * D];
            totals.mass += self.mass;
            let mut speed2 = 0.0;
            for (k, c) in velocity.iter().enumerate() {
                totals.momentum[k] += self.mass * c;
                speed2 += c * c;
            }
            totals.energy += self.mass * (0.5 * speed2 + self.internal_energy(x, rho[i], i));
        }
        totals
    }

    fn active_effects(&self) -> Vec<String> {
        let mut effects = vec![
            "inviscid_flux".to_string(),
            format!("eos = {}", self.config.eos.name()),
            match (self.config.density, self.config.continuity_form) {
                (DensityMethod::Continuity, ContinuityForm::Volume) => {
                    "density = continuity_volume".to_string()
                }
                (density, _) => format!("density = {}", density.name()),
            },
        ];
        if self.layout.energy {
            effects.push(format!(
                "thermal_energy ({})",
                self.config.energy_form.name()
            ));
        }
        if self.config.artificial_viscosity.is_some() {
            effects.push("artificial_viscosity".to_string());
        }
        if self.config.viscosity.is_some() {
            effects.push("viscosity".to_string());
        }
        if self.config.gravity.is_some() {
            effects.push("gravity".to_string());
        }
        if self.config.density_diffusion.is_some() {
            effects.push("density_diffusion".to_string());
        }
        if self.config.particle_shifting.is_some() {
            effects.push("particle_shifting".to_string());
        }
        if self.config.wall_slip != WallSlip::Frozen && self.config.walls.contains(&true) {
            effects.push(format!("wall_slip = {}", self.config.wall_slip.name()));
        }
        effects
    }

    fn state_layout(&self) -> Vec<(String, usize)> {
        let n = self.layout.particles;
        let mut layout = vec![
            ("positions (particle-major)".to_string(), n * D),
            ("velocities (particle-major)".to_string(), n * D),
        ];
        if self.layout.continuity {
            layout.push(("rho".to_string(), n));
        }
        if self.layout.energy {
            layout.push(("u (specific internal energy)".to_string(), n));
        }
        layout
    }
}
