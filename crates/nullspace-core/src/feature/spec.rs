//! The registry of the features: [`FeatureKind`] (the resolved features, dispatched by one
//! exhaustive match) and [`FeatureSpec`] (their data form: frames by name, numbers or
//! expressions, one struct per kind with unknown fields refused). A new feature is its own
//! file, one variant of each enum here, and its closed form in the symbolic layer. The scenario loader reads it from a table whose `type`
//! names the variant ([`FeatureSpec::deserialize_kind`]); the symbolic layer reads it as written;
//! [`FeatureSpec::build`] resolves it against a model into a [`FeatureKind`].

use super::projected::{Projected, Selection};
use super::{
    Feature, Needs, Target, com, distance, formula, joint, linear, orientation, point, pose,
    projected, relative, relative_pose,
};
use crate::data::Data;
use crate::expr::Expr;
use crate::model::Model;
use crate::model::description::{Scalar, Vec3};
use crate::{Error, Result};
use nalgebra::DMatrixViewMut;
use nalgebra::{DMatrix, Vector3};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;

/// A point of a frame, optionally some of its world components (`type = "point"`).
///
/// ```
/// let p: nullspace::feature::PointSpec = toml::from_str(r#"frame = "ee"
/// components = "xy""#).unwrap();
/// assert_eq!(p.frame, "ee");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// The frame.
    pub frame: String,
    /// The point in the frame, m (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// World components, e.g. `"xz"` (default `"xyz"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<String>,
}

/// The position of a point of `frame` relative to a point of `relative_to`, world axes
/// (`type = "relative_position"`; [`super::relative`]).
///
/// ```
/// let r: nullspace::feature::RelativePositionSpec = toml::from_str(r#"frame = "a"
/// relative_to = "b""#).unwrap();
/// assert_eq!((r.frame.as_str(), r.relative_to.as_str()), ("a", "b"));
/// assert!(toml::from_str::<nullspace::feature::RelativePositionSpec>("frame = \"a\"\nrelative_to = \"b\"\nfoo = 1").is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelativePositionSpec {
    /// The frame whose point is measured.
    pub frame: String,
    /// The frame it is measured from.
    pub relative_to: String,
    /// The point of `frame`, m (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// The point of `relative_to`, m (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_point: Option<Vec3>,
    /// World components, e.g. `"xz"` (default `"xyz"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<String>,
}

impl RelativePositionSpec {
    /// The origins of `frame` and `relative_to`, all three components.
    ///
    /// ```
    /// let r = nullspace::feature::RelativePositionSpec::new("a", "b");
    /// assert!(r.point.is_none() && r.components.is_none());
    /// ```
    pub fn new(frame: &str, relative_to: &str) -> Self {
        RelativePositionSpec {
            frame: frame.into(),
            relative_to: relative_to.into(),
            point: None,
            relative_point: None,
            components: None,
        }
    }
}

/// A frame (`type = "orientation"` or `"pose"`).
///
/// ```
/// let f: nullspace::feature::FrameSpec = toml::from_str("frame = \"tool0\"").unwrap();
/// assert_eq!(f.frame, "tool0");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// The frame.
    pub frame: String,
}

/// Generalized coordinates, 0-based (`type = "coordinates"`).
///
/// ```
/// let j: nullspace::feature::CoordinatesSpec = toml::from_str("coordinates = [0, 2]").unwrap();
/// assert_eq!(j.coordinates, vec![0, 2]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinatesSpec {
    /// Indices into q (into v on a model with a multi-DoF joint, each such joint whole:
    /// [`crate::feature::joint`]).
    pub coordinates: Vec<usize>,
}

/// The centre of mass (`type = "center_of_mass"`).
///
/// ```
/// let c: nullspace::feature::CenterOfMassSpec = toml::from_str("components = \"z\"").unwrap();
/// assert_eq!(c.components.as_deref(), Some("z"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CenterOfMassSpec {
    /// World components (default `"xyz"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<String>,
}

/// A linear map `A q` (`type = "linear_map"`).
///
/// ```
/// let l: nullspace::feature::LinearSpec = toml::from_str("matrix = [[1.0, 1.0]]").unwrap();
/// assert_eq!(l.matrix.len(), 1);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpec {
    /// Rows of A (nq entries each).
    pub matrix: Vec<Vec<f64>>,
}

