//! The features of `nullspace::feature`: identities against finite differences on random
//! models with fixed seeds, and one feature used as a task, as a constraint and with bounds
//! giving the same rows.

use crate::common::random_tree;
use nalgebra::{DMatrix, Vector3};
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::feature::projected::{Projected, Selection};
use nullspace::feature::{
    CenterOfMassSpec, CoordinatesSpec, Feature, FeatureKind, FeatureSpec, FormulaSpec, FrameSpec,
    LinearSpec, PointSpec, RelativePositionSpec,
};
use nullspace::model::description::Scalar;
use nullspace::rng::SplitMix64;
use nullspace::tasks::inequality::BoundedRows;
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, Model, builtin, kinematics};

fn models() -> Vec<Model> {
    vec![
        random_tree(7, 11).build().unwrap(),
        random_tree(4, 12).build().unwrap(),
        builtin::load("ur5").unwrap(),
        builtin::load("planar3r-absolute").unwrap(),
    ]
}

fn random(rng: &mut SplitMix64, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| rng.uniform(-scale, scale)).collect()
}

fn v3(rng: &mut SplitMix64) -> [Scalar; 3] {
    [0, 1, 2].map(|_| Scalar::Number(rng.uniform(-0.3, 0.3)))
}

/// One spec of every kind on `model` (two frames picked at random).
fn every_spec(model: &Model, rng: &mut SplitMix64) -> Vec<FeatureSpec> {
    let frames = model.frames();
    let pick = |rng: &mut SplitMix64| frames[1 + rng.below(frames.len() - 1)].name.clone();
    let (a, b) = (pick(rng), pick(rng));
    let nq = model.nq();
    let q_names: Vec<String> = (1..=nq).map(|i| format!("q{i}")).collect();
    vec![
        FeatureSpec::Point(PointSpec {
            frame: a.clone(),
            point: Some(v3(rng)),
            components: None,
        }),
        FeatureSpec::Point(PointSpec {
            frame: b.clone(),
            point: Some(v3(rng)),
            components: Some("zx".into()),
        }),
        FeatureSpec::RelativePosition(RelativePositionSpec {
            frame: a.clone(),
            relative_to: b.clone(),
            point: Some(v3(rng)),
            relative_point: Some(v3(rng)),
            components: None,
        }),
        FeatureSpec::Orientation(FrameSpec { frame: a.clone() }),
        FeatureSpec::Pose(FrameSpec { frame: b }),
        FeatureSpec::Coordinates(CoordinatesSpec {
            coordinates: vec![nq - 1, 0],
        }),
        FeatureSpec::CenterOfMass(CenterOfMassSpec { components: None }),
        FeatureSpec::Linear(LinearSpec {
            matrix: vec![random(rng, nq, 1.0), random(rng, nq, 1.0)],
        }),
        FeatureSpec::Formula(FormulaSpec {
            expression: format!(
                "sin({})*{} + cos({})^2",
                q_names[0],
                q_names[nq - 1],
                q_names[nq / 2]
            ),
        }),
    ]
}

struct Eval {
    value: Vec<f64>,
    jacobian: DMatrix<f64>,
}

fn eval(model: &Model, data: &mut Data, f: &mut FeatureKind, q: &[f64]) -> Eval {
    kinematics::compute_joint_jacobians(model, data, q).unwrap();
    let m = f.dim();
    let mut value = vec![0.0; m];
    let mut jacobian = DMatrix::zeros(m, model.nv());
    f.value(model, data, q, &mut value).unwrap();
    f.jacobian(model, data, q, jacobian.view_mut((0, 0), (m, model.nv())))
        .unwrap();
    Eval { value, jacobian }
}

fn shifted(q: &[f64], d: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(d).map(|(a, b)| a + h * b).collect()
}

fn is_rotation(spec: &FeatureSpec) -> Option<usize> {
    match spec {
        FeatureSpec::Orientation(_) => Some(0),
        FeatureSpec::Pose(_) => Some(3),
        _ => None,
    }
}

/// The world rotation of a frame at q.
fn rotation(model: &Model, data: &mut Data, frame: &str, q: &[f64]) -> nalgebra::Matrix3<f64> {
    kinematics::forward_kinematics(model, data, q).unwrap();
    kinematics::frame_placement(model, data, model.frame_id(frame).unwrap())
        .unwrap()
        .rotation
}

