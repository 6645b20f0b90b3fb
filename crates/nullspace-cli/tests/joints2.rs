//! Issue 13 §1 after the joint redesign: `--lock` on multi-DoF joints (a whole configuration,
//! or the neutral one), the translation joint through `info`, `eval`, `dynamics` and `bench`,
//! `--root` on `info`, `eval`, `dynamics` and `bench`, and `derive`'s refusal of multi-DoF
//! joints.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{f64s, json_lines, run, run_stdin, stderr, stdout, test_data};

fn info(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["info"];
    all.extend_from_slice(args);
    all.push("--json");
    let o = run(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn tool0(args: &[&str], q: &str) -> Vec<f64> {
    let mut all = vec!["eval", "builtin:ur5"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--states", "-"]);
    let o = run_stdin(&all, &format!(r#"{{"q":{q},"frames":["tool0"]}}"#));
    assert!(o.status.success(), "{}", stderr(&o));
    f64s(&json_lines(&o)[0]["frames"]["tool0"]["translation"])
}

#[test]
fn info_lists_the_root_joint_first_with_nq_and_nv() {
    let j = info(&["builtin:ur5", "--root", "free-flyer"]);
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(13), Some(12)));
    let root = &j["joints"][0];
    assert_eq!(root["name"], "root_joint");
    assert_eq!(
        (root["nq"].as_u64(), root["nv"].as_u64()),
        (Some(7), Some(6))
    );
    assert_eq!(j["coordinate_names"][0], "root_joint.x");
    assert_eq!(j["coordinate_names"][6], "root_joint.qw");
}

#[test]
fn lock_a_free_flyer_root_at_a_pose_or_at_neutral() {
    let q = "[0.3,-0.5,0.8,0,0.2,0]";
    let fixed = tool0(&[], q);
    // at neutral (no values): the fixed-base arm, exactly
    let neutral = tool0(&["--root", "free-flyer", "--lock", "root_joint"], q);
    assert_eq!(neutral, fixed);
    let j = info(&[
        "builtin:ur5",
        "--root",
        "free-flyer",
        "--lock",
        "root_joint",
    ]);
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(6), Some(6)));
    // at a pose: lifted by 1 m and turned by π/2 about z, with another lock after it
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let lock = format!("root_joint=0.1,0.2,1,0,0,{s},{s},wrist_3_joint=0");
    let moved = tool0(
        &["--root", "free-flyer", "--lock", &lock],
        "[0.3,-0.5,0.8,0,0.2]",
    );
    let want = [0.1 - fixed[1], 0.2 + fixed[0], 1.0 + fixed[2]];
    for (a, b) in moved.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{moved:?} vs {want:?}");
    }
    // dynamics and bench take the same options
    let d = run(&[
        "dynamics",
        "builtin:ur5",
        "--root",
        "free-flyer",
        "--lock",
        &lock,
        "--q",
        "0.3,-0.5,0.8,0,0.2",
        "--json",
    ]);
    assert!(d.status.success(), "{}", stderr(&d));
    let b = run(&[
        "bench",
        "builtin:ur5",
        "--root",
        "planar",
        "--lock",
        "root_joint=1,2,0,1",
        "--samples",
        "4",
        "--batches",
        "1",
        "--batch-ms",
        "1",
        "--only",
        "fk,crba",
    ]);
    assert!(b.status.success(), "{}", stderr(&b));
    assert!(stdout(&b).contains(" 6 crba "), "{}", stdout(&b));
}

