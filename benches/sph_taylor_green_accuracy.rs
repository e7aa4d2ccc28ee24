//! Accuracy of the configurations `sph_taylor_green` times (issue 4: the throughput target is
//! "at equal or better accuracy"): the 2D Taylor–Green vortex of `scenes/taylor_green_sph.toml`
//! (Re = 100, Ma = 0.1, h = Δx) run to t = 0.5 at CFL 0.5 with
//!
//! - `rk4_shifting`: RK4 with the scene's particle shifting as a transport velocity,
//! - `modified_euler_shifting`, `modified_euler_reuse_shifting`: the same shifting with the
//!   seed's modified Euler (eqs. 2.10–2.11, two right-hand sides per step) and its cheaper
//!   variant that reuses the previous corrector's slope (one per step),
//! - `rk4`, `modified_euler_reuse`: without shifting,
//! - `leapfrog`: leapfrog without shifting (transport-velocity shifting has no leapfrog
//!   partition),
//! - `leapfrog_post_step`: leapfrog with the shift applied to the positions after every step
//!   (`scheme.particle_shifting = { velocity = 0.5, mode = "post_step" }`, `shifting.rs`),
//! - `leapfrog_post_step_5`: the same, shifting every fifth step (`every = 5`),
//!
//! all with the scene's δ-SPH density diffusion and volume constraint (a `_summation` suffix:
//! density by summation instead, without those two), printing steps,
//! right-hand sides, wall and CPU time, particle-steps/s (wall and CPU) and the relative
//! kinetic-energy error (KE − KE_exact)/KE_exact against KE_exact = (ρU²/4) exp(−16π²νt)
//! (`exact::taylor_green`) at t = 0.1, 0.2, …, 0.5 (the last column is the t = 0.5 error that
//! the throughput table quotes).
//!
//! `cargo bench --bench sph_taylor_green_accuracy -- [resolution (50)] [configurations]
//! [cfl (0.5)] [key=value,...]`, the configurations a comma list of the names above (default:
//! all), the last argument scene overrides applied after the resolution and h = Δx (e.g.
//! `scheme.kernel=wendland_c2,scheme.smoothing_length.fixed=0.013` at 100²).

use std::path::Path;
use std::time::Instant;

use pmol::exact::taylor_green::TaylorGreenVortex;
use pmol::scene::Scene;
use pmol_integrators::{run, Method, Recorder, RunConfig, StepControl};

const TAYLOR_GREEN: &str = include_str!("../scenes/taylor_green_sph.toml");
const SCENE_SHIFTING_LINE: &str = "particle_shifting = 0.5\n";
const T_END: f64 = 0.5;
const OUTPUT_TIMES: [f64; 5] = [0.1, 0.2, 0.3, 0.4, 0.5];

/// CPU seconds (user + system, all threads) of this process, as in `sph_taylor_green.rs`.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// The scene lines of density by continuity that summation density replaces.
const CONTINUITY_LINES: &str =
    "density = \"continuity\"\nsmoothing_length = { fixed = 0.02 }\nparticle_shifting = 0.5\ndensity_diffusion = 0.1\nvolume_constraint = true\n";

/// The scene text of a configuration: its method and its `particle_shifting` line; with
/// `summation`, density by summation (without the continuity-only diffusion and volume
/// constraint).
fn configuration(name: &str) -> (Method, &'static str, bool) {
    let (method, line) = match name.strip_suffix("_summation").unwrap_or(name) {
        "rk4_shifting" => (Method::Rk4, SCENE_SHIFTING_LINE),
        "modified_euler_shifting" => (Method::ModifiedEuler, SCENE_SHIFTING_LINE),
        "modified_euler_reuse_shifting" => (Method::ModifiedEulerReuse, SCENE_SHIFTING_LINE),
        "modified_euler_reuse" => (Method::ModifiedEulerReuse, ""),
        "rk4" => (Method::Rk4, ""),
        "leapfrog" => (Method::Leapfrog, ""),
        "leapfrog_post_step" => (
            Method::Leapfrog,
            "particle_shifting = { velocity = 0.5, mode = \"post_step\" }\n",
        ),
        "leapfrog_post_step_5" => (
            Method::Leapfrog,
            "particle_shifting = { velocity = 0.5, mode = \"post_step\", every = 5 }\n",
        ),
        other => panic!("unknown configuration {other}"),
    };
    (method, line, name.ends_with("_summation"))
}

