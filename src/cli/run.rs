//! `pmol run SCENE [--set key.path=value ...] [--unset key.path ...] [--out DIR] [--force]`: runs a scene and writes
//! `final.csv`, `final.vtk`, `snapshot_<k>.csv` / `snapshot_<k>.vtk` at the scene's output times
//! (and `particles_<k>.csv` / `particles_final.csv` when the scheme dumps particles, kpm's
//! `scheme.particle_dumps`) and `summary.json` to DIR (default `out/<name>`).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use pmol_integrators::{Observer, RunStatistics};

use crate::output::summary::{density_errors, kinetic_energy_error, Conservation, Summary};
use crate::output::{csv, vtk};
use crate::scene::Scene;
use crate::scheme::Scheme;

/// The command-line arguments of `pmol run`.
#[derive(Clone, Debug, Default)]
pub struct RunArgs {
    pub scene: PathBuf,
    pub set: Vec<String>,
    pub out: Option<PathBuf>,
    pub force: bool,
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Creates `dir`, refusing one that exists with entries in it unless `force`.
pub fn prepare_output_dir(dir: &Path, force: bool) -> Result<(), String> {
    let occupied = match std::fs::read_dir(dir) {
        Ok(mut entries) => entries.next().is_some(),
        Err(_) => false,
    };
    if occupied && !force {
        return Err(format!(
            "the output folder {} is not empty; pass --force to overwrite its files",
            dir.display()
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
}

/// Reports progress: a bar on a terminal, a log line per tenth of the run otherwise.
enum Progress {
    Bar(ProgressBar),
    Log { next_tenth: usize },
}

/// Writes snapshots at the output times and keeps the latest statistics, so that a failed run
/// can still report its work.
struct RunObserver<'a> {
    /// A second instance of the scheme, used only to turn states into fields (the driver holds
    /// the first one mutably for the whole run).
    scheme: &'a dyn Scheme,
    dir: &'a Path,
    title: String,
    t_end: f64,
    snapshots: usize,
    t: f64,
    stats: RunStatistics,
    progress: Progress,
}

impl Observer for RunObserver<'_> {
    fn output(&mut self, t: f64, x: &[f64]) -> Result<(), String> {
        if t >= self.t_end {
            return Ok(()); // the final state is written after the run as final.*
        }
        let fields = self.scheme.fields(x);
        let k = self.snapshots;
        write(
            &self.dir.join(format!("snapshot_{k}.csv")),
            &csv::to_string(&fields),
        )?;
        write(
            &self.dir.join(format!("snapshot_{k}.vtk")),
            &vtk::to_string(&fields, &self.title, t),
        )?;
        if let Some(dump) = self.scheme.particle_dump(x) {
            write(&self.dir.join(format!("particles_{k}.csv")), &dump)?;
        }
        self.snapshots += 1;
        Ok(())
    }

    fn progress(&mut self, t: f64, stats: &RunStatistics) {
        self.t = t;
        self.stats.clone_from(stats);
        let fraction = (t / self.t_end).clamp(0.0, 1.0);
        match &mut self.progress {
            Progress::Bar(bar) => {
                bar.set_position((fraction * 1000.0) as u64);
                bar.set_message(format!("t = {t:.4e}, {} steps", stats.steps));
            }
            Progress::Log { next_tenth } => {
                while *next_tenth <= 10 && fraction * 10.0 >= *next_tenth as f64 {
                    eprintln!(
                        "pmol run: t = {t:.6e} ({}%), {} steps",
                        10 * *next_tenth,
                        stats.steps
                    );
                    *next_tenth += 1;
                }
            }
        }
    }
}

/// Runs the scene; returns the text to print, or the error (after writing `summary.json` with
/// it when the failure happened during the run).
pub fn run(args: &RunArgs) -> Result<String, String> {
    let scene = Scene::load(&args.scene, &args.set).map_err(|e| e.to_string())?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    let (mut scheme, mut x) = scene.build().map_err(|e| e.to_string())?;
    let (fields_scheme, _) = scene.build().map_err(|e| e.to_string())?;
    prepare_output_dir(&dir, args.force)?;

    let initial_totals = scheme.totals(&x);
    let mut config = scene.run_config();
    config.output_times = scene.output_times.clone();
    let progress = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(1000);
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {percent:>3}% {msg} [{elapsed}]")
        {
            bar.set_style(style);
        }
        Progress::Bar(bar)
    } else {
        Progress::Log { next_tenth: 1 }
    };
    let mut observer = RunObserver {
        scheme: fields_scheme.as_ref(),
        dir: &dir,
        title: format!("pmol {}", scene.name),
        t_end: scene.t_end,
        snapshots: 0,
        t: 0.0,
        stats: RunStatistics::default(),
        progress,
    };
    let result = pmol_integrators::run(scheme.as_mut(), &mut x, &config, &mut observer);
    if let Progress::Bar(bar) = &observer.progress {
        bar.finish_and_clear();
    }

    let mut summary = Summary {
        scene: scene.name.clone(),
        scheme: scheme.kind().to_string(),
        integrator: scene.method.name().to_string(),
        n: scheme.len(),
        t_end: scene.t_end,
        active_effects: scheme.active_effects(),
        ..Summary::default()
    };
    let (stats, failure) = match result {
        Ok(stats) => (stats, None),
        Err(e) => (observer.stats.clone(), Some(e.to_string())),
    };
    summary.effect_evaluations = scheme.effect_evaluations().into_iter().collect();
    summary.state_corrections = scheme.state_corrections().into_iter().collect();
    summary.seed = scene.seed;
    summary.steps = stats.steps;
    summary.rejected_steps = stats.rejected_steps;
    summary.rhs_evals = stats.rhs_evals;
    summary.wall_s = stats.wall_s;
    summary.dt_min = stats.dt_min;
    summary.dt_max = stats.dt_max;
    summary.dt_limited_by = stats
        .dt_limited_by
        .iter()
        .map(|(k, v)| (k.to_string(), *v))
        .collect();
    let summary_path = dir.join("summary.json");
    if let Some(message) = failure {
        summary.t_reached = observer.t;
        summary.error = Some(message.clone());
        write(&summary_path, &to_json(&summary)?)?;
        return Err(format!(
            "the run failed: {message} (summary in {})",
            summary_path.display()
        ));
    }
    summary.t_reached = scene.t_end;
    let fields = scheme.fields(&x);
    summary.rows = fields.len();
    summary.conservation = Some(Conservation::new(
        &initial_totals,
        &scheme.totals(&x),
        scene.dimension,
    ));
    summary.density_error = density_errors(&scene, &fields, scene.t_end)?;
    summary.kinetic_energy_error = kinetic_energy_error(&scene, &fields, scene.t_end);
    write(&dir.join("final.csv"), &csv::to_string(&fields))?;
    write(
        &dir.join("final.vtk"),
        &vtk::to_string(&fields, &observer.title, scene.t_end),
    )?;
    if let Some(dump) = scheme.particle_dump(&x) {
        write(&dir.join("particles_final.csv"), &dump)?;
    }
    write(&summary_path, &to_json(&summary)?)?;

    let mut text = format!(
        "{}: {} steps, {} rhs evaluations, {:.3} s; output in {}",
        scene.name,
        summary.steps,
        summary.rhs_evals,
        summary.wall_s,
        dir.display()
    );
    if let Some(errors) = &summary.density_error {
        text += &format!(
            "\nL1(rho) = {:.6e}, L2 = {:.6e}, Linf = {:.6e}",
            errors.l1, errors.l2, errors.linf
        );
    }
    if let Some(error) = summary.kinetic_energy_error {
        text += &format!("\nkinetic energy error (KE - KE_exact)/KE_exact = {error:.6e}");
    }
    Ok(text)
}

fn to_json(summary: &Summary) -> Result<String, String> {
    serde_json::to_string_pretty(summary).map_err(|e| e.to_string())
}
