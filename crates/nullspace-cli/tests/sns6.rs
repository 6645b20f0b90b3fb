//! Session 6 (issue 12): `nullspace solve` prints a saturated joint exactly at its bound.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::run_stdin;
use serde_json::Value;

#[test]
fn solve_prints_a_saturated_joint_exactly_at_its_bound() {
    for solver in ["sns", "osns"] {
        let line = r#"{"tasks":[{"J":[[1,2]],"dx":[9]}],"qdot_max":[1,1]}"#;
        let o = run_stdin(&["solve", "--problems", "-", "--solver", solver], line);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = String::from_utf8(o.stdout).unwrap();
        let v: Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v["dq"], serde_json::json!([1.0, 1.0]), "{solver}: {out}");
        assert_eq!(
            v["saturated"],
            serde_json::json!([[0, 1]]),
            "{solver}: {out}"
        );
    }
}
