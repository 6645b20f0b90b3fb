//! The tasks and constraints of a scenario built against its model: each typed kind of
//! [`super::scenario_schema`] into a [`Task`], an inequality task or a [`Constraint`],
//! matched exhaustively. A feature kind (`relative_position`, `point`, `coordinates`,
//! `center_of_mass`, `linear_map`, `formula`, …) is a task (with `target`), an inequality
//! task (with `bounds`, `[solver] method = "hqp"`) or a constraint held at `reference`
//! (default zero).
//!
//! # Examples
//!
//! ```
//! let text = r#"
//! name = "hands"
//! type = "relative_position"
//! frame = "tool0"
//! relative_to = "base_link"
//! components = "z"
//! target = [0.3]
//! "#;
//! use nullspace::io::scenario::TaskEntry;
//! let t: TaskEntry = toml::from_str(text).unwrap();
//! assert_eq!(t.kind.type_name(), "relative_position");
//! let bad = text.replace("components", "componets");
//! let err = toml::from_str::<TaskEntry>(&bad).unwrap_err().to_string();
//! assert!(err.contains("task 'hands'") && err.contains("componets"), "{err}");
//! ```

use super::scenario::{
    ConstraintEntry, TaskEntry, coordinate_index, number_at_zero, scalar_at_zero,
};
use super::scenario_schema::{
    ConstraintKindFile, FeatureConstraintFile, FeatureTaskFile, TaskKindFile,
};
use crate::constraints::{Constraint, ConstraintKind};
use crate::model::Model;
use crate::model::description::{Scalar, Vec3};
use crate::redundancy::hqp_tasks::{BoundedFeature, InequalityKind, InequalityTask};
use crate::spatial::Transform;
use crate::tasks::{Task, TaskKind, parse_components};
use crate::{Error, Result};
use nalgebra::{DMatrix, Vector3};
use std::collections::BTreeMap;

fn invalid(what: &str, message: &str) -> Error {
    Error::InvalidArgument {
        what: what.to_string(),
        message: message.to_string(),
    }
}

