//! The kinetic particle method in the Euler limit at 10⁶ particles (`scenes/sod_kpm_kernel.toml`:
//! Maxwellian, projection after every step, cubic-spline interpolation with h = Δx on 200
//! points per unit length): L1(ρ) ≤ 1.5e-2 and the contact and the shock within two
//! interpolation lengths (2Δx = 0.01) of the exact Riemann solution at t = 0.2.

use std::path::Path;

use pmol::euler::{IdealGas, Primitive};
use pmol::exact::riemann::{RiemannProblem, StarRegion, Wave};
use pmol::output::summary::density_errors;
use pmol::scene::Scene;
use pmol_integrators::{run, RunConfig};

/// The position where ρ, sampled at increasing `x`, last crosses `level` inside [a, b]
/// (linear interpolation between the two samples around it).
fn last_crossing(x: &[f64], rho: &[f64], level: f64, a: f64, b: f64) -> Option<f64> {
    (1..x.len())
        .rev()
        .filter(|&k| x[k - 1] >= a && x[k] <= b)
        .find(|&k| (rho[k - 1] - level) * (rho[k] - level) <= 0.0 && rho[k - 1] != rho[k])
        .map(|k| x[k - 1] + (level - rho[k - 1]) / (rho[k] - rho[k - 1]) * (x[k] - x[k - 1]))
}

#[test]
fn million_particles_resolve_sod_to_two_interpolation_lengths() {
    let path = Path::new("scenes/sod_kpm_kernel.toml");
    let scene = Scene::load(path, &[]).unwrap();
    assert_eq!(scene.scheme_options.particles, Some(1_000_000));
    let (mut scheme, mut x) = scene.build().unwrap();
    let cfg = RunConfig::new(scene.method, scene.control, 0.0, scene.t_end);
    run(scheme.as_mut(), &mut x, &cfg, &mut ()).unwrap();
    let fields = scheme.fields(&x);
    let l1 = density_errors(&scene, &fields, scene.t_end)
        .unwrap()
        .unwrap()
        .l1;
    assert!(l1 <= 1.5e-2, "L1(ρ) = {l1:.4e}");

    let state = |rho, p| Primitive {
        rho,
        velocity: [0.0],
        p,
    };
    let exact = RiemannProblem::new(state(1.0, 1.0), state(0.125, 0.1), IdealGas::new(1.4))
        .solve()
        .unwrap();
    let t = scene.t_end;
    let StarRegion::Gas {
        u: u_star,
        rho_left: rho_star_left,
        rho_right: rho_star_right,
        ..
    } = exact.star_region()
    else {
        panic!("Sod has no vacuum");
    };
    let Some(Wave::Shock { speed }) = exact.right_wave() else {
        panic!("Sod's right wave is a shock");
    };
    let contact = 0.5 + u_star * t;
    let shock = 0.5 + speed * t;
    let interpolation_length = 1.0 / scene.scheme.resolution as f64;
    let measured_contact = last_crossing(
        &fields.position,
        &fields.rho,
        0.5 * (rho_star_left + rho_star_right),
        contact - 0.05,
        contact + 0.05,
    )
    .expect("a contact");
    let measured_shock = last_crossing(
        &fields.position,
        &fields.rho,
        0.5 * (rho_star_right + 0.125),
        shock - 0.05,
        shock + 0.05,
    )
    .expect("a shock");
    println!(
        "L1 {l1:.4e}; contact {measured_contact:.5} (exact {contact:.5}), shock \
         {measured_shock:.5} (exact {shock:.5})"
    );
    for (name, measured, exact) in [
        ("contact", measured_contact, contact),
        ("shock", measured_shock, shock),
    ] {
        assert!(
            (measured - exact).abs() <= 2.0 * interpolation_length,
            "{name} at {measured:.5}, exact {exact:.5}"
        );
    }
}
