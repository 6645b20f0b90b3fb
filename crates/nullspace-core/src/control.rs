//! One step of a task-space torque controller: what a user's 1 kHz loop runs per sample.
//!
//! [`ControlStep`] holds a prioritised stack of tasks, PD gains per task, the joint limits
//! and the sample time T, and every buffer of a step, so that [`ControlStep::step`] never
//! allocates. From the measured state (q, q̇) one step computes:
//!
//! 1. **Kinematics** ([`crate::kinematics::compute_jacobians_velocities_and_drift`]): the
//!    placements, the joint Jacobian columns, the body velocities and the drifts, one pass.
//! 2. **Tasks**: per task i its value f_i, error e_i (toward its target; the log map for
//!    orientations), Jacobian J_i (m_i × nv) and drift J̇_i q̇, and the commanded task
//!    acceleration of a PD law with feed-forward (ẋ_d, ẍ_d; zero unless set),
//!
//!    ```text
//!    ẍ_i = ẍ_d,i + K_d,i (ẋ_d,i − J_i q̇) + K_p,i e_i
//!    ```
//!
//! 3. **The priority solve under the joint limits**: the acceleration box of
//!    [`crate::redundancy::bounds::acceleration_box`] (position, velocity and acceleration
//!    limits combined so that every joint can still stop; Flacco, De Luca & Khatib, T-RO
//!    31(3), 2015, §II) and, level by level (the tasks of a level stacked), the optimal SNS
//!    at the acceleration level ([`crate::redundancy::sns`]):
//!
//!    ```text
//!    J_k q̈ = s_k ẍ_k − J̇_k q̇,   lo ≤ q̈ ≤ hi,   s_k ∈ [0, 1] as large as the box allows,
//!    ```
//!
//!    the higher levels kept exactly.
//! 4. **Inverse dynamics** of the commanded acceleration ([`crate::dynamics::rnea`]):
//!    `τ = B(q) q̈ + c(q, q̇) + g(q)`.
//!
//! The phases are public ([`ControlStep::evaluate_tasks`], [`ControlStep::solve`],
//! [`ControlStep::inverse_dynamics`]) so that a controller can read what lies between them
//! (the task errors, the box, the SNS reports) and a benchmark can time each one.
//!
//! Numerical trouble is an outcome, not a NaN: a level that the box cannot hold even at
//! s = 0 is reported [`infeasible`](crate::redundancy::sns::SnsLevelReport::infeasible) by
//! [`ControlStep::reports`], joints whose box had to collapse (a state that cannot stop before
//! its limit) are counted by [`ControlStep::collapsed`], and a non-finite command is an
//! [`Error::NonFinite`].
//!
//! # Examples
//!
//! ```
//! use nullspace::control::{ControlStep, Gains};
//! use nullspace::redundancy::bounds::ModelLimits;
//! use nullspace::tasks::{Stack, Task, TaskKind};
//! let model = nullspace::builtin::description("panda").unwrap().description
//!     .lock("panda_finger_joint1", 0.0).build().unwrap();
//! let hand = model.frame_id("panda_hand").unwrap();
//! let elbow = model.frame_id("panda_link4").unwrap();
//! let tasks = vec![
//!     Task::new("hand", TaskKind::Pose { frame: hand }).with_target(vec![0.4, 0.1, 0.5, 3.14, 0.0, 0.0]),
//!     Task::new("elbow", TaskKind::Position { frame: elbow, point: Default::default(), components: vec![0, 1, 2] }),
//!     Task::new("posture", TaskKind::Joint { coordinates: (0..7).collect() })
//!         .with_target(vec![0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]),
//! ];
//! let stack = Stack::sequential(&model, tasks).unwrap();
//! let gains = vec![Gains::pd(100.0, 20.0), Gains::pd(0.0, 10.0), Gains::pd(25.0, 10.0)];
//! let limits = ModelLimits::from_model(&model).with_acceleration(vec![15.0; 7]).unwrap();
//! let mut control = ControlStep::new(&model, stack, gains, limits, 1e-3).unwrap();
//! let (q, v) = ([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8], [0.0; 7]);
//! let tau = control.step(&model, &q, &v).unwrap();
//! assert_eq!(tau.len(), 7);
//! // the commanded acceleration is inside the box, and τ is its inverse dynamics
//! let (lo, hi) = control.acceleration_box();
//! assert!(control.qdd().iter().zip(lo.iter().zip(hi)).all(|(a, (l, h))| *l - 1e-9 <= *a && *a <= *h + 1e-9));
//! ```

