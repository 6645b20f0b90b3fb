//! Simulation: ODE integrators (this module), and later the constrained-dynamics simulation
//! built on them.

pub mod constrained;
pub mod integrators;

pub use integrators::{DormandPrince, OdeSystem, Rk4, SemiImplicitEuler, StepStats, Tolerances};
