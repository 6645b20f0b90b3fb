//! Simulation: ODE integrators ([`integrators`]), and the constrained-dynamics simulation
//! built on them ([`constrained`]), the joint-limit report of any run ([`limits`]), and the
//! limits in task-space control ([`task_limits`]).
//!
//! # Examples
//!
//! ```
//! use nullspace::sim::OdeSystem;
//! /// The harmonic oscillator q̈ = −q as x = [q; v].
//! struct Spring;
//! impl OdeSystem for Spring {
//!     fn dim(&self) -> usize { 2 }
//!     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
//!         dx[0] = x[1];
//!         dx[1] = -x[0];
//!         Ok(())
//!     }
//! }
//! let mut x = [1.0, 0.0];
//! let mut rk4 = nullspace::sim::Rk4::new(2);
//! for i in 0..100 {
//!     rk4.step(&mut Spring, i as f64 * 0.01, &mut x, 0.01).unwrap();
//! }
//! assert!((x[0] - 1f64.cos()).abs() < 1e-9); // q(1) = cos 1
//! ```

pub mod constrained;
pub mod contacts;
pub mod input;
pub mod integrators;
pub mod limits;
pub mod problem;
pub mod task_limits;

pub use input::{Input, Integrator, SimulationSettings};
pub use integrators::{DormandPrince, OdeSystem, Rk4, SemiImplicitEuler, StepStats, Tolerances};
pub use problem::{Simulation, TaskSpaceControl};