use crate::data::Data;
use crate::error::{check_finite, check_length};
use crate::feature::{Feature, FeatureKind, Target};
use crate::model::Model;
use crate::redundancy::bounds::{ModelLimits, acceleration_box};
use crate::redundancy::sns::{SnsLevelReport, SnsSolver, SnsVariant};
use crate::tasks::Stack;
use crate::{Error, Result, dynamics, kinematics};
use nalgebra::DMatrix;

/// The PD gains of one task: `ẍ = ẍ_d + kd (ẋ_d − J q̇) + kp e` (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// let g = nullspace::control::Gains::pd(100.0, 20.0);
/// assert_eq!((g.kp, g.kd), (100.0, 20.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Proportional gain on the task error, 1/s².
    pub kp: f64,
    /// Derivative gain on the task velocity error, 1/s.
    pub kd: f64,
}

impl Gains {
    /// Gains `kp` (1/s²) and `kd` (1/s).
    ///
    /// ```
    /// assert_eq!(nullspace::control::Gains::pd(4.0, 4.0).kd, 4.0);
    /// ```
    pub fn pd(kp: f64, kd: f64) -> Self {
        Gains { kp, kd }
    }

    /// Critically damped gains of natural frequency ω (rad/s): `kp = ω²`, `kd = 2ω`.
    ///
    /// ```
    /// let g = nullspace::control::Gains::critically_damped(10.0);
    /// assert_eq!((g.kp, g.kd), (100.0, 20.0));
    /// ```
    pub fn critically_damped(omega: f64) -> Self {
        Gains {
            kp: omega * omega,
            kd: 2.0 * omega,
        }
    }
}

/// Per-task buffers of a step.
#[derive(Debug, Clone)]
struct TaskBuffers {
    feature: FeatureKind,
    target: Option<Target>,
    gains: Gains,
    value: Vec<f64>,
    error: Vec<f64>,
    drift: Vec<f64>,
    jacobian: DMatrix<f64>,
    xdot_d: Vec<f64>,
    xddot_d: Vec<f64>,
    /// The commanded task acceleration ẍ_i of the last evaluation.
    command: Vec<f64>,
}

/// A preallocated task-space control step: FK, task Jacobians and drifts, the SNS priority
/// solve inside the acceleration box, inverse dynamics (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::control::{ControlStep, Gains};
/// use nullspace::redundancy::bounds::ModelLimits;
/// use nullspace::tasks::{Stack, Task, TaskKind};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let tool = model.frame_id("tool0").unwrap();
/// let reach = Task::new("reach", TaskKind::Position { frame: tool, point: Default::default(), components: vec![0, 1, 2] })
///     .with_target(vec![0.3, 0.2, 0.4]);
/// let stack = Stack::sequential(&model, vec![reach]).unwrap();
/// let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
/// let mut c = ControlStep::new(&model, stack, vec![Gains::critically_damped(10.0)], limits, 1e-3).unwrap();
/// let q = [0.1, -1.0, 1.2, -0.5, -1.5, 0.0];
/// c.step(&model, &q, &[0.0; 6]).unwrap();
/// assert!(c.reports()[0].scale > 0.0);
/// assert!(c.errors(0).unwrap().iter().any(|e| e.abs() > 0.0));
/// ```
#[derive(Debug, Clone)]
pub struct ControlStep {
    stack: Stack,
    tasks: Vec<TaskBuffers>,
    limits: ModelLimits,
    dt: f64,
    variant: SnsVariant,
    sns: SnsSolver,
    data: Data,
    nv: usize,
    level_jac: Vec<f64>,
    level_x: Vec<f64>,
    level_d: Vec<f64>,
    /// The position of each velocity's joint (the limits' coordinates).
    joint_values: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    collapsed: usize,
    evaluated: bool,
}

