//! Time integrators for semi-discrete systems dX/dt = F(X, t) (seed eq. 2.9), with no knowledge
//! of particles.
//!
//! - [`SemiDiscreteSystem`]: the contract (state length and F; optional stable step,
//!   Jacobian–vector product, sparsity pattern, leapfrog partition, operator between steps).
//! - Explicit fixed-step methods, one file each: [`modified_euler`] (eqs. 2.10–2.11),
//!   [`modified_euler_reuse`] (the seed's one-evaluation variant), [`leapfrog`], [`rk4`].
//! - diffsol's BDF, TR-BDF2, ESDIRK34 (sparse LU on the system's pattern after the
//!   elimination of its kinematic rows, [`schur_complement_lu`]; the system's analytic or a
//!   coloured finite-difference Jacobian) and Tsit45, through [`diffsol_adapter`].
//! - [`run`]: one driver for every [`Method`]: fixed dt, CFL or adaptive control, exact output
//!   times, NaN/Inf detection, [`RunStatistics`].
//! - [`stability`]: stability functions, axis limits, linearised spectra and empirical maximum
//!   stable steps, all measured from the integrators' own code; [`catalogue`] tabulates them.
//!
//! ```
//! use pmol_integrators::{run, Method, RunConfig, StepControl, test_problems::LinearSystem};
//! let mut oscillator = LinearSystem::oscillator(1.0);
//! let mut x = vec![1.0, 0.0];
//! let cfg = RunConfig::new(Method::Leapfrog, StepControl::Fixed { dt: 1e-3 }, 0.0, 1.0);
//! let stats = run(&mut oscillator, &mut x, &cfg, &mut ()).unwrap();
//! assert_eq!(stats.steps, 1000);
//! assert!((x[0] - 1f64.cos()).abs() < 1e-6);
//! ```

pub mod catalogue;
pub mod diffsol_adapter;
pub mod driver;
pub mod explicit;
pub mod leapfrog;
pub mod method;
pub mod modified_euler;
pub mod modified_euler_reuse;
pub mod rk4;
pub mod schur_complement_lu;
pub mod sparsity;
pub mod stability;
pub mod system;
pub mod test_problems;

pub use driver::{run, Observer, Recorder, RunConfig, RunError, RunStatistics, StepControl};
pub use method::Method;
pub use sparsity::SparsityPattern;
pub use system::*;
