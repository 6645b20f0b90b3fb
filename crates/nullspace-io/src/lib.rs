//! # nullspace-io
//!
//! File formats and the composition layer of nullspace: URDF and model TOML readers
//! ([`io::urdf`], [`io::toml`]), meshes ([`io::mesh`]), the built-in models ([`builtin`]),
//! scenario files ([`io::scenario`]) and the runs a scenario composes from the typed
//! algorithms of `nullspace-core` ([`io::run`]: CLIK, IK, simulation). The algorithms never
//! see a file: this crate builds their inputs. Users normally reach it through the
//! `nullspace` facade (`nullspace::io`, `nullspace::builtin`).
//!
//! ```
//! let ex1 = nullspace_io::io::scenario::load("builtin:ex1", &[]).unwrap();
//! assert_eq!(ex1.model.nq(), 3);
//! ```

pub mod builtin;
pub mod io;

// the library's `crate::…` paths, as before the split
use nullspace_core::{
    Error, Result, constraints, error, feature, model, redundancy, reference, sim, spatial, tasks,
};