impl ControlStep {
    /// A step for `stack` on `model`, with one [`Gains`] per task (in the stack's task order),
    /// the joint limits (with acceleration limits: [`ModelLimits::with_acceleration`]) and
    /// the sample time `dt` (s). Allocates every buffer; the step does not.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when the stack is not for this model or the gains are not one per
    /// task; [`Error::Unsupported`] without acceleration limits; [`Error::OutOfRange`] for a
    /// sample time that is not positive, a level of more rows than the model has velocities,
    /// or gains that are negative or not finite.
    ///
    /// ```
    /// use nullspace::control::{ControlStep, Gains};
    /// use nullspace::redundancy::bounds::ModelLimits;
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// let no_acc = ModelLimits::from_model(&model);
    /// let e = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], no_acc, 1e-3).unwrap_err();
    /// assert!(e.to_string().contains("acceleration limits"));
    /// ```
    pub fn new(
        model: &Model,
        stack: Stack,
        gains: Vec<Gains>,
        limits: ModelLimits,
        dt: f64,
    ) -> Result<Self> {
        let (nq, nv) = (model.nq(), model.nv());
        check_length("stack velocities (the model's nv)", nv, stack.nv())?;
        check_length("gains (one per task)", stack.tasks().len(), gains.len())?;
        check_length("joint limits (one per velocity)", nv, limits.q_min.len())?;
        if limits.a_max.is_none() {
            return Err(Error::Unsupported {
                what: "ControlStep joint limits".into(),
                message: "the acceleration box needs acceleration limits \
                          (ModelLimits::with_acceleration, or limits.acceleration in the model)"
                    .into(),
            });
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::out_of_range(
                "ControlStep sample time",
                format!("must be positive and finite, got {dt}"),
            ));
        }
        if let Some((i, g)) = gains
            .iter()
            .enumerate()
            .find(|(_, g)| !(g.kp >= 0.0 && g.kd >= 0.0 && g.kp.is_finite() && g.kd.is_finite()))
        {
            return Err(Error::out_of_range(
                format!("gains of task '{}'", stack.tasks()[i].name),
                format!(
                    "kp and kd must be finite and ≥ 0, got {} and {}",
                    g.kp, g.kd
                ),
            ));
        }
        let dims = stack.level_dims();
        let max_rows = dims.iter().copied().max().unwrap_or(1).max(1);
        if max_rows > nv {
            return Err(Error::out_of_range(
                "ControlStep level rows",
                format!("a level has {max_rows} rows, more than the model's {nv} velocities"),
            ));
        }
        let sns = SnsSolver::new(nv, max_rows, dims.len().max(1))?;
        let mut tasks = Vec::with_capacity(stack.tasks().len());
        for (task, g) in stack.tasks().iter().zip(gains) {
            let feature = task.feature(model)?;
            let m = task.dim();
            let target = task.target.as_ref().map(|raw| {
                let mut t = Target::default();
                feature.resolve_target(raw, &mut t);
                t
            });
            tasks.push(TaskBuffers {
                feature,
                target,
                gains: g,
                value: vec![0.0; m],
                error: vec![0.0; m],
                drift: vec![0.0; m],
                jacobian: DMatrix::zeros(m, nv),
                xdot_d: vec![0.0; m],
                xddot_d: vec![0.0; m],
                command: vec![0.0; m],
            });
        }
        Ok(ControlStep {
            stack,
            tasks,
            limits,
            dt,
            variant: SnsVariant::Optimal,
            sns,
            data: Data::new(model),
            nv,
            level_jac: vec![0.0; max_rows * nv],
            level_x: vec![0.0; max_rows],
            level_d: vec![0.0; max_rows],
            joint_values: vec![0.0; nv],
            q: vec![0.0; nq],
            v: vec![0.0; nv],
            lo: vec![0.0; nv],
            hi: vec![0.0; nv],
            qdd: vec![0.0; nv],
            tau: vec![0.0; nv],
            collapsed: 0,
            evaluated: false,
        })
    }

    /// Which SNS variant the solve runs (default [`SnsVariant::Optimal`]).
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::{bounds::ModelLimits, sns::SnsVariant};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// c.set_variant(SnsVariant::Basic);
    /// assert_eq!(c.variant(), SnsVariant::Basic);
    /// ```
    pub fn set_variant(&mut self, variant: SnsVariant) {
        self.variant = variant;
    }

    /// The SNS variant of the solve.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::{bounds::ModelLimits, sns::SnsVariant};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// assert_eq!(c.variant(), SnsVariant::Optimal);
    /// ```
    pub fn variant(&self) -> SnsVariant {
        self.variant
    }

    /// The stack this step controls.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// assert_eq!(c.stack().tasks()[0].name, "p");
    /// ```
    pub fn stack(&self) -> &Stack {
        &self.stack
    }

    /// Sets the target of task `i` (the convention of [`crate::tasks::Task::target`]: a
    /// pose is `[x, y, z, roll, pitch, yaw]`). Does not allocate once the task has a target.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] for a task index out of range, [`Error::Dimension`] or
    /// [`Error::NonFinite`] for a bad target.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 0.0)], limits, 1e-3).unwrap();
    /// c.set_target(0, &[0.5]).unwrap();
    /// c.evaluate_tasks(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// assert_eq!(c.errors(0).unwrap(), &[0.5]);
    /// assert!(c.set_target(0, &[0.5, 1.0]).is_err());
    /// ```
    pub fn set_target(&mut self, i: usize, target: &[f64]) -> Result<()> {
        let t = self.task_mut(i)?;
        crate::error::check_vector("target", target, t.feature.target_len())?;
        let slot = t.target.get_or_insert_with(Target::default);
        t.feature.resolve_target(target, slot);
        Ok(())
    }

    /// Sets the feed-forward task velocity ẋ_d and acceleration ẍ_d of task `i` (m entries
    /// each; zero until set).
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] for a task index out of range, [`Error::Dimension`] or
    /// [`Error::NonFinite`] for bad vectors.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(0.0, 0.0)], limits, 1e-3).unwrap();
    /// c.set_feedforward(0, &[0.0], &[2.0]).unwrap();
    /// c.step(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// assert!((c.qdd()[0] - 2.0).abs() < 1e-12); // q̈1 = ẍ_d, inside the box
    /// ```
    pub fn set_feedforward(&mut self, i: usize, xdot: &[f64], xddot: &[f64]) -> Result<()> {
        let t = self.task_mut(i)?;
        let m = t.value.len();
        crate::error::check_vector("feed-forward velocity", xdot, m)?;
        crate::error::check_vector("feed-forward acceleration", xddot, m)?;
        t.xdot_d.copy_from_slice(xdot);
        t.xddot_d.copy_from_slice(xddot);
        Ok(())
    }

    fn task_mut(&mut self, i: usize) -> Result<&mut TaskBuffers> {
        let n = self.tasks.len();
        self.tasks.get_mut(i).ok_or_else(|| {
            Error::out_of_range("ControlStep task", format!("{i} is not a task ({n} tasks)"))
        })
    }

    /// Phase 1 and 2: kinematics, every task's value, error, Jacobian, drift and commanded
    /// acceleration at (q, q̇). Does not allocate.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] / [`Error::NonFinite`] for a bad state.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(0.0, 3.0)], limits, 1e-3).unwrap();
    /// c.evaluate_tasks(&model, &[0.0; 6], &[1.0; 6]).unwrap();
    /// assert_eq!(c.commands(0).unwrap(), &[-3.0]); // kd (0 − J q̇)
    /// assert!(c.evaluate_tasks(&model, &[0.0; 5], &[1.0; 6]).is_err());
    /// ```
    pub fn evaluate_tasks(&mut self, model: &Model, q: &[f64], v: &[f64]) -> Result<()> {
        self.evaluated = false;
        let data = &mut self.data;
        kinematics::compute_jacobians_velocities_and_drift(model, data, q, v)?;
        for t in &mut self.tasks {
            let f = &mut t.feature;
            f.value(model, data, q, &mut t.value)?;
            let shape = t.jacobian.shape();
            f.jacobian(model, data, q, t.jacobian.view_mut((0, 0), shape))?;
            t.error.iter_mut().for_each(|e| *e = 0.0);
            if let Some(target) = &t.target {
                f.error(model, data, q, &t.value, target, &mut t.error)?;
            }
            f.drift(model, data, q, v, &mut t.drift)?;
            // J q̇ accumulated column by column (J is column-major), into the command buffer,
            // then the PD law on it: one pass over J, no index checks per entry.
            let Gains { kp, kd } = t.gains;
            let m = t.command.len();
            t.command.iter_mut().for_each(|c| *c = 0.0);
            if m > 0 {
                for (col, &vj) in t.jacobian.as_slice().chunks_exact(m).zip(v) {
                    for (c, &jrj) in t.command.iter_mut().zip(col) {
                        *c += jrj * vj;
                    }
                }
            }
            for (((c, &xdd), &xd), &e) in t
                .command
                .iter_mut()
                .zip(&t.xddot_d)
                .zip(&t.xdot_d)
                .zip(&t.error)
            {
                *c = xdd + kd * (xd - *c) + kp * e;
            }
        }
        self.q.copy_from_slice(q);
        self.v.copy_from_slice(v);
        if model.is_euclidean() {
            self.joint_values.copy_from_slice(q);
        } else {
            model.joint_values_per_velocity(q, &mut self.joint_values);
        }
        self.evaluated = true;
        Ok(())
    }

    /// Phase 3: the acceleration box at the (q, q̇) of the last
    /// [`evaluate_tasks`](Self::evaluate_tasks) and the SNS solve of the levels it evaluated;
    /// returns q̈. Does not allocate.
    ///
    /// # Errors
    ///
    /// [`Error::WorkspaceMismatch`] before any evaluation; [`Error::NonFinite`] when the
    /// solve gives a non-finite q̈.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![1.0])]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(100.0, 0.0)], limits, 1e-3).unwrap();
    /// assert!(c.solve().is_err()); // evaluate first
    /// c.evaluate_tasks(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// let qdd = c.solve().unwrap();
    /// assert_eq!(qdd[0], 10.0); // 100 rad/s² asked, the limit allows 10
    /// assert!((c.reports()[0].scale - 0.1).abs() < 1e-12);
    /// ```
    pub fn solve(&mut self) -> Result<&[f64]> {
        if !self.evaluated {
            return Err(Error::workspace_mismatch(
                "ControlStep::solve",
                "no tasks evaluated: call evaluate_tasks (or step) first",
            ));
        }
        self.collapsed = acceleration_box(
            &self.limits.view(),
            &self.joint_values,
            &self.v,
            self.dt,
            &mut self.lo,
            &mut self.hi,
        )?;
        self.sns.set_bounds(&self.lo, &self.hi)?;
        self.sns.clear_levels();
        let nv = self.nv;
        for level in self.stack.levels() {
            let mut m = 0;
            for &i in level {
                let Some(t) = self.tasks.get(i) else { continue };
                let mt = t.value.len();
                let (Some(rows), Some(x), Some(d)) = (
                    self.level_jac.get_mut(m * nv..(m + mt) * nv),
                    self.level_x.get_mut(m..m + mt),
                    self.level_d.get_mut(m..m + mt),
                ) else {
                    continue;
                };
                // J_i is column-major, the level matrix row-major: walk J_i once in memory
                // order and scatter each column into the rows.
                if mt > 0 {
                    for (j, col) in t.jacobian.as_slice().chunks_exact(mt).enumerate() {
                        for (row, &a) in rows.chunks_exact_mut(nv).zip(col) {
                            if let Some(o) = row.get_mut(j) {
                                *o = a;
                            }
                        }
                    }
                }
                x.iter_mut().zip(&t.command).for_each(|(o, &a)| *o = a);
                d.iter_mut().zip(&t.drift).for_each(|(o, &a)| *o = a);
                m += mt;
            }
            let (jac, x, d) = (
                self.level_jac.get(..m * nv).unwrap_or(&[]),
                self.level_x.get(..m).unwrap_or(&[]),
                self.level_d.get(..m).unwrap_or(&[]),
            );
            self.sns.push_level_with_drift(jac, x, d)?;
        }
        let qdd = self.sns.solve(self.variant)?;
        check_finite("commanded acceleration q̈", qdd)?;
        self.qdd.copy_from_slice(qdd);
        Ok(&self.qdd)
    }

    /// Phase 4: τ = rnea(q, q̇, q̈) of the last solved q̈, at the evaluated (q, q̇). Does not
    /// allocate.
    ///
    /// # Errors
    ///
    /// As [`crate::dynamics::rnea`].
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(0.0, 0.0)], limits, 1e-3).unwrap();
    /// let q = [0.0, -1.0, 1.0, 0.0, 0.0, 0.0];
    /// c.step(&model, &q, &[0.0; 6]).unwrap();
    /// // at rest with q̈ = 0, τ is gravity
    /// let g = nullspace::dynamics::gravity_torque(&model, &mut nullspace::Data::new(&model), &q).unwrap().to_vec();
    /// assert!(c.tau().iter().zip(&g).all(|(a, b)| (a - b).abs() < 1e-9));
    /// ```
    pub fn inverse_dynamics(&mut self, model: &Model) -> Result<&[f64]> {
        let tau = dynamics::rnea(model, &mut self.data, &self.q, &self.v, &self.qdd)?;
        self.tau.copy_from_slice(tau);
        Ok(&self.tau)
    }

    /// One whole step at (q, q̇): [`evaluate_tasks`](Self::evaluate_tasks),
    /// [`solve`](Self::solve), [`inverse_dynamics`](Self::inverse_dynamics); returns τ.
    /// Does not allocate.
    ///
    /// # Errors
    ///
    /// As the phases.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// assert!(c.step(&model, &[f64::NAN; 6], &[0.0; 6]).is_err());
    /// assert_eq!(c.step(&model, &[0.0; 6], &[0.0; 6]).unwrap().len(), 6);
    /// ```
    pub fn step(&mut self, model: &Model, q: &[f64], v: &[f64]) -> Result<&[f64]> {
        self.evaluate_tasks(model, q, v)?;
        self.solve()?;
        self.inverse_dynamics(model)
    }

    /// q̈ of the last [`solve`](Self::solve).
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// assert_eq!(c.qdd(), &[0.0; 6]);
    /// ```
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// τ of the last [`inverse_dynamics`](Self::inverse_dynamics).
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// assert_eq!(c.tau().len(), 6);
    /// ```
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// The acceleration box `(lo, hi)` of the last solve.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// c.step(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// assert_eq!(c.acceleration_box().1[0], 10.0);
    /// ```
    pub fn acceleration_box(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }

    /// Joints whose box collapsed in the last solve (a state that cannot stop before its
    /// limit; see [`acceleration_box`]).
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// c.step(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// assert_eq!(c.collapsed(), 0);
    /// ```
    pub fn collapsed(&self) -> usize {
        self.collapsed
    }

    /// The SNS report of every level of the last solve (scale, rank, residual, infeasible…).
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// c.step(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// assert!(c.reports()[0].achieved);
    /// ```
    pub fn reports(&self) -> &[SnsLevelReport] {
        self.sns.reports()
    }

    /// The error e of task `i` at the last evaluation (`None`: no such task).
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// assert!(c.errors(1).is_none());
    /// ```
    pub fn errors(&self, i: usize) -> Option<&[f64]> {
        self.tasks.get(i).map(|t| t.error.as_slice())
    }

    /// The commanded task acceleration ẍ_i of task `i` at the last evaluation.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// assert_eq!(c.commands(0).unwrap(), &[0.0]);
    /// ```
    pub fn commands(&self, i: usize) -> Option<&[f64]> {
        self.tasks.get(i).map(|t| t.command.as_slice())
    }

    /// The Jacobian J_i (m × nv) and drift J̇_i q̇ of task `i` at the last evaluation.
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![2] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// c.evaluate_tasks(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// let (j, drift) = c.jacobian_and_drift(0).unwrap();
    /// assert_eq!((j[(0, 2)], drift[0]), (1.0, 0.0));
    /// ```
    pub fn jacobian_and_drift(&self, i: usize) -> Option<(&DMatrix<f64>, &[f64])> {
        self.tasks.get(i).map(|t| (&t.jacobian, t.drift.as_slice()))
    }

    /// The workspace of the last step (placements, Jacobians, velocities at (q, q̇)).
    ///
    /// ```
    /// # use nullspace::control::{ControlStep, Gains};
    /// # use nullspace::redundancy::bounds::ModelLimits;
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let stack = Stack::sequential(&model, vec![Task::new("p", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// # let limits = ModelLimits::from_model(&model).with_acceleration(vec![10.0; 6]).unwrap();
    /// let mut c = ControlStep::new(&model, stack, vec![Gains::pd(1.0, 1.0)], limits, 1e-3).unwrap();
    /// c.step(&model, &[0.0; 6], &[0.0; 6]).unwrap();
    /// let tool = model.frame_id("tool0").unwrap();
    /// assert!(nullspace::kinematics::frame_placement(&model, c.data(), tool).is_ok());
    /// ```
    pub fn data(&self) -> &Data {
        &self.data
    }
}
