//! Criterion benchmarks of `redundancy::ik` on random reachable poses (FK of q uniform within
//! the limits, seeds likewise: `redundancy::problems::random_pose_problems`) of the panda
//! (fingers locked, `panda_hand`), the ur5 (`tool0`) and the xArm7 of example-robot-data
//! (`tests/data/ik/xarm7.urdf`, `link_eef`): one solve per iteration, cycling 64 poses, up to
//! 10 restarts. Success rates and iterations are printed by `nullspace bench --suite ik`.
//!
//! `cargo bench -p nullspace --bench ik`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nullspace::redundancy::ik::{IkSettings, IkSolver};
use nullspace::redundancy::problems::random_pose_problems;
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Model, builtin};
use std::hint::black_box;

fn bench(c: &mut Criterion, name: &str, model: &Model, frame: &str) {
    let f = model.frame_id(frame).unwrap();
    let pose = Task::new("pose", TaskKind::Pose { frame: f }).with_target(vec![0.0; 6]);
    let stack = Stack::sequential(model, vec![pose]).unwrap();
    let settings = IkSettings {
        restarts: 10,
        seed: 1,
        ..IkSettings::default()
    };
    let mut ik = IkSolver::new(model, stack, settings, true).unwrap();
    let problems = random_pose_problems(model, frame, 64, 42).unwrap();
    let mut k = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) % problems.len();
            ik.set_target(0, &problems[k].target).unwrap();
            black_box(ik.solve(&problems[k].q0).unwrap().iterations)
        })
    });
}

fn ik_benches(c: &mut Criterion) {
    let panda = builtin::description("panda")
        .unwrap()
        .description
        .lock("panda_finger_joint1", 0.0)
        .build()
        .unwrap();
    bench(c, "ik_pose_panda", &panda, "panda_hand");
    bench(c, "ik_pose_ur5", &builtin::load("ur5").unwrap(), "tool0");
    let xarm = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ik/xarm7.urdf");
    let xarm7 = nullspace::io::load_description(xarm)
        .unwrap()
        .build()
        .unwrap();
    bench(c, "ik_pose_xarm7", &xarm7, "link_eef");
}

criterion_group!(benches, ik_benches);
criterion_main!(benches);
