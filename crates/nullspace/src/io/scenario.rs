//! Scenarios (TOML, `docs/scenario-format.md`): a model, a stack of prioritised tasks with
//! desired velocities and gains, solver settings, named parameters, an initial configuration
//! and the settings of a closed-loop (CLIK) run.
//!
//! Numbers may be expressions over the scenario's parameters; the desired task velocities and
//! targets may also use the time `t` (s) of a CLIK run.

use crate::error::Location;
use crate::expr::{EvalError, Expr};
use crate::io::LoadedDescription;
use crate::model::Model;
use crate::model::description::{CoordinatesDescription, Scalar, Vec3};
use crate::redundancy::{Method, PrioritySettings};
use crate::tasks::{Stack, Task, TaskKind, parse_components};
use crate::{Error, Result};
use nalgebra::{DMatrix, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The format tag of scenario files.
pub const FORMAT: &str = "nullspace-scenario";

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Always `"nullspace-scenario"`.
    pub format: String,
    /// Version 1.
    pub version: u32,
    /// Name.
    pub name: String,
    /// One line for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The model: `builtin:NAME`, or a URDF/TOML path relative to the scenario file.
    pub model: String,
    /// Overrides applied to the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_options: Option<ModelOptions>,
    /// Named parameters of the scenario (overridable with `--param`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub parameters: BTreeMap<String, f64>,
    /// The tasks.
    pub tasks: Vec<TaskFile>,
    /// The priority levels; default one level per task, in file order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stack: Option<StackFile>,
    /// Solver settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverFile>,
    /// The initial state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<InitialFile>,
    /// Closed-loop inverse kinematics run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clik: Option<ClikFile>,
}

/// Overrides of the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ModelOptions {
    /// Gravity, m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 3]>,
    /// Joints to freeze: name → value.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub lock: BTreeMap<String, f64>,
    /// `joint` or `absolute`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<String>,
}

/// One task as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskFile {
    /// Unique name.
    pub name: String,
    /// `position`, `orientation`, `pose`, `joint`, `com` or `linear`.
    #[serde(rename = "type")]
    pub kind: String,
    /// The frame (position, orientation, pose).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame (position), m; default its origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// Components (position, com): `"xy"`, `"z"`, …; default `"xyz"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<String>,
    /// Generalized coordinates (joint): names or 1-based `q1`, `q2`…; default all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<Vec<String>>,
    /// The matrix A of a linear task, rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<Vec<Vec<f64>>>,
    /// Desired value (see [`crate::tasks`]); expressions may use `t`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Vec<Scalar>>,
    /// Desired task velocity ẋ_d (dimension m); expressions may use `t`. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<Scalar>>,
    /// Feedback gain K on the task error (CLIK: ẋ = ẋ_d + K e), 1/s. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<Scalar>,
}

/// Priority levels by task name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StackFile {
    /// Highest level first; tasks in one level are stacked.
    pub levels: Vec<Vec<String>>,
}

/// Solver settings as written (see [`PrioritySettings`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SolverFile {
    /// `exact` (default) or `damped`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// Singular values at or below are zero; default 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_tolerance: Option<f64>,
    /// ε of the damping law; default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_threshold: Option<f64>,
    /// λ_max of the damping law; default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_damping: Option<f64>,
    /// Joint weights (nv).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
}

/// The initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct InitialFile {
    /// Configuration, generalized coordinates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<Scalar>>,
}

/// A CLIK run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ClikFile {
    /// Time step, s (default 1e-3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Duration, s (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// A run stops as diverged when |q̇| exceeds this, rad/s (default 1e3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_joint_speed: Option<f64>,
}

/// An expression of the scenario, evaluated with the parameters and the time `t`.
#[derive(Debug, Clone)]
pub struct TimeExpr {
    expr: Expr,
    constant: Option<f64>,
}

impl TimeExpr {
    fn new(s: &Scalar, params: &BTreeMap<String, f64>, what: &str, source: &str) -> Result<Self> {
        match s {
            Scalar::Number(x) => Ok(TimeExpr {
                expr: Expr::parse("0").map_err(|_| invalid(what, "internal"))?,
                constant: Some(*x),
            }),
            Scalar::Expr(text) => {
                let expr = Expr::parse(text).map_err(|e| Error::Parse {
                    location: Location::source(source),
                    message: format!("{what} = \"{text}\": {e}"),
                })?;
                for n in expr.names() {
                    if n != "t" && !params.contains_key(&n) {
                        return Err(invalid(
                            what,
                            &format!(
                                "\"{text}\": unknown parameter '{n}' (parameters: {}; and t, the time)",
                                params.keys().cloned().collect::<Vec<_>>().join(", ")
                            ),
                        ));
                    }
                }
                let constant = if expr.names().iter().any(|n| n == "t") {
                    None
                } else {
                    Some(eval(&expr, params, 0.0, what)?)
                };
                Ok(TimeExpr { expr, constant })
            }
        }
    }

