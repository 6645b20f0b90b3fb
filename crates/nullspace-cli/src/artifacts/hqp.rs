//! What `report` (and the CSVs) show of a CLIK run by the hierarchical QP
//! (`[solver] method = "hqp"`): per level the slack ‖w_k‖ (the "level achievement": 0 when
//! the level is met) and, per inequality task, whether its rows were inactive, active (at a
//! bound) or violated (its level could not meet them).

use crate::render::plot::{LineChart, Series};
use nullspace::io::scenario::Scenario;
use nullspace::redundancy::clik::ClikRun;
use nullspace::redundancy::hqp_tasks::InequalityState;
use serde_json::{Value, json};
use std::fmt::Write;

/// The names of the scenario's inequality tasks (empty unless the method is hqp).
pub fn inequality_names(sc: &Scenario) -> Vec<String> {
    sc.hqp
        .as_ref()
        .map(|l| l.inequalities.iter().map(|t| t.name.clone()).collect())
        .unwrap_or_default()
}

/// True for a run of the HQP (its samples carry slacks).
pub fn is_hqp(run: &ClikRun) -> bool {
    run.solver == "hqp"
}

/// The CSV header cells of an HQP run: `slack1..K`, then `state_<task>` per inequality task
/// (each with a leading comma; empty for other runs).
pub fn csv_header(sc: &Scenario, run: &ClikRun) -> String {
    let mut s = String::new();
    if !is_hqp(run) {
        return s;
    }
    let levels = run.samples.first().map_or(0, |x| x.slacks.len());
    for k in 0..levels {
        let _ = write!(s, ",slack{}", k + 1);
    }
    for n in inequality_names(sc) {
        let _ = write!(s, ",state_{n}");
    }
    s
}

/// The CSV cells of one sample of an HQP run (matching [`csv_header`]).
pub fn csv_cells(run: &ClikRun, sample: &nullspace::redundancy::clik::ClikSample) -> String {
    let mut s = String::new();
    if !is_hqp(run) {
        return s;
    }
    for w in &sample.slacks {
        let _ = write!(s, ",{w}");
    }
    for st in &sample.inequalities {
        let _ = write!(s, ",{}", st.as_str());
    }
    s
}

/// Per inequality task: in how many recorded samples it was active / violated.
fn counts(run: &ClikRun, i: usize) -> (usize, usize) {
    let of = |want: InequalityState| {
        run.samples
            .iter()
            .filter(|s| s.inequalities.get(i) == Some(&want))
            .count()
    };
    (of(InequalityState::Active), of(InequalityState::Violated))
}

/// One line per HQP run for the terminal: final slack per level and per inequality task its
/// final state and how often it was active / violated.
pub fn summary_text(sc: &Scenario, run: &ClikRun) -> String {
    if !is_hqp(run) {
        return String::new();
    }
    let Some(last) = run.samples.last() else {
        return String::new();
    };
    let slacks: Vec<String> = last
        .slacks
        .iter()
        .enumerate()
        .map(|(k, w)| format!("|w_{}| = {w:.3e}", k + 1))
        .collect();
    let mut s = format!("  hqp final slack per level: {}\n", slacks.join(", "));
    let n = run.samples.len();
    for (i, name) in inequality_names(sc).iter().enumerate() {
        let (a, v) = counts(run, i);
        let fin = last.inequalities.get(i).map_or("?", |st| st.as_str());
        let _ = writeln!(
            s,
            "  inequality '{name}': {fin} at the end; active in {a} and violated in {v} of {n} recorded steps"
        );
    }
    s
}

/// The JSON of an HQP run: `final_slacks` per level and per inequality task its final
/// state and counts (Null for other runs).
pub fn json(sc: &Scenario, run: &ClikRun) -> Value {
    if !is_hqp(run) {
        return Value::Null;
    }
    let last = run.samples.last();
    let ineq: serde_json::Map<String, Value> = inequality_names(sc)
        .into_iter()
        .enumerate()
        .map(|(i, name)| {
            let (a, v) = counts(run, i);
            let fin = last
                .and_then(|s| s.inequalities.get(i))
                .map_or("?", |st| st.as_str());
            (
                name,
                json!({ "final": fin, "active_samples": a, "violated_samples": v }),
            )
        })
        .collect();
    json!({
        "final_slacks": last.map(|s| s.slacks.clone()).unwrap_or_default(),
        "inequalities": ineq,
    })
}

/// The level-achievement plot of an HQP run: ‖w_k‖ per level over time (class
/// `hqp-slacks`); the inequality tasks' active/violated spans as markers.
pub fn slack_plot(run: &ClikRun, marks: &[(f64, String)]) -> Option<String> {
    let levels = run.samples.first().map_or(0, |s| s.slacks.len());
    if !is_hqp(run) || levels == 0 {
        return None;
    }
    let series = (0..levels)
        .map(|k| Series {
            name: format!("|w_{}| level {}", k + 1, k + 1),
            x: run.samples.iter().map(|s| s.t).collect(),
            y: run
                .samples
                .iter()
                .map(|s| s.slacks.get(k).copied().unwrap_or(0.0))
                .collect(),
        })
        .collect();
    let svg = LineChart {
        title: "level achievement (hqp): slack ‖w_k‖ of each level — 0 when the level is met under the joint box and the levels above".into(),
        x_label: "t (s)".into(),
        y_label: "‖w_k‖".into(),
        series,
        log_y: false,
        markers: marks.to_vec(),
    }
    .to_svg_with_bands(900.0, 300.0, &[]);
    Some(svg.replacen("<svg", r#"<svg class="hqp-slacks""#, 1))
}
