//! The one Cholesky factorisation and triangular solve of the library, over strided nalgebra
//! matrices: a column-major [`nalgebra::DMatrix`] (the dynamics' `B(q)`), a view of one, or a
//! row-major buffer seen through [`row_major_mut`] (the priority, SNS and HQP solvers' Gram
//! matrices). The stride types are generic parameters, so each layout gets its own
//! monomorphised loop and a wrong stride cannot be passed silently.
//!
//! For a symmetric positive-definite `A` (only its lower triangle is read):
//!
//! ```text
//! l_jj = √(a_jj − Σ_{k<j} l_jk²),   l_ij = (a_ij − Σ_{k<j} l_ik l_jk) / l_jj   (i > j)
//! L y = b:   y_i = (b_i − Σ_{k<i} l_ik y_k) / l_ii
//! Lᵀ x = y:  x_i = (y_i − Σ_{k>i} l_ki x_k) / l_ii
//! ```
//!
//! (Golub & Van Loan, *Matrix Computations*, 4th ed., Alg. 4.2.1, the "gaxpy" Cholesky in its
//! inner-product form). A squared pivot `d ≤ floor`, or one that is not finite, stops the
//! factorisation and is returned as [`NonPositivePivot`] with its index, as faer's
//! `LltError::NonPositivePivot { index }`.
//!
//! # Examples
//!
//! ```
//! use nalgebra::DMatrix;
//! use nullspace::linalg::cholesky::{cholesky_factor, cholesky_solve};
//! let mut a = DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 2.0, 3.0]);
//! cholesky_factor(&mut a, 0.0).unwrap();
//! let mut x = [2.0, 1.0];
//! cholesky_solve(&a, &mut x); // A x = b
//! assert!((x[0] - 0.5).abs() < 1e-15 && x[1].abs() < 1e-15);
//! ```

use nalgebra::{Dim, Dyn, Matrix, MatrixView, MatrixViewMut, RawStorage, RawStorageMut, U1};

/// A row-major matrix view: rows `ncols` elements apart, columns contiguous.
pub type RowMajor<'a> = MatrixView<'a, f64, Dyn, Dyn, Dyn, U1>;

/// A mutable row-major matrix view (see [`RowMajor`]).
pub type RowMajorMut<'a> = MatrixViewMut<'a, f64, Dyn, Dyn, Dyn, U1>;

/// The pivot at which [`cholesky_factor`] stopped: `d = a_jj − Σ_{k<j} l_jk²` was not above
/// the floor (or not finite). The matrix is not positive definite to that floor; rows and
/// columns before `index` hold a valid factor of the leading block.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// use nullspace::linalg::cholesky::{cholesky_factor, NonPositivePivot};
/// let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
/// assert_eq!(cholesky_factor(&mut a, 0.0), Err(NonPositivePivot { index: 1, value: -3.0 }));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonPositivePivot {
    /// Row (and column) of the failed pivot.
    pub index: usize,
    /// The squared pivot `d` found there.
    pub value: f64,
}

/// The row-major `nrows × ncols` matrix in the first `nrows · ncols` entries of `data`, or
/// `None` if `data` is shorter.
///
/// # Examples
///
/// ```
/// let g = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
/// let v = nullspace::linalg::cholesky::row_major(&g, 2, 3).unwrap();
/// assert_eq!((v[(0, 2)], v[(1, 0)]), (3.0, 4.0));
/// assert!(nullspace::linalg::cholesky::row_major(&g, 3, 3).is_none());
/// ```
pub fn row_major(data: &[f64], nrows: usize, ncols: usize) -> Option<RowMajor<'_>> {
    let len = nrows.checked_mul(ncols)?;
    let data = data.get(..len)?;
    Some(MatrixView::from_slice_with_strides_generic(
        data,
        Dyn(nrows),
        Dyn(ncols),
        Dyn(ncols.max(1)),
        U1,
    ))
}

/// The mutable form of [`row_major`].
///
/// # Examples
///
/// ```
/// let mut g = [0.0; 4];
/// let mut v = nullspace::linalg::cholesky::row_major_mut(&mut g, 2, 2).unwrap();
/// v[(1, 0)] = 7.0;
/// assert_eq!(g, [0.0, 0.0, 7.0, 0.0]);
/// ```
pub fn row_major_mut(data: &mut [f64], nrows: usize, ncols: usize) -> Option<RowMajorMut<'_>> {
    let len = nrows.checked_mul(ncols)?;
    let data = data.get_mut(..len)?;
    Some(MatrixViewMut::from_slice_with_strides_generic(
        data,
        Dyn(nrows),
        Dyn(ncols),
        Dyn(ncols.max(1)),
        U1,
    ))
}

/// A floor for [`cholesky_factor`] relative to the largest diagonal entry:
/// `rel · max(max_i |a_ii|, f64::MIN_POSITIVE)`, the tolerance of the dynamics (a pivot below
/// 1e-12 of the largest diagonal inertia is singular).
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, -8.0]));
/// assert_eq!(nullspace::linalg::cholesky::relative_floor(&a, 1e-12), 8e-12);
/// ```
pub fn relative_floor<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    a: &Matrix<f64, R, C, S>,
    rel: f64,
) -> f64 {
    let n = a.nrows().min(a.ncols());
    let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
    rel * scale.max(f64::MIN_POSITIVE)
}

