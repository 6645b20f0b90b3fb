//! The options of every command that takes a SCENARIO.

use anyhow::{Context, anyhow};
use nullspace::io::scenario::{self, Scenario};

/// SCENARIO and its parameter overrides.
#[derive(clap::Args, Debug, Clone)]
pub struct ScenarioArgs {
    /// A scenario file (TOML, see docs/scenario-format.md) or builtin:ex1.
    #[arg(value_name = "SCENARIO")]
    pub scenario: String,
    /// Set a scenario (or model) parameter. Repeat for several.
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub param: Vec<String>,
}

/// Parses `v1,v2,...` into numbers.
pub fn parse_list(what: &str, text: &str) -> anyhow::Result<Vec<f64>> {
    let items: Vec<&str> = text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if items.is_empty() {
        return Err(anyhow!("{what} '{text}': the list is empty"));
    }
    items
        .iter()
        .map(|s| {
            let v: f64 = s
                .parse()
                .map_err(|_| anyhow!("{what}: '{s}' is not a number"))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(anyhow!("{what}: '{s}' is not finite"))
            }
        })
        .collect()
}

impl ScenarioArgs {
    /// The `--param` overrides, parsed.
    pub fn overrides(&self) -> anyhow::Result<Vec<(String, f64)>> {
        let mut overrides = Vec::new();
        for p in &self.param {
            let (name, value) = p
                .split_once('=')
                .ok_or_else(|| anyhow!("--param '{p}': expected NAME=VALUE"))?;
            let v = parse_list(&format!("--param {name}"), value)?;
            if v.len() != 1 {
                return Err(anyhow!("--param {name}: expected one number"));
            }
            overrides.push((name.trim().to_string(), v[0]));
        }
        Ok(overrides)
    }

    /// Loads the scenario with the overrides.
    pub fn load(&self) -> anyhow::Result<Scenario> {
        self.load_with(&SimulationArgs::default(), false)
    }

    /// Loads the scenario with the overrides and the simulation settings of the command line
    /// (they replace the scenario's `[simulation]` values, and are checked as those are);
    /// with `clik`, `--duration` and `--dt` also replace the `[clik]` run's.
    pub fn load_with(&self, simulation: &SimulationArgs, clik: bool) -> anyhow::Result<Scenario> {
        let overrides = self.overrides()?;
        let context = || format!("scenario {}", self.scenario);
        let (mut file, base) = scenario::read(&self.scenario).with_context(context)?;
        simulation.apply(&mut file);
        if clik {
            simulation.apply_to_clik(&mut file);
        }
        scenario::build(file, &self.scenario, base.as_deref(), &overrides).with_context(context)
    }
}

/// Simulation settings that override the scenario's `[simulation]` section.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct SimulationArgs {
    /// Simulated duration, s (replaces the scenario's `duration`).
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f64>,
    /// Integrator step (rk4, symplectic_euler) or initial step (rk45), s.
    #[arg(long, value_name = "SECONDS")]
    pub dt: Option<f64>,
    /// Integrator: rk4, symplectic_euler or rk45.
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<String>,
    /// Constrained dynamics by `kkt` or `projection` (the exam's formula).
    #[arg(long, value_name = "NAME")]
    pub method: Option<String>,
    /// Project the state onto the constraints after each step: true or false.
    #[arg(long, value_name = "BOOL")]
    pub project: Option<bool>,
    /// The most integrator steps the run may take (rk45: accepted + rejected). Without it, a
    /// run estimated at more than a minute (steps × the cost of a step, measured first) is
    /// refused, and rk45 stops after a minute's worth of steps.
    #[arg(long, value_name = "N")]
    pub max_steps: Option<f64>,
}

impl SimulationArgs {
    /// Writes `--duration` and `--dt` into the scenario file's `[clik]` section (the
    /// kinematic run of a report).
    pub fn apply_to_clik(&self, file: &mut scenario::ScenarioFile) {
        if self.duration.is_none() && self.dt.is_none() {
            return;
        }
        let c = file.clik.get_or_insert_with(Default::default);
        if let Some(d) = self.duration {
            c.duration = Some(d);
        }
        if let Some(dt) = self.dt {
            c.dt = Some(dt);
        }
    }

    /// Writes the given settings into the scenario file's `[simulation]` section.
    pub fn apply(&self, file: &mut scenario::ScenarioFile) {
        let any = self.duration.is_some()
            || self.dt.is_some()
            || self.integrator.is_some()
            || self.method.is_some()
            || self.project.is_some()
            || self.max_steps.is_some();
        if !any {
            return;
        }
        let s = file.simulation.get_or_insert_with(Default::default);
        if let Some(d) = self.duration {
            s.duration = Some(d);
        }
        if let Some(dt) = self.dt {
            s.dt = Some(dt);
        }
        if let Some(i) = &self.integrator {
            s.integrator = Some(i.clone());
        }
        if let Some(m) = &self.method {
            s.method = Some(m.clone());
        }
        if let Some(p) = self.project {
            s.project = Some(p);
        }
        if let Some(m) = self.max_steps {
            s.max_steps = Some(m);
        }
    }
}
