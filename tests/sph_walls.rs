//! Walls of the SPH scheme (Adami et al. 2012 boundary particles, `src/scheme/sph/walls.rs`):
//! a gas at rest next to a wall is an exact equilibrium, a moving gas in a closed box never
//! leaves it (no particle beyond a wall face at any sampled time: the pressure term keeps most
//! particles out, `walls::reflect_at_faces` bounces the few that end a step in the gap before
//! the first wall layer) and keeps its mass exactly. Momentum of the fluid is not conserved (the wall
//! exerts a force) and is not asserted.

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::sph::build_scheme;
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, Observer, RunConfig, SemiDiscreteSystem, StepControl};

const CLOSED_BOX_1D: &str = r#"
name = "closed_box_1d"
dimension = 1
t_end = 1.0
[domain]
lo = [0.0]
hi = [1.0]
boundary = "wall"
[initial.uniform]
rho = 1.0
u = 0.2
p = 1.0
gamma = 1.4
[physics]
eos = "ideal_gas"
[scheme]
kind = "sph"
resolution = 100
kernel = "cubic_spline"
artificial_viscosity = { alpha = 1.0, beta = 2.0, epsilon = 0.01 }
[integrator]
method = "rk4"
cfl = 0.3
"#;

const CLOSED_BOX_2D: &str = include_str!("../scenes/closed_box_2d_sph.toml");

/// Records, over the outputs of a run, the extreme positions of the moving particles.
struct Extremes<const D: usize> {
    moving: usize,
    lo: [f64; D],
    hi: [f64; D],
    steps: usize,
}

impl<const D: usize> Extremes<D> {
    fn new(moving: usize) -> Self {
        Self {
            moving,
            lo: [f64::INFINITY; D],
            hi: [f64::NEG_INFINITY; D],
            steps: 0,
        }
    }
}

impl<const D: usize> Observer for Extremes<D> {
    fn output(&mut self, _t: f64, x: &[f64]) -> Result<(), String> {
        self.steps += 1;
        for i in 0..self.moving {
            for k in 0..D {
                self.lo[k] = self.lo[k].min(x[i * D + k]);
                self.hi[k] = self.hi[k].max(x[i * D + k]);
            }
        }
        Ok(())
    }
}

/// Runs a closed-box scene with an observer at `outputs` equally spaced times; returns the
/// extremes, the initial and final mass, the mean v_x at the end and the number of wall
/// reflections.
fn run_closed_box<const D: usize>(text: &str, outputs: usize) -> (Extremes<D>, f64, f64, f64, u64) {
    let scene = Scene::from_str_with(Path::new("closed_box.toml"), text, &[]).unwrap();
    let mut scheme = build_scheme::<D>(&scene).unwrap();
    let mut x = scheme.initial_state();
    let mass0 = scheme.totals(&x).mass;
    let mut cfg = RunConfig::new(
        Method::Rk4,
        StepControl::Cfl { courant: 0.3 },
        0.0,
        scene.t_end,
    );
    cfg.output_times = (1..outputs)
        .map(|k| scene.t_end * k as f64 / outputs as f64)
        .collect();
    cfg.output_times
        .extend((0..2000).map(|k| scene.t_end * (k as f64 + 0.5) / 2000.0));
    cfg.output_times.sort_by(f64::total_cmp);
    let mut extremes = Extremes::<D>::new(scheme.moving());
    extremes.output(0.0, &x).unwrap();
    run(&mut scheme, &mut x, &cfg, &mut extremes).unwrap();
    let mass1 = scheme.totals(&x).mass;
    let v = scheme.layout().velocities();
    let mean_vx = (0..scheme.moving()).map(|i| x[v + i * D]).sum::<f64>() / scheme.moving() as f64;
    (extremes, mass0, mass1, mean_vx, scheme.wall_reflections())
}

