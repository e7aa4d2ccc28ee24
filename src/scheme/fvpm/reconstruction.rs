//! Second-order (MUSCL) states on particles: piecewise-linear primitive variables with the
//! shared TVD limiters of [`crate::reconstruction`] (van Leer 1979; Toro 2009, sec. 13.4),
//! extended to the irregular, moving particle lattice of one dimension.
//!
//! Sort the particles by position, x_{(0)} < x_{(1)} < …; for the particle of rank k with its
//! lower and upper neighbours in that order, the one-sided divided differences are
//!
//! ```text
//!     d⁻ = (w_k − w_{k−1}) / (x_k − x_{k−1}),    d⁺ = (w_{k+1} − w_k) / (x_{k+1} − x_k),
//! ```
//!
//! per component of w = (ρ, u, p), the limited slope is s_k = [`Limiter::limited_slope`](d⁻, d⁺)
//! (the limiter is homogeneous of degree one, so it applies to divided differences as it does
//! to differences on a uniform grid), and the particle carries two face states,
//!
//! ```text
//!     w_k^lower = w_k − ½ s_k (x_k − x_{k−1}),    w_k^upper = w_k + ½ s_k (x_{k+1} − x_k):
//! ```
//!
//! the values at the midpoints towards its neighbours. Every shared limiter has
//! |s| ≤ 2 min(|d⁻|, |d⁺|), so a face state lies between w_k and the neighbour on that side.
//! On a uniform lattice this is exactly [`Reconstruction::face_states`].
//!
//! A pair (i, j) with n_ij = sign β_ij = +1 (j above i) uses H(w_i^upper, w_j^lower, +1), with
//! n_ij = −1 H(w_i^lower, w_j^upper, −1); the pair (j, i) then evaluates the same Riemann
//! problem with the opposite normal, so the scheme stays conservative. A smooth kernel couples a
//! particle to more than its nearest neighbours; every pair uses the face states towards its
//! side (the extrapolation never goes beyond the midpoint to the nearest neighbour, which
//! keeps the limiter's bound). A uniform state reconstructs to itself, so free-stream
//! preservation is unaffected.
//!
//! Ends of a bounded domain: the lowest and the highest particle get a zero slope (first order
//! next to the boundary, as a transmissive ghost gives for the grid scheme). Periodic domains
//! wrap the order, with minimum-image distances. A face state with ρ ≤ 0 or p ≤ 0 drops the
//! particle to first order, as in [`Reconstruction::face_states`].

use crate::euler::Primitive;
use crate::reconstruction::{Limiter, Reconstruction};

/// Face states towards the lower and the upper neighbour of every particle (module
/// documentation), into `lower` and `upper`. `order` is scratch (the particles sorted by
/// position); `period` is the length of a periodic line, `None` on a bounded one. Allocates
/// only when the number of particles grows.
pub(crate) fn particle_face_states(
    reconstruction: Reconstruction,
    positions: &[f64],
    primitives: &[Primitive<1>],
    period: Option<f64>,
    order: &mut Vec<u32>,
    lower: &mut Vec<Primitive<1>>,
    upper: &mut Vec<Primitive<1>>,
) {
    lower.clear();
    upper.clear();
    lower.extend_from_slice(primitives);
    upper.extend_from_slice(primitives);
    let Reconstruction::Muscl(limiter) = reconstruction else {
        return;
    };
    let n = positions.len();
    if n < 3 {
        return;
    }
    order.clear();
    order.extend(0..n as u32);
    order.sort_unstable_by(|&a, &b| {
        positions[a as usize]
            .total_cmp(&positions[b as usize])
            .then(a.cmp(&b))
    });
    for rank in 0..n {
        let (below, above) = match period {
            Some(_) => ((rank + n - 1) % n, (rank + 1) % n),
            None if rank == 0 || rank == n - 1 => continue,
            None => (rank - 1, rank + 1),
        };
        let (m, k, p) = (
            order[below] as usize,
            order[rank] as usize,
            order[above] as usize,
        );
        let mut gap_below = positions[k] - positions[m];
        let mut gap_above = positions[p] - positions[k];
        if let Some(length) = period {
            gap_below = gap_below.rem_euclid(length);
            gap_above = gap_above.rem_euclid(length);
        }
        // Coincident particles: no slope can be formed (and none is needed).
        if !(gap_below > 0.0 && gap_above > 0.0) {
            continue;
        }
        let faces = linear_faces(
            limiter,
            [&primitives[m], &primitives[k], &primitives[p]],
            gap_below,
            gap_above,
        );
        if let Some((down, up)) = faces {
            lower[k] = down;
            upper[k] = up;
        }
    }
}

