//! Issue 13 §1 after the joint redesign: the translation joint (added as one file plus a
//! dispatch line) against Pinocchio's `JointModelTranslation`, locks on multi-DoF joints
//! against Pinocchio's `buildReducedModel` (`tests/data/joints/*_locked_*.json`, made by
//! `scripts/joints-oracle.py lock:…`), the refusals of bad locks, and the symbolic
//! derivation's refusal of multi-DoF joints.

use crate::common::{data_path, fixture};
use crate::joints::{check_sample, load};
use nullspace::model::JointModel;
use nullspace::model::description::{JointType, ModelDescription};
use nullspace::{Data, Model, io};

fn description(name: &str) -> ModelDescription {
    io::load_description(data_path(&format!("joints/{name}.toml")).to_str().unwrap())
        .unwrap()
        .description
}

fn check_fixture(model: &Model, name: &str) {
    let fx = fixture(&format!("joints/{name}.json"));
    let n = |k: &str| fx[k].as_u64().unwrap() as usize;
    assert_eq!((model.nq(), model.nv()), (n("nq"), n("nv")), "{name}");
    let joints = fx["joints"].as_array().unwrap();
    assert_eq!(model.joints().len(), joints.len(), "{name}");
    for (j, want) in model.joints().iter().zip(joints) {
        assert_eq!(j.name, want["name"].as_str().unwrap(), "{name}");
        let got = [j.idx_q, j.idx_v, j.model.nq(), j.model.nv()];
        let want: Vec<usize> = ["idx_q", "idx_v", "nq", "nv"]
            .iter()
            .map(|k| want[k].as_u64().unwrap() as usize)
            .collect();
        assert_eq!(got.as_slice(), want.as_slice(), "{name} joint {}", j.name);
    }
    let mut data = Data::new(model);
    for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
        check_sample(model, &mut data, s, &format!("{name} sample {k}"));
    }
}

#[test]
fn translation_joint_matches_pinocchio() {
    let model = load("translation_chain");
    let slider = &model.joints()[1];
    assert_eq!(slider.model, JointModel::Translation);
    assert_eq!(slider.kind, JointType::Translation);
    assert_eq!((slider.model.nq(), slider.model.nv()), (3, 3));
    assert!(!slider.model.is_euclidean() && !slider.model.is_rigid_motion());
    assert_eq!(
        model.coordinate_names()[1..4],
        ["slider.x", "slider.y", "slider.z"]
    );
    assert_eq!(
        model.velocity_names()[1..4],
        ["slider.vx", "slider.vy", "slider.vz"]
    );
    check_fixture(&model, "translation_chain");
}

