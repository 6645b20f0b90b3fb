//! Closed-loop inverse kinematics (CLIK) runs of a scenario: at each step the task-priority
//! solver gets `b_k = ẋ_d(t) + K e` per task and the configuration advances by
//! `q ← q + Δt q̇` (Siciliano et al., *Robotics*, 2009, §3.7).
//!
//! The error of a task with a target is `target(t) − f(q)` (the log map for orientations).
//! A vector task without a target (position, joint, CoM, linear) tracks the reference
//! `x_ref(t) = f(q0) + ∫ ẋ_d dt`; an orientation or pose without target has no error.
//!
//! A run stops as `Diverged` when a joint speed exceeds the scenario's `max_joint_speed`:
//! the exact solution near a singularity, for instance. Nothing is ever NaN.
//!
//! A run that reaches its duration has *converged* when every task's final error satisfies
//! `|e_i|₂ ≤ tol` (the scenario's `[clik] tolerance`, default 1e-3): [`ClikRun::residuals`],
//! [`ClikRun::converged`]. An unreachable target completes the duration without converging.
//! Every step is checked against the joints' position and velocity limits
//! ([`crate::sim::limits`]); the run reports what it left, it does not stop.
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
//! let run = clik::run(&ex1, &ex1.settings).unwrap();
//! assert_eq!(run.outcome, ClikOutcome::Completed);
//! assert_eq!(run.samples.len(), 101); // t = 0, 1 ms, …, 100 ms
//! let last = run.samples.last().unwrap();
//! assert!((last.t - 0.1).abs() < 1e-12);
//! // K = 0: the end-effector follows v_d up to the Euler drift of q ← q + Δt q̇
//! assert!(last.errors[0].iter().all(|e| e.abs() < 1e-3));
//! ```

use super::{Method, PrioritySettings, PrioritySolver};
use crate::io::scenario::Scenario;
use crate::tasks::TaskKind;
use crate::{Data, Error, Result};

/// One recorded step.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let mut ex1 = scenario::load("builtin:ex1", &[]).unwrap();
/// ex1.duration = 0.01;
/// let run = nullspace::redundancy::clik::run(&ex1, &ex1.settings).unwrap();
/// let first = &run.samples[0];
/// assert_eq!((first.t, first.q.clone()), (0.0, ex1.initial_q.clone()));
/// assert_eq!((first.sigma_min.len(), first.damping.len(), first.rank.clone()), (2, 2, vec![2, 1]));
/// assert!(first.qdot_norm() > 0.0 && first.errors.len() == 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ClikSample {
    /// Time, s.
    pub t: f64,
    /// Configuration.
    pub q: Vec<f64>,
    /// Joint velocity of the step.
    pub qdot: Vec<f64>,
    /// Per task: its error e.
    pub errors: Vec<Vec<f64>>,
    /// Per level: σ_min of the projected Jacobian
    /// ([`crate::singularity::level_sigma_min`], exact on every solver path).
    pub sigma_min: Vec<f64>,
    /// Per level: damping λ.
    pub damping: Vec<f64>,
    /// Per level: rank used.
    pub rank: Vec<usize>,
}

impl ClikSample {
    /// |q̇|₂ = √(Σ q̇_i²).
    ///
    /// ```
    /// let s = nullspace::redundancy::clik::ClikSample {
    ///     t: 0.0, q: vec![0.0; 2], qdot: vec![3.0, 4.0], errors: vec![], sigma_min: vec![], damping: vec![], rank: vec![],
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
/// let run = clik::run(&ex1, &ex1.settings).unwrap();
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

/// A whole run (example at [`run`]).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::{clik, Method, PrioritySettings};
/// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// ex1.duration = 0.005;
/// let damped = PrioritySettings { method: Method::Damped, ..ex1.settings.clone() };
/// let run = clik::run(&ex1, &damped).unwrap();
/// assert_eq!((run.method, run.samples.len()), (Method::Damped, 6));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ClikRun {
    /// Exact or damped.
    pub method: Method,
    /// The recorded steps (every step up to 5000, then evenly thinned).
    pub samples: Vec<ClikSample>,
    /// How it ended.
    pub outcome: ClikOutcome,
    /// The joints that left their position or velocity limits, at any step.
    pub limits: Vec<crate::sim::limits::LimitViolation>,
}

impl ClikRun {
    /// Per task: |e|₂ at the last recorded step.
    ///
    /// ```
    /// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// ex1.duration = 0.01;
    /// let run = nullspace::redundancy::clik::run(&ex1, &ex1.settings).unwrap();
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
    /// let run = nullspace::redundancy::clik::run(&ex1, &ex1.settings).unwrap();
    /// assert!(run.converged(ex1.tolerance));
    /// assert!(!run.converged(0.0) || run.residuals().iter().all(|e| *e == 0.0));
    /// ```
    pub fn converged(&self, tolerance: f64) -> bool {
        self.outcome == ClikOutcome::Completed && self.residuals().iter().all(|e| *e <= tolerance)
    }
}

