//! The joint-posture task on models with multi-DoF joints (spherical, free-flyer, planar).
//!
//! On such a model the coordinates of a [`TaskKind::Joint`](super::TaskKind::Joint) task are
//! indices into **v** (the velocities, [`Model::velocity_names`]); on a model whose joints
//! all have one degree of freedom they are indices into q, which is the same thing. A
//! multi-DoF joint is selected whole: all its velocities, in order. Per joint, with the
//! target written in *posture coordinates* (nv numbers per joint):
//!
//! | joint | posture coordinates (nv) | target configuration `q_d` | error `e` | J rows |
//! |---|---|---|---|---|
//! | 1-DoF | θ | θ | `θ_d − θ` | `e_{idx_v}ᵀ` |
//! | spherical | rotation vector `r` | `exp(r)` | `log(q⁻¹ ⊗ q_d)` (3) | its 3 velocity columns |
//! | free-flyer | `(x, y, z, r)` | `(x, y, z, exp(r))` | `log6(M(q)⁻¹ M(q_d))` (6) | its 6 columns |
//! | planar | `(x, y, θ)` | `(x, y, cos θ, sin θ)` | `log2(M(q)⁻¹ M(q_d))` (3) | its 3 columns |
//!
//! i.e. `e = difference(q, q_d)` ([`JointModel::difference`], Pinocchio's), the velocity
//! that reaches the target in unit time, and `J` the joint's velocity columns (rows of the
//! identity in v), so that CLIK's `v = J⁺ K e` steps along the geodesic toward `q_d`. `J` is
//! `−∂e/∂v` exactly along that geodesic (`difference(q ⊕ t e, q_d) = (1 − t) e`) and at the
//! target; elsewhere `∂e/∂v = −J_r⁻¹(e)`, which differs from `−J` by `O(|e|)` (Solà, Deray,
//! Atchuthan 2018, §4; Pinocchio's `dDifference`). The reported value `f` is the posture
//! coordinates of q (position and rotation vector `log R`).
//!
//! # Examples
//!
//! ```
//! use nullspace::tasks::{Stack, Task, TaskKind};
//! use nullspace::model::description::JointDescription;
//! use nullspace::Data;
//! let d = nullspace::builtin::description("ur5").unwrap().description;
//! let model = d.floating_root().build().unwrap(); // q: 7 + 6, v: 6 + 6
//! // hold the base at (0, 0, 1) turned by 0.3 rad about z
//! let base = Task::new("base", TaskKind::Joint { coordinates: (0..6).collect() })
//!     .with_target(vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.3]);
//! let stack = Stack::sequential(&model, vec![base]).unwrap();
//! let (mut data, mut state) = (Data::new(&model), stack.state(&model));
//! stack.evaluate(&model, &mut data, &mut state, &model.neutral(), None).unwrap();
//! let e = &state.errors[0];
//! assert!((e[5] - 0.3).abs() < 1e-12); // the rotation error about z
//! assert_eq!(state.jacobians[0][(5, 5)], 1.0);
//! ```

use crate::model::{JointModel, Model};

/// The joint whose velocities hold index `c`: `(joint index, idx_q, idx_v, model)`.
fn joint_of_velocity(model: &Model, c: usize) -> Option<(usize, usize, usize, JointModel)> {
    model
        .joints()
        .iter()
        .enumerate()
        .find(|(_, j)| c >= j.idx_v && c < j.idx_v + j.model.nv())
        .map(|(i, j)| (i, j.idx_q, j.idx_v, j.model))
}

/// Checks a joint task's coordinates (indices into v) on a model with a multi-DoF joint:
/// in range, and every multi-DoF joint selected whole, its velocities in order.
pub(crate) fn check_coordinates(model: &Model, coordinates: &[usize]) -> Result<(), String> {
    let mut k = 0;
    while let Some(&c) = coordinates.get(k) {
        let Some((i, _, idx_v, jm)) = joint_of_velocity(model, c) else {
            return Err(format!(
                "velocity index {c} is out of range (nv = {}; on a model with a multi-DoF \
                 joint the coordinates of a joint task index v)",
                model.nv()
            ));
        };
        let nv = jm.nv();
        if nv > 1 {
            let whole = (0..nv).all(|r| coordinates.get(k + r) == Some(&(idx_v + r)));
            if !whole {
                let name = model.joints().get(i).map(|j| j.name.as_str()).unwrap_or("");
                return Err(format!(
                    "the {} joint '{name}' must be selected whole: its {nv} velocities \
                     {idx_v}..{} in order (its posture error is difference(q, q_d), a \
                     {nv}-vector)",
                    jm.as_str(),
                    idx_v + nv
                ));
            }
            k += nv;
        } else {
            k += 1;
        }
    }
    Ok(())
}

/// `q_d` of one joint (length nq) from its posture coordinates `p` (length nv): the table
/// of the [module docs](self).
///
/// ```
/// use nullspace::model::JointModel;
/// use nullspace::tasks::joint::configuration_from_posture;
/// let mut q = [0.0; 4];
/// configuration_from_posture(JointModel::Planar, &[1.0, 2.0, std::f64::consts::FRAC_PI_2], &mut q);
/// assert!((q[0] - 1.0).abs() < 1e-15 && q[2].abs() < 1e-15 && (q[3] - 1.0).abs() < 1e-15);
/// ```
pub fn configuration_from_posture(joint: JointModel, p: &[f64], out: &mut [f64]) {
    let identity = [0.0, 0.0, 0.0, 1.0];
    let at = |i: usize| p.get(i).copied().unwrap_or(0.0);
    match joint {
        JointModel::Spherical => JointModel::Spherical.integrate(&identity, p, out),
        JointModel::FreeFlyer => {
            for (o, x) in out.iter_mut().zip(p.iter()).take(3) {
                *o = *x;
            }
            if let Some(oq) = out.get_mut(3..7) {
                JointModel::Spherical.integrate(&identity, p.get(3..).unwrap_or(&[]), oq);
            }
        }
        JointModel::Planar => {
            let (s, c) = at(2).sin_cos();
            for (o, x) in out.iter_mut().zip([at(0), at(1), c, s]) {
                *o = x;
            }
        }
        _ => {
            if let Some(o) = out.first_mut() {
                *o = at(0);
            }
        }
    }
}

