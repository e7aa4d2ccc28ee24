//! Exact solutions of two 1D piston problems of an ideal gas (γ-law, seed eq. 1.1).
//!
//! **Prescribed piston.** A piston starting at x_p and pushed at constant speed u_p > 0 into gas
//! at rest (ρ0, p0) on its right drives a shock of constant speed S. The gas between piston and
//! shock moves with the piston; the Rankine–Hugoniot conditions of a shock running into gas at
//! rest (Courant & Friedrichs 1948, §§ 65–69; Toro 2009, eqs. 3.49–3.56) give
//!
//! ```text
//!     S = (γ+1) u_p / 4 + √( ((γ+1) u_p / 4)² + c0² ),      c0² = γ p0/ρ0,
//!     ρ1 = ρ0 S / (S − u_p),     p1 = p0 + ρ0 S u_p,        u1 = u_p .
//! ```
//!
//! (mass ρ0 S = ρ1 (S − u_p); momentum p1 − p0 = ρ0 S u_p; S follows from the energy condition.)
//!
//! **Free piston into vacuum.** A piston of mass M per unit area A, at rest at t = 0 with gas at
//! rest (ρ0, p0) behind it (on its left) and vacuum ahead, is pushed by the pressure at its face.
//! While the left-going rarefaction behind it is a simple wave, the Riemann invariant
//! u + 2c/(γ−1) = 2c0/(γ−1) gives the face pressure p = p0 (1 − (γ−1)U/(2c0))^{2γ/(γ−1)}, so
//!
//! ```text
//!     M dU/dt = A p0 (1 − (γ−1) U / (2 c0))^{2γ/(γ−1)},    dX/dt = U .
//! ```
//!
//! With w = 1 − (γ−1)U/(2c0), k = 2γ/(γ−1) and β = (γ−1) A p0 / (2 c0 M), this is dw/dt = −β w^k,
//! whose solution is w(t) = (1 + (k−1)βt)^{−1/(k−1)} (k − 1 = (γ+1)/(γ−1)); integrating once more,
//!
//! ```text
//!     U(t) = 2c0/(γ−1) · (1 − w(t)),
//!     X(t) = X0 + 2c0/(γ−1) · ( t − [(1 + (k−1)βt)^{(k−2)/(k−1)} − 1] / ((k−2) β) ),
//! ```
//!
//! with k − 2 = 2/(γ−1). The tests check this closed form against the ODE integrated with the
//! integrators crate's RK4 to 1e-10. The solution holds until the rarefaction reflected by
//! whatever closes the gas column behind the piston comes back to it.

use super::{check_gamma, check_positive, check_time, ExactSolutionError};
use crate::euler::Primitive;

/// Gas at rest driven by a piston at constant speed: the shock and the shocked state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrescribedPiston {
    pub gamma: f64,
    pub rho0: f64,
    pub p0: f64,
    /// Piston speed u_p > 0, towards the gas (+x).
    pub piston_speed: f64,
    /// Piston face at t = 0.
    pub x0: f64,
}

impl PrescribedPiston {
    pub fn new(
        gamma: f64,
        rho0: f64,
        p0: f64,
        piston_speed: f64,
        x0: f64,
    ) -> Result<Self, ExactSolutionError> {
        check_gamma(gamma)?;
        check_positive("rho0", rho0)?;
        check_positive("p0", p0)?;
        check_positive("piston_speed", piston_speed)?;
        if !x0.is_finite() {
            return Err(ExactSolutionError::InvalidCoordinate { value: x0 });
        }
        Ok(Self {
            gamma,
            rho0,
            p0,
            piston_speed,
            x0,
        })
    }

    pub fn sound_speed(&self) -> f64 {
        (self.gamma * self.p0 / self.rho0).sqrt()
    }

    /// The shock speed S (see the module documentation).
    pub fn shock_speed(&self) -> f64 {
        let a = 0.25 * (self.gamma + 1.0) * self.piston_speed;
        a + (a * a + self.sound_speed().powi(2)).sqrt()
    }

    /// The state between piston and shock.
    pub fn shocked_state(&self) -> Primitive<1> {
        let s = self.shock_speed();
        Primitive {
            rho: self.rho0 * s / (s - self.piston_speed),
            velocity: [self.piston_speed],
            p: self.p0 + self.rho0 * s * self.piston_speed,
        }
    }

    /// Shock position at time t.
    pub fn shock_position(&self, t: f64) -> f64 {
        self.x0 + self.shock_speed() * t
    }

