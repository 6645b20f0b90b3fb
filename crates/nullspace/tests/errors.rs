//! The structured error type: every failure reaches its variant and its [`ErrorKind`], so
//! callers (and bindings) branch on causes, not on message text; the messages stay as they
//! were. Numerical outcomes (a `B(q)` singular at this configuration, overflow, divergence)
//! are [`Error::Numeric`], not bad input and not an invalid model.

use nullspace::redundancy::bounds::check_box;
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::redundancy::{PrioritySettings, PrioritySolver};
use nullspace::sim::{DormandPrince, OdeSystem, Tolerances};
use nullspace::{Data, Error, ErrorKind, NumericError, builtin, dynamics, io};

/// The RP robot with I1 = I2 = 0: b11 = m2 (q2 − d)² vanishes at q2 = d only.
fn rp_point_masses() -> nullspace::model::Model {
    let text = builtin::text("rp-line").unwrap();
    let mut desc = io::toml::parse(text, "builtin:rp-line").unwrap();
    desc.set_parameter("I1", 0.0).unwrap();
    desc.set_parameter("I2", 0.0).unwrap();
    desc.build().unwrap()
}

#[test]
fn singular_inertia_at_one_configuration_is_numeric_not_a_model_error() {
    let model = rp_point_masses();
    // the model is valid: some configuration has B positive definite
    assert!(dynamics::check_mass_distribution(&model).is_ok());
    let mut data = Data::new(&model);
    let d = 0.25;
    let (q, v, tau) = ([0.3, d], [0.0, 0.0], [0.0, 0.0]);
    for err in [
        dynamics::aba(&model, &mut data, &q, &v, &tau).unwrap_err(),
        dynamics::minverse(&model, &mut data, &q).unwrap_err(),
    ] {
        assert_eq!(err.kind(), ErrorKind::Numeric, "{err}");
        match &err {
            Error::Numeric(NumericError::SingularInertia { element, index, .. }) => {
                assert_eq!(element, "joint 'joint1'", "{err}");
                assert_eq!(*index, 0, "{err}");
            }
            other => panic!("expected SingularInertia, got {other:?}"),
        }
        let msg = err.to_string();
        assert!(
            msg.contains("B is singular") && msg.contains("at this configuration"),
            "{msg}"
        );
    }
    // elsewhere the same model is fine
    assert!(dynamics::aba(&model, &mut data, &[0.3, 1.0], &v, &tau).is_ok());
}

#[test]
fn massless_chain_is_a_model_error() {
    let text = builtin::text("rp-line").unwrap();
    let mut desc = io::toml::parse(text, "builtin:rp-line").unwrap();
    for p in ["I1", "I2", "m1", "m2"] {
        desc.set_parameter(p, 0.0).unwrap();
    }
    let model = desc.build().unwrap();
    let mut data = Data::new(&model);
    let err = dynamics::check_mass_distribution(&model).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Model, "{err}");
    let err = dynamics::aba(&model, &mut data, &[0.0, 1.0], &[0.0; 2], &[0.0; 2]).unwrap_err();
    assert!(matches!(err, Error::InvalidModel { .. }), "{err:?}");
    assert!(err.to_string().contains("carry no mass"), "{err}");
}

