//! The world position of a point of a frame.
//!
//! With `p = t_f + R_f point` (frame placement `(R_f, t_f)` in the world):
//!
//! ```text
//! f = p                                  (3 rows, world axes)
//! J = J_p                                the linear rows of the point's LOCAL_WORLD_ALIGNED Jacobian
//! J̇ q̇ = a_b + α × r + ω × (ω × r)       r = p − o_b, (a_b, α) the drift of the frame's body, ω its angular velocity
//! ```
//!
//! Projected on directions `d_k` ([`super::projected`]) on a model whose joints all have one
//! degree of freedom and q = θ, the rows `d_kᵀ J_p` are written straight from the joint axes
//! of the forward kinematics (`d_k · (a_j × (p − o_j))` revolute, `d_k · a_j` prismatic, over
//! the joints that move the point), so that a constraint of points needs no joint Jacobian
//! columns.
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

    /// Its classical acceleration at q̈ = 0 (world axes), from its body's drift:
    /// `a_b + α × r + ω × (ω × r)`, `r = R_b (t_bf + R_bf point)` the point relative to the
    /// body's origin (one placement).
    pub(crate) fn acceleration(&self, model: &Model, data: &Data) -> Result<Vector3<f64>> {
        data.check_model(model)?;
        let f = model.frame(self.frame)?;
        let b = f.body;
        let rb = data.world_from_body[b].rotation;
        let r = rb * f.body_from_frame.transform_point(&self.point);
        let (w, dw) = (data.angular_velocity[b], data.angular_drift[b]);
        Ok(data.origin_drift[b] + dw.cross(&r) + w.cross(&w.cross(&r)))
    }

    /// Its velocity (world axes), from its body's: `v_b + ω × r`, `r = p − o_b`.
    pub(crate) fn velocity(&self, model: &Model, data: &Data) -> Result<Vector3<f64>> {
        data.check_model(model)?;
        let f = model.frame(self.frame)?;
        let b = f.body;
        let r = data.world_from_body[b].rotation * f.body_from_frame.transform_point(&self.point);
        Ok(data.origin_velocity[b] + data.angular_velocity[b].cross(&r))
    }

    /// True when [`Point::axis_rows`] applies: one-degree-of-freedom joints and q = θ.
    pub(crate) fn reads_joint_axes(model: &Model) -> bool {
        model.coordinates().is_identity() && model.is_euclidean()
    }

    /// The fast path of the rows `d_kᵀ J_p` when [`Point::reads_joint_axes`]: straight from
    /// the joint axes of the forward kinematics, `d_k · (a_j × (p − o_j))` for a revolute
    /// joint j and `d_k · a_j` for a prismatic one, over the joints that move the point
    /// (column j = joint j, since q = θ); no joint Jacobian columns needed.
    pub(crate) fn axis_rows(
        &self,
        model: &Model,
        data: &Data,
        directions: &[Vector3<f64>],
        out: &mut DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        let p = self.position(model, data)?;
        out.fill(0.0);
        let mut body = model.frame(self.frame)?.body;
        while body != 0 {
            let j = body - 1;
            let joint = &model.joints()[j];
            let axis = data.joint_axis_world[j];
            let lin = if joint.kind.is_rotational() {
                axis.cross(&(p - data.world_from_body[body].translation))
            } else {
                axis
            };
            for (k, d) in directions.iter().enumerate() {
                out[(k, j)] = d.dot(&lin);
            }
            body = joint.parent;
        }
        Ok(())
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
