//! Issue 13 §3 finished: every constraint kind and every inequality row is a feature.
//! A constraint built the old way equals the same quantity built from its feature spec; the
//! new features (relative pose of a weld, distance) match finite differences; joint-value,
//! linear and formula constraints hold on a floating base (Solo12), with A over the nv
//! velocities and Ȧv checked by finite differences on the manifold.

use crate::common::{assert_close, data_path, random_tree};
use nalgebra::{DMatrix, Vector3};
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::feature::distance::Distance;
use nullspace::feature::point::Point;
use nullspace::feature::{
    CoordinatesSpec, Feature, FeatureSpec, FormulaSpec, LinearSpec, PointSpec, RelativePositionSpec,
};
use nullspace::io::run::simulate;
use nullspace::io::scenario;
use nullspace::model::description::Scalar;
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, io, kinematics};

fn solo12() -> Model {
    let path = data_path("joints/solo12.urdf");
    let loaded = io::load_description(path.to_str().unwrap()).unwrap();
    loaded.description.clone().floating_root().build().unwrap()
}

fn numbers(v: [f64; 3]) -> Option<[Scalar; 3]> {
    Some(v.map(Scalar::Number))
}

/// `q ⊕ t v`.
fn step(model: &Model, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let dv: Vec<f64> = v.iter().map(|x| x * t).collect();
    let mut out = vec![0.0; model.nq()];
    model.integrate(q, &dv, &mut out).unwrap();
    out
}

/// h, A, Ȧv of a set at (q, v).
fn evaluate(
    model: &Model,
    set: &mut ConstraintSet,
    q: &[f64],
    v: &[f64],
) -> (Vec<f64>, DMatrix<f64>, Vec<f64>) {
    let mut data = Data::new(model);
    set.evaluate(model, &mut data, q, v).unwrap();
    (
        set.h().to_vec(),
        set.jacobian().clone(),
        set.adot_qdot().to_vec(),
    )
}

/// A and Ȧv against finite differences on the manifold: column k of A is
/// `(h(q ⊕ ε e_k) − h(q ⊖ ε e_k)) / 2ε`, and Ȧv is `(A(q ⊕ ε v) v − A(q ⊖ ε v) v) / 2ε`.
fn check_by_finite_differences(model: &Model, set: &mut ConstraintSet, q: &[f64], v: &[f64]) {
    let (_, a, adot_v) = evaluate(model, set, q, v);
    let eps = 1e-6;
    for k in 0..model.nv() {
        let mut e = vec![0.0; model.nv()];
        e[k] = 1.0;
        let (hp, _, _) = evaluate(model, set, &step(model, q, &e, eps), v);
        let (hm, _, _) = evaluate(model, set, &step(model, q, &e, -eps), v);
        let fd: Vec<f64> = hp
            .iter()
            .zip(&hm)
            .map(|(p, m)| (p - m) / (2.0 * eps))
            .collect();
        let col: Vec<f64> = a.column(k).iter().copied().collect();
        assert_close(&format!("A column {k}"), &col, &fd, 1e-7);
    }
    let mut av = |q: &[f64]| {
        let (_, a, _) = evaluate(model, set, q, v);
        (0..a.nrows())
            .map(|i| (0..v.len()).map(|k| a[(i, k)] * v[k]).sum::<f64>())
            .collect::<Vec<f64>>()
    };
    let (p, m) = (av(&step(model, q, v, eps)), av(&step(model, q, v, -eps)));
    let fd: Vec<f64> = p
        .iter()
        .zip(&m)
        .map(|(p, m)| (p - m) / (2.0 * eps))
        .collect();
    assert_close("Ȧv", &adot_v, &fd, 1e-6);
}

