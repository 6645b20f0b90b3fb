//! Closed-loop inverse kinematics (CLIK) runs: at each step the stack's solver gets
//! `b_k = ẋ_d(t) + K e` per task and the configuration advances by `q ← q + Δt q̇`
//! (Siciliano et al., *Robotics*, 2009, §3.7).
//!
//! The error of a task with a target is `target(t) − f(q)` (the log map for orientations).
//! A vector task without a target (position, joint, CoM, linear) tracks the reference
//! `x_ref(t) = f(q0) + ∫ ẋ_d dt`; an orientation or pose without target has no error.
//!
//! The algorithm takes typed inputs ([`ClikInputs`]: model, stack, commands compiled with
//! their parameters, q0), [`ClikSettings`] (Δt, duration, divergence speed, tolerance,
//! limits on/off) and a [`StackSolverChoice`]: [`run_with`]. A scenario file composes them
//! in `nullspace-io` (`nullspace::io::run::clik`, `nullspace::io::run::clik_scenario`).
//!
//! A run stops as `Diverged` when a joint speed exceeds `max_joint_speed`: the exact
//! solution near a singularity, for instance. Nothing is ever NaN.
//!
//! A run that reaches its duration has *converged* when every task's final error satisfies
//! `|e_i|₂ ≤ tol` (the scenario's `[clik] tolerance`, default 1e-3): [`ClikRun::residuals`],
//! [`ClikRun::converged`]. An unreachable target completes the duration without converging.
//! Every step is also checked against the joints' position and velocity limits
//! ([`crate::sim::limits`]); the run reports what it left.
//!
//! # Joint limits
//!
//! With [`ClikSettings::limits`] on (the default) and a model that has limits
//! ([`ModelLimits::from_model`]: some finite position or velocity limit; a velocity limit
//! of 0, as some vendor URDFs write for "unspecified", counts as none), every step is held
//! inside the velocity box of [`super::bounds::velocity_box`] (Flacco, De Luca & Khatib,
//! ICRA 2012, eq. (3)) with T = Δt:
//!
//! ```text
//! lo = max(q̇_min, (q_min − q)/Δt) ≤ q̇ ≤ min(q̇_max, (q_max − q)/Δt) = hi
//! ```
//!
//! so that `q + Δt q̇` stays inside the position limits and q̇ inside the velocity limits.
//!
//! * **SNS** (`Sns { variant }`, [`SnsSolver`]): the box is the solver's. Each level k is
//!   scaled by `s_k ∈ [0, 1]` (`J_1 q̇ = s_1 ẋ_1`: the direction of the primary task is
//!   kept), lower levels never change what higher ones achieve; the sample records
//!   [`ClikSample::scales`] and the saturated joints.
//! * **Exact / damped** (`Priority`, [`PrioritySolver`]): the solver's q̇ is scaled
//!   uniformly, `q̇ ← α q̇` with
//!
//!   ```text
//!   α = max { a ∈ [0, 1] : min(lo, 0) ≤ a q̇ ≤ max(hi, 0) }
//!   ```
//!
//!   (the relaxation by 0 lets a joint that rounding left a hair beyond a limit stay where
//!   it is instead of being pushed out). The direction of q̇ is kept, so every level's
//!   achieved velocity `J_k q̇` shrinks by the same α: the priorities are untouched but the
//!   whole motion slows down; a step with α < 1 counts in [`ClikRun::steps_scaled`] and the
//!   joints whose bound sets α are the sample's [`ClikSample::saturated`]
//!   ([`ClikSample::step_scale`] = α).
//!
//! * **HQP** (`Hqp { layout, .. }`, [`HqpStep`]): the box is the hard constraint of a
//!   hierarchical QP ([`super::hqp`]) whose level k holds the equality rows
//!   `J_i q̇ = ẋ_d,i + K_i e_i` of the stack level it names and the rows
//!   `K (f_min − f) ≤ J q̇ ≤ K (f_max − f)` of its inequality tasks
//!   ([`super::hqp_tasks`]); each level minimises its slack ‖w_k‖ given the optimum of the
//!   levels above (Kanoun, Lamiraux & Wieber 2011; Escande, Mansard & Wieber 2014), warm-
//!   started from the previous step. The sample records [`ClikSample::slacks`] (per level
//!   ‖w_k‖, the "level achievement": 0 when the level is met), the state of every
//!   inequality task ([`ClikSample::inequalities`]) and the joints at a bound of the box.
//!   With equality tasks only and no limits it is the exact solver's minimum-norm answer.
//!
//! With limits off (or none in the model) no step is changed.
//!
//! # Examples
//!
//! The exam's exercise 1 (`builtin:ex1`) for 0.1 s:
//!
//! ```
//! use nullspace::io::scenario;
//! use nullspace::redundancy::clik::{self, ClikOutcome};
//! let mut ex1 = scenario::load("builtin:ex1", &[]).unwrap();
//! ex1.duration = 0.1;
//! let run = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
//! assert_eq!(run.outcome, ClikOutcome::Completed);
//! assert_eq!(run.samples.len(), 101); // t = 0, 1 ms, …, 100 ms
//! let last = run.samples.last().unwrap();
//! assert!((last.t - 0.1).abs() < 1e-12);
//! // K = 0: the end-effector follows v_d up to the Euler drift of q ← q + Δt q̇
//! assert!(last.errors[0].iter().all(|e| e.abs() < 1e-3));
//! assert!(!run.limits_used); // the exam's robot has no limits
//! ```

