//! What a run says about itself: convergence of CLIK runs (residual per task against the
//! tolerance) and the joints that left their limits, as text and JSON, shared by `simulate`,
//! `report` and the demo.

use nullspace::io::scenario::Scenario;
use nullspace::redundancy::clik::{ClikOutcome, ClikRun};
use nullspace::sim::limits::LimitViolation;
use serde_json::{Value, json};
use std::fmt::Write;

/// Exit code of a run that ended far from its target (or diverged): 3.
pub const EXIT_NOT_CONVERGED: u8 = 3;

/// One line per violation, indented; "within the joint limits" when there is none.
pub fn limits_text(v: &[LimitViolation]) -> String {
    if v.is_empty() {
        return "  within the joint limits (position and velocity)\n".into();
    }
    let mut s = format!(
        "  LEFT THE JOINT LIMITS ({} case{}; reported, not enforced):\n",
        v.len(),
        if v.len() == 1 { "" } else { "s" }
    );
    for x in v {
        let _ = writeln!(s, "    {x}");
    }
    s
}

/// The violations as JSON objects.
pub fn limits_json(v: &[LimitViolation]) -> Value {
    Value::Array(
        v.iter()
            .map(|x| {
                json!({
                    "joint": x.joint,
                    "limit": x.kind.as_str(),
                    "value": x.limit,
                    "first_t": x.first_t,
                    "worst_t": x.worst_t,
                    "worst_value": x.worst_value,
                    "excess": x.excess,
                    "samples": x.samples,
                })
            })
            .collect(),
    )
}

/// "converged" / "not converged" / "diverged at …", with the final residual per task.
pub fn clik_outcome_text(sc: &Scenario, run: &ClikRun) -> String {
    let names: Vec<&str> = sc
        .stack
        .as_ref()
        .map(|s| s.tasks().iter().map(|t| t.name.as_str()).collect())
        .unwrap_or_default();
    let residuals: Vec<String> = run
        .residuals()
        .iter()
        .zip(&names)
        .map(|(r, n)| format!("|e_{n}| = {r:.3e}"))
        .collect();
    let head = match run.outcome {
        ClikOutcome::Diverged { t, joint_speed } => {
            format!("diverged at t = {t:.3} s (joint speed {joint_speed:.1})")
        }
        ClikOutcome::Completed if run.converged(sc.tolerance) => "converged".into(),
        ClikOutcome::Completed => "NOT CONVERGED (ended far from its target)".into(),
    };
    format!(
        "{head}: final {} (tolerance {:e})",
        residuals.join(", "),
        sc.tolerance
    )
}

/// The outcome of a CLIK run as JSON: status, residual per task, tolerance, limits.
pub fn clik_outcome_json(sc: &Scenario, run: &ClikRun) -> Value {
    let names: Vec<String> = sc
        .stack
        .as_ref()
        .map(|s| s.tasks().iter().map(|t| t.name.clone()).collect())
        .unwrap_or_default();
    let status = match run.outcome {
        ClikOutcome::Diverged { .. } => "diverged",
        ClikOutcome::Completed if run.converged(sc.tolerance) => "converged",
        ClikOutcome::Completed => "not_converged",
    };
    let residuals: serde_json::Map<String, Value> = names
        .into_iter()
        .zip(run.residuals())
        .map(|(n, r)| (n, json!(r)))
        .collect();
    let mut v = json!({
        "method": run.method.as_str(),
        "status": status,
        "final_residuals": residuals,
        "tolerance": sc.tolerance,
        "diverged_at": match run.outcome { ClikOutcome::Diverged { t, .. } => json!(t), ClikOutcome::Completed => Value::Null },
        "limits": limits_json(&run.limits),
    });
    // runs held in the limits, or by SNS, say how (absent otherwise: the exam's output stays)
    if run.limits_used || run.solver.ends_with("sns") || run.solver == "hqp" {
        let names = sc.model.velocity_names(); // limited_joints are velocity indices
        v["solver"] = json!(run.solver);
        v["limits_used"] = json!(run.limits_used);
        v["steps"] = json!(run.steps);
        v["steps_scaled"] = json!(run.steps_scaled);
        v["joints_at_a_bound"] = json!(
            run.limited_joints
                .iter()
                .filter_map(|&j| names.get(j))
                .collect::<Vec<_>>()
        );
    }
    v
}

/// What the limits did to a CLIK run that used them (one indented line; empty when the run
/// did not use limits): the steps they scaled, those scaled to a standstill (α = 0) and the
/// joints at a bound.
pub fn enforced_text(sc: &Scenario, run: &ClikRun) -> String {
    if !run.limits_used {
        return String::new();
    }
    let names = sc.model.velocity_names(); // limited_joints are velocity indices
    let joints: Vec<&str> = run
        .limited_joints
        .iter()
        .filter_map(|&j| names.get(j).map(String::as_str))
        .collect();
    let stopped = run.samples.iter().filter(|s| s.step_scale == 0.0).count();
    format!(
        "  held in the joint limits ({}): {} of {} steps scaled{}{}\n",
        if run.solver.ends_with("sns") {
            "the SNS box"
        } else if run.solver == "hqp" {
            "the HQP's hard box; a step counts when a joint is at a bound"
        } else {
            "q̇ scaled uniformly"
        },
        run.steps_scaled,
        run.steps,
        if stopped > 0 {
            format!(", {stopped} recorded steps at a standstill (α = 0)")
        } else {
            String::new()
        },
        if joints.is_empty() {
            String::new()
        } else {
            format!("; joints at a bound: {}", joints.join(", "))
        }
    )
}

/// Warnings (to stderr) for locked joints held outside their position limits.
pub fn warn_locks(description: &nullspace::model::ModelDescription) {
    for (joint, v, lo, hi) in nullspace::sim::limits::locks_outside_limits(description) {
        eprintln!(
            "warning: lock {joint}={v} is outside the joint's limits [{lo}, {hi}] (kept as given)"
        );
    }
}
