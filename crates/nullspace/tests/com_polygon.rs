//! Issue 12 §3: the CoM-inside-a-support-polygon inequality task (`type = "com_polygon"`):
//! the polygon's validation, its rows against finite differences, and a humanoid-ish tree
//! that keeps its CoM over its foot while its hand reaches out (HQP in CLIK).

use crate::common::data_path;
use crate::inequality_tasks::task_rows;
use nullspace::io::scenario;
use nullspace::redundancy::hqp_tasks::{ComPolygonTask, InequalityKind};
use nullspace::rng::SplitMix64;
use nullspace::tasks::inequality::SupportPolygon;
use nullspace::{Data, Model, kinematics};

const FOOT: [[f64; 2]; 4] = [[-0.08, -0.07], [0.14, -0.07], [0.14, 0.07], [-0.08, 0.07]];

fn humanoid() -> Model {
    nullspace::io::load_model(data_path("com_polygon/humanoid.toml").to_str().unwrap()).unwrap()
}

fn reach(edit: impl FnOnce(&mut scenario::ScenarioFile)) -> scenario::Scenario {
    let path = data_path("com_polygon/reach.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut file = scenario::parse(&text, "reach.toml").unwrap();
    edit(&mut file);
    scenario::build(file, "reach.toml", Some(&data_path("com_polygon")), &[]).unwrap()
}

fn com_xy(model: &Model, data: &mut Data, q: &[f64]) -> [f64; 2] {
    kinematics::forward_kinematics(model, data, q).unwrap();
    let c = kinematics::center_of_mass(model, data).unwrap();
    [c[0], c[1]]
}

#[test]
fn the_polygon_is_validated_naming_the_task() {
    let bad: [(&[[f64; 2]], &str); 6] = [
        (&[[0.0, 0.0], [1.0, 0.0]], "at least 3"),
        (
            &[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            "coincide",
        ),
        (
            &[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]],
            "on a line",
        ),
        (
            &[[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [0.5, 1.0]],
            "not convex",
        ),
        (&[[0.0, 0.0], [1.0, 0.0], [f64::NAN, 1.0]], "not finite"),
        // a pentagram: turns one way only, but winds twice
        (
            &[
                [0.0, 1.0],
                [0.588, -0.809],
                [-0.951, 0.309],
                [0.951, 0.309],
                [-0.588, -0.809],
            ],
            "more than once",
        ),
    ];
    for (v, why) in bad {
        let e = SupportPolygon::new(v, "task 'balance' vertices")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("task 'balance' vertices") && e.contains(why),
            "{v:?}: {e}"
        );
    }
    // both orientations: the same edges, outward normals, inside is inside
    let ccw = SupportPolygon::new(&FOOT, "foot").unwrap();
    let mut rev = FOOT;
    rev.reverse();
    let cw = SupportPolygon::new(&rev, "foot").unwrap();
    for p in [
        [0.0, 0.0],
        [0.13, 0.06],
        [0.15, 0.0],
        [0.0, -0.08],
        [-0.2, 0.3],
    ] {
        assert_eq!(ccw.contains(p), cw.contains(p), "{p:?}");
        assert!((ccw.violation(p) - cw.violation(p)).abs() < 1e-15);
    }
    assert!((ccw.violation([0.2, 0.0]) - 0.06).abs() < 1e-12);
    assert!((ccw.violation([0.0, 0.0]) + 0.07).abs() < 1e-12);
    // every normal points away from the centroid
    for (a, b) in ccw.normals.iter().zip(&ccw.offsets) {
        assert!(a[0] * 0.03 + a[1] * 0.0 < *b);
        assert!((a[0].hypot(a[1]) - 1.0).abs() < 1e-15);
    }
}

#[test]
fn the_rows_match_finite_differences_of_the_com() {
    let model = humanoid();
    let mut data = Data::new(&model);
    let poly = SupportPolygon::new(&FOOT, "foot").unwrap();
    let (n, m) = (model.nv(), poly.edges());
    let mut rng = SplitMix64::new(31);
    let kind = || {
        InequalityKind::ComPolygon(ComPolygonTask {
            polygon: poly.clone(),
        })
    };
    for _ in 0..20 {
        let q: Vec<f64> = (0..n).map(|_| rng.uniform(-0.8, 0.8)).collect();
        let (jac, out) = task_rows(&model, &mut data, &q, kind(), 7.0).unwrap();
        assert_eq!((jac.len(), out.len()), (m * n, m));
        let c = com_xy(&model, &mut data, &q);
        for i in 0..m {
            let (a, b) = (poly.normals[i], poly.offsets[i]);
            let f = |c: [f64; 2]| a[0] * c[0] + a[1] * c[1];
            assert!((out[i].value - f(c)).abs() < 1e-12);
            assert!((out[i].hi - 7.0 * (b - f(c))).abs() < 1e-12);
            assert_eq!(out[i].lo, f64::NEG_INFINITY);
            for k in 0..n {
                let h = 1e-6;
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                let fd = (f(com_xy(&model, &mut data, &qp)) - f(com_xy(&model, &mut data, &qm)))
                    / (2.0 * h);
                assert!(
                    (jac[i * n + k] - fd).abs() < 1e-7,
                    "edge {i} joint {k}: {} vs {fd}",
                    jac[i * n + k]
                );
            }
        }
    }
    // a bad gain is refused
    assert!(task_rows(&model, &mut data, &vec![0.0; n], kind(), 0.0).is_err());
}

#[test]
fn the_com_stays_over_the_foot_while_the_hand_reaches_out() {
    let sc = reach(|_| {});
    let run = nullspace::io::run::clik_scenario(&sc).unwrap();
    assert_eq!(run.solver, "hqp");
    let model = &sc.model;
    let mut data = Data::new(model);
    let poly = SupportPolygon::new(&FOOT, "foot").unwrap();
    let hand = model.frame_id("r_hand").unwrap();
    let target = [0.8, -0.22, 1.1];
    let dist = |data: &mut Data, q: &[f64]| {
        kinematics::forward_kinematics(model, data, q).unwrap();
        let p = kinematics::frame_placement(model, data, hand)
            .unwrap()
            .translation;
        ((p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2) + (p[2] - target[2]).powi(2))
            .sqrt()
    };
    let worst = run
        .samples
        .iter()
        .map(|s| poly.violation(com_xy(model, &mut data, &s.q)))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(worst <= 1e-4, "the CoM left the foot by {worst} m");
    // it pressed against an edge (the row bound), and the hand still got there (the other
    // joints lean the body back)
    assert!(worst > -0.01, "the polygon never mattered ({worst})");
    let (first, last) = (&run.samples[0], run.samples.last().unwrap());
    let (d0, d1) = (dist(&mut data, &first.q), dist(&mut data, &last.q));
    assert!(
        d1 < 0.01 && d0 > 0.5,
        "the hand did not reach out: {d0} → {d1}"
    );
    assert!(run.samples.iter().all(|s| s.slacks[0] < 1e-9));
    // without the polygon the same reach tips the CoM well past the toes
    let free = reach(|f| {
        f.tasks.retain(|t| t.name != "balance");
        f.stack.as_mut().unwrap().levels = vec![vec!["hand".into()], vec!["posture".into()]];
    });
    let free_run = nullspace::io::run::clik_scenario(&free).unwrap();
    let free_worst = free_run
        .samples
        .iter()
        .map(|s| poly.violation(com_xy(model, &mut data, &s.q)))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        free_worst > 0.02,
        "without the task the CoM stays inside ({free_worst})"
    );
}

