//! `nullspace derive SCENARIO`: the closed-form expressions of a scenario — task functions
//! and Jacobians, det J_E, projected Jacobians, B, the Christoffel symbols, c, g, and for
//! each constraint h, A, Ȧ, A B⁻¹ Aᵀ and A_B# — as text, LaTeX, Rust, Python or JSON.
//! Every expression is checked against the numeric algorithms before it is printed.

use crate::artifacts::derivation::to_json;
use crate::scenario_args::ScenarioArgs;
use crate::{Failure, Outcome, emit, write_file};
use anyhow::anyhow;
use nullspace::symbolic;
use nullspace::symbolic::{Derivation, Options, What, output};
use std::time::Duration;

/// Arguments of `derive`.
#[derive(clap::Args)]
#[command(after_help = "Examples:
  nullspace derive builtin:ex2
  nullspace derive builtin:ex1 --what jacobians,det --numeric all
  nullspace derive builtin:ex2 --format latex --out ex2.tex
  nullspace derive builtin:ex2 --format rust --out rp_line.rs
  nullspace derive builtin:rp-line --what dynamics

A MODEL alone (URDF, TOML or builtin:NAME) instead of a SCENARIO gives its dynamics.

Budget: the derivation stops with a message (exit code 2) when it runs past --budget seconds
or an expression grows past --max-terms terms; ask for less with --what, or raise them.")]
pub struct Args {
    /// A scenario (or a model alone: URDF, TOML, builtin:NAME — then its dynamics).
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Which groups: jacobians, det, projected, dynamics, constraints (comma-separated), or all.
    #[arg(long, default_value = "all", value_name = "GROUPS")]
    what: String,
    /// Output: text (the exam's notation), latex, rust, python or json.
    #[arg(long, default_value = "text")]
    format: String,
    /// Replace these parameters by their values (comma-separated names, or all), e.g. the
    /// exam's unit lengths: --numeric l1,l2,l3.
    #[arg(long, value_name = "NAMES")]
    numeric: Option<String>,
    /// Time budget, seconds.
    #[arg(long, default_value_t = 20.0, value_name = "SECONDS")]
    budget: f64,
    /// Size budget: the most terms one expression may reach.
    #[arg(long = "max-terms", default_value_t = symbolic::poly::DEFAULT_MAX_TERMS, value_name = "N")]
    max_terms: usize,
    /// Random states of the numeric check.
    #[arg(long = "check-points", default_value_t = 5, value_name = "N")]
    check_points: usize,
    /// Write to this file instead of stdout.
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
}

/// Options from the command line.
pub fn options(
    what: &str,
    numeric: Option<&str>,
    budget: f64,
    max_terms: usize,
    check_points: usize,
) -> anyhow::Result<Options> {
    if !(budget.is_finite() && budget > 0.0) {
        return Err(anyhow!(
            "--budget {budget}: expected a positive number of seconds"
        ));
    }
    if max_terms == 0 {
        return Err(anyhow!("--max-terms: expected at least 1"));
    }
    Ok(Options {
        what: What::parse(what)?,
        budget: Duration::from_secs_f64(budget),
        max_terms,
        check_points,
        numeric_parameters: numeric
            .map(|s| {
                s.split(',')
                    .map(|x| x.trim().to_string())
                    .filter(|x| !x.is_empty())
                    .collect()
            })
            .unwrap_or_default(),
    })
}

/// A MODEL given where a SCENARIO is expected: a scenario with the model alone (no tasks,
/// no constraints), whose derivation is the dynamics. `None` when it is not a model either.
fn model_only(args: &ScenarioArgs) -> anyhow::Result<Option<nullspace::io::scenario::Scenario>> {
    if nullspace::io::load_model(&args.scenario).is_err() {
        return Ok(None);
    }
    // the model as the scenario will build it (locks change nv)
    let model = crate::model_args::ModelArgs {
        model: args.scenario.clone(),
        param: Vec::new(),
        options: args.options.clone(),
        root: None,
    }
    .load()?;
    let spec = if args.scenario.starts_with("builtin:") {
        args.scenario.clone()
    } else {
        std::fs::canonicalize(&args.scenario)?
            .to_string_lossy()
            .into_owned()
    };
    let zeros = vec!["0"; model.nv()].join(", ");
    let text = format!(
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"{}\"\nmodel = {spec:?}\n[input]\ntype = \"constant\"\nu = [{zeros}]\n",
        model.name()
    );
    let mut with_params = args.clone();
    with_params.scenario = spec.clone();
    let overrides = with_params.overrides()?;
    let mut file = nullspace::io::scenario::parse(&text, &args.scenario)?;
    args.apply_model_options(&mut file)?;
    Ok(Some(nullspace::io::scenario::build(
        file,
        &args.scenario,
        None,
        &overrides,
    )?))
}

pub fn run(args: Args) -> Outcome {
    let result = (|| -> anyhow::Result<String> {
        let format = args.format.as_str();
        if !["text", "latex", "rust", "python", "json"].contains(&format) {
            return Err(anyhow!(
                "--format {format}: expected text, latex, rust, python or json"
            ));
        }
        let sc = match args.scenario.load() {
            Ok(sc) => sc,
            Err(e) => match model_only(&args.scenario)? {
                Some(sc) => sc,
                None => return Err(e),
            },
        };
        let opts = options(
            &args.what,
            args.numeric.as_deref(),
            args.budget,
            args.max_terms,
            args.check_points,
        )?;
        let d = Derivation::new(&nullspace::io::derive_input::from_scenario(&sc), &opts)?;
        let header = format!(
            "Closed forms of scenario '{}' (model '{}'), nullspace {}",
            sc.file.name,
            sc.model.name(),
            env!("CARGO_PKG_VERSION")
        );
        Ok(match format {
            "latex" => format!("% {header}\n{}", output::latex(&d)),
            "rust" => output::rust(&d, &header),
            "python" => output::python(&d, &header),
            "json" => format!("{:#}\n", to_json(&d)),
            _ => format!(
                "{header}\n{}\nderived and checked in {:.0} ms\n",
                output::text(&d, 100),
                d.elapsed.as_secs_f64() * 1e3
            ),
        })
    })();
    let text = result.map_err(Failure::input)?;
    match &args.out {
        Some(path) => {
            write_file(path, &text).map_err(Failure::output)?;
            println!("wrote {}", path.display());
            Ok(std::process::ExitCode::SUCCESS)
        }
        None => emit(&text),
    }
}
