//! Session 5 work on the SNS/HQP solvers (issue 12): the first level of n − 1 rows takes an
//! LU fast path that keeps W as its null vector, and must give what the general path gives;
//! the HQP drops a working constraint by a factor update; the structured errors of the
//! solvers and of the acceleration box.

use nullspace::Error;
use nullspace::redundancy::bounds::{JointLimitsView, acceleration_box};
use nullspace::redundancy::hqp::HqpSolver;
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;

const VARIANTS: [SnsVariant; 2] = [SnsVariant::Basic, SnsVariant::Optimal];

/// A level: row-major J, target, optional drift.
type Level = (Vec<f64>, Vec<f64>, Option<Vec<f64>>);

fn load(sns: &mut SnsSolver, hi: &[f64], levels: &[Level]) {
    let lo: Vec<f64> = hi.iter().map(|h| -h).collect();
    sns.clear_levels();
    sns.set_bounds(&lo, hi).unwrap();
    for (j, dx, d) in levels {
        match d {
            Some(d) => sns.push_level_with_drift(j, dx, d).unwrap(),
            None => sns.push_level(j, dx).unwrap(),
        }
    }
}

/// q̇ and the primary scale of `levels`.
fn solve(n: usize, hi: &[f64], levels: &[Level], variant: SnsVariant) -> (Vec<f64>, Vec<f64>) {
    let mut sns = SnsSolver::new(n, n - 1, levels.len()).unwrap();
    load(&mut sns, hi, levels);
    let dq = sns.solve(variant).unwrap().to_vec();
    let scales = sns.reports().iter().map(|r| r.scale).collect();
    (dq, scales)
}

fn uniform(rng: &mut SplitMix64, len: usize, a: f64) -> Vec<f64> {
    (0..len).map(|_| rng.uniform(-a, a)).collect()
}

