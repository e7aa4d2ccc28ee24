//! The analytic Jacobian J = ∂F/∂X of weakly compressible SPH, for the implicit integrators
//! ([`SemiDiscreteSystem::jacobian_values`](pmol_integrators::SemiDiscreteSystem::jacobian_values)).
//!
//! Without it the integrators assemble J by finite differences over a column colouring of the
//! neighbour-graph pattern (`sparsity.rs`): one evaluation of F per colour, some 400 at 25² with
//! the quintic spline (radius 3h + skin), which made every BDF run cost 2 500–3 300 F
//! evaluations at every Mach number (scenes/README.md, "SPH low-Mach Taylor–Green"). Here J
//! costs about two passes over the neighbour pairs.
//!
//! # Coverage (used automatically when it holds)
//! Density by continuity in the mass form (seed eq. 2.7) with a fixed h, a barotropic equation
//! of state (Tait or linear weakly compressible, isentropic gas: no energy equation), no
//! artificial viscosity, every particle moving (periodic or open boxes without buffer or wall
//! particles); optionally Morris viscosity, δ-SPH density diffusion, gravity, particle shifting
//! and the box-volume constraint. Any other configuration returns `false` and the coloured
//! assembly is used (`scheme.jacobian = "auto"`, the default). `scheme.jacobian =
//! "finite_difference"` asks for the coloured assembly on the full pattern where the analytic
//! Jacobian would apply, and `"analytic"` refuses a configuration it does not cover, by name
//! ([`JacobianSource`](super::JacobianSource)). Neither is better everywhere: on the 16²
//! Taylor–Green box at Ma = 0.003 (rtol 1e-4) BDF takes 33 steps with finite differences and
//! 239 with the analytic Jacobian, ESDIRK34 92 and 141 (Newton failures; `tests/sph_low_mach.rs`,
//! scenes/README.md), while an analytic Jacobian costs about two passes over the pairs instead
//! of ~400 evaluations of F and its truncated pattern a several times cheaper LU.
//!
//! # Terms
//! With ∇W_ij = F(r) x_ij (F = W′/r, equal h) its derivative is
//! H_ij = ∂∇W_ij/∂x_i = F I + (F′/r) x_ij x_ijᵀ, and ρ̃ = s ρ is the density the pair terms see
//! (s the volume ratio, 1 without the constraint). Exact, each pair (i, j) depending on x only
//! through x_ij (so ∂/∂x_j = −∂/∂x_i) and on v through v_ij:
//!
//! ```text
//!     momentum (2.5)   −m (A_i + A_j) ∇W_ij,  A = P/ρ̃²:  ∂/∂x_i = −m (A_i + A_j) H_ij,
//!                      ∂/∂ρ_k = −m s (c_k²/ρ̃_k² − 2 P_k/ρ̃_k³) ∇W_ij  (k = i, j; c² = ∂P/∂ρ)
//!     Morris viscosity  m K_ij v_ij, K_ij = ν (1/ρ̃_i + 1/ρ̃_j) q(r), q = F r²/(r² + 0.01 h²):
//!                      ∂/∂v_i = m K_ij I, ∂/∂x_i = m ν (1/ρ̃_i + 1/ρ̃_j) v_ij ⊗ ∇q,
//!                      ∂/∂ρ_k = −m ν s q v_ij / ρ̃_k²
//!     continuity (2.7)  m ṽ_ij·∇W_ij (ṽ = v + δv with shifting):  ∂/∂v_i = m ∇W_ij,
//!                      ∂/∂x_i = m H_ij ṽ_ij
//!     δ-SPH            −2 δ h c̄_ij m (1 − ρ̃_i/ρ̃_j) q(r): its ρ_i, ρ_j (with c̄'s ρ-dependence
//!                      for γ ≠ 1) and x derivatives
//!     positions (2.4)  ∂ẋ_i/∂v_i = I
//! ```
//!
//! F′ is a central difference of F in r with step 10⁻⁵ h (the kernel trait has no second
//! derivative): relative error ~10⁻¹⁰ where the kernel is smooth, and the mean of the two
//! one-sided values within 10⁻⁵ h of a breakpoint where W″ jumps (cubic spline only; the
//! quintic spline and the Wendland kernels have a continuous W″).
//!
//! # Left out or approximated, and why Newton still converges
//! - Particle shifting as a transport velocity (`shifting.rs`; post-step shifting is not part of
//!   F and has no term here): the derivative of δv is kept where it is geometric and
//!   one hop: ∂δv_i/∂x_i, ∂δv_i/∂x_j at fixed V_j and Δp_i (the weight's W dependence
//!   included), in the position rows (ẋ = v + δv) and in the continuity term
//!   m (δv_i − δv_j)·∇W_ij through δv_i and through δv_j's dependence on x_i and x_j, and the
//!   two-hop term −m Σ_l ∇W_il·∂δv_l/∂x_k of ρ̇_i over the common neighbours l of i and k, for
//!   the k in i's pattern row (those beyond it are outside the pattern, also for the coloured
//!   assembly). Adding that term cut the Jacobian's error in the density rows from 0.398 to
//!   0.055 of J·v (dense pattern, `tests/sph_low_mach.rs`); it costs a pass over the common
//!   neighbours per pattern block. Left out: ∂δv/∂ρ (through V_j = m/ρ_j and Δp_i). The ALE
//!   term (δv_i·∇)v_i of the momentum equation is differentiated in v (exact) and in x through ∇W_ij and δv_i (one
//!   hop), not in ρ (through V_j). δv = O(U h |Σ V ∇W|) and all the omitted entries are
//!   O(U/h) or smaller.
//! - The box-volume constraint: s is held at its value at X (its derivative is the rank-one
//!   term (∂F/∂s)(∂s/∂ρ)ᵀ of size c₀²/n, outside the pattern; the coloured assembly freezes it
//!   likewise, `volume_constraint.rs`).
//! - The positivity floor of ρ: where it acts, ∂ρ̃/∂ρ = 0.
//!
//! The stiff part of J, the acoustic blocks ∂v̇/∂ρ = O(c₀²/h) and ∂ρ̇/∂v = O(ρ/h) (eigenvalues
//! ± i c₀/h), is exact, as are the viscous O(ν/h²) and δ-SPH O(δ c₀/h) blocks. The shifting
//! terms left out are O(U/h): times the step γh of the Newton matrix I − γhJ they are the
//! U-based Courant number of the step, independent of Ma. The volume ratio is not small in
//! this sense: with s fixed, J takes a uniform density change δρ̄ for a pressure c₀² δρ̄ that
//! pushes a disordered particle set, which F does not feel (s absorbs δρ̄); this mean-density
//! mode is stiff in J (∝ 1/Ma²) and absent from F, and it is what makes Newton fail at
//! Ma = 0.003 (measured by elimination, scenes/README.md, "ESDIRK34's Newton failures"). The
//! exact J is J_s (I − ρ wᵀ/s), w = ∂s/∂ρ, a rank-one correction that a sparse LU cannot hold
//! (a Sherman–Morrison step in the linear solve would; not done). `tests/sph_low_mach.rs`
//! checks J·v against finite differences of F: to round-off with the exact terms only, and
//! the size of the omissions with every term on.

