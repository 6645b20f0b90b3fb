//! Simulation of a scenario's (constrained) dynamics:
//!
//! ```text
//! ẋ = [q̇; q̈],   B q̈ + n = u − τ_f + Aᵀλ,   A q̈ + Ȧq̇ + 2α A q̇ + β² h = 0
//! ```
//!
//! (`τ_f` the viscous friction; α = β = 0 without Baumgarte stabilisation), integrated by
//! RK4, symplectic Euler or adaptive Dormand–Prince. After each step, optionally, the state
//! is projected back onto the constraint manifold in the kinetic-energy metric:
//! `q ← q − A_B^# h` (Gauss–Newton, until |h| ≤ 1e-12) and `q̇ ← q̇ − A_B^# A q̇`.
//!
//! A run stops as diverged, keeping its trajectory, when the state is not finite or `|h|`
//! exceeds the scenario's `max_constraint_error`.
//!
//! **On a model with a multi-DoF joint** (spherical, free-flyer, planar: q has nq entries and
//! v nv, `q̇ = v` means `q(t + h) = q(t) ⊕ ∫ v`), the integrators step the state in local
//! coordinates around the configuration `q_b` at the start of each step (each sample for
//! Dormand–Prince): `x = [δ; v]`, `q = q_b ⊕ δ` ([`Model::integrate`]), and
//!
//! ```text
//! δ̇ = J_r(δ)⁻¹ v = v + ½ ad_δ v + (1/12) ad_δ² v + O(|δ|⁴),   v̇ = q̈(t, q_b ⊕ δ, v)
//! ```
//!
//! ([`Model::local_rate`]; Hairer, Lubich, Wanner, *Geometric Numerical Integration*, §IV.8);
//! after the step `q_b ← q_b ⊕ δ` and δ = 0, so quaternions stay unit and RK4 keeps its order
//! (δ = O(Δt), the truncated terms are O(Δt⁴ |v|)). A Euclidean model steps `x = [q; v]`
//! directly, as before. Constraints on such a model hold frames (feet, hands:
//! [`crate::constraints::floating`]) with `A` over the nv velocities; the projection after a
//! step moves `q_b ← q_b ⊕ (−A_B^# h)`. A PD input takes its target in q (nq) and its error
//! by `difference` ([`crate::sim::contacts`]); a task-space input applies `u = B q̈ + n` on
//! every velocity, a floating base's included (a fully actuated base; with contacts, their
//! forces act on top).
//!
//! # Examples
//!
//! The exam's exercise 2 (`builtin:ex2`): the RP robot's end-effector stays on x = k.
//!
//! ```
//! use nullspace::io::scenario;
//! use nullspace::sim::constrained::SimOutcome;
//! let mut ex2 = scenario::load("builtin:ex2", &[]).unwrap();
//! ex2.simulation.duration = 0.05; // 50 RK4 steps of 1 ms, sampled every 10 ms
//! let run = nullspace::io::run::simulate(&ex2, &mut |_t| {}).unwrap();
//! assert_eq!(run.summary.outcome, SimOutcome::Completed);
//! assert_eq!(run.samples.len(), 6);
//! assert!(run.summary.max_h < 1e-9 && run.summary.max_a_qdot < 1e-9);
//! let last = run.samples.last().unwrap();
//! assert!((last.q[1] * last.q[0].cos() - 0.8).abs() < 1e-9); // h = q2 cos q1 − k
//! ```

use super::input::{Input, Integrator, SimulationSettings};
use super::integrators::{DormandPrince, OdeSystem, Rk4, SemiImplicitEuler, StepStats, Tolerances};
use super::problem::{Simulation, TaskSpaceControl};
use crate::constrained::ConstrainedSolver;
use crate::constraints::ConstraintSet;
use crate::dynamics;
use crate::model::Model;
use crate::{Data, Error, Result};

/// The state of a model with a multi-DoF joint in local coordinates around `base` (module
/// docs): `x = [δ; v]`, `q = base ⊕ δ`, `ẋ = [J_r(δ)⁻¹ v; q̈]`.
struct LocalChart<'s> {
    system: &'s mut ConstrainedSystem,
    base: &'s mut [f64],
    q: &'s mut [f64],
}

impl OdeSystem for LocalChart<'_> {
    fn dim(&self) -> usize {
        self.system.dim()
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
        let model = &self.system.model;
        let n = model.nv();
        let (d, v) = x.split_at(n.min(x.len()));
        for (q, b) in self.q.iter_mut().zip(self.base.iter()) {
            *q = *b;
        }
        model.integrate_in_place(self.q, d, 1.0);
        let (dd, dv) = dx.split_at_mut(n.min(dx.len()));
        model.local_rate(d, v, dd);
        let qdd = self.system.accelerations(t, self.q, v)?;
        for (o, a) in dv.iter_mut().zip(qdd) {
            *o = *a;
        }
        Ok(())
    }
}

impl LocalChart<'_> {
    /// `base ← base ⊕ δ`, δ = 0.
    fn recenter(&mut self, x: &mut [f64]) {
        let n = self.system.model.nv().min(x.len());
        let d = &mut x[..n];
        self.system.model.integrate_in_place(self.base, d, 1.0);
        d.iter_mut().for_each(|x| *x = 0.0);
    }
}

/// The integrators of a run (one is used).
struct Integrators {
    rk4: Rk4,
    euler: SemiImplicitEuler,
    dp: Option<DormandPrince>,
}

