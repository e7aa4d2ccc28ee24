//! Wendland C² kernel (Wendland 1995; normalisations from Dehnen & Aly 2012, Table 1).

use super::{inverse_volume, per_dimension, Kernel};
use std::f64::consts::PI;

/// Wendland C² kernel with support 2h (the common SPH convention, q = r/h ∈ [0, 2]).
///
/// With s = q/2 = r/H on Dehnen & Aly's compact radius H = 2h,
///
/// - d = 2, 3: W = σ_d H^{−d} (1 − s)⁴ (1 + 4s), σ_2 = 7/π, σ_3 = 21/(2π) (Wendland's ψ_{3,1}),
/// - d = 1:    W = σ_1 H^{−1} (1 − s)³ (1 + 3s), σ_1 = 5/4 (ψ_{2,1}; ψ_{3,1} is positive definite
///   in d ≤ 3 but the 1D-specific ψ_{2,1} is the lowest-degree C² choice there),
///
/// for s < 1 and 0 otherwise. In units of h: W(0, h) = 5/(8h), 7/(4πh²), 21/(16πh³).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WendlandC2;

impl WendlandC2 {
    /// One polynomial piece on [0, 2).
    pub const BREAKPOINTS: &'static [f64] = &[];

    /// σ_d / 2^d: the normalisation in units of h^{−d} rather than H^{−d}.
    #[inline(always)]
    fn sigma<const D: usize>() -> f64 {
        per_dimension::<D>(5.0 / 8.0, 7.0 / (4.0 * PI), 21.0 / (16.0 * PI))
    }
}

impl Kernel for WendlandC2 {
    #[inline]
    fn support(&self) -> f64 {
        2.0
    }

    #[inline]
    fn value<const D: usize>(&self, r: f64, h: f64) -> f64 {
        if r >= 2.0 * h {
            return 0.0;
        }
        let s = r * (0.5 / h);
        let t = 1.0 - s;
        let shape = if D == 1 {
            t * t * t * (1.0 + 3.0 * s)
        } else {
            let t2 = t * t;
            t2 * t2 * (1.0 + 4.0 * s)
        };
        Self::sigma::<D>() * inverse_volume::<D>(h) * shape
    }

    #[inline]
    fn derivative<const D: usize>(&self, r: f64, h: f64) -> f64 {
        if r >= 2.0 * h {
            return 0.0;
        }
        let s = r * (0.5 / h);
        let t = 1.0 - s;
        // d/ds of the shape; the chain rule ds/dr = 1/(2h) is the 0.5 below.
        let slope = if D == 1 {
            -12.0 * s * t * t
        } else {
            -20.0 * s * t * t * t
        };
        Self::sigma::<D>() * inverse_volume::<D>(h) * 0.5 / h * slope
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_peak_values() {
        // Dehnen & Aly 2012 Table 1: W(0) = σ_d / H^d with H = 2h.
        assert_eq!(WendlandC2.value::<1>(0.0, 1.0), 1.25 / 2.0);
        assert_eq!(WendlandC2.value::<2>(0.0, 1.0), 7.0 / PI / 4.0);
        assert!((WendlandC2.value::<3>(0.0, 1.0) - 21.0 / (2.0 * PI) / 8.0).abs() < 1e-16);
    }

    #[test]
    fn value_at_half_support() {
        // s = 1/2: 1D (1/8)(5/2) = 5/16, 2D/3D (1/16)·3 = 3/16.
        let h = 1.0;
        assert_eq!(WendlandC2.value::<1>(h, h), 5.0 / 8.0 * 5.0 / 16.0);
        assert_eq!(WendlandC2.value::<3>(h, h), 21.0 / (16.0 * PI) * 3.0 / 16.0);
    }
}
