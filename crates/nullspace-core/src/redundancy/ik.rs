//! Position-level inverse kinematics that returns a configuration q* inside the joint limits.
//!
//! The tasks of a [`Stack`] (with targets) are driven to zero error by the iteration
//! (closed-loop IK, Siciliano et al., *Robotics*, 2009, §3.7, as a fixed-point solver):
//!
//! ```text
//! e_k  = target_k − f_k(q)                       (position: p* − p; orientation: log(R* Rᵀ))
//! ẋ_k  = K e_k,  K = gain / Δt
//! q̇    = SNS_optimal({J_k, ẋ_k}, box)            (Flacco, De Luca & Khatib, T-RO 2015)
//! box  = max(q̇_min, (q_min − q)/Δt) ≤ q̇ ≤ min(q̇_max, (q_max − q)/Δt)   (ICRA 2012, eq. (3))
//! q    ← q + α q̇ Δt
//! ```
//!
//! with q̇_max the joint's velocity limit capped by `max_step / Δt` (one iteration moves a
//! joint by at most `max_step` rad or m), so every iterate stays inside the position limits
//! (continuous joints have none). The step length α starts at 1 and is halved (up to 8
//! times) while the weighted error `Σ‖e_k‖²` of the first level grows: a backtracking
//! line search that, near a singularity where the undamped step is too long, acts like the
//! damping of damped least squares (Wampler 1986; Nakamura & Hanafusa 1986) without biasing
//! the converged answer. When no length of that step decreases the error, the steepest-descent
//! step `q̇ = t J₁ᵀẋ₁` with the Cauchy length `t = ‖ẋ₁‖² / ‖J₁J₁ᵀẋ₁‖²` (Nocedal & Wright,
//! *Numerical Optimization*, 2006, §4.1), clipped to the box, is searched the same way; and
//! when that fails too, up to 3 full steps per run are taken anyway (to leave a stationary
//! point that is not the target). A revolute joint that a step holds at a position limit is
//! moved by ∓2π when that stays within its limits (the same placement: a joint of range ≥ 2π
//! keeps turning the way the step wants instead of stopping at the limit), unless a joint or
//! linear task of the stack reads that coordinate (for it q and q ± 2π differ).
//!
//! **Phase 1** drives the first level alone to the tolerance (its SNS level only). **Phase 2**
//! (stacks of more than one level) then lowers the lower levels inside the first level's
//! solution set: an SNS step of the whole stack (the lower levels in the null space of the
//! higher ones, inside the box), followed by at most 10 phase-1 iterations that bring the
//! first level back within the tolerance; the step is kept when the lower levels' `Σ‖e‖²` then
//! decreased (else its length is halved, up to 8 times). Phase 2 ends when no step is kept or
//! the decrease is at most tolerance²; q* is the last kept point, so its first level is within
//! the tolerance and the lower levels are at a point where the projected gradient of their
//! error vanishes (a posture at the bottom: `N₁ (q_posture − q*) ≈ 0` when no limit binds).
//!
//! The run ends as
//! * [`IkStatus::Converged`]: every task of the first level has position residual ≤
//!   `tolerance` (m) and orientation residual ≤ `tolerance` (rad) (the lower levels as phase 2
//!   left them: see [`IkSolver::residuals`]);
//! * [`IkStatus::NotReachable`]: no progress (no step length decreases the error, or the
//!   first level's residual `√Σ‖e_k‖²` decreased by less than 0.1 % of itself over 20
//!   iterations: at that rate the tolerance is out of reach): the closest point was reached; the report names the
//!   joints held at a position limit that the step wanted to cross, and whether the first
//!   level lost rank (a singular direction);
//! * [`IkStatus::Stalled`]: `max_iterations` reached while still making progress.
//!
//! With `restarts` > 0 the solver runs again from random configurations drawn uniformly
//! within the position limits (±π for unlimited joints) from `seed`, stops at the first
//! converged run, and keeps the best run (lowest first-level error) otherwise.
//! [`reference_stack`] turns a stack and its commands into IK targets at a time t.
//!
//! **On a model with a multi-DoF joint** (a floating or mobile base, a ball joint) q has nq
//! entries and q̇, the box and the limits nv: the step is `q ← q ⊕ α Δt q̇`
//! ([`Model::integrate_in_place`]) with each 1-DoF joint then clamped to its position limits,
//! a restart draws each joint by [`crate::model::JointModel::random`] (a base's position
//! within ±1 m of its start, any orientation), and q* is in nq coordinates (quaternions unit).
//! The 2π wrap at a limit applies to each revolute 1-DoF joint's angle (its velocity entry
//! `idx_v` mapped to its q entry `idx_q`); the multi-DoF joints have none (their rotations
//! are on SO(3) or SO(2)). A joint task on a 1-DoF joint reads its angle, so it turns the
//! wrap off for that joint, as on a fixed base.
//!
//! [`IkSolver::new`] sizes every buffer; [`IkSolver::solve`] never allocates.
//!
//! # Examples
//!
//! ```
//! use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
//! use nullspace::tasks::{Stack, Task, TaskKind};
//! let model = nullspace::builtin::load("ur5").unwrap();
//! let tool = model.frame_id("tool0").unwrap();
//! let reach = Task::new("reach", TaskKind::Position { frame: tool, point: nalgebra::Vector3::zeros(), components: vec![0, 1, 2] })
//!     .with_target(vec![0.4, 0.2, 0.3]);
//! let stack = Stack::sequential(&model, vec![reach]).unwrap();
//! let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
//! let report = ik.solve(&[0.0, -1.0, 1.0, 0.0, 1.0, 0.0]).unwrap();
//! assert_eq!(report.status, IkStatus::Converged);
//! assert!(ik.residuals()[0].position <= 1e-6);
//! ```