use super::bounds::{ModelLimits, velocity_box};
use super::hqp::RowState;
use super::hqp_tasks::{HqpLayout, HqpStep, InequalityState};
use super::sns::{SnsSolver, SnsVariant};
use super::{Method, PrioritySettings, PrioritySolver};
use crate::reference::TaskCommand;
use crate::tasks::{Stack, StackState, TaskKind};
use crate::{Data, Error, Model, Result};

/// The default `[clik] tolerance`: a CLIK run whose every task ends with |e|₂ ≤ 1 mm (or
/// 1 mrad) has converged.
///
/// ```
/// assert_eq!(nullspace::io::scenario::DEFAULT_CLIK_TOLERANCE, 1e-3);
/// ```
pub const DEFAULT_CLIK_TOLERANCE: f64 = 1e-3;

/// The longest CLIK run accepted, in steps (each is recorded).
///
/// ```
/// use nullspace::io::scenario;
/// let (mut file, _) = scenario::read("builtin:ex1").unwrap();
/// file.clik.get_or_insert_with(Default::default).duration = Some(1e5);
/// let err = scenario::build(file, "ex1", None, &[]).unwrap_err();
/// assert!(err.to_string().contains("clik"), "{err}");
/// assert_eq!(scenario::MAX_CLIK_STEPS, 1e6);
/// ```
pub const MAX_CLIK_STEPS: f64 = 1e6;

/// The solver of each CLIK step (see the [module docs](self)): priority, SNS or the
/// hierarchical QP.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::{clik::StackSolverChoice, sns::SnsVariant, PrioritySettings};
/// let exact = StackSolverChoice::Priority(PrioritySettings::default());
/// let osns = StackSolverChoice::Sns { variant: SnsVariant::Optimal, rank_tolerance: 1e-10 };
/// assert_eq!((exact.name(), osns.name()), ("exact", "osns"));
/// assert!(osns.is_sns() && !exact.is_sns());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum StackSolverChoice {
    /// The task-priority solver, exact or damped, with its settings.
    Priority(PrioritySettings),
    /// Saturation in the Null Space inside the joint box.
    Sns {
        /// Basic (`sns`) or optimal (`osns`).
        variant: SnsVariant,
        /// Rank tolerance of the SNS levels ([`SnsSolver::rank_tolerance`]).
        rank_tolerance: f64,
    },
    /// The hierarchical QP ([`super::hqp`]) of the stack's equality levels and the
    /// inequality tasks of `layout`, under the joint box (module docs).
    Hqp {
        /// The HQP levels and inequality tasks ([`HqpLayout::of_stack`] for the stack alone).
        layout: HqpLayout,
        /// Rank tolerance of the HQP ([`super::hqp::HqpSolver::rank_tolerance`]).
        rank_tolerance: f64,
    },
}

impl StackSolverChoice {
    /// `exact`, `damped`, `sns` or `osns`, as in a scenario's `[solver] method`.
    ///
    /// ```
    /// use nullspace::redundancy::{clik::StackSolverChoice, Method, PrioritySettings};
    /// let damped = PrioritySettings { method: Method::Damped, ..Default::default() };
    /// assert_eq!(StackSolverChoice::Priority(damped).name(), "damped");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            StackSolverChoice::Priority(s) => s.method.as_str(),
            StackSolverChoice::Sns { variant, .. } => variant.as_str(),
            StackSolverChoice::Hqp { .. } => "hqp",
        }
    }

    /// True for the SNS variants (their runs report scale factors).
    ///
    /// ```
    /// use nullspace::redundancy::{clik::StackSolverChoice, sns::SnsVariant};
    /// assert!(StackSolverChoice::Sns { variant: SnsVariant::Basic, rank_tolerance: 1e-10 }.is_sns());
    /// ```
    pub fn is_sns(&self) -> bool {
        matches!(self, StackSolverChoice::Sns { .. })
    }

    /// True for the hierarchical QP (its runs report per-level slacks).
    ///
    /// ```
    /// use nullspace::redundancy::{clik::StackSolverChoice, hqp_tasks::HqpLayout};
    /// let hqp = StackSolverChoice::Hqp { layout: HqpLayout::default(), rank_tolerance: 1e-10 };
    /// assert!(hqp.is_hqp() && !hqp.is_sns() && hqp.name() == "hqp");
    /// ```
    pub fn is_hqp(&self) -> bool {
        matches!(self, StackSolverChoice::Hqp { .. })
    }
}

/// Settings of a CLIK run (defaults: Δt = 1 ms, 1 s, divergence above 1000 rad/s,
/// tolerance 1e-3, limits on).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::clik::ClikSettings;
/// let s = ClikSettings::default();
/// assert!(s.validate().is_ok() && s.limits);
/// assert!(ClikSettings { dt: 0.0, ..s }.validate().is_err());
/// assert_eq!(s.steps(), 1000);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClikSettings {
    /// Time step Δt, s (also the T of the velocity box).
    pub dt: f64,
    /// Duration, s.
    pub duration: f64,
    /// The run stops as diverged when a |q̇_i| exceeds this, rad/s or m/s.
    pub max_joint_speed: f64,
    /// Converged when every task's final |e|₂ is at most this.
    pub tolerance: f64,
    /// Hold every step inside the model's joint limits (when it has any).
    pub limits: bool,
}

