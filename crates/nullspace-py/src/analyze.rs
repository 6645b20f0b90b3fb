//! `nullspace.analyze` and `nullspace.analyze_batch`: the singularity analysis of a stack
//! ([`nullspace::singularity`]: per task rank, singular values, manipulability √det(J Jᵀ),
//! condition number, lost directions and null motions; per level the projected Jacobian
//! J_k P_{k−1} and the freedom the levels above leave; J_E; the classification regular /
//! near_singular / task_singular / algorithmic_singular, Siciliano & Slotine 1991,
//! Chiaverini 1997).
//!
//! `analyze_batch` runs the analysis over an (N, nq) array of configurations across cores
//! (`nullspace::batch::map_rows`: rayon, one workspace per worker), with the GIL released,
//! and returns arrays.

use nullspace::singularity::{self, AnalysisSettings, StackAnalysis};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{batch, mat_out, rows_out, vec_out};
use crate::errors::{IntoPy, argument, to_py};
use crate::tasks::Stack;

/// The analysis of a stack at one configuration. ``kind`` is the class; ``tasks``,
/// ``levels`` and ``extended`` hold the numbers; ``repr()`` reads as ``nullspace analyze``.
#[pyclass(module = "nullspace", frozen)]
pub struct Analysis {
    inner: StackAnalysis,
}

fn list_of_arrays<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for r in rows {
        out.append(vec_out(py, r))?;
    }
    Ok(out)
}

#[pymethods]
impl Analysis {
    /// The class: ``"regular"``, ``"near_singular"``, ``"task_singular"`` or
    /// ``"algorithmic_singular"``.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.classification.kind.as_str()
    }

    /// The classification in words (which tasks, levels or pairs, and why).
    #[getter]
    fn description(&self) -> &str {
        &self.inner.classification.description
    }

    /// The classification as a dict: kind, tasks, levels (1-based), condition_number,
    /// conflicts (pairs of levels), description.
    #[getter]
    fn classification<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = &self.inner.classification;
        let d = PyDict::new(py);
        d.set_item("kind", c.kind.as_str())?;
        d.set_item("tasks", c.tasks.clone())?;
        d.set_item("levels", c.levels.clone())?;
        d.set_item("condition_number", c.condition_number)?;
        d.set_item("conflicts", c.conflicts.clone())?;
        d.set_item("description", &c.description)?;
        Ok(d)
    }

    /// Per task: name, jacobian, rank, singular_values, manipulability, condition_number,
    /// lost_directions (task directions of the zero singular values), null_motions (a basis
    /// of the null space of J), singular.
    #[getter]
    fn tasks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for t in &self.inner.tasks {
            let d = PyDict::new(py);
            d.set_item("name", &t.name)?;
            d.set_item("jacobian", mat_out(py, &t.jacobian))?;
            d.set_item("rank", t.rank)?;
            d.set_item("singular_values", vec_out(py, &t.singular_values))?;
            d.set_item("manipulability", t.manipulability)?;
            d.set_item("condition_number", t.condition_number)?;
            d.set_item("lost_directions", list_of_arrays(py, &t.lost_directions)?)?;
            d.set_item("null_motions", list_of_arrays(py, &t.null_motions)?)?;
            d.set_item("singular", t.is_singular())?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Per level: tasks (indices), dim, rank, projected_rank, projected_singular_values,
    /// freedom (left by the levels above), expected_rank, sigma_min (of J_k P_{k−1}),
    /// condition_number, over_determined.
    #[getter]
    fn levels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for l in &self.inner.levels {
            let d = PyDict::new(py);
            d.set_item("tasks", l.tasks.clone())?;
            d.set_item("dim", l.dim)?;
            d.set_item("rank", l.rank)?;
            d.set_item("projected_rank", l.projected_rank)?;
            d.set_item(
                "projected_singular_values",
                vec_out(py, &l.projected_singular_values),
            )?;
            d.set_item("freedom", l.freedom)?;
            d.set_item("expected_rank", l.expected_rank)?;
            d.set_item("sigma_min", l.projected_sigma_min)?;
            d.set_item("condition_number", l.condition_number)?;
            d.set_item("over_determined", l.is_over_determined())?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The extended Jacobian J_E = [J_1; …; J_K]: jacobian, rank, singular_values, det
    /// (``None`` unless square).
    #[getter]
    fn extended<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.inner.extended;
        let d = PyDict::new(py);
        d.set_item("jacobian", mat_out(py, &e.jacobian))?;
        d.set_item("rank", e.rank)?;
        d.set_item("singular_values", vec_out(py, &e.singular_values))?;
        d.set_item("det", e.det)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let a = &self.inner;
        let mut s = format!("Analysis: {}", a.classification.kind.as_str());
        if !a.classification.description.is_empty() {
            s += &format!(" ({})", a.classification.description);
        }
        for t in &a.tasks {
            let smin = t.singular_values.last().copied().unwrap_or(0.0);
            s += &format!(
                "\n  task {:<12} rank {} of {}, sigma_min {smin:.4e}, manipulability {:.4e}",
                t.name,
                t.rank,
                t.jacobian.nrows(),
                t.manipulability
            );
        }
        for (k, l) in a.levels.iter().enumerate() {
            s += &format!(
                "\n  level {}: projected rank {} (expected {}, freedom {}), sigma_min {:.4e}",
                k + 1,
                l.projected_rank,
                l.expected_rank,
                l.freedom,
                l.projected_sigma_min
            );
        }
        if let Some(det) = a.extended.det {
            s += &format!("\n  det J_E = {det:.6e}");
        }
        s
    }
}

