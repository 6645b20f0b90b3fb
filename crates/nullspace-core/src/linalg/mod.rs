//! The library's one home of dense factorisations; nothing here allocates except the
//! analysis wrappers at the end.
//!
//! * [`cholesky`]: the one Cholesky factorisation `A = L Lᵀ` (returning the failed pivot's
//!   index, with a floor) and triangular solve, over strided nalgebra matrices (column-major
//!   `DMatrix` for the dynamics, row-major views of solver buffers); [`cholesky_in_place`],
//!   [`forward_substitute`] and [`backward_substitute`] are its row-major slice forms;
//! * [`jacobi_svd_rows`]: the singular value decomposition `A = U Σ Vᵀ` of an m×n matrix
//!   (m ≤ n) by one-sided Jacobi rotations of its rows (Hestenes 1958; Demmel & Veselić 1992
//!   for its high relative accuracy): after convergence the rows of `Uᵀ A` are orthogonal,
//!   `σ_i` is the norm of row i and `v_i` its direction.
//!
//! The slice forms take `&[f64]` / `&mut [f64]` in row-major order with explicit dimensions
//! (the solvers' buffers, sized once); they wrap [`cholesky::row_major`] views.
//! [`svd_thin`] and [`pseudo_inverse`] wrap the Jacobi SVD for analysis code (they allocate).
//!
//! # Examples
//!
//! Solve `G x = b` with the Cholesky factor, `G = L Lᵀ`:
//!
//! ```
//! use nullspace::linalg::{backward_substitute, cholesky_in_place, forward_substitute};
//! let mut g = [4.0, 2.0, 2.0, 3.0]; // [[4, 2], [2, 3]], row-major
//! assert!(cholesky_in_place(&mut g, 2));
//! let mut x = [2.0, 1.0];
//! forward_substitute(&g, 2, &mut x);  // L y = b
//! backward_substitute(&g, 2, &mut x); // Lᵀ x = y
//! assert!((x[0] - 0.5).abs() < 1e-15 && x[1].abs() < 1e-15);
//! ```

pub mod cholesky;

use nalgebra::{DMatrix, DVector};

/// Cholesky factorisation in place: on success the lower triangle of `g` (m×m, row-major)
/// holds L with `G = L Lᵀ` (the strict upper triangle is left as it was). Returns false when
/// a pivot is not positive (G not positive definite to working precision).
///
/// `l_jj = √(g_jj − Σ_{k<j} l_jk²)`, `l_ij = (g_ij − Σ_{k<j} l_ik l_jk) / l_jj` (i > j).
///
/// # Examples
///
/// ```
/// let mut g = [4.0, 0.0, 2.0, 2.0];
/// assert!(nullspace::linalg::cholesky_in_place(&mut g, 2));
/// assert_eq!(g, [2.0, 0.0, 1.0, 1.0]); // L = [[2, ·], [1, 1]]
/// let mut not_pd = [1.0, 2.0, 2.0, 1.0];
/// assert!(!nullspace::linalg::cholesky_in_place(&mut not_pd, 2));
/// ```
pub fn cholesky_in_place(g: &mut [f64], m: usize) -> bool {
    cholesky_in_place_with_floor(g, m, 0.0)
}

/// [`cholesky_in_place`] refusing squared pivots `d ≤ floor` (as well as non-finite ones): for
/// a Gram matrix of rows of norm ≤ 1, a floor such as 1e-10 refuses a set of rows that is
/// numerically rank deficient.
///
/// # Examples
///
/// ```
/// let mut g = [1.0, 0.0, 0.0, 1e-12];
/// assert!(!nullspace::linalg::cholesky_in_place_with_floor(&mut g, 2, 1e-10));
/// let mut g = [4.0, 2.0, 2.0, 2.0];
/// assert!(nullspace::linalg::cholesky_in_place_with_floor(&mut g, 2, 1e-10));
/// ```
pub fn cholesky_in_place_with_floor(g: &mut [f64], m: usize, floor: f64) -> bool {
    cholesky::cholesky_rows(g, m, floor).is_ok()
}

