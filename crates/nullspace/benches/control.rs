//! Criterion benchmarks of issue 16 §2–3:
//!
//! * `control_step`: the panda's control step of `nullspace::control_example::panda` (hand
//!   pose 6 rows, elbow 3, posture 7, under the acceleration box at 1 kHz by the optimal SNS,
//!   then rnea) on 256 random states, and its phases `control_tasks` (FK, Jacobians, drifts,
//!   task errors), `control_solve` (box + SNS), `control_rnea`. The same cases as
//!   `nullspace bench --suite control`.
//! * Batch throughput over 10⁵ panda states (`batch_*`): `batch::frame_jacobians` and
//!   `batch::priority_solve` (the 3-level stack, a target per state) on 1 and 2 threads,
//!   against the plain single-state loop on one core (`loop_*`). Criterion prints the time
//!   of the whole batch; states per second = 10⁵ / time.
//!
//! `cargo bench -p nullspace --bench control`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Matrix6xX;
use nullspace::batch;
use nullspace::control::ControlStep;
use nullspace::control_example::panda;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::redundancy::{PrioritySettings, PrioritySolver};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model};
use std::hint::black_box;

fn states(model: &Model, n: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = SplitMix64::new(1);
    (0..n)
        .map(|_| {
            let q = model.random_configuration(&mut rng);
            let v = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
            (q, v)
        })
        .collect()
}

fn control_benches(c: &mut Criterion) {
    let (model, step) = panda().unwrap();
    let xs = states(&model, 256);
    let evaluated = |step: &ControlStep| -> Vec<ControlStep> {
        xs.iter()
            .map(|(q, v)| {
                let mut s = step.clone();
                s.step(&model, q, v).unwrap();
                s
            })
            .collect()
    };
    let mut one = step.clone();
    let mut k = 0;
    c.bench_function("control_step", |b| {
        b.iter(|| {
            k = (k + 1) % xs.len();
            black_box(one.step(&model, &xs[k].0, &xs[k].1).unwrap()[0])
        })
    });
    c.bench_function("control_tasks", |b| {
        b.iter(|| {
            k = (k + 1) % xs.len();
            one.evaluate_tasks(&model, &xs[k].0, &xs[k].1).unwrap();
            black_box(one.commands(0).unwrap()[0])
        })
    });
    let mut set = evaluated(&step);
    c.bench_function("control_solve", |b| {
        b.iter(|| {
            k = (k + 1) % set.len();
            black_box(set[k].solve().unwrap()[0])
        })
    });
    c.bench_function("control_rnea", |b| {
        b.iter(|| {
            k = (k + 1) % set.len();
            black_box(set[k].inverse_dynamics(&model).unwrap()[0])
        })
    });
}

const N: usize = 100_000;

fn batch_benches(c: &mut Criterion) {
    let (model, step) = panda().unwrap();
    let stack = step.stack().clone();
    let hand = model.frame_id("panda_hand").unwrap();
    let q: Vec<f64> = states(&model, N).into_iter().flat_map(|(q, _)| q).collect();
    let mut rng = SplitMix64::new(2);
    let targets: Vec<f64> = (0..N * 16).map(|_| rng.uniform(-0.8, 0.8)).collect();
    let gains = [2.0, 1.0, 0.5];
    let mut g = c.benchmark_group("batch_1e5_panda");
    g.sample_size(10);
    let mut jac = vec![0.0; N * 42];
    g.bench_function("loop_frame_jacobians", |b| {
        let (mut data, mut j) = (Data::new(&model), Matrix6xX::zeros(7));
        b.iter(|| {
            for i in 0..N {
                kinematics::compute_joint_jacobians(&model, &mut data, &q[7 * i..7 * i + 7])
                    .unwrap();
                kinematics::frame_jacobian(
                    &model,
                    &mut data,
                    hand,
                    ReferenceFrame::LocalWorldAligned,
                    &mut j,
                )
                .unwrap();
                for r in 0..6 {
                    for col in 0..7 {
                        jac[i * 42 + r * 7 + col] = j[(r, col)];
                    }
                }
            }
            black_box(jac[0])
        })
    });
    for t in [1, 2] {
        g.bench_function(format!("batch_frame_jacobians_{t}thread"), |b| {
            b.iter(|| {
                batch::frame_jacobians(
                    &model,
                    &q,
                    hand,
                    ReferenceFrame::LocalWorldAligned,
                    &mut jac,
                    Some(t),
                )
                .unwrap();
                black_box(jac[0])
            })
        });
    }
    let mut qdot = vec![0.0; N * 7];
    g.bench_function("loop_priority_solve", |b| {
        let (mut data, mut state) = (Data::new(&model), stack.state(&model));
        let mut solver =
            PrioritySolver::new(7, &stack.level_dims(), PrioritySettings::default()).unwrap();
        let mut rhs: Vec<Vec<f64>> = stack.level_dims().iter().map(|&m| vec![0.0; m]).collect();
        b.iter(|| {
            for i in 0..N {
                let t = &targets[16 * i..16 * i + 16];
                for (k, r) in [0..6, 6..9, 9..16].into_iter().enumerate() {
                    state.set_target(k, &stack.tasks()[k].kind, &t[r]).unwrap();
                }
                let qi = &q[7 * i..7 * i + 7];
                stack
                    .evaluate(&model, &mut data, &mut state, qi, None)
                    .unwrap();
                for ((r, e), g) in rhs.iter_mut().zip(&state.errors).zip(gains) {
                    r.iter_mut().zip(e).for_each(|(r, e)| *r = g * e);
                }
                solver.load_stack(&stack, &state, &rhs).unwrap();
                solver.solve(&mut qdot[7 * i..7 * i + 7]).unwrap();
            }
            black_box(qdot[0])
        })
    });
    for t in [1, 2] {
        g.bench_function(format!("batch_priority_solve_{t}thread"), |b| {
            b.iter(|| {
                batch::priority_solve(
                    &model,
                    &stack,
                    &q,
                    &targets,
                    &gains,
                    PrioritySettings::default(),
                    &mut qdot,
                    Some(t),
                )
                .unwrap();
                black_box(qdot[0])
            })
        });
    }
    g.finish();
}

criterion_group!(benches, control_benches, batch_benches);
criterion_main!(benches);
