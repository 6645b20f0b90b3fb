//! Issue 16, `constrained_fd_full` on free-flyer models: one frame's origin held on the panda
//! and Talos on a free-flyer root, solved by the three calls (the frame Jacobian and drift,
//! B and n, the KKT solve with the tree factorisation of [`ConstrainedSolver::for_model`])
//! and by the fused `ConstrainedSolver::forward_dynamics` that `nullspace bench` times (the
//! articulated-body path), against Pinocchio 4.1's `constraintDynamics` and the KKT by hand
//! (`tests/data/ff_constrained/`), the identities `B q̈ + n = τ + Aᵀλ`, `A q̈ + Ȧq̇ = 0` on
//! random states, and the two paths against each other on every shipped model.

use crate::common::{assert_close, data_path, fixture, matf, repo_path, vecf};
use crate::floating::{permutations, permuted};
use nalgebra::{DMatrix, Vector3};
use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, dynamics, io};

/// A URDF on a free-flyer root with some joints locked at 0.
fn floating(path: &str, locked: &[&str]) -> Model {
    let loaded = io::load_description(path).unwrap();
    let mut d = loaded.description.clone().floating_root();
    for j in locked {
        d = d.lock(*j, 0.0);
    }
    d.build().unwrap()
}

/// The two models of the fixtures: (fixture, model, held frame).
fn models() -> Vec<(&'static str, Model, &'static str)> {
    let talos = data_path("joints/talos_reduced.urdf");
    vec![
        (
            "ff_constrained/panda_ff.json",
            floating(
                &repo_path("examples/urdf/panda.urdf"),
                &["panda_finger_joint1", "panda_finger_joint2"],
            ),
            "panda_hand_tcp",
        ),
        (
            "ff_constrained/talos_reduced_ff.json",
            floating(talos.to_str().unwrap(), &[]),
            "arm_left_7_link",
        ),
    ]
}

/// The bench's problem: `frame`'s origin held at `position` (3 rows).
fn held(model: &Model, frame: &str, position: Vector3<f64>) -> ConstraintSet {
    let kind = ConstraintKind::PointAtPosition {
        frame: frame.into(),
        point: Vector3::zeros(),
        position,
    };
    ConstraintSet::new(model, vec![Constraint::new("held", kind)]).unwrap()
}

/// Solves the bench's `constrained_fd_full` at (q, v, τ): (q̈, λ, A, Ȧv, B, n).
type Solved = (
    Vec<f64>,
    Vec<f64>,
    DMatrix<f64>,
    Vec<f64>,
    DMatrix<f64>,
    Vec<f64>,
);
fn solve(
    model: &Model,
    set: &mut ConstraintSet,
    solver: &mut ConstrainedSolver,
    data: &mut Data,
    (q, v, tau): (&[f64], &[f64], &[f64]),
) -> Solved {
    set.evaluate(model, data, q, v).unwrap();
    let (b, nle) = dynamics::mass_matrix_and_nonlinear_effects(model, data, q, v).unwrap();
    let (b, nle) = (b.clone(), nle.to_vec());
    solver
        .solve_kkt(&b, &nle, set.jacobian(), set.adot_qdot(), tau)
        .unwrap();
    (
        solver.qdd().to_vec(),
        solver.lambda().to_vec(),
        set.jacobian().clone(),
        set.adot_qdot().to_vec(),
        b,
        nle,
    )
}

/// q̈ and λ of the tree-factorised KKT (the bench's path) against Pinocchio 4.1's
/// `constraintDynamics` (CONTACT_3D, LOCAL_WORLD_ALIGNED) and the KKT assembled by hand, on
/// the panda (13 velocities) and Talos (38) on a free-flyer, 4 states each.
#[test]
fn free_flyer_constrained_fd_matches_pinocchio() {
    for (name, model, frame) in models() {
        let fx = fixture(name);
        assert_eq!(model.nv(), fx["nv"].as_u64().unwrap() as usize, "{name}");
        let (pq, pv) = permutations(&model, &fx);
        let mut data = Data::new(&model);
        let mut solver = ConstrainedSolver::for_model(&model, 3);
        let mut fused = ConstrainedSolver::new(model.nv(), 3);
        for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
            let what = |x: &str| format!("{name} sample {k} {x}");
            let (q, v, tau) = (
                permuted(&vecf(&s["q"]), &pq),
                permuted(&vecf(&s["v"]), &pv),
                permuted(&vecf(&s["tau"]), &pv),
            );
            let position = Vector3::from_vec(vecf(&s["position"]));
            let mut set = held(&model, frame, position);
            let (qdd, lambda, a, adot_v, _, nle) =
                solve(&model, &mut set, &mut solver, &mut data, (&q, &v, &tau));
            assert!(set.h().iter().all(|h| h.abs() < 1e-12), "{}", what("h"));
            let a_pin = matf(&s["constraint_jacobian"]);
            let a_want = DMatrix::from_fn(3, model.nv(), |i, c| a_pin[(i, pv[c])]);
            assert!((&a - &a_want).amax() < 1e-10, "{}", what("A"));
            assert_close(&what("Ȧv"), &adot_v, &vecf(&s["adot_v"]), 1e-9);
            assert_close(&what("n"), &nle, &permuted(&vecf(&s["nle"]), &pv), 1e-9);
            // and the fused call of the bench (a solver of `new`: its first call allocates)
            fused
                .forward_dynamics(&model, &mut data, &mut set, &q, &v, &tau)
                .unwrap();
            assert!(
                set.h().iter().all(|h| h.abs() < 1e-12),
                "{}",
                what("fused h")
            );
            assert_close(
                &what("fused Ȧv"),
                set.adot_qdot(),
                &vecf(&s["adot_v"]),
                1e-9,
            );
            for (qk, lk) in [
                ("qdd", "lambda"),
                ("qdd_constraint_dynamics", "lambda_constraint_dynamics"),
            ] {
                for (x, l) in [(&qdd[..], &lambda[..]), (fused.qdd(), fused.lambda())] {
                    assert_close(&what(qk), x, &permuted(&vecf(&s[qk]), &pv), 1e-8);
                    assert_close(&what(lk), l, &vecf(&s[lk]), 1e-7);
                }
            }
        }
    }
}

