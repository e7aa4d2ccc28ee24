//! The rates pass that evaluates each pair once (`src/scheme/sph/symmetric.rs`) against the
//! gather pass that forms every pair from both sides: the same F to round-off on perturbed
//! states (2D and 3D, with each of the effects it covers), the same bits on 1 and 2 threads, and
//! the general pass where a configuration has a non-symmetric term.

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::sph::{build_scheme, SphScheme};
use pmol_integrators::SemiDiscreteSystem;

/// A deterministic uniform number in (−1, 1) (64-bit LCG, Knuth's MMIX constants).
fn uniform(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn scene(text: &str, sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::from_str_with(Path::new("symmetric_pairs.toml"), text, &sets).unwrap()
}

/// The initial state of the moving particles perturbed: positions by up to 0.2 Δx, velocities
/// by up to 0.3 (so that the artificial viscosity acts on approaching pairs) and continuity
/// densities by up to 1 %, so that no term vanishes by the lattice's symmetry.
fn perturbed<const D: usize>(scheme: &SphScheme<D>, spacing: f64) -> Vec<f64> {
    let mut x = scheme.initial_state();
    let particles = scheme.smoothing_lengths().len();
    let n = x.len() / particles;
    let moving = scheme.moving();
    let mut seed = 7;
    for i in 0..moving {
        for k in 0..D {
            x[i * D + k] += 0.2 * spacing * uniform(&mut seed);
            x[particles * D + i * D + k] += 0.3 * uniform(&mut seed);
        }
    }
    if n == 2 * D + 1 {
        for rho in &mut x[2 * particles * D..2 * particles * D + moving] {
            *rho *= 1.0 + 0.01 * uniform(&mut seed);
        }
    }
    x
}

/// F at x by both passes; asserts that the configuration takes the symmetric one.
fn both_passes<const D: usize>(scheme: &mut SphScheme<D>, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut symmetric = vec![0.0; x.len()];
    let mut gather = vec![0.0; x.len()];
    scheme.set_symmetric_pairs(true);
    assert!(
        scheme.uses_symmetric_pairs(),
        "the configuration must take the symmetric pass"
    );
    scheme.rhs(0.0, x, &mut symmetric);
    scheme.set_symmetric_pairs(false);
    assert!(!scheme.uses_symmetric_pairs());
    scheme.rhs(0.0, x, &mut gather);
    scheme.set_symmetric_pairs(true);
    (symmetric, gather)
}

/// max |a − b| over each field block (accelerations, densities) relative to that block's
/// largest |b|: the two passes sum the same terms in the same row order, differing only in
/// how a pair's pressure and viscous accelerations are rounded (one vector or two additions).
fn assert_agree(symmetric: &[f64], gather: &[f64], blocks: &[std::ops::Range<usize>]) {
    for block in blocks {
        let scale = gather[block.clone()]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1e-6, "block {block:?} is trivial");
        let worst = symmetric[block.clone()]
            .iter()
            .zip(&gather[block.clone()])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            worst <= 1e-12 * scale,
            "block {block:?}: symmetric and gather passes differ by {worst:e} (scale {scale:e})"
        );
    }
}

const TAYLOR_GREEN: &str = include_str!("../scenes/taylor_green_sph.toml");

#[test]
fn symmetric_and_gather_passes_agree_on_the_taylor_green_vortex() {
    // The scene without particle shifting (whose terms are not pair-symmetric), plus
    // artificial viscosity and gravity so that every term the pass covers is exercised.
    let text = TAYLOR_GREEN
        .replace("particle_shifting = 0.5\n", "")
        .replace(
            "volume_constraint = true\n",
            "volume_constraint = true\nartificial_viscosity = { alpha = 1.0, beta = 2.0 }\n",
        );
    let text = text.replace("[physics]\n", "[physics]\ngravity = [0.3, -1.0]\n");
    let scene = scene(
        &text,
        &[
            "scheme.resolution=24",
            "scheme.smoothing_length.fixed=0.041666666666666664",
        ],
    );
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let x = perturbed(&scheme, 1.0 / 24.0);
    let (symmetric, gather) = both_passes(&mut scheme, &x);
    let n = scheme.moving();
    assert_agree(&symmetric, &gather, &[2 * n..4 * n, 4 * n..5 * n]);
    // Positions drift with the velocities in both.
    assert_eq!(symmetric[..2 * n], x[2 * n..4 * n]);
}

