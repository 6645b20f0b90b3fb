//! Issue 11 §4 and §5 through the real binary: every CSV and JSON file the CLI writes reads
//! back with a real CSV parser (header against every row) and a JSON parser; `eval`'s
//! `"fields"`; runs that say what happened (convergence, exit code 3, joint limits,
//! kinematic scenarios refused by `simulate`); one meaning per flag; the model options of
//! scenario commands; `--q` expressions; `convert --out`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, run_stdin, stderr, stdout};

use serde_json::Value;
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    common::scratch_dir(&format!("outputs-runs-{name}"))
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// The columns that hold labels (the singularity class of a map point).
const TEXT_COLUMNS: [&str; 1] = ["class"];

/// Reads a CSV strictly (every record as long as the header, else an error) and checks that
/// every field is a number (labels in [`TEXT_COLUMNS`] read as NaN); returns (header, rows).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::ReaderBuilder::new()
        .flexible(false)
        .from_path(path)
        .unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    assert!(header.len() >= 2, "{}: {header:?}", path.display());
    let mut unique = header.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(
        unique.len(),
        header.len(),
        "{}: duplicate columns",
        path.display()
    );
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let rec = rec.unwrap_or_else(|e| panic!("{} row {}: {e}", path.display(), i + 1));
        assert_eq!(rec.len(), header.len(), "{} row {}", path.display(), i + 1);
        rows.push(
            rec.iter()
                .zip(&header)
                .map(|(f, h)| {
                    assert!(
                        !f.trim().is_empty(),
                        "{} row {}: empty {h}",
                        path.display(),
                        i + 1
                    );
                    if TEXT_COLUMNS.contains(&h.as_str()) {
                        return f64::NAN; // a label, not a number
                    }
                    f.parse::<f64>()
                        .unwrap_or_else(|_| panic!("{} row {} {h}: '{f}'", path.display(), i + 1))
                })
                .collect(),
        );
    }
    assert!(!rows.is_empty(), "{}: no rows", path.display());
    (header, rows)
}

/// Every .csv and .json file in `dir`, checked; returns how many of each.
fn check_outputs(dir: &Path) -> (usize, usize) {
    let (mut csvs, mut jsons) = (0, 0);
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        match p.extension().and_then(|x| x.to_str()) {
            Some("csv") => {
                read_csv(&p);
                csvs += 1;
            }
            Some("json") => {
                let text = std::fs::read_to_string(&p).unwrap();
                serde_json::from_str::<Value>(&text)
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                jsons += 1;
            }
            Some("partial") => panic!("{}: a half-written file", p.display()),
            _ => {}
        }
    }
    (csvs, jsons)
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("{name}: {header:?}"));
    rows.iter().map(|r| r[i]).collect::<Vec<_>>()
}

/// The RP robot without its constraint, the slide pushed inwards past its lower limit 0.
const RP_PUSH: &str = r#"
format = "nullspace-scenario"
version = 1
name = "rp_push"
model = "builtin:rp-line"
[initial]
q = [0.0, 0.2]
[input]
type = "constant"
u = [0.0, -2.0]
[simulation]
duration = 1.0
"#;