/// A feature task with `bounds`: its inequality task (`[solver] method = "hqp"`).
///
/// # Errors
///
/// Bounds of the wrong length or depending on t, a gain that is missing or not > 0.
pub(crate) fn feature_inequality(
    tf: &TaskEntry,
    feature: &FeatureTaskFile,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<InequalityTask> {
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    let spec = feature
        .spec
        .with_values(params)
        .map_err(|m| invalid(&format!("task '{}'", tf.name), &m))?;
    let m =
        crate::feature::Feature::dim(&spec.build(model, params, &format!("task '{}'", tf.name))?);
    let side = |v: Option<&Vec<Scalar>>, key: &str, open: f64| -> Result<Vec<f64>> {
        match v {
            None => Ok(vec![open; m]),
            Some(v) => {
                crate::error::check_length(&what(&format!("bounds.{key}")), m, v.len())?;
                v.iter()
                    .enumerate()
                    .map(|(i, s)| {
                        scalar_at_zero(s, params, &what(&format!("bounds.{key}[{i}]")), source)
                    })
                    .collect()
            }
        }
    };
    let bounds = feature.bounds.as_ref();
    let lower = side(
        bounds.and_then(|b| b.lower.as_ref()),
        "lower",
        f64::NEG_INFINITY,
    )?;
    let upper = side(
        bounds.and_then(|b| b.upper.as_ref()),
        "upper",
        f64::INFINITY,
    )?;
    let gain = match &tf.gain {
        None => {
            return Err(invalid(
                &what("gain"),
                "is required for a task with bounds (K > 0, 1/s)",
            ));
        }
        Some(g) => scalar_at_zero(g, params, &what("gain"), source)?,
    };
    Ok(InequalityTask {
        name: tf.name.clone(),
        kind: InequalityKind::Feature(BoundedFeature {
            feature: spec,
            lower,
            upper,
        }),
        gain,
    })
}

/// A feature held at its reference.
fn feature_constraint(
    name: &str,
    entry: &FeatureConstraintFile,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<Constraint> {
    let what = |key: &str| format!("constraint '{name}' {key}");
    let feature = entry
        .spec
        .with_values(params)
        .map_err(|m| invalid(&format!("constraint '{name}'"), &m))?;
    let reference = match &entry.reference {
        None => vec![0.0; feature.dim()],
        Some(r) => r
            .iter()
            .enumerate()
            .map(|(i, s)| number_at_zero(s, params, &what(&format!("reference[{i}]")), source))
            .collect::<Result<Vec<_>>>()?,
    };
    Ok(Constraint::new(
        name,
        ConstraintKind::Feature { feature, reference },
    ))
}

/// An equality task of the file, with its dimension.
pub(crate) fn task_from_file(
    tf: &TaskEntry,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<(Task, usize)> {
    let what = |field: &str| format!("task '{}' {field}", tf.name);
    let frame = |frame: &Option<String>| -> Result<crate::model::FrameId> {
        let name = frame
            .as_ref()
            .ok_or_else(|| invalid(&what("frame"), "is required for this task type"))?;
        model.frame_id(name)
    };
    let components = |c: &Option<String>| {
        parse_components(c.as_deref().unwrap_or("xyz"))
            .map_err(|e| invalid(&what("components"), &e.to_string()))
    };
    let kind = match &tf.kind {
        TaskKindFile::Feature(entry) => {
            let spec = entry
                .spec
                .with_values(params)
                .map_err(|m| invalid(&format!("task '{}'", tf.name), &m))?;
            TaskKind::Feature(spec)
        }
        TaskKindFile::Position(p) => {
            let mut point = Vector3::zeros();
            if let Some(v) = &p.point {
                for (i, s) in v.iter().enumerate() {
                    point[i] = number_at_zero(s, params, &what(&format!("point[{i}]")), source)?;
                }
            }
            TaskKind::Position {
                frame: frame(&p.frame)?,
                point,
                components: components(&p.components)?,
            }
        }
        TaskKindFile::Orientation(f) => TaskKind::Orientation {
            frame: frame(&f.frame)?,
        },
        TaskKindFile::Pose(f) => TaskKind::Pose {
            frame: frame(&f.frame)?,
        },
        TaskKindFile::Joint(j) => TaskKind::Joint {
            coordinates: match &j.coordinates {
                _ if !model.is_euclidean() => {
                    crate::tasks::joint::velocity_indices(model, j.coordinates.as_deref())?
                }
                None => (0..model.nq()).collect(),
                Some(names) => names
                    .iter()
                    .map(|n| coordinate_index(model, n))
                    .collect::<Result<Vec<_>>>()?,
            },
        },
        TaskKindFile::Com(c) => TaskKind::CenterOfMass {
            components: components(&c.components)?,
        },
        TaskKindFile::Linear(l) => linear_task(&what, l.matrix.as_ref(), model)?,
        TaskKindFile::Plane(_)
        | TaskKindFile::Distance(_)
        | TaskKindFile::JointLimits(_)
        | TaskKindFile::ComPolygon(_) => {
            return Err(invalid(
                &what("type"),
                &format!(
                    "\"{}\" is an inequality task ([solver] method = \"hqp\")",
                    tf.kind.type_name()
                ),
            ));
        }
    };
    let task = Task::new(&tf.name, kind);
    let dim = task.dim();
    Ok((task, dim))
}

/// A linear task's matrix: nq entries per row.
fn linear_task(
    what: &dyn Fn(&str) -> String,
    rows: Option<&Vec<Vec<f64>>>,
    model: &Model,
) -> Result<TaskKind> {
    let rows = rows.ok_or_else(|| invalid(&what("matrix"), "is required for a linear task"))?;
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
    Ok(TaskKind::Linear {
        matrix: DMatrix::from_fn(rows.len(), model.nq(), |r, c| rows[r][c]),
    })
}

/// A constraint table's fields, read with the table's parameters: each message names the
/// constraint and the field.
struct ConstraintFields<'a> {
    name: &'a str,
    params: &'a BTreeMap<String, f64>,
    source: &'a str,
}

impl ConstraintFields<'_> {
    fn what(&self, field: &str) -> String {
        format!("constraint '{}' {field}", self.name)
    }

    fn num(&self, s: &Scalar, field: &str) -> Result<f64> {
        number_at_zero(s, self.params, &self.what(field), self.source)
    }

    fn v3(&self, v: &Option<Vec3>, field: &str, default: Option<[f64; 3]>) -> Result<Vector3<f64>> {
        match v {
            Some(v) => {
                let mut out = Vector3::zeros();
                for (i, s) in v.iter().enumerate() {
                    out[i] = self.num(s, &format!("{field}[{i}]"))?;
                }
                Ok(out)
            }
            None => default
                .map(Vector3::from)
                .ok_or_else(|| invalid(&self.what(field), "is required")),
        }
    }

    /// A point in a frame (default its origin).
    fn point(&self, v: &Option<Vec3>) -> Result<Vector3<f64>> {
        self.v3(v, "point", Some([0.0; 3]))
    }

    fn frame(&self, f: &Option<String>, field: &str) -> Result<String> {
        f.clone()
            .ok_or_else(|| invalid(&self.what(field), "is required"))
    }

    fn value(&self, value: &Option<Scalar>) -> Result<f64> {
        value
            .as_ref()
            .map(|s| self.num(s, "value"))
            .unwrap_or_else(|| Err(invalid(&self.what("value"), "is required")))
    }
}

/// A constraint of the file.
pub(crate) fn constraint_from_file(
    c: &ConstraintEntry,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<Constraint> {
    let f = ConstraintFields {
        name: &c.name,
        params,
        source,
    };
    let kind = match &c.kind {
        ConstraintKindFile::Feature(entry) => {
            return feature_constraint(&c.name, entry, params, source);
        }
        ConstraintKindFile::PointCoordinate(k) => {
            let comp = parse_components(k.component.as_deref().unwrap_or(""))
                .map_err(|e| invalid(&f.what("component"), &e.to_string()))?;
            let [component] = comp[..] else {
                return Err(invalid(&f.what("component"), "give one of x, y, z"));
            };
            ConstraintKind::PointCoordinate {
                frame: f.frame(&k.frame, "frame")?,
                point: f.point(&k.point)?,
                component,
                value: f.value(&k.value)?,
            }
        }
        ConstraintKindFile::PointOnLine(k) => ConstraintKind::PointOnLine {
            frame: f.frame(&k.frame, "frame")?,
            point: f.point(&k.point)?,
            line_point: f.v3(&k.through, "through", Some([0.0; 3]))?,
            direction: f.v3(&k.direction, "direction", None)?,
        },
        ConstraintKindFile::PointOnPlane(k) => ConstraintKind::PointOnPlane {
            frame: f.frame(&k.frame, "frame")?,
            point: f.point(&k.point)?,
            plane_point: f.v3(&k.through, "through", Some([0.0; 3]))?,
            normal: f.v3(&k.normal, "normal", None)?,
        },
        ConstraintKindFile::PointAt(k) => ConstraintKind::PointAtPosition {
            frame: f.frame(&k.frame, "frame")?,
            point: f.point(&k.point)?,
            position: f.v3(&k.position, "position", None)?,
        },
        ConstraintKindFile::PointToPoint(k) => ConstraintKind::PointToPoint {
            frame_a: f.frame(&k.frame_a, "frame_a")?,
            point_a: f.v3(&k.point_a, "point_a", Some([0.0; 3]))?,
            frame_b: f.frame(&k.frame_b, "frame_b")?,
            point_b: f.v3(&k.point_b, "point_b", Some([0.0; 3]))?,
            components: parse_components(k.components.as_deref().unwrap_or("xyz"))
                .map_err(|e| invalid(&f.what("components"), &e.to_string()))?,
        },
        ConstraintKindFile::Weld(k) => {
            let xyz = f.v3(&k.xyz, "xyz", Some([0.0; 3]))?;
            let rpy = f.v3(&k.rpy, "rpy", Some([0.0; 3]))?;
            ConstraintKind::Weld {
                frame_a: f.frame(&k.frame_a, "frame_a")?,
                frame_b: f.frame(&k.frame_b, "frame_b")?,
                offset: Transform::from_xyz_rpy(xyz.into(), rpy.into()),
            }
        }
        ConstraintKindFile::JointValue(k) => {
            let name = k
                .coordinate
                .as_ref()
                .ok_or_else(|| invalid(&f.what("coordinate"), "is required"))?;
            ConstraintKind::JointValue {
                coordinate: coordinate_index(model, name)?,
                value: f.value(&k.value)?,
            }
        }
        ConstraintKindFile::Linear(k) => {
            let coefficients = k
                .coefficients
                .as_ref()
                .ok_or_else(|| invalid(&f.what("coefficients"), "is required"))?
                .iter()
                .enumerate()
                .map(|(i, s)| f.num(s, &format!("coefficients[{i}]")))
                .collect::<Result<Vec<_>>>()?;
            ConstraintKind::Linear {
                coefficients,
                value: f.value(&k.value)?,
            }
        }
        ConstraintKindFile::Formula(k) => ConstraintKind::Formula {
            expression: k
                .expression
                .clone()
                .ok_or_else(|| invalid(&f.what("expression"), "is required"))?,
        },
    };
    Ok(Constraint::new(&c.name, kind))
}
