//! The finite-volume particle right-hand side allocates nothing after warm-up: with fixed
//! particles, and with moving particles, where the geometry is recomputed in every evaluation
//! (first order and MUSCL on particles, whose sort by position is in place), also with a
//! smoothing length that follows the spacing (its sort is in place too).
//!
//! Not covered: a rebuild of the shared neighbour list (`pmol::neighbors`, when a particle has
//! moved beyond half the Verlet skin) runs on rayon's pool, whose job queues allocate now and
//! then (measured: 3 allocations in 200 rebuilds of 400 particles).

use pmol::euler::Primitive;
use pmol::kernel::KernelKind;
use pmol::reconstruction::{Limiter, Reconstruction};
use pmol::scheme::fvpm::{
    Boundary, FvpmConfig, FvpmScheme, Motion, Smoothing, TestFunction, STRIDE,
};
use pmol_integrators::SemiDiscreteSystem;

/// Counted per thread: rayon's workers (started by the neighbour-list build at construction)
/// allocate on their own while they start up, and so does the harness.
#[path = "support/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::{thread_allocations as allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn sod(x: f64) -> Primitive<1> {
    if x < 0.5 {
        Primitive {
            rho: 1.0,
            velocity: [0.3],
            p: 1.0,
        }
    } else {
        Primitive {
            rho: 0.125,
            velocity: [0.3],
            p: 0.1,
        }
    }
}

#[test]
fn fvpm_rhs_does_not_allocate_after_warm_up() {
    for shape in [
        TestFunction::TopHat,
        TestFunction::Kernel(KernelKind::CubicSpline),
        TestFunction::Kernel(KernelKind::Gaussian),
    ] {
        for (motion, reconstruction) in [
            (Motion::Fixed, Reconstruction::FirstOrder),
            (Motion::Lagrangian, Reconstruction::FirstOrder),
            (Motion::Lagrangian, Reconstruction::Muscl(Limiter::VanLeer)),
        ] {
            for (boundary, smoothing) in [
                (Boundary::Transmissive, Smoothing::Fixed),
                (Boundary::Periodic, Smoothing::Fixed),
                (Boundary::Transmissive, Smoothing::FollowsSpacing),
                (Boundary::Periodic, Smoothing::FollowsSpacing),
            ] {
                if smoothing == Smoothing::FollowsSpacing && shape.jumps_at_edge() {
                    continue;
                }
                let mut config = FvpmConfig::new(400, 0.0, 1.0, boundary, 1.4).unwrap();
                config.shape = shape;
                config.smoothing = smoothing;
                config.motion = motion;
                config.reconstruction = reconstruction;
                let mut scheme = FvpmScheme::new(config).unwrap();
                let x = scheme.initial_state(sod).unwrap();
                // A second state with the particles moved by up to 0.3 h, within half the
                // Verlet skin (0.5 h): the geometry changes, the neighbour list is reused.
                let mut moved = x.clone();
                let h = config.smoothing_length();
                for i in 0..400 {
                    moved[i * STRIDE] += 0.3 * h * if i % 2 == 0 { 1.0 } else { -0.5 };
                }
                let mut dxdt = vec![0.0; x.len()];
                scheme.rhs(0.0, &x, &mut dxdt);
                scheme.rhs(0.0, &moved, &mut dxdt);
                let before = allocations();
                for k in 0..200 {
                    let state = if k % 2 == 0 { &x } else { &moved };
                    scheme.rhs(0.0, state, &mut dxdt);
                }
                assert_eq!(
                    allocations() - before,
                    0,
                    "{shape:?} {motion:?} {reconstruction:?} {boundary:?} {smoothing:?}"
                );
            }
        }
    }
}
