use super::fk::forward_kinematics_theta;
use crate::Result;
use crate::data::Data;
use crate::error::check_vector;
use crate::model::{FrameId, JointModel, Model};
use nalgebra::Vector3;

/// Forward kinematics, body velocities and the accelerations at zero joint acceleration
/// (the drift), for `q` and `v` in generalized coordinates. Read the results per frame with
/// [`frame_velocity`] and [`frame_drift`]. Does not allocate.
///
/// The recursion is in the [module docs](crate::kinematics) (outward pass, `r = p_b − p_p`).
///
/// # Errors
///
/// [`crate::Error::Dimension`] when `q` is not of length nq or `v` of length nv,
/// [`crate::Error::NonFinite`] for a NaN or infinite entry.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// // spinning the whole stretched arm at 2 rad/s: the tip's drift is −ω² r (centripetal)
/// kinematics::compute_velocities_and_drift(&model, &mut data, &[0.0; 3], &[2.0; 3]).unwrap();
/// let (acc, alpha) = kinematics::frame_drift(&model, &data, model.frame_id("ee").unwrap()).unwrap();
/// assert!((acc.x + 4.0 * 3.0).abs() < 1e-12 && acc.y.abs() < 1e-12);
/// assert_eq!(alpha.norm(), 0.0);
/// ```
pub fn compute_velocities_and_drift(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<()> {
    data.check_model(model)?;
    model.check_configuration(q)?;
    check_vector("v", v, model.nv())?;
    model.map_positions(q, &mut data.theta);
    model.map_velocities(v, &mut data.theta_dot);
    forward_kinematics_theta(model, data);
    data.computed |= Data::VELOCITIES;
    if model.is_euclidean() {
        velocities_and_drift_with::<true>(model, data);
    } else {
        velocities_and_drift_with::<false>(model, data);
    }
    Ok(())
}

/// The outward pass of [`compute_velocities_and_drift`]; `E`: every joint has one degree of
/// freedom ([`crate::model::Joint::dofs`]).
#[inline(always)]
fn velocities_and_drift_with<const E: bool>(model: &Model, data: &mut Data) {
    for (i, joint) in model.joints.iter().enumerate() {
        let b = i + 1;
        let p = joint.parent;
        let (c0, nv) = joint.dofs::<E>(i);
        if !E && joint.model.is_rigid_motion() {
            rigid_motion_drift(data, b, p, c0, nv, &joint.model);
            continue;
        }
        // a θ̇: the joint's world velocity, angular (rotational joints) or linear
        let mut a = data.joint_axis_world[c0] * data.theta_dot[c0];
        for c in c0 + 1..c0 + nv {
            a += data.joint_axis_world[c] * data.theta_dot[c];
        }
        let [wp, mut v, mut dw, mut dv] = carried(data, b, p);
        let mut w = wp;
        let wxa = wp.cross(&a);
        if joint.model.column_is_rotational(0) {
            w += a;
            dw += wxa;
        } else {
            v += a;
            dv += wxa * 2.0;
        }
        data.angular_velocity[b] = w;
        data.origin_velocity[b] = v;
        data.angular_drift[b] = dw;
        data.origin_drift[b] = dv;
    }
}

/// The velocity and drift step of a free-flyer or planar joint of body `b` (parent `p`, `nv`
/// velocities from `c0`): its linear axes move with the child, so `ȧ = ω_b × a` where a
/// prismatic joint's axis has `ω_p × a`: `v̇_b += (ω_p + ω_b) × v_J` instead of `2 ω_p × v_J`.
#[inline]
fn rigid_motion_drift(
    data: &mut Data,
    b: usize,
    p: usize,
    c0: usize,
    nv: usize,
    model: &JointModel,
) {
    let mut lin = Vector3::zeros();
    let mut ang = Vector3::zeros();
    for k in 0..nv {
        let a = data.joint_axis_world[c0 + k] * data.theta_dot[c0 + k];
        if model.column_is_rotational(k) {
            ang += a;
        } else {
            lin += a;
        }
    }
    let [wp, v, dw, dv] = carried(data, b, p);
    let w = wp + ang;
    data.angular_velocity[b] = w;
    data.origin_velocity[b] = v + lin;
    data.angular_drift[b] = dw + wp.cross(&ang);
    data.origin_drift[b] = dv + (wp + w).cross(&lin);
}

/// The parent's motion carried rigidly to body `b`'s origin, `r = p_b − p_p`:
/// `[ω_p, v_p + ω_p × r, ω̇_p, v̇_p + ω̇_p × r + ω_p × (ω_p × r)]`.
#[inline(always)]
fn carried(data: &Data, b: usize, p: usize) -> [Vector3<f64>; 4] {
    let r = data.world_from_body[b].translation - data.world_from_body[p].translation;
    let (wp, vp, dwp, dvp) = (
        data.angular_velocity[p],
        data.origin_velocity[p],
        data.angular_drift[p],
        data.origin_drift[p],
    );
    let wxr = wp.cross(&r);
    [wp, vp + wxr, dwp, dvp + dwp.cross(&r) + wp.cross(&wxr)]
}

/// [`compute_velocities_and_drift`] plus the joint Jacobian columns of
/// [`compute_joint_jacobians`](super::compute_joint_jacobians), with one forward kinematics
/// pass for both. Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] when `q` is not of length nq or `v` of length nv,
/// [`crate::Error::NonFinite`] for a NaN or infinite entry.
///
/// # Examples
///
/// ```
/// use nalgebra::Matrix6xX;
/// use nullspace::{builtin, kinematics::{self, ReferenceFrame}, Data};
/// let model = builtin::load("ur5").unwrap();
/// let (q, v) = ([0.1, -0.8, 1.2, 0.3, -0.4, 0.9], [0.5, -0.2, 0.3, 1.0, 0.4, -0.6]);
/// let mut both = Data::new(&model);
/// kinematics::compute_jacobians_velocities_and_drift(&model, &mut both, &q, &v).unwrap();
/// let mut apart = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut apart, &q).unwrap();
/// let f = model.frame_id("tool0").unwrap();
/// let (mut a, mut b) = (Matrix6xX::zeros(6), Matrix6xX::zeros(6));
/// kinematics::frame_jacobian(&model, &mut both, f, ReferenceFrame::Local, &mut a).unwrap();
/// kinematics::frame_jacobian(&model, &mut apart, f, ReferenceFrame::Local, &mut b).unwrap();
/// assert!((a - b).amax() < 1e-12);
/// ```
pub fn compute_jacobians_velocities_and_drift(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<()> {
    data.check_model(model)?;
    compute_velocities_and_drift(model, data, q, v)?;
    super::jacobian::fill_joint_columns(model, data);
    Ok(())
}

/// `(ṗ, ω)` of a frame origin in world axes (LOCAL_WORLD_ALIGNED), from the last
/// [`compute_velocities_and_drift`]: `ṗ = J_lin q̇`, `ω = J_ang q̇` (LOCAL_WORLD_ALIGNED).
///
/// # Errors
///
/// [`crate::Error::OutOfRange`] for a frame id out of range.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// // the prismatic joint extends at 0.5 m/s along x while the arm does not turn
/// kinematics::compute_velocities_and_drift(&model, &mut data, &[0.0, 1.0], &[0.0, 0.5]).unwrap();
/// let (pdot, omega) = kinematics::frame_velocity(&model, &data, model.frame_id("ee").unwrap()).unwrap();
/// assert!((pdot.x - 0.5).abs() < 1e-15 && omega.norm() == 0.0);
/// ```
pub fn frame_velocity(
    model: &Model,
    data: &Data,
    frame: FrameId,
) -> Result<(Vector3<f64>, Vector3<f64>)> {
    data.check_model(model)?;
    data.require(Data::VELOCITIES, "frame_velocity")?;
    let f = model.frame(frame)?;
    let b = f.body;
    let r = data.world_from_body[b].rotation * f.body_from_frame.translation;
    let w = data.angular_velocity[b];
    Ok((data.origin_velocity[b] + w.cross(&r), w))
}

/// The drift `J̇(q, q̇) q̇` of a frame, `(linear, angular)` in world axes
/// (LOCAL_WORLD_ALIGNED): the classical acceleration of the frame origin and the angular
/// acceleration when `q̈ = 0`. From the last [`compute_velocities_and_drift`].
///
/// `J̇q̇ = [v̇_b + ω̇_b × r_f + ω_b × (ω_b × r_f); ω̇_b]` (see the [module docs](crate::kinematics)),
/// so that `p̈ = J q̈ + J̇q̇`.
///
/// # Errors
///
/// [`crate::Error::OutOfRange`] for a frame id out of range.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// // turning at ω = 1 rad/s while extending at ḋ = 0.5 m/s: Coriolis 2ω ḋ across, ω² q2 inward
/// kinematics::compute_velocities_and_drift(&model, &mut data, &[0.0, 2.0], &[1.0, 0.5]).unwrap();
/// let (acc, _) = kinematics::frame_drift(&model, &data, model.frame_id("ee").unwrap()).unwrap();
/// assert!((acc.x + 2.0).abs() < 1e-12 && (acc.y - 1.0).abs() < 1e-12);
/// ```
pub fn frame_drift(
    model: &Model,
    data: &Data,
    frame: FrameId,
) -> Result<(Vector3<f64>, Vector3<f64>)> {
    data.check_model(model)?;
    data.require(Data::VELOCITIES, "frame_drift")?;
    let f = model.frame(frame)?;
    let b = f.body;
    let r = data.world_from_body[b].rotation * f.body_from_frame.translation;
    let (w, dw) = (data.angular_velocity[b], data.angular_drift[b]);
    Ok((
        data.origin_drift[b] + dw.cross(&r) + w.cross(&w.cross(&r)),
        dw,
    ))
}

/// The time derivative `J̇(q, q̇)` of the LOCAL_WORLD_ALIGNED Jacobian of a point given in a
/// frame's coordinates (6×nv, rows `[linear; angular]`), from the last
/// [`compute_velocities_and_drift`]; `J̇ q̇` equals [`frame_drift`] for the frame origin.
///
/// Column of joint j (axis a_j, origin o_j, body angular velocity ω_j), with p the point and
/// ȧ_j = ω_j × a_j (the axis is fixed in the joint's body):
/// revolute `[ȧ_j × (p − o_j) + a_j × (ṗ − ȯ_j); ȧ_j]`, prismatic `[ȧ_j; 0]`. In generalized
/// coordinates `J̇_q = J̇_θ T`. `out` must be 6×nv. Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] when `out` is not 6×nv, [`crate::Error::OutOfRange`] for an
/// out-of-range frame id.
///
/// # Examples
///
/// ```
/// use nalgebra::{DVector, Matrix6xX, Vector3};
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// let (q, v) = ([0.3, 1.2, -0.5], [0.7, -0.2, 1.1]);
/// kinematics::compute_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let mut jdot = Matrix6xX::zeros(model.nv());
/// kinematics::point_jacobian_time_variation(&model, &mut data, ee, &Vector3::zeros(), &mut jdot).unwrap();
/// let (acc, alpha) = kinematics::frame_drift(&model, &data, ee).unwrap();
/// let jdot_v = jdot * DVector::from_column_slice(&v); // J̇ q̇ = the drift
/// assert!((jdot_v.fixed_rows::<3>(0) - acc).norm() < 1e-12);
/// assert!((jdot_v.fixed_rows::<3>(3) - alpha).norm() < 1e-12);
/// ```
pub fn point_jacobian_time_variation(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point: &Vector3<f64>,
    out: &mut nalgebra::Matrix6xX<f64>,
) -> Result<()> {
    data.check_model(model)?;
    data.require(Data::VELOCITIES, "point_jacobian_time_variation")?;
    if out.ncols() != model.nv() {
        return Err(crate::Error::Dimension {
            what: "Jacobian time variation columns".into(),
            expected: model.nv(),
            got: out.ncols(),
        });
    }
    let f = model.frame(frame)?;
    let b = f.body;
    let placement = data.world_from_body[b].compose(&f.body_from_frame);
    let p = placement.transform_point(point);
    let r = p - data.world_from_body[b].translation;
    let pdot = data.origin_velocity[b] + data.angular_velocity[b].cross(&r);
    let identity = model.coordinates.identity;
    let target = if identity {
        &mut *out
    } else {
        &mut data.jacobian_theta
    };
    target.as_mut_slice().fill(0.0);
    let mut a = b;
    while a != 0 {
        let joint = &model.joints[a - 1];
        let w = data.angular_velocity[a];
        for (k, c) in (joint.idx_v..joint.idx_v + joint.model.nv()).enumerate() {
            let axis = data.joint_axis_world[c];
            let adot = w.cross(&axis);
            let (lin, ang) = if joint.model.column_is_rotational(k) {
                let o = data.world_from_body[a].translation;
                let odot = data.origin_velocity[a];
                (adot.cross(&(p - o)) + axis.cross(&(pdot - odot)), adot)
            } else {
                (adot, Vector3::zeros())
            };
            for k in 0..3 {
                target[(k, c)] = lin[k];
                target[(k + 3, c)] = ang[k];
            }
        }
        a = joint.parent;
    }
    if !identity {
        super::jacobian::times_coordinate_map(&data.jacobian_theta, &model.coordinates.matrix, out);
    }
    Ok(())
}
