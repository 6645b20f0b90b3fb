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
//! same with blocks: `D⁻¹` (`k × k`) from the Cholesky factor `L` of its block (`L⁻ᵀ L⁻¹`
//! applied to the unit vectors), then the `k × 6` gains `D⁻¹ Sᵀ` (backward) and `D⁻¹ Uᵀ`
//! (forward) once per joint, so that each column costs one `k × 6` product; the 1-DoF joints
//! of such a model keep the scalar form. The rows `P_b`, `A_b` and the rows of `B⁻¹` are
//! stored along the columns `k` (see [`minv_recursive`]), so that the per-column loops are
//! contiguous and vectorise.
//!
//! A free-flyer on the root without armature is the common floating base: its `S` (world
//! frame) is the invertible motion transform of the body, so `D⁻¹ Sᵀ = S⁻¹ (I^A)⁻¹` and
//! `A_b,k = S M_b,k = −(I^A)⁻¹ P_b,k`; one Cholesky factor of `I^A` and `S⁻¹` in closed form
//! replace the 6×6 block algebra ([`free_root_block`]; Pinocchio has `S = I` in the body
//! frame for the same effect). When every other joint has one degree of freedom (humanoids,
//! arms on a floating base) the recursion keeps each column's six numbers together instead
//! ([`minv_free_base`]): on these models cutting six row slices per body costs more than the
//! contiguous rows save. There, when every row is short (`nv ≤ 14`), each entry of `B⁻¹` is
//! written to both triangles as it becomes final (`M_b,k` at `(b, k)` and `(k, b)`) instead of
//! a mirror pass after. `I^A_p += I^A_b − U_b U_bᵀ / D_b` is one pass over the 36 entries.
//! With a non-identity coordinate map `B_q⁻¹` is computed from the Cholesky factor of `B_q`
//! (O(n³)).

use super::aba::{back_substitute, block_factor, rank_one_down, seed};
use super::algebra::{Force, mat6_apply};
use super::{
    AbaWork, CoordinateWork, MinvWork, Workspace, check_output_slice, factor_mass_matrix, pivot_ok,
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
    if model.coordinates.identity && model.is_euclidean() {
        let ws = &mut data.dynamics;
        minv_euclidean(model, ws)?;
        let m = &mut ws.minverse;
        let n = m.nrows();
        let d = m.as_mut_slice();
        // the lower triangle within each root subtree's block (the rest is a structural zero)
        for c in 0..n {
            for r in c + 1..ws.root_dof_end[c + 1] {
                d[c * n + r] = d[r * n + c];
            }
        }
    } else if model.coordinates.identity {
        // the overflow check is part of the recursion (its mirror pass)
        minv_recursive(model, &mut data.dynamics)?;
        return Ok(&data.dynamics.minverse);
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
    check_output_slice("minverse", ws.minverse.as_slice())?;
    Ok(&ws.minverse)
}

/// `U_b = I^A_b S_b` and `1 / D_b` (`D_b = S_bᵀ U_b + I_a`) of body `b` on a 1-DoF joint,
/// or the error of a singular pivot.
#[inline(always)]
fn pivot(
    model: &Model,
    b: usize,
    sb: &crate::spatial::Motion,
    ia: &nalgebra::Matrix6<f64>,
) -> Result<(Force, f64)> {
    let ub = mat6_apply(ia, sb);
    let d = sb.dot(&ub) + model.joints[b - 1].armature;
    if !pivot_ok(d, ia[(0, 0)] + ia[(3, 3)] + ia[(4, 4)] + ia[(5, 5)]) {
        return Err(singular_joint(model, b, d));
    }
    Ok((ub, 1.0 / d))
}

/// The step every 1-DoF backward kernel starts with, for body `b` (motion subspace `sb`):
/// `U_b`, `D_b⁻¹` ([`pivot`]), stored in `u`, `d_inv`. Returns them.
#[inline(always)]
fn pivot_store(
    model: &Model,
    b: usize,
    sb: &crate::spatial::Motion,
    aba: &mut AbaWork,
) -> Result<([f64; 6], f64)> {
    let (ub, di) = pivot(model, b, sb, &aba.articulated[b])?;
    aba.u[b] = ub;
    aba.d_inv[b] = di;
    Ok((six_f(&ub), di))
}

/// `I^A_p += I^A_b − U_b U_bᵀ / D_b` off the root (`p > 0`, `p < b`), after
/// [`pivot_store`]: one pass over the 36 entries, entry `(r, c)` as
/// `I^A_p,rc + (I^A_b,rc − U_r (U_c / D_b))`, the rounding of [`rank_one_down`] then the sum
/// (no copy of `I^A_b`).
#[inline(always)]
fn update_parent(
    articulated: &mut [nalgebra::Matrix6<f64>],
    b: usize,
    p: usize,
    u6: &[f64; 6],
    di: f64,
) {
    if p == 0 || p >= b {
        return;
    }
    let (lo, hi) = articulated.split_at_mut(b);
    let (Some(ip), Some(ib)) = (lo.get_mut(p), hi.first()) else {
        return;
    };
    let (ip, ib) = (ip.as_mut_slice(), ib.as_slice());
    for c in 0..6 {
        let k = u6[c] * di;
        let (ipc, ibc) = (&mut ip[6 * c..6 * c + 6], &ib[6 * c..6 * c + 6]);
        for r in 0..6 {
            ipc[r] += ibc[r] - u6[r] * k;
        }
    }
}

/// What the 1-DoF kernels of the rows layout ([`scalar_backward`], [`scalar_forward`]) and
/// of the per-column layout ([`col_backward`], [`col_forward`]) share for body `b`: they
/// differ only in how the bias forces / accelerations `buf` are indexed.
struct OneDof<'a> {
    /// The velocity column of the joint.
    i: usize,
    /// The end of the columns the pass runs over (backward: the subtree, forward: the root
    /// subtree).
    end: usize,
    /// The parent body.
    p: usize,
    s6: [f64; 6],
    u6: [f64; 6],
    di: f64,
    /// Row `i` of `B⁻¹`: backward, columns `i + 1..end`; forward, all `n` columns.
    row: &'a mut [f64],
    /// `minv_rows`.
    buf: &'a mut [f64],
    /// Forward: the storage columns past `i` (row `i` of each is the mirror of row `i` of
    /// `B⁻¹`); backward: empty.
    after: &'a mut [f64],
}

/// The set-up of a 1-DoF backward step (both layouts): [`pivot_and_update`], then row `i` of
/// `B⁻¹` gets `D_b⁻¹` on the diagonal and zeros from the end of the subtree to the end of
/// the root subtree (the forward pass subtracts from these).
#[inline(always)]
fn backward_prologue<'a>(model: &Model, ws: &'a mut Workspace, b: usize) -> Result<OneDof<'a>> {
    let n = model.nv();
    let joint = &model.joints[b - 1];
    let i = joint.idx_v;
    let (end, re) = (ws.dof_end[b], ws.root_dof_end[b]);
    let sb = ws.s[i];
    let (u6, di) = pivot_store(model, b, &sb, &mut ws.aba)?;
    let row = ws
        .minverse
        .as_mut_slice()
        .get_mut(i * n..(i + 1) * n)
        .unwrap_or_default();
    if let Some(e) = row.get_mut(i) {
        *e = di;
    }
    if let Some(z) = row.get_mut(end..re) {
        z.iter_mut().for_each(|e| *e = 0.0);
    }
    let row = row.get_mut(i + 1..end).unwrap_or_default();
    update_parent(&mut ws.aba.articulated, b, joint.parent, &u6, di);
    Ok(OneDof {
        i,
        end,
        p: joint.parent,
        s6: six(&sb),
        u6,
        di,
        row,
        buf: &mut ws.minv.minv_rows,
        after: &mut [],
    })
}

