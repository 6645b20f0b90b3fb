//! Criterion benchmarks of the SNS solvers on random 7-DoF stacks of 1, 2 and 3 levels
//! (6, 3, 1 rows) drawn as the sns_ik harness draws them (J ∈ U(−2, 2), bounds U(0.5, 5)),
//! saturating (targets far outside the box) and not (targets well inside).
//!
//! `cargo bench -p nullspace --bench sns`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;
use std::hint::black_box;

fn solver(rng: &mut SplitMix64, levels: usize, target: f64) -> SnsSolver {
    let n = 7;
    let mut sns = SnsSolver::new(n, 6, levels).unwrap();
    let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
    let lo: Vec<f64> = hi.iter().map(|h| -h).collect();
    sns.set_bounds(&lo, &hi).unwrap();
    for &m in &[6, 3, 1][..levels] {
        let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-target, target)).collect();
        sns.push_level(&j, &dx).unwrap();
    }
    sns
}

fn sns_benches(c: &mut Criterion) {
    for levels in 1..=3 {
        for (case, target) in [("free", 0.05), ("saturating", 20.0)] {
            for variant in [SnsVariant::Basic, SnsVariant::Optimal] {
                let mut rng = SplitMix64::new(1);
                let mut problems: Vec<SnsSolver> =
                    (0..64).map(|_| solver(&mut rng, levels, target)).collect();
                let mut k = 0;
                let name = format!("{}_{levels}levels_{case}", variant.as_str());
                c.bench_function(&name, |b| {
                    b.iter(|| {
                        k = (k + 1) % problems.len();
                        black_box(problems[k].solve(variant).unwrap()[0])
                    })
                });
            }
        }
    }
}

criterion_group!(benches, sns_benches);
criterion_main!(benches);
