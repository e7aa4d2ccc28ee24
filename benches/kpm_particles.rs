//! Throughput of the kinetic particle method: particle moves per second (one free-streaming
//! step — RHS and update — plus the projection phase with cell sums, 10⁵ particles, Sod) and
//! DSMC collisions per second (one NTC step of a homogeneous hard-sphere gas, 10⁵ particles in
//! 100 cells, about one collision per particle per step; the throughput counts the collisions
//! of the step, measured once before the benchmark).
//!
//! `cargo bench --bench kpm_particles`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pmol::euler::Primitive;
use pmol::scheme::kpm::dsmc::Molecule;
use pmol::scheme::kpm::{
    Collisions, Equilibrium, Interpolation, KpmBoundary, KpmConfig, KpmScheme,
};
use pmol_integrators::SemiDiscreteSystem;
use std::time::Duration;

const PARTICLES: usize = 100_000;

fn config(collisions: Collisions, gamma: f64, velocity_components: usize) -> KpmConfig {
    KpmConfig {
        lo: 0.0,
        hi: 1.0,
        resolution: 100,
        particles: PARTICLES,
        gamma,
        velocity_components,
        equilibrium: Equilibrium::Maxwellian,
        collisions,
        interpolation: Interpolation::Cells,
        boundary: KpmBoundary::Periodic,
        seed: 1,
    }
}

fn sod(x: f64) -> Primitive<1> {
    if x < 0.5 {
        Primitive {
            rho: 1.0,
            velocity: [0.0],
            p: 1.0,
        }
    } else {
        Primitive {
            rho: 0.125,
            velocity: [0.0],
            p: 0.1,
        }
    }
}

fn particle_moves(c: &mut Criterion) {
    let mut group = c.benchmark_group("kpm_1e5_particles");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    group.throughput(Throughput::Elements(PARTICLES as u64));
    let (mut scheme, mut x) = KpmScheme::new(config(Collisions::Projection, 1.4, 1), sod).unwrap();
    let mut dxdt = vec![0.0; x.len()];
    let dt = 1e-4;
    group.bench_function("stream_and_project", |b| {
        b.iter(|| {
            scheme.rhs(0.0, &x, &mut dxdt);
            for i in 0..PARTICLES {
                x[i] += dt * dxdt[i];
            }
            scheme.after_step(0.0, dt, &mut x).unwrap();
        })
    });

    let dsmc = Collisions::Dsmc {
        knudsen: 0.01,
        molecule: Molecule::HardSphere,
    };
    let uniform = |_| Primitive {
        rho: 1.0,
        velocity: [0.0],
        p: 1.0,
    };
    let (mut scheme, mut x) = KpmScheme::new(config(dsmc, 5.0 / 3.0, 3), uniform).unwrap();
    // ν = c̄/ε = 160 at ρ = T = 1: dt = 1/160 gives one collision per particle per step.
    let dt = 1.0 / 160.0;
    let mut probe = (scheme.clone(), x.clone());
    probe.0.after_step(0.0, dt, &mut probe.1).unwrap();
    let per_step = probe.0.dsmc_totals().collisions;
    eprintln!("dsmc: {per_step} collisions per step of {PARTICLES} particles");
    group.throughput(Throughput::Elements(per_step));
    group.bench_function("dsmc_hard_sphere_collisions", |b| {
        b.iter(|| scheme.after_step(0.0, dt, &mut x).unwrap())
    });
    group.finish();
}

criterion_group!(benches, particle_moves);
criterion_main!(benches);
