//! The collision step T of the splitting (seed eq. 4.6, ∂f/∂t = Q(f)/ε).
//!
//! - `projection`: ε → 0, every particle is resampled from the local equilibrium after every
//!   free-streaming step (the projection phase of the seed's Euler-limit scheme).
//! - `bgk`: the BGK model Q(f) = f_eq − f (Bhatnagar, Gross & Krook 1954). Its exact solution
//!   over a step, f(t + Δt) = e^{−Δt/ε} f + (1 − e^{−Δt/ε}) f_eq, is realised by resampling each
//!   particle independently with probability 1 − e^{−Δt/ε} (the usual particle-BGK scheme,
//!   e.g. Gallis & Torczynski 2011). ε is the relaxation time; ε → 0 gives `projection`,
//!   ε → ∞ gives `none`.
//! - `dsmc`: Bird's direct simulation Monte Carlo with no-time-counter (NTC) pair selection
//!   and hard-sphere or variable-hard-sphere molecules (`dsmc.rs`); ε is the mean free path
//!   c̄/ν of the reference state ρ = 1, T = 1, so ε → 0 is the Euler limit and ε → ∞ free
//!   molecular flow. It needs d = 2 or 3 velocity components: with one component a binary
//!   collision of two equal masses that conserves momentum and energy can only exchange the
//!   two velocities, which leaves the velocity distribution unchanged.
//! - `none`: free molecular flow, f is only transported.

use std::fmt;

pub use super::dsmc::Molecule;

/// The collision model of a kinetic particle run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Collisions {
    Projection,
    Bgk { knudsen: f64 },
    Dsmc { knudsen: f64, molecule: Molecule },
    None,
}

/// A collision model that cannot be built from the scene's values.
#[derive(Clone, Debug, PartialEq)]
pub enum CollisionsError {
    UnknownName(String),
    /// `bgk` and `dsmc` need ε = physics.knudsen.
    MissingKnudsen(&'static str),
    /// ε given for a model that does not read it.
    KnudsenNotUsed(&'static str),
    InvalidKnudsen(f64),
    UnknownMolecule(String),
    /// VHS ω outside [1/2, 1].
    InvalidOmega(f64),
    /// `molecule`/`omega` given for a model other than dsmc, or `omega` without `vhs`.
    MoleculeNotUsed(&'static str),
}

impl fmt::Display for CollisionsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnknownName(name) => write!(
                f,
                "unknown collisions '{name}'; expected one of: projection, bgk, dsmc, none"
            ),
            Self::MissingKnudsen(model) => {
                write!(f, "collisions = \"{model}\" needs physics.knudsen (ε)")
            }
            Self::KnudsenNotUsed(model) => write!(
                f,
                "physics.knudsen does not apply to collisions = \"{model}\" (only bgk and dsmc read it)"
            ),
            Self::InvalidKnudsen(k) => write!(f, "physics.knudsen = {k} must be positive"),
            Self::UnknownMolecule(name) => write!(
                f,
                "unknown molecule '{name}'; expected one of: hard_sphere, vhs"
            ),
            Self::InvalidOmega(omega) => write!(
                f,
                "scheme.omega = {omega}: the VHS viscosity exponent must lie in [0.5, 1] \
                 (0.5 hard sphere, 1 Maxwell molecules)"
            ),
            Self::MoleculeNotUsed(what) => write!(f, "{what}"),
        }
    }
}

impl std::error::Error for CollisionsError {}

impl Collisions {
    /// Parses the scene's `collisions` name with `physics.knudsen`; dsmc gets hard spheres
    /// (see [`Collisions::from_scene`] for the molecule keys).
    pub fn from_name(name: &str, knudsen: Option<f64>) -> Result<Self, CollisionsError> {
        Self::from_scene(name, knudsen, None, None)
    }

