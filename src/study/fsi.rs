//! Measurements of the fluid–structure cases against their exact references (issue 7), shared
//! by the tests (`tests/fsi_*.rs`) and the paper (`pmol paper`, section 6): the prescribed
//! piston against Rankine–Hugoniot (`crate::exact::piston::PrescribedPiston`), the free piston
//! against the simple-wave trajectory (`crate::exact::piston::FreePiston`) and the floating box
//! against Archimedes. Each reads its reference parameters from the scene (the uniform gas,
//! the first body), so a `--set` that changes the scene changes the reference with it.

use crate::exact::piston::{FreePiston, PrescribedPiston};
use crate::scene::bodies::BodyMotion;
use crate::scene::Scene;
use crate::scheme::fvpm::scene::piston_from_scene;
use crate::scheme::sph::bodies::{build_coupled, SphWithBodies};
use crate::scheme::Scheme;
use pmol_integrators::{run, Method, Observer, RunConfig, StepControl};

fn uniform_gas(scene: &Scene) -> (f64, f64, f64) {
    let w = scene
        .initial
        .primitive::<1>(&[0.5 * (scene.lo[0] + scene.hi[0])]);
    (scene.initial.gamma(), w.rho, w.p)
}

fn first_body(scene: &Scene) -> Result<&crate::scene::bodies::BodySpec, String> {
    scene
        .bodies
        .first()
        .ok_or_else(|| format!("scene '{}' has no [[bodies]]", scene.name))
}

/// The exact solution of a 1D prescribed-piston scene: the gas of `[initial.uniform]` pushed
/// by the first body's right face at the body's velocity.
pub fn exact_prescribed_piston(scene: &Scene) -> Result<PrescribedPiston, String> {
    let body = first_body(scene)?;
    if body.motion != BodyMotion::Prescribed || scene.dimension != 1 {
        return Err(format!(
            "scene '{}': the prescribed piston is a 1D body with motion = \"prescribed\"",
            scene.name
        ));
    }
    let (gamma, rho, p) = uniform_gas(scene);
    PrescribedPiston::new(
        gamma,
        rho,
        p,
        body.velocity[0],
        body.center[0] + 0.5 * body.size[0],
    )
    .map_err(|e| e.to_string())
}

/// L1(ρ) over the gas (Σ V_i |ρ_i − ρ_exact(x_i)|) and the shock position error of a prescribed
/// piston at time t. The shock position is measured as x_p + Σ_i V_i v_i / u_p (V_i = m/ρ_i):
/// the exact profile, u_p between piston and shock and 0 ahead, gives exactly the shock
/// position, and the integral does not depend on which particle straddles the smeared jump.
pub fn prescribed_piston_errors(
    system: &dyn Scheme,
    x: &[f64],
    t: f64,
    exact: &PrescribedPiston,
) -> Result<(f64, f64), String> {
    let fields = system.fields(x);
    let mut l1 = 0.0;
    let mut swept = 0.0;
    for i in 0..fields.len() {
        // A particle inside the half-spacing gap before the first piston layer is behind the
        // shock too.
        let w = exact
            .sample(fields.position[i], t)
            .map_err(|e| e.to_string())?
            .unwrap_or(exact.shocked_state());
        l1 += fields.volume[i] * (fields.rho[i] - w.rho).abs();
        swept += fields.volume[i] * fields.velocity[i];
    }
    let shock = exact.piston_position(t) + swept / exact.piston_speed;
    Ok((l1, (shock - exact.shock_position(t)).abs()))
}

/// A coupled piston system, its initial state, and the offsets in X of the piston's position
/// and velocity.
pub type PistonSystem = (Box<dyn Scheme>, Vec<f64>, (usize, usize));

/// The [`PistonSystem`] of a 1D piston scene: `sph` with boundary particles, or `fvpm` with the
/// piston as the moving end of the gas.
pub fn piston_system(scene: &Scene) -> Result<PistonSystem, String> {
    match scene.scheme.kind.as_str() {
        "sph" => {
            let system = build_coupled::<1>(scene).map_err(|e| e.to_string())?;
            let x = system.initial_state();
            let offsets = system.body_offsets(0);
            Ok((Box::new(system), x, offsets))
        }
        "fvpm" => {
            let system = piston_from_scene(scene).map_err(|e| e.to_string())?;
            let x = system
                .initial_state(|x| scene.initial.primitive::<1>(&[x]))
                .map_err(|e| e.to_string())?;
            let o = system.piston_offset();
            Ok((Box::new(system), x, (o, o + 1)))
        }
        other => Err(format!(
            "scene '{}': pistons are implemented for sph and fvpm, not {other}",
            scene.name
        )),
    }
}

/// What a prescribed-piston run gave at its t_end.
#[derive(Clone, Debug, PartialEq)]
pub struct PistonOutcome {
    pub exact: PrescribedPiston,
    pub t: f64,
    pub l1: f64,
    pub shock_position_error: f64,
    pub wall_s: f64,
}

