//! The non-task tables of a scenario, typed: `[input]` (one struct per input kind,
//! [`InputSpec`]), `[simulation]` (the integrator and its settings, [`integrator`]),
//! `[clik]` ([`clik_settings`]). Each table is read as written (`InputFile`,
//! `SimulationFile`, `ClikFile`: serde refuses unknown keys, naming them), then turned into
//! its typed spec, which refuses the keys that exist but do not apply to the chosen kind
//! (`kp` on a constant input, `rtol` on RK4), naming the table and the key; the build then
//! matches the spec exhaustively, so a new kind is a compile error until it is handled.

use super::scenario::{ClikFile, InputFile, InputStep, MAX_SAMPLES, SimulationFile};
use crate::model::Model;
use crate::model::description::Scalar;
use crate::redundancy::clik::{ClikSettings, DEFAULT_CLIK_TOLERANCE, MAX_CLIK_STEPS};
use crate::reference::TimeExpr;
use crate::sim::{Input, Integrator, SimulationSettings};
use crate::{Error, Result};
use std::collections::BTreeMap;

fn invalid(what: &str, message: &str) -> Error {
    Error::InvalidArgument {
        what: what.to_string(),
        message: message.to_string(),
    }
}

/// `[input] type = "constant"`: u, one value per velocity coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantInput {
    /// u (nv).
    pub u: Vec<Scalar>,
}

/// `[input] type = "piecewise"`: u from each step's t on.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseInput {
    /// The steps, times increasing.
    pub steps: Vec<InputStep>,
}

/// `[input] type = "csv"`: samples t, u1, …, un read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvInput {
    /// The file, relative to the scenario.
    pub file: String,
}

/// `[input] type = "pd"`: u = kp (q_d − q) + kd (v_d − v) (+ g(q)).
#[derive(Debug, Clone, PartialEq)]
pub struct PdInput {
    /// Stiffness gains (nv).
    pub kp: Vec<Scalar>,
    /// Damping gains (nv).
    pub kd: Vec<Scalar>,
    /// Target configuration.
    pub q: Vec<Scalar>,
    /// Target velocity (default 0).
    pub v: Option<Vec<Scalar>>,
    /// Add g(q).
    pub gravity_compensation: bool,
}

/// The `[input]` table, typed by its `type`.
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario::InputFile;
/// use nullspace::io::scenario_tables::InputSpec;
/// let file: InputFile = toml::from_str("type = \"pd\"\nkp = [1.0]\nkd = [0.5]\nq = [0.2]").unwrap();
/// assert!(matches!(InputSpec::from_file(&file).unwrap(), InputSpec::Pd(p) if p.kp.len() == 1));
/// let stray: InputFile = toml::from_str("type = \"constant\"\nu = [0.0]\nkp = [1.0]").unwrap();
/// let err = InputSpec::from_file(&stray).unwrap_err().to_string();
/// assert!(err.contains("input.kp") && err.contains("does not apply to type = \"constant\""), "{err}");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum InputSpec {
    /// u constant.
    Constant(ConstantInput),
    /// Zero-order hold.
    Piecewise(PiecewiseInput),
    /// Linear interpolation of samples from a file.
    Csv(CsvInput),
    /// A PD law.
    Pd(PdInput),
    /// Task-space control by the scenario's stack.
    Task,
}

