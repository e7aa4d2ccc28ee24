//! How much fast (acoustic) motion the weakly compressible Taylor–Green vortex carries (issue 4,
//! the stiff low-Mach case): an error-controlled implicit method can step over the acoustic
//! time h/c0 only where that motion is below its tolerance.
//!
//! Runs `scenes/taylor_green_sph.toml` at the given resolution (h = Δx) and Mach numbers with
//! RK4 at CFL 0.5 (dt = 0.5 h/c0) and splits the state X(t) into a slow part and a fast
//! residual: the slow part at step n is the least-squares quadratic through the 2k + 1 states
//! n − k … n + k (a Savitzky–Golay filter, which keeps any quadratic in time exactly), with the
//! window (2k + 1) dt = `window` acoustic times h/c0. The residual R = X − slow is printed in
//! the weighted RMS norm of diffsol's error test, ‖R‖ = √(mean_i (R_i/(atol + rtol |X_i|))²)
//! with rtol = atol = `tolerance`, for the positions, the velocities and the densities apart,
//! as the mean over the steps of the second half of the run. A norm above 1 is motion the
//! error test of an implicit step spanning the window would have to resolve. The window
//! separates the scales only where it is much shorter than the particle time h/U, i.e. for
//! window/(U/c0) ≪ 1 (Ma = U/c0): with the default 10 acoustic times, for Ma ≪ 0.1.
//!
//! ```text
//! cargo run --release --example taylor_green_acoustic_noise -- [resolution (50)] [t_end (0.1)] [Ma,... (0.03,0.01,0.003)] [window (10)] [tolerance (1e-5)]
//! ```

use std::collections::VecDeque;
use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::sph::build_scheme;
use pmol_integrators::explicit::ExplicitStepper;
use pmol_integrators::rk4::Rk4;
use pmol_integrators::SemiDiscreteSystem;

const SCENE: &str = include_str!("../scenes/taylor_green_sph.toml");

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let resolution: usize = args.get(1).map_or(50, |a| a.parse().expect("resolution"));
    let t_end: f64 = args.get(2).map_or(0.1, |a| a.parse().expect("t_end"));
    let machs: Vec<f64> = args
        .get(3)
        .map_or("0.03,0.01,0.003", |a| a.as_str())
        .split(',')
        .map(|m| m.parse().expect("Mach number"))
        .collect();
    let window: f64 = args.get(4).map_or(10.0, |a| a.parse().expect("window"));
    let tolerance: f64 = args.get(5).map_or(1e-5, |a| a.parse().expect("tolerance"));
    let h = 1.0 / resolution as f64;
    println!(
        "Taylor-Green SPH {resolution}^2, RK4 at dt = 0.5 h/c0 to t = {t_end}, window {window} \
         h/c0, rtol = atol = {tolerance:e}"
    );
    println!(
        "{:>6} {:>7} {:>4} {:>11} {:>11} {:>11} {:>11}",
        "Ma", "steps", "k", "positions", "velocities", "densities", "all"
    );
    for &ma in &machs {
        let sets = vec![
            format!("scheme.resolution={resolution}"),
            format!("scheme.smoothing_length.fixed={h}"),
            format!("initial.taylor_green.p0={}", 1.0 / (ma * ma)),
        ];
        let scene = Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), SCENE, &sets)
            .expect("scene");
        let mut scheme = build_scheme::<2>(&scene).expect("SPH scheme");
        let mut x = scheme.initial_state();
        let c0 = 1.0 / ma;
        let dt = 0.5 * h / c0;
        let k = ((window / 0.5 - 1.0) / 2.0).round().max(2.0) as usize;
        let steps = (t_end / dt).round() as usize;
        let n = x.len();
        let particles = scheme.moving();
        // Positions, velocities (2D) and densities (continuity): the blocks below.
        assert_eq!(n, 5 * particles, "state layout of the Taylor–Green scene");
        let blocks = [
            ("positions", 0..2 * particles),
            ("velocities", 2 * particles..4 * particles),
            ("densities", 4 * particles..n),
            ("all", 0..n),
        ];
        // Savitzky–Golay weights of the centre value of a quadratic fit over m = −k … k.
        let kf = k as f64;
        let denominator = (2.0 * kf - 1.0) * (2.0 * kf + 1.0) * (2.0 * kf + 3.0);
        let weights: Vec<f64> = (-(k as i64)..=k as i64)
            .map(|m| {
                let m = m as f64;
                (3.0 * (3.0 * kf * kf + 3.0 * kf - 1.0) - 15.0 * m * m) / denominator
            })
            .collect();
        let mut history: VecDeque<Vec<f64>> = VecDeque::with_capacity(2 * k + 1);
        let mut sums = [0.0; 4];
        let mut counted = 0usize;
        let mut stepper = Rk4::default();
        let mut t = 0.0;
        history.push_back(x.clone());
        for step in 1..=steps {
            stepper.step(&mut scheme, t, dt, &mut x);
            t += dt;
            if scheme
                .after_step(t, dt, &mut x)
                .expect("a stable run")
                .state_modified
            {
                stepper.restart();
            }
            if history.len() == 2 * k + 1 {
                history.pop_front();
            }
            history.push_back(x.clone());
            if history.len() == 2 * k + 1 && 2 * (step - k) > steps {
                let centre = &history[k];
                for (sum, (_, range)) in sums.iter_mut().zip(&blocks) {
                    let mut squares = 0.0;
                    for i in range.clone() {
                        let slow: f64 = weights.iter().zip(&history).map(|(w, s)| w * s[i]).sum();
                        let scale = tolerance + tolerance * centre[i].abs();
                        squares += ((centre[i] - slow) / scale).powi(2);
                    }
                    *sum += (squares / range.len() as f64).sqrt();
                }
                counted += 1;
            }
        }
        let mean = sums.map(|s| s / counted.max(1) as f64);
        println!(
            "{ma:>6} {steps:>7} {k:>4} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e}",
            mean[0], mean[1], mean[2], mean[3]
        );
    }
}
