//! The rates pass with each pair evaluated once (Newton's third law), for the configurations
//! where every pair term is symmetric or antisymmetric in (i, j): one smoothing length for
//! every pair ([`View::uniform_h`]), no energy equation and no transport-velocity shifting.
//!
//! Why row j may take row i's numbers. With equal h the kernel gradient is antisymmetric bit
//! for bit (∇W_ji = −∇W_ij: the minimum image negates exactly and s_ij depends on r only), and
//! so are x_ij and v_ij. The pressure factor P_i/ρ_i² + P_j/ρ_j² + Π_ij (seed eqs. 2.5, 2.12;
//! Π_ij depends on v_ij·x_ij and pair means only), the Morris factor K_ij (`viscosity.rs`) and
//! the continuity rate m v_ij·∇W_ij (seed eq. 2.7) are symmetric, since a sum or product of
//! two numbers does not depend on their order. Hence the acceleration term of the pair for j
//! is, bit for bit, the negative of the one for i, the continuity term is the same, and only
//! the δ-SPH term (`density_diffusion.rs`, which carries V_j = m/ρ_j for i and V_i for j) is
//! evaluated twice, from the same pair.
//!
//! Two passes over the rows, with one writer per slot and per rate and every sum in a fixed
//! order, so the result is the same on any number of threads:
//! 1. For row i, the entries j > i (a suffix of the sorted row): the pair's terms for j into
//!    the entry's slot (zero beyond the support), and the sum of row i's own terms of these
//!    pairs, in row order.
//! 2. For row i: the terms for i of its entries j < i, read in row order at the slot of the
//!    mirror entry (j, i) of row j, then the own sum of pass 1.
//!
//! Pass 2 of row i reads pass 1 of rows j < i only, so one sweep in row order runs pass 2 of
//! each row right after its pass 1, while the mirror slots it reads are still in cache (on a
//! lattice-ordered 100² set they were written at most a few hundred rows earlier; the slots
//! of all rows, 10 MB, do not fit in the cache). In parallel the rows are cut into one
//! contiguous block per thread, each swept in order; a row with a neighbour j < i in an
//! earlier block gets its pass 2 after all blocks are done. The cut changes which thread
//! adds a sum and when, not what is added in which order.
//!
//! Pass 1 does half the pair work of the gather form (`rhs::View::rates_uniform_h`), which
//! forms every pair twice, once from each side. The sums are not taken in the gather form's
//! order (the terms j > i are summed apart from those j < i, and the pressure and viscous
//! accelerations of a pair are added as one vector), so the two forms agree to round-off,
//! not bit for bit.
//!
//! Measured with `benches/sph_taylor_green.rs` (Taylor–Green 100², leapfrog without shifting,
//! list builds included; its `leapfrog_gather` case runs the gather pass in the same run), on
//! a nearly idle box: 3.91–3.96 against 5.12–5.22 ms per step on 2 threads, 7.04–7.12 against
//! 9.01–9.30 on one. With the two passes apart (pass 2 reading the slots back from memory; an
//! older list build) it was 4.70 against 5.25 and 8.90 against 9.14. The 3D box of the bench
//! (92 interacting pairs among 250 list entries per particle): 116–121 against 143 ms on one
//! thread, 69.4–73.8 against 73.0–73.5 on two (a
//! neighbour reach spans three lattice planes, 3072 rows, so on two threads a fifth of the
//! rows are deferred, and the slots of three planes, 25 MB, do not fit in the cache).

use super::density_diffusion::diffusion_rate;
use super::gravity::add_gravity;
use super::momentum::add_pressure_force;
use super::pair::Pair;
use super::rhs::{PairChunk, Properties, Rates, View, PARALLEL_MIN_PARTICLES};
use super::viscosity::{add_viscous_force, morris_factor};
use crate::kernel::Kernel;
use rayon::prelude::*;

/// The terms of one pair (i, j), j > i, as row j receives them (row i sums its own in pass 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairTerms<const D: usize> {
    /// The pair's dv_i/dt; dv_j/dt is its negative.
    pub acceleration: [f64; D],
    /// The pair's dρ_j/dt (continuity and diffusion).
    pub density_j: f64,
}

impl<const D: usize> PairTerms<D> {
    /// The terms of a pair beyond the support.
    const ZERO: Self = Self {
        acceleration: [0.0; D],
        density_j: 0.0,
    };
}

