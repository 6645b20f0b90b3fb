//! The velocity column of a configuration entry, for the features that read q as a vector
//! (joint coordinates, linear maps, formulas) on models with multi-DoF joints.
//!
//! An entry `q_c` of a one-degree-of-freedom joint (revolute, continuous, prismatic) moves
//! with its velocity, `q̇_c = v_k` with `k` the joint's velocity index ([`crate::model::Joint`]'s
//! `idx_v`), so a feature's derivative `∂f/∂q_c` is column `k` of its Jacobian over the nv
//! velocities. The entries of a multi-DoF joint (a quaternion, a planar base's angle and
//! position, whose velocity is a body twist) have no such column: a feature that reads them
//! as numbers is refused, naming the joint. On a model whose joints all have one degree of
//! freedom, `k = c` (nq = nv, also under the coordinate map θ = T q + θ0).

use crate::model::Model;
use crate::{Error, Result};

/// The velocity column of q entry `c`, or `None` when it is an entry of a multi-DoF joint
/// (or past nq).
pub(crate) fn velocity_column(model: &Model, c: usize) -> Option<usize> {
    if model.is_euclidean() {
        return (c < model.nq()).then_some(c);
    }
    model
        .joints()
        .iter()
        .find(|j| j.idx_q <= c && c < j.idx_q + j.model.nq())
        .filter(|j| j.model.is_euclidean())
        .map(|j| j.idx_v)
}

/// `Ok(column)` of q entry `c` for `what` (e.g. `constraint 'knee'`), else the error naming
/// the multi-DoF joint the entry belongs to.
///
/// # Errors
///
/// [`Error::Unsupported`] for an entry of a multi-DoF joint, [`Error::OutOfRange`] past nq.
pub(crate) fn require_column(model: &Model, what: &str, c: usize) -> Result<usize> {
    if let Some(k) = velocity_column(model, c) {
        return Ok(k);
    }
    let joint = model
        .joints()
        .iter()
        .find(|j| j.idx_q <= c && c < j.idx_q + j.model.nq());
    Err(match joint {
        Some(j) => Error::Unsupported {
            what: what.into(),
            message: format!(
                "q[{c}] ('{}') is an entry of the {} joint '{}' (nq {}, nv {}), which has no \
                 velocity of its own: read one-degree-of-freedom joints only, hold frames \
                 instead (point, weld, …), or lock the joint (--lock)",
                model.coordinate_names().get(c).map_or("", String::as_str),
                j.model.as_str(),
                j.name,
                j.model.nq(),
                j.model.nv()
            ),
        },
        None => Error::OutOfRange {
            what: what.into(),
            message: format!("q[{c}] is past nq = {}", model.nq()),
        },
    })
}
