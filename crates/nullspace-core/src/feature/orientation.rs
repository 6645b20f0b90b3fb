//! The orientation of a frame, as the rotation vector `log R`.
//!
//! With the frame's world rotation `R` and its LOCAL_WORLD_ALIGNED Jacobian `[J_v; J_ω]`:
//!
//! ```text
//! f = log R                       (3 rows; the rotation vector θ·axis)
//! J = J_ω                         (ω = J_ω q̇, world axes)
//! J̇ q̇ = α                        the frame's angular acceleration at q̈ = 0
//! e = log(R_d Rᵀ)                 (overrides target − f: the world-axes angle-axis error)
//! ```
//!
//! `J` maps q̇ to the angular velocity, not to d(log R)/dt: the error `log(R_d Rᵀ)` is the
//! one an angular velocity corrects (Siciliano et al. 2009, §3.7.3). A target is given as
//! roll-pitch-yaw and kept as the rotation `R_d`.

use super::point::copy_rows;
use super::{Feature, Needs, Target};
use crate::Result;
use crate::data::Data;
use crate::kinematics::{self, ReferenceFrame};
use crate::model::{FrameId, Model};
use crate::spatial::log_rotation;
use nalgebra::{DMatrixViewMut, Matrix6xX, Vector3};

/// A frame's placement, its Jacobians and drift: the common part of orientation and pose.
#[derive(Debug, Clone)]
pub(crate) struct FrameMotion {
    pub(crate) frame: FrameId,
    j6: Matrix6xX<f64>,
}

impl FrameMotion {
    pub(crate) fn new(model: &Model, frame: FrameId) -> Self {
        FrameMotion {
            frame,
            j6: Matrix6xX::zeros(model.nv()),
        }
    }
    pub(crate) fn jacobian(&mut self, model: &Model, data: &mut Data) -> Result<&Matrix6xX<f64>> {
        kinematics::frame_jacobian(
            model,
            data,
            self.frame,
            ReferenceFrame::LocalWorldAligned,
            &mut self.j6,
        )?;
        Ok(&self.j6)
    }
    pub(crate) fn jacobian_rate(
        &mut self,
        model: &Model,
        data: &mut Data,
    ) -> Result<&Matrix6xX<f64>> {
        kinematics::point_jacobian_time_variation(
            model,
            data,
            self.frame,
            &Vector3::zeros(),
            &mut self.j6,
        )?;
        Ok(&self.j6)
    }
    /// `log(R_d Rᵀ)` into `out` (3 entries); nothing without a target rotation.
    pub(crate) fn rotation_error(
        &self,
        model: &Model,
        data: &Data,
        target: &Target,
        out: &mut [f64],
    ) -> Result<()> {
        if let Some(rd) = &target.rotation {
            let m = kinematics::frame_placement(model, data, self.frame)?;
            let e = log_rotation(&(rd * m.rotation.transpose()));
            for (o, x) in out.iter_mut().zip(e.iter()) {
                *o = *x;
            }
        }
        Ok(())
    }
}

/// `log R` of a frame (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, orientation::Orientation};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// assert_eq!(Orientation::new(&model, model.frame_id("tool0").unwrap()).dim(), 3);
/// ```
#[derive(Debug, Clone)]
pub struct Orientation {
    pub(crate) motion: FrameMotion,
}

impl Orientation {
    /// The orientation of `frame`, with a workspace for `model`.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let o = nullspace::feature::orientation::Orientation::new(&model, model.frame_id("tool0").unwrap());
    /// assert_eq!(o.frame(), model.frame_id("tool0").unwrap());
    /// ```
    pub fn new(model: &Model, frame: FrameId) -> Self {
        Orientation {
            motion: FrameMotion::new(model, frame),
        }
    }

    /// The frame.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let f = model.frame_id("tool0").unwrap();
    /// assert_eq!(nullspace::feature::orientation::Orientation::new(&model, f).frame(), f);
    /// ```
    pub fn frame(&self) -> FrameId {
        self.motion.frame
    }
}

impl Feature for Orientation {
    fn dim(&self) -> usize {
        3
    }
    fn needs(&self) -> Needs {
        Needs::KINEMATICS
    }
    fn value(&mut self, model: &Model, data: &Data, _q: &[f64], out: &mut [f64]) -> Result<()> {
        let m = kinematics::frame_placement(model, data, self.motion.frame)?;
        out.copy_from_slice(log_rotation(&m.rotation).as_slice());
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        copy_rows(&mut out, self.motion.jacobian(model, data)?, 3);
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
        let (_, ang) = kinematics::frame_drift(model, data, self.motion.frame)?;
        out.copy_from_slice(ang.as_slice());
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
        copy_rows(&mut out, self.motion.jacobian_rate(model, data)?, 3);
        Ok(())
    }
    fn target_len(&self) -> usize {
        3
    }
    fn error(
        &self,
        model: &Model,
        data: &Data,
        _q: &[f64],
        _value: &[f64],
        target: &Target,
        out: &mut [f64],
    ) -> Result<()> {
        self.motion.rotation_error(model, data, target, out)
    }
}
