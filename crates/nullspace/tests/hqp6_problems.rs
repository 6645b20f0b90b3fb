//! Large random hierarchies for the HQP (issue 12 §3, §5): n joints, a few hundred rows over
//! three levels, feasible or infeasible, optionally degenerate (duplicate and parallel rows,
//! rank-deficient levels), fixed seeds; and the reference solution by clarabel, level by
//! level. Shared by `tests/hqp6.rs` and `benches/hqp.rs` (`#[path]`).

#![allow(dead_code)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};
use nullspace::redundancy::hqp::HqpSolver;
use nullspace::rng::SplitMix64;

/// A row `lo ≤ a q̇ ≤ hi` (lo = hi: equality).
#[derive(Clone, Debug)]
pub struct Row {
    pub a: Vec<f64>,
    pub lo: f64,
    pub hi: f64,
}

/// Levels of rows under a box.
#[derive(Clone, Debug)]
pub struct Hierarchy {
    pub n: usize,
    pub levels: Vec<Vec<Row>>,
    pub bounds: Option<(Vec<f64>, Vec<f64>)>,
}

impl Hierarchy {
    pub fn rows(&self) -> usize {
        self.levels.iter().map(Vec::len).sum()
    }
}

/// How the rows are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Every row holds at one q̇₀ inside the box.
    Feasible,
    /// Targets far outside what the box allows.
    Infeasible,
    /// Infeasible, plus duplicate rows, parallel rows (scaled copies, with the same or a
    /// conflicting target) and rows that are combinations of two others (rank-deficient
    /// levels).
    Degenerate,
}

/// `rows` rows over `levels` levels (about 40 % equalities, 30 % two-sided, 30 % one-sided),
/// box `|q̇_j| ≤ 1`.
pub fn random_hierarchy(n: usize, rows: usize, levels: usize, kind: Kind, seed: u64) -> Hierarchy {
    let mut rng = SplitMix64::new(seed);
    let x0: Vec<f64> = (0..n).map(|_| rng.uniform(-0.5, 0.5)).collect();
    let mut out = Vec::new();
    for k in 0..levels {
        let m = rows / levels + usize::from(k < rows % levels);
        let mut level: Vec<Row> = Vec::with_capacity(m);
        for i in 0..m {
            let pick = rng.below(10);
            let a: Vec<f64> = if kind == Kind::Degenerate && i >= 2 && pick < 4 {
                let (r1, r2) = (rng.below(i), rng.below(i));
                let (c1, c2) = (rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0));
                match pick {
                    0 => level[r1].a.clone(),
                    1 => level[r1].a.iter().map(|x| c1 * x).collect(),
                    _ => (0..n)
                        .map(|j| c1 * level[r1].a[j] + c2 * level[r2].a[j])
                        .collect(),
                }
            } else {
                (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect()
            };
            let v: f64 = match kind {
                Kind::Feasible => a.iter().zip(&x0).map(|(p, q)| p * q).sum(),
                _ => rng.uniform(-3.0, 3.0) * (n as f64).sqrt(),
            };
            let (lo, hi) = match rng.below(10) {
                0..=3 => (v, v),
                4..=6 => (v - rng.uniform(0.0, 0.5), v + rng.uniform(0.0, 0.5)),
                7 | 8 => (v - rng.uniform(0.0, 0.5), f64::INFINITY),
                _ => (f64::NEG_INFINITY, v + rng.uniform(0.0, 0.5)),
            };
            level.push(Row { a, lo, hi });
        }
        out.push(level);
    }
    Hierarchy {
        n,
        levels: out,
        bounds: Some((vec![-1.0; n], vec![1.0; n])),
    }
}

/// Loads `h` into `hqp` (sized for it).
pub fn load(hqp: &mut HqpSolver, h: &Hierarchy) {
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

/// A solver sized for `h`, loaded.
pub fn solver_for(h: &Hierarchy) -> HqpSolver {
    let mut hqp = HqpSolver::new(h.n, h.rows(), h.levels.len()).unwrap();
    load(&mut hqp, h);
    hqp
}

pub fn row_slack(r: &Row, q: &[f64]) -> f64 {
    let v: f64 = r.a.iter().zip(q).map(|(a, b)| a * b).sum();
    v - v.clamp(r.lo, r.hi)
}

/// ‖w_k‖ of level k at q̇.
pub fn level_slack(h: &Hierarchy, k: usize, q: &[f64]) -> f64 {
    h.levels[k]
        .iter()
        .map(|r| row_slack(r, q).powi(2))
        .sum::<f64>()
        .sqrt()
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
    fn eq(&mut self, entries: &[(usize, f64)], b: f64) {
        self.push(entries, b);
        self.cones.push(ZeroConeT(1));
    }
    fn le(&mut self, entries: &[(usize, f64)], b: f64) {
        self.push(entries, b);
        self.cones.push(NonnegativeConeT(1));
    }
}

/// The lexicographic reference by clarabel, level by level, in z = (q̇, one slack per row of
/// the levels so far): level k minimises ½‖w_k‖² subject to the box, `lo ≤ a q̇ − w ≤ hi`
/// for every row up to k, and the slacks of the levels above fixed at those of clarabel's q̇
/// of that level. Returns the slack norm of each level and, when clarabel solved the last
/// problem (½‖q̇‖² with every slack fixed), its q̇.
pub fn clarabel_lexicographic(h: &Hierarchy) -> (Vec<f64>, Option<Vec<f64>>) {
    let n = h.n;
    let mut fixed: Vec<f64> = Vec::new();
    let mut norms = Vec::new();
    let mut qdot = None;
    for k in 0..=h.levels.len() {
        let last = k == h.levels.len();
        let upto = if last { h.levels.len() } else { k + 1 };
        let nw: usize = h.levels[..upto].iter().map(Vec::len).sum();
        let nv = n + nw;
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
        let mut pdiag = vec![0.0; nv];
        if last {
            pdiag[..n].iter_mut().for_each(|x| *x = 1.0);
        } else {
            pdiag[n + fixed.len()..].iter_mut().for_each(|x| *x = 1.0);
        }
        let p = CscMatrix::new_from_triplets(nv, nv, (0..nv).collect(), (0..nv).collect(), pdiag);
        let a = CscMatrix::new_from_triplets(
            rows.b.len(),
            nv,
            rows.triplets.0,
            rows.triplets.1,
            rows.triplets.2,
        );
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: 1e-12,
            tol_gap_rel: 1e-12,
            tol_feas: 1e-12,
            tol_ktratio: 1e-8,
            max_iter: 400,
            ..DefaultSettings::default()
        };
        let q = vec![0.0; nv];
        let mut solver = DefaultSolver::new(&p, &q, &a, &rows.b, &rows.cones, settings).unwrap();
        solver.solve();
        let status = solver.solution.status;
        assert!(
            matches!(
                status,
                SolverStatus::Solved
                    | SolverStatus::AlmostSolved
                    | SolverStatus::InsufficientProgress
                    | SolverStatus::MaxIterations
            ),
            "clarabel level {k}: {status:?}"
        );
        let z = &solver.solution.x;
        if last {
            qdot = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
                .then(|| z[..n].to_vec());
        } else {
            let wk: Vec<f64> = h.levels[k].iter().map(|r| row_slack(r, &z[..n])).collect();
            norms.push(wk.iter().map(|x| x * x).sum::<f64>().sqrt());
            fixed.extend_from_slice(&wk);
        }
    }
    (norms, qdot)
}
