//! Measurement probes: where a call's time goes. `scripts/bench-python.py` times these
//! beside the kernels, so the cost of a call from Python splits into the argument parsing
//! (`_probe_parse`: the same arguments as `rnea`, read exactly as `rnea` reads them, through
//! the same fast entry, no kernel), the output (`_probe_output`: the same, plus an (nv,)
//! array of `data`'s pool, as `rnea` returns) and the kernel (the rest). Not part of the API
//! (underscored, no stubs).

use pyo3::prelude::*;

use pyo3::ffi;

use crate::dynamics::{fast_state, with_state};
use crate::fastcall::{self, fast_entry};
use crate::model::{Data, Model};

/// Reads `rnea`'s arguments as `rnea` does, runs no kernel, returns ``None``.
#[pyfunction]
fn _probe_parse(
    model: &Model,
    data: &mut Data,
    q: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
    a: &Bound<'_, PyAny>,
) -> PyResult<()> {
    with_state(
        model,
        &mut data.inner,
        [(q, "q"), (v, "v"), (a, "a")],
        |_, _, _| Ok(()),
    )
}

/// Reads `rnea`'s arguments as `rnea` does, runs no kernel, returns an (nv,) array as `rnea`
/// does (of `data`'s pool; a copy of `v`).
#[pyfunction]
fn _probe_output<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let Data { inner, outputs, .. } = data;
    with_state(
        model,
        inner,
        [(q, "q"), (v, "v"), (a, "a")],
        |_, _, [_, v, _]| Ok(outputs.write(py, &[v.len()], v)),
    )?
}

/// `_probe_parse`'s fast body: `rnea`'s ([`fast_state`]), no kernel.
fn parse_fast<'py>(
    py: Python<'py>,
    args: &[*mut ffi::PyObject],
) -> Option<PyResult<Bound<'py, PyAny>>> {
    fast_state::<3>(py, args, |_, _, _| Ok(py.None().into_bound(py)))
}
fast_entry!(parse_entry, super::parse_fast);

/// `_probe_output`'s fast body: `rnea`'s, returning a copy of `v` as `rnea` returns τ.
fn output_fast<'py>(
    py: Python<'py>,
    args: &[*mut ffi::PyObject],
) -> Option<PyResult<Bound<'py, PyAny>>> {
    fast_state(py, args, |_, data, [_, v, _]| {
        data.outputs.write(py, &[v.len()], v)
    })
}
fast_entry!(output_entry, super::output_fast);

/// Registers the probes.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let parse = wrap_pyfunction!(_probe_parse, m)?;
    fastcall::add(m, parse, &parse_entry::SLOW, parse_entry::entry)?;
    let output = wrap_pyfunction!(_probe_output, m)?;
    fastcall::add(m, output, &output_entry::SLOW, output_entry::entry)
}
