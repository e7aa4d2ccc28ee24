//! The kinetic particle method as a scheme: conservation of the projection, thread-count
//! independence, the free molecular limit against its exact solution and the Euler limit
//! against the exact Riemann solution (seed sec. 4).

use pmol::euler::{IdealGas, Primitive};
use pmol::exact::riemann::RiemannProblem;
use pmol::kernel::KernelKind;
use pmol::scheme::kpm::free_molecular::FreeMolecularRiemann;
use pmol::scheme::kpm::{
    Collisions, Equilibrium, Interpolation, KpmBoundary, KpmConfig, KpmScheme,
};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, RunConfig, SemiDiscreteSystem, StepControl};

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

fn sod(x: f64) -> Primitive<1> {
    if x < 0.5 {
        LEFT
    } else {
        RIGHT
    }
}

fn config(particles: usize, equilibrium: Equilibrium, collisions: Collisions) -> KpmConfig {
    KpmConfig {
        lo: 0.0,
        hi: 1.0,
        resolution: 100,
        particles,
        gamma: 1.4,
        velocity_components: 1,
        equilibrium,
        collisions,
        interpolation: Interpolation::Cells,
        // t_end·(|u| + 5√T) = 0.2·5 = 1 for the left state: 100 cells.
        boundary: KpmBoundary::Transmissive { buffer_cells: 100 },
        seed: 12345,
    }
}

fn run_to(scheme: &mut KpmScheme, x: &mut [f64], t_end: f64, courant: f64) {
    let cfg = RunConfig::new(
        Method::ModifiedEuler,
        StepControl::Cfl { courant },
        0.0,
        t_end,
    );
    run(scheme, x, &cfg, &mut ()).unwrap();
}

fn relative(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// One projection (and one BGK step) changes mass, momentum and energy by round-off only:
/// the moment matching of `sampling.rs` reproduces every cell's sums. The bound 1e-13 relative
/// to the total energy covers the rounding of sums over 2·10⁴ particles (≈ n·ε/10 in practice).
#[test]
fn projection_conserves_mass_momentum_and_energy_to_round_off() {
    let cases = [
        (
            Equilibrium::Maxwellian,
            Collisions::Projection,
            Interpolation::Cells,
            KpmBoundary::Periodic,
            1.4,
        ),
        (
            Equilibrium::Kaniel,
            Collisions::Projection,
            Interpolation::Kernel(KernelKind::CubicSpline),
            KpmBoundary::Periodic,
            1.4,
        ),
        (
            Equilibrium::ThreeDelta,
            Collisions::Bgk { knudsen: 1e-3 },
            Interpolation::Cells,
            KpmBoundary::Transmissive { buffer_cells: 10 },
            3.0,
        ),
        (
            Equilibrium::ThreeDelta,
            Collisions::Projection,
            Interpolation::Kernel(KernelKind::WendlandC2),
            KpmBoundary::Periodic,
            3.0,
        ),
    ];
    for (equilibrium, collisions, interpolation, boundary, gamma) in cases {
        let mut c = config(20_000, equilibrium, collisions);
        c.interpolation = interpolation;
        c.boundary = boundary;
        c.gamma = gamma;
        let (mut scheme, mut x) = KpmScheme::new(c, sod).unwrap();
        // Give the gas a mean flow so that momentum is not trivially zero.
        let n = c.particles;
        for v in &mut x[n..2 * n] {
            *v += 0.7;
        }
        let before = scheme.totals(&x);
        // Move the particles without the boundary (which is tested on its own), then project.
        let dt = 0.5 * scheme.stable_step(0.0, &x).unwrap().dt;
        let mut dxdt = vec![0.0; x.len()];
        scheme.rhs(0.0, &x, &mut dxdt);
        for (xi, d) in x[..n].iter_mut().zip(&dxdt[..n]) {
            *xi += dt * d;
        }
        let moved: Vec<f64> = x.clone();
        let after_step = scheme.after_step(dt, dt, &mut x).unwrap();
        assert!(after_step.state_modified);
        assert_ne!(moved[n..], x[n..], "velocities were resampled");
        let after = scheme.totals(&x);
        let scale = before.energy;
        let label = format!(
            "{equilibrium} {} {} γ={gamma}",
            collisions.name(),
            interpolation.name()
        );
        assert!(
            relative(after.mass, before.mass, before.mass) < 1e-14,
            "{label} mass"
        );
        assert!(
            relative(after.momentum[0], before.momentum[0], scale) < 1e-13,
            "{label} momentum {} vs {}",
            after.momentum[0],
            before.momentum[0]
        );
        assert!(
            relative(after.energy, before.energy, scale) < 1e-13,
            "{label} energy {} vs {}",
            after.energy,
            before.energy
        );
    }
}

/// The same seed gives the same bits on 1 and 2 rayon threads (counter-based random numbers,
/// sums in a fixed order), for the projection with kernel interpolation and for BGK.
#[test]
fn same_seed_same_bits_on_one_and_two_threads() {
    for (collisions, interpolation) in [
        (
            Collisions::Projection,
            Interpolation::Kernel(KernelKind::CubicSpline),
        ),
        (Collisions::Bgk { knudsen: 1e-2 }, Interpolation::Cells),
    ] {
        let result = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut c = config(10_000, Equilibrium::Maxwellian, collisions);
                c.interpolation = interpolation;
                let (mut scheme, mut x) = KpmScheme::new(c, sod).unwrap();
                run_to(&mut scheme, &mut x, 0.05, 1.0);
                x
            })
        };
        let (one, two) = (result(1), result(2));
        assert!(
            one.iter()
                .zip(&two)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{}: results differ between 1 and 2 threads",
            collisions.name()
        );
        // A different seed gives a different result (the seed is used).
        let mut c = config(10_000, Equilibrium::Maxwellian, collisions);
        c.interpolation = interpolation;
        c.seed += 1;
        let (_, x_other) = KpmScheme::new(c, sod).unwrap();
        let (_, x_same) =
            KpmScheme::new(config(10_000, Equilibrium::Maxwellian, collisions), sod).unwrap();
        assert_ne!(x_other, x_same);
    }
}

