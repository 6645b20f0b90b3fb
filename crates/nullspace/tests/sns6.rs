//! Session 6 work on the SNS solver (issue 12): the first level of n − 1 rows runs on a
//! fixed-size, stack-allocated LU factorisation for n ≤ 8 (larger n take the general path),
//! and a saturated joint sits exactly on its bound.

use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;

const VARIANTS: [SnsVariant; 2] = [SnsVariant::Basic, SnsVariant::Optimal];

fn uniform(rng: &mut SplitMix64, len: usize, a: f64) -> Vec<f64> {
    (0..len).map(|_| rng.uniform(-a, a)).collect()
}

/// A loaded solver: box ±hi, levels (row-major J, target).
fn solver(hi: &[f64], levels: &[(Vec<f64>, Vec<f64>)]) -> SnsSolver {
    let n = hi.len();
    let rows = levels.iter().map(|l| l.1.len()).max().unwrap();
    let mut sns = SnsSolver::new(n, rows, levels.len()).unwrap();
    let lo: Vec<f64> = hi.iter().map(|h| -h).collect();
    sns.set_bounds(&lo, hi).unwrap();
    for (j, dx) in levels {
        sns.push_level(j, dx).unwrap();
    }
    sns
}

#[test]
fn a_saturated_joint_sits_exactly_on_its_bound() {
    // the display nit of session 5: q̇1 + 2 q̇2 = 9 in ±1 gave q̇2 = 0.9999999999999992
    for v in VARIANTS {
        let mut sns = solver(&[1.0, 1.0], &[(vec![1.0, 2.0], vec![9.0])]);
        let dq = sns.solve(v).unwrap().to_vec();
        assert_eq!(dq, [1.0, 1.0], "{v:?}");
        assert!((sns.reports()[0].scale - 1.0 / 3.0).abs() < 1e-15);
    }
    // random 7-joint stacks of 1–3 levels (6, 3, 1 rows), far-away targets: every joint
    // reported saturated is bit for bit at lo or hi, after every level
    let mut rng = SplitMix64::new(606);
    let mut saturated = 0usize;
    for case in 0..300 {
        let n = 7;
        let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
        let dims = &[6usize, 3, 1][..1 + case % 3];
        let levels: Vec<(Vec<f64>, Vec<f64>)> = dims
            .iter()
            .map(|&m| (uniform(&mut rng, m * n, 2.0), uniform(&mut rng, m, 20.0)))
            .collect();
        for v in VARIANTS {
            let mut sns = solver(&hi, &levels);
            let dq = sns.solve(v).unwrap().to_vec();
            let last = sns.saturated(levels.len() - 1);
            for j in 0..n {
                assert!(dq[j].abs() <= hi[j], "case {case} {v:?}: joint {j} outside");
                if last[j] {
                    assert!(
                        dq[j] == hi[j] || dq[j] == -hi[j],
                        "case {case} {v:?}: joint {j} saturated at {} (bound ±{})",
                        dq[j],
                        hi[j]
                    );
                    saturated += 1;
                }
            }
        }
    }
    assert!(saturated > 500, "the problems must saturate ({saturated})");
}

#[test]
fn the_fixed_size_first_level_agrees_with_the_general_path_for_every_n() {
    // n = 2..=8 take the fixed-size LU; the same level with its first row repeated (n rows of
    // rank n − 1, a consistent target) takes Gram–Schmidt to the same closed form: the same
    // scale and the same minimum-norm answer. n = 9, 10 take the general path both ways.
    // Solving again ("warm") gives the same answer bit for bit.
    let mut rng = SplitMix64::new(607);
    let mut scaled = 0usize;
    for n in 2..=10 {
        for case in 0..60 {
            let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
            let j = uniform(&mut rng, (n - 1) * n, 2.0);
            let dx = uniform(&mut rng, n - 1, if case % 4 == 0 { 0.05 } else { 20.0 });
            let (mut jd, mut dxd) = (j.clone(), dx.clone());
            jd.extend_from_slice(&j[..n]);
            dxd.push(dx[0]);
            for v in VARIANTS {
                let mut fast = solver(&hi, &[(j.clone(), dx.clone())]);
                let dq = fast.solve(v).unwrap().to_vec();
                let s = fast.reports()[0].scale;
                let again = fast.solve(v).unwrap().to_vec();
                assert_eq!(dq, again, "n {n} case {case}: a second solve differs");
                let mut general = solver(&hi, &[(jd.clone(), dxd.clone())]);
                let dq_g = general.solve(v).unwrap().to_vec();
                let s_g = general.reports()[0].scale;
                assert!(
                    (s - s_g).abs() <= 1e-9,
                    "n {n} case {case} {v:?}: {s} vs {s_g}"
                );
                let d = dq
                    .iter()
                    .zip(&dq_g)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(d <= 1e-9, "n {n} case {case} {v:?}: dq differ by {d}");
                // the direction is kept: J q̇ = s ẋ
                for (i, row) in j.chunks(n).enumerate() {
                    let jq: f64 = row.iter().zip(&dq).map(|(a, b)| a * b).sum();
                    assert!((jq - s * dx[i]).abs() <= 1e-9 * (1.0 + dx[i].abs()));
                }
                scaled += usize::from(s < 1.0);
            }
        }
    }
    assert!(scaled > 300, "the problems must scale ({scaled})");
}
