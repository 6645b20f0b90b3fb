//! Holonomic constraints: A against central differences of h, Ȧq̇ against d/dt (A q̇), for
//! every kind on random trees and the exam's robots; the exam's "end-effector on x = k"
//! against the reference; formulas against the equivalent geometric constraints; bad input.

use crate::common::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::rng::SplitMix64;
use nullspace::spatial::{Transform, skew};
use nullspace::{Data, Error, Model, builtin, kinematics};
use std::collections::BTreeMap;

struct Evaluated {
    h: Vec<f64>,
    a: DMatrix<f64>,
    drift: Vec<f64>,
}

fn evaluate(
    set: &mut ConstraintSet,
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
) -> Evaluated {
    set.evaluate(model, data, q, v).unwrap();
    Evaluated {
        h: set.h().to_vec(),
        a: set.jacobian().clone(),
        drift: set.adot_qdot().to_vec(),
    }
}

/// A against central differences of h, and Ȧq̇ against central differences of
/// A(q + s q̇) q̇ in s (the pattern of `identities.rs`).
fn check_derivatives(what: &str, model: &Model, set: &mut ConstraintSet, q: &[f64], v: &[f64]) {
    let mut data = Data::new(model);
    let at = evaluate(set, model, &mut data, q, v);
    let (m, nv) = (set.dim(), model.nv());
    let step = 1e-6;
    let mut fd = DMatrix::zeros(m, nv);
    for i in 0..nv {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[i] += step;
        qm[i] -= step;
        let hp = evaluate(set, model, &mut data, &qp, v).h;
        let hm = evaluate(set, model, &mut data, &qm, v).h;
        for r in 0..m {
            fd[(r, i)] = (hp[r] - hm[r]) / (2.0 * step);
        }
    }
    assert_mat_close(&format!("{what}: A vs FD of h"), &at.a, &fd, 1e-7);
    let along = |s: f64| -> Vec<f64> { q.iter().zip(v).map(|(a, b)| a + s * b).collect() };
    let vv = DVector::from_column_slice(v);
    let ap = evaluate(set, model, &mut data, &along(step), v).a;
    let am = evaluate(set, model, &mut data, &along(-step), v).a;
    let fd_drift = (&ap * &vv - &am * &vv) / (2.0 * step);
    assert_close(
        &format!("{what}: Ȧq̇ vs d/dt (A q̇)"),
        &at.drift,
        fd_drift.as_slice(),
        2e-6,
    );
    // the matrix Ȧ: against d/dt A, and Ȧ q̇ = Ȧq̇
    set.evaluate_with_adot(model, &mut data, q, v).unwrap();
    assert_mat_close(
        &format!("{what}: Ȧ vs d/dt A"),
        set.adot(),
        &((ap - am) / (2.0 * step)),
        2e-6,
    );
    let adot_v = set.adot() * &vv;
    assert_close(&format!("{what}: Ȧ q̇"), adot_v.as_slice(), &at.drift, 1e-11);
    assert_close(&format!("{what}: same h"), set.h(), &at.h, 0.0);
}

fn random_vector(rng: &mut SplitMix64, scale: f64) -> Vector3<f64> {
    Vector3::new(
        rng.uniform(-scale, scale),
        rng.uniform(-scale, scale),
        rng.uniform(-scale, scale),
    )
}

