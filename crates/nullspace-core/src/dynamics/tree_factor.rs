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

/// Factorises `B = Lᵀ L` in place in the row-major `n × n` `h` (holding B's lower triangle on
/// entry; only the tree's pattern is read and written). `Err(k)` names the first pivot that is
/// not positive.
pub(crate) fn factor(h: &mut [f64], n: usize, parents: &[usize]) -> Result<(), usize> {
    for k in (0..n).rev() {
        let d = h[k * n + k];
        if !(d > 0.0 && d.is_finite()) {
            return Err(k);
        }
        let a = d.sqrt();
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
    Ok(())
}

/// Solves `B x = y` in place with the factor of [`factor`].
pub(crate) fn solve(h: &[f64], n: usize, parents: &[usize], x: &mut [f64]) {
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
