//! # nullspace
//!
//! Kinematics, singularity analysis, task-priority inverse kinematics and rigid-body
//! dynamics for redundant robot manipulators.
//!
//! A [`Model`] is immutable once built; a [`Data`] workspace, allocated once by
//! [`Data::new`], holds every result and scratch buffer, so the algorithms never allocate.
//!
//! ```
//! use nullspace::{builtin, kinematics, Data};
//! let model = builtin::load("planar3r-absolute").unwrap();
//! let mut data = Data::new(&model);
//! kinematics::forward_kinematics(&model, &mut data, &[0.0, std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
//! kinematics::update_frame_placements(&model, &mut data).unwrap();
//! let ee = model.frame_id("ee").unwrap();
//! let p = data.frame_placements()[ee.0].translation;
//! assert!((p.x - 2.0).abs() < 1e-12 && (p.y - 1.0).abs() < 1e-12);
//! ```
//!
//! # Conventions (stated once, used everywhere)
//!
//! * **Units**: SI throughout — m, kg, s, N, N·m; angles in radians.
//! * **Placements**: `a_from_b` maps coordinates in `b` to `a`, `x_a = R x_b + p`; the
//!   columns of `R` are the axes of `b` in `a`. `world_from_frame` is a frame's pose.
//! * **Jacobian rows** are `[linear; angular]` (Pinocchio's order), columns follow q.
//! * **Reference frames** ([`kinematics::ReferenceFrame`]), as in Pinocchio:
//!   `World` — spatial velocity at the world origin in world axes (linear rows: the
//!   velocity of the body point passing through the world origin, `ṗ + p × ω`);
//!   `Local` — frame-origin velocity and ω in the frame's axes;
//!   `LocalWorldAligned` — frame-origin velocity ṗ and ω in world axes (the default of
//!   our reports: what a robotics engineer calls "the Jacobian").
//! * **Drift** `J̇q̇` is the classical acceleration (`p̈`, `ω̇`) of the frame origin at
//!   `q̈ = 0`, world axes; it includes the centripetal `ω × (ω × r)` terms.
//! * **Generalized vs joint coordinates**: joint coordinates θ are the joints' own angles
//!   (rad) and displacements (m); generalized coordinates q are what the algorithms take,
//!   with `θ = T q + θ0` ([`model::CoordinateMap`]). By default q = θ. Jacobians are
//!   returned in q: `J_q = J_θ T`.
//! * **Gravity** defaults to (0, 0, −9.81) m/s² in world axes.
//! * **Dynamics** ([`dynamics`]): `B(q) q̈ + C(q, q̇) q̇ + g(q) = τ` in q, with
//!   `B_q = Tᵀ B_θ T`, `τ_q = Tᵀ τ_θ`; C from the Christoffel symbols of B; armature in B,
//!   viscous friction a separate term ([`dynamics::friction_torque`]), as in Pinocchio.
//! * **Sign of λ** (constraint issue): `B q̈ + c = u + Aᵀ λ`.

pub mod builtin;
pub mod constrained;
pub mod constraints;
pub mod data;
pub mod dynamics;
pub mod error;
pub mod expr;
pub mod feature;
pub mod io;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod redundancy;
pub mod rng;
pub mod sim;
pub mod singularity;
pub mod spatial;
pub mod symbolic;
pub mod tasks;

pub use data::Data;
pub use error::{Error, Result};
pub use model::{FrameId, Model, ModelDescription};