/// The set-up of a 1-DoF forward step (both layouts): `S_b`, `U_b`, `D_b⁻¹`, the whole
/// row `i` of `B⁻¹` (over the root subtree of `b`) and the storage past it.
#[inline(always)]
fn forward_prologue<'a>(model: &Model, ws: &'a mut Workspace, b: usize) -> OneDof<'a> {
    let n = model.nv();
    let joint = &model.joints[b - 1];
    let i = joint.idx_v;
    let d = ws.minverse.as_mut_slice();
    let (head, after) = d.split_at_mut(((i + 1) * n).min(d.len()));
    OneDof {
        i,
        end: ws.root_dof_end[b],
        p: joint.parent,
        s6: six(&ws.s[i]),
        u6: six_f(&ws.aba.u[b]),
        di: ws.aba.d_inv[b],
        row: head.get_mut(i * n..).unwrap_or_default(),
        buf: &mut ws.minv.minv_rows,
        after,
    }
}

/// The recursive algorithm on a model of 1-DoF joints (identity map): fills the upper
/// triangle of `minverse` (column-major `d[k·n + i]` is row i, column k), with the bias forces
/// and accelerations of each body as one [`Force`] per column (`minv_cols`); on these models
/// the per-body cost dominates and this layout is the cheaper one.
fn minv_euclidean(model: &Model, ws: &mut Workspace) -> Result<()> {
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
        euclidean_backward(model, ws, b, b - 1, end)?;
    }
    // forward: minv_cols[b] now holds accelerations (stored as the 6 numbers of a Force),
    // over the columns of b's root subtree (B⁻¹ is zero between two subtrees of the root)
    for b in 1..nb {
        euclidean_forward(model, ws, b, b - 1);
    }
    Ok(())
}

/// The backward pass of the module docs for body `b` on a 1-DoF joint (velocity column `i`,
/// its subtree's columns `i..end`): row `i` of `B⁻¹` over the subtree (zero up to the end of
/// the root subtree), `U_b`, `D_b⁻¹`, and `I^a`, `P` onto the parent.
#[inline(always)]
fn euclidean_backward(
    model: &Model,
    ws: &mut Workspace,
    b: usize,
    i: usize,
    end: usize,
) -> Result<()> {
    let Workspace {
        minv: MinvWork { minv_cols, .. },
        s,
        aba,
        minverse,
        root_dof_end,
        ..
    } = ws;
    let n = model.nv();
    let m = minverse.as_mut_slice();
    let sb = s[i];
    let (u6, di) = pivot_store(model, b, &sb, aba)?;
    let ub = aba.u[b];
    m[i * n + i] = di;
    for k in i + 1..end {
        m[k * n + i] = -sb.dot(&minv_cols[b * n + k]) * di;
    }
    // zero up to the end of the root subtree: the forward pass subtracts from these
    for k in end..root_dof_end[b] {
        m[k * n + i] = 0.0;
    }
    let p = model.joints[b - 1].parent;
    update_parent(&mut aba.articulated, b, p, &u6, di);
    if p > 0 {
        for k in i..end {
            let mk = m[k * n + i];
            let add = minv_cols[b * n + k].add_scaled(&ub, mk);
            minv_cols[p * n + k] = minv_cols[p * n + k].add(&add);
        }
    }
    Ok(())
}

/// [`scalar_forward`] on the per-column [`Force`] layout of [`minv_euclidean`] (body `b`,
/// velocity column `i`; row `i` of `B⁻¹` is written at `d[k·n + i]`).
#[inline(always)]
fn euclidean_forward(model: &Model, ws: &mut Workspace, b: usize, i: usize) {
    let Workspace {
        minverse,
        minv: MinvWork { minv_cols, .. },
        root_dof_end,
        aba: AbaWork { u, d_inv, .. },
        s,
        ..
    } = ws;
    let n = model.nv();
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

/// The recursive algorithm (identity map), joint by joint: the scalar form of the module
/// docs for 1-DoF joints, the block form for the others; writes the whole of `minverse`.
///
/// Layout: the bias forces `P_b` (backward) and then accelerations `A_b` (forward) of body
/// `b` are six rows of `n` numbers, row `r` of body `b` at `minv_rows[(6b + r) n..]`, and row
/// `i` of `B⁻¹` (columns `k ≥ i`) is column `i` of `minverse`'s storage; so every inner loop
/// runs along contiguous columns `k` (and vectorises). `P_b` over the columns of `b`'s
/// subtree past its own is written (not added) by the one child whose subtree holds the
/// column, and nothing else is read: no zeroing is needed.
fn minv_recursive(model: &Model, ws: &mut Workspace) -> Result<()> {
    minv_recursive_with::<true, true>(model, ws)
}

/// [`minv_recursive`]; `COLS`: take [`minv_free_base`] on a free-flyer root with 1-DoF joints
/// elsewhere, `FREE`: take [`free_root_backward`] on a free-flyer root (both off: the general
/// block form everywhere, for the tests).
fn minv_recursive_with<const COLS: bool, const FREE: bool>(
    model: &Model,
    ws: &mut Workspace,
) -> Result<()> {
    if COLS && free_base(model) {
        // both triangles at once when every row is short (see `minv_free_base`)
        let (done, finite) = if model.nv() <= 6 + SHORT_LOOP {
            let acc = minv_free_base::<true>(model, ws)?;
            (acc.is_some(), acc.is_some_and(f64::is_finite))
        } else {
            let done = minv_free_base::<false>(model, ws)?.is_some();
            (done, done && mirror_rows(model, ws))
        };
        if done {
            if !finite {
                check_output_slice("minverse", ws.minverse.as_slice())?;
            }
            return Ok(());
        }
    }
    let nb = model.n_bodies();
    for b in 1..nb {
        ws.aba.articulated[b] = seed(&ws.inertia[b]);
    }
    for b in (1..nb).rev() {
        let joint = &model.joints[b - 1];
        if FREE && free_root(joint) {
            free_root_backward(model, ws, b)?;
            continue;
        }
        match joint.model.nv() {
            1 => scalar_backward(model, ws, b)?,
            2 => block_backward::<2>(model, ws, b)?,
            3 => block_backward::<3>(model, ws, b)?,
            4 => block_backward::<4>(model, ws, b)?,
            5 => block_backward::<5>(model, ws, b)?,
            // every joint kind has at most six degrees of freedom
            _ => block_backward::<6>(model, ws, b)?,
        }
    }
    for b in 1..nb {
        let joint = &model.joints[b - 1];
        if FREE && free_root(joint) {
            continue; // done in the backward pass
        }
        match joint.model.nv() {
            1 => scalar_forward(model, ws, b),
            2 => block_forward::<2>(model, ws, b),
            3 => block_forward::<3>(model, ws, b),
            4 => block_forward::<4>(model, ws, b),
            5 => block_forward::<5>(model, ws, b),
            _ => block_forward::<6>(model, ws, b),
        }
    }
    if !mirror_rows(model, ws) {
        check_output_slice("minverse", ws.minverse.as_slice())?;
    }
    Ok(())
}

/// Row `i` of `B⁻¹` (columns `k ≥ i` of the root subtree) is column `i` of the storage: the
/// other triangle from it, within each root subtree (the rest is a structural zero). Returns
/// whether every computed entry is finite (`x · 0` is 0 for a finite `x`, NaN otherwise): the
/// other entries are copies or exact zeros, so this is the overflow check of the result.
fn mirror_rows(model: &Model, ws: &mut Workspace) -> bool {
    let n = model.nv();
    let d = ws.minverse.as_mut_slice();
    let mut acc = [0.0; 2];
    // the root subtrees are consecutive blocks of columns
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.parent == 0 {
            let (s, e) = (joint.idx_v, ws.root_dof_end[j + 1]);
            mirror_block(d, n, (s, e.min(n)), &mut acc);
        }
    }
    acc[0] + acc[1] == 0.0
}