/// `tr(G⁻¹) = ‖L⁻¹‖²_F` from the Cholesky factor `L` (m×m, lower triangle of `l`), writing
/// `L⁻¹` into `linv` (m×m, row-major). With it `1/tr(G⁻¹) ≤ λ_min(G) ≤ m/tr(G⁻¹)`: a certified
/// bound on the smallest eigenvalue for the price of a triangular inverse.
///
/// # Examples
///
/// ```
/// use nullspace::linalg::{cholesky_in_place, cholesky_inverse_trace};
/// let mut g = [4.0, 0.0, 0.0, 1.0]; // diag(4, 1): tr(G⁻¹) = 1.25
/// assert!(cholesky_in_place(&mut g, 2));
/// let mut linv = [0.0; 4];
/// let t = cholesky_inverse_trace(&g, 2, &mut linv);
/// assert!((t - 1.25).abs() < 1e-15);
/// assert!(1.0 / t <= 1.0 && 1.0 <= 2.0 / t); // λ_min = 1 within the bounds
/// ```
pub fn cholesky_inverse_trace(l: &[f64], m: usize, linv: &mut [f64]) -> f64 {
    let mut tr_inv = 0.0;
    for c in 0..m {
        for i in 0..m {
            let v = if i < c {
                0.0
            } else {
                let mut s = if i == c { 1.0 } else { 0.0 };
                for k in c..i {
                    s -= l[i * m + k] * linv[k * m + c];
                }
                s / l[i * m + i]
            };
            linv[i * m + c] = v;
            tr_inv += v * v;
        }
    }
    tr_inv
}

/// Solves `L y = b` in place (L lower triangular from [`cholesky_in_place`]):
/// `y_i = (b_i − Σ_{k<i} l_ik y_k) / l_ii`.
///
/// # Examples
///
/// ```
/// let l = [2.0, 0.0, 1.0, 1.0];
/// let mut b = [4.0, 3.0];
/// nullspace::linalg::forward_substitute(&l, 2, &mut b);
/// assert_eq!(b, [2.0, 1.0]);
/// ```
pub fn forward_substitute(l: &[f64], m: usize, b: &mut [f64]) {
    cholesky::solve_lower_rows(l, m, b);
}

/// Solves `Lᵀ x = y` in place (L lower triangular, m×m row-major):
/// `x_i = (y_i − Σ_{k>i} l_ki x_k) / l_ii`.
///
/// # Examples
///
/// ```
/// let l = [2.0, 0.0, 1.0, 1.0]; // Lᵀ = [[2, 1], [0, 1]]
/// let mut y = [3.0, 1.0];
/// nullspace::linalg::backward_substitute(&l, 2, &mut y);
/// assert_eq!(y, [1.0, 1.0]);
/// ```
pub fn backward_substitute(l: &[f64], m: usize, y: &mut [f64]) {
    cholesky::solve_lower_transpose_rows(l, m, y);
}

/// One-sided Jacobi SVD of the rows of `a` (m×n row-major, m ≤ n), in place.
///
/// On return the rows of `a` are `σ_i v_iᵀ` (mutually orthogonal), `u` (m×m row-major)
/// holds U with `A_original = U · a`, and `sigma[i] = |row i|`. The rows are not sorted.
/// Sweeps stop when every pair is orthogonal to `1e-15` relative, or after 40 sweeps.
///
/// # Examples
///
/// ```
/// let mut a = [3.0, 0.0, 0.0, 0.0, 0.0, 4.0]; // 2×3
/// let (mut u, mut sigma) = ([0.0; 4], [0.0; 2]);
/// nullspace::linalg::jacobi_svd_rows(&mut a, 2, 3, &mut u, &mut sigma);
/// let mut s = sigma;
/// s.sort_by(f64::total_cmp);
/// assert!((s[0] - 3.0).abs() < 1e-15 && (s[1] - 4.0).abs() < 1e-15);
/// ```
pub fn jacobi_svd_rows(a: &mut [f64], m: usize, n: usize, u: &mut [f64], sigma: &mut [f64]) {
    jacobi_svd_rows_with_floor(a, m, n, u, sigma, 0.0);
}

