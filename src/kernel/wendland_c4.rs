//! Wendland C⁴ kernel (Wendland 1995; normalisations from Dehnen & Aly 2012, Table 1).

use super::{inverse_volume, per_dimension, Kernel};
use std::f64::consts::PI;

/// Wendland C⁴ kernel with support 2h (the common SPH convention, q = r/h ∈ [0, 2]).
///
/// With s = q/2 = r/H on Dehnen & Aly's compact radius H = 2h,
///
/// - d = 2, 3: W = σ_d H^{−d} (1 − s)⁶ (1 + 6s + 35s²/3), σ_2 = 9/π, σ_3 = 495/(32π) (ψ_{4,2}),
/// - d = 1:    W = σ_1 H^{−1} (1 − s)⁵ (1 + 5s + 8s²), σ_1 = 3/2 (the 1D-specific ψ_{3,2}),
///
/// for s < 1 and 0 otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WendlandC4;

impl WendlandC4 {
    /// One polynomial piece on [0, 2).
    pub const BREAKPOINTS: &'static [f64] = &[];

    /// σ_d / 2^d: the normalisation in units of h^{−d} rather than H^{−d}.
    #[inline(always)]
    fn sigma<const D: usize>() -> f64 {
        per_dimension::<D>(3.0 / 4.0, 9.0 / (4.0 * PI), 495.0 / (256.0 * PI))
    }
}

impl Kernel for WendlandC4 {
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
        let t2 = t * t;
        let shape = if D == 1 {
            t2 * t2 * t * (1.0 + s * (5.0 + 8.0 * s))
        } else {
            t2 * t2 * t2 * (1.0 + s * (6.0 + 35.0 / 3.0 * s))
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
        let t2 = t * t;
        // d/ds of the shape; the chain rule ds/dr = 1/(2h) is the 0.5 below.
        let slope = if D == 1 {
            -14.0 * s * t2 * t2 * (1.0 + 4.0 * s)
        } else {
            -56.0 / 3.0 * s * t2 * t2 * t * (1.0 + 5.0 * s)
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
        assert_eq!(WendlandC4.value::<1>(0.0, 1.0), 1.5 / 2.0);
        assert_eq!(WendlandC4.value::<2>(0.0, 1.0), 9.0 / PI / 4.0);
        assert!((WendlandC4.value::<3>(0.0, 1.0) - 495.0 / (32.0 * PI) / 8.0).abs() < 1e-16);
    }

    #[test]
    fn value_at_half_support() {
        // s = 1/2: 1D (1/32)(1 + 5/2 + 2) = 11/64; 2D/3D (1/64)(1 + 3 + 35/12) = 83/768.
        let h = 1.0;
        assert!((WendlandC4.value::<1>(h, h) - 0.75 * 11.0 / 64.0).abs() < 1e-16);
        assert!((WendlandC4.value::<2>(h, h) - 9.0 / (4.0 * PI) * 83.0 / 768.0).abs() < 1e-16);
    }
}
