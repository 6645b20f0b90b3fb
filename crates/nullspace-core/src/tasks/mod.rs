//! Tasks and stacks of prioritised tasks.
//!
//! A task maps the configuration to a value `f(q) ∈ ℝᵐ`, with Jacobian `J(q) = ∂f/∂q`
//! (m×nv, in generalized coordinates) and drift `J̇(q, q̇) q̇`; with a target it also has an
//! error `e` that closed-loop control drives to zero (CLIK: `ẋ = ẋ_d + K e`). The kinds:
//!
//! | kind | f(q) | error e | J rows |
//! |---|---|---|---|
//! | [`TaskKind::Position`] | chosen x/y/z components of a point of a frame, world axes | `target − f` | linear rows of the point's LOCAL_WORLD_ALIGNED Jacobian |
//! | [`TaskKind::Orientation`] | `log(R)`, the rotation vector of the frame | `log(R_target Rᵀ)` (world axes) | angular rows |
//! | [`TaskKind::Pose`] | `[p; log R]` | `[p_target − p; log(R_target Rᵀ)]` | all six rows |
//! | [`TaskKind::Joint`] | chosen generalized coordinates | `target − q_i` (`difference(q, q_d)` on multi-DoF joints: [`joint`]) | rows of the identity |
//! | [`TaskKind::CenterOfMass`] | chosen components of the centre of mass | `target − f` | rows of the CoM Jacobian |
//! | [`TaskKind::Linear`] | `A q` | `target − A q` | `A` |
//!
//! Targets are vectors: the desired value for vector tasks, roll-pitch-yaw (rad) for
//! `Orientation`, `[x, y, z, roll, pitch, yaw]` for `Pose`. Without a target the error is 0.
//!
//! A [`Stack`] orders tasks into priority levels (level 0 first); several tasks may share a
//! level, their rows stacked.
//!
//! # Examples
//!
//! ```
//! use nullspace::tasks::{Stack, Task, TaskKind};
//! use nullspace::{builtin, Data};
//! let model = builtin::load("planar3r-absolute").unwrap();
//! let ee = model.frame_id("ee").unwrap();
//! let reach = Task::new("reach", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] })
//!     .with_target(vec![2.0, 1.0]);
//! let posture = Task::new("posture", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.5]);
//! let stack = Stack::sequential(&model, vec![reach, posture]).unwrap();
//! let (mut data, mut state) = (Data::new(&model), stack.state(&model));
//! stack.evaluate(&model, &mut data, &mut state, &[0.0, 0.0, 0.0], None).unwrap();
//! // stretched along x the tip is at (3, 0): error (2 − 3, 1 − 0)
//! assert!((state.errors[0][0] + 1.0).abs() < 1e-12 && (state.errors[0][1] - 1.0).abs() < 1e-12);
//! assert_eq!(state.jacobians[0].shape(), (2, 3));
//! assert_eq!(state.errors[1], vec![0.5]);
//! ```

pub mod inequality;
pub mod joint;

use crate::data::Data;
use crate::feature::{Feature, FeatureKind, FeatureSpec, Target};
use crate::kinematics;
use crate::model::{FrameId, Model};
use crate::{Error, Result};
use nalgebra::{DMatrix, Vector3};

/// What a task controls (the table of the [module docs](self) gives f, e and J of each kind).
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, Vector3};
/// use nullspace::tasks::{Task, TaskKind};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let tool = model.frame_id("tool0").unwrap();
/// let kinds = [
///     TaskKind::Position { frame: tool, point: Vector3::zeros(), components: vec![2] },
///     TaskKind::Orientation { frame: tool },
///     TaskKind::Pose { frame: tool },
///     TaskKind::Joint { coordinates: vec![0, 5] },
///     TaskKind::CenterOfMass { components: vec![0, 1] },
///     TaskKind::Linear { matrix: DMatrix::from_element(1, 6, 1.0) },
/// ];
/// let dims: Vec<usize> = kinds.into_iter().map(|k| Task::new("t", k).dim()).collect();
/// assert_eq!(dims, [1, 3, 6, 2, 2, 1]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum TaskKind {
    /// Components (0 = x, 1 = y, 2 = z) of a point given in a frame's coordinates.
    Position {
        /// The frame.
        frame: FrameId,
        /// The point, in the frame's coordinates, m.
        point: Vector3<f64>,
        /// Which world components, each of 0, 1, 2, at most once.
        components: Vec<usize>,
    },
    /// The orientation of a frame.
    Orientation {
        /// The frame.
        frame: FrameId,
    },
    /// Position and orientation of a frame's origin.
    Pose {
        /// The frame.
        frame: FrameId,
    },
    /// A subset of the generalized coordinates (toward a posture).
    Joint {
        /// Indices into q (into v on a model with a multi-DoF joint, see [`joint`]).
        coordinates: Vec<usize>,
    },
    /// Components of the centre of mass of the moving bodies.
    CenterOfMass {
        /// Which world components.
        components: Vec<usize>,
    },
    /// A constant linear map of q.
    Linear {
        /// A, m×nq.
        matrix: DMatrix<f64>,
    },
    /// Any feature of [`crate::feature`], in its data form (e.g. the relative position of
    /// two frames); resolved with the model's parameters when the stack is built.
    Feature(FeatureSpec),
}

