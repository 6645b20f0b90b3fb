//! The translation joint (Pinocchio's `JointModelTranslation`): the child translates freely
//! in the joint frame without turning, `M_J(q) = (I, q)`, `S = [I₃; 0]`, q = (x, y, z),
//! v = (ẋ, ẏ, ż), on ℝ³ (nq = nv = 3; `integrate` is `q + v`). Three prismatic joints along
//! the joint frame's axes in one: its axes turn with the parent, as a prismatic joint's do,
//! so the kernels treat its columns as prismatic ones.

use super::{Kind, child_axes, column, unit};
use crate::spatial::Transform;
use crate::spatial::transform::mul_mv;
use nalgebra::Vector3;

/// The translation joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Translation;

impl Kind for Translation {
    const NAME: &'static str = "translation";
    const NQ: usize = 3;
    const NV: usize = 3;
    const Q_NAMES: &'static [&'static str] = &["x", "y", "z"];
    const V_NAMES: &'static [&'static str] = &["vx", "vy", "vz"];

    #[inline(always)]
    fn column_is_rotational(&self, _k: usize) -> bool {
        false
    }

    fn motion_subspace(&self, k: usize) -> [f64; 6] {
        column(unit(k), [0.0; 3])
    }

    #[inline(always)]
    fn apply(&self, m: &mut Transform, q: &[f64], axes: &mut [Vector3<f64>]) {
        let p = Vector3::new(super::get(q, 0), super::get(q, 1), super::get(q, 2));
        m.translation += mul_mv(&m.rotation, &p);
        child_axes(&m.rotation, 3, axes);
    }
}
