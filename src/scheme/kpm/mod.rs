//! Kinetic particle methods (seed sec. 4, eqs. 4.1–4.6) in one space dimension with 1, 2 or 3
//! velocity components.
//!
//! The gas is a set of n particles (xᵢ, vᵢ) of equal mass m in phase space, the particle
//! approximation f ≈ m Σᵢ δ(x − xᵢ) δ(v − vᵢ) of the kinetic density of the Boltzmann equation
//! (seed eq. 4.1); vᵢ has d = `scheme.velocity_components` components (default 1), of which the
//! first streams along x. A step of the splitting is
//!
//! 1. free streaming, seed eq. 4.5: ẋᵢ = vᵢ, v̇ᵢ = 0 — the semi-discrete system that the chosen
//!    integrator advances (every explicit method is exact on it; adaptive diffsol methods are
//!    restarted after every projection, which the driver does when `state_modified` is set);
//! 2. the collision operator T of the space-homogeneous equation (seed eq. 4.6) as the
//!    [`after_step`](SemiDiscreteSystem::after_step) operator: with `projection` (ε → 0) every
//!    particle is resampled from the local equilibrium whose ρ, u, E come from the interpolation
//!    (seed eq. 4.4, or cell sums); with `bgk` each particle with probability 1 − e^{−Δt/ε};
//!    with `dsmc` Bird's no-time-counter binary collisions of hard-sphere or VHS molecules
//!    ([`dsmc`]); with `none` not at all (free molecular flow).
//!
//! The equilibrium is one of the shape functions of [`Equilibrium`] (Maxwellian, Kaniel,
//! three-delta), applied to each velocity component; γ < (d + 2)/d is realised with an internal
//! energy per particle ([`realisation`]; dsmc refuses internal energy). The
//! resampling is moment-matched per interpolation cell ([`sampling`]), so the projection
//! conserves mass, momentum and energy to round-off. Random numbers come from a counter-based
//! generator keyed by (seed, step, particle) ([`rng`]): the same seed gives the same bits on
//! any number of threads.
//!
//! | concept | file |
//! | --- | --- |
//! | configuration and errors | `config.rs` |
//! | shape functions f* and their moments | `equilibrium.rs` |
//! | realisation of moments (Euler with internal energy, Burgers) | `realisation.rs` |
//! | counter-based random numbers | `rng.rs` |
//! | moment-matched resampling | `sampling.rs` |
//! | cells, bins, cell sums and kernel interpolation (eq. 4.4) | `interpolation.rs` |
//! | the projection / BGK resampling operator | `projection.rs` |
//! | collision models | `collisions.rs` |
//! | Bird's DSMC (NTC, hard sphere / VHS) | `dsmc.rs` |
//! | transmissive (buffer), periodic and wall ends | `boundary.rs` |
//! | exact free molecular Riemann solution | `free_molecular.rs` |
//! | the scalar law: Burgers' equation | `burgers.rs` |
//! | scene coupling | `scene.rs` |
//!
//!
//! # Example
//!
//! ```
//! use pmol::euler::Primitive;
//! use pmol::scheme::kpm::{Collisions, Equilibrium, Interpolation, KpmBoundary, KpmConfig, KpmScheme};
//! use pmol_integrators::{run, Method, RunConfig, StepControl};
//!
//! let config = KpmConfig {
//!     lo: 0.0, hi: 1.0, resolution: 50, particles: 20_000, gamma: 1.4,
//!     velocity_components: 1, equilibrium: Equilibrium::Kaniel, collisions: Collisions::Projection,
//!     interpolation: Interpolation::Cells,
//!     boundary: KpmBoundary::Transmissive { buffer_cells: 25 }, seed: 1,
//! };
//! let sod = |x: f64| if x < 0.5 {
//!     Primitive { rho: 1.0, velocity: [0.0], p: 1.0 }
//! } else {
//!     Primitive { rho: 0.125, velocity: [0.0], p: 0.1 }
//! };
//! let (mut scheme, mut x) = KpmScheme::new(config, sod)?;
//! let cfg = RunConfig::new(Method::ModifiedEuler, StepControl::Cfl { courant: 0.5 }, 0.0, 0.1);
//! run(&mut scheme, &mut x, &cfg, &mut ())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod boundary;
pub mod burgers;
mod collisions;
mod config;
pub mod dsmc;
pub mod equilibrium;
pub mod free_molecular;
pub mod interpolation;
mod projection;
pub mod realisation;
pub mod rng;
pub mod sampling;
mod scene;

