//! The kinetic particle method's free-streaming right-hand side allocates nothing, and the
//! collision step (the `after_step` operator: BGK projection, in 1 and 3 velocity components,
//! or DSMC) allocates nothing once its buffers have the size of the problem. Checked on a
//! one-thread rayon pool, where rayon itself does not allocate, counting that thread's
//! allocations only (the test harness's threads allocated now and then in the window).

use pmol::euler::Primitive;
use pmol::kernel::KernelKind;
use pmol::scheme::kpm::{
    Collisions, Equilibrium, Interpolation, KpmBoundary, KpmConfig, KpmScheme,
};
use pmol_integrators::SemiDiscreteSystem;

#[path = "support/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::{thread_allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn kpm_rhs_and_projection_do_not_allocate_after_warm_up() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let bgk = Collisions::Bgk { knudsen: 1e-3 };
    let dsmc = Collisions::Dsmc {
        knudsen: 1e-2,
        molecule: pmol::scheme::kpm::dsmc::Molecule::HardSphere,
    };
    for (interpolation, collisions, gamma, velocity_components) in [
        (Interpolation::Cells, bgk, 1.4, 1),
        (Interpolation::Kernel(KernelKind::CubicSpline), bgk, 1.4, 1),
        (Interpolation::Kernel(KernelKind::CubicSpline), bgk, 1.4, 3),
        (Interpolation::Cells, dsmc, 5.0 / 3.0, 3),
    ] {
        let config = KpmConfig {
            lo: 0.0,
            hi: 1.0,
            resolution: 50,
            particles: 5_000,
            gamma,
            velocity_components,
            equilibrium: Equilibrium::Maxwellian,
            collisions,
            interpolation,
            boundary: KpmBoundary::Periodic,
            seed: 3,
        };
        let sod = |x: f64| Primitive {
            rho: if x < 0.5 { 1.0 } else { 0.125 },
            velocity: [0.0],
            p: if x < 0.5 { 1.0 } else { 0.1 },
        };
        let (mut scheme, mut x) = KpmScheme::new(config, sod).unwrap();
        let mut dxdt = vec![0.0; x.len()];
        pool.install(|| {
            scheme.rhs(0.0, &x, &mut dxdt);
            scheme.after_step(1e-3, 1e-3, &mut x).unwrap();
            let before = thread_allocations();
            for step in 0..10 {
                scheme.rhs(0.0, &x, &mut dxdt);
                let n = config.particles;
                for i in 0..n {
                    x[i] += 1e-3 * dxdt[i];
                }
                scheme.after_step(step as f64 * 1e-3, 1e-3, &mut x).unwrap();
            }
            assert_eq!(
                thread_allocations() - before,
                0,
                "{} {} d = {velocity_components}",
                interpolation.name(),
                collisions.name()
            );
        });
    }
}
