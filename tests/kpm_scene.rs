//! Scenes of the kinetic particle method: the shipped files build, and keys that do not fit
//! are refused by name.

use std::path::Path;

use pmol::scene::Scene;

const SOD: &str = r#"
name = "t"
dimension = 1
t_end = 0.2
seed = 7
[domain]
lo = [0.0]
hi = [1.0]
boundary = "transmissive"
[initial.riemann]
x0 = 0.5
gamma = 1.4
left  = { rho = 1.0,   u = 0.0, p = 1.0 }
right = { rho = 0.125, u = 0.0, p = 0.1 }
[scheme]
kind = "kpm"
resolution = 50
particles = 5000
[integrator]
method = "modified_euler"
cfl = 1.0
"#;

fn build(overrides: &[&str]) -> Result<(Box<dyn pmol::scheme::Scheme>, Vec<f64>), String> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene =
        Scene::from_str_with(Path::new("t.toml"), SOD, &overrides).map_err(|e| e.to_string())?;
    scene.build().map_err(|e| e.to_string())
}

#[test]
fn shipped_kpm_scenes_build_and_list_their_seed() {
    for name in [
        "sod_kpm",
        "sod_kpm_kaniel",
        "sod_kpm_three_delta",
        "sod_kpm_free_molecular",
        "sod_kpm_bgk",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
        let scene = Scene::load(&path, &[]).unwrap();
        let (scheme, x) = scene.build().unwrap();
        assert_eq!(scheme.kind(), "kpm");
        assert_eq!(x.len(), scheme.len());
        // γ = 1.4: positions, velocities and internal energies of 10⁵ particles.
        assert_eq!(x.len(), 3 * 100_000, "{name}");
        assert!(
            scheme.active_effects().contains(&"seed = 2026".to_string()),
            "{name}"
        );
        // The output rows are the 100 interpolation cells of [0, 1] (not the buffers).
        assert_eq!(scheme.fields(&x).len(), 100, "{name}");
    }
}

#[test]
fn scene_keys_reach_the_scheme() {
    let (scheme, _) = build(&[
        "scheme.equilibrium=\"three_delta\"",
        "scheme.interpolation=\"kernel\"",
        "scheme.kernel=\"wendland_c2\"",
    ])
    .unwrap();
    let effects = scheme.active_effects();
    for expected in [
        "equilibrium = three_delta",
        "interpolation = kernel (wendland_c2)",
        "seed = 7",
        "collisions = projection",
        "particles = 5000",
    ] {
        assert!(
            effects.contains(&expected.to_string()),
            "{expected} not in {effects:?}"
        );
    }
    let (scheme, _) = build(&["scheme.collisions=\"bgk\"", "physics.knudsen=0.01"]).unwrap();
    assert!(scheme
        .active_effects()
        .contains(&"knudsen = 0.01".to_string()));
}

#[test]
fn inconsistent_kpm_scenes_are_refused_by_name() {
    let cases: [(&[&str], &str); 6] = [
        (&["scheme.collisions=\"bgk\""], "physics.knudsen"),
        (&["physics.knudsen=0.1"], "knudsen does not apply"),
        (
            &["scheme.kernel=\"cubic_spline\""],
            "scheme.kernel applies to interpolation",
        ),
        (&["scheme.equilibrium=\"bgk\""], "unknown equilibrium"),
        (&["scheme.collisions=\"dsmc\""], "needs physics.knudsen"),
        (&["initial.riemann.gamma=4.0"], "gamma"),
    ];
    for (overrides, message) in cases {
        let error = build(overrides).err().unwrap_or_default();
        assert!(
            error.contains(message),
            "{overrides:?}: '{error}' lacks '{message}'"
        );
    }
}

/// `scheme.particle_dumps = true`: the scheme returns one CSV row per particle (x, the velocity
/// components, the internal energy when K > 0, the weight), `pmol run` writes
/// particles_final.csv and refuses to write into the non-empty folder again without --force.
#[test]
fn particle_dumps_on_request_and_never_over_existing_output() {
    let (scheme, x) =
        build(&["scheme.particle_dumps=true", "scheme.velocity_components=2"]).unwrap();
    let dump = scheme.particle_dump(&x).unwrap();
    let mut lines = dump.lines();
    assert_eq!(lines.next(), Some("x,v_x,v_y,internal_energy,weight"));
    assert_eq!(lines.clone().count(), 5000);
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(first[0], x[0]);
    assert_eq!(first[1], x[5000]);
    assert_eq!(first[2], x[10000]);
    let (plain, x) = build(&[]).unwrap();
    assert!(plain.particle_dump(&x).is_none());

    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("dump.toml");
    std::fs::write(
        &scene,
        SOD.replace(
            "particles = 5000",
            "particles = 2000\nparticle_dumps = true",
        )
        .replace("t_end = 0.2", "t_end = 0.02"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let args = pmol::cli::run::RunArgs {
        scene: scene.clone(),
        set: Vec::new(),
        out: Some(out.clone()),
        force: false,
    };
    pmol::cli::run::run(&args).unwrap();
    let text = std::fs::read_to_string(out.join("particles_final.csv")).unwrap();
    assert_eq!(text.lines().count(), 2001);
    let again = pmol::cli::run::run(&args).unwrap_err();
    assert!(again.contains("--force"), "{again}");
}
