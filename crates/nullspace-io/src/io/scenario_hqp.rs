//! The inequality tasks of a scenario (`type = "position"` with `bounds`, `"plane"`,
//! `"distance"`, `"joint_limits"`, `"com_polygon"`), read into the typed specs of
//! [`crate::redundancy::hqp_tasks`], and the HQP levels of `[stack] levels`
//! (see `docs/scenario-format.md`). They are valid only with `[solver] method = "hqp"`.
//!
//! # Examples
//!
//! ```
//! use nullspace::io::scenario_hqp::is_inequality;
//! let text = nullspace::builtin::scenario_text("ex1").unwrap();
//! let file = nullspace::io::scenario::parse(text, "ex1").unwrap();
//! assert!(file.tasks.iter().all(|t| !is_inequality(t)));
//! ```

use super::scenario::{TaskFile, scalar_at_zero};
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

/// True for a task of the file that is an inequality task: `plane`, `distance`,
/// `joint_limits`, `com_polygon`, or `position` with `bounds`.
///
/// ```
/// let t: nullspace::io::scenario::TaskFile = toml::from_str(r#"name = "e"
/// type = "plane""#).unwrap();
/// assert!(nullspace::io::scenario_hqp::is_inequality(&t));
/// ```
pub fn is_inequality(tf: &TaskFile) -> bool {
    matches!(
        tf.kind.as_str(),
        "plane" | "distance" | "joint_limits" | "com_polygon"
    ) || ((tf.kind == "position" || tf.feature.is_some()) && tf.bounds.is_some())
}

fn invalid(what: String, message: String) -> Error {
    Error::InvalidArgument { what, message }
}

