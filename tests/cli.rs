//! `pmol run` and `pmol check` through the built binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use pmol::euler::{IdealGas, Primitive};
use pmol::exact::riemann::RiemannProblem;
use pmol::scene::Scene;

fn pmol(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pmol"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the pmol binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn sod_scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes/sod_fv.toml")
        .display()
        .to_string()
}

fn run_sod(out: &Path, extra: &[&str]) -> Output {
    let out = out.display().to_string();
    let mut args = vec![
        "run",
        "scenes/sod_fv.toml",
        "--set",
        "scheme.resolution=100",
        "--out",
        &out,
    ];
    args.extend(extra);
    pmol(&args)
}

fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The rows of a CSV file as numbers, after checking its header.
fn read_csv(path: &Path, header: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header));
    lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn run_writes_every_output_and_the_summary_error_matches_a_direct_computation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sod");
    let output = run_sod(&out, &[]);
    assert!(output.status.success(), "{}", stderr(&output));
    // stderr is not a terminal here: plain log lines, no bar.
    assert!(stderr(&output).contains("pmol run: t = 2.000000e-1 (100%)"));
    for file in [
        "final.csv",
        "final.vtk",
        "snapshot_0.csv",
        "snapshot_0.vtk",
        "summary.json",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let rows = read_csv(&out.join("final.csv"), "x,volume,rho,vx,p,e");
    assert_eq!(rows.len(), 100);
    let snapshot = read_csv(&out.join("snapshot_0.csv"), "x,volume,rho,vx,p,e");
    assert_eq!(snapshot.len(), 100);
    let vtk = std::fs::read_to_string(out.join("snapshot_0.vtk")).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version 3.0\npmol sod_fv t=0.1\nASCII\nDATASET POLYDATA\nPOINTS 100 double\n"));

    // L1 = Σ volume·|ρ − ρ_exact(x_i)| with the exact Sod solution at t = 0.2.
    let gas = IdealGas::new(1.4);
    let state = |rho, p| Primitive {
        rho,
        velocity: [0.0],
        p,
    };
    let exact = RiemannProblem::new(state(1.0, 1.0), state(0.125, 0.1), gas)
        .solve()
        .unwrap();
    let l1: f64 = rows
        .iter()
        .map(|r| r[1] * (r[2] - exact.sample((r[0] - 0.5) / 0.2).rho).abs())
        .sum();
    let summary = read_json(&out.join("summary.json"));
    let reported = summary["density_error"]["l1"].as_f64().unwrap();
    assert!((reported - l1).abs() <= 1e-12 * l1, "{reported} vs {l1}");
    // First-order HLLC on 100 cells is coarser than on 400 (≤ 9e-3 there), but converges.
    assert!(l1 > 9.0e-3 && l1 < 3.0e-2, "{l1}");

    assert_eq!(summary["scheme"], "fv");
    assert_eq!(summary["integrator"], "rk4");
    assert_eq!(summary["n"], 300);
    assert_eq!(summary["rejected_steps"], 0);
    let steps = summary["steps"].as_u64().unwrap();
    assert_eq!(summary["rhs_evals"].as_u64().unwrap(), 4 * steps);
    assert_eq!(summary["dt_limited_by"]["cfl"].as_u64().unwrap(), steps);
    assert!(summary["dt_min"].as_f64().unwrap() <= summary["dt_max"].as_f64().unwrap());
    let scene = Scene::load(Path::new(&sod_scene()), &[]).unwrap();
    let (scheme, _) = scene.build().unwrap();
    assert_eq!(
        summary["active_effects"],
        serde_json::json!(scheme.active_effects())
    );
    // Transmissive ends: the momentum gains (p_L − p_R)·t = 0.9 · 0.2 through the ends (mass and
    // energy move only by the first-order numerical tails reaching the ends, ~1e-10 here).
    let conservation = &summary["conservation"];
    let momentum = conservation["momentum"][0]["absolute"].as_f64().unwrap();
    assert!((momentum - 0.18).abs() < 1e-6, "{momentum}");
    assert!(conservation["momentum"][0]["relative"].is_null());
    assert!(summary["error"].is_null());
}

