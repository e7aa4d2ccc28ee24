//! The stiff low-Mach limit of weakly compressible SPH (issue 4) on reduced Taylor–Green
//! vortices (`scenes/taylor_green_sph.toml`, Re = 100, h = Δx): Ma = U/c0 is set through
//! p0 = ρU²/(γ Ma²).
//!
//! - Accuracy: with the box-volume constraint (`scheme.volume_constraint`, on in the scene) the
//!   kinetic-energy error at Ma = 0.01 stays close to the one at Ma = 0.1: the incompressible
//!   limit is smooth. Without it the mean density of density by continuity drifts and becomes
//!   a uniform pressure c0² δρ̄ ∝ 1/Ma² that ruins the run (`volume_constraint.rs`).
//! - Cost: an explicit method's step count is CFL-limited by c0, so it grows like 1/Ma (ratio
//!   10 between Ma = 0.1 and 0.01), while the adaptive steps of BDF and ESDIRK34 follow the
//!   vortex, as far as their Newton iterations converge (they use the analytic Jacobian of
//!   `src/scheme/sph/jacobian.rs`, which holds the volume constraint's global ratio fixed).
//! - The analytic Jacobian itself: J·v against central differences of F.
//!
//! The numbers are regression pins measured (x86-64, release) with `cargo run --release
//! --example taylor_green_low_mach -- 16 0.1 0.1,0.01 modified_euler` (and `… -- 16 0.1
//! 0.03,0.003 modified_euler,bdf,esdirk34 - 1e-4`); the tolerance is stated at each assertion. The
//! full tables (Ma down to 0.003, rtol = 1e-5) are in scenes/README.md, "SPH low-Mach
//! Taylor–Green": the current one at 50², t = 0.5 (session 13, 2026-12-22), every method at
//! 25², t = 0.5 (session 12), and the earlier 25², t = 0.1 ones (sessions 5 and 6).

use std::path::Path;

use pmol::exact::taylor_green::TaylorGreenVortex;
use pmol::scene::Scene;
use pmol_integrators::{
    run, Method, RunConfig, RunStatistics, SemiDiscreteSystem, SparsityPattern, StepControl,
};

const SCENE: &str = include_str!("../scenes/taylor_green_sph.toml");

/// Relative KE error (KE − KE_exact)/KE_exact at 16², t = 0.1, modified Euler at CFL 0.5.
const PINNED_KE_ERROR_MA_0_1: f64 = 4.692e-3;
const PINNED_KE_ERROR_MA_0_01: f64 = 9.647e-3;
/// The same at Ma = 0.01 without the volume constraint.
const PINNED_KE_ERROR_MA_0_01_UNCONSTRAINED: f64 = -5.283e-1;
/// At 16², t = 0.1, Ma = 0.003: modified Euler (CFL 0.5; RK4 gives the same 1.034e-2), BDF and
/// ESDIRK34 (rtol = atol = 1e-4; BDF with the finite-difference Jacobian, ESDIRK34 with the
/// analytic one, the combinations asserted below).
const PINNED_EXPLICIT_KE_ERROR_16: f64 = 1.034e-2;
const PINNED_BDF_KE_ERROR_16: f64 = 1.011e-2;
const PINNED_ESDIRK34_KE_ERROR_16: f64 = 1.148e-2;

/// The scene at `resolution`² (h = Δx), `t_end` and Mach number `mach`, run with `method`
/// (CFL 0.5, or rtol = atol = 1e-4 when adaptive) and further overrides: the relative KE
/// error at t_end and the run statistics.
fn run_at(
    resolution: usize,
    t_end: f64,
    mach: f64,
    method: &str,
    sets: &[&str],
) -> (f64, RunStatistics) {
    let p0 = 1.0 / (mach * mach);
    let mut all = vec![
        format!("scheme.resolution={resolution}"),
        format!("scheme.smoothing_length.fixed={}", 1.0 / resolution as f64),
        format!("t_end={t_end}"),
        format!("initial.taylor_green.p0={p0}"),
    ];
    all.extend(sets.iter().map(|s| s.to_string()));
    let scene =
        Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), SCENE, &all).unwrap();
    let method = Method::from_name(method).unwrap();
    let control = if method.is_adaptive() {
        StepControl::Adaptive {
            rtol: 1e-4,
            atol: 1e-4,
            initial_dt: None,
        }
    } else {
        StepControl::Cfl { courant: 0.5 }
    };
    let (mut scheme, mut x) = scene.build().unwrap();
    let cfg = RunConfig::new(method, control, 0.0, t_end);
    let stats = run(&mut *scheme, &mut x, &cfg, &mut ()).unwrap();
    let vortex = TaylorGreenVortex::new(1.0, scene.physics.viscosity.unwrap(), 1.0, p0).unwrap();
    let exact = vortex.mean_kinetic_energy(t_end);
    ((scheme.totals(&x).energy - exact) / exact, stats)
}

