//! Holonomic constraints `h(q) = 0`: their value `h` (m), Jacobian `A = ∂h/∂q` (m×nv, in
//! generalized coordinates) and drift `Ȧq̇` (m), all exact — from the recursive kinematics
//! or from symbolic derivatives, never by finite differences. Along a motion,
//! `ḣ = A q̇` and `ḧ = A q̈ + Ȧq̇`, so a constrained motion keeps `A q̈ = −Ȧq̇`. On request
//! ([`ConstraintSet::evaluate_with_adot`]) also the matrix `Ȧ`, exactly. The outputs feed
//! [`crate::constrained::ConstrainedSolver`] as `A` and `γ = Ȧq̇`.
//!
//! # Kinds ([`ConstraintKind`])
//!
//! With `p` a point of a frame in world coordinates, `J_p` the linear rows of its
//! LOCAL_WORLD_ALIGNED Jacobian and `a_p = J̇_p q̇` its classical acceleration at `q̈ = 0`
//! (`a_p = a_f + α × r + ω × (ω × r)` from the frame's drift, `r = R_f point`):
//!
//! Every kind is a feature of [`crate::feature`] held at a reference, `h = f(q) − r`,
//! `A = J`, `Ȧq̇ = J̇q̇`, so that a quantity is written once for tasks, constraints and
//! inequality rows:
//!
//! | kind | rows | h | A | Ȧq̇ | feature |
//! |---|---|---|---|---|---|
//! | `PointOnLine` | 2 | `u_i·(p − p0)`, `u1, u2` unit, ⟂ the line and each other | `u_iᵀ J_p` | `u_i·a_p` | point along directions ([`crate::feature::projected`]) |
//! | `PointOnPlane` | 1 | `n̂·(p − p0)` | `n̂ᵀ J_p` | `n̂·a_p` | point along n̂ |
//! | `PointAtPosition` | 3 | `p − p0` | `J_p` | `a_p` | point along the world axes |
//! | `PointCoordinate` | 1 | `p_c − value` (the exam's "x = k") | row `c` of `J_p` | `a_p[c]` | point along `e_c` |
//! | `PointToPoint` | chosen of 3 | `(p_b − p_a)_c` | `(J_pb − J_pa)_c` | `(a_pb − a_pa)_c` | rows of a relative position ([`crate::feature::relative`]) |
//! | `Weld` | 6 | `[p_b − p_a − R_a p_o; vee((R − Rᵀ)/2)]` | see below | see below | relative pose ([`crate::feature::relative_pose`]) |
//! | `JointValue` | 1 | `q_i − value` | `e_iᵀ` | 0 | joint coordinate ([`crate::feature::joint`]) |
//! | `Linear` | 1 | `a·q − b` | `aᵀ` | 0 | linear map ([`crate::feature::linear`]) |
//! | `Formula` | 1 | `f(q)` | `∇f` | `q̇ᵀ ∇²f q̇` | formula ([`crate::feature::formula`]) |
//! | `Feature` | its dimension | `f − r` | `J` | `J̇q̇` | any vector feature |
//!
//! A point along directions on a model of one-DoF joints with q = θ writes its rows straight
//! from the joint axes (the point feature's fast path), so that such a set needs the forward
//! kinematics and drifts only, not the joint Jacobian columns. On models with multi-DoF
//! joints see [`floating`].
//!
//! # The weld's orientation rows
//!
//! With the frames' rotations `R_a`, `R_b` and the wanted relative rotation `R_o`
//! (`a_from_b = (R_o, p_o)` when welded), the relative rotation error is
//! `R = R_aᵀ R_b R_oᵀ` (the identity when welded) and `h = vee((R − Rᵀ)/2)` (`= sin θ · axis`
//! of `R`). Since `Ṙ_x = [ω_x]× R_x` (world axes),
//!
//! ```text
//! Ṙ = R_aᵀ [ω_b − ω_a]× R_b R_oᵀ = [w]× R,        w = R_aᵀ (ω_b − ω_a),
//! ```
//!
//! and with the identity `[w]× M + Mᵀ [w]× = [(tr(M) I − M) w]×` (for any 3×3 `M`),
//! `ḣ = vee((Ṙ − Ṙᵀ)/2) = G w` with `G = ½ (tr(R) I − R)`. Hence
//!
//! ```text
//! A_rot  = G R_aᵀ (J_ω,b − J_ω,a)
//! Ȧq̇_rot = Ġ w + G ẇ,   Ġ = ½ (tr(Ṙ) I − Ṙ),
//!          ẇ|q̈=0 = R_aᵀ (α_b − α_a − ω_a × (ω_b − ω_a))
//! ```
//!
//! (`ẇ` from `d/dt R_aᵀ = −R_aᵀ [ω_a]×`; `α` the angular drifts). `G = I` when welded; it is
//! singular only at a relative rotation of π, far from the weld. The position rows are a
//! relative position between the origin of `b` and the point `p_o` of `a`; both are written
//! in [`crate::feature::relative_pose`].
//! (Equivalent formulations: Siciliano et al., *Robotics: Modelling, Planning and Control*,
//! 2009, §3.7.3 on the angle–axis orientation error; Featherstone 2008, §8.3 on loop-closure
//! constraints.)
//!
//! # Formulas
//!
//! A [`ConstraintKind::Formula`] is an expression ([`crate::expr`]) over the generalized
//! coordinates — `q1 … qn` (1-based) or their names [`Model::coordinate_names`]; the
//! 1-based aliases win a clash — and the named parameters (the model's, or those given to
//! [`ConstraintSet::with_parameters`]), e.g. `q2*cos(q1) - k`. The parameters are replaced by
//! their values when the set is built; the gradient and the Hessian are differentiated
//! symbolically once and compiled, so that `A = ∇f` and
//! `Ȧq̇ = Σ_ij ∂²f/∂q_i∂q_j q̇_i q̇_j` are exact and evaluated without allocating.
//! The product rule makes those derivatives grow fast (a product of n factors has a
//! gradient of n² and a Hessian of n³ nodes), so their formation shares a budget of
//! [`MAX_FORMULA_WORK`] nodes built or copied; a formula beyond it is refused when the set is
//! built, instead of taking minutes.

