//! The tasks and constraints of a scenario file: one typed spec per kind, unknown fields
//! refused (see `docs/scenario-format.md`).
//!
//! A `[[tasks]]` or `[[constraints]]` table is read by [`read_task`] / [`read_constraint`]
//! (the scenario's `deserialize_with`): the table's `type` names the kind.
//! The kinds of the file format (`position`, `pose`, …, `point_on_line`, `weld`, …) read into
//! the file structs; every other `type` of [`FeatureSpec::TYPES`] (`relative_position`,
//! `point`, `coordinates`, `center_of_mass`, `linear_map`, `formula`) is any feature of
//! [`crate::feature`]: the helper removes `type` and the fields common to every task
//! (`name`, `target`, `velocity`, `gain`, `bounds`) or constraint (`name`, `reference`)
//! from the table and deserializes the rest into the variant's struct, which refuses
//! unknown fields (serde's `deny_unknown_fields` does not work through an internally
//! tagged enum, serde-rs/serde#2123). Such a feature is then a task (with `target`), an
//! inequality task (with `bounds`, `[solver] method = "hqp"`) or a constraint held at
//! `reference` (default zero).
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
//! use nullspace::io::scenario_features::read_task;
//! let t = read_task(toml::from_str(text).unwrap()).unwrap();
//! assert_eq!(t.feature.unwrap().spec.type_name(), "relative_position");
//! let bad = text.replace("components", "componets");
//! let err = read_task(toml::from_str(&bad).unwrap()).unwrap_err();
//! assert!(err.contains("task 'hands'") && err.contains("componets"), "{err}");
//! ```

use super::scenario::{ConstraintFile, TaskFile, coordinate_index, number_at_zero, scalar_at_zero};
use crate::constraints::{Constraint, ConstraintKind};
use crate::feature::{FeatureSpec, struct_fields};
use crate::model::Model;
use crate::model::description::{Scalar, Vec3};
use crate::redundancy::hqp_tasks::{BoundedFeature, InequalityKind, InequalityTask};
use crate::spatial::Transform;
use crate::tasks::{Task, TaskKind, parse_components};
use crate::{Error, Result};
use nalgebra::{DMatrix, Vector3};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;

/// A feature read from a task or constraint table, with a constraint's `reference`.
///
/// ```
/// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
/// let e = nullspace::io::scenario_features::FeatureEntry {
///     spec: FeatureSpec::RelativePosition(RelativePositionSpec::new("a", "b")),
///     reference: None,
/// };
/// assert!(e.reference.is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureEntry {
    /// The feature.
    pub spec: FeatureSpec,
    /// The value a constraint holds it at (default zero; not for tasks).
    pub reference: Option<Vec<Scalar>>,
}

fn invalid(what: &str, message: &str) -> Error {
    Error::InvalidArgument {
        what: what.to_string(),
        message: message.to_string(),
    }
}

/// The task types of the file format (read into [`TaskFile`]'s fields).
const TASK_TYPES: [&str; 9] = [
    "position",
    "orientation",
    "pose",
    "joint",
    "com",
    "linear",
    "plane",
    "distance",
    "joint_limits",
];
/// The constraint types of the file format (read into [`ConstraintFile`]'s fields).
const CONSTRAINT_TYPES: [&str; 9] = [
    "point_coordinate",
    "point_on_line",
    "point_on_plane",
    "point_at",
    "point_to_point",
    "weld",
    "joint_value",
    "linear",
    "formula",
];

/// Splits a table into the keys in `common` and the rest; `type` goes to neither and is
/// returned.
fn split(mut table: toml::Table, common: &[&str]) -> (String, toml::Table, toml::Table) {
    let kind = match table.remove("type") {
        Some(toml::Value::String(s)) => s,
        _ => String::new(),
    };
    let mut head = toml::Table::new();
    for key in common {
        if let Some(v) = table.remove(*key) {
            head.insert((*key).to_string(), v);
        }
    }
    (kind, head, table)
}

/// `what 'name': message`, the name read from the table when it has one.
fn named(what: &str, table: &toml::Table, message: impl std::fmt::Display) -> String {
    match table.get("name").and_then(toml::Value::as_str) {
        Some(n) => format!("{what} '{n}': {message}"),
        None => format!("{what}: {message}"),
    }
}

