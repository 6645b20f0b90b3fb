//! Issue 16 §2 (kernels): the dynamics kernels' shortcuts keep their results exact.
//!
//! * ABA and B⁻¹ on models with multi-DoF joints run the recursive block algorithms (one
//!   `k × k` Cholesky factor per joint) instead of the Cholesky factor of the whole `B`:
//!   Talos (`talos_reduced`, 38 velocities) on a free-flyer root against Pinocchio.
//! * CRBA writes only the entries of each joint with its subtree, and B⁻¹ works per subtree
//!   of the fixed root: the structural zeros stay exact zeros across calls at different
//!   configurations, and the results equal those of a fresh `Data`.

use crate::common::{assert_close, assert_mat_close, data_path, fixture, matf, vecf};
use crate::floating::{permutations, permuted};
use nalgebra::DMatrix;
use nullspace::model::JointModel;
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, dynamics, io};

const TOL: f64 = 1e-9;

fn talos(floating: bool) -> Model {
    let path = data_path("joints/talos_reduced.urdf");
    let loaded = io::load_description(path.to_str().unwrap()).unwrap();
    let description = if floating {
        loaded.description.floating_root()
    } else {
        loaded.description
    };
    description.build().unwrap()
}

/// Talos with a free-flyer root against `buildModelFromUrdf(path, JointModelFreeFlyer())`
/// (its joints in Pinocchio's order, permuted to ours): RNEA, CRBA, nle, the Coriolis matrix,
/// and ABA and B⁻¹ through the block recursion.
#[test]
fn talos_with_a_free_flyer_root_matches_pinocchio() {
    let fx = fixture("joints/talos_reduced_dynamics.json");
    let model = talos(true);
    assert_eq!((model.nq(), model.nv()), (39, 38));
    assert_eq!(model.joints()[0].model, JointModel::FreeFlyer);
    let (pq, pv) = permutations(&model, &fx);
    let n = model.nv();
    let mat = |s: &serde_json::Value, key: &str| {
        let m = matf(&s[key]);
        DMatrix::from_fn(n, n, |r, c| m[(pv[r], pv[c])])
    };
    let mut data = Data::new(&model);
    for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
        let what = |x: &str| format!("talos free-flyer sample {k} {x}");
        let vec = |key: &str, perm: &[usize]| permuted(&vecf(&s[key]), perm);
        let (q, v, a, tau) = (vec("q", &pq), vec("v", &pv), vec("a", &pv), vec("tau", &pv));
        let got = dynamics::rnea(&model, &mut data, &q, &v, &a).unwrap();
        assert_close(&what("rnea"), got, &vec("rnea", &pv), TOL);
        let got = dynamics::aba(&model, &mut data, &q, &v, &tau).unwrap();
        assert_close(&what("aba"), got, &vec("aba", &pv), TOL);
        let got = dynamics::nonlinear_effects(&model, &mut data, &q, &v).unwrap();
        assert_close(&what("nle"), got, &vec("nle", &pv), TOL);
        let got = dynamics::crba(&model, &mut data, &q).unwrap();
        assert_mat_close(&what("crba"), got, &mat(s, "crba"), TOL);
        let got = dynamics::minverse(&model, &mut data, &q).unwrap();
        assert_mat_close(&what("minverse"), got, &mat(s, "minverse"), TOL);
        let got = dynamics::coriolis_matrix(&model, &mut data, &q, &v).unwrap();
        assert_mat_close(&what("coriolis"), got, &mat(s, "coriolis"), TOL);
    }
}

/// The block ABA inverts RNEA and the block B⁻¹ inverts CRBA on the free-flyer Talos at
/// random states, one `Data` reused.
#[test]
fn block_aba_and_minverse_invert_rnea_and_crba_on_a_floating_tree() {
    let model = talos(true);
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(16);
    let n = model.nv();
    for _ in 0..5 {
        let q = model.random_configuration(&mut rng);
        let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let a: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let tau = dynamics::rnea(&model, &mut data, &q, &v, &a)
            .unwrap()
            .to_vec();
        let qdd = dynamics::aba(&model, &mut data, &q, &v, &tau).unwrap();
        let err = qdd
            .iter()
            .zip(&a)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-8, "aba(rnea(a)) − a = {err:e}");
        let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
        let mi = dynamics::minverse(&model, &mut data, &q).unwrap();
        assert_eq!(mi.transpose(), *mi, "B⁻¹ is exactly symmetric");
        let err = (&b * mi - DMatrix::identity(n, n)).amax();
        assert!(err < 1e-8, "B B⁻¹ − I = {err:e}");
    }
}

