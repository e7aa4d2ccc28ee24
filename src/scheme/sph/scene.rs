//! The one coupling point between scenes and the SPH scheme.
//!
//! | scene key | meaning here |
//! | --- | --- |
//! | `scheme.resolution` | particles per unit length (of the left state for a Riemann problem) |
//! | `scheme.kernel` | a [`KernelKind`] name (default `cubic_spline`) |
//! | `scheme.density` | `summation` (default), `continuity` (seed eq. 2.7) or `continuity_volume` (ρ_i Σ_j (m/ρ_j) v_ij·∇W_ij, [`ContinuityForm::Volume`]) |
//! | `scheme.artificial_viscosity` | `{ alpha, beta, epsilon }` (seed eq. 2.12), each defaulting to the gas-dynamics set (1, 2, 0.01), so `{}` is that set; absent: off |
//! | `scheme.background_pressure` | p_b added to the equation of state (default 0; [`SphConfig::background_pressure`]) |
//! | `scheme.density_diffusion` | δ of the δ-SPH density diffusion (continuity only, `density.rs`); absent: off |
//! | `scheme.particle_shifting` | velocity scale U of the shifting velocity (`shifting.rs`), or `{ velocity = U, mode = "transport_velocity" (default) \| "post_step", every = k }` ([`ShiftingMode`]: post_step moves the positions by Δt δv after every k-th step, default k = 1, and works with leapfrog); absent: off |
//! | `scheme.initial_density` | density by continuity: `summation` (eq. 2.6 of the initial particles) or `prescribed` (the scene's ρ) start, [`InitialDensity`]; default `summation`, `prescribed` with a `fluid_box` or `[initial.taylor_green]` |
//! | `scheme.volume_constraint` | `true`: densities read as s ρ_i so that Σ m/ρ = |Ω| (`volume_constraint.rs`; continuity, fully periodic); default false |
//! | `scheme.jacobian` | the implicit integrators' Jacobian ([`JacobianSource`]): `auto` (default: the analytic one of `jacobian.rs` where it covers the scene), `analytic` (refused by name where it does not), `finite_difference` (coloured, on the full neighbour pattern) |
//! | `scheme.jacobian_exact_positions` | `true`: the analytic Jacobian's position rows keep all of the transport shift's derivatives ∂δv_i/∂(x, ρ); default `false`: only ∂ẋ^a_i/∂x^a_i and ∂ẋ^a_i/∂v^a_i = 1, exact without shifting, and the linear solver then eliminates the positions before its LU (`sparsity.rs`, `pmol_integrators::schur_complement_lu`) |
//! | `scheme.smoothing_length` | `{ factor = η }`: h_i = η (m/ρ_i)^{1/d} (default η = [`DEFAULT_ETA`]), or `{ fixed = h }` |
//! | `scheme.density_diffusion` | δ of the δ-SPH density diffusion (Molteni & Colagrossi 2009, `density_diffusion.rs`), continuity only; absent: off |
//! | `scheme.energy` | `symmetric` (default) or `one_sided` form of seed eq. 2.8 ([`EnergyForm`]) |
//! | `scheme.fluid_box` | `{ lo, hi }`: with `[initial.uniform]`, only the lattice particles inside this box are fluid at t = 0 (partial fill, e.g. a water column or a tank with a free surface); wall layers line the whole domain |
//! | `scheme.neighbor_skin` | the neighbour list's Verlet skin as a fraction of the interaction radius (default [`DEFAULT_SKIN_FRACTION`]); the results do not depend on it (pairs beyond the support are skipped exactly), only the list's size and how often it is rebuilt, and, for the implicit integrators, the finite-difference Jacobian's pattern (support + skin) and how often the analytic one's is redrawn (at half the skin) |
//! | `scheme.wall_slip` | with walls: `frozen` (default), `no_slip` or `free_slip`, the wall velocity of the viscous terms ([`WallSlip`], `walls.rs`) |
//! | `physics.eos` | `ideal_gas`; `isentropic` (K = p/ρ^γ of the uniform state); `tait` (ρ₀ = ρ and c₀ = √(γ p/ρ) of the uniform state, so that the scene's p is the Tait stiffness ρ₀c₀²/γ) |
//! | `physics.viscosity`, `physics.gravity` | the Morris viscous term and the body force |
//! | `domain.boundary` | `periodic`; `transmissive` (frozen buffer particles [`BUFFER_SUPPORTS`] kernel supports wide beyond the ends); `wall` (Adami boundary particles, [`WALL_SUPPORTS`] supports deep, `walls.rs`; with lattice initial conditions, and not mixed with transmissive axes) |
//!
//! With density by continuity a scene starts from the summation density of its particles
//! ([`InitialDensity::Summation`]), except with a `fluid_box`, where it starts from the
//! prescribed density ([`InitialDensity::Prescribed`]): the summation density of a particle
//! at a free surface lacks the missing neighbours' share and would start the surface with a
//! tension. `scheme.initial_density` overrides either choice. (On Sod the prescribed, sharp
//! start measures L1 = 1.89e-2 against 6.78e-3 for the summed one.)
//!
//! `[initial.riemann]` is 1D only, with the ideal gas; `[initial.uniform]` is a lattice in
//! 1/2/3D ([`ParticleSet::lattice`]). `[initial.taylor_green]` is a lattice on the periodic
//! unit square with `eos = "tait"`: ρ0 = ρ, c0 = √(γ p0/ρ), so a scene sets the Mach number
//! Ma = U/c0 through p0 = ρ U²/(γ Ma²) (e.g. γ = 1, ρ = U = 1: p0 = 1/Ma², 100 for Ma = 0.1).

