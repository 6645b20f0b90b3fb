//! `nullspace simulate SCENARIO [--out DIR]`: simulates the scenario's dynamics and writes
//! `trajectory.csv` (t, q, q̇, u, λ, Aᵀλ, h, A q̇, energy), `summary.json` and SVG plots of q, q̇,
//! λ, |h| (log scale) and the energy. A progress bar shows on a terminal.

use crate::artifacts::simulation::{bound_run_time, summary_json, summary_text, write_outputs};
use crate::render::format::{WIDTH, fit};
use crate::scenario_args::{ScenarioArgs, SimulationArgs};
use crate::{Failure, Outcome};
use indicatif::{ProgressBar, ProgressStyle};
use nullspace::io::scenario::Scenario;
use nullspace::sim::constrained::{SimOutcome, SimResult};
use serde_json::json;
use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `simulate`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace simulate builtin:ex2 --param k=1.0 --out ex2-sim\n  nullspace simulate builtin:ex2 --json\n  nullspace simulate builtin:ex2 --duration 10 --integrator rk45 --constraint-method kkt"
)]
pub struct Args {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    simulation: SimulationArgs,
    /// Output folder.
    #[arg(long, default_value = "nullspace-simulation")]
    out: PathBuf,
    /// Print the summary (as in summary.json) and the files written as JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Task-space control ([input] type = "task") ignores the model's joint limits (by
    /// default q̈ stays inside their acceleration box: SNS with [solver] method = "sns" or
    /// "osns", uniform scaling otherwise).
    #[arg(long)]
    no_limits: bool,
}

/// A scenario with tasks but neither `[input]` nor `[simulation]` describes a CLIK run, not a
/// simulation: simulating it would run the unforced dynamics and ignore the tasks.
fn refuse_kinematic(sc: &Scenario) -> anyhow::Result<()> {
    if sc.stack.is_some() && sc.file.input.is_none() && sc.file.simulation.is_none() {
        anyhow::bail!(
            "scenario '{}' has [[tasks]] but no [input] and no [simulation]: `simulate` runs a scenario's dynamics and would ignore its tasks (the unforced motion). Run its CLIK with `nullspace report {}`, or add `[input] type = \"task\"` (task-space control) and a [simulation] section",
            sc.file.name,
            sc.source
        );
    }
    if sc.stack.is_some() && sc.file.input.is_none() {
        eprintln!(
            "warning: scenario '{}' has [[tasks]] but no [input]: they are not used by the simulation (add `[input] type = \"task\"` for task-space control)",
            sc.file.name
        );
    }
    Ok(())
}

pub fn run(args: Args) -> Outcome {
    let result = (|| -> anyhow::Result<(Scenario, SimResult, Vec<PathBuf>)> {
        let mut sc = args.scenario.load_with(&args.simulation, false)?;
        if args.no_limits {
            sc.simulation.limits = false;
        }
        refuse_kinematic(&sc)?;
        bound_run_time(&mut sc)?;
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let duration = sc.simulation.duration;
        let r = nullspace::io::run::simulate(&sc, &mut |t| {
            bar.set_position((t / duration * 1000.0) as u64);
            bar.set_message(format!("t = {t:.3} s"));
        })?;
        bar.finish_and_clear();
        let files = write_outputs(&sc, &r, &args.out)?;
        Ok((sc, r, files))
    })();
    let (sc, r, files) = result.map_err(Failure::input)?;
    if args.json {
        let files: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
        let v = json!({ "summary": summary_json(&sc, &r), "files": files });
        let text = serde_json::to_string_pretty(&v).map_err(Failure::output)?;
        crate::emit(&(text + "\n"))?;
    } else {
        let mut text = fit(&summary_text(&r), WIDTH);
        for f in files {
            let _ = writeln!(text, "wrote {}", f.display());
        }
        crate::emit(&text)?;
    }
    Ok(match r.summary.outcome {
        SimOutcome::Completed => ExitCode::SUCCESS,
        SimOutcome::Diverged { .. } | SimOutcome::StepLimit { .. } => ExitCode::from(3),
    })
}
