//! Fixed-radius neighbour search in D = 1, 2, 3 for compactly supported kernel sums.
//!
//! SPH sums such as ρ_i = Σ_j m_j W_ij (seed eq. 2.6) and the forces of seed eq. 2.5 only have
//! non-zero terms for |x_i − x_j| < support·h. Binning the particles into cells at least one
//! cut-off wide ([`CellList`]) restricts the candidates of each particle to its own and the
//! adjacent cells, which makes the search O(n) instead of the O(n²) all-pairs loop the seed warns
//! about after eq. 2.6. [`NeighborList`] bins into cells half as wide and scans two cells on
//! each side ([`CellList::with_reach`]), which leaves 6.25 r² of candidates in 2D instead of
//! 9 r² (a Taylor–Green 100² build on one thread: 11.0 → 10.1 ms, measured with a temporary
//! timing example).
//!
//! [`NeighborList`] stores the result in compressed sparse row (CSR) form, built in parallel and
//! identical for every thread count, and supports Verlet-skin reuse: it is built with radius
//! cutoff + skin and only needs rebuilding once some particle has moved more than skin/2.
//!
//! Periodic axes use the minimum-image convention ([`minimum_image`]).

mod cell_list;

pub use cell_list::{CellList, MAX_CELLS, MAX_REACH};

use crate::parallel::reduce_ranges;
use rayon::prelude::*;
use std::fmt;

/// What is wrong with a neighbour-search request.
#[derive(Clone, Debug, PartialEq)]
pub enum NeighborError {
    /// The box is empty or not finite along `axis` (needs finite lo < hi).
    InvalidBox { axis: usize, lo: f64, hi: f64 },
    /// The cut-off radius must be finite and positive.
    InvalidCutoff { cutoff: f64 },
    /// The Verlet skin must be finite and non-negative.
    InvalidSkin { skin: f64 },
    /// On a periodic axis the search radius (cut-off + skin) must not exceed half the period;
    /// beyond that a particle would interact with more than one image of another, which a
    /// minimum-image list cannot represent.
    SearchRadiusExceedsHalfPeriod {
        axis: usize,
        search_radius: f64,
        period: f64,
    },
    /// A position component is NaN or infinite.
    NonFinitePosition {
        index: usize,
        axis: usize,
        value: f64,
    },
    /// Particle indices are stored as `u32`.
    TooManyParticles { count: usize },
    /// Entry indices (the mirror of each entry, [`NeighborList::mirror`]) are stored as `u32`.
    TooManyEntries { count: usize },
}

impl fmt::Display for NeighborError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NeighborError::InvalidBox { axis, lo, hi } => write!(
                f,
                "invalid box along axis {axis}: need finite lo < hi, got lo = {lo}, hi = {hi}"
            ),
            NeighborError::InvalidCutoff { cutoff } => {
                write!(f, "invalid cut-off radius {cutoff}: must be finite and > 0")
            }
            NeighborError::InvalidSkin { skin } => {
                write!(f, "invalid Verlet skin {skin}: must be finite and ≥ 0")
            }
            NeighborError::SearchRadiusExceedsHalfPeriod {
                axis,
                search_radius,
                period,
            } => write!(
                f,
                "search radius {search_radius} exceeds half the period {period} of periodic \
                 axis {axis}; enlarge the box or reduce the cut-off"
            ),
            NeighborError::NonFinitePosition { index, axis, value } => write!(
                f,
                "position of particle {index} has non-finite component {value} on axis {axis}"
            ),
            NeighborError::TooManyParticles { count } => write!(
                f,
                "{count} particles exceed the neighbour list's limit of {}",
                u32::MAX
            ),
            NeighborError::TooManyEntries { count } => write!(
                f,
                "{count} neighbour entries exceed the neighbour list's limit of {}; reduce the \
                 particle count or the smoothing length",
                u32::MAX
            ),
        }
    }
}

impl std::error::Error for NeighborError {}

/// Minimum-image displacement: on each periodic axis, dx − L·round(dx/L) ∈ [−L/2, L/2]; other
/// axes are returned unchanged. For |dx| < L/2 the component is returned bit for bit.
#[inline]
pub fn minimum_image<const D: usize>(
    dx: [f64; D],
    lengths: &[f64; D],
    periodic: &[bool; D],
) -> [f64; D] {
    let mut image = dx;
    for axis in 0..D {
        if periodic[axis] {
            image[axis] -= lengths[axis] * (dx[axis] / lengths[axis]).round();
        }
    }
    image
}

/// |v|².
#[inline]
pub fn norm_squared<const D: usize>(v: &[f64; D]) -> f64 {
    v.iter().map(|c| c * c).sum()
}

/// An axis-aligned box [lo, hi) with a periodic flag per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain<const D: usize> {
    lo: [f64; D],
    hi: [f64; D],
    lengths: [f64; D],
    /// 1/L per axis, so that the minimum image of every pair costs a product, not a division.
    inverse_lengths: [f64; D],
    periodic: [bool; D],
}

impl<const D: usize> Domain<D> {
    /// A box with finite lo < hi on every axis.
    pub fn new(lo: [f64; D], hi: [f64; D], periodic: [bool; D]) -> Result<Self, NeighborError> {
        let mut lengths = [0.0; D];
        for axis in 0..D {
            lengths[axis] = hi[axis] - lo[axis];
            // Rejects NaN bounds and hi − lo overflowing to ∞ as well as lo ≥ hi.
            if !(lengths[axis].is_finite() && lengths[axis] > 0.0) {
                return Err(NeighborError::InvalidBox {
                    axis,
                    lo: lo[axis],
                    hi: hi[axis],
                });
            }
        }
        Ok(Self {
            lo,
            hi,
            lengths,
            inverse_lengths: lengths.map(|l| 1.0 / l),
            periodic,
        })
    }

    pub fn lo(&self) -> &[f64; D] {
        &self.lo
    }

    pub fn hi(&self) -> &[f64; D] {
        &self.hi
    }

    /// hi − lo per axis (the periods of the periodic axes).
    pub fn lengths(&self) -> &[f64; D] {
        &self.lengths
    }

    pub fn periodic(&self) -> &[bool; D] {
        &self.periodic
    }

    /// x_i − x_j with the minimum-image convention on periodic axes: dx − L·round(dx/L), with
    /// dx/L as dx·(1/L). The product may differ from the quotient in the last bit, which can
    /// change the chosen image only where |dx|/L is within round-off of a half-integer, i.e. for
    /// pairs half a period apart, far beyond any cut-off the list accepts (< L/2); the returned
    /// component is then still a valid image. For |dx| < L/2 it is dx bit for bit.
    ///
    /// `f64::round` is a libm call on the baseline x86-64 target (no SSE4.1 `roundsd`), and this
    /// function runs for every listed pair of every right-hand side: when |dx/L| < ½, where
    /// round(dx/L) = ±0, the result dx − L·(±0) = dx + 0 is formed without the call (the same
    /// bits, including −0 ↦ +0); the call remains for the pairs that wrap.
    #[inline]
    pub fn displacement(&self, x_i: &[f64; D], x_j: &[f64; D]) -> [f64; D] {
        let mut dx = [0.0; D];
        for axis in 0..D {
            dx[axis] = x_i[axis] - x_j[axis];
            if self.periodic[axis] {
                let periods = dx[axis] * self.inverse_lengths[axis];
                if periods.abs() < 0.5 {
                    dx[axis] += 0.0;
                } else {
                    dx[axis] -= self.lengths[axis] * periods.round();
                }
            }
        }
        dx
    }
}