/// [`mirror_rows`] on the block `s..e` (one root subtree) of the `n × n` storage `d`, two
/// rows at a time: rows `i, i + 1` against columns `k, k + 1` are a 2×2 block, read as two
/// pairs along the rows and written as two pairs down the columns. `acc` gathers `x · 0`.
#[inline(always)]
fn mirror_block(d: &mut [f64], n: usize, (s, e): (usize, usize), acc: &mut [f64; 2]) {
    let mut i = s;
    while i + 1 < e {
        let Some(rest) = d.get_mut(i * n..) else {
            return;
        };
        let (two, hi) = rest.split_at_mut((2 * n).min(rest.len()));
        let (ci, cj) = two.split_at_mut(n.min(two.len()));
        // the own 2×2 block: two diagonal entries and one off it
        let (Some(&dii), Some(&dij), Some(&djj)) = (ci.get(i), ci.get(i + 1), cj.get(i + 1)) else {
            return;
        };
        if let Some(x) = cj.get_mut(i) {
            *x = dij;
        }
        acc[0] += dii * 0.0 + djj * 0.0;
        acc[1] += dij * 0.0;
        let (Some(ri), Some(rj)) = (ci.get(i + 2..e), cj.get(i + 2..e)) else {
            return;
        };
        if i + 2 > n {
            return;
        }
        let (pi, pj) = (ri.chunks_exact(2), rj.chunks_exact(2));
        let (ti, tj) = (pi.remainder(), pj.remainder());
        let mut k = 0;
        for ((cols, a), b) in hi.chunks_exact_mut(2 * n).zip(pi).zip(pj) {
            let (ck, ck1) = cols.split_at_mut(n);
            ck[i..i + 2].copy_from_slice(&[a[0], b[0]]);
            ck1[i..i + 2].copy_from_slice(&[a[1], b[1]]);
            acc[0] += a[0] * 0.0 + b[0] * 0.0;
            acc[1] += a[1] * 0.0 + b[1] * 0.0;
            k += 2;
        }
        if let (Some(&a), Some(&b)) = (ti.first(), tj.first()) {
            // an odd last column
            if let Some(c) = hi.get_mut(k * n + i..k * n + i + 2) {
                c.copy_from_slice(&[a, b]);
            }
            acc[0] += a * 0.0;
            acc[1] += b * 0.0;
        }
        i += 2;
    }
    if i + 1 == e {
        // an odd last row: its diagonal only
        if let Some(&x) = d.get(i * n + i) {
            acc[0] += x * 0.0;
        }
    }
}

/// The six rows of a body's block (`6 n` numbers), columns `lo..hi`.
#[inline(always)]
fn rows6(x: &[f64], n: usize, lo: usize, hi: usize) -> [&[f64]; 6] {
    let r = |k: usize| x.get(k * n + lo..k * n + hi).unwrap_or_default();
    [r(0), r(1), r(2), r(3), r(4), r(5)]
}

/// [`rows6`], mutable (empty rows if the block is short, which it never is).
#[inline(always)]
fn rows6_mut(x: &mut [f64], n: usize, lo: usize, hi: usize) -> [&mut [f64]; 6] {
    split_rows(x, n, lo, hi)
}

/// The first `K` rows of `n` numbers of `x`, columns `lo..hi` (empty where `x` is short), cut
/// one after the other (no division, unlike `chunks_exact_mut`).
#[inline(always)]
fn split_rows<const K: usize>(x: &mut [f64], n: usize, lo: usize, hi: usize) -> [&mut [f64]; K] {
    let mut rest = x;
    std::array::from_fn(|_| {
        let r = std::mem::take(&mut rest);
        let (row, tail) = r.split_at_mut(n.min(r.len()));
        rest = tail;
        row.get_mut(lo..hi).unwrap_or_default()
    })
}

/// `K` consecutive rows `c0..c0 + K` of `B⁻¹` (columns of the storage), columns `lo..hi`.
#[inline(always)]
fn rows_k_mut<const K: usize>(
    d: &mut [f64],
    n: usize,
    c0: usize,
    lo: usize,
    hi: usize,
) -> [&mut [f64]; K] {
    split_rows(d.get_mut(c0 * n..).unwrap_or_default(), n, lo, hi)
}

/// The blocks of body `b` (six rows, mutable) and of its parent `p < b` (six rows).
#[inline(always)]
fn body_and_parent(buf: &mut [f64], n: usize, b: usize, p: usize) -> (&mut [f64], &mut [f64]) {
    let (lo, hi) = buf.split_at_mut(6 * b * n);
    (&mut hi[..6 * n], &mut lo[6 * p * n..6 * (p + 1) * n])
}

/// `s · x` for a motion `s` and a force `x`, both as six numbers, in the order of
/// [`crate::spatial::Motion::dot`] (`lin·lin + ang·ang`).
#[inline(always)]
fn dot6(s: &[f64; 6], x: &[f64; 6]) -> f64 {
    (s[0] * x[0] + s[1] * x[1] + s[2] * x[2]) + (s[3] * x[3] + s[4] * x[4] + s[5] * x[5])
}

/// `a · b` for 3-vectors as arrays.
#[inline(always)]
fn dot3a(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn six(m: &crate::spatial::Motion) -> [f64; 6] {
    [m.lin.x, m.lin.y, m.lin.z, m.ang.x, m.ang.y, m.ang.z]
}

#[inline(always)]
fn six_f(f: &Force) -> [f64; 6] {
    [f.lin.x, f.lin.y, f.lin.z, f.ang.x, f.ang.y, f.ang.z]
}

// The column kernels of the 1-DoF passes. Each row is its own slice argument, so that the
// compiler knows they do not overlap (and vectorises along the columns without run-time
// overlap checks); every slice is cut to the length of `row` first (no bounds checks).

/// Backward, root child: `row_k = −(s · P_k) / D`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn backward_root_cols(
    s: &[f64; 6],
    di: f64,
    row: &mut [f64],
    p0: &[f64],
    p1: &[f64],
    p2: &[f64],
    p3: &[f64],
    p4: &[f64],
    p5: &[f64],
) {
    let len = row.len();
    let (p0, p1, p2, p3, p4, p5) = (
        &p0[..len],
        &p1[..len],
        &p2[..len],
        &p3[..len],
        &p4[..len],
        &p5[..len],
    );
    for k in 0..len {
        let x = [p0[k], p1[k], p2[k], p3[k], p4[k], p5[k]];
        row[k] = -dot6(s, &x) * di;
    }
}

/// Backward: `row_k = −(s · P_k) / D`, then the parent's `P_k = P_b,k + U row_k`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn backward_cols(
    (s, u, di): (&[f64; 6], &[f64; 6], f64),
    row: &mut [f64],
    [p0, p1, p2, p3, p4, p5]: [&[f64]; 6],
    q0: &mut [f64],
    q1: &mut [f64],
    q2: &mut [f64],
    q3: &mut [f64],
    q4: &mut [f64],
    q5: &mut [f64],
) {
    let len = row.len();
    let (p0, p1, p2, p3, p4, p5) = (
        &p0[..len],
        &p1[..len],
        &p2[..len],
        &p3[..len],
        &p4[..len],
        &p5[..len],
    );
    let (q0, q1, q2) = (&mut q0[..len], &mut q1[..len], &mut q2[..len]);
    let (q3, q4, q5) = (&mut q3[..len], &mut q4[..len], &mut q5[..len]);
    for k in 0..len {
        let x = [p0[k], p1[k], p2[k], p3[k], p4[k], p5[k]];
        let m = -dot6(s, &x) * di;
        row[k] = m;
        q0[k] = x[0] + u[0] * m;
        q1[k] = x[1] + u[1] * m;
        q2[k] = x[2] + u[2] * m;
        q3[k] = x[3] + u[3] * m;
        q4[k] = x[4] + u[4] * m;
        q5[k] = x[5] + u[5] * m;
    }
}

/// Forward, root child: `A_b,k = s row_k`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn forward_root_cols(
    s: &[f64; 6],
    row: &[f64],
    a0: &mut [f64],
    a1: &mut [f64],
    a2: &mut [f64],
    a3: &mut [f64],
    a4: &mut [f64],
    a5: &mut [f64],
) {
    let len = row.len();
    let (a0, a1, a2) = (&mut a0[..len], &mut a1[..len], &mut a2[..len]);
    let (a3, a4, a5) = (&mut a3[..len], &mut a4[..len], &mut a5[..len]);
    for k in 0..len {
        let m = row[k];
        a0[k] = s[0] * m;
        a1[k] = s[1] * m;
        a2[k] = s[2] * m;
        a3[k] = s[3] * m;
        a4[k] = s[4] * m;
        a5[k] = s[5] * m;
    }
}