/// Advances `x` from `t` to `t_next` with the run's integrator; `after_step` is called after
/// each fixed step (after the whole interval for Dormand–Prince, which is then reset when it
/// returns true).
#[allow(clippy::too_many_arguments)]
fn advance_sample<S: OdeSystem>(
    sys: &mut S,
    integrators: &mut Integrators,
    settings: &SimulationSettings,
    t: &mut f64,
    x: &mut [f64],
    t_next: f64,
    k1: &mut Option<Vec<f64>>,
    stats: &mut StepStats,
    after_step: &mut dyn FnMut(&mut S, &mut [f64]) -> Result<bool>,
) -> Result<()> {
    if let Some(dp) = &mut integrators.dp {
        dp.advance(sys, t, x, t_next)?;
        if after_step(sys, x)? {
            dp.reset();
        }
        return Ok(());
    }
    // whole steps of (nearly) dt that land exactly on the sample time
    let steps = ((t_next - *t) / settings.dt - 1e-9).ceil().max(1.0) as usize;
    let h = (t_next - *t) / steps as f64;
    for _ in 0..steps {
        match settings.integrator {
            Integrator::SymplecticEuler => integrators.euler.step(sys, *t, x, h)?,
            // the first stage at the sampled state is the sample's derivative
            _ => integrators
                .rk4
                .step_from(sys, *t, x, h, k1.take().as_deref())?,
        }
        *t += h;
        stats.accepted += 1;
        after_step(sys, x)?;
    }
    Ok(())
}

/// One recorded instant.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// use nullspace::sim::constrained::SimOutcome;
/// let mut ex2 = scenario::load("builtin:ex2", &[]).unwrap();
/// ex2.simulation.duration = 0.05; // 50 RK4 steps of 1 ms, sampled every 10 ms
/// let run = nullspace::io::run::simulate(&ex2, &mut |_t| {}).unwrap();
/// let s = &run.samples[0];
/// assert_eq!((s.t, s.q.len(), s.v.len()), (0.0, 2, 2));
/// assert_eq!(s.u, vec![0.05, -0.3]); // the scenario's constant input
/// assert_eq!((s.lambda.len(), s.h.len(), s.a_qdot.len()), (1, 1, 1));
/// // the constraint force is Aᵀλ with A = (−q2 sin q1, cos q1)
/// assert!((s.constraint_force[1] - s.q[0].cos() * s.lambda[0]).abs() < 1e-12);
/// assert!(s.energy > 0.0); // kinetic only: gravity is normal to the plane
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SimSample {
    /// Time, s.
    pub t: f64,
    /// Configuration.
    pub q: Vec<f64>,
    /// Velocity.
    pub v: Vec<f64>,
    /// Input u.
    pub u: Vec<f64>,
    /// Multipliers λ (one per constraint row).
    pub lambda: Vec<f64>,
    /// The constraint force Aᵀλ (nv).
    pub constraint_force: Vec<f64>,
    /// h(q).
    pub h: Vec<f64>,
    /// A q̇.
    pub a_qdot: Vec<f64>,
    /// Kinetic + potential energy, J.
    pub energy: f64,
    /// Task-space control under limits ([`crate::sim::task_limits`]): the scale factors of
    /// this instant, s_1…s_K per level with SNS, or the uniform scale α; empty otherwise.
    pub scales: Vec<f64>,
}

/// How a run ended.
///
/// # Examples
///
/// ```
/// use nullspace::sim::constrained::SimOutcome;
/// let mut ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// ex2.simulation.duration = 0.01;
/// (ex2.simulation.project, ex2.simulation.max_constraint_error) = (false, 0.0); // any drift stops it
/// let run = nullspace::io::run::simulate(&ex2, &mut |_| {}).unwrap();
/// match &run.summary.outcome {
///     SimOutcome::Diverged { t, reason } => assert!(*t < 0.02 && reason.contains("drifted"), "{t} {reason}"),
///     other => panic!("a drift of rounding size should exceed the limit 0: {other:?}"),
/// }
/// assert_eq!(run.samples.last().unwrap().t, match run.summary.outcome { SimOutcome::Diverged { t, .. } => t, _ => 0.0 });
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum SimOutcome {
    /// The whole duration was simulated.
    Completed,
    /// The run stopped at `t`.
    Diverged {
        /// When, s.
        t: f64,
        /// Why.
        reason: String,
    },
    /// The adaptive integrator (rk45) took its whole budget of steps
    /// ([`SimulationSettings::step_limit`](crate::sim::SimulationSettings::step_limit),
    /// accepted + rejected) and stopped at `t`; the trajectory up to there is kept.
    StepLimit {
        /// When, s.
        t: f64,
        /// The steps taken (the limit).
        steps: usize,
    },
}

