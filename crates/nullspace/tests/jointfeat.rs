//! Issue 13 §1/§3: the joint feature owns multi-DoF joints. Its error is
//! `difference(q, q_d)` through [`Feature::error`] (which takes q), its Jacobian the joint's
//! velocity columns, so the joint task on any joint, the joint feature held as a constraint
//! and bounded 1-DoF joints work on floating models; the IK's 2π wrap on floating models.

use crate::common::{assert_close, data_path};
use nalgebra::{DMatrix, Vector3};
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::feature::joint::{Joint, configuration_from_posture};
use nullspace::feature::{CoordinatesSpec, Feature, FeatureSpec, Target};
use nullspace::model::JointModel;
use nullspace::redundancy::clik::{ClikInputs, ClikSettings, StackSolverChoice, run_with};
use nullspace::redundancy::hqp_tasks::{
    BoundedFeature, HqpLayout, HqpLevel, HqpStep, InequalityKind, InequalityTask,
};
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::redundancy::sns::SnsVariant;
use nullspace::reference::{TaskCommand, TimeExpr};
use nullspace::rng::SplitMix64;
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, Model, io};

/// A URDF of `tests/data/joints/` with a free-flyer root.
fn floating(urdf: &str) -> Model {
    let path = data_path(&format!("joints/{urdf}"));
    let loaded = io::load_description(path.to_str().unwrap()).unwrap();
    loaded.description.clone().floating_root().build().unwrap()
}

/// `q ⊕ t v`.
fn step(model: &Model, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let dv: Vec<f64> = v.iter().map(|x| x * t).collect();
    let mut out = vec![0.0; model.nq()];
    model.integrate(q, &dv, &mut out).unwrap();
    out
}

/// The joint `name`'s (idx_q, idx_v, kind).
fn joint(model: &Model, name: &str) -> (usize, usize, JointModel) {
    let j = &model.joints()[model.joint_index(name).unwrap()];
    (j.idx_q, j.idx_v, j.model)
}

/// q with the joints of `posture` (name, posture coordinates) set to that posture.
fn with_posture(model: &Model, q: &[f64], posture: &[(&str, &[f64])]) -> Vec<f64> {
    let mut out = q.to_vec();
    for (name, p) in posture {
        let (iq, _, jm) = joint(model, name);
        configuration_from_posture(jm, p, &mut out[iq..iq + jm.nq()]);
    }
    out
}

/// The feature's error toward `target` at q (its value first).
fn feature_error(model: &Model, f: &mut Joint, q: &[f64], target: &[f64]) -> Vec<f64> {
    let data = Data::new(model);
    let mut value = vec![0.0; f.dim()];
    f.value(model, &data, q, &mut value).unwrap();
    let target = Target {
        vector: target.to_vec(),
        rotation: None,
    };
    let mut e = vec![0.0; f.dim()];
    f.error(model, &data, q, &value, &target, &mut e).unwrap();
    e
}

/// On Talos and Solo12 with a free-flyer, and on the chain with a spherical joint, the
/// joint feature of a multi-DoF joint (plus a 1-DoF one) has error `difference(q, q_d)` of
/// that joint, Jacobian its velocity columns, and at the target `∂e/∂v = −J` by central
/// differences on the manifold (`integrate`); the task through the stack has the same error.
#[test]
fn the_joint_feature_error_is_the_difference_on_floating_and_spherical_joints() {
    let spherical = crate::joints::load("spherical_chain");
    let cases = [
        (
            floating("talos_reduced.urdf"),
            "root_joint",
            "arm_left_4_joint",
        ),
        (floating("solo12.urdf"), "root_joint", "FL_KFE"),
        (spherical, "ball", "j1"),
    ];
    for (model, multi, single) in cases {
        let (mq, mv, mk) = joint(&model, multi);
        let (sq, sv, _) = joint(&model, single);
        let (nq, nv) = (mk.nq(), mk.nv());
        assert!(nv > 1, "{multi}");
        let mut coordinates: Vec<usize> = (mv..mv + nv).collect();
        coordinates.push(sv);
        let mut f = Joint {
            coordinates: coordinates.clone(),
        };
        f.check(&model, "posture").unwrap();
        let mut rng = SplitMix64::new(11);
        let q = model.random_configuration(&mut rng);
        let target: Vec<f64> = (0..=nv).map(|_| rng.uniform(-0.7, 0.7)).collect();
        let qd = with_posture(&model, &q, &[(multi, &target[..nv])]);
        let mut want = vec![0.0; nv];
        mk.difference(&q[mq..mq + nq], &qd[mq..mq + nq], &mut want);
        want.push(target[nv] - q[sq]);
        let e = feature_error(&model, &mut f, &q, &target);
        assert_close(&format!("{multi} error"), &e, &want, 1e-12);
        // the same through a task of a stack (no special case any more)
        let task = Task::new(
            "posture",
            TaskKind::Joint {
                coordinates: coordinates.clone(),
            },
        )
        .with_target(target.clone());
        let stack = Stack::sequential(&model, vec![task]).unwrap();
        let (mut data, mut state) = (Data::new(&model), stack.state(&model));
        stack
            .evaluate(&model, &mut data, &mut state, &q, None)
            .unwrap();
        assert_eq!(state.errors[0], e, "{multi}");
        let mut jac = DMatrix::zeros(nv + 1, model.nv());
        for (r, &c) in coordinates.iter().enumerate() {
            jac[(r, c)] = 1.0;
        }
        assert_eq!(state.jacobians[0], jac, "{multi}");
        // at the target (the 1-DoF joint there too): ∂e/∂v = −J
        let mut at = qd.clone();
        at[sq] = target[nv];
        let eps = 1e-6;
        for k in 0..model.nv() {
            let mut dv = vec![0.0; model.nv()];
            dv[k] = 1.0;
            let ep = feature_error(&model, &mut f, &step(&model, &at, &dv, eps), &target);
            let em = feature_error(&model, &mut f, &step(&model, &at, &dv, -eps), &target);
            let fd: Vec<f64> = ep
                .iter()
                .zip(&em)
                .map(|(a, b)| (a - b) / (2.0 * eps))
                .collect();
            let minus_j: Vec<f64> = (0..=nv).map(|r| -jac[(r, k)]).collect();
            assert_close(&format!("{multi} ∂e/∂v column {k}"), &fd, &minus_j, 1e-7);
        }
    }
}

