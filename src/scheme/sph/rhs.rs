//! The right-hand side F(X) of the SPH system in two passes over the neighbour list:
//! particle properties (ρ by summation or from the state, P, c) and then the pair sums of the
//! enabled effects. Each pass writes one entry per particle from a fixed-order loop over its
//! sorted neighbours, so the serial and the rayon-parallel evaluation give the same bits.
//!
//! Cost. Every enabled effect reads one [`Pair`] per listed neighbour (one traversal, the
//! geometry and ∇W_ij formed once for all terms). The pair loops are compiled once per kernel
//! type ([`with_kernel`]), so the kernel polynomial is inlined instead of going through the
//! `KernelKind` match at every call. With particle shifting the rates need the shift δv_j of
//! every neighbour, hence a shift pass first; it stores for each list entry the gradient factor
//! s_ij (∇W_ij = s_ij x_ij, equal h) so that the rates pass reads ∇W_ij back instead of
//! evaluating the kernel a second time (one kernel evaluation per entry and right-hand side).
//! Cached and recomputed gradients are the same bits, so are the results.
//!
//! Where every pair term is symmetric or antisymmetric in (i, j) (equal h, no energy
//! equation, no transport-velocity shifting), `symmetric.rs` replaces the rates pass by one
//! that forms each pair once and gives it to both rows; it agrees with this one to round-off.
//!
//! With one smoothing length for every pair (a fixed h, no wall velocities, the mass form of
//! eq. 2.7: [`View::uniform_h`]) both passes take each row in chunks of [`CHUNK`] entries and
//! three loops per chunk: the geometry of every entry, keeping the pairs within the support
//! (on the Taylor–Green vortex at 100², 26 of the 44 entries per row; the rest is the Verlet
//! skin); the kernel of the kept pairs; the effects. Consecutive pairs of the first two loops
//! are independent, so the processor overlaps their square roots and divisions instead of
//! running each pair's chain of them before its effects (with the branch-free quintic spline,
//! `kernel/quintic_spline.rs`). The operations and their order are those of the one-loop
//! form, so the bits are too. Measured with `benches/sph_taylor_green.rs` (CPU time per step
//! on one thread, neighbour-list builds included, on a loaded 2-core machine): Taylor–Green
//! 100² leapfrog without shifting 24.8 → 11.3 ms, RK4 with shifting 85 → 67 ms; 3D box 32³
//! leapfrog 298 → 152 ms (with the one-pass list build of `neighbors`).
//!
//! Per pair, the divisions are one reciprocal 1/(r² + ε h²) shared by the viscous and the
//! diffusive term ([`Pair::inverse_regularised_r2`]) and the 1/r of the gradient factor; 1/ρ
//! is formed once per particle ([`Properties::inverse_rho`]) and the kernels scale r by a 1/h
//! that the compiler hoists out of the loop. The kept pairs of a chunk are compacted without
//! a jump ([`PairChunk`]), and each task reuses one chunk for all its rows. Measured on an
//! idle box with the bench (one thread, CPU per step): leapfrog without shifting 10.75 →
//! 9.49 ms (gather pass), modified_euler_reuse with shifting 18.0 → 15.5 ms, RK4 with
//! shifting 67 → 58 ms.

use rayon::prelude::*;

use super::artificial_viscosity::ArtificialViscosity;
use super::config::ContinuityForm;
use super::config::{DensityMethod, SmoothingLength, SphConfig};
use super::density::{
    continuity_rate, continuity_rate_volume, grad_h_factor, kernel_h_derivative, summation_density,
};
use super::density_diffusion::diffusion_rate;
use super::gravity::add_gravity;
use super::momentum::{add_pressure_force, pressure_over_rho_squared};
use super::pair::{gradient_scale, symmetrised_gradient, within_support, Pair};
use super::shifting::{shift_velocity, shift_weight, MinusVelocityGradient};
use super::viscosity::{add_viscous_force, morris_factor};
use crate::kernel::{
    CubicSpline, Gaussian, Kernel, KernelKind, QuinticSpline, WendlandC2, WendlandC4,
};
use crate::neighbors::{Domain, NeighborList};

/// Binds `$kernel` to the concrete kernel type of the `KernelKind` `$kind` and evaluates
/// `$body` with it, so that each pair loop is compiled once per kernel with the kernel's
/// polynomial inlined (through `KernelKind` every kernel call of every pair is a `match`). The
/// arithmetic is the same, so are the bits.
macro_rules! with_kernel {
    ($kind:expr, |$kernel:ident| $body:expr) => {
        match $kind {
            KernelKind::Gaussian => {
                let $kernel = &Gaussian;
                $body
            }
            KernelKind::CubicSpline => {
                let $kernel = &CubicSpline;
                $body
            }
            KernelKind::QuinticSpline => {
                let $kernel = &QuinticSpline;
                $body
            }
            KernelKind::WendlandC2 => {
                let $kernel = &WendlandC2;
                $body
            }
            KernelKind::WendlandC4 => {
                let $kernel = &WendlandC4;
                $body
            }
        }
    };
}

/// Particles from which the passes run in parallel (below, the rayon overhead dominates).
pub const PARALLEL_MIN_PARTICLES: usize = 4096;