#[test]
fn the_translation_joint_is_a_vector_space() {
    let t = JointModel::Translation;
    let mut q1 = [0.0; 3];
    t.integrate(&[0.1, 0.2, 0.3], &[1.0, -1.0, 0.5], &mut q1);
    assert_eq!(q1, [1.1, -0.8, 0.8]);
    let mut v = [0.0; 3];
    t.difference(&[0.1, 0.2, 0.3], &q1, &mut v);
    assert!((v[0] - 1.0).abs() < 1e-15 && (v[1] + 1.0).abs() < 1e-15);
    let m = t.placement(&[0.1, 0.2, 0.3]);
    assert_eq!(m.rotation, nalgebra::Matrix3::identity());
    assert_eq!(m.translation, nalgebra::Vector3::new(0.1, 0.2, 0.3));
    assert_eq!(t.motion_subspace(1), [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    assert!((0..3).all(|k| !t.column_is_rotational(k)));
    // a translation joint refuses the one-DoF fields, as a spherical joint does
    let mut d = description("translation_chain");
    d.joints[1].axis = Some([0.0, 0.0, 1.0].map(Into::into));
    let e = d.build().unwrap_err().to_string();
    assert!(
        e.contains("slider") && e.contains("translation") && e.contains("axis"),
        "{e}"
    );
}

/// Each multi-DoF kind locked at a configuration, against Pinocchio's `buildReducedModel`.
#[test]
fn multi_dof_locks_match_pinocchio_build_reduced_model() {
    let q = 0.888_819_441_731_558_8;
    let cases: [(&str, &str, Vec<f64>); 4] = [
        ("spherical_chain", "ball", vec![0.2, -0.4, 0.1, q]),
        (
            "free_flyer_tree",
            "root",
            vec![0.3, -0.2, 0.9, 0.1, 0.2, -0.3, 0.927_361_849_549_570_3],
        ),
        ("planar_tree", "base", vec![0.4, -0.3, 0.8, 0.6]),
        ("translation_chain", "slider", vec![0.1, 0.2, -0.3]),
    ];
    for (model, joint, values) in cases {
        let full = description(model).build().unwrap();
        let m = description(model)
            .lock_configuration(joint, values)
            .build()
            .unwrap();
        assert!(m.joints().iter().all(|j| j.name != joint));
        let jm = full
            .joints()
            .iter()
            .find(|j| j.name == joint)
            .unwrap()
            .model;
        assert_eq!(m.nq(), full.nq() - jm.nq(), "{model}");
        assert!(
            m.notes().iter().any(|n| n.contains("locked")),
            "{model}: {:?}",
            m.notes()
        );
        check_fixture(&m, &format!("{model}_locked_{joint}"));
    }
}

#[test]
fn a_lock_without_values_is_the_neutral_configuration() {
    for (model, joint) in [
        ("free_flyer_tree", "root"),
        ("spherical_chain", "ball"),
        ("planar_tree", "base"),
        ("translation_chain", "slider"),
    ] {
        let full = description(model).build().unwrap();
        let jm = full
            .joints()
            .iter()
            .find(|j| j.name == joint)
            .unwrap()
            .model;
        let mut neutral = vec![0.0; jm.nq()];
        jm.neutral(&mut neutral);
        let a = description(model)
            .lock_configuration(joint, vec![])
            .build()
            .unwrap();
        let b = description(model)
            .lock_configuration(joint, neutral)
            .build()
            .unwrap();
        assert_eq!(a.joints(), b.joints(), "{model}");
        assert_eq!(a.nq(), full.nq() - jm.nq());
    }
    // a quaternion given within 1e-6 of unit norm is normalised
    let d = description("spherical_chain");
    let a = d
        .clone()
        .lock_configuration("ball", vec![0.0, 0.0, 0.0, 1.0 + 5e-7]);
    let b = d.lock_configuration("ball", vec![0.0, 0.0, 0.0, 1.0]);
    assert_eq!(a.build().unwrap().joints(), b.build().unwrap().joints());
}

#[test]
fn bad_multi_dof_locks_are_clear_errors() {
    let err = |d: ModelDescription| d.build().unwrap_err().to_string();
    let ff = || description("free_flyer_tree");
    // wrong count: names the joint, its kind, nq and the layout
    let e = err(ff().lock_configuration("root", vec![0.0, 0.0, 1.0]));
    for want in [
        "joint 'root'",
        "floating",
        "nq 7",
        "x, y, z, qx, qy, qz, qw",
        "not 3",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
    // a scalar lock on a multi-DoF joint says how to lock it
    let e = err(ff().lock("root", 0.5));
    assert!(
        e.contains("joint 'root'") && e.contains("7 values") && e.contains("not 1"),
        "{e}"
    );
    // the quaternion's norm
    let e = err(ff().lock_configuration("root", vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0]));
    assert!(
        e.contains("joint 'root'")
            && e.contains("quaternion (qx, qy, qz, qw)")
            && e.contains("norm 2"),
        "{e}"
    );
    let e = err(description("planar_tree").lock_configuration("base", vec![0.0, 0.0, 0.5, 0.5]));
    assert!(
        e.contains("joint 'base'") && e.contains("(cos θ, sin θ)"),
        "{e}"
    );
    // non-finite values, unknown joints, several values for a one-DoF joint
    let e = err(ff().lock_configuration("root", vec![f64::NAN, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]));
    assert!(
        e.contains("joint 'root'") && e.contains("not finite"),
        "{e}"
    );
    let e = err(ff().lock_configuration("nope", vec![]));
    assert!(e.contains("nope"), "{e}");
    let e = err(description("spherical_chain").lock_configuration("j1", vec![0.1, 0.2]));
    assert!(
        e.contains("joint 'j1'") && e.contains("one value, not 2"),
        "{e}"
    );
    // a one-DoF joint locked through lock_configuration is an ordinary lock
    let a = description("spherical_chain").lock_configuration("j1", vec![0.3]);
    assert_eq!(a.locked.get("j1"), Some(&0.3));
}

#[test]
fn the_symbolic_derivation_refuses_multi_dof_joints_and_takes_them_locked() {
    use nullspace::symbolic::chain::Chain;
    use nullspace::symbolic::poly::Symbols;
    let model = load("spherical_chain");
    let mut symbols = Symbols::new(model.nq(), &[]);
    let e = Chain::new(&model, &mut symbols).err().unwrap().to_string();
    assert!(
        e.contains("joint 'ball'")
            && e.contains("spherical")
            && e.contains("supports revolute and prismatic joints only"),
        "{e}"
    );
    let locked = description("spherical_chain")
        .lock_configuration("ball", vec![0.2, -0.4, 0.1, 0.888_819_441_731_558_8])
        .build()
        .unwrap();
    let mut symbols = Symbols::new(locked.nq(), &[]);
    let chain = Chain::new(&locked, &mut symbols).unwrap();
    // the tip's position at q = 0 is the numeric FK's
    use nullspace::symbolic::poly::{Point, Poly};
    let p = chain
        .point("tip", &[Poly::zero(), Poly::zero(), Poly::zero()])
        .unwrap();
    let at = Point {
        q: vec![0.0; 3],
        v: vec![0.0; 3],
        parameters: vec![],
    };
    let mut data = Data::new(&locked);
    nullspace::kinematics::forward_kinematics(&locked, &mut data, &vec![0.0; locked.nq()]).unwrap();
    let want =
        nullspace::kinematics::frame_placement(&locked, &data, locked.frame_id("tip").unwrap())
            .unwrap()
            .translation;
    for k in 0..3 {
        let got = symbols.eval(&p[k], &at);
        assert!(
            (got - want[k]).abs() < 1e-12,
            "tip[{k}] {got} vs {}",
            want[k]
        );
    }
}

/// A scenario's `model_options.root` on a model that cannot take a root joint is refused,
/// naming the option and the reason, instead of leaving the base fixed.
#[test]
fn a_scenario_root_on_a_planar_shorthand_model_is_refused() {
    let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"rp\"\nmodel = \"builtin:rp-line\"\n\n[model_options]\nroot = \"free-flyer\"\n\n[input]\ntype = \"constant\"\nu = [0, 0]\n";
    let e = io::scenario::parse(text, "rp.toml")
        .and_then(|f| io::scenario::build(f, "rp.toml", None, &[]))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("model_options.root") && e.contains("planar-chain shorthand"),
        "{e}"
    );
}
