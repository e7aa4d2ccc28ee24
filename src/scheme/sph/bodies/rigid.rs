//! One rigid body: its degrees of freedom, its boundary particles in the body frame, and the
//! rigid-body kinematics that place them.
//!
//! A body in D dimensions has D translations and R rotations (R = 1 in 2D, the angle θ about z;
//! R = 0 in 1D, and in 3D, where rotation is not implemented and bodies only translate). Its
//! drift unknowns are (c, θ) and its velocity unknowns (V, ω), with dc/dt = V, dθ/dt = ω. A
//! boundary particle with body-frame offset r sits at, moves with and accelerates with
//!
//! ```text
//!     x = c + R(θ) r,    v = V + ω ẑ × R(θ) r,    a = A + α ẑ × R(θ) r − ω² R(θ) r .
//! ```

use std::ops::Range;

/// Rotational degrees of freedom in D dimensions (see the module documentation).
pub const fn rotations(d: usize) -> usize {
    if d == 2 {
        1
    } else {
        0
    }
}

/// How a body moves (see `crate::scene::bodies::BodyMotion`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// M dV/dt = F + M g, I dω/dt = τ, except on locked degrees of freedom.
    Free { mass: f64, inertia: f64 },
    /// V and ω stay at their initial values; the fluid's force is computed, not applied.
    Prescribed,
}

/// A rigid box-shaped body and its boundary particles.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody<const D: usize> {
    pub name: String,
    pub motion: Motion,
    /// Half edge lengths of the box, in the body frame.
    pub half_size: [f64; D],
    /// Locked degrees of freedom: translations 0..D, then the rotation (index D, 2D only).
    /// A locked one keeps its initial velocity.
    pub locked: [bool; 4],
    /// The indices of its boundary particles in the SPH particle set (frozen particles).
    pub particles: Range<usize>,
    /// Their offsets r from the centre in the body frame (θ = 0), in the same order.
    pub offsets: Vec<[f64; D]>,
    /// Depth of the first layer of boundary particles below the faces (half a lattice
    /// spacing): a fluid particle deeper than this inside the box has leaked into the body.
    pub gap: f64,
}

/// Drift (position) or velocity unknowns of one body: translation, then rotation (2D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dofs<const D: usize> {
    pub linear: [f64; D],
    pub angular: f64,
}

impl<const D: usize> Default for Dofs<D> {
    fn default() -> Self {
        Self {
            linear: [0.0; D],
            angular: 0.0,
        }
    }
}

impl<const D: usize> Dofs<D> {
    /// Reads D + R unknowns.
    pub fn read(values: &[f64]) -> Self {
        Self {
            linear: std::array::from_fn(|k| values[k]),
            angular: if rotations(D) == 1 { values[D] } else { 0.0 },
        }
    }

    /// Writes D + R unknowns.
    pub fn write(&self, values: &mut [f64]) {
        values[..D].copy_from_slice(&self.linear);
        if rotations(D) == 1 {
            values[D] = self.angular;
        }
    }
}

/// R(θ) r (the identity outside 2D).
#[inline]
pub fn rotate<const D: usize>(angle: f64, r: &[f64; D]) -> [f64; D] {
    let mut out = *r;
    if D == 2 {
        let (s, c) = angle.sin_cos();
        out[0] = c * r[0] - s * r[1];
        out[1] = s * r[0] + c * r[1];
    }
    out
}

/// ω ẑ × r (zero outside 2D).
#[inline]
pub fn cross_z<const D: usize>(omega: f64, r: &[f64; D]) -> [f64; D] {
    let mut out = [0.0; D];
    if D == 2 {
        out[0] = -omega * r[1];
        out[1] = omega * r[0];
    }
    out
}

/// The z component of r × f (zero outside 2D).
#[inline]
pub fn torque<const D: usize>(r: &[f64; D], f: &[f64; D]) -> f64 {
    if D == 2 {
        r[0] * f[1] - r[1] * f[0]
    } else {
        0.0
    }
}

impl<const D: usize> RigidBody<D> {
    /// Unknowns per body in the drift block and in the velocity block.
    pub const DOFS: usize = D + rotations(D);