/// Particles per sequential rayon task of a parallel pass: enough pair work (some 10⁴ pairs in
/// 2D) to amortise the scheduling, few enough to balance two threads on 4096 particles.
const PARTICLES_PER_TASK: usize = 256;

/// Where each field lives in the flat state: positions (n·D, particle-major), velocities
/// (n·D), then densities (n, continuity only), then specific internal energies (n, ideal gas
/// only).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub particles: usize,
    pub dimension: usize,
    pub continuity: bool,
    pub energy: bool,
}

impl Layout {
    pub fn velocities(&self) -> usize {
        self.particles * self.dimension
    }
    pub fn densities(&self) -> Option<usize> {
        self.continuity.then(|| 2 * self.particles * self.dimension)
    }
    pub fn energies(&self) -> Option<usize> {
        self.energy.then(|| {
            2 * self.particles * self.dimension + self.continuity as usize * self.particles
        })
    }
    pub fn len(&self) -> usize {
        self.particles * (2 * self.dimension + self.continuity as usize + self.energy as usize)
    }
    pub fn is_empty(&self) -> bool {
        self.particles == 0
    }
    /// Unknowns per particle.
    pub fn per_particle(&self) -> usize {
        2 * self.dimension + self.continuity as usize + self.energy as usize
    }
    /// The state indices of particle i, field by field.
    pub fn indices_of(&self, i: usize, out: &mut Vec<usize>) {
        out.clear();
        let d = self.dimension;
        out.extend((0..d).map(|k| i * d + k));
        out.extend((0..d).map(|k| self.velocities() + i * d + k));
        out.extend(self.densities().map(|o| o + i));
        out.extend(self.energies().map(|o| o + i));
    }
}

/// ρ, P, c, P/ρ² and 1/ρ of one particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Properties {
    pub rho: f64,
    pub pressure: f64,
    pub sound_speed: f64,
    pub pressure_over_rho2: f64,
    /// 1/ρ, formed once per particle so that the pair terms multiply by V_j = m/ρ_j and by
    /// the 1/ρ_i + 1/ρ_j of Morris viscosity instead of dividing at every pair.
    pub inverse_rho: f64,
}

impl Properties {
    /// The properties of a particle of density ρ, pressure P and sound speed c.
    #[inline]
    pub fn new(rho: f64, pressure: f64, sound_speed: f64) -> Self {
        Self {
            rho,
            pressure,
            sound_speed,
            pressure_over_rho2: pressure_over_rho_squared(pressure, rho),
            inverse_rho: 1.0 / rho,
        }
    }
}

/// dv/dt, dρ/dt, du/dt of one particle, and its shifting velocity δv (zero without
/// particle shifting, `shifting.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates<const D: usize> {
    pub acceleration: [f64; D],
    pub density: f64,
    pub energy: f64,
    pub shift: [f64; D],
}

impl<const D: usize> Default for Rates<D> {
    fn default() -> Self {
        Self {
            acceleration: [0.0; D],
            density: 0.0,
            energy: 0.0,
            shift: [0.0; D],
        }
    }
}

/// Everything a pass reads.
pub struct View<'a, const D: usize> {
    pub config: &'a SphConfig<D>,
    pub domain: &'a Domain<D>,
    pub neighbors: &'a NeighborList<D>,
    pub layout: Layout,
    pub mass: f64,
    pub moving: usize,
    pub h: &'a [f64],
    /// Prescribed densities (used for frozen particles under summation).
    pub prescribed_density: &'a [f64],
    /// Shifting velocities δv of every particle (filled by [`fill_shifts`] before the rates;
    /// read only with particle shifting).
    pub shifts: &'a [[f64; D]],
    /// The velocity the viscous terms see at each frozen particle `moving..` (empty: the
    /// state's own; `walls.rs`).
    pub wall_velocities: &'a [[f64; D]],
}

