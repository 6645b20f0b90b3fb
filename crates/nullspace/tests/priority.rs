//! Tasks, singularity analysis and task priority: the exam's exercise 1 on all 67
//! configurations of the 60-digit fixture, and properties on random models and stacks.

use crate::common::*;
use nalgebra::{DMatrix, DVector, Vector3};
use nullspace::model::description::CoordinatesDescription;
use nullspace::redundancy::{Method, PrioritySettings, PrioritySolver};
use nullspace::rng::SplitMix64;
use nullspace::singularity::{self, SingularityKind};
use nullspace::tasks::{Stack, StackState, Task, TaskKind};
use nullspace::{Data, Model, builtin};
use serde_json::Value;

fn exam_stack(model: &Model) -> Stack {
    let p = Task::new(
        "p",
        TaskKind::Position {
            frame: model.frame_id("ee").unwrap(),
            point: Vector3::zeros(),
            components: vec![0, 1],
        },
    );
    let ya = Task::new(
        "y_a",
        TaskKind::Position {
            frame: model.frame_id("point_a").unwrap(),
            point: Vector3::zeros(),
            components: vec![1],
        },
    );
    Stack::sequential(model, vec![p, ya]).unwrap()
}

/// Fills a solver from an evaluated stack with the given right-hand sides per level.
fn fill(stack: &Stack, state: &StackState, solver: &mut PrioritySolver, rhs: &[Vec<f64>]) {
    // per level → per task
    let mut per_task: Vec<Vec<f64>> = stack.tasks().iter().map(|t| vec![0.0; t.dim()]).collect();
    for (k, level) in stack.levels().iter().enumerate() {
        let mut r = 0;
        for &t in level {
            let m = stack.tasks()[t].dim();
            per_task[t].copy_from_slice(&rhs[k][r..r + m]);
            r += m;
        }
    }
    solver.load_stack(stack, state, &per_task).unwrap();
}

fn solve(
    stack: &Stack,
    state: &StackState,
    settings: PrioritySettings,
    rhs: &[Vec<f64>],
) -> (Vec<f64>, PrioritySolver) {
    let mut solver = PrioritySolver::new(stack.nv(), &stack.level_dims(), settings).unwrap();
    fill(stack, state, &mut solver, rhs);
    let mut qd = vec![0.0; stack.nv()];
    solver.solve(&mut qd).unwrap();
    (qd, solver)
}

fn check_case(model: &Model, case: &Value, block: &Value, q: &[f64], tol: f64, id: &str) {
    let stack = exam_stack(model);
    let mut data = Data::new(model);
    let mut state = stack.state(model);
    stack
        .evaluate(model, &mut data, &mut state, q, None)
        .unwrap();
    let a = singularity::analyze(&stack, &state, &Default::default()).unwrap();
    let vd = vecf(&case["v_d"]);
    let yd = case["ydot_a_d"].as_f64().unwrap();
    let (qd, solver) = solve(
        &stack,
        &state,
        PrioritySettings::default(),
        &[vd.clone(), vec![yd]],
    );
    assert_close(
        &format!("{id} qdot (eq. 4)"),
        &qd,
        &vecf(&block["qdot"]),
        tol,
    );
    assert_close(
        &format!("{id} J1 qdot"),
        &solver.reports()[0].achieved,
        &vecf(&block["J1_qdot"]),
        tol,
    );
    assert_close(
        &format!("{id} J2 qdot"),
        &solver.reports()[1].achieved,
        &[block["J2_qdot"].as_f64().unwrap()],
        tol,
    );
    assert_close(
        &format!("{id} task 1 residual"),
        &solver.reports()[0].residual,
        &vecf(&block["task1_residual"]),
        tol,
    );
    assert_close(
        &format!("{id} task 2 residual"),
        &solver.reports()[1].residual,
        &[block["task2_residual"].as_f64().unwrap()],
        tol,
    );
    assert_eq!(
        a.levels[1].projected_rank,
        block["rank_J2P1"].as_u64().unwrap() as usize,
        "{id} rank J2 P1"
    );
    assert_eq!(
        solver.reports()[1].rank,
        block["rank_J2P1"].as_u64().unwrap() as usize,
        "{id} solver rank of J2 P1"
    );
    // J1#, P1 and J2 P1 against the fixture
    let j1 = &state.jacobians[0];
    let j1p = singularity::pseudo_inverse(j1, 1e-9);
    assert_mat_close(&format!("{id} J1#"), &j1p, &matf(&block["J1_pinv"]), tol);
    let p1 = DMatrix::identity(3, 3) - &j1p * j1;
    assert_mat_close(&format!("{id} P1"), &p1, &matf(&block["P1"]), tol);
    let j2p1 = &state.jacobians[1] * &p1;
    assert_mat_close(&format!("{id} J2 P1"), &j2p1, &matf(&block["J2P1"]), tol);
    // the alpha form, where J2 P1 ≠ 0
    if !block["alpha"].is_null() {
        let j2 = &state.jacobians[1];
        let v = DVector::from_column_slice(&vd);
        let q1 = &j1p * &v;
        let den = (j2 * &p1 * j2.transpose())[(0, 0)];
        let alpha = (yd - (j2 * &q1)[(0, 0)]) / den;
        let want = block["alpha"].as_f64().unwrap();
        assert!(
            (alpha - want).abs() < tol * 10.0 * want.abs().max(1.0),
            "{id} alpha {alpha} vs {want}"
        );
        let qa = q1 + &p1 * j2.transpose() * alpha;
        assert_close(&format!("{id} alpha form"), qa.as_slice(), &qd, tol * 10.0);
    }
}