pub use boundary::KpmBoundary;
pub use collisions::{Collisions, CollisionsError};
pub use config::{KpmConfig, KpmError};
pub use equilibrium::Equilibrium;
pub use interpolation::Interpolation;
pub use projection::{Projection, ProjectionContext, Target};
pub use scene::build_from_scene;

use std::ops::Range;

use rayon::prelude::*;

use super::{Fields, Scheme, Totals};
use crate::euler::Primitive;
use dsmc::{CollisionRate, Dsmc, DsmcStep};
use interpolation::{cell_sums, kernel_fields, Bins, CellFields, CellGrid};
use pmol_integrators::{AfterStep, Partition, SemiDiscreteSystem, StableStep, SystemError};
use realisation::EulerRealisation;
use rng::CounterRng;

/// The step counter used for the draws of the initial state (distinct from every time step).
const INITIAL_STEP: u64 = u64::MAX;

/// The 1D kinetic particle method (module documentation).
///
/// State vector: positions x₀…x_{n−1}, then the d velocity components component by component
/// (all vₓ, then all v_y, then all v_z), then (for K > 0) the internal energies per unit mass
/// ε₀…ε_{n−1}.
#[derive(Clone, Debug)]
pub struct KpmScheme {
    config: KpmConfig,
    realisation: EulerRealisation,
    grid: CellGrid,
    /// The cells of `grid` inside [lo, hi] (the others are buffers).
    domain_cells: Range<usize>,
    particle_mass: f64,
    projection: Projection,
    dsmc: Dsmc,
    steps: u64,
    resampled: u64,
    dsmc_totals: DsmcStep,
    particle_dumps: bool,
}

impl KpmScheme {
    /// Builds the scheme and its initial state: particles of equal mass placed at the mass
    /// quantiles (i + ½)m of the initial density (piecewise constant per interpolation cell,
    /// inverted linearly within a cell), velocities drawn from the equilibrium of the cell's
    /// initial state and moment-matched to its u and e.
    pub fn new<F>(config: KpmConfig, initial: F) -> Result<(Self, Vec<f64>), KpmError>
    where
        F: Fn(f64) -> Primitive<1>,
    {
        config.validate()?;
        let realisation = EulerRealisation::with_components(
            config.equilibrium,
            config.gamma,
            config.velocity_components,
        )
        .map_err(KpmError::InvalidGamma)?;
        let cells = config.domain_cells();
        let spacing = (config.hi - config.lo) / cells as f64;
        let buffer = config.buffer_cells();
        let grid = CellGrid {
            lo: config.lo - buffer as f64 * spacing,
            spacing,
            cells: cells + 2 * buffer,
            periodic: config.boundary == KpmBoundary::Periodic,
        };
        let mut target = CellFields::default();
        for c in 0..grid.cells {
            let centre = grid.centre(c);
            let w = initial(centre);
            let problem = crate::euler::first_unphysical(&w);
            if let Some((quantity, value)) = problem {
                return Err(KpmError::NonPhysicalInitialState {
                    cell: c,
                    position: centre,
                    quantity,
                    value,
                });
            }
            target.rho.push(w.rho);
            target.velocity.push(w.velocity[0]);
            target.transverse.push([0.0; 2]);
            target.thermal.push(w.p / ((config.gamma - 1.0) * w.rho));
        }
        let total_mass: f64 = target.rho.iter().map(|r| r * spacing).sum();
        let n = config.particles;
        let particle_mass = total_mass / n as f64;
        let components = Self::components_of(realisation);
        let mut state = vec![0.0; components * n];
        // Mass quantiles.
        let mut cell = 0;
        let mut mass_below = 0.0;
        for (i, x) in state[..n].iter_mut().enumerate() {
            let s = (i as f64 + 0.5) * particle_mass;
            while cell + 1 < grid.cells && s > mass_below + target.rho[cell] * spacing {
                mass_below += target.rho[cell] * spacing;
                cell += 1;
            }
            let inside = ((s - mass_below) / (target.rho[cell] * spacing)).clamp(0.0, 1.0);
            *x = grid.lo + (cell as f64 + inside) * spacing;
        }
        let mut scheme = Self {
            config,
            realisation,
            grid,
            domain_cells: buffer..buffer + cells,
            particle_mass,
            projection: Projection::default(),
            dsmc: Dsmc::default(),
            steps: 0,
            resampled: 0,
            dsmc_totals: DsmcStep::default(),
            particle_dumps: false,
        };
        let ctx = scheme.context();
        let (position, rest) = state.split_at_mut(n);
        let (velocity, internal) = rest.split_at_mut(realisation.velocity_components * n);
        scheme.projection.apply(
            &ctx,
            INITIAL_STEP,
            1.0,
            Target::Fields(&target),
            position,
            velocity,
            internal,
        );
        Ok((scheme, state))
    }

