//! The stable step of the explicit integrators (for Courant number one; the driver multiplies
//! by the scene's `cfl`). The seed notes that the CFL condition must be modified by the
//! artificial viscosity (sec. 2, after eq. 2.11); following Monaghan (1992, sec. 10.3) and
//! Morris et al. (1997, eqs. 10–12):
//!
//! ```text
//!     cfl:      dt = min_i h_i / (c_i + 1.2 (α c_i + β max_j |h μ_ij|))
//!     force:    dt = min_i √(h_i / |a_i|)
//!     viscous:  dt = min_i h_i² / ν
//! ```
//!
//! (μ_ij as in seed eq. 2.12, without h, only approaching pairs μ_ij < 0; without artificial
//! viscosity the cfl bound is h_i/c_i). The smallest of the three is returned with its name.
//!
//! The force condition reads |a_i| from the latest right-hand side (the last stage of the
//! previous step; a right-hand side is evaluated for it only before the first one): the bound
//! is an order-of-magnitude estimate, a lag of one step changes a_i by O(dt), and evaluating
//! F at x_n only for it would cost one more evaluation per step (a fifth for RK4, a second for
//! leapfrog).

use super::SphScheme;
use crate::parallel::{reduce_ranges, ITEMS_PER_TASK};
use pmol_integrators::{SemiDiscreteSystem, StableStep};

/// min_i step(i) over `0..n`, NaN if any step is NaN; in parallel chunks for large n, the
/// same on any number of threads (a minimum, and NaN carried apart: `parallel.rs`).
fn smallest_step(n: usize, step: impl Fn(usize) -> f64 + Sync) -> f64 {
    let (smallest, nan) = reduce_ranges(
        n,
        ITEMS_PER_TASK,
        (f64::INFINITY, false),
        |range| {
            range.fold((f64::INFINITY, false), |(smallest, nan), i| {
                let dt = step(i);
                (smallest.min(dt), nan || dt.is_nan())
            })
        },
        |a, b| (a.0.min(b.0), a.1 || b.1),
    );
    if nan {
        f64::NAN
    } else {
        smallest
    }
}

impl<const D: usize> SphScheme<D> {
    pub(super) fn stable_step_at(&mut self, t: f64, x: &[f64]) -> StableStep {
        let invalid = StableStep {
            dt: f64::NAN,
            limited_by: "cfl",
        };
        if !self.evaluate_properties(x) {
            return invalid;
        }
        let av = self.config.artificial_viscosity;
        let dt_cfl = {
            let view = self.view(&self.neighbors);
            let (properties, neighbors, h) = (&self.properties, &self.neighbors, &self.h);
            smallest_step(self.moving, |i| {
                let c = properties[i].sound_speed;
                let mut signal = c;
                if let Some(av) = av {
                    let mut max_mu: f64 = 0.0;
                    for &j in neighbors.neighbors_of(i) {
                        if let Some(pair) = view.pair(x, i, j as usize) {
                            let mu = av.mu(&pair);
                            if mu < 0.0 {
                                max_mu = max_mu.max(-mu * pair.h);
                            }
                        }
                    }
                    signal = c + 1.2 * (av.alpha * c + av.beta * max_mu);
                }
                h[i] / signal
            })
        };
        if dt_cfl.is_nan() {
            return invalid;
        }
        let mut best = StableStep {
            dt: dt_cfl,
            limited_by: "cfl",
        };
        if !self.rates_evaluated {
            let mut derivative = std::mem::take(&mut self.scratch);
            self.rhs(t, x, &mut derivative);
            self.scratch = derivative;
        }
        let (rates, h) = (&self.rates, &self.h);
        let dt_force = smallest_step(rates.len(), |i| {
            let a = &rates[i].acceleration;
            let magnitude = a.iter().map(|c| c * c).sum::<f64>().sqrt();
            (h[i] / magnitude).sqrt()
        });
        if dt_force.is_nan() {
            return StableStep {
                dt: f64::NAN,
                limited_by: "force",
            };
        }
        if dt_force < best.dt {
            best = StableStep {
                dt: dt_force,
                limited_by: "force",
            };
        }
        if let Some(nu) = self.config.viscosity {
            let h_min = self.h[..self.moving]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let dt = h_min * h_min / nu;
            if dt < best.dt {
                best = StableStep {
                    dt,
                    limited_by: "viscous",
                };
            }
        }
        best
    }
}
