//! Action equals reaction between fluid and bodies (src/scheme/sph/bodies/coupling.rs): in a
//! periodic box with no wall and no gravity, the momentum of fluid + free bodies is conserved to
//! round-off, in 1D (a piston between two gas columns) and 2D (a spinning box pushed through
//! the gas); no fluid particle enters a body.

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::sph::bodies::{build_coupled, SphWithBodies};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, Observer, RunConfig, StepControl};

const PERIODIC_PISTON_1D: &str = r#"
name = "periodic_piston"
dimension = 1
t_end = 0.4
[domain]
lo = [0.0]
hi = [1.0]
boundary = "periodic"
[initial.uniform]
rho = 1.0
u = 0.0
p = 1.0
gamma = 1.4
[physics]
eos = "ideal_gas"
[scheme]
kind = "sph"
resolution = 100
kernel = "cubic_spline"
artificial_viscosity = { alpha = 1.0, beta = 2.0, epsilon = 0.01 }
smoothing_length = { factor = 1.2 }
[integrator]
method = "rk4"
cfl = 0.3
[[bodies]]
shape = "box"
center = [0.5]
size = [0.1]
mass = 0.2
velocity = [0.6]
"#;

const PERIODIC_BOX_2D: &str = r#"
name = "periodic_box"
dimension = 2
t_end = 0.3
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = "periodic"
[initial.uniform]
rho = 1.0
u = [0.0, 0.0]
p = 1.0
gamma = 1.4
[physics]
eos = "ideal_gas"
[scheme]
kind = "sph"
resolution = 20
kernel = "wendland_c2"
artificial_viscosity = { alpha = 1.0, beta = 2.0, epsilon = 0.01 }
smoothing_length = { factor = 1.3 }
[integrator]
method = "rk4"
cfl = 0.3
[[bodies]]
name = "box"
shape = "box"
center = [0.5, 0.5]
size = [0.3, 0.2]
mass = 0.1
velocity = [0.4, -0.3]
angular_velocity = 1.0
"#;

/// Per output: total momentum of fluid + bodies, and the deepest fluid particle inside the body.
/// (A copy of the system: totals and depths depend only on its fixed data and the state.)
struct Monitor<const D: usize> {
    system: SphWithBodies<D>,
    momenta: Vec<[f64; 3]>,
    deepest: f64,
}

impl<const D: usize> Observer for Monitor<D> {
    fn output(&mut self, _t: f64, x: &[f64]) -> Result<(), String> {
        self.momenta.push(self.system.totals(x).momentum);
        self.deepest = self.deepest.max(self.system.deepest_fluid_particle(x, 0).0);
        Ok(())
    }
}

fn check_conservation<const D: usize>(text: &str, method: Method) -> (f64, f64, f64, f64) {
    let scene = Scene::from_str_with(Path::new("periodic.toml"), text, &[]).unwrap();
    let mut system = build_coupled::<D>(&scene).unwrap();
    let mut x = system.initial_state();
    let p0 = system.totals(&x).momentum;
    let mut cfg = RunConfig::new(method, StepControl::Cfl { courant: 0.3 }, 0.0, scene.t_end);
    cfg.output_times = (1..40).map(|k| scene.t_end * k as f64 / 40.0).collect();
    let mut monitor = Monitor::<D> {
        system: system.clone(),
        momenta: Vec::new(),
        deepest: f64::NEG_INFINITY,
    };
    run(&mut system, &mut x, &cfg, &mut monitor).unwrap();
    let drift = monitor
        .momenta
        .iter()
        .flat_map(|p| (0..D).map(move |k| (p[k] - p0[k]).abs()))
        .fold(0.0, f64::max);
    let body = system.body_state(&x, 0);
    let moved = (0..D)
        .map(|k| (body.position.linear[k] - scene.bodies[0].center[k]).abs())
        .fold(0.0, f64::max);
    (
        drift,
        p0[0],
        moved,
        monitor.deepest / system.bodies()[0].gap,
    )
}

#[test]
fn fluid_plus_piston_momentum_is_conserved_to_round_off_in_1d() {
    for method in [Method::Rk4, Method::Leapfrog, Method::ModifiedEuler] {
        let (drift, p0, moved, depth) = check_conservation::<1>(PERIODIC_PISTON_1D, method);
        println!("{method:?}: momentum drift {drift:.3e} of {p0}, piston moved {moved:.4}, deepest fluid particle {depth:.3} gaps");
        // Initial momentum M V = 0.12; the piston is slowed down by the gas it pushes.
        assert!((p0 - 0.12).abs() < 1e-15);
        assert!(drift < 1e-14, "{method:?}: momentum drift {drift:e}");
        assert!(moved > 0.04);
        assert!(depth < 1.0);
    }
}

#[test]
fn fluid_plus_box_momentum_is_conserved_and_no_particle_enters_in_2d() {
    let (drift, p0, moved, depth) = check_conservation::<2>(PERIODIC_BOX_2D, Method::Rk4);
    println!(
        "2D: momentum drift {drift:.3e} of {p0}, box moved {moved:.4}, deepest fluid particle {depth:.3} gaps"
    );
    assert!(drift < 1e-14, "momentum drift {drift:e}");
    assert!(moved > 0.05);
    assert!(depth < 1.0);
}
