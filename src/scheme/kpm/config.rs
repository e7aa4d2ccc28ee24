//! What a kinetic particle run is, checked once when the configuration is built.

use std::fmt;

use super::boundary::KpmBoundary;
use super::collisions::Collisions;
use super::equilibrium::Equilibrium;
use super::interpolation::Interpolation;
use super::realisation::{EulerRealisation, UnrealisableGamma};

/// Configuration of the 1D kinetic particle method on [lo, hi] (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KpmConfig {
    pub lo: f64,
    pub hi: f64,
    /// Interpolation cells per unit length; the physical domain gets round(resolution·(hi − lo))
    /// cells of equal width.
    pub resolution: usize,
    /// Total number of particles, buffer regions included.
    pub particles: usize,
    pub gamma: f64,
    /// d = 1, 2 or 3 velocity components per particle (`realisation.rs`): γ ≤ (d + 2)/d, the
    /// rest of the energy is carried as K = 2/(γ − 1) − d internal degrees of freedom.
    pub velocity_components: usize,
    pub equilibrium: Equilibrium,
    pub collisions: Collisions,
    pub interpolation: Interpolation,
    pub boundary: KpmBoundary,
    pub seed: u64,
}

/// A configuration or initial condition the scheme cannot run.
#[derive(Clone, Debug, PartialEq)]
pub enum KpmError {
    InvalidInterval {
        lo: f64,
        hi: f64,
    },
    NoCells,
    /// Fewer particles than interpolation cells, or more than the u32 indices of the bins hold.
    ParticleCount {
        particles: usize,
        cells: usize,
    },
    /// γ outside (1, (d + 2)/d], or d outside 1..=3: see `realisation.rs`.
    InvalidGamma(UnrealisableGamma),
    /// DSMC with a velocity space it cannot relax (d = 1) or with internal degrees of freedom
    /// (K > 0, which would need Borgnakke–Larsen exchange, not implemented).
    DsmcVelocitySpace {
        velocity_components: usize,
        gamma: f64,
    },
    /// The initial condition is not a physical state at a cell centre.
    NonPhysicalInitialState {
        cell: usize,
        position: f64,
        quantity: &'static str,
        value: f64,
    },
}

impl fmt::Display for KpmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidInterval { lo, hi } => {
                write!(f, "domain [{lo}, {hi}] must be finite with hi > lo")
            }
            Self::NoCells => f.write_str("resolution gives no interpolation cell in the domain"),
            Self::ParticleCount { particles, cells } => write!(
                f,
                "{particles} particles for {cells} interpolation cells: need at least one per cell and fewer than 2^32"
            ),
            Self::InvalidGamma(e) => e.fmt(f),
            Self::DsmcVelocitySpace {
                velocity_components,
                gamma,
            } => write!(
                f,
                "collisions = dsmc with {velocity_components} velocity component(s) and gamma = {gamma}: \
                 dsmc needs velocity_components = 2 or 3 and no internal energy, i.e. \
                 gamma = (d + 2)/d (2 for d = 2, 5/3 for d = 3)"
            ),
            Self::NonPhysicalInitialState {
                cell,
                position,
                quantity,
                value,
            } => write!(
                f,
                "initial {quantity} = {value} at cell {cell} (x = {position}) is not physical"
            ),
        }
    }
}

impl std::error::Error for KpmError {}

impl KpmConfig {
    /// Cells in [lo, hi].
    pub fn domain_cells(&self) -> usize {
        (self.resolution as f64 * (self.hi - self.lo)).round() as usize
    }

    pub fn buffer_cells(&self) -> usize {
        match self.boundary {
            KpmBoundary::Transmissive { buffer_cells } => buffer_cells,
            _ => 0,
        }
    }

    pub fn validate(&self) -> Result<(), KpmError> {
        if !(self.lo.is_finite() && self.hi.is_finite() && self.hi > self.lo) {
            return Err(KpmError::InvalidInterval {
                lo: self.lo,
                hi: self.hi,
            });
        }
        if self.domain_cells() == 0 {
            return Err(KpmError::NoCells);
        }
        let cells = self.domain_cells() + 2 * self.buffer_cells();
        if self.particles < cells || self.particles >= u32::MAX as usize {
            return Err(KpmError::ParticleCount {
                particles: self.particles,
                cells,
            });
        }
        let realisation = EulerRealisation::with_components(
            self.equilibrium,
            self.gamma,
            self.velocity_components,
        )
        .map_err(KpmError::InvalidGamma)?;
        if matches!(self.collisions, Collisions::Dsmc { .. })
            && (self.velocity_components < 2 || realisation.internal_dof > 1e-12)
        {
            return Err(KpmError::DsmcVelocitySpace {
                velocity_components: self.velocity_components,
                gamma: self.gamma,
            });
        }
        Ok(())
    }
}
