//! Properties of the integrators, measured on problems with exact solutions.

use pmol_integrators::explicit::{ExplicitMethod, ExplicitStepper};
use pmol_integrators::leapfrog::Leapfrog;
use pmol_integrators::rk4::Rk4;
use pmol_integrators::stability::{
    amplification, axis_limits, empirical_max_dt, linearised_spectrum, predicted_max_dt,
};
use pmol_integrators::test_problems::{LinearSystem, Logistic, StiffLinear};
use pmol_integrators::{
    run, AfterStep, Method, Recorder, RunConfig, RunError, SemiDiscreteSystem, StepControl,
    SystemError,
};

const EXPLICIT: [Method; 4] = [
    Method::ModifiedEuler,
    Method::ModifiedEulerReuse,
    Method::Leapfrog,
    Method::Rk4,
];

fn fixed(method: Method, dt: f64, t_end: f64) -> RunConfig {
    RunConfig::new(method, StepControl::Fixed { dt }, 0.0, t_end)
}

fn adaptive(method: Method, rtol: f64, t_end: f64) -> RunConfig {
    RunConfig::new(
        method,
        StepControl::Adaptive {
            rtol,
            atol: rtol * 1e-3,
            initial_dt: None,
        },
        0.0,
        t_end,
    )
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Least-squares order from errors at step counts N, 2N, 4N, ...
fn order(errors: &[f64]) -> f64 {
    let k = errors.len() as f64;
    let xs: Vec<f64> = (0..errors.len())
        .map(|i| (2f64).powi(i as i32).ln())
        .collect();
    let ys: Vec<f64> = errors.iter().map(|e| e.ln()).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
    let num: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    -num / den
}

/// Global errors at t = 2 on three problems with exact solutions, for N = 40, 80, 160, 320 steps.
fn errors_on(problem: usize, method: Method) -> Vec<f64> {
    let t_end = 2.0;
    [40usize, 80, 160, 320]
        .iter()
        .map(|&n| {
            let dt = t_end / n as f64;
            let cfg = fixed(method, dt, t_end);
            match problem {
                0 => {
                    let mut s = LinearSystem::oscillator(1.0);
                    let mut x = vec![1.0, 0.0];
                    run(&mut s, &mut x, &cfg, &mut ()).unwrap();
                    max_abs_diff(&x, &[t_end.cos(), -t_end.sin()])
                }
                1 => {
                    // Damped rotation x' = A x, A = [[−0.1, 1], [−1, −0.1]], partitioned as
                    // (x0 drifts with x1) only formally: leapfrog is tested on problem 0.
                    let mut s = LinearSystem::new(2, vec![-0.1, 1.0, -1.0, -0.1]);
                    let mut x = vec![1.0, 0.0];
                    run(&mut s, &mut x, &cfg, &mut ()).unwrap();
                    let d = (-0.1 * t_end).exp();
                    max_abs_diff(&x, &[d * t_end.cos(), -d * t_end.sin()])
                }
                _ => {
                    let mut x = vec![0.1];
                    run(&mut Logistic, &mut x, &cfg, &mut ()).unwrap();
                    (x[0] - Logistic::exact(0.1, t_end)).abs()
                }
            }
        })
        .collect()
}

#[test]
fn observed_orders_of_the_explicit_methods() {
    let expected = [
        (Method::ModifiedEuler, 2.0),
        (Method::ModifiedEulerReuse, 2.0),
        (Method::Leapfrog, 2.0),
        (Method::Rk4, 4.0),
    ];
    for (method, p) in expected {
        let problems: &[usize] = if method == Method::Leapfrog {
            &[0]
        } else {
            &[0, 1, 2]
        };
        for &problem in problems {
            let e = errors_on(problem, method);
            let q = order(&e);
            assert!(
                (q - p).abs() < 0.1,
                "{method} on problem {problem}: observed order {q:.3} (errors {e:?}), expected {p}"
            );
        }
    }
}

#[test]
fn rhs_evaluations_per_step() {
    for (method, per_step, startup) in [
        (Method::ModifiedEuler, 2, 0),
        (Method::ModifiedEulerReuse, 1, 1),
        (Method::Leapfrog, 1, 1),
        (Method::Rk4, 4, 0),
    ] {
        let mut s = LinearSystem::oscillator(1.0);
        let mut x = vec![1.0, 0.0];
        let stats = run(&mut s, &mut x, &fixed(method, 0.01, 1.0), &mut ()).unwrap();
        assert_eq!(stats.steps, 100, "{method}");
        assert_eq!(stats.rhs_evals, per_step * 100 + startup, "{method}");
    }
}

#[test]
fn diffsol_methods_reach_the_requested_tolerance() {
    for method in [
        Method::Tsit45,
        Method::Bdf,
        Method::TrBdf2,
        Method::Esdirk34,
    ] {
        let mut errors = Vec::new();
        let tolerances = [1e-4, 1e-6, 1e-8];
        for rtol in tolerances {
            let mut s = LinearSystem::new(2, vec![-0.1, 1.0, -1.0, -0.1]);
            let mut x = vec![1.0, 0.0];
            let stats = run(&mut s, &mut x, &adaptive(method, rtol, 2.0), &mut ()).unwrap();
            let d = (-0.2f64).exp();
            let err = max_abs_diff(&x, &[d * 2f64.cos(), -d * 2f64.sin()]);
            // rtol bounds the local error per step; over ~300 steps to t = 2 the global
            // error of a local-error controller may be up to O(steps) times larger. The
            // measured worst case is TR-BDF2 at rtol 1e-8: 46 × rtol.
            assert!(err < 100.0 * rtol, "{method} rtol {rtol}: error {err:.3e}");
            errors.push(err);
            assert!(stats.steps > 0 && stats.rhs_evals >= stats.steps);
            if method.is_implicit() {
                assert!(
                    stats.jacobian_assemblies > 0 && stats.lu_factorisations > 0,
                    "{method}: {stats:?}"
                );
            }
        }
        // A tolerance 100× tighter buys at least a 3× smaller error (BDF is conservative at
        // loose tolerances: 8e-6 at rtol 1e-4, so the error is not proportional to rtol).
        for w in errors.windows(2) {
            assert!(w[1] < w[0] / 3.0, "{method}: errors {errors:?}");
        }
    }
}

#[test]
fn measured_stability_limits_match_theory() {
    let close = |measured: Option<f64>, exact: f64| {
        let m = measured.expect("a limit");
        assert!(
            (m - exact).abs() <= 0.01 * exact,
            "measured {m}, theory {exact}"
        );
    };
    let rk4 = axis_limits(Method::Rk4);
    close(rk4.imaginary, 2.0 * 2f64.sqrt());
    // The real root of 1 + z + z²/2 + z³/6 + z⁴/24 = −1 … |R| = 1 at z ≈ −2.7853.
    close(rk4.real, 2.785293563);
    close(axis_limits(Method::ModifiedEuler).real, 2.0);
    close(axis_limits(Method::Leapfrog).imaginary, 2.0);
    // Modified Euler is unstable on the whole imaginary axis: |R(iy)|² = 1 + y⁴/4.
    assert_eq!(axis_limits(Method::ModifiedEuler).imaginary, Some(0.0));
    assert!(amplification(Method::ModifiedEuler, 0.0, 0.5).unwrap() > 1.0);
}

/// The seed claims the reuse variant's stability is "nearly identical" to leapfrog and RK. The
/// measurement says otherwise: it has half the real-axis limit of modified Euler and no
/// stretch of the imaginary axis at all (documented in the README and the crate docs).
#[test]
fn reuse_variant_stability_region_as_measured() {
    let reuse = axis_limits(Method::ModifiedEulerReuse);
    let real = reuse.real.unwrap();
    assert!((real - 1.0).abs() < 0.01, "real-axis limit {real}");
    assert_eq!(reuse.imaginary, Some(0.0));
}

#[test]
fn predicted_and_bisected_max_dt_agree() {
    let mut advection = LinearSystem::upwind_advection_diffusion(100, 1.0, 0.005);
    let mut chain = LinearSystem::spring_chain(50, 1.0);
    for method in EXPLICIT {
        let system: &mut LinearSystem = if method == Method::Leapfrog {
            &mut chain
        } else {
            &mut advection
        };
        let n = system.n;
        let mut x0: Vec<f64> = (0..n)
            .map(|i| ((i * 7919) % 101) as f64 / 101.0 - 0.5)
            .collect();
        if let Some(p) = system.partition.clone() {
            // The chain's translation mode (ω = 0) drifts linearly at the mean velocity and
            // would trip the growth criterion at any dt: start it at rest.
            let mean = x0[p.velocity.clone()].iter().sum::<f64>() / p.velocity.len() as f64;
            x0[p.velocity].iter_mut().for_each(|v| *v -= mean);
        }
        let spectrum = linearised_spectrum(system, 0.0, &x0);
        let predicted = predicted_max_dt(method, &spectrum).unwrap();
        let bisected = empirical_max_dt(method, system, &x0, 0.3 * predicted, 2000, 10.0).unwrap();
        let rel = (bisected - predicted).abs() / predicted;
        assert!(
            rel < 0.05,
            "{method}: predicted {predicted:.5e}, bisection {bisected:.5e}"
        );
    }
}

fn oscillator_energy(x: &[f64]) -> f64 {
    0.5 * (x[0] * x[0] + x[1] * x[1])
}

#[test]
fn leapfrog_energy_stays_bounded_while_rk4_drifts() {
    let steps = 1_000_000;
    let dt = 0.1;
    let mut s = LinearSystem::oscillator(1.0);
    let e0 = 0.5;
    let mut lf = ExplicitMethod::Leapfrog(Leapfrog::new(s.partition.clone().unwrap()));
    let mut x = vec![1.0, 0.0];
    let (mut first, mut last) = (0.0f64, 0.0f64);
    for k in 0..steps {
        lf.step(&mut s, k as f64 * dt, dt, &mut x);
        let err = (oscillator_energy(&x) - e0).abs() / e0;
        if k < steps / 10 {
            first = first.max(err);
        } else if k >= steps - steps / 10 {
            last = last.max(err);
        }
    }
    // Leapfrog conserves a modified energy: the error oscillates with amplitude O((ω dt)²)
    // and does not grow.
    assert!(first < (dt * dt) / 2.0, "leapfrog energy error {first}");
    assert!(
        last <= first * 1.001,
        "leapfrog energy error grew from {first} to {last}"
    );

    let mut rk = Rk4::default();
    let mut x = vec![1.0, 0.0];
    let mut energy = e0;
    let mut drift_at_tenth = 0.0;
    for k in 0..steps {
        rk.step(&mut s, k as f64 * dt, dt, &mut x);
        let e = oscillator_energy(&x);
        assert!(
            e < energy,
            "RK4's energy must decrease monotonically (|R(iωΔt)| < 1)"
        );
        energy = e;
        if k == steps / 10 {
            drift_at_tenth = (e0 - e) / e0;
        }
    }
    // |R(0.1i)|^{2·10⁶} = (1 − y⁶/72 + y⁸/576)^{10⁶} ≈ exp(−0.0139): a 1.4% loss that grows
    // linearly in time, where leapfrog's error stays at its initial amplitude.
    let drift = (e0 - energy) / e0;
    assert!(drift > 0.013 && drift < 0.0145, "RK4 energy drift {drift}");
    assert!(
        drift > 9.0 * drift_at_tenth,
        "RK4 drift {drift_at_tenth} at 10% of the run, {drift} at the end"
    );
    assert!(
        drift > last,
        "RK4 drift {drift} vs leapfrog's bounded {last}"
    );
}

#[test]
fn bdf_needs_far_fewer_steps_than_rk4_on_a_stiff_system() {
    let stiff = StiffLinear::new(20, 1e6);
    let x0: Vec<f64> = (0..20).map(|i| 1.0 + 0.1 * i as f64).collect();
    let exact = stiff.exact(&x0, 1.0);
    let mut system = stiff.system.clone();
    let spectrum = linearised_spectrum(&mut system, 0.0, &x0);
    let dt = 0.99 * predicted_max_dt(Method::Rk4, &spectrum).unwrap();
    let mut x = x0.clone();
    let rk4 = run(&mut system, &mut x, &fixed(Method::Rk4, dt, 1.0), &mut ()).unwrap();
    let rk4_error = max_abs_diff(&x, &exact);
    let mut x = x0.clone();
    let cfg = RunConfig::new(
        Method::Bdf,
        StepControl::Adaptive {
            rtol: 1e-10,
            atol: 1e-12,
            initial_dt: None,
        },
        0.0,
        1.0,
    );
    let bdf = run(&mut system, &mut x, &cfg, &mut ()).unwrap();
    let bdf_error = max_abs_diff(&x, &exact);
    let target = 1e-8;
    assert!(
        rk4_error < target && bdf_error < target,
        "errors: rk4 {rk4_error:.2e}, bdf {bdf_error:.2e}"
    );
    assert!(
        rk4.steps >= 100 * bdf.steps,
        "steps: rk4 {}, bdf {}",
        rk4.steps,
        bdf.steps
    );
}

#[test]
fn outputs_are_hit_exactly_and_nan_stops_the_run() {
    let mut s = LinearSystem::oscillator(1.0);
    let mut x = vec![1.0, 0.0];
    let mut cfg = fixed(Method::Rk4, 0.03, 1.0);
    cfg.output_times = vec![0.25, 0.5, 0.75];
    let mut rec = Recorder::default();
    run(&mut s, &mut x, &cfg, &mut rec).unwrap();
    assert_eq!(rec.times, vec![0.25, 0.5, 0.75, 1.0]);
    for method in [Method::Bdf, Method::Tsit45] {
        let mut rec = Recorder::default();
        let mut cfg = adaptive(method, 1e-6, 1.0);
        cfg.output_times = vec![0.5];
        let mut x = vec![1.0, 0.0];
        run(&mut s, &mut x, &cfg, &mut rec).unwrap();
        assert_eq!(rec.times, vec![0.5, 1.0]);
        assert!((rec.states[0][0] - 0.5f64.cos()).abs() < 1e-4);
    }

    struct Blowup;
    impl SemiDiscreteSystem for Blowup {
        fn len(&self) -> usize {
            3
        }
        fn rhs(&mut self, t: f64, _x: &[f64], dxdt: &mut [f64]) {
            dxdt.fill(0.0);
            if t > 0.5 {
                dxdt[2] = f64::NAN;
            }
        }
    }
    let mut x = vec![0.0; 3];
    let err = run(
        &mut Blowup,
        &mut x,
        &fixed(Method::ModifiedEuler, 0.1, 1.0),
        &mut (),
    )
    .unwrap_err();
    match err {
        RunError::NonFinite { t, index, .. } => {
            assert_eq!(index, 2);
            assert!((t - 0.6).abs() < 1e-12);
        }
        other => panic!("expected NonFinite, got {other}"),
    }
    assert!(err.to_string().contains("component 2"));
}

#[test]
fn leapfrog_refuses_an_unpartitioned_system_and_cfl_needs_an_estimate() {
    let mut x = vec![0.1];
    let e = run(
        &mut Logistic,
        &mut x,
        &fixed(Method::Leapfrog, 0.1, 1.0),
        &mut (),
    )
    .unwrap_err();
    assert!(
        matches!(e, RunError::Config(ref m) if m.contains("partitioned")),
        "{e}"
    );
    let cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.5 }, 0.0, 1.0);
    assert!(matches!(
        run(&mut Logistic, &mut x, &cfg, &mut ()),
        Err(RunError::Config(_))
    ));
}

