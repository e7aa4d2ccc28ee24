//! Bird's direct simulation Monte Carlo (DSMC) with no-time-counter (NTC) pair selection: the
//! binary-collision step T of seed eq. 4.6 for the Boltzmann collision operator of hard-sphere
//! (HS) or variable-hard-sphere (VHS) molecules (Bird 1994, "Molecular Gas Dynamics and the
//! Direct Simulation of Gas Flows", secs. 2.6, 11.1).
//!
//! # Molecular model and the Knudsen number
//! A pair with relative speed g collides at the rate (per unit time, per pair in a cell of
//! width Δx, particles of mass m)
//!
//! ```text
//!     P(g) = (m/Δx) · C · g^a,      a = 2 − 2ω,
//! ```
//!
//! i.e. σ_T g ∝ g^{2−2ω} per unit mass density: ω = 1/2 is the hard sphere (σ_T constant),
//! ω = 1 the Maxwell molecule (σ_T g constant), argon has ω = 0.81 (Bird 1994, table A1; the
//! default of `scheme.omega`). Scattering is isotropic in the centre-of-mass frame, as for both
//! HS and VHS. In an equilibrium gas of density ρ and temperature T (per degree of freedom,
//! `p = ρT`) a particle collides at the frequency ν = ρ C ⟨g^a⟩, where g is the speed of the
//! difference of two independent Maxwellian velocities (component variance 2T), so with d
//! velocity components ⟨g^a⟩ = (4T)^{a/2} Γ((d + a)/2)/Γ(d/2). The scene's ε = physics.knudsen
//! fixes C through the **mean free path of the reference state ρ = 1, T = 1**:
//!
//! ```text
//!     ε = λ_ref = c̄_ref / ν_ref,      c̄ = ⟨|v − u|⟩ = (2T)^{1/2} Γ((d + 1)/2)/Γ(d/2),
//! ```
//!
//! (Bird 1994, eq. 1.37 λ = c̄/ν; for hard spheres in 3D this is λ = 1/(√2 n σ), his eq. 4.52),
//! which in the unit-length domain of the shipped scenes is the Knudsen number. ε → 0 makes
//! every cell relax to its Maxwellian within a step (the Euler limit, the `projection` scheme
//! with cell sums); ε → ∞ makes collisions vanish (free molecular flow, `none`).
//!
//! # NTC step (Bird 1994, eq. 11.3)
//! For each interpolation cell with N ≥ 2 particles: the number of candidate pairs is
//! M = ½ N(N − 1) (m/Δx) C (g_max)^a Δt, rounded randomly (⌊M + U⌋, unbiased, no per-cell
//! remainder to store); each candidate is a uniformly random pair i ≠ j, accepted with
//! probability (g_ij/g_max)^a, so that the expected number of collisions is Σ_{i<j} P(g_ij) Δt
//! = ½ N(N − 1)(m/Δx) C ⟨g^a⟩_pairs Δt — the "½ n² σ ḡ Δt" of Bird. g_max is the bound
//! 2 max_i |v_i − v̄| of every relative speed in the cell before the step, computed from the
//! cell's particles (no stored running maximum, so the result is a function of the state). A
//! pair made faster than g_max by an earlier collision of the same step raises g_max for the
//! rest of the step (Bird's update of (σ_T g)_max); its own acceptance is capped at 1.
//!
//! # Collision
//! With G = (vᵢ + vⱼ)/2 and g = |vᵢ − vⱼ|, the post-collision velocities are
//! vᵢ' = G + g n/2, vⱼ' = G − g n/2 with n uniform on the unit sphere (d = 3: cos θ = 2U − 1,
//! φ = 2πU') or circle (d = 2). Momentum 2G and energy |G|² + g²/4 (per unit mass, per particle)
//! are conserved exactly in real arithmetic, to round-off in floating point.
//!
//! # Determinism
//! All random numbers are drawn from the counter (seed, step, cell·2⁴⁰ + candidate, stream);
//! a cell's particles are taken in increasing index order; cells are processed in parallel by
//! recursive halving (`rayon::join`), each on its own slice. The result is the same bits on any
//! number of threads.

use std::ops::Range;

use rayon::prelude::*;

use super::interpolation::{Bins, CellGrid};
use super::rng::{CounterRng, Stream};

/// The molecular model of the DSMC collisions (`scheme.molecule`, `scheme.omega`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Molecule {
    /// σ_T constant (ω = 1/2).
    HardSphere,
    /// σ_T ∝ g^{1−2ω}, viscosity ∝ T^ω, ω ∈ [1/2, 1].
    VariableHardSphere { omega: f64 },
}

