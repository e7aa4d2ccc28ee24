//! Conservation properties of the SPH system (seed eqs. 2.5, 2.7, 2.8, 2.12): with the
//! antisymmetric pair forces total momentum is conserved to round-off, and with the symmetric
//! thermal energy equation (viscous heating included) so is total energy; the per-effect
//! counters show that effects a configuration does not enable are never evaluated.

use std::path::Path;

use pmol::euler::Primitive;
use pmol::kernel::KernelKind;
use pmol::scene::Scene;
use pmol::scheme::sph::{
    build_scheme, ArtificialViscosity, DensityMethod, EquationOfState, ParticleSet,
    SmoothingLength, SphConfig, SphScheme,
};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, RunConfig, SemiDiscreteSystem, StepControl};

/// Deterministic numbers in [−1, 1).
fn noise(i: usize, salt: u64) -> f64 {
    let mut z = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ salt;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
}

/// A periodic 2D box of 20² particles, jittered positions and a random velocity field of
/// Mach ~0.3, so that every term (pressure, artificial viscosity, Morris viscosity, energy)
/// is active.
fn disturbed_box(density: DensityMethod, viscosity: Option<f64>) -> (SphScheme<2>, Vec<f64>) {
    let mut set = ParticleSet::lattice([0.0; 2], [1.0; 2], 20, [false; 2], 0.0, |_| Primitive {
        rho: 1.0,
        velocity: [0.0; 2],
        p: 1.0,
    });
    for (i, x) in set.positions.iter_mut().enumerate() {
        x[0] = (x[0] + 0.01 * noise(i, 1)).rem_euclid(1.0);
        x[1] = (x[1] + 0.01 * noise(i, 2)).rem_euclid(1.0);
    }
    for (i, v) in set.velocities.iter_mut().enumerate() {
        *v = [0.3 * noise(i, 3), 0.3 * noise(i, 4)];
    }
    let config = SphConfig::new(
        [0.0; 2],
        [1.0; 2],
        [true; 2],
        KernelKind::WendlandC2,
        density,
        EquationOfState::IdealGas { gamma: 1.4 },
        SmoothingLength::Variable { eta: 1.3 },
    )
    .unwrap()
    .with_artificial_viscosity(Some(ArtificialViscosity::GAS_DYNAMICS))
    .with_viscosity(viscosity);
    let scheme = SphScheme::new(config, set).unwrap();
    let x = scheme.initial_state();
    (scheme, x)
}

/// Σ m a and Σ m (v·a + du/dt) of the right-hand side, relative to the sums of magnitudes.
fn semi_discrete_rates(scheme: &mut SphScheme<2>, x: &[f64]) -> ([f64; 2], f64) {
    let mut f = vec![0.0; x.len()];
    scheme.rhs(0.0, x, &mut f);
    let layout = scheme.layout();
    let n = layout.particles;
    let v = layout.velocities();
    let e = layout.energies().unwrap();
    let (mut momentum, mut momentum_scale) = ([0.0; 2], [0.0; 2]);
    let (mut energy, mut energy_scale) = (0.0, 0.0);
    for i in 0..n {
        for k in 0..2 {
            let a = f[v + 2 * i + k];
            momentum[k] += a;
            momentum_scale[k] += a.abs();
            energy += x[v + 2 * i + k] * a;
            energy_scale += (x[v + 2 * i + k] * a).abs();
        }
        energy += f[e + i];
        energy_scale += f[e + i].abs();
    }
    (
        [
            momentum[0] / momentum_scale[0],
            momentum[1] / momentum_scale[1],
        ],
        energy / energy_scale,
    )
}

#[test]
fn pair_forces_conserve_momentum_and_energy_to_round_off() {
    for density in [DensityMethod::Summation, DensityMethod::Continuity] {
        for viscosity in [None, Some(0.01)] {
            let (mut scheme, x) = disturbed_box(density, viscosity);
            let (momentum, energy) = semi_discrete_rates(&mut scheme, &x);
            eprintln!("{density:?} ν = {viscosity:?}: relative Σ m a = {momentum:?}, dE/dt = {energy:.2e}");
            assert!(momentum.iter().all(|m| m.abs() < 1e-14), "{momentum:?}");
            assert!(energy.abs() < 1e-14, "{energy:e}");
        }
    }
}

