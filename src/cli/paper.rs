//! `pmol paper [--out DIR] [--tiny] [--force]`: regenerate the report — every table and figure
//! of `paper/report.md` — from runs and studies. No number in the report is typed by hand: each
//! comes from this command. `--tiny` runs everything at reduced size (the test of the pipeline).
//!
//! Sections: (1) the integrators and the seed's claims about them — the measured catalogue, and
//! the CFL limits of every explicit integrator on grid FV, FVPM and SPH with the verdict on the
//! seed's claim and the effect of artificial viscosity; (2) the shock tube with every scheme
//! that has a `scenes/sod_*.toml`, with profiles; (3) what accuracy costs (the work–precision
//! study); (4) the hard cases (Toro 1–5, Noh, Sedov, hydrostatic tank); (5) the stiff low-Mach
//! limit (entropy waves with FV and FVPM, Taylor–Green with SPH); (6) fluid–structure
//! interaction (pistons and the floating box).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::run::prepare_output_dir;
use crate::output::summary::density_errors;
use crate::scene::Scene;
use crate::study::runner::{observed_orders, run_all, Record};
use crate::study::{plot, stability, Study};
use pmol_integrators::catalogue::{catalogue, IntegratorInfo};

pub struct PaperArgs {
    pub out: PathBuf,
    pub tiny: bool,
    pub force: bool,
}

/// What one scene run gave.
struct SceneRun {
    name: String,
    kind: String,
    method: String,
    n: usize,
    steps: usize,
    wall_s: f64,
    l1: Option<f64>,
    error: Option<String>,
    /// The scene's end time.
    t_end: f64,
    /// 1D runs: (x, ρ) of every row at t_end, sorted by x.
    profile: Vec<(f64, f64)>,
}

fn run_scene(path: &Path, sets: &[String]) -> SceneRun {
    let mut out = SceneRun {
        name: path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        kind: String::new(),
        method: String::new(),
        n: 0,
        steps: 0,
        wall_s: 0.0,
        l1: None,
        error: None,
        t_end: f64::NAN,
        profile: Vec::new(),
    };
    let result = (|| -> Result<(), String> {
        let scene = Scene::load(path, sets).map_err(|e| e.to_string())?;
        out.kind = scene.scheme.kind.clone();
        out.method = scene.method.name().to_string();
        out.t_end = scene.t_end;
        let (mut scheme, mut x) = scene.build().map_err(|e| e.to_string())?;
        out.n = scheme.len();
        let cfg = scene.run_config();
        let stats = pmol_integrators::run(scheme.as_mut(), &mut x, &cfg, &mut ())
            .map_err(|e| e.to_string())?;
        out.steps = stats.steps;
        out.wall_s = stats.wall_s;
        let fields = scheme.fields(&x);
        out.l1 = density_errors(&scene, &fields, scene.t_end)?.map(|e| e.l1);
        if fields.dimension == 1 {
            out.profile = fields.position.iter().copied().zip(fields.rho).collect();
            out.profile.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        Ok(())
    })();
    out.error = result.err();
    out
}

/// The Sod scenes whose density profiles section 2 draws: each scheme's shipped baseline, and
/// FVPM's second-order Lagrangian variant.
const PROFILED_SOD_SCENES: [&str; 5] = [
    "sod_fv",
    "sod_sph",
    "sod_fvpm",
    "sod_fvpm_lagrangian_muscl",
    "sod_kpm",
];

/// At most this many points of a profile are drawn (kinetic runs have up to 10⁶ rows).
const PROFILE_POINTS: usize = 2000;

/// Section 2's figures: ρ(x, t_end) of every profiled scene over the exact Riemann solution of
/// `reference` (sampled on 2000 points), whole tube and zoomed on the contact and the shock.
fn sod_profile_figures(
    md: &mut String,
    figures: &Path,
    reference: &Path,
    profiles: &[SceneRun],
) -> Result<(), String> {
    let scene = Scene::load(reference, &[]).map_err(|e| e.to_string())?;
    let Some(solution) = scene.initial.exact_riemann() else {
        return Err(format!(
            "{}: no Riemann initial condition",
            reference.display()
        ));
    };
    let solution = solution.map_err(|e| format!("exact Riemann solution: {e}"))?;
    let (lo, hi, t) = (scene.lo[0], scene.hi[0], scene.t_end);
    let exact: Vec<(f64, f64)> = (0..=PROFILE_POINTS)
        .filter_map(|k| {
            let x = lo + (hi - lo) * k as f64 / PROFILE_POINTS as f64;
            scene
                .initial
                .exact_density_1d(&solution, x, t)
                .map(|r| (x, r))
        })
        .collect();
    let mut curves = vec![plot::Curve {
        label: "exact".to_string(),
        points: exact,
        style: plot::CurveStyle::Reference { shade: 0.6 },
    }];
    for (k, run) in profiles.iter().enumerate() {
        let stride = run.profile.len().div_ceil(PROFILE_POINTS).max(1);
        curves.push(plot::Curve {
            label: format!("{} ({})", run.kind, run.name),
            points: run.profile.iter().step_by(stride).copied().collect(),
            style: plot::CurveStyle::Palette(k),
        });
    }
    let title = format!("Sod's shock tube, density at t = {t}");
    for (stem, x_range) in [
        ("sod_profiles", None),
        ("sod_profiles_zoom", Some((0.55, 0.95))),
    ] {
        let axes = plot::Axes {
            x_label: "x".to_string(),
            y_label: "ρ".to_string(),
            x_range,
            y_range: x_range.map(|_| (0.1, 0.5)),
        };
        plot::line_chart(&figures.join(stem), &title, &axes, &curves)?;
    }
    let _ = writeln!(
        md,
        "![Sod density profiles](figures/sod_profiles.svg)\n\n![Sod density profiles, contact \
         and shock](figures/sod_profiles_zoom.svg)\n"
    );
    Ok(())
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.digits$e}"))
}

