//! Loading models: TOML round trips, and a clear error for every kind of bad input.

use crate::common::*;
use nalgebra::Matrix6xX;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Error, FrameId, Model, builtin, io};

fn same_kinematics(a: &Model, b: &Model) {
    assert_eq!(a.coordinate_names(), b.coordinate_names());
    assert_eq!(a.frames().len(), b.frames().len());
    assert_eq!(a.n_joints(), b.n_joints());
    for (ja, jb) in a.joints().iter().zip(b.joints()) {
        assert_eq!(ja.name, jb.name);
        assert_eq!(ja.limits, jb.limits);
        assert_eq!(ja.kind, jb.kind);
    }
    for (ba, bb) in a.bodies().iter().zip(b.bodies()) {
        assert!((ba.inertia.mass - bb.inertia.mass).abs() < 1e-15);
        assert!((ba.inertia.com - bb.inertia.com).amax() < 1e-15);
        assert!((ba.inertia.inertia_com - bb.inertia.inertia_com).amax() < 1e-15);
    }
    assert_eq!(a.gravity(), b.gravity());
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let mut rng = SplitMix64::new(5);
    let (mut ja, mut jb) = (Matrix6xX::zeros(a.nv()), Matrix6xX::zeros(b.nv()));
    for _ in 0..5 {
        let q = a.random_configuration(&mut rng);
        kinematics::compute_joint_jacobians(a, &mut da, &q).unwrap();
        kinematics::compute_joint_jacobians(b, &mut db, &q).unwrap();
        kinematics::update_frame_placements(a, &mut da).unwrap();
        kinematics::update_frame_placements(b, &mut db).unwrap();
        for f in 0..a.frames().len() {
            assert_eq!(a.frames()[f].name, b.frames()[f].name);
            let (pa, pb) = (da.frame_placements()[f], db.frame_placements()[f]);
            assert!(
                (pa.translation - pb.translation).amax() < 1e-15
                    && (pa.rotation - pb.rotation).amax() < 1e-15
            );
            kinematics::frame_jacobian(
                a,
                &mut da,
                FrameId(f),
                ReferenceFrame::LocalWorldAligned,
                &mut ja,
            )
            .unwrap();
            kinematics::frame_jacobian(
                b,
                &mut db,
                FrameId(f),
                ReferenceFrame::LocalWorldAligned,
                &mut jb,
            )
            .unwrap();
            assert!((&ja - &jb).amax() < 1e-15);
        }
    }
}