pub mod floating;

use crate::data::Data;
use crate::feature::formula::Formula;
use crate::feature::joint::Joint;
use crate::feature::linear::Linear;
use crate::feature::point::Point;
use crate::feature::projected::{Projected, Selection};
use crate::feature::relative::RelativePosition;
use crate::feature::relative_pose::RelativePose;
use crate::feature::{Feature, FeatureKind, FeatureSpec};
use crate::kinematics;
use crate::model::Model;
use crate::spatial::Transform;
use crate::{Error, Result};
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::collections::BTreeMap;
use std::ops::Range;

/// The work allowed to form a formula's symbolic gradient and Hessian, in nodes built or
/// copied (see [`crate::expr::Expr::derivative_within`]): about 0.1 s (2 s in a debug build). A product of
/// 100 factors of two coordinates fits (7·10⁵); one of 200 (600 bytes, 16 s before this
/// bound) is refused at once, with this limit in the message.
///
/// ```
/// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet, MAX_FORMULA_WORK};
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let set = |expression: String| {
///     let c = Constraint::new("f", ConstraintKind::Formula { expression });
///     ConstraintSet::new(&model, vec![c])
/// };
/// assert!(set(vec!["sin(q1)*q2"; 20].join("*")).is_ok());
/// let err = set(vec!["q1*q2"; 100].join("*")).unwrap_err().to_string(); // 200 factors
/// assert!(err.contains(&MAX_FORMULA_WORK.to_string()), "{err}");
/// ```
pub const MAX_FORMULA_WORK: usize = 1_000_000;

/// What a constraint holds. Frames are named; everything is checked by
/// [`ConstraintSet::new`]. Points are in the frame's coordinates, positions and directions
/// in world coordinates, m. The rows, h, A and Ȧq̇ of each kind are in the
/// [module docs](self).
///
/// # Examples
///
/// One constraint of each kind on the UR5, all but the loop satisfied at `q`:
///
/// ```
/// use nalgebra::Vector3;
/// use nullspace::constraints::{Constraint, ConstraintKind::*, ConstraintSet};
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("ur5").unwrap();
/// let mut data = Data::new(&model);
/// let q = [0.1, -0.8, 1.2, 0.3, -0.4, 0.9];
/// kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
/// let placement = |name| kinematics::frame_placement(&model, &data, model.frame_id(name).unwrap()).unwrap();
/// let (base, tool) = (placement("base_link"), placement("tool0"));
/// let (p, o) = (tool.translation, Vector3::zeros());
/// let f = || "tool0".to_string();
/// let kinds = vec![
///     PointOnLine { frame: f(), point: o, line_point: p, direction: Vector3::z() },
///     PointOnPlane { frame: f(), point: o, plane_point: p, normal: Vector3::new(1.0, 1.0, 0.0) },
///     PointAtPosition { frame: f(), point: o, position: p },
///     PointCoordinate { frame: f(), point: o, component: 2, value: p.z },
///     PointToPoint { frame_a: "forearm_link".into(), point_a: o, frame_b: f(), point_b: o, components: vec![0, 1] },
///     Weld { frame_a: "base_link".into(), frame_b: f(), offset: base.inverse() * tool },
///     JointValue { coordinate: 0, value: 0.1 },
///     Linear { coefficients: vec![1.0, 1.0, 0.0, 0.0, 0.0, 0.0], value: -0.7 },
///     Formula { expression: "q2 + q3 - 0.4".into() },
/// ];
/// let constraints = kinds.into_iter().enumerate().map(|(i, k)| Constraint::new(format!("c{i}"), k)).collect();
/// let mut set = ConstraintSet::new(&model, constraints).unwrap();
/// assert_eq!(set.dim(), 2 + 1 + 3 + 1 + 2 + 6 + 1 + 1 + 1);
/// set.evaluate(&model, &mut data, &q, &[0.0; 6]).unwrap();
/// for i in [0, 1, 2, 3, 5, 6, 7, 8] {
///     assert!(set.rows(i).unwrap().all(|r| set.h()[r].abs() < 1e-12), "c{i}");
/// }
/// assert!(set.rows(4).unwrap().any(|r| set.h()[r].abs() > 1e-3)); // the tool is not on the forearm
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum ConstraintKind {
    /// A point of a frame on the line through `line_point` along `direction` (2 rows).
    PointOnLine {
        /// The frame.
        frame: String,
        /// The point, in the frame's coordinates.
        point: Vector3<f64>,
        /// A point of the line, world.
        line_point: Vector3<f64>,
        /// The line's direction, world (any non-zero length).
        direction: Vector3<f64>,
    },
    /// A point of a frame on the plane through `plane_point` with normal `normal` (1 row,
    /// the signed distance).
    PointOnPlane {
        /// The frame.
        frame: String,
        /// The point, in the frame's coordinates.
        point: Vector3<f64>,
        /// A point of the plane, world.
        plane_point: Vector3<f64>,
        /// The plane's normal, world (any non-zero length).
        normal: Vector3<f64>,
    },
    /// A point of a frame held at a fixed world position (3 rows: x, y, z).
    PointAtPosition {
        /// The frame.
        frame: String,
        /// The point, in the frame's coordinates.
        point: Vector3<f64>,
        /// The position, world.
        position: Vector3<f64>,
    },
    /// One world coordinate of a point of a frame equals a value (1 row), e.g. the exam's
    /// end-effector on `x = k`.
    PointCoordinate {
        /// The frame.
        frame: String,
        /// The point, in the frame's coordinates.
        point: Vector3<f64>,
        /// 0 = x, 1 = y, 2 = z.
        component: usize,
        /// The value, m.
        value: f64,
    },
    /// A point of frame `frame_b` held to a point of frame `frame_a` (a closed loop): the
    /// chosen world components of `p_b − p_a`.
    PointToPoint {
        /// The first frame.
        frame_a: String,
        /// The point on it, in its coordinates.
        point_a: Vector3<f64>,
        /// The second frame.
        frame_b: String,
        /// The point on it, in its coordinates.
        point_b: Vector3<f64>,
        /// World components (0 = x, 1 = y, 2 = z), each at most once.
        components: Vec<usize>,
    },
    /// Frame `frame_b` welded to frame `frame_a` with `a_from_b = offset` (6 rows: position
    /// difference in world axes, then the orientation error of the module docs).
    Weld {
        /// The first frame.
        frame_a: String,
        /// The second frame.
        frame_b: String,
        /// The placement of `b` in `a` when welded.
        offset: Transform,
    },
    /// A generalized coordinate equals a value (1 row).
    JointValue {
        /// Index into q (0-based).
        coordinate: usize,
        /// The value, rad or m.
        value: f64,
    },
    /// A linear coupling `coefficients · q = value` (1 row).
    Linear {
        /// One coefficient per generalized coordinate.
        coefficients: Vec<f64>,
        /// The right-hand side.
        value: f64,
    },
    /// A user formula `f(q) = 0` over the coordinates and named parameters (1 row).
    Formula {
        /// The expression text, e.g. `q2*cos(q1) - k`.
        expression: String,
    },
    /// Any vector feature of [`crate::feature`] held at a reference: `h = f(q) − reference`,
    /// `A = J`, `Ȧq̇ = J̇q̇` (e.g. the relative position of two frames). Orientation and pose
    /// features are refused (use a weld).
    Feature {
        /// The feature, in its data form (resolved with the set's parameters).
        feature: FeatureSpec,
        /// The value held, one entry per row (zeros for "held at zero").
        reference: Vec<f64>,
    },
}

/// A named constraint.
///
/// # Examples
///
/// ```
/// use nullspace::constraints::{Constraint, ConstraintKind};
/// let c = Constraint::new("fixed_q1", ConstraintKind::JointValue { coordinate: 0, value: 0.0 });
/// assert_eq!(c.name, "fixed_q1");
/// assert!(matches!(c.kind, ConstraintKind::JointValue { .. }));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Unique name in its set; row labels start with it.
    pub name: String,
    /// What it holds.
    pub kind: ConstraintKind,
}