/// A system whose operator moves the state between steps and changes its sparsity pattern: the
/// driver must restart or rebuild diffsol solvers and still integrate correctly.
struct Projected {
    inner: LinearSystem,
    pattern_changes: usize,
    step: usize,
}

impl SemiDiscreteSystem for Projected {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.inner.rhs(t, x, dxdt)
    }
    fn sparsity(&self) -> Option<pmol_integrators::SparsityPattern> {
        // Alternate between the exact pattern and a dense one: both contain J's non-zeros.
        if self.pattern_changes.is_multiple_of(2) {
            self.inner.sparsity()
        } else {
            Some(pmol_integrators::SparsityPattern::dense(2))
        }
    }
    fn after_step(&mut self, _t: f64, _dt: f64, x: &mut [f64]) -> Result<AfterStep, SystemError> {
        self.step += 1;
        if x[0].abs() > 10.0 {
            return Err(SystemError("state left the box".into()));
        }
        let sparsity_changed = self.step.is_multiple_of(5);
        if sparsity_changed {
            self.pattern_changes += 1;
        }
        // Renormalise onto the exact invariant circle every 7th step (a projection).
        let state_modified = self.step.is_multiple_of(7);
        if state_modified {
            let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
            x[0] /= r;
            x[1] /= r;
        }
        Ok(AfterStep {
            state_modified,
            sparsity_changed,
        })
    }
}

