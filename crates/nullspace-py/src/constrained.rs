//! `nullspace.Constraint`, `nullspace.ConstraintSet` and `nullspace.constrained_dynamics`:
//! holonomic constraints h(q) = 0 with A = ∂h/∂q and the drift Ȧq̇
//! ([`nullspace::constraints`]), and the constrained dynamics
//!
//! ```text
//! B(q) q̈ + n(q, q̇) = u + Aᵀ λ,   A q̈ + Ȧq̇ = 0,   n = c + g
//! ```
//!
//! (the sign of λ: the constraint force Aᵀλ is added to the applied forces u), by the KKT
//! solve (Schur complement S = A B⁻¹ Aᵀ) or the exam's projection with the dynamically
//! consistent pseudoinverse A_B^# = B⁻¹Aᵀ(A B⁻¹Aᵀ)⁻¹ and N = I − Aᵀ (A_B^#)ᵀ
//! ([`nullspace::constrained`]).

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::{DMatrix, Vector3};
use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::{self as lib, ConstraintKind};
use nullspace::dynamics;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{mat_out, vec_out, vector};
use crate::errors::{IntoPy, argument};
use crate::model::Model;

/// One holonomic constraint h(q) = 0 (frames by name). Make one with
/// ``Constraint.point_coordinate`` (the exam's x = k), ``point_on_line``, ``point_on_plane``,
/// ``point_at_position``, ``point_to_point``, ``weld``, ``joint_value``, ``linear`` or
/// ``formula``.
#[pyclass(module = "nullspace", frozen)]
#[derive(Debug, Clone)]
pub struct Constraint {
    pub(crate) inner: lib::Constraint,
}