/// The exam's exercise 1: analysis and eq. (4) on every configuration, in absolute and in
/// relative angles.
#[test]
fn exam_exercise_1_on_every_configuration() {
    let fx = fixture("seed_ex1_planar3r.json");
    let absolute = builtin::load("planar3r-absolute").unwrap();
    let mut d = builtin::description("planar3r-absolute").unwrap();
    d.description.coordinates = Some(CoordinatesDescription::joint());
    let relative = d.build().unwrap();
    let stack = exam_stack(&absolute);
    let mut data = Data::new(&absolute);
    let mut state = stack.state(&absolute);
    let mut counts = std::collections::BTreeMap::new();
    for case in fx["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let tol = if case["source"] == "special" {
            1e-12
        } else {
            1e-10
        };
        let q = vecf(&case["q"]);
        stack
            .evaluate(&absolute, &mut data, &mut state, &q, None)
            .unwrap();
        let a = singularity::analyze(&stack, &state, &Default::default()).unwrap();
        assert_mat_close(
            &format!("{id} J1"),
            &a.tasks[0].jacobian,
            &matf(&case["J1"]),
            1e-12,
        );
        assert_mat_close(
            &format!("{id} J2"),
            &a.tasks[1].jacobian,
            &matf(&case["J2"]),
            1e-12,
        );
        assert_mat_close(
            &format!("{id} JE"),
            &a.extended.jacobian,
            &matf(&case["JE"]),
            1e-12,
        );
        let det = a.extended.det.unwrap();
        assert!(
            (det - case["det_JE"].as_f64().unwrap()).abs() < 1e-12,
            "{id} det"
        );
        assert!(
            (det - case["det_JE_formula"].as_f64().unwrap()).abs() < 1e-12,
            "{id} det vs −cos q3 sin(q2 − q1)"
        );
        assert_eq!(
            a.tasks[0].rank,
            case["rank_J1"].as_u64().unwrap() as usize,
            "{id} rank J1"
        );
        assert_eq!(
            a.tasks[1].rank,
            case["rank_J2"].as_u64().unwrap() as usize,
            "{id} rank J2"
        );
        assert_eq!(
            a.extended.rank,
            case["rank_JE"].as_u64().unwrap() as usize,
            "{id} rank JE"
        );
        let label = case["label"].as_str().unwrap();
        let c = &a.classification;
        match label {
            "regular" => assert_eq!(c.kind, SingularityKind::Regular, "{id}"),
            "J1_singular" => {
                assert_eq!(c.kind, SingularityKind::TaskSingular, "{id}");
                assert!(c.tasks.contains(&"p".to_string()), "{id}: {c:?}");
                let both = case["labels"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|l| l == "J2_singular");
                assert_eq!(c.tasks.contains(&"y_a".to_string()), both, "{id}: {c:?}");
            }
            "J2_singular" => {
                assert_eq!(c.kind, SingularityKind::TaskSingular, "{id}");
                assert_eq!(c.tasks, vec!["y_a".to_string()], "{id}");
            }
            l if l.starts_with("algorithmic") => {
                assert_eq!(c.kind, SingularityKind::AlgorithmicSingular, "{id}: {c:?}");
                assert_eq!(c.levels, vec![1, 2], "{id}");
            }
            other => panic!("{id}: unexpected label {other}"),
        }
        *counts.entry(c.kind.as_str()).or_insert(0) += 1;
        check_case(&absolute, case, &case["task_priority"], &q, tol, id);
        let rel = &case["relative_angles"];
        check_case(
            &relative,
            case,
            &rel["task_priority_theta"],
            &vecf(&rel["theta"]),
            tol,
            &format!("{id} (θ)"),
        );
    }
    assert_eq!(counts["regular"], 53, "{counts:?}");
    assert_eq!(counts["task_singular"], 7, "{counts:?}");
    assert_eq!(counts["algorithmic_singular"], 7, "{counts:?}");
}

