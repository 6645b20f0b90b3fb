//! Issue 13 §1: a model with a spherical joint through `info`, `eval`, `dynamics` and `bench`
//! (q of length nq, v of length nv), and the commands that refuse it naming the joint.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, json_lines, run, run_stdin, stderr, stdout, test_data};

fn model() -> String {
    test_data("joints/spherical_chain.toml")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn info_lists_nq_nv_and_each_joints_indices() {
    let o = run(&["info", &model(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(7), Some(6)));
    let ball = &j["joints"][1];
    assert_eq!(ball["type"], "spherical");
    let sizes: Vec<u64> = ["nq", "nv", "idx_q", "idx_v"]
        .iter()
        .map(|k| ball[k].as_u64().unwrap())
        .collect();
    assert_eq!(sizes, [4, 3, 1, 1]);
    assert_eq!(j["coordinate_names"][4], "ball.qw");
    let text = run(&["info", &model()]);
    assert!(
        stdout(&text).contains("7 generalized coordinates (joint), 6 velocities"),
        "{}",
        stdout(&text)
    );
}

#[test]
fn eval_and_dynamics_take_q_of_nq_and_v_of_nv() {
    let lines = concat!(
        r#"{"q":[0.1,0,0,0,1,0.2,0.3],"frames":["tip"]}"#,
        "\n",
        r#"{"q":[0.1,0,0,0,1,0.2,0.3],"v":[0.1,0.2,0.3,0.4,0.5,0.6],"tau":[0,0,0,0,0,0],"fields":["aba","crba"]}"#,
        "\n"
    );
    let o = run_stdin(&["eval", &model(), "--states", "-"], lines);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = json_lines(&o);
    let jac = out[0]["frames"]["tip"]["jacobian"].as_array().unwrap();
    assert_eq!((jac.len(), jac[0].as_array().unwrap().len()), (6, 6));
    assert_eq!(f64s(&out[1]["aba"]).len(), 6);
    assert_eq!(out[1]["crba"].as_array().unwrap().len(), 6);
    // a quaternion that is not unit: an error naming the joint
    let bad = run_stdin(
        &["eval", &model(), "--states", "-"],
        r#"{"q":[0.1,0,0,0.5,1,0.2,0.3]}"#,
    );
    assert!(
        stdout(&bad).contains("spherical joint 'ball'"),
        "{}",
        stdout(&bad)
    );
    let d = run(&[
        "dynamics",
        &model(),
        "--q",
        "0.1,0,0,0,1,0.2,0.3",
        "--v",
        "0.1,0.2,0.3,0.4,0.5,0.6",
        "--json",
    ]);
    assert!(d.status.success(), "{}", stderr(&d));
    let wrong = run(&[
        "dynamics",
        &model(),
        "--q",
        "0.1,0,0,0,1,0.2,0.3",
        "--v",
        "0.1,0.2,0.3,0.4,0.5,0.6,0.7",
    ]);
    assert_eq!(wrong.status.code(), Some(2));
    assert!(
        stderr(&wrong).contains("--v: expected 6 values"),
        "{}",
        stderr(&wrong)
    );
}

#[test]
fn bench_runs_the_kernels_on_a_spherical_model() {
    let o = run(&[
        "bench",
        &model(),
        "--frame",
        "tip",
        "--samples",
        "4",
        "--only",
        "fk,jacobians,rnea,crba,aba,minv,coriolis_matrix",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for k in [
        "fk",
        "jacobians",
        "rnea",
        "crba",
        "aba",
        "minv",
        "coriolis_matrix",
    ] {
        assert!(
            stdout(&o).contains(&format!(" {k} ")),
            "{k} missing:\n{}",
            stdout(&o)
        );
    }
}

#[test]
fn ik_solves_a_spherical_model_in_nq_coordinates() {
    // issue 13 §1 (floating): IK steps q on the manifold now (it refused such models before)
    let o = run(&[
        "ik",
        &model(),
        "--frame",
        "tip",
        "--target",
        "0.2,0.1,0.6",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let q = f64s(&j["q"]);
    assert_eq!((j["status"].as_str(), q.len()), (Some("converged"), 7));
    let norm = q[1..5].iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-12, "{q:?}");
}

#[test]
fn root_free_flyer_gives_a_floating_base() {
    let o = run(&["info", "builtin:ur5", "--root", "free-flyer", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(13), Some(12)));
    let root = &j["joints"][0];
    assert_eq!(
        (root["name"].as_str(), root["type"].as_str()),
        (Some("root_joint"), Some("floating"))
    );
    assert_eq!(
        (root["nq"].as_u64(), root["nv"].as_u64()),
        (Some(7), Some(6))
    );
    // the base at (1, 2, 3), turned by π about z: the tool moves with it
    let line = r#"{"q":[1,2,3,0,0,1,0,0,0,0,0,0,0],"frames":["tool0"]}"#;
    let fixed = run_stdin(
        &["eval", "builtin:ur5", "--states", "-"],
        r#"{"q":[0,0,0,0,0,0],"frames":["tool0"]}"#,
    );
    let free = run_stdin(
        &[
            "eval",
            "builtin:ur5",
            "--root",
            "free-flyer",
            "--states",
            "-",
        ],
        line,
    );
    assert!(free.status.success(), "{}", stderr(&free));
    let p0 = f64s(&json_lines(&fixed)[0]["frames"]["tool0"]["translation"]);
    let p1 = f64s(&json_lines(&free)[0]["frames"]["tool0"]["translation"]);
    let want = [1.0 - p0[0], 2.0 - p0[1], 3.0 + p0[2]];
    assert!(
        p1.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{p1:?} vs {want:?}"
    );
    let bad = run(&["info", "builtin:ur5", "--root", "wheels"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("expected fixed, free-flyer or planar"),
        "{}",
        stderr(&bad)
    );
}

/// A joint without an axis (the free-flyer root, the ball) prints `-` in the joint table and
/// no axis in the tree; one-DoF joints keep theirs.
#[test]
fn info_prints_no_axis_for_free_flyer_and_spherical_joints() {
    let o = run(&["info", "builtin:ur5", "--root", "free-flyer"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let root = text
        .lines()
        .find(|l| l.trim_start().starts_with("0 ") && l.contains("floating"))
        .unwrap_or_else(|| panic!("no root line in\n{text}"));
    assert_eq!(root.split_whitespace().nth(3), Some("-"), "{root}");
    assert!(text.contains("(floating) → ["), "{text}");
    assert!(text.contains("(revolute z) → ["), "{text}");
    let ball = stdout(&run(&["info", &model()]));
    assert!(ball.contains("(spherical) → ["), "{ball}");
}