    /// Position and velocity of boundary particle `k` (index into `offsets`) for the body at
    /// `position` moving with `velocity`; also its lever arm R(θ) r.
    #[inline]
    pub fn place(
        &self,
        k: usize,
        position: &Dofs<D>,
        velocity: &Dofs<D>,
    ) -> ([f64; D], [f64; D], [f64; D]) {
        let arm = rotate(position.angular, &self.offsets[k]);
        let spin = cross_z(velocity.angular, &arm);
        (
            std::array::from_fn(|a| position.linear[a] + arm[a]),
            std::array::from_fn(|a| velocity.linear[a] + spin[a]),
            arm,
        )
    }

    /// Acceleration of a boundary particle with lever arm `arm` (module documentation).
    #[inline]
    pub fn particle_acceleration(
        arm: &[f64; D],
        velocity: &Dofs<D>,
        acceleration: &Dofs<D>,
    ) -> [f64; D] {
        let tangential = cross_z(acceleration.angular, arm);
        let w2 = velocity.angular * velocity.angular;
        std::array::from_fn(|a| acceleration.linear[a] + tangential[a] - w2 * arm[a])
    }

    /// The acceleration (A, α) under the fluid force `force`, torque `torque_z` about the
    /// centre and gravity: zero for a prescribed body and on locked degrees of freedom.
    pub fn acceleration(&self, force: &[f64; D], torque_z: f64, gravity: &[f64; D]) -> Dofs<D> {
        match self.motion {
            Motion::Prescribed => Dofs::default(),
            Motion::Free { mass, inertia } => Dofs {
                linear: std::array::from_fn(|a| {
                    if self.locked[a] {
                        0.0
                    } else {
                        force[a] / mass + gravity[a]
                    }
                }),
                angular: if rotations(D) == 1 && !self.locked[D] {
                    torque_z / inertia
                } else {
                    0.0
                },
            },
        }
    }

    /// How deep the point with displacement `dx` from the centre lies inside the box (in the
    /// body frame; negative outside), for the body at angle `angle`.
    pub fn depth(&self, angle: f64, dx: &[f64; D]) -> f64 {
        let local = rotate(-angle, dx);
        (0..D)
            .map(|a| self.half_size[a] - local[a].abs())
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_velocity_is_the_time_derivative_of_the_placement() {
        let body = RigidBody::<2> {
            name: "b".into(),
            motion: Motion::Free {
                mass: 1.0,
                inertia: 1.0,
            },
            half_size: [0.5, 0.25],
            locked: [false; 4],
            particles: 0..1,
            offsets: vec![[0.3, -0.2]],
            gap: 0.01,
        };
        let at = |t: f64| Dofs {
            linear: [1.0 + 0.5 * t + 0.1 * t * t, -0.3 * t],
            angular: 0.2 + 1.5 * t - 0.4 * t * t,
        };
        let rate = |t: f64| Dofs {
            linear: [0.5 + 0.2 * t, -0.3],
            angular: 1.5 - 0.8 * t,
        };
        let accel = Dofs {
            linear: [0.2, 0.0],
            angular: -0.8,
        };
        let (t, e) = (0.7, 1e-5);
        let (x_plus, _, _) = body.place(0, &at(t + e), &rate(t + e));
        let (x_minus, _, _) = body.place(0, &at(t - e), &rate(t - e));
        let (_, v, arm) = body.place(0, &at(t), &rate(t));
        let (_, v_plus, _) = body.place(0, &at(t + e), &rate(t + e));
        let (_, v_minus, _) = body.place(0, &at(t - e), &rate(t - e));
        let a = RigidBody::<2>::particle_acceleration(&arm, &rate(t), &accel);
        for k in 0..2 {
            assert!(((x_plus[k] - x_minus[k]) / (2.0 * e) - v[k]).abs() < 1e-9);
            assert!(((v_plus[k] - v_minus[k]) / (2.0 * e) - a[k]).abs() < 1e-8);
        }
        assert!((body.depth(0.0, &[0.1, 0.0]) - 0.25).abs() < 1e-15);
        assert!(body.depth(std::f64::consts::FRAC_PI_2, &[0.4, 0.0]) < 0.0);
    }
}