/// Random stacks on random models.
fn random_stack(model: &Model, rng: &mut SplitMix64) -> Stack {
    let nf = model.frames().len();
    let mut tasks = Vec::new();
    let f = |rng: &mut SplitMix64| nullspace::FrameId(1 + rng.below(nf - 1));
    tasks.push(Task::new(
        "pos",
        TaskKind::Position {
            frame: f(rng),
            point: Vector3::new(0.1, 0.0, -0.05),
            components: vec![0, 1, 2],
        },
    ));
    tasks.push(Task::new(
        "orient_z",
        TaskKind::Position {
            frame: f(rng),
            point: Vector3::zeros(),
            components: vec![2],
        },
    ));
    tasks.push(Task::new(
        "com",
        TaskKind::CenterOfMass {
            components: vec![0, 1],
        },
    ));
    tasks.push(
        Task::new(
            "posture",
            TaskKind::Joint {
                coordinates: (0..model.nq()).collect(),
            },
        )
        .with_target(vec![0.0; model.nq()]),
    );
    Stack::new(model, tasks, vec![vec![0], vec![1, 2], vec![3]]).unwrap()
}

fn random_rhs(stack: &Stack, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
    stack
        .level_dims()
        .iter()
        .map(|&m| (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect())
        .collect()
}

#[test]
fn priority_properties_on_random_models() {
    let mut rng = SplitMix64::new(2024);
    for seed in 0..6 {
        let model = random_tree(10, 100 + seed).build().unwrap();
        let stack = random_stack(&model, &mut rng);
        let mut data = Data::new(&model);
        let mut state = stack.state(&model);
        for _ in 0..10 {
            let q = model.random_configuration(&mut rng);
            stack
                .evaluate(&model, &mut data, &mut state, &q, None)
                .unwrap();
            let rhs = random_rhs(&stack, &mut rng);
            let a = singularity::analyze(&stack, &state, &Default::default()).unwrap();
            let (qd, solver) = solve(&stack, &state, PrioritySettings::default(), &rhs);
            // the top level is executed exactly when J_1 has full rank (to rounding, which
            // grows with |q̇| when a lower level is nearly singular)
            let scale = 1.0 + qd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if a.levels[0].rank == a.levels[0].dim && a.levels[0].projected_sigma_min > 1e-4 {
                assert!(
                    solver.reports()[0]
                        .residual
                        .iter()
                        .all(|r| r.abs() < 1e-10 * scale),
                    "top level residual {:?}",
                    solver.reports()[0]
                );
            }
            // ranks used by the solver agree with the analysis
            for (rep, lev) in solver.reports().iter().zip(&a.levels) {
                assert_eq!(rep.rank, lev.projected_rank);
            }
            // P_K is symmetric and idempotent
            let n = model.nv();
            let mut solver = solver;
            let p = DMatrix::from_row_slice(n, n, solver.projector());
            assert!((&p - p.transpose()).amax() < 1e-12, "P symmetric");
            assert!((&p * &p - &p).amax() < 1e-10, "P idempotent");
            // lower levels never disturb higher ones: drop the last level, the others achieve the same
            let mut fewer =
                PrioritySolver::new(n, &stack.level_dims()[..2], PrioritySettings::default())
                    .unwrap();
            for k in 0..2 {
                let (j, b) = fewer.level_mut(k).unwrap();
                let (j0, b0) = solver_level(&solver, &stack, &state, k, &rhs);
                j.copy_from_slice(&j0);
                b.copy_from_slice(&b0);
            }
            let mut qd2 = vec![0.0; n];
            fewer.solve(&mut qd2).unwrap();
            for k in 0..2 {
                assert_close(
                    "higher levels unchanged by a lower one",
                    &fewer.reports()[k].achieved,
                    &solver.reports()[k].achieved,
                    1e-10 * scale,
                );
            }
            // the solution is the SVD-based reference recursion
            let reference = reference_solution(&stack, &state, &rhs);
            assert_close(
                "q̇ vs the reference recursion",
                &qd,
                &reference,
                1e-10 * scale,
            );
        }
    }
}

fn solver_level(
    _s: &PrioritySolver,
    stack: &Stack,
    state: &StackState,
    k: usize,
    rhs: &[Vec<f64>],
) -> (Vec<f64>, Vec<f64>) {
    let n = stack.nv();
    let mut j = Vec::new();
    for &t in &stack.levels()[k] {
        let jt = &state.jacobians[t];
        for i in 0..jt.nrows() {
            for c in 0..n {
                j.push(jt[(i, c)]);
            }
        }
    }
    (j, rhs[k].clone())
}

/// The recursion with nalgebra's SVD pseudoinverse, written plainly.
fn reference_solution(stack: &Stack, state: &StackState, rhs: &[Vec<f64>]) -> Vec<f64> {
    let n = stack.nv();
    let mut qd = DVector::zeros(n);
    let mut p = DMatrix::identity(n, n);
    for (k, level) in stack.levels().iter().enumerate() {
        let rows: Vec<DMatrix<f64>> = level.iter().map(|&t| state.jacobians[t].clone()).collect();
        let m: usize = rows.iter().map(|r| r.nrows()).sum();
        let mut j = DMatrix::zeros(m, n);
        let mut r = 0;
        for x in &rows {
            j.view_mut((r, 0), (x.nrows(), n)).copy_from(x);
            r += x.nrows();
        }
        let jbar = &j * &p;
        let pinv = singularity::pseudo_inverse(&jbar, 1e-9);
        qd += &pinv * (DVector::from_column_slice(&rhs[k]) - &j * &qd);
        p -= &pinv * &jbar;
    }
    qd.iter().copied().collect()
}

/// The weighted pseudoinverse W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹, and minimal weighted norm among solutions.
#[test]
fn weighted_pseudoinverse_is_correct() {
    let mut rng = SplitMix64::new(77);
    let (m, n) = (3, 7);
    for _ in 0..20 {
        let j = DMatrix::from_fn(m, n, |_, _| rng.uniform(-1.0, 1.0));
        let w: Vec<f64> = (0..n).map(|_| rng.uniform(0.2, 5.0)).collect();
        let b: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let settings = PrioritySettings {
            weights: Some(w.clone()),
            ..Default::default()
        };
        let mut solver = PrioritySolver::new(n, &[m], settings).unwrap();
        let (jj, bb) = solver.level_mut(0).unwrap();
        for r in 0..m {
            for c in 0..n {
                jj[r * n + c] = j[(r, c)];
            }
        }
        bb.copy_from_slice(&b);
        let mut qd = vec![0.0; n];
        solver.solve(&mut qd).unwrap();
        let winv = DMatrix::from_diagonal(&DVector::from_iterator(n, w.iter().map(|x| 1.0 / x)));
        let expected = &winv
            * j.transpose()
            * (&j * &winv * j.transpose()).try_inverse().unwrap()
            * DVector::from_column_slice(&b);
        assert_close("weighted pseudoinverse", &qd, expected.as_slice(), 1e-11);
        // any other solution q̇ + null motion has a larger weighted norm
        let wn = |x: &[f64]| x.iter().zip(&w).map(|(a, b)| b * a * a).sum::<f64>();
        let null = singularity::pseudo_inverse(&j, 1e-9);
        let pn = DMatrix::identity(n, n) - &null * &j;
        let other: Vec<f64> = (DVector::from_column_slice(&qd)
            + &pn * DVector::from_fn(n, |_, _| rng.uniform(-0.3, 0.3)))
        .iter()
        .copied()
        .collect();
        assert!(wn(&other) >= wn(&qd) - 1e-12);
    }
}

/// Damped least squares: bounded and continuous through the exam's algorithmic singularity,
/// equal to the exact solution away from singularities.
#[test]
fn damped_solution_is_continuous_and_tends_to_exact() {
    let model = builtin::load("planar3r-absolute").unwrap();
    let stack = exam_stack(&model);
    let mut data = Data::new(&model);
    let mut state = stack.state(&model);
    let rhs = [vec![0.2, -0.1], vec![0.3]];
    let damped = PrioritySettings {
        method: Method::Damped,
        ..Default::default()
    };
    // cross cos q3 = 0 (third link vertical): q3 from π/2 − 0.05 to π/2 + 0.05, J1 and J2 full rank
    let steps = 2001;
    let mut prev: Option<Vec<f64>> = None;
    let mut max_exact: f64 = 0.0;
    let mut max_damped: f64 = 0.0;
    for i in 0..steps {
        let q3 = std::f64::consts::FRAC_PI_2 - 0.05 + 0.1 * i as f64 / (steps - 1) as f64;
        let q = [0.4, 1.9, q3];
        stack
            .evaluate(&model, &mut data, &mut state, &q, None)
            .unwrap();
        let (qd, s) = solve(&stack, &state, damped.clone(), &rhs);
        let (qe, _) = solve(&stack, &state, PrioritySettings::default(), &rhs);
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        max_exact = max_exact.max(norm(&qe));
        max_damped = max_damped.max(norm(&qd));
        if let Some(p) = &prev {
            let jump = qd
                .iter()
                .zip(p)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(jump < 0.05, "damped q̇ jumps by {jump} at q3 = {q3}");
        }
        // the top task stays exact (J1 has full rank)
        assert!(s.reports()[0].residual.iter().all(|r| r.abs() < 1e-9));
        prev = Some(qd);
    }
    assert!(
        max_exact > 50.0,
        "the exact solution blows up near the singularity ({max_exact})"
    );
    assert!(max_damped < 10.0, "the damped one does not ({max_damped})");
    // away from singularities the damped and exact solutions coincide
    let q = [
        std::f64::consts::FRAC_PI_6,
        2.0 * std::f64::consts::FRAC_PI_3,
        -std::f64::consts::FRAC_PI_4,
    ];
    stack
        .evaluate(&model, &mut data, &mut state, &q, None)
        .unwrap();
    let (qd, s) = solve(&stack, &state, damped, &rhs);
    let (qe, _) = solve(&stack, &state, PrioritySettings::default(), &rhs);
    assert_close("damped = exact away from singularities", &qd, &qe, 1e-12);
    assert!(s.reports().iter().all(|r| r.damping == 0.0));
}

/// Task Jacobians and drifts of every kind against finite differences.
#[test]
fn task_jacobians_and_drifts_match_finite_differences() {
    let mut rng = SplitMix64::new(5);
    let model = random_tree(8, 9).build().unwrap();
    let f = nullspace::FrameId(model.frames().len() - 2);
    let tasks = vec![
        Task::new(
            "pos",
            TaskKind::Position {
                frame: f,
                point: Vector3::new(0.2, -0.1, 0.3),
                components: vec![2, 0],
            },
        ),
        Task::new(
            "com",
            TaskKind::CenterOfMass {
                components: vec![0, 1, 2],
            },
        ),
        Task::new("pose", TaskKind::Pose { frame: f }),
        Task::new(
            "lin",
            TaskKind::Linear {
                matrix: DMatrix::from_fn(2, model.nq(), |r, c| (r + 2 * c) as f64 * 0.1),
            },
        ),
        Task::new(
            "joints",
            TaskKind::Joint {
                coordinates: vec![3, 1],
            },
        ),
    ];
    let stack = Stack::sequential(&model, tasks).unwrap();
    let mut data = Data::new(&model);
    let mut st = stack.state(&model);
    let mut st2 = stack.state(&model);
    for _ in 0..5 {
        let q = model.random_configuration(&mut rng);
        let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        stack
            .evaluate(&model, &mut data, &mut st, &q, Some(&v))
            .unwrap();
        let h = 1e-6;
        for t in [0usize, 1, 3, 4] {
            // value derivative along each coordinate
            for c in 0..model.nq() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[c] += h;
                qm[c] -= h;
                stack
                    .evaluate(&model, &mut data, &mut st2, &qp, None)
                    .unwrap();
                let vp = st2.values[t].clone();
                stack
                    .evaluate(&model, &mut data, &mut st2, &qm, None)
                    .unwrap();
                for r in 0..vp.len() {
                    let d = (vp[r] - st2.values[t][r]) / (2.0 * h);
                    assert!(
                        (d - st.jacobians[t][(r, c)]).abs() < 1e-7,
                        "task {t} J[{r},{c}]"
                    );
                }
            }
        }
        // drifts: d/dt (J(q + s v) v) at s = 0
        let vv = DVector::from_column_slice(&v);
        let along = |s: f64| -> Vec<f64> { q.iter().zip(&v).map(|(a, b)| a + s * b).collect() };
        stack
            .evaluate(&model, &mut data, &mut st2, &along(h), None)
            .unwrap();
        let jp: Vec<DVector<f64>> = st2.jacobians.iter().map(|j| j * &vv).collect();
        stack
            .evaluate(&model, &mut data, &mut st2, &along(-h), None)
            .unwrap();
        for t in 0..stack.tasks().len() {
            let fd = (&jp[t] - &st2.jacobians[t] * &vv) / (2.0 * h);
            assert_close(
                &format!("task {} drift", stack.tasks()[t].name),
                &st.drifts[t],
                fd.as_slice(),
                2e-6,
            );
        }
    }
}

