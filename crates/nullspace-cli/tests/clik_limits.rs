//! Issue 12 §2/§4: CLIK, `report` and `analyze` with the model's joint limits by default,
//! `[solver] method = "sns" | "osns"`, `--no-limits`; the report's limit bands, scale-factor
//! plot and CSV columns.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, stdout};
use std::path::PathBuf;

/// The panda's hand sent to a point while a second task drives the elbow (joint 4,
/// q4 ∈ [−3.0718, −0.0698]) towards 0.3 rad, beyond its upper limit: with the limits the
/// elbow stops at −0.0698.
const PANDA_ELBOW: &str = r#"
format = "nullspace-scenario"
version = 1
name = "panda_elbow"
model = "builtin:panda"
[model_options]
lock = { panda_finger_joint1 = 0.0 }
[[tasks]]
name = "pos"
type = "position"
frame = "panda_hand_tcp"
target = [0.55, 0.0, 0.45]
gain = 5.0
[[tasks]]
name = "elbow"
type = "joint"
coordinates = ["panda_joint4"]
target = [0.3]
gain = 2.0
[solver]
method = "METHOD"
[initial]
q = [0, -0.3, 0, -1.2, 0, 1.5, 0.8]
[clik]
duration = 1.0
"#;

const Q4_MAX: f64 = -0.0698;

fn scenario(method: &str) -> PathBuf {
    let dir = scratch_dir("clik-limits");
    let p = dir.join(format!("panda_{method}.toml"));
    std::fs::write(&p, PANDA_ELBOW.replace("METHOD", method)).unwrap();
    p
}

/// A CSV as its header and rows of fields.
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

fn column(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}

