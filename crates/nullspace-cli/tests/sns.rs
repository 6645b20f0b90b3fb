//! Issue 12 §4 (machine interface): `nullspace solve` on the sns_ik harness's problem lines.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, json_lines as lines, run_stdin};
use serde_json::Value;

fn data(name: &str) -> std::path::PathBuf {
    common::test_data(&format!("sns/{name}"))
}

#[test]
fn solve_reads_the_sns_ik_problem_lines_as_they_are() {
    let problems = std::fs::read_to_string(data("problems_subset.jsonl")).unwrap();
    let theirs: Vec<Value> = std::fs::read_to_string(data("results_subset.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let o = run_stdin(&["solve", "--problems", "-"], &problems);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = lines(&o);
    assert_eq!(ours.len(), 20);
    let mut optimal = 0;
    for ((line, p), (mine, their)) in problems.lines().enumerate().zip(ours.iter().zip(&theirs)) {
        let p: Value = serde_json::from_str(p).unwrap();
        assert_eq!(mine["id"], p["id"]);
        assert_eq!(mine["line"], line + 1);
        assert_eq!(mine["status"], "ok");
        assert_eq!(mine["class"], p["class"]);
        let hi = f64s(&p["qdot_max"]);
        let dq = f64s(&mine["dq"]);
        assert!(
            dq.iter().zip(&hi).all(|(q, h)| q.abs() <= h + 1e-12),
            "{mine}"
        );
        let tasks = p["tasks"].as_array().unwrap().len();
        let levels = tasks + usize::from(p.get("dq_cs").is_some());
        assert_eq!(mine["scales"].as_array().unwrap().len(), levels);
        assert_eq!(mine["saturated"].as_array().unwrap().len(), levels);
        // J1 dq = s1 dx1
        let s = mine["scales"][0].as_f64().unwrap();
        let t = &p["tasks"][0];
        for (row, x) in t["J"].as_array().unwrap().iter().zip(f64s(&t["dx"])) {
            let jq: f64 = f64s(row).iter().zip(&dq).map(|(a, b)| a * b).sum();
            assert!((jq - s * x).abs() < 1e-9, "id {}", p["id"]);
        }
        if mine["method"] == "osns" {
            optimal += 1;
            let their_s = their["scales"][0].as_f64().unwrap().clamp(0.0, 1.0);
            assert!(
                s >= their_s - 1e-12,
                "id {}: {s} < sns_ik {their_s}",
                p["id"]
            );
        }
    }
    assert!(optimal >= 9);
}

#[test]
fn solve_time_adds_median_ns_and_solver_overrides() {
    let line =
        r#"{"id":"a","solver":"osns","tasks":[{"J":[[1,1,0]],"dx":[4]}],"qdot_max":[1,1,1]}"#;
    let args = [
        "solve",
        "--solver",
        "sns",
        "--time",
        "--batches",
        "3",
        "--batch-ms",
        "1",
    ];
    let o = run_stdin(&args, line);
    assert!(o.status.success());
    let out = &lines(&o)[0];
    assert_eq!(
        (out["id"].as_str(), out["method"].as_str()),
        (Some("a"), Some("sns"))
    );
    assert!(out["median_ns"].as_f64().unwrap() > 0.0);
    assert!(out["median_wall_ns"].as_f64().unwrap() > 0.0);
    assert!((out["scales"][0].as_f64().unwrap() - 0.5).abs() < 1e-15);
    assert_eq!(out["saturated"][0], serde_json::json!([0, 1]));
    assert_eq!(out["achieved"][0], false);
}

#[test]
fn solve_reports_bad_lines_and_goes_on() {
    let input = [
        r#"{"solver":"osns","tasks":[{"J":[[1,1]],"dx":[1]}],"qdot_max":[1,1]}"#,
        "# a comment",
        "{not json",
        r#"{"solver":"osns","tasks":[{"J":[[1,1,1]],"dx":[1]}],"qdot_max":[1,1]}"#,
        r#"{"solver":"qp","tasks":[{"J":[[1,1]],"dx":[1]}],"qdot_max":[1,1]}"#,
        r#"{"solver":"acc","tasks":[{"J":[[1,1]],"dx":[1]}],"qdot_max":[1,1]}"#,
        r#"{"solver":"sns","tasks":[{"J":[[1,1]],"dx":[1]}],"qdot_max":[1,1],"qdot_min":[2,-1]}"#,
        r#"{"solver":"sns","tasks":[{"J":[[1,1]],"dx":[1,2]}],"qdot_max":[1,1]}"#,
    ]
    .join("\n");
    let o = run_stdin(&["solve"], &input);
    assert_eq!(o.status.code(), Some(2));
    let out = lines(&o);
    assert_eq!(out.len(), 7);
    assert_eq!(out[0]["status"], "ok");
    let errors: Vec<String> = out[1..]
        .iter()
        .map(|v| {
            assert_eq!(v["status"], "error");
            v["error"].as_str().unwrap().to_string()
        })
        .collect();
    let expect = [
        ("line 3", "not JSON"),
        ("line 4", "tasks[0].J[0] has 3 entries"),
        ("line 5", "unknown solver `qp`"),
        ("line 6", "`acc`"),
        ("line 7", "joint 0"),
        ("line 8", "J has 1 rows, dx 2"),
    ];
    for (e, (line, what)) in errors.iter().zip(expect) {
        assert!(e.contains(line) && e.contains(what), "{e}");
    }
}
