//! Knudsen sweep (issue 6): Sod at t = 0.2 moves from the free molecular solution to the Euler
//! solution as ε = physics.knudsen decreases, with BGK and with DSMC collisions.

use pmol::euler::{IdealGas, Primitive};
use pmol::exact::riemann::RiemannProblem;
use pmol::scheme::kpm::dsmc::Molecule;
use pmol::scheme::kpm::free_molecular::FreeMolecularRiemann;
use pmol::scheme::kpm::{
    Collisions, Equilibrium, Interpolation, KpmBoundary, KpmConfig, KpmScheme,
};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, RunConfig, StepControl};

const LEFT: Primitive<1> = Primitive {
    rho: 1.0,
    velocity: [0.0],
    p: 1.0,
};
const RIGHT: Primitive<1> = Primitive {
    rho: 0.125,
    velocity: [0.0],
    p: 0.1,
};

/// (L1 against Euler, L1 against free molecular) of Sod at t = 0.2, 100 cells per unit length.
fn distances(
    particles: usize,
    gamma: f64,
    velocity_components: usize,
    collisions: Collisions,
) -> (f64, f64) {
    let config = KpmConfig {
        lo: 0.0,
        hi: 1.0,
        resolution: 100,
        particles,
        gamma,
        velocity_components,
        equilibrium: Equilibrium::Maxwellian,
        collisions,
        interpolation: Interpolation::Cells,
        boundary: KpmBoundary::Transmissive { buffer_cells: 100 },
        seed: 2026,
    };
    let sod = |x: f64| if x < 0.5 { LEFT } else { RIGHT };
    let (mut scheme, mut x) = KpmScheme::new(config, sod).unwrap();
    let t = 0.2;
    let cfg = RunConfig::new(
        Method::ModifiedEuler,
        StepControl::Cfl { courant: 1.0 },
        0.0,
        t,
    );
    run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
    let euler = RiemannProblem::new(LEFT, RIGHT, IdealGas::new(gamma))
        .solve()
        .unwrap();
    let free = FreeMolecularRiemann {
        x0: 0.5,
        left: LEFT,
        right: RIGHT,
    };
    let f = scheme.fields(&x);
    let dx = f.volume[0];
    let (mut to_euler, mut to_free) = (0.0, 0.0);
    for (&xc, &r) in f.position.iter().zip(&f.rho) {
        to_euler += dx * (r - euler.sample((xc - 0.5) / t).rho).abs();
        to_free += dx * (r - free.cell_average(xc - 0.5 * dx, xc + 0.5 * dx, t)).abs();
    }
    (to_euler, to_free)
}

/// Each step of the coarse sweep must move the distance by more than `MARGIN`: five times the
/// seed-to-seed standard deviation of the Euler-limit L1 at 10⁵ particles (about 1e-3 from the
/// seeds 1, 2, 3 of `scenes/sod_kpm.toml`, `scenes/README.md`), so that the ordering is not an
/// accident of the seed.
const MARGIN: f64 = 5e-3;

fn assert_monotone(label: &str, sweep: &[(f64, (f64, f64))]) {
    for pair in sweep.windows(2) {
        let ((k0, (e0, f0)), (k1, (e1, f1))) = (pair[0], pair[1]);
        assert!(
            e1 < e0 - MARGIN,
            "{label}: L1 to Euler does not decrease from ε = {k0} ({e0}) to {k1} ({e1})"
        );
        assert!(
            f1 > f0 + MARGIN,
            "{label}: L1 to free molecular does not increase from ε = {k0} ({f0}) to {k1} ({f1})"
        );
    }
}

/// BGK, γ = 1.4, 10⁵ particles, ε = 1, 10⁻², 10⁻⁴: L1 to the Euler solution decreases and L1
/// to the free molecular solution increases (each by more than `MARGIN`).
#[test]
fn bgk_sweep_moves_from_free_molecular_to_euler() {
    let sweep: Vec<(f64, (f64, f64))> = [1.0, 1e-2, 1e-4]
        .into_iter()
        .map(|k| {
            (
                k,
                distances(100_000, 1.4, 1, Collisions::Bgk { knudsen: k }),
            )
        })
        .collect();
    println!("BGK sweep (ε, L1 to Euler, L1 to free molecular): {sweep:?}");
    assert_monotone("bgk", &sweep);
}

/// DSMC (hard spheres, 3 velocity components, γ = 5/3), 3·10⁴ particles, ε = 1 and 10⁻³ (the
/// mean free path at ρ = 1, T = 1, the left state): the same ordering. Measured (seed 2026):
/// ε = 1, 10⁻², 10⁻³, 10⁻⁴ give L1 to Euler 6.35e-2, 5.78e-2, 5.40e-2, 4.94e-2 and to free
/// molecular 3.31e-2, 4.83e-2, 5.97e-2, 5.81e-2; the steps between neighbouring decades are
/// below `MARGIN` at this particle number, and ε = 10⁻⁴ costs 10⁸ collisions (30 s), so the
/// test takes the two ends of the affordable range.
#[test]
fn dsmc_sweep_moves_from_free_molecular_to_euler() {
    let sweep: Vec<(f64, (f64, f64))> = [1.0, 1e-3]
        .into_iter()
        .map(|k| {
            let collisions = Collisions::Dsmc {
                knudsen: k,
                molecule: Molecule::HardSphere,
            };
            (k, distances(30_000, 5.0 / 3.0, 3, collisions))
        })
        .collect();
    println!("DSMC sweep (ε, L1 to Euler, L1 to free molecular): {sweep:?}");
    assert_monotone("dsmc", &sweep);
}