/// The posture coordinates of one joint's configuration `q` (inverse of
/// [`configuration_from_posture`], rotation vectors on the shortest arc).
///
/// ```
/// use nullspace::model::JointModel;
/// use nullspace::tasks::joint::{configuration_from_posture, posture_from_configuration};
/// let (mut q, mut p) = ([0.0; 7], [0.0; 6]);
/// configuration_from_posture(JointModel::FreeFlyer, &[0.1, 0.2, 0.3, 0.4, -0.5, 0.6], &mut q);
/// posture_from_configuration(JointModel::FreeFlyer, &q, &mut p);
/// assert!((p[4] + 0.5).abs() < 1e-12 && (p[2] - 0.3).abs() < 1e-15);
/// ```
pub fn posture_from_configuration(joint: JointModel, q: &[f64], out: &mut [f64]) {
    let identity = [0.0, 0.0, 0.0, 1.0];
    let at = |i: usize| q.get(i).copied().unwrap_or(0.0);
    match joint {
        JointModel::Spherical => JointModel::Spherical.difference(&identity, q, out),
        JointModel::FreeFlyer => {
            for (o, x) in out.iter_mut().zip(q.iter()).take(3) {
                *o = *x;
            }
            if let Some(or) = out.get_mut(3..6) {
                JointModel::Spherical.difference(&identity, q.get(3..).unwrap_or(&[]), or);
            }
        }
        JointModel::Planar => {
            for (o, x) in out.iter_mut().zip([at(0), at(1), at(3).atan2(at(2))]) {
                *o = x;
            }
        }
        _ => {
            if let Some(o) = out.first_mut() {
                *o = at(0);
            }
        }
    }
}

/// Value, error and Jacobian of a joint task on a model with a multi-DoF joint (the
/// coordinates checked by [`check_coordinates`]). Does not allocate.
pub(crate) fn evaluate(
    model: &Model,
    coordinates: &[usize],
    target: Option<&[f64]>,
    q: &[f64],
    value: &mut [f64],
    error: &mut [f64],
    jac: &mut nalgebra::DMatrix<f64>,
) {
    jac.fill(0.0);
    let mut r = 0;
    while let Some(&c) = coordinates.get(r) {
        let Some((_, idx_q, idx_v, jm)) = joint_of_velocity(model, c) else {
            return;
        };
        let (nq, nv) = (jm.nq(), jm.nv());
        let qj = q.get(idx_q..idx_q + nq).unwrap_or(&[]);
        if let Some(vals) = value.get_mut(r..r + nv) {
            posture_from_configuration(jm, qj, vals);
        }
        for k in 0..nv {
            if let Some(x) = jac.get_mut((r + k, idx_v + k)) {
                *x = 1.0;
            }
        }
        if let (Some(t), Some(es)) = (target, error.get_mut(r..r + nv)) {
            let mut qd = [0.0; 7];
            configuration_from_posture(jm, t.get(r..r + nv).unwrap_or(&[]), &mut qd);
            jm.difference(qj, &qd[..nq], es);
        }
        r += nv;
    }
}

/// The velocity indices a joint task names on a model with a multi-DoF joint: a joint's
/// name selects all its velocities, a velocity name ([`Model::velocity_names`], e.g.
/// `root_joint.wz`, or a 1-DoF joint's name) one; `None` selects every velocity.
///
/// # Errors
///
/// [`crate::Error::UnknownName`] listing the joints and velocities.
///
/// ```
/// use nullspace::tasks::joint::velocity_indices;
/// let d = nullspace::builtin::description("ur5").unwrap().description;
/// let model = d.floating_root().build().unwrap();
/// let names = ["root_joint".to_string(), "elbow_joint".to_string()];
/// assert_eq!(velocity_indices(&model, Some(&names)).unwrap(), vec![0, 1, 2, 3, 4, 5, 8]);
/// assert_eq!(velocity_indices(&model, None).unwrap().len(), 12);
/// ```
pub fn velocity_indices(model: &Model, names: Option<&[String]>) -> crate::Result<Vec<usize>> {
    let Some(names) = names else {
        return Ok((0..model.nv()).collect());
    };
    let velocities = model.velocity_names();
    let mut out = Vec::new();
    for n in names {
        if let Some(j) = model.joints().iter().find(|j| &j.name == n) {
            out.extend(j.idx_v..j.idx_v + j.model.nv());
        } else if let Some(i) = velocities.iter().position(|v| v == n) {
            out.push(i);
        } else {
            let mut known: Vec<String> = model.joints().iter().map(|j| j.name.clone()).collect();
            known.extend(velocities.iter().filter(|v| v.contains('.')).cloned());
            return Err(crate::Error::UnknownName {
                kind: "joint or velocity",
                name: n.clone(),
                known,
            });
        }
    }
    Ok(out)
}
