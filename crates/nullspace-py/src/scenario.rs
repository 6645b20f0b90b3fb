//! `nullspace.Scenario`: a scenario file (``docs/scenario-format.md``: a model, a task stack
//! with commands, solver settings, constraints, an input and the simulation settings) and
//! the runs it composes ([`nullspace::io::run`]): its CLIK run, its simulation, its IK and
//! its closed forms.

use std::sync::Arc;

use nullspace::io::scenario as lib;
use nullspace::redundancy::clik::{ClikOutcome, ClikRun};
use nullspace::redundancy::hqp_tasks::HqpLayout;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{rows_out, vec_out};
use crate::errors::{IntoPy, argument};

/// A scenario loaded from TOML: ``Scenario.from_toml(path, params=None)``,
/// ``Scenario.builtin("ex1")`` or ``Scenario.from_str(text)``. `params` overrides named
/// parameters (``{"k": 0.9}``).
#[pyclass(module = "nullspace", frozen)]
pub struct Scenario {
    pub(crate) inner: Arc<lib::Scenario>,
}

/// A CLIK run: ``t`` (N), ``q`` (N, nq), ``qdot`` (N, nv), ``errors`` ({task: (N, m)}),
/// ``sigma_min``, ``damping``, ``scales`` (N, levels), ``solver``, ``outcome``
/// (``"completed"`` or ``"diverged"``), ``steps``, ``steps_scaled``.
#[pyclass(module = "nullspace", frozen, get_all)]
pub struct ClikResult {
    t: Py<PyArray1<f64>>,
    q: Py<PyArray2<f64>>,
    qdot: Py<PyArray2<f64>>,
    errors: Py<PyDict>,
    sigma_min: Py<PyArray2<f64>>,
    damping: Py<PyArray2<f64>>,
    scales: Py<PyArray2<f64>>,
    solver: String,
    outcome: String,
    steps: usize,
    steps_scaled: usize,
}

#[pymethods]
impl ClikResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "ClikResult(solver='{}', outcome='{}', samples={})",
            self.solver,
            self.outcome,
            self.t.bind(py).len().unwrap_or(0)
        )
    }
}

fn table<'py>(
    py: Python<'py>,
    run: &ClikRun,
    field: impl Fn(&nullspace::redundancy::clik::ClikSample) -> Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = run.samples.iter().map(field).collect();
    let width = rows.first().map_or(0, Vec::len);
    let values = rows
        .iter()
        .flat_map(|r| (0..width).map(|i| r.get(i).copied().unwrap_or(f64::NAN)))
        .collect();
    rows_out(py, values, rows.len(), width)
}

fn clik_to_py(py: Python<'_>, sc: &lib::Scenario, run: &ClikRun) -> PyResult<ClikResult> {
    let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
    let errors = PyDict::new(py);
    if let Ok(stack) = sc.stack() {
        for (i, task) in stack.tasks().iter().enumerate() {
            let e = table(py, run, |s| s.errors.get(i).cloned().unwrap_or_default())?;
            errors.set_item(&task.name, e)?;
        }
    }
    let outcome = match run.outcome {
        ClikOutcome::Completed => "completed",
        ClikOutcome::Diverged { .. } => "diverged",
    };
    Ok(ClikResult {
        t: vec_out(py, &t).unbind(),
        q: table(py, run, |s| s.q.clone())?.unbind(),
        qdot: table(py, run, |s| s.qdot.clone())?.unbind(),
        errors: errors.unbind(),
        sigma_min: table(py, run, |s| s.sigma_min.clone())?.unbind(),
        damping: table(py, run, |s| s.damping.clone())?.unbind(),
        scales: table(py, run, |s| s.scales.clone())?.unbind(),
        solver: run.solver.into(),
        outcome: outcome.into(),
        steps: run.steps,
        steps_scaled: run.steps_scaled,
    })
}

fn overrides(params: Option<Vec<(String, f64)>>) -> Vec<(String, f64)> {
    params.unwrap_or_default()
}

#[pymethods]
impl Scenario {
    /// Loads a scenario file (relative paths in it are taken from its folder).
    #[staticmethod]
    #[pyo3(signature = (path, params=None))]
    fn from_toml(
        path: std::path::PathBuf,
        params: Option<Vec<(String, f64)>>,
    ) -> PyResult<Scenario> {
        let spec = path.to_string_lossy().into_owned();
        let inner = lib::load(&spec, &overrides(params)).py()?;
        Ok(Scenario {
            inner: Arc::new(inner),
        })
    }

    /// A built-in scenario: ``"ex1"`` (the exam's 3R arm with two tasks) or ``"ex2"`` (the RP
    /// arm on the line x = k).
    #[staticmethod]
    #[pyo3(signature = (name, params=None))]
    fn builtin(name: &str, params: Option<Vec<(String, f64)>>) -> PyResult<Scenario> {
        let inner = lib::load(&format!("builtin:{name}"), &overrides(params)).py()?;
        Ok(Scenario {
            inner: Arc::new(inner),
        })
    }

