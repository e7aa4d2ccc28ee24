//! One driver that runs any [`Method`] on any [`SemiDiscreteSystem`].
//!
//! Step control is a fixed dt, dt = C × the system's stable step (CFL), or diffsol's adaptive
//! control from rtol/atol. The run stops exactly at each requested output time. After every
//! accepted step the state is checked for NaN/Inf (the error names the time and the first bad
//! component) and the system's [`after_step`](SemiDiscreteSystem::after_step) operator runs.

use std::collections::BTreeMap;
use std::time::Instant;

use diffsol::ode_solver::state::StateCommon;
use diffsol::{
    BdfState, DiffsolError, NonLinearOp, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverProblem, OdeSolverState, OdeSolverStopReason, RkState, Vector,
};
use serde::Serialize;

use crate::diffsol_adapter::{
    as_mut_slice, as_slice, DiffsolEquations, Mat, Vec64, NONFINITE_STAND_IN,
};
use crate::explicit::{ExplicitMethod, ExplicitStepper};
use crate::leapfrog::Leapfrog;
use crate::method::Method;
use crate::modified_euler::ModifiedEuler;
use crate::modified_euler_reuse::ModifiedEulerReuse;
use crate::rk4::Rk4;
use crate::schur_complement_lu::SchurComplementLu;
use crate::system::{SemiDiscreteSystem, StableStep, SystemError};

/// How the step size is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum StepControl {
    /// A constant dt (the last step before an output time is shortened to hit it).
    Fixed { dt: f64 },
    /// dt = courant × [`SemiDiscreteSystem::stable_step`], re-evaluated every step.
    Cfl { courant: f64 },
    /// diffsol's error control (adaptive methods only); `initial_dt` seeds the first step.
    Adaptive {
        rtol: f64,
        atol: f64,
        initial_dt: Option<f64>,
    },
}

/// What to run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunConfig {
    pub method: Method,
    pub control: StepControl,
    pub t0: f64,
    pub t_end: f64,
    /// Times in (t0, t_end] at which the observer sees the state; t_end is always one of them.
    pub output_times: Vec<f64>,
    /// Accepted steps allowed before the run stops with an error.
    pub max_steps: usize,
    /// The highest order diffsol's variable-order BDF may run at (1–5; `None`: 5, its own
    /// limit). Only orders 1 and 2 are A-stable: orders 3–5 are A(α)-stable with α = 86.0°,
    /// 73.4°, 51.8°, so weakly damped fast oscillations (eigenvalues within 90° − α of the
    /// imaginary axis, such as the acoustic modes of the low-Mach limit) are amplified at
    /// some steps of the size of their period and force the step down to it
    /// (`integrators/examples/weakly_damped_acoustics.rs`). diffsol 0.19 has no such setting; the driver
    /// enforces it by restarting the method at order 1 (`state_mut`, which drops the history
    /// and keeps y, dy and the step) after each step at whose end diffsol raised the order
    /// above the cap; the first order-1 step often fails the error test, so the cap pays off
    /// only where the instability costs more (on the model it does; on the SPH Taylor–Green
    /// vortex at 50² it does not: scenes/README.md, session 10). Refused for every other method.
    pub bdf_max_order: Option<usize>,
}

impl RunConfig {
    pub fn new(method: Method, control: StepControl, t0: f64, t_end: f64) -> Self {
        Self {
            method,
            control,
            t0,
            t_end,
            output_times: Vec::new(),
            max_steps: 10_000_000,
            bdf_max_order: None,
        }
    }
}

