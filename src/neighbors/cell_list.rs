//! Uniform cell grid ("linked cells", Hockney & Eastwood 1988) for fixed-radius search.

use super::{norm_squared, Domain, NeighborError};
use rayon::prelude::*;

/// Upper bound on the number of cells (2²¹, i.e. 16 MiB of cell starts). A small cut-off in a
/// large box would otherwise ask for more cells than memory holds; beyond the bound the cells
/// are made wider than the cut-off, which stays correct and only adds candidates.
pub const MAX_CELLS: usize = 1 << 21;

/// Cells are made at least (1 + 10⁻⁶)·radius / reach wide. Two particles closer than the
/// radius are then at most `reach` cells apart even after rounding in the cell-coordinate
/// arithmetic, which is O(10⁻¹⁰) cell widths for the largest grids.
const WIDTH_MARGIN: f64 = 1.0 + 1e-6;

/// The largest stencil reach [`CellList::with_reach`] takes.
pub const MAX_REACH: usize = 2;

/// Cells per axis of the widest stencil.
const STENCIL: usize = 2 * MAX_REACH + 1;

/// Particles per parallel task of [`CellList::bin`]'s cell lookup.
const BIN_CHUNK: usize = 1024;

/// Particles binned into a uniform grid over a [`Domain`] with cells at least `radius / reach`
/// wide, so every pair closer than `radius` lies within `reach` cells of each other on every
/// axis ((2 reach + 1)^D stencil; reach 1 or 2).
///
/// Why reach 2: a particle's candidates fill its stencil, (2 reach + 1)^D cells of
/// (radius / reach)^D, while its neighbours fill a disk of π r² (2D) or a ball of 4.19 r³:
/// the stencil holds 9 r² with reach 1 and 6.25 r² with reach 2 in 2D, 27 r³ and 15.6 r³ in
/// 3D, at the price of more (smaller) cells to visit. The neighbour list (`NeighborList`)
/// takes reach 2, because the distance test per candidate dominates its build.
///
/// - Open axes: particles outside [lo, hi) are clamped into the edge cells. Clamping is
///   monotone and never increases the cell distance of two particles, so no pair is lost; a
///   crowd far outside the box only makes the edge cells fuller (slower, not wrong).
/// - Periodic axes: positions are wrapped into [lo, hi) for binning only; pair distances use
///   minimum-image displacements of the positions as given. The stencil wraps around. With
///   fewer than 3 cells on the axis the left and right neighbour cells coincide (2 cells) or
///   are the cell itself (1 cell); the stencil then lists each distinct cell once, so no pair is
///   visited twice.
///
/// Binning is a counting sort over cells, O(n + cells), and keeps particles of a cell in
/// ascending index order. Buffers are reused; they grow only when n exceeds all previous n.
#[derive(Clone, Debug)]
pub struct CellList<const D: usize> {
    domain: Domain<D>,
    radius: f64,
    /// Stencil cells on each side of a cell (cells are at least radius / reach wide).
    reach: usize,
    cells_per_axis: [usize; D],
    /// n_a / L_a: converts an offset from `lo` into a cell coordinate.
    cells_per_length: [f64; D],
    /// Particles of cell c are `particles[cell_start[c]..cell_start[c + 1]]`.
    cell_start: Vec<usize>,
    particles: Vec<u32>,
    particle_cell: Vec<usize>,
}

impl<const D: usize> CellList<D> {
    /// A grid for pairs closer than `radius` with cells at least `radius` wide (3^D stencil).
    /// On a periodic axis `radius` must not exceed half the period (see
    /// [`NeighborError::SearchRadiusExceedsHalfPeriod`]).
    pub fn new(domain: Domain<D>, radius: f64) -> Result<Self, NeighborError> {
        Self::with_reach(domain, radius, 1)
    }