/// A named task with an optional target (see the [module docs](self) for the target of
/// orientation and pose tasks).
///
/// # Examples
///
/// ```
/// use nullspace::tasks::{Task, TaskKind};
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let t = Task::new("grip", TaskKind::Pose { frame: model.frame_id("tool0").unwrap() })
///     .with_target(vec![0.4, 0.0, 0.3, 0.0, std::f64::consts::PI, 0.0]);
/// assert_eq!((t.name.as_str(), t.dim()), ("grip", 6));
/// assert!(t.validate(&model).is_ok());
/// assert!(t.target.is_some());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// Unique name in its stack.
    pub name: String,
    /// What it controls.
    pub kind: TaskKind,
    /// Desired value (see the module docs for orientation and pose).
    pub target: Option<Vec<f64>>,
}

/// Parses `"x"`, `"yz"`, `"xyz"` (or a list of single letters) into component indices.
///
/// # Errors
///
/// [`Error::OutOfRange`] for a letter other than x, y, z; [`Error::InvalidArgument`] for an
/// empty text or a repeated letter.
///
/// # Examples
///
/// ```
/// use nullspace::tasks::parse_components;
/// assert_eq!(parse_components("xz").unwrap(), vec![0, 2]);
/// assert!(parse_components("xx").is_err() && parse_components("w").is_err());
/// ```
pub fn parse_components(text: &str) -> Result<Vec<usize>> {
    let mut out = Vec::new();
    for c in text.chars().filter(|c| !c.is_whitespace() && *c != ',') {
        let i = match c {
            'x' | 'X' => 0,
            'y' | 'Y' => 1,
            'z' | 'Z' => 2,
            _ => {
                return Err(Error::out_of_range(
                    "components",
                    format!("'{c}' in \"{text}\": use x, y and z"),
                ));
            }
        };
        if out.contains(&i) {
            return Err(Error::InvalidArgument {
                what: "components".into(),
                message: format!("'{c}' appears twice in \"{text}\""),
            });
        }
        out.push(i);
    }
    if out.is_empty() {
        return Err(Error::InvalidArgument {
            what: "components".into(),
            message: "the list is empty".into(),
        });
    }
    Ok(out)
}

impl Task {
    /// A task without target (its error is 0).
    ///
    /// ```
    /// use nullspace::tasks::{Task, TaskKind};
    /// assert!(Task::new("posture", TaskKind::Joint { coordinates: vec![1] }).target.is_none());
    /// ```
    pub fn new(name: impl Into<String>, kind: TaskKind) -> Self {
        Task {
            name: name.into(),
            kind,
            target: None,
        }
    }

    /// Sets the target.
    ///
    /// ```
    /// use nullspace::tasks::{Task, TaskKind};
    /// let t = Task::new("com", TaskKind::CenterOfMass { components: vec![2] }).with_target(vec![0.5]);
    /// assert_eq!(t.target, Some(vec![0.5]));
    /// ```
    pub fn with_target(mut self, target: Vec<f64>) -> Self {
        self.target = Some(target);
        self
    }