/// A slice that the tasks of a parallel pass write through, each to slots that no other task
/// writes or reads during the pass (the caller's proof; see the `SAFETY` comments).
struct DisjointWrites<'a, T> {
    start: *mut T,
    len: usize,
    _slice: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: the writes of different threads go to different slots (the contract of `write`), and
// the exclusive borrow of the slice lasts as long as the wrapper.
unsafe impl<T: Send> Sync for DisjointWrites<'_, T> {}

impl<'a, T: Copy> DisjointWrites<'a, T> {
    fn new(slice: &'a mut [T]) -> Self {
        Self {
            start: slice.as_mut_ptr(),
            len: slice.len(),
            _slice: std::marker::PhantomData,
        }
    }

    /// Writes `value` at `index` (checked against the length).
    ///
    /// # Safety
    /// No other thread writes or reads slot `index` while the wrapper lives.
    #[inline]
    unsafe fn write(&self, index: usize, value: T) {
        assert!(index < self.len, "slot {index} of {}", self.len);
        // SAFETY: in bounds (checked above), and exclusive by the caller's contract.
        unsafe { self.start.add(index).write(value) }
    }
}

/// The largest cell distance k of the relative test of [`NeighborList::needs_rebuild`]
/// (cells of half the search radius: pairs up to twice the search radius apart at the build).
pub const RELATIVE_MAX_REACH: usize = 4;

/// Widens the reach radius of the relative test against the rounding of cell coordinates, as
/// `cell_list.rs` widens its cells.
const RELATIVE_WIDTH_MARGIN: f64 = 1.0 + 1e-6;

/// Particles per sequential task in the parallel build: large enough to amortise rayon's
/// scheduling, small enough to balance two cores on a few thousand particles.
const PARTICLES_PER_TASK: usize = 256;

/// Cells per sequential task of the relative test's means (a few particles each).
const CELLS_PER_TASK: usize = 64;

/// Room for the half stencil of the relative test: ((2·[`RELATIVE_MAX_REACH`] + 1)³ − 1)/2
/// offsets, the most in three dimensions.
const HALF_STENCIL_CAPACITY: usize = ((2 * RELATIVE_MAX_REACH + 1).pow(3) - 1) / 2;

/// Cells per sequential task of the relative test's stencil (up to (2·4 + 1)²/2 neighbour
/// cells each in 2D).
const CELLS_PER_STENCIL_TASK: usize = 16;

/// Neighbour list in CSR form: the neighbours of particle i are
/// `neighbors[offsets[i]..offsets[i + 1]]`, sorted by index, excluding i itself. Both (i, j) and
/// (j, i) are stored. A pair is listed when its minimum-image distance at the last build was
/// below the search radius cutoff + skin; with a skin the list therefore also holds pairs that
/// are (still) farther apart than the cut-off, whose kernel terms vanish.
///
/// Displacements are not cached: with a skin the list is reused while particles move, so cached
/// dx would be stale. Compute them from the current positions with [`Domain::displacement`].
///
/// ```
/// use pmol::neighbors::{Domain, NeighborList};
/// // A flat state [x_0, y_0, x_1, y_1, …] viewed as positions.
/// let state = [0.1, 0.1, 0.15, 0.1, 0.97, 0.1];
/// let (positions, rest) = state.as_chunks::<2>();
/// assert!(rest.is_empty());
/// let domain = Domain::new([0.0; 2], [1.0; 2], [true, false])?;
/// let list = NeighborList::build(positions, domain, 0.2)?;
/// // Particle 2 reaches 0 and 1 through the periodic boundary at x = 1.
/// assert_eq!(list.neighbors_of(2), &[0, 1]);
/// # Ok::<(), pmol::neighbors::NeighborError>(())
/// ```
///
/// Buffers are kept between builds. [`update`](Self::update) allocates only when the particle
/// count, the total number of neighbour entries or the entries of a block of particles exceed
/// every previous build's (`Vec` growth of `offsets`, the reference positions, the cell list's
/// arrays, the block buffers and `neighbors`); otherwise it reuses them without allocating.
#[derive(Clone, Debug)]
pub struct NeighborList<const D: usize> {
    cells: CellList<D>,
    cutoff: f64,
    skin: f64,
    offsets: Vec<usize>,
    neighbors: Vec<u32>,
    /// For each entry (i, j), the entry (j, i) of row j.
    mirror: Vec<u32>,
    /// The entries j > i of the rows of each block of [`PARTICLES_PER_TASK`] particles,
    /// written by one task of a build (kept between builds).
    block_rows: Vec<Vec<u32>>,
    /// Per row, the number of entries j > i.
    upper_lengths: Vec<usize>,
    /// Per stripe of rows and per row j, the count of the stripe's entries (i, j) with
    /// i < j, then the stripe's next free slot in row j's lower part (while a build
    /// scatters).
    cursors: Vec<u32>,
    reference_positions: Vec<[f64; D]>,
    builds: u64,
    /// The relative-displacement test of [`needs_rebuild`](Self::needs_rebuild) (sized by
    /// each build, so that the test does not allocate): per cell of the last build, the mean
    /// displacement of its particles and their largest deviation from it.
    cell_mean_displacement: Vec<[f64; D]>,
    cell_spread: Vec<f64>,
    /// The positions of the last relative test that found the list complete, what it left of
    /// the skin (`checkpoint_margin`, ≤ 0: none), the largest displacement since the build
    /// then, and the pair distance at the build below which its bound holds.
    checkpoint: Vec<[f64; D]>,
    checkpoint_margin: f64,
    checkpoint_moved: f64,
    checkpoint_cover: f64,
    /// Whether test 2 of [`needs_rebuild`](Self::needs_rebuild) runs (default true).
    relative_test: bool,
}

impl<const D: usize> NeighborList<D> {
    /// An empty list for pairs closer than `cutoff` in `domain`, to be reused with a Verlet
    /// `skin` (0 for none). Call [`update`](Self::update) to build it.
    pub fn new(domain: Domain<D>, cutoff: f64, skin: f64) -> Result<Self, NeighborError> {
        if !(cutoff.is_finite() && cutoff > 0.0) {
            return Err(NeighborError::InvalidCutoff { cutoff });
        }
        if !(skin.is_finite() && skin >= 0.0) {
            return Err(NeighborError::InvalidSkin { skin });
        }
        Ok(Self {
            cells: CellList::with_reach(domain, cutoff + skin, MAX_REACH)?,
            cutoff,
            skin,
            offsets: vec![0],
            neighbors: Vec::new(),
            mirror: Vec::new(),
            block_rows: Vec::new(),
            upper_lengths: Vec::new(),
            cursors: Vec::new(),
            reference_positions: Vec::new(),
            builds: 0,
            cell_mean_displacement: Vec::new(),
            cell_spread: Vec::new(),
            checkpoint: Vec::new(),
            checkpoint_margin: 0.0,
            checkpoint_moved: 0.0,
            checkpoint_cover: 0.0,
            relative_test: true,
        })
    }

    /// Builds the list of all pairs with r < `cutoff` (no skin) in one call.
    pub fn build(
        positions: &[[f64; D]],
        domain: Domain<D>,
        cutoff: f64,
    ) -> Result<Self, NeighborError> {
        let mut list = Self::new(domain, cutoff, 0.0)?;
        list.update(positions)?;
        Ok(list)
    }

