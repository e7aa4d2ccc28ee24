//! `summary.json`: what a run did (work, step sizes, effects), how well it conserved mass,
//! momentum and energy, and its error against the exact solution when the scene has one.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::norms::error_norms;
use crate::scene::{AxisBoundary, Scene};
use crate::scheme::{Fields, Totals};

/// Change of one conserved total over the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Drift {
    pub initial: f64,
    pub final_value: f64,
    /// final − initial.
    pub absolute: f64,
    /// (final − initial) / |initial|; `None` when the initial total is exactly zero.
    pub relative: Option<f64>,
}

impl Drift {
    pub fn new(initial: f64, final_value: f64) -> Self {
        let absolute = final_value - initial;
        Self {
            initial,
            final_value,
            absolute,
            relative: (initial != 0.0).then(|| absolute / initial.abs()),
        }
    }
}

/// Drift of every conserved total; momentum has one entry per dimension.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Conservation {
    pub mass: Drift,
    pub momentum: Vec<Drift>,
    pub energy: Drift,
}

impl Conservation {
    pub fn new(initial: &Totals, final_totals: &Totals, dimension: usize) -> Self {
        Self {
            mass: Drift::new(initial.mass, final_totals.mass),
            momentum: (0..dimension)
                .map(|k| Drift::new(initial.momentum[k], final_totals.momentum[k]))
                .collect(),
            energy: Drift::new(initial.energy, final_totals.energy),
        }
    }
}

/// L1, L2 and L∞ norms of ρ − ρ_exact, weighted by the row volumes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DensityErrors {
    /// What the exact values are: e.g. `"exact Riemann solution, point samples"`.
    pub reference: String,
    pub l1: f64,
    pub l2: f64,
    pub linf: f64,
}

/// The contents of `summary.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    pub scene: String,
    pub scheme: String,
    pub integrator: String,
    /// Number of unknowns of the state vector.
    pub n: usize,
    /// Number of output rows (cells / particles).
    pub rows: usize,
    pub t_end: f64,
    /// Time the run reached (t_end unless it failed).
    pub t_reached: f64,
    pub steps: usize,
    pub rejected_steps: usize,
    pub rhs_evals: usize,
    pub wall_s: f64,
    pub active_effects: Vec<String>,
    /// Evaluations of each active effect's term (an undeclared effect never appears).
    pub effect_evaluations: BTreeMap<String, u64>,
    /// How often the scheme corrected the state after accepted steps, by kind
    /// (`Scheme::state_corrections`: SPH with walls, `wall_reflections`).
    pub state_corrections: BTreeMap<String, u64>,
    /// Seed of the random numbers, for schemes that use them.
    pub seed: Option<u64>,
    pub dt_min: f64,
    pub dt_max: f64,
    /// For CFL control: how many steps each constraint limited.
    pub dt_limited_by: BTreeMap<String, usize>,
    pub conservation: Option<Conservation>,
    pub density_error: Option<DensityErrors>,
    /// For the Taylor–Green vortex: signed relative error of the mean kinetic energy against
    /// the exact viscous decay (see [`kinetic_energy_error`]).
    pub kinetic_energy_error: Option<f64>,
    /// Why the run failed; `None` for a run that reached t_end.
    pub error: Option<String>,
}

