//! Scenes: TOML files that declare a problem and the physical effects it needs (the format is
//! documented key by key in [`format`](mod@format)). [`Scene::load`] reads, overrides and validates a scene;
//! [`Scene::build`] assembles the scheme and its initial state from the declared effects alone.

pub mod bodies;
pub mod errors;
pub mod format;
pub mod initial;
pub mod overrides;

use std::path::{Path, PathBuf};

use pmol_integrators::{Method, RunConfig, StepControl};

use crate::euler::Primitive;
use crate::flux::Flux;
use crate::reconstruction::{Limiter, Reconstruction};
use crate::scheme::Scheme;
pub use errors::SceneError;
use format::{BoundarySpec, SceneFile, StateSpec, VelocitySpec};
pub use initial::InitialCondition;

/// Scheme kinds a scene may name, and whether pmol implements them yet.
pub const SCHEME_KINDS: [(&str, bool); 4] =
    [("fv", true), ("sph", true), ("fvpm", true), ("kpm", true)];

/// The scheme-specific `[scheme]` keys each kind reads (any other is refused by name).
pub fn scheme_option_keys(kind: &str) -> &'static [&'static str] {
    match kind {
        "fv" => &["flux", "reconstruction", "limiter"],
        "sph" => &[
            "kernel",
            "density",
            "artificial_viscosity",
            "smoothing_length",
            "energy",
            "fluid_box",
            "background_pressure",
            "particle_shifting",
            "density_diffusion",
            "wall_slip",
            "volume_constraint",
            "initial_density",
            "jacobian",
            "neighbor_skin",
            "jacobian_exact_positions",
        ],
        "fvpm" => &[
            "flux",
            "reconstruction",
            "limiter",
            "kernel",
            "motion",
            "quadrature",
            "smoothing_length",
        ],
        "kpm" => &[
            "kernel",
            "particles",
            "equilibrium",
            "collisions",
            "interpolation",
            "velocity_components",
            "molecule",
            "omega",
            "law",
            "particle_dumps",
        ],
        _ => &[],
    }
}

/// Equations of state a scene may name.
pub const EOS_NAMES: [&str; 3] = ["ideal_gas", "isentropic", "tait"];

/// Boundary condition at both ends of one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisBoundary {
    Transmissive,
    Wall,
    Periodic,
}

impl AxisBoundary {
    pub const ALL: [AxisBoundary; 3] = [Self::Transmissive, Self::Wall, Self::Periodic];

    pub fn name(self) -> &'static str {
        match self {
            Self::Transmissive => "transmissive",
            Self::Wall => "wall",
            Self::Periodic => "periodic",
        }
    }
}

/// The physical effects a scene declares (`[physics]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Physics {
    pub eos: String,
    /// Kinematic viscosity ν of the Navier–Stokes term, when declared.
    pub viscosity: Option<f64>,
    /// Constant body force per unit mass, when declared.
    pub gravity: Option<Vec<f64>>,
}

/// The spatial discretisation a scene asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct SchemeChoice {
    pub kind: String,
    pub resolution: usize,
    pub flux: Flux,
    pub reconstruction: Reconstruction,
}

/// A validated scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file it was read from (for messages).
    pub path: PathBuf,
    pub name: String,
    pub dimension: usize,
    pub t_end: f64,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// One entry per axis.
    pub boundary: Vec<AxisBoundary>,
    pub initial: InitialCondition,
    pub physics: Physics,
    pub scheme: SchemeChoice,
    /// The `[scheme]` table as written: each scheme reads its own keys from it.
    pub scheme_options: format::SchemeSection,
    /// `seed` (kpm's random numbers).
    pub seed: Option<u64>,
    /// `physics.knudsen` (kpm with bgk/dsmc).
    pub knudsen: Option<f64>,
    pub method: Method,
    pub control: StepControl,
    /// `integrator.max_order` (bdf only; [`RunConfig::bdf_max_order`]).
    pub bdf_max_order: Option<usize>,
    pub output_times: Vec<f64>,
    /// `[[bodies]]` (sph rigid bodies; empty without).
    pub bodies: Vec<bodies::BodySpec>,
}

