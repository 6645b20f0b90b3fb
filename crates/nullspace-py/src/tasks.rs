//! `nullspace.Task`, `nullspace.Inequality` and `nullspace.Stack`: tasks, inequality tasks
//! and stacks of prioritised levels, with their evaluation (f, J, J̇q̇ and the error e per
//! task; [`nullspace::tasks`] states the equations of each kind).
//!
//! A `Task` is a description (frames by name) resolved against a model when the `Stack` is
//! built, so tasks are made without a model and reused on several. A `Stack` takes tasks and
//! inequality tasks (`Inequality`, for the HQP solver) and levels of their names or indices,
//! highest priority first; one level per item when `levels` is omitted.

use std::sync::Arc;

use nalgebra::{DMatrix, Vector3};
use nullspace::feature::{FeatureSpec, FormulaSpec, PointSpec, RelativePositionSpec};
use nullspace::redundancy::hqp_tasks::{
    BoundedFeature, DistanceTask, HqpLayout, HqpLevel, InequalityKind, InequalityTask,
    JointLimitsTask, PlaneTask, PositionBoundsTask,
};
use nullspace::tasks::{self as lib, TaskKind};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::convert::{batch, mat_out, vec_out, vector};
use crate::errors::{IntoPy, argument};
use crate::model::Model;

/// What a task controls, frames by name (resolved by `Stack`).
#[derive(Debug, Clone)]
enum Def {
    Position {
        frame: String,
        point: [f64; 3],
        components: Vec<usize>,
    },
    Orientation(String),
    Pose(String),
    Joint(Vec<Coordinate>),
    CenterOfMass(Vec<usize>),
    Linear(DMatrix<f64>),
    Feature(FeatureSpec),
}

/// A coordinate given by index or by name.
#[derive(Debug, Clone)]
enum Coordinate {
    Index(usize),
    Name(String),
}

/// One task of a stack: a name, what it controls and an optional target.
///
/// Make one with ``Task.position``, ``Task.orientation``, ``Task.pose``, ``Task.joint``,
/// ``Task.com``, ``Task.linear``, ``Task.relative_position`` or ``Task.formula``. Targets:
/// the desired value for vector tasks, roll-pitch-yaw (rad) for ``orientation``,
/// ``[x, y, z, roll, pitch, yaw]`` for ``pose``.
#[pyclass(module = "nullspace", frozen)]
#[derive(Debug, Clone)]
pub struct Task {
    name: String,
    def: Def,
    target: Option<Vec<f64>>,
}

