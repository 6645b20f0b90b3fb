//! Batch functions: one kernel over N states (the rows of (N, nq) / (N, nv) arrays), run by
//! [`nullspace::batch`] across cores with rayon, the GIL released meanwhile (other Python
//! threads run, and Dask or Ray workers in threads scale).
//!
//! `threads`: ``None`` for rayon's default (one per core, or ``RAYON_NUM_THREADS``), or a
//! count. Each row of the result is exactly the single-state call's result.
//!
//! A pool of `threads = k ≥ 2` is made once per process and count, and kept ([`on_threads`]):
//! making one per call cost 60–90 µs, the kernel of a hundred states. `threads = 1` runs on
//! the calling thread (the library's serial path), with the GIL released as well.

use numpy::{PyArray2, PyArrayMethods, PyUntypedArray};
use pyo3::prelude::*;

use std::sync::{Arc, Mutex};

use crate::convert::{Batch, batch, rows_out};
use crate::errors::{IntoPy, argument};
use crate::model::{Model, frame_id};

/// The pools of `threads = k ≥ 2` made so far, each with the process that made it (a forked
/// child has none of its parent's threads, so it makes its own).
static POOLS: Mutex<Vec<(u32, usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());

/// The kept pool of `t` threads of this process, made on first use.
fn pool(t: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    let pid = std::process::id();
    let mut pools = POOLS
        .lock()
        .map_err(|_| argument("threads: the pool table is poisoned (a panic in a batch)"))?;
    if let Some((_, _, p)) = pools.iter().find(|(p, k, _)| *p == pid && *k == t) {
        return Ok(Arc::clone(p));
    }
    pools.retain(|(p, _, _)| *p == pid);
    let made = rayon::ThreadPoolBuilder::new()
        .num_threads(t)
        .build()
        .map_err(|e| argument(format!("threads: {t}: {e}")))?;
    let made = Arc::new(made);
    pools.push((pid, t, Arc::clone(&made)));
    Ok(made)
}

/// Runs the library batch call `job(threads)` with the GIL released: for `threads = k ≥ 2`
/// inside the kept pool of k threads (`job(None)` there runs on that pool), else as given
/// (``None``: rayon's global pool; 1: the calling thread; 0: the library's error).
fn on_threads<R: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    job: impl FnOnce(Option<usize>) -> nullspace::Result<R> + Send,
) -> PyResult<R> {
    match threads {
        Some(t) if t >= 2 => {
            let pool = pool(t)?;
            py.detach(|| pool.install(|| job(None))).py()
        }
        _ => py.detach(|| job(threads)).py(),
    }
}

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
    on_threads(py, threads, |t| {
        nullspace::batch::rnea(m, qs, vs, as_, &mut out, t)
    })?;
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
    on_threads(py, threads, |t| {
        nullspace::batch::aba(m, qs, vs, ts, &mut out, t)
    })?;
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
    on_threads(py, threads, |t| nullspace::batch::crba(m, qs, &mut out, t))?;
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
    on_threads(py, threads, |t| {
        nullspace::batch::frame_placements(m, qs, &ids, &mut out, t)
    })?;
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