use super::{
    ArtificialViscosity, ContinuityForm, DensityMethod, EnergyForm, EquationOfState,
    InitialDensity, JacobianSource, ParticleSet, ShiftingMode, SmoothingLength, SphConfig,
    SphScheme, WallSlip, DEFAULT_SKIN_FRACTION, WALL_SUPPORTS,
};
use crate::kernel::{Kernel, KernelKind};
use crate::scene::format::ParticleShiftingSection;
use crate::scene::{AxisBoundary, InitialCondition, Scene, SceneError};
use crate::scheme::Scheme;

/// Width of the frozen buffer beyond a transmissive end, in kernel supports of the largest h.
pub const BUFFER_SUPPORTS: f64 = 3.0;

/// Default η of h = η (m/ρ)^{1/d}.
pub const DEFAULT_ETA: f64 = 1.2;

pub(super) fn error(message: impl std::fmt::Display) -> SceneError {
    SceneError::Scheme(format!("scheme 'sph': {message}"))
}

/// Builds the SPH scheme and its initial state from a validated scene (D = 1, 2, 3).
pub fn build_from_scene(scene: &Scene) -> Result<(Box<dyn Scheme>, Vec<f64>), SceneError> {
    match scene.dimension {
        1 => build_in::<1>(scene),
        2 => build_in::<2>(scene),
        _ => build_in::<3>(scene),
    }
}

fn build_in<const D: usize>(scene: &Scene) -> Result<(Box<dyn Scheme>, Vec<f64>), SceneError> {
    if !scene.bodies.is_empty() {
        return super::bodies::scene::build_in::<D>(scene);
    }
    let scheme = build_scheme::<D>(scene)?;
    let x = scheme.initial_state();
    Ok((Box::new(scheme), x))
}

/// The SPH scheme of a `D`-dimensional scene, as its concrete type (for tests and studies that
/// read SPH-specific state such as [`SphScheme::effect_evaluations`]); its initial state is
/// [`SphScheme::initial_state`].
pub fn build_scheme<const D: usize>(scene: &Scene) -> Result<SphScheme<D>, SceneError> {
    if !scene.bodies.is_empty() {
        return Err(error(
            "the scene has [[bodies]]: build it with sph::bodies::build_coupled",
        ));
    }
    let (config, particles) = config_and_particles::<D>(scene)?;
    SphScheme::new(config, particles).map_err(error)
}