#[test]
fn diffsol_solvers_survive_projection_and_pattern_changes() {
    for method in [
        Method::Bdf,
        Method::TrBdf2,
        Method::Esdirk34,
        Method::Tsit45,
    ] {
        let mut s = Projected {
            inner: LinearSystem::oscillator(1.0),
            pattern_changes: 0,
            step: 0,
        };
        let mut x = vec![1.0, 0.0];
        let stats = run(&mut s, &mut x, &adaptive(method, 1e-8, 3.0), &mut ()).unwrap();
        assert!(stats.solver_rebuilds > 0);
        let err = max_abs_diff(&x, &[3f64.cos(), -3f64.sin()]);
        assert!(
            err < 1e-5,
            "{method}: error {err:.3e} after {} rebuilds",
            stats.solver_rebuilds
        );
    }
}

/// Viscous Burgers u_t + (u²/2)_x = ν u_xx on 200 periodic cells (central differences): a
/// nonlinear system with a tridiagonal (periodic) pattern and no analytic J·v, so the implicit
/// methods use the coloured finite-difference Jacobian.
struct ViscousBurgers {
    cells: usize,
    nu: f64,
}

impl SemiDiscreteSystem for ViscousBurgers {
    fn len(&self) -> usize {
        self.cells
    }
    fn rhs(&mut self, _t: f64, u: &[f64], dudt: &mut [f64]) {
        let n = self.cells;
        let dx = 1.0 / n as f64;
        for i in 0..n {
            let (l, r) = (u[(i + n - 1) % n], u[(i + 1) % n]);
            dudt[i] = -(r * r - l * l) / (4.0 * dx) + self.nu * (r - 2.0 * u[i] + l) / (dx * dx);
        }
    }
    fn sparsity(&self) -> Option<pmol_integrators::SparsityPattern> {
        let n = self.cells;
        let pairs = (0..n).flat_map(|i| [(i, (i + 1) % n), (i, (i + n - 1) % n)]);
        pmol_integrators::SparsityPattern::from_entries(n, pairs).ok()
    }
}