#[test]
fn every_feature_jacobian_matches_finite_differences() {
    let mut rng = SplitMix64::new(1301);
    let h = 1e-6;
    for model in models() {
        let mut data = Data::new(&model);
        for spec in every_spec(&model, &mut rng) {
            let mut f = spec.build(&model, model.parameters(), "test").unwrap();
            let q = random(&mut rng, model.nq(), 1.5);
            let at = eval(&model, &mut data, &mut f, &q);
            for k in 0..model.nv() {
                let mut e = vec![0.0; model.nv()];
                e[k] = 1.0;
                let plus = eval(&model, &mut data, &mut f, &shifted(&q, &e, h));
                let minus = eval(&model, &mut data, &mut f, &shifted(&q, &e, -h));
                let mut fd: Vec<f64> = (0..f.dim())
                    .map(|r| (plus.value[r] - minus.value[r]) / (2.0 * h))
                    .collect();
                if let (
                    Some(o),
                    FeatureSpec::Orientation(FrameSpec { frame })
                    | FeatureSpec::Pose(FrameSpec { frame }),
                ) = (is_rotation(&spec), &spec)
                {
                    // J_ω maps q̇ to ω: compare with log(R(q + h e) R(q − h e)ᵀ) / 2h
                    let rp = rotation(&model, &mut data, frame, &shifted(&q, &e, h));
                    let rm = rotation(&model, &mut data, frame, &shifted(&q, &e, -h));
                    let w = nullspace::spatial::log_rotation(&(rp * rm.transpose())) / (2.0 * h);
                    fd[o..o + 3].copy_from_slice(w.as_slice());
                }
                for (r, d) in fd.iter().enumerate() {
                    let j = at.jacobian[(r, k)];
                    assert!(
                        (j - d).abs() < 1e-6 * (1.0 + d.abs()),
                        "{} {spec:?} row {r} col {k}: J = {j}, fd = {d}",
                        model.name()
                    );
                }
            }
        }
    }
}

#[test]
fn every_feature_drift_and_jacobian_rate_match_finite_differences_of_j() {
    let mut rng = SplitMix64::new(1302);
    let h = 1e-6;
    for model in models() {
        let mut data = Data::new(&model);
        for spec in every_spec(&model, &mut rng) {
            let mut f = spec.build(&model, model.parameters(), "test").unwrap();
            let (q, v) = (
                random(&mut rng, model.nq(), 1.5),
                random(&mut rng, model.nv(), 1.0),
            );
            let jdot = (eval(&model, &mut data, &mut f, &shifted(&q, &v, h)).jacobian
                - eval(&model, &mut data, &mut f, &shifted(&q, &v, -h)).jacobian)
                / (2.0 * h);
            let want = &jdot * nalgebra::DVector::from_column_slice(&v);
            kinematics::compute_jacobians_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
            let m = f.dim();
            let mut drift = vec![0.0; m];
            f.drift(&model, &data, &q, &v, &mut drift).unwrap();
            for r in 0..m {
                assert!(
                    (drift[r] - want[r]).abs() < 1e-5 * (1.0 + want[r].abs()),
                    "{} {spec:?} row {r}: J̇q̇ = {}, fd = {}",
                    model.name(),
                    drift[r],
                    want[r]
                );
            }
            let mut rate = DMatrix::zeros(m, model.nv());
            match f.jacobian_rate(
                &model,
                &mut data,
                &q,
                &v,
                rate.view_mut((0, 0), (m, model.nv())),
            ) {
                Ok(()) => {
                    let worst = (&rate - &jdot).abs().max();
                    assert!(
                        worst < 1e-5 * (1.0 + jdot.abs().max()),
                        "{} {spec:?}: J̇ off by {worst}",
                        model.name()
                    );
                }
                Err(e) => assert!(
                    matches!(spec, FeatureSpec::CenterOfMass(_)),
                    "{spec:?}: {e}"
                ),
            }
        }
    }
}