/// One constraint of every kind on `model`, on its last frame and a frame in the middle.
fn every_kind(model: &Model, rng: &mut SplitMix64) -> Vec<Constraint> {
    let frames = model.frames();
    let last = frames.last().unwrap().name.clone();
    let mid = frames[frames.len() / 2].name.clone();
    let n = model.nq();
    let coordinate_name = &model.coordinate_names()[n - 1];
    let mut p = || random_vector(rng, 0.5);
    let mut out = vec![
        Constraint::new(
            "line",
            ConstraintKind::PointOnLine {
                frame: last.clone(),
                point: p(),
                line_point: p(),
                direction: p(),
            },
        ),
        Constraint::new(
            "plane",
            ConstraintKind::PointOnPlane {
                frame: last.clone(),
                point: p(),
                plane_point: p(),
                normal: p(),
            },
        ),
        Constraint::new(
            "fixed",
            ConstraintKind::PointAtPosition {
                frame: mid.clone(),
                point: p(),
                position: p(),
            },
        ),
        Constraint::new(
            "x",
            ConstraintKind::PointCoordinate {
                frame: last.clone(),
                point: p(),
                component: 0,
                value: 0.3,
            },
        ),
        Constraint::new(
            "loop_xz",
            ConstraintKind::PointToPoint {
                frame_a: mid.clone(),
                point_a: p(),
                frame_b: last.clone(),
                point_b: p(),
                components: vec![2, 0],
            },
        ),
        Constraint::new(
            "weld",
            ConstraintKind::Weld {
                frame_a: mid.clone(),
                frame_b: last.clone(),
                offset: Transform::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 1.1]),
            },
        ),
        Constraint::new(
            "joint",
            ConstraintKind::JointValue {
                coordinate: n - 1,
                value: 0.2,
            },
        ),
        Constraint::new(
            "coupling",
            ConstraintKind::Linear {
                coefficients: (0..n).map(|i| 0.5 - 0.3 * i as f64).collect(),
                value: 0.25,
            },
        ),
        Constraint::new(
            "formula",
            ConstraintKind::Formula {
                expression: format!(
                    "sin(q1)*q{n}^2 - exp(q1/4)/(2 + cos({coordinate_name})) \
                     + atan2(q{n}, 3 + sqrt(1 + q1^2)) - k"
                ),
            },
        ),
    ];
    // a second formula over every coordinate
    let sum: Vec<String> = (1..=n)
        .map(|i| format!("{}*q{i}", 0.1 * i as f64))
        .collect();
    out.push(Constraint::new(
        "formula_all",
        ConstraintKind::Formula {
            expression: format!("cos({})*q1 - ln(2 + q{n}^2)", sum.join(" + ")),
        },
    ));
    out
}

fn test_models() -> Vec<Model> {
    vec![
        random_tree(8, 1).build().unwrap(),
        random_tree(10, 2).build().unwrap(),
        random_tree(3, 3).build().unwrap(),
        random_tree(2, 6).build().unwrap(),
        builtin::load("rp-line").unwrap(),
        builtin::load("planar3r-absolute").unwrap(),
    ]
}

#[test]
fn every_kind_matches_finite_differences() {
    let mut rng = SplitMix64::new(2013);
    let parameters: BTreeMap<String, f64> = [("k".to_string(), 0.7)].into_iter().collect();
    for model in test_models() {
        let constraints = every_kind(&model, &mut rng);
        let mut set = ConstraintSet::with_parameters(&model, constraints, &parameters).unwrap();
        assert_eq!(set.dim(), 2 + 1 + 3 + 1 + 2 + 6 + 1 + 1 + 1 + 1);
        for trial in 0..4 {
            let q = model.random_configuration(&mut rng);
            let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.5, 1.5)).collect();
            check_derivatives(
                &format!("{} state {trial}", model.name()),
                &model,
                &mut set,
                &q,
                &v,
            );
        }
    }
}