/// A formula `f(q)` (`type = "formula"`).
///
/// ```
/// let f: nullspace::feature::FormulaSpec = toml::from_str("expression = \"q1 + q2\"").unwrap();
/// assert_eq!(f.expression, "q1 + q2");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormulaSpec {
    /// The expression over q1 … qn (or the coordinate names) and the parameters.
    pub expression: String,
}

/// The data form of every feature (see the [module docs](crate::feature)).
///
/// ```
/// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
/// let s = FeatureSpec::RelativePosition(RelativePositionSpec::new("tool0", "base_link"));
/// assert_eq!(s.type_name(), "relative_position");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FeatureSpec {
    /// `type = "point"`.
    Point(PointSpec),
    /// `type = "relative_position"`.
    RelativePosition(RelativePositionSpec),
    /// `type = "orientation"`.
    Orientation(FrameSpec),
    /// `type = "pose"`.
    Pose(FrameSpec),
    /// `type = "coordinates"`.
    Coordinates(CoordinatesSpec),
    /// `type = "center_of_mass"`.
    CenterOfMass(CenterOfMassSpec),
    /// `type = "linear_map"`.
    Linear(LinearSpec),
    /// `type = "formula"`.
    Formula(FormulaSpec),
}

/// The fields of a [`FeatureSpec`] without its `type` ([`FeatureSpec::field_values`]).
///
/// ```
/// use nullspace::feature::{FeatureSpec, FormulaSpec};
/// let s = FeatureSpec::Formula(FormulaSpec { expression: "q1".into() });
/// assert_eq!(toml::Table::try_from(s.field_values()).unwrap()["expression"].as_str(), Some("q1"));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct SpecFields<'a>(pub &'a FeatureSpec);

impl Serialize for SpecFields<'_> {
    fn serialize<S: serde::Serializer>(&self, out: S) -> std::result::Result<S::Ok, S::Error> {
        match self.0 {
            FeatureSpec::Point(s) => s.serialize(out),
            FeatureSpec::RelativePosition(s) => s.serialize(out),
            FeatureSpec::Orientation(s) | FeatureSpec::Pose(s) => s.serialize(out),
            FeatureSpec::Coordinates(s) => s.serialize(out),
            FeatureSpec::CenterOfMass(s) => s.serialize(out),
            FeatureSpec::Linear(s) => s.serialize(out),
            FeatureSpec::Formula(s) => s.serialize(out),
        }
    }
}

impl FeatureSpec {
    /// Every `type` name, in the order of the variants.
    ///
    /// ```
    /// assert!(nullspace::feature::FeatureSpec::TYPES.contains(&"relative_position"));
    /// ```
    pub const TYPES: [&'static str; 8] = [
        "point",
        "relative_position",
        "orientation",
        "pose",
        "coordinates",
        "center_of_mass",
        "linear_map",
        "formula",
    ];

