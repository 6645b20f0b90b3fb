//! Issue 13 §3 (scenario side): any feature of `nullspace::feature` in a scenario — the
//! relative position of two frames as a task, as a constraint and as an inequality task —
//! and unknown fields refused, naming the field and the task or constraint.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, stdout};
use std::path::{Path, PathBuf};

/// The panda's hand placed relative to its base link, a posture below.
const HANDS: &str = r#"
format = "nullspace-scenario"
version = 1
name = "hands"
model = "builtin:panda"
[model_options]
lock = { panda_finger_joint1 = 0.0 }
[[tasks]]
name = "reach"
type = "relative_position"
frame = "panda_hand"
relative_to = "panda_link0"
target = [0.4, 0.1, 0.5]
gain = 5.0
[[tasks]]
name = "posture"
type = "joint"
target = [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8]
gain = 1.0
[initial]
q = [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8]
[clik]
dt = 0.01
duration = 2.0
"#;

fn scenario(tag: &str, text: &str) -> PathBuf {
    let p = scratch_dir("features").join(format!("{tag}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

/// The header and the last row of a CSV file.
fn last_row(path: &Path) -> (Vec<String>, Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows: Vec<&str> = lines.collect();
    let nums = |l: &str| {
        l.split(',')
            .map(|c| c.parse().unwrap_or(f64::NAN))
            .collect()
    };
    (header, nums(rows[0]), nums(rows[rows.len() - 1]))
}

#[test]
fn a_relative_position_task_runs_end_to_end() {
    let sc = scenario("hands", HANDS);
    let out = scratch_dir("features-report");
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let (header, first, last) = last_row(&out.join("clik_exact.csv"));
    for r in 0..3 {
        let c = header
            .iter()
            .position(|h| h == &format!("error_reach_{r}"))
            .unwrap();
        assert!(last[c].abs() < 1e-4, "reach row {r}: {}", last[c]);
        assert!(first[c].abs() > last[c].abs());
    }
    // the animation marks the two frames the task is attached to
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("panda_hand") && html.contains("panda_link0"));
    let a = run(&["analyze", sc.to_str().unwrap()]);
    assert_eq!(a.status.code(), Some(0), "{}", stderr(&a));
    assert!(
        stdout(&a).contains("task 'reach' (level 1, dimension 3)"),
        "{}",
        stdout(&a)
    );
}

#[test]
fn unknown_fields_are_refused_naming_the_field_and_the_task() {
    // a key of another kind: refused by the kind's spec, naming the task and the field
    let margin = HANDS.replace(
        "relative_to = \"panda_link0\"",
        "relative_to = \"panda_link0\"\nmargin = 0.1",
    );
    // a key no kind has: refused at its line, naming the field
    let typo = HANDS.replace(
        "relative_to = \"panda_link0\"",
        "relative_to = \"panda_link0\"\nrelativ_point = [0, 0, 0]",
    );
    let bogus = HANDS.replace("gain = 1.0", "gain = 1.0\nbogus = 2");
    let line = |text: &str, key: &str| 1 + text.lines().position(|l| l.starts_with(key)).unwrap();
    let cases = [
        (
            margin.clone(),
            vec![
                "task 'reach'".to_string(),
                "`margin`".into(),
                "`relative_to`".into(),
            ],
        ),
        (
            typo.clone(),
            vec![
                "`relativ_point`".into(),
                format!(":{}:", line(&typo, "relativ_point")),
            ],
        ),
        (
            bogus.clone(),
            vec!["`bogus`".into(), format!(":{}:", line(&bogus, "bogus"))],
        ),
        (
            HANDS.replace(
                "target = [0.4, 0.1, 0.5]",
                "target = [0.4, 0.1, 0.5]\ncomponent = \"x\"",
            ),
            vec!["`component`".into(), ":14:".into()],
        ),
        (
            HANDS.replace("panda_link0\"\n", "panda_lnk0\"\n"),
            vec!["panda_lnk0".into(), "frame".into()],
        ),
    ];
    for (text, wanted) in cases {
        let o = run(&["analyze", scenario("bad", &text).to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{text}");
        let e = stderr(&o);
        for w in wanted {
            assert!(e.contains(&w), "{w} not in: {e}");
        }
    }
    let ex2 = nullspace::builtin::scenario_text("ex2").unwrap();
    let held = ex2
        .replace(
            "type = \"point_coordinate\"",
            "type = \"relative_position\"\nrelative_to = \"base\"",
        )
        .replace(
            "component = \"x\"\nvalue = \"k\"",
            "components = \"x\"\nreference = [\"k\"]\nwhat = 1",
        );
    let o = run(&[
        "constrained",
        scenario("bad-constraint", &held).to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("constraint 'line'") && e.contains("`what`"),
        "{e}"
    );
}

/// ex2's end-effector on the line x = k, written as a relative position of the end-effector
/// and the base held at k: the same simulation.
#[test]
fn a_relative_position_constraint_simulates_as_the_point_coordinate_one() {
    let ex2 = nullspace::builtin::scenario_text("ex2").unwrap();
    let line = "type = \"point_coordinate\"";
    assert!(ex2.contains(line) && ex2.contains("component = \"x\"\nvalue = \"k\""));
    let held = ex2
        .replace(line, "type = \"relative_position\"\nrelative_to = \"base\"")
        .replace(
            "component = \"x\"\nvalue = \"k\"",
            "components = \"x\"\nreference = [\"k\"]",
        );
    let mut finals = Vec::new();
    for (tag, text) in [("point", ex2.to_string()), ("relative", held)] {
        let out = scratch_dir(&format!("features-sim-{tag}"));
        let o = run(&[
            "simulate",
            scenario(tag, &text).to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{tag}: {}", stderr(&o));
        let csv = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.extension().is_some_and(|x| x == "csv"))
            .unwrap();
        finals.push(last_row(&csv));
    }
    let ((h0, _, a), (h1, _, b)) = (&finals[0], &finals[1]);
    for (name, (x, y)) in h0.iter().zip(a.iter().zip(b)) {
        if name.starts_with('q') || name == "t" {
            assert!((x - y).abs() < 1e-9, "{name}: {x} vs {y}");
        }
    }
    assert_eq!(h0.len(), h1.len());
}

/// The hand kept below 0.45 m above the base link by a relative-position inequality while
/// the pose task asks for 0.6 m: the HQP holds the bound.
#[test]
fn a_relative_position_inequality_holds_its_bound() {
    let text = HANDS
        .replace(
            "target = [0.4, 0.1, 0.5]\ngain = 5.0",
            "components = \"z\"\nbounds = { upper = [0.45] }\ngain = 20.0",
        )
        .replace(
            "[[tasks]]\nname = \"posture\"",
            "[[tasks]]\nname = \"up\"\ntype = \"position\"\nframe = \"panda_hand\"\ncomponents = \"z\"\ntarget = [0.6]\ngain = 4.0\n[[tasks]]\nname = \"posture\"",
        )
        + "[stack]\nlevels = [[\"reach\"], [\"up\"], [\"posture\"]]\n[solver]\nmethod = \"hqp\"\n";
    let out = scratch_dir("features-hqp");
    let sc = scenario("hqp", &text);
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let (header, _, last) = last_row(&out.join("clik_hqp.csv"));
    let c = header
        .iter()
        .position(|h| h == "state_reach")
        .unwrap_or_else(|| panic!("{header:?}"));
    assert!(last[c].is_nan(), "a state name");
    let text = std::fs::read_to_string(out.join("clik_hqp.csv")).unwrap();
    assert!(
        text.lines().last().unwrap().contains("active"),
        "the bound is active at the end"
    );
    let e = header.iter().position(|h| h == "error_up_0").unwrap();
    // the hand stops at 0.45 (the base link is at z = 0): the up task's error stays 0.15
    assert!((last[e] - 0.15).abs() < 1e-3, "{}", last[e]);
}