#[test]
fn old_constraint_kinds_equal_their_feature_specs_on_random_trees() {
    for seed in 0..4 {
        let model = random_tree(7, 100 + seed).build().unwrap();
        let mut rng = SplitMix64::new(seed);
        let q = model.random_configuration(&mut rng);
        let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let frames: Vec<String> = model.frames().iter().map(|f| f.name.clone()).collect();
        let (fa, fb) = (&frames[frames.len() - 1], &frames[frames.len() / 2]);
        let (pa, pb) = ([0.1, -0.05, 0.2], [-0.03, 0.07, 0.01]);
        let position = [0.3, -0.2, 0.5];
        let coefficients: Vec<f64> = (0..model.nq()).map(|k| 0.5 - 0.2 * k as f64).collect();
        let old = vec![
            ConstraintKind::PointAtPosition {
                frame: fa.clone(),
                point: Vector3::from(pa),
                position: Vector3::from(position),
            },
            ConstraintKind::PointToPoint {
                frame_a: fb.clone(),
                point_a: Vector3::from(pb),
                frame_b: fa.clone(),
                point_b: Vector3::from(pa),
                components: vec![0, 2],
            },
            ConstraintKind::JointValue {
                coordinate: 3,
                value: 0.4,
            },
            ConstraintKind::Linear {
                coefficients: coefficients.clone(),
                value: -0.3,
            },
            ConstraintKind::Formula {
                expression: "q2*cos(q1) - sin(q4*q3) - 0.1".into(),
            },
        ];
        let feature = |feature: FeatureSpec, reference: Vec<f64>| ConstraintKind::Feature {
            feature,
            reference,
        };
        let new = vec![
            feature(
                FeatureSpec::Point(PointSpec {
                    frame: fa.clone(),
                    point: numbers(pa),
                    components: None,
                }),
                position.to_vec(),
            ),
            feature(
                FeatureSpec::RelativePosition(RelativePositionSpec {
                    frame: fa.clone(),
                    relative_to: fb.clone(),
                    point: numbers(pa),
                    relative_point: numbers(pb),
                    components: Some("xz".into()),
                }),
                vec![0.0; 2],
            ),
            feature(
                FeatureSpec::Coordinates(CoordinatesSpec {
                    coordinates: vec![3],
                }),
                vec![0.4],
            ),
            feature(
                FeatureSpec::Linear(LinearSpec {
                    matrix: vec![coefficients.clone()],
                }),
                vec![-0.3],
            ),
            feature(
                FeatureSpec::Formula(FormulaSpec {
                    expression: "q2*cos(q1) - sin(q4*q3) - 0.1".into(),
                }),
                vec![0.0],
            ),
        ];
        for (i, (o, n)) in old.into_iter().zip(new).enumerate() {
            let mut so = ConstraintSet::new(&model, vec![Constraint::new("c", o)]).unwrap();
            let mut sn = ConstraintSet::new(&model, vec![Constraint::new("c", n)]).unwrap();
            let (ho, ao, go) = evaluate(&model, &mut so, &q, &v);
            let (hn, an, gn) = evaluate(&model, &mut sn, &q, &v);
            let what = format!("seed {seed} kind {i}");
            assert_close(&format!("{what} h"), &ho, &hn, 1e-12);
            assert!((&ao - &an).amax() < 1e-12, "{what} A: {ao} vs {an}");
            assert_close(&format!("{what} Ȧv"), &go, &gn, 1e-12);
            check_by_finite_differences(&model, &mut so, &q, &v);
        }
    }
}

#[test]
fn a_weld_is_a_relative_pose_with_exact_rates() {
    let model = random_tree(8, 7).build().unwrap();
    let mut rng = SplitMix64::new(11);
    let frames: Vec<String> = model.frames().iter().map(|f| f.name.clone()).collect();
    for _ in 0..3 {
        let q = model.random_configuration(&mut rng);
        let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let offset = nullspace::spatial::Transform {
            rotation: nullspace::spatial::rotation_from_rpy(0.3, -0.2, 0.5),
            translation: Vector3::new(0.1, 0.2, -0.1),
        };
        let weld = ConstraintKind::Weld {
            frame_a: frames[frames.len() / 3].clone(),
            frame_b: frames[frames.len() - 1].clone(),
            offset,
        };
        let mut set = ConstraintSet::new(&model, vec![Constraint::new("w", weld)]).unwrap();
        assert_eq!(
            set.row_labels(),
            ["w.x", "w.y", "w.z", "w.rx", "w.ry", "w.rz"]
        );
        check_by_finite_differences(&model, &mut set, &q, &v);
        // Ȧ v equals Ȧv
        let mut data = Data::new(&model);
        set.evaluate_with_adot(&model, &mut data, &q, &v).unwrap();
        let adot_v = set.adot() * nalgebra::DVector::from_column_slice(&v);
        assert_close("Ȧ v", adot_v.as_slice(), set.adot_qdot(), 1e-12);
    }
}