/// The pair loop of the symmetric pass is compiled once per combination of its optional terms
/// (`symmetric::upper_terms_of`): every one of the twelve (artificial viscosity on or off,
/// Morris viscosity on or off, density by summation, by continuity, or by continuity with
/// δ-SPH diffusion) agrees with the gather pass, which tests each term per pair.
#[test]
fn every_combination_of_the_optional_pair_terms_agrees_with_the_gather_pass() {
    let base = TAYLOR_GREEN.replace("particle_shifting = 0.5\n", "");
    assert!(base.contains("viscosity = { nu = 0.01 }\n"));
    assert!(base.contains("density_diffusion = 0.1\n"));
    let mut checked = 0;
    for artificial_viscosity in [false, true] {
        for viscous in [false, true] {
            for density in ["summation", "continuity", "continuity_with_diffusion"] {
                let mut text = base.clone();
                if !viscous {
                    text = text.replace("viscosity = { nu = 0.01 }\n", "");
                }
                if artificial_viscosity {
                    text = text.replace(
                        "volume_constraint = true\n",
                        "volume_constraint = true\nartificial_viscosity = { alpha = 1.0, beta = 2.0 }\n",
                    );
                }
                match density {
                    "summation" => {
                        text = text
                            .replace("density = \"continuity\"", "density = \"summation\"")
                            .replace("density_diffusion = 0.1\n", "")
                            .replace("volume_constraint = true\n", "");
                    }
                    "continuity" => text = text.replace("density_diffusion = 0.1\n", ""),
                    _ => {}
                }
                let scene = scene(
                    &text,
                    &[
                        "scheme.resolution=24",
                        "scheme.smoothing_length.fixed=0.041666666666666664",
                    ],
                );
                assert_eq!(scene.physics.viscosity.is_some(), viscous);
                let mut scheme = build_scheme::<2>(&scene).unwrap();
                let x = perturbed(&scheme, 1.0 / 24.0);
                let (symmetric, gather) = both_passes(&mut scheme, &x);
                let n = scheme.moving();
                let continuity = density != "summation";
                assert_eq!(x.len(), if continuity { 5 * n } else { 4 * n });
                let blocks = [2 * n..4 * n, 4 * n..5 * n];
                let fields = if continuity { 2 } else { 1 };
                assert_agree(&symmetric, &gather, &blocks[..fields]);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 12);
}

#[test]
fn symmetric_and_gather_passes_agree_in_3d() {
    const BOX_3D: &str = r#"
name = "symmetric_pairs_3d"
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
resolution = 10
kernel = "wendland_c4"
density = "continuity"
density_diffusion = 0.1
smoothing_length = { fixed = 0.13 }
[integrator]
method = "rk4"
cfl = 0.5
"#;
    let scene = scene(BOX_3D, &[]);
    let mut scheme = build_scheme::<3>(&scene).unwrap();
    let x = perturbed(&scheme, 0.1);
    let (symmetric, gather) = both_passes(&mut scheme, &x);
    let n = scheme.moving();
    assert_agree(&symmetric, &gather, &[3 * n..6 * n, 6 * n..7 * n]);
}

/// Frozen wall particles (their rows are not evaluated; every pair with a wall particle is met
/// from the fluid side) and density by summation.
#[test]
fn symmetric_and_gather_passes_agree_next_to_walls() {
    let text = include_str!("../scenes/hydrostatic_tank_sph.toml");
    let scene = scene(text, &[]);
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let particles = scheme.smoothing_lengths().len();
    let moving = scheme.moving();
    assert!(moving < particles, "the tank has wall particles");
    // Δx = 1/20; perturbed by up to 0.1 Δx so that no fluid particle reaches a wall.
    let x = perturbed(&scheme, 0.5 / 20.0);
    let (symmetric, gather) = both_passes(&mut scheme, &x);
    let v = 2 * particles;
    let accelerations = v..v + 2 * moving;
    assert_agree(&symmetric, &gather, std::slice::from_ref(&accelerations));
}

/// The configurations with a term that is not pair-symmetric keep the gather pass.
#[test]
fn energy_equation_and_transport_shifting_keep_the_gather_pass() {
    let shifted = scene(
        TAYLOR_GREEN,
        &[
            "scheme.resolution=16",
            "scheme.smoothing_length.fixed=0.0625",
        ],
    );
    assert!(!build_scheme::<2>(&shifted).unwrap().uses_symmetric_pairs());
    let sod = scene(include_str!("../scenes/sod_sph.toml"), &[]);
    let scheme = build_scheme::<1>(&sod).unwrap();
    assert!(
        !scheme.uses_symmetric_pairs(),
        "ideal gas: thermal energy equation"
    );
}

/// The Taylor–Green scene without shifting at 64² = 4096 particles, the size from which the
/// passes run in parallel, at a perturbed state, inside a pool of `threads` threads.
fn in_pool_at_64<T: Send>(
    threads: usize,
    run: impl FnOnce(&mut SphScheme<2>, &[f64]) -> T + Send,
) -> T {
    let text = TAYLOR_GREEN.replace("particle_shifting = 0.5\n", "");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let scene = scene(
            &text,
            &[
                "scheme.resolution=64",
                "scheme.smoothing_length.fixed=0.015625",
            ],
        );
        let mut scheme = build_scheme::<2>(&scene).unwrap();
        let x = perturbed(&scheme, 1.0 / 64.0);
        run(&mut scheme, &x)
    })
}

