//! Issue 13 §1: the planar joint (x, y, θ; q = (x, y, cos θ, sin θ) as Pinocchio's
//! `JointModelPlanar`) against Pinocchio fixtures made by `scripts/joints-oracle.py`: a mobile
//! manipulator (the ur5 URDF of example-robot-data under a planar root) and a TOML tree with a
//! planar joint in a tilted plane; its configuration space SE(2); URDF `planar`; the refusals.
//! The random-tree identities of `tests/joints.rs` include planar joints.

use crate::common::{assert_close, data_path, fixture};
use crate::joints::{check_sample, load};
use nullspace::model::{JointKind, JointModel};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, io, kinematics};

fn ur5_planar() -> Model {
    let path = data_path("joints/ur5_robot.urdf");
    let loaded = io::load_description(path.to_str().unwrap()).unwrap();
    loaded.description.planar_root().build().unwrap()
}

fn check_fixture(model: &Model, name: &str) {
    let fx = fixture(&format!("joints/{name}.json"));
    assert_eq!(
        (model.nq(), model.nv()),
        (
            fx["nq"].as_u64().unwrap() as usize,
            fx["nv"].as_u64().unwrap() as usize
        )
    );
    for (j, want) in model.joints().iter().zip(fx["joints"].as_array().unwrap()) {
        assert_eq!(j.name, want["name"].as_str().unwrap());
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

/// ur5 on a planar base, against `buildModelFromUrdf(ur5_robot.urdf, JointModelPlanar())`:
/// placements, Jacobians, drift, RNEA, CRBA, ABA, B⁻¹, C, energies, COM, integrate, difference.
#[test]
fn mobile_manipulator_with_a_planar_root_matches_pinocchio() {
    let model = ur5_planar();
    assert_eq!((model.nq(), model.nv()), (10, 9));
    assert_eq!(model.joints()[0].model, JointModel::Planar);
    assert_eq!(model.joints()[0].kind, JointKind::Planar);
    assert_eq!(
        model.coordinate_names()[..4],
        [
            "root_joint.x",
            "root_joint.y",
            "root_joint.cos",
            "root_joint.sin"
        ]
    );
    assert_eq!(model.neutral()[..4], [0.0, 0.0, 1.0, 0.0]);
    check_fixture(&model, "ur5_robot_planar");
}

/// A planar joint mid-tree, in a tilted plane, with armature, under a revolute joint and over a
/// spherical one (TOML `type = "planar"`), against Pinocchio's `JointModelPlanar`.
#[test]
fn planar_joint_mid_tree_matches_pinocchio() {
    let model = load("planar_tree");
    assert_eq!(model.joints()[1].model, JointModel::Planar);
    check_fixture(&model, "planar_tree");
}

#[test]
fn planar_configuration_space_is_se2() {
    let p = JointModel::Planar;
    assert_eq!((p.nq(), p.nv()), (4, 3));
    let q0 = [0.5, -0.25, 0.0, 1.0]; // θ = π/2
    // a quarter turn while moving forward 1 m in the child frame: a half circle of radius 2/π
    let mut q1 = [0.0; 4];
    let t = std::f64::consts::FRAC_PI_2;
    p.integrate(&q0, &[1.0, 0.0, t], &mut q1);
    let r = 1.0 / t;
    // child x is world y at θ = π/2; the arc of angle π/2 turns left (to −x)
    assert_close("arc end", &q1, &[0.5 - r, -0.25 + r, -1.0, 0.0], 1e-14);
    let mut v = [0.0; 3];
    p.difference(&q0, &q1, &mut v);
    assert_close("log", &v, &[1.0, 0.0, t], 1e-14);
    // a pure translation is the same in the child frame, rotated into the world
    p.integrate(&q0, &[0.2, 0.1, 0.0], &mut q1);
    assert_close("translation", &q1, &[0.4, -0.05, 0.0, 1.0], 1e-15);
    // round trips, θ across ±π, and tiny angles (the series)
    let mut rng = SplitMix64::new(11);
    for _ in 0..200 {
        let mut q = [0.0; 4];
        p.random(&mut rng, -2.0, 2.0, &mut q);
        assert!((q[2].hypot(q[3]) - 1.0).abs() < 1e-15);
        let scale = if rng.below(2) == 0 { 1e-7 } else { 3.0 };
        let v: Vec<f64> = (0..3).map(|_| rng.uniform(-1.0, 1.0) * scale).collect();
        p.integrate(&q, &v, &mut q1);
        let mut back = [0.0; 3];
        p.difference(&q, &q1, &mut back);
        assert_close("difference(q, q ⊕ v)", &back, &v, 1e-12);
    }
    // placement: (Rz(θ), (x, y, 0)), S columns [e_x; 0], [e_y; 0], [0; e_z]
    let m = p.placement(&[0.3, 0.4, 0.6, 0.8]);
    assert_close(
        "translation",
        m.translation.as_slice(),
        &[0.3, 0.4, 0.0],
        0.0,
    );
    assert!((m.rotation[(1, 0)] - 0.8).abs() < 1e-15 && (m.rotation[(0, 0)] - 0.6).abs() < 1e-15);
    assert_eq!(p.motion_subspace(1), [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(p.motion_subspace(2), [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    assert!(!p.column_is_rotational(1) && p.column_is_rotational(2));
}

const PLANAR_URDF: &str = r#"<robot name="cart"><link name="floor"/>
<link name="body"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
<joint name="base" type="planar"><parent link="floor"/><child link="body"/>AXIS</joint></robot>"#;

#[test]
fn urdf_planar_joints_and_bad_inputs() {
    // the axis is the plane's normal: +z (or absent, as in Pinocchio) is the joint's plane
    for axis in ["", r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 2"/>"#] {
        let text = PLANAR_URDF.replace("AXIS", axis);
        let model = io::urdf::parse(&text, "cart.urdf")
            .unwrap()
            .build()
            .unwrap();
        assert_eq!(model.joints()[0].model, JointModel::Planar, "{axis}");
        assert_eq!(model.nq(), 4);
    }
    for axis in [r#"<axis xyz="1 0 0"/>"#, r#"<axis xyz="0 0 -1"/>"#] {
        let text = PLANAR_URDF.replace("AXIS", axis);
        let e = io::urdf::parse(&text, "cart.urdf").unwrap_err().to_string();
        assert!(
            e.contains("joint 'base'") && e.contains("+z") && e.contains("rpy"),
            "{e}"
        );
    }
    // (cos θ, sin θ) must be unit; the error names the joint and the entries
    let model = io::urdf::parse(&PLANAR_URDF.replace("AXIS", ""), "cart.urdf")
        .unwrap()
        .build()
        .unwrap();
    let mut data = Data::new(&model);
    let e = kinematics::forward_kinematics(&model, &mut data, &[0.0, 0.0, 1.0, 1.0])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'base'") && e.contains("(cos θ, sin θ)") && e.contains("q[2..4]"),
        "{e}"
    );
    // TOML: no axis, no position limits, not lockable
    let text = std::fs::read_to_string(data_path("joints/planar_tree.toml")).unwrap();
    let build = |t: &str| io::toml::parse(t, "m.toml").and_then(|d| d.build());
    let with_axis = text.replace("armature = 0.05", "armature = 0.05\naxis = [0, 0, 1]");
    let e = build(&with_axis).unwrap_err().to_string();
    assert!(
        e.contains("joint 'base'") && e.contains("axis") && e.contains("planar"),
        "{e}"
    );
    let d = io::toml::parse(&text, "m.toml").unwrap().lock("base", 0.0);
    let e = d.build().unwrap_err().to_string();
    assert!(e.contains("joint 'base'") && e.contains("planar"), "{e}");
}