    /// The `type` of this variant.
    ///
    /// ```
    /// let s = nullspace::feature::FeatureSpec::Formula(nullspace::feature::FormulaSpec { expression: "q1".into() });
    /// assert_eq!(s.type_name(), "formula");
    /// ```
    pub fn type_name(&self) -> &'static str {
        match self {
            FeatureSpec::Point(_) => "point",
            FeatureSpec::RelativePosition(_) => "relative_position",
            FeatureSpec::Orientation(_) => "orientation",
            FeatureSpec::Pose(_) => "pose",
            FeatureSpec::Coordinates(_) => "coordinates",
            FeatureSpec::CenterOfMass(_) => "center_of_mass",
            FeatureSpec::Linear(_) => "linear_map",
            FeatureSpec::Formula(_) => "formula",
        }
    }

    /// The variant named `kind`, read from any serde deserializer holding its fields and
    /// nothing else (unknown fields are refused; the scenario reader passes a TOML table).
    /// `None` when `kind` is not a feature type.
    ///
    /// ```
    /// use nullspace::feature::FeatureSpec;
    /// let t: toml::Table = toml::from_str("frame = \"a\"\nrelative_to = \"b\"").unwrap();
    /// let read = |k: &str, t: &toml::Table| FeatureSpec::deserialize_kind(k, toml::Value::Table(t.clone()));
    /// assert!(matches!(read("relative_position", &t), Some(Ok(_))));
    /// assert!(read("nothing", &t).is_none());
    /// let err = read("point", &t).unwrap().unwrap_err();
    /// assert!(err.to_string().contains("relative_to"), "{err}");
    /// ```
    pub fn deserialize_kind<'de, D: Deserializer<'de>>(
        kind: &str,
        fields: D,
    ) -> Option<std::result::Result<Self, D::Error>> {
        Some(match kind {
            "point" => PointSpec::deserialize(fields).map(FeatureSpec::Point),
            "relative_position" => {
                RelativePositionSpec::deserialize(fields).map(FeatureSpec::RelativePosition)
            }
            "orientation" => FrameSpec::deserialize(fields).map(FeatureSpec::Orientation),
            "pose" => FrameSpec::deserialize(fields).map(FeatureSpec::Pose),
            "coordinates" => CoordinatesSpec::deserialize(fields).map(FeatureSpec::Coordinates),
            "center_of_mass" => {
                CenterOfMassSpec::deserialize(fields).map(FeatureSpec::CenterOfMass)
            }
            "linear_map" => LinearSpec::deserialize(fields).map(FeatureSpec::Linear),
            "formula" => FormulaSpec::deserialize(fields).map(FeatureSpec::Formula),
            _ => return None,
        })
    }

    /// Its number of rows (an invalid components text counts 0 rows; [`FeatureSpec::build`]
    /// refuses it).
    ///
    /// ```
    /// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
    /// let mut r = RelativePositionSpec::new("a", "b");
    /// assert_eq!(FeatureSpec::RelativePosition(r.clone()).dim(), 3);
    /// r.components = Some("xz".into());
    /// assert_eq!(FeatureSpec::RelativePosition(r).dim(), 2);
    /// ```
    pub fn dim(&self) -> usize {
        let comps = |c: &Option<String>| {
            crate::tasks::parse_components(c.as_deref().unwrap_or("xyz")).map_or(0, |v| v.len())
        };
        match self {
            FeatureSpec::Point(s) => comps(&s.components),
            FeatureSpec::RelativePosition(s) => comps(&s.components),
            FeatureSpec::Orientation(_) => 3,
            FeatureSpec::Pose(_) => 6,
            FeatureSpec::Coordinates(s) => s.coordinates.len(),
            FeatureSpec::CenterOfMass(s) => comps(&s.components),
            FeatureSpec::Linear(s) => s.matrix.len(),
            FeatureSpec::Formula(_) => 1,
        }
    }

    /// The fields of the spec struct of `type = kind` (`None` when `kind` is not a feature
    /// type), for messages and for the scenario reader.
    ///
    /// ```
    /// let f = nullspace::feature::FeatureSpec::fields("relative_position").unwrap();
    /// assert!(f.contains(&"relative_to"));
    /// ```
    pub fn fields(kind: &str) -> Option<&'static [&'static str]> {
        Some(match kind {
            "point" => struct_fields::<PointSpec>(),
            "relative_position" => struct_fields::<RelativePositionSpec>(),
            "orientation" | "pose" => struct_fields::<FrameSpec>(),
            "coordinates" => struct_fields::<CoordinatesSpec>(),
            "center_of_mass" => struct_fields::<CenterOfMassSpec>(),
            "linear_map" => struct_fields::<LinearSpec>(),
            "formula" => struct_fields::<FormulaSpec>(),
            _ => return None,
        })
    }

    /// The fields of this variant (without `type`), for a serde serializer (the scenario
    /// writer makes a TOML table of them).
    ///
    /// ```
    /// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
    /// let spec = FeatureSpec::RelativePosition(RelativePositionSpec::new("a", "b"));
    /// let t = toml::Table::try_from(spec.field_values()).unwrap();
    /// assert_eq!(t["relative_to"].as_str(), Some("b"));
    /// ```
    pub fn field_values(&self) -> SpecFields<'_> {
        SpecFields(self)
    }

    /// True when its error is `target − value`, so that it can be held at a reference as
    /// a constraint `h = f − r` with `A = J` (every feature but orientation and pose, whose
    /// error is a rotation log: hold frames together with a weld).
    ///
    /// ```
    /// use nullspace::feature::{FeatureSpec, FrameSpec, RelativePositionSpec};
    /// assert!(FeatureSpec::RelativePosition(RelativePositionSpec::new("a", "b")).is_vector());
    /// assert!(!FeatureSpec::Pose(FrameSpec { frame: "a".into() }).is_vector());
    /// ```
    pub fn is_vector(&self) -> bool {
        match self {
            FeatureSpec::Orientation(_) | FeatureSpec::Pose(_) => false,
            FeatureSpec::Point(_)
            | FeatureSpec::RelativePosition(_)
            | FeatureSpec::Coordinates(_)
            | FeatureSpec::CenterOfMass(_)
            | FeatureSpec::Linear(_)
            | FeatureSpec::Formula(_) => true,
        }
    }

    /// The frames and points (frame coordinates, evaluated with the model's parameters) it
    /// is attached to: what a drawing marks.
    ///
    /// ```
    /// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let s = FeatureSpec::RelativePosition(RelativePositionSpec::new("tool0", "base_link"));
    /// assert_eq!(s.attached_points(&model, model.parameters()).len(), 2);
    /// ```
    pub fn attached_points(
        &self,
        model: &Model,
        params: &BTreeMap<String, f64>,
    ) -> Vec<(crate::model::FrameId, Vector3<f64>)> {
        let at = |frame: &str, p: &Option<Vec3>| {
            let id = model.frame_id(frame).ok()?;
            Some((id, vector(p, params, "point").ok()?))
        };
        match self {
            FeatureSpec::Point(s) => at(&s.frame, &s.point).into_iter().collect(),
            FeatureSpec::RelativePosition(s) => [
                at(&s.frame, &s.point),
                at(&s.relative_to, &s.relative_point),
            ]
            .into_iter()
            .flatten()
            .collect(),
            FeatureSpec::Orientation(s) | FeatureSpec::Pose(s) => {
                at(&s.frame, &None).into_iter().collect()
            }
            FeatureSpec::Coordinates(_)
            | FeatureSpec::CenterOfMass(_)
            | FeatureSpec::Linear(_)
            | FeatureSpec::Formula(_) => Vec::new(),
        }
    }

    /// For each row, the world component (0 = x, 1 = y, 2 = z) of a point it is, when its
    /// rows are world coordinates of one point (point, centre of mass, the position rows
    /// of a pose): what a drawing can place as a target. `None` for the others.
    ///
    /// ```
    /// use nullspace::feature::{FeatureSpec, PointSpec};
    /// let s = FeatureSpec::Point(PointSpec { frame: "ee".into(), point: None, components: Some("xz".into()) });
    /// assert_eq!(s.world_rows(), Some(vec![0, 2]));
    /// ```
    pub fn world_rows(&self) -> Option<Vec<usize>> {
        let comps =
            |c: &Option<String>| crate::tasks::parse_components(c.as_deref().unwrap_or("xyz")).ok();
        match self {
            FeatureSpec::Point(s) => comps(&s.components),
            FeatureSpec::CenterOfMass(s) => comps(&s.components),
            FeatureSpec::Pose(_) => Some(vec![0, 1, 2]),
            FeatureSpec::RelativePosition(_)
            | FeatureSpec::Orientation(_)
            | FeatureSpec::Coordinates(_)
            | FeatureSpec::Linear(_)
            | FeatureSpec::Formula(_) => None,
        }
    }

    /// The world components of the rows of a relative position (the rows are differences of
    /// world coordinates, not a point's coordinates); `None` for the others.
    ///
    /// ```
    /// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
    /// assert_eq!(FeatureSpec::RelativePosition(RelativePositionSpec::new("a", "b")).relative_rows(), Some(vec![0, 1, 2]));
    /// ```
    pub fn relative_rows(&self) -> Option<Vec<usize>> {
        match self {
            FeatureSpec::RelativePosition(s) => {
                crate::tasks::parse_components(s.components.as_deref().unwrap_or("xyz")).ok()
            }
            FeatureSpec::Point(_)
            | FeatureSpec::Orientation(_)
            | FeatureSpec::Pose(_)
            | FeatureSpec::Coordinates(_)
            | FeatureSpec::CenterOfMass(_)
            | FeatureSpec::Linear(_)
            | FeatureSpec::Formula(_) => None,
        }
    }

    /// The spec with its expressions replaced by their values under `params` (what a
    /// numeric stack holds; the symbolic layer reads the spec as written).
    ///
    /// # Errors
    ///
    /// The field and the expression that does not evaluate, as text.
    ///
    /// ```
    /// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
    /// use nullspace::model::description::Scalar;
    /// let mut r = RelativePositionSpec::new("a", "b");
    /// r.point = Some([Scalar::from("d"), Scalar::Number(0.0), Scalar::Number(0.0)]);
    /// let params = [("d".to_string(), 0.5)].into_iter().collect();
    /// let FeatureSpec::RelativePosition(v) = FeatureSpec::RelativePosition(r).with_values(&params).unwrap() else { panic!() };
    /// assert_eq!(v.point.unwrap()[0], Scalar::Number(0.5));
    /// ```
    pub fn with_values(&self, params: &BTreeMap<String, f64>) -> std::result::Result<Self, String> {
        let numbers = |v: &Option<Vec3>, what: &str| -> std::result::Result<Option<Vec3>, String> {
            match v {
                None => Ok(None),
                Some(_) => {
                    let x = vector(v, params, what)?;
                    Ok(Some([x.x, x.y, x.z].map(Scalar::Number)))
                }
            }
        };
        let mut out = self.clone();
        match &mut out {
            FeatureSpec::Point(s) => s.point = numbers(&s.point, "point")?,
            FeatureSpec::RelativePosition(s) => {
                s.point = numbers(&s.point, "point")?;
                s.relative_point = numbers(&s.relative_point, "relative_point")?;
            }
            FeatureSpec::Orientation(_)
            | FeatureSpec::Pose(_)
            | FeatureSpec::Coordinates(_)
            | FeatureSpec::CenterOfMass(_)
            | FeatureSpec::Linear(_)
            | FeatureSpec::Formula(_) => {}
        }
        Ok(out)
    }

    /// Resolves the spec against `model`: frames by name, expressions with `params`;
    /// `name` names it in messages (`"task 'hands'"`, `"constraint 'loop'"`).
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] for an unknown frame, [`Error::InvalidArgument`] for bad
    /// components, coordinates, sizes or expressions.
    ///
    /// ```
    /// use nullspace::feature::{Feature, FeatureSpec, RelativePositionSpec};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let mut s = RelativePositionSpec::new("tool0", "base_link");
    /// s.components = Some("z".into());
    /// let f = FeatureSpec::RelativePosition(s).build(&model, model.parameters(), "task 'up'").unwrap();
    /// assert_eq!(f.dim(), 1);
    /// assert!(FeatureSpec::RelativePosition(RelativePositionSpec::new("nope", "base_link")).build(&model, model.parameters(), "t").is_err());
    /// ```
    pub fn build(
        &self,
        model: &Model,
        params: &BTreeMap<String, f64>,
        name: &str,
    ) -> Result<FeatureKind> {
        let invalid = |field: &str, message: String| Error::InvalidArgument {
            what: format!("{name} {field}"),
            message,
        };
        let project = |inner: FeatureKind, c: &Option<String>| -> Result<FeatureKind> {
            let rows = crate::tasks::parse_components(c.as_deref().unwrap_or("xyz"))
                .map_err(|e| invalid("components", e.to_string()))?;
            Ok(if rows == [0, 1, 2] {
                inner
            } else {
                FeatureKind::Projected(Projected::new(model, inner, Selection::Rows(rows)))
            })
        };
        let at = |frame: &str, p: &Option<Vec3>, field: &str| -> Result<point::Point> {
            let v = vector(p, params, field).map_err(|m| invalid(field, m))?;
            Ok(point::Point::new(model, model.frame_id(frame)?, v))
        };
        Ok(match self {
            FeatureSpec::Point(s) => project(
                FeatureKind::Point(at(&s.frame, &s.point, "point")?),
                &s.components,
            )?,
            FeatureSpec::RelativePosition(s) => {
                let rel = relative::RelativePosition {
                    a: at(&s.frame, &s.point, "point")?,
                    b: at(&s.relative_to, &s.relative_point, "relative_point")?,
                };
                project(FeatureKind::RelativePosition(rel), &s.components)?
            }
            FeatureSpec::Orientation(s) => FeatureKind::Orientation(orientation::Orientation::new(
                model,
                model.frame_id(&s.frame)?,
            )),
            FeatureSpec::Pose(s) => {
                FeatureKind::Pose(pose::Pose::new(model, model.frame_id(&s.frame)?))
            }
            FeatureSpec::Coordinates(s) => {
                // indices into q, which is v; into v on a model with a multi-DoF joint
                let (n, of) = match model.is_euclidean() {
                    true => (model.nq(), "nq"),
                    false => (model.nv(), "nv"),
                };
                if s.coordinates.is_empty() || s.coordinates.iter().any(|&c| c >= n) {
                    return Err(invalid(
                        "coordinates",
                        format!("give indices below {of} = {n}"),
                    ));
                }
                let j = joint::Joint {
                    coordinates: s.coordinates.clone(),
                };
                j.check(model, &format!("{name} coordinates"))?;
                FeatureKind::Joint(j)
            }
            FeatureSpec::CenterOfMass(s) => {
                if model.total_mass() <= 0.0 {
                    return Err(invalid(
                        "",
                        "the robot has no mass, so no centre of mass".into(),
                    ));
                }
                project(
                    FeatureKind::CenterOfMass(com::CenterOfMass::new(model)),
                    &s.components,
                )?
            }
            FeatureSpec::Linear(s) => {
                if s.matrix.is_empty() || s.matrix.iter().any(|r| r.len() != model.nq()) {
                    return Err(invalid(
                        "matrix",
                        format!("give rows of nq = {} numbers", model.nq()),
                    ));
                }
                let m = DMatrix::from_fn(s.matrix.len(), model.nq(), |r, c| s.matrix[r][c]);
                for c in (0..model.nq()).filter(|&c| m.column(c).iter().any(|x| *x != 0.0)) {
                    super::columns::require_column(model, name, c)?;
                }
                FeatureKind::Linear(linear::Linear { matrix: m })
            }
            FeatureSpec::Formula(s) => FeatureKind::Formula(Box::new(
                super::formula::Formula::new(model, name, &s.expression, params)?,
            )),
        })
    }
}