/// Component letters (`"xz"`) or indices into indices 0..3.
fn components(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<usize>> {
    let Some(obj) = obj else {
        return Ok(vec![0, 1, 2]);
    };
    if let Ok(text) = obj.extract::<String>() {
        return lib::parse_components(&text).py();
    }
    obj.extract::<Vec<usize>>().map_err(|_| {
        argument(format!(
            "components: expected \"xyz\" letters or indices, got {obj}"
        ))
    })
}

/// A 3-vector argument (`None`: zero).
pub(crate) fn point3(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<[f64; 3]> {
    let Some(obj) = obj else {
        return Ok([0.0; 3]);
    };
    let v = vector(obj, name)?;
    match v.as_slice() {
        [x, y, z] => Ok([*x, *y, *z]),
        other => Err(argument(format!(
            "{name}: expected 3 values (x, y, z), got {}",
            other.len()
        ))),
    }
}

fn target_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<f64>>> {
    obj.map(|t| vector(t, "target").map(|v| v.as_slice().to_vec()))
        .transpose()
}

fn letters(c: &[usize]) -> String {
    c.iter()
        .map(|&i| ['x', 'y', 'z'].get(i).copied().unwrap_or('?'))
        .collect()
}

fn spec3(p: [f64; 3]) -> nullspace::model::description::Vec3 {
    nullspace::model::description::vec3(p)
}

impl Task {
    fn make(name: String, def: Def, target: Option<&Bound<'_, PyAny>>) -> PyResult<Task> {
        Ok(Task {
            name,
            def,
            target: target_of(target)?,
        })
    }

    /// The library task on `model`.
    pub(crate) fn resolve(&self, model: &nullspace::Model) -> PyResult<lib::Task> {
        let kind = match &self.def {
            Def::Position {
                frame,
                point,
                components,
            } => TaskKind::Position {
                frame: model.frame_id(frame).py()?,
                point: Vector3::from(*point),
                components: components.clone(),
            },
            Def::Orientation(frame) => TaskKind::Orientation {
                frame: model.frame_id(frame).py()?,
            },
            Def::Pose(frame) => TaskKind::Pose {
                frame: model.frame_id(frame).py()?,
            },
            Def::Joint(coordinates) => TaskKind::Joint {
                coordinates: coordinates
                    .iter()
                    .map(|c| coordinate_index(model, c))
                    .collect::<PyResult<_>>()?,
            },
            Def::CenterOfMass(components) => TaskKind::CenterOfMass {
                components: components.clone(),
            },
            Def::Linear(matrix) => TaskKind::Linear {
                matrix: matrix.clone(),
            },
            Def::Feature(spec) => TaskKind::Feature(spec.clone()),
        };
        let task = lib::Task::new(self.name.clone(), kind);
        Ok(match &self.target {
            Some(t) => task.with_target(t.clone()),
            None => task,
        })
    }

    /// The constructor and arguments that rebuild this task (for pickling).
    fn recipe<'py>(&self, py: Python<'py>) -> PyResult<(&'static str, Bound<'py, PyTuple>)> {
        let (n, t) = (self.name.clone(), self.target.clone());
        let number = |s: &nullspace::model::description::Scalar| match s {
            nullspace::model::description::Scalar::Number(x) => Ok(*x),
            other => Err(argument(format!(
                "task '{}': cannot pickle {other:?}",
                self.name
            ))),
        };
        let vec3 = |v: &Option<nullspace::model::description::Vec3>| -> PyResult<Vec<f64>> {
            match v {
                Some(v) => v.iter().map(number).collect(),
                None => Ok(vec![0.0; 3]),
            }
        };
        Ok(match &self.def {
            Def::Position {
                frame,
                point,
                components,
            } => (
                "position",
                (n, frame, components.clone(), point.to_vec(), t).into_pyobject(py)?,
            ),
            Def::Orientation(frame) => ("orientation", (n, frame, t).into_pyobject(py)?),
            Def::Pose(frame) => ("pose", (n, frame, t).into_pyobject(py)?),
            Def::Joint(c) => {
                let list = PyList::empty(py);
                for c in c {
                    match c {
                        Coordinate::Index(i) => list.append(*i)?,
                        Coordinate::Name(s) => list.append(s)?,
                    }
                }
                ("joint", (n, list, t).into_pyobject(py)?)
            }
            Def::CenterOfMass(c) => ("com", (n, c.clone(), t).into_pyobject(py)?),
            Def::Linear(m) => {
                let rows: Vec<Vec<f64>> =
                    m.row_iter().map(|r| r.iter().copied().collect()).collect();
                ("linear", (n, rows, t).into_pyobject(py)?)
            }
            Def::Feature(FeatureSpec::RelativePosition(r)) => (
                "relative_position",
                (
                    n,
                    &r.frame,
                    &r.relative_to,
                    r.components.clone(),
                    vec3(&r.point)?,
                    vec3(&r.relative_point)?,
                    t,
                )
                    .into_pyobject(py)?,
            ),
            Def::Feature(FeatureSpec::Formula(f)) => {
                ("formula", (n, &f.expression, t).into_pyobject(py)?)
            }
            Def::Feature(other) => {
                return Err(argument(format!(
                    "task '{}': cannot pickle a {} feature",
                    self.name,
                    other.type_name()
                )));
            }
        })
    }

    fn kind_text(&self) -> String {
        match &self.def {
            Def::Position {
                frame, components, ..
            } => format!("position of '{frame}' ({})", letters(components)),
            Def::Orientation(frame) => format!("orientation of '{frame}'"),
            Def::Pose(frame) => format!("pose of '{frame}'"),
            Def::Joint(c) => format!("joint posture ({} coordinates)", c.len()),
            Def::CenterOfMass(c) => format!("centre of mass ({})", letters(c)),
            Def::Linear(m) => format!("linear map ({}×{})", m.nrows(), m.ncols()),
            Def::Feature(spec) => format!("feature {}", spec.type_name()),
        }
    }
}

fn coordinate_index(model: &nullspace::Model, c: &Coordinate) -> PyResult<usize> {
    match c {
        Coordinate::Index(i) => Ok(*i),
        Coordinate::Name(name) => model
            .coordinate_names()
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| {
                crate::errors::to_py(nullspace::Error::UnknownName {
                    kind: "coordinate",
                    name: name.clone(),
                    known: model.coordinate_names().to_vec(),
                })
            }),
    }
}