#[test]
fn coloured_finite_difference_jacobian_drives_the_implicit_methods() {
    let cells = 200;
    let u0: Vec<f64> = (0..cells)
        .map(|i| 1.0 + 0.5 * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / cells as f64).sin())
        .collect();
    let mut reference = u0.clone();
    let mut system = ViscousBurgers { cells, nu: 0.01 };
    run(
        &mut system,
        &mut reference,
        &fixed(Method::Rk4, 2e-5, 0.2),
        &mut (),
    )
    .unwrap();
    for method in [Method::Bdf, Method::TrBdf2, Method::Esdirk34] {
        let mut u = u0.clone();
        let stats = run(&mut system, &mut u, &adaptive(method, 1e-7, 0.2), &mut ()).unwrap();
        let err = max_abs_diff(&u, &reference);
        assert!(
            err < 1e-4,
            "{method}: max difference {err:.3e} from the RK4 reference"
        );
        assert!(stats.jacobian_assemblies > 0);
        // One J·v per colour per assembly (5 colours: the greedy colouring of the periodic
        // tridiagonal pattern needs two extra colours where the cycle of 200 closes).
        let colours = system.sparsity().unwrap().column_colouring().1;
        assert_eq!(colours, 5);
        assert_eq!(
            stats.jvp_evals,
            colours * stats.jacobian_assemblies,
            "{method}: {stats:?}"
        );
    }
}

