//! The workspace paired with a [`Model`]: every result and scratch buffer the algorithms
//! need, allocated once by [`Data::new`]. The algorithms write into it and never allocate.
//!
//! # Examples
//!
//! One `Data` per model, reused across calls (and one per thread):
//!
//! ```
//! use nullspace::{builtin, dynamics, kinematics, Data};
//! let model = builtin::load("ur5").unwrap();
//! let mut data = Data::new(&model);
//! for k in 0..3 {
//!     let q = [0.1 * k as f64; 6];
//!     kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
//!     let g = dynamics::gravity_torque(&model, &mut data, &q).unwrap();
//!     assert_eq!(g.len(), 6);
//! }
//! assert_eq!(data.joint_positions(), &[0.2; 6]); // the last call's θ
//! ```

use crate::model::Model;
use crate::spatial::Transform;
use nalgebra::{Matrix6xX, Vector3};

/// Results and scratch space for one model. Create it once per model (and per thread) and
/// reuse it: `Data::new` is the only place that allocates.
///
/// Placements follow `docs/conventions.md`: `world_from_body` maps body coordinates to
/// world coordinates, `x_world = R x_body + p`.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// // absolute link angles: θ1 = q1, θ2 = q2 − q1, θ3 = q3 − q2
/// kinematics::forward_kinematics(&model, &mut data, &[0.1, 0.3, 0.6]).unwrap();
/// let theta = data.joint_positions();
/// assert!((theta[0] - 0.1).abs() < 1e-15 && (theta[1] - 0.2).abs() < 1e-15);
/// assert!((theta[2] - 0.3).abs() < 1e-15);
/// assert_eq!(data.body_placements().len(), model.n_bodies());
/// assert!(data.world_from_body(0).is_some()); // the world itself
/// assert!(data.world_from_body(model.n_bodies()).is_none());
/// kinematics::compute_velocities_and_drift(&model, &mut data, &[0.1, 0.3, 0.6], &[1.0, 1.0, 1.0]).unwrap();
/// assert!(data.joint_velocities()[1].abs() < 1e-15); // θ̇2 = q̇2 − q̇1
/// ```
#[derive(Debug, Clone)]
pub struct Data {
    /// Joint coordinates θ = T q + θ0 of the last call. Every write of `theta` is followed by a
    /// forward-kinematics pass, so once `placed` is set, `theta` is the stamp of the
    /// placements below ([`Data::placed_at`]).
    pub(crate) theta: Vec<f64>,
    /// `sin θ`, `cos θ` of every coordinate, evaluated together before a kinematics pass.
    pub(crate) theta_sin: Vec<f64>,
    pub(crate) theta_cos: Vec<f64>,
    /// What the kinematics of this workspace hold for the current placements: bits
    /// [`Data::PLACED`], [`Data::JACOBIANS`], [`Data::VELOCITIES`]. A forward-kinematics pass
    /// sets `PLACED` and clears the others (they belong to the previous placements).
    pub(crate) computed: u8,
    /// Joint velocities θ̇ = T q̇ of the last call that took a velocity.
    pub(crate) theta_dot: Vec<f64>,
    /// Placement of every body in the world; index 0 is the world itself.
    pub(crate) world_from_body: Vec<Transform>,
    /// Placement of every frame in the world (after `update_frame_placements`).
    pub(crate) world_from_frame: Vec<Transform>,
    /// The world axis of each joint velocity θ̇ (indexed by `idx_v`): a revolute or prismatic
    /// joint's axis, the child frame's axes for a spherical joint.
    pub(crate) joint_axis_world: Vec<Vector3<f64>>,
    /// Columns of the joint Jacobians in the WORLD convention, one per joint velocity θ̇.
    pub(crate) joint_jacobian_world: Matrix6xX<f64>,
    /// Scratch: a frame Jacobian in joint coordinates, before the map to q.
    pub(crate) jacobian_theta: Matrix6xX<f64>,
    /// Angular velocity of each body, world axes.
    pub(crate) angular_velocity: Vec<Vector3<f64>>,
    /// Velocity of each body origin, world axes.
    pub(crate) origin_velocity: Vec<Vector3<f64>>,
    /// Angular acceleration of each body at zero joint acceleration, world axes.
    pub(crate) angular_drift: Vec<Vector3<f64>>,
    /// Classical acceleration of each body origin at zero joint acceleration, world axes.
    pub(crate) origin_drift: Vec<Vector3<f64>>,
    // ---- dynamics
    /// Buffers and results of the dynamics algorithms.
    pub(crate) dynamics: crate::dynamics::Workspace,
    /// (nq, nv, joints, bodies, frames) of the model this workspace was made for.
    shape: [usize; 5],
}