/// Numbers a user checks first.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// use nullspace::sim::constrained::SimOutcome;
/// let mut ex2 = scenario::load("builtin:ex2", &[]).unwrap();
/// ex2.simulation.duration = 0.05; // 50 RK4 steps of 1 ms, sampled every 10 ms
/// let run = nullspace::io::run::simulate(&ex2, &mut |_t| {}).unwrap();
/// let s = &run.summary;
/// assert_eq!((s.steps, s.rejected), (50, 0));
/// // u does work, so the energy changes: E_end − E_start = ∫ q̇ᵀu dt
/// assert!(s.energy_start > 0.0 && s.energy_end != s.energy_start && s.energy_drift > 0.0);
/// assert!(s.wall_time >= 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SimSummary {
    /// max |h| over the samples.
    pub max_h: f64,
    /// max |A q̇| over the samples.
    pub max_a_qdot: f64,
    /// Energy at the start and the end, J.
    pub energy_start: f64,
    /// Energy at the end, J.
    pub energy_end: f64,
    /// max |E − E0| / max(|E0|, 1e-12) over the samples (a drift when no input does work).
    pub energy_drift: f64,
    /// Integrator steps taken (accepted).
    pub steps: usize,
    /// Rejected steps (adaptive integrator).
    pub rejected: usize,
    /// Wall time of the run, s.
    pub wall_time: f64,
    /// How the run ended.
    pub outcome: SimOutcome,
}

/// The steps a calibration run of [`estimate_run`] takes.
///
/// ```
/// assert_eq!(nullspace::sim::constrained::CALIBRATION_STEPS, 200);
/// ```
pub const CALIBRATION_STEPS: usize = 200;

/// What a run will cost, from [`estimate_run`].
///
/// # Examples
///
/// ```
/// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let e = nullspace::io::run::estimate_run(&ex2).unwrap();
/// assert_eq!(e.steps, Some(2000.0));
/// assert!(e.seconds_per_step > 0.0 && e.seconds().unwrap() > 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEstimate {
    /// The steps of the run (`duration / dt`); `None` for rk45, which adapts its step.
    pub steps: Option<f64>,
    /// Wall time per step (rk45: per attempted step), s, measured on this machine.
    pub seconds_per_step: f64,
}

impl RunEstimate {
    /// The estimated wall time of the whole run, s (`None` for rk45).
    ///
    /// ```
    /// use nullspace::sim::constrained::RunEstimate;
    /// let e = RunEstimate { steps: Some(1e8), seconds_per_step: 2.7e-5 };
    /// assert!((e.seconds().unwrap() - 2700.0).abs() < 1e-6);
    /// ```
    pub fn seconds(&self) -> Option<f64> {
        self.steps.map(|n| n * self.seconds_per_step)
    }
}

/// Measures the cost of a step of a simulation by running its first
/// [`CALIBRATION_STEPS`] steps (at most; the run itself is not changed), so that a caller can
/// refuse a run that would take hours before starting it: `steps × seconds_per_step`.
///
/// # Errors
///
/// As [`simulate`] (an inconsistent initial state, a constraint set that cannot be built).
///
/// # Examples
///
/// ```
/// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let mut sim = nullspace::io::run::simulation(&ex2).unwrap();
/// (sim.settings.duration, sim.settings.dt) = (100.0, 1e-6);
/// sim.settings.max_steps = Some(1e8);
/// let e = nullspace::sim::constrained::estimate_run(&sim).unwrap();
/// assert_eq!(e.steps, Some(1e8));
/// assert!(e.seconds().unwrap() > 60.0); // minutes at least, measured in 200 steps
/// ```
pub fn estimate_run(sim: &Simulation) -> Result<RunEstimate> {
    let mut trial = sim.clone();
    let s = &mut trial.settings;
    let steps = s.fixed_steps();
    s.max_steps = Some(CALIBRATION_STEPS as f64);
    if steps.is_some() {
        s.duration = s.duration.min(CALIBRATION_STEPS as f64 * s.dt);
    }
    s.sample_dt = s.duration;
    let r = simulate(&trial, &mut |_| {})?;
    let taken = (r.summary.steps + r.summary.rejected).max(1);
    Ok(RunEstimate {
        steps,
        seconds_per_step: r.summary.wall_time / taken as f64,
    })
}

/// A trajectory and its summary, from [`simulate`].
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// use nullspace::sim::constrained::SimOutcome;
/// let mut ex2 = scenario::load("builtin:ex2", &[]).unwrap();
/// ex2.simulation.duration = 0.05; // 50 RK4 steps of 1 ms, sampled every 10 ms
/// let run = nullspace::io::run::simulate(&ex2, &mut |_t| {}).unwrap();
/// assert_eq!(run.row_labels, vec!["line".to_string()]);
/// assert_eq!(run.initial_q, run.samples[0].q);
/// assert_eq!(run.initial_v, run.samples[0].v);
/// assert!(run.summary.max_h < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// Samples every `sample_dt` (and the last instant).
    pub samples: Vec<SimSample>,
    /// The summary.
    pub summary: SimSummary,
    /// One label per constraint row.
    pub row_labels: Vec<String>,
    /// The initial state after the consistent initialisation.
    pub initial_q: Vec<f64>,
    /// The initial velocity after the consistent initialisation.
    pub initial_v: Vec<f64>,
    /// The joints that left their position or velocity limits at some sample
    /// ([`crate::sim::limits`]; reported, not enforced).
    pub limits: Vec<crate::sim::limits::LimitViolation>,
    /// Task-space control under the model's limits: where and how much they acted (None
    /// without task-space control, or with `[simulation] limits = false` / `--no-limits`).
    pub task_limits: Option<crate::sim::task_limits::TaskLimitReport>,
}

/// Task-space control: the stack at the acceleration level, then inverse dynamics.
struct TaskControl {
    control: TaskSpaceControl,
    state: crate::tasks::StackState,
    solver: crate::redundancy::PrioritySolver,
    rhs: Vec<Vec<f64>>,
    qdd: Vec<f64>,
    limiter: Option<crate::sim::task_limits::TaskLimiter>,
}