/// A validation failure in `path` (the message names the key).
fn invalid(path: &Path, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn one_of(kind: &str, value: &str, names: &[&str]) -> String {
    format!(
        "unknown {kind} '{value}'; expected one of: {}",
        names.join(", ")
    )
}

impl Scene {
    /// The run of the scene's `[integrator]` from t = 0 to `t_end` (method, step control and
    /// BDF order cap; no output times).
    pub fn run_config(&self) -> RunConfig {
        let mut config = RunConfig::new(self.method, self.control, 0.0, self.t_end);
        config.bdf_max_order = self.bdf_max_order;
        config
    }

    /// Reads the scene at `path`, applies the `--set key.path=value` arguments in order and
    /// validates the result.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_str_with(path, &text, overrides)
    }

    /// As [`load`](Self::load), from text; `path` is used in messages only.
    pub fn from_str_with(
        path: &Path,
        text: &str,
        overrides: &[String],
    ) -> Result<Self, SceneError> {
        let parse_error = |e: toml::de::Error| SceneError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        // Without overrides, deserialise the text itself so that errors carry line numbers.
        let file: SceneFile = if overrides.is_empty() {
            toml::from_str(text).map_err(parse_error)?
        } else {
            let mut tree = toml::Value::Table(text.parse::<toml::Table>().map_err(parse_error)?);
            for argument in overrides {
                overrides::apply(&mut tree, argument).map_err(|e| match e {
                    SceneError::Override { argument, message } => SceneError::Override {
                        argument,
                        message: format!("{message} (scene {})", path.display()),
                    },
                    other => other,
                })?;
            }
            tree.try_into().map_err(parse_error)?
        };
        Self::validate(path, file)
    }

    fn validate(path: &Path, file: SceneFile) -> Result<Self, SceneError> {
        let d = file.dimension;
        if !(1..=3).contains(&d) {
            return Err(invalid(path, format!("dimension = {d} must be 1, 2 or 3")));
        }
        if !(file.t_end.is_finite() && file.t_end > 0.0) {
            return Err(invalid(
                path,
                format!("t_end = {} must be a positive number", file.t_end),
            ));
        }
        let domain = &file.domain;
        for (key, corner) in [("domain.lo", &domain.lo), ("domain.hi", &domain.hi)] {
            if corner.len() != d {
                return Err(invalid(
                    path,
                    format!(
                        "{key} has {} entries; dimension = {d} needs {d}",
                        corner.len()
                    ),
                ));
            }
        }
        for axis in 0..d {
            let (lo, hi) = (domain.lo[axis], domain.hi[axis]);
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(invalid(
                    path,
                    format!(
                        "domain axis {axis}: hi = {hi} must be finite and greater than lo = {lo}"
                    ),
                ));
            }
        }
        let boundary = parse_boundary(path, &domain.boundary, d)?;
        let initial = parse_initial(path, &file, d, &boundary)?;
        let physics = parse_physics(path, &file, d)?;
        let scheme = parse_scheme(path, &file)?;
        let (method, control) = parse_integrator(path, &file)?;
        let bdf_max_order = match (file.integrator.max_order, method) {
            (Some(order), Method::Bdf) if (1..=5).contains(&order) => Some(order),
            (Some(order), Method::Bdf) => {
                return Err(invalid(
                    path,
                    format!("integrator.max_order = {order} must be 1 to 5"),
                ))
            }
            (Some(_), other) => {
                return Err(invalid(
                    path,
                    format!("integrator.max_order applies to bdf only, not to {other}"),
                ))
            }
            (None, _) => None,
        };
        let bodies = bodies::parse_bodies(path, &file, d)?;
        let output_times = file.integrator.output_times.clone();
        if let Some(t) = output_times
            .iter()
            .find(|&&t| !(t.is_finite() && t > 0.0 && t < file.t_end))
        {
            return Err(invalid(
                path,
                format!(
                    "integrator.output_times: {t} is not in (0, t_end = {})",
                    file.t_end
                ),
            ));
        }
        let scene = Self {
            path: path.to_path_buf(),
            name: file.name,
            dimension: d,
            t_end: file.t_end,
            lo: domain.lo.clone(),
            hi: domain.hi.clone(),
            boundary,
            initial,
            physics,
            scheme,
            scheme_options: file.scheme.clone(),
            seed: file.seed,
            knudsen: file.physics.knudsen,
            method,
            control,
            bdf_max_order,
            output_times,
            bodies,
        };
        scene.check_scheme_supports_effects()?;
        Ok(scene)
    }

    /// The effects the scene declares, by name: `inviscid_flux` (always), `eos = <name>`,
    /// and `viscosity` / `gravity` / `bodies` when present.
    pub fn declared_effects(&self) -> Vec<String> {
        let mut effects = vec![
            "inviscid_flux".to_string(),
            format!("eos = {}", self.physics.eos),
        ];
        if self.physics.viscosity.is_some() {
            effects.push("viscosity".to_string());
        }
        if self.physics.gravity.is_some() {
            effects.push("gravity".to_string());
        }
        if self.knudsen.is_some() {
            effects.push("knudsen".to_string());
        }
        if !self.bodies.is_empty() {
            effects.push("bodies".to_string());
        }
        effects
    }

    /// Refuses unimplemented scheme kinds and effects the chosen scheme cannot simulate.
    fn check_scheme_supports_effects(&self) -> Result<(), SceneError> {
        let kind = self.scheme.kind.as_str();
        if !SCHEME_KINDS
            .iter()
            .any(|&(k, implemented)| k == kind && implemented)
        {
            return Err(SceneError::NotImplemented {
                scheme: kind.to_string(),
            });
        }
        let supported: &[&str] = match kind {
            "fv" => &["inviscid_flux", "eos = ideal_gas", "gravity"],
            "kpm" => &["inviscid_flux", "eos = ideal_gas", "knudsen"],
            "sph" => &[
                "inviscid_flux",
                "eos = ideal_gas",
                "eos = isentropic",
                "eos = tait",
                "viscosity",
                "gravity",
                "bodies",
            ],
            "fvpm" => &["inviscid_flux", "eos = ideal_gas", "bodies"],
            _ => &[],
        };
        match self
            .declared_effects()
            .into_iter()
            .find(|e| !supported.contains(&e.as_str()))
        {
            Some(effect) => Err(SceneError::UnsupportedEffect {
                scheme: kind.to_string(),
                effect,
            }),
            None => Ok(()),
        }
    }

    /// The scheme and its initial state at t = 0.
    pub fn build(&self) -> Result<(Box<dyn Scheme>, Vec<f64>), SceneError> {
        match self.scheme.kind.as_str() {
            "fv" => build_fv(self),
            "fvpm" => crate::scheme::fvpm::scene::build_from_scene(self),
            "kpm" => crate::scheme::kpm::build_from_scene(self),
            "sph" => crate::scheme::sph::build_from_scene(self),
            other => Err(SceneError::NotImplemented {
                scheme: other.to_string(),
            }),
        }
    }

    /// Cells along each axis of a grid scheme: `resolution` along x and cells of the same width
    /// on the other axes, round(resolution · L_k / L_x), at least one.
    pub fn grid_cells(&self) -> Vec<usize> {
        let width = (self.hi[0] - self.lo[0]) / self.scheme.resolution as f64;
        (0..self.dimension)
            .map(|k| {
                if k == 0 {
                    self.scheme.resolution
                } else {
                    (((self.hi[k] - self.lo[k]) / width).round() as usize).max(1)
                }
            })
            .collect()
    }
}

