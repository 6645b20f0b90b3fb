//! Session 6 (sns2), issue 12: a stack of one level of n − 1 rows (sns_base: 6 rows on 7
//! joints) is solved whole on stack arrays by `SnsSolver::solve`. It must give bit for bit
//! what the general level loop gives; a second level of one zero row (which changes nothing:
//! rank 0, δ = 0) sends the same problem down the general loop, so the two are compared.

use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;

/// Solves `J q̇ = s·dx (− drift)` in `[lo, hi]`, alone or with a zero second level.
fn solve(
    lo: &[f64],
    hi: &[f64],
    j: &[f64],
    dx: &[f64],
    drift: Option<&[f64]>,
    padded: bool,
    v: SnsVariant,
) -> (Vec<f64>, Vec<bool>, String) {
    let n = lo.len();
    let mut sns = SnsSolver::new(n, dx.len(), 2).unwrap();
    sns.set_bounds(lo, hi).unwrap();
    match drift {
        Some(d) => sns.push_level_with_drift(j, dx, d).unwrap(),
        None => sns.push_level(j, dx).unwrap(),
    }
    if padded {
        sns.push_level(&vec![0.0; n], &[0.0]).unwrap();
    }
    let q = sns.solve(v).unwrap().to_vec();
    (
        q,
        sns.saturated(0).to_vec(),
        format!("{:?}", sns.reports()[0]),
    )
}

#[test]
fn one_level_of_n_minus_one_rows_matches_the_general_loop_bit_for_bit() {
    let mut rng = SplitMix64::new(2606);
    let (mut scaled, mut fits, mut drifted) = (0, 0, 0);
    for case in 0..600 {
        let n = [7, 6, 7, 5][case % 4];
        let m = n - 1;
        let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.3, 4.0)).collect();
        // offset boxes too (0 outside the box: q̇_0 is its nearest point)
        let lo: Vec<f64> = hi
            .iter()
            .map(|h| if case % 5 == 0 { 0.2 * h } else { -h })
            .collect();
        let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let size = if case % 3 == 0 { 0.2 } else { 15.0 };
        let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-size, size)).collect();
        let d: Vec<f64> = (0..m).map(|_| rng.uniform(-0.3, 0.3)).collect();
        let drift = (case % 7 == 3).then_some(&d[..]);
        for v in [SnsVariant::Basic, SnsVariant::Optimal] {
            let fast = solve(&lo, &hi, &j, &dx, drift, false, v);
            let general = solve(&lo, &hi, &j, &dx, drift, true, v);
            assert_eq!(fast, general, "case {case} n = {n} {v:?}");
            if fast.2.contains("scale: 1.0,") {
                fits += 1;
            } else {
                scaled += 1;
            }
            drifted += usize::from(drift.is_some());
        }
    }
    assert!(
        scaled > 100 && fits > 100 && drifted > 100,
        "{scaled} {fits} {drifted}"
    );
}

#[test]
fn a_rank_deficient_single_level_still_takes_the_general_path() {
    // two equal rows: the LU refuses the level, the general path drops a row (rank 5)
    let n = 7;
    let mut rng = SplitMix64::new(7);
    let mut j: Vec<f64> = (0..6 * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let row: Vec<f64> = j[..n].to_vec();
    j[n..2 * n].copy_from_slice(&row);
    let dx = [0.1, 0.1, 0.2, -0.1, 0.05, 0.0];
    let (lo, hi) = (vec![-1.0; n], vec![1.0; n]);
    for v in [SnsVariant::Basic, SnsVariant::Optimal] {
        let fast = solve(&lo, &hi, &j, &dx, None, false, v);
        assert_eq!(fast, solve(&lo, &hi, &j, &dx, None, true, v), "{v:?}");
        assert!(fast.2.contains("rank: 5"), "{}", fast.2);
    }
}
