//! What an SPH run is: the box and its periodic axes, the kernel, how density is obtained, the
//! equation of state, the smoothing length and the optional effects, checked once.

use super::artificial_viscosity::ArtificialViscosity;
use super::eos::EquationOfState;
use super::thermal_energy::EnergyForm;
use super::walls::WallSlip;
use crate::kernel::KernelKind;
use crate::neighbors::NeighborError;
use std::fmt;

/// Default clamp for density and internal energy inside the right-hand side (see
/// [`SphConfig::positivity_floor`]).
pub const DEFAULT_POSITIVITY_FLOOR: f64 = 1e-12;

/// Default Verlet skin of the neighbour list as a fraction of the interaction radius.
pub const DEFAULT_SKIN_FRACTION: f64 = 0.25;

/// How the particle densities are obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DensityMethod {
    /// ρ_i = Σ_j m_j W_ij (seed eq. 2.6), recomputed in every right-hand side.
    Summation,
    /// dρ_i/dt = Σ_j m_j (v_i − v_j)·∇W_ij (seed eq. 2.7), ρ_i part of the state.
    Continuity,
}

impl DensityMethod {
    pub fn name(self) -> &'static str {
        match self {
            Self::Summation => "summation",
            Self::Continuity => "continuity",
        }
    }
}

/// The smoothing length h of seed eq. 2.3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SmoothingLength {
    /// One h for every particle and all times.
    Fixed(f64),
    /// h_i = η (m/ρ_i)^{1/d}, updated between steps (see the module documentation of
    /// [`super`] for the lag this implies).
    Variable { eta: f64 },
}

/// Configuration of the SPH scheme on the box `lo × hi` ⊂ ℝ^D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphConfig<const D: usize> {
    pub lo: [f64; D],
    pub hi: [f64; D],
    /// Periodic axes (minimum image); the others are open, with frozen buffer particles
    /// supplied by the caller where a transmissive end is wanted.
    pub periodic: [bool; D],
    /// Wall axes (a subset of the open ones): frozen particles beyond a wall get the Adami
    /// et al. (2012) wall state of `walls.rs`, and a fluid particle beyond it is an error.
    pub walls: [bool; D],
    pub kernel: KernelKind,
    pub density: DensityMethod,
    pub eos: EquationOfState,
    pub smoothing_length: SmoothingLength,
    /// Monaghan's artificial viscosity (seed eq. 2.12); `None`: not evaluated at all.
    pub artificial_viscosity: Option<ArtificialViscosity>,
    /// Kinematic viscosity ν of the physical (Morris 1997) viscous term; `None`: not evaluated.
    pub viscosity: Option<f64>,
    /// Constant body force per unit mass; `None`: not evaluated.
    pub gravity: Option<[f64; D]>,
    /// Inside the right-hand side only, ρ and u are replaced by max(ρ, floor) and max(u, 0)
    /// (a NaN by the floor) before the equation of state is evaluated: adaptive and implicit
    /// integrators evaluate F at trial states that may be non-physical, and a NaN there would
    /// poison the solver although the step is later rejected. Accepted states are checked
    /// without a floor by `after_step`.
    pub positivity_floor: f64,
    /// Verlet skin of the neighbour list as a fraction of the interaction radius.
    pub skin_fraction: f64,
    /// Form of the thermal energy equation (seed eq. 2.8; `thermal_energy.rs`).
    pub energy_form: EnergyForm,
    /// Where the state's density starts under [`DensityMethod::Continuity`].
    pub initial_density: InitialDensity,
    /// Which form of eq. 2.7 [`DensityMethod::Continuity`] integrates.
    pub continuity_form: ContinuityForm,
    /// Background pressure p_b added to the equation of state of every particle,
    /// P = P_eos(ρ) + p_b (0 by default). A constant adds no force on a regular lattice, but it
    /// keeps P > 0 in a weakly compressible flow whose pressure swings below the reference,
    /// where the pressure term of eq. 2.5 would otherwise be attractive and particles clump
    /// (the tensile instability; Swegle et al. 1995, Monaghan 2000). Not combined with walls,
    /// whose wall state inverts the equation of state itself (`walls.rs`).
    pub background_pressure: f64,
    /// Particle shifting (`shifting.rs`) with this velocity scale U of the flow; `None`: off.
    pub particle_shifting: Option<f64>,
    /// How the shift of [`particle_shifting`](Self::particle_shifting) moves the particles.
    pub shifting_mode: ShiftingMode,
    /// δ of the density diffusion term (`density_diffusion.rs`) added to the continuity
    /// equation; `None`: not evaluated.
    pub density_diffusion: Option<f64>,
    /// The wall velocity the viscous terms see at the wall particles (`walls.rs`).
    pub wall_slip: WallSlip,
    /// Read every density as s ρ_i with s = (Σ_j m/ρ_j)/|Ω|, so that the particle volumes
    /// tile the periodic box (`volume_constraint.rs`); fully periodic boxes with density by
    /// continuity only.
    pub volume_constraint: bool,
    /// How the implicit integrators get the Jacobian (`jacobian.rs`).
    pub jacobian: JacobianSource,
    /// Whether the analytic Jacobian's position rows keep all of the transport shift's
    /// derivatives (`true`) or only ∂ẋ^a_i/∂x^a_i and ∂ẋ^a_i/∂v^a_i (`false`, the default),
    /// which lets the linear solver eliminate the positions (`sparsity.rs`; scene key
    /// `scheme.jacobian_exact_positions`).
    pub exact_position_rows: bool,
}