impl<const D: usize> Default for PairTerms<D> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// The per-entry terms of pass 1, kept between evaluations so that the buffer is allocated
/// once.
#[derive(Clone, Debug, Default)]
pub struct SymmetricPairs<const D: usize> {
    /// Per entry (i, j) with j > i, the pair's terms for row j (pass 1); the entries j < i
    /// are unused. Row j reads them through [`crate::neighbors::NeighborList::mirror`].
    terms: Vec<PairTerms<D>>,
}

impl<const D: usize> SymmetricPairs<D> {
    /// Whether the configuration of `view` has only (anti)symmetric pair terms (module
    /// documentation).
    pub fn applies(view: &View<D>) -> bool {
        view.uniform_h() && !view.layout.energy && view.config.transport_shifting().is_none()
    }

    /// The rates of the moving particles at x (`rates.len() == view.moving`) by the two passes
    /// of the module documentation, in one sweep per block of rows.
    pub fn fill_rates<K: Kernel>(
        &mut self,
        kernel: &K,
        view: &View<D>,
        x: &[f64],
        props: &[Properties],
        rates: &mut [Rates<D>],
    ) {
        let moving = view.moving;
        let offsets = &view.neighbors.offsets()[..=moving];
        let entries = view.neighbors.neighbors().len();
        if self.terms.len() < entries {
            self.terms.resize(entries, PairTerms::ZERO);
        }
        let threads = rayon::current_num_threads();
        let blocks = if moving >= PARALLEL_MIN_PARTICLES && threads > 1 {
            BLOCKS_PER_THREAD * threads
        } else {
            1
        };
        let block_rows = moving.div_ceil(blocks).max(1);
        let terms = &mut self.terms[..offsets[moving]];
        let mirror = view.neighbors.mirror();
        // The blocks in parallel, each sweeping its rows in order: pass 1, and pass 2 where
        // every neighbour j < i is in the block (and therefore done).
        split_blocks(
            0,
            offsets,
            block_rows,
            &mut rates[..moving],
            terms,
            &|first, block_rates, block_terms| {
                let base = offsets[first];
                let mut chunk = PairChunk::<D>::default();
                for (k, out) in block_rates.iter_mut().enumerate() {
                    let i = first + k;
                    let (done, rest) = block_terms.split_at_mut(offsets[i] - base);
                    let row_terms = &mut rest[..offsets[i + 1] - offsets[i]];
                    let row = view.neighbors.neighbors_of(i);
                    let lower = row.partition_point(|&j| (j as usize) < i);
                    *out = upper_terms(kernel, view, x, props, i, lower, row_terms, &mut chunk);
                    if row.first().is_none_or(|&j| j as usize >= first) {
                        finish_row(view, offsets, mirror, done, base, i, lower, out);
                    }
                }
            },
        );
        // Pass 2 of the rows with a neighbour j < i in an earlier block.
        let terms = &self.terms[..offsets[moving]];
        let finish_deferred = |(b, block_rates): (usize, &mut [Rates<D>])| {
            let first = b * block_rows;
            for (k, out) in block_rates.iter_mut().enumerate() {
                let i = first + k;
                let row = view.neighbors.neighbors_of(i);
                if row.first().is_some_and(|&j| (j as usize) < first) {
                    let lower = row.partition_point(|&j| (j as usize) < i);
                    finish_row(view, offsets, mirror, terms, 0, i, lower, out);
                }
            }
        };
        if blocks > 1 {
            rates[..moving]
                .par_chunks_mut(block_rows)
                .enumerate()
                .for_each(finish_deferred);
        } else {
            rates[..moving]
                .chunks_mut(block_rows)
                .enumerate()
                .for_each(finish_deferred);
        }
    }
}

/// Blocks per rayon thread of the sweep: more would balance the threads better on a shared
/// machine, but each block defers the pass 2 of its rows within a neighbour reach of its
/// first row (three lattice rows, 300 rows of the 100² Taylor–Green set; the last block also
/// those that reach the first rows through a periodic boundary), whose mirror slots are then
/// read from memory. Measured with 1, 2 and 4 blocks per thread: the same step time within
/// the noise.
const BLOCKS_PER_THREAD: usize = 1;

