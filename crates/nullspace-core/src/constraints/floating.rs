//! Holonomic constraints on models with multi-DoF joints (a floating or mobile base, ball
//! joints): feet or hands held by [`ConstraintKind::PointAtPosition`](super::ConstraintKind::PointAtPosition) (a point contact, 3
//! rows) and [`ConstraintKind::Weld`](super::ConstraintKind::Weld) to the world frame `universe` (a flat foot, 6 rows), or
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
//! The kinds that read q as numbers — [`ConstraintKind::JointValue`](super::ConstraintKind::JointValue),
//! [`ConstraintKind::Linear`](super::ConstraintKind::Linear), [`ConstraintKind::Formula`](super::ConstraintKind::Formula) — hold on such models too when
//! they read the coordinates of one-degree-of-freedom joints (a knee of a floating-base
//! robot): an entry `q_c` of a revolute or prismatic joint moves with its velocity
//! `v_k`, so `∂h/∂q_c` is column `k` of `A` (and `Ȧv` is the same formula, with `q̇_c = v_k`).
//! An entry of a multi-DoF joint (a quaternion component, a planar base's coordinates) has
//! no velocity of its own: a constraint that reads it is refused, naming the joint
//! ([`crate::feature::joint`], [`crate::feature::linear`], [`crate::feature::formula`]).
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
//! // a knee held at its value: q[9] is the front-left knee (q: base 7, then 3 per leg)
//! let knee = ConstraintKind::JointValue { coordinate: 9, value: q[9] };
//! let mut held = ConstraintSet::new(&model, vec![Constraint::new("knee", knee)]).unwrap();
//! held.evaluate(&model, &mut data, &q, &[0.0; 18]).unwrap();
//! assert_eq!(held.jacobian()[(0, 8)], 1.0); // its velocity column: base 6, then 3 per leg
//! // the quaternion's entries are refused, naming the joint
//! let qx = ConstraintKind::JointValue { coordinate: 3, value: 0.0 };
//! let e = ConstraintSet::new(&model, vec![Constraint::new("qx", qx)]).unwrap_err();
//! assert!(e.to_string().contains("root_joint"), "{e}");
//! ```
