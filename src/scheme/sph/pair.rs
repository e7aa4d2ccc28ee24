//! The geometry of one interacting pair (i, j), shared by every pair term.

use crate::euler::dot;
use crate::kernel::Kernel;

/// Quantities of the pair (i, j) computed once and read by every effect.
///
/// With per-particle smoothing lengths the kernel gradient is symmetrised,
/// ∇W_ij = ½ (∇_i W(r_ij, h_i) + ∇_i W(r_ij, h_j)) (Hernquist & Katz 1989), so that
/// ∇W_ji = −∇W_ij bit for bit and every pair force is antisymmetric: momentum and energy are
/// conserved by the semi-discrete system for any distribution of h.
#[derive(Clone, Copy, Debug)]
pub struct Pair<const D: usize> {
    /// x_i − x_j (minimum image).
    pub dx: [f64; D],
    /// |x_i − x_j|².
    pub r2: f64,
    /// v_i − v_j.
    pub dv: [f64; D],
    /// ∇W_ij (symmetrised).
    pub grad: [f64; D],
    /// (v_i − v_j)·∇W_ij, the rate of seed eqs. 2.7 and 2.8.
    pub dv_dot_grad: f64,
    /// h_ij = ½ (h_i + h_j).
    pub h: f64,
}

/// The ε of the ε h_ij² added to r² in the second-difference terms, so that they stay
/// finite as r → 0 (the ε h² of seed eq. 2.12, for the same reason): Morris viscosity
/// (Morris, Fox & Zhu 1997, who use 0.01) and δ-SPH density diffusion (Molteni & Colagrossi
/// 2009, likewise) share the value and therefore the reciprocal
/// [`Pair::inverse_regularised_r2`].
pub const REGULARISATION: f64 = 0.01;

/// Whether r² lies inside the support of the wider of the two kernels, support·max(h_i, h_j).
/// Outside, every kernel term of the pair vanishes. Skipping such a pair is exact: its terms
/// are zero, and the neighbour rows are sorted, so the order of the remaining terms does not
/// depend on which zero terms a list holds.
#[inline(always)]
pub fn within_support<K: Kernel>(kernel: &K, r2: f64, h_i: f64, h_j: f64) -> bool {
    let reach = kernel.support() * h_i.max(h_j);
    r2 < reach * reach
}

/// The factor s of ∇_i W(r, h) = s (x_i − x_j), i.e. (∂W/∂r)/r, for r > 0: `dx[k] * s` is
/// the bits of `kernel.gradient(dx, r, h)[k]`.
#[inline(always)]
pub fn gradient_scale<const D: usize, K: Kernel>(kernel: &K, r: f64, h: f64) -> f64 {
    kernel.derivative::<D>(r, h) / r
}

/// ∇W_ij, symmetrised as [`Pair`] says, at displacement dx with r = |dx|, zero at r = 0 (the
/// guard of [`Kernel::gradient`]). Equal smoothing lengths (always so with a fixed h):
/// ½(g + g) = g exactly, so the second evaluation is skipped without changing a bit.
#[inline(always)]
pub fn symmetrised_gradient<const D: usize, K: Kernel>(
    kernel: &K,
    dx: &[f64; D],
    r: f64,
    h_i: f64,
    h_j: f64,
) -> [f64; D] {
    if r <= 0.0 {
        return [0.0; D];
    }
    let s_i = gradient_scale::<D, K>(kernel, r, h_i);
    if h_i == h_j {
        return dx.map(|c| c * s_i);
    }
    let s_j = gradient_scale::<D, K>(kernel, r, h_j);
    std::array::from_fn(|k| 0.5 * (dx[k] * s_i + dx[k] * s_j))
}

impl<const D: usize> Pair<D> {
    /// The pair, or `None` when r ≥ support·max(h_i, h_j) ([`within_support`]).
    #[inline(always)]
    pub fn new<K: Kernel>(
        kernel: &K,
        dx: [f64; D],
        dv: [f64; D],
        h_i: f64,
        h_j: f64,
    ) -> Option<Self> {
        let r2 = dot(&dx, &dx);
        if !within_support(kernel, r2, h_i, h_j) {
            return None;
        }
        let grad = symmetrised_gradient::<D, K>(kernel, &dx, r2.sqrt(), h_i, h_j);
        Some(Self::from_gradient(dx, r2, dv, grad, h_i, h_j))
    }

    /// The pair from a gradient computed elsewhere (the per-entry cache of `rhs.rs`).
    #[inline(always)]
    pub fn from_gradient(
        dx: [f64; D],
        r2: f64,
        dv: [f64; D],
        grad: [f64; D],
        h_i: f64,
        h_j: f64,
    ) -> Self {
        Self {
            dx,
            r2,
            dv,
            grad,
            dv_dot_grad: dot(&dv, &grad),
            h: 0.5 * (h_i + h_j),
        }
    }

    /// 1/(r² + ε h_ij²) with ε = [`REGULARISATION`]: one division per pair for both the
    /// viscous and the diffusive term.
    #[inline(always)]
    pub fn inverse_regularised_r2(&self) -> f64 {
        1.0 / (self.r2 + REGULARISATION * self.h * self.h)
    }
}