mod manifold;

use super::bounds::{ModelLimits, velocity_box};
use super::sns::{SnsSolver, SnsVariant};
use crate::rng::SplitMix64;
use crate::tasks::{Stack, StackState, TaskKind};
use crate::{Data, Error, Model, Result};
use std::time::Instant;

/// Full steps taken per run where no step length decreases the error (see the module docs).
const ESCAPES: usize = 3;

/// Steepest-descent steps allowed per run (see the module docs).
const GRADIENT_STEPS: usize = 10;

/// Hard cap on [`IkSettings::max_iterations`].
///
/// ```
/// use nullspace::redundancy::ik::{IkSettings, MAX_ITERATIONS_CAP};
/// assert!(IkSettings { max_iterations: MAX_ITERATIONS_CAP + 1, ..Default::default() }.validate().is_err());
/// ```
pub const MAX_ITERATIONS_CAP: usize = 100_000;
/// Hard cap on [`IkSettings::restarts`].
///
/// ```
/// use nullspace::redundancy::ik::{IkSettings, MAX_RESTARTS_CAP};
/// assert!(IkSettings { restarts: MAX_RESTARTS_CAP, ..Default::default() }.validate().is_ok());
/// ```
pub const MAX_RESTARTS_CAP: usize = 10_000;

/// Settings of [`IkSolver`] (see the [module docs](self)).
///
/// ```
/// let s = nullspace::redundancy::ik::IkSettings::default();
/// assert!(s.validate().is_ok());
/// assert!(nullspace::redundancy::ik::IkSettings { tolerance: 0.0, ..s }.validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Residual tolerance, m for positions and rad for orientations.
    pub tolerance: f64,
    /// Iterations per run (≤ [`MAX_ITERATIONS_CAP`]).
    pub max_iterations: usize,
    /// Random restarts after the first run (≤ [`MAX_RESTARTS_CAP`]).
    pub restarts: usize,
    /// Seed of the restarts.
    pub seed: u64,
    /// Gain of ẋ = (gain / Δt) e, in (0, 1].
    pub gain: f64,
    /// Δt of one iteration, s (scales the velocity limits into a step).
    pub dt: f64,
    /// Largest joint motion per iteration, rad or m.
    pub max_step: f64,
    /// Largest task error used per iteration (m for position rows, rad for orientation
    /// rows): a longer error is shortened to it, its direction kept (Buss 2004, §7).
    pub max_error: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            tolerance: 1e-6,
            max_iterations: 500,
            restarts: 0,
            seed: 0,
            gain: 1.0,
            dt: 0.1,
            max_step: 0.5,
            max_error: 0.2,
        }
    }
}

impl IkSettings {
    /// Checks every field.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] naming the field.
    ///
    /// ```
    /// let s = nullspace::redundancy::ik::IkSettings { max_iterations: 0, ..Default::default() };
    /// assert!(s.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str, message: String| {
            Err(Error::out_of_range(format!("IK setting {what}"), message))
        };
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return bad(
                "tolerance",
                format!("must be positive, got {}", self.tolerance),
            );
        }
        if self.max_iterations == 0 || self.max_iterations > MAX_ITERATIONS_CAP {
            return bad(
                "max_iterations",
                format!(
                    "must be in 1..={MAX_ITERATIONS_CAP}, got {}",
                    self.max_iterations
                ),
            );
        }
        if self.restarts > MAX_RESTARTS_CAP {
            return bad(
                "restarts",
                format!("must be at most {MAX_RESTARTS_CAP}, got {}", self.restarts),
            );
        }
        if !(self.gain > 0.0 && self.gain <= 1.0) {
            return bad("gain", format!("must be in (0, 1], got {}", self.gain));
        }
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return bad("dt", format!("must be positive, got {}", self.dt));
        }
        if !(self.max_step > 0.0 && self.max_step.is_finite()) {
            return bad(
                "max_step",
                format!("must be positive, got {}", self.max_step),
            );
        }
        if !(self.max_error > 0.0 && self.max_error.is_finite()) {
            return bad(
                "max_error",
                format!("must be positive, got {}", self.max_error),
            );
        }
        Ok(())
    }
}

/// How an IK run ended (see the [module docs](self)).
///
/// ```
/// assert_eq!(nullspace::redundancy::ik::IkStatus::NotReachable.as_str(), "not reachable");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkStatus {
    /// Every first-level task within the tolerance.
    Converged,
    /// No more progress: the closest point was reached.
    NotReachable,
    /// The iteration cap was reached while still making progress.
    Stalled,
}

impl IkStatus {
    /// `converged`, `not reachable` or `stalled`.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::ik::IkStatus::Converged.as_str(), "converged");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            IkStatus::Converged => "converged",
            IkStatus::NotReachable => "not reachable",
            IkStatus::Stalled => "stalled",
        }
    }
}

/// Residual of one task at q*: `position` is ‖e‖ of the translational (or, for joint, CoM
/// and linear tasks, all) rows, `orientation` the norm of the log-map rows (0 when none).
///
/// ```
/// let r = nullspace::redundancy::ik::TaskResidual::default();
/// assert_eq!((r.position, r.orientation), (0.0, 0.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskResidual {
    /// m (or the task's unit).
    pub position: f64,
    /// rad.
    pub orientation: f64,
}