impl Data {
    /// Allocates every buffer for `model`.
    ///
    /// # Examples
    ///
    /// ```
    /// let model = nullspace::builtin::load("panda").unwrap();
    /// let data = nullspace::Data::new(&model);
    /// assert_eq!(data.frame_placements().len(), model.frames().len());
    /// ```
    pub fn new(model: &Model) -> Self {
        let nb = model.n_bodies();
        let nvt = model.nv_theta;
        Data {
            theta: vec![0.0; model.nq_theta],
            theta_sin: vec![0.0; model.nq_theta],
            theta_cos: vec![1.0; model.nq_theta],
            computed: 0,
            theta_dot: vec![0.0; nvt],
            world_from_body: vec![Transform::identity(); nb],
            world_from_frame: vec![Transform::identity(); model.frames().len()],
            joint_axis_world: vec![Vector3::zeros(); nvt],
            joint_jacobian_world: Matrix6xX::zeros(nvt),
            jacobian_theta: Matrix6xX::zeros(nvt),
            angular_velocity: vec![Vector3::zeros(); nb],
            origin_velocity: vec![Vector3::zeros(); nb],
            angular_drift: vec![Vector3::zeros(); nb],
            origin_drift: vec![Vector3::zeros(); nb],
            // ---- dynamics
            dynamics: crate::dynamics::Workspace::new(model),
            shape: shape_of(model),
        }
    }

    /// Bit of `computed`: the placements of a forward-kinematics pass.
    pub(crate) const PLACED: u8 = 1;
    /// Bit of `computed`: the joint Jacobian columns of the current placements.
    pub(crate) const JACOBIANS: u8 = 2;
    /// Bit of `computed`: the body velocities and drifts of the current placements.
    pub(crate) const VELOCITIES: u8 = 4;

    /// Checks that the kinematics of this workspace hold `stage` (a bit of `computed`) for
    /// its current placements; `what` names the function that needs it. The precondition
    /// "call … first" of the frame functions is checked here, never assumed.
    #[inline]
    pub(crate) fn require(&self, stage: u8, what: &str) -> crate::Result<()> {
        if self.computed & stage == stage {
            Ok(())
        } else {
            Err(self.missing(stage, what))
        }
    }

    #[cold]
    #[inline(never)]
    fn missing(&self, stage: u8, what: &str) -> crate::Error {
        let call = if stage & Data::VELOCITIES != 0 {
            "kinematics::compute_velocities_and_drift (or compute_jacobians_velocities_and_drift)"
        } else if stage & Data::JACOBIANS != 0 {
            "kinematics::compute_joint_jacobians (or compute_jacobians_velocities_and_drift)"
        } else {
            "kinematics::forward_kinematics"
        };
        let state = if self.computed & Data::PLACED == 0 {
            "no kinematics have run on this workspace"
        } else {
            "the last kinematics pass (a forward kinematics, or a dynamics call, which runs one) did not compute them"
        };
        crate::Error::invalid_argument(
            what,
            format!("needs {call} at the configuration first: {state}"),
        )
    }

