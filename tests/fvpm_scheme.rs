//! Integration tests of the finite-volume particle method (seed sec. 3, eqs. 3.3–3.5),
//! `pmol::scheme::fvpm`, advanced by `pmol_integrators`.

use pmol::euler::{IdealGas, Primitive};
use pmol::exact::riemann::RiemannProblem;
use pmol::flux::Flux;
use pmol::kernel::KernelKind;
use pmol::norms::error_norms;
use pmol::reconstruction::Reconstruction;
use pmol::scheme::fv::{self, FvConfig, FvScheme};
use pmol::scheme::fvpm::{
    test_function_values, Boundary, FvpmConfig, FvpmScheme, Motion, MovingTerm, TestFunction,
    STRIDE,
};
use pmol::scheme::Scheme;
use pmol::scheme::Totals;
use pmol_integrators::{run, Method, RunConfig, SemiDiscreteSystem, StepControl};

const GAMMA: f64 = 1.4;
const AIR: IdealGas = IdealGas { gamma: GAMMA };
const CUBIC: TestFunction = TestFunction::Kernel(KernelKind::CubicSpline);

fn state(rho: f64, u: f64, p: f64) -> Primitive<1> {
    Primitive {
        rho,
        velocity: [u],
        p,
    }
}

fn sod(x: f64) -> Primitive<1> {
    if x < 0.5 {
        state(1.0, 0.0, 1.0)
    } else {
        state(0.125, 0.0, 0.1)
    }
}

/// A lattice of `n` particles on [0, 1] with every position moved by up to ±`amplitude`·Δx
/// (a fixed pseudo-random pattern), so that the geometry is not that of a grid.
fn perturbed_lattice(n: usize, amplitude: f64) -> Vec<f64> {
    let dx = 1.0 / n as f64;
    let mut seed = 0x9e3779b97f4a7c15_u64;
    (0..n)
        .map(|i| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let unit = (seed >> 11) as f64 / (1u64 << 53) as f64;
            (i as f64 + 0.5 + amplitude * (2.0 * unit - 1.0)) * dx
        })
        .collect()
}

fn config(n: usize, boundary: Boundary, shape: TestFunction, motion: Motion) -> FvpmConfig {
    let mut config = FvpmConfig::new(n, 0.0, 1.0, boundary, GAMMA).unwrap();
    config.shape = shape;
    config.motion = motion;
    config
}

/// Top-hats of width 1.8 Δx, so that they overlap and still cover the line when the lattice is
/// perturbed; other shapes keep h = Δx.
fn overlapping(mut config: FvpmConfig) -> FvpmConfig {
    if config.shape == TestFunction::TopHat {
        config.smoothing_factor = 1.8;
    }
    config
}

/// L1(ρ) against the exact Sod solution at t, weighted by the particle volumes.
fn sod_l1(scheme: &FvpmScheme, x: &[f64], t: f64) -> f64 {
    let solution = RiemannProblem::new(sod(0.0), sod(1.0), AIR)
        .solve()
        .unwrap();
    let fields = scheme.fields(x);
    let exact: Vec<f64> = fields
        .position
        .iter()
        .map(|&x| solution.sample((x - 0.5) / t).rho)
        .collect();
    error_norms(&fields.volume, &fields.rho, &exact).unwrap().l1
}

fn run_sod(shape: TestFunction, motion: Motion, n: usize) -> f64 {
    let mut scheme = FvpmScheme::new(config(n, Boundary::Transmissive, shape, motion)).unwrap();
    let mut x = scheme.initial_state(sod).unwrap();
    let cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.8 }, 0.0, 0.2);
    run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
    sod_l1(&scheme, &x, 0.2)
}

const SHAPES: [TestFunction; 4] = [
    TestFunction::TopHat,
    CUBIC,
    TestFunction::Kernel(KernelKind::WendlandC4),
    TestFunction::Kernel(KernelKind::Gaussian),
];

/// Σ_j β_ij per particle, from the neighbour rows of the scheme's geometry.
fn row_sums(scheme: &FvpmScheme) -> Vec<f64> {
    let list = scheme.neighbor_list();
    (0..list.len())
        .map(|i| {
            (list.offsets()[i]..list.offsets()[i + 1])
                .map(|s| scheme.geometry().beta()[s])
                .sum()
        })
        .collect()
}

