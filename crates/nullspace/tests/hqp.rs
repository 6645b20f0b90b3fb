//! Issue 12 §3: the hierarchical QP against clarabel solved level by level (random feasible
//! and infeasible hierarchies, fixed seeds), identities with the priority solver and the
//! box, warm starts.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use nullspace::redundancy::hqp::{HqpSolver, HqpStatus, RowState};
use nullspace::redundancy::{PrioritySettings, PrioritySolver};
use nullspace::rng::SplitMix64;

/// A row `lo ≤ a q̇ ≤ hi` (lo = hi: equality).
#[derive(Clone, Debug)]
struct Row {
    a: Vec<f64>,
    lo: f64,
    hi: f64,
}

#[derive(Clone, Debug)]
struct Hierarchy {
    n: usize,
    levels: Vec<Vec<Row>>,
    bounds: Option<(Vec<f64>, Vec<f64>)>,
}

/// A random hierarchy: 1–4 levels of 1–5 rows, each row an equality or a one- or two-sided
/// inequality; some levels rank-deficient (a row repeated or a combination of two others);
/// `infeasible` puts targets far outside what the box allows.
fn random_hierarchy(rng: &mut SplitMix64, infeasible: bool, with_box: bool) -> Hierarchy {
    let n = 2 + rng.below(6);
    let k = 1 + rng.below(4);
    let scale = if infeasible { 20.0 } else { 1.0 };
    let mut levels = Vec::new();
    for _ in 0..k {
        let m = 1 + rng.below(5);
        let mut rows: Vec<Row> = Vec::new();
        for i in 0..m {
            let a: Vec<f64> = if i >= 2 && rng.below(4) == 0 {
                // a combination of two earlier rows: rank deficient
                let (c1, c2) = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
                (0..n)
                    .map(|j| c1 * rows[0].a[j] + c2 * rows[1].a[j])
                    .collect()
            } else {
                (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect()
            };
            let centre = rng.uniform(-scale, scale);
            let (lo, hi) = match rng.below(4) {
                0 | 1 => (centre, centre),
                2 => (centre, centre + rng.uniform(0.1, 2.0)),
                _ if rng.below(2) == 0 => (centre, f64::INFINITY),
                _ => (f64::NEG_INFINITY, centre),
            };
            rows.push(Row { a, lo, hi });
        }
        levels.push(rows);
    }
    let bounds = with_box.then(|| {
        let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.3, 2.0)).collect();
        let lo: Vec<f64> = hi.iter().map(|h| -h * rng.uniform(0.2, 1.0)).collect();
        (lo, hi)
    });
    Hierarchy { n, levels, bounds }
}

fn load(hqp: &mut HqpSolver, h: &Hierarchy) {
    hqp.clear_levels();
    match &h.bounds {
        Some((lo, hi)) => hqp.set_bounds(lo, hi).unwrap(),
        None => hqp.clear_bounds(),
    }
    for rows in &h.levels {
        let j: Vec<f64> = rows.iter().flat_map(|r| r.a.clone()).collect();
        let lo: Vec<f64> = rows.iter().map(|r| r.lo).collect();
        let hi: Vec<f64> = rows.iter().map(|r| r.hi).collect();
        hqp.push_level(&j, &lo, &hi).unwrap();
    }
}

/// clarabel's tolerances (gap and feasibility).
const CLARABEL_TOL: f64 = 1e-12;

fn total_rows(h: &Hierarchy) -> usize {
    h.levels.iter().map(Vec::len).sum()
}

