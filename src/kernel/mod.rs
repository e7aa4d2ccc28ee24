//! Radially symmetric smoothing kernels (seed eq. 2.3):
//!
//! W(r, h) = h^{−d} f(r/h),
//!
//! normalised so that ∫_{ℝ^d} W(|x|, h) dx = 1 in each dimension d = 1, 2, 3. They are used by SPH
//! interpolation (seed eqs. 2.2, 2.6), its gradient ∇W_ij (seed eqs. 2.5, 2.7, 2.8) and by the
//! shape functions of the finite-volume particle method.
//!
//! # Convention
//! Throughout, q = r/h with the smoothing length h. Each kernel's support radius in units of h is
//! [`Kernel::support`]: 3 for the truncated [`Gaussian`] and the [`QuinticSpline`], 2 for the
//! [`CubicSpline`] and both Wendland kernels ([`WendlandC2`], [`WendlandC4`]). The Wendland kernels
//! follow the common SPH convention with support 2h, i.e. Dehnen & Aly's (2012) compact radius is
//! H = 2h.
//!
//! # Dimensions
//! `D` is a const generic. Only D = 1, 2, 3 are defined; any other `D` is rejected at compile time
//! by an inline `const { assert!(..) }` in [`per_dimension`]. The error is raised when the generic
//! function is instantiated (monomorphised), so it shows in `cargo build`/`cargo test`, not
//! necessarily in `cargo check`. This costs nothing at run time and leaves no NaN or silent zero to
//! surface later:
//!
//! ```compile_fail
//! use pmol::kernel::{CubicSpline, Kernel};
//! let _ = CubicSpline.value::<4>(0.5, 1.0);
//! ```
//!
//! ```
//! use pmol::kernel::{CubicSpline, Kernel};
//! let w = CubicSpline.value::<3>(0.0, 1.0);
//! assert!((w - 1.0 / std::f64::consts::PI).abs() < 1e-15);
//! ```
//!
//! # Preconditions
//! `r = |x − x_j| ≥ 0` and `h > 0` are the caller's responsibility: these functions sit in the
//! innermost pair loop and do not validate. A NaN `r` yields NaN (it is never mapped to 0).

mod cubic_spline;
mod gaussian;
mod quintic_spline;
mod wendland_c2;
mod wendland_c4;

pub use cubic_spline::CubicSpline;
pub use gaussian::Gaussian;
pub use quintic_spline::QuinticSpline;
pub use wendland_c2::WendlandC2;
pub use wendland_c4::WendlandC4;

use std::fmt;
use std::str::FromStr;

/// A radially symmetric smoothing kernel W(r, h) = h^{−d} f(r/h) (seed eq. 2.3).
pub trait Kernel: Copy + Send + Sync {
    /// Support radius in units of h: W(r, h) = 0 for r ≥ support()·h.
    fn support(&self) -> f64;

    /// W(r, h) in dimension D. The kernels form q = r·(1/h), so that in a pair loop at one h
    /// the reciprocal is hoisted out and no pair pays a division for q.
    fn value<const D: usize>(&self, r: f64, h: f64) -> f64;

    /// ∂W/∂r (r, h) in dimension D.
    fn derivative<const D: usize>(&self, r: f64, h: f64) -> f64;

    /// ∇_x W(|x − x_j|, h) = (∂W/∂r) dx / r, given dx = x − x_j and r = |dx|.
    ///
    /// Guard at r = 0: the analytic gradient is 0 there (every kernel here has ∂W/∂r → 0 as r → 0,
    /// and a smooth radial function has zero gradient at its centre), but the formula divides by
    /// r, so r ≤ 0 returns the zero vector instead of 0/0 = NaN. This happens for coincident
    /// particles and for the self term j = i.
    #[inline]
    fn gradient<const D: usize>(&self, dx: &[f64; D], r: f64, h: f64) -> [f64; D] {
        if r <= 0.0 {
            return [0.0; D];
        }
        let scale = self.derivative::<D>(r, h) / r;
        dx.map(|component| component * scale)
    }
}

/// Selects the per-dimension constant for D = 1, 2, 3.
///
/// Any other `D` is a compile-time error (post-monomorphisation `const` assertion), so no kernel
/// can be evaluated in an undefined dimension.
#[inline(always)]
pub const fn per_dimension<const D: usize>(one: f64, two: f64, three: f64) -> f64 {
    const {
        assert!(
            D >= 1 && D <= 3,
            "smoothing kernels are defined for D = 1, 2, 3 only"
        )
    };
    match D {
        1 => one,
        2 => two,
        _ => three,
    }
}

