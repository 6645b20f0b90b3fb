//! Issue 13 §1: `--root planar` (a mobile base, Pinocchio's `JointModelPlanar`: q = x, y,
//! cos θ, sin θ; v = vx, vy, ω) through `info`, `eval` and `dynamics`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, json_lines, run, run_stdin, stderr};

#[test]
fn root_planar_gives_a_mobile_base() {
    let o = run(&["info", "builtin:ur5", "--root", "planar", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(10), Some(9)));
    let root = &j["joint_details"][0];
    assert_eq!(
        (root["name"].as_str(), root["type"].as_str()),
        (Some("root_joint"), Some("planar"))
    );
    assert_eq!(
        (root["nq"].as_u64(), root["nv"].as_u64()),
        (Some(4), Some(3))
    );
    assert_eq!(j["joints"][2], "root_joint.cos");
    // the base at (1, 2), turned by π/2: the tool's (x, y) turns with it, z is unchanged
    let fixed = run_stdin(
        &["eval", "builtin:ur5", "--states", "-"],
        r#"{"q":[0.3,-0.5,0.8,0,0.2,0],"frames":["tool0"]}"#,
    );
    let mobile = run_stdin(
        &["eval", "builtin:ur5", "--root", "planar", "--states", "-"],
        r#"{"q":[1,2,0,1,0.3,-0.5,0.8,0,0.2,0],"frames":["tool0"]}"#,
    );
    assert!(mobile.status.success(), "{}", stderr(&mobile));
    let p0 = f64s(&json_lines(&fixed)[0]["frames"]["tool0"]["translation"]);
    let p1 = f64s(&json_lines(&mobile)[0]["frames"]["tool0"]["translation"]);
    let want = [1.0 - p0[1], 2.0 + p0[0], p0[2]];
    assert!(
        p1.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{p1:?} vs {want:?}"
    );
    // a (cos θ, sin θ) pair that is not unit is an input error naming the joint
    let bad = run_stdin(
        &["eval", "builtin:ur5", "--root", "planar", "--states", "-"],
        r#"{"q":[1,2,1,1,0,0,0,0,0,0],"frames":["tool0"]}"#,
    );
    let text = format!("{}{}", stderr(&bad), String::from_utf8_lossy(&bad.stdout));
    assert!(
        text.contains("root_joint") && text.contains("cos θ, sin θ"),
        "{text}"
    );
}
