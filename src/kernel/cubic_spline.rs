//! Cubic B-spline kernel (Monaghan & Lattanzio 1985; Monaghan 1992, §2).

use super::{inverse_volume, per_dimension, Kernel};
use std::f64::consts::PI;

/// M4 cubic spline with support 2h, q = r/h:
///
/// f(q) = σ_d · { 1 − (3/2) q² + (3/4) q³   for 0 ≤ q < 1,
///              { (1/4) (2 − q)³             for 1 ≤ q < 2,
///              { 0                          for q ≥ 2,
///
/// with σ_1 = 2/3, σ_2 = 10/(7π), σ_3 = 1/π. The kernel is C² with a jump of f''' at q = 1 and
/// q = 2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CubicSpline;

impl CubicSpline {
    /// Interior breakpoint q = 1 between the two cubic pieces.
    pub const BREAKPOINTS: &'static [f64] = &[1.0];

    #[inline(always)]
    fn sigma<const D: usize>() -> f64 {
        per_dimension::<D>(2.0 / 3.0, 10.0 / (7.0 * PI), 1.0 / PI)
    }
}

impl Kernel for CubicSpline {
    #[inline]
    fn support(&self) -> f64 {
        2.0
    }

    #[inline]
    fn value<const D: usize>(&self, r: f64, h: f64) -> f64 {
        if r >= 2.0 * h {
            return 0.0;
        }
        let q = r * (1.0 / h);
        let shape = if q >= 1.0 {
            let t = 2.0 - q;
            0.25 * t * t * t
        } else {
            1.0 - q * q * (1.5 - 0.75 * q)
        };
        Self::sigma::<D>() * inverse_volume::<D>(h) * shape
    }

    #[inline]
    fn derivative<const D: usize>(&self, r: f64, h: f64) -> f64 {
        if r >= 2.0 * h {
            return 0.0;
        }
        let q = r * (1.0 / h);
        let slope = if q >= 1.0 {
            let t = 2.0 - q;
            -0.75 * t * t
        } else {
            q * (2.25 * q - 3.0)
        };
        Self::sigma::<D>() * inverse_volume::<D>(h) / h * slope
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_values_at_the_nodes() {
        // W(0, 1) = σ_d, W(h, h) = σ_d / 4, ∂W/∂r(h, h) = −3σ_d / 4.
        assert_eq!(CubicSpline.value::<1>(0.0, 1.0), 2.0 / 3.0);
        assert_eq!(CubicSpline.value::<2>(0.0, 1.0), 10.0 / (7.0 * PI));
        assert_eq!(CubicSpline.value::<3>(0.0, 1.0), 1.0 / PI);
        assert_eq!(CubicSpline.value::<3>(1.0, 1.0), 0.25 / PI);
        assert_eq!(CubicSpline.derivative::<3>(1.0, 1.0), -0.75 / PI);
        // 1D with h = 2: W(0) = (2/3)/2, W(h) = (1/6)/2.
        assert_eq!(CubicSpline.value::<1>(0.0, 2.0), 1.0 / 3.0);
        assert!((CubicSpline.value::<1>(2.0, 2.0) - 1.0 / 12.0).abs() < 1e-16);
    }
}
