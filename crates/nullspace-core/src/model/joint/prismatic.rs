//! The prismatic joint (URDF `prismatic`): translation by `a x` along a unit axis `a` of the
//! joint frame, `M_J(x) = (I, a x)`, `S = [a; 0]`, q = x, v = ẋ, on the real line
//! (Featherstone 2008, table 4.1; Pinocchio's `JointModelPrismatic`).

use super::{Axis, Kind, column};
use crate::spatial::Transform;
use crate::spatial::transform::mul_mv;
use nalgebra::Vector3;

/// A prismatic joint along its axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Prismatic(pub(crate) Axis);

impl Kind for Prismatic {
    const NAME: &'static str = "prismatic";
    const NQ: usize = 1;
    const NV: usize = 1;
    const HAS_AXIS: bool = true;

    #[inline(always)]
    fn column_is_rotational(&self, _k: usize) -> bool {
        false
    }

    fn motion_subspace(&self, _k: usize) -> [f64; 6] {
        let a = self.0.vector();
        column([a.x, a.y, a.z], [0.0; 3])
    }

    #[inline(always)]
    fn apply(&self, m: &mut Transform, q: &[f64], axes: &mut [Vector3<f64>]) {
        let a = self.apply_1dof(m, super::get(q, 0));
        if let Some(out) = axes.first_mut() {
            *out = a;
        }
    }

    #[inline(always)]
    fn apply_1dof(&self, m: &mut Transform, theta: f64) -> Vector3<f64> {
        let r = &m.rotation;
        let a: Vector3<f64> = match &self.0 {
            Axis::X => r.column(0).into(),
            Axis::Y => r.column(1).into(),
            Axis::Z => r.column(2).into(),
            Axis::Other(axis) => mul_mv(r, axis),
        };
        m.translation += a * theta;
        a
    }
}