// The derivatives are written in index notation (a: row component, b: derivative direction),
// as in the formulas above; iterator chains over several arrays at once would hide that.
#![allow(clippy::needless_range_loop)]

use super::config::{ContinuityForm, DensityMethod, JacobianSource, SmoothingLength};
use super::pair::{gradient_scale, within_support};
use super::rhs::Properties;
use super::shifting::{PAIR_REPULSION, SHIFT_COEFFICIENT};
use super::viscosity::MORRIS_REGULARISATION;
use super::SphScheme;
use crate::euler::dot;
use crate::kernel::Kernel;
use pmol_integrators::SparsityPattern;

/// ε of the δ-SPH term's ψ_ij (`density_diffusion.rs`; checked against `diffusion_rate` by the
/// test below).
const DENSITY_DIFFUSION_EPSILON: f64 = 0.01;

/// Step of the central difference of F = W′/r in r, relative to h.
const SECOND_DERIVATIVE_STEP: f64 = 1e-5;

/// ∂(terms of pair (i, j) in the rows of i)/∂(unknowns of i); the derivatives with respect to
/// the unknowns of j follow (see the module documentation).
#[derive(Clone, Copy, Debug)]
struct PairDerivatives<const D: usize> {
    /// ∂v̇_i/∂x_i (row: component of v̇; = −∂v̇_i/∂x_j).
    acceleration_x: [[f64; D]; D],
    /// ∂v̇_i/∂v_i = this × I (= −∂v̇_i/∂v_j).
    acceleration_v: f64,
    acceleration_rho_i: [f64; D],
    acceleration_rho_j: [f64; D],
    /// ∂ρ̇_i/∂x_i (= −∂ρ̇_i/∂x_j).
    density_x: [f64; D],
    /// ∂ρ̇_i/∂v_i (= −∂ρ̇_i/∂v_j).
    density_v: [f64; D],
    density_rho_i: f64,
    density_rho_j: f64,
    /// ∂δv_i/∂x_i at fixed volumes (= −∂δv_i/∂x_j).
    shift_x: [[f64; D]; D],
    /// ∇W_ij and v_ij.
    grad: [f64; D],
    dv: [f64; D],
}

