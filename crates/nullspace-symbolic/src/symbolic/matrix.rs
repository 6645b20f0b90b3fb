//! Matrices of polynomials: products, determinants and adjugates without division.
//!
//! `det` expands along rows with the minors of every column subset memoized
//! (`O(n·2ⁿ)` polynomial products instead of `n!`); `adj(M)ᵢⱼ = (−1)^{i+j} det M₍ⱼᵢ₎` (the
//! minor without row j and column i), so `M⁻¹ = adj(M) / det M` stays a matrix of
//! polynomials over one denominator ([`Fraction`]).
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::matrix::Matrix;
//! use nullspace::symbolic::poly::{Poly, Symbols};
//! let mut symbols = Symbols::new(1, &[]);
//! let (s, c) = symbols.sin_cos(&[(0, 1.0)], 0.0);
//! // the rotation R(q1) = [c −s; s c]: det R = c² + s² = 1, adj R = Rᵀ
//! let r = Matrix { rows: 2, cols: 2, entries: vec![c.clone(), s.scale(-1.0), s, c] };
//! assert_eq!(r.det(&symbols, "det R").unwrap(), Poly::constant(1.0));
//! assert_eq!(r.adjugate(&symbols, "adj R").unwrap(), r.transpose());
//! ```

use super::poly::{Poly, Symbols};
use crate::Result;
use std::collections::HashMap;

/// A dense row-major matrix of polynomials: entry (i, j) is `entries[i·cols + j]`.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::matrix::Matrix;
/// use nullspace::symbolic::poly::{Atom, Poly};
/// let q1 = Poly::atom(Atom::Coordinate(0));
/// let entries = vec![q1.clone(), Poly::zero(), Poly::zero(), Poly::constant(1.0)];
/// let m = Matrix { rows: 2, cols: 2, entries };
/// assert_eq!(m.at(0, 0), &q1);
/// assert_eq!(m.at(1, 1).as_constant(), Some(1.0));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Entries, row-major.
    pub entries: Vec<Poly>,
}

