//! The right-hand side of SPH + rigid bodies (src/scheme/sph/bodies/) allocates nothing after
//! warm-up while the neighbour list stays valid: the placed state, its derivative and the body
//! loads are buffers kept between evaluations. Measured on a one-thread rayon pool, counting
//! that thread's allocations: all the work runs there, while the global pool's idle workers
//! and the harness allocate on their own threads now and then.

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::sph::bodies::build_coupled;
use pmol_integrators::SemiDiscreteSystem;

#[path = "support/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::{thread_allocations as allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn coupled_rhs_does_not_allocate_after_warm_up() {
    for (path, text) in [
        (
            "scenes/free_piston_sph.toml",
            include_str!("../scenes/free_piston_sph.toml"),
        ),
        (
            "scenes/body_box_2d_sph.toml",
            include_str!("../scenes/body_box_2d_sph.toml"),
        ),
    ] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        pool.install(|| check(path, text));
    }
}

fn check(path: &str, text: &str) {
    {
        let sets = vec!["scheme.resolution=20".to_string()];
        let scene = Scene::from_str_with(Path::new(path), text, &sets).unwrap();
        let x;
        let mut dxdt;
        let before;
        if scene.dimension == 1 {
            let mut system = build_coupled::<1>(&scene).unwrap();
            x = system.initial_state();
            dxdt = vec![0.0; x.len()];
            system.rhs(0.0, &x, &mut dxdt);
            before = allocations();
            for _ in 0..10 {
                system.rhs(0.0, &x, &mut dxdt);
            }
        } else {
            let mut system = build_coupled::<2>(&scene).unwrap();
            x = system.initial_state();
            dxdt = vec![0.0; x.len()];
            system.rhs(0.0, &x, &mut dxdt);
            before = allocations();
            for _ in 0..10 {
                system.rhs(0.0, &x, &mut dxdt);
            }
        }
        assert_eq!(allocations() - before, 0, "{path}");
        assert!(dxdt.iter().all(|v| v.is_finite()));
    }
}
