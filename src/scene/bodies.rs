//! Validation of the `[[bodies]]` tables (the sph rigid-body effect,
//! `crate::scheme::sph::bodies`). Every error names the body by index and the key.

use std::path::Path;

use super::format::{BodySection, SceneFile};
use super::{invalid, SceneError};

/// How a body moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BodyMotion {
    /// Moved by the fluid (and gravity): mass M > 0 and, in 2D, moment of inertia I > 0.
    Free { mass: f64, inertia: Option<f64> },
    /// Moves at its given velocity and angular velocity for ever; the fluid's force on it is
    /// computed but not applied.
    Prescribed,
}

/// A checked `[[bodies]]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct BodySpec {
    pub name: String,
    /// Centre of the box, `dimension` numbers.
    pub center: Vec<f64>,
    /// Full edge lengths, `dimension` numbers.
    pub size: Vec<f64>,
    pub motion: BodyMotion,
    pub velocity: Vec<f64>,
    pub angular_velocity: f64,
    /// Locked degrees of freedom: axis k for a translation, `dimension` for the angle (2D).
    pub fixed: Vec<usize>,
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// Checks the `[[bodies]]` of `file` in `d` dimensions.
pub fn parse_bodies(path: &Path, file: &SceneFile, d: usize) -> Result<Vec<BodySpec>, SceneError> {
    let (lo, hi) = (&file.domain.lo, &file.domain.hi);
    let mut bodies = Vec::with_capacity(file.bodies.len());
    for (index, body) in file.bodies.iter().enumerate() {
        bodies.push(parse_body(path, body, index, d, lo, hi)?);
    }
    Ok(bodies)
}

fn parse_body(
    path: &Path,
    body: &BodySection,
    index: usize,
    d: usize,
    lo: &[f64],
    hi: &[f64],
) -> Result<BodySpec, SceneError> {
    let name = body.name.clone().unwrap_or_else(|| format!("body{index}"));
    let fail = |message: String| invalid(path, format!("bodies[{index}] ('{name}'): {message}"));
    if body.shape != "box" {
        return Err(fail(format!(
            "shape: unknown '{}'; expected one of: box",
            body.shape
        )));
    }
    for (key, v) in [("center", &body.center), ("size", &body.size)] {
        if v.len() != d || v.iter().any(|c| !c.is_finite()) {
            return Err(fail(format!("{key} needs {d} finite numbers, got {v:?}")));
        }
    }
    if let Some(k) = (0..d).find(|&k| body.size[k] <= 0.0) {
        return Err(fail(format!("size[{k}] = {} must be > 0", body.size[k])));
    }
    for k in 0..d {
        let (a, b) = (
            body.center[k] - 0.5 * body.size[k],
            body.center[k] + 0.5 * body.size[k],
        );
        if !(lo[k] <= a && b <= hi[k]) {
            return Err(fail(format!(
                "the body [{a}, {b}] on axis {k} lies outside the domain [{}, {}]",
                lo[k], hi[k]
            )));
        }
    }
    let positive = |key: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(fail(format!("{key} = {v} must be a positive number")))
        }
    };
    let motion = match body.motion.as_deref().unwrap_or("free") {
        "free" => {
            let mass = body
                .mass
                .ok_or_else(|| fail("a free body needs a mass".to_string()))?;
            let mass = positive("mass", mass)?;
            let inertia = body.inertia.map(|i| positive("inertia", i)).transpose()?;
            BodyMotion::Free { mass, inertia }
        }
        "prescribed" => {
            if let Some(m) = body.mass {
                positive("mass", m)?;
            }
            if !body.fixed.is_empty() {
                return Err(fail(
                    "fixed is for free bodies (a prescribed body moves as given)".to_string(),
                ));
            }
            BodyMotion::Prescribed
        }
        other => {
            return Err(fail(format!(
                "motion: unknown '{other}'; expected one of: free, prescribed"
            )))
        }
    };
    if d != 2 && (body.inertia.is_some() || body.angular_velocity.is_some()) {
        return Err(fail(format!(
            "inertia and angular_velocity need dimension = 2 (rotation is 2D only), not {d}"
        )));
    }
    let velocity = body.velocity.clone().unwrap_or_else(|| vec![0.0; d]);
    if velocity.len() != d || velocity.iter().any(|c| !c.is_finite()) {
        return Err(fail(format!(
            "velocity needs {d} finite numbers, got {velocity:?}"
        )));
    }
    let angular_velocity = body.angular_velocity.unwrap_or(0.0);
    if !angular_velocity.is_finite() {
        return Err(fail(format!(
            "angular_velocity = {angular_velocity} must be finite"
        )));
    }
    let mut fixed = Vec::new();
    for dof in &body.fixed {
        let k = match AXIS_NAMES[..d].iter().position(|a| a == dof) {
            Some(k) => k,
            None if dof == "angle" && d == 2 => d,
            None => {
                let mut names: Vec<&str> = AXIS_NAMES[..d].to_vec();
                if d == 2 {
                    names.push("angle");
                }
                return Err(fail(format!(
                    "fixed: unknown degree of freedom '{dof}'; expected one of: {}",
                    names.join(", ")
                )));
            }
        };
        if !fixed.contains(&k) {
            fixed.push(k);
        }
    }
    Ok(BodySpec {
        name,
        center: body.center.clone(),
        size: body.size.clone(),
        motion,
        velocity,
        angular_velocity,
        fixed,
    })
}