impl Constraint {
    /// A constraint named `name` holding `kind`.
    ///
    /// ```
    /// use nullspace::constraints::{Constraint, ConstraintKind};
    /// let c = Constraint::new("sum", ConstraintKind::Linear { coefficients: vec![1.0, 1.0], value: 0.5 });
    /// assert_eq!(c.name, "sum");
    /// ```
    pub fn new(name: impl Into<String>, kind: ConstraintKind) -> Self {
        Constraint {
            name: name.into(),
            kind,
        }
    }
}

/// A block of rows: `h = f(q) − reference` of one feature ([`crate::feature`]), with its
/// value's workspace. Every constraint kind resolves to one.
#[derive(Debug, Clone)]
struct Block {
    feature: FeatureKind,
    reference: crate::feature::Target,
    value: Vec<f64>,
}

impl Block {
    fn new(feature: FeatureKind, reference: Vec<f64>) -> Self {
        let m = feature.dim();
        Block {
            feature,
            reference: crate::feature::Target {
                vector: reference,
                rotation: None,
            },
            value: vec![0.0; m],
        }
    }

    fn rows(&self) -> usize {
        self.value.len()
    }

    fn needs_kinematics(&self) -> bool {
        self.feature.needs().kinematics
    }

    /// True when the rows come from frame Jacobians (the joint columns of the kinematics);
    /// a single point along directions with q = θ is written straight from the joint axes.
    fn needs_joint_columns(&self, model: &Model) -> bool {
        match &self.feature {
            FeatureKind::Projected(p) => p.needs_joint_columns(model),
            f => f.needs().kinematics,
        }
    }
}

/// A set of constraints built once against a model, with its workspace: [`evaluate`]
/// fills `h`, `A` and `Ȧq̇` without allocating.
///
/// [`evaluate`]: ConstraintSet::evaluate
///
/// ```
/// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
/// use nullspace::{builtin, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let formula = ConstraintKind::Formula { expression: "q2*cos(q1) - k".into() };
/// let mut set = ConstraintSet::new(&model, vec![Constraint::new("line", formula)]).unwrap();
/// set.evaluate(&model, &mut data, &[0.0, 1.0], &[0.5, 0.0]).unwrap();
/// assert!((set.h()[0] - (1.0 - 0.8)).abs() < 1e-15); // k = 0.8
/// assert_eq!(set.jacobian()[(0, 1)], 1.0);
/// assert!((set.adot_qdot()[0] + 0.25).abs() < 1e-15); // −q2 cos q1 q̇1²
/// ```
#[derive(Debug, Clone)]
pub struct ConstraintSet {
    constraints: Vec<Constraint>,
    /// Blocks in row order, with their first row.
    blocks: Vec<(usize, Block)>,
    /// Rows of each constraint.
    ranges: Vec<Range<usize>>,
    labels: Vec<String>,
    nv: usize,
    needs_kinematics: bool,
    needs_joint_columns: bool,
    h: Vec<f64>,
    a: DMatrix<f64>,
    drift: Vec<f64>,
    adot: DMatrix<f64>,
}

