//! The batch functions of the Python API.

use pyo3::prelude::*;

/// Registers the batch functions.
pub(crate) fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
