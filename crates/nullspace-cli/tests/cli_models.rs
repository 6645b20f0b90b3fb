//! Drives the real `nullspace` binary: the model commands: `info`, `eval`, `bench`, `convert`, `dynamics` (split by topic from the former
//! `tests/cli.rs`; the tests keep their names).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod cli_support;
mod common;
use cli_support::{assert_input_error, repo, temp_file};
use common::{run, run_stdin, stderr, stdout};
use serde_json::Value;

#[test]
fn info_json_lists_joints_in_q_order_and_frames() {
    let o = run(&["info", "builtin:planar3r-absolute", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(
        v["coordinate_names"],
        serde_json::json!(["joint1", "joint2", "joint3"])
    );
    assert_eq!(v["nq"], 3);
    assert_eq!(v["coordinates"]["kind"], "absolute");
    let frames: Vec<&str> = v["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert!(frames.contains(&"point_a") && frames.contains(&"ee") && frames.contains(&"link2"));
    // locking and gravity on a URDF
    let o = run(&[
        "info",
        &repo("examples/urdf/panda.urdf"),
        "--json",
        "--lock",
        "panda_finger_joint1=0.01",
        "--gravity",
        "0,-9.81,0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["nq"], 7);
    assert_eq!(v["gravity"], serde_json::json!([0.0, -9.81, 0.0]));
    assert!(
        v["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("panda_finger_joint2"))
    );
    let o = run(&["info", "builtin:ur5"]);
    assert!(stdout(&o).contains("shoulder_pan_joint") && stdout(&o).contains("tree"));
}

#[test]
fn eval_answers_each_line_in_order() {
    let input = concat!(
        "{\"q\": [0, 0, 0], \"v\": [1, 0, 0], \"frames\": [\"ee\", \"point_a\"]}\n",
        "\n",
        "{\"q\": [0.1, 0.2]}\n",
        "{\"q\": [0.5, 0.5, 0.5], \"frames\": [\"nowhere\"]}\n",
        "{\"q\": [1, 2, 3], \"qdd\": []}\n",
        "not json\n",
        "{\"q\": [1.5707963267948966, 0, 0], \"frames\": [\"ee\"]}\n",
    );
    let o = run_stdin(
        &["eval", "builtin:planar3r-absolute", "--states", "-"],
        input,
    );
    assert_eq!(o.status.code(), Some(2), "a bad line makes the exit code 2");
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 6, "one output line per non-blank input line");
    let ee = &lines[0]["frames"]["ee"];
    assert_eq!(ee["translation"], serde_json::json!([3.0, 0.0, 0.0]));
    // absolute angles: J1 = [[-s1,-s2,-s3],[c1,c2,c3]] at 0
    assert_eq!(ee["jacobian"][1], serde_json::json!([1.0, 1.0, 1.0]));
    assert_eq!(ee["jacobian"].as_array().unwrap().len(), 6);
    assert!(ee["jacobian_world"].is_array() && ee["jacobian_local"].is_array());
    // drift with q̇1 = 1 at q = 0: centripetal acceleration of the first link's tip, −1 along x
    assert_eq!(
        ee["jdot_v"],
        serde_json::json!([-1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    );
    assert!(lines[0]["frames"]["point_a"].is_object());
    assert!(
        lines[1]["error"]
            .as_str()
            .unwrap()
            .contains("line 3: q: expected length 3, got 2")
    );
    assert!(
        lines[2]["error"]
            .as_str()
            .unwrap()
            .contains("unknown frame 'nowhere'")
    );
    assert!(
        lines[3]["error"]
            .as_str()
            .unwrap()
            .contains("unknown key \"qdd\"")
    );
    assert!(
        lines[4]["error"]
            .as_str()
            .unwrap()
            .contains("line 6: not valid JSON")
    );
    let t = lines[5]["frames"]["ee"]["translation"].as_array().unwrap();
    assert!(
        (t[0].as_f64().unwrap() - 2.0).abs() < 1e-15
            && (t[1].as_f64().unwrap() - 1.0).abs() < 1e-15
    );
    // all good lines: exit 0; a file works like stdin; default frames are all frames
    let f = temp_file("states.jsonl", "{\"q\": [0.3, 0.2]}\n");
    let o = run(&["eval", "builtin:rp-line", "--states", &f]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["frames"].as_object().unwrap().len(), 6);
    // non-finite values are errors
    let o = run_stdin(
        &["eval", "builtin:rp-line", "--states", "-"],
        "{\"q\": [0.3, 1e999]}\n",
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stdout(&o).contains("error"), "{}", stdout(&o));
}

/// The kernels `bench --help` lists under "Kernels", in their order: the one list, kept in
/// the CLI (`commands/bench/kernels.rs`).
fn bench_kernels() -> Vec<String> {
    let o = run(&["bench", "--help"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let help = stdout(&o);
    let table = help
        .split_once("\nKernels")
        .expect("a Kernels section in bench --help")
        .1;
    // a kernel's line is `  NAME  what it does` (a wrapped description has single spaces)
    table
        .lines()
        .skip(1)
        .filter_map(|l| l.strip_prefix("  ")?.split_once("  "))
        .map(|(name, _)| name)
        .filter(|w| {
            !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        })
        .map(str::to_string)
        .collect()
}

#[test]
fn bench_prints_the_harness_format() {
    let o = run(&[
        "bench",
        "builtin:ur5",
        "--samples",
        "10",
        "--batches",
        "3",
        "--batch-ms",
        "1",
        "--frame",
        "tool0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<String> = stdout(&o)
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect();
    let algorithms: Vec<&str> = lines.iter().map(|l| l.split(' ').nth(2).unwrap()).collect();
    // every kernel of the list `bench --help` prints, in its order (ur5 runs them all)
    assert_eq!(algorithms, bench_kernels());
    assert!(algorithms.contains(&"constrained_fd_full") && algorithms.len() >= 14);
    for l in &lines {
        let parts: Vec<&str> = l.split(' ').collect();
        assert_eq!(parts.len(), 4, "{l}");
        assert_eq!(parts[0], "ur5");
        assert_eq!(parts[1], "6");
        assert!(parts[3].parse::<f64>().unwrap() > 0.0);
    }
    let o = run(&[
        "bench",
        &repo("examples/urdf/panda.urdf"),
        "--lock",
        "panda_finger_joint1,panda_finger_joint2",
        "--samples",
        "5",
        "--batches",
        "1",
        "--batch-ms",
        "1",
        "--only",
        "fk",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).lines().any(|l| l.starts_with("panda 7 fk ")),
        "{}",
        stdout(&o)
    );
    assert_input_error(
        &run(&["bench", "builtin:ur5", "--frame", "nope"]),
        "unknown frame 'nope'",
    );
}

#[test]
fn convert_writes_a_model_that_reads_back() {
    let o = run(&["convert", "builtin:rp-line", "--param", "d=0.4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("d = 0.4"), "{text}");
    let f = temp_file("rp.toml", &text);
    let o = run(&["info", &f, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["bodies"][2]["com"][0], -0.4);
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn eval_adds_dynamics_when_the_line_has_v_a_or_tau() {
    let input = concat!(
        "{\"q\": [0.3, 1.0], \"frames\": []}\n",
        "{\"q\": [0.3, 1.0], \"v\": [0.7, -0.4], \"a\": [0.5, 0.1], \"frames\": []}\n",
        "{\"q\": [0.3, 1.0], \"v\": [0.7, -0.4], \"tau\": [1.0, 2.0], \"frames\": []}\n",
        "{\"q\": [0.3, 1.0], \"tau\": [1.0, 2.0]}\n",
        "{\"q\": [0.3, 1.0], \"v\": [0.7], \"a\": [0.5, 0.1]}\n",
    );
    let o = run_stdin(&["eval", "builtin:rp-line", "--states", "-"], input);
    assert_eq!(o.status.code(), Some(2), "two bad lines");
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 5);
    // q only: kinematics only, as before
    assert_eq!(lines[0].as_object().unwrap().len(), 1);
    // the exam's closed forms (I1 = 0.5, I2 = 0.2, m2 = 2, d = 0.25)
    let (r, v, a) = (0.75, [0.7, -0.4], [0.5, 0.1]);
    let b11 = 0.7 + 2.0 * r * r;
    let c = [2.0 * 2.0 * r * v[0] * v[1], -2.0 * r * v[0] * v[0]];
    let l = &lines[1];
    let crba: Vec<Vec<f64>> = l["crba"].as_array().unwrap().iter().map(numbers).collect();
    assert!((crba[0][0] - b11).abs() < 1e-12 && (crba[1][1] - 2.0).abs() < 1e-12);
    assert!(crba[0][1].abs() < 1e-12 && crba[1][0].abs() < 1e-12);
    let nle = numbers(&l["nle"]);
    assert!((nle[0] - c[0]).abs() < 1e-12 && (nle[1] - c[1]).abs() < 1e-12);
    let rnea = numbers(&l["rnea"]);
    assert!((rnea[0] - (b11 * a[0] + c[0])).abs() < 1e-12);
    assert!((rnea[1] - (2.0 * a[1] + c[1])).abs() < 1e-12);
    let minv: Vec<Vec<f64>> = l["minverse"]
        .as_array()
        .unwrap()
        .iter()
        .map(numbers)
        .collect();
    assert!((minv[0][0] - 1.0 / b11).abs() < 1e-12 && (minv[1][1] - 0.5).abs() < 1e-12);
    let cm: Vec<Vec<f64>> = l["coriolis_matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(numbers)
        .collect();
    // Christoffel: C11 = m2 (q2 − d) q̇2, C12 = m2 (q2 − d) q̇1 = −C21, C22 = 0
    assert!((cm[0][0] - 2.0 * r * v[1]).abs() < 1e-12);
    assert!((cm[0][1] - 2.0 * r * v[0]).abs() < 1e-12 && (cm[1][0] + cm[0][1]).abs() < 1e-12);
    let t = l["kinetic_energy"].as_f64().unwrap();
    assert!((t - 0.5 * (b11 * v[0] * v[0] + 2.0 * v[1] * v[1])).abs() < 1e-12);
    assert!(l["potential_energy"].as_f64().unwrap().abs() < 1e-12);
    assert_eq!(numbers(&l["gravity"]).len(), 2);
    assert!(l.get("aba").is_none(), "aba needs tau");
    let l = &lines[2];
    let qdd = numbers(&l["aba"]);
    assert!((qdd[0] - (1.0 - c[0]) / b11).abs() < 1e-12);
    assert!((qdd[1] - (2.0 - c[1]) / 2.0).abs() < 1e-12);
    assert!(l.get("rnea").is_none(), "rnea needs a");
    assert!(lines[3]["error"].as_str().unwrap().contains("need \"v\""));
    assert!(
        lines[4]["error"]
            .as_str()
            .unwrap()
            .contains("v: expected length 2, got 1")
    );
}

#[test]
fn dynamics_reports_text_and_json() {
    let o = run(&[
        "dynamics",
        "builtin:rp-line",
        "--q",
        "0.3,1.0",
        "--v",
        "0.7,-0.4",
        "--tau",
        "1,2",
        "--param",
        "m2=3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for needle in [
        "B(q), inertia matrix",
        "C(q, q̇), Coriolis matrix",
        "g(q), gravity",
        "q̈ = B⁻¹",
        "kinetic energy",
        "potential energy",
    ] {
        assert!(s.contains(needle), "missing '{needle}' in\n{s}");
    }
    // m2 = 3: b22 = 3
    assert!(s.contains("3.000000 ]"), "{s}");
    let o = run(&[
        "dynamics",
        &repo("examples/urdf/ur5_robot.urdf"),
        "--q=0.1,-0.5,0.8,0,0.3,0",
        "--a=0,0,0,0,0,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    // at rest with zero acceleration, τ is gravity
    let (tau, g) = (numbers(&v["rnea"]), numbers(&v["gravity"]));
    assert_eq!(tau.len(), 6);
    assert!(tau.iter().zip(&g).all(|(a, b)| (a - b).abs() < 1e-12));
    assert!(g.iter().any(|x| x.abs() > 1.0), "gravity acts on the UR5");
    assert_eq!(v["crba"].as_array().unwrap().len(), 6);
}

#[test]
fn dynamics_bad_input_exits_2() {
    let o = run(&["dynamics", "builtin:ur5", "--q", "0.1,0.2"]);
    assert_input_error(
        &o,
        "--q: expected 6 values (one per coordinate: shoulder_pan_joint",
    );
    let o = run(&["dynamics", "builtin:ur5", "--q", "0,0,0,0,0,NaN"]);
    assert_input_error(&o, "not finite");
    let o = run(&[
        "dynamics",
        "builtin:rp-line",
        "--q",
        "0,1",
        "--v",
        "0,0",
        "--tau",
        "1",
    ]);
    assert_input_error(
        &o,
        "--tau: expected 2 values (one per coordinate: joint1, joint2), got 1",
    );
    let o = run(&[
        "dynamics",
        "builtin:rp-line",
        "--q",
        "0,1",
        "--a",
        "0,0",
        "--tau",
        "0,0",
    ]);
    assert_eq!(o.status.code(), Some(2), "--a and --tau exclude each other");
    // a massless moving chain: B is singular, the error names the joint and the link
    let urdf = r#"<robot name="massless">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0.5 0 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="ghost"/>
  <joint name="shoulder" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="elbow" type="continuous"><parent link="arm"/><child link="ghost"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"#;
    let f = temp_file("massless.urdf", urdf);
    let o = run(&["dynamics", &f, "--q", "0.1,0.2"]);
    assert_input_error(&o, "joint 'elbow'");
    assert!(
        stderr(&o).contains("ghost") && stderr(&o).contains("singular"),
        "{}",
        stderr(&o)
    );
    let o = run_stdin(
        &["eval", &f, "--states", "-"],
        "{\"q\": [0.1, 0.2], \"v\": [0, 0], \"tau\": [1, 1], \"frames\": []}\n",
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stdout(&o).contains("ghost"), "{}", stdout(&o));
}
