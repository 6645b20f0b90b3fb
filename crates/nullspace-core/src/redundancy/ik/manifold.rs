//! The IK's configuration updates on models with multi-DoF joints (a floating or mobile
//! base, ball joints): q has nq entries and the steps, limits and boxes nv, so a step is
//! `q ← q ⊕ α Δt q̇` ([`Model::integrate_in_place`]) with each 1-DoF joint's coordinate then
//! clamped to its position limits (indexed by its velocity), and a random restart draws each
//! joint by [`crate::model::JointModel::random`]: 1-DoF joints uniformly within their limits
//! (±π where there are none), spherical joints uniformly on SO(3), a free-flyer's or planar
//! base's position within ±1 m of its starting one. On a model whose joints all have one
//! degree of freedom these are `q + α Δt q̇` clamped, as before.

use crate::model::Model;
use crate::rng::SplitMix64;

/// Each 1-DoF joint's coordinate of `q` clamped to `[q_min, q_max]` at its velocity index.
pub(super) fn clamp_joints(model: &Model, q_min: &[f64], q_max: &[f64], q: &mut [f64]) {
    for j in model.joints().iter().filter(|j| j.model.is_euclidean()) {
        if let (Some(x), Some(lo), Some(hi)) =
            (q.get_mut(j.idx_q), q_min.get(j.idx_v), q_max.get(j.idx_v))
        {
            *x = x.max(*lo).min(*hi);
        }
    }
}

/// `out = q ⊕ α v Δt`, clamped to the position limits (the module docs); on a Euclidean
/// model `q + α v Δt` rounded as `q + (α v) Δt`, as the solver always did.
pub(super) fn step_clamped(
    model: &Model,
    (q, v, (alpha, dt)): (&[f64], &[f64], (f64, f64)),
    (q_min, q_max): (&[f64], &[f64]),
    out: &mut [f64],
) {
    if model.is_euclidean() {
        for (j, o) in out.iter_mut().enumerate() {
            let x = q[j] + alpha * v[j] * dt;
            *o = x.clamp(q_min[j], q_max[j]);
        }
        return;
    }
    out.copy_from_slice(q);
    model.integrate_in_place(out, v, alpha * dt);
    clamp_joints(model, q_min, q_max, out);
}

/// A random configuration for a restart, in place over the starting one `q` (module docs).
pub(super) fn random_restart(
    model: &Model,
    rng: &mut SplitMix64,
    q_min: &[f64],
    q_max: &[f64],
    q: &mut [f64],
) {
    for j in model.joints() {
        let (nq, iv) = (j.model.nq(), j.idx_v);
        let Some(qj) = q.get_mut(j.idx_q..j.idx_q + nq) else {
            continue;
        };
        if j.model.is_euclidean() {
            let (a, b) = match (q_min.get(iv), q_max.get(iv)) {
                (Some(a), Some(b)) if a.is_finite() && b.is_finite() => (*a, *b),
                _ => (-std::f64::consts::PI, std::f64::consts::PI),
            };
            j.model.random(rng, a, b, qj);
        } else {
            // the base's position within ±1 m of where it starts, any orientation
            let mut start = [0.0; 7];
            for (s, x) in start.iter_mut().zip(qj.iter()) {
                *s = *x;
            }
            j.model.random(rng, -1.0, 1.0, qj);
            let translation = match j.model {
                crate::model::JointModel::FreeFlyer => 3,
                crate::model::JointModel::Planar => 2,
                _ => 0,
            };
            for (x, s) in qj.iter_mut().zip(start).take(translation) {
                *x += s;
            }
        }
    }
}
