//! Macroscopic fields from the particles on the interpolation cells: cell sums, or the kernel
//! interpolation of seed eq. 4.4, ρ(x) = Σᵢ mᵢ W(x − xᵢ, h) (the seed's 1/n is the equal
//! particle mass of a unit total mass), with momentum and energy interpolated the same way.
//!
//! The interpolation cells are also the bins of the particles: a counting sort by cell, stable
//! in the particle index, gives each cell its members in a fixed order, so every sum below is
//! evaluated in the same order on any number of threads.

use rayon::prelude::*;

use crate::kernel::{Kernel, KernelKind};

/// How the projection and the output obtain macroscopic fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Sums over the particles of each cell (nearest-grid-point assignment).
    Cells,
    /// Seed eq. 4.4 with the kernel, smoothing length h = Δx, evaluated at the cell centres
    /// and interpolated linearly between them.
    Kernel(KernelKind),
}

impl Interpolation {
    pub fn name(&self) -> String {
        match self {
            Self::Cells => "cells".to_string(),
            Self::Kernel(kind) => format!("kernel ({kind})"),
        }
    }
}

/// Uniform interpolation cells of width `spacing` starting at `lo`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellGrid {
    pub lo: f64,
    pub spacing: f64,
    pub cells: usize,
    /// Distances are taken as minimum images of the period `cells · spacing`.
    pub periodic: bool,
}

/// Marks a particle outside every cell (it left through a transmissive end).
pub const OUTSIDE: u32 = u32::MAX;

impl CellGrid {
    pub fn hi(&self) -> f64 {
        self.lo + self.cells as f64 * self.spacing
    }

    pub fn centre(&self, cell: usize) -> f64 {
        self.lo + (cell as f64 + 0.5) * self.spacing
    }

    /// The cell containing x, or [`OUTSIDE`].
    #[inline]
    pub fn cell_of(&self, x: f64) -> u32 {
        let s = (x - self.lo) / self.spacing;
        if s >= 0.0 && s < self.cells as f64 {
            (s as usize).min(self.cells - 1) as u32
        } else {
            OUTSIDE
        }
    }

    fn period(&self) -> f64 {
        self.cells as f64 * self.spacing
    }
}

/// Particles sorted by cell (counting sort, stable in the particle index).
#[derive(Clone, Debug, Default)]
pub struct Bins {
    cell_of: Vec<u32>,
    start: Vec<usize>,
    order: Vec<u32>,
}

impl Bins {
    /// Sorts `positions` into the cells of `grid`; reuses the buffers (no allocation once
    /// they have reached the size of the problem).
    pub fn rebuild(&mut self, grid: &CellGrid, positions: &[f64]) {
        self.cell_of.resize(positions.len(), OUTSIDE);
        self.start.clear();
        self.start.resize(grid.cells + 1, 0);
        for (cell, &x) in self.cell_of.iter_mut().zip(positions) {
            *cell = grid.cell_of(x);
            if *cell != OUTSIDE {
                self.start[*cell as usize + 1] += 1;
            }
        }
        for c in 0..grid.cells {
            self.start[c + 1] += self.start[c];
        }
        self.order.resize(self.start[grid.cells], 0);
        let mut next = std::mem::take(&mut self.start);
        // `next` is used as the running insertion point; `start` is restored below.
        for (i, &cell) in self.cell_of.iter().enumerate() {
            if cell != OUTSIDE {
                let slot = &mut next[cell as usize];
                self.order[*slot] = i as u32;
                *slot += 1;
            }
        }
        // After the pass next[c] = start[c + 1]; shift back.
        for c in (1..next.len()).rev() {
            next[c] = next[c - 1];
        }
        next[0] = 0;
        self.start = next;
    }

