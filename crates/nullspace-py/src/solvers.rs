//! `nullspace.solve`: the priority solvers on a stack at one state, returning q̇ (or q̈) and a
//! `SolveResult`.
//!
//! | method | solver | equations |
//! |---|---|---|
//! | `exact`, `damped`, `weighted` | [`nullspace::redundancy::PrioritySolver`] | `q̇_k = q̇_{k−1} + (J_k P_{k−1})^# (b_k − J_k q̇_{k−1})` |
//! | `sns`/`fsns` (basic), `osns`/`fosns` (optimal) | [`nullspace::redundancy::sns::SnsSolver`] | per level the largest `s_k ∈ [0, 1]` with `J_k q̇ = s_k b_k` inside `lo ≤ q̇ ≤ hi` |
//! | `hqp` | [`nullspace::redundancy::hqp_tasks::HqpStep`] | lexicographic least slack of equality and inequality rows inside the box |
//!
//! `rhs` gives b per task: ẋ_d + K e at the velocity level; at the acceleration level
//! (`level="acceleration"`, needs `v`) the desired ẍ, and `b = ẍ − J̇q̇`. The box of SNS and HQP
//! is `bounds=(lo, hi)`, or from the model's limits: the velocity box `max(q̇_min, (q_min −
//! q)/dt) ≤ q̇ ≤ min(q̇_max, (q_max − q)/dt)`, or the acceleration box (with
//! `acceleration_limits`) of [`nullspace::redundancy::bounds`].

use nullspace::redundancy::bounds::{ModelLimits, acceleration_box, velocity_box};
use nullspace::redundancy::hqp_tasks::HqpStep;
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::redundancy::{Method, PrioritySettings, PrioritySolver};
use nullspace::tasks::StackState;
use numpy::PyArray1;
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{vec_out, vector};
use crate::errors::{IntoPy, argument};
use crate::tasks::Stack;

/// What a solve achieved: the method, a status, per level the scale factor (1 when met in
/// full), the joints saturated at a bound, and the solver's details per level.
#[pyclass(module = "nullspace", frozen, get_all)]
pub struct SolveResult {
    /// The method used.
    method: String,
    /// Priority solvers: ``"ok"``, or ``"rank_deficient"`` when a level has less rank than
    /// its rows and the freedom left allow (a singularity). SNS: ``"ok"`` (every scale 1),
    /// ``"scaled"`` (a level scaled to fit the box) or ``"infeasible"``. HQP: the worst
    /// level's ``"optimal"``, ``"infeasible"`` (a nonzero slack: the level cannot be met) or
    /// ``"iteration_limit"``.
    status: String,
    /// Task scale factor s_k of each level (1.0 for the priority solvers and HQP).
    scales: Vec<f64>,
    /// Names of the joints at a bound of the box (SNS: the last level's saturated set; HQP:
    /// the box rows at a bound).
    saturated: Vec<String>,
    /// HQP: the slack norm ‖w_k‖ of each level (empty otherwise).
    slacks: Vec<f64>,
    /// HQP: per inequality task, ``"inactive"``, ``"active"`` or ``"violated"``.
    active_set: Py<PyDict>,
    /// One dict per level with the solver's report (rank, sigma_min, damping, achieved,
    /// residual for the priority solvers; rows, rank, scale, iterations, achieved for SNS;
    /// rows, slack, active, iterations, status for HQP).
    levels: Py<PyList>,
}

#[pymethods]
impl SolveResult {
    fn __repr__(&self) -> String {
        let scales: Vec<String> = self.scales.iter().map(|s| format!("{s:.4}")).collect();
        let mut s = format!(
            "SolveResult(method='{}', status='{}', scales=[{}]",
            self.method,
            self.status,
            scales.join(", ")
        );
        if !self.saturated.is_empty() {
            s += &format!(", saturated={:?}", self.saturated);
        }
        if !self.slacks.is_empty() {
            s += &format!(", slacks={:?}", self.slacks);
        }
        s + ")"
    }
}

/// The box `lo ≤ x ≤ hi` of the SNS/HQP solvers.
struct BoxArgs<'a, 'py> {
    bounds: Option<&'a Bound<'py, PyAny>>,
    acceleration_limits: Option<&'a Bound<'py, PyAny>>,
    dt: f64,
    acceleration: bool,
}

