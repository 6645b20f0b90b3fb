//! The runs a scenario composes: it builds the typed inputs of the core algorithms (CLIK
//! [`crate::redundancy::clik::run_with`], IK targets
//! [`crate::redundancy::ik::reference_stack`], simulation
//! [`crate::sim::constrained::simulate`]) from its tables and calls them. The algorithms
//! never see the scenario; this is the only place where the two meet.

use super::scenario::Scenario;
use crate::Result;
use crate::constraints::ConstraintSet;
use crate::redundancy::PrioritySettings;
use crate::redundancy::clik::{ClikInputs, ClikRun, StackSolverChoice, run_with};
use crate::sim::constrained::{RunEstimate, SimResult};
use crate::sim::{Input, Simulation, TaskSpaceControl};
use crate::tasks::Stack;

/// The CLIK inputs of a scenario: its model, stack, commands and q0.
///
/// # Errors
///
/// A scenario without tasks.
///
/// ```
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let inputs = nullspace::io::run::clik_inputs(&ex1).unwrap();
/// assert_eq!((inputs.commands.len(), inputs.initial_q.len()), (2, 3));
/// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// assert!(nullspace::io::run::clik_inputs(&ex2).is_err()); // no tasks
/// ```
pub fn clik_inputs(scenario: &Scenario) -> Result<ClikInputs<'_>> {
    Ok(ClikInputs {
        model: &scenario.model,
        stack: scenario.stack()?,
        commands: &scenario.commands,
        initial_q: &scenario.initial_q,
    })
}

/// Runs the scenario's CLIK with the given priority-solver settings (exact or damped) and
/// the scenario's `[clik]` settings ([`Scenario::clik_settings`], limits included): per
/// step `b_k = ẋ_d(t) + K e`, q̇ from the priority solver (held inside the limits),
/// `q ← q + Δt q̇`. [`clik_scenario`] uses the scenario's own solver choice.
///
/// # Errors
///
/// [`crate::Error::InvalidArgument`] for a scenario without tasks or invalid settings;
/// errors of the scenario's expressions (a non-finite value) at some t.
///
/// # Examples
///
/// ```
/// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// ex1.duration = 0.002;
/// let run = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
/// // q advances by Δt q̇ between samples
/// let (a, b) = (&run.samples[0], &run.samples[1]);
/// assert!((0..3).all(|i| (b.q[i] - a.q[i] - 1e-3 * a.qdot[i]).abs() < 1e-15));
/// ```
pub fn clik(scenario: &Scenario, settings: &PrioritySettings) -> Result<ClikRun> {
    run_with(
        &clik_inputs(scenario)?,
        &scenario.clik_settings(),
        &StackSolverChoice::Priority(settings.clone()),
    )
}

/// Runs the scenario's CLIK with its own solver (`[solver] method`: exact, damped, sns,
/// osns or hqp, [`Scenario::solver_choice`]) and `[clik]` settings.
///
/// # Errors
///
/// As [`clik`].
///
/// # Examples
///
/// ```
/// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// ex1.duration = 0.01;
/// ex1.sns = Some(nullspace::redundancy::sns::SnsVariant::Optimal);
/// let run = nullspace::io::run::clik_scenario(&ex1).unwrap();
/// assert_eq!(run.solver, "osns");
/// assert!(run.samples.iter().all(|s| s.scales == vec![1.0, 1.0])); // no limits: nothing scaled
/// ```
pub fn clik_scenario(scenario: &Scenario) -> Result<ClikRun> {
    run_with(
        &clik_inputs(scenario)?,
        &scenario.clik_settings(),
        &scenario.solver_choice(),
    )
}

