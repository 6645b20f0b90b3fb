//! Issue 16 §1: `nullspace bench --calls N`, the fixed-count mode that callgrind counts
//! instructions on (scripts/callgrind-compare.sh), on the same models `bench` times
//! (locked joints, a free-flyer root, a chosen frame). No time is asserted.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, stderr, stdout};

#[test]
fn calls_makes_the_calls_and_times_nothing() {
    let o = run(&[
        "bench",
        "builtin:ur5",
        "--only",
        "rnea,aba",
        "--calls",
        "3",
        "--samples",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    // one comment, no "<model> <dof> <kernel> <ns>" line
    assert_eq!(out.lines().count(), 1, "{out}");
    assert_eq!(out.trim_end(), "# --calls 3: 3 calls of each of rnea, aba");
}

#[test]
fn calls_takes_the_model_options_of_the_timed_mode() {
    // a free-flyer root and a frame: the same model `bench` would time
    let o = run(&[
        "bench",
        "builtin:panda",
        "--root",
        "free-flyer",
        "--only",
        "frame_jacobian",
        "--calls",
        "2",
        "--samples",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("2 calls of each of frame_jacobian"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn zero_calls_is_refused_with_exit_2() {
    let o = run(&["bench", "builtin:ur5", "--only", "rnea", "--calls", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--calls"), "{}", stderr(&o));
}