/// CLIK with a posture task on Solo12's free-flyer root and on the spherical joint of the
/// chain converges to the posture (q on the manifold, quaternions unit).
#[test]
fn clik_converges_to_a_posture_of_the_root_and_of_a_spherical_joint() {
    let spherical = crate::joints::load("spherical_chain");
    let posture: [f64; 6] = [0.1, -0.2, 0.35, 0.2, -0.3, 0.5];
    let cases = [
        (floating("solo12.urdf"), "root_joint", &posture[..]),
        (spherical, "ball", &posture[3..]),
    ];
    for (model, name, p) in cases {
        let (iq, iv, jm) = joint(&model, name);
        let task = Task::new(
            "posture",
            TaskKind::Joint {
                coordinates: (iv..iv + jm.nv()).collect(),
            },
        )
        .with_target(p.to_vec());
        let stack = Stack::sequential(&model, vec![task]).unwrap();
        let commands = [TaskCommand {
            velocity: vec![TimeExpr::constant(0.0); jm.nv()],
            target: Some(p.iter().map(|&x| TimeExpr::constant(x)).collect()),
            gain: 10.0,
        }];
        let q0 = model.neutral();
        let inputs = ClikInputs {
            model: &model,
            stack: &stack,
            commands: &commands,
            initial_q: &q0,
        };
        let settings = ClikSettings {
            dt: 1e-2,
            duration: 3.0,
            limits: false,
            ..ClikSettings::default()
        };
        let sns = StackSolverChoice::Sns {
            variant: SnsVariant::Basic,
            rank_tolerance: 1e-10,
        };
        let run = run_with(&inputs, &settings, &sns).unwrap();
        assert!(run.converged(1e-6), "{name}: {:?}", run.residuals());
        let q = &run.samples.last().unwrap().q;
        let want = with_posture(&model, &q0, &[(name, p)]);
        assert_close(name, &q[iq..iq + jm.nq()], &want[iq..iq + jm.nq()], 1e-6);
        for s in &run.samples {
            let quat = &s.q[iq + jm.nq() - 4..iq + jm.nq()];
            let norm = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-12, "{name}: |quaternion| = {norm}");
        }
    }
}

