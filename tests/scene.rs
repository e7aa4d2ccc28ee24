//! Reading, overriding and validating scenes (the library side of `pmol run` / `pmol check`).

use std::path::Path;

use pmol::scene::{Scene, SceneError};

const SOD: &str = r#"
name = "sod"
dimension = 1
t_end = 0.2

[domain]
lo = [0.0]
hi = [1.0]
boundary = "transmissive"

[initial.riemann]
x0 = 0.5
gamma = 1.4
left  = { rho = 1.0,   u = 0.0, p = 1.0 }
right = { rho = 0.125, u = 0.0, p = 0.1 }

[physics]
eos = "ideal_gas"

[scheme]
kind = "fv"
resolution = 400
flux = "hllc"
reconstruction = "first_order"

[integrator]
method = "rk4"
cfl = 0.5
"#;

const PATH: &str = "studies/my_sod.toml";

fn load(text: &str, sets: &[&str]) -> Result<Scene, SceneError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::from_str_with(Path::new(PATH), text, &sets)
}

fn error(sets: &[&str]) -> String {
    match load(SOD, sets) {
        Ok(_) => panic!("{sets:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_reference_scene_is_valid() {
    let scene = load(SOD, &[]).unwrap();
    assert_eq!(scene.name, "sod");
    assert_eq!(scene.grid_cells(), vec![400]);
    assert_eq!(
        scene.declared_effects(),
        vec!["inviscid_flux", "eos = ideal_gas"]
    );
}

#[test]
fn an_unknown_key_in_the_file_is_named_with_the_file() {
    let text = SOD.replace("resolution = 400", "resolution = 400\ncolour = \"red\"");
    let message = load(&text, &[]).unwrap_err().to_string();
    assert!(message.starts_with(PATH), "{message}");
    assert!(message.contains("colour"), "{message}");
}

#[test]
fn an_unknown_key_set_on_the_command_line_is_named_with_the_file() {
    let message = error(&["scheme.colour=red"]);
    assert!(message.starts_with(PATH), "{message}");
    assert!(message.contains("colour"), "{message}");
    let message = error(&["physics.viscosity.mu=0.1"]);
    assert!(message.contains("mu"), "{message}");
}

#[test]
fn max_order_caps_bdf_and_reaches_the_run() {
    let text = SOD.replace("cfl = 0.5", "rtol = 1e-6");
    let bdf = ["integrator.method=bdf"];
    let scene = load(&text, &[bdf[0], "integrator.max_order=2"]).unwrap();
    assert_eq!(scene.bdf_max_order, Some(2));
    assert_eq!(scene.run_config().bdf_max_order, Some(2));
    assert_eq!(load(&text, &bdf).unwrap().run_config().bdf_max_order, None);
    for (order, message) in [(0, "= 0 must be 1 to 5"), (6, "= 6 must be 1 to 5")] {
        let set = format!("integrator.max_order={order}");
        let error = load(&text, &[bdf[0], &set]).unwrap_err().to_string();
        assert!(error.contains(message), "{error}");
    }
    let error = load(
        &text,
        &["integrator.method=esdirk34", "integrator.max_order=2"],
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("integrator.max_order applies to bdf only, not to esdirk34"),
        "{error}"
    );
}

#[test]
fn set_overrides_resolution_and_method() {
    // A value of the wrong type reaches deserialisation and is refused there.
    let message = error(&["integrator.cfl=[]"]);
    assert!(message.starts_with(PATH), "{message}");
    let text = SOD.replace("cfl = 0.5", "rtol = 1e-6");
    let scene = load(
        &text,
        &["scheme.resolution=800", "integrator.method=\"bdf\""],
    )
    .unwrap();
    assert_eq!(scene.scheme.resolution, 800);
    assert_eq!(scene.grid_cells(), vec![800]);
    assert_eq!(scene.method.name(), "bdf");
    // Bare words fall back to strings.
    let scene = load(&text, &["integrator.method=tr_bdf2"]).unwrap();
    assert_eq!(scene.method.name(), "tr_bdf2");
    let (scheme, x) = load(SOD, &["scheme.resolution=800"])
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(x.len(), 3 * 800);
    assert_eq!(scheme.len(), 3 * 800);
}

#[test]
fn each_invalid_value_gets_a_message_naming_it() {
    let cases: &[(&[&str], &str)] = &[
        (&["dimension=4"], "dimension = 4 must be 1, 2 or 3"),
        (&["dimension=0"], "dimension = 0 must be 1, 2 or 3"),
        (
            &["domain.lo=[0.0, 0.0]"],
            "domain.lo has 2 entries; dimension = 1 needs 1",
        ),
        (&["domain.hi=[1.0, 1.0]"], "domain.hi has 2 entries"),
        (
            &["domain.hi=[0.0]"],
            "hi = 0 must be finite and greater than lo = 0",
        ),
        (
            &["domain.boundary=\"open\""],
            "unknown boundary 'open'; expected one of: transmissive, wall, periodic",
        ),
        (
            &["initial.riemann.left.rho=0.0"],
            "initial.riemann.left.rho = 0 must be positive",
        ),
        (
            &["initial.riemann.right.rho=-1.0"],
            "initial.riemann.right.rho = -1 must be positive",
        ),
        (
            &["initial.riemann.right.p=-0.1"],
            "initial.riemann.right.p = -0.1 must not be negative",
        ),
        (
            &["initial.riemann.gamma=1.0"],
            "initial.riemann.gamma = 1 must be greater than 1",
        ),
        (
            &["initial.riemann.left.u=[0.0, 1.0]"],
            "initial.riemann.left.u has 2 components",
        ),
        (
            &["scheme.kind=\"lbm\""],
            "unknown scheme 'lbm'; expected one of: fv, sph, fvpm, kpm",
        ),
        (
            &["scheme.flux=godunov"],
            "unknown numerical flux 'godunov'; expected one of: exact, hllc, rusanov, roe, van_leer",
        ),
        (
            &["scheme.reconstruction=weno"],
            "unknown reconstruction 'weno'; expected one of: first_order, muscl",
        ),
        (
            &["scheme.limiter=minmod"],
            "scheme.limiter applies to reconstruction = \"muscl\" only",
        ),
        (
            &["scheme.reconstruction=muscl", "scheme.limiter=koren"],
            "scheme.limiter: unknown",
        ),
        (&["scheme.resolution=0"], "scheme.resolution must be at least 1"),
        (
            &["integrator.method=euler"],
            "unknown integrator 'euler' (known: modified_euler, modified_euler_reuse, leapfrog, rk4, tsit45, bdf, tr_bdf2, esdirk34)",
        ),
        (&["integrator.dt=1e-3"], "give either cfl or dt, not both"),
        (&["integrator.cfl=0.0"], "integrator.cfl = 0 must be positive"),
        (
            &["integrator.method=bdf"],
            "integrator.method = \"bdf\" needs rtol/atol",
        ),
        (
            &["integrator.max_order=2"],
            "integrator.max_order applies to bdf only, not to rk4",
        ),
        (
            &["integrator.output_times=[0.3]"],
            "integrator.output_times: 0.3 is not in (0, t_end = 0.2)",
        ),
        (&["t_end=-1.0"], "t_end = -1 must be a positive number"),
        (
            &["physics.eos=steam"],
            "unknown equation of state 'steam'; expected one of: ideal_gas, isentropic, tait",
        ),
        (
            &["physics.viscosity={ nu = 0.01 }"],
            "scheme 'fv' does not support the effect 'viscosity'",
        ),
        (
            &["physics.gravity=[0.0, -9.81]"],
            "physics.gravity needs 1 finite components",
        ),
        (
            &["physics.eos=tait"],
            "scheme 'fv' does not support the effect 'eos = tait'",
        ),
        (
            &["physics.eos=isentropic"],
            "scheme 'fv' does not support the effect 'eos = isentropic'",
        ),
        (
            &["scheme.kernel=\"cubic_spline\""],
            "scheme.kernel does not apply to scheme 'fv' (its keys: flux, reconstruction, limiter)",
        ),
        (
            &["physics.knudsen=0.1"],
            "scheme 'fv' does not support the effect 'knudsen'",
        ),
    ];
    for (sets, expected) in cases {
        let message = error(sets);
        assert!(
            message.contains(expected),
            "{sets:?}: got {message:?}, expected {expected:?}"
        );
    }
}

#[test]
fn two_initial_conditions_are_refused() {
    let both = format!("{SOD}\n[initial.uniform]\nrho = 1.0\nu = 0.0\np = 1.0\ngamma = 1.4\n");
    let message = load(&both, &[]).unwrap_err().to_string();
    assert!(
        message.contains("[initial] needs exactly one of: riemann, uniform"),
        "{message}"
    );
}

#[test]
fn per_axis_boundaries_and_vector_velocities_in_two_dimensions() {
    let text = SOD
        .replace("dimension = 1", "dimension = 2")
        .replace("lo = [0.0]", "lo = [0.0, 0.0]")
        .replace("hi = [1.0]", "hi = [1.0, 0.25]")
        .replace(
            "boundary = \"transmissive\"",
            "boundary = [\"transmissive\", \"periodic\"]",
        )
        .replace(
            "left  = { rho = 1.0,   u = 0.0,",
            "left  = { rho = 1.0,   u = [0.0, 0.5],",
        );
    let scene = load(&text, &[]).unwrap();
    // 400 cells of width 1/400 along x; 0.25 / (1/400) = 100 along y.
    assert_eq!(scene.grid_cells(), vec![400, 100]);
    assert_eq!(scene.boundary.len(), 2);
    assert_eq!(scene.initial.primitive(&[0.1, 0.1]).velocity, [0.0, 0.5]);
    assert_eq!(scene.initial.primitive(&[0.9, 0.1]).velocity, [0.0, 0.0]);
    let message = load(&text, &["domain.boundary=[\"wall\"]"])
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("domain.boundary has 1 entries; dimension = 2 needs 2"),
        "{message}"
    );
}

#[test]
fn the_built_sod_state_holds_the_exact_initial_totals() {
    let scene = load(SOD, &[]).unwrap();
    let (scheme, x) = scene.build().unwrap();
    let totals = scheme.totals(&x);
    // ρ: ½·1 + ½·0.125; E = p/(γ − 1): ½·2.5 + ½·0.25 (the split falls on a cell face).
    // A sum of 400 cell contributions: round-off bound 400·ε·total ≈ 1e-13.
    let bound = |total: f64| 400.0 * f64::EPSILON * total;
    assert!(
        (totals.mass - 0.5625).abs() < bound(0.5625),
        "{}",
        totals.mass
    );
    assert!(
        (totals.energy - 1.375).abs() < bound(1.375),
        "{}",
        totals.energy
    );
    assert_eq!(totals.momentum, [0.0; 3]);
    // The layout covers every unknown: D + 2 = 3 conserved variables per cell.
    let layout_total: usize = scheme.state_layout().iter().map(|(_, size)| size).sum();
    assert_eq!(layout_total, 3 * 400);
    assert_eq!(scheme.len(), 3 * 400);
}
