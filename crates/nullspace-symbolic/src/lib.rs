//! # nullspace-symbolic
//!
//! Closed-form derivation of nullspace (`nullspace derive`): polynomial kinematics,
//! Jacobians, dynamics and constraint functions of a model, simplified and written as text,
//! LaTeX, Rust or Python ([`symbolic`]). Users normally reach it through the `nullspace`
//! facade (`nullspace::symbolic`).
//!
//! ```
//! use nullspace_symbolic::symbolic::{Derivation, Options};
//! let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
//! let d = Derivation::new(&scenario, &Options::default()).unwrap();
//! assert!(d.quantities.iter().any(|q| q.name == "B"));
//! ```

pub mod symbolic;

// the library's `crate::…` paths, as before the split
use nullspace_core::{
    Data, Error, Result, constraints, dynamics, expr, feature, linalg, model, rng, spatial, tasks,
};
use nullspace_io::io;
