//! The `[[bodies]]` tables and `scheme.fluid_box` of the scene format (src/scene/bodies.rs):
//! every invalid value is refused with an error naming the body and the key.

use std::path::Path;

use pmol::scene::Scene;

const BASE: &str = r#"
name = "piston"
dimension = 1
t_end = 0.1
[domain]
lo = [0.0]
hi = [1.0]
boundary = "wall"
[initial.uniform]
rho = 1.0
u = 0.0
p = 1.0
gamma = 1.4
[physics]
eos = "ideal_gas"
[scheme]
kind = "sph"
resolution = 50
[integrator]
method = "rk4"
cfl = 0.3
[[bodies]]
shape = "box"
center = [0.5]
size = [0.1]
mass = 1.0
"#;

fn error_of(text: &str) -> String {
    match Scene::from_str_with(Path::new("bodies.toml"), text, &[]) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn valid_bodies_are_read_and_build() {
    let scene = Scene::from_str_with(Path::new("bodies.toml"), BASE, &[]).unwrap();
    assert_eq!(scene.bodies.len(), 1);
    assert_eq!(scene.bodies[0].name, "body0");
    assert!(scene.declared_effects().contains(&"bodies".to_string()));
    let (scheme, x) = scene.build().unwrap();
    // 50 lattice points minus the 5 inside the body; 2 body unknowns.
    let fields = scheme.fields(&x);
    assert_eq!(fields.len(), 45);
    assert!(scheme.active_effects().contains(&"bodies (1)".to_string()));
}

#[test]
fn invalid_bodies_are_refused_by_name() {
    let cases = [
        (
            "mass = 1.0",
            "mass = -2.0",
            "bodies[0] ('body0'): mass = -2 must be a positive number",
        ),
        (
            "mass = 1.0",
            "mass = 1.0\ncolour = 3",
            "unknown field `colour`",
        ),
        (
            "center = [0.5]",
            "center = [0.97]",
            "lies outside the domain",
        ),
        (
            "shape = \"box\"",
            "shape = \"sphere\"",
            "shape: unknown 'sphere'",
        ),
        ("mass = 1.0", "", "a free body needs a mass"),
        (
            "mass = 1.0",
            "mass = 1.0\nfixed = [\"angle\"]",
            "unknown degree of freedom 'angle'",
        ),
        (
            "mass = 1.0",
            "mass = 1.0\ninertia = 0.1",
            "need dimension = 2",
        ),
        (
            "mass = 1.0",
            "mass = 1.0\nmotion = \"wobbly\"",
            "motion: unknown 'wobbly'",
        ),
        ("size = [0.1]", "size = [0.0]", "size[0] = 0 must be > 0"),
    ];
    for (from, to, expected) in cases {
        let message = error_of(&BASE.replace(from, to));
        assert!(message.contains(expected), "{message:?} lacks {expected:?}");
    }
}

#[test]
fn bodies_and_fluid_box_with_another_scheme_are_refused() {
    let fv = BASE.replace("kind = \"sph\"", "kind = \"fv\"");
    assert_eq!(
        error_of(&fv),
        "scheme 'fv' does not support the effect 'bodies'"
    );
    // The partial fill is an sph key of [scheme]: refused by name for another scheme, and
    // checked against the domain when the sph scheme is built.
    let fv_box = fv.replace(
        "kind = \"fv\"",
        "kind = \"fv\"\nfluid_box = { lo = [0.0], hi = [0.5] }",
    );
    assert!(
        error_of(&fv_box).contains("fluid_box"),
        "{}",
        error_of(&fv_box)
    );
    let outside = BASE.replace(
        "kind = \"sph\"",
        "kind = \"sph\"\nfluid_box = { lo = [0.0], hi = [1.5] }",
    );
    let scene = Scene::from_str_with(Path::new("bodies.toml"), &outside, &[]).unwrap();
    let message = scene
        .build()
        .err()
        .expect("a fluid box outside the domain")
        .to_string();
    assert!(
        message.contains("must be a non-empty box inside"),
        "{message}"
    );
}