/// Regression pins hold to 2 % of their value (the runs are deterministic; the margin covers
/// floating-point differences between platforms and compilers, not a change of the scheme).
fn assert_pinned(name: &str, value: f64, pinned: f64) {
    assert!(
        (value - pinned).abs() <= 0.02 * pinned.abs(),
        "{name}: {value:.4e}, pinned {pinned:.4e}"
    );
}

#[test]
fn kinetic_energy_error_at_mach_0_01_stays_close_to_the_one_at_mach_0_1() {
    let (coarse, explicit_coarse) = run_at(16, 0.1, 0.1, "modified_euler", &[]);
    let (fine, explicit_fine) = run_at(16, 0.1, 0.01, "modified_euler", &[]);
    assert_pinned("KE error at Ma = 0.1", coarse, PINNED_KE_ERROR_MA_0_1);
    assert_pinned("KE error at Ma = 0.01", fine, PINNED_KE_ERROR_MA_0_01);
    // The incompressible limit is smooth: the two errors differ by less than 1 % of the
    // kinetic energy (measured 0.50 %; without the constraint the Ma = 0.01 error is −53 %,
    // the test below).
    assert!(
        (fine - coarse).abs() < 1e-2,
        "KE error {fine:.3e} at Ma = 0.01 against {coarse:.3e} at Ma = 0.1"
    );
    // CFL-limited by c0 = U/Ma: the explicit step count grows like 1/Ma.
    let ratio = explicit_fine.steps as f64 / explicit_coarse.steps as f64;
    assert!(
        (ratio - 10.0).abs() <= 0.5,
        "explicit steps {} at Ma = 0.1, {} at Ma = 0.01",
        explicit_coarse.steps,
        explicit_fine.steps
    );
}

#[test]
fn without_the_volume_constraint_the_mean_density_drift_ruins_mach_0_01() {
    let (unconstrained, _) = run_at(
        16,
        0.1,
        0.01,
        "modified_euler",
        &["scheme.volume_constraint=false"],
    );
    assert_pinned(
        "KE error at Ma = 0.01 without the volume constraint",
        unconstrained,
        PINNED_KE_ERROR_MA_0_01_UNCONSTRAINED,
    );
}