#[test]
fn periodic_sod_conserves_mass_momentum_and_energy_to_round_off() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("periodic");
    let output = run_sod(&out, &["--set", "domain.boundary=periodic"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let conservation = &read_json(&out.join("summary.json"))["conservation"];
    for quantity in ["mass", "energy"] {
        let relative = conservation[quantity]["relative"].as_f64().unwrap();
        assert!(relative.abs() < 1e-14, "{quantity}: {relative}");
    }
    let momentum = conservation["momentum"][0]["absolute"].as_f64().unwrap();
    assert!(momentum.abs() < 1e-14, "momentum: {momentum}");
    // Waves wrap around: the exact Riemann solution of the infinite line is no reference.
    assert!(read_json(&out.join("summary.json"))["density_error"].is_null());
}

#[test]
fn a_non_empty_output_folder_needs_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("occupied");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "keep").unwrap();
    let refused = run_sod(&out, &[]);
    assert!(!refused.status.success());
    let message = stderr(&refused);
    assert!(message.contains(&out.display().to_string()), "{message}");
    assert!(message.contains("--force"), "{message}");
    assert!(!out.join("summary.json").exists());

    let forced = run_sod(&out, &["--force"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert!(out.join("summary.json").is_file());
    assert!(
        out.join("notes.txt").is_file(),
        "--force overwrites, it does not clear"
    );
}

#[test]
fn a_failed_run_writes_its_summary_and_exits_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    // A fixed dt ten times the stable step (Courant number ≈ 10) drives the state non-physical.
    let text = std::fs::read_to_string(sod_scene())
        .unwrap()
        .replace("cfl = 0.5", "dt = 0.02");
    let scene = dir.path().join("unstable.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.path().join("out");
    let output = pmol(&[
        "run",
        &scene.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(!output.status.success());
    assert!(!stderr(&output).contains("panicked"), "{}", stderr(&output));
    let summary = read_json(&out.join("summary.json"));
    let error = summary["error"].as_str().unwrap();
    assert!(
        error.contains("density") || error.contains("pressure") || error.contains("non-finite"),
        "{error}"
    );
    assert!(summary["t_reached"].as_f64().unwrap() < 0.2);
    assert!(!out.join("final.csv").exists());
}

#[test]
fn invalid_scenes_exit_non_zero_with_the_message_and_no_panic() {
    let cases: &[(&[&str], &str)] = &[
        (&["--set", "scheme.colour=red"], "unknown field `colour`"),
        (&["--set", "dimension=5"], "dimension = 5 must be 1, 2 or 3"),
        (
            &["--set", "physics.viscosity.nu=0.1"],
            "scheme 'fv' does not support the effect 'viscosity'",
        ),
        (
            &["--set", "scheme.kind=lbm"],
            "unknown scheme 'lbm'; expected one of: fv, sph, fvpm, kpm",
        ),
        (
            &["--unset", "integrator.cfll"],
            "--unset integrator.cfll: there is no 'integrator.cfll' to unset",
        ),
        (
            &["--set", "integrator.rtol=1e-6"],
            "rtol/atol cannot be combined with cfl or dt",
        ),
    ];
    for command in ["run", "check"] {
        for (sets, expected) in cases {
            let mut args = vec![command, "scenes/sod_fv.toml"];
            args.extend(*sets);
            let output = pmol(&args);
            assert_eq!(output.status.code(), Some(1), "{args:?}");
            let message = stderr(&output);
            assert!(message.contains(expected), "{args:?}: {message}");
            assert!(message.contains("scenes/sod_fv.toml") || message.contains("scheme '"));
            assert!(!message.contains("panicked"), "{message}");
        }
    }
}

#[test]
fn check_explains_the_layout_step_and_cost() {
    let output = pmol(&[
        "check",
        "scenes/sod_fv.toml",
        "--set",
        "scheme.resolution=200",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    let scene = Scene::load(
        Path::new(&sod_scene()),
        &["scheme.resolution=200".to_string()],
    )
    .unwrap();
    let (scheme, _) = scene.build().unwrap();
    for (field, size) in scheme.state_layout() {
        let line = format!("  {field:<16} {size}");
        assert!(text.contains(&line), "missing {line:?} in\n{text}");
    }
    let effects = format!("active effects: {}", scheme.active_effects().join(", "));
    assert!(text.contains(&effects), "missing {effects:?} in\n{text}");
    for expected in [
        "state layout (600 unknowns):",
        "dt = cfl 0.5 × stable step",
        "(limited by cfl)",
        "estimated cost: 600 unknowns × ",
    ] {
        assert!(text.contains(expected), "missing {expected:?} in\n{text}");
    }
    // Stable step at t = 0: Δx / max(|u| + c) = (1/200) / √1.4 (the left state has c = √1.4),
    // so ⌈0.2 / (0.5 · Δt)⌉ = ⌈80 √1.4⌉ = 95 steps.
    assert!(text.contains("× 95 steps"), "{text}");
}

#[test]
fn unset_removes_a_key_of_the_scene_so_another_can_replace_it() {
    // sod_fv.toml steps at cfl = 0.5 with rk4; an adaptive method needs rtol in place of cfl.
    let output = pmol(&[
        "check",
        "scenes/sod_fv.toml",
        "--set",
        "integrator.method=tsit45",
        "--set",
        "integrator.rtol=1e-6",
        "--unset",
        "integrator.cfl",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(text.contains("rtol"), "{text}");
    assert!(!text.contains("cfl 0.5"), "{text}");
}

#[test]
fn every_shipped_scene_passes_check() {
    let scenes: Vec<PathBuf> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
    assert!(scenes.len() >= 5, "{scenes:?}");
    for scene in scenes {
        let output = pmol(&["check", &scene.display().to_string()]);
        assert!(
            output.status.success(),
            "{}: {}",
            scene.display(),
            stderr(&output)
        );
        assert!(stdout(&output).contains("state layout"));
    }
}

/// An SPH gas sloshing in a closed box (`scenes/closed_box_2d_sph.toml`): summary.json
/// counts the evaluations of each declared effect (and no other) and the wall reflections
/// (`src/scheme/sph/walls.rs`), the same as the library reports for the same run.
#[test]
fn the_sph_summary_counts_declared_effects_and_wall_reflections() {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/closed_box_2d_sph.toml");
    let out = dir.path().join("out");
    let output = pmol(&[
        "run",
        &scene_path.display().to_string(),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let summary = read_json(&out.join("summary.json"));

    let scene = Scene::load(&scene_path, &[]).unwrap();
    let (mut scheme, mut x) = scene.build().unwrap();
    pmol_integrators::run(&mut *scheme, &mut x, &scene.run_config(), &mut ()).unwrap();
    let reflections = summary["state_corrections"]["wall_reflections"]
        .as_u64()
        .unwrap();
    eprintln!("closed box: {reflections} wall reflections");
    assert!(reflections > 0);
    assert_eq!(
        summary["state_corrections"],
        serde_json::json!(scheme
            .state_corrections()
            .into_iter()
            .collect::<std::collections::BTreeMap<_, _>>())
    );
    let effects = summary["effect_evaluations"].as_object().unwrap();
    let names: Vec<&str> = effects.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "artificial_viscosity",
            "pressure_force",
            "summation_density",
            "thermal_energy"
        ]
    );
    let rhs_evals = summary["rhs_evals"].as_u64().unwrap();
    for (name, count) in effects {
        // Every right-hand side, plus the one the first stable-step estimate evaluates.
        assert_eq!(count.as_u64().unwrap(), rhs_evals + 1, "{name}");
    }
}
