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
//! Two passes over the rows, both in parallel and with one writer per entry, so the result is
//! the same on any number of threads:
//! 1. For each row i, the entries j > i (a suffix of the sorted row): the pair's terms for i
//!    and for j into the entry's slot (zero beyond the support). Each task writes the slots
//!    of its own rows only.
//! 2. For each row i, in row order: the sum of the terms for i, read from the entry's own
//!    slot for j > i and from the slot of the mirror entry (j, i) of row j for j < i.
//!
//! Pass 1 does half the pair work of the gather form (`rhs::View::rates_uniform_h`), which
//! forms every pair twice, once from each side. The sums are taken in the same row order, but
//! the pressure and viscous accelerations of a pair are added as one vector instead of one
//! after the other, so the two forms agree to round-off, not bit for bit.
//! Measured with `benches/sph_taylor_green.rs` (Taylor–Green 100², leapfrog without shifting,
//! idle box, second of two runs): 5.25 → 4.70 ms per step on 2 threads, 9.14 → 8.90 ms on
//! one (list builds included; the pass-2 reads through the mirrors and the zero slots of the
//! Verlet skin take back much of what pass 1 saves). The 3D box of the bench (92 interacting
//! pairs among 250 list entries per particle): 143 → 130 ms on one thread, 72.4 → 71.8 ms on
//! two.

use super::artificial_viscosity::ArtificialViscosity;
use super::density_diffusion::diffusion_rate;
use super::gravity::add_gravity;
use super::momentum::add_pressure_force;
use super::pair::Pair;
use super::rhs::{
    split_rows_of, PairChunk, Properties, Rates, View, PARALLEL_MIN_PARTICLES, PARTICLES_PER_TASK,
};
use super::viscosity::{add_viscous_force, morris_factor};
use crate::kernel::Kernel;
use crate::neighbors::NeighborList;
use rayon::prelude::*;

/// The terms of one pair (i, j), j > i, as row i and row j receive them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairTerms<const D: usize> {
    /// The pair's dv_i/dt; dv_j/dt is its negative.
    pub acceleration: [f64; D],
    /// The pair's dρ_i/dt (continuity and diffusion).
    pub density_i: f64,
    /// The pair's dρ_j/dt.
    pub density_j: f64,
}

impl<const D: usize> PairTerms<D> {
    /// The terms of a pair beyond the support.
    const ZERO: Self = Self {
        acceleration: [0.0; D],
        density_i: 0.0,
        density_j: 0.0,
    };
}

impl<const D: usize> Default for PairTerms<D> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// The mirror index of every neighbour-list entry and the per-entry terms of pass 1, kept
/// between evaluations (the mirrors until the list is rebuilt).
#[derive(Clone, Debug, Default)]
pub struct SymmetricPairs<const D: usize> {
    /// For entry e = (i, j) with j < i, the entry (j, i) of row j (pass 2 reads the terms
    /// there; the entries j > i hold their own terms and no mirror).
    mirror: Vec<u32>,
    /// Per row, the next unassigned entry below the diagonal (while the mirrors are formed).
    cursor: Vec<usize>,
    /// The list generation (`SphScheme::total_builds`) the mirrors are for.
    generation: Option<u64>,
    /// Per entry (i, j) with j > i, the pair's terms (pass 1); the entries j < i are unused.
    terms: Vec<PairTerms<D>>,
}

impl<const D: usize> SymmetricPairs<D> {
    /// Whether the configuration of `view` has only (anti)symmetric pair terms (module
    /// documentation).
    pub fn applies(view: &View<D>) -> bool {
        view.uniform_h()
            && !view.layout.energy
            && view.config.transport_shifting().is_none()
            && view.neighbors.neighbors().len() < u32::MAX as usize
    }

    /// Forms the mirrors of `list` unless they are those of `generation` already, in one
    /// O(entries) sweep: rows are sorted, so the entries (j, i) with i < j of row j are met in
    /// ascending i while the rows i are swept in ascending order, and each takes the next slot
    /// of row j. Returns false (the mirrors are then unusable) if the list is not symmetric,
    /// which a list built from one distance per pair always is.
    pub fn refresh(&mut self, list: &NeighborList<D>, generation: u64) -> bool {
        if self.generation == Some(generation) {
            return true;
        }
        self.generation = None;
        let offsets = list.offsets();
        let neighbors = list.neighbors();
        self.mirror.clear();
        self.mirror.resize(neighbors.len(), 0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&offsets[..list.len()]);
        for i in 0..list.len() {
            for e in offsets[i]..offsets[i + 1] {
                let j = neighbors[e] as usize;
                if j <= i {
                    continue;
                }
                let m = self.cursor[j];
                if m >= offsets[j + 1] || neighbors[m] as usize != i {
                    return false;
                }
                self.mirror[m] = e as u32;
                self.cursor[j] += 1;
            }
        }
        self.generation = Some(generation);
        true
    }

