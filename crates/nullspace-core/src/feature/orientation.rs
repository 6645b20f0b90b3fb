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
    /// The last `out.len()` rows (6: the pose, 3: the orientation) of `[t; log R]`.
    pub(crate) fn value(&self, model: &Model, data: &Data, out: &mut [f64]) -> Result<()> {
        let m = kinematics::frame_placement(model, data, self.frame)?;
        let log = log_rotation(&m.rotation);
        tail_rows(m.translation.iter().chain(log.iter()), out);
        Ok(())
    }
    /// The last `out.len()` rows of the drift `[a; α]`.
    pub(crate) fn drift(&self, model: &Model, data: &Data, out: &mut [f64]) -> Result<()> {
        let (lin, ang) = kinematics::frame_drift(model, data, self.frame)?;
        tail_rows(lin.iter().chain(ang.iter()), out);
        Ok(())
    }
    /// The last `out.len()` rows of `[t_d − t; log(R_d Rᵀ)]` (`value` as from
    /// [`FrameMotion::value`]).
    pub(crate) fn error(
        &self,
        model: &Model,
        data: &Data,
        value: &[f64],
        target: &Target,
        out: &mut [f64],
    ) -> Result<()> {
        let n = out.len();
        if n == 6 {
            for ((o, t), v) in out.iter_mut().zip(&target.vector).zip(value).take(3) {
                *o = t - v;
            }
        }
        self.rotation_error(
            model,
            data,
            target,
            out.get_mut(n.saturating_sub(3)..).unwrap_or(&mut []),
        )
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

/// The last `out.len()` of the six `rows` into `out`.
fn tail_rows<'a>(rows: impl Iterator<Item = &'a f64>, out: &mut [f64]) {
    let skip = 6 - out.len().min(6);
    for (o, x) in out.iter_mut().zip(rows.skip(skip)) {
        *o = *x;
    }
}

/// `impl Feature` for a feature made of the last `$rows` rows of a frame's pose
/// `[t; log R]` through its `motion: FrameMotion` (orientation: 3, pose: 6).
macro_rules! frame_feature {
    ($ty:ty, $rows:expr) => {
        impl Feature for $ty {
            fn dim(&self) -> usize {
                $rows
            }
            fn needs(&self) -> Needs {
                Needs::KINEMATICS
            }
            fn value(
                &mut self,
                model: &Model,
                data: &Data,
                _q: &[f64],
                out: &mut [f64],
            ) -> Result<()> {
                self.motion.value(model, data, out)
            }
            fn jacobian(
                &mut self,
                model: &Model,
                data: &mut Data,
                _q: &[f64],
                mut out: DMatrixViewMut<'_, f64>,
            ) -> Result<()> {
                copy_rows(&mut out, self.motion.jacobian(model, data)?, 6 - $rows);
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
                self.motion.drift(model, data, out)
            }
            fn jacobian_rate(
                &mut self,
                model: &Model,
                data: &mut Data,
                _q: &[f64],
                _v: &[f64],
                mut out: DMatrixViewMut<'_, f64>,
            ) -> Result<()> {
                copy_rows(&mut out, self.motion.jacobian_rate(model, data)?, 6 - $rows);
                Ok(())
            }
            fn target_len(&self) -> usize {
                $rows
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
                self.motion.error(model, data, value, target, out)
            }
        }
    };
}
pub(crate) use frame_feature;

frame_feature!(Orientation, 3);
