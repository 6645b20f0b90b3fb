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
//! Written out, `B_b = [[0, −[f_l]×], [0, B_aa]]` with `f = I_b v_b` and
//! `B_aa = ½ ([ω]× I_o − I_o [ω]× − v_l hᵀ − h v_lᵀ + 2 (v_l·h) 1 − [f_a]×)` (`h = m c`), so
//! that a subtree sum is one 3-vector and one 3×3 matrix.
//!
//! In generalized coordinates `C_q = Tᵀ C_θ T` (T constant). Armature adds nothing.

use super::algebra::{Force, Motion, WorldInertia};
use super::{CoordinateWork, CoriolisWork, Workspace, check_output, congruence, map_rate, prepare};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use crate::spatial::skew;
use crate::spatial::transform::mul_mv;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The Christoffel-consistent Coriolis matrix `C(q, q̇)`, `nv × nv`. Result also in
/// [`Data::coriolis_matrix`]. Does not allocate.
///
/// `c_ij = Σ_k ½(∂b_ij/∂q_k + ∂b_ik/∂q_j − ∂b_jk/∂q_i) q̇_k` (Siciliano et al. 2009, ch. 7),
/// so that `C q̇ = c` and `Ḃ − 2C` is skew-symmetric; `C_q = Tᵀ C_θ T`.
///
/// # Errors
///
/// [`crate::Error::Dimension`] / [`crate::Error::NonFinite`] for inputs of the wrong length
/// or not finite, [`crate::NumericError::Overflow`] if the result is not finite.
///
/// # Examples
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
    data.check_model(model)?;
    prepare(model, data, q, true)?;
    map_rate(model, "v", v, &mut data.theta_dot)?;
    if model.is_euclidean() {
        coriolis_with::<true>(model, data);
    } else {
        coriolis_with::<false>(model, data);
    }
    check_output("coriolis_matrix", data.dynamics.coriolis.as_slice())?;
    Ok(&data.dynamics.coriolis)
}

/// The two passes of [`coriolis_matrix`]; `E`: every joint has one degree of freedom
/// ([`crate::model::Joint::dofs`]).
#[inline(always)]
fn coriolis_with<const E: bool>(model: &Model, data: &mut Data) {
    let ws = &mut data.dynamics;
    let identity = model.coordinates.identity;
    let nb = model.n_bodies();
    let n = model.nv_theta;
    for b in 1..nb {
        let joint = &model.joints[b - 1];
        let p = joint.parent;
        let (c0, nvj) = joint.dofs::<E>(b - 1);
        let mut vj = ws.s[c0].scaled(data.theta_dot[c0]);
        for c in c0 + 1..c0 + nvj {
            vj = vj.add_scaled(&ws.s[c], data.theta_dot[c]);
        }
        let vb = if p == 0 { vj } else { ws.v[p].add(&vj) };
        ws.v[b] = vb;
        for c in c0..c0 + nvj {
            ws.coriolis_work.sdot[c] = vb.cross(&ws.s[c]);
        }
        let inertia = ws.inertia[b];
        let f = inertia.apply(&vb);
        let cw = &mut ws.coriolis_work;
        cw.cor_fl[b] = f.lin;
        cw.cor_baa[b] = body_baa(&inertia, &vb, &f);
        cw.cor_inertia[b] = inertia;
    }
    let Workspace {
        s,
        coriolis_work:
            CoriolisWork {
                sdot,
                cor_inertia,
                cor_fl,
                cor_baa,
            },
        coriolis,
        coords: CoordinateWork { m_theta, .. },
        ..
    } = ws;
    let out = if identity { coriolis } else { m_theta };
    // every entry of a joint with its ancestors is written below; the others (neither joint
    // supports the other) are structural zeros, zero since `Data::new` and never written
    // (`coriolis` is written only here, `m_theta` only here and in the CRBA, on the same
    // pattern), so there is no zero fill
    let d = out.as_mut_slice();
    for b in (1..nb).rev() {
        let i = b - 1;
        let ic = cor_inertia[b];
        let (fl, baa) = (cor_fl[b], cor_baa[b]);
        let joint = &model.joints[i];
        let (c0, nvj) = joint.dofs::<E>(i);
        let own = c0..c0 + nvj;
        for c in own.clone() {
            let sb: Motion = s[c];
            // B^c x = (−F_l × x_a, B_aa x_a), B^cᵀ x = (0, F_l × x_l + B_aaᵀ x_a)
            let bs = Force {
                lin: -fl.cross(&sb.ang),
                ang: mul_mv(&baa, &sb.ang),
            };
            let f1 = ic.apply(&sdot[c]).add(&bs);
            let f2 = ic.apply(&sb);
            let f3 = Force {
                lin: Vector3::zeros(),
                ang: fl.cross(&sb.lin) + baa.tr_mul(&sb.ang),
            };
            // column c, rows of this joint and its ancestors (column-major: d[col·n + row])
            for r in own.clone() {
                d[c * n + r] = s[r].dot(&f1);
            }
            let mut j = joint.parent;
            while j > 0 {
                let anc = &model.joints[j - 1];
                let (a0, na) = anc.dofs::<E>(j - 1);
                for r in a0..a0 + na {
                    d[c * n + r] = s[r].dot(&f1);
                    d[r * n + c] = sdot[r].dot(&f2) + s[r].dot(&f3);
                }
                j = anc.parent;
            }
        }
        let p = model.joints[i].parent;
        if p > 0 {
            cor_inertia[p].add_assign(&ic);
            cor_fl[p] += fl;
            cor_baa[p] += baa;
        }
    }
    if !identity {
        let Workspace {
            coords: CoordinateWork { m_theta, m_tmp, .. },
            coriolis,
            ..
        } = ws;
        congruence(model, m_theta, m_tmp, coriolis);
    }
}

/// The angular block of `B_b = ½ (v ×* I − I v× + (I v) ×̄*)`, whose other blocks are
/// `[[0, −[f_l]×], [0, ·]]` with `f = I v` (so only `f_l` and this block are stored):
/// `B_aa = ½ (X + Xᵀ − v_l hᵀ − h v_lᵀ + 2 (v_l·h) 1 − [f_a]×)`, `X = [ω]× I_o`.
fn body_baa(inertia: &WorldInertia, v: &Motion, f: &Force) -> Matrix3<f64> {
    let w = &v.ang;
    let io = &inertia.io;
    let col = |k: usize| -> Vector3<f64> { w.cross(&io.column(k)) };
    let x = Matrix3::from_columns(&[col(0), col(1), col(2)]);
    let h = &inertia.h;
    let vh = v.lin * h.transpose();
    let mut baa = x + x.transpose() - vh - vh.transpose() - skew(&f.ang);
    let d = 2.0 * v.lin.dot(h);
    for k in 0..3 {
        baa[(k, k)] += d;
    }
    baa * 0.5
}
