//! Issue 12 §3 (scenario side): `[solver] method = "hqp"` with inequality tasks through
//! `report` (slack plot, CSV columns, summary, JSON) and `analyze`; bad fields exit 2
//! naming the task and the field.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, stdout};
use std::path::PathBuf;

/// The panda's hand sent down and forward (pose), the elbow (panda_link4) kept above
/// z = 0.5 m, a posture below.
const PANDA: &str = include_str!("../../nullspace/tests/data/scenarios/panda_elbow_plane.toml");

fn scenario(tag: &str, text: &str) -> PathBuf {
    let p = scratch_dir("hqp-scenarios").join(format!("{tag}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

fn csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

#[test]
fn report_writes_the_slack_plot_the_csv_columns_and_the_summary() {
    let sc = scenario("panda", PANDA);
    let out = scratch_dir("hqp-scenarios-report");
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let text = stdout(&o).split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(text.contains("CLIK hqp"), "{text}");
    assert!(
        text.contains("hqp final slack per level: |w_1| = 0.000e0"),
        "{text}"
    );
    assert!(
        text.contains("inequality 'elbow': active at the end"),
        "{text}"
    );
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert_eq!(html.matches(r#"class="hqp-slacks""#).count(), 1);
    assert!(html.contains("level achievement (hqp)"));
    assert!(html.contains("and hqp, the hierarchical QP with the inequality tasks"));
    let (header, rows) = csv(&out.join("clik_hqp.csv"));
    assert!(
        header.ends_with(&[
            "saturated".into(),
            "slack1".into(),
            "slack2".into(),
            "slack3".into(),
            "state_elbow".into()
        ]),
        "{header:?}"
    );
    assert!(!header.contains(&"step_scale".to_string()));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (w1, st) = (col("slack1"), col("state_elbow"));
    for r in &rows {
        let w: f64 = r[w1].parse().unwrap();
        assert!(w.is_finite() && w < 1e-9, "the elbow level is met: {w}");
        assert!(["inactive", "active", "violated"].contains(&r[st].as_str()));
    }
    assert_eq!(rows.first().unwrap()[st], "inactive");
    assert!(rows.iter().any(|r| r[st] == "active"));
    // exact and damped runs (without the inequality) keep their CSVs, without HQP columns
    let (h, _) = csv(&out.join("clik_exact.csv"));
    assert!(
        !h.iter()
            .any(|c| c.starts_with("slack") || c.starts_with("state_"))
    );
}

#[test]
fn report_json_has_the_hqp_slacks_and_states() {
    let sc = scenario("panda-json", PANDA);
    let out = scratch_dir("hqp-scenarios-json");
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let h = &v["clik_hqp"];
    assert_eq!(h["solver"], "hqp");
    assert_eq!(h["hqp"]["final_slacks"].as_array().unwrap().len(), 3);
    assert_eq!(h["hqp"]["inequalities"]["elbow"]["final"], "active");
    assert!(
        h["hqp"]["inequalities"]["elbow"]["active_samples"]
            .as_u64()
            .unwrap()
            > 0
    );
    assert!(v["clik_exact"]["hqp"].is_null());
}

#[test]
fn analyze_prints_the_hqp_step_and_refuses_other_solvers_for_inequalities() {
    let sc = scenario("panda-analyze", PANDA);
    let o = run(&["analyze", sc.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o).split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(text.contains("joint limits (hqp"), "{text}");
    assert!(
        text.contains("hqp slack per level (0: the level is met): |w_1| = 0"),
        "{text}"
    );
    assert!(text.contains("inequality 'elbow': inactive"), "{text}");
    let o = run(&["analyze", sc.to_str().unwrap(), "--solver", "osns"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("inequality tasks (elbow) need the hqp solver"),
        "{}",
        stderr(&o)
    );
    // an equality-only scenario takes --solver hqp
    let o = run(&["analyze", "builtin:ex1", "--solver", "hqp"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("hqp slack per level"), "{}", stdout(&o));
}

#[test]
fn bad_fields_exit_2_naming_the_task_and_the_field() {
    for (from, to, want) in [
        (
            "method = \"hqp\"",
            "method = \"exact\"",
            "task 'elbow': is an inequality task (plane): it needs [solver] method = \"hqp\"",
        ),
        (
            "offset = \"zmin\"",
            "offset = \"zmin\"\ntarget = [1.0]",
            "task 'elbow' target",
        ),
        (
            "offset = \"zmin\"",
            "offset = \"zmin\"\nmin = 0.2",
            "task 'elbow' min",
        ),
        ("normal = [0, 0, 1]", "", "task 'elbow' normal: is required"),
        ("gain = 20.0", "", "task 'elbow' gain: is required"),
        (
            "gain = 1.0",
            "gain = 1.0\nmargin = 0.1",
            "task 'posture' margin",
        ),
        (
            "frame = \"panda_link4\"",
            "frame = \"panda_link44\"",
            "panda_link44",
        ),
        (
            "[stack]",
            "[[tasks]]\nname = \"b\"\ntype = \"position\"\nframe = \"panda_hand\"\nbounds = { lower = [0.1, 0.2] }\ngain = 1.0\n[stack]",
            "task 'b' bounds.lower",
        ),
    ] {
        assert!(PANDA.contains(from), "{from}");
        let sc = scenario("bad", &PANDA.replacen(from, to, 1));
        let o = run(&[
            "report",
            sc.to_str().unwrap(),
            "--out",
            scratch_dir("hqp-bad").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stdout(&o));
        let e = stderr(&o).split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(e.contains(want), "{to}: {e}");
    }
}