impl TaskControl {
    /// u = B q̈ + n with q̈ from the stack: per task ẍ = K² e + 2K (ẋ_d − J q̇).
    fn input(
        &mut self,
        model: &Model,
        data: &mut Data,
        t: f64,
        q: &[f64],
        v: &[f64],
        u: &mut [f64],
    ) -> Result<()> {
        self.control
            .stack
            .evaluate(model, data, &mut self.state, q, Some(v))?;
        for (i, c) in self.control.commands.iter().enumerate() {
            let j = &self.state.jacobians[i];
            for r in 0..self.rhs[i].len() {
                let jv: f64 = (0..v.len()).map(|k| j[(r, k)] * v[k]).sum();
                let xd = c.velocity[r].at(t)?;
                self.rhs[i][r] =
                    c.gain * c.gain * self.state.errors[i][r] + 2.0 * c.gain * (xd - jv);
            }
        }
        match &mut self.limiter {
            Some(l) if l.solves() => {
                l.solve_sns(
                    (t, q, v),
                    &self.control.stack,
                    &self.state,
                    &self.rhs,
                    &mut self.qdd,
                )?;
            }
            limiter => {
                self.solver
                    .load_stack_acceleration(&self.control.stack, &self.state, &self.rhs)?;
                self.solver.solve(&mut self.qdd)?;
                if let Some(l) = limiter {
                    l.scale_into_box(t, q, v, &mut self.qdd)?;
                }
            }
        }
        u.copy_from_slice(dynamics::rnea(model, data, q, v, &self.qdd)?);
        Ok(())
    }
}

/// The ODE of the constrained dynamics, with its workspace: `x = [q; q̇]`,
/// `ẋ = [q̇; q̈]` with q̈ from [`ConstrainedSolver`] (the equations of the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::constraints::ConstraintSet;
/// use nullspace::io::scenario;
/// use nullspace::sim::constrained::ConstrainedSystem;
/// let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
/// let set = ConstraintSet::with_parameters(&ex2.model, ex2.constraints.clone(), &ex2.parameters).unwrap();
/// let mut system = ConstrainedSystem::new(&ex2.model, set, &ex2.input, &ex2.simulation);
/// let (q, v) = (ex2.initial_q.clone(), ex2.initial_v.clone());
/// let qdd = system.accelerations(0.0, &q, &v).unwrap().to_vec();
/// assert_eq!(system.input_value(), &[0.05, -0.3]);
/// assert_eq!(system.lambda().len(), 1);
/// assert_eq!(system.solver().report().rank, 1);
/// // the motion keeps the constraint: A q̈ + Ȧq̇ = 0
/// let (a, adv) = (system.constraints.jacobian(), system.constraints.adot_qdot()[0]);
/// assert!((a[(0, 0)] * qdd[0] + a[(0, 1)] * qdd[1] + adv).abs() < 1e-12);
/// ```
pub struct ConstrainedSystem {
    model: Model,
    /// The constraints (evaluated at the last derivative call).
    pub constraints: ConstraintSet,
    data: Data,
    solver: ConstrainedSolver,
    input: Input,
    settings: SimulationSettings,
    u: Vec<f64>,
    u_net: Vec<f64>,
    gamma: Vec<f64>,
    corr: Vec<f64>,
    av: Vec<f64>,
    tasks: Option<TaskControl>,
    /// Friction applies and some joint has viscous damping.
    friction: bool,
}

impl ConstrainedSystem {
    /// The system of a model, its constraints, input law and simulation settings (copied:
    /// the system owns its values and has no lifetime, so that a binding can hold it).
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::io::scenario;
    /// use nullspace::sim::constrained::ConstrainedSystem;
    /// let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
    /// let set = ConstraintSet::with_parameters(&ex2.model, ex2.constraints.clone(), &ex2.parameters).unwrap();
    /// let mut system = ConstrainedSystem::new(&ex2.model, set, &ex2.input, &ex2.simulation);
    /// use nullspace::sim::OdeSystem;
    /// assert_eq!(system.dim(), 4); // [q; q̇]
    /// ```
    pub fn new(
        model: &Model,
        constraints: ConstraintSet,
        input: &Input,
        settings: &SimulationSettings,
    ) -> Self {
        let (n, m) = (model.nv(), constraints.dim());
        ConstrainedSystem {
            model: model.clone(),
            constraints,
            data: Data::new(model),
            solver: ConstrainedSolver::for_model(model, m),
            input: input.clone(),
            settings: settings.clone(),
            u: vec![0.0; n],
            u_net: vec![0.0; n],
            gamma: vec![0.0; m],
            corr: vec![0.0; n],
            av: vec![0.0; m],
            tasks: None,
            friction: settings.friction && model.joints().iter().any(|j| j.damping > 0.0),
        }
    }

