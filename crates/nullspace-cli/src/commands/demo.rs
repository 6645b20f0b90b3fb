//! `nullspace demo`: the exam's robots, end to end, on built-in models.
//!
//! Exercise 1 (3R planar robot, absolute link angles): forward kinematics and the task
//! Jacobians J1 (end-effector position) and J2 (height of the end-point of link 2) at a few
//! configurations, in absolute angles q and relative angles θ side by side, checked against
//! the exam's closed forms.
//!
//! Exercise 2 (RP robot on a horizontal plane, `builtin:rp-line`): the inertia matrix B(q)
//! (CRBA) and the velocity terms c(q, q̇) (RNEA with q̈ = 0, minus gravity; also C q̇ with the
//! Christoffel Coriolis matrix) next to the exam's closed forms
//! `B = diag(I1 + I2 + m2 (q2 − d)², m2)`, `c = (2 m2 (q2 − d) q̇1 q̇2, −m2 (q2 − d) q̇1²)`.

use crate::render::format::{WIDTH, fit};
use crate::{Failure, Outcome, emit};
use serde_json::json;

/// Arguments of `demo`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace demo\n  nullspace demo --out exam-report\n  nullspace demo --json"
)]
pub struct Args {
    /// Folder for the files the demo writes (CSV, SVG).
    #[arg(long, default_value = "nullspace-report")]
    out: std::path::PathBuf,
    /// Print the demo's numbers as JSON instead of the text report (the files are written
    /// the same).
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Outcome {
    let (mut report, kinematics) =
        crate::demo::exercise1::exam_kinematics().map_err(Failure::input)?;
    let ex1 = crate::demo::exercise1::exercise1_priority(&args.out).map_err(Failure::input)?;
    report.push_str(&ex1.text);
    let (text, dynamics) = crate::demo::exercise2::exam_dynamics().map_err(Failure::input)?;
    report.push_str(&text);
    let ex2 = crate::demo::exercise2::exercise2_constrained(&args.out).map_err(Failure::input)?;
    report.push_str(&ex2.text);
    let formulas = crate::demo::formulas::formulas().map_err(Failure::input)?;
    report.push_str(&formulas.text);
    let page = crate::demo::page(&args.out, &report, &ex1, &ex2, &formulas.text)
        .map_err(Failure::input)?;
    if args.json {
        let v = json!({
            "nullspace_version": env!("CARGO_PKG_VERSION"),
            "exercise1": {"kinematics": kinematics, "task_priority": ex1.json, "closed_forms": formulas.exercise1},
            "exercise2": {"dynamics": dynamics, "constrained": ex2.json, "closed_forms": formulas.exercise2},
            "report": page.display().to_string(),
        });
        let text = serde_json::to_string_pretty(&v).map_err(Failure::output)?;
        return emit(&(text + "\n"));
    }
    report.push_str(&format!(
        "\nreport (open in a browser): {}\n",
        page.display()
    ));
    emit(&fit(&report, WIDTH))
}