/// Each kind alone, so that a failure names it; and the values of h where they are known.
#[test]
fn each_kind_alone_and_its_value() {
    let model = random_tree(6, 11).build().unwrap();
    let mut rng = SplitMix64::new(5);
    let mut data = Data::new(&model);
    let q = model.random_configuration(&mut rng);
    let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let parameters: BTreeMap<String, f64> = [("k".to_string(), -0.4)].into_iter().collect();
    for c in every_kind(&model, &mut rng) {
        let mut set = ConstraintSet::with_parameters(&model, vec![c.clone()], &parameters).unwrap();
        check_derivatives(&c.name, &model, &mut set, &q, &v);
        // the point kinds: h from the placement directly
        kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
        let world = |frame: &str, point: &Vector3<f64>| {
            let f = model.frame_id(frame).unwrap();
            kinematics::frame_placement(&model, &data, f)
                .unwrap()
                .transform_point(point)
        };
        let want: Option<Vec<f64>> = match &c.kind {
            ConstraintKind::PointOnPlane {
                frame,
                point,
                plane_point,
                normal,
            } => Some(vec![
                normal.normalize().dot(&(world(frame, point) - plane_point)),
            ]),
            ConstraintKind::PointAtPosition {
                frame,
                point,
                position,
            } => Some((world(frame, point) - position).as_slice().to_vec()),
            ConstraintKind::PointToPoint {
                frame_a,
                point_a,
                frame_b,
                point_b,
                components,
            } => {
                let d = world(frame_b, point_b) - world(frame_a, point_a);
                Some(components.iter().map(|&k| d[k]).collect())
            }
            ConstraintKind::JointValue { coordinate, value } => Some(vec![q[*coordinate] - value]),
            _ => None,
        };
        let mut data2 = Data::new(&model);
        set.evaluate(&model, &mut data2, &q, &v).unwrap();
        if let Some(want) = want {
            assert_close(&format!("{} h", c.name), set.h(), &want, 1e-12);
        }
        if let ConstraintKind::PointOnLine {
            frame,
            point,
            line_point,
            direction,
        } = &c.kind
        {
            // |h| is the distance to the line
            let d = world(frame, point) - line_point;
            let u = direction.normalize();
            let dist = (d - u * u.dot(&d)).norm();
            let h = set.h();
            assert!((h[0].hypot(h[1]) - dist).abs() < 1e-12, "line distance");
        }
    }
}

/// A frame welded where it is: h = 0, and the orientation rows are then the relative
/// angular velocity in the axes of a (G = I).
#[test]
fn weld_at_its_own_placement_is_zero() {
    let model = random_tree(7, 21).build().unwrap();
    let mut rng = SplitMix64::new(8);
    let mut data = Data::new(&model);
    let q = model.random_configuration(&mut rng);
    let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
    let (fa, fb) = (model.frame_id("f2").unwrap(), model.frame_id("f7").unwrap());
    let pa = kinematics::frame_placement(&model, &data, fa).unwrap();
    let pb = kinematics::frame_placement(&model, &data, fb).unwrap();
    let offset = pa.inverse().compose(&pb);
    let c = Constraint::new(
        "grasp",
        ConstraintKind::Weld {
            frame_a: "f2".into(),
            frame_b: "f7".into(),
            offset,
        },
    );
    let mut set = ConstraintSet::new(&model, vec![c]).unwrap();
    set.evaluate(&model, &mut data, &q, &v).unwrap();
    assert_close("welded h", set.h(), &[0.0; 6], 1e-12);
    assert_eq!(
        set.row_labels(),
        [
            "grasp.x", "grasp.y", "grasp.z", "grasp.rx", "grasp.ry", "grasp.rz"
        ]
    );
    kinematics::compute_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
    let (_, wa) = kinematics::frame_velocity(&model, &data, fa).unwrap();
    let (_, wb) = kinematics::frame_velocity(&model, &data, fb).unwrap();
    let w = pa.rotation.transpose() * (wb - wa);
    let av = set.jacobian() * DVector::from_column_slice(&v);
    assert_close(
        "orientation rows at the weld",
        &av.as_slice()[3..],
        w.as_slice(),
        1e-12,
    );
    check_derivatives("welded", &model, &mut set, &q, &v);
}