/// The one coupling point between scenes and the grid finite-volume scheme
/// ([`crate::scheme::fv`]), for D = 1, 2, 3.
fn build_fv(scene: &Scene) -> Result<(Box<dyn Scheme>, Vec<f64>), SceneError> {
    match scene.dimension {
        1 => build_fv_in::<1>(scene),
        2 => build_fv_in::<2>(scene),
        _ => build_fv_in::<3>(scene),
    }
}

fn build_fv_in<const D: usize>(scene: &Scene) -> Result<(Box<dyn Scheme>, Vec<f64>), SceneError> {
    use crate::scheme::fv::{Boundary, FvConfig, FvError, FvScheme};
    let fv = |e: FvError| SceneError::Scheme(format!("scheme 'fv': {e}"));
    let shape = || SceneError::Scheme(format!("scheme 'fv': the scene is not {D}-dimensional"));
    let cells: [usize; D] = scene.grid_cells().try_into().map_err(|_| shape())?;
    let lo: [f64; D] = scene.lo.clone().try_into().map_err(|_| shape())?;
    let hi: [f64; D] = scene.hi.clone().try_into().map_err(|_| shape())?;
    let boundary = std::array::from_fn(|k| match scene.boundary[k] {
        AxisBoundary::Transmissive => Boundary::Transmissive,
        AxisBoundary::Wall => Boundary::Wall,
        AxisBoundary::Periodic => Boundary::Periodic,
    });
    let config = FvConfig::new(
        cells,
        lo,
        hi,
        boundary,
        scene.initial.gamma(),
        scene.scheme.flux,
        scene.scheme.reconstruction,
    )
    .map_err(fv)?;
    let mut scheme = FvScheme::new(config).map_err(fv)?;
    if let Some(g) = &scene.physics.gravity {
        let g: [f64; D] = g.clone().try_into().map_err(|_| shape())?;
        scheme = scheme.with_gravity(g);
    }
    let x = scheme
        .initial_state(|c| scene.initial.primitive(c))
        .map_err(fv)?;
    Ok((Box::new(scheme), x))
}