impl<const D: usize> View<'_, D> {
    pub(super) fn positions<'x>(&self, x: &'x [f64]) -> &'x [[f64; D]] {
        x[..self.layout.velocities()].as_chunks::<D>().0
    }
    pub(super) fn velocities<'x>(&self, x: &'x [f64]) -> &'x [[f64; D]] {
        let v = self.layout.velocities();
        x[v..2 * v].as_chunks::<D>().0
    }

    /// ρ_i (summation, continuity state, or prescribed for frozen particles under summation),
    /// floored as [`SphConfig::positivity_floor`] says, and P, c from the equation of state.
    pub fn properties(&self, x: &[f64], i: usize) -> Properties {
        let raw = match self.config.density {
            DensityMethod::Summation if i < self.moving => summation_density(
                &self.config.kernel,
                self.domain,
                self.neighbors,
                self.positions(x),
                self.mass,
                self.h[i],
                i,
            ),
            DensityMethod::Summation => self.prescribed_density[i],
            DensityMethod::Continuity => x[self.layout.densities().unwrap() + i],
        };
        // max() maps a NaN to the floor (see the field's documentation).
        let rho = raw.max(self.config.positivity_floor);
        let u = self.layout.energies().map_or(0.0, |o| x[o + i].max(0.0));
        let pressure = self.config.eos.pressure(rho, u) + self.config.background_pressure;
        Properties::new(rho, pressure, self.config.eos.sound_speed(rho, u))
    }

    /// The pair (i, j) at state x, or `None` beyond the kernel support.
    #[inline]
    pub fn pair(&self, x: &[f64], i: usize, j: usize) -> Option<Pair<D>> {
        self.pair_of(
            &self.config.kernel,
            self.positions(x),
            self.velocities(x),
            i,
            j,
        )
    }

    /// [`pair`](Self::pair) from the position and velocity views of the state, for a concrete
    /// kernel type (see [`with_kernel`]).
    #[inline(always)]
    fn pair_of<K: Kernel>(
        &self,
        kernel: &K,
        positions: &[[f64; D]],
        velocities: &[[f64; D]],
        i: usize,
        j: usize,
    ) -> Option<Pair<D>> {
        let dx = self.domain.displacement(&positions[i], &positions[j]);
        let dv = std::array::from_fn(|k| velocities[i][k] - velocities[j][k]);
        Pair::new(kernel, dx, dv, self.h[i], self.h[j])
    }

    /// [`rates_from`](Self::rates_from) with the kernel gradients of row i read from `scales` (filled
    /// for this state by [`shift_and_scales`](Self::shift_and_scales)); an entry without a
    /// cached factor (NaN) is evaluated in full.
    fn rates_cached<K: Kernel>(
        &self,
        kernel: &K,
        x: &[f64],
        props: &[Properties],
        scales: &[f64],
        i: usize,
    ) -> Rates<D> {
        let (positions, velocities) = (self.positions(x), self.velocities(x));
        let h_i = self.h[i];
        self.rates_from(kernel, props, velocities, i, |entry, j| {
            let scale = scales[entry];
            if scale.is_nan() {
                return self.pair_of(kernel, positions, velocities, i, j);
            }
            let dx = self.domain.displacement(&positions[i], &positions[j]);
            let dv = std::array::from_fn(|k| velocities[i][k] - velocities[j][k]);
            let r2 = crate::euler::dot(&dx, &dx);
            // The r = 0 guard of `symmetrised_gradient`.
            let grad = if r2 > 0.0 {
                dx.map(|c| c * scale)
            } else {
                [0.0; D]
            };
            Some(Pair::from_gradient(dx, r2, dv, grad, h_i, self.h[j]))
        })
    }

    /// The sums of every enabled effect for moving particle i (seed eqs. 2.5, 2.7, 2.8, 2.12,
    /// Morris viscosity, gravity; disabled effects are `None` and never evaluated) over the
    /// pairs `pair_at(entry, j)` of row i (entry: the position in the row; `None` beyond the
    /// support), in row order. The one pair loop every effect shares: each pair's geometry and
    /// gradient is formed once.
    #[inline(always)]
    fn rates_from<K: Kernel>(
        &self,
        kernel: &K,
        props: &[Properties],
        velocities: &[[f64; D]],
        i: usize,
        mut pair_at: impl FnMut(usize, usize) -> Option<Pair<D>>,
    ) -> Rates<D> {
        let mut terms = RowTerms::new(self, kernel, props, i);
        for (entry, &j) in self.neighbors.neighbors_of(i).iter().enumerate() {
            let j = j as usize;
            let Some(pair) = pair_at(entry, j) else {
                continue;
            };
            let wall_pair = self.viscous_wall_pair(&pair, &velocities[i], j);
            let viscous = wall_pair.as_ref().unwrap_or(&pair);
            terms.add(self, kernel, props, j, &pair, viscous);
        }
        terms.finish(self)
    }

    /// Whether every pair of the configuration has h_i = h_j and sees the neighbour's own
    /// velocity, so that [`rates_uniform_h`](Self::rates_uniform_h) applies: a fixed h, no
    /// wall velocities (`walls.rs`), and the mass form of eq. 2.7 (whose rate is then
    /// m v_ij·∇W_ij with the pair's gradient).
    pub(super) fn uniform_h(&self) -> bool {
        matches!(self.config.smoothing_length, SmoothingLength::Fixed(_))
            && self.wall_velocities.is_empty()
            && (!self.layout.continuity || self.config.continuity_form == ContinuityForm::Mass)
    }

    /// [`rates_from`](Self::rates_from) for a [`uniform_h`](Self::uniform_h) configuration, in
    /// three loops per [`CHUNK`] of the row instead of one: the geometry of every entry,
    /// keeping the pairs within the support (the list's skin entries stop there); the kernel
    /// gradients of the kept pairs (from `scales`, the row's factors of
    /// [`shift_and_scales`](Self::shift_and_scales), when given); then the effects. The first
    /// two loops have no dependence between consecutive pairs, so the processor overlaps the
    /// square roots and divisions of several pairs instead of waiting for each pair's chain
    /// of them before its effects. The same operations in the same order as `rates_from`
    /// (the gradient guard at r = 0 included), so the same bits.
    #[allow(clippy::too_many_arguments)]
    fn rates_uniform_h<K: Kernel>(
        &self,
        kernel: &K,
        x: &[f64],
        props: &[Properties],
        scales: Option<&[f64]>,
        i: usize,
        chunk: &mut PairChunk<D>,
    ) -> Rates<D> {
        let (positions, velocities) = (self.positions(x), self.velocities(x));
        let h = self.h[i];
        let mut terms = RowTerms::new(self, kernel, props, i);
        let row = self.neighbors.neighbors_of(i);
        let mut next = 0;
        while next < row.len() {
            next = chunk.gather(self.domain, positions, row, next, i, kernel, h, scales);
            match scales {
                Some(_) => chunk.gradients_from_scales(),
                None => chunk.gradients(kernel, h),
            }
            let v_i = &velocities[i];
            for k in 0..chunk.len {
                let j = chunk.neighbor[k] as usize;
                let v_j = &velocities[j];
                let dv = std::array::from_fn(|a| v_i[a] - v_j[a]);
                let pair = Pair::from_gradient(chunk.dx[k], chunk.r2[k], dv, chunk.grad[k], h, h);
                terms.add(self, kernel, props, j, &pair, &pair);
            }
        }
        terms.finish(self)
    }

    /// The shifting velocity δv_i of moving particle i (`shifting.rs`), and for each entry of
    /// its row the gradient factor s_ij with ∇W_ij = s_ij (x_i − x_j) (`pair::gradient_scale`)
    /// into `scales` (the row's slice), for [`rates_cached`](Self::rates_cached) to reuse: NaN
    /// for a pair beyond the support or with h_i ≠ h_j (whose symmetrised gradient is not one
    /// factor; the rates pass evaluates it in full).
    fn shift_and_scales<K: Kernel>(
        &self,
        kernel: &K,
        x: &[f64],
        props: &[Properties],
        i: usize,
        scales: &mut [f64],
    ) -> [f64; D] {
        let velocity_scale = self.config.particle_shifting.unwrap_or(0.0);
        let m = self.mass;
        let h_i = self.h[i];
        // W(Δp_i, h_i) of the δ⁺-SPH repulsion term, with Δp_i = (m/ρ_i)^{1/d}.
        let spacing = (m / props[i].rho).powf(1.0 / D as f64);
        let inverse_w_spacing = 1.0 / kernel.value::<D>(spacing, h_i);
        let positions = self.positions(x);
        let mut sum = [0.0; D];
        for (&j, scale) in self.neighbors.neighbors_of(i).iter().zip(scales) {
            let j = j as usize;
            let h_j = self.h[j];
            let dx = self.domain.displacement(&positions[i], &positions[j]);
            let r2 = crate::euler::dot(&dx, &dx);
            *scale = f64::NAN;
            if !within_support(kernel, r2, h_i, h_j) {
                continue;
            }
            let r = r2.sqrt();
            let grad = symmetrised_gradient::<D, K>(kernel, &dx, r, h_i, h_j);
            if h_i == h_j && r > 0.0 {
                *scale = gradient_scale::<D, K>(kernel, r, h_i);
            }
            let w_ratio = kernel.value::<D>(r, h_i) * inverse_w_spacing;
            let weight = shift_weight(m * props[j].inverse_rho, w_ratio);
            for (s, g) in sum.iter_mut().zip(&grad) {
                *s += weight * g;
            }
        }
        shift_velocity(velocity_scale, h_i, &sum)
    }

    /// [`shift_and_scales`](Self::shift_and_scales) for a [`uniform_h`](Self::uniform_h)
    /// configuration, in the three loops per chunk of
    /// [`rates_uniform_h`](Self::rates_uniform_h) (same operations, same order, same bits).
    fn shift_and_scales_uniform_h<K: Kernel>(
        &self,
        kernel: &K,
        x: &[f64],
        props: &[Properties],
        i: usize,
        scales: &mut [f64],
        chunk: &mut PairChunk<D>,
    ) -> [f64; D] {
        let velocity_scale = self.config.particle_shifting.unwrap_or(0.0);
        let m = self.mass;
        let h = self.h[i];
        let spacing = (m / props[i].rho).powf(1.0 / D as f64);
        let inverse_w_spacing = 1.0 / kernel.value::<D>(spacing, h);
        let positions = self.positions(x);
        let row = self.neighbors.neighbors_of(i);
        scales.fill(f64::NAN);
        let mut sum = [0.0; D];
        let mut w = [0.0; CHUNK];
        let mut next = 0;
        while next < row.len() {
            next = chunk.gather(self.domain, positions, row, next, i, kernel, h, None);
            chunk.gradients(kernel, h);
            for (k, w_k) in w.iter_mut().enumerate().take(chunk.len) {
                if chunk.r[k] > 0.0 {
                    scales[chunk.entry[k] as usize] = chunk.scale[k];
                }
                *w_k = kernel.value::<D>(chunk.r[k], h);
            }
            let kept = chunk
                .neighbor
                .iter()
                .zip(&w)
                .zip(&chunk.grad)
                .take(chunk.len);
            for ((&j, &w_j), grad) in kept {
                let weight =
                    shift_weight(m * props[j as usize].inverse_rho, w_j * inverse_w_spacing);
                for (s, g) in sum.iter_mut().zip(grad) {
                    *s += weight * g;
                }
            }
        }
        shift_velocity(velocity_scale, h, &sum)
    }
}