/// Forward: `row_k −= (U · A_p,k) / D`, then `A_b,k = A_p,k + s row_k`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn forward_cols(
    (s, u, di): (&[f64; 6], &[f64; 6], f64),
    row: &mut [f64],
    [p0, p1, p2, p3, p4, p5]: [&[f64]; 6],
    a0: &mut [f64],
    a1: &mut [f64],
    a2: &mut [f64],
    a3: &mut [f64],
    a4: &mut [f64],
    a5: &mut [f64],
) {
    let len = row.len();
    let (p0, p1, p2, p3, p4, p5) = (
        &p0[..len],
        &p1[..len],
        &p2[..len],
        &p3[..len],
        &p4[..len],
        &p5[..len],
    );
    let (a0, a1, a2) = (&mut a0[..len], &mut a1[..len], &mut a2[..len]);
    let (a3, a4, a5) = (&mut a3[..len], &mut a4[..len], &mut a5[..len]);
    for k in 0..len {
        let x = [p0[k], p1[k], p2[k], p3[k], p4[k], p5[k]];
        let m = row[k] - dot6(u, &x) * di;
        row[k] = m;
        a0[k] = x[0] + s[0] * m;
        a1[k] = x[1] + s[1] * m;
        a2[k] = x[2] + s[2] * m;
        a3[k] = x[3] + s[3] * m;
        a4[k] = x[4] + s[4] * m;
        a5[k] = x[5] + s[5] * m;
    }
}

/// The backward pass of the module docs for body `b` on a 1-DoF joint (velocity column `i`,
/// its subtree's columns `i..end`): row `i` of `B⁻¹` over the subtree (zero up to the end of
/// the root subtree), `U_b`, `D_b⁻¹`, and `I^a`, `P` onto the parent.
#[inline(always)]
fn scalar_backward(model: &Model, ws: &mut Workspace, b: usize) -> Result<()> {
    let n = model.nv();
    let t = backward_prologue(model, ws, b)?;
    let (i, end, p, s6, u6, di) = (t.i, t.end, t.p, t.s6, t.u6, t.di);
    let (row, buf) = (t.row, t.buf);
    let (pb, pp) = body_and_parent(buf, n, b, p);
    let [p0, p1, p2, p3, p4, p5] = rows6(pb, n, i + 1, end);
    if p == 0 {
        backward_root_cols(&s6, di, row, p0, p1, p2, p3, p4, p5);
        return Ok(());
    }
    let mut q = rows6_mut(pp, n, i, end);
    // column i: P_b is zero there (no child has it)
    for (r, qr) in q.iter_mut().enumerate() {
        if let Some(e) = qr.first_mut() {
            *e = u6[r] * di;
        }
    }
    let [q0, q1, q2, q3, q4, q5] = q.map(|r| r.get_mut(1..).unwrap_or_default());
    backward_cols(
        (&s6, &u6, di),
        row,
        [p0, p1, p2, p3, p4, p5],
        q0,
        q1,
        q2,
        q3,
        q4,
        q5,
    );
    Ok(())
}

/// The forward pass of the module docs for body `b` on a 1-DoF joint (velocity column `i`):
/// row `i` of `B⁻¹` from the parent's accelerations, then `b`'s accelerations, over the
/// columns of `b`'s root subtree.
#[inline(always)]
fn scalar_forward(model: &Model, ws: &mut Workspace, b: usize) {
    let n = model.nv();
    let t = forward_prologue(model, ws, b);
    let (i, re, p, s6, u6, di) = (t.i, t.end, t.p, t.s6, t.u6, t.di);
    let (row, buf) = (t.row, t.buf);
    let (ab, ap) = body_and_parent(buf, n, b, p);
    if p == 0 {
        let [a0, a1, a2, a3, a4, a5] = rows6_mut(ab, n, i + 1, re);
        let row = row.get(i + 1..re).unwrap_or_default();
        forward_root_cols(&s6, row, a0, a1, a2, a3, a4, a5);
        return;
    }
    // column i too: A_b there is never read, and one loop is cheaper than two
    let [a0, a1, a2, a3, a4, a5] = rows6_mut(ab, n, i, re);
    forward_cols(
        (&s6, &u6, di),
        row.get_mut(i..re).unwrap_or_default(),
        rows6(ap, n, i, re),
        a0,
        a1,
        a2,
        a3,
        a4,
        a5,
    );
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

/// The backward pass for body `b` on a joint with `K > 1` columns (block form): with
/// `D⁻¹` from the Cholesky factor of `D`, rows `c0..c0 + K` of `B⁻¹` are `D⁻¹` on the own
/// block and `−(D⁻¹ Sᵀ) P_b` past it; `G = D⁻¹ Uᵀ` is kept for the forward pass.
fn block_backward<const K: usize>(model: &Model, ws: &mut Workspace, b: usize) -> Result<()> {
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
        minv: MinvWork {
            minv_rows, gain, ..
        },
        minverse,
        dof_end,
        root_dof_end,
        ..
    } = ws;
    let joint = &model.joints[b - 1];
    let c0 = joint.idx_v;
    let (end, re) = (dof_end[b], root_dof_end[b]);
    let mut ia = articulated[b];
    let sj: [[f64; 6]; K] = std::array::from_fn(|j| six(&s[c0 + j]));
    let mut u = [Force::zero(); K];
    for (uj, sj) in u.iter_mut().zip(&s[c0..c0 + K]) {
        *uj = mat6_apply(&ia, sj);
    }
    let scale = ia[(0, 0)] + ia[(3, 3)] + ia[(4, 4)] + ia[(5, 5)];
    let l = &mut chol[b];
    block_factor(
        &s[c0..c0 + K],
        &u,
        (joint.armature, scale),
        l,
        &mut w[c0..c0 + K],
    )
    .map_err(|d| singular_joint(model, b, d))?;
    // D⁻¹ column by column, then D⁻¹ Sᵀ and D⁻¹ Uᵀ (K × 6)
    let mut dinv = [[0.0; K]; K];
    for m in 0..K {
        let mut e = [0.0; K];
        e[m] = 1.0;
        block_solve(l, &mut e);
        for j in 0..K {
            dinv[j][m] = e[j];
        }
    }
    let u6: [[f64; 6]; K] = std::array::from_fn(|j| six_f(&u[j]));
    let times = |x: &[[f64; 6]; K]| -> [[f64; 6]; K] {
        std::array::from_fn(|j| std::array::from_fn(|r| (0..K).map(|m| dinv[j][m] * x[m][r]).sum()))
    };
    let gs = times(&sj);
    let gu = times(&u6);
    for (g, x) in gain[b].iter_mut().zip(&gu) {
        *g = *x;
    }
    let d = minverse.as_mut_slice();
    {
        let mut own = rows_k_mut::<K>(d, n, c0, c0, re);
        for (j, row) in own.iter_mut().enumerate() {
            row[..K].copy_from_slice(&dinv[j]);
            row[end - c0..].iter_mut().for_each(|e| *e = 0.0);
        }
    }
    let p = joint.parent;
    let (pb, pp) = body_and_parent(minv_rows, n, b, p);
    let len = end - c0 - K;
    let pb: [&[f64]; 6] = rows6(pb, n, c0 + K, end).map(|r| &r[..len]);
    let rows: [&mut [f64]; K] = rows_k_mut::<K>(d, n, c0, c0 + K, end).map(|r| &mut r[..len]);
    for k in 0..len {
        let x: [f64; 6] = std::array::from_fn(|r| pb[r][k]);
        for j in 0..K {
            rows[j][k] = -dot6(&gs[j], &x);
        }
    }
    if p > 0 {
        for wj in &w[c0..c0 + K] {
            rank_one_down(&mut ia, &wj.to6().into(), 1.0);
        }
        articulated[p] += ia;
        let mut pp = rows6_mut(pp, n, c0, end);
        // the own columns: P_b is zero there
        for m in 0..K {
            for (r, pr) in pp.iter_mut().enumerate() {
                pr[m] = (0..K).map(|j| u6[j][r] * dinv[j][m]).sum();
            }
        }
        let pp: [&mut [f64]; 6] = pp.map(|r| &mut r[K..K + len]);
        for k in 0..len {
            let mj: [f64; K] = std::array::from_fn(|j| rows[j][k]);
            for r in 0..6 {
                let mut t = pb[r][k];
                for j in 0..K {
                    t += u6[j][r] * mj[j];
                }
                pp[r][k] = t;
            }
        }
    }
    Ok(())
}

