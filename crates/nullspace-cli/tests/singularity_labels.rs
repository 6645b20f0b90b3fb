//! Issue 11 §2 through the binary: `analyze`, `singularities` and `report` (its CLIK CSVs)
//! agree on the class and on σ_min per level; a posture below a pose is not algorithmic
//! singular; near a singularity is `near_singular`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::run;

use serde_json::Value;
use std::path::{Path, PathBuf};

/// The README's tour configuration, as typed there (4 digits: 3.3e-6 rad from q3 = π/2).
#[allow(clippy::approx_constant)]
const TOUR: [f64; 3] = [0.5236, 2.0944, 1.5708];

fn ok(args: &[&str]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// A `report` run: its files are written whether or not the CLIK runs converge (exit 0 or
/// 3, "NOT CONVERGED" said in the output for the latter).
fn report(args: &[&str]) -> String {
    let o = run(args);
    let stdout = String::from_utf8(o.stdout).unwrap();
    let code = o.status.code();
    assert!(
        code == Some(0) || (code == Some(3) && stdout.contains("NOT CONVERGED")),
        "{args:?}: exit {code:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

fn temp_dir(tag: &str) -> PathBuf {
    common::scratch_dir(&format!("singularity-labels-{tag}"))
}

/// The panda with the hand's position, orientation and a posture of its 8 coordinates.
const PANDA: &str = r#"
format = "nullspace-scenario"
version = 1
name = "panda_pos_ori_posture"
model = "builtin:panda"

[[tasks]]
name = "pos"
type = "position"
frame = "panda_hand_tcp"

[[tasks]]
name = "ori"
type = "orientation"
frame = "panda_hand_tcp"

[[tasks]]
name = "posture"
type = "joint"
gain = 1.0
target = [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.02]

[initial]
q = [0.1, -0.6, 0.2, -2.0, 0.1, 1.4, 0.6, 0.02]

[clik]
duration = 0.05
"#;

/// builtin:ex1 started 3.3e-6 rad from its algorithmic singularity (the README's tour q).
const EX1_NEAR: &str = r#"
format = "nullspace-scenario"
version = 1
name = "ex1_near"
model = "builtin:planar3r-absolute"

[[tasks]]
name = "p"
type = "position"
frame = "ee"
components = "xy"
velocity = [0.1, -0.2]

[[tasks]]
name = "y_a"
type = "position"
frame = "point_a"
components = "y"
velocity = [0.3]

[initial]
q = [0.5236, 2.0944, 1.5708]

[clik]
duration = 0.003
"#;

fn scenario(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// A CSV read back: the header and the rows, each row as long as the header.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .collect();
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{}: {r:?}", path.display());
    }
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn analyze_json(scenario: &str, q: &[f64]) -> Value {
    let q: Vec<String> = q.iter().map(|x| format!("{x:?}")).collect();
    let text = ok(&[
        "analyze",
        scenario,
        "--q",
        &q.join(","),
        "--json",
        "--no-closed-form",
    ]);
    serde_json::from_str(&text).unwrap()
}

/// `singularities` over panda_joint2, panda_joint4 with pos, ori and posture: no point is
/// algorithmic singular away from the exact special values (the grid avoids 0 and ±π), and
/// every class is the one `analyze` gives at that point.
#[test]
fn panda_map_with_a_posture_level_has_no_algorithmic_points() {
    let dir = temp_dir("map");
    let sc = scenario(&dir, "panda.toml", PANDA);
    let out = dir.join("map");
    ok(&[
        "singularities",
        &sc,
        "--sweep",
        "panda_joint2,panda_joint4",
        "--grid",
        "24",
        "--range",
        "-3.1,3.0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (header, rows) = read_csv(&out.join("singularities.csv"));
    assert_eq!(rows.len(), 24 * 24);
    let class = column(&header, "class");
    let algorithmic = rows
        .iter()
        .filter(|r| r[class] == "algorithmic_singular")
        .count();
    assert_eq!(algorithmic, 0);
    let regular = rows.iter().filter(|r| r[class] == "regular").count();
    assert!(regular > rows.len() / 2, "{regular} of {}", rows.len());
    // the posture level's σ_min is that of the 2 directions left: 1
    let s3 = column(&header, "sigma_min_level_3_projected");
    assert!(
        rows.iter()
            .all(|r| (r[s3].parse::<f64>().unwrap() - 1.0).abs() < 1e-5)
    );
    // a few points against analyze (its classes with the map's ρ = 0.05)
    let base = [0.1, -0.6, 0.2, -2.0, 0.1, 1.4, 0.6, 0.02];
    for r in rows.iter().step_by(97) {
        let mut q = base;
        q[1] = r[0].parse().unwrap();
        q[3] = r[1].parse().unwrap();
        let qs: Vec<String> = q.iter().map(|x| format!("{x:?}")).collect();
        let v: Value = serde_json::from_str(&ok(&[
            "analyze",
            &sc,
            "--q",
            &qs.join(","),
            "--json",
            "--no-closed-form",
            "--near-singular-ratio",
            "0.05",
        ]))
        .unwrap();
        let kind = v["classification"]["kind"].as_str().unwrap();
        let want = if r[class].starts_with("near_") {
            "near_singular"
        } else {
            r[class].as_str()
        };
        assert_eq!(kind, want, "{r:?}");
        for k in 0..3 {
            let csv: f64 = r[column(&header, &format!("sigma_min_level_{}_projected", k + 1))]
                .parse()
                .unwrap();
            let json = v["levels"][k]["projected_sigma_min"].as_f64().unwrap();
            assert!(
                (csv - json).abs() <= 1e-6 * json.max(1e-3),
                "level {}: {csv} vs {json}",
                k + 1
            );
        }
    }
}

/// The same σ_min and class in `analyze` (JSON) and in the report's CLIK CSVs at the same q;
/// the posture level's σ_min is 1 in both (it was 0.000000 against 1).
#[test]
fn analyze_and_the_clik_csv_agree_on_sigma_min_and_class() {
    let dir = temp_dir("csv");
    let sc = scenario(&dir, "panda.toml", PANDA);
    let out = dir.join("report");
    report(&["report", &sc, "--out", out.to_str().unwrap()]);
    for file in ["clik_exact.csv", "clik_damped.csv"] {
        let (header, rows) = read_csv(&out.join(file));
        assert!(rows.len() > 10);
        for r in [&rows[0], &rows[rows.len() / 2], &rows[rows.len() - 1]] {
            let q: Vec<f64> = (1..=8).map(|i| r[i].parse().unwrap()).collect();
            let v = analyze_json(&sc, &q);
            assert_eq!(
                r[column(&header, "class")],
                v["classification"]["kind"].as_str().unwrap()
            );
            assert_eq!(r[column(&header, "class")], "regular");
            for k in 0..3 {
                let csv: f64 = r[column(&header, &format!("sigma_min_level_{}", k + 1))]
                    .parse()
                    .unwrap();
                let json = v["levels"][k]["projected_sigma_min"].as_f64().unwrap();
                assert!(
                    (csv - json).abs() < 1e-10,
                    "{file} level {}: {csv} vs {json}",
                    k + 1
                );
            }
            let level3 = &v["levels"][2];
            assert!((level3["projected_sigma_min"].as_f64().unwrap() - 1.0).abs() < 1e-9);
            assert_eq!(
                (
                    level3["freedom"].as_u64(),
                    level3["over_determined"].as_bool()
                ),
                (Some(2), Some(true))
            );
        }
    }
}

/// The README's tour example is near singular, with its condition number, in `analyze`
/// (JSON and text) and in the report's data (CLIK CSV class, and the page's marks).
#[test]
fn near_singular_in_analyze_and_in_the_report() {
    let v = analyze_json("builtin:ex1", &TOUR);
    let c = &v["classification"];
    assert_eq!(c["kind"], "near_singular", "{c}");
    assert_eq!(c["levels"], serde_json::json!([2]));
    let kappa = c["condition_number"].as_f64().unwrap();
    assert!(kappa > 1e5, "{kappa}");
    assert_eq!(v["levels"][1]["condition_number"].as_f64().unwrap(), kappa);
    let text = ok(&[
        "analyze",
        "builtin:ex1",
        "--q",
        "0.5236,2.0944,1.5708",
        "--no-closed-form",
    ]);
    assert!(
        text.contains("near singular: full rank, but level 2 ('y_a')"),
        "{text}"
    );
    assert!(!text.contains("\nregular"), "{text}");
    // exactly on the locus: algorithmic, not near
    let on = analyze_json(
        "builtin:ex1",
        &[TOUR[0], TOUR[1], std::f64::consts::FRAC_PI_2],
    );
    assert_eq!(on["classification"]["kind"], "algorithmic_singular");
    assert!(on["classification"]["condition_number"].is_null());

    let dir = temp_dir("near");
    let sc = scenario(&dir, "ex1_near.toml", EX1_NEAR);
    let out = dir.join("report");
    report(&["report", &sc, "--out", out.to_str().unwrap()]);
    let (header, rows) = read_csv(&out.join("clik_damped.csv"));
    let first = &rows[0];
    assert_eq!(first[column(&header, "class")], "near_singular");
    let csv_kappa: f64 = first[column(&header, "condition_number")].parse().unwrap();
    assert!(
        (csv_kappa - kappa).abs() < 1e-6 * kappa,
        "{csv_kappa} vs {kappa}"
    );
    let csv_sigma: f64 = first[column(&header, "sigma_min_level_2")].parse().unwrap();
    let json_sigma = v["levels"][1]["projected_sigma_min"].as_f64().unwrap();
    assert!(
        (csv_sigma - json_sigma).abs() < 1e-12,
        "{csv_sigma} vs {json_sigma}"
    );
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        page.contains("near singular: level 2"),
        "no near-singular mark"
    );
    assert!(
        !page.contains("algorithmic: levels"),
        "a near-singular entry marked algorithmic"
    );
}

/// The ratios are checked, with the flag named and exit code 2.
#[test]
fn near_singular_ratios_outside_zero_one_are_refused() {
    for args in [
        &["analyze", "builtin:ex1", "--near-singular-ratio", "0"][..],
        &["analyze", "builtin:ex1", "--near-singular-ratio", "1.5"][..],
        &[
            "singularities",
            "builtin:ex1",
            "--sweep",
            "q2,q3",
            "--threshold",
            "2",
        ][..],
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("a ratio in (0, 1)"), "{args:?}: {err}");
        assert!(err.contains(args[args.len() - 2]), "{args:?}: {err}");
    }
}