impl InputSpec {
    /// The spec of a table as written: its `type` (default `constant`) and the keys of that
    /// kind.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] naming `input.type` for an unknown kind, or `input.KEY`
    /// for a key of another kind (with the kind's keys).
    ///
    /// ```
    /// use nullspace::io::scenario::InputFile;
    /// use nullspace::io::scenario_tables::InputSpec;
    /// let task: InputFile = toml::from_str("type = \"task\"").unwrap();
    /// assert_eq!(InputSpec::from_file(&task).unwrap(), InputSpec::Task);
    /// let odd: InputFile = toml::from_str("type = \"ramp\"").unwrap();
    /// assert!(InputSpec::from_file(&odd).unwrap_err().to_string().contains("expected constant, piecewise, csv, pd or task"));
    /// ```
    pub fn from_file(i: &InputFile) -> Result<Self> {
        let kind = i.kind.as_deref().unwrap_or("constant");
        let allowed: &[&str] = match kind {
            "constant" => &["u"],
            "piecewise" => &["steps"],
            "csv" => &["file"],
            "pd" => &["kp", "kd", "q", "v", "gravity_compensation"],
            "task" => &[],
            other => {
                return Err(invalid(
                    "input.type",
                    &format!("\"{other}\": expected constant, piecewise, csv, pd or task"),
                ));
            }
        };
        let present = [
            ("u", i.u.is_some()),
            ("steps", !i.steps.is_empty()),
            ("file", i.file.is_some()),
            ("kp", i.kp.is_some()),
            ("kd", i.kd.is_some()),
            ("q", i.q.is_some()),
            ("v", i.v.is_some()),
            ("gravity_compensation", i.gravity_compensation.is_some()),
        ];
        if let Some((key, _)) = present
            .iter()
            .find(|(k, given)| *given && !allowed.contains(k))
        {
            return Err(invalid(
                &format!("input.{key}"),
                &format!(
                    "does not apply to type = \"{kind}\" (its keys: {})",
                    if allowed.is_empty() {
                        "none".to_string()
                    } else {
                        allowed.join(", ")
                    }
                ),
            ));
        }
        Ok(match kind {
            "piecewise" => InputSpec::Piecewise(PiecewiseInput {
                steps: i.steps.clone(),
            }),
            "csv" => InputSpec::Csv(CsvInput {
                file: i
                    .file
                    .clone()
                    .ok_or_else(|| invalid("input.file", "a csv input needs a file"))?,
            }),
            "pd" => InputSpec::Pd(PdInput {
                kp: i.kp.clone().unwrap_or_default(),
                kd: i.kd.clone().unwrap_or_default(),
                q: i.q.clone().unwrap_or_default(),
                v: i.v.clone(),
                gravity_compensation: i.gravity_compensation.unwrap_or(false),
            }),
            "task" => InputSpec::Task,
            _ => InputSpec::Constant(ConstantInput {
                u: i.u.clone().unwrap_or_default(),
            }),
        })
    }
}

/// The values of a list of scenario scalars at t = 0 (`what[i]` in messages).
pub(crate) fn scalars(
    v: &[Scalar],
    what: &str,
    params: &BTreeMap<String, f64>,
    source: &str,
) -> Result<Vec<f64>> {
    v.iter()
        .enumerate()
        .map(|(i, s)| TimeExpr::new(s, params, &format!("{what}[{i}]"), source)?.at(0.0))
        .collect()
}

/// `v` when it has `n` entries.
pub(crate) fn sized(v: Vec<f64>, what: &str, n: usize) -> Result<Vec<f64>> {
    crate::error::check_length(what, n, v.len())?;
    Ok(v)
}

/// The input law of the `[input]` table (zero torques without one).
pub(crate) fn input_law(
    file: Option<&InputFile>,
    model: &Model,
    params: &BTreeMap<String, f64>,
    source: &str,
    base: Option<&std::path::Path>,
    has_stack: bool,
) -> Result<Input> {
    let nv = model.nv();
    let values = |v: &[Scalar], what: &str| sized(scalars(v, what, params, source)?, what, nv);
    let Some(file) = file else {
        return Ok(Input::Constant(vec![0.0; nv]));
    };
    Ok(match InputSpec::from_file(file)? {
        InputSpec::Constant(c) => Input::Constant(values(&c.u, "input.u")?),
        InputSpec::Piecewise(p) => {
            if p.steps.is_empty() {
                return Err(invalid(
                    "input.steps",
                    "a piecewise input needs at least one step",
                ));
            }
            let mut steps = Vec::new();
            for (k, st) in p.steps.iter().enumerate() {
                steps.push((st.t, values(&st.u, &format!("input.steps[{k}].u"))?));
            }
            if steps.windows(2).any(|w| w[1].0 <= w[0].0) {
                return Err(invalid("input.steps", "times must increase"));
            }
            Input::Piecewise(steps)
        }
        InputSpec::Csv(c) => {
            let path = match base {
                Some(b) if !std::path::Path::new(&c.file).is_absolute() => b.join(&c.file),
                _ => std::path::PathBuf::from(&c.file),
            };
            Input::Table(super::scenario::read_input_csv(&path, nv)?)
        }
        InputSpec::Pd(pd) => {
            // nq entries: a multi-DoF joint's target is a configuration (q_d ⊖ q)
            let q = sized(
                scalars(&pd.q, "input.q", params, source)?,
                "input.q",
                model.nq(),
            )?;
            model
                .check_configuration(&q)
                .map_err(|e| invalid("input.q", &e.to_string()))?;
            Input::Pd {
                kp: values(&pd.kp, "input.kp")?,
                kd: values(&pd.kd, "input.kd")?,
                q,
                v: match &pd.v {
                    Some(v) => values(v, "input.v")?,
                    None => vec![0.0; nv],
                },
                gravity_compensation: pd.gravity_compensation,
            }
        }
        InputSpec::Task => {
            if !has_stack {
                return Err(invalid("input.type", "\"task\" needs [[tasks]]"));
            }
            Input::TaskSpace
        }
    })
}

