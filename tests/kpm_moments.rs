//! Moment identities of the kinetic particle method's equilibria (seed sec. 4, consistency
//! relations after eq. 4.6) and of its Burgers realisations; statistics of the sampler.

use pmol::euler::{IdealGas, Primitive};
use pmol::scheme::kpm::equilibrium::Equilibrium;
use pmol::scheme::kpm::realisation::{burgers_indicator, burgers_two_delta, EulerRealisation};
use pmol::scheme::kpm::rng::{CounterRng, Stream};

/// ∫ g(v) f(v) dv for f = ρ/√T f*((v − u)/√T), computed from the shape itself (not from its
/// moment table): three-delta by summing its atoms (exact), Kaniel by 3-point Gauss–Legendre on
/// its support (exact for the polynomials of degree ≤ 5 used here), the Maxwellian by the
/// trapezoidal rule with step 0.02√T on u ± 14√T (spectrally accurate for a Gaussian times a
/// polynomial: the error is far below round-off).
fn integrate(shape: Equilibrium, rho: f64, u: f64, t: f64, g: impl Fn(f64) -> f64) -> f64 {
    let s = t.sqrt();
    match shape {
        Equilibrium::ThreeDelta => shape
            .atoms()
            .unwrap()
            .iter()
            .map(|&(w, a)| rho * a * g(u + s * w))
            .sum(),
        Equilibrium::Kaniel => {
            let half = 3f64.sqrt() * s;
            let nodes = [-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()];
            let weights = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
            // f = ρ/(2√3 √T) on [u − √3√T, u + √3√T]; dv = half·dξ.
            let density = rho / (2.0 * half);
            nodes
                .iter()
                .zip(weights)
                .map(|(&xi, w)| w * half * density * g(u + half * xi))
                .sum()
        }
        Equilibrium::Maxwellian => {
            let h = 0.02;
            let n = (14.0 / h) as i64;
            (-n..=n)
                .map(|k| {
                    let w = k as f64 * h;
                    rho * h * shape.density(w).unwrap() * g(u + s * w)
                })
                .sum()
        }
    }
}

fn close(a: f64, b: f64, scale: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * scale
}

/// ∫(1, v, v²/2 + KT/2) f = (ρ, ρu, E) and ∫v(1, v, v²/2 + KT/2) f = (ρu, ρu² + p, (E + p)u)
/// for γ = 3 (K = 0, the seed's formula) and γ = 1.4 (K = 4), against `euler.rs`.
#[test]
fn moments_reproduce_the_euler_state_and_flux() {
    let states = [
        (1.0, 0.0, 1.0),
        (0.125, 0.3, 0.8),
        (2.5, -1.7, 0.04),
        (0.7, 4.0, 3.0),
    ];
    for gamma in [3.0, 1.4, 5.0 / 3.0] {
        let gas = IdealGas::new(gamma);
        for shape in Equilibrium::ALL {
            let r = EulerRealisation::new(shape, gamma).unwrap();
            let k = r.internal_dof;
            // Round-off for the discrete shapes; the trapezoidal sum of ~1400 terms for the
            // Maxwellian.
            let tol = if shape == Equilibrium::Maxwellian {
                1e-13
            } else {
                4e-15
            };
            for &(rho, u, t) in &states {
                let w = Primitive {
                    rho,
                    velocity: [u],
                    p: rho * t,
                };
                let q = gas.to_conserved(&w);
                let f = gas.normal_flux(&w, &[1.0]);
                let phi = [
                    integrate(shape, rho, u, t, |_| 1.0),
                    integrate(shape, rho, u, t, |v| v),
                    integrate(shape, rho, u, t, |v| 0.5 * v * v + 0.5 * k * t),
                ];
                let flux = [
                    integrate(shape, rho, u, t, |v| v),
                    integrate(shape, rho, u, t, |v| v * v),
                    integrate(shape, rho, u, t, |v| v * (0.5 * v * v + 0.5 * k * t)),
                ];
                let scale = q.energy.abs() + f.energy.abs() + rho;
                let expected = [q.rho, q.momentum[0], q.energy];
                let expected_flux = [f.rho, f.momentum[0], f.energy];
                for c in 0..3 {
                    assert!(
                        close(phi[c], expected[c], scale, tol),
                        "{shape} γ={gamma} Φ[{c}] {} vs {}",
                        phi[c],
                        expected[c]
                    );
                    assert!(
                        close(flux[c], expected_flux[c], scale, tol),
                        "{shape} γ={gamma} F[{c}] {} vs {}",
                        flux[c],
                        expected_flux[c]
                    );
                }
                // The closed forms of realisation.rs agree with the quadratures.
                let (cf, ff) = (r.conserved(rho, u, t), r.flux(rho, u, t));
                for c in 0..3 {
                    assert!(
                        close(cf[c], expected[c], scale, 4e-15),
                        "{shape} conserved[{c}]"
                    );
                    assert!(
                        close(ff[c], expected_flux[c], scale, 4e-15),
                        "{shape} flux[{c}]"
                    );
                }
            }
        }
    }
}

