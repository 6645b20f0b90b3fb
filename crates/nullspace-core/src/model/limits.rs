//! Joint limits given as data, on top of a model description: position, velocity and
//! acceleration limits per joint (URDF has no acceleration limit, so a controller that needs
//! one — the acceleration box of [`crate::redundancy::bounds::acceleration_box`] — takes it
//! from here).
//!
//! Two spellings of the same overrides:
//!
//! * a **spec** (the command line's `--limits`): comma-separated `JOINT.FIELD=VALUE` items,
//!   FIELD one of `pos` (`LO:HI`), `vel`, `acc` (also `position`, `velocity`,
//!   `acceleration`), JOINT a joint name or `*` for every movable joint (`*.pos` skips the
//!   continuous joints, which have no position limit):
//!   `panda_joint1.pos=-1:1,panda_joint4.vel=2,*.acc=10`;
//! * a **table** (a scenario's `[limits]`, or a TOML file given to `--limits`):
//!
//!   ```toml
//!   acceleration = 10                 # every joint, or per joint:
//!   velocity = { panda_joint4 = 2.0 }
//!   position = { panda_joint1 = [-1.0, 1.0] }
//!   ```
//!
//!   (in a table, a value for every joint is applied before the per-joint ones).
//!
//! Overrides apply in order, a later one replacing an earlier one for the same joint and
//! field. Every value is checked: an unknown joint or field, a fixed joint, a position limit
//! on a continuous joint, `lo > hi`, a velocity or acceleration limit that is not positive,
//! or a value that is not finite is an error naming the item. Numbers may be expressions of
//! constants (`pi/2`).

use super::description::{JointType, LimitsDescription, ModelDescription, Scalar};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Which limit an override sets.
///
/// # Examples
///
/// ```
/// use nullspace::model::limits::LimitField;
/// let f = LimitField::Position { lower: -1.0, upper: 1.0 };
/// assert_eq!(f.name(), "pos");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LimitField {
    /// Position limits `[lower, upper]`, rad or m.
    Position {
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// Velocity limit (absolute value), rad/s or m/s.
    Velocity(f64),
    /// Acceleration limit (absolute value), rad/s² or m/s².
    Acceleration(f64),
}

impl LimitField {
    /// The spec name: `pos`, `vel` or `acc`.
    ///
    /// ```
    /// assert_eq!(nullspace::model::limits::LimitField::Acceleration(1.0).name(), "acc");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            LimitField::Position { .. } => "pos",
            LimitField::Velocity(_) => "vel",
            LimitField::Acceleration(_) => "acc",
        }
    }
}

/// One override: a joint (or `*`) and the limit it sets.
///
/// # Examples
///
/// ```
/// use nullspace::model::limits::{LimitField, LimitOverride};
/// let o = LimitOverride { joint: "*".into(), field: LimitField::Acceleration(10.0) };
/// assert_eq!(o.to_string(), "*.acc=10");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LimitOverride {
    /// A joint name, or `*` for every movable joint.
    pub joint: String,
    /// The limit.
    pub field: LimitField,
}

impl std::fmt::Display for LimitOverride {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.field {
            LimitField::Position { lower, upper } => {
                write!(f, "{}.pos={lower}:{upper}", self.joint)
            }
            LimitField::Velocity(v) | LimitField::Acceleration(v) => {
                write!(f, "{}.{}={v}", self.joint, self.field.name())
            }
        }
    }
}

/// A value for every joint or per joint, in a [`LimitsTable`].
///
/// # Examples
///
/// ```
/// use nullspace::model::limits::PerJoint;
/// let all: PerJoint<f64> = toml::from_str::<std::collections::BTreeMap<String, PerJoint<f64>>>("a = 10").unwrap()["a"].clone();
/// assert_eq!(all, PerJoint::All(10.0));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint<T> {
    /// The same value for every joint.
    All(T),
    /// Values by joint name.
    Joints(BTreeMap<String, T>),
}

/// The table form of the overrides (a scenario's `[limits]`, a `--limits` TOML file; see
/// the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::model::limits::LimitsTable;
/// let t: LimitsTable = toml::from_str("acceleration = 10\nposition = { j1 = [-1, 1] }").unwrap();
/// let o = t.overrides().unwrap();
/// assert_eq!(o.items.len(), 2);
/// assert_eq!(o.items[0].to_string(), "j1.pos=-1:1");
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsTable {
    /// Position limits `[lower, upper]` per joint (or the same for every joint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<PerJoint<[f64; 2]>>,
    /// Velocity limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<PerJoint<f64>>,
    /// Acceleration limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<PerJoint<f64>>,
    /// Overrides applied after the table's entries (the command line's `--limits`); not
    /// read from or written to files.
    #[serde(skip)]
    pub extra: Vec<LimitOverride>,
}