fn limit(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.4}"))
}

fn scenes_matching(dir: &Path, prefix: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| {
        p.extension().is_some_and(|e| e == "toml")
            && p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
    });
    files.sort();
    files
}

/// Reduced sizes for `--tiny`: resolution at most 100 (24 in 2D, 8 in 3D), and for kinetic
/// particles at most 2·10⁴, so the whole pipeline runs in seconds.
fn tiny_overrides(path: &Path, tiny: bool) -> Vec<String> {
    if !tiny {
        return Vec::new();
    }
    let Ok(scene) = Scene::load(path, &[]) else {
        return Vec::new();
    };
    let cap = match scene.dimension {
        1 => 100,
        2 => 24,
        _ => 8,
    };
    let mut sets = vec![format!(
        "scheme.resolution={}",
        scene.scheme.resolution.min(cap)
    )];
    if let Some(n) = scene.scheme_options.particles {
        sets.push(format!("scheme.particles={}", n.min(20_000)));
    }
    if scene.dimension > 1 {
        sets.push(format!("t_end={}", scene.t_end * 0.3));
        sets.push("integrator.output_times=[]".into());
    }
    sets
}

pub fn run(args: &PaperArgs) -> Result<String, String> {
    prepare_output_dir(&args.out, args.force)?;
    let figures = args.out.join("figures");
    std::fs::create_dir_all(&figures)
        .map_err(|e| format!("cannot create {}: {e}", figures.display()))?;
    let scenes = Path::new("scenes");
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Particle methods for the compressible Euler equations, measured\n"
    );
    let _ = writeln!(
        md,
        "Generated by `pmol paper{}` on the machine that ran it; every number below comes from that run. \
         The claims quoted are J. Struckmeier's (*Particle Methods in Fluid Dynamics*, 1997: `shared/seed`).\n",
        if args.tiny { " --tiny" } else { "" }
    );

    // 1. Integrators.
    let _ = writeln!(md, "## 1. Time integrators (seed eqs. 2.9–2.11)\n");
    let _ = writeln!(md, "| integrator | RHS / step | observed order | real-axis limit | imaginary-axis limit |\n|---|---|---|---|---|");
    let integrators = catalogue();
    for i in &integrators {
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3} | {} | {} |",
            i.name,
            i.rhs_per_step,
            i.observed_order,
            limit(i.real_axis_limit),
            limit(i.imag_axis_limit)
        );
    }
    let _ = writeln!(
        md,
        "\n*Claim:* the variant of modified Euler that reuses F(X_{{j−1/2}}) \"yields the same order\" — see its observed order above. \
         *Claim:* its stability \"is nearly identical to that of a more sophisticated Leapfrog or high-order Runge–Kutta scheme\" — compare its axis limits with leapfrog's and RK4's, and the Courant numbers below.\n"
    );
    cfl_section(&mut md, scenes, &integrators)?;

    // 2. Shock tube with every scheme.
    let _ = writeln!(md, "## 2. Sod's shock tube with every scheme\n");
    let _ = writeln!(
        md,
        "L1(ρ) = Σ volume·|ρ − ρ_exact(x_i)| at the scene's end time t against the exact Riemann solution (`sod_sph_pysph_setup` is PySPH 1.0b2's Sod set-up: scenes/README.md compares it with PySPH's schemes).\n"
    );
    let _ = writeln!(md, "| scene | scheme | integrator | unknowns | t | steps | wall [s] | L1(ρ) |\n|---|---|---|---|---|---|---|---|");
    // The 1D tubes: L1 is against the 1D exact solution (the planar 2D Sod of FVPM is compared
    // with its 1D profile in tests/fvpm_2d.rs).
    let mut profiles = Vec::new();
    for path in scenes_matching(scenes, "sod_") {
        if Scene::load(&path, &[]).is_ok_and(|s| s.dimension != 1) {
            continue;
        }
        let r = run_scene(&path, &tiny_overrides(&path, args.tiny));
        match &r.error {
            None => {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {} | {:.3} | {} |",
                    r.name,
                    r.kind,
                    r.method,
                    r.n,
                    r.t_end,
                    r.steps,
                    r.wall_s,
                    opt(r.l1, 3)
                );
            }
            Some(e) => {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | — | {} | — | — | failed: {} |",
                    r.name,
                    r.kind,
                    r.method,
                    r.t_end,
                    e.replace('|', "/")
                );
            }
        }
        if PROFILED_SOD_SCENES.contains(&r.name.as_str()) && r.error.is_none() {
            profiles.push(r);
        }
    }
    md.push('\n');
    sod_profile_figures(&mut md, &figures, &scenes.join("sod_fv.toml"), &profiles)?;

    // 3. What accuracy costs.
    let _ = writeln!(md, "## 3. What accuracy costs\n");
    let mut wp = Study::load(&scenes.join("studies/sod_fv_work_precision.toml"))?;
    if args.tiny {
        wp.setups.retain(|s| {
            s.value_of("scheme.resolution")
                .and_then(|v| v.parse::<usize>().ok())
                .is_some_and(|n| n <= 200)
        });
    }
    let records: Vec<Record> = run_all(&wp, &|_| {})?;
    plot::write_all(&figures, &wp.file.name, &records, wp.x_label().as_deref())?;
    let _ = writeln!(md, "![error against wall time](figures/work_precision.svg)\n\n![error against RHS evaluations](figures/work_precision_rhs.svg)\n\n![convergence](figures/convergence.svg)\n");
    let _ = writeln!(md, "| family | observed order of L1(ρ) |\n|---|---|");
    for (family, p) in observed_orders(&records) {
        let _ = writeln!(md, "| {family} | {p:.3} |");
    }
    md.push('\n');
    integrators_on_one_scheme(&mut md, scenes, &figures, args.tiny)?;

    // 4. Hard cases.
    hard_case_section(&mut md, scenes, args.tiny)?;

    // 5. The stiff low-Mach limit.
    low_mach_section(&mut md, scenes, args.tiny)?;

    // 6. Fluid–structure interaction.
    fsi_section(&mut md, scenes, args.tiny)?;

    let report = args.out.join("report.md");
    std::fs::write(&report, &md).map_err(|e| format!("cannot write {}: {e}", report.display()))?;
    Ok(format!("report written to {}", report.display()))
}

