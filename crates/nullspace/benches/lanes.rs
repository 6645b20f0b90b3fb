//! Criterion benchmarks of the SIMD lanes (`dynamics::lanes`, issue 16 §3) next to the
//! single-state kernels: panda (fingers locked) and ur5, 1024 seeded random states, rnea and
//! aba per block of `LANES` states (divide by `LANES` for the time per state; `nullspace
//! bench --only rnea,rnea_lanes,aba,aba_lanes` prints it per state) and per single state.
//!
//! `cargo bench -p nullspace --bench lanes`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nullspace::dynamics::{self, lanes};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, builtin};
use std::hint::black_box;

fn fixtures() -> Vec<(&'static str, Model)> {
    let panda = builtin::description("panda")
        .unwrap()
        .description
        .lock("panda_finger_joint1", 0.0)
        .lock("panda_finger_joint2", 0.0)
        .build()
        .unwrap();
    vec![
        ("panda_arm7", panda),
        ("ur5", builtin::load("ur5").unwrap()),
    ]
}

fn lanes_benches(c: &mut Criterion) {
    for (name, model) in fixtures() {
        let n = model.nq();
        let states = 1024;
        let mut rng = SplitMix64::new(1);
        let q: Vec<f64> = (0..states)
            .flat_map(|_| model.random_configuration(&mut rng))
            .collect();
        let mut uniform = |lo: f64, hi: f64| -> Vec<f64> {
            (0..states * n).map(|_| rng.uniform(lo, hi)).collect()
        };
        let (v, a, tau) = (uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-10.0, 10.0));
        let plan = lanes::LanePlan::new(&model).unwrap();
        let mut ws = plan.workspace();
        let mut out = vec![0.0; lanes::LANES * n];
        let w = lanes::LANES * n;
        let blocks = states / lanes::LANES;
        let mut group = c.benchmark_group(name);
        group.throughput(Throughput::Elements(lanes::LANES as u64));
        let mut k = 0;
        group.bench_function("rnea_lanes_block", |b| {
            b.iter(|| {
                k = (k + 1) % blocks;
                let r = k * w..(k + 1) * w;
                lanes::rnea(
                    &plan,
                    &mut ws,
                    black_box(&q[r.clone()]),
                    &v[r.clone()],
                    &a[r],
                    &mut out,
                )
                .unwrap()
            })
        });
        group.bench_function("aba_lanes_block", |b| {
            b.iter(|| {
                k = (k + 1) % blocks;
                let r = k * w..(k + 1) * w;
                lanes::aba(
                    &plan,
                    &mut ws,
                    black_box(&q[r.clone()]),
                    &v[r.clone()],
                    &tau[r],
                    &mut out,
                )
                .unwrap()
            })
        });
        group.throughput(Throughput::Elements(1));
        let mut data = Data::new(&model);
        group.bench_function("rnea_single", |b| {
            b.iter(|| {
                k = (k + 1) % states;
                let r = k * n..(k + 1) * n;
                dynamics::rnea(
                    &model,
                    &mut data,
                    black_box(&q[r.clone()]),
                    &v[r.clone()],
                    &a[r],
                )
                .unwrap()
                .len()
            })
        });
        group.bench_function("aba_single", |b| {
            b.iter(|| {
                k = (k + 1) % states;
                let r = k * n..(k + 1) * n;
                dynamics::aba(
                    &model,
                    &mut data,
                    black_box(&q[r.clone()]),
                    &v[r.clone()],
                    &tau[r],
                )
                .unwrap()
                .len()
            })
        });
        group.finish();
    }
}

criterion_group!(benches, lanes_benches);
criterion_main!(benches);