    pub fn cells(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Indices of the particles in `cell`, in increasing order.
    pub fn members(&self, cell: usize) -> &[u32] {
        &self.order[self.start[cell]..self.start[cell + 1]]
    }

    /// The cell of particle i, or [`OUTSIDE`].
    pub fn cell(&self, particle: usize) -> u32 {
        self.cell_of[particle]
    }

    /// Every binned particle, cell by cell (cell c is `order()[offsets()[c]..offsets()[c + 1]]`).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The start of each cell in [`order`](Self::order), and the total at the end.
    pub fn offsets(&self) -> &[usize] {
        &self.start
    }
}

/// Density, velocity and specific thermal energy e (translational about the mean plus
/// internal) at the cell centres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellFields {
    pub rho: Vec<f64>,
    /// Mean of the x component.
    pub velocity: Vec<f64>,
    /// Means of the second and third velocity components (0 when the particles carry fewer).
    pub transverse: Vec<[f64; 2]>,
    pub thermal: Vec<f64>,
}

impl CellFields {
    fn resize(&mut self, cells: usize) {
        self.rho.resize(cells, 0.0);
        self.velocity.resize(cells, 0.0);
        self.transverse.resize(cells, [0.0; 2]);
        self.thermal.resize(cells, 0.0);
    }

    /// Mean of velocity component k (0, 1, 2) in `cell`.
    pub fn mean_velocity(&self, cell: usize, k: usize) -> f64 {
        match k {
            0 => self.velocity[cell],
            _ => self.transverse.get(cell).map_or(0.0, |t| t[k - 1]),
        }
    }

    /// (u, e) at position x: linear between the two nearest centres; the end cells' values
    /// beyond the outer centres (periodic grids wrap).
    pub fn at(&self, grid: &CellGrid, x: f64) -> (f64, f64) {
        let n = grid.cells;
        let s = (x - grid.lo) / grid.spacing - 0.5;
        let left = s.floor();
        let weight = s - left;
        let index = |c: f64| -> usize {
            let c = c as i64;
            if grid.periodic {
                c.rem_euclid(n as i64) as usize
            } else {
                c.clamp(0, n as i64 - 1) as usize
            }
        };
        let (a, b) = (index(left), index(left + 1.0));
        (
            (1.0 - weight) * self.velocity[a] + weight * self.velocity[b],
            (1.0 - weight) * self.thermal[a] + weight * self.thermal[b],
        )
    }
}

/// Internal energy of particle i (`internal` empty: ε = 0, the γ = 3 gas).
#[inline]
pub fn internal_energy(internal: &[f64], i: usize) -> f64 {
    internal.get(i).copied().unwrap_or(0.0)
}

/// Cell sums: ρ = n m/Δx, u = mean velocity, e = Σ(|v − u|²/2 + ε)/n (two passes).
/// `velocity` holds `components` components, component-major (`sampling.rs`).
pub fn cell_sums(
    grid: &CellGrid,
    bins: &Bins,
    particle_mass: f64,
    velocity: &[f64],
    components: usize,
    internal: &[f64],
    out: &mut CellFields,
) {
    out.resize(grid.cells);
    let CellFields {
        rho,
        velocity: u,
        transverse,
        thermal,
    } = out;
    rho.par_iter_mut()
        .zip(u.par_iter_mut())
        .zip(transverse.par_iter_mut())
        .zip(thermal.par_iter_mut())
        .enumerate()
        .for_each(|(cell, (((rho, u), u_transverse), e))| {
            let members = bins.members(cell).iter().map(|&i| i as usize);
            let m = super::sampling::SetMoments::of(members, velocity, components, internal);
            *rho = m.count as f64 * particle_mass / grid.spacing;
            *u = m.mean_velocity[0];
            *u_transverse = [m.mean_velocity[1], m.mean_velocity[2]];
            *e = if m.count > 0 {
                m.thermal / m.count as f64
            } else {
                0.0
            };
        });
}

