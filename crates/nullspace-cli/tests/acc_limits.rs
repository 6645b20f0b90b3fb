//! Issue 12 §1 and §4 (acceleration level): `--limits FILE|SPEC` on the model commands,
//! acceleration limits in `info`, and `simulate` with task-space control under the model's
//! limits (`s1..sK` / `s_uniform` columns, the summary, `--no-limits`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, stdout};
use serde_json::Value;

#[test]
fn info_shows_acceleration_limits_from_limits_spec_and_file() {
    let o = run(&[
        "info",
        "builtin:panda",
        "--limits",
        "*.acc=12,panda_joint1.pos=-1:1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let header = text.lines().find(|l| l.contains("effort")).unwrap();
    assert!(header.trim_end().ends_with("acc"), "{header}");
    let j1 = text
        .lines()
        .find(|l| l.contains("panda_joint1 ") && l.contains("revolute   "))
        .unwrap();
    assert!(
        j1.contains("-1.0000") && j1.trim_end().ends_with("12.0000"),
        "{j1}"
    );
    assert!(text.lines().all(|l| l.chars().count() <= 100));
    // without acceleration limits, no column
    let plain = stdout(&run(&["info", "builtin:panda"]));
    assert!(
        !plain
            .lines()
            .any(|l| l.contains("effort") && l.contains("acc"))
    );

    let dir = scratch_dir("acc-limits-info");
    let file = dir.join("limits.toml");
    std::fs::write(
        &file,
        "acceleration = { \"*\" = 9, panda_joint7 = 20 }\nvelocity = { panda_joint2 = 1.25 }\n",
    )
    .unwrap();
    let o = run(&[
        "info",
        "builtin:panda",
        "--json",
        "--limits",
        file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let details = v["joints"].as_array().unwrap();
    let limits = |i: usize| &details[i]["limits"];
    assert_eq!(limits(0)["acceleration"], 9.0);
    assert_eq!(limits(6)["acceleration"], 20.0);
    assert_eq!(limits(1)["velocity"], 1.25);
    // a model without them: null
    let o = run(&["info", "builtin:ur5", "--json"]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["joints"][0]["limits"]["acceleration"].is_null());
}

#[test]
fn bad_limits_exit_2_naming_the_item() {
    let dir = scratch_dir("acc-limits-bad");
    let bad_toml = dir.join("bad.toml");
    std::fs::write(&bad_toml, "acceleration = 5\njerk = 3\n").unwrap();
    let missing = dir.join("missing.toml");
    for (spec, needle) in [
        ("elbow.acc=3".to_string(), "unknown joint 'elbow'"),
        ("panda_joint1.torque=3".into(), "unknown field 'torque'"),
        ("panda_joint1.pos=2:1".into(), "above upper"),
        ("panda_joint1.acc=inf".into(), "positive and finite"),
        ("panda_joint1.vel=0".into(), "positive and finite"),
        (bad_toml.display().to_string(), "jerk"),
        (missing.display().to_string(), "cannot be read"),
    ] {
        let o = run(&["info", "builtin:panda", "--limits", &spec]);
        assert_eq!(o.status.code(), Some(2), "{spec}");
        let err = stderr(&o);
        assert!(
            err.contains("--limits") && err.contains(needle),
            "{spec}: {err}"
        );
    }
    // every command that loads a model takes it
    let o = run(&[
        "dynamics",
        "builtin:ur5",
        "--q",
        "0,0,0,0,0,0",
        "--limits",
        "nope.acc=1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown joint 'nope'"));
}

#[test]
fn convert_writes_the_overridden_limits() {
    let o = run(&[
        "convert",
        "builtin:ur5",
        "--limits",
        "elbow_joint.acc=7,elbow_joint.pos=-2:2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let dir = scratch_dir("acc-limits-convert");
    let file = dir.join("ur5.toml");
    std::fs::write(&file, &text).unwrap();
    let o = run(&["info", file.to_str().unwrap(), "--json"]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let elbow = &v["joints"][2]["limits"];
    assert_eq!(
        (elbow["acceleration"].as_f64(), elbow["upper"].as_f64()),
        (Some(7.0), Some(2.0))
    );
}

/// The panda reaching straight up: the stretched arm needs the elbow beyond its limit.
fn scenario(dir: &std::path::Path, method: &str) -> std::path::PathBuf {
    let text = format!(
        r#"format = "nullspace-scenario"
version = 1
name = "panda-up"
model = "builtin:panda"
[model_options]
lock = {{ panda_finger_joint1 = 0.0 }}
[limits]
acceleration = 15
[[tasks]]
name = "hand"
type = "position"
frame = "panda_hand"
target = [0.1, 0.0, 1.15]
gain = 5.0
[[tasks]]
name = "posture"
type = "joint"
target = [0.0, 0.3, 0.0, 0.4, 0.0, 1.6, 0.8]
gain = 2.0
[initial]
q = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
[solver]
method = "{method}"
[input]
type = "task"
[simulation]
integrator = "rk4"
dt = 0.004
duration = 2.0
sample_dt = 0.02
"#
    );
    let p = dir.join(format!("up-{method}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

fn csv(dir: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = header.iter().position(|h| h == name).unwrap();
    rows.iter().map(|r| r[i]).collect()
}

#[test]
fn simulate_holds_the_elbow_at_its_limit_and_records_the_scales() {
    let dir = scratch_dir("acc-limits-sim");
    let upper = -0.0698;
    // SNS: s1, s2 columns
    let out = dir.join("osns");
    let o = run(&[
        "simulate",
        scenario(&dir, "osns").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("joint limits: osns scaled a level"), "{text}");
    assert!(text.contains("panda_joint4"), "{text}");
    let (h, rows) = csv(&out);
    assert_eq!(&h[h.len() - 3..], ["energy", "s1", "s2"]);
    let s2 = column(&h, &rows, "s2");
    assert!(s2.iter().all(|s| (0.0..=1.0).contains(s)));
    assert!(s2.iter().any(|s| *s < 1.0));
    let q4 = column(&h, &rows, "panda_joint4");
    assert!(
        q4.iter().all(|q| *q <= upper + 1e-6),
        "{:?}",
        q4.iter().fold(f64::MIN, |a, b| a.max(*b))
    );
    assert!(
        q4.iter().any(|q| *q > upper - 1e-3),
        "the elbow reaches its limit"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let tl = &summary["task_limits"];
    assert_eq!(tl["mode"], "osns");
    assert!(tl["active"].as_u64().unwrap() > 0);
    assert!(!tl["intervals"].as_array().unwrap().is_empty());
    assert!(
        tl["limiting"]
            .as_array()
            .unwrap()
            .iter()
            .any(|j| j["coordinate"] == "panda_joint4")
    );

    // the default method: uniform scaling, one column
    let out = dir.join("exact");
    let o = run(&[
        "simulate",
        scenario(&dir, "exact").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["summary"]["task_limits"]["mode"], "uniform scaling");
    let (h, rows) = csv(&out);
    assert_eq!(h.last().unwrap(), "s_uniform");
    let q4 = column(&h, &rows, "panda_joint4");
    assert!(q4.iter().all(|q| *q <= upper + 1e-6));

    // --no-limits: the elbow goes beyond, the run says so, no scale columns
    let out = dir.join("free");
    let o = run(&[
        "simulate",
        scenario(&dir, "exact").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-limits",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("LEFT THE JOINT LIMITS") && text.contains("panda_joint4"),
        "{text}"
    );
    assert!(!text.contains("joint limits: "), "{text}");
    let (h, rows) = csv(&out);
    assert_eq!(h.last().unwrap(), "energy");
    let q4 = column(&h, &rows, "panda_joint4");
    assert!(q4.iter().any(|q| *q > upper + 0.02));
}

#[test]
fn simulate_limits_option_overrides_the_scenario() {
    let dir = scratch_dir("acc-limits-override");
    let sc = scenario(&dir, "osns");
    let o = run(&[
        "simulate",
        sc.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
        "--duration",
        "0.1",
        "--limits",
        "nope.acc=3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown joint 'nope'"),
        "{}",
        stderr(&o)
    );
    // a tiny acceleration limit on every joint: the hand is scaled from the start
    let out = dir.join("slow");
    let o = run(&[
        "simulate",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "0.2",
        "--limits",
        "*.acc=0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&out);
    let s1 = column(&h, &rows, "s1");
    assert!(s1.iter().skip(1).all(|s| *s < 0.5), "{s1:?}");
}
