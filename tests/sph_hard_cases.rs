//! Hard cases of the SPH scheme, run from the shipped scenes at reduced resolution: Toro's
//! tests 1–5 (Toro 2009, Table 6.2), Noh's implosion in 1D and 2D (`exact::noh`), the
//! Sedov–Taylor blast in 2D and 3D (`exact::sedov`).
//!
//! Each run must stay physical (finite state, ρ > 0, u ≥ 0: `after_step` stops the run
//! otherwise) and keep its energy budget: with transmissive ends the moving particles gain the
//! work of the buffers, (p_L u_L − p_R u_R) t, while no wave has reached an end; Noh's cold
//! inflow does no work; the Sedov blasts run on the open full square/cube (transmissive edges
//! without buffer particles: the ambient gas is cold and the blast does not reach them by
//! t_end; with walls on a quadrant's symmetry axes a particle crossed a wall at t ≈ 0.17
//! before the wall reflection, scenes/README.md), so their energy is conserved. The measured
//! errors against the exact solutions are pinned as regressions (tolerances stated at each pin;
//! they are tight so that any change of the scheme shows, not physical accuracy bounds).
//!
//! Toro test 3 and its moving variant, test 5, and the Sedov blasts run at full strength with the
//! seed's one-sided energy equation (2.8); with the symmetric form they stop at the first step
//! with an error naming the particle whose u < 0 (tested for test 3).

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::Fields;
use pmol_integrators::{run, RunConfig, RunStatistics};

struct Outcome {
    scene: Scene,
    fields: Fields,
    energy0: f64,
    energy1: f64,
    stats: RunStatistics,
}

fn run_scene(file: &str, sets: &[&str]) -> Result<Outcome, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scene = Scene::load(Path::new(file), &sets).unwrap();
    let (mut scheme, mut x) = scene.build().unwrap();
    let energy0 = scheme.totals(&x).energy;
    let mut cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
    cfg.output_times.clear();
    cfg.max_steps = 200_000;
    let start = std::time::Instant::now();
    let stats = run(scheme.as_mut(), &mut x, &cfg, &mut ()).map_err(|e| e.to_string())?;
    let energy1 = scheme.totals(&x).energy;
    let fields = scheme.fields(&x);
    eprintln!(
        "{file} {sets:?}: {} particles, {} steps, limited by {:?}, {:.2} s",
        fields.len(),
        stats.steps,
        stats.dt_limited_by,
        start.elapsed().as_secs_f64()
    );
    Ok(Outcome {
        scene,
        fields,
        energy0,
        energy1,
        stats,
    })
}

fn assert_physical(o: &Outcome) {
    for i in 0..o.fields.len() {
        assert!(
            o.fields.rho[i].is_finite() && o.fields.rho[i] > 0.0,
            "ρ = {}",
            o.fields.rho[i]
        );
        assert!(o.fields.p[i].is_finite() && o.fields.p[i] >= 0.0);
        assert!(o.fields.velocity.iter().all(|v| v.is_finite()));
    }
    assert!(o.energy1.is_finite());
}

fn assert_pinned(name: &str, value: f64, pin: f64, relative: f64) {
    assert!(
        (value - pin).abs() <= relative * pin.abs(),
        "{name} = {value:.6e}, pinned {pin:.6e} (±{relative:e} relative)"
    );
}

/// Σ volume |ρ − ρ_exact| over the particles in [0, 1] (the Toro interval).
fn toro_l1(o: &Outcome) -> f64 {
    let solution = o.scene.initial.exact_riemann().unwrap().unwrap();
    let mut l1 = 0.0;
    for i in 0..o.fields.len() {
        let x = o.fields.position[i];
        if (0.0..=1.0).contains(&x) {
            let exact = o
                .scene
                .initial
                .exact_density_1d(&solution, x, o.scene.t_end)
                .unwrap();
            l1 += o.fields.volume[i] * (o.fields.rho[i] - exact).abs();
        }
    }
    l1
}

/// (ΔE − (p_L u_L − p_R u_R) t) / E(0): the energy the moving particles gained beyond the work
/// of the constant end states.
fn toro_energy_defect(o: &Outcome, left: (f64, f64), right: (f64, f64)) -> f64 {
    let work = (left.0 * left.1 - right.0 * right.1) * o.scene.t_end;
    (o.energy1 - o.energy0 - work) / o.energy0
}