/// The volume constraint couples every particle to every other through s (a rank-one term the
/// neighbour-graph pattern omits). While frozen, a density perturbation must change the
/// position and velocity rows of F only of the particles within the kernel support (3h, the
/// quintic spline), bit for bit, and density rows only within two supports (shifting); free,
/// it reaches every particle. (The scheme's own pattern is cut at 2h for the analytic
/// Jacobian, `sparsity.rs`, so the support is measured here from the positions.)
/// Before s was frozen, that outside part was added to the local entries of every column of
/// the same colour of the coloured Jacobian and Newton diverged for dt ≳ c₀⁻² (483 BDF steps
/// at 16², Ma = 0.003 against 33 now).
#[test]
fn frozen_volume_ratio_confines_a_density_perturbation_to_its_pattern_column() {
    let resolution = 16;
    let sets = [
        format!("scheme.resolution={resolution}"),
        format!("scheme.smoothing_length.fixed={}", 1.0 / resolution as f64),
        "t_end=0.02".to_string(),
        "initial.taylor_green.p0=10000".to_string(),
    ];
    let scene =
        Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), SCENE, &sets).unwrap();
    let (mut scheme, mut x) = scene.build().unwrap();
    // A lattice feels no force from a uniform pressure, so s only matters once the particles
    // have moved off it.
    let cfg = RunConfig::new(
        Method::ModifiedEuler,
        StepControl::Cfl { courant: 0.5 },
        0.0,
        0.02,
    );
    run(&mut *scheme, &mut x, &cfg, &mut ()).unwrap();
    let particles = resolution * resolution;
    let perturbed_particle = 37;
    let column = 4 * particles + perturbed_particle; // ρ (state: x, y | vx, vy | ρ)
    let support = 3.0 / resolution as f64;
    let distance = |p: usize| -> f64 {
        let d = |axis: usize| {
            let a = x[2 * p + axis] - x[2 * perturbed_particle + axis];
            a - a.round()
        };
        d(0).hypot(d(1))
    };
    let rows_of_particle = |p: usize| {
        [
            2 * p,
            2 * p + 1,
            2 * particles + 2 * p,
            2 * particles + 2 * p + 1,
            4 * particles + p,
        ]
    };
    let mut in_column = vec![false; x.len()];
    let mut two_hops = vec![false; x.len()];
    for p in 0..particles {
        for r in rows_of_particle(p) {
            in_column[r] = distance(p) < support;
            two_hops[r] = distance(p) < 2.0 * support;
        }
    }
    let mut base = vec![0.0; x.len()];
    scheme.rhs(0.02, &x, &mut base);
    let mut perturbed = x.clone();
    perturbed[column] *= 1.0 + 1e-6;
    let mut frozen = vec![0.0; x.len()];
    scheme.freeze_couplings_outside_pattern(true);
    scheme.rhs(0.02, &perturbed, &mut frozen);
    scheme.freeze_couplings_outside_pattern(false);
    let mut free = vec![0.0; x.len()];
    scheme.rhs(0.02, &perturbed, &mut free);
    let outside = |f: &[f64], rows: std::ops::Range<usize>| {
        rows.filter(|&r| !in_column[r] && f[r] != base[r]).count()
    };
    let (positions_and_velocities, densities) = (0..4 * particles, 4 * particles..x.len());
    // Exactly local in positions and velocities. The density rows keep the one coupling the
    // pattern omits besides s: with shifting, dρ_i/dt reads δv_k of its neighbours, and δv_k
    // reads V_j = m/ρ_j of theirs (`shifting.rs`), a two-hop coupling.
    assert_eq!(
        outside(&frozen, positions_and_velocities.clone()),
        0,
        "frozen: position or velocity rows outside the pattern column changed"
    );
    let density_row = |p: usize| 4 * particles + p;
    let beyond_two_hops = |f: &[f64]| {
        (0..particles)
            .filter(|&p| !two_hops[density_row(p)] && f[density_row(p)] != base[density_row(p)])
            .count()
    };
    assert!(
        outside(&frozen, densities) > 0,
        "frozen: the two-hop coupling is missing"
    );
    assert_eq!(
        beyond_two_hops(&frozen),
        0,
        "frozen: density rows beyond two hops changed"
    );
    assert!(
        (0..x.len()).any(|r| in_column[r] && frozen[r] != base[r]),
        "frozen: the perturbation had no effect at all"
    );
    assert!(
        outside(&free, positions_and_velocities) > 0 && beyond_two_hops(&free) > 0,
        "free: s should couple the perturbation to every particle"
    );
}

/// The Jacobian an implicit run is given (`scheme.jacobian`, `src/scheme/sph/jacobian.rs`):
/// the analytic one with kinematic position rows (the default, `sparsity.rs`) or with the
/// shift's derivatives kept in them (`scheme.jacobian_exact_positions = true`), or coloured
/// finite differences.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Jacobian {
    Analytic,
    AnalyticExactPositions,
    FiniteDifference,
}

/// Steps of an implicit method at 16², t = 0.1, Ma = 0.03 and 0.003, with the given Jacobian,
/// and the KE error at Ma = 0.003; checks that the Jacobian asked for is the one used.
fn implicit_runs(method: &str, jacobian: Jacobian) -> (usize, usize, f64) {
    let sets: &[&str] = match jacobian {
        Jacobian::Analytic => &["scheme.jacobian=analytic"],
        Jacobian::AnalyticExactPositions => &[
            "scheme.jacobian=analytic",
            "scheme.jacobian_exact_positions=true",
        ],
        Jacobian::FiniteDifference => &["scheme.jacobian=finite_difference"],
    };
    let (_, coarse) = run_at(16, 0.1, 0.03, method, sets);
    let (error, fine) = run_at(16, 0.1, 0.003, method, sets);
    let analytic = match jacobian {
        Jacobian::Analytic | Jacobian::AnalyticExactPositions => fine.jacobian_assemblies,
        Jacobian::FiniteDifference => 0,
    };
    assert!(
        fine.jacobian_assemblies > 0 && fine.analytic_jacobians == analytic,
        "{method}, {jacobian:?}: {} of {} Jacobians analytic",
        fine.analytic_jacobians,
        fine.jacobian_assemblies
    );
    (coarse.steps, fine.steps, error)
}

