//! Scenarios (TOML, `docs/scenario-format.md`): a model, a stack of prioritised tasks with
//! desired velocities and gains, solver settings, named parameters, an initial configuration
//! and the settings of a closed-loop (CLIK) run.
//!
//! Numbers may be expressions over the scenario's parameters; the desired task velocities and
//! targets may also use the time `t` (s) of a CLIK run.
//!
//! A scenario is read in two steps: [`parse`] gives the [`ScenarioFile`] as written, and
//! [`build`] checks it against its model into a [`Scenario`]; [`load`] does both.
//!
//! # Examples
//!
//! ```
//! use nullspace::io::scenario;
//! let ex1 = scenario::load("builtin:ex1", &[("vx".to_string(), 0.5)]).unwrap();
//! assert_eq!(ex1.model.name(), "planar3r-absolute");
//! assert_eq!(ex1.stack().unwrap().level_dims(), vec![2, 1]);
//! assert_eq!(ex1.parameters["vx"], 0.5); // the override
//! assert_eq!(ex1.commands[0].velocity[0].at(0.0).unwrap(), 0.5);
//! ```

use crate::constraints::Constraint;
use crate::error::Location;
use crate::error::check_length;
use crate::io::LoadedDescription;
use crate::model::Model;
use crate::model::description::{CoordinatesDescription, InertiaPolicy, Scalar};
pub use crate::redundancy::clik::{DEFAULT_CLIK_TOLERANCE, MAX_CLIK_STEPS};
use crate::redundancy::{Method, PrioritySettings};
pub use crate::reference::{TaskCommand, TimeExpr};
pub use crate::sim::input::{Input, Integrator, MAX_SIMULATION_STEPS, SimulationSettings};
use crate::tasks::{Stack, Task};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub use super::scenario_schema::{BoundsFile, ConstraintEntry, TaskEntry};

/// The format tag of scenario files.
///
/// ```
/// assert!(nullspace::builtin::scenario_text("ex2").unwrap().contains(nullspace::io::scenario::FORMAT));
/// ```
pub const FORMAT: &str = "nullspace-scenario";

/// A scenario file as written (`docs/scenario-format.md`); unknown keys are errors.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, io::scenario};
/// let ex1 = scenario::parse(builtin::scenario_text("ex1").unwrap(), "ex1").unwrap();
/// assert_eq!((ex1.format.as_str(), ex1.version, ex1.name.as_str()), (scenario::FORMAT, 1, "ex1_planar3r"));
/// assert_eq!(ex1.model, "builtin:planar3r-absolute");
/// assert!(ex1.description.is_some() && ex1.model_options.is_none());
/// assert_eq!((ex1.tasks.len(), ex1.parameters["vx"]), (2, 0.1));
/// assert!(ex1.stack.is_some() && ex1.solver.is_some() && ex1.initial.is_some());
/// assert!(ex1.clik.is_none() && ex1.constraints.is_empty() && ex1.input.is_none() && ex1.simulation.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Always `"nullspace-scenario"`.
    pub format: String,
    /// Version 1.
    pub version: u32,
    /// Name.
    pub name: String,
    /// One line for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The model: `builtin:NAME`, or a URDF/TOML path relative to the scenario file.
    pub model: String,
    /// Overrides applied to the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_options: Option<ModelOptions>,
    /// Named parameters of the scenario (overridable with `--param`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub parameters: BTreeMap<String, f64>,
    /// The tasks (kinematic scenarios).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tasks: Vec<TaskEntry>,
    /// The priority levels; default one level per task, in file order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stack: Option<StackFile>,
    /// Solver settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverFile>,
    /// The initial state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<InitialFile>,
    /// Closed-loop inverse kinematics run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clik: Option<ClikFile>,
    /// Holonomic constraints h(q) = 0 (dynamic scenarios).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<ConstraintEntry>,
    /// The input u of a simulation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<InputFile>,
    /// Simulation settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulation: Option<SimulationFile>,
    /// Joint limit overrides applied to the model (acceleration limits, which URDF lacks;
    /// position and velocity limits), see [`crate::model::limits`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<crate::model::limits::LimitsTable>,
    /// What `nullspace report` draws (its `--plot`, `--map`, `--map-range` replace these).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub report: Option<ReportFile>,
}

/// The `[report]` section: which plots the report draws and the singularity map's axes
/// and ranges (see `docs/scenario-format.md`).
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario::ReportFile;
/// let r: ReportFile = toml::from_str(
///     "plots = [\"joints\", \"sigma\"]\nmap = [\"q2\", \"q3\"]\nmap_range = { q2 = [-1.0, 1.0] }",
/// )
/// .unwrap();
/// assert_eq!(r.plots, ["joints", "sigma"]);
/// assert_eq!(r.map_range["q2"], [-1.0, 1.0]);
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportFile {
    /// The plots drawn, by name (`nullspace report --help` lists them); empty: all.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plots: Vec<String>,
    /// The two coordinates of the singularity map (default the first two).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub map: Vec<String>,
    /// The range swept per map coordinate, `[lo, hi]` (default its joint limits, else ±π).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub map_range: BTreeMap<String, [f64; 2]>,
}

/// The input u of a simulation, as written.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let text = r#"
/// format = "nullspace-scenario"
/// version = 1
/// name = "pd"
/// model = "builtin:rp-line"
/// model_options = { gravity = [0.0, -9.81, 0.0], lock = {}, coordinates = "joint" }
/// [input]
/// type = "pd"
/// kp = [10.0, "2*5"]
/// kd = [1.0, 1.0]
/// q = [0.5, 1.0]
/// gravity_compensation = true
/// [simulation]
/// integrator = "rk45"
/// rtol = 1e-6
/// baumgarte = { alpha = 5.0, beta = 5.0 }
/// [clik]
/// dt = 0.01
/// "#;
/// let file = scenario::parse(text, "pd.toml").unwrap();
/// let input = file.input.unwrap();
/// assert_eq!(input.kind.as_deref(), Some("pd"));
/// assert_eq!(input.kp.unwrap()[1], "2*5".into());
/// assert_eq!(input.gravity_compensation, Some(true));
/// assert!(input.u.is_none() && input.steps.is_empty() && input.file.is_none() && input.v.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputFile {
    /// `constant` (default), `piecewise`, `csv`, `pd` or `task` (the scenario's task stack at
    /// the acceleration level, then inverse dynamics).
    #[serde(rename = "type", default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// constant: u (nv).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<Vec<Scalar>>,
    /// piecewise: u from each `t` on (zero-order hold).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub steps: Vec<InputStep>,
    /// csv: a file (relative to the scenario) with columns t, u1, …, un; linear interpolation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// pd: u = kp (q_target − q) + kd (v_target − v) (+ gravity compensation when
    /// `gravity_compensation`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<Vec<Scalar>>,
    /// pd: damping gains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<Vec<Scalar>>,
    /// pd: target configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<Scalar>>,
    /// pd: target velocity (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v: Option<Vec<Scalar>>,
    /// pd: add g(q).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_compensation: Option<bool>,
}