/// h^{−D} for D = 1, 2, 3 (compile-time checked like [`per_dimension`]).
#[inline(always)]
pub fn inverse_volume<const D: usize>(h: f64) -> f64 {
    let inverse_h = 1.0 / h;
    per_dimension::<D>(
        inverse_h,
        inverse_h * inverse_h,
        inverse_h * inverse_h * inverse_h,
    )
}

/// Run-time kernel choice with the names used in scene files; dispatches by `match`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KernelKind {
    Gaussian,
    CubicSpline,
    QuinticSpline,
    WendlandC2,
    WendlandC4,
}

/// A kernel name that is not one of [`KernelKind::ALL`]'s names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownKernel {
    pub name: String,
}

impl fmt::Display for UnknownKernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown smoothing kernel `{}`; expected one of ",
            self.name
        )?;
        for (index, kind) in KernelKind::ALL.iter().enumerate() {
            if index > 0 {
                f.write_str(", ")?;
            }
            f.write_str(kind.name())?;
        }
        Ok(())
    }
}

impl std::error::Error for UnknownKernel {}

impl KernelKind {
    /// Every kernel, in a fixed order.
    pub const ALL: [KernelKind; 5] = [
        KernelKind::Gaussian,
        KernelKind::CubicSpline,
        KernelKind::QuinticSpline,
        KernelKind::WendlandC2,
        KernelKind::WendlandC4,
    ];

    /// Parses a scene name: `gaussian`, `cubic_spline`, `quintic_spline`, `wendland_c2`,
    /// `wendland_c4` (exact, case-sensitive).
    pub fn from_name(name: &str) -> Result<Self, UnknownKernel> {
        Self::ALL
            .into_iter()
            .find(|kind| kind.name() == name)
            .ok_or_else(|| UnknownKernel {
                name: name.to_owned(),
            })
    }

    /// The scene name; `from_name(kind.name()) == Ok(kind)`.
    pub const fn name(self) -> &'static str {
        match self {
            KernelKind::Gaussian => "gaussian",
            KernelKind::CubicSpline => "cubic_spline",
            KernelKind::QuinticSpline => "quintic_spline",
            KernelKind::WendlandC2 => "wendland_c2",
            KernelKind::WendlandC4 => "wendland_c4",
        }
    }

    /// Interior points q = r/h in (0, support) where the piecewise definition of f changes.
    /// Quadrature over r should split there to stay exact on each polynomial piece.
    pub const fn breakpoints(self) -> &'static [f64] {
        match self {
            KernelKind::Gaussian => Gaussian::BREAKPOINTS,
            KernelKind::CubicSpline => CubicSpline::BREAKPOINTS,
            KernelKind::QuinticSpline => QuinticSpline::BREAKPOINTS,
            KernelKind::WendlandC2 => WendlandC2::BREAKPOINTS,
            KernelKind::WendlandC4 => WendlandC4::BREAKPOINTS,
        }
    }
}

impl fmt::Display for KernelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for KernelKind {
    type Err = UnknownKernel;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Self::from_name(name)
    }
}

impl Kernel for KernelKind {
    #[inline]
    fn support(&self) -> f64 {
        match self {
            KernelKind::Gaussian => Gaussian.support(),
            KernelKind::CubicSpline => CubicSpline.support(),
            KernelKind::QuinticSpline => QuinticSpline.support(),
            KernelKind::WendlandC2 => WendlandC2.support(),
            KernelKind::WendlandC4 => WendlandC4.support(),
        }
    }

    #[inline]
    fn value<const D: usize>(&self, r: f64, h: f64) -> f64 {
        match self {
            KernelKind::Gaussian => Gaussian.value::<D>(r, h),
            KernelKind::CubicSpline => CubicSpline.value::<D>(r, h),
            KernelKind::QuinticSpline => QuinticSpline.value::<D>(r, h),
            KernelKind::WendlandC2 => WendlandC2.value::<D>(r, h),
            KernelKind::WendlandC4 => WendlandC4.value::<D>(r, h),
        }
    }