#[pymethods]
impl Task {
    /// The x/y/z `components` (letters ``"xy"`` or indices) of `point` (in `frame`'s
    /// coordinates, default its origin) in world axes. J: the linear rows of the point's
    /// LOCAL_WORLD_ALIGNED Jacobian; e = target − f.
    #[staticmethod]
    #[pyo3(signature = (name, frame, components=None, point=None, target=None))]
    fn position(
        name: String,
        frame: String,
        components: Option<&Bound<'_, PyAny>>,
        point: Option<&Bound<'_, PyAny>>,
        target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let def = Def::Position {
            frame,
            point: point3(point, "point")?,
            components: self::components(components)?,
        };
        Task::make(name, def, target)
    }

    /// The orientation of `frame`: f = log(R), e = log(R_target Rᵀ) (world axes); the target
    /// is roll, pitch, yaw (rad).
    #[staticmethod]
    #[pyo3(signature = (name, frame, target=None))]
    fn orientation(
        name: String,
        frame: String,
        target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        Task::make(name, Def::Orientation(frame), target)
    }

    /// Position and orientation of `frame` (6 rows); the target is
    /// ``[x, y, z, roll, pitch, yaw]``.
    #[staticmethod]
    #[pyo3(signature = (name, frame, target=None))]
    fn pose(name: String, frame: String, target: Option<&Bound<'_, PyAny>>) -> PyResult<Task> {
        Task::make(name, Def::Pose(frame), target)
    }

    /// Chosen generalized coordinates (indices or names; toward a posture). J: rows of the
    /// identity; e = target − q_i.
    #[staticmethod]
    #[pyo3(signature = (name, coordinates, target=None))]
    fn joint(
        name: String,
        coordinates: &Bound<'_, PyAny>,
        target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let list: Vec<Bound<'_, PyAny>> = coordinates.try_iter()?.collect::<PyResult<_>>()?;
        let coords = list
            .iter()
            .map(|c| match c.extract::<usize>() {
                Ok(i) => Ok(Coordinate::Index(i)),
                Err(_) => c.extract::<String>().map(Coordinate::Name).map_err(|_| {
                    argument(format!("coordinates: expected indices or names, got {c}"))
                }),
            })
            .collect::<PyResult<_>>()?;
        Task::make(name, Def::Joint(coords), target)
    }

    /// Components of the centre of mass of the moving bodies (world axes).
    #[staticmethod]
    #[pyo3(signature = (name, components=None, target=None))]
    fn com(
        name: String,
        components: Option<&Bound<'_, PyAny>>,
        target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        Task::make(
            name,
            Def::CenterOfMass(self::components(components)?),
            target,
        )
    }

    /// The constant linear map f = A q (A of shape (m, nq)).
    #[staticmethod]
    #[pyo3(signature = (name, matrix, target=None))]
    fn linear(
        name: String,
        matrix: &Bound<'_, PyAny>,
        target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let m = batch(matrix, "matrix")?;
        let a = DMatrix::from_row_slice(m.rows, m.cols, m.values());
        Task::make(name, Def::Linear(a), target)
    }

    /// The position of `point` of `frame` relative to `relative_point` of `relative_to`, in
    /// `relative_to`'s axes (the feature ``relative_position``).
    #[staticmethod]
    #[pyo3(signature = (name, frame, relative_to, components=None, point=None, relative_point=None, target=None))]
    #[allow(clippy::too_many_arguments)]
    fn relative_position(
        name: String,
        frame: String,
        relative_to: String,
        components: Option<&Bound<'_, PyAny>>,
        point: Option<&Bound<'_, PyAny>>,
        relative_point: Option<&Bound<'_, PyAny>>,
        target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let mut spec = RelativePositionSpec::new(&frame, &relative_to);
        spec.point = Some(spec3(point3(point, "point")?));
        spec.relative_point = Some(spec3(point3(relative_point, "relative_point")?));
        spec.components = Some(letters(&self::components(components)?));
        Task::make(
            name,
            Def::Feature(FeatureSpec::RelativePosition(spec)),
            target,
        )
    }