/// The identity behind the weld's orientation rows:
/// `[w]× M + Mᵀ [w]× = [(tr(M) I − M) w]×`, and so `d/dt vee((R − Rᵀ)/2) = ½(tr R I − R) w`
/// for `Ṙ = [w]× R`.
#[test]
fn orientation_rate_identity() {
    let mut rng = SplitMix64::new(3);
    for _ in 0..10 {
        let m = Matrix3::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let w = random_vector(&mut rng, 2.0);
        let lhs = skew(&w) * m + m.transpose() * skew(&w);
        let rhs = skew(&((Matrix3::identity() * m.trace() - m) * w));
        assert!((lhs - rhs).amax() < 1e-12, "{lhs} vs {rhs}");
    }
}

/// The exam's constraint, geometric and as the formula, against every state of every
/// parameter set of the reference.
#[test]
fn exam_end_effector_on_x_equals_k() {
    let fixture = fixture("seed_ex2_rp_constrained.json");
    let mut n_states = 0;
    for set_json in fixture["parameter_sets"].as_array().unwrap() {
        let params = &set_json["params"];
        let model = rp_line_with(params);
        let k = params["k"].as_f64().unwrap();
        assert_eq!(model.parameters()["k"], k);
        let geometric = Constraint::new(
            "ee_x",
            ConstraintKind::PointCoordinate {
                frame: "ee".into(),
                point: Vector3::zeros(),
                component: 0,
                value: k,
            },
        );
        let formula = Constraint::new(
            "ee_x",
            ConstraintKind::Formula {
                expression: "q2*cos(q1) - k".into(),
            },
        );
        let mut data = Data::new(&model);
        for c in [geometric, formula] {
            let mut set = ConstraintSet::new(&model, vec![c.clone()]).unwrap();
            for state in set_json["states"].as_array().unwrap() {
                let (q, v) = (vecf(&state["q"]), vecf(&state["qdot"]));
                let what = format!("{} {:?}", state["id"], c.kind);
                set.evaluate_with_adot(&model, &mut data, &q, &v).unwrap();
                assert_mat_close(
                    &format!("{what} Adot"),
                    set.adot(),
                    &matf(&state["Adot"]),
                    1e-12,
                );
                assert_close(
                    &format!("{what} h"),
                    set.h(),
                    &[state["h"].as_f64().unwrap()],
                    1e-12,
                );
                assert_mat_close(
                    &format!("{what} A"),
                    set.jacobian(),
                    &matf(&state["A"]),
                    1e-12,
                );
                assert_close(
                    &format!("{what} Adot_qdot"),
                    set.adot_qdot(),
                    &[state["Adot_qdot"].as_f64().unwrap()],
                    1e-12,
                );
                // and Ȧq̇ is the reference's Ȧ times q̇
                let adot = matf(&state["Adot"]) * DVector::from_column_slice(&v);
                assert_close(
                    &format!("{what} Adot·qdot"),
                    set.adot_qdot(),
                    adot.as_slice(),
                    1e-12,
                );
                n_states += 1;
            }
        }
    }
    assert_eq!(n_states, 2 * 3 * 31);
}

fn random_state(model: &Model, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>) {
    let q = model.random_configuration(rng);
    let v = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
    (q, v)
}

