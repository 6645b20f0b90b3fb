//! Matrices of polynomials: products, determinants and adjugates without division.
//!
//! `det` expands along rows with the minors of every column subset memoized
//! (`O(n·2ⁿ)` polynomial products instead of `n!`); `adj(M)ᵢⱼ = (−1)^{i+j} det M₍ⱼᵢ₎` (the
//! minor without row j and column i), so `M⁻¹ = adj(M) / det M` stays a matrix of
//! polynomials over one denominator ([`Fraction`]).

use super::poly::{Poly, Symbols};
use crate::Result;
use std::collections::HashMap;

/// A dense row-major matrix of polynomials.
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
    /// Zeros.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Matrix {
            rows,
            cols,
            entries: vec![Poly::zero(); rows * cols],
        }
    }

    /// The identity.
    pub fn identity(n: usize) -> Self {
        let mut m = Matrix::zeros(n, n);
        for i in 0..n {
            m.entries[i * n + i] = Poly::constant(1.0);
        }
        m
    }

    /// A column vector.
    pub fn column(entries: Vec<Poly>) -> Self {
        Matrix {
            rows: entries.len(),
            cols: 1,
            entries,
        }
    }

    /// A row vector.
    pub fn row(entries: Vec<Poly>) -> Self {
        Matrix {
            rows: 1,
            cols: entries.len(),
            entries,
        }
    }

    /// Entry (i, j).
    pub fn at(&self, i: usize, j: usize) -> &Poly {
        &self.entries[i * self.cols + j]
    }

    /// Entry (i, j), mutable.
    pub fn at_mut(&mut self, i: usize, j: usize) -> &mut Poly {
        &mut self.entries[i * self.cols + j]
    }

    /// The transpose.
    pub fn transpose(&self) -> Matrix {
        let mut t = Matrix::zeros(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                *t.at_mut(j, i) = self.at(i, j).clone();
            }
        }
        t
    }

    /// `self · other`, within the budget.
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

    /// `self + other`.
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

    /// Rows `r` stacked below `self`.
    pub fn stack(&self, below: &Matrix) -> Matrix {
        let mut entries = self.entries.clone();
        entries.extend(below.entries.iter().cloned());
        Matrix {
            rows: self.rows + below.rows,
            cols: self.cols,
            entries,
        }
    }

    /// The determinant of a square matrix.
    pub fn det(&self, symbols: &Symbols, what: &str) -> Result<Poly> {
        let n = self.rows;
        check_square(self, what)?;
        let mut memo: HashMap<(usize, u64), Poly> = HashMap::new();
        let rows: Vec<usize> = (0..n).collect();
        let cols: u64 = (1u64 << n) - 1;
        minor(self, &rows, 0, cols, &mut memo, symbols, what)
    }

    /// The adjugate: `adj(M) M = M adj(M) = det(M) I`.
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
pub const MAX_DETERMINANT: usize = 16;

fn check_square(m: &Matrix, what: &str) -> Result<()> {
    if m.rows != m.cols || m.rows > MAX_DETERMINANT {
        return Err(crate::Error::InvalidArgument {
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

/// A matrix over one denominator: `numerator / denominator`.
#[derive(Debug, Clone, PartialEq)]
pub struct Fraction {
    /// The numerator.
    pub numerator: Matrix,
    /// The common denominator (1 for a polynomial matrix).
    pub denominator: Poly,
}

impl Fraction {
    /// A polynomial matrix.
    pub fn polynomial(m: Matrix) -> Self {
        Fraction {
            numerator: m,
            denominator: Poly::constant(1.0),
        }
    }
}
