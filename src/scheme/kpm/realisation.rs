//! Realisation of moments (seed sec. 4, the "consistency relation" after eq. 4.6): a kinetic
//! function G(Φ, v) with ∫G dv = Φ and ∫v G dv = F(Φ), for the 1D Euler equations and for
//! Burgers' equation.
//!
//! # Euler with d = 1, 2 or 3 velocity components and any γ ≤ (d + 2)/d
//! The particles move in one space dimension but carry d velocity components (scene key
//! `scheme.velocity_components`). With the product equilibrium
//! f = ρ Πₖ T^{−1/2} f*((vₖ − uₖ)/√T) (u = (u, 0, 0) in a 1D flow) the translational energy is
//! ρ|u|²/2 + d ρT/2, i.e. the gas with d translational degrees of freedom, γ = (d + 2)/d:
//! γ = 3 for d = 1 (the seed's formula), 2 for d = 2, 5/3 for d = 3 (the monatomic gas). A
//! gas with K further (internal) degrees of freedom is realised by letting every particle carry
//! an internal energy per unit mass ε; in equilibrium ε = K T/2 (the mean of the
//! Borgnakke–Larsen internal-energy distribution; kept deterministic here, which leaves the
//! moments below unchanged and adds no noise). The kinetic function is
//! G = (1, vₓ, |v|²/2 + KT/2) f and, with the consistency moments m₀ = m₂ = 1, m₁ = m₃ = 0 of
//! f* in every component (`equilibrium.rs`) and ∫vₓ v_y² f = ρuT,
//!
//! ```text
//!     ∫G   = (ρ, ρu, ρu²/2 + (d + K)ρT/2)               = (ρ, ρu, E),
//!     ∫vₓG = (ρu, ρu² + ρT, (ρu²/2 + (d + 2 + K)ρT/2) u)  = (ρu, ρu² + p, (E + p)u),
//! ```
//!
//! with p = ρT and ρe = (d + K) p/2, i.e. γ = (d + 2 + K)/(d + K), K = 2/(γ − 1) − d:
//! with d = 1, γ = 3 ↔ K = 0, γ = 5/3 ↔ K = 2, γ = 7/5 ↔ K = 4; with d = 3, γ = 5/3 ↔ K = 0,
//! γ = 7/5 ↔ K = 2 (the rotational modes of a diatomic gas). γ > (d + 2)/d would need K < 0
//! and is refused with an error that names d and the largest γ it realises.
//!
//! # Burgers
//! Φ = u, F(u) = u²/2. The two-delta realisation
//!
//! ```text
//!     G(u, v) = (u/2) [δ(v) + δ(v − u)]
//! ```
//!
//! has ∫G = u and ∫vG = (u/2)·u = u²/2. It is the member c = |u|/2 of the family
//! (u/2)[δ(v − u/2 + c) + δ(v − u/2 − c)] (every member has the right moments), the one whose
//! atoms just enclose the characteristic speed F'(u) = u — the sub-characteristic condition of
//! relaxation schemes (Jin & Xin 1995), needed for the kinetic scheme to be entropy stable.
//! Brenier's transport-collapse function χ(u, v) = 1 for 0 < v < u, −1 for u < v < 0, 0
//! otherwise, is the continuous alternative (∫χ = u, ∫vχ = u²/2), see [`burgers_indicator`].

use super::equilibrium::Equilibrium;

/// γ > (d + 2)/d (or not > 1) has no realisation with d velocity components and K ≥ 0
/// internal degrees of freedom; d outside 1..=3 is no velocity space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnrealisableGamma {
    pub gamma: f64,
    pub velocity_components: usize,
}

impl std::fmt::Display for UnrealisableGamma {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let d = self.velocity_components;
        if !(1..=3).contains(&d) {
            return write!(f, "velocity_components = {d}: kpm realises 1, 2 or 3");
        }
        write!(
            f,
            "gamma = {} cannot be realised with {d} velocity component(s): kpm needs 1 < gamma <= (d + 2)/d = {}",
            self.gamma,
            (d as f64 + 2.0) / d as f64
        )
    }
}

impl std::error::Error for UnrealisableGamma {}

/// The Euler equilibrium of one shape with K internal degrees of freedom (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerRealisation {
    pub shape: Equilibrium,
    /// K = 2/(γ − 1) − d ≥ 0.
    pub internal_dof: f64,
    /// d, the number of velocity components each particle carries (1, 2 or 3).
    pub velocity_components: usize,
}

impl EulerRealisation {
    /// One velocity component (the seed's formula).
    pub fn new(shape: Equilibrium, gamma: f64) -> Result<Self, UnrealisableGamma> {
        Self::with_components(shape, gamma, 1)
    }