fn v3(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Vector3<f64>> {
    crate::tasks::point3(obj, name).map(Vector3::from)
}

fn component(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(i) = obj.extract::<usize>() {
        return Ok(i);
    }
    match obj.extract::<String>().ok().as_deref() {
        Some("x") => Ok(0),
        Some("y") => Ok(1),
        Some("z") => Ok(2),
        _ => Err(argument(format!(
            "component: expected \"x\", \"y\", \"z\" or 0, 1, 2, got {obj}"
        ))),
    }
}

fn make(name: String, kind: ConstraintKind) -> Constraint {
    Constraint {
        inner: lib::Constraint::new(name, kind),
    }
}

#[pymethods]
impl Constraint {
    /// One world coordinate of `point` of `frame` held at `value`: h = p_c − value.
    #[staticmethod]
    #[pyo3(signature = (name, frame, component, value, point=None))]
    fn point_coordinate(
        name: String,
        frame: String,
        component: &Bound<'_, PyAny>,
        value: f64,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Constraint> {
        let kind = ConstraintKind::PointCoordinate {
            frame,
            point: v3(point, "point")?,
            component: self::component(component)?,
            value,
        };
        Ok(make(name, kind))
    }

    /// `point` of `frame` on the line through `line_point` along `direction` (2 rows).
    #[staticmethod]
    #[pyo3(signature = (name, frame, line_point, direction, point=None))]
    fn point_on_line(
        name: String,
        frame: String,
        line_point: &Bound<'_, PyAny>,
        direction: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Constraint> {
        let kind = ConstraintKind::PointOnLine {
            frame,
            point: v3(point, "point")?,
            line_point: v3(Some(line_point), "line_point")?,
            direction: v3(Some(direction), "direction")?,
        };
        Ok(make(name, kind))
    }

    /// `point` of `frame` on the plane through `plane_point` with `normal` (1 row).
    #[staticmethod]
    #[pyo3(signature = (name, frame, plane_point, normal, point=None))]
    fn point_on_plane(
        name: String,
        frame: String,
        plane_point: &Bound<'_, PyAny>,
        normal: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Constraint> {
        let kind = ConstraintKind::PointOnPlane {
            frame,
            point: v3(point, "point")?,
            plane_point: v3(Some(plane_point), "plane_point")?,
            normal: v3(Some(normal), "normal")?,
        };
        Ok(make(name, kind))
    }

    /// `point` of `frame` held at `position` (3 rows).
    #[staticmethod]
    #[pyo3(signature = (name, frame, position, point=None))]
    fn point_at_position(
        name: String,
        frame: String,
        position: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Constraint> {
        let kind = ConstraintKind::PointAtPosition {
            frame,
            point: v3(point, "point")?,
            position: v3(Some(position), "position")?,
        };
        Ok(make(name, kind))
    }

    /// Two points of two frames held together in the chosen world `components`.
    #[staticmethod]
    #[pyo3(signature = (name, frame_a, frame_b, point_a=None, point_b=None, components="xyz"))]
    fn point_to_point(
        name: String,
        frame_a: String,
        frame_b: String,
        point_a: Option<&Bound<'_, PyAny>>,
        point_b: Option<&Bound<'_, PyAny>>,
        components: &str,
    ) -> PyResult<Constraint> {
        let kind = ConstraintKind::PointToPoint {
            frame_a,
            point_a: v3(point_a, "point_a")?,
            frame_b,
            point_b: v3(point_b, "point_b")?,
            components: nullspace::tasks::parse_components(components).py()?,
        };
        Ok(make(name, kind))
    }

    /// Frame `frame_b` welded to `frame_a` (6 rows) at the relative placement `offset`
    /// (``a_from_b`` as a 4×4 homogeneous matrix; default the identity).
    #[staticmethod]
    #[pyo3(signature = (name, frame_a, frame_b, offset=None))]
    fn weld(
        name: String,
        frame_a: String,
        frame_b: String,
        offset: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Constraint> {
        let offset = match offset {
            None => nullspace::spatial::Transform::identity(),
            Some(m) => {
                let m = crate::convert::batch(m, "offset")?;
                if (m.rows, m.cols) != (4, 4) {
                    return Err(argument(format!(
                        "offset: expected a 4×4 homogeneous matrix, got ({}, {})",
                        m.rows, m.cols
                    )));
                }
                let h = DMatrix::from_row_slice(4, 4, m.values());
                nullspace::spatial::Transform::new(
                    h.fixed_view::<3, 3>(0, 0).into_owned(),
                    h.fixed_view::<3, 1>(0, 3).into_owned(),
                )
            }
        };
        let kind = ConstraintKind::Weld {
            frame_a,
            frame_b,
            offset,
        };
        Ok(make(name, kind))
    }

    /// Coordinate `coordinate` (index into q) held at `value`.
    #[staticmethod]
    fn joint_value(name: String, coordinate: usize, value: f64) -> Constraint {
        make(name, ConstraintKind::JointValue { coordinate, value })
    }

    /// h = a·q − value.
    #[staticmethod]
    fn linear(name: String, coefficients: &Bound<'_, PyAny>, value: f64) -> PyResult<Constraint> {
        let coefficients = vector(coefficients, "coefficients")?.as_slice().to_vec();
        Ok(make(
            name,
            ConstraintKind::Linear {
                coefficients,
                value,
            },
        ))
    }

    /// h = f(q), an expression over q1…qn (or the coordinate names) and the parameters,
    /// e.g. ``"q2*cos(q1) - k"``; A and Ȧq̇ from its exact gradient and Hessian.
    #[staticmethod]
    fn formula(name: String, expression: String) -> Constraint {
        make(name, ConstraintKind::Formula { expression })
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    fn __repr__(&self) -> String {
        format!("Constraint('{}': {:?})", self.inner.name, self.inner.kind)
    }
}

/// Constraints on a model: ``ConstraintSet(model, constraints, parameters=None)``
/// (`parameters`: values for the names formulas use, beyond the model's).
#[pyclass(module = "nullspace")]
pub struct ConstraintSet {
    pub(crate) model: Arc<nullspace::Model>,
    pub(crate) inner: lib::ConstraintSet,
}

/// The library constraints of a Python list.
pub(crate) fn constraints_of(list: &Bound<'_, PyAny>) -> PyResult<Vec<lib::Constraint>> {
    list.try_iter()?
        .map(|c| {
            let c = c?;
            c.cast::<Constraint>()
                .map(|c| c.get().inner.clone())
                .map_err(|_| argument(format!("constraints: expected Constraint objects, got {c}")))
        })
        .collect()
}

#[pymethods]
impl ConstraintSet {
    #[new]
    #[pyo3(signature = (model, constraints, parameters=None))]
    fn new(
        model: &Bound<'_, Model>,
        constraints: &Bound<'_, PyAny>,
        parameters: Option<BTreeMap<String, f64>>,
    ) -> PyResult<ConstraintSet> {
        let model = model.get().inner.clone();
        let list = constraints_of(constraints)?;
        let inner = match parameters {
            Some(p) => lib::ConstraintSet::with_parameters(&model, list, &p),
            None => lib::ConstraintSet::new(&model, list),
        }
        .py()?;
        Ok(ConstraintSet { model, inner })
    }

    /// The number of rows m.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// The label of each row (constraint name and component).
    #[getter]
    fn row_labels(&self) -> Vec<String> {
        self.inner.row_labels().to_vec()
    }

    /// h (m), A (m×nv), Ȧq̇ (m) and Ȧ (m×nv) at (q, v), as a dict of numpy arrays (keys
    /// ``h``, ``A``, ``adot_qdot``, ``Adot``).
    fn evaluate<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (q, v) = (vector(q, "q")?, vector(v, "v")?);
        let mut data = nullspace::Data::new(&self.model);
        self.inner
            .evaluate_with_adot(&self.model, &mut data, q.as_slice(), v.as_slice())
            .py()?;
        let d = PyDict::new(py);
        d.set_item("h", vec_out(py, self.inner.h()))?;
        d.set_item("A", mat_out(py, self.inner.jacobian()))?;
        d.set_item("adot_qdot", vec_out(py, self.inner.adot_qdot()))?;
        d.set_item("Adot", mat_out(py, self.inner.adot()))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "ConstraintSet({} rows: {})",
            self.inner.dim(),
            self.inner.row_labels().join(", ")
        )
    }
}

/// The constrained dynamics at one state (all numpy arrays): ``B``, ``nle`` (n = c + g),
/// ``c`` (Coriolis and centrifugal), ``g``, ``h``, ``A``, ``Adot``, ``adot_qdot``, ``S`` (A B⁻¹
/// Aᵀ), ``A_B_pinv`` (A_B^#), ``N`` (the projection), ``qdd``, ``lam`` (λ, with
/// ``B q̈ + n = u + Aᵀλ``), ``constraint_force`` (Aᵀλ), ``rank`` (of A), ``method``.
#[pyclass(module = "nullspace", frozen, get_all)]
#[allow(non_snake_case)]
pub struct ConstrainedDynamics {
    B: Py<PyArray2<f64>>,
    nle: Py<PyArray1<f64>>,
    c: Py<PyArray1<f64>>,
    g: Py<PyArray1<f64>>,
    h: Py<PyArray1<f64>>,
    A: Py<PyArray2<f64>>,
    Adot: Py<PyArray2<f64>>,
    adot_qdot: Py<PyArray1<f64>>,
    S: Py<PyArray2<f64>>,
    A_B_pinv: Py<PyArray2<f64>>,
    N: Py<PyArray2<f64>>,
    qdd: Py<PyArray1<f64>>,
    lam: Py<PyArray1<f64>>,
    constraint_force: Py<PyArray1<f64>>,
    rank: usize,
    method: String,
}

#[pymethods]
impl ConstrainedDynamics {
    fn __repr__(&self, py: Python<'_>) -> String {
        let show = |a: &Py<PyArray1<f64>>| -> String {
            a.bind(py).str().map(|s| s.to_string()).unwrap_or_default()
        };
        format!(
            "ConstrainedDynamics(method='{}', rank {}, qdd={}, lam={})",
            self.method,
            self.rank,
            show(&self.qdd),
            show(&self.lam)
        )
    }
}

/// The constrained dynamics of `constraints` (a ``ConstraintSet``) at (q, v) under the input
/// u: q̈ and λ by ``method="kkt"`` (the Schur complement) or ``"projection"`` (the exam's
/// formula), with every matrix on the way. Raises ``NumericError`` when B is not positive
/// definite.
#[pyfunction]
#[pyo3(signature = (constraints, q, v, u, method="kkt"))]
pub(crate) fn constrained_dynamics(
    py: Python<'_>,
    constraints: &mut ConstraintSet,
    q: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
    u: &Bound<'_, PyAny>,
    method: &str,
) -> PyResult<ConstrainedDynamics> {
    let model = constraints.model.clone();
    let (q, v, u) = (vector(q, "q")?, vector(v, "v")?, vector(u, "u")?);
    let (q, v, u) = (q.as_slice(), v.as_slice(), u.as_slice());
    let mut data = nullspace::Data::new(&model);
    let set = &mut constraints.inner;
    set.evaluate_with_adot(&model, &mut data, q, v).py()?;
    let (b, nle) = dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, q, v).py()?;
    let (b, nle): (DMatrix<f64>, Vec<f64>) = (b.clone(), nle.to_vec());
    let g = dynamics::gravity_torque(&model, &mut data, q)
        .py()?
        .to_vec();
    let c: Vec<f64> = nle.iter().zip(&g).map(|(n, g)| n - g).collect();
    let mut solver = ConstrainedSolver::new(model.nv(), set.dim());
    let (a_b_pinv, projector) = {
        let (p, n) = solver.projection_matrices(&b, set.jacobian()).py()?;
        (p.clone(), n.clone())
    };
    let report = match method {
        "kkt" => solver.solve_kkt(&b, &nle, set.jacobian(), set.adot_qdot(), u),
        "projection" => solver.solve_projection(&b, &nle, set.jacobian(), set.adot_qdot(), u),
        other => {
            return Err(argument(format!(
                "method '{other}': expected \"kkt\" or \"projection\""
            )));
        }
    }
    .py()?;
    let rank = report.rank;
    let m = set.dim();
    let schur = DMatrix::from_row_slice(m, m, solver.schur());
    Ok(ConstrainedDynamics {
        B: mat_out(py, &b).unbind(),
        nle: vec_out(py, &nle).unbind(),
        c: vec_out(py, &c).unbind(),
        g: vec_out(py, &g).unbind(),
        h: vec_out(py, set.h()).unbind(),
        A: mat_out(py, set.jacobian()).unbind(),
        Adot: mat_out(py, set.adot()).unbind(),
        adot_qdot: vec_out(py, set.adot_qdot()).unbind(),
        S: mat_out(py, &schur).unbind(),
        A_B_pinv: mat_out(py, &a_b_pinv).unbind(),
        N: mat_out(py, &projector).unbind(),
        qdd: vec_out(py, solver.qdd()).unbind(),
        lam: vec_out(py, solver.lambda()).unbind(),
        constraint_force: vec_out(py, solver.constraint_force()).unbind(),
        rank,
        method: method.into(),
    })
}

/// Registers `Constraint`, `ConstraintSet`, `ConstrainedDynamics` and
/// `constrained_dynamics`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Constraint>()?;
    m.add_class::<ConstraintSet>()?;
    m.add_class::<ConstrainedDynamics>()?;
    m.add_function(wrap_pyfunction!(constrained_dynamics, m)?)?;
    Ok(())
}