    pub fn config(&self) -> &KpmConfig {
        &self.config
    }

    pub fn realisation(&self) -> EulerRealisation {
        self.realisation
    }

    /// The interpolation cells, buffers included.
    pub fn grid(&self) -> &CellGrid {
        &self.grid
    }

    pub fn particle_mass(&self) -> f64 {
        self.particle_mass
    }

    /// Number of particle resamplings (projection, BGK collisions) so far.
    pub fn resampled(&self) -> u64 {
        self.resampled
    }

    /// DSMC candidate pairs and accepted binary collisions so far.
    pub fn dsmc_totals(&self) -> DsmcStep {
        self.dsmc_totals
    }

    /// Makes [`Scheme::particle_dump`] return the particles (scene key `scheme.particle_dumps`).
    pub fn with_particle_dumps(mut self, on: bool) -> Self {
        self.particle_dumps = on;
        self
    }

    /// d, the velocity components per particle.
    pub fn velocity_components(&self) -> usize {
        self.realisation.velocity_components
    }

    /// State components per particle: x, d velocity components, ε when K > 0.
    fn components_of(realisation: EulerRealisation) -> usize {
        1 + realisation.velocity_components + usize::from(realisation.internal_dof > 0.0)
    }

    fn particles(&self) -> usize {
        self.config.particles
    }

    fn context(&self) -> ProjectionContext {
        ProjectionContext {
            grid: self.grid,
            particle_mass: self.particle_mass,
            realisation: self.realisation,
            interpolation: self.config.interpolation,
            rng: CounterRng::new(self.config.seed),
        }
    }

    /// Positions, velocities (d components, component-major) and internal energies.
    pub fn split<'a>(&self, x: &'a [f64]) -> (&'a [f64], &'a [f64], &'a [f64]) {
        let n = self.particles();
        let (position, rest) = x.split_at(n);
        let (velocity, internal) = rest.split_at(self.velocity_components() * n);
        (position, velocity, internal)
    }

    /// ρ, u and e on every interpolation cell (buffers included) with the scene's
    /// interpolation, and the particle count per cell.
    pub fn cell_fields(&self, x: &[f64]) -> (CellFields, Vec<usize>) {
        let (position, velocity, internal) = self.split(x);
        let mut bins = Bins::default();
        bins.rebuild(&self.grid, position);
        let mut fields = CellFields::default();
        match self.config.interpolation {
            Interpolation::Cells => cell_sums(
                &self.grid,
                &bins,
                self.particle_mass,
                velocity,
                self.velocity_components(),
                internal,
                &mut fields,
            ),
            Interpolation::Kernel(kernel) => kernel_fields(
                &self.grid,
                &bins,
                kernel,
                self.particle_mass,
                position,
                velocity,
                self.velocity_components(),
                internal,
                &mut fields,
            ),
        }
        let counts = (0..self.grid.cells)
            .map(|c| bins.members(c).len())
            .collect();
        (fields, counts)
    }
}

