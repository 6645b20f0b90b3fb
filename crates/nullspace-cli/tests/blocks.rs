//! Issue 13 §3 (CLI side): a joint-value constraint on a floating-base robot simulates (it
//! was refused before), and one on a quaternion entry exits 2 naming the joint.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, stdout, test_data};

#[test]
fn simulate_holds_a_floating_quadrupeds_knee_and_refuses_a_quaternion_entry() {
    let scenario = test_data("blocks/solo12_knee.toml");
    let dir = scratch_dir("blocks-knee");
    let out = run(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let max_h = summary["max_abs_h"].as_f64().unwrap();
    assert!(max_h < 1e-6, "max |h| = {max_h}: {}", stdout(&out));
    // the same scenario holding qx of the free-flyer instead
    let text = std::fs::read_to_string(&scenario).unwrap();
    let bad = text
        .replace("coordinate = \"FL_KFE\"", "coordinate = \"root_joint.qx\"")
        .replace(
            "../joints/solo12.urdf",
            test_data("joints/solo12.urdf").to_str().unwrap(),
        );
    assert_ne!(bad, text);
    let path = dir.join("bad.toml");
    std::fs::write(&path, bad).unwrap();
    let out = run(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stdout(&out));
    let e = stderr(&out);
    assert!(
        e.contains("constraint 'knee'") && e.contains("free-flyer joint 'root_joint'"),
        "{e}"
    );
}