    /// The value at time t.
    pub fn at(&self, params: &BTreeMap<String, f64>, t: f64) -> Result<f64> {
        match self.constant {
            Some(c) => Ok(c),
            None => eval(&self.expr, params, t, "expression"),
        }
    }
}

fn eval(e: &Expr, params: &BTreeMap<String, f64>, t: f64, what: &str) -> Result<f64> {
    let mut p = params.clone();
    p.insert("t".into(), t);
    e.eval(&p).map_err(|err| match err {
        EvalError::UnknownName(n) => invalid(what, &format!("unknown parameter '{n}'")),
        EvalError::NotFinite => invalid(what, "the value is not finite"),
    })
}

fn invalid(what: &str, message: &str) -> Error {
    Error::InvalidArgument {
        what: what.to_string(),
        message: message.to_string(),
    }
}

/// A task's desired velocity, target and gain, as functions of time.
#[derive(Debug, Clone)]
pub struct TaskCommand {
    /// ẋ_d, one expression per task row.
    pub velocity: Vec<TimeExpr>,
    /// The target, when given.
    pub target: Option<Vec<TimeExpr>>,
    /// K ≥ 0.
    pub gain: f64,
}

/// A scenario, checked against its model.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file as read (with parameter overrides applied).
    pub file: ScenarioFile,
    /// Where it came from.
    pub source: String,
    /// The model, with the scenario's model options and parameter overrides.
    pub model: Model,
    /// The task stack.
    pub stack: Stack,
    /// Per task: velocity, target, gain.
    pub commands: Vec<TaskCommand>,
    /// Solver settings.
    pub settings: PrioritySettings,
    /// The scenario's parameters.
    pub parameters: BTreeMap<String, f64>,
    /// Initial configuration (zeros when not given).
    pub initial_q: Vec<f64>,
    /// CLIK time step, s.
    pub dt: f64,
    /// CLIK duration, s.
    pub duration: f64,
    /// CLIK divergence limit on |q̇|, rad/s.
    pub max_joint_speed: f64,
}

/// Parses a scenario file (`source` names it in messages).
pub fn parse(text: &str, source: &str) -> Result<ScenarioFile> {
    let f: ScenarioFile = super::toml::from_str(text, source)?;
    if f.format != FORMAT {
        return Err(Error::Parse {
            location: Location::source(source),
            message: format!("format = \"{}\": expected \"{FORMAT}\"", f.format),
        });
    }
    if f.version != 1 {
        return Err(Error::Parse {
            location: Location::source(source),
            message: format!("version = {}: this nullspace reads version 1", f.version),
        });
    }
    Ok(f)
}

/// Reads a scenario from a file, or a built-in one (`builtin:ex1`).
pub fn load(spec: &str, overrides: &[(String, f64)]) -> Result<Scenario> {
    let (text, base): (String, Option<std::path::PathBuf>) = match spec.strip_prefix("builtin:") {
        Some(name) => (crate::builtin::scenario_text(name)?.to_string(), None),
        None => {
            let t = std::fs::read_to_string(spec).map_err(|source| Error::Io {
                path: spec.to_string(),
                source,
            })?;
            (
                t,
                std::path::Path::new(spec).parent().map(|p| p.to_path_buf()),
            )
        }
    };
    let file = parse(&text, spec)?;
    build(file, spec, base.as_deref(), overrides)
}

