//! The thermal energy equation (seed eq. 2.8) in its symmetric form with viscous heating:
//!
//! ```text
//!     du_i/dt = ½ Σ_j m_j (P_i/ρ_i² + P_j/ρ_j² + Π_ij) (v_i − v_j)·∇W_ij .
//! ```
//!
//! Summed over particles with weights m_i, this is exactly minus the kinetic-energy rate of the
//! momentum equation (`momentum.rs`): Σ_i m_i v_i·dv_i/dt = −½ Σ_ij m_i m_j (…) v_ij·∇W_ij by
//! the antisymmetry of ∇W_ij. The total energy Σ m (½|v|² + u) is therefore a constant of the
//! semi-discrete system (Monaghan 1992, eq. 2.23).
//!
//! The seed's own, one-sided form ([`EnergyForm::OneSided`])
//!
//! ```text
//!     du_i/dt = Σ_j m_j (P_i/ρ_i² + ½ Π_ij) (v_i − v_j)·∇W_ij                          (2.8)
//! ```
//!
//! conserves the same total (swap i and j in the P_j/ρ_j² part of the kinetic-energy rate) but
//! is proportional to P_i = (γ − 1) ρ_i u_i: in continuous time u_i cannot cross zero. The
//! symmetric form lets the neighbour's pressure P_j cool particle i; next to a pressure jump
//! of 10⁵ (Toro test 3) that drives u_i of the low-pressure particle below zero within the
//! first step, which `after_step` reports as an error. The one-sided form is the remedy for
//! such strong shocks (Monaghan 1992, sec. 2.4, discusses both).

use super::pair::Pair;

/// Which form of seed eq. 2.8 the thermal energy equation uses (scene key `scheme.energy`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnergyForm {
    /// ½ Σ_j m_j (P_i/ρ_i² + P_j/ρ_j² + Π_ij) v_ij·∇W_ij (the default).
    #[default]
    Symmetric,
    /// Σ_j m_j (P_i/ρ_i² + ½ Π_ij) v_ij·∇W_ij (seed eq. 2.8 as written, plus viscous heating).
    OneSided,
}

impl EnergyForm {
    pub fn name(self) -> &'static str {
        match self {
            Self::Symmetric => "symmetric",
            Self::OneSided => "one_sided",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "symmetric" => Some(Self::Symmetric),
            "one_sided" => Some(Self::OneSided),
            _ => None,
        }
    }

    /// The pair's contribution to du_i/dt, with `own` = P_i/ρ_i², `factor` =
    /// P_i/ρ_i² + P_j/ρ_j² + Π_ij and `pi` = Π_ij.
    #[inline]
    pub fn rate<const D: usize>(
        self,
        mass: f64,
        own: f64,
        factor: f64,
        pi: f64,
        pair: &Pair<D>,
    ) -> f64 {
        match self {
            Self::Symmetric => energy_rate(mass, factor, pair),
            Self::OneSided => mass * (own + 0.5 * pi) * pair.dv_dot_grad,
        }
    }
}

/// The pair's contribution to du_i/dt, with `factor` = P_i/ρ_i² + P_j/ρ_j² + Π_ij.
#[inline]
pub fn energy_rate<const D: usize>(mass: f64, factor: f64, pair: &Pair<D>) -> f64 {
    0.5 * mass * factor * pair.dv_dot_grad
}
