//! The stiff low-Mach limit on the grid scheme (`scenes/entropy_wave_fv.toml`): an entropy wave
//! carried once through the periodic unit interval at u = 1 while c = √p grows. The explicit
//! methods are held to the acoustic CFL limit, so their step count is t_end/(C Δt_stable) with
//! Δt_stable ∝ Δx/(u + c), growing like 1/Ma; BDF steps by the accuracy of the
//! advection and does not. The full sweep is `scenes/studies/entropy_wave_fv_low_mach.toml`.

use std::path::Path;

use pmol::output::summary::density_errors;
use pmol::scene::Scene;
use pmol_integrators::{run, RunConfig, RunStatistics};

const CELLS: usize = 50;

/// Runs the scene at Ma = 1/√p with `method` (and its step control); (statistics, L1(ρ)).
fn run_at(mach: f64, method: &[&str]) -> (RunStatistics, f64) {
    let mut sets = vec![
        format!("scheme.resolution={CELLS}"),
        format!("initial.entropy_wave.p={}", 1.0 / (mach * mach)),
    ];
    sets.extend(method.iter().map(|s| s.to_string()));
    let scene = Scene::load(Path::new("scenes/entropy_wave_fv.toml"), &sets).unwrap();
    let (mut scheme, mut x) = scene.build().unwrap();
    let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
    let stats = run(scheme.as_mut(), &mut x, &cfg, &mut ()).unwrap();
    let fields = scheme.fields(&x);
    let l1 = density_errors(&scene, &fields, scene.t_end)
        .unwrap()
        .expect("the entropy wave has an exact solution")
        .l1;
    (stats, l1)
}

const RK4: [&str; 2] = ["integrator.method=rk4", "integrator.cfl=0.5"];
const BDF: [&str; 3] = [
    "integrator.method=bdf",
    "integrator.rtol=1e-5",
    "-integrator.cfl",
];

#[test]
fn explicit_steps_grow_like_one_over_mach_and_bdf_steps_do_not() {
    let machs = [0.1, 0.01];
    let explicit: Vec<_> = machs.iter().map(|&m| run_at(m, &RK4)).collect();
    let implicit: Vec<_> = machs.iter().map(|&m| run_at(m, &BDF)).collect();
    for (k, &mach) in machs.iter().enumerate() {
        // The wave only moves, so the step count is t_end / (C × stable step of t = 0)
        // (u = 1, t_end = 1, C = 0.5) — less a few steps: the limiter clips the density
        // minimum a little, which lowers c_max = √(γp/ρ_min) and lengthens later steps.
        let scene = Scene::load(
            Path::new("scenes/entropy_wave_fv.toml"),
            &[
                format!("scheme.resolution={CELLS}"),
                format!("initial.entropy_wave.p={}", 1.0 / (mach * mach)),
            ],
        )
        .unwrap();
        let (mut scheme, x) = scene.build().unwrap();
        let stable = scheme.stable_step(0.0, &x).unwrap().dt;
        let expected = (1.0 / (0.5 * stable) - 1e-9).ceil() as usize;
        let steps = explicit[k].0.steps;
        assert!(
            steps <= expected && steps as f64 >= 0.995 * expected as f64,
            "Ma = {mach}: rk4 took {steps} steps, the CFL count at t = 0 is {expected}"
        );
        // The error is the spatial one at both Mach numbers: BDF within 2× of it.
        let (l1_explicit, l1_implicit) = (explicit[k].1, implicit[k].1);
        assert!(
            l1_implicit < 2.0 * l1_explicit,
            "Ma = {mach}: L1 bdf {l1_implicit:.3e} vs rk4 {l1_explicit:.3e}"
        );
    }
    let explicit_growth = explicit[1].0.steps as f64 / explicit[0].0.steps as f64;
    let implicit_growth = implicit[1].0.steps as f64 / implicit[0].0.steps as f64;
    // The acoustic limit Δx/(u + c) with c ∝ 1/Ma: (1 + 10 c)/(1 + c) for c = c(Ma = 0.1).
    let c = (100.0f64 / 0.9).sqrt();
    let acoustic_growth = (1.0 + 10.0 * c) / (1.0 + c);
    assert!(
        (explicit_growth / acoustic_growth - 1.0).abs() < 0.01,
        "rk4 steps grew {explicit_growth}×, the acoustic limit {acoustic_growth}×"
    );
    assert!(
        implicit_growth < 1.5,
        "bdf steps grew {implicit_growth}× for a 10× smaller Mach number"
    );
    assert!(
        implicit[1].0.steps * 20 < explicit[1].0.steps,
        "at Ma = 0.01 bdf took {} steps, rk4 {}",
        implicit[1].0.steps,
        explicit[1].0.steps
    );
}

#[test]
fn entropy_wave_converges_at_second_order_with_muscl() {
    // Ma = 0.1 and rk4: the temporal error is far below the spatial one.
    let l1: Vec<f64> = [25usize, 50, 100]
        .iter()
        .map(|&cells| {
            let sets = [
                format!("scheme.resolution={cells}"),
                "initial.entropy_wave.p=100".to_string(),
            ];
            let scene = Scene::load(Path::new("scenes/entropy_wave_fv.toml"), &sets).unwrap();
            let (mut scheme, mut x) = scene.build().unwrap();
            let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
            run(scheme.as_mut(), &mut x, &cfg, &mut ()).unwrap();
            density_errors(&scene, &scheme.fields(&x), scene.t_end)
                .unwrap()
                .unwrap()
                .l1
        })
        .collect();
    let orders: Vec<f64> = l1.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    // MUSCL with van Leer's limiter clips the extrema of the sine, so the order sits between
    // 1 and 2 at these resolutions, rising with resolution.
    assert!(
        orders[1] > 1.5 && orders[1] >= orders[0] - 0.05,
        "L1 {l1:?}, observed orders {orders:?}"
    );
}