/// The explicit step is CFL-limited by c₀ = U/Ma: ×10 over the decade Ma = 0.03 → 0.003 (1067
/// steps at Ma = 0.003, asserted below). The implicit error control follows the vortex, whose
/// time scale does not depend on Ma, so an implicit step count must grow by less than half of
/// that, ×5, and stay below a fifth of the explicit count at Ma = 0.003; its KE error stays
/// within 2× of the explicit one (the bound; the explicit pin is checked by the next
/// test). Which Jacobian meets this depends on the method (measured here, rtol 1e-4):
/// BDF 40 → 33 steps with the finite-difference Jacobian but 39 → 239 with the analytic one
/// (119 Newton failures; the truncated pattern is part of the cause, what else is not settled:
/// scenes/README.md, "Session 7"); ESDIRK34 43 → 141 with the analytic one but 12 → 92 with
/// finite differences (99 Newton failures, which the elimination of scenes/README.md traced to
/// the volume ratio's rank-one term that no sparse Jacobian holds, `volume_constraint.rs`). The
/// ESDIRK34 case runs with the shift's derivatives in the position rows: with the default
/// kinematic rows its Ma = 0.03 run needs 23 steps instead of 43 and its Ma = 0.003 run 152
/// instead of 141 (Newton-failure limited either way), a ratio of 6.6, so the ×5 bound is not
/// met there. The two combinations that meet the bound are asserted; the others are pinned as
/// work counts by the test after them. Over t = 0.5 (the t_end) the defaults meet it
/// too: `implicit_steps_with_the_default_jacobian_do_not_grow_like_one_over_mach_to_t_0_5`.
fn assert_step_count_does_not_grow_like_one_over_mach(
    method: &str,
    jacobian: Jacobian,
    pinned_error: f64,
) {
    let (coarse, fine, error) = implicit_runs(method, jacobian);
    let ratio = fine as f64 / coarse as f64;
    assert!(
        ratio < 5.0 && fine < 1067 / 5,
        "{method}, {jacobian:?}: steps {coarse} at Ma = 0.03, {fine} at Ma = 0.003 (explicit: \
         107 and 1067)"
    );
    assert_pinned(
        &format!("{method} KE error at Ma = 0.003"),
        error,
        pinned_error,
    );
    assert!(
        error.abs() <= 2.0 * PINNED_EXPLICIT_KE_ERROR_16.abs(),
        "{method} KE error {error:.3e} against {PINNED_EXPLICIT_KE_ERROR_16:.3e} explicit at \
         Ma = 0.003"
    );
}

#[test]
fn bdf_with_the_finite_difference_jacobian_does_not_grow_like_one_over_mach() {
    assert_step_count_does_not_grow_like_one_over_mach(
        "bdf",
        Jacobian::FiniteDifference,
        PINNED_BDF_KE_ERROR_16,
    );
}

#[test]
fn esdirk34_with_the_analytic_jacobian_does_not_grow_like_one_over_mach() {
    assert_step_count_does_not_grow_like_one_over_mach(
        "esdirk34",
        Jacobian::AnalyticExactPositions,
        PINNED_ESDIRK34_KE_ERROR_16,
    );
}

/// The other combinations (see above), pinned as work counts within 10 %: BDF with the
/// analytic Jacobian 39 and 203 steps (239 with the shift's derivatives in the position rows),
/// ESDIRK34 with the default analytic one 23 and 152, with finite differences 12 and 92.
#[test]
fn implicit_step_counts_with_the_other_jacobian_are_pinned() {
    for (method, jacobian, pinned) in [
        ("bdf", Jacobian::Analytic, [39, 203]),
        ("bdf", Jacobian::AnalyticExactPositions, [39, 239]),
        ("esdirk34", Jacobian::Analytic, [23, 152]),
        ("esdirk34", Jacobian::FiniteDifference, [12, 92]),
    ] {
        let (coarse, fine, _) = implicit_runs(method, jacobian);
        for (steps, pinned, mach) in [(coarse, pinned[0], 0.03), (fine, pinned[1], 0.003)] {
            assert!(
                (steps as f64 - pinned as f64).abs() <= 0.1 * pinned as f64,
                "{method}, {jacobian:?}, Ma = {mach}: {steps} steps, pinned {pinned}"
            );
        }
    }
}