/// An inconsistent combination (two constraints of one name), naming the constraint.
fn invalid(name: &str, message: impl Into<String>) -> Error {
    Error::InvalidArgument {
        what: format!("constraint '{name}'"),
        message: message.into(),
    }
}

/// A value outside its domain (a zero direction, a rotation that is not one, indices past
/// the end), naming the constraint.
fn out_of_range(name: &str, message: impl Into<String>) -> Error {
    Error::OutOfRange {
        what: format!("constraint '{name}'"),
        message: message.into(),
    }
}

fn check_point(name: &str, what: &str, v: &Vector3<f64>) -> Result<()> {
    crate::error::check_finite(&format!("constraint '{name}' {what}"), v.as_slice())
}

/// The unit vector along `v`, or an error naming `what` when `v` is (nearly) zero.
fn unit(name: &str, what: &str, v: &Vector3<f64>) -> Result<Vector3<f64>> {
    check_point(name, what, v)?;
    let n = v.norm();
    if n < 1e-12 {
        return Err(out_of_range(name, format!("the {what} is zero")));
    }
    Ok(v / n)
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl ConstraintSet {
    /// Checks the constraints against `model` (frames exist, sizes, indices, finite
    /// values, non-zero directions, formulas parse and use known names) and prepares the
    /// workspace. Formulas use the model's parameters.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] for an unknown frame or formula name, [`Error::Dimension`] for
    /// a bad size, [`Error::NonFinite`] for a number that is not finite,
    /// [`Error::OutOfRange`] for a bad index, component, direction or rotation,
    /// [`Error::Unsupported`] for a joint value, linear map or formula over the entries of
    /// a multi-DoF joint, [`Error::InvalidArgument`] for a duplicate name, [`Error::Parse`]
    /// for a formula that does not parse.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("rp-line").unwrap();
    /// let mut data = Data::new(&model);
    /// // the exam's end-effector on the line x = k = 0.8: h = q2 cos q1 − 0.8
    /// let on_line = ConstraintKind::PointCoordinate { frame: "ee".into(), point: Vector3::zeros(), component: 0, value: 0.8 };
    /// let mut set = ConstraintSet::new(&model, vec![Constraint::new("x_k", on_line)]).unwrap();
    /// assert_eq!((set.dim(), set.nv(), set.constraints().len()), (1, 2, 1));
    /// assert_eq!(set.rows(0), Some(0..1));
    /// assert_eq!(set.row_labels(), &["x_k".to_string()]);
    /// assert!(set.needs_kinematics());
    /// let bad = ConstraintKind::PointOnPlane { frame: "ee".into(), point: Vector3::zeros(), plane_point: Vector3::zeros(), normal: Vector3::zeros() };
    /// assert!(ConstraintSet::new(&model, vec![Constraint::new("p", bad)]).is_err()); // zero normal
    /// ```
    pub fn new(model: &Model, constraints: Vec<Constraint>) -> Result<Self> {
        Self::with_parameters(model, constraints, model.parameters())
    }

    /// As [`ConstraintSet::new`], with the named parameters of the formulas taken from
    /// `parameters` instead of the model's.
    ///
    /// # Errors
    ///
    /// As [`ConstraintSet::new`].
    ///
    /// ```
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("rp-line").unwrap();
    /// let params = [("k".to_string(), 1.5)].into_iter().collect();
    /// let f = ConstraintKind::Formula { expression: "q2*cos(q1) - k".into() };
    /// let mut set = ConstraintSet::with_parameters(&model, vec![Constraint::new("line", f)], &params).unwrap();
    /// set.evaluate(&model, &mut Data::new(&model), &[0.0, 1.0], &[0.0, 0.0]).unwrap();
    /// assert_eq!(set.h()[0], -0.5); // k = 1.5, not the model's 0.8
    /// assert!(!set.needs_kinematics());
    /// ```
    pub fn with_parameters(
        model: &Model,
        constraints: Vec<Constraint>,
        parameters: &BTreeMap<String, f64>,
    ) -> Result<Self> {
        let mut blocks = Vec::new();
        let mut ranges = Vec::new();
        let mut labels = Vec::new();
        let mut row = 0;
        for (i, c) in constraints.iter().enumerate() {
            if constraints[..i].iter().any(|o| o.name == c.name) {
                return Err(invalid(&c.name, "two constraints have this name"));
            }
            let start = row;
            let (block, block_labels) = resolve(model, c, parameters)?;
            labels.extend(block_labels.into_iter().map(|l| match l {
                Some(l) => format!("{}.{l}", c.name),
                None => c.name.clone(),
            }));
            row += block.rows();
            blocks.push((start, block));
            ranges.push(start..row);
        }
        let nv = model.nv();
        let needs_kinematics = blocks.iter().any(|(_, b)| b.needs_kinematics());
        let needs_joint_columns = blocks.iter().any(|(_, b)| b.needs_joint_columns(model));
        Ok(ConstraintSet {
            constraints,
            blocks,
            ranges,
            labels,
            nv,
            needs_kinematics,
            needs_joint_columns,
            h: vec![0.0; row],
            a: DMatrix::zeros(row, nv),
            drift: vec![0.0; row],
            adot: DMatrix::zeros(row, nv),
        })
    }

    /// True when [`ConstraintSet::evaluate`] runs the kinematics (frame constraints): the
    /// placements of `data` are then those of its q.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let at = ConstraintKind::PointAtPosition { frame: "ee".into(), point: Vector3::zeros(), position: Vector3::x() };
    /// let q1 = ConstraintKind::JointValue { coordinate: 0, value: 0.0 };
    /// let set = ConstraintSet::new(&model, vec![Constraint::new("pin", at), Constraint::new("q1", q1)]).unwrap();
    /// assert!(set.needs_kinematics()); // "pin" needs the end-effector's placement
    /// ```
    pub fn needs_kinematics(&self) -> bool {
        self.needs_kinematics
    }

    /// Number of rows m (the sum of the constraints' dimensions).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let at = ConstraintKind::PointAtPosition { frame: "ee".into(), point: Vector3::zeros(), position: Vector3::x() };
    /// let q1 = ConstraintKind::JointValue { coordinate: 0, value: 0.0 };
    /// let set = ConstraintSet::new(&model, vec![Constraint::new("pin", at), Constraint::new("q1", q1)]).unwrap();
    /// assert_eq!(set.dim(), 3 + 1);
    /// ```
    pub fn dim(&self) -> usize {
        self.h.len()
    }

    /// Number of generalized velocities of the model the set was built for.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let at = ConstraintKind::PointAtPosition { frame: "ee".into(), point: Vector3::zeros(), position: Vector3::x() };
    /// let q1 = ConstraintKind::JointValue { coordinate: 0, value: 0.0 };
    /// let set = ConstraintSet::new(&model, vec![Constraint::new("pin", at), Constraint::new("q1", q1)]).unwrap();
    /// assert_eq!(set.nv(), 2);
    /// ```
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// The constraints, in row order.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let at = ConstraintKind::PointAtPosition { frame: "ee".into(), point: Vector3::zeros(), position: Vector3::x() };
    /// let q1 = ConstraintKind::JointValue { coordinate: 0, value: 0.0 };
    /// let set = ConstraintSet::new(&model, vec![Constraint::new("pin", at), Constraint::new("q1", q1)]).unwrap();
    /// assert_eq!(set.constraints()[1].name, "q1");
    /// ```
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// The rows of constraint `i` (in the order given); `None` past the last constraint.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let at = ConstraintKind::PointAtPosition { frame: "ee".into(), point: Vector3::zeros(), position: Vector3::x() };
    /// let q1 = ConstraintKind::JointValue { coordinate: 0, value: 0.0 };
    /// let set = ConstraintSet::new(&model, vec![Constraint::new("pin", at), Constraint::new("q1", q1)]).unwrap();
    /// assert_eq!((set.rows(0), set.rows(1), set.rows(2)), (Some(0..3), Some(3..4), None));
    /// ```
    pub fn rows(&self, i: usize) -> Option<Range<usize>> {
        self.ranges.get(i).cloned()
    }

    /// One label per row: the constraint's name, and for constraints of several rows a
    /// suffix (`.x`, `.y`, `.z` for world components, `.rx`, `.ry`, `.rz` for orientation
    /// rows, `.1`, `.2` for the two rows of a line).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let at = ConstraintKind::PointAtPosition { frame: "ee".into(), point: Vector3::zeros(), position: Vector3::x() };
    /// let set = ConstraintSet::new(&model, vec![Constraint::new("pin", at)]).unwrap();
    /// assert_eq!(set.row_labels(), &["pin.x", "pin.y", "pin.z"]);
    /// ```
    pub fn row_labels(&self) -> &[String] {
        &self.labels
    }

    /// `h(q)` of the last [`ConstraintSet::evaluate`], length m.
    pub fn h(&self) -> &[f64] {
        &self.h
    }

    /// `A = ∂h/∂q` of the last evaluation, m×nv.
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// `Ȧq̇` of the last evaluation, length m.
    pub fn adot_qdot(&self) -> &[f64] {
        &self.drift
    }

    /// `Ȧ = dA/dt` of the last [`ConstraintSet::evaluate_with_adot`], m×nv (zeros before).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let at = ConstraintKind::PointAtPosition { frame: "ee".into(), point: Vector3::zeros(), position: Vector3::x() };
    /// let q1 = ConstraintKind::JointValue { coordinate: 0, value: 0.0 };
    /// let set = ConstraintSet::new(&model, vec![Constraint::new("pin", at), Constraint::new("q1", q1)]).unwrap();
    /// assert_eq!(set.adot().shape(), (4, 2));
    /// ```
    pub fn adot(&self) -> &DMatrix<f64> {
        &self.adot
    }

    /// Fills `h`, `A` and `Ȧq̇` at `(q, v)`. Runs the kinematics on `data` when a
    /// constraint needs it. Does not allocate. A formula whose value or derivatives are not
    /// finite at `q` (e.g. `sqrt` of a negative number) is an error.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] / [`Error::NonFinite`] for `q` or `v` of the wrong length or not
    /// finite; [`crate::error::NumericError::Overflow`] for a row that is not finite at `q`
    /// (a formula's `sqrt` of a negative number).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("rp-line").unwrap();
    /// let mut data = Data::new(&model);
    /// // the exam's end-effector on the line x = k = 0.8: h = q2 cos q1 − 0.8
    /// let on_line = ConstraintKind::PointCoordinate { frame: "ee".into(), point: Vector3::zeros(), component: 0, value: 0.8 };
    /// let mut set = ConstraintSet::new(&model, vec![Constraint::new("x_k", on_line)]).unwrap();
    /// let (q, v) = ([0.3, 1.0], [0.5, 0.2]);
    /// set.evaluate(&model, &mut data, &q, &v).unwrap();
    /// assert!((set.h()[0] - (q[1] * q[0].cos() - 0.8)).abs() < 1e-15);
    /// let a = set.jacobian(); // A = (−q2 sin q1, cos q1)
    /// assert!((a[(0, 0)] + q[1] * q[0].sin()).abs() < 1e-15 && (a[(0, 1)] - q[0].cos()).abs() < 1e-15);
    /// // Ȧq̇ = −q2 cos q1 q̇1² − 2 sin q1 q̇1 q̇2
    /// let expected = -q[1] * q[0].cos() * v[0] * v[0] - 2.0 * q[0].sin() * v[0] * v[1];
    /// assert!((set.adot_qdot()[0] - expected).abs() < 1e-14);
    /// ```
    pub fn evaluate(&mut self, model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
        data.check_model(model)?;
        self.run(model, data, q, v, false)
    }

    /// As [`ConstraintSet::evaluate`], and also the matrix `Ȧ` ([`ConstraintSet::adot`]),
    /// exactly: from the Jacobians' time variations for the kinematic kinds (see
    /// [`kinematics::point_jacobian_time_variation`]; for the weld's orientation rows
    /// `Ȧ = Ṁ ΔJ_ω + M ΔJ̇_ω` with `M = G R_aᵀ`, `Ṁ = Ġ R_aᵀ − G R_aᵀ [ω_a]×`), and
    /// `Ȧ_j = Σ_i ∂²f/∂q_i∂q_j q̇_i` for formulas. `Ȧ q̇` equals `Ȧq̇`. Does not allocate.
    ///
    /// # Errors
    ///
    /// As [`ConstraintSet::evaluate`].
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("rp-line").unwrap();
    /// let mut data = Data::new(&model);
    /// // the exam's end-effector on the line x = k = 0.8: h = q2 cos q1 − 0.8
    /// let on_line = ConstraintKind::PointCoordinate { frame: "ee".into(), point: Vector3::zeros(), component: 0, value: 0.8 };
    /// let mut set = ConstraintSet::new(&model, vec![Constraint::new("x_k", on_line)]).unwrap();
    /// let (q, v) = ([0.3, 1.0], [0.5, 0.2]);
    /// assert_eq!(set.adot()[(0, 0)], 0.0); // zeros before the first evaluate_with_adot
    /// set.evaluate_with_adot(&model, &mut data, &q, &v).unwrap();
    /// let adot_v = set.adot() * nalgebra::DVector::from_column_slice(&v);
    /// assert!((adot_v[0] - set.adot_qdot()[0]).abs() < 1e-14);
    /// ```
    pub fn evaluate_with_adot(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: &[f64],
    ) -> Result<()> {
        data.check_model(model)?;
        self.run(model, data, q, v, true)
    }

    /// The one block of a set made of a single point of a frame seen along directions
    /// (`PointAtPosition`, `PointOnPlane`, `PointOnLine`, `PointCoordinate`, or such a
    /// feature): its frame, point (frame coordinates), directions, origin and reference.
    /// `None` for any other set ([`crate::constrained::ConstrainedSolver::forward_dynamics`]
    /// then takes the general path).
    pub(crate) fn single_point(&self) -> Option<SinglePoint<'_>> {
        let [(0, block)] = self.blocks.as_slice() else {
            return None;
        };
        let FeatureKind::Projected(p) = &block.feature else {
            return None;
        };
        match (&*p.inner, &p.selection) {
            (FeatureKind::Point(point), Selection::Directions { directions, origin })
                if directions.len() == self.h.len() =>
            {
                Some(SinglePoint {
                    frame: point.frame,
                    point: point.point,
                    directions,
                    origin: *origin,
                    reference: &block.reference.vector,
                })
            }
            _ => None,
        }
    }

    /// `h`, `A` and `Ȧq̇` to be written by a fused evaluation (A is cleared first).
    pub(crate) fn rows_mut(&mut self) -> (&mut [f64], &mut DMatrix<f64>, &mut [f64]) {
        self.a.fill(0.0);
        (&mut self.h, &mut self.a, &mut self.drift)
    }

    fn run(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: &[f64],
        adot: bool,
    ) -> Result<()> {
        if model.nv() != self.nv {
            return Err(Error::Dimension {
                what: "model velocities for this constraint set".into(),
                expected: self.nv,
                got: model.nv(),
            });
        }
        crate::error::check_vector("q", q, model.nq())?;
        crate::error::check_vector("v", v, model.nv())?;
        if self.needs_joint_columns {
            kinematics::compute_jacobians_velocities_and_drift(model, data, q, v)?;
        } else if self.needs_kinematics {
            kinematics::compute_velocities_and_drift(model, data, q, v)?;
        }
        self.a.fill(0.0);
        for (row, block) in &mut self.blocks {
            let rows = Rows {
                first: *row,
                h: &mut self.h,
                a: &mut self.a,
            };
            fill_value_and_jacobian(block, rows, model, data, q)?;
        }
        if adot {
            self.adot.fill(0.0);
        }
        let state = State { q, v };
        for (row, block) in &mut self.blocks {
            let rows = Rows {
                first: *row,
                h: &mut self.drift,
                a: &mut self.adot,
            };
            fill_rates(block, rows, adot, model, data, state)?;
        }
        for (r, label) in self.labels.iter().enumerate() {
            let finite = self.h[r].is_finite()
                && self.drift[r].is_finite()
                && self.a.row(r).iter().all(|x| x.is_finite())
                && (!adot || self.adot.row(r).iter().all(|x| x.is_finite()));
            if !finite {
                return Err(Error::Numeric(crate::error::NumericError::Overflow {
                    what: format!("constraint row '{label}'"),
                    index: r,
                    value: self.h[r],
                    message: "h, A, Ȧ or Ȧq̇ is not finite at this state".into(),
                }));
            }
        }
        Ok(())
    }
}

