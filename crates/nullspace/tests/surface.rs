//! The surface part of issue 13 §4: the structured error variants of the model, kinematics,
//! simulation, CLIK, reference and io layers (each family matched by variant, with the
//! message still naming what and where), the curated public surface, the "already placed"
//! precondition and the grouped workspaces.

use nullspace::model::limits::LimitOverrides;
use nullspace::reference::TimeExpr;
use nullspace::{Error, ErrorKind, FrameId, NumericError, builtin, io};

/// A two-link chain whose second joint is spherical, with `extra` appended to that joint.
fn ball_chain(extra: &str, coordinates: &str) -> String {
    format!(
        r#"format = "nullspace-model"
version = 1
name = "ball-chain"
{coordinates}
[[links]]
name = "base"
[[links]]
name = "l1"
mass = 1.0
inertia = [0.01, 0.0, 0.0, 0.01, 0.0, 0.01]
[[links]]
name = "l2"
mass = 1.0
inertia = [0.01, 0.0, 0.0, 0.01, 0.0, 0.01]
[[joints]]
name = "hinge"
type = "revolute"
parent = "base"
child = "l1"
axis = [0.0, 0.0, 1.0]
[[joints]]
name = "ball"
type = "spherical"
parent = "l1"
child = "l2"
xyz = [0.3, 0.0, 0.0]
{extra}
"#
    )
}

fn build(text: &str) -> nullspace::Result<nullspace::Model> {
    io::toml::parse(text, "ball.toml")?.build()
}

#[test]
fn model_faults_are_invalid_model_and_multi_dof_limits_are_unsupported() {
    assert!(build(&ball_chain("", "")).is_ok());
    // a duplicate joint name: the model is not a valid robot
    let dup = ball_chain("", "").replace("name = \"ball\"", "name = \"hinge\"");
    let err = build(&dup).unwrap_err();
    assert!(
        matches!(&err, Error::InvalidModel { element, .. } if element.contains("joint 'hinge'")),
        "{err:?}"
    );
    assert!(err.to_string().contains("duplicate joint name"), "{err}");
    // an axis on a spherical joint, a mimic of it, a coordinate map on it: not supported
    let err = build(&ball_chain("axis = [0.0, 0.0, 1.0]", "")).unwrap_err();
    assert!(matches!(&err, Error::Unsupported { .. }), "{err:?}");
    assert_eq!(err.kind(), ErrorKind::Model);
    assert!(
        err.to_string()
            .contains("`axis` applies only to one-degree-of-freedom"),
        "{err}"
    );
    let mimic = ball_chain("", "").replace(
        "axis = [0.0, 0.0, 1.0]",
        "axis = [0.0, 0.0, 1.0]\nmimic = { joint = \"ball\" }",
    );
    let err = build(&mimic).unwrap_err();
    assert!(
        matches!(&err, Error::Unsupported { what, .. } if what.contains("joint 'hinge'")),
        "{err:?}"
    );
    let err = build(&ball_chain("", "coordinates = \"absolute\"")).unwrap_err();
    assert!(
        matches!(&err, Error::Unsupported { what, .. } if what == "coordinates"),
        "{err:?}"
    );
    assert!(err.to_string().contains("spherical joint 'ball'"), "{err}");
}

#[test]
fn a_non_finite_coordinate_matrix_entry_is_non_finite_with_its_place() {
    let mut desc = builtin::description("planar3r-absolute")
        .unwrap()
        .description;
    desc.coordinates = Some(nullspace::model::description::CoordinatesDescription::Map(
        nullspace::model::description::CoordinateMapDescription {
            names: vec!["a".into(), "b".into(), "c".into()],
            matrix: vec![
                vec![1.0, 0.0, 0.0],
                vec![0.0, f64::NAN, 0.0],
                vec![0.0, 0.0, 1.0],
            ],
            offset: None,
        },
    ));
    let err = desc.build().unwrap_err();
    assert!(
        matches!(&err, Error::NonFinite { what, index: 1, .. } if what == "coordinates.matrix[1]"),
        "{err:?}"
    );
}

#[test]
fn a_frame_id_past_the_end_and_a_non_unit_quaternion_are_out_of_range() {
    let model = builtin::load("ur5").unwrap();
    let err = model.frame(FrameId(model.frames().len() + 3)).unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { what, .. } if what == "frame id"),
        "{err:?}"
    );
    let mut data = nullspace::Data::new(&model);
    nullspace::kinematics::forward_kinematics(&model, &mut data, &[0.0; 6]).unwrap();
    let err = nullspace::kinematics::frame_placement(&model, &data, FrameId(10_000));
    assert!(matches!(err, Err(Error::OutOfRange { .. })), "{err:?}");

    let ball = build(&ball_chain("", "")).unwrap();
    let err = ball
        .check_configuration(&[0.1, 0.0, 0.0, 0.0, 2.0])
        .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { what, .. } if what == "q[1..5]"),
        "{err:?}"
    );
    assert!(err.to_string().contains("joint 'ball' has norm 2"), "{err}");
}

