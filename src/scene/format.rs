//! The scene file format: what a TOML scene may contain, key by key.
//!
//! Every table refuses keys it does not know (`deny_unknown_fields`), so a misspelt key is an
//! error that names it and the file, never a silently ignored setting. Values given on the
//! command line with `--set key.path=value` are merged into the file before it is read and are
//! checked the same way; `--unset key.path` removes a key of the file (an error if it has none).
//!
//! ```toml
//! name = "sod"                     # required; default output folder is out/<name>
//! dimension = 1                    # required; 1, 2 or 3
//! t_end = 0.2                      # required; final time (> 0), the run starts at t = 0
//! # seed = 42                      # optional: seed of kpm's counter-based random numbers
//!
//! [domain]                         # required
//! lo = [0.0]                       # lower corner, `dimension` numbers
//! hi = [1.0]                       # upper corner, `dimension` numbers, hi > lo on every axis
//! boundary = "transmissive"        # transmissive | wall | periodic, one string for all axes
//!                                  # or a list with one entry per axis
//!
//! # Exactly one initial condition:
//! [initial.riemann]                # two constant states split by the plane x = x0
//! x0 = 0.5                         # position of the split along the first axis
//! gamma = 1.4                      # ratio of specific heats (> 1)
//! left  = { rho = 1.0,   u = 0.0, p = 1.0 }   # state for x < x0
//! right = { rho = 0.125, u = 0.0, p = 0.1 }   # state for x > x0
//!                                  # u: a number (velocity along x, other components 0) or a
//!                                  # list of `dimension` numbers; rho > 0, p ≥ 0
//!
//! [initial.uniform]                # one constant state everywhere
//! rho = 1.0
//! u = 0.0                          # number or list, as above
//! p = 1.0
//! gamma = 1.4
//!
//! [initial.sedov]                  # Sedov–Taylor blast at the origin (exact solution: exact::sedov)
//! rho = 1.0                        # ambient density
//! energy = 1.0                     # blast energy of the full line/circle/sphere
//! radius = 0.02                    # deposit radius: p = (γ−1)·energy/|ball| inside
//! gamma = 1.4
//! p_ambient = 1e-6                 # optional (default 1e-6)
//!
//! [initial.noh]                    # Noh implosion towards the origin (exact: exact::noh)
//! rho = 1.0
//! u0 = 1.0                         # inflow speed
//! gamma = 1.6666666666666667
//! p = 1e-6                         # optional (default 1e-6)
//!
//! [initial.taylor_green]           # 2D Taylor–Green vortex on the periodic unit square
//! rho = 1.0                        # (exact: exact::taylor_green); u0 = U, p0 mean pressure;
//! u0 = 1.0                         # u = −U cos2πx sin2πy, v = U sin2πx cos2πy,
//! p0 = 100.0                       # p = p0 − ρU²/4 (cos4πx + cos4πy); with eos = "tait",
//! gamma = 1.0                      # c0 = √(γ p0/ρ): Ma = U/c0 (optional γ ≥ 1, default 1)
//!
//! [initial.entropy_wave]           # ρ = rho (1 + amplitude sin 2πk(x − lo)/L) carried at u, with
//! rho = 1.0                        # uniform u and p: an exact solution of Euler, ρ(x − u t, 0),
//! amplitude = 0.1                  # on an axis 0 that must be periodic (L its length);
//! u = 1.0                          # 0 ≤ amplitude < 1; u number or list, as above
//! p = 100.0                        # (ρ = γ = 1.4: c = √p, so Ma = |u|/√p)
//! gamma = 1.4
//! wavenumber = 1                   # optional k ≥ 1 (default 1)
//! [initial.four_quadrant]          # 2D only: four constant states around (x0, y0), Lax & Liu
//! x0 = 0.8                         #   (1998); ne = x > x0, y > y0, then nw, sw, se, each
//! y0 = 0.8                         #   { rho, u = [u, v], p }
//! gamma = 1.4
//! ne = { rho = 1.5, u = [0.0, 0.0], p = 1.5 }
//! nw = { rho = 0.5323, u = [1.206, 0.0], p = 0.3 }
//! sw = { rho = 0.138, u = [1.206, 1.206], p = 0.029 }
//! se = { rho = 0.5323, u = [0.0, 1.206], p = 0.3 }
//! [initial.scalar_riemann]         # a scalar law's Riemann problem: kpm with law = "burgers"
//! x0 = 0.5                         # only (exact: scheme::kpm::burgers::exact_riemann)
//! left = 1.0                       # value for x < x0 (≥ 0: the particles carry positive
//! right = 0.0                      #   weights), value for x > x0
//!
//! [physics]                        # the effects; an absent one is not simulated at all
//! eos = "ideal_gas"                # ideal_gas (energy equation) | isentropic | tait
//! viscosity = { nu = 0.01 }        # optional: Navier–Stokes viscous term, kinematic ν ≥ 0
//! gravity = [0.0, -9.81]           # optional: constant body force, `dimension` numbers
//! # knudsen = 1e-3                 # kpm with bgk/dsmc: ε of seed eq. 4.1 (bgk: relaxation
//!                                  #   time; dsmc: mean free path at ρ = 1, T = 1)
//!
//! [scheme]                         # required
//! kind = "fv"                      # fv | sph | fvpm | kpm
//! resolution = 400                 # fv: cells along x; the other axes get cells of the same
//!                                  # width, round(resolution·L_k/L_x), at least 1;
//!                                  # sph: particles per unit length on every axis (lattice
//!                                  # spacing 1/resolution; with [initial.riemann] that of the
//!                                  # left state, the right one spaced for equal masses)
//! flux = "hllc"                    # exact | hllc | rusanov | roe | van_leer (default hllc)
//! reconstruction = "first_order"   # first_order | muscl (default first_order)
//! limiter = "minmod"               # with muscl: minmod | van_leer | mc | superbee
//!                                  # (default minmod); refused with first_order
//! # Scheme-specific keys (a key the chosen kind does not read is refused by name):
//! # kernel = "wendland_c2"         # sph, fvpm, kpm: gaussian | cubic_spline | quintic_spline
//! #                                #   | wendland_c2 | wendland_c4 (KernelKind::from_name;
//! #                                #   default cubic_spline); fvpm also top_hat (2D and
//! #                                #   { eta = η }: not top_hat or the truncated gaussian);
//! #                                #   kpm with interpolation = "kernel" only
//! # density = "summation"          # sph: summation | continuity | continuity_volume
//! # artificial_viscosity = { alpha = 1.0, beta = 2.0, epsilon = 0.01 }   # sph; absent = off
//! #                                # Monaghan's (seed eq. 2.12): alpha ≥ 0, beta ≥ 0,
//! #                                # epsilon > 0; a key left out takes the seed's
//! #                                # gas-dynamics value, (1, 2, 0.01): `{}` is that set
//! # smoothing_length = { factor = 1.3 }   # sph: h = η (m/ρ)^{1/d}, or { fixed = 0.01 }
//! #                                # fvpm: h = η Δx (initial spacing; default η = 1), or { fixed = h }
//! #                                #   or { eta = η }: h_i = η × local spacing, following the particles
//! # motion = "lagrangian"          # fvpm: fixed | lagrangian | ale
//! # quadrature = { rule = "gauss", order = 4 }   # fvpm: geometry-coefficient quadrature
//!                                  #   (1D: points per piece, default 4; 2D: points per axis
//!                                  #   of a background cell, default 2, and `cells` = background
//!                                  #   cells per particle spacing, 1…8, default 2; 2D only)
//! # particles = 100000             # kpm: total number of particles
//! # equilibrium = "maxwellian"     # kpm: maxwellian | kaniel | three_delta
//! # collisions = "projection"      # kpm: projection | bgk | dsmc | none
//! # interpolation = "kernel"       # kpm: kernel | cells (seed eq. 4.4)
//! # energy = "one_sided"           # sph: symmetric | one_sided form of seed eq. 2.8
//!                                  # (default symmetric; one_sided keeps u > 0 at strong shocks)
//! # density_diffusion = 0.1        # sph with a continuity density: δ of the δ-SPH term
//!                                  # (Molteni & Colagrossi 2009); absent = off
//! # fluid_box = { lo = [0.0, 0.0], hi = [1.0, 2.0] }   # sph with walls: the fluid fills only
//!                                  # this box at t = 0 (default the whole domain); the rest of
//!                                  # the walled domain is empty (free surface)
//! # velocity_components = 3        # kpm: 1 | 2 | 3 velocity components per particle (default
//!                                  #   1); realises γ ≤ (d + 2)/d: 3, 2, 5/3, the rest of the
//!                                  #   energy as K = 2/(γ − 1) − d internal degrees of freedom
//! # molecule = "hard_sphere"       # kpm, dsmc: hard_sphere | vhs (default hard_sphere)
//! # omega = 0.81                   # kpm, dsmc, vhs: viscosity exponent ω ∈ [0.5, 1] (default
//!                                  #   0.81, argon); physics.knudsen is the mean free path
//!                                  #   of the state ρ = 1, T = p/ρ = 1 (scheme::kpm::dsmc)
//! # law = "burgers"                # kpm: euler | burgers (default euler); burgers needs
//!                                  #   [initial.scalar_riemann] (scheme::kpm::burgers)
//! # particle_dumps = true          # kpm: write particles_<k>.csv at the output times and
//!                                  #   particles_final.csv: x, v_x[, v_y, v_z], weight
//! # background_pressure = 1.0      # sph: p_b added to the equation of state (default 0)
//! # particle_shifting = 1.0        # sph: shifting velocity δv = −4Uh Σ_j(…)V_j∇W_ij with
//! #                                # this velocity scale U (Sun et al. 2017); absent = off
//! # particle_shifting = { velocity = 1.0, mode = "post_step", every = 1 }
//! #                                # the same with mode transport_velocity (the default, as
//! #                                # the plain number) | post_step (δr = Δt δv applied after
//! #                                # every `every`-th step, default 1; works with leapfrog)
//! # wall_slip = "free_slip"        # sph with walls: the wall velocity the viscous terms see,
//! #                                # frozen (the wall's own, zero; default) | no_slip (Adami
//! #                                # 2012: 2 v_wall − ṽ_f) | free_slip (that on the normal
//! #                                # axes, ṽ_f on the tangential ones; scheme::sph walls.rs)
//! # volume_constraint = true       # sph, continuity, fully periodic: densities read as s ρ_i,
//! #                                # s = Σ m/ρ / |Ω| (no mean-density drift; default false)
//! # initial_density = "prescribed" # sph, continuity: where ρ_i starts, summation (eq. 2.6 of
//! #                                # the initial particles; default) | prescribed (the scene's)
//! # jacobian = "finite_difference" # sph, implicit integrators: auto (the analytic Jacobian
//! #                                # where it covers the scene; default) | analytic (refused
//! #                                # where it does not) | finite_difference (coloured, full
//! #                                # neighbour pattern)
//! # jacobian_exact_positions = true # sph, analytic Jacobian, particle shifting: keep the
//! #                                # shift's derivatives in the position rows (default false:
//! #                                # only ∂ẋ/∂x_i, ∂ẋ/∂v_i, so the LU eliminates the positions)
//! # neighbor_skin = 0.15           # sph: the neighbour list's Verlet skin as a fraction of
//! #                                # the interaction radius (default 0.25; results do not
//! #                                # depend on it, only the list's size and rebuilds)
//!
//! [integrator]                     # required
//! method = "rk4"                   # any name printed by `pmol integrators`
//! cfl = 0.5                        # fixed-step methods: either cfl (dt = cfl × stable step)
//! # dt = 1e-4                      #   or a constant dt, not both
//! # rtol = 1e-6                    # adaptive methods (tsit45, bdf, tr_bdf2, esdirk34): rtol,
//! # atol = 1e-8                    #   and atol (default: atol = rtol)
//! # max_order = 2                  # bdf: highest order, 1–5 (default 5); 2 keeps it A-stable
//! #                                #   for weakly damped fast waves (RunConfig::bdf_max_order)
//! output_times = [0.05, 0.1]       # optional: snapshot times in (0, t_end)
//!
//! [[bodies]]                       # optional: rigid bodies, one table per body; their state
//!                                  # is part of the ODE state. sph: boundary particles
//!                                  # (src/scheme/sph/bodies/), 1D/2D/3D; fvpm: 1D only, one
//!                                  # piston touching an end of [domain] whose face is the
//!                                  # moving end of the gas, vacuum behind it, moving particles
//!                                  # only (src/scheme/fvpm/piston.rs)
//! name = "piston"                  # optional label (default body<k>)
//! shape = "box"                    # box: an interval in 1D, an axis-aligned rectangle/cuboid
//! center = [0.05]                  # centre, `dimension` numbers; the body lies inside the domain
//! size = [0.1]                     # full edge lengths (> 0); put the faces on lattice cell faces
//! motion = "free"                  # free (moved by the fluid) | prescribed (constant velocity)
//! mass = 1.0                       # free: > 0 (per unit area in 1D, per unit depth in 2D)
//! # inertia = 0.1                  # 2D free: moment of inertia (> 0; default M (w² + h²)/12);
//!                                  # 3D free: principal moments [I1, I2, I3] about the body
//!                                  # axes (each > 0, each ≤ the sum of the other two; default
//!                                  # M/12 [b² + c², a² + c², a² + b²]) or one number for all
//! # velocity = [0.5]               # initial (free) or imposed (prescribed) velocity (default 0)
//! # angular_velocity = 0.0         # initial or imposed angular velocity (default 0): a number
//!                                  # in 2D, 3 numbers (world frame) in 3D
//! # orientation = { axis = [0.0, 0.0, 1.0], angle = 0.3 }   # initial orientation: rotation
//!                                  # by angle (radians) about axis (3D; 2D: angle only, about z)
//!                                  # of the box of `size` (default: axis-aligned)
//! # fixed = ["y", "angle"]         # free: locked degrees of freedom among x, y, z, angle;
//!                                  # 3D: rx, ry, rz lock world components of ω (a hinge),
//!                                  # angle locks all three
//! ```

