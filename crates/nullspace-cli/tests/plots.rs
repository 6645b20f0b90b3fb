//! Issue 15 §2/§3: `report --plot` (and `[report] plots`), units on every axis, the exact
//! run's spikes clipped with a mark, the singularity map within the joint limits with
//! `--map`/`--map-range`, and `--svg`/`--png`/`--snapshot-times`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr};
use std::path::{Path, PathBuf};

/// The panda's hand sent to a point with a posture task below it (damped only).
const PANDA: &str = r#"
format = "nullspace-scenario"
version = 1
name = "panda_plots"
model = "builtin:panda"
[model_options]
lock = { panda_finger_joint1 = 0.0 }
[[tasks]]
name = "pos"
type = "position"
frame = "panda_hand_tcp"
target = [0.55, 0.0, 0.45]
gain = 5.0
[solver]
method = "damped"
[initial]
q = [0, -0.3, 0, -1.2, 0, 1.5, 0.8]
[clik]
duration = 0.3
REPORT
"#;

fn panda(report: &str) -> PathBuf {
    let dir = scratch_dir("plots-panda");
    let p = dir.join("panda.toml");
    std::fs::write(&p, PANDA.replace("REPORT", report)).unwrap();
    p
}

fn report(args: &[&str]) -> (PathBuf, std::process::Output) {
    let out = scratch_dir("plots-report");
    let mut a = vec!["report"];
    a.extend_from_slice(args);
    let o_dir = out.join("html");
    let o_str = o_dir.to_str().unwrap().to_string();
    a.extend_from_slice(&["--out", &o_str]);
    let o = run(&a);
    (out, o)
}