/// RK4 with a small fixed step: momentum stays at round-off, and the energy drift is at the
/// level of round-off accumulated over the steps (RK4's truncation error in the quadratic
/// invariant, O(dt⁴), is below it at this dt).
#[test]
fn rk4_conserves_totals_over_many_steps() {
    for density in [DensityMethod::Summation, DensityMethod::Continuity] {
        let (mut scheme, mut x) = disturbed_box(density, Some(0.01));
        let before = scheme.totals(&x);
        let steps = 400;
        let dt = 2.5e-5;
        let cfg = RunConfig::new(
            Method::Rk4,
            StepControl::Fixed { dt },
            0.0,
            steps as f64 * dt,
        );
        let stats = run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
        let after = scheme.totals(&x);
        let drift = (after.energy - before.energy).abs() / before.energy;
        let momentum_scale = scheme.mass() * 0.3 * scheme.moving() as f64;
        let momentum_change = (0..2)
            .map(|k| (after.momentum[k] - before.momentum[k]).abs() / momentum_scale)
            .fold(0.0, f64::max);
        eprintln!(
            "{density:?}: {} steps, |ΔE|/E = {drift:.3e}, |ΔP|/(m n v) = {momentum_change:.3e}",
            stats.steps
        );
        assert_eq!(stats.steps, steps);
        assert!(
            momentum_change < 1e-15 * steps as f64,
            "{momentum_change:e}"
        );
        assert!(drift < f64::EPSILON * steps as f64, "{drift:e}");
        assert_eq!(after.mass, before.mass);
    }
}

const UNIFORM_2D: &str = r#"
name = "uniform_sph"
dimension = 2
t_end = 0.01
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = "periodic"
[initial.uniform]
rho = 1.0
u = [0.5, 0.25]
p = 1.0
gamma = 1.4
[physics]
eos = "ideal_gas"
[scheme]
kind = "sph"
resolution = 16
kernel = "wendland_c2"
[integrator]
method = "rk4"
cfl = 0.3
"#;

fn evaluations(scheme: &SphScheme<2>, name: &str) -> u64 {
    scheme
        .effect_evaluations()
        .iter()
        .find(|(n, _)| n == name)
        .unwrap()
        .1
}

/// An effect the scene does not declare is never evaluated; declared, it is evaluated in every
/// right-hand side.
#[test]
fn undeclared_effects_are_never_evaluated() {
    let run_scene = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let scene = Scene::from_str_with(Path::new("uniform_sph.toml"), UNIFORM_2D, &sets).unwrap();
        let mut scheme = build_scheme::<2>(&scene).unwrap();
        let mut x = scheme.initial_state();
        let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
        let stats = run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
        (scheme, stats)
    };
    let (plain, _) = run_scene(&[]);
    for effect in [
        "viscosity",
        "gravity",
        "artificial_viscosity",
        "continuity_density",
    ] {
        assert_eq!(evaluations(&plain, effect), 0, "{effect}");
    }
    assert!(evaluations(&plain, "pressure_force") > 0);
    assert!(evaluations(&plain, "summation_density") > 0);
    assert!(!plain.active_effects().contains(&"viscosity".to_string()));

    let (full, stats) = run_scene(&[
        "physics.viscosity.nu=0.01",
        "physics.gravity=[0.0, -1.0]",
        "scheme.artificial_viscosity={alpha=1.0, beta=2.0}",
    ]);
    let pressure = evaluations(&full, "pressure_force");
    assert!(pressure >= 4 * stats.steps as u64);
    for effect in ["viscosity", "gravity", "artificial_viscosity"] {
        assert_eq!(evaluations(&full, effect), pressure, "{effect}");
    }
    assert!(full.active_effects().contains(&"gravity".to_string()));
}