/// The same question over the t_end = 0.5 at 16², with the defaults the implicit
/// runs get (the analytic Jacobian with kinematic position rows, uncapped BDF), rtol 1e-4:
/// there the start-up transient that makes the t = 0.1 runs above Newton-failure limited is a
/// small part of the run. Measured (`cargo run --release --example taylor_green_low_mach --
/// 16 0.5 0.03,0.003 modified_euler,bdf,esdirk34 - 1e-4`): modified Euler 534 → 5 334 steps
/// (×10), BDF 227 → 348 (×1.5), ESDIRK34 133 → 545 (×4.1); KE errors at Ma = 0.003 1.447e-2
/// (explicit), 1.301e-2 (BDF), 1.884e-2 (ESDIRK34), so within 2× of the explicit one. Step
/// counts pinned within 10 %, KE errors within 2 %.
#[test]
fn implicit_steps_with_the_default_jacobian_do_not_grow_like_one_over_mach_to_t_0_5() {
    let (explicit_error, explicit_coarse) = run_at(16, 0.5, 0.03, "modified_euler", &[]);
    let (explicit_error_fine, explicit_fine) = run_at(16, 0.5, 0.003, "modified_euler", &[]);
    eprintln!(
        "modified_euler: {} → {} steps, KE error {explicit_error:.3e} → \
         {explicit_error_fine:.3e}",
        explicit_coarse.steps, explicit_fine.steps
    );
    let explicit_ratio = explicit_fine.steps as f64 / explicit_coarse.steps as f64;
    assert!(
        (explicit_ratio - 10.0).abs() <= 0.5,
        "explicit ×{explicit_ratio}"
    );
    assert_pinned(
        "explicit KE error at Ma = 0.003, t = 0.5",
        explicit_error_fine,
        1.447e-2,
    );
    for (method, pinned_steps, pinned_error) in [
        ("bdf", [227, 348], 1.301e-2),
        ("esdirk34", [133, 545], 1.884e-2),
    ] {
        let (_, coarse) = run_at(16, 0.5, 0.03, method, &[]);
        let (error, fine) = run_at(16, 0.5, 0.003, method, &[]);
        eprintln!(
            "{method}: {} → {} steps, KE error at Ma = 0.003 {error:.3e}, {} of {} Jacobians \
             analytic",
            coarse.steps, fine.steps, fine.analytic_jacobians, fine.jacobian_assemblies
        );
        assert!(
            fine.jacobian_assemblies > 0 && fine.analytic_jacobians == fine.jacobian_assemblies,
            "{method}: the default is the analytic Jacobian"
        );
        let ratio = fine.steps as f64 / coarse.steps as f64;
        assert!(
            ratio < 5.0 && fine.steps < explicit_fine.steps / 5,
            "{method}: {} → {} steps against explicit {} → {}",
            coarse.steps,
            fine.steps,
            explicit_coarse.steps,
            explicit_fine.steps
        );
        assert!(
            error.abs() <= 2.0 * explicit_error_fine.abs(),
            "{method}: KE error {error:.3e} against {explicit_error_fine:.3e} explicit"
        );
        assert_pinned(&format!("{method} KE error, t = 0.5"), error, pinned_error);
        for (steps, pinned) in [
            (coarse.steps, pinned_steps[0]),
            (fine.steps, pinned_steps[1]),
        ] {
            assert!(
                (steps as f64 - pinned as f64).abs() <= 0.1 * pinned as f64,
                "{method}: {steps} steps, pinned {pinned}"
            );
        }
    }
}

/// `scheme.jacobian` names: an unknown one, and `analytic` where the analytic Jacobian does not
/// cover the scene (the Sod tube: density by summation), are refused by name.
#[test]
fn jacobian_key_refuses_unknown_names_and_uncovered_scenes() {
    let scene = Scene::from_str_with(
        Path::new("scenes/taylor_green_sph.toml"),
        SCENE,
        &["scheme.jacobian=newton".to_string()],
    );
    let message = match scene.map(|s| s.build().map(|_| ())) {
        Ok(Ok(())) => panic!("an unknown scheme.jacobian built"),
        Ok(Err(e)) => e.to_string(),
        Err(e) => e.to_string(),
    };
    assert!(
        message.contains("scheme.jacobian") && message.contains("newton"),
        "{message}"
    );
    let sod = Scene::from_str_with(
        Path::new("scenes/sod_sph.toml"),
        include_str!("../scenes/sod_sph.toml"),
        &["scheme.jacobian=analytic".to_string()],
    )
    .unwrap();
    let message = sod.build().map(|_| ()).unwrap_err().to_string();
    assert!(
        message.contains("analytic Jacobian does not cover") && message.contains("summation"),
        "{message}"
    );
}