/// How the implicit integrators get ∂F/∂X (scene key `scheme.jacobian`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum JacobianSource {
    /// The analytic Jacobian of `jacobian.rs` on its truncated pattern where it covers the
    /// configuration, else coloured finite differences on the full neighbour pattern.
    #[default]
    Auto,
    /// The analytic Jacobian; a configuration it does not cover is refused by name.
    Analytic,
    /// Coloured finite differences of F on the full neighbour-graph pattern (support + skin),
    /// which also hold the terms the analytic Jacobian leaves out or truncates, at one
    /// evaluation of F per colour and a denser LU (scenes/README.md, "SPH low-Mach
    /// Taylor–Green").
    FiniteDifference,
}

impl JacobianSource {
    /// The source of a scene name: `auto`, `analytic` or `finite_difference`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "auto" => Some(Self::Auto),
            "analytic" => Some(Self::Analytic),
            "finite_difference" => Some(Self::FiniteDifference),
            _ => None,
        }
    }
}

/// The form of the continuity equation (seed eq. 2.7; `density.rs`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ContinuityForm {
    /// dρ_i/dt = (1/Ω_i) Σ_j m_j v_ij·∇_i W(r_ij, h_i) (seed eq. 2.7 with the gradient of the
    /// summation kernel (2.6) and, with a variable h, the grad-h factor Ω_i, `density.rs`;
    /// scene `density = "continuity"`).
    #[default]
    Mass,
    /// dρ_i/dt = ρ_i Σ_j (m_j/ρ_j) v_ij·∇W_ij (scene `density = "continuity_volume"`).
    Volume,
}

/// The initial ρ_i of density by continuity (seed eq. 2.7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InitialDensity {
    /// The summation density (2.6) of the initial particles (with a variable h, after the same
    /// fixed-point iterations for h_i as summation): the two formulations then agree at t = 0
    /// (seed, after eq. 2.7). At a density jump it is the jump smoothed over a kernel width,
    /// while u_i is the prescribed one, so p = (γ−1) ρ u is off there at t = 0 — as it is
    /// by summation. Scene `initial_density = "summation"` (the default).
    #[default]
    Summation,
    /// The prescribed density of the initial condition: ρ, u and p are exact at t = 0, but the
    /// state's ρ_i then differs from the summation density of the particles by a fixed offset
    /// that eq. 2.7 carries along (Sod: L1 1.89e-2 against 6.78e-3 from the summed start).
    /// Scene `initial_density = "prescribed"`; the default with a `fluid_box` (free surface)
    /// and for the Taylor–Green vortex.
    Prescribed,
}

