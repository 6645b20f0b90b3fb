//! The `[[tasks]]` and `[[constraints]]` of a scenario file, typed: one struct per kind
//! (see `docs/scenario-format.md`), unknown and misplaced keys refused by name.
//!
//! A table's `type` names its kind: [`TaskKindFile`] for a task, [`ConstraintKindFile`] for
//! a constraint; every `type` of [`FeatureSpec::TYPES`] that is not a kind of the file format
//! is a feature of [`crate::feature`] (a task with `target` or `bounds`, a constraint held
//! at `reference`). Serde's `deny_unknown_fields` does not work through an internally tagged
//! enum (serde-rs/serde#2123, #2294), so a table is read whole ([`TaskEntry`]'s and
//! [`ConstraintEntry`]'s `Deserialize`) and its keys are checked against its `type`: a key
//! the kind does not take is refused naming the table, the task or constraint and the key,
//! saying which keys the kind takes (and, for a key of another kind, "does not apply to
//! type = …"; [`super::scenario::parse`] gives the key's line); then `type` and the keys
//! common to every kind
//! (`name`; `target`, `velocity`, `gain` of a task) are removed and the rest is
//! deserialized into the kind's struct (`deny_unknown_fields`). The build then matches the
//! kinds exhaustively: a new kind is a compile error until it is handled.
//!
//! # Examples
//!
//! ```
//! use nullspace::io::scenario_schema::{TaskEntry, TaskKindFile};
//! let text = "name = \"p\"\ntype = \"position\"\nframe = \"ee\"\ncomponents = \"xy\"\ngain = 2.0";
//! let t: TaskEntry = toml::from_str(text).unwrap();
//! assert!(matches!(&t.kind, TaskKindFile::Position(p) if p.components.as_deref() == Some("xy")));
//! let err = toml::from_str::<TaskEntry>(&format!("{text}\nmargin = 0.1")).unwrap_err();
//! assert!(err.message().contains("task 'p' margin: does not apply to type = \"position\""), "{err}");
//! ```

use crate::feature::{FeatureSpec, struct_fields};
use crate::model::description::{Scalar, Vec3};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `bounds = { lower = [...], upper = [...] }` of an inequality task (one entry per row;
/// `inf` / `-inf` for an open side; a missing side is open).
///
/// ```
/// let b: nullspace::io::scenario::BoundsFile = toml::from_str("lower = [0.1, -inf]").unwrap();
/// assert!(b.upper.is_none() && b.lower.unwrap().len() == 2);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsFile {
    /// Lower bounds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<Vec<Scalar>>,
    /// Upper bounds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<Vec<Scalar>>,
}

/// `type = "position"`: a point's position (with `bounds`, an inequality task).
///
/// ```
/// let p: nullspace::io::scenario_schema::PositionTaskFile = toml::from_str("frame = \"ee\"\npoint = [0, 0, 0.1]").unwrap();
/// assert!(p.components.is_none() && p.bounds.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PositionTaskFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame, m; default its origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// Components, `"xy"`, `"z"`, …; default `"xyz"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<String>,
    /// The components within these bounds (world, m): an inequality task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds: Option<BoundsFile>,
}

/// `type = "orientation"` or `"pose"`: a frame's orientation or pose.
///
/// ```
/// let f: nullspace::io::scenario_schema::FrameTaskFile = toml::from_str("frame = \"ee\"").unwrap();
/// assert_eq!(f.frame.as_deref(), Some("ee"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FrameTaskFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
}

/// `type = "joint"`: generalized coordinates (a posture).
///
/// ```
/// let j: nullspace::io::scenario_schema::JointTaskFile = toml::from_str("coordinates = [\"q1\"]").unwrap();
/// assert_eq!(j.coordinates.unwrap(), ["q1"]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointTaskFile {
    /// Names or 1-based `q1`, `q2`…; default all (a multi-DoF joint by its name, whole).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<Vec<String>>,
}

/// `type = "com"`: the centre of mass.
///
/// ```
/// let c: nullspace::io::scenario_schema::ComTaskFile = toml::from_str("components = \"xy\"").unwrap();
/// assert_eq!(c.components.as_deref(), Some("xy"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ComTaskFile {
    /// Components; default `"xyz"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<String>,
}

/// `type = "linear"`: A q for a constant matrix A.
///
/// ```
/// let l: nullspace::io::scenario_schema::LinearTaskFile = toml::from_str("matrix = [[1.0, -1.0]]").unwrap();
/// assert_eq!(l.matrix.unwrap().len(), 1);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LinearTaskFile {
    /// The rows of A, nq entries each (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<Vec<Vec<f64>>>,
}

/// `type = "plane"` (inequality): a point on the side of a plane, `n̂ · p ≥ offset`.
///
/// ```
/// let p: nullspace::io::scenario_schema::PlaneTaskFile = toml::from_str("frame = \"ee\"\nnormal = [0, 0, 1]").unwrap();
/// assert!(p.offset.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlaneTaskFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame, m; default its origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// The normal (world) of the allowed side (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<Vec3>,
    /// m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<Scalar>,
}