/// Work statistics of one run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RunStatistics {
    pub steps: usize,
    pub rejected_steps: usize,
    /// Of the rejected steps: local error test failures (diffsol methods only).
    pub error_test_failures: usize,
    /// Of the rejected steps: Newton convergence failures (diffsol implicit methods only).
    pub newton_failures: usize,
    pub rhs_evals: usize,
    pub jvp_evals: usize,
    pub jacobian_assemblies: usize,
    /// Of the Jacobian assemblies, those the system filled analytically
    /// ([`SemiDiscreteSystem::jacobian_values`]); the others were coloured finite differences.
    pub analytic_jacobians: usize,
    pub lu_factorisations: usize,
    pub newton_iterations: usize,
    /// diffsol solvers rebuilt from their state (sparsity changes, state modified by an operator).
    pub solver_rebuilds: usize,
    /// Restarts at order 1 that enforced [`RunConfig::bdf_max_order`].
    pub order_restarts: usize,
    /// For diffsol methods: `steps_at_order[k]` accepted steps ended at order k (BDF's
    /// variable order, which diffsol may change at the end of a step for the next one; the
    /// fixed order of a Runge–Kutta tableau). With [`RunConfig::bdf_max_order`] the steps that
    /// ended above the cap are the [`order_restarts`](Self::order_restarts).
    pub steps_at_order: Vec<usize>,
    pub dt_min: f64,
    pub dt_max: f64,
    /// For CFL control: how many steps each constraint limited.
    pub dt_limited_by: BTreeMap<&'static str, usize>,
    pub wall_s: f64,
    /// Of `wall_s` (diffsol methods only): seconds in F (every evaluation, also those of the
    /// coloured Jacobian assemblies), in Jacobian assemblies without their F evaluations (the
    /// analytic fill, or the colouring's bookkeeping), and the rest: diffsol itself, i.e. the
    /// sparse LU (symbolic at each new pattern, numeric at each Newton set-up), the solves and
    /// the vector work, plus the system's `after_step`.
    pub rhs_wall_s: f64,
    pub jacobian_wall_s: f64,
    pub solver_wall_s: f64,
}

impl RunStatistics {
    fn record_dt(&mut self, dt: f64) {
        if self.steps == 0 || dt < self.dt_min {
            self.dt_min = dt;
        }
        if self.steps == 0 || dt > self.dt_max {
            self.dt_max = dt;
        }
    }
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// A NaN or infinity appeared in the state.
    NonFinite {
        t: f64,
        index: usize,
        value: f64,
    },
    /// The system's operator rejected the state.
    System {
        t: f64,
        error: SystemError,
    },
    /// diffsol failed (e.g. step size underflow, too many Newton failures).
    Solver {
        t: f64,
        message: String,
    },
    /// The configuration cannot run (method and system or step control do not fit).
    Config(String),
    /// The observer failed (e.g. could not write output).
    Observer {
        t: f64,
        message: String,
    },
    TooManySteps {
        t: f64,
        steps: usize,
    },
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::NonFinite { t, index, value } => {
                write!(
                    f,
                    "the state became non-finite at t = {t:.6e}: component {index} is {value}"
                )
            }
            RunError::System { t, error } => write!(f, "at t = {t:.6e}: {error}"),
            RunError::Solver { t, message } => {
                write!(f, "the time integrator failed at t = {t:.6e}: {message}")
            }
            RunError::Config(m) => f.write_str(m),
            RunError::Observer { t, message } => {
                write!(f, "output at t = {t:.6e} failed: {message}")
            }
            RunError::TooManySteps { t, steps } => {
                write!(
                    f,
                    "stopped after {steps} steps at t = {t:.6e} (the step limit)"
                )
            }
        }
    }
}
impl std::error::Error for RunError {}

/// Receives the state at output times and progress after each step.
pub trait Observer {
    fn output(&mut self, _t: f64, _x: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn progress(&mut self, _t: f64, _stats: &RunStatistics) {}
}
impl Observer for () {}

/// Records every output (time and state), for tests and small studies.
#[derive(Default)]
pub struct Recorder {
    pub times: Vec<f64>,
    pub states: Vec<Vec<f64>>,
}
impl Observer for Recorder {
    fn output(&mut self, t: f64, x: &[f64]) -> Result<(), String> {
        self.times.push(t);
        self.states.push(x.to_vec());
        Ok(())
    }
}

/// Counts right-hand-side evaluations of the explicit methods.
struct Counted<'a, S: ?Sized> {
    inner: &'a mut S,
    rhs: usize,
}
impl<S: SemiDiscreteSystem + ?Sized> SemiDiscreteSystem for Counted<'_, S> {
    fn len(&self) -> usize {
        self.inner.len()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.rhs += 1;
        self.inner.rhs(t, x, dxdt)
    }
}

fn first_non_finite(x: &[f64]) -> Option<(usize, f64)> {
    x.iter().position(|v| !v.is_finite()).map(|i| (i, x[i]))
}