/// Reads one `[[tasks]]` table: a kind of the file format into [`TaskFile`]'s fields, a
/// feature type into its spec (see the [module docs](self)). The error names the task.
///
/// # Errors
///
/// An unknown field (named), a missing or mistyped one.
///
/// ```
/// let t: toml::Table = toml::from_str("name = \"h\"\ntype = \"relative_position\"\nframe = \"a\"\nrelative_to = \"b\"\ngain = 2.0").unwrap();
/// let task = nullspace::io::scenario_features::read_task(t).unwrap();
/// assert!(task.feature.is_some() && task.gain.is_some());
/// ```
pub fn read_task(table: toml::Table) -> std::result::Result<TaskFile, String> {
    let kind = table
        .get("type")
        .and_then(toml::Value::as_str)
        .unwrap_or("");
    if TASK_TYPES.contains(&kind) || !FeatureSpec::TYPES.contains(&kind) {
        return TaskFile::deserialize(toml::Value::Table(table.clone()))
            .map_err(|e| named("task", &table, e.message()));
    }
    let (kind, mut head, rest) = split(
        table.clone(),
        &["name", "target", "velocity", "gain", "bounds"],
    );
    head.insert("type".into(), toml::Value::String(kind.clone()));
    let spec = spec_from_table(&kind, rest)
        .unwrap_or_else(|| Err(format!("unknown type \"{kind}\"")))
        .map_err(|e| named("task", &table, e))?;
    let mut tf = TaskFile::deserialize(toml::Value::Table(head))
        .map_err(|e| named("task", &table, e.message()))?;
    tf.feature = Some(FeatureEntry {
        spec,
        reference: None,
    });
    Ok(tf)
}

/// Reads one `[[constraints]]` table, as [`read_task`] does.
///
/// # Errors
///
/// An unknown field (named), a missing or mistyped one.
///
/// ```
/// let t: toml::Table = toml::from_str("name = \"c\"\ntype = \"relative_position\"\nframe = \"a\"\nrelative_to = \"b\"\nreference = [0, 0, 1]").unwrap();
/// let c = nullspace::io::scenario_features::read_constraint(t).unwrap();
/// assert_eq!(c.feature.unwrap().reference.unwrap().len(), 3);
/// ```
pub fn read_constraint(table: toml::Table) -> std::result::Result<ConstraintFile, String> {
    let kind = table
        .get("type")
        .and_then(toml::Value::as_str)
        .unwrap_or("");
    if CONSTRAINT_TYPES.contains(&kind) || !FeatureSpec::TYPES.contains(&kind) {
        return ConstraintFile::deserialize(toml::Value::Table(table.clone()))
            .map_err(|e| named("constraint", &table, e.message()));
    }
    let (kind, mut head, rest) = split(table.clone(), &["name", "reference"]);
    let reference = match head.remove("reference") {
        None => None,
        Some(v) => Some(
            Vec::<Scalar>::deserialize(v)
                .map_err(|e| named("constraint", &table, format!("reference: {}", e.message())))?,
        ),
    };
    head.insert("type".into(), toml::Value::String(kind.clone()));
    let spec = spec_from_table(&kind, rest)
        .unwrap_or_else(|| Err(format!("unknown type \"{kind}\"")))
        .map_err(|e| named("constraint", &table, e))?;
    let mut c = ConstraintFile::deserialize(toml::Value::Table(head))
        .map_err(|e| named("constraint", &table, e.message()))?;
    c.feature = Some(FeatureEntry { spec, reference });
    Ok(c)
}

/// The keys a table of this kind may have: the file struct's fields, and for a feature type
/// its spec's fields and the common ones.
fn allowed_keys(
    file_fields: &'static [&'static str],
    kind: Option<&str>,
    common: &[&'static str],
) -> Vec<&'static str> {
    match kind.and_then(FeatureSpec::fields) {
        Some(f)
            if !file_fields.is_empty()
                && !TASK_TYPES.contains(&kind.unwrap_or(""))
                && !CONSTRAINT_TYPES.contains(&kind.unwrap_or("")) =>
        {
            let mut k: Vec<&'static str> = common.to_vec();
            k.push("type");
            k.extend_from_slice(f);
            k
        }
        _ => file_fields.to_vec(),
    }
}

/// Reads a table key by key, refusing a key no kind has at once, so that the error points
/// at its line (the kind-specific check follows in [`read_task`] / [`read_constraint`]).
struct TableSeed {
    what: &'static str,
    file_fields: &'static [&'static str],
    common: &'static [&'static str],
}

