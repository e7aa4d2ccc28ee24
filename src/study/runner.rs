//! Running the setups of a study and recording what each cost and how accurate it was.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use super::{Setup, Study, STEP_SIZE_KEYS};
use crate::norms::error_norms;
use crate::output::summary::{density_errors, kinetic_energy_error, Conservation};
use crate::scene::Scene;
use crate::scheme::Fields;

/// The outcome of one setup.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Record {
    pub index: usize,
    pub family: String,
    pub overrides: BTreeMap<String, String>,
    /// The value of the study's `x` key (the convergence abscissa), when swept.
    pub x: Option<f64>,
    pub n: usize,
    pub steps: usize,
    pub rejected_steps: usize,
    pub rhs_evals: usize,
    pub wall_s: f64,
    pub neighbour_search_s: Option<f64>,
    pub l1: Option<f64>,
    pub l2: Option<f64>,
    pub linf: Option<f64>,
    /// What L1/L2/L∞ compare with: the exact solution, or the study's reference run.
    pub error_reference: Option<String>,
    /// Taylor–Green scenes: signed relative kinetic-energy error against the exact decay.
    pub kinetic_energy_error: Option<f64>,
    /// Smallest density and pressure at the end.
    pub min_rho: Option<f64>,
    pub min_p: Option<f64>,
    /// Relative change of the totals (mass, energy); momentum: the largest absolute change of
    /// a component over the initial |momentum| + mass × (a unit speed), so that a flow at rest
    /// gets a finite number. With transmissive ends these are net in/outflows, not errors.
    pub mass_drift: Option<f64>,
    pub momentum_drift: Option<f64>,
    pub energy_drift: Option<f64>,
    /// Why the setup failed (scene error, NaN, negative density, …).
    pub error: Option<String>,
}

/// Runs one setup of the base scene, its errors against the exact solution. Failures are
/// recorded, not propagated: a study of stability limits is made of failures.
pub fn run_setup(study: &Study, index: usize, setup: &Setup) -> Record {
    run_setup_against(study, index, setup, None)
}

/// The final fields of a study's reference run (`[reference]`), or why it failed.
pub type ReferenceRun = Result<Fields, String>;

/// What identifies a reference run: its scene and arguments.
fn reference_key(setup: &Setup) -> Vec<String> {
    let mut key = vec![setup.scene.display().to_string()];
    key.extend(setup.arguments());
    key
}

/// Runs a reference setup to its end and keeps its fields.
pub fn run_reference(setup: &Setup) -> ReferenceRun {
    let scene = Scene::load(&setup.scene, &setup.arguments()).map_err(|e| e.to_string())?;
    let (mut scheme, mut x) = scene.build().map_err(|e| e.to_string())?;
    let config = scene.run_config();
    pmol_integrators::run(scheme.as_mut(), &mut x, &config, &mut ()).map_err(|e| e.to_string())?;
    Ok(scheme.fields(&x))
}

/// [`run_setup`] with its density errors against `reference` (a reference run's fields)
/// instead of the exact solution, when given.
pub fn run_setup_against(
    study: &Study,
    index: usize,
    setup: &Setup,
    reference: Option<&ReferenceRun>,
) -> Record {
    let mut record = Record {
        index,
        family: setup.family_label(&study.file.family),
        overrides: setup
            .overrides
            .iter()
            .map(|(k, _)| match k.strip_prefix('-') {
                Some(removed) => (removed.to_string(), "unset".to_string()),
                None => (k.clone(), setup.value_of(k).unwrap_or_default()),
            })
            .collect(),
        x: study.file.x.as_ref().and_then(|k| {
            let value: f64 = setup.value_of(k)?.parse().ok()?;
            Some(if STEP_SIZE_KEYS.contains(&k.as_str()) {
                1.0 / value
            } else {
                value
            })
        }),
        ..Record::default()
    };
    if let Err(e) = run_into(setup, reference, &mut record) {
        record.error = Some(e);
    }
    record
}