/// Error bound of the L1 norm of a cell density histogram: with nᵢ the particle count of cell
/// i, Var(nᵢ) ≤ E(nᵢ) (a sum of independent indicators), so σᵢ ≤ √(ρᵢ m/Δx) for ρ = nm/Δx;
/// E|ρᵢ − ρ̄ᵢ| ≤ √(2/π) σᵢ and the L1 sum fluctuates by at most (Σ Δx² σᵢ²)^{1/2}, of which the
/// bound allows 4.
fn statistical_l1_bound(exact: &[f64], mass: f64, dx: f64) -> f64 {
    let sigma: Vec<f64> = exact.iter().map(|r| (r * mass / dx).sqrt()).collect();
    let mean: f64 = sigma.iter().map(|s| dx * s).sum::<f64>() * (2.0 / std::f64::consts::PI).sqrt();
    let spread = sigma.iter().map(|s| (dx * s).powi(2)).sum::<f64>().sqrt();
    mean + 4.0 * spread
}

/// Collisionless Sod from Maxwellian states against the exact free molecular solution
/// (`free_molecular.rs`, cell averages): the L1 error of the cell densities is within the
/// statistical bound for 2·10⁵ particles.
#[test]
fn free_molecular_sod_matches_the_erfc_solution_within_the_statistical_bound() {
    let c = config(200_000, Equilibrium::Maxwellian, Collisions::None);
    let (mut scheme, mut x) = KpmScheme::new(c, sod).unwrap();
    let t = 0.2;
    run_to(&mut scheme, &mut x, t, 1.0);
    let fields = scheme.fields(&x);
    let exact = FreeMolecularRiemann {
        x0: 0.5,
        left: LEFT,
        right: RIGHT,
    };
    let dx = fields.volume[0];
    let averages: Vec<f64> = fields
        .position
        .iter()
        .map(|&xc| exact.cell_average(xc - 0.5 * dx, xc + 0.5 * dx, t))
        .collect();
    let l1: f64 = fields
        .rho
        .iter()
        .zip(&averages)
        .map(|(r, e)| dx * (r - e).abs())
        .sum();
    let bound = statistical_l1_bound(&averages, scheme.particle_mass(), dx);
    println!("free molecular Sod, 2e5 particles: L1 = {l1:.4e}, statistical bound {bound:.4e}");
    assert!(l1 < bound, "L1 = {l1}, bound = {bound}");
    // The expected error alone (without the 4σ allowance) is of the same size: the bound is
    // not loose by orders of magnitude.
    assert!(l1 > 0.2 * bound);
}

