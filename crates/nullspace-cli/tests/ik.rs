//! Issue 12 §4: `nullspace ik`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::run;

use serde_json::Value;
use std::process::Output;

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn ik_converges_on_ur5_and_panda_within_limits() {
    for (args, n) in [
        (
            vec![
                "builtin:ur5",
                "--frame",
                "tool0",
                "--target",
                "0.4,0.2,0.3,3.14,0,0",
            ],
            6,
        ),
        (
            vec![
                "builtin:panda",
                "--lock",
                "panda_finger_joint1",
                "--frame",
                "panda_hand",
                "--target",
                "0.5,0,0.5,3.14,0,0",
            ],
            7,
        ),
    ] {
        let mut a = vec!["ik"];
        a.extend(&args);
        a.push("--json");
        let o = run(&a);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v = json(&o);
        assert_eq!(v["status"], "converged");
        assert_eq!(v["q"].as_array().unwrap().len(), n);
        assert!(v["residual"]["position"].as_f64().unwrap() <= 1e-6);
        assert!(v["residual"]["orientation"].as_f64().unwrap() <= 1e-6);
        let reached: Vec<f64> = v["reached"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (r, t) in reached.iter().zip([0.4, 0.2, 0.3]) {
            if n == 6 {
                assert!((r - t).abs() < 1e-6, "{reached:?}");
            }
        }
    }
}

#[test]
fn unreachable_target_exits_3_with_the_closest_point() {
    let o = run(&[
        "ik",
        "builtin:ur5",
        "--frame",
        "tool0",
        "--target",
        "2.5,0,0.3",
    ]);
    assert_eq!(o.status.code(), Some(3));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("NOT CONVERGED: not reachable"), "{out}");
    assert!(out.contains("tool0 reached:"), "{out}");
    let v = json(&run(&[
        "ik",
        "builtin:ur5",
        "--frame",
        "tool0",
        "--target",
        "2.5,0,0.3",
        "--json",
    ]));
    assert_eq!(v["status"], "not reachable");
    let p: Vec<f64> = v["reached"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let d = ((p[0] - 2.5).powi(2) + p[1].powi(2) + (p[2] - 0.3).powi(2)).sqrt();
    assert!((d - v["residual"]["position"].as_f64().unwrap()).abs() < 1e-9);
    assert!(d > 1.0 && d < 2.0, "{d}");
}

#[test]
fn a_blocking_limit_is_named_and_no_limits_lifts_it() {
    // panda_joint4 ≤ −0.0698: a hand position needs it at +0.6
    let lock = "panda_finger_joint1,panda_joint1,panda_joint2=0.3,panda_joint3,panda_joint7";
    let base = [
        "ik",
        "builtin:panda",
        "--lock",
        lock,
        "--frame",
        "panda_hand",
        "--q0=-0.5,0,1.5",
    ];
    // joints 4, 5, 6 free: the hand at q = (+0.6, 0, 1.5) is at (0.0641, 0, 1.0630): reached from
    // q0 only by crossing panda_joint4's upper limit
    let mut a = base.to_vec();
    a.extend(["--target", "0.0641,0,1.0630", "--json"]);
    let v = json(&run(&a));
    assert_eq!(v["status"], "not reachable", "{v}");
    assert_eq!(v["at_limit"], serde_json::json!(["panda_joint4"]), "{v}");
    assert!(v["reason"].as_str().unwrap().contains("panda_joint4"));
    a.push("--no-limits");
    let o = run(&a);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn bad_input_exits_2_naming_the_option() {
    for (args, needle) in [
        (vec!["--frame", "nope", "--target", "1,2,3"], "--frame"),
        (vec!["--frame", "tool0", "--target", "1,2"], "--target"),
        (vec!["--frame", "tool0", "--target", "1,2,x"], "--target"),
        (
            vec!["--frame", "tool0", "--target", "1,2,3", "--q0", "1,2"],
            "--q0",
        ),
        (
            vec![
                "--frame",
                "tool0",
                "--target",
                "1,2,3",
                "--max-iterations",
                "0",
            ],
            "max_iterations",
        ),
        (
            vec![
                "--frame",
                "tool0",
                "--target",
                "1,2,3",
                "--restarts",
                "99999999",
            ],
            "restarts",
        ),
    ] {
        let mut a = vec!["ik", "builtin:ur5"];
        a.extend(&args);
        let o = run(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