#[test]
fn symmetric_pass_is_bit_identical_on_one_two_and_three_threads() {
    let run = |threads: usize| {
        in_pool_at_64(threads, |scheme, x| {
            assert!(scheme.uses_symmetric_pairs());
            let mut dxdt = vec![0.0; x.len()];
            scheme.rhs(0.0, x, &mut dxdt);
            dxdt
        })
    };
    let one = run(1);
    assert!(one.iter().any(|v| v.abs() > 1e-3));
    for threads in [2, 3] {
        let many = run(threads);
        assert!(
            one.iter()
                .zip(&many)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{threads} threads"
        );
    }
}

/// In parallel the rows are swept in one block per thread, and the rows with a neighbour
/// j < i in an earlier block are finished after all blocks: with the blocks cut at different
/// rows (2 and 3 threads) the pass still agrees with the gather pass.
#[test]
fn symmetric_pass_swept_in_blocks_agrees_with_the_gather_pass() {
    for threads in [2, 3] {
        in_pool_at_64(threads, |scheme, x| {
            let (symmetric, gather) = both_passes(scheme, x);
            let n = scheme.moving();
            assert_agree(&symmetric, &gather, &[2 * n..4 * n, 4 * n..5 * n]);
        });
    }
}

/// `SphScheme::interacting_pairs` (the pair count the benchmarks report) is the number of
/// ordered pairs closer than the support that an all-pairs search finds, minimum images
/// included, on a perturbed 16² Taylor–Green set.
#[test]
fn interacting_pairs_are_the_all_pairs_count() {
    let text = TAYLOR_GREEN.replace("particle_shifting = 0.5\n", "");
    let scene = scene(
        &text,
        &[
            "scheme.resolution=16",
            "scheme.smoothing_length.fixed=0.0625",
        ],
    );
    let mut scheme = build_scheme::<2>(&scene).unwrap();
    let x = perturbed(&scheme, 1.0 / 16.0);
    let mut dxdt = vec![0.0; x.len()];
    scheme.rhs(0.0, &x, &mut dxdt);
    let n = scheme.moving();
    let reach = 3.0 * 0.0625;
    let image = |d: f64| d - d.round();
    let mut expected = 0;
    for i in 0..n {
        for j in 0..n {
            let dx = [
                image(x[2 * i] - x[2 * j]),
                image(x[2 * i + 1] - x[2 * j + 1]),
            ];
            if i != j && dx[0] * dx[0] + dx[1] * dx[1] < reach * reach {
                expected += 1;
            }
        }
    }
    // About the 24 lattice neighbours within 3Δx per particle.
    assert!((20 * n..28 * n).contains(&expected), "{expected}");
    assert_eq!(scheme.interacting_pairs(&x), expected);
}
