//! Drives the real `nullspace` binary: `simulate` and the dynamic scenarios' bad input (split by topic from the former
//! `tests/cli.rs`; the tests keep their names).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod cli_support;
mod common;
use cli_support::{assert_input_error, assert_svg, temp_dir, temp_file};
use common::{run, stderr, stdout};
use serde_json::Value;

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