struct Refuse(String);

impl<'de> serde::de::DeserializeSeed<'de> for Refuse {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, _: D) -> std::result::Result<(), D::Error> {
        Err(D::Error::custom(self.0))
    }
}

impl<'de> serde::de::DeserializeSeed<'de> for TableSeed {
    type Value = toml::Table;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<toml::Table, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> serde::de::Visitor<'de> for TableSeed {
    type Value = toml::Table;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "a {} table", self.what)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<toml::Table, A::Error> {
        let mut table = toml::Table::new();
        let every: Vec<&str> = self
            .file_fields
            .iter()
            .chain(self.common)
            .chain(
                FeatureSpec::TYPES
                    .iter()
                    .filter_map(|t| FeatureSpec::fields(t))
                    .flatten(),
            )
            .copied()
            .collect();
        while let Some(key) = map.next_key::<String>()? {
            if !every.contains(&key.as_str()) && key != "type" {
                let kind = table.get("type").and_then(toml::Value::as_str);
                let expected = allowed_keys(self.file_fields, kind, self.common);
                let msg = named(
                    self.what,
                    &table,
                    format!(
                        "unknown field `{key}`, expected one of {}",
                        expected
                            .iter()
                            .map(|k| format!("`{k}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                );
                map.next_value_seed(Refuse(msg))?;
            }
            let v: toml::Value = map.next_value()?;
            table.insert(key, v);
        }
        Ok(table)
    }
}

/// A sequence of tables read with [`TableSeed`] and then `read`.
fn tables<'de, D: Deserializer<'de>, T>(
    d: D,
    seed: fn() -> TableSeed,
    read: fn(toml::Table) -> std::result::Result<T, String>,
) -> std::result::Result<Vec<T>, D::Error> {
    struct Seq<T> {
        seed: fn() -> TableSeed,
        read: fn(toml::Table) -> std::result::Result<T, String>,
    }
    impl<'de, T> serde::de::Visitor<'de> for Seq<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "an array of tables")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> std::result::Result<Vec<T>, A::Error> {
            let mut out = Vec::new();
            while let Some(t) = seq.next_element_seed((self.seed)())? {
                out.push((self.read)(t).map_err(A::Error::custom)?);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(Seq { seed, read })
}

/// `deserialize_with` of [`super::scenario::ScenarioFile::tasks`].
pub(crate) fn de_tasks<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<TaskFile>, D::Error> {
    let seed = || TableSeed {
        what: "task",
        file_fields: struct_fields::<TaskFile>(),
        common: &["name", "target", "velocity", "gain", "bounds"],
    };
    tables(d, seed, read_task)
}

/// `deserialize_with` of [`super::scenario::ScenarioFile::constraints`].
pub(crate) fn de_constraints<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<ConstraintFile>, D::Error> {
    let seed = || TableSeed {
        what: "constraint",
        file_fields: struct_fields::<ConstraintFile>(),
        common: &["name", "reference"],
    };
    tables(d, seed, read_constraint)
}

/// A file struct's table, with its feature's fields merged in.
fn table_of<T: Serialize>(
    fields: &T,
    entry: Option<&FeatureEntry>,
) -> std::result::Result<toml::Table, String> {
    let mut t = toml::Table::try_from(fields).map_err(|e| e.to_string())?;
    if let Some(entry) = entry {
        t.insert(
            "type".into(),
            toml::Value::String(entry.spec.type_name().into()),
        );
        if let Ok(fields) = toml::Table::try_from(entry.spec.field_values()) {
            t.extend(fields);
        }
        if let Some(r) = &entry.reference {
            let v = toml::Value::try_from(r).map_err(|e| e.to_string())?;
            t.insert("reference".into(), v);
        }
    }
    Ok(t)
}

/// `serialize_with` of [`super::scenario::ScenarioFile::tasks`].
pub(crate) fn ser_tasks<S: Serializer>(
    v: &[TaskFile],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    let tables = v
        .iter()
        .map(|t| table_of(t, t.feature.as_ref()))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(serde::ser::Error::custom)?;
    tables.serialize(s)
}

/// `serialize_with` of [`super::scenario::ScenarioFile::constraints`].
pub(crate) fn ser_constraints<S: Serializer>(
    v: &[ConstraintFile],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    let tables = v
        .iter()
        .map(|c| table_of(c, c.feature.as_ref()))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(serde::ser::Error::custom)?;
    tables.serialize(s)
}

/// A feature task with `bounds`: its inequality task (`[solver] method = "hqp"`).
///
/// # Errors
///
/// Bounds of the wrong length or depending on t, a gain that is missing or not > 0.
pub(crate) fn feature_inequality(
    tf: &TaskFile,
    entry: &FeatureEntry,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<InequalityTask> {
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    for (key, present) in [
        ("target", tf.target.is_some()),
        ("velocity", tf.velocity.is_some()),
    ] {
        if present {
            return Err(invalid(
                &what(key),
                "does not apply to a task with bounds (an inequality task keeps a value within bounds: it has no target or velocity)",
            ));
        }
    }
    let spec = entry
        .spec
        .with_values(params)
        .map_err(|m| invalid(&format!("task '{}'", tf.name), &m))?;
    let m =
        crate::feature::Feature::dim(&spec.build(model, params, &format!("task '{}'", tf.name))?);
    let side = |v: &Option<Vec<Scalar>>, key: &str, open: f64| -> Result<Vec<f64>> {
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
    let bounds = tf.bounds.as_ref();
    let lower = side(
        &bounds.and_then(|b| b.lower.clone()),
        "lower",
        f64::NEG_INFINITY,
    )?;
    let upper = side(
        &bounds.and_then(|b| b.upper.clone()),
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
    c: &ConstraintFile,
    entry: &FeatureEntry,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<Constraint> {
    let what = |key: &str| format!("constraint '{}' {key}", c.name);
    let feature = entry
        .spec
        .with_values(params)
        .map_err(|m| invalid(&format!("constraint '{}'", c.name), &m))?;
    let reference = match &entry.reference {
        None => vec![0.0; feature.dim()],
        Some(r) => r
            .iter()
            .enumerate()
            .map(|(i, s)| number_at_zero(s, params, &what(&format!("reference[{i}]")), source))
            .collect::<Result<Vec<_>>>()?,
    };
    Ok(Constraint::new(
        &c.name,
        ConstraintKind::Feature { feature, reference },
    ))
}

pub(crate) fn task_from_file(
    tf: &TaskFile,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<(Task, usize)> {
    let what = |field: &str| format!("task '{}' {field}", tf.name);
    if let Some(entry) = &tf.feature {
        let spec = entry
            .spec
            .with_values(params)
            .map_err(|m| invalid(&format!("task '{}'", tf.name), &m))?;
        let task = Task::new(&tf.name, TaskKind::Feature(spec));
        let dim = task.dim();
        return Ok((task, dim));
    }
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
                    point[i] = number_at_zero(s, params, &what(&format!("point[{i}]")), source)?;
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
                _ if !model.is_euclidean() => {
                    crate::tasks::joint::velocity_indices(model, tf.coordinates.as_deref())?
                }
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

/// A constraint table's fields, read with the table's parameters: each message names the
/// constraint and the field.
struct ConstraintFields<'a> {
    c: &'a ConstraintFile,
    params: &'a BTreeMap<String, f64>,
    source: &'a str,
}

impl ConstraintFields<'_> {
    fn what(&self, field: &str) -> String {
        format!("constraint '{}' {field}", self.c.name)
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

    fn frame(&self, f: &Option<String>, field: &str) -> Result<String> {
        f.clone()
            .ok_or_else(|| invalid(&self.what(field), "is required"))
    }

    fn value(&self) -> Result<f64> {
        self.c
            .value
            .as_ref()
            .map(|s| self.num(s, "value"))
            .unwrap_or_else(|| Err(invalid(&self.what("value"), "is required")))
    }
}

pub(crate) fn constraint_from_file(
    c: &ConstraintFile,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<Constraint> {
    let fields = ConstraintFields { c, params, source };
    if let Some(entry) = &c.feature {
        return feature_constraint(c, entry, params, source);
    }
    let kind = match geometric_constraint_kind(&fields)? {
        Some(kind) => kind,
        None => coordinate_constraint_kind(&fields, model)?,
    };
    Ok(Constraint::new(&c.name, kind))
}

/// The kind of a constraint on points and frames (`point_*`, `weld`); `None` for another
/// type.
fn geometric_constraint_kind(f: &ConstraintFields) -> Result<Option<ConstraintKind>> {
    let c = f.c;
    let kind = match c.kind.as_str() {
        "point_coordinate" => {
            let comp = parse_components(c.component.as_deref().unwrap_or(""))
                .map_err(|e| invalid(&f.what("component"), &e.to_string()))?;
            if comp.len() != 1 {
                return Err(invalid(&f.what("component"), "give one of x, y, z"));
            }
            ConstraintKind::PointCoordinate {
                frame: f.frame(&c.frame, "frame")?,
                point: f.v3(&c.point, "point", Some([0.0; 3]))?,
                component: comp[0],
                value: f.value()?,
            }
        }
        "point_on_line" => ConstraintKind::PointOnLine {
            frame: f.frame(&c.frame, "frame")?,
            point: f.v3(&c.point, "point", Some([0.0; 3]))?,
            line_point: f.v3(&c.through, "through", Some([0.0; 3]))?,
            direction: f.v3(&c.direction, "direction", None)?,
        },
        "point_on_plane" => ConstraintKind::PointOnPlane {
            frame: f.frame(&c.frame, "frame")?,
            point: f.v3(&c.point, "point", Some([0.0; 3]))?,
            plane_point: f.v3(&c.through, "through", Some([0.0; 3]))?,
            normal: f.v3(&c.normal, "normal", None)?,
        },
        "point_at" => ConstraintKind::PointAtPosition {
            frame: f.frame(&c.frame, "frame")?,
            point: f.v3(&c.point, "point", Some([0.0; 3]))?,
            position: f.v3(&c.position, "position", None)?,
        },
        "point_to_point" => ConstraintKind::PointToPoint {
            frame_a: f.frame(&c.frame_a, "frame_a")?,
            point_a: f.v3(&c.point_a, "point_a", Some([0.0; 3]))?,
            frame_b: f.frame(&c.frame_b, "frame_b")?,
            point_b: f.v3(&c.point_b, "point_b", Some([0.0; 3]))?,
            components: parse_components(c.components.as_deref().unwrap_or("xyz"))
                .map_err(|e| invalid(&f.what("components"), &e.to_string()))?,
        },
        "weld" => {
            let xyz = f.v3(&c.xyz, "xyz", Some([0.0; 3]))?;
            let rpy = f.v3(&c.rpy, "rpy", Some([0.0; 3]))?;
            ConstraintKind::Weld {
                frame_a: f.frame(&c.frame_a, "frame_a")?,
                frame_b: f.frame(&c.frame_b, "frame_b")?,
                offset: Transform::from_xyz_rpy(xyz.into(), rpy.into()),
            }
        }
        _ => return Ok(None),
    };
    Ok(Some(kind))
}

/// The kind of a constraint on the coordinates (`joint_value`, `linear`, `formula`); an
/// error naming every type for an unknown one.
fn coordinate_constraint_kind(f: &ConstraintFields, model: &Model) -> Result<ConstraintKind> {
    let c = f.c;
    Ok(match c.kind.as_str() {
        "joint_value" => {
            let name = c
                .coordinate
                .as_ref()
                .ok_or_else(|| invalid(&f.what("coordinate"), "is required"))?;
            ConstraintKind::JointValue {
                coordinate: coordinate_index(model, name)?,
                value: f.value()?,
            }
        }
        "linear" => {
            let coefficients = c
                .coefficients
                .as_ref()
                .ok_or_else(|| invalid(&f.what("coefficients"), "is required"))?;
            let coefficients = coefficients
                .iter()
                .enumerate()
                .map(|(i, s)| f.num(s, &format!("coefficients[{i}]")))
                .collect::<Result<Vec<_>>>()?;
            ConstraintKind::Linear {
                coefficients,
                value: f.value()?,
            }
        }
        "formula" => ConstraintKind::Formula {
            expression: c
                .expression
                .clone()
                .ok_or_else(|| invalid(&f.what("expression"), "is required"))?,
        },
        other => {
            return Err(invalid(
                &f.what("type"),
                &format!(
                    "\"{other}\": expected point_coordinate, point_on_line, point_on_plane, point_at, point_to_point, weld, joint_value, linear or formula"
                ),
            ));
        }
    })
}

/// The feature spec of type `kind` read from `table` (its fields only): `None` when `kind`
/// is not a feature type, the deserializer's message for an unknown or mistyped field.
fn spec_from_table(
    kind: &str,
    table: toml::Table,
) -> Option<std::result::Result<FeatureSpec, String>> {
    FeatureSpec::deserialize_kind(kind, toml::Value::Table(table))
        .map(|r| r.map_err(|e: toml::de::Error| e.message().to_string()))
}