/// y' = −k y, whose right-hand side, like an Euler flux at negative pressure, has no value
/// outside |y| ≤ 1.5 (it returns NaN there). A first step far beyond the stability limit sends
/// the stages out of that domain.
struct DecayWithDomain {
    k: f64,
}
impl SemiDiscreteSystem for DecayWithDomain {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        dxdt[0] = if x[0].abs() <= 1.5 {
            -self.k * x[0]
        } else {
            f64::NAN
        };
    }
}

#[test]
fn adaptive_methods_reject_steps_whose_stages_leave_the_rhs_domain() {
    // Before the NaN stand-in of the diffsol adapter, tsit45 failed 40 error tests at t = 0
    // here: the NaN of the first attempt stayed in its stage buffer for every later attempt.
    for method in [Method::Tsit45, Method::Bdf, Method::Esdirk34] {
        let mut cfg = adaptive(method, 1e-6, 0.05);
        cfg.control = StepControl::Adaptive {
            rtol: 1e-6,
            atol: 1e-9,
            initial_dt: Some(1.0),
        };
        let mut x = vec![1.0];
        let stats = run(&mut DecayWithDomain { k: 100.0 }, &mut x, &cfg, &mut ())
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        let exact = (-5.0f64).exp();
        assert!(
            (x[0] - exact).abs() < 1e-4 * exact,
            "{method}: y = {}, exact {exact}",
            x[0]
        );
        assert!(
            stats.rejected_steps >= 1,
            "{method}: the first step must be rejected"
        );
    }
}

