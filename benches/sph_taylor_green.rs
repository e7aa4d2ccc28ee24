//! Throughput of weakly compressible SPH (issue 4): the 2D Taylor–Green vortex
//! (`scenes/taylor_green_sph.toml` at 100², Ma = 0.1, quintic spline with h = Δx, Morris
//! viscosity, density by continuity, δ-SPH diffusion, volume constraint) and a 3D periodic box
//! of 32³ particles with the same physics, on 1 and 2 rayon threads, in these configurations:
//!
//! | case | right-hand sides per step | KE error at t = 0.5 (`sph_taylor_green_accuracy`, CFL 0.5) |
//! | --- | --- | --- |
//! | `rk4` (transport-velocity shifting, the scene) | 4 (+ 4 shift passes) | +9.07e-3 at 100² (2026-12-13); at 50² −1.24e-2 with the session-13 build (2026-12-22, scenes/README.md), −8.5e-3 with the session-6 build (2026-12-13) |
//! | `modified_euler_reuse` (the same shifting) | 1 (+ 1 shift pass) | +9.08e-3 at 100², −9.45e-3 at 50² (session 6, 2026-12-13; −1.13e-2 with the session-13 build) |
//! | `modified_euler_reuse_without_shifting` | 1 | −0.166 at 100², −0.302 at 50² (the particles cluster) |
//! | `leapfrog_post_step` (shifting after every step, `shifting.rs`) | 2 (leapfrog restarts after a shift) + 1 shift and 1 correction pass | +1.11e-2 at 100², −2.55e-2 at 50² |
//! | `leapfrog` (no shifting) | 1 | −0.30 at 50² |
//! | `leapfrog_gather` (the same, every pair formed from both sides; also in 3D) | 1 | the same to round-off |
//! | `leapfrog_verlet_skin` (the same, the list rebuilt at Verlet's skin/2: no relative-displacement test, `NeighborList::needs_rebuild`) | 1 | the same bits |
//! | `leapfrog_skin_0_15` (the same with `scheme.neighbor_skin = 0.15` instead of 0.25: fewer entries, more builds) | 1 | the same bits |
//!
//! Without shifting the rates pass forms each pair once (`src/scheme/sph/symmetric.rs`); the
//! `leapfrog_gather` case turns that off (`SphScheme::set_symmetric_pairs`), so the ratio of
//! the two leapfrog lines is its speed-up, measured in one run. Measured in session 10 (two
//! runs, the box otherwise idle but for one paused process), 2 threads: leapfrog 3.91–3.96
//! ms/step wall (2.56e6–2.53e6 particle-steps/s, 8.5–8.4× PySPH's 3e5), gather 5.12–5.22 ms
//! (1.95e6–1.92e6); one thread 7.04–7.12 against 9.01–9.30 ms. 3D box, one thread: 116–121
//! against 143 ms per step; 2 threads: 69.4–73.8 against 73.0–73.5 ms. The shifted cases keep
//! the gather pass (their terms are not pair-symmetric): modified_euler_reuse with shifting
//! 8.30 ms/step on 2 threads (1.20e6, 4.0×), RK4 30.3 ms (one run). (Session 9, before the
//! parallel scatter of the list build: leapfrog 4.04–4.14 ms, 8.3–8.1×; session 8, before the
//! fused sweep of `symmetric.rs` and the half-scan build: 4.70–4.81 ms, 7.1–6.9×.) The
//! neighbour list alone (`neighbor_build`, below): 6.8 ms per build on one thread, 3.8–4.0 ms
//! on two, rebuilt every ~8 leapfrog steps.
//!
//! Session 11 added the relative-displacement test of the list (`NeighborList::needs_rebuild`):
//! the leapfrog case now builds its list once in its 40 timed steps, `leapfrog_verlet_skin` 5
//! times, with the same bits. The box was then too loaded for absolute figures (its second
//! core mostly taken by the host: `neighbor_build` 4.2 ms on 2 threads against 4.4 ms on one;
//! leapfrog 4.71 ms/step on 2 threads, 8.50 on one, and `leapfrog_verlet_skin` 5.65 and 6.07
//! in the same run, i.e. noise larger than the effect). Measured instead with both modes
//! side by side, one thread each, pinned one per core so that both see the same load
//! (`examples/taylor_green_list_rebuilds.rs`, 900 leapfrog steps from t = 0, 44 list builds
//! against 95, the same Σ|v|²): step time relative/Verlet 0.89–0.99 over six pairs (cores
//! swapped in every other), median 0.92.
//!
//! Session 12 ran the per-step checks around the right-hand side in parallel chunks
//! (`src/parallel.rs`: the list's rebuild tests, the stable step, `after_step`'s state checks,
//! the volume constraint's rescaling), which had kept the second core waiting: on 2 threads
//! the main thread alone took 10.9 % of a whole run's samples, 4.2 % after (`perf record` of
//! `sph_taylor_green_accuracy -- 100 leapfrog`). Whole runs, old and new build alternated: new/old
//! 0.82–0.98, median 0.94 over eight pairs. It also added `scheme.neighbor_skin` and the
//! `leapfrog_skin_0_15` case (360 000 instead of 440 000 entries). The quietest run of this
//! bench then (`cargo bench --bench sph_taylor_green -- zz_none`, the printed timings without
//! criterion's): leapfrog 2.58 ms/step on 2 threads (3.87e6 particle-steps/s, 12.9× PySPH),
//! 4.92 on one (2-thread/1-thread 1.90); skin 0.15: 2.48 and 4.48 ms (13.4×, 7.4×).
//!
//! These 40 steps start from the lattice, and a whole run steps more slowly (one thread:
//! 5.2–5.4 ms/step over t < 0.15, 6.1–6.6 over 0.25–0.4; `examples/taylor_green_step_windows.rs`
//! prints a run in windows of 40 steps). Session 14 counted why with callgrind's branch and
//! cache simulation of two such windows, the first 40 steps and the 40 around t = 0.38
//! (instruction and miss counts do not depend on the load; the commands are in the
//! example's header). Without shifting the particles cluster: the interacting pairs grow
//! from 273 500 to 290 000 (+6 %; back to 279 000 at t = 0.5, which is why the ends of a run
//! looked alike), the instructions per step by 8 %, the branch misses by 30 % (77 000 →
//! 100 000 per step: loop exits and skin fills whose lengths vary from row to row once the
//! rows stop looking alike) and the L1 misses by 12 % (the session-13 build; with the changes
//! below +7 % instructions and +42 % branch misses, from fewer: 47 000 → 66 000 per step).
//! And the list's upkeep, which the first 40 steps hardly need (one build, no relative
//! test), takes about a tenth of a whole run: of its `perf record` samples on one thread,
//! with this session's changes, 78 % are the rates pass, 3.5 % the rebuild tests (5.8 %
//! before the half stencil of `NeighborList::largest_mean_difference`), about 7 % the 49
//! builds, 11 % the rest
//! (volume constraint, after-step checks, leapfrog, rayon).
//!
//! Session 14 also compiled the symmetric pair loop once per combination of its optional
//! terms (`symmetric::upper_terms_of`), zeroed each row's slots in one fill and kept the
//! kernel loop (`PairChunk::gradients`) out of line, with the same bits: per step 10.4 %
//! fewer instructions and 39 % fewer branch misses in the first window, 11.0 % and 34 % in
//! the late one. The figure to hold against PySPH's, which is a whole run, is that of
//! `sph_taylor_green_accuracy -- 100 leapfrog` (1000 steps to t = 0.5, CFL control, list
//! builds and checks included; KE error −0.166 against PySPH's −0.872). On 2 threads, twenty
//! runs of each build alternated in one session: this one 2.98–3.82 s, median 3.16 s
//! (3.17e6 particle-steps/s, 10.6× PySPH), the session-13 build 3.13–4.15 s, median 3.32 s
//! (10.0×); new/old 0.80–1.11, median 0.96. In a busier spell later that day this build took
//! 3.22–3.86 s (median 3.46 s, 9.6×) over eight runs, alternated with eight runs with
//! `scheme.neighbor_skin=0.15` (its last argument): 0.82–1.10 of the default skin's time,
//! median 0.94. The 40 steps of this bench in the same session: leapfrog 2.67 ms/step on 2
//! threads (12.5×), 4.77 on one; skin 0.15 2.22 and 3.97 ms (15.0×); the 3D box 90.8 ms on
//! one thread, 56.3 on two (gather 105.7 and 63.0). (Session 12, in a busier spell, had
//! measured the session-12 build at 3.19–4.10 s, median about 3.5 s, 9.5×; with
//! `scheme.neighbor_skin=0.15` 0.87–0.98 of the default skin's time in five alternated pairs,
//! median 0.94.)
//!
//! (Leapfrog numbers with the leapfrog whose closing kick reads the predicted kicked
//! components, integrators/src/leapfrog.rs on main; the earlier one, which kicked the
//! continuity density with the velocity, went unstable without shifting.)
//! The unshifted leapfrog case measures the pair loop alone. PySPH's own KE error on this
//! case is −0.872 at t = 0.5 (measured on this machine; the flow breaks down after t ≈ 0.1).
//!
//! Each case prints, from one timed run of several steps of the stepper alone (no stable-step
//! estimate, no output): particle-steps/s = particles × steps / s, and pair interactions/s =
//! (interacting pairs, r < support·h, both directions) × right-hand sides / s, with the
//! neighbour-list entries (skin included), the list builds and the CPU time per step (on a
//! shared machine the wall time depends on the other load) for reference, and the ratios
//! 2-thread/1-thread and pmol/PySPH (3e5 particle-steps/s, issue 4), and the time the case
//! would take to t = 0.5 at this dt against PySPH's 2200 steps at 3e5 particle-steps/s
//! (73 s): PySPH's step is 0.25 h/(c₀ + U), pmol's 0.5 h/c₀, so PySPH takes 2.2× the steps.
//! Criterion then times one step of the 2D cases (a 3D step is too long for its ten samples).
//!
//! `cargo bench --bench sph_taylor_green`