/// How particle shifting (`shifting.rs`) moves the particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShiftingMode {
    /// The shift δv_i is a transport velocity of the semi-discrete system (positions drift
    /// with v_i + δv_i, with the ALE and continuity terms); no leapfrog partition.
    #[default]
    TransportVelocity,
    /// After every `every`-th accepted step the positions move by δr_i = Δt δv_i, with Δt the
    /// time since the last shift, and v_i, ρ_i are corrected to the new point
    /// (`shifting.rs`); the right-hand side has no shifting term, so every integrator
    /// (leapfrog included) applies.
    PostStep { every: usize },
}

/// A configuration or particle set the SPH scheme cannot run.
#[derive(Clone, Debug, PartialEq)]
pub enum SphError {
    UnsupportedDimension(usize),
    InvalidInterval {
        axis: usize,
        lo: f64,
        hi: f64,
    },
    InvalidEquationOfState(EquationOfState),
    InvalidSmoothingLength(f64),
    InvalidArtificialViscosity(ArtificialViscosity),
    InvalidViscosity(f64),
    InvalidGravity(Vec<f64>),
    InvalidFloor(f64),
    InvalidSkin(f64),
    /// A background pressure that is not finite, or not zero with walls.
    InvalidBackgroundPressure(f64),
    /// A density-diffusion δ that is not finite and positive, or density by summation.
    InvalidDensityDiffusion(f64),
    /// A particle-shifting velocity scale that is not finite and positive.
    InvalidShiftingVelocity(f64),
    /// Post-step shifting every 0 steps.
    InvalidShiftingInterval,
    /// The volume constraint without density by continuity or on a box that is not periodic
    /// on every axis.
    InvalidVolumeConstraint,
    /// An axis flagged both periodic and wall.
    WallOnPeriodicAxis(usize),
    /// No moving particle, or a mass that is not positive.
    EmptyParticleSet,
    InvalidMass(f64),
    /// Particle arrays of different lengths, or more frozen particles than particles.
    InconsistentParticleSet(String),
    /// A particle's prescribed state is not physical (names the particle and quantity).
    NonPhysicalParticle {
        index: usize,
        quantity: &'static str,
        value: f64,
    },
    /// The neighbour search refused the request (e.g. the kernel support exceeds half a
    /// periodic box).
    Neighbors(NeighborError),
    /// `scheme.jacobian = "analytic"` for a configuration the analytic Jacobian does not
    /// cover (names what it lacks).
    AnalyticJacobianNotCovered(&'static str),
    /// A state vector of the wrong length.
    StateLength {
        expected: usize,
        found: usize,
    },
}

impl fmt::Display for SphError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnsupportedDimension(d) => {
                write!(f, "SPH supports 1, 2 or 3 dimensions, not {d}")
            }
            Self::InvalidInterval { axis, lo, hi } => {
                write!(
                    f,
                    "axis {axis}: the interval [{lo}, {hi}] must be finite with hi > lo"
                )
            }
            Self::InvalidEquationOfState(eos) => write!(f, "invalid equation of state {eos:?}"),
            Self::InvalidSmoothingLength(v) => {
                write!(
                    f,
                    "smoothing length (or factor η) = {v} must be a positive number"
                )
            }
            Self::InvalidArtificialViscosity(av) => write!(
                f,
                "artificial viscosity alpha = {}, beta = {}, epsilon = {} must be finite, \
                 alpha, beta ≥ 0 and epsilon > 0",
                av.alpha, av.beta, av.epsilon
            ),
            Self::InvalidViscosity(nu) => write!(f, "viscosity nu = {nu} must be finite and ≥ 0"),
            Self::InvalidGravity(g) => write!(f, "gravity {g:?} must be finite"),
            Self::InvalidFloor(v) => write!(f, "positivity floor = {v} must be finite and > 0"),
            Self::InvalidSkin(v) => write!(f, "skin fraction = {v} must be finite and ≥ 0"),
            Self::InvalidDensityDiffusion(d) => write!(
                f,
                "density diffusion delta = {d} must be finite and > 0, with density = continuity"
            ),
            Self::InvalidShiftingVelocity(u) => write!(
                f,
                "particle shifting velocity scale = {u} must be finite and > 0"
            ),
            Self::InvalidShiftingInterval => write!(
                f,
                "post-step particle shifting needs every ≥ 1 (steps between two shifts)"
            ),
            Self::AnalyticJacobianNotCovered(gap) => write!(
                f,
                "scheme.jacobian = \"analytic\": the analytic Jacobian does not cover {gap}; use \
                 \"auto\" or \"finite_difference\""
            ),
            Self::InvalidVolumeConstraint => f.write_str(
                "the volume constraint needs density by continuity and every axis periodic",
            ),
            Self::InvalidBackgroundPressure(v) => write!(
                f,
                "background pressure = {v} must be finite, and 0 when the box has walls"
            ),
            Self::WallOnPeriodicAxis(axis) => {
                write!(f, "axis {axis} cannot be both periodic and a wall")
            }
            Self::EmptyParticleSet => f.write_str("the particle set has no moving particle"),
            Self::InvalidMass(m) => write!(f, "particle mass = {m} must be positive"),
            Self::InconsistentParticleSet(m) => write!(f, "inconsistent particle set: {m}"),
            Self::NonPhysicalParticle {
                index,
                quantity,
                value,
            } => {
                write!(f, "particle {index} has {quantity} = {value}")
            }
            Self::Neighbors(e) => write!(f, "neighbour search: {e}"),
            Self::StateLength { expected, found } => {
                write!(
                    f,
                    "state vector has {found} components, the particles need {expected}"
                )
            }
        }
    }
}