#[test]
fn a_right_hand_side_that_is_never_finite_fails_with_a_message_that_says_so() {
    let mut cfg = adaptive(Method::Tsit45, 1e-6, 1.0);
    cfg.control = StepControl::Adaptive {
        rtol: 1e-6,
        atol: 1e-9,
        initial_dt: Some(0.1),
    };
    let mut x = vec![2.0];
    let error = run(&mut DecayWithDomain { k: 1.0 }, &mut x, &cfg, &mut ()).unwrap_err();
    assert!(error.to_string().contains("returned NaN or ±∞"), "{error}");
}

/// A growing mode that no dt can damp (a round-off zero mode of a finite-difference
/// Jacobian, +1e-6 here against max|λ| = 100) leaves the prediction where the decaying part of
/// the spectrum puts it: RK4's real-axis limit 2.7853 / 100 for λ = −100, and modified Euler's
/// 2 / 100. The absolute condition |R| ≤ 1 would have given a dt near zero.
#[test]
fn a_mode_growing_slower_than_the_step_resolves_does_not_limit_the_prediction() {
    let spectrum = [(-100.0, 0.0), (1e-6, 0.0)];
    let rk4 = predicted_max_dt(Method::Rk4, &spectrum).unwrap();
    assert!((rk4 - 2.7853e-2).abs() < 1e-5, "rk4 {rk4}");
    let euler = predicted_max_dt(Method::ModifiedEuler, &spectrum).unwrap();
    assert!((euler - 2e-2).abs() < 1e-6, "modified Euler {euler}");
    let decaying_only = predicted_max_dt(Method::Rk4, &spectrum[..1]).unwrap();
    assert_eq!(rk4, decaying_only);
}

/// x'' = −x − γx' (γ = 0.5): a force that depends on the kicked velocity. With the closing
/// force read at the predicted velocity, leapfrog keeps second order (the classical closing
/// kick at v_{j+1/2} would make it first order), measured against the exact damped oscillator
/// from dt = 0.04 to 0.01 at t = 4.
#[test]
fn leapfrog_is_second_order_with_a_velocity_dependent_force() {
    struct Damped;
    impl SemiDiscreteSystem for Damped {
        fn len(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
            dxdt[0] = x[1];
            dxdt[1] = -x[0] - 0.5 * x[1];
        }
        fn partition(&self) -> Option<pmol_integrators::Partition> {
            Some(pmol_integrators::Partition {
                drift: 0..1,
                velocity: 1..2,
            })
        }
    }
    // x(0) = 1, v(0) = 0: x = e^{−t/4}(cos ωt + sin(ωt)/(4ω)), ω = √(1 − 1/16).
    let t_end = 4.0;
    let omega = (1.0f64 - 1.0 / 16.0).sqrt();
    let exact =
        (-t_end / 4.0f64).exp() * ((omega * t_end).cos() + (omega * t_end).sin() / (4.0 * omega));
    let errors: Vec<f64> = [0.04, 0.02, 0.01]
        .iter()
        .map(|&dt| {
            let mut x = vec![1.0, 0.0];
            run(
                &mut Damped,
                &mut x,
                &fixed(Method::Leapfrog, dt, t_end),
                &mut (),
            )
            .unwrap();
            (x[0] - exact).abs()
        })
        .collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(
            (order - 2.0).abs() < 0.1,
            "errors {errors:?}, order {order}"
        );
    }
}

