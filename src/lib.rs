//! pmol: particle methods for the compressible Euler equations (Struckmeier's lecture,
//! `shared/seed`): SPH, the finite-volume particle method, kinetic particle methods and the
//! grid finite-volume scheme they relate to, each a semi-discrete system dX/dt = F(X, t)
//! (seed eq. 2.9) advanced by any integrator of [`pmol_integrators`].

pub mod cli;
pub mod euler;
pub mod exact;
pub mod flux;
pub mod kernel;
pub mod neighbors;
pub mod norms;
pub mod output;
pub mod parallel;
pub mod reconstruction;
pub mod scene;
pub mod scheme;
pub mod study;

pub use pmol_integrators as integrators;
