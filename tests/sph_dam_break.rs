//! The SPH dam break (`scenes/dam_break_sph.toml`, coarse) against Martin & Moyce (1952), and
//! walls under violent flow: every accepted step of every run below is checked for a fluid
//! particle beyond a wall face (not only beyond the first wall layer, where the scheme's own
//! `after_step` stops a run), the mass is conserved exactly and the density stays positive.

use std::path::Path;

use pmol::exact::martin_moyce::{ritter_front, rms_front_difference};
use pmol::scene::Scene;
use pmol::scheme::sph::{build_scheme, SphScheme};
use pmol::scheme::Scheme;
use pmol_integrators::{
    run, AfterStep, Method, Partition, RunConfig, SemiDiscreteSystem, SparsityPattern, StableStep,
    StepControl, SystemError,
};

/// An SPH scheme that, after every accepted step, records the fluid particles' closest
/// approach to the wall faces (negative: a particle beyond a face), the lowest state density
/// and the surge front (largest x).
struct WallWatch {
    scheme: SphScheme<2>,
    lo: [f64; 2],
    hi: [f64; 2],
    /// min over steps and particles of the distance inside each face: x = lo, x = hi, y = lo,
    /// y = hi (negative: a particle beyond that face).
    face_clearance: [f64; 4],
    /// Where and when the clearance over all faces was smallest: (t, particle position).
    closest: (f64, [f64; 2]),
    min_density: f64,
    max_density: f64,
    front: Vec<(f64, f64)>,
    steps: usize,
}

impl WallWatch {
    fn new(scheme: SphScheme<2>) -> Self {
        let config = scheme.config();
        let (lo, hi) = (config.lo, config.hi);
        assert_eq!(config.walls, [true, true]);
        Self {
            scheme,
            lo,
            hi,
            face_clearance: [f64::INFINITY; 4],
            closest: (0.0, [0.0; 2]),
            min_density: f64::INFINITY,
            max_density: 0.0,
            front: Vec::new(),
            steps: 0,
        }
    }

    /// The smallest clearance over all faces.
    fn clearance(&self) -> f64 {
        self.face_clearance
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    fn record(&mut self, t: f64, x: &[f64]) {
        let moving = self.scheme.moving();
        let mut front = f64::NEG_INFINITY;
        for i in 0..moving {
            for k in 0..2 {
                let c = x[2 * i + k];
                for (face, inside) in [(2 * k, c - self.lo[k]), (2 * k + 1, self.hi[k] - c)] {
                    if inside < self.clearance() {
                        self.closest = (t, [x[2 * i], x[2 * i + 1]]);
                    }
                    self.face_clearance[face] = self.face_clearance[face].min(inside);
                }
            }
            front = front.max(x[2 * i]);
        }
        if let Some(o) = self.scheme.layout().densities() {
            for &rho in &x[o..o + moving] {
                self.min_density = self.min_density.min(rho);
                self.max_density = self.max_density.max(rho);
            }
        }
        self.front.push((t, front));
    }
}

impl SemiDiscreteSystem for WallWatch {
    fn len(&self) -> usize {
        self.scheme.len()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.scheme.rhs(t, x, dxdt)
    }
    fn stable_step(&mut self, t: f64, x: &[f64]) -> Option<StableStep> {
        self.scheme.stable_step(t, x)
    }
    fn sparsity(&self) -> Option<SparsityPattern> {
        self.scheme.sparsity()
    }
    fn partition(&self) -> Option<Partition> {
        self.scheme.partition()
    }
    fn after_step(&mut self, t: f64, dt: f64, x: &mut [f64]) -> Result<AfterStep, SystemError> {
        let after = self.scheme.after_step(t, dt, x)?;
        self.steps += 1;
        self.record(t, x);
        Ok(after)
    }
}

/// Runs `scene` under RK4 at its Courant number with a [`WallWatch`]; returns the watch and
/// the mass before and after.
fn watched_run(scene: &Scene) -> (WallWatch, f64, f64) {
    let scheme = build_scheme::<2>(scene).unwrap();
    let mut x = scheme.initial_state();
    let mass0 = scheme.totals(&x).mass;
    let mut watch = WallWatch::new(scheme);
    watch.record(0.0, &x);
    let StepControl::Cfl { courant } = scene.control else {
        panic!("the scenes here run at a Courant number");
    };
    let cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant }, 0.0, scene.t_end);
    run(&mut watch, &mut x, &cfg, &mut ()).unwrap();
    let mass1 = watch.scheme.totals(&x).mass;
    (watch, mass0, mass1)
}