    /// A scalar formula of the coordinates (``"q2*cos(q1)"``, names or q1…qn), with its
    /// gradient as J.
    #[staticmethod]
    #[pyo3(signature = (name, expression, target=None))]
    fn formula(
        name: String,
        expression: String,
        target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let spec = FeatureSpec::Formula(FormulaSpec { expression });
        Task::make(name, Def::Feature(spec), target)
    }

    /// The task's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The target (``None`` without one).
    #[getter]
    fn target(&self) -> Option<Vec<f64>> {
        self.target.clone()
    }

    /// Pickling: the constructor call that rebuilds the task.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let (ctor, args) = self.recipe(py)?;
        let f = py.get_type::<Task>().getattr(ctor)?;
        PyTuple::new(py, [f.into_any(), args.into_any()])
    }

    /// The same task with another target.
    fn with_target(&self, target: &Bound<'_, PyAny>) -> PyResult<Task> {
        Ok(Task {
            target: target_of(Some(target))?,
            ..self.clone()
        })
    }

    fn __repr__(&self) -> String {
        let target = match &self.target {
            Some(t) => format!(", target={t:?}"),
            None => String::new(),
        };
        format!("Task('{}': {}{target})", self.name, self.kind_text())
    }
}

/// An inequality task for the HQP solver: rows ``K (f_min − f) ≤ J q̇ ≤ K (f_max − f)``
/// with gain K (the velocity damper; ``nullspace::redundancy::hqp_tasks``).
///
/// Make one with ``Inequality.plane``, ``Inequality.distance``, ``Inequality.position``,
/// ``Inequality.joint_limits`` or ``Inequality.bounds`` (any ``Task`` between bounds).
#[pyclass(module = "nullspace", frozen)]
#[derive(Debug, Clone)]
pub struct Inequality {
    name: String,
    def: IneqDef,
    gain: f64,
}

#[derive(Debug, Clone)]
enum IneqDef {
    Plane {
        frame: String,
        point: [f64; 3],
        normal: [f64; 3],
        offset: f64,
    },
    Distance {
        frame: String,
        point: [f64; 3],
        center: [f64; 3],
        min: f64,
        max: f64,
    },
    Position {
        frame: String,
        point: [f64; 3],
        components: Vec<usize>,
        lower: Vec<f64>,
        upper: Vec<f64>,
    },
    JointLimits(f64),
    Bounded {
        task: Task,
        lower: Vec<f64>,
        upper: Vec<f64>,
    },
}

fn bound_list(obj: &Bound<'_, PyAny>, name: &str, infinite: f64) -> PyResult<Vec<f64>> {
    if obj.is_none() {
        return Ok(vec![infinite]);
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(vec![x]);
    }
    let list: Vec<Option<f64>> = obj
        .extract()
        .map_err(|_| argument(format!("{name}: expected numbers (None for an open side)")))?;
    Ok(list.into_iter().map(|x| x.unwrap_or(infinite)).collect())
}

fn widen(v: Vec<f64>, n: usize) -> Vec<f64> {
    if v.len() == 1 && n > 1 {
        vec![v[0]; n]
    } else {
        v
    }
}

impl Inequality {
    /// The library inequality task on `model`.
    pub(crate) fn resolve(&self, model: &nullspace::Model) -> PyResult<InequalityTask> {
        let kind = match &self.def {
            IneqDef::Plane {
                frame,
                point,
                normal,
                offset,
            } => InequalityKind::Plane(PlaneTask {
                frame: model.frame_id(frame).py()?,
                point: Vector3::from(*point),
                normal: Vector3::from(*normal),
                offset: *offset,
            }),
            IneqDef::Distance {
                frame,
                point,
                center,
                min,
                max,
            } => InequalityKind::Distance(DistanceTask {
                frame: model.frame_id(frame).py()?,
                point: Vector3::from(*point),
                center: Vector3::from(*center),
                min: *min,
                max: *max,
            }),
            IneqDef::Position {
                frame,
                point,
                components,
                lower,
                upper,
            } => InequalityKind::PositionBounds(PositionBoundsTask {
                frame: model.frame_id(frame).py()?,
                point: Vector3::from(*point),
                components: components.clone(),
                lower: lower.clone(),
                upper: upper.clone(),
            }),
            IneqDef::JointLimits(margin) => {
                let limits = nullspace::redundancy::bounds::ModelLimits::from_model(model);
                InequalityKind::JointLimits(JointLimitsTask {
                    margin: *margin,
                    q_min: limits.q_min,
                    q_max: limits.q_max,
                })
            }
            IneqDef::Bounded { task, lower, upper } => {
                let resolved = task.resolve(model)?;
                let feature = match resolved.kind {
                    TaskKind::Feature(spec) => spec,
                    _ => feature_spec_of(task)?,
                };
                let n = feature.dim();
                InequalityKind::Feature(BoundedFeature {
                    feature,
                    lower: widen(lower.clone(), n),
                    upper: widen(upper.clone(), n),
                })
            }
        };
        Ok(InequalityTask {
            name: self.name.clone(),
            kind,
            gain: self.gain,
        })
    }
}