use std::path::Path;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use pmol::neighbors::NeighborList;
use pmol::scene::Scene;
use pmol::scheme::sph::build_scheme;
use pmol_integrators::explicit::ExplicitStepper;
use pmol_integrators::leapfrog::Leapfrog;
use pmol_integrators::modified_euler_reuse::ModifiedEulerReuse;
use pmol_integrators::rk4::Rk4;
use pmol_integrators::SemiDiscreteSystem;

const TAYLOR_GREEN: &str = include_str!("../scenes/taylor_green_sph.toml");

/// A periodic unit cube at rest, Tait γ = 7 with c0 = √(γ p/ρ) = 10 ([initial.uniform] needs
/// γ > 1), otherwise with the Taylor–Green scene's physics without shifting (so that
/// leapfrog applies): the pair work of a 3D weakly compressible run (the per-pair cost does not
/// depend on the velocity field).
const BOX_3D: &str = r#"
name = "sph_bench_box_3d"
dimension = 3
t_end = 1.0
[domain]
lo = [0.0, 0.0, 0.0]
hi = [1.0, 1.0, 1.0]
boundary = "periodic"
[initial.uniform]
rho = 1.0
u = [0.0, 0.0, 0.0]
p = 14.285714285714286
gamma = 7.0
[physics]
eos = "tait"
viscosity = { nu = 0.01 }
[scheme]
kind = "sph"
resolution = 32
kernel = "quintic_spline"
density = "continuity"
smoothing_length = { fixed = 0.03125 }
[integrator]
method = "rk4"
cfl = 0.5
"#;

