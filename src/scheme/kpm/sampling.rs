//! Moment-matched resampling: the step that makes the projection phase conservative to
//! round-off.
//!
//! Velocities are stored component-major: with d components and n particles, component k of
//! particle i is `velocity[k·n + i]`. Below, v is the d-vector and v² = |v|².
//!
//! Velocities drawn from f* reproduce the cell's moments only statistically (errors of order
//! 1/√n). To conserve exactly, the new velocities v*ᵢ and internal energies ε*ᵢ of the n
//! particles of one cell (all of equal mass m) are mapped affinely,
//!
//! ```text
//!     vᵢ = v̄ + √λ (v*ᵢ − v̄*),     εᵢ = λ ε*ᵢ,     λ = Θ / Θ*,
//! ```
//!
//! where v̄ and Θ = Σᵢ ((vᵢ_old − v̄)²/2 + εᵢ_old) are the mean velocity and thermal energy per
//! unit particle mass of the particles *before* the collision, and v̄*, Θ* those of the draws.
//! Then Σ vᵢ = n v̄ + √λ Σ(v*ᵢ − v̄*) = n v̄, and Σ(vᵢ²/2 + εᵢ) = n v̄²/2 + λΘ* = n v̄²/2 + Θ,
//! so mass, momentum and energy of the cell are those before, up to the rounding of the sums
//! (the cross term Σ(v*ᵢ − v̄*) vanishes to round-off). This is the "moment-matching" of
//! Rjasanow & Wagner (2005, sec. 3.3) / the conservative resampling of Pullin (1979); it
//! changes the sample's spread and mean but keeps its shape (for the three-delta shape the
//! atoms move slightly, for Kaniel's the support rescales).
//!
//! Thermal energies are computed about the mean (two passes), never as E − n v̄²/2, so that a
//! cold cell does not get a negative Θ by cance/// Count, mean velocity and thermal energy per unit particle mass of a set of particles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SetMoments {
    pub count: usize,
    /// Mean of each velocity component (unused components 0).
    pub mean_velocity: [f64; 3],
    /// Σ(|vᵢ − v̄|²/2 + εᵢ).
    pub thermal: f64,
}

impl SetMoments {
    /// The moments of the particles `members` (indices into the `components`-component,
    /// component-major `velocity` and into `internal`; an empty `internal` means ε = 0), summed
    /// in the order given.
    pub fn of(
        members: impl Iterator<Item = usize> + Clone,
        velocity: &[f64],
        components: usize,
        internal: &[f64],
    ) -> Self {
        let n = velocity.len() / components;
        let mut count = 0;
        let mut sum = [0.0; 3];
        for i in members.clone() {
            count += 1;
            for (k, s) in sum.iter_mut().enumerate().take(components) {
                *s += velocity[k * n + i];
            }
        }
        if count == 0 {
            return Self::default();
        }
        let mean_velocity = sum.map(|s| s / count as f64);
        let mut thermal = 0.0;
        for i in members {
            let dv = velocity[i] - mean_velocity[0];
            let mut kinetic = 0.5 * dv * dv;
            for (k, mean) in mean_velocity.iter().enumerate().take(components).skip(1) {
                let dv = velocity[k * n + i] - mean;
                kinetic += 0.5 * dv * dv;
            }
            thermal += kinetic + internal.get(i).copied().unwrap_or(0.0);
        }
        Self {
            count,
            mean_velocity,
            thermal,
        }
    }
}

/// The affine map of the module documentation from a sample to target moments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentMatch {
    target_mean: [f64; 3],
    sample_mean: [f64; 3],
    velocity_scale: f64,
    energy_scale: f64,
}

impl MomentMatch {
    /// The map that gives `sample` the moments of `target`; `None` when the sample has no
    /// thermal energy to scale (or the counts differ, or a value is not finite).
    pub fn new(target: SetMoments, sample: SetMoments) -> Option<Self> {
        let lambda = target.thermal / sample.thermal;
        if target.count != sample.count
            || target.count == 0
            || !(sample.thermal > 0.0 && lambda.is_finite() && lambda >= 0.0)
            || !target.mean_velocity.iter().all(|u| u.is_finite())
        {
            return None;
        }
        Some(Self {
            target_mean: target.mean_velocity,
            sample_mean: sample.mean_velocity,
            velocity_scale: lambda.sqrt(),
            energy_scale: lambda,
        })
    }

    /// Velocity component k of one matched particle.
    #[inline]
    pub fn velocity(&self, k: usize, velocity: f64) -> f64 {
        self.target_mean[k] + self.velocity_scale * (velocity - self.sample_mean[k])
    }

    /// Internal energy of one matched particle.
    #[inline]
    pub fn internal(&self, internal: f64) -> f64 {
        self.energy_scale * internal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matched_sample_has_the_target_moments_to_round_off() {
        let old_v = [0.3, -1.2, 2.5, 0.9, 0.1];
        let old_e = [0.4, 0.1, 0.2, 0.3, 0.5];
        let new_v = [1.0, -0.5, 0.2, 0.7, -2.0];
        let new_e = [0.2, 0.2, 0.2, 0.2, 0.2];
        let all = 0..5;
        let target = SetMoments::of(all.clone(), &old_v, 1, &old_e);
        let sample = SetMoments::of(all, &new_v, 1, &new_e);
        let map = MomentMatch::new(target, sample).unwrap();
        let (mut p, mut e, mut p0, mut e0) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..5 {
            let (v, eps) = (map.velocity(0, new_v[i]), map.internal(new_e[i]));
            p += v;
            e += 0.5 * v * v + eps;
            p0 += old_v[i];
            e0 += 0.5 * old_v[i] * old_v[i] + old_e[i];
        }
        assert!((p - p0).abs() <= 4.0 * f64::EPSILON * e0, "{p} vs {p0}");
        assert!((e - e0).abs() <= 4.0 * f64::EPSILON * e0, "{e} vs {e0}");
    }

    #[test]
    fn no_map_without_thermal_energy_in_the_sample() {
        let v = [1.0, 1.0];
        let target = SetMoments::of(0..2, &[0.0, 2.0], 1, &[]);
        let sample = SetMoments::of(0..2, &v, 1, &[]);
        assert_eq!(sample.thermal, 0.0);
        assert!(MomentMatch::new(target, sample).is_none());
        assert!(MomentMatch::new(SetMoments::default(), SetMoments::default()).is_none());
    }

    /// Two components, stored component-major: every momentum component and the energy of
    /// the target are reproduced to round-off.
    #[test]
    fn matching_in_two_components_conserves_each_momentum_component() {
        let old = [0.3, -1.2, 2.5, 0.9, 0.1, -0.4, 0.7, 0.2, 1.1, -0.8];
        let draw = [1.0, -0.5, 0.2, -2.0, 0.6, 0.3, -0.1, 0.9, -1.4, 0.5];
        let (n, d) = (5, 2);
        let target = SetMoments::of(0..n, &old, d, &[]);
        let sample = SetMoments::of(0..n, &draw, d, &[]);
        let map = MomentMatch::new(target, sample).unwrap();
        let matched: Vec<f64> = (0..d * n).map(|j| map.velocity(j / n, draw[j])).collect();
        let after = SetMoments::of(0..n, &matched, d, &[]);
        for k in 0..d {
            assert!((after.mean_velocity[k] - target.mean_velocity[k]).abs() < 4e-16);
        }
        assert!((after.thermal - target.thermal).abs() < 8e-16 * target.thermal);
    }
}