/// The feature spec of a task (for bounds on it).
fn feature_spec_of(task: &Task) -> PyResult<FeatureSpec> {
    use nullspace::feature::{CenterOfMassSpec, CoordinatesSpec, FrameSpec, LinearSpec};
    Ok(match &task.def {
        Def::Position {
            frame,
            point,
            components,
        } => FeatureSpec::Point(PointSpec {
            frame: frame.clone(),
            point: Some(spec3(*point)),
            components: Some(letters(components)),
        }),
        Def::Orientation(frame) => FeatureSpec::Orientation(FrameSpec {
            frame: frame.clone(),
        }),
        Def::Pose(frame) => FeatureSpec::Pose(FrameSpec {
            frame: frame.clone(),
        }),
        Def::Joint(c) => FeatureSpec::Coordinates(CoordinatesSpec {
            coordinates: c
                .iter()
                .map(|c| match c {
                    Coordinate::Index(i) => Ok(*i),
                    Coordinate::Name(n) => Err(argument(format!(
                        "Inequality.bounds: give coordinate '{n}' by index"
                    ))),
                })
                .collect::<PyResult<_>>()?,
        }),
        Def::CenterOfMass(c) => FeatureSpec::CenterOfMass(CenterOfMassSpec {
            components: Some(letters(c)),
        }),
        Def::Linear(m) => FeatureSpec::Linear(LinearSpec {
            matrix: m.row_iter().map(|r| r.iter().copied().collect()).collect(),
        }),
        Def::Feature(spec) => spec.clone(),
    })
}

#[pymethods]
impl Inequality {
    /// `point` of `frame` on the positive side of the plane ``normal · p ≥ offset``.
    #[staticmethod]
    #[pyo3(signature = (name, frame, normal, offset, point=None, gain=10.0))]
    fn plane(
        name: String,
        frame: String,
        normal: &Bound<'_, PyAny>,
        offset: f64,
        point: Option<&Bound<'_, PyAny>>,
        gain: f64,
    ) -> PyResult<Inequality> {
        let def = IneqDef::Plane {
            frame,
            point: point3(point, "point")?,
            normal: point3(Some(normal), "normal")?,
            offset,
        };
        Ok(Inequality { name, def, gain })
    }

    /// The distance of `point` of `frame` to `center` within ``[min, max]``.
    #[staticmethod]
    #[pyo3(signature = (name, frame, center, min=0.0, max=f64::INFINITY, point=None, gain=10.0))]
    #[allow(clippy::too_many_arguments)]
    fn distance(
        name: String,
        frame: String,
        center: &Bound<'_, PyAny>,
        min: f64,
        max: f64,
        point: Option<&Bound<'_, PyAny>>,
        gain: f64,
    ) -> PyResult<Inequality> {
        let def = IneqDef::Distance {
            frame,
            point: point3(point, "point")?,
            center: point3(Some(center), "center")?,
            min,
            max,
        };
        Ok(Inequality { name, def, gain })
    }

    /// World `components` of `point` of `frame` within ``[lower, upper]`` (``None`` for an
    /// open side).
    #[staticmethod]
    #[pyo3(signature = (name, frame, lower, upper, components=None, point=None, gain=10.0))]
    #[allow(clippy::too_many_arguments)]
    fn position(
        name: String,
        frame: String,
        lower: &Bound<'_, PyAny>,
        upper: &Bound<'_, PyAny>,
        components: Option<&Bound<'_, PyAny>>,
        point: Option<&Bound<'_, PyAny>>,
        gain: f64,
    ) -> PyResult<Inequality> {
        let components = self::components(components)?;
        let n = components.len();
        let def = IneqDef::Position {
            frame,
            point: point3(point, "point")?,
            lower: widen(bound_list(lower, "lower", f64::NEG_INFINITY)?, n),
            upper: widen(bound_list(upper, "upper", f64::INFINITY)?, n),
            components,
        };
        Ok(Inequality { name, def, gain })
    }

