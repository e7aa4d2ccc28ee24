//! The stiff low-Mach case of weakly compressible SPH (issue 4): the 2D Taylor–Green vortex at
//! Re = 100 (`scenes/taylor_green_sph.toml`) for several Mach numbers Ma = U/c0 (set through
//! p0 = ρU²/(γ Ma²), γ = 1) and integrators; prints steps, RHS evaluations, wall time, the
//! step limiter, Jacobian assemblies, the signed relative kinetic-energy error (KE − KE_exact)/KE_exact at t_end against
//! KE_exact = (ρU²/4) exp(−16π²νt) (`exact::taylor_green`), and the relative L2 error of the
//! particle velocities against the exact field. For the diffsol methods also the steps rejected
//! by the local error test (`etf`) and by Newton failures (`newton`), the order at which
//! most steps ran, Newton iterations, LU factorisations, the seconds spent in F (`rhs_s`), in
//! Jacobian assemblies besides F (`jac_s`) and in diffsol itself (`slv_s`: mostly the sparse
//! LU), the smallest and largest step, and the restarts that enforced a BDF order cap. The
//! implicit methods
//! use the analytic Jacobian (`src/scheme/sph/jacobian.rs`, `ajac` counts them) on its
//! truncated pattern (`src/scheme/sph/sparsity.rs`).
//!
//! ```text
//! cargo run --release --example taylor_green_low_mach -- [resolution] [t_end] [Ma,Ma,...] [methods] [key=value,...|-] [rtol]
//! ```
//! A method `bdf<=2` is BDF with its order capped at 2 (`RunConfig::bdf_max_order`: the orders
//! 3–5 of diffsol's BDF are not A-stable, `integrators/examples/weakly_damped_acoustics.rs`).
//! The smoothing length is h = Δx = 1/resolution (the scene's h/Δx at any resolution);
//! defaults: 50, 0.5, `0.1,0.03,0.01,0.003`, `rk4,modified_euler,bdf,esdirk34`, no further
//! scene overrides (`-`; e.g. `scheme.volume_constraint=false`), rtol = atol = 1e-5. The
//! current table of scenes/README.md ("SPH low-Mach Taylor–Green", session 13) is `-- 50 0.5
//! 0.1,0.03,0.01,0.003 <methods> - 1e-5`; the earlier 25², t = 0.1 ones were `-- 25 0.1
//! 0.1,0.03,0.01,0.003 rk4,modified_euler,modified_euler_reuse,bdf,esdirk34`. Explicit methods run at CFL 0.5 of
//! the stable step; bdf and esdirk34 adaptively with rtol = atol (1e-4 meets the issue's 2×
//! bound on the kinetic-energy error at 16² but not at 25², where the explicit error at
//! Ma = 0.01 is only 6.5e-5).

use std::path::Path;
use std::time::Instant;

use pmol::exact::taylor_green::TaylorGreenVortex;
use pmol::scene::Scene;
use pmol::scheme::Fields;
use pmol_integrators::{run, Method, RunConfig, StepControl};

const SCENE: &str = include_str!("../scenes/taylor_green_sph.toml");

