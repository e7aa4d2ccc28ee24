//! The kinetic particle method for Burgers' equation (`scheme::kpm::burgers`, seed sec. 4
//! "realisation of moments"): the projection realises ∫G = u and ∫vG = u²/2 per cell, and the
//! Riemann problems (shock and rarefaction) converge to the exact entropy solution as the
//! number of particles grows.

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::kpm::burgers::{exact_riemann, BurgersConfig, BurgersKpm};
use pmol::scheme::kpm::{Interpolation, KpmBoundary};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, RunConfig, StepControl};

const X0: f64 = 0.5;
const T_END: f64 = 0.4;

fn config(particles: usize, interpolation: Interpolation) -> BurgersConfig {
    BurgersConfig {
        lo: 0.0,
        hi: 1.0,
        resolution: 100,
        particles,
        interpolation,
        // t_end·max u = 0.4: 40 cells, and one more (scene.rs does the same).
        boundary: KpmBoundary::Transmissive { buffer_cells: 41 },
        seed: 11,
    }
}

/// L1 distance of the cell values to the exact solution at T_END, and the final scheme.
fn l1(particles: usize, left: f64, right: f64, interpolation: Interpolation) -> f64 {
    let riemann = |x: f64| if x < X0 { left } else { right };
    let (mut scheme, mut x) = BurgersKpm::new(config(particles, interpolation), riemann).unwrap();
    let total = scheme.totals(&x).mass;
    let cfg = RunConfig::new(
        Method::ModifiedEuler,
        StepControl::Cfl { courant: 1.0 },
        0.0,
        T_END,
    );
    run(&mut scheme, &mut x, &cfg, &mut ()).unwrap();
    assert_eq!(scheme.totals(&x).mass, total);
    let fields = scheme.fields(&x);
    fields
        .position
        .iter()
        .zip(&fields.rho)
        .zip(&fields.volume)
        .map(|((&xc, &u), &dx)| dx * (u - exact_riemann(X0, left, right, xc, T_END)).abs())
        .sum()
}

/// After a projection every cell's particles realise the two-delta equilibrium: Σ w/Δx = u_c
/// exactly (it is the definition of u_c with cell sums) and the flux Σ w vᵢ/Δx = u_c²/2 up to
/// the odd particle, i.e. within w u_c/(2Δx).
#[test]
fn projection_realises_the_burgers_flux_per_cell() {
    let riemann = |x: f64| if x < X0 { 1.0 } else { 0.3 };
    let (scheme, x) = BurgersKpm::new(config(50_000, Interpolation::Cells), riemann).unwrap();
    let grid = *scheme.grid();
    let w = scheme.weight();
    let n = 50_000;
    let mut flux = vec![0.0; grid.cells];
    let mut count = vec![0usize; grid.cells];
    for i in 0..n {
        let c = grid.cell_of(x[i]) as usize;
        flux[c] += w * x[n + i] / grid.spacing;
        count[c] += 1;
    }
    for c in 0..grid.cells {
        let u = w * count[c] as f64 / grid.spacing;
        let bound = 0.5 * w * u / grid.spacing + 1e-12;
        assert!(
            (flux[c] - 0.5 * u * u).abs() <= bound,
            "cell {c}: flux {} vs u²/2 = {}",
            flux[c],
            0.5 * u * u
        );
    }
}

/// Shock (u_L = 1, u_R = 0, speed 1/2) and rarefaction (u_L = 0.2, u_R = 1) at t = 0.4, 100
/// cells per unit length, cell sums: L1 decreases from 10³ to 10⁴ to 10⁵ particles. The values
/// are regression pins of this seed (relative 1e-9, the run is deterministic).
#[test]
fn burgers_riemann_problems_converge_with_particle_number() {
    for (name, left, right, pins) in [
        (
            "shock",
            1.0,
            0.0,
            [
                1.0111000000000012e-1,
                3.052500000000002e-2,
                1.0763499999999968e-2,
            ],
        ),
        (
            "rarefaction",
            0.2,
            1.0,
            [
                8.514000000000001e-2,
                2.6378799999999945e-2,
                1.340532000000003e-2,
            ],
        ),
    ] {
        let errors: Vec<f64> = [1_000, 10_000, 100_000]
            .into_iter()
            .map(|n| l1(n, left, right, Interpolation::Cells))
            .collect();
        println!("Burgers {name}: L1(1e3, 1e4, 1e5) = {errors:?}");
        assert!(
            errors[1] < errors[0] && errors[2] < errors[1],
            "{name}: {errors:?}"
        );
        for (measured, pin) in errors.iter().zip(pins) {
            assert!(
                (measured - pin).abs() <= 1e-9 * pin,
                "{name}: {measured:.17e} vs pin {pin}"
            );
        }
    }
}

/// The shipped scene builds the Burgers scheme and the gas keys are refused by name.
#[test]
fn burgers_scene_builds_and_refuses_gas_keys() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/burgers_kpm.toml");
    let scene = Scene::load(&path, &[]).unwrap();
    let (scheme, x) = scene.build().unwrap();
    assert_eq!(x.len(), scheme.len());
    assert!(scheme
        .active_effects()
        .contains(&"law = burgers (two-delta realisation)".to_string()));
    for (set, message) in [
        ("scheme.equilibrium=\"kaniel\"", "does not apply to law"),
        ("physics.knudsen=0.1", "does not apply to law"),
        ("scheme.law=\"euler\"", "needs scheme.law = \"burgers\""),
        ("initial.scalar_riemann.left=-1.0", "u ≥ 0"),
    ] {
        let scene = Scene::load(&path, &[set.to_string()]).unwrap();
        let error = scene
            .build()
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            error.contains(message),
            "{set}: '{error}' lacks '{message}'"
        );
    }
}