impl Default for ClikSettings {
    fn default() -> Self {
        ClikSettings {
            dt: 1e-3,
            duration: 1.0,
            max_joint_speed: 1e3,
            tolerance: DEFAULT_CLIK_TOLERANCE,
            limits: true,
        }
    }
}

impl ClikSettings {
    /// Checks every field (positive and finite) and the number of steps (at most
    /// [`MAX_CLIK_STEPS`]).
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] naming the field.
    ///
    /// ```
    /// use nullspace::redundancy::clik::ClikSettings;
    /// let long = ClikSettings { duration: 1e9, ..Default::default() };
    /// assert!(long.validate().unwrap_err().to_string().contains("steps"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("clik.dt", self.dt),
            ("clik.duration", self.duration),
            ("clik.max_joint_speed", self.max_joint_speed),
            ("clik.tolerance", self.tolerance),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::OutOfRange {
                    what: name.into(),
                    message: format!("{v}: must be a positive number"),
                });
            }
        }
        let steps = (self.duration / self.dt).round();
        if steps > MAX_CLIK_STEPS {
            return Err(Error::OutOfRange {
                what: "clik".into(),
                message: format!(
                    "{steps:.3e} steps (duration / dt), more than the {:.0e} a run may take",
                    MAX_CLIK_STEPS
                ),
            });
        }
        Ok(())
    }

    /// Number of steps, `round(duration / Δt)` (at least 1).
    ///
    /// ```
    /// let s = nullspace::redundancy::clik::ClikSettings { dt: 0.01, duration: 0.1, ..Default::default() };
    /// assert_eq!(s.steps(), 10);
    /// ```
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round().max(1.0) as usize
    }
}

/// What a CLIK run is about: the model, the stack, per task its command (ẋ_d, target,
/// gain), the parameters of the command expressions, the initial configuration.
///
/// # Examples
///
/// ```
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
/// assert_eq!((inputs.commands.len(), inputs.initial_q.len()), (2, 3));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct ClikInputs<'a> {
    /// The model.
    pub model: &'a Model,
    /// The task stack.
    pub stack: &'a Stack,
    /// One command per task of the stack (compiled with their parameters).
    pub commands: &'a [TaskCommand],
    /// q at t = 0.
    pub initial_q: &'a [f64],
}

/// One recorded step.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let mut ex1 = scenario::load("builtin:ex1", &[]).unwrap();
/// ex1.duration = 0.01;
/// let run = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
/// let first = &run.samples[0];
/// assert_eq!((first.t, first.q.clone()), (0.0, ex1.initial_q.clone()));
/// assert_eq!((first.sigma_min.len(), first.damping.len(), first.rank.clone()), (2, 2, vec![2, 1]));
/// assert!(first.qdot_norm() > 0.0 && first.errors.len() == 2);
/// assert!(first.scales.is_empty() && first.step_scale == 1.0 && first.saturated.is_empty());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ClikSample {
    /// Time, s.
    pub t: f64,
    /// Configuration.
    pub q: Vec<f64>,
    /// Joint velocity of the step (after the limits).
    pub qdot: Vec<f64>,
    /// Per task: its error e.
    pub errors: Vec<Vec<f64>>,
    /// Per level: σ_min of the projected Jacobian
    /// ([`crate::singularity::level_sigma_min`], exact on every solver path).
    pub sigma_min: Vec<f64>,
    /// Per level: damping λ (0 with SNS).
    pub damping: Vec<f64>,
    /// Per level: rank used.
    pub rank: Vec<usize>,
    /// SNS only: per level the task scale factor s_k ∈ [0, 1] (empty for exact / damped).
    pub scales: Vec<f64>,
    /// Exact / damped with limits: the uniform scale α of q̇ (1 when the step fitted, and
    /// always 1 with SNS or without limits).
    pub step_scale: f64,
    /// The joints (coordinate indices) at a bound of the box: SNS's saturated set after
    /// the last level, the joints whose bound set α < 1, or the HQP's active box rows.
    pub saturated: Vec<usize>,
    /// HQP only: per level the slack norm ‖w_k‖ (0 when the level is met; empty otherwise).
    pub slacks: Vec<f64>,
    /// HQP only: per inequality task where its rows ended (empty otherwise).
    pub inequalities: Vec<InequalityState>,
}

impl ClikSample {
    /// |q̇|₂ = √(Σ q̇_i²).
    ///
    /// ```
    /// let s = nullspace::redundancy::clik::ClikSample {
    ///     t: 0.0, q: vec![0.0; 2], qdot: vec![3.0, 4.0], errors: vec![], sigma_min: vec![], damping: vec![], rank: vec![],
    ///     scales: vec![], step_scale: 1.0, saturated: vec![], slacks: vec![], inequalities: vec![],
    /// };
    /// assert_eq!(s.qdot_norm(), 5.0);
    /// ```
    pub fn qdot_norm(&self) -> f64 {
        self.qdot.iter().map(|x| x * x).sum::<f64>().sqrt()
    }
}

