//! The inequality tasks of a scenario (`type = "position"` with `bounds`, `"plane"`,
//! `"distance"`, `"joint_limits"`, `"com_polygon"`), read into the typed specs of
//! [`crate::redundancy::hqp_tasks`], and the HQP levels of `[stack] levels`
//! (see `docs/scenario-format.md`). They are valid only with `[solver] method = "hqp"`.
//!
//! # Examples
//!
//! ```
//! let text = nullspace::builtin::scenario_text("ex1").unwrap();
//! let file = nullspace::io::scenario::parse(text, "ex1").unwrap();
//! assert!(file.tasks.iter().all(|t| !t.kind.is_inequality()));
//! ```

use super::scenario::{TaskEntry, scalar_at_zero};
use super::scenario_schema::{
    ComPolygonTaskFile, DistanceTaskFile, JointLimitsTaskFile, PlaneTaskFile, PositionTaskFile,
    TaskKindFile,
};
use crate::model::Model;
use crate::model::description::{Scalar, Vec3};
use crate::redundancy::bounds::ModelLimits;
use crate::redundancy::hqp_tasks::{
    ComPolygonTask, DistanceTask, InequalityKind, InequalityTask, JointLimitsTask, PlaneTask,
    PositionBoundsTask,
};
use crate::tasks::inequality::SupportPolygon;
use crate::tasks::parse_components;
use crate::{Error, Result};
use nalgebra::Vector3;
use std::collections::BTreeMap;

fn invalid(what: String, message: String) -> Error {
    Error::InvalidArgument { what, message }
}

/// Refuses a target or velocity on an inequality task (the reader refuses them at their
/// line for the inequality types; this also covers a position or feature with `bounds`).
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming the task and the key.
///
/// ```
/// let t: nullspace::io::scenario::TaskEntry = toml::from_str(r#"name = "p"
/// type = "position"
/// frame = "ee"
/// target = [0, 0, 0]"#).unwrap();
/// assert!(nullspace::io::scenario_hqp::refuse_commands(&t).is_ok());
/// let bounded = toml::from_str::<nullspace::io::scenario::TaskEntry>(r#"name = "p"
/// type = "position"
/// frame = "ee"
/// bounds = { lower = [0, 0, 0] }
/// target = [0, 0, 0]"#).unwrap_err();
/// assert!(bounded.message().contains("task 'p' target: does not apply to a task with bounds"), "{bounded}");
/// ```
pub fn refuse_commands(tf: &TaskEntry) -> Result<()> {
    if !tf.kind.is_inequality() {
        return Ok(());
    }
    for (key, present) in [
        ("target", tf.target.is_some()),
        ("velocity", tf.velocity.is_some()),
    ] {
        if present {
            return Err(invalid(
                format!("task '{}' {key}", tf.name),
                "does not apply to a task with bounds (an inequality task keeps a value within bounds: it has no target or velocity)".into(),
            ));
        }
    }
    Ok(())
}

/// Reads an inequality task of the file into its typed spec.
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming the task and the key for a missing value,
/// [`Error::OutOfRange`] for a value outside its domain; an unknown frame.
///
/// ```
/// use nullspace::io::scenario_hqp::inequality_from_file;
/// let model = nullspace::builtin::load("panda").unwrap();
/// let t: nullspace::io::scenario::TaskEntry = toml::from_str(r#"name = "floor"
/// type = "plane"
/// frame = "panda_link4"
/// normal = [0, 0, 1]
/// offset = 0.3
/// gain = 10"#).unwrap();
/// let task = inequality_from_file(&t, &model, &Default::default(), "s.toml").unwrap();
/// assert_eq!((task.kind.type_name(), task.gain), ("plane", 10.0));
/// ```
pub fn inequality_from_file(
    tf: &TaskEntry,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<InequalityTask> {
    refuse_commands(tf)?;
    let f = Fields {
        name: &tf.name,
        params,
        source,
    };
    if let TaskKindFile::Feature(feature) = &tf.kind {
        return super::scenario_features::feature_inequality(tf, feature, model, params, source);
    }
    let gain = inequality_gain(&f, tf.gain.as_ref())?;
    let kind = match &tf.kind {
        TaskKindFile::Position(p) if p.bounds.is_some() => {
            InequalityKind::PositionBounds(position_bounds(&f, p, model)?)
        }
        TaskKindFile::Plane(p) => InequalityKind::Plane(plane(&f, p, model)?),
        TaskKindFile::Distance(d) => InequalityKind::Distance(distance(&f, d, model)?),
        TaskKindFile::ComPolygon(c) => InequalityKind::ComPolygon(com_polygon(&f, c, model)?),
        TaskKindFile::JointLimits(j) => InequalityKind::JointLimits(joint_limits(&f, j, model)?),
        TaskKindFile::Position(_)
        | TaskKindFile::Feature(_)
        | TaskKindFile::Orientation(_)
        | TaskKindFile::Pose(_)
        | TaskKindFile::Joint(_)
        | TaskKindFile::Com(_)
        | TaskKindFile::Linear(_) => {
            return Err(invalid(
                f.what("type"),
                format!(
                    "\"{}\" without bounds is not an inequality task",
                    tf.kind.type_name()
                ),
            ));
        }
    };
    Ok(InequalityTask {
        name: tf.name.clone(),
        kind,
        gain,
    })
}

/// An inequality task's values, read with the scenario's parameters: each message names
/// the task and the key.
struct Fields<'a> {
    name: &'a str,
    params: &'a BTreeMap<String, f64>,
    source: &'a str,
}

