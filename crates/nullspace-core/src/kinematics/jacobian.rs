use super::ReferenceFrame;
use super::fk::{forward_kinematics_jacobians_theta, write_column};
use crate::data::Data;
use crate::model::{FrameId, Model};
use crate::{Error, Result};
use nalgebra::{Matrix3, Matrix6xX, Vector3};

/// Forward kinematics plus the WORLD-convention Jacobian column of every joint (Pinocchio's
/// `computeJointJacobians`). Frame Jacobians are then read with [`frame_jacobian`].
/// Does not allocate.
///
/// Column of joint j, with axis `a_j` and origin `o_j` in world coordinates: revolute
/// `[o_j × a_j; a_j]`, prismatic `[a_j; 0]` (spatial velocity at the world origin).
///
/// # Errors
///
/// As [`forward_kinematics`](super::forward_kinematics): a `q` of the wrong length or not
/// finite.
///
/// # Examples
///
/// ```
/// use nalgebra::Matrix6xX;
/// use nullspace::{builtin, kinematics::{self, ReferenceFrame}, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0, 0.5]).unwrap();
/// let mut j = Matrix6xX::zeros(model.nv());
/// let ee = model.frame_id("ee").unwrap();
/// kinematics::frame_jacobian(&model, &mut data, ee, ReferenceFrame::World, &mut j).unwrap();
/// assert_eq!(j.shape(), (6, 2));
/// assert_eq!(j[(5, 1)], 0.0); // the prismatic joint has no angular part
/// ```
pub fn compute_joint_jacobians(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    data.check_model(model)?;
    model.check_configuration(q)?;
    model.map_positions(q, &mut data.theta);
    forward_kinematics_jacobians_theta(model, data);
    Ok(())
}

#[inline]
pub(crate) fn fill_joint_columns(model: &Model, data: &mut Data) {
    data.computed |= Data::JACOBIANS;
    if model.is_euclidean() {
        fill_columns_with::<true>(model, data);
    } else {
        fill_columns_with::<false>(model, data);
    }
}

/// [`fill_joint_columns`]; `E`: every joint has one degree of freedom ([`crate::model::Joint::dofs`]).
#[inline(always)]
fn fill_columns_with<const E: bool>(model: &Model, data: &mut Data) {
    for (i, joint) in model.joints.iter().enumerate() {
        let p = data.world_from_body[i + 1].translation;
        let (c0, nv) = joint.dofs::<E>(i);
        for (k, c) in (c0..c0 + nv).enumerate() {
            let rotational = joint.model.column_is_rotational(k);
            let a = data.joint_axis_world[c];
            write_column(&mut data.joint_jacobian_world, c, rotational, &p, &a);
        }
    }
}

/// The 6×nv Jacobian of a frame, rows `[linear; angular]`, in the given convention, from
/// the joint Jacobians of the last [`compute_joint_jacobians`]. `out` must be `6 × nv`.
/// Does not allocate.
///
/// LOCAL_WORLD_ALIGNED linear rows `v − p_f × ω` from the WORLD columns, LOCAL
/// `blockdiag(R_fᵀ, R_fᵀ) J_lwa`, then `J_q = J_θ T` (see the [module docs](crate::kinematics)).
///
/// # Errors
///
/// [`crate::Error::OutOfRange`] for a frame id out of range, [`crate::Error::Dimension`] when
/// `out` is not 6 × nv.
///
/// # Examples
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
    data.check_model(model)?;
    data.require(Data::JACOBIANS, "frame_jacobian")?;
    let f = model.frame(frame)?;
    let placement = f
        .zeros
        .compose(&data.world_from_body[f.body], &f.body_from_frame);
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
///
/// For the world point `p = world_from_frame · point`, linear rows `v_world − p × ω`.
///
/// # Errors
///
/// As [`frame_jacobian`].
///
/// # Examples
///
/// ```
/// use nalgebra::{Matrix6xX, Vector3};
/// use nullspace::{builtin, kinematics::{self, ReferenceFrame}, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.3, 1.2, -0.5]).unwrap();
/// let (tip2, ee) = (model.frame_id("link2_tip").unwrap(), model.frame_id("ee").unwrap());
/// // 1 m back along link 3 from the end-effector is the end of link 2 (joint 3's axis)
/// let (mut a, mut b) = (Matrix6xX::zeros(3), Matrix6xX::zeros(3));
/// kinematics::point_jacobian(&model, &mut data, ee, &Vector3::new(-1.0, 0.0, 0.0), ReferenceFrame::LocalWorldAligned, &mut a).unwrap();
/// kinematics::frame_jacobian(&model, &mut data, tip2, ReferenceFrame::LocalWorldAligned, &mut b).unwrap();
/// assert!((a.rows(0, 3) - b.rows(0, 3)).amax() < 1e-12); // same point, same velocity
/// assert!((a[(5, 2)] - 1.0).abs() < 1e-12 && b[(5, 2)] == 0.0); // but ω of link 3 vs link 2
/// ```
pub fn point_jacobian(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point: &Vector3<f64>,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) -> Result<()> {
    data.check_model(model)?;
    data.require(Data::JACOBIANS, "point_jacobian")?;
    let f = model.frame(frame)?;
    let placement = f
        .zeros
        .compose(&data.world_from_body[f.body], &f.body_from_frame);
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
    // one loop per (Euclidean, convention): the convention's test and the rotation's
    // registers stay out of the loops that do not need them
    const W: u8 = 0;
    const A: u8 = 1;
    const L: u8 = 2;
    let args = (model, data, body, p, rotation, out);
    match (model.is_euclidean(), reference) {
        (true, ReferenceFrame::World) => jacobian_at_with::<true, W>(args),
        (true, ReferenceFrame::LocalWorldAligned) => jacobian_at_with::<true, A>(args),
        (true, ReferenceFrame::Local) => jacobian_at_with::<true, L>(args),
        (false, ReferenceFrame::World) => jacobian_at_with::<false, W>(args),
        (false, ReferenceFrame::LocalWorldAligned) => jacobian_at_with::<false, A>(args),
        (false, ReferenceFrame::Local) => jacobian_at_with::<false, L>(args),
    }
}