#[test]
fn test_functions_are_a_partition_of_unity() {
    let centres = perturbed_lattice(50, 0.3);
    for shape in SHAPES {
        let h =
            overlapping(config(50, Boundary::Periodic, shape, Motion::Fixed)).smoothing_length();
        let mut psi = vec![0.0; centres.len()];
        for k in 0..997 {
            let x = 0.02 + 0.96 * k as f64 / 996.0;
            test_function_values(shape, h, &centres, x, &mut psi);
            let sum: f64 = psi.iter().sum();
            assert!((sum - 1.0).abs() < 1e-15, "{shape:?} x = {x}: Σ Ψ = {sum}");
        }
    }
}

#[test]
fn volumes_sum_to_the_domain_length() {
    for shape in SHAPES {
        for boundary in [Boundary::Periodic, Boundary::Transmissive] {
            let scheme = FvpmScheme::with_positions(
                overlapping(config(64, boundary, shape, Motion::Fixed)),
                perturbed_lattice(64, 0.3),
            )
            .unwrap();
            let total: f64 = scheme.geometry().volume().iter().sum();
            assert!(
                (total - 1.0).abs() < 1e-14,
                "{shape:?} {boundary:?}: Σ V = {total}"
            );
            assert!(scheme.geometry().volume().iter().all(|&v| v > 0.0));
        }
    }
}

/// β is antisymmetric (conservation) and its rows sum to zero for interior particles and on a
/// periodic domain, and to Ψ_i(lo) − Ψ_i(hi) at the ends: free-stream preservation.
#[test]
fn geometry_row_sums_vanish_and_beta_is_antisymmetric() {
    for shape in SHAPES {
        for boundary in [Boundary::Periodic, Boundary::Transmissive] {
            let scheme = FvpmScheme::with_positions(
                overlapping(config(64, boundary, shape, Motion::Fixed)),
                perturbed_lattice(64, 0.3),
            )
            .unwrap();
            let geometry = scheme.geometry();
            for (s, &t) in geometry.transpose().iter().enumerate() {
                assert_eq!(geometry.beta()[s], -geometry.beta()[t], "{shape:?}");
            }
            let mut worst = 0.0_f64;
            for (i, sum) in row_sums(&scheme).into_iter().enumerate() {
                let exact = geometry.boundary_lo()[i] - geometry.boundary_hi()[i];
                worst = worst.max((sum - exact).abs());
            }
            assert!(
                worst < 1e-13,
                "{shape:?} {boundary:?}: row-sum defect {worst:e}"
            );
            let interior_boundary_weight: f64 = (8..56)
                .map(|i| geometry.boundary_lo()[i] + geometry.boundary_hi()[i])
                .sum();
            assert_eq!(interior_boundary_weight, 0.0);
        }
    }
}

/// Top-hats of width Δx on the lattice: β_{i,i+1} = 1, γ_{i,i+1} = ½, V_i = Δx (the grid).
#[test]
fn top_hat_lattice_coefficients_are_the_grid_faces() {
    let scheme = FvpmScheme::new(config(
        10,
        Boundary::Transmissive,
        TestFunction::TopHat,
        Motion::Fixed,
    ))
    .unwrap();
    let (list, geometry) = (scheme.neighbor_list(), scheme.geometry());
    for i in 0..10 {
        assert!((geometry.volume()[i] - 0.1).abs() < 1e-16);
        for s in list.offsets()[i]..list.offsets()[i + 1] {
            let j = list.neighbors()[s] as i64;
            let (gamma, beta) = match j - i as i64 {
                1 => (0.5, 1.0),
                -1 => (-0.5, -1.0),
                _ => (0.0, 0.0),
            };
            assert!((geometry.gamma()[s] - gamma).abs() < 1e-15, "{i} {j}");
            assert!((geometry.beta()[s] - beta).abs() < 1e-15, "{i} {j}");
        }
    }
    assert_eq!(geometry.boundary_lo()[0], 1.0);
    assert_eq!(geometry.boundary_hi()[9], 1.0);
}

fn max_deviation(scheme: &FvpmScheme, x: &[f64], w: Primitive<1>) -> f64 {
    let fields = scheme.fields(x);
    let mut worst = 0.0_f64;
    for i in 0..fields.len() {
        worst = worst
            .max((fields.rho[i] - w.rho).abs())
            .max((fields.velocity[i] - w.velocity[0]).abs())
            .max((fields.p[i] - w.p).abs());
    }
    worst
}