    /// Parses `scheme.collisions`, `physics.knudsen`, `scheme.molecule` (`hard_sphere`, the
    /// default, or `vhs`) and `scheme.omega` (VHS viscosity exponent ω, default 0.81, argon).
    pub fn from_scene(
        name: &str,
        knudsen: Option<f64>,
        molecule: Option<&str>,
        omega: Option<f64>,
    ) -> Result<Self, CollisionsError> {
        let needs_knudsen = |model: &'static str| match knudsen {
            Some(k) if k.is_finite() && k > 0.0 => Ok(k),
            Some(k) => Err(CollisionsError::InvalidKnudsen(k)),
            None => Err(CollisionsError::MissingKnudsen(model)),
        };
        if name != "dsmc" && (molecule.is_some() || omega.is_some()) {
            return Err(CollisionsError::MoleculeNotUsed(
                "scheme.molecule and scheme.omega apply to collisions = \"dsmc\" only",
            ));
        }
        let model = match name {
            "projection" => Self::Projection,
            "none" => Self::None,
            "bgk" => {
                return Ok(Self::Bgk {
                    knudsen: needs_knudsen("bgk")?,
                })
            }
            "dsmc" => {
                let molecule = match (molecule.unwrap_or("hard_sphere"), omega) {
                    ("hard_sphere", None) => Molecule::HardSphere,
                    ("hard_sphere", Some(_)) => {
                        return Err(CollisionsError::MoleculeNotUsed(
                            "scheme.omega applies to molecule = \"vhs\" only",
                        ))
                    }
                    ("vhs", omega) => {
                        let omega = omega.unwrap_or(Molecule::ARGON_OMEGA);
                        if !(0.5..=1.0).contains(&omega) {
                            return Err(CollisionsError::InvalidOmega(omega));
                        }
                        Molecule::VariableHardSphere { omega }
                    }
                    (other, _) => return Err(CollisionsError::UnknownMolecule(other.to_string())),
                };
                return Ok(Self::Dsmc {
                    knudsen: needs_knudsen("dsmc")?,
                    molecule,
                });
            }
            other => return Err(CollisionsError::UnknownName(other.to_string())),
        };
        match knudsen {
            Some(_) => Err(CollisionsError::KnudsenNotUsed(model.name())),
            None => Ok(model),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Self::Projection => "projection",
            Self::Bgk { .. } => "bgk",
            Self::Dsmc { .. } => "dsmc",
            Self::None => "none",
        }
    }

    /// The probability that a particle is resampled from the local equilibrium in a step of
    /// length dt (0 for dsmc, whose collisions are binary, `dsmc.rs`).
    pub fn resampling_probability(&self, dt: f64) -> f64 {
        match *self {
            Self::Projection => 1.0,
            // −expm1(−x) = 1 − e^{−x} without cancellation for small dt/ε.
            Self::Bgk { knudsen } => -(-dt / knudsen).exp_m1(),
            Self::Dsmc { .. } | Self::None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bgk_probability_interpolates_between_the_limits() {
        let p = |k: f64| Collisions::Bgk { knudsen: k }.resampling_probability(1e-3);
        assert!((p(1e-3) - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        assert!((p(1e3) - 1e-6).abs() < 1e-12);
        assert!(p(1e-8) == 1.0);
        assert_eq!(Collisions::Projection.resampling_probability(0.1), 1.0);
        assert_eq!(Collisions::None.resampling_probability(0.1), 0.0);
    }

    #[test]
    fn scene_names_and_knudsen_are_checked() {
        assert_eq!(
            Collisions::from_name("projection", None),
            Ok(Collisions::Projection)
        );
        assert_eq!(
            Collisions::from_name("bgk", Some(0.1)),
            Ok(Collisions::Bgk { knudsen: 0.1 })
        );
        assert_eq!(
            Collisions::from_name("bgk", None),
            Err(CollisionsError::MissingKnudsen("bgk"))
        );
        assert!(Collisions::from_name("none", Some(1.0)).is_err());
        assert!(Collisions::from_name("bgk", Some(-1.0)).is_err());
        assert!(Collisions::from_name("dsmc", None).is_err());
        assert_eq!(
            Collisions::from_name("dsmc", Some(0.5)),
            Ok(Collisions::Dsmc {
                knudsen: 0.5,
                molecule: Molecule::HardSphere
            })
        );
        assert!(Collisions::from_name("elastic", None).is_err());
    }

    #[test]
    fn molecule_keys_are_checked() {
        let vhs = Collisions::from_scene("dsmc", Some(1.0), Some("vhs"), None).unwrap();
        assert_eq!(
            vhs,
            Collisions::Dsmc {
                knudsen: 1.0,
                molecule: Molecule::VariableHardSphere { omega: 0.81 }
            }
        );
        assert!(Collisions::from_scene("dsmc", Some(1.0), Some("vhs"), Some(1.2)).is_err());
        assert!(Collisions::from_scene("dsmc", Some(1.0), Some("hard_sphere"), Some(0.7)).is_err());
        assert!(Collisions::from_scene("dsmc", Some(1.0), Some("lennard_jones"), None).is_err());
        assert!(Collisions::from_scene("bgk", Some(1.0), Some("vhs"), None).is_err());
    }
}
