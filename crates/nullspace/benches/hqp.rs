//! Criterion benchmarks of the hierarchical QP ([`nullspace::redundancy::hqp`]) on the panda
//! (builtin, the 7 arm joints): one control step of 3 levels — the hand pose (6 equality
//! rows), the elbow (panda_link4) above a horizontal plane (1 inequality row, active on part
//! of the path), a posture (7 equality rows) — under the velocity box of the joint position and
//! velocity limits (14 bounds, T = 0.01 s), along a smooth joint path of 200 states. "cold"
//! solves every step from scratch; "warm" starts from the previous step's answer and working
//! sets (the control-loop case). Loading the levels is inside the timed step.
//!
//! `hqp_random/…`: random hierarchies of 3 levels (the generator of `tests/hqp6_problems.rs`,
//! fixed seeds) at n = 7, 20, 50 joints with 50, 150, 300 rows under the box |q̇| ≤ 1,
//! feasible and infeasible: `cold` (from scratch), `warm` (a sequence of 8 problems with the
//! targets shifted by up to 10⁻³, each warm-started from the previous one) and, as context,
//! `clarabel` solving the same hierarchy level by level (one QP per level plus the last
//! minimum-norm one, set up and solved by clarabel 0.11 with tolerances 10⁻¹²).
//! `HQP_BENCH_SIZES=50x300` (a comma list of `nxrows`) restricts the random sizes.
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
use std::time::Duration;

#[path = "../tests/hqp6_problems.rs"]
mod problems;
use problems::{Hierarchy, Kind};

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

/// Eight problems of the shape of `h` with the targets shifted by up to 10⁻³ (a control loop).
fn sequence(h: &Hierarchy, seed: u64) -> Vec<Hierarchy> {
    let mut rng = nullspace::rng::SplitMix64::new(seed);
    (0..8)
        .map(|_| {
            let mut g = h.clone();
            for r in g.levels.iter_mut().flatten() {
                let d = rng.uniform(-1e-3, 1e-3);
                r.lo += d;
                r.hi += d;
            }
            g
        })
        .collect()
}

fn sizes() -> Vec<(usize, usize)> {
    let all: Vec<(usize, usize)> = [7, 20, 50]
        .iter()
        .flat_map(|&n| [50, 150, 300].map(|r| (n, r)))
        .collect();
    match std::env::var("HQP_BENCH_SIZES") {
        Ok(list) => all
            .into_iter()
            .filter(|(n, r)| list.split(',').any(|s| s.trim() == format!("{n}x{r}")))
            .collect(),
        Err(_) => all,
    }
}

fn random_benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("hqp_random");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    for (n, rows) in sizes() {
        for (kind, tag) in [
            (Kind::Feasible, "feasible"),
            (Kind::Infeasible, "infeasible"),
        ] {
            let seed = (n * 1000 + rows) as u64 + u64::from(kind == Kind::Infeasible);
            let h = problems::random_hierarchy(n, rows, 3, kind, seed);
            let seq = sequence(&h, seed);
            let mut hqp = problems::solver_for(&h);
            hqp.warm_start = false;
            hqp.solve().unwrap();
            let iterations: usize = hqp.reports().iter().map(|r| r.iterations).sum();
            let statuses: Vec<&str> = hqp.reports().iter().map(|r| r.status.as_str()).collect();
            eprintln!("n{n}_r{rows}_{tag}: cold {iterations} iterations, levels {statuses:?}");
            let id = format!("n{n}_r{rows}_{tag}");
            group.bench_function(format!("{id}/cold"), |b| {
                b.iter(|| {
                    problems::load(&mut hqp, &h);
                    black_box(hqp.solve().unwrap()[0])
                })
            });
            hqp.warm_start = true;
            let mut k = 0;
            group.bench_function(format!("{id}/warm"), |b| {
                b.iter(|| {
                    k = (k + 1) % seq.len();
                    problems::load(&mut hqp, &seq[k]);
                    black_box(hqp.solve().unwrap()[0])
                })
            });
            group.bench_function(format!("{id}/clarabel"), |b| {
                b.iter(|| black_box(problems::clarabel_lexicographic(&h).0[0]))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, hqp_benches, random_benches);
criterion_main!(benches);
