//! Issue 12 §4: `nullspace ik SCENARIO` solves the scenario's whole stack.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, run, stderr, stdout, test_data};

use serde_json::Value;
use std::process::Output;

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap()
}

fn data(name: &str) -> String {
    test_data(&format!("ik/{name}"))
        .to_str()
        .unwrap()
        .to_string()
}

#[test]
fn a_panda_pose_over_a_posture_converges_and_reports_every_task() {
    let o = run(&["ik", &data("panda_pose_posture.toml"), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["status"], "converged");
    let tasks = v["tasks"].as_array().unwrap();
    assert_eq!(tasks.len(), 2);
    assert_eq!(
        (tasks[0]["name"].as_str(), tasks[0]["level"].as_u64()),
        (Some("hand"), Some(1))
    );
    assert_eq!(tasks[0]["met"], true);
    assert!(tasks[0]["residual"]["position"].as_f64().unwrap() <= 1e-6);
    assert!(tasks[0]["residual"]["orientation"].as_f64().unwrap() <= 1e-6);
    assert_eq!(
        (tasks[1]["level"].as_u64(), &tasks[1]["met"]),
        (Some(2), &Value::Bool(false))
    );
    let posture = f64s(&tasks[1]["target"]);
    let q = f64s(&v["q"]);
    let e: f64 = q
        .iter()
        .zip(&posture)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((tasks[1]["residual"]["position"].as_f64().unwrap() - e).abs() < 1e-9);
    // the hand target is the scenario's [parameters] x, y, z
    assert_eq!(f64s(&tasks[0]["target"])[..3], [0.5, 0.1, 0.45]);
    // --param moves it
    let o = run(&[
        "ik",
        &data("panda_pose_posture.toml"),
        "--param",
        "y=-0.1",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(f64s(&json(&o)["tasks"][0]["target"])[1], -0.1);
    // the text form names each task with its level
    let o = run(&["ik", &data("panda_pose_posture.toml")]);
    let text = stdout(&o);
    assert!(text.starts_with("converged"), "{text}");
    assert!(text.contains("hand") && text.contains("met"), "{text}");
    assert!(
        text.contains("not met: the best within levels 1..1"),
        "{text}"
    );
}

#[test]
fn an_unreachable_scenario_target_exits_3_with_the_closest_point() {
    let o = run(&["ik", &data("panda_unreachable.toml"), "--json"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["status"], "not reachable");
    assert!(!v["reason"].as_str().unwrap().is_empty());
    let hand = &v["tasks"][0];
    assert_eq!(hand["met"], false);
    // 1.5 m from the base at 0.45 m height: the panda reaches about 0.86 m from its shoulder
    let r = hand["residual"]["position"].as_f64().unwrap();
    assert!(r > 0.3 && r < 1.2, "{r}");
    let o = run(&["ik", &data("panda_unreachable.toml")]);
    assert_eq!(o.status.code(), Some(3));
    assert!(stdout(&o).starts_with("NOT CONVERGED: not reachable"));
}

#[test]
fn ex1_targets_are_taken_at_the_time_asked() {
    let o = run(&["ik", "builtin:ex1", "--at", "2", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["at"].as_f64(), Some(2.0));
    let q0 = [
        std::f64::consts::FRAC_PI_6,
        2.0 * std::f64::consts::FRAC_PI_3,
        -std::f64::consts::FRAC_PI_4,
    ];
    let x0: f64 = q0.iter().map(|a| a.cos()).sum();
    let y0: f64 = q0.iter().map(|a| a.sin()).sum();
    let p = f64s(&v["tasks"][0]["target"]);
    assert!(
        (p[0] - (x0 + 0.2)).abs() < 1e-12 && (p[1] - (y0 - 0.4)).abs() < 1e-12,
        "{p:?}"
    );
    // the end-effector is at the target: x = Σ cos q_i, y = Σ sin q_i in absolute angles
    let q = f64s(&v["q"]);
    let x: f64 = q.iter().map(|a| a.cos()).sum();
    let y: f64 = q.iter().map(|a| a.sin()).sum();
    assert!((x - p[0]).abs() < 1e-6 && (y - p[1]).abs() < 1e-6);
    // default: the end of the [clik] run (1 s for ex1)
    let v = json(&run(&["ik", "builtin:ex1", "--json"]));
    assert_eq!(v["at"].as_f64(), Some(1.0));
}

#[test]
fn a_vendor_xarm7_scenario_converges_within_its_limits() {
    let o = run(&["ik", &data("xarm7_pose_posture.toml"), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["status"], "converged");
    let q = f64s(&v["q"]);
    // the URDF's limits (joints 1, 3, 5, 7: ±2π)
    let t = std::f64::consts::TAU;
    let lo = [-t, -2.059, -t, -0.19198, -t, -1.69297, -t];
    let hi = [t, 2.0944, t, 3.927, t, std::f64::consts::PI, t];
    for j in 0..7 {
        assert!(q[j] >= lo[j] && q[j] <= hi[j], "joint {j}: {}", q[j]);
    }
    // --no-limits and restarts are accepted
    let o = run(&[
        "ik",
        &data("xarm7_pose_posture.toml"),
        "--no-limits",
        "--restarts",
        "2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&o)["limits"], false);
}

#[test]
fn the_two_forms_refuse_each_others_options() {
    let o = run(&["ik", "builtin:ex1", "--frame", "ee", "--target", "1,1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--frame/--target are for the MODEL form"),
        "{}",
        stderr(&o)
    );
    let o = run(&["ik", "builtin:ur5"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("--frame") && e.contains("SCENARIO"), "{e}");
    let o = run(&[
        "ik",
        "builtin:ur5",
        "--frame",
        "tool0",
        "--target",
        "0.4,0.2,0.3",
        "--at",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--at"), "{}", stderr(&o));
    let o = run(&["ik", "builtin:ex1", "--at", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("time"), "{}", stderr(&o));
    // a scenario without tasks
    let o = run(&["ik", "builtin:ex2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("[[tasks]]"), "{}", stderr(&o));
    // a malformed scenario names the file and the line
    let dir = common::scratch_dir("ik-scenario");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "format = \"nullspace-scenario\"\nversion = 1\nname = \"x\"\nmodel = \"builtin:ur5\"\n[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"nope\"\n").unwrap();
    let o = run(&["ik", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope"), "{}", stderr(&o));
}