/// Pairs of (geometric or linear, formula) constraints that are the same function of q.
#[test]
fn formulas_equal_their_geometric_counterparts() {
    let rp = builtin::load("rp-line").unwrap();
    let p3 = builtin::load("planar3r-absolute").unwrap();
    let coordinate = |frame: &str, component: usize, value: f64| ConstraintKind::PointCoordinate {
        frame: frame.into(),
        point: Vector3::zeros(),
        component,
        value,
    };
    let formula = |s: &str| ConstraintKind::Formula {
        expression: s.into(),
    };
    let cases: Vec<(&Model, ConstraintKind, ConstraintKind)> = vec![
        (
            &rp,
            coordinate("ee", 0, 0.8),
            formula("joint2*cos(joint1) - k"),
        ),
        (&rp, coordinate("ee", 1, -0.1), formula("q2*sin(q1) + 0.1")),
        // unit links, absolute angles: the tip is Σ (cos q_i, sin q_i)
        (
            &p3,
            coordinate("ee", 0, 0.5),
            formula("cos(q1) + cos(q2) + cos(q3) - 0.5"),
        ),
        (
            &p3,
            coordinate("ee", 1, 0.0),
            formula("sin(q1) + sin(q2) + sin(q3)"),
        ),
        (
            &p3,
            ConstraintKind::PointOnPlane {
                frame: "ee".into(),
                point: Vector3::zeros(),
                plane_point: Vector3::new(1.0, 0.0, 0.0),
                normal: Vector3::new(3.0, 4.0, 0.0),
            },
            formula("(3*(cos(q1) + cos(q2) + cos(q3) - 1) + 4*(sin(q1) + sin(q2) + sin(q3)))/5"),
        ),
        (
            &p3,
            ConstraintKind::JointValue {
                coordinate: 1,
                value: 0.3,
            },
            formula("q2 - 0.3"),
        ),
        (
            &p3,
            ConstraintKind::Linear {
                coefficients: vec![2.0, 0.0, -1.0],
                value: -0.5,
            },
            formula("2*q1 - q3 + 0.5"),
        ),
    ];
    let mut rng = SplitMix64::new(77);
    for (model, geometric, f) in cases {
        let mut data = Data::new(model);
        let mut g =
            ConstraintSet::new(model, vec![Constraint::new("g", geometric.clone())]).unwrap();
        let mut s = ConstraintSet::new(model, vec![Constraint::new("f", f)]).unwrap();
        for _ in 0..10 {
            let (q, v) = random_state(model, &mut rng);
            let a = evaluate(&mut g, model, &mut data, &q, &v);
            let b = evaluate(&mut s, model, &mut data, &q, &v);
            let what = format!("{geometric:?}");
            assert_close(&format!("{what} h"), &b.h, &a.h, 1e-12);
            assert_mat_close(&format!("{what} A"), &b.a, &a.a, 1e-12);
            assert_close(&format!("{what} Ȧq̇"), &b.drift, &a.drift, 1e-12);
        }
    }
}

/// A closed loop: two frames of two branches held together, with rows and labels in order.
#[test]
fn set_layout_rows_and_labels() {
    let model = builtin::load("planar3r-absolute").unwrap();
    let set = ConstraintSet::new(
        &model,
        vec![
            Constraint::new(
                "line",
                ConstraintKind::PointOnLine {
                    frame: "ee".into(),
                    point: Vector3::zeros(),
                    line_point: Vector3::zeros(),
                    direction: Vector3::new(1.0, 1.0, 0.0),
                },
            ),
            Constraint::new(
                "q2",
                ConstraintKind::JointValue {
                    coordinate: 1,
                    value: 0.0,
                },
            ),
            Constraint::new(
                "tip",
                ConstraintKind::PointToPoint {
                    frame_a: "base".into(),
                    point_a: Vector3::zeros(),
                    frame_b: "ee".into(),
                    point_b: Vector3::zeros(),
                    components: vec![1, 0],
                },
            ),
        ],
    )
    .unwrap();
    assert_eq!(set.dim(), 5);
    assert_eq!(set.nv(), 3);
    assert_eq!(
        set.row_labels(),
        ["line.1", "line.2", "q2", "tip.y", "tip.x"]
    );
    assert_eq!(set.rows(0), Some(0..2));
    assert_eq!(set.rows(2), Some(3..5));
    assert_eq!(set.rows(3), None);
    assert_eq!(set.jacobian().shape(), (5, 3));
    assert_eq!(set.constraints()[1].name, "q2");
}

fn build_err(model: &Model, kind: ConstraintKind) -> Error {
    ConstraintSet::new(model, vec![Constraint::new("c", kind)]).unwrap_err()
}

