//! Inputs on models with multi-DoF joints (a floating or mobile base, ball joints), and the
//! pieces of a floating-base simulation held by contacts.
//!
//! A PD law on such a model takes its target as a configuration `q_d` (nq entries, the
//! quaternions unit) and its gains, target velocity and output per **velocity** (nv):
//!
//! ```text
//! u = kp ∘ (q_d ⊖ q) + kd ∘ (v_d − v) (+ g(q) on the actuated rows)
//! ```
//!
//! with `q_d ⊖ q = difference(q, q_d)` ([`Model::difference`], Pinocchio's: a spherical
//! joint's error is the rotation vector `log(R(q)ᵀ R(q_d))` in the child frame, a
//! free-flyer's `log6(M(q)⁻¹ M(q_d))` in the base frame; `q_d − q` on a 1-DoF joint, so the
//! law is today's on a model whose joints all have one degree of freedom). The rows of a
//! free-flyer are not actuated: nothing pushes a floating base but its contacts, so the
//! gravity compensation leaves them at 0 (set their `kp`, `kd` to 0 too, for a robot that
//! stands on its feet). A quadruped standing on four point contacts
//! ([`crate::constraints::floating`]) under such a law with Baumgarte stabilisation is the
//! example scenario `examples/solo12_stand.toml`.
//!
//! # Examples
//!
//! ```
//! use nullspace::sim::contacts::pd_on_manifold;
//! let d = nullspace::builtin::description("ur5").unwrap().description;
//! let model = d.floating_root().build().unwrap(); // q: 7 + 6, v: 6 + 6
//! let q = model.neutral();
//! let mut qd = q.clone();
//! qd[5] = (0.05f64).sin(); // the base turned by 0.1 rad about z
//! qd[6] = (0.05f64).cos();
//! qd[7] = 0.2;
//! let (kp, kd) = (vec![10.0; 12], vec![1.0; 12]);
//! let (mut err, mut u) = (vec![0.0; 12], vec![0.0; 12]);
//! pd_on_manifold(&model, (&kp, &kd), (&qd, &[0.0; 12]), (&q, &[0.0; 12]), &mut err, &mut u).unwrap();
//! assert!((u[5] - 1.0).abs() < 1e-12 && (u[6] - 2.0).abs() < 1e-12);
//! ```

use crate::Result;
use crate::model::{JointModel, Model};

/// `out = kp ∘ (q_d ⊖ q) + kd ∘ (v_d − v)` (module docs), with `err` (nv) as work space.
/// Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] / [`crate::Error::NonFinite`] for vectors of the wrong length
/// (gains, `v_d`, `v`, `out`: nv; `q_d`, `q`: nq) and quaternions that are not unit.
///
/// ```
/// use nullspace::sim::contacts::pd_on_manifold;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../nullspace/tests/data/joints/spherical_chain.toml");
/// let model = nullspace::io::load_model(path).unwrap(); // j1, ball (q 4, v 3), slide, j4
/// let q = model.neutral();
/// let mut qd = q.clone();
/// (qd[1], qd[4]) = ((0.1f64).sin(), (0.1f64).cos()); // the ball turned by 0.2 rad about x
/// let (kp, kd, zero) = (vec![2.0; 6], vec![0.0; 6], vec![0.0; 6]);
/// let (mut err, mut u) = (vec![0.0; 6], vec![0.0; 6]);
/// pd_on_manifold(&model, (&kp, &kd), (&qd, &zero), (&q, &zero), &mut err, &mut u).unwrap();
/// assert!((u[1] - 0.4).abs() < 1e-12 && u[2].abs() < 1e-15); // kp · (rotation vector)
/// assert!(pd_on_manifold(&model, (&kp, &kd), (&qd[..6], &zero), (&q, &zero), &mut err, &mut u).is_err());
/// ```
pub fn pd_on_manifold(
    model: &Model,
    (kp, kd): (&[f64], &[f64]),
    (qd, vd): (&[f64], &[f64]),
    (q, v): (&[f64], &[f64]),
    err: &mut [f64],
    out: &mut [f64],
) -> Result<()> {
    let n = model.nv();
    for (what, len) in [
        ("kp", kp.len()),
        ("kd", kd.len()),
        ("PD target v", vd.len()),
        ("v", v.len()),
        ("u", out.len()),
    ] {
        crate::error::check_length(what, n, len)?;
    }
    model.difference(q, qd, err)?;
    for i in 0..n {
        out[i] = kp[i] * err[i] + kd[i] * (vd[i] - v[i]);
    }
    Ok(())
}

/// Sets to 0 the rows of `u` that no actuator drives: the velocities of free-flyer joints.
///
/// ```
/// let d = nullspace::builtin::description("ur5").unwrap().description;
/// let model = d.floating_root().build().unwrap();
/// let mut u = vec![1.0; model.nv()];
/// nullspace::sim::contacts::zero_unactuated(&model, &mut u);
/// assert_eq!(u[..7], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
/// ```
pub fn zero_unactuated(model: &Model, u: &mut [f64]) {
    if model.is_euclidean() {
        return;
    }
    for j in model.joints() {
        if j.model == JointModel::FreeFlyer {
            if let Some(rows) = u.get_mut(j.idx_v..j.idx_v + j.model.nv()) {
                rows.iter_mut().for_each(|x| *x = 0.0);
            }
        }
    }
}
