//! Issue 12 §3 (session 6): the HQP with the incremental null-space factor on large and
//! degenerate hierarchies: clarabel level by level gives the same optimal slacks (to 1e-8)
//! at n = 7…50 with 50…300 rows, feasible, infeasible and degenerate (duplicate and parallel
//! rows, rank-deficient levels); warm starts change nothing; the iteration cap is reported.

#[path = "hqp6_problems.rs"]
mod problems;

use nullspace::redundancy::hqp::{HqpSolver, HqpStatus, RowState};
use problems::{Hierarchy, Kind, clarabel_lexicographic, level_slack, random_hierarchy};

/// Solves `h` cold and checks it against clarabel level by level; returns how many levels
/// were infeasible.
fn check(h: &Hierarchy, what: &str) -> usize {
    let mut hqp = problems::solver_for(h);
    hqp.warm_start = false;
    let q = hqp.solve().unwrap().to_vec();
    let (norms, q_ref) = clarabel_lexicographic(h);
    let mut infeasible = 0;
    for (k, (rep, want)) in hqp.reports().iter().zip(&norms).enumerate() {
        assert_ne!(rep.status, HqpStatus::IterationLimit, "{what} level {k}");
        assert!(
            (rep.slack_norm - want).abs() <= 1e-8 * (1.0 + want),
            "{what} level {k}: slack {} vs clarabel {want}",
            rep.slack_norm
        );
        let own = level_slack(h, k, &q);
        assert!(
            (own - rep.slack_norm).abs() < 1e-9 * (1.0 + own),
            "{what} level {k}: {own} at the answer, {} after the level",
            rep.slack_norm
        );
        infeasible += usize::from(rep.status == HqpStatus::Infeasible);
    }
    if let Some(q_ref) = q_ref {
        let dq = q
            .iter()
            .zip(&q_ref)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(dq < 1e-6, "{what}: q̇ differs from clarabel's by {dq}");
    }
    if let Some((lo, hi)) = &h.bounds {
        for j in 0..h.n {
            assert!(
                lo[j] - 1e-12 <= q[j] && q[j] <= hi[j] + 1e-12,
                "{what} joint {j}"
            );
        }
    }
    infeasible
}

#[test]
fn large_hierarchies_give_clarabels_slacks_level_by_level() {
    let mut infeasible = 0;
    for (n, rows, kind, seed) in [
        (7, 50, Kind::Feasible, 1),
        (7, 150, Kind::Infeasible, 2),
        (20, 150, Kind::Feasible, 3),
        (20, 150, Kind::Infeasible, 4),
        (50, 300, Kind::Feasible, 5),
        (50, 300, Kind::Infeasible, 6),
    ] {
        let h = random_hierarchy(n, rows, 3, kind, seed);
        infeasible += check(&h, &format!("n = {n}, {rows} rows, {kind:?}, seed {seed}"));
    }
    // the infeasible hierarchies really are: every one of their levels has a slack
    assert!(infeasible >= 6, "{infeasible} infeasible levels");
}

#[test]
fn degenerate_hierarchies_give_clarabels_slacks_level_by_level() {
    // duplicate rows, scaled copies (parallel, with conflicting targets) and combinations of
    // two rows (rank-deficient levels), at sizes from tiny to n = 50 / 300 rows
    let mut cases = 0;
    for seed in 0..12u64 {
        let n = 3 + (seed as usize * 7) % 12;
        let rows = 6 + (seed as usize * 13) % 40;
        let h = random_hierarchy(n, rows, 1 + seed as usize % 3, Kind::Degenerate, 100 + seed);
        check(&h, &format!("degenerate n = {n}, {rows} rows, seed {seed}"));
        cases += 1;
    }
    let h = random_hierarchy(50, 300, 3, Kind::Degenerate, 7);
    check(&h, "degenerate n = 50, 300 rows");
    assert_eq!(cases, 12);
}

