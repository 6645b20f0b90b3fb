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

use super::orientation::FrameMotion;
use super::point::copy_rows;
use super::{Feature, Needs, Target};
use crate::Result;
use crate::data::Data;
use crate::kinematics;
use crate::model::{FrameId, Model};
use crate::spatial::log_rotation;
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

impl Feature for Pose {
    fn dim(&self) -> usize {
        6
    }
    fn needs(&self) -> Needs {
        Needs::KINEMATICS
    }
    fn value(&mut self, model: &Model, data: &Data, _q: &[f64], out: &mut [f64]) -> Result<()> {
        let m = kinematics::frame_placement(model, data, self.motion.frame)?;
        let log = log_rotation(&m.rotation);
        for r in 0..3 {
            out[r] = m.translation[r];
            out[3 + r] = log[r];
        }
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        copy_rows(&mut out, self.motion.jacobian(model, data)?, 0);
        Ok(())
    }
    fn drift(
        &mut self,
        model: &Model,
        data: &Data,
        _q: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let (lin, ang) = kinematics::frame_drift(model, data, self.motion.frame)?;
        out[..3].copy_from_slice(lin.as_slice());
        out[3..].copy_from_slice(ang.as_slice());
        Ok(())
    }
    fn jacobian_rate(
        &mut self,
        model: &Model,
        data: &mut Data,
        _q: &[f64],
        _v: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        copy_rows(&mut out, self.motion.jacobian_rate(model, data)?, 0);
        Ok(())
    }
    fn target_len(&self) -> usize {
        6
    }
    fn error(
        &self,
        model: &Model,
        data: &Data,
        _q: &[f64],
        value: &[f64],
        target: &Target,
        out: &mut [f64],
    ) -> Result<()> {
        for r in 0..3 {
            if let Some(t) = target.vector.get(r) {
                out[r] = t - value[r];
            }
        }
        self.motion
            .rotation_error(model, data, target, &mut out[3..])
    }
}