impl Matrix {
    /// The `rows × cols` zero matrix.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// let z = Matrix::zeros(2, 3);
    /// assert_eq!((z.rows, z.cols, z.entries.len()), (2, 3, 6));
    /// assert!(z.entries.iter().all(|e| e.is_zero()));
    /// ```
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Matrix {
            rows,
            cols,
            entries: vec![Poly::zero(); rows * cols],
        }
    }

    /// The `n × n` identity.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// let i = Matrix::identity(3);
    /// assert_eq!(i.at(2, 2).as_constant(), Some(1.0));
    /// assert!(i.at(0, 2).is_zero());
    /// ```
    pub fn identity(n: usize) -> Self {
        let mut m = Matrix::zeros(n, n);
        for i in 0..n {
            m.entries[i * n + i] = Poly::constant(1.0);
        }
        m
    }

    /// A column vector (`n × 1`).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::Poly;
    /// let v = Matrix::column(vec![Poly::constant(1.0), Poly::constant(2.0)]);
    /// assert_eq!((v.rows, v.cols), (2, 1));
    /// assert_eq!(v.at(1, 0).as_constant(), Some(2.0));
    /// ```
    pub fn column(entries: Vec<Poly>) -> Self {
        Matrix {
            rows: entries.len(),
            cols: 1,
            entries,
        }
    }

    /// A row vector (`1 × n`).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::Poly;
    /// let v = Matrix::row(vec![Poly::constant(1.0), Poly::constant(2.0)]);
    /// assert_eq!((v.rows, v.cols), (1, 2));
    /// assert_eq!(v, Matrix::column(v.entries.clone()).transpose());
    /// ```
    pub fn row(entries: Vec<Poly>) -> Self {
        Matrix {
            rows: 1,
            cols: entries.len(),
            entries,
        }
    }

    /// Entry (i, j), 0-based.
    ///
    /// # Panics
    ///
    /// When (i, j) is outside the entries.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::Poly;
    /// let entries = (1..=4).map(|k| Poly::constant(k as f64)).collect();
    /// let m = Matrix { rows: 2, cols: 2, entries };
    /// assert_eq!(m.at(1, 0).as_constant(), Some(3.0)); // row-major
    /// ```
    pub fn at(&self, i: usize, j: usize) -> &Poly {
        &self.entries[i * self.cols + j]
    }

    /// Entry (i, j), mutable.
    ///
    /// # Panics
    ///
    /// When (i, j) is outside the entries.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::Poly;
    /// let mut m = Matrix::zeros(2, 2);
    /// *m.at_mut(0, 1) = Poly::constant(5.0);
    /// assert_eq!(m.entries[1].as_constant(), Some(5.0));
    /// ```
    pub fn at_mut(&mut self, i: usize, j: usize) -> &mut Poly {
        &mut self.entries[i * self.cols + j]
    }

    /// The transpose, `(Mᵀ)ᵢⱼ = Mⱼᵢ`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::Poly;
    /// let entries = (1..=3).map(|k| Poly::constant(k as f64)).collect();
    /// let m = Matrix { rows: 1, cols: 3, entries };
    /// let t = m.transpose();
    /// assert_eq!((t.rows, t.cols), (3, 1));
    /// assert_eq!(t.at(2, 0).as_constant(), Some(3.0));
    /// ```
    pub fn transpose(&self) -> Matrix {
        let mut t = Matrix::zeros(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                *t.at_mut(j, i) = self.at(i, j).clone();
            }
        }
        t
    }

    /// `self · other`, `(M N)ᵢⱼ = Σₖ Mᵢₖ Nₖⱼ`, within the budget of `symbols`.
    ///
    /// # Errors
    ///
    /// [`crate::Error::OutOfRange`] naming `what` when a product or an entry is over the
    /// size budget, or the time is spent ([`Poly::mul_checked`]).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::Symbols;
    /// let mut symbols = Symbols::new(1, &[]);
    /// let (s, c) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// let r = Matrix { rows: 2, cols: 2, entries: vec![c.clone(), s.scale(-1.0), s, c] };
    /// // R Rᵀ = I exactly, by the canonical form
    /// assert_eq!(r.mul(&r.transpose(), &symbols, "R Rᵀ").unwrap(), Matrix::identity(2));
    /// ```
    pub fn mul(&self, other: &Matrix, symbols: &Symbols, what: &str) -> Result<Matrix> {
        let mut out = Matrix::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for j in 0..other.cols {
                let mut acc = Poly::zero();
                for k in 0..self.cols {
                    let (a, b) = (self.at(i, k), other.at(k, j));
                    if a.is_zero() || b.is_zero() {
                        continue;
                    }
                    acc = acc.add(&a.mul_checked(b, symbols, what)?);
                }
                symbols.check_size(&acc, what)?;
                *out.at_mut(i, j) = acc;
            }
        }
        Ok(out)
    }

    /// `self + other`, entry by entry (same shape).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// let i = Matrix::identity(2);
    /// assert_eq!(i.add(&i).at(1, 1).as_constant(), Some(2.0));
    /// assert!(i.add(&i).at(0, 1).is_zero());
    /// ```
    pub fn add(&self, other: &Matrix) -> Matrix {
        Matrix {
            rows: self.rows,
            cols: self.cols,
            entries: self
                .entries
                .iter()
                .zip(&other.entries)
                .map(|(a, b)| a.add(b))
                .collect(),
        }
    }

    /// `k · self` for a polynomial k.
    ///
    /// # Errors
    ///
    /// As [`Poly::mul_checked`]: an entry over the budget of `symbols`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let symbols = Symbols::new(1, &[("m2".to_string(), 2.0)]);
    /// let m2 = Poly::atom(Atom::Parameter(0));
    /// let b = Matrix::identity(2).scale(&m2, &symbols, "m2 I").unwrap();
    /// assert_eq!(b.at(0, 0), &m2);
    /// assert!(b.at(1, 0).is_zero());
    /// ```
    pub fn scale(&self, k: &Poly, symbols: &Symbols, what: &str) -> Result<Matrix> {
        let mut entries = Vec::with_capacity(self.entries.len());
        for e in &self.entries {
            entries.push(e.mul_checked(k, symbols, what)?);
        }
        Ok(Matrix {
            rows: self.rows,
            cols: self.cols,
            entries,
        })
    }

    /// The rows of `below` stacked below `self` (same number of columns): `[self; below]`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::Poly;
    /// let top = Matrix::row(vec![Poly::constant(1.0), Poly::constant(2.0)]);
    /// let bottom = Matrix::row(vec![Poly::constant(3.0), Poly::constant(4.0)]);
    /// let m = top.stack(&bottom);
    /// assert_eq!((m.rows, m.cols), (2, 2));
    /// assert_eq!(m.at(1, 0).as_constant(), Some(3.0));
    /// ```
    pub fn stack(&self, below: &Matrix) -> Matrix {
        let mut entries = self.entries.clone();
        entries.extend(below.entries.iter().cloned());
        Matrix {
            rows: self.rows + below.rows,
            cols: self.cols,
            entries,
        }
    }

    /// The determinant of a square matrix, by Laplace expansion along the rows with every
    /// minor memoized by its column set: `det M = Σⱼ (−1)ʲ M₀ⱼ det M₍₀ⱼ₎`, `O(n·2ⁿ)` products.
    /// No division: the result is a polynomial.
    ///
    /// # Errors
    ///
    /// [`crate::Error::OutOfRange`] naming `what` when an expression is over the size
    /// budget of `symbols`, or the time is spent.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let symbols = Symbols::new(2, &[]);
    /// let (q1, q2) = (Poly::atom(Atom::Coordinate(0)), Poly::atom(Atom::Coordinate(1)));
    /// // det [q1 q2; 1 q1] = q1² − q2
    /// let entries = vec![q1.clone(), q2.clone(), Poly::constant(1.0), q1.clone()];
    /// let m = Matrix { rows: 2, cols: 2, entries };
    /// assert_eq!(m.det(&symbols, "det").unwrap(), q1.mul(&q1).sub(&q2));
    /// assert_eq!(Matrix::identity(4).det(&symbols, "det").unwrap(), Poly::constant(1.0));
    /// ```
    pub fn det(&self, symbols: &Symbols, what: &str) -> Result<Poly> {
        let n = self.rows;
        check_square(self, what)?;
        let mut memo: HashMap<(usize, u64), Poly> = HashMap::new();
        let rows: Vec<usize> = (0..n).collect();
        let cols: u64 = (1u64 << n) - 1;
        minor(self, &rows, 0, cols, &mut memo, symbols, what)
    }

    /// The adjugate: `adj(M) M = M adj(M) = det(M) I`.
    ///
    /// `adj(M)ᵢⱼ = (−1)^{i+j} det M₍ⱼᵢ₎`, the cofactor of (j, i); `M⁻¹ = adj(M) / det M`
    /// without dividing polynomials. The adjugate of a 1 × 1 matrix is `[1]`.
    ///
    /// # Errors
    ///
    /// As [`Matrix::det`].
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::Matrix;
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let symbols = Symbols::new(2, &[]);
    /// let (q1, q2) = (Poly::atom(Atom::Coordinate(0)), Poly::atom(Atom::Coordinate(1)));
    /// let entries = vec![q1.clone(), q2.clone(), Poly::constant(1.0), q1.clone()];
    /// let m = Matrix { rows: 2, cols: 2, entries };
    /// let adj = m.adjugate(&symbols, "adj").unwrap();
    /// // adj [a b; c d] = [d −b; −c a]
    /// assert_eq!(adj.entries, vec![q1.clone(), q2.scale(-1.0), Poly::constant(-1.0), q1.clone()]);
    /// let det = m.det(&symbols, "det").unwrap();
    /// let expected = Matrix::identity(2).scale(&det, &symbols, "det I").unwrap();
    /// assert_eq!(adj.mul(&m, &symbols, "adj M").unwrap(), expected);
    /// ```
    pub fn adjugate(&self, symbols: &Symbols, what: &str) -> Result<Matrix> {
        let n = self.rows;
        check_square(self, what)?;
        let mut out = Matrix::zeros(n, n);
        if n == 1 {
            out.entries[0] = Poly::constant(1.0);
            return Ok(out);
        }
        for i in 0..n {
            for j in 0..n {
                // cofactor of (j, i): without row j and column i
                let rows: Vec<usize> = (0..n).filter(|&r| r != j).collect();
                let cols: u64 = ((1u64 << n) - 1) & !(1u64 << i);
                let mut memo = HashMap::new();
                let d = minor(self, &rows, 0, cols, &mut memo, symbols, what)?;
                *out.at_mut(i, j) = if (i + j) % 2 == 0 { d } else { d.scale(-1.0) };
            }
        }
        Ok(out)
    }
}

