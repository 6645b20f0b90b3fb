//! The inverse inertia matrix `B(q)⁻¹` directly, without forming `B` (Carpentier, "Analytical
//! inverse of the joint space inertia matrix", 2018; Pinocchio's `computeMinverse`): the ABA
//! run for the nv unit torques at once, with zero velocity and gravity.
//!
//! ```text
//! backward (b = n..1, P_b: 6 × nv bias forces, zero outside the subtree of b):
//!   U_b = I^A_b S_b,  D_b = S_bᵀ U_b + I_a,b
//!   M_b,k = (δ_bk − S_bᵀ P_b,k) / D_b                  for k in subtree(b)
//!   I^A_p += I^A_b − U_b U_bᵀ / D_b,   P_p,k += P_b,k + U_b M_b,k
//! forward (b = 1..n, A_b: 6 × nv accelerations, A_0 = 0):
//!   M_b,k −= U_bᵀ A_p,k / D_b                           for k ≥ b
//!   A_b,k = A_p,k + S_b M_b,k                            for k > b
//! ```
//!
//! The forward pass fills the upper triangle (k ≥ b) as Pinocchio does; the lower triangle is
//! then copied from it. `B⁻¹` is zero between two subtrees of the (fixed) root, so each body
//! works on the columns of its root subtree only. A multi-DoF joint (`k` columns) does the
//! same with blocks: `D⁻¹ = L⁻ᵀ L⁻¹` from the Cholesky factor `L` of its `k × k` block, and
//! `D⁻¹ Uᵀ = L⁻ᵀ Wᵀ` with `W = U L⁻ᵀ` (as in `aba.rs`); the 1-DoF joints of such a model
//! keep the scalar form. With a non-identity coordinate map `B_q⁻¹` is computed from the
//! Cholesky factor of `B_q` (O(n³)).

use super::aba::{back_substitute, block_factor, rank_one_down, seed};
use super::algebra::{Force, mat6_apply};
use super::{
    AbaWork, CoordinateWork, MinvWork, Workspace, check_output, factor_mass_matrix, pivot_ok,
    prepare, singular_joint,
};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::DMatrix;

/// `B(q)⁻¹`, symmetric `nv × nv` (armature included). Result also in [`Data::minverse`].
/// Does not allocate.
///
/// With T = I the recursive O(n²) algorithm of Carpentier (2018, as in
/// Pinocchio's `computeMinverse`), else the Cholesky factor of `B_q`.
///
/// # Errors
///
/// [`crate::Error::Dimension`] / [`crate::Error::NonFinite`] for inputs of the wrong length
/// or not finite; [`crate::Error::InvalidModel`] naming the joint and links when `B` is
/// singular for every q (no mass), [`crate::NumericError::SingularInertia`] when it is singular
/// at this q, [`crate::NumericError::Overflow`] when the result is not finite.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// let model = builtin::load("panda").unwrap();
/// let mut data = Data::new(&model);
/// let q = vec![0.3; model.nq()];
/// let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
/// let binv = dynamics::minverse(&model, &mut data, &q).unwrap();
/// let err = (&b * binv - nalgebra::DMatrix::<f64>::identity(model.nv(), model.nv())).amax();
/// assert!(err < 1e-8);
/// ```
pub fn minverse<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a DMatrix<f64>> {
    data.check_model(model)?;
    prepare(model, data, q, true)?;
    if model.coordinates.identity && !model.is_euclidean() {
        minv_blocks(model, &mut data.dynamics)?;
    } else if model.coordinates.identity {
        let ws = &mut data.dynamics;
        minv_theta(model, ws)?;
        let m = &mut ws.minverse;
        let n = m.nrows();
        let d = m.as_mut_slice();
        // the lower triangle within each root subtree's block (the rest is a structural zero)
        for c in 0..n {
            for r in c + 1..ws.root_dof_end[c + 1] {
                d[c * n + r] = d[r * n + c];
            }
        }
    } else {
        super::crba::mass_matrix_q_placed(model, data);
        let ws = &mut data.dynamics;
        factor_mass_matrix(model, ws)?;
        let n = model.nv();
        let Workspace {
            coords: CoordinateWork { chol, .. },
            minverse,
            q_scratch,
            ..
        } = ws;
        for k in 0..n {
            q_scratch.iter_mut().for_each(|x| *x = 0.0);
            q_scratch[k] = 1.0;
            super::cholesky_solve(chol, q_scratch);
            minverse.column_mut(k).copy_from_slice(q_scratch);
        }
    }
    let ws = &data.dynamics;
    check_output("minverse", ws.minverse.as_slice())?;
    Ok(&ws.minverse)
}