fn parse_boundary(
    path: &Path,
    spec: &BoundarySpec,
    d: usize,
) -> Result<Vec<AxisBoundary>, SceneError> {
    let names: Vec<&str> = AxisBoundary::ALL.iter().map(|b| b.name()).collect();
    let one = |name: &str| {
        AxisBoundary::ALL
            .into_iter()
            .find(|b| b.name() == name)
            .ok_or_else(|| {
                invalid(
                    path,
                    format!("domain.boundary: {}", one_of("boundary", name, &names)),
                )
            })
    };
    match spec {
        BoundarySpec::All(name) => Ok(vec![one(name)?; d]),
        BoundarySpec::PerAxis(list) if list.len() == d => list.iter().map(|n| one(n)).collect(),
        BoundarySpec::PerAxis(list) => Err(invalid(
            path,
            format!(
                "domain.boundary has {} entries; dimension = {d} needs {d} (or one string)",
                list.len()
            ),
        )),
    }
}

fn velocity(path: &Path, key: &str, spec: &VelocitySpec, d: usize) -> Result<[f64; 3], SceneError> {
    let mut v = [0.0; 3];
    match spec {
        VelocitySpec::Along(u) => v[0] = *u,
        VelocitySpec::Vector(list) if list.len() == d => v[..d].copy_from_slice(list),
        VelocitySpec::Vector(list) => {
            return Err(invalid(
                path,
                format!(
                    "{key}.u has {} components; dimension = {d} needs {d} (or one number)",
                    list.len()
                ),
            ))
        }
    }
    if v.iter().any(|c| !c.is_finite()) {
        return Err(invalid(path, format!("{key}.u must be finite")));
    }
    Ok(v)
}

/// ρ > 0 and p ≥ 0, finite (a zero pressure is allowed: the cold gas of Noh's problem).
fn physical_state(
    path: &Path,
    key: &str,
    rho: f64,
    u: [f64; 3],
    p: f64,
) -> Result<Primitive<3>, SceneError> {
    if !(rho.is_finite() && rho > 0.0) {
        return Err(invalid(path, format!("{key}.rho = {rho} must be positive")));
    }
    if !(p.is_finite() && p >= 0.0) {
        return Err(invalid(path, format!("{key}.p = {p} must not be negative")));
    }
    Ok(Primitive {
        rho,
        velocity: u,
        p,
    })
}