/// The time error that section 3's integrator table asks each family to reach.
const TIME_ERROR_TARGET: f64 = 1e-3;

/// Section 3, second part: every integrator on one semi-discretisation
/// (`studies/sod_sph_integrators.toml`, errors against each setup's RK4 reference run, i.e.
/// the time error alone): work–precision and convergence figures under
/// `figures/integrators/`, and per family the observed order in time and the cheapest setup
/// (in RHS evaluations) whose time error is at most [`TIME_ERROR_TARGET`]. `--tiny` keeps the
/// two largest Courant numbers and tolerances of each method.
fn integrators_on_one_scheme(
    md: &mut String,
    scenes: &Path,
    figures: &Path,
    tiny: bool,
) -> Result<(), String> {
    let name = "sod_sph_integrators";
    let mut study = Study::load(&scenes.join(format!("studies/{name}.toml")))?;
    if tiny {
        study.setups.retain(|s| {
            let cfl = s
                .value_of("integrator.cfl")
                .and_then(|v| v.parse::<f64>().ok());
            let rtol = s
                .value_of("integrator.rtol")
                .and_then(|v| v.parse::<f64>().ok());
            cfl.is_some_and(|c| c >= 0.5) || rtol.is_some_and(|r| r >= 1e-4)
        });
    }
    let records: Vec<Record> = run_all(&study, &|_| {})?;
    let dir = figures.join("integrators");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    plot::write_all(&dir, name, &records, study.x_label().as_deref())?;
    let _ = writeln!(
        md,
        "### Integrators on one semi-discretisation\n\nSPH on Sod (100 particles per unit length on the left), every explicit integrator at several Courant numbers and every adaptive one at several tolerances, with the scene's variable smoothing length and with a fixed one (`scenes/studies/{name}.toml`). The error is L1(ρ) against a reference run of the same particles and scheme (RK4 at Courant number 0.02): the time error alone, where the exact solution would show every integrator the same spatial error. The order in time is the slope against 1/cfl.\n\n![time error against wall time](figures/integrators/work_precision.svg)\n\n![time error against RHS evaluations](figures/integrators/work_precision_rhs.svg)\n\n![time error against 1/cfl](figures/integrators/convergence.svg)\n"
    );
    let orders = observed_orders(&records);
    let _ = writeln!(
        md,
        "| integrator / smoothing length | order in time | setups | cheapest with time error ≤ {TIME_ERROR_TARGET:.0e}: setting | RHS evaluations | wall [s] | time error |\n|---|---|---|---|---|---|---|"
    );
    let mut families: BTreeMap<&str, Vec<&Record>> = BTreeMap::new();
    for r in &records {
        families.entry(r.family.as_str()).or_default().push(r);
    }
    for (family, members) in &families {
        let cheapest = members
            .iter()
            .filter(|r| r.error.is_none() && r.l1.is_some_and(|e| e <= TIME_ERROR_TARGET))
            .min_by_key(|r| r.rhs_evals);
        let failed = members.iter().filter(|r| r.error.is_some()).count();
        let setups = if failed > 0 {
            format!("{} ({failed} failed)", members.len())
        } else {
            members.len().to_string()
        };
        let order = orders
            .get(*family)
            .map_or("—".to_string(), |p| format!("{p:.2}"));
        match cheapest {
            Some(r) => {
                let setting = ["integrator.cfl", "integrator.rtol"]
                    .iter()
                    .find_map(|k| {
                        r.overrides
                            .get(*k)
                            .filter(|v| v.as_str() != "unset")
                            .map(|v| format!("{k} = {v}"))
                    })
                    .unwrap_or_default();
                let _ = writeln!(
                    md,
                    "| {family} | {order} | {setups} | {setting} | {} | {:.3} | {} |",
                    r.rhs_evals,
                    r.wall_s,
                    opt(r.l1, 2)
                );
            }
            None => {
                let _ = writeln!(
                    md,
                    "| {family} | {order} | {setups} | none reached it | — | — | — |"
                );
            }
        }
    }
    md.push('\n');
    Ok(())
}