/// `type = "distance"` (inequality): a point's distance to a world point within
/// `[min, max]`.
///
/// ```
/// let d: nullspace::io::scenario_schema::DistanceTaskFile = toml::from_str("frame = \"ee\"\ncenter = [0, 0, 1]\nmin = 0.2").unwrap();
/// assert!(d.max.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DistanceTaskFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame, m; default its origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// The world point, m (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<Vec3>,
    /// At least this far, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<Scalar>,
    /// At most this far, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<Scalar>,
}

/// `type = "joint_limits"` (inequality): every coordinate inside its position limits.
///
/// ```
/// let j: nullspace::io::scenario_schema::JointLimitsTaskFile = toml::from_str("margin = 0.1").unwrap();
/// assert!(j.margin.is_some());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointLimitsTaskFile {
    /// The margin to every limit, rad or m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<Scalar>,
}

/// `type = "com_polygon"` (inequality): the centre of mass inside a support polygon.
///
/// ```
/// let c: nullspace::io::scenario_schema::ComPolygonTaskFile = toml::from_str("vertices = [[0, 0], [1, 0], [0, 1]]").unwrap();
/// assert_eq!(c.vertices.unwrap().len(), 3);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ComPolygonTaskFile {
    /// The vertices `[x, y]` (world, m), in order; ≥ 3, convex (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<[f64; 2]>>,
}

/// A feature of [`crate::feature`] as a task: with `target` an equality task, with
/// `bounds` an inequality task.
///
/// ```
/// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
/// let f = nullspace::io::scenario_schema::FeatureTaskFile {
///     spec: FeatureSpec::RelativePosition(RelativePositionSpec::new("a", "b")),
///     bounds: None,
/// };
/// assert_eq!(f.spec.type_name(), "relative_position");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureTaskFile {
    /// The feature.
    pub spec: FeatureSpec,
    /// Its value within these bounds (one entry per row): an inequality task.
    pub bounds: Option<BoundsFile>,
}

/// A task's kind, by its `type`.
///
/// ```
/// use nullspace::io::scenario_schema::{FrameTaskFile, TaskKindFile};
/// let k = TaskKindFile::Pose(FrameTaskFile { frame: Some("ee".into()) });
/// assert_eq!(k.type_name(), "pose");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum TaskKindFile {
    /// `position`.
    Position(PositionTaskFile),
    /// `orientation`.
    Orientation(FrameTaskFile),
    /// `pose`.
    Pose(FrameTaskFile),
    /// `joint`.
    Joint(JointTaskFile),
    /// `com`.
    Com(ComTaskFile),
    /// `linear`.
    Linear(LinearTaskFile),
    /// `plane` (inequality).
    Plane(PlaneTaskFile),
    /// `distance` (inequality).
    Distance(DistanceTaskFile),
    /// `joint_limits` (inequality).
    JointLimits(JointLimitsTaskFile),
    /// `com_polygon` (inequality).
    ComPolygon(ComPolygonTaskFile),
    /// Any other type of [`FeatureSpec::TYPES`].
    Feature(FeatureTaskFile),
}

impl TaskKindFile {
    /// The `type` of the file.
    ///
    /// ```
    /// use nullspace::io::scenario_schema::TaskKindFile;
    /// assert_eq!(TaskKindFile::JointLimits(Default::default()).type_name(), "joint_limits");
    /// ```
    pub fn type_name(&self) -> &'static str {
        match self {
            TaskKindFile::Position(_) => "position",
            TaskKindFile::Orientation(_) => "orientation",
            TaskKindFile::Pose(_) => "pose",
            TaskKindFile::Joint(_) => "joint",
            TaskKindFile::Com(_) => "com",
            TaskKindFile::Linear(_) => "linear",
            TaskKindFile::Plane(_) => "plane",
            TaskKindFile::Distance(_) => "distance",
            TaskKindFile::JointLimits(_) => "joint_limits",
            TaskKindFile::ComPolygon(_) => "com_polygon",
            TaskKindFile::Feature(f) => f.spec.type_name(),
        }
    }

    /// True for an inequality task: `plane`, `distance`, `joint_limits`, `com_polygon`, or
    /// `position` or a feature with `bounds` (valid with `[solver] method = "hqp"` only).
    ///
    /// ```
    /// use nullspace::io::scenario_schema::TaskKindFile;
    /// assert!(TaskKindFile::Plane(Default::default()).is_inequality());
    /// assert!(!TaskKindFile::Position(Default::default()).is_inequality());
    /// ```
    pub fn is_inequality(&self) -> bool {
        match self {
            TaskKindFile::Plane(_)
            | TaskKindFile::Distance(_)
            | TaskKindFile::JointLimits(_)
            | TaskKindFile::ComPolygon(_) => true,
            TaskKindFile::Position(p) => p.bounds.is_some(),
            TaskKindFile::Feature(f) => f.bounds.is_some(),
            TaskKindFile::Orientation(_)
            | TaskKindFile::Pose(_)
            | TaskKindFile::Joint(_)
            | TaskKindFile::Com(_)
            | TaskKindFile::Linear(_) => false,
        }
    }

    /// The position `point` of a position task as written (the symbolic layer keeps its
    /// parameters' names).
    ///
    /// ```
    /// use nullspace::io::scenario_schema::TaskKindFile;
    /// assert!(TaskKindFile::Com(Default::default()).point().is_none());
    /// ```
    pub fn point(&self) -> Option<&Vec3> {
        match self {
            TaskKindFile::Position(p) => p.point.as_ref(),
            TaskKindFile::Plane(p) => p.point.as_ref(),
            TaskKindFile::Distance(d) => d.point.as_ref(),
            _ => None,
        }
    }
}

