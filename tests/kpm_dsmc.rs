//! Bird's DSMC collisions of the kinetic particle method (`scheme::kpm::dsmc`): conservation,
//! the NTC collision count, the exact relaxation rate of Maxwell molecules and thread-count
//! independence.

use pmol::euler::Primitive;
use pmol::scheme::kpm::dsmc::{maxwellian_speed_moment, CollisionRate, Molecule};
use pmol::scheme::kpm::{
    Collisions, Equilibrium, Interpolation, KpmBoundary, KpmConfig, KpmScheme,
};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, RunConfig, SemiDiscreteSystem, StepControl};

const REST: Primitive<1> = Primitive {
    rho: 1.0,
    velocity: [0.0],
    p: 1.0,
};

/// A homogeneous periodic gas at ρ = 1, T = 1 with d velocity components and γ = (d + 2)/d.
fn homogeneous(
    particles: usize,
    cells: usize,
    velocity_components: usize,
    knudsen: f64,
    molecule: Molecule,
) -> KpmConfig {
    let d = velocity_components as f64;
    KpmConfig {
        lo: 0.0,
        hi: 1.0,
        resolution: cells,
        particles,
        gamma: (d + 2.0) / d,
        velocity_components,
        equilibrium: Equilibrium::Maxwellian,
        collisions: Collisions::Dsmc { knudsen, molecule },
        interpolation: Interpolation::Cells,
        boundary: KpmBoundary::Periodic,
        seed: 777,
    }
}

const MOLECULES: [Molecule; 3] = [
    Molecule::HardSphere,
    Molecule::VariableHardSphere { omega: 0.81 },
    Molecule::VariableHardSphere { omega: 1.0 },
];

/// A DSMC step conserves mass, every momentum component and energy to round-off (each
/// collision does, `dsmc::collide`; the bound 1e-13 of the total energy covers the rounding of
/// sums over 2·10⁴ particles), for d = 2 and 3 and every molecular model.
#[test]
fn dsmc_step_conserves_mass_momentum_and_energy_to_round_off() {
    for d in [2, 3] {
        for molecule in MOLECULES {
            let c = homogeneous(20_000, 10, d, 0.05, molecule);
            let (mut scheme, mut x) = KpmScheme::new(c, |_| REST).unwrap();
            // A mean flow in every component, so that momentum is not trivially zero.
            let n = c.particles;
            for k in 0..d {
                for v in &mut x[(1 + k) * n..(2 + k) * n] {
                    *v += 0.3 * (k + 1) as f64;
                }
            }
            let before = scheme.totals(&x);
            let after_step = scheme.after_step(0.0, 0.02, &mut x).unwrap();
            assert!(after_step.state_modified);
            let collisions = scheme.dsmc_totals().collisions;
            assert!(
                collisions > 1000,
                "{d} {molecule:?}: {collisions} collisions"
            );
            let after = scheme.totals(&x);
            let scale = before.energy;
            assert!((after.mass - before.mass).abs() < 1e-14 * before.mass);
            for k in 0..3 {
                assert!(
                    (after.momentum[k] - before.momentum[k]).abs() < 1e-13 * scale,
                    "d = {d} {molecule:?} momentum {k}: {} vs {}",
                    after.momentum[k],
                    before.momentum[k]
                );
            }
            assert!(
                (after.energy - before.energy).abs() < 1e-13 * scale,
                "d = {d} {molecule:?} energy: {} vs {}",
                after.energy,
                before.energy
            );
        }
    }
}