/// The CFL studies of section 1: (study file, what it runs).
const CFL_STUDIES: [(&str, &str); 4] = [
    (
        "sod_fv_cfl_limits",
        "Sod, grid FV, first-order HLLC, 100 cells",
    ),
    (
        "sod_fvpm_cfl_limits",
        "Sod, FVPM, fixed particles, van Leer, 100 particles",
    ),
    (
        "sod_sph_cfl_limits",
        "Sod, SPH, 100 per unit length, two artificial viscosities",
    ),
    (
        "taylor_green_sph_cfl_limits",
        "Taylor–Green, WCSPH, 16², t = 0.1, with and without shifting",
    ),
];

/// Two limits are "nearly identical" (the seed's words for modified Euler against leapfrog
/// and RK4) when they differ by at most this fraction of the larger: a reading of the claim,
/// stated so that the verdict can be checked.
const NEARLY_IDENTICAL: f64 = 0.25;

/// Section 1's CFL table: every setup of the [`CFL_STUDIES`] bisected on real runs
/// (`study::stability`), with the largest stable dt in time units (the Courant number × the
/// scheme's stable step at t = 0), then per study and variant the limits of the modified
/// Euler variants relative to leapfrog's and RK4's, per step and per right-hand side, and the
/// verdict on the seed's claim at [`NEARLY_IDENTICAL`]. The CFL studies are small (100 cells or
/// particles, 16²), so `--tiny` runs them at full size.
fn cfl_section(md: &mut String, scenes: &Path, catalogue: &[IntegratorInfo]) -> Result<(), String> {
    let _ = writeln!(
        md,
        "Largest stable Courant number, bisected on real runs (unstable: the run fails, or its error — L1(ρ), or |KE error| for Taylor–Green — exceeds twice that of the run at the lowest Courant number), and predicted from the linearised spectrum at t = 0 × the integrator's measured region (modes with Re λ > 0 may grow no faster than the flow). The largest stable dt is the Courant number × the scheme's stable step at t = 0:
"
    );
    let _ = writeln!(
        md,
        "| study | integrator / variant | empirical | predicted | stable step at t = 0 | largest stable dt | runs |\n|---|---|---|---|---|---|---|"
    );
    let mut verdicts = String::new();
    let mut identical = (0usize, 0usize);
    let mut viscosity: Vec<(String, String, f64)> = Vec::new();
    for (name, what) in CFL_STUDIES {
        let study = Study::load(&scenes.join(format!("studies/{name}.toml")))?;
        let Some(section) = &study.file.stability else {
            return Err(format!("studies/{name}.toml has no [stability] table"));
        };
        let records = stability::run_all(&study, section, &|_| {});
        // Variant (the family without the method) → method → (limit, RHS per step).
        let mut by_variant: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
        for r in &records {
            let dt = match (r.empirical, r.stable_dt) {
                (Some(c), Some(dt)) => Some(c * dt),
                _ => None,
            };
            let _ = writeln!(
                md,
                "| `{name}` | {} | {} | {} | {} | {} | {} |",
                r.family,
                limit(r.empirical),
                limit(r.predicted),
                opt(r.stable_dt, 3),
                opt(dt, 3),
                r.runs
            );
            let variant = r
                .family
                .split_once(" / ")
                .map_or(String::new(), |(_, v)| v.to_string());
            if let (Some(c), Some(dt)) = (r.empirical, dt) {
                by_variant
                    .entry(variant.clone())
                    .or_default()
                    .insert(r.method.clone(), c);
                if name == "sod_sph_cfl_limits" {
                    viscosity.push((r.method.clone(), variant, dt));
                }
            }
        }
        for (variant, limits) in &by_variant {
            let label = if variant.is_empty() {
                what.to_string()
            } else {
                format!("{what}, {variant}")
            };
            let mut parts = Vec::new();
            for euler in ["modified_euler", "modified_euler_reuse"] {
                let Some(&e) = limits.get(euler) else {
                    continue;
                };
                for other in ["leapfrog", "rk4"] {
                    let Some(&o) = limits.get(other) else {
                        continue;
                    };
                    let ratio = e / o;
                    let per_rhs =
                        ratio * rhs_per_step(catalogue, other) / rhs_per_step(catalogue, euler);
                    identical.1 += 1;
                    if (1.0 - ratio.min(1.0 / ratio)) <= NEARLY_IDENTICAL {
                        identical.0 += 1;
                    }
                    parts.push(format!(
                        "{euler} {ratio:.2}× {other}'s ({per_rhs:.2}× per RHS evaluation)"
                    ));
                }
            }
            if !parts.is_empty() {
                let _ = writeln!(verdicts, "- {label}: {}.", parts.join("; "));
            }
        }
    }
    md.push('\n');
    let _ = writeln!(
        md,
        "*Claim (seed, after eq. 2.11):* the stability of modified Euler \"is nearly identical to that of a more sophisticated Leapfrog or high-order Runge–Kutta scheme\". Measured limits, as a fraction of leapfrog's and RK4's (per step, and per right-hand side evaluation: modified Euler costs 2, its reuse variant 1, leapfrog 1, RK4 4):\n\n{verdicts}"
    );
    let _ = writeln!(
        md,
        "Read as \"within {:.0} % of the larger limit\", the claim holds in {} of these {} comparisons. The kinetic particle method has no row: its right-hand side is free flight (seed eq. 4.5), which every explicit integrator advances exactly, so its Courant number sets how often the projection onto the equilibrium runs — an accuracy, not a stability, limit.\n",
        100.0 * NEARLY_IDENTICAL,
        identical.0,
        identical.1
    );
    // Artificial viscosity: the same method at the two (α, β) of the SPH study, in time units.
    let mut lines = Vec::new();
    for (method, variant, dt) in &viscosity {
        for (other_method, other_variant, other_dt) in &viscosity {
            if method == other_method && variant < other_variant {
                lines.push(format!(
                    "{method} {dt:.3e} at {variant} against {other_dt:.3e} at {other_variant}"
                ));
            }
        }
    }
    if !lines.is_empty() {
        let _ = writeln!(
            md,
            "*Artificial viscosity* (seed: the CFL condition \"modified by the artificial viscosity\", eq. 2.12): SPH's stable-step estimate includes Monaghan's term, so a Courant number compares set-ups with different (α, β) only through the step it multiplies. In time units, the largest stable dt on Sod is {}.\n",
            lines.join("; ")
        );
    }
    Ok(())
}

