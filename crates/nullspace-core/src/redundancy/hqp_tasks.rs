//! Inequality tasks of a scenario and the levels of a hierarchical QP built from a task
//! stack: the CLIK step of `[solver] method = "hqp"` ([`crate::redundancy::clik`]).
//!
//! Each inequality task is one typed spec ([`InequalityKind`]: one struct per kind) with a
//! gain K > 0. Each kind is a feature of [`crate::feature`] with bounds
//! ([`InequalityTask::feature_and_bounds`]: the table of [`crate::tasks::inequality`]), which
//! gives, at q, rows `K (f_min − f(q)) ≤ J q̇ ≤ K (f_max − f(q))` ([`BoundedRows`], the
//! velocity damper of Faverjon & Tournassoud 1987 and the inequality tasks of Kanoun,
//! Lamiraux & Wieber, T-RO 2011):
//!
//! | kind | f(q) | rows |
//! |---|---|---|
//! | [`PositionBoundsTask`] | chosen world components of a frame's point, in `[lower, upper]` | one per component |
//! | [`PlaneTask`] | `n̂ · p(q) ≥ offset` | 1 |
//! | [`DistanceTask`] | `‖p(q) − c‖ ∈ [min, max]` | 1 |
//! | [`JointLimitsTask`] | `q_i ∈ [q_min,i + m, q_max,i − m]` (the model's position limits) | nq |
//! | [`ComPolygonTask`] | the CoM's ground projection inside a convex polygon, `a_i · c_xy ≤ b_i` | one per edge |
//!
//! An [`HqpLayout`] says which stack level (equality tasks, rows `J q̇ = ẋ_d + K e`) and
//! which inequality tasks share each HQP level, highest priority first. [`HqpStep`] loads the
//! levels at a state into an [`HqpSolver`] (warm-started from the previous step) and never
//! allocates.
//!
//! # Examples
//!
//! ```
//! use nalgebra::Vector3;
//! use nullspace::redundancy::hqp_tasks::{InequalityKind, InequalityTask, PlaneTask};
//! let model = nullspace::builtin::load("panda").unwrap();
//! let elbow = InequalityTask {
//!     name: "elbow".into(),
//!     kind: InequalityKind::Plane(PlaneTask {
//!         frame: model.frame_id("panda_link4").unwrap(),
//!         point: Vector3::zeros(),
//!         normal: Vector3::z(),
//!         offset: 0.4,
//!     }),
//!     gain: 10.0,
//! };
//! assert_eq!((elbow.rows(&model), elbow.kind.type_name()), (1, "plane"));
//! ```

use super::hqp::{HqpSolver, RowState};
use crate::feature::distance::Distance;
use crate::feature::joint::Joint;
use crate::feature::point::Point;
use crate::feature::projected::{Projected, Selection};
use crate::feature::{Feature, FeatureKind, com::CenterOfMass};
use crate::tasks::inequality::{BoundedRows, RowBounds, SupportPolygon, check_gain};
use crate::tasks::{Stack, StackState};
use crate::{Data, Error, Model, Result};
use nalgebra::Vector3;

/// Chosen world components of a frame's point within `[lower, upper]` (±∞ for an open side).
///
/// ```
/// let b = nullspace::redundancy::hqp_tasks::PositionBoundsTask {
///     frame: nullspace::model::FrameId(0), point: nalgebra::Vector3::zeros(), components: vec![2], lower: vec![0.1], upper: vec![f64::INFINITY],
/// };
/// assert_eq!(b.components.len(), b.lower.len());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PositionBoundsTask {
    /// The frame.
    pub frame: crate::model::FrameId,
    /// The point in the frame, m.
    pub point: Vector3<f64>,
    /// Components 0 = x, 1 = y, 2 = z.
    pub components: Vec<usize>,
    /// Lower bound per component, m.
    pub lower: Vec<f64>,
    /// Upper bound per component, m.
    pub upper: Vec<f64>,
}

