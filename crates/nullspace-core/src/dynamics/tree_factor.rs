//! The sparse factorisation of a joint-space inertia matrix on a kinematic tree
//! (Featherstone, "Efficient factorization of the joint-space inertia matrix for branched
//! kinematic trees", IJRR 24(6), 2005; *Rigid Body Dynamics Algorithms* 2008, §6.5, tables
//! 6.3–6.4; Pinocchio's `cholesky::decompose`).
//!
//! With the velocities in depth-first order and `λ(k) < k` the parent velocity of `k` (the
//! previous column of the same joint, or the last of the parent joint; none at the root),
//! `B_ij ≠ 0` only when one of `i, j` is an ancestor of the other. Factorising from the last
//! row up as `B = Lᵀ L` (L lower triangular) then creates no fill-in: `L` has the sparsity of
//! `B`'s lower triangle, and the factorisation costs `Σ_k depth(k)²` instead of `n³/6`:
//!
//! ```text
//! for k = n−1 … 0:   L_kk = √B_kk;   B_ki /= L_kk                 (i ∈ ancestors of k)
//!                    B_ij −= B_ki B_kj                            (i, j ∈ ancestors, j ≤ i)
//! B x = y:           Lᵀ z = y  (k = n−1 … 0: z_k = y_k / L_kk, y_i −= L_ki z_k for i < k),
//!                    L x = z   (k = 0 … n−1: x_k = (z_k − Σ_i L_ki x_i) / L_kk)
//! ```
//!
//! Storage ([`TreePattern`]): row k of L is kept packed, its entries at the ancestors of k in
//! increasing order and then `L_kk`, `depth(k) + 1` numbers. The ancestors of an ancestor
//! `i` of `k` are the ancestors of `k` below `i`, so the packed row of `i` lines up with the
//! first `depth(i) + 1` entries of the packed row of `k`, and the update of row i by row k
//! above is one contiguous `axpy` (no index chasing). Every entry receives the same
//! operations in the same order as in the loops above.
//!
//! With `B⁻¹ = L⁻¹ L⁻ᵀ`, `A B⁻¹ Aᵀ = Zᵀ Z` for `Z = L⁻ᵀ Aᵀ` (the first half solve only): when
//! a row of A is zero outside the ancestors of one body (a frame Jacobian), so is its column
//! of Z, since the first half solve moves values only from a velocity to its ancestors
//! ([`solve_lt`] skips the zeros; Featherstone 2005, §5: the sparsity of `L⁻ᵀ`).

use crate::model::Model;

/// Marks a velocity with no parent (a root joint's first column).
pub(crate) const NO_PARENT: usize = usize::MAX;

/// `λ(k)` for every velocity of `model` ([`NO_PARENT`] at the root), or `None` when the
/// inertia matrix in q is not a tree's (a non-identity coordinate map mixes the columns).
pub(crate) fn velocity_parents(model: &Model) -> Option<Vec<usize>> {
    if !model.coordinates.identity {
        return None;
    }
    let mut parents = vec![NO_PARENT; model.nv()];
    for joint in &model.joints {
        let last_of_parent = match joint.parent {
            0 => NO_PARENT,
            p => {
                let pj = model.joints.get(p - 1)?;
                pj.idx_v + pj.model.nv() - 1
            }
        };
        for k in 0..joint.model.nv() {
            let c = joint.idx_v + k;
            *parents.get_mut(c)? = if k == 0 { last_of_parent } else { c - 1 };
        }
    }
    Some(parents)
}

/// The packed rows of the factor: for velocity `k`, its ancestors in increasing order and
/// then `k` itself, at `index[offsets[k]..offsets[k + 1]]` (from the parents `λ` of
/// [`velocity_parents`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct TreePattern {
    offsets: Vec<usize>,
    index: Vec<usize>,
}

