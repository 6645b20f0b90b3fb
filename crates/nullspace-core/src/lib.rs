//! # nullspace-core
//!
//! The algorithms of nullspace, free of any file format: the model and its data, forward
//! kinematics and Jacobians, dynamics, spatial algebra, dense linear algebra, tasks and
//! holonomic constraints, the task-priority, SNS and HQP solvers, CLIK, simulation,
//! singularity analysis and the expression language. Every algorithm takes typed inputs
//! (a [`Model`], a [`tasks::Stack`], [`reference::TaskCommand`]s, settings structs); reading
//! files (URDF, model TOML, scenarios) and the built-in models live in `nullspace-io`, the
//! closed-form derivation in `nullspace-symbolic`, and the `nullspace` facade re-exports all
//! three under the paths users know (`nullspace::model`, `nullspace::io`, …).
//!
//! The conventions (units, placements, Jacobian rows, reference frames, θ = T q + θ0,
//! gravity, the dynamics and the sign of λ) are stated once in the facade's crate docs.
//!
//! ```
//! use nullspace_core::{kinematics, Data, ModelDescription};
//! let text = nullspace::builtin::text("planar3r-absolute").unwrap();
//! let description: ModelDescription = nullspace::io::toml::parse(text, "planar3r").unwrap();
//! let model = description.build().unwrap();
//! let mut data = Data::new(&model);
//! kinematics::forward_kinematics(&model, &mut data, &[0.0, std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
//! kinematics::update_frame_placements(&model, &mut data).unwrap();
//! let p = data.frame_placements()[model.frame_id("ee").unwrap().0].translation;
//! assert!((p.x - 2.0).abs() < 1e-12 && (p.y - 1.0).abs() < 1e-12);
//! ```

pub mod constrained;
pub mod constraints;
pub mod control;
pub mod data;
pub mod dynamics;
pub mod error;
pub mod expr;
pub mod feature;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod redundancy;
pub mod reference;
pub mod rng;
pub mod sim;
pub mod singularity;
pub mod spatial;
pub mod tasks;

pub use data::Data;
pub use error::{Error, ErrorKind, NumericError, Result};
pub use model::{FrameId, Model, ModelDescription};