    /// Drives the input by a task stack ([`Input::TaskSpace`]): `u = B q̈ + n`
    /// with q̈ from the stack at the acceleration level, inside the acceleration box of the
    /// model's limits unless `[simulation] limits = false` ([`crate::sim::task_limits`]).
    ///
    /// # Errors
    ///
    /// A stack the solvers cannot hold.
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::sim::{OdeSystem, constrained::ConstrainedSystem};
    /// let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"r\"\nmodel = \"builtin:planar3r\"\n\
    ///     [[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee_link\"\ncomponents = \"xy\"\ntarget = [1.5, 1.0]\ngain = 4.0\n\
    ///     [input]\ntype = \"task\"\n[simulation]\ndt = 0.002\n";
    /// let sc = nullspace::io::scenario::build(nullspace::io::scenario::parse(text, "r").unwrap(), "r", None, &[]).unwrap();
    /// let set = ConstraintSet::with_parameters(&sc.model, vec![], &sc.parameters).unwrap();
    /// let control = nullspace::io::run::task_control(&sc).unwrap();
    /// let mut system = ConstrainedSystem::new(&sc.model, set, &sc.input, &sc.simulation).with_task_control(&control).unwrap();
    /// let mut dx = vec![0.0; 6];
    /// system.derivative(0.0, &[0.1, 0.5, 0.5, 0.0, 0.0, 0.0], &mut dx).unwrap();
    /// assert!(dx[3..].iter().any(|a| *a != 0.0)); // the task accelerates the joints
    /// ```
    pub fn with_task_control(mut self, control: &TaskSpaceControl) -> Result<Self> {
        let stack = &control.stack;
        let settings = control.solver.clone();
        self.tasks = Some(TaskControl {
            control: control.clone(),
            state: stack.state(&self.model),
            solver: crate::redundancy::PrioritySolver::new(
                self.model.nv(),
                &stack.level_dims(),
                settings,
            )?,
            rhs: stack.tasks().iter().map(|t| vec![0.0; t.dim()]).collect(),
            qdd: vec![0.0; self.model.nv()],
            limiter: if self.settings.limits {
                Some(crate::sim::task_limits::TaskLimiter::new(
                    &self.model,
                    stack,
                    self.settings.dt,
                    control.sns,
                )?)
            } else {
                None
            },
        });
        Ok(self)
    }

