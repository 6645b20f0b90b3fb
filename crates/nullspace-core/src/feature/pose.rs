//! The pose of a frame: its origin and its orientation.
//!
//! ```text
//! f = [t; log R]                  (6 rows)
//! J = [J_v; J_ω]                  the frame's LOCAL_WORLD_ALIGNED Jacobian
//! J̇ q̇ = [a; α]                   the frame's drift (origin acceleration, angular acceleration)
//! e = [t_d − t; log(R_d Rᵀ)]      (the orientation rows as in [`super::orientation`])
//! ```
//!
//! A target is `[x, y, z, roll, pitch, yaw]`.

use super::orientation::{FrameMotion, frame_feature};
use super::point::copy_rows;
use super::{Feature, Needs, Target};
use crate::Result;
use crate::data::Data;
use crate::model::{FrameId, Model};
use nalgebra::DMatrixViewMut;

/// `[t; log R]` of a frame (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, pose::Pose};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// assert_eq!(Pose::new(&model, model.frame_id("tool0").unwrap()).dim(), 6);
/// ```
#[derive(Debug, Clone)]
pub struct Pose {
    pub(crate) motion: FrameMotion,
}

impl Pose {
    /// The pose of `frame`, with a workspace for `model`.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let f = model.frame_id("tool0").unwrap();
    /// assert_eq!(nullspace::feature::pose::Pose::new(&model, f).frame(), f);
    /// ```
    pub fn new(model: &Model, frame: FrameId) -> Self {
        Pose {
            motion: FrameMotion::new(model, frame),
        }
    }

    /// The frame.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let f = model.frame_id("tool0").unwrap();
    /// assert_eq!(nullspace::feature::pose::Pose::new(&model, f).frame(), f);
    /// ```
    pub fn frame(&self) -> FrameId {
        self.motion.frame
    }
}

frame_feature!(Pose, 6);
