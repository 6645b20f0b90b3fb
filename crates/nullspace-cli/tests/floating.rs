//! Issue 13 §1, floating-base consequences through the CLI: `simulate` of Solo12 standing on
//! four point contacts (`examples/solo12_stand.toml`), `constrained` on it (q of nq, v and u
//! of nv), and `ik` on a free-flyer root (q* in nq coordinates).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, run, scratch_dir, stderr, stdout, test_data};
use std::path::PathBuf;

fn example(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn unit_quaternion(q: &[f64]) -> bool {
    let n = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
    (n - 1.0).abs() < 1e-12
}

/// Baumgarte alone (`project = false` in the file) keeps |h| below 1e-6 m; with the
/// projection after each step (`--project true`, q ⊕ −A_B^# h on SE(3) × R¹²) below 1e-11.
#[test]
fn simulate_keeps_the_quadruped_on_its_feet_with_and_without_projection() {
    let scenario = example("solo12_stand.toml");
    let mut max_h = Vec::new();
    for project in ["false", "true"] {
        let out = scratch_dir("solo12");
        let o = run(&[
            "simulate",
            &scenario,
            "--duration",
            "0.3",
            "--project",
            project,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let s = &j["summary"];
        assert_eq!(s["outcome"].as_str(), Some("completed"), "{s}");
        assert!(unit_quaternion(&f64s(&s["initial_q"])));
        max_h.push(s["max_abs_h"].as_f64().unwrap());
        let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(
            header.starts_with("t,root_joint.x,") && header.contains("lambda_HR.z"),
            "{header}"
        );
    }
    assert!(max_h[0] < 1e-6 && max_h[1] < 1e-11, "{max_h:?}");
}

#[test]
fn constrained_takes_q_of_nq_and_names_the_coordinates() {
    let scenario = example("solo12_stand.toml");
    let o = run(&["constrained", &scenario, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (
            f64s(&j["q"]).len(),
            f64s(&j["qdd"]).len(),
            f64s(&j["lambda"]).len()
        ),
        (19, 18, 12)
    );
    assert!(j["kkt_vs_projection_max_difference"].as_f64().unwrap() < 1e-9);
    let o = run(&["constrained", &scenario, "--q", "0,0,0.2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--q: expected 19") && stderr(&o).contains("root_joint.qw"),
        "{}",
        stderr(&o)
    );
    let o = run(&["constrained", &scenario, "--v", "0,0,0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--v: expected 18"), "{}", stderr(&o));
}

/// `ik --root free-flyer`: Solo12's front-left foot to a pose, q* printed in nq coordinates
/// (x, y, z, qx, qy, qz, qw, then the legs) with a unit quaternion.
#[test]
fn ik_on_a_free_flyer_root_prints_q_in_nq_coordinates() {
    let urdf = test_data("joints/solo12.urdf");
    let o = run(&[
        "ik",
        urdf.to_str().unwrap(),
        "--root",
        "free-flyer",
        "--frame",
        "FL_FOOT",
        "--target",
        "0.3,0.2,-0.1,0.3,0.2,0.1",
        "--json",
    ]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["status"], "converged");
    let q = f64s(&j["q"]);
    assert_eq!(q.len(), 19);
    assert!(unit_quaternion(&q), "{q:?}");
    assert_eq!(j["coordinates"][6], "root_joint.qw");
    let reached = f64s(&j["reached"]);
    for (a, b) in reached.iter().zip([0.3, 0.2, -0.1, 0.3, 0.2, 0.1]) {
        assert!((a - b).abs() < 1e-6, "{reached:?}");
    }
}
