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

use super::{Workspace, congruence, prepare};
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
    prepare(model, data, q, true)?;
    let ws = &mut data.dynamics;
    mass_matrix_q(model, ws);
    Ok(&ws.mass_matrix)
}

/// `B_q` into `mass_matrix` after [`prepare`]: directly with the identity map, else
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

/// CRBA in θ after [`prepare`]; writes `mass_matrix` (identity map) or `m_theta`.
#[inline]
pub(super) fn crba_theta(model: &Model, ws: &mut Workspace, into_result: bool) {
    let Workspace {
        inertia,
        composite,
        s,
        mass_matrix,
        m_theta,
        ..
    } = ws;
    let out = if into_result { mass_matrix } else { m_theta };
    let n = model.n_joints();
    let nb = model.n_bodies();
    composite[1..nb].copy_from_slice(&inertia[1..nb]);
    let data = out.as_mut_slice();
    data.iter_mut().for_each(|x| *x = 0.0);
    for b in (1..nb).rev() {
        let i = b - 1;
        let joint = &model.joints[i];
        let ic = composite[b];
        let f = ic.apply(&s[b]);
        data[i * n + i] = s[b].dot(&f) + joint.armature;
        let mut j = joint.parent;
        while j > 0 {
            let x = s[j].dot(&f);
            data[i * n + (j - 1)] = x;
            data[(j - 1) * n + i] = x;
            j = model.joints[j - 1].parent;
        }
        if joint.parent > 0 {
            composite[joint.parent].add_assign(&ic);
        }
    }
}