/// The fields a struct deserializes (serde passes them to `deserialize_struct`).
#[doc(hidden)]
pub fn struct_fields<T: for<'de> Deserialize<'de>>() -> &'static [&'static str] {
    struct Probe<'a>(&'a std::cell::Cell<&'static [&'static str]>);
    impl<'de> Deserializer<'de> for Probe<'_> {
        type Error = serde::de::value::Error;
        fn deserialize_any<V: serde::de::Visitor<'de>>(
            self,
            _: V,
        ) -> std::result::Result<V::Value, Self::Error> {
            Err(serde::de::value::Error::custom("probe"))
        }
        fn deserialize_struct<V: serde::de::Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> std::result::Result<V::Value, Self::Error> {
            self.0.set(fields);
            Err(serde::de::value::Error::custom("probe"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
            ignored_any
        }
    }
    let cell = std::cell::Cell::new(&[][..]);
    let _ = T::deserialize(Probe(&cell));
    cell.get()
}

/// The value of a number or expression of the parameters.
pub(crate) fn scalar(
    s: &Scalar,
    params: &BTreeMap<String, f64>,
    what: &str,
) -> std::result::Result<f64, String> {
    let x = match s {
        Scalar::Number(x) => *x,
        Scalar::Expr(text) => Expr::parse(text)
            .map_err(|e| format!("{what}: \"{text}\": {}", e.message))?
            .eval(params)
            .map_err(|e| format!("{what}: \"{text}\": {e}"))?,
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{what} is not finite ({x})"))
    }
}