/// Calls `visit(first, rates, terms)` for each run of `block_rows` rows from `first` on, in
/// parallel, with the run's rates and its rows' slots of `terms` (`offsets` from row `first`).
fn split_blocks<const D: usize, F>(
    first: usize,
    offsets: &[usize],
    block_rows: usize,
    rates: &mut [Rates<D>],
    terms: &mut [PairTerms<D>],
    visit: &F,
) where
    F: Fn(usize, &mut [Rates<D>], &mut [PairTerms<D>]) + Sync,
{
    let count = rates.len();
    if count <= block_rows {
        visit(first, rates, terms);
        return;
    }
    let middle = count.div_ceil(block_rows).div_ceil(2) * block_rows;
    let (left, right) = rates.split_at_mut(middle);
    let (left_terms, right_terms) = terms.split_at_mut(offsets[middle] - offsets[0]);
    rayon::join(
        || {
            split_blocks(
                first,
                &offsets[..=middle],
                block_rows,
                left,
                left_terms,
                visit,
            )
        },
        || {
            split_blocks(
                first + middle,
                &offsets[middle..],
                block_rows,
                right,
                right_terms,
                visit,
            )
        },
    );
}

/// Pass 2 for row i: the terms for i of its first `lower_entries` entries (those j < i), read
/// at the mirror entries in `terms` (which starts at entry `base`), then the row's own sum
/// `out` from pass 1, then gravity.
#[allow(clippy::too_many_arguments)]
fn finish_row<const D: usize>(
    view: &View<D>,
    offsets: &[usize],
    mirror: &[u32],
    terms: &[PairTerms<D>],
    base: usize,
    i: usize,
    lower_entries: usize,
    out: &mut Rates<D>,
) {
    let start = offsets[i];
    let mut lower = Rates::<D>::default();
    for &m in &mirror[start..start + lower_entries] {
        let t = &terms[m as usize - base];
        for (a, t) in lower.acceleration.iter_mut().zip(&t.acceleration) {
            *a -= t;
        }
        lower.density += t.density_j;
    }
    for (a, upper) in lower.acceleration.iter_mut().zip(&out.acceleration) {
        *a += upper;
    }
    lower.density += out.density;
    if let Some(g) = &view.config.gravity {
        add_gravity(&mut lower.acceleration, g);
    }
    *out = lower;
}

/// Pass 1 for row i: the terms for row j of its entries j > i (those from `split` on) into
/// `row_terms` (the row's slots; zero beyond the support; the slots j < i are not written);
/// returns the sum of row i's own terms of those pairs, in row order.
///
/// The optional terms of the configuration (artificial viscosity, Morris viscosity, density
/// by continuity, δ-SPH diffusion) are constants of [`upper_terms_of`], one copy compiled per
/// combination, so that the pair loop tests none of them per pair (the numbers and their
/// order are those of the one loop with the tests; with the one fill and the kernel loop
/// out of line, 10–11 % fewer instructions per step: `benches/sph_taylor_green.rs`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn upper_terms<const D: usize, K: Kernel>(
    kernel: &K,
    view: &View<D>,
    x: &[f64],
    props: &[Properties],
    i: usize,
    split: usize,
    row_terms: &mut [PairTerms<D>],
    chunk: &mut PairChunk<D>,
) -> Rates<D> {
    let args = (kernel, view, x, props, i, split, row_terms, chunk);
    let continuity = view.layout.continuity;
    let diffusion = continuity && view.config.density_diffusion.is_some();
    match (
        view.config.artificial_viscosity.is_some(),
        view.config.viscosity.is_some(),
        continuity,
        diffusion,
    ) {
        (false, true, true, true) => upper_terms_of::<D, K, false, true, true, true>(args),
        (false, true, true, false) => upper_terms_of::<D, K, false, true, true, false>(args),
        (false, true, false, _) => upper_terms_of::<D, K, false, true, false, false>(args),
        (false, false, true, true) => upper_terms_of::<D, K, false, false, true, true>(args),
        (false, false, true, false) => upper_terms_of::<D, K, false, false, true, false>(args),
        (false, false, false, _) => upper_terms_of::<D, K, false, false, false, false>(args),
        (true, true, true, true) => upper_terms_of::<D, K, true, true, true, true>(args),
        (true, true, true, false) => upper_terms_of::<D, K, true, true, true, false>(args),
        (true, true, false, _) => upper_terms_of::<D, K, true, true, false, false>(args),
        (true, false, true, true) => upper_terms_of::<D, K, true, false, true, true>(args),
        (true, false, true, false) => upper_terms_of::<D, K, true, false, true, false>(args),
        (true, false, false, _) => upper_terms_of::<D, K, true, false, false, false>(args),
    }
}

