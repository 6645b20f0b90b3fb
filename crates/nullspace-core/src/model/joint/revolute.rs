//! The revolute joint (URDF `revolute` and `continuous`): rotation by θ about a unit axis `a`
//! of the joint frame, `M_J(θ) = (R(a, θ), 0)`, `S = [0; a]`, q = θ, v = θ̇, on the real line
//! (a continuous joint is a revolute joint without position limits, as in Pinocchio's
//! `JointModelRevolute`; Featherstone 2008, table 4.1).
//!
//! A coordinate axis is a fast path: `R ← R Rot(θ)` turns two columns of `R` in their plane
//! (4 multiplications per column) instead of multiplying by a general rotation.

use super::{Axis, Kind, column};
use crate::spatial::transform::{mul_mm, mul_mv};
use crate::spatial::{Transform, rotation_about_axis_sc, sin_cos};
use nalgebra::{Matrix3, Vector3};

/// A revolute joint about its axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Revolute(pub(crate) Axis);

impl Kind for Revolute {
    const NAME: &'static str = "revolute";
    const NQ: usize = 1;
    const NV: usize = 1;
    const HAS_AXIS: bool = true;

    #[inline(always)]
    fn column_is_rotational(&self, _k: usize) -> bool {
        true
    }

    fn motion_subspace(&self, _k: usize) -> [f64; 6] {
        let a = self.0.vector();
        column([0.0; 3], [a.x, a.y, a.z])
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
        let (s, c) = sin_cos(theta);
        self.apply_1dof_sc(m, theta, (s, c))
    }

    #[inline(always)]
    fn apply_1dof_sc(&self, m: &mut Transform, _theta: f64, (s, c): (f64, f64)) -> Vector3<f64> {
        let r = &mut m.rotation;
        match &self.0 {
            Axis::Z => {
                rotate_columns(r, 0, 1, s, c);
                r.column(2).into()
            }
            Axis::X => {
                rotate_columns(r, 1, 2, s, c);
                r.column(0).into()
            }
            Axis::Y => {
                rotate_columns(r, 2, 0, s, c);
                r.column(1).into()
            }
            Axis::Other(axis) => {
                let a = mul_mv(r, axis);
                *r = mul_mm(r, &rotation_about_axis_sc(axis, s, c));
                a
            }
        }
    }
}

/// `R ← R · Rot` for a rotation in the plane of columns `i → j` (about the third axis):
/// `col_i' = c col_i + s col_j`, `col_j' = −s col_i + c col_j`.
#[inline(always)]
fn rotate_columns(r: &mut Matrix3<f64>, i: usize, j: usize, s: f64, c: f64) {
    let d = r.as_mut_slice();
    for k in 0..3 {
        let (a, b) = (d[3 * i + k], d[3 * j + k]);
        d[3 * i + k] = c * a + s * b;
        d[3 * j + k] = c * b - s * a;
    }
}
