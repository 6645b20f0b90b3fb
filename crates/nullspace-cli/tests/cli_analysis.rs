//! Drives the real `nullspace` binary: `analyze`, `singularities`, `constrained` (split by topic from the former
//! `tests/cli.rs`; the tests keep their names).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod cli_support;
mod common;
use cli_support::{assert_input_error, assert_svg, repo, temp_dir, temp_file};
use common::{run, stderr, stdout};
use serde_json::Value;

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
