//! Quintic B-spline kernel (Morris, Fox & Zhu 1997; Schoenberg's M6 spline).

use super::{inverse_volume, per_dimension, Kernel};
use std::f64::consts::PI;

/// M6 quintic spline with support 3h, q = r/h:
///
/// f(q) = σ_d · { (3 − q)⁵ − 6 (2 − q)⁵ + 15 (1 − q)⁵   for 0 ≤ q < 1,
///              { (3 − q)⁵ − 6 (2 − q)⁵                for 1 ≤ q < 2,
///              { (3 − q)⁵                             for 2 ≤ q < 3,
///              { 0                                    for q ≥ 3,
///
/// with σ_1 = 1/120, σ_2 = 7/(478π), σ_3 = 1/(120π). (The value 3/(359π) sometimes quoted for
/// d = 3 does not normalise this polynomial; ∫ 4π q² f dq = 120π σ_3.) The kernel is C⁴.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct QuinticSpline;

impl QuinticSpline {
    /// Interior breakpoints q = 1 and q = 2 between the quintic pieces.
    pub const BREAKPOINTS: &'static [f64] = &[1.0, 2.0];

    #[inline(always)]
    fn sigma<const D: usize>() -> f64 {
        per_dimension::<D>(1.0 / 120.0, 7.0 / (478.0 * PI), 1.0 / (120.0 * PI))
    }
}

#[inline(always)]
fn pow4(t: f64) -> f64 {
    let t2 = t * t;
    t2 * t2
}

impl Kernel for QuinticSpline {
    #[inline]
    fn support(&self) -> f64 {
        3.0
    }

    /// Branch-free: the three pieces are formed and the one of q's interval is selected (the
    /// same operations as the piecewise definition, so the same bits), which keeps the pair
    /// loops free of data-dependent jumps: neighbours fall in the three intervals in no order
    /// the branch predictor can learn.
    #[inline]
    fn value<const D: usize>(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        // r < fl(3h) still allows q one ulp above 3; the clamp keeps W ≥ 0 there.
        let t3 = (3.0 - q).max(0.0);
        let t2 = 2.0 - q;
        let t1 = 1.0 - q;
        let outermost = pow4(t3) * t3;
        let outer = outermost - 6.0 * pow4(t2) * t2;
        let inner = outer + 15.0 * pow4(t1) * t1;
        let shape = select(q >= 2.0, outermost, select(q >= 1.0, outer, inner));
        let w = Self::sigma::<D>() * inverse_volume::<D>(h) * shape;
        select(r >= 3.0 * h, 0.0, w)
    }

    /// Branch-free like [`value`](Self::value).
    #[inline]
    fn derivative<const D: usize>(&self, r: f64, h: f64) -> f64 {
        let q = r * (1.0 / h);
        let t3 = (3.0 - q).max(0.0);
        let outermost = -5.0 * pow4(t3);
        let outer = outermost + 30.0 * pow4(2.0 - q);
        let inner = outer - 75.0 * pow4(1.0 - q);
        let slope = select(q >= 2.0, outermost, select(q >= 1.0, outer, inner));
        let dw = Self::sigma::<D>() * inverse_volume::<D>(h) / h * slope;
        select(r >= 3.0 * h, 0.0, dw)
    }
}

/// `if condition { a } else { b }` for two values already computed (a select, not a jump).
#[inline(always)]
fn select(condition: bool, a: f64, b: f64) -> f64 {
    if condition {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_values_at_the_nodes() {
        // f(0)/σ = 3⁵ − 6·2⁵ + 15 = 66, f(1)/σ = 2⁵ − 6 = 26, f(2)/σ = 1.
        let sigma_3 = 1.0 / (120.0 * PI);
        assert_eq!(QuinticSpline.value::<1>(0.0, 1.0), 66.0 / 120.0);
        assert!((QuinticSpline.value::<3>(0.0, 1.0) - 66.0 * sigma_3).abs() < 1e-16);
        assert!((QuinticSpline.value::<3>(1.0, 1.0) - 26.0 * sigma_3).abs() < 1e-16);
        assert!((QuinticSpline.value::<3>(2.0, 1.0) - sigma_3).abs() < 1e-18);
        let sigma_2 = 7.0 / (478.0 * PI);
        assert!((QuinticSpline.value::<2>(0.0, 1.0) - 66.0 * sigma_2).abs() < 1e-16);
        // f'(1)/σ = −5·2⁴ + 30 = −50, f'(2)/σ = −5.
        assert!((QuinticSpline.derivative::<3>(1.0, 1.0) + 50.0 * sigma_3).abs() < 1e-16);
        assert!((QuinticSpline.derivative::<3>(2.0, 1.0) + 5.0 * sigma_3).abs() < 1e-17);
    }

    /// The piecewise definition with jumps, as the kernel was first written.
    fn piecewise_derivative<const D: usize>(r: f64, h: f64) -> f64 {
        if r >= 3.0 * h {
            return 0.0;
        }
        let q = r * (1.0 / h);
        let t3 = (3.0 - q).max(0.0);
        let slope = if q >= 2.0 {
            -5.0 * pow4(t3)
        } else {
            let outer = -5.0 * pow4(t3) + 30.0 * pow4(2.0 - q);
            if q >= 1.0 {
                outer
            } else {
                outer - 75.0 * pow4(1.0 - q)
            }
        };
        QuinticSpline::sigma::<D>() * inverse_volume::<D>(h) / h * slope
    }

    fn piecewise_value<const D: usize>(r: f64, h: f64) -> f64 {
        if r >= 3.0 * h {
            return 0.0;
        }
        let q = r * (1.0 / h);
        let t3 = (3.0 - q).max(0.0);
        let shape = if q >= 2.0 {
            pow4(t3) * t3
        } else {
            let t2 = 2.0 - q;
            let outer = pow4(t3) * t3 - 6.0 * pow4(t2) * t2;
            if q >= 1.0 {
                outer
            } else {
                let t1 = 1.0 - q;
                outer + 15.0 * pow4(t1) * t1
            }
        };
        QuinticSpline::sigma::<D>() * inverse_volume::<D>(h) * shape
    }

    /// The branch-free selects give the bits of the piecewise definition everywhere: on a
    /// fine grid across [0, 3.5h], at the breakpoints and one ulp either side of them.
    #[test]
    fn branch_free_form_is_the_piecewise_definition_bit_for_bit() {
        fn check<const D: usize>(r: f64, h: f64) {
            let (w, dw) = (
                QuinticSpline.value::<D>(r, h),
                QuinticSpline.derivative::<D>(r, h),
            );
            assert_eq!(
                w.to_bits(),
                piecewise_value::<D>(r, h).to_bits(),
                "W({r}, {h})"
            );
            assert_eq!(
                dw.to_bits(),
                piecewise_derivative::<D>(r, h).to_bits(),
                "W'({r}, {h})"
            );
        }
        for h in [1.0, 0.01, 0.03125, 0.7] {
            let mut radii: Vec<f64> = (0..=7000).map(|k| k as f64 * 0.0005 * h).collect();
            for q in [1.0f64, 2.0, 3.0] {
                let r = q * h;
                radii.extend([
                    r,
                    f64::from_bits(r.to_bits() - 1),
                    f64::from_bits(r.to_bits() + 1),
                ]);
            }
            for r in radii {
                check::<1>(r, h);
                check::<2>(r, h);
                check::<3>(r, h);
            }
        }
    }
}