/// Density errors against the exact solution, for scenes that have one: the 1D Riemann problem,
/// sampled pointwise at the row positions at time `t` (weights: the row volumes, so that L1 is
/// Σ volume·|ρ − ρ_exact(x_i)|). The exact solution holds on the infinite line, so only with
/// transmissive ends (waves leave without reflection); periodic or wall ends bring waves back.
/// `Ok(None)` for scenes without an exact reference.
pub fn density_errors(
    scene: &Scene,
    fields: &Fields,
    t: f64,
) -> Result<Option<DensityErrors>, String> {
    if t <= 0.0 {
        return Ok(None);
    }
    let (exact, reference) = match scene.initial.kind() {
        "sedov" | "noh" => {
            let exact = match scene.dimension {
                1 => radial_exact::<1>(scene, fields, t)?,
                2 => radial_exact::<2>(scene, fields, t)?,
                _ => radial_exact::<3>(scene, fields, t)?,
            };
            let name = if scene.initial.kind() == "sedov" {
                "Sedov–Taylor"
            } else {
                "Noh"
            };
            (
                exact,
                format!("exact {name} solution (crate::exact), point samples at the row positions"),
            )
        }
        "entropy_wave" => (
            fields
                .position
                .chunks(fields.dimension.max(1))
                .map(|x| {
                    scene
                        .initial
                        .exact_entropy_wave_density(x[0], t)
                        .unwrap_or(f64::NAN)
                })
                .collect(),
            "exact entropy wave ρ(x − u t, 0), point samples at the row positions".to_string(),
        ),
        _ => {
            if scene.dimension != 1 || scene.boundary[0] != AxisBoundary::Transmissive {
                return Ok(None);
            }
            let Some(solution) = scene.initial.exact_riemann() else {
                return Ok(None);
            };
            let solution = solution.map_err(|e| format!("exact Riemann solution: {e}"))?;
            let exact = fields
                .position
                .iter()
                .map(|&x| {
                    scene
                        .initial
                        .exact_density_1d(&solution, x, t)
                        .unwrap_or(f64::NAN)
                })
                .collect();
            (
                exact,
                "exact Riemann solution (Toro 2009, ch. 4), point samples at the row positions"
                    .to_string(),
            )
        }
    };
    let norms = error_norms(&fields.volume, &fields.rho, &exact).map_err(|e| e.to_string())?;
    Ok(Some(DensityErrors {
        reference,
        l1: norms.l1,
        l2: norms.l2,
        linf: norms.linf,
    }))
}

/// For scenes started from `[initial.taylor_green]`: the signed relative error
/// (KE − KE_exact)/KE_exact of the mean kinetic energy Σ V_i ρ_i |v_i|²/2 / Σ V_i at time t,
/// against the exact decay (ρU²/4) exp(−16π² ν t) with the scene's kinematic viscosity ν
/// (`crate::exact::taylor_green`; ν = 0 when the scene has no `viscosity` effect). `None` for
/// other scenes.
pub fn kinetic_energy_error(scene: &Scene, fields: &Fields, t: f64) -> Option<f64> {
    let vortex = scene
        .initial
        .taylor_green()?
        .with_kinematic_viscosity(scene.physics.viscosity.unwrap_or(0.0))
        .ok()?;
    let d = fields.dimension.max(1);
    let (mut kinetic, mut area) = (0.0, 0.0);
    for (i, v) in fields.velocity.chunks_exact(d).enumerate() {
        let speed2: f64 = v.iter().map(|c| c * c).sum();
        kinetic += 0.5 * fields.volume[i] * fields.rho[i] * speed2;
        area += fields.volume[i];
    }
    let exact = vortex.mean_kinetic_energy(t);
    Some((kinetic / area - exact) / exact)
}

/// Exact densities of the radially symmetric problems at the row positions.
fn radial_exact<const D: usize>(
    scene: &Scene,
    fields: &Fields,
    t: f64,
) -> Result<Vec<f64>, String> {
    fields
        .position
        .chunks_exact(D)
        .map(|x| {
            let x: [f64; D] = x.try_into().expect("chunks of D coordinates");
            scene
                .initial
                .exact_radial_density(&x, t)
                .unwrap_or(Ok(f64::NAN))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_drift_only_for_a_non_zero_initial_total() {
        let d = Drift::new(2.0, 2.5);
        assert_eq!((d.absolute, d.relative), (0.5, Some(0.25)));
        let d = Drift::new(0.0, 1e-14);
        assert_eq!((d.absolute, d.relative), (1e-14, None));
        let d = Drift::new(-4.0, -5.0);
        assert_eq!(d.relative, Some(-0.25));
    }
}
