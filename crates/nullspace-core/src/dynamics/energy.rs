//! Kinetic and potential energy.
//!
//! ```text
//! T(q, q̇) = ½ Σ_b v_bᵀ I_b v_b + ½ Σ_i I_a,i θ̇_i²  (= ½ q̇ᵀ B(q) q̇)
//! U(q)    = −Σ_b m_b gᵀ c_b                        (c_b the world centre of mass; U = 0 at the world origin)
//! ```
//!
//! With `τ` applied, `d(T + U)/dt = q̇ᵀ (τ − τ_f)` along the motion of
//! [`super::forward_dynamics_with_friction`].

use super::{check_output, map_rate, prepare};
use crate::Result;
use crate::data::Data;
use crate::model::Model;

/// Kinetic energy `T = ½ q̇ᵀ B(q) q̇` (armature included), J. Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] / [`crate::Error::NonFinite`] for inputs of the wrong length
/// or not finite, [`crate::NumericError::Overflow`] if the result is not finite.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let t = dynamics::kinetic_energy(&model, &mut data, &[0.0, 1.0], &[1.0, 0.0]).unwrap();
/// // ½ (I1 + I2 + m2 (q2 − d)²) q̇1² = ½ (0.7 + 2 · 0.75²)
/// assert!((t - 0.5 * (0.7 + 2.0 * 0.5625)).abs() < 1e-12);
/// ```
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<f64> {
    data.check_model(model)?;
    prepare(model, data, q, true)?;
    map_rate(model, "v", v, &mut data.theta_dot)?;
    let ws = &mut data.dynamics;
    let mut t = 0.0;
    for b in 1..model.n_bodies() {
        let i = b - 1;
        let joint = &model.joints[i];
        let c0 = joint.idx_v;
        let mut vj = ws.s[c0].scaled(data.theta_dot[c0]);
        let mut w2 = data.theta_dot[c0] * data.theta_dot[c0];
        for c in c0 + 1..c0 + joint.model.nv() {
            vj = vj.add_scaled(&ws.s[c], data.theta_dot[c]);
            w2 += data.theta_dot[c] * data.theta_dot[c];
        }
        let vb = if joint.parent == 0 {
            vj
        } else {
            ws.v[joint.parent].add(&vj)
        };
        ws.v[b] = vb;
        t += vb.dot(&ws.inertia[b].apply(&vb)) + joint.armature * w2;
    }
    check_output("kinetic_energy", &[t])?;
    Ok(0.5 * t)
}

/// Potential energy of gravity `U = −Σ m_b gᵀ c_b`, J (zero with the centres of mass at the
/// world origin). Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] / [`crate::Error::NonFinite`] for a `q` of the wrong length or
/// not finite.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// // the exam's 3R arm in a vertical plane, pointing straight up: U = 9.81 Σ m_k y_k
/// let model = builtin::description("planar3r-absolute").unwrap().description.gravity([0.0, -9.81, 0.0]).build().unwrap();
/// let mut data = Data::new(&model);
/// let up = std::f64::consts::FRAC_PI_2;
/// let u = dynamics::potential_energy(&model, &mut data, &[up, up, up]).unwrap();
/// assert!((u - 9.81 * (1.0 * 0.5 + 0.8 * 1.5 + 0.5 * 2.5)).abs() < 1e-12);
/// ```
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64> {
    data.check_model(model)?;
    prepare(model, data, q, false)?;
    potential_energy_of_placements(model, data)
}

/// [`potential_energy`], skipping the kinematics pass when the placements of `data` are
/// already those of q ([`Data::placed_at`]); the result is that of q either way.
pub(crate) fn potential_energy_at(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64> {
    if data.placed_at(model, q) {
        data.check_model(model)?;
        potential_energy_of_placements(model, data)
    } else {
        potential_energy(model, data, q)
    }
}

/// The potential energy of the current placements of `data`.
fn potential_energy_of_placements(model: &Model, data: &Data) -> Result<f64> {
    let g = model.gravity;
    let u = -(1..model.n_bodies())
        .map(|b| {
            let i = &model.bodies[b].inertia;
            i.mass * g.dot(&data.world_from_body[b].transform_point(&i.com))
        })
        .sum::<f64>();
    check_output("potential_energy", &[u])?;
    Ok(u)
}
