//! The 2D Taylor–Green vortex with weakly compressible SPH (`scenes/taylor_green_sph.toml`,
//! Re = 100, Ma = 0.1, quintic spline with h = Δx, density by continuity started from the
//! exact pressure field, box-volume constraint, δ-SPH density diffusion δ = 0.1, particle
//! shifting with velocity scale 0.5): the kinetic energy decays like exp(−16π²νt)
//! (`exact::taylor_green`).
//!
//! Measured relative error of the total kinetic energy at t = 0.5 (RK4, CFL 0.5; `cargo run
//! --release --example taylor_green_low_mach -- N 0.5 0.1 rk4`): −2.473e-4 at 25² (pinned
//! below; −9.33e-3 before the volume constraint and the shifting velocity 0.5, which were
//! added for the low-Mach limit, tests/sph_low_mach.rs); 50² was −1.96e-2 before them,
//! −8.52e-3 with them in session 6 (2026-12-13) and −1.24e-2 with the session-13 build
//! (2026-12-22; scenes/README.md, "SPH low-Mach Taylor–Green"). No convergence is asserted.
//! Before the exact initial pressure, shifting and density diffusion, the scene lost −97 % at
//! 50²: the particles paired and clustered along the stretching directions of the flow.

use std::path::Path;

use pmol::exact::taylor_green::TaylorGreenVortex;
use pmol::scene::Scene;
use pmol_integrators::{run, RunConfig};

const SCENE: &str = include_str!("../scenes/taylor_green_sph.toml");

/// Measured (x86-64, release): 25², t = 0.5, re-pinned with the volume constraint and
/// shifting velocity 0.5 (was −9.333e-3).
const PINNED_KE_ERROR_25: f64 = -2.473e-4;

/// The scene at `resolution` particles per unit length with h = Δx, and further overrides.
fn scene_at(resolution: usize, sets: &[String]) -> Scene {
    let mut all = vec![
        format!("scheme.resolution={resolution}"),
        format!("scheme.smoothing_length.fixed={}", 1.0 / resolution as f64),
    ];
    all.extend(sets.iter().cloned());
    Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), SCENE, &all).unwrap()
}

/// (relative KE error at t_end, steps).
fn ke_relative_error(scene: &Scene) -> (f64, usize) {
    let (mut scheme, mut x) = scene.build().unwrap();
    let ke0 = scheme.totals(&x).energy;
    let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
    let stats = run(&mut *scheme, &mut x, &cfg, &mut ()).unwrap();
    let ke = scheme.totals(&x).energy;
    let vortex = TaylorGreenVortex::new(1.0, scene.physics.viscosity.unwrap(), 1.0, 100.0).unwrap();
    // The lattice samples ⟨|u|²⟩/2 = U²/4 exactly (a discrete orthogonality of the cosines).
    assert!(
        (ke0 - vortex.mean_kinetic_energy(0.0)).abs() < 1e-12,
        "{ke0}"
    );
    let exact = vortex.mean_kinetic_energy(scene.t_end);
    ((ke - exact) / exact, stats.steps)
}

#[test]
fn kinetic_energy_decays_like_exp_minus_16_pi_squared_nu_t() {
    let (error, steps) = ke_relative_error(&scene_at(25, &[]));
    assert!(
        error.abs() < 0.02,
        "relative KE error {error} ({steps} steps)"
    );
    assert!(
        (error - PINNED_KE_ERROR_25).abs() < 0.03 * PINNED_KE_ERROR_25.abs(),
        "regression pin: relative KE error {error}, pinned {PINNED_KE_ERROR_25}"
    );
}

/// The stiff low-Mach limit: with c0 = U/Ma the acoustic CFL condition makes an explicit
/// method's step count grow like 1/Ma. A reduced case (10², t_end = 0.02, RK4 at CFL 0.5) at
/// Ma = 0.1 and 0.01: the observed slope d log(steps)/d log(1/Ma) must be 1 to within 5 %.
#[test]
fn explicit_step_count_grows_like_one_over_mach() {
    let steps_at = |mach: f64| {
        let sets = vec![
            "t_end=0.02".to_string(),
            format!("initial.taylor_green.p0={}", 1.0 / (mach * mach)),
        ];
        let scene = scene_at(10, &sets);
        let (mut scheme, mut x) = scene.build().unwrap();
        let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
        run(&mut *scheme, &mut x, &cfg, &mut ()).unwrap().steps as f64
    };
    let (coarse, fine) = (steps_at(0.1), steps_at(0.01));
    let slope = (fine / coarse).ln() / 10f64.ln();
    assert!(
        (slope - 1.0).abs() < 0.05,
        "steps {coarse} at Ma = 0.1, {fine} at Ma = 0.01: slope {slope}"
    );
}

/// `scheme.neighbor_skin` changes the neighbour list (its entries and how often it is
/// rebuilt), not the results: pairs beyond the support are skipped exactly and the rows are
/// sorted, so the scene at 25² run to t = 0.1 under its own integrator ends in the same bits
/// with the default skin (a quarter of the interaction radius) and with 0.1 of it, which
/// holds fewer entries and is rebuilt more often. A negative skin is refused by name.
#[test]
fn the_neighbor_skin_changes_the_list_not_the_bits() {
    let run_with = |skin: Option<&str>| {
        let sets: Vec<String> = skin
            .iter()
            .map(|s| format!("scheme.neighbor_skin={s}"))
            .chain(["t_end=0.1".to_string()])
            .collect();
        let scene = scene_at(25, &sets);
        let mut scheme = pmol::scheme::sph::build_scheme::<2>(&scene).unwrap();
        let mut x = scheme.initial_state();
        let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
        run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
        let entries = scheme.neighbor_list().neighbors().len();
        (x, scheme.total_builds(), entries)
    };
    let (default_x, default_builds, default_entries) = run_with(None);
    let (thin_x, thin_builds, thin_entries) = run_with(Some("0.1"));
    assert!(
        thin_builds > default_builds && thin_entries < default_entries,
        "builds {thin_builds} against {default_builds}, entries {thin_entries} against \
         {default_entries}"
    );
    assert!(default_x
        .iter()
        .zip(&thin_x)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    let refused = Scene::from_str_with(
        Path::new("scenes/taylor_green_sph.toml"),
        SCENE,
        &["scheme.neighbor_skin=-0.1".to_string()],
    )
    .and_then(|scene| scene.build().map(|_| ()))
    .unwrap_err()
    .to_string();
    assert!(refused.contains("scheme.neighbor_skin = -0.1"), "{refused}");
}