/// A set made of one point of a frame along directions ([`ConstraintSet::single_point`]):
/// rows `h_r = d_r · (p − origin) − reference_r`.
pub(crate) struct SinglePoint<'a> {
    pub frame: crate::model::FrameId,
    pub point: Vector3<f64>,
    pub directions: &'a [Vector3<f64>],
    pub origin: Vector3<f64>,
    pub reference: &'a [f64],
}

/// The two unit normals of a line of unit direction `d` whose rows a point-on-line
/// constraint holds at zero: the coordinate axis least aligned with d, made orthogonal to it
/// (`u1`), and `u2 = d × u1`.
#[doc(hidden)]
pub fn line_normals(d: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let u1 = d.cross(&Vector3::ith(d.iamin(), 1.0)).normalize();
    let u2 = d.cross(&u1);
    [u1, u2]
}

/// A constraint's block and its row labels (a suffix per row, or none for one row).
type Resolved = (Block, Vec<Option<String>>);

/// The block of one constraint, with its row labels: every kind is a feature
/// ([`crate::feature`]) held at a reference, `h = f(q) − r`.
fn resolve(model: &Model, c: &Constraint, parameters: &BTreeMap<String, f64>) -> Result<Resolved> {
    let name = c.name.as_str();
    let point = |frame: &str, p: &Vector3<f64>| frame_point(model, name, frame, p);
    let single =
        |feature: FeatureKind, reference: Vec<f64>| (Block::new(feature, reference), vec![None]);
    Ok(match &c.kind {
        ConstraintKind::PointOnLine {
            frame,
            point: p,
            line_point,
            direction,
        } => {
            check_point(name, "line point", line_point)?;
            let [u1, u2] = line_normals(&unit(name, "line direction", direction)?);
            let f = along(model, point(frame, p)?, vec![u1, u2], *line_point);
            let labels = vec![Some("1".into()), Some("2".into())];
            (Block::new(f, vec![0.0; 2]), labels)
        }
        ConstraintKind::PointOnPlane {
            frame,
            point: p,
            plane_point,
            normal,
        } => {
            check_point(name, "plane point", plane_point)?;
            let n = unit(name, "plane normal", normal)?;
            single(
                along(model, point(frame, p)?, vec![n], *plane_point),
                vec![0.0],
            )
        }
        ConstraintKind::PointAtPosition {
            frame,
            point: p,
            position,
        } => {
            check_point(name, "position", position)?;
            let f = along(
                model,
                point(frame, p)?,
                (0..3).map(unit_axis).collect(),
                *position,
            );
            (Block::new(f, vec![0.0; 3]), axes(&[0, 1, 2]))
        }
        ConstraintKind::PointCoordinate {
            frame,
            point: p,
            component,
            value,
        } => {
            let b = point(frame, p)?;
            check_components(name, &[*component])?;
            check_scalar(name, "value", *value)?;
            let e = unit_axis(*component);
            single(along(model, b, vec![e], e * *value), vec![0.0])
        }
        ConstraintKind::PointToPoint {
            frame_a,
            point_a,
            frame_b,
            point_b,
            components,
        } => {
            let (a, b) = (point(frame_a, point_a)?, point(frame_b, point_b)?);
            check_components(name, components)?;
            let rel = FeatureKind::RelativePosition(RelativePosition { a: b, b: a });
            let f = FeatureKind::Projected(Projected::new(
                model,
                rel,
                Selection::Rows(components.clone()),
            ));
            (Block::new(f, vec![0.0; components.len()]), axes(components))
        }
        ConstraintKind::Weld {
            frame_a,
            frame_b,
            offset,
        } => weld_block(model, name, frame_a, frame_b, offset)?,
        ConstraintKind::JointValue { coordinate, value } => {
            let f = joint_value_feature(model, name, *coordinate, *value)?;
            single(f, vec![*value])
        }
        ConstraintKind::Linear {
            coefficients,
            value,
        } => single(
            linear_feature(model, name, coefficients, *value)?,
            vec![*value],
        ),
        ConstraintKind::Feature { feature, reference } => {
            feature_block(model, name, feature, reference, parameters)?
        }
        ConstraintKind::Formula { expression } => single(
            FeatureKind::Formula(Box::new(Formula::new(model, name, expression, parameters)?)),
            vec![0.0],
        ),
    })
}