/// One `[[tasks]]` table: its name, kind and command (`target`, `velocity`, `gain`).
///
/// ```
/// use nullspace::{builtin, io::scenario};
/// let ex1 = scenario::parse(builtin::scenario_text("ex1").unwrap(), "ex1").unwrap();
/// let p = &ex1.tasks[0];
/// assert_eq!((p.name.as_str(), p.kind.type_name()), ("p", "position"));
/// assert_eq!(p.velocity.as_ref().unwrap()[0], "vx".into());
/// assert!(p.target.is_none() && p.gain.is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TaskEntry {
    /// Unique name.
    pub name: String,
    /// The kind and its fields.
    pub kind: TaskKindFile,
    /// Desired value (see [`crate::tasks`]); expressions may use `t`. Not for inequality
    /// tasks.
    pub target: Option<Vec<Scalar>>,
    /// Desired task velocity ẋ_d (dimension m); expressions may use `t`. Default 0. Not
    /// for inequality tasks.
    pub velocity: Option<Vec<Scalar>>,
    /// Feedback gain K on the task error (CLIK: ẋ = ẋ_d + K e), 1/s, default 0; for an
    /// inequality task the K of its rows `K (f_min − f) ≤ J q̇ ≤ K (f_max − f)` (required).
    pub gain: Option<Scalar>,
}

/// `type = "point_coordinate"`: one world coordinate of a point held at `value`.
///
/// ```
/// let c: nullspace::io::scenario_schema::PointCoordinateFile = toml::from_str("frame = \"ee\"\ncomponent = \"x\"\nvalue = \"k\"").unwrap();
/// assert_eq!(c.value, Some("k".into()));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PointCoordinateFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame, m (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// `x`, `y` or `z` (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub component: Option<String>,
    /// The value, m (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<Scalar>,
}

/// `type = "point_on_line"`: a point on a world line.
///
/// ```
/// let c: nullspace::io::scenario_schema::PointOnLineFile = toml::from_str("frame = \"ee\"\ndirection = [1, 0, 0]").unwrap();
/// assert!(c.through.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PointOnLineFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame, m (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// A point of the line, world (default the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub through: Option<Vec3>,
    /// The line's direction, world (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<Vec3>,
}

/// `type = "point_on_plane"`: a point on a world plane.
///
/// ```
/// let c: nullspace::io::scenario_schema::PointOnPlaneFile = toml::from_str("frame = \"ee\"\nnormal = [0, 0, 1]").unwrap();
/// assert!(c.normal.is_some());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PointOnPlaneFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame, m (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// A point of the plane, world (default the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub through: Option<Vec3>,
    /// The plane's normal, world (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<Vec3>,
}

/// `type = "point_at"`: a point held at a world position.
///
/// ```
/// let c: nullspace::io::scenario_schema::PointAtFile = toml::from_str("frame = \"foot\"\nposition = [0, 0, 0]").unwrap();
/// assert!(c.point.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PointAtFile {
    /// The frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// A point in the frame, m (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec3>,
    /// The held position, world (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<Vec3>,
}

/// `type = "point_to_point"`: two points of two frames together (some components).
///
/// ```
/// let c: nullspace::io::scenario_schema::PointToPointFile = toml::from_str("frame_a = \"a\"\nframe_b = \"b\"\ncomponents = \"xy\"").unwrap();
/// assert_eq!(c.components.as_deref(), Some("xy"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PointToPointFile {
    /// First frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_a: Option<String>,
    /// Point on the first frame (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_a: Option<Vec3>,
    /// Second frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_b: Option<String>,
    /// Point on the second frame (default its origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_b: Option<Vec3>,
    /// Components, e.g. `"xy"` (default `"xyz"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub components: Option<String>,
}

/// `type = "weld"`: frame_b held at a placement in frame_a.
///
/// ```
/// let c: nullspace::io::scenario_schema::WeldFile = toml::from_str("frame_a = \"a\"\nframe_b = \"b\"\nxyz = [0, 0, 0.1]").unwrap();
/// assert!(c.rpy.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WeldFile {
    /// First frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_a: Option<String>,
    /// Second frame (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_b: Option<String>,
    /// Position of frame_b in frame_a, m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xyz: Option<Vec3>,
    /// Orientation of frame_b in frame_a, roll-pitch-yaw, rad (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<Vec3>,
}

/// `type = "joint_value"`: one coordinate held at a value.
///
/// ```
/// let c: nullspace::io::scenario_schema::JointValueFile = toml::from_str("coordinate = \"q1\"\nvalue = 0.5").unwrap();
/// assert_eq!(c.coordinate.as_deref(), Some("q1"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointValueFile {
    /// A name or q1, q2, … (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinate: Option<String>,
    /// The value (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<Scalar>,
}

