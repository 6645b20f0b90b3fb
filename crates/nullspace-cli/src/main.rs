//! `nullspace`: the command-line tool. Arguments are parsed (clap), turned into a validated
//! configuration, then passed to library calls; reports are built in memory and written
//! only when complete, so a failure never leaves half an output behind.
//!
//! Exit codes: 0 success, 2 bad input (unreadable or invalid model, unknown name, wrong
//! length, NaN, infeasible initial state, …), 1 an I/O failure writing the output, 3 a
//! run that did not reach its end as asked: a simulation that diverged (its trajectory up to
//! there is written), or a CLIK run of `report` that diverged or ended with a task error
//! above its tolerance (`[clik] tolerance`, `--tolerance`).
//!
//! Layout: [`commands`] (one thin module per subcommand: arguments → library → artifacts; no
//! command imports another), [`artifacts`] (the report data the commands and the demo share,
//! and their CSV/JSON/text forms), [`render`] (text formatting, SVG plots, the HTML page and
//! its sections; the page's JavaScript and CSS in `render/assets/`, `include_str!`), [`demo`]
//! (the exam's exercises for `nullspace demo`).

mod artifacts;
mod commands;
mod demo;
mod model_args;
mod render;
mod scenario_args;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Kinematics, singularities, task priority and dynamics of redundant robot manipulators.
#[derive(Parser)]
#[command(name = "nullspace", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The exam's robots end to end, on built-in models (no files needed).
    Demo(commands::demo::Args),
    /// Joints, frames, degrees of freedom, masses, limits and the tree of a model.
    Info(commands::info::Args),
    /// Placements, Jacobians and drifts for states read as JSON Lines (the machine
    /// interface).
    Eval(commands::eval::Args),
    /// The dynamic model at one state: B, c, C, g, τ (with --a) or q̈ (with --tau), energies.
    Dynamics(commands::dynamics::Args),
    /// Median time per call of the kinematics and dynamics kernels, in the format of the Pinocchio
    /// harness (`<model> <dof> <algorithm> <median_ns>`).
    Bench(commands::bench::Args),
    /// Singularity analysis of a scenario's task stack at one configuration, and the
    /// task-priority joint velocity (the exam's eq. (4) by default).
    Analyze(commands::analyze::Args),
    /// Maps the task-singular and algorithmic-singular loci over a 2-D slice of
    /// configuration space (SVG and CSV).
    Singularities(commands::singularities::Args),
    /// The constrained dynamics of a scenario at one state: B, c, A, Ȧ, A_B^#, the projection,
    /// q̈ and λ.
    Constrained(commands::constrained::Args),
    /// Simulates a scenario's dynamics (with its constraints): trajectory CSV, summary and
    /// plots.
    Simulate(commands::simulate::Args),
    /// A self-contained HTML report of a scenario (plots, robot animation) and its CSVs.
    Report(commands::report::Args),
    /// Closed-form expressions of a scenario (task Jacobians, det J_E, B, c, g, A, Ȧ, A_B#),
    /// simplified and checked, as text, LaTeX, Rust or Python.
    Derive(commands::derive::Args),
    /// Writes a model (URDF, TOML or built-in) in our TOML format, with every override
    /// (--param, --lock, --gravity, --coordinates) applied.
    Convert(commands::convert::Args),
    /// Raw redundancy problems under joint velocity bounds (SNS), JSON Lines in and out;
    /// reads the sns_ik harness's problem lines.
    Solve(commands::solve::Args),
    /// Position-level IK to a frame position or pose inside the joint limits: prints q*.
    Ik(commands::ik::Args),
}

/// An error with the exit code it deserves.
pub struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl Failure {
    /// Bad input: exit code 2.
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: 2,
            error: error.into(),
        }
    }
    /// Failure to write output: exit code 1.
    pub fn output(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: 1,
            error: error.into(),
        }
    }
}

impl From<nullspace::Error> for Failure {
    fn from(e: nullspace::Error) -> Self {
        Failure::input(e)
    }
}

/// The outcome of a command.
pub type Outcome = Result<ExitCode, Failure>;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => commands::demo::run(a),
        Command::Info(a) => commands::info::run(a),
        Command::Eval(a) => commands::eval::run(a),
        Command::Dynamics(a) => commands::dynamics::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Convert(a) => commands::convert::run(a),
        Command::Derive(a) => commands::derive::run(a),
        Command::Analyze(a) => commands::analyze::run(a),
        Command::Constrained(a) => commands::constrained::run(a),
        Command::Simulate(a) => commands::simulate::run(a),
        Command::Report(a) => commands::report::run(a),
        Command::Singularities(a) => commands::singularities::run(a),
        Command::Solve(a) => commands::solve::run(a),
        Command::Ik(a) => commands::ik::run(a),
    };
    match result {
        Ok(code) => code,
        Err(f) => {
            // a closed pipe (`| head`) is not worth a message
            let broken_pipe = f
                .error
                .downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe);
            if !broken_pipe {
                eprintln!("error: {}", render::format::one_line(&f.error));
            }
            ExitCode::from(f.code)
        }
    }
}

/// Writes a file whole: to a temporary name first, then renamed, so that a failure never
/// leaves half a file that looks complete.
pub fn write_file(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    use anyhow::Context;
    let tmp = path.with_extension("partial");
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Writes a finished report to stdout in one go.
pub fn emit(text: &str) -> Outcome {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(Failure::output)?;
    Ok(ExitCode::SUCCESS)
}