#[test]
fn bad_stacks_are_refused() {
    let model = builtin::load("planar3r-absolute").unwrap();
    let f = model.frame_id("ee").unwrap();
    let e = Stack::new(&model, vec![], vec![]).unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
    let bad = Task::new(
        "p",
        TaskKind::Position {
            frame: f,
            point: Vector3::zeros(),
            components: vec![],
        },
    );
    assert!(
        Stack::sequential(&model, vec![bad])
            .unwrap_err()
            .to_string()
            .contains("empty")
    );
    let bad = Task::new(
        "p",
        TaskKind::Position {
            frame: f,
            point: Vector3::zeros(),
            components: vec![3],
        },
    );
    assert!(
        Stack::sequential(&model, vec![bad])
            .unwrap_err()
            .to_string()
            .contains("out of range")
    );
    let bad = Task::new(
        "j",
        TaskKind::Joint {
            coordinates: vec![5],
        },
    );
    assert!(
        Stack::sequential(&model, vec![bad])
            .unwrap_err()
            .to_string()
            .contains("out of range")
    );
    let ok = Task::new(
        "p",
        TaskKind::Position {
            frame: f,
            point: Vector3::zeros(),
            components: vec![0],
        },
    );
    let e = Stack::sequential(&model, vec![ok.clone(), ok.clone()]).unwrap_err();
    assert!(e.to_string().contains("two tasks"), "{e}");
    let e = Stack::new(&model, vec![ok.clone()], vec![vec![0], vec![0]]).unwrap_err();
    assert!(e.to_string().contains("appears in 2 levels"), "{e}");
    let stack = Stack::sequential(&model, vec![ok]).unwrap();
    let mut solver = PrioritySolver::new(3, &[1], PrioritySettings::default()).unwrap();
    solver.level_mut(0).unwrap().1[0] = f64::NAN;
    assert!(solver.solve(&mut [0.0; 3]).is_err());
    assert!(
        stack
            .task_index("nope")
            .unwrap_err()
            .to_string()
            .contains("unknown task 'nope'")
    );
    let bad_w = PrioritySettings {
        weights: Some(vec![1.0, -1.0, 1.0]),
        ..Default::default()
    };
    assert!(PrioritySolver::new(3, &[1], bad_w).is_err());
}