/// The sums of one row of the rates pass: the per-row constants of the enabled effects and
/// the accumulators, fed one pair at a time by [`add`](Self::add) in row order.
struct RowTerms<'a, const D: usize> {
    artificial_viscosity: Option<&'a ArtificialViscosity>,
    nu: Option<f64>,
    continuity: bool,
    energy: bool,
    /// Ω_i of `density::grad_h_factor` (variable h, mass form only).
    grad_h: bool,
    shifting: bool,
    density_diffusion: Option<f64>,
    mass: f64,
    h_i: f64,
    p_i: Properties,
    delta_v_i: [f64; D],
    /// Σ_j m ∂W/∂h of Ω_i, self term first.
    h_derivative_sum: f64,
    /// Σ_j m v_ij·∇_i W(h_i) of the Ω_i-corrected rate (the uncorrected one adds to
    /// out.density directly, in the order it always had).
    continuity_sum: f64,
    minus_velocity_gradient: MinusVelocityGradient<D>,
    out: Rates<D>,
}

impl<'a, const D: usize> RowTerms<'a, D> {
    #[inline(always)]
    fn new<K: Kernel>(view: &View<'a, D>, kernel: &K, props: &[Properties], i: usize) -> Self {
        let config = view.config;
        let continuity = view.layout.continuity;
        let h_i = view.h[i];
        let grad_h = continuity
            && config.continuity_form == ContinuityForm::Mass
            && matches!(config.smoothing_length, SmoothingLength::Variable { .. });
        let shifting = config.transport_shifting().is_some();
        Self {
            artificial_viscosity: config.artificial_viscosity.as_ref(),
            nu: config.viscosity,
            continuity,
            energy: view.layout.energy,
            grad_h,
            shifting,
            density_diffusion: config.density_diffusion,
            mass: view.mass,
            h_i,
            p_i: props[i],
            delta_v_i: if shifting { view.shifts[i] } else { [0.0; D] },
            h_derivative_sum: if grad_h {
                view.mass * kernel_h_derivative::<D, K>(kernel, 0.0, h_i)
            } else {
                0.0
            },
            continuity_sum: 0.0,
            minus_velocity_gradient: MinusVelocityGradient::default(),
            out: Rates::default(),
        }
    }