fn make_box(
    model: &nullspace::Model,
    q: &[f64],
    v: Option<&[f64]>,
    args: &BoxArgs<'_, '_>,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let n = model.nv();
    if let Some(b) = args.bounds {
        let (lo, hi): (Bound<'_, PyAny>, Bound<'_, PyAny>) = b
            .extract()
            .map_err(|_| argument("bounds: expected a pair (lo, hi) of arrays"))?;
        let (lo, hi) = (vector(&lo, "bounds lo")?, vector(&hi, "bounds hi")?);
        for (name, x) in [("bounds lo", lo.as_slice()), ("bounds hi", hi.as_slice())] {
            if x.len() != n {
                return Err(crate::errors::to_py(nullspace::Error::Dimension {
                    what: name.into(),
                    expected: n,
                    got: x.len(),
                }));
            }
        }
        return Ok((lo.as_slice().to_vec(), hi.as_slice().to_vec()));
    }
    let mut limits = ModelLimits::from_model(model);
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    if args.acceleration {
        let a = args.acceleration_limits.ok_or_else(|| {
            argument(
                "level=\"acceleration\" with SNS/HQP: give bounds=(lo, hi) or acceleration_limits",
            )
        })?;
        limits = limits
            .with_acceleration(vector(a, "acceleration_limits")?.as_slice().to_vec())
            .py()?;
        let v = v.ok_or_else(|| argument("level=\"acceleration\": give v"))?;
        acceleration_box(&limits.view(), q, v, args.dt, &mut lo, &mut hi).py()?;
    } else {
        velocity_box(&limits.view(), q, args.dt, &mut lo, &mut hi).py()?;
    }
    Ok((lo, hi))
}