/// Right-hand-side evaluations per step of the explicit methods, from the measured catalogue
/// (section 1's table, rounded: the fractions are the start-up evaluations).
fn rhs_per_step(catalogue: &[IntegratorInfo], method: &str) -> f64 {
    catalogue
        .iter()
        .find(|i| i.name == method)
        .map_or(f64::NAN, |i| i.rhs_per_step.round())
}

/// Section 4: the hard-case suite `studies/hard_cases.toml`, one row per scene: completed or
/// the error that stopped it, positivity, conservation drifts and L1(ρ). `--tiny` reduces
/// every scene as [`tiny_overrides`] says.
fn hard_case_section(md: &mut String, scenes: &Path, tiny: bool) -> Result<(), String> {
    let _ = writeln!(md, "## 4. Hard cases\n");
    let mut study = Study::load(&scenes.join("studies/hard_cases.toml"))?;
    for setup in &mut study.setups {
        for argument in tiny_overrides(&setup.scene, tiny) {
            if let Some((key, value)) = argument.split_once('=') {
                setup
                    .overrides
                    .push((key.to_string(), crate::scene::overrides::parse_value(value)));
            }
        }
    }
    let records = run_all(&study, &|_| {})?;
    let _ = writeln!(
        md,
        "Every scheme on the hard cases of `scenes/studies/hard_cases.toml`: Toro's tests 1–5 \
         (test 2 leaves a near-vacuum), Noh, Sedov and the hydrostatic tank. Changes of mass, \
         momentum (largest component, relative to |P₀| + M₀·1) and energy are relative to the \
         initial totals; with transmissive ends they are the net in/outflow, not a conservation \
         error (periodic and wall conservation is tested to round-off in `tests/`).\n"
    );
    let _ = writeln!(
        md,
        "| scene | scheme | unknowns | steps | completed | min ρ | min p | mass change | momentum change | energy change | L1(ρ) |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let value = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3e}"));
    for (setup, r) in study.setups.iter().zip(&records) {
        let kind = Scene::load(&setup.scene, &[])
            .map(|s| s.scheme.kind)
            .unwrap_or_default();
        let done = match &r.error {
            None => "yes".to_string(),
            Some(e) => format!("no: {}", e.replace('|', "/")),
        };
        let _ = writeln!(
            md,
            "| {} | {kind} | {} | {} | {done} | {} | {} | {} | {} | {} | {} |",
            r.family,
            r.n,
            r.steps,
            value(r.min_rho),
            value(r.min_p),
            opt(r.mass_drift, 2),
            opt(r.momentum_drift, 2),
            opt(r.energy_drift, 2),
            opt(r.l1, 3)
        );
    }
    md.push('\n');
    Ok(())
}

