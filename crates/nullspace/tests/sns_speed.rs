//! Issue 12 §2 speed work on the SNS solvers: the basic variant shares the optimal one's
//! closed form when a level leaves at most one freedom, and the copies of the level code
//! compiled for n = 6 and n = 7 give what the generic copy gives.

use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;

/// A stack of levels of `dims` rows on n joints, J ∈ U(−2, 2), targets ∈ U(−a, a), a
/// symmetric box U(0.5, 5) (the sns_ik harness's "test" problems, scaled up so that the
/// box binds).
fn random_levels(rng: &mut SplitMix64, n: usize, dims: &[usize], a: f64) -> Problem {
    let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
    let levels = dims
        .iter()
        .map(|&m| {
            let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-a, a)).collect();
            (j, dx)
        })
        .collect();
    Problem { hi, levels }
}

struct Problem {
    hi: Vec<f64>,
    levels: Vec<(Vec<f64>, Vec<f64>)>,
}

fn solve(p: &Problem, variant: SnsVariant) -> (Vec<f64>, Vec<f64>) {
    let n = p.hi.len();
    let mut sns = SnsSolver::new(n, 6.min(n), p.levels.len()).unwrap();
    let lo: Vec<f64> = p.hi.iter().map(|h| -h).collect();
    sns.set_bounds(&lo, &p.hi).unwrap();
    for (j, dx) in &p.levels {
        sns.push_level(j, dx).unwrap();
    }
    let dq = sns.solve(variant).unwrap().to_vec();
    let scales = sns.reports().iter().map(|r| r.scale).collect();
    (dq, scales)
}

#[test]
fn basic_sns_takes_the_closed_form_when_one_freedom_is_left() {
    // 6-row primary on 7 joints (one freedom) and the 6/3/1 stacks of the sns_ik sets:
    // the basic variant's saturation heuristic used to stop below the LP optimum on some
    // of these (by up to 0.064 on the harness's problems); it now gives the optimal
    // variant's answer, and never leaves the box
    let mut rng = SplitMix64::new(1212);
    let mut below = 0usize;
    for dims in [&[6][..], &[6, 3], &[6, 3, 1]] {
        for case in 0..200 {
            let p = random_levels(&mut rng, 7, dims, 12.0);
            let (dq_b, s_b) = solve(&p, SnsVariant::Basic);
            let (dq_o, s_o) = solve(&p, SnsVariant::Optimal);
            for (k, (b, o)) in s_b.iter().zip(&s_o).enumerate() {
                assert!(
                    (b - o).abs() <= 1e-12,
                    "{dims:?} case {case} level {k}: basic {b} optimal {o}"
                );
            }
            let diff = dq_b
                .iter()
                .zip(&dq_o)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(diff <= 1e-12, "{dims:?} case {case}: dq differ by {diff}");
            for (j, v) in dq_b.iter().enumerate() {
                assert!(
                    v.abs() <= p.hi[j] * (1.0 + 1e-12),
                    "joint {j} out of its box"
                );
            }
            below += usize::from(s_o[0] < 1.0);
        }
    }
    assert!(below > 100, "the problems must saturate ({below})");
}

#[test]
fn the_fixed_size_copies_agree_with_the_generic_one() {
    // n = 7 runs the copy compiled for 7 joints; the same problem with an 8th joint whose
    // column is zero and whose box is [−1e-300, 1e-300] (pinned) runs the generic copy
    // (through the simplex: two freedoms). Same primary scale to 1e-9, same first 7 joints
    // where the optimum is unique up to the 8th joint.
    let mut rng = SplitMix64::new(77);
    let mut scaled = 0usize;
    for case in 0..200 {
        let p = random_levels(&mut rng, 7, &[6], 12.0);
        let (dq7, s7) = solve(&p, SnsVariant::Optimal);
        let mut hi8 = p.hi.clone();
        hi8.push(1e-300);
        let levels8 = p
            .levels
            .iter()
            .map(|(j, dx)| {
                let j8: Vec<f64> = j
                    .chunks(7)
                    .flat_map(|row| row.iter().copied().chain([0.0]))
                    .collect();
                (j8, dx.clone())
            })
            .collect();
        let p8 = Problem {
            hi: hi8,
            levels: levels8,
        };
        let (dq8, s8) = solve(&p8, SnsVariant::Optimal);
        assert!(
            (s7[0] - s8[0]).abs() <= 1e-9,
            "case {case}: n = 7 copy {} generic {}",
            s7[0],
            s8[0]
        );
        // the task part J δ = s ẋ agrees (δ itself may be another optimal vertex)
        let (j, dx) = &p.levels[0];
        for (i, row) in j.chunks(7).enumerate() {
            let a: f64 = row.iter().zip(&dq7).map(|(x, y)| x * y).sum();
            let b: f64 = row.iter().zip(&dq8).map(|(x, y)| x * y).sum();
            assert!((a - s7[0] * dx[i]).abs() <= 1e-9 * (1.0 + dx[i].abs()));
            assert!((b - s8[0] * dx[i]).abs() <= 1e-9 * (1.0 + dx[i].abs()));
        }
        scaled += usize::from(s7[0] < 1.0);
    }
    assert!(scaled > 50, "the problems must scale ({scaled})");
}