fn check_finite(t: f64, x: &[f64]) -> Result<(), RunError> {
    match first_non_finite(x) {
        Some((index, value)) => Err(RunError::NonFinite { t, index, value }),
        None => Ok(()),
    }
}

fn output_schedule(cfg: &RunConfig) -> Result<Vec<f64>, RunError> {
    if !(cfg.t_end.is_finite() && cfg.t0.is_finite() && cfg.t_end > cfg.t0) {
        return Err(RunError::Config(format!(
            "t_end = {} must be finite and after t0 = {}",
            cfg.t_end, cfg.t0
        )));
    }
    let mut times: Vec<f64> = cfg
        .output_times
        .iter()
        .copied()
        .filter(|&t| t > cfg.t0 && t < cfg.t_end)
        .collect();
    if let Some(bad) = cfg.output_times.iter().find(|t| !t.is_finite()) {
        return Err(RunError::Config(format!("output time {bad} is not finite")));
    }
    times.push(cfg.t_end);
    times.sort_by(|a, b| a.total_cmp(b));
    times.dedup();
    Ok(times)
}

/// Run `cfg.method` on `system` from `x` (the initial state, overwritten by the final state).
pub fn run<S, O>(
    system: &mut S,
    x: &mut [f64],
    cfg: &RunConfig,
    observer: &mut O,
) -> Result<RunStatistics, RunError>
where
    S: SemiDiscreteSystem + ?Sized,
    O: Observer + ?Sized,
{
    if x.len() != system.len() {
        return Err(RunError::Config(format!(
            "initial state has {} components, the system {}",
            x.len(),
            system.len()
        )));
    }
    check_finite(cfg.t0, x)?;
    match (cfg.bdf_max_order, cfg.method) {
        (Some(order), Method::Bdf) if !(1..=5).contains(&order) => {
            return Err(RunError::Config(format!(
                "the BDF order cap must be 1 to 5, not {order}"
            )))
        }
        (Some(_), Method::Bdf) | (None, _) => {}
        (Some(_), method) => {
            return Err(RunError::Config(format!(
                "an order cap applies to bdf only, not to {method}"
            )))
        }
    }
    let outputs = output_schedule(cfg)?;
    let start = Instant::now();
    let mut stats = if cfg.method.is_fixed_step() {
        run_explicit(system, x, cfg, &outputs, observer)?
    } else {
        run_diffsol(system, x, cfg, &outputs, observer)?
    };
    stats.wall_s = start.elapsed().as_secs_f64();
    Ok(stats)
}

fn explicit_stepper<S: SemiDiscreteSystem + ?Sized>(
    method: Method,
    system: &S,
) -> Result<ExplicitMethod, RunError> {
    Ok(match method {
        Method::ModifiedEuler => ExplicitMethod::ModifiedEuler(ModifiedEuler::default()),
        Method::ModifiedEulerReuse => {
            ExplicitMethod::ModifiedEulerReuse(ModifiedEulerReuse::default())
        }
        Method::Rk4 => ExplicitMethod::Rk4(Rk4::default()),
        Method::Leapfrog => {
            let p = system.partition().ok_or_else(|| {
                RunError::Config("leapfrog needs a system partitioned into positions and velocities; this one is not".into())
            })?;
            let n = system.len();
            if p.drift.len() != p.velocity.len() || p.drift.end > n || p.velocity.end > n {
                return Err(RunError::Config(format!(
                    "invalid partition for leapfrog: drift {:?}, velocity {:?}, n = {n}",
                    p.drift, p.velocity
                )));
            }
            ExplicitMethod::Leapfrog(Leapfrog::new(p))
        }
        other => {
            return Err(RunError::Config(format!(
                "{other} is not a fixed-step method"
            )))
        }
    })
}