/// The shipped dam break at 20 particles per metre (h = 1.3 Δx), to T = 2.66.
fn coarse_dam_break(wall_slip: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_sph.toml");
    Scene::load(
        &path,
        &[
            "t_end=0.6".to_string(),
            "scheme.resolution=20".to_string(),
            "scheme.smoothing_length.fixed=0.065".to_string(),
            format!("scheme.wall_slip=\"{wall_slip}\""),
        ],
    )
    .unwrap()
}

#[test]
fn dam_break_front_follows_martin_moyce_and_stays_in_the_tank() {
    let scene = coarse_dam_break("free_slip");
    let (watch, mass0, mass1) = watched_run(&scene);
    let (g, a): (f64, f64) = (9.81, 1.0);
    let time_scale = (2.0 * g / a).sqrt();
    let front: Vec<(f64, f64)> = watch
        .front
        .iter()
        .map(|&(t, z)| (t * time_scale, z / a))
        .collect();
    let (rms, samples) = rms_front_difference(&front, 0.5, 2.5).unwrap();
    let ritter_excess = front
        .iter()
        .map(|&(t, z)| z - ritter_front(2.0, t).unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    eprintln!(
        "dam break (20/m, free slip): {} steps, RMS(Z − Z_MM) over T ∈ [0.5, 2.5] = {rms:.6} \
         ({samples} steps), max Z − Z_Ritter = {ritter_excess:.4}, clearance {:.4e}, \
         ρ ∈ [{:.3}, {:.3}], final Z = {:.4} at T = {:.4}",
        watch.steps,
        watch.clearance(),
        watch.min_density,
        watch.max_density,
        front.last().unwrap().1,
        front.last().unwrap().0
    );
    // No fluid particle ever beyond a wall face, at any accepted step (measured: the closest
    // stays 9.34e-3 = 0.19 spacings inside).
    assert!(watch.clearance() > 0.0, "clearance {:e}", watch.clearance());
    assert_eq!(mass0, mass1);
    // Weakly compressible at Ma ≲ 0.15: |ρ/ρ₀ − 1| < 2 % (measured 998.4 … 1013.0).
    assert!(
        watch.min_density > 980.0 && watch.max_density < 1020.0,
        "ρ ∈ [{}, {}]",
        watch.min_density,
        watch.max_density
    );
    // The front never outruns the shallow-water bound (Ritter, Z = 1 + 2T; the largest
    // Z − Z_Ritter is the initial half spacing between the column's face and its last
    // particle, −0.025).
    assert!(ritter_excess < 0.0, "{ritter_excess}");
    // The band: the SPH front within 0.21 a (RMS over T ∈ [0.5, 2.5]) of the measured one,
    // about 10 % of Z there. It leads the measurement throughout (Z_sph − Z_MM grows from
    // −0.02 at T = 0.53 to +0.29 at T = 2.52 at this resolution, and the lead is larger at
    // 30 and 40 per m): the experiment's gate opened in a finite time. Regression pin of the
    // measured 0.2055 (±5e-4).
    assert!(rms < 0.21, "RMS {rms}");
    assert!((rms - 0.2055).abs() < 5e-4, "RMS {rms}");
}

/// A block of fluid 0.6 × 0.4 thrown at the right wall of a closed box [0, 2] × [0, 1] at
/// u = 1 = c₀/10 without gravity (Tait γ = 7, ρ₀ = 1, c₀ = 10): at impact the water-hammer
/// pressure ρ₀ c₀ u = 10 is ten times the dynamic pressure, and the block splashes up and down
/// the wall. `wall_slip` is the wall velocity of the viscous terms.
fn jet_at_wall(wall_slip: &str) -> Scene {
    let text = format!(
        r#"
name = "jet_at_wall"
dimension = 2
t_end = 1.6
[domain]
lo = [0.0, 0.0]
hi = [2.0, 1.0]
boundary = "wall"
[initial.uniform]
rho = 1.0
u = [1.0, 0.0]
p = 14.285714285714286
gamma = 7.0
[physics]
eos = "tait"
[scheme]
kind = "sph"
resolution = 40
kernel = "wendland_c2"
density = "continuity"
density_diffusion = 0.1
artificial_viscosity = {{ alpha = 0.1, beta = 0.0, epsilon = 0.01 }}
smoothing_length = {{ fixed = 0.0325 }}
fluid_box = {{ lo = [0.8, 0.3], hi = [1.4, 0.7] }}
wall_slip = "{wall_slip}"
[integrator]
method = "rk4"
cfl = 0.3
"#
    );
    Scene::from_str_with(Path::new("jet_at_wall.toml"), &text, &[]).unwrap()
}

/// Runs the jet of [`jet_at_wall`] and checks, at every accepted step, the mass (exactly), the
/// density (> 0) and the clearance of every wall face; returns the per-face clearances
/// (x = 0, x = 2 (the wall the jet hits), y = 0, y = 1).
fn jet_clearances(slip: &str) -> ([f64; 4], u64) {
    let (watch, mass0, mass1) = watched_run(&jet_at_wall(slip));
    let reflections = watch.scheme.wall_reflections();
    eprintln!(
        "jet at u = c0/10, wall_slip = {slip}: {} steps, clearance per face {:?} (spacing \
         0.025), smallest at t = {:.3} at {:.4?}, ρ ∈ [{:.4}, {:.4}], front {:.4}, \
         {reflections} wall reflections",
        watch.steps,
        watch.face_clearance.map(|c| format!("{c:.3e}")),
        watch.closest.0,
        watch.closest.1,
        watch.min_density,
        watch.max_density,
        watch.front.iter().map(|p| p.1).fold(0.0, f64::max)
    );
    assert_eq!(mass0, mass1, "{slip}");
    assert!(watch.min_density > 0.0, "{slip}");
    // The block did reach the wall: its front came within a spacing of x = 2.
    assert!(watch.face_clearance[1] < 0.025, "{slip}");
    // No particle beyond any face after any accepted step.
    assert!(
        watch.face_clearance.iter().all(|&c| c > 0.0),
        "{slip}: {:?}",
        watch.face_clearance
    );
    (watch.face_clearance, reflections)
}

#[test]
fn a_fast_jet_does_not_penetrate_a_frozen_wall() {
    // Measured: 1.76e-3 (0.07 spacings) at the wall the jet hits, 5.39e-3 at the floor and
    // the ceiling, held by the pressure term alone.
    let (_, reflections) = jet_clearances("frozen");
    assert_eq!(reflections, 0);
}

#[test]
fn a_fast_jet_does_not_penetrate_a_no_slip_wall() {
    // Measured: 6.34e-3 at the wall the jet hits, 5.28e-3 at the floor and the ceiling (the
    // Adami wall velocity damps the splash along the walls), by the pressure term alone.
    let (_, reflections) = jet_clearances("no_slip");
    assert_eq!(reflections, 0);
}

/// The splash thrown up and down the impacted wall runs along the ceiling and the floor (the
/// set-up is symmetric about y = 0.5) as a film one or two particles thick. Free slip leaves
/// it undamped, and with a free surface on its other side its pressure, hence the
/// extrapolated wall pressure, is near zero, so the pressure term alone let it creep into the
/// half-spacing gap before the first wall layer (−7.035e-4, 0.03 spacings beyond the face,
/// at t = 1.6 on both faces). `walls::reflect_at_faces` bounces it back: measured clearance
/// 4.80e-3 at the wall the jet hits and 1.3e-5 at the floor and ceiling; regression pin of
/// the reflection count.
#[test]
fn a_fast_jet_does_not_penetrate_the_free_slip_walls() {
    let (clearance, reflections) = jet_clearances("free_slip");
    eprintln!("free slip: {clearance:?}");
    assert_eq!(reflections, FREE_SLIP_REFLECTIONS);
}

const FREE_SLIP_REFLECTIONS: u64 = 2;

/// The scene key is checked by name.
#[test]
fn unknown_wall_slip_is_refused_by_name() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break_sph.toml"),
    )
    .unwrap()
    .replace("wall_slip = \"free_slip\"", "wall_slip = \"partial\"");
    let scene = Scene::from_str_with(Path::new("bad.toml"), &text, &[]).unwrap();
    let error = match build_scheme::<2>(&scene) {
        Ok(_) => panic!("wall_slip = \"partial\" was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        error.contains("scheme.wall_slip: unknown 'partial'"),
        "{error}"
    );
}