    /// Dimension m of the task: the number of its rows (components, coordinates, 3 or 6).
    ///
    /// ```
    /// use nullspace::tasks::{Task, TaskKind};
    /// assert_eq!(Task::new("q", TaskKind::Joint { coordinates: vec![0, 1, 2] }).dim(), 3);
    /// ```
    pub fn dim(&self) -> usize {
        match &self.kind {
            TaskKind::Position { components, .. } | TaskKind::CenterOfMass { components } => {
                components.len()
            }
            TaskKind::Orientation { .. } => 3,
            TaskKind::Pose { .. } => 6,
            TaskKind::Joint { coordinates } => coordinates.len(),
            TaskKind::Linear { matrix } => matrix.nrows(),
            TaskKind::Feature(spec) => spec.dim(),
        }
    }

    /// Checks the task against a model: frames exist, components and indices in range, sizes.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] (a component or coordinate index), [`Error::NonFinite`] (a point,
    /// a matrix, a target), [`Error::Unsupported`] (a centre of mass without mass),
    /// [`Error::Dimension`] (sizes) or [`Error::InvalidArgument`] (an empty or repeated
    /// selection), naming the task and what is wrong.
    ///
    /// ```
    /// use nullspace::tasks::{Task, TaskKind};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// assert!(Task::new("q", TaskKind::Joint { coordinates: vec![2] }).validate(&model).is_err());
    /// let wrong = Task::new("q", TaskKind::Joint { coordinates: vec![1] }).with_target(vec![0.0, 1.0]);
    /// assert!(wrong.validate(&model).is_err()); // target of length 2 for a 1-row task
    /// ```
    pub fn validate(&self, model: &Model) -> Result<()> {
        let task = format!("task '{}'", self.name);
        match &self.kind {
            TaskKind::Position {
                frame,
                components,
                point,
            } => {
                model.frame(*frame)?;
                check_task_components(&task, components)?;
                crate::error::check_finite(&format!("{task} point"), point.as_slice())?;
            }
            TaskKind::Orientation { frame } | TaskKind::Pose { frame } => {
                model.frame(*frame)?;
            }
            TaskKind::CenterOfMass { components } => {
                check_task_components(&task, components)?;
                if model.total_mass() <= 0.0 {
                    return Err(Error::unsupported(
                        task,
                        "the robot has no mass, so no centre of mass",
                    ));
                }
            }
            TaskKind::Joint { coordinates } => {
                crate::feature::joint::Joint {
                    coordinates: coordinates.clone(),
                }
                .check(model, &format!("task '{}'", self.name))?;
            }
            TaskKind::Linear { matrix } => {
                if matrix.ncols() != model.nq() || matrix.nrows() == 0 {
                    return Err(Error::Dimension {
                        what: format!("task '{}' matrix columns", self.name),
                        expected: model.nq(),
                        got: matrix.ncols(),
                    });
                }
                crate::error::check_finite(&format!("{task} matrix"), matrix.as_slice())?;
            }
            TaskKind::Feature(spec) => {
                spec.build(model, model.parameters(), &format!("task '{}'", self.name))?;
            }
        }
        if let Some(t) = &self.target {
            let expected = self.target_len();
            if t.len() != expected {
                return Err(Error::Dimension {
                    what: format!("task '{}' target", self.name),
                    expected,
                    got: t.len(),
                });
            }
            crate::error::check_finite(&format!("task '{}' target", self.name), t)?;
        }
        Ok(())
    }
}

impl Task {
    /// The length of its target as written: 3 roll-pitch-yaw angles for an orientation, 6
    /// for a pose, else [`Task::dim`].
    ///
    /// ```
    /// use nullspace::tasks::{Task, TaskKind};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert_eq!(Task::new("o", TaskKind::Orientation { frame: model.frame_id("tool0").unwrap() }).target_len(), 3);
    /// ```
    pub fn target_len(&self) -> usize {
        match &self.kind {
            TaskKind::Orientation { .. } => 3,
            TaskKind::Pose { .. } => 6,
            TaskKind::Feature(FeatureSpec::Orientation(_)) => 3,
            TaskKind::Feature(FeatureSpec::Pose(_)) => 6,
            _ => self.dim(),
        }
    }

