//! Issue 16, `constrained_fd_full` on free-flyer models: one frame's origin held on the panda
//! and Talos on a free-flyer root, solved as `nullspace bench` does (the frame Jacobian and
//! drift, B and n, the KKT solve with the tree factorisation of
//! [`ConstrainedSolver::for_model`]), against Pinocchio 4.1's `constraintDynamics` and the
//! KKT by hand (`tests/data/ff_constrained/`), and the identities `B q̈ + n = τ + Aᵀλ`,
//! `A q̈ + Ȧq̇ = 0` on random states.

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
            for (qk, lk) in [
                ("qdd", "lambda"),
                ("qdd_constraint_dynamics", "lambda_constraint_dynamics"),
            ] {
                assert_close(&what(qk), &qdd, &permuted(&vecf(&s[qk]), &pv), 1e-8);
                assert_close(&what(lk), &lambda, &vecf(&s[lk]), 1e-7);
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
