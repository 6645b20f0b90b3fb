//! `nullspace analyze SCENARIO --q ...`: the singularity analysis of the scenario's task
//! stack at one configuration, and the task-priority joint velocity.
//!
//! The right-hand side of each task is `ẋ_d + K e` (its desired velocity at t = 0, plus its
//! gain times its error when it has a target); `--task-velocity NAME=v1,...` replaces ẋ_d.

use crate::artifacts::analysis::{
    Analysis, closed_form_loci, compute, limits_step, loci_text, to_json, to_text,
};
use crate::render::format::{WIDTH, fit};
use crate::scenario_args::{ScenarioArgs, parse_list, parse_list_with};
use crate::{Failure, Outcome, emit};
use anyhow::anyhow;
use nullspace::io::scenario::{Scenario, parse_method};
use nullspace::redundancy::sns::SnsVariant;
use serde_json::json;

/// Arguments of `analyze`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace analyze builtin:ex1 --q 0.5236,2.0944,1.5708\n  nullspace analyze builtin:ex1 --solver damped --task-velocity y_a=0.5 --json\n  nullspace analyze builtin:ex1 --no-closed-form"
)]
pub struct Args {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The configuration, generalized coordinates (default: the scenario's initial q).
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    q: Option<String>,
    /// Desired velocity of a task, replacing the scenario's. Repeat for several tasks.
    #[arg(
        long = "task-velocity",
        value_name = "NAME=V1,V2,...",
        allow_hyphen_values = true
    )]
    task_velocity: Vec<String>,
    /// Task-priority solver: exact (Moore–Penrose; the exam's eq. (4)), damped (damped
    /// least squares), or sns / osns (Saturation in the Null Space, basic or optimal, inside
    /// the joint limits), or hqp (the hierarchical QP; the only one a scenario with
    /// inequality tasks takes). `--method` is an alias.
    #[arg(
        long = "solver",
        alias = "method",
        value_name = "exact|damped|sns|osns|hqp"
    )]
    method: Option<String>,
    /// Ignore the model's joint limits (used by default when it has some: the CLIK step's
    /// velocity box over T = the scenario's Δt).
    #[arg(long = "no-limits")]
    no_limits: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Leave out the closed-form singular loci (derived as by `derive --what det`, within
    /// a 1 s budget).
    #[arg(long = "no-closed-form")]
    no_closed_form: bool,
    /// ρ: near singular when a condition number (task, or level σ_max(J_k)/σ_min(J_k P_{k−1}))
    /// exceeds 1/ρ.
    #[arg(long = "near-singular-ratio", default_value_t = 1e-3)]
    near_singular_ratio: f64,
}

pub fn run(args: Args) -> Outcome {
    let result = (|| -> anyhow::Result<(Scenario, Analysis)> {
        let sc = args.scenario.load()?;
        let q = match &args.q {
            Some(text) => parse_list_with("--q", text, &sc.parameters)?,
            None => sc.initial_q.clone(),
        };
        crate::model_args::check_length("--q", &q, &sc.model)?;
        let mut desired: Vec<Vec<f64>> = sc
            .commands
            .iter()
            .map(|c| {
                c.velocity
                    .iter()
                    .map(|e| e.at(0.0))
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<_, _>>()?;
        for tv in &args.task_velocity {
            let (name, values) = tv
                .split_once('=')
                .ok_or_else(|| anyhow!("--task-velocity '{tv}': expected NAME=V1,V2,..."))?;
            let i = sc.stack()?.task_index(name.trim())?;
            let v = parse_list(&format!("--task-velocity {name}"), values)?;
            let dim = sc.stack()?.tasks()[i].dim();
            if v.len() != dim {
                return Err(anyhow!(
                    "--task-velocity {name}: task '{name}' has dimension {dim}, got {} values",
                    v.len()
                ));
            }
            desired[i] = v;
        }
        let rho = args.near_singular_ratio;
        if !(rho > 0.0 && rho < 1.0) {
            return Err(anyhow!("--near-singular-ratio {rho}: a ratio in (0, 1)"));
        }
        let mut sc = sc;
        if let Some(m) = &args.method {
            let bad = || {
                anyhow!(
                    "--solver {m}: expected exact, damped, sns or osns, or hqp (the hierarchical QP)"
                )
            };
            let inequalities = crate::artifacts::hqp::inequality_names(&sc);
            if m != "hqp" && !inequalities.is_empty() {
                return Err(anyhow!(
                    "--solver {m}: the scenario's inequality tasks ({}) need the hqp solver",
                    inequalities.join(", ")
                ));
            }
            if m == "hqp" {
                if sc.hqp.is_none() {
                    let layout = nullspace::redundancy::hqp_tasks::HqpLayout::of_stack(sc.stack()?);
                    sc.hqp = Some(layout);
                }
                sc.sns = None;
            } else if m == "sns" || m == "osns" {
                sc.sns = Some(SnsVariant::parse(m).map_err(|_| bad())?);
                sc.hqp = None;
            } else {
                sc.settings.method = parse_method(m).map_err(|_| bad())?;
                sc.sns = None;
                sc.hqp = None;
            }
        }
        sc.limits &= !args.no_limits;
        let settings = sc.settings.clone();
        let limits = limits_step(&sc, &q, &desired)?;
        let mut a = compute(&sc, &q, desired, settings, args.near_singular_ratio)?;
        a.limits = limits;
        Ok((sc, a))
    })();
    let (sc, a) = result.map_err(Failure::input)?;
    let stack = sc.stack().map_err(Failure::input)?;
    let loci = (!args.no_closed_form).then(|| closed_form_loci(&sc));
    if args.json {
        let mut v = to_json(&sc, stack, &a);
        if let (Some(loci), Some(obj)) = (&loci, v.as_object_mut()) {
            let value = match loci {
                Ok(list) => json!(list
                    .iter()
                    .map(|l| json!({"quantity": l.quantity, "task": l.task, "zero_where": l.zero}))
                    .collect::<Vec<_>>()),
                Err(why) => json!({"none": why}),
            };
            obj.insert("closed_form_singular_loci".into(), value);
        }
        let text = serde_json::to_string_pretty(&v).map_err(Failure::output)?;
        emit(&(text + "\n"))
    } else {
        let mut text = to_text(&sc, stack, &a);
        if let Some(loci) = &loci {
            text.push_str(&loci_text(loci));
        }
        emit(&fit(&text, WIDTH))
    }
}