use serde::Deserialize;

/// A whole scene file as written, before validation.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub name: String,
    pub dimension: usize,
    pub t_end: f64,
    /// Seed of the counter-based random numbers (kpm); written to the summary.
    pub seed: Option<u64>,
    pub domain: DomainSection,
    pub initial: InitialSection,
    #[serde(default)]
    pub physics: PhysicsSection,
    pub scheme: SchemeSection,
    pub integrator: IntegratorSection,
    /// `[[bodies]]`: rigid bodies (sph; 1D pistons for fvpm).
    #[serde(default)]
    pub bodies: Vec<BodySection>,
}

/// `[domain]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainSection {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub boundary: BoundarySpec,
}

/// One boundary name for every axis, or one per axis.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum BoundarySpec {
    All(String),
    PerAxis(Vec<String>),
}

/// `[initial]`: exactly one of its sub-tables.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    pub riemann: Option<RiemannSection>,
    pub uniform: Option<UniformSection>,
    pub sedov: Option<SedovSection>,
    pub noh: Option<NohSection>,
    pub taylor_green: Option<TaylorGreenSection>,
    pub entropy_wave: Option<EntropyWaveSection>,
    pub scalar_riemann: Option<ScalarRiemannSection>,
    pub four_quadrant: Option<FourQuadrantSection>,
}