/// A frame's point above a plane: `n̂ · p ≥ offset` (n̂ = normal/‖normal‖, world).
///
/// ```
/// let p = nullspace::redundancy::hqp_tasks::PlaneTask {
///     frame: nullspace::model::FrameId(0), point: nalgebra::Vector3::zeros(), normal: nalgebra::Vector3::z(), offset: 0.2,
/// };
/// assert_eq!(p.offset, 0.2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneTask {
    /// The frame.
    pub frame: crate::model::FrameId,
    /// The point in the frame, m.
    pub point: Vector3<f64>,
    /// The plane's normal (world; the allowed side).
    pub normal: Vector3<f64>,
    /// `n̂ · p ≥ offset`, m.
    pub offset: f64,
}

/// A frame's point at a distance from a world point `center` in `[min, max]`.
///
/// ```
/// let d = nullspace::redundancy::hqp_tasks::DistanceTask {
///     frame: nullspace::model::FrameId(0), point: nalgebra::Vector3::zeros(), center: nalgebra::Vector3::zeros(), min: 0.3, max: f64::INFINITY,
/// };
/// assert!(d.min < d.max);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceTask {
    /// The frame.
    pub frame: crate::model::FrameId,
    /// The point in the frame, m.
    pub point: Vector3<f64>,
    /// The world point, m.
    pub center: Vector3<f64>,
    /// At least this far, m (0 for no lower bound).
    pub min: f64,
    /// At most this far, m (+∞ for none).
    pub max: f64,
}

/// Every coordinate at least `margin` away from its position limits (coordinates without
/// limits give rows that are never active).
///
/// ```
/// let j = nullspace::redundancy::hqp_tasks::JointLimitsTask { margin: 0.1, q_min: vec![-1.0], q_max: vec![1.0] };
/// assert_eq!(j.q_min.len(), 1);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimitsTask {
    /// Margin, rad or m.
    pub margin: f64,
    /// The model's lower position limits (−∞ for none).
    pub q_min: Vec<f64>,
    /// The model's upper position limits (+∞ for none).
    pub q_max: Vec<f64>,
}

/// The centre of mass's ground projection (world x, y) inside a convex support polygon
/// (`type = "com_polygon", vertices = [[x, y], …]`; the centre of mass along the edges'
/// outward normals, one upper bound per edge).
///
/// ```
/// use nullspace::tasks::inequality::SupportPolygon;
/// let feet = SupportPolygon::new(&[[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]], "feet").unwrap();
/// let t = nullspace::redundancy::hqp_tasks::ComPolygonTask { polygon: feet };
/// assert_eq!(t.polygon.edges(), 4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ComPolygonTask {
    /// The polygon (world x, y).
    pub polygon: SupportPolygon,
}

/// Any feature of [`crate::feature`] within bounds: `f_min ≤ f(q) ≤ f_max` row by row
/// (±∞ for an open side), e.g. two hands within a box of each other.
///
/// ```
/// use nullspace::feature::{FeatureSpec, RelativePositionSpec};
/// let b = nullspace::redundancy::hqp_tasks::BoundedFeature {
///     feature: FeatureSpec::RelativePosition(RelativePositionSpec::new("a", "b")),
///     lower: vec![-0.1; 3], upper: vec![0.1; 3],
/// };
/// assert_eq!(b.lower.len(), b.feature.dim());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedFeature {
    /// The feature (its expressions resolved with the model's parameters).
    pub feature: crate::feature::FeatureSpec,
    /// Lower bound per row.
    pub lower: Vec<f64>,
    /// Upper bound per row.
    pub upper: Vec<f64>,
}

/// The kind of an inequality task.
///
/// ```
/// use nullspace::redundancy::hqp_tasks::{InequalityKind, JointLimitsTask};
/// let k = InequalityKind::JointLimits(JointLimitsTask { margin: 0.1, q_min: vec![], q_max: vec![] });
/// assert_eq!(k.type_name(), "joint_limits");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum InequalityKind {
    /// `type = "position", bounds = { lower, upper }`.
    PositionBounds(PositionBoundsTask),
    /// `type = "plane"`.
    Plane(PlaneTask),
    /// `type = "distance"`.
    Distance(DistanceTask),
    /// `type = "joint_limits"`.
    JointLimits(JointLimitsTask),
    /// `type = "com_polygon"`.
    ComPolygon(ComPolygonTask),
    /// Any feature with `bounds` (its feature's `type`).
    Feature(BoundedFeature),
}

