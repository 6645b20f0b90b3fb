//! Issue 12 §1–2: joint boxes and the SNS solvers (identities on random stacks with fixed
//! seeds, the LP optimum by vertex enumeration, the sns_ik problems).

use crate::common::data_path;
use nalgebra::{DMatrix, DVector};
use nullspace::redundancy::bounds::{JointLimitsView, acceleration_box, velocity_box};
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;
use serde_json::Value;

const VARIANTS: [SnsVariant; 2] = [SnsVariant::Basic, SnsVariant::Optimal];

/// A random stack of `dims` levels on n joints (J entries U(−2, 2)) and a box U(0.5, 5).
struct Problem {
    levels: Vec<(Vec<f64>, Vec<f64>)>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

fn random_problem(rng: &mut SplitMix64, n: usize, dims: &[usize], target: f64) -> Problem {
    let hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 5.0)).collect();
    let lo: Vec<f64> = hi.iter().map(|h| -h * rng.uniform(0.3, 1.0)).collect();
    let levels = dims
        .iter()
        .map(|&m| {
            let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-target, target)).collect();
            (j, dx)
        })
        .collect();
    Problem { levels, lo, hi }
}

fn load(sns: &mut SnsSolver, p: &Problem, levels: usize) {
    sns.clear_levels();
    sns.set_bounds(&p.lo, &p.hi).unwrap();
    for (j, dx) in &p.levels[..levels] {
        sns.push_level(j, dx).unwrap();
    }
}

