//! Issue 13 §1–2 from the command line: `info --json` lists the joints (root first) with
//! their nq, nv and index ranges; scenario locks of multi-DoF joints; the typed scenario
//! schema's messages for unknown and misplaced keys.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::{run, scratch_dir, stderr, test_data};

fn info(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["info"];
    all.extend_from_slice(args);
    all.push("--json");
    let o = run(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `"joints"` lists the joints, the free-flyer root first with nq 7, nv 6 and its ranges in
/// q and v; every joint's ranges tile q and v in order; the q entries' names are under
/// `"coordinate_names"` (before, `"joints"` held those names and the joints were under
/// `"joint_details"`).
#[test]
fn info_json_lists_the_joints_root_first_with_their_q_and_v_ranges() {
    let solo = test_data("joints/solo12.urdf");
    let j = info(&[solo.to_str().unwrap(), "--root", "free-flyer"]);
    let joints = j["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 13);
    let root = &joints[0];
    assert_eq!(
        (root["name"].as_str(), root["type"].as_str()),
        (Some("root_joint"), Some("floating"))
    );
    assert_eq!(
        (root["nq"].as_u64(), root["nv"].as_u64()),
        (Some(7), Some(6))
    );
    assert_eq!(
        (root["q"].clone(), root["v"].clone()),
        (serde_json::json!([0, 7]), serde_json::json!([0, 6]))
    );
    // a free-flyer has no axis; a revolute joint has its own
    assert!(root["axis"].is_null(), "{root}");
    assert_eq!(joints[1]["axis"], serde_json::json!([1.0, 0.0, 0.0]));
    let (mut q, mut v) = (0, 0);
    for joint in joints {
        let range = |k: &str| (joint[k][0].as_u64().unwrap(), joint[k][1].as_u64().unwrap());
        assert_eq!(
            range("q"),
            (q, q + joint["nq"].as_u64().unwrap()),
            "{joint}"
        );
        assert_eq!(
            range("v"),
            (v, v + joint["nv"].as_u64().unwrap()),
            "{joint}"
        );
        (q, v) = (range("q").1, range("v").1);
    }
    assert_eq!(
        (q, v),
        (j["nq"].as_u64().unwrap(), j["nv"].as_u64().unwrap())
    );
    let names = j["coordinate_names"].as_array().unwrap();
    assert_eq!(names.len() as u64, q);
    assert_eq!(
        (names[0].as_str(), names[6].as_str()),
        (Some("root_joint.x"), Some("root_joint.qw"))
    );
    assert_eq!(names[7], joints[1]["name"]);
}

/// A scenario's `model_options.lock` takes a free-flyer's whole configuration: `analyze`
/// runs on the twelve leg joints; a lock of the wrong size is refused naming the joint,
/// exit 2.
#[test]
fn a_scenario_locks_a_free_flyer_root_from_its_file() {
    let dir = scratch_dir("schema-lock");
    let solo = test_data("joints/solo12.urdf");
    let text = |lock: &str| {
        format!(
            "format = \"nullspace-scenario\"\nversion = 1\nname = \"solo\"\nmodel = {:?}\n\
             model_options = {{ root = \"free-flyer\", lock = {{ root_joint = {lock} }} }}\n\
             [[tasks]]\nname = \"foot\"\ntype = \"position\"\nframe = \"FL_FOOT\"\n",
            solo.to_str().unwrap()
        )
    };
    let path = dir.join("solo.toml");
    std::fs::write(&path, text("[0, 0, 0.3, 0, 0, 0, 1]")).unwrap();
    let o = run(&["analyze", path.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let a: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(a["coordinates"].as_array().unwrap().len(), 12, "{a}");
    assert_eq!(a["coordinates"][0], "FL_HAA");
    std::fs::write(&path, text("[0, 0, 0.3]")).unwrap();
    let o = run(&["analyze", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("joint 'root_joint'") && stderr(&o).contains("7 values"),
        "{}",
        stderr(&o)
    );
}