/// Fixed-base Talos: the legs, the torso and the arms hang from the fixed root, so B and B⁻¹
/// are block-diagonal over the root's subtrees. With one `Data` reused across random
/// configurations, every entry outside the blocks is exactly zero, and each result is the
/// same, bit for bit, as that of a fresh `Data`.
#[test]
fn structural_zeros_of_crba_and_minverse_stay_exact_on_a_fixed_base_tree() {
    let model = talos(false);
    let n = model.nv();
    assert_eq!(n, 32);
    // the root subtree of each velocity: its top ancestor below the fixed root
    let top: Vec<usize> = (0..n)
        .map(|i| {
            let mut b = i + 1;
            while model.joints()[b - 1].parent != 0 {
                b = model.joints()[b - 1].parent;
            }
            b
        })
        .collect();
    assert!(
        top.iter().any(|&t| t != top[0]),
        "Talos has several root subtrees"
    );
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(7);
    for _ in 0..4 {
        let q = model.random_configuration(&mut rng);
        let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
        let mi = dynamics::minverse(&model, &mut data, &q).unwrap().clone();
        let mut fresh = Data::new(&model);
        assert_eq!(b, *dynamics::crba(&model, &mut fresh, &q).unwrap());
        assert_eq!(mi, *dynamics::minverse(&model, &mut fresh, &q).unwrap());
        assert_eq!(mi.transpose(), mi);
        for r in 0..n {
            for c in 0..n {
                if top[r] != top[c] {
                    assert_eq!((b[(r, c)], mi[(r, c)]), (0.0, 0.0), "entry ({r}, {c})");
                }
            }
        }
        let err = (&b * &mi - DMatrix::identity(n, n)).amax();
        assert!(err < 1e-8, "B B⁻¹ − I = {err:e}");
    }
}

/// The constrained solver built for the model (`ConstrainedSolver::for_model`, B factorised
/// with the tree's sparsity, `B = Lᵀ L`) gives the dense solver's q̈ and λ, by KKT and by
/// projection, on Talos with both soles held, fixed and floating.
#[test]
fn the_tree_factorisation_gives_the_dense_constrained_dynamics() {
    use nullspace::constrained::ConstrainedSolver;
    use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    for floating in [false, true] {
        let model = talos(floating);
        let n = model.nv();
        let held = |frame: &str| {
            Constraint::new(
                frame,
                ConstraintKind::PointAtPosition {
                    frame: frame.into(),
                    point: nalgebra::Vector3::zeros(),
                    position: nalgebra::Vector3::new(0.1, -0.2, 0.0),
                },
            )
        };
        let mut set = ConstraintSet::new(
            &model,
            vec![held("left_sole_link"), held("right_sole_link")],
        )
        .unwrap();
        let mut tree = ConstrainedSolver::for_model(&model, set.dim());
        let mut dense = ConstrainedSolver::new(n, set.dim());
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(3);
        for k in 0..4 {
            let q = model.random_configuration(&mut rng);
            let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let tau: Vec<f64> = (0..n).map(|_| rng.uniform(-10.0, 10.0)).collect();
            set.evaluate(&model, &mut data, &q, &v).unwrap();
            let (b, nle) =
                dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v).unwrap();
            let (a, g) = (set.jacobian(), set.adot_qdot());
            let what = format!("floating {floating} sample {k}");
            tree.solve_kkt(b, nle, a, g, &tau).unwrap();
            dense.solve_kkt(b, nle, a, g, &tau).unwrap();
            assert_close(&format!("{what} kkt q̈"), tree.qdd(), dense.qdd(), 1e-9);
            assert_close(
                &format!("{what} kkt λ"),
                tree.lambda(),
                dense.lambda(),
                1e-9,
            );
            tree.solve_projection(b, nle, a, g, &tau).unwrap();
            dense.solve_projection(b, nle, a, g, &tau).unwrap();
            assert_close(
                &format!("{what} projection q̈"),
                tree.qdd(),
                dense.qdd(),
                1e-9,
            );
        }
    }
}
