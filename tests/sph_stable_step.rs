//! The SPH stable step (`src/scheme/sph/timestep.rs`) against its three formulas evaluated
//! here from the outside, on a 1D periodic gas with a compressive velocity field (so that the
//! artificial viscosity's μ_ij of seed eq. 2.12 is active):
//!
//! ```text
//!     cfl:      dt = min_i h / (c_i + 1.2 (α c_i + β max_j h |μ_ij|))   (approaching pairs)
//!     force:    dt = min_i √(h / |a_i|)
//!     viscous:  dt = h² / ν
//! ```
//!
//! with c_i from the fields (ideal gas: c² = γ P/ρ), the pairs found by an all-pairs search
//! with the minimum image, and a_i read from the right-hand side. Each regime is made the
//! limiting one in turn, and the name must follow.

use pmol::euler::Primitive;
use pmol::kernel::{Kernel, KernelKind};
use pmol::scheme::sph::{
    ArtificialViscosity, DensityMethod, EquationOfState, ParticleSet, SmoothingLength, SphConfig,
    SphScheme,
};
use pmol::scheme::Scheme;
use pmol_integrators::SemiDiscreteSystem;

const N: usize = 64;
const H: f64 = 1.3 / N as f64;
const GAMMA: f64 = 1.4;

/// v(x) = −A sin(2π x): the gas converges on x = 0 (and diverges from x = ½).
fn gas(amplitude: f64, gravity: Option<f64>, nu: Option<f64>) -> (SphScheme<1>, Vec<f64>) {
    let set = ParticleSet::lattice([0.0], [1.0], N, [false], 0.0, |x: &[f64; 1]| Primitive {
        rho: 1.0,
        velocity: [-amplitude * (2.0 * std::f64::consts::PI * x[0]).sin()],
        p: 1.0,
    });
    let config = SphConfig::new(
        [0.0],
        [1.0],
        [true],
        KernelKind::CubicSpline,
        DensityMethod::Summation,
        EquationOfState::IdealGas { gamma: GAMMA },
        SmoothingLength::Fixed(H),
    )
    .unwrap()
    .with_artificial_viscosity(Some(ArtificialViscosity::GAS_DYNAMICS))
    .with_gravity(gravity.map(|g| [g]))
    .with_viscosity(nu);
    let scheme = SphScheme::new(config, set).unwrap();
    let x = scheme.initial_state();
    (scheme, x)
}

/// The three bounds, evaluated from the fields, an all-pairs search and F.
fn expected_bounds(scheme: &mut SphScheme<1>, x: &[f64], nu: Option<f64>) -> [f64; 3] {
    let fields = scheme.fields(x);
    let av = ArtificialViscosity::GAS_DYNAMICS;
    let reach = KernelKind::CubicSpline.support() * H;
    let mut cfl = f64::INFINITY;
    for i in 0..N {
        let c = (GAMMA * fields.p[i] / fields.rho[i]).sqrt();
        let mut max_mu: f64 = 0.0;
        for j in (0..N).filter(|&j| j != i) {
            let dx = fields.position[i] - fields.position[j];
            let dx = dx - dx.round();
            if dx * dx >= reach * reach {
                continue;
            }
            let dv = fields.velocity[i] - fields.velocity[j];
            let mu = dv * dx / (dx * dx + av.epsilon * H * H);
            if mu < 0.0 {
                max_mu = max_mu.max(-mu * H);
            }
        }
        cfl = cfl.min(H / (c + 1.2 * (av.alpha * c + av.beta * max_mu)));
    }
    let mut f = vec![0.0; x.len()];
    scheme.rhs(0.0, x, &mut f);
    let v = scheme.layout().velocities();
    let force = f[v..v + N]
        .iter()
        .map(|a| (H / a.abs()).sqrt())
        .fold(f64::INFINITY, f64::min);
    let viscous = nu.map_or(f64::INFINITY, |nu| H * H / nu);
    [cfl, force, viscous]
}

fn check(amplitude: f64, gravity: Option<f64>, nu: Option<f64>, limit: &str) {
    let (mut scheme, x) = gas(amplitude, gravity, nu);
    let bounds = expected_bounds(&mut scheme, &x, nu);
    // A scheme whose right-hand side has not run yet, so that its force bound evaluates F
    // itself (`timestep.rs`) instead of reading the rates `expected_bounds` left behind.
    let (mut fresh, x) = gas(amplitude, gravity, nu);
    let step = fresh.stable_step(0.0, &x).unwrap();
    let names = ["cfl", "force", "viscous"];
    let smallest = (0..3)
        .min_by(|&a, &b| bounds[a].total_cmp(&bounds[b]))
        .unwrap();
    eprintln!(
        "A = {amplitude}, g = {gravity:?}, ν = {nu:?}: cfl {:.6e}, force {:.6e}, viscous \
         {:.6e}; scheme {:.6e} ({})",
        bounds[0], bounds[1], bounds[2], step.dt, step.limited_by
    );
    assert_eq!(
        names[smallest], limit,
        "the set-up should be {limit}-limited"
    );
    assert_eq!(step.limited_by, limit);
    assert!(
        (step.dt - bounds[smallest]).abs() <= 1e-13 * bounds[smallest],
        "{limit}: {:e} vs {:e}",
        step.dt,
        bounds[smallest]
    );
}

/// A = 0.5 (Mach ≈ 0.4): the artificial viscosity's signal speed 1.2 (α c + β h|μ|) more
/// than halves the step against h/c, and the scheme's step is the formula's.
#[test]
fn the_cfl_bound_is_modified_by_the_artificial_viscosity() {
    check(0.5, None, None, "cfl");
    let (mut scheme, x) = gas(0.5, None, None);
    let fields = scheme.fields(&x);
    let plain = (0..N)
        .map(|i| H / (GAMMA * fields.p[i] / fields.rho[i]).sqrt())
        .fold(f64::INFINITY, f64::min);
    let step = scheme.stable_step(0.0, &x).unwrap().dt;
    assert!(step < 0.5 * plain, "{step:e} against h/c = {plain:e}");
}

/// g = 10⁴ against c²/h ≈ 70: √(h/|a|) limits.
#[test]
fn strong_gravity_makes_the_force_bound_limit() {
    check(0.5, Some(1e4), None, "force");
}

/// ν = 1 against c h ≈ 0.02: h²/ν limits.
#[test]
fn strong_viscosity_makes_the_viscous_bound_limit() {
    check(0.5, None, Some(1.0), "viscous");
}
