//! Criterion benchmarks of the hierarchical QP ([`nullspace::redundancy::hqp`]) on the panda
//! (builtin, the 7 arm joints): one control step of 3 levels — the hand pose (6 equality
//! rows), the elbow (panda_link4) above a horizontal plane (1 inequality row, active on part
//! of the path), a posture (7 equality rows) — under the velocity box of the joint position and
//! velocity limits (14 bounds, T = 0.01 s), along a smooth joint path of 200 states. "cold"
//! solves every step from scratch; "warm" starts from the previous step's answer and working
//! sets (the control-loop case). Loading the levels is inside the timed step.
//!
//! `cargo bench -p nullspace --bench hqp`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix6xX, Vector3};
use nullspace::redundancy::bounds::{ModelLimits, velocity_box};
use nullspace::redundancy::hqp::HqpSolver;
use nullspace::redundancy::hqp_tasks::{InequalityKind, InequalityTask, PlaneTask};
use nullspace::tasks::inequality::BoundedRows;
use nullspace::{Data, builtin, kinematics};
use std::hint::black_box;

const N: usize = 7;

/// The rows of one step: pose J (6×7) and ẋ, the elbow row and its lower bound, the box.
struct Step {
    pose: Vec<f64>,
    dx: Vec<f64>,
    elbow: Vec<f64>,
    elbow_lo: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    posture: Vec<f64>,
}

/// Gain of the elbow row, 1/s.
const GAIN: f64 = 20.0;

/// The path, with the elbow plane at the median elbow height: the row binds on about half.
fn steps() -> Vec<Step> {
    let mut path = raw_steps();
    let mut heights: Vec<f64> = path.iter().map(|s| s.elbow_lo).collect();
    heights.sort_by(f64::total_cmp);
    let h = heights[heights.len() / 2];
    for s in &mut path {
        s.elbow_lo = GAIN * (h - s.elbow_lo);
    }
    path
}

/// The path with `elbow_lo` holding the elbow height.
fn raw_steps() -> Vec<Step> {
    let model = builtin::load("panda").unwrap();
    let limits = ModelLimits::from_model(&model);
    let (hand, elbow) = (
        model.frame_id("panda_hand_tcp").unwrap(),
        model.frame_id("panda_link4").unwrap(),
    );
    let mut data = Data::new(&model);
    let nv = model.nv();
    let mut j6 = Matrix6xX::zeros(nv);
    let above = InequalityTask {
        name: "elbow".into(),
        kind: InequalityKind::Plane(PlaneTask {
            frame: elbow,
            point: Vector3::zeros(),
            normal: Vector3::z(),
            offset: 0.45,
        }),
        gain: 20.0,
    };
    let (feature, lower, upper) = above.feature_and_bounds(&model).unwrap();
    let mut plane = BoundedRows::new(&model, feature);
    let rest = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    (0..200)
        .map(|t| {
            let s = t as f64 * 0.03;
            let mut q = vec![0.0; model.nq()];
            for i in 0..N {
                q[i] = rest[i] + 0.4 * (s + i as f64).sin();
            }
            q[N] = 0.02;
            kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
            kinematics::point_jacobian(
                &model,
                &mut data,
                hand,
                &Vector3::zeros(),
                kinematics::ReferenceFrame::LocalWorldAligned,
                &mut j6,
            )
            .unwrap();
            let pose: Vec<f64> = (0..6)
                .flat_map(|r| (0..N).map(move |c| (r, c)))
                .map(|(r, c)| j6[(r, c)])
                .collect();
            // a fast hand motion: saturates the box on part of the path
            let dx: Vec<f64> = (0..6).map(|r| 0.8 * (s + 0.7 * r as f64).cos()).collect();
            // the elbow stays above 0.45 m (its height varies around it along the path)
            plane
                .evaluate(&model, &mut data, &q, &lower, &upper, 20.0)
                .unwrap();
            let (row, b) = plane.row(0).unwrap();
            let (mut lo, mut hi) = (vec![0.0; model.nq()], vec![0.0; model.nq()]);
            velocity_box(&limits.view(), &q, 0.01, &mut lo, &mut hi).unwrap();
            let posture: Vec<f64> = (0..N).map(|i| 2.0 * (rest[i] - q[i])).collect();
            Step {
                pose,
                dx,
                elbow: row[..N].to_vec(),
                elbow_lo: b.value,
                lo: lo[..N].to_vec(),
                hi: hi[..N].to_vec(),
                posture,
            }
        })
        .collect()
}

fn load(hqp: &mut HqpSolver, s: &Step, eye: &[f64]) {
    hqp.clear_levels();
    hqp.set_bounds(&s.lo, &s.hi).unwrap();
    hqp.push_equality_level(&s.pose, &s.dx).unwrap();
    hqp.push_level(&s.elbow, &[s.elbow_lo], &[f64::INFINITY])
        .unwrap();
    hqp.push_equality_level(eye, &s.posture).unwrap();
}

/// What the path exercises: steps where the pose level saturates, where the elbow row is
/// active, and the mean iterations cold and warm (printed once).
fn summary(path: &[Step], eye: &[f64]) {
    use nullspace::redundancy::hqp::{HqpStatus, RowState};
    for warm in [false, true] {
        let mut hqp = HqpSolver::new(N, 14, 3).unwrap();
        hqp.warm_start = warm;
        let (mut saturated, mut elbow, mut iterations) = (0, 0, 0);
        for s in path {
            load(&mut hqp, s, eye);
            hqp.solve().unwrap();
            saturated += usize::from(hqp.reports()[0].status == HqpStatus::Infeasible);
            elbow += usize::from(hqp.row_states()[6] != RowState::Inactive);
            iterations += hqp.reports().iter().map(|r| r.iterations).sum::<usize>()
                + hqp.regularisation().iterations;
        }
        eprintln!(
            "{}: {} steps, pose level saturated on {saturated}, elbow row at/over its bound on \
             {elbow}, {:.1} active-set iterations per step",
            if warm { "warm" } else { "cold" },
            path.len(),
            iterations as f64 / path.len() as f64
        );
    }
}

fn hqp_benches(c: &mut Criterion) {
    let path = steps();
    let eye: Vec<f64> = (0..N * N)
        .map(|i| f64::from(u8::from(i % (N + 1) == 0)))
        .collect();
    summary(&path, &eye);
    for warm in [false, true] {
        let mut hqp = HqpSolver::new(N, 14, 3).unwrap();
        hqp.warm_start = warm;
        let mut k = 0;
        let name = format!("hqp_panda_3levels_{}", if warm { "warm" } else { "cold" });
        c.bench_function(&name, |b| {
            b.iter(|| {
                k = (k + 1) % path.len();
                load(&mut hqp, &path[k], &eye);
                black_box(hqp.solve().unwrap()[0])
            })
        });
    }
}

criterion_group!(benches, hqp_benches);
criterion_main!(benches);