    /// Adds the terms of the pair (i, j); `viscous`: the pair as the viscous terms see it
    /// (`walls.rs`; the pair itself for a fluid neighbour).
    #[inline(always)]
    fn add<K: Kernel>(
        &mut self,
        view: &View<'_, D>,
        kernel: &K,
        props: &[Properties],
        j: usize,
        pair: &Pair<D>,
        viscous: &Pair<D>,
    ) {
        let m = self.mass;
        let p_i = &self.p_i;
        let p_j = &props[j];
        let out = &mut self.out;
        // Shared by the diffusion and the viscous term (`viscous` has the pair's geometry).
        let inverse_r2 = if self.nu.is_some() || self.density_diffusion.is_some() {
            pair.inverse_regularised_r2()
        } else {
            0.0
        };
        if self.shifting {
            self.minus_velocity_gradient.add(pair, m * p_j.inverse_rho);
        }
        let pi = match self.artificial_viscosity {
            Some(av) => av.pi(
                viscous,
                0.5 * (p_i.sound_speed + p_j.sound_speed),
                0.5 * (p_i.rho + p_j.rho),
            ),
            None => 0.0,
        };
        let factor = p_i.pressure_over_rho2 + p_j.pressure_over_rho2 + pi;
        add_pressure_force(&mut out.acceleration, m, factor, pair);
        if self.energy {
            out.energy += view
                .config
                .energy_form
                .rate(m, p_i.pressure_over_rho2, factor, pi, pair);
        }
        if self.continuity {
            let rate = match view.config.continuity_form {
                ContinuityForm::Mass => continuity_rate(kernel, m, pair, self.h_i, view.h[j]),
                ContinuityForm::Volume => continuity_rate_volume(m, p_i.rho, p_j.rho, pair),
            };
            if self.grad_h {
                self.continuity_sum += rate;
                self.h_derivative_sum +=
                    m * kernel_h_derivative::<D, K>(kernel, pair.r2.sqrt(), self.h_i);
            } else {
                out.density += rate;
            }
            if self.shifting {
                let delta_v_j = &view.shifts[j];
                for ((dv_i, dv_j), g) in self.delta_v_i.iter().zip(delta_v_j).zip(&pair.grad) {
                    out.density += m * (dv_i - dv_j) * g;
                }
            }
            if let Some(delta) = self.density_diffusion {
                let c = 0.5 * (p_i.sound_speed + p_j.sound_speed);
                let volume_j = m * p_j.inverse_rho;
                out.density +=
                    diffusion_rate(delta, p_i.rho, p_j.rho, volume_j, c, pair, inverse_r2);
            }
        }
        if let Some(nu) = self.nu {
            let k = morris_factor(nu, p_i.inverse_rho, p_j.inverse_rho, viscous, inverse_r2);
            let heating = add_viscous_force(&mut out.acceleration, m, k, viscous);
            if self.energy {
                out.energy += heating;
            }
        }
    }