/// The number of accepted collisions of one NTC step equals its expectation
/// Σ_cells Σ_{i<j} (m/Δx) C g_ij^a Δt (Bird's ½ n² σ ḡ Δt, evaluated on the actual pairs)
/// within 4 standard deviations: the count is a sum of independent candidate acceptances
/// (each Bernoulli, variance ≤ mean) plus the randomised rounding of each cell's candidate
/// number (variance ≤ 1/4 per cell), so Var ≤ E + cells/4. Five steps of 10⁴ particles in
/// 20 cells, about 0.3 collisions per particle per step, for HS, VHS (ω = 0.81) and Maxwell
/// molecules. The Maxwellian value ½ N(N − 1)(m/Δx) C ⟨g^a⟩ Δt is printed beside it.
#[test]
fn collision_count_matches_the_ntc_expectation() {
    let (particles, cells, dt) = (10_000, 20, 0.01);
    for d in [2, 3] {
        for molecule in MOLECULES {
            let knudsen = 0.05;
            let c = homogeneous(particles, cells, d, knudsen, molecule);
            let (mut scheme, mut x) = KpmScheme::new(c, |_| REST).unwrap();
            let rate = CollisionRate::new(knudsen, molecule, d);
            let mass = scheme.particle_mass();
            let dx = 1.0 / cells as f64;
            let (mut expected, mut maxwellian, mut observed) = (0.0, 0.0, 0u64);
            for step in 0..5 {
                let n = particles;
                let mut members = vec![Vec::new(); cells];
                for (i, &xi) in x[..n].iter().enumerate() {
                    members[((xi / dx) as usize).min(cells - 1)].push(i);
                }
                for m in &members {
                    let mut sum = 0.0;
                    for (a, &i) in m.iter().enumerate() {
                        for &j in &m[a + 1..] {
                            let g2: f64 = (0..d)
                                .map(|k| (x[(1 + k) * n + i] - x[(1 + k) * n + j]).powi(2))
                                .sum();
                            sum += rate.pair_rate(g2.sqrt());
                        }
                    }
                    expected += mass / dx * sum * dt;
                    let pairs = 0.5 * (m.len() * (m.len() - 1)) as f64;
                    maxwellian += pairs * mass / dx
                        * rate.coefficient
                        * maxwellian_speed_moment(d, molecule.speed_exponent(), 2.0)
                        * dt;
                }
                let before = scheme.dsmc_totals().collisions;
                scheme.after_step(step as f64 * dt, dt, &mut x).unwrap();
                observed += scheme.dsmc_totals().collisions - before;
            }
            let sigma = (expected + 5.0 * cells as f64 / 4.0).sqrt();
            println!(
                "d = {d}, {molecule:?}: {observed} collisions, NTC expectation {expected:.1} ± {sigma:.1}, Maxwellian {maxwellian:.1}"
            );
            assert!(
                (observed as f64 - expected).abs() < 4.0 * sigma,
                "d = {d} {molecule:?}: {observed} vs {expected} ± {sigma}"
            );
        }
    }
}