/// Summary of [`IkSolver::solve`]; q*, the residuals and the limiting joints are read from
/// the solver ([`IkSolver::q`], [`IkSolver::residuals`], [`IkSolver::at_limit`]).
///
/// ```
/// use nullspace::redundancy::ik::{IkReport, IkStatus};
/// let r = IkReport { status: IkStatus::Stalled, iterations: 3, total_iterations: 3, runs: 1, best_run: 0, singular: false, seconds: 0.0 };
/// assert_eq!(r.status.as_str(), "stalled");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    /// How the best run ended.
    pub status: IkStatus,
    /// Iterations of the best run.
    pub iterations: usize,
    /// Iterations of every run.
    pub total_iterations: usize,
    /// Runs made (1 + restarts used).
    pub runs: usize,
    /// Which run is kept (0 = from q0).
    pub best_run: usize,
    /// The first level lost rank at q* (a singular direction).
    pub singular: bool,
    /// Wall-clock time of the solve, s.
    pub seconds: f64,
}

impl IkReport {
    /// Why the run did not converge, in the words `nullspace ik` prints (empty when it
    /// converged): the coordinates `limited` held at a position limit the step wanted to cross
    /// (names, e.g. from [`IkSolver::at_limit`]), else a singular direction, else the closest
    /// point reached — of this one start, a local minimum of the error that other starts may
    /// improve on, or the best of several; or the iterations spent.
    ///
    /// ```
    /// use nullspace::redundancy::ik::{IkReport, IkStatus};
    /// let r = IkReport { status: IkStatus::NotReachable, iterations: 12, total_iterations: 12,
    ///     runs: 1, best_run: 0, singular: false, seconds: 0.0 };
    /// assert_eq!(r.reason(&["elbow"]), "stopped by the position limits of elbow");
    /// assert_eq!(
    ///     r.reason(&[]),
    ///     "no step reduces the error: the closest point from this start, a local minimum \
    ///      that restarts may improve on"
    /// );
    /// let best_of_five = IkReport { runs: 5, ..r };
    /// assert_eq!(
    ///     best_of_five.reason(&[]),
    ///     "no step reduces the error: the closest point of 5 starts"
    /// );
    /// ```
    pub fn reason(&self, limited: &[&str]) -> String {
        match self.status {
            IkStatus::Converged => String::new(),
            IkStatus::NotReachable if !limited.is_empty() => {
                format!("stopped by the position limits of {}", limited.join(", "))
            }
            IkStatus::NotReachable if self.singular => "stopped in a singular direction".into(),
            IkStatus::NotReachable if self.runs > 1 => format!(
                "no step reduces the error: the closest point of {} starts",
                self.runs
            ),
            IkStatus::NotReachable => "no step reduces the error: the closest point from this \
                                       start, a local minimum that restarts may improve on"
                .into(),
            IkStatus::Stalled => format!("{} iterations without converging", self.iterations),
        }
    }
}

/// The allocation-free IK solver (see the [module docs](self)).
///
/// ```
/// use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
/// use nullspace::tasks::{Stack, Task, TaskKind};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let tool = model.frame_id("tool0").unwrap();
/// let far = Task::new("reach", TaskKind::Position { frame: tool, point: nalgebra::Vector3::zeros(), components: vec![0, 1, 2] })
///     .with_target(vec![3.0, 0.0, 0.3]);
/// let stack = Stack::sequential(&model, vec![far]).unwrap();
/// let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
/// let report = ik.solve(&[0.0, -1.0, 1.0, 0.0, 1.0, 0.0]).unwrap();
/// assert_eq!(report.status, IkStatus::NotReachable);
/// assert!(ik.residuals()[0].position > 2.0);
/// ```
#[derive(Debug, Clone)]
pub struct IkSolver {
    model: Model,
    stack: Stack,
    settings: IkSettings,
    data: Data,
    state: StackState,
    sns: SnsSolver,
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    v_min: Vec<f64>,
    v_max: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    q_work: Vec<f64>,
    q_trial: Vec<f64>,
    q_best: Vec<f64>,
    q_best_level: Vec<f64>,
    /// q per velocity (the 1-DoF joints' values) on a model with a multi-DoF joint.
    q_v: Vec<f64>,
    q_step: Vec<f64>,
    qdot: Vec<f64>,
    jac: Vec<Vec<f64>>,
    dx: Vec<Vec<f64>>,
    residuals: Vec<TaskResidual>,
    limit_work: Vec<bool>,
    best_at_limit: Vec<bool>,
    /// Per velocity: whether it is a revolute joint's angle (q and q ± 2π place the robot
    /// alike), and that angle's index in q.
    periodic: Vec<Option<usize>>,
    escapes: usize,
    gradient_steps: usize,
    rows0: usize,
}

/// What one run ended with.
#[derive(Clone, Copy)]
struct Run {
    status: IkStatus,
    iterations: usize,
    cost: f64,
    singular: bool,
}