/// `[initial.four_quadrant]`: a 2D Riemann problem of four constant states in the quadrants
/// around (x0, y0) (Lax & Liu 1998): ne for x > x0, y > y0, then nw, sw, se counter-clockwise.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FourQuadrantSection {
    pub x0: f64,
    pub y0: f64,
    pub gamma: f64,
    pub ne: StateSpec,
    pub nw: StateSpec,
    pub sw: StateSpec,
    pub se: StateSpec,
}

/// `[initial.entropy_wave]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EntropyWaveSection {
    pub rho: f64,
    pub amplitude: f64,
    pub u: VelocitySpec,
    pub p: f64,
    pub gamma: f64,
    #[serde(default = "default_wavenumber")]
    pub wavenumber: u32,
}

fn default_wavenumber() -> u32 {
    1
}

/// `[initial.scalar_riemann]`: a Riemann problem of a scalar law (kpm, `law = "burgers"`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScalarRiemannSection {
    pub x0: f64,
    pub left: f64,
    pub right: f64,
}

/// `[initial.taylor_green]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TaylorGreenSection {
    pub rho: f64,
    pub u0: f64,
    pub p0: f64,
    /// Exponent of the weakly compressible law (≥ 1; default 1, the linear law).
    pub gamma: Option<f64>,
}

