//! The world position of a point of a frame.
//!
//! With `p = t_f + R_f point` (frame placement `(R_f, t_f)` in the world):
//!
//! ```text
//! f = p                                  (3 rows, world axes)
//! J = J_p                                the linear rows of the point's LOCAL_WORLD_ALIGNED Jacobian
//! J̇ q̇ = a_f + α × r + ω × (ω × r)       r = R_f point, (a_f, α) the frame's drift, ω its angular velocity
//! ```
//!
//! (Siciliano et al. 2009, §3.1; the classical acceleration of a point of a rigid body at
//! `q̈ = 0`, Featherstone 2008, §2.11.)

use super::{Feature, Needs};
use crate::Result;
use crate::data::Data;
use crate::kinematics::{self, ReferenceFrame};
use crate::model::{FrameId, Model};
use nalgebra::{DMatrixViewMut, Matrix6xX, Vector3};

/// A point of a frame (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, point::Point};
/// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
/// let mut p = Point::new(&model, model.frame_id("ee").unwrap(), nalgebra::Vector3::zeros());
/// assert_eq!(p.dim(), 3);
/// ```
#[derive(Debug, Clone)]
pub struct Point {
    /// The frame.
    pub frame: FrameId,
    /// The point in the frame's coordinates, m.
    pub point: Vector3<f64>,
    j6: Matrix6xX<f64>,
}

impl Point {
    /// The point `point` (frame coordinates) of `frame`, with a Jacobian workspace for `model`.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let p = nullspace::feature::point::Point::new(&model, model.frame_id("tool0").unwrap(), nalgebra::Vector3::x());
    /// assert_eq!(p.point, nalgebra::Vector3::x());
    /// ```
    pub fn new(model: &Model, frame: FrameId, point: Vector3<f64>) -> Self {
        Point {
            frame,
            point,
            j6: Matrix6xX::zeros(model.nv()),
        }
    }

    /// The world position of the point from the last forward kinematics.
    pub(crate) fn position(&self, model: &Model, data: &Data) -> Result<Vector3<f64>> {
        Ok(kinematics::frame_placement(model, data, self.frame)?.transform_point(&self.point))
    }

    /// Its classical acceleration at q̈ = 0 (world axes).
    pub(crate) fn acceleration(&self, model: &Model, data: &Data) -> Result<Vector3<f64>> {
        let (lin, ang) = kinematics::frame_drift(model, data, self.frame)?;
        let (_, w) = kinematics::frame_velocity(model, data, self.frame)?;
        let r = kinematics::frame_placement(model, data, self.frame)?.rotation * self.point;
        Ok(lin + ang.cross(&r) + w.cross(&w.cross(&r)))
    }

    /// The 6×nv LOCAL_WORLD_ALIGNED point Jacobian (linear rows first), in its workspace.
    pub(crate) fn full_jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
    ) -> Result<&Matrix6xX<f64>> {
        kinematics::point_jacobian(
            model,
            data,
            self.frame,
            &self.point,
            ReferenceFrame::LocalWorldAligned,
            &mut self.j6,
        )?;
        Ok(&self.j6)
    }

    /// The 6×nv time variation of that Jacobian, in its workspace.
    pub(crate) fn full_jacobian_rate(
        &mut self,
        model: &Model,
        data: &mut Data,
    ) -> Result<&Matrix6xX<f64>> {
        kinematics::point_jacobian_time_variation(
            model,
            data,
            self.frame,
            &self.point,
            &mut self.j6,
        )?;
        Ok(&self.j6)
    }
}

/// Copies rows `first..first + out.nrows()` of a 6×nv matrix into `out`.
pub(crate) fn copy_rows(out: &mut DMatrixViewMut<'_, f64>, m: &Matrix6xX<f64>, first: usize) {
    for r in 0..out.nrows() {
        for k in 0..out.ncols() {
            out[(r, k)] = m[(first + r, k)];
        }
    }
}

impl Feature for Point {
    fn dim(&self) -> usize {
        3
    }
    fn needs(&self) -> Needs {
        Needs::KINEMATICS
    }
    fn value(&mut self, model: &Model, data: &Data, _q: &[f64], out: &mut [f64]) -> Result<()> {
        out.copy_from_slice(self.position(model, data)?.as_slice());
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        let j = self.full_jacobian(model, data)?;
        copy_rows(&mut out, j, 0);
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
        out.copy_from_slice(self.acceleration(model, data)?.as_slice());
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
        let j = self.full_jacobian_rate(model, data)?;
        copy_rows(&mut out, j, 0);
        Ok(())
    }
}