/// Seed eq. 4.4 at the cell centres with h = Δx: ρ = Σ m W, ρu = Σ m v W,
/// ρ(|u|²/2 + e) = Σ m (|v|²/2 + ε) W over the particles of the cells within the kernel's
/// support. e is clamped at 0 (it is a difference and can round below zero in a cold cell).
/// `velocity` holds `components` components, component-major.
#[allow(clippy::too_many_arguments)]
pub fn kernel_fields(
    grid: &CellGrid,
    bins: &Bins,
    kernel: KernelKind,
    particle_mass: f64,
    position: &[f64],
    velocity: &[f64],
    components: usize,
    internal: &[f64],
    out: &mut CellFields,
) {
    let particles = position.len();
    out.resize(grid.cells);
    let h = grid.spacing;
    let reach = (kernel.support() * h / grid.spacing).ceil() as i64;
    let n = grid.cells as i64;
    let CellFields {
        rho,
        velocity: u,
        transverse,
        thermal,
    } = out;
    rho.par_iter_mut()
        .zip(u.par_iter_mut())
        .zip(transverse.par_iter_mut())
        .zip(thermal.par_iter_mut())
        .enumerate()
        .for_each(|(cell, (((rho, u), u_transverse), e))| {
            let centre = grid.centre(cell);
            let (mut mass, mut momentum, mut energy) = (0.0, 0.0, 0.0);
            let mut transverse_momentum = [0.0; 2];
            for offset in -reach..=reach {
                let c = cell as i64 + offset;
                let c = if grid.periodic {
                    c.rem_euclid(n)
                } else if (0..n).contains(&c) {
                    c
                } else {
                    continue;
                };
                for &j in bins.members(c as usize) {
                    let j = j as usize;
                    let mut dx = centre - position[j];
                    if grid.periodic {
                        dx -= grid.period() * (dx / grid.period()).round();
                    }
                    let w = particle_mass * kernel.value::<1>(dx.abs(), h);
                    let v = velocity[j];
                    let mut kinetic = 0.5 * v * v;
                    for k in 1..components {
                        let vk = velocity[k * particles + j];
                        transverse_momentum[k - 1] += w * vk;
                        kinetic += 0.5 * vk * vk;
                    }
                    mass += w;
                    momentum += w * v;
                    energy += w * (kinetic + internal_energy(internal, j));
                }
            }
            *rho = mass;
            if mass > 0.0 {
                *u = momentum / mass;
                *u_transverse = transverse_momentum.map(|p| p / mass);
                let transverse_kinetic: f64 = u_transverse.iter().map(|uk| 0.5 * uk * uk).sum();
                let thermal = if components > 1 {
                    energy / mass - 0.5 * *u * *u - transverse_kinetic
                } else {
                    energy / mass - 0.5 * *u * *u
                };
                *e = thermal.max(0.0);
            } else {
                *u = 0.0;
                *u_transverse = [0.0; 2];
                *e = 0.0;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_a_stable_counting_sort() {
        let grid = CellGrid {
            lo: 0.0,
            spacing: 0.25,
            cells: 4,
            periodic: false,
        };
        let x = [0.9, 0.1, 0.6, 0.2, -0.1, 0.95, 1.0];
        let mut bins = Bins::default();
        bins.rebuild(&grid, &x);
        assert_eq!(bins.members(0), &[1, 3]);
        assert_eq!(bins.members(1), &[] as &[u32]);
        assert_eq!(bins.members(2), &[2]);
        assert_eq!(bins.members(3), &[0, 5]);
        assert_eq!(bins.cell(4), OUTSIDE);
        assert_eq!(bins.cell(6), OUTSIDE);
        // Rebuilding with other positions reuses the buffers and gives the new sort.
        bins.rebuild(&grid, &[0.3, 0.3]);
        assert_eq!(bins.members(1), &[0, 1]);
        assert_eq!(bins.cells(), 4);
    }

    #[test]
    fn cell_sums_of_a_known_cell() {
        let grid = CellGrid {
            lo: 0.0,
            spacing: 0.5,
            cells: 2,
            periodic: false,
        };
        let x = [0.1, 0.2, 0.7];
        let v = [1.0, 3.0, -1.0];
        let eps = [0.5, 0.5, 0.25];
        let mut bins = Bins::default();
        bins.rebuild(&grid, &x);
        let mut f = CellFields::default();
        cell_sums(&grid, &bins, 0.1, &v, 1, &eps, &mut f);
        assert_eq!(f.rho, vec![0.4, 0.2]);
        assert_eq!(f.velocity, vec![2.0, -1.0]);
        // ((1 − 2)²/2 + (3 − 2)²/2 + 0.5 + 0.5)/2 = 1.
        assert_eq!(f.thermal, vec![1.0, 0.25]);
    }
}