/// Section 6: the three fluid–structure cases of issue 7 against their exact references
/// (`crate::study::fsi`): the prescribed and the free piston at three resolutions (two with
/// `--tiny`) with their observed orders, and the floating box's draft against Archimedes (a
/// quarter of the run with `--tiny`).
fn fsi_section(md: &mut String, scenes: &Path, tiny: bool) -> Result<(), String> {
    let _ = writeln!(md, "\n## 6. Fluid–structure interaction\n");
    let _ = writeln!(
        md,
        "*Claim (seed, introduction):* particle methods \"become a real alternative, if one has \
         to handle complex geometries or fluid–structure interaction\". pmol's rigid bodies \
         (`[[bodies]]`) are unknowns of the same ODE system as the fluid: in SPH coupled through \
         boundary particles that move with them (Adami et al. 2012 wall pressure), in FVPM (1D \
         pistons) as the moving end of the gas domain, whose face flux is the force on the \
         piston.\n"
    );
    let resolutions: &[usize] = if tiny { &[50, 100] } else { &[50, 100, 200] };
    let load = |name: &str, sets: &[String]| {
        Scene::load(&scenes.join(name), sets).map_err(|e| e.to_string())
    };
    let _ = writeln!(
        md,
        "Prescribed piston (`scenes/piston_sph.toml`, `scenes/piston_fvpm.toml`): pushed at u_p \
         into gas at rest; L1(ρ) and the shock position against the exact Rankine–Hugoniot \
         solution at t_end (the FVPM scene's `resolution` counts particles on its domain \
         [0, 1.5], set here to the same spacing).\n"
    );
    let _ = writeln!(
        md,
        "| particles / unit length | SPH L1(ρ) | SPH shock position error | FVPM L1(ρ) | FVPM \
         shock position error | wall SPH / FVPM [s] |\n|---|---|---|---|---|---|"
    );
    let (mut l1s, mut l1s_fvpm) = (Vec::new(), Vec::new());
    for &n in resolutions {
        let scene = load("piston_sph.toml", &[format!("scheme.resolution={n}")])?;
        let o = crate::study::fsi::prescribed_piston(&scene)?;
        let fvpm = load(
            "piston_fvpm.toml",
            &[format!(
                "scheme.resolution={}",
                (n as f64 * (scene.hi[0] - scene.lo[0])).round()
            )],
        )?;
        let f = crate::study::fsi::prescribed_piston(&fvpm)?;
        let travelled = o.exact.shock_position(o.t) - o.exact.piston_position(0.0);
        let _ = writeln!(
            md,
            "| {n} | {:.3e} | {:.3e} (of {travelled:.3} travelled) | {:.3e} | {:.3e} | {:.2} / {:.2} |",
            o.l1, o.shock_position_error, f.l1, f.shock_position_error, o.wall_s, f.wall_s
        );
        l1s.push(o.l1);
        l1s_fvpm.push(f.l1);
    }
    let x: Vec<f64> = resolutions.iter().map(|&n| n as f64).collect();
    let order = |e: &[f64]| {
        crate::norms::observed_order(&x, e).map_or("—".to_string(), |p| format!("{p:.2}"))
    };
    let _ = writeln!(
        md,
        "\nObserved order of L1(ρ): SPH {}, FVPM {}.\n",
        order(&l1s),
        order(&l1s_fvpm)
    );
    let _ = writeln!(
        md,
        "Free piston (`scenes/free_piston_sph.toml`, `scenes/free_piston_fvpm.toml`): gas at \
         rest behind a piston of mass M, \
         vacuum ahead; the trajectory against the simple-wave ODE \
         M dU/dt = p0 (1 − (γ−1)U/(2c0))^{{2γ/(γ−1)}} (closed form, `crate::exact::piston`), \
         maximum over the outputs.\n"
    );
    let _ = writeln!(
        md,
        "| particles / unit length | SPH max abs(X − X_exact) | SPH max abs(U − U_exact) | \
         FVPM max abs(X − X_exact) | FVPM max abs(U − U_exact) |\n|---|---|---|---|---|"
    );
    let (mut ex, mut eu, mut fx, mut fu) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &n in resolutions {
        let scene = load("free_piston_sph.toml", &[format!("scheme.resolution={n}")])?;
        let (x_error, u_error) = crate::study::fsi::free_piston_trajectory_errors(&scene)?;
        let fvpm = load("free_piston_fvpm.toml", &[])?;
        let fvpm = load(
            "free_piston_fvpm.toml",
            &[format!(
                "scheme.resolution={}",
                (n as f64 * (fvpm.hi[0] - fvpm.lo[0])).round()
            )],
        )?;
        let (fx_error, fu_error) = crate::study::fsi::free_piston_trajectory_errors(&fvpm)?;
        let _ = writeln!(
            md,
            "| {n} | {x_error:.3e} | {u_error:.3e} | {fx_error:.3e} | {fu_error:.3e} |"
        );
        ex.push(x_error);
        eu.push(u_error);
        fx.push(fx_error);
        fu.push(fu_error);
    }
    let _ = writeln!(
        md,
        "\nObserved orders: SPH position {}, velocity {}; FVPM position {}, velocity {}.\n",
        order(&ex),
        order(&eu),
        order(&fx),
        order(&fu)
    );
    let sets: Vec<String> = if tiny {
        vec!["t_end=2.0".to_string()]
    } else {
        Vec::new()
    };
    let scene = load("floating_box_sph.toml", &sets)?;
    let o = crate::study::fsi::floating_box(&scene)?;
    let _ = writeln!(
        md,
        "Floating box (`scenes/floating_box_sph.toml`, Tait water under gravity, t_end = {}): \
         mean draft over the second half {:.5} (heave ±{:.1e}) against Archimedes' {:.5} for \
         Tait water ({:+.2} %) and {:.5} incompressible ({:+.2} %); the deepest fluid particle \
         inside the box is {:.2} boundary gaps deep (< 1: none entered); {:.1} s.\n",
        scene.t_end,
        o.draft,
        o.amplitude,
        o.archimedes,
        100.0 * (o.draft / o.archimedes - 1.0),
        o.archimedes_incompressible,
        100.0 * (o.draft / o.archimedes_incompressible - 1.0),
        o.deepest_in_gaps,
        o.wall_s
    );
    Ok(())
}