/// The integrator of a `[simulation]` table: `rk4` (default), `symplectic_euler` or `rk45`
/// with its tolerances.
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming `simulation.integrator` for an unknown one, or
/// `simulation.rtol` / `simulation.atol` given to a fixed-step integrator.
///
/// ```
/// use nullspace::io::{scenario::SimulationFile, scenario_tables::integrator};
/// use nullspace::sim::Integrator;
/// let rk45: SimulationFile = toml::from_str("integrator = \"rk45\"\nrtol = 1e-6").unwrap();
/// assert_eq!(integrator(&rk45).unwrap(), Integrator::Rk45 { rtol: 1e-6, atol: 1e-10 });
/// let rk4: SimulationFile = toml::from_str("integrator = \"rk4\"\natol = 1e-9").unwrap();
/// let err = integrator(&rk4).unwrap_err().to_string();
/// assert!(err.contains("simulation.atol") && err.contains("rk45"), "{err}");
/// ```
pub fn integrator(sf: &SimulationFile) -> Result<Integrator> {
    let kind = sf.integrator.as_deref().unwrap_or("rk4");
    let fixed = match kind {
        "rk4" => Integrator::Rk4,
        "symplectic_euler" => Integrator::SymplecticEuler,
        "rk45" => {
            return Ok(Integrator::Rk45 {
                rtol: sf.rtol.unwrap_or(1e-8),
                atol: sf.atol.unwrap_or(1e-10),
            });
        }
        other => {
            return Err(invalid(
                "simulation.integrator",
                &format!("\"{other}\": expected rk4, symplectic_euler or rk45"),
            ));
        }
    };
    for (key, given) in [("rtol", sf.rtol.is_some()), ("atol", sf.atol.is_some())] {
        if given {
            return Err(invalid(
                &format!("simulation.{key}"),
                &format!(
                    "does not apply to integrator = \"{kind}\" (a fixed step; tolerances are for integrator = \"rk45\")"
                ),
            ));
        }
    }
    Ok(fixed)
}

/// The `[simulation]` table, checked, with its defaults
/// ([`SimulationSettings::default`]).
pub(crate) fn simulation_settings(sf: &SimulationFile) -> Result<SimulationSettings> {
    let defaults = SimulationSettings::default();
    let simulation = SimulationSettings {
        integrator: integrator(sf)?,
        dt: sf.dt.unwrap_or(defaults.dt),
        duration: sf.duration.unwrap_or(defaults.duration),
        baumgarte: sf.baumgarte.as_ref().map(|b| (b.alpha, b.beta)),
        project: sf.project.unwrap_or(defaults.project),
        projection_method: match sf.method.as_deref().unwrap_or("kkt") {
            "kkt" => false,
            "projection" => true,
            other => {
                return Err(invalid(
                    "simulation.method",
                    &format!("\"{other}\": expected kkt or projection"),
                ));
            }
        },
        sample_dt: sf.sample_dt.unwrap_or(defaults.sample_dt),
        max_constraint_error: sf
            .max_constraint_error
            .unwrap_or(defaults.max_constraint_error),
        friction: sf.friction.unwrap_or(defaults.friction),
        max_steps: sf.max_steps,
        limits: sf.limits.unwrap_or(defaults.limits),
    };
    check_simulation(&simulation)?;
    Ok(simulation)
}