#[test]
fn explicit_kinetic_energy_error_at_mach_0_003() {
    let (explicit_error, explicit) = run_at(16, 0.1, 0.003, "modified_euler", &[]);
    assert_pinned(
        "explicit KE error at Ma = 0.003",
        explicit_error,
        PINNED_EXPLICIT_KE_ERROR_16,
    );
    // CFL-limited by c₀ = U/Ma = 333: 0.1 / (0.5 h/c₀) ≈ 1067 steps.
    assert_eq!(explicit.steps, 1067);
}

/// A deterministic uniform number in (−1, 1) from a 64-bit LCG (Knuth's MMIX constants).
fn uniform(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// Per field (position, velocity and density rows), ‖J v − D v‖₂ / ‖D v‖₂ with J the analytic
/// Jacobian of `src/scheme/sph/jacobian.rs` and D v = (F(x + εv) − F(x − εv))/(2ε) the central
/// difference (error O(ε²) ≈ 1e-12 relative, round-off ≈ 1e-16/ε relative to F), at a
/// disordered state of the 16² periodic Taylor–Green box at Ma = 0.01: positions moved by up
/// to 0.2 Δx, velocities by up to 0.2 U, densities by up to 1e-3 ρ, all at random; v random
/// with the same scales.
fn analytic_jacobian_errors(scene_text: &str, sets: &[&str], dense: bool) -> [f64; 3] {
    let resolution = 16;
    let spacing = 1.0 / resolution as f64;
    let mut all = vec![
        format!("scheme.resolution={resolution}"),
        format!("scheme.smoothing_length.fixed={spacing}"),
        "initial.taylor_green.p0=10000".to_string(),
    ];
    all.extend(sets.iter().map(|s| s.to_string()));
    let scene =
        Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), scene_text, &all).unwrap();
    let (mut scheme, mut x) = scene.build().unwrap();
    let n = resolution * resolution;
    assert_eq!(x.len(), 5 * n, "state: x, y | vx, vy | ρ");
    let mut random = 0x5eed_u64;
    let scale = |r: usize| {
        if r < 2 * n {
            0.2 * spacing
        } else if r < 4 * n {
            0.2
        } else {
            1e-3
        }
    };
    for (r, c) in x.iter_mut().enumerate() {
        *c += scale(r) * uniform(&mut random) * if r >= 4 * n { *c } else { 1.0 };
    }
    let v: Vec<f64> = (0..x.len())
        .map(|r| scale(r) * uniform(&mut random))
        .collect();
    let mut f = vec![0.0; x.len()];
    scheme.rhs(0.0, &x, &mut f);
    let pattern = if dense {
        SparsityPattern::dense(x.len())
    } else {
        scheme.sparsity().unwrap()
    };
    let mut values = vec![0.0; pattern.nnz()];
    assert!(
        scheme.jacobian_values(0.0, &x, &pattern, &mut values),
        "the analytic Jacobian should cover the scene"
    );
    let mut jv = vec![0.0; x.len()];
    for (col, v_col) in v.iter().enumerate() {
        for k in pattern.col_ptr()[col]..pattern.col_ptr()[col + 1] {
            jv[pattern.row_idx()[k]] += values[k] * v_col;
        }
    }
    let eps = 1e-6;
    let shifted =
        |sign: f64| -> Vec<f64> { x.iter().zip(&v).map(|(a, b)| a + sign * eps * b).collect() };
    let (mut plus, mut minus) = (vec![0.0; x.len()], vec![0.0; x.len()]);
    scheme.rhs(0.0, &shifted(1.0), &mut plus);
    scheme.rhs(0.0, &shifted(-1.0), &mut minus);
    let fd: Vec<f64> = plus
        .iter()
        .zip(&minus)
        .map(|(p, m)| (p - m) / (2.0 * eps))
        .collect();
    let block = |rows: std::ops::Range<usize>| {
        let (mut error, mut norm) = (0.0, 0.0);
        for r in rows {
            error += (jv[r] - fd[r]).powi(2);
            norm += fd[r].powi(2);
        }
        (error / norm).sqrt()
    };
    [block(0..2 * n), block(2 * n..4 * n), block(4 * n..5 * n)]
}