/// Maxwell molecules (VHS, ω = 1: σ_T g = C constant) with isotropic scattering relax a
/// temperature anisotropy exactly exponentially: a collision replaces the pair's relative
/// velocity by one of random direction, which removes in expectation the traceless part of
/// ½(cᵢ − cⱼ)(cᵢ − cⱼ), i.e. 1/(N − 1) of the cell's Σ c cᵀ traceless part; with
/// ½N(N − 1)(m/Δx)C collisions per unit time this is d(Tₓ − T_⊥)/dt = −(ν/2)(Tₓ − T_⊥) with
/// ν = ρC (up to a relative 1/(2N) with N the particles per cell). With ε = c̄_ref ν = 1.
/// Start: the bi-Maxwellian Tₓ = 2, T_y = T_z = 1/2; at t = 2 the anisotropy is e^{−1} of its
/// initial value within 4 standard deviations of its estimate from N particles,
/// Var(Tₓ − T_⊥) ≈ (2Tₓ² + T_⊥²)/N (Gaussian marginals).
#[test]
fn maxwell_molecules_relax_temperature_anisotropy_at_half_the_collision_frequency() {
    let particles = 200_000;
    let knudsen = maxwellian_speed_moment(3, 1.0, 1.0);
    let molecule = Molecule::VariableHardSphere { omega: 1.0 };
    let c = homogeneous(particles, 10, 3, knudsen, molecule);
    let (mut scheme, mut x) = KpmScheme::new(c, |_| REST).unwrap();
    assert!(
        (CollisionRate::new(knudsen, molecule, 3).equilibrium_frequency(1.0, 1.0) - 1.0).abs()
            < 1e-14
    );
    let n = particles;
    for v in &mut x[n..2 * n] {
        *v *= 2f64.sqrt();
    }
    for v in &mut x[2 * n..4 * n] {
        *v *= 0.5f64.sqrt();
    }
    let temperatures = |x: &[f64]| -> [f64; 3] {
        [0, 1, 2].map(|k| {
            let v = &x[(1 + k) * n..(2 + k) * n];
            let mean = v.iter().sum::<f64>() / n as f64;
            v.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / n as f64
        })
    };
    let anisotropy = |t: [f64; 3]| t[0] - 0.5 * (t[1] + t[2]);
    let t0 = temperatures(&x);
    let initial = anisotropy(t0);
    let t_end = 2.0;
    let cfg = RunConfig::new(
        Method::ModifiedEuler,
        StepControl::Cfl { courant: 1.0 },
        0.0,
        t_end,
    );
    run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
    let t1 = temperatures(&x);
    let measured = anisotropy(t1);
    let predicted = initial * (-0.5 * t_end).exp();
    let transverse = 0.5 * (t1[1] + t1[2]);
    let sigma = ((2.0 * t1[0] * t1[0] + transverse * transverse) / n as f64).sqrt();
    let rate = (initial / measured).ln() / t_end;
    println!(
        "Maxwell molecules: anisotropy {initial:.4} → {measured:.4} (predicted {predicted:.4} ± {sigma:.4}); rate {rate:.4} ν (theory 0.5); {} collisions",
        scheme.dsmc_totals().collisions
    );
    assert!(
        (measured - predicted).abs() < 4.0 * sigma,
        "{measured} vs {predicted} ± {sigma}"
    );
    // The temperature T = (Tₓ + T_y + T_z)/3 is unchanged (energy conservation).
    let mean_t = |t: [f64; 3]| (t[0] + t[1] + t[2]) / 3.0;
    assert!((mean_t(t1) - mean_t(t0)).abs() < 1e-12);
}

/// The same seed gives the same bits on 1 and 2 rayon threads for a DSMC Sod run (transmissive
/// ends, 3 velocity components, γ = 5/3).
#[test]
fn dsmc_same_seed_same_bits_on_one_and_two_threads() {
    let sod = |x: f64| {
        if x < 0.5 {
            REST
        } else {
            Primitive {
                rho: 0.125,
                velocity: [0.0],
                p: 0.1,
            }
        }
    };
    let config = KpmConfig {
        boundary: KpmBoundary::Transmissive { buffer_cells: 30 },
        resolution: 50,
        ..homogeneous(10_000, 50, 3, 0.01, Molecule::HardSphere)
    };
    let result = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mut scheme, mut x) = KpmScheme::new(config, sod).unwrap();
            let cfg = RunConfig::new(
                Method::ModifiedEuler,
                StepControl::Cfl { courant: 1.0 },
                0.0,
                0.05,
            );
            run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
            (x, scheme.dsmc_totals())
        })
    };
    let (one, two) = (result(1), result(2));
    assert!(one.1.collisions > 10_000, "{:?}", one.1);
    assert_eq!(one.1, two.1);
    assert!(
        one.0
            .iter()
            .zip(&two.0)
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "results differ between 1 and 2 threads"
    );
}

/// DSMC refuses the velocity spaces it cannot relax and internal energy, by name.
#[test]
fn dsmc_refuses_one_velocity_component_and_internal_energy() {
    let mut c = homogeneous(1000, 10, 3, 0.1, Molecule::HardSphere);
    c.gamma = 1.4;
    let e = KpmScheme::new(c, |_| REST).unwrap_err().to_string();
    assert!(e.contains("gamma = (d + 2)/d"), "{e}");
    let mut c = homogeneous(1000, 10, 1, 0.1, Molecule::HardSphere);
    c.gamma = 3.0;
    assert!(KpmScheme::new(c, |_| REST).is_err());
}