/// `[initial.sedov]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SedovSection {
    pub rho: f64,
    pub energy: f64,
    pub radius: f64,
    pub gamma: f64,
    #[serde(default = "default_ambient_pressure")]
    pub p_ambient: f64,
}

/// `[initial.noh]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NohSection {
    pub rho: f64,
    pub u0: f64,
    pub gamma: f64,
    #[serde(default = "default_ambient_pressure")]
    pub p: f64,
}

fn default_ambient_pressure() -> f64 {
    1e-6
}

/// `[initial.riemann]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RiemannSection {
    pub x0: f64,
    pub gamma: f64,
    pub left: StateSpec,
    pub right: StateSpec,
}

/// `[initial.uniform]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct UniformSection {
    pub rho: f64,
    pub u: VelocitySpec,
    pub p: f64,
    pub gamma: f64,
}

/// `{ rho, u, p }`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StateSpec {
    pub rho: f64,
    pub u: VelocitySpec,
    pub p: f64,
}

/// A velocity: a number (the x component) or the full vector.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum VelocitySpec {
    Along(f64),
    Vector(Vec<f64>),
}

/// `[physics]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSection {
    #[serde(default = "default_eos")]
    pub eos: String,
    pub viscosity: Option<ViscositySection>,
    pub gravity: Option<Vec<f64>>,
    /// kpm with bgk/dsmc collisions: ε of seed eq. 4.1 (proportional to the mean free path).
    pub knudsen: Option<f64>,
}