/// The largest matrix a symbolic determinant is taken of.
///
/// ```
/// use nullspace::symbolic::matrix::{MAX_DETERMINANT, Matrix};
/// use nullspace::symbolic::poly::Symbols;
/// let symbols = Symbols::new(1, &[]);
/// assert!(Matrix::identity(MAX_DETERMINANT).det(&symbols, "I").is_ok());
/// assert!(Matrix::identity(MAX_DETERMINANT + 1).det(&symbols, "I").is_err());
/// ```
pub const MAX_DETERMINANT: usize = 16;

fn check_square(m: &Matrix, what: &str) -> Result<()> {
    if m.rows != m.cols || m.rows > MAX_DETERMINANT {
        return Err(crate::Error::Unsupported {
            what: "derive".into(),
            message: format!(
                "{what}: a symbolic determinant needs a square matrix of at most {MAX_DETERMINANT} rows, got {}×{}",
                m.rows, m.cols
            ),
        });
    }
    Ok(())
}

/// The determinant of the rows `rows[depth..]` and the columns in `cols`, by expansion
/// along the first remaining row.
fn minor(
    m: &Matrix,
    rows: &[usize],
    depth: usize,
    cols: u64,
    memo: &mut HashMap<(usize, u64), Poly>,
    symbols: &Symbols,
    what: &str,
) -> Result<Poly> {
    if depth == rows.len() {
        return Ok(Poly::constant(1.0));
    }
    if let Some(p) = memo.get(&(depth, cols)) {
        return Ok(p.clone());
    }
    symbols.check_time(what)?;
    let r = rows[depth];
    let mut acc = Poly::zero();
    let mut sign = 1.0;
    for c in 0..m.cols {
        if cols & (1 << c) == 0 {
            continue;
        }
        let a = m.at(r, c);
        if !a.is_zero() {
            let sub = minor(m, rows, depth + 1, cols & !(1 << c), memo, symbols, what)?;
            if !sub.is_zero() {
                acc = acc.add(&a.mul_checked(&sub, symbols, what)?.scale(sign));
            }
        }
        sign = -sign;
    }
    symbols.check_size(&acc, what)?;
    memo.insert((depth, cols), acc.clone());
    Ok(acc)
}