/// The forward pass for body `b` on a joint with `K > 1` columns (block form): rows
/// `c0..c0 + K` of `B⁻¹` less `(D⁻¹ Uᵀ) A_p`, then `A_b = A_p + S M`.
fn block_forward<const K: usize>(model: &Model, ws: &mut Workspace, b: usize) {
    let n = model.nv();
    let Workspace {
        s,
        minv: MinvWork {
            minv_rows, gain, ..
        },
        minverse,
        root_dof_end,
        ..
    } = ws;
    let joint = &model.joints[b - 1];
    let c0 = joint.idx_v;
    let re = root_dof_end[b];
    let sj: [[f64; 6]; K] = std::array::from_fn(|j| six(&s[c0 + j]));
    let p = joint.parent;
    let (ab, ap) = body_and_parent(minv_rows, n, b, p);
    let d = minverse.as_mut_slice();
    if p == 0 {
        let len = re - c0 - K;
        let rows: [&mut [f64]; K] = rows_k_mut::<K>(d, n, c0, c0 + K, re).map(|r| &mut r[..len]);
        let ab: [&mut [f64]; 6] = rows6_mut(ab, n, c0 + K, re).map(|r| &mut r[..len]);
        for k in 0..len {
            let mj: [f64; K] = std::array::from_fn(|j| rows[j][k]);
            for r in 0..6 {
                let mut t = 0.0;
                for j in 0..K {
                    t += sj[j][r] * mj[j];
                }
                ab[r][k] = t;
            }
        }
        return;
    }
    let g = &gain[b];
    // the own columns too: A_b there is never read
    let len = re - c0;
    let rows: [&mut [f64]; K] = rows_k_mut::<K>(d, n, c0, c0, re).map(|r| &mut r[..len]);
    let ap: [&[f64]; 6] = rows6(ap, n, c0, re).map(|r| &r[..len]);
    let ab: [&mut [f64]; 6] = rows6_mut(ab, n, c0, re).map(|r| &mut r[..len]);
    for k in 0..len {
        let x: [f64; 6] = std::array::from_fn(|r| ap[r][k]);
        let mut mj = [0.0; K];
        for j in 0..K {
            let m = rows[j][k] - dot6(&g[j], &x);
            rows[j][k] = m;
            mj[j] = m;
        }
        for r in 0..6 {
            let mut t = x[r];
            for j in 0..K {
                t += sj[j][r] * mj[j];
            }
            ab[r][k] = t;
        }
    }
}

/// A free-flyer on the fixed root without armature: its rows of `B⁻¹` and accelerations are
/// computed in the backward pass by [`free_root_backward`], and the forward pass skips it.
#[inline(always)]
fn free_root(joint: &crate::model::Joint) -> bool {
    joint.parent == 0 && joint.armature == 0.0 && joint.model == crate::model::JointModel::FreeFlyer
}

/// The lower Cholesky factor of a symmetric 6×6 matrix `a` (row-major) and the reciprocals
/// of its diagonal, or `None` when a pivot fails [`pivot_ok`] against `scale`.
#[inline(always)]
fn cholesky6(a: &[[f64; 6]; 6], scale: f64) -> Option<([[f64; 6]; 6], [f64; 6])> {
    let mut l = [[0.0; 6]; 6];
    let mut inv = [0.0; 6];
    for r in 0..6 {
        for c in 0..=r {
            let mut x = a[r][c];
            for m in 0..c {
                x -= l[r][m] * l[c][m];
            }
            if r == c {
                if !pivot_ok(x, scale) {
                    return None;
                }
                let d = x.sqrt();
                l[r][r] = d;
                inv[r] = 1.0 / d;
            } else {
                l[r][c] = x * inv[c];
            }
        }
    }
    Some((l, inv))
}

/// `Y = A⁻¹ = L⁻ᵀ L⁻¹` (symmetric, row-major) from the factor of [`cholesky6`].
#[inline(always)]
fn inverse_from_factor6(l: &[[f64; 6]; 6], inv: &[f64; 6]) -> [[f64; 6]; 6] {
    // N = L⁻¹ (lower): N_cc = 1 / L_cc, N_rc = −(Σ_{c≤m<r} L_rm N_mc) / L_rr
    let mut ni = [[0.0; 6]; 6];
    for c in 0..6 {
        ni[c][c] = inv[c];
        for r in c + 1..6 {
            let mut t = 0.0;
            for m in c..r {
                t += l[r][m] * ni[m][c];
            }
            ni[r][c] = -t * inv[r];
        }
    }
    // Y_ij = Σ_{m ≥ max(i, j)} N_mi N_mj
    let mut y = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in i..6 {
            let mut t = 0.0;
            for m in j..6 {
                t += ni[m][i] * ni[m][j];
            }
            y[i][j] = t;
            y[j][i] = t;
        }
    }
    y
}

/// The own block of a free-flyer on the root without armature (body `b`, columns
/// `c0..c0 + 6`) and its gains. Its `S` (world frame) is the motion transform of the body,
/// `S = [R, [p]× R; 0, R]`, invertible with `S⁻¹ = [Rᵀ, ([p]× R)ᵀ; 0, Rᵀ]`, so `D = Sᵀ I^A S`
/// gives
///
/// ```text
/// D⁻¹ = S⁻¹ Y S⁻ᵀ,   Y = (I^A)⁻¹,   D⁻¹ Sᵀ = S⁻¹ Y =: G
/// M_b,k = −G P_b,k,   A_b,k = S M_b,k = −Y P_b,k        (k past the own block)
/// ```
///
/// (the root has no parent: no `A_p` term, and `I^A`, `P` go nowhere; Pinocchio's free-flyer
/// has `S = I` in the body frame, here the same holds after the change of frame). `Y` comes
/// from the Cholesky factor of `I^A`. Writes `D⁻¹` into rows `c0..c0 + 6` of `B⁻¹` (zero past
/// the subtree) and `(−G, −Y)` into `gains` (written in place: 576 bytes not moved), and
/// returns the sum of `D⁻¹`'s entries (see [`minv_free_base`]), or `None` when a pivot of `I^A` fails [`pivot_ok`] (the caller then runs the general
/// block form, which reports or handles it).
fn free_root_block(model: &Model, ws: &mut Workspace, b: usize, gains: &mut Gains6) -> Option<f64> {
    let n = model.nv();
    let c0 = model.joints[b - 1].idx_v;
    let ia = &ws.aba.articulated[b];
    let scale = ia[(0, 0)] + ia[(3, 3)] + ia[(4, 4)] + ia[(5, 5)];
    let a: [[f64; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|c| ia[(r, c)]));
    let (l, inv) = cholesky6(&a, scale)?;
    let y = inverse_from_factor6(&l, &inv);
    let s = ws.s.get(c0..c0 + 6)?;
    // the rows of S⁻¹
    let sigma: [[f64; 6]; 6] = std::array::from_fn(|j| {
        if j < 3 {
            let (x, z) = (s[j].lin, s[j + 3].lin);
            [x.x, x.y, x.z, z.x, z.y, z.z]
        } else {
            let z = s[j].ang;
            [0.0, 0.0, 0.0, z.x, z.y, z.z]
        }
    });
    // G = S⁻¹ Y, row j: σ_j · Y_c (Y symmetric); σ_j for j ≥ 3 is zero on the linear part
    let ang = |x: &[f64; 6]| [x[3], x[4], x[5]];
    let mut g = [[0.0; 6]; 6];
    for (j, gj) in g.iter_mut().enumerate() {
        for (c, e) in gj.iter_mut().enumerate() {
            *e = if j < 3 {
                dot6(&sigma[j], &y[c])
            } else {
                dot3a(&ang(&sigma[j]), &ang(&y[c]))
            };
        }
    }
    // D⁻¹ = G S⁻ᵀ, symmetric: the upper triangle, mirrored
    let mut dinv = [[0.0; 6]; 6];
    for j in 0..6 {
        for m in j..6 {
            let x = if m < 3 {
                dot6(&g[j], &sigma[m])
            } else {
                dot3a(&ang(&g[j]), &ang(&sigma[m]))
            };
            dinv[j][m] = x;
            dinv[m][j] = x;
        }
    }
    let (end, re) = (ws.dof_end[b], ws.root_dof_end[b]);
    let d = ws.minverse.as_mut_slice();
    let mut own = rows_k_mut::<6>(d, n, c0, c0, re);
    for (row, dj) in own.iter_mut().zip(&dinv) {
        if let Some(e) = row.get_mut(..6) {
            e.copy_from_slice(dj);
        }
        if let Some(rest) = row.get_mut(end - c0..) {
            rest.iter_mut().for_each(|e| *e = 0.0);
        }
    }
    // the columns use −G and −Y (the same numbers as negating each product)
    for (dst, src) in gains.0.iter_mut().zip(&g) {
        *dst = src.map(|x| -x);
    }
    for (dst, src) in gains.1.iter_mut().zip(&y) {
        *dst = src.map(|x| -x);
    }
    Some(dinv.iter().flatten().sum())
}

