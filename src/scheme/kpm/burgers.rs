//! The kinetic particle method for Burgers' equation ∂ₜu + ∂ₓ(u²/2) = 0, the scalar law of
//! the seed's "realisation of moments" (seed sec. 4, after eq. 4.6): particles carry the
//! conserved quantity Φ = u instead of mass.
//!
//! # Realisation
//! The kinetic function is the two-delta G(u, v) = (u/2)[δ(v) + δ(v − u)] of
//! [`super::realisation::burgers_two_delta`]: ∫G dv = u and ∫vG dv = u²/2 = F(u). Each
//! particle carries the same weight w of Φ (u ≥ 0: the weights are positive), so the particle
//! density is u/w. The projection phase gives, in every interpolation cell, half of the
//! particles the velocity 0 and the other half the velocity u_c of the cell (u(xᵢ) with kernel
//! interpolation), i.e. the two atoms with their weights u/2. The split is exact, not drawn:
//! the cell's members in index order alternate between the atoms from a random start (the one
//! random number per cell and step, from the counter (seed, step, cell)), so the realised flux
//! is u_c²/2 up to one particle per cell. Φ is conserved exactly: particles are never created
//! or destroyed. The atoms 0 and u enclose the characteristic speed F'(u) = u (sub-characteristic
//! condition, `realisation.rs`), so the scheme is a monotone upwind-like kinetic scheme for
//! u ≥ 0 and picks the entropy solution.
//!
//! # Exact solution
//! The Riemann problem u_L | u_R at x₀: a shock of speed (u_L + u_R)/2 when u_L > u_R, else the
//! rarefaction u = clamp((x − x₀)/t, u_L, u_R) ([`exact_riemann`]).

use rayon::prelude::*;

use super::boundary::KpmBoundary;
use super::interpolation::{Bins, CellGrid, Interpolation, OUTSIDE};
use super::rng::{CounterRng, Stream};
use crate::kernel::Kernel;
use crate::scheme::{Fields, Scheme, Totals};
use pmol_integrators::{AfterStep, Partition, SemiDiscreteSystem, StableStep, SystemError};

/// The step counter of the initial projection (distinct from every time step).
const INITIAL_STEP: u64 = u64::MAX;

/// The exact entropy solution of the Burgers Riemann problem at (x, t), t > 0.
pub fn exact_riemann(x0: f64, left: f64, right: f64, x: f64, t: f64) -> f64 {
    let xi = (x - x0) / t;
    if left > right {
        if xi < 0.5 * (left + right) {
            left
        } else {
            right
        }
    } else {
        xi.clamp(left, right)
    }
}

/// Configuration of the Burgers kinetic particle method on [lo, hi].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BurgersConfig {
    pub lo: f64,
    pub hi: f64,
    /// Interpolation cells per unit length.
    pub resolution: usize,
    /// Total number of particles, buffers included.
    pub particles: usize,
    pub interpolation: Interpolation,
    pub boundary: KpmBoundary,
    pub seed: u64,
}

/// A configuration or initial condition the Burgers scheme cannot run.
#[derive(Clone, Debug, PartialEq)]
pub enum BurgersError {
    InvalidInterval {
        lo: f64,
        hi: f64,
    },
    NoCells,
    ParticleCount {
        particles: usize,
        cells: usize,
    },
    /// u < 0 (or not finite) somewhere: the particles carry positive weights.
    NegativeValue {
        position: f64,
        value: f64,
    },
    /// u = 0 everywhere: no particle can carry it.
    NothingToCarry,
}

impl std::fmt::Display for BurgersError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::InvalidInterval { lo, hi } => {
                write!(f, "domain [{lo}, {hi}] must be finite with hi > lo")
            }
            Self::NoCells => f.write_str("resolution gives no interpolation cell in the domain"),
            Self::ParticleCount { particles, cells } => write!(
                f,
                "{particles} particles for {cells} interpolation cells: need at least one per cell and fewer than 2^32"
            ),
            Self::NegativeValue { position, value } => write!(
                f,
                "burgers: initial u = {value} at x = {position}; the kinetic particles carry u ≥ 0 only"
            ),
            Self::NothingToCarry => f.write_str("burgers: the initial u is zero everywhere"),
        }
    }
}

impl std::error::Error for BurgersError {}

/// The Burgers kinetic particle method (module docs). State: positions, then velocities.
#[derive(Clone, Debug)]
pub struct BurgersKpm {
    config: BurgersConfig,
    grid: CellGrid,
    domain_cells: std::ops::Range<usize>,
    /// w, the amount of Φ = u each particle carries.
    weight: f64,
    bins: Bins,
    values: Vec<f64>,
    steps: u64,
    particle_dumps: bool,
}