/// The joint feature held as a constraint at a posture of Solo12's free-flyer and of a knee:
/// `h = difference(q_r, q)` on the root (so `h(q_r ⊕ δ) = δ`), `q − q_r` on the knee,
/// `A` the velocity columns, `Ȧv = 0`; it was refused on floating models before.
#[test]
fn the_joint_feature_holds_a_posture_as_a_constraint_on_a_floating_base() {
    let model = floating("solo12.urdf");
    let (_, kv, _) = joint(&model, "FL_KFE");
    let base: Vec<f64> = vec![0.05, 0.0, 0.25, 0.0, 0.1, -0.2];
    let mut coordinates: Vec<usize> = (0..6).collect();
    coordinates.push(kv);
    let mut reference = base.clone();
    reference.push(-1.2);
    let kind = ConstraintKind::Feature {
        feature: FeatureSpec::Coordinates(CoordinatesSpec {
            coordinates: coordinates.clone(),
        }),
        reference: reference.clone(),
    };
    let mut set = ConstraintSet::new(&model, vec![Constraint::new("pose", kind)]).unwrap();
    assert_eq!(set.dim(), 7);
    let mut q_r = with_posture(&model, &model.neutral(), &[("root_joint", &base)]);
    let (kq, _, _) = joint(&model, "FL_KFE");
    q_r[kq] = -1.2;
    let mut rng = SplitMix64::new(4);
    let delta: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-0.3, 0.3)).collect();
    let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let mut data = Data::new(&model);
    set.evaluate(&model, &mut data, &q_r, &v).unwrap();
    assert!(set.h().iter().all(|h| h.abs() < 1e-15), "{:?}", set.h());
    let q = step(&model, &q_r, &delta, 1.0);
    set.evaluate_with_adot(&model, &mut data, &q, &v).unwrap();
    let mut want: Vec<f64> = delta[..6].to_vec();
    want.push(delta[kv]);
    assert_close("h(q_r ⊕ δ)", set.h(), &want, 1e-12);
    let mut a = DMatrix::zeros(7, model.nv());
    for (r, &c) in coordinates.iter().enumerate() {
        a[(r, c)] = 1.0;
    }
    assert_eq!(set.jacobian().clone_owned(), a);
    assert!(set.adot_qdot().iter().all(|x| *x == 0.0));
    // part of the root is still refused, naming the joint
    let kind = ConstraintKind::Feature {
        feature: FeatureSpec::Coordinates(CoordinatesSpec {
            coordinates: vec![3, 4, 5],
        }),
        reference: vec![0.0; 3],
    };
    let e = ConstraintSet::new(&model, vec![Constraint::new("tilt", kind)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("'root_joint'") && e.contains("whole"), "{e}");
}

/// Bounds on a 1-DoF joint of a floating model build into HQP rows; bounds on the free-flyer
/// are refused saying why.
#[test]
fn bounded_joint_features_on_a_floating_base() {
    let d = nullspace::builtin::description("ur5").unwrap().description;
    let model = d.floating_root().build().unwrap();
    let (_, elbow, _) = joint(&model, "elbow_joint");
    let posture = Task::new(
        "posture",
        TaskKind::Joint {
            coordinates: (0..model.nv()).collect(),
        },
    )
    .with_target(vec![0.0; model.nv()]);
    let stack = Stack::sequential(&model, vec![posture]).unwrap();
    let layout = |coordinates: Vec<usize>| {
        let m = coordinates.len();
        HqpLayout {
            levels: vec![
                HqpLevel {
                    equality: None,
                    inequalities: vec![0],
                },
                HqpLevel {
                    equality: Some(0),
                    inequalities: vec![],
                },
            ],
            inequalities: vec![InequalityTask {
                name: "limits".into(),
                kind: InequalityKind::Feature(BoundedFeature {
                    feature: FeatureSpec::Coordinates(CoordinatesSpec { coordinates }),
                    lower: vec![-0.5; m],
                    upper: vec![0.5; m],
                }),
                gain: 5.0,
            }],
        }
    };
    HqpStep::new(&model, &stack, &layout(vec![elbow, elbow + 1]), 1e-9).unwrap();
    let e = HqpStep::new(&model, &stack, &layout((0..6).collect()), 1e-9)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("task 'limits'") && e.contains("free-flyer joint 'root_joint'"),
        "{e}"
    );
    // the rows of the elbow: K (lo − q) ≤ v_elbow ≤ K (hi − q)
    let mut q = model.neutral();
    let (eq, _, _) = joint(&model, "elbow_joint");
    q[eq] = 0.3;
    let feature = nullspace::feature::FeatureKind::Joint(Joint {
        coordinates: vec![elbow],
    });
    let mut rows = nullspace::tasks::inequality::BoundedRows::new(&model, feature);
    rows.evaluate(&model, &mut Data::new(&model), &q, &[-0.5], &[0.5], 5.0)
        .unwrap();
    let (a, b) = rows.row(0).unwrap();
    assert_eq!(a.iter().position(|&x| x == 1.0), Some(elbow));
    assert!((b.lo - 5.0 * (-0.8)).abs() < 1e-12 && (b.hi - 5.0 * 0.2).abs() < 1e-12);
}