#[test]
fn bad_input_is_reported() {
    let model = builtin::load("rp-line").unwrap();
    let formula = |s: &str| ConstraintKind::Formula {
        expression: s.into(),
    };
    // unknown frame
    let e = build_err(
        &model,
        ConstraintKind::PointCoordinate {
            frame: "hand".into(),
            point: Vector3::zeros(),
            component: 0,
            value: 0.0,
        },
    );
    assert!(
        matches!(&e, Error::UnknownName { kind: "frame", name, known } if name == "hand" && known.contains(&"ee".to_string())),
        "{e}"
    );
    // unknown parameter, unknown variable: the known names are listed
    for (text, bad) in [("q2*cos(q1) - kk", "kk"), ("q3 + q1", "q3")] {
        let e = build_err(&model, formula(text));
        match &e {
            Error::UnknownName { name, known, .. } => {
                assert_eq!(name, bad);
                for k in ["q1", "q2", "joint1", "joint2", "k", "m2"] {
                    assert!(known.contains(&k.to_string()), "{e}");
                }
            }
            _ => panic!("{e}"),
        }
        assert!(e.to_string().contains("known: q1, q2"), "{e}");
    }
    // a syntax error gives its column
    let e = build_err(&model, formula("q2*cos(q1 - k"));
    match &e {
        Error::Parse { location, .. } => assert_eq!(location.column, Some(14), "{e}"),
        _ => panic!("{e}"),
    }
    let e = build_err(&model, formula("q2 ** 2"));
    assert!(
        matches!(&e, Error::Parse { location, .. } if location.column == Some(5)),
        "{e}"
    );
    assert!(e.to_string().contains("q2 ** 2"), "{e}");
    // a formula without coordinates (here: k − 1 after substitution) is a mistake
    let e = build_err(&model, formula("k - 1"));
    assert!(
        e.to_string().contains("does not depend on the coordinates"),
        "{e}"
    );
    // zero direction and normal
    let e = build_err(
        &model,
        ConstraintKind::PointOnLine {
            frame: "ee".into(),
            point: Vector3::zeros(),
            line_point: Vector3::zeros(),
            direction: Vector3::zeros(),
        },
    );
    assert!(e.to_string().contains("line direction is zero"), "{e}");
    let e = build_err(
        &model,
        ConstraintKind::PointOnPlane {
            frame: "ee".into(),
            point: Vector3::zeros(),
            plane_point: Vector3::zeros(),
            normal: Vector3::new(0.0, 1e-15, 0.0),
        },
    );
    assert!(e.to_string().contains("plane normal is zero"), "{e}");
    // coordinate index, coefficients, components, values
    let e = build_err(
        &model,
        ConstraintKind::JointValue {
            coordinate: 2,
            value: 0.0,
        },
    );
    assert!(e.to_string().contains("out of range (nq = 2"), "{e}");
    let e = build_err(
        &model,
        ConstraintKind::Linear {
            coefficients: vec![1.0, 2.0, 3.0],
            value: 0.0,
        },
    );
    assert!(
        matches!(
            e,
            Error::Dimension {
                expected: 2,
                got: 3,
                ..
            }
        ),
        "{e}"
    );
    let e = build_err(
        &model,
        ConstraintKind::PointToPoint {
            frame_a: "base".into(),
            point_a: Vector3::zeros(),
            frame_b: "ee".into(),
            point_b: Vector3::zeros(),
            components: vec![0, 3],
        },
    );
    assert!(e.to_string().contains("component 3"), "{e}");
    let e = build_err(
        &model,
        ConstraintKind::PointCoordinate {
            frame: "ee".into(),
            point: Vector3::zeros(),
            component: 0,
            value: f64::NAN,
        },
    );
    assert!(e.to_string().contains("not finite"), "{e}");
    let e = build_err(
        &model,
        ConstraintKind::Weld {
            frame_a: "base".into(),
            frame_b: "ee".into(),
            offset: Transform::new(Matrix3::identity() * 2.0, Vector3::zeros()),
        },
    );
    assert!(e.to_string().contains("not a rotation"), "{e}");
    // two constraints of one name
    let c = Constraint::new("same", formula("q1"));
    let e = ConstraintSet::new(&model, vec![c.clone(), c]).unwrap_err();
    assert!(e.to_string().contains("two constraints"), "{e}");
    // evaluation: sizes, another model, a formula out of its domain
    let mut set =
        ConstraintSet::new(&model, vec![Constraint::new("f", formula("sqrt(q1 - 10)"))]).unwrap();
    let mut data = Data::new(&model);
    assert!(matches!(
        set.evaluate(&model, &mut data, &[0.0], &[0.0, 0.0]),
        Err(Error::Dimension { .. })
    ));
    let e = set
        .evaluate(&model, &mut data, &[0.0, 1.0], &[0.0, 0.0])
        .unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    let other = builtin::load("planar3r-absolute").unwrap();
    let mut other_data = Data::new(&other);
    assert!(matches!(
        set.evaluate(&other, &mut other_data, &[0.0; 3], &[0.0; 3]),
        Err(Error::Dimension { .. })
    ));
}

