//! What the neighbour list's relative-displacement test (`NeighborList::needs_rebuild`) saves
//! on the SPH Taylor–Green vortex at 100² without shifting (the `leapfrog` case of
//! `benches/sph_taylor_green.rs`): leapfrog from t = 0 for three rounds of `steps` steps,
//! with the test (`relative`) or with Verlet's skin/2 alone (`verlet`); prints the best
//! round's wall time per step, the list builds and Σ|v|² at the end (the two modes give the
//! same bits).
//!
//! On a shared machine the load changes faster than a run lasts, so compare the two modes side
//! by side, one thread each, one per core, and then with the cores swapped:
//!
//! ```text
//! RAYON_NUM_THREADS=1 taskset -c 0 target/release/examples/taylor_green_list_rebuilds 300 verlet &
//! RAYON_NUM_THREADS=1 taskset -c 1 target/release/examples/taylor_green_list_rebuilds 300 relative; wait
//! ```

use std::path::Path;
use std::time::Instant;

use pmol::scene::Scene;
use pmol::scheme::sph::build_scheme;
use pmol_integrators::explicit::ExplicitStepper;
use pmol_integrators::leapfrog::Leapfrog;
use pmol_integrators::SemiDiscreteSystem;

const SCENE: &str = include_str!("../scenes/taylor_green_sph.toml");

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: usize = args.get(1).map_or(300, |a| a.parse().expect("steps"));
    let relative = match args.get(2).map_or("relative", |a| a.as_str()) {
        "relative" => true,
        "verlet" => false,
        other => panic!("mode {other:?}: relative or verlet"),
    };
    let shifting = "particle_shifting = 0.5\n";
    assert!(SCENE.contains(shifting), "the scene's shifting line moved");
    let text = SCENE.replace(shifting, "");
    let sets = [
        "scheme.resolution=100".to_string(),
        "scheme.smoothing_length.fixed=0.01".to_string(),
    ];
    let scene = Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), &text, &sets)
        .expect("scene");
    let mut scheme = build_scheme::<2>(&scene).expect("scheme");
    scheme.set_relative_neighbor_test(relative);
    let mut stepper = Leapfrog::new(scheme.partition().expect("leapfrog partition"));
    let mut x = scheme.initial_state();
    let dt = 0.5 * scheme.stable_step(0.0, &x).expect("stable step").dt;
    let builds = scheme.total_builds();
    let mut t = 0.0;
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let start = Instant::now();
        for _ in 0..steps {
            stepper.step(&mut scheme, t, dt, &mut x);
            if scheme
                .after_step(t + dt, dt, &mut x)
                .expect("step")
                .state_modified
            {
                stepper.restart();
            }
            t += dt;
        }
        best = best.min(start.elapsed().as_secs_f64() / steps as f64);
    }
    let v = scheme.layout().velocities();
    let sum_v2: f64 = x[v..2 * v].iter().map(|c| c * c).sum();
    println!(
        "{}: best {:.3} ms/step over rounds of {steps} steps, {} list builds in {} steps, Σ|v|² = {sum_v2:.15e}",
        if relative { "relative" } else { "verlet" },
        1e3 * best,
        scheme.total_builds() - builds,
        3 * steps,
    );
}