/// The kernel geometry of a pair (i, j) at h_i.
#[derive(Clone, Copy, Debug)]
struct PairGeometry<const D: usize> {
    dx: [f64; D],
    r2: f64,
    r: f64,
    /// F = W′/r and its derivative in r (central difference).
    f: f64,
    f_prime: f64,
    grad: [f64; D],
    /// H_ij = ∂∇W_ij/∂x_i = F I + (F′/r) x_ij x_ijᵀ.
    hessian: [[f64; D]; D],
}

/// What the pair derivatives read besides the state.
struct Linearisation<'a, const D: usize> {
    scheme: &'a SphScheme<D>,
    x: &'a [f64],
    /// ∂ρ̃_i/∂ρ_i: s, or 0 where the positivity floor acts.
    density_factor: &'a [f64],
    /// With particle shifting: G_i = Σ_j ∇W_ij, S_i = ∂δv_i/∂x_i and the ALE term's
    /// −∇v_i = Σ_j V_j v_ij ⊗ ∇W_ij (empty without).
    kernel_sums: Vec<[f64; D]>,
    shift_blocks: Vec<[[f64; D]; D]>,
    minus_velocity_gradients: Vec<[[f64; D]; D]>,
}

impl<const D: usize> SphScheme<D> {
    /// Why the analytic Jacobian does not cover this configuration, or `None` when it does
    /// (module documentation).
    pub fn analytic_jacobian_gap(&self) -> Option<&'static str> {
        let c = &self.config;
        if c.jacobian == JacobianSource::FiniteDifference {
            Some("scheme.jacobian = \"finite_difference\"")
        } else if c.density != DensityMethod::Continuity
            || c.continuity_form != ContinuityForm::Mass
        {
            Some("density by summation or in the volume form")
        } else if !matches!(c.smoothing_length, SmoothingLength::Fixed(_)) {
            Some("a variable smoothing length")
        } else if self.layout.energy {
            Some("an energy equation")
        } else if c.artificial_viscosity.is_some() {
            Some("artificial viscosity")
        } else if self.moving != self.layout.particles {
            Some("frozen (buffer or wall) particles")
        } else {
            None
        }
    }

    /// Fills `values` in the order of `pattern` (see the trait method); `false` when not
    /// covered or when the pattern is not the block pattern of this state's layout.
    pub(super) fn fill_jacobian_values(
        &mut self,
        t: f64,
        x: &[f64],
        pattern: &SparsityPattern,
        values: &mut [f64],
    ) -> bool {
        use pmol_integrators::SemiDiscreteSystem;
        if self.analytic_jacobian_gap().is_some()
            || pattern.n() != self.layout.len()
            || values.len() != pattern.nnz()
        {
            return false;
        }
        // F at x: a complete neighbour list, the properties (ρ̃, P, c), s and the shifts δv.
        let mut derivative = std::mem::take(&mut self.scratch);
        self.rhs(t, x, &mut derivative);
        self.scratch = derivative;
        if self.properties.iter().any(|p| !p.rho.is_finite()) {
            return false;
        }
        let n = self.layout.particles;
        let k = self.layout.per_particle();
        let rho_offset = self.layout.densities().expect("continuity");
        let s = if self.config.volume_constraint {
            self.volume_ratio
        } else {
            1.0
        };
        let floor = self.config.positivity_floor;
        let density_factor: Vec<f64> = (0..n)
            .map(|i| if x[rho_offset + i] >= floor { s } else { 0.0 })
            .collect();
        let mut lin = Linearisation {
            scheme: self,
            x,
            density_factor: &density_factor,
            kernel_sums: Vec::new(),
            shift_blocks: Vec::new(),
            minus_velocity_gradients: Vec::new(),
        };
        if self.config.transport_shifting().is_some() {
            for i in 0..n {
                let (sum, block, gradient) = lin.shift_sums(i);
                lin.kernel_sums.push(sum);
                lin.shift_blocks.push(block);
                lin.minus_velocity_gradients.push(gradient);
            }
        }
        let mut diagonal = vec![0.0; n * k * k];
        for (i, block) in diagonal.chunks_exact_mut(k * k).enumerate() {
            lin.diagonal_block(i, block);
        }
        // Column by column, blocks of particle j with each particle of the column.
        let v = self.layout.velocities();
        let row_of = |r: usize| -> (usize, usize) {
            if r < v {
                (r / D, r % D)
            } else if r < 2 * v {
                ((r - v) / D, D + (r - v) % D)
            } else {
                (r - 2 * v, 2 * D)
            }
        };
        let mut slot = vec![usize::MAX; n];
        let mut slot_particles: Vec<usize> = Vec::new();
        let mut blocks: Vec<f64> = Vec::new();
        let column_of = |j: usize, b: usize| -> usize {
            if b < D {
                j * D + b
            } else if b < 2 * D {
                v + j * D + (b - D)
            } else {
                rho_offset + j
            }
        };
        for j in 0..n {
            for &p in &slot_particles {
                slot[p] = usize::MAX;
            }
            slot_particles.clear();
            blocks.clear();
            for b in 0..k {
                let col = column_of(j, b);
                for entry in pattern.col_ptr()[col]..pattern.col_ptr()[col + 1] {
                    let (p, a) = row_of(pattern.row_idx()[entry]);
                    if slot[p] == usize::MAX {
                        slot[p] = slot_particles.len();
                        slot_particles.push(p);
                        let start = blocks.len();
                        blocks.resize(start + k * k, 0.0);
                        if p == j {
                            blocks[start..].copy_from_slice(&diagonal[j * k * k..(j + 1) * k * k]);
                        } else {
                            lin.off_diagonal_block(p, j, &mut blocks[start..]);
                        }
                    }
                    values[entry] = blocks[slot[p] * k * k + a * k + b];
                }
            }
        }
        true
    }
}