fn run_into(
    setup: &Setup,
    reference: Option<&ReferenceRun>,
    record: &mut Record,
) -> Result<(), String> {
    let scene = Scene::load(&setup.scene, &setup.arguments()).map_err(|e| e.to_string())?;
    let (mut scheme, mut x) = scene.build().map_err(|e| e.to_string())?;
    record.n = scheme.len();
    let initial = scheme.totals(&x);
    let config = scene.run_config();
    let stats = pmol_integrators::run(scheme.as_mut(), &mut x, &config, &mut ())
        .map_err(|e| e.to_string())?;
    record.steps = stats.steps;
    record.rejected_steps = stats.rejected_steps;
    record.rhs_evals = stats.rhs_evals;
    record.wall_s = stats.wall_s;
    record.neighbour_search_s = scheme
        .timings()
        .into_iter()
        .find(|(k, _)| k == "neighbour_search")
        .map(|(_, s)| s);
    let fields = scheme.fields(&x);
    record.min_rho = fields.rho.iter().copied().reduce(f64::min);
    record.min_p = fields.p.iter().copied().reduce(f64::min);
    let drift = Conservation::new(&initial, &scheme.totals(&x), scene.dimension);
    record.mass_drift = drift.mass.relative;
    record.energy_drift = drift.energy.relative;
    let momentum_scale = initial.momentum.iter().map(|m| m * m).sum::<f64>().sqrt() + initial.mass;
    record.momentum_drift = drift
        .momentum
        .iter()
        .map(|d| d.absolute.abs() / momentum_scale)
        .reduce(f64::max);
    record.kinetic_energy_error = kinetic_energy_error(&scene, &fields, scene.t_end);
    match reference {
        None => {
            if let Some(errors) = density_errors(&scene, &fields, scene.t_end)? {
                record.l1 = Some(errors.l1);
                record.l2 = Some(errors.l2);
                record.linf = Some(errors.linf);
                record.error_reference = Some(errors.reference);
            }
        }
        Some(Err(e)) => return Err(format!("the reference run failed: {e}")),
        Some(Ok(reference)) => {
            if reference.len() != fields.len() {
                return Err(format!(
                    "the reference run has {} rows and this setup {}: [reference] must keep \
                     the setups' resolution and particles",
                    reference.len(),
                    fields.len()
                ));
            }
            let norms = error_norms(&fields.volume, &fields.rho, &reference.rho)
                .map_err(|e| format!("density against the reference run: {e}"))?;
            record.l1 = Some(norms.l1);
            record.l2 = Some(norms.l2);
            record.linf = Some(norms.linf);
            record.error_reference = Some("the study's reference run, row by row".into());
        }
    }
    Ok(())
}

/// Runs every setup, `parallel` at a time (wall times of concurrent runs share the cores: use
/// `parallel = 1` for timing studies). `progress` is called after each setup.
pub fn run_all(study: &Study, progress: &(dyn Fn(&Record) + Sync)) -> Result<Vec<Record>, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(study.file.parallel)
        .build()
        .map_err(|e| e.to_string())?;
    // The distinct reference runs, each run once (sequentially: they are the yardstick).
    let reference_setups: Vec<Option<Setup>> = study
        .setups
        .iter()
        .map(|s| study.reference_setup(s))
        .collect();
    let mut references: Vec<(Vec<String>, ReferenceRun)> = Vec::new();
    for setup in reference_setups.iter().flatten() {
        let key = reference_key(setup);
        if !references.iter().any(|(k, _)| *k == key) {
            references.push((key, run_reference(setup)));
        }
    }
    let reference_of = |i: usize| {
        let key = reference_key(reference_setups[i].as_ref()?);
        references.iter().find(|(k, _)| *k == key).map(|(_, r)| r)
    };
    let records = pool.install(|| {
        study
            .setups
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                let r = run_setup_against(study, i, s, reference_of(i));
                progress(&r);
                r
            })
            .collect()
    });
    Ok(records)
}