/// `type = "linear"` (constraint): a · q = value.
///
/// ```
/// let c: nullspace::io::scenario_schema::LinearConstraintFile = toml::from_str("coefficients = [1, -1]\nvalue = 0").unwrap();
/// assert_eq!(c.coefficients.unwrap().len(), 2);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LinearConstraintFile {
    /// a, one per coordinate (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<Vec<Scalar>>,
    /// The value (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<Scalar>,
}

/// `type = "formula"` (constraint): f(q) = 0.
///
/// ```
/// let c: nullspace::io::scenario_schema::FormulaFile = toml::from_str("expression = \"q1 - q2\"").unwrap();
/// assert_eq!(c.expression.as_deref(), Some("q1 - q2"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FormulaFile {
    /// f over q1, q2, … (or the coordinate names) and the parameters (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expression: Option<String>,
}

/// A feature of [`crate::feature`] held at `reference` (default zero).
///
/// ```
/// use nullspace::feature::{FeatureSpec, FormulaSpec};
/// let f = nullspace::io::scenario_schema::FeatureConstraintFile {
///     spec: FeatureSpec::Formula(FormulaSpec { expression: "q1".into() }),
///     reference: None,
/// };
/// assert!(f.reference.is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureConstraintFile {
    /// The feature.
    pub spec: FeatureSpec,
    /// The value it is held at (default zero).
    pub reference: Option<Vec<Scalar>>,
}

/// A constraint's kind, by its `type`.
///
/// ```
/// use nullspace::io::scenario_schema::ConstraintKindFile;
/// assert_eq!(ConstraintKindFile::Weld(Default::default()).type_name(), "weld");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum ConstraintKindFile {
    /// `point_coordinate`.
    PointCoordinate(PointCoordinateFile),
    /// `point_on_line`.
    PointOnLine(PointOnLineFile),
    /// `point_on_plane`.
    PointOnPlane(PointOnPlaneFile),
    /// `point_at`.
    PointAt(PointAtFile),
    /// `point_to_point`.
    PointToPoint(PointToPointFile),
    /// `weld`.
    Weld(WeldFile),
    /// `joint_value`.
    JointValue(JointValueFile),
    /// `linear`.
    Linear(LinearConstraintFile),
    /// `formula`.
    Formula(FormulaFile),
    /// Any other type of [`FeatureSpec::TYPES`].
    Feature(FeatureConstraintFile),
}

impl ConstraintKindFile {
    /// The `type` of the file.
    ///
    /// ```
    /// use nullspace::io::scenario_schema::ConstraintKindFile;
    /// assert_eq!(ConstraintKindFile::PointAt(Default::default()).type_name(), "point_at");
    /// ```
    pub fn type_name(&self) -> &'static str {
        match self {
            ConstraintKindFile::PointCoordinate(_) => "point_coordinate",
            ConstraintKindFile::PointOnLine(_) => "point_on_line",
            ConstraintKindFile::PointOnPlane(_) => "point_on_plane",
            ConstraintKindFile::PointAt(_) => "point_at",
            ConstraintKindFile::PointToPoint(_) => "point_to_point",
            ConstraintKindFile::Weld(_) => "weld",
            ConstraintKindFile::JointValue(_) => "joint_value",
            ConstraintKindFile::Linear(_) => "linear",
            ConstraintKindFile::Formula(_) => "formula",
            ConstraintKindFile::Feature(f) => f.spec.type_name(),
        }
    }

    /// The `value` as written (point_coordinate, joint_value, linear).
    ///
    /// ```
    /// use nullspace::io::scenario_schema::{ConstraintKindFile, JointValueFile};
    /// let c = ConstraintKindFile::JointValue(JointValueFile { coordinate: None, value: Some(0.5.into()) });
    /// assert_eq!(c.value(), Some(&0.5.into()));
    /// ```
    pub fn value(&self) -> Option<&Scalar> {
        match self {
            ConstraintKindFile::PointCoordinate(c) => c.value.as_ref(),
            ConstraintKindFile::JointValue(c) => c.value.as_ref(),
            ConstraintKindFile::Linear(c) => c.value.as_ref(),
            _ => None,
        }
    }

    /// The `point` on the frame as written (the point kinds).
    ///
    /// ```
    /// use nullspace::io::scenario_schema::ConstraintKindFile;
    /// assert!(ConstraintKindFile::PointAt(Default::default()).point().is_none());
    /// ```
    pub fn point(&self) -> Option<&Vec3> {
        match self {
            ConstraintKindFile::PointCoordinate(c) => c.point.as_ref(),
            ConstraintKindFile::PointOnLine(c) => c.point.as_ref(),
            ConstraintKindFile::PointOnPlane(c) => c.point.as_ref(),
            ConstraintKindFile::PointAt(c) => c.point.as_ref(),
            _ => None,
        }
    }

    /// The `through` point of a line or plane as written.
    ///
    /// ```
    /// use nullspace::io::scenario_schema::ConstraintKindFile;
    /// assert!(ConstraintKindFile::PointOnLine(Default::default()).through().is_none());
    /// ```
    pub fn through(&self) -> Option<&Vec3> {
        match self {
            ConstraintKindFile::PointOnLine(c) => c.through.as_ref(),
            ConstraintKindFile::PointOnPlane(c) => c.through.as_ref(),
            _ => None,
        }
    }
}