/// Runs a prescribed-piston scene (its integrator) to t_end and measures it.
pub fn prescribed_piston(scene: &Scene) -> Result<PistonOutcome, String> {
    let exact = exact_prescribed_piston(scene)?;
    let (mut system, mut x, _) = piston_system(scene)?;
    let cfg = scene.run_config();
    let stats = run(&mut *system, &mut x, &cfg, &mut ()).map_err(|e| e.to_string())?;
    let (l1, shock_position_error) = prescribed_piston_errors(&*system, &x, scene.t_end, &exact)?;
    Ok(PistonOutcome {
        exact,
        t: scene.t_end,
        l1,
        shock_position_error,
        wall_s: stats.wall_s,
    })
}

/// The exact trajectory of a 1D free-piston scene: the first body (free, mass per unit area M)
/// with the gas of `[initial.uniform]` behind it and vacuum ahead.
pub fn exact_free_piston(scene: &Scene) -> Result<FreePiston, String> {
    let body = first_body(scene)?;
    let BodyMotion::Free { mass, .. } = body.motion else {
        return Err(format!(
            "scene '{}': the free piston is a body with motion = \"free\"",
            scene.name
        ));
    };
    if scene.dimension != 1 {
        return Err(format!("scene '{}': the free piston is 1D", scene.name));
    }
    let (gamma, rho, p) = uniform_gas(scene);
    FreePiston::new(gamma, rho, p, mass, body.center[0]).map_err(|e| e.to_string())
}

/// Records the first body's position and velocity at every output.
struct Trajectory {
    drift: usize,
    velocity: usize,
    samples: Vec<(f64, f64, f64)>,
}

impl Observer for Trajectory {
    fn output(&mut self, t: f64, x: &[f64]) -> Result<(), String> {
        self.samples.push((t, x[self.drift], x[self.velocity]));
        Ok(())
    }
}

/// Max over t ∈ {0.1, 0.2, …} ∩ (0, t_end) of |X − X_exact| and |U − U_exact| of a free-piston
/// scene (X: the piston centre), run with the scene's integrator.
pub fn free_piston_trajectory_errors(scene: &Scene) -> Result<(f64, f64), String> {
    let exact = exact_free_piston(scene)?;
    let (mut system, mut x, (drift, velocity)) = piston_system(scene)?;
    let mut cfg = scene.run_config();
    cfg.output_times = (1..)
        .map(|k| 0.1 * k as f64)
        .take_while(|&t| t < scene.t_end - 1e-12)
        .collect();
    let mut trajectory = Trajectory {
        drift,
        velocity,
        samples: Vec::new(),
    };
    run(&mut *system, &mut x, &cfg, &mut trajectory).map_err(|e| e.to_string())?;
    Ok(trajectory
        .samples
        .iter()
        .fold((0.0, 0.0), |(ex, eu), &(t, position, speed)| {
            (
                f64::max(ex, (position - exact.position(t)).abs()),
                f64::max(eu, (speed - exact.velocity(t)).abs()),
            )
        }))
}

/// Depth below a free surface at which Tait water p(ρ) = B((ρ/ρ₀)^γ − 1) reaches pressure p
/// under gravity g: ∫₀ᵖ dp'/(ρ(p') g) = (B/(ρ₀ g)) · γ/(γ−1) · [(1 + p/B)^{(γ−1)/γ} − 1].
pub fn tait_depth(p: f64, rho0: f64, b: f64, gamma: f64, g: f64) -> f64 {
    let e = (gamma - 1.0) / gamma;
    b / (rho0 * g) * ((1.0 + p / b).powf(e) - 1.0) / e
}

/// Box bottom y_b(t), the free surface read from the particles beside the box, and the
/// deepest fluid particle inside the box, per output.
struct FloatingBoxMonitor {
    system: SphWithBodies<2>,
    half_height: f64,
    half_width: f64,
    spacing: f64,
    bottoms: Vec<(f64, f64)>,
    /// Per output: mean over the particle columns beside the box (within 0.2 of its sides) of
    /// the highest fluid particle centre, plus half a spacing (the fill level of the lattice).
    surfaces: Vec<(f64, f64)>,
    deepest: f64,
}

/// Width of the band beside the box in which the free surface is read.
const SURFACE_BAND: f64 = 0.2;

impl Observer for FloatingBoxMonitor {
    fn output(&mut self, t: f64, x: &[f64]) -> Result<(), String> {
        let body = self.system.body_state(x, 0);
        self.bottoms
            .push((t, body.position.linear[1] - self.half_height));
        self.deepest = self.deepest.max(self.system.deepest_fluid_particle(x, 0).0);
        let columns = ((SURFACE_BAND / self.spacing).round() as usize).max(1);
        let mut tops = vec![f64::NEG_INFINITY; 2 * columns];
        let centre = body.position.linear[0];
        let positions = x[..2 * self.system.sph().moving()].as_chunks::<2>().0;
        for p in positions {
            let beside = (p[0] - centre).abs() - self.half_width;
            if beside > 0.0 && beside < SURFACE_BAND {
                let column = ((beside / self.spacing) as usize).min(columns - 1)
                    + if p[0] > centre { columns } else { 0 };
                tops[column] = tops[column].max(p[1]);
            }
        }
        let level = tops.iter().sum::<f64>() / tops.len() as f64 + 0.5 * self.spacing;
        self.surfaces.push((t, level));
        Ok(())
    }
}