#[test]
fn overflow_is_numeric_with_its_index() {
    let model = builtin::load("rp-line").unwrap();
    let mut data = Data::new(&model);
    let far = [0.1, 1e200];
    let err = dynamics::crba(&model, &mut data, &far).unwrap_err();
    match &err {
        Error::Numeric(NumericError::Overflow {
            what, index, value, ..
        }) => {
            assert_eq!((what.as_str(), *index), ("crba", 0), "{err}");
            assert!(!value.is_finite());
        }
        other => panic!("expected Overflow, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.starts_with("crba: the result is not finite at index 0 ("),
        "{msg}"
    );
    assert!(msg.ends_with("): the inputs are too large"), "{msg}");
    let err = dynamics::rnea(&model, &mut data, &[0.1, 1.0], &[1e200; 2], &[0.0; 2]).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Numeric, "{err}");
}

#[test]
fn argument_errors_reach_their_variants() {
    let model = builtin::load("ur5").unwrap();
    let mut data = Data::new(&model);
    let e = dynamics::rnea(&model, &mut data, &[0.0; 5], &[0.0; 6], &[0.0; 6]).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Dimension {
                expected: 6,
                got: 5,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(e.kind(), ErrorKind::Argument);
    let e = dynamics::crba(&model, &mut data, &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0]);
    assert!(matches!(e, Err(Error::NonFinite { index: 2, .. })), "{e:?}");

    // a workspace of another model
    let other = builtin::load("planar3r").unwrap();
    let mut small = Data::new(&other);
    let e = dynamics::crba(&model, &mut small, &[0.0; 6]).unwrap_err();
    assert!(matches!(e, Error::WorkspaceMismatch { .. }), "{e:?}");
    assert!(e.to_string().contains("Data::new(&model)"), "{e}");

    // out of range: settings, crossed bounds, a level that does not exist
    let s = PrioritySettings {
        rank_tolerance: -1.0,
        ..Default::default()
    };
    let e = s.validate(3).unwrap_err();
    assert!(
        matches!(&e, Error::OutOfRange { what, .. } if what == "rank_tolerance"),
        "{e:?}"
    );
    let e = check_box(2, &[1.0, 0.0], &[0.0, 1.0]).unwrap_err();
    assert_eq!(e.to_string(), "bounds of joint 0: need lo ≤ hi, got [1, 0]");
    assert!(matches!(e, Error::OutOfRange { .. }));
    let mut solver = PrioritySolver::new(3, &[2], PrioritySettings::default()).unwrap();
    assert!(matches!(solver.level_mut(1), Err(Error::OutOfRange { .. })));
    assert!(matches!(
        SnsSolver::new(3, 4, 1),
        Err(Error::OutOfRange { .. })
    ));
    let mut sns = SnsSolver::new(2, 1, 1).unwrap();
    sns.push_level(&[1.0, 0.0], &[1.0]).unwrap();
    assert!(matches!(
        sns.push_level(&[1.0, 0.0], &[1.0]),
        Err(Error::WorkspaceMismatch { .. })
    ));
    // an unknown option names what exists
    match SnsVariant::parse("qp").unwrap_err() {
        Error::UnknownName { kind, name, known } => {
            assert_eq!((kind, name.as_str()), ("SNS variant", "qp"));
            assert_eq!(known, ["sns", "osns"]);
        }
        other => panic!("expected UnknownName, got {other:?}"),
    }
}

#[test]
fn load_and_io_errors_have_their_kinds() {
    let e = io::urdf::parse("<robot name='r'><link name='a'></robot>", "bad.urdf").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Load, "{e}");
    assert!(matches!(e, Error::Parse { .. }), "{e:?}");
    let e = io::load_model("/nonexistent/robot.urdf").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io, "{e}");
    assert!(builtin::load("kuka").unwrap_err().kind() == ErrorKind::Argument);
}

/// ẋ = x² from x(0) = 1 blows up at t = 1.
struct BlowUp;
impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
        dx[0] = x[0] * x[0];
        Ok(())
    }
}

#[test]
fn a_diverging_integration_is_numeric_with_its_time() {
    let mut dp = DormandPrince::new(1, Tolerances::default(), 1e-3).unwrap();
    let (mut t, mut x) = (0.0, [1.0]);
    let err = dp.advance(&mut BlowUp, &mut t, &mut x, 2.0).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Numeric, "{err}");
    match &err {
        Error::Numeric(NumericError::Diverged { time, .. }) => {
            assert!(*time > 0.9 && *time <= 1.0 + 1e-6, "{err}");
        }
        other => panic!("expected Diverged, got {other:?}"),
    }
    let e = Tolerances {
        max_step: 0.0,
        ..Default::default()
    }
    .validate()
    .unwrap_err();
    assert!(
        matches!(&e, Error::OutOfRange { what, .. } if what == "max_step"),
        "{e:?}"
    );
}
