//! Boundaries of the particle method on Ω = [lo, hi].
//!
//! On a bounded domain the test functions are integrated over Ω only, so the exact row sums of
//! the geometry coefficients are Σ_j β_ij = Ψ_i(lo) − Ψ_i(hi) (`geometry.rs`): the part of
//! ∂Ω a particle "owns" is Ψ_i at the end, with outward normal ∓1, and the flux through it is
//! that of a ghost state (Toro 2009, sec. 6.3.3, as for the grid scheme):
//!
//! ```text
//!     d(V_iΦ_i)/dt ∋ − Ψ_i(lo) H(Φ_i, Φ_ghost, −1) − Ψ_i(hi) H(Φ_i, Φ_ghost, +1).
//! ```
//!
//! With fixed particles, or at walls, the ends of Ω do not move and add nothing to the volume
//! equation. With moving particles and transmissive ends, each end of Ω moves with the particle
//! nearest to it initially (Ω(t) = [lo + x_first(t) − x_first(0), hi + x_last(t) − x_last(0)],
//! the material interval for Lagrangian particles), so that particles leaving [lo, hi] never
//! uncover the domain. The Reynolds transport theorem for ∫_{Ω(t)} Ψ_i Φ then gives the flux
//! through the moving end in its own frame (speed s = ẋ of the end particle; H evaluated on the
//! states with u − s and transformed back, as for the pairs, `rhs.rs`) and the end terms of the
//! volume equation,
//!
//! ```text
//!     dV_i/dt ∋ Ψ_i(hi) s_hi − Ψ_i(lo) s_lo.
//! ```
//!
//! With a constant state the boundary terms cancel the row sums exactly, so uniform flow stays
//! uniform (also with moving ends, `tests/fvpm_scheme.rs`). The exact solution outside the
//! material interval (e.g. gas that flows in through x = 1 in Toro's test 5) is not
//! represented. On a periodic domain every particle has images one period away and there are no
//! boundary terms.

use crate::euler::Primitive;

/// The condition at both ends of the line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Boundary {
    /// Ghost = the particle's own state: H(Φ_i, Φ_i, n) = F(Φ_i)·n, zero-order extrapolation.
    Transmissive,
    /// Ghost = the particle's state with the normal velocity reversed (a slip wall at the end
    /// of Ω; the end does not move, also with moving particles).
    Wall,
    /// The line is a circle of length hi − lo.
    Periodic,
}

impl Boundary {
    pub fn name(&self) -> &'static str {
        match self {
            Self::Transmissive => "transmissive",
            Self::Wall => "wall",
            Self::Periodic => "periodic",
        }
    }

    /// The ghost state of `inside` across an end of the bounded domain.
    #[inline]
    pub fn ghost(&self, inside: &Primitive<1>) -> Primitive<1> {
        match self {
            Self::Wall => Primitive {
                velocity: [-inside.velocity[0]],
                ..*inside
            },
            Self::Transmissive | Self::Periodic => *inside,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ghosts() {
        let w = Primitive {
            rho: 2.0,
            velocity: [0.5],
            p: 3.0,
        };
        assert_eq!(Boundary::Transmissive.ghost(&w), w);
        let mirrored = Boundary::Wall.ghost(&w);
        assert_eq!(
            (mirrored.rho, mirrored.velocity, mirrored.p),
            (2.0, [-0.5], 3.0)
        );
    }
}