    /// q̈ and λ at (t, q, v); the input of that call is in [`ConstrainedSystem::input_value`].
    ///
    /// # Errors
    ///
    /// Errors of the constraint evaluation (sizes, non-finite values), of the dynamics (B not
    /// positive definite) and of the task-space input.
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::io::scenario;
    /// use nullspace::sim::constrained::ConstrainedSystem;
    /// let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
    /// let set = ConstraintSet::with_parameters(&ex2.model, ex2.constraints.clone(), &ex2.parameters).unwrap();
    /// let mut system = ConstrainedSystem::new(&ex2.model, set, &ex2.input, &ex2.simulation);
    /// let qdd = system.accelerations(0.0, &ex2.initial_q, &ex2.initial_v).unwrap();
    /// assert!(qdd.iter().all(|x| x.is_finite()));
    /// ```
    pub fn accelerations(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<&[f64]> {
        let model = &self.model;
        self.constraints.evaluate(model, &mut self.data, q, v)?;
        match &self.input {
            // q_d ⊖ q by Model::difference on a model with a multi-DoF joint
            Input::Pd {
                kp,
                kd,
                q: qd,
                v: vd,
                ..
            } if !model.is_euclidean() => super::contacts::pd_on_manifold(
                model,
                (kp, kd),
                (qd, vd),
                (q, v),
                &mut self.corr,
                &mut self.u,
            )?,
            input => input.evaluate(t, q, v, &mut self.u)?,
        }
        if let Some(tc) = &mut self.tasks {
            tc.input(model, &mut self.data, t, q, v, &mut self.u)?;
            self.constraints.evaluate(model, &mut self.data, q, v)?;
        }
        if self.input.gravity_compensation() {
            let g = dynamics::gravity_torque(model, &mut self.data, q)?;
            self.corr.copy_from_slice(g);
            // nothing actuates a floating base: its rows keep the PD part only
            super::contacts::zero_unactuated(model, &mut self.corr);
            for (u, g) in self.u.iter_mut().zip(&self.corr) {
                *u += g;
            }
        }
        self.u_net.copy_from_slice(&self.u);
        if self.friction {
            let f = dynamics::friction_torque(model, &mut self.data, v)?;
            for (u, f) in self.u_net.iter_mut().zip(f) {
                *u -= f;
            }
        }
        let a = self.constraints.jacobian();
        let (h, adq) = (self.constraints.h(), self.constraints.adot_qdot());
        for i in 0..self.gamma.len() {
            self.gamma[i] = adq[i];
            if let Some((alpha, beta)) = self.settings.baumgarte {
                let av: f64 = (0..v.len()).map(|k| a[(i, k)] * v[k]).sum();
                self.gamma[i] += 2.0 * alpha * av + beta * beta * h[i];
            }
        }
        // skips the kinematics pass when the constraint set (or gravity compensation) already
        // placed `data` at this q: checked by the stamp, not assumed
        let (b, nle) = dynamics::mass_matrix_and_nonlinear_effects_at(model, &mut self.data, q, v)?;
        if self.settings.projection_method {
            self.solver
                .solve_projection(b, nle, a, &self.gamma, &self.u_net)?;
        } else {
            self.solver.solve_kkt(b, nle, a, &self.gamma, &self.u_net)?;
        }
        Ok(self.solver.qdd())
    }

    /// u of the last [`ConstrainedSystem::accelerations`] (example on the type).
    pub fn input_value(&self) -> &[f64] {
        &self.u
    }

    /// λ of the last [`ConstrainedSystem::accelerations`] (example on the type).
    pub fn lambda(&self) -> &[f64] {
        self.solver.lambda()
    }

    /// The solver (its report: rank, σ_min of A B⁻¹ Aᵀ; example on the type).
    pub fn solver(&self) -> &ConstrainedSolver {
        &self.solver
    }

    /// Projects (q, v) onto h = 0 and A v = 0 in the kinetic-energy metric; returns |h| after.
    /// `q ← q − A_B^# h` (Gauss–Newton, at most `iterations` times), then `v ← v − A_B^# A v`.
    ///
    /// # Errors
    ///
    /// Errors of the constraint evaluation and of the dynamics.
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::io::scenario;
    /// use nullspace::sim::constrained::ConstrainedSystem;
    /// let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
    /// let set = ConstraintSet::with_parameters(&ex2.model, ex2.constraints.clone(), &ex2.parameters).unwrap();
    /// let mut system = ConstrainedSystem::new(&ex2.model, set, &ex2.input, &ex2.simulation);
    /// let (mut q, mut v) = (vec![0.3, 1.0], vec![0.2, 0.0]); // off the line x = 0.8
    /// let h = system.project(&mut q, &mut v, 20).unwrap();
    /// assert!(h < 1e-12 && (q[1] * q[0].cos() - 0.8).abs() < 1e-12);
    /// ```
    pub fn project(&mut self, q: &mut [f64], v: &mut [f64], iterations: usize) -> Result<f64> {
        let model = &self.model;
        if self.constraints.dim() == 0 {
            return Ok(0.0);
        }
        let mut residual = f64::INFINITY;
        for _ in 0..iterations {
            self.constraints.evaluate(model, &mut self.data, q, v)?;
            residual = self
                .constraints
                .h()
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()));
            if residual <= 1e-12 {
                break;
            }
            let b = dynamics::crba(model, &mut self.data, q)?;
            self.solver.weighted_correction(
                b,
                self.constraints.jacobian(),
                self.constraints.h(),
                &mut self.corr,
            )?;
            // q ← q ⊕ (−A_B^# h): on the manifold with a multi-DoF joint, q − δ otherwise
            model.integrate_in_place(q, &self.corr, -1.0);
        }
        self.constraints.evaluate(model, &mut self.data, q, v)?;
        residual = residual.min(
            self.constraints
                .h()
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs())),
        );
        let a = self.constraints.jacobian();
        for i in 0..self.av.len() {
            self.av[i] = (0..v.len()).map(|k| a[(i, k)] * v[k]).sum();
        }
        let b = dynamics::crba(model, &mut self.data, q)?;
        self.solver.weighted_correction(
            b,
            self.constraints.jacobian(),
            &self.av,
            &mut self.corr,
        )?;
        for (vi, c) in v.iter_mut().zip(&self.corr) {
            *vi -= c;
        }
        Ok(residual)
    }

    fn record(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<SimSample> {
        self.accelerations(t, q, v)?;
        let model = &self.model;
        let a = self.constraints.jacobian();
        let a_qdot = (0..self.constraints.dim())
            .map(|i| (0..v.len()).map(|k| a[(i, k)] * v[k]).sum())
            .collect();
        // after accelerations(): B(q) is in `data`
        let b = self.data.mass_matrix();
        let kinetic = 0.5
            * (0..v.len())
                .map(|i| v[i] * (0..v.len()).map(|j| b[(i, j)] * v[j]).sum::<f64>())
                .sum::<f64>();
        let energy = kinetic + dynamics::potential_energy_at(model, &mut self.data, q)?;
        Ok(SimSample {
            t,
            q: q.to_vec(),
            v: v.to_vec(),
            u: self.u.clone(),
            lambda: self.solver.lambda().to_vec(),
            constraint_force: self.solver.constraint_force().to_vec(),
            h: self.constraints.h().to_vec(),
            a_qdot,
            energy,
            scales: self
                .tasks
                .as_ref()
                .and_then(|t| t.limiter.as_ref())
                .map(|l| l.scales.clone())
                .unwrap_or_default(),
        })
    }
}

impl OdeSystem for ConstrainedSystem {
    fn dim(&self) -> usize {
        2 * self.model.nv()
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
        let n = self.model.nv();
        let (q, v) = x.split_at(n);
        let qdd = self.accelerations(t, q, v)?;
        dx[n..].copy_from_slice(qdd);
        dx[..n].copy_from_slice(v);
        Ok(())
    }
}

/// Projects a given initial state onto the constraints (h = 0, A q̇ = 0). An initial state
/// that cannot be brought within 1e-9 of the manifold is infeasible: an error with |h|.
///
/// # Errors
///
/// [`Error::InvalidArgument`] for an infeasible initial state; errors of the constraint
/// evaluation and of the dynamics.
///
/// # Examples
///
/// ```
/// use nullspace::constraints::ConstraintSet;
/// use nullspace::io::scenario;
/// use nullspace::sim::constrained::ConstrainedSystem;
/// let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
/// let set = ConstraintSet::with_parameters(&ex2.model, ex2.constraints.clone(), &ex2.parameters).unwrap();
/// let mut system = ConstrainedSystem::new(&ex2.model, set, &ex2.input, &ex2.simulation);
/// use nullspace::sim::constrained::consistent_initial_state;
/// let (mut q, mut v) = (vec![0.3, 0.9], vec![0.2, 0.0]);
/// consistent_initial_state(&mut system, &mut q, &mut v).unwrap();
/// assert!((q[1] * q[0].cos() - 0.8).abs() < 1e-9);
/// // ḣ = A q̇ = 0 after the projection
/// assert!((-q[1] * q[0].sin() * v[0] + q[0].cos() * v[1]).abs() < 1e-9);
/// ```
pub fn consistent_initial_state(
    system: &mut ConstrainedSystem,
    q: &mut [f64],
    v: &mut [f64],
) -> Result<()> {
    let residual = system.project(q, v, 50)?;
    if !(residual <= 1e-9) {
        let labels = system.constraints.row_labels().to_vec();
        let worst = system
            .constraints
            .h()
            .iter()
            .enumerate()
            .fold(
                (0, 0.0f64),
                |a, (i, x)| if x.abs() > a.1 { (i, x.abs()) } else { a },
            );
        return Err(Error::InvalidArgument {
            what: "initial state".into(),
            message: format!(
                "infeasible: projecting q0 onto the constraints leaves |h| = {residual:.3e} (worst row '{}'); the constraints cannot all be satisfied near q0",
                labels.get(worst.0).cloned().unwrap_or_default()
            ),
        });
    }
    Ok(())
}