/// Three scalars (default zero).
pub(crate) fn vector(
    v: &Option<Vec3>,
    params: &BTreeMap<String, f64>,
    what: &str,
) -> std::result::Result<Vector3<f64>, String> {
    let mut out = Vector3::zeros();
    if let Some(v) = v {
        for (i, s) in v.iter().enumerate() {
            out[i] = scalar(s, params, &format!("{what}[{i}]"))?;
        }
    }
    Ok(out)
}

/// Every feature, dispatched by one exhaustive `match` (see the [module docs](crate::feature)).
///
/// ```
/// use nullspace::feature::{Feature, FeatureKind, joint::Joint};
/// let f = FeatureKind::Joint(Joint { coordinates: vec![0, 1] });
/// assert_eq!(f.dim(), 2);
/// ```
#[derive(Debug, Clone)]
pub enum FeatureKind {
    /// A point of a frame.
    Point(point::Point),
    /// A frame's orientation.
    Orientation(orientation::Orientation),
    /// A frame's pose.
    Pose(pose::Pose),
    /// The relative position of two frames' points.
    RelativePosition(relative::RelativePosition),
    /// The distance between a point and a world point or another point.
    Distance(distance::Distance),
    /// The relative pose of two frames against an offset (a weld's error).
    RelativePose(Box<relative_pose::RelativePose>),
    /// Generalized coordinates.
    Joint(joint::Joint),
    /// The centre of mass.
    CenterOfMass(com::CenterOfMass),
    /// A linear map of q.
    Linear(linear::Linear),
    /// A user formula.
    Formula(Box<formula::Formula>),
    /// Rows or directions of another feature.
    Projected(projected::Projected),
}

