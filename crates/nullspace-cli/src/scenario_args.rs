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
        let overrides = self.overrides()?;
        scenario::load(&self.scenario, &overrides)
            .with_context(|| format!("scenario {}", self.scenario))
    }
}