fn euler_limit_l1(particles: usize, equilibrium: Equilibrium) -> f64 {
    euler_limit_l1_with(particles, equilibrium, Interpolation::Cells)
}

fn euler_limit_l1_with(
    particles: usize,
    equilibrium: Equilibrium,
    interpolation: Interpolation,
) -> f64 {
    let mut c = config(particles, equilibrium, Collisions::Projection);
    c.interpolation = interpolation;
    let (mut scheme, mut x) = KpmScheme::new(c, sod).unwrap();
    run_to(&mut scheme, &mut x, 0.2, 1.0);
    let solution = RiemannProblem::new(LEFT, RIGHT, IdealGas::new(1.4))
        .solve()
        .unwrap();
    let fields = scheme.fields(&x);
    fields
        .position
        .iter()
        .zip(&fields.rho)
        .zip(&fields.volume)
        .map(|((&xc, &r), &v)| v * (r - solution.sample((xc - 0.5) / 0.2).rho).abs())
        .sum()
}

/// Euler limit (projection after every step), Sod at t = 0.2, 100 cells per unit length:
/// L1(ρ) decreases from 10⁴ to 10⁵ particles for every shape. The values are regression pins of
/// this seed (relative tolerance 1e-9: the run is deterministic); the measured numbers are
/// printed and reported in `scenes/README.md`.
#[test]
fn euler_limit_sod_error_decreases_with_particle_number() {
    for (shape, pins) in [
        (
            Equilibrium::Maxwellian,
            [5.883459859413814e-2, 2.765426654113669e-2],
        ),
        (
            Equilibrium::Kaniel,
            [5.819233691663066e-2, 2.934281566225487e-2],
        ),
        (
            Equilibrium::ThreeDelta,
            [8.178940285596197e-2, 3.00073791091851e-2],
        ),
    ] {
        let coarse = euler_limit_l1(10_000, shape);
        let fine = euler_limit_l1(100_000, shape);
        println!("Euler-limit Sod, {shape}: L1(1e4) = {coarse:.6e}, L1(1e5) = {fine:.6e}");
        assert!(fine < coarse, "{shape}: {fine} !< {coarse}");
        for (measured, pin) in [coarse, fine].into_iter().zip(pins) {
            assert!(
                (measured - pin).abs() <= 1e-9 * pin,
                "{shape}: {measured:.17e} vs pin {pin}"
            );
        }
    }
}

/// Kernel interpolation (seed eq. 4.4, cubic spline, h = Δx) lets each particle draw from the
/// equilibrium at its own position, which keeps sub-cell gradients: at 10⁵ particles its L1(ρ)
/// is below that of cell sums for the same seed. Regression pin as above.
#[test]
fn kernel_interpolation_is_less_diffusive_than_cell_sums() {
    let kernel = euler_limit_l1_with(
        100_000,
        Equilibrium::Maxwellian,
        Interpolation::Kernel(KernelKind::CubicSpline),
    );
    let cells = euler_limit_l1(100_000, Equilibrium::Maxwellian);
    println!("Euler-limit Sod, maxwellian, 1e5: L1 kernel = {kernel:.6e}, cells = {cells:.6e}");
    assert!(kernel < cells, "{kernel} !< {cells}");
    let pin = 2.124731230601718e-2;
    assert!(
        (kernel - pin).abs() <= 1e-9 * pin,
        "{kernel:.17e} vs pin {pin}"
    );
}