impl Default for PhysicsSection {
    fn default() -> Self {
        Self {
            eos: default_eos(),
            viscosity: None,
            gravity: None,
            knudsen: None,
        }
    }
}

fn default_eos() -> String {
    "ideal_gas".to_string()
}

/// `viscosity = { nu = … }`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ViscositySection {
    pub nu: f64,
}

/// `[scheme]`. The keys after `resolution` belong to particular schemes; a key the chosen
/// scheme does not use is refused by name (see `Scene::load`). Each scheme's folder reads its
/// own keys from [`crate::scene::Scene::scheme_options`].
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SchemeSection {
    pub kind: String,
    pub resolution: usize,
    /// fv, fvpm: numerical flux (default hllc).
    pub flux: Option<String>,
    /// fv, fvpm: first_order | muscl (default first_order).
    pub reconstruction: Option<String>,
    /// fv, fvpm: limiter of muscl.
    pub limiter: Option<String>,
    /// sph, fvpm, kpm: smoothing kernel name (`pmol::kernel::KernelKind`; fvpm also `top_hat`).
    pub kernel: Option<String>,
    /// sph: summation | continuity.
    pub density: Option<String>,
    /// sph: Monaghan's artificial viscosity (seed eq. 2.12); absent = off.
    pub artificial_viscosity: Option<ArtificialViscositySection>,
    /// sph: smoothing length, `{ factor = η }` (h = η (m/ρ)^{1/d}) or `{ fixed = h }`;
    /// fvpm: `{ factor = η }` (h = η Δx) or `{ fixed = h }`.
    pub smoothing_length: Option<SmoothingLengthSection>,
    /// fvpm: fixed | lagrangian | ale.
    pub motion: Option<String>,
    /// fvpm: quadrature of the geometry coefficients.
    pub quadrature: Option<QuadratureSection>,
    /// kpm: total number of particles.
    pub particles: Option<usize>,
    /// kpm: maxwellian | kaniel | three_delta.
    pub equilibrium: Option<String>,
    /// kpm: projection | bgk | dsmc | none.
    pub collisions: Option<String>,
    /// kpm: kernel | cells (how macroscopic fields are interpolated, seed eq. 4.4).
    pub interpolation: Option<String>,
    /// sph: symmetric | one_sided form of the thermal energy equation (default symmetric).
    pub energy: Option<String>,
    /// sph: the box `{ lo, hi }` the fluid fills at t = 0 (default: the whole domain).
    pub fluid_box: Option<BoxSection>,
    /// sph: δ of the δ-SPH density diffusion added to density by continuity (absent: off).
    pub density_diffusion: Option<f64>,
    /// kpm: velocity components per particle, 1 | 2 | 3 (default 1).
    pub velocity_components: Option<usize>,
    /// kpm with dsmc: hard_sphere | vhs (default hard_sphere).
    pub molecule: Option<String>,
    /// kpm with dsmc and molecule = vhs: viscosity exponent ω in [0.5, 1] (default 0.81).
    pub omega: Option<f64>,
    /// kpm: the conservation law the particles realise, euler | burgers (default euler).
    pub law: Option<String>,
    /// kpm: also write `particles_<k>.csv` / `particles_final.csv` (x, v…, weight per particle).
    pub particle_dumps: Option<bool>,
    /// sph: background pressure p_b added to the equation of state (default 0).
    pub background_pressure: Option<f64>,
    /// sph: particle shifting with this velocity scale U of the flow, or
    /// `{ velocity = U, mode, every }`; absent = off.
    pub particle_shifting: Option<ParticleShiftingSection>,
    /// sph with walls: the wall velocity of the viscous terms, frozen | no_slip | free_slip
    /// (default frozen).
    pub wall_slip: Option<String>,
    /// sph: the box-volume constraint of density by continuity (default false).
    pub volume_constraint: Option<bool>,
    /// sph: the implicit integrators' Jacobian, auto | analytic | finite_difference
    /// (default auto).
    pub jacobian: Option<String>,
    /// sph with density by continuity: summation | prescribed initial density (default summation).
    pub initial_density: Option<String>,
    /// sph: the neighbour list's Verlet skin as a fraction of the interaction radius
    /// (default 0.25).
    pub neighbor_skin: Option<f64>,
    /// sph, analytic Jacobian: the position rows with all of the shift's derivatives
    /// (default false: ∂ẋ/∂x_i and ∂ẋ/∂v_i only).
    pub jacobian_exact_positions: Option<bool>,
}