impl<const D: usize> Linearisation<'_, D> {
    fn properties(&self, i: usize) -> &Properties {
        &self.scheme.properties[i]
    }

    /// G_i = Σ_j ∇W_ij, S_i = Σ_j ∂δv_i/∂x_i and −∇v_i = Σ_j V_j v_ij ⊗ ∇W_ij (pairs (i, j)).
    #[allow(clippy::type_complexity)]
    fn shift_sums(&self, i: usize) -> ([f64; D], [[f64; D]; D], [[f64; D]; D]) {
        let mut sum = [0.0; D];
        let mut block = [[0.0; D]; D];
        let mut gradient = [[0.0; D]; D];
        for &j in self.scheme.neighbors.neighbors_of(i) {
            let j = j as usize;
            if let Some(d) = self.pair(i, j) {
                let volume = self.scheme.mass / self.properties(j).rho;
                for a in 0..D {
                    sum[a] += d.grad[a];
                    for b in 0..D {
                        block[a][b] += d.shift_x[a][b];
                        gradient[a][b] += volume * d.dv[a] * d.grad[b];
                    }
                }
            }
        }
        (sum, block, gradient)
    }

    /// ∂F_i/∂X_i (row-major k × k over x, v, ρ of i).
    fn diagonal_block(&self, i: usize, block: &mut [f64]) {
        let k = 2 * D + 1;
        block.fill(0.0);
        for a in 0..D {
            block[a * k + D + a] = 1.0;
        }
        for &j in self.scheme.neighbors.neighbors_of(i) {
            let Some(d) = self.pair(i, j as usize) else {
                continue;
            };
            for a in 0..D {
                for b in 0..D {
                    block[a * k + b] += d.shift_x[a][b];
                    block[(D + a) * k + b] += d.acceleration_x[a][b];
                }
                block[(D + a) * k + D + a] += d.acceleration_v;
                block[(D + a) * k + 2 * D] += d.acceleration_rho_i[a];
                block[2 * D * k + a] += d.density_x[a];
                block[2 * D * k + D + a] += d.density_v[a];
            }
            block[2 * D * k + 2 * D] += d.density_rho_i;
            if !self.shift_blocks.is_empty() {
                // −m ∇W_ij·δv_j of ρ̇_i, through ∂δv_j/∂x_i of the pair (j, i).
                if let Some(back) = self.pair(j as usize, i) {
                    let m = self.scheme.mass;
                    for b in 0..D {
                        block[2 * D * k + b] +=
                            m * (0..D).map(|a| d.grad[a] * back.shift_x[a][b]).sum::<f64>();
                    }
                }
            }
        }
        if !self.shift_blocks.is_empty() {
            // m G_i·δv_i of ρ̇_i and the ALE term −(−∇v_i)·δv_i of v̇_i, through ∂δv_i/∂x_i.
            let (g, shift) = (&self.kernel_sums[i], &self.shift_blocks[i]);
            let gradient = &self.minus_velocity_gradients[i];
            let m = self.scheme.mass;
            for b in 0..D {
                block[2 * D * k + b] += m * (0..D).map(|a| g[a] * shift[a][b]).sum::<f64>();
                for a in 0..D {
                    block[(D + a) * k + b] -=
                        (0..D).map(|c| gradient[a][c] * shift[c][b]).sum::<f64>();
                }
            }
        }
    }

    /// ∂F_i/∂X_j for a neighbour j ≠ i (zero beyond the support).
    fn off_diagonal_block(&self, i: usize, j: usize, block: &mut [f64]) {
        let k = 2 * D + 1;
        block.fill(0.0);
        let Some(d) = self.pair(i, j) else {
            return;
        };
        for a in 0..D {
            for b in 0..D {
                block[a * k + b] = -d.shift_x[a][b];
                block[(D + a) * k + b] = -d.acceleration_x[a][b];
            }
            block[(D + a) * k + D + a] = -d.acceleration_v;
            block[(D + a) * k + 2 * D] = d.acceleration_rho_j[a];
            block[2 * D * k + a] = -d.density_x[a];
            block[2 * D * k + D + a] = -d.density_v[a];
        }
        block[2 * D * k + 2 * D] = d.density_rho_j;
        if !self.shift_blocks.is_empty() {
            // m G_i·δv_i − m ∇W_ij·δv_j of ρ̇_i through ∂δv_i/∂x_j = −S_ij and ∂δv_j/∂x_j = S_j.
            let (g, shift_j) = (&self.kernel_sums[i], &self.shift_blocks[j]);
            let m = self.scheme.mass;
            let gradient = &self.minus_velocity_gradients[i];
            for b in 0..D {
                block[2 * D * k + b] -= m
                    * (0..D)
                        .map(|a| g[a] * d.shift_x[a][b] + d.grad[a] * shift_j[a][b])
                        .sum::<f64>();
                for a in 0..D {
                    block[(D + a) * k + b] += (0..D)
                        .map(|c| gradient[a][c] * d.shift_x[c][b])
                        .sum::<f64>();
                }
            }
            // The two-hop term −m Σ_l ∇W_il·δv_l of ρ̇_i through ∂δv_l/∂x_j = −S_lj, over the
            // common neighbours l ≠ j of i and j.
            if let Some(velocity_scale) = self.scheme.config.transport_shifting() {
                for &l in self.scheme.neighbors.neighbors_of(i) {
                    let l = l as usize;
                    if l == j || l == i {
                        continue;
                    }
                    let (Some(il), Some(lj)) = (self.geometry(i, l), self.geometry(l, j)) else {
                        continue;
                    };
                    let shift =
                        self.shift_derivative(velocity_scale, l, j, &lj.dx, lj.r, &lj.hessian);
                    for b in 0..D {
                        block[2 * D * k + b] +=
                            m * (0..D).map(|a| il.grad[a] * shift[a][b]).sum::<f64>();
                    }
                }
            }
        }
    }

    /// The derivatives of the terms of pair (i, j) in the rows of i (module documentation), or
    /// `None` beyond the support or at r = 0 (where ∇W_ij = 0 by the kernel's guard).
    fn pair(&self, i: usize, j: usize) -> Option<PairDerivatives<D>> {
        let scheme = self.scheme;
        let config = &scheme.config;
        let v_offset = scheme.layout.velocities();
        let velocities = &self.x[v_offset..2 * v_offset].as_chunks::<D>().0;
        let h = scheme.h[i];
        let m = scheme.mass;
        let PairGeometry {
            dx,
            r2,
            r,
            f,
            f_prime,
            grad,
            hessian,
        } = self.geometry(i, j)?;
        let (p_i, p_j) = (self.properties(i), self.properties(j));
        let (s_i, s_j) = (self.density_factor[i], self.density_factor[j]);
        let eos = &config.eos;
        let pressure_slope = |p: &Properties, s: f64| {
            s * (eos.pressure_derivative(p.rho, 0.0) / (p.rho * p.rho)
                - 2.0 * p.pressure / (p.rho * p.rho * p.rho))
        };
        let (slope_i, slope_j) = (pressure_slope(p_i, s_i), pressure_slope(p_j, s_j));
        let factor = p_i.pressure_over_rho2 + p_j.pressure_over_rho2;
        let mut d = PairDerivatives {
            acceleration_x: hessian.map(|row| row.map(|e| -m * factor * e)),
            acceleration_v: 0.0,
            acceleration_rho_i: grad.map(|g| -m * slope_i * g),
            acceleration_rho_j: grad.map(|g| -m * slope_j * g),
            density_x: [0.0; D],
            density_v: grad.map(|g| m * g),
            density_rho_i: 0.0,
            density_rho_j: 0.0,
            shift_x: [[0.0; D]; D],
            grad,
            dv: [0.0; D],
        };
        let dv: [f64; D] = std::array::from_fn(|a| velocities[i][a] - velocities[j][a]);
        d.dv = dv;
        // q(r) = F r²/(r² + ε h²) and ∇q = q_scale x_ij, shared by Morris and δ-SPH (both use
        // ε = 0.01 and the pair's mean h, here h).
        let regularisation = MORRIS_REGULARISATION * h * h;
        debug_assert_eq!(MORRIS_REGULARISATION, DENSITY_DIFFUSION_EPSILON);
        let denominator = r2 + regularisation;
        let q = f * r2 / denominator;
        let q_scale =
            f_prime * r / denominator + 2.0 * f * regularisation / (denominator * denominator);
        if let Some(nu) = config.viscosity {
            let sigma = 1.0 / p_i.rho + 1.0 / p_j.rho;
            d.acceleration_v = m * nu * sigma * q;
            for a in 0..D {
                for b in 0..D {
                    d.acceleration_x[a][b] += m * nu * sigma * dv[a] * q_scale * dx[b];
                }
                d.acceleration_rho_i[a] -= m * nu * q * s_i / (p_i.rho * p_i.rho) * dv[a];
                d.acceleration_rho_j[a] -= m * nu * q * s_j / (p_j.rho * p_j.rho) * dv[a];
            }
        }
        // Continuity with the transport velocity ṽ_ij = v_ij + δv_i − δv_j (δv held).
        let shifting = config.transport_shifting();
        let transport: [f64; D] = if shifting.is_some() {
            std::array::from_fn(|a| dv[a] + scheme.shifts[i][a] - scheme.shifts[j][a])
        } else {
            dv
        };
        for b in 0..D {
            d.density_x[b] = m * (0..D).map(|a| transport[a] * hessian[a][b]).sum::<f64>();
        }
        if let Some(delta) = config.density_diffusion {
            let c_mean = 0.5 * (p_i.sound_speed + p_j.sound_speed);
            let half_slope_i = 0.5 * eos.sound_speed_derivative(p_i.rho, 0.0);
            let half_slope_j = 0.5 * eos.sound_speed_derivative(p_j.rho, 0.0);
            let scale = -2.0 * delta * h * m * q;
            let jump = 1.0 - p_i.rho / p_j.rho;
            d.density_rho_i = scale * s_i * (half_slope_i * jump - c_mean / p_j.rho);
            d.density_rho_j =
                scale * s_j * (half_slope_j * jump + c_mean * p_i.rho / (p_j.rho * p_j.rho));
            for b in 0..D {
                d.density_x[b] += -2.0 * delta * h * m * c_mean * jump * q_scale * dx[b];
            }
        }
        if let Some(velocity_scale) = shifting {
            d.shift_x = self.shift_derivative(velocity_scale, i, j, &dx, r, &hessian);
            // The ALE term −Σ_j V_j v_ij (∇W_ij·δv_i) of v̇_i (δv_i held).
            let volume = m / p_j.rho;
            let delta_v = &scheme.shifts[i];
            d.acceleration_v -= volume * dot(&grad, delta_v);
            for a in 0..D {
                for b in 0..D {
                    let h_delta: f64 = (0..D).map(|c| delta_v[c] * hessian[c][b]).sum();
                    d.acceleration_x[a][b] -= volume * dv[a] * h_delta;
                }
            }
        }
        Some(d)
    }

    /// x_ij, r, F = W′/r, F′, ∇W_ij and H_ij at h_i, or `None` beyond the support or at r = 0.
    fn geometry(&self, i: usize, j: usize) -> Option<PairGeometry<D>> {
        let scheme = self.scheme;
        let kernel = &scheme.config.kernel;
        let positions = &self.x[..scheme.layout.velocities()].as_chunks::<D>().0;
        let h = scheme.h[i];
        let dx = scheme.domain.displacement(&positions[i], &positions[j]);
        let r2 = dot(&dx, &dx);
        if r2 <= 0.0 || !within_support(kernel, r2, h, scheme.h[j]) {
            return None;
        }
        let r = r2.sqrt();
        let f = gradient_scale::<D, _>(kernel, r, h);
        let step = SECOND_DERIVATIVE_STEP * h;
        let f_prime = if r > step {
            (gradient_scale::<D, _>(kernel, r + step, h)
                - gradient_scale::<D, _>(kernel, r - step, h))
                / (2.0 * step)
        } else {
            0.0
        };
        let grad: [f64; D] = dx.map(|c| f * c);
        let hessian: [[f64; D]; D] = std::array::from_fn(|a| {
            std::array::from_fn(|b| (if a == b { f } else { 0.0 }) + f_prime / r * dx[a] * dx[b])
        });
        Some(PairGeometry {
            dx,
            r2,
            r,
            f,
            f_prime,
            grad,
            hessian,
        })
    }

    /// ∂δv_i/∂x_i of the pair (i, j) at fixed V_j and Δp_i (= −∂δv_i/∂x_j), from x_ij, r = |x_ij|
    /// and H_ij = ∂∇W_ij/∂x_i: δv_i = −4 U h Σ_j w_ij V_j ∇W_ij with w = 1 + R (W/W(Δp_i))⁴
    /// (`shifting.rs`).
    fn shift_derivative(
        &self,
        velocity_scale: f64,
        i: usize,
        j: usize,
        dx: &[f64; D],
        r: f64,
        hessian: &[[f64; D]; D],
    ) -> [[f64; D]; D] {
        let scheme = self.scheme;
        let kernel = &scheme.config.kernel;
        let (h, m) = (scheme.h[i], scheme.mass);
        let spacing = (m / self.properties(i).rho).powf(1.0 / D as f64);
        let w_spacing = kernel.value::<D>(spacing, h);
        let ratio = kernel.value::<D>(r, h) / w_spacing;
        let weight = 1.0 + PAIR_REPULSION * ratio.powi(4);
        // ∇w = 4 R ratio³ (W′/r) x_ij / W(Δp_i) = weight_slope x_ij.
        let f = gradient_scale::<D, _>(kernel, r, h);
        let weight_slope = 4.0 * PAIR_REPULSION * ratio.powi(3) * f / w_spacing;
        let coefficient = -SHIFT_COEFFICIENT * velocity_scale * h * m / self.properties(j).rho;
        let grad: [f64; D] = dx.map(|c| f * c);
        std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                coefficient * (weight * hessian[a][b] + grad[a] * weight_slope * dx[b])
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::QuinticSpline;
    use crate::scheme::sph::density_diffusion::diffusion_rate;
    use crate::scheme::sph::pair::Pair;

    /// The δ-SPH term is −2 δ h c (m/ρ_j)(ρ_j − ρ_i) q(r) with the q of Morris viscosity, i.e.
    /// `density_diffusion.rs` uses ε = DENSITY_DIFFUSION_EPSILON = MORRIS_REGULARISATION.
    #[test]
    fn density_diffusion_uses_the_regularisation_of_the_jacobian() {
        let h = 0.1;
        let pair = Pair::new(&QuinticSpline, [0.07, -0.04], [0.0, 0.0], h, h).unwrap();
        let (delta, m, rho_i, rho_j, c) = (0.1, 0.01, 1.002, 0.997, 30.0);
        let r2 = pair.r2;
        let f = gradient_scale::<2, _>(&QuinticSpline, r2.sqrt(), h);
        let q = f * r2 / (r2 + DENSITY_DIFFUSION_EPSILON * h * h);
        let expected = -2.0 * delta * h * c * (m / rho_j) * (rho_j - rho_i) * q;
        let actual = diffusion_rate(
            delta,
            rho_i,
            rho_j,
            m / rho_j,
            c,
            &pair,
            pair.inverse_regularised_r2(),
        );
        assert!(
            (actual - expected).abs() <= 1e-14 * expected.abs(),
            "{actual} vs {expected}"
        );
        assert_eq!(DENSITY_DIFFUSION_EPSILON, MORRIS_REGULARISATION);
    }
}
