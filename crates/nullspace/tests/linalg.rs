//! The one Cholesky of `linalg::cholesky`: the same factor over every layout (column-major
//! `DMatrix`, row-major slices), the failed pivot's index reported, and the dynamics and the
//! constrained solver using it.

use nalgebra::{DMatrix, DVector};
use nullspace::constrained::ConstrainedSolver;
use nullspace::linalg::cholesky::{
    NonPositivePivot, cholesky_factor, cholesky_rows, cholesky_solve, relative_floor,
};
use nullspace::linalg::{backward_substitute, cholesky_in_place, forward_substitute};
use nullspace::{Data, Error, NumericError, builtin, dynamics};

/// A seeded SPD matrix `M Mᵀ + I` of size n.
fn spd(n: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let m = DMatrix::from_fn(n, n, |_, _| next());
    &m * m.transpose() + DMatrix::identity(n, n)
}

#[test]
fn one_factor_for_every_layout() {
    for (n, seed) in [(1, 1), (2, 2), (3, 3), (6, 4), (7, 5), (12, 6), (30, 7)] {
        let a = spd(n, seed);
        // column-major DMatrix
        let mut l = a.clone();
        cholesky_factor(&mut l, 0.0).unwrap();
        let lower = l.lower_triangle();
        assert!((&lower * lower.transpose() - &a).amax() < 1e-12, "n = {n}");
        // row-major slice (A is symmetric, so its row-major buffer is its transpose's)
        let mut g: Vec<f64> = a.transpose().as_slice().to_vec();
        assert!(cholesky_in_place(&mut g, n));
        for i in 0..n {
            for j in 0..=i {
                assert_eq!(g[i * n + j], l[(i, j)], "n = {n} ({i}, {j})");
            }
        }
        // the solves agree, and solve A x = b
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut x1 = b.clone();
        cholesky_solve(&l, &mut x1);
        let mut x2 = b.clone();
        forward_substitute(&g, n, &mut x2);
        backward_substitute(&g, n, &mut x2);
        assert_eq!(x1, x2);
        let r = &a * DVector::from_column_slice(&x1) - DVector::from_column_slice(&b);
        assert!(r.amax() < 1e-10, "n = {n}: residual {}", r.amax());
    }
}

#[test]
fn the_failed_pivot_is_named() {
    // rank 2 of 3: the third pivot is (close to) zero
    let v = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    let mut a = &v * v.transpose();
    let floor = relative_floor(&a, 1e-12);
    let err = cholesky_factor(&mut a, floor).unwrap_err();
    assert_eq!(err.index, 2);
    assert!(err.value <= floor);
    // a NaN is never positive
    let mut g = [1.0, 0.0, 0.0, f64::NAN];
    assert!(matches!(
        cholesky_rows(&mut g, 2, 0.0),
        Err(NonPositivePivot { index: 1, .. })
    ));
    // a buffer too short is refused, not indexed past its end
    assert!(cholesky_rows(&mut [1.0; 3], 2, 0.0).is_err());
    assert!(!cholesky_in_place(&mut [1.0; 3], 2));
    // a non-square matrix is refused
    let mut rect = DMatrix::<f64>::zeros(2, 3);
    assert!(cholesky_factor(&mut rect, 0.0).is_err());
}

/// The constrained solver's singular B reports the coordinate at which the factor failed.
#[test]
fn constrained_solver_reports_the_singular_coordinate() {
    // the second of three coordinates carries nothing
    let b = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 0.0, 2.0]));
    let a = DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 1.0]);
    let mut solver = ConstrainedSolver::new(3, 1);
    let err = solver
        .solve_kkt(&b, &[0.0; 3], &a, &[0.0], &[0.0; 3])
        .unwrap_err();
    match &err {
        Error::Numeric(NumericError::SingularInertia { index, .. }) => assert_eq!(*index, 1),
        other => panic!("expected SingularInertia, got {other:?}"),
    }
    assert!(
        err.to_string()
            .starts_with("inertia matrix B: is not positive definite")
    );
}

/// The dynamics' Cholesky path (a non-identity coordinate map: the Panda's mimic finger) uses
/// the same factor: q̈ of `aba` and `B⁻¹` of `minverse` match the factor of `crba`'s B.
#[test]
fn dynamics_cholesky_path_matches_the_factor_of_b() {
    let model = builtin::load("panda").unwrap();
    assert!(!model.coordinates().is_identity());
    let mut data = Data::new(&model);
    let n = model.nv();
    let q: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
    let v: Vec<f64> = (0..n).map(|i| 0.05 * (i as f64 - 3.0)).collect();
    let tau: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
    let mut l = dynamics::crba(&model, &mut data, &q).unwrap().clone();
    cholesky_factor(&mut l, 0.0).unwrap();
    let nle = dynamics::nonlinear_effects(&model, &mut data, &q, &v)
        .unwrap()
        .to_vec();
    let mut want: Vec<f64> = tau.iter().zip(&nle).map(|(t, n)| t - n).collect();
    cholesky_solve(&l, &mut want);
    let qdd = dynamics::aba(&model, &mut data, &q, &v, &tau).unwrap();
    for (a, b) in qdd.iter().zip(&want) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let minv = dynamics::minverse(&model, &mut data, &q).unwrap();
    let mut e0 = vec![0.0; n];
    e0[0] = 1.0;
    cholesky_solve(&l, &mut e0);
    for i in 0..n {
        assert!((minv[(i, 0)] - e0[i]).abs() < 1e-9);
    }
}