#[test]
fn gas_at_rest_next_to_walls_is_an_exact_equilibrium() {
    let text = CLOSED_BOX_2D
        .replace("u = [0.2, -0.15]", "u = [0.0, 0.0]")
        .replace(
            "kernel = \"wendland_c2\"",
            "kernel = \"wendland_c2\"\nsmoothing_length = { fixed = 0.06 }",
        );
    let scene = Scene::from_str_with(Path::new("rest.toml"), &text, &[]).unwrap();
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let x = scheme.initial_state();
    let mut f = vec![0.0; x.len()];
    scheme.rhs(0.0, &x, &mut f);
    let v = scheme.layout().velocities();
    let largest = f[v..2 * v].iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    // The pressure scale is P/(ρ h) ≈ 1/(1.2/20) ≈ 17; a lattice in equilibrium leaves round-off.
    assert!(largest < 1e-11, "largest acceleration {largest:e}");
}

#[test]
fn gas_bouncing_in_a_closed_1d_box_stays_inside_and_keeps_its_mass() {
    // u = 0.2 at c = 1.18 (Mach 0.17): the gas piles up against the right wall, a shock runs back and
    // reflects off the left wall within t = 1.
    let (extremes, mass0, mass1, mean_vx, reflections) = run_closed_box::<1>(CLOSED_BOX_1D, 200);
    eprintln!(
        "1D penetration beyond the faces: {:e} {:e}, {reflections} reflections",
        -extremes.lo[0],
        extremes.hi[0] - 1.0
    );
    // Measured: the particles nearest the walls stay 2.7e-3 and 2.6e-3 inside the faces, by
    // the pressure term alone.
    assert_eq!(reflections, 0);
    assert!(
        extremes.lo[0] > 0.0 && extremes.hi[0] < 1.0,
        "{:?} {:?}",
        extremes.lo,
        extremes.hi
    );
    assert_eq!(mass0, mass1);
    assert!((mass0 - 1.0).abs() < 1e-14);
    // The wall did act: the mean velocity is no longer the initial 0.5.
    assert!((mean_vx - 0.2).abs() > 0.1, "mean v_x = {mean_vx}");
}

const REFLECTIONS_2D: u64 = 13;

#[test]
fn gas_sloshing_in_a_closed_2d_box_stays_inside_and_keeps_its_mass() {
    let (extremes, mass0, mass1, mean_vx, reflections) = run_closed_box::<2>(CLOSED_BOX_2D, 120);
    for k in 0..2 {
        eprintln!(
            "2D axis {k} penetration: {:e} {:e}",
            -extremes.lo[k],
            extremes.hi[k] - 1.0
        );
        // No particle beyond a face at any sampled time. Without the reflection, the
        // pressure term let a particle 7.7e-3 (0.15 spacings) into the gap before the first
        // wall layer (0.025 beyond the face).
        assert!(
            extremes.lo[k] >= 0.0 && extremes.hi[k] <= 1.0,
            "axis {k}: {:?} {:?}",
            extremes.lo,
            extremes.hi
        );
    }
    // The reflection did act here (regression pin of its count: the same on any thread
    // count).
    eprintln!("2D: {reflections} wall reflections");
    assert_eq!(reflections, REFLECTIONS_2D);
    assert_eq!(mass0, mass1);
    // 400 additions of m = ρ Δx² in floating point.
    assert!((mass0 - 1.0).abs() < 1e-13, "mass {mass0:e}");
    assert!((mean_vx - 0.2).abs() > 0.05, "mean v_x = {mean_vx}");
}