fn apply(j: &[f64], x: &[f64]) -> Vec<f64> {
    j.chunks(x.len())
        .map(|r| r.iter().zip(x).map(|(a, b)| a * b).sum())
        .collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn a_first_level_of_n_minus_one_rows_gives_what_the_general_path_gives() {
    // the 6-row first level on 7 joints takes the LU fast path; the same level with its
    // first row repeated (7 rows of rank 6, a consistent target) takes the Gram–Schmidt
    // path to the same closed form: the same LP, the same minimum-norm answer. A second
    // level of 1 row without drift (closed form on the null vector) or with a drift that
    // s = 0 may not fit (the simplex, which needs the rows of W the fast path does not
    // store)
    let mut rng = SplitMix64::new(55);
    let n = 7;
    let mut infeasible = 0;
    for case in 0..400 {
        let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
        let j1 = uniform(&mut rng, 6 * n, 2.0);
        let a = if case % 4 == 0 { 0.05 } else { 20.0 };
        let dx1 = uniform(&mut rng, 6, a);
        let j2 = uniform(&mut rng, n, 2.0);
        let dx2 = uniform(&mut rng, 1, 30.0);
        let drift = (case % 2 == 1).then(|| uniform(&mut rng, 1, 60.0));
        let (mut j1d, mut dx1d) = (j1.clone(), dx1.clone());
        j1d.extend_from_slice(&j1[..n]);
        dx1d.push(dx1[0]);
        let whole: Vec<Level> = vec![
            (j1.clone(), dx1.clone(), None),
            (j2.clone(), dx2.clone(), drift.clone()),
        ];
        let dup: Vec<Level> = vec![(j1d, dx1d, None), (j2, dx2, drift)];
        for v in VARIANTS {
            let mut fast = SnsSolver::new(n, n, 2).unwrap();
            load(&mut fast, &hi, &whole);
            let dq_w = fast.solve(v).unwrap().to_vec();
            let mut general = SnsSolver::new(n, n, 2).unwrap();
            load(&mut general, &hi, &dup);
            let dq_d = general.solve(v).unwrap().to_vec();
            let d = max_diff(&dq_w, &dq_d);
            assert!(d <= 1e-9, "case {case} {v:?}: dq differ by {d}");
            let (rw, rd) = (fast.reports(), general.reports());
            for k in 0..2 {
                assert!(
                    (rw[k].scale - rd[k].scale).abs() <= 1e-9,
                    "case {case} level {k}: {rw:?} vs {rd:?}"
                );
                assert_eq!(rw[k].infeasible, rd[k].infeasible, "case {case} level {k}");
            }
            assert_eq!((rw[0].rank, rd[0].rank), (6, 6));
            infeasible += usize::from(rw[1].infeasible);
            // the primary task keeps its direction, the box is kept
            let r = apply(&j1, &dq_w)
                .iter()
                .zip(&dx1)
                .fold(0.0f64, |m, (x, t)| m.max((x - rw[0].scale * t).abs()));
            assert!(r <= 1e-9, "case {case}: J q̇ − s ẋ = {r}");
            for (x, h) in dq_w.iter().zip(&hi) {
                assert!(x.abs() <= h * (1.0 + 1e-12));
            }
        }
    }
    assert!(
        infeasible > 20,
        "only {infeasible} infeasible second levels"
    );
}

#[test]
fn a_scaled_first_level_of_n_minus_one_rows_keeps_its_direction_and_the_box() {
    // large targets: the fast path's scale, direction and box on the sns_ik-like problems,
    // and what the rank-deficient first level (rank 5, the fast path refuses it) gives
    let mut rng = SplitMix64::new(56);
    let n = 7;
    for case in 0..300 {
        let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
        let mut j1 = uniform(&mut rng, 6 * n, 2.0);
        if case % 3 == 0 {
            // row 6 = row 1 + row 2: rank 5
            for c in 0..n {
                j1[5 * n + c] = j1[c] + j1[n + c];
            }
        }
        let mut dx1 = uniform(&mut rng, 6, 20.0);
        if case % 3 == 0 {
            dx1[5] = dx1[0] + dx1[1]; // consistent
        }
        let levels: Vec<Level> = vec![(j1.clone(), dx1.clone(), None)];
        for v in VARIANTS {
            let (dq, s) = solve(n, &hi, &levels, v);
            let jq = apply(&j1, &dq);
            let r = jq
                .iter()
                .zip(&dx1)
                .fold(0.0f64, |m, (a, b)| m.max((a - s[0] * b).abs()));
            assert!(r <= 1e-9, "case {case} {v:?}: J q̇ − s ẋ = {r}");
            assert!(s[0] > 0.0 && s[0] <= 1.0, "case {case}: scale {}", s[0]);
            for (x, h) in dq.iter().zip(&hi) {
                assert!(
                    x.abs() <= h * (1.0 + 1e-12),
                    "case {case}: {x} outside ±{h}"
                );
            }
        }
    }
}

#[test]
fn hqp_removing_working_constraints_keeps_the_answer_of_a_fresh_factorisation() {
    // one level of many inequalities that the active-set loop adds and then releases
    // (the starting point violates the interval of most rows): the answer satisfies every
    // feasible row, and the final problem is the minimum-norm point, which a second solve
    // from the answer (warm, other working sets) reproduces
    let mut rng = SplitMix64::new(57);
    let n = 12;
    let rows = 40;
    let mut removals_seen = false;
    for _case in 0..20 {
        let j = uniform(&mut rng, rows * n, 1.0);
        let mut lo = Vec::new();
        let mut hi = Vec::new();
        for _ in 0..rows {
            let c = rng.uniform(-0.5, 0.5);
            lo.push(c - 0.3);
            hi.push(c + 0.3);
        }
        let mut hqp = HqpSolver::new(n, rows, 1).unwrap();
        hqp.warm_start = false;
        hqp.set_bounds(&vec![-1.0; n], &vec![1.0; n]).unwrap();
        hqp.push_level(&j, &lo, &hi).unwrap();
        let cold = hqp.solve().unwrap().to_vec();
        let report = hqp.reports()[0];
        removals_seen |= report.iterations > report.active + 1;
        let mut again = HqpSolver::new(n, rows, 1).unwrap();
        again.set_bounds(&vec![-1.0; n], &vec![1.0; n]).unwrap();
        again.push_level(&j, &lo, &hi).unwrap();
        again.solve().unwrap();
        let warm = again.solve().unwrap().to_vec();
        assert!(max_diff(&cold, &warm) <= 1e-9, "{cold:?} vs {warm:?}");
        let slack = hqp.reports()[0].slack_norm;
        for (i, row) in j.chunks(n).enumerate() {
            let v: f64 = row.iter().zip(&cold).map(|(a, b)| a * b).sum();
            if slack == 0.0 {
                assert!(v >= lo[i] - 1e-9 && v <= hi[i] + 1e-9, "row {i}: {v}");
            }
        }
    }
    assert!(removals_seen, "no case released a working constraint");
}

#[test]
fn the_solvers_and_the_acceleration_box_give_structured_errors() {
    let mut sns = SnsSolver::new(2, 1, 1).unwrap();
    let e = sns.solve(SnsVariant::Basic).unwrap_err();
    assert!(matches!(e, Error::WorkspaceMismatch { .. }), "{e:?}");
    assert!(e.to_string().contains("no level loaded"), "{e}");
    let mut hqp = HqpSolver::new(2, 1, 1).unwrap();
    let e = hqp.solve().unwrap_err();
    assert!(matches!(e, Error::WorkspaceMismatch { .. }), "{e:?}");
    assert!(e.to_string().contains("no level loaded"), "{e}");
    let l = JointLimitsView {
        q_min: &[-1.0],
        q_max: &[1.0],
        v_min: &[-2.0],
        v_max: &[2.0],
        a_max: None,
    };
    let (mut lo, mut hi) = ([0.0], [0.0]);
    let e = acceleration_box(&l, &[0.0], &[0.0], 0.01, &mut lo, &mut hi).unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e:?}");
    assert!(e.to_string().contains("a_max"), "{e}");
}
