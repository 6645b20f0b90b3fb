//! Geometric features: one abstraction for tasks, constraints and inequality rows.
//!
//! A feature is a function of the configuration `f(q) ∈ ℝᵐ` with its Jacobian
//! `J = ∂f/∂q` (m×nv, generalized velocities) and its drift `J̇(q, q̇) q̇`, written once and
//! used three ways:
//!
//! - as a **task** (feature + target + gain): error `e = target − f` (orientations override
//!   it with `log(R_d Rᵀ)`, joint coordinates on multi-DoF joints with `difference(q, q_d)`:
//!   [`Feature::error`] takes q), CLIK rows `J q̇ = ẋ_d + K e` ([`crate::tasks`]);
//! - as a **constraint** held at zero relative to its reference `r`: `h = −e(r)` (`f − r` on
//!   vector features), `A = J`, `Ȧq̇ = J̇q̇` ([`crate::constraints`]);
//! - with **bounds** `[f_min, f_max]`: rows `K (f_min − f) ≤ J q̇ ≤ K (f_max − f)`
//!   ([`crate::tasks::inequality`], [`crate::redundancy::hqp_tasks`]).
//!
//! | feature | file | f | J | J̇ q̇ |
//! |---|---|---|---|---|
//! | point of a frame | [`point`] | `p = t_f + R_f p_f` | `J_p` | `a_f + α × r + ω × (ω × r)` |
//! | orientation | [`orientation`] | `log R` | `J_ω` | `α` |
//! | pose | [`pose`] | `[t; log R]` | `[J_v; J_ω]` | `[a; α]` |
//! | relative position | [`relative`] | `p_a − p_b` | `J_pa − J_pb` | `a_pa − a_pb` |
//! | relative pose (weld error) | [`relative_pose`] | `[p_b − p_a; vee((R − Rᵀ)/2)]` | `[J_pb − J_pa; G R_aᵀ ΔJ_ω]` | `[a_pb − a_pa; Ġ w + G ẇ]` |
//! | distance | [`distance`] | `‖p_a − p_b‖` | `uᵀ (J_pa − J_pb)` | `u · a_d + (‖ḋ‖² − (u·ḋ)²)/‖d‖` |
//! | joint coordinates | [`joint`] | `q_c` (posture coordinates on multi-DoF joints, `e = difference(q, q_d)`) | identity rows (velocity columns) | 0 |
//! | centre of mass | [`com`] | `c` | `J_c` | `Σ m_i a_ci / M` |
//! | linear map | [`linear`] | `A q` | `A` | 0 |
//! | formula | [`formula`] | `f(q)` | `∇fᵀ` | `q̇ᵀ ∇²f q̇` |
//! | projection | [`projected`] | rows `g_c`, or `d · (g − o)` | same rows of `G` | same rows of `γ` |
//!
//! Each file states its formulas and sources. [`FeatureKind`] dispatches by one exhaustive
//! `match` (no `dyn` in the loops); every feature owns its workspace, sized when it is built,
//! so that evaluation never allocates. [`FeatureSpec`] is the data form (frames by name,
//! numbers or expressions), read by the scenario loader and the symbolic layer.
//!
//! # Examples
//!
//! ```
//! use nullspace::feature::{Feature, FeatureSpec, RelativePositionSpec};
//! use nullspace::{builtin, kinematics, Data};
//! let model = builtin::load("ur5").unwrap();
//! let spec = FeatureSpec::RelativePosition(RelativePositionSpec::new("tool0", "forearm_link"));
//! let mut f = spec.build(&model, model.parameters(), "hands").unwrap();
//! let mut data = Data::new(&model);
//! let q = [0.1, -0.8, 1.2, 0.3, -0.4, 0.9];
//! kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
//! let (mut value, mut jac) = ([0.0; 3], nalgebra::DMatrix::zeros(3, 6));
//! f.value(&model, &data, &q, &mut value).unwrap();
//! f.jacobian(&model, &mut data, &q, jac.view_mut((0, 0), (3, 6))).unwrap();
//! let p = |n| kinematics::frame_placement(&model, &data, model.frame_id(n).unwrap()).unwrap().translation;
//! assert!(((p("tool0") - p("forearm_link")) - nalgebra::Vector3::from(value)).norm() < 1e-12);
//! ```

pub(crate) mod columns;
pub mod com;
pub mod distance;
pub mod draw;
pub mod formula;
pub mod joint;
pub mod linear;
pub mod orientation;
pub mod point;
pub mod pose;
pub mod projected;
pub mod relative;
pub mod relative_pose;
mod spec;

#[doc(hidden)]
pub use spec::struct_fields;
pub use spec::{
    CenterOfMassSpec, CoordinatesSpec, FeatureKind, FeatureSpec, FormulaSpec, FrameSpec,
    LinearSpec, PointSpec, RelativePositionSpec, SpecFields,
};

use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::{DMatrixViewMut, Matrix3};

/// What a feature needs in [`Data`] before it is evaluated.
///
/// ```
/// use nullspace::feature::Needs;
/// assert!(Needs::KINEMATICS.kinematics && !Needs::NOTHING.kinematics);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Needs {
    /// The placements and joint Jacobians of `compute_joint_jacobians` at q (and, for the
    /// drift, the velocities of `compute_velocities_and_drift`).
    pub kinematics: bool,
}

impl Needs {
    /// Nothing but q (and q̇).
    ///
    /// ```
    /// assert!(!nullspace::feature::Needs::NOTHING.kinematics);
    /// ```
    pub const NOTHING: Needs = Needs { kinematics: false };
    /// The kinematics at q.
    ///
    /// ```
    /// assert!(nullspace::feature::Needs::KINEMATICS.kinematics);
    /// ```
    pub const KINEMATICS: Needs = Needs { kinematics: true };
}