#[test]
fn limit_specs_parse_errors_out_of_range_values_and_unsupported_joints() {
    let err = LimitOverrides::parse_spec("j1.jerk=3").unwrap_err();
    assert!(matches!(&err, Error::Parse { .. }), "{err:?}");
    assert!(
        err.to_string()
            .starts_with("limits 'j1.jerk=3': unknown field 'jerk'"),
        "{err}"
    );
    assert!(matches!(
        LimitOverrides::parse_spec("j1.vel"),
        Err(Error::Parse { .. })
    ));
    let err = LimitOverrides::parse_spec("j1.pos=1:-1").unwrap_err();
    assert!(matches!(&err, Error::OutOfRange { .. }), "{err:?}");
    assert!(
        err.to_string().contains("lower limit 1 is above upper -1"),
        "{err}"
    );
    assert!(matches!(
        LimitOverrides::parse_spec("j1.vel=-2"),
        Err(Error::OutOfRange { .. })
    ));
    let mut d = builtin::description("ur5").unwrap().description;
    let fixed = d
        .joints
        .iter()
        .find(|j| j.kind == nullspace::model::description::JointType::Fixed);
    if let Some(fixed) = fixed {
        let spec = format!("{}.vel=2", fixed.name);
        let err = LimitOverrides::parse_spec(&spec)
            .unwrap()
            .apply(&mut d)
            .unwrap_err();
        assert!(matches!(&err, Error::Unsupported { .. }), "{err:?}");
    }
    let err = nullspace::io::limits::load("no/such/limits.toml").unwrap_err();
    assert!(err.to_string().contains("cannot be read"), "{err}");
    assert!(
        matches!(&err, Error::Io { path, .. } if path.contains("no/such/limits.toml")),
        "{err:?}"
    );
}

#[test]
fn time_expressions_unknown_names_nesting_and_non_finite_values_have_their_variants() {
    let params = [("w".to_string(), 2.0)].into();
    let err = TimeExpr::new(
        &nullspace::model::description::Scalar::Expr("v*t".into()),
        &params,
        "tasks[0].velocity",
        "s.toml",
    )
    .unwrap_err();
    assert!(
        matches!(&err, Error::Parse { location, .. } if location.source == "s.toml"),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("tasks[0].velocity") && text.contains("unknown parameter 'v'"),
        "{text}"
    );
    assert!(text.contains("parameters: w"), "{text}");
    // the same expression with parameters that lack a name
    let e = TimeExpr::parse("w*t", &params).unwrap();
    let err = e.with_parameters(&Default::default()).unwrap_err();
    assert!(
        matches!(&err, Error::UnknownName { kind: "parameter", name, .. } if name == "w"),
        "{err:?}"
    );
    // nested deeper than MAX_DEPTH
    let deep = format!("{}t{}", "(1+".repeat(80), ")".repeat(80));
    let err = TimeExpr::parse(&deep, &Default::default()).unwrap_err();
    assert!(matches!(&err, Error::OutOfRange { .. }), "{err:?}");
    // a value that is not finite at one time: a numerical outcome, not bad input
    let err = TimeExpr::parse("1/t", &Default::default())
        .unwrap()
        .at(0.0)
        .unwrap_err();
    assert!(
        matches!(&err, Error::Numeric(NumericError::Overflow { .. })),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("t = 0") && err.to_string().contains("not finite"),
        "{err}"
    );
    // a constant that is not finite is bad input
    let err = TimeExpr::parse("1/0", &Default::default()).unwrap_err();
    assert!(matches!(&err, Error::OutOfRange { .. }), "{err:?}");
}

#[test]
fn clik_settings_commands_and_random_stacks_are_out_of_range_or_dimension() {
    use nullspace::redundancy::clik::ClikSettings;
    let err = ClikSettings {
        dt: -1.0,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { what, .. } if what == "clik.dt"),
        "{err:?}"
    );
    let err = ClikSettings {
        duration: 1e9,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { what, .. } if what == "clik"),
        "{err:?}"
    );

    let ex1 = io::scenario::load("builtin:ex1", &[]).unwrap();
    let stack = ex1.stack().unwrap().clone();
    let err = nullspace::sim::TaskSpaceControl::new(stack.clone(), vec![]).unwrap_err();
    assert!(
        matches!(&err, Error::Dimension { expected, got: 0, .. } if *expected == stack.tasks().len()),
        "{err:?}"
    );
    let mut commands = ex1.commands.clone();
    commands[0].gain = -1.0;
    let err = nullspace::sim::TaskSpaceControl::new(stack.clone(), commands).unwrap_err();
    assert!(matches!(&err, Error::OutOfRange { .. }), "{err:?}");
    let mut commands = ex1.commands.clone();
    commands[0].velocity.push(TimeExpr::constant(0.0));
    let err = nullspace::sim::TaskSpaceControl::new(stack, commands).unwrap_err();
    assert!(
        matches!(&err, Error::Dimension { what, .. } if what.contains("velocity rows")),
        "{err:?}"
    );

    let inputs = io::run::clik_inputs(&ex1).unwrap();
    let mut stepper = nullspace::redundancy::clik::ClikStepper::new(
        &inputs,
        &ClikSettings::default(),
        &ex1.solver_choice(),
    )
    .unwrap();
    assert!(matches!(
        stepper.set_desired(99, &[0.0]),
        Err(Error::OutOfRange { .. })
    ));

    let mut rng = nullspace::rng::SplitMix64::new(1);
    let err = nullspace::redundancy::problems::random_sns_stack(&mut rng, 4, 0.05, false);
    assert!(matches!(err, Err(Error::OutOfRange { .. })));
}

