//! The distance between a point of a frame and a fixed world point or a point of another
//! frame.
//!
//! With `d = p_a − p_b` (world axes; `p_b` the fixed centre `c`, or a point of frame `b`),
//! `J_d = J_pa − J_pb` and `a_d = a_pa − a_pb` (the points' classical accelerations at
//! `q̈ = 0`, [`super::point`]):
//!
//! ```text
//! f = ‖d‖                                          (1 row)
//! J = uᵀ J_d                                       u = d / ‖d‖
//! J̇ q̇ = u · a_d + (‖ḋ‖² − (u · ḋ)²) / ‖d‖         ḋ = J_d q̇ (the points' velocities)
//! J̇ = uᵀ J̇_d + u̇ᵀ J_d                             u̇ = (ḋ − u (u · ḋ)) / ‖d‖
//! ```
//!
//! (From `ḟ = u · ḋ` and `d/dt u = (I − u uᵀ) ḋ / ‖d‖`.) The gradient direction `u` is
//! undefined where the points meet: there (‖d‖ ≤ 1e-12 m) every evaluation is an error
//! saying so, never a NaN. With bounds it keeps a tool away from an obstacle or within
//! reach of a point (the distance rows of Kanoun, Lamiraux & Wieber, T-RO 2011).

use super::point::Point;
use super::{Feature, Needs};
use crate::data::Data;
use crate::model::Model;
use crate::{Error, Result};
use nalgebra::{DMatrixViewMut, Vector3};

/// `‖p_a − p_b‖` (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, distance::Distance, point::Point};
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0; 3]).unwrap();
/// let tip = Point::new(&model, model.frame_id("ee").unwrap(), nalgebra::Vector3::zeros());
/// let mut d = Distance::to_world_point(tip, nalgebra::Vector3::new(0.0, 4.0, 0.0));
/// let mut f = [0.0];
/// d.value(&model, &data, &[0.0; 3], &mut f).unwrap();
/// assert!((f[0] - 5.0).abs() < 1e-12); // the stretched tip (3, 0, 0) is 5 m from (0, 4, 0)
/// ```
#[derive(Debug, Clone)]
pub struct Distance {
    /// The point whose distance is measured.
    pub a: Point,
    /// The point it is measured from (`None`: the fixed [`Distance::center`]).
    pub b: Option<Point>,
    /// The fixed world point when `b` is `None`, m.
    pub center: Vector3<f64>,
}

impl Distance {
    /// The distance from `a` to the fixed world point `center`.
    ///
    /// ```
    /// use nullspace::feature::{Feature, distance::Distance, point::Point};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let tool = Point::new(&model, model.frame_id("tool0").unwrap(), nalgebra::Vector3::zeros());
    /// assert_eq!(Distance::to_world_point(tool, nalgebra::Vector3::zeros()).dim(), 1);
    /// ```
    pub fn to_world_point(a: Point, center: Vector3<f64>) -> Self {
        Distance { a, b: None, center }
    }

    /// The distance between the points `a` and `b` of two frames.
    ///
    /// ```
    /// use nullspace::feature::{Feature, distance::Distance, point::Point};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let p = |n| Point::new(&model, model.frame_id(n).unwrap(), nalgebra::Vector3::zeros());
    /// assert_eq!(Distance::between(p("tool0"), p("base_link")).dim(), 1);
    /// ```
    pub fn between(a: Point, b: Point) -> Self {
        Distance {
            a,
            b: Some(b),
            center: Vector3::zeros(),
        }
    }

    /// `d = p_a − p_b` and `‖d‖`, or the error where the points meet.
    fn offset(&self, model: &Model, data: &Data) -> Result<(Vector3<f64>, f64)> {
        let pb = match &self.b {
            Some(b) => b.position(model, data)?,
            None => self.center,
        };
        let d = self.a.position(model, data)? - pb;
        let dist = d.norm();
        if !(dist > 1e-12) {
            return Err(Error::OutOfRange {
                what: "distance feature".into(),
                message: format!(
                    "the point is at {pb:?} (distance {dist:e}): the direction of its \
                     gradient is undefined"
                ),
            });
        }
        Ok((d, dist))
    }

    /// `ḋ` and `a_d` (velocities and accelerations at q̈ = 0 of a minus b).
    fn rates(&self, model: &Model, data: &Data) -> Result<(Vector3<f64>, Vector3<f64>)> {
        let (mut dd, mut acc) = (
            self.a.velocity(model, data)?,
            self.a.acceleration(model, data)?,
        );
        if let Some(b) = &self.b {
            dd -= b.velocity(model, data)?;
            acc -= b.acceleration(model, data)?;
        }
        Ok((dd, acc))
    }

    /// `out (+)= wᵀ (X_a − X_b)` over the linear rows of the points' 6×nv Jacobians
    /// (`jacobian_rate`: their time variations); `X_b = 0` for a fixed centre.
    fn rows(
        &mut self,
        model: &Model,
        data: &mut Data,
        w: &Vector3<f64>,
        rate: bool,
        out: &mut DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        let xb = match &mut self.b {
            Some(b) if rate => Some(b.full_jacobian_rate(model, data)?),
            Some(b) => Some(b.full_jacobian(model, data)?),
            None => None,
        };
        let xa = if rate {
            self.a.full_jacobian_rate(model, data)?
        } else {
            self.a.full_jacobian(model, data)?
        };
        for k in 0..out.ncols() {
            let mut x = w.x * xa[(0, k)] + w.y * xa[(1, k)] + w.z * xa[(2, k)];
            if let Some(xb) = xb {
                x -= w.x * xb[(0, k)] + w.y * xb[(1, k)] + w.z * xb[(2, k)];
            }
            out[(0, k)] = if rate { out[(0, k)] + x } else { x };
        }
        Ok(())
    }
}

impl Feature for Distance {
    fn dim(&self) -> usize {
        1
    }
    fn needs(&self) -> Needs {
        Needs::KINEMATICS
    }
    fn value(&mut self, model: &Model, data: &Data, _q: &[f64], out: &mut [f64]) -> Result<()> {
        let (_, dist) = self.offset(model, data)?;
        out.iter_mut().for_each(|o| *o = dist);
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        let (d, dist) = self.offset(model, data)?;
        self.rows(model, data, &(d / dist), false, &mut out)
    }
    fn drift(
        &mut self,
        model: &Model,
        data: &Data,
        _q: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let (d, dist) = self.offset(model, data)?;
        let u = d / dist;
        let (dd, acc) = self.rates(model, data)?;
        let along = u.dot(&dd);
        let x = u.dot(&acc) + (dd.norm_squared() - along * along) / dist;
        out.iter_mut().for_each(|o| *o = x);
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
        let (d, dist) = self.offset(model, data)?;
        let u = d / dist;
        let (dd, _) = self.rates(model, data)?;
        let u_dot = (dd - u * u.dot(&dd)) / dist;
        // u̇ᵀ J_d (written), then + uᵀ J̇_d
        self.rows(model, data, &u_dot, false, &mut out)?;
        self.rows(model, data, &u, true, &mut out)
    }
}
