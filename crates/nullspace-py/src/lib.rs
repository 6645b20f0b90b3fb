//! The `nullspace` Python package's native module, `nullspace._native` (built by maturin:
//! `pip install ./crates/nullspace-py`). The Python side (`python/nullspace/`) re-exports it
//! and holds the exception classes and the type stubs.
//!
//! One Rust file per part of the API; each has a `register` function adding its classes and
//! functions to the module, called below (one line per file).

mod batch;
mod convert;
mod dynamics;
mod errors;
mod fastcall;
mod kinematics;
mod model;
mod outputs;
mod probe;

mod analyze;
mod constrained;
mod derive;
mod ik;
mod scenario;
mod simulate;
mod solvers;
mod tasks;

use pyo3::prelude::*;

/// The native module (`nullspace._native`): everything is re-exported by `nullspace`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    model::register(m)?;
    kinematics::register(m)?;
    dynamics::register(m)?;
    batch::register(m)?;
    probe::register(m)?;
    // the high-level API (tasks, solvers, analyze, constraints, simulate, ik, derive,
    // scenarios) registers below, one line per file
    tasks::register(m)?;
    solvers::register(m)?;
    analyze::register(m)?;
    constrained::register(m)?;
    simulate::register(m)?;
    ik::register(m)?;
    derive::register(m)?;
    scenario::register(m)?;
    Ok(())
}