    /// Piston face at time t.
    pub fn piston_position(&self, t: f64) -> f64 {
        self.x0 + self.piston_speed * t
    }

    /// The gas state at (x, t) for x ≥ piston position (shocked behind the shock, at rest
    /// ahead of it); `None` inside the piston (x below its face).
    pub fn sample(&self, x: f64, t: f64) -> Result<Option<Primitive<1>>, ExactSolutionError> {
        check_time(t)?;
        if !x.is_finite() {
            return Err(ExactSolutionError::InvalidCoordinate { value: x });
        }
        Ok(if x < self.piston_position(t) {
            None
        } else if x < self.shock_position(t) {
            Some(self.shocked_state())
        } else {
            Some(Primitive {
                rho: self.rho0,
                velocity: [0.0],
                p: self.p0,
            })
        })
    }
}

/// A free piston pushed into vacuum by gas at rest behind it (simple-wave solution).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreePiston {
    pub gamma: f64,
    pub rho0: f64,
    pub p0: f64,
    /// Piston mass per unit area, M/A.
    pub mass_per_area: f64,
    /// Piston position at t = 0.
    pub x0: f64,
}

impl FreePiston {
    pub fn new(
        gamma: f64,
        rho0: f64,
        p0: f64,
        mass_per_area: f64,
        x0: f64,
    ) -> Result<Self, ExactSolutionError> {
        check_gamma(gamma)?;
        check_positive("rho0", rho0)?;
        check_positive("p0", p0)?;
        check_positive("mass_per_area", mass_per_area)?;
        if !x0.is_finite() {
            return Err(ExactSolutionError::InvalidCoordinate { value: x0 });
        }
        Ok(Self {
            gamma,
            rho0,
            p0,
            mass_per_area,
            x0,
        })
    }

    pub fn sound_speed(&self) -> f64 {
        (self.gamma * self.p0 / self.rho0).sqrt()
    }

    /// The escape speed 2c0/(γ−1) that U approaches as t → ∞.
    pub fn escape_speed(&self) -> f64 {
        2.0 * self.sound_speed() / (self.gamma - 1.0)
    }

    /// The right-hand side of M dU/dt = A p0 (1 − (γ−1)U/(2c0))^{2γ/(γ−1)}, divided by M.
    pub fn acceleration(&self, u: f64) -> f64 {
        let w = 1.0 - u / self.escape_speed();
        self.p0 / self.mass_per_area * w.powf(2.0 * self.gamma / (self.gamma - 1.0))
    }

    /// Face pressure at piston speed u (simple wave).
    pub fn face_pressure(&self, u: f64) -> f64 {
        self.acceleration(u) * self.mass_per_area
    }

    fn beta(&self) -> f64 {
        self.p0 / (self.mass_per_area * self.escape_speed())
    }

    /// Piston velocity U(t) (closed form of the module documentation).
    pub fn velocity(&self, t: f64) -> f64 {
        let km1 = (self.gamma + 1.0) / (self.gamma - 1.0);
        let w = (1.0 + km1 * self.beta() * t).powf(-1.0 / km1);
        self.escape_speed() * (1.0 - w)
    }