/// The low-Mach mechanism on a model (`LinearSystem::driven_oscillators`, ζ = 0.01, four fast
/// modes): diffsol's variable-order BDF climbs to orders 3–5, which are not A-stable for
/// eigenvalues 0.6° from the imaginary axis, and its steps then grow like the fast frequency
/// ω; capped at order 2 (`RunConfig::bdf_max_order`), like the A-stable ESDIRK34 and
/// TR-BDF2, its step count does not depend on ω. Measured (rtol 1e-6, t = 10, ω = 10² → 10³):
/// BDF 7 681 → 78 200, BDF ≤ 2 7 530 → 7 855, TR-BDF2 2 897 → 2 926, ESDIRK34 1 586 → 1 507
/// (`cargo run --release -p pmol-integrators --example weakly_damped_acoustics`).
#[test]
fn bdf_capped_at_order_two_steps_over_weakly_damped_fast_modes() {
    let modes = 4;
    let steps_and_error = |method: Method, cap: Option<usize>, omega: f64| {
        let mut system = LinearSystem::driven_oscillators(omega, 0.01, modes);
        let mut x = LinearSystem::driven_oscillators_start(modes);
        let mut cfg = adaptive(method, 1e-6, 10.0);
        cfg.control = StepControl::Adaptive {
            rtol: 1e-6,
            atol: 1e-6,
            initial_dt: None,
        };
        cfg.bdf_max_order = cap;
        let stats = run(&mut system, &mut x, &cfg, &mut ()).unwrap();
        // s(t) = sin t exactly: the fast modes do not act back on the slow oscillator.
        (stats, (x[0] - 10f64.sin()).abs())
    };
    let (free_slow, _) = steps_and_error(Method::Bdf, None, 1e2);
    let (free_fast, _) = steps_and_error(Method::Bdf, None, 1e3);
    assert!(
        free_fast.steps > 5 * free_slow.steps,
        "uncapped BDF: {} → {} steps",
        free_slow.steps,
        free_fast.steps
    );
    assert!(free_fast.steps_at_order.iter().skip(3).sum::<usize>() > free_fast.steps / 2);
    for (method, cap) in [
        (Method::Bdf, Some(2)),
        (Method::TrBdf2, None),
        (Method::Esdirk34, None),
    ] {
        let (slow, _) = steps_and_error(method, cap, 1e2);
        let (fast, error) = steps_and_error(method, cap, 1e3);
        let ratio = fast.steps as f64 / slow.steps as f64;
        assert!(
            ratio < 1.2,
            "{method} (cap {cap:?}): {} → {} steps",
            slow.steps,
            fast.steps
        );
        assert!(error < 2e-3, "{method} (cap {cap:?}): error in s {error:e}");
        if cap.is_some() {
            // Only the steps at whose end diffsol raised the order to 3 were above the cap,
            // and each of them was followed by a restart.
            assert_eq!(fast.steps_at_order.len(), 4);
            assert_eq!(fast.steps_at_order[3], fast.order_restarts);
            assert!(fast.order_restarts > 0);
        }
    }
}

#[test]
fn an_order_cap_is_refused_outside_bdf_and_outside_one_to_five() {
    for (method, cap) in [
        (Method::Esdirk34, 2),
        (Method::Rk4, 2),
        (Method::Bdf, 0),
        (Method::Bdf, 6),
    ] {
        let mut system = Logistic;
        let mut x = vec![0.1];
        let mut cfg = if method.is_adaptive() {
            adaptive(method, 1e-6, 1.0)
        } else {
            fixed(method, 0.1, 1.0)
        };
        cfg.bdf_max_order = Some(cap);
        match run(&mut system, &mut x, &cfg, &mut ()) {
            Err(RunError::Config(message)) => {
                // The message names the cap, and what is wrong with it: its value for bdf,
                // the method otherwise.
                let culprit = if method == Method::Bdf {
                    format!("not {cap}")
                } else {
                    format!("not to {method}")
                };
                assert!(
                    message.contains("order cap") && message.contains(&culprit),
                    "{message}"
                );
            }
            other => panic!("{method} with cap {cap}: {other:?}"),
        }
        assert_eq!(x, [0.1], "nothing is integrated");
    }
}
