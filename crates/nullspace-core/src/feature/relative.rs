//! The relative position of two frames: a point of frame `a` seen from a point of frame `b`,
//! in world axes.
//!
//! ```text
//! f = p_a − p_b                          (3 rows, world axes)
//! J = J_pa − J_pb                        (linear rows of the LOCAL_WORLD_ALIGNED point Jacobians)
//! J̇ q̇ = a_pa − a_pb                     (the points' classical accelerations at q̈ = 0)
//! ```
//!
//! Held at zero it is the closed loop "point of `a` on point of `b`"; with a target it keeps
//! two hands at a fixed offset; with bounds it keeps them within a box of each other. The
//! formulas are those of [`super::point`] applied to both points (Siciliano et al. 2009,
//! §3.1).

use super::point::{Point, copy_rows};
use super::{Feature, Needs};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::DMatrixViewMut;

/// `p_a − p_b`, world axes (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, point::Point, relative::RelativePosition};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let f = |n| Point::new(&model, model.frame_id(n).unwrap(), nalgebra::Vector3::zeros());
/// let rel = RelativePosition { a: f("tool0"), b: f("forearm_link") };
/// assert_eq!(rel.dim(), 3);
/// ```
#[derive(Debug, Clone)]
pub struct RelativePosition {
    /// The point whose position is measured.
    pub a: Point,
    /// The point it is measured from.
    pub b: Point,
}

impl Feature for RelativePosition {
    fn dim(&self) -> usize {
        3
    }
    fn needs(&self) -> Needs {
        Needs::KINEMATICS
    }
    fn value(&mut self, model: &Model, data: &Data, _q: &[f64], out: &mut [f64]) -> Result<()> {
        let d = self.a.position(model, data)? - self.b.position(model, data)?;
        out.copy_from_slice(d.as_slice());
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        _q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        copy_rows(&mut out, self.a.full_jacobian(model, data)?, 0);
        let jb = self.b.full_jacobian(model, data)?;
        for r in 0..3 {
            for k in 0..out.ncols() {
                out[(r, k)] -= jb[(r, k)];
            }
        }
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
        let d = self.a.acceleration(model, data)? - self.b.acceleration(model, data)?;
        out.copy_from_slice(d.as_slice());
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
        copy_rows(&mut out, self.a.full_jacobian_rate(model, data)?, 0);
        let jb = self.b.full_jacobian_rate(model, data)?;
        for r in 0..3 {
            for k in 0..out.ncols() {
                out[(r, k)] -= jb[(r, k)];
            }
        }
        Ok(())
    }
}
