//! `nullspace constrained SCENARIO --q ... --v ... --u ...`: the constrained dynamics of a
//! scenario at one state — B, c, A, Ȧ, Ȧq̇, the dynamically consistent pseudoinverse A_B^#,
//! the projection N, q̈ and λ (`B q̈ + c = u + Aᵀλ`), by the exam's projection formula (the
//! KKT solve is checked against it).

use crate::artifacts::constrained::{ConstrainedState, compute, to_json, to_text};
use crate::render::format::{WIDTH, fit};
use crate::scenario_args::{ScenarioArgs, parse_list_with};
use crate::{Failure, Outcome, emit};
use nullspace::io::scenario::Scenario;

/// Arguments of `constrained`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace constrained builtin:ex2 --q 0.3,0.8374 --v 0.2,0.0518 --u 0.05,-0.3\n  nullspace constrained builtin:ex2 --param k=1.0 --json"
)]
pub struct Args {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Configuration (default: the scenario's initial q).
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    q: Option<String>,
    /// Velocity (default: the scenario's initial v).
    #[arg(long, value_name = "V1,V2,...", allow_hyphen_values = true)]
    v: Option<String>,
    /// Input u (default: the scenario's input at t = 0).
    #[arg(long, value_name = "U1,U2,...", allow_hyphen_values = true)]
    u: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Outcome {
    let result = (|| -> anyhow::Result<(Scenario, ConstrainedState)> {
        let sc = args.scenario.load()?;
        let q = match &args.q {
            Some(t) => parse_list_with("--q", t, &sc.parameters)?,
            None => sc.initial_q.clone(),
        };
        let v = match &args.v {
            Some(t) => parse_list_with("--v", t, &sc.parameters)?,
            None => sc.initial_v.clone(),
        };
        let u = match &args.u {
            Some(t) => parse_list_with("--u", t, &sc.parameters)?,
            None => {
                let mut u = vec![0.0; sc.model.nv()];
                if u.len() == q.len() && u.len() == v.len() {
                    sc.input.evaluate(0.0, &q, &v, &mut u)?;
                }
                u
            }
        };
        for (option, values) in [("--q", &q), ("--v", &v), ("--u", &u)] {
            crate::model_args::check_length(option, values, &sc.model)?;
        }
        let state = compute(&sc, &q, &v, &u)?;
        Ok((sc, state))
    })();
    let (sc, st) = result.map_err(Failure::input)?;
    if args.json {
        let v = to_json(&sc, &st);
        let text = serde_json::to_string_pretty(&v).map_err(Failure::output)?;
        emit(&(text + "\n"))
    } else {
        emit(&fit(&to_text(&sc, &st), WIDTH))
    }
}
