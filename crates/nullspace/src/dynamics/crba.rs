//! The composite-rigid-body algorithm for the joint-space inertia matrix (Featherstone 2008,
//! §6.2; Pinocchio's `crba`, WORLD convention).
//!
//! ```text
//! I^c_b = I_b + Σ_{children k} I^c_k              (world frame: a plain sum)
//! F_b   = I^c_b S_b
//! B_bb  = S_bᵀ F_b + I_a,b,    B_jb = B_bj = S_jᵀ F_b   for every ancestor j of b
//! ```
//!
//! Both triangles are filled (Pinocchio's `crba` fills the upper one only). In generalized
//! coordinates `B_q = Tᵀ B_θ T`.

use super::algebra::WorldInertia;
use super::{Workspace, check_output, congruence, prepare};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::DMatrix;

/// The joint-space inertia matrix `B(q)` (symmetric, positive semi-definite, armature
/// included), `nv × nv`. Result also in [`Data::mass_matrix`]. Does not allocate.
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let b = dynamics::crba(&model, &mut data, &[0.3, 1.0]).unwrap();
/// // the exam's B = diag(I1 + I2 + m2 (q2 − d)², m2) with I1 = 0.5, I2 = 0.2, m2 = 2, d = 0.25
/// assert!((b[(0, 0)] - (0.7 + 2.0 * 0.75f64.powi(2))).abs() < 1e-12);
/// assert!((b[(1, 1)] - 2.0).abs() < 1e-12 && b[(0, 1)].abs() < 1e-12);
/// ```
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a DMatrix<f64>> {
    prepare(model, data, q, false)?;
    fill_composite(model, data);
    let ws = &mut data.dynamics;
    mass_matrix_q(model, ws);
    check_output("crba", ws.mass_matrix.as_slice())?;
    Ok(&ws.mass_matrix)
}

/// The world inertias straight into `composite` (what [`crba_theta`] starts from), after
/// [`prepare`] without inertias.
#[inline]
pub(super) fn fill_composite(model: &Model, data: &mut Data) {
    let ws = &mut data.dynamics;
    for b in 1..model.n_bodies() {
        ws.composite[b] = WorldInertia::placed(&model.bodies[b].inertia, &data.world_from_body[b]);
    }
}

/// `B_q` into `mass_matrix` after [`prepare`] and [`fill_composite`]: directly with the identity map, else
/// `Tᵀ B_θ T`.
#[inline]
pub(super) fn mass_matrix_q(model: &Model, ws: &mut Workspace) {
    if model.coordinates.identity {
        crba_theta(model, ws, true);
    } else {
        crba_theta(model, ws, false);
        let Workspace {
            m_theta,
            m_tmp,
            mass_matrix,
            ..
        } = ws;
        congruence(model, m_theta, m_tmp, mass_matrix);
    }
}

/// CRBA in θ after [`prepare`] and [`fill_composite`]; writes `mass_matrix` (identity map) or
/// `m_theta`. As Pinocchio does, the entries of joint `i` with its subtree are one contiguous
/// product, `B_ki = F_kᵀ S_i` for `k` in subtree(i) (`F_k = I^c_k S_k`, `u` holds them):
/// column `i` from row `i` down, then mirrored.
#[inline]
pub(super) fn crba_theta(model: &Model, ws: &mut Workspace, into_result: bool) {
    let Workspace {
        composite,
        s,
        u: ag,
        mass_matrix,
        m_theta,
        subtree_end,
        ..
    } = ws;
    let out = if into_result { mass_matrix } else { m_theta };
    let n = model.n_joints();
    let nb = model.n_bodies();
    let data = out.as_mut_slice();
    for b in (1..nb).rev() {
        let i = b - 1;
        let joint = &model.joints[i];
        let ic = composite[b];
        let sb = s[b];
        let f = ic.apply(&sb);
        ag[b] = f;
        let end = subtree_end[b];
        let col = &mut data[i * n..(i + 1) * n];
        // rows i..end−1 are joints b..end−1, i.e. bodies b..end
        for (dst, fk) in col[i..end - 1].iter_mut().zip(&ag[b..end]) {
            *dst = sb.dot(fk);
        }
        col[i] += joint.armature;
        col[end - 1..].iter_mut().for_each(|x| *x = 0.0);
        if joint.parent > 0 {
            composite[joint.parent].add_assign(&ic);
        }
    }
    // the upper triangle from the lower
    for c in 0..n {
        for r in c + 1..n {
            data[r * n + c] = data[c * n + r];
        }
    }
}
