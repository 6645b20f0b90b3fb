//! `nullspace.simulate`: the (constrained) dynamics `B q̈ + n = u + Aᵀλ`, `A q̈ + Ȧq̇ = 0`
//! integrated by RK4, symplectic Euler or adaptive Dormand–Prince 5(4), with Baumgarte
//! stabilisation and/or projection onto the constraints ([`nullspace::sim`]), returning the
//! sampled trajectory as numpy arrays.

use nullspace::sim::constrained::{SimOutcome, SimResult};
use nullspace::sim::{Input, Integrator, Simulation, SimulationSettings};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::constrained::ConstraintSet;
use crate::convert::{rows_out, vec_out, vector};
use crate::errors::{IntoPy, argument};
use crate::model::Model;

/// A simulated run: ``t`` (N), ``q`` (N, nq), ``v`` (N, nv), ``u`` (N, nv), ``lam`` (N, m:
/// λ with ``B q̈ + n = u + Aᵀλ``), ``h`` (N, m), ``energy`` (N), ``scales`` (N, levels: the
/// task-space control's SNS scales, empty otherwise), ``summary`` (max_h, max_a_qdot,
/// energy_start, energy_end, energy_drift, steps, rejected, wall_time, outcome, and for a
/// diverged or cut run its time and reason), ``limits`` (joints that left their limits),
/// ``row_labels``.
#[pyclass(module = "nullspace", frozen, get_all)]
pub struct SimulationResult {
    t: Py<PyArray1<f64>>,
    q: Py<PyArray2<f64>>,
    v: Py<PyArray2<f64>>,
    u: Py<PyArray2<f64>>,
    lam: Py<PyArray2<f64>>,
    h: Py<PyArray2<f64>>,
    energy: Py<PyArray1<f64>>,
    scales: Py<PyArray2<f64>>,
    summary: Py<PyDict>,
    limits: Py<PyList>,
    row_labels: Vec<String>,
}

#[pymethods]
impl SimulationResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let s = self.summary.bind(py);
        let get = |k: &str| {
            s.get_item(k)
                .ok()
                .flatten()
                .map(|v| v.to_string())
                .unwrap_or_default()
        };
        format!(
            "SimulationResult(outcome={}, samples={}, steps={}, max_h={})",
            get("outcome"),
            self.t.bind(py).len().unwrap_or(0),
            get("steps"),
            get("max_h")
        )
    }
}

fn stacked<'py>(
    py: Python<'py>,
    result: &SimResult,
    width: usize,
    field: impl Fn(&nullspace::sim::constrained::SimSample) -> &[f64],
) -> PyResult<Py<PyArray2<f64>>> {
    let n = result.samples.len();
    let mut values = Vec::with_capacity(n * width);
    for s in &result.samples {
        let row = field(s);
        values.extend((0..width).map(|i| row.get(i).copied().unwrap_or(f64::NAN)));
    }
    Ok(rows_out(py, values, n, width)?.unbind())
}

/// The Python form of a library run.
pub(crate) fn to_py(py: Python<'_>, r: &SimResult) -> PyResult<SimulationResult> {
    let first = r.samples.first();
    let width = |f: &dyn Fn(&nullspace::sim::constrained::SimSample) -> usize| first.map_or(0, f);
    let (nq, nv) = (width(&|s| s.q.len()), width(&|s| s.v.len()));
    let (m, k) = (width(&|s| s.lambda.len()), width(&|s| s.scales.len()));
    let t: Vec<f64> = r.samples.iter().map(|s| s.t).collect();
    let energy: Vec<f64> = r.samples.iter().map(|s| s.energy).collect();
    let summary = PyDict::new(py);
    let sm = &r.summary;
    summary.set_item("max_h", sm.max_h)?;
    summary.set_item("max_a_qdot", sm.max_a_qdot)?;
    summary.set_item("energy_start", sm.energy_start)?;
    summary.set_item("energy_end", sm.energy_end)?;
    summary.set_item("energy_drift", sm.energy_drift)?;
    summary.set_item("steps", sm.steps)?;
    summary.set_item("rejected", sm.rejected)?;
    summary.set_item("wall_time", sm.wall_time)?;
    match &sm.outcome {
        SimOutcome::Completed => summary.set_item("outcome", "completed")?,
        SimOutcome::Diverged { t, reason } => {
            summary.set_item("outcome", "diverged")?;
            summary.set_item("at", *t)?;
            summary.set_item("reason", reason)?;
        }
        SimOutcome::StepLimit { t, steps } => {
            summary.set_item("outcome", "step_limit")?;
            summary.set_item("at", *t)?;
            summary.set_item("reason", format!("the step limit ({steps}) was spent"))?;
        }
    }
    let limits = PyList::empty(py);
    for l in &r.limits {
        let d = PyDict::new(py);
        d.set_item("joint", &l.joint)?;
        d.set_item("kind", format!("{:?}", l.kind).to_lowercase())?;
        d.set_item("limit", l.limit)?;
        d.set_item("first_t", l.first_t)?;
        d.set_item("worst_t", l.worst_t)?;
        d.set_item("worst_value", l.worst_value)?;
        d.set_item("excess", l.excess)?;
        limits.append(d)?;
    }
    Ok(SimulationResult {
        t: vec_out(py, &t).unbind(),
        q: stacked(py, r, nq, |s| &s.q)?,
        v: stacked(py, r, nv, |s| &s.v)?,
        u: stacked(py, r, nv, |s| &s.u)?,
        lam: stacked(py, r, m, |s| &s.lambda)?,
        h: stacked(py, r, m, |s| &s.h)?,
        energy: vec_out(py, &energy).unbind(),
        scales: stacked(py, r, k, |s| &s.scales)?,
        summary: summary.unbind(),
        limits: limits.unbind(),
        row_labels: r.row_labels.clone(),
    })
}