/// CPU seconds (user + system, all threads) of this process so far, from /proc/self/stat in
/// clock ticks of 1/100 s (the Linux USER_HZ); `None` where it cannot be read. On a shared
/// machine the wall time of a run depends on the other load, its CPU time much less.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// PySPH 1.0b2's WCSPH scheme on the 2D Taylor–Green 100² case (issue 4), particle-steps/s.
const PYSPH_PARTICLE_STEPS_PER_SECOND: f64 = 3e5;

/// PySPH's steps to t = 0.5 on that case (issue 4).
const PYSPH_STEPS: f64 = 2200.0;

/// The Taylor–Green end time of the PySPH comparison.
const T_END: f64 = 0.5;

/// One timed run of `timed_steps` steps per thread count (1, 2), printed with the ratios, then
/// (if `criterion_samples`) criterion's timing of one step.
#[allow(clippy::too_many_arguments)]
fn bench_case<const D: usize, S: ExplicitStepper + Send>(
    c: &mut Criterion,
    name: &str,
    scene: &Scene,
    mut stepper: S,
    rhs_per_step: usize,
    timed_steps: usize,
    criterion_samples: bool,
    symmetric_pairs: bool,
    relative_neighbor_test: bool,
) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(3));
    group.warm_up_time(std::time::Duration::from_millis(500));
    let mut particle_steps_per_second = [0.0; 2];
    for (slot, threads) in [1, 2].into_iter().enumerate() {
        let mut scheme = build_scheme::<D>(scene).unwrap();
        scheme.set_symmetric_pairs(symmetric_pairs);
        scheme.set_relative_neighbor_test(relative_neighbor_test);
        let particles = scheme.moving();
        group.throughput(Throughput::Elements(particles as u64));
        let mut x = scheme.initial_state();
        let dt = 0.5 * scheme.stable_step(0.0, &x).unwrap().dt;
        let steps_to_t_end = (T_END / dt).ceil();
        stepper.restart();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            // Warm-up (neighbour list, buffers), then one timed run of several steps.
            stepper.step(&mut scheme, 0.0, dt, &mut x);
            let mut t = dt;
            let pairs = scheme.interacting_pairs(&x) as f64;
            let entries = scheme.neighbor_list().neighbors().len();
            let builds = scheme.total_builds();
            let cpu_start = process_cpu_seconds();
            let start = Instant::now();
            for _ in 0..timed_steps {
                stepper.step(&mut scheme, t, dt, &mut x);
                if scheme
                    .after_step(t + dt, dt, &mut x)
                    .unwrap()
                    .state_modified
                {
                    stepper.restart();
                }
                t += dt;
            }
            let per_step = start.elapsed().as_secs_f64() / timed_steps as f64;
            let cpu_per_step = match (cpu_start, process_cpu_seconds()) {
                (Some(a), Some(b)) => (b - a) / timed_steps as f64,
                _ => f64::NAN,
            };
            particle_steps_per_second[slot] = particles as f64 / per_step;
            let pysph_seconds = particles as f64 * PYSPH_STEPS / PYSPH_PARTICLE_STEPS_PER_SECOND;
            println!(
                "{name}, {threads} thread(s): {:.3e} particle-steps/s, {:.3e} pair \
                 interactions/s ({particles} particles, {pairs} interacting pairs, {entries} \
                 list entries, {} list builds in {timed_steps} steps, {:.3} ms/step wall, \
                 {:.3} ms/step CPU; to t = {T_END}: {steps_to_t_end} steps, {:.1} s against \
                 PySPH's {pysph_seconds:.0} s)",
                particles as f64 / per_step,
                rhs_per_step as f64 * pairs / per_step,
                scheme.total_builds() - builds,
                1e3 * per_step,
                1e3 * cpu_per_step,
                steps_to_t_end * per_step,
            );
        });
        if criterion_samples {
            let mut t = 0.0;
            group.bench_function(BenchmarkId::new("threads", threads), |b| {
                b.iter(|| {
                    pool.install(|| {
                        stepper.step(&mut scheme, t, dt, &mut x);
                        if scheme
                            .after_step(t + dt, dt, &mut x)
                            .unwrap()
                            .state_modified
                        {
                            stepper.restart();
                        }
                        t += dt;
                    })
                })
            });
        }
    }
    println!(
        "{name}: 2-thread/1-thread = {:.2}, pmol/PySPH (3e5 particle-steps/s) = {:.2} (1 \
         thread), {:.2} (2 threads)",
        particle_steps_per_second[1] / particle_steps_per_second[0],
        particle_steps_per_second[0] / PYSPH_PARTICLE_STEPS_PER_SECOND,
        particle_steps_per_second[1] / PYSPH_PARTICLE_STEPS_PER_SECOND,
    );
    group.finish();
}