/// `(−G, −Y)` of [`free_root_block`].
type Gains6 = ([[f64; 6]; 6], [[f64; 6]; 6]);

/// The backward pass (and the whole forward pass) of a free-flyer on the root without
/// armature on the rows layout ([`free_root_block`]): the rows `P_b` are overwritten by `A_b`
/// in place. When a pivot of `I^A` fails, the general block form runs instead (with the
/// root's forward step here).
fn free_root_backward(model: &Model, ws: &mut Workspace, b: usize) -> Result<()> {
    let n = model.nv();
    let mut g = ZERO_GAINS;
    let Some((rows, _, buf, (lo, end), _)) = free_root_setup(model, ws, b, &mut g) else {
        block_backward::<6>(model, ws, b)?;
        block_forward::<6>(model, ws, b);
        return Ok(());
    };
    let pb = buf.get_mut(6 * b * n..6 * (b + 1) * n).unwrap_or_default();
    free_root_cols(&g, rows, rows6_mut(pb, n, lo, end));
    Ok(())
}

/// [`free_root_block`] (`None` when it fails) and what the columns of both layouts then
/// need besides the gains: rows `c0..c0 + 6` of `B⁻¹` over the columns past the own block
/// (`c0 + 6..end`), the storage columns from `c0 + 6` on (from row `c0`: the mirror of those
/// rows), `minv_rows`, `(c0 + 6, end)` and the check of the own block.
#[inline(always)]
fn free_root_setup<'a>(
    model: &Model,
    ws: &'a mut Workspace,
    b: usize,
    gains: &mut Gains6,
) -> Option<FreeRootCols<'a>> {
    let acc = free_root_block(model, ws, b, gains)?;
    let n = model.nv();
    let c0 = model.joints[b - 1].idx_v;
    let end = ws.dof_end[b];
    let d = ws.minverse.as_mut_slice();
    let (head, tail) = d.split_at_mut(((c0 + 6) * n).min(d.len()));
    let rows = rows_k_mut::<6>(head, n, c0, c0 + 6, end);
    let tail = tail.get_mut(c0..).unwrap_or_default();
    Some((rows, tail, &mut ws.minv.minv_rows, (c0 + 6, end), acc))
}

/// What [`free_root_setup`] returns.
type FreeRootCols<'a> = (
    [&'a mut [f64]; 6],
    &'a mut [f64],
    &'a mut [f64],
    (usize, usize),
    f64,
);

/// The gains before [`free_root_block`] writes them.
const ZERO_GAINS: Gains6 = ([[0.0; 6]; 6], [[0.0; 6]; 6]);

/// `g x` for a 6×6 gain of the free-flyer root (rows of `g`, in the order of [`dot6`]).
#[inline(always)]
fn mul6(g: &[[f64; 6]; 6], x: &[f64; 6]) -> [f64; 6] {
    let d = |r: usize| dot6(&g[r], x);
    [d(0), d(1), d(2), d(3), d(4), d(5)]
}

/// The columns of [`free_root_backward`], gains `(g, y) = (−G, −Y)`: `M_k = g P_k` into `m`,
/// `A_k = y P_k` over `P_k` in `p` (each row its own slice, as for the 1-DoF kernels).
#[inline(never)]
fn free_root_cols(
    (g, y): &Gains6,
    [m0, m1, m2, m3, m4, m5]: [&mut [f64]; 6],
    [p0, p1, p2, p3, p4, p5]: [&mut [f64]; 6],
) {
    let len = m0.len();
    let (m1, m2, m3) = (&mut m1[..len], &mut m2[..len], &mut m3[..len]);
    let (m4, m5) = (&mut m4[..len], &mut m5[..len]);
    let (p0, p1, p2) = (&mut p0[..len], &mut p1[..len], &mut p2[..len]);
    let (p3, p4, p5) = (&mut p3[..len], &mut p4[..len], &mut p5[..len]);
    for k in 0..len {
        let x = [p0[k], p1[k], p2[k], p3[k], p4[k], p5[k]];
        [m0[k], m1[k], m2[k], m3[k], m4[k], m5[k]] = mul6(g, &x);
        [p0[k], p1[k], p2[k], p3[k], p4[k], p5[k]] = mul6(y, &x);
    }
}

/// A free-flyer root (see [`free_root`]) and 1-DoF joints everywhere else: the models of
/// [`minv_free_base`].
#[inline]
fn free_base(model: &Model) -> bool {
    model
        .joints
        .iter()
        .all(|j| j.model.nv() == 1 || free_root(j))
}

/// The recursion of [`minv_recursive`] on a free-flyer root with 1-DoF joints elsewhere
/// ([`free_base`]), with the bias forces and accelerations of body `b` at column `k` as six
/// consecutive numbers (`minv_rows[6 (b·nv + k)..]`), as [`minv_euclidean`]
/// does: on these models the per-body cost of cutting six row slices dominates. The
/// arithmetic is the rows layout's, operation for operation (the same results, bit for bit).
/// With `FUSE`, both triangles are written as each entry is final (row `i` of `B⁻¹` at
/// `d[i·n + k]` and its mirror at `d[k·n + i]`, no pass of [`mirror_rows`]): the cheaper on
/// short rows; on long ones the vectorised loops and [`mirror_rows`] after are (without
/// `FUSE` the caller mirrors and the sum is zero). Returns the sum of the computed
/// entries, finite when every entry is (a non-finite one makes it NaN or infinite; an
/// overflow of the sum of finite entries only costs the caller's full check), or `None`, having
/// written nothing final, when a pivot of the root's `I^A` fails (the caller then runs the
/// rows layout, whose block form reports or handles it).
fn minv_free_base<const FUSE: bool>(model: &Model, ws: &mut Workspace) -> Result<Option<f64>> {
    let nb = model.n_bodies();
    for b in 1..nb {
        ws.aba.articulated[b] = seed(&ws.inertia[b]);
    }
    let mut acc = 0.0;
    for b in (1..nb).rev() {
        if !free_root(&model.joints[b - 1]) {
            col_backward(model, ws, b)?;
            continue;
        }
        let n = model.nv();
        let mut g = ZERO_GAINS;
        let Some((rows, mirror, buf, (lo, end), own)) = free_root_setup(model, ws, b, &mut g)
        else {
            return Ok(None);
        };
        let pb = buf
            .get_mut(6 * (b * n + lo)..6 * (b * n + end))
            .unwrap_or_default();
        let mirror = if FUSE { mirror } else { &mut [] };
        acc += own + free_root_cols6(&g, rows, pb, (mirror, n));
    }
    for b in 1..nb {
        if !free_root(&model.joints[b - 1]) {
            acc += col_forward::<FUSE>(model, ws, b);
        }
    }
    Ok(Some(acc))
}

/// A column's six numbers (zeros if the chunk is short, which it never is).
#[inline(always)]
fn six_of(x: &[f64]) -> [f64; 6] {
    <[f64; 6]>::try_from(x).unwrap_or_default()
}

/// Writes a column's six numbers.
#[inline(always)]
fn set6(x: &mut [f64], v: [f64; 6]) {
    if let Ok(x) = <&mut [f64; 6]>::try_from(x) {
        *x = v;
    }
}

/// [`free_root_cols`] on the per-column layout (six numbers per column in `p`).
/// `mirror` holds the storage columns from the first past the own block, from row `c0`:
/// column `k`'s six numbers `M_k` are also its first six there. Returns the sum of `M`
/// (see [`minv_free_base`]).
#[inline(always)]
fn free_root_cols6(
    gains: &Gains6,
    [m0, m1, m2, m3, m4, m5]: [&mut [f64]; 6],
    p: &mut [f64],
    mirror: (&mut [f64], usize),
) -> f64 {
    free_root_cols6_rows(gains, m0, m1, m2, m3, m4, m5, p, mirror)
}

