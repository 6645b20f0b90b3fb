//! The exam's RP robot on its line, simulated for 10 s at Δt = 1 ms with RK4: the wall time of
//! a whole run (target < 20 ms), by the KKT solve without and with the projection onto the
//! constraint after each step, and by the exam's projection formula with it.
//!
//! `cargo bench -p nullspace --bench simulation`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nullspace::io::scenario;

fn rp_line(c: &mut Criterion) {
    let mut group = c.benchmark_group("rp_line_10s_dt1ms_rk4");
    group.sample_size(10);
    // (method, projection after each step)
    for (method, project) in [("kkt", false), ("kkt", true), ("projection", true)] {
        let mut file = scenario::parse(
            nullspace::builtin::scenario_text("ex2").unwrap(),
            "builtin:ex2",
        )
        .unwrap();
        let s = file.simulation.get_or_insert_with(Default::default);
        s.integrator = Some("rk4".into());
        s.dt = Some(1e-3);
        s.duration = Some(10.0);
        s.sample_dt = Some(0.01);
        s.project = Some(project);
        s.method = Some(method.into());
        let sc = scenario::build(file, "builtin:ex2", None, &[]).unwrap();
        let name = format!("{method}{}", if project { "_with_projection" } else { "" });
        group.bench_function(&name, |b| {
            b.iter(|| nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, rp_line);
criterion_main!(benches);