/// One step of a piecewise-constant input.
///
/// # Examples
///
/// ```
/// let step: nullspace::io::scenario::InputStep = toml::from_str("t = 0.5\nu = [1.0, 0.0]").unwrap();
/// assert_eq!((step.t, step.u.len()), (0.5, 2));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputStep {
    /// From this time on, s.
    pub t: f64,
    /// u (nv).
    pub u: Vec<Scalar>,
}

/// Simulation settings as written (checked into [`SimulationSettings`]).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, io::scenario};
/// let ex2 = scenario::parse(builtin::scenario_text("ex2").unwrap(), "ex2").unwrap();
/// let sim = ex2.simulation.unwrap();
/// assert_eq!((sim.integrator.as_deref(), sim.dt, sim.duration), (Some("rk4"), Some(0.001), Some(2.0)));
/// assert_eq!((sim.project, sim.method.as_deref(), sim.sample_dt), (Some(true), Some("projection"), Some(0.01)));
/// assert!(sim.baumgarte.is_none() && sim.rtol.is_none() && sim.atol.is_none());
/// assert!(sim.max_constraint_error.is_none() && sim.friction.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SimulationFile {
    /// `rk4` (default), `symplectic_euler` or `rk45`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrator: Option<String>,
    /// Step (rk4, symplectic_euler) or initial step (rk45), s; default 1e-3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Duration, s; default 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// rk45 relative tolerance (default 1e-8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// rk45 absolute tolerance (default 1e-10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// Baumgarte gains {alpha, beta}: γ = Ȧq̇ + 2α A q̇ + β² h (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baumgarte: Option<BaumgarteFile>,
    /// Project q onto h = 0 and q̇ onto A q̇ = 0 after each step (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub project: Option<bool>,
    /// `kkt` (default) or `projection` (the exam's formula).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// Output sampling interval, s (default 0.01).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_dt: Option<f64>,
    /// The run stops as diverged when |h| exceeds this (default 1e-3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_constraint_error: Option<f64>,
    /// Apply the joints' viscous friction (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<bool>,
    /// The most integrator steps the run may take (rk45: accepted + rejected); default
    /// [`MAX_SIMULATION_STEPS`]. The CLI's `--max-steps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<f64>,
    /// Task-space control keeps q̈ inside the acceleration box of the model's limits
    /// (default true; the CLI's `--no-limits` sets false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<bool>,
}

/// Baumgarte stabilisation gains: `γ = Ȧq̇ + 2α A q̇ + β² h` (Baumgarte 1972).
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let text = r#"
/// format = "nullspace-scenario"
/// version = 1
/// name = "pd"
/// model = "builtin:rp-line"
/// model_options = { gravity = [0.0, -9.81, 0.0], lock = {}, coordinates = "joint" }
/// [input]
/// type = "pd"
/// kp = [10.0, "2*5"]
/// kd = [1.0, 1.0]
/// q = [0.5, 1.0]
/// gravity_compensation = true
/// [simulation]
/// integrator = "rk45"
/// rtol = 1e-6
/// baumgarte = { alpha = 5.0, beta = 5.0 }
/// [clik]
/// dt = 0.01
/// "#;
/// let file = scenario::parse(text, "pd.toml").unwrap();
/// let gains = file.simulation.unwrap().baumgarte.unwrap();
/// assert_eq!((gains.alpha, gains.beta), (5.0, 5.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaumgarteFile {
    /// α, 1/s.
    pub alpha: f64,
    /// β, 1/s.
    pub beta: f64,
}

/// Overrides of the model.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let text = r#"
/// format = "nullspace-scenario"
/// version = 1
/// name = "pd"
/// model = "builtin:rp-line"
/// model_options = { gravity = [0.0, -9.81, 0.0], lock = {}, coordinates = "joint" }
/// [input]
/// type = "pd"
/// kp = [10.0, "2*5"]
/// kd = [1.0, 1.0]
/// q = [0.5, 1.0]
/// gravity_compensation = true
/// [simulation]
/// integrator = "rk45"
/// rtol = 1e-6
/// baumgarte = { alpha = 5.0, beta = 5.0 }
/// [clik]
/// dt = 0.01
/// "#;
/// let file = scenario::parse(text, "pd.toml").unwrap();
/// let options = file.model_options.clone().unwrap();
/// assert_eq!((options.gravity, options.coordinates.as_deref()), (Some([0.0, -9.81, 0.0]), Some("joint")));
/// assert!(options.lock.is_empty());
/// let built = scenario::build(file, "pd.toml", None, &[]).unwrap();
/// assert_eq!(built.model.gravity().y, -9.81);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ModelOptions {
    /// Gravity, m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 3]>,
    /// Joints to freeze: name → value (one number for a one-DoF joint; the `nq` values of
    /// a multi-DoF joint's configuration, `[x, y, z, qx, qy, qz, qw]` for a free-flyer;
    /// `"neutral"` or `[]` for its neutral configuration), or an array of names, each
    /// locked at 0 or at its neutral configuration (see [`LockValue`]).
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "de_locks"
    )]
    pub lock: BTreeMap<String, LockValue>,
    /// `joint` or `absolute`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<String>,
    /// What to do with a non-physical inertia: `keep` (the default: as given, with a
    /// warning), `strict` (refuse the model) or `project` (the nearest physical inertia);
    /// see [`InertiaPolicy`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertias: Option<String>,
    /// The root joint: `fixed` (the default), `free-flyer` or `planar` (as `--root`:
    /// [`ModelDescription::floating_root`](crate::model::description::ModelDescription::floating_root),
    /// [`ModelDescription::planar_root`](crate::model::description::ModelDescription::planar_root)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root: Option<String>,
}

