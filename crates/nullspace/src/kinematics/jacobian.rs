use super::ReferenceFrame;
use super::fk::forward_kinematics_theta;
use crate::data::Data;
use crate::error::check_vector;
use crate::model::{FrameId, Model};
use crate::spatial::transform::mul_mv;
use crate::{Error, Result};
use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// Forward kinematics plus the WORLD-convention Jacobian column of every joint (Pinocchio's
/// `computeJointJacobians`). Frame Jacobians are then read with [`frame_jacobian`].
/// Does not allocate.
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    check_vector("q", q, model.nq())?;
    model.map_positions(q, &mut data.theta);
    forward_kinematics_theta(model, data);
    fill_joint_columns(model, data);
    Ok(())
}

#[inline]
pub(crate) fn fill_joint_columns(model: &Model, data: &mut Data) {
    for (i, joint) in model.joints.iter().enumerate() {
        let b = i + 1;
        let a = data.joint_axis_world[b];
        let col = data.joint_jacobian_world.column_mut(i);
        let col = col.data.into_slice_mut();
        if joint.kind.is_rotational() {
            let p = data.world_from_body[b].translation;
            let l = p.cross(&a);
            col[0] = l.x;
            col[1] = l.y;
            col[2] = l.z;
            col[3] = a.x;
            col[4] = a.y;
            col[5] = a.z;
        } else {
            col[0] = a.x;
            col[1] = a.y;
            col[2] = a.z;
            col[3] = 0.0;
            col[4] = 0.0;
            col[5] = 0.0;
        }
    }
}

/// The 6×nv Jacobian of a frame, rows `[linear; angular]`, in the given convention, from
/// the joint Jacobians of the last [`compute_joint_jacobians`]. `out` must be `6 × nv`.
/// Does not allocate.
///
/// ```
/// use nullspace::{builtin, kinematics::{self, ReferenceFrame}, Data};
/// use nalgebra::Matrix6xX;
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// let q = [0.3, 1.2, -0.5];
/// kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let mut j = Matrix6xX::zeros(model.nv());
/// kinematics::frame_jacobian(&model, &mut data, ee, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
/// // the exam's J1 in absolute angles: first row (−sin q1, −sin q2, −sin q3)
/// assert!((j[(0, 1)] + 1.2f64.sin()).abs() < 1e-12);
/// ```
pub fn frame_jacobian(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) -> Result<()> {
    let f = model.frame(frame)?;
    let placement = data.world_from_body[f.body].compose(&f.body_from_frame);
    jacobian_at(
        model,
        data,
        f.body,
        &placement.translation,
        &placement.rotation,
        reference,
        out,
    )
}

/// The 6×nv Jacobian of a point given in a frame's coordinates (`point` in m): linear rows
/// the velocity of that point, angular rows ω, in the given convention (for LOCAL, the
/// axes of the frame). Needs a prior [`compute_joint_jacobians`]. Does not allocate.
pub fn point_jacobian(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point: &Vector3<f64>,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) -> Result<()> {
    let f = model.frame(frame)?;
    let placement = data.world_from_body[f.body].compose(&f.body_from_frame);
    let p = placement.transform_point(point);
    jacobian_at(model, data, f.body, &p, &placement.rotation, reference, out)
}

fn jacobian_at(
    model: &Model,
    data: &mut Data,
    body: usize,
    p: &Vector3<f64>,
    rotation: &Matrix3<f64>,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) -> Result<()> {
    if out.ncols() != model.nv() {
        return Err(Error::Dimension {
            what: "Jacobian columns".into(),
            expected: model.nv(),
            got: out.ncols(),
        });
    }
    let identity = model.coordinates.identity;
    let target: &mut Matrix6xX<f64> = if identity {
        out
    } else {
        &mut data.jacobian_theta
    };
    target.fill(0.0);
    let rt = rotation.transpose();
    let mut b = body;
    while b != 0 {
        let i = b - 1;
        let src = data.joint_jacobian_world.column(i);
        let src = src.as_slice();
        let mut lin = Vector3::new(src[0], src[1], src[2]);
        let mut ang = Vector3::new(src[3], src[4], src[5]);
        match reference {
            ReferenceFrame::World => {}
            ReferenceFrame::LocalWorldAligned => lin -= p.cross(&ang),
            ReferenceFrame::Local => {
                lin -= p.cross(&ang);
                lin = mul_mv(&rt, &lin);
                ang = mul_mv(&rt, &ang);
            }
        }
        let mut col = target.column_mut(i);
        col[0] = lin.x;
        col[1] = lin.y;
        col[2] = lin.z;
        col[3] = ang.x;
        col[4] = ang.y;
        col[5] = ang.z;
        b = model.joints[i].parent;
    }
    if !identity {
        times_coordinate_map(&data.jacobian_theta, &model.coordinates.matrix, out);
    }
    Ok(())
}

/// `out = j_theta · T` (J_q = J_θ T), skipping the zeros of T; no allocation (nalgebra's
/// `gemm` may allocate packing buffers).
#[inline]
pub(crate) fn times_coordinate_map(
    j_theta: &Matrix6xX<f64>,
    t: &nalgebra::DMatrix<f64>,
    out: &mut Matrix6xX<f64>,
) {
    out.fill(0.0);
    for c in 0..t.ncols() {
        let mut dst = out.column_mut(c);
        for k in 0..t.nrows() {
            let w = t[(k, c)];
            if w != 0.0 {
                dst.axpy(w, &j_theta.column(k), 1.0);
            }
        }
    }
}