/// f, J and J̇ of a feature at (q, v), through the kinematics.
fn feature_at(
    model: &Model,
    f: &mut impl Feature,
    q: &[f64],
    v: &[f64],
) -> (Vec<f64>, DMatrix<f64>, Vec<f64>, DMatrix<f64>) {
    let mut data = Data::new(model);
    kinematics::compute_jacobians_velocities_and_drift(model, &mut data, q, v).unwrap();
    let (m, n) = (f.dim(), model.nv());
    let (mut value, mut jac, mut drift, mut rate) = (
        vec![0.0; m],
        DMatrix::zeros(m, n),
        vec![0.0; m],
        DMatrix::zeros(m, n),
    );
    f.value(model, &data, q, &mut value).unwrap();
    f.jacobian(model, &mut data, q, jac.view_mut((0, 0), (m, n)))
        .unwrap();
    f.drift(model, &data, q, v, &mut drift).unwrap();
    f.jacobian_rate(model, &mut data, q, v, rate.view_mut((0, 0), (m, n)))
        .unwrap();
    (value, jac, drift, rate)
}

#[test]
fn the_distance_feature_matches_finite_differences() {
    let model = nullspace::builtin::load("ur5").unwrap();
    let mut rng = SplitMix64::new(21);
    let p = |n: &str, x: [f64; 3]| Point::new(&model, model.frame_id(n).unwrap(), Vector3::from(x));
    for _ in 0..5 {
        let q: Vec<f64> = (0..6).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let v: Vec<f64> = (0..6).map(|_| rng.uniform(-1.0, 1.0)).collect();
        for mut d in [
            Distance::to_world_point(p("tool0", [0.02, 0.0, 0.05]), Vector3::new(0.3, 0.1, 0.2)),
            Distance::between(
                p("tool0", [0.0, 0.01, 0.03]),
                p("upper_arm_link", [0.1, 0.0, 0.0]),
            ),
        ] {
            let (f, j, drift, jdot) = feature_at(&model, &mut d, &q, &v);
            // f independently: the distance of the two points from the placements
            let mut data = Data::new(&model);
            kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
            let world = |pt: &Point| {
                kinematics::frame_placement(&model, &data, pt.frame)
                    .unwrap()
                    .transform_point(&pt.point)
            };
            let pb = d.b.as_ref().map_or(d.center, world);
            assert!((f[0] - (world(&d.a) - pb).norm()).abs() < 1e-12);
            let eps = 1e-6;
            let at = |t: f64, dir: &[f64], d: &mut Distance| {
                let qs: Vec<f64> = q.iter().zip(dir).map(|(a, b)| a + t * b).collect();
                feature_at(&model, d, &qs, &v)
            };
            for k in 0..6 {
                let mut e = vec![0.0; 6];
                e[k] = 1.0;
                let fd = (at(eps, &e, &mut d).0[0] - at(-eps, &e, &mut d).0[0]) / (2.0 * eps);
                assert!(
                    (fd - j[(0, k)]).abs() < 1e-7,
                    "J column {k}: {fd} vs {}",
                    j[(0, k)]
                );
            }
            // J̇ by finite differences along v, and J̇ q̇ = drift
            let (jp, jm) = (at(eps, &v, &mut d).1, at(-eps, &v, &mut d).1);
            let fd = (jp - jm) / (2.0 * eps);
            assert!((&fd - &jdot).amax() < 1e-6, "J̇: {fd} vs {jdot}");
            let jdot_v: f64 = (0..6).map(|k| jdot[(0, k)] * v[k]).sum();
            assert!(
                (jdot_v - drift[0]).abs() < 1e-12,
                "{jdot_v} vs {}",
                drift[0]
            );
        }
    }
}