/// The value a joint of `model_options.lock` is frozen at, as the command line's
/// `--lock NAME=V1,…` (checked when the model is built: the count, finiteness and a unit
/// quaternion, naming the joint).
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario::{LockValue, ModelOptions};
/// let o: ModelOptions = toml::from_str(
///     "lock = { root_joint = [0, 0, 1, 0, 0, 0, 1], elbow = 0.5, ball = \"neutral\" }",
/// )
/// .unwrap();
/// assert_eq!(o.lock["root_joint"].values().len(), 7);
/// assert_eq!((o.lock["elbow"].clone(), o.lock["ball"].values()), (LockValue::Value(0.5), vec![]));
/// let names: ModelOptions = toml::from_str("lock = [\"root_joint\", \"elbow\"]").unwrap();
/// assert_eq!(names.lock["root_joint"], LockValue::Neutral);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum LockValue {
    /// A one-DoF joint's value, rad or m.
    Value(f64),
    /// A whole configuration, in the joint's layout (`nq` values).
    Configuration(Vec<f64>),
    /// The neutral configuration (0 for a one-DoF joint).
    Neutral,
}

impl LockValue {
    /// The values handed to
    /// [`ModelDescription::lock_configuration`](crate::model::description::ModelDescription::lock_configuration)
    /// (none for the neutral configuration).
    ///
    /// ```
    /// assert_eq!(nullspace::io::scenario::LockValue::Value(0.3).values(), vec![0.3]);
    /// ```
    pub fn values(&self) -> Vec<f64> {
        match self {
            LockValue::Value(v) => vec![*v],
            LockValue::Configuration(v) => v.clone(),
            LockValue::Neutral => Vec::new(),
        }
    }
}

impl Serialize for LockValue {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            LockValue::Value(v) => s.serialize_f64(*v),
            LockValue::Configuration(v) => v.serialize(s),
            LockValue::Neutral => s.serialize_str("neutral"),
        }
    }
}

impl<'de> Deserialize<'de> for LockValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Numbers(Vec<f64>),
            Text(String),
        }
        match Raw::deserialize(d).map_err(|_| {
            serde::de::Error::custom(
                "a lock is a number, a list of numbers (a multi-DoF joint's configuration) or \"neutral\"",
            )
        })? {
            Raw::Number(v) => Ok(LockValue::Value(v)),
            Raw::Numbers(v) if v.is_empty() => Ok(LockValue::Neutral),
            Raw::Numbers(v) => Ok(LockValue::Configuration(v)),
            Raw::Text(t) if t == "neutral" => Ok(LockValue::Neutral),
            Raw::Text(t) => Err(serde::de::Error::custom(format!(
                "\"{t}\": a lock is a number, a list of numbers (a multi-DoF joint's configuration) or \"neutral\""
            ))),
        }
    }
}

/// `model_options.lock`: a table of joints and values, or an array of joint names (each at
/// its neutral configuration).
fn de_locks<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<BTreeMap<String, LockValue>, D::Error> {
    struct Locks;
    impl<'de> serde::de::Visitor<'de> for Locks {
        type Value = BTreeMap<String, LockValue>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(
                f,
                "a table {{ joint = value, … }} (a number, a list of numbers or \"neutral\") or an array of joint names"
            )
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> std::result::Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some((k, v)) = map.next_entry::<String, LockValue>()? {
                out.insert(k, v);
            }
            Ok(out)
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> std::result::Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some(name) = seq.next_element::<String>()? {
                out.insert(name, LockValue::Neutral);
            }
            Ok(out)
        }
    }
    d.deserialize_any(Locks)
}

/// Priority levels by task name.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, io::scenario};
/// let ex1 = scenario::parse(builtin::scenario_text("ex1").unwrap(), "ex1").unwrap();
/// assert_eq!(ex1.stack.unwrap().levels, vec![vec!["p".to_string()], vec!["y_a".to_string()]]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StackFile {
    /// Highest level first; tasks in one level are stacked.
    pub levels: Vec<Vec<String>>,
}

/// Solver settings as written (see [`PrioritySettings`]).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, io::scenario};
/// let ex1 = scenario::parse(builtin::scenario_text("ex1").unwrap(), "ex1").unwrap();
/// let solver = ex1.solver.unwrap();
/// assert_eq!((solver.method.as_deref(), solver.rank_tolerance), (Some("exact"), Some(1e-9)));
/// assert!(solver.damping_threshold.is_none() && solver.max_damping.is_none() && solver.weights.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SolverFile {
    /// `exact` (default), `damped`, `sns` or `osns` (Saturation in the Null Space inside
    /// the joint limits, basic or optimal: [`crate::redundancy::clik`]), or `hqp` (the
    /// hierarchical QP, which also takes inequality tasks).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// Singular values at or below are zero; default 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_tolerance: Option<f64>,
    /// ε of the damping law; default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_threshold: Option<f64>,
    /// λ_max of the damping law; default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_damping: Option<f64>,
    /// Joint weights (nv).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
}

/// The initial state.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, io::scenario};
/// let ex1 = scenario::parse(builtin::scenario_text("ex1").unwrap(), "ex1").unwrap();
/// let initial = ex1.initial.unwrap();
/// assert_eq!(initial.q.unwrap()[0], "pi/6".into());
/// assert!(initial.v.is_none());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct InitialFile {
    /// Configuration, generalized coordinates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<Scalar>>,
    /// Velocity (dynamic scenarios); default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v: Option<Vec<Scalar>>,
}