/// [`jacobi_svd_rows`] that leaves alone every row whose norm is at most `floor` (such a
/// row counts as a zero singular value): rows that are rounding noise, as in a projected
/// rank-deficient matrix, then cost no sweeps (two noise rows are never orthogonal to
/// 1e-15 relative, so without a floor such a matrix takes all 40 sweeps).
///
/// ```
/// let mut a = [3.0, 0.0, 1e-17, 2e-17]; // 2×2: one row of noise
/// let (mut u, mut sigma) = ([0.0; 4], [0.0; 2]);
/// nullspace::linalg::jacobi_svd_rows_with_floor(&mut a, 2, 2, &mut u, &mut sigma, 1e-12);
/// assert!((sigma[0] - 3.0).abs() < 1e-15 && sigma[1] < 1e-12);
/// ```
pub fn jacobi_svd_rows_with_floor(
    a: &mut [f64],
    m: usize,
    n: usize,
    u: &mut [f64],
    sigma: &mut [f64],
    floor: f64,
) {
    let floor2 = floor * floor;
    u[..m * m].iter_mut().for_each(|x| *x = 0.0);
    for i in 0..m {
        u[i * m + i] = 1.0;
    }
    for _sweep in 0..40 {
        let mut rotated = false;
        for i in 0..m {
            for j in i + 1..m {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for k in 0..n {
                    let (x, y) = (a[i * n + k], a[j * n + k]);
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma == 0.0
                    || alpha <= floor2
                    || beta <= floor2
                    || gamma.abs() <= 1e-15 * (alpha * beta).sqrt()
                {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for k in 0..n {
                    let (x, y) = (a[i * n + k], a[j * n + k]);
                    a[i * n + k] = c * x - s * y;
                    a[j * n + k] = s * x + c * y;
                }
                // A = U a: the rows of a rotate by Gᵀ, so the columns of U rotate by G
                for k in 0..m {
                    let (x, y) = (u[k * m + i], u[k * m + j]);
                    u[k * m + i] = c * x - s * y;
                    u[k * m + j] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    for i in 0..m {
        sigma[i] = a[i * n..(i + 1) * n]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
    }
}

/// A thin singular value decomposition `A = U diag(σ) Vᵀ`, σ descending (allocates; for
/// analysis, not for control loops).
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// let a = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.0, 2.0, 4.0, 0.0]); // rank 1
/// let svd = nullspace::linalg::svd_thin(&a);
/// assert!((svd.sigma[0] - 5.0).abs() < 1e-14 && svd.sigma[1].abs() < 1e-14);
/// let back = &svd.u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(svd.sigma.clone())) * svd.v.transpose();
/// assert!((back - a).amax() < 1e-14);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Svd {
    /// m×r, r = min(m, n). Columns for σ = 0 are orthonormal but otherwise arbitrary when
    /// m > n (and exact when m ≤ n).
    pub u: DMatrix<f64>,
    /// r singular values, descending.
    pub sigma: Vec<f64>,
    /// n×r; columns for σ = 0 are zero when m ≤ n.
    pub v: DMatrix<f64>,
}

/// The thin SVD by one-sided Jacobi ([`jacobi_svd_rows`] on A or Aᵀ, whichever is wide),
/// accurate for rank-deficient and repeated singular values (where nalgebra 0.35's SVD was
/// seen to lose digits, e.g. on a 10×10 projector).
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]); // tall
/// let svd = nullspace::linalg::svd_thin(&a);
/// assert_eq!((svd.u.shape(), svd.v.shape(), svd.sigma.len()), ((3, 2), (2, 2), 2));
/// assert!((svd.sigma[0] - 3f64.sqrt()).abs() < 1e-14 && (svd.sigma[1] - 1.0).abs() < 1e-14);
/// ```
pub fn svd_thin(a: &DMatrix<f64>) -> Svd {
    let (m, n) = a.shape();
    let wide = m <= n;
    let (rows, cols) = if wide { (m, n) } else { (n, m) };
    let mut buf = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            buf[r * cols + c] = if wide { a[(r, c)] } else { a[(c, r)] };
        }
    }
    let mut u = vec![0.0; rows * rows];
    let mut s = vec![0.0; rows];
    jacobi_svd_rows(&mut buf, rows, cols, &mut u, &mut s);
    let mut order: Vec<usize> = (0..rows).collect();
    order.sort_by(|&i, &j| s[j].total_cmp(&s[i]));
    // left factor of the wide matrix: columns of u; right factor: normalised rows of buf
    let left = DMatrix::from_fn(rows, rows, |r, k| u[r * rows + order[k]]);
    let right = DMatrix::from_fn(cols, rows, |c, k| {
        let i = order[k];
        if s[i] > 0.0 {
            buf[i * cols + c] / s[i]
        } else {
            0.0
        }
    });
    let sigma: Vec<f64> = order.iter().map(|&i| s[i]).collect();
    if wide {
        Svd {
            u: left,
            sigma,
            v: right,
        }
    } else {
        Svd {
            u: right,
            sigma,
            v: left,
        }
    }
}

/// The matrices stacked by rows (each with `cols` columns): a level's Jacobian from its
/// tasks' Jacobians.
#[doc(hidden)]
pub fn stack_rows<'a>(
    parts: impl IntoIterator<Item = &'a DMatrix<f64>>,
    cols: usize,
) -> DMatrix<f64> {
    let parts: Vec<&DMatrix<f64>> = parts.into_iter().collect();
    let rows: usize = parts.iter().map(|p| p.nrows()).sum();
    let mut out = DMatrix::zeros(rows, cols);
    let mut r = 0;
    for p in parts {
        out.view_mut((r, 0), (p.nrows(), cols)).copy_from(p);
        r += p.nrows();
    }
    out
}

