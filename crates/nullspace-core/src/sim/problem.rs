//! A simulation as typed, owned values: the model, the constraint set, the input law and the
//! settings ([`Simulation`]), with task-space control when the input is
//! [`Input::TaskSpace`] ([`TaskSpaceControl`]). [`crate::sim::constrained::simulate`] runs
//! it; a scenario file composes one in `nullspace-io` (`nullspace::io::run::simulation`), a
//! library (or Python) user writes it directly.

use super::input::{Input, SimulationSettings};
use crate::constraints::ConstraintSet;
use crate::redundancy::PrioritySettings;
use crate::redundancy::sns::SnsVariant;
use crate::reference::TaskCommand;
use crate::tasks::Stack;
use crate::{Error, Model, Result};

/// Task-space control of a simulation: the stack at the acceleration level, its commands,
/// and the priority solver's settings (SNS inside the limits when `sns` is set).
///
/// # Examples
///
/// ```
/// use nullspace::reference::{TaskCommand, TimeExpr};
/// use nullspace::sim::TaskSpaceControl;
/// use nullspace::tasks::{Stack, Task, TaskKind};
/// let model = nullspace::builtin::load("planar3r").unwrap();
/// let ee = model.frame_id("ee_link").unwrap();
/// let p = TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] };
/// let task = Task::new("p", p).with_target(vec![1.5, 1.0]);
/// let stack = Stack::new(&model, vec![task], vec![vec![0]]).unwrap();
/// let command = TaskCommand {
///     velocity: vec![TimeExpr::constant(0.0); 2],
///     target: Some(vec![TimeExpr::constant(1.5), TimeExpr::constant(1.0)]),
///     gain: 4.0,
/// };
/// let control = TaskSpaceControl::new(stack, vec![command]).unwrap();
/// assert_eq!(control.commands.len(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct TaskSpaceControl {
    /// The task stack.
    pub stack: Stack,
    /// One command per task (ẋ_d, target, gain K: `ẍ = K² e + 2K (ẋ_d − J q̇)`).
    pub commands: Vec<TaskCommand>,
    /// The priority solver's settings.
    pub solver: PrioritySettings,
    /// Inside the limits, SNS of this variant instead of scaling the priority solution.
    pub sns: Option<SnsVariant>,
}

impl TaskSpaceControl {
    /// A stack and one command per task, with the default solver settings.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when the commands do not match the tasks (count, rows),
    /// [`Error::OutOfRange`] for a negative gain.
    ///
    /// ```
    /// use nullspace::sim::TaskSpaceControl;
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let stack = ex1.stack().unwrap().clone();
    /// assert!(TaskSpaceControl::new(stack.clone(), ex1.commands.clone()).is_ok());
    /// assert!(TaskSpaceControl::new(stack, vec![]).is_err());
    /// ```
    pub fn new(stack: Stack, commands: Vec<TaskCommand>) -> Result<Self> {
        check_commands(&stack, &commands)?;
        Ok(TaskSpaceControl {
            stack,
            commands,
            solver: PrioritySettings::default(),
            sns: None,
        })
    }
}

/// One command per task, with one velocity (and target) row per task row.
fn check_commands(stack: &Stack, commands: &[TaskCommand]) -> Result<()> {
    let tasks = stack.tasks();
    if tasks.len() != commands.len() {
        return Err(Error::Dimension {
            what: "task commands (one per task)".into(),
            expected: tasks.len(),
            got: commands.len(),
        });
    }
    for (task, c) in tasks.iter().zip(commands) {
        let rows = c.target.as_ref().map_or(c.velocity.len(), Vec::len);
        for (part, got) in [("velocity", c.velocity.len()), ("target", rows)] {
            if got != task.dim() {
                return Err(Error::Dimension {
                    what: format!(
                        "command of task `{}`: {part} rows (needs {}, one per task row)",
                        task.name,
                        task.dim()
                    ),
                    expected: task.dim(),
                    got,
                });
            }
        }
        if !(c.gain >= 0.0) {
            return Err(Error::OutOfRange {
                what: format!("command of task `{}`", task.name),
                message: format!("gain {}: must be ≥ 0", c.gain),
            });
        }
    }
    Ok(())
}