/// A target, resolved once: a vector, and for orientation and pose the target rotation.
///
/// ```
/// let t = nullspace::feature::Target { vector: vec![1.0], rotation: None };
/// assert_eq!(t.vector.len(), 1);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Target {
    /// The desired value (for a pose, its position).
    pub vector: Vec<f64>,
    /// The desired rotation (orientation, pose).
    pub rotation: Option<Matrix3<f64>>,
}

/// A geometric quantity with its value, Jacobian and drift (the [module docs](self) list
/// the implementations and their formulas).
///
/// `value` and `jacobian` read a `data` prepared by
/// [`crate::kinematics::compute_joint_jacobians`] at `q`; `drift` and `jacobian_rate` also
/// the velocities of [`crate::kinematics::compute_velocities_and_drift`] at `(q, q̇)`.
/// `out` has `dim()` entries (rows); none of them allocates.
///
/// ```
/// use nullspace::feature::{Feature, joint::Joint};
/// use nullspace::{builtin, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut j = Joint { coordinates: vec![1] };
/// let mut out = [0.0];
/// j.value(&model, &Data::new(&model), &[0.3, 0.7], &mut out).unwrap();
/// assert_eq!(out, [0.7]);
/// ```
pub trait Feature {
    /// The number of rows m.
    ///
    /// ```
    /// use nullspace::feature::{Feature, joint::Joint};
    /// assert_eq!(Joint { coordinates: vec![0, 1] }.dim(), 2);
    /// ```
    fn dim(&self) -> usize;
    /// What it needs in `data`.
    ///
    /// ```
    /// use nullspace::feature::{Feature, Needs, joint::Joint};
    /// assert_eq!(Joint { coordinates: vec![0] }.needs(), Needs::NOTHING);
    /// ```
    fn needs(&self) -> Needs;
    /// `f(q)` into `out` (m entries).
    ///
    /// # Errors
    ///
    /// When `data` is not the model's.
    fn value(&mut self, model: &Model, data: &Data, q: &[f64], out: &mut [f64]) -> Result<()>;
    /// `J(q)` into `out` (m×nv).
    ///
    /// ```
    /// use nullspace::feature::{Feature, joint::Joint};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let mut j = Joint { coordinates: vec![1] };
    /// let mut jac = nalgebra::DMatrix::zeros(1, 2);
    /// j.jacobian(&model, &mut nullspace::Data::new(&model), &[0.0, 0.0], jac.view_mut((0, 0), (1, 2))).unwrap();
    /// assert_eq!(jac[(0, 1)], 1.0);
    /// ```
    ///
    /// # Errors
    ///
    /// When `data` is not the model's.
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        out: DMatrixViewMut<'_, f64>,
    ) -> Result<()>;
    /// `J̇(q, q̇) q̇` into `out` (m entries).
    ///
    /// ```
    /// use nullspace::feature::{Feature, joint::Joint};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let mut j = Joint { coordinates: vec![1] };
    /// let mut out = [1.0];
    /// j.drift(&model, &nullspace::Data::new(&model), &[0.0, 0.0], &[1.0, 1.0], &mut out).unwrap();
    /// assert_eq!(out, [0.0]);
    /// ```
    ///
    /// # Errors
    ///
    /// When `data` is not the model's.
    fn drift(
        &mut self,
        model: &Model,
        data: &Data,
        q: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<()>;
    /// `J̇(q, q̇)` into `out` (m×nv).
    ///
    /// ```
    /// use nullspace::feature::{Feature, joint::Joint};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let mut j = Joint { coordinates: vec![1] };
    /// let mut jd = nalgebra::DMatrix::from_element(1, 2, 1.0);
    /// j.jacobian_rate(&model, &mut nullspace::Data::new(&model), &[0.0; 2], &[1.0; 2], jd.view_mut((0, 0), (1, 2))).unwrap();
    /// assert_eq!(jd.max(), 0.0);
    /// ```
    ///
    /// # Errors
    ///
    /// When `data` is not the model's, or the feature does not compute it (centre of mass).
    fn jacobian_rate(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: &[f64],
        out: DMatrixViewMut<'_, f64>,
    ) -> Result<()>;
    /// The length of a target as written (3 roll-pitch-yaw angles for an orientation, 6 for
    /// a pose; else `dim()`).
    ///
    /// ```
    /// use nullspace::feature::{Feature, pose::Pose};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert_eq!(Pose::new(&model, model.frame_id("tool0").unwrap()).target_len(), 6);
    /// ```
    fn target_len(&self) -> usize {
        self.dim()
    }
    /// The error `e` toward `target` at `q` and its last `value` (default `target − value`;
    /// orientations use `log(R_d Rᵀ)`, joint coordinates on multi-DoF joints
    /// `difference(q, q_d)`). `out` has m entries.
    ///
    /// ```
    /// use nullspace::feature::{Feature, joint::Joint};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let mut j = Joint { coordinates: vec![1] };
    /// let (data, target) = (nullspace::Data::new(&model), nullspace::feature::Target { vector: vec![1.0], rotation: None });
    /// let mut e = [0.0];
    /// j.error(&model, &data, &[0.0, 0.25], &[0.25], &target, &mut e).unwrap();
    /// assert_eq!(e, [0.75]);
    /// ```
    ///
    /// # Errors
    ///
    /// When `data` is not the model's.
    fn error(
        &self,
        model: &Model,
        data: &Data,
        q: &[f64],
        value: &[f64],
        target: &Target,
        out: &mut [f64],
    ) -> Result<()> {
        let _ = (model, data, q);
        for ((o, t), v) in out.iter_mut().zip(&target.vector).zip(value) {
            *o = t - v;
        }
        Ok(())
    }
}
