//! The relative pose of two frames against a wanted offset: the error of a weld, zero when
//! frame `b` sits at `a_from_b = (R_o, p_o)` in frame `a`.
//!
//! With the frames' world rotations `R_a`, `R_b`, the point `p_o` of `a` and the origin of
//! `b`:
//!
//! ```text
//! f = [p_b − p_a(p_o); vee((R − Rᵀ)/2)],   R = R_aᵀ R_b R_oᵀ        (6 rows)
//! ```
//!
//! The position rows are a [`super::relative`] position (`b`'s origin seen from `a`'s point
//! `p_o`, world axes). The orientation rows are `sin θ · axis` of the relative rotation error
//! `R` (the identity when welded). Since `Ṙ_x = [ω_x]× R_x` (world axes),
//!
//! ```text
//! Ṙ = R_aᵀ [ω_b − ω_a]× R_b R_oᵀ = [w]× R,        w = R_aᵀ (ω_b − ω_a),
//! ```
//!
//! and with the identity `[w]× M + Mᵀ [w]× = [(tr(M) I − M) w]×` (any 3×3 `M`),
//! `ḟ_rot = vee((Ṙ − Ṙᵀ)/2) = G w` with `G = ½ (tr(R) I − R)`. Hence
//!
//! ```text
//! J_rot   = G R_aᵀ (J_ω,b − J_ω,a)
//! J̇q̇_rot = Ġ w + G ẇ,   Ġ = ½ (tr(Ṙ) I − Ṙ),
//!           ẇ|q̈=0 = R_aᵀ (α_b − α_a − ω_a × (ω_b − ω_a))
//! J̇_rot   = Ṁ ΔJ_ω + M ΔJ̇_ω,   M = G R_aᵀ,   Ṁ = Ġ R_aᵀ − M [ω_a]×
//! ```
//!
//! (`ẇ` from `d/dt R_aᵀ = −R_aᵀ [ω_a]×`; `α` the angular drifts). `G = I` when welded; it is
//! singular only at a relative rotation of π, far from the weld (Siciliano et al.,
//! *Robotics: Modelling, Planning and Control*, 2009, §3.7.3 on the angle–axis orientation
//! error; Featherstone 2008, §8.3 on loop-closure constraints).

use super::point::Point;
use super::relative::RelativePosition;
use super::{Feature, Needs};
use crate::Result;
use crate::data::Data;
use crate::kinematics::{self, ReferenceFrame};
use crate::model::{FrameId, Model};
use crate::spatial::Transform;
use nalgebra::{DMatrixViewMut, Matrix3, Matrix6xX, Vector3};

/// The weld error of frame `b` against frame `a` (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, relative_pose::RelativePose};
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("ur5").unwrap();
/// let mut data = Data::new(&model);
/// let q = [0.1, -0.8, 1.2, 0.3, -0.4, 0.9];
/// kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
/// let (a, b) = (model.frame_id("base_link").unwrap(), model.frame_id("tool0").unwrap());
/// let at = |f| kinematics::frame_placement(&model, &data, f).unwrap();
/// let mut weld = RelativePose::new(&model, a, b, &(at(a).inverse() * at(b)));
/// let mut f = [1.0; 6];
/// weld.value(&model, &data, &q, &mut f).unwrap();
/// assert!(f.iter().all(|x| x.abs() < 1e-12)); // welded where it is
/// ```
#[derive(Debug, Clone)]
pub struct RelativePose {
    position: RelativePosition,
    a: FrameId,
    b: FrameId,
    offset_rotation: Matrix3<f64>,
    j_a: Matrix6xX<f64>,
    j_b: Matrix6xX<f64>,
    jd_a: Matrix6xX<f64>,
    jd_b: Matrix6xX<f64>,
}

impl RelativePose {
    /// Frame `b` against frame `a` with `a_from_b = offset` when welded, with its workspace
    /// for `model`. The rotation of `offset` is taken as given (a constraint checks it).
    ///
    /// ```
    /// use nullspace::feature::{Feature, relative_pose::RelativePose};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let f = |n| model.frame_id(n).unwrap();
    /// let weld = RelativePose::new(&model, f("base_link"), f("tool0"), &nullspace::spatial::Transform::identity());
    /// assert_eq!(weld.dim(), 6);
    /// ```
    pub fn new(model: &Model, a: FrameId, b: FrameId, offset: &Transform) -> Self {
        let nv = model.nv();
        RelativePose {
            position: RelativePosition {
                a: Point::new(model, b, Vector3::zeros()),
                b: Point::new(model, a, offset.translation),
            },
            a,
            b,
            offset_rotation: offset.rotation,
            j_a: Matrix6xX::zeros(nv),
            j_b: Matrix6xX::zeros(nv),
            jd_a: Matrix6xX::zeros(nv),
            jd_b: Matrix6xX::zeros(nv),
        }
    }

    /// The relative rotation `R = R_aᵀ R_b R_oᵀ` and `R_a`.
    fn rotations(&self, model: &Model, data: &Data) -> Result<(Matrix3<f64>, Matrix3<f64>)> {
        let ra = kinematics::frame_placement(model, data, self.a)?.rotation;
        let rb = kinematics::frame_placement(model, data, self.b)?.rotation;
        Ok((ra.transpose() * rb * self.offset_rotation.transpose(), ra))
    }