    /// A grid for pairs closer than `radius` with cells at least `radius / reach` wide,
    /// `reach` (1 or 2, clamped) cells on each side in the stencil.
    pub fn with_reach(domain: Domain<D>, radius: f64, reach: usize) -> Result<Self, NeighborError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(NeighborError::InvalidCutoff { cutoff: radius });
        }
        let reach = reach.clamp(1, MAX_REACH);
        let width = radius / reach as f64;
        let mut cells_per_axis = [1; D];
        for (axis, cells) in cells_per_axis.iter_mut().enumerate() {
            let length = domain.lengths()[axis];
            if domain.periodic()[axis] && 2.0 * radius > length {
                return Err(NeighborError::SearchRadiusExceedsHalfPeriod {
                    axis,
                    search_radius: radius,
                    period: length,
                });
            }
            let fitting = (length / (width * WIDTH_MARGIN)).floor();
            *cells = fitting.clamp(1.0, MAX_CELLS as f64) as usize;
        }
        while cells_per_axis
            .iter()
            .try_fold(1usize, |total, &n| total.checked_mul(n))
            .is_none_or(|total| total > MAX_CELLS)
        {
            let widest = (0..D).max_by_key(|&axis| cells_per_axis[axis]).unwrap_or(0);
            cells_per_axis[widest] = cells_per_axis[widest].div_ceil(2);
        }
        let mut cells_per_length = [0.0; D];
        for axis in 0..D {
            cells_per_length[axis] = cells_per_axis[axis] as f64 / domain.lengths()[axis];
        }
        let total: usize = cells_per_axis.iter().product();
        Ok(Self {
            domain,
            radius,
            reach,
            cells_per_axis,
            cells_per_length,
            cell_start: vec![0; total + 1],
            particles: Vec::new(),
            particle_cell: Vec::new(),
        })
    }

    /// Sorts `positions` into the cells. Validates first, so on error the previous binning is
    /// left intact.
    pub fn bin(&mut self, positions: &[[f64; D]]) -> Result<(), NeighborError> {
        if positions.len() > u32::MAX as usize {
            return Err(NeighborError::TooManyParticles {
                count: positions.len(),
            });
        }
        for (index, x) in positions.iter().enumerate() {
            if let Some(axis) = x.iter().position(|c| !c.is_finite()) {
                return Err(NeighborError::NonFinitePosition {
                    index,
                    axis,
                    value: x[axis],
                });
            }
        }

        let mut particle_cell = std::mem::take(&mut self.particle_cell);
        particle_cell.resize(positions.len(), 0);
        particle_cell
            .par_chunks_mut(BIN_CHUNK)
            .zip(positions.par_chunks(BIN_CHUNK))
            .for_each(|(cells, positions)| {
                for (cell, x) in cells.iter_mut().zip(positions) {
                    *cell = self.cell_of_position(x);
                }
            });
        self.particle_cell = particle_cell;
        let total = self.num_cells();

        // Counting sort: counts in cell_start[c + 1], prefix sums give the starts, placement
        // advances cell_start[c] to the end of c, and a shift restores the starts.
        self.cell_start.fill(0);
        for &cell in &self.particle_cell {
            self.cell_start[cell + 1] += 1;
        }
        for cell in 0..total {
            self.cell_start[cell + 1] += self.cell_start[cell];
        }
        self.particles.clear();
        self.particles.resize(positions.len(), 0);
        for (index, &cell) in self.particle_cell.iter().enumerate() {
            self.particles[self.cell_start[cell]] = index as u32;
            self.cell_start[cell] += 1;
        }
        self.cell_start.copy_within(..total, 1);
        self.cell_start[0] = 0;
        Ok(())
    }

    /// Linear index c_0 + n_0 (c_1 + n_1 c_2) of the cell holding `x` (clamped / wrapped).
    #[inline]
    pub fn cell_of_position(&self, x: &[f64; D]) -> usize {
        let mut linear = 0;
        for axis in (0..D).rev() {
            let mut offset = x[axis] - self.domain.lo()[axis];
            let length = self.domain.lengths()[axis];
            // rem_euclid leaves an offset in [0, L) as it is: the test only skips its fmod.
            if self.domain.periodic()[axis] && !(0.0..length).contains(&offset) {
                offset = offset.rem_euclid(length);
            }
            // For a finite value the saturating cast and the min are floor and the clamp to
            // [0, n − 1] (which also catches rem_euclid rounding up to exactly L), without
            // floor's library call (the baseline x86-64 target has no rounding instruction).
            let coordinate = ((offset * self.cells_per_length[axis]) as usize)
                .min(self.cells_per_axis[axis] - 1);
            linear = linear * self.cells_per_axis[axis] + coordinate;
        }
        linear
    }

    /// Calls `visit(j)` for every particle j in the stencil cells of `cell` (the cell and its
    /// distinct neighbours), in a fixed order.
    #[inline]
    pub fn for_each_candidate(&self, cell: usize, mut visit: impl FnMut(u32)) {
        let mut stencil = [([0usize; STENCIL], 0usize); D];
        let mut rest = cell;
        for (axis, axis_cells) in stencil.iter_mut().enumerate() {
            let n = self.cells_per_axis[axis];
            *axis_cells = axis_stencil(rest % n, n, self.domain.periodic()[axis], self.reach);
            rest /= n;
        }
        let mut pick = [0usize; D];
        loop {
            let mut linear = 0;
            for axis in (0..D).rev() {
                linear = linear * self.cells_per_axis[axis] + stencil[axis].0[pick[axis]];
            }
            for &j in self.particles_in_cell(linear) {
                visit(j);
            }
            let mut axis = 0;
            loop {
                if axis == D {
                    return;
                }
                pick[axis] += 1;
                if pick[axis] < stencil[axis].1 {
                    break;
                }
                pick[axis] = 0;
                axis += 1;
            }
        }
    }

    /// Calls `visit(j)` for every particle j > i with minimum-image |x_i − x_j|² <
    /// `radius_squared` (each pair once; the distance is not formed for j ≤ i). `positions`
    /// must be the slice last passed to [`bin`](Self::bin) and `radius_squared` at most the
    /// grid's radius squared.
    #[inline]
    pub(crate) fn for_each_later_neighbor(
        &self,
        positions: &[[f64; D]],
        i: usize,
        radius_squared: f64,
        mut visit: impl FnMut(u32),
    ) {
        debug_assert_eq!(positions.len(), self.particle_cell.len());
        debug_assert!(radius_squared <= self.radius * self.radius);
        let x_i = &positions[i];
        self.for_each_candidate(self.particle_cell[i], |j| {
            if j as usize <= i {
                return;
            }
            let dx = self.domain.displacement(x_i, &positions[j as usize]);
            if norm_squared(&dx) < radius_squared {
                visit(j);
            }
        });
    }

    /// Particles binned into cell `cell`, ascending.
    #[inline]
    pub fn particles_in_cell(&self, cell: usize) -> &[u32] {
        &self.particles[self.cell_start[cell]..self.cell_start[cell + 1]]
    }

    /// Cell of particle `i` of the last binning.
    pub fn cell_of_particle(&self, i: usize) -> usize {
        self.particle_cell[i]
    }

    pub fn cells_per_axis(&self) -> &[usize; D] {
        &self.cells_per_axis
    }

    /// Cell widths L_a / n_a, each ≥ the radius unless [`MAX_CELLS`] forced wider cells.
    pub fn cell_widths(&self) -> [f64; D] {
        let lengths = self.domain.lengths();
        std::array::from_fn(|axis| lengths[axis] / self.cells_per_axis[axis] as f64)
    }

    pub fn num_cells(&self) -> usize {
        self.cell_start.len() - 1
    }

    /// The radius the grid was sized for.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    pub fn domain(&self) -> &Domain<D> {
        &self.domain
    }
}

