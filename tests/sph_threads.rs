//! The SPH right-hand side, and whole runs under the driver, give the same bits on 1 and 2
//! threads (above the size at which they run in parallel), on non-trivial 2D states.

use std::path::Path;

use pmol::scene::Scene;
use pmol_integrators::{run, Method, RunConfig, StepControl};

const SCENE: &str = r#"
name = "sph_threads"
dimension = 2
t_end = 0.1
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = "periodic"
[initial.sedov]
rho = 1.0
energy = 1.0
radius = 0.3
gamma = 1.4
p_ambient = 0.1
[scheme]
kind = "sph"
resolution = 72
kernel = "wendland_c2"
density = "summation"
artificial_viscosity = { alpha = 1.0, beta = 2.0 }
smoothing_length = { factor = 1.2 }
[integrator]
method = "rk4"
cfl = 0.3
"#;

fn rhs_on(threads: usize) -> Vec<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let scene = Scene::from_str_with(Path::new("sph_threads.toml"), SCENE, &[]).unwrap();
        let (mut scheme, x) = scene.build().unwrap();
        // 5 unknowns per particle in 2D (x, y, vx, vy, u); SPH runs in parallel from 4096 particles.
        assert!(
            scheme.len() / 5 >= 4096,
            "{} unknowns: below the parallel threshold",
            scheme.len()
        );
        let mut dxdt = vec![0.0; x.len()];
        scheme.rhs(0.0, &x, &mut dxdt);
        dxdt
    })
}

#[test]
fn sph_rhs_is_bit_identical_on_one_and_two_threads() {
    let one = rhs_on(1);
    let two = rhs_on(2);
    assert!(
        one.iter().any(|v| v.abs() > 1e-3),
        "the state must be non-trivial"
    );
    assert!(one
        .iter()
        .zip(&two)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// The same with particle shifting and density diffusion (`scenes/taylor_green_sph.toml` at
/// 64² = 4096 particles, the parallel threshold): the shift pass, its per-entry gradient cache
/// and the rates pass that reads it back.
#[test]
fn sph_rhs_with_shifting_is_bit_identical_on_one_and_two_threads() {
    let rhs_with_shifting_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let text = include_str!("../scenes/taylor_green_sph.toml");
            let sets = vec![
                "scheme.resolution=64".to_string(),
                format!("scheme.smoothing_length.fixed={}", 1.0 / 64.0),
            ];
            let scene =
                Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), text, &sets)
                    .unwrap();
            assert!(scene.scheme_options.particle_shifting.is_some());
            let (mut scheme, x) = scene.build().unwrap();
            let mut dxdt = vec![0.0; x.len()];
            scheme.rhs(0.0, &x, &mut dxdt);
            dxdt
        })
    };
    let one = rhs_with_shifting_on(1);
    let two = rhs_with_shifting_on(2);
    assert!(one.iter().any(|v| v.abs() > 1e-3));
    assert!(one
        .iter()
        .zip(&two)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// A run: the final state, its step count and smallest and largest step (bits), how many
/// steps each bound limited, and the list builds.
type RunOutcome = (Vec<f64>, [u64; 3], Vec<(&'static str, usize)>, u64);

/// Runs the 2D SPH scene `text` (with `sets`) to `t_end` under `method` at CFL `cfl` on
/// `threads` threads.
fn run_on(threads: usize, text: &str, sets: &[String], method: Method, t_end: f64) -> RunOutcome {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let scene = Scene::from_str_with(Path::new("sph_threads.toml"), text, sets).unwrap();
        let mut scheme = pmol::scheme::sph::build_scheme::<2>(&scene).unwrap();
        assert!(scheme.moving() >= 4096, "below the parallel threshold");
        let mut x = scheme.initial_state();
        let cfg = RunConfig::new(method, StepControl::Cfl { courant: 0.3 }, 0.0, t_end);
        let stats = run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
        let dts = [
            stats.steps as u64,
            stats.dt_min.to_bits(),
            stats.dt_max.to_bits(),
        ];
        let mut limited: Vec<_> = stats.dt_limited_by.into_iter().collect();
        limited.sort();
        (x, dts, limited, scheme.total_builds())
    })
}

/// Whole runs under the driver give the same bits on 1 and 2 threads: the stable-step
/// estimate (with the artificial viscosity's neighbour loop on the Sedov blast), the state
/// checks of `after_step` and the neighbour list's rebuild tests (the relative test on the
/// Taylor–Green vortex without shifting, leapfrog) run in parallel chunks there
/// (`src/parallel.rs`).
#[test]
fn sph_runs_under_the_cfl_control_are_bit_identical_on_one_and_two_threads() {
    let taylor_green =
        include_str!("../scenes/taylor_green_sph.toml").replace("particle_shifting = 0.5\n", "");
    let taylor_green_sets = [
        "scheme.resolution=64".to_string(),
        format!("scheme.smoothing_length.fixed={}", 1.0 / 64.0),
    ];
    let cases: [(&str, &str, &[String], Method, f64); 2] = [
        ("sedov", SCENE, &[], Method::Rk4, 0.03),
        (
            "taylor_green",
            &taylor_green,
            &taylor_green_sets,
            Method::Leapfrog,
            0.05,
        ),
    ];
    for (name, text, sets, method, t_end) in cases {
        let one = run_on(1, text, sets, method, t_end);
        let two = run_on(2, text, sets, method, t_end);
        assert!(one.1[0] >= 5, "{name}: {} steps", one.1[0]);
        assert!(one.3 >= 2, "{name}: {} list builds", one.3);
        assert_eq!(one.1, two.1, "{name}: steps and step sizes");
        assert_eq!(one.2, two.2, "{name}: limiting bounds");
        assert_eq!(one.3, two.3, "{name}: list builds");
        assert!(
            one.0
                .iter()
                .zip(&two.0)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name}: final state"
        );
    }
}