/// A CLIK run.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let text = r#"
/// format = "nullspace-scenario"
/// version = 1
/// name = "pd"
/// model = "builtin:rp-line"
/// model_options = { gravity = [0.0, -9.81, 0.0], lock = {}, coordinates = "joint" }
/// [input]
/// type = "pd"
/// kp = [10.0, "2*5"]
/// kd = [1.0, 1.0]
/// q = [0.5, 1.0]
/// gravity_compensation = true
/// [simulation]
/// integrator = "rk45"
/// rtol = 1e-6
/// baumgarte = { alpha = 5.0, beta = 5.0 }
/// [clik]
/// dt = 0.01
/// "#;
/// let file = scenario::parse(text, "pd.toml").unwrap();
/// let clik = file.clik.unwrap();
/// assert_eq!((clik.dt, clik.duration, clik.max_joint_speed), (Some(0.01), None, None));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ClikFile {
    /// Time step, s (default 1e-3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Duration, s (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// A run stops as diverged when |q̇| exceeds this, rad/s (default 1e3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_joint_speed: Option<f64>,
    /// A run has converged when every task's final error |e|₂ is at most this, m or rad
    /// (default [`DEFAULT_CLIK_TOLERANCE`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Hold every step inside the model's joint limits (default true; they are used only
    /// when the model has some).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<bool>,
}

fn invalid(what: &str, message: &str) -> Error {
    Error::InvalidArgument {
        what: what.to_string(),
        message: message.to_string(),
    }
}

/// A scenario, checked against its model.
///
/// # Examples
///
/// ```
/// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// assert_eq!((ex2.file.name.as_str(), ex2.source.as_str()), ("ex2_rp_line", "builtin:ex2"));
/// assert_eq!(ex2.model.nq(), 2);
/// assert!(ex2.stack.is_none() && ex2.stack().is_err() && ex2.commands.is_empty()); // no tasks
/// assert_eq!((ex2.constraints.len(), ex2.parameters["k"]), (1, 0.8)); // k is the model's
/// assert!((ex2.initial_q[1] * ex2.initial_q[0].cos() - 0.8).abs() < 1e-12); // on the line
/// assert_eq!(ex2.initial_v.len(), 2);
/// assert_eq!(ex2.input, nullspace::io::scenario::Input::Constant(vec![0.05, -0.3]));
/// assert_eq!((ex2.simulation.duration, ex2.settings.rank_tolerance), (2.0, 1e-9));
/// assert!(ex2.dt > 0.0 && ex2.duration > 0.0 && ex2.max_joint_speed > 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file as read (with parameter overrides applied).
    pub file: ScenarioFile,
    /// Where it came from.
    pub source: String,
    /// The model, with the scenario's model options and parameter overrides.
    pub model: Model,
    /// The task stack (None for a scenario without tasks).
    pub stack: Option<Stack>,
    /// Per task: velocity, target, gain.
    pub commands: Vec<TaskCommand>,
    /// Solver settings.
    pub settings: PrioritySettings,
    /// The scenario's parameters.
    pub parameters: BTreeMap<String, f64>,
    /// Initial configuration (zeros when not given).
    pub initial_q: Vec<f64>,
    /// CLIK time step, s.
    pub dt: f64,
    /// CLIK duration, s.
    pub duration: f64,
    /// CLIK divergence limit on |q̇|, rad/s.
    pub max_joint_speed: f64,
    /// CLIK convergence tolerance on each task's final |e|₂ (`[clik] tolerance`).
    pub tolerance: f64,
    /// `[solver] method = "sns"` or `"osns"`: CLIK by Saturation in the Null Space (None:
    /// the priority solver of `settings`).
    pub sns: Option<crate::redundancy::sns::SnsVariant>,
    /// `[solver] method = "hqp"`: CLIK by the hierarchical QP with these levels and
    /// inequality tasks (None for the other methods, which refuse inequality tasks).
    pub hqp: Option<crate::redundancy::hqp_tasks::HqpLayout>,
    /// CLIK holds its steps inside the model's joint limits (`[clik] limits`, default true;
    /// the CLI's `--no-limits` switches it off).
    pub limits: bool,
    /// The holonomic constraints (empty when none).
    pub constraints: Vec<Constraint>,
    /// Initial velocity (zeros when not given).
    pub initial_v: Vec<f64>,
    /// The simulation input.
    pub input: Input,
    /// The simulation settings.
    pub simulation: SimulationSettings,
}

impl Scenario {
    /// The CLIK solver of `[solver] method`: SNS when it is `sns` / `osns`, else the
    /// priority solver with `settings`.
    ///
    /// ```
    /// let mut ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// assert_eq!(ex1.solver_choice().name(), "exact");
    /// ex1.sns = Some(nullspace::redundancy::sns::SnsVariant::Optimal);
    /// assert_eq!(ex1.solver_choice().name(), "osns");
    /// ```
    pub fn solver_choice(&self) -> crate::redundancy::clik::StackSolverChoice {
        use crate::redundancy::clik::StackSolverChoice;
        if let Some(layout) = &self.hqp {
            return StackSolverChoice::Hqp {
                layout: layout.clone(),
                rank_tolerance: self.settings.rank_tolerance,
            };
        }
        match self.sns {
            Some(variant) => StackSolverChoice::Sns {
                variant,
                rank_tolerance: self.settings.rank_tolerance,
            },
            None => StackSolverChoice::Priority(self.settings.clone()),
        }
    }

    /// The `[clik]` settings (Δt, duration, divergence speed, tolerance, limits).
    ///
    /// ```
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let c = ex1.clik_settings();
    /// assert_eq!((c.dt, c.duration, c.limits), (ex1.dt, ex1.duration, true));
    /// ```
    pub fn clik_settings(&self) -> crate::redundancy::clik::ClikSettings {
        crate::redundancy::clik::ClikSettings {
            dt: self.dt,
            duration: self.duration,
            max_joint_speed: self.max_joint_speed,
            tolerance: self.tolerance,
            limits: self.limits,
        }
    }

    /// The task stack, or an error naming what needs it.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for a scenario without tasks.
    ///
    /// ```
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// assert_eq!(ex1.stack().unwrap().tasks().len(), 2);
    /// ```
    pub fn stack(&self) -> Result<&Stack> {
        self.stack.as_ref().ok_or_else(|| {
            invalid(
                "tasks",
                &format!(
                    "scenario '{}' has no [[tasks]]: this needs a task stack",
                    self.file.name
                ),
            )
        })
    }
}

