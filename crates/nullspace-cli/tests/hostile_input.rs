//! Bad input cannot take the process down (issue 11 §6), through the real binary: a run that
//! would take an hour is refused up front with its estimate, rk45 stops at its step limit with
//! its own outcome, and expression bombs in a model or scenario file are exit 2, not SIGABRT.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::run;

use serde_json::Value;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn temp_dir(name: &str) -> PathBuf {
    common::scratch_dir(&format!("hostile-{name}"))
}

#[test]
fn an_hour_long_simulation_is_refused_up_front_with_its_estimate() {
    let out = temp_dir("long");
    let start = Instant::now();
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--duration",
        "100",
        "--dt",
        "1e-6",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("1.000e8 steps"), "{err}");
    assert!(err.contains("would take about"), "{err}");
    assert!(err.contains("--max-steps 100000000"), "{err}");
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "{:?}",
        start.elapsed()
    );
    assert!(!out.join("trajectory.csv").exists());
    // a short run is not affected
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--duration",
        "0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    // --max-steps below the run's steps is refused by the scenario check, naming it
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--max-steps",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("--max-steps"),
        "{}",
        text(&o.stderr)
    );
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--max-steps",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("simulation.max_steps"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn rk45_stops_at_its_step_limit_with_its_own_outcome() {
    let out = temp_dir("rk45");
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--integrator",
        "rk45",
        "--max-steps",
        "30",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o.stderr));
    let v: Value = serde_json::from_str(&text(&o.stdout)).unwrap();
    let outcome = &v["summary"]["outcome"];
    assert_eq!(outcome["steps"], 30, "{v}");
    let t = outcome["step_limit_at"].as_f64().unwrap();
    assert!(t > 0.0 && t < 2.0, "{v}");
    let steps =
        v["summary"]["steps"].as_u64().unwrap() + v["summary"]["rejected_steps"].as_u64().unwrap();
    assert_eq!(steps, 30);
    // in text
    let o = run(&[
        "simulate",
        "builtin:ex2",
        "--integrator",
        "rk45",
        "--max-steps",
        "30",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(
        text(&o.stdout).contains("step limit"),
        "{}",
        text(&o.stdout)
    );
}

#[test]
fn expression_bombs_in_files_are_input_errors_not_aborts() {
    let dir = temp_dir("bombs");
    let model = |mass: &str| {
        format!(
            "format = \"nullspace-model\"\nversion = 1\nname = \"two-link\"\n[parameters]\nm1 = 1.0\n[[planar.links]]\njoint = \"revolute\"\nlength = 0.5\nmass = \"{mass}\"\n[[planar.links]]\njoint = \"revolute\"\nlength = 0.5\nmass = 1.0\n"
        )
    };
    let cases = [
        (
            "nested.toml",
            format!("{}m1{}", "(".repeat(10_000), ")".repeat(10_000)),
            "nested more than 256 deep",
        ),
        (
            "signs.toml",
            format!("{}m1", "-".repeat(20_000)),
            "nested more than 256 deep",
        ),
        (
            "flat.toml",
            vec!["m1"; 100_000].join("+"),
            "more than 100000",
        ),
        ("nan.toml", "max(1, 0/0)".to_string(), "not finite"),
        ("huge.toml", "1e999".to_string(), "out of range"),
    ];
    for (name, mass, needle) in cases {
        let path = dir.join(name);
        std::fs::write(&path, model(&mass)).unwrap();
        for command in ["info", "convert"] {
            let o = run(&[command, path.to_str().unwrap()]);
            let err = text(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{command} {name}: {err}");
            assert!(err.contains(needle), "{command} {name}: {err}");
            assert!(
                err.len() < 2000,
                "{command} {name}: {} bytes of error",
                err.len()
            );
        }
    }
}

/// A serial chain of `n` revolute links (n + 1 with the base), 0.1 m apart.
fn urdf_chain(n: usize) -> String {
    let mut s = String::from("<robot name=\"long\"><link name=\"l0\"/>\n");
    for i in 1..=n {
        s += &format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"0 0 1\"/></joint>\n",
            i - 1
        );
    }
    s + "</robot>"
}

#[test]
fn long_chains_print_a_bounded_tree_and_huge_ones_are_refused() {
    let dir = temp_dir("chains");
    let path = dir.join("chain200.urdf");
    std::fs::write(&path, urdf_chain(200)).unwrap();
    let o = run(&["info", path.to_str().unwrap()]);
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let line = out
        .lines()
        .find(|l| l.contains("└─[depth 200] j200 "))
        .unwrap();
    assert!(line.contains("[depth 200]") && line.len() < 200, "{line}");
    let path = dir.join("chain5000.urdf");
    std::fs::write(&path, urdf_chain(5000)).unwrap();
    let start = Instant::now();
    let o = run(&["info", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("5001 <link> elements, more than the 1000"),
        "{}",
        text(&o.stderr)
    );
    assert!(start.elapsed() < Duration::from_secs(20));
}