/// Checks a parsed scenario and builds its model, stack and settings. `overrides` are
/// `--param NAME=VALUE`: a scenario parameter, else a model parameter of the same name.
pub fn build(
    mut file: ScenarioFile,
    source: &str,
    base: Option<&std::path::Path>,
    overrides: &[(String, f64)],
) -> Result<Scenario> {
    let model_spec =
        if file.model.starts_with("builtin:") || std::path::Path::new(&file.model).is_absolute() {
            file.model.clone()
        } else {
            match base {
                Some(b) => b.join(&file.model).to_string_lossy().into_owned(),
                None => file.model.clone(),
            }
        };
    let mut loaded: LoadedDescription = crate::io::load_description(&model_spec)?;
    for (name, value) in overrides {
        if let Some(v) = file.parameters.get_mut(name) {
            *v = *value;
        } else if loaded.description.parameters.contains_key(name) {
            loaded.description.set_parameter(name, *value)?;
        } else {
            let mut known: Vec<String> = file.parameters.keys().cloned().collect();
            known.extend(loaded.description.parameters.keys().cloned());
            return Err(Error::UnknownName {
                kind: "parameter",
                name: name.clone(),
                known,
            });
        }
    }
    if let Some(o) = &file.model_options {
        if let Some(g) = o.gravity {
            loaded.description = loaded.description.clone().gravity(g);
        }
        for (j, v) in &o.lock {
            loaded.description.locked.insert(j.clone(), *v);
        }
        match o.coordinates.as_deref() {
            None => {}
            Some("joint") => loaded.description.coordinates = Some(CoordinatesDescription::joint()),
            Some("absolute") => {
                loaded.description.coordinates = Some(CoordinatesDescription::absolute())
            }
            Some(other) => {
                return Err(invalid(
                    "model_options.coordinates",
                    &format!("\"{other}\": expected joint or absolute"),
                ));
            }
        }
    }
    let model = loaded.build()?;
    let params = file.parameters.clone();
    if file.tasks.is_empty() {
        return Err(invalid(
            "tasks",
            "the stack is empty: add at least one [[tasks]]",
        ));
    }
    let mut tasks = Vec::new();
    let mut commands = Vec::new();
    for tf in &file.tasks {
        let what = |field: &str| format!("task '{}' {field}", tf.name);
        let (task, dim) = task_from_file(tf, &model, &params, source)?;
        let velocity = match &tf.velocity {
            None => (0..dim)
                .map(|_| TimeExpr::new(&Scalar::Number(0.0), &params, &what("velocity"), source))
                .collect::<Result<Vec<_>>>()?,
            Some(v) => {
                if v.len() != dim {
                    return Err(Error::Dimension {
                        what: what("velocity"),
                        expected: dim,
                        got: v.len(),
                    });
                }
                v.iter()
                    .enumerate()
                    .map(|(i, s)| {
                        TimeExpr::new(s, &params, &what(&format!("velocity[{i}]")), source)
                    })
                    .collect::<Result<Vec<_>>>()?
            }
        };
        let target = match &tf.target {
            None => None,
            Some(v) => Some(
                v.iter()
                    .enumerate()
                    .map(|(i, s)| TimeExpr::new(s, &params, &what(&format!("target[{i}]")), source))
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let gain = match &tf.gain {
            None => 0.0,
            Some(g) => TimeExpr::new(g, &params, &what("gain"), source)?.at(&params, 0.0)?,
        };
        if !(gain >= 0.0 && gain.is_finite()) {
            return Err(invalid(&what("gain"), &format!("{gain}: must be ≥ 0")));
        }
        let task = match &target {
            Some(t) => task.with_target(
                t.iter()
                    .map(|e| e.at(&params, 0.0))
                    .collect::<Result<Vec<_>>>()?,
            ),
            None => task,
        };
        tasks.push(task);
        commands.push(TaskCommand {
            velocity,
            target,
            gain,
        });
    }
    let levels: Vec<Vec<usize>> = match &file.stack {
        None => (0..tasks.len()).map(|i| vec![i]).collect(),
        Some(s) => {
            let mut out = Vec::new();
            for level in &s.levels {
                let mut l = Vec::new();
                for name in level {
                    l.push(
                        tasks
                            .iter()
                            .position(|t: &Task| &t.name == name)
                            .ok_or_else(|| Error::UnknownName {
                                kind: "task",
                                name: name.clone(),
                                known: tasks.iter().map(|t| t.name.clone()).collect(),
                            })?,
                    );
                }
                out.push(l);
            }
            out
        }
    };
    let stack = Stack::new(&model, tasks, levels)?;
    let sf = file.solver.clone().unwrap_or_default();
    let mut settings = PrioritySettings::default();
    if let Some(m) = &sf.method {
        settings.method = parse_method(m)?;
    }
    if let Some(x) = sf.rank_tolerance {
        settings.rank_tolerance = x;
    }
    if let Some(x) = sf.damping_threshold {
        settings.damping_threshold = x;
    }
    if let Some(x) = sf.max_damping {
        settings.max_damping = x;
    }
    settings.weights = sf.weights.clone();
    settings.validate(model.nv())?;
    let initial_q = match file.initial.as_ref().and_then(|i| i.q.as_ref()) {
        None => vec![0.0; model.nq()],
        Some(q) => {
            if q.len() != model.nq() {
                return Err(Error::Dimension {
                    what: "initial.q".into(),
                    expected: model.nq(),
                    got: q.len(),
                });
            }
            q.iter()
                .enumerate()
                .map(|(i, s)| {
                    TimeExpr::new(s, &params, &format!("initial.q[{i}]"), source)?.at(&params, 0.0)
                })
                .collect::<Result<Vec<_>>>()?
        }
    };
    let c = file.clik.clone().unwrap_or_default();
    let dt = c.dt.unwrap_or(1e-3);
    let duration = c.duration.unwrap_or(1.0);
    let max_joint_speed = c.max_joint_speed.unwrap_or(1e3);
    for (name, v) in [
        ("clik.dt", dt),
        ("clik.duration", duration),
        ("clik.max_joint_speed", max_joint_speed),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(invalid(name, &format!("{v}: must be a positive number")));
        }
    }
    file.parameters = params.clone();
    Ok(Scenario {
        file,
        source: source.to_string(),
        model,
        stack,
        commands,
        settings,
        parameters: params,
        initial_q,
        dt,
        duration,
        max_joint_speed,
    })
}

/// `exact` or `damped`.
pub fn parse_method(m: &str) -> Result<Method> {
    match m {
        "exact" => Ok(Method::Exact),
        "damped" => Ok(Method::Damped),
        other => Err(invalid(
            "method",
            &format!("\"{other}\": expected exact or damped"),
        )),
    }
}

/// Index of a generalized coordinate by name, or by `q1`, `q2`… (1-based).
pub fn coordinate_index(model: &Model, name: &str) -> Result<usize> {
    if let Some(i) = model.coordinate_names().iter().position(|n| n == name) {
        return Ok(i);
    }
    if let Some(k) = name.strip_prefix('q').and_then(|d| d.parse::<usize>().ok()) {
        if k >= 1 && k <= model.nq() {
            return Ok(k - 1);
        }
    }
    let mut known: Vec<String> = model.coordinate_names().to_vec();
    known.extend((1..=model.nq()).map(|k| format!("q{k}")));
    Err(Error::UnknownName {
        kind: "coordinate",
        name: name.to_string(),
        known,
    })
}

fn task_from_file(
    tf: &TaskFile,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<(Task, usize)> {
    let what = |field: &str| format!("task '{}' {field}", tf.name);
    let frame = || -> Result<crate::model::FrameId> {
        let name = tf
            .frame
            .as_ref()
            .ok_or_else(|| invalid(&what("frame"), "is required for this task type"))?;
        model.frame_id(name)
    };
    let unused = |field: &str, present: bool| -> Result<()> {
        if present {
            Err(invalid(
                &what(field),
                &format!("does not apply to a {} task", tf.kind),
            ))
        } else {
            Ok(())
        }
    };
    let kind = match tf.kind.as_str() {
        "position" => {
            unused("coordinates", tf.coordinates.is_some())?;
            unused("matrix", tf.matrix.is_some())?;
            let mut point = Vector3::zeros();
            if let Some(p) = &tf.point {
                for (i, s) in p.iter().enumerate() {
                    point[i] = TimeExpr::new(s, params, &what(&format!("point[{i}]")), source)?
                        .at(params, 0.0)?;
                }
            }
            let components = parse_components(tf.components.as_deref().unwrap_or("xyz"))
                .map_err(|e| invalid(&what("components"), &e.to_string()))?;
            TaskKind::Position {
                frame: frame()?,
                point,
                components,
            }
        }
        "orientation" | "pose" => {
            unused("coordinates", tf.coordinates.is_some())?;
            unused("components", tf.components.is_some())?;
            unused("point", tf.point.is_some())?;
            unused("matrix", tf.matrix.is_some())?;
            if tf.kind == "pose" {
                TaskKind::Pose { frame: frame()? }
            } else {
                TaskKind::Orientation { frame: frame()? }
            }
        }
        "joint" => {
            unused("frame", tf.frame.is_some())?;
            unused("matrix", tf.matrix.is_some())?;
            let coordinates = match &tf.coordinates {
                None => (0..model.nq()).collect(),
                Some(names) => names
                    .iter()
                    .map(|n| coordinate_index(model, n))
                    .collect::<Result<Vec<_>>>()?,
            };
            TaskKind::Joint { coordinates }
        }
        "com" => {
            unused("frame", tf.frame.is_some())?;
            let components = parse_components(tf.components.as_deref().unwrap_or("xyz"))
                .map_err(|e| invalid(&what("components"), &e.to_string()))?;
            TaskKind::CenterOfMass { components }
        }
        "linear" => {
            let rows = tf
                .matrix
                .as_ref()
                .ok_or_else(|| invalid(&what("matrix"), "is required for a linear task"))?;
            if rows.is_empty() {
                return Err(invalid(&what("matrix"), "is empty"));
            }
            for (r, row) in rows.iter().enumerate() {
                if row.len() != model.nq() {
                    return Err(Error::Dimension {
                        what: what(&format!("matrix row {r}")),
                        expected: model.nq(),
                        got: row.len(),
                    });
                }
            }
            TaskKind::Linear {
                matrix: DMatrix::from_fn(rows.len(), model.nq(), |r, c| rows[r][c]),
            }
        }
        other => {
            return Err(invalid(
                &what("type"),
                &format!("\"{other}\": expected position, orientation, pose, joint, com or linear"),
            ));
        }
    };
    let task = Task::new(&tf.name, kind);
    let dim = task.dim();
    Ok((task, dim))
}