/// One `[[constraints]]` table: its name and kind.
///
/// ```
/// use nullspace::{builtin, io::scenario};
/// use nullspace::io::scenario_schema::ConstraintKindFile;
/// let ex2 = scenario::parse(builtin::scenario_text("ex2").unwrap(), "ex2").unwrap();
/// let line = &ex2.constraints[0];
/// assert_eq!((line.name.as_str(), line.kind.type_name()), ("line", "point_coordinate"));
/// let ConstraintKindFile::PointCoordinate(c) = &line.kind else { panic!() };
/// assert_eq!((c.frame.as_deref(), c.component.as_deref()), (Some("ee"), Some("x")));
/// assert_eq!(c.value, Some("k".into()));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintEntry {
    /// Unique name.
    pub name: String,
    /// The kind and its fields.
    pub kind: ConstraintKindFile,
}

/// The task types of the file format (the feature types of [`FeatureSpec::TYPES`] are the
/// others).
pub const TASK_TYPES: [&str; 10] = [
    "position",
    "orientation",
    "pose",
    "joint",
    "com",
    "linear",
    "plane",
    "distance",
    "joint_limits",
    "com_polygon",
];

/// The constraint types of the file format (the feature types of [`FeatureSpec::TYPES`]
/// are the others).
pub const CONSTRAINT_TYPES: [&str; 9] = [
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

const EQUALITY: &[&str] = &["name", "type", "target", "velocity", "gain"];
const INEQUALITY: &[&str] = &["name", "type", "gain"];
const FEATURE_TASK: &[&str] = &["name", "type", "target", "velocity", "gain", "bounds"];
const CONSTRAINT: &[&str] = &["name", "type"];
const FEATURE_CONSTRAINT: &[&str] = &["name", "type", "reference"];

type Keys = (&'static [&'static str], &'static [&'static str]);

/// The keys a task of this type takes: the common ones and its struct's.
fn task_keys(kind: &str) -> Option<Keys> {
    Some(match kind {
        "position" => (EQUALITY, struct_fields::<PositionTaskFile>()),
        "orientation" | "pose" => (EQUALITY, struct_fields::<FrameTaskFile>()),
        "joint" => (EQUALITY, struct_fields::<JointTaskFile>()),
        "com" => (EQUALITY, struct_fields::<ComTaskFile>()),
        "linear" => (EQUALITY, struct_fields::<LinearTaskFile>()),
        "plane" => (INEQUALITY, struct_fields::<PlaneTaskFile>()),
        "distance" => (INEQUALITY, struct_fields::<DistanceTaskFile>()),
        "joint_limits" => (INEQUALITY, struct_fields::<JointLimitsTaskFile>()),
        "com_polygon" => (INEQUALITY, struct_fields::<ComPolygonTaskFile>()),
        other => (FEATURE_TASK, FeatureSpec::fields(other)?),
    })
}

/// The keys a constraint of this type takes.
fn constraint_keys(kind: &str) -> Option<Keys> {
    Some(match kind {
        "point_coordinate" => (CONSTRAINT, struct_fields::<PointCoordinateFile>()),
        "point_on_line" => (CONSTRAINT, struct_fields::<PointOnLineFile>()),
        "point_on_plane" => (CONSTRAINT, struct_fields::<PointOnPlaneFile>()),
        "point_at" => (CONSTRAINT, struct_fields::<PointAtFile>()),
        "point_to_point" => (CONSTRAINT, struct_fields::<PointToPointFile>()),
        "weld" => (CONSTRAINT, struct_fields::<WeldFile>()),
        "joint_value" => (CONSTRAINT, struct_fields::<JointValueFile>()),
        "linear" => (CONSTRAINT, struct_fields::<LinearConstraintFile>()),
        "formula" => (CONSTRAINT, struct_fields::<FormulaFile>()),
        other => (FEATURE_CONSTRAINT, FeatureSpec::fields(other)?),
    })
}

/// What a table is read against: `[[tasks]]` or `[[constraints]]`.
struct Schema {
    /// `task` or `constraint`, in messages.
    what: &'static str,
    /// `[[tasks]]` or `[[constraints]]`.
    table: &'static str,
    /// The types of the file format (the feature types follow).
    types: &'static [&'static str],
    keys: fn(&str) -> Option<Keys>,
}

const TASKS: Schema = Schema {
    what: "task",
    table: "[[tasks]]",
    types: &TASK_TYPES,
    keys: task_keys,
};

const CONSTRAINTS: Schema = Schema {
    what: "constraint",
    table: "[[constraints]]",
    types: &CONSTRAINT_TYPES,
    keys: constraint_keys,
};

