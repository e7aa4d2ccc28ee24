//! A floating box in a weakly compressible tank under gravity (issue 7, 2D): the time-averaged
//! draft of a free box of density ρ_b = ρ₀/2 matches Archimedes within 2 %, and no fluid
//! particle enters the box (scenes/floating_box_sph.toml).
//!
//! # Reference
//!
//! Tank width W, box width w and height h_b, mass M_b = ρ_b w h_b, fluid mass M_f (the sum of
//! the fluid particle masses, conserved), gravity g, Tait water p(ρ) = B((ρ/ρ₀)^γ − 1). At rest
//! the pressure is hydrostatic, dp/dy = −ρ(p) g with p = 0 at the surface η, and depends on y
//! only (the same level everywhere in the tank, beside and under the box). Then:
//!
//! - The box is in equilibrium when the pressure on its bottom y_b carries its weight,
//!   p(y_b) w = M_b g, i.e. p(y_b) = ρ_b h_b g. In depth s = η − y, dp/ds = ρ g, so
//!   p(s) = g ∫₀ˢ ρ ds' and ∫_{y_b}^η ρ dy = ρ_b h_b: the displaced fluid *mass* equals the
//!   box mass (Archimedes). The geometric draft is
//!   d = ∫₀^{p(y_b)} dp / (ρ(p) g) = (B / (ρ₀ g)) · γ/(γ−1) · [(1 + ρ_b h_b g / B)^{(γ−1)/γ} − 1],
//!   which → d₀ = (ρ_b/ρ₀) h_b as B → ∞ (here d/d₀ − 1 = −1.7e-3: the water under the box is
//!   0.17 % denser than ρ₀ on average).
//! - The bottom pressure carries everything: W p(0) = g (M_f + M_b) (the fluid column's mass
//!   per unit width beside the box plus, under the box, fluid + box). So the surface level is
//!   the depth at which p reaches p_bot = g (M_f + M_b) / W:
//!   η = (B / (ρ₀ g)) · γ/(γ−1) · [(1 + p_bot / B)^{(γ−1)/γ} − 1].
//!   The compression matters here: it lowers η by ≈ g H² / (2 c₀²) ≈ 0.005 H, 1.5 % of d.
//!   (Incompressible: W η = M_f/ρ₀ + w d₀, the level risen by the displaced volume / W.)
//!
//! The measured draft is η − y_b(t), with y_b(t) the box bottom from the body's state (exact),
//! averaged over the second half of the run (the box heaves about its equilibrium, damped only
//! by the fluid's artificial viscosity α = 0.1 and δ-SPH diffusion: no body damping).
//! Rotation and horizontal drift are locked (`fixed = ["x", "angle"]`): only heave is tested.
//!
//! The surface measured from the particles beside the box (highest particle centre per
//! lattice column + half a spacing) lies ≈ 0.005 above η, so the draft measured from it is
//! ≈ 2.3 % larger than Archimedes'. That offset is the SPH free surface, not the body: the
//! box-free tank of scenes/hydrostatic_tank_free_surface_sph.toml, measured the same way, reads
//! 0.997–1.002 against its mass-derived level 0.9951 (same spacing 0.05). The test prints it.
//!
//! Measured once outside the test (not run here): at 40 per unit length with h = 0.0325 the
//! mean draft is 0.200525 (0.43 % from Archimedes; the particle-read surface offset halves to
//! 0.0018), 76 s; leapfrog at 20 per unit length gives 0.199240 (0.22 %, heave ±8.2e-3).
//! Vertical momentum bookkeeping is not tested: the walls' reaction on the fluid is not
//! accumulated by the SPH scheme, so fluid + box momentum cannot be balanced against it here
//! (tests/fsi_conservation.rs checks action = reaction without walls or gravity).

use std::path::Path;

use pmol::scene::Scene;
use pmol::scheme::sph::bodies::{build_coupled, SphWithBodies};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, Observer, RunConfig, StepControl};

/// Box bottom y_b(t) and the deepest fluid particle inside the box, per output.
struct Monitor {
    system: SphWithBodies<2>,
    half_height: f64,
    bottoms: Vec<(f64, f64)>,
    /// Per output: mean over the particle columns beside the box (within 0.2 of its sides) of
    /// the highest fluid particle centre, plus half a spacing (the fill level of the lattice).
    surfaces: Vec<(f64, f64)>,
    spacing: f64,
    deepest: f64,
}

impl Observer for Monitor {
    fn output(&mut self, t: f64, x: &[f64]) -> Result<(), String> {
        let body = self.system.body_state(x, 0);
        self.bottoms
            .push((t, body.position.linear[1] - self.half_height));
        self.deepest = self.deepest.max(self.system.deepest_fluid_particle(x, 0).0);
        let columns = (0.2 / self.spacing).round() as usize;
        let mut tops = vec![f64::NEG_INFINITY; 2 * columns];
        let (centre, half_width) = (body.position.linear[0], 0.2);
        let positions = x[..2 * self.system.sph().moving()].as_chunks::<2>().0;
        for p in positions {
            let beside = (p[0] - centre).abs() - half_width;
            if beside > 0.0 && beside < 0.2 {
                let column =
                    (beside / self.spacing) as usize + if p[0] > centre { columns } else { 0 };
                tops[column.min(2 * columns - 1)] = tops[column.min(2 * columns - 1)].max(p[1]);
            }
        }
        let level = tops.iter().sum::<f64>() / tops.len() as f64 + 0.5 * self.spacing;
        self.surfaces.push((t, level));
        Ok(())
    }
}

