//! Issue 16 §2–3: `eval` and `singularities` on the batch paths (output byte-identical to the
//! one-by-one code, on any thread count) and `bench --suite control` (tiny sizes; no time is
//! asserted).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{bin, run, scratch_dir, stderr, stdout, test_data};

use serde_json::Value;

/// `nullspace ARGS` with `RAYON_NUM_THREADS` set.
fn run_threads(args: &[&str], threads: &str) -> std::process::Output {
    bin()
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap()
}

#[test]
fn eval_on_the_batch_path_gives_the_bytes_of_the_one_by_one_code_on_any_thread_count() {
    // 300 ur5 lines: every field, selections, blank and bad lines (fixture README: step6/)
    let input = test_data("step6/eval_ur5_input.jsonl");
    let expected = std::fs::read_to_string(test_data("step6/eval_ur5_expected.jsonl")).unwrap();
    for threads in ["1", "2", "3"] {
        let o = run_threads(
            &["eval", "builtin:ur5", "--states", input.to_str().unwrap()],
            threads,
        );
        // the fixture has bad lines: exit 2, every line answered
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stdout(&o) == expected, "{threads} threads: output differs");
    }
}

#[test]
fn eval_keeps_the_order_across_blocks_and_names_the_line_of_an_error() {
    // more lines than a block (4096), with a bad one late in the second block
    let mut text = String::new();
    for i in 0..5000 {
        if i == 4500 {
            text += "{\"q\": [1]}\n";
        } else {
            let x = i as f64 * 1e-3;
            text +=
                &format!("{{\"q\":[{x},0,0],\"frames\":[\"ee\"],\"fields\":[\"translation\"]}}\n");
        }
    }
    let dir = scratch_dir("step6-eval");
    let path = dir.join("states.jsonl");
    std::fs::write(&path, &text).unwrap();
    let o = run_threads(
        &[
            "eval",
            "builtin:planar3r-absolute",
            "--states",
            path.to_str().unwrap(),
        ],
        "2",
    );
    assert_eq!(o.status.code(), Some(2));
    let lines: Vec<Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 5000);
    for (i, l) in lines.iter().enumerate() {
        if i == 4500 {
            let e = l["error"].as_str().unwrap();
            assert!(e.starts_with("line 4501: "), "{e}");
            continue;
        }
        // x of the tip of the 3R arm in absolute angles: cos q1 + 2
        let x = l["frames"]["ee"]["translation"][0].as_f64().unwrap();
        let q1 = i as f64 * 1e-3;
        assert!((x - (q1.cos() + 2.0)).abs() < 1e-12, "line {i}");
    }
}

#[test]
fn singularities_on_the_batch_path_writes_the_files_of_the_one_by_one_code() {
    let csv =
        std::fs::read_to_string(test_data("step6/singularities_ex1_q2q3_grid25.csv")).unwrap();
    let svg =
        std::fs::read_to_string(test_data("step6/singularities_ex1_q2q3_grid25.svg")).unwrap();
    for threads in ["1", "2"] {
        let dir = scratch_dir("step6-sing");
        let o = run_threads(
            &[
                "singularities",
                "builtin:ex1",
                "--sweep",
                "q2,q3",
                "--fix",
                "q1=0.3",
                "--grid",
                "25",
                "--out",
                dir.to_str().unwrap(),
            ],
            threads,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let got_csv = std::fs::read_to_string(dir.join("singularities.csv")).unwrap();
        let got_svg = std::fs::read_to_string(dir.join("singularities.svg")).unwrap();
        assert!(got_csv == csv, "{threads} threads: the CSV differs");
        assert!(got_svg == svg, "{threads} threads: the SVG differs");
    }
}

#[test]
fn the_control_suite_times_the_step_and_its_parts() {
    let tiny = ["--batches", "1", "--batch-ms", "0.5", "--samples", "4"];
    let mut args = vec!["bench", "--suite", "control", "--json"];
    args.extend(tiny);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let names: Vec<&str> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["algorithm"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "control_step",
            "control_fk",
            "control_tasks",
            "control_solve",
            "control_rnea"
        ]
    );
    for r in v["results"].as_array().unwrap() {
        assert!(r["median_ns"].as_f64().unwrap() > 0.0);
    }
    let mut args = vec!["bench", "--suite", "control"];
    args.extend(tiny);
    let text = stdout(&run(&args));
    assert!(text.contains("panda_arm7 7 control_step "), "{text}");
    assert!(text.contains("# breakdown of control_step"), "{text}");
    // a MODEL is refused: the suite runs its own panda
    let o = run(&["bench", "builtin:ur5", "--suite", "control"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("takes no MODEL"), "{}", stderr(&o));
}