    /// The task's feature, resolved against `model` (the value, Jacobian and drift of
    /// [`crate::feature`]): one conversion, the only place that knows the task kinds'
    /// geometry.
    ///
    /// # Errors
    ///
    /// As [`FeatureSpec::build`] for [`TaskKind::Feature`].
    ///
    /// ```
    /// use nullspace::feature::Feature;
    /// use nullspace::tasks::{Task, TaskKind};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let t = Task::new("z", TaskKind::CenterOfMass { components: vec![2] });
    /// assert_eq!(t.feature(&model).unwrap().dim(), 1);
    /// ```
    pub fn feature(&self, model: &Model) -> Result<FeatureKind> {
        use crate::feature::projected::{Projected, Selection};
        use crate::feature::{com, joint, linear, orientation, point, pose};
        let rows = |inner: FeatureKind, c: &[usize]| {
            FeatureKind::Projected(Projected::new(model, inner, Selection::Rows(c.to_vec())))
        };
        Ok(match &self.kind {
            TaskKind::Position {
                frame,
                point,
                components,
            } => rows(
                FeatureKind::Point(point::Point::new(model, *frame, *point)),
                components,
            ),
            TaskKind::Orientation { frame } => {
                FeatureKind::Orientation(orientation::Orientation::new(model, *frame))
            }
            TaskKind::Pose { frame } => FeatureKind::Pose(pose::Pose::new(model, *frame)),
            TaskKind::Joint { coordinates } => FeatureKind::Joint(joint::Joint {
                coordinates: coordinates.clone(),
            }),
            TaskKind::CenterOfMass { components } => rows(
                FeatureKind::CenterOfMass(com::CenterOfMass::new(model)),
                components,
            ),
            TaskKind::Linear { matrix } => FeatureKind::Linear(linear::Linear {
                matrix: matrix.clone(),
            }),
            TaskKind::Feature(spec) => {
                spec.build(model, model.parameters(), &format!("task '{}'", self.name))?
            }
        })
    }
}

/// Components: not empty, each of 0, 1, 2 at most once (the message of what is wrong).
pub(crate) fn check_components(c: &[usize]) -> Result<(), String> {
    components_check(c).map_err(|(_, m)| m)
}

/// Components of task `what`: [`Error::OutOfRange`] for one past z, else
/// [`Error::InvalidArgument`].
fn check_task_components(what: &str, c: &[usize]) -> Result<()> {
    components_check(c).map_err(|(range, m)| match range {
        true => Error::out_of_range(what, m),
        false => Error::invalid_argument(what, m),
    })
}

/// What is wrong with components, and whether it is an index out of range.
fn components_check(c: &[usize]) -> Result<(), (bool, String)> {
    if c.is_empty() {
        return Err((false, "the component list is empty".into()));
    }
    if let Some(x) = c.iter().find(|&&x| x > 2) {
        return Err((
            true,
            format!("component {x} is out of range (0 = x, 1 = y, 2 = z)"),
        ));
    }
    for (i, a) in c.iter().enumerate() {
        if c.get(..i).is_some_and(|seen| seen.contains(a)) {
            return Err((false, "a component appears twice".into()));
        }
    }
    Ok(())
}

/// Tasks ordered by priority: `levels[0]` is the highest level; each level lists the
/// indices of the tasks it stacks.
///
/// # Examples
///
/// ```
/// use nullspace::tasks::{Stack, Task, TaskKind};
/// use nullspace::{builtin, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let reach = Task::new("reach", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] })
///     .with_target(vec![2.0, 1.0]);
/// let posture = Task::new("posture", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.5]);
/// let stack = Stack::sequential(&model, vec![reach, posture]).unwrap();
/// assert_eq!(stack.tasks().len(), 2);
/// assert_eq!(stack.levels(), &[vec![0], vec![1]]);
/// assert_eq!(stack.level_dims(), vec![2, 1]);
/// assert_eq!(stack.nv(), 3);
/// assert_eq!(stack.task_index("posture").unwrap(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct Stack {
    tasks: Vec<Task>,
    levels: Vec<Vec<usize>>,
    nv: usize,
    features: Vec<FeatureKind>,
}

