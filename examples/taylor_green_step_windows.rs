//! Why a whole SPH run steps more slowly than its first steps: the Taylor–Green vortex at 100²
//! without shifting (the `leapfrog` case of `benches/sph_taylor_green.rs`), leapfrog at the
//! bench's fixed dt = ½ of the stable step, `warm` steps from t = 0 and then `windows` windows
//! of `steps` steps each; per window the wall time per step, the interacting pairs
//! (r < 3h, both directions), the list entries and builds, and a hash of the state's bits.
//!
//! The wall time of a window is noisy on a shared machine; the instructions and branch misses
//! of one window are not. Run under callgrind with its branch and cache simulation and count
//! only the window (`measured_window` below):
//!
//! ```text
//! cargo build --release --example taylor_green_step_windows
//! RAYON_NUM_THREADS=1 valgrind --tool=callgrind --branch-sim=yes --cache-sim=yes \
//!     --collect-atstart=no '--toggle-collect=*measured_window*' \
//!     target/release/examples/taylor_green_step_windows 1 40 1     # the first 40 steps
//! # the same with 740 40 1: the 40 steps around t = 0.38 (about 13 minutes under callgrind)
//! ```
//!
//! `RAYON_NUM_THREADS=1 target/release/examples/taylor_green_step_windows 0 40 25` prints the
//! whole run to t = 0.5 in 25 windows.

use std::path::Path;
use std::time::Instant;

use pmol::scene::Scene;
use pmol::scheme::sph::{build_scheme, SphScheme};
use pmol_integrators::explicit::ExplicitStepper;
use pmol_integrators::leapfrog::Leapfrog;
use pmol_integrators::SemiDiscreteSystem;

const SCENE: &str = include_str!("../scenes/taylor_green_sph.toml");

/// `steps` leapfrog steps from t with the scheme's after-step checks, as the bench takes them.
fn advance(
    stepper: &mut Leapfrog,
    scheme: &mut SphScheme<2>,
    t: &mut f64,
    dt: f64,
    x: &mut [f64],
    steps: usize,
) {
    for _ in 0..steps {
        stepper.step(scheme, *t, dt, x);
        match scheme.after_step(*t + dt, dt, x) {
            Ok(outcome) if outcome.state_modified => stepper.restart(),
            Ok(_) => {}
            Err(e) => {
                eprintln!("step at t = {t}: {e}");
                std::process::exit(1);
            }
        }
        *t += dt;
    }
}

/// Runs `window` under a name of its own, for callgrind's `--toggle-collect`.
#[inline(never)]
fn measured_window(window: impl FnOnce()) {
    window()
}

fn argument(args: &[String], index: usize, name: &str, default: usize) -> usize {
    match args.get(index) {
        None => default,
        Some(a) => a.parse().unwrap_or_else(|_| {
            eprintln!("{name} must be a whole number, not {a:?} (arguments: warm steps windows)");
            std::process::exit(2);
        }),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let warm = argument(&args, 1, "warm", 0);
    let steps = argument(&args, 2, "steps", 40).max(1);
    let windows = argument(&args, 3, "windows", 25);
    let shifting = "particle_shifting = 0.5\n";
    assert!(SCENE.contains(shifting), "the scene's shifting line moved");
    let sets = [
        "scheme.resolution=100".to_string(),
        "scheme.smoothing_length.fixed=0.01".to_string(),
    ];
    let scene = Scene::from_str_with(
        Path::new("scenes/taylor_green_sph.toml"),
        &SCENE.replace(shifting, ""),
        &sets,
    )
    .expect("the Taylor–Green scene without shifting");
    let mut scheme = build_scheme::<2>(&scene).expect("an SPH scheme");
    let mut stepper = Leapfrog::new(scheme.partition().expect("a leapfrog partition"));
    let mut x = scheme.initial_state();
    let dt = 0.5 * scheme.stable_step(0.0, &x).expect("a stable step").dt;
    let mut t = 0.0;
    // At least one step, so that the list and the buffers exist before the first window.
    advance(&mut stepper, &mut scheme, &mut t, dt, &mut x, warm.max(1));
    for _ in 0..windows {
        let builds = scheme.total_builds();
        let start = Instant::now();
        measured_window(|| advance(&mut stepper, &mut scheme, &mut t, dt, &mut x, steps));
        let per_step = start.elapsed().as_secs_f64() / steps as f64;
        let hash = x.iter().fold(0u64, |h, v| h.rotate_left(5) ^ v.to_bits());
        println!(
            "t = {t:.3}: {:.3} ms/step, {} interacting pairs, {} entries, {} builds, state {hash:016x}",
            1e3 * per_step,
            scheme.interacting_pairs(&x),
            scheme.neighbor_list().neighbors().len(),
            scheme.total_builds() - builds,
        );
    }
}