impl BurgersKpm {
    /// Particles at the quantiles of the initial u (piecewise constant per cell), then one
    /// projection onto the two-delta equilibrium.
    pub fn new<F: Fn(f64) -> f64>(
        config: BurgersConfig,
        initial: F,
    ) -> Result<(Self, Vec<f64>), BurgersError> {
        let BurgersConfig { lo, hi, .. } = config;
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(BurgersError::InvalidInterval { lo, hi });
        }
        let cells = (config.resolution as f64 * (hi - lo)).round() as usize;
        if cells == 0 {
            return Err(BurgersError::NoCells);
        }
        let buffer = match config.boundary {
            KpmBoundary::Transmissive { buffer_cells } => buffer_cells,
            _ => 0,
        };
        let spacing = (hi - lo) / cells as f64;
        let grid = CellGrid {
            lo: lo - buffer as f64 * spacing,
            spacing,
            cells: cells + 2 * buffer,
            periodic: config.boundary == KpmBoundary::Periodic,
        };
        let n = config.particles;
        if n < grid.cells || n >= u32::MAX as usize {
            return Err(BurgersError::ParticleCount {
                particles: n,
                cells: grid.cells,
            });
        }
        let mut values = Vec::with_capacity(grid.cells);
        for c in 0..grid.cells {
            let x = grid.centre(c);
            let u = initial(x);
            if !(u.is_finite() && u >= 0.0) {
                return Err(BurgersError::NegativeValue {
                    position: x,
                    value: u,
                });
            }
            values.push(u);
        }
        let total: f64 = values.iter().map(|u| u * spacing).sum();
        if total <= 0.0 {
            return Err(BurgersError::NothingToCarry);
        }
        let weight = total / n as f64;
        let mut state = vec![0.0; 2 * n];
        let (mut cell, mut below) = (0, 0.0);
        for (i, x) in state[..n].iter_mut().enumerate() {
            let s = (i as f64 + 0.5) * weight;
            while cell + 1 < grid.cells && s > below + values[cell] * spacing {
                below += values[cell] * spacing;
                cell += 1;
            }
            let inside = ((s - below) / (values[cell] * spacing)).clamp(0.0, 1.0);
            *x = grid.lo + (cell as f64 + inside) * spacing;
        }
        let mut scheme = Self {
            config,
            grid,
            domain_cells: buffer..buffer + cells,
            weight,
            bins: Bins::default(),
            values: Vec::new(),
            steps: 0,
            particle_dumps: false,
        };
        let (position, velocity) = state.split_at_mut(n);
        scheme.project(INITIAL_STEP, position, velocity);
        Ok((scheme, state))
    }

    /// Makes [`Scheme::particle_dump`] return the particles (scene key `scheme.particle_dumps`).
    pub fn with_particle_dumps(mut self, on: bool) -> Self {
        self.particle_dumps = on;
        self
    }

    pub fn weight(&self) -> f64 {
        self.weight
    }

    pub fn grid(&self) -> &CellGrid {
        &self.grid
    }

    /// u at the cell centres: w·(members)/Δx, or Σ w W(x_c − xᵢ, Δx) with the kernel.
    fn interpolate(
        grid: &CellGrid,
        bins: &Bins,
        interpolation: Interpolation,
        weight: f64,
        position: &[f64],
        out: &mut Vec<f64>,
    ) {
        out.resize(grid.cells, 0.0);
        out.par_iter_mut().enumerate().for_each(|(c, u)| {
            *u = match interpolation {
                Interpolation::Cells => weight * bins.members(c).len() as f64 / grid.spacing,
                Interpolation::Kernel(kernel) => {
                    let h = grid.spacing;
                    let reach = kernel.support().ceil() as i64;
                    let centre = grid.centre(c);
                    let mut sum = 0.0;
                    for offset in -reach..=reach {
                        let mut k = c as i64 + offset;
                        if grid.periodic {
                            k = k.rem_euclid(grid.cells as i64);
                        } else if !(0..grid.cells as i64).contains(&k) {
                            continue;
                        }
                        for &j in bins.members(k as usize) {
                            let mut dx = centre - position[j as usize];
                            if grid.periodic {
                                let period = grid.cells as f64 * grid.spacing;
                                dx -= period * (dx / period).round();
                            }
                            sum += weight * kernel.value::<1>(dx.abs(), h);
                        }
                    }
                    sum
                }
            };
        });
    }

    /// The projection phase of the module docs.
    fn project(&mut self, step: u64, position: &[f64], velocity: &mut [f64]) {
        let grid = self.grid;
        self.bins.rebuild(&grid, position);
        Self::interpolate(
            &grid,
            &self.bins,
            self.config.interpolation,
            self.weight,
            position,
            &mut self.values,
        );
        let (bins, values) = (&self.bins, &self.values);
        let rng = CounterRng::new(self.config.seed);
        let by_position = matches!(self.config.interpolation, Interpolation::Kernel(_));
        // Rank of each particle within its cell: its slot in the cell-sorted order.
        let offsets = bins.offsets();
        velocity.par_iter_mut().enumerate().for_each(|(i, v)| {
            let c = bins.cell(i);
            if c == OUTSIDE {
                return;
            }
            let c = c as usize;
            let members = bins.members(c);
            let rank = members.partition_point(|&j| (j as usize) < i);
            debug_assert!(offsets[c] + rank < offsets[c + 1]);
            let start = (rng.uniform(step, c as u64, Stream::Collision) * 2.0) as usize;
            *v = if (rank + start).is_multiple_of(2) {
                0.0
            } else if by_position {
                let s = ((position[i] - grid.lo) / grid.spacing - 0.5)
                    .clamp(0.0, (grid.cells - 1) as f64);
                let a = (s.floor() as usize).min(grid.cells - 1);
                let b = (a + 1).min(grid.cells - 1);
                let t = s - a as f64;
                (1.0 - t) * values[a] + t * values[b]
            } else {
                values[c]
            };
        });
    }
}