/// The checked configuration and the particle set of a `D`-dimensional scene (without the
/// effects of `[[bodies]]`, which `bodies/scene.rs` applies).
pub(super) fn config_and_particles<const D: usize>(
    scene: &Scene,
) -> Result<(SphConfig<D>, ParticleSet<D>), SceneError> {
    let options = &scene.scheme_options;
    let shape = || error(format!("the scene is not {D}-dimensional"));
    let lo: [f64; D] = scene.lo.clone().try_into().map_err(|_| shape())?;
    let hi: [f64; D] = scene.hi.clone().try_into().map_err(|_| shape())?;
    let mut periodic = [false; D];
    let mut walls = [false; D];
    for (axis, boundary) in scene.boundary.iter().enumerate().take(D) {
        match boundary {
            AxisBoundary::Periodic => periodic[axis] = true,
            AxisBoundary::Transmissive => {}
            AxisBoundary::Wall => walls[axis] = true,
        }
    }
    let any_wall = walls.contains(&true);
    if any_wall && (0..D).any(|k| !periodic[k] && !walls[k]) {
        return Err(error(
            "walls combine with periodic axes only, not with transmissive ones",
        ));
    }
    // Frozen particles beyond the open ends: buffers of a transmissive end, or wall layers.
    let frozen_supports = if any_wall {
        WALL_SUPPORTS
    } else {
        BUFFER_SUPPORTS
    };
    let kernel = KernelKind::from_name(options.kernel.as_deref().unwrap_or("cubic_spline"))
        .map_err(|e| error(format!("scheme.kernel: {e}")))?;
    let (density, continuity_form) = match options.density.as_deref().unwrap_or("summation") {
        "summation" => (DensityMethod::Summation, ContinuityForm::Mass),
        "continuity" => (DensityMethod::Continuity, ContinuityForm::Mass),
        "continuity_volume" => (DensityMethod::Continuity, ContinuityForm::Volume),
        other => {
            return Err(error(format!(
                "scheme.density: unknown '{other}'; expected summation, continuity or \
                 continuity_volume"
            )))
        }
    };
    let smoothing_length = match &options.smoothing_length {
        None => SmoothingLength::Variable { eta: DEFAULT_ETA },
        Some(s) => match (s.factor, s.fixed) {
            (Some(eta), None) => SmoothingLength::Variable { eta },
            (None, Some(h)) => SmoothingLength::Fixed(h),
            _ => {
                return Err(error(
                    "scheme.smoothing_length needs exactly one of: factor, fixed",
                ))
            }
        },
    };
    let artificial_viscosity = options
        .artificial_viscosity
        .as_ref()
        .map(|a| ArtificialViscosity {
            alpha: a.alpha,
            beta: a.beta,
            epsilon: a.epsilon,
        });
    if options.density_diffusion.is_some() && density != DensityMethod::Continuity {
        return Err(error(
            "scheme.density_diffusion acts on density by continuity only",
        ));
    }
    let energy_form = match options.energy.as_deref() {
        None => EnergyForm::Symmetric,
        Some(name) => EnergyForm::from_name(name).ok_or_else(|| {
            error(format!(
                "scheme.energy: unknown '{name}'; expected symmetric or one_sided"
            ))
        })?,
    };
    let fluid_box = match &options.fluid_box {
        None => None,
        Some(b) => {
            let lo_box: [f64; D] = b.lo.clone().try_into().map_err(|_| shape())?;
            let hi_box: [f64; D] = b.hi.clone().try_into().map_err(|_| shape())?;
            if (0..D).any(|k| !(lo[k] <= lo_box[k] && lo_box[k] < hi_box[k] && hi_box[k] <= hi[k]))
            {
                return Err(error(format!(
                    "scheme.fluid_box {lo_box:?}..{hi_box:?} must be a non-empty box inside \
                     the domain {lo:?}..{hi:?}"
                )));
            }
            if !matches!(scene.initial, InitialCondition::Uniform { .. }) {
                return Err(error("scheme.fluid_box needs [initial.uniform]"));
            }
            Some((lo_box, hi_box))
        }
    };
    let wall_slip = match options.wall_slip.as_deref() {
        None => WallSlip::Frozen,
        Some(name) => WallSlip::from_name(name).ok_or_else(|| {
            error(format!(
                "scheme.wall_slip: unknown '{name}'; expected frozen, no_slip or free_slip"
            ))
        })?,
    };
    if wall_slip != WallSlip::Frozen && !any_wall {
        return Err(error(
            "scheme.wall_slip needs walls (domain.boundary = \"wall\")",
        ));
    }
    let background_pressure = options.background_pressure.unwrap_or(0.0);
    let gamma = scene.initial.gamma();
    let per_unit_length = scene.scheme.resolution;
    let h_estimate = |spacing: f64| match smoothing_length {
        SmoothingLength::Fixed(h) => h,
        SmoothingLength::Variable { eta } => eta * spacing,
    };
    let (eos, particles) = match &scene.initial {
        InitialCondition::Riemann { x0, right, .. } => {
            if D != 1 {
                return Err(error("[initial.riemann] is supported in 1D only"));
            }
            if periodic[0] || walls[0] {
                return Err(error("a Riemann problem needs transmissive ends"));
            }
            if scene.physics.eos != "ideal_gas" {
                return Err(error("a Riemann problem needs eos = \"ideal_gas\""));
            }
            let left = scene
                .initial
                .primitive::<D>(&std::array::from_fn(|_| x0 - 1.0));
            let right_state = scene
                .initial
                .primitive::<D>(&std::array::from_fn(|_| x0 + 1.0));
            let spacing_right = left.rho / (per_unit_length as f64 * right.rho);
            let spacing = spacing_right.max(1.0 / per_unit_length as f64);
            let width = BUFFER_SUPPORTS * kernel.support() * h_estimate(spacing);
            let set = ParticleSet::riemann_1d(
                lo[0],
                hi[0],
                *x0,
                left,
                right_state,
                per_unit_length,
                width,
            );
            (EquationOfState::IdealGas { gamma }, set)
        }
        InitialCondition::Uniform { state, .. } => {
            let eos = match scene.physics.eos.as_str() {
                "ideal_gas" => EquationOfState::IdealGas { gamma },
                "isentropic" => EquationOfState::Isentropic {
                    k: state.p / state.rho.powf(gamma),
                    gamma,
                },
                _ => EquationOfState::WeaklyCompressible {
                    rho0: state.rho,
                    c0: (gamma * state.p / state.rho).sqrt(),
                    gamma,
                },
            };
            let spacing = 1.0 / per_unit_length as f64;
            let width = frozen_supports * kernel.support() * h_estimate(spacing);
            let buffer = periodic.map(|p| !p);
            let mut set = ParticleSet::lattice(lo, hi, per_unit_length, buffer, width, |x| {
                scene.initial.primitive(x)
            });
            if let Some((lo_box, hi_box)) = fluid_box {
                set.retain_moving(|x| (0..D).all(|k| lo_box[k] < x[k] && x[k] < hi_box[k]));
                if set.moving == 0 {
                    return Err(error(
                        "scheme.fluid_box holds no lattice particle; enlarge it or raise \
                         scheme.resolution",
                    ));
                }
            }
            (eos, set)
        }
        // The Taylor–Green vortex: a lattice with the exact velocity field on the periodic unit
        // square, weakly compressible with ρ0 = ρ and c0 = √(γ p0/ρ) (Ma = U/c0 set by p0). With
        // density by continuity the particles start at the density whose Tait pressure is the
        // exact variation p − p0 (the scene's background pressure, if any, is a constant on
        // top); by summation they start at uniform density and the O(ρU²) pressure field
        // builds up through acoustic waves in the first acoustic times.
        InitialCondition::TaylorGreen { rho, p0, .. } => {
            if scene.physics.eos != "tait" {
                return Err(error("[initial.taylor_green] needs eos = \"tait\""));
            }
            if periodic.iter().any(|p| !p)
                || lo.iter().any(|&l| l != 0.0)
                || hi.iter().any(|&h| h != 1.0)
            {
                return Err(error(
                    "[initial.taylor_green] needs the periodic unit square [0, 1]²",
                ));
            }
            let eos = EquationOfState::WeaklyCompressible {
                rho0: *rho,
                c0: (gamma * p0 / rho).sqrt(),
                gamma,
            };
            let mut set = ParticleSet::lattice(lo, hi, per_unit_length, [false; D], 0.0, |x| {
                scene.initial.primitive(x)
            });
            for (density, &p) in set.densities.iter_mut().zip(&set.pressures) {
                *density = eos
                    .density_at_pressure(p - p0)
                    .ok_or_else(|| error(format!("no density has pressure {p}")))?;
            }
            (eos, set)
        }
        // The radially symmetric problems and the entropy wave on a lattice (equal spacing,
        // masses from the density); ideal gas only. Noh's buffers drift with the cold inflow
        // (`particles.rs`); Sedov's deposit is rescaled to the exact blast energy
        // (`rescale_sedov_deposit`). The entropy wave needs a periodic x axis (scene check).
        InitialCondition::Sedov { .. }
        | InitialCondition::Noh { .. }
        | InitialCondition::EntropyWave { .. }
        | InitialCondition::FourQuadrant { .. } => {
            if scene.physics.eos != "ideal_gas" {
                return Err(error(
                    "Sedov, Noh and entropy-wave problems need eos = \"ideal_gas\"",
                ));
            }
            let spacing = 1.0 / per_unit_length as f64;
            // Sedov's ambient gas is cold (p ≈ 0) and at rest: an open edge without buffer
            // particles exerts no force on it, and the blast must not reach the box anyway.
            let width = match scene.initial {
                InitialCondition::Sedov { .. } if !any_wall => 0.0,
                _ => frozen_supports * kernel.support() * h_estimate(spacing),
            };
            let buffer = periodic.map(|p| !p && width > 0.0);
            let mut set = ParticleSet::lattice(lo, hi, per_unit_length, buffer, width, |x| {
                scene.initial.primitive(x)
            });
            if let InitialCondition::Sedov {
                energy,
                radius,
                p_ambient,
                ..
            } = scene.initial
            {
                rescale_sedov_deposit(&mut set, &lo, &hi, gamma, energy, radius, p_ambient)?;
            }
            (EquationOfState::IdealGas { gamma }, set)
        }
        // Refused by the scene parser for every kind but kpm.
        InitialCondition::ScalarRiemann { .. } => {
            return Err(error(
                "[initial.scalar_riemann] is a kpm (law = \"burgers\") scene",
            ))
        }
    };
    let gravity = match &scene.physics.gravity {
        Some(g) => Some(<[f64; D]>::try_from(g.as_slice()).map_err(|_| shape())?),
        None => None,
    };
    // Taylor–Green by continuity starts from the densities of its exact pressure field (the
    // lattice's densities above), as a fluid box starts from the prescribed state.
    let prescribed_density = matches!(scene.initial, InitialCondition::TaylorGreen { .. })
        && density == DensityMethod::Continuity;
    let initial_density = match options.initial_density.as_deref() {
        _ if density != DensityMethod::Continuity && options.initial_density.is_some() => {
            return Err(error(
                "scheme.initial_density applies to density by continuity only",
            ))
        }
        Some("summation") => InitialDensity::Summation,
        Some("prescribed") => InitialDensity::Prescribed,
        Some(other) => {
            return Err(error(format!(
                "scheme.initial_density: unknown '{other}'; expected summation or prescribed"
            )))
        }
        None if fluid_box.is_some() || prescribed_density => InitialDensity::Prescribed,
        None => InitialDensity::Summation,
    };

    let (shifting_velocity, shifting_mode) = particle_shifting(options.particle_shifting.as_ref())?;
    let config = SphConfig::new(lo, hi, periodic, kernel, density, eos, smoothing_length)
        .map_err(error)?
        .with_artificial_viscosity(artificial_viscosity)
        .with_walls(walls)
        .with_viscosity(scene.physics.viscosity)
        .with_gravity(gravity)
        .with_energy_form(energy_form)
        .with_continuity_form(continuity_form)
        .with_density_diffusion(options.density_diffusion)
        .with_background_pressure(background_pressure)
        .with_particle_shifting(shifting_velocity)
        .with_shifting_mode(shifting_mode)
        .with_wall_slip(wall_slip)
        .with_volume_constraint(options.volume_constraint.unwrap_or(false))
        .with_jacobian(jacobian_source(options.jacobian.as_deref())?)
        .with_exact_position_rows(options.jacobian_exact_positions.unwrap_or(false))
        .with_initial_density(initial_density)
        .with_skin_fraction(neighbor_skin(options.neighbor_skin)?);
    config.validate().map_err(error)?;
    Ok((config, particles))
}