/// What a floating-box run gave.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingBoxOutcome {
    /// Mean of η − y_b over the second half of the run.
    pub draft: f64,
    /// Largest |draft − mean| over the second half (the heave amplitude).
    pub amplitude: f64,
    /// Archimedes' draft for Tait water (the displaced fluid mass equals the box mass).
    pub archimedes: f64,
    /// Archimedes' draft for incompressible water, (ρ_b/ρ₀) h_b.
    pub archimedes_incompressible: f64,
    /// The surface level η from the fluid mass: the depth at which the pressure carries fluid
    /// and box, W p(0) = g (M_f + M_b).
    pub surface: f64,
    /// The surface read from the particles beside the box, averaged over the second half.
    pub measured_surface: f64,
    /// The deepest fluid particle inside the box, in units of the boundary gap (< 1: none
    /// entered the body).
    pub deepest_in_gaps: f64,
    /// The box angle at the end.
    pub angle: f64,
    pub wall_s: f64,
}

/// Runs a 2D floating-box scene (a Tait tank under gravity g = −g ŷ, the first body free)
/// with RK4 at Courant number 0.3 and 400 evenly spaced outputs, and measures the draft.
///
/// Reference (see tests/fsi_floating_box.rs for the derivation): at rest the pressure is
/// hydrostatic and depends on y only, the box is in equilibrium when p(y_b) w = M_b g, so the
/// draft is [`tait_depth`] of ρ_b h_b g, and the surface η is [`tait_depth`] of the bottom
/// pressure g (M_f + M_b)/W.
pub fn floating_box(scene: &Scene) -> Result<FloatingBoxOutcome, String> {
    let body = first_body(scene)?;
    let BodyMotion::Free { mass: box_mass, .. } = body.motion else {
        return Err(format!(
            "scene '{}': the floating box must be free",
            scene.name
        ));
    };
    let g = match scene.physics.gravity.as_deref() {
        Some(&[gx, gy]) if gx == 0.0 && gy < 0.0 => -gy,
        _ => {
            return Err(format!(
                "scene '{}': the floating box needs gravity = [0, -g]",
                scene.name
            ))
        }
    };
    let (w, h_b) = (body.size[0], body.size[1]);
    let width = scene.hi[0] - scene.lo[0];
    let gas = scene.initial.primitive::<2>(&[0.5, 0.5]);
    let (rho0, b, gamma) = (gas.rho, gas.p, scene.initial.gamma());
    let rho_b = box_mass / (w * h_b);
    let mut system = build_coupled::<2>(scene).map_err(|e| e.to_string())?;
    let mut x = system.initial_state();
    // The SPH totals count the fluid particles only (the body's boundary particles and the
    // walls are frozen).
    let fluid_mass = system.totals(&x).mass;
    let surface = tait_depth(g * (fluid_mass + box_mass) / width, rho0, b, gamma, g);
    let archimedes = tait_depth(rho_b * h_b * g, rho0, b, gamma, g);
    let t_end = scene.t_end;
    let mut cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.3 }, 0.0, t_end);
    cfg.output_times = (1..400).map(|k| t_end * k as f64 / 400.0).collect();
    let mut monitor = FloatingBoxMonitor {
        system: system.clone(),
        half_height: 0.5 * h_b,
        half_width: 0.5 * w,
        spacing: 1.0 / scene.scheme.resolution as f64,
        bottoms: Vec::new(),
        surfaces: Vec::new(),
        deepest: f64::NEG_INFINITY,
    };
    let stats = run(&mut system, &mut x, &cfg, &mut monitor).map_err(|e| e.to_string())?;
    let late = |series: &[(f64, f64)]| -> Vec<f64> {
        series
            .iter()
            .filter(|(t, _)| *t >= 0.5 * t_end)
            .map(|(_, v)| *v)
            .collect()
    };
    let drafts: Vec<f64> = late(&monitor.bottoms).iter().map(|y| surface - y).collect();
    let surfaces = late(&monitor.surfaces);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let draft = mean(&drafts);
    Ok(FloatingBoxOutcome {
        draft,
        amplitude: drafts.iter().map(|d| (d - draft).abs()).fold(0.0, f64::max),
        archimedes,
        archimedes_incompressible: rho_b / rho0 * h_b,
        surface,
        measured_surface: mean(&surfaces),
        deepest_in_gaps: monitor.deepest / system.bodies()[0].gap,
        angle: system.body_state(&x, 0).position.angular,
        wall_s: stats.wall_s,
    })
}
