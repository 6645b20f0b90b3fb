//! The control step that `nullspace bench --suite control`, `benches/control.rs` and the tests
//! time and check: the panda (fingers locked at 0) under a 3-level stack at 1 kHz.
//!
//! | level | task | rows | gains (kp, kd) |
//! |---|---|---|---|
//! | 1 | pose of `panda_hand` (position and log-map orientation) | 6 | 400, 40 |
//! | 2 | position of `panda_link4` (the elbow) | 3 | 100, 20 |
//! | 3 | joint posture (every joint) | 7 | 25, 10 |
//!
//! under the acceleration box of the URDF's position and velocity limits and 15 rad/s² per
//! joint (URDF has no acceleration limits), by the optimal SNS, then inverse dynamics: see
//! [`crate::control`].
//!
//! # Examples
//!
//! ```
//! let (model, mut step) = nullspace::control_example::panda().unwrap();
//! let q = nullspace::control_example::PANDA_READY;
//! let tau = step.step(&model, &q, &[0.0; 7]).unwrap();
//! assert!(tau.iter().all(|t| t.is_finite()));
//! assert!(step.reports()[0].scale > 0.0);
//! ```

use crate::control::{ControlStep, Gains};
use crate::redundancy::bounds::ModelLimits;
use crate::tasks::{Stack, Task, TaskKind};
use crate::{Model, Result, builtin};

/// The panda's "ready" configuration (Franka's), rad.
///
/// ```
/// assert_eq!(nullspace::control_example::PANDA_READY.len(), 7);
/// ```
pub const PANDA_READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// The hand target of [`panda`]: `[x, y, z, roll, pitch, yaw]` (m, rad), in front of the
/// robot, pointing down.
///
/// ```
/// assert_eq!(nullspace::control_example::PANDA_HAND_TARGET[3], std::f64::consts::PI);
/// ```
pub const PANDA_HAND_TARGET: [f64; 6] = [0.45, 0.1, 0.45, std::f64::consts::PI, 0.0, 0.0];

/// The panda (fingers locked) and its control step (module docs), sample time 1 ms.
///
/// # Errors
///
/// None in practice (the built-in model and the stack are fixed); the loader's errors are
/// passed on.
///
/// ```
/// let (model, step) = nullspace::control_example::panda().unwrap();
/// assert_eq!((model.nq(), step.stack().level_dims()), (7, vec![6, 3, 7]));
/// ```
pub fn panda() -> Result<(Model, ControlStep)> {
    let model = builtin::description("panda")?
        .description
        .lock("panda_finger_joint1", 0.0)
        .build()?;
    let hand = model.frame_id("panda_hand")?;
    let elbow = model.frame_id("panda_link4")?;
    let ready = PANDA_READY.to_vec();
    let tasks = vec![
        Task::new("hand", TaskKind::Pose { frame: hand }).with_target(PANDA_HAND_TARGET.to_vec()),
        Task::new(
            "elbow",
            TaskKind::Position {
                frame: elbow,
                point: Default::default(),
                components: vec![0, 1, 2],
            },
        )
        .with_target(vec![0.0, 0.0, 0.6]),
        Task::new(
            "posture",
            TaskKind::Joint {
                coordinates: (0..7).collect(),
            },
        )
        .with_target(ready),
    ];
    let stack = Stack::sequential(&model, tasks)?;
    let gains = vec![
        Gains::pd(400.0, 40.0),
        Gains::pd(100.0, 20.0),
        Gains::pd(25.0, 10.0),
    ];
    let limits = ModelLimits::from_model(&model).with_acceleration(vec![15.0; model.nv()])?;
    let step = ControlStep::new(&model, stack, gains, limits, 1e-3)?;
    Ok((model, step))
}