/// The acceleration level: J_k q̈ + J̇_k q̇ = ẍ_k on the top level, and the same recursion.
#[test]
fn acceleration_level_solve() {
    let mut rng = SplitMix64::new(31);
    // the first seeded random model whose top task has full rank
    let (model, stack, mut data, mut state, q, _v) = (0..50)
        .find_map(|seed| {
            let model = random_tree(10, 200 + seed).build().unwrap();
            let stack = random_stack(&model, &mut rng);
            let mut data = Data::new(&model);
            let mut state = stack.state(&model);
            let q = model.random_configuration(&mut rng);
            let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
            stack
                .evaluate(&model, &mut data, &mut state, &q, Some(&v))
                .unwrap();
            let a = singularity::analyze(&stack, &state, &Default::default()).unwrap();
            (a.levels[0].rank == a.levels[0].dim && a.levels[0].projected_sigma_min > 1e-2)
                .then_some((model, stack, data, state, q, v))
        })
        .unwrap();
    let acc: Vec<Vec<f64>> = stack
        .tasks()
        .iter()
        .map(|t| (0..t.dim()).map(|_| rng.uniform(-1.0, 1.0)).collect())
        .collect();
    let mut solver =
        PrioritySolver::new(model.nv(), &stack.level_dims(), PrioritySettings::default()).unwrap();
    solver
        .load_stack_acceleration(&stack, &state, &acc)
        .unwrap();
    let mut qdd = vec![0.0; model.nv()];
    solver.solve(&mut qdd).unwrap();
    let j = &state.jacobians[0];
    let got = j * DVector::from_column_slice(&qdd) + DVector::from_column_slice(&state.drifts[0]);
    assert_close("top task acceleration", got.as_slice(), &acc[0], 1e-8);
    // without drifts the acceleration level is refused
    stack
        .evaluate(&model, &mut data, &mut state, &q, None)
        .unwrap();
    assert!(
        solver
            .load_stack_acceleration(&stack, &state, &acc)
            .is_err()
    );
}

/// Regression: near the rank tolerance the projected ranks can miss a conflict that the
/// stacked J_E shows; the conflicting levels are still named.
#[test]
fn conflict_levels_are_named_near_the_tolerance() {
    let model = builtin::load("planar3r-absolute").unwrap();
    let stack = exam_stack(&model);
    let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    stack
        .evaluate(
            &model,
            &mut data,
            &mut state,
            &[
                std::f64::consts::FRAC_PI_6,
                2.0 * std::f64::consts::FRAC_PI_3,
                -1.606,
            ],
            None,
        )
        .unwrap();
    let a = singularity::analyze(
        &stack,
        &state,
        &singularity::AnalysisSettings {
            rank_tolerance: 2e-2,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(a.classification.kind, SingularityKind::AlgorithmicSingular);
    assert_eq!(a.classification.levels, vec![1, 2]);
    assert!(
        a.classification
            .description
            .contains("level 1 ('p') and level 2 ('y_a')"),
        "{}",
        a.classification.description
    );
}
