//! Particle sets: equal-mass particles with their prescribed initial state, and the lattices
//! scenes start from. Particles `moving..` are frozen buffer particles: they keep their initial
//! state and serve as the neighbours that make a transmissive end look like an unbounded
//! medium. They drift with their prescribed velocity (dx/dt = v, dv/dt = dρ/dt = du/dt = 0,
//! [`drift_frozen`]): a buffer of an inflow or outflow state (Toro tests 1, 4, 5, Noh) then
//! moves with the fluid next to it instead of opening a void between itself and the fluid.
//! Wall particles have zero velocity and stay put.

use super::rhs::Layout;
use crate::euler::Primitive;

/// Sets dx/dt = v for the frozen particles `moving..` of the state x (their velocity is
/// constant, so a buffer moves ballistically: exactly the pre-shock motion of Noh's cold
/// inflow, and the uniform translation of a constant inflow or outflow state).
pub fn drift_frozen(layout: Layout, moving: usize, x: &[f64], dxdt: &mut [f64]) {
    let d = layout.dimension;
    let v = layout.velocities();
    dxdt[moving * d..v].copy_from_slice(&x[v + moving * d..2 * v]);
}

/// Equal-mass particles with prescribed ρ, v, p; particles `moving..len()` are frozen.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleSet<const D: usize> {
    pub mass: f64,
    pub positions: Vec<[f64; D]>,
    pub velocities: Vec<[f64; D]>,
    pub densities: Vec<f64>,
    pub pressures: Vec<f64>,
    pub moving: usize,
}

impl<const D: usize> ParticleSet<D> {
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    fn push(&mut self, x: [f64; D], w: &Primitive<D>) {
        self.positions.push(x);
        self.velocities.push(w.velocity);
        self.densities.push(w.rho);
        self.pressures.push(w.p);
    }

    fn empty(mass: f64) -> Self {
        Self {
            mass,
            positions: Vec::new(),
            velocities: Vec::new(),
            densities: Vec::new(),
            pressures: Vec::new(),
            moving: 0,
        }
    }

    /// A 1D Riemann problem on [lo, hi] split at x0 with equal-mass particles: spacing
    /// Δx_L = 1/`per_unit_length` in the left state, m = ρ_L Δx_L, and Δx_R = m/ρ_R on the right
    /// (so the particle density follows the mass density). The lattices start half a spacing
    /// from x0 on each side. Frozen buffer particles continue each lattice for `buffer_width`
    /// beyond lo and hi (the transmissive ends).
    pub fn riemann_1d(
        lo: f64,
        hi: f64,
        x0: f64,
        left: Primitive<D>,
        right: Primitive<D>,
        per_unit_length: usize,
        buffer_width: f64,
    ) -> Self {
        let dx_left = 1.0 / per_unit_length as f64;
        let mass = left.rho * dx_left;
        let dx_right = mass / right.rho;
        let mut set = Self::empty(mass);
        let at = |x: f64| std::array::from_fn(|k| if k == 0 { x } else { 0.0 });
        let left_points = |limit: f64| {
            (0..)
                .map(move |k| x0 - (k as f64 + 0.5) * dx_left)
                .take_while(move |&x| x >= limit)
        };
        let right_points = |limit: f64| {
            (0..)
                .map(move |k| x0 + (k as f64 + 0.5) * dx_right)
                .take_while(move |&x| x <= limit)
        };
        let mut real: Vec<f64> = left_points(lo).collect();
        real.reverse();
        let real_left = real.len();
        real.extend(right_points(hi));
        for (index, &x) in real.iter().enumerate() {
            set.push(at(x), if index < real_left { &left } else { &right });
        }
        set.moving = set.len();
        for x in left_points(lo - buffer_width).filter(|&x| x < lo) {
            set.push(at(x), &left);
        }
        for x in right_points(hi + buffer_width).filter(|&x| x > hi) {
            set.push(at(x), &right);
        }
        set
    }