#[test]
fn bad_multi_dof_locks_name_the_joint_and_exit_2() {
    for (root, lock, want) in [
        (
            "free-flyer",
            "root_joint=0,0,1",
            "7 values (x, y, z, qx, qy, qz, qw)",
        ),
        (
            "free-flyer",
            "root_joint=0,0,1,0,0,0,2",
            "norm 2 instead of 1",
        ),
        ("planar", "root_joint=0,0,0.5,0.5", "(cos θ, sin θ)"),
        ("planar", "root_joint=0.5", "4 values (x, y, cos, sin)"),
    ] {
        let o = run(&["info", "builtin:ur5", "--root", root, "--lock", lock]);
        assert_eq!(o.status.code(), Some(2), "{lock}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("root_joint") && e.contains(want), "{lock}: {e}");
    }
}

#[test]
fn the_translation_joint_through_info_eval_and_bench() {
    let model = test_data("joints/translation_chain.toml");
    let model = model.to_str().unwrap();
    let j = info(&[model]);
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(9), Some(8)));
    let slider = &j["joints"][1];
    assert_eq!(slider["type"], "translation");
    assert_eq!(
        (slider["nq"].as_u64(), slider["nv"].as_u64()),
        (Some(3), Some(3))
    );
    let text = run(&["info", model]);
    assert!(
        stdout(&text).contains("slider  translation -"),
        "{}",
        stdout(&text)
    );
    // moving the slider by (dx, 0, 0) in its frame moves the tip by dx along that frame's x
    let at = |x: f64| {
        let o = run_stdin(
            &["eval", model, "--states", "-"],
            &format!(r#"{{"q":[0.2,{x},0,0,0,0,0,1,0.4],"frames":["tip"]}}"#),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        f64s(&json_lines(&o)[0]["frames"]["tip"]["translation"])
    };
    let (p0, p1) = (at(0.0), at(0.5));
    let d: f64 = p0
        .iter()
        .zip(&p1)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((d - 0.5).abs() < 1e-12, "{d}");
    let b = run(&[
        "bench",
        model,
        "--samples",
        "4",
        "--batches",
        "1",
        "--batch-ms",
        "1",
        "--only",
        "fk,rnea,aba",
    ]);
    assert!(b.status.success(), "{}", stderr(&b));
    // locked at a position, the slider leaves q
    let j = info(&[model, "--lock", "slider=0.1,0.2,-0.3"]);
    assert_eq!((j["nq"].as_u64(), j["nv"].as_u64()), (Some(6), Some(5)));
}

#[test]
fn derive_refuses_a_multi_dof_joint_by_name() {
    let model = test_data("joints/spherical_chain.toml");
    let model = model.to_str().unwrap();
    let o = run(&["derive", model]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("joint 'ball'")
            && e.contains("spherical")
            && e.contains("supports revolute and prismatic joints only"),
        "{e}"
    );
    let o = run(&[
        "derive",
        model,
        "--lock",
        "ball=0.2,-0.4,0.1,0.8888194417315588",
        "--format",
        "json",
    ]);
    // derive reads a scenario, whose model_options.lock takes a whole configuration: the
    // locked ball leaves q and the chain is derived
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["coordinates"], serde_json::json!(["j1", "slide", "j4"]));
    // with the checks of a model command's --lock, naming the joint
    let bad = run(&[
        "derive",
        model,
        "--lock",
        "ball=0.2,-0.4,0.1,0.5",
        "--format",
        "json",
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(
        stderr(&bad).contains("joint 'ball'") && stderr(&bad).contains("norm"),
        "{}",
        stderr(&bad)
    );
}

/// `--root` on a model that cannot take a root joint (the planar-chain shorthand of the
/// exam's robots) used to leave the base fixed without a word; it is refused, saying why.
#[test]
fn a_root_joint_that_cannot_be_added_is_refused_saying_why() {
    for root in ["free-flyer", "planar"] {
        let o = run(&["info", "builtin:rp-line", "--root", root]);
        assert_eq!(o.status.code(), Some(2), "{root}: {}", stdout(&o));
        let e = stderr(&o);
        assert!(
            e.contains(&format!("--root {root}")) && e.contains("planar-chain shorthand"),
            "{e}"
        );
    }
    let o = run(&["info", "builtin:ur5", "--root", "free-flyer"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