fn times(j: &[f64], n: usize, q: &[f64]) -> Vec<f64> {
    j.chunks(n)
        .map(|row| row.iter().zip(q).map(|(a, b)| a * b).sum())
        .collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// max s s.t. J δ = s ẋ, lo ≤ δ ≤ hi, 0 ≤ s ≤ 1 by enumerating every vertex (J full row rank).
fn lp_oracle(j: &[f64], dx: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    let (m, n) = (dx.len(), lo.len());
    let vars = n + 1;
    let a = DMatrix::from_fn(m, vars, |r, c| if c < n { j[r * n + c] } else { -dx[r] });
    let bound = |v: usize, upper: bool| match (v < n, upper) {
        (true, false) => lo[v],
        (true, true) => hi[v],
        (false, false) => 0.0,
        (false, true) => 1.0,
    };
    let free = vars - m;
    let mut best = f64::NEG_INFINITY;
    let mut chosen = vec![0usize; free];
    // every choice of `free` nonbasic variables (combinations in lexicographic order)
    for (i, c) in chosen.iter_mut().enumerate() {
        *c = i;
    }
    loop {
        let basic: Vec<usize> = (0..vars).filter(|v| !chosen.contains(v)).collect();
        let b = DMatrix::from_fn(m, m, |r, c| a[(r, basic[c])]);
        if let Some(lu) = b.clone().lu().try_inverse() {
            for signs in 0..(1usize << free) {
                let mut x = vec![0.0; vars];
                for (t, &v) in chosen.iter().enumerate() {
                    x[v] = bound(v, signs >> t & 1 == 1);
                }
                let rhs = -(&a * DVector::from_vec(x.clone()));
                let xb = &lu * rhs;
                for (t, &v) in basic.iter().enumerate() {
                    x[v] = xb[t];
                }
                let ok = (0..vars)
                    .all(|v| x[v] >= bound(v, false) - 1e-10 && x[v] <= bound(v, true) + 1e-10);
                if ok {
                    best = best.max(x[n]);
                }
            }
        }
        // next combination
        let mut i = free;
        loop {
            if i == 0 {
                return best.min(1.0);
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

#[test]
fn sns_bounds_hold_and_the_primary_direction_is_kept() {
    let mut rng = SplitMix64::new(12);
    for dims in [&[6][..], &[6, 3], &[6, 3, 1], &[3, 2, 2], &[2, 7]] {
        let mut sns = SnsSolver::new(7, 7, 3).unwrap();
        for _ in 0..60 {
            let p = random_problem(&mut rng, 7, dims, 8.0);
            for variant in VARIANTS {
                load(&mut sns, &p, dims.len());
                let q = sns.solve(variant).unwrap().to_vec();
                for j in 0..7 {
                    assert!(
                        q[j] >= p.lo[j] - 1e-12 && q[j] <= p.hi[j] + 1e-12,
                        "{variant:?}"
                    );
                }
                let s = sns.reports()[0].scale;
                assert!((0.0..=1.0).contains(&s));
                let (j1, dx1) = &p.levels[0];
                let achieved = times(j1, 7, &q);
                let want: Vec<f64> = dx1.iter().map(|x| s * x).collect();
                assert!(
                    max_diff(&achieved, &want) < 1e-9,
                    "{variant:?} {dims:?} s = {s}"
                );
                for r in sns.reports() {
                    assert!((0.0..=1.0).contains(&r.scale) && r.residual.is_finite());
                }
            }
        }
    }
}

#[test]
fn sns_scale_is_one_when_the_unconstrained_solution_fits() {
    let mut rng = SplitMix64::new(5);
    let mut sns = SnsSolver::new(7, 6, 3).unwrap();
    for dims in [&[6][..], &[3, 2], &[2, 2, 1]] {
        for _ in 0..40 {
            let mut p = random_problem(&mut rng, 7, dims, 1.0);
            // the unconstrained priority solution, then a box that just contains it
            p.lo = vec![f64::NEG_INFINITY; 7];
            p.hi = vec![f64::INFINITY; 7];
            load(&mut sns, &p, dims.len());
            let free = sns.solve(SnsVariant::Basic).unwrap().to_vec();
            assert!(sns.reports().iter().all(|r| r.achieved));
            // the basic SNS solves level by level: its box must hold each level's step;
            // the optimal one only needs the final solution inside
            let mut reach = vec![0.0f64; 7];
            for upto in 1..=dims.len() {
                load(&mut sns, &p, upto);
                let q = sns.solve(SnsVariant::Basic).unwrap();
                reach
                    .iter_mut()
                    .zip(q)
                    .for_each(|(r, x)| *r = r.max(x.abs()));
            }
            for variant in VARIANTS {
                let wide = if variant == SnsVariant::Basic {
                    &reach
                } else {
                    &free
                };
                p.lo = wide.iter().map(|x| -x.abs() * 1.01 - 1e-3).collect();
                p.hi = wide.iter().map(|x| x.abs() * 1.01 + 1e-3).collect();
                load(&mut sns, &p, dims.len());
                let q = sns.solve(variant).unwrap().to_vec();
                for (k, r) in sns.reports().iter().enumerate() {
                    assert_eq!(r.scale, 1.0, "{variant:?} level {k}");
                    assert!(r.achieved, "{variant:?} level {k}: {r:?}");
                }
                if variant == SnsVariant::Basic {
                    assert!(
                        max_diff(&q, &free) < 1e-12,
                        "basic SNS = pseudoinverse inside"
                    );
                }
            }
        }
    }
}

#[test]
fn sns_lower_levels_never_change_higher_ones() {
    let mut rng = SplitMix64::new(99);
    let mut sns = SnsSolver::new(7, 6, 3).unwrap();
    for dims in [&[6, 3, 1][..], &[3, 3, 3], &[4, 2, 6]] {
        for _ in 0..40 {
            let p = random_problem(&mut rng, 7, dims, 6.0);
            for variant in VARIANTS {
                load(&mut sns, &p, 3);
                let all = sns.solve(variant).unwrap().to_vec();
                let reports = sns.reports().to_vec();
                for upto in 1..3 {
                    load(&mut sns, &p, upto);
                    let fewer = sns.solve(variant).unwrap().to_vec();
                    for k in 0..upto {
                        let (j, _) = &p.levels[k];
                        let d = max_diff(&times(j, 7, &all), &times(j, 7, &fewer));
                        assert!(d < 1e-9, "{variant:?} {dims:?}: level {k} moved by {d}");
                        assert_eq!(reports[k].scale, sns.reports()[k].scale);
                    }
                }
            }
        }
    }
}

#[test]
fn sns_reuse_never_changes_the_answer() {
    let mut rng = SplitMix64::new(7);
    let problems: Vec<Problem> = (0..30)
        .map(|_| random_problem(&mut rng, 7, &[6, 3, 1], 8.0))
        .collect();
    for variant in VARIANTS {
        let mut warm = SnsSolver::new(7, 6, 3).unwrap();
        for (i, p) in problems.iter().enumerate() {
            let mut fresh = SnsSolver::new(7, 6, 3).unwrap();
            load(&mut fresh, p, 3);
            let cold = fresh.solve(variant).unwrap().to_vec();
            // the warm solver has just solved the previous problem, then solves this one twice
            for _ in 0..2 {
                load(&mut warm, p, 3);
                assert_eq!(warm.solve(variant).unwrap(), &cold[..], "problem {i}");
                assert_eq!(warm.reports(), fresh.reports());
            }
        }
    }
}

#[test]
fn sns_optimal_scale_is_the_lp_optimum() {
    let mut rng = SplitMix64::new(2012);
    let mut sns = SnsSolver::new(7, 6, 1).unwrap();
    let mut below = 0;
    for m in [6, 3, 1] {
        for _ in 0..80 {
            let p = random_problem(&mut rng, 7, &[m], 12.0);
            let (j, dx) = &p.levels[0];
            let best = lp_oracle(j, dx, &p.lo, &p.hi);
            load(&mut sns, &p, 1);
            sns.solve(SnsVariant::Optimal).unwrap();
            let s = sns.reports()[0].scale;
            assert!((s - best).abs() < 1e-9, "m = {m}: optimal {s}, LP {best}");
            assert!(sns.reports()[0].optimal_certified);
            sns.solve(SnsVariant::Basic).unwrap();
            let basic = sns.reports()[0].scale;
            let q = sns.qdot().to_vec();
            let ach = times(j, 7, &q);
            assert!(
                basic <= best + 1e-12,
                "m {m} basic {basic} LP {best} q {q:?} lo {:?} hi {:?} ach {ach:?} dx {dx:?}",
                p.lo,
                p.hi
            );
            below += usize::from(basic < best - 1e-6);
        }
    }
    // the basic heuristic is not optimal on every problem: the test would notice if it were
    assert!(below > 0);
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The sns_ik harness's problems: the box holds (sns_ik's osns breaks it on ids 74, 128, 164),
/// the optimal primary scale is the LP optimum and never below any sns_ik variant's.
#[test]
fn sns_on_the_sns_ik_problems() {
    let read = |name: &str| -> Vec<Value> {
        std::fs::read_to_string(data_path(name))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let problems = read("sns/problems_subset.jsonl");
    let results = read("sns/results_subset.jsonl");
    assert_eq!(problems.len(), 20);
    let mut theirs_broken = 0;
    for (p, theirs) in problems.iter().zip(&results) {
        assert_eq!(p["id"], theirs["id"]);
        let hi = f64s(&p["qdot_max"]);
        let lo = match p.get("qdot_min") {
            Some(v) => f64s(v),
            None => hi.iter().map(|h| -h).collect(),
        };
        let n = hi.len();
        let tasks = p["tasks"].as_array().unwrap();
        let mut sns = SnsSolver::new(n, n, tasks.len()).unwrap();
        sns.set_bounds(&lo, &hi).unwrap();
        let mut first = (vec![], vec![]);
        for t in tasks {
            let j: Vec<f64> = t["J"].as_array().unwrap().iter().flat_map(f64s).collect();
            let dx = f64s(&t["dx"]);
            sns.push_level(&j, &dx).unwrap();
            if first.0.is_empty() {
                first = (j, dx);
            }
        }
        let q = sns.solve(SnsVariant::Optimal).unwrap().to_vec();
        for j in 0..n {
            assert!(q[j] >= lo[j] - 1e-12 && q[j] <= hi[j] + 1e-12);
        }
        let s = sns.reports()[0].scale;
        let best = lp_oracle(&first.0, &first.1, &lo, &hi);
        assert!((s - best).abs() < 1e-9, "id {}: {s} vs LP {best}", p["id"]);
        let their_s = theirs["scales"][0].as_f64().unwrap().clamp(0.0, 1.0);
        assert!(s >= their_s - 1e-12, "id {}", p["id"]);
        let their_q = f64s(&theirs["dq"]);
        theirs_broken += usize::from((0..n).any(|j| their_q[j] > hi[j] * (1.0 + 1e-9)));
    }
    assert!(
        theirs_broken >= 2,
        "the fixture holds sns_ik's bound violations"
    );
}

#[test]
fn sns_rejects_bad_input_by_name() {
    let mut sns = SnsSolver::new(3, 2, 1).unwrap();
    let e = sns
        .set_bounds(&[0.0, 1.0, 0.0], &[1.0, 0.0, 1.0])
        .unwrap_err();
    assert!(e.to_string().contains("joint 1"), "{e}");
    let e = sns.push_level(&[1.0, 0.0], &[1.0]).unwrap_err();
    assert!(e.to_string().contains("Jacobian"), "{e}");
    let e = sns.push_level(&[1.0, f64::NAN, 0.0], &[1.0]).unwrap_err();
    assert!(e.to_string().contains("[1]"), "{e}");
    assert!(sns.solve(SnsVariant::Basic).is_err());
    assert!(SnsSolver::new(3, 4, 1).is_err());
}

#[test]
fn velocity_box_is_the_formula() {
    let l = JointLimitsView {
        q_min: &[-1.0, f64::NEG_INFINITY, 0.0],
        q_max: &[1.0, f64::INFINITY, 1.0],
        v_min: &[-2.0, -3.0, -1.0],
        v_max: &[2.0, 3.0, 1.0],
        a_max: None,
    };
    let (mut lo, mut hi) = ([0.0; 3], [0.0; 3]);
    let collapsed = velocity_box(&l, &[0.9, 100.0, 1.5], 0.1, &mut lo, &mut hi).unwrap();
    assert!((hi[0] - 1.0).abs() < 1e-12 && lo[0] == -2.0);
    assert_eq!((lo[1], hi[1]), (-3.0, 3.0)); // continuous joint: velocity limits only
    // joint 2 is 0.5 beyond its upper limit: back as fast as allowed
    assert_eq!((collapsed, lo[2], hi[2]), (1, -1.0, -1.0));
    assert!(velocity_box(&l, &[0.0; 3], 0.0, &mut lo, &mut hi).is_err());
}

/// Commanding the box's extreme acceleration at every step keeps every joint inside its
/// position and velocity limits: the T-RO 2015 bounds let it brake in time.
#[test]
fn acceleration_box_lets_the_joint_stop() {
    let mut rng = SplitMix64::new(3);
    let (q_min, q_max, v_max, a_max) = ([-1.0; 4], [1.0; 4], [2.0; 4], [5.0, 10.0, 1.0, 40.0]);
    let v_min = v_max.map(|v| -v);
    let l = JointLimitsView {
        q_min: &q_min,
        q_max: &q_max,
        v_min: &v_min,
        v_max: &v_max,
        a_max: Some(&a_max),
    };
    let t = 0.01;
    for trial in 0..20 {
        let mut q: Vec<f64> = (0..4).map(|_| rng.uniform(-0.5, 0.5)).collect();
        let mut v: Vec<f64> = (0..4).map(|_| rng.uniform(-0.2, 0.2)).collect();
        let (mut lo, mut hi) = ([0.0; 4], [0.0; 4]);
        for step in 0..2000 {
            let collapsed = acceleration_box(&l, &q, &v, t, &mut lo, &mut hi).unwrap();
            assert_eq!(
                collapsed, 0,
                "trial {trial} step {step} q {q:?} v {v:?} lo {lo:?} hi {hi:?}"
            );
            for j in 0..4 {
                // push toward a limit, switching side now and then
                let a = if (step / 300 + j + trial) % 2 == 0 {
                    hi[j]
                } else {
                    lo[j]
                };
                q[j] += v[j] * t + 0.5 * a * t * t;
                v[j] += a * t;
                assert!(q[j] >= -1.0 - 1e-9 && q[j] <= 1.0 + 1e-9, "q = {}", q[j]);
                assert!(v[j].abs() <= 2.0 + 1e-9, "v = {}", v[j]);
            }
        }
    }
}

/// Issue 12 §1: the model's limits as the box, in its coordinates; a step of the SNS with the
/// box never takes a joint beyond its position limit.
#[test]
fn model_limits_give_the_box_and_sns_respects_it() {
    use nullspace::redundancy::bounds::ModelLimits;
    let panda = nullspace::builtin::load("panda").unwrap();
    let limits = ModelLimits::from_model(&panda);
    assert!(limits.unlimited.is_empty());
    for (i, name) in panda.coordinate_names().iter().enumerate() {
        let joint = &panda.joints()[panda.joint_index(name).unwrap()];
        assert_eq!(
            (limits.q_min[i], limits.q_max[i]),
            (joint.limits.lower, joint.limits.upper)
        );
        assert_eq!(limits.v_max[i], joint.limits.velocity);
    }
    let absolute = nullspace::builtin::load("planar3r-absolute").unwrap();
    let l = ModelLimits::from_model(&absolute);
    assert!(!absolute.coordinates().is_identity() && !l.unlimited.is_empty());

    // joint 4 of the arm 0.01 rad below its upper limit, a task that wants it to move up fast
    let n = panda.nv();
    let mut q = vec![0.0; n];
    q[3] = limits.q_max[3] - 0.01;
    let t = 0.01;
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    velocity_box(&limits.view(), &q, t, &mut lo, &mut hi).unwrap();
    assert!((hi[3] - 1.0).abs() < 1e-9); // (q_max − q)/T, below the 2.175 rad/s limit
    let mut j = vec![0.0; 2 * n];
    j[3] = 1.0;
    j[n + 2] = 1.0;
    let mut sns = SnsSolver::new(n, 2, 1).unwrap();
    sns.set_bounds(&lo, &hi).unwrap();
    sns.push_level(&j, &[3.0, 0.5]).unwrap();
    let qdot = sns.solve(SnsVariant::Optimal).unwrap().to_vec();
    assert!(q[3] + qdot[3] * t <= limits.q_max[3] + 1e-12);
    assert!((sns.reports()[0].scale - 1.0 / 3.0).abs() < 1e-9);
    assert!(
        (qdot[2] - 0.5 / 3.0).abs() < 1e-9,
        "direction kept: {qdot:?}"
    );
}

/// Degenerate stacks: rank-deficient levels (J = A·B as the sns_ik tests draw them), a level
/// repeated, locked joints (lo = hi = 0), targets far outside the box. The box holds, the
/// primary direction is kept, the simplex always reaches its optimum.
#[test]
fn sns_degenerate_stacks() {
    let mut rng = SplitMix64::new(77);
    let n = 7;
    let mut sns = SnsSolver::new(n, 6, 3).unwrap();
    for trial in 0..150 {
        let mut p = random_problem(&mut rng, n, &[6, 3, 3], 30.0);
        let m = 6;
        let a: Vec<f64> = (0..m * (m - 1)).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let b: Vec<f64> = (0..(m - 1) * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let j: Vec<f64> = (0..m * n)
            .map(|e| {
                (0..m - 1)
                    .map(|t| a[e / n * (m - 1) + t] * b[t * n + e % n])
                    .sum()
            })
            .collect();
        let qtest: Vec<f64> = (0..n).map(|_| rng.uniform(-8.0, 8.0)).collect();
        p.levels[0] = (j.clone(), times(&j, n, &qtest));
        p.levels[2] = p.levels[1].clone();
        if trial % 3 == 0 {
            p.lo[trial % n] = 0.0;
            p.hi[trial % n] = 0.0;
        }
        for variant in VARIANTS {
            load(&mut sns, &p, 3);
            let q = sns.solve(variant).unwrap().to_vec();
            assert!((0..n).all(|i| q[i] >= p.lo[i] - 1e-12 && q[i] <= p.hi[i] + 1e-12));
            let r = sns.reports();
            assert_eq!(r[0].rank, 5, "{variant:?}");
            let s = r[0].scale;
            let want: Vec<f64> = p.levels[0].1.iter().map(|x| s * x).collect();
            assert!(
                max_diff(&times(&j, n, &q), &want) < 1e-8,
                "{variant:?} trial {trial}"
            );
            if variant == SnsVariant::Optimal {
                assert!(r.iter().all(|l| l.optimal_certified));
            }
        }
    }
}