impl Schema {
    /// Every type: the file format's, then the features not among them.
    fn all_types(&self) -> Vec<&'static str> {
        let mut t = self.types.to_vec();
        t.extend(
            FeatureSpec::TYPES
                .iter()
                .filter(|f| !self.types.contains(f)),
        );
        t
    }

    /// `in [[tasks]]: task 'name' key: ` (the parts that are known).
    fn prefix(&self, table: &toml::Table, key: Option<&str>) -> String {
        let mut s = format!("in {}: {}", self.table, self.what);
        if let Some(n) = table.get("name").and_then(toml::Value::as_str) {
            s.push_str(&format!(" '{n}'"));
        }
        if let Some(k) = key {
            s.push_str(&format!(" {k}"));
        }
        s
    }

    /// An error for `key` when a table of type `kind` does not take it.
    fn check_key(&self, table: &toml::Table, kind: &str, key: &str) -> Result<(), String> {
        let Some((common, fields)) = (self.keys)(kind) else {
            return Ok(()); // an unknown type is refused by `check_type`
        };
        if common.contains(&key) || fields.contains(&key) {
            return Ok(());
        }
        let takes: Vec<String> = common
            .iter()
            .chain(fields)
            .map(|k| format!("`{k}`"))
            .collect();
        let takes = format!("type = \"{kind}\" takes {}", takes.join(", "));
        let owners: Vec<&str> = self
            .all_types()
            .into_iter()
            .filter(|t| (self.keys)(t).is_some_and(|(c, f)| c.contains(&key) || f.contains(&key)))
            .collect();
        if owners.is_empty() {
            return Err(format!(
                "{}: unknown field `{key}`; {takes}",
                self.prefix(table, None)
            ));
        }
        let why = if matches!(key, "target" | "velocity") && common == INEQUALITY {
            " (an inequality task keeps a value within bounds: it has no target or velocity)"
        } else {
            ""
        };
        let of = match owners.as_slice() {
            [one] => format!(" (`{key}` is a key of type = \"{one}\")"),
            few if few.len() <= 4 => format!(" (`{key}` is a key of {})", few.join(", ")),
            _ => format!(" (`{key}` is a key of other types)"),
        };
        Err(format!(
            "{}: does not apply to type = \"{kind}\"{why}{of}; {takes}",
            self.prefix(table, Some(key)),
        ))
    }

    /// The table's `type`, or an error listing the types.
    fn check_type<'t>(&self, table: &'t toml::Table) -> Result<&'t str, String> {
        let types = self.all_types().join(", ");
        match table.get("type") {
            None => Err(format!(
                "{}: missing field `type` (one of {types})",
                self.prefix(table, None)
            )),
            Some(toml::Value::String(k)) if (self.keys)(k).is_some() => Ok(k),
            Some(other) => Err(format!(
                "{}: {other}: expected one of {types}",
                self.prefix(table, Some("type"))
            )),
        }
    }

    /// Every key checked against the table's type.
    fn check(&self, table: &toml::Table) -> Result<(), String> {
        let kind = self.check_type(table)?;
        table
            .keys()
            .try_for_each(|key| self.check_key(table, kind, key))
    }

    /// `message` of a deserializer, after the table's prefix.
    fn message(&self, table: &toml::Table, e: impl std::fmt::Display) -> String {
        format!("{}: {e}", self.prefix(table, None))
    }
}

/// Reads a table, then checks its keys against its type (the deserializer gives the keys in
/// sorted order, so that `type` is not known before the others: [`locate_key_error`] finds
/// the line of a refused key for [`super::scenario::parse`]).
struct TableVisitor(&'static Schema);

impl<'de> serde::de::Visitor<'de> for TableVisitor {
    type Value = toml::Table;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "a {} table", self.0.what)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<toml::Table, A::Error> {
        let mut table = toml::Table::new();
        while let Some((key, value)) = map.next_entry::<String, toml::Value>()? {
            table.insert(key, value);
        }
        self.0.check(&table).map_err(A::Error::custom)?;
        Ok(table)
    }
}

/// Removes `keys` from `table` into a table of their own.
fn take(table: &mut toml::Table, keys: &[&str]) -> toml::Table {
    keys.iter()
        .filter_map(|k| table.remove(*k).map(|v| ((*k).to_string(), v)))
        .collect()
}

/// `T` from a table, the error after the table's prefix.
fn de<T: for<'de> Deserialize<'de>>(
    schema: &Schema,
    whole: &toml::Table,
    part: toml::Table,
) -> Result<T, String> {
    T::deserialize(toml::Value::Table(part)).map_err(|e| schema.message(whole, e.message()))
}

/// The name of a table, required.
fn name_of(schema: &Schema, table: &toml::Table) -> Result<String, String> {
    match table.get("name") {
        Some(toml::Value::String(n)) => Ok(n.clone()),
        Some(other) => Err(format!(
            "{} name: {other}: expected a string",
            schema.prefix(table, None)
        )),
        None => Err(format!(
            "{}: missing field `name`",
            schema.prefix(table, None)
        )),
    }
}

/// The command fields of a task table.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Command {
    #[serde(default)]
    target: Option<Vec<Scalar>>,
    #[serde(default)]
    velocity: Option<Vec<Scalar>>,
    #[serde(default)]
    gain: Option<Scalar>,
}