impl std::error::Error for SphError {}

impl From<NeighborError> for SphError {
    fn from(e: NeighborError) -> Self {
        Self::Neighbors(e)
    }
}

impl<const D: usize> SphConfig<D> {
    /// A checked configuration without optional effects, with the default floor and skin.
    pub fn new(
        lo: [f64; D],
        hi: [f64; D],
        periodic: [bool; D],
        kernel: KernelKind,
        density: DensityMethod,
        eos: EquationOfState,
        smoothing_length: SmoothingLength,
    ) -> Result<Self, SphError> {
        let config = Self {
            lo,
            hi,
            periodic,
            walls: [false; D],
            kernel,
            density,
            eos,
            smoothing_length,
            artificial_viscosity: None,
            viscosity: None,
            gravity: None,
            positivity_floor: DEFAULT_POSITIVITY_FLOOR,
            skin_fraction: DEFAULT_SKIN_FRACTION,
            energy_form: EnergyForm::Symmetric,
            initial_density: InitialDensity::Summation,
            continuity_form: ContinuityForm::Mass,
            background_pressure: 0.0,
            particle_shifting: None,
            shifting_mode: ShiftingMode::TransportVelocity,
            density_diffusion: None,
            wall_slip: WallSlip::Frozen,
            volume_constraint: false,
            jacobian: JacobianSource::Auto,
            exact_position_rows: false,
        };
        config.validate()?;
        Ok(config)
    }