/// The scene without particle shifting and the volume constraint: every remaining term
/// (continuity 2.7, momentum 2.5 with the linear or γ = 7 Tait law, Morris viscosity, δ-SPH)
/// is differentiated exactly, so J v matches the central difference to its own error.
#[test]
fn analytic_jacobian_matches_finite_differences_with_the_exact_terms() {
    let exact_terms = SCENE
        .replace("particle_shifting = 0.5\n", "")
        .replace("volume_constraint = true\n", "");
    assert!(!exact_terms
        .lines()
        .any(|l| l.starts_with("particle_shifting") || l.starts_with("volume_constraint")));
    // Post-step shifting moves the particles between steps and is no term of F, so the same
    // exact terms describe F with it (the Jacobian once differentiated its transport terms).
    let post_step = SCENE
        .replace(
            "particle_shifting = 0.5\n",
            "particle_shifting = { velocity = 0.5, mode = \"post_step\" }\n",
        )
        .replace("volume_constraint = true\n", "");
    assert!(post_step.contains("mode = \"post_step\""));
    for (scene, sets) in [
        (&exact_terms, &[][..]),
        (&exact_terms, &["initial.taylor_green.gamma=7"][..]),
        (&post_step, &[][..]),
    ] {
        let errors = analytic_jacobian_errors(scene, sets, true);
        for (field, error) in ["position", "velocity", "density"].iter().zip(errors) {
            assert!(
                error < 1e-6,
                "{sets:?}: {field} rows of J v off by {error:.3e} (relative)"
            );
        }
    }
}

/// With every term of the scene on, the analytic Jacobian leaves out shifting's density
/// dependence, the ALE term's density dependence and the volume ratio's derivative
/// (`jacobian.rs`), and its pattern drops the pairs beyond 2h (`sparsity.rs`). The size of
/// these omissions relative to J v, per field, as regression pins (2 %): on the full (dense)
/// pattern 1.80e-3 (positions: shifting's ∂δv/∂ρ), 1.11e-2 (velocities: the volume ratio) and
/// 5.46e-2 (densities: shifting's ∂δv/∂ρ in the continuity term; 0.398 before the two-hop
/// term ∂δv_l/∂x_j of the common neighbours l was added); on the scheme's pattern 0.661
/// (its position rows keep ∂ẋ/∂x_i and ∂ẋ/∂v_i only, `sparsity.rs`; 9.20e-2 with
/// `scheme.jacobian_exact_positions = true`), 0.138 and 0.218 (0.367 without the two-hop
/// term). The position rows' omission is of the size of their J v because v moves the
/// positions by 0.2 Δx and the velocities by 0.2 U, and ∂δv/∂x ~ U/Δx; in Newton's matrix
/// I − hγJ it enters as hγ ∂δv/∂x, small at the steps of the low-Mach runs: the Newton
/// iterations did not change (scenes/README.md, "Session 13"). Without the volume constraint
/// the velocity rows are exact up to the ALE term's density dependence (measured 1.04e-4).
#[test]
fn analytic_jacobian_omission_with_every_term_on() {
    let dense = analytic_jacobian_errors(SCENE, &[], true);
    let truncated = analytic_jacobian_errors(SCENE, &[], false);
    let exact_positions =
        analytic_jacobian_errors(SCENE, &["scheme.jacobian_exact_positions=true"], false);
    let unconstrained = SCENE.replace("volume_constraint = true\n", "");
    let velocity_rows = analytic_jacobian_errors(&unconstrained, &[], true)[1];
    println!(
        "omission, dense pattern: {:.3e} {:.3e} {:.3e}; scheme pattern: {:.3e} {:.3e} {:.3e}; \
         velocity rows without the volume constraint {velocity_rows:.3e}",
        dense[0], dense[1], dense[2], truncated[0], truncated[1], truncated[2]
    );
    for (name, value, pinned) in [
        ("dense, positions", dense[0], 1.799e-3),
        ("dense, velocities", dense[1], 1.114e-2),
        ("dense, densities", dense[2], 5.458e-2),
        ("truncated, positions", truncated[0], 6.615e-1),
        ("truncated, exact positions", exact_positions[0], 9.199e-2),
        ("truncated, velocities", truncated[1], 1.377e-1),
        ("truncated, densities", truncated[2], 2.184e-1),
    ] {
        assert_pinned(&format!("J v omission, {name}"), value, pinned);
    }
    assert!(velocity_rows < 1e-3, "{velocity_rows:.3e}");
    assert_eq!(
        exact_positions[1..],
        truncated[1..],
        "only the position rows differ"
    );
}

