//! Truncated Gaussian kernel, the seed's theoretical choice of shape function (seed eq. 2.3 and
//! the paragraph after it; Monaghan 1992 for the untruncated form).

use super::{inverse_volume, per_dimension, Kernel};

/// Cut-off radius of the truncated Gaussian in units of h.
const CUT_OFF: f64 = 3.0;

/// Gaussian f(q) = C_d exp(−q²) for q = r/h < 3, and 0 for q ≥ 3.
///
/// The untruncated kernel exp(−q²)/π^{d/2} has infinite support, so every particle would
/// interact with every other (the O(n²) issue the seed raises after eq. 2.6). It is cut at q = 3,
/// where it has fallen to e^{−9} ≈ 1.2·10⁻⁴ of its peak, and the constant C_d is recomputed so
/// that ∫W dV = 1 holds exactly for the truncated kernel. With Q = 3 and the ball B_Q ⊂ ℝ^d,
///
/// - d = 1: ∫_{B_Q} e^{−q²} dq = √π erf(Q),
/// - d = 2: ∫_{B_Q} e^{−|q|²} dq = π (1 − e^{−Q²}),
/// - d = 3: ∫_{B_Q} e^{−|q|²} dq = π^{3/2} erf(Q) − 2π Q e^{−Q²},
///
/// and C_d is the reciprocal. erf(3) = 0.9999779095030014, so C_d exceeds 1/π^{d/2} by 2.2·10⁻⁵
/// (d = 1), 1.2·10⁻⁴ (d = 2) and 4.4·10⁻⁴ (d = 3) relative. The constants below are those closed
/// forms evaluated in f64; a test recomputes them from an independent erf series.
///
/// Because of the truncation W jumps from C_d h^{−d} e^{−9} to 0 at r = 3h; ∂W/∂r has the
/// matching jump. This is the price of keeping the seed's shape unmodified; choose a compactly
/// supported spline or Wendland kernel where a smooth cut-off matters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Gaussian;

impl Gaussian {
    /// No interior breakpoints: one analytic piece on [0, 3).
    pub const BREAKPOINTS: &'static [f64] = &[];

    /// C_1 = 1 / (√π erf 3).
    pub const NORMALISATION_1D: f64 = 0.5642020470513833;
    /// C_2 = 1 / (π (1 − e^{−9})).
    pub const NORMALISATION_2D: f64 = 0.3183491735929349;
    /// C_3 = 1 / (π^{3/2} erf 3 − 6π e^{−9}).
    pub const NORMALISATION_3D: f64 = 0.17966614821808718;

    #[inline(always)]
    fn normalisation<const D: usize>() -> f64 {
        per_dimension::<D>(
            Self::NORMALISATION_1D,
            Self::NORMALISATION_2D,
            Self::NORMALISATION_3D,
        )
    }
}

impl Kernel for Gaussian {
    #[inline]
    fn support(&self) -> f64 {
        CUT_OFF
    }

    #[inline]
    fn value<const D: usize>(&self, r: f64, h: f64) -> f64 {
        if r >= CUT_OFF * h {
            return 0.0;
        }
        let q = r * (1.0 / h);
        Self::normalisation::<D>() * inverse_volume::<D>(h) * (-q * q).exp()
    }

    #[inline]
    fn derivative<const D: usize>(&self, r: f64, h: f64) -> f64 {
        if r >= CUT_OFF * h {
            return 0.0;
        }
        let q = r * (1.0 / h);
        -2.0 * q * Self::normalisation::<D>() * inverse_volume::<D>(h) / h * (-q * q).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// erf(x) = 1 − erfc(x) with erfc from its continued fraction (Abramowitz & Stegun 7.1.14),
    /// √π e^{x²} erfc(x) = 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + 2/(x + …))))), evaluated
    /// backwards from a depth at which it has converged to round-off for x = 3. erfc(3) ≈ 2·10⁻⁵,
    /// so its relative rounding error barely touches erf(3).
    fn erf_by_continued_fraction(x: f64) -> f64 {
        let mut tail = x;
        for k in (1..=200).rev() {
            tail = x + 0.5 * k as f64 / tail;
        }
        1.0 - (-x * x).exp() / (PI.sqrt() * tail)
    }

    #[test]
    fn normalisation_constants_match_the_closed_forms() {
        let erf3 = erf_by_continued_fraction(3.0);
        assert!(
            (erf3 - 0.9999779095030014).abs() <= f64::EPSILON / 2.0,
            "erf(3) = {erf3}"
        );
        let tail = (-9.0f64).exp();
        let closed_form = [
            1.0 / (PI.sqrt() * erf3),
            1.0 / (PI * (1.0 - tail)),
            1.0 / (PI.powf(1.5) * erf3 - 2.0 * PI * 3.0 * tail),
        ];
        let stored = [
            Gaussian::NORMALISATION_1D,
            Gaussian::NORMALISATION_2D,
            Gaussian::NORMALISATION_3D,
        ];
        for (exact, constant) in closed_form.iter().zip(stored) {
            assert!(
                (exact - constant).abs() <= 4e-16 * exact,
                "{exact} vs {constant}"
            );
        }
    }

    #[test]
    fn peak_is_the_normalisation_constant() {
        let h = 0.5;
        assert_eq!(
            Gaussian.value::<1>(0.0, h),
            Gaussian::NORMALISATION_1D * 2.0
        );
        assert_eq!(
            Gaussian.value::<2>(0.0, h),
            Gaussian::NORMALISATION_2D * 4.0
        );
        assert_eq!(
            Gaussian.value::<3>(0.0, h),
            Gaussian::NORMALISATION_3D * 8.0
        );
    }
}