#[test]
fn a_feature_as_task_as_constraint_and_with_bounds_gives_the_same_rows() {
    let mut rng = SplitMix64::new(1303);
    for model in models() {
        let mut data = Data::new(&model);
        for spec in every_spec(&model, &mut rng)
            .into_iter()
            .filter(FeatureSpec::is_vector)
        {
            let m = spec.dim();
            let (q, v) = (
                random(&mut rng, model.nq(), 1.5),
                random(&mut rng, model.nv(), 1.0),
            );
            let target = random(&mut rng, m, 1.0);
            let task = Task::new("t", TaskKind::Feature(spec.clone())).with_target(target.clone());
            let stack = Stack::sequential(&model, vec![task]).unwrap();
            let mut state = stack.state(&model);
            stack
                .evaluate(&model, &mut data, &mut state, &q, Some(&v))
                .unwrap();
            let held = ConstraintKind::Feature {
                feature: spec.clone(),
                reference: target.clone(),
            };
            let mut set = ConstraintSet::new(&model, vec![Constraint::new("c", held)]).unwrap();
            set.evaluate(&model, &mut data, &q, &v).unwrap();
            assert_eq!(set.dim(), m);
            assert_eq!(set.jacobian(), &state.jacobians[0], "{spec:?}: A = J");
            assert_eq!(set.adot_qdot(), &state.drifts[0][..], "{spec:?}: Ȧq̇ = J̇q̇");
            for r in 0..m {
                // h = f − reference = −e
                assert_eq!(set.h()[r], -state.errors[0][r], "{spec:?} row {r}");
            }
            let mut rows =
                BoundedRows::new(&model, spec.build(&model, model.parameters(), "b").unwrap());
            kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
            let (lower, upper) = (vec![f64::NEG_INFINITY; m], target.clone());
            rows.evaluate(&model, &mut data, &q, &lower, &upper, 2.0)
                .unwrap();
            for r in 0..m {
                let (a, b) = rows.row(r).unwrap();
                assert_eq!(
                    a,
                    state.jacobians[0]
                        .row(r)
                        .iter()
                        .copied()
                        .collect::<Vec<_>>()
                        .as_slice()
                );
                assert_eq!(b.lo, f64::NEG_INFINITY);
                assert!(
                    (b.hi - 2.0 * state.errors[0][r]).abs() < 1e-12,
                    "K (f_max − f) = K e"
                );
            }
        }
    }
}

#[test]
fn the_task_kinds_and_their_feature_specs_agree() {
    // the legacy task kinds (evaluated through their features) and the generic spec rows
    let model = builtin::load("ur5").unwrap();
    let tool = model.frame_id("tool0").unwrap();
    let point = Vector3::new(0.1, -0.05, 0.2);
    let legacy = Task::new(
        "p",
        TaskKind::Position {
            frame: tool,
            point,
            components: vec![2, 0],
        },
    );
    let spec = FeatureSpec::Point(PointSpec {
        frame: "tool0".into(),
        point: Some([0.1, -0.05, 0.2].map(Scalar::Number)),
        components: Some("zx".into()),
    });
    let generic = Task::new("g", TaskKind::Feature(spec));
    let stack = Stack::new(&model, vec![legacy, generic], vec![vec![0, 1]]).unwrap();
    let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    let q = [0.3, -1.1, 1.4, 0.2, -0.6, 0.8];
    stack
        .evaluate(
            &model,
            &mut data,
            &mut state,
            &q,
            Some(&[0.5, 0.1, -0.3, 0.7, 0.2, -0.4]),
        )
        .unwrap();
    assert_eq!(state.values[0], state.values[1]);
    assert_eq!(state.jacobians[0], state.jacobians[1]);
    assert_eq!(state.drifts[0], state.drifts[1]);
    // and a point-at constraint has the Jacobian of the position task
    let at = ConstraintKind::PointAtPosition {
        frame: "tool0".into(),
        point,
        position: Vector3::zeros(),
    };
    let mut set = ConstraintSet::new(&model, vec![Constraint::new("at", at)]).unwrap();
    set.evaluate(&model, &mut data, &q, &[0.0; 6]).unwrap();
    for (r, c) in [(0, 2), (1, 0)] {
        for k in 0..6 {
            assert!((state.jacobians[0][(r, k)] - set.jacobian()[(c, k)]).abs() < 1e-12);
        }
    }
}