/// Positive steps and tolerances, a run that fits in time and memory.
fn check_simulation(simulation: &SimulationSettings) -> Result<()> {
    if let Some(m) = simulation.max_steps {
        if !(m >= 1.0 && m.is_finite()) {
            return Err(invalid(
                "simulation.max_steps",
                &format!("{m}: must be a number of steps, at least 1"),
            ));
        }
    }
    for (name, v) in [
        ("simulation.dt", simulation.dt),
        ("simulation.duration", simulation.duration),
        ("simulation.sample_dt", simulation.sample_dt),
        (
            "simulation.max_constraint_error",
            simulation.max_constraint_error,
        ),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(invalid(name, &format!("{v}: must be a positive number")));
        }
    }
    if !matches!(simulation.integrator, Integrator::Rk45 { .. }) {
        super::scenario::check_run_length(
            "simulation",
            simulation.duration / simulation.dt,
            simulation.step_limit(),
            "steps (duration / dt)",
            "shorten the duration or raise dt (or use rk45, which adapts its step), or raise max_steps (--max-steps)",
        )?;
    }
    super::scenario::check_run_length(
        "simulation",
        simulation.duration / simulation.sample_dt,
        MAX_SAMPLES,
        "samples kept in memory (duration / sample_dt)",
        "shorten the duration or raise sample_dt",
    )?;
    if let Integrator::Rk45 { rtol, atol } = simulation.integrator {
        if !(rtol > 0.0 && atol > 0.0) {
            return Err(invalid("simulation.rtol/atol", "must be positive"));
        }
        let min = crate::sim::Tolerances::MIN_RTOL;
        if rtol < min {
            return Err(invalid(
                "simulation.rtol",
                &format!(
                    "{rtol:e}: below {min:e}, a relative error double precision cannot resolve"
                ),
            ));
        }
    }
    if let Some((a, b)) = simulation.baumgarte {
        if !(a >= 0.0 && b >= 0.0 && a.is_finite() && b.is_finite()) {
            return Err(invalid(
                "simulation.baumgarte",
                "alpha and beta must be ≥ 0",
            ));
        }
    }
    Ok(())
}

/// The `[clik]` table, checked: Δt (default 1 ms), duration (1 s), divergence speed
/// (1000 rad/s), tolerance ([`DEFAULT_CLIK_TOLERANCE`]), limits (on).
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming `clik.KEY` for a value that is not a positive number;
/// a run longer than [`MAX_CLIK_STEPS`].
///
/// ```
/// use nullspace::io::{scenario::ClikFile, scenario_tables::clik_settings};
/// let c: ClikFile = toml::from_str("dt = 0.01\nduration = 2.0").unwrap();
/// let s = clik_settings(&c).unwrap();
/// assert_eq!((s.dt, s.duration, s.tolerance, s.limits), (0.01, 2.0, 1e-3, true));
/// let bad: ClikFile = toml::from_str("dt = -1.0").unwrap();
/// assert!(clik_settings(&bad).unwrap_err().to_string().contains("clik.dt"));
/// ```
pub fn clik_settings(c: &ClikFile) -> Result<ClikSettings> {
    let settings = ClikSettings {
        dt: c.dt.unwrap_or(1e-3),
        duration: c.duration.unwrap_or(1.0),
        max_joint_speed: c.max_joint_speed.unwrap_or(1e3),
        tolerance: c.tolerance.unwrap_or(DEFAULT_CLIK_TOLERANCE),
        limits: c.limits.unwrap_or(true),
    };
    for (name, v) in [
        ("clik.dt", settings.dt),
        ("clik.duration", settings.duration),
        ("clik.max_joint_speed", settings.max_joint_speed),
        ("clik.tolerance", settings.tolerance),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(invalid(name, &format!("{v}: must be a positive number")));
        }
    }
    super::scenario::check_run_length(
        "clik",
        settings.duration / settings.dt,
        MAX_CLIK_STEPS,
        "steps (duration / dt)",
        "shorten the duration or raise dt",
    )?;
    Ok(settings)
}
