//! The joint-posture task on models with multi-DoF joints (spherical, free-flyer, planar):
//! the [`TaskKind::Joint`](super::TaskKind::Joint) task is the joint feature
//! [`crate::feature::joint`], which owns every joint kind (value in posture coordinates, error
//! `difference(q, q_d)`, Jacobian the joint's velocity columns; its module docs give the
//! table). This module keeps the task-side names of its helpers.
//!
//! # Examples
//!
//! ```
//! use nullspace::tasks::{Stack, Task, TaskKind};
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

pub use crate::feature::joint::{
    configuration_from_posture, posture_from_configuration, velocity_indices,
};
