//! Session 10 work on the one-level SNS solve (issue 12): a level of n − 1 rows whose
//! minimum-norm solution `a = J⁺ ẋ` lies inside the box is the LP's optimum (s = 1, t = 0),
//! and the fixed-size path returns it without the polygon LP. These tests hold that shortcut
//! to the general path (Gram–Schmidt and the same closed form, reached by repeating a row),
//! on both sides of the boundary `a_j = hi_j`.

use nullspace::redundancy::sns::{SnsLevelReport, SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;

const VARIANTS: [SnsVariant; 2] = [SnsVariant::Basic, SnsVariant::Optimal];

fn uniform(rng: &mut SplitMix64, len: usize, a: f64) -> Vec<f64> {
    (0..len).map(|_| rng.uniform(-a, a)).collect()
}

/// A solver with the box [lo, hi] and one level (row-major J, target).
fn solver(lo: &[f64], hi: &[f64], j: &[f64], dx: &[f64]) -> SnsSolver {
    let mut sns = SnsSolver::new(hi.len(), dx.len(), 1).unwrap();
    sns.set_bounds(lo, hi).unwrap();
    sns.push_level(j, dx).unwrap();
    sns
}

/// The same level with its first row repeated (rank n − 1, consistent): the general path.
fn general(lo: &[f64], hi: &[f64], j: &[f64], dx: &[f64]) -> SnsSolver {
    let n = hi.len();
    let (mut jd, mut dxd) = (j.to_vec(), dx.to_vec());
    jd.extend_from_slice(&j[..n]);
    dxd.push(dx[0]);
    solver(lo, hi, &jd, &dxd)
}

/// Both paths solved with variant `v`: the fixed-size solver (for its saturated set) and its
/// dq, report; the general path's dq and report.
fn both(
    (lo, hi): (&[f64], &[f64]),
    j: &[f64],
    dx: &[f64],
    v: SnsVariant,
) -> (
    SnsSolver,
    Vec<f64>,
    SnsLevelReport,
    Vec<f64>,
    SnsLevelReport,
) {
    let mut fast = solver(lo, hi, j, dx);
    let dq = fast.solve(v).unwrap().to_vec();
    let rep = fast.reports()[0];
    let mut slow = general(lo, hi, j, dx);
    let dq_g = slow.solve(v).unwrap().to_vec();
    let rep_g = slow.reports()[0];
    (fast, dq, rep, dq_g, rep_g)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn a_fitting_level_is_the_minimum_norm_solution_of_the_general_path() {
    let mut rng = SplitMix64::new(1010);
    let mut fitted = 0usize;
    for n in [6usize, 7] {
        for case in 0..200 {
            let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
            let lo: Vec<f64> = (0..n).map(|_| -rng.uniform(0.5, 5.0)).collect();
            let j = uniform(&mut rng, (n - 1) * n, 2.0);
            let dx = uniform(&mut rng, n - 1, if case % 2 == 0 { 0.3 } else { 3.0 });
            for v in VARIANTS {
                let (_, dq, rep, dq_g, rep_g) = both((&lo, &hi), &j, &dx, v);
                assert!(
                    (rep.scale - rep_g.scale).abs() <= 1e-9,
                    "n {n} case {case} {v:?}: scale {} vs {}",
                    rep.scale,
                    rep_g.scale
                );
                let d = max_diff(&dq, &dq_g);
                assert!(d <= 1e-9, "n {n} case {case} {v:?}: dq differ by {d}");
                if rep.scale == 1.0 && rep.saturated == 0 {
                    // inside the box: J⁺ ẋ itself, to rounding of the general path
                    assert!(d <= 1e-12, "n {n} case {case} {v:?}: {d}");
                    assert!(rep.achieved && rep.residual <= 1e-12, "n {n} case {case}");
                    fitted += 1;
                }
            }
        }
    }
    assert!(fitted > 200, "the problems must fit ({fitted})");
}

#[test]
fn the_boundary_of_the_box_gives_the_same_answer_on_both_sides() {
    // a = J⁺ ẋ from an unbounded solve; then a bound is put exactly at a_j (a fits, with
    // equality: the shortcut, joint j saturated at its bound) and one step below it (a
    // does not fit: the polygon LP, which moves along the null space or scales)
    let mut rng = SplitMix64::new(1011);
    let n = 7;
    let mut shortcut = 0usize;
    for case in 0..100 {
        let j = uniform(&mut rng, (n - 1) * n, 2.0);
        let dx = uniform(&mut rng, n - 1, 1.0);
        let big = vec![1e3; n];
        let neg: Vec<f64> = big.iter().map(|b| -b).collect();
        let a = solver(&neg, &big, &j, &dx)
            .solve(SnsVariant::Basic)
            .unwrap()
            .to_vec();
        let k = case % n;
        for (at, below) in [(a[k], false), (a[k].next_down(), true)] {
            let (mut lo, mut hi) = (neg.clone(), big.clone());
            // the bound on the side of a_k; the other side keeps 0 inside the box
            if a[k] > 0.0 {
                hi[k] = at;
            } else {
                lo[k] = if below { a[k].next_up() } else { at };
            }
            for v in VARIANTS {
                let (fast, dq, rep, dq_g, rep_g) = both((&lo, &hi), &j, &dx, v);
                let d = max_diff(&dq, &dq_g);
                assert!(
                    d <= 1e-9,
                    "case {case} {v:?} below {below}: dq differ by {d}"
                );
                assert!((rep.scale - rep_g.scale).abs() <= 1e-9);
                for i in 0..n {
                    assert!(lo[i] <= dq[i] && dq[i] <= hi[i], "case {case}: joint {i}");
                }
                if !below {
                    // exactly a, the bound met with equality and flagged
                    assert_eq!(rep.scale, 1.0, "case {case} {v:?}");
                    assert_eq!(dq, a, "case {case} {v:?}");
                    assert!(fast.saturated(0)[k], "case {case} {v:?}: joint {k}");
                    shortcut += 1;
                }
            }
        }
    }
    assert_eq!(shortcut, 200);
}