fn per_joint<T: Copy>(
    value: &Option<PerJoint<T>>,
    make: impl Fn(T) -> LimitField,
    out: &mut Vec<LimitOverride>,
) {
    match value {
        None => {}
        Some(PerJoint::All(v)) => out.push(LimitOverride {
            joint: "*".into(),
            field: make(*v),
        }),
        Some(PerJoint::Joints(map)) => {
            let (all, named): (Vec<_>, Vec<_>) = map.iter().partition(|(k, _)| k.as_str() == "*");
            for (joint, v) in all.into_iter().chain(named) {
                out.push(LimitOverride {
                    joint: joint.clone(),
                    field: make(*v),
                });
            }
        }
    }
}

impl LimitsTable {
    /// The table as ordered overrides (position, velocity, acceleration; within each, the
    /// value for every joint first), then [`LimitsTable::extra`]; each value checked.
    ///
    /// # Errors
    ///
    /// A value that is not finite, `lo > hi`, a limit that is not positive.
    ///
    /// ```
    /// use nullspace::model::limits::LimitsTable;
    /// let t: LimitsTable = toml::from_str("velocity = { j1 = -2 }").unwrap();
    /// assert!(t.overrides().unwrap_err().to_string().contains("j1.vel"));
    /// ```
    pub fn overrides(&self) -> Result<LimitOverrides> {
        let mut items = Vec::new();
        per_joint(
            &self.position,
            |[lower, upper]| LimitField::Position { lower, upper },
            &mut items,
        );
        per_joint(&self.velocity, LimitField::Velocity, &mut items);
        per_joint(&self.acceleration, LimitField::Acceleration, &mut items);
        items.extend(self.extra.iter().cloned());
        for item in &items {
            check_value(item)?;
        }
        Ok(LimitOverrides { items })
    }
}

/// Ordered limit overrides (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::model::limits::LimitOverrides;
/// let mut d = nullspace::builtin::description("panda").unwrap().description;
/// LimitOverrides::parse_spec("panda_joint1.pos=-1:1,*.acc=10").unwrap().apply(&mut d).unwrap();
/// let model = d.build().unwrap();
/// assert_eq!((model.joints()[0].limits.lower, model.joints()[0].limits.upper), (-1.0, 1.0));
/// assert!(model.joints().iter().all(|j| j.limits.acceleration == 10.0));
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LimitOverrides {
    /// The overrides, applied in order.
    pub items: Vec<LimitOverride>,
}

/// A spec item that does not parse: [`Error::Parse`] located at `limits 'ITEM'`.
fn spec_error(item: &str, message: impl Into<String>) -> Error {
    Error::Parse {
        location: crate::error::Location::source(format!("limits '{item}'")),
        message: message.into(),
    }
}

fn number(item: &str, text: &str) -> Result<f64> {
    let s = text.trim();
    let v = match s.parse::<f64>() {
        Ok(v) => v,
        Err(_) => crate::expr::Expr::parse(s)
            .map_err(|e| spec_error(item, format!("'{s}' is not a number ({e})")))?
            .eval(&BTreeMap::new())
            .map_err(|e| spec_error(item, format!("'{s}' is not a number ({e})")))?,
    };
    Ok(v)
}

fn check_value(o: &LimitOverride) -> Result<()> {
    let bad = |m: String| Error::out_of_range(format!("limits '{o}'"), m);
    match o.field {
        LimitField::Position { lower, upper } => {
            if !lower.is_finite() || !upper.is_finite() {
                return Err(bad("position limits must be finite".into()));
            }
            if lower > upper {
                return Err(bad(format!("lower limit {lower} is above upper {upper}")));
            }
        }
        LimitField::Velocity(v) | LimitField::Acceleration(v) => {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(format!(
                    "the limit must be positive and finite, got {v}"
                )));
            }
        }
    }
    Ok(())
}

