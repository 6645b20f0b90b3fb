//! Issue 12 §2 (acceleration level): `nullspace solve` on the sns_ik harness's `acc` lines.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, json_lines as lines, run_stdin as run};
use serde_json::Value;

fn data(name: &str) -> std::path::PathBuf {
    common::test_data(&format!("sns/{name}"))
}

#[test]
fn solve_reads_the_acc_lines_and_prints_ddq_within_the_box() {
    let file = data("acc_problems.jsonl");
    let o = run(&["solve", "--problems", file.to_str().unwrap()], "");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = lines(&o);
    let problems: Vec<Value> = std::fs::read_to_string(&file)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let theirs: Vec<Value> = std::fs::read_to_string(data("acc_results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(out.len(), problems.len());
    for ((o, p), t) in out.iter().zip(&problems).zip(&theirs) {
        assert_eq!(o["id"], p["id"]);
        assert_eq!(o["status"], "ok", "{o}");
        assert_eq!(o["level"], "acceleration");
        assert_eq!(o["method"], "osns");
        assert!(o.get("dq").is_none(), "acceleration lines print ddq");
        let ddq = f64s(&o["ddq"]);
        let (lo, hi) = (f64s(&p["qddot_min"]), f64s(&p["qddot_max"]));
        for k in 0..7 {
            assert!(ddq[k] >= lo[k] - 1e-12 && ddq[k] <= hi[k] + 1e-12, "{o}");
        }
        // J q̈ + J̇q̇ = s ẍ for the task
        let s = f64s(&o["scales"])[0];
        let dx = f64s(&p["tasks"][0]["dx"]);
        let d = f64s(&p["dJdq"]);
        for (i, row) in p["tasks"][0]["J"].as_array().unwrap().iter().enumerate() {
            let jq: f64 = f64s(row).iter().zip(&ddq).map(|(a, b)| a * b).sum();
            assert!(
                (jq + d[i] - s * dx[i]).abs() < 1e-9 * (1.0 + dx[i].abs()),
                "{o}"
            );
        }
        let levels = if p.get("ddq_cs").is_some() { 2 } else { 1 };
        assert_eq!(o["scales"].as_array().unwrap().len(), levels);
        assert!(s >= f64s(&t["scales"])[0] - 1e-9, "below sns_ik: {o}");
    }
}

#[test]
fn solve_times_acc_lines_and_reports_an_infeasible_drift() {
    let input = concat!(
        r#"{"tasks":[{"J":[[1,1]],"dx":[1]}],"qddot_max":[1,1],"dJdq":[5],"solver":"acc"}"#,
        "\n",
        r#"{"tasks":[{"J":[[1,1]],"dx":[3]}],"qddot_max":[1,1],"dJdq":[0.5],"solver":"acc"}"#,
        "\n"
    );
    let o = run(
        &["solve", "--time", "--batches", "3", "--batch-ms", "1"],
        input,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = lines(&o);
    assert_eq!(out[0]["status"], "infeasible", "{}", out[0]);
    assert_eq!(out[0]["infeasible"], serde_json::json!([true]));
    assert_eq!(f64s(&out[0]["ddq"]), vec![-1.0, -1.0]);
    assert_eq!(out[1]["status"], "ok");
    // q̈1 + q̈2 + 0.5 = 3 s with q̈1 + q̈2 ≤ 2: s = 2.5 / 3
    assert!(
        (f64s(&out[1]["scales"])[0] - 2.5 / 3.0).abs() < 1e-12,
        "{}",
        out[1]
    );
    for line in &out {
        assert!(line["median_ns"].as_f64().unwrap() > 0.0, "{line}");
    }
}

#[test]
fn bad_acc_lines_name_the_field_and_exit_2() {
    let input = concat!(
        r#"{"tasks":[{"J":[[1,1]],"dx":[1]}],"qdot_max":[1,1],"solver":"acc"}"#,
        "\n",
        r#"{"tasks":[{"J":[[1,1]],"dx":[1]}],"qddot_max":[1,1],"dJdq":[1,2],"solver":"acc"}"#,
        "\n",
        r#"{"tasks":[{"J":[[1,1]],"dx":[1]}],"qdot_max":[1,1],"dJdq":[1],"solver":"sns"}"#,
        "\n"
    );
    let o = run(&["solve"], input);
    assert_eq!(o.status.code(), Some(2));
    let out = lines(&o);
    let errors: Vec<&str> = out.iter().map(|l| l["error"].as_str().unwrap()).collect();
    assert!(errors[0].contains("qddot_max"), "{}", errors[0]);
    assert!(errors[1].contains("dJdq"), "{}", errors[1]);
    assert!(
        errors[2].contains("dJdq") && errors[2].contains("acceleration"),
        "{}",
        errors[2]
    );
}
