//! The typed scenario schema (issue 13 §2): `model_options.lock` with multi-DoF values, one
//! struct per task, constraint and inequality kind with unknown and misplaced keys refused by
//! name.

use crate::common::data_path;
use nullspace::Data;
use nullspace::io::scenario;
use nullspace::kinematics::{forward_kinematics, frame_placement};

/// A Solo12 scenario (free-flyer root) with `lock` as written and one posture task.
fn solo12(lock: &str) -> String {
    format!(
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"solo12-lock\"\nmodel = {:?}\n\
         model_options = {{ root = \"free-flyer\", lock = {lock} }}\n\
         [[tasks]]\nname = \"posture\"\ntype = \"joint\"\n",
        data_path("joints/solo12.urdf").to_str().unwrap()
    )
}

fn build(text: &str) -> nullspace::Result<scenario::Scenario> {
    scenario::build(
        scenario::parse(text, "solo12.toml")?,
        "solo12.toml",
        None,
        &[],
    )
}

/// The root of a free-flyer Solo12 locked in the scenario at a whole configuration leaves
/// the twelve leg joints, and the feet are where the full model puts them with the base at
/// that configuration (before, `lock` held one number per joint and refused the list).
#[test]
fn a_scenario_locks_a_free_flyer_root_at_a_whole_configuration() {
    let (s, c) = (0.3826834323650898_f64, 0.9238795325112867_f64); // 45° about z
    let root = [0.1, -0.2, 0.3, 0.0, 0.0, s, c];
    let lock = format!("{{ root_joint = {root:?} }}");
    let sc = build(&solo12(&lock)).unwrap();
    assert_eq!((sc.model.nq(), sc.model.nv()), (12, 12));
    let legs: Vec<f64> = (0..12).map(|i| 0.1 * i as f64 - 0.5).collect();

    let full = nullspace::io::load_description(data_path("joints/solo12.urdf").to_str().unwrap())
        .unwrap()
        .description
        .floating_root()
        .build()
        .unwrap();
    let q_full: Vec<f64> = root.iter().chain(&legs).copied().collect();
    let (mut d_red, mut d_full) = (Data::new(&sc.model), Data::new(&full));
    forward_kinematics(&sc.model, &mut d_red, &legs).unwrap();
    forward_kinematics(&full, &mut d_full, &q_full).unwrap();
    for foot in ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"] {
        let a = frame_placement(&sc.model, &d_red, sc.model.frame_id(foot).unwrap()).unwrap();
        let b = frame_placement(&full, &d_full, full.frame_id(foot).unwrap()).unwrap();
        assert!(
            (a.translation - b.translation).norm() < 1e-12,
            "{foot}: {:?} vs {:?}",
            a.translation,
            b.translation
        );
    }
    // the lock's values reach the model: at the neutral base the feet are elsewhere
    for lock in [
        "{ root_joint = \"neutral\" }",
        "[\"root_joint\"]",
        "{ root_joint = [] }",
    ] {
        let neutral = build(&solo12(lock)).unwrap();
        assert_eq!(neutral.model.nq(), 12, "{lock}");
        let mut d = Data::new(&neutral.model);
        forward_kinematics(&neutral.model, &mut d, &legs).unwrap();
        let id = neutral.model.frame_id("FL_FOOT").unwrap();
        let moved = frame_placement(&sc.model, &d_red, id).unwrap().translation
            - frame_placement(&neutral.model, &d, id).unwrap().translation;
        assert!(moved.norm() > 0.1, "{lock}: {moved:?}");
    }
}

/// A multi-DoF lock in a scenario gets the checks of `--lock NAME=…`: the count, finite
/// values and a unit quaternion, each naming the joint.
#[test]
fn a_scenario_lock_of_a_multi_dof_joint_is_checked_naming_the_joint() {
    let cases = [
        ("{ root_joint = [0, 0, 1] }", "nq 7"),
        ("{ root_joint = 0.5 }", "nq 7"),
        ("{ root_joint = [0, 0, 1, 0, 0, 0, 2] }", "norm 2"),
        ("{ root_joint = [0, 0, nan, 0, 0, 0, 1] }", "not finite"),
        ("{ root_joint = \"upright\" }", "\"upright\""),
        ("{ nope = \"neutral\" }", "nope"),
    ];
    for (lock, want) in cases {
        let err = build(&solo12(lock)).unwrap_err().to_string();
        assert!(err.contains(want), "{lock}: {err}");
        if !lock.contains("nope") && !lock.contains("upright") {
            assert!(err.contains("root_joint"), "{lock}: {err}");
        }
    }
}