    /// The rates of the moving particles at x (`rates.len() == view.moving`) by the two passes
    /// of the module documentation; the mirrors must be current ([`refresh`](Self::refresh)).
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
        let grain = if moving >= PARALLEL_MIN_PARTICLES {
            PARTICLES_PER_TASK
        } else {
            usize::MAX
        };
        split_rows_of(
            0,
            offsets,
            &mut rates[..moving],
            &mut self.terms[..offsets[moving]],
            grain,
            &|i, _, row_terms, chunk: &mut PairChunk<D>| {
                upper_terms(kernel, view, x, props, i, row_terms, chunk);
            },
        );
        let (terms, mirror) = (&self.terms, &self.mirror);
        let sum_row = |i: usize| -> Rates<D> {
            let row = view.neighbors.neighbors_of(i);
            let (start, end) = (offsets[i], offsets[i + 1]);
            let split = start + row.partition_point(|&j| (j as usize) < i);
            let mut out = Rates::<D>::default();
            for &m in &mirror[start..split] {
                let t = &terms[m as usize];
                for (a, t) in out.acceleration.iter_mut().zip(&t.acceleration) {
                    *a -= t;
                }
                out.density += t.density_j;
            }
            for t in &terms[split..end] {
                for (a, t) in out.acceleration.iter_mut().zip(&t.acceleration) {
                    *a += t;
                }
                out.density += t.density_i;
            }
            if let Some(g) = &view.config.gravity {
                add_gravity(&mut out.acceleration, g);
            }
            out
        };
        if moving >= PARALLEL_MIN_PARTICLES {
            rates[..moving]
                .par_iter_mut()
                .with_min_len(PARTICLES_PER_TASK)
                .enumerate()
                .for_each(|(i, r)| *r = sum_row(i));
        } else {
            for (i, r) in rates[..moving].iter_mut().enumerate() {
                *r = sum_row(i);
            }
        }
    }
}

/// Pass 1 for row i: the terms of its entries j > i into `row_terms` (the row's slots; zero
/// beyond the support; the slots j < i are not written).
fn upper_terms<const D: usize, K: Kernel>(
    kernel: &K,
    view: &View<D>,
    x: &[f64],
    props: &[Properties],
    i: usize,
    row_terms: &mut [PairTerms<D>],
    chunk: &mut PairChunk<D>,
) {
    let row = view.neighbors.neighbors_of(i);
    let split = row.partition_point(|&j| (j as usize) < i);
    // The next entry whose terms are not written yet (skin entries are zeroed as they are
    // passed, instead of clearing the row first).
    let mut unwritten = split;
    let (positions, velocities) = (view.positions(x), view.velocities(x));
    let h = view.h[i];
    let m = view.mass;
    let p_i = &props[i];
    let v_i = &velocities[i];
    let av: Option<&ArtificialViscosity> = view.config.artificial_viscosity.as_ref();
    let nu = view.config.viscosity;
    let continuity = view.layout.continuity;
    let diffusion = view.config.density_diffusion;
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
            let e = chunk.entry[k] as usize;
            row_terms[unwritten..e].fill(PairTerms::ZERO);
            unwritten = e + 1;
            let c_mean = 0.5 * (p_i.sound_speed + p_j.sound_speed);
            let pi = match av {
                Some(av) => av.pi(&pair, c_mean, 0.5 * (p_i.rho + p_j.rho)),
                None => 0.0,
            };
            let factor = p_i.pressure_over_rho2 + p_j.pressure_over_rho2 + pi;
            let mut acceleration = [0.0; D];
            add_pressure_force(&mut acceleration, m, factor, &pair);
            let inverse_r2 = if nu.is_some() || diffusion.is_some() {
                pair.inverse_regularised_r2()
            } else {
                0.0
            };
            if let Some(nu) = nu {
                let k = morris_factor(nu, p_i.inverse_rho, p_j.inverse_rho, &pair, inverse_r2);
                add_viscous_force(&mut acceleration, m, k, &pair);
            }
            let (mut density_i, mut density_j) = (0.0, 0.0);
            if continuity {
                let rate = m * pair.dv_dot_grad;
                density_i = rate;
                density_j = rate;
                if let Some(delta) = diffusion {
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
            row_terms[e] = PairTerms {
                acceleration,
                density_i,
                density_j,
            };
        }
    }
    row_terms[unwritten..].fill(PairTerms::ZERO);
}