#[test]
fn uniform_flow_stays_uniform_with_fixed_and_moving_particles() {
    let w = state(1.3, 0.7, 2.0);
    for motion in [
        Motion::Fixed,
        Motion::Lagrangian,
        Motion::Ale { blend: 0.5 },
    ] {
        for term in [
            MovingTerm::Seed,
            MovingTerm::Upwind,
            MovingTerm::RelativeFlux,
        ] {
            for boundary in [Boundary::Periodic, Boundary::Transmissive] {
                let mut cfg = config(60, boundary, CUBIC, motion);
                cfg.moving_term = term;
                let mut scheme =
                    FvpmScheme::with_positions(cfg, perturbed_lattice(60, 0.3)).unwrap();
                let mut x = scheme.initial_state(|_| w).unwrap();
                // With moving particles the transmissive ends follow the end particles
                // (`boundary.rs`), 0.07 (7 Δx) in this run: their fluxes and the volume
                // equation's end terms keep the state uniform as well.
                let run_cfg =
                    RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.8 }, 0.0, 0.1);
                run(&mut scheme, &mut x, &run_cfg, &mut ()).unwrap();
                let deviation = max_deviation(&scheme, &x, w);
                assert!(
                    deviation < 1e-13,
                    "{motion:?} {term:?} {boundary:?}: deviation {deviation:e}"
                );
            }
        }
    }
}

/// The seed's claim (sec. 3): fixed particles, top-hat test functions on a uniform lattice ⇒
/// the grid finite-volume scheme with the same flux. Both run Sod under RK4 with the same dt.
#[test]
fn fixed_top_hat_particles_reproduce_the_grid_scheme() {
    for flux in [Flux::VanLeer, Flux::Hllc] {
        let n = 100;
        let mut cfg = config(
            n,
            Boundary::Transmissive,
            TestFunction::TopHat,
            Motion::Fixed,
        );
        cfg.flux = flux;
        let mut particles = FvpmScheme::new(cfg).unwrap();
        let mut xp = particles.initial_state(sod).unwrap();
        let grid_cfg = FvConfig::new(
            [n],
            [0.0],
            [1.0],
            [fv::Boundary::Transmissive],
            GAMMA,
            flux,
            Reconstruction::FirstOrder,
        )
        .unwrap();
        let mut grid = FvScheme::new(grid_cfg).unwrap();
        let mut xg = grid.initial_state(|c| sod(c[0])).unwrap();
        let control = StepControl::Fixed { dt: 1e-3 };
        run(
            &mut particles,
            &mut xp,
            &RunConfig::new(Method::Rk4, control, 0.0, 0.2),
            &mut (),
        )
        .unwrap();
        run(
            &mut grid,
            &mut xg,
            &RunConfig::new(Method::Rk4, control, 0.0, 0.2),
            &mut (),
        )
        .unwrap();
        let mut worst = 0.0_f64;
        for i in 0..n {
            let volume = xp[i * STRIDE + 1];
            for k in 0..3 {
                worst = worst.max((xp[i * STRIDE + 2 + k] / volume - xg[i * 3 + k]).abs());
            }
        }
        assert!(worst < 1e-12, "{flux:?}: max |Φ_fvpm − Φ_fv| = {worst:e}");
    }
}

/// Sod, 400 particles, t = 0.2, van Leer, no artificial viscosity, h = Δx (the default):
/// regression pins of the measured L1(ρ) (tolerance 1 % relative). With h = Δx neither the
/// fixed target 1.0e-2 nor the Lagrangian 6.5e-3 is met; h = 0.75 Δx meets the fixed one
/// (`tests/fvpm_accuracy.rs`, the table in `pmol::scheme::fvpm`).
#[test]
fn sod_400_particles_error_pins() {
    let fixed = run_sod(CUBIC, Motion::Fixed, 400);
    let lagrangian = run_sod(CUBIC, Motion::Lagrangian, 400);
    println!("Sod 400 van Leer: fixed cubic spline L1 = {fixed:.4e}, Lagrangian {lagrangian:.4e}");
    assert!(
        (fixed / FIXED_SOD_L1 - 1.0).abs() < 0.01,
        "fixed L1 = {fixed:e}"
    );
    assert!(
        (lagrangian / LAGRANGIAN_SOD_L1 - 1.0).abs() < 0.01,
        "Lagrangian L1 = {lagrangian:e}"
    );
}

/// Measured on 2026-12-13 (RK4, Courant 0.8 of `stable_step`, h = Δx, 4 Gauss points).
const FIXED_SOD_L1: f64 = 1.0550e-2;
const LAGRANGIAN_SOD_L1: f64 = 1.1780e-2;