/// The recursive algorithm (identity map): fills the upper triangle of `minverse`
/// (column-major `d[k·n + i]` is row i, column k).
fn minv_theta(model: &Model, ws: &mut Workspace) -> Result<()> {
    let n = model.n_joints();
    let nb = model.n_bodies();
    for b in 1..nb {
        ws.aba.articulated[b] = seed(&ws.inertia[b]);
        // the children's sums over the subtree's columns start at zero; nothing else is read
        let (i, end) = (b - 1, ws.subtree_end[b] - 1);
        ws.minv.minv_cols[b * n + i..b * n + end]
            .iter_mut()
            .for_each(|x| *x = Force::zero());
    }
    for b in (1..nb).rev() {
        let end = ws.subtree_end[b] - 1; // joint indices b - 1..end
        scalar_backward(model, ws, b, b - 1, end)?;
    }
    // forward: minv_cols[b] now holds accelerations (stored as the 6 numbers of a Force),
    // over the columns of b's root subtree (B⁻¹ is zero between two subtrees of the root)
    for b in 1..nb {
        scalar_forward(model, ws, b, b - 1);
    }
    Ok(())
}

/// The backward pass of the module docs for body `b` on a 1-DoF joint (velocity column `i`,
/// its subtree's columns `i..end`): row `i` of `B⁻¹` over the subtree (zero up to the end of
/// the root subtree), `U_b`, `D_b⁻¹`, and `I^a`, `P` onto the parent.
#[inline(always)]
fn scalar_backward(
    model: &Model,
    ws: &mut Workspace,
    b: usize,
    i: usize,
    end: usize,
) -> Result<()> {
    let n = model.nv();
    let Workspace {
        s,
        aba:
            AbaWork {
                articulated,
                u,
                d_inv,
                ..
            },
        minv: MinvWork { minv_cols },
        minverse,
        root_dof_end,
        ..
    } = ws;
    let m = minverse.as_mut_slice();
    let joint = &model.joints[b - 1];
    let sb = s[i];
    let ia = &articulated[b];
    let ub = mat6_apply(ia, &sb);
    let d = sb.dot(&ub) + joint.armature;
    if !pivot_ok(d, ia[(0, 0)] + ia[(3, 3)] + ia[(4, 4)] + ia[(5, 5)]) {
        return Err(singular_joint(model, b, d));
    }
    let di = 1.0 / d;
    u[b] = ub;
    d_inv[b] = di;
    m[i * n + i] = di;
    for k in i + 1..end {
        m[k * n + i] = -sb.dot(&minv_cols[b * n + k]) * di;
    }
    // zero up to the end of the root subtree: the forward pass subtracts from these
    for k in end..root_dof_end[b] {
        m[k * n + i] = 0.0;
    }
    let p = joint.parent;
    if p > 0 {
        let mut ia = articulated[b];
        let u6: [f64; 6] = ub.to6().into();
        rank_one_down(&mut ia, &u6, di);
        articulated[p] += ia;
        for k in i..end {
            let mk = m[k * n + i];
            let add = minv_cols[b * n + k].add_scaled(&ub, mk);
            minv_cols[p * n + k] = minv_cols[p * n + k].add(&add);
        }
    }
    Ok(())
}