fn main() {
    // `cargo bench` passes `--bench`; the other arguments are ours.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let resolution: usize = args.first().map_or(50, |a| a.parse().expect("resolution"));
    let configurations = args
        .get(1)
        .map_or(
            "rk4_shifting,modified_euler_reuse_shifting,modified_euler_shifting,rk4,\
             modified_euler_reuse,leapfrog,leapfrog_post_step,leapfrog_post_step_5",
            |a| a.as_str(),
        )
        .to_string();
    let courant: f64 = args.get(2).map_or(0.5, |a| a.parse().expect("cfl"));
    let overrides: Vec<String> = args
        .get(3)
        .map(|a| a.split(',').map(str::to_string).collect())
        .unwrap_or_default();
    assert!(TAYLOR_GREEN.contains(SCENE_SHIFTING_LINE));
    assert!(TAYLOR_GREEN.contains(CONTINUITY_LINES));
    println!(
        "Taylor-Green SPH {resolution}^2, t_end = {T_END}, Ma = 0.1, CFL {courant}, {} rayon \
         thread(s)",
        rayon::current_num_threads()
    );
    println!(
        "{:>29} {:>6} {:>6} {:>8} {:>8} {:>11} {:>11}   KE_rel_err at t = 0.1 … 0.5",
        "configuration", "steps", "rhs", "wall_s", "cpu_s", "p-steps/s", "(cpu)"
    );
    for name in configurations.split(',') {
        let (method, shifting_line, summation) = configuration(name);
        let text = if summation {
            TAYLOR_GREEN.replace(
                CONTINUITY_LINES,
                &format!(
                    "density = \"summation\"\nsmoothing_length = {{ fixed = 0.02 }}\n{shifting_line}"
                ),
            )
        } else {
            TAYLOR_GREEN.replace(SCENE_SHIFTING_LINE, shifting_line)
        };
        let sets = vec![
            format!("scheme.resolution={resolution}"),
            format!("scheme.smoothing_length.fixed={}", 1.0 / resolution as f64),
            format!("t_end={T_END}"),
        ]
        .into_iter()
        .chain(overrides.iter().cloned())
        .collect::<Vec<_>>();
        let scene =
            Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), &text, &sets).unwrap();
        assert_eq!(
            scene.scheme_options.particle_shifting.is_some(),
            !shifting_line.is_empty()
        );
        let vortex =
            TaylorGreenVortex::new(1.0, scene.physics.viscosity.unwrap(), 1.0, 100.0).unwrap();
        let (mut scheme, mut x) = scene.build().unwrap();
        let mut cfg = RunConfig::new(method, StepControl::Cfl { courant }, 0.0, T_END);
        cfg.output_times = OUTPUT_TIMES.to_vec();
        let mut recorder = Recorder::default();
        let cpu_start = process_cpu_seconds();
        let start = Instant::now();
        let outcome = run(&mut *scheme, &mut x, &cfg, &mut recorder);
        let wall = start.elapsed().as_secs_f64();
        let cpu = match (cpu_start, process_cpu_seconds()) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        };
        match outcome {
            Ok(stats) => {
                let errors: Vec<String> = recorder
                    .times
                    .iter()
                    .zip(&recorder.states)
                    .map(|(&t, state)| {
                        let exact = vortex.mean_kinetic_energy(t);
                        format!("{:+.3e}", (scheme.totals(state).energy - exact) / exact)
                    })
                    .collect();
                let particle_steps = (resolution * resolution * stats.steps) as f64;
                println!(
                    "{name:>29} {:>6} {:>6} {wall:>8.2} {cpu:>8.2} {:>11.3e} {:>11.3e}   {}",
                    stats.steps,
                    stats.rhs_evals,
                    particle_steps / wall,
                    particle_steps / cpu,
                    errors.join(" ")
                );
            }
            Err(e) => println!("{name:>29} failed after {wall:.2} s: {e}"),
        }
    }
}