/// `particle_shifting = U` or `particle_shifting = { velocity = U, mode, every }`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ParticleShiftingSection {
    VelocityScale(f64),
    Table(ParticleShiftingTable),
}

/// `particle_shifting = { velocity, mode = "transport_velocity" | "post_step", every }`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleShiftingTable {
    pub velocity: f64,
    pub mode: Option<String>,
    /// post_step: steps between two shifts (default 1).
    pub every: Option<usize>,
}

/// `fluid_box = { lo = [..], hi = [..] }`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxSection {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// `artificial_viscosity = { alpha, beta, epsilon }`; each key left out takes the seed's
/// gas-dynamics value (α, β, ε) = (1, 2, 0.01) (eq. 2.12), so `artificial_viscosity = {}` is
/// that set.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArtificialViscositySection {
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    #[serde(default = "default_beta")]
    pub beta: f64,
    #[serde(default = "default_epsilon")]
    pub epsilon: f64,
}

fn default_alpha() -> f64 {
    1.0
}

fn default_beta() -> f64 {
    2.0
}

fn default_epsilon() -> f64 {
    0.01
}

/// `smoothing_length = { factor = η }` or `{ fixed = h }` (or, fvpm only, `{ eta = η }`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SmoothingLengthSection {
    pub factor: Option<f64>,
    pub fixed: Option<f64>,
    /// fvpm: h_i = η times the particle's local spacing, recomputed as the particles move.
    #[serde(default)]
    pub eta: Option<f64>,
}

