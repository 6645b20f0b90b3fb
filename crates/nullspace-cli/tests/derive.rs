//! `nullspace derive` through the real binary: formats, the exam's forms, the checks it
//! reports, and the errors a user can make.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, stderr, stdout};

use serde_json::Value;
use std::process::Output;

#[track_caller]
fn assert_input_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {}", stderr(o));
    assert!(stdout(o).is_empty(), "no output on error: {}", stdout(o));
    let e = stderr(o);
    assert!(e.contains(needle), "stderr should mention '{needle}': {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
}

#[test]
fn text_shows_the_exams_forms_within_100_columns() {
    let o = run(&["derive", "builtin:ex2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for needle in [
        "B = [ I1 + I2 + m2 (q2 - d)²   0 ]",
        "c = [ 2 m2 q̇1 q̇2 (q2 - d) ]",
        "A = [ -q2 s1  c1 ]",
        "D = c1² (I1 + I2 + d m2 (d - 2 q2)) + m2 q2²",
        "matches the numeric algorithm",
    ] {
        assert!(text.contains(needle), "missing {needle}:\n{text}");
    }
    for line in text.lines() {
        assert!(line.chars().count() <= 100, "too long: {line}");
    }
    let o = run(&[
        "derive",
        "builtin:ex1",
        "--what",
        "det",
        "--numeric",
        "l1,l2,l3",
    ]);
    assert!(
        stdout(&o).contains("det J_E = -c3 sin(q2 - q1)"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn json_carries_every_quantity_and_its_check() {
    let o = run(&["derive", "builtin:ex2", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let qs = v["quantities"].as_array().unwrap();
    let names: Vec<&str> = qs.iter().map(|q| q["name"].as_str().unwrap()).collect();
    for n in ["B", "c", "g", "h", "A", "Ȧ", "A B⁻¹ Aᵀ", "A_B#"] {
        assert!(names.contains(&n), "{names:?}");
    }
    for q in qs {
        if let Some(e) = q["max_relative_error"].as_f64() {
            assert!(e <= 1e-12, "{}: {e}", q["name"]);
        }
        assert_eq!(
            q["entries"].as_array().unwrap().len(),
            (q["rows"].as_u64().unwrap() * q["cols"].as_u64().unwrap()) as usize
        );
    }
}

#[test]
fn latex_rust_and_python_outputs() {
    let o = run(&["derive", "builtin:ex1", "--format", "latex"]);
    let tex = stdout(&o);
    assert!(
        tex.contains("\\begin{aligned}") && tex.contains("\\mathbf{J}_{1} &= \\begin{pmatrix}"),
        "{tex}"
    );
    let o = run(&["derive", "builtin:ex2", "--format", "rust"]);
    let rs = stdout(&o);
    assert!(
        rs.contains(
            "pub fn inertia_matrix(q: &[f64; 2], qd: &[f64; 2], p: &Parameters) -> [[f64; 2]; 2]"
        ),
        "{rs}"
    );
    let o = run(&["derive", "builtin:ex2", "--format", "python"]);
    assert!(stdout(&o).contains("def dynamically_consistent_pinv(q, qd, p=PARAMETERS):"));
}

#[test]
fn out_writes_the_file_whole() {
    let dir = std::env::temp_dir().join(format!("nullspace-derive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ex2.tex");
    let o = run(&[
        "derive",
        "builtin:ex2",
        "--format",
        "latex",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .contains("\\mathbf{A}_B^{\\#}")
    );
    // a failure leaves nothing behind
    let bad = dir.join("bad.tex");
    let o = run(&[
        "derive",
        "builtin:ex2",
        "--what",
        "nope",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!bad.exists());
}

#[test]
fn bad_requests_exit_2_with_one_line() {
    assert_input_error(
        &run(&["derive", "builtin:ex2", "--format", "pdf"]),
        "--format pdf",
    );
    assert_input_error(
        &run(&["derive", "builtin:ex2", "--what", "everything"]),
        "unknown group 'everything'",
    );
    assert_input_error(
        &run(&["derive", "builtin:ex2", "--numeric", "zz"]),
        "unknown parameter 'zz'",
    );
    assert_input_error(
        &run(&["derive", "builtin:ex2", "--budget", "0"]),
        "--budget",
    );
    assert_input_error(
        &run(&[
            "derive",
            "builtin:ex2",
            "--what",
            "dynamics",
            "--max-terms",
            "2",
        ]),
        "stopped while computing",
    );
}

#[test]
fn help_has_examples_and_the_budget() {
    let o = run(&["derive", "--help"]);
    let h = stdout(&o);
    assert!(
        h.contains("Examples:") && h.contains("--budget") && h.contains("--max-terms"),
        "{h}"
    );
}

#[test]
fn a_model_alone_gives_its_dynamics() {
    let o = run(&["derive", "builtin:rp-line", "--param", "m2=3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("I1 + I2 + m2 (q2 - d)²") && text.contains("m2 = 3"),
        "{text}"
    );
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/urdf/planar3r.urdf"
    );
    let o = run(&["derive", urdf, "--what", "dynamics", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(
        v["quantities"]
            .as_array()
            .unwrap()
            .iter()
            .any(|q| q["name"] == "B")
    );
    assert_input_error(&run(&["derive", "no-such-file.toml"]), "no-such-file.toml");
}
