//! # nullspace-symbolic
//!
//! Closed-form derivation of nullspace (`nullspace derive`): polynomial kinematics,
//! Jacobians, dynamics and constraint functions of a model, simplified and written as text,
//! LaTeX, Rust or Python ([`symbolic`]). Users normally reach it through the `nullspace`
//! facade (`nullspace::symbolic`).
//!
//! It reads a typed input ([`symbolic::DerivationInput`]: model, parameters, task stack,
//! constraints and the numbers written as expressions), never a file: it depends on
//! `nullspace-core` only, and `nullspace-io` composes a scenario into that input
//! (`nullspace::io::derive_input`).
//!
//! ```
//! use nullspace_symbolic::symbolic::{Derivation, Options};
//! let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
//! let d = Derivation::new(&input, &Options::default()).unwrap();
//! assert!(d.quantities.iter().any(|q| q.name == "B"));
//! ```

pub mod symbolic;

// the library's `crate::…` paths, as before the split
use nullspace_core::{
    Data, Error, Result, constraints, dynamics, expr, feature, linalg, model, rng, spatial, tasks,
};