#[test]
fn joint_value_linear_and_formula_constraints_hold_on_a_floating_base() {
    let model = solo12();
    assert_eq!((model.nq(), model.nv()), (19, 18));
    let names = model.coordinate_names();
    let knee = names.iter().position(|n| n == "FL_KFE").unwrap();
    let hip = names.iter().position(|n| n == "HR_HFE").unwrap();
    let mut rng = SplitMix64::new(4);
    let q = model.random_configuration(&mut rng);
    let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let mut coefficients = vec![0.0; model.nq()];
    (coefficients[knee], coefficients[hip]) = (1.0, -0.5);
    let kinds = vec![
        ConstraintKind::JointValue {
            coordinate: knee,
            value: 0.3,
        },
        ConstraintKind::Linear {
            coefficients,
            value: 0.1,
        },
        ConstraintKind::Formula {
            expression: "sin(FL_KFE) * HR_HFE^2 - 0.2".into(),
        },
    ];
    let constraints = kinds
        .into_iter()
        .enumerate()
        .map(|(i, k)| Constraint::new(format!("c{i}"), k))
        .collect();
    let mut set = ConstraintSet::new(&model, constraints).unwrap();
    let (h, a, _) = evaluate(&model, &mut set, &q, &v);
    assert_eq!(a.shape(), (3, 18));
    // h reads the coordinates; A's columns are their velocities (base 6, then one per joint)
    let (kv, hv) = (knee - 1, hip - 1);
    assert!((h[0] - (q[knee] - 0.3)).abs() < 1e-15);
    assert!((h[1] - (q[knee] - 0.5 * q[hip] - 0.1)).abs() < 1e-15);
    assert_eq!((a[(0, kv)], a[(1, kv)], a[(1, hv)]), (1.0, 1.0, -0.5));
    assert!((a[(2, hv)] - 2.0 * q[knee].sin() * q[hip]).abs() < 1e-12);
    check_by_finite_differences(&model, &mut set, &q, &v);
    // the entries of the free-flyer cannot be read as numbers: refused by name
    let refused = [
        ConstraintKind::JointValue {
            coordinate: 5,
            value: 0.0,
        },
        ConstraintKind::Linear {
            coefficients: (0..19).map(|k| if k == 2 { 1.0 } else { 0.0 }).collect(),
            value: 0.2,
        },
        ConstraintKind::Formula {
            expression: "q4 + FL_KFE".into(),
        },
    ];
    for k in refused {
        let e = ConstraintSet::new(&model, vec![Constraint::new("bad", k)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'bad'") && e.contains("free-flyer joint 'root_joint'"),
            "{e}"
        );
    }
}

#[test]
fn a_simulation_holds_a_floating_quadrupeds_knee_at_its_value() {
    let path = data_path("blocks/solo12_knee.toml");
    let knee_at = |sc: &scenario::Scenario| {
        let r = simulate(sc, &mut |_| {}).unwrap();
        let k = sc
            .model
            .coordinate_names()
            .iter()
            .position(|n| n == "FL_KFE")
            .unwrap();
        let start = r.samples[0].q[k];
        let moved = r
            .samples
            .iter()
            .map(|s| (s.q[k] - start).abs())
            .fold(0.0, f64::max);
        (r, start, moved)
    };
    let held = scenario::load(path.to_str().unwrap(), &[]).unwrap();
    let (r, start, moved) = knee_at(&held);
    assert!(
        (start - (-1.6 - 0.3)).abs() < 1e-9,
        "starts at −kfe − 2 crouch: {start}"
    );
    assert!(moved < 1e-6, "the knee moved by {moved}");
    assert!(r.summary.max_h < 1e-6, "max |h| {}", r.summary.max_h);
    assert_eq!(r.row_labels.first().map(String::as_str), Some("knee"));
    // the knee's constraint force is what holds it against the PD law
    assert!(r.samples.iter().any(|s| s.lambda[0].abs() > 0.1));
    // without it the PD law straightens the knee
    let mut free = held.clone();
    free.constraints.retain(|c| c.name != "knee");
    let (_, _, moved) = knee_at(&free);
    assert!(moved > 0.05, "free knee moved by {moved}");
}