/// `quadrature = { rule, order }`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct QuadratureSection {
    pub rule: String,
    pub order: usize,
    /// fvpm in 2D: background cells per particle spacing (refused in 1D).
    pub cells: Option<usize>,
}

impl SchemeSection {
    /// The scheme-specific keys present in the file.
    pub fn present_option_keys(&self) -> Vec<&'static str> {
        let mut keys = Vec::new();
        let mut add = |present: bool, key: &'static str| {
            if present {
                keys.push(key)
            }
        };
        add(self.flux.is_some(), "flux");
        add(self.reconstruction.is_some(), "reconstruction");
        add(self.limiter.is_some(), "limiter");
        add(self.kernel.is_some(), "kernel");
        add(self.density.is_some(), "density");
        add(self.artificial_viscosity.is_some(), "artificial_viscosity");
        add(self.smoothing_length.is_some(), "smoothing_length");
        add(self.motion.is_some(), "motion");
        add(self.quadrature.is_some(), "quadrature");
        add(self.particles.is_some(), "particles");
        add(self.equilibrium.is_some(), "equilibrium");
        add(self.collisions.is_some(), "collisions");
        add(self.interpolation.is_some(), "interpolation");
        add(self.energy.is_some(), "energy");
        add(self.fluid_box.is_some(), "fluid_box");
        add(self.density_diffusion.is_some(), "density_diffusion");
        add(self.velocity_components.is_some(), "velocity_components");
        add(self.molecule.is_some(), "molecule");
        add(self.omega.is_some(), "omega");
        add(self.law.is_some(), "law");
        add(self.particle_dumps.is_some(), "particle_dumps");
        add(self.background_pressure.is_some(), "background_pressure");
        add(self.particle_shifting.is_some(), "particle_shifting");
        add(self.wall_slip.is_some(), "wall_slip");
        add(self.volume_constraint.is_some(), "volume_constraint");
        add(self.jacobian.is_some(), "jacobian");
        add(self.initial_density.is_some(), "initial_density");
        add(self.neighbor_skin.is_some(), "neighbor_skin");
        add(
            self.jacobian_exact_positions.is_some(),
            "jacobian_exact_positions",
        );
        keys
    }
}

/// `[integrator]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSection {
    pub method: String,
    pub cfl: Option<f64>,
    pub dt: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    /// bdf only: the highest order (1–5).
    pub max_order: Option<usize>,
    #[serde(default)]
    pub output_times: Vec<f64>,
}

/// One `[[bodies]]` table: a rigid body of the sph scheme or an fvpm piston (checked by
/// `scene::bodies`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    pub name: Option<String>,
    pub shape: String,
    pub center: Vec<f64>,
    pub size: Vec<f64>,
    /// free (default) | prescribed.
    pub motion: Option<String>,
    pub mass: Option<f64>,
    /// 2D: a number; 3D: the principal moments (3 numbers) or one number for all three.
    pub inertia: Option<NumberOrList>,
    pub velocity: Option<Vec<f64>>,
    /// 2D: a number; 3D: 3 numbers (world frame).
    pub angular_velocity: Option<NumberOrList>,
    #[serde(default)]
    pub fixed: Vec<String>,
    /// Initial orientation as a rotation by `angle` about `axis` (2D: the angle only).
    pub orientation: Option<OrientationSection>,
}

/// A number or a list of numbers.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum NumberOrList {
    Number(f64),
    List(Vec<f64>),
}

/// `orientation = { axis = [..], angle = .. }` of a `[[bodies]]` table.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OrientationSection {
    pub axis: Option<Vec<f64>>,
    pub angle: f64,
}