/// The Burgers realisations: ∫G = u, ∫vG = u²/2; the two-delta atoms enclose F'(u) = u.
#[test]
fn burgers_realisations_satisfy_the_consistency_relations() {
    for u in [-2.0, -0.3, 0.0, 0.5, 1.0, 3.7] {
        let atoms = burgers_two_delta(u);
        let mass: f64 = atoms.iter().map(|(_, g)| g).sum();
        let flux: f64 = atoms.iter().map(|(v, g)| v * g).sum();
        assert_eq!(mass, u);
        assert!((flux - 0.5 * u * u).abs() <= 1e-15 * (1.0 + u * u));
        let (lo, hi) = (atoms[0].0.min(atoms[1].0), atoms[0].0.max(atoms[1].0));
        assert!(lo <= u && u <= hi);
        // Brenier's indicator, by the midpoint rule on a grid aligned with 0 and u (exact for
        // the piecewise-constant, resp. -linear, integrands).
        let n = 1000;
        let (a, b) = (u.min(0.0), u.max(0.0));
        let h = (b - a) / n as f64;
        let (mut m0, mut m1) = (0.0, 0.0);
        for i in 0..n {
            let v = a + (i as f64 + 0.5) * h;
            m0 += h * burgers_indicator(u, v);
            m1 += h * v * burgers_indicator(u, v);
        }
        assert!((m0 - u).abs() < 1e-12, "u = {u}: ∫χ = {m0}");
        assert!((m1 - 0.5 * u * u).abs() < 1e-12, "u = {u}: ∫vχ = {m1}");
    }
}

/// The sampler reproduces the moments m₁ = 0, m₂ = 1, m₃ = 0, m₄ statistically: the sample mean
/// of w^k over N draws has standard error √((m_{2k} − m_k²)/N), computed from the shape's exact
/// higher moments; each sample moment is within 4 standard errors.
#[test]
fn sampling_reproduces_the_moments_within_the_statistical_bound() {
    let n = 400_000u64;
    let rng = CounterRng::new(99);
    for shape in Equilibrium::ALL {
        let mut sums = [0.0f64; 5];
        for i in 0..n {
            let w = shape.sample(
                rng.uniform(0, i, Stream::VelocityFirst),
                rng.uniform(0, i, Stream::VelocitySecond),
            );
            for (k, s) in sums.iter_mut().enumerate() {
                *s += w.powi(k as i32);
            }
        }
        for k in 1..=4u32 {
            let estimate = sums[k as usize] / n as f64;
            let exact = shape.moment(k);
            let variance = shape.moment(2 * k) - exact * exact;
            let bound = 4.0 * (variance / n as f64).sqrt();
            assert!(
                (estimate - exact).abs() < bound,
                "{shape}: m{k} = {estimate}, exact {exact}, bound {bound:.2e}"
            );
        }
    }
}