/// The arguments of [`jacobian_at`] but the convention.
type JacobianArgs<'a> = (
    &'a Model,
    &'a mut Data,
    usize,
    &'a Vector3<f64>,
    &'a Matrix3<f64>,
    &'a mut Matrix6xX<f64>,
);

/// [`jacobian_at`]; `E`: every joint has one degree of freedom ([`crate::model::Joint::dofs`]);
/// `R`: the convention (0 WORLD, 1 LOCAL_WORLD_ALIGNED, 2 LOCAL).
#[inline(always)]
fn jacobian_at_with<const E: bool, const R: u8>(args: JacobianArgs<'_>) -> Result<()> {
    let (model, data, body, p, rotation, out) = args;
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
    // the columns as plain slices (6 values per joint velocity, column-major). The chain is
    // walked from the body to the root, so its columns come in decreasing order: the
    // columns between two of its joints (and before the first) are zeroed as the walk
    // passes them, each entry written once (no memset of the whole matrix, which the C
    // library does with `rep stosb` beyond 2 KiB)
    let src = data.joint_jacobian_world.as_slice();
    let dst = target.as_mut_slice();
    let r = rotation.as_slice();
    let mut end = dst.len() / 6;
    let mut b = body;
    // b = 0 (the world) wraps to an index out of range: the end of the walk
    while let Some(joint) = model.joints.get(b.wrapping_sub(1)) {
        let (c0, nv) = joint.dofs::<E>(b - 1);
        let c1 = c0 + nv;
        if c1 < end
            && let Some(gap) = dst.get_mut(6 * c1..6 * end)
        {
            gap.fill(0.0);
        }
        for c in c0..c1 {
            if let (Some(s), Some(d)) = (src.get(6 * c..6 * c + 6), dst.get_mut(6 * c..6 * c + 6)) {
                d.copy_from_slice(&column_in::<R>(r, p, s));
            }
        }
        end = end.min(c0);
        b = joint.parent;
    }
    if end > 0
        && let Some(gap) = dst.get_mut(..6 * end)
    {
        gap.fill(0.0);
    }
    if !identity {
        times_coordinate_map(&data.jacobian_theta, &model.coordinates.matrix, out);
    }
    Ok(())
}

/// One WORLD Jacobian column `s = [v; ω]` (spatial velocity at the world origin) in the
/// convention `R` (as in [`jacobian_at_with`]) at the point `p`, `r` the frame's rotation (column-major):
/// LOCAL_WORLD_ALIGNED `[v − p × ω; ω]`, LOCAL `[Rᵀ (v − p × ω); Rᵀ ω]`.
#[inline(always)]
fn column_in<const R: u8>(r: &[f64], p: &Vector3<f64>, s: &[f64]) -> [f64; 6] {
    let (vx, vy, vz, wx, wy, wz) = (s[0], s[1], s[2], s[3], s[4], s[5]);
    if R == 0 {
        return [vx, vy, vz, wx, wy, wz];
    }
    // v − p × ω
    let lx = vx - (p.y * wz - p.z * wy);
    let ly = vy - (p.z * wx - p.x * wz);
    let lz = vz - (p.x * wy - p.y * wx);
    if R == 1 {
        return [lx, ly, lz, wx, wy, wz];
    }
    // Rᵀ x: the dot products of the columns of R with x
    let rt = |x: f64, y: f64, z: f64, k: usize| r[3 * k] * x + r[3 * k + 1] * y + r[3 * k + 2] * z;
    [
        rt(lx, ly, lz, 0),
        rt(lx, ly, lz, 1),
        rt(lx, ly, lz, 2),
        rt(wx, wy, wz, 0),
        rt(wx, wy, wz, 1),
        rt(wx, wy, wz, 2),
    ]
}

/// `out = j_theta · T` (J_q = J_θ T), skipping the zeros of T; no allocation (nalgebra's
/// `gemm` may allocate packing buffers).
#[inline]
pub(crate) fn times_coordinate_map(
    j_theta: &Matrix6xX<f64>,
    t: &nalgebra::DMatrix<f64>,
    out: &mut Matrix6xX<f64>,
) {
    out.as_mut_slice().fill(0.0);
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
