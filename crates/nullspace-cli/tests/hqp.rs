//! Issue 12 §3–4: `nullspace solve` with `"solver": "hqp"` (the `levels` form and the sns_ik
//! lines).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, json_lines as lines, run_stdin};
use serde_json::Value;

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

#[test]
fn solve_hqp_levels_report_slacks_states_and_the_box() {
    // level 1: q̇1 + q̇2 = 3 in |q̇| ≤ 1 (least slack 1 at (1, 1)); level 2: q̇1 − q̇2 ≥ 0.5
    // (slack 0.5); a second line: x + y + z = 1 then z ≤ −1, no box (both met)
    let input = concat!(
        r#"{"id":"a","solver":"hqp","levels":[[{"J":[1,1],"eq":3}],[{"J":[1,-1],"lo":0.5}]],"qdot_max":[1,1]}"#,
        "\n",
        r#"{"solver":"hqp","levels":[[{"J":[1,1,1],"eq":1}],[{"J":[0,0,1],"hi":-1},{"J":[1,0,0],"lo":-5,"hi":5}]]}"#,
        "\n"
    );
    let o = run_stdin(&["solve"], input);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = lines(&o);
    assert_eq!(out.len(), 2);
    let a = &out[0];
    assert_eq!(a["id"], "a");
    assert_eq!(a["method"], "hqp");
    assert_eq!(a["status"], "infeasible");
    assert!(close(&f64s(&a["dq"]), &[1.0, 1.0], 1e-12), "{a}");
    assert!(close(&f64s(&a["slacks"]), &[1.0, 0.5], 1e-12), "{a}");
    assert_eq!(a["level_status"][0], "infeasible");
    assert_eq!(a["rows"][1][0], "below");
    assert_eq!(a["at_upper"], serde_json::json!([0, 1]));
    assert_eq!(a["iterations"].as_array().unwrap().len(), 3);
    let b = &out[1];
    assert_eq!(b["id"], 2);
    assert_eq!(b["status"], "ok");
    assert!(close(&f64s(&b["dq"]), &[1.0, 1.0, -1.0], 1e-12), "{b}");
    assert_eq!(b["rows"][1], serde_json::json!(["upper", "inactive"]));
}

#[test]
fn solve_hqp_reads_the_sns_ik_lines_and_agrees_with_osns_on_feasibility() {
    let problems = std::fs::read_to_string(common::test_data("sns/problems_subset.jsonl")).unwrap();
    let hqp = run_stdin(&["solve", "--solver", "hqp"], &problems);
    let osns = run_stdin(&["solve", "--solver", "osns"], &problems);
    assert!(
        hqp.status.success(),
        "{}",
        String::from_utf8_lossy(&hqp.stderr)
    );
    let (hqp, osns) = (lines(&hqp), lines(&osns));
    assert_eq!(hqp.len(), 20);
    let (mut met, mut unmet) = (0, 0);
    for ((h, s), p) in hqp.iter().zip(&osns).zip(problems.lines()) {
        let p: Value = serde_json::from_str(p).unwrap();
        assert_eq!(h["id"], p["id"]);
        let hi = f64s(&p["qdot_max"]);
        let dq = f64s(&h["dq"]);
        assert!(dq.iter().zip(&hi).all(|(q, h)| q.abs() <= h + 1e-12), "{h}");
        // with 0 inside the box, the primary task fits in full (SNS scale 1) exactly when its
        // least slack is zero
        let slack = f64s(&h["slacks"])[0];
        let scale = f64s(&s["scales"])[0];
        if scale > 1.0 - 1e-9 {
            assert!(slack < 1e-9, "{h} vs {s}");
            met += 1;
        } else {
            assert!(slack > 1e-6, "{h} vs {s}");
            unmet += 1;
        }
    }
    assert!(met > 0 && unmet > 0, "{met} met, {unmet} not");
}

#[test]
fn solve_hqp_times_cold_and_warm_solves() {
    let line = r#"{"solver":"hqp","levels":[[{"J":[1,2,0],"eq":9}],[{"J":[0,1,1],"lo":-1,"hi":1}]],"qdot_max":[1,1,1]}"#;
    let o = run_stdin(
        &["solve", "--time", "--batches", "3", "--batch-ms", "2"],
        line,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = &lines(&o)[0];
    for key in ["median_ns", "median_wall_ns", "median_warm_ns"] {
        let t = out[key].as_f64().unwrap();
        assert!(t > 0.0 && t.is_finite(), "{key}: {out}");
    }
}

#[test]
fn solve_hqp_bad_lines_name_the_row_and_exit_2() {
    let input = [
        r#"{"solver":"hqp","levels":[[{"J":[1,1],"eq":3,"lo":1}]]}"#,
        r#"{"solver":"hqp","levels":[[{"J":[1],"eq":3}],[{"J":[1,2],"lo":1}]]}"#,
        r#"{"solver":"hqp","levels":[[{"J":[1,1],"lo":2,"hi":1}]]}"#,
        r#"{"solver":"hqp","levels":[[{"J":[1,1]}]]}"#,
        r#"{"solver":"hqp","levels":[[{"J":[1,1],"eq":1}]],"qdot_max":[1,1,1]}"#,
        r#"{"solver":"hqp","levels":[[{"J":[1,1],"eq":1}]],"tasks":[]}"#,
        r#"{"solver":"hqp","levels":[[{"J":[1,1],"eq":1}]],"qdot_max":[1,1]}"#,
    ]
    .join("\n");
    let o = run_stdin(&["solve"], &input);
    assert_eq!(o.status.code(), Some(2));
    let out = lines(&o);
    let errors: Vec<String> = out[..6]
        .iter()
        .map(|v| {
            assert_eq!(v["status"], "error", "{v}");
            v["error"].as_str().unwrap().to_string()
        })
        .collect();
    assert!(
        errors[0].contains("levels[0][0]") && errors[0].contains("both"),
        "{errors:?}"
    );
    assert!(errors[1].contains("levels[1][0].J"), "{errors:?}");
    assert!(errors[2].contains("lo ≤ hi"), "{errors:?}");
    assert!(errors[3].contains("needs `eq`"), "{errors:?}");
    assert!(errors[4].contains("levels[0][0].J"), "{errors:?}");
    assert!(errors[5].contains("not both"), "{errors:?}");
    assert_eq!(
        out[6]["status"], "ok",
        "a good line after bad ones is solved"
    );
}