/// Uniform flow through a periodic box: nothing changes but the positions (the lattice moves
/// rigidly), particles wrap, momentum is exact.
#[test]
fn uniform_flow_through_periodic_boundaries_stays_uniform() {
    let scene = Scene::from_str_with(
        Path::new("uniform_sph.toml"),
        UNIFORM_2D,
        &["t_end=2.5".to_string()],
    )
    .unwrap();
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let mut x = scheme.initial_state();
    let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
    let stats = run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
    let fields = scheme.fields(&x);
    // ρ itself moves by ~1e-7 in the first steps, as the lagged h finishes its fixed-point
    // iteration (module docs of `pmol::scheme::sph`); it stays the same for every particle.
    let rho0 = fields.rho[0];
    let worst = fields
        .rho
        .iter()
        .map(|r| (r - rho0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "uniform periodic flow: {} steps, max |ρ_i − ρ_0| = {worst:.2e}",
        stats.steps
    );
    // Measured 8.5e-12: the round-off of positions of magnitude up to 1.5 (drift, wrapping)
    // seen through ∂W/∂r ~ ρ/h; a real non-uniformity (a lost or doubled neighbour across the
    // periodic boundary) would be O(1e-2).
    assert!(worst < 1e-10, "{worst:e}");
    assert!(fields.position.iter().all(|&c| (0.0..1.0).contains(&c)));
    for (k, u) in [0.5, 0.25].into_iter().enumerate() {
        let v_max = fields
            .velocity
            .iter()
            .skip(k)
            .step_by(2)
            .map(|v| (v - u).abs())
            .fold(0.0, f64::max);
        // Measured 1.3e-9 on axis 0: round-off perturbations of the lattice, not a boundary
        // defect (which would act at O(1) rates on the particles near the boundary).
        assert!(v_max < 1e-8, "axis {k}: {v_max:e}");
        let mean = fields.velocity.iter().skip(k).step_by(2).sum::<f64>() / fields.len() as f64;
        assert!((mean - u).abs() < 1e-14, "axis {k}: mean velocity {mean}");
    }
}

/// The stable step names the constraint that limits it.
#[test]
fn stable_step_names_the_viscous_limit_when_viscosity_dominates() {
    let (mut scheme, x) = disturbed_box(DensityMethod::Summation, Some(10.0));
    let step = scheme.stable_step(0.0, &x).unwrap();
    assert_eq!(step.limited_by, "viscous");
    let h_min = scheme
        .smoothing_lengths()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert_eq!(step.dt, h_min * h_min / 10.0);
    let (mut scheme, x) = disturbed_box(DensityMethod::Summation, None);
    assert_eq!(scheme.stable_step(0.0, &x).unwrap().limited_by, "cfl");
}

/// Variable h (module documentation of `scheme::sph`, "Smoothing length"): after an accepted
/// step with summation density, h_i = η (m/ρ̃_i)^{1/d} where ρ̃_i = Σ_j m W(|x_ij|, h_i) uses the
/// previous h_i (one fixed-point iteration per step). Checked against an all-pairs sum with
/// the minimum image on the jittered box, whose h varies by particle.
#[test]
fn variable_h_follows_the_summation_density_of_the_previous_h() {
    use pmol::kernel::Kernel;
    let (mut scheme, mut x) = disturbed_box(DensityMethod::Summation, None);
    let n = scheme.moving();
    let m = scheme.totals(&x).mass / n as f64;
    let h_before = scheme.smoothing_lengths()[..n].to_vec();
    scheme.after_step(0.0, 1e-3, &mut x).unwrap();
    let h_after = scheme.smoothing_lengths()[..n].to_vec();
    let kernel = KernelKind::WendlandC2;
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let rho: f64 = (0..n)
            .map(|j| {
                let r2: f64 = (0..2)
                    .map(|k| {
                        let d = x[2 * i + k] - x[2 * j + k];
                        let d = d - d.round();
                        d * d
                    })
                    .sum();
                m * kernel.value::<2>(r2.sqrt(), h_before[i])
            })
            .sum();
        let expected = 1.3 * (m / rho).sqrt();
        worst = worst.max((h_after[i] - expected).abs() / expected);
    }
    let (lo, hi) = h_after
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &h| {
            (lo.min(h), hi.max(h))
        });
    eprintln!("variable h: {lo:.6e} … {hi:.6e}, worst relative deviation {worst:e}");
    assert!(
        hi / lo > 1.01,
        "h should vary over the jittered box: {lo:e} … {hi:e}"
    );
    assert!(worst < 1e-13, "{worst:e}");
}
