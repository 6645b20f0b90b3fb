//! Batch functions: one kernel over N states (the rows of (N, nq) / (N, nv) arrays), run by
//! [`nullspace::batch`] across cores with rayon, the GIL released meanwhile (other Python
//! threads run, and Dask or Ray workers in threads scale).
//!
//! `threads`: ``None`` for rayon's default (one per core, or ``RAYON_NUM_THREADS``), or a
//! count. Each row of the result is exactly the single-state call's result.

use numpy::{PyArray2, PyArrayMethods, PyUntypedArray};
use pyo3::prelude::*;

use crate::convert::{Batch, batch, rows_out};
use crate::errors::{IntoPy, argument};
use crate::model::{Model, frame_id};

/// Checks that `b` has `n` rows of `width` (naming the argument).
fn check(b: &Batch<'_>, name: &str, n: usize, width: usize) -> PyResult<()> {
    if b.rows != n || b.cols != width {
        return Err(argument(format!(
            "{name}: expected shape ({n}, {width}), got ({}, {})",
            b.rows, b.cols
        )));
    }
    Ok(())
}

/// Inverse dynamics of N states: row i of the (N, nv) result is
/// ``rnea(model, data, q[i], v[i], a[i])``. `q` is (N, nq), `v` and `a` (N, nv).
#[pyfunction]
#[pyo3(signature = (model, q, v, a, threads=None))]
fn rnea_batch<'py>(
    py: Python<'py>,
    model: &Model,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = &*model.inner;
    let (q, v, a) = (batch(q, "q")?, batch(v, "v")?, batch(a, "a")?);
    let n = q.rows;
    check(&q, "q", n, m.nq())?;
    check(&v, "v", n, m.nv())?;
    check(&a, "a", n, m.nv())?;
    let mut out = vec![0.0; n * m.nv()];
    let (qs, vs, as_) = (q.values(), v.values(), a.values());
    py.detach(|| nullspace::batch::rnea(m, qs, vs, as_, &mut out, threads))
        .py()?;
    rows_out(py, out, n, m.nv())
}

/// Forward dynamics of N states: row i of the (N, nv) result is
/// ``aba(model, data, q[i], v[i], tau[i])``.
#[pyfunction]
#[pyo3(signature = (model, q, v, tau, threads=None))]
fn aba_batch<'py>(
    py: Python<'py>,
    model: &Model,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = &*model.inner;
    let (q, v, tau) = (batch(q, "q")?, batch(v, "v")?, batch(tau, "tau")?);
    let n = q.rows;
    check(&q, "q", n, m.nq())?;
    check(&v, "v", n, m.nv())?;
    check(&tau, "tau", n, m.nv())?;
    let mut out = vec![0.0; n * m.nv()];
    let (qs, vs, ts) = (q.values(), v.values(), tau.values());
    py.detach(|| nullspace::batch::aba(m, qs, vs, ts, &mut out, threads))
        .py()?;
    rows_out(py, out, n, m.nv())
}

/// Mass matrices of N states: ``result[i]`` is ``crba(model, data, q[i])``; shape
/// (N, nv, nv).
#[pyfunction]
#[pyo3(signature = (model, q, threads=None))]
fn crba_batch<'py>(
    py: Python<'py>,
    model: &Model,
    q: &Bound<'py, PyAny>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let m = &*model.inner;
    let q = batch(q, "q")?;
    let (n, nv) = (q.rows, m.nv());
    check(&q, "q", n, m.nq())?;
    let mut out = vec![0.0; n * nv * nv];
    let qs = q.values();
    py.detach(|| nullspace::batch::crba(m, qs, &mut out, threads))
        .py()?;
    reshaped(rows_out(py, out, n, nv * nv)?, &[n, nv, nv])
}

/// Placements of frames for N states: ``result[i, k]`` is the 4×4 homogeneous
/// ``frame_placement(model, data, q[i], frames[k])``; shape (N, F, 4, 4). `frames`: names
/// or indices (``None``: every frame, in ``model.frame_names`` order).
#[pyfunction]
#[pyo3(signature = (model, q, frames=None, threads=None))]
fn frame_placements_batch<'py>(
    py: Python<'py>,
    model: &Model,
    q: &Bound<'py, PyAny>,
    frames: Option<Vec<Bound<'py, PyAny>>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let m = &*model.inner;
    let ids = match frames {
        None => (0..m.frames().len()).map(nullspace::FrameId).collect(),
        Some(list) => list
            .iter()
            .map(|f| frame_id(m, f))
            .collect::<PyResult<Vec<_>>>()?,
    };
    let q = batch(q, "q")?;
    let n = q.rows;
    check(&q, "q", n, m.nq())?;
    let mut out = vec![0.0; n * ids.len() * 16];
    let qs = q.values();
    py.detach(|| nullspace::batch::frame_placements(m, qs, &ids, &mut out, threads))
        .py()?;
    reshaped(rows_out(py, out, n, ids.len() * 16)?, &[n, ids.len(), 4, 4])
}

/// `a` reshaped (a view, no copy).
fn reshaped<'py>(
    a: Bound<'py, PyArray2<f64>>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyUntypedArray>> {
    Ok(a.reshape(shape.to_vec())
        .map_err(|e| argument(format!("output: {e}")))?
        .as_untyped()
        .clone())
}

/// Registers the batch functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rnea_batch, m)?)?;
    m.add_function(wrap_pyfunction!(aba_batch, m)?)?;
    m.add_function(wrap_pyfunction!(crba_batch, m)?)?;
    m.add_function(wrap_pyfunction!(frame_placements_batch, m)?)?;
    Ok(())
}