impl LimitOverrides {
    /// Parses a spec `JOINT.FIELD=VALUE,…` (module docs).
    ///
    /// # Errors
    ///
    /// [`Error::Parse`] naming the item: no `=` or `.`, an unknown field, a value that is not a
    /// number; [`Error::OutOfRange`]: a value that is not finite, `lo > hi`, a limit that is
    /// not positive.
    ///
    /// ```
    /// use nullspace::model::limits::LimitOverrides;
    /// let o = LimitOverrides::parse_spec("j1.pos=-pi/2:pi/2, j2.vel=2").unwrap();
    /// assert_eq!(o.items.len(), 2);
    /// assert!(LimitOverrides::parse_spec("j1.jerk=3").unwrap_err().to_string().contains("jerk"));
    /// assert!(LimitOverrides::parse_spec("j1.pos=1:-1").is_err());
    /// ```
    pub fn parse_spec(text: &str) -> Result<Self> {
        let mut items = Vec::new();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| spec_error(item, "expected JOINT.FIELD=VALUE"))?;
            let (joint, field) = key
                .trim()
                .rsplit_once('.')
                .ok_or_else(|| spec_error(item, "expected JOINT.FIELD=VALUE"))?;
            let field = match field.trim() {
                "pos" | "position" => {
                    let (lo, hi) = value
                        .split_once(':')
                        .ok_or_else(|| spec_error(item, "a position limit is LO:HI"))?;
                    LimitField::Position {
                        lower: number(item, lo)?,
                        upper: number(item, hi)?,
                    }
                }
                "vel" | "velocity" => LimitField::Velocity(number(item, value)?),
                "acc" | "acceleration" => LimitField::Acceleration(number(item, value)?),
                other => {
                    return Err(spec_error(
                        item,
                        format!("unknown field '{other}' (known: pos, vel, acc)"),
                    ));
                }
            };
            let o = LimitOverride {
                joint: joint.trim().to_string(),
                field,
            };
            check_value(&o)?;
            items.push(o);
        }
        if items.is_empty() {
            return Err(spec_error(text, "no limits given"));
        }
        Ok(LimitOverrides { items })
    }

    /// Writes the overrides into the joints of `d` (a planar chain's joints are
    /// `joint1`, `joint2`, …).
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] for a joint the description does not have;
    /// [`Error::Unsupported`] for a fixed joint, or a position limit on a continuous joint.
    ///
    /// ```
    /// use nullspace::model::limits::LimitOverrides;
    /// let mut d = nullspace::builtin::description("ur5").unwrap().description;
    /// let err = LimitOverrides::parse_spec("elbow.acc=3").unwrap().apply(&mut d).unwrap_err();
    /// assert!(err.to_string().contains("unknown joint 'elbow'"));
    /// ```
    pub fn apply(&self, d: &mut ModelDescription) -> Result<()> {
        let mut joints: Vec<(String, JointType, &mut Option<LimitsDescription>)> = Vec::new();
        for j in d.joints.iter_mut() {
            joints.push((j.name.clone(), j.kind, &mut j.limits));
        }
        if let Some(p) = d.planar.as_mut() {
            for (i, l) in p.links.iter_mut().enumerate() {
                let kind = match l.joint.as_str() {
                    "P" | "p" | "prismatic" => JointType::Prismatic,
                    _ => JointType::Revolute,
                };
                joints.push((format!("joint{}", i + 1), kind, &mut l.limits));
            }
        }
        for o in &self.items {
            let all = o.joint == "*";
            if !all && !joints.iter().any(|(name, _, _)| *name == o.joint) {
                return Err(Error::UnknownName {
                    kind: "joint",
                    name: o.joint.clone(),
                    known: joints
                        .iter()
                        .filter(|(_, k, _)| *k != JointType::Fixed)
                        .map(|(n, _, _)| n.clone())
                        .collect(),
                });
            }
            for (name, kind, limits) in joints.iter_mut() {
                if !all && *name != o.joint {
                    continue;
                }
                let position = matches!(o.field, LimitField::Position { .. });
                if all
                    && (*kind == JointType::Fixed || (position && *kind == JointType::Continuous))
                {
                    continue;
                }
                if *kind == JointType::Fixed || (position && *kind == JointType::Continuous) {
                    return Err(Error::unsupported(
                        format!("limits '{o}'"),
                        format!(
                            "joint '{name}' is {}: it has no {} limit",
                            if *kind == JointType::Fixed {
                                "fixed"
                            } else {
                                "continuous"
                            },
                            if position { "position" } else { "motion" }
                        ),
                    ));
                }
                let l = limits.get_or_insert_with(Default::default);
                match o.field {
                    LimitField::Position { lower, upper } => {
                        l.lower = Some(Scalar::Number(lower));
                        l.upper = Some(Scalar::Number(upper));
                    }
                    LimitField::Velocity(v) => l.velocity = Some(Scalar::Number(v)),
                    LimitField::Acceleration(a) => l.acceleration = Some(Scalar::Number(a)),
                }
            }
        }
        Ok(())
    }
}