/// The arguments of [`upper_terms`], passed on as one tuple.
type UpperArgs<'a, 'v, const D: usize, K> = (
    &'a K,
    &'a View<'v, D>,
    &'a [f64],
    &'a [Properties],
    usize,
    usize,
    &'a mut [PairTerms<D>],
    &'a mut PairChunk<D>,
);

/// [`upper_terms`] for one combination of the optional terms: artificial viscosity (`AV`),
/// Morris viscosity (`VISCOUS`), density by continuity (`CONTINUITY`) and δ-SPH diffusion
/// (`DIFFUSION`, only with continuity).
///
/// The row's slots from `split` on are zeroed in one fill before the pairs are written:
/// zeroing the skin entries between kept pairs as they were passed took one fill of varying
/// length per kept pair, whose length the branch predictor could not learn once the
/// particles had left the lattice (callgrind's branch simulation of
/// `examples/taylor_green_step_windows.rs`: 14 000 of the 77 000 branch misses of a step on
/// the lattice, 21 000 of 100 000 at t ≈ 0.38; 300 after).
#[inline(never)]
fn upper_terms_of<
    const D: usize,
    K: Kernel,
    const AV: bool,
    const VISCOUS: bool,
    const CONTINUITY: bool,
    const DIFFUSION: bool,
>(
    (kernel, view, x, props, i, split, row_terms, chunk): UpperArgs<'_, '_, D, K>,
) -> Rates<D> {
    let mut own = Rates::<D>::default();
    let row = view.neighbors.neighbors_of(i);
    row_terms[split..].fill(PairTerms::ZERO);
    let (positions, velocities) = (view.positions(x), view.velocities(x));
    let h = view.h[i];
    let m = view.mass;
    let p_i = &props[i];
    let v_i = &velocities[i];
    let av = view.config.artificial_viscosity.as_ref();
    let nu = view.config.viscosity.unwrap_or(0.0);
    let delta = view.config.density_diffusion.unwrap_or(0.0);
    let mut next = split;
    while next < row.len() {
        next = chunk.gather(view.domain, positions, row, next, i, kernel, h, None);
        chunk.gradients(kernel, h);
        for k in 0..chunk.len {
            let j = chunk.neighbor[k] as usize;
            let p_j = &props[j];
            let v_j = &velocities[j];
            let dv = std::array::from_fn(|a| v_i[a] - v_j[a]);
            let pair = Pair::from_gradient(chunk.dx[k], chunk.r2[k], dv, chunk.grad[k], h, h);
            let c_mean = 0.5 * (p_i.sound_speed + p_j.sound_speed);
            let pi = match av {
                Some(av) if AV => av.pi(&pair, c_mean, 0.5 * (p_i.rho + p_j.rho)),
                _ => 0.0,
            };
            let factor = p_i.pressure_over_rho2 + p_j.pressure_over_rho2 + pi;
            let mut acceleration = [0.0; D];
            add_pressure_force(&mut acceleration, m, factor, &pair);
            let inverse_r2 = if VISCOUS || DIFFUSION {
                pair.inverse_regularised_r2()
            } else {
                0.0
            };
            if VISCOUS {
                let k = morris_factor(nu, p_i.inverse_rho, p_j.inverse_rho, &pair, inverse_r2);
                add_viscous_force(&mut acceleration, m, k, &pair);
            }
            let (mut density_i, mut density_j) = (0.0, 0.0);
            if CONTINUITY {
                let rate = m * pair.dv_dot_grad;
                density_i = rate;
                density_j = rate;
                if DIFFUSION {
                    let volume_i = m * p_i.inverse_rho;
                    let volume_j = m * p_j.inverse_rho;
                    density_i += diffusion_rate(
                        delta, p_i.rho, p_j.rho, volume_j, c_mean, &pair, inverse_r2,
                    );
                    // Row j's own term: the pair (j, i) has the same x·∇W, and ψ the sign of
                    // ρ_i − ρ_j.
                    density_j += diffusion_rate(
                        delta, p_j.rho, p_i.rho, volume_i, c_mean, &pair, inverse_r2,
                    );
                }
            }
            for (a, t) in own.acceleration.iter_mut().zip(&acceleration) {
                *a += t;
            }
            own.density += density_i;
            row_terms[chunk.entry[k] as usize] = PairTerms {
                acceleration,
                density_j,
            };
        }
    }
    own
}