impl Molecule {
    /// Bird 1994, table A1: argon, ω = 0.81.
    pub const ARGON_OMEGA: f64 = 0.81;

    /// The viscosity–temperature exponent ω.
    pub fn omega(&self) -> f64 {
        match *self {
            Self::HardSphere => 0.5,
            Self::VariableHardSphere { omega } => omega,
        }
    }

    /// a = 2 − 2ω, the power of g in σ_T g.
    pub fn speed_exponent(&self) -> f64 {
        2.0 - 2.0 * self.omega()
    }

    pub fn name(&self) -> String {
        match *self {
            Self::HardSphere => "hard_sphere".to_string(),
            Self::VariableHardSphere { omega } => format!("vhs (omega = {omega})"),
        }
    }
}

/// Γ(x) for x > 0 by the Lanczos approximation (g = 7, 9 coefficients; relative error below
/// 1e−15 for the arguments 1/2 … 3 used here; Press et al., Numerical Recipes, sec. 6.1).
pub fn gamma_function(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEFFICIENTS: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection Γ(x)Γ(1 − x) = π / sin(πx).
        return std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma_function(1.0 - x));
    }
    let x = x - 1.0;
    let mut sum = COEFFICIENTS[0];
    for (k, c) in COEFFICIENTS.iter().enumerate().skip(1) {
        sum += c / (x + k as f64);
    }
    let t = x + G + 0.5;
    (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * sum
}

/// ⟨|c|^a⟩ for c with d independent N(0, variance) components:
/// (2·variance)^{a/2} Γ((d + a)/2)/Γ(d/2).
pub fn maxwellian_speed_moment(d: usize, a: f64, variance: f64) -> f64 {
    let d = d as f64;
    (2.0 * variance).powf(0.5 * a) * gamma_function(0.5 * (d + a)) / gamma_function(0.5 * d)
}

/// The collision rate of a molecular model with the scene's ε (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionRate {
    pub molecule: Molecule,
    /// d = 2 or 3.
    pub velocity_components: usize,
    /// C of P(g) = (m/Δx) C g^a.
    pub coefficient: f64,
}

impl CollisionRate {
    /// C = c̄_ref / (ε ⟨g^a⟩_ref) at ρ = 1, T = 1.
    pub fn new(knudsen: f64, molecule: Molecule, velocity_components: usize) -> Self {
        let d = velocity_components;
        let mean_speed = maxwellian_speed_moment(d, 1.0, 1.0);
        let mean_rate = maxwellian_speed_moment(d, molecule.speed_exponent(), 2.0);
        Self {
            molecule,
            velocity_components,
            coefficient: mean_speed / (knudsen * mean_rate),
        }
    }

    /// C g^a: the collision rate of one pair per unit density ρ = m/Δx.
    #[inline]
    pub fn pair_rate(&self, g: f64) -> f64 {
        self.coefficient * g.powf(self.molecule.speed_exponent())
    }

    /// ν = ρ C ⟨g^a⟩: the collision frequency of a particle in the equilibrium (ρ, T).
    pub fn equilibrium_frequency(&self, rho: f64, temperature: f64) -> f64 {
        let a = self.molecule.speed_exponent();
        rho * self.coefficient
            * maxwellian_speed_moment(self.velocity_components, a, 2.0 * temperature)
    }
}

/// Post-collision velocities of an equal-mass pair (module docs): vᵢ' = G + g n/2,
/// vⱼ' = G − g n/2, with n from the uniforms `polar` (d = 3 only) and `azimuth`.
#[inline]
pub fn collide(
    vi: [f64; 3],
    vj: [f64; 3],
    components: usize,
    polar: f64,
    azimuth: f64,
) -> ([f64; 3], [f64; 3]) {
    let mut g2 = 0.0;
    for k in 0..components {
        g2 += (vi[k] - vj[k]) * (vi[k] - vj[k]);
    }
    let half_g = 0.5 * g2.sqrt();
    let phi = 2.0 * std::f64::consts::PI * azimuth;
    let direction = if components == 3 {
        let cos_theta = 2.0 * polar - 1.0;
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        [sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta]
    } else {
        [phi.cos(), phi.sin(), 0.0]
    };
    let mut a = [0.0; 3];
    let mut b = [0.0; 3];
    for k in 0..components {
        let centre = 0.5 * (vi[k] + vj[k]);
        a[k] = centre + half_g * direction[k];
        b[k] = centre - half_g * direction[k];
    }
    (a, b)
}

