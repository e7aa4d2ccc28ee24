//! The coupling between scenes and the kinetic particle method.
//!
//! Keys: `scheme.particles` (total, buffers included; default 100 000), `scheme.resolution`
//! (interpolation cells per unit length), `scheme.equilibrium` (default `maxwellian`),
//! `scheme.collisions` (default `projection`), `physics.knudsen` (ε, bgk and dsmc),
//! `scheme.velocity_components` (1, 2 or 3, default 1; `realisation.rs`), `scheme.molecule`
//! and `scheme.omega` (dsmc only; `dsmc.rs`), `scheme.law` (`euler`, default, or `burgers`
//! with `[initial.scalar_riemann]`; `burgers.rs`), `scheme.particle_dumps` (default false:
//! `particles_<k>.csv` at the output times and `particles_final.csv`),
//! `scheme.interpolation` (`cells`, default, or `kernel`), `scheme.kernel` (with `kernel`
//! interpolation; default `cubic_spline`), `seed` (default 0; listed in the summary's active
//! effects).

use super::burgers::{BurgersConfig, BurgersKpm};
use super::{Collisions, Equilibrium, Interpolation, KpmBoundary, KpmConfig, KpmScheme};
use crate::kernel::KernelKind;
use crate::scene::{AxisBoundary, Scene, SceneError};
use crate::scheme::Scheme;

/// Default total number of particles.
pub const DEFAULT_PARTICLES: usize = 100_000;
/// Width of a transmissive buffer in units of t_end·(|u| + √T) of the state at that end
/// (`boundary.rs` explains the choice).
pub const BUFFER_THERMAL_SPEEDS: f64 = 5.0;

fn error(message: impl std::fmt::Display) -> SceneError {
    SceneError::Scheme(format!("scheme 'kpm': {message}"))
}

/// The scheme and its initial state for a 1D scene.
pub fn build_from_scene(scene: &Scene) -> Result<(Box<dyn Scheme>, Vec<f64>), SceneError> {
    if scene.dimension != 1 {
        return Err(error(format!(
            "only dimension = 1 is implemented, the scene has {}",
            scene.dimension
        )));
    }
    let options = &scene.scheme_options;
    match options.law.as_deref().unwrap_or("euler") {
        "euler" => {}
        "burgers" => return build_burgers(scene),
        other => {
            return Err(error(format!(
                "scheme.law: unknown '{other}'; expected one of: euler, burgers"
            )))
        }
    }
    if scene.initial.scalar(0.0).is_some() {
        return Err(error(
            "initial.scalar_riemann needs scheme.law = \"burgers\"",
        ));
    }
    let equilibrium =
        Equilibrium::from_name(options.equilibrium.as_deref().unwrap_or("maxwellian"))
            .map_err(|e| error(format!("scheme.equilibrium: {e}")))?;
    let collisions = Collisions::from_scene(
        options.collisions.as_deref().unwrap_or("projection"),
        scene.knudsen,
        options.molecule.as_deref(),
        options.omega,
    )
    .map_err(|e| error(format!("scheme.collisions: {e}")))?;
    let interpolation = interpolation_of(scene)?;
    let (lo, hi) = (scene.lo[0], scene.hi[0]);
    let boundary = boundary_of(scene, |x: f64| {
        let w = scene.initial.primitive::<1>(&[x]);
        w.velocity[0].abs() + BUFFER_THERMAL_SPEEDS * (w.p / w.rho).max(0.0).sqrt()
    });
    let config = KpmConfig {
        lo,
        hi,
        resolution: scene.scheme.resolution,
        particles: options.particles.unwrap_or(DEFAULT_PARTICLES),
        gamma: scene.initial.gamma(),
        velocity_components: options.velocity_components.unwrap_or(1),
        equilibrium,
        collisions,
        interpolation,
        boundary,
        seed: scene.seed.unwrap_or(0),
    };
    let (scheme, x) =
        KpmScheme::new(config, |x| scene.initial.primitive::<1>(&[x])).map_err(error)?;
    let scheme = scheme.with_particle_dumps(options.particle_dumps.unwrap_or(false));
    Ok((Box::new(scheme), x))
}