/// A simulation: `B q̈ + c = u + Aᵀ λ` under the constraint set, from (q0, v0), with the
/// input law u(t, q, v) and the integrator settings (equations: [`crate::sim::constrained`]).
///
/// # Examples
///
/// ```
/// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
/// use nullspace::sim::{constrained::simulate, Input, Simulation, SimulationSettings};
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let line = ConstraintKind::Formula { expression: "q2*cos(q1) - k".into() };
/// let constraints = ConstraintSet::new(&model, vec![Constraint::new("line", line)]).unwrap();
/// let settings = SimulationSettings { duration: 0.05, ..Default::default() };
/// let sim = Simulation::new(model, constraints, Input::Constant(vec![0.05, -0.3]), settings)
///     .with_initial_state(vec![0.0, 0.8], vec![0.0, 0.0]);
/// let run = simulate(&sim, &mut |_| {}).unwrap();
/// assert!(run.summary.max_h < 1e-9 && run.samples.len() == 6);
/// ```
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The model.
    pub model: Model,
    /// The holonomic constraints (empty for a free system).
    pub constraints: ConstraintSet,
    /// The input law.
    pub input: Input,
    /// Task-space control, needed by [`Input::TaskSpace`].
    pub task_control: Option<TaskSpaceControl>,
    /// q at t = 0 (made consistent with the constraints before the run).
    pub initial_q: Vec<f64>,
    /// q̇ at t = 0.
    pub initial_v: Vec<f64>,
    /// The integrator and the run's settings.
    pub settings: SimulationSettings,
}

impl Simulation {
    /// A simulation from rest at the model's neutral configuration.
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::sim::{Input, Simulation, SimulationSettings};
    /// let model = nullspace::builtin::load("planar3r").unwrap();
    /// let free = ConstraintSet::new(&model, vec![]).unwrap();
    /// let sim = Simulation::new(model, free, Input::Constant(vec![0.0; 3]), SimulationSettings::default());
    /// assert_eq!((sim.initial_q.len(), sim.initial_v, sim.task_control.is_none()), (3, vec![0.0; 3], true));
    /// ```
    pub fn new(
        model: Model,
        constraints: ConstraintSet,
        input: Input,
        settings: SimulationSettings,
    ) -> Self {
        let initial_q = model.neutral();
        let initial_v = vec![0.0; model.nv()];
        Simulation {
            model,
            constraints,
            input,
            task_control: None,
            initial_q,
            initial_v,
            settings,
        }
    }

    /// The same with the initial state (q0, v0).
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::sim::{Input, Simulation, SimulationSettings};
    /// let model = nullspace::builtin::load("planar3r").unwrap();
    /// let free = ConstraintSet::new(&model, vec![]).unwrap();
    /// let sim = Simulation::new(model, free, Input::Constant(vec![0.0; 3]), SimulationSettings::default())
    ///     .with_initial_state(vec![0.1, 0.2, 0.3], vec![0.0; 3]);
    /// assert_eq!(sim.initial_q, vec![0.1, 0.2, 0.3]);
    /// ```
    pub fn with_initial_state(mut self, q: Vec<f64>, v: Vec<f64>) -> Self {
        self.initial_q = q;
        self.initial_v = v;
        self
    }

    /// The same driven by task-space control (the input becomes [`Input::TaskSpace`]).
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::sim::{Input, Simulation, SimulationSettings, TaskSpaceControl};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let control = TaskSpaceControl::new(ex1.stack().unwrap().clone(), ex1.commands.clone()).unwrap();
    /// let free = ConstraintSet::new(&ex1.model, vec![]).unwrap();
    /// let sim = Simulation::new(ex1.model.clone(), free, Input::Constant(vec![0.0; 3]), SimulationSettings::default())
    ///     .with_task_control(control);
    /// assert_eq!(sim.input, Input::TaskSpace);
    /// ```
    pub fn with_task_control(mut self, control: TaskSpaceControl) -> Self {
        self.input = Input::TaskSpace;
        self.task_control = Some(control);
        self
    }

    /// The task-space control, or an error saying the input needs one.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] without task-space control.
    ///
    /// ```
    /// use nullspace::constraints::ConstraintSet;
    /// use nullspace::sim::{Input, Simulation, SimulationSettings};
    /// let model = nullspace::builtin::load("planar3r").unwrap();
    /// let free = ConstraintSet::new(&model, vec![]).unwrap();
    /// let sim = Simulation::new(model, free, Input::TaskSpace, SimulationSettings::default());
    /// assert!(sim.task_control().unwrap_err().to_string().contains("task stack"));
    /// ```
    pub fn task_control(&self) -> Result<&TaskSpaceControl> {
        self.task_control
            .as_ref()
            .ok_or_else(|| Error::InvalidArgument {
                what: "simulation input".into(),
                message: "task-space input without a task stack (Simulation::with_task_control)"
                    .into(),
            })
    }
}