/// How a run ended.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::clik::{self, ClikOutcome};
/// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// (ex1.duration, ex1.max_joint_speed) = (0.01, 1e-3); // a limit the first step exceeds
/// let run = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
/// assert!(matches!(run.outcome, ClikOutcome::Diverged { t: 0.0, joint_speed } if joint_speed > 1e-3));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClikOutcome {
    /// It reached the end of the duration.
    Completed,
    /// A joint speed exceeded the limit at time `t`.
    Diverged {
        /// When, s.
        t: f64,
        /// The largest |q̇_i|, rad/s or m/s.
        joint_speed: f64,
    },
}

/// A whole run (example at [`run_with`]).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::{clik, Method, PrioritySettings};
/// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// ex1.duration = 0.005;
/// let damped = PrioritySettings { method: Method::Damped, ..ex1.settings.clone() };
/// let run = nullspace::io::run::clik(&ex1, &damped).unwrap();
/// assert_eq!((run.method, run.solver, run.samples.len()), (Method::Damped, "damped", 6));
/// assert_eq!((run.steps, run.steps_scaled), (5, 0));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ClikRun {
    /// Exact or damped (Exact for an SNS run: see `solver`).
    pub method: Method,
    /// The solver: `exact`, `damped`, `sns` or `osns` ([`StackSolverChoice::name`]).
    pub solver: &'static str,
    /// The steps were held inside the model's joint limits (limits on and the model has
    /// some).
    pub limits_used: bool,
    /// The recorded steps (every step up to 5000, then evenly thinned).
    pub samples: Vec<ClikSample>,
    /// How it ended.
    pub outcome: ClikOutcome,
    /// The joints that left their position or velocity limits, at any step.
    pub limits: Vec<crate::sim::limits::LimitViolation>,
    /// Euler steps taken, `q ← q + Δt q̇` (duration / Δt for a completed run; the samples
    /// may be thinned).
    pub steps: usize,
    /// Steps the limits changed: α < 1 (exact / damped) or some s_k < 1 (SNS).
    pub steps_scaled: usize,
    /// Coordinates that were at a bound of the box ([`ClikSample::saturated`]) at any step.
    pub limited_joints: Vec<usize>,
}

impl ClikRun {
    /// Per task: |e|₂ at the last recorded step.
    ///
    /// ```
    /// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// ex1.duration = 0.01;
    /// let run = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
    /// let r = run.residuals();
    /// assert_eq!(r.len(), 2);
    /// assert!(r.iter().all(|e| *e < 1e-4));
    /// ```
    pub fn residuals(&self) -> Vec<f64> {
        self.samples.last().map_or_else(Vec::new, |s| {
            s.errors
                .iter()
                .map(|e| e.iter().map(|x| x * x).sum::<f64>().sqrt())
                .collect()
        })
    }

    /// True when the run completed its duration and every task's final |e|₂ ≤ `tolerance`.
    ///
    /// ```
    /// use nullspace::io::scenario;
    /// let mut ex1 = scenario::load("builtin:ex1", &[]).unwrap();
    /// ex1.duration = 0.01;
    /// let run = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
    /// assert!(run.converged(ex1.tolerance));
    /// assert!(!run.converged(0.0) || run.residuals().iter().all(|e| *e == 0.0));
    /// ```
    pub fn converged(&self, tolerance: f64) -> bool {
        self.outcome == ClikOutcome::Completed && self.residuals().iter().all(|e| *e <= tolerance)
    }
}

/// The solver a stepper holds.
#[derive(Debug, Clone)]
enum StepSolver {
    Priority(PrioritySolver),
    Sns {
        sns: Box<SnsSolver>,
        variant: SnsVariant,
        /// Exact priority solver for σ_min at the recorded steps.
        sigma: PrioritySolver,
    },
    Hqp {
        step: Box<HqpStep>,
        /// Exact priority solver for σ_min at the recorded steps.
        sigma: PrioritySolver,
    },
}

/// The model's limits as the CLIK box uses them ([`ModelLimits::from_model`]): `None` when
/// the model has none; a velocity limit of 0 (some vendor URDFs write it for "unspecified")
/// counts as none.
///
/// ```
/// use nullspace::redundancy::clik::clik_limits;
/// assert!(clik_limits(&nullspace::builtin::load("planar3r-absolute").unwrap()).is_none());
/// let panda = clik_limits(&nullspace::builtin::load("panda").unwrap()).unwrap();
/// assert_eq!(panda.v_max[0], 2.175);
/// ```
pub fn clik_limits(model: &Model) -> Option<ModelLimits> {
    let mut l = ModelLimits::from_model(model);
    for (lo, hi) in l.v_min.iter_mut().zip(l.v_max.iter_mut()) {
        if *lo == 0.0 && *hi == 0.0 {
            (*lo, *hi) = (f64::NEG_INFINITY, f64::INFINITY);
        }
    }
    let finite = l
        .q_min
        .iter()
        .chain(&l.q_max)
        .chain(&l.v_min)
        .chain(&l.v_max)
        .any(|x| x.is_finite());
    finite.then_some(l)
}

/// The largest `a ∈ [0, 1]` with `min(lo, 0) ≤ a q̇ ≤ max(hi, 0)` (module docs); marks the
/// joints whose bound sets it (when it is below 1).
fn uniform_scale(qdot: &[f64], lo: &[f64], hi: &[f64], binding: &mut [bool]) -> f64 {
    let cap = |j: usize| -> f64 {
        let (v, l, h) = (qdot[j], lo[j].min(0.0), hi[j].max(0.0));
        if v > h {
            h / v
        } else if v < l {
            l / v
        } else {
            1.0
        }
    };
    let n = qdot.len().min(lo.len()).min(hi.len()).min(binding.len());
    let alpha = (0..n).map(cap).fold(1.0f64, f64::min).max(0.0);
    for (j, b) in binding.iter_mut().enumerate().take(n) {
        *b = alpha < 1.0 && cap(j) <= alpha * (1.0 + 1e-12);
    }
    alpha
}

