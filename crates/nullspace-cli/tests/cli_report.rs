//! Drives the real `nullspace` binary: `report` (the page, and the page in a headless browser) (split by topic from the former
//! `tests/cli.rs`; the tests keep their names).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod cli_support;
mod common;
use cli_support::{assert_svg, temp_dir, temp_file};
use common::{run, stderr};
use std::process::Command;

#[test]
fn report_writes_a_self_contained_page() {
    let dir = temp_dir("report-ex1");
    let o = run(&["report", "builtin:ex1", "--out", dir.to_str().unwrap()]);
    // ex1's tasks cannot both be tracked: the runs end far from the references (exit code 3)
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.matches("<svg").count() >= 5, "plots inline");
    assert!(
        html.contains("const ANIMS") && html.contains("<canvas"),
        "the animation"
    );
    assert!(
        !html.contains("http://")
            || html.matches("http://").count()
                == html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count(),
        "no network access but the SVG namespace"
    );
    assert!(!html.contains("NaN"));
    // every inline SVG is well-formed XML
    for chunk in html.split("<svg").skip(1) {
        let end = chunk.find("</svg>").unwrap();
        assert_svg(&format!("<svg{}</svg>", &chunk[..end]));
    }
    assert!(dir.join("clik_exact.csv").exists() && dir.join("singularities.csv").exists());
    let o = run(&[
        "report",
        "builtin:ex2",
        "--out",
        dir.join("ex2").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(dir.join("ex2/index.html")).unwrap();
    assert!(html.contains("simulation") && html.matches("<svg").count() >= 5);
}

/// The values of a `data-NAME` attribute in a page, in order.
fn data_attribute(html: &str, name: &str) -> Vec<u64> {
    html.split(&format!("data-{name}=\""))
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].parse().unwrap())
        .collect()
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
    .find(|p| std::path::Path::new(p).exists())
    .map(|p| p.to_string())
}

/// The report in a real browser (headless Chromium): no JavaScript error, the plots and the
/// animation are there, the animation advances when played, and a screenshot is not blank.
/// `.ci/run` installs Chromium and sets NULLSPACE_REQUIRE_BROWSER=1, so that CI never skips it.
#[test]
fn report_in_a_headless_browser() {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var("NULLSPACE_REQUIRE_BROWSER").is_err(),
            "NULLSPACE_REQUIRE_BROWSER is set but no chromium was found"
        );
        eprintln!("no chromium on this machine: the browser test is skipped");
        return;
    };
    let out = temp_file("keep", "");
    let base = std::path::Path::new(&out).parent().unwrap().to_path_buf();
    let dir = base.join("report-browser");
    let o = run(&["report", "builtin:ex1", "--out", dir.to_str().unwrap()]);
    assert!(o.status.code() == Some(3), "{}", stderr(&o)); // not converged, page written
    let url = format!("file://{}#play", dir.join("index.html").display());
    let flags = |profile: &str| -> Vec<String> {
        [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([format!("--user-data-dir={}", base.join(profile).display())])
        .collect()
    };
    let dom = Command::new(&browser)
        .args(flags("chrome-dom"))
        .args(["--virtual-time-budget=3000", "--dump-dom", &url])
        .output()
        .unwrap();
    if !dom.status.success() && std::env::var("NULLSPACE_REQUIRE_BROWSER").is_err() {
        eprintln!("chromium does not start on this machine: the browser test is skipped");
        return;
    }
    let (html, log) = (
        String::from_utf8_lossy(&dom.stdout).to_string(),
        String::from_utf8_lossy(&dom.stderr).to_string(),
    );
    assert!(!log.contains("Uncaught"), "JavaScript errors:\n{log}");
    assert!(
        html.matches("<svg").count() >= 5 && html.contains("<canvas"),
        "plots and animation present"
    );
    let frames = data_attribute(&html, "frame");
    assert!(
        !frames.is_empty() && frames.iter().all(|&f| f > 0),
        "the animation advanced: frames {frames:?}"
    );
    // the drawing: exact and damped side by side, each with its 4 links (base, 3 links), the
    // triads of the task frames ee and point_a, and the targets of p (a point) and y_a (a line)
    assert_eq!(data_attribute(&html, "links"), [8], "links drawn");
    assert_eq!(data_attribute(&html, "triads"), [4], "task frames drawn");
    assert_eq!(data_attribute(&html, "targets"), [4], "task targets drawn");
    // a constrained simulation draws its constraint: the exam's line x = k
    let ex2 = base.join("report-browser-ex2");
    let o = run(&["report", "builtin:ex2", "--out", ex2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dom = Command::new(&browser)
        .args(flags("chrome-dom-ex2"))
        .args([
            "--virtual-time-budget=2000",
            "--dump-dom",
            &format!("file://{}#play", ex2.join("index.html").display()),
        ])
        .output()
        .unwrap();
    let (html2, log) = (
        String::from_utf8_lossy(&dom.stdout).to_string(),
        String::from_utf8_lossy(&dom.stderr).to_string(),
    );
    assert!(!log.contains("Uncaught"), "JavaScript errors:\n{log}");
    assert!(
        data_attribute(&html2, "frame")[0] > 0,
        "the simulation plays"
    );
    assert_eq!(
        data_attribute(&html2, "guides"),
        [1],
        "the line x = k drawn"
    );
    assert_eq!(
        data_attribute(&html2, "triads"),
        [1],
        "the end-effector frame drawn"
    );
    let shot = base.join("report.png");
    let o = Command::new(&browser)
        .args(flags("chrome-shot"))
        .args([
            format!("--screenshot={}", shot.display()),
            "--window-size=1000,1400".to_string(),
            url,
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = std::fs::read(&shot).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "a PNG");
    // a blank 1000×1400 page compresses to a few kB; plots, text and the robot do not
    assert!(
        png.len() > 30_000,
        "screenshot of {} bytes looks blank",
        png.len()
    );
}