fn gamma(path: &Path, key: &str, gamma: f64) -> Result<f64, SceneError> {
    if gamma.is_finite() && gamma > 1.0 {
        Ok(gamma)
    } else {
        Err(invalid(
            path,
            format!("{key}.gamma = {gamma} must be greater than 1"),
        ))
    }
}

fn parse_initial(
    path: &Path,
    file: &SceneFile,
    d: usize,
    boundary: &[AxisBoundary],
) -> Result<InitialCondition, SceneError> {
    let state = |key: &str, s: &StateSpec| {
        physical_state(path, key, s.rho, velocity(path, key, &s.u, d)?, s.p)
    };
    let i = &file.initial;
    let given = [
        i.riemann.is_some(),
        i.uniform.is_some(),
        i.sedov.is_some(),
        i.noh.is_some(),
        i.taylor_green.is_some(),
        i.entropy_wave.is_some(),
        i.scalar_riemann.is_some(),
        i.four_quadrant.is_some(),
    ];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(invalid(
            path,
            "[initial] needs exactly one of: riemann, uniform, sedov, noh, taylor_green, \
             entropy_wave, scalar_riemann, four_quadrant",
        ));
    }
    if let Some(r) = &i.scalar_riemann {
        if file.scheme.kind != "kpm" || d != 1 {
            return Err(invalid(
                path,
                "initial.scalar_riemann needs dimension = 1 and scheme kind = \"kpm\" (law = \"burgers\")",
            ));
        }
        if ![r.x0, r.left, r.right].iter().all(|v| v.is_finite()) {
            return Err(invalid(
                path,
                "initial.scalar_riemann values must be finite",
            ));
        }
        return Ok(InitialCondition::ScalarRiemann {
            x0: r.x0,
            left: r.left,
            right: r.right,
        });
    }
    let positive = |key: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(invalid(path, format!("{key} = {v} must be positive")))
        }
    };
    let non_negative = |key: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(invalid(path, format!("{key} = {v} must not be negative")))
        }
    };
    if let Some(q) = &i.four_quadrant {
        if d != 2 {
            return Err(invalid(path, "initial.four_quadrant needs dimension = 2"));
        }
        if !(q.x0.is_finite() && q.y0.is_finite()) {
            return Err(invalid(
                path,
                "initial.four_quadrant.x0 and y0 must be finite",
            ));
        }
        return Ok(InitialCondition::FourQuadrant {
            x0: q.x0,
            y0: q.y0,
            gamma: gamma(path, "initial.four_quadrant", q.gamma)?,
            states: [
                state("initial.four_quadrant.ne", &q.ne)?,
                state("initial.four_quadrant.nw", &q.nw)?,
                state("initial.four_quadrant.sw", &q.sw)?,
                state("initial.four_quadrant.se", &q.se)?,
            ],
        });
    }
    if let Some(r) = &i.riemann {
        if !r.x0.is_finite() {
            return Err(invalid(path, "initial.riemann.x0 must be finite"));
        }
        return Ok(InitialCondition::Riemann {
            x0: r.x0,
            gamma: gamma(path, "initial.riemann", r.gamma)?,
            left: state("initial.riemann.left", &r.left)?,
            right: state("initial.riemann.right", &r.right)?,
        });
    }
    if let Some(u) = &i.uniform {
        return Ok(InitialCondition::Uniform {
            gamma: gamma(path, "initial.uniform", u.gamma)?,
            state: physical_state(
                path,
                "initial.uniform",
                u.rho,
                velocity(path, "initial.uniform", &u.u, d)?,
                u.p,
            )?,
        });
    }
    if let Some(s) = &i.sedov {
        return Ok(InitialCondition::Sedov {
            gamma: gamma(path, "initial.sedov", s.gamma)?,
            rho: positive("initial.sedov.rho", s.rho)?,
            energy: positive("initial.sedov.energy", s.energy)?,
            radius: positive("initial.sedov.radius", s.radius)?,
            p_ambient: non_negative("initial.sedov.p_ambient", s.p_ambient)?,
        });
    }
    if let Some(w) = &i.entropy_wave {
        if !(w.amplitude.is_finite() && (0.0..1.0).contains(&w.amplitude)) {
            return Err(invalid(
                path,
                format!(
                    "initial.entropy_wave.amplitude = {} must be in [0, 1) (ρ > 0)",
                    w.amplitude
                ),
            ));
        }
        if w.wavenumber == 0 {
            return Err(invalid(path, "initial.entropy_wave.wavenumber must be ≥ 1"));
        }
        if boundary[0] != AxisBoundary::Periodic {
            return Err(invalid(
                path,
                "initial.entropy_wave needs a periodic first axis (domain.boundary)",
            ));
        }
        return Ok(InitialCondition::EntropyWave {
            gamma: gamma(path, "initial.entropy_wave", w.gamma)?,
            rho: positive("initial.entropy_wave.rho", w.rho)?,
            amplitude: w.amplitude,
            state: physical_state(
                path,
                "initial.entropy_wave",
                w.rho,
                velocity(path, "initial.entropy_wave", &w.u, d)?,
                w.p,
            )?,
            wavenumber: w.wavenumber,
            lo: file.domain.lo[0],
            length: file.domain.hi[0] - file.domain.lo[0],
        });
    }
    if let Some(t) = &i.taylor_green {
        if d != 2 {
            return Err(invalid(path, "initial.taylor_green needs dimension = 2"));
        }
        let gamma = t.gamma.unwrap_or(1.0);
        if !(gamma.is_finite() && gamma >= 1.0) {
            return Err(invalid(
                path,
                format!("initial.taylor_green.gamma = {gamma} must be at least 1"),
            ));
        }
        return Ok(InitialCondition::TaylorGreen {
            gamma,
            rho: positive("initial.taylor_green.rho", t.rho)?,
            u0: positive("initial.taylor_green.u0", t.u0)?,
            p0: positive("initial.taylor_green.p0", t.p0)?,
        });
    }
    let n = i
        .noh
        .as_ref()
        .expect("exactly one initial condition is present");
    Ok(InitialCondition::Noh {
        gamma: gamma(path, "initial.noh", n.gamma)?,
        rho: positive("initial.noh.rho", n.rho)?,
        u0: positive("initial.noh.u0", n.u0)?,
        p: non_negative("initial.noh.p", n.p)?,
    })
}

