//! The projection phase (seed sec. 4, after eq. 4.6) and, with a resampling probability below
//! one, the BGK collision step: macroscopic fields from the particles (`interpolation.rs`),
//! velocities of the colliding particles redrawn from the local equilibrium
//! (`equilibrium.rs`, `realisation.rs`), then moment-matched per cell (`sampling.rs`) so that
//! mass, momentum and energy of every cell are unchanged to round-off.
//!
//! With cell sums the draws of a cell all use the cell's u and e, and the moment matching
//! reduces them to "the cell's moments with the shape f*". With kernel interpolation each
//! particle draws from the equilibrium of u(xᵢ), e(xᵢ) interpolated linearly between the
//! kernel estimates at the cell centres, so the resampled gas keeps a sub-cell variation of
//! velocity and temperature (which the moment matching then shifts and scales as a whole, cell
//! by cell). This is what makes kernel interpolation markedly less diffusive (`scenes/README.md`).
//!
//! Every random number is drawn from the counter (seed, step, particle index), and every sum
//! runs over a cell's members in index order, so the result is the same bits on any number of
//! rayon threads. The buffers are allocated on the first call and reused (no allocation per
//! step once the problem size is reached).

use rayon::prelude::*;

use super::equilibrium::Equilibrium;
use super::interpolation::{
    cell_sums, internal_energy, kernel_fields, Bins, CellFields, CellGrid, Interpolation, OUTSIDE,
};
use super::realisation::EulerRealisation;
use super::rng::{CounterRng, Stream};
use super::sampling::{MomentMatch, SetMoments};

/// What the fixed, per-run quantities of a projection are.
#[derive(Clone, Copy, Debug)]
pub struct ProjectionContext {
    pub grid: CellGrid,
    pub particle_mass: f64,
    pub realisation: EulerRealisation,
    pub interpolation: Interpolation,
    pub rng: CounterRng,
}

/// The moments the resampled particles of a cell must have afterwards.
#[derive(Clone, Copy, Debug)]
pub enum Target<'a> {
    /// Those of the same particles before resampling (conservative collisions).
    OwnMoments,
    /// Given fields: u and e per cell (used once, to set up the initial state).
    Fields(&'a CellFields),
}

/// The reusable buffers of the projection.
#[derive(Clone, Debug, Default)]
pub struct Projection {
    bins: Bins,
    fields: CellFields,
    selected: Vec<bool>,
    draw_velocity: Vec<f64>,
    draw_internal: Vec<f64>,
    maps: Vec<Option<MomentMatch>>,
}

/// Component k of one equilibrium draw for a particle with local mean velocity component uₖ
/// and specific thermal energy e: uₖ + √T w with w ~ f* (the product equilibrium of
/// `realisation.rs`; each component has its own pair of streams).
#[inline]
fn draw_component(
    ctx: &ProjectionContext,
    shape: Equilibrium,
    step: u64,
    particle: usize,
    component: usize,
    u: f64,
    e: f64,
) -> f64 {
    let temperature = e / ctx.realisation.thermal_factor();
    let (first, second) = Stream::velocity_pair(component);
    let u1 = ctx.rng.uniform(step, particle as u64, first);
    let u2 = ctx.rng.uniform(step, particle as u64, second);
    u + temperature.sqrt() * shape.sample(u1, u2)
}

/// The equilibrium internal energy ε = K T/2 (`realisation.rs`).
#[inline]
fn equilibrium_internal(ctx: &ProjectionContext, e: f64) -> f64 {
    let temperature = e / ctx.realisation.thermal_factor();
    0.5 * ctx.realisation.internal_dof * temperature
}

impl Projection {
    /// Bins of the last call (for the output).
    pub fn bins(&self) -> &Bins {
        &self.bins
    }

