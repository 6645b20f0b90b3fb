//! Criterion benchmarks of the SNS solvers on random 7-DoF stacks of 1, 2 and 3 levels
//! (6, 3, 1 rows) drawn as the sns_ik harness draws them (J ∈ U(−2, 2), bounds U(0.5, 5);
//! `redundancy::problems::random_sns_stack`), saturating (targets far outside the box) and not
//! (targets well inside), and the acceleration level (a drift on the first level, bounds
//! U(1, 3)). The same cases as `nullspace bench --suite sns`.
//!
//! `cargo bench -p nullspace --bench sns`

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nullspace::redundancy::problems::random_sns_stack;
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;
use std::hint::black_box;

fn bench(
    c: &mut Criterion,
    name: &str,
    levels: usize,
    target: f64,
    acc: bool,
    variant: SnsVariant,
) {
    let mut rng = SplitMix64::new(1);
    let mut problems: Vec<SnsSolver> = (0..64)
        .map(|_| random_sns_stack(&mut rng, levels, target, acc).unwrap())
        .collect();
    let mut k = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) % problems.len();
            black_box(problems[k].solve(variant).unwrap()[0])
        })
    });
}

fn sns_benches(c: &mut Criterion) {
    for levels in 1..=3 {
        for (case, target) in [("free", 0.05), ("saturating", 20.0)] {
            for variant in [SnsVariant::Basic, SnsVariant::Optimal] {
                let name = format!("{}_{levels}levels_{case}", variant.as_str());
                bench(c, &name, levels, target, false, variant);
            }
        }
    }
    for (levels, case, target) in [
        (1, "free", 0.05),
        (1, "saturating", 20.0),
        (2, "saturating", 20.0),
    ] {
        let name = format!("acc_osns_{levels}levels_{case}");
        bench(c, &name, levels, target, true, SnsVariant::Optimal);
    }
}

criterion_group!(benches, sns_benches);
criterion_main!(benches);
