//! Drives the real `nullspace` binary: every command, and the errors a user can make.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{bin, run, run_stdin, stderr, stdout};

use serde_json::Value;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

fn repo(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn temp_file(name: &str, text: &str) -> String {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "nullspace-cli-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// A fresh scratch folder path `NAME` (not created).
fn temp_dir(name: &str) -> PathBuf {
    let keep = temp_file("keep", "");
    std::path::Path::new(&keep).parent().unwrap().join(name)
}

/// The number ending the last line of `s` that contains `needle` (a demo's closing error).
#[track_caller]
fn closing_error(s: &str, needle: &str) -> f64 {
    let last = s.lines().rfind(|l| l.contains(needle)).unwrap();
    last.split_whitespace().last().unwrap().parse().unwrap()
}

#[track_caller]
fn assert_input_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {}", stderr(o));
    assert!(
        stdout(o).is_empty(),
        "no output on error, got: {}",
        stdout(o)
    );
    assert!(
        stderr(o).contains(needle),
        "stderr should mention '{needle}': {}",
        stderr(o)
    );
}

/// An SVG that parses as XML, with text (axis labels, legend) in it.
#[track_caller]
fn assert_svg(text: &str) {
    let doc = roxmltree::Document::parse(text).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let texts = doc.descendants().filter(|n| n.has_tag_name("text")).count();
    assert!(texts >= 4, "labels and legend: {texts} text elements");
}

#[test]
fn demo_runs_on_embedded_defaults() {
    let dir = temp_dir("report");
    let o = run(&["demo", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("Exercise 1") && s.contains("J1") && s.contains("relative angles"),
        "{s}"
    );
    assert!(closing_error(&s, "agrees with the exam's closed forms") < 1e-12);
    // the two tasks: every class of the exam, the CLIK comparison and the map
    assert!(s.contains("regular: every task has full rank"), "{s}");
    assert!(s.contains("task singularity: task 'p' is singular"), "{s}");
    assert!(
        s.contains("task singularity: task 'y_a' is singular"),
        "{s}"
    );
    assert_eq!(
        s.matches("algorithmic singularity: each task can be executed separately")
            .count(),
        3,
        "{s}"
    );
    assert!(
        s.contains("exact:  diverged") && s.contains("damped: completed"),
        "{s}"
    );
    for f in [
        "clik_exact.csv",
        "clik_damped.csv",
        "clik_qdot.svg",
        "clik_errors.svg",
        "clik_sigma.svg",
        "singularities.csv",
        "singularities.svg",
    ] {
        let p = dir.join(f);
        let text = std::fs::read_to_string(&p).unwrap();
        if f.ends_with(".svg") {
            assert_svg(&text);
        } else {
            assert!(text.lines().count() > 100, "{f} has data");
        }
    }
}

#[test]
fn info_json_lists_joints_in_q_order_and_frames() {
    let o = run(&["info", "builtin:planar3r-absolute", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(
        v["joints"],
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

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    assert_input_error(
        &run(&["info", "/no/such/model.urdf"]),
        "/no/such/model.urdf",
    );
    let f = temp_file(
        "broken.urdf",
        "<robot name=\"r\">\n<link name=\"a\">\n</robot>\n",
    );
    assert_input_error(&run(&["info", &f]), "broken.urdf:3:");
    let f = temp_file(
        "broken.toml",
        "format = \"nullspace-model\"\nversion = 1\nname = \"x\"\n[[links]\n",
    );
    assert_input_error(&run(&["info", &f]), "broken.toml:4:");
    let f = temp_file(
        "orphan.urdf",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"ghost\"/><child link=\"b\"/></joint></robot>",
    );
    assert_input_error(&run(&["info", &f]), "parent link 'ghost' does not exist");
    let f = temp_file(
        "heavy.urdf",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"-2\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
    );
    assert_input_error(&run(&["info", &f]), "link 'b'");
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--param", "zz=1"]),
        "unknown parameter 'zz'",
    );
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--param", "d=abc"]),
        "'abc' is not a number",
    );
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--gravity", "0,1"]),
        "--gravity",
    );
    assert_input_error(
        &run(&["info", "builtin:rp-line", "--lock", "elbow=0"]),
        "unknown joint 'elbow'",
    );
    assert_input_error(
        &run(&["info", "builtin:ur5", "--coordinates", "absolute"]),
        "parallel revolute axes",
    );
    assert_input_error(
        &run(&["info", "builtin:nope"]),
        "unknown built-in model 'nope'",
    );
    assert_input_error(
        &run(&[
            "eval",
            "builtin:rp-line",
            "--states",
            "/no/such/states.jsonl",
        ]),
        "states.jsonl",
    );
    // clap errors are exit code 2 as well
    assert_eq!(run(&["info"]).status.code(), Some(2));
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

#[test]
fn demo_exercise_2_matches_the_exam() {
    let o = run(&["demo"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    let ex2 = &s[s.find("Exercise 2").expect("exercise 2 is printed")..];
    assert!(
        ex2.contains("B = diag(I1 + I2 + m2 (q2 − d)², m2)"),
        "{ex2}"
    );
    assert_eq!(ex2.matches("computed (CRBA)").count(), 3, "{ex2}");
    assert!(closing_error(ex2, "B and c agree with the exam's closed forms") < 1e-12);
}

#[test]
fn analyze_reports_the_exam_in_text_and_json() {
    let o = run(&[
        "analyze",
        "builtin:ex1",
        "--q",
        "0.5235987755982988,2.0943951023931953,1.5707963267948966",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("algorithmic singularity") && s.contains("det J_E = 0.000000"),
        "{s}"
    );
    assert!(s.contains("q̇ (exact)"), "{s}");
    let o = run(&[
        "analyze",
        &repo("examples/seed/ex1_planar3r.toml"),
        "--json",
        "--task-velocity",
        "y_a=0.5",
        "--method",
        "damped",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["method"], "damped");
    assert_eq!(v["tasks"][0]["name"], "p");
    assert_eq!(v["tasks"][0]["rank"], 2);
    assert_eq!(v["tasks"][1]["jacobian"].as_array().unwrap().len(), 1);
    assert_eq!(v["levels"][1]["projected_rank"], 1);
    assert!(v["levels"][1]["projected_sigma_min"].as_f64().unwrap() > 0.0);
    assert!(
        (v["extended"]["det"].as_f64().unwrap() + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12
    );
    assert_eq!(v["classification"]["kind"], "regular");
    assert_eq!(v["qdot"].as_array().unwrap().len(), 3);
    // the second task achieves the requested 0.5
    assert!((v["achieved"][1][0].as_f64().unwrap() - 0.5).abs() < 1e-9);
    // a J1 singularity, through q given as names of the exam
    let o = run(&["analyze", "builtin:ex1", "--q", "0,0,0", "--json"]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["classification"]["kind"], "task_singular");
    assert_eq!(v["classification"]["tasks"], serde_json::json!(["p"]));
    assert!(!stdout(&o).contains("NaN"));
}

/// The closed-form singular loci next to the numbers: text, JSON, and `--no-closed-form`.
#[test]
fn analyze_states_the_closed_form_singular_loci() {
    let s = stdout(&run(&["analyze", "builtin:ex1"]));
    for line in [
        "det J_E = 0 where c3 = 0 or sin(q2 - q1) = 0",
        "det(J1 J1ᵀ) = 0 where sin(q2 - q1) = sin(q3 - q1) = sin(q3 - q2) = 0 (task 'p')",
        "det(J2 J2ᵀ) = 0 where c1 = c2 = 0 (task 'y_a')",
    ] {
        assert!(s.contains(line), "{line}\n{s}");
    }
    let v: Value =
        serde_json::from_str(&stdout(&run(&["analyze", "builtin:ex1", "--json"]))).unwrap();
    let loci = v["closed_form_singular_loci"].as_array().unwrap();
    assert_eq!(loci.len(), 3);
    assert_eq!(loci[2]["task"], "y_a");
    assert_eq!(loci[2]["zero_where"], "c1 = c2 = 0");
    let s = stdout(&run(&["analyze", "builtin:ex1", "--no-closed-form"]));
    assert!(!s.contains("closed-form"), "{s}");
}

#[test]
fn analyze_bad_input() {
    assert_input_error(
        &run(&["analyze", "builtin:ex1", "--q", "0,1"]),
        "expected 3 values",
    );
    assert_input_error(
        &run(&["analyze", "builtin:ex1", "--q", "0,nan,1"]),
        "not finite",
    );
    assert_input_error(&run(&["analyze", "builtin:ex1", "--q", ""]), "empty");
    assert_input_error(
        &run(&["analyze", "builtin:ex1", "--task-velocity", "zz=1"]),
        "unknown task 'zz'",
    );
    assert_input_error(
        &run(&["analyze", "builtin:ex1", "--task-velocity", "p=1"]),
        "dimension 2",
    );
    assert_input_error(
        &run(&["analyze", "builtin:ex1", "--method", "magic"]),
        "exact, damped, sns or osns",
    );
    assert_input_error(
        &run(&["analyze", "builtin:ex1", "--param", "nope=1"]),
        "unknown parameter 'nope'",
    );
    let head = "format = \"nullspace-scenario\"\nversion = 1\nname = \"s\"\nmodel = \"builtin:planar3r-absolute\"\n";
    let f = temp_file(
        "typo.toml",
        &format!(
            "{head}[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee\"\ncomponnets = \"xy\"\n"
        ),
    );
    assert_input_error(&run(&["analyze", &f]), "typo.toml:9");
    let f = temp_file(
        "frame.toml",
        &format!("{head}[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"nowhere\"\n"),
    );
    assert_input_error(&run(&["analyze", &f]), "unknown frame 'nowhere'");
    let f = temp_file(
        "comp.toml",
        &format!(
            "{head}[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee\"\ncomponents = \"xw\"\n"
        ),
    );
    assert_input_error(&run(&["analyze", &f]), "use x, y and z");
    let f = temp_file("empty.toml", &format!("{head}tasks = []\n"));
    assert_input_error(&run(&["analyze", &f]), "empty");
    let f = temp_file(
        "vel.toml",
        &format!(
            "{head}[[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee\"\ncomponents = \"xy\"\nvelocity = [1]\n"
        ),
    );
    assert_input_error(&run(&["analyze", &f]), "expected length 2");
}

#[test]
fn singularities_writes_a_map_and_csv() {
    let dir = temp_dir("sing");
    let o = run(&[
        "singularities",
        "builtin:ex1",
        "--sweep",
        "q2,q3",
        "--fix",
        "q1=0.3",
        "--grid",
        "41",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(dir.join("singularities.svg")).unwrap();
    assert_svg(&svg);
    assert!(svg.contains("algorithmic") && svg.contains("task singular"));
    let csv = std::fs::read_to_string(dir.join("singularities.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with(
            "joint2,joint3,sigma_min_task_p,sigma_min_task_y_a,sigma_min_level_1_projected"
        ),
        "{header}"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 41 * 41);
    // on the line q3 = π/2 − the grid passes near it — the class is algorithmic, and σ(J2 P1) is small there
    let near: Vec<&Vec<&str>> = rows
        .iter()
        .filter(|r| {
            (r[1].parse::<f64>().unwrap() - std::f64::consts::FRAC_PI_2).abs() < 0.08
                && r[0].parse::<f64>().unwrap().abs() > 1.0
                && (r[0].parse::<f64>().unwrap() - 0.3).abs() > 0.5
        })
        .collect();
    assert!(!near.is_empty());
    // (column 8, after the condition number: exactly on the line or in its near band)
    assert!(
        near.iter()
            .all(|r| r[8] == "algorithmic_singular" || r[8] == "near_algorithmic_singular"),
        "{near:?}"
    );
    assert_input_error(
        &run(&["singularities", "builtin:ex1", "--sweep", "q2"]),
        "two coordinates",
    );
    assert_input_error(
        &run(&["singularities", "builtin:ex1", "--sweep", "q2,q9"]),
        "unknown coordinate 'q9'",
    );
    assert_input_error(
        &run(&[
            "singularities",
            "builtin:ex1",
            "--sweep",
            "q2,q3",
            "--grid",
            "1",
        ]),
        "--grid",
    );
}

#[test]
fn constrained_reports_the_exam_matrices() {
    let o = run(&[
        "constrained",
        &repo("examples/seed/ex2_rp_line.toml"),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in [
        "B",
        "c",
        "A",
        "Adot",
        "Adot_qdot",
        "A_B_pinv",
        "projector",
        "qdd",
        "lambda",
        "h",
    ] {
        assert!(!v[key].is_null(), "key {key}");
    }
    assert_eq!(v["B"].as_array().unwrap().len(), 2);
    assert_eq!(v["A"].as_array().unwrap().len(), 1);
    assert_eq!(v["A_B_pinv"].as_array().unwrap().len(), 2);
    assert_eq!(v["lambda"].as_array().unwrap().len(), 1);
    // the exam's A = [−q2 sin q1, cos q1] at the scenario's initial state
    let q = [0.3f64, 0.8 / 0.3f64.cos()];
    let a: Vec<f64> = v["A"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((a[0] + q[1] * q[0].sin()).abs() < 1e-12 && (a[1] - q[0].cos()).abs() < 1e-12);
    assert!(v["kkt_vs_projection_max_difference"].as_f64().unwrap() < 1e-10);
    // --q, --v, --u and --param
    let o = run(&[
        "constrained",
        "builtin:ex2",
        "--q",
        "0,1",
        "--v",
        "0,0",
        "--u",
        "1,0",
        "--param",
        "k=1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("A_B^#") && stdout(&o).contains("λ ="),
        "{}",
        stdout(&o)
    );
}

#[test]
fn simulate_writes_trajectory_summary_and_plots() {
    let dir = temp_dir("sim");
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--out",
        dir.to_str().unwrap(),
        "--param",
        "k=0.9",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("max |h|"), "{}", stdout(&o));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,joint1,joint2,joint1_dot,joint2_dot,u_joint1,u_joint2,lambda_line"),
        "{header}"
    );
    assert!(header.ends_with(",energy"));
    assert_eq!(csv.lines().count(), 202);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["outcome"], "completed");
    assert!(summary["max_abs_h"].as_f64().unwrap() < 1e-10);
    for f in ["q.svg", "qdot.svg", "lambda.svg", "h.svg", "energy.svg"] {
        assert_svg(&std::fs::read_to_string(dir.join(f)).unwrap());
    }
    // the end-effector stays on x = 0.9: q2 cos q1 in the last row
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((last[2] * last[1].cos() - 0.9).abs() < 1e-9);
}

/// `--duration`, `--dt`, `--integrator` replace the file's settings and are checked as they
/// are; runs too long to finish are refused up front, with nothing written.
#[test]
fn simulate_settings_from_the_command_line() {
    let dir = temp_dir("sim-overrides");
    let d = dir.to_str().unwrap();
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--duration",
        "0.5",
        "--dt",
        "0.002",
        "--json",
        "--out",
        d,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(summary["summary"]["steps"], 250, "{summary}");
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count(), 52); // header + t = 0, 0.01, …, 0.5
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--integrator",
        "rk45",
        "--json",
        "--out",
        d,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(
        summary["summary"]["steps"].as_u64().unwrap() < 2000,
        "{summary}"
    ); // adaptive
    let fresh = temp_dir("sim-refused");
    let f = fresh.to_str().unwrap();
    for (args, needle) in [
        (vec!["--dt", "0"], "simulation.dt"),
        (
            vec!["--integrator", "euler"],
            "expected rk4, symplectic_euler or rk45",
        ),
        (vec!["--duration", "1e9"], "steps (duration / dt)"),
        (
            vec!["--duration", "1e5", "--integrator", "rk45"],
            "raise sample_dt",
        ),
    ] {
        let mut all = vec!["simulate", "builtin:ex2", "--out", f];
        all.extend(args);
        assert_input_error(&run(&all), needle);
        assert!(!fresh.join("trajectory.csv").exists());
    }
}

#[test]
fn dynamic_scenario_bad_input() {
    let head =
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"s\"\nmodel = \"builtin:rp-line\"\n";
    let f = temp_file(
        "syntax.toml",
        &format!(
            "{head}[[constraints]]\nname = \"c\"\ntype = \"formula\"\nexpression = \"q2*cos(q1 - k\"\n"
        ),
    );
    assert_input_error(
        &run(&[
            "constrained",
            &f,
            "--q",
            "0.3,1",
            "--v",
            "0,0",
            "--u",
            "0,0",
        ]),
        "column",
    );
    let f = temp_file(
        "unknown.toml",
        &format!(
            "{head}[[constraints]]\nname = \"c\"\ntype = \"formula\"\nexpression = \"q2*cos(q1) - kk\"\n"
        ),
    );
    assert_input_error(
        &run(&[
            "constrained",
            &f,
            "--q",
            "0.3,1",
            "--v",
            "0,0",
            "--u",
            "0,0",
        ]),
        "kk",
    );
    let f = temp_file(
        "infeasible.toml",
        &format!(
            "{head}[[constraints]]\nname = \"c\"\ntype = \"formula\"\nexpression = \"q2^2 + 1\"\n[input]\nu = [0, 0]\n"
        ),
    );
    assert_input_error(
        &run(&["simulate", &f, "--out", "/tmp/nullspace-never-written"]),
        "infeasible",
    );
    assert!(!std::path::Path::new("/tmp/nullspace-never-written/trajectory.csv").exists());
    let f = temp_file(
        "key.toml",
        &format!("{head}[[constraints]]\nname = \"c\"\ntype = \"formula\"\nexpresion = \"q1\"\n"),
    );
    assert_input_error(&run(&["constrained", &f]), "key.toml:8");
    assert_input_error(
        &run(&["constrained", "builtin:ex2", "--q", "0.3"]),
        "expected 2 values",
    );
    assert_input_error(&run(&["constrained", "builtin:ex1"]), "no [[constraints]]");
}

#[test]
fn report_writes_a_self_contained_page() {
    let dir = temp_dir("report-ex1");
    let o = run(&["report", "builtin:ex1", "--out", dir.to_str().unwrap()]);
    // ex1's tasks cannot both be tracked: the runs end far from the references (exit code 3)
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.matches("<svg").count() >= 5, "plots inline");
    assert!(
        html.contains("const ANIMS") && html.contains("<canvas"),
        "the animation"
    );
    assert!(
        !html.contains("http://")
            || html.matches("http://").count()
                == html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count(),
        "no network access but the SVG namespace"
    );
    assert!(!html.contains("NaN"));
    // every inline SVG is well-formed XML
    for chunk in html.split("<svg").skip(1) {
        let end = chunk.find("</svg>").unwrap();
        assert_svg(&format!("<svg{}</svg>", &chunk[..end]));
    }
    assert!(dir.join("clik_exact.csv").exists() && dir.join("singularities.csv").exists());
    let o = run(&[
        "report",
        "builtin:ex2",
        "--out",
        dir.join("ex2").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(dir.join("ex2/index.html")).unwrap();
    assert!(html.contains("simulation") && html.matches("<svg").count() >= 5);
}

/// The values of a `data-NAME` attribute in a page, in order.
fn data_attribute(html: &str, name: &str) -> Vec<u64> {
    html.split(&format!("data-{name}=\""))
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].parse().unwrap())
        .collect()
}

/// The chromium binary, if the machine has one.
fn chromium() -> Option<String> {
    if let Ok(p) = std::env::var("CHROMIUM") {
        return Some(p);
    }
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .find(|p| std::path::Path::new(p).exists())
    .map(|p| p.to_string())
}

/// The report in a real browser (headless Chromium): no JavaScript error, the plots and the
/// animation are there, the animation advances when played, and a screenshot is not blank.
/// `.ci/run` installs Chromium and sets NULLSPACE_REQUIRE_BROWSER=1, so that CI never skips it.
#[test]
fn report_in_a_headless_browser() {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var("NULLSPACE_REQUIRE_BROWSER").is_err(),
            "NULLSPACE_REQUIRE_BROWSER is set but no chromium was found"
        );
        eprintln!("no chromium on this machine: the browser test is skipped");
        return;
    };
    let out = temp_file("keep", "");
    let base = std::path::Path::new(&out).parent().unwrap().to_path_buf();
    let dir = base.join("report-browser");
    let o = run(&["report", "builtin:ex1", "--out", dir.to_str().unwrap()]);
    assert!(o.status.code() == Some(3), "{}", stderr(&o)); // not converged, page written
    let url = format!("file://{}#play", dir.join("index.html").display());
    let flags = |profile: &str| -> Vec<String> {
        [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([format!("--user-data-dir={}", base.join(profile).display())])
        .collect()
    };
    let dom = Command::new(&browser)
        .args(flags("chrome-dom"))
        .args(["--virtual-time-budget=3000", "--dump-dom", &url])
        .output()
        .unwrap();
    if !dom.status.success() && std::env::var("NULLSPACE_REQUIRE_BROWSER").is_err() {
        eprintln!("chromium does not start on this machine: the browser test is skipped");
        return;
    }
    let (html, log) = (
        String::from_utf8_lossy(&dom.stdout).to_string(),
        String::from_utf8_lossy(&dom.stderr).to_string(),
    );
    assert!(!log.contains("Uncaught"), "JavaScript errors:\n{log}");
    assert!(
        html.matches("<svg").count() >= 5 && html.contains("<canvas"),
        "plots and animation present"
    );
    let frames = data_attribute(&html, "frame");
    assert!(
        !frames.is_empty() && frames.iter().all(|&f| f > 0),
        "the animation advanced: frames {frames:?}"
    );
    // the drawing: exact and damped side by side, each with its 4 links (base, 3 links), the
    // triads of the task frames ee and point_a, and the targets of p (a point) and y_a (a line)
    assert_eq!(data_attribute(&html, "links"), [8], "links drawn");
    assert_eq!(data_attribute(&html, "triads"), [4], "task frames drawn");
    assert_eq!(data_attribute(&html, "targets"), [4], "task targets drawn");
    // a constrained simulation draws its constraint: the exam's line x = k
    let ex2 = base.join("report-browser-ex2");
    let o = run(&["report", "builtin:ex2", "--out", ex2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dom = Command::new(&browser)
        .args(flags("chrome-dom-ex2"))
        .args([
            "--virtual-time-budget=2000",
            "--dump-dom",
            &format!("file://{}#play", ex2.join("index.html").display()),
        ])
        .output()
        .unwrap();
    let (html2, log) = (
        String::from_utf8_lossy(&dom.stdout).to_string(),
        String::from_utf8_lossy(&dom.stderr).to_string(),
    );
    assert!(!log.contains("Uncaught"), "JavaScript errors:\n{log}");
    assert!(
        data_attribute(&html2, "frame")[0] > 0,
        "the simulation plays"
    );
    assert_eq!(
        data_attribute(&html2, "guides"),
        [1],
        "the line x = k drawn"
    );
    assert_eq!(
        data_attribute(&html2, "triads"),
        [1],
        "the end-effector frame drawn"
    );
    let shot = base.join("report.png");
    let o = Command::new(&browser)
        .args(flags("chrome-shot"))
        .args([
            format!("--screenshot={}", shot.display()),
            "--window-size=1000,1400".to_string(),
            url,
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = std::fs::read(&shot).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "a PNG");
    // a blank 1000×1400 page compresses to a few kB; plots, text and the robot do not
    assert!(
        png.len() > 30_000,
        "screenshot of {} bytes looks blank",
        png.len()
    );
}

/// The subcommands `nullspace --help` lists, but `help`.
fn subcommands() -> Vec<String> {
    let help = stdout(&run(&["--help"]));
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        // a wrapped description continues further in
        .filter(|l| !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

/// Every line of a text output within 100 terminal columns (a combining mark, as the dot
/// of q̇, takes none).
#[track_caller]
fn assert_fits_100_columns(what: &str, text: &str) {
    for line in text.lines() {
        let columns = line
            .chars()
            .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
            .count();
        assert!(
            columns <= 100,
            "{what}: a line of {columns} columns:\n{line}"
        );
    }
}

/// Issue 6 §4: `--help` of every command ends with examples; each example runs (in a
/// scratch folder), and its text output, like the help, fits 100 columns.
#[test]
fn every_command_has_examples_that_run_and_fit_100_columns() {
    let commands = subcommands();
    assert!(commands.len() >= 11, "{commands:?}");
    assert_fits_100_columns("nullspace --help", &stdout(&run(&["--help"])));
    let dir = temp_dir("examples");
    std::fs::create_dir_all(&dir).unwrap();
    for c in &commands {
        let help = stdout(&run(&[c, "--help"]));
        assert_fits_100_columns(&format!("nullspace {c} --help"), &help);
        let examples: Vec<&str> = help
            .lines()
            .skip_while(|l| l.trim() != "Examples:")
            .skip(1)
            .take_while(|l| !l.trim().is_empty())
            .map(str::trim)
            .collect();
        assert!(
            !examples.is_empty(),
            "`nullspace {c} --help` has no Examples: block:\n{help}"
        );
        for example in examples {
            let (input, line) = match example.split_once(" | ") {
                Some((echo, rest)) => (
                    Some(
                        echo.trim_start_matches("echo ")
                            .trim_matches('\'')
                            .to_string(),
                    ),
                    rest,
                ),
                None => (None, example),
            };
            let mut args: Vec<String> = line.split_whitespace().map(String::from).collect();
            assert_eq!(args.remove(0), "nullspace", "{example}");
            assert_eq!(&args[0], c, "{example}");
            if c == "bench" {
                // a quick measurement: the tests run a debug build
                args.extend(
                    ["--batches", "1", "--batch-ms", "1", "--samples", "10"].map(String::from),
                );
            }
            let mut child = bin()
                .args(&args)
                .current_dir(&dir)
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let stdin = child.stdin.take().unwrap();
            if let Some(text) = input {
                let mut stdin = stdin;
                writeln!(stdin, "{text}").unwrap();
            }
            let o = child.wait_with_output().unwrap();
            // exit code 3: a run that ended as reported but not as asked (a CLIK run of
            // `report` that did not converge), a documented outcome
            let reported = o.status.code() == Some(3) && stdout(&o).contains("NOT CONVERGED");
            assert!(
                o.status.success() || reported,
                "`{example}`: {}",
                stderr(&o)
            );
            let out = stdout(&o);
            assert!(!out.is_empty(), "`{example}` prints nothing");
            if args.iter().any(|a| a == "--json") {
                serde_json::from_str::<Value>(&out).unwrap();
            } else if c != "eval" && c != "solve" {
                // eval and solve answer in JSON Lines, one state or problem a line
                assert_fits_100_columns(example, &out);
            }
        }
    }
}

/// Text output of every built-in model and of a 7-joint robot's dynamics fits 100 columns.
#[test]
fn text_output_fits_100_columns_on_the_builtin_models() {
    for m in ["planar3r-absolute", "rp-line", "planar3r", "panda", "ur5"] {
        let model = format!("builtin:{m}");
        let o = run(&["info", &model]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_fits_100_columns(&format!("info {model}"), &stdout(&o));
    }
    let o = run(&[
        "dynamics",
        "builtin:panda",
        "--lock",
        "panda_finger_joint1,panda_finger_joint2",
        "--q",
        "0.1,-0.5,0.2,-2,0.3,1.6,0.8",
        "--v",
        "1,-1,1,-1,1,-1,1",
        "--a",
        "0.5,0.5,0.5,0.5,0.5,0.5,0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_fits_100_columns("dynamics of the panda", &stdout(&o));
}

/// Issue 6 §4: an error is one line that names what is wrong and where.
#[test]
fn errors_are_one_line() {
    let f = temp_file(
        "broken.toml",
        "format = \"nullspace-model\"\nversion = 1\nname = \"x\"\n[[links]\n",
    );
    for args in [
        vec!["info", "/no/such/model.urdf"],
        vec!["info", f.as_str()],
        vec!["dynamics", "builtin:rp-line", "--q", "1"],
        vec!["dynamics", "builtin:rp-line", "--q", "1,2", "--v", "1"],
        vec!["constrained", "builtin:ex2", "--q", "0.3"],
        vec!["analyze", "builtin:ex2"],
        vec!["report", "builtin:nope"],
        vec!["singularities", "builtin:ex1", "--sweep", "q2,q9"],
        vec!["info", "builtin:rp-line", "--param", "d=abc"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{args:?}: one line, got\n{err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        // no cause repeated
        let parts: Vec<&str> = err.trim_start_matches("error: ").split(": ").collect();
        for w in parts.windows(2) {
            assert_ne!(w[0], w[1], "{args:?}: {err}");
        }
    }
}

/// `demo --json`: the demo's numbers, as the text states them.
#[test]
fn demo_json_has_the_numbers() {
    let dir = temp_dir("demo-json");
    let o = run(&["demo", "--json", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let f = |path: &[&str]| path.iter().fold(&v, |v, k| &v[*k]).as_f64().unwrap();
    assert!(f(&["exercise1", "kinematics", "max_difference_from_exam"]) < 1e-12);
    assert!(f(&["exercise2", "dynamics", "max_difference_from_exam"]) < 1e-12);
    let ex1 = &v["exercise1"]["task_priority"];
    assert_eq!(ex1["configurations"].as_array().unwrap().len(), 6);
    let clik = &ex1["clik"];
    assert_eq!(clik["exact"]["completed"], false, "{clik}");
    assert_eq!(clik["damped"]["completed"], true, "{clik}");
    let c = &v["exercise2"]["constrained"];
    assert!(c["corrected_max_difference"].as_f64().unwrap() < 1e-12);
    assert!(c["printed_max_difference"].as_f64().unwrap() > 1e-3);
    assert!((c["final"]["x_ee"].as_f64().unwrap() - 0.8).abs() < 1e-9);
    assert!(dir.join("index.html").exists());
}
