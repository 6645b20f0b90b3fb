//! Issue 12 §2 (acceleration level): SNS with a per-level drift term, `J q̈ = s ẍ − J̇q̇`
//! (sns_ik's `SnsAccIkBase`), on the harness's `acc` lines and on random problems with fixed
//! seeds; the optimal scale against the LP optimum by vertex enumeration, infeasible levels.

use crate::common::data_path;
use nalgebra::{DMatrix, DVector};
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;
use serde_json::Value;

const VARIANTS: [SnsVariant; 2] = [SnsVariant::Basic, SnsVariant::Optimal];

/// One acceleration-level problem: a single level with drift, the box.
struct Acc {
    j: Vec<f64>,
    ddx: Vec<f64>,
    drift: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Acc {
    fn n(&self) -> usize {
        self.lo.len()
    }
    fn load(&self, sns: &mut SnsSolver) {
        sns.clear_levels();
        sns.set_bounds(&self.lo, &self.hi).unwrap();
        sns.push_level_with_drift(&self.j, &self.ddx, &self.drift)
            .unwrap();
    }
}

fn times(j: &[f64], n: usize, q: &[f64]) -> Vec<f64> {
    j.chunks(n)
        .map(|row| row.iter().zip(q).map(|(a, b)| a * b).sum())
        .collect()
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn harness_lines(name: &str) -> Vec<Value> {
    std::fs::read_to_string(data_path(&format!("sns/{name}")))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn from_line(p: &Value) -> Acc {
    let t = &p["tasks"][0];
    Acc {
        j: t["J"].as_array().unwrap().iter().flat_map(nums).collect(),
        ddx: nums(&t["dx"]),
        drift: nums(&p["dJdq"]),
        lo: nums(&p["qddot_min"]),
        hi: nums(&p["qddot_max"]),
    }
}

/// max s s.t. J x − s ẍ = −d, lo ≤ x ≤ hi, 0 ≤ s ≤ 1 by enumerating every vertex (J full
/// row rank); None when no vertex is feasible (the LP is infeasible).
fn lp_oracle(p: &Acc) -> Option<f64> {
    let (m, n) = (p.ddx.len(), p.n());
    let vars = n + 1;
    let a = DMatrix::from_fn(
        m,
        vars,
        |r, c| {
            if c < n { p.j[r * n + c] } else { -p.ddx[r] }
        },
    );
    let b = DVector::from_fn(m, |r, _| -p.drift[r]);
    let bound = |v: usize, upper: bool| match (v < n, upper) {
        (true, false) => p.lo[v],
        (true, true) => p.hi[v],
        (false, false) => 0.0,
        (false, true) => 1.0,
    };
    let free = vars - m;
    let mut best: Option<f64> = None;
    let mut chosen: Vec<usize> = (0..free).collect();
    loop {
        let basic: Vec<usize> = (0..vars).filter(|v| !chosen.contains(v)).collect();
        let bm = DMatrix::from_fn(m, m, |r, c| a[(r, basic[c])]);
        if let Some(inv) = bm.lu().try_inverse() {
            for signs in 0..(1usize << free) {
                let mut x = vec![0.0; vars];
                for (t, &v) in chosen.iter().enumerate() {
                    x[v] = bound(v, signs >> t & 1 == 1);
                }
                let xb = &inv * (&b - &a * DVector::from_vec(x.clone()));
                for (t, &v) in basic.iter().enumerate() {
                    x[v] = xb[t];
                }
                let tol = 1e-9;
                if (0..vars).all(|v| x[v] >= bound(v, false) - tol && x[v] <= bound(v, true) + tol)
                {
                    best = Some(best.map_or(x[n], |s: f64| s.max(x[n])));
                }
            }
        }
        let mut i = free;
        loop {
            if i == 0 {
                return best.map(|s| s.min(1.0));
            }
            i -= 1;
            if chosen[i] < vars - free + i {
                chosen[i] += 1;
                for t in i + 1..free {
                    chosen[t] = chosen[t - 1] + 1;
                }
                break;
            }
        }
    }
}

/// Box within 1e-12 and, for a feasible level, `J q̈ + d = s ẍ` to 1e-9 (relative).
fn check_solution(p: &Acc, ddq: &[f64], s: f64, what: &str) {
    for (k, v) in ddq.iter().enumerate() {
        assert!(v.is_finite(), "{what}: ddq[{k}] = {v}");
        assert!(
            *v >= p.lo[k] - 1e-12 && *v <= p.hi[k] + 1e-12,
            "{what}: joint {k} = {v} outside [{}, {}]",
            p.lo[k],
            p.hi[k]
        );
    }
    let lhs = times(&p.j, p.n(), ddq);
    for i in 0..lhs.len() {
        let want = s * p.ddx[i];
        let got = lhs[i] + p.drift[i];
        assert!(
            (got - want).abs() <= 1e-9 * (1.0 + want.abs() + p.drift[i].abs()),
            "{what}: row {i}: J q̈ + J̇q̇ = {got}, s ẍ = {want}"
        );
    }
}

#[test]
fn acc_lines_keep_the_box_the_drift_identity_and_the_lp_optimum() {
    let problems = harness_lines("acc_problems.jsonl");
    let results = harness_lines("acc_results.jsonl");
    assert_eq!(problems.len(), 10);
    let mut below_one = 0;
    for (line, theirs) in problems.iter().zip(&results) {
        assert_eq!(line["id"], theirs["id"]);
        let p = from_line(line);
        let lp = lp_oracle(&p).expect("the harness's acc problems are feasible");
        below_one += usize::from(lp < 1.0 - 1e-9);
        let mut sns = SnsSolver::new(p.n(), 6, 1).unwrap();
        for variant in VARIANTS {
            p.load(&mut sns);
            let ddq = sns.solve(variant).unwrap().to_vec();
            let rep = sns.reports()[0];
            let what = format!("id {} {}", line["id"], variant.as_str());
            assert!(!rep.infeasible, "{what}");
            check_solution(&p, &ddq, rep.scale, &what);
            assert!(
                rep.scale <= lp + 1e-9,
                "{what}: {} above the LP {lp}",
                rep.scale
            );
            if variant == SnsVariant::Optimal {
                assert!(
                    (rep.scale - lp).abs() <= 1e-9,
                    "{what}: {} vs LP {lp}",
                    rep.scale
                );
                let s_theirs = nums(&theirs["scales"])[0];
                assert!(
                    rep.scale >= s_theirs - 1e-9,
                    "{what}: below sns_ik's {s_theirs}"
                );
            }
        }
    }
    assert!(
        below_one >= 4,
        "the subset has saturating problems ({below_one})"
    );
}

/// A random single level with drift on n joints (J entries U(−3, 3), as the harness).
fn random_acc(rng: &mut SplitMix64, n: usize, m: usize, ddx: f64, drift: f64) -> Acc {
    let hi: Vec<f64> = (0..n).map(|_| rng.uniform(1.0, 3.0)).collect();
    Acc {
        j: (0..m * n).map(|_| rng.uniform(-3.0, 3.0)).collect(),
        ddx: (0..m).map(|_| rng.uniform(-ddx, ddx)).collect(),
        drift: (0..m).map(|_| rng.uniform(-drift, drift)).collect(),
        lo: hi.iter().map(|h| -h * rng.uniform(0.3, 1.0)).collect(),
        hi,
    }
}

#[test]
fn random_drift_levels_reach_the_lp_optimum_or_are_reported_infeasible() {
    let mut rng = SplitMix64::new(2012);
    let (mut feasible, mut scaled, mut infeasible) = (0, 0, 0);
    for &(m, ddx, drift) in &[
        (6, 8.0, 1.0),
        (3, 20.0, 3.0),
        (6, 30.0, 12.0),
        (2, 10.0, 30.0),
    ] {
        let mut sns = SnsSolver::new(7, 6, 1).unwrap();
        for case in 0..40 {
            let p = random_acc(&mut rng, 7, m, ddx, drift);
            let lp = lp_oracle(&p);
            for variant in VARIANTS {
                p.load(&mut sns);
                let ddq = sns.solve(variant).unwrap().to_vec();
                let rep = sns.reports()[0];
                let what = format!("m {m} case {case} {}", variant.as_str());
                assert_eq!(rep.infeasible, lp.is_none(), "{what}: LP {lp:?}");
                match lp {
                    None => {
                        assert_eq!(rep.scale, 0.0, "{what}");
                        assert!(!rep.achieved && rep.residual.is_finite() && rep.residual > 0.0);
                        assert!(
                            ddq.iter()
                                .enumerate()
                                .all(|(k, v)| *v >= p.lo[k] - 1e-12 && *v <= p.hi[k] + 1e-12)
                        );
                    }
                    Some(lp) => {
                        check_solution(&p, &ddq, rep.scale, &what);
                        assert!(rep.scale <= lp + 1e-9, "{what}");
                        if variant == SnsVariant::Optimal {
                            assert!(
                                (rep.scale - lp).abs() <= 1e-9,
                                "{what}: {} vs {lp}",
                                rep.scale
                            );
                        }
                    }
                }
            }
            match lp {
                None => infeasible += 1,
                Some(s) if s < 1.0 - 1e-9 => scaled += 1,
                Some(_) => feasible += 1,
            }
        }
    }
    assert!(
        feasible > 10 && scaled > 10 && infeasible > 10,
        "{feasible} {scaled} {infeasible}"
    );
}

#[test]
fn the_unconstrained_solution_inside_the_box_gives_scale_one() {
    let mut rng = SplitMix64::new(77);
    for case in 0..30 {
        let mut p = random_acc(&mut rng, 7, 4, 5.0, 2.0);
        // the minimum-norm solution of J q̈ = ẍ − d, and a box that holds it
        let j = DMatrix::from_row_slice(4, 7, &p.j);
        let rhs = DVector::from_fn(4, |i, _| p.ddx[i] - p.drift[i]);
        let q = j.clone().pseudo_inverse(1e-12).unwrap() * rhs;
        for k in 0..7 {
            p.hi[k] = q[k].abs() * rng.uniform(1.01, 2.0) + 1e-3;
            p.lo[k] = -q[k].abs() * rng.uniform(1.01, 2.0) - 1e-3;
        }
        let mut sns = SnsSolver::new(7, 4, 1).unwrap();
        for variant in VARIANTS {
            p.load(&mut sns);
            let ddq = sns.solve(variant).unwrap().to_vec();
            let rep = sns.reports()[0];
            assert_eq!(rep.scale, 1.0, "case {case} {}", variant.as_str());
            assert!(rep.achieved, "case {case}");
            check_solution(&p, &ddq, 1.0, "unconstrained");
            if variant == SnsVariant::Basic {
                let diff = (0..7).map(|k| (ddq[k] - q[k]).abs()).fold(0.0, f64::max);
                assert!(
                    diff < 1e-9,
                    "case {case}: basic SNS is the minimum-norm solution ({diff})"
                );
            }
        }
    }
}

#[test]
fn an_infeasible_drift_gives_the_least_violation_point() {
    // q̈1 + q̈2 = s·1 − 5 with |q̈_i| ≤ 1: even s = 0 needs −5; the closest is q̈ = (−1, −1)
    for variant in VARIANTS {
        let mut sns = SnsSolver::new(2, 1, 2).unwrap();
        sns.set_bounds(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
        sns.push_level_with_drift(&[1.0, 1.0], &[1.0], &[5.0])
            .unwrap();
        sns.push_level(&[1.0, -1.0], &[0.5]).unwrap();
        let ddq = sns.solve(variant).unwrap().to_vec();
        let r = sns.reports();
        assert!(r[0].infeasible && !r[0].achieved, "{:?}", r[0]);
        assert_eq!(r[0].scale, 0.0);
        assert!(
            (ddq[0] + 1.0).abs() < 1e-12 && (ddq[1] + 1.0).abs() < 1e-12,
            "{ddq:?}"
        );
        // J q̈ = −2 against the target 1 − 5 = −4
        assert!((r[0].residual - 2.0).abs() < 1e-12, "{}", r[0].residual);
        assert!(!r[1].infeasible);
    }
}

#[test]
fn zero_drift_on_the_primary_level_matches_the_velocity_solver() {
    let mut rng = SplitMix64::new(5);
    for _ in 0..30 {
        let p = random_acc(&mut rng, 7, 6, 10.0, 0.0);
        for variant in VARIANTS {
            let mut a = SnsSolver::new(7, 6, 1).unwrap();
            a.set_bounds(&p.lo, &p.hi).unwrap();
            a.push_level_with_drift(&p.j, &p.ddx, &[0.0; 6]).unwrap();
            let qa = a.solve(variant).unwrap().to_vec();
            let mut b = SnsSolver::new(7, 6, 1).unwrap();
            b.set_bounds(&p.lo, &p.hi).unwrap();
            b.push_level(&p.j, &p.ddx).unwrap();
            let qb = b.solve(variant).unwrap().to_vec();
            let d = (0..7).map(|k| (qa[k] - qb[k]).abs()).fold(0.0, f64::max);
            assert!(d < 1e-12, "{} differs by {d}", variant.as_str());
            assert!((a.reports()[0].scale - b.reports()[0].scale).abs() < 1e-12);
        }
    }
}

#[test]
fn a_lower_level_never_changes_a_drift_level_and_warm_starts_change_nothing() {
    let mut rng = SplitMix64::new(9);
    let mut warm = SnsSolver::new(7, 4, 2).unwrap();
    for case in 0..40 {
        let p = random_acc(&mut rng, 7, 4, 15.0, 4.0);
        let low_j: Vec<f64> = (0..21).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let low_x: Vec<f64> = (0..3).map(|_| rng.uniform(-20.0, 20.0)).collect();
        for variant in VARIANTS {
            let mut one = SnsSolver::new(7, 4, 1).unwrap();
            p.load(&mut one);
            let alone = one.solve(variant).unwrap().to_vec();
            let with = |sns: &mut SnsSolver| {
                p.load(sns);
                sns.push_level(&low_j, &low_x).unwrap();
                sns.solve(variant).unwrap().to_vec()
            };
            let mut fresh = SnsSolver::new(7, 4, 2).unwrap();
            let both = with(&mut fresh);
            assert_eq!(
                both,
                with(&mut warm),
                "case {case}: warm start changed the answer"
            );
            let (ja, jb) = (times(&p.j, 7, &alone), times(&p.j, 7, &both));
            let d = ja
                .iter()
                .zip(&jb)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                d < 1e-9,
                "case {case} {}: level 1 moved by {d}",
                variant.as_str()
            );
            assert_eq!(one.reports()[0].scale, fresh.reports()[0].scale);
            assert!(
                both.iter()
                    .enumerate()
                    .all(|(k, v)| *v >= p.lo[k] - 1e-12 && *v <= p.hi[k] + 1e-12)
            );
        }
    }
}

#[test]
fn drift_input_errors_name_what_is_wrong() {
    let mut sns = SnsSolver::new(2, 1, 1).unwrap();
    let e = sns
        .push_level_with_drift(&[1.0, 1.0], &[1.0], &[1.0, 2.0])
        .unwrap_err();
    assert!(e.to_string().contains("drift"), "{e}");
    let e = sns
        .push_level_with_drift(&[1.0, 1.0], &[1.0], &[f64::NAN])
        .unwrap_err();
    assert!(e.to_string().contains("drift"), "{e}");
    assert_eq!(sns.levels(), 0, "a refused level is not loaded");
}