/// The 1D nodes (w, weight) of a shape, for the standardised variable w = (v − u)/√T: the
/// atoms of the three-delta shape, 3-point Gauss–Legendre on Kaniel's support (exact for the
/// degree ≤ 5 integrands here), the trapezoidal rule with step 0.2 on ±10 for the Maxwellian
/// (error of order e^{−2π²/h²}, far below round-off).
fn nodes(shape: Equilibrium) -> Vec<(f64, f64)> {
    match shape {
        Equilibrium::ThreeDelta => shape.atoms().unwrap().to_vec(),
        Equilibrium::Kaniel => {
            let half = 3f64.sqrt();
            let xi = (0.6f64).sqrt();
            vec![
                (-half * xi, 5.0 / 18.0),
                (0.0, 8.0 / 18.0),
                (half * xi, 5.0 / 18.0),
            ]
        }
        Equilibrium::Maxwellian => (-50..=50)
            .map(|k| {
                let w = 0.2 * k as f64;
                (w, 0.2 * shape.density(w).unwrap())
            })
            .collect(),
    }
}

/// With d = 2 and 3 velocity components, the product equilibrium f = ρ Πₖ f*(wₖ)/√T with
/// ε = KT/2 gives ∫(1, vₓ, |v|²/2 + ε) f = (ρ, ρu, E) and ∫vₓ(…) f = (ρu, ρu² + p, (E + p)u)
/// for γ = (d + 2)/d (no internal energy: 2 and 5/3) and γ = 1.4 (K = 3 and 2), against
/// `euler.rs`, by tensor-product quadrature of the shape itself; and the closed forms of
/// `realisation.rs` agree.
#[test]
fn moments_in_two_and_three_velocity_components_reproduce_the_euler_state_and_flux() {
    let states: [(f64, f64, f64); 3] = [(1.0, 0.0, 1.0), (0.125, 0.3, 0.8), (2.5, -1.7, 0.04)];
    for d in [2usize, 3] {
        for gamma in [(d as f64 + 2.0) / d as f64, 1.4] {
            let gas = IdealGas::new(gamma);
            for shape in Equilibrium::ALL {
                let r = EulerRealisation::with_components(shape, gamma, d).unwrap();
                assert!((r.gamma() - gamma).abs() < 1e-14);
                let k = r.internal_dof;
                let one = nodes(shape);
                // The Maxwellian sums 101^d terms in plain order: their rounding, not the
                // quadrature, sets the tolerance (measured 4e-13 at d = 3).
                let tol = if shape == Equilibrium::Maxwellian {
                    1e-11
                } else {
                    1e-14
                };
                for &(rho, u, t) in &states {
                    let s = t.sqrt();
                    let (mut phi, mut flux) = ([0.0f64; 3], [0.0f64; 3]);
                    let count = one.len().pow(d as u32);
                    for index in 0..count {
                        let (mut weight, mut v2, mut vx) = (rho, 0.0, 0.0);
                        let mut rest = index;
                        for c in 0..d {
                            let (w, a) = one[rest % one.len()];
                            rest /= one.len();
                            weight *= a;
                            let v = if c == 0 { u + s * w } else { s * w };
                            if c == 0 {
                                vx = v;
                            }
                            v2 += v * v;
                        }
                        let energy = 0.5 * v2 + 0.5 * k * t;
                        let g = [1.0, vx, energy];
                        for c in 0..3 {
                            phi[c] += weight * g[c];
                            flux[c] += weight * vx * g[c];
                        }
                    }
                    let w = Primitive {
                        rho,
                        velocity: [u],
                        p: rho * t,
                    };
                    let q = gas.to_conserved(&w);
                    let f = gas.normal_flux(&w, &[1.0]);
                    let expected = [q.rho, q.momentum[0], q.energy];
                    let expected_flux = [f.rho, f.momentum[0], f.energy];
                    let scale = q.energy.abs() + f.energy.abs() + rho;
                    let (cf, ff) = (r.conserved(rho, u, t), r.flux(rho, u, t));
                    for c in 0..3 {
                        let label =
                            format!("{shape} d={d} γ={gamma} state ({rho}, {u}, {t}) [{c}]");
                        assert!(
                            close(phi[c], expected[c], scale, tol),
                            "{label} Φ {} vs {}",
                            phi[c],
                            expected[c]
                        );
                        assert!(
                            close(flux[c], expected_flux[c], scale, tol),
                            "{label} F {} vs {}",
                            flux[c],
                            expected_flux[c]
                        );
                        assert!(
                            close(cf[c], expected[c], scale, 4e-15),
                            "{label} closed-form Φ"
                        );
                        assert!(
                            close(ff[c], expected_flux[c], scale, 4e-15),
                            "{label} closed-form F"
                        );
                    }
                }
            }
        }
    }
}