    /// `(G, Ġ, w, ẇ, ω_a)` of the module docs at the last velocities.
    #[allow(clippy::type_complexity)]
    fn rates(
        &self,
        model: &Model,
        data: &Data,
    ) -> Result<(
        Matrix3<f64>,
        Matrix3<f64>,
        Vector3<f64>,
        Vector3<f64>,
        Vector3<f64>,
        Matrix3<f64>,
    )> {
        let (r, ra) = self.rotations(model, data)?;
        let (_, wa) = kinematics::frame_velocity(model, data, self.a)?;
        let (_, wb) = kinematics::frame_velocity(model, data, self.b)?;
        let (_, alpha_a) = kinematics::frame_drift(model, data, self.a)?;
        let (_, alpha_b) = kinematics::frame_drift(model, data, self.b)?;
        let rel = wb - wa;
        let w = ra.transpose() * rel;
        let w_dot = ra.transpose() * (alpha_b - alpha_a - wa.cross(&rel));
        let g = half_trace_minus(&r);
        let g_dot = half_trace_minus(&(w.cross_matrix() * r));
        Ok((g, g_dot, w, w_dot, wa, ra))
    }
}

/// `vee((M − Mᵀ)/2)`.
fn vee_antisymmetric(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `½ (tr(M) I − M)`.
fn half_trace_minus(m: &Matrix3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * m.trace() - m) * 0.5
}

/// Adds `M (X_b − X_a)` over the angular rows of 6×nv matrices to rows 3..6 of `out`.
fn add_rotation_rows(
    out: &mut DMatrixViewMut<'_, f64>,
    m: &Matrix3<f64>,
    x_b: &Matrix6xX<f64>,
    x_a: &Matrix6xX<f64>,
) {
    for k in 0..3 {
        for c in 0..out.ncols() {
            out[(3 + k, c)] += (0..3)
                .map(|l| m[(k, l)] * (x_b[(3 + l, c)] - x_a[(3 + l, c)]))
                .sum::<f64>();
        }
    }
}

/// Zeroes rows 3..6 of `out`.
fn clear_rotation_rows(out: &mut DMatrixViewMut<'_, f64>) {
    for k in 3..6 {
        for c in 0..out.ncols() {
            out[(k, c)] = 0.0;
        }
    }
}

impl Feature for RelativePose {
    fn dim(&self) -> usize {
        6
    }
    fn needs(&self) -> Needs {
        Needs::KINEMATICS
    }
    fn value(&mut self, model: &Model, data: &Data, q: &[f64], out: &mut [f64]) -> Result<()> {
        let (pos, rot) = out.split_at_mut(3);
        self.position.value(model, data, q, pos)?;
        let (r, _) = self.rotations(model, data)?;
        rot.copy_from_slice(vee_antisymmetric(&r).as_slice());
        Ok(())
    }
    fn jacobian(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        self.position.jacobian(model, data, q, out.rows_mut(0, 3))?;
        let lwa = ReferenceFrame::LocalWorldAligned;
        kinematics::frame_jacobian(model, data, self.a, lwa, &mut self.j_a)?;
        kinematics::frame_jacobian(model, data, self.b, lwa, &mut self.j_b)?;
        let (r, ra) = self.rotations(model, data)?;
        let m = half_trace_minus(&r) * ra.transpose();
        clear_rotation_rows(&mut out);
        add_rotation_rows(&mut out, &m, &self.j_b, &self.j_a);
        Ok(())
    }
    fn drift(
        &mut self,
        model: &Model,
        data: &Data,
        q: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let (pos, rot) = out.split_at_mut(3);
        self.position.drift(model, data, q, v, pos)?;
        let (g, g_dot, w, w_dot, _, _) = self.rates(model, data)?;
        let acc = g_dot * w + g * w_dot;
        rot.copy_from_slice(acc.as_slice());
        Ok(())
    }
    fn jacobian_rate(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        v: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        self.position
            .jacobian_rate(model, data, q, v, out.rows_mut(0, 3))?;
        let (g, g_dot, _, _, wa, ra) = self.rates(model, data)?;
        let (lwa, zero) = (ReferenceFrame::LocalWorldAligned, Vector3::zeros());
        kinematics::frame_jacobian(model, data, self.a, lwa, &mut self.j_a)?;
        kinematics::frame_jacobian(model, data, self.b, lwa, &mut self.j_b)?;
        kinematics::point_jacobian_time_variation(model, data, self.a, &zero, &mut self.jd_a)?;
        kinematics::point_jacobian_time_variation(model, data, self.b, &zero, &mut self.jd_b)?;
        let m = g * ra.transpose();
        let m_dot = g_dot * ra.transpose() - m * wa.cross_matrix();
        clear_rotation_rows(&mut out);
        add_rotation_rows(&mut out, &m_dot, &self.j_b, &self.j_a);
        add_rotation_rows(&mut out, &m, &self.jd_b, &self.jd_a);
        Ok(())
    }
}