/// A constraint's point on a frame, checked finite.
fn frame_point(model: &Model, name: &str, frame: &str, p: &Vector3<f64>) -> Result<Point> {
    check_point(name, "point", p)?;
    Ok(Point::new(model, model.frame_id(frame)?, *p))
}

/// The rows `d_k · (p − origin)` of a point: a point feature along directions.
fn along(
    model: &Model,
    p: Point,
    directions: Vec<Vector3<f64>>,
    origin: Vector3<f64>,
) -> FeatureKind {
    let selection = Selection::Directions { directions, origin };
    FeatureKind::Projected(Projected::new(model, FeatureKind::Point(p), selection))
}

/// The world axes' labels of `components`.
fn axes(components: &[usize]) -> Vec<Option<String>> {
    components
        .iter()
        .map(|&k| Some(AXES[k].to_string()))
        .collect()
}

/// The unit vector along world axis `k`.
fn unit_axis(k: usize) -> Vector3<f64> {
    Vector3::ith(k, 1.0)
}

/// The feature of a joint-value constraint: the coordinate q[coordinate].
fn joint_value_feature(
    model: &Model,
    name: &str,
    coordinate: usize,
    value: f64,
) -> Result<FeatureKind> {
    if coordinate >= model.nq() {
        return Err(Error::OutOfRange {
            what: format!("constraint '{name}'"),
            message: format!(
                "coordinate index {coordinate} is out of range (nq = {}, indices from 0)",
                model.nq()
            ),
        });
    }
    check_scalar(name, "value", value)?;
    // the joint feature indexes v on a model with a multi-DoF joint (q = v otherwise)
    let column = crate::feature::columns::require_column(
        model,
        &format!("constraint '{name}'"),
        coordinate,
    )?;
    Ok(FeatureKind::Joint(Joint {
        coordinates: vec![column],
    }))
}