fn kinds(html: &str) -> Vec<String> {
    html.split("data-plot=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().to_string())
        .collect()
}

#[test]
fn plot_selects_the_plots_drawn() {
    let (out, o) = report(&["builtin:ex1", "--plot", "joints,sigma"]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("html/index.html")).unwrap();
    assert_eq!(kinds(&html), ["joints", "sigma"]);
    assert!(!html.contains("singular loci"), "the map was not asked for");
    // all by default
    let (out, _) = report(&["builtin:ex1"]);
    let html = std::fs::read_to_string(out.join("html/index.html")).unwrap();
    let k = kinds(&html);
    for want in [
        "errors",
        "joints",
        "velocities",
        "sigma",
        "manipulability",
        "map",
    ] {
        assert!(k.iter().any(|x| x == want), "{want} missing from {k:?}");
    }
}

#[test]
fn scenario_report_section_selects_and_the_flag_replaces_it() {
    let sc = panda("[report]\nplots = [\"errors\", \"manipulability\"]");
    let (out, o) = report(&[sc.to_str().unwrap()]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("html/index.html")).unwrap();
    assert_eq!(kinds(&html), ["errors", "manipulability"]);
    let (out, _) = report(&[sc.to_str().unwrap(), "--plot", "velocities"]);
    let html = std::fs::read_to_string(out.join("html/index.html")).unwrap();
    assert_eq!(kinds(&html), ["velocities"]);
}

#[test]
fn bad_plot_names_exit_2_with_the_list() {
    let (out, o) = report(&["builtin:ex1", "--plot", "joints,bogus"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("unknown plot 'bogus'"), "{e}");
    assert!(e.contains("errors, joints, velocities, sigma"), "{e}");
    assert!(!out.join("html/index.html").exists());
    let sc = panda("[report]\nplots = [\"sigmaa\"]");
    let (_, o) = report(&[sc.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("[report] plots: unknown plot 'sigmaa'"));
}

/// The y label (the rotated text) and the x label of an SVG plot.
fn axis_labels(svg: &str) -> (String, String) {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let texts: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .collect();
    let y = texts
        .iter()
        .find(|n| {
            n.attribute("transform")
                .is_some_and(|t| t.starts_with("rotate"))
        })
        .and_then(|n| n.text())
        .unwrap_or_default()
        .to_string();
    let x = texts
        .iter()
        .filter(|n| n.attribute("text-anchor") == Some("middle"))
        .filter(|n| n.attribute("transform").is_none())
        .filter_map(|n| n.text())
        .find(|t| t.contains(" ("))
        .unwrap_or_default()
        .to_string();
    (x, y)
}

#[test]
fn svg_writes_parseable_plots_with_units_on_every_axis() {
    let out = scratch_dir("plots-svg");
    let svg_dir = out.join("svg");
    let (_, o) = report(&[
        "builtin:ex1",
        "--svg",
        svg_dir.to_str().unwrap(),
        "--snapshot-times",
        "0,0.5",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let mut names: Vec<String> = std::fs::read_dir(&svg_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    for want in [
        "errors.svg",
        "joints.svg",
        "sigma.svg",
        "singularity_map.svg",
        "robot_clik_exact_t0.500.svg",
        "robot_clik_damped_t0.000.svg",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
    }
    for n in names.iter().filter(|n| !n.starts_with("robot_")) {
        let svg = std::fs::read_to_string(svg_dir.join(n)).unwrap();
        let (x, y) = axis_labels(&svg);
        // a unit in parentheses on both axes
        for label in [&x, &y] {
            assert!(
                label.contains('(') && label.ends_with(')'),
                "{n}: axis label '{label}'"
            );
        }
    }
    let errors = std::fs::read_to_string(svg_dir.join("errors.svg")).unwrap();
    assert!(axis_labels(&errors).1.contains("m or rad"));
}

/// The numbers of the y ticks (right-aligned texts) of a plot.
fn y_ticks(svg: &str) -> Vec<f64> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text") && n.attribute("text-anchor") == Some("end"))
        .filter_map(|n| n.text()?.parse().ok())
        .collect()
}

#[test]
fn the_exact_runs_spikes_are_clipped_with_a_mark() {
    let out = scratch_dir("plots-clip");
    let svg_dir = out.join("svg");
    let (_, o) = report(&[
        "builtin:ex1",
        "--plot",
        "velocities",
        "--svg",
        svg_dir.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let svg = std::fs::read_to_string(svg_dir.join("velocities.svg")).unwrap();
    // the exact |q̇| passes 600 rad/s near the singularity; the axis stays at the damped scale
    let top = y_ticks(&svg).into_iter().fold(f64::NEG_INFINITY, f64::max);
    assert!(top < 100.0, "the y axis goes to {top}");
    assert!(svg.contains(r#"class="clip-mark""#));
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let note = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("clipped"))
        .and_then(|n| n.text())
        .unwrap()
        .to_string();
    assert!(note.contains("|q̇| exact (to "), "{note}");
    let to: f64 = note
        .split("(to ")
        .nth(1)
        .unwrap()
        .trim_end_matches(')')
        .parse()
        .unwrap();
    assert!(to > 100.0 && to > 5.0 * top, "{note}");
}

/// A CSV's column as numbers.
fn column(path: &Path, i: usize) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

fn range(v: &[f64]) -> (f64, f64) {
    (
        v.iter().copied().fold(f64::INFINITY, f64::min),
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

#[test]
fn the_map_sweeps_within_the_panda_joint_limits_and_takes_axes_and_ranges() {
    let sc = panda("");
    let (out, o) = report(&[sc.to_str().unwrap(), "--plot", "map"]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let csv = out.join("html/singularities.csv");
    let header = std::fs::read_to_string(&csv).unwrap();
    assert!(
        header.starts_with("panda_joint1,panda_joint2,"),
        "{}",
        &header[..40]
    );
    // the panda's limits: joint1 ±2.8973, joint2 ±1.7628
    let (lo, hi) = range(&column(&csv, 0));
    assert!(
        (lo + 2.8973).abs() < 1e-9 && (hi - 2.8973).abs() < 1e-9,
        "{lo} {hi}"
    );
    let (lo, hi) = range(&column(&csv, 1));
    assert!(
        (lo + 1.7628).abs() < 1e-9 && (hi - 1.7628).abs() < 1e-9,
        "{lo} {hi}"
    );
    let (out, o) = report(&[
        sc.to_str().unwrap(),
        "--plot",
        "map",
        "--map",
        "panda_joint2,panda_joint4",
        "--map-range",
        "panda_joint2=-1:1",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let csv = out.join("html/singularities.csv");
    assert!(
        std::fs::read_to_string(&csv)
            .unwrap()
            .starts_with("panda_joint2,panda_joint4,")
    );
    assert_eq!(range(&column(&csv, 0)), (-1.0, 1.0));
    let (lo, hi) = range(&column(&csv, 1));
    assert!(
        (lo + 3.0718).abs() < 1e-9 && (hi + 0.0698).abs() < 1e-9,
        "{lo} {hi}"
    );
    // a range for a coordinate not on the map
    let (_, o) = report(&[
        sc.to_str().unwrap(),
        "--plot",
        "map",
        "--map-range",
        "panda_joint5=-1:1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not one of the map's two coordinates"));
}

#[test]
fn map_title_and_legend_fit_in_the_picture() {
    let out = scratch_dir("plots-map");
    let svg_dir = out.join("svg");
    let (_, o) = report(&[
        "builtin:ex1",
        "--plot",
        "map",
        "--svg",
        svg_dir.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let svg = std::fs::read_to_string(svg_dir.join("singularity_map.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let root = doc.root_element();
    let width: f64 = root.attribute("width").unwrap().parse().unwrap();
    // every text's estimated extent (0.6 em per character) lies inside the picture
    for n in doc
        .descendants()
        .filter(|n| n.has_tag_name("text") && n.attribute("transform").is_none())
    {
        let text = n.text().unwrap_or_default();
        let x: f64 = n.attribute("x").unwrap().parse().unwrap();
        let size: f64 = n
            .attribute("font-size")
            .map_or(12.0, |s| s.parse().unwrap());
        let w = 0.6 * size * text.chars().count() as f64;
        let (l, r) = match n.attribute("text-anchor") {
            Some("middle") => (x - w / 2.0, x + w / 2.0),
            Some("end") => (x - w, x),
            _ => (x, x + w),
        };
        assert!(
            l >= 0.0 && r <= width,
            "'{text}' spans {l:.0}..{r:.0} of {width}"
        );
    }
}

#[test]
fn png_writes_valid_non_blank_images_and_robot_snapshots() {
    let out = scratch_dir("plots-png");
    let png_dir = out.join("png");
    let (_, o) = report(&[
        "builtin:ex1",
        "--plot",
        "errors",
        "--png",
        png_dir.to_str().unwrap(),
        "--snapshot-times",
        "0,0.5,1",
    ]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let mut names: Vec<String> = std::fs::read_dir(&png_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "errors.png",
            "robot_clik_damped_t0.000.png",
            "robot_clik_damped_t0.500.png",
            "robot_clik_damped_t1.000.png",
            "robot_clik_exact_t0.000.png",
            "robot_clik_exact_t0.500.png",
            "robot_clik_exact_t1.000.png"
        ]
    );
    let mut robots = Vec::new();
    for n in &names {
        let bytes = std::fs::read(png_dir.join(n)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{n}");
        let img = resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap();
        let ink = img
            .pixels()
            .iter()
            .filter(|p| p.red() < 200 || p.green() < 200 || p.blue() < 200)
            .count();
        assert!(ink > 500, "{n}: {ink} drawn pixels");
        if n.starts_with("robot_clik_exact") {
            robots.push(img.data().to_vec());
        }
    }
    // the robot moves between the snapshots
    assert_ne!(robots[0], robots[1]);
    assert_ne!(robots[1], robots[2]);
}

#[test]
fn a_bad_output_folder_writes_nothing() {
    let out = scratch_dir("plots-bad");
    let file = out.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let html = out.join("html");
    let o = run(&[
        "report",
        "builtin:ex1",
        "--out",
        html.to_str().unwrap(),
        "--png",
        file.join("png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--png"), "{}", stderr(&o));
    assert!(!html.join("index.html").exists() && !html.join("clik_exact.csv").exists());
}