    /// Every coordinate within its position limits less `margin`.
    #[staticmethod]
    #[pyo3(signature = (name, margin=0.0, gain=10.0))]
    fn joint_limits(name: String, margin: f64, gain: f64) -> Inequality {
        Inequality {
            name,
            def: IneqDef::JointLimits(margin),
            gain,
        }
    }

    /// Any task's value f between `lower` and `upper` (numbers, one per row, ``None`` for
    /// an open side); named as the task.
    #[staticmethod]
    #[pyo3(signature = (task, lower, upper, gain=10.0))]
    fn bounds(
        task: &Task,
        lower: &Bound<'_, PyAny>,
        upper: &Bound<'_, PyAny>,
        gain: f64,
    ) -> PyResult<Inequality> {
        Ok(Inequality {
            name: task.name.clone(),
            def: IneqDef::Bounded {
                task: task.clone(),
                lower: bound_list(lower, "lower", f64::NEG_INFINITY)?,
                upper: bound_list(upper, "upper", f64::INFINITY)?,
            },
            gain,
        })
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Pickling: the constructor call that rebuilds the inequality.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let (n, g) = (self.name.clone(), self.gain);
        let opt = |v: &[f64]| -> Vec<Option<f64>> {
            v.iter().map(|x| x.is_finite().then_some(*x)).collect()
        };
        let (ctor, args) = match &self.def {
            IneqDef::Plane {
                frame,
                point,
                normal,
                offset,
            } => (
                "plane",
                (n, frame, normal.to_vec(), *offset, point.to_vec(), g).into_pyobject(py)?,
            ),
            IneqDef::Distance {
                frame,
                point,
                center,
                min,
                max,
            } => (
                "distance",
                (n, frame, center.to_vec(), *min, *max, point.to_vec(), g).into_pyobject(py)?,
            ),
            IneqDef::Position {
                frame,
                point,
                components,
                lower,
                upper,
            } => (
                "position",
                (
                    n,
                    frame,
                    opt(lower),
                    opt(upper),
                    components.clone(),
                    point.to_vec(),
                    g,
                )
                    .into_pyobject(py)?,
            ),
            IneqDef::JointLimits(m) => ("joint_limits", (n, *m, g).into_pyobject(py)?),
            IneqDef::Bounded { task, lower, upper } => (
                "bounds",
                (task.clone(), opt(lower), opt(upper), g).into_pyobject(py)?,
            ),
        };
        let f = py.get_type::<Inequality>().getattr(ctor)?;
        PyTuple::new(py, [f.into_any(), args.into_any()])
    }

    fn __repr__(&self) -> String {
        let what = match &self.def {
            IneqDef::Plane { frame, offset, .. } => {
                format!("'{frame}' above a plane (offset {offset})")
            }
            IneqDef::Distance {
                frame, min, max, ..
            } => {
                format!("distance of '{frame}' in [{min}, {max}]")
            }
            IneqDef::Position { frame, .. } => format!("position bounds of '{frame}'"),
            IneqDef::JointLimits(m) => format!("joint limits (margin {m})"),
            IneqDef::Bounded { task, .. } => format!("bounds on {}", task.kind_text()),
        };
        format!("Inequality('{}': {what}, gain={})", self.name, self.gain)
    }
}

/// A stack of prioritised levels on a model: ``Stack(model, tasks, levels=None)``.
///
/// `tasks`: ``Task`` and ``Inequality`` objects; `levels`: a list of levels, highest
/// priority first, each a list of names or indices into `tasks` (several tasks in a level
/// have their rows stacked); ``None`` puts each item in a level of its own, in order.
/// Inequalities are used by ``solve(..., method="hqp")`` only.
#[pyclass(module = "nullspace", frozen)]
pub struct Stack {
    /// The model the stack is built for.
    pub(crate) model: Arc<nullspace::Model>,
    /// The equality tasks, as the library's stack.
    pub(crate) inner: lib::Stack,
    /// The HQP levels (equality level and inequalities), for `method="hqp"`.
    pub(crate) layout: HqpLayout,
    /// The names of the items (tasks and inequalities), in the order given.
    items: Vec<String>,
    /// What the stack was made of, to pickle it (`None` for a scenario's stack).
    source: Option<Source>,
}