/// Constraint rows of the clarabel problems, `A z + s = b, s ∈ K`, built one cone at a time.
#[derive(Default)]
struct Rows {
    triplets: (Vec<usize>, Vec<usize>, Vec<f64>),
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Rows {
    fn push(&mut self, entries: &[(usize, f64)], b: f64) {
        let r = self.b.len();
        for &(c, v) in entries {
            if v != 0.0 {
                self.triplets.0.push(r);
                self.triplets.1.push(c);
                self.triplets.2.push(v);
            }
        }
        self.b.push(b);
    }
    /// `entries · z = b`
    fn eq(&mut self, entries: &[(usize, f64)], b: f64) {
        self.push(entries, b);
        self.cones.push(ZeroConeT(1));
    }
    /// `entries · z ≤ b`
    fn le(&mut self, entries: &[(usize, f64)], b: f64) {
        self.push(entries, b);
        self.cones.push(NonnegativeConeT(1));
    }
}

/// Lexicographic reference by clarabel: variables z = (q̇, one slack per row of the levels
/// up to k). Level k minimises ½‖w_k‖² subject to the box, every row `lo ≤ a q̇ − w ≤ hi`,
/// and the slacks of the levels above fixed at their optimum (the slacks of clarabel's q̇ of
/// that level, `a q̇ − clamp(a q̇, lo, hi)`, so that the fixed set is never empty). Returns the slack norms per level and the final q̇ (minimum norm with
/// every slack fixed).
fn clarabel_lexicographic(h: &Hierarchy) -> (Vec<f64>, Option<Vec<f64>>) {
    let n = h.n;
    let nw = total_rows(h);
    let nv = n + nw;
    let mut fixed: Vec<f64> = Vec::new();
    let mut norms = Vec::new();
    let mut qdot = None;
    for k in 0..=h.levels.len() {
        let last = k == h.levels.len();
        let upto = if last { h.levels.len() } else { k + 1 };
        let mut rows = Rows::default();
        let mut w = 0;
        for rowsk in &h.levels[..upto] {
            for r in rowsk {
                let mut e: Vec<(usize, f64)> = r.a.iter().copied().enumerate().collect();
                e.push((n + w, -1.0));
                if r.lo == r.hi {
                    rows.eq(&e, r.lo);
                } else {
                    if r.hi.is_finite() {
                        rows.le(&e, r.hi);
                    }
                    if r.lo.is_finite() {
                        let neg: Vec<(usize, f64)> = e.iter().map(|&(c, v)| (c, -v)).collect();
                        rows.le(&neg, -r.lo);
                    }
                }
                w += 1;
            }
        }
        if let Some((lo, hi)) = &h.bounds {
            for j in 0..n {
                rows.le(&[(j, 1.0)], hi[j]);
                rows.le(&[(j, -1.0)], -lo[j]);
            }
        }
        for (i, v) in fixed.iter().enumerate() {
            rows.eq(&[(n + i, 1.0)], *v);
        }
        // objective: ½‖w_k‖² (or ½‖q̇‖² last); unused slacks get a tiny weight to stay bounded
        let start = fixed.len();
        let end = if last { start } else { w };
        let mut pdiag = vec![0.0; nv];
        if last {
            pdiag[..n].iter_mut().for_each(|x| *x = 1.0);
        } else {
            pdiag[n + start..n + end].iter_mut().for_each(|x| *x = 1.0);
        }
        for x in &mut pdiag[n + w..] {
            *x = 1.0; // slacks of lower levels: not in any constraint, pinned at 0
        }
        let p = CscMatrix::new_from_triplets(
            nv,
            nv,
            (0..nv).collect(),
            (0..nv).collect(),
            pdiag.clone(),
        );
        let a = CscMatrix::new_from_triplets(
            rows.b.len(),
            nv,
            rows.triplets.0,
            rows.triplets.1,
            rows.triplets.2,
        );
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: CLARABEL_TOL,
            tol_gap_rel: CLARABEL_TOL,
            tol_feas: CLARABEL_TOL,
            tol_ktratio: 1e-8,
            max_iter: 400,
            ..DefaultSettings::default()
        };
        let q = vec![0.0; nv];
        let mut solver = DefaultSolver::new(&p, &q, &a, &rows.b, &rows.cones, settings).unwrap();
        solver.solve();
        assert!(
            matches!(
                solver.solution.status,
                SolverStatus::Solved
                    | SolverStatus::AlmostSolved
                    | SolverStatus::InsufficientProgress
                    | SolverStatus::MaxIterations
            ),
            "clarabel level {k}: {:?}",
            solver.solution.status
        );
        let z = solver.solution.x.clone();
        if last {
            // the fixed slacks of different levels come from different clarabel points, so
            // the last problem can be inconsistent at clarabel's accuracy: compare q̇ only
            // when clarabel solved it
            qdot = matches!(
                solver.solution.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            )
            .then(|| z[..n].to_vec());
        } else {
            // the slacks of clarabel's q̇ itself: consistent, so fixing them is feasible
            let wk: Vec<f64> = h.levels[k].iter().map(|r| row_slack(r, &z[..n])).collect();
            norms.push(wk.iter().map(|x| x * x).sum::<f64>().sqrt());
            fixed.extend_from_slice(&wk);
        }
    }
    (norms, qdot)
}

fn row_slack(r: &Row, q: &[f64]) -> f64 {
    let v: f64 = r.a.iter().zip(q).map(|(a, b)| a * b).sum();
    v - v.clamp(r.lo, r.hi)
}