/// The IK targets of the scenario's stack at time `t` (s), and the stack with them set
/// ([`crate::redundancy::ik::reference_stack`] with the scenario's commands, q0 and `dt`):
/// what `nullspace ik SCENARIO` solves.
///
/// # Errors
///
/// A scenario without tasks; the errors of `reference_stack`.
///
/// ```
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let (stack, targets) = nullspace::io::run::ik_stack(&ex1, 2.0).unwrap();
/// let x0: f64 = ex1.initial_q.iter().map(|a| a.cos()).sum();
/// assert!((targets[0][0] - (x0 + 0.2)).abs() < 1e-12); // p moves at vx = 0.1 m/s
/// assert_eq!(stack.tasks()[1].target.as_deref(), Some(&targets[1][..]));
/// ```
pub fn ik_stack(scenario: &Scenario, t: f64) -> Result<(Stack, Vec<Vec<f64>>)> {
    crate::redundancy::ik::reference_stack(
        &scenario.model,
        scenario.stack()?,
        &scenario.commands,
        &scenario.initial_q,
        scenario.dt,
        t,
    )
}

/// The task-space control of a scenario: its stack and commands, `[solver]` settings and
/// SNS variant.
///
/// # Errors
///
/// A scenario without tasks.
///
/// ```
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let control = nullspace::io::run::task_control(&ex1).unwrap();
/// assert_eq!((control.commands.len(), control.solver.clone()), (2, ex1.settings.clone()));
/// ```
pub fn task_control(scenario: &Scenario) -> Result<TaskSpaceControl> {
    let mut control = TaskSpaceControl::new(scenario.stack()?.clone(), scenario.commands.clone())?;
    control.solver = scenario.settings.clone();
    control.sns = scenario.sns;
    Ok(control)
}

/// The simulation of a scenario: its model, constraints (with the scenario's parameters),
/// input, `[simulation]` settings, initial state, and task-space control for `type = "task"`.
///
/// # Errors
///
/// A constraint set that cannot be built; a task-space input without tasks.
///
/// ```
/// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let sim = nullspace::io::run::simulation(&ex2).unwrap();
/// assert_eq!((sim.constraints.dim(), sim.settings.duration), (1, 2.0));
/// assert_eq!(sim.input, nullspace::sim::Input::Constant(vec![0.05, -0.3]));
/// ```
pub fn simulation(scenario: &Scenario) -> Result<Simulation> {
    let constraints = ConstraintSet::with_parameters(
        &scenario.model,
        scenario.constraints.clone(),
        &scenario.parameters,
    )?;
    let sim = Simulation::new(
        scenario.model.clone(),
        constraints,
        scenario.input.clone(),
        scenario.simulation.clone(),
    )
    .with_initial_state(scenario.initial_q.clone(), scenario.initial_v.clone());
    Ok(if scenario.input == Input::TaskSpace {
        sim.with_task_control(task_control(scenario)?)
    } else {
        sim
    })
}

/// Simulates a scenario ([`simulation`], then [`crate::sim::constrained::simulate`]).
/// `progress` is called with the simulated time from time to time.
///
/// # Errors
///
/// As [`simulation`] and [`crate::sim::constrained::simulate`].
///
/// ```
/// use nullspace::sim::constrained::SimOutcome;
/// let mut ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// ex2.simulation.duration = 0.05; // 50 RK4 steps of 1 ms, sampled every 10 ms
/// let run = nullspace::io::run::simulate(&ex2, &mut |_t| {}).unwrap();
/// assert_eq!(run.summary.outcome, SimOutcome::Completed);
/// ```
pub fn simulate(scenario: &Scenario, progress: &mut dyn FnMut(f64)) -> Result<SimResult> {
    crate::sim::constrained::simulate(&simulation(scenario)?, progress)
}

/// The cost estimate of a scenario's simulation
/// ([`crate::sim::constrained::estimate_run`]).
///
/// # Errors
///
/// As [`simulate`].
///
/// ```
/// let mut ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// ex2.simulation.max_steps = Some(1e8);
/// let e = nullspace::io::run::estimate_run(&ex2).unwrap();
/// assert_eq!(e.steps, Some(2000.0));
/// ```
pub fn estimate_run(scenario: &Scenario) -> Result<RunEstimate> {
    crate::sim::constrained::estimate_run(&simulation(scenario)?)
}