/// The shipped tank scene: after settling, p − mean(p) against ρ₀ g (ȳ − y) (the closed tank
/// fixes the constant by mass, not by a free surface). Returns the relative L2 error.
fn hydrostatic_error(t_end: f64) -> f64 {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hydrostatic_tank_sph.toml");
    let scene = Scene::load(&path, &[format!("t_end={t_end}")]).unwrap();
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let mut x = scheme.initial_state();
    let cfg = RunConfig::new(
        Method::Rk4,
        StepControl::Cfl { courant: 0.3 },
        0.0,
        scene.t_end,
    );
    run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
    let fields = scheme.fields(&x);
    let n = fields.p.len();
    let y: Vec<f64> = (0..n).map(|i| fields.position[2 * i + 1]).collect();
    let mean_p = fields.p.iter().sum::<f64>() / n as f64;
    let mean_y = y.iter().sum::<f64>() / n as f64;
    let (mut err2, mut ref2) = (0.0, 0.0);
    for (p, y) in fields.p.iter().zip(&y) {
        let exact = 1.0 * 1.0 * (mean_y - y);
        err2 += (p - mean_p - exact).powi(2);
        ref2 += exact * exact;
    }
    (err2 / ref2).sqrt()
}

#[test]
fn hydrostatic_tank_settles_to_the_hydrostatic_pressure() {
    // Measured relative L2 at t = 1, 6, 12: 0.78, 0.186, 0.161 (20² particles, c₀ = 10 √(gH),
    // α = 0.1): the acoustic sloshing decays slowly and the error levels off near 16 %, which
    // the lead should read as what this wall treatment gives at 20 particles per H, not as a
    // converged result. Regression pin at t = 6 (tight, ±0.005).
    let error = hydrostatic_error(6.0);
    eprintln!("hydrostatic relative L2 of p: {error:e}");
    assert!((error - 0.1856).abs() < 0.005, "{error:e}");
}

/// The shipped free-surface tank (`scheme.fluid_box`: filled to H = 1 of a 1.5 tall tank):
/// after settling, p against ρ₀ g (H − y) with the free surface setting the constant (no fit).
/// Returns the relative L2 error and the extreme particle positions over the run.
fn free_surface_tank(t_end: f64) -> (f64, Extremes<2>) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hydrostatic_tank_free_surface_sph.toml");
    let scene = Scene::load(&path, &[format!("t_end={t_end}")]).unwrap();
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let mut x = scheme.initial_state();
    let mut cfg = RunConfig::new(
        Method::Rk4,
        StepControl::Cfl { courant: 0.3 },
        0.0,
        scene.t_end,
    );
    cfg.output_times = (1..400).map(|k| t_end * k as f64 / 400.0).collect();
    let mut extremes = Extremes::<2>::new(scheme.moving());
    run(&mut scheme, &mut x, &cfg, &mut extremes).unwrap();
    let fields = scheme.fields(&x);
    let (mut err2, mut ref2) = (0.0, 0.0);
    for (i, p) in fields.p.iter().enumerate() {
        let exact = 1.0 * 1.0 * (1.0 - fields.position[2 * i + 1]);
        err2 += (p - exact).powi(2);
        ref2 += exact * exact;
    }
    ((err2 / ref2).sqrt(), extremes)
}

#[test]
fn free_surface_tank_settles_to_rho_g_depth_and_stays_inside() {
    let (error, extremes) = free_surface_tank(6.0);
    eprintln!(
        "free-surface tank: relative L2 of p vs ρ g (H − y) = {error:e}; extremes {:?} {:?}",
        extremes.lo, extremes.hi
    );
    // No particle left the tank through the floor or the side walls (the run would also
    // have stopped at the first wall layer).
    assert!(extremes.lo[0] > 0.0 && extremes.hi[0] < 1.0 && extremes.lo[1] > 0.0);
    // Regression pin, ±1e-5 relative.
    assert!(
        (error - FREE_SURFACE_TANK_L2).abs() < 1e-5 * FREE_SURFACE_TANK_L2,
        "{error:e}"
    );
}

/// Measured at t = 6 (20 particles per unit length): 2.5 %, against 16–19 % for the closed
/// tank above, whose constant is set by mass, not by a surface.
const FREE_SURFACE_TANK_L2: f64 = 2.526190e-2;
