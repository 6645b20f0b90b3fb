//! Issue 15 §1: the report's 3-D view — shapes from the URDF, meshes next to it and through
//! `--package-path`, the fallbacks with their notes, and the WebGL canvas drawing in a
//! headless browser.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, test_data};

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `VIEW3D` object a report page carries.
fn view3d(html: &str) -> Value {
    let start = html.find("const VIEW3D = ").unwrap() + "const VIEW3D = ".len();
    let end = start + html[start..].find(";\nconst COLORS").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

/// A binary STL of one triangle.
fn triangle_stl() -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend(1u32.to_le_bytes());
    for v in [[0f32; 3], [0.0; 3], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]] {
        for x in v {
            b.extend(x.to_le_bytes());
        }
    }
    b.extend([0, 0]);
    b
}

/// A two-link robot whose links are a mesh next to the URDF, a `package://` mesh and a
/// missing mesh; and its scenario.
fn robot(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("meshes/base.stl"), triangle_stl()).unwrap();
    let pkg = dir.join("share/arm_pkg/meshes");
    std::fs::create_dir_all(&pkg).unwrap();
    std::fs::write(pkg.join("upper.stl"), triangle_stl()).unwrap();
    let link = |name: &str, mesh: &str| {
        format!(
            r#"<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  <visual><geometry><mesh filename="{mesh}"/></geometry></visual></link>"#
        )
    };
    let urdf = format!(
        r#"<robot name="meshy">{}{}{}
<link name="tip"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="2"/></joint>
<joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="2"/></joint>
<joint name="tip" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="0.4 0 0"/></joint>
</robot>"#,
        link("base", "meshes/base.stl"),
        link("upper", "package://arm_pkg/meshes/upper.stl"),
        link("fore", "package://arm_pkg/meshes/missing.stl"),
    );
    std::fs::write(dir.join("meshy.urdf"), urdf).unwrap();
    let scenario = r#"format = "nullspace-scenario"
version = 1
name = "meshy"
model = "meshy.urdf"
[[tasks]]
name = "tip"
type = "position"
frame = "tip"
components = "xy"
velocity = ["0.1", "0"]
[initial]
q = [0.3, 0.6]
[clik]
dt = 0.01
duration = 0.5
"#;
    std::fs::write(dir.join("meshy.toml"), scenario).unwrap();
    dir.join("meshy.toml")
}