/// [`free_root_cols6`] with each row of `B⁻¹` its own argument (the compiler then knows
/// that they overlap neither each other nor the gains: no run-time checks, no copies).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn free_root_cols6_rows(
    (g, y): &Gains6,
    m0: &mut [f64],
    m1: &mut [f64],
    m2: &mut [f64],
    m3: &mut [f64],
    m4: &mut [f64],
    m5: &mut [f64],
    p: &mut [f64],
    (mirror, n): (&mut [f64], usize),
) -> f64 {
    let len = p.len() / 6;
    let (m0, m1, m2) = (&mut m0[..len], &mut m1[..len], &mut m2[..len]);
    let (m3, m4, m5) = (&mut m3[..len], &mut m4[..len], &mut m5[..len]);
    // the gains by columns (y is symmetric): each product is a sum of columns times one
    // number, six wide, per column k of B⁻¹ (not several columns k at once)
    let gt: [[f64; 6]; 6] = std::array::from_fn(|c| std::array::from_fn(|r| g[r][c]));
    let mut acc = 0.0;
    for (k, pk) in p.chunks_exact_mut(6).enumerate() {
        let Ok(pk) = <&mut [f64; 6]>::try_from(pk) else {
            continue;
        };
        let m = free_root_col(&gt, y, pk);
        [m0[k], m1[k], m2[k], m3[k], m4[k], m5[k]] = m;
        if let Some(dst) = mirror.get_mut(k * n..k * n + 6) {
            dst.copy_from_slice(&m);
        }
        acc += m.iter().sum::<f64>();
    }
    acc
}

/// One column of [`free_root_cols6_rows`]: returns `M_k = g P_k` and writes `A_k = y P_k`
/// over `P_k`. Out of line so that each column is one six-wide product per gain (inlined,
/// the loop is vectorised across columns instead, with a set-up that costs more than the
/// few columns of these models).
#[inline(never)]
fn free_root_col(gt: &[[f64; 6]; 6], y: &[[f64; 6]; 6], pk: &mut [f64; 6]) -> [f64; 6] {
    let m = mul6_cols(gt, pk);
    *pk = mul6_cols(y, pk);
    m
}

/// [`mul6`] from the columns `gt` of the gain (`gt[c][r] = g[r][c]`), with the same
/// additions in the same order (the same bits).
#[inline(always)]
fn mul6_cols(gt: &[[f64; 6]; 6], x: &[f64; 6]) -> [f64; 6] {
    let mut lo = [0.0; 6];
    let mut hi = [0.0; 6];
    for r in 0..6 {
        lo[r] = gt[0][r] * x[0] + gt[1][r] * x[1];
        hi[r] = gt[3][r] * x[3] + gt[4][r] * x[4];
    }
    for r in 0..6 {
        lo[r] += gt[2][r] * x[2];
        hi[r] += gt[5][r] * x[5];
    }
    std::array::from_fn(|r| lo[r] + hi[r])
}

/// [`scalar_backward`] on the per-column layout of [`minv_free_base`].
#[inline(always)]
fn col_backward(model: &Model, ws: &mut Workspace, b: usize) -> Result<()> {
    let n = model.nv();
    let t = backward_prologue(model, ws, b)?;
    let (i, end, p, s6, u6, di) = (t.i, t.end, t.p, t.s6, t.u6, t.di);
    let (row, buf) = (t.row, t.buf);
    let at = (6 * b * n).min(buf.len());
    let (lo, hi) = buf.split_at_mut(at);
    let pb = hi.get(6 * (i + 1)..6 * end).unwrap_or_default();
    if p == 0 {
        col_backward_root(&s6, di, row, pb);
        return Ok(());
    }
    let pp = lo
        .get_mut(6 * (p * n + i)..6 * (p * n + end))
        .unwrap_or_default();
    col_backward_cols((&s6, &u6, di), row, pb, pp);
    Ok(())
}

/// [`scalar_forward`] on the per-column layout of [`minv_free_base`].
#[inline(always)]
fn col_forward<const FUSE: bool>(model: &Model, ws: &mut Workspace, b: usize) -> f64 {
    let n = model.nv();
    let t = forward_prologue(model, ws, b);
    let (i, re, p, s6, u6, di) = (t.i, t.end, t.p, t.s6, t.u6, t.di);
    let (row, buf) = (t.row, t.buf);
    // row i of the storage columns past i: the mirror of row i of B⁻¹ from column i + 1
    let mirror = t
        .after
        .get_mut(i..)
        .unwrap_or_default()
        .iter_mut()
        .step_by(n.max(1));
    let at = (6 * b * n).min(buf.len());
    let (lo, hi) = buf.split_at_mut(at);
    if p == 0 {
        let ab = hi.get_mut(6 * (i + 1)..6 * re).unwrap_or_default();
        let row = row.get(i..re).unwrap_or_default();
        let past = row.get(1..).unwrap_or_default();
        col_forward_root(&s6, past, ab);
        return if FUSE { mirror_row(row, mirror) } else { 0.0 };
    }
    let ab = hi.get_mut(6 * i..6 * re).unwrap_or_default();
    let ap = lo
        .get(6 * (p * n + i)..6 * (p * n + re))
        .unwrap_or_default();
    let (k, row) = ((&s6, &u6, di), row.get_mut(i..re).unwrap_or_default());
    // a short loop inlined (the overlap checks are skipped below the vector width), with the
    // mirror and the sum when fused; a long one out of line and vectorised
    if re - i > SHORT_LOOP {
        col_forward_cols(k, row, ab, ap);
        return if FUSE { mirror_row(row, mirror) } else { 0.0 };
    }
    if FUSE {
        forward_cols_loop(k, row, (ab, ap), mirror)
    } else {
        forward_cols_plain(k, row, ab, ap);
        0.0
    }
}

