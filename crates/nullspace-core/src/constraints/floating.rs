//! Holonomic constraints on models with multi-DoF joints (a floating or mobile base, ball
//! joints): feet or hands held by [`ConstraintKind::PointAtPosition`] (a point contact, 3
//! rows) and [`ConstraintKind::Weld`] to the world frame `universe` (a flat foot, 6 rows), or
//! any other frame constraint of the [module table](super).
//!
//! Their rows come from the frame Jacobians, whose columns are the joints' velocity columns
//! (the motion subspaces `S`, nv in all), so `A` is m×nv and maps **velocities**:
//! `ḣ = A v`, `ḧ = A v̇ + Ȧv` with the same `Ȧv` (the classical acceleration of the points at
//! `v̇ = 0`, and the weld's angular rows) as on a fixed base; no coordinate in q is read
//! directly. The constrained dynamics `B v̇ + n = u + Aᵀλ, A v̇ = −Ȧv` are then solved as on a
//! fixed base ([`crate::constrained::ConstrainedSolver`], KKT or projection), and a
//! configuration correction `δ = −A_B^# h` is applied as `q ← q ⊕ δ` (Featherstone,
//! *Rigid Body Dynamics Algorithms*, 2008, §8.1–8.3; Pinocchio's `constraintDynamics`).
//!
//! The kinds that read q as a vector — [`ConstraintKind::JointValue`],
//! [`ConstraintKind::Linear`], [`ConstraintKind::Formula`] (`A = ∂h/∂q` has nq columns,
//! not nv) — are refused on such models with a message naming the multi-DoF joint.
//!
//! # Examples
//!
//! Solo12 on a free-flyer standing on its four feet: 12 rows over 18 velocities.
//!
//! ```
//! use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
//! use nullspace::{kinematics, Data};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../nullspace/tests/data/joints/solo12.urdf");
//! let loaded = nullspace::io::load_description(path).unwrap();
//! let model = loaded.description.clone().floating_root().build().unwrap();
//! let (mut data, q) = (Data::new(&model), model.neutral());
//! kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
//! let feet = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"].map(|f| {
//!     let at = kinematics::frame_placement(&model, &data, model.frame_id(f).unwrap()).unwrap();
//!     let kind = ConstraintKind::PointAtPosition { frame: f.into(), point: nalgebra::Vector3::zeros(), position: at.translation };
//!     Constraint::new(f, kind)
//! });
//! let mut set = ConstraintSet::new(&model, feet.to_vec()).unwrap();
//! set.evaluate(&model, &mut data, &q, &[0.0; 18]).unwrap();
//! assert_eq!(set.jacobian().shape(), (12, 18));
//! assert!(set.h().iter().all(|h| h.abs() < 1e-15));
//! ```

use super::{Constraint, ConstraintKind};
use crate::model::Model;
use crate::{Error, Result};

/// `Ok` when every constraint can be held on `model`: always on a model whose joints all
/// have one degree of freedom; on one with a multi-DoF joint, the frame constraints only.
pub(crate) fn check_kinds(model: &Model, constraints: &[Constraint]) -> Result<()> {
    if model.is_euclidean() {
        return Ok(());
    }
    let q_vector = constraints.iter().find(|c| {
        matches!(
            c.kind,
            ConstraintKind::JointValue { .. }
                | ConstraintKind::Linear { .. }
                | ConstraintKind::Formula { .. }
        )
    });
    let Some(c) = q_vector else {
        return Ok(());
    };
    let joint = model
        .joints()
        .iter()
        .find(|j| !j.model.is_euclidean())
        .map(|j| format!("{} joint '{}'", j.model.as_str(), j.name))
        .unwrap_or_default();
    Err(Error::InvalidArgument {
        what: format!("constraint '{}'", c.name),
        message: format!(
            "a joint-value, linear or formula constraint reads q as a vector, which the \
             model's {joint} does not allow (nq = {}, nv = {}); hold frames instead \
             (point, weld, …), or lock the joint (--lock)",
            model.nq(),
            model.nv()
        ),
    })
}