/// Runs Toro test `n` at `resolution` per unit length; checks it stays physical and returns
/// (L1, energy defect).
fn toro(n: usize, resolution: usize, left: (f64, f64), right: (f64, f64)) -> (f64, f64) {
    let file = format!("scenes/toro_test{n}_sph.toml");
    let set = format!("scheme.resolution={resolution}");
    let o = run_scene(&file, &[set.as_str()]).unwrap();
    assert_physical(&o);
    let l1 = toro_l1(&o);
    let defect = toro_energy_defect(&o, left, right);
    eprintln!("Toro test {n} at {resolution}: L1(ρ) = {l1:.6e}, energy defect {defect:.3e}");
    (l1, defect)
}

#[test]
fn toro_test1_sonic_rarefaction() {
    let (l1, defect) = toro(1, 200, (1.0, 0.75), (0.1, 0.0));
    assert!(defect.abs() < ENERGY_DEFECT, "energy defect {defect:e}");
    assert_pinned("Toro 1 L1", l1, TORO_L1[0], 1e-4);
}

#[test]
fn toro_test2_near_vacuum() {
    let (l1, defect) = toro(2, 200, (0.4, -2.0), (0.4, 2.0));
    assert!(defect.abs() < ENERGY_DEFECT, "energy defect {defect:e}");
    assert_pinned("Toro 2 L1", l1, TORO_L1[1], 1e-4);
}

#[test]
fn toro_test3_strong_shock() {
    let (l1, defect) = toro(3, 200, (1000.0, 0.0), (0.01, 0.0));
    assert!(defect.abs() < ENERGY_DEFECT, "energy defect {defect:e}");
    assert_pinned("Toro 3 L1", l1, TORO_L1[2], 1e-4);
}

#[test]
fn toro_test4_colliding_shocks() {
    let (l1, defect) = toro(4, 100, (460.894, 19.5975), (46.0950, -6.19633));
    assert!(defect.abs() < ENERGY_DEFECT, "energy defect {defect:e}");
    assert_pinned("Toro 4 L1", l1, TORO_L1[3], 1e-4);
}

#[test]
fn toro_test5_moving_strong_shock() {
    let (l1, defect) = toro(5, 200, (1000.0, -19.59745), (0.01, -19.59745));
    assert!(defect.abs() < ENERGY_DEFECT, "energy defect {defect:e}");
    assert_pinned("Toro 5 L1", l1, TORO_L1[4], 1e-4);
}

/// Toro test 3 with the symmetric energy equation: the first low-pressure particle next to the
/// 10⁵ pressure jump is cooled below u = 0 in the first step, and the run stops with an error
/// that names the particle, the quantity and the remedy.
#[test]
fn toro_test3_with_the_symmetric_energy_form_stops_with_a_named_error() {
    let Err(message) = run_scene(
        "scenes/toro_test3_sph.toml",
        &["scheme.resolution=200", "scheme.energy=\"symmetric\""],
    ) else {
        panic!("the symmetric form ran Toro test 3 through");
    };
    eprintln!("{message}");
    assert!(message.contains("SPH particle 100"), "{message}");
    assert!(message.contains("specific internal energy"), "{message}");
    assert!(message.contains("one_sided"), "{message}");
}

/// Bound on the Toro energy defect. It is not round-off: a buffer particle is frozen, so of the
/// energy a fluid–buffer pair exchanges only the fluid particle's half is booked (measured
/// 1.96e-3, −1.64e-3, −1.8e-5, 2.93e-3, −2.14e-3 for tests 1–5).
const ENERGY_DEFECT: f64 = 4e-3;

/// Measured L1(ρ) on [0, 1] of Toro tests 1–5 at 200 particles per unit length in the left
/// state (test 4: 100).
const TORO_L1: [f64; 5] = [
    1.344730e-2,
    8.297884e-3,
    4.460124e-2,
    4.167302e-1,
    4.463519e-2,
];