/// Moore–Penrose pseudoinverse, singular values `≤ tol` treated as zero (allocates):
/// `A⁺ = V Σ⁺ Uᵀ`, `Σ⁺ = diag(1/σ_i for σ_i > tol, else 0)`.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// let a = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
/// let pinv = nullspace::linalg::pseudo_inverse(&a, 1e-12);
/// assert_eq!(pinv.shape(), (3, 2));
/// assert!((&a * &pinv - DMatrix::<f64>::identity(2, 2)).amax() < 1e-14); // full row rank: A A⁺ = I
/// assert!((&a * &pinv * &a - &a).amax() < 1e-14);
/// ```
pub fn pseudo_inverse(a: &DMatrix<f64>, tol: f64) -> DMatrix<f64> {
    let d = svd_thin(a);
    let mut out = DMatrix::zeros(a.ncols(), a.nrows());
    for (k, &s) in d.sigma.iter().enumerate() {
        if s > tol {
            out += d.v.column(k) * d.u.column(k).transpose() / s;
        }
    }
    out
}

/// An orthonormal basis of the orthogonal complement of `span(vectors)` in ℝ^dim
/// (Gram–Schmidt against the canonical basis, twice for stability). The given vectors must
/// be orthonormal.
///
/// # Examples
///
/// ```
/// use nalgebra::DVector;
/// let e = DVector::from_column_slice(&[1.0, 1.0, 0.0]).normalize();
/// let rest = nullspace::linalg::orthonormal_complement(&[e.clone()], 3);
/// assert_eq!(rest.len(), 2);
/// assert!(rest.iter().all(|v| v.dot(&e).abs() < 1e-15 && (v.norm() - 1.0).abs() < 1e-15));
/// assert!(rest[0].dot(&rest[1]).abs() < 1e-15);
/// ```
pub fn orthonormal_complement(vectors: &[DVector<f64>], dim: usize) -> Vec<DVector<f64>> {
    let mut basis: Vec<DVector<f64>> = vectors.to_vec();
    let mut out = Vec::new();
    for i in 0..dim {
        if basis.len() == dim {
            break;
        }
        let mut e = DVector::zeros(dim);
        e[i] = 1.0;
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&e);
                e -= b * d;
            }
        }
        let norm = e.norm();
        if norm > 1e-8 {
            e /= norm;
            basis.push(e.clone());
            out.push(e);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn jacobi_svd_reconstructs_and_matches_nalgebra() {
        let mut rng = SplitMix64::new(3);
        for (m, n) in [(1, 3), (2, 3), (3, 7), (6, 6), (4, 9)] {
            let a0: Vec<f64> = (0..m * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let mut a = a0.clone();
            let (mut u, mut s) = (vec![0.0; m * m], vec![0.0; m]);
            jacobi_svd_rows(&mut a, m, n, &mut u, &mut s);
            for i in 0..m {
                for k in 0..n {
                    let r: f64 = (0..m).map(|l| u[i * m + l] * a[l * n + k]).sum();
                    assert!((r - a0[i * n + k]).abs() < 1e-13);
                }
                for j in i + 1..m {
                    let d: f64 = (0..n).map(|k| a[i * n + k] * a[j * n + k]).sum();
                    assert!(d.abs() < 1e-13);
                }
            }
            let mut s_sorted = s.clone();
            s_sorted.sort_by(|x, y| y.total_cmp(x));
            let na = nalgebra::DMatrix::from_row_slice(m, n, &a0).singular_values();
            let mut ns: Vec<f64> = na.iter().copied().collect();
            ns.sort_by(|x, y| y.total_cmp(x));
            for (x, y) in s_sorted.iter().zip(&ns) {
                assert!((x - y).abs() < 1e-13, "{s_sorted:?} vs {ns:?}");
            }
        }
    }

    #[test]
    fn cholesky_solves() {
        let g0 = [4.0, 2.0, 0.6, 2.0, 5.0, 1.0, 0.6, 1.0, 3.0];
        let mut g = g0;
        assert!(cholesky_in_place(&mut g, 3));
        let mut x = [1.0, -2.0, 0.5];
        forward_substitute(&g, 3, &mut x);
        backward_substitute(&g, 3, &mut x);
        for i in 0..3 {
            let r: f64 = (0..3).map(|k| g0[i * 3 + k] * x[k]).sum();
            assert!((r - [1.0, -2.0, 0.5][i]).abs() < 1e-14);
        }
        let mut bad = [1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_in_place(&mut bad, 2));
    }
}