/// The step for the current state from the step control.
fn choose_dt<S: SemiDiscreteSystem + ?Sized>(
    system: &mut S,
    control: StepControl,
    t: f64,
    x: &[f64],
) -> Result<(f64, Option<&'static str>), RunError> {
    match control {
        StepControl::Fixed { dt } if dt > 0.0 && dt.is_finite() => Ok((dt, None)),
        StepControl::Fixed { dt } => Err(RunError::Config(format!("dt = {dt} must be positive and finite"))),
        StepControl::Cfl { courant } if !(courant > 0.0 && courant.is_finite()) => {
            Err(RunError::Config(format!("cfl = {courant} must be positive and finite")))
        }
        StepControl::Cfl { courant } => match system.stable_step(t, x) {
            Some(StableStep { dt, limited_by }) if dt > 0.0 && dt.is_finite() => Ok((courant * dt, Some(limited_by))),
            Some(StableStep { dt, limited_by }) => Err(RunError::System {
                t,
                error: SystemError(format!("the stable step from the {limited_by} condition is {dt}, not a positive number")),
            }),
            None => Err(RunError::Config("CFL step control needs a stable-step estimate, which this system does not give".into())),
        },
        StepControl::Adaptive { .. } => Err(RunError::Config(
            "rtol/atol step control needs an adaptive method (tsit45, bdf, tr_bdf2, esdirk34)".into(),
        )),
    }
}

fn run_explicit<S, O>(
    system: &mut S,
    x: &mut [f64],
    cfg: &RunConfig,
    outputs: &[f64],
    observer: &mut O,
) -> Result<RunStatistics, RunError>
where
    S: SemiDiscreteSystem + ?Sized,
    O: Observer + ?Sized,
{
    let mut stepper = explicit_stepper(cfg.method, system)?;
    let mut stats = RunStatistics::default();
    let mut t = cfg.t0;
    let mut extra_rhs = 0;
    for &target in outputs {
        while t < target {
            let (mut dt, limited_by) = choose_dt(system, cfg.control, t, x)?;
            // Hit the output time exactly; a step within a relative 1e-9 of it is stretched.
            let last = t + dt * (1.0 + 1e-9) >= target;
            if last {
                dt = target - t;
            }
            let mut counted = Counted {
                inner: &mut *system,
                rhs: 0,
            };
            stepper.step(&mut counted, t, dt, x);
            extra_rhs += counted.rhs;
            t = if last { target } else { t + dt };
            check_finite(t, x)?;
            stats.record_dt(dt);
            stats.steps += 1;
            if let Some(name) = limited_by {
                *stats.dt_limited_by.entry(name).or_insert(0) += 1;
            }
            let after = system
                .after_step(t, dt, x)
                .map_err(|error| RunError::System { t, error })?;
            if after.state_modified {
                stepper.restart();
                check_finite(t, x)?;
            }
            stats.rhs_evals = extra_rhs;
            observer.progress(t, &stats);
            if stats.steps >= cfg.max_steps && t < cfg.t_end {
                return Err(RunError::TooManySteps {
                    t,
                    steps: stats.steps,
                });
            }
        }
        observer
            .output(t, x)
            .map_err(|message| RunError::Observer { t, message })?;
    }
    stats.rhs_evals = extra_rhs;
    Ok(stats)
}

type Problem<'s, S> = OdeSolverProblem<DiffsolEquations<'s, S>>;
/// The linear solver of every implicit method: faer's sparse LU after the elimination of the
/// kinematic unknowns ([`crate::schur_complement_lu`]).
type Ls = SchurComplementLu;

fn solver_error(t: f64, e: DiffsolError) -> RunError {
    RunError::Solver {
        t,
        message: e.to_string(),
    }
}