/// On random states (fixed seeds) of both models: `B q̈ + n = τ + Aᵀλ` and `A q̈ + Ȧv = 0`
/// to rounding, and the tree-factorised solve equals the dense one (`ConstrainedSolver::new`).
#[test]
fn free_flyer_constrained_fd_identities() {
    for (seed, (name, model, frame)) in models().into_iter().enumerate() {
        let nv = model.nv();
        let mut rng = SplitMix64::new(1600 + seed as u64);
        let mut data = Data::new(&model);
        let (mut tree, mut dense) = (
            ConstrainedSolver::for_model(&model, 3),
            ConstrainedSolver::new(nv, 3),
        );
        let mut set = held(&model, frame, Vector3::zeros());
        for k in 0..20 {
            let q = model.random_configuration(&mut rng);
            let v: Vec<f64> = (0..nv).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let tau: Vec<f64> = (0..nv).map(|_| rng.uniform(-10.0, 10.0)).collect();
            let (qdd, lambda, a, adot_v, b, nle) =
                solve(&model, &mut set, &mut tree, &mut data, (&q, &v, &tau));
            let scale = 1.0 + b.amax() * qdd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let qdd_v = nalgebra::DVector::from_column_slice(&qdd);
            let lam_v = nalgebra::DVector::from_column_slice(&lambda);
            let residual = &b * &qdd_v + nalgebra::DVector::from_column_slice(&nle)
                - nalgebra::DVector::from_column_slice(&tau)
                - a.transpose() * &lam_v;
            assert!(
                residual.amax() < 1e-10 * scale,
                "{name} state {k}: B q̈ + n − τ − Aᵀλ {}",
                residual.amax()
            );
            let c = &a * &qdd_v + nalgebra::DVector::from_column_slice(&adot_v);
            assert!(
                c.amax() < 1e-10 * scale,
                "{name} state {k}: A q̈ + Ȧv {}",
                c.amax()
            );
            dense.solve_kkt(&b, &nle, &a, &adot_v, &tau).unwrap();
            let tol = 1e-12
                * (1.0
                    + qdd
                        .iter()
                        .chain(&lambda)
                        .fold(0.0f64, |m, x| m.max(x.abs())));
            for (x, y) in qdd
                .iter()
                .chain(&lambda)
                .zip(dense.qdd().iter().chain(dense.lambda()))
            {
                assert!((x - y).abs() < tol, "{name} state {k}: tree {x} dense {y}");
            }
        }
    }
}

