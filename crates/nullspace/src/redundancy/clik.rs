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

use super::{Method, PrioritySettings, PrioritySolver};
use crate::io::scenario::Scenario;
use crate::tasks::TaskKind;
use crate::{Data, Error, Result};

/// One recorded step.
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
    /// Per level: σ_min of the projected Jacobian used by the solver.
    pub sigma_min: Vec<f64>,
    /// Per level: damping λ.
    pub damping: Vec<f64>,
    /// Per level: rank used.
    pub rank: Vec<usize>,
}

impl ClikSample {
    /// |q̇|₂.
    pub fn qdot_norm(&self) -> f64 {
        self.qdot.iter().map(|x| x * x).sum::<f64>().sqrt()
    }
}

/// How a run ended.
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

/// A whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct ClikRun {
    /// Exact or damped.
    pub method: Method,
    /// The recorded steps (every step up to 5000, then evenly thinned).
    pub samples: Vec<ClikSample>,
    /// How it ended.
    pub outcome: ClikOutcome,
}

/// Runs the scenario's CLIK with the given solver settings.
pub fn run(scenario: &Scenario, settings: &PrioritySettings) -> Result<ClikRun> {
    let model = &scenario.model;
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
                state.set_target(i, &stack.tasks()[i].kind, &target_buf[i]);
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
        if step % stride == 0 || step == steps || diverged {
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
    })
}