impl IkSolver {
    /// A solver for `stack` on `model`; with `limits` the joint position and velocity limits
    /// of the model bound every step, without only `max_step` does.
    ///
    /// # Errors
    ///
    /// Invalid settings, a task without a target, a level of more rows than joints.
    ///
    /// ```
    /// use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let tool = model.frame_id("tool0").unwrap();
    /// let no_target = Task::new("reach", TaskKind::Pose { frame: tool });
    /// let stack = Stack::sequential(&model, vec![no_target]).unwrap();
    /// assert!(IkSolver::new(&model, stack, IkSettings::default(), true).is_err());
    /// ```
    pub fn new(model: &Model, stack: Stack, settings: IkSettings, limits: bool) -> Result<Self> {
        settings.validate()?;
        if let Some(t) = stack.tasks().iter().find(|t| t.target.is_none()) {
            return Err(Error::InvalidArgument {
                what: format!("IK task `{}`", t.name),
                message: "has no target".into(),
            });
        }
        let n = model.nv();
        let dims = stack.level_dims();
        let max_rows = dims.iter().copied().max().unwrap_or(0);
        if max_rows == 0 || max_rows > n {
            return Err(Error::out_of_range(
                "IK stack",
                format!("levels must have 1..={n} rows (the joints), got {dims:?}"),
            ));
        }
        let sns = SnsSolver::new(n, max_rows, dims.len())?;
        let cap = settings.max_step / settings.dt;
        let mut l = ModelLimits::from_model(model);
        if !limits {
            l.q_min.fill(f64::NEG_INFINITY);
            l.q_max.fill(f64::INFINITY);
            l.v_min.fill(f64::NEG_INFINITY);
            l.v_max.fill(f64::INFINITY);
        }
        for j in 0..n {
            l.v_min[j] = l.v_min[j].max(-cap);
            l.v_max[j] = l.v_max[j].min(cap);
        }
        let state = stack.state(model);
        let nq = model.nq();
        let mut periodic = periodic_coordinates(model);
        // a task that reads q itself (not through the placements) tells q from q ± 2π
        for task in stack.tasks() {
            match &task.kind {
                // its coordinates index v (q, which is v, on a Euclidean model)
                TaskKind::Joint { coordinates }
                | TaskKind::Feature(crate::feature::FeatureSpec::Coordinates(
                    crate::feature::CoordinatesSpec { coordinates },
                )) => {
                    for &c in coordinates {
                        if let Some(p) = periodic.get_mut(c) {
                            *p = None;
                        }
                    }
                }
                // its columns index q
                TaskKind::Linear { matrix } => {
                    for p in periodic.iter_mut() {
                        if p.is_some_and(|c| {
                            c < matrix.ncols() && matrix.column(c).iter().any(|&a| a != 0.0)
                        }) {
                            *p = None;
                        }
                    }
                }
                _ => {}
            }
        }
        Ok(IkSolver {
            model: model.clone(),
            data: Data::new(model),
            state,
            sns,
            settings,
            q_min: l.q_min,
            q_max: l.q_max,
            v_min: l.v_min,
            v_max: l.v_max,
            lo: vec![0.0; n],
            hi: vec![0.0; n],
            q_work: vec![0.0; nq],
            q_trial: vec![0.0; nq],
            q_best: vec![0.0; nq],
            q_best_level: vec![0.0; nq],
            q_v: vec![0.0; n],
            q_step: vec![0.0; n],
            qdot: vec![0.0; n],
            jac: dims.iter().map(|&m| vec![0.0; m * n]).collect(),
            dx: dims.iter().map(|&m| vec![0.0; m]).collect(),
            residuals: vec![TaskResidual::default(); stack.tasks().len()],
            limit_work: vec![false; n],
            best_at_limit: vec![false; n],
            periodic,
            escapes: 0,
            gradient_steps: 0,
            rows0: dims.first().copied().unwrap_or(0),
            stack,
        })
    }