#[test]
fn projections_select_rows_and_directions() {
    let model = builtin::load("planar3r-absolute").unwrap();
    let ee = model.frame_id("ee").unwrap();
    let point = || {
        FeatureKind::Point(nullspace::feature::point::Point::new(
            &model,
            ee,
            Vector3::zeros(),
        ))
    };
    let d = Vector3::new(1.0, 1.0, 0.0).normalize();
    let mut on = Projected::new(
        &model,
        point(),
        Selection::Directions {
            directions: vec![d],
            origin: Vector3::x(),
        },
    );
    let mut xy = Projected::new(&model, point(), Selection::Rows(vec![1, 0]));
    let mut data = Data::new(&model);
    let q = [0.4, -0.3, 0.9];
    kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
    let (mut a, mut b) = ([0.0], [0.0; 2]);
    on.value(&model, &data, &q, &mut a).unwrap();
    xy.value(&model, &data, &q, &mut b).unwrap();
    assert!((a[0] - d.dot(&(Vector3::new(b[1], b[0], 0.0) - Vector3::x()))).abs() < 1e-14);
    assert_eq!(on.dim() + xy.dim(), 3);
}

#[test]
fn feature_specs_refuse_unknown_fields_and_bad_input() {
    let t: toml::Table =
        toml::from_str("frame = \"ee\"\nrelative_to = \"base\"\nreltive_point = [0, 0, 0]")
            .unwrap();
    let err = FeatureSpec::deserialize_kind("relative_position", toml::Value::Table(t))
        .unwrap()
        .unwrap_err()
        .to_string();
    assert!(err.contains("reltive_point"), "{err}");
    let model = builtin::load("planar3r-absolute").unwrap();
    let bad = FeatureSpec::RelativePosition(RelativePositionSpec {
        components: Some("xw".into()),
        ..RelativePositionSpec::new("ee", "ee")
    });
    let err = bad
        .build(&model, model.parameters(), "task 'r'")
        .unwrap_err()
        .to_string();
    assert!(err.contains("task 'r' components"), "{err}");
    let unknown = FeatureSpec::RelativePosition(RelativePositionSpec::new("ee", "nowhere"));
    assert!(
        unknown
            .build(&model, model.parameters(), "task 'r'")
            .unwrap_err()
            .to_string()
            .contains("nowhere")
    );
    let held = ConstraintKind::Feature {
        feature: FeatureSpec::Pose(FrameSpec { frame: "ee".into() }),
        reference: vec![0.0; 6],
    };
    let err = ConstraintSet::new(&model, vec![Constraint::new("w", held)])
        .unwrap_err()
        .to_string();
    assert!(err.contains("weld"), "{err}");
}

/// A relative-position task and constraint derived in closed form, and checked by `derive`
/// against the numeric features at random states (the check fails the derivation).
#[test]
fn derive_gives_the_relative_position_in_closed_form() {
    let text = r#"
format = "nullspace-scenario"
version = 1
name = "rel"
model = "builtin:planar3r-absolute"
[[tasks]]
name = "tip_from_link1"
type = "relative_position"
frame = "ee"
relative_to = "link1"
components = "xy"
[[constraints]]
name = "loop"
type = "relative_position"
frame = "ee"
relative_to = "link1"
components = "x"
reference = [0.5]
"#;
    let file = nullspace::io::scenario::parse(text, "rel.toml").unwrap();
    let scenario = nullspace::io::scenario::build(file, "rel.toml", None, &[]).unwrap();
    let d = nullspace::symbolic::derive::Derivation::new(
        &nullspace::io::derive_input::from_scenario(&scenario),
        &Default::default(),
    )
    .unwrap();
    let j = d.quantity("J1").expect("the task's Jacobian");
    assert_eq!((j.value.numerator.rows, j.value.numerator.cols), (2, 3));
    let h = d.quantity("h").expect("the constraint");
    assert_eq!(h.value.numerator.rows, 1);
    assert!(d.quantity("A").is_some());
    for name in ["J1", "h", "A", "Ȧ"] {
        let c = d.quantity(name).unwrap().check;
        assert!(
            c.is_some_and(|e| e < 1e-9),
            "{name} checked against the numeric feature: {c:?}"
        );
    }
}
