//! Issue 12 §3: inequality task rows from geometry (plane, distance, position bounds, joint
//! limit margins) against central finite differences of their values. (Since issue 13 §3
//! every kind is a feature with bounds: the rows come from
//! `InequalityTask::feature_and_bounds` and `BoundedRows`.)

use nalgebra::Vector3;
use nullspace::redundancy::hqp_tasks::{
    DistanceTask, InequalityKind, InequalityTask, JointLimitsTask, PlaneTask, PositionBoundsTask,
};
use nullspace::rng::SplitMix64;
use nullspace::tasks::inequality::{BoundedRows, RowBounds};
use nullspace::{Data, Model, builtin, kinematics};

/// The rows (row-major, nv columns) and bounds of an inequality task at q, or its error.
pub(crate) fn task_rows(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    kind: InequalityKind,
    gain: f64,
) -> nullspace::Result<(Vec<f64>, Vec<RowBounds>)> {
    let task = InequalityTask {
        name: "t".into(),
        kind,
        gain,
    };
    let (f, lower, upper) = task.feature_and_bounds(model)?;
    let mut rows = BoundedRows::new(model, f);
    kinematics::compute_joint_jacobians(model, data, q)?;
    rows.evaluate(model, data, q, &lower, &upper, gain)?;
    let (mut jac, mut bounds) = (Vec::new(), Vec::new());
    for r in 0..rows.rows() {
        let (a, b) = rows.row(r).unwrap();
        jac.extend_from_slice(a);
        bounds.push(b);
    }
    Ok((jac, bounds))
}

const H: f64 = 1e-6;

/// Row and bounds of one geometric inequality at q, for one of the three geometric kinds.
fn geometric_row(model: &Model, data: &mut Data, q: &[f64], kind: usize) -> (Vec<f64>, RowBounds) {
    let frame = model.frame_id("tool0").unwrap();
    let point = Vector3::new(0.02, -0.01, 0.05);
    let kind = match kind {
        0 => InequalityKind::Plane(PlaneTask {
            frame,
            point,
            normal: Vector3::new(0.3, -0.2, 1.0),
            offset: 0.1,
        }),
        _ => InequalityKind::Distance(DistanceTask {
            frame,
            point,
            center: Vector3::new(0.1, 0.2, 0.3),
            min: 0.25,
            max: if kind == 1 { f64::INFINITY } else { 0.6 },
        }),
    };
    let (row, b) = task_rows(model, data, q, kind, 4.0).unwrap();
    (row, b[0])
}

fn perturbed(q: &[f64], k: usize, h: f64) -> Vec<f64> {
    let mut q = q.to_vec();
    q[k] += h;
    q
}

#[test]
fn plane_and_distance_rows_match_finite_differences() {
    let model = builtin::load("ur5").unwrap();
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(5);
    for _ in 0..10 {
        let q: Vec<f64> = (0..model.nq()).map(|_| rng.uniform(-2.5, 2.5)).collect();
        for kind in 0..3 {
            let (row, b) = geometric_row(&model, &mut data, &q, kind);
            for k in 0..model.nv() {
                let up = geometric_row(&model, &mut data, &perturbed(&q, k, H), kind)
                    .1
                    .value;
                let down = geometric_row(&model, &mut data, &perturbed(&q, k, -H), kind)
                    .1
                    .value;
                let fd = (up - down) / (2.0 * H);
                assert!(
                    (fd - row[k]).abs() < 1e-7,
                    "kind {kind} column {k}: {fd} vs {}",
                    row[k]
                );
            }
            // the velocity damper: lo = K (min − f), hi = K (max − f) or +∞
            let (min, max) = if kind == 0 {
                (0.1, f64::INFINITY)
            } else {
                (0.25, if kind == 1 { f64::INFINITY } else { 0.6 })
            };
            assert!((b.lo - 4.0 * (min - b.value)).abs() < 1e-12);
            if max.is_finite() {
                assert!((b.hi - 4.0 * (max - b.value)).abs() < 1e-12);
            } else {
                assert_eq!(b.hi, f64::INFINITY);
            }
        }
    }
}

fn position(model: &Model, data: &mut Data, q: &[f64]) -> (Vec<f64>, Vec<RowBounds>) {
    let inf = f64::INFINITY;
    let kind = InequalityKind::PositionBounds(PositionBoundsTask {
        frame: model.frame_id("tool0").unwrap(),
        point: Vector3::new(0.0, 0.0, 0.1),
        components: vec![0, 1, 2],
        lower: vec![-0.3, -inf, 0.05],
        upper: vec![0.3, 0.4, inf],
    });
    task_rows(model, data, q, kind, 2.0).unwrap()
}