#[test]
fn report_with_osns_draws_the_limit_bands_and_the_scale_factors() {
    let sc = scenario("osns");
    let out = scratch_dir("clik-limits-report");
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    // the text is wrapped to the terminal's width: compare with the whitespace collapsed
    let text = stdout(&o).split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(text.contains("CLIK osns"), "{text}");
    assert!(
        text.contains("held in the joint limits (the SNS box)"),
        "{text}"
    );
    assert!(
        text.contains("held in the joint limits (q̇ scaled uniformly)"),
        "{text}"
    );
    assert!(text.contains("at a standstill (α = 0)"), "{text}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    // 7 joints with position and velocity limits: 7 bands in each joint plot
    assert_eq!(html.matches(r#"class="limit-band""#).count(), 14);
    assert!(
        html.contains(r#"data-series="panda_joint4 (osns)" data-lo="-3.0718" data-hi="-0.0698""#)
    );
    assert_eq!(html.matches(r#"class="scale-factors""#).count(), 1);
    assert!(html.contains("s1 (osns)") && html.contains("s2 (osns)"));
    assert!(
        html.contains("Solver: osns; joint limits on"),
        "settings sentence"
    );
    assert!(
        html.contains("exact and damped (and osns, saturation in the null space)"),
        "heading"
    );
    // the CSV of the SNS run: s1, s2 and the saturated joints; q4 held at its limit
    let (header, rows) = csv(&out.join("clik_osns.csv"));
    assert!(
        header.ends_with(&["s1".into(), "s2".into(), "saturated".into()]),
        "{header:?}"
    );
    let s1 = column(&header, &rows, "s1");
    assert!(s1.iter().all(|s| (0.0..=1.0).contains(s)));
    let s2 = column(&header, &rows, "s2");
    assert!(
        s2.iter().any(|s| *s < 1.0),
        "the posture level is scaled at the limit"
    );
    let q4 = column(&header, &rows, "panda_joint4");
    assert!(
        q4.iter().all(|q| *q <= Q4_MAX + 1e-12),
        "q4 beyond its limit"
    );
    assert!(
        Q4_MAX - q4.last().unwrap() < 1e-3,
        "q4 ends at its limit: {}",
        q4.last().unwrap()
    );
    let sat = header.iter().position(|h| h == "saturated").unwrap();
    assert!(rows.iter().any(|r| r[sat].contains("panda_joint4")));
    // the exact run is held inside the limits by uniform scaling: α < 1 somewhere
    let (h, r) = csv(&out.join("clik_exact.csv"));
    let alpha = column(&h, &r, "step_scale");
    assert!(alpha.iter().any(|a| *a < 1.0) && alpha.iter().all(|a| (0.0..=1.0).contains(a)));
    assert!(
        column(&h, &r, "panda_joint4")
            .iter()
            .all(|q| *q <= Q4_MAX + 1e-12)
    );
    assert!(!h.contains(&"s1".to_string()));
}

#[test]
fn report_no_limits_switches_them_off() {
    let sc = scenario("exact");
    let out = scratch_dir("clik-limits-off");
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-limits",
        "--json",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert_eq!(html.matches(r#"class="limit-band""#).count(), 0);
    assert_eq!(html.matches(r#"class="scale-factors""#).count(), 0);
    assert!(html.contains("joint limits off"), "settings sentence");
    // without the limits the exact run leaves joint 4's range, and says so
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let limits = v["clik_exact"]["limits"].as_array().unwrap();
    assert!(
        limits.iter().any(|l| l["joint"] == "panda_joint4"),
        "{limits:?}"
    );
    let (h, _) = csv(&out.join("clik_exact.csv"));
    assert!(!h.contains(&"step_scale".to_string()) && !h.contains(&"saturated".to_string()));
    // with them (the default) it does not
    let out2 = scratch_dir("clik-limits-on");
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["clik_exact"]["limits"], serde_json::json!([]), "{v}");
    let exact = &v["clik_exact"];
    assert_eq!(
        (exact["solver"].as_str(), exact["limits_used"].as_bool()),
        (Some("exact"), Some(true))
    );
    assert!(exact["steps_scaled"].as_u64().unwrap() > 0 && exact["steps"] == 1000);
    let at_bound = exact["joints_at_a_bound"].as_array().unwrap();
    assert!(
        at_bound.contains(&serde_json::json!("panda_joint4")),
        "{at_bound:?}"
    );
    assert!(stdout(&o).contains("\"steps_scaled\""));
    let html = std::fs::read_to_string(out2.join("index.html")).unwrap();
    assert!(html.contains("Solver: exact; joint limits on"));
    assert_eq!(
        html.matches(r#"class="scale-factors""#).count(),
        1,
        "α of exact and damped"
    );
}

#[test]
fn analyze_with_osns_reports_scales_and_saturated_joints() {
    let sc = scenario("osns");
    // q4 a hair below its upper limit, the hand far from its target: the box binds
    let q = "0,-0.3,0,-0.0699,0,1.5,0.8";
    let o = run(&[
        "analyze",
        sc.to_str().unwrap(),
        "--q",
        q,
        "--no-closed-form",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let l = &v["limits"];
    assert_eq!(
        (l["solver"].as_str(), l["used"].as_bool()),
        (Some("osns"), Some(true))
    );
    let scales: Vec<f64> = l["scales"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(scales.len(), 2);
    assert!(
        scales.iter().all(|s| (0.0..=1.0).contains(s)) && scales.iter().any(|s| *s < 1.0),
        "{scales:?}"
    );
    let qdot: Vec<f64> = l["qdot"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let hi: Vec<f64> = l["hi"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (hi[3] - (Q4_MAX + 0.0699) / 1e-3).abs() < 1e-9,
        "T = Δt = 1 ms: {}",
        hi[3]
    );
    assert!(qdot.iter().zip(&hi).all(|(v, h)| *v <= h + 1e-12));
    assert!(!l["saturated"].as_array().unwrap().is_empty());
    // the text says the same
    let o = run(&[
        "analyze",
        sc.to_str().unwrap(),
        "--q",
        q,
        "--no-closed-form",
    ]);
    let text = stdout(&o);
    assert!(
        text.contains("joint limits (osns, velocity box over T = Δt = 0.001 s)"),
        "{text}"
    );
    assert!(
        text.contains("task scale factors: s1 = ")
            && text.contains("saturated joints: panda_joint"),
        "{text}"
    );
    // --no-limits: SNS with an unbounded box fits (s = 1)
    let o = run(&[
        "analyze",
        sc.to_str().unwrap(),
        "--q",
        q,
        "--no-closed-form",
        "--no-limits",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["limits"]["used"], false);
    assert_eq!(v["limits"]["scales"], serde_json::json!([1.0, 1.0]));
    // exact with limits: the uniform scale α
    let o = run(&[
        "analyze",
        sc.to_str().unwrap(),
        "--q",
        q,
        "--no-closed-form",
        "--solver",
        "exact",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let a = v["limits"]["step_scale"].as_f64().unwrap();
    assert!((0.0..1.0).contains(&a), "α = {a}");
}

#[test]
fn bad_method_names_list_the_valid_ones() {
    let sc = scenario("qp");
    let o = run(&[
        "report",
        sc.to_str().unwrap(),
        "--out",
        scratch_dir("bad").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("\"qp\"") && e.contains("exact, damped, sns or osns"),
        "{e}"
    );
    let ok = scenario("exact");
    let o = run(&[
        "analyze",
        ok.to_str().unwrap(),
        "--solver",
        "qp", // hqp is a solver since issue 12 §3 (tests/hqp_scenarios.rs)
        "--no-closed-form",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("exact, damped, sns or osns"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_exam_report_has_no_limit_bands() {
    // the exam's robots have no limits: nothing about them on the page
    let out = scratch_dir("clik-limits-ex1");
    let o = run(&[
        "report",
        "builtin:ex1",
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "0.2",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        !html.contains("limit-band")
            && !html.contains("scale-factors")
            && !html.contains("Solver:")
    );
    let (h, _) = csv(&out.join("clik_exact.csv"));
    assert_eq!(h.last().unwrap(), "class");
}