/// The forward pass of the module docs for body `b` on a 1-DoF joint (velocity column `i`):
/// row `i` of `B⁻¹` from the parent's accelerations, then `b`'s accelerations, over the
/// columns of `b`'s root subtree.
#[inline(always)]
fn scalar_forward(model: &Model, ws: &mut Workspace, b: usize, i: usize) {
    let n = model.nv();
    let Workspace {
        s,
        aba: AbaWork { u, d_inv, .. },
        minv: MinvWork { minv_cols },
        minverse,
        root_dof_end,
        ..
    } = ws;
    let m = minverse.as_mut_slice();
    let p = model.joints[b - 1].parent;
    let sb = s[i];
    let n_root = root_dof_end[b];
    if p > 0 {
        let ub = u[b];
        let di = d_inv[b];
        for k in i..n_root {
            let ap = &minv_cols[p * n + k];
            m[k * n + i] -= (ub.lin.dot(&ap.lin) + ub.ang.dot(&ap.ang)) * di;
        }
        for k in i + 1..n_root {
            let mk = m[k * n + i];
            let ap = minv_cols[p * n + k];
            minv_cols[b * n + k] = Force {
                lin: ap.lin + sb.lin * mk,
                ang: ap.ang + sb.ang * mk,
            };
        }
    } else {
        for k in i + 1..n_root {
            let mk = m[k * n + i];
            minv_cols[b * n + k] = Force {
                lin: sb.lin * mk,
                ang: sb.ang * mk,
            };
        }
    }
}

/// `x ← D⁻¹ x = L⁻ᵀ L⁻¹ x` for the lower factor `l` of a `k × k` block (`k = x.len()`).
#[inline(always)]
fn block_solve(l: &[[f64; 6]; 6], x: &mut [f64]) {
    for j in 0..x.len() {
        let mut t = x[j];
        for m in 0..j {
            t -= l[j][m] * x[m];
        }
        x[j] = t / l[j][j];
    }
    back_substitute(l, x);
}

/// The recursive algorithm with multi-DoF joints (identity map): the block form of the
/// module docs for the joints with `k > 1` columns, the scalar form of [`minv_theta`] for
/// the 1-DoF ones; writes the whole of `minverse`.
fn minv_blocks(model: &Model, ws: &mut Workspace) -> Result<()> {
    let n = model.nv();
    let nb = model.n_bodies();
    for b in 1..nb {
        ws.aba.articulated[b] = seed(&ws.inertia[b]);
        let c0 = model.joints[b - 1].idx_v;
        ws.minv.minv_cols[b * n + c0..b * n + ws.dof_end[b]]
            .iter_mut()
            .for_each(|x| *x = Force::zero());
    }
    for b in (1..nb).rev() {
        let joint = &model.joints[b - 1];
        if joint.model.nv() == 1 {
            scalar_backward(model, ws, b, joint.idx_v, ws.dof_end[b])?;
        } else {
            block_backward(model, ws, b)?;
        }
    }
    // forward: minv_cols[b] holds accelerations (as the 6 numbers of a Force)
    for b in 1..nb {
        let joint = &model.joints[b - 1];
        if joint.model.nv() == 1 {
            scalar_forward(model, ws, b, joint.idx_v);
        } else {
            block_forward(model, ws, b);
        }
    }
    // the lower triangle from the upper, within each root subtree
    let m = ws.minverse.as_mut_slice();
    for b in 1..nb {
        let joint = &model.joints[b - 1];
        for c in joint.idx_v..joint.idx_v + joint.model.nv() {
            for r in c + 1..ws.root_dof_end[b] {
                m[c * n + r] = m[r * n + c];
            }
        }
    }
    Ok(())
}