/// A matrix over one denominator: `numerator / denominator` (the form of `M⁻¹ = adj(M) /
/// det M` and of the derived projected Jacobians and `A_B#`).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::matrix::{Fraction, Matrix};
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let symbols = Symbols::new(1, &[("m2".to_string(), 2.0)]);
/// // B = diag(1, m2): B⁻¹ = adj(B) / det B = diag(m2, 1) / m2
/// let m2 = Poly::atom(Atom::Parameter(0));
/// let entries = vec![Poly::constant(1.0), Poly::zero(), Poly::zero(), m2.clone()];
/// let b = Matrix { rows: 2, cols: 2, entries };
/// let inverse = Fraction {
///     numerator: b.adjugate(&symbols, "adj B").unwrap(),
///     denominator: b.det(&symbols, "det B").unwrap(),
/// };
/// assert_eq!(inverse.denominator, m2);
/// assert_eq!(inverse.numerator.at(0, 0), &m2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Fraction {
    /// The numerator.
    pub numerator: Matrix,
    /// The common denominator (1 for a polynomial matrix).
    pub denominator: Poly,
}

impl Fraction {
    /// A polynomial matrix: `m / 1`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::matrix::{Fraction, Matrix};
    /// use nullspace::symbolic::poly::Poly;
    /// let f = Fraction::polynomial(Matrix::identity(2));
    /// assert_eq!(f.denominator, Poly::constant(1.0));
    /// assert_eq!(f.numerator, Matrix::identity(2));
    /// ```
    pub fn polynomial(m: Matrix) -> Self {
        Fraction {
            numerator: m,
            denominator: Poly::constant(1.0),
        }
    }
}
