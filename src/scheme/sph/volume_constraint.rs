//! The box-volume constraint of density by continuity in a fully periodic box (scene key
//! `scheme.volume_constraint = true`).
//!
//! In a periodic box the particles tile the box at every time: Σ_i m/ρ_i = |Ω| holds for the
//! fluid, whatever the flow. Seed eq. 2.7 does not conserve Σ_i m/ρ_i: Σ_i dρ_i/dt =
//! Σ_ij m v_ij·∇W_ij is a sum of symmetric pair terms, which vanishes only on a lattice.
//! On the Taylor–Green vortex the mean density drifts by +0.3 % in t = 0.1 (25², measured at
//! Ma = 0.1 and 0.01 alike; `scenes/studies/taylor_green_sph_low_mach.toml`), and through the
//! linear Tait law P = c₀² (ρ − ρ₀) this drift becomes a uniform pressure c₀² δρ̄ ∝ 1/Ma²
//! (≈ 30 ρU² at Ma = 0.01). A uniform pressure exerts no force on the continuum, but in the
//! symmetric pressure force of eq. 2.5 it multiplies the zeroth-order error Σ_j m (2/ρ²) ∇W_ij
//! of a disordered particle set, and the resulting noise destroyed 36 % of the vortex's
//! kinetic energy at Ma = 0.01 (t = 0.1) against +1.4 % at Ma = 0.1.
//!
//! The constraint reads every density through the volume ratio of the state,
//!
//! ```text
//!     ρ̃_i = s ρ_i,     s = (Σ_j m/ρ_j) / |Ω|,
//! ```
//!
//! so that Σ_i m/ρ̃_i = |Ω| exactly and the drift of the mean never reaches the pressure
//! (ρ̃_i replaces ρ_i in the equation of state and in every pair term). The pressure stays a
//! per-particle quantity in the symmetric pair force, so momentum is still conserved to
//! round-off. s couples every particle to every other one (a rank-one term of the Jacobian of
//! size c₀²/n relative to the local c₀²); the neighbour-graph sparsity pattern (`sparsity.rs`)
//! omits it, so the implicit methods' Newton iteration runs with that inexact Jacobian.
//! While the integrator assembles the coloured finite-difference Jacobian, s is frozen at its
//! value at the base state (`SemiDiscreteSystem::freeze_couplings_outside_pattern`): free, the
//! rank-one term of every density column of a colour was added to the local entries of all
//! the other columns of that colour (∂v̇/∂v of size ~40× the viscous entries at 16²,
//! Ma = 0.003, growing like c₀²), and Newton diverged for steps above ~1e-4 once the particles
//! had left the lattice (a lattice feels no force from a uniform pressure): BDF took 483 steps
//! with 239 Newton failures there, 33 steps with 4 failures frozen (t = 0.1).
//! The analytic Jacobian (`jacobian.rs`) holds s fixed as well. Frozen or left out, the
//! missing rank-one term is what still makes Newton fail at Ma = 0.003 (ESDIRK34: 93 failures
//! in 126 steps at 16², t = 0.1, before the analytic Jacobian held shifting's two-hop term,
//! 115 in 141 after, 99 in 92 with finite differences; 4 in 19 without the constraint and
//! shifting; scenes/README.md).
//! The sum runs in particle order, serially, so the result is independent of the thread count.

use super::rhs::{Properties, PARALLEL_MIN_PARTICLES};
use super::SphConfig;
use rayon::prelude::*;

/// The volume ratio s = (Σ_i m/ρ_i)/|Ω| over the (already floored) densities of `props`.
pub fn volume_ratio<const D: usize>(config: &SphConfig<D>, mass: f64, props: &[Properties]) -> f64 {
    let box_volume: f64 = (0..D).map(|k| config.hi[k] - config.lo[k]).product();
    let particle_volume: f64 = props.iter().map(|p| mass / p.rho).sum();
    particle_volume / box_volume
}

/// Replaces ρ_i by s ρ_i in every entry of `props` and re-evaluates P, c and P/ρ² there
/// (`s`: [`volume_ratio`] of the same `props`, or its frozen value; `energies`: the specific
/// internal energies of the state, or `None` when barotropic).
pub fn apply<const D: usize>(
    config: &SphConfig<D>,
    s: f64,
    energies: Option<&[f64]>,
    props: &mut [Properties],
) {
    let rescale = |(i, p): (usize, &mut Properties)| {
        let rho = s * p.rho;
        let u = energies.map_or(0.0, |e| e[i].max(0.0));
        let pressure = config.eos.pressure(rho, u) + config.background_pressure;
        *p = Properties::new(rho, pressure, config.eos.sound_speed(rho, u));
    };
    // One writer per particle: the same on any number of threads.
    if props.len() >= PARALLEL_MIN_PARTICLES {
        props
            .par_iter_mut()
            .with_min_len(crate::parallel::ITEMS_PER_TASK)
            .enumerate()
            .for_each(rescale);
    } else {
        props.iter_mut().enumerate().for_each(rescale);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::scheme::sph::{DensityMethod, EquationOfState, SmoothingLength};

    #[test]
    fn rescaled_densities_tile_the_box_and_a_uniform_drift_leaves_no_pressure() {
        let eos = EquationOfState::WeaklyCompressible {
            rho0: 1.0,
            c0: 100.0,
            gamma: 1.0,
        };
        let config = SphConfig::<2>::new(
            [0.0, 0.0],
            [1.0, 2.0],
            [true, true],
            KernelKind::from_name("quintic_spline").unwrap(),
            DensityMethod::Continuity,
            eos,
            SmoothingLength::Fixed(0.1),
        )
        .unwrap();
        // 200 particles of mass 0.01 fill |Ω| = 2 at ρ = 1; a uniform drift to 1.003.
        let mass = 0.01;
        let drifted = Properties::new(1.003, eos.pressure(1.003, 0.0), 100.0);
        let mut props = vec![drifted; 200];
        let s = volume_ratio(&config, mass, &props);
        apply(&config, s, None, &mut props);
        let volume: f64 = props.iter().map(|p| mass / p.rho).sum();
        assert!((volume - 2.0).abs() < 1e-13, "{volume}");
        for p in &props {
            assert!(p.pressure.abs() < 1e-9, "{}", p.pressure);
        }
    }
}