impl Fields<'_> {
    fn what(&self, key: &str) -> String {
        format!("task '{}' {key}", self.name)
    }

    /// A number (constant: an expression of `t` is refused).
    fn num(&self, s: &Scalar, key: &str) -> Result<f64> {
        match s {
            Scalar::Number(x) if !x.is_nan() => Ok(*x),
            _ => scalar_at_zero(s, self.params, &self.what(key), self.source),
        }
    }

    /// A finite 3-vector, when given.
    fn vec3(&self, v: &Option<Vec3>, key: &str) -> Result<Option<Vector3<f64>>> {
        let Some(v) = v else { return Ok(None) };
        let mut out = Vector3::zeros();
        for (i, s) in v.iter().enumerate() {
            out[i] = self.num(s, &format!("{key}[{i}]"))?;
            if !out[i].is_finite() {
                return Err(Error::out_of_range(
                    self.what(key),
                    format!("{}: must be finite", out[i]),
                ));
            }
        }
        Ok(Some(out))
    }

    /// A 3-vector that is required for this kind.
    fn required3(&self, v: &Option<Vec3>, key: &str, kind: &str) -> Result<Vector3<f64>> {
        self.vec3(v, key)?
            .ok_or_else(|| invalid(self.what(key), format!("is required for a {kind} task")))
    }

    fn frame(&self, frame: &Option<String>, model: &Model) -> Result<crate::model::FrameId> {
        let name = frame
            .as_ref()
            .ok_or_else(|| invalid(self.what("frame"), "is required for this task type".into()))?;
        model.frame_id(name)
    }

    fn point(&self, p: &Option<Vec3>) -> Result<Vector3<f64>> {
        Ok(self.vec3(p, "point")?.unwrap_or_else(Vector3::zeros))
    }
}

fn plane(f: &Fields, p: &PlaneTaskFile, model: &Model) -> Result<PlaneTask> {
    let normal = f.required3(&p.normal, "normal", "plane")?;
    if !(normal.norm() > 0.0) {
        return Err(Error::out_of_range(f.what("normal"), "must not be zero"));
    }
    let offset = p.offset.as_ref().map_or(Ok(0.0), |s| f.num(s, "offset"))?;
    if !offset.is_finite() {
        return Err(Error::out_of_range(
            f.what("offset"),
            format!("{offset}: must be finite"),
        ));
    }
    Ok(PlaneTask {
        frame: f.frame(&p.frame, model)?,
        point: f.point(&p.point)?,
        normal,
        offset,
    })
}

fn distance(f: &Fields, d: &DistanceTaskFile, model: &Model) -> Result<DistanceTask> {
    let center = f.required3(&d.center, "center", "distance")?;
    let min = d.min.as_ref().map_or(Ok(0.0), |s| f.num(s, "min"))?;
    let max = d
        .max
        .as_ref()
        .map_or(Ok(f64::INFINITY), |s| f.num(s, "max"))?;
    if d.min.is_none() && d.max.is_none() {
        return Err(invalid(
            f.what("min"),
            "a distance task needs min (at least), max (at most) or both, m".into(),
        ));
    }
    if !(min >= 0.0 && min.is_finite() && max >= min) {
        return Err(Error::out_of_range(
            f.what("min"),
            format!("need 0 ≤ min ≤ max (max may be inf), got min = {min}, max = {max}"),
        ));
    }
    Ok(DistanceTask {
        frame: f.frame(&d.frame, model)?,
        point: f.point(&d.point)?,
        center,
        min,
        max,
    })
}

