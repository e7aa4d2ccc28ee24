//! The SPH right-hand side allocates nothing after warm-up while its neighbour list stays valid
//! (serial path, below `PARALLEL_MIN_PARTICLES`, and the parallel symmetric pass); when it
//! must rebuild the list for moved positions, at most a few allocations inside the neighbour
//! search are allowed (measured below). Counted on the test's thread and on the workers of the
//! rayon pools the work runs in, not on the harness's threads.

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::sph::{build_scheme, SphScheme};
use pmol_integrators::SemiDiscreteSystem;

#[path = "support/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::{count_this_thread, counted_allocations as allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Warms `scheme` up at its initial state x and at x shifted by the list's skin, then counts
/// the allocations of 20 evaluations that alternate between the two (19 list rebuilds) and of
/// 20 at x alone (none): with no rebuild nothing may allocate, and the rebuilds at most a few
/// allocations inside `NeighborList::update`, whose parallel build goes through rayon
/// (measured: 0 over the 19 rebuilds in every case since the build that scans each pair
/// once; 2 with the build before it, not investigated). The scheme's own buffers are reused:
/// no allocation grows with the number of rebuilds.
fn assert_no_allocation_after_warm_up<const D: usize>(scheme: &mut SphScheme<D>, label: &str) {
    let x = scheme.initial_state();
    // Every other particle shifted by the skin one way, the others the other way: relative
    // moves of twice the skin, so the list must be rebuilt (a uniform shift would not need a
    // rebuild: `NeighborList::needs_rebuild`).
    let mut shifted = x.clone();
    let shift = scheme.neighbor_list().skin();
    let dimension = D;
    for (k, c) in shifted[..scheme.layout().velocities()]
        .iter_mut()
        .enumerate()
    {
        *c += if (k / dimension).is_multiple_of(2) {
            shift
        } else {
            -shift
        };
    }
    let mut dxdt = vec![0.0; x.len()];
    scheme.rhs(0.0, &shifted, &mut dxdt);
    scheme.rhs(0.0, &x, &mut dxdt);
    let builds = scheme.total_builds();
    let before = allocations();
    for _ in 0..10 {
        scheme.rhs(0.0, &x, &mut dxdt);
        scheme.rhs(0.0, &shifted, &mut dxdt);
    }
    let rebuild_allocations = allocations() - before;
    assert_eq!(
        scheme.total_builds() - builds,
        19,
        "{label}: every call but the first (the list was last built at x) rebuilds"
    );
    eprintln!("{label}: {rebuild_allocations} allocations in 20 evaluations with 19 rebuilds");
    let before = allocations();
    for _ in 0..20 {
        scheme.rhs(0.0, &x, &mut dxdt);
    }
    assert_eq!(allocations() - before, 0, "{label}");
    assert!(dxdt.iter().all(|v| v.is_finite()), "{label}");
    assert!(
        rebuild_allocations < 19 / 4,
        "{label}: {rebuild_allocations}"
    );
}

/// A pool of `threads` whose workers count their allocations.
fn counted_pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .start_handler(|_| count_this_thread())
        .build()
        .unwrap()
}

/// The serial cases run in a counted pool of two threads (the global pool of a 2-core
/// machine), so that the rayon work of a list rebuild is counted too.
#[test]
fn sph_rhs_does_not_allocate_after_warm_up() {
    count_this_thread();
    counted_pool(2).install(serial_cases);
    symmetric_pairs_do_not_allocate_after_warm_up();
}

fn serial_cases() {
    let text = include_str!("../scenes/sod_sph.toml");
    for density in ["summation", "continuity"] {
        let sets = vec![
            format!("scheme.density=\"{density}\""),
            "physics.viscosity.nu=0.001".to_string(),
        ];
        let scene = Scene::from_str_with(Path::new("scenes/sod_sph.toml"), text, &sets).unwrap();
        let mut scheme = build_scheme::<1>(&scene).unwrap();
        assert_no_allocation_after_warm_up(&mut scheme, density);
    }
    rhs_with_shifting_does_not_allocate_after_warm_up();
}

/// The same with particle shifting (`scenes/taylor_green_sph.toml` at 16², serial path): the
/// shift pass's per-entry gradient cache is sized once per list and reused. Called from the
/// test above: the allocation counter is global, so a second test running in parallel would
/// count the other's allocations.
fn rhs_with_shifting_does_not_allocate_after_warm_up() {
    let text = include_str!("../scenes/taylor_green_sph.toml");
    let sets = vec![
        "scheme.resolution=16".to_string(),
        format!("scheme.smoothing_length.fixed={}", 1.0 / 16.0),
    ];
    let scene =
        Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), text, &sets).unwrap();
    assert!(scene.scheme_options.particle_shifting.is_some());
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let x = scheme.initial_state();
    let mut dxdt = vec![0.0; x.len()];
    scheme.rhs(0.0, &x, &mut dxdt);
    let before = allocations();
    for _ in 0..20 {
        scheme.rhs(0.0, &x, &mut dxdt);
    }
    assert_eq!(allocations() - before, 0);
    assert!(dxdt.iter().all(|v| v.is_finite()));
}

/// [`assert_no_allocation_after_warm_up`] for the pass that forms each pair once
/// (`src/scheme/sph/symmetric.rs`: the Taylor–Green scene without shifting) at 16² (serial)
/// and at 64² in a pool of two threads (4096 particles: the rows swept in one block per
/// thread, the deferred rows after them): its per-entry terms and the list's mirrors, formed
/// again at every list rebuild, reuse their buffers. Called from the first test, like the one
/// above.
fn symmetric_pairs_do_not_allocate_after_warm_up() {
    let text =
        include_str!("../scenes/taylor_green_sph.toml").replace("particle_shifting = 0.5\n", "");
    let scheme_at = |resolution: usize| {
        let sets = vec![
            format!("scheme.resolution={resolution}"),
            format!("scheme.smoothing_length.fixed={}", 1.0 / resolution as f64),
        ];
        let scene =
            Scene::from_str_with(Path::new("scenes/taylor_green_sph.toml"), &text, &sets).unwrap();
        let scheme = build_scheme::<2>(&scene).unwrap();
        assert!(scheme.uses_symmetric_pairs());
        scheme
    };
    counted_pool(2).install(|| {
        assert_no_allocation_after_warm_up(&mut scheme_at(16), "symmetric pairs, serial")
    });
    let mut scheme = scheme_at(64);
    counted_pool(2).install(|| {
        assert_no_allocation_after_warm_up(&mut scheme, "symmetric pairs, two threads in blocks")
    });
}