/// Radial profile: mean ρ over particles in bins of width `dr` out to `r_max`.
fn radial_profile<const D: usize>(f: &Fields, dr: f64, r_max: f64) -> Vec<(f64, f64)> {
    let bins = (r_max / dr).ceil() as usize;
    let mut sum = vec![0.0; bins];
    let mut count = vec![0usize; bins];
    for (x, rho) in f.position.chunks_exact(D).zip(&f.rho) {
        let r = x.iter().map(|c| c * c).sum::<f64>().sqrt();
        let b = (r / dr) as usize;
        if b < bins {
            sum[b] += rho;
            count[b] += 1;
        }
    }
    (0..bins)
        .filter(|&b| count[b] > 0)
        .map(|b| ((b as f64 + 0.5) * dr, sum[b] / count[b] as f64))
        .collect()
}

/// The outermost radius where the binned density exceeds `level`.
fn front_radius(profile: &[(f64, f64)], level: f64) -> f64 {
    profile
        .iter()
        .rev()
        .find(|(_, rho)| *rho > level)
        .map_or(0.0, |(r, _)| *r)
}

/// Mean of the binned density over r ∈ (a, b).
fn plateau(profile: &[(f64, f64)], a: f64, b: f64) -> f64 {
    let inside: Vec<f64> = profile
        .iter()
        .filter(|(r, _)| *r > a && *r < b)
        .map(|(_, rho)| *rho)
        .collect();
    inside.iter().sum::<f64>() / inside.len() as f64
}

/// Planar Noh (γ = 5/3): plateau ρ = 4 behind shocks at |x| = t/3, energy conserved (the cold
/// inflow does no work).
#[test]
fn noh_1d_plateau_shock_and_energy() {
    let o = run_scene("scenes/noh_1d_sph.toml", &["scheme.resolution=100"]).unwrap();
    assert_physical(&o);
    let t = o.scene.t_end;
    let dx = 1.0 / 100.0;
    let profile = radial_profile::<1>(&o.fields, dx, 1.0);
    let rho_plateau = plateau(&profile, 0.05, t / 3.0 - 3.0 * dx);
    let shock = front_radius(&profile, 2.5);
    let drift = (o.energy1 - o.energy0) / o.energy0;
    eprintln!(
        "Noh 1D: plateau ρ = {rho_plateau:.5} (exact 4), shock at {shock:.4} (exact {:.4}), \
         energy drift {drift:.3e}",
        t / 3.0
    );
    // Measured 5.3e-6: the buffers' pressure p = 1e-6 does a little work on the fluid.
    assert!(drift.abs() < 1e-5, "energy drift {drift:e}");
    assert!((shock - t / 3.0).abs() < 3.0 * dx, "shock at {shock}");
    assert_pinned("Noh 1D plateau", rho_plateau, NOH_1D_PLATEAU, 1e-4);
}

const NOH_1D_PLATEAU: f64 = 3.944945;

/// Cylindrical Noh (γ = 5/3): plateau ρ = 16 behind the shock at r = t/3 (ahead: 1 + t/r).
#[test]
fn noh_2d_plateau_shock_and_energy() {
    let o = run_scene(
        "scenes/noh_2d_sph.toml",
        &["scheme.resolution=20", "t_end=0.45"],
    )
    .unwrap();
    assert_physical(&o);
    let t = o.scene.t_end;
    let dx = 1.0 / 20.0;
    let profile = radial_profile::<2>(&o.fields, dx, 1.0);
    let rho_plateau = plateau(&profile, 0.0, t / 3.0 - dx);
    // Half-way between the pre-shock density 1 + t/r = 4 and 16.
    let shock = front_radius(&profile, 10.0);
    let drift = (o.energy1 - o.energy0) / o.energy0;
    eprintln!(
        "Noh 2D: plateau ρ = {rho_plateau:.5} (exact 16), shock at {shock:.4} (exact {:.4}), \
         energy drift {drift:.3e}; profile {profile:?}",
        t / 3.0
    );
    // Measured 1.57e-3: the artificial viscosity heats the converging inflow next to the
    // buffers, whose half of each pair's exchange is not booked (frozen).
    assert!(drift.abs() < 3e-3, "energy drift {drift:e}");
    assert_pinned("Noh 2D plateau", rho_plateau, NOH_2D_PLATEAU, 1e-4);
    assert_pinned("Noh 2D shock radius", shock, NOH_2D_SHOCK, 1e-9);
}