    #[inline]
    fn derivative<const D: usize>(&self, r: f64, h: f64) -> f64 {
        match self {
            KernelKind::Gaussian => Gaussian.derivative::<D>(r, h),
            KernelKind::CubicSpline => CubicSpline.derivative::<D>(r, h),
            KernelKind::QuinticSpline => QuinticSpline.derivative::<D>(r, h),
            KernelKind::WendlandC2 => WendlandC2.derivative::<D>(r, h),
            KernelKind::WendlandC4 => WendlandC4.derivative::<D>(r, h),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Gauss–Legendre nodes and weights on [−1, 1] (Newton iteration on P_n from the Chebyshev
    /// guess; converges to round-off for the small n used here).
    fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for i in 0..n {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / derivative;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            nodes[i] = x;
            weights[i] = 2.0 / ((1.0 - x * x) * derivative * derivative);
        }
        (nodes, weights)
    }

    /// Surface measure of the unit (d−1)-sphere times r^{d−1}: 2, 2πr, 4πr².
    fn sphere_surface<const D: usize>(r: f64) -> f64 {
        match D {
            1 => 2.0,
            2 => 2.0 * PI * r,
            _ => 4.0 * PI * r * r,
        }
    }

    /// ∫ g(r) dV over ℝ^D for a radial g supported in [0, support·h], split at the kernel's
    /// breakpoints and then into `pieces` equal subintervals, 10-point Gauss–Legendre on each.
    /// For the polynomial kernels one piece per polynomial segment is exact (degree ≤ 10 < 20);
    /// the extra pieces serve the Gaussian.
    fn integrate_radial<const D: usize>(
        g: impl Fn(f64) -> f64,
        kind: KernelKind,
        h: f64,
        pieces: usize,
    ) -> f64 {
        let (nodes, weights) = gauss_legendre(10);
        let mut edges = vec![0.0];
        edges.extend(kind.breakpoints().iter().map(|q| q * h));
        edges.push(kind.support() * h);
        let mut total = 0.0;
        for segment in edges.windows(2) {
            let width = (segment[1] - segment[0]) / pieces as f64;
            for piece in 0..pieces {
                let a = segment[0] + piece as f64 * width;
                let half = 0.5 * width;
                let centre = a + half;
                for (x, w) in nodes.iter().zip(&weights) {
                    let r = centre + half * x;
                    total += half * w * g(r) * sphere_surface::<D>(r);
                }
            }
        }
        total
    }

    fn normalisation_error<const D: usize>(kind: KernelKind, h: f64) -> f64 {
        let integral = integrate_radial::<D>(|r| kind.value::<D>(r, h), kind, h, 64);
        (integral - 1.0).abs()
    }

    #[test]
    fn every_kernel_integrates_to_one_in_every_dimension() {
        let mut worst: f64 = 0.0;
        for kind in KernelKind::ALL {
            for h in [1.0, 0.37, 2.5] {
                for (d, error) in [
                    (1, normalisation_error::<1>(kind, h)),
                    (2, normalisation_error::<2>(kind, h)),
                    (3, normalisation_error::<3>(kind, h)),
                ] {
                    assert!(error < 1e-10, "{kind} d={d} h={h}: |∫W − 1| = {error:e}");
                    worst = worst.max(error);
                }
            }
        }
        eprintln!("max |∫W dV − 1| over kernels, d, h: {worst:e}");
    }

    /// Sample points x ∈ ℝ^D with 0 < |x| < support·h, kept 10⁻³h away from breakpoints and the
    /// support so a finite difference never straddles a jump (the truncated Gaussian jumps at 3h).
    fn sample_points<const D: usize>(kind: KernelKind, h: f64) -> Vec<[f64; D]> {
        let mut points = Vec::new();
        let steps = 41;
        for step in 1..steps {
            let q = kind.support() * step as f64 / steps as f64;
            let near_edge = kind
                .breakpoints()
                .iter()
                .chain(&[kind.support()])
                .any(|b| (q - b).abs() < 1e-3);
            if near_edge {
                continue;
            }
            // A direction that rotates with the step so every component is exercised.
            let mut direction = [0.0; D];
            for (axis, component) in direction.iter_mut().enumerate() {
                *component = (0.7 * step as f64 + 1.3 * axis as f64).sin() + 0.2;
            }
            let norm = direction.iter().map(|c| c * c).sum::<f64>().sqrt();
            points.push(direction.map(|c| c / norm * q * h));
        }
        points
    }

    fn gradient_fd_error<const D: usize>(kind: KernelKind, h: f64) -> f64 {
        let eps = 1e-5 * h;
        let mut worst: f64 = 0.0;
        for x in sample_points::<D>(kind, h) {
            let r = x.iter().map(|c| c * c).sum::<f64>().sqrt();
            let gradient = kind.gradient::<D>(&x, r, h);
            let scale = gradient.iter().map(|g| g * g).sum::<f64>().sqrt();
            for axis in 0..D {
                let (mut plus, mut minus) = (x, x);
                plus[axis] += eps;
                minus[axis] -= eps;
                let norm = |p: [f64; D]| p.iter().map(|c| c * c).sum::<f64>().sqrt();
                let fd = (kind.value::<D>(norm(plus), h) - kind.value::<D>(norm(minus), h))
                    / (2.0 * eps);
                worst = worst.max((gradient[axis] - fd).abs() / scale);
            }
            // The radial derivative itself against a difference in r.
            let fd_r = (kind.value::<D>(r + eps, h) - kind.value::<D>(r - eps, h)) / (2.0 * eps);
            let exact = kind.derivative::<D>(r, h);
            worst = worst.max((exact - fd_r).abs() / exact.abs());
        }
        worst
    }

    #[test]
    fn gradient_matches_central_difference_of_value() {
        let mut worst: f64 = 0.0;
        for kind in KernelKind::ALL {
            for h in [1.0, 0.3] {
                for (d, error) in [
                    (1, gradient_fd_error::<1>(kind, h)),
                    (2, gradient_fd_error::<2>(kind, h)),
                    (3, gradient_fd_error::<3>(kind, h)),
                ] {
                    assert!(error < 1e-6, "{kind} d={d} h={h}: relative error {error:e}");
                    worst = worst.max(error);
                }
            }
        }
        eprintln!("max relative |∇W − FD| / |∇W|: {worst:e}");
    }

    #[test]
    fn gradient_is_zero_at_the_centre() {
        for kind in KernelKind::ALL {
            assert_eq!(kind.gradient::<1>(&[0.0], 0.0, 1.0), [0.0]);
            assert_eq!(kind.gradient::<2>(&[0.0; 2], 0.0, 1.0), [0.0; 2]);
            assert_eq!(kind.gradient::<3>(&[0.0; 3], 0.0, 0.5), [0.0; 3]);
            // The limit r → 0 is 0 as well: no blow-up just next to the guard.
            let tiny = 1e-200;
            let g = kind.gradient::<3>(&[tiny, 0.0, 0.0], tiny, 1.0);
            assert!(g[0].abs() < 1e-190, "{kind}: {g:?}");
        }
    }

    fn check_compact_support<const D: usize>(kind: KernelKind, h: f64) {
        let edge = kind.support() * h;
        for r in [
            edge,
            edge * (1.0 + 1e-15),
            1.5 * edge,
            1e6 * edge,
            f64::INFINITY,
        ] {
            assert_eq!(kind.value::<D>(r, h), 0.0, "{kind} W({r})");
            assert_eq!(kind.derivative::<D>(r, h), 0.0, "{kind} W'({r})");
        }
        let peak = kind.value::<D>(0.0, h);
        let slope_scale = peak / h;
        let delta = 1e-9 * h;
        let mut joins: Vec<f64> = kind.breakpoints().iter().map(|q| q * h).collect();
        if kind != KernelKind::Gaussian {
            joins.push(edge);
        }
        for b in joins {
            let jump = (kind.value::<D>(b - delta, h) - kind.value::<D>(b + delta, h)).abs();
            let slope_jump =
                (kind.derivative::<D>(b - delta, h) - kind.derivative::<D>(b + delta, h)).abs();
            assert!(
                jump < 1e-7 * peak,
                "{kind} d={D}: W jumps by {jump:e} at {b}"
            );
            assert!(
                slope_jump < 1e-7 * slope_scale,
                "{kind} d={D}: W' jumps by {slope_jump:e} at {b}"
            );
        }
    }

    #[test]
    fn compact_support_and_continuity() {
        for kind in KernelKind::ALL {
            for h in [1.0, 0.7] {
                check_compact_support::<1>(kind, h);
                check_compact_support::<2>(kind, h);
                check_compact_support::<3>(kind, h);
            }
        }
    }

    /// The truncated Gaussian is the one kernel that is discontinuous at its support: W drops
    /// from C_d h^{−d} e^{−9} to 0 at r = 3h (documented in `gaussian.rs`).
    #[test]
    fn truncated_gaussian_jumps_by_its_tail_value_at_the_cut_off() {
        let h = 0.8;
        let just_inside = 3.0 * h * (1.0 - 1e-15);
        let peak = Gaussian.value::<2>(0.0, h);
        let expected = peak * (-9.0f64).exp();
        let left = Gaussian.value::<2>(just_inside, h);
        assert!(
            (left - expected).abs() < 1e-12 * expected,
            "{left} vs {expected}"
        );
        assert_eq!(Gaussian.value::<2>(3.0 * h, h), 0.0);
    }

    fn check_sign<const D: usize>(kind: KernelKind) {
        let h = 1.3;
        let samples = 2000;
        for step in 0..=samples {
            let r = (kind.support() + 0.5) * h * step as f64 / samples as f64;
            let w = kind.value::<D>(r, h);
            let dw = kind.derivative::<D>(r, h);
            assert!(w >= 0.0, "{kind} d={D}: W({r}) = {w}");
            assert!(dw <= 0.0, "{kind} d={D}: W'({r}) = {dw}");
        }
    }

    #[test]
    fn kernels_are_non_negative_and_non_increasing() {
        for kind in KernelKind::ALL {
            check_sign::<1>(kind);
            check_sign::<2>(kind);
            check_sign::<3>(kind);
        }
    }

    fn check_scaling<const D: usize>(kind: KernelKind) {
        for h in [0.1, 0.77, 3.0] {
            for step in 0..50 {
                let r = kind.support() * h * step as f64 / 50.0;
                let scale = h.powi(-(D as i32));
                // q = r·(1/h) as the kernels form it: near the support edge W ∝ (q_max − q)^k
                // amplifies the last bit of q by far more than 1e-14.
                let q = r * (1.0 / h);
                let scaled = scale * kind.value::<D>(q, 1.0);
                let direct = kind.value::<D>(r, h);
                assert!(
                    (direct - scaled).abs() <= 1e-14 * direct.abs(),
                    "{kind} d={D} h={h} r={r}: {direct} vs {scaled}"
                );
                let scaled_slope = scale / h * kind.derivative::<D>(q, 1.0);
                let direct_slope = kind.derivative::<D>(r, h);
                assert!(
                    (direct_slope - scaled_slope).abs() <= 1e-14 * direct_slope.abs(),
                    "{kind} d={D} h={h} r={r}: {direct_slope} vs {scaled_slope}"
                );
            }
        }
    }

    #[test]
    fn kernels_scale_as_h_to_the_minus_d() {
        for kind in KernelKind::ALL {
            check_scaling::<1>(kind);
            check_scaling::<2>(kind);
            check_scaling::<3>(kind);
        }
    }

    #[test]
    fn enum_dispatch_agrees_with_the_kernel_types() {
        fn same<K: Kernel>(kind: KernelKind, kernel: K) {
            assert_eq!(kind.support(), kernel.support());
            for step in 0..40 {
                let r = 0.1 * step as f64;
                assert_eq!(kind.value::<2>(r, 0.9), kernel.value::<2>(r, 0.9));
                assert_eq!(kind.derivative::<3>(r, 0.9), kernel.derivative::<3>(r, 0.9));
            }
        }
        same(KernelKind::Gaussian, Gaussian);
        same(KernelKind::CubicSpline, CubicSpline);
        same(KernelKind::QuinticSpline, QuinticSpline);
        same(KernelKind::WendlandC2, WendlandC2);
        same(KernelKind::WendlandC4, WendlandC4);
    }

    #[test]
    fn names_round_trip_and_unknown_names_are_reported() {
        for kind in KernelKind::ALL {
            assert_eq!(KernelKind::from_name(kind.name()), Ok(kind));
            assert_eq!(kind.name().parse::<KernelKind>(), Ok(kind));
        }
        let error = KernelKind::from_name("Cubic_Spline").unwrap_err();
        assert_eq!(error.name, "Cubic_Spline");
        assert_eq!(
            error.to_string(),
            "unknown smoothing kernel `Cubic_Spline`; expected one of gaussian, cubic_spline, \
             quintic_spline, wendland_c2, wendland_c4"
        );
    }

    #[test]
    fn nan_distance_propagates() {
        for kind in KernelKind::ALL {
            assert!(kind.value::<3>(f64::NAN, 1.0).is_nan(), "{kind}");
            assert!(kind.derivative::<3>(f64::NAN, 1.0).is_nan(), "{kind}");
        }
    }
}