/// Session 8 (issue 12, sns_base): the one-level path's LU keeps the rows in place and
/// marks the pivots in a mask, the first of equal |entries| winning. On Jacobians built to
/// tie (small integer entries, many equal in size; a signed permutation with the columns
/// reversed, so that every step picks a later joint) and on random ones of n = 2..=8
/// joints, with a box wide enough not to bind, q̇ must be the minimum-norm solution J⁺ẋ
/// (nalgebra's SVD pseudo-inverse) and the scale 1; with a box that binds, the box holds
/// and the level's scale equals the general path's (the same level pushed with one more
/// row of zeros, which sends it through Gram–Schmidt and the simplex).
#[test]
fn the_one_level_lu_gives_the_pseudo_inverse_on_ties_and_permutations() {
    use nalgebra::{DMatrix, DVector};
    let mut rng = SplitMix64::new(808);
    let mut cases: Vec<(usize, Vec<f64>, Vec<f64>)> = Vec::new();
    for n in 2..=8usize {
        let m = n - 1;
        // ties: integer entries in −3..=3, ((i + 4 (n − 1 − j) + 2 i j) mod 7) − 3, of full
        // rank for every n here (smallest singular value above 10⁻²)
        let j: Vec<f64> = (0..m * n)
            .map(|k| {
                let (i, c) = (k / n, n - 1 - k % n);
                ((i + 4 * c + 2 * i * (n - 1 - c)) % 7) as f64 - 3.0
            })
            .collect();
        let dx: Vec<f64> = (0..m).map(|i| 0.25 * (i as f64 + 1.0)).collect();
        cases.push((n, j, dx));
        // a permutation-like J: the identity's first m rows with the columns reversed
        let mut p = vec![0.0; m * n];
        for i in 0..m {
            p[i * n + (n - 1 - i)] = if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        cases.push((n, p, (0..m).map(|i| 0.5 - 0.1 * i as f64).collect()));
        for _ in 0..20 {
            let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-3.0, 3.0)).collect();
            cases.push((n, j, dx));
        }
    }
    for (case, (n, j, dx)) in cases.iter().enumerate() {
        let (n, m) = (*n, n - 1);
        let jm = DMatrix::from_row_slice(m, n, j);
        let want = jm.clone().pseudo_inverse(1e-14).unwrap() * DVector::from_column_slice(dx);
        let big = 1e3 * (1.0 + want.amax());
        let mut sns = SnsSolver::new(n, m, 1).unwrap();
        sns.set_bounds(&vec![-big; n], &vec![big; n]).unwrap();
        sns.push_level(j, dx).unwrap();
        let q = sns.solve(SnsVariant::Basic).unwrap().to_vec();
        let scale = sns.reports()[0].scale;
        let err = q
            .iter()
            .zip(want.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            err <= 1e-12 * (1.0 + want.amax()) && scale == 1.0,
            "case {case} (n = {n}): |q̇ − J⁺ẋ| = {err:e}, scale {scale}"
        );
        // a binding box: the level's scale on the general path (m + 1 rows, one of them 0)
        let hi: Vec<f64> = (0..n)
            .map(|k| 0.3 * want.amax() * (1.0 + 0.1 * k as f64))
            .collect();
        let lo: Vec<f64> = hi.iter().map(|h| -h).collect();
        sns.set_bounds(&lo, &hi).unwrap();
        let q = sns.solve(SnsVariant::Optimal).unwrap().to_vec();
        let fast = sns.reports()[0].scale;
        assert!(
            q.iter()
                .zip(&lo)
                .zip(&hi)
                .all(|((v, l), h)| *v >= l - 1e-12 && *v <= h + 1e-12),
            "case {case}: box left"
        );
        let mut general = SnsSolver::new(n, n, 1).unwrap();
        general.set_bounds(&lo, &hi).unwrap();
        let mut jz = j.clone();
        jz.extend(std::iter::repeat_n(0.0, n));
        let mut dz = dx.clone();
        dz.push(0.0);
        general.push_level(&jz, &dz).unwrap();
        general.solve(SnsVariant::Optimal).unwrap();
        let slow = general.reports()[0].scale;
        assert!(
            (fast - slow).abs() <= 1e-9,
            "case {case} (n = {n}): scale {fast} on the one-level path, {slow} on the general one"
        );
    }
}