/// The weld: frame b's origin at `offset`'s translation in frame a, and their relative
/// orientation `offset`'s rotation ([`crate::feature::relative_pose`]).
fn weld_block(
    model: &Model,
    name: &str,
    frame_a: &str,
    frame_b: &str,
    offset: &Transform,
) -> Result<Resolved> {
    check_point(name, "offset translation", &offset.translation)?;
    let r = &offset.rotation;
    if !r.iter().all(|x| x.is_finite())
        || (r.transpose() * r - Matrix3::identity()).amax() > 1e-9
        || r.determinant() < 0.0
    {
        return Err(out_of_range(
            name,
            "the offset rotation is not a rotation matrix",
        ));
    }
    let (a, b) = (model.frame_id(frame_a)?, model.frame_id(frame_b)?);
    let weld = RelativePose::new(model, a, b, offset);
    let mut labels = axes(&[0, 1, 2]);
    labels.extend(["rx", "ry", "rz"].iter().map(|s| Some(s.to_string())));
    Ok((
        Block::new(FeatureKind::RelativePose(Box::new(weld)), vec![0.0; 6]),
        labels,
    ))
}

/// The feature of a linear constraint: the map `coefficients · q`.
fn linear_feature(
    model: &Model,
    name: &str,
    coefficients: &[f64],
    value: f64,
) -> Result<FeatureKind> {
    if coefficients.len() != model.nq() {
        return Err(Error::Dimension {
            what: format!("constraint '{name}' coefficients"),
            expected: model.nq(),
            got: coefficients.len(),
        });
    }
    crate::error::check_finite(&format!("constraint '{name}' coefficients"), coefficients)?;
    check_scalar(name, "value", value)?;
    if coefficients.iter().all(|c| *c == 0.0) {
        return Err(out_of_range(name, "every coefficient is zero"));
    }
    for (c, _) in coefficients.iter().enumerate().filter(|(_, x)| **x != 0.0) {
        crate::feature::columns::require_column(model, &format!("constraint '{name}'"), c)?;
    }
    Ok(FeatureKind::Linear(Linear {
        matrix: DMatrix::from_row_slice(1, coefficients.len(), coefficients),
    }))
}