/// Distinct cell coordinates within `reach` of `c` on an axis of `n` cells, in ascending
/// offset: up to 2 reach + 1, clipped at open ends, wrapped on periodic axes; a periodic axis
/// of at most 2 reach cells lists each of its cells once.
#[inline]
fn axis_stencil(c: usize, n: usize, periodic: bool, reach: usize) -> ([usize; STENCIL], usize) {
    let mut cells = [0; STENCIL];
    if periodic {
        if n <= 2 * reach {
            for (slot, coordinate) in cells.iter_mut().zip(0..n) {
                *slot = coordinate;
            }
            return (cells, n);
        }
        for (k, slot) in cells.iter_mut().take(2 * reach + 1).enumerate() {
            *slot = (c + n - reach + k) % n;
        }
        (cells, 2 * reach + 1)
    } else {
        let first = c.saturating_sub(reach);
        let last = (c + reach).min(n - 1);
        for (slot, coordinate) in cells.iter_mut().zip(first..=last) {
            *slot = coordinate;
        }
        (cells, last - first + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stencil_lists_each_distinct_cell_once() {
        let first = |(cells, count): ([usize; STENCIL], usize)| cells[..count].to_vec();
        assert_eq!(first(axis_stencil(0, 1, true, 1)), [0]);
        assert_eq!(first(axis_stencil(1, 2, true, 1)), [0, 1]);
        assert_eq!(first(axis_stencil(0, 3, true, 1)), [2, 0, 1]);
        assert_eq!(first(axis_stencil(4, 5, true, 1)), [3, 4, 0]);
        assert_eq!(first(axis_stencil(0, 1, false, 1)), [0]);
        assert_eq!(first(axis_stencil(0, 4, false, 1)), [0, 1]);
        assert_eq!(first(axis_stencil(3, 4, false, 1)), [2, 3]);
        assert_eq!(first(axis_stencil(2, 4, false, 1)), [1, 2, 3]);
        // Reach 2: five cells, or every cell once on a periodic axis of at most four.
        assert_eq!(first(axis_stencil(0, 7, true, 2)), [5, 6, 0, 1, 2]);
        assert_eq!(first(axis_stencil(6, 7, true, 2)), [4, 5, 6, 0, 1]);
        assert_eq!(first(axis_stencil(2, 5, true, 2)), [0, 1, 2, 3, 4]);
        assert_eq!(first(axis_stencil(3, 4, true, 2)), [0, 1, 2, 3]);
        assert_eq!(first(axis_stencil(1, 3, true, 2)), [0, 1, 2]);
        assert_eq!(first(axis_stencil(1, 6, false, 2)), [0, 1, 2, 3]);
        assert_eq!(first(axis_stencil(5, 6, false, 2)), [3, 4, 5]);
        assert_eq!(first(axis_stencil(0, 1, false, 2)), [0]);
    }

    #[test]
    fn cells_are_at_least_the_radius_wide() {
        let domain = Domain::new([0.0, -1.0, 2.0], [1.0, 2.0, 2.35], [false, true, false]).unwrap();
        let cells = CellList::new(domain, 0.1).unwrap();
        // 1/0.1 = 10 would give cells of exactly 0.1; the margin makes it 9.
        assert_eq!(cells.cells_per_axis(), &[9, 29, 3]);
        assert!(cells.cell_widths().iter().all(|&w| w >= 0.1));
        let halves = CellList::with_reach(domain, 0.1, 2).unwrap();
        assert_eq!(halves.cells_per_axis(), &[19, 59, 6]);
        assert!(halves.cell_widths().iter().all(|&w| w >= 0.05));
    }

    #[test]
    fn grid_is_capped_at_max_cells() {
        let domain = Domain::new([0.0; 3], [1.0; 3], [false; 3]).unwrap();
        let cells = CellList::new(domain, 1e-4).unwrap();
        assert!(cells.num_cells() <= MAX_CELLS, "{}", cells.num_cells());
        assert!(cells.num_cells() > MAX_CELLS / 8);
    }

    #[test]
    fn counting_sort_groups_by_cell_in_index_order() {
        let domain = Domain::new([0.0; 2], [1.0; 2], [true, false]).unwrap();
        let mut cells = CellList::new(domain, 0.3).unwrap();
        assert_eq!(cells.cells_per_axis(), &[3, 3]);
        // Particle 3 wraps from x = 1.1 to 0.1; particle 4 is clamped from y = −5 to row 0.
        let positions = [[0.5, 0.5], [0.1, 0.1], [0.5, 0.55], [1.1, 0.2], [0.9, -5.0]];
        cells.bin(&positions).unwrap();
        assert_eq!(cells.particles_in_cell(4), &[0, 2]);
        assert_eq!(cells.particles_in_cell(0), &[1, 3]);
        assert_eq!(cells.particles_in_cell(2), &[4]);
        assert_eq!(cells.cell_of_particle(3), 0);
        let total: usize = (0..cells.num_cells())
            .map(|c| cells.particles_in_cell(c).len())
            .sum();
        assert_eq!(total, positions.len());
    }
}