/// `scheme.neighbor_skin` (default [`DEFAULT_SKIN_FRACTION`]).
fn neighbor_skin(fraction: Option<f64>) -> Result<f64, SceneError> {
    match fraction {
        None => Ok(DEFAULT_SKIN_FRACTION),
        Some(f) if f.is_finite() && f >= 0.0 => Ok(f),
        Some(f) => Err(error(format!(
            "scheme.neighbor_skin = {f}: the skin fraction must be finite and ≥ 0"
        ))),
    }
}

/// `scheme.jacobian` (default auto).
fn jacobian_source(name: Option<&str>) -> Result<JacobianSource, SceneError> {
    match name {
        None => Ok(JacobianSource::Auto),
        Some(name) => JacobianSource::from_name(name).ok_or_else(|| {
            error(format!(
                "scheme.jacobian: unknown '{name}'; expected auto, analytic or finite_difference"
            ))
        }),
    }
}

/// The velocity scale and mode of `scheme.particle_shifting` (a number: the velocity scale
/// of the transport-velocity shift; a table: `{ velocity, mode, every }`).
fn particle_shifting(
    section: Option<&ParticleShiftingSection>,
) -> Result<(Option<f64>, ShiftingMode), SceneError> {
    let table = match section {
        None => return Ok((None, ShiftingMode::TransportVelocity)),
        Some(ParticleShiftingSection::VelocityScale(u)) => {
            return Ok((Some(*u), ShiftingMode::TransportVelocity))
        }
        Some(ParticleShiftingSection::Table(table)) => table,
    };
    let mode = match (table.mode.as_deref(), table.every) {
        (None | Some("transport_velocity"), None) => ShiftingMode::TransportVelocity,
        (None | Some("transport_velocity"), Some(_)) => {
            return Err(error(
                "scheme.particle_shifting.every applies to mode = \"post_step\" only",
            ))
        }
        (Some("post_step"), every) => ShiftingMode::PostStep {
            every: every.unwrap_or(1),
        },
        (Some(other), _) => {
            return Err(error(format!(
                "scheme.particle_shifting.mode: unknown '{other}'; expected transport_velocity \
                 or post_step"
            )))
        }
    };
    Ok((Some(table.velocity), mode))
}