/// A four-bar linkage as a tree (crank and coupler on one branch, rocker on the other)
/// closed by a point-to-point constraint: Newton's method with the exact A converges
/// quadratically to the closed configuration computed independently by intersecting circles.
#[test]
fn four_bar_linkage_closes() {
    use nullspace::model::description::{
        FrameDescription, JointDescription, JointType, LinkDescription,
    };
    let (ground, crank, coupler, rocker) = (1.2, 0.5, 1.0, 0.8);
    let revolute = |name: &str, parent: &str, child: &str, x: f64| {
        JointDescription::new(name, JointType::Continuous, parent, child)
            .origin([x, 0.0, 0.0], [0.0, 0.0, 0.0])
            .axis([0.0, 0.0, 1.0])
    };
    let model = nullspace::ModelDescription::new("four-bar")
        .link(LinkDescription::new("ground"))
        .link(LinkDescription::new("crank"))
        .link(LinkDescription::new("coupler"))
        .link(LinkDescription::new("rocker"))
        .joint(revolute("j_crank", "ground", "crank", 0.0))
        .joint(revolute("j_coupler", "crank", "coupler", crank))
        .joint(revolute("j_rocker", "ground", "rocker", ground))
        .frame(FrameDescription::new(
            "coupler_tip",
            "coupler",
            [coupler, 0.0, 0.0],
        ))
        .frame(FrameDescription::new(
            "rocker_tip",
            "rocker",
            [rocker, 0.0, 0.0],
        ))
        .build()
        .unwrap();
    assert_eq!(
        model.coordinate_names(),
        ["j_crank", "j_coupler", "j_rocker"]
    );
    let closure = Constraint::new(
        "loop",
        ConstraintKind::PointToPoint {
            frame_a: "rocker_tip".into(),
            point_a: Vector3::zeros(),
            frame_b: "coupler_tip".into(),
            point_b: Vector3::zeros(),
            components: vec![0, 1],
        },
    );
    let crank_angle = 0.6;
    let drive = Constraint::new(
        "drive",
        ConstraintKind::JointValue {
            coordinate: 0,
            value: crank_angle,
        },
    );
    // the closed configuration, independently: the joint B where the circles about the
    // crank tip A (radius coupler) and the rocker pivot D (radius rocker) meet, upper branch
    let a = nalgebra::Vector2::new(crank * f64::cos(crank_angle), crank * f64::sin(crank_angle));
    let d = nalgebra::Vector2::new(ground, 0.0);
    let ad = d - a;
    let dist = ad.norm();
    let along = (coupler * coupler - rocker * rocker + dist * dist) / (2.0 * dist);
    let across = (coupler * coupler - along * along).sqrt();
    let b = a + ad * (along / dist) + nalgebra::Vector2::new(-ad.y, ad.x) * (across / dist);
    let coupler_abs = (b.y - a.y).atan2(b.x - a.x);
    let want = [
        crank_angle,
        coupler_abs - crank_angle,
        (b.y - d.y).atan2(b.x - d.x),
    ];

    let mut set = ConstraintSet::new(&model, vec![closure.clone(), drive]).unwrap();
    let mut data = Data::new(&model);
    let mut q: Vec<f64> = want.iter().map(|x| x + 0.05).collect();
    let v = [0.0; 3];
    let mut residuals = Vec::new();
    for _ in 0..8 {
        set.evaluate(&model, &mut data, &q, &v).unwrap();
        let h = DVector::from_column_slice(set.h());
        residuals.push(h.norm());
        let step = set.jacobian().clone().lu().solve(&h).unwrap();
        for (qi, s) in q.iter_mut().zip(step.iter()) {
            *qi -= s;
        }
    }
    assert_close("closed configuration", &q, &want, 1e-12);
    // quadratic convergence: each residual at most ~ C × the previous squared
    for w in residuals.windows(2).filter(|w| w[0] > 1e-9) {
        assert!(w[1] <= 10.0 * w[0] * w[0], "not quadratic: {residuals:?}");
    }
    assert!(residuals[4] < 1e-12, "{residuals:?}");
    // one degree of freedom: the loop rows have rank 2, and a motion in their null space
    // keeps the loop closed to first order; the derivatives hold on the closed loop too
    let mut loop_only = ConstraintSet::new(&model, vec![closure]).unwrap();
    loop_only.evaluate(&model, &mut data, &q, &v).unwrap();
    let svd = loop_only.jacobian().clone().svd(false, true);
    assert!(svd.singular_values.min() > 1e-3);
    let vt = svd.v_t.unwrap();
    let row = |i: usize| Vector3::new(vt[(i, 0)], vt[(i, 1)], vt[(i, 2)]);
    let null = row(0).cross(&row(1));
    let qd = null.as_slice().to_vec();
    check_derivatives("four-bar", &model, &mut loop_only, &q, &qd);
    loop_only.evaluate(&model, &mut data, &q, &qd).unwrap();
    let aq = loop_only.jacobian() * DVector::from_column_slice(&qd);
    assert!(aq.amax() < 1e-12);
}