/// Calls `$body` with `$f` bound to the variant's feature: the one exhaustive match.
macro_rules! dispatch {
    ($self:expr, $f:ident => $body:expr) => {
        match $self {
            FeatureKind::Point($f) => $body,
            FeatureKind::Orientation($f) => $body,
            FeatureKind::Pose($f) => $body,
            FeatureKind::RelativePosition($f) => $body,
            FeatureKind::RelativePose($f) => $body,
            FeatureKind::Distance($f) => $body,
            FeatureKind::Joint($f) => $body,
            FeatureKind::CenterOfMass($f) => $body,
            FeatureKind::Linear($f) => $body,
            FeatureKind::Formula($f) => $body,
            FeatureKind::Projected($f) => $body,
        }
    };
}

impl Feature for FeatureKind {
    fn dim(&self) -> usize {
        dispatch!(self, f => f.dim())
    }
    fn needs(&self) -> Needs {
        dispatch!(self, f => f.needs())
    }
    fn value(&mut self, model: &Model, data: &Data, q: &[f64], out: &mut [f64]) -> Result<()> {
        dispatch!(self, f => f.value(model, data, q, out))
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        dispatch!(self, f => f.jacobian(model, data, q, out))
    }
    fn drift(
        &mut self,
        model: &Model,
        data: &Data,
        q: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        dispatch!(self, f => f.drift(model, data, q, v, out))
    }
    fn jacobian_rate(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: &[f64],
        out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        dispatch!(self, f => f.jacobian_rate(model, data, q, v, out))
    }
    fn target_len(&self) -> usize {
        dispatch!(self, f => f.target_len())
    }
    fn error(
        &self,
        model: &Model,
        data: &Data,
        q: &[f64],
        value: &[f64],
        target: &Target,
        out: &mut [f64],
    ) -> Result<()> {
        dispatch!(self, f => f.error(model, data, q, value, target, out))
    }
}