/// The backward pass for body `b` on a joint with `k > 1` columns (block form).
fn block_backward(model: &Model, ws: &mut Workspace, b: usize) -> Result<()> {
    let n = model.nv();
    let Workspace {
        s,
        aba:
            AbaWork {
                articulated,
                chol,
                w,
                ..
            },
        minv: MinvWork { minv_cols },
        minverse,
        dof_end,
        root_dof_end,
        ..
    } = ws;
    let m = minverse.as_mut_slice();
    let joint = &model.joints[b - 1];
    let (c0, k) = (joint.idx_v, joint.model.nv());
    let (end, root_end) = (dof_end[b], root_dof_end[b]);
    let mut ia = articulated[b];
    let mut u = [Force::zero(); 6];
    for (uj, sj) in u.iter_mut().zip(&s[c0..c0 + k]) {
        *uj = mat6_apply(&ia, sj);
    }
    let scale = ia[(0, 0)] + ia[(3, 3)] + ia[(4, 4)] + ia[(5, 5)];
    let l = &mut chol[b];
    block_factor(
        &s[c0..c0 + k],
        &u[..k],
        (joint.armature, scale),
        l,
        &mut w[c0..c0 + k],
    )
    .map_err(|d| singular_joint(model, b, d))?;
    let mut x = [0.0; 6];
    let x = &mut x[..k];
    for c in c0..end {
        // the own block D⁻¹, then −D⁻¹ Sᵀ F over the rest of the subtree
        for (j, xj) in x.iter_mut().enumerate() {
            *xj = if c >= c0 + k {
                -s[c0 + j].dot(&minv_cols[b * n + c])
            } else if c - c0 == j {
                1.0
            } else {
                0.0
            };
        }
        block_solve(l, x);
        m[c * n + c0..c * n + c0 + k].copy_from_slice(x);
    }
    for c in end..root_end {
        m[c * n + c0..c * n + c0 + k]
            .iter_mut()
            .for_each(|e| *e = 0.0);
    }
    let p = joint.parent;
    if p > 0 {
        for wj in &w[c0..c0 + k] {
            rank_one_down(&mut ia, &wj.to6().into(), 1.0);
        }
        articulated[p] += ia;
        for c in c0..end {
            let mut add = minv_cols[b * n + c];
            for (j, uj) in u.iter().enumerate().take(k) {
                add = add.add_scaled(uj, m[c * n + c0 + j]);
            }
            minv_cols[p * n + c] = minv_cols[p * n + c].add(&add);
        }
    }
    Ok(())
}

/// The forward pass for body `b` on a joint with `k > 1` columns (block form).
fn block_forward(model: &Model, ws: &mut Workspace, b: usize) {
    let n = model.nv();
    let Workspace {
        s,
        aba: AbaWork { chol, w, .. },
        minv: MinvWork { minv_cols },
        minverse,
        root_dof_end,
        ..
    } = ws;
    let m = minverse.as_mut_slice();
    let joint = &model.joints[b - 1];
    let (c0, k) = (joint.idx_v, joint.model.nv());
    let root_end = root_dof_end[b];
    let p = joint.parent;
    let mut x = [0.0; 6];
    let x = &mut x[..k];
    if p > 0 {
        for c in c0..root_end {
            let ap = &minv_cols[p * n + c];
            for (j, xj) in x.iter_mut().enumerate() {
                let wj = &w[c0 + j];
                *xj = wj.lin.dot(&ap.lin) + wj.ang.dot(&ap.ang);
            }
            back_substitute(&chol[b], x);
            for (e, xj) in m[c * n + c0..c * n + c0 + k].iter_mut().zip(x.iter()) {
                *e -= xj;
            }
        }
    }
    for c in c0 + k..root_end {
        let mut a = if p > 0 {
            minv_cols[p * n + c]
        } else {
            Force::zero()
        };
        for j in 0..k {
            let (sj, mj) = (&s[c0 + j], m[c * n + c0 + j]);
            a = Force {
                lin: a.lin + sj.lin * mj,
                ang: a.ang + sj.ang * mj,
            };
        }
        minv_cols[b * n + c] = a;
    }
}