/// The truncated Jacobian pattern is drawn at the positions of its last change, and the
/// neighbour list's relative test may keep the list for longer than that drawing stays
/// close: once an integrator has asked for the pattern, `after_step` reports a change when a
/// particle has moved half the skin from there, even without a list build (a uniform
/// translation, which needs none); before, it does not look.
#[test]
fn the_jacobian_pattern_is_redrawn_at_half_the_skin_without_a_list_build() {
    let sets = [
        "scheme.resolution=16".to_string(),
        format!("scheme.smoothing_length.fixed={}", 1.0 / 16.0),
    ];
    let scene =
        Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), SCENE, &sets).unwrap();
    let mut scheme = pmol::scheme::sph::build_scheme::<2>(&scene).unwrap();
    let mut x = scheme.initial_state();
    let skin = scheme.neighbor_list().skin();
    // Moves every particle by `by` skins along each axis; whether the pattern changed.
    let moved_by = |scheme: &mut pmol::scheme::sph::SphScheme<2>, x: &mut [f64], by: f64| {
        for c in &mut x[..2 * 16 * 16] {
            *c += by * skin;
        }
        scheme.after_step(0.0, 0.0, x).unwrap().sparsity_changed
    };
    let builds = scheme.total_builds();
    assert!(!moved_by(&mut scheme, &mut x, 0.3));
    // 0.6 skin along each axis: 0.85 skin in all, beyond Verlet's skin/2, kept by the
    // relative test.
    assert!(!moved_by(&mut scheme, &mut x, 0.3), "no pattern asked for");
    assert!(scheme.sparsity().is_some());
    assert!(
        moved_by(&mut scheme, &mut x, 0.3),
        "0.9 skin per axis from the drawing"
    );
    assert!(
        !moved_by(&mut scheme, &mut x, 0.1),
        "redrawn at the last report"
    );
    assert_eq!(
        scheme.total_builds(),
        builds,
        "a translation needs no list build"
    );
}

/// The analytic Jacobian's truncated pattern keeps two entries in each position row,
/// ∂ẋ^a_i/∂x^a_i and ∂ẋ^a_i/∂v^a_i, which is what lets the linear solver eliminate the
/// positions (`pmol_integrators::schur_complement_lu`); `scheme.jacobian_exact_positions = true`
/// keeps the shift's derivatives there (particle i's block and its neighbours'). The velocity
/// and density rows are the same either way.
#[test]
fn position_rows_are_kinematic_unless_the_exact_ones_are_asked_for() {
    let n = 16 * 16;
    let row_counts = |exact: bool| -> Vec<usize> {
        let sets = [
            "scheme.resolution=16".to_string(),
            format!("scheme.smoothing_length.fixed={}", 1.0 / 16.0),
            format!("scheme.jacobian_exact_positions={exact}"),
        ];
        let scene =
            Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), SCENE, &sets).unwrap();
        let mut scheme = pmol::scheme::sph::build_scheme::<2>(&scene).unwrap();
        let mut x = scheme.initial_state();
        scheme.after_step(0.0, 0.0, &mut x).unwrap();
        let pattern = scheme.sparsity().expect("a pattern");
        let mut counts = vec![0; pattern.n()];
        for (row, col) in pattern.entries() {
            counts[row] += 1;
            if !exact && row < 2 * n {
                assert!(col == row || col == row + 2 * n, "entry ({row}, {col})");
            }
        }
        counts
    };
    let kinematic = row_counts(false);
    let exact = row_counts(true);
    assert!(kinematic[..2 * n].iter().all(|&c| c == 2));
    // On the lattice the 2h pattern holds 9 particles of 5 unknowns.
    assert!(exact[..2 * n].iter().all(|&c| c >= 45), "{:?}", &exact[..4]);
    assert_eq!(kinematic[2 * n..], exact[2 * n..]);
}
