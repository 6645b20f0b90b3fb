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
    #[command(flatten)]
    pub options: crate::model_args::ModelOptionArgs,
}

/// Splits a list at its top-level commas (not those inside parentheses: `atan2(1, 2)`).
fn split_top_level(text: &str) -> Vec<&str> {
    let mut items = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in text.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&text[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.push(&text[start..]);
    items
}

/// Evaluates one number of the command line: a number or an expression as the TOML files
/// accept them (`pi/6`, `-2*pi/3`, `sqrt(2)/2`), with the given parameters.
pub fn parse_value(
    what: &str,
    text: &str,
    params: &std::collections::BTreeMap<String, f64>,
) -> anyhow::Result<f64> {
    let s = text.trim();
    if let Ok(v) = s.parse::<f64>() {
        return if v.is_finite() {
            Ok(v)
        } else {
            Err(anyhow!("{what}: '{s}' is not finite"))
        };
    }
    let e = nullspace::expr::Expr::parse(s)
        .map_err(|e| anyhow!("{what}: '{s}' is not a number, nor an expression ({e})"))?;
    e.eval(params)
        .map_err(|e| anyhow!("{what}: '{s}' is not a number ({e})"))
}

/// A clap value parser for one number of a comma-separated option: spaces allowed, and the
/// expressions of constants the TOML files accept (`pi/6`).
pub fn number_arg(text: &str) -> Result<f64, String> {
    parse_value("value", text, &Default::default()).map_err(|e| e.to_string())
}

/// Parses `v1,v2,...` (numbers or expressions such as `pi/6`, spaces allowed) with the given
/// parameters.
pub fn parse_list_with(
    what: &str,
    text: &str,
    params: &std::collections::BTreeMap<String, f64>,
) -> anyhow::Result<Vec<f64>> {
    let items: Vec<&str> = split_top_level(text)
        .into_iter()
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if items.is_empty() {
        return Err(anyhow!("{what} '{text}': the list is empty"));
    }
    items.iter().map(|s| parse_value(what, s, params)).collect()
}

/// Parses `v1,v2,...` into numbers (or expressions of constants: `pi/6`).
pub fn parse_list(what: &str, text: &str) -> anyhow::Result<Vec<f64>> {
    parse_list_with(what, text, &Default::default())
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
        simulation.apply(&mut file)?;
        if clik {
            simulation.apply_to_clik(&mut file);
        }
        self.apply_model_options(&mut file)?;
        let sc = scenario::build(file, &self.scenario, base.as_deref(), &overrides)
            .with_context(context)?;
        crate::artifacts::runs::warn_locks(sc.model.description());
        Ok(sc)
    }

    /// Writes `--gravity`, `--lock` and `--coordinates` into the file's `[model_options]`,
    /// and `--limits` after the file's `[limits]`.
    pub fn apply_model_options(&self, file: &mut scenario::ScenarioFile) -> anyhow::Result<()> {
        let options = &self.options;
        if options.gravity.is_none()
            && options.lock.is_empty()
            && options.coordinates.is_none()
            && !options.strict
            && !options.fix_inertias
            && options.limits.is_empty()
        {
            return Ok(());
        }
        let limits = crate::model_args::parse_limits(&options.limits)?;
        if !limits.is_empty() {
            file.limits
                .get_or_insert_with(Default::default)
                .extra
                .extend(limits);
        }
        let o = file.model_options.get_or_insert_with(Default::default);
        if let Some(g) = &options.gravity {
            o.gravity = Some(crate::model_args::parse_gravity(g)?);
        }
        for (name, value) in crate::model_args::parse_locks(&options.lock)? {
            o.lock.insert(name, value);
        }
        if let Some(c) = &options.coordinates {
            o.coordinates = Some(c.clone());
        }
        if options.strict {
            o.inertias = Some("strict".into());
        } else if options.fix_inertias {
            o.inertias = Some("project".into());
        }
        Ok(())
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
    /// Constrained dynamics by `kkt` or `projection` (the exam's formula); only for a
    /// scenario with [[constraints]].
    #[arg(long = "constraint-method", value_name = "kkt|projection")]
    pub constraint_method: Option<String>,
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

    /// Writes the given settings into the scenario file's `[simulation]` section; a setting
    /// that does not apply to the scenario is an error (`--constraint-method` or `--project`
    /// without constraints; `--integrator` on a scenario without dynamics).
    pub fn apply(&self, file: &mut scenario::ScenarioFile) -> anyhow::Result<()> {
        let any = self.duration.is_some()
            || self.dt.is_some()
            || self.integrator.is_some()
            || self.constraint_method.is_some()
            || self.project.is_some()
            || self.max_steps.is_some();
        if !any {
            return Ok(());
        }
        if file.constraints.is_empty() {
            for (flag, given) in [
                ("--constraint-method", self.constraint_method.is_some()),
                ("--project", self.project.is_some()),
            ] {
                if given {
                    anyhow::bail!(
                        "{flag}: scenario '{}' has no [[constraints]], so there is nothing for it to do",
                        file.name
                    );
                }
            }
        }
        let dynamic = !file.constraints.is_empty() || file.input.is_some();
        if !dynamic && self.integrator.is_some() {
            anyhow::bail!(
                "--integrator: scenario '{}' has no [[constraints]] or [input]: no simulation is run (its CLIK run integrates q ← q + Δt q̇)",
                file.name
            );
        }
        if !dynamic {
            return Ok(());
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
        if let Some(m) = &self.constraint_method {
            s.method = Some(m.clone());
        }
        if let Some(p) = self.project {
            s.project = Some(p);
        }
        if let Some(m) = self.max_steps {
            s.max_steps = Some(m);
        }
        Ok(())
    }
}