/// What one DSMC step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DsmcStep {
    pub candidates: u64,
    pub collisions: u64,
}

impl std::ops::Add for DsmcStep {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        Self {
            candidates: self.candidates + other.candidates,
            collisions: self.collisions + other.collisions,
        }
    }
}

/// The reusable buffers of the DSMC step.
#[derive(Clone, Debug, Default)]
pub struct Dsmc {
    bins: Bins,
    /// The velocities in cell order (`bins`), three components each.
    local: Vec<[f64; 3]>,
}

/// Everything a cell's collisions need besides its velocities.
#[derive(Clone, Copy, Debug)]
struct CellStep {
    rate: CollisionRate,
    /// m/Δx.
    density_per_particle: f64,
    dt: f64,
    rng: CounterRng,
    step: u64,
}

impl CellStep {
    fn collide_cell(&self, cell: usize, v: &mut [[f64; 3]]) -> DsmcStep {
        let n = v.len();
        let d = self.rate.velocity_components;
        if n < 2 {
            return DsmcStep::default();
        }
        let mut mean = [0.0; 3];
        for vi in v.iter() {
            for k in 0..d {
                mean[k] += vi[k];
            }
        }
        let mean = mean.map(|s| s / n as f64);
        let mut fastest2: f64 = 0.0;
        for vi in v.iter() {
            let mut c2 = 0.0;
            for k in 0..d {
                c2 += (vi[k] - mean[k]) * (vi[k] - mean[k]);
            }
            fastest2 = fastest2.max(c2);
        }
        let mut g_max = 2.0 * fastest2.sqrt();
        if g_max == 0.0 {
            return DsmcStep::default();
        }
        let a = self.rate.molecule.speed_exponent();
        let expected = 0.5
            * (n * (n - 1)) as f64
            * self.density_per_particle
            * self.rate.pair_rate(g_max)
            * self.dt;
        let word = |k: u64| ((cell as u64) << 40) ^ k;
        let rounding = self
            .rng
            .uniform(self.step, word(0), Stream::CandidateRounding);
        let candidates = (expected + rounding).floor() as u64;
        let mut collisions = 0;
        for k in 0..candidates {
            let w = word(k);
            let first = self.rng.uniform(self.step, w, Stream::PairFirst);
            let second = self.rng.uniform(self.step, w, Stream::PairSecond);
            let i = ((first * n as f64) as usize).min(n - 1);
            let mut j = ((second * (n - 1) as f64) as usize).min(n - 2);
            if j >= i {
                j += 1;
            }
            let (vi, vj) = (v[i], v[j]);
            let g2: f64 = vi
                .iter()
                .zip(&vj)
                .take(d)
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            let g = g2.sqrt();
            let ratio = if a == 0.0 { 1.0 } else { (g / g_max).powf(a) };
            g_max = g_max.max(g);
            if self.rng.uniform(self.step, w, Stream::Acceptance) >= ratio {
                continue;
            }
            let polar = self.rng.uniform(self.step, w, Stream::ScatteringPolar);
            let azimuth = self.rng.uniform(self.step, w, Stream::ScatteringAzimuth);
            (v[i], v[j]) = collide(v[i], v[j], d, polar, azimuth);
            collisions += 1;
        }
        DsmcStep {
            candidates,
            collisions,
        }
    }
}

/// The cells `cells` whose velocities are `local` (cells in order, `start` the cell offsets),
/// by recursive halving: every cell runs on its own slice, sums of the counts are integers.
fn collide_cells(
    step: &CellStep,
    cells: Range<usize>,
    start: &[usize],
    local: &mut [[f64; 3]],
) -> DsmcStep {
    match cells.len() {
        0 => DsmcStep::default(),
        1 => step.collide_cell(cells.start, local),
        _ => {
            let mid = cells.start + cells.len() / 2;
            let (left, right) = local.split_at_mut(start[mid] - start[cells.start]);
            let (a, b) = rayon::join(
                || collide_cells(step, cells.start..mid, start, left),
                || collide_cells(step, mid..cells.end, start, right),
            );
            a + b
        }
    }
}