    /// Rebuilds the list for `positions` into the existing buffers (O(n + cells)).
    ///
    /// One parallel pass over blocks of `PARTICLES_PER_TASK` particles finds each pair once:
    /// each task writes, for the particles i of its block, the sorted neighbours j > i into
    /// the block's own buffer (the distance is formed for the candidates j > i only, half of
    /// them: the candidate scan is the cost of a build). The rows are then scattered in
    /// stripes of consecutive blocks, one per rayon thread: each stripe counts the entries
    /// (i, j) it gives every row j (in parallel), a serial prefix pass turns the counts into
    /// the row offsets and each stripe's first slot in each row's lower part, and each stripe
    /// scatters its rows i in ascending order (in parallel): row i's entries j > i into its
    /// upper part, and i into the next slot of its run in row j's lower part, which comes out
    /// ascending because the runs are in stripe order; the same pass records the mirror of
    /// every entry. The stripes write disjoint slots through `DisjointWrites` (the one use
    /// of `unsafe` here; its `SAFETY` comment gives the argument). Every row depends only on
    /// the positions, so the result is bit-for-bit the same for any number of threads (and
    /// stripes), and equal to the rows of every candidate's distance test (the minimum image
    /// negates exactly, so r_ij = r_ji bit for bit). `benches/sph_taylor_green.rs` (case
    /// `neighbor_build`, Taylor–Green 100², 4.4·10⁵ entries) measures 6.8 ms per build on one
    /// thread and 3.8–4.0 ms on two (two runs), against 7.0 and 4.5 ms with the counting and scattering
    /// serial, and 10.1 and 5.3 ms for the build that tested every candidate (a temporary
    /// timing example).
    ///
    /// On error the previous rows are left unchanged (the cells are rebinned).
    pub fn update(&mut self, positions: &[[f64; D]]) -> Result<(), NeighborError> {
        self.cells.bin(positions)?;
        let radius_squared = self.search_radius() * self.search_radius();
        let cells = &self.cells;
        let n = positions.len();
        let blocks = n.div_ceil(PARTICLES_PER_TASK);
        if self.block_rows.len() < blocks {
            self.block_rows.resize_with(blocks, Vec::new);
        }
        self.upper_lengths.clear();
        self.upper_lengths.resize(n, 0);
        self.block_rows[..blocks]
            .par_iter_mut()
            .zip(self.upper_lengths.par_chunks_mut(PARTICLES_PER_TASK))
            .enumerate()
            .for_each(|(block, (rows, lengths))| {
                rows.clear();
                for (k, length) in lengths.iter_mut().enumerate() {
                    let start = rows.len();
                    cells.for_each_later_neighbor(
                        positions,
                        block * PARTICLES_PER_TASK + k,
                        radius_squared,
                        |j| rows.push(j),
                    );
                    rows[start..].sort_unstable();
                    *length = rows.len() - start;
                }
            });
        // Row i holds its entries j < i (the i of the rows i < j listing j), then its own
        // j > i. The rows are cut into one stripe of consecutive blocks per thread; each
        // stripe counts the entries it gives every row j, and gets in row j's lower part the
        // run of slots after those of the earlier stripes.
        let total = 2 * self.upper_lengths.iter().sum::<usize>();
        if total > u32::MAX as usize {
            return Err(NeighborError::TooManyEntries { count: total });
        }
        let blocks_per_stripe = blocks.div_ceil(rayon::current_num_threads()).max(1);
        let stripes = blocks.div_ceil(blocks_per_stripe).max(1);
        self.cursors.resize(stripes * n, 0);
        let block_rows = &self.block_rows[..blocks];
        self.cursors
            .par_chunks_mut(n.max(1))
            .zip(block_rows.par_chunks(blocks_per_stripe))
            .for_each(|(counts, rows)| {
                counts.fill(0);
                for &j in rows.iter().flatten() {
                    counts[j as usize] += 1;
                }
            });
        // Offsets, and each stripe's first slot in every row.
        self.offsets.clear();
        self.offsets.push(0);
        for i in 0..n {
            let mut slot = self.offsets[i];
            for s in 0..stripes {
                let count = self.cursors[s * n + i] as usize;
                self.cursors[s * n + i] = slot as u32;
                slot += count;
            }
            self.offsets.push(slot + self.upper_lengths[i]);
        }
        // Every slot is written below, so only a longer list needs new (zeroed) storage.
        self.neighbors.resize(total, 0);
        self.mirror.resize(total, 0);
        let neighbors = DisjointWrites::new(&mut self.neighbors);
        let mirror = DisjointWrites::new(&mut self.mirror);
        let (offsets, upper_lengths) = (&self.offsets, &self.upper_lengths);
        // Rows i in ascending order within each stripe: each entry j > i goes to the upper part
        // of row i and gives row j its next slot below the diagonal, which therefore comes out
        // ascending (the stripes' runs are in stripe order).
        self.cursors
            .par_chunks_mut(n.max(1))
            .zip(block_rows.par_chunks(blocks_per_stripe))
            .enumerate()
            .for_each(|(stripe, (cursor, rows))| {
                let first_block = stripe * blocks_per_stripe;
                for (b, rows) in rows.iter().enumerate() {
                    let first = (first_block + b) * PARTICLES_PER_TASK;
                    let mut read = 0;
                    for i in first..(first + PARTICLES_PER_TASK).min(n) {
                        let length = upper_lengths[i];
                        let upper = offsets[i + 1] - length;
                        for (e, &j) in (upper..).zip(&rows[read..read + length]) {
                            let lower = cursor[j as usize] as usize;
                            cursor[j as usize] += 1;
                            // SAFETY: slot e is in row i's upper part, which only the stripe
                            // holding row i writes; slot `lower` is in the run of row j's lower
                            // part reserved for this stripe (as many slots as it counted
                            // entries for j above), which no other stripe writes. Each slot is
                            // written once, and nothing reads either list until the join.
                            unsafe {
                                neighbors.write(e, j);
                                neighbors.write(lower, i as u32);
                                mirror.write(e, lower as u32);
                                mirror.write(lower, e as u32);
                            }
                        }
                        read += length;
                    }
                }
            });

        self.reference_positions.clear();
        self.reference_positions.extend_from_slice(positions);
        self.builds += 1;
        let cells = self.cells.num_cells();
        self.cell_mean_displacement.resize(cells, [0.0; D]);
        self.cell_spread.resize(cells, 0.0);
        self.checkpoint.resize(n, [0.0; D]);
        self.checkpoint_margin = 0.0;
        Ok(())
    }