impl FeatureKind {
    /// Resolves a target as written (see [`Feature::target_len`]) into `out`, reusing its
    /// storage: roll-pitch-yaw become a rotation for orientations and poses.
    ///
    /// ```
    /// use nullspace::feature::{FeatureKind, Target, joint::Joint};
    /// let mut t = Target::default();
    /// FeatureKind::Joint(Joint { coordinates: vec![0] }).resolve_target(&[0.5], &mut t);
    /// assert_eq!(t.vector, vec![0.5]);
    /// ```
    pub fn resolve_target(&self, raw: &[f64], out: &mut Target) {
        let rpy = |o: usize| {
            crate::spatial::rotation_from_rpy(
                raw.get(o).copied().unwrap_or(0.0),
                raw.get(o + 1).copied().unwrap_or(0.0),
                raw.get(o + 2).copied().unwrap_or(0.0),
            )
        };
        out.vector.clear();
        match self {
            FeatureKind::Orientation(_) => out.rotation = Some(rpy(0)),
            FeatureKind::Pose(_) => {
                out.vector.extend_from_slice(raw.get(..3).unwrap_or(raw));
                out.rotation = Some(rpy(3));
            }
            FeatureKind::Point(_)
            | FeatureKind::RelativePosition(_)
            | FeatureKind::RelativePose(_)
            | FeatureKind::Distance(_)
            | FeatureKind::Joint(_)
            | FeatureKind::CenterOfMass(_)
            | FeatureKind::Linear(_)
            | FeatureKind::Formula(_)
            | FeatureKind::Projected(_) => {
                out.vector.extend_from_slice(raw);
                out.rotation = None;
            }
        }
    }
}