/// Cholesky factorisation in place: on success the lower triangle of the square matrix `a`
/// holds `L` with `A = L Lᵀ` (only the lower triangle of `A` is read; the strict upper
/// triangle is left as it was). Squared pivots `d ≤ floor` (use 0 for "positive") or not
/// finite stop it with [`NonPositivePivot`]. Does not allocate.
///
/// # Errors
///
/// [`NonPositivePivot`] with the index of the first failed pivot (a non-square `a` fails at
/// pivot `min(nrows, ncols)` unless it is empty).
///
/// # Examples
///
/// ```
/// use nullspace::linalg::cholesky::{cholesky_factor, row_major_mut};
/// let mut g = [4.0, 0.0, 2.0, 2.0]; // row-major [[4, ·], [2, 2]]
/// cholesky_factor(&mut row_major_mut(&mut g, 2, 2).unwrap(), 0.0).unwrap();
/// assert_eq!(g, [2.0, 0.0, 1.0, 1.0]); // L = [[2, ·], [1, 1]]
/// let mut g = [1.0, 0.0, 0.0, 1e-12];
/// let err = cholesky_factor(&mut row_major_mut(&mut g, 2, 2).unwrap(), 1e-10).unwrap_err();
/// assert_eq!(err.index, 1);
/// ```
pub fn cholesky_factor<R: Dim, C: Dim, S: RawStorageMut<f64, R, C>>(
    a: &mut Matrix<f64, R, C, S>,
    floor: f64,
) -> Result<(), NonPositivePivot> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(NonPositivePivot {
            index: n.min(a.ncols()),
            value: f64::NAN,
        });
    }
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if !(d > floor) || !d.is_finite() {
            return Err(NonPositivePivot { index: j, value: d });
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    Ok(())
}

/// [`cholesky_factor`] of the row-major m×m matrix in the first m² entries of `g` (a shorter
/// `g` fails at pivot 0 with a NaN value).
///
/// # Errors
///
/// [`NonPositivePivot`] as [`cholesky_factor`].
///
/// # Examples
///
/// ```
/// let mut g = [4.0, 2.0, 2.0, 1.0]; // [[4, 2], [2, 1]]: singular
/// let err = nullspace::linalg::cholesky::cholesky_rows(&mut g, 2, 1e-12).unwrap_err();
/// assert_eq!(err.index, 1);
/// ```
pub fn cholesky_rows(g: &mut [f64], m: usize, floor: f64) -> Result<(), NonPositivePivot> {
    match row_major_mut(g, m, m) {
        Some(mut a) => cholesky_factor(&mut a, floor),
        None => Err(NonPositivePivot {
            index: 0,
            value: f64::NAN,
        }),
    }
}

/// Solves `L y = b` in place (`x` holds b, then y), `L` the lower triangle of `l`
/// (n × n, n = `x.len()` at most the size of `l`). Does not allocate.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// let l = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 1.0, 1.0]);
/// let mut b = [4.0, 3.0];
/// nullspace::linalg::cholesky::solve_lower(&l, &mut b);
/// assert_eq!(b, [2.0, 1.0]);
/// ```
pub fn solve_lower<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    l: &Matrix<f64, R, C, S>,
    x: &mut [f64],
) {
    let n = x.len().min(l.nrows()).min(l.ncols());
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
}

/// Solves `Lᵀ x = y` in place (`x` holds y, then x), `L` the lower triangle of `l`. Does
/// not allocate.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// let l = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 1.0, 1.0]); // Lᵀ = [[2, 1], [0, 1]]
/// let mut y = [3.0, 1.0];
/// nullspace::linalg::cholesky::solve_lower_transpose(&l, &mut y);
/// assert_eq!(y, [1.0, 1.0]);
/// ```
pub fn solve_lower_transpose<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    l: &Matrix<f64, R, C, S>,
    x: &mut [f64],
) {
    let n = x.len().min(l.nrows()).min(l.ncols());
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
}

/// Solves `L Lᵀ x = b` in place with the factor of [`cholesky_factor`]: [`solve_lower`] then
/// [`solve_lower_transpose`].
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// use nullspace::linalg::cholesky::{cholesky_factor, cholesky_solve};
/// let mut a = DMatrix::from_row_slice(2, 2, &[4.0, 0.0, 0.0, 1.0]);
/// cholesky_factor(&mut a, 0.0).unwrap();
/// let mut x = [8.0, 3.0];
/// cholesky_solve(&a, &mut x);
/// assert_eq!(x, [2.0, 3.0]);
/// ```
pub fn cholesky_solve<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    l: &Matrix<f64, R, C, S>,
    x: &mut [f64],
) {
    solve_lower(l, x);
    solve_lower_transpose(l, x);
}