fn com_polygon(f: &Fields, c: &ComPolygonTaskFile, model: &Model) -> Result<ComPolygonTask> {
    let vertices = c.vertices.as_deref().ok_or_else(|| {
        invalid(
            f.what("vertices"),
            "is required for a com_polygon task: [[x, y], …] (world, m; ≥ 3, convex, in order)"
                .into(),
        )
    })?;
    if !(model.total_mass() > 0.0) {
        return Err(Error::unsupported(
            f.what("type"),
            "com_polygon needs a model with mass (its centre of mass)",
        ));
    }
    Ok(ComPolygonTask {
        polygon: SupportPolygon::new(vertices, &f.what("vertices"))?,
    })
}

/// The gain K of an inequality task: required, finite and > 0.
fn inequality_gain(f: &Fields, gain: Option<&Scalar>) -> Result<f64> {
    let gain = match gain {
        None => {
            return Err(invalid(
                f.what("gain"),
                "is required for an inequality task: K > 0 in 1/s (the rows are \
                 K (f_min − f) ≤ J q̇ ≤ K (f_max − f); K = 1/dt is the one-step linearisation)"
                    .into(),
            ));
        }
        Some(g) => f.num(g, "gain")?,
    };
    if !(gain > 0.0 && gain.is_finite()) {
        return Err(Error::out_of_range(
            f.what("gain"),
            format!("{gain}: must be finite and > 0"),
        ));
    }
    Ok(gain)
}

fn position_bounds(f: &Fields, p: &PositionTaskFile, model: &Model) -> Result<PositionBoundsTask> {
    let components = parse_components(p.components.as_deref().unwrap_or("xyz"))
        .map_err(|e| invalid(f.what("components"), e.to_string()))?;
    let m = components.len();
    let side = |v: &Option<Vec<Scalar>>, key: &str, default: f64| -> Result<Vec<f64>> {
        match v {
            None => Ok(vec![default; m]),
            Some(v) if v.len() != m => Err(invalid(
                f.what(&format!("bounds.{key}")),
                format!("has {} entries: need one per component ({m})", v.len()),
            )),
            Some(v) => v
                .iter()
                .enumerate()
                .map(|(i, s)| f.num(s, &format!("bounds.{key}[{i}]")))
                .collect(),
        }
    };
    let b = p.bounds.as_ref();
    let lower = side(&b.and_then(|b| b.lower.clone()), "lower", f64::NEG_INFINITY)?;
    let upper = side(&b.and_then(|b| b.upper.clone()), "upper", f64::INFINITY)?;
    if b.is_some_and(|b| b.lower.is_none() && b.upper.is_none()) {
        return Err(invalid(
            f.what("bounds"),
            "needs lower, upper or both (m, world; inf for an open side)".into(),
        ));
    }
    for (i, (l, u)) in lower.iter().zip(&upper).enumerate() {
        if !(l <= u) || *l == f64::INFINITY || *u == f64::NEG_INFINITY {
            return Err(Error::out_of_range(
                f.what("bounds"),
                format!("component {i}: need lower ≤ upper, got [{l}, {u}]"),
            ));
        }
    }
    Ok(PositionBoundsTask {
        frame: f.frame(&p.frame, model)?,
        point: f.point(&p.point)?,
        components,
        lower,
        upper,
    })
}

fn joint_limits(f: &Fields, j: &JointLimitsTaskFile, model: &Model) -> Result<JointLimitsTask> {
    let margin = j.margin.as_ref().map_or(Ok(0.0), |s| f.num(s, "margin"))?;
    if !(margin >= 0.0 && margin.is_finite()) {
        return Err(Error::out_of_range(
            f.what("margin"),
            format!("{margin}: must be finite and ≥ 0 (rad or m)"),
        ));
    }
    if model.nq() != model.nv() {
        return Err(Error::unsupported(
            f.what("type"),
            format!(
                "joint_limits needs nq = nv (this model has nq = {}, nv = {})",
                model.nq(),
                model.nv()
            ),
        ));
    }
    let l = ModelLimits::from_model(model);
    if !l.q_min.iter().chain(&l.q_max).any(|x| x.is_finite()) {
        return Err(Error::unsupported(
            f.what("type"),
            "the model has no position limits to keep away from",
        ));
    }
    for (i, (lo, hi)) in l.q_min.iter().zip(&l.q_max).enumerate() {
        if lo + margin > hi - margin {
            return Err(Error::out_of_range(
                f.what("margin"),
                format!(
                    "{margin} leaves no room for coordinate {} (limits [{lo}, {hi}])",
                    i + 1
                ),
            ));
        }
    }
    Ok(JointLimitsTask {
        margin,
        q_min: l.q_min,
        q_max: l.q_max,
    })
}
