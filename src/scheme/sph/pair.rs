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
    /// |x_i − x_j|.
    pub r: f64,
    /// v_i − v_j.
    pub dv: [f64; D],
    /// ∇W_ij (symmetrised).
    pub grad: [f64; D],
    /// (v_i − v_j)·∇W_ij, the rate of seed eqs. 2.7 and 2.8.
    pub dv_dot_grad: f64,
    /// h_ij = ½ (h_i + h_j).
    pub h: f64,
}

impl<const D: usize> Pair<D> {
    /// The pair, or `None` when r ≥ support·max(h_i, h_j), where every kernel term vanishes.
    /// Skipping such a pair is exact: its terms are zero, and the neighbour rows are sorted, so
    /// the order of the remaining terms does not depend on which zero terms a list holds.
    #[inline]
    pub fn new<K: Kernel>(
        kernel: &K,
        dx: [f64; D],
        dv: [f64; D],
        h_i: f64,
        h_j: f64,
    ) -> Option<Self> {
        let r2 = dot(&dx, &dx);
        let reach = kernel.support() * h_i.max(h_j);
        if r2 >= reach * reach {
            return None;
        }
        let r = r2.sqrt();
        let g_i = kernel.gradient::<D>(&dx, r, h_i);
        // Equal smoothing lengths (always so with a fixed h): ½(g + g) = g exactly, so the
        // second evaluation is skipped without changing a bit.
        let grad = if h_i == h_j {
            g_i
        } else {
            let g_j = kernel.gradient::<D>(&dx, r, h_j);
            std::array::from_fn(|k| 0.5 * (g_i[k] + g_j[k]))
        };
        Some(Self {
            dx,
            r2,
            r,
            dv,
            grad,
            dv_dot_grad: dot(&dv, &grad),
            h: 0.5 * (h_i + h_j),
        })
    }
}
