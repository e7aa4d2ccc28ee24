//! The Jacobian pattern of the SPH system from the neighbour graph: every unknown of particle
//! i (position, velocity, ρ, u) may depend on every unknown of i and of each listed neighbour
//! j. The list holds all pairs within support·max h·headroom + skin at its last build, which is
//! the margin: the pattern stays valid until the list is rebuilt, and then `after_step`
//! reports `sparsity_changed`.
//!
//! Two couplings lie outside the pattern: the volume constraint's ratio s, which couples every
//! particle to every other and is frozen while the integrator assembles the Jacobian
//! (`volume_constraint.rs`), and with particle shifting a two-hop one, dρ_i/dt reading δv_k of
//! a neighbour k, which reads V_j = m/ρ_j and x_j of k's neighbours (`shifting.rs`). The latter
//! is left in: it changes the coloured entries of ∂ρ̇/∂x by ~0.6 % of their norm (16²,
//! Ma = 0.003, t = 0.06, measured against single-column differences). Whether it causes the
//! Newton failures that remain at Ma = 0.003 (scenes/README.md, "SPH low-Mach Taylor–Green")
//! is not known.

//!
//! # The truncated pattern of the analytic Jacobian
//! When the analytic Jacobian covers the configuration (`jacobian.rs`), the pattern holds only
//! the pairs closer than [`ANALYTIC_PATTERN_RADIUS`] × the support radius at the positions of
//! the last reported pattern change (a list build, or a move of half the skin since the last
//! change: `after_step`), instead of every listed pair (support + skin): the analytic
//! fill computes the entries of the pattern it is given and drops the others, so a pattern
//! smaller than the true dependences makes J inexact, not wrong (the coloured assembly would
//! mix columns). The sparse LU is what a smaller pattern buys: faer's LU orders columns for
//! the structure of AᵀA (two hops of the neighbour graph), and at 50² (12 500 unknowns, ~45
//! listed neighbours, quintic spline) one numeric factorisation took 21 s, 98 % of a BDF run;
//! with the pattern cut at 2h (2/3 of the support) 3.4 s, with the same steps and Newton
//! iterations (`taylor_green_low_mach -- 50 0.002 0.01 bdf`, scenes/README.md). What the cut
//! drops are the entries of pairs beyond 2h, where the quintic spline's W′ is below a tenth of
//! its peak: measured on a disordered 16² box, J·v of the velocity rows moves by 7 % of its
//! norm (`tests/sph_low_mach.rs`), which Newton absorbs as an inexact Jacobian.
//!
//! The truncated pattern also keeps only two entries in each position row: ∂ẋ^a_i/∂x^a_i and
//! ∂ẋ^a_i/∂v^a_i = 1. Without particle shifting that is all of the row (ẋ = v); with the
//! transport velocity ẋ = v + δv it drops ∂δv_i/∂x_j, ∂δv_i/∂ρ_j and the cross terms
//! ∂δv^a_i/∂x^b_i, so Newton's matrix I − hγJ differs from the exact one by hγ ∂δv/∂(x, ρ) in
//! those rows. What it buys: the linear solver eliminates the positions before the LU
//! (`pmol_integrators::schur_complement_lu`), which then factorises velocity and ρ only, 3
//! unknowns per particle of 5 in 2D. `scheme.jacobian_exact_positions = true` keeps the whole
//! rows (and the positions in the LU). Measured in scenes/README.md ("SPH low-Mach
//! Taylor–Green", session 13).

use super::SphScheme;
use crate::kernel::Kernel;
use pmol_integrators::sparsity::PatternError;
use pmol_integrators::SparsityPattern;

/// The radius of the analytic Jacobian's pattern as a fraction of the kernel support radius
/// (see the module documentation).
pub const ANALYTIC_PATTERN_RADIUS: f64 = 2.0 / 3.0;

impl<const D: usize> SphScheme<D> {
    pub(super) fn sparsity_pattern(&self) -> Result<SparsityPattern, PatternError> {
        self.pattern_requested.set();
        let truncated = self.analytic_jacobian_gap().is_none()
            && self.pattern_positions.len() == self.layout.particles;
        let reach = ANALYTIC_PATTERN_RADIUS
            * self.config.kernel.support()
            * self.h.iter().copied().fold(0.0, f64::max);
        let within = |i: usize, j: usize| {
            if !truncated {
                return true;
            }
            let dx = self
                .domain
                .displacement(&self.pattern_positions[i], &self.pattern_positions[j]);
            crate::euler::dot(&dx, &dx) < reach * reach
        };
        let layout = self.layout;
        let k = layout.per_particle();
        let mut entries =
            Vec::with_capacity(k * k * (layout.particles + self.neighbors.neighbors().len()));
        let (mut rows, mut cols) = (Vec::with_capacity(k), Vec::with_capacity(k));
        // The position rows of the truncated pattern: ∂ẋ/∂x on the diagonal and ∂ẋ/∂v = 1
        // (module documentation); the position of a particle comes first in `indices_of`.
        let kinematic_positions =
            (truncated && !self.config.exact_position_rows).then_some(layout.dimension);
        let velocity_offset = layout.velocities();
        for i in 0..layout.particles {
            layout.indices_of(i, &mut rows);
            if let Some(d) = kinematic_positions {
                for &r in &rows[..d] {
                    entries.push((r, r));
                    entries.push((r, r + velocity_offset));
                }
                rows.drain(..d);
            }
            let couple = |j: usize, cols: &mut Vec<usize>, entries: &mut Vec<(usize, usize)>| {
                layout.indices_of(j, cols);
                for &r in rows.iter() {
                    for &c in cols.iter() {
                        entries.push((r, c));
                    }
                }
            };
            couple(i, &mut cols, &mut entries);
            for &j in self.neighbors.neighbors_of(i) {
                if within(i, j as usize) {
                    couple(j as usize, &mut cols, &mut entries);
                }
            }
        }
        SparsityPattern::from_entries(layout.len(), entries)
    }
}
