use crate::data::Data;
use crate::model::Model;
use crate::spatial::transform::mul_mv;
use crate::{Error, Result};
use nalgebra::{Matrix3xX, Vector3};

/// Centre of mass of the moving bodies in the world, m, from the last forward kinematics
/// (the world body, fixed, is excluded, as in [`Model::total_mass`]). Returns the origin for a
/// massless robot.
///
/// `c = Σ_b m_b (world_from_b · c_b) / Σ_b m_b`.
///
/// # Errors
///
/// [`Error::WorkspaceMismatch`] when `data` was made for another model
/// ([`Data::check_model`]).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::forward_kinematics(&model, &mut data, &[0.0; 3]).unwrap();
/// // uniform rods of 1, 0.8, 0.5 kg with midpoints at x = 0.5, 1.5, 2.5
/// let c = kinematics::center_of_mass(&model, &data).unwrap();
/// assert!((c.x - (0.5 + 0.8 * 1.5 + 0.5 * 2.5) / 2.3).abs() < 1e-12);
/// ```
pub fn center_of_mass(model: &Model, data: &Data) -> Result<Vector3<f64>> {
    data.check_model(model)?;
    data.require(Data::PLACED, "center_of_mass")?;
    let mut sum = Vector3::zeros();
    let mut mass = 0.0;
    for b in 1..model.n_bodies() {
        let i = &model.bodies[b].inertia;
        if i.mass > 0.0 {
            sum += data.world_from_body[b].transform_point(&i.com) * i.mass;
            mass += i.mass;
        }
    }
    Ok(if mass > 0.0 {
        sum / mass
    } else {
        Vector3::zeros()
    })
}

/// The 3×nv Jacobian of the centre of mass, world axes:
/// `J_com = (1/M) Σ_b m_b J_point(c_b)`, from the last
/// [`compute_joint_jacobians`](super::compute_joint_jacobians). `out` must be 3×nv.
/// Does not allocate.
///
/// # Errors
///
/// [`Error::Dimension`] when `out` is not 3×nv.
///
/// # Examples
///
/// ```
/// use nalgebra::Matrix3xX;
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0; 3]).unwrap();
/// let mut j = Matrix3xX::zeros(model.nv());
/// kinematics::center_of_mass_jacobian(&model, &mut data, &mut j).unwrap();
/// // turning link 3 (absolute angle q3) moves its 0.5 kg midpoint 0.5 m/s: ċ_y = 0.25/2.3
/// assert!((j[(1, 2)] - 0.5 * 0.5 / 2.3).abs() < 1e-12);
/// ```
pub fn center_of_mass_jacobian(
    model: &Model,
    data: &mut Data,
    out: &mut Matrix3xX<f64>,
) -> Result<()> {
    data.check_model(model)?;
    data.require(Data::PLACED, "center_of_mass_jacobian")?;
    if out.ncols() != model.nv() {
        return Err(Error::Dimension {
            what: "CoM Jacobian columns".into(),
            expected: model.nv(),
            got: out.ncols(),
        });
    }
    let total = model.total_mass();
    let identity = model.coordinates.identity;
    let jt = &mut data.jacobian_theta;
    jt.fill(0.0);
    if total > 0.0 {
        for b in 1..model.n_bodies() {
            let inertia = &model.bodies[b].inertia;
            if inertia.mass == 0.0 {
                continue;
            }
            let w = inertia.mass / total;
            let c = data.world_from_body[b].translation
                + mul_mv(&data.world_from_body[b].rotation, &inertia.com);
            let mut a = b;
            while a != 0 {
                let joint = &model.joints[a - 1];
                for (k, col) in (joint.idx_v..joint.idx_v + joint.model.nv()).enumerate() {
                    let axis = data.joint_axis_world[col];
                    let lin = if joint.model.column_is_rotational(k) {
                        axis.cross(&(c - data.world_from_body[a].translation))
                    } else {
                        axis
                    };
                    for k in 0..3 {
                        jt[(k, col)] += w * lin[k];
                    }
                }
                a = joint.parent;
            }
        }
    }
    out.fill(0.0);
    for c in 0..model.nv() {
        for k in 0..model.nv_theta {
            let t = if identity {
                if k == c { 1.0 } else { 0.0 }
            } else {
                model.coordinates.matrix[(k, c)]
            };
            if t != 0.0 {
                for r in 0..3 {
                    out[(r, c)] += t * jt[(r, k)];
                }
            }
        }
    }
    Ok(())
}

/// The drift of the centre of mass, `J̇_com q̇` (its acceleration at q̈ = 0), world axes, from
/// the last [`compute_velocities_and_drift`](super::compute_velocities_and_drift):
/// `J̇_com q̇ = (1/M) Σ_b m_b a_b(c_b)`, with `a_b(c_b)` the drift of body b's COM.
///
/// # Errors
///
/// [`Error::WorkspaceMismatch`] when `data` was made for another model
/// ([`Data::check_model`]).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// // the stretched arm spinning rigidly at ω: c̈ = −ω² c
/// kinematics::compute_velocities_and_drift(&model, &mut data, &[0.0; 3], &[3.0; 3]).unwrap();
/// let (c, a) = (kinematics::center_of_mass(&model, &data).unwrap(), kinematics::center_of_mass_drift(&model, &data).unwrap());
/// assert!((a + 9.0 * c).norm() < 1e-12);
/// ```
pub fn center_of_mass_drift(model: &Model, data: &Data) -> Result<Vector3<f64>> {
    data.check_model(model)?;
    data.require(Data::VELOCITIES, "center_of_mass_drift")?;
    let total = model.total_mass();
    if total <= 0.0 {
        return Ok(Vector3::zeros());
    }
    let mut acc = Vector3::zeros();
    for b in 1..model.n_bodies() {
        let inertia = &model.bodies[b].inertia;
        if inertia.mass == 0.0 {
            continue;
        }
        let r = mul_mv(&data.world_from_body[b].rotation, &inertia.com);
        let (w, dw) = (data.angular_velocity[b], data.angular_drift[b]);
        acc +=
            (data.origin_drift[b] + dw.cross(&r) + w.cross(&w.cross(&r))) * (inertia.mass / total);
    }
    Ok(acc)
}