#[test]
fn a_level_of_duplicate_rows_with_conflicting_targets_splits_the_difference() {
    // q̇1 = 1 and q̇1 = 3 (the same row twice), and 2 q̇1 = 8 (parallel): least squares
    // q̇1 = (1 + 3 + 2·8)/(1 + 1 + 4) = 10/3; q̇2 stays free (minimum norm 0)
    let mut hqp = HqpSolver::new(2, 3, 1).unwrap();
    hqp.push_equality_level(&[1.0, 0.0, 1.0, 0.0, 2.0, 0.0], &[1.0, 3.0, 8.0])
        .unwrap();
    let q = hqp.solve().unwrap().to_vec();
    assert!(
        (q[0] - 10.0 / 3.0).abs() < 1e-12 && q[1].abs() < 1e-12,
        "{q:?}"
    );
    let r = (10.0f64 / 3.0 - 1.0).powi(2)
        + (10.0f64 / 3.0 - 3.0).powi(2)
        + (20.0f64 / 3.0 - 8.0).powi(2);
    assert!((hqp.reports()[0].slack_norm - r.sqrt()).abs() < 1e-12);
    assert_eq!(hqp.reports()[0].status, HqpStatus::Infeasible);
}

#[test]
fn warm_starts_on_large_hierarchies_never_change_the_answer() {
    for (n, rows, kind, seed) in [
        (50, 300, Kind::Infeasible, 8),
        (20, 150, Kind::Feasible, 9),
        (50, 300, Kind::Degenerate, 10),
    ] {
        let h = random_hierarchy(n, rows, 3, kind, seed);
        let mut warm = problems::solver_for(&h);
        let mut cold = problems::solver_for(&h);
        cold.warm_start = false;
        warm.solve().unwrap();
        let mut rng = nullspace::rng::SplitMix64::new(seed);
        for step in 0..4 {
            let mut g = h.clone();
            for r in g.levels.iter_mut().flatten() {
                let d = rng.uniform(-1e-3, 1e-3);
                r.lo += d;
                r.hi += d;
            }
            problems::load(&mut warm, &g);
            problems::load(&mut cold, &g);
            let w = warm.solve().unwrap().to_vec();
            let c = cold.solve().unwrap().to_vec();
            let d = w
                .iter()
                .zip(&c)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                d < 1e-9,
                "n = {n}, {kind:?}, step {step}: warm and cold differ by {d}"
            );
            for (a, b) in warm.reports().iter().zip(cold.reports()) {
                assert!((a.slack_norm - b.slack_norm).abs() < 1e-9 * (1.0 + b.slack_norm));
                assert_eq!(a.status, b.status);
            }
            let (wi, ci): (usize, usize) = (
                warm.reports().iter().map(|r| r.iterations).sum(),
                cold.reports().iter().map(|r| r.iterations).sum(),
            );
            assert!(
                wi <= ci,
                "n = {n}, {kind:?}: warm {wi} iterations, cold {ci}"
            );
        }
    }
}

#[test]
fn the_iteration_cap_is_reported_and_the_answer_stays_in_the_box() {
    let h = random_hierarchy(50, 300, 3, Kind::Infeasible, 11);
    let mut hqp = problems::solver_for(&h);
    hqp.warm_start = false;
    hqp.max_iterations = Some(3);
    let q = hqp.solve().unwrap().to_vec();
    assert!(
        hqp.reports()
            .iter()
            .any(|r| r.status == HqpStatus::IterationLimit && r.iterations == 3),
        "{:?}",
        hqp.reports()
    );
    assert!(q.iter().all(|x| x.is_finite() && x.abs() <= 1.0 + 1e-12));
    // without the cap, the same problem converges
    hqp.max_iterations = None;
    hqp.solve().unwrap();
    assert!(
        hqp.reports()
            .iter()
            .all(|r| r.status != HqpStatus::IterationLimit)
    );
    assert!(hqp.box_states().iter().any(|s| *s != RowState::Inactive));
}