/// The right-hand sides per task, from a list (task order) or a dict by name.
fn read_rhs(stack: &Stack, rhs: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<f64>>> {
    let tasks = stack.inner.tasks();
    if let Ok(d) = rhs.cast::<PyDict>() {
        for key in d.keys() {
            let name: String = key.extract()?;
            stack.inner.task_index(&name).py()?;
        }
        return tasks
            .iter()
            .map(|t| match d.get_item(&t.name)? {
                Some(x) => Ok(vector(&x, &format!("rhs['{}']", t.name))?
                    .as_slice()
                    .to_vec()),
                None => Ok(vec![0.0; t.dim()]),
            })
            .collect();
    }
    let list: Vec<Bound<'_, PyAny>> = rhs.try_iter()?.collect::<PyResult<_>>()?;
    if list.len() != tasks.len() {
        return Err(argument(format!(
            "rhs: expected one array per task ({}), got {}",
            tasks.len(),
            list.len()
        )));
    }
    list.iter()
        .zip(tasks)
        .map(|(x, t)| {
            Ok(vector(x, &format!("rhs['{}']", t.name))?
                .as_slice()
                .to_vec())
        })
        .collect()
}

/// Row-major level Jacobians and right-hand sides (drift subtracted when `acceleration`).
fn level_rows(
    stack: &Stack,
    state: &StackState,
    rhs: &[Vec<f64>],
    acceleration: bool,
) -> PyResult<Vec<(Vec<f64>, Vec<f64>)>> {
    let n = stack.inner.nv();
    let mut out = Vec::new();
    for level in stack.inner.levels() {
        let (mut j, mut b) = (Vec::new(), Vec::new());
        for &t in level {
            let (jt, r) = (&state.jacobians[t], &rhs[t]);
            if r.len() != jt.nrows() {
                return Err(crate::errors::to_py(nullspace::Error::Dimension {
                    what: format!("rhs of task '{}'", stack.inner.tasks()[t].name),
                    expected: jt.nrows(),
                    got: r.len(),
                }));
            }
            for i in 0..jt.nrows() {
                j.extend((0..n).map(|c| jt[(i, c)]));
                b.push(
                    r[i] - if acceleration {
                        state.drifts[t][i]
                    } else {
                        0.0
                    },
                );
            }
        }
        out.push((j, b));
    }
    Ok(out)
}

fn dict<'py>(py: Python<'py>, items: &[(&str, Bound<'py, PyAny>)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(*k, v)?;
    }
    Ok(d)
}

fn any<'py, T: IntoPyObject<'py>>(py: Python<'py>, x: T) -> PyResult<Bound<'py, PyAny>> {
    x.into_bound_py_any(py)
}

struct Solved {
    x: Vec<f64>,
    result: SolveResult,
}

fn priority(
    py: Python<'_>,
    stack: &Stack,
    state: &StackState,
    rhs: &[Vec<f64>],
    settings: PrioritySettings,
    acceleration: bool,
    method: &str,
) -> PyResult<Solved> {
    let mut solver =
        PrioritySolver::new(stack.inner.nv(), &stack.inner.level_dims(), settings).py()?;
    if acceleration {
        solver
            .load_stack_acceleration(&stack.inner, state, rhs)
            .py()?;
    } else {
        solver.load_stack(&stack.inner, state, rhs).py()?;
    }
    let mut x = vec![0.0; stack.inner.nv()];
    solver.solve(&mut x).py()?;
    solver.refine_sigma_min();
    let levels = PyList::empty(py);
    for r in solver.reports() {
        levels.append(dict(
            py,
            &[
                ("rows", any(py, r.dim)?),
                ("rank", any(py, r.rank)?),
                ("sigma_min", any(py, r.sigma_min)?),
                ("damping", any(py, r.damping)?),
                ("achieved", vec_out(py, &r.achieved).into_any()),
                ("residual", vec_out(py, &r.residual).into_any()),
            ],
        )?)?;
    }
    // a level short of the rank its rows and the freedom left allow (an over-determined
    // level, such as a posture below a pose, is not)
    let mut freedom = stack.inner.nv();
    let mut full = true;
    for r in solver.reports() {
        full &= r.rank >= r.dim.min(freedom);
        freedom = freedom.saturating_sub(r.rank);
    }
    Ok(Solved {
        x,
        result: SolveResult {
            method: method.into(),
            status: if full { "ok" } else { "rank_deficient" }.into(),
            scales: vec![1.0; solver.reports().len()],
            saturated: Vec::new(),
            slacks: Vec::new(),
            active_set: PyDict::new(py).unbind(),
            levels: levels.unbind(),
        },
    })
}

fn sns(
    py: Python<'_>,
    stack: &Stack,
    rows: &[(Vec<f64>, Vec<f64>)],
    (lo, hi): (&[f64], &[f64]),
    variant: SnsVariant,
    rank_tolerance: f64,
    method: &str,
) -> PyResult<Solved> {
    let n = stack.inner.nv();
    let max_rows = rows.iter().map(|r| r.1.len()).max().unwrap_or(1);
    let mut solver = SnsSolver::new(n, max_rows, rows.len()).py()?;
    solver.rank_tolerance = rank_tolerance;
    solver.set_bounds(lo, hi).py()?;
    for (j, b) in rows {
        solver.push_level(j, b).py()?;
    }
    let x = solver.solve(variant).py()?.to_vec();
    let names = stack.model.velocity_names();
    let last = solver.reports().len().saturating_sub(1);
    let saturated = solver
        .saturated(last)
        .iter()
        .zip(&names)
        .filter(|(s, _)| **s)
        .map(|(_, n)| n.clone())
        .collect();
    let levels = PyList::empty(py);
    for r in solver.reports() {
        levels.append(dict(
            py,
            &[
                ("rows", any(py, r.rows)?),
                ("rank", any(py, r.rank)?),
                ("scale", any(py, r.scale)?),
                ("iterations", any(py, r.iterations)?),
                ("saturated", any(py, r.saturated)?),
                ("residual", any(py, r.residual)?),
                ("achieved", any(py, r.achieved)?),
                ("infeasible", any(py, r.infeasible)?),
            ],
        )?)?;
    }
    let reports = solver.reports();
    let status = if reports.iter().any(|r| r.infeasible) {
        "infeasible"
    } else if reports.iter().any(|r| r.scale < 1.0) {
        "scaled"
    } else {
        "ok"
    };
    Ok(Solved {
        x,
        result: SolveResult {
            method: method.into(),
            status: status.into(),
            scales: reports.iter().map(|r| r.scale).collect(),
            saturated,
            slacks: Vec::new(),
            active_set: PyDict::new(py).unbind(),
            levels: levels.unbind(),
        },
    })
}

#[allow(clippy::too_many_arguments)]
fn hqp(
    py: Python<'_>,
    stack: &Stack,
    state: &StackState,
    data: &mut nullspace::Data,
    rhs: &[Vec<f64>],
    q: &[f64],
    (lo, hi): (&[f64], &[f64]),
    rank_tolerance: f64,
) -> PyResult<Solved> {
    let model = &stack.model;
    let mut step = HqpStep::new(model, &stack.inner, &stack.layout, rank_tolerance).py()?;
    let x = step
        .solve(model, data, &stack.inner, state, rhs, q, lo, hi)
        .py()?
        .to_vec();
    let reports = step.solver().reports();
    let levels = PyList::empty(py);
    for (r, slack) in reports.iter().zip(step.slacks()) {
        levels.append(dict(
            py,
            &[
                ("rows", any(py, r.rows)?),
                ("slack", any(py, *slack)?),
                ("active", any(py, r.active)?),
                ("iterations", any(py, r.iterations)?),
                ("status", any(py, r.status.as_str())?),
            ],
        )?)?;
    }
    let status = reports
        .iter()
        .map(|r| r.status)
        .max_by_key(|s| *s as u8)
        .map_or("optimal", |s| s.as_str());
    let active = PyDict::new(py);
    for (t, s) in step.layout().inequalities.iter().zip(step.states()) {
        active.set_item(&t.name, s.as_str())?;
    }
    let names = model.velocity_names();
    let saturated = step
        .solver()
        .box_states()
        .iter()
        .zip(&names)
        .filter(|(s, _)| !matches!(s, nullspace::redundancy::hqp::RowState::Inactive))
        .map(|(_, n)| n.clone())
        .collect();
    Ok(Solved {
        x,
        result: SolveResult {
            method: "hqp".into(),
            status: status.into(),
            scales: vec![1.0; reports.len()],
            saturated,
            slacks: step.slacks().to_vec(),
            active_set: active.unbind(),
            levels: levels.unbind(),
        },
    })
}

/// `level` as "is it the acceleration level"; that level needs `v` (`has_v`).
fn parse_level(level: &str, has_v: bool) -> PyResult<bool> {
    let acceleration = match level {
        "velocity" => false,
        "acceleration" => true,
        other => {
            return Err(argument(format!(
                "level '{other}': expected \"velocity\" or \"acceleration\""
            )));
        }
    };
    if acceleration && !has_v {
        return Err(argument(
            "level=\"acceleration\": give v (the drifts J̇q̇ need it)",
        ));
    }
    Ok(acceleration)
}

/// The error for a method name `solve` does not know.
fn unknown_method(name: &str) -> PyErr {
    crate::errors::to_py(nullspace::Error::UnknownName {
        kind: "method",
        name: name.into(),
        known: [
            "exact", "damped", "weighted", "sns", "osns", "fsns", "fosns", "hqp",
        ]
        .map(String::from)
        .to_vec(),
    })
}

/// What every method of one `solve` call reads: the stack evaluated at q, the right-hand
/// sides, the level and the rank tolerance.
struct Call<'a, 'py> {
    py: Python<'py>,
    stack: &'a Stack,
    state: &'a StackState,
    rhs: &'a [Vec<f64>],
    method: &'a str,
    acceleration: bool,
    rank_tolerance: f64,
}

impl Call<'_, '_> {
    /// The exact, damped and weighted methods.
    fn priority(&self, settings: PrioritySettings) -> PyResult<Solved> {
        let (py, stack, state) = (self.py, self.stack, self.state);
        priority(
            py,
            stack,
            state,
            self.rhs,
            settings,
            self.acceleration,
            self.method,
        )
    }

    /// The SNS methods (`osns`/`fosns` the optimal variant) in the box `(lo, hi)` that
    /// `boxed` makes.
    fn sns(&self, boxed: impl FnOnce() -> PyResult<(Vec<f64>, Vec<f64>)>) -> PyResult<Solved> {
        let variant = if self.method.contains('o') {
            SnsVariant::Optimal
        } else {
            SnsVariant::Basic
        };
        let rows = level_rows(self.stack, self.state, self.rhs, self.acceleration)?;
        let (lo, hi) = boxed()?;
        let tol = self.rank_tolerance;
        sns(
            self.py,
            self.stack,
            &rows,
            (&lo, &hi),
            variant,
            tol,
            self.method,
        )
    }

    /// The HQP (velocity level only) in the box `(lo, hi)` that `boxed` makes.
    fn hqp(
        &self,
        data: &mut nullspace::Data,
        q: &[f64],
        boxed: impl FnOnce() -> PyResult<(Vec<f64>, Vec<f64>)>,
    ) -> PyResult<Solved> {
        if self.acceleration {
            return Err(argument("method=\"hqp\": the velocity level only"));
        }
        let (lo, hi) = boxed()?;
        let (py, stack, state, rhs) = (self.py, self.stack, self.state, self.rhs);
        hqp(
            py,
            stack,
            state,
            data,
            rhs,
            q,
            (&lo, &hi),
            self.rank_tolerance,
        )
    }
}

/// Solves the stack at `q` with `method`: returns ``(dq, result)``, dq a numpy array of nv
/// (q̇, or q̈ at the acceleration level) and a ``SolveResult``.
///
/// `rhs`: per task (a list in task order, or a dict by name; missing names are 0) b =
/// ẋ_d + K e, or at the acceleration level the desired ẍ. `method`: ``exact``, ``damped``,
/// ``weighted`` (with `weights`), ``sns``/``fsns``, ``osns``/``fosns``, ``hqp``. The box of
/// SNS and HQP: `bounds=(lo, hi)`, else the model's limits over `dt`
/// (``acceleration_limits`` at the acceleration level). Raises ``ArgumentError`` for
/// sizes, names and settings, ``NumericError`` for non-finite results.
#[pyfunction]
#[pyo3(signature = (stack, q, rhs, method="exact", v=None, level="velocity", bounds=None, dt=0.01, acceleration_limits=None, rank_tolerance=1e-9, damping_threshold=0.05, max_damping=0.05, weights=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve<'py>(
    py: Python<'py>,
    stack: &Stack,
    q: &Bound<'py, PyAny>,
    rhs: &Bound<'py, PyAny>,
    method: &str,
    v: Option<&Bound<'py, PyAny>>,
    level: &str,
    bounds: Option<&Bound<'py, PyAny>>,
    dt: f64,
    acceleration_limits: Option<&Bound<'py, PyAny>>,
    rank_tolerance: f64,
    damping_threshold: f64,
    max_damping: f64,
    weights: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, SolveResult)> {
    let acceleration = parse_level(level, v.is_some())?;
    if method != "hqp" && !stack.layout.inequalities.is_empty() {
        return Err(argument(format!(
            "method '{method}': the stack has inequality tasks, which only method=\"hqp\" takes"
        )));
    }
    let rhs = read_rhs(stack, rhs)?;
    let (state, mut data) = stack.evaluated(q, v)?;
    let qv = vector(q, "q")?;
    let vv = v.map(|v| vector(v, "v")).transpose()?;
    let call = Call {
        py,
        stack,
        state: &state,
        rhs: &rhs,
        method,
        acceleration,
        rank_tolerance,
    };
    let box_args = BoxArgs {
        bounds,
        acceleration_limits,
        dt,
        acceleration,
    };
    let boxed = || {
        make_box(
            &stack.model,
            qv.as_slice(),
            vv.as_ref().map(|v| v.as_slice()),
            &box_args,
        )
    };
    let settings = |m: Method, w: Option<Vec<f64>>| PrioritySettings {
        method: m,
        rank_tolerance,
        damping_threshold,
        max_damping,
        weights: w,
        ..Default::default()
    };
    let solved = match method {
        "exact" | "damped" => {
            let m = if method == "exact" {
                Method::Exact
            } else {
                Method::Damped
            };
            let w = weights
                .map(|w| vector(w, "weights").map(|w| w.as_slice().to_vec()))
                .transpose()?;
            call.priority(settings(m, w))?
        }
        "weighted" => {
            let w = weights.ok_or_else(|| argument("method=\"weighted\": give weights"))?;
            let w = vector(w, "weights")?.as_slice().to_vec();
            call.priority(settings(Method::Exact, Some(w)))?
        }
        "sns" | "fsns" | "osns" | "fosns" => call.sns(boxed)?,
        "hqp" => call.hqp(&mut data, qv.as_slice(), boxed)?,
        other => return Err(unknown_method(other)),
    };
    Ok((vec_out(py, &solved.x), solved.result))
}

/// Registers `solve` and `SolveResult`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SolveResult>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    Ok(())
}