    /// True when the body placements (and joint axes) of this workspace are those of `q`: a
    /// forward-kinematics pass has run, and its stamp θ equals `q` (identity coordinate maps;
    /// with another map this is false and the caller runs the kinematics). This replaces the
    /// old "already placed" precondition of the fused dynamics paths by a check of nq numbers,
    /// cheaper than the pass it saves.
    #[inline]
    pub(crate) fn placed_at(&self, model: &Model, q: &[f64]) -> bool {
        self.computed & Data::PLACED != 0
            && model.coordinates().is_identity()
            && q.len() == self.theta.len()
            && q.iter()
                .zip(&self.theta)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }

    /// Whether this workspace was made for a model of `model`'s sizes; every function that
    /// takes a `Data` checks this first, so that a workspace of another model is an error,
    /// never an out-of-bounds panic.
    ///
    /// # Errors
    ///
    /// [`crate::Error::WorkspaceMismatch`] naming both sizes.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::{builtin, kinematics, Data};
    /// let (rp, ur5) = (builtin::load("rp-line").unwrap(), builtin::load("ur5").unwrap());
    /// let mut data = Data::new(&rp);
    /// assert!(data.check_model(&rp).is_ok());
    /// let err = kinematics::forward_kinematics(&ur5, &mut data, &[0.0; 6]).unwrap_err();
    /// assert!(err.to_string().contains("Data::new"), "{err}");
    /// ```
    #[inline]
    pub fn check_model(&self, model: &Model) -> crate::Result<()> {
        let want = shape_of(model);
        // element by element: `==` on the arrays becomes a call to memcmp on this hot path
        if self.shape.iter().zip(&want).all(|(a, b)| a == b) {
            return Ok(());
        }
        Err(self.mismatch(model, &want))
    }

    /// The error of [`Data::check_model`] (kept out of line: the check itself is hot).
    #[cold]
    #[inline(never)]
    fn mismatch(&self, model: &Model, want: &[usize; 5]) -> crate::Error {
        let describe = |s: &[usize; 5]| {
            format!(
                "nq = {}, nv = {}, {} joints, {} bodies, {} frames",
                s[0], s[1], s[2], s[3], s[4]
            )
        };
        crate::Error::WorkspaceMismatch {
            what: "data".into(),
            message: format!(
                "this workspace was made for another model ({}; model '{}' has {}): make one with Data::new(&model)",
                describe(&self.shape),
                model.name(),
                describe(want)
            ),
        }
    }

    /// Placement `world_from_body` of body `b` (0 = world) after forward kinematics; `None`
    /// past the last body.
    pub fn world_from_body(&self, b: usize) -> Option<&Transform> {
        self.world_from_body.get(b)
    }

    /// Placements of every body (index 0 = world) after forward kinematics.
    pub fn body_placements(&self) -> &[Transform] {
        &self.world_from_body
    }

    /// Placements of every frame, after [`crate::kinematics::update_frame_placements`]
    /// (indexed by [`crate::FrameId`]).
    ///
    /// ```
    /// use nullspace::{builtin, kinematics, Data};
    /// let model = builtin::load("rp-line").unwrap();
    /// let mut data = Data::new(&model);
    /// kinematics::forward_kinematics(&model, &mut data, &[0.0, 0.7]).unwrap();
    /// kinematics::update_frame_placements(&model, &mut data).unwrap();
    /// assert_eq!(data.frame_placements()[model.frame_id("ee").unwrap().0].translation.x, 0.7);
    /// ```
    pub fn frame_placements(&self) -> &[Transform] {
        &self.world_from_frame
    }

    /// The joint coordinates θ = T q + θ0 of the last call (see
    /// [`crate::model::CoordinateMap`]).
    pub fn joint_positions(&self) -> &[f64] {
        &self.theta
    }

    /// The joint velocities θ̇ = T q̇ of the last call that took velocities.
    pub fn joint_velocities(&self) -> &[f64] {
        &self.theta_dot
    }
}

/// The sizes a workspace depends on.
fn shape_of(model: &Model) -> [usize; 5] {
    [
        model.nq(),
        model.nv(),
        model.n_joints(),
        model.n_bodies(),
        model.frames().len(),
    ]
}