/// `study.csv`: one row per setup; the override keys are columns.
pub fn to_csv(records: &[Record]) -> String {
    let mut keys: Vec<&String> = records.iter().flat_map(|r| r.overrides.keys()).collect();
    keys.sort();
    keys.dedup();
    let opt = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    let mut out = String::from("index,family");
    for k in &keys {
        out += &format!(",{k}");
    }
    out += ",n,steps,rejected_steps,rhs_evals,wall_s,neighbour_search_s,l1,l2,linf,\
             kinetic_energy_error,min_rho,min_p,mass_drift,momentum_drift,energy_drift,error\n";
    for r in records {
        out += &format!("{},\"{}\"", r.index, r.family);
        for k in &keys {
            out += &format!(",{}", r.overrides.get(*k).cloned().unwrap_or_default());
        }
        out += &format!(
            ",{},{},{},{},{:e},{},{},{},{},{},{},{},{},{},{},\"{}\"\n",
            r.n,
            r.steps,
            r.rejected_steps,
            r.rhs_evals,
            r.wall_s,
            opt(r.neighbour_search_s),
            opt(r.l1),
            opt(r.l2),
            opt(r.linf),
            opt(r.kinetic_energy_error),
            opt(r.min_rho),
            opt(r.min_p),
            opt(r.mass_drift),
            opt(r.momentum_drift),
            opt(r.energy_drift),
            r.error.clone().unwrap_or_default().replace('"', "'")
        );
    }
    out
}

/// The setups on the work–precision Pareto front: no other setup is both faster (by `cost`)
/// and more accurate (by L1). Failed setups and setups without an error norm are excluded.
pub fn pareto_front(records: &[Record], cost: impl Fn(&Record) -> f64) -> Vec<usize> {
    let mut ok: Vec<&Record> = records
        .iter()
        .filter(|r| r.error.is_none() && r.l1.is_some())
        .collect();
    ok.sort_by(|a, b| cost(a).total_cmp(&cost(b)));
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for r in ok {
        let e = r.l1.unwrap_or(f64::INFINITY);
        if e < best {
            best = e;
            front.push(r.index);
        }
    }
    front
}

/// Observed order per family: least-squares slope of log L1 against log x.
pub fn observed_orders(records: &[Record]) -> BTreeMap<String, f64> {
    let mut by_family: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for r in records {
        if let (Some(x), Some(e), None) = (r.x, r.l1, &r.error) {
            let entry = by_family.entry(r.family.clone()).or_default();
            entry.0.push(x);
            entry.1.push(e);
        }
    }
    by_family
        .into_iter()
        .filter_map(|(f, (x, e))| crate::norms::observed_order(&x, &e).ok().map(|p| (f, p)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(index: usize, wall: f64, l1: f64) -> Record {
        Record {
            index,
            wall_s: wall,
            l1: Some(l1),
            ..Record::default()
        }
    }

    #[test]
    fn pareto_front_keeps_setups_no_other_beats_in_both() {
        let records = [
            rec(0, 1.0, 1e-2),
            rec(1, 2.0, 5e-3),
            rec(2, 3.0, 8e-3),
            rec(3, 0.5, 2e-2),
            rec(4, 4.0, 1e-3),
        ];
        assert_eq!(pareto_front(&records, |r| r.wall_s), vec![3, 0, 1, 4]);
    }

    #[test]
    fn observed_order_per_family() {
        let mut records = Vec::new();
        for (i, n) in [100.0, 200.0, 400.0].iter().enumerate() {
            records.push(Record {
                index: i,
                family: "a".into(),
                x: Some(*n),
                l1: Some(3.0 / n),
                ..Record::default()
            });
            records.push(Record {
                index: 10 + i,
                family: "b".into(),
                x: Some(*n),
                l1: Some(1.0 / (n * n)),
                ..Record::default()
            });
        }
        let orders = observed_orders(&records);
        assert!((orders["a"] - 1.0).abs() < 1e-12 && (orders["b"] - 2.0).abs() < 1e-12);
    }
}