    /// Resamples every particle inside the grid with probability `probability` (1: the
    /// projection phase; 1 − e^{−Δt/ε}: BGK) and returns how many were resampled.
    /// `velocity` holds d = `ctx.realisation.velocity_components` components, component-major;
    /// `internal` is empty when K = 0.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        ctx: &ProjectionContext,
        step: u64,
        probability: f64,
        target: Target<'_>,
        position: &[f64],
        velocity: &mut [f64],
        internal: &mut [f64],
    ) -> usize {
        let n = position.len();
        let d = ctx.realisation.velocity_components;
        let grid = &ctx.grid;
        self.bins.rebuild(grid, position);
        let bins = &self.bins;

        self.selected.resize(n, false);
        self.selected
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, selected)| {
                *selected = bins.cell(i) != OUTSIDE
                    && (probability >= 1.0
                        || ctx.rng.uniform(step, i as u64, Stream::Collision) < probability);
            });
        let selected = &self.selected;

        // Local equilibrium fields.
        let fields: &CellFields = match target {
            Target::Fields(given) => given,
            Target::OwnMoments => {
                match ctx.interpolation {
                    Interpolation::Cells => cell_sums(
                        grid,
                        bins,
                        ctx.particle_mass,
                        velocity,
                        d,
                        internal,
                        &mut self.fields,
                    ),
                    Interpolation::Kernel(kernel) => kernel_fields(
                        grid,
                        bins,
                        kernel,
                        ctx.particle_mass,
                        position,
                        velocity,
                        d,
                        internal,
                        &mut self.fields,
                    ),
                }
                &self.fields
            }
        };

        // Draws from the local equilibrium.
        let shape = ctx.realisation.shape;
        let by_position = matches!(
            (target, ctx.interpolation),
            (Target::OwnMoments, Interpolation::Kernel(_))
        );
        // The x component follows u(xᵢ) with kernel interpolation; the transverse means (zero
        // in a 1D flow unless the initial state has them) are taken per cell.
        let local = |i: usize| -> (usize, f64, f64) {
            let c = bins.cell(i) as usize;
            if by_position {
                let (u, e) = fields.at(grid, position[i]);
                (c, u, e)
            } else {
                (c, fields.velocity[c], fields.thermal[c])
            }
        };
        self.draw_velocity.resize(d * n, 0.0);
        self.draw_internal.resize(n, 0.0);
        self.draw_velocity
            .par_chunks_mut(n)
            .enumerate()
            .for_each(|(k, component)| {
                component.par_iter_mut().enumerate().for_each(|(i, v)| {
                    if !selected[i] {
                        return;
                    }
                    let (c, u_x, e) = local(i);
                    let u = if k == 0 {
                        u_x
                    } else {
                        fields.mean_velocity(c, k)
                    };
                    *v = draw_component(ctx, shape, step, i, k, u, e);
                });
            });
        self.draw_internal
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, e)| {
                if selected[i] {
                    *e = equilibrium_internal(ctx, local(i).2);
                }
            });

        // Per cell: the affine map from the draws to the target moments.
        let (draw_velocity, draw_internal) = (&self.draw_velocity, &self.draw_internal);
        let has_internal = !internal.is_empty();
        let draw_internal_or_none: &[f64] = if has_internal { draw_internal } else { &[] };
        self.maps.resize(grid.cells, None);
        {
            let (velocity, internal) = (&*velocity, &*internal);
            self.maps.par_iter_mut().enumerate().for_each(|(c, map)| {
                let members = bins
                    .members(c)
                    .iter()
                    .map(|&i| i as usize)
                    .filter(|&i| selected[i]);
                let sample =
                    SetMoments::of(members.clone(), draw_velocity, d, draw_internal_or_none);
                let wanted = match target {
                    Target::OwnMoments => SetMoments::of(members, velocity, d, internal),
                    Target::Fields(given) => SetMoments {
                        count: sample.count,
                        mean_velocity: [0, 1, 2].map(|k| given.mean_velocity(c, k)),
                        thermal: sample.count as f64 * given.thermal[c],
                    },
                };
                *map = MomentMatch::new(wanted, sample);
            });
        }

        // Apply the maps.
        let maps = &self.maps;
        let matched = |i: usize| -> Option<&MomentMatch> {
            if selected[i] {
                maps[bins.cell(i) as usize].as_ref()
            } else {
                None
            }
        };
        velocity
            .par_chunks_mut(n)
            .enumerate()
            .for_each(|(k, component)| {
                let draws = &draw_velocity[k * n..(k + 1) * n];
                component.par_iter_mut().enumerate().for_each(|(i, v)| {
                    if let Some(map) = matched(i) {
                        *v = map.velocity(k, draws[i]);
                    }
                });
            });
        if has_internal {
            internal.par_iter_mut().enumerate().for_each(|(i, e)| {
                if let Some(map) = matched(i) {
                    *e = map.internal(internal_energy(draw_internal, i));
                }
            });
        }
        (0..n).filter(|&i| matched(i).is_some()).count()
    }
}