/// Returns (levels compared, infeasible levels, final q̇ compared).
fn check_against_clarabel(seed: u64, infeasible: bool, with_box: bool) -> (usize, usize, usize) {
    let mut rng = SplitMix64::new(seed);
    let (mut compared, mut infeasible_levels, mut unique) = (0, 0, 0);
    for case in 0..40 {
        let h = random_hierarchy(&mut rng, infeasible, with_box);
        let mut hqp = HqpSolver::new(h.n, total_rows(&h), h.levels.len()).unwrap();
        load(&mut hqp, &h);
        let q = hqp.solve().unwrap().to_vec();
        let (norms, q_ref) = clarabel_lexicographic(&h);
        let what = format!("seed {seed} case {case} (n = {}, {h:?})", h.n);
        for (k, (rep, want)) in hqp.reports().iter().zip(&norms).enumerate() {
            assert_ne!(rep.status, HqpStatus::IterationLimit, "{what} level {k}");
            assert!(
                (rep.slack_norm - want).abs() <= 1e-8 * (1.0 + want),
                "{what} level {k}: slack {} vs clarabel {want}",
                rep.slack_norm
            );
            let own: f64 = h.levels[k]
                .iter()
                .map(|r| row_slack(r, &q).powi(2))
                .sum::<f64>()
                .sqrt();
            // lower levels keep it (rows with slack below 1e-9 relative count as met)
            assert!(
                (own - rep.slack_norm).abs() < 1e-9 * (1.0 + own),
                "{what} level {k}: {own} at the answer, {} after the level",
                rep.slack_norm
            );
            if rep.status == HqpStatus::Infeasible {
                infeasible_levels += 1;
            }
            compared += 1;
        }
        // the regularised answer is unique; clarabel's is within its tolerance
        if let Some(q_ref) = q_ref {
            let dq: f64 = q
                .iter()
                .zip(&q_ref)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(dq < 1e-6, "{what}: q̇ {q:?} vs clarabel {q_ref:?}");
            unique += 1;
        }
        if let Some((lo, hi)) = &h.bounds {
            for j in 0..h.n {
                assert!(lo[j] - 1e-12 <= q[j] && q[j] <= hi[j] + 1e-12, "{what}");
            }
        }
    }
    (compared, infeasible_levels, unique)
}

#[test]
fn hqp_matches_clarabel_level_by_level_on_feasible_hierarchies() {
    let (compared, _, unique) = check_against_clarabel(11, false, false);
    assert!(
        compared >= 40 && unique >= 20,
        "{compared} levels, {unique} q̇ compared"
    );
    let (_, _, unique) = check_against_clarabel(12, false, true);
    assert!(unique >= 20, "{unique} q̇ compared");
}

#[test]
fn hqp_matches_clarabel_level_by_level_on_infeasible_hierarchies() {
    let (_, a, _) = check_against_clarabel(21, true, true);
    let (_, b, _) = check_against_clarabel(22, true, false);
    // the generator must really produce levels that cannot be met
    assert!(a + b >= 20, "only {} infeasible levels", a + b);
}

#[test]
fn hqp_equals_the_exact_priority_solver_on_equality_levels_without_box() {
    let mut rng = SplitMix64::new(31);
    for case in 0..60 {
        let n = 2 + rng.below(7);
        let dims: Vec<usize> = (0..1 + rng.below(4)).map(|_| 1 + rng.below(n)).collect();
        let mut ps = PrioritySolver::new(n, &dims, PrioritySettings::default()).unwrap();
        let mut hqp = HqpSolver::new(n, dims.iter().sum(), dims.len()).unwrap();
        for (k, &m) in dims.iter().enumerate() {
            let mut j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            if m >= 2 && case % 3 == 0 {
                let (head, tail) = j.split_at_mut(n);
                tail[..n].copy_from_slice(head); // a repeated row: rank deficient
            }
            let b: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let (pj, pb) = ps.level_mut(k).unwrap();
            pj.copy_from_slice(&j);
            pb.copy_from_slice(&b);
            hqp.push_equality_level(&j, &b).unwrap();
        }
        let mut want = vec![0.0; n];
        ps.solve(&mut want).unwrap();
        let got = hqp.solve().unwrap();
        let d = got
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-9, "case {case} dims {dims:?}: {got:?} vs {want:?}");
    }
}