/// Measured at 20 particles per unit length, t = 0.45 (exact: 16 and 0.15).
const NOH_2D_PLATEAU: f64 = 8.30675;
const NOH_2D_SHOCK: f64 = 0.175;

/// (peak of the binned density / ρ0, radius of that peak, exact shock radius).
fn sedov_measure<const D: usize>(o: &Outcome, dr: f64) -> (f64, f64, f64) {
    let exact = pmol::exact::sedov::Sedov::new(D, 1.4, 1.0, 1.0).unwrap();
    // The radial bins are `dr` wide; the peak is the largest bin mean.
    let r_exact = exact.shock_radius(o.scene.t_end);
    let profile = radial_profile::<D>(&o.fields, dr, 1.0);
    eprintln!("profile {profile:?}");
    let (r_peak, peak) =
        profile
            .iter()
            .copied()
            .fold((0.0, 0.0), |best, b| if b.1 > best.1 { b } else { best });
    (peak, r_peak, r_exact)
}

#[test]
fn sedov_2d_peak_and_shock_radius() {
    let o = run_scene("scenes/sedov_2d_sph.toml", &["scheme.resolution=20"]).unwrap();
    assert_physical(&o);
    let dx = 1.0 / 20.0;
    let (peak, r_peak, r_exact) = sedov_measure::<2>(&o, dx);
    let drift = (o.energy1 - o.energy0) / o.energy0;
    eprintln!(
        "Sedov 2D at 20: peak ρ/ρ0 = {peak:.4} (exact 6), at r = {r_peak:.4}, exact shock \
         {r_exact:.4} (error {:.3e}), E(0) = {:.6}, energy drift {drift:.3e}",
        (r_peak - r_exact) / r_exact,
        o.energy0
    );
    assert!(
        (o.energy0 - 1.0).abs() < 1e-3,
        "the box holds E0 + ambient: {}",
        o.energy0
    );
    // The semi-discrete system conserves E with the one-sided form of (2.8) too
    // (`thermal_energy.rs`); what drifts is RK4's time error at CFL 0.3 through the blast
    // (the kinetic energy is quadratic in the state): measured 3.39e-6, bounded at 3× that.
    assert!(drift.abs() < 1e-5, "energy drift {drift:e}");
    assert!((r_peak - r_exact).abs() < 2.0 * dx, "peak at {r_peak}");
    assert_pinned("Sedov 2D peak", peak, SEDOV_2D_PEAK, 1e-4);
}

/// Measured at 20 particles per unit length (bins of Δx): peak 3.149 at r = 0.675 against the
/// exact 6 at 0.7100 (radius error −4.9 %).
const SEDOV_2D_PEAK: f64 = 3.148614;

#[test]
fn sedov_3d_peak_and_shock_radius() {
    let o = run_scene("scenes/sedov_3d_sph.toml", &["scheme.resolution=8"]).unwrap();
    assert_physical(&o);
    let dx = 1.0 / 8.0;
    let (peak, r_peak, r_exact) = sedov_measure::<3>(&o, dx);
    let drift = (o.energy1 - o.energy0) / o.energy0;
    eprintln!(
        "Sedov 3D at 8: peak ρ/ρ0 = {peak:.4} (exact 6), at r = {r_peak:.4}, exact shock \
         {r_exact:.4} (error {:.3e}), E(0) = {:.6}, energy drift {drift:.3e}, {} steps",
        (r_peak - r_exact) / r_exact,
        o.energy0,
        o.stats.steps
    );
    assert!((o.energy0 - 1.0).abs() < 1e-3, "E(0) = {}", o.energy0);
    // As in 2D: measured 2.15e-6, bounded at ~5× that.
    assert!(drift.abs() < 1e-5, "energy drift {drift:e}");
    assert!((r_peak - r_exact).abs() < 2.0 * dx, "peak at {r_peak}");
    assert_pinned("Sedov 3D peak", peak, SEDOV_3D_PEAK, 1e-4);
}

/// Measured at 8 particles per unit length (13³ particles; bins of Δx): peak 1.349 at r = 0.6875
/// against the exact 6 at 0.6381 (radius error +7.8 %): at 2.6 smoothing lengths per shock
/// radius the shell is not resolved.
const SEDOV_3D_PEAK: f64 = 1.349460;