#[test]
fn position_bound_rows_match_finite_differences() {
    let model = builtin::load("ur5").unwrap();
    let mut data = Data::new(&model);
    let nv = model.nv();
    let mut rng = SplitMix64::new(6);
    for _ in 0..10 {
        let q: Vec<f64> = (0..model.nq()).map(|_| rng.uniform(-2.5, 2.5)).collect();
        let (jac, out) = position(&model, &mut data, &q);
        for k in 0..nv {
            let up = position(&model, &mut data, &perturbed(&q, k, H)).1;
            let down = position(&model, &mut data, &perturbed(&q, k, -H)).1;
            for c in 0..3 {
                let fd = (up[c].value - down[c].value) / (2.0 * H);
                assert!(
                    (fd - jac[c * nv + k]).abs() < 1e-7,
                    "component {c} column {k}"
                );
            }
        }
        assert!((out[0].lo - 2.0 * (-0.3 - out[0].value)).abs() < 1e-12);
        assert!((out[1].hi - 2.0 * (0.4 - out[1].value)).abs() < 1e-12);
        assert_eq!((out[1].lo, out[2].hi), (f64::NEG_INFINITY, f64::INFINITY));
    }
}

#[test]
fn joint_limit_margin_rows_are_the_identity_with_damped_bounds() {
    let (q_min, q_max) = ([-1.0, -2.0, f64::NEG_INFINITY], [1.0, 0.5, f64::INFINITY]);
    let q = [0.95, -1.0, 3.0];
    let model = builtin::load("planar3r-absolute").unwrap();
    let mut data = Data::new(&model);
    let limits = |margin: f64| {
        InequalityKind::JointLimits(JointLimitsTask {
            margin,
            q_min: q_min.to_vec(),
            q_max: q_max.to_vec(),
        })
    };
    let (jac, out) = task_rows(&model, &mut data, &q, limits(0.1), 3.0).unwrap();
    // finite differences of f(q) = q_i are the identity
    for i in 0..3 {
        for k in 0..3 {
            let fd = ((q[i] + if i == k { H } else { 0.0 })
                - (q[i] - if i == k { H } else { 0.0 }))
                / (2.0 * H);
            assert!((fd - jac[i * 3 + k]).abs() < 1e-9);
        }
        assert_eq!(out[i].value, q[i]);
    }
    assert!(
        (out[0].hi - 3.0 * (0.9 - 0.95)).abs() < 1e-12,
        "inside the margin: back"
    );
    assert!((out[0].lo - 3.0 * (-0.9 - 0.95)).abs() < 1e-12);
    assert!((out[1].hi - 3.0 * (0.4 + 1.0)).abs() < 1e-12);
    assert_eq!((out[2].lo, out[2].hi), (f64::NEG_INFINITY, f64::INFINITY));
    // limits closer than twice the margin, and a bad gain, are named
    let e = task_rows(&model, &mut data, &q, limits(1.1), 3.0).unwrap_err();
    assert!(e.to_string().contains("coordinate 0"), "{e}");
    assert!(task_rows(&model, &mut data, &q, limits(0.1), 0.0).is_err());
}

#[test]
fn distance_at_the_centre_and_degenerate_planes_are_errors_not_nan() {
    let model = builtin::load("planar3r-absolute").unwrap();
    let mut data = Data::new(&model);
    let ee = model.frame_id("ee").unwrap();
    let tip = Vector3::new(3.0, 0.0, 0.0);
    let q = [0.0; 3];
    let at_tip = InequalityKind::Distance(DistanceTask {
        frame: ee,
        point: Vector3::zeros(),
        center: tip,
        min: 0.5,
        max: f64::INFINITY,
    });
    let e = task_rows(&model, &mut data, &q, at_tip, 1.0).unwrap_err();
    assert!(e.to_string().contains("undefined"), "{e}");
    let plane = |normal: Vector3<f64>| {
        InequalityKind::Plane(PlaneTask {
            frame: ee,
            point: Vector3::zeros(),
            normal,
            offset: 0.0,
        })
    };
    let e = task_rows(
        &model,
        &mut data,
        &q,
        plane(Vector3::new(0.0, f64::NAN, 0.0)),
        1.0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("normal"), "{e}");
    let e = task_rows(&model, &mut data, &q, plane(Vector3::zeros()), 1.0).unwrap_err();
    assert!(e.to_string().contains("normal"), "{e}");
}