/// A projection with d = 2 and 3 conserves every momentum component and the energy to
/// round-off, and its sample temperature per component is T within the statistical bound:
/// each component's sample variance of N draws has standard error T √((m₄ − 1)/N).
#[test]
fn projection_in_several_velocity_components_is_isotropic_and_conservative() {
    use pmol::scheme::kpm::{Collisions, Interpolation, KpmBoundary, KpmConfig, KpmScheme};
    use pmol::scheme::Scheme;
    use pmol_integrators::SemiDiscreteSystem;
    for d in [2usize, 3] {
        for shape in Equilibrium::ALL {
            let n = 50_000;
            let config = KpmConfig {
                lo: 0.0,
                hi: 1.0,
                resolution: 10,
                particles: n,
                gamma: 1.4,
                velocity_components: d,
                equilibrium: shape,
                collisions: Collisions::Projection,
                interpolation: Interpolation::Cells,
                boundary: KpmBoundary::Periodic,
                seed: 4,
            };
            let rest = |_| Primitive {
                rho: 1.0,
                velocity: [0.5],
                p: 0.8,
            };
            let (mut scheme, mut x) = KpmScheme::new(config, rest).unwrap();
            assert_eq!(
                x.len(),
                (2 + d) * n,
                "positions, d velocities, internal energies"
            );
            let before = scheme.totals(&x);
            scheme.after_step(0.0, 1e-3, &mut x).unwrap();
            let after = scheme.totals(&x);
            // Round-off of sums over 5·10⁴ particles: n·ε/10 ≈ 1e-12 (as in tests/kpm_scheme.rs).
            for c in 0..3 {
                assert!((after.momentum[c] - before.momentum[c]).abs() < 1e-12 * before.energy);
            }
            assert!(
                (after.energy - before.energy).abs() < 1e-12 * before.energy,
                "{shape} d={d}: energy {} vs {}",
                after.energy,
                before.energy
            );
            // T = p/ρ = 0.8 in every component; the energy is (d + K)/2 T = 2.5 T per unit mass
            // for γ = 1.4.
            let t = 0.8;
            let bound = 4.0 * t * ((shape.moment(4) - 1.0) / n as f64).sqrt();
            for c in 0..d {
                let v = &x[(1 + c) * n..(2 + c) * n];
                let mean = v.iter().sum::<f64>() / n as f64;
                let var = v.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / n as f64;
                assert!(
                    (var - t).abs() < bound,
                    "{shape} d={d} component {c}: T = {var}, bound {bound}"
                );
            }
            // Rounding of the sums over 5·10⁴ particles (measured 1.5e-12).
            let energy_per_mass = after.energy / after.mass - 0.5 * 0.25;
            assert!(
                (energy_per_mass - 2.5 * t).abs() < 1e-11,
                "{shape} d={d}: {energy_per_mass}"
            );
        }
    }
}