/// The implicit methods of the low-Mach comparison.
const IMPLICIT: [&str; 3] = ["bdf", "esdirk34", "tr_bdf2"];

/// One low-Mach comparison of section 5: the study files (their records are joined), the key
/// that sets the Mach number Ma = 1/√value (ρ = u = 1, γ p / ρ = value/… as each scene
/// documents), the error shown in each cell and the largest value `--tiny` keeps.
struct LowMachTable {
    studies: &'static [&'static str],
    mach_key: &'static str,
    error_label: &'static str,
    error: fn(&Record) -> Option<f64>,
    tiny_max: f64,
}

/// Section 5: steps, wall time and error against Mach number for every integrator of the
/// low-Mach studies (grid FV and FVPM on the entropy wave, SPH on the Taylor–Green vortex), and
/// the Mach number below which the fastest implicit method beats the fastest explicit one at
/// every measured point.
fn low_mach_section(md: &mut String, scenes: &Path, tiny: bool) -> Result<(), String> {
    let _ = writeln!(md, "\n## 5. The stiff low-Mach limit\n");
    let _ = writeln!(
        md,
        "*Claim (seed, sec. 2):* as the Mach number goes to zero the particle system becomes stiff, \
         so explicit integrators need ever smaller steps. Measured on an entropy wave carried once \
         through a periodic interval (grid FV and FVPM; the exact solution is ρ(x − t, 0)) and on \
         the weakly compressible Taylor–Green vortex (SPH; the exact kinetic energy decays like \
         exp(−16π²νt)). Explicit methods run at a fixed Courant number, adaptive ones at a \
         tolerance (see each study file). Each cell: steps / wall time [s] / error.\n"
    );
    let tables = [
        LowMachTable {
            studies: &["entropy_wave_fv_low_mach.toml"],
            mach_key: "initial.entropy_wave.p",
            error_label: "L1(ρ)",
            error: |r| r.l1,
            tiny_max: 100.0,
        },
        LowMachTable {
            studies: &["entropy_wave_fvpm_low_mach.toml"],
            mach_key: "initial.entropy_wave.p",
            error_label: "L1(ρ)",
            error: |r| r.l1,
            tiny_max: 100.0,
        },
        LowMachTable {
            studies: &[
                "taylor_green_sph_low_mach.toml",
                "taylor_green_sph_low_mach_implicit.toml",
            ],
            mach_key: "initial.taylor_green.p0",
            error_label: "relative kinetic-energy error",
            error: |r| r.kinetic_energy_error,
            tiny_max: 100.0,
        },
    ];
    for table in &tables {
        low_mach_table(md, scenes, tiny, table)?;
    }
    Ok(())
}