    /// The rates of the row: Ω_i, gravity and the shifting terms applied.
    #[inline(always)]
    fn finish(mut self, view: &View<'_, D>) -> Rates<D> {
        if self.grad_h {
            self.out.density += self.continuity_sum
                / grad_h_factor::<D>(self.h_i, self.p_i.rho, self.h_derivative_sum);
        }
        if let Some(g) = &view.config.gravity {
            add_gravity(&mut self.out.acceleration, g);
        }
        if self.shifting {
            self.minus_velocity_gradient
                .add_advection(&self.delta_v_i, &mut self.out.acceleration);
            self.out.shift = self.delta_v_i;
        }
        self.out
    }
}

/// Neighbour-list entries a row is processed in by the uniform-h loops (stack buffers of the
/// kept pairs; a longer row takes several chunks, in row order).
const CHUNK: usize = 32;

/// The pairs within the support among consecutive entries of one row: neighbour index,
/// x_i − x_j, r², and ∇W_ij (or, before [`gradients`](Self::gradients), the cached factor).
/// One per task of a pass, reused from row to row (only its first `len` entries are read, so
/// nothing is cleared between rows: zeroing its 2 KiB per row was 7 % of a right-hand side).
pub struct PairChunk<const D: usize> {
    pub(super) len: usize,
    pub(super) neighbor: [u32; CHUNK],
    /// Position of each kept pair in the row (for the per-entry factor cache).
    pub(super) entry: [u32; CHUNK],
    pub(super) dx: [[f64; D]; CHUNK],
    pub(super) r2: [f64; CHUNK],
    /// r = √r² (set by [`gradients`](Self::gradients)).
    r: [f64; CHUNK],
    /// The factor s of ∇W_ij = s (x_i − x_j).
    scale: [f64; CHUNK],
    pub(super) grad: [[f64; D]; CHUNK],
}

impl<const D: usize> Default for PairChunk<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> PairChunk<D> {
    #[inline(always)]
    fn new() -> Self {
        Self {
            len: 0,
            neighbor: [0; CHUNK],
            entry: [0; CHUNK],
            dx: [[0.0; D]; CHUNK],
            r2: [0.0; CHUNK],
            r: [0.0; CHUNK],
            scale: [0.0; CHUNK],
            grad: [[0.0; D]; CHUNK],
        }
    }

    /// Keeps the entries `first..` of `row` (particle i's) within the support
    /// ([`within_support`] with h_i = h_j = h) until CHUNK are kept or the row ends, with the
    /// cached factor of each when `scales` is given; returns the next entry to read.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn gather<K: Kernel>(
        &mut self,
        domain: &Domain<D>,
        positions: &[[f64; D]],
        row: &[u32],
        first: usize,
        i: usize,
        kernel: &K,
        h: f64,
        scales: Option<&[f64]>,
    ) -> usize {
        let x_i = &positions[i];
        let mut len = 0;
        let mut entry = first;
        for &j in &row[first..] {
            if len == CHUNK {
                break;
            }
            let dx = domain.displacement(x_i, &positions[j as usize]);
            let r2 = crate::euler::dot(&dx, &dx);
            // Written at `len` whether kept or not, and kept by advancing `len`: no jump on
            // a condition that 26 of 44 entries meet in no learnable order (a skin entry is
            // overwritten by the next one).
            self.neighbor[len] = j;
            self.entry[len] = entry as u32;
            self.dx[len] = dx;
            self.r2[len] = r2;
            if let Some(scales) = scales {
                self.scale[len] = scales[entry];
            }
            len += within_support(kernel, r2, h, h) as usize;
            entry += 1;
        }
        self.len = len;
        entry
    }

    /// ∇W_ij = s_ij (x_i − x_j) of the kept pairs with s = (∂W/∂r)/r, zero at r = 0
    /// ([`symmetrised_gradient`] with equal h).
    ///
    /// Compiled apart from the pair loops that call it: inlined into the loop of
    /// `symmetric::upper_terms_of`, LLVM turned a kernel select into a jump and stopped
    /// vectorising the kernel (callgrind: 1.4× the instructions of this loop and 4 branch
    /// misses per 100 pairs on the lattice), which this keeps from depending on the caller.
    #[inline(never)]
    pub(super) fn gradients<K: Kernel>(&mut self, kernel: &K, h: f64) {
        for k in 0..self.len {
            let r = self.r2[k].sqrt();
            let scale = gradient_scale::<D, K>(kernel, r, h);
            self.r[k] = r;
            self.scale[k] = scale;
            let dx = self.dx[k];
            self.grad[k] = if r > 0.0 {
                dx.map(|c| c * scale)
            } else {
                [0.0; D]
            };
        }
    }

    /// ∇W_ij from the cached factors (a NaN factor within the support marks r = 0, whose
    /// gradient is zero: `shift_and_scales`).
    #[inline(always)]
    fn gradients_from_scales(&mut self) {
        for k in 0..self.len {
            let scale = self.scale[k];
            let dx = self.dx[k];
            self.grad[k] = if self.r2[k] > 0.0 {
                dx.map(|c| c * scale)
            } else {
                [0.0; D]
            };
        }
    }
}

