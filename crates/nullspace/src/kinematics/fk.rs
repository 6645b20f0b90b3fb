use crate::Result;
use crate::data::Data;
use crate::error::check_vector;
use crate::model::{AxisKind, FrameId, Joint, JointKind, Model};
use crate::spatial::transform::{mul_mm, mul_mv};
use crate::spatial::{Transform, rotation_about_axis, sin_cos};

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
    check_vector("q", q, model.nq())?;
    model.map_positions(q, &mut data.theta);
    forward_kinematics_theta(model, data);
    Ok(())
}

/// Forward kinematics from `data.theta`.
#[inline]
pub(crate) fn forward_kinematics_theta(model: &Model, data: &mut Data) {
    for (i, joint) in model.joints.iter().enumerate() {
        let b = i + 1;
        let parent = &data.world_from_body[joint.parent];
        let mut m = parent.compose(&joint.parent_from_joint);
        let axis_world = apply_joint_motion(&mut m, joint, data.theta[i]);
        data.joint_axis_world[b] = axis_world;
        data.world_from_body[b] = m;
    }
}

/// Right-multiplies `m` by the joint's motion for coordinate `theta`; returns the joint axis
/// in the coordinates of `m`'s parent (world).
#[inline(always)]
fn apply_joint_motion(m: &mut Transform, joint: &Joint, theta: f64) -> nalgebra::Vector3<f64> {
    let r = &mut m.rotation;
    match joint.kind {
        JointKind::Revolute | JointKind::Continuous => {
            let (s, c) = sin_cos(theta);
            match joint.axis_kind {
                AxisKind::Z => {
                    rotate_columns(r, 0, 1, s, c);
                    r.column(2).into()
                }
                AxisKind::X => {
                    rotate_columns(r, 1, 2, s, c);
                    r.column(0).into()
                }
                AxisKind::Y => {
                    rotate_columns(r, 2, 0, s, c);
                    r.column(1).into()
                }
                AxisKind::General => {
                    let a = mul_mv(r, &joint.axis);
                    *r = mul_mm(r, &rotation_about_axis(&joint.axis, theta));
                    a
                }
            }
        }
        JointKind::Prismatic => {
            let a = match joint.axis_kind {
                AxisKind::X => r.column(0).into(),
                AxisKind::Y => r.column(1).into(),
                AxisKind::Z => r.column(2).into(),
                AxisKind::General => mul_mv(r, &joint.axis),
            };
            m.translation += a * theta;
            a
        }
    }
}

/// `R ← R · Rot` for a rotation in the plane of columns `i → j` (about the third axis):
/// `col_i' = c col_i + s col_j`, `col_j' = −s col_i + c col_j`.
#[inline(always)]
fn rotate_columns(r: &mut nalgebra::Matrix3<f64>, i: usize, j: usize, s: f64, c: f64) {
    let d = r.as_mut_slice();
    for k in 0..3 {
        let (a, b) = (d[3 * i + k], d[3 * j + k]);
        d[3 * i + k] = c * a + s * b;
        d[3 * j + k] = c * b - s * a;
    }
}

/// Placements of every frame from the body placements of the last forward kinematics.
/// Results: [`Data::frame_placements`]: `world_from_frame = world_from_body · body_from_frame`.
///
/// # Errors
///
/// [`crate::Error::InvalidArgument`] when `data` was made for another model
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
    for (f, frame) in model.frames.iter().enumerate() {
        data.world_from_frame[f] = data.world_from_body[frame.body].compose(&frame.body_from_frame);
    }
    Ok(())
}

/// Placement `world_from_frame` of one frame from the body placements of the last forward
/// kinematics (the same as [`update_frame_placements`] computes, for one frame).
///
/// # Errors
///
/// [`crate::Error::InvalidArgument`] for a frame id out of range.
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
    let f = model.frame(frame)?;
    Ok(data.world_from_body[f.body].compose(&f.body_from_frame))
}