fn low_mach_table(
    md: &mut String,
    scenes: &Path,
    tiny: bool,
    table: &LowMachTable,
) -> Result<(), String> {
    let value = |r: &BTreeMap<String, String>| -> Option<f64> {
        r.get(table.mach_key).and_then(|v| v.parse().ok())
    };
    let mut records: Vec<Record> = Vec::new();
    let mut first_scene = String::new();
    for name in table.studies {
        let mut study = Study::load(&scenes.join("studies").join(name))?;
        if tiny {
            study.setups.retain(|s| {
                s.value_of(table.mach_key)
                    .and_then(|v| v.parse::<f64>().ok())
                    .is_some_and(|p| p <= table.tiny_max * (1.0 + 1e-9))
            });
        }
        if first_scene.is_empty() {
            first_scene = study.scenes[0].display().to_string();
        }
        records.extend(run_all(&study, &|_| {})?);
    }
    let _ = writeln!(
        md,
        "`{}` ({} unknowns, scene {}), error: {}.\n",
        table
            .studies
            .iter()
            .map(|s| format!("scenes/studies/{s}"))
            .collect::<Vec<_>>()
            .join("`, `"),
        records.first().map_or(0, |r| r.n),
        first_scene,
        table.error_label
    );
    let mut methods: Vec<String> = Vec::new();
    for r in &records {
        if !methods.contains(&r.family) {
            methods.push(r.family.clone());
        }
    }
    let mut machs: Vec<f64> = records
        .iter()
        .filter_map(|r| value(&r.overrides))
        .map(|p| 1.0 / p.sqrt())
        .collect();
    machs.sort_by(|a, b| b.total_cmp(a));
    machs.dedup_by(|a, b| (*a / *b - 1.0).abs() < 1e-9);
    let _ = writeln!(
        md,
        "| Ma | {} |\n|---|{}",
        methods.join(" | "),
        "---|".repeat(methods.len())
    );
    let at = |mach: f64, method: &str| {
        records.iter().find(|r| {
            r.family == method
                && value(&r.overrides).is_some_and(|p| (1.0 / p.sqrt() / mach - 1.0).abs() < 1e-9)
        })
    };
    let mut implicit_wins_below: Option<f64> = None;
    for &mach in &machs {
        let mut row = format!("| {mach:.3} |");
        let (mut best_explicit, mut best_implicit) = (f64::INFINITY, f64::INFINITY);
        for method in &methods {
            match at(mach, method) {
                Some(r) if r.error.is_none() => {
                    let _ = write!(
                        row,
                        " {} / {:.3} / {} |",
                        r.steps,
                        r.wall_s,
                        opt((table.error)(r), 2)
                    );
                    // A family is "method" or "method / other keys" (study::family_label).
                    let name = method.split(" / ").next().unwrap_or(method);
                    let best = if IMPLICIT.contains(&name) {
                        &mut best_implicit
                    } else {
                        &mut best_explicit
                    };
                    *best = best.min(r.wall_s);
                }
                Some(r) => {
                    let _ = write!(
                        row,
                        " failed: {} |",
                        r.error.as_deref().unwrap_or("").replace('|', "/")
                    );
                }
                None => row.push_str(" — |"),
            }
        }
        let _ = writeln!(md, "{row}");
        implicit_wins_below = if best_implicit < best_explicit {
            implicit_wins_below.or(Some(mach))
        } else {
            None
        };
    }
    let _ = match implicit_wins_below {
        Some(mach) => writeln!(
            md,
            "\nThe fastest implicit method beats the fastest explicit one in wall time at every \
             measured Ma ≤ {mach:.3} (this run's crossover; timings are single runs on a shared \
             machine).\n"
        ),
        None => writeln!(
            md,
            "\nNo crossover in the measured range: at the smallest Mach number an explicit \
             method was still as fast as every implicit one.\n"
        ),
    };
    Ok(())
}