#[test]
fn scenario_errors_name_the_task_and_key() {
    let path = data_path("com_polygon/reach.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let base = data_path("com_polygon");
    let cases = [
        (
            "vertices = [[-0.08, -0.07], [0.14, -0.07], [0.14, 0.07], [-0.08, 0.07]]",
            "vertices = [[0, 0], [1, 0]]",
            "task 'balance' vertices",
        ),
        (
            "vertices = [[-0.08, -0.07], [0.14, -0.07], [0.14, 0.07], [-0.08, 0.07]]",
            "vertices = [[0, 0], [2, 1], [0, 2], [0.5, 1]]",
            "not convex",
        ),
        (
            "vertices = [[-0.08, -0.07], [0.14, -0.07], [0.14, 0.07], [-0.08, 0.07]]",
            "margin = 0.1",
            "task 'balance' margin",
        ),
        (
            "vertices = [[-0.08, -0.07], [0.14, -0.07], [0.14, 0.07], [-0.08, 0.07]]",
            "",
            "task 'balance' vertices",
        ),
    ];
    for (from, to, want) in cases {
        let edited = text.replace(from, to);
        let e = scenario::parse(&edited, "reach.toml")
            .and_then(|f| scenario::build(f, "reach.toml", Some(&base), &[]))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(want), "{to:?}: {e}");
    }
    // vertices on another task type are refused
    let edited = text.replace(
        "type = \"position\"\nframe = \"r_hand\"",
        "type = \"position\"\nvertices = [[0, 0], [1, 0], [0, 1]]\nframe = \"r_hand\"",
    );
    let e = scenario::parse(&edited, "reach.toml")
        .and_then(|f| scenario::build(f, "reach.toml", Some(&base), &[]))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("task 'hand' vertices"), "{e}");
}