impl InequalityKind {
    /// The scenario's `type` of this kind.
    ///
    /// ```
    /// # use nullspace::redundancy::hqp_tasks::*;
    /// let d = DistanceTask { frame: nullspace::model::FrameId(0), point: nalgebra::Vector3::zeros(), center: nalgebra::Vector3::zeros(), min: 0.0, max: 1.0 };
    /// assert_eq!(InequalityKind::Distance(d).type_name(), "distance");
    /// ```
    pub fn type_name(&self) -> &'static str {
        match self {
            InequalityKind::PositionBounds(_) => "position",
            InequalityKind::Plane(_) => "plane",
            InequalityKind::Distance(_) => "distance",
            InequalityKind::JointLimits(_) => "joint_limits",
            InequalityKind::ComPolygon(_) => "com_polygon",
            InequalityKind::Feature(b) => b.feature.type_name(),
        }
    }
}

/// A named inequality task with its gain K (1/s).
///
/// ```
/// # use nullspace::redundancy::hqp_tasks::*;
/// let t = InequalityTask { name: "jl".into(), kind: InequalityKind::JointLimits(JointLimitsTask { margin: 0.1, q_min: vec![-1.0; 3], q_max: vec![1.0; 3] }), gain: 5.0 };
/// assert_eq!(t.rows(&nullspace::builtin::load("planar3r-absolute").unwrap()), 3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct InequalityTask {
    /// Unique name.
    pub name: String,
    /// What it bounds.
    pub kind: InequalityKind,
    /// K > 0, 1/s.
    pub gain: f64,
}

impl InequalityTask {
    /// Its number of rows.
    ///
    /// ```
    /// # use nullspace::redundancy::hqp_tasks::*;
    /// let p = PlaneTask { frame: nullspace::model::FrameId(0), point: nalgebra::Vector3::zeros(), normal: nalgebra::Vector3::z(), offset: 0.0 };
    /// let t = InequalityTask { name: "p".into(), kind: InequalityKind::Plane(p), gain: 1.0 };
    /// assert_eq!(t.rows(&nullspace::builtin::load("panda").unwrap()), 1);
    /// ```
    pub fn rows(&self, model: &Model) -> usize {
        match &self.kind {
            InequalityKind::PositionBounds(b) => b.components.len(),
            InequalityKind::Plane(_) | InequalityKind::Distance(_) => 1,
            InequalityKind::JointLimits(_) => model.nq(),
            InequalityKind::ComPolygon(c) => c.polygon.edges(),
            InequalityKind::Feature(b) => b.feature.dim(),
        }
    }
}