impl SemiDiscreteSystem for KpmScheme {
    fn len(&self) -> usize {
        Self::components_of(self.realisation) * self.particles()
    }

    /// Free streaming, seed eq. 4.5: d xᵢ/dt = vₓᵢ, d vᵢ/dt = 0, d εᵢ/dt = 0.
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        let n = self.particles();
        dxdt[..n].copy_from_slice(&x[n..2 * n]);
        dxdt[n..].fill(0.0);
    }

    /// Δx / maxᵢ |vᵢ|: no particle crosses more than one interpolation cell per step. Particles
    /// that have left a transmissive buffer are included (a conservative bound).
    fn stable_step(&mut self, _t: f64, x: &[f64]) -> Option<StableStep> {
        let n = self.particles();
        let fastest = x[n..2 * n]
            .par_iter()
            .map(|v| v.abs())
            .reduce(|| 0.0, f64::max);
        Some(StableStep {
            dt: self.grid.spacing / fastest.max(f64::MIN_POSITIVE),
            limited_by: "cfl",
        })
    }

    fn partition(&self) -> Option<Partition> {
        let n = self.particles();
        Some(Partition {
            drift: 0..n,
            velocity: n..2 * n,
        })
    }

    /// The ends (`boundary.rs`), then the collision step (`collisions.rs`, `projection.rs`).
    fn after_step(&mut self, _t: f64, dt: f64, x: &mut [f64]) -> Result<AfterStep, SystemError> {
        let n = self.particles();
        let d = self.velocity_components();
        let (position, rest) = x.split_at_mut(n);
        let (velocity, internal) = rest.split_at_mut(d * n);
        let moved = self
            .config
            .boundary
            .apply(self.config.lo, self.config.hi, position, velocity);
        self.steps += 1;
        let probability = self.config.collisions.resampling_probability(dt);
        let mut resampled = 0;
        if probability > 0.0 {
            let ctx = self.context();
            resampled = self.projection.apply(
                &ctx,
                self.steps,
                probability,
                Target::OwnMoments,
                position,
                velocity,
                internal,
            );
        }
        self.resampled += resampled as u64;
        let mut collided = 0;
        if let Collisions::Dsmc { knudsen, molecule } = self.config.collisions {
            let rate = CollisionRate::new(knudsen, molecule, d);
            let step = self.dsmc.apply(
                rate,
                &self.grid,
                self.particle_mass,
                CounterRng::new(self.config.seed),
                self.steps,
                dt,
                position,
                velocity,
            );
            collided = step.collisions;
            self.dsmc_totals = self.dsmc_totals + step;
        }
        Ok(AfterStep {
            state_modified: moved || resampled > 0 || collided > 0,
            sparsity_changed: false,
        })
    }
}

impl Scheme for KpmScheme {
    fn dimension(&self) -> usize {
        1
    }