/// `scheme.interpolation` and `scheme.kernel`.
fn interpolation_of(scene: &Scene) -> Result<Interpolation, SceneError> {
    let options = &scene.scheme_options;
    Ok(
        match (
            options.interpolation.as_deref().unwrap_or("cells"),
            &options.kernel,
        ) {
            ("cells", None) => Interpolation::Cells,
            ("cells", Some(_)) => {
                return Err(error(
                    "scheme.kernel applies to interpolation = \"kernel\" only",
                ))
            }
            ("kernel", kernel) => Interpolation::Kernel(
                KernelKind::from_name(kernel.as_deref().unwrap_or("cubic_spline"))
                    .map_err(|e| error(format!("scheme.kernel: {e}")))?,
            ),
            (other, _) => {
                return Err(error(format!(
                    "scheme.interpolation: unknown '{other}'; expected one of: cells, kernel"
                )))
            }
        },
    )
}

/// The ends: periodic, wall, or transmissive with buffers wide enough for t_end·`speed` at
/// either end (`boundary.rs`).
fn boundary_of(scene: &Scene, speed: impl Fn(f64) -> f64) -> KpmBoundary {
    let (lo, hi) = (scene.lo[0], scene.hi[0]);
    match scene.boundary[0] {
        AxisBoundary::Periodic => KpmBoundary::Periodic,
        AxisBoundary::Wall => KpmBoundary::Wall,
        AxisBoundary::Transmissive => {
            let width = scene.t_end * speed(lo).max(speed(hi));
            let spacing = 1.0 / scene.scheme.resolution as f64;
            KpmBoundary::Transmissive {
                buffer_cells: (width / spacing).ceil() as usize,
            }
        }
    }
}

/// `law = "burgers"` with `[initial.scalar_riemann]` (`burgers.rs`); the gas keys are refused.
fn build_burgers(scene: &Scene) -> Result<(Box<dyn Scheme>, Vec<f64>), SceneError> {
    let options = &scene.scheme_options;
    if scene.initial.scalar(0.0).is_none() {
        return Err(error(
            "scheme.law = \"burgers\" needs [initial.scalar_riemann]",
        ));
    }
    let gas_keys = [
        ("scheme.equilibrium", options.equilibrium.is_some()),
        (
            "scheme.collisions",
            options
                .collisions
                .as_deref()
                .is_some_and(|c| c != "projection"),
        ),
        (
            "scheme.velocity_components",
            options.velocity_components.is_some(),
        ),
        ("scheme.molecule", options.molecule.is_some()),
        ("scheme.omega", options.omega.is_some()),
        ("physics.knudsen", scene.knudsen.is_some()),
    ];
    if let Some((key, _)) = gas_keys.iter().find(|(_, given)| *given) {
        return Err(error(format!(
            "{key} does not apply to law = \"burgers\" (projection onto the two-delta realisation only)"
        )));
    }
    let interpolation = interpolation_of(scene)?;
    // One extra cell: the buffer must also cover the particles at rest next to the end.
    let boundary = match boundary_of(scene, |x| scene.initial.scalar(x).unwrap_or(0.0).abs()) {
        KpmBoundary::Transmissive { buffer_cells } => KpmBoundary::Transmissive {
            buffer_cells: buffer_cells + 1,
        },
        other => other,
    };
    let config = BurgersConfig {
        lo: scene.lo[0],
        hi: scene.hi[0],
        resolution: scene.scheme.resolution,
        particles: options.particles.unwrap_or(DEFAULT_PARTICLES),
        interpolation,
        boundary,
        seed: scene.seed.unwrap_or(0),
    };
    let (scheme, x) =
        BurgersKpm::new(config, |x| scene.initial.scalar(x).unwrap_or(0.0)).map_err(error)?;
    let scheme = scheme.with_particle_dumps(options.particle_dumps.unwrap_or(false));
    Ok((Box::new(scheme), x))
}