#[test]
fn one_equality_level_with_box_respects_the_box_and_is_least_squares() {
    let mut rng = SplitMix64::new(41);
    for case in 0..100 {
        let n = 2 + rng.below(7);
        let m = 1 + rng.below(n);
        let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let b: Vec<f64> = (0..m).map(|_| rng.uniform(-6.0, 6.0)).collect();
        let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.2, 1.5)).collect();
        let lo: Vec<f64> = hi.iter().map(|h| -h).collect();
        let mut hqp = HqpSolver::new(n, m, 1).unwrap();
        hqp.set_bounds(&lo, &hi).unwrap();
        hqp.push_equality_level(&j, &b).unwrap();
        let q = hqp.solve().unwrap().to_vec();
        for i in 0..n {
            assert!(
                lo[i] - 1e-12 <= q[i] && q[i] <= hi[i] + 1e-12,
                "case {case}"
            );
        }
        // KKT of min ½‖J q̇ − b‖² in the box: the gradient points out of the box at bounds
        // and vanishes on free joints (to rounding)
        let r: Vec<f64> = (0..m)
            .map(|i| (0..n).map(|c| j[i * n + c] * q[c]).sum::<f64>() - b[i])
            .collect();
        let states = hqp.box_states();
        for c in 0..n {
            let g: f64 = (0..m).map(|i| j[i * n + c] * r[i]).sum();
            match states[c] {
                RowState::AtLower => assert!(g >= -1e-9, "case {case} joint {c}: {g}"),
                RowState::AtUpper => assert!(g <= 1e-9, "case {case} joint {c}: {g}"),
                _ => assert!(g.abs() < 1e-9, "case {case} joint {c}: {g}"),
            }
        }
    }
}

#[test]
fn warm_starts_never_change_the_answer() {
    let mut rng = SplitMix64::new(51);
    for case in 0..60 {
        let h = random_hierarchy(&mut rng, case % 2 == 0, case % 3 != 0);
        let mut warm = HqpSolver::new(h.n, total_rows(&h), h.levels.len()).unwrap();
        load(&mut warm, &h);
        warm.solve().unwrap();
        // a perturbed problem of the same shape, then the original again
        let mut h2 = h.clone();
        for r in h2.levels.iter_mut().flatten() {
            r.a.iter_mut().for_each(|x| *x += rng.uniform(-0.05, 0.05));
        }
        load(&mut warm, &h2);
        let w2 = warm.solve().unwrap().to_vec();
        let mut cold = HqpSolver::new(h.n, total_rows(&h), h.levels.len()).unwrap();
        cold.warm_start = false;
        load(&mut cold, &h2);
        let c2 = cold.solve().unwrap().to_vec();
        let d = w2
            .iter()
            .zip(&c2)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-9, "case {case}: warm {w2:?} cold {c2:?}");
        for (a, b) in warm.reports().iter().zip(cold.reports()) {
            assert!((a.slack_norm - b.slack_norm).abs() < 1e-9, "case {case}");
            assert_eq!(a.status, b.status, "case {case}");
        }
        // the identical problem again: same answer
        let w3 = warm.solve().unwrap().to_vec();
        let d = w3
            .iter()
            .zip(&c2)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-9, "case {case}: repeated warm {w3:?} vs {c2:?}");
    }
}

#[test]
fn hqp_reports_and_rejects_bad_input() {
    let mut hqp = HqpSolver::new(2, 3, 2).unwrap();
    let e = hqp
        .push_level(&[1.0, 0.0], &[f64::NAN], &[1.0])
        .unwrap_err();
    assert!(e.to_string().contains("level 1 row 0"), "{e}");
    let e = hqp
        .push_equality_level(&[1.0, f64::INFINITY], &[1.0])
        .unwrap_err();
    assert!(e.to_string().contains("Jacobian"), "{e}");
    let e = hqp.push_level(&[1.0; 8], &[0.0; 4], &[1.0; 4]).unwrap_err();
    assert!(e.to_string().contains("capacity"), "{e}");
    assert!(hqp.set_bounds(&[0.0], &[1.0]).is_err());
    // an unreachable primary: status infeasible, slack reported, never NaN
    hqp.set_bounds(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    hqp.push_equality_level(&[1.0, 1.0], &[10.0]).unwrap();
    hqp.push_level(&[1.0, -1.0], &[f64::NEG_INFINITY], &[-3.0])
        .unwrap();
    let q = hqp.solve().unwrap().to_vec();
    assert!(q.iter().all(|x| x.is_finite()));
    let r = hqp.reports();
    assert_eq!(r[0].status, HqpStatus::Infeasible);
    assert!((r[0].slack_norm - 8.0).abs() < 1e-12);
    assert_eq!(r[1].status, HqpStatus::Infeasible);
    assert!((r[1].slack_norm - 3.0).abs() < 1e-12);
    assert_eq!(hqp.row_states()[1], RowState::AboveUpper);
    assert_eq!(hqp.box_states(), &[RowState::AtUpper, RowState::AtUpper]);
}