/// Parses a scenario file (`source` names it in messages).
///
/// # Errors
///
/// [`Error::Parse`] (with line and column) for malformed TOML, an unknown key, another format
/// or a version other than 1.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// assert!(scenario::parse(nullspace::builtin::scenario_text("ex1").unwrap(), "ex1").is_ok());
/// let v2 = "format = \"nullspace-scenario\"\nversion = 2\nname = \"x\"\nmodel = \"builtin:ur5\"\n";
/// assert!(scenario::parse(v2, "x.toml").unwrap_err().to_string().contains("version"));
/// ```
pub fn parse(text: &str, source: &str) -> Result<ScenarioFile> {
    let f: ScenarioFile = super::toml::from_str(text, source).map_err(|e| {
        // a task or constraint key its type does not take, at the key's line
        super::scenario_schema::locate_key_error(text, source).unwrap_or(e)
    })?;
    if f.format != FORMAT {
        return Err(Error::Parse {
            location: Location::source(source),
            message: format!("format = \"{}\": expected \"{FORMAT}\"", f.format),
        });
    }
    if f.version != 1 {
        return Err(Error::Parse {
            location: Location::source(source),
            message: format!("version = {}: this nullspace reads version 1", f.version),
        });
    }
    Ok(f)
}

/// Reads a scenario from a file, or a built-in one (`builtin:ex1`); `overrides` as in
/// [`build`].
///
/// # Errors
///
/// [`Error::Io`] for a file that cannot be read, and the errors of [`parse`] and [`build`].
///
/// # Examples
///
/// ```
/// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[("k".to_string(), 1.0)]).unwrap();
/// assert_eq!(ex2.model.parameters()["k"], 1.0); // a model parameter, overridden
/// assert!(nullspace::io::scenario::load("builtin:ex9", &[]).is_err());
/// ```
pub fn load(spec: &str, overrides: &[(String, f64)]) -> Result<Scenario> {
    let (file, base) = read(spec)?;
    build(file, spec, base.as_deref(), overrides)
}

/// Reads and parses a scenario file, or a built-in one (`builtin:ex1`), without building it,
/// so that its settings can be edited first; returns the folder relative paths are taken from
/// (none for a built-in). [`build`] it afterwards with that folder.
///
/// # Errors
///
/// [`Error::Io`] for a file that cannot be read, [`Error::UnknownName`] for an unknown
/// built-in, and the errors of [`parse`].
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let (mut file, base) = scenario::read("builtin:ex2").unwrap();
/// file.simulation.get_or_insert_with(Default::default).duration = Some(0.5);
/// let ex2 = scenario::build(file, "builtin:ex2", base.as_deref(), &[]).unwrap();
/// assert_eq!(ex2.simulation.duration, 0.5);
/// ```
pub fn read(spec: &str) -> Result<(ScenarioFile, Option<std::path::PathBuf>)> {
    let (text, base): (String, Option<std::path::PathBuf>) = match spec.strip_prefix("builtin:") {
        Some(name) => (crate::builtin::scenario_text(name)?.to_string(), None),
        None => {
            let t = std::fs::read_to_string(spec).map_err(|source| Error::Io {
                path: spec.to_string(),
                source,
            })?;
            (
                t,
                std::path::Path::new(spec).parent().map(|p| p.to_path_buf()),
            )
        }
    };
    Ok((parse(&text, spec)?, base))
}

/// Checks a parsed scenario and builds its model, stack and settings. `overrides` are
/// `--param NAME=VALUE`: a scenario parameter, else a model parameter of the same name.
/// `base` is the folder that relative model and CSV paths are taken from.
///
/// # Errors
///
/// [`Error::UnknownName`] for an unknown override, frame, coordinate or task;
/// [`Error::InvalidArgument`] for inconsistent sizes or settings; the errors of loading and
/// building the model.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let file = scenario::parse(nullspace::builtin::scenario_text("ex1").unwrap(), "ex1").unwrap();
/// let ex1 = scenario::build(file.clone(), "ex1", None, &[]).unwrap();
/// assert!((ex1.initial_q[0] - std::f64::consts::FRAC_PI_6).abs() < 1e-15); // "pi/6"
/// assert!(scenario::build(file, "ex1", None, &[("nope".to_string(), 1.0)]).is_err());
/// ```
pub fn build(
    mut file: ScenarioFile,
    source: &str,
    base: Option<&std::path::Path>,
    overrides: &[(String, f64)],
) -> Result<Scenario> {
    let (model, params) = build_model(&mut file, base, overrides)?;
    if file.tasks.is_empty() && file.constraints.is_empty() && file.input.is_none() {
        return Err(invalid(
            "tasks",
            "the stack is empty: add at least one [[tasks]] (or, for a dynamic scenario, [[constraints]] or [input])",
        ));
    }
    let (tasks, commands, inequalities) = task_commands(&file, &model, &params, source)?;
    let (levels, hqp_levels) = stack_levels(&file, &tasks, &inequalities)?;
    let stack = if tasks.is_empty() {
        None
    } else {
        Some(Stack::new(&model, tasks, levels)?)
    };
    let (settings, sns, hqp) = solver_settings(&file, &model, hqp_levels, inequalities)?;
    let initial_q = initial_q(&file, &model, &params, source)?;
    let clik = super::scenario_tables::clik_settings(&file.clik.clone().unwrap_or_default())?;
    let initial_v = match file.initial.as_ref().and_then(|i| i.v.as_ref()) {
        None => vec![0.0; model.nv()],
        Some(v) => super::scenario_tables::sized(
            super::scenario_tables::scalars(v, "initial.v", &params, source)?,
            "initial.v",
            model.nv(),
        )?,
    };
    let constraints = file
        .constraints
        .iter()
        .map(|c| super::scenario_features::constraint_from_file(c, &model, &params, source))
        .collect::<Result<Vec<_>>>()?;
    let input = super::scenario_tables::input_law(
        file.input.as_ref(),
        &model,
        &params,
        source,
        base,
        stack.is_some(),
    )?;
    let simulation =
        super::scenario_tables::simulation_settings(&file.simulation.clone().unwrap_or_default())?;
    let scenario_params: Vec<String> = file.parameters.keys().cloned().collect();
    file.parameters = scenario_params
        .iter()
        .map(|k| (k.clone(), params[k]))
        .collect();
    Ok(Scenario {
        file,
        source: source.to_string(),
        model,
        stack,
        commands,
        settings,
        parameters: params,
        initial_q,
        dt: clik.dt,
        duration: clik.duration,
        max_joint_speed: clik.max_joint_speed,
        tolerance: clik.tolerance,
        sns,
        hqp,
        limits: clik.limits,
        constraints,
        initial_v,
        input,
        simulation,
    })
}