/// Row `i` of `B⁻¹` (from its diagonal) past the diagonal into `mirror`; returns its sum (four
/// partial sums, so that the loop vectorises; see [`minv_free_base`]).
#[inline(never)]
fn mirror_row(row: &[f64], mirror: Mirror<'_>) -> f64 {
    let past = row.get(1..).unwrap_or_default();
    for (e, &x) in mirror.zip(past) {
        *e = x;
    }
    let mut acc = [0.0; 4];
    let quads = row.chunks_exact(4);
    let tail: f64 = quads.remainder().iter().sum();
    for q in quads {
        for (a, x) in acc.iter_mut().zip(q) {
            *a += x;
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Columns up to which [`col_forward`] inlines its loop rather than calling
/// [`col_forward_cols`].
const SHORT_LOOP: usize = 8;

// The column loops of the per-column layout. The long one, [`col_forward_cols`], is its own
// function with each slice its own argument, so that the compiler knows they do not overlap
// (inlined, it pays run-time overlap checks of ~400 instructions a body); the others are
// short on these models and inlined.

/// [`backward_root_cols`] on the per-column layout (six numbers per column in `pb`).
#[inline(always)]
fn col_backward_root(s6: &[f64; 6], di: f64, row: &mut [f64], pb: &[f64]) {
    for (m, x) in row.iter_mut().zip(pb.chunks_exact(6)) {
        *m = -dot6(s6, &six_of(x)) * di;
    }
}

/// [`backward_cols`] on the per-column layout: `pp` from the parent's column `i` (where
/// `P_b` is zero: no child has it), `pb` and `row` from column `i + 1`.
#[inline(always)]
fn col_backward_cols(
    (s6, u6, di): (&[f64; 6], &[f64; 6], f64),
    row: &mut [f64],
    pb: &[f64],
    pp: &mut [f64],
) {
    let mut pp = pp.chunks_exact_mut(6);
    if let Some(first) = pp.next() {
        set6(first, u6.map(|x| x * di));
    }
    for ((m, x), q) in row.iter_mut().zip(pb.chunks_exact(6)).zip(pp) {
        let x = six_of(x);
        let mk = -dot6(s6, &x) * di;
        *m = mk;
        set6(q, std::array::from_fn(|r| x[r] + u6[r] * mk));
    }
}

/// [`forward_root_cols`] on the per-column layout.
#[inline(always)]
fn col_forward_root(s6: &[f64; 6], row: &[f64], ab: &mut [f64]) {
    for (a, &m) in ab.chunks_exact_mut(6).zip(row) {
        set6(a, s6.map(|x| x * m));
    }
}

/// The mirror of a row in [`col_forward`] (row `i` of the storage columns past `i`).
type Mirror<'a> = std::iter::StepBy<std::slice::IterMut<'a, f64>>;

/// [`forward_cols`] on the per-column layout (column `i` too: `A_b` there is never read, and
/// one loop is cheaper than two).
#[inline(never)]
fn col_forward_cols(k: (&[f64; 6], &[f64; 6], f64), row: &mut [f64], ab: &mut [f64], ap: &[f64]) {
    forward_cols_plain(k, row, ab, ap);
}

/// The loop of [`col_forward_cols`].
#[inline(always)]
fn forward_cols_plain(
    (s6, u6, di): (&[f64; 6], &[f64; 6], f64),
    row: &mut [f64],
    ab: &mut [f64],
    ap: &[f64],
) {
    for ((m, a), x) in row
        .iter_mut()
        .zip(ab.chunks_exact_mut(6))
        .zip(ap.chunks_exact(6))
    {
        let x = six_of(x);
        let mk = *m - dot6(u6, &x) * di;
        *m = mk;
        set6(a, std::array::from_fn(|r| x[r] + s6[r] * mk));
    }
}

/// The short loop of [`col_forward`]: row `i` of `B⁻¹` from column `i` (its diagonal: `A_b`
/// there is never read) on, each entry also into `mirror` past the diagonal. Returns the sum
/// of the row (see [`minv_free_base`]).
#[inline(always)]
fn forward_cols_loop(
    (s6, u6, di): (&[f64; 6], &[f64; 6], f64),
    row: &mut [f64],
    (ab, ap): (&mut [f64], &[f64]),
    mirror: Mirror<'_>,
) -> f64 {
    let (Some((m0, row)), Some((x0, ap))) = (row.split_first_mut(), ap.split_at_checked(6)) else {
        return 0.0;
    };
    let mut acc = {
        let mk = *m0 - dot6(u6, &six_of(x0)) * di;
        *m0 = mk;
        mk
    };
    let ab = ab.get_mut(6..).unwrap_or_default();
    for (((m, a), x), e) in row
        .iter_mut()
        .zip(ab.chunks_exact_mut(6))
        .zip(ap.chunks_exact(6))
        .zip(mirror)
    {
        let x = six_of(x);
        let mk = *m - dot6(u6, &x) * di;
        *m = mk;
        *e = mk;
        acc += mk;
        set6(a, std::array::from_fn(|r| x[r] + s6[r] * mk));
    }
    acc
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::model::description::{
        JointDescription, JointType, LinkDescription, ModelDescription, Scalar,
    };
    use crate::rng::SplitMix64;

    /// A tree on a free-flyer root (a chain of four revolute joints and a branch of two
    /// off its second link, one prismatic), `armature` on the free-flyer.
    fn tree(armature: f64) -> Model {
        let links = ["base", "a1", "a2", "a3", "a4", "b1", "b2"];
        let mut d = ModelDescription::new("tree");
        for (k, name) in links.iter().enumerate() {
            let x = k as f64;
            d = d.link(LinkDescription::new(*name).inertial(
                1.0 + 0.3 * x,
                [0.05 * x, -0.02, 0.1],
                [
                    0.02 + 0.01 * x,
                    0.001,
                    -0.002,
                    0.03,
                    0.0015,
                    0.025 + 0.004 * x,
                ],
            ));
        }
        let joints = [
            ("j1", JointType::Continuous, "base", "a1", [0.0, 0.0, 1.0]),
            ("j2", JointType::Continuous, "a1", "a2", [0.0, 1.0, 0.0]),
            ("j3", JointType::Continuous, "a2", "a3", [1.0, 0.0, 0.0]),
            ("j4", JointType::Continuous, "a3", "a4", [0.0, 0.6, 0.8]),
            ("k1", JointType::Continuous, "a2", "b1", [0.0, 0.0, 1.0]),
            ("k2", JointType::Prismatic, "b1", "b2", [0.8, 0.0, 0.6]),
        ];
        for (k, (name, kind, parent, child, axis)) in joints.into_iter().enumerate() {
            let x = k as f64;
            let mut j = JointDescription::new(name, kind, parent, child)
                .origin([0.1, 0.05 * x, 0.3], [0.1 * x, -0.2, 0.3])
                .axis(axis);
            if kind == JointType::Prismatic {
                j = j.position_limits(-1.0, 1.0);
            }
            d = d.joint(j);
        }
        let mut d = d.floating_root();
        if armature != 0.0 {
            for j in &mut d.joints {
                if j.kind == JointType::Floating {
                    j.armature = Some(Scalar::Number(armature));
                }
            }
        }
        d.build().unwrap()
    }

    fn minv_with<const COLS: bool, const FREE: bool>(model: &Model, q: &[f64]) -> Vec<f64> {
        let mut data = Data::new(model);
        prepare(model, &mut data, q, true).unwrap();
        minv_recursive_with::<COLS, FREE>(model, &mut data.dynamics).unwrap();
        data.dynamics.minverse.as_slice().to_vec()
    }

    /// The free-flyer root (`D⁻¹ = S⁻¹ (I^A)⁻¹ S⁻ᵀ`) against the general block form to
    /// 1e-12 relative, and the per-column layout against the rows layout bit for bit.
    #[test]
    fn free_root_matches_the_block_form_and_the_column_layout_the_rows() {
        let model = tree(0.0);
        assert!(free_base(&model) && free_root(&model.joints[0]));
        let mut rng = SplitMix64::new(1616);
        for _ in 0..8 {
            let mut q = model.random_configuration(&mut rng);
            for x in q.iter_mut().take(3) {
                *x *= 3.0; // the base away from the origin: S has a large [p]× R block
            }
            let block = minv_with::<false, false>(&model, &q);
            let rows = minv_with::<false, true>(&model, &q);
            let cols = minv_with::<true, true>(&model, &q);
            let scale = block.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let err = block
                .iter()
                .zip(&rows)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(err <= 1e-12 * scale, "free root vs block form: {err:e}");
            assert!(
                rows.iter()
                    .zip(&cols)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
    }

    /// The free base with both triangles written in the recursion (`FUSE`, short rows) and
    /// with the mirror pass after it: the same matrix bit for bit, the sum finite.
    #[test]
    fn fused_mirror_matches_the_mirror_pass() {
        let model = tree(0.0);
        assert!(model.nv() <= 6 + SHORT_LOOP);
        let mut rng = SplitMix64::new(2718);
        for _ in 0..4 {
            let q = model.random_configuration(&mut rng);
            let mut data = Data::new(&model);
            prepare(&model, &mut data, &q, true).unwrap();
            let acc = minv_free_base::<true>(&model, &mut data.dynamics).unwrap();
            assert!(acc.unwrap().is_finite());
            let fused = data.dynamics.minverse.as_slice().to_vec();
            let mut data = Data::new(&model);
            prepare(&model, &mut data, &q, true).unwrap();
            assert!(
                minv_free_base::<false>(&model, &mut data.dynamics)
                    .unwrap()
                    .is_some()
            );
            assert!(mirror_rows(&model, &mut data.dynamics));
            let mirrored = data.dynamics.minverse.as_slice();
            assert!(
                fused
                    .iter()
                    .zip(mirrored)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            let n = model.nv();
            assert!((0..n).all(|r| (0..n).all(|c| fused[r * n + c] == fused[c * n + r])));
        }
    }

    /// With armature on the free-flyer the general block form runs (the factorisation of
    /// `I^A` alone no longer gives `D⁻¹`).
    #[test]
    fn free_flyer_with_armature_takes_the_block_form() {
        let model = tree(0.25);
        assert!(!free_root(&model.joints[0]) && !free_base(&model));
        let q = model.random_configuration(&mut SplitMix64::new(7));
        let block = minv_with::<false, false>(&model, &q);
        let got = minv_with::<true, true>(&model, &q);
        assert!(
            block
                .iter()
                .zip(&got)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
}