/// The share of the Sedov blast energy `energy` (of the full line/circle/sphere) that lies in
/// the box: 1 per axis whose interval holds [−r, r], ½ per axis with a face on the symmetry
/// plane x_k = 0 (the ball is mirror-symmetric, so the shares multiply); `None` for any other
/// cut.
fn sedov_energy_share<const D: usize>(lo: &[f64; D], hi: &[f64; D], radius: f64) -> Option<f64> {
    let mut share = 1.0;
    for k in 0..D {
        if lo[k] <= -radius && hi[k] >= radius {
            continue;
        }
        if (lo[k] == 0.0 && hi[k] >= radius) || (hi[k] == 0.0 && lo[k] <= -radius) {
            share *= 0.5;
        } else {
            return None;
        }
    }
    Some(share)
}

/// Scales the pressure of the moving particles inside the Sedov deposit ball so that their
/// thermal energy Σ m p/((γ−1)ρ) above the ambient one is exactly the box's share of the blast
/// energy. A lattice holds a number of particles in the ball that is not |B_r|/Δx^d, so the
/// unscaled deposit of `initial.rs` would put a different energy into the SPH run than the
/// exact solution (`exact::sedov`) assumes, and the shock radius would be off by the fifth (3D)
/// or quarter (2D) root of that ratio. A box the share is not known for keeps the deposit.
fn rescale_sedov_deposit<const D: usize>(
    set: &mut ParticleSet<D>,
    lo: &[f64; D],
    hi: &[f64; D],
    gamma: f64,
    energy: f64,
    radius: f64,
    p_ambient: f64,
) -> Result<(), SceneError> {
    let inside: Vec<usize> = (0..set.moving)
        .filter(|&i| set.positions[i].iter().map(|c| c * c).sum::<f64>() < radius * radius)
        .collect();
    if inside.is_empty() {
        return Err(error(format!(
            "the Sedov deposit radius {radius} holds no particle; raise initial.sedov.radius \
             or scheme.resolution"
        )));
    }
    let Some(share) = sedov_energy_share(lo, hi, radius) else {
        return Ok(());
    };
    let deposited: f64 = inside
        .iter()
        .map(|&i| set.mass * (set.pressures[i] - p_ambient) / ((gamma - 1.0) * set.densities[i]))
        .sum();
    let scale = share * energy / deposited;
    for &i in &inside {
        set.pressures[i] = p_ambient + scale * (set.pressures[i] - p_ambient);
    }
    Ok(())
}
