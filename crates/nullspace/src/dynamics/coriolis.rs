//! The Coriolis matrix `C(q, q̇)` built from the Christoffel symbols of `B`:
//!
//! ```text
//! c_ij = Σ_k Γ_ijk q̇_k,   Γ_ijk = ½ (∂b_ij/∂q_k + ∂b_ik/∂q_j − ∂b_jk/∂q_i),
//! ```
//!
//! so that `C q̇ = c` and `Ḃ − 2C` is skew-symmetric — computed in O(n·depth) spatial
//! operations, without differentiating `B`, by the body-level factorisation of Echeandia &
//! Wensing ("Numerical methods to compute the Coriolis matrix and Christoffel symbols for
//! rigid-body systems", J. Comput. Nonlinear Dynam. 16(9), 2021; the approach of Pinocchio's
//! `computeCoriolisMatrix`):
//!
//! ```text
//! C = Σ_b J_bᵀ (I_b J̇_b + B_b J_b),   B_b = ½ (v_b ×* I_b − I_b v_b× + (I_b v_b) ×̄*)
//! ```
//!
//! with `J_b` the world Jacobian of body `b` (columns `S_j` of its supporting joints),
//! `J̇_b` its columns `Ṡ_j = v_j × S_j`, and `(f ×̄*) x = x ×* f`. That `B_b` makes `C` the
//! Christoffel one is the paper's result. Grouping the bodies of a subtree
//! (`I^c_b = Σ I`, `B^c_b = Σ B` over subtree(b)) gives, for joint `i` of body `b` and every
//! ancestor `j` of `b`:
//!
//! ```text
//! C_ji = S_jᵀ (I^c_b Ṡ_b + B^c_b S_b)           (j = i included)
//! C_ij = (I^c_b S_b)ᵀ Ṡ_j + (B^cᵀ_b S_b)ᵀ S_j
//! ```
//!
//! In generalized coordinates `C_q = Tᵀ C_θ T` (T constant). Armature adds nothing.

use super::algebra::{Motion, force_cross_bar_matrix, mat6_apply, motion_cross_matrix};
use super::{Workspace, check_output, congruence, map_rate, prepare};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use nalgebra::DMatrix;

/// The Christoffel-consistent Coriolis matrix `C(q, q̇)`, `nv × nv`. Result also in
/// [`Data::coriolis_matrix`]. Does not allocate.
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let (q, v) = ([0.3, 1.0], [0.7, -0.4]);
/// let c = dynamics::coriolis_matrix(&model, &mut data, &q, &v).unwrap();
/// // the exam's c = (2 m2 (q2 − d) q̇1 q̇2, −m2 (q2 − d) q̇1²), m2 = 2, d = 0.25
/// let cv = c * nalgebra::DVector::from_column_slice(&v);
/// assert!((cv[0] - 2.0 * 2.0 * 0.75 * 0.7 * -0.4).abs() < 1e-12);
/// assert!((cv[1] + 2.0 * 0.75 * 0.49).abs() < 1e-12);
/// ```
pub fn coriolis_matrix<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<&'a DMatrix<f64>> {
    prepare(model, data, q, true)?;
    map_rate(model, "v", v, &mut data.theta_dot)?;
    let ws = &mut data.dynamics;
    let identity = model.coordinates.identity;
    let nb = model.n_bodies();
    let n = model.n_joints();
    for b in 1..nb {
        let i = b - 1;
        let p = model.joints[i].parent;
        let vj = ws.s[b].scaled(data.theta_dot[i]);
        let vb = if p == 0 { vj } else { ws.v[p].add(&vj) };
        ws.v[b] = vb;
        ws.sdot[b] = vb.cross(&ws.s[b]);
        let inertia = &ws.inertia[b];
        let im = inertia.matrix();
        let vx = motion_cross_matrix(&vb);
        let iv = inertia.apply(&vb);
        // v×* = −(v×)ᵀ
        ws.bc[b] = (-vx.transpose() * im - im * vx + force_cross_bar_matrix(&iv)) * 0.5;
        ws.composite6[b] = im;
    }
    let Workspace {
        s,
        sdot,
        composite6,
        bc,
        coriolis,
        m_theta,
        ..
    } = ws;
    let out = if identity { coriolis } else { m_theta };
    let d = out.as_mut_slice();
    d.iter_mut().for_each(|x| *x = 0.0);
    for b in (1..nb).rev() {
        let i = b - 1;
        let ic = composite6[b];
        let bcb = bc[b];
        let sb: Motion = s[b];
        let f1 = mat6_apply(&ic, &sdot[b]).add(&mat6_apply(&bcb, &sb));
        let f2 = mat6_apply(&ic, &sb);
        let f3 = mat6_apply(&bcb.transpose(), &sb);
        // column i, rows j (column-major: d[col·n + row])
        d[i * n + i] = sb.dot(&f1);
        let mut j = model.joints[i].parent;
        while j > 0 {
            d[i * n + (j - 1)] = s[j].dot(&f1);
            d[(j - 1) * n + i] = sdot[j].dot(&f2) + s[j].dot(&f3);
            j = model.joints[j - 1].parent;
        }
        let p = model.joints[i].parent;
        if p > 0 {
            composite6[p] += ic;
            bc[p] += bcb;
        }
    }
    if !identity {
        let Workspace {
            m_theta,
            m_tmp,
            coriolis,
            ..
        } = ws;
        congruence(model, m_theta, m_tmp, coriolis);
    }
    check_output("coriolis_matrix", ws.coriolis.as_slice())?;
    Ok(&ws.coriolis)
}