/// The seed's own motion term (central) breaks down on Sod with Lagrangian particles, at any
/// Courant number: the reason the donor-cell form is the default (`motion.rs`).
#[test]
fn seed_motion_term_fails_on_lagrangian_sod() {
    for courant in [0.8, 0.2] {
        let mut cfg = config(100, Boundary::Transmissive, CUBIC, Motion::Lagrangian);
        cfg.moving_term = MovingTerm::Seed;
        let mut scheme = FvpmScheme::new(cfg).unwrap();
        let mut x = scheme.initial_state(sod).unwrap();
        let run_cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant }, 0.0, 0.2);
        let error = run(&mut scheme, &mut x, &run_cfg, &mut ()).unwrap_err();
        assert!(error.to_string().contains("pressure"), "{error}");
    }
}

fn totals_difference(a: &Totals, b: &Totals) -> f64 {
    (a.mass - b.mass)
        .abs()
        .max((a.momentum[0] - b.momentum[0]).abs())
        .max((a.energy - b.energy).abs())
}

/// Periodic domain, non-uniform data, moving particles: mass, momentum and energy to round-off.
#[test]
fn periodic_runs_conserve_to_round_off() {
    let wave = |x: f64| {
        let s = (2.0 * std::f64::consts::PI * x).sin();
        state(1.0 + 0.5 * s, 0.3 + 0.2 * s, 1.0 + 0.4 * s)
    };
    for motion in [Motion::Fixed, Motion::Lagrangian] {
        for shape in [CUBIC, TestFunction::TopHat] {
            let mut scheme = FvpmScheme::with_positions(
                overlapping(config(80, Boundary::Periodic, shape, motion)),
                perturbed_lattice(80, 0.2),
            )
            .unwrap();
            let mut x = scheme.initial_state(wave).unwrap();
            let before = scheme.totals(&x);
            let run_cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.8 }, 0.0, 0.3);
            run(&mut scheme, &mut x, &run_cfg, &mut ()).unwrap();
            let drift = totals_difference(&before, &scheme.totals(&x));
            assert!(drift < 1e-13, "{motion:?} {shape:?}: drift {drift:e}");
        }
    }
}

/// diffsol's BDF with the particle-graph sparsity (moving particles, pattern rebuilt with the
/// neighbour list) agrees with RK4 on a periodic smooth problem and conserves.
#[test]
fn runs_under_bdf() {
    let wave = |x: f64| {
        let s = (2.0 * std::f64::consts::PI * x).sin();
        state(1.0 + 0.2 * s, 0.5, 1.0)
    };
    let mut results = Vec::new();
    for method in [Method::Bdf, Method::Rk4] {
        let mut scheme =
            FvpmScheme::new(config(40, Boundary::Periodic, CUBIC, Motion::Lagrangian)).unwrap();
        assert!(scheme.sparsity().is_some());
        let mut x = scheme.initial_state(wave).unwrap();
        let before = scheme.totals(&x);
        let control = match method {
            Method::Bdf => StepControl::Adaptive {
                rtol: 1e-8,
                atol: 1e-10,
                initial_dt: None,
            },
            _ => StepControl::Cfl { courant: 0.4 },
        };
        run(
            &mut scheme,
            &mut x,
            &RunConfig::new(method, control, 0.0, 0.1),
            &mut (),
        )
        .unwrap();
        assert!(totals_difference(&before, &scheme.totals(&x)) < 1e-10);
        results.push(scheme.fields(&x).rho);
    }
    let gap = results[0]
        .iter()
        .zip(&results[1])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap < 1e-5, "BDF vs RK4: max |Δρ| = {gap:e}");
}

/// How the quadrature order affects the solution: Sod (fixed, cubic spline, 200 particles)
/// with 1…4 Gauss points per piece against 8 points.
#[test]
fn quadrature_order_convergence_of_the_solution() {
    let solve = |points: usize| {
        let mut cfg = config(200, Boundary::Transmissive, CUBIC, Motion::Fixed);
        cfg.gauss_points = points;
        let mut scheme = FvpmScheme::new(cfg).unwrap();
        let mut x = scheme.initial_state(sod).unwrap();
        let run_cfg = RunConfig::new(Method::Rk4, StepControl::Fixed { dt: 1e-3 }, 0.0, 0.2);
        run(&mut scheme, &mut x, &run_cfg, &mut ()).unwrap();
        scheme.fields(&x).rho
    };
    let reference = solve(8);
    let mut gaps = Vec::new();
    for points in 1..=4 {
        let rho = solve(points);
        let gap = rho
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("{points} Gauss points: max |ρ − ρ(8 points)| = {gap:.3e}");
        gaps.push(gap);
    }
    // The cubic spline is a cubic on each piece and 1/σ² is smooth: the error falls with n.
    assert!(gaps.windows(2).all(|w| w[1] < w[0]), "{gaps:?}");
}