impl TreePattern {
    /// The pattern of `parents` (allocates).
    pub(crate) fn new(parents: &[usize]) -> Self {
        let n = parents.len();
        let (mut offsets, mut index) = (vec![0], Vec::new());
        for k in 0..n {
            let start = index.len();
            let mut i = parents.get(k).copied().unwrap_or(NO_PARENT);
            while i != NO_PARENT && i < k {
                index.push(i);
                i = parents.get(i).copied().unwrap_or(NO_PARENT);
            }
            index[start..].reverse();
            index.push(k);
            offsets.push(index.len());
        }
        TreePattern { offsets, index }
    }

    /// True when there is no velocity (the dense factorisation is used).
    pub(crate) fn is_empty(&self) -> bool {
        self.offsets.len() <= 1
    }

    /// The number of packed entries (the length of a factor's storage).
    pub(crate) fn len(&self) -> usize {
        self.index.len()
    }

    /// Velocities of row `k` (ancestors increasing, then `k`) and the range of its entries.
    #[inline(always)]
    fn row(&self, k: usize) -> (&[usize], std::ops::Range<usize>) {
        let a = self.offsets.get(k).copied().unwrap_or(0);
        let b = self.offsets.get(k + 1).copied().unwrap_or(a).max(a);
        (self.index.get(a..b).unwrap_or(&[]), a..b)
    }
}

/// Factorises `B = Lᵀ L` into the packed rows `l` (length [`TreePattern::len`]) from the
/// column-major `n × n` `b` (B; row k reads `B_kj`, j an ancestor of k or k). `Err(k)` names
/// the first pivot that is not positive.
pub(crate) fn factor(l: &mut [f64], b: &[f64], n: usize, tree: &TreePattern) -> Result<(), usize> {
    for k in 0..n {
        let (idx, range) = tree.row(k);
        for (x, &j) in l[range].iter_mut().zip(idx) {
            *x = b[j * n + k];
        }
    }
    for k in (0..n).rev() {
        let (idx, range) = tree.row(k);
        let Some(dk) = idx.len().checked_sub(1) else {
            return Err(k);
        };
        let (lo, hi) = l.split_at_mut(range.start);
        let row_k = &mut hi[..=dk];
        let d = row_k[dk];
        if !(d > 0.0 && d.is_finite()) {
            return Err(k);
        }
        let a = d.sqrt();
        row_k[dk] = a;
        for x in &mut row_k[..dk] {
            *x /= a;
        }
        // row i (the ancestor at position t, depth t) −= L_ki · row k's first t + 1 entries
        for (t, &i) in idx[..dk].iter().enumerate() {
            let lki = row_k[t];
            let start = tree.row(i).1.start;
            for (x, y) in lo[start..=start + t].iter_mut().zip(&row_k[..=t]) {
                *x -= lki * y;
            }
        }
    }
    Ok(())
}

/// The first half of a solve with the factor of [`factor`]: `x ← L⁻ᵀ x` (zeros skipped).
pub(crate) fn solve_lt(l: &[f64], n: usize, tree: &TreePattern, x: &mut [f64]) {
    for k in (0..n).rev() {
        let z = x[k];
        if z == 0.0 {
            continue;
        }
        let (idx, range) = tree.row(k);
        let Some((diag, row)) = l[range].split_last() else {
            continue;
        };
        let z = z / diag;
        x[k] = z;
        for (&i, v) in idx.iter().zip(row).rev() {
            x[i] -= v * z;
        }
    }
}

/// The second half: `x ← L⁻¹ x`.
pub(crate) fn solve_l(l: &[f64], n: usize, tree: &TreePattern, x: &mut [f64]) {
    for k in 0..n {
        let (idx, range) = tree.row(k);
        let Some((diag, row)) = l[range].split_last() else {
            continue;
        };
        let mut t = x[k];
        for (&i, v) in idx.iter().zip(row).rev() {
            t -= v * x[i];
        }
        x[k] = t / diag;
    }
}