fn parse_physics(path: &Path, file: &SceneFile, d: usize) -> Result<Physics, SceneError> {
    let physics = &file.physics;
    if !EOS_NAMES.contains(&physics.eos.as_str()) {
        return Err(invalid(
            path,
            format!(
                "physics.eos: {}",
                one_of("equation of state", &physics.eos, &EOS_NAMES)
            ),
        ));
    }
    let viscosity = match &physics.viscosity {
        Some(v) if !(v.nu.is_finite() && v.nu >= 0.0) => {
            return Err(invalid(
                path,
                format!("physics.viscosity.nu = {} must not be negative", v.nu),
            ))
        }
        v => v.as_ref().map(|v| v.nu),
    };
    if let Some(g) = &physics.gravity {
        if g.len() != d || g.iter().any(|c| !c.is_finite()) {
            return Err(invalid(
                path,
                format!("physics.gravity needs {d} finite components, got {g:?}"),
            ));
        }
    }
    Ok(Physics {
        eos: physics.eos.clone(),
        viscosity,
        gravity: physics.gravity.clone(),
    })
}

fn parse_scheme(path: &Path, file: &SceneFile) -> Result<SchemeChoice, SceneError> {
    let s = &file.scheme;
    let kinds: Vec<&str> = SCHEME_KINDS.iter().map(|k| k.0).collect();
    if !kinds.contains(&s.kind.as_str()) {
        return Err(invalid(
            path,
            format!("scheme.kind: {}", one_of("scheme", &s.kind, &kinds)),
        ));
    }
    if s.resolution == 0 {
        return Err(invalid(path, "scheme.resolution must be at least 1"));
    }
    if !SCHEME_KINDS
        .iter()
        .any(|&(k, implemented)| k == s.kind && implemented)
    {
        return Err(SceneError::NotImplemented {
            scheme: s.kind.clone(),
        });
    }
    let allowed = scheme_option_keys(&s.kind);
    if let Some(key) = s
        .present_option_keys()
        .into_iter()
        .find(|k| !allowed.contains(k))
    {
        return Err(invalid(
            path,
            format!(
                "scheme.{key} does not apply to scheme '{}' (its keys: {})",
                s.kind,
                allowed.join(", ")
            ),
        ));
    }
    let flux = Flux::from_name(s.flux.as_deref().unwrap_or("hllc"))
        .map_err(|e| invalid(path, format!("scheme.flux: {e}")))?;
    let reconstruction = match (
        s.reconstruction.as_deref().unwrap_or("first_order"),
        &s.limiter,
    ) {
        ("first_order", None) => Reconstruction::FirstOrder,
        ("first_order", Some(_)) => {
            return Err(invalid(
                path,
                "scheme.limiter applies to reconstruction = \"muscl\" only",
            ))
        }
        ("muscl", limiter) => Reconstruction::Muscl(
            Limiter::from_name(limiter.as_deref().unwrap_or("minmod"))
                .map_err(|e| invalid(path, format!("scheme.limiter: {e}")))?,
        ),
        (other, _) => {
            return Err(invalid(
                path,
                format!(
                    "scheme.reconstruction: {}",
                    one_of("reconstruction", other, &["first_order", "muscl"])
                ),
            ))
        }
    };
    Ok(SchemeChoice {
        kind: s.kind.clone(),
        resolution: s.resolution,
        flux,
        reconstruction,
    })
}