    fn kind(&self) -> &'static str {
        "kpm"
    }

    /// One row per interpolation cell of [lo, hi]: centre, Δx, ρ, u, p = ρT with
    /// T = e/((1 + K)/2), e; extra column `particles` (count in the cell).
    fn fields(&self, x: &[f64]) -> Fields {
        let (cells, counts) = self.cell_fields(x);
        let range = self.domain_cells.clone();
        let factor = self.realisation.thermal_factor();
        Fields {
            dimension: 1,
            position: range.clone().map(|c| self.grid.centre(c)).collect(),
            volume: vec![self.grid.spacing; range.len()],
            rho: cells.rho[range.clone()].to_vec(),
            velocity: cells.velocity[range.clone()].to_vec(),
            p: range
                .clone()
                .map(|c| cells.rho[c] * cells.thermal[c] / factor)
                .collect(),
            e: cells.thermal[range.clone()].to_vec(),
            extras: vec![(
                "particles".to_string(),
                counts[range].iter().map(|&c| c as f64).collect(),
            )],
        }
    }

    /// Σ m, Σ m v (each of the d components), Σ m (|v|²/2 + ε) over every particle (buffers
    /// and escaped particles included: these are the quantities the collisions conserve).
    fn totals(&self, x: &[f64]) -> Totals {
        let (_, velocity, internal) = self.split(x);
        let n = self.particles();
        let d = self.velocity_components();
        let m = self.particle_mass;
        let mut totals = Totals::default();
        for i in 0..n {
            let v = velocity[i];
            let mut kinetic = 0.5 * v * v;
            totals.momentum[0] += m * v;
            for k in 1..d {
                let vk = velocity[k * n + i];
                totals.momentum[k] += m * vk;
                kinetic += 0.5 * vk * vk;
            }
            totals.mass += m;
            totals.energy += m * (kinetic + interpolation::internal_energy(internal, i));
        }
        totals
    }

    fn active_effects(&self) -> Vec<String> {
        let c = &self.config;
        let mut effects = vec![
            "free_streaming".to_string(),
            format!("collisions = {}", c.collisions.name()),
        ];
        match c.collisions {
            Collisions::Bgk { knudsen } => effects.push(format!("knudsen = {knudsen}")),
            Collisions::Dsmc { knudsen, molecule } => {
                effects.push(format!("knudsen = {knudsen}"));
                effects.push(format!("molecule = {}", molecule.name()));
            }
            _ => {}
        }
        effects.push(format!("velocity_components = {}", c.velocity_components));
        effects.extend([
            format!("equilibrium = {}", c.equilibrium),
            format!(
                "eos = ideal_gas (gamma = {}, {:.4} internal degrees of freedom)",
                c.gamma, self.realisation.internal_dof
            ),
            format!("interpolation = {}", c.interpolation.name()),
            match c.boundary {
                KpmBoundary::Transmissive { buffer_cells } => {
                    format!("boundary = transmissive (buffers of {buffer_cells} cells)")
                }
                other => format!("boundary = {}", other.name()),
            },
            format!("particles = {}", c.particles),
            format!("seed = {}", c.seed),
        ]);
        effects
    }

    /// `x,v_x[,v_y,v_z][,internal_energy],weight`: one row per particle (buffers and escaped
    /// particles included), weight = the particle mass.
    fn particle_dump(&self, x: &[f64]) -> Option<String> {
        if !self.particle_dumps {
            return None;
        }
        let (position, velocity, internal) = self.split(x);
        let (n, d) = (self.particles(), self.velocity_components());
        let mut text = String::from(match d {
            1 => "x,v_x",
            2 => "x,v_x,v_y",
            _ => "x,v_x,v_y,v_z",
        });
        if !internal.is_empty() {
            text.push_str(",internal_energy");
        }
        text.push_str(",weight\n");
        for i in 0..n {
            use std::fmt::Write;
            let _ = write!(text, "{:e}", position[i]);
            for k in 0..d {
                let _ = write!(text, ",{:e}", velocity[k * n + i]);
            }
            if !internal.is_empty() {
                let _ = write!(text, ",{:e}", internal[i]);
            }
            let _ = writeln!(text, ",{:e}", self.particle_mass);
        }
        Some(text)
    }

    fn state_layout(&self) -> Vec<(String, usize)> {
        let n = self.particles();
        let mut layout = vec![("positions x_i".to_string(), n)];
        match self.velocity_components() {
            1 => layout.push(("velocities v_i".to_string(), n)),
            d => {
                for axis in ["x", "y", "z"].iter().take(d) {
                    layout.push((format!("velocities v_{axis},i"), n));
                }
            }
        }
        if self.realisation.internal_dof > 0.0 {
            layout.push(("internal energies eps_i".to_string(), n));
        }
        layout
    }
}