/// h/Δx of `scenes/taylor_green_sph.toml` (fixed h = 0.02 at resolution 50).
const H_OVER_SPACING: f64 = 1.0;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let resolution: usize = args.get(1).map_or(50, |a| a.parse().expect("resolution"));
    let t_end: f64 = args.get(2).map_or(0.5, |a| a.parse().expect("t_end"));
    let machs: Vec<f64> = args
        .get(3)
        .map_or("0.1,0.03,0.01,0.003", |a| a.as_str())
        .split(',')
        .map(|m| m.parse().expect("Mach number"))
        .collect();
    let methods: Vec<String> = args
        .get(4)
        .map_or("rk4,modified_euler,bdf,esdirk34", |a| a.as_str())
        .split(',')
        .map(str::to_string)
        .collect();
    let extra: Vec<String> = args
        .get(5)
        .filter(|a| a.as_str() != "-")
        .map(|a| a.split(',').map(str::to_string).collect())
        .unwrap_or_default();
    let tolerance: f64 = args.get(6).map_or(1e-5, |a| a.parse().expect("rtol"));
    println!("Taylor-Green SPH, {resolution}^2 particles, t_end = {t_end}, Re = 100");
    println!(
        "{:>6} {:>13} {:>7} {:>8} {:>4} {:>4} {:>4} {:>6} {:>5} {:>6} {:>5} {:>8} {:>7} {:>7} {:>7} {:>9} {:>9} {:>10} {:>11} {:>10} {:>8}",
        "Ma",
        "method",
        "steps",
        "rhs",
        "jac",
        "ajac",
        "etf",
        "newton",
        "order",
        "n_iter",
        "lu",
        "wall_s",
        "rhs_s",
        "jac_s",
        "slv_s",
        "dt_min",
        "dt_max",
        "limiter",
        "KE_rel_err",
        "u_L2_rel",
        "restarts"
    );
    for &ma in &machs {
        let p0 = 1.0 / (ma * ma);
        let mut sets = vec![
            format!("scheme.resolution={resolution}"),
            format!("t_end={t_end}"),
            format!("initial.taylor_green.p0={p0}"),
            format!(
                "scheme.smoothing_length.fixed={}",
                H_OVER_SPACING / resolution as f64
            ),
        ];
        sets.extend(extra.iter().cloned());
        let scene =
            Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), SCENE, &sets).unwrap();
        let nu = scene.physics.viscosity.unwrap_or(0.0);
        let vortex = TaylorGreenVortex::new(1.0, nu, 1.0, p0).unwrap();
        let exact = vortex.mean_kinetic_energy(t_end);
        for name in &methods {
            // `bdf<=k`: BDF with its order capped at k (`RunConfig::bdf_max_order`).
            let (method_name, max_order) = match name.split_once("<=") {
                Some((method, cap)) => (method, Some(cap.parse().expect("order cap"))),
                None => (name.as_str(), None),
            };
            let method = Method::from_name(method_name).expect("method name");
            let control = if method.is_adaptive() {
                StepControl::Adaptive {
                    rtol: tolerance,
                    atol: tolerance,
                    initial_dt: None,
                }
            } else {
                StepControl::Cfl { courant: 0.5 }
            };
            let (mut scheme, mut x) = scene.build().unwrap();
            let mut cfg = RunConfig::new(method, control, 0.0, t_end);
            cfg.max_steps = 2_000_000;
            cfg.bdf_max_order = max_order;
            let start = Instant::now();
            let outcome = run(&mut *scheme, &mut x, &cfg, &mut ());
            let wall = start.elapsed().as_secs_f64();
            match outcome {
                Ok(stats) => {
                    let ke = scheme.totals(&x).energy;
                    let velocity_error =
                        relative_velocity_error(&scheme.fields(&x), &vortex, t_end);
                    let limiter = stats
                        .dt_limited_by
                        .iter()
                        .max_by_key(|(_, &n)| n)
                        .map_or("-", |(k, _)| *k);
                    // The highest order at which most steps ran ("-" for the fixed-step methods).
                    let order = stats
                        .steps_at_order
                        .iter()
                        .enumerate()
                        .max_by_key(|&(_, &n)| n)
                        .map_or("-".to_string(), |(k, _)| k.to_string());
                    println!(
                        "{ma:>6} {name:>13} {:>7} {:>8} {:>4} {:>4} {:>4} {:>6} {order:>5} {:>6} {:>5} {wall:>8.2} {:>7.2} {:>7.2} {:>7.2} {:>9.2e} {:>9.2e} {limiter:>10} {:>11.3e} {velocity_error:>10.3e} {:>8}",
                        stats.steps,
                        stats.rhs_evals,
                        stats.jacobian_assemblies,
                        stats.analytic_jacobians,
                        stats.error_test_failures,
                        stats.newton_failures,
                        stats.newton_iterations,
                        stats.lu_factorisations,
                        stats.rhs_wall_s,
                        stats.jacobian_wall_s,
                        stats.solver_wall_s,
                        stats.dt_min,
                        stats.dt_max,
                        (ke - exact) / exact,
                        stats.order_restarts
                    );
                }
                Err(e) => println!("{ma:>6} {name:>13} failed after {wall:.2} s: {e}"),
            }
        }
    }
}

/// ‖u − u_exact‖₂ / ‖u_exact‖₂ over the particles at time t (the particle-scale noise that the
/// kinetic energy alone cannot show).
fn relative_velocity_error(fields: &Fields, vortex: &TaylorGreenVortex, t: f64) -> f64 {
    let (mut error, mut norm) = (0.0, 0.0);
    for (x, v) in fields.position.chunks(2).zip(fields.velocity.chunks(2)) {
        let exact = vortex.velocity(&[x[0], x[1]], t);
        error += (v[0] - exact[0]).powi(2) + (v[1] - exact[1]).powi(2);
        norm += exact[0] * exact[0] + exact[1] * exact[1];
    }
    (error / norm).sqrt()
}