impl Stack {
    /// A stack for `model`. Every task must appear in exactly one level.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for an invalid task (see [`Task::validate`]), a duplicate
    /// name, or a task in no level, in two levels or out of range.
    ///
    /// ```
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
    /// let tasks = vec![
    ///     Task::new("a", TaskKind::Joint { coordinates: vec![0] }),
    ///     Task::new("b", TaskKind::Joint { coordinates: vec![1] }),
    /// ];
    /// let shared = Stack::new(&model, tasks.clone(), vec![vec![0, 1]]).unwrap();
    /// assert_eq!(shared.level_dims(), vec![2]); // one level, rows stacked
    /// assert!(Stack::new(&model, tasks, vec![vec![0]]).is_err()); // "b" in no level
    /// ```
    pub fn new(model: &Model, tasks: Vec<Task>, levels: Vec<Vec<usize>>) -> Result<Self> {
        if tasks.is_empty() || levels.is_empty() {
            return Err(Error::InvalidArgument {
                what: "stack".into(),
                message: "the stack is empty: give at least one task".into(),
            });
        }
        for (i, t) in tasks.iter().enumerate() {
            if tasks[..i].iter().any(|o| o.name == t.name) {
                return Err(Error::InvalidArgument {
                    what: "stack".into(),
                    message: format!("two tasks are named '{}'", t.name),
                });
            }
            t.validate(model)?;
        }
        let mut count = vec![0; tasks.len()];
        for (k, level) in levels.iter().enumerate() {
            if level.is_empty() {
                return Err(Error::InvalidArgument {
                    what: "stack".into(),
                    message: format!("level {} is empty", k + 1),
                });
            }
            for &t in level {
                if t >= tasks.len() {
                    return Err(Error::out_of_range(
                        "stack",
                        format!("level {} names task #{t}, which does not exist", k + 1),
                    ));
                }
                count[t] += 1;
            }
        }
        if let Some(t) = count.iter().position(|&c| c != 1) {
            return Err(Error::InvalidArgument {
                what: "stack".into(),
                message: format!(
                    "task '{}' appears in {} levels (exactly one is needed)",
                    tasks[t].name, count[t]
                ),
            });
        }
        let features = tasks
            .iter()
            .map(|t| t.feature(model))
            .collect::<Result<Vec<_>>>()?;
        Ok(Stack {
            tasks,
            levels,
            nv: model.nv(),
            features,
        })
    }