fn settings(rank_tolerance: f64, near_singular_ratio: f64) -> AnalysisSettings {
    AnalysisSettings {
        rank_tolerance,
        near_singular_ratio,
    }
}

/// The singularity analysis of `stack` at `q` (see the module docs of
/// ``nullspace::singularity``): returns an ``Analysis``.
#[pyfunction]
#[pyo3(signature = (stack, q, rank_tolerance=1e-9, near_singular_ratio=1e-3))]
pub(crate) fn analyze(
    stack: &Stack,
    q: &Bound<'_, PyAny>,
    rank_tolerance: f64,
    near_singular_ratio: f64,
) -> PyResult<Analysis> {
    let (state, _) = stack.evaluated(q, None)?;
    let inner = singularity::analyze(
        &stack.inner,
        &state,
        &settings(rank_tolerance, near_singular_ratio),
    )
    .py()?;
    Ok(Analysis { inner })
}

/// Codes of the classes in `analyze_batch`'s ``kind`` array.
const KINDS: [&str; 4] = [
    "regular",
    "near_singular",
    "task_singular",
    "algorithmic_singular",
];

/// The analysis of `stack` at every row of `qs` (N, nq), across cores with the GIL
/// released (``nullspace::batch::map_rows``: rayon, one workspace per worker): a dict of
/// arrays ``kind`` (N, int8 codes into ``kinds``), ``kinds`` (the names), ``sigma_min`` (N,
/// levels: σ_min of J_k P_{k−1}), ``condition_number`` (N: of the classification) and
/// ``det`` (N: det J_E, NaN unless square). `threads`: the number of worker threads
/// (default: rayon's global pool).
#[pyfunction]
#[pyo3(signature = (stack, qs, rank_tolerance=1e-9, near_singular_ratio=1e-3, threads=None))]
pub(crate) fn analyze_batch<'py>(
    py: Python<'py>,
    stack: &Stack,
    qs: &Bound<'py, PyAny>,
    rank_tolerance: f64,
    near_singular_ratio: f64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let qs = batch(qs, "qs")?;
    let nq = stack.model.nq();
    if qs.cols != nq {
        return Err(argument(format!(
            "qs: expected {nq} columns (nq), got {}",
            qs.cols
        )));
    }
    let (values, n) = (qs.values(), qs.rows);
    let settings = settings(rank_tolerance, near_singular_ratio);
    let (model, inner) = (&stack.model, &stack.inner);
    let levels = inner.levels().len();
    // per row: kind code, condition number, det J_E, then σ_min of each level
    let width = 3 + levels;
    let mut out = vec![0.0; n * width];
    py.detach(|| {
        nullspace::batch::map_rows(model, n, &mut out, width, threads, |model, data, i, row| {
            let mut state = inner.state(model);
            let q = values.get(i * nq..(i + 1) * nq).unwrap_or(&[]);
            inner.evaluate(model, data, &mut state, q, None)?;
            let a = singularity::analyze(inner, &state, &settings)?;
            let kind = a.classification.kind.as_str();
            row[0] = KINDS.iter().position(|k| *k == kind).unwrap_or(0) as f64;
            row[1] = a.classification.condition_number;
            row[2] = a.extended.det.unwrap_or(f64::NAN);
            for (slot, l) in row[3..].iter_mut().zip(&a.levels) {
                *slot = l.projected_sigma_min;
            }
            Ok(())
        })
    })
    .map_err(to_py)?;
    let column = |c: usize| -> Vec<f64> { out.chunks(width).map(|r| r[c]).collect() };
    let kind: Vec<i8> = column(0).iter().map(|&k| k as i8).collect();
    let sigma: Vec<f64> = out.chunks(width).flat_map(|r| r[3..].to_vec()).collect();
    let result = PyDict::new(py);
    result.set_item("kind", PyArray1::from_vec(py, kind))?;
    result.set_item("kinds", KINDS.to_vec())?;
    let sigma: Bound<'py, PyArray2<f64>> = rows_out(py, sigma, n, levels)?;
    result.set_item("sigma_min", sigma)?;
    result.set_item("condition_number", PyArray1::from_vec(py, column(1)))?;
    result.set_item("det", PyArray1::from_vec(py, column(2)))?;
    Ok(result)
}

/// Registers `analyze`, `analyze_batch` and `Analysis`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Analysis>()?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_batch, m)?)?;
    Ok(())
}