/// The Python items of a stack and its levels as indices into them.
struct Source {
    objects: Vec<Py<PyAny>>,
    groups: Vec<Vec<usize>>,
}

/// What [`build_stack`] makes of the items and levels.
struct Built {
    stack: lib::Stack,
    layout: HqpLayout,
    names: Vec<String>,
    groups: Vec<Vec<usize>>,
}

/// The index in `names` of a level entry (a name or an index).
fn entry_index(entry: &Bound<'_, PyAny>, names: &[String]) -> PyResult<usize> {
    if let Ok(i) = entry.extract::<usize>() {
        if i < names.len() {
            return Ok(i);
        }
        return Err(argument(format!(
            "levels: index {i} is not a task (there are {})",
            names.len()
        )));
    }
    let name: String = entry.extract().map_err(|_| {
        argument(format!(
            "levels: expected task names or indices, got {entry}"
        ))
    })?;
    names.iter().position(|n| *n == name).ok_or_else(|| {
        crate::errors::to_py(nullspace::Error::UnknownName {
            kind: "task",
            name,
            known: names.to_vec(),
        })
    })
}

/// Splits `tasks` into equality tasks and inequalities, and builds the stack and the HQP
/// layout from the levels.
fn build_stack(
    model: &nullspace::Model,
    tasks: &Bound<'_, PyList>,
    levels: Option<&Bound<'_, PyList>>,
) -> PyResult<Built> {
    enum Item {
        Eq(usize),
        Ineq(usize),
    }
    let (mut eq, mut ineq, mut items, mut names) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for t in tasks.iter() {
        if let Ok(task) = t.cast::<Task>() {
            names.push(task.get().name.clone());
            items.push(Item::Eq(eq.len()));
            eq.push(task.get().resolve(model)?);
        } else if let Ok(i) = t.cast::<Inequality>() {
            names.push(i.get().name.clone());
            items.push(Item::Ineq(ineq.len()));
            ineq.push(i.get().resolve(model)?);
        } else {
            return Err(argument(format!(
                "tasks: expected Task or Inequality objects, got {t}"
            )));
        }
    }
    let groups: Vec<Vec<usize>> = match levels {
        None => (0..names.len()).map(|i| vec![i]).collect(),
        Some(levels) => levels
            .iter()
            .map(|level| {
                let entries: Vec<Bound<'_, PyAny>> = level.try_iter()?.collect::<PyResult<_>>()?;
                entries.iter().map(|e| entry_index(e, &names)).collect()
            })
            .collect::<PyResult<_>>()?,
    };
    let (mut stack_levels, mut hqp_levels) = (Vec::new(), Vec::new());
    for group in &groups {
        let mut level = HqpLevel::default();
        let mut equal = Vec::new();
        for &i in group {
            match items.get(i) {
                Some(Item::Eq(e)) => equal.push(*e),
                Some(Item::Ineq(k)) => level.inequalities.push(*k),
                None => {}
            }
        }
        if !equal.is_empty() {
            level.equality = Some(stack_levels.len());
            stack_levels.push(equal);
        }
        hqp_levels.push(level);
    }
    if eq.is_empty() {
        return Err(argument(
            "Stack: give at least one Task (inequalities alone have no equality level)",
        ));
    }
    let stack = lib::Stack::new(model, eq, stack_levels).py()?;
    let layout = HqpLayout {
        levels: hqp_levels,
        inequalities: ineq,
    };
    Ok(Built {
        stack,
        layout,
        names,
        groups,
    })
}

#[pymethods]
impl Stack {
    #[new]
    #[pyo3(signature = (model, tasks, levels=None))]
    fn new(
        model: &Bound<'_, Model>,
        tasks: &Bound<'_, PyList>,
        levels: Option<&Bound<'_, PyList>>,
    ) -> PyResult<Stack> {
        let model = model.get().inner.clone();
        let built = build_stack(&model, tasks, levels)?;
        let objects = tasks.iter().map(Bound::unbind).collect();
        Ok(Stack {
            model,
            inner: built.stack,
            layout: built.layout,
            items: built.names,
            source: Some(Source {
                objects,
                groups: built.groups,
            }),
        })
    }