/// One CLIK step at a time, every buffer sized once ([`ClikStepper::new`]):
/// [`ClikStepper::set_time`] evaluates the commands at t, [`ClikStepper::solve_at`] computes
/// q̇ at q (inside the limits, module docs) and [`ClikStepper::advance`] moves q by Δt q̇.
/// `solve_at` and `advance` never allocate.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
/// let mut stepper = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
/// let mut q = ex1.initial_q.clone();
/// stepper.set_time(0.0).unwrap();
/// stepper.solve_at(&q).unwrap();
/// let v = stepper.qdot().to_vec();
/// stepper.advance(&mut q);
/// assert!((q[0] - ex1.initial_q[0] - 1e-3 * v[0]).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct ClikStepper<'a> {
    inputs: ClikInputs<'a>,
    dt: f64,
    solver: StepSolver,
    limits: Option<ModelLimits>,
    data: Data,
    state: StackState,
    reference: Vec<Vec<f64>>,
    integrates: Vec<bool>,
    xd: Vec<Vec<f64>>,
    rhs: Vec<Vec<f64>>,
    target: Vec<Vec<f64>>,
    jac: Vec<Vec<f64>>,
    dx: Vec<Vec<f64>>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    qdot: Vec<f64>,
    scales: Vec<f64>,
    saturated: Vec<bool>,
    step_scale: f64,
    /// The joints' values per velocity, for the limits of a model with a multi-DoF joint.
    q_v: Vec<f64>,
}

impl<'a> ClikStepper<'a> {
    /// A stepper for `inputs` (references of the tasks without target taken at q0).
    ///
    /// # Errors
    ///
    /// Invalid settings or q0, commands that do not match the stack, SNS on a level with
    /// more rows than joints.
    ///
    /// ```
    /// use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let mut inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// inputs.commands = &ex1.commands[..1];
    /// assert!(ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).is_err());
    /// ```
    pub fn new(
        inputs: &ClikInputs<'a>,
        settings: &ClikSettings,
        solver: &StackSolverChoice,
    ) -> Result<Self> {
        settings.validate()?;
        let (model, stack) = (inputs.model, inputs.stack);
        let n = model.nv();
        crate::error::check_vector("initial q", inputs.initial_q, model.nq())?;
        crate::error::check_length("CLIK commands", stack.tasks().len(), inputs.commands.len())?;
        let dims = stack.level_dims();
        let solver = match solver {
            StackSolverChoice::Priority(s) => {
                StepSolver::Priority(PrioritySolver::new(n, &dims, s.clone())?)
            }
            StackSolverChoice::Sns {
                variant,
                rank_tolerance,
            } => {
                let max_rows = dims.iter().copied().max().unwrap_or(0);
                if max_rows > n {
                    return Err(Error::Unsupported {
                        what: "SNS stack".into(),
                        message: format!(
                            "every level must have at most {n} rows (the joints), got {dims:?}"
                        ),
                    });
                }
                let mut sns = SnsSolver::new(n, max_rows.max(1), dims.len().max(1))?;
                sns.rank_tolerance = *rank_tolerance;
                let sigma = PrioritySolver::new(n, &dims, PrioritySettings::default())?;
                StepSolver::Sns {
                    sns: Box::new(sns),
                    variant: *variant,
                    sigma,
                }
            }
            StackSolverChoice::Hqp {
                layout,
                rank_tolerance,
            } => StepSolver::Hqp {
                step: Box::new(HqpStep::new(model, stack, layout, *rank_tolerance)?),
                sigma: PrioritySolver::new(n, &dims, PrioritySettings::default())?,
            },
        };
        let mut data = Data::new(model);
        let mut state = stack.state(model);
        stack.evaluate(model, &mut data, &mut state, inputs.initial_q, None)?;
        let integrates = stack
            .tasks()
            .iter()
            .zip(inputs.commands)
            .map(|(t, c)| {
                c.target.is_none()
                    && !matches!(t.kind, TaskKind::Orientation { .. } | TaskKind::Pose { .. })
            })
            .collect();
        let zeros = |d: &[usize]| d.iter().map(|&m| vec![0.0; m]).collect::<Vec<_>>();
        let task_dims: Vec<usize> = stack.tasks().iter().map(|t| t.dim()).collect();
        let target_dims: Vec<usize> = inputs
            .commands
            .iter()
            .map(|c| c.target.as_ref().map_or(0, Vec::len))
            .collect();
        Ok(ClikStepper {
            inputs: *inputs,
            dt: settings.dt,
            limits: if settings.limits {
                clik_limits(model)
            } else {
                None
            },
            reference: state.values.clone(),
            data,
            state,
            solver,
            integrates,
            xd: zeros(&task_dims),
            rhs: zeros(&task_dims),
            target: zeros(&target_dims),
            jac: dims.iter().map(|&m| vec![0.0; m * n]).collect(),
            dx: zeros(&dims),
            lo: vec![f64::NEG_INFINITY; n],
            hi: vec![f64::INFINITY; n],
            qdot: vec![0.0; n],
            scales: vec![1.0; dims.len()],
            saturated: vec![false; n],
            q_v: vec![0.0; n],
            step_scale: 1.0,
        })
    }