/// The scenario's model (its file, parameter overrides, model options and limits) and the
/// values of the names its expressions see: the model's parameters and the scenario's
/// (which win).
fn build_model(
    file: &mut ScenarioFile,
    base: Option<&std::path::Path>,
    overrides: &[(String, f64)],
) -> Result<(Model, BTreeMap<String, f64>)> {
    let model_spec =
        if file.model.starts_with("builtin:") || std::path::Path::new(&file.model).is_absolute() {
            file.model.clone()
        } else {
            match base {
                Some(b) => b.join(&file.model).to_string_lossy().into_owned(),
                None => file.model.clone(),
            }
        };
    let mut loaded: LoadedDescription = crate::io::load_description(&model_spec)?;
    for (name, value) in overrides {
        if let Some(v) = file.parameters.get_mut(name) {
            *v = *value;
        } else if loaded.description.parameters.contains_key(name) {
            loaded.description.set_parameter(name, *value)?;
        } else {
            let mut known: Vec<String> = file.parameters.keys().cloned().collect();
            known.extend(loaded.description.parameters.keys().cloned());
            return Err(Error::UnknownName {
                kind: "parameter",
                name: name.clone(),
                known,
            });
        }
    }
    if let Some(o) = &file.model_options {
        loaded = apply_model_options(o, loaded)?;
    }
    if let Some(limits) = &file.limits {
        limits
            .overrides()
            .and_then(|o| o.apply(&mut loaded.description))
            .map_err(|e| invalid("[limits] (and --limits)", &e.to_string()))?;
    }
    let model = loaded.build()?;
    // expressions see the model's parameters and the scenario's (which win)
    let mut params = model.parameters().clone();
    params.extend(file.parameters.iter().map(|(k, v)| (k.clone(), *v)));
    Ok((model, params))
}

/// `model_options`: gravity, locked joints, coordinates, root joint, inertia policy.
fn apply_model_options(
    o: &ModelOptions,
    mut loaded: LoadedDescription,
) -> Result<LoadedDescription> {
    if let Some(g) = o.gravity {
        loaded.description = loaded.description.clone().gravity(g);
    }
    match o.coordinates.as_deref() {
        None => {}
        Some("joint") => loaded.description.coordinates = Some(CoordinatesDescription::joint()),
        Some("absolute") => {
            loaded.description.coordinates = Some(CoordinatesDescription::absolute())
        }
        Some(other) => {
            return Err(invalid(
                "model_options.coordinates",
                &format!("\"{other}\": expected joint or absolute"),
            ));
        }
    }
    if let (Some(kind @ ("free-flyer" | "planar")), Some(why)) =
        (o.root.as_deref(), loaded.description.root_joint_problem())
    {
        return Err(invalid("model_options.root", &format!("\"{kind}\": {why}")));
    }
    loaded.description = match o.root.as_deref() {
        None | Some("fixed") => loaded.description,
        Some("free-flyer") => loaded.description.floating_root(),
        Some("planar") => loaded.description.planar_root(),
        Some(other) => {
            return Err(invalid(
                "model_options.root",
                &format!("\"{other}\": expected fixed, free-flyer or planar"),
            ));
        }
    };
    // after the root joint, which may be locked
    for (j, v) in &o.lock {
        loaded.description = loaded.description.clone().lock_configuration(j, v.values());
    }
    loaded.description.inertia_policy = match o.inertias.as_deref() {
        None => loaded.description.inertia_policy,
        Some("keep") => InertiaPolicy::Keep,
        Some("strict") => InertiaPolicy::Strict,
        Some("project") => InertiaPolicy::Project,
        Some(other) => {
            return Err(invalid(
                "model_options.inertias",
                &format!("\"{other}\": expected keep, strict or project"),
            ));
        }
    };
    Ok(loaded)
}

type TaskParts = (
    Vec<Task>,
    Vec<TaskCommand>,
    Vec<crate::redundancy::hqp_tasks::InequalityTask>,
);