/// Depth below a free surface at which Tait water (ρ₀, B, γ) reaches pressure p under g.
fn tait_depth(p: f64, rho0: f64, b: f64, gamma: f64, g: f64) -> f64 {
    let e = (gamma - 1.0) / gamma;
    b / (rho0 * g) * ((1.0 + p / b).powf(e) - 1.0) / e
}

struct Outcome {
    draft: f64,
    archimedes: f64,
    archimedes_incompressible: f64,
    surface: f64,
    measured_surface: f64,
    amplitude: f64,
    deepest_in_gaps: f64,
    angle: f64,
}

fn floating_box(t_end: f64) -> Outcome {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/floating_box_sph.toml");
    let scene = Scene::load(&path, &[format!("t_end={t_end}")]).unwrap();
    let mut system = build_coupled::<2>(&scene).unwrap();
    let mut x = system.initial_state();
    let spec = &scene.bodies[0];
    let (w, h_b) = (spec.size[0], spec.size[1]);
    let width = scene.hi[0] - scene.lo[0];
    let (rho0, b, gamma, g) = (1.0, 8.571428571428571, 7.0, 1.0);
    let box_mass = 0.08;
    let rho_b = box_mass / (w * h_b);
    // The fluid's mass: the SPH totals count the fluid particles only (the body's boundary
    // particles and the walls are frozen; the box's own momentum is added separately).
    let fluid_mass = system.totals(&x).mass;
    let surface = tait_depth(g * (fluid_mass + box_mass) / width, rho0, b, gamma, g);
    let archimedes = tait_depth(rho_b * h_b * g, rho0, b, gamma, g);

    let mut cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.3 }, 0.0, t_end);
    cfg.output_times = (1..400).map(|k| t_end * k as f64 / 400.0).collect();
    let mut monitor = Monitor {
        system: system.clone(),
        half_height: 0.5 * h_b,
        bottoms: Vec::new(),
        surfaces: Vec::new(),
        spacing: 1.0 / scene.scheme.resolution as f64,
        deepest: f64::NEG_INFINITY,
    };
    run(&mut system, &mut x, &cfg, &mut monitor).unwrap();
    let late: Vec<f64> = monitor
        .bottoms
        .iter()
        .filter(|(t, _)| *t >= 0.5 * t_end)
        .map(|(_, y)| surface - y)
        .collect();
    let surfaces: Vec<f64> = monitor
        .surfaces
        .iter()
        .filter(|(t, _)| *t >= 0.5 * t_end)
        .map(|(_, s)| *s)
        .collect();
    let measured_surface = surfaces.iter().sum::<f64>() / surfaces.len() as f64;
    let draft = late.iter().sum::<f64>() / late.len() as f64;
    let amplitude = late.iter().map(|d| (d - draft).abs()).fold(0.0, f64::max);
    Outcome {
        draft,
        archimedes,
        archimedes_incompressible: rho_b / rho0 * h_b,
        surface,
        measured_surface,
        amplitude,
        deepest_in_gaps: monitor.deepest / system.bodies()[0].gap,
        angle: system.body_state(&x, 0).position.angular,
    }
}

#[test]
fn floating_box_draft_matches_archimedes_within_two_percent() {
    let o = floating_box(8.0);
    let error = (o.draft - o.archimedes).abs() / o.archimedes;
    let error0 = (o.draft - o.archimedes_incompressible).abs() / o.archimedes_incompressible;
    eprintln!(
        "measured surface beside the box {:.6} (reference η {:.6}): draft from it {:.6}",
        o.measured_surface,
        o.surface,
        o.draft + o.measured_surface - o.surface
    );
    eprintln!(
        "floating box: surface η = {:.6}, mean draft {:.9} (±{:.2e} over the second half), \
         Archimedes {:.6} (Tait) / {:.6} (ρ_b h_b/ρ₀): relative error {error:.3e} / {error0:.3e}; \
         deepest fluid particle {:.3} gaps into the box; angle {}",
        o.surface,
        o.draft,
        o.amplitude,
        o.archimedes,
        o.archimedes_incompressible,
        o.deepest_in_gaps,
        o.angle
    );
    assert!(
        error < 0.02,
        "draft {} vs Archimedes {}",
        o.draft,
        o.archimedes
    );
    assert!(
        error0 < 0.02,
        "draft {} vs ρ_b h_b/ρ₀ {}",
        o.draft,
        o.archimedes_incompressible
    );
    // No fluid particle entered the box (its boundary layer starts one gap below the surface).
    assert!(o.deepest_in_gaps < 1.0, "{}", o.deepest_in_gaps);
    // The rotation is locked.
    assert_eq!(o.angle, 0.0);
    // Regression pin, ±1e-5 relative.
    assert!(
        (o.draft - FLOATING_BOX_DRAFT).abs() < 1e-5 * FLOATING_BOX_DRAFT,
        "{:.9}",
        o.draft
    );
}

/// Mean draft over t ∈ [4, 8] at 20 particles per unit length (Archimedes 0.199670 for Tait
/// water, 0.2 incompressible).
const FLOATING_BOX_DRAFT: f64 = 0.199966724;