/// `out[i] = value_of(i)` for every i: in parallel chunks of [`PARTICLES_PER_TASK`] from
/// [`PARALLEL_MIN_PARTICLES`] on, serially below (where rayon's overhead would dominate). Each
/// entry is written by one task from its own sum, so the result does not depend on the thread
/// count.
fn fill_each<T: Send>(out: &mut [T], value_of: impl Fn(usize) -> T + Sync) {
    if out.len() >= PARALLEL_MIN_PARTICLES {
        out.par_iter_mut()
            .with_min_len(PARTICLES_PER_TASK)
            .enumerate()
            .for_each(|(i, v)| *v = value_of(i));
    } else {
        for (i, v) in out.iter_mut().enumerate() {
            *v = value_of(i);
        }
    }
}

/// [`fill_each`] with a scratch value per task (`scratch()` made once per sequential run of
/// particles, passed to every `value_of` of that run), so that per-row buffers are not set up
/// for every particle. The scratch carries no result from one particle to the next, so the
/// result still does not depend on the thread count.
fn fill_each_with<T: Send, S>(
    out: &mut [T],
    scratch: impl Fn() -> S + Sync + Send,
    value_of: impl Fn(&mut S, usize) -> T + Sync,
) {
    if out.len() >= PARALLEL_MIN_PARTICLES {
        out.par_iter_mut()
            .with_min_len(PARTICLES_PER_TASK)
            .enumerate()
            .for_each_init(scratch, |s, (i, v)| *v = value_of(s, i));
    } else {
        let mut s = scratch();
        for (i, v) in out.iter_mut().enumerate() {
            *v = value_of(&mut s, i);
        }
    }
}

/// Pass 1: properties of every particle.
pub fn fill_properties<const D: usize>(view: &View<D>, x: &[f64], props: &mut [Properties]) {
    fill_each(props, |i| view.properties(x, i));
}

/// Pass 1b (particle shifting only): δv of the moving particles into `shifts[..moving]` (the
/// frozen ones keep their zero), and the per-entry gradient factors of their rows into
/// `scales` (one per neighbour-list entry, see [`View::shift_and_scales`]).
pub fn fill_shifts<const D: usize>(
    view: &View<D>,
    x: &[f64],
    props: &[Properties],
    shifts: &mut [[f64; D]],
    scales: &mut [f64],
) {
    let moving = view.moving;
    let offsets = &view.neighbors.offsets()[..=moving];
    let rows = &mut scales[..offsets[moving]];
    let grain = if moving >= PARALLEL_MIN_PARTICLES {
        PARTICLES_PER_TASK
    } else {
        usize::MAX
    };
    let uniform_h = view.uniform_h();
    with_kernel!(view.config.kernel, |kernel| {
        split_rows_of(
            0,
            offsets,
            &mut shifts[..moving],
            rows,
            grain,
            &|i, shift, row, chunk: &mut PairChunk<D>| {
                *shift = if uniform_h {
                    view.shift_and_scales_uniform_h(kernel, x, props, i, row, chunk)
                } else {
                    view.shift_and_scales(kernel, x, props, i, row)
                };
            },
        )
    });
}

/// Calls `visit(i, &mut items[i − first], row_i, scratch)` for the particles
/// `first..first + items.len()` with `rows` the concatenated rows from `offsets[0]` (`offsets`:
/// their row starts and the end), splitting in halves with `rayon::join` down to `grain`
/// particles, so that each task owns disjoint slices; each such run of particles shares one
/// `S::default()` scratch. Every call depends only on its particle, so the result is the same
/// for any number of threads.
fn split_rows_of<T: Send, R: Send, S, F: Fn(usize, &mut T, &mut [R], &mut S) + Sync>(
    first: usize,
    offsets: &[usize],
    items: &mut [T],
    rows: &mut [R],
    grain: usize,
    visit: &F,
) where
    S: Default,
{
    let count = items.len();
    if count <= grain {
        let base = offsets[0];
        let mut scratch = S::default();
        for (k, item) in items.iter_mut().enumerate() {
            visit(
                first + k,
                item,
                &mut rows[offsets[k] - base..offsets[k + 1] - base],
                &mut scratch,
            );
        }
        return;
    }
    let middle = count / 2;
    let (left, right) = items.split_at_mut(middle);
    let (left_rows, right_rows) = rows.split_at_mut(offsets[middle] - offsets[0]);
    rayon::join(
        || split_rows_of(first, &offsets[..=middle], left, left_rows, grain, visit),
        || {
            split_rows_of(
                first + middle,
                &offsets[middle..],
                right,
                right_rows,
                grain,
                visit,
            )
        },
    );
}

/// Pass 2: rates of the moving particles (`rates.len() == view.moving`).
pub fn fill_rates<const D: usize>(
    view: &View<D>,
    x: &[f64],
    props: &[Properties],
    rates: &mut [Rates<D>],
) {
    let uniform_h = view.uniform_h();
    with_kernel!(view.config.kernel, |kernel| {
        let (positions, velocities) = (view.positions(x), view.velocities(x));
        fill_each_with(rates, PairChunk::default, |chunk, i| {
            if uniform_h {
                return view.rates_uniform_h(kernel, x, props, None, i, chunk);
            }
            view.rates_from(kernel, props, velocities, i, |_, j| {
                view.pair_of(kernel, positions, velocities, i, j)
            })
        });
    });
}