impl InequalityTask {
    /// Its feature and the bounds of its rows, `f_min ≤ f(q) ≤ f_max` (±∞ for open sides):
    /// the table of [`crate::tasks::inequality`]. The data are checked here, naming the
    /// task.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] for bounds that leave no room (a lower bound above the upper
    /// one, a margin wider than half the limits, a zero or non-finite normal or offset, bad
    /// components), [`Error::NonFinite`] for a non-finite centre,
    /// [`Error::Dimension`] for bounds of the wrong length, [`Error::Unsupported`] for joint
    /// limits on a model with nq ≠ nv, and the errors of the feature's construction.
    ///
    /// ```
    /// # use nullspace::redundancy::hqp_tasks::*;
    /// use nullspace::feature::Feature;
    /// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
    /// let jl = JointLimitsTask { margin: 0.1, q_min: vec![-1.0; 3], q_max: vec![1.0; 3] };
    /// let t = InequalityTask { name: "jl".into(), kind: InequalityKind::JointLimits(jl), gain: 5.0 };
    /// let (f, lower, upper) = t.feature_and_bounds(&model).unwrap();
    /// assert_eq!((f.dim(), lower[0], upper[2]), (3, -0.9, 0.9));
    /// ```
    pub fn feature_and_bounds(&self, model: &Model) -> Result<(FeatureKind, Vec<f64>, Vec<f64>)> {
        let what = format!("task '{}'", self.name);
        let inf = f64::INFINITY;
        Ok(match &self.kind {
            InequalityKind::PositionBounds(p) => position_feature(model, &what, p)?,
            InequalityKind::Plane(p) => {
                let norm = p.normal.norm();
                if !(norm > 0.0) || !norm.is_finite() || !p.offset.is_finite() {
                    return Err(Error::OutOfRange {
                        what,
                        message: format!(
                            "need a finite nonzero normal and a finite offset, got {:?}, {}",
                            p.normal, p.offset
                        ),
                    });
                }
                let along = Selection::Directions {
                    directions: vec![p.normal / norm],
                    origin: Vector3::zeros(),
                };
                let point = FeatureKind::Point(Point::new(model, p.frame, p.point));
                let f = FeatureKind::Projected(Projected::new(model, point, along));
                (f, vec![p.offset], vec![inf])
            }
            InequalityKind::Distance(d) => {
                if d.min.is_nan() || d.max.is_nan() || d.min > d.max {
                    return Err(Error::OutOfRange {
                        what,
                        message: format!("need min ≤ max, got [{}, {}]", d.min, d.max),
                    });
                }
                crate::error::check_finite(&format!("{what} center"), d.center.as_slice())?;
                let point = Point::new(model, d.frame, d.point);
                let f = FeatureKind::Distance(Distance::to_world_point(point, d.center));
                (f, vec![d.min], vec![d.max])
            }
            InequalityKind::JointLimits(j) => joint_limits_feature(model, &what, j)?,
            InequalityKind::ComPolygon(c) => {
                if !(model.total_mass() > 0.0) {
                    return Err(Error::Unsupported {
                        what,
                        message: "the model has no mass: its centre of mass is undefined".into(),
                    });
                }
                let normals = c.polygon.normals.iter();
                let along = Selection::Directions {
                    directions: normals.map(|a| Vector3::new(a[0], a[1], 0.0)).collect(),
                    origin: Vector3::zeros(),
                };
                let com = FeatureKind::CenterOfMass(CenterOfMass::new(model));
                let f = FeatureKind::Projected(Projected::new(model, com, along));
                (f, vec![-inf; c.polygon.edges()], c.polygon.offsets.clone())
            }
            InequalityKind::Feature(b) => {
                let f = b.feature.build(model, model.parameters(), &what)?;
                if let FeatureKind::Joint(j) = &f {
                    j.check_bounded(model, &what)?;
                }
                if b.lower.len() != f.dim() || b.upper.len() != f.dim() {
                    return Err(Error::Dimension {
                        what: format!("{what} bounds"),
                        expected: f.dim(),
                        got: b.lower.len().min(b.upper.len()),
                    });
                }
                (f, b.lower.clone(), b.upper.clone())
            }
        })
    }
}

/// The point (or some of its world components) of a position-bounds task, and its box.
fn position_feature(
    model: &Model,
    what: &str,
    p: &PositionBoundsTask,
) -> Result<(FeatureKind, Vec<f64>, Vec<f64>)> {
    crate::tasks::check_components(&p.components).map_err(|message| Error::OutOfRange {
        what: format!("{what} components"),
        message,
    })?;
    let m = p.components.len();
    for (k, b) in [&p.lower, &p.upper].into_iter().enumerate() {
        if b.len() != m {
            return Err(Error::Dimension {
                what: format!("{what} {} bounds", ["lower", "upper"][k]),
                expected: m,
                got: b.len(),
            });
        }
    }
    for ((c, l), u) in p.components.iter().zip(&p.lower).zip(&p.upper) {
        if l.is_nan() || u.is_nan() || l > u {
            return Err(Error::OutOfRange {
                what: what.into(),
                message: format!("component {c}: need lower ≤ upper, got [{l}, {u}]"),
            });
        }
    }
    let point = FeatureKind::Point(Point::new(model, p.frame, p.point));
    let f = if p.components == [0, 1, 2] {
        point
    } else {
        let rows = Selection::Rows(p.components.clone());
        FeatureKind::Projected(Projected::new(model, point, rows))
    };
    Ok((f, p.lower.clone(), p.upper.clone()))
}

