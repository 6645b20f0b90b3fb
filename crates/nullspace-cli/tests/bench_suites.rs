//! Issue 12 §5: `nullspace bench --suite sns|ik` (tiny sizes; no time is asserted).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, stdout, test_data};

use serde_json::Value;

const TINY: [&str; 6] = ["--batches", "1", "--batch-ms", "0.5", "--samples", "4"];

#[test]
fn the_sns_suite_times_every_case_and_saturates_where_it_says() {
    let mut args = vec!["bench", "--suite", "sns", "--json"];
    args.extend(TINY);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 15);
    for r in results {
        let name = r["algorithm"].as_str().unwrap();
        assert!(r["median_ns"].as_f64().unwrap() > 0.0, "{name}");
        let share = r["saturating_share"].as_f64().unwrap();
        let scale = r["mean_scale"].as_f64().unwrap();
        if name.ends_with("saturating") {
            assert_eq!(share, 1.0, "{name}");
            assert!(scale < 1.0, "{name}: {scale}");
        } else if name.starts_with("sns_") {
            // inside the box: nothing saturates, every level in full
            assert_eq!((share, scale), (0.0, 1.0), "{name}");
        } else if !name.starts_with("acc") {
            assert_eq!(scale, 1.0, "{name}");
        }
    }
    for levels in ["1level", "2levels", "3levels"] {
        for variant in ["sns", "osns"] {
            let name = format!("{variant}_{levels}_saturating");
            assert!(
                results.iter().any(|r| r["algorithm"] == name.as_str()),
                "{name}"
            );
        }
    }
    // the text form says its size first, then one line per case
    let mut args = vec!["bench", "--suite", "sns"];
    args.extend(TINY);
    let text = stdout(&run(&args));
    assert!(
        text.starts_with("# suite sns: 15 cases × 4 random 7-joint stacks"),
        "{text}"
    );
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("sns 7 ")).collect();
    assert_eq!(lines.len(), 15, "{text}");
}

#[test]
fn the_ik_suite_writes_poses_that_its_results_match() {
    let dir = scratch_dir("bench-ik");
    let file = dir.join("poses.jsonl");
    let mut args = vec!["bench", "--suite", "ik", "--json", "--restarts", "2"];
    args.extend(TINY);
    args.extend(["--write-problems", file.to_str().unwrap()]);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let results = v["results"].as_array().unwrap();
    let names: Vec<&str> = results
        .iter()
        .map(|r| r["model"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["panda", "ur5"]);
    let lines: Vec<Value> = std::fs::read_to_string(&file)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 8);
    for r in results {
        let mine: Vec<&Value> = lines.iter().filter(|l| l["robot"] == r["model"]).collect();
        assert_eq!(mine.len(), 4);
        let ok = mine
            .iter()
            .filter(|l| l["ours"]["converged"] == true)
            .count();
        assert_eq!(r["converged"].as_u64(), Some(ok as u64));
        for l in &mine {
            let q0: Vec<f64> = l["q0"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let (lo, hi) = (
                l["q_min"].as_array().unwrap(),
                l["q_max"].as_array().unwrap(),
            );
            for j in 0..q0.len() {
                if let (Some(a), Some(b)) = (lo[j].as_f64(), hi[j].as_f64()) {
                    assert!(q0[j] >= a && q0[j] <= b, "seed outside the limits");
                }
            }
            if l["ours"]["converged"] == true {
                assert!(l["ours"]["position_error"].as_f64().unwrap() <= 1e-6);
                assert!(l["ours"]["orientation_error"].as_f64().unwrap() <= 1e-6);
            }
        }
    }
    assert_eq!(lines[0]["locked"][0], "panda_finger_joint1");
}

#[test]
fn the_ik_suite_takes_a_vendor_urdf_and_a_frame() {
    let urdf = test_data("ik/xarm7.urdf");
    let mut args = vec![
        "bench",
        urdf.to_str().unwrap(),
        "--suite",
        "ik",
        "--frame",
        "link_eef",
    ];
    args.extend(TINY);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.lines().any(|l| l.starts_with("xarm7 7 ik_pose ")),
        "{text}"
    );
}

#[test]
fn bench_suites_refuse_what_they_cannot_run() {
    for (args, needle) in [
        (vec!["bench", "--suite", "nope"], "--suite"),
        (vec!["bench", "builtin:ur5", "--suite", "sns"], "no MODEL"),
        (vec!["bench", "builtin:ur5", "--suite", "ik"], "--frame"),
        (vec!["bench"], "MODEL"),
        (
            vec!["bench", "--suite", "ik", "--restarts", "100000"],
            "restarts",
        ),
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}