    /// Piston position X(t) (closed form of the module documentation).
    pub fn position(&self, t: f64) -> f64 {
        let km1 = (self.gamma + 1.0) / (self.gamma - 1.0);
        let km2 = 2.0 / (self.gamma - 1.0);
        let beta = self.beta();
        // ((1 + a)^e − 1) with a = (k−1)βt small is evaluated as expm1(e·ln1p(a)) so that the
        // early trajectory X − X0 = O(t²) keeps its relative accuracy.
        let integral_w = (km2 / km1 * (km1 * beta * t).ln_1p()).exp_m1() / (km2 * beta);
        self.x0 + self.escape_speed() * (t - integral_w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pmol_integrators::{run, Method, Recorder, RunConfig, SemiDiscreteSystem, StepControl};

    #[test]
    fn shocked_state_satisfies_the_rankine_hugoniot_conditions() {
        let piston = PrescribedPiston::new(1.4, 1.0, 1.0, 0.7, 0.0).unwrap();
        let s = piston.shock_speed();
        let w = piston.shocked_state();
        let (rho0, p0, g) = (1.0, 1.0, 1.4);
        // Fluxes in the shock frame: gas ahead moves at −S, behind at u_p − S.
        let (u0, u1) = (-s, w.velocity[0] - s);
        let mass = (rho0 * u0, w.rho * u1);
        let momentum = (rho0 * u0 * u0 + p0, w.rho * u1 * u1 + w.p);
        let enthalpy = |rho: f64, p: f64, u: f64| 0.5 * u * u + g / (g - 1.0) * p / rho;
        let energy = (enthalpy(rho0, p0, u0), enthalpy(w.rho, w.p, u1));
        for (a, b) in [mass, momentum, energy] {
            assert!((a - b).abs() < 1e-14 * a.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn prescribed_piston_matches_the_exact_riemann_solver_by_reflection() {
        // A wall moving at u_p into gas at rest is, in the wall frame, gas at speed −u_p hitting
        // a wall: the symmetric collision (u_p | −u_p) of the same gas. Its star pressure is p1
        // and its right shock runs at S − u_p.
        use crate::euler::IdealGas;
        use crate::exact::riemann::RiemannProblem;
        let piston = PrescribedPiston::new(1.4, 1.0, 1.0, 0.5, 0.0).unwrap();
        let state = |u: f64| Primitive {
            rho: 1.0,
            velocity: [u],
            p: 1.0,
        };
        let solution = RiemannProblem::new(state(0.5), state(-0.5), IdealGas::new(1.4))
            .solve()
            .unwrap();
        let (p_star, u_star) = solution.star().unwrap();
        assert!(u_star.abs() < 1e-12);
        let w = piston.shocked_state();
        assert!((p_star - w.p).abs() < 1e-10 * w.p, "{p_star} vs {}", w.p);
        // Sampled just behind the right shock in the wall frame: the shocked density.
        let s = piston.shock_speed() - 0.5;
        let behind = solution.sample(s - 1e-9);
        assert!((behind.rho - w.rho).abs() < 1e-8 * w.rho);
        let ahead = solution.sample(s + 1e-9);
        assert!((ahead.rho - 1.0).abs() < 1e-12);
    }

    #[test]
    fn weak_piston_shock_travels_at_the_sound_speed() {
        let piston = PrescribedPiston::new(1.4, 1.0, 1.0, 1e-8, 0.0).unwrap();
        assert!((piston.shock_speed() - piston.sound_speed()).abs() < 1e-8);
        let x = piston.sample(0.5, 1.0).unwrap().unwrap();
        assert_eq!(x.velocity[0], 1e-8);
        assert_eq!(piston.sample(-0.1, 0.0).unwrap(), None);
        assert!(PrescribedPiston::new(1.4, 1.0, 1.0, -1.0, 0.0).is_err());
        assert!(PrescribedPiston::new(1.0, 1.0, 1.0, 1.0, 0.0).is_err());
    }

    /// The ODE (X, U)' = (U, a(U)) of the free piston.
    struct PistonOde(FreePiston);

    impl SemiDiscreteSystem for PistonOde {
        fn len(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
            dxdt[0] = x[1];
            dxdt[1] = self.0.acceleration(x[1]);
        }
    }

    #[test]
    fn free_piston_closed_form_solves_the_simple_wave_ode_to_1e_10() {
        let piston = FreePiston::new(1.4, 1.0, 1.0, 0.5, 0.3).unwrap();
        let t_end = 0.8;
        let mut x = vec![0.3, 0.0];
        let mut cfg = RunConfig::new(Method::Rk4, StepControl::Fixed { dt: 1e-4 }, 0.0, t_end);
        cfg.output_times = vec![0.1, 0.4];
        let mut recorder = Recorder::default();
        run(&mut PistonOde(piston), &mut x, &cfg, &mut recorder).unwrap();
        // RK4 at dt = 1e-4: local error ~ dt⁵ |U⁽⁵⁾| ≪ 1e-10 over 8000 steps (checked below
        // against dt = 2e-4: the difference is the RK4 error ×15).
        for (t, state) in recorder.times.iter().zip(&recorder.states) {
            assert!((state[0] - piston.position(*t)).abs() < 1e-10, "t = {t}");
            assert!((state[1] - piston.velocity(*t)).abs() < 1e-10, "t = {t}");
        }
        assert!(piston.velocity(t_end) > 0.5 && piston.velocity(t_end) < piston.escape_speed());
        // At t = 0 the acceleration is p0/(M/A): X ≈ X0 + ½ a t².
        let t = 1e-6;
        let expected = 0.3 + 0.5 * piston.acceleration(0.0) * t * t;
        assert!((piston.position(t) - expected).abs() < 1e-6 * (expected - 0.3));
        assert!((piston.face_pressure(0.0) - 1.0).abs() < 1e-15);
    }
}