    /// The settings.
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.1]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    /// assert_eq!(ik.settings().max_iterations, 500);
    /// ```
    pub fn settings(&self) -> &IkSettings {
        &self.settings
    }

    /// A starting configuration (nq entries): the middle of each coordinate's position
    /// limits (0 where there are none) and, on a model with a multi-DoF joint, the neutral
    /// configuration of its multi-DoF joints ([`Model::neutral`]).
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// let d = nullspace::builtin::description("ur5").unwrap().description;
    /// let model = d.floating_root().build().unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![6] }).with_target(vec![0.1]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    /// let q0 = ik.default_start();
    /// assert_eq!((q0.len(), q0[6]), (model.nq(), 1.0)); // the identity quaternion's w
    /// ```
    pub fn default_start(&self) -> Vec<f64> {
        let mid = |(a, b): (&f64, &f64)| {
            if a.is_finite() && b.is_finite() {
                0.5 * (a + b)
            } else {
                0.0
            }
        };
        if self.model.is_euclidean() {
            return self.q_min.iter().zip(&self.q_max).map(mid).collect();
        }
        let mut q = self.model.neutral();
        for j in self
            .model
            .joints()
            .iter()
            .filter(|j| j.model.is_euclidean())
        {
            if let (Some(x), Some(a), Some(b)) = (
                q.get_mut(j.idx_q),
                self.q_min.get(j.idx_v),
                self.q_max.get(j.idx_v),
            ) {
                *x = mid((a, b));
            }
        }
        q
    }

    /// The limits used, `(q_min, q_max)` (±∞ where none; per velocity on a model with a
    /// multi-DoF joint, where a 1-DoF joint's limits are at its velocity index).
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.1]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let ik = IkSolver::new(&model, stack, IkSettings::default(), false).unwrap();
    /// assert!(ik.position_limits().0[0].is_infinite());
    /// ```
    pub fn position_limits(&self) -> (&[f64], &[f64]) {
        (&self.q_min, &self.q_max)
    }

    /// Sets the target of task `i` (the convention of [`crate::tasks::Task::target`]: the
    /// position, or `[x, y, z, roll, pitch, yaw]` for a pose); does not allocate.
    ///
    /// # Errors
    ///
    /// No task `i`, or a target of the wrong length.
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.1]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    /// ik.set_target(0, &[0.3]).unwrap();
    /// ik.solve(&[0.0; 6]).unwrap();
    /// assert!((ik.q()[0] - 0.3).abs() < 1e-6);
    /// assert!(ik.set_target(0, &[0.3, 0.1]).is_err());
    /// ```
    pub fn set_target(&mut self, i: usize, target: &[f64]) -> Result<()> {
        match self.stack.tasks().get(i) {
            Some(task) => self.state.set_target(i, &task.kind, target),
            None => Err(Error::out_of_range("IK set_target", format!("no task {i}"))),
        }
    }

    /// q* of the last solve.
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.1]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    /// ik.solve(&[0.0; 6]).unwrap();
    /// assert!((ik.q()[0] - 0.1).abs() < 1e-6);
    /// ```
    pub fn q(&self) -> &[f64] {
        &self.q_best
    }

    /// Residual of each task at q* (same order as the stack's tasks).
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.1]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    /// ik.solve(&[0.0; 6]).unwrap();
    /// assert_eq!(ik.residuals().len(), 1);
    /// ```
    pub fn residuals(&self) -> &[TaskResidual] {
        &self.residuals
    }

    /// Joints held at a position limit that the last step of the kept run wanted to cross
    /// (the limits that stopped a run that is not reachable).
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![9.0]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    /// ik.solve(&[0.0; 6]).unwrap(); // joint 0 is limited to ±2π
    /// assert!(ik.at_limit()[0]);
    /// ```
    pub fn at_limit(&self) -> &[bool] {
        &self.best_at_limit
    }

    /// Solves from `q0`, then from random restarts (see the [module docs](self)); never
    /// allocates.
    ///
    /// # Errors
    ///
    /// Wrong length or non-finite `q0`; numerical failure of the kinematics.
    ///
    /// ```
    /// # use nullspace::redundancy::ik::{IkSettings, IkSolver};
    /// # use nullspace::tasks::{Stack, Task, TaskKind};
    /// # let model = nullspace::builtin::load("ur5").unwrap();
    /// # let t = Task::new("j", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.1]);
    /// # let stack = Stack::sequential(&model, vec![t]).unwrap();
    /// let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    /// assert!(ik.solve(&[0.0; 5]).is_err());
    /// ```
    pub fn solve(&mut self, q0: &[f64]) -> Result<IkReport> {
        let start = Instant::now();
        crate::error::check_vector("q0", q0, self.q_work.len())?;
        self.model.check_configuration(q0)?;
        let mut rng = SplitMix64::new(self.settings.seed);
        let mut best: Option<(Run, usize)> = None;
        let mut total = 0;
        let mut runs = 0;
        for r in 0..=self.settings.restarts {
            if !self.model.is_euclidean() {
                // on the manifold: 1-DoF joints clamped / drawn within their limits, the
                // multi-DoF joints as given / drawn by JointModel::random
                self.q_work.copy_from_slice(q0);
                if r > 0 {
                    manifold::random_restart(
                        &self.model,
                        &mut rng,
                        &self.q_min,
                        &self.q_max,
                        &mut self.q_work,
                    );
                }
                manifold::clamp_joints(&self.model, &self.q_min, &self.q_max, &mut self.q_work);
            } else if r == 0 {
                for (j, q) in self.q_work.iter_mut().enumerate() {
                    *q = q0[j].clamp(self.q_min[j], self.q_max[j]);
                }
            } else {
                for j in 0..self.q_work.len() {
                    let (a, b) = (self.q_min[j], self.q_max[j]);
                    let (a, b) = if a.is_finite() && b.is_finite() {
                        (a, b)
                    } else {
                        (-std::f64::consts::PI, std::f64::consts::PI)
                    };
                    self.q_work[j] = rng.uniform(a, b);
                }
            }
            let run = self.run_once()?;
            runs += 1;
            total += run.iterations;
            if best.is_none_or(|(b, _)| run.cost < b.cost) {
                best = Some((run, r));
                self.q_best.copy_from_slice(&self.q_work);
                self.best_at_limit.copy_from_slice(&self.limit_work);
            }
            if run.status == IkStatus::Converged {
                break;
            }
        }
        let (run, best_run) = best.ok_or_else(|| Error::InvalidArgument {
            what: "IK".into(),
            message: "no run was made".into(),
        })?;
        // residuals at q*
        self.q_work.copy_from_slice(&self.q_best);
        self.evaluate_q()?;
        self.fill_residuals();
        Ok(IkReport {
            status: run.status,
            iterations: run.iterations,
            total_iterations: total,
            runs,
            best_run,
            singular: run.singular,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    fn evaluate_q(&mut self) -> Result<()> {
        self.stack.evaluate(
            &self.model,
            &mut self.data,
            &mut self.state,
            &self.q_work,
            None,
        )
    }

    fn fill_residuals(&mut self) {
        for (i, task) in self.stack.tasks().iter().enumerate() {
            let e = self.state.errors.get(i).map_or(&[][..], Vec::as_slice);
            let norm = |s: &[f64]| s.iter().map(|x| x * x).sum::<f64>().sqrt();
            let (p, o) = match task.kind {
                TaskKind::Orientation { .. } => (0.0, norm(e)),
                TaskKind::Pose { .. } => (
                    norm(e.get(..3).unwrap_or(&[])),
                    norm(e.get(3..).unwrap_or(&[])),
                ),
                _ => (norm(e), 0.0),
            };
            if let Some(r) = self.residuals.get_mut(i) {
                *r = TaskResidual {
                    position: p,
                    orientation: o,
                };
            }
        }
    }

    /// Σ‖e‖² of the first level, and whether it is within the tolerance.
    fn first_level_cost(&mut self) -> (f64, bool) {
        self.fill_residuals();
        let tol = self.settings.tolerance;
        let mut cost = 0.0;
        let mut ok = true;
        if let Some(level) = self.stack.levels().first() {
            for &i in level {
                if let Some(r) = self.residuals.get(i) {
                    cost += r.position * r.position + r.orientation * r.orientation;
                    ok &= r.position <= tol && r.orientation <= tol;
                }
            }
        }
        (cost, ok)
    }

    /// Loads the first `levels` SNS levels from the evaluated state and the box at q; solves.
    fn step_direction(&mut self, levels: usize) -> Result<bool> {
        let n = self.qdot.len();
        let k_gain = self.settings.gain / self.settings.dt;
        self.sns.clear_levels();
        for (k, level) in self.stack.levels().iter().enumerate().take(levels) {
            let (Some(jac), Some(dx)) = (self.jac.get_mut(k), self.dx.get_mut(k)) else {
                continue;
            };
            let mut row = 0;
            for &i in level {
                let (Some(j), Some(e)) = (self.state.jacobians.get(i), self.state.errors.get(i))
                else {
                    continue;
                };
                for r in 0..j.nrows() {
                    for c in 0..n {
                        jac[(row + r) * n + c] = j[(r, c)];
                    }
                    dx[row + r] = k_gain * e[r];
                }
                let kind = self.stack.tasks().get(i).map(|t| &t.kind);
                let split = if matches!(kind, Some(TaskKind::Pose { .. })) {
                    3
                } else {
                    j.nrows()
                };
                if let Some(part) = dx.get_mut(row..row + split) {
                    clamp_norm(part, k_gain * self.settings.max_error);
                }
                if let Some(part) = dx.get_mut(row + split..row + j.nrows()) {
                    clamp_norm(part, k_gain * self.settings.max_error);
                }
                row += j.nrows();
            }
            self.sns.push_level(jac, dx)?;
        }
        let limits = super::bounds::JointLimitsView {
            q_min: &self.q_min,
            q_max: &self.q_max,
            v_min: &self.v_min,
            v_max: &self.v_max,
            a_max: None,
        };
        let q_v: &[f64] = if self.model.is_euclidean() {
            &self.q_work
        } else {
            self.model
                .joint_values_per_velocity(&self.q_work, &mut self.q_v);
            &self.q_v
        };
        velocity_box(&limits, q_v, self.settings.dt, &mut self.lo, &mut self.hi)?;
        self.sns.set_bounds(&self.lo, &self.hi)?;
        self.sns.solve(SnsVariant::Optimal)?;
        self.qdot.copy_from_slice(self.sns.qdot());
        let singular = self.sns.reports().first().is_some_and(|r| r.rank < r.rows);
        // joints at a position limit that the first level would push further
        for j in 0..n {
            let at_lo = q_v[j] - self.q_min[j] <= 1e-9 && self.lo[j] >= -1e-12;
            let at_hi = self.q_max[j] - q_v[j] <= 1e-9 && self.hi[j] <= 1e-12;
            let sat = self.sns.saturated(0).get(j).copied().unwrap_or(false);
            self.limit_work[j] = (at_lo || at_hi) && sat;
        }
        Ok(singular)
    }

    /// One phase-1 iteration at the evaluated `q_work` of first-level cost `cost`: the SNS
    /// step, then the backtracking line search on the first level's cost. Returns the new
    /// `(cost, within tolerance)`, or None (q_work and the state restored) when no step
    /// length decreases the cost; and whether the first level is rank deficient.
    fn first_level_step(&mut self, cost: f64) -> Result<(Option<(f64, bool)>, bool)> {
        let dt = self.settings.dt;
        let mut singular = self.step_direction(1)?;
        if self.wrap_at_limits() {
            singular = self.step_direction(1)?;
        }
        for direction in 0..2 {
            if direction == 1 {
                if self.gradient_steps == 0 || !self.gradient_direction() {
                    break;
                }
                self.gradient_steps -= 1;
            }
            let mut alpha = 1.0;
            for _ in 0..=8 {
                manifold::step_clamped(
                    &self.model,
                    (&self.q_work, &self.qdot, (alpha, dt)),
                    (&self.q_min, &self.q_max),
                    &mut self.q_trial,
                );
                std::mem::swap(&mut self.q_work, &mut self.q_trial);
                self.evaluate_q()?;
                let (c, o) = self.first_level_cost();
                if c < cost || o {
                    return Ok((Some((c, o)), singular));
                }
                std::mem::swap(&mut self.q_work, &mut self.q_trial);
                alpha *= 0.5;
            }
        }
        if self.escapes > 0 {
            // a stationary point of the error that is not the target: the full step anyway
            self.escapes -= 1;
            manifold::step_clamped(
                &self.model,
                (&self.q_work, &self.qdot, (1.0, dt)),
                (&self.q_min, &self.q_max),
                &mut self.q_trial,
            );
            std::mem::swap(&mut self.q_work, &mut self.q_trial);
            self.evaluate_q()?;
            let (c, o) = self.first_level_cost();
            return Ok((Some((c, o)), singular));
        }
        self.evaluate_q()?;
        self.fill_residuals();
        Ok((None, singular))
    }

    /// Replaces the step by the steepest-descent one of the first level, `q̇ = t Jᵀẋ` with
    /// the Cauchy step `t = ‖ẋ‖² / ‖J Jᵀẋ‖²` (the minimum of the linear model along it), each
    /// joint clipped to the box: a descent direction wherever the gradient is not zero, for
    /// when no length of the Gauss-Newton step decreases the error (near a singularity).
    /// Returns false when the gradient vanishes.
    fn gradient_direction(&mut self) -> bool {
        let n = self.qdot.len();
        let (Some(jac), Some(dx)) = (self.jac.first(), self.dx.first()) else {
            return false;
        };
        let m = self.rows0.min(dx.len());
        for c in 0..n {
            self.qdot[c] = (0..m).map(|r| jac[r * n + c] * dx[r]).sum();
        }
        let e2: f64 = dx.iter().take(m).map(|x| x * x).sum();
        let jg2: f64 = (0..m)
            .map(|r| {
                let v: f64 = (0..n).map(|c| jac[r * n + c] * self.qdot[c]).sum();
                v * v
            })
            .sum();
        if !(jg2 > 0.0 && jg2.is_finite()) {
            return false;
        }
        let t = e2 / jg2;
        for c in 0..n {
            self.qdot[c] = (t * self.qdot[c]).clamp(self.lo[c], self.hi[c]);
        }
        true
    }

    /// Moves every revolute joint that the last step held at a position limit by ∓2π when
    /// that stays within its limits (the same placement; the joint can then keep turning the
    /// way the step wants). Returns whether one moved.
    fn wrap_at_limits(&mut self) -> bool {
        use std::f64::consts::TAU;
        let mut moved = false;
        for (j, p) in self.periodic.iter().enumerate() {
            // j indexes v (the limits and limit_work), iq the angle in q
            let (Some(iq), true) = (*p, self.limit_work.get(j) == Some(&true)) else {
                continue;
            };
            let (Some(q), Some(&lo), Some(&hi)) = (
                self.q_work.get_mut(iq),
                self.q_min.get(j),
                self.q_max.get(j),
            ) else {
                continue;
            };
            let to = if hi - *q <= 1e-9 { *q - TAU } else { *q + TAU };
            if to >= lo && to <= hi {
                *q = to;
                moved = true;
            }
        }
        moved
    }

    /// One run from self.q_work: the first level to the tolerance, then (stacks of more
    /// than one level) the lower levels inside the first level's solution set.
    fn run_once(&mut self) -> Result<Run> {
        let mut run = self.first_level(self.settings.max_iterations)?;
        if run.status == IkStatus::Converged && self.stack.levels().len() > 1 {
            let budget = self.settings.max_iterations.saturating_sub(run.iterations);
            run.iterations += self.lower_levels(budget)?;
        }
        Ok(run)
    }

    /// Phase 1: iterates until the first level is within the tolerance.
    fn first_level(&mut self, budget: usize) -> Result<Run> {
        const WINDOW: usize = 20;
        self.evaluate_q()?;
        let (mut cost, mut ok) = self.first_level_cost();
        let mut window_cost = cost;
        let mut singular = false;
        self.limit_work.fill(false);
        self.escapes = ESCAPES;
        self.gradient_steps = GRADIENT_STEPS;
        let end = |status, iterations, cost, singular| {
            Ok(Run {
                status,
                iterations,
                cost,
                singular,
            })
        };
        for it in 0..budget {
            if ok {
                return end(IkStatus::Converged, it, cost, singular);
            }
            let (step, s) = self.first_level_step(cost)?;
            singular = s;
            let Some((c, o)) = step else {
                return end(IkStatus::NotReachable, it + 1, cost, singular);
            };
            (cost, ok) = (c, o);
            if (it + 1) % WINDOW == 0 {
                if !ok && window_cost.sqrt() - cost.sqrt() <= 1e-3 * cost.sqrt() {
                    return end(IkStatus::NotReachable, it + 1, cost, singular);
                }
                window_cost = cost;
            }
        }
        let status = if ok {
            IkStatus::Converged
        } else {
            IkStatus::Stalled
        };
        end(status, budget, cost, singular)
    }

    /// Σ‖e‖² of the levels below the first.
    fn lower_cost(&self) -> f64 {
        let mut cost = 0.0;
        for level in self.stack.levels().iter().skip(1) {
            for &i in level {
                if let Some(r) = self.residuals.get(i) {
                    cost += r.position * r.position + r.orientation * r.orientation;
                }
            }
        }
        cost
    }

    /// Phase 2, from a `q_work` whose first level is within the tolerance: SNS steps of the
    /// whole stack, each followed by at most 10 phase-1 iterations that bring the first level
    /// back within the tolerance; a step is kept when it then lowers the lower levels'
    /// Σ‖e‖² (else its length is halved, up to 8 times). Ends when no step is kept, the
    /// decrease is at most tolerance², the cost is below tolerance², or `budget`
    /// iterations were used; `q_work` is then the last kept point. Returns the iterations.
    fn lower_levels(&mut self, budget: usize) -> Result<usize> {
        let dt = self.settings.dt;
        let tol2 = self.settings.tolerance * self.settings.tolerance;
        let mut used = 0;
        self.q_best_level.copy_from_slice(&self.q_work);
        let mut lower = self.lower_cost();
        while used < budget && lower > tol2 {
            self.step_direction(usize::MAX)?;
            self.q_step.copy_from_slice(&self.qdot);
            used += 1;
            let mut alpha = 1.0;
            let mut kept = None;
            for _ in 0..=8 {
                manifold::step_clamped(
                    &self.model,
                    (&self.q_best_level, &self.q_step, (alpha, dt)),
                    (&self.q_min, &self.q_max),
                    &mut self.q_work,
                );
                self.evaluate_q()?;
                let (mut cost, mut ok) = self.first_level_cost();
                for _ in 0..10 {
                    if ok || used >= budget {
                        break;
                    }
                    used += 1;
                    match self.first_level_step(cost)?.0 {
                        Some((c, o)) => (cost, ok) = (c, o),
                        None => break,
                    }
                }
                let l = self.lower_cost();
                if ok && l < lower {
                    kept = Some(l);
                    break;
                }
                alpha *= 0.5;
            }
            let Some(l) = kept else { break };
            self.q_best_level.copy_from_slice(&self.q_work);
            let small = lower - l <= tol2;
            lower = l;
            if small {
                break;
            }
        }
        self.q_work.copy_from_slice(&self.q_best_level);
        self.evaluate_q()?;
        self.fill_residuals();
        Ok(used)
    }
}

/// Per velocity: the index in q of the angle of a revolute joint it is (q and q ± 2π place
/// the robot alike), or None. On a model with a multi-DoF joint, each 1-DoF rotational
/// joint's velocity entry maps to its q entry (`idx_v → idx_q`); the multi-DoF joints' entries
/// are None (their rotations live on SO(3) or SO(2), without a 2π ambiguity in q).
fn periodic_coordinates(model: &Model) -> Vec<Option<usize>> {
    if !model.is_euclidean() {
        let mut out = vec![None; model.nv()];
        if !model.coordinates().is_identity() {
            return out;
        }
        let revolute = |j: &&crate::model::Joint| {
            j.model.nv() == 1 && j.model.is_euclidean() && j.kind.is_rotational()
        };
        for j in model.joints().iter().filter(revolute) {
            if let Some(p) = out.get_mut(j.idx_v) {
                *p = Some(j.idx_q);
            }
        }
        return out;
    }
    let map = model.coordinates();
    (0..model.nq())
        .map(|i| {
            let angle = (0..map.matrix.nrows()).any(|r| {
                map.offset[r] == 0.0
                    && (0..map.matrix.ncols()).all(|c| map.matrix[(r, c)] == f64::from(c == i))
                    && model
                        .joints()
                        .get(r)
                        .is_some_and(|j| j.kind.is_rotational())
            });
            angle.then_some(i)
        })
        .collect()
}

/// Shortens `v` to norm at most `max`, keeping its direction.
fn clamp_norm(v: &mut [f64], max: f64) {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > max {
        let f = max / norm;
        v.iter_mut().for_each(|x| *x *= f);
    }
}

/// The IK targets of a stack and its commands at time `t` (s), and the stack with them set:
/// what `nullspace ik SCENARIO` solves (a scenario composes the inputs:
/// `nullspace::io::run::ik_stack`).
///
/// * a task with a `target` gets `target(t)`;
/// * a task with only a `velocity` ẋ_d gets the value the task would have at `t` if ẋ_d were
///   tracked exactly from `q0` (`initial_q`): `x(q0) + ∫₀ᵗ ẋ_d dτ` for the
///   position-like rows, and `R(t)` from `Ṙ = [ω_d]× R`, `R(0) = R(q0)` for the orientation
///   rows (world axes), both by the midpoint rule on steps of at most `dt`
///   (at most 100000 steps; exact for a constant ẋ_d).
///
/// Orientation targets are returned as roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)),
/// the convention of [`crate::tasks::Task::target`].
///
/// # Errors
///
/// A task without a command; a negative or non-finite `t`; an expression that does not
/// evaluate.
///
/// ```
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let (stack, targets) = nullspace::redundancy::ik::reference_stack(
///     &ex1.model, ex1.stack().unwrap(), &ex1.commands, &ex1.initial_q, ex1.dt, 2.0,
/// ).unwrap();
/// // p moves at (vx, vy) = (0.1, −0.2) m/s from its value at q0
/// let q = &ex1.initial_q;
/// let x0: f64 = q.iter().map(|a| a.cos()).sum();
/// assert!((targets[0][0] - (x0 + 0.2)).abs() < 1e-12);
/// assert_eq!(stack.tasks()[1].target.as_deref(), Some(&targets[1][..]));
/// ```
pub fn reference_stack(
    model: &Model,
    stack: &Stack,
    commands: &[crate::reference::TaskCommand],
    initial_q: &[f64],
    dt: f64,
    t: f64,
) -> Result<(Stack, Vec<Vec<f64>>)> {
    use crate::spatial::{rotation_about_axis, rpy_from_rotation};
    use nalgebra::{Matrix3, Vector3};
    if !(t >= 0.0 && t.is_finite()) {
        return Err(Error::out_of_range(
            "IK time",
            format!("must be a finite time ≥ 0 s, got {t}"),
        ));
    }
    let mut data = Data::new(model);
    let mut state = stack.state(model);
    stack.evaluate(model, &mut data, &mut state, initial_q, None)?;
    let steps = ((t / dt.max(1e-12)).ceil() as usize).clamp(1, 100_000);
    let h = t / steps as f64;
    let exp = |w: Vector3<f64>| -> Matrix3<f64> {
        let a = w.norm();
        if a > 0.0 {
            rotation_about_axis(&(w / a), a)
        } else {
            Matrix3::identity()
        }
    };
    let mut targets = Vec::new();
    let mut tasks = Vec::new();
    for (i, task) in stack.tasks().iter().enumerate() {
        let cmd = commands.get(i).ok_or_else(|| Error::InvalidArgument {
            what: format!("task `{}`", task.name),
            message: "has no command in the scenario".into(),
        })?;
        let value = state.values.get(i).cloned().unwrap_or_default();
        let target: Vec<f64> = match &cmd.target {
            Some(x) => x.iter().map(|e| e.at(t)).collect::<Result<_>>()?,
            None => {
                let rot_rows = match task.kind {
                    TaskKind::Orientation { .. } => Some(0),
                    TaskKind::Pose { .. } => Some(3),
                    _ => None,
                };
                let mut x = value.clone();
                let mut r = rot_rows.map(|o| {
                    let w = Vector3::from_iterator(value.iter().skip(o).take(3).copied());
                    exp(w)
                });
                let mut v = vec![0.0; value.len()];
                for k in 0..steps {
                    let tm = (k as f64 + 0.5) * h;
                    for (vr, e) in v.iter_mut().zip(&cmd.velocity) {
                        *vr = e.at(tm)?;
                    }
                    let lin = rot_rows.unwrap_or(v.len()).min(v.len());
                    for row in 0..lin {
                        x[row] += h * v[row];
                    }
                    if let (Some(o), Some(rm)) = (rot_rows, r.as_mut()) {
                        let w = Vector3::from_iterator(v.iter().skip(o).take(3).copied());
                        *rm = exp(w * h) * *rm;
                    }
                }
                match (rot_rows, r) {
                    (Some(o), Some(rm)) => {
                        let rpy = rpy_from_rotation(&rm);
                        x.truncate(o);
                        x.extend_from_slice(&rpy);
                        x
                    }
                    _ => x,
                }
            }
        };
        tasks.push(task.clone().with_target(target.clone()));
        targets.push(target);
    }
    Ok((Stack::new(model, tasks, stack.levels().to_vec())?, targets))
}