/// The two face states of the centre of `[minus, centre, plus]` at distances `gap_below`,
/// `gap_above` from its neighbours; `None` if one of them has ρ ≤ 0 or p ≤ 0.
#[inline]
fn linear_faces(
    limiter: Limiter,
    [minus, centre, plus]: [&Primitive<1>; 3],
    gap_below: f64,
    gap_above: f64,
) -> Option<(Primitive<1>, Primitive<1>)> {
    let slope =
        |m: f64, c: f64, p: f64| limiter.limited_slope((c - m) / gap_below, (p - c) / gap_above);
    let s_rho = slope(minus.rho, centre.rho, plus.rho);
    let s_u = slope(minus.velocity[0], centre.velocity[0], plus.velocity[0]);
    let s_p = slope(minus.p, centre.p, plus.p);
    let at = |distance: f64| Primitive {
        rho: centre.rho + s_rho * distance,
        velocity: [centre.velocity[0] + s_u * distance],
        p: centre.p + s_p * distance,
    };
    let (down, up) = (at(-0.5 * gap_below), at(0.5 * gap_above));
    let physical = |w: &Primitive<1>| w.rho > 0.0 && w.p > 0.0;
    (physical(&down) && physical(&up)).then_some((down, up))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(rho: f64, u: f64, p: f64) -> Primitive<1> {
        Primitive {
            rho,
            velocity: [u],
            p,
        }
    }

    #[test]
    fn uniform_lattice_matches_the_grid_reconstruction() {
        let positions = [0.05, 0.15, 0.25, 0.35];
        let states = [
            w(1.0, 0.0, 1.0),
            w(0.8, 0.1, 0.7),
            w(0.5, 0.3, 0.6),
            w(0.45, 0.2, 0.2),
        ];
        let muscl = Reconstruction::Muscl(Limiter::VanLeer);
        let (mut order, mut lower, mut upper) = (Vec::new(), Vec::new(), Vec::new());
        particle_face_states(
            muscl, &positions, &states, None, &mut order, &mut lower, &mut upper,
        );
        for k in 1..3 {
            let grid = muscl.face_states(&states[k - 1], &states[k], &states[k + 1]);
            for (a, b) in [(lower[k], grid.lower), (upper[k], grid.upper)] {
                assert!((a.rho - b.rho).abs() < 1e-15);
                assert!((a.velocity[0] - b.velocity[0]).abs() < 1e-15);
                assert!((a.p - b.p).abs() < 1e-15);
            }
        }
        assert_eq!((lower[0], upper[3]), (states[0], states[3]));
    }

    #[test]
    fn irregular_lattice_reproduces_a_linear_profile_and_unsorted_input_is_sorted() {
        // A linear profile has d⁻ = d⁺, so every limiter returns the exact slope 2.
        let positions = [0.3, 0.0, 0.1, 0.55];
        let states: Vec<_> = positions
            .iter()
            .map(|&x| w(1.0 + 2.0 * x, 0.0, 1.0))
            .collect();
        let (mut order, mut lower, mut upper) = (Vec::new(), Vec::new(), Vec::new());
        particle_face_states(
            Reconstruction::Muscl(Limiter::Minmod),
            &positions,
            &states,
            None,
            &mut order,
            &mut lower,
            &mut upper,
        );
        // Particle 2 (x = 0.1) sits between 0.0 and 0.3; particle 0 (x = 0.3) between 0.1, 0.55.
        assert!((lower[2].rho - (1.0 + 2.0 * 0.05)).abs() < 1e-15);
        assert!((upper[2].rho - (1.0 + 2.0 * 0.2)).abs() < 1e-15);
        assert!((upper[0].rho - (1.0 + 2.0 * 0.425)).abs() < 1e-15);
        assert_eq!(lower[1], states[1]);
    }
}
