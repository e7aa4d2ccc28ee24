//! SPH on Sod's shock tube (seed sec. 2), with density by summation (2.6) and by continuity
//! (2.7): the volume-weighted L1 error of the density against
//! the exact solution (Toro 2009, ch. 4), its observed order, leapfrog, and the implicit BDF
//! run with solver rebuilds on neighbour-graph changes.
//!
//! Set-up (`scenes/sod_sph.toml`): equal-mass particles, 400 per unit length in the left state
//! and 50 in the right, frozen buffer particles beyond both ends, cubic spline,
//! h = 1.2 (m/ρ)^{1/d}, artificial viscosity (α, β, ε) = (1, 2, 0.01), RK4 at CFL 0.3, t = 0.2.
//! L1 = Σ_i (m/ρ_i) |ρ_i − ρ_exact(x_i)| over the particles in [0, 1].
//!
//! The pinned values are regression pins (relative tolerance 1e-6: any change of the scheme
//! shows); the targets are stated separately.

use std::path::Path;

use pmol::norms::observed_order;
use pmol::scene::Scene;
use pmol_integrators::{run, Method, RunConfig, RunStatistics, StepControl};

const SOD: &str = include_str!("../scenes/sod_sph.toml");
const TARGET_L1: f64 = 7e-3;

fn scene(sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::from_str_with(Path::new("scenes/sod_sph.toml"), SOD, &sets).unwrap()
}

/// Runs the scene with `control` (or the scene's) and returns L1(ρ) and the statistics.
fn sod_l1(scene: &Scene, method: Method, control: StepControl) -> (f64, RunStatistics) {
    let (mut scheme, mut x) = scene.build().unwrap();
    let mut cfg = RunConfig::new(method, control, 0.0, scene.t_end);
    cfg.max_steps = 200_000;
    let stats = run(&mut *scheme, &mut x, &cfg, &mut ()).unwrap();
    let fields = scheme.fields(&x);
    let solution = scene.initial.exact_riemann().unwrap().unwrap();
    let mut l1 = 0.0;
    for i in 0..fields.len() {
        let xi = fields.position[i];
        assert!(fields.rho[i] > 0.0 && fields.rho[i].is_finite());
        if (0.0..=1.0).contains(&xi) {
            let exact = scene
                .initial
                .exact_density_1d(&solution, xi, scene.t_end)
                .unwrap();
            l1 += fields.volume[i] * (fields.rho[i] - exact).abs();
        }
    }
    (l1, stats)
}

fn scene_l1(sets: &[&str]) -> (f64, RunStatistics) {
    let s = scene(sets);
    sod_l1(&s, s.method, s.control)
}

fn assert_pinned(name: &str, value: f64, pin: f64) {
    assert!(
        (value - pin).abs() <= 1e-6 * pin,
        "{name}: L1 = {value:.7e}, pinned {pin:.7e}"
    );
}

#[test]
fn sod_with_summation_density_meets_the_target() {
    let start = std::time::Instant::now();
    let (l1, stats) = scene_l1(&[]);
    eprintln!(
        "Sod SPH summation: L1 = {l1:.7e}, {} steps, limited by {:?}, {:.2} s",
        stats.steps,
        stats.dt_limited_by,
        start.elapsed().as_secs_f64()
    );
    assert!(l1 <= TARGET_L1, "L1 = {l1:e} > {TARGET_L1:e}");
    assert_pinned("summation", l1, SUMMATION_PIN);
}

const SUMMATION_PIN: f64 = 6.6945808e-3;

/// `artificial_viscosity = {}` is the seed's gas-dynamics set (1, 2, 0.01) the scene spells
/// out: the same bits. Leaving out β alone changes the result.
#[test]
fn artificial_viscosity_defaults_to_the_gas_dynamics_set() {
    let (defaulted, _) = scene_l1(&["scheme.artificial_viscosity={}"]);
    assert_eq!(defaulted, scene_l1(&[]).0);
    let (without_beta, _) = scene_l1(&["scheme.artificial_viscosity={ beta = 0.0 }"]);
    eprintln!("Sod SPH with β = 0: L1 = {without_beta:.7e}");
    assert_ne!(without_beta, defaulted);
}

const CONTINUITY: &str = "scheme.density=\"continuity\"";

/// Density by the continuity equation (seed eq. 2.7) on the same set-up (η = 1.2), started
/// from the summation density: with the gather gradient ∇_i W(h_i) and the grad-h factor Ω_i
/// (`src/scheme/sph/density.rs`) the continuity density follows the summation density and
/// meets the target. Before (symmetrised ∇W_ij, no Ω_i, one summation pass at t = 0):
/// 1.2056383e-2, from a density spike and a depressed left plateau at the contact.
#[test]
fn sod_with_continuity_density_meets_the_target() {
    let start = std::time::Instant::now();
    let (l1, stats) = scene_l1(&[CONTINUITY]);
    eprintln!(
        "Sod SPH continuity: L1 = {l1:.7e}, {} steps, {:.2} s",
        stats.steps,
        start.elapsed().as_secs_f64()
    );
    assert!(l1 <= TARGET_L1, "L1 = {l1:e} > {TARGET_L1:e}");
    assert_pinned("continuity", l1, CONTINUITY_PIN);
}

const CONTINUITY_PIN: f64 = 6.7821550e-3;