/// The scene's shifting line (transport-velocity shifting with U = 0.5).
const SCENE_SHIFTING_LINE: &str = "particle_shifting = 0.5\n";

/// The Taylor–Green scene at `resolution`² with `shifting_line` in place of the scene's
/// `particle_shifting` line, and the overrides `extra`.
fn taylor_green_scene(resolution: usize, shifting_line: &str, extra: &[&str]) -> Scene {
    assert!(TAYLOR_GREEN.contains(SCENE_SHIFTING_LINE));
    let text = TAYLOR_GREEN.replace(SCENE_SHIFTING_LINE, shifting_line);
    let mut sets = vec![
        format!("scheme.resolution={resolution}"),
        format!("scheme.smoothing_length.fixed={}", 1.0 / resolution as f64),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), &text, &sets).unwrap()
}

/// Leapfrog for the scheme of `scene` (a configuration without transport-velocity shifting).
fn leapfrog_for<const D: usize>(scene: &Scene) -> Leapfrog {
    let scheme = build_scheme::<D>(scene).unwrap();
    Leapfrog::new(scheme.partition().unwrap())
}

const POST_STEP: &str = "particle_shifting = { velocity = 0.5, mode = \"post_step\" }\n";

fn taylor_green_2d(c: &mut Criterion) {
    let scene = taylor_green_scene(100, SCENE_SHIFTING_LINE, &[]);
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_rk4",
        &scene,
        Rk4::default(),
        4,
        10,
        true,
        true,
        true,
    );
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_modified_euler_reuse",
        &scene,
        ModifiedEulerReuse::default(),
        1,
        40,
        true,
        true,
        true,
    );
    let scene = taylor_green_scene(100, POST_STEP, &[]);
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_leapfrog_post_step",
        &scene,
        leapfrog_for::<2>(&scene),
        2,
        40,
        true,
        true,
        true,
    );
    let scene = taylor_green_scene(100, "", &[]);
    assert!(scene.scheme_options.particle_shifting.is_none());
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_modified_euler_reuse_without_shifting",
        &scene,
        ModifiedEulerReuse::default(),
        1,
        40,
        true,
        true,
        true,
    );
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_leapfrog",
        &scene,
        leapfrog_for::<2>(&scene),
        1,
        40,
        true,
        true,
        true,
    );
    // The same with a thinner skin (`scheme.neighbor_skin`, 0.15 of the interaction radius
    // instead of 0.25): fewer list entries to scan, more builds.
    let thin_skin = taylor_green_scene(100, "", &["scheme.neighbor_skin=0.15"]);
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_leapfrog_skin_0_15",
        &thin_skin,
        leapfrog_for::<2>(&thin_skin),
        1,
        40,
        true,
        true,
        true,
    );
    // The same with the list rebuilt at Verlet's skin/2 (no relative-displacement test): the
    // ratio of the two lines is what the test saves.
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_leapfrog_verlet_skin",
        &scene,
        leapfrog_for::<2>(&scene),
        1,
        40,
        false,
        true,
        false,
    );
    // The same with every pair formed from both sides (the gather pass): the speed-up of the
    // symmetric pass is the ratio of the two leapfrog lines.
    bench_case::<2, _>(
        c,
        "sph_2d_taylor_green_100x100_leapfrog_gather",
        &scene,
        leapfrog_for::<2>(&scene),
        1,
        40,
        true,
        false,
        true,
    );
}

