//! Spatial discretisations. Each scheme is a folder and a [`SemiDiscreteSystem`]; this module
//! holds what every scheme shares: the common output [`Fields`] and conserved [`Totals`].

use pmol_integrators::SemiDiscreteSystem;

pub mod fv;
pub mod fvpm;
pub mod kpm;
pub mod sph;

/// Point values of a discrete solution, one row per cell / particle / interpolation point,
/// as written to `final.csv`: `x[,y,z], volume, rho, vx[,vy,vz], p, e` then scheme extras.
/// `volume` is the weight such that Σ volume·|ρ − ρ_exact| is the L1 error.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fields {
    pub dimension: usize,
    /// Positions, `dimension` values per row.
    pub position: Vec<f64>,
    pub volume: Vec<f64>,
    pub rho: Vec<f64>,
    /// Velocities, `dimension` values per row.
    pub velocity: Vec<f64>,
    pub p: Vec<f64>,
    /// Specific internal energy.
    pub e: Vec<f64>,
    /// Scheme-specific extra columns (name, one value per row).
    pub extras: Vec<(String, Vec<f64>)>,
}

impl Fields {
    pub fn len(&self) -> usize {
        self.rho.len()
    }
    pub fn is_empty(&self) -> bool {
        self.rho.is_empty()
    }
}

/// Domain totals of the conserved quantities, for conservation checks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    pub mass: f64,
    pub momentum: [f64; 3],
    pub energy: f64,
}

/// A spatial discretisation of the Euler equations: a semi-discrete system plus what the run
/// command needs to write output and check conservation.
pub trait Scheme: SemiDiscreteSystem {
    /// Spatial dimension (1, 2 or 3).
    fn dimension(&self) -> usize;
    /// The scene name of the scheme (`fv`, `sph`, `fvpm`, `kpm`).
    fn kind(&self) -> &'static str;
    /// The current solution as point values.
    fn fields(&self, x: &[f64]) -> Fields;
    /// Totals of mass, momentum and total energy over the domain.
    fn totals(&self, x: &[f64]) -> Totals;
    /// The physical effects whose terms are in the right-hand side (for the run summary).
    fn active_effects(&self) -> Vec<String>;
    /// The layout of the state vector: (field name, number of unknowns).
    fn state_layout(&self) -> Vec<(String, usize)>;
    /// How many times each active effect's term has been evaluated. An effect that the scene
    /// does not declare is absent (it has no term in the right-hand side to evaluate).
    fn effect_evaluations(&self) -> Vec<(String, u64)> {
        Vec::new()
    }
    /// How often the scheme corrected the state after an accepted step so far, by kind (SPH
    /// with walls: `wall_reflections`, `sph/walls.rs`); empty for a scheme without any.
    fn state_corrections(&self) -> Vec<(String, u64)> {
        Vec::new()
    }
    /// Wall time spent in named parts of the right-hand side so far (seconds), e.g.
    /// `neighbour_search`, for studies that count what accuracy costs.
    fn timings(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
    /// One CSV row per particle (with a header line) when the scene asked for particle dumps
    /// (kpm `scheme.particle_dumps`); `None` otherwise. `pmol run` writes it next to each
    /// snapshot as `particles_<k>.csv` and at the end as `particles_final.csv`.
    fn particle_dump(&self, _x: &[f64]) -> Option<String> {
        None
    }
}