/// The IK's 2π wrap on a floating model: a ur5 on a free-flyer whose base is held, the
/// shoulder started 0.1 rad below its +2π limit and a tool target 0.4 rad further on; the
/// solver turns it on through the limit (by −2π, q entry of that velocity) and converges in
/// one run.
#[test]
fn the_ik_wraps_a_revolute_joint_by_2pi_on_a_floating_model() {
    let d = nullspace::builtin::description("ur5").unwrap().description;
    let model = d.floating_root().build().unwrap();
    let (pq, pv, _) = joint(&model, "shoulder_pan_joint");
    let l = nullspace::redundancy::bounds::ModelLimits::from_model(&model);
    assert!(
        (l.q_max[pv] - std::f64::consts::TAU).abs() < 1e-9,
        "{:?}",
        l.q_max
    );
    let arm = [0.3, -1.0, 1.2, 0.3, 1.0, 0.2];
    let mut q_t = model.neutral();
    q_t[7..].copy_from_slice(&arm);
    let mut data = Data::new(&model);
    nullspace::kinematics::forward_kinematics(&model, &mut data, &q_t).unwrap();
    let tool = model.frame_id("tool0").unwrap();
    let x = nullspace::kinematics::frame_placement(&model, &data, tool).unwrap();
    let rpy = nullspace::spatial::rpy_from_rotation(&x.rotation);
    let t = x.translation;
    let pose = Task::new("tool", TaskKind::Pose { frame: tool })
        .with_target(vec![t.x, t.y, t.z, rpy[0], rpy[1], rpy[2]]);
    let base = Task::new(
        "base",
        TaskKind::Joint {
            coordinates: (0..6).collect(),
        },
    )
    .with_target(vec![0.0; 6]);
    let stack = Stack::new(&model, vec![base, pose], vec![vec![0, 1]]).unwrap();
    let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    let mut q0 = q_t.clone();
    q0[pq] = std::f64::consts::TAU - 0.1;
    let report = ik.solve(&q0).unwrap();
    assert_eq!(report.status, IkStatus::Converged, "{report:?}");
    assert_eq!(report.runs, 1);
    let q = ik.q();
    let (lo, hi) = ik.position_limits();
    assert!(q[pq] >= lo[pv] && q[pq] <= hi[pv]);
    assert!((q[pq] - 0.3).abs() < 1e-5, "shoulder at {}", q[pq]);
}

/// The task and IK errors carry their structured variants, their messages as before.
#[test]
fn task_and_ik_errors_are_structured() {
    use nullspace::Error;
    let model = nullspace::builtin::load("ur5").unwrap();
    let e = nullspace::tasks::parse_components("xw").unwrap_err();
    assert!(matches!(e, Error::OutOfRange { .. }), "{e:?}");
    assert!(e.to_string().contains("use x, y and z"), "{e}");
    let tool = model.frame_id("tool0").unwrap();
    let point = |p: Vector3<f64>, components| {
        Task::new(
            "p",
            TaskKind::Position {
                frame: tool,
                point: p,
                components,
            },
        )
    };
    let e = point(Vector3::new(0.0, f64::NAN, 0.0), vec![0])
        .validate(&model)
        .unwrap_err();
    assert!(matches!(e, Error::NonFinite { index: 1, .. }), "{e:?}");
    assert!(e.to_string().starts_with("task 'p' point"), "{e}");
    let e = point(Vector3::zeros(), vec![3])
        .validate(&model)
        .unwrap_err();
    assert!(matches!(e, Error::OutOfRange { .. }), "{e:?}");
    assert!(e.to_string().contains("component 3 is out of range"), "{e}");
    let e = Task::new(
        "q",
        TaskKind::Joint {
            coordinates: vec![9],
        },
    )
    .validate(&model)
    .unwrap_err();
    assert!(matches!(e, Error::OutOfRange { .. }), "{e:?}");
    assert!(
        e.to_string().contains("coordinate index 9 is out of range"),
        "{e}"
    );
    let tasks = vec![Task::new(
        "a",
        TaskKind::Joint {
            coordinates: vec![0],
        },
    )];
    let e = Stack::new(&model, tasks.clone(), vec![vec![0, 4]]).unwrap_err();
    assert!(matches!(e, Error::OutOfRange { .. }), "{e:?}");
    let stack = Stack::sequential(&model, tasks).unwrap();
    let other = Stack::sequential(
        &model,
        vec![Task::new(
            "b",
            TaskKind::Joint {
                coordinates: vec![0, 1],
            },
        )],
    )
    .unwrap();
    let mut wrong = other.state(&model);
    let e = stack
        .evaluate(&model, &mut Data::new(&model), &mut wrong, &[0.0; 6], None)
        .unwrap_err();
    assert!(matches!(e, Error::WorkspaceMismatch { .. }), "{e:?}");
    assert!(e.to_string().contains("stack.state(&model)"), "{e}");
    let e = wrong
        .set_target(3, &stack.tasks()[0].kind, &[0.0])
        .unwrap_err();
    assert!(matches!(e, Error::OutOfRange { .. }), "{e:?}");
    let bad = IkSettings {
        tolerance: -1.0,
        ..IkSettings::default()
    };
    let e = bad.validate().unwrap_err();
    assert!(matches!(e, Error::OutOfRange { .. }) && e.to_string().contains("IK setting"));
}