/// Observed order of L1(ρ) over 100 → 800 particles per unit length (least-squares slope,
/// `norms::observed_order`; target ≥ 0.7), with the scene's density (`sets` empty) or another.
fn observed_sod_order(label: &str, sets: &[&str], pin_at_400: f64) {
    let resolutions = [100.0, 200.0, 400.0, 800.0];
    let errors: Vec<f64> = resolutions
        .iter()
        .map(|&n| {
            let resolution = format!("scheme.resolution={n}");
            let mut all = sets.to_vec();
            all.push(resolution.as_str());
            scene_l1(&all).0
        })
        .collect();
    let order = observed_order(&resolutions, &errors).unwrap();
    eprintln!("Sod SPH {label} L1 over 100, 200, 400, 800: {errors:?}, observed order {order:.3}");
    assert!(order >= 0.7, "{label}: observed order {order}");
    assert_pinned(&format!("{label} at 400"), errors[2], pin_at_400);
}

/// Density by summation (seed eq. 2.6): measured 0.724 (1.93e-2 → 4.37e-3).
#[test]
fn sod_summation_error_converges_under_particle_refinement() {
    observed_sod_order("summation", &[], SUMMATION_PIN);
}

/// Density by continuity (seed eq. 2.7): measured 0.714 (1.93e-2 → 4.46e-3).
#[test]
fn sod_continuity_error_converges_under_particle_refinement() {
    observed_sod_order("continuity", &[CONTINUITY], CONTINUITY_PIN);
}

/// Variants of the continuity density, none of which reaches 7e-3 (`src/scheme/sph/density.rs`,
/// `density_diffusion.rs`, `config.rs`), pinned so that a change shows (old → new with the
/// gather gradient, Ω_i and the iterated start): the ρ_j-weighted (volume) form of eq. 2.7,
/// 1.4513981e-2 → 1.3840745e-2; δ-SPH density diffusion δ = 0.1 (Molteni & Colagrossi 2009),
/// 1.3546601e-2 → 9.5431697e-3; the prescribed (sharp) start instead of the summed one,
/// 1.41e-2 → 1.8878531e-2 (its ρ_i keeps the offset from the particles' summation density).
#[test]
fn sod_continuity_variants_are_pinned() {
    let (l1, _) = scene_l1(&["scheme.density=\"continuity_volume\""]);
    eprintln!("Sod SPH continuity, volume form: L1 = {l1:.7e}");
    assert_pinned("continuity_volume", l1, 1.3840745e-2);
    let (l1, _) = scene_l1(&[CONTINUITY, "scheme.density_diffusion=0.1"]);
    eprintln!("Sod SPH continuity, δ-SPH δ = 0.1: L1 = {l1:.7e}");
    assert_pinned("continuity + δ-SPH 0.1", l1, 9.5431697e-3);
    let (l1, _) = scene_l1(&[CONTINUITY, "scheme.initial_density=\"prescribed\""]);
    eprintln!("Sod SPH continuity, prescribed start: L1 = {l1:.7e}");
    assert_pinned("continuity, prescribed start", l1, 1.8878531e-2);
}

#[test]
fn leapfrog_runs_sod_with_the_partition() {
    let s = scene(&[]);
    let (l1, stats) = sod_l1(&s, Method::Leapfrog, s.control);
    eprintln!("Sod SPH leapfrog: L1 = {l1:.7e}, {} steps", stats.steps);
    assert!(l1 <= TARGET_L1, "L1 = {l1:e}");
    assert_pinned("leapfrog", l1, 6.7216531e-3);
}

/// BDF (diffsol, sparse LU with the neighbour-graph pattern) on a coarse Sod tube: the run
/// completes and the solver is rebuilt when the neighbour list changes.
#[test]
fn bdf_runs_a_small_sod_and_rebuilds_on_graph_changes() {
    let s = scene(&[
        "scheme.resolution=100",
        "t_end=0.1",
        "integrator.output_times=[0.05]",
    ]);
    let control = StepControl::Adaptive {
        rtol: 1e-4,
        atol: 1e-6,
        initial_dt: Some(1e-4),
    };
    let start = std::time::Instant::now();
    let (l1, stats) = sod_l1(&s, Method::Bdf, control);
    eprintln!(
        "Sod SPH BDF (100/unit, t = 0.1): L1 = {l1:.4e}, {} steps, {} rebuilds, {} RHS, {:.2} s",
        stats.steps,
        stats.solver_rebuilds,
        stats.rhs_evals,
        start.elapsed().as_secs_f64()
    );
    assert!(stats.solver_rebuilds > 0);
    // The explicit RK4 run of the same tube, for comparison of accuracy.
    let (l1_rk4, _) = sod_l1(&s, Method::Rk4, StepControl::Cfl { courant: 0.3 });
    eprintln!("the same with RK4: L1 = {l1_rk4:.4e}");
    assert!(l1 < 2.0 * l1_rk4, "BDF L1 {l1:e} vs RK4 {l1_rk4:e}");
}

/// `scheme.initial_density` names where density by continuity starts; it is refused by name
/// with density by summation and for an unknown value.
#[test]
fn initial_density_key_is_checked() {
    for (sets, message) in [
        (
            &["scheme.initial_density=\"prescribed\""][..],
            "continuity only",
        ),
        (
            &[CONTINUITY, "scheme.initial_density=\"exact\""][..],
            "unknown 'exact'",
        ),
    ] {
        let error = scene(sets)
            .build()
            .err()
            .expect("the scene must be refused");
        assert!(error.to_string().contains(message), "{error}");
    }
}