    /// d velocity components, K = 2/(γ − 1) − d internal degrees of freedom (module docs).
    pub fn with_components(
        shape: Equilibrium,
        gamma: f64,
        velocity_components: usize,
    ) -> Result<Self, UnrealisableGamma> {
        let d = velocity_components as f64;
        let refused = UnrealisableGamma {
            gamma,
            velocity_components,
        };
        let realisable = (1..=3).contains(&velocity_components)
            && gamma.is_finite()
            && gamma > 1.0
            && gamma <= (d + 2.0) / d * (1.0 + 1e-12);
        if !realisable {
            return Err(refused);
        }
        // γ = (d + 2)/d written in decimal rounds K to ±1e−15: that is the gas without
        // internal energy.
        let k = 2.0 / (gamma - 1.0) - d;
        Ok(Self {
            shape,
            internal_dof: if k < 1e-9 { 0.0 } else { k },
            velocity_components,
        })
    }

    /// γ = (d + 2 + K)/(d + K).
    pub fn gamma(&self) -> f64 {
        let d = self.velocity_components as f64;
        (self.internal_dof + d + 2.0) / (self.internal_dof + d)
    }

    /// (d + K)/2: the thermal energy per unit mass is this times T.
    pub fn thermal_factor(&self) -> f64 {
        0.5 * (self.velocity_components as f64 + self.internal_dof)
    }

    /// (d − 1 + K)/2: the thermal energy per unit mass and unit T of the transverse
    /// components and the internal modes, which travel with vₓ in the energy flux.
    fn transverse_factor(&self) -> f64 {
        0.5 * ((self.velocity_components - 1) as f64 + self.internal_dof)
    }

    /// ∫ v^k f(v) dv = ρ Σ_j C(k, j) u^{k−j} T^{j/2} m_j from the shape's exact moments.
    pub fn velocity_moment(&self, rho: f64, u: f64, temperature: f64, k: u32) -> f64 {
        let sqrt_t = temperature.sqrt();
        let mut binomial = 1.0;
        let mut sum = 0.0;
        for j in 0..=k {
            sum += binomial * u.powi((k - j) as i32) * sqrt_t.powi(j as i32) * self.shape.moment(j);
            binomial = binomial * (k - j) as f64 / (j + 1) as f64;
        }
        rho * sum
    }

    /// Φ = ∫(1, vₓ, |v|²/2 + KT/2) f dv (ρ, u along x; the transverse means are zero).
    pub fn conserved(&self, rho: f64, u: f64, temperature: f64) -> [f64; 3] {
        let m = |k| self.velocity_moment(rho, u, temperature, k);
        [
            m(0),
            m(1),
            0.5 * m(2) + self.transverse_factor() * temperature * m(0),
        ]
    }

    /// F(Φ) = ∫vₓ(1, vₓ, |v|²/2 + KT/2) f dv.
    pub fn flux(&self, rho: f64, u: f64, temperature: f64) -> [f64; 3] {
        let m = |k| self.velocity_moment(rho, u, temperature, k);
        [
            m(1),
            m(2),
            0.5 * m(3) + self.transverse_factor() * temperature * m(1),
        ]
    }
}

/// The atoms (velocity, weight) of the two-delta Burgers realisation G(u, v) = (u/2)[δ(v) +
/// δ(v − u)] (module docs).
pub fn burgers_two_delta(u: f64) -> [(f64, f64); 2] {
    [(0.0, 0.5 * u), (u, 0.5 * u)]
}

/// Brenier's transport-collapse realisation of Burgers' equation: χ(u, v) = 1 for 0 < v < u,
/// −1 for u < v < 0, else 0.
pub fn burgers_indicator(u: f64, v: f64) -> f64 {
    if 0.0 < v && v < u {
        1.0
    } else if u < v && v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn internal_degrees_of_freedom_of_common_gases() {
        let k = |g| {
            EulerRealisation::new(Equilibrium::Maxwellian, g)
                .unwrap()
                .internal_dof
        };
        assert_eq!(k(3.0), 0.0);
        assert!((k(5.0 / 3.0) - 2.0).abs() < 1e-14);
        assert!((k(1.4) - 4.0).abs() < 1e-14);
        assert!(EulerRealisation::new(Equilibrium::Kaniel, 3.5).is_err());
        assert!(EulerRealisation::new(Equilibrium::Kaniel, 1.0).is_err());
        let r = EulerRealisation::new(Equilibrium::Kaniel, 1.4).unwrap();
        assert!((r.gamma() - 1.4).abs() < 1e-14);
    }

    #[test]
    fn velocity_space_sets_the_largest_gamma() {
        let k = |g, d| {
            EulerRealisation::with_components(Equilibrium::Maxwellian, g, d).map(|r| r.internal_dof)
        };
        assert_eq!(k(2.0, 2), Ok(0.0));
        assert!((k(1.4, 2).unwrap() - 3.0).abs() < 1e-14);
        assert_eq!(k(5.0 / 3.0, 3), Ok(0.0));
        assert!((k(1.4, 3).unwrap() - 2.0).abs() < 1e-14);
        let refused = k(1.8, 3).unwrap_err();
        assert!(
            refused.to_string().contains("(d + 2)/d = 1.666"),
            "{refused}"
        );
        assert!(k(1.4, 4).unwrap_err().to_string().contains("1, 2 or 3"));
        let r = EulerRealisation::with_components(Equilibrium::Kaniel, 1.4, 3).unwrap();
        assert!((r.gamma() - 1.4).abs() < 1e-14);
        assert!((r.thermal_factor() - 2.5).abs() < 1e-14);
    }
}