    /// Whether the list may have missed a pair closer than the cut-off.
    ///
    /// A pair missing from the list was at least cutoff + skin apart at the last build (x⁰),
    /// and with displacements d_i = x_i − x_i⁰ (minimum images on periodic axes) its distance
    /// is now r_ij ≥ r⁰_ij − |d_i − d_j|; it is closer than the cut-off only if
    /// |d_i − d_j| > skin. Two sufficient tests that no pair is, the cheap one first:
    ///
    /// 1. Verlet's: max_i |d_i| ≤ skin/2 (then |d_i − d_j| ≤ skin for every pair).
    /// 2. Relative: particles that move together do not approach each other. A pair now
    ///    closer than the cut-off was closer than ρ = cutoff + 2 max|d| at the build, so its
    ///    build cells (of the list's cell grid) are at most k_a = ⌊ρ/w_a⌋ + 1 cells apart on
    ///    each axis a of cell width w_a. With the mean displacement m_c of the particles of
    ///    cell c and S = max_c max_{i∈c} |d_i − m_c|, the triangle inequality gives
    ///    |d_i − d_j| ≤ 2S + |m_c − m_c'| for i in c and j in c', so
    ///    2S + max |m_c − m_c'| ≤ skin over the cell pairs within k suffices (k_a up to
    ///    [`RELATIVE_MAX_REACH`]; beyond, the test says rebuild). Its positions and the skin
    ///    it left, skin − bound, are kept: a further move by at most δ changes every
    ///    |d_i − d_j| by at most 2δ, so until 2δ reaches that margin (or ρ outgrows the k
    ///    cells) the list is complete without repeating the test.
    ///
    /// On the kinematics of the Taylor–Green vortex at 100² with the SPH benchmark's list
    /// (support 3Δx, skin a quarter of it, dt = 0.05Δx) the list is built 14 times instead of
    /// 38 in 300 steps (`the_relative_test_rebuilds_a_vortex_list_less_often`, pinned); in the
    /// leapfrog run of `benches/sph_taylor_green.rs` once instead of 5 times in its 40 timed
    /// steps. Which extra rows a list holds does not change SPH's results (pairs beyond the
    /// support are skipped exactly, and rows are sorted: `scheme/sph/pair.rs`), so neither
    /// does when it is rebuilt.
    ///
    /// Also true before the first build, when the particle count changed, and for non-finite
    /// positions (so that [`update`](Self::update) reports them). Allocation-free (the cell
    /// buffers are sized by each build); O(n) for test 1 and the checkpoint,
    /// O(n + cells·∏(2k_a + 1)/2) when test 2 runs in full. Its passes run in parallel chunks
    /// combined by maxima only (`parallel.rs`), so the answer does not depend on the thread
    /// count.
    pub fn needs_rebuild(&mut self, positions: &[[f64; D]]) -> bool {
        if self.builds == 0 || positions.len() != self.reference_positions.len() {
            return true;
        }
        let domain = *self.cells.domain();
        let with_checkpoint = self.checkpoint_margin > 0.0;
        let (reference, checkpoint) = (&self.reference_positions, &self.checkpoint);
        // (max |d_i|², max |x_i − checkpoint_i|², a non-finite d_i): maxima, so the same
        // on any number of threads (`parallel.rs`).
        let (moved_squared, since_checkpoint_squared, not_finite) = reduce_ranges(
            positions.len(),
            PARTICLES_PER_TASK,
            (0.0f64, 0.0f64, false),
            |range| {
                let mut largest = (0.0f64, 0.0f64, false);
                for i in range {
                    let moved = norm_squared(&domain.displacement(&positions[i], &reference[i]));
                    largest.2 |= moved.is_nan();
                    largest.0 = largest.0.max(moved);
                    if with_checkpoint {
                        let since =
                            norm_squared(&domain.displacement(&positions[i], &checkpoint[i]));
                        largest.1 = largest.1.max(since);
                    }
                }
                largest
            },
            |a, b| (a.0.max(b.0), a.1.max(b.1), a.2 || b.2),
        );
        if not_finite {
            return true;
        }
        if moved_squared <= 0.25 * self.skin * self.skin {
            return false;
        }
        if !self.relative_test {
            return true;
        }
        let since_checkpoint = since_checkpoint_squared.sqrt();
        if with_checkpoint
            && 2.0 * since_checkpoint < self.checkpoint_margin
            && self.cutoff + 2.0 * (self.checkpoint_moved + since_checkpoint)
                < self.checkpoint_cover
        {
            return false;
        }
        !self.relative_test(positions, moved_squared.sqrt())
    }

    /// Test 2 of [`needs_rebuild`](Self::needs_rebuild) for the largest displacement
    /// `moved`: whether 2S + max |m_c − m_c'| ≤ skin; if so, `positions` become the
    /// checkpoint.
    fn relative_test(&mut self, positions: &[[f64; D]], moved: f64) -> bool {
        self.checkpoint_margin = 0.0;
        let reach_radius = self.cutoff + 2.0 * moved;
        let widths = self.cells.cell_widths();
        let mut reach = [0isize; D];
        let mut cover = f64::INFINITY;
        for (axis, width) in widths.into_iter().enumerate() {
            // The margin covers the rounding of the cell coordinates (`cell_list.rs`).
            let cells = (reach_radius * RELATIVE_WIDTH_MARGIN / width).floor() + 1.0;
            if cells.is_nan() || cells > RELATIVE_MAX_REACH as f64 {
                return false;
            }
            reach[axis] = cells as isize;
            cover = cover.min(cells * width / RELATIVE_WIDTH_MARGIN);
        }
        let domain = *self.cells.domain();
        let (cells, reference) = (&self.cells, &self.reference_positions);
        // Per cell its mean displacement and spread (one writer each), and S, a maximum: the
        // same on any number of threads.
        let spread = self
            .cell_mean_displacement
            .par_chunks_mut(CELLS_PER_TASK)
            .zip(self.cell_spread.par_chunks_mut(CELLS_PER_TASK))
            .enumerate()
            .map(|(task, (means, spreads))| {
                let mut largest = 0.0f64;
                for (k, (mean_out, spread_out)) in means.iter_mut().zip(spreads).enumerate() {
                    let members = cells.particles_in_cell(task * CELLS_PER_TASK + k);
                    // An empty cell holds neither end of a pair; its spread marks it.
                    *spread_out = -1.0;
                    if members.is_empty() {
                        continue;
                    }
                    let displacement = |j: u32| {
                        let j = j as usize;
                        domain.displacement(&positions[j], &reference[j])
                    };
                    let mut mean = [0.0; D];
                    for &j in members {
                        let d = displacement(j);
                        for (m, d) in mean.iter_mut().zip(d) {
                            *m += d;
                        }
                    }
                    let count = members.len() as f64;
                    mean = mean.map(|m| m / count);
                    let mut cell_spread = 0.0f64;
                    for &j in members {
                        let d = displacement(j);
                        let deviation: [f64; D] = std::array::from_fn(|a| d[a] - mean[a]);
                        cell_spread = cell_spread.max(norm_squared(&deviation));
                    }
                    *mean_out = mean;
                    *spread_out = cell_spread.sqrt();
                    largest = largest.max(*spread_out);
                }
                largest
            })
            .reduce(|| 0.0, f64::max);
        let step = self.largest_mean_difference(reach);
        let bound = 2.0 * spread + step;
        if bound.is_nan() || bound > self.skin {
            return false;
        }
        self.checkpoint.copy_from_slice(positions);
        self.checkpoint_margin = self.skin - bound;
        self.checkpoint_moved = moved;
        self.checkpoint_cover = cover;
        true
    }