#[test]
fn an_inadmissible_acceleration_is_out_of_range() {
    use nalgebra::{DMatrix, DVector};
    let b = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 2.0]));
    let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let err =
        nullspace::constrained::inverse_dynamics(&b, &[0.0; 2], &a, &[0.0], &[1.0, 1.0], 1e-9)
            .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { what, .. } if what == "q̈"),
        "{err:?}"
    );
}

#[test]
fn meshes_of_another_format_are_unsupported_and_missing_meshes_are_io() {
    let err = io::mesh::read(std::path::Path::new("robot/base.ply")).unwrap_err();
    assert!(matches!(&err, Error::Unsupported { .. }), "{err:?}");
    assert!(err.to_string().contains("'.ply' is not read"), "{err}");
    let err = io::mesh::resolve("package://robot/meshes/none.stl", None, &[]).unwrap_err();
    assert!(matches!(&err, Error::Io { .. }), "{err:?}");
    assert_eq!(err.kind(), ErrorKind::Io);
    assert!(
        err.to_string()
            .contains("mesh not found (no --package-path given)"),
        "{err}"
    );
}

/// The frame functions read what an earlier pass computed; that precondition is checked by
/// the stamp the passes leave in `Data`, so a missing or stale pass is an error naming the
/// call to make, never a silently wrong result.
#[test]
fn frame_functions_refuse_a_workspace_without_the_pass_they_need() {
    use nalgebra::Matrix6xX;
    use nullspace::kinematics::{self, ReferenceFrame};
    let model = builtin::load("ur5").unwrap();
    let tool = model.frame_id("tool0").unwrap();
    let mut data = nullspace::Data::new(&model);
    let mut j = Matrix6xX::zeros(model.nv());
    // nothing has run: before, the identity placements of Data::new came back
    let err = kinematics::frame_placement(&model, &data, tool).unwrap_err();
    assert!(
        matches!(&err, Error::InvalidArgument { what, .. } if what == "frame_placement"),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("kinematics::forward_kinematics"),
        "{err}"
    );
    assert!(kinematics::center_of_mass(&model, &data).is_err());
    // placements but no joint Jacobians: before, a zero Jacobian came back
    let q = [0.3, -1.0, 1.2, 0.4, 0.9, -0.2];
    kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
    assert!(kinematics::frame_placement(&model, &data, tool).is_ok());
    let err = kinematics::frame_jacobian(&model, &mut data, tool, ReferenceFrame::World, &mut j)
        .unwrap_err();
    assert!(err.to_string().contains("compute_joint_jacobians"), "{err}");
    assert!(kinematics::frame_velocity(&model, &data, tool).is_err());
    // Jacobians of q, then a dynamics call at another configuration moves the placements:
    // the columns are stale, and refused
    kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
    kinematics::frame_jacobian(&model, &mut data, tool, ReferenceFrame::World, &mut j).unwrap();
    let good = j.clone();
    nullspace::dynamics::rnea(&model, &mut data, &[0.0; 6], &[0.0; 6], &[0.0; 6]).unwrap();
    assert!(
        kinematics::frame_jacobian(&model, &mut data, tool, ReferenceFrame::World, &mut j).is_err()
    );
    // the velocity pass, then the Jacobians on top: everything is available
    kinematics::compute_jacobians_velocities_and_drift(&model, &mut data, &q, &[0.1; 6]).unwrap();
    kinematics::frame_jacobian(&model, &mut data, tool, ReferenceFrame::World, &mut j).unwrap();
    assert!((&j - &good).amax() < 1e-15);
    assert!(kinematics::frame_velocity(&model, &data, tool).is_ok());
    assert!(kinematics::frame_drift(&model, &data, tool).is_ok());
    assert!(kinematics::center_of_mass_drift(&model, &data).is_ok());
    // a forward kinematics alone clears the velocities again
    kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
    assert!(kinematics::frame_drift(&model, &data, tool).is_err());
}