fn round_trip(model: &Model) -> Model {
    let text = io::toml::model_to_string(model).unwrap();
    let d = io::toml::parse(&text, "round-trip.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    d.build().unwrap()
}

#[test]
fn urdf_to_toml_to_model_keeps_everything() {
    for file in ["panda.urdf", "ur5_robot.urdf", "planar3r.urdf"] {
        let model = io::load_model(&repo_path(&format!("examples/urdf/{file}"))).unwrap();
        same_kinematics(&model, &round_trip(&model));
    }
    let mut d = io::load_description(&repo_path("examples/urdf/panda.urdf")).unwrap();
    d.description = d
        .description
        .clone()
        .lock("panda_finger_joint1", 0.02)
        .gravity([0.0, -9.81, 0.0]);
    let locked = d.build().unwrap();
    let back = round_trip(&locked);
    assert_eq!(back.nq(), 7);
    same_kinematics(&locked, &back);
}

#[test]
fn toml_round_trip_of_builtins_and_random_trees() {
    for name in ["planar3r-absolute", "rp-line"] {
        let model = builtin::load(name).unwrap();
        let back = round_trip(&model);
        same_kinematics(&model, &back);
        assert_eq!(
            back.description().parameters,
            model.description().parameters,
            "parameters survive"
        );
        assert_eq!(back.coordinates().matrix, model.coordinates().matrix);
    }
    for seed in 0..5 {
        let model = random_tree(10, seed).build().unwrap();
        same_kinematics(&model, &round_trip(&model));
    }
}

#[test]
fn parameters_change_the_model() {
    let mut d = builtin::description("rp-line").unwrap();
    d.description.set_parameter("d", 0.5).unwrap();
    let m = d.build().unwrap();
    let com = m.bodies()[2].inertia.com;
    assert!((com.x + 0.5).abs() < 1e-15, "link-2 COM at -d");
    let err = d.description.set_parameter("nope", 1.0).unwrap_err();
    assert!(
        matches!(
            err,
            Error::UnknownName {
                kind: "parameter",
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("I1"),
        "lists the known parameters: {err}"
    );
}

fn urdf_err(text: &str) -> String {
    match io::urdf::parse(text, "bad.urdf").and_then(|d| d.build()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn toml_err(text: &str) -> String {
    match io::toml::parse(text, "bad.toml").and_then(|d| d.build()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const HEAD: &str = "format = \"nullspace-model\"\nversion = 1\nname = \"t\"\n";

#[test]
fn malformed_files_name_file_and_line() {
    let e = urdf_err("<robot name=\"r\">\n  <link name=\"a\">\n</robot>");
    assert!(
        e.starts_with("bad.urdf:3:") && e.contains("malformed XML"),
        "{e}"
    );
    let e = toml_err(&format!("{HEAD}[[links]]\nname = \"a\"\nmass = = 2\n"));
    assert!(e.starts_with("bad.toml:6:"), "{e}");
    let e = toml_err(&format!("{HEAD}[[links]]\nname = \"a\"\nmas = 2\n"));
    assert!(
        e.starts_with("bad.toml:6:") && e.contains("mas"),
        "unknown key: {e}"
    );
    let e = toml_err(
        "format = \"nullspace-model\"\nversion = 7\nname = \"t\"\n[[links]]\nname = \"a\"\n",
    );
    assert!(e.contains("version = 7"), "{e}");
    let e = urdf_err(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1 2\"/></joint></robot>",
    );
    assert!(
        e.contains("bad.urdf:2:") && e.contains("xyz=\"1 2\""),
        "{e}"
    );
}

#[test]
fn tree_errors_name_the_joint() {
    let e = urdf_err(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"x\"/><child link=\"b\"/></joint></robot>",
    );
    assert!(
        e.contains("joint 'j' (line 2)") && e.contains("parent link 'x' does not exist"),
        "{e}"
    );
    // a loop: a → b → c → b
    let e = urdf_err(concat!(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n",
        "<joint name=\"j1\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/></joint>\n",
        "<joint name=\"j2\" type=\"revolute\"><parent link=\"c\"/><child link=\"b\"/></joint></robot>"
    ));
    assert!(e.contains("loop"), "{e}");
    let e = urdf_err(concat!(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n",
        "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n",
        "<joint name=\"j2\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>"
    ));
    assert!(
        e.contains("joint 'j2' (line 3)") && e.contains("already has the parent joint 'j1'"),
        "{e}"
    );
    let e = urdf_err(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 0\"/></joint></robot>",
    );
    assert!(
        e.contains("bad.urdf:2:") && e.contains("zero-length axis"),
        "{e}"
    );
    let e = toml_err(&format!(
        "{HEAD}[[links]]\nname = \"a\"\n[[links]]\nname = \"b\"\n[[joints]]\nname = \"j\"\ntype = \"prismatic\"\nparent = \"a\"\nchild = \"b\"\naxis = [0, 0, 0]\n"
    ));
    assert!(
        e.contains("joint 'j'") && e.contains("zero-length axis"),
        "{e}"
    );
    let e = urdf_err(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"planar\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 1 0\"/></joint></robot>",
    );
    // a planar joint is read (tests/planar.rs); its plane must be normal to +z
    assert!(
        e.contains("joint 'j'") && e.contains("planar") && e.contains("+z"),
        "{e}"
    );
}

#[test]
fn invalid_inertia_is_refused_with_the_link_name() {
    let link = |mass: &str, inertia: &str| {
        format!(
            "<robot name=\"r\"><link name=\"base\"/>\n<link name=\"arm\"><inertial><mass value=\"{mass}\"/><inertia {inertia}/></inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/></joint></robot>"
        )
    };
    let e = urdf_err(&link("-1", "ixx=\"1\" iyy=\"1\" izz=\"1\""));
    assert!(
        e.contains("link 'arm' (line 2)") && e.contains("negative mass"),
        "{e}"
    );
    // a non-physical inertia is a warning by default (see vendor_loading), an error when strict
    let strict = |text: &str| {
        let mut d = io::urdf::parse(text, "bad.urdf").unwrap();
        d.description.inertia_policy = nullspace::model::description::InertiaPolicy::Strict;
        d.build().unwrap_err().to_string()
    };
    let e = strict(&link("1", "ixx=\"1\" iyy=\"-1\" izz=\"1\""));
    assert!(
        e.contains("link 'arm'") && e.contains("positive semi-definite"),
        "{e}"
    );
    let e = strict(&link("1", "ixx=\"0.1\" iyy=\"0.1\" izz=\"1\""));
    assert!(
        e.contains("link 'arm'") && e.contains("triangle inequality"),
        "{e}"
    );
    let e = urdf_err(&link("nan", "ixx=\"1\" iyy=\"1\" izz=\"1\""));
    assert!(e.contains("not finite"), "{e}");
    // a mimic of a missing joint is loaded, with a note
    let d = io::urdf::parse("<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><mimic joint=\"ghost\"/></joint></robot>", "m.urdf").unwrap();
    let m = d.build().unwrap();
    assert_eq!(m.nq(), 1);
    assert!(m.notes().iter().any(|n| n.contains("ghost")));
}

#[test]
fn expression_errors_name_the_field() {
    let e = toml_err(&format!(
        "{HEAD}[parameters]\nl = 1.0\n[[links]]\nname = \"a\"\nmass = \"l * * 2\"\n"
    ));
    assert!(
        e.contains("link 'a'") && e.contains("mass") && e.contains("column 5"),
        "{e}"
    );
    let e = toml_err(&format!(
        "{HEAD}[parameters]\nl = 1.0\n[[links]]\nname = \"a\"\nmass = \"2*k\"\n"
    ));
    assert!(
        e.contains("unknown parameter 'k'") && e.contains("parameters: l"),
        "{e}"
    );
}

#[test]
fn wrong_inputs_are_errors_not_panics() {
    let model = builtin::load("planar3r-absolute").unwrap();
    let mut data = Data::new(&model);
    let e = kinematics::forward_kinematics(&model, &mut data, &[0.0, 1.0]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Dimension {
                expected: 3,
                got: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = kinematics::forward_kinematics(&model, &mut data, &[0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(matches!(e, Error::NonFinite { index: 1, .. }), "{e}");
    let e = kinematics::compute_velocities_and_drift(
        &model,
        &mut data,
        &[0.0; 3],
        &[0.0, f64::INFINITY, 0.0],
    )
    .unwrap_err();
    assert!(e.to_string().contains("v[1]"), "{e}");
    let e = model.frame_id("nowhere").unwrap_err();
    assert!(
        e.to_string().contains("unknown frame 'nowhere'") && e.to_string().contains("point_a"),
        "{e}"
    );
    let mut j = Matrix6xX::zeros(2);
    kinematics::compute_joint_jacobians(&model, &mut data, &[0.0; 3]).unwrap();
    assert!(
        kinematics::frame_jacobian(&model, &mut data, FrameId(0), ReferenceFrame::World, &mut j)
            .is_err()
    );
    assert!(
        kinematics::frame_jacobian(
            &model,
            &mut data,
            FrameId(99),
            ReferenceFrame::World,
            &mut Matrix6xX::zeros(3)
        )
        .is_err()
    );
    let e = builtin::load("nope").unwrap_err();
    assert!(e.to_string().contains("builtin:rp-line"), "{e}");
    let mut d = builtin::description("planar3r-absolute").unwrap();
    d.description = d.description.clone().lock("no_such_joint", 0.0);
    assert!(matches!(
        d.build().unwrap_err(),
        Error::UnknownName { kind: "joint", .. }
    ));
}

#[test]
fn absolute_coordinates_need_parallel_axes() {
    let mut d = io::load_description(&repo_path("examples/urdf/ur5_robot.urdf")).unwrap();
    d.description.coordinates =
        Some(nullspace::model::description::CoordinatesDescription::absolute());
    let e = d.build().unwrap_err().to_string();
    assert!(e.contains("parallel revolute axes"), "{e}");
}
