//! Issue 13 §1: `--root planar` (a mobile base, Pinocchio's `JointModelPlanar`: q = x, y,
//! cos θ, sin θ; v = vx, vy, ω) through `info` and `eval`; `simulate` and `report` (CLIK) on
//! floating and planar bases (q of nq, v of nv in the CSVs and plots).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, json_lines, run, run_stdin, scratch_dir, stderr, stdout, test_data};

#[test]
fn root_planar_gives_a_mobile_base() {
    let o = run(&["info", "builtin:ur5", "--root", "planar", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(10), Some(9)));
    let root = &j["joints"][0];
    assert_eq!(
        (root["name"].as_str(), root["type"].as_str()),
        (Some("root_joint"), Some("planar"))
    );
    assert_eq!(
        (root["nq"].as_u64(), root["nv"].as_u64()),
        (Some(4), Some(3))
    );
    assert_eq!(j["coordinate_names"][2], "root_joint.cos");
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

#[test]
fn simulate_and_report_step_floating_and_planar_bases() {
    let dir = scratch_dir("planar-sim");
    for f in ["free_body.toml", "ur5_robot.urdf"] {
        std::fs::copy(test_data(&format!("joints/{f}")), dir.join(f)).unwrap();
    }
    let fall = dir.join("fall.toml");
    std::fs::write(
        &fall,
        r#"format = "nullspace-scenario"
version = 1
name = "fall"
model = "free_body.toml"
[initial]
v = [1, 0, 0.5, 0, 0, 2]
[input]
type = "constant"
u = [0, 0, 0, 0, 0, 0]
[simulation]
dt = 0.001
duration = 0.5
sample_dt = 0.25
"#,
    )
    .unwrap();
    let out = dir.join("fall-out");
    let o = run(&[
        "simulate",
        fall.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    // t, q (7), v (6), u (6), constraint force (6), energy
    assert_eq!(header.len(), 1 + 7 + 6 + 6 + 6 + 1, "{header:?}");
    assert_eq!(header[7], "root.qw");
    assert_eq!(header[8], "root.vx_dot");
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // t = 0.5: z = 0.5 · 0.5 − ½ 9.81 · 0.25, qz = sin(0.5)
    assert!(
        (last[3] - (0.25 - 0.5 * 9.81 * 0.25)).abs() < 1e-9,
        "{last:?}"
    );
    assert!((last[6] - 0.5f64.sin()).abs() < 1e-9, "{last:?}");
    assert!(out.join("qdot.svg").exists());
    // CLIK through the report on a mobile ur5
    let drive = dir.join("drive.toml");
    std::fs::write(
        &drive,
        r#"format = "nullspace-scenario"
version = 1
name = "drive"
model = "ur5_robot.urdf"
model_options = { root = "planar" }
[[tasks]]
name = "tool"
type = "position"
frame = "tool0"
target = [1.2, 1.0, 0.4]
gain = 4.0
[initial]
q = [0, 0, 1, 0, 0, -1.2, 1.2, 0, 0, 0]
[clik]
duration = 3.0
"#,
    )
    .unwrap();
    let out = dir.join("drive-out");
    let o = run(&[
        "report",
        drive.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("converged"), "{}", stdout(&o));
    assert!(out.join("index.html").exists());
    // analyze: the CLIK step's box and bound lists are per velocity (nv = 9 < nq = 10)
    for extra in [None, Some("--json")] {
        let mut args = vec!["analyze", drive.to_str().unwrap()];
        args.extend(extra);
        let o = run(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    }
}
