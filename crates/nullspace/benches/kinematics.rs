//! Criterion benchmarks of the kinematics kernels, on the same definitions as
//! `nullspace bench` and the Pinocchio harness: panda (fingers locked) and ur5, 1000 seeded
//! random configurations cycled.
//!
//! `cargo bench -p nullspace --bench kinematics`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Matrix6xX;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, builtin};
use std::hint::black_box;

fn fixtures() -> Vec<(&'static str, Model, &'static str)> {
    let mut panda = builtin::description("panda").unwrap();
    panda.description = panda
        .description
        .clone()
        .lock("panda_finger_joint1", 0.0)
        .lock("panda_finger_joint2", 0.0);
    vec![
        ("panda_arm7", panda.build().unwrap(), "panda_hand_tcp"),
        ("ur5", builtin::load("ur5").unwrap(), "tool0"),
    ]
}

fn kinematics_benches(c: &mut Criterion) {
    for (name, model, frame) in fixtures() {
        let mut rng = SplitMix64::new(1);
        let qs: Vec<Vec<f64>> = (0..1000)
            .map(|_| model.random_configuration(&mut rng))
            .collect();
        let frame = model.frame_id(frame).unwrap();
        let mut data = Data::new(&model);
        let mut j = Matrix6xX::zeros(model.nv());
        let mut k = 0;
        let mut next = || {
            k = (k + 1) % qs.len();
            &qs[k]
        };
        c.bench_function(&format!("{name}/fk"), |b| {
            b.iter(|| kinematics::forward_kinematics(&model, &mut data, black_box(next())).unwrap())
        });
        c.bench_function(&format!("{name}/fk_frames"), |b| {
            b.iter(|| {
                kinematics::forward_kinematics(&model, &mut data, black_box(next())).unwrap();
                kinematics::update_frame_placements(&model, &mut data).unwrap();
            })
        });
        c.bench_function(&format!("{name}/jacobians"), |b| {
            b.iter(|| {
                kinematics::compute_joint_jacobians(&model, &mut data, black_box(next())).unwrap()
            })
        });
        c.bench_function(&format!("{name}/frame_jacobian"), |b| {
            b.iter(|| {
                kinematics::compute_joint_jacobians(&model, &mut data, black_box(next())).unwrap();
                kinematics::frame_jacobian(
                    &model,
                    &mut data,
                    frame,
                    ReferenceFrame::LocalWorldAligned,
                    &mut j,
                )
                .unwrap();
                black_box(&j);
            })
        });
        let v: Vec<f64> = (0..model.nv()).map(|i| 0.1 * i as f64).collect();
        c.bench_function(&format!("{name}/drift"), |b| {
            b.iter(|| {
                kinematics::compute_velocities_and_drift(&model, &mut data, black_box(next()), &v)
                    .unwrap();
                black_box(kinematics::frame_drift(&model, &data, frame).unwrap())
            })
        });
    }
}

criterion_group!(benches, kinematics_benches);
criterion_main!(benches);