    /// A scenario from TOML text (`source` names it in messages; models by built-in name or
    /// absolute path).
    #[staticmethod]
    #[pyo3(signature = (text, source="<string>", params=None))]
    fn from_str(
        text: &str,
        source: &str,
        params: Option<Vec<(String, f64)>>,
    ) -> PyResult<Scenario> {
        let file = lib::parse(text, source).py()?;
        let inner = lib::build(file, source, None, &overrides(params)).py()?;
        Ok(Scenario {
            inner: Arc::new(inner),
        })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.file.name.clone()
    }

    /// The model (with the scenario's model options and parameters).
    #[getter]
    fn model(&self) -> crate::model::Model {
        crate::model::Model {
            inner: Arc::new(self.inner.model.clone()),
        }
    }

    /// The task stack (``None`` without ``[[tasks]]``).
    #[getter]
    fn stack(&self) -> Option<crate::tasks::Stack> {
        let stack = self.inner.stack.as_ref()?;
        let layout = self
            .inner
            .hqp
            .clone()
            .unwrap_or_else(|| HqpLayout::of_stack(stack));
        Some(crate::tasks::Stack::from_parts(
            Arc::new(self.inner.model.clone()),
            stack.clone(),
            layout,
        ))
    }

    /// The constraints as a ``ConstraintSet`` (with the scenario's parameters).
    #[getter]
    fn constraints(&self) -> PyResult<crate::constrained::ConstraintSet> {
        let sc = &self.inner;
        let inner = nullspace::constraints::ConstraintSet::with_parameters(
            &sc.model,
            sc.constraints.clone(),
            &sc.parameters,
        )
        .py()?;
        Ok(crate::constrained::ConstraintSet {
            model: Arc::new(sc.model.clone()),
            inner,
        })
    }

    /// The initial configuration q0.
    #[getter]
    fn initial_q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.inner.initial_q)
    }

    /// The initial velocity.
    #[getter]
    fn initial_v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.inner.initial_v)
    }

    /// The scenario's parameters.
    #[getter]
    fn parameters(&self) -> std::collections::BTreeMap<String, f64> {
        self.inner.parameters.clone()
    }

    /// Runs the CLIK of the scenario with its own solver (``method=None``) or with
    /// ``"exact"`` / ``"damped"`` (the scenario's other ``[solver]`` settings). Returns a
    /// ``ClikResult``.
    #[pyo3(signature = (method=None))]
    fn clik(&self, py: Python<'_>, method: Option<&str>) -> PyResult<ClikResult> {
        let sc = &self.inner;
        let run = match method {
            None => py.detach(|| nullspace::io::run::clik_scenario(sc)),
            Some(m) => {
                let mut settings = sc.settings.clone();
                settings.method = lib::parse_method(m).py()?;
                py.detach(|| nullspace::io::run::clik(sc, &settings))
            }
        }
        .py()?;
        clik_to_py(py, sc, &run)
    }

    /// Simulates the scenario (its input, constraints and ``[simulation]`` settings);
    /// `duration` overrides the file's. Returns a ``SimulationResult``.
    #[pyo3(signature = (duration=None))]
    fn simulate(
        &self,
        py: Python<'_>,
        duration: Option<f64>,
    ) -> PyResult<crate::simulate::SimulationResult> {
        let mut sc = (*self.inner).clone();
        if let Some(d) = duration {
            if !(d.is_finite() && d > 0.0) {
                return Err(argument(format!("duration: expected seconds > 0, got {d}")));
            }
            sc.simulation.duration = d;
        }
        let result = py
            .detach(|| nullspace::io::run::simulate(&sc, &mut |_t| {}))
            .py()?;
        crate::simulate::to_py(py, &result)
    }

    /// The IK of the scenario's whole stack, every task at its target at time `at` (default
    /// the CLIK duration), from the scenario's q0, as ``nullspace ik SCENARIO``.
    #[pyo3(signature = (at=None, tolerance=1e-6, max_iterations=500, restarts=0, seed=0, limits=true))]
    #[allow(clippy::too_many_arguments)]
    fn ik(
        &self,
        py: Python<'_>,
        at: Option<f64>,
        tolerance: f64,
        max_iterations: usize,
        restarts: usize,
        seed: u64,
        limits: bool,
    ) -> PyResult<crate::ik::IkResult> {
        let sc = &self.inner;
        let (stack, _) = nullspace::io::run::ik_stack(sc, at.unwrap_or(sc.duration)).py()?;
        let q0 = vec_out(py, &sc.initial_q).into_any();
        let settings = crate::ik::settings(tolerance, max_iterations, restarts, seed);
        crate::ik::run(py, &sc.model, stack, Some(&q0), settings, limits)
    }

    fn __repr__(&self) -> String {
        let sc = &self.inner;
        let tasks = sc.stack.as_ref().map_or(0, |s| s.tasks().len());
        format!(
            "Scenario('{}': model '{}', {tasks} tasks, {} constraints)",
            sc.file.name,
            sc.model.name(),
            sc.constraints.len()
        )
    }
}

/// Registers `Scenario` and `ClikResult`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scenario>()?;
    m.add_class::<ClikResult>()?;
    Ok(())
}