/// The `[[tasks]]`: the equality tasks with their commands (ẋ_d, target, gain), and the
/// inequality tasks of the HQP.
fn task_commands(
    file: &ScenarioFile,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<TaskParts> {
    let mut tasks = Vec::new();
    let mut commands = Vec::new();
    let mut inequalities = Vec::new();
    for tf in &file.tasks {
        if tf.kind.is_inequality() {
            inequalities.push(crate::io::scenario_hqp::inequality_from_file(
                tf, model, params, source,
            )?);
            continue;
        }
        let what = |field: &str| format!("task '{}' {field}", tf.name);
        let (task, dim) = super::scenario_features::task_from_file(tf, model, params, source)?;
        let velocity = match &tf.velocity {
            None => (0..dim)
                .map(|_| TimeExpr::new(&Scalar::Number(0.0), params, &what("velocity"), source))
                .collect::<Result<Vec<_>>>()?,
            Some(v) => {
                check_length(&what("velocity"), dim, v.len())?;
                v.iter()
                    .enumerate()
                    .map(|(i, s)| {
                        TimeExpr::new(s, params, &what(&format!("velocity[{i}]")), source)
                    })
                    .collect::<Result<Vec<_>>>()?
            }
        };
        let target = match &tf.target {
            None => None,
            Some(v) => Some(
                v.iter()
                    .enumerate()
                    .map(|(i, s)| TimeExpr::new(s, params, &what(&format!("target[{i}]")), source))
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let gain = match &tf.gain {
            None => 0.0,
            Some(g) => TimeExpr::new(g, params, &what("gain"), source)?.at(0.0)?,
        };
        if !(gain >= 0.0 && gain.is_finite()) {
            return Err(invalid(&what("gain"), &format!("{gain}: must be ≥ 0")));
        }
        let task = match &target {
            Some(t) => task.with_target(t.iter().map(|e| e.at(0.0)).collect::<Result<Vec<_>>>()?),
            None => task,
        };
        tasks.push(task);
        commands.push(TaskCommand {
            velocity,
            target,
            gain,
        });
    }
    Ok((tasks, commands, inequalities))
}

type SolverParts = (
    PrioritySettings,
    Option<crate::redundancy::sns::SnsVariant>,
    Option<crate::redundancy::hqp_tasks::HqpLayout>,
);

/// `[solver]`: the priority solver's settings, or SNS, or the HQP with its levels.
fn solver_settings(
    file: &ScenarioFile,
    model: &Model,
    hqp_levels: Vec<crate::redundancy::hqp_tasks::HqpLevel>,
    inequalities: Vec<crate::redundancy::hqp_tasks::InequalityTask>,
) -> Result<SolverParts> {
    let sf = file.solver.clone().unwrap_or_default();
    let mut settings = PrioritySettings::default();
    let mut sns = None;
    let mut hqp = None;
    if let Some(m) = &sf.method {
        if m == "hqp" {
            hqp = Some(crate::redundancy::hqp_tasks::HqpLayout {
                levels: hqp_levels,
                inequalities,
            });
        } else {
            (settings.method, sns) = parse_stack_method(m)?;
        }
    }
    if hqp.is_none() {
        if let Some(t) = file.tasks.iter().find(|t| t.kind.is_inequality()) {
            return Err(invalid(
                &format!("task '{}'", t.name),
                &format!(
                    "is an inequality task ({}): it needs [solver] method = \"hqp\" (the method is \"{}\")",
                    match &t.kind {
                        super::scenario_schema::TaskKindFile::Position(_) => "position with bounds",
                        k => k.type_name(),
                    },
                    sf.method.as_deref().unwrap_or("exact")
                ),
            ));
        }
    } else if sf.weights.is_some() {
        return Err(invalid(
            "solver.weights",
            "do not apply to method = \"hqp\" (its last level is the plain minimum-norm q̇)",
        ));
    }
    if let Some(x) = sf.rank_tolerance {
        settings.rank_tolerance = x;
    }
    if let Some(x) = sf.damping_threshold {
        settings.damping_threshold = x;
    }
    if let Some(x) = sf.max_damping {
        settings.max_damping = x;
    }
    settings.weights = sf.weights.clone();
    settings.validate(model.nv())?;
    Ok((settings, sns, hqp))
}

/// `[initial] q` (the neutral configuration when not given).
fn initial_q(
    file: &ScenarioFile,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<Vec<f64>> {
    Ok(match file.initial.as_ref().and_then(|i| i.q.as_ref()) {
        // the identity quaternions of multi-DoF joints (q = 0 on a Euclidean model)
        None => model.neutral(),
        Some(q) => {
            check_length("initial.q", model.nq(), q.len())?;
            q.iter()
                .enumerate()
                .map(|(i, s)| TimeExpr::new(s, params, &format!("initial.q[{i}]"), source)?.at(0.0))
                .collect::<Result<Vec<_>>>()?
        }
    })
}

/// Refuses a run whose `count` exceeds `max`, naming the section and what to change.
/// The most samples a simulation keeps in memory.
///
/// ```
/// use nullspace::io::scenario;
/// let (mut file, _) = scenario::read("builtin:ex2").unwrap();
/// let s = file.simulation.get_or_insert_with(Default::default);
/// (s.integrator, s.duration) = (Some("rk45".into()), Some(1e5)); // 1e7 samples of 10 ms
/// let err = scenario::build(file, "ex2", None, &[]).unwrap_err();
/// assert!(err.to_string().contains("raise sample_dt"), "{err}");
/// assert_eq!(scenario::MAX_SAMPLES, 1e6);
/// ```
pub const MAX_SAMPLES: f64 = 1e6;

pub(crate) fn check_run_length(
    section: &str,
    count: f64,
    max: f64,
    what: &str,
    fix: &str,
) -> Result<()> {
    if count > max {
        return Err(Error::InvalidArgument {
            what: section.to_string(),
            message: format!("{count:.3e} {what}, more than the {max:.0e} a run may take: {fix}"),
        });
    }
    Ok(())
}

/// `exact` or `damped`, the priority solver's inverses (`sns` and `osns`, the other
/// `[solver] method` names, are read by [`build`] into [`Scenario::sns`]).
///
/// # Errors
///
/// [`Error::InvalidArgument`] for any other text, listing the valid names.
///
/// # Examples
///
/// ```
/// use nullspace::{io::scenario::parse_method, redundancy::Method};
/// assert_eq!(parse_method("damped").unwrap(), Method::Damped);
/// assert!(parse_method("Exact").is_err());
/// ```
pub fn parse_method(m: &str) -> Result<Method> {
    match m {
        "exact" => Ok(Method::Exact),
        "damped" => Ok(Method::Damped),
        other => Err(invalid(
            "method",
            &format!(
                "\"{other}\": expected exact, damped, sns or osns, or hqp (the hierarchical QP)"
            ),
        )),
    }
}

/// `[solver] method`: `exact` or `damped` ([`parse_method`]), or `sns` / `osns` (the SNS
/// solvers, [`crate::redundancy::sns::SnsVariant`], with the exact method underneath).
///
/// # Errors
///
/// [`Error::InvalidArgument`] for any other name.
///
/// ```
/// use nullspace::{io::scenario::parse_stack_method, redundancy::{Method, sns::SnsVariant}};
/// assert_eq!(parse_stack_method("osns").unwrap(), (Method::Exact, Some(SnsVariant::Optimal)));
/// assert_eq!(parse_stack_method("damped").unwrap(), (Method::Damped, None));
/// assert!(parse_stack_method("qp").is_err());
/// ```
pub fn parse_stack_method(m: &str) -> Result<(Method, Option<crate::redundancy::sns::SnsVariant>)> {
    match m {
        "sns" | "osns" => Ok((
            Method::Exact,
            crate::redundancy::sns::SnsVariant::parse(m).ok(),
        )),
        other => parse_method(other)
            .map_err(|_| {
                invalid(
                    "method",
                    &format!("\"{other}\": expected exact, damped, sns or osns, or hqp (the hierarchical QP)"),
                )
            })
            .map(|m| (m, None)),
    }
}

/// Index of a generalized coordinate by name, or by `q1`, `q2`… (1-based).
///
/// # Errors
///
/// [`Error::UnknownName`] listing the names and aliases.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario::coordinate_index;
/// let ur5 = nullspace::builtin::load("ur5").unwrap();
/// assert_eq!(coordinate_index(&ur5, "elbow_joint").unwrap(), 2);
/// assert_eq!(coordinate_index(&ur5, "q3").unwrap(), 2);
/// assert!(coordinate_index(&ur5, "q7").is_err());
/// ```
pub fn coordinate_index(model: &Model, name: &str) -> Result<usize> {
    if let Some(i) = model.coordinate_names().iter().position(|n| n == name) {
        return Ok(i);
    }
    if let Some(k) = name.strip_prefix('q').and_then(|d| d.parse::<usize>().ok()) {
        if k >= 1 && k <= model.nq() {
            return Ok(k - 1);
        }
    }
    let mut known: Vec<String> = model.coordinate_names().to_vec();
    known.extend((1..=model.nq()).map(|k| format!("q{k}")));
    Err(Error::UnknownName {
        kind: "coordinate",
        name: name.to_string(),
        known,
    })
}

/// The value at t = 0 of a scenario number or expression (of the parameters and t).
pub(crate) fn number_at_zero(
    s: &Scalar,
    params: &BTreeMap<String, f64>,
    what: &str,
    source: &str,
) -> Result<f64> {
    TimeExpr::new(s, params, what, source)?.at(0.0)
}

/// The value of a scenario number or expression of the parameters (for the inequality
/// tasks, whose bounds are constant: an expression of `t` is refused).
pub(crate) fn scalar_at_zero(
    s: &Scalar,
    params: &BTreeMap<String, f64>,
    what: &str,
    source: &str,
) -> Result<f64> {
    let e = TimeExpr::new(s, params, what, source)?;
    match e.as_constant() {
        Some(_) => e.at(0.0),
        None => Err(invalid(
            what,
            "may not depend on t: the bounds of an inequality task are constant",
        )),
    }
}

/// The stack's levels (indices of the equality tasks) and the HQP levels (each the stack
/// level it holds, if any, and the inequality tasks) of `[stack] levels`, by name; default
/// one level per task in file order.
fn stack_levels(
    file: &ScenarioFile,
    tasks: &[Task],
    inequalities: &[crate::redundancy::hqp_tasks::InequalityTask],
) -> Result<(Vec<Vec<usize>>, Vec<crate::redundancy::hqp_tasks::HqpLevel>)> {
    let names: Vec<Vec<String>> = match &file.stack {
        None => file.tasks.iter().map(|t| vec![t.name.clone()]).collect(),
        Some(s) => s.levels.clone(),
    };
    let (mut levels, mut hqp) = (Vec::new(), Vec::new());
    for level in &names {
        let (mut eq, mut ineq) = (Vec::new(), Vec::new());
        for name in level {
            if let Some(i) = tasks.iter().position(|t| &t.name == name) {
                eq.push(i);
            } else if let Some(i) = inequalities.iter().position(|t| &t.name == name) {
                ineq.push(i);
            } else {
                return Err(Error::UnknownName {
                    kind: "task",
                    name: name.clone(),
                    known: file.tasks.iter().map(|t| t.name.clone()).collect(),
                });
            }
        }
        let equality = (!eq.is_empty()).then_some(levels.len());
        // without inequality tasks an empty level goes to Stack::new, which refuses it
        if !eq.is_empty() || inequalities.is_empty() {
            levels.push(eq);
        }
        hqp.push(crate::redundancy::hqp_tasks::HqpLevel {
            equality,
            inequalities: ineq,
        });
    }
    for (i, t) in inequalities.iter().enumerate() {
        let n = hqp
            .iter()
            .flat_map(|l| &l.inequalities)
            .filter(|&&j| j == i)
            .count();
        if n != 1 {
            return Err(invalid(
                "stack.levels",
                &format!(
                    "inequality task '{}' must be in exactly one level (it is in {n})",
                    t.name
                ),
            ));
        }
    }
    Ok((levels, hqp))
}

pub(crate) fn read_input_csv(path: &std::path::Path, nv: usize) -> Result<Vec<(f64, Vec<f64>)>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let nums: std::result::Result<Vec<f64>, _> =
            cells.iter().map(|c| c.parse::<f64>()).collect();
        let nums = match nums {
            Ok(n) => n,
            Err(_) if rows.is_empty() && i == 0 => continue, // a header
            Err(_) => {
                return Err(Error::Parse {
                    location: Location {
                        source: path.display().to_string(),
                        line: Some(i + 1),
                        column: None,
                    },
                    message: "expected numbers t, u1, …".into(),
                });
            }
        };
        if nums.len() != nv + 1 || nums.iter().any(|x| !x.is_finite()) {
            return Err(Error::Parse {
                location: Location {
                    source: path.display().to_string(),
                    line: Some(i + 1),
                    column: None,
                },
                message: format!(
                    "expected {} finite numbers (t and {nv} inputs), got {}",
                    nv + 1,
                    nums.len()
                ),
            });
        }
        rows.push((nums[0], nums[1..].to_vec()));
    }
    if rows.is_empty() {
        return Err(Error::Parse {
            location: Location::source(path.display().to_string()),
            message: "no rows".into(),
        });
    }
    if rows.windows(2).any(|w| w[1].0 <= w[0].0) {
        return Err(Error::Parse {
            location: Location::source(path.display().to_string()),
            message: "times must increase".into(),
        });
    }
    Ok(rows)
}