    /// A Cartesian lattice of round(L_k · `per_unit_length`) (at least 1) particles per axis,
    /// at the centres of equal cells, with the state `initial(x)`; m = ρ(first point) × cell
    /// volume, so `initial` must have uniform density for equal masses to be right. On axes with
    /// `buffer[k]` the lattice is continued for `buffer_width` beyond both ends with frozen
    /// particles.
    pub fn lattice(
        lo: [f64; D],
        hi: [f64; D],
        per_unit_length: usize,
        buffer: [bool; D],
        buffer_width: f64,
        initial: impl Fn(&[f64; D]) -> Primitive<D>,
    ) -> Self {
        let counts: [usize; D] = std::array::from_fn(|k| {
            (((hi[k] - lo[k]) * per_unit_length as f64).round() as usize).max(1)
        });
        let spacing: [f64; D] = std::array::from_fn(|k| (hi[k] - lo[k]) / counts[k] as f64);
        let extra: [i64; D] = std::array::from_fn(|k| {
            if buffer[k] {
                (buffer_width / spacing[k]).ceil() as i64
            } else {
                0
            }
        });
        let volume: f64 = spacing.iter().product();
        let mass = initial(&lo).rho * volume;
        let mut set = Self::empty(mass);
        let mut frozen = Vec::new();
        let total: usize = (0..D).map(|k| counts[k] + 2 * extra[k] as usize).product();
        for flat in 0..total {
            let mut rest = flat;
            let mut x = [0.0; D];
            let mut inside = true;
            for k in 0..D {
                let width = counts[k] + 2 * extra[k] as usize;
                let index = (rest % width) as i64 - extra[k];
                rest /= width;
                inside &= index >= 0 && index < counts[k] as i64;
                x[k] = lo[k] + (index as f64 + 0.5) * spacing[k];
            }
            if inside {
                set.push(x, &initial(&x));
            } else {
                frozen.push(x);
            }
        }
        set.moving = set.len();
        for x in frozen {
            set.push(x, &initial(&x));
        }
        set
    }
}

impl<const D: usize> ParticleSet<D> {
    /// Keeps the moving particles for which `keep(x)` holds (all frozen ones stay): a partial
    /// fill of a lattice (`scheme.fluid_box`), whose wall layers still line the whole box.
    pub fn retain_moving(&mut self, keep: impl Fn(&[f64; D]) -> bool) {
        let kept: Vec<usize> = (0..self.len())
            .filter(|&i| i >= self.moving || keep(&self.positions[i]))
            .collect();
        self.moving = kept.iter().filter(|&&i| i < self.moving).count();
        self.positions = kept.iter().map(|&i| self.positions[i]).collect();
        self.velocities = kept.iter().map(|&i| self.velocities[i]).collect();
        self.densities = kept.iter().map(|&i| self.densities[i]).collect();
        self.pressures = kept.iter().map(|&i| self.pressures[i]).collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn riemann_lattice_has_equal_masses_matching_both_densities() {
        let left = Primitive {
            rho: 1.0,
            velocity: [0.0],
            p: 1.0,
        };
        let right = Primitive {
            rho: 0.125,
            velocity: [0.0],
            p: 0.1,
        };
        let set = ParticleSet::riemann_1d(0.0, 1.0, 0.5, left, right, 400, 0.1);
        assert_eq!(set.mass, 1.0 / 400.0);
        let real = &set.positions[..set.moving];
        let left_count = real.iter().filter(|x| x[0] < 0.5).count();
        let right_count = real.len() - left_count;
        assert_eq!((left_count, right_count), (200, 25));
        // Total real mass equals ∫ρ dx = 0.5 + 0.0625.
        assert!((set.mass * set.moving as f64 - 0.5625).abs() < 1e-14);
        assert!(set.positions[set.moving..]
            .iter()
            .all(|x| x[0] < 0.0 || x[0] > 1.0));
        assert_eq!(set.len() - set.moving, 40 + 5);
    }

    #[test]
    fn retain_moving_keeps_the_frozen_layers() {
        let w = |_: &[f64; 2]| Primitive {
            rho: 1.0,
            velocity: [0.0; 2],
            p: 1.0,
        };
        let mut set = ParticleSet::lattice([0.0; 2], [1.0, 1.0], 10, [true; 2], 0.2, w);
        let frozen = set.len() - set.moving;
        set.retain_moving(|x| x[0] < 0.3 && x[1] < 0.5);
        assert_eq!(set.moving, 15);
        assert_eq!(set.len() - set.moving, frozen);
        assert!(set.positions[..15].iter().all(|x| x[0] < 0.3 && x[1] < 0.5));
    }

    #[test]
    fn lattice_buffers_only_on_requested_axes() {
        let w = |_: &[f64; 2]| Primitive {
            rho: 2.0,
            velocity: [0.0; 2],
            p: 1.0,
        };
        let set = ParticleSet::lattice([0.0; 2], [1.0, 0.5], 10, [true, false], 0.25, w);
        assert_eq!(set.moving, 50);
        assert_eq!(set.len(), (10 + 6) * 5);
        assert!((set.mass - 2.0 * 0.01).abs() < 1e-15);
    }
}