/// The block of a [`ConstraintKind::Feature`], its rows labelled by world axis when they
/// are a point's coordinates, else 1, 2, …
fn feature_block(
    model: &Model,
    name: &str,
    spec: &FeatureSpec,
    reference: &[f64],
    parameters: &BTreeMap<String, f64>,
) -> Result<Resolved> {
    if !spec.is_vector() {
        return Err(invalid(
            name,
            format!(
                "a {} feature cannot be held as a constraint (its error is a rotation log): use a weld",
                spec.type_name()
            ),
        ));
    }
    let feature = spec.build(model, parameters, &format!("constraint '{name}'"))?;
    let m = feature.dim();
    if reference.len() != m {
        return Err(Error::Dimension {
            what: format!("constraint '{name}' reference"),
            expected: m,
            got: reference.len(),
        });
    }
    crate::error::check_finite(&format!("constraint '{name}' reference"), reference)?;
    let labels = match (m, spec.world_rows().or(spec.relative_rows())) {
        (1, _) => vec![None],
        (_, Some(rows)) => rows.iter().map(|&k| Some(AXES[k].to_string())).collect(),
        (_, None) => (1..=m).map(|k| Some(k.to_string())).collect(),
    };
    Ok((Block::new(feature, reference.to_vec()), labels))
}

fn check_scalar(name: &str, what: &str, x: f64) -> Result<()> {
    crate::error::check_finite(&format!("constraint '{name}' {what}"), &[x])
}

fn check_components(name: &str, c: &[usize]) -> Result<()> {
    crate::tasks::check_components(c).map_err(|m| out_of_range(name, m))
}

/// The rows of one block: its first row, and a vector and a matrix to write them into.
struct Rows<'a> {
    first: usize,
    h: &'a mut [f64],
    a: &'a mut DMatrix<f64>,
}

/// Fills the block's rows of `h = f − r` and of `A = J`.
fn fill_value_and_jacobian(
    block: &mut Block,
    rows: Rows<'_>,
    model: &Model,
    data: &mut Data,
    q: &[f64],
) -> Result<()> {
    let Rows { first, h, a } = rows;
    let Block {
        feature,
        reference,
        value,
    } = block;
    feature.value(model, data, q, value)?;
    let Some(hs) = h.get_mut(first..first + value.len()) else {
        return Err(Error::workspace_mismatch(
            "constraint rows",
            "h is shorter than the constraint set's rows",
        ));
    };
    match feature {
        // h = −e: difference(q_r, q) on a multi-DoF joint (feature::joint), f − r otherwise
        FeatureKind::Joint(_) => {
            feature.error(model, data, q, value, reference, hs)?;
            hs.iter_mut().for_each(|x| *x = 0.0 - *x);
        }
        _ => {
            for (x, (v, r)) in hs.iter_mut().zip(value.iter().zip(&reference.vector)) {
                *x = v - r;
            }
        }
    }
    let shape = (value.len(), a.ncols());
    feature.jacobian(model, data, q, a.view_mut((first, 0), shape))
}

/// The state `(q, q̇)`.
#[derive(Clone, Copy)]
struct State<'a> {
    q: &'a [f64],
    v: &'a [f64],
}

/// Fills the block's rows of `Ȧq̇` (`rows.h`) and, with `with_adot`, of `Ȧ` (`rows.a`),
/// from the velocities and drifts in `data` (and the joint Jacobians of the same q).
fn fill_rates(
    block: &mut Block,
    rows: Rows<'_>,
    with_adot: bool,
    model: &Model,
    data: &mut Data,
    state: State<'_>,
) -> Result<()> {
    let Rows {
        first,
        h: out,
        a: adot,
    } = rows;
    let m = block.value.len();
    if let Some(o) = out.get_mut(first..first + m) {
        block.feature.drift(model, data, state.q, state.v, o)?;
    }
    if with_adot {
        let shape = (m, adot.ncols());
        block.feature.jacobian_rate(
            model,
            data,
            state.q,
            state.v,
            adot.view_mut((first, 0), shape),
        )?;
    }
    Ok(())
}