fn run_diffsol<S, O>(
    system: &mut S,
    x: &mut [f64],
    cfg: &RunConfig,
    outputs: &[f64],
    observer: &mut O,
) -> Result<RunStatistics, RunError>
where
    S: SemiDiscreteSystem + ?Sized,
    O: Observer + ?Sized,
{
    let (rtol, atol, initial_dt) = match cfg.control {
        StepControl::Adaptive {
            rtol,
            atol,
            initial_dt,
        } => {
            if !(rtol > 0.0 && atol > 0.0 && rtol.is_finite() && atol.is_finite()) {
                return Err(RunError::Config(format!(
                    "rtol = {rtol} and atol = {atol} must be positive"
                )));
            }
            (rtol, atol, initial_dt)
        }
        _ => {
            return Err(RunError::Config(format!(
                "{} is adaptive: give rtol/atol, not a fixed dt or a CFL number",
                cfg.method
            )))
        }
    };
    let n = x.len();
    let started = Instant::now();
    let eqn = DiffsolEquations::new(system, x).map_err(RunError::Config)?;
    let mut problem = OdeBuilder::<Mat>::new()
        .t0(cfg.t0)
        .rtol(rtol)
        .atol([atol])
        .build_from_eqn(eqn)
        .map_err(|e| solver_error(cfg.t0, e))?;
    problem.ode_options.max_number_timesteps = cfg.max_steps;
    if let Some(h) = initial_dt {
        problem.h0 = h;
    }
    let problem = &problem;
    let mut driver = DiffsolDriver {
        problem,
        n,
        outputs,
        observer,
        stats: RunStatistics::default(),
        max_steps: cfg.max_steps,
        initial_dt,
        max_order: None,
        work: vec![0.0; n],
    };
    let t0 = cfg.t0;
    let mut solve = || -> Result<Vec<f64>, RunError> {
        Ok(match cfg.method {
            Method::Bdf => {
                let state = problem.bdf_state::<Ls>().map_err(|e| solver_error(t0, e))?;
                driver.max_order = cfg.bdf_max_order;
                driver.drive(
                    state,
                    |p, s| p.bdf_solver::<Ls>(s),
                    BdfState::new_from_common,
                )?
            }
            Method::TrBdf2 => {
                let tableau = diffsol::Tableau::tr_bdf2();
                let state = problem
                    .rk_state_and_consistent::<Ls>(&tableau)
                    .map_err(|e| solver_error(t0, e))?;
                driver.drive(
                    state,
                    |p, s| p.tr_bdf2_solver::<Ls>(s),
                    RkState::new_from_common,
                )?
            }
            Method::Esdirk34 => {
                let tableau = diffsol::Tableau::esdirk34();
                let state = problem
                    .rk_state_and_consistent::<Ls>(&tableau)
                    .map_err(|e| solver_error(t0, e))?;
                driver.drive(
                    state,
                    |p, s| p.esdirk34_solver::<Ls>(s),
                    RkState::new_from_common,
                )?
            }
            Method::Tsit45 => {
                let state = problem
                    .rk_state(&diffsol::Tableau::tsit45())
                    .map_err(|e| solver_error(t0, e))?;
                driver.drive(state, |p, s| p.tsit45_solver(s), RkState::new_from_common)?
            }
            m => return Err(RunError::Config(format!("{m} is not a diffsol method"))),
        })
    };
    let nonfinite = |e: RunError| match e {
        RunError::Solver { t, message } if problem.eqn.counters.nonfinite_rhs.get() > 0 => {
            RunError::Solver {
                t,
                message: format!(
                    "{message} (the right-hand side returned NaN or ±∞ in {} evaluations, \
                     replaced by ±{NONFINITE_STAND_IN:e} so that those steps were rejected)",
                    problem.eqn.counters.nonfinite_rhs.get()
                ),
            }
        }
        other => other,
    };
    let final_state = solve().map_err(nonfinite)?;
    let mut stats = driver.stats;
    let counters = &problem.eqn.counters;
    stats.rhs_evals = counters.rhs.get();
    stats.jvp_evals = counters.jvp.get();
    stats.jacobian_assemblies = counters.jacobians.get();
    stats.analytic_jacobians = counters.analytic_jacobians.get();
    stats.rhs_wall_s = counters.rhs_seconds.get();
    stats.jacobian_wall_s = counters.jacobian_seconds.get();
    stats.solver_wall_s =
        started.elapsed().as_secs_f64() - stats.rhs_wall_s - stats.jacobian_wall_s;
    x.copy_from_slice(&final_state);
    Ok(stats)
}

struct DiffsolDriver<'p, 's, 'o, S: SemiDiscreteSystem + ?Sized, O: ?Sized> {
    problem: &'p Problem<'s, S>,
    n: usize,
    outputs: &'o [f64],
    observer: &'o mut O,
    stats: RunStatistics,
    max_steps: usize,
    initial_dt: Option<f64>,
    /// [`RunConfig::bdf_max_order`] for the BDF run, `None` for the others.
    max_order: Option<usize>,
    work: Vec<f64>,
}

