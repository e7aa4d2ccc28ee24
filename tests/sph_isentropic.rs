//! SPH with the isentropic law P = K ρ^γ (seed eqs. 2.4–2.5 without eq. 2.8): the state holds
//! no energy, the pressure is the law's, and the semi-discrete system conserves the total
//! energy E = Σ m (½|v|² + e(ρ)), e = K ρ^{γ−1}/(γ − 1), to round-off:
//!
//! ```text
//!     dE/dt = Σ_i m (v_i·a_i + P_i/ρ_i² dρ_i/dt) = 0
//! ```
//!
//! because the momentum equation's pair term (P_i/ρ_i² + P_j/ρ_j²) and the continuity rate
//! Σ_j m v_ij·∇W_ij (2.7) cancel pair by pair (fixed h, so ∇_i W(h_i) is the pair gradient).

use pmol::euler::Primitive;
use pmol::kernel::KernelKind;
use pmol::scheme::sph::{
    DensityMethod, EquationOfState, ParticleSet, SmoothingLength, SphConfig, SphScheme,
};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, RunConfig, SemiDiscreteSystem, StepControl};

const K: f64 = 0.7;
const GAMMA: f64 = 5.0 / 3.0;

/// 32² particles on the periodic unit square with a velocity field that compresses and
/// shears (Mach ≈ 0.2), density 1 on the lattice.
fn acoustic_box(density: DensityMethod) -> (SphScheme<2>, Vec<f64>) {
    let n = 32;
    let set = ParticleSet::lattice([0.0; 2], [1.0; 2], n, [false; 2], 0.0, |x: &[f64; 2]| {
        let (sx, sy) = (
            (2.0 * std::f64::consts::PI * x[0]).sin(),
            (2.0 * std::f64::consts::PI * x[1]).sin(),
        );
        Primitive {
            rho: 1.0,
            velocity: [0.2 * sx + 0.1 * sy, -0.15 * sy * sx],
            p: K,
        }
    });
    let config = SphConfig::new(
        [0.0; 2],
        [1.0; 2],
        [true; 2],
        KernelKind::WendlandC4,
        density,
        EquationOfState::Isentropic { k: K, gamma: GAMMA },
        SmoothingLength::Fixed(1.4 / n as f64),
    )
    .unwrap();
    let scheme = SphScheme::new(config, set).unwrap();
    let x = scheme.initial_state();
    (scheme, x)
}

#[test]
fn the_state_has_no_energy_and_the_pressure_is_k_rho_gamma() {
    for (density, per_particle) in [
        (DensityMethod::Summation, 4),
        (DensityMethod::Continuity, 5),
    ] {
        let (scheme, x) = acoustic_box(density);
        let layout = scheme.layout();
        assert_eq!(layout.energies(), None, "{density:?}");
        assert_eq!(x.len(), per_particle * layout.particles, "{density:?}");
        assert!(
            scheme
                .state_layout()
                .iter()
                .all(|(name, _)| !name.contains("energ")),
            "{:?}",
            scheme.state_layout()
        );
        assert!(
            scheme
                .active_effects()
                .iter()
                .all(|e| !e.starts_with("thermal_energy")),
            "{:?}",
            scheme.active_effects()
        );
        let fields = scheme.fields(&x);
        for (rho, p) in fields.rho.iter().zip(&fields.p) {
            assert!(
                (p - K * rho.powf(GAMMA)).abs() <= 1e-15 * p,
                "{p} vs K ρ^γ, ρ = {rho}"
            );
        }
    }
}

#[test]
fn total_energy_is_conserved_by_the_semi_discrete_system() {
    let (mut scheme, x) = acoustic_box(DensityMethod::Continuity);
    let mut f = vec![0.0; x.len()];
    scheme.rhs(0.0, &x, &mut f);
    let layout = scheme.layout();
    let (v, rho) = (layout.velocities(), layout.densities().unwrap());
    let (mut rate, mut scale) = (0.0, 0.0);
    for i in 0..layout.particles {
        let kinetic: f64 = (0..2).map(|k| x[v + 2 * i + k] * f[v + 2 * i + k]).sum();
        let internal = K * x[rho + i].powf(GAMMA - 2.0) * f[rho + i];
        rate += kinetic + internal;
        scale += kinetic.abs() + internal.abs();
    }
    eprintln!("dE/dt = {rate:e} against Σ|terms| = {scale:e}");
    assert!(scale > 1.0, "the flow must exchange energy: {scale:e}");
    assert!(rate.abs() < 1e-15 * scale, "{:e}", rate / scale);
}

/// Under RK4 at a small step the energy of the discrete run then follows to the integrator's
/// error, fourth order in the step (measured 6.7e-13 and 4.5e-14 to t = 0.05).
#[test]
fn rk4_keeps_the_total_energy_to_its_truncation_error() {
    let (mut scheme, mut x) = acoustic_box(DensityMethod::Summation);
    let e0 = scheme.totals(&x).energy;
    let drift = |dt: f64, scheme: &mut SphScheme<2>, x: &mut Vec<f64>| {
        let start = x.clone();
        let cfg = RunConfig::new(Method::Rk4, StepControl::Fixed { dt }, 0.0, 0.05);
        run(scheme, x, &cfg, &mut ()).unwrap();
        let e1 = scheme.totals(x).energy;
        *x = start;
        ((e1 - e0) / e0).abs()
    };
    let coarse = drift(2.5e-3, &mut scheme, &mut x);
    let fine = drift(1.25e-3, &mut scheme, &mut x);
    eprintln!("relative energy change to t = 0.05: dt 2.5e-3 {coarse:e}, 1.25e-3 {fine:e}");
    // Fourth order: halving dt divides the drift by ~16 (≥ 8 allowed for the lower-order
    // start of a finite interval).
    assert!(coarse / fine > 8.0, "{coarse:e} / {fine:e}");
    assert!(fine < 1e-12, "{fine:e}");
}