/// Every coordinate of a joint-limits task, within its limits less the margin.
fn joint_limits_feature(
    model: &Model,
    what: &str,
    j: &JointLimitsTask,
) -> Result<(FeatureKind, Vec<f64>, Vec<f64>)> {
    let n = model.nv();
    if model.nq() != n {
        return Err(Error::Unsupported {
            what: what.into(),
            message: format!(
                "joint limits need nq = nv (nq = {}, nv = {n}): a multi-DoF joint has no \
                 limits per coordinate",
                model.nq()
            ),
        });
    }
    crate::error::check_length(&format!("{what} lower limits"), n, j.q_min.len())?;
    crate::error::check_length(&format!("{what} upper limits"), n, j.q_max.len())?;
    if !(j.margin >= 0.0) || !j.margin.is_finite() {
        return Err(Error::OutOfRange {
            what: what.into(),
            message: format!("the margin must be finite and ≥ 0, got {}", j.margin),
        });
    }
    let lower: Vec<f64> = j.q_min.iter().map(|l| l + j.margin).collect();
    let upper: Vec<f64> = j.q_max.iter().map(|u| u - j.margin).collect();
    for (i, (lo, hi)) in lower.iter().zip(&upper).enumerate() {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Err(Error::OutOfRange {
                what: what.into(),
                message: format!(
                    "coordinate {i}: limits [{}, {}] with margin {} leave no room",
                    j.q_min[i], j.q_max[i], j.margin
                ),
            });
        }
    }
    let coordinates = (0..n).collect();
    Ok((FeatureKind::Joint(Joint { coordinates }), lower, upper))
}

/// One HQP level: the stack level whose equality tasks it holds (if any) and the inequality
/// tasks (indices into [`HqpLayout::inequalities`]).
///
/// ```
/// let l = nullspace::redundancy::hqp_tasks::HqpLevel { equality: Some(0), inequalities: vec![] };
/// assert_eq!(l.equality, Some(0));
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HqpLevel {
    /// Index into the stack's levels.
    pub equality: Option<usize>,
    /// Indices into the inequality tasks.
    pub inequalities: Vec<usize>,
}

/// The levels of the HQP and its inequality tasks.
///
/// ```
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let layout = nullspace::redundancy::hqp_tasks::HqpLayout::of_stack(ex1.stack().unwrap());
/// assert_eq!(layout.levels.len(), 2);
/// assert!(layout.inequalities.is_empty());
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HqpLayout {
    /// Highest priority first.
    pub levels: Vec<HqpLevel>,
    /// The inequality tasks.
    pub inequalities: Vec<InequalityTask>,
}

impl HqpLayout {
    /// The stack's levels alone (equality tasks only).
    ///
    /// ```
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let l = nullspace::redundancy::hqp_tasks::HqpLayout::of_stack(ex1.stack().unwrap());
    /// assert_eq!(l.levels[1].equality, Some(1));
    /// ```
    pub fn of_stack(stack: &Stack) -> Self {
        HqpLayout {
            levels: (0..stack.levels().len())
                .map(|k| HqpLevel {
                    equality: Some(k),
                    inequalities: Vec::new(),
                })
                .collect(),
            inequalities: Vec::new(),
        }
    }

    /// Rows of each HQP level.
    ///
    /// ```
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let s = ex1.stack().unwrap();
    /// let l = nullspace::redundancy::hqp_tasks::HqpLayout::of_stack(s);
    /// assert_eq!(l.level_rows(&ex1.model, s), vec![2, 1]);
    /// ```
    pub fn level_rows(&self, model: &Model, stack: &Stack) -> Vec<usize> {
        let dims = stack.level_dims();
        self.levels
            .iter()
            .map(|l| {
                l.equality.and_then(|e| dims.get(e).copied()).unwrap_or(0)
                    + l.inequalities
                        .iter()
                        .filter_map(|&i| self.inequalities.get(i))
                        .map(|t| t.rows(model))
                        .sum::<usize>()
            })
            .collect()
    }
}

/// Where an inequality task's rows ended after a solve.
///
/// ```
/// use nullspace::redundancy::hqp_tasks::InequalityState;
/// assert_eq!(InequalityState::Active.as_str(), "active");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InequalityState {
    /// Every row strictly inside its interval.
    #[default]
    Inactive,
    /// Some row at a bound, none beyond.
    Active,
    /// Some row beyond a bound (its level could not meet it: see its slack).
    Violated,
}