/// The keys of a task file that are present, by name (those of inequality tasks included).
fn present_keys(tf: &TaskFile) -> [(&'static str, bool); 15] {
    [
        ("frame", tf.frame.is_some()),
        ("point", tf.point.is_some()),
        ("components", tf.components.is_some()),
        ("coordinates", tf.coordinates.is_some()),
        ("matrix", tf.matrix.is_some()),
        ("target", tf.target.is_some()),
        ("velocity", tf.velocity.is_some()),
        ("bounds", tf.bounds.is_some()),
        ("normal", tf.normal.is_some()),
        ("offset", tf.offset.is_some()),
        ("center", tf.center.is_some()),
        ("min", tf.min.is_some()),
        ("max", tf.max.is_some()),
        ("margin", tf.margin.is_some()),
        ("vertices", tf.vertices.is_some()),
    ]
}

/// Refuses the keys of inequality tasks on an equality task (called by the scenario
/// reader).
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming the task and the key.
///
/// ```
/// let t: nullspace::io::scenario::TaskFile = toml::from_str(r#"name = "p"
/// type = "pose"
/// margin = 0.1"#).unwrap();
/// let e = nullspace::io::scenario_hqp::refuse_inequality_keys(&t).unwrap_err().to_string();
/// assert!(e.contains("task 'p' margin"), "{e}");
/// ```
pub fn refuse_inequality_keys(tf: &TaskFile) -> Result<()> {
    for (key, present) in present_keys(tf).into_iter().skip(7) {
        if present {
            return Err(invalid(
                format!("task '{}' {key}", tf.name),
                format!(
                    "does not apply to a {} task (it is a key of the inequality tasks: \
                     position with bounds, plane, distance, joint_limits, com_polygon)",
                    tf.kind
                ),
            ));
        }
    }
    Ok(())
}

/// Reads an inequality task of the file into its typed spec.
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming the task and the key: a key that does not apply, a
/// missing or invalid value; an unknown frame.
///
/// ```
/// use nullspace::io::scenario_hqp::inequality_from_file;
/// let model = nullspace::builtin::load("panda").unwrap();
/// let t: nullspace::io::scenario::TaskFile = toml::from_str(r#"name = "floor"
/// type = "plane"
/// frame = "panda_link4"
/// normal = [0, 0, 1]
/// offset = 0.3
/// gain = 10"#).unwrap();
/// let task = inequality_from_file(&t, &model, &Default::default(), "s.toml").unwrap();
/// assert_eq!((task.kind.type_name(), task.gain), ("plane", 10.0));
/// ```
pub fn inequality_from_file(
    tf: &TaskFile,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<InequalityTask> {
    if let Some(e) = &tf.feature {
        return super::scenario_features::feature_inequality(tf, e, model, params, source);
    }
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    check_inequality_keys(tf)?;
    let num = |s: &Scalar, key: &str| -> Result<f64> {
        match s {
            Scalar::Number(x) if !x.is_nan() => Ok(*x),
            _ => scalar_at_zero(s, params, &what(key), source),
        }
    };
    let vec3 = |v: &Option<Vec3>, key: &str| -> Result<Option<Vector3<f64>>> {
        let Some(v) = v else { return Ok(None) };
        let mut out = Vector3::zeros();
        for (i, s) in v.iter().enumerate() {
            out[i] = num(s, &format!("{key}[{i}]"))?;
            if !out[i].is_finite() {
                return Err(invalid(what(key), format!("{}: must be finite", out[i])));
            }
        }
        Ok(Some(out))
    };
    let gain = inequality_gain(tf, &num)?;
    let frame = || -> Result<crate::model::FrameId> {
        let name = tf
            .frame
            .as_ref()
            .ok_or_else(|| invalid(what("frame"), "is required for this task type".into()))?;
        model.frame_id(name)
    };
    let point = vec3(&tf.point, "point")?.unwrap_or_else(Vector3::zeros);
    let kind = match tf.kind.as_str() {
        "position" => InequalityKind::PositionBounds(position_bounds(tf, frame()?, point, &num)?),
        "plane" => {
            let normal = vec3(&tf.normal, "normal")?
                .ok_or_else(|| invalid(what("normal"), "is required for a plane task".into()))?;
            if !(normal.norm() > 0.0) {
                return Err(invalid(what("normal"), "must not be zero".into()));
            }
            let offset = tf.offset.as_ref().map_or(Ok(0.0), |s| num(s, "offset"))?;
            if !offset.is_finite() {
                return Err(invalid(what("offset"), format!("{offset}: must be finite")));
            }
            InequalityKind::Plane(PlaneTask {
                frame: frame()?,
                point,
                normal,
                offset,
            })
        }
        "distance" => {
            let center = vec3(&tf.center, "center")?
                .ok_or_else(|| invalid(what("center"), "is required for a distance task".into()))?;
            let (min, max) = distance_range(tf, &num)?;
            InequalityKind::Distance(DistanceTask {
                frame: frame()?,
                point,
                center,
                min,
                max,
            })
        }
        "com_polygon" => {
            let vertices = tf.vertices.as_deref().ok_or_else(|| {
                invalid(
                    what("vertices"),
                    "is required for a com_polygon task: [[x, y], …] (world, m; ≥ 3, convex, \
                     in order)"
                        .into(),
                )
            })?;
            if !(model.total_mass() > 0.0) {
                return Err(invalid(
                    what("type"),
                    "com_polygon needs a model with mass (its centre of mass)".into(),
                ));
            }
            InequalityKind::ComPolygon(ComPolygonTask {
                polygon: SupportPolygon::new(vertices, &what("vertices"))?,
            })
        }
        _ => InequalityKind::JointLimits(joint_limits(tf, model, &num)?),
    };
    Ok(InequalityTask {
        name: tf.name.clone(),
        kind,
        gain,
    })
}

/// An error for a key of `tf` that its inequality type does not take.
fn check_inequality_keys(tf: &TaskFile) -> Result<()> {
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    let allowed: &[&str] = match tf.kind.as_str() {
        "position" => &["frame", "point", "components", "bounds"],
        "plane" => &["frame", "point", "normal", "offset"],
        "distance" => &["frame", "point", "center", "min", "max"],
        "com_polygon" => &["vertices"],
        _ => &["margin"],
    };
    for (key, present) in present_keys(tf) {
        if present && !allowed.contains(&key) {
            let why = if matches!(key, "target" | "velocity") {
                " (an inequality task keeps a value within bounds: it has no target or velocity)"
            } else {
                ""
            };
            return Err(invalid(
                what(key),
                format!(
                    "does not apply to a {} inequality task{why}; its keys are {}, gain",
                    tf.kind,
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// The gain K of an inequality task: required, finite and > 0.
fn inequality_gain(tf: &TaskFile, num: &dyn Fn(&Scalar, &str) -> Result<f64>) -> Result<f64> {
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    let gain = match &tf.gain {
        None => {
            return Err(invalid(
                what("gain"),
                "is required for an inequality task: K > 0 in 1/s (the rows are \
                 K (f_min − f) ≤ J q̇ ≤ K (f_max − f); K = 1/dt is the one-step linearisation)"
                    .into(),
            ));
        }
        Some(g) => num(g, "gain")?,
    };
    if !(gain > 0.0 && gain.is_finite()) {
        return Err(invalid(
            what("gain"),
            format!("{gain}: must be finite and > 0"),
        ));
    }
    Ok(gain)
}

/// A distance task's range (min, max), m: at least one given, 0 ≤ min ≤ max.
fn distance_range(tf: &TaskFile, num: &dyn Fn(&Scalar, &str) -> Result<f64>) -> Result<(f64, f64)> {
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    let min = tf.min.as_ref().map_or(Ok(0.0), |s| num(s, "min"))?;
    let max = tf
        .max
        .as_ref()
        .map_or(Ok(f64::INFINITY), |s| num(s, "max"))?;
    if tf.min.is_none() && tf.max.is_none() {
        return Err(invalid(
            what("min"),
            "a distance task needs min (at least), max (at most) or both, m".into(),
        ));
    }
    if !(min >= 0.0 && min.is_finite() && max >= min) {
        return Err(invalid(
            what("min"),
            format!("need 0 ≤ min ≤ max (max may be inf), got min = {min}, max = {max}"),
        ));
    }
    Ok((min, max))
}

fn position_bounds(
    tf: &TaskFile,
    frame: crate::model::FrameId,
    point: Vector3<f64>,
    num: &dyn Fn(&Scalar, &str) -> Result<f64>,
) -> Result<PositionBoundsTask> {
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    let components = parse_components(tf.components.as_deref().unwrap_or("xyz"))
        .map_err(|e| invalid(what("components"), e.to_string()))?;
    let m = components.len();
    let side = |v: &Option<Vec<Scalar>>, key: &str, default: f64| -> Result<Vec<f64>> {
        match v {
            None => Ok(vec![default; m]),
            Some(v) if v.len() != m => Err(invalid(
                what(&format!("bounds.{key}")),
                format!("has {} entries: need one per component ({m})", v.len()),
            )),
            Some(v) => v
                .iter()
                .enumerate()
                .map(|(i, s)| num(s, &format!("bounds.{key}[{i}]")))
                .collect(),
        }
    };
    let b = tf.bounds.as_ref();
    let lower = side(&b.and_then(|b| b.lower.clone()), "lower", f64::NEG_INFINITY)?;
    let upper = side(&b.and_then(|b| b.upper.clone()), "upper", f64::INFINITY)?;
    if b.is_some_and(|b| b.lower.is_none() && b.upper.is_none()) {
        return Err(invalid(
            what("bounds"),
            "needs lower, upper or both (m, world; inf for an open side)".into(),
        ));
    }
    for (i, (l, u)) in lower.iter().zip(&upper).enumerate() {
        if !(l <= u) || *l == f64::INFINITY || *u == f64::NEG_INFINITY {
            return Err(invalid(
                what("bounds"),
                format!("component {i}: need lower ≤ upper, got [{l}, {u}]"),
            ));
        }
    }
    Ok(PositionBoundsTask {
        frame,
        point,
        components,
        lower,
        upper,
    })
}

fn joint_limits(
    tf: &TaskFile,
    model: &Model,
    num: &dyn Fn(&Scalar, &str) -> Result<f64>,
) -> Result<JointLimitsTask> {
    let what = |key: &str| format!("task '{}' {key}", tf.name);
    let margin = tf.margin.as_ref().map_or(Ok(0.0), |s| num(s, "margin"))?;
    if !(margin >= 0.0 && margin.is_finite()) {
        return Err(invalid(
            what("margin"),
            format!("{margin}: must be finite and ≥ 0 (rad or m)"),
        ));
    }
    if model.nq() != model.nv() {
        return Err(invalid(
            what("type"),
            format!(
                "joint_limits needs nq = nv (this model has nq = {}, nv = {})",
                model.nq(),
                model.nv()
            ),
        ));
    }
    let l = ModelLimits::from_model(model);
    if !l.q_min.iter().chain(&l.q_max).any(|x| x.is_finite()) {
        return Err(invalid(
            what("type"),
            "the model has no position limits to keep away from".into(),
        ));
    }
    for (i, (lo, hi)) in l.q_min.iter().zip(&l.q_max).enumerate() {
        if lo + margin > hi - margin {
            return Err(invalid(
                what("margin"),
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