fn box_3d(c: &mut Criterion) {
    let scene = Scene::from_str_with(Path::new("sph_bench_box_3d.toml"), BOX_3D, &[]).unwrap();
    // One timed run each: a 3D step takes too long for criterion's ten samples per case.
    bench_case::<3, _>(
        c,
        "sph_3d_box_32x32x32_leapfrog",
        &scene,
        leapfrog_for::<3>(&scene),
        1,
        6,
        false,
        true,
        true,
    );
    bench_case::<3, _>(
        c,
        "sph_3d_box_32x32x32_leapfrog_gather",
        &scene,
        leapfrog_for::<3>(&scene),
        1,
        6,
        false,
        false,
        true,
    );
    let text = BOX_3D.replace(
        "[integrator]",
        &format!("{SCENE_SHIFTING_LINE}[integrator]"),
    );
    let shifted = Scene::from_str_with(Path::new("sph_bench_box_3d.toml"), &text, &[]).unwrap();
    assert!(shifted.scheme_options.particle_shifting.is_some());
    bench_case::<3, _>(
        c,
        "sph_3d_box_32x32x32_modified_euler_reuse_shifting",
        &shifted,
        ModifiedEulerReuse::default(),
        1,
        4,
        false,
        true,
        true,
    );
    bench_case::<3, _>(
        c,
        "sph_3d_box_32x32x32_rk4",
        &scene,
        Rk4::default(),
        4,
        2,
        false,
        true,
        true,
    );
}

/// One build of the neighbour list (`NeighborList::update`, cells, the half scan, the
/// transposition and the mirrors) for the Taylor–Green 100² lattice with the scheme's cut-off
/// and skin, on 1 and 2 threads: the least of five batches of five builds is printed, then
/// criterion times one build. The list is rebuilt every ~8 leapfrog steps on this case.
fn neighbor_build(c: &mut Criterion) {
    let scene = taylor_green_scene(100, "", &[]);
    let scheme = build_scheme::<2>(&scene).unwrap();
    let x = scheme.initial_state();
    let (positions, _) = x[..scheme.moving() * 2].as_chunks::<2>();
    let template = scheme.neighbor_list();
    let mut group = c.benchmark_group("sph_2d_taylor_green_100x100_neighbor_build");
    group.sample_size(20);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut list =
            NeighborList::new(*template.domain(), template.cutoff(), template.skin()).unwrap();
        pool.install(|| list.update(positions).unwrap());
        let best = (0..5)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..5 {
                    pool.install(|| list.update(positions).unwrap());
                }
                start.elapsed().as_secs_f64() / 5.0
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "sph_2d_taylor_green_100x100_neighbor_build, {threads} thread(s): {:.3} ms per build \
             ({} particles, {} entries)",
            1e3 * best,
            positions.len(),
            list.neighbors().len()
        );
        group.bench_with_input(BenchmarkId::new("threads", threads), &threads, |b, _| {
            b.iter(|| pool.install(|| list.update(positions).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, neighbor_build, taylor_green_2d, box_3d);
criterion_main!(benches);