/// A checked `[[tasks]]` table as its entry.
fn read_task(whole: toml::Table) -> Result<TaskEntry, String> {
    let s = &TASKS;
    let name = name_of(s, &whole)?;
    let mut rest = whole.clone();
    let kind = match rest.remove("type") {
        Some(toml::Value::String(k)) => k,
        _ => String::new(),
    };
    rest.remove("name");
    let command: Command = de(s, &whole, take(&mut rest, &["target", "velocity", "gain"]))?;
    let kind = match kind.as_str() {
        "position" => TaskKindFile::Position(de(s, &whole, rest)?),
        "orientation" => TaskKindFile::Orientation(de(s, &whole, rest)?),
        "pose" => TaskKindFile::Pose(de(s, &whole, rest)?),
        "joint" => TaskKindFile::Joint(de(s, &whole, rest)?),
        "com" => TaskKindFile::Com(de(s, &whole, rest)?),
        "linear" => TaskKindFile::Linear(de(s, &whole, rest)?),
        "plane" => TaskKindFile::Plane(de(s, &whole, rest)?),
        "distance" => TaskKindFile::Distance(de(s, &whole, rest)?),
        "joint_limits" => TaskKindFile::JointLimits(de(s, &whole, rest)?),
        "com_polygon" => TaskKindFile::ComPolygon(de(s, &whole, rest)?),
        other => {
            let bounds = take(&mut rest, &["bounds"]).remove("bounds");
            let bounds = bounds
                .map(|b| BoundsFile::deserialize(b).map_err(|e| s.message(&whole, e.message())))
                .transpose()?;
            TaskKindFile::Feature(FeatureTaskFile {
                spec: feature_spec(s, &whole, other, rest)?,
                bounds,
            })
        }
    };
    let entry = TaskEntry {
        name,
        kind,
        target: command.target,
        velocity: command.velocity,
        gain: command.gain,
    };
    super::scenario_hqp::refuse_commands(&entry).map_err(|e| format!("in [[tasks]]: {e}"))?;
    Ok(entry)
}

/// The feature spec of type `kind` from its fields.
fn feature_spec(
    s: &Schema,
    whole: &toml::Table,
    kind: &str,
    fields: toml::Table,
) -> Result<FeatureSpec, String> {
    FeatureSpec::deserialize_kind(kind, toml::Value::Table(fields))
        .unwrap_or_else(|| Err(toml::de::Error::custom(format!("unknown type \"{kind}\""))))
        .map_err(|e| s.message(whole, e.message()))
}

/// A checked `[[constraints]]` table as its entry.
fn read_constraint(whole: toml::Table) -> Result<ConstraintEntry, String> {
    let s = &CONSTRAINTS;
    let name = name_of(s, &whole)?;
    let mut rest = whole.clone();
    let kind = match rest.remove("type") {
        Some(toml::Value::String(k)) => k,
        _ => String::new(),
    };
    rest.remove("name");
    let kind = match kind.as_str() {
        "point_coordinate" => ConstraintKindFile::PointCoordinate(de(s, &whole, rest)?),
        "point_on_line" => ConstraintKindFile::PointOnLine(de(s, &whole, rest)?),
        "point_on_plane" => ConstraintKindFile::PointOnPlane(de(s, &whole, rest)?),
        "point_at" => ConstraintKindFile::PointAt(de(s, &whole, rest)?),
        "point_to_point" => ConstraintKindFile::PointToPoint(de(s, &whole, rest)?),
        "weld" => ConstraintKindFile::Weld(de(s, &whole, rest)?),
        "joint_value" => ConstraintKindFile::JointValue(de(s, &whole, rest)?),
        "linear" => ConstraintKindFile::Linear(de(s, &whole, rest)?),
        "formula" => ConstraintKindFile::Formula(de(s, &whole, rest)?),
        other => {
            let reference = take(&mut rest, &["reference"]).remove("reference");
            let reference = reference
                .map(|r| {
                    Vec::<Scalar>::deserialize(r)
                        .map_err(|e| s.message(&whole, format!("reference: {}", e.message())))
                })
                .transpose()?;
            ConstraintKindFile::Feature(FeatureConstraintFile {
                spec: feature_spec(s, &whole, other, rest)?,
                reference,
            })
        }
    };
    Ok(ConstraintEntry { name, kind })
}

impl<'de> Deserialize<'de> for TaskEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let table = d.deserialize_map(TableVisitor(&TASKS))?;
        read_task(table).map_err(D::Error::custom)
    }
}

impl<'de> Deserialize<'de> for ConstraintEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let table = d.deserialize_map(TableVisitor(&CONSTRAINTS))?;
        read_constraint(table).map_err(D::Error::custom)
    }
}

/// `fields` as a TOML table.
fn table_of<T: Serialize>(fields: &T) -> Result<toml::Table, String> {
    toml::Table::try_from(fields).map_err(|e| e.to_string())
}

/// A feature's fields as a TOML table.
fn feature_table(spec: &FeatureSpec) -> Result<toml::Table, String> {
    toml::Table::try_from(spec.field_values()).map_err(|e| e.to_string())
}

