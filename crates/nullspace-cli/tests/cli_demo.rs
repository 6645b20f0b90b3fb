//! Drives the real `nullspace` binary: `demo` (text, JSON and files) (split by topic from the former
//! `tests/cli.rs`; the tests keep their names).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod cli_support;
mod common;
use cli_support::{assert_svg, closing_error, temp_dir};
use common::{run, stderr, stdout};
use serde_json::Value;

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