#[test]
fn simulate_csv_has_one_value_per_header_column_with_and_without_constraints() {
    let dir = temp_dir("sim");
    // with a constraint: t, q (2), q̇ (2), u (2), λ (1), Aᵀλ (2), h (1), A q̇ (1), energy
    let out = dir.join("ex2");
    let o = run(&["simulate", "builtin:ex2", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&out.join("trajectory.csv"));
    assert_eq!(header.len(), 13, "{header:?}");
    assert_eq!(rows.len(), 201);
    // the columns hold what they name: Aᵀλ = (∂h/∂q)ᵀ λ with h = q2 cos q1 − k
    let (q1, q2) = (
        column(&header, &rows, "joint1"),
        column(&header, &rows, "joint2"),
    );
    let lambda = column(&header, &rows, "lambda_line");
    let f1 = column(&header, &rows, "constraint_force_joint1");
    let f2 = column(&header, &rows, "constraint_force_joint2");
    for i in 0..rows.len() {
        assert!(
            (f1[i] - -q2[i] * q1[i].sin() * lambda[i]).abs() < 1e-9,
            "row {i}"
        );
        assert!((f2[i] - q1[i].cos() * lambda[i]).abs() < 1e-9, "row {i}");
    }
    let h = column(&header, &rows, "h_line");
    assert!(h.iter().all(|x| x.abs() < 1e-6));
    assert_eq!(check_outputs(&out), (1, 1));
    // without constraints: t, q, q̇, u, Aᵀλ (zeros), energy
    let sc = write(&dir, "rp_push.toml", RP_PUSH);
    let out = dir.join("push");
    let o = run(&["simulate", &sc, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&out.join("trajectory.csv"));
    assert_eq!(header.len(), 10, "{header:?}");
    assert!(
        column(&header, &rows, "constraint_force_joint2")
            .iter()
            .all(|x| *x == 0.0)
    );
    assert_eq!(column(&header, &rows, "u_joint2")[5], -2.0);
    check_outputs(&out);
}

#[test]
fn every_csv_and_json_the_cli_writes_reads_back() {
    let dir = temp_dir("all");
    // report (kinematic and dynamic), singularities, the demo
    let o = run(&[
        "report",
        "builtin:ex1",
        "--out",
        dir.join("r1").to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    assert_eq!(check_outputs(&dir.join("r1")), (3, 0));
    let (h, rows) = read_csv(&dir.join("r1/clik_damped.csv"));
    assert!(h.contains(&"sigma_min_level_2".to_string()) && rows.len() > 100);
    let o = run(&[
        "report",
        "builtin:ex2",
        "--out",
        dir.join("r2").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(check_outputs(&dir.join("r2")), (1, 1));
    let o = run(&[
        "singularities",
        "builtin:ex1",
        "--sweep",
        "q2,q3",
        "--fix",
        "q1=0.3",
        "--grid",
        "21",
        "--out",
        dir.join("s").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = read_csv(&dir.join("s/singularities.csv"));
    assert_eq!(rows.len(), 21 * 21, "{h:?}");
    let o = run(&["demo", "--out", dir.join("demo").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(check_outputs(&dir.join("demo")), (3, 0));
    assert_eq!(check_outputs(&dir.join("demo/ex2-simulation")), (1, 1));
    // --json outputs parse
    for args in [
        vec!["simulate", "builtin:ex2", "--json"],
        vec!["report", "builtin:ex2", "--json"],
    ] {
        let mut a = args.clone();
        let out = dir.join("json");
        let out = out.to_str().unwrap();
        a.extend(["--out", out]);
        let o = run(&a);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        serde_json::from_str::<Value>(&stdout(&o)).unwrap();
    }
}

#[test]
fn eval_fields_select_what_a_line_answers() {
    let lines = [
        r#"{"q":[0.3,1],"v":[0.7,-0.4],"fields":["crba","nle"]}"#,
        r#"{"q":[0.3,1],"frames":["ee"],"fields":["translation","jacobian"]}"#,
        r#"{"q":[0.3,1],"fields":["crba"]}"#,
        r#"{"q":[0.3,1],"v":[0.7,-0.4],"frames":["ee"],"fields":["jdot_v","kinetic_energy"]}"#,
        r#"{"q":[0.3,1],"v":[0.7,-0.4],"frames":["ee"]}"#,
    ];
    let o = run_stdin(
        &["eval", "builtin:rp-line", "--states", "-"],
        &lines.join("\n"),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let keys = |v: &Value| -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&out[0]), ["crba", "nle"]);
    assert!((out[0]["crba"][0][0].as_f64().unwrap() - 1.825).abs() < 1e-12);
    assert!((out[0]["nle"][0].as_f64().unwrap() - -0.84).abs() < 1e-12);
    assert_eq!(keys(&out[1]), ["frames"]);
    assert_eq!(keys(&out[1]["frames"]["ee"]), ["jacobian", "translation"]);
    assert_eq!(keys(&out[2]), ["crba"]);
    assert_eq!(keys(&out[3]), ["frames", "kinetic_energy"]);
    assert_eq!(keys(&out[3]["frames"]["ee"]), ["jdot_v"]);
    // the selected values are those of the full line
    assert_eq!(
        out[3]["frames"]["ee"]["jdot_v"],
        out[4]["frames"]["ee"]["jdot_v"]
    );
    assert_eq!(out[3]["kinetic_energy"], out[4]["kinetic_energy"]);
    assert_eq!(
        out[1]["frames"]["ee"]["jacobian"].as_array().unwrap().len(),
        6
    );
    assert!(keys(&out[4]).len() > 5, "without fields, everything");
}

#[test]
fn eval_names_unknown_fields_and_missing_inputs() {
    let lines = [
        r#"{"q":[0.3,1],"fields":["crba","bogus","jac"]}"#,
        r#"{"q":[0.3,1],"fields":["rnea"]}"#,
        r#"{"q":[0.3,1],"fields":"crba"}"#,
        r#"{"q":[0.3,1],"fields":["gravity"]}"#,
    ];
    let o = run_stdin(
        &["eval", "builtin:rp-line", "--states", "-"],
        &lines.join("\n"),
    );
    assert_eq!(o.status.code(), Some(2));
    let out: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let e0 = out[0]["error"].as_str().unwrap();
    assert!(
        e0.contains("\"bogus\"") && e0.contains("\"jac\"") && e0.contains("known: "),
        "{e0}"
    );
    assert!(!e0.contains("\"crba\","), "{e0}");
    let e1 = out[1]["error"].as_str().unwrap();
    assert!(e1.contains("\"rnea\" needs \"a\""), "{e1}");
    assert!(out[2]["error"].as_str().unwrap().contains("array"));
    assert!(out[3]["gravity"].is_array(), "{}", out[3]);
    let help = stdout(&run(&["eval", "--help"]));
    assert!(
        help.contains("\"fields\"") && help.contains("coriolis_matrix"),
        "{help}"
    );
}

#[test]
fn simulate_refuses_a_scenario_with_tasks_and_no_dynamics() {
    let o = run(&[
        "simulate",
        "builtin:ex1",
        "--out",
        temp_dir("k").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("[input]") && e.contains("[simulation]") && e.contains("nullspace report"),
        "{e}"
    );
    assert!(!stdout(&o).contains("completed"));
    // with a [simulation] section it runs, and says that the tasks are not used
    let dir = temp_dir("k2");
    let text = nullspace_ex1().replace("[initial]", "[simulation]\nduration = 0.05\n\n[initial]");
    let sc = write(&dir, "ex1_sim.toml", &text);
    let o = run(&["simulate", &sc, "--out", dir.join("o").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("[[tasks]] but no [input]: they are not used"),
        "{}",
        stderr(&o)
    );
}

/// The exam's exercise 1 scenario file.
fn nullspace_ex1() -> String {
    std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/seed/ex1_planar3r.toml"),
    )
    .unwrap()
}

/// The panda's hand sent 1.5 m away (out of reach), a posture below.
const PANDA_FAR: &str = r#"
format = "nullspace-scenario"
version = 1
name = "panda_far"
model = "builtin:panda"
[model_options]
lock = { panda_finger_joint1 = 0.0 }
[[tasks]]
name = "pos"
type = "position"
frame = "panda_hand_tcp"
target = [1.5, 0.0, 1.2]
gain = 5.0
[[tasks]]
name = "posture"
type = "joint"
gain = 1.0
[initial]
q = [0, -0.5, 0, -2, 0, 1.5, 0.8]
[clik]
duration = 0.3
"#;

#[test]
fn an_unreachable_target_is_not_converged_in_text_json_page_and_exit_code() {
    let dir = temp_dir("far");
    let sc = write(&dir, "far.toml", PANDA_FAR);
    let out = dir.join("r");
    let o = run(&["report", &sc, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("CLIK damped: NOT CONVERGED") && text.contains("|e_pos| = "),
        "{text}"
    );
    assert!(text.contains("wrote "), "the files are written: {text}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("NOT CONVERGED") && html.contains("|e_pos|"));
    // the model's limits hold the runs (the default) ...
    assert!(html.contains("joint limits on") && !html.contains("LEFT THE LIMITS"));
    // ... and without them the page says which were left
    let o = run(&["report", &sc, "--no-limits", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("LEFT THE LIMITS") && html.contains("faster than its velocity limit"));
    let o = run(&[
        "report",
        &sc,
        "--json",
        "--no-limits",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["converged"], false);
    let damped = &v["clik_damped"];
    assert_eq!(damped["status"], "not_converged");
    assert!(
        damped["final_residuals"]["pos"].as_f64().unwrap() > 0.3,
        "{damped}"
    );
    assert_eq!(damped["tolerance"], 1e-3);
    let limits = damped["limits"].as_array().unwrap();
    assert!(
        limits
            .iter()
            .any(|l| l["limit"] == "velocity" && l["excess"].as_f64().unwrap() > 1.0)
    );
    // the tolerance is configurable: a generous one accepts the damped run's residuals
    let o = run(&[
        "report",
        &sc,
        "--json",
        "--tolerance",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["clik_damped"]["status"], "converged", "{v}");
    let o = run(&[
        "report",
        &sc,
        "--tolerance",
        "-1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_reachable_target_converges_with_exit_code_0() {
    let dir = temp_dir("near");
    let sc = write(
        &dir,
        "near.toml",
        r#"
format = "nullspace-scenario"
version = 1
name = "planar_near"
model = "builtin:planar3r-absolute"
[[tasks]]
name = "p"
type = "position"
frame = "ee"
components = "xy"
target = [1.2, 1.1]
gain = 10.0
[initial]
q = [0.3, 0.9, 1.4]
[clik]
duration = 2.0
"#,
    );
    let o = run(&["report", &sc, "--out", dir.join("r").to_str().unwrap()]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("CLIK exact: converged") && text.contains("CLIK damped: converged"),
        "{text}"
    );
    assert!(text.contains("within the joint limits"), "{text}");
}

#[test]
fn simulate_reports_a_joint_below_its_lower_limit() {
    let dir = temp_dir("push");
    let sc = write(&dir, "push.toml", RP_PUSH);
    let out = dir.join("o");
    let o = run(&["simulate", &sc, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("LEFT THE JOINT LIMITS") && text.contains("joint2 below its lower limit 0"),
        "{text}"
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let l = &summary["limits"][0];
    assert_eq!(
        (l["joint"].as_str(), l["limit"].as_str()),
        (Some("joint2"), Some("lower"))
    );
    // the worst excess is the last sample's depth below 0
    let (h, rows) = read_csv(&out.join("trajectory.csv"));
    let q2 = column(&h, &rows, "joint2");
    assert!(
        (l["excess"].as_f64().unwrap() + q2.last().unwrap()).abs() < 1e-9,
        "{l}"
    );
    // within the limits, the summary says so
    let o = run(&["simulate", "builtin:ex2", "--out", out.to_str().unwrap()]);
    assert!(stdout(&o).contains("within the joint limits"));
}

#[test]
fn a_lock_outside_the_limits_warns() {
    let o = run(&["info", "builtin:panda", "--lock", "panda_joint4=0"]);
    assert!(o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("warning: lock panda_joint4=0 is outside the joint's limits [-3.0718, -0.0698]"),
        "{e}"
    );
    let o = run(&["info", "builtin:panda", "--lock", "panda_joint4=-1"]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn each_flag_has_one_meaning_and_a_flag_that_does_not_apply_is_an_error() {
    let dir = temp_dir("flags");
    let out = dir.to_str().unwrap();
    // --method is gone from the scenario-simulation commands
    let o = run(&["report", "builtin:ex1", "--method", "kkt", "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    // a constraint setting on a scenario without constraints
    let o = run(&[
        "report",
        "builtin:ex1",
        "--constraint-method",
        "kkt",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--constraint-method") && stderr(&o).contains("[[constraints]]"));
    let o = run(&[
        "report",
        "builtin:ex1",
        "--integrator",
        "rk45",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // where it applies, it is used: the two methods agree to rounding on ex2
    let mut finals = Vec::new();
    for m in ["kkt", "projection"] {
        let o = run(&[
            "simulate",
            "builtin:ex2",
            "--constraint-method",
            m,
            "--json",
            "--out",
            out,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        finals.push(v["summary"]["energy_end"].as_f64().unwrap());
    }
    assert!((finals[0] - finals[1]).abs() < 1e-9, "{finals:?}");
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--constraint-method",
        "magic",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2));
    // analyze: --solver exact|damped (--method kept as its alias)
    let o = run(&["analyze", "builtin:ex1", "--solver", "damped", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        serde_json::from_str::<Value>(&stdout(&o)).unwrap()["method"],
        "damped"
    );
    let o = run(&["analyze", "builtin:ex1", "--solver", "kkt"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--solver kkt: expected exact, damped, sns or osns"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn q_accepts_expressions_and_spaces() {
    let a = run(&[
        "analyze",
        "builtin:ex1",
        "--q",
        "pi/6, 2*pi/3, -pi/4",
        "--json",
    ]);
    let b = run(&["analyze", "builtin:ex1", "--json"]); // the file's q = ["pi/6", "2*pi/3", "-pi/4"]
    assert!(a.status.success(), "{}", stderr(&a));
    let (a, b): (Value, Value) = (
        serde_json::from_str(&stdout(&a)).unwrap(),
        serde_json::from_str(&stdout(&b)).unwrap(),
    );
    assert_eq!(a["q"], b["q"]);
    let o = run(&[
        "dynamics",
        "builtin:rp-line",
        "--q",
        "pi/6, 1",
        "--v",
        "0.1, -2*0.2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!((v["q"][0].as_f64().unwrap() - std::f64::consts::FRAC_PI_6).abs() < 1e-15);
    let o = run(&[
        "constrained",
        "builtin:ex2",
        "--q",
        "0.3, k/cos(0.3)",
        "--v",
        "0.2, 0.0518",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["analyze", "builtin:ex1", "--q", "pi/6, x, 1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("'x'"), "{}", stderr(&o));
}

#[test]
fn scenario_commands_and_derive_take_the_model_options() {
    let dir = temp_dir("opts");
    let out = dir.to_str().unwrap();
    // gravity in the plane of the RP robot does work: the energy changes
    let energy = |extra: &[&str]| -> f64 {
        let mut a = vec!["simulate", "builtin:ex2", "--json", "--out", out];
        a.extend(extra);
        let o = run(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        v["summary"]["energy_start"].as_f64().unwrap()
    };
    assert_ne!(energy(&[]), energy(&["--gravity", "0,-9.81,0"]));
    // a lock removes a coordinate from analyze's q
    let sc = write(
        &dir,
        "p3.toml",
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"p3\"\nmodel = \"builtin:planar3r\"\n\
         [[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee_link\"\ncomponents = \"xy\"\n",
    );
    let o = run(&[
        "analyze",
        &sc,
        "--lock",
        "joint3=0.5",
        "--q",
        "0.1,0.2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["q"].as_array().unwrap().len(), 2);
    // derive MODEL: the locked slide leaves one coordinate; gravity appears in g
    let o = run(&[
        "derive",
        "builtin:rp-line",
        "--lock",
        "joint2=0.5",
        "--what",
        "dynamics",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["coordinates"].as_array().unwrap().len(), 1);
    let g = |extra: &[&str]| -> String {
        let mut a = vec![
            "derive",
            "builtin:rp-line",
            "--what",
            "dynamics",
            "--format",
            "json",
        ];
        a.extend(extra);
        let o = run(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        let q = v["quantities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|q| q["name"] == "g")
            .unwrap()
            .clone();
        q["entries"].to_string()
    };
    assert_ne!(g(&[]), g(&["--gravity", "0,-9.81,0"]));
}

#[test]
fn convert_writes_to_a_file() {
    let dir = temp_dir("convert");
    let path = dir.join("rp.toml");
    let o = run(&[
        "convert",
        "builtin:rp-line",
        "--param",
        "k=1.0",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("wrote "));
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text,
        stdout(&run(&["convert", "builtin:rp-line", "--param", "k=1.0"]))
    );
    // and the file loads back
    let o = run(&["info", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}