/// The set's A and Ȧq̇ feed the constrained solver as they are: with the reference's B and c,
/// the exam's q̈ and λ follow, by both methods.
#[test]
fn exam_dynamics_from_the_constraint_set() {
    use nullspace::constrained::ConstrainedSolver;
    let fixture = fixture("seed_ex2_rp_constrained.json");
    for set_json in fixture["parameter_sets"].as_array().unwrap() {
        let model = rp_line_with(&set_json["params"]);
        let c = Constraint::new(
            "ee_x",
            ConstraintKind::Formula {
                expression: "q2*cos(q1) - k".into(),
            },
        );
        let mut set = ConstraintSet::new(&model, vec![c]).unwrap();
        let mut solver = ConstrainedSolver::new(model.nv(), set.dim());
        let mut data = Data::new(&model);
        for state in set_json["states"].as_array().unwrap() {
            let (q, v, u) = (vecf(&state["q"]), vecf(&state["qdot"]), vecf(&state["u"]));
            let (b, nle) = (matf(&state["B"]), vecf(&state["c"]));
            set.evaluate(&model, &mut data, &q, &v).unwrap();
            let lambda = [state["lambda"].as_f64().unwrap()];
            let qdd = vecf(&state["qdd"]);
            solver
                .solve_kkt(&b, &nle, set.jacobian(), set.adot_qdot(), &u)
                .unwrap();
            assert_close("KKT qdd", solver.qdd(), &qdd, 1e-10);
            assert_close("KKT lambda", solver.lambda(), &lambda, 1e-10);
            solver
                .solve_projection(&b, &nle, set.jacobian(), set.adot_qdot(), &u)
                .unwrap();
            assert_close("projection qdd", solver.qdd(), &qdd, 1e-10);
        }
    }
}