/// Runs the scenario's CLIK with the given solver settings: per step,
/// `b_k = ẋ_d(t) + K e`, solve for q̇ with [`PrioritySolver`], `q ← q + Δt q̇`.
///
/// # Errors
///
/// [`Error::InvalidArgument`] for a scenario without tasks or invalid settings; errors of the
/// scenario's expressions (an unknown name, a non-finite value) at some t.
///
/// # Examples
///
/// ```
/// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// ex1.duration = 0.002;
/// let run = nullspace::redundancy::clik::run(&ex1, &ex1.settings).unwrap();
/// // q advances by Δt q̇ between samples
/// let (a, b) = (&run.samples[0], &run.samples[1]);
/// assert!((0..3).all(|i| (b.q[i] - a.q[i] - 1e-3 * a.qdot[i]).abs() < 1e-15));
/// ```
pub fn run(scenario: &Scenario, settings: &PrioritySettings) -> Result<ClikRun> {
    let model = &scenario.model;
    model.require_euclidean("closed-loop IK (q += dt q̇)")?;
    let stack = scenario.stack()?;
    let n = model.nv();
    let dims = stack.level_dims();
    let mut solver = PrioritySolver::new(n, &dims, settings.clone())?;
    let mut data = Data::new(model);
    let mut state = stack.state(model);
    let mut q = scenario.initial_q.clone();
    crate::error::check_vector("initial q", &q, model.nq())?;
    let steps = (scenario.duration / scenario.dt).round().max(1.0) as usize;
    let stride = steps.div_ceil(5000).max(1);
    let params = &scenario.parameters;
    // references of the tasks without target
    stack.evaluate(model, &mut data, &mut state, &q, None)?;
    let mut reference: Vec<Vec<f64>> = state.values.clone();
    let integrates: Vec<bool> = stack
        .tasks()
        .iter()
        .zip(&scenario.commands)
        .map(|(t, c)| {
            c.target.is_none()
                && !matches!(t.kind, TaskKind::Orientation { .. } | TaskKind::Pose { .. })
        })
        .collect();
    let mut rhs: Vec<Vec<f64>> = stack.tasks().iter().map(|t| vec![0.0; t.dim()]).collect();
    let mut xd: Vec<Vec<f64>> = stack.tasks().iter().map(|t| vec![0.0; t.dim()]).collect();
    let mut target_buf: Vec<Vec<f64>> = scenario
        .commands
        .iter()
        .map(|c| vec![0.0; c.target.as_ref().map_or(0, |t| t.len())])
        .collect();
    let mut qdot = vec![0.0; n];
    let mut samples = Vec::new();
    let mut outcome = ClikOutcome::Completed;
    let mut limits = crate::sim::limits::LimitMonitor::new(model);
    for step in 0..=steps {
        let t = step as f64 * scenario.dt;
        // desired velocities and targets at t
        for (i, c) in scenario.commands.iter().enumerate() {
            for (r, e) in c.velocity.iter().enumerate() {
                xd[i][r] = e.at(params, t)?;
            }
            if let Some(tg) = &c.target {
                for (r, e) in tg.iter().enumerate() {
                    target_buf[i][r] = e.at(params, t)?;
                }
                state.set_target(i, &stack.tasks()[i].kind, &target_buf[i])?;
            }
        }
        stack.evaluate(model, &mut data, &mut state, &q, None)?;
        for i in 0..stack.tasks().len() {
            if integrates[i] {
                for r in 0..reference[i].len() {
                    state.errors[i][r] = reference[i][r] - state.values[i][r];
                }
            }
        }
        for (i, c) in scenario.commands.iter().enumerate() {
            for r in 0..rhs[i].len() {
                rhs[i][r] = xd[i][r] + c.gain * state.errors[i][r];
            }
        }
        solver.load_stack(stack, &state, &rhs)?;
        solver.solve(&mut qdot)?;
        let speed = qdot.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diverged = !(speed <= scenario.max_joint_speed);
        limits.check(model, t, &q, Some(&qdot))?;
        if step % stride == 0 || step == steps || diverged {
            // the exact σ_min (not the fast path's bound), as the analysis reports it
            solver.refine_sigma_min();
            samples.push(ClikSample {
                t,
                q: q.clone(),
                qdot: qdot.clone(),
                errors: state.errors.clone(),
                sigma_min: solver.reports().iter().map(|r| r.sigma_min).collect(),
                damping: solver.reports().iter().map(|r| r.damping).collect(),
                rank: solver.reports().iter().map(|r| r.rank).collect(),
            });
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
        for (qi, v) in q.iter_mut().zip(&qdot) {
            *qi += scenario.dt * v;
        }
        for i in 0..stack.tasks().len() {
            if integrates[i] {
                for r in 0..reference[i].len() {
                    reference[i][r] += scenario.dt * xd[i][r];
                }
            }
        }
    }
    if samples.is_empty() {
        return Err(Error::InvalidArgument {
            what: "clik".into(),
            message: "no step was run".into(),
        });
    }
    Ok(ClikRun {
        method: settings.method,
        samples,
        outcome,
        limits: limits.violations(),
    })
}
