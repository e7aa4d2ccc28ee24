//! The stiff low-Mach case of weakly compressible SPH (issue 4): the 2D Taylor–Green vortex at
//! Re = 100 (`scenes/taylor_green_sph.toml`) for several Mach numbers Ma = U/c0 (set through
//! p0 = ρU²/(γ Ma²), γ = 1) and integrators; prints steps, RHS evaluations, wall time, the
//! step limiter and the signed relative kinetic-energy error (KE − KE_exact)/KE_exact at t_end against
//! KE_exact = (ρU²/4) exp(−16π²νt) (`exact::taylor_green`).
//!
//! ```text
//! cargo run --release --example taylor_green_low_mach -- [resolution] [t_end] [Ma,Ma,...] [methods] [key=value,...]
//! ```
//! The smoothing length is h = Δx = 1/resolution (the scene's h/Δx at any resolution);
//! defaults: 50, 0.5, `0.1,0.03,0.01`, `rk4,leapfrog,bdf,esdirk34`, no further scene overrides
//! (e.g. `scheme.density=summation`). Explicit methods run at
//! CFL 0.5 of the stable step; bdf and esdirk34 adaptively with rtol = atol = 1e-4.

use std::path::Path;
use std::time::Instant;

use pmol::exact::taylor_green::TaylorGreenVortex;
use pmol::scene::Scene;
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
        .map_or("0.1,0.03,0.01", |a| a.as_str())
        .split(',')
        .map(|m| m.parse().expect("Mach number"))
        .collect();
    let methods: Vec<String> = args
        .get(4)
        .map_or("rk4,leapfrog,bdf,esdirk34", |a| a.as_str())
        .split(',')
        .map(str::to_string)
        .collect();
    let extra: Vec<String> = args
        .get(5)
        .map(|a| a.split(',').map(str::to_string).collect())
        .unwrap_or_default();
    println!("Taylor-Green SPH, {resolution}^2 particles, t_end = {t_end}, Re = 100");
    println!(
        "{:>6} {:>9} {:>8} {:>9} {:>9} {:>10} {:>12}",
        "Ma", "method", "steps", "rhs", "wall_s", "limiter", "KE_rel_err"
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
        let exact = TaylorGreenVortex::new(1.0, nu, 1.0, p0)
            .unwrap()
            .mean_kinetic_energy(t_end);
        for name in &methods {
            let method = Method::from_name(name).expect("method name");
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
            let mut cfg = RunConfig::new(method, control, 0.0, t_end);
            cfg.max_steps = 2_000_000;
            let start = Instant::now();
            let outcome = run(&mut *scheme, &mut x, &cfg, &mut ());
            let wall = start.elapsed().as_secs_f64();
            match outcome {
                Ok(stats) => {
                    let ke = scheme.totals(&x).energy;
                    let limiter = stats
                        .dt_limited_by
                        .iter()
                        .max_by_key(|(_, &n)| n)
                        .map_or("-", |(k, _)| *k);
                    println!(
                        "{ma:>6} {name:>9} {:>8} {:>9} {wall:>9.2} {limiter:>10} {:>12.3e}",
                        stats.steps,
                        stats.rhs_evals,
                        (ke - exact) / exact
                    );
                }
                Err(e) => println!("{ma:>6} {name:>9} failed after {wall:.2} s: {e}"),
            }
        }
    }
}
