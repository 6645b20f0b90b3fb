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

/// Read access to the entries of a square matrix, whatever its layout: the one text of each
/// algorithm below is monomorphised per layout (nalgebra strides, row-major slices), so the
/// row-major solver buffers keep plain slice indexing.
trait Entries {
    fn at(&self, i: usize, j: usize) -> f64;
}

/// Write access (see [`Entries`]).
trait EntriesMut: Entries {
    fn set(&mut self, i: usize, j: usize, v: f64);
}

impl<R: Dim, C: Dim, S: RawStorage<f64, R, C>> Entries for Matrix<f64, R, C, S> {
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self[(i, j)]
    }
}

impl<R: Dim, C: Dim, S: RawStorageMut<f64, R, C>> EntriesMut for Matrix<f64, R, C, S> {
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, v: f64) {
        self[(i, j)] = v;
    }
}

/// A row-major m×m buffer (`data.len() ≥ m²`, checked by the callers).
struct Rows<T> {
    data: T,
    m: usize,
}

impl<T: AsRef<[f64]>> Entries for Rows<T> {
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.data.as_ref()[i * self.m + j]
    }
}

impl<T: AsRef<[f64]> + AsMut<[f64]>> EntriesMut for Rows<T> {
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data.as_mut()[i * self.m + j] = v;
    }
}

/// The factorisation (module docs), on the leading n×n block of `a`.
#[inline(always)]
fn factor<A: EntriesMut>(a: &mut A, n: usize, floor: f64) -> Result<(), NonPositivePivot> {
    for j in 0..n {
        let mut d = a.at(j, j);
        for k in 0..j {
            d -= a.at(j, k) * a.at(j, k);
        }
        if !(d > floor) || !d.is_finite() {
            return Err(NonPositivePivot { index: j, value: d });
        }
        let d = d.sqrt();
        a.set(j, j, d);
        for i in j + 1..n {
            let mut s = a.at(i, j);
            for k in 0..j {
                s -= a.at(i, k) * a.at(j, k);
            }
            a.set(i, j, s / d);
        }
    }
    Ok(())
}

/// `L y = b` in place on the leading n entries of `x`.
#[inline(always)]
fn lower<A: Entries>(l: &A, n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l.at(i, k) * x[k];
        }
        x[i] = s / l.at(i, i);
    }
}

/// `Lᵀ x = y` in place on the leading n entries of `x`.
#[inline(always)]
fn lower_transpose<A: Entries>(l: &A, n: usize, x: &mut [f64]) {
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l.at(k, i) * x[k];
        }
        x[i] = s / l.at(i, i);
    }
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
    factor(a, n, floor)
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
    if m.checked_mul(m).is_none_or(|len| g.len() < len) {
        return Err(NonPositivePivot {
            index: 0,
            value: f64::NAN,
        });
    }
    factor(&mut Rows { data: g, m }, m, floor)
}

/// [`solve_lower`] with `L` the lower triangle of the row-major m×m matrix in `l` (nothing is
/// done when `l` has fewer than m² entries); the leading `min(m, x.len())` entries of `x`.
///
/// # Examples
///
/// ```
/// let mut b = [4.0, 3.0];
/// nullspace::linalg::cholesky::solve_lower_rows(&[2.0, 0.0, 1.0, 1.0], 2, &mut b);
/// assert_eq!(b, [2.0, 1.0]);
/// ```
pub fn solve_lower_rows(l: &[f64], m: usize, x: &mut [f64]) {
    if m.checked_mul(m).is_some_and(|len| l.len() >= len) {
        let n = m.min(x.len());
        lower(&Rows { data: l, m }, n, x);
    }
}

/// [`solve_lower_transpose`] with `L` the lower triangle of the row-major m×m matrix in `l`
/// (as [`solve_lower_rows`]).
///
/// # Examples
///
/// ```
/// let mut y = [3.0, 1.0];
/// nullspace::linalg::cholesky::solve_lower_transpose_rows(&[2.0, 0.0, 1.0, 1.0], 2, &mut y);
/// assert_eq!(y, [1.0, 1.0]);
/// ```
pub fn solve_lower_transpose_rows(l: &[f64], m: usize, x: &mut [f64]) {
    if m.checked_mul(m).is_some_and(|len| l.len() >= len) {
        let n = m.min(x.len());
        lower_transpose(&Rows { data: l, m }, n, x);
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
    lower(l, n, x);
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
    lower_transpose(l, n, x);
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