impl Dsmc {
    /// One NTC collision step of length dt over the particles inside `grid`; `velocity` holds
    /// `rate.velocity_components` components, component-major (`sampling.rs`).
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        rate: CollisionRate,
        grid: &CellGrid,
        particle_mass: f64,
        rng: CounterRng,
        step: u64,
        dt: f64,
        position: &[f64],
        velocity: &mut [f64],
    ) -> DsmcStep {
        let n = position.len();
        let d = rate.velocity_components;
        self.bins.rebuild(grid, position);
        let order = self.bins.order();
        self.local.resize(order.len(), [0.0; 3]);
        {
            let velocity = &*velocity;
            self.local
                .par_iter_mut()
                .zip(order.par_iter())
                .for_each(|(vi, &i)| {
                    for (k, c) in vi.iter_mut().enumerate().take(d) {
                        *c = velocity[k * n + i as usize];
                    }
                });
        }
        let cell_step = CellStep {
            rate,
            density_per_particle: particle_mass / grid.spacing,
            dt,
            rng,
            step,
        };
        let result = collide_cells(
            &cell_step,
            0..grid.cells,
            self.bins.offsets(),
            &mut self.local,
        );
        for (s, &i) in order.iter().enumerate() {
            for k in 0..d {
                velocity[k * n + i as usize] = self.local[s][k];
            }
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_function_reference_values() {
        let pi = std::f64::consts::PI;
        for (x, exact) in [
            (0.5, pi.sqrt()),
            (1.0, 1.0),
            (1.5, 0.5 * pi.sqrt()),
            (2.0, 1.0),
            (2.5, 0.75 * pi.sqrt()),
            (3.0, 2.0),
        ] {
            assert!((gamma_function(x) - exact).abs() < 2e-15 * exact, "Γ({x})");
        }
    }

    /// The 3D hard-sphere ⟨g⟩ = 4√(T/π) and mean speed c̄ = √(8T/π) (Bird 1994, eqs. 4.46,
    /// 4.51); ν = √2 ρ C c̄ for hard spheres, so λ = c̄/ν = 1/(√2 ρ C) = ε at ρ = 1.
    #[test]
    fn hard_sphere_rates_match_the_textbook_formulas() {
        let pi = std::f64::consts::PI;
        let t = 1.7;
        assert!((maxwellian_speed_moment(3, 1.0, 2.0 * t) - 4.0 * (t / pi).sqrt()).abs() < 1e-14);
        assert!((maxwellian_speed_moment(3, 1.0, t) - (8.0 * t / pi).sqrt()).abs() < 1e-14);
        assert!((maxwellian_speed_moment(2, 1.0, t) - (0.5 * pi * t).sqrt()).abs() < 1e-14);
        let eps = 0.03;
        let rate = CollisionRate::new(eps, Molecule::HardSphere, 3);
        assert!((rate.coefficient - 1.0 / (2f64.sqrt() * eps)).abs() < 1e-12 * rate.coefficient);
        let nu = rate.equilibrium_frequency(1.0, 1.0);
        assert!((maxwellian_speed_moment(3, 1.0, 1.0) / nu - eps).abs() < 1e-15);
        // Maxwell molecules: ν = ρ C independent of T.
        let maxwell = CollisionRate::new(eps, Molecule::VariableHardSphere { omega: 1.0 }, 3);
        assert_eq!(maxwell.pair_rate(0.3), maxwell.pair_rate(7.0));
    }

    /// One collision conserves momentum and energy to round-off and keeps |g|.
    #[test]
    fn a_collision_conserves_momentum_and_energy_to_round_off() {
        let rng = CounterRng::new(5);
        for components in [2, 3] {
            for k in 0..1000u64 {
                let u = |s| rng.uniform(k, 0, s) * 4.0 - 2.0;
                let vi = [u(Stream::VelocityFirst), u(Stream::VelocitySecond), 0.0];
                let mut vj = [u(Stream::VelocityYFirst), u(Stream::VelocityYSecond), 0.0];
                if components == 3 {
                    vj[2] = u(Stream::VelocityZFirst);
                }
                let (a, b) = collide(
                    vi,
                    vj,
                    components,
                    rng.uniform(k, 0, Stream::ScatteringPolar),
                    rng.uniform(k, 0, Stream::ScatteringAzimuth),
                );
                let energy = |x: [f64; 3]| 0.5 * x.iter().map(|c| c * c).sum::<f64>();
                let e0 = energy(vi) + energy(vj);
                let scale = e0.max(1.0);
                for c in 0..3 {
                    let dp = (a[c] + b[c]) - (vi[c] + vj[c]);
                    assert!(dp.abs() <= 8.0 * f64::EPSILON * scale, "momentum {c}: {dp}");
                }
                let de = energy(a) + energy(b) - e0;
                assert!(de.abs() <= 8.0 * f64::EPSILON * scale, "energy: {de}");
                if components == 2 {
                    assert_eq!((a[2], b[2]), (0.0, 0.0));
                }
            }
        }
    }
}