fn parse_integrator(path: &Path, file: &SceneFile) -> Result<(Method, StepControl), SceneError> {
    let i = &file.integrator;
    let method = Method::from_name(&i.method)
        .map_err(|e| invalid(path, format!("integrator.method: {e}")))?;
    let positive = |key: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(invalid(
                path,
                format!("integrator.{key} = {v} must be positive"),
            ))
        }
    };
    let control = match (i.cfl, i.dt, i.rtol, i.atol) {
        (Some(_), Some(_), _, _) => {
            return Err(invalid(path, "integrator: give either cfl or dt, not both"))
        }
        (Some(_), _, Some(_), _)
        | (_, Some(_), Some(_), _)
        | (Some(_), _, _, Some(_))
        | (_, Some(_), _, Some(_)) => {
            return Err(invalid(
                path,
                "integrator: rtol/atol cannot be combined with cfl or dt",
            ))
        }
        (Some(c), None, None, None) => StepControl::Cfl {
            courant: positive("cfl", c)?,
        },
        (None, Some(dt), None, None) => StepControl::Fixed {
            dt: positive("dt", dt)?,
        },
        (None, None, Some(r), a) => StepControl::Adaptive {
            rtol: positive("rtol", r)?,
            atol: positive("atol", a.unwrap_or(r))?,
            initial_dt: None,
        },
        (None, None, None, _) => {
            return Err(invalid(
                path,
                "integrator needs one of: cfl, dt, rtol (with optional atol)",
            ))
        }
    };
    let adaptive = matches!(control, StepControl::Adaptive { .. });
    if method.is_adaptive() != adaptive {
        let needs = if method.is_adaptive() {
            "rtol/atol"
        } else {
            "cfl or dt"
        };
        return Err(invalid(
            path,
            format!("integrator.method = \"{method}\" needs {needs}"),
        ));
    }
    Ok((method, control))
}