    /// A stack with one task per level, in the given order.
    ///
    /// # Errors
    ///
    /// As [`Stack::new`].
    ///
    /// ```
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let s = Stack::sequential(&model, vec![Task::new("a", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// assert_eq!(s.levels().len(), 1);
    /// ```
    pub fn sequential(model: &Model, tasks: Vec<Task>) -> Result<Self> {
        let levels = (0..tasks.len()).map(|i| vec![i]).collect();
        Stack::new(model, tasks, levels)
    }

    /// The tasks, in the order given.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    /// The levels, highest priority first.
    pub fn levels(&self) -> &[Vec<usize>] {
        &self.levels
    }

    /// Index of a task by name.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] listing the tasks.
    ///
    /// ```
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let s = Stack::sequential(&model, vec![Task::new("a", TaskKind::Joint { coordinates: vec![0] })]).unwrap();
    /// assert!(s.task_index("a").is_ok() && s.task_index("b").is_err());
    /// ```
    pub fn task_index(&self, name: &str) -> Result<usize> {
        self.tasks
            .iter()
            .position(|t| t.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "task",
                name: name.to_string(),
                known: self.tasks.iter().map(|t| t.name.clone()).collect(),
            })
    }

    /// Row dimension of each level (the sum of its tasks' [`Task::dim`]).
    pub fn level_dims(&self) -> Vec<usize> {
        self.levels
            .iter()
            .map(|l| l.iter().map(|&t| self.tasks[t].dim()).sum())
            .collect()
    }

    /// Number of generalized velocities the stack was built for.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// Checks that `state` was made by [`Stack::state`] for this stack: one entry per task of
    /// the task's size, Jacobians m×nv, and one feature per task.
    fn check_state(&self, state: &StackState) -> Result<()> {
        let n = self.tasks.len();
        let wrong = |message: String| {
            Error::workspace_mismatch(
                "stack state",
                format!("{message}: make it with stack.state(&model) for this stack"),
            )
        };
        let counts = [
            state.values.len(),
            state.errors.len(),
            state.jacobians.len(),
            state.drifts.len(),
            state.targets.len(),
            state.features.len(),
        ];
        if counts.iter().any(|&c| c != n) {
            return Err(wrong(format!(
                "it has entries for {} tasks, the stack {n}",
                counts[0]
            )));
        }
        for (i, task) in self.tasks.iter().enumerate() {
            let m = task.dim();
            let sizes_ok = state.values[i].len() == m
                && state.errors[i].len() == m
                && state.drifts[i].len() == m
                && state.features[i].dim() == m
                && state.jacobians[i].shape() == (m, self.nv);
            if !sizes_ok {
                return Err(wrong(format!(
                    "its entries for task '{}' do not have that task's size or kind",
                    task.name
                )));
            }
        }
        Ok(())
    }

    /// A workspace for [`Stack::evaluate`], sized for this stack (it allocates; evaluation
    /// does not).
    ///
    /// ```
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let s = Stack::sequential(&model, vec![Task::new("a", TaskKind::Joint { coordinates: vec![0, 1] })]).unwrap();
    /// let state = s.state(&model);
    /// assert_eq!(state.jacobians[0].shape(), (2, 2));
    /// assert!(!state.has_drift());
    /// ```
    pub fn state(&self, model: &Model) -> StackState {
        let _ = model;
        StackState {
            values: self.tasks.iter().map(|t| vec![0.0; t.dim()]).collect(),
            errors: self.tasks.iter().map(|t| vec![0.0; t.dim()]).collect(),
            jacobians: self
                .tasks
                .iter()
                .map(|t| DMatrix::zeros(t.dim(), self.nv))
                .collect(),
            drifts: self.tasks.iter().map(|t| vec![0.0; t.dim()]).collect(),
            targets: self
                .tasks
                .iter()
                .zip(&self.features)
                .map(|(t, f)| {
                    t.target.as_ref().map(|raw| {
                        let mut out = Target::default();
                        f.resolve_target(raw, &mut out);
                        out
                    })
                })
                .collect(),
            features: self.features.clone(),
            has_drift: false,
        }
    }

    /// Values, errors and Jacobians of every task at `q`, and their drifts when `v` is
    /// given. Does not allocate.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when the model is not the stack's, or `q` / `v` has the wrong
    /// length; [`Error::NonFinite`] for non-finite input.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("planar3r-absolute").unwrap();
    /// let ee = model.frame_id("ee").unwrap();
    /// let reach = Task::new("reach", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] })
    ///     .with_target(vec![2.0, 1.0]);
    /// let posture = Task::new("posture", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.5]);
    /// let stack = Stack::sequential(&model, vec![reach, posture]).unwrap();
    /// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    /// let (q, v) = ([0.3, 1.2, -0.5], [0.7, -0.2, 1.1]);
    /// stack.evaluate(&model, &mut data, &mut state, &q, Some(&v)).unwrap();
    /// assert!(state.has_drift());
    /// let x: f64 = q.iter().map(|a| a.cos()).sum();
    /// assert!((state.values[0][0] - x).abs() < 1e-12); // f = Σ (cos q_i, sin q_i)
    /// let ax: f64 = (0..3).map(|i| -q[i].cos() * v[i] * v[i]).sum();
    /// assert!((state.drifts[0][0] - ax).abs() < 1e-12); // J̇q̇ = −Σ (cos, sin) q̇_i²
    /// assert_eq!(state.drifts[1], vec![0.0]); // joint tasks have no drift
    /// ```
    pub fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        state: &mut StackState,
        q: &[f64],
        v: Option<&[f64]>,
    ) -> Result<()> {
        data.check_model(model)?;
        if model.nv() != self.nv {
            return Err(Error::Dimension {
                what: "model velocities for this stack".into(),
                expected: self.nv,
                got: model.nv(),
            });
        }
        self.check_state(state)?;
        kinematics::compute_joint_jacobians(model, data, q)?;
        for i in 0..self.tasks.len() {
            evaluate_task(model, data, state, i, q)?;
        }
        state.has_drift = false;
        if let Some(v) = v {
            kinematics::compute_velocities_and_drift(model, data, q, v)?;
            for (f, out) in state.features.iter_mut().zip(state.drifts.iter_mut()) {
                f.drift(model, data, q, v, out)?;
            }
            state.has_drift = true;
        }
        Ok(())
    }
}

/// Per-task values, errors, Jacobians (m×nv) and drifts, from [`Stack::evaluate`] (example
/// there and in the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::tasks::{Stack, Task, TaskKind};
/// use nullspace::{builtin, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let reach = Task::new("reach", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] })
///     .with_target(vec![2.0, 1.0]);
/// let posture = Task::new("posture", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.5]);
/// let stack = Stack::sequential(&model, vec![reach, posture]).unwrap();
/// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
/// state.set_target(1, &stack.tasks()[1].kind, &[-0.25]).unwrap();
/// stack.evaluate(&model, &mut data, &mut state, &[0.0; 3], None).unwrap();
/// assert_eq!(state.errors[1], vec![-0.25]);
/// assert!(!state.has_drift());
/// ```
#[derive(Debug, Clone)]
pub struct StackState {
    /// f(q) of each task.
    pub values: Vec<Vec<f64>>,
    /// e of each task (0 without target).
    pub errors: Vec<Vec<f64>>,
    /// J of each task, m×nv.
    pub jacobians: Vec<DMatrix<f64>>,
    /// J̇q̇ of each task (valid when evaluated with velocities).
    pub drifts: Vec<Vec<f64>>,
    targets: Vec<Option<Target>>,
    features: Vec<FeatureKind>,
    has_drift: bool,
}

impl StackState {
    /// True when the drifts are those of the last evaluation.
    pub fn has_drift(&self) -> bool {
        self.has_drift
    }

