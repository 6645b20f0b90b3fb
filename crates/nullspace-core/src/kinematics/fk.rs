use crate::Result;
use crate::data::Data;
use crate::model::{FrameId, Model};
use crate::spatial::Transform;
use crate::spatial::sin_cos_lanes;

/// Placements of every body for the generalized coordinates `q` (length `nq`).
/// Results: [`Data::body_placements`]. Does not allocate.
///
/// `world_from_b = world_from_parent · parent_from_joint_b · motion_b(θ_b)`, θ = T q + θ0
/// (Featherstone 2008, §4.1; see the [module docs](crate::kinematics)).
///
/// # Errors
///
/// [`crate::Error::Dimension`] when `q.len() != nq`, [`crate::Error::NonFinite`] for a NaN
/// or infinite entry.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::forward_kinematics(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
/// assert_eq!(data.body_placements().len(), 4);
/// ```
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    data.check_model(model)?;
    model.check_configuration(q)?;
    model.map_positions(q, &mut data.theta);
    forward_kinematics_theta(model, data);
    Ok(())
}

/// Forward kinematics from `data.theta`.
#[inline]
pub(crate) fn forward_kinematics_theta(model: &Model, data: &mut Data) {
    data.computed = Data::PLACED;
    if model.is_euclidean() {
        fk_with::<true, false>(model, data);
    } else {
        fk_with::<false, false>(model, data);
    }
}

/// [`forward_kinematics_theta`] and the WORLD Jacobian column of every joint
/// ([`super::jacobian::compute_joint_jacobians`]) in the same pass over the joints.
#[inline]
pub(crate) fn forward_kinematics_jacobians_theta(model: &Model, data: &mut Data) {
    data.computed = Data::PLACED | Data::JACOBIANS;
    if model.is_euclidean() {
        fk_with::<true, true>(model, data);
    } else {
        fk_with::<false, true>(model, data);
    }
}

/// [`forward_kinematics_theta`]; `E`: every joint has one degree of freedom (joint i's
/// coordinate and axis at index i); `J`: also the joint Jacobian columns.
///
/// The parent's placement times the joint origin skips the origin's exact zeros
/// ([`crate::spatial::transform::ZeroPattern`]), and a joint of the root (parent the world,
/// the identity) takes its origin as it is: the same values as the full products.
#[inline(always)]
fn fk_with<const E: bool, const J: bool>(model: &Model, data: &mut Data) {
    // the joint angles' sines and cosines all at once, in SIMD lanes (off the chain of
    // products), from the first one-DoF joint's coordinate on (not a floating base's)
    let start = if E {
        0
    } else {
        let first = model.joints.iter().find(|j| j.model.nv() == 1);
        first.map_or(data.theta.len(), |j| j.idx_q)
    };
    sin_cos_lanes(
        data.theta.get(start..).unwrap_or(&[]),
        data.theta_sin.get_mut(start..).unwrap_or(&mut []),
        data.theta_cos.get_mut(start..).unwrap_or(&mut []),
    );
    for (i, joint) in model.joints.iter().enumerate() {
        let mut m = if joint.parent == 0 {
            joint.parent_from_joint
        } else {
            let parent = &data.world_from_body[joint.parent];
            joint.origin_zeros.compose(parent, &joint.parent_from_joint)
        };
        if E || joint.model.nv() == 1 {
            // a 1-DoF joint (beside multi-DoF ones: the one-column code at its indices)
            let (c, k) = if E {
                (i, i)
            } else {
                (joint.idx_v, joint.idx_q)
            };
            let sc = (data.theta_sin[k], data.theta_cos[k]);
            let a = joint.model.apply_1dof_sc(&mut m, data.theta[k], sc);
            data.joint_axis_world[c] = a;
            if J {
                let rotational = joint.model.column_is_rotational(0);
                write_column(
                    &mut data.joint_jacobian_world,
                    c,
                    rotational,
                    &m.translation,
                    &a,
                );
            }
        } else {
            let q = data.theta.get(joint.idx_q..).unwrap_or(&[]);
            let axes = data
                .joint_axis_world
                .get_mut(joint.idx_v..)
                .unwrap_or(&mut []);
            joint.model.apply(&mut m, q, axes);
            if J {
                let (axes, jac) = (&data.joint_axis_world, &mut data.joint_jacobian_world);
                joint.model.for_each_column(|k, rotational| {
                    let c = joint.idx_v + k;
                    if let Some(a) = axes.get(c) {
                        write_column(jac, c, rotational, &m.translation, a);
                    }
                });
            }
        }
        data.world_from_body[i + 1] = m;
    }
}

/// Column `c` of the WORLD joint Jacobian for a world axis `a` of a joint at `p`:
/// `[p × a; a]` (rotational) or `[a; 0]`.
#[inline(always)]
pub(crate) fn write_column(
    jac: &mut nalgebra::Matrix6xX<f64>,
    c: usize,
    rotational: bool,
    p: &nalgebra::Vector3<f64>,
    a: &nalgebra::Vector3<f64>,
) {
    let Some(col) = jac.as_mut_slice().get_mut(6 * c..6 * c + 6) else {
        return;
    };
    if rotational {
        col[0] = p.y * a.z - p.z * a.y;
        col[1] = p.z * a.x - p.x * a.z;
        col[2] = p.x * a.y - p.y * a.x;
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

/// Placements of every frame from the body placements of the last forward kinematics.
/// Results: [`Data::frame_placements`]: `world_from_frame = world_from_body · body_from_frame`.
///
/// # Errors
///
/// [`crate::Error::WorkspaceMismatch`] when `data` was made for another model
/// ([`Data::check_model`]).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// let q = [0.4, 0.4, 0.4]; // all links aligned at 0.4 rad
/// kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
/// kinematics::update_frame_placements(&model, &mut data).unwrap();
/// let p = data.frame_placements()[model.frame_id("ee").unwrap().0].translation;
/// assert!((p.x - 3.0 * 0.4f64.cos()).abs() < 1e-12 && (p.y - 3.0 * 0.4f64.sin()).abs() < 1e-12);
/// ```
pub fn update_frame_placements(model: &Model, data: &mut Data) -> Result<()> {
    data.check_model(model)?;
    data.require(Data::PLACED, "update_frame_placements")?;
    for (f, frame) in model.frames.iter().enumerate() {
        data.world_from_frame[f] = frame
            .zeros
            .compose(&data.world_from_body[frame.body], &frame.body_from_frame);
    }
    Ok(())
}

/// Placement `world_from_frame` of one frame from the body placements of the last forward
/// kinematics (the same as [`update_frame_placements`] computes, for one frame).
///
/// # Errors
///
/// [`crate::Error::OutOfRange`] for a frame id out of range.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::forward_kinematics(&model, &mut data, &[0.0, std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
/// let a = kinematics::frame_placement(&model, &data, model.frame_id("point_a").unwrap()).unwrap();
/// assert!((a.translation.x - 1.0).abs() < 1e-12 && (a.translation.y - 1.0).abs() < 1e-12);
/// ```
pub fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> Result<Transform> {
    data.check_model(model)?;
    data.require(Data::PLACED, "frame_placement")?;
    let f = model.frame(frame)?;
    Ok(f.zeros
        .compose(&data.world_from_body[f.body], &f.body_from_frame))
}
