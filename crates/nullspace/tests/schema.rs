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

/// A scenario on the panda with one `[[tasks]]` or `[[constraints]]` table (`body`, whose
/// first line is line 6 of the text).
fn panda_with(section: &str, body: &str) -> String {
    format!(
        "format = \"nullspace-scenario\"\nversion = 1\nname = \"s\"\nmodel = \"builtin:panda\"\n[[{section}]]\n{body}\n"
    )
}

/// The 1-based line of `text` that starts with `key`.
fn line(text: &str, key: &str) -> usize {
    1 + text.lines().position(|l| l.starts_with(key)).unwrap()
}

/// The line of an error.
fn line_of(e: &nullspace::Error) -> Option<usize> {
    match e {
        nullspace::Error::Parse { location, .. } => location.line,
        _ => None,
    }
}

/// Every task type refuses a key of another type at its line, naming the table, the task
/// and the key, saying "does not apply to type = …" and listing this type's keys only
/// (before, the message listed every field of every kind, and the check came at build time
/// without a line).
#[test]
fn every_task_type_refuses_a_key_of_another_type_at_its_line() {
    let types = [
        (
            "position",
            "frame = \"panda_hand\"",
            &["frame", "point", "components", "bounds"][..],
        ),
        ("orientation", "frame = \"panda_hand\"", &["frame"]),
        ("pose", "frame = \"panda_hand\"", &["frame"]),
        ("joint", "coordinates = [\"q1\"]", &["coordinates"]),
        ("com", "components = \"xy\"", &["components"]),
        (
            "linear",
            "matrix = [[1, 0, 0, 0, 0, 0, 0, 0, 0]]",
            &["matrix"],
        ),
        (
            "plane",
            "frame = \"panda_hand\"",
            &["frame", "point", "normal", "offset"],
        ),
        (
            "distance",
            "frame = \"panda_hand\"",
            &["frame", "point", "center", "min", "max"],
        ),
        ("joint_limits", "margin = 0.1", &["margin"]),
        (
            "com_polygon",
            "vertices = [[0, 0], [1, 0], [0, 1]]",
            &["vertices"],
        ),
        (
            "relative_position",
            "frame = \"panda_hand\"\nrelative_to = \"panda_link0\"",
            &["frame", "relative_to"],
        ),
    ];
    for (kind, fields, keys) in types {
        // a key of another type
        let other = if kind == "joint_limits" {
            "vertices = [[0, 0]]"
        } else {
            "margin = 0.1"
        };
        let text = panda_with(
            "tasks",
            &format!("name = \"t\"\ntype = \"{kind}\"\n{fields}\n{other}"),
        );
        let e = scenario::parse(&text, "s.toml").unwrap_err();
        let msg = e.to_string();
        let key = other.split(' ').next().unwrap();
        assert!(
            msg.contains(&format!(
                "in [[tasks]]: task 't' {key}: does not apply to type = \"{kind}\""
            )),
            "{kind}: {msg}"
        );
        assert_eq!(line_of(&e), Some(line(&text, key)), "{kind}: {msg}");
        let takes = msg
            .split("takes ")
            .nth(1)
            .unwrap_or_else(|| panic!("{kind}: {msg}"));
        for k in keys {
            assert!(takes.contains(&format!("`{k}`")), "{kind} takes {k}: {msg}");
        }
        for foreign in ["vertices", "matrix", "center", "relative_to"] {
            if !keys.contains(&foreign) {
                assert!(
                    !takes.contains(&format!("`{foreign}`")),
                    "{kind} lists {foreign}: {msg}"
                );
            }
        }
        // a key of no type: unknown, with this type's keys
        let typo = panda_with(
            "tasks",
            &format!("name = \"t\"\ntype = \"{kind}\"\n{fields}\nwieght = 1"),
        );
        let e = scenario::parse(&typo, "s.toml").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("task 't': unknown field `wieght`; type = ")
                && line_of(&e) == Some(line(&typo, "wieght")),
            "{kind}: {msg}"
        );
        // and the kind's own keys are read
        let fine = panda_with(
            "tasks",
            &format!("name = \"t\"\ntype = \"{kind}\"\n{fields}"),
        );
        let file = scenario::parse(&fine, "s.toml").unwrap();
        assert_eq!(file.tasks[0].kind.type_name(), kind);
    }
}