    /// Sets the target of task `i` (same convention as [`Task::target`]). Does not allocate
    /// when the task already has a target.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when `i` is not a task of this state, and
    /// [`Error::Dimension`] when `target` is not of the length `kind` needs (3 rpy angles for
    /// an orientation, 6 for a pose, else the task's dimension).
    ///
    /// ```
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("planar3r-absolute").unwrap();
    /// let ee = model.frame_id("ee").unwrap();
    /// let reach = Task::new("reach", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] })
    ///     .with_target(vec![2.0, 1.0]);
    /// let posture = Task::new("posture", TaskKind::Joint { coordinates: vec![0] }).with_target(vec![0.5]);
    /// let stack = Stack::sequential(&model, vec![reach, posture]).unwrap();
    /// let mut state = stack.state(&model);
    /// state.set_target(0, &stack.tasks()[0].kind, &[1.0, 1.0]).unwrap();
    /// assert!(state.set_target(0, &stack.tasks()[0].kind, &[1.0]).is_err()); // 2 needed
    /// assert!(state.set_target(5, &stack.tasks()[0].kind, &[1.0, 1.0]).is_err());
    /// let mut data = Data::new(&model);
    /// stack.evaluate(&model, &mut data, &mut state, &[0.0; 3], None).unwrap();
    /// assert!((state.errors[0][0] + 2.0).abs() < 1e-12);
    /// ```
    pub fn set_target(&mut self, i: usize, kind: &TaskKind, target: &[f64]) -> Result<()> {
        let Some(dim) = self.values.get(i).map(Vec::len) else {
            return Err(Error::out_of_range(
                "set_target",
                format!(
                    "task {i} is not in this state ({} tasks)",
                    self.values.len()
                ),
            ));
        };
        let _ = (dim, kind);
        let (Some(feature), Some(slot)) = (self.features.get(i), self.targets.get_mut(i)) else {
            return Ok(());
        };
        crate::error::check_vector("target", target, feature.target_len())?;
        feature.resolve_target(target, slot.get_or_insert_with(Target::default));
        Ok(())
    }
}

/// Value, Jacobian and error of task `i` from its feature ([`crate::feature`]).
fn evaluate_task(
    model: &Model,
    data: &mut Data,
    st: &mut StackState,
    i: usize,
    q: &[f64],
) -> Result<()> {
    let (Some(f), Some(value), Some(error), Some(jac)) = (
        st.features.get_mut(i),
        st.values.get_mut(i),
        st.errors.get_mut(i),
        st.jacobians.get_mut(i),
    ) else {
        return Ok(());
    };
    f.value(model, data, q, value)?;
    let shape = jac.shape();
    f.jacobian(model, data, q, jac.view_mut((0, 0), shape))?;
    error.iter_mut().for_each(|e| *e = 0.0);
    if let Some(Some(t)) = st.targets.get(i) {
        f.error(model, data, q, value, t, error)?;
    }
    Ok(())
}