    /// Checks every field (the builder-style setters below do not).
    pub fn validate(&self) -> Result<(), SphError> {
        if !(1..=3).contains(&D) {
            return Err(SphError::UnsupportedDimension(D));
        }
        for axis in 0..D {
            let (lo, hi) = (self.lo[axis], self.hi[axis]);
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(SphError::InvalidInterval { axis, lo, hi });
            }
        }
        if let Some(axis) = (0..D).find(|&k| self.walls[k] && self.periodic[k]) {
            return Err(SphError::WallOnPeriodicAxis(axis));
        }
        if !self.eos.is_valid() {
            return Err(SphError::InvalidEquationOfState(self.eos));
        }
        let h = match self.smoothing_length {
            SmoothingLength::Fixed(h) => h,
            SmoothingLength::Variable { eta } => eta,
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(SphError::InvalidSmoothingLength(h));
        }
        if let Some(av) = self.artificial_viscosity {
            if !av.is_valid() {
                return Err(SphError::InvalidArtificialViscosity(av));
            }
        }
        if let Some(nu) = self.viscosity {
            if !(nu.is_finite() && nu >= 0.0) {
                return Err(SphError::InvalidViscosity(nu));
            }
        }
        if let Some(g) = self.gravity {
            if g.iter().any(|c| !c.is_finite()) {
                return Err(SphError::InvalidGravity(g.to_vec()));
            }
        }
        if !(self.positivity_floor.is_finite() && self.positivity_floor > 0.0) {
            return Err(SphError::InvalidFloor(self.positivity_floor));
        }
        if !(self.skin_fraction.is_finite() && self.skin_fraction >= 0.0) {
            return Err(SphError::InvalidSkin(self.skin_fraction));
        }
        let p_b = self.background_pressure;
        if !p_b.is_finite() || (p_b != 0.0 && self.walls.contains(&true)) {
            return Err(SphError::InvalidBackgroundPressure(p_b));
        }
        if let Some(d) = self.density_diffusion {
            if !(d.is_finite() && d > 0.0) || self.density != DensityMethod::Continuity {
                return Err(SphError::InvalidDensityDiffusion(d));
            }
        }
        if self.volume_constraint
            && (self.density != DensityMethod::Continuity || self.periodic.contains(&false))
        {
            return Err(SphError::InvalidVolumeConstraint);
        }
        if let Some(u) = self.particle_shifting {
            if !(u.is_finite() && u > 0.0) {
                return Err(SphError::InvalidShiftingVelocity(u));
            }
        }
        if let ShiftingMode::PostStep { every: 0 } = self.shifting_mode {
            return Err(SphError::InvalidShiftingInterval);
        }
        Ok(())
    }

    pub fn with_artificial_viscosity(mut self, av: Option<ArtificialViscosity>) -> Self {
        self.artificial_viscosity = av;
        self
    }

    pub fn with_viscosity(mut self, nu: Option<f64>) -> Self {
        self.viscosity = nu;
        self
    }

    pub fn with_walls(mut self, walls: [bool; D]) -> Self {
        self.walls = walls;
        self
    }

    pub fn with_background_pressure(mut self, p_b: f64) -> Self {
        self.background_pressure = p_b;
        self
    }

    pub fn with_particle_shifting(mut self, velocity_scale: Option<f64>) -> Self {
        self.particle_shifting = velocity_scale;
        self
    }

    pub fn with_shifting_mode(mut self, mode: ShiftingMode) -> Self {
        self.shifting_mode = mode;
        self
    }

    /// The shifting velocity scale when the shift is a transport velocity of the right-hand
    /// side ([`ShiftingMode::TransportVelocity`]); `None` without shifting or when it is
    /// applied after the steps.
    pub fn transport_shifting(&self) -> Option<f64> {
        match self.shifting_mode {
            ShiftingMode::TransportVelocity => self.particle_shifting,
            ShiftingMode::PostStep { .. } => None,
        }
    }

    pub fn with_jacobian(mut self, source: JacobianSource) -> Self {
        self.jacobian = source;
        self
    }

    pub fn with_exact_position_rows(mut self, exact: bool) -> Self {
        self.exact_position_rows = exact;
        self
    }

    pub fn with_volume_constraint(mut self, on: bool) -> Self {
        self.volume_constraint = on;
        self
    }

    pub fn with_density_diffusion(mut self, delta: Option<f64>) -> Self {
        self.density_diffusion = delta;
        self
    }

    pub fn with_gravity(mut self, g: Option<[f64; D]>) -> Self {
        self.gravity = g;
        self
    }

    pub fn with_energy_form(mut self, form: EnergyForm) -> Self {
        self.energy_form = form;
        self
    }

    pub fn with_continuity_form(mut self, form: ContinuityForm) -> Self {
        self.continuity_form = form;
        self
    }

    pub fn with_initial_density(mut self, initial: InitialDensity) -> Self {
        self.initial_density = initial;
        self
    }

    pub fn with_wall_slip(mut self, slip: WallSlip) -> Self {
        self.wall_slip = slip;
        self
    }

    pub fn with_skin_fraction(mut self, fraction: f64) -> Self {
        self.skin_fraction = fraction;
        self
    }
}