    /// True when the steps are held inside the model's limits (limits on and the model has
    /// some).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert!(!s.limits_used()); // the exam's planar robot has none
    /// ```
    pub fn limits_used(&self) -> bool {
        self.limits.is_some()
    }

    /// Evaluates the desired velocities and the targets at time `t`.
    ///
    /// # Errors
    ///
    /// An expression that fails at t (an unknown name, a non-finite value).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let mut s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert!(s.set_time(0.5).is_ok());
    /// ```
    pub fn set_time(&mut self, t: f64) -> Result<()> {
        for (i, c) in self.inputs.commands.iter().enumerate() {
            let (Some(xd), Some(target)) = (self.xd.get_mut(i), self.target.get_mut(i)) else {
                continue;
            };
            for (x, e) in xd.iter_mut().zip(&c.velocity) {
                *x = e.at(t)?;
            }
            if let (Some(tg), Some(task)) = (&c.target, self.inputs.stack.tasks().get(i)) {
                for (x, e) in target.iter_mut().zip(tg) {
                    *x = e.at(t)?;
                }
                self.state.set_target(i, &task.kind, target)?;
            }
        }
        Ok(())
    }

    /// Solves the step at q: errors, `b = ẋ_d + K e`, q̇ from the solver inside the limits.
    ///
    /// # Errors
    ///
    /// q of the wrong length or not finite; solver errors.
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let mut s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// s.set_time(0.0).unwrap();
    /// assert!(s.solve_at(&[f64::NAN; 3]).is_err());
    /// ```
    pub fn solve_at(&mut self, q: &[f64]) -> Result<()> {
        let (model, stack) = (self.inputs.model, self.inputs.stack);
        crate::error::check_vector("q", q, model.nq())?;
        stack.evaluate(model, &mut self.data, &mut self.state, q, None)?;
        for (i, c) in self.inputs.commands.iter().enumerate() {
            let (Some(err), Some(rhs), Some(xd), Some(reference), Some(value)) = (
                self.state.errors.get_mut(i),
                self.rhs.get_mut(i),
                self.xd.get(i),
                self.reference.get(i),
                self.state.values.get(i),
            ) else {
                continue;
            };
            if self.integrates.get(i).copied().unwrap_or(false) {
                for ((e, r), v) in err.iter_mut().zip(reference).zip(value) {
                    *e = r - v;
                }
            }
            for ((b, x), e) in rhs.iter_mut().zip(xd).zip(err.iter()) {
                *b = x + c.gain * e;
            }
        }
        if let Some(l) = &self.limits {
            // per velocity on a model with a multi-DoF joint (ModelLimits::from_model)
            let qv = if model.is_euclidean() {
                q
            } else {
                model.joint_values_per_velocity(q, &mut self.q_v);
                &self.q_v
            };
            velocity_box(&l.view(), qv, self.dt, &mut self.lo, &mut self.hi)?;
        }
        match &mut self.solver {
            StepSolver::Priority(solver) => {
                solver.load_stack(stack, &self.state, &self.rhs)?;
                solver.solve(&mut self.qdot)?;
                self.step_scale = if self.limits.is_some() {
                    uniform_scale(&self.qdot, &self.lo, &self.hi, &mut self.saturated)
                } else {
                    self.saturated.fill(false);
                    1.0
                };
                if self.step_scale < 1.0 {
                    for ((v, l), h) in self.qdot.iter_mut().zip(&self.lo).zip(&self.hi) {
                        *v = (*v * self.step_scale).clamp(l.min(0.0), h.max(0.0));
                    }
                }
            }
            StepSolver::Sns { sns, variant, .. } => {
                load_sns(
                    sns,
                    stack,
                    &self.state,
                    &self.rhs,
                    &mut self.jac,
                    &mut self.dx,
                )?;
                sns.set_bounds(&self.lo, &self.hi)?;
                self.qdot.copy_from_slice(sns.solve(*variant)?);
                for (s, r) in self.scales.iter_mut().zip(sns.reports()) {
                    *s = r.scale;
                }
                let last = sns.levels().saturating_sub(1);
                for (s, x) in self.saturated.iter_mut().zip(sns.saturated(last)) {
                    *s = *x;
                }
            }
            StepSolver::Hqp { step, .. } => {
                let v = step.solve(
                    model,
                    &mut self.data,
                    stack,
                    &self.state,
                    &self.rhs,
                    q,
                    &self.lo,
                    &self.hi,
                )?;
                self.qdot.copy_from_slice(v);
                for (s, b) in self.saturated.iter_mut().zip(step.solver().box_states()) {
                    *s = *b != RowState::Inactive;
                }
            }
        }
        Ok(())
    }

    /// `q ← q ⊕ Δt q̇` ([`Model::integrate_in_place`]: `q + Δt q̇` on a Euclidean model) and
    /// the references of the tasks without target `x_ref += Δt ẋ_d`.
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let mut s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// let mut q = ex1.initial_q.clone();
    /// s.advance(&mut q); // q̇ = 0 before the first solve
    /// assert_eq!(q, ex1.initial_q);
    /// ```
    pub fn advance(&mut self, q: &mut [f64]) {
        self.inputs.model.integrate_in_place(q, &self.qdot, self.dt);
        for ((r, xd), integrates) in self
            .reference
            .iter_mut()
            .zip(&self.xd)
            .zip(&self.integrates)
        {
            if *integrates {
                for (ri, x) in r.iter_mut().zip(xd) {
                    *ri += self.dt * x;
                }
            }
        }
    }