#[test]
fn meshes_resolve_next_to_the_urdf_and_through_package_path_and_a_missing_one_is_noted() {
    let dir = scratch_dir("view3d-meshes");
    let scenario = robot(&dir);
    let out = dir.join("report");
    let share = dir.join("share");
    let o = run(&[
        "report",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--package-path",
        share.to_str().unwrap(),
    ]);
    assert!(
        o.status.code().is_some_and(|c| c == 0 || c == 3),
        "{}",
        stderr(&o)
    );
    let err = stderr(&o);
    assert!(
        err.contains("warning: 3-D view: meshes not found for 1 link(s) (fore;")
            && err.contains("drawn as skeleton capsules"),
        "{err}"
    );
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        html.contains("class=\"v3d-notes\"")
            && html.contains("meshes not found for 1 link(s) (fore"),
        "the note is on the page"
    );
    let v = view3d(&html);
    let geom = &v["geoms"][0];
    // base (next to the URDF) and upper (package://) are meshes; fore (body 2) a skeleton
    assert_eq!(geom["meshes"].as_array().unwrap().len(), 2, "{geom}");
    let parts: Vec<(u64, &str)> = geom["parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["body"].as_u64().unwrap(), p["kind"].as_str().unwrap()))
        .collect();
    assert_eq!(parts, [(0, "mesh"), (1, "mesh")]);
    assert_eq!(geom["skeleton"], serde_json::json!([2]));
    // the motion: 3 bodies × 7 u16 per sample, both runs
    let clik = &v["anims"]["clik"];
    assert_eq!(clik["geom"], 0);
    for r in clik["runs"].as_array().unwrap() {
        let bytes = r["poses"]["data"].as_str().unwrap().len() / 4 * 3;
        let samples = r["near"].as_array().unwrap().len();
        assert!(samples > 10);
        assert!(
            bytes.abs_diff(samples * 3 * 7 * 2) <= 2,
            "{bytes} bytes for {samples} samples"
        );
    }
    // without the package path, upper is not found either: two links noted
    let o = run(&[
        "report",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.code().is_some_and(|c| c == 0 || c == 3),
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("meshes not found for 2 link(s) (upper, fore;")
            && stderr(&o).contains("no --package-path given"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_package_path_that_is_not_a_folder_is_refused_before_anything_is_written() {
    let dir = scratch_dir("view3d-badpath");
    let out = dir.join("never");
    let o = run(&[
        "report",
        "builtin:ex1",
        "--out",
        out.to_str().unwrap(),
        "--package-path",
        dir.join("no-such-folder").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--package-path")
            && stderr(&o).contains("no-such-folder: not a folder"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_exam_robots_are_drawn_as_skeletons_and_the_primitive_panda_from_its_shapes() {
    let dir = scratch_dir("view3d-geom");
    let o = run(&[
        "report",
        "builtin:ex1",
        "--out",
        dir.join("ex1").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(!stderr(&o).contains("3-D view"), "no shapes, no warning");
    let v = view3d(&std::fs::read_to_string(dir.join("ex1/index.html")).unwrap());
    assert_eq!(v["geoms"][0]["skeleton"], serde_json::json!([0, 1, 2, 3]));
    assert!(v["geoms"][0]["parts"].as_array().unwrap().is_empty());
    let scenario = test_data("view3d/panda_posture.toml");
    let o = run(&[
        "report",
        scenario.to_str().unwrap(),
        "--out",
        dir.join("panda").to_str().unwrap(),
    ]);
    assert!(
        o.status.code().is_some_and(|c| c == 0 || c == 3),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("3-D view"), "{}", stderr(&o));
    let html = std::fs::read_to_string(dir.join("panda/index.html")).unwrap();
    let v = view3d(&html);
    let g = &v["geoms"][0];
    assert_eq!(g["parts"].as_array().unwrap().len(), 11);
    assert!(g["skeleton"].as_array().unwrap().is_empty());
    // a page, not a download: the whole report stays under 1.5 MB
    assert!(html.len() < 1_500_000, "{} bytes", html.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The chromium binary, if the machine has one.
fn chromium() -> Option<String> {
    if let Ok(p) = std::env::var("CHROMIUM") {
        return Some(p);
    }
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .find(|p| Path::new(p).exists())
    .map(|p| p.to_string())
}

/// The DOM of a page after `budget_ms` of virtual time, and the browser's log.
fn dump_dom(browser: &str, profile: &Path, url: &str, budget_ms: u32) -> Option<(String, String)> {
    let o = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            &format!("--user-data-dir={}", profile.display()),
            &format!("--virtual-time-budget={budget_ms}"),
            "--dump-dom",
            url,
        ])
        .output()
        .unwrap();
    o.status.success().then(|| {
        (
            String::from_utf8_lossy(&o.stdout).to_string(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    })
}

/// The values of a `data-NAME` attribute in a page, in order.
fn attribute(html: &str, name: &str) -> Vec<String> {
    html.split(&format!(" data-{name}=\""))
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].to_string())
        .collect()
}

fn numbers(html: &str, name: &str) -> Vec<f64> {
    attribute(html, name)
        .iter()
        .map(|s| s.parse().unwrap())
        .collect()
}

/// The 3-D canvas in a real browser (headless Chromium, WebGL by SwiftShader): on the panda
/// with primitive shapes and on the exam's robots it draws (pixels unlike the background),
/// draws something else 0.25 s of playback later, answers the orbit, pan, zoom and preset
/// controls, raises no JavaScript error, and plays.
/// Skipped without Chromium, unless NULLSPACE_REQUIRE_BROWSER is set (as `.ci/run` does).
#[test]
fn the_3d_view_draws_in_a_headless_browser() {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var("NULLSPACE_REQUIRE_BROWSER").is_err(),
            "NULLSPACE_REQUIRE_BROWSER is set but no chromium was found"
        );
        eprintln!("no chromium on this machine: the browser test is skipped");
        return;
    };
    let dir = scratch_dir("view3d-browser");
    let panda = test_data("view3d/panda_posture.toml");
    let cases: [(&str, &str, usize); 3] = [
        ("panda", panda.to_str().unwrap(), 1),
        ("ex1", "builtin:ex1", 1),
        ("ex2", "builtin:ex2", 1),
    ];
    for (name, scenario, views) in cases {
        let out = dir.join(name);
        let o = run(&["report", scenario, "--out", out.to_str().unwrap()]);
        assert!(
            o.status.code().is_some_and(|c| c == 0 || c == 3),
            "{}",
            stderr(&o)
        );
        let page = out.join("index.html");
        let url = format!("file://{}#test3d", page.display());
        let Some((html, log)) = dump_dom(&browser, &dir.join(format!("chrome-{name}")), &url, 2000)
        else {
            assert!(
                std::env::var("NULLSPACE_REQUIRE_BROWSER").is_err(),
                "chromium does not start"
            );
            eprintln!("chromium does not start on this machine: the browser test is skipped");
            return;
        };
        assert!(
            !log.contains("Uncaught"),
            "{name}: JavaScript errors:\n{log}"
        );
        assert_eq!(
            attribute(&html, "gl"),
            vec!["webgl"; views],
            "{name}: WebGL view set up"
        );
        let (lit0, lit1) = (numbers(&html, "gllit0"), numbers(&html, "gllit1"));
        let (h0, h1) = (attribute(&html, "glhash0"), attribute(&html, "glhash1"));
        // the canvas is 900 × 500: the ground, the robot and the overlays cover well over 2 %
        assert!(
            lit0[0] > 9000.0 && lit1[0] > 9000.0,
            "{name}: {lit0:?} {lit1:?} pixels drawn"
        );
        assert_ne!(
            h0, h1,
            "{name}: the image changed after a step of the animation"
        );
        // each control changes the image: orbit, pan, zoom, a preset view
        let mut before = h1[0].clone();
        for control in ["glorbit", "glpan", "glzoom", "glpreset"] {
            let now = attribute(&html, control);
            assert_eq!(now.len(), 1, "{name}: {control}");
            assert_ne!(now[0], before, "{name}: {control} changed nothing");
            before = now[0].clone();
        }
        if name == "panda" {
            assert!(
                numbers(&html, "glparts")[0] >= 11.0,
                "{name}: the shapes drawn"
            );
        } else {
            assert!(
                numbers(&html, "glrods")[0] >= 2.0,
                "{name}: the skeleton drawn"
            );
        }
        // #play: the view plays
        let url = format!("file://{}#play", page.display());
        let (html, log) = dump_dom(
            &browser,
            &dir.join(format!("chrome-{name}-play")),
            &url,
            1500,
        )
        .unwrap();
        assert!(
            !log.contains("Uncaught"),
            "{name}: JavaScript errors:\n{log}"
        );
        // the clock advanced (how far depends on the machine's load: no timing is asserted)
        let t = numbers(&html, "glt");
        assert!(t[0] > 0.0, "{name}: played to t = {t:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn joints_near_a_limit_are_listed_per_sample_for_the_colouring() {
    // the panda's joint 4 has limits [-3.0718, -0.0698]: driving it up at 1 rad/s from -0.6
    // enters the last 5 % of its range (above -0.2199) after about 0.38 s
    let dir = scratch_dir("view3d-limits");
    let scenario = dir.join("limits.toml");
    std::fs::write(
        &scenario,
        format!(
            r#"format = "nullspace-scenario"
version = 1
name = "limits"
model = "{}"
[model_options]
lock = {{ panda_finger_joint1 = 0.0 }}
[[tasks]]
name = "elbow"
type = "joint"
coordinates = ["panda_joint4"]
velocity = ["1"]
[initial]
q = [0, 0, 0, -0.6, 0, 1.571, 0.785]
[clik]
dt = 0.01
duration = 0.6
"#,
            test_data("view3d/panda_primitives.urdf").display()
        ),
    )
    .unwrap();
    let o = run(&[
        "report",
        scenario.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(
        o.status.code().is_some_and(|c| c == 0 || c == 3),
        "{}",
        stderr(&o)
    );
    let v = view3d(&std::fs::read_to_string(dir.join("out/index.html")).unwrap());
    let near = v["anims"]["clik"]["runs"][0]["near"]
        .as_array()
        .unwrap()
        .clone();
    let first = near.first().unwrap().as_array().unwrap();
    let last = near.last().unwrap().as_array().unwrap();
    assert!(
        first.is_empty(),
        "at q4 = -0.6 no joint is near a limit: {first:?}"
    );
    assert_eq!(
        last,
        &vec![serde_json::json!(4)],
        "body 4 (moved by panda_joint4) near its upper limit"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