    /// Pickling: the model, the tasks and the levels (a scenario's stack does not pickle:
    /// pickle the scenario's file path and load it again).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let Some(Source { objects, groups }) = &self.source else {
            return Err(argument(
                "a scenario's stack does not pickle: build it with Stack(model, tasks, levels)",
            ));
        };
        let model = Model {
            inner: self.model.clone(),
        };
        let items = PyList::new(py, objects.iter().map(|o| o.bind(py)))?;
        let args = (model, items, groups.clone()).into_pyobject(py)?;
        PyTuple::new(py, [py.get_type::<Stack>().into_any(), args.into_any()])
    }

    /// The names of the equality tasks, in order.
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.inner.tasks().iter().map(|t| t.name.clone()).collect()
    }

    /// The levels of equality tasks (indices into ``task_names``), highest priority first.
    #[getter]
    fn levels(&self) -> Vec<Vec<usize>> {
        self.inner.levels().to_vec()
    }

    /// The rows of each level of equality tasks.
    #[getter]
    fn level_dims(&self) -> Vec<usize> {
        self.inner.level_dims()
    }

    /// The row count of each equality task.
    #[getter]
    fn task_dims(&self) -> Vec<usize> {
        self.inner.tasks().iter().map(|t| t.dim()).collect()
    }

    /// True when the stack has inequality tasks (for the HQP solver).
    #[getter]
    fn has_inequalities(&self) -> bool {
        !self.layout.inequalities.is_empty()
    }

    /// Values f, errors e (target − f; 0 without target), Jacobians J (m×nv) and, with `v`,
    /// drifts J̇q̇ of every task at `q`: a dict ``{task name: {"value", "error",
    /// "jacobian", "drift"}}`` of numpy arrays ("drift" only with `v`).
    #[pyo3(signature = (q, v=None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (state, _) = self.evaluated(q, v)?;
        let out = PyDict::new(py);
        for (i, task) in self.inner.tasks().iter().enumerate() {
            let entry = PyDict::new(py);
            entry.set_item("value", vec_out(py, &state.values[i]))?;
            entry.set_item("error", vec_out(py, &state.errors[i]))?;
            entry.set_item("jacobian", mat_out(py, &state.jacobians[i]))?;
            if state.has_drift() {
                entry.set_item("drift", vec_out(py, &state.drifts[i]))?;
            }
            out.set_item(&task.name, entry)?;
        }
        Ok(out)
    }

    fn __len__(&self) -> usize {
        self.items.len()
    }

    fn __repr__(&self) -> String {
        let mut s = format!("Stack on '{}':", self.model.name());
        for (k, level) in self.layout.levels.iter().enumerate() {
            let mut names: Vec<String> = Vec::new();
            if let Some(e) = level.equality.and_then(|e| self.inner.levels().get(e)) {
                names.extend(e.iter().map(|&t| self.inner.tasks()[t].name.clone()));
            }
            names.extend(
                level
                    .inequalities
                    .iter()
                    .filter_map(|&i| self.layout.inequalities.get(i))
                    .map(|t| format!("{} (inequality)", t.name)),
            );
            s += &format!("\n  level {}: {}", k + 1, names.join(", "));
        }
        s
    }
}

impl Stack {
    /// A stack of the library's (a scenario's), with its HQP layout.
    pub(crate) fn from_parts(
        model: Arc<nullspace::Model>,
        inner: lib::Stack,
        layout: HqpLayout,
    ) -> Stack {
        let mut items: Vec<String> = inner.tasks().iter().map(|t| t.name.clone()).collect();
        items.extend(layout.inequalities.iter().map(|t| t.name.clone()));
        Stack {
            model,
            inner,
            layout,
            items,
            source: None,
        }
    }

    /// The stack evaluated at (q, v) in a fresh workspace (returned with the state: it
    /// holds the joint Jacobians at q).
    pub(crate) fn evaluated(
        &self,
        q: &Bound<'_, PyAny>,
        v: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(lib::StackState, nullspace::Data)> {
        let q = vector(q, "q")?;
        let v = v.map(|v| vector(v, "v")).transpose()?;
        let mut state = self.inner.state(&self.model);
        let mut data = nullspace::Data::new(&self.model);
        self.inner
            .evaluate(
                &self.model,
                &mut data,
                &mut state,
                q.as_slice(),
                v.as_ref().map(|v| v.as_slice()),
            )
            .py()?;
        Ok((state, data))
    }
}

/// Registers `Task`, `Inequality` and `Stack`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Task>()?;
    m.add_class::<Inequality>()?;
    m.add_class::<Stack>()?;
    Ok(())
}
