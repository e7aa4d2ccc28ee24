//! Why a variable-order BDF cannot step over weakly damped fast oscillations while an L-stable
//! Runge–Kutta method can: a model of the low-Mach limit (issue 4).
//!
//! `LinearSystem::driven_oscillators`: a slow oscillator (s, c) with s' = c, c' = −s drives
//! `modes` fast ones, q_m'' + 2ζω_m q_m' + ω_m² (q_m − s) = 0 with ω_m = m·ω: the "acoustic"
//! modes follow the slow state (q_m ≈ s) and their own oscillation starts and stays at
//! O(1/ω²). Started on
//! that slow manifold (q_m = s = 0, q_m' = s' = 1), the solution is smooth on the time scale 1
//! for every ω, so an implicit method whose stability region holds the fast eigenvalues
//! −ζω_m ± iω_m√(1 − ζ²) could take steps of the slow scale at any ω. Those eigenvalues lie at
//! the angle arccos ζ from the negative real axis: 89.4° for ζ = 0.01, beyond the A(α) angles of
//! BDF orders 3–5 (86.0°, 73.4°, 51.8°), inside the A-stable BDF1–2, TR-BDF2 and ESDIRK34.
//!
//! ```text
//! cargo run --release -p pmol-integrators --example weakly_damped_acoustics -- [ζ (0.01)] [rtol (1e-6)] [modes (4)]
//! ```

use pmol_integrators::test_problems::LinearSystem;
use pmol_integrators::{run, Method, RunConfig, StepControl};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let zeta: f64 = args.get(1).map_or(0.01, |a| a.parse().expect("ζ"));
    let rtol: f64 = args.get(2).map_or(1e-6, |a| a.parse().expect("rtol"));
    let modes: usize = args.get(3).map_or(4, |a| a.parse().expect("modes"));
    let t_end = 10.0;
    println!(
        "slow oscillator + {modes} fast modes, ζ = {zeta}, rtol = atol = {rtol:e}, t = 0 … {t_end}"
    );
    println!(
        "{:>8} {:>10} {:>7} {:>6} {:>6} {:>14}  steps at order 1..5",
        "ω", "method", "steps", "etf", "newton", "error in s"
    );
    for omega in [1e1, 1e2, 1e3, 1e4] {
        for (name, cap) in [
            ("bdf", None),
            ("bdf", Some(2)),
            ("tr_bdf2", None),
            ("esdirk34", None),
        ] {
            let mut system = LinearSystem::driven_oscillators(omega, zeta, modes);
            let mut x = LinearSystem::driven_oscillators_start(modes);
            let method = Method::from_name(name).expect("method");
            let control = StepControl::Adaptive {
                rtol,
                atol: rtol,
                initial_dt: None,
            };
            let mut cfg = RunConfig::new(method, control, 0.0, t_end);
            cfg.max_steps = 10_000_000;
            cfg.bdf_max_order = cap;
            let name = match cap {
                Some(cap) => format!("{name}≤{cap}"),
                None => name.to_string(),
            };
            match run(&mut system, &mut x, &cfg, &mut ()) {
                Ok(stats) => println!(
                    "{omega:>8.0e} {name:>10} {:>7} {:>6} {:>6} {:>14.3e}  {:?} ({} restarts)",
                    stats.steps,
                    stats.error_test_failures,
                    stats.newton_failures,
                    x[0] - t_end.sin(),
                    stats.steps_at_order,
                    stats.order_restarts
                ),
                Err(e) => println!("{omega:>8.0e} {name:>10} failed: {e}"),
            }
        }
    }
}