/// Issue 16: `ConstrainedSolver::forward_dynamics` (the articulated-body path of one held
/// point) equals the three calls (`ConstraintSet::evaluate`,
/// `mass_matrix_and_nonlinear_effects`, `solve_kkt`) on random states (fixed seeds) of every
/// shipped model and the two free-flyers, for a point held in 3, 2 and 1 rows and for a set
/// of two constraints (the general path): q̈, λ, Aᵀλ, h, A and Ȧq̇ within `TOL` relative.
#[test]
fn forward_dynamics_equals_the_three_calls() {
    const TOL: f64 = 1e-11;
    let mut all: Vec<(String, Model, String)> = models()
        .into_iter()
        .map(|(n, m, f)| (n.to_string(), m, f.to_string()))
        .collect();
    for name in nullspace::builtin::NAMES {
        let model = nullspace::builtin::load(name).unwrap();
        let frame = model.frames().last().unwrap().name.clone();
        all.push((name.to_string(), model, frame));
    }
    let mut worst = 0.0f64;
    for (seed, (name, model, frame)) in all.into_iter().enumerate() {
        let nv = model.nv();
        let mut rng = SplitMix64::new(1700 + seed as u64);
        let p = Vector3::new(0.01, -0.02, 0.03);
        let f = || frame.clone();
        let kinds = vec![
            vec![ConstraintKind::PointAtPosition {
                frame: f(),
                point: p,
                position: Vector3::zeros(),
            }],
            vec![ConstraintKind::PointOnLine {
                frame: f(),
                point: p,
                line_point: Vector3::x(),
                direction: Vector3::new(0.3, -1.0, 0.2),
            }],
            vec![ConstraintKind::PointOnPlane {
                frame: f(),
                point: p,
                plane_point: Vector3::y(),
                normal: Vector3::new(1.0, 0.5, -0.2),
            }],
            vec![
                ConstraintKind::PointCoordinate {
                    frame: f(),
                    point: p,
                    component: 2,
                    value: 0.4,
                },
                ConstraintKind::JointValue {
                    coordinate: nv - 1,
                    value: 0.1,
                },
            ],
        ];
        for kind in kinds {
            let cs = kind
                .into_iter()
                .enumerate()
                .map(|(i, k)| Constraint::new(format!("c{i}"), k))
                .collect();
            let mut set = ConstraintSet::new(&model, cs).unwrap();
            let m = set.dim();
            let (mut fused, mut calls) = (
                ConstrainedSolver::for_model(&model, m),
                ConstrainedSolver::for_model(&model, m),
            );
            let (mut d1, mut d2) = (Data::new(&model), Data::new(&model));
            for k in 0..10 {
                let q = model.random_configuration(&mut rng);
                let v: Vec<f64> = (0..nv).map(|_| rng.uniform(-1.0, 1.0)).collect();
                let tau: Vec<f64> = (0..nv).map(|_| rng.uniform(-10.0, 10.0)).collect();
                fused
                    .forward_dynamics(&model, &mut d1, &mut set, &q, &v, &tau)
                    .unwrap();
                let (h1, a1, g1) = (
                    set.h().to_vec(),
                    set.jacobian().clone(),
                    set.adot_qdot().to_vec(),
                );
                set.evaluate(&model, &mut d2, &q, &v).unwrap();
                let (b, nle) =
                    dynamics::mass_matrix_and_nonlinear_effects(&model, &mut d2, &q, &v).unwrap();
                calls
                    .solve_kkt(b, nle, set.jacobian(), set.adot_qdot(), &tau)
                    .unwrap();
                let what = |x: &str| format!("{name} {m} rows, state {k}: {x}");
                for (x, got, want) in [
                    ("q̈", fused.qdd(), calls.qdd()),
                    ("λ", fused.lambda(), calls.lambda()),
                    ("Aᵀλ", fused.constraint_force(), calls.constraint_force()),
                    ("h", &h1[..], set.h()),
                    ("A", a1.as_slice(), set.jacobian().as_slice()),
                    ("Ȧq̇", &g1[..], set.adot_qdot()),
                ] {
                    let scale = want.iter().fold(1.0f64, |s, y| s.max(y.abs()));
                    let err = got
                        .iter()
                        .zip(want)
                        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()))
                        / scale;
                    worst = worst.max(err);
                    assert!(err <= TOL, "{}: {err:e} relative", what(x));
                }
            }
        }
    }
    eprintln!("forward_dynamics vs the three calls: worst relative difference {worst:e}");
}

/// The fused path's corner cases: a point of the world (A = 0, S = 0: rank 0 by the
/// pseudoinverse, λ = 0, q̈ the unconstrained ABA's), and a solver of the wrong size.
#[test]
fn forward_dynamics_corner_cases() {
    let model = nullspace::builtin::load("ur5").unwrap();
    let world = model
        .frames()
        .iter()
        .find(|f| f.body == 0)
        .unwrap()
        .name
        .clone();
    let mut set = held(&model, &world, Vector3::zeros());
    let mut solver = ConstrainedSolver::for_model(&model, 3);
    let mut data = Data::new(&model);
    let (q, v, u) = ([0.1, -0.5, 0.8, 0.0, 0.3, 0.0], [0.2; 6], [1.0; 6]);
    let report = solver
        .forward_dynamics(&model, &mut data, &mut set, &q, &v, &u)
        .unwrap()
        .clone();
    assert_eq!(
        (report.rank, report.inverse),
        (0, nullspace::constrained::SchurInverse::Pseudoinverse)
    );
    assert!(solver.lambda().iter().all(|l| *l == 0.0));
    let free = dynamics::aba(&model, &mut data, &q, &v, &u).unwrap();
    assert!(
        solver
            .qdd()
            .iter()
            .zip(free)
            .all(|(x, y)| (x - y).abs() < 1e-12)
    );
    // a solver of the wrong size is refused
    let mut two = ConstrainedSolver::for_model(&model, 2);
    assert!(
        two.forward_dynamics(&model, &mut data, &mut set, &q, &v, &u)
            .is_err()
    );
}