impl<'p, 's, S, O> DiffsolDriver<'p, 's, '_, S, O>
where
    S: SemiDiscreteSystem + ?Sized,
    O: Observer + ?Sized,
{
    fn add_solver_statistics(&mut self, s: &diffsol::ode_solver::OdeSolverStatistics) {
        self.stats.rejected_steps +=
            s.number_of_error_test_failures + s.number_of_nonlinear_solver_fails;
        self.stats.error_test_failures += s.number_of_error_test_failures;
        self.stats.newton_failures += s.number_of_nonlinear_solver_fails;
        self.stats.lu_factorisations += s.number_of_linear_solver_setups;
        self.stats.newton_iterations += s.number_of_nonlinear_solver_iterations;
    }

    /// Step a diffsol solver through the output times, rebuilding it from its state when the
    /// sparsity pattern changes (the history survives) and restarting it (first order, history
    /// dropped) when the system's operator modified the state.
    fn drive<Sol, St>(
        &mut self,
        mut state: St,
        build: impl Fn(&'p Problem<'s, S>, St) -> Result<Sol, DiffsolError>,
        from_common: impl Fn(StateCommon<Vec64>) -> St,
    ) -> Result<Vec<f64>, RunError>
    where
        Sol: OdeSolverMethod<'p, DiffsolEquations<'s, S>, State = St>,
        St: OdeSolverState<Vec64>,
    {
        let t0 = state.as_ref().t;
        if let Some(h) = self.initial_dt {
            *state.as_mut().h = h;
        }
        let mut solver = build(self.problem, state).map_err(|e| solver_error(t0, e))?;
        for &target in self.outputs {
            let mut t = solver.state().t;
            if t < target {
                solver
                    .set_stop_time(target)
                    .map_err(|e| solver_error(t, e))?;
            }
            while t < target {
                let reason = solver.step().map_err(|e| solver_error(t, e))?;
                let t_new = solver.state().t;
                let dt = t_new - t;
                t = if matches!(reason, OdeSolverStopReason::TstopReached) {
                    target
                } else {
                    t_new
                };
                self.stats.record_dt(dt);
                self.stats.steps += 1;
                let order = solver.order();
                if self.stats.steps_at_order.len() <= order {
                    self.stats.steps_at_order.resize(order + 1, 0);
                }
                self.stats.steps_at_order[order] += 1;
                if self.max_order.is_some_and(|cap| order > cap) {
                    // A restart: diffsol re-initialises its history at order 1 from (y, dy)
                    // before the next step (`RunConfig::bdf_max_order`).
                    solver.state_mut();
                    self.stats.order_restarts += 1;
                }
                // The operator works on a copy: taking `state_mut()` would make diffsol treat
                // the state as modified and restart its history on every step.
                self.work.copy_from_slice(as_slice(solver.state().y));
                check_finite(t, &self.work)?;
                let result = self
                    .problem
                    .eqn
                    .system
                    .borrow_mut()
                    .after_step(t, dt, &mut self.work);
                let after = result.map_err(|error| RunError::System { t, error })?;
                if after.state_modified {
                    check_finite(t, &self.work)?;
                    as_mut_slice(solver.state_mut().y).copy_from_slice(&self.work);
                }
                if after.sparsity_changed {
                    self.problem
                        .eqn
                        .refresh_pattern()
                        .map_err(RunError::Config)?;
                }
                if after.state_modified || after.sparsity_changed {
                    self.add_solver_statistics(solver.get_statistics());
                    let mut state = solver.into_state();
                    if after.state_modified {
                        let mut common = state.into_common();
                        self.problem
                            .eqn
                            .rhs()
                            .call_inplace(&common.y, t, &mut common.dy);
                        state = from_common(common);
                    }
                    solver = build(self.problem, state).map_err(|e| solver_error(t, e))?;
                    self.stats.solver_rebuilds += 1;
                    if t < target {
                        solver
                            .set_stop_time(target)
                            .map_err(|e| solver_error(t, e))?;
                    }
                }
                self.observer.progress(t, &self.stats);
                if self.stats.steps >= self.max_steps && t < target {
                    return Err(RunError::TooManySteps {
                        t,
                        steps: self.stats.steps,
                    });
                }
            }
            let y = as_slice(solver.state().y);
            self.observer
                .output(t, y)
                .map_err(|message| RunError::Observer { t, message })?;
        }
        self.add_solver_statistics(solver.get_statistics());
        debug_assert_eq!(solver.state().y.len(), self.n);
        Ok(as_slice(solver.state().y).to_vec())
    }
}