/// The run's integrators: RK4 and semi-implicit Euler on 2n states, and Dormand–Prince
/// when the settings choose it.
fn integrators_for(settings: &SimulationSettings, n: usize) -> Result<Integrators> {
    let dp = match settings.integrator {
        Integrator::Rk45 { rtol, atol } => Some(
            DormandPrince::new(
                2 * n,
                Tolerances {
                    rtol,
                    atol,
                    ..Default::default()
                },
                settings.dt,
            )?
            .with_step_limit(settings.step_limit() as usize),
        ),
        _ => None,
    };
    Ok(Integrators {
        rk4: Rk4::new(2 * n),
        euler: SemiImplicitEuler::new(2 * n),
        dp,
    })
}

/// One sample interval of the run, to `t_next`: on a model with a multi-DoF joint in the
/// local chart around `base` (recentred, and projected, after each step), else on
/// x = [q; v] (projected when the settings ask).
#[allow(clippy::too_many_arguments)]
fn advance_run(
    system: &mut ConstrainedSystem,
    manifold: bool,
    base: &mut [f64],
    q_scratch: &mut [f64],
    integrators: &mut Integrators,
    settings: &SimulationSettings,
    t: &mut f64,
    x: &mut [f64],
    t_next: f64,
    k1: &mut Option<Vec<f64>>,
    stats: &mut StepStats,
) -> Result<()> {
    let n = x.len() / 2;
    if manifold {
        let mut chart = LocalChart {
            system,
            base,
            q: q_scratch,
        };
        advance_sample(
            &mut chart,
            integrators,
            settings,
            t,
            x,
            t_next,
            k1,
            stats,
            &mut |c: &mut LocalChart, x: &mut [f64]| {
                c.recenter(x);
                if settings.project && c.system.constraints.dim() > 0 {
                    // q = base (δ = 0): project it (q ⊕ −A_B^# h) and v
                    let vs = &mut x[n..];
                    c.system.project(c.base, vs, 3)?;
                }
                Ok(true)
            },
        )
    } else {
        advance_sample(
            system,
            integrators,
            settings,
            t,
            x,
            t_next,
            k1,
            stats,
            &mut |s: &mut ConstrainedSystem, x: &mut [f64]| {
                if settings.project {
                    let (qs, vs) = x.split_at_mut(n);
                    s.project(qs, vs, 3)?;
                }
                Ok(settings.project)
            },
        )
    }
}

/// The outcome of a run whose step failed with `e` at `t`: the step limit when
/// Dormand–Prince reached it, else divergence.
fn failed_outcome(dp: Option<&DormandPrince>, t: f64, e: &Error) -> SimOutcome {
    match dp {
        Some(dp) if dp.step_limit_reached() => SimOutcome::StepLimit {
            t,
            steps: dp.stats.accepted + dp.stats.rejected,
        },
        _ => SimOutcome::Diverged {
            t,
            reason: e.to_string(),
        },
    }
}