impl InequalityState {
    /// `inactive`, `active` or `violated`.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::hqp_tasks::InequalityState::Violated.as_str(), "violated");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            InequalityState::Inactive => "inactive",
            InequalityState::Active => "active",
            InequalityState::Violated => "violated",
        }
    }
}

/// The HQP of a CLIK step: per level buffers sized once; [`HqpStep::solve`] never allocates.
///
/// ```
/// use nullspace::redundancy::hqp_tasks::{HqpLayout, HqpStep};
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let stack = ex1.stack().unwrap();
/// let step = HqpStep::new(&ex1.model, stack, &HqpLayout::of_stack(stack), 1e-9).unwrap();
/// assert_eq!(step.slacks(), &[0.0, 0.0]);
/// ```
#[derive(Debug, Clone)]
pub struct HqpStep {
    hqp: HqpSolver,
    layout: HqpLayout,
    jac: Vec<Vec<f64>>,
    lo: Vec<Vec<f64>>,
    hi: Vec<Vec<f64>>,
    /// Each inequality task's feature rows and bounds.
    features: Vec<BoundedTask>,
    /// Global index of each inequality task's first row.
    first_row: Vec<usize>,
    slacks: Vec<f64>,
    states: Vec<InequalityState>,
}

impl HqpStep {
    /// A step for `layout` over `stack` on `model`.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] for a level that refers to no task, [`Error::InvalidArgument`]
    /// for a level without rows, and the errors of [`InequalityTask::feature_and_bounds`]
    /// (e.g. a joint-limits task on a model with nq ≠ nv).
    ///
    /// ```
    /// use nullspace::redundancy::hqp_tasks::{HqpLayout, HqpLevel, HqpStep};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let stack = ex1.stack().unwrap();
    /// let bad = HqpLayout { levels: vec![HqpLevel { equality: Some(7), inequalities: vec![] }], inequalities: vec![] };
    /// assert!(HqpStep::new(&ex1.model, stack, &bad, 1e-9).is_err());
    /// ```
    pub fn new(
        model: &Model,
        stack: &Stack,
        layout: &HqpLayout,
        rank_tolerance: f64,
    ) -> Result<Self> {
        let n = model.nv();
        let bad = |message: String| Error::InvalidArgument {
            what: "HQP levels".into(),
            message,
        };
        for l in &layout.levels {
            if l.equality.is_some_and(|e| e >= stack.levels().len())
                || l.inequalities
                    .iter()
                    .any(|&i| i >= layout.inequalities.len())
            {
                return Err(Error::OutOfRange {
                    what: "HQP levels".into(),
                    message: format!("a level refers to no task: {l:?}"),
                });
            }
        }
        let features = layout
            .inequalities
            .iter()
            .map(|t| {
                check_gain(&format!("task '{}'", t.name), t.gain)?;
                let (f, lower, upper) = t.feature_and_bounds(model)?;
                Ok(BoundedTask {
                    rows: BoundedRows::new(model, f),
                    lower,
                    upper,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let rows = layout.level_rows(model, stack);
        if let Some(k) = rows.iter().position(|&r| r == 0) {
            return Err(bad(format!("level {} has no rows", k + 1)));
        }
        let mut first_row = vec![0; layout.inequalities.len()];
        let dims = stack.level_dims();
        let mut offset = 0;
        for (l, r) in layout.levels.iter().zip(&rows) {
            let mut at = offset + l.equality.and_then(|e| dims.get(e).copied()).unwrap_or(0);
            for &i in &l.inequalities {
                if let (Some(f), Some(t)) = (first_row.get_mut(i), layout.inequalities.get(i)) {
                    *f = at;
                    at += t.rows(model);
                }
            }
            offset += r;
        }
        let total: usize = rows.iter().sum();
        let mut hqp = HqpSolver::new(n, total.max(1), rows.len().max(1))?;
        hqp.rank_tolerance = rank_tolerance;
        Ok(HqpStep {
            hqp,
            layout: layout.clone(),
            jac: rows.iter().map(|&m| vec![0.0; m * n]).collect(),
            lo: rows.iter().map(|&m| vec![0.0; m]).collect(),
            hi: rows.iter().map(|&m| vec![0.0; m]).collect(),
            features,
            first_row,
            slacks: vec![0.0; rows.len()],
            states: vec![InequalityState::Inactive; layout.inequalities.len()],
        })
    }

    /// Loads the levels at the state the stack was last evaluated at (`state`, with the joint
    /// Jacobians of `data` at q: [`Stack::evaluate`] computes them), the equality rows with
    /// right-hand sides `rhs` (per task), solves inside the box `lo ≤ q̇ ≤ hi` and returns q̇.
    ///
    /// # Errors
    ///
    /// Non-finite rows; errors of the solver.
    ///
    /// ```
    /// use nullspace::redundancy::hqp_tasks::{HqpLayout, HqpStep};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let stack = ex1.stack().unwrap();
    /// let mut step = HqpStep::new(&ex1.model, stack, &HqpLayout::of_stack(stack), 1e-9).unwrap();
    /// let mut data = nullspace::Data::new(&ex1.model);
    /// let mut state = stack.state(&ex1.model);
    /// stack.evaluate(&ex1.model, &mut data, &mut state, &ex1.initial_q, None).unwrap();
    /// let rhs = vec![vec![0.1, 0.0], vec![0.0]];
    /// let (lo, hi) = (vec![f64::NEG_INFINITY; 3], vec![f64::INFINITY; 3]);
    /// let qdot = step.solve(&ex1.model, &mut data, stack, &state, &rhs, &ex1.initial_q, &lo, &hi).unwrap().to_vec();
    /// let v = &state.jacobians[0] * nalgebra::DVector::from_vec(qdot);
    /// assert!((v[0] - 0.1).abs() < 1e-9 && v[1].abs() < 1e-9);
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        model: &Model,
        data: &mut Data,
        stack: &Stack,
        state: &StackState,
        rhs: &[Vec<f64>],
        q: &[f64],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<&[f64]> {
        self.hqp.clear_levels();
        for k in 0..self.layout.levels.len() {
            self.load_level(k, model, data, stack, state, rhs, q)?;
            if let (Some(j), Some(l), Some(h)) = (self.jac.get(k), self.lo.get(k), self.hi.get(k)) {
                self.hqp.push_level(j, l, h)?;
            }
        }
        self.hqp.set_bounds(lo, hi)?;
        self.hqp.solve()?;
        for (s, r) in self.slacks.iter_mut().zip(self.hqp.reports()) {
            *s = r.slack_norm;
        }
        let states = self.hqp.row_states();
        for (i, t) in self.layout.inequalities.iter().enumerate() {
            let start = self.first_row.get(i).copied().unwrap_or(0);
            let rows = states.get(start..start + t.rows(model)).unwrap_or(&[]);
            let st = if rows
                .iter()
                .any(|s| matches!(s, RowState::BelowLower | RowState::AboveUpper))
            {
                InequalityState::Violated
            } else if rows
                .iter()
                .any(|s| matches!(s, RowState::AtLower | RowState::AtUpper))
            {
                InequalityState::Active
            } else {
                InequalityState::Inactive
            };
            if let Some(x) = self.states.get_mut(i) {
                *x = st;
            }
        }
        Ok(self.hqp.qdot())
    }

    /// Fills level k's Jacobian and bounds: the equality rows of its stack level
    /// (`lo = hi = rhs`), then the rows of its inequality tasks.
    #[allow(clippy::too_many_arguments)]
    fn load_level(
        &mut self,
        k: usize,
        model: &Model,
        data: &mut Data,
        stack: &Stack,
        state: &StackState,
        rhs: &[Vec<f64>],
        q: &[f64],
    ) -> Result<()> {
        let n = model.nv();
        let (Some(level), Some(jac), Some(lo), Some(hi)) = (
            self.layout.levels.get(k),
            self.jac.get_mut(k),
            self.lo.get_mut(k),
            self.hi.get_mut(k),
        ) else {
            return Ok(());
        };
        let mut row = 0;
        if let Some(tasks) = level.equality.and_then(|e| stack.levels().get(e)) {
            for &i in tasks {
                let (Some(j), Some(b)) = (state.jacobians.get(i), rhs.get(i)) else {
                    continue;
                };
                for r in 0..j.nrows() {
                    for c in 0..n {
                        if let Some(x) = jac.get_mut((row + r) * n + c) {
                            *x = j[(r, c)];
                        }
                    }
                    let v = b.get(r).copied().unwrap_or(0.0);
                    if let (Some(l), Some(h)) = (lo.get_mut(row + r), hi.get_mut(row + r)) {
                        (*l, *h) = (v, v);
                    }
                }
                row += j.nrows();
            }
        }
        for &i in &level.inequalities {
            if let Some(t) = self.layout.inequalities.get(i) {
                let mut out = LevelRows {
                    n,
                    jac,
                    lo,
                    hi,
                    row,
                };
                inequality_rows((i, t), model, data, q, &mut self.features, &mut out)?;
                row = out.row;
            }
        }
        Ok(())
    }

    /// Per level ‖w_k‖ of the last solve.
    ///
    /// ```
    /// # use nullspace::redundancy::hqp_tasks::{HqpLayout, HqpStep};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let s = ex1.stack().unwrap();
    /// assert_eq!(HqpStep::new(&ex1.model, s, &HqpLayout::of_stack(s), 1e-9).unwrap().slacks().len(), 2);
    /// ```
    pub fn slacks(&self) -> &[f64] {
        &self.slacks
    }

    /// Per inequality task: where its rows ended in the last solve.
    ///
    /// ```
    /// # use nullspace::redundancy::hqp_tasks::{HqpLayout, HqpStep};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let s = ex1.stack().unwrap();
    /// assert!(HqpStep::new(&ex1.model, s, &HqpLayout::of_stack(s), 1e-9).unwrap().states().is_empty());
    /// ```
    pub fn states(&self) -> &[InequalityState] {
        &self.states
    }

    /// The solver (its reports, row and box states).
    ///
    /// ```
    /// # use nullspace::redundancy::hqp_tasks::{HqpLayout, HqpStep};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let s = ex1.stack().unwrap();
    /// assert_eq!(HqpStep::new(&ex1.model, s, &HqpLayout::of_stack(s), 1e-9).unwrap().solver().dof(), 3);
    /// ```
    pub fn solver(&self) -> &HqpSolver {
        &self.hqp
    }

    /// The layout.
    ///
    /// ```
    /// # use nullspace::redundancy::hqp_tasks::{HqpLayout, HqpStep};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let s = ex1.stack().unwrap();
    /// assert_eq!(HqpStep::new(&ex1.model, s, &HqpLayout::of_stack(s), 1e-9).unwrap().layout().levels.len(), 2);
    /// ```
    pub fn layout(&self) -> &HqpLayout {
        &self.layout
    }
}

/// An inequality task's feature rows with their bounds (sized once).
#[derive(Debug, Clone)]
struct BoundedTask {
    rows: BoundedRows,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// A level's Jacobian (row-major, n columns) and bounds being filled from `row` on.
struct LevelRows<'a> {
    n: usize,
    jac: &'a mut [f64],
    lo: &'a mut [f64],
    hi: &'a mut [f64],
    row: usize,
}

impl LevelRows<'_> {
    /// Writes one row `b.lo ≤ a q̇ ≤ b.hi` and moves on.
    fn put(&mut self, a: &[f64], b: RowBounds) {
        let (n, r) = (self.n, self.row);
        if let Some(dst) = self.jac.get_mut(r * n..(r + 1) * n) {
            for (y, x) in dst.iter_mut().zip(a) {
                *y = *x;
            }
        }
        if let (Some(l), Some(h)) = (self.lo.get_mut(r), self.hi.get_mut(r)) {
            (*l, *h) = (b.lo, b.hi);
        }
        self.row += 1;
    }
}

/// The rows of one inequality task at q: its feature within its bounds (the joint
/// Jacobians of `data` must be those at q).
fn inequality_rows(
    (index, t): (usize, &InequalityTask),
    model: &Model,
    data: &mut Data,
    q: &[f64],
    features: &mut [BoundedTask],
    out: &mut LevelRows<'_>,
) -> Result<()> {
    if let Some(b) = features.get_mut(index) {
        b.rows
            .evaluate(model, data, q, &b.lower, &b.upper, t.gain)?;
        for r in 0..b.rows.rows() {
            if let Some((a, bounds)) = b.rows.row(r) {
                out.put(a, bounds);
            }
        }
    }
    Ok(())
}