impl SemiDiscreteSystem for BurgersKpm {
    fn len(&self) -> usize {
        2 * self.config.particles
    }

    /// Free streaming ẋᵢ = vᵢ, v̇ᵢ = 0 (seed eq. 4.5).
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        let n = self.config.particles;
        dxdt[..n].copy_from_slice(&x[n..]);
        dxdt[n..].fill(0.0);
    }

    /// Δx / max u: no particle crosses more than one cell per step.
    fn stable_step(&mut self, _t: f64, x: &[f64]) -> Option<StableStep> {
        let n = self.config.particles;
        let fastest = x[n..].par_iter().map(|v| v.abs()).reduce(|| 0.0, f64::max);
        Some(StableStep {
            dt: self.grid.spacing / fastest.max(f64::MIN_POSITIVE),
            limited_by: "cfl",
        })
    }

    fn partition(&self) -> Option<Partition> {
        let n = self.config.particles;
        Some(Partition {
            drift: 0..n,
            velocity: n..2 * n,
        })
    }

    fn after_step(&mut self, _t: f64, _dt: f64, x: &mut [f64]) -> Result<AfterStep, SystemError> {
        let n = self.config.particles;
        let (position, velocity) = x.split_at_mut(n);
        self.config
            .boundary
            .apply(self.config.lo, self.config.hi, position, velocity);
        self.steps += 1;
        self.project(self.steps, position, velocity);
        Ok(AfterStep {
            state_modified: true,
            sparsity_changed: false,
        })
    }
}

impl Scheme for BurgersKpm {
    fn dimension(&self) -> usize {
        1
    }

    fn kind(&self) -> &'static str {
        "kpm"
    }

    /// One row per interpolation cell of [lo, hi]: the Burgers solution u in the `rho` column
    /// and in the `u` column (p = e = 0); extra column `particles`.
    fn fields(&self, x: &[f64]) -> Fields {
        let n = self.config.particles;
        let mut bins = Bins::default();
        bins.rebuild(&self.grid, &x[..n]);
        let mut values = Vec::new();
        Self::interpolate(
            &self.grid,
            &bins,
            self.config.interpolation,
            self.weight,
            &x[..n],
            &mut values,
        );
        let range = self.domain_cells.clone();
        Fields {
            dimension: 1,
            position: range.clone().map(|c| self.grid.centre(c)).collect(),
            volume: vec![self.grid.spacing; range.len()],
            rho: values[range.clone()].to_vec(),
            velocity: values[range.clone()].to_vec(),
            p: vec![0.0; range.len()],
            e: vec![0.0; range.len()],
            extras: vec![(
                "particles".to_string(),
                range.map(|c| bins.members(c).len() as f64).collect(),
            )],
        }
    }

    /// ∫u dx = n w in the `mass` slot (the conserved quantity); momentum and energy are not
    /// conserved by Burgers' equation and are reported as 0.
    fn totals(&self, _x: &[f64]) -> Totals {
        Totals {
            mass: self.weight * self.config.particles as f64,
            ..Totals::default()
        }
    }

    fn active_effects(&self) -> Vec<String> {
        let c = &self.config;
        vec![
            "free_streaming".to_string(),
            "law = burgers (two-delta realisation)".to_string(),
            "collisions = projection".to_string(),
            format!("interpolation = {}", c.interpolation.name()),
            format!("boundary = {}", c.boundary.name()),
            format!("particles = {}", c.particles),
            format!("seed = {}", c.seed),
        ]
    }

    /// `x,v_x,weight`: one row per particle, weight = w (the u each particle carries).
    fn particle_dump(&self, x: &[f64]) -> Option<String> {
        use std::fmt::Write;
        if !self.particle_dumps {
            return None;
        }
        let n = self.config.particles;
        let mut text = String::from("x,v_x,weight\n");
        for i in 0..n {
            let _ = writeln!(text, "{:e},{:e},{:e}", x[i], x[n + i], self.weight);
        }
        Some(text)
    }

    fn state_layout(&self) -> Vec<(String, usize)> {
        let n = self.config.particles;
        vec![
            ("positions x_i".to_string(), n),
            ("velocities v_i".to_string(), n),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_solution_shock_and_rarefaction() {
        assert_eq!(exact_riemann(0.5, 1.0, 0.0, 0.74, 0.5), 1.0);
        assert_eq!(exact_riemann(0.5, 1.0, 0.0, 0.76, 0.5), 0.0);
        assert_eq!(exact_riemann(0.5, 0.0, 1.0, 0.75, 0.5), 0.5);
        assert_eq!(exact_riemann(0.5, 0.0, 1.0, 1.2, 0.5), 1.0);
    }
}