/// Pass 2 by [`SymmetricPairs`](super::symmetric::SymmetricPairs), each pair evaluated once
/// (for a configuration it [`applies`](super::symmetric::SymmetricPairs::applies) to).
pub fn fill_rates_symmetric<const D: usize>(
    view: &View<D>,
    x: &[f64],
    props: &[Properties],
    symmetric: &mut super::symmetric::SymmetricPairs<D>,
    rates: &mut [Rates<D>],
) {
    with_kernel!(view.config.kernel, |kernel| {
        symmetric.fill_rates(kernel, view, x, props, rates)
    });
}

/// Pass 2 with the gradient factors `scales` of [`fill_shifts`] at the same state.
pub fn fill_rates_cached<const D: usize>(
    view: &View<D>,
    x: &[f64],
    props: &[Properties],
    scales: &[f64],
    rates: &mut [Rates<D>],
) {
    let uniform_h = view.uniform_h();
    with_kernel!(view.config.kernel, |kernel| {
        let offsets = view.neighbors.offsets();
        fill_each_with(rates, PairChunk::default, |chunk, i| {
            let row_scales = &scales[offsets[i]..offsets[i + 1]];
            if uniform_h {
                return view.rates_uniform_h(kernel, x, props, Some(row_scales), i, chunk);
            }
            view.rates_cached(kernel, x, props, row_scales, i)
        });
    });
}

/// The corrections of post-step shifting (`shifting.rs`) at state x, from the shifts and
/// per-entry gradient factors `scales` of [`fill_shifts`] at the same state: for each moving
/// particle, `acceleration` = (δv_i·∇)v_i with ∇v_i ≈ Σ_j V_j (v_j − v_i) ⊗ ∇W_ij, `density`
/// = Σ_j m (δv_i − δv_j)·∇W_ij (density by continuity; zero otherwise) and `shift` = δv_i,
/// all per unit time of the shift. A fixed-order sum per particle, as the other passes.
pub fn fill_shift_corrections<const D: usize>(
    view: &View<D>,
    x: &[f64],
    props: &[Properties],
    scales: &[f64],
    corrections: &mut [Rates<D>],
) {
    let continuity = view.layout.continuity;
    let m = view.mass;
    with_kernel!(view.config.kernel, |kernel| {
        let (positions, velocities) = (view.positions(x), view.velocities(x));
        let offsets = view.neighbors.offsets();
        fill_each(corrections, |i| {
            let delta_v_i = view.shifts[i];
            let mut minus_velocity_gradient = MinusVelocityGradient::<D>::default();
            let mut density = 0.0;
            let row = view.neighbors.neighbors_of(i);
            for (&j, &scale) in row.iter().zip(&scales[offsets[i]..offsets[i + 1]]) {
                let j = j as usize;
                let pair = if scale.is_nan() {
                    // Beyond the support, r = 0, or h_i ≠ h_j: evaluated in full.
                    match view.pair_of(kernel, positions, velocities, i, j) {
                        Some(pair) => pair,
                        None => continue,
                    }
                } else {
                    let dx = view.domain.displacement(&positions[i], &positions[j]);
                    let dv = std::array::from_fn(|k| velocities[i][k] - velocities[j][k]);
                    let r2 = crate::euler::dot(&dx, &dx);
                    let grad = dx.map(|c| c * scale);
                    Pair::from_gradient(dx, r2, dv, grad, view.h[i], view.h[j])
                };
                minus_velocity_gradient.add(&pair, m * props[j].inverse_rho);
                if continuity {
                    let delta_v_j = &view.shifts[j];
                    for k in 0..D {
                        density += m * (delta_v_i[k] - delta_v_j[k]) * pair.grad[k];
                    }
                }
            }
            let mut out = Rates::<D> {
                density,
                shift: delta_v_i,
                ..Rates::default()
            };
            minus_velocity_gradient.add_advection(&delta_v_i, &mut out.acceleration);
            out
        });
    });
}

/// Writes dX/dt: positions drift with the velocities (seed eq. 2.4; plus the shifting
/// velocity when `shifting`), then the rates; frozen particles get zero derivatives.
pub fn write_derivative<const D: usize>(
    layout: Layout,
    moving: usize,
    shifting: bool,
    x: &[f64],
    rates: &[Rates<D>],
    dxdt: &mut [f64],
) {
    let v = layout.velocities();
    dxdt[..moving * D].copy_from_slice(&x[v..v + moving * D]);
    if shifting {
        for (i, r) in rates.iter().enumerate() {
            for (d, s) in dxdt[i * D..(i + 1) * D].iter_mut().zip(&r.shift) {
                *d += s;
            }
        }
    }
    dxdt[moving * D..v].fill(0.0);
    for (i, r) in rates.iter().enumerate() {
        dxdt[v + i * D..v + (i + 1) * D].copy_from_slice(&r.acceleration);
    }
    dxdt[v + moving * D..2 * v].fill(0.0);
    let n = layout.particles;
    if let Some(o) = layout.densities() {
        for (i, r) in rates.iter().enumerate() {
            dxdt[o + i] = r.density;
        }
        dxdt[o + moving..o + n].fill(0.0);
    }
    if let Some(o) = layout.energies() {
        for (i, r) in rates.iter().enumerate() {
            dxdt[o + i] = r.energy;
        }
        dxdt[o + moving..o + n].fill(0.0);
    }
}