/// `key = value` into `t` when the value is given.
fn put<T: Serialize>(t: &mut toml::Table, key: &str, v: &Option<T>) -> Result<(), String> {
    if let Some(v) = v {
        t.insert(
            key.into(),
            toml::Value::try_from(v).map_err(|e| e.to_string())?,
        );
    }
    Ok(())
}

impl TaskEntry {
    /// The table as written: `name`, `type`, the kind's fields, the command.
    fn to_table(&self) -> Result<toml::Table, String> {
        let mut t = toml::Table::new();
        t.insert("name".into(), toml::Value::String(self.name.clone()));
        t.insert(
            "type".into(),
            toml::Value::String(self.kind.type_name().into()),
        );
        t.extend(match &self.kind {
            TaskKindFile::Position(k) => table_of(k)?,
            TaskKindFile::Orientation(k) | TaskKindFile::Pose(k) => table_of(k)?,
            TaskKindFile::Joint(k) => table_of(k)?,
            TaskKindFile::Com(k) => table_of(k)?,
            TaskKindFile::Linear(k) => table_of(k)?,
            TaskKindFile::Plane(k) => table_of(k)?,
            TaskKindFile::Distance(k) => table_of(k)?,
            TaskKindFile::JointLimits(k) => table_of(k)?,
            TaskKindFile::ComPolygon(k) => table_of(k)?,
            TaskKindFile::Feature(f) => {
                let mut t = feature_table(&f.spec)?;
                put(&mut t, "bounds", &f.bounds)?;
                t
            }
        });
        put(&mut t, "target", &self.target)?;
        put(&mut t, "velocity", &self.velocity)?;
        put(&mut t, "gain", &self.gain)?;
        Ok(t)
    }
}

impl ConstraintEntry {
    /// The table as written: `name`, `type`, the kind's fields.
    fn to_table(&self) -> Result<toml::Table, String> {
        let mut t = toml::Table::new();
        t.insert("name".into(), toml::Value::String(self.name.clone()));
        t.insert(
            "type".into(),
            toml::Value::String(self.kind.type_name().into()),
        );
        t.extend(match &self.kind {
            ConstraintKindFile::PointCoordinate(k) => table_of(k)?,
            ConstraintKindFile::PointOnLine(k) => table_of(k)?,
            ConstraintKindFile::PointOnPlane(k) => table_of(k)?,
            ConstraintKindFile::PointAt(k) => table_of(k)?,
            ConstraintKindFile::PointToPoint(k) => table_of(k)?,
            ConstraintKindFile::Weld(k) => table_of(k)?,
            ConstraintKindFile::JointValue(k) => table_of(k)?,
            ConstraintKindFile::Linear(k) => table_of(k)?,
            ConstraintKindFile::Formula(k) => table_of(k)?,
            ConstraintKindFile::Feature(f) => {
                let mut t = feature_table(&f.spec)?;
                put(&mut t, "reference", &f.reference)?;
                t
            }
        });
        Ok(t)
    }
}

impl Serialize for TaskEntry {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.to_table()
            .map_err(serde::ser::Error::custom)?
            .serialize(s)
    }
}

impl Serialize for ConstraintEntry {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.to_table()
            .map_err(serde::ser::Error::custom)?
            .serialize(s)
    }
}

/// The first key of a `[[tasks]]` or `[[constraints]]` table in `text` that its type does
/// not take (or an unknown `type`), as an error at that key's line and column: the
/// deserializer sees a table's keys in sorted order, not the file's, so it can only point
/// at the table. `None` when every key is taken (or the text is not TOML: the deserializer
/// says why).
pub(crate) fn locate_key_error(text: &str, source: &str) -> Option<crate::Error> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    for (section, schema) in [("tasks", &TASKS), ("constraints", &CONSTRAINTS)] {
        let Some((_, tables)) = doc.get_ref().iter().find(|(k, _)| k.get_ref() == section) else {
            continue;
        };
        let DeValue::Array(tables) = tables.get_ref() else {
            continue;
        };
        for table in tables.iter() {
            let DeValue::Table(table) = table.get_ref() else {
                continue;
            };
            // the name and type, for the message and the check
            let mut head = toml::Table::new();
            let mut type_span = None;
            for (k, v) in table.iter() {
                if let (key @ ("name" | "type"), DeValue::String(s)) =
                    (k.get_ref().as_ref(), v.get_ref())
                {
                    head.insert(key.into(), toml::Value::String(s.to_string()));
                }
                if k.get_ref() == "type" {
                    type_span = Some(v.span());
                }
            }
            let at = |span: std::ops::Range<usize>, message: String| {
                let (line, column) = super::toml::line_col(text, span.start);
                crate::Error::Parse {
                    location: crate::error::Location {
                        source: source.to_string(),
                        line: Some(line),
                        column: Some(column),
                    },
                    message,
                }
            };
            let kind = match (schema.check_type(&head), type_span) {
                (Ok(kind), _) => kind.to_string(),
                (Err(msg), Some(span)) => return Some(at(span, msg)),
                (Err(_), None) => continue, // no type: the deserializer says so
            };
            for (k, _) in table.iter() {
                if let Err(msg) = schema.check_key(&head, &kind, k.get_ref()) {
                    return Some(at(k.span(), msg));
                }
            }
        }
    }
    None
}