/// The input of the keyword arguments: a constant `u`, or PD gains toward (q_d, v_d).
fn input_of(
    nv: usize,
    u: Option<&Bound<'_, PyAny>>,
    pd: Option<&Bound<'_, PyDict>>,
) -> PyResult<Input> {
    match (u, pd) {
        (Some(_), Some(_)) => Err(argument("simulate: give u or pd, not both")),
        (Some(u), None) => Ok(Input::Constant(vector(u, "u")?.as_slice().to_vec())),
        (None, None) => Ok(Input::Constant(vec![0.0; nv])),
        (None, Some(pd)) => {
            let get = |k: &str| -> PyResult<Vec<f64>> {
                match pd.get_item(k)? {
                    Some(x) => Ok(vector(&x, &format!("pd['{k}']"))?.as_slice().to_vec()),
                    None => Err(argument(format!("pd: needs '{k}'"))),
                }
            };
            let v = match pd.get_item("v")? {
                Some(x) => vector(&x, "pd['v']")?.as_slice().to_vec(),
                None => vec![0.0; nv],
            };
            let gravity_compensation = match pd.get_item("gravity_compensation")? {
                Some(x) => x.extract()?,
                None => false,
            };
            Ok(Input::Pd {
                kp: get("kp")?,
                kd: get("kd")?,
                q: get("q")?,
                v,
                gravity_compensation,
            })
        }
    }
}

fn integrator(name: &str, rtol: f64, atol: f64) -> PyResult<Integrator> {
    match name {
        "rk4" => Ok(Integrator::Rk4),
        "symplectic_euler" | "euler" => Ok(Integrator::SymplecticEuler),
        "rk45" => Ok(Integrator::Rk45 { rtol, atol }),
        other => Err(argument(format!(
            "integrator '{other}': expected \"rk4\", \"symplectic_euler\" or \"rk45\""
        ))),
    }
}

/// Simulates `model` from (q0, v0) (default: neutral, at rest) under the input — a
/// constant torque `u`, or ``pd={"kp": …, "kd": …, "q": …, "v": …,
/// "gravity_compensation": False}`` — with the holonomic `constraints` (a
/// ``ConstraintSet``, optional). `integrator`: ``"rk4"``, ``"symplectic_euler"`` or
/// ``"rk45"`` (with `rtol`, `atol`); `baumgarte=(alpha, beta)`; `project` onto the
/// constraints after each step; `method` ``"kkt"`` or ``"projection"``. The GIL is released
/// while it runs. Returns a ``SimulationResult``.
#[pyfunction]
#[pyo3(signature = (model, q0=None, v0=None, u=None, pd=None, constraints=None, duration=2.0, dt=1e-3, integrator="rk4", sample_dt=0.01, baumgarte=None, project=true, method="kkt", friction=true, max_steps=None, rtol=1e-6, atol=1e-10))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate(
    py: Python<'_>,
    model: &Bound<'_, Model>,
    q0: Option<&Bound<'_, PyAny>>,
    v0: Option<&Bound<'_, PyAny>>,
    u: Option<&Bound<'_, PyAny>>,
    pd: Option<&Bound<'_, PyDict>>,
    constraints: Option<&ConstraintSet>,
    duration: f64,
    dt: f64,
    integrator: &str,
    sample_dt: f64,
    baumgarte: Option<(f64, f64)>,
    project: bool,
    method: &str,
    friction: bool,
    max_steps: Option<f64>,
    rtol: f64,
    atol: f64,
) -> PyResult<SimulationResult> {
    let model = model.get().inner.as_ref().clone();
    let projection_method = match method {
        "kkt" => false,
        "projection" => true,
        other => {
            return Err(argument(format!(
                "method '{other}': expected \"kkt\" or \"projection\""
            )));
        }
    };
    let settings = SimulationSettings {
        integrator: self::integrator(integrator, rtol, atol)?,
        dt,
        duration,
        baumgarte,
        project,
        projection_method,
        sample_dt,
        friction,
        max_steps,
        ..SimulationSettings::default()
    };
    let set = match constraints {
        Some(c) => c.inner.clone(),
        None => nullspace::constraints::ConstraintSet::new(&model, Vec::new()).py()?,
    };
    let input = input_of(model.nv(), u, pd)?;
    let q0 = match q0 {
        Some(q) => vector(q, "q0")?.as_slice().to_vec(),
        None => model.neutral(),
    };
    let v0 = match v0 {
        Some(v) => vector(v, "v0")?.as_slice().to_vec(),
        None => vec![0.0; model.nv()],
    };
    let sim = Simulation::new(model, set, input, settings).with_initial_state(q0, v0);
    let result = py
        .detach(|| nullspace::sim::constrained::simulate(&sim, &mut |_t| {}))
        .py()?;
    to_py(py, &result)
}

/// Registers `simulate` and `SimulationResult`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SimulationResult>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    Ok(())
}