/// The run's summary from its samples and step counts.
fn summarize(
    samples: &[SimSample],
    stats: StepStats,
    started: std::time::Instant,
    outcome: SimOutcome,
) -> SimSummary {
    let e0 = samples[0].energy;
    let max_abs = |f: &dyn Fn(&SimSample) -> f64| samples.iter().map(f).fold(0.0f64, f64::max);
    SimSummary {
        max_h: max_abs(&|s| s.h.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
        max_a_qdot: max_abs(&|s| s.a_qdot.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
        energy_start: e0,
        energy_end: samples.last().map(|s| s.energy).unwrap_or(e0),
        energy_drift: max_abs(&|s| (s.energy - e0).abs() / e0.abs().max(1e-12)),
        steps: stats.accepted,
        rejected: stats.rejected,
        wall_time: started.elapsed().as_secs_f64(),
        outcome,
    }
}

/// The divergence of a run whose sample at `t` is not finite or whose |h| exceeds the
/// settings' limit; `None` when it is within.
fn drift_outcome(sample: &SimSample, settings: &SimulationSettings, t: f64) -> Option<SimOutcome> {
    let hmax = sample.h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let finite = sample.q.iter().chain(&sample.v).all(|x| x.is_finite());
    if !finite || !(hmax <= settings.max_constraint_error) {
        return Some(SimOutcome::Diverged {
            t,
            reason: format!(
                "|h| = {hmax:.3e} exceeds the limit {} (the constraint drifted away)",
                settings.max_constraint_error
            ),
        });
    }
    None
}

/// The run's result: its samples and summary with the limits they reach and the task
/// limiter's report.
fn finish(
    model: &Model,
    system: &ConstrainedSystem,
    samples: Vec<SimSample>,
    summary: SimSummary,
    (q0, v0): (Vec<f64>, Vec<f64>),
) -> Result<SimResult> {
    let limits = crate::sim::limits::check_trajectory(
        model,
        samples
            .iter()
            .filter(|s| s.q.iter().chain(&s.v).all(|x| x.is_finite()))
            .map(|s| (s.t, s.q.as_slice(), s.v.as_slice())),
    )?;
    let task_limits = system
        .tasks
        .as_ref()
        .and_then(|t| t.limiter.as_ref())
        .map(|l| l.report.clone());
    Ok(SimResult {
        task_limits,
        limits,
        samples,
        summary,
        row_labels: system.constraints.row_labels().to_vec(),
        initial_q: q0,
        initial_v: v0,
    })
}

/// Runs a simulation (model, constraints, input law, settings, initial state: [`Simulation`];
/// a scenario composes one with `nullspace::io::run::simulation`). `progress` is called
/// with the simulated time from time to time.
///
/// # Errors
///
/// An infeasible initial state, invalid settings (tolerances of the adaptive integrator),
/// or the errors of the right-hand side. Divergence is not an error: it is
/// [`SimOutcome::Diverged`], with the trajectory up to then.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// use nullspace::sim::constrained::SimOutcome;
/// let mut ex2 = scenario::load("builtin:ex2", &[]).unwrap();
/// ex2.simulation.duration = 0.05; // 50 RK4 steps of 1 ms, sampled every 10 ms
/// let run = nullspace::io::run::simulate(&ex2, &mut |_t| {}).unwrap();
/// assert_eq!(run.summary.outcome, SimOutcome::Completed);
/// assert!((run.samples.last().unwrap().t - 0.05).abs() < 1e-12);
/// ```
pub fn simulate(sim: &Simulation, progress: &mut dyn FnMut(f64)) -> Result<SimResult> {
    let model = &sim.model;
    let manifold = !model.is_euclidean();
    let set = sim.constraints.clone();
    let settings = &sim.settings;
    let mut system = ConstrainedSystem::new(model, set, &sim.input, settings);
    if sim.input == Input::TaskSpace {
        system = system.with_task_control(sim.task_control()?)?;
    }
    let n = model.nv();
    let (mut q, mut v) = (sim.initial_q.clone(), sim.initial_v.clone());
    consistent_initial_state(&mut system, &mut q, &mut v)?;
    let (q0, v0) = (q.clone(), v.clone());
    let started = std::time::Instant::now();
    // x = [q; v], or [δ; v] around `base` on a model with a multi-DoF joint (module docs)
    let mut base = q.clone();
    let mut q_scratch = q.clone();
    let mut x: Vec<f64> = if manifold {
        vec![0.0; n].iter().chain(&v).copied().collect()
    } else {
        q.iter().chain(&v).copied().collect()
    };
    let q_of = |x: &[f64], base: &[f64]| -> Vec<f64> {
        if manifold {
            base.to_vec()
        } else {
            x[..n].to_vec()
        }
    };
    let mut samples = vec![system.record(0.0, &q_of(&x, &base), &x[n..])?];
    // f(t, x) at the last recorded state: the first RK4 stage of the next step
    let derivative_at = |system: &ConstrainedSystem, x: &[f64]| -> Vec<f64> {
        x[n..]
            .iter()
            .chain(system.solver().qdd())
            .copied()
            .collect()
    };
    let mut k1: Option<Vec<f64>> = Some(derivative_at(&system, &x));
    let mut t = 0.0;
    let mut stats = StepStats::default();
    let mut outcome = SimOutcome::Completed;
    let mut integrators = integrators_for(settings, n)?;
    let sample_count = (settings.duration / settings.sample_dt).round().max(1.0) as usize;
    'run: for k in 1..=sample_count {
        let t_next = (k as f64 * settings.sample_dt).min(settings.duration);
        let step_result = advance_run(
            &mut system,
            manifold,
            &mut base,
            &mut q_scratch,
            &mut integrators,
            settings,
            &mut t,
            &mut x,
            t_next,
            &mut k1,
            &mut stats,
        );
        let dp = &integrators.dp;
        if let Err(e) = step_result {
            outcome = failed_outcome(dp.as_ref(), t, &e);
            let progressed = samples.last().is_some_and(|s| s.t < t);
            if matches!(outcome, SimOutcome::StepLimit { .. }) && progressed {
                // keep the last accepted state as the final sample
                if let Ok(sample) = system.record(t, &q_of(&x, &base), &x[n..]) {
                    samples.push(sample);
                }
            }
            break 'run;
        }
        let sample = match system.record(t, &q_of(&x, &base), &x[n..]) {
            Ok(s) => {
                k1 = Some(derivative_at(&system, &x));
                s
            }
            Err(e) => {
                outcome = SimOutcome::Diverged {
                    t,
                    reason: e.to_string(),
                };
                break 'run;
            }
        };
        let drifted = drift_outcome(&sample, settings, t);
        samples.push(sample);
        if let Some(diverged) = drifted {
            outcome = diverged;
            break;
        }
        progress(t);
    }
    if let Some(dp) = &integrators.dp {
        stats = dp.stats;
    }
    let summary = summarize(&samples, stats, started, outcome);
    finish(model, &system, samples, summary, (q0, v0))
}
