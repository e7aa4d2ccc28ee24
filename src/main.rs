use clap::{Parser, Subcommand};

/// pmol: particle methods for the compressible Euler equations.
#[derive(Parser)]
#[command(name = "pmol", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List every time integrator with its measured order and stability limits.
    Integrators {
        /// Print JSON (a list of objects) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Run a scene and write final.csv, snapshots (CSV and VTK) and summary.json.
    Run {
        /// The scene file (TOML).
        scene: std::path::PathBuf,
        /// Override a scene key: --set scheme.resolution=800 (TOML value syntax).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Remove a scene key after the --set ones: --unset integrator.cfl.
        #[arg(long = "unset", value_name = "KEY.PATH")]
        unset: Vec<String>,
        /// Output folder (default out/<name>).
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Overwrite the files of a non-empty output folder.
        #[arg(long)]
        force: bool,
    },
    /// Validate a scene and explain it (effects, state layout, time step, cost) without running.
    Check {
        /// The scene file (TOML).
        scene: std::path::PathBuf,
        /// Override a scene key, as for `run`.
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Remove a scene key, as for `run`.
        #[arg(long = "unset", value_name = "KEY.PATH")]
        unset: Vec<String>,
    },
    /// Regenerate the report (paper/report.md and its figures) from runs and studies.
    Paper {
        /// Output folder (default paper).
        #[arg(long, default_value = "paper")]
        out: std::path::PathBuf,
        /// Run everything at reduced size (seconds instead of minutes).
        #[arg(long)]
        tiny: bool,
        /// Overwrite the files of a non-empty output folder.
        #[arg(long)]
        force: bool,
    },
    /// Run a study (sweeps of scene keys): study.csv, study.json, work–precision and
    /// convergence plots, and optionally the maximum stable Courant number of each setup.
    Study {
        /// The study file (TOML).
        study: std::path::PathBuf,
        /// Output folder (default out/studies/<name>).
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Overwrite the files of a non-empty output folder.
        #[arg(long)]
        force: bool,
    },
}

/// The `--set` arguments followed by the `--unset` ones, as the one ordered list scenes take.
fn with_unset(mut set: Vec<String>, unset: &[String]) -> Vec<String> {
    set.extend(
        unset
            .iter()
            .map(|k| pmol::scene::overrides::unset_argument(k)),
    );
    set
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Integrators { json } => pmol::cli::integrators::run(json),
        Command::Run {
            scene,
            set,
            unset,
            out,
            force,
        } => pmol::cli::run::run(&pmol::cli::run::RunArgs {
            scene,
            set: with_unset(set, &unset),
            out,
            force,
        }),
        Command::Check { scene, set, unset } => {
            pmol::cli::check::run(&scene, &with_unset(set, &unset))
        }
        Command::Paper { out, tiny, force } => {
            pmol::cli::paper::run(&pmol::cli::paper::PaperArgs { out, tiny, force })
        }
        Command::Study { study, out, force } => {
            pmol::cli::study::run(&pmol::cli::study::StudyArgs { study, out, force })
        }
    };
    match result {
        Ok(text) => println!("{text}"),
        Err(message) => {
            eprintln!("error: {message}");
            std::process::exit(1);
        }
    }
}
