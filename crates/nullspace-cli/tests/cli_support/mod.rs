//! Helpers of the CLI topic tests (`cli_*.rs`): repository paths, scratch files, and the
//! assertions they share.

#![allow(dead_code, clippy::unwrap_used)]

use crate::common::{stderr, stdout};
use std::path::PathBuf;
use std::process::Output;
use std::sync::atomic::{AtomicUsize, Ordering};

pub fn repo(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

pub fn temp_file(name: &str, text: &str) -> String {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "nullspace-cli-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

/// A fresh scratch folder path `NAME` (not created).
pub fn temp_dir(name: &str) -> PathBuf {
    let keep = temp_file("keep", "");
    std::path::Path::new(&keep).parent().unwrap().join(name)
}

/// The number ending the last line of `s` that contains `needle` (a demo's closing error).
#[track_caller]
pub fn closing_error(s: &str, needle: &str) -> f64 {
    let last = s.lines().rfind(|l| l.contains(needle)).unwrap();
    last.split_whitespace().last().unwrap().parse().unwrap()
}

#[track_caller]
pub fn assert_input_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {}", stderr(o));
    assert!(
        stdout(o).is_empty(),
        "no output on error, got: {}",
        stdout(o)
    );
    assert!(
        stderr(o).contains(needle),
        "stderr should mention '{needle}': {}",
        stderr(o)
    );
}

/// An SVG that parses as XML, with text (axis labels, legend) in it.
#[track_caller]
pub fn assert_svg(text: &str) {
    let doc = roxmltree::Document::parse(text).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let texts = doc.descendants().filter(|n| n.has_tag_name("text")).count();
    assert!(texts >= 4, "labels and legend: {texts} text elements");
}