/// The same for every constraint type.
#[test]
fn every_constraint_type_refuses_a_key_of_another_type_at_its_line() {
    let types = [
        (
            "point_coordinate",
            "frame = \"panda_hand\"",
            &["frame", "point", "component", "value"][..],
        ),
        (
            "point_on_line",
            "frame = \"panda_hand\"",
            &["frame", "point", "through", "direction"],
        ),
        (
            "point_on_plane",
            "frame = \"panda_hand\"",
            &["frame", "point", "through", "normal"],
        ),
        (
            "point_at",
            "frame = \"panda_hand\"",
            &["frame", "point", "position"],
        ),
        (
            "point_to_point",
            "frame_a = \"panda_hand\"",
            &["frame_a", "point_a", "frame_b", "point_b", "components"],
        ),
        (
            "weld",
            "frame_a = \"panda_hand\"",
            &["frame_a", "frame_b", "xyz", "rpy"],
        ),
        (
            "joint_value",
            "coordinate = \"q1\"",
            &["coordinate", "value"],
        ),
        ("linear", "value = 0", &["coefficients", "value"]),
        ("formula", "expression = \"q1\"", &["expression"]),
        (
            "relative_position",
            "frame = \"panda_hand\"\nrelative_to = \"panda_link0\"",
            &["frame", "relative_to", "reference"],
        ),
    ];
    for (kind, fields, keys) in types {
        let other = if kind == "formula" {
            "coefficients = [1]"
        } else {
            "expression = \"q1\""
        };
        let text = panda_with(
            "constraints",
            &format!("name = \"c\"\ntype = \"{kind}\"\n{fields}\n{other}"),
        );
        let e = scenario::parse(&text, "s.toml").unwrap_err();
        let msg = e.to_string();
        let key = other.split(' ').next().unwrap();
        assert!(
            msg.contains(&format!(
                "in [[constraints]]: constraint 'c' {key}: does not apply to type = \"{kind}\""
            )),
            "{kind}: {msg}"
        );
        assert_eq!(line_of(&e), Some(line(&text, key)), "{kind}: {msg}");
        let takes = msg.split("takes ").nth(1).unwrap();
        for k in keys {
            assert!(takes.contains(&format!("`{k}`")), "{kind} takes {k}: {msg}");
        }
        let fine = panda_with(
            "constraints",
            &format!("name = \"c\"\ntype = \"{kind}\"\n{fields}"),
        );
        assert_eq!(
            scenario::parse(&fine, "s.toml").unwrap().constraints[0]
                .kind
                .type_name(),
            kind
        );
    }
    // an unknown type lists the types
    let e = scenario::parse(
        &panda_with("constraints", "name = \"c\"\ntype = \"point_on_sphere\""),
        "s.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("constraint 'c' type: \"point_on_sphere\": expected one of point_coordinate"),
        "{e}"
    );
}

/// A scenario written back as TOML reads as the same file: every kind's struct serializes
/// its own keys (the CLI's `scenario --print` and the report's embedded scenario).
#[test]
fn every_task_and_constraint_kind_round_trips_through_toml() {
    let tasks = [
        "name = \"a\"\ntype = \"position\"\nframe = \"panda_hand\"\npoint = [0, 0, \"d\"]\ncomponents = \"xz\"\ntarget = [0.1, \"0.2 + t\"]\ngain = 2.0",
        "name = \"b\"\ntype = \"pose\"\nframe = \"panda_hand\"\nvelocity = [0, 0, 0, 0, 0, 1]",
        "name = \"c\"\ntype = \"joint\"\ncoordinates = [\"q1\", \"panda_joint2\"]",
        "name = \"d\"\ntype = \"plane\"\nframe = \"panda_link4\"\nnormal = [0, 0, 1]\noffset = 0.3\ngain = 10.0",
        "name = \"e\"\ntype = \"position\"\nframe = \"panda_hand\"\nbounds = { lower = [0, 0, 0.1] }\ngain = 5.0",
        "name = \"f\"\ntype = \"relative_position\"\nframe = \"panda_hand\"\nrelative_to = \"panda_link0\"\nbounds = { upper = [1, 1, 1] }\ngain = 1.0",
        "name = \"g\"\ntype = \"joint_limits\"\nmargin = 0.05\ngain = 10.0",
    ];
    let constraints = [
        "name = \"h\"\ntype = \"point_on_line\"\nframe = \"panda_hand\"\nthrough = [0, 0, 0.5]\ndirection = [1, 0, 0]",
        "name = \"i\"\ntype = \"weld\"\nframe_a = \"panda_link0\"\nframe_b = \"panda_hand\"\nrpy = [0, 0, \"pi/2\"]",
        "name = \"j\"\ntype = \"linear\"\ncoefficients = [1, -1, 0, 0, 0, 0, 0, 0, 0]\nvalue = 0",
        "name = \"k\"\ntype = \"relative_position\"\nframe = \"panda_hand\"\nrelative_to = \"panda_link0\"\nreference = [0, 0, 1]",
    ];
    let mut text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"s\"\nmodel = \"builtin:panda\"\n[parameters]\nd = 0.1\n".to_string();
    for t in tasks {
        text.push_str(&format!("[[tasks]]\n{t}\n"));
    }
    for c in constraints {
        text.push_str(&format!("[[constraints]]\n{c}\n"));
    }
    let file = scenario::parse(&text, "s.toml").unwrap();
    assert_eq!((file.tasks.len(), file.constraints.len()), (7, 4));
    let written = toml::to_string(&file).unwrap();
    let back = scenario::parse(&written, "back.toml").unwrap();
    assert_eq!(back, file, "{written}");
    let inequalities: Vec<bool> = file.tasks.iter().map(|t| t.kind.is_inequality()).collect();
    assert_eq!(inequalities, [false, false, false, true, true, true, true]);
}

/// A target on a task with bounds is refused when the file is read, naming the task.
#[test]
fn a_task_with_bounds_refuses_a_target_when_read() {
    let text = panda_with(
        "tasks",
        "name = \"box\"\ntype = \"position\"\nframe = \"panda_hand\"\nbounds = { lower = [0, 0, 0.1] }\ntarget = [0, 0, 0]\ngain = 1.0",
    );
    let e = scenario::parse(&text, "s.toml").unwrap_err().to_string();
    assert!(
        e.contains("task 'box' target: does not apply to a task with bounds"),
        "{e}"
    );
}