    /// Replaces task `i`'s desired velocity ẋ_d (until the next [`ClikStepper::set_time`]).
    ///
    /// # Errors
    ///
    /// An unknown task or a wrong length.
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let mut s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert!(s.set_desired(1, &[0.3]).is_ok());
    /// assert!(s.set_desired(1, &[0.3, 0.1]).is_err());
    /// ```
    pub fn set_desired(&mut self, i: usize, xd: &[f64]) -> Result<()> {
        let Some(x) = self.xd.get_mut(i) else {
            return Err(Error::OutOfRange {
                what: "set_desired".into(),
                message: format!("task {i} is not in the stack"),
            });
        };
        crate::error::check_length("desired velocity", x.len(), xd.len())?;
        x.copy_from_slice(xd);
        Ok(())
    }

    /// The box `lo ≤ q̇ ≤ hi` of the last step (±∞ without limits).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert_eq!(s.bounds().1[0], f64::INFINITY);
    /// ```
    pub fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }

    /// SNS: per level s_k of the last step (all 1 for exact / damped).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert_eq!(s.scales(), &[1.0, 1.0]);
    /// ```
    pub fn scales(&self) -> &[f64] {
        &self.scales
    }

    /// HQP: per level the slack ‖w_k‖ of the last step (empty for the other solvers).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper, StackSolverChoice};
    /// use nullspace::redundancy::hqp_tasks::HqpLayout;
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let hqp = StackSolverChoice::Hqp { layout: HqpLayout::of_stack(ex1.stack().unwrap()), rank_tolerance: 1e-9 };
    /// let mut s = ClikStepper::new(&inputs, &ClikSettings::default(), &hqp).unwrap();
    /// s.set_time(0.0).unwrap();
    /// s.solve_at(&ex1.initial_q).unwrap();
    /// assert!(s.hqp_slacks().len() == 2 && s.hqp_slacks().iter().all(|w| *w < 1e-12));
    /// assert!(s.inequality_states().is_empty()); // the exam's stack has none
    /// ```
    pub fn hqp_slacks(&self) -> &[f64] {
        match &self.solver {
            StepSolver::Hqp { step, .. } => step.slacks(),
            _ => &[],
        }
    }

    /// HQP: per inequality task where its rows ended in the last step (empty otherwise).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert!(s.inequality_states().is_empty());
    /// ```
    pub fn inequality_states(&self) -> &[InequalityState] {
        match &self.solver {
            StepSolver::Hqp { step, .. } => step.states(),
            _ => &[],
        }
    }

    /// Exact / damped: the uniform scale α of the last step (1 with SNS).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert_eq!(s.step_scale(), 1.0);
    /// ```
    pub fn step_scale(&self) -> f64 {
        self.step_scale
    }

    /// Per coordinate: at a bound of the box in the last step ([`ClikSample::saturated`]).
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert_eq!(s.saturated(), &[false; 3]);
    /// ```
    pub fn saturated(&self) -> &[bool] {
        &self.saturated
    }

    /// q̇ of the last [`ClikStepper::solve_at`].
    ///
    /// ```
    /// # use nullspace::redundancy::clik::{ClikInputs, ClikSettings, ClikStepper};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
    /// let s = ClikStepper::new(&inputs, &ClikSettings::default(), &ex1.solver_choice()).unwrap();
    /// assert_eq!(s.qdot(), &[0.0; 3]);
    /// ```
    pub fn qdot(&self) -> &[f64] {
        &self.qdot
    }

    /// True when the limits changed the last step (α < 1, or some s_k < 1).
    fn step_limited(&self) -> bool {
        match self.solver {
            StepSolver::Priority(_) => self.step_scale < 1.0,
            StepSolver::Sns { .. } => self.scales.iter().any(|s| *s < 1.0),
            StepSolver::Hqp { .. } => self.saturated.iter().any(|s| *s),
        }
    }

    /// The record of the last step at (t, q), with the exact σ_min of every level.
    fn sample(&mut self, t: f64, q: &[f64]) -> Result<ClikSample> {
        let (mut slacks, mut inequalities) = (Vec::new(), Vec::new());
        let (sigma_min, damping, rank, scales) = match &mut self.solver {
            StepSolver::Priority(solver) => {
                solver.refine_sigma_min();
                let r = solver.reports();
                (
                    r.iter().map(|r| r.sigma_min).collect(),
                    r.iter().map(|r| r.damping).collect(),
                    r.iter().map(|r| r.rank).collect(),
                    Vec::new(),
                )
            }
            StepSolver::Sns { sns, sigma, .. } => {
                let mut scratch = vec![0.0; self.qdot.len()];
                sigma.load_stack(self.inputs.stack, &self.state, &self.rhs)?;
                sigma.solve(&mut scratch)?;
                sigma.refine_sigma_min();
                (
                    sigma.reports().iter().map(|r| r.sigma_min).collect(),
                    vec![0.0; sns.levels()],
                    sns.reports().iter().map(|r| r.rank).collect(),
                    self.scales.clone(),
                )
            }
            StepSolver::Hqp { step, sigma } => {
                let mut scratch = vec![0.0; self.qdot.len()];
                sigma.load_stack(self.inputs.stack, &self.state, &self.rhs)?;
                sigma.solve(&mut scratch)?;
                sigma.refine_sigma_min();
                slacks = step.slacks().to_vec();
                inequalities = step.states().to_vec();
                let r = sigma.reports();
                (
                    r.iter().map(|r| r.sigma_min).collect(),
                    vec![0.0; r.len()],
                    r.iter().map(|r| r.rank).collect(),
                    Vec::new(),
                )
            }
        };
        Ok(ClikSample {
            t,
            q: q.to_vec(),
            qdot: self.qdot.clone(),
            errors: self.state.errors.clone(),
            sigma_min,
            damping,
            rank,
            scales,
            step_scale: self.step_scale,
            saturated: (0..self.saturated.len())
                .filter(|&j| self.saturated[j])
                .collect(),
            slacks,
            inequalities,
        })
    }
}