/// Solves `B x = y` in place with the factor of [`factor`].
pub(crate) fn solve(l: &[f64], n: usize, tree: &TreePattern, x: &mut [f64]) {
    solve_lt(l, n, tree, x);
    solve_l(l, n, tree, x);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loops of the module docs, chasing λ over a dense row-major `h` (the factorisation
    /// before the packed rows), for the bit-for-bit comparison.
    fn factor_by_parents(h: &mut [f64], n: usize, parents: &[usize]) {
        for k in (0..n).rev() {
            let a = h[k * n + k].sqrt();
            h[k * n + k] = a;
            let mut i = parents[k];
            while i != NO_PARENT {
                h[k * n + i] /= a;
                i = parents[i];
            }
            let mut i = parents[k];
            while i != NO_PARENT {
                let hki = h[k * n + i];
                let mut j = i;
                while j != NO_PARENT {
                    h[i * n + j] -= hki * h[k * n + j];
                    j = parents[j];
                }
                i = parents[i];
            }
        }
    }

    fn solve_by_parents(h: &[f64], n: usize, parents: &[usize], x: &mut [f64]) {
        for k in (0..n).rev() {
            let z = x[k] / h[k * n + k];
            x[k] = z;
            let mut i = parents[k];
            while i != NO_PARENT {
                x[i] -= h[k * n + i] * z;
                i = parents[i];
            }
        }
        for k in 0..n {
            let mut t = x[k];
            let mut i = parents[k];
            while i != NO_PARENT {
                t -= h[k * n + i] * x[i];
                i = parents[i];
            }
            x[k] = t / h[k * n + k];
        }
    }

    /// A branched tree (a 6-column root, two branches, a joint numbered after its sibling's
    /// subtree): the packed factor and solve equal the λ-chasing loops bit for bit.
    #[test]
    fn packed_rows_equal_the_parent_loops_bit_for_bit() {
        let p = NO_PARENT;
        let parents = [p, 0, 1, 2, 3, 4, 5, 6, 7, 5, 9, 10, 8, 11];
        let n = parents.len();
        let tree = TreePattern::new(&parents);
        let mut rng = crate::rng::SplitMix64::new(16);
        for _ in 0..5 {
            // B = L0ᵀ L0 with L0 random on the tree's pattern: B has the tree's sparsity
            let mut l0 = vec![0.0; n * n];
            for k in 0..n {
                l0[k * n + k] = rng.uniform(0.5, 2.0);
                let mut i = parents[k];
                while i != NO_PARENT {
                    l0[k * n + i] = rng.uniform(-1.0, 1.0);
                    i = parents[i];
                }
            }
            let mut b = vec![0.0; n * n]; // column-major = row-major (symmetric)
            for i in 0..n {
                for j in 0..n {
                    b[j * n + i] = (0..n).map(|k| l0[k * n + i] * l0[k * n + j]).sum();
                }
            }
            let mut h = b.clone();
            factor_by_parents(&mut h, n, &parents);
            let mut l = vec![0.0; tree.len()];
            factor(&mut l, &b, n, &tree).unwrap();
            for k in 0..n {
                let (idx, range) = tree.row(k);
                for (&j, x) in idx.iter().zip(&l[range]) {
                    assert_eq!(x.to_bits(), h[k * n + j].to_bits(), "L[{k}][{j}]");
                }
            }
            let y: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let (mut x1, mut x2) = (y.clone(), y.clone());
            solve_by_parents(&h, n, &parents, &mut x1);
            solve(&l, n, &tree, &mut x2);
            assert!(x1.iter().zip(&x2).all(|(a, b)| a.to_bits() == b.to_bits()));
            // and it solves: B x = y
            for i in 0..n {
                let r: f64 = (0..n).map(|j| b[j * n + i] * x2[j]).sum::<f64>() - y[i];
                assert!(r.abs() < 1e-12, "{r}");
            }
        }
        // a pivot that is not positive is named
        let mut l = vec![0.0; tree.len()];
        assert_eq!(factor(&mut l, &vec![0.0; n * n], n, &tree), Err(n - 1));
    }
}
