//! `nullspace.ik` and `nullspace.ik_stack`: position-level inverse kinematics inside the
//! joint limits ([`nullspace::redundancy::ik`]: closed-loop IK iterated as a fixed point,
//! e = target − f(q), q̇ = optimal SNS of ({J_k, K e_k}, velocity box), q ← q ⊕ α Δt q̇, with a
//! line search and random restarts), as ``nullspace ik`` runs it: converged, not reachable
//! (the closest point, and which joint limits stopped it) or stalled.

use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::tasks::{Stack, Task, TaskKind};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{vec_out, vector};
use crate::errors::{IntoPy, argument};
use crate::model::Model;

/// How an IK run ended: ``q`` (nq), ``status`` (``"converged"``, ``"not reachable"``,
/// ``"stalled"``), ``converged``, ``reason`` (why not, as the command line says it),
/// ``residuals`` (per task: name, position in m, orientation in rad), ``at_limit`` (joints
/// held at a position limit that the step wanted to cross), ``singular``, ``iterations`` (of
/// the best run), ``total_iterations``, ``runs``, ``best_run``, ``seconds``.
#[pyclass(module = "nullspace", frozen, get_all)]
pub struct IkResult {
    q: Py<PyArray1<f64>>,
    status: String,
    converged: bool,
    reason: String,
    residuals: Py<PyList>,
    at_limit: Vec<String>,
    singular: bool,
    iterations: usize,
    total_iterations: usize,
    runs: usize,
    best_run: usize,
    seconds: f64,
}

#[pymethods]
impl IkResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let q = self
            .q
            .bind(py)
            .str()
            .map(|s| s.to_string())
            .unwrap_or_default();
        let why = if self.reason.is_empty() {
            String::new()
        } else {
            format!(", reason='{}'", self.reason)
        };
        format!(
            "IkResult(status='{}'{why}, q={q}, iterations={})",
            self.status, self.iterations
        )
    }
}

/// The IK settings of the keyword arguments.
pub(crate) fn settings(
    tolerance: f64,
    max_iterations: usize,
    restarts: usize,
    seed: u64,
) -> IkSettings {
    IkSettings {
        tolerance,
        max_iterations,
        restarts,
        seed,
        ..IkSettings::default()
    }
}

/// Runs the IK of `stack` (tasks with targets) from `q0` (default: the middle of the
/// limits) and returns the result.
pub(crate) fn run(
    py: Python<'_>,
    model: &nullspace::Model,
    stack: Stack,
    q0: Option<&Bound<'_, PyAny>>,
    settings: IkSettings,
    limits: bool,
) -> PyResult<IkResult> {
    let names: Vec<String> = stack.tasks().iter().map(|t| t.name.clone()).collect();
    let mut ik = IkSolver::new(model, stack, settings, limits).py()?;
    let q0 = match q0 {
        Some(q) => vector(q, "q0")?.as_slice().to_vec(),
        None => ik.default_start(),
    };
    let report = py.detach(|| ik.solve(&q0)).py()?;
    let velocities = model.velocity_names();
    let limited: Vec<String> = velocities
        .iter()
        .enumerate()
        .filter(|(j, _)| ik.at_limit().get(*j).copied().unwrap_or(false))
        .map(|(_, n)| n.clone())
        .collect();
    let residuals = PyList::empty(py);
    for (name, r) in names.iter().zip(ik.residuals()) {
        let d = PyDict::new(py);
        d.set_item("name", name)?;
        d.set_item("position", r.position)?;
        d.set_item("orientation", r.orientation)?;
        residuals.append(d)?;
    }
    Ok(IkResult {
        q: vec_out(py, ik.q()).unbind(),
        status: report.status.as_str().into(),
        converged: report.status == IkStatus::Converged,
        reason: report.reason(&limited.iter().map(String::as_str).collect::<Vec<_>>()),
        residuals: residuals.unbind(),
        at_limit: limited,
        singular: report.singular,
        iterations: report.iterations,
        total_iterations: report.total_iterations,
        runs: report.runs,
        best_run: report.best_run,
        seconds: report.seconds,
    })
}

/// IK of one frame: `target` is a position ``[x, y, z]`` or a pose ``[x, y, z, roll,
/// pitch, yaw]`` (R = Rz(yaw) Ry(pitch) Rx(roll), as in URDF). `limits=False` ignores the
/// model's joint limits. Returns an ``IkResult`` (``result.q``, ``result.status``).
#[pyfunction]
#[pyo3(signature = (model, frame, target, q0=None, tolerance=1e-6, max_iterations=500, restarts=0, seed=0, limits=true))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn ik(
    py: Python<'_>,
    model: &Bound<'_, Model>,
    frame: &str,
    target: &Bound<'_, PyAny>,
    q0: Option<&Bound<'_, PyAny>>,
    tolerance: f64,
    max_iterations: usize,
    restarts: usize,
    seed: u64,
    limits: bool,
) -> PyResult<IkResult> {
    let model = model.get().inner.clone();
    let id = model.frame_id(frame).py()?;
    let target = vector(target, "target")?.as_slice().to_vec();
    let kind = match target.len() {
        3 => TaskKind::Position {
            frame: id,
            point: nalgebra::Vector3::zeros(),
            components: vec![0, 1, 2],
        },
        6 => TaskKind::Pose { frame: id },
        n => {
            return Err(argument(format!(
                "target: expected 3 values (x, y, z) or 6 (x, y, z, roll, pitch, yaw), got {n}"
            )));
        }
    };
    let task = Task::new(frame, kind).with_target(target);
    let stack = Stack::sequential(&model, vec![task]).py()?;
    let s = settings(tolerance, max_iterations, restarts, seed);
    run(py, &model, stack, q0, s, limits)
}

/// IK of a whole stack (every task needs a target): the first level driven to the
/// tolerance, the lower levels optimised inside its solutions.
#[pyfunction]
#[pyo3(signature = (stack, q0=None, tolerance=1e-6, max_iterations=500, restarts=0, seed=0, limits=true))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn ik_stack(
    py: Python<'_>,
    stack: &crate::tasks::Stack,
    q0: Option<&Bound<'_, PyAny>>,
    tolerance: f64,
    max_iterations: usize,
    restarts: usize,
    seed: u64,
    limits: bool,
) -> PyResult<IkResult> {
    let s = settings(tolerance, max_iterations, restarts, seed);
    run(py, &stack.model, stack.inner.clone(), q0, s, limits)
}

/// Registers `ik`, `ik_stack` and `IkResult`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<IkResult>()?;
    m.add_function(wrap_pyfunction!(ik, m)?)?;
    m.add_function(wrap_pyfunction!(ik_stack, m)?)?;
    Ok(())
}