    /// max |m_c − m_c'| over the pairs of non-empty cells at most `reach[a]` cells apart on
    /// every axis a (cyclically on periodic axes), each pair once: the offsets o of one half
    /// of the stencil (the last non-zero component positive), since c' = c + o and c = c' − o
    /// give the same pair.
    ///
    /// The half stencil is listed once per call, and a neighbour cell's coordinate is wrapped
    /// by a division only where it leaves the grid: testing every offset of the full stencil
    /// and wrapping every coordinate with `rem_euclid` for every cell took 3.4 % of a whole
    /// Taylor–Green leapfrog run at 100² on one thread (`perf record` of
    /// `examples/taylor_green_step_windows.rs`).
    fn largest_mean_difference(&self, reach: [isize; D]) -> f64 {
        let per_axis = self.cells.cells_per_axis().map(|n| n as isize);
        let periodic = *self.cells.domain().periodic();
        const {
            assert!(
                D <= 3,
                "the half stencil is sized for up to three dimensions"
            )
        };
        let mut half = [[0isize; D]; HALF_STENCIL_CAPACITY];
        let mut offsets = 0;
        let mut offset = reach.map(|k| -k);
        'offsets: loop {
            let upper_half = offset
                .iter()
                .rev()
                .find(|&&o| o != 0)
                .is_some_and(|&o| o > 0);
            if upper_half {
                half[offsets] = offset;
                offsets += 1;
            }
            for axis in 0..D {
                offset[axis] += 1;
                if offset[axis] <= reach[axis] {
                    continue 'offsets;
                }
                offset[axis] = -reach[axis];
            }
            break;
        }
        let half = &half[..offsets];
        // A maximum over cells: the same on any number of threads.
        let largest_over = |cells: std::ops::Range<usize>| {
            let mut largest = 0.0f64;
            for cell in cells {
                if self.cell_spread[cell] < 0.0 {
                    continue;
                }
                let mean = self.cell_mean_displacement[cell];
                let mut coordinates = [0isize; D];
                let mut rest = cell as isize;
                for (c, n) in coordinates.iter_mut().zip(per_axis) {
                    *c = rest % n;
                    rest /= n;
                }
                'half: for offset in half {
                    let mut other = 0isize;
                    for axis in (0..D).rev() {
                        let n = per_axis[axis];
                        let mut c = coordinates[axis] + offset[axis];
                        if !(0..n).contains(&c) {
                            if !periodic[axis] {
                                continue 'half;
                            }
                            c = c.rem_euclid(n);
                        }
                        other = other * n + c;
                    }
                    let other = other as usize;
                    if self.cell_spread[other] >= 0.0 {
                        let theirs = &self.cell_mean_displacement[other];
                        let difference: [f64; D] = std::array::from_fn(|a| mean[a] - theirs[a]);
                        largest = largest.max(norm_squared(&difference));
                    }
                }
            }
            largest
        };
        let largest = reduce_ranges(
            self.cells.num_cells(),
            CELLS_PER_STENCIL_TASK,
            0.0,
            largest_over,
            f64::max,
        );
        largest.sqrt()
    }

    /// Turns test 2 of [`needs_rebuild`](Self::needs_rebuild) on or off (Verlet's test
    /// alone), e.g. to compare the number of builds. The rows do not depend on it.
    pub fn set_relative_test(&mut self, on: bool) {
        self.relative_test = on;
        self.checkpoint_margin = 0.0;
    }

    /// Rebuilds only if [`needs_rebuild`](Self::needs_rebuild); returns whether it did.
    pub fn update_if_needed(&mut self, positions: &[[f64; D]]) -> Result<bool, NeighborError> {
        if self.needs_rebuild(positions) {
            self.update(positions)?;
            Ok(true)
        } else {
            Ok(false)
        }
    }

    /// Neighbours of particle `i`, ascending. Panics if `i` is not a particle of the last build.
    #[inline]
    pub fn neighbors_of(&self, i: usize) -> &[u32] {
        &self.neighbors[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Row starts, length n + 1.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// All rows concatenated.
    pub fn neighbors(&self) -> &[u32] {
        &self.neighbors
    }

    /// For each entry e = (i, j) of [`neighbors`](Self::neighbors), the index of the entry
    /// (j, i) in row j (the list is symmetric: both are formed from one distance).
    pub fn mirror(&self) -> &[u32] {
        &self.mirror
    }

    /// Number of particles of the last build.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The interaction radius the list is meant for.
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// cutoff + skin: the radius pairs are collected within.
    pub fn search_radius(&self) -> f64 {
        self.cutoff + self.skin
    }

    /// How many times the list has been built (a measure of neighbour-search work).
    pub fn builds(&self) -> u64 {
        self.builds
    }

    pub fn domain(&self) -> &Domain<D> {
        self.cells.domain()
    }

    pub fn cell_list(&self) -> &CellList<D> {
        &self.cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Reference: every ordered pair (i, j), i ≠ j, with minimum-image r < radius, O(n²).
    fn all_pairs<const D: usize>(
        positions: &[[f64; D]],
        domain: &Domain<D>,
        radius: f64,
    ) -> Vec<Vec<u32>> {
        (0..positions.len())
            .map(|i| {
                (0..positions.len())
                    .filter(|&j| {
                        j != i
                            && norm_squared(&domain.displacement(&positions[i], &positions[j]))
                                < radius * radius
                    })
                    .map(|j| j as u32)
                    .collect()
            })
            .collect()
    }

    /// The minimum image without the libm call (|dx/L| < ½) gives the bits of the formula
    /// dx − L·round(dx/L) for every displacement, signed zeros and wrapped pairs included.
    #[test]
    fn displacement_matches_the_rounding_formula_bit_for_bit() {
        let domain = Domain::new([-0.3, 0.0], [0.7, 2.5], [true, true]).unwrap();
        let reference = |a: &[f64; 2], b: &[f64; 2]| -> [f64; 2] {
            std::array::from_fn(|k| {
                let dx = a[k] - b[k];
                let l = domain.lengths()[k];
                dx - l * (dx * (1.0 / l)).round()
            })
        };
        let mut rng = Lcg(7);
        let mut points: Vec<[f64; 2]> = (0..400)
            .map(|_| [-0.8 + 2.0 * rng.next(), -1.25 + 5.0 * rng.next()])
            .collect();
        points.extend([[0.0, 0.0], [-0.0, -0.0], [0.2, 1.25], [-0.3, 0.0]]);
        for a in &points {
            for b in &points {
                let got = domain.displacement(a, b);
                let want = reference(a, b);
                for k in 0..2 {
                    assert_eq!(got[k].to_bits(), want[k].to_bits(), "{a:?} − {b:?}");
                }
            }
        }
    }

    fn rows<const D: usize>(list: &NeighborList<D>) -> Vec<Vec<u32>> {
        (0..list.len())
            .map(|i| list.neighbors_of(i).to_vec())
            .collect()
    }

    /// Deterministic uniform numbers in [0, 1) (64-bit LCG, top 53 bits).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn random_positions<const D: usize>(n: usize, domain: &Domain<D>, seed: u64) -> Vec<[f64; D]> {
        let mut rng = Lcg(seed);
        (0..n)
            .map(|_| {
                std::array::from_fn(|axis| domain.lo()[axis] + domain.lengths()[axis] * rng.next())
            })
            .collect()
    }

    /// A random case: box, periodic flags, a cut-off admissible for them, and points that reach
    /// half a box length beyond each face (exercising clamping and wrapping).
    fn case<const D: usize>() -> impl Strategy<Value = (Domain<D>, f64, Vec<[f64; D]>)> {
        (
            prop::array::uniform::<_, D>((-5.0..5.0f64, 0.5..10.0f64, any::<bool>())),
            0.02..1.0f64,
            0usize..90,
        )
            .prop_flat_map(|(axes, cutoff_fraction, n)| {
                let lo = axes.map(|(lo, _, _)| lo);
                let hi = axes.map(|(lo, length, _)| lo + length);
                let periodic = axes.map(|(_, _, periodic)| periodic);
                let domain = Domain::new(lo, hi, periodic).unwrap();
                // Periodic axes allow at most L/2; open axes allow cut-offs beyond the box.
                let largest = (0..D)
                    .map(|a| {
                        let length = domain.lengths()[a];
                        if periodic[a] {
                            0.5 * length
                        } else {
                            1.2 * length
                        }
                    })
                    .fold(f64::INFINITY, f64::min);
                let cutoff = cutoff_fraction * largest;
                let point = prop::array::uniform::<_, D>(-0.5..1.5f64).prop_map(move |u| {
                    let mut x = [0.0; D];
                    for a in 0..D {
                        x[a] = domain.lo()[a] + u[a] * domain.lengths()[a];
                    }
                    x
                });
                (Just(domain), Just(cutoff), prop::collection::vec(point, n))
            })
    }

    fn check_against_all_pairs<const D: usize>(
        domain: Domain<D>,
        cutoff: f64,
        positions: &[[f64; D]],
    ) -> Result<(), TestCaseError> {
        let list = NeighborList::build(positions, domain, cutoff).unwrap();
        prop_assert_eq!(rows(&list), all_pairs(positions, &domain, cutoff));
        // Every entry (i, j) knows its mirror (j, i), and mirroring twice is the identity.
        let (offsets, neighbors, mirror) = (list.offsets(), list.neighbors(), list.mirror());
        prop_assert_eq!(mirror.len(), neighbors.len());
        for i in 0..list.len() {
            for e in offsets[i]..offsets[i + 1] {
                let j = neighbors[e] as usize;
                let m = mirror[e] as usize;
                prop_assert!(
                    (offsets[j]..offsets[j + 1]).contains(&m),
                    "entry {} of row {}",
                    e,
                    i
                );
                prop_assert_eq!(neighbors[m] as usize, i);
                prop_assert_eq!(mirror[m] as usize, e);
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn cell_list_finds_exactly_the_all_pairs_neighbours_1d((domain, cutoff, x) in case::<1>()) {
            check_against_all_pairs(domain, cutoff, &x)?;
        }

        #[test]
        fn cell_list_finds_exactly_the_all_pairs_neighbours_2d((domain, cutoff, x) in case::<2>()) {
            check_against_all_pairs(domain, cutoff, &x)?;
        }

        #[test]
        fn cell_list_finds_exactly_the_all_pairs_neighbours_3d((domain, cutoff, x) in case::<3>()) {
            check_against_all_pairs(domain, cutoff, &x)?;
        }

        /// The skin guarantee: after moves of at most skin/2 each (so no rebuild is due), the
        /// list still contains every pair now closer than the cut-off.
        #[test]
        fn skin_list_stays_valid_until_rebuild_is_due(
            (domain, cutoff, x) in case::<2>(),
            skin_fraction in 0.0..1.0f64,
            seed in any::<u64>(),
        ) {
            // Keep cut-off + skin admissible: split the drawn cut-off into both.
            let skin = skin_fraction * cutoff * 0.5;
            let cutoff = cutoff - skin;
            let mut list = NeighborList::new(domain, cutoff, skin).unwrap();
            list.update(&x).unwrap();
            let mut rng = Lcg(seed);
            let moved: Vec<[f64; 2]> = x
                .iter()
                .map(|p| {
                    let angle = std::f64::consts::TAU * rng.next();
                    let step = 0.5 * skin * rng.next() * (1.0 - 1e-12);
                    [p[0] + step * angle.cos(), p[1] + step * angle.sin()]
                })
                .collect();
            prop_assert!(!list.needs_rebuild(&moved));
            let truth = all_pairs(&moved, &domain, cutoff);
            for (i, row) in truth.iter().enumerate() {
                let listed = list.neighbors_of(i);
                for j in row {
                    prop_assert!(listed.binary_search(j).is_ok(), "pair ({}, {}) lost", i, j);
                }
            }
        }
    }

    proptest! {
        // 80 steps of an all-pairs check each: fewer cases than the tests above.
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// The relative test's guarantee: under a smooth motion with noise, whenever it keeps
        /// the list, the list holds every pair now closer than the cut-off.
        #[test]
        fn relative_test_keeps_the_list_complete(
            seed in any::<u64>(),
            amplitude in 0.2..2.0f64,
            noise in 0.0..0.3f64,
        ) {
            let domain = Domain::new([0.0; 2], [1.0; 2], [true, false]).unwrap();
            let mut positions = perturbed_lattice(18, seed);
            let cutoff = 3.0 / 18.0 * 0.9;
            let mut list = NeighborList::new(domain, cutoff, 0.3 * cutoff).unwrap();
            list.update(&positions).unwrap();
            let mut rng = Lcg(seed ^ 0x5eed);
            let dt = 0.1 / 18.0;
            for _ in 0..80 {
                for p in positions.iter_mut() {
                    let v = vortex(p);
                    let jitter = [noise * (rng.next() - 0.5), noise * (rng.next() - 0.5)];
                    *p = [
                        p[0] + dt * (amplitude * v[0] + jitter[0]),
                        p[1] + dt * (amplitude * v[1] + jitter[1]),
                    ];
                }
                let rebuilt = list.update_if_needed(&positions).unwrap();
                if rebuilt {
                    continue;
                }
                let truth = all_pairs(&positions, &domain, cutoff);
                for (i, row) in truth.iter().enumerate() {
                    for j in row {
                        prop_assert!(
                            list.neighbors_of(i).binary_search(j).is_ok(),
                            "pair ({}, {}) lost", i, j
                        );
                    }
                }
            }
        }
    }

    /// Every pair closer than `cutoff` at `positions` is in `list`.
    fn assert_complete<const D: usize>(
        list: &NeighborList<D>,
        positions: &[[f64; D]],
        domain: &Domain<D>,
        cutoff: f64,
    ) {
        for (i, row) in all_pairs(positions, domain, cutoff).iter().enumerate() {
            for j in row {
                assert!(
                    list.neighbors_of(i).binary_search(j).is_ok(),
                    "pair ({i}, {j}) lost"
                );
            }
        }
    }

    /// A lattice of `side`² particles in the unit square, each moved by up to a tenth of the
    /// spacing.
    fn perturbed_lattice(side: usize, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = Lcg(seed);
        let spacing = 1.0 / side as f64;
        (0..side * side)
            .map(|k| {
                let (a, b) = ((k % side) as f64, (k / side) as f64);
                [
                    (a + 0.5 + 0.2 * (rng.next() - 0.5)) * spacing,
                    (b + 0.5 + 0.2 * (rng.next() - 0.5)) * spacing,
                ]
            })
            .collect()
    }

    /// The Taylor–Green velocity field (amplitude 1) at x.
    fn vortex(x: &[f64; 2]) -> [f64; 2] {
        use std::f64::consts::TAU;
        [
            (TAU * x[0]).sin() * (TAU * x[1]).cos(),
            -(TAU * x[0]).cos() * (TAU * x[1]).sin(),
        ]
    }

    /// A uniform translation changes no distance: the relative test keeps the list however
    /// far (within its reach) the particles go, where Verlet's test alone rebuilds at skin/2.
    #[test]
    fn a_translation_needs_no_rebuild_beyond_half_the_skin() {
        let domain = Domain::new([0.0; 2], [1.0; 2], [true; 2]).unwrap();
        let positions = perturbed_lattice(40, 3);
        let (cutoff, skin) = (0.075, 0.01875);
        let mut list = NeighborList::new(domain, cutoff, skin).unwrap();
        list.update(&positions).unwrap();
        let shifted: Vec<[f64; 2]> = positions
            .iter()
            .map(|p| [p[0] + 0.02, p[1] - 0.01])
            .collect();
        assert!(!list.update_if_needed(&shifted).unwrap());
        assert_complete(&list, &shifted, &domain, cutoff);
        list.set_relative_test(false);
        assert!(
            list.needs_rebuild(&shifted),
            "moved 0.022 > skin/2 = 0.0094"
        );
        // One particle moving against the others by more than the skin is caught.
        list.set_relative_test(true);
        let mut apart = shifted.clone();
        apart[500][0] += 1.01 * skin;
        assert!(list.needs_rebuild(&apart));
    }

    /// The relative test's max |m_c − m_c'| (half stencil, wrapping only off the grid)
    /// against every ordered pair of non-empty cells within `reach` on each axis (cyclic
    /// distance on periodic axes), with random means and empty cells, on grids of at most
    /// ten cells per axis, where a reach of 4 covers nearly half of a periodic axis or more.
    fn assert_largest_mean_difference_is_brute_force<const D: usize>(
        domain: Domain<D>,
        cutoff: f64,
        seed: u64,
    ) {
        let mut list = NeighborList::new(domain, cutoff, 0.25 * cutoff).unwrap();
        list.update(&random_positions(200, &domain, seed)).unwrap();
        let per_axis = *list.cells.cells_per_axis();
        let cells = list.cells.num_cells();
        let mut rng = Lcg(seed);
        list.cell_mean_displacement = (0..cells)
            .map(|_| std::array::from_fn(|_| rng.next() - 0.5))
            .collect();
        list.cell_spread = (0..cells)
            .map(|_| if rng.next() < 0.2 { -1.0 } else { 0.0 })
            .collect();
        let coordinates = |cell: usize| -> [usize; D] {
            let mut rest = cell;
            std::array::from_fn(|a| {
                let c = rest % per_axis[a];
                rest /= per_axis[a];
                c
            })
        };
        for k in 1..=RELATIVE_MAX_REACH as isize {
            let reach = [k; D];
            let mut expected = 0.0f64;
            for c in 0..cells {
                for other in 0..cells {
                    if other == c || list.cell_spread[c] < 0.0 || list.cell_spread[other] < 0.0 {
                        continue;
                    }
                    let (a, b) = (coordinates(c), coordinates(other));
                    let within = (0..D).all(|axis| {
                        let d = a[axis].abs_diff(b[axis]);
                        let d = if domain.periodic()[axis] {
                            d.min(per_axis[axis] - d)
                        } else {
                            d
                        };
                        d as isize <= k
                    });
                    if within {
                        let (m, n) = (
                            list.cell_mean_displacement[c],
                            list.cell_mean_displacement[other],
                        );
                        let difference: [f64; D] = std::array::from_fn(|a| m[a] - n[a]);
                        expected = expected.max(norm_squared(&difference));
                    }
                }
            }
            assert!(expected > 0.0);
            assert_eq!(
                list.largest_mean_difference(reach),
                expected.sqrt(),
                "reach {k}, cells per axis {per_axis:?}"
            );
        }
    }

    #[test]
    fn largest_mean_difference_is_the_brute_force_maximum() {
        let plane = Domain::new([0.0; 2], [1.0, 0.7], [true, false]).unwrap();
        assert_largest_mean_difference_is_brute_force(plane, 0.16, 3);
        let box_3d = Domain::new([0.0; 3], [1.0, 0.8, 1.2], [true, false, true]).unwrap();
        assert_largest_mean_difference_is_brute_force(box_3d, 0.2, 5);
    }

    /// On a Taylor–Green vortex sampled like the SPH benchmark (100², support 3Δx, skin a
    /// quarter of it), stepped with the SPH step dt = 0.05 Δx at U = 1 for 300 steps: the
    /// list is complete at every tenth step with either test (against a fresh build), and
    /// the relative test rebuilds 2.7× less often (38 and 14 builds, pinned).
    #[test]
    fn the_relative_test_rebuilds_a_vortex_list_less_often() {
        let domain = Domain::new([0.0; 2], [1.0; 2], [true; 2]).unwrap();
        let side = 100;
        let start = perturbed_lattice(side, 11);
        let cutoff = 3.0 / side as f64;
        let skin = 0.25 * cutoff;
        let dt = 0.05 / side as f64;
        let mut builds = [0; 2];
        for (slot, relative) in [false, true].into_iter().enumerate() {
            let mut list = NeighborList::new(domain, cutoff, skin).unwrap();
            list.set_relative_test(relative);
            let mut positions = start.clone();
            list.update(&positions).unwrap();
            for step in 0..300 {
                for p in positions.iter_mut() {
                    let v = vortex(p);
                    *p = [p[0] + dt * v[0], p[1] + dt * v[1]];
                }
                list.update_if_needed(&positions).unwrap();
                if step % 10 == 9 {
                    let fresh = NeighborList::build(&positions, domain, cutoff).unwrap();
                    for i in 0..positions.len() {
                        for j in fresh.neighbors_of(i) {
                            assert!(list.neighbors_of(i).binary_search(j).is_ok());
                        }
                    }
                }
            }
            builds[slot] = list.builds();
        }
        assert_eq!(builds, [38, 14], "Verlet only, relative");
    }

    /// On 2 and 3 threads the rows are scattered by 2 and 3 stripes of 24 blocks (one each
    /// on one thread): the same list, and the all-pairs rows with consistent mirrors.
    #[test]
    fn identical_on_one_two_and_three_threads() {
        let domain = Domain::new([0.0; 3], [1.0, 2.0, 1.5], [true, false, true]).unwrap();
        let positions = random_positions(6000, &domain, 7);
        let in_pool = |threads: usize, work: &(dyn Fn() -> NeighborList<3> + Sync)| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(work)
        };
        let build = || NeighborList::build(&positions, domain, 0.12).unwrap();
        let one = in_pool(1, &build);
        // Expected 2000·(4/3)π·0.12³ ≈ 14.5 neighbours per particle.
        assert!(
            one.neighbors().len() > 10 * positions.len(),
            "too few pairs to be a test"
        );
        for threads in [2, 3] {
            let other = in_pool(threads, &build);
            assert_eq!(one.offsets(), other.offsets(), "{threads} threads");
            assert_eq!(one.neighbors(), other.neighbors(), "{threads} threads");
            assert_eq!(one.mirror(), other.mirror(), "{threads} threads");
        }
        in_pool(3, &|| {
            check_against_all_pairs(domain, 0.12, &positions).unwrap();
            build()
        });
    }

    #[test]
    fn rows_are_sorted_symmetric_and_exclude_self() {
        let domain = Domain::new([0.0; 2], [1.0; 2], [true, false]).unwrap();
        let positions = random_positions(800, &domain, 3);
        let list = NeighborList::build(&positions, domain, 0.1).unwrap();
        for i in 0..list.len() {
            let row = list.neighbors_of(i);
            assert!(
                row.windows(2).all(|w| w[0] < w[1]),
                "row {i} not strictly ascending"
            );
            for &j in row {
                assert_ne!(j as usize, i);
                assert!(list
                    .neighbors_of(j as usize)
                    .binary_search(&(i as u32))
                    .is_ok());
            }
        }
    }

    /// Periodic axes with fewer cells than the stencil's five (the list's cells are at least
    /// half the search radius wide, `CellList::with_reach`): the stencil would wrap onto a
    /// cell twice, and each neighbour must still be listed once.
    #[test]
    fn few_periodic_cells_do_not_double_count() {
        // L = 1, cut-off 0.45: 4 cells on each axis. L = 1, cut-off 0.5: 3 cells (2L/c = 4 but
        // the safety margin makes it 3).
        for cutoff in [0.45, 0.5, 0.3] {
            let domain = Domain::new([0.0; 2], [1.0; 2], [true; 2]).unwrap();
            let positions = random_positions(60, &domain, 11);
            let list = NeighborList::build(&positions, domain, cutoff).unwrap();
            assert_eq!(rows(&list), all_pairs(&positions, &domain, cutoff));
        }
        let domain = Domain::new([0.0], [1.0], [true]).unwrap();
        // 0.05 and 0.95 are 0.1 apart through the boundary; 0.45 is 0.4 from 0.05 and 0.5 from
        // 0.95.
        let list = NeighborList::build(&[[0.05], [0.95], [0.45]], domain, 0.45).unwrap();
        assert_eq!(list.cell_list().cells_per_axis(), &[4]);
        assert_eq!(list.neighbors_of(0), &[1, 2]);
        assert_eq!(list.neighbors_of(1), &[0]);
        assert_eq!(list.neighbors_of(2), &[0]);
    }

    #[test]
    fn coincident_particles_are_neighbours_of_each_other() {
        let domain = Domain::new([0.0; 3], [1.0; 3], [false; 3]).unwrap();
        let p = [0.3, 0.3, 0.3];
        let list = NeighborList::build(&[p, p, [0.9, 0.9, 0.9]], domain, 0.1).unwrap();
        assert_eq!(list.neighbors_of(0), &[1]);
        assert_eq!(list.neighbors_of(1), &[0]);
        assert!(list.neighbors_of(2).is_empty());
    }

    #[test]
    fn pair_exactly_at_the_cutoff_is_excluded() {
        let domain = Domain::new([0.0], [4.0], [false]).unwrap();
        let list = NeighborList::build(&[[1.0], [1.5], [2.0 - 1e-12]], domain, 0.5).unwrap();
        assert_eq!(list.neighbors_of(0), &[] as &[u32]);
        assert_eq!(list.neighbors_of(1), &[2]);
    }

    #[test]
    fn verlet_criterion_triggers_beyond_half_the_skin() {
        let domain = Domain::new([0.0; 2], [1.0; 2], [true; 2]).unwrap();
        let positions = random_positions(200, &domain, 5);
        let mut list = NeighborList::new(domain, 0.1, 0.02).unwrap();
        // One particle moving alone: the relative test would keep the list up to a move of
        // the whole skin (`a_translation_needs_no_rebuild_beyond_half_the_skin`).
        list.set_relative_test(false);
        assert!(list.needs_rebuild(&positions), "unbuilt list");
        assert!(list.update_if_needed(&positions).unwrap());
        assert_eq!(list.builds(), 1);
        assert!(!list.needs_rebuild(&positions));

        let mut moved = positions.clone();
        moved[17][0] += 0.0099;
        assert!(!list.needs_rebuild(&moved), "0.0099 < skin/2 = 0.01");
        assert!(!list.update_if_needed(&moved).unwrap());
        assert_eq!(list.builds(), 1);

        moved[17][0] += 0.0002;
        assert!(list.needs_rebuild(&moved), "0.0101 > skin/2");
        assert!(list.update_if_needed(&moved).unwrap());
        assert_eq!(list.builds(), 2);
        // The reference positions are now `moved`.
        assert!(!list.needs_rebuild(&moved));

        // A move through the periodic boundary is measured by its minimum image: a particle
        // shifted by a whole period has not moved.
        let mut wrapped = moved.clone();
        wrapped[3][1] += 1.0;
        assert!(!list.needs_rebuild(&wrapped));
        wrapped.pop();
        assert!(list.needs_rebuild(&wrapped), "particle count changed");
        let mut broken = moved.clone();
        broken[0][0] = f64::NAN;
        assert!(list.needs_rebuild(&broken));
        assert!(matches!(
            list.update(&broken),
            Err(NeighborError::NonFinitePosition { index: 0, axis: 0, value }) if value.is_nan()
        ));
    }

    #[test]
    fn update_reuses_its_buffers() {
        let domain = Domain::new([0.0; 3], [1.0; 3], [true; 3]).unwrap();
        let positions = random_positions(3000, &domain, 9);
        let mut list = NeighborList::build(&positions, domain, 0.15).unwrap();
        let pointers = |list: &NeighborList<3>| {
            (
                list.neighbors().as_ptr(),
                list.offsets().as_ptr(),
                list.cell_list().particles_in_cell(0).as_ptr(),
            )
        };
        let before = pointers(&list);
        let shifted: Vec<[f64; 3]> = positions.iter().map(|p| p.map(|c| c + 0.001)).collect();
        list.update(&shifted).unwrap();
        list.update(&positions).unwrap();
        assert_eq!(pointers(&list), before);
        assert_eq!(list.builds(), 3);
    }

    #[test]
    fn invalid_requests_are_reported() {
        assert_eq!(
            Domain::new([0.0, 1.0], [1.0, 1.0], [false; 2]),
            Err(NeighborError::InvalidBox {
                axis: 1,
                lo: 1.0,
                hi: 1.0
            })
        );
        assert!(matches!(
            Domain::new([f64::NAN], [1.0], [false]),
            Err(NeighborError::InvalidBox { axis: 0, .. })
        ));
        let domain = Domain::new([0.0; 2], [1.0, 4.0], [false, true]).unwrap();
        assert_eq!(
            NeighborList::new(domain, 0.0, 0.0).unwrap_err(),
            NeighborError::InvalidCutoff { cutoff: 0.0 }
        );
        assert_eq!(
            NeighborList::new(domain, 0.1, -1.0).unwrap_err(),
            NeighborError::InvalidSkin { skin: -1.0 }
        );
        // Open axis 0 accepts a cut-off larger than the box; periodic axis 1 rejects > L/2.
        assert!(NeighborList::new(domain, 1.5, 0.5).is_ok());
        assert_eq!(
            NeighborList::new(domain, 1.5, 0.6).unwrap_err(),
            NeighborError::SearchRadiusExceedsHalfPeriod {
                axis: 1,
                search_radius: 2.1,
                period: 4.0
            }
        );
        let mut list = NeighborList::new(domain, 0.3, 0.0).unwrap();
        list.update(&[[0.1, 0.2]]).unwrap();
        assert!(matches!(
            list.update(&[[0.1, 0.2], [0.5, f64::INFINITY]]),
            Err(NeighborError::NonFinitePosition {
                index: 1,
                axis: 1,
                ..
            })
        ));
        assert_eq!(list.len(), 1, "failed update leaves the previous list");
    }

    #[test]
    fn minimum_image_wraps_only_periodic_axes() {
        let lengths = [2.0, 2.0, 10.0];
        let periodic = [true, false, true];
        assert_eq!(
            minimum_image([1.5, 1.5, 1.5], &lengths, &periodic),
            [-0.5, 1.5, 1.5]
        );
        assert_eq!(
            minimum_image([-1.5, -1.5, 6.0], &lengths, &periodic),
            [0.5, -1.5, -4.0]
        );
        assert_eq!(
            minimum_image([4.25, 0.0, -23.0], &lengths, &periodic),
            [0.25, 0.0, -3.0]
        );
        assert_eq!(
            minimum_image([0.3, 0.3, 0.3], &lengths, &periodic),
            [0.3, 0.3, 0.3]
        );
    }
}