/// Loads the SNS levels (row-major Jacobians and right-hand sides per level, into the
/// buffers `jac` and `dx`) from the evaluated stack.
fn load_sns(
    sns: &mut SnsSolver,
    stack: &Stack,
    state: &StackState,
    rhs: &[Vec<f64>],
    jac: &mut [Vec<f64>],
    dx: &mut [Vec<f64>],
) -> Result<()> {
    let n = sns.dof();
    sns.clear_levels();
    for ((level, jbuf), dbuf) in stack.levels().iter().zip(jac.iter_mut()).zip(dx.iter_mut()) {
        let mut row = 0;
        for &i in level {
            let (Some(j), Some(b)) = (state.jacobians.get(i), rhs.get(i)) else {
                continue;
            };
            for r in 0..j.nrows() {
                for c in 0..n {
                    if let Some(x) = jbuf.get_mut((row + r) * n + c) {
                        *x = j[(r, c)];
                    }
                }
                if let (Some(x), Some(v)) = (dbuf.get_mut(row + r), b.get(r)) {
                    *x = *v;
                }
            }
            row += j.nrows();
        }
        sns.push_level(jbuf, dbuf)?;
    }
    Ok(())
}

/// The CLIK run of typed inputs (module docs): per step, the commands at t, q̇ from the
/// chosen solver inside the limits, `q ← q + Δt q̇`; every step recorded up to 5000, then
/// evenly thinned (the last always kept).
///
/// # Errors
///
/// As [`ClikStepper::new`]; errors of the command expressions at some t.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::clik::{run_with, ClikInputs, ClikSettings, StackSolverChoice};
/// use nullspace::redundancy::sns::SnsVariant;
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let settings = ClikSettings { duration: 0.01, ..Default::default() };
/// let sns = StackSolverChoice::Sns { variant: SnsVariant::Basic, rank_tolerance: 1e-10 };
/// let run = run_with(&nullspace::io::run::clik_inputs(&ex1).unwrap(), &settings, &sns).unwrap();
/// assert_eq!((run.solver, run.samples.len(), run.limits_used), ("sns", 11, false));
/// ```
pub fn run_with(
    inputs: &ClikInputs<'_>,
    settings: &ClikSettings,
    solver: &StackSolverChoice,
) -> Result<ClikRun> {
    let model = inputs.model;
    let mut stepper = ClikStepper::new(inputs, settings, solver)?;
    let mut q = inputs.initial_q.to_vec();
    let steps = settings.steps();
    let stride = steps.div_ceil(5000).max(1);
    let mut samples = Vec::new();
    let mut outcome = ClikOutcome::Completed;
    let mut limits = crate::sim::limits::LimitMonitor::new(model);
    let (mut steps_scaled, mut limited) = (0, vec![false; model.nv()]);
    let mut solved = 0;
    for step in 0..=steps {
        let t = step as f64 * settings.dt;
        stepper.set_time(t)?;
        stepper.solve_at(&q)?;
        solved = step;
        let speed = stepper.qdot().iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diverged = !(speed <= settings.max_joint_speed);
        limits.check(model, t, &q, Some(stepper.qdot()))?;
        if step < steps && stepper.step_limited() {
            steps_scaled += 1;
        }
        for (l, s) in limited.iter_mut().zip(&stepper.saturated) {
            *l |= *s;
        }
        if step % stride == 0 || step == steps || diverged {
            samples.push(stepper.sample(t, &q)?);
        }
        if diverged {
            outcome = ClikOutcome::Diverged {
                t,
                joint_speed: speed,
            };
            break;
        }
        if step == steps {
            break;
        }
        stepper.advance(&mut q);
    }
    if samples.is_empty() {
        return Err(Error::InvalidArgument {
            what: "clik".into(),
            message: "no step was run".into(),
        });
    }
    Ok(ClikRun {
        method: match solver {
            StackSolverChoice::Priority(s) => s.method,
            StackSolverChoice::Sns { .. } | StackSolverChoice::Hqp { .. } => Method::Exact,
        },
        solver: solver.name(),
        limits_used: stepper.limits_used(),
        samples,
        outcome,
        limits: limits.violations(),
        steps: solved,
        steps_scaled,
        limited_joints: (0..limited.len()).filter(|&j| limited[j]).collect(),
    })
}
