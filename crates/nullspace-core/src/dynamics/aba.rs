//! The articulated-body algorithm for forward dynamics (Featherstone 2008, §7.3), in world
//! coordinates (so that articulated inertias add without transforms).
//!
//! ```text
//! pass 1 (b = 1..n):  v_b = v_p + S_b θ̇_b,  c_b = v_b × S_b θ̇_b,
//!                     I^A_b = I_b,  p^A_b = v_b ×* I_b v_b
//! pass 2 (b = n..1):  U_b = I^A_b S_b,  D_b = S_bᵀ U_b + I_a,b,  u_b = τ_b − S_bᵀ p^A_b
//!                     I^a = I^A_b − U_b U_bᵀ / D_b
//!                     I^A_p += I^a,  p^A_p += p^A_b + I^a c_b + U_b u_b / D_b
//! pass 3 (b = 1..n):  a' = a_p + c_b   (a_0 = (−g, 0))
//!                     θ̈_b = (u_b − U_bᵀ a') / D_b,  a_b = a' + S_b θ̈_b
//! ```
//!
//! A joint with `k > 1` degrees of freedom (spherical, free-flyer, planar, translation) has
//! `k` columns `S` (6 × k), `U = I^A S` (6 × k) and a `k × k` block `D`; with its Cholesky
//! factor `D = L Lᵀ`, `W = U L⁻ᵀ` and `y = L⁻¹ u` the passes read (Featherstone 2008, §7.3,
//! eq. 7.42–7.46 for multi-DoF joints)
//!
//! ```text
//! pass 2:  I^a = I^A_b − W Wᵀ,   p^A_p += p^A_b + I^a c_b + W y
//! pass 3:  θ̈_b = L⁻ᵀ (y − Wᵀ a'),  a_b = a' + S θ̈_b
//! ```
//!
//! In a model with multi-DoF joints only those take the block form; every 1-DoF joint keeps
//! the scalar passes above (one column, `1 / D` instead of a `1 × 1` factor `√D`).
//!
//! With a non-identity coordinate map the recursion does not apply (q̈ is not θ̈ joint by
//! joint): `q̈ = B_q⁻¹ (τ − n_q)` is solved with the Cholesky factor of `B_q` instead.

use super::algebra::{Force, Motion, WorldInertia, mat6_apply};
use super::{
    Workspace, check_output, factor_mass_matrix, map_force, map_rate, pivot_ok, prepare,
    singular_joint,
};
use crate::Result;
use crate::data::Data;
use crate::error::check_vector;
use crate::model::Model;
use nalgebra::{Matrix6, Vector3};

/// Forward dynamics `q̈ = B(q)⁻¹ (τ − c(q, q̇) − g(q))` (armature included, no friction: see
/// [`forward_dynamics_with_friction`]). Result also in [`Data::ddq`]. Does not allocate.
///
/// The three passes are in the module docs above (Featherstone 2008, §7.3); with a
/// non-identity coordinate map `q̈ = B_q⁻¹ (τ − n_q)` by Cholesky.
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
/// let model = builtin::load("ur5").unwrap();
/// let mut data = Data::new(&model);
/// let (q, v, a) = ([0.1, -0.5, 0.8, 0.0, 0.3, 0.0], [0.2; 6], [0.5; 6]);
/// let tau = dynamics::rnea(&model, &mut data, &q, &v, &a).unwrap().to_vec();
/// let qdd = dynamics::aba(&model, &mut data, &q, &v, &tau).unwrap();
/// assert!(qdd.iter().all(|x| (x - 0.5).abs() < 1e-9));
/// ```
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'a [f64]> {
    data.check_model(model)?;
    check_vector("tau", tau, model.nv())?;
    if model.coordinates.identity {
        prepare(model, data, q, true)?;
        map_rate(model, "v", v, &mut data.theta_dot)?;
        if model.is_euclidean() {
            aba_theta(model, data, tau)?;
        } else {
            aba_blocks(model, data, tau)?;
        }
    } else {
        solve_with_cholesky(model, data, q, v, tau)?;
    }
    check_output("aba", &data.dynamics.ddq)?;
    Ok(&data.dynamics.ddq)
}

/// Forward dynamics with viscous friction: `B q̈ + n = τ − τ_f`, `τ_f` from
/// [`super::friction_torque`]. Result also in [`Data::ddq`]. Does not allocate.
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
/// let mut description = builtin::description("planar3r").unwrap().description;
/// description.joints[1].damping = Some(4.0.into());
/// let model = description.build().unwrap();
/// let mut data = Data::new(&model);
/// let (q, v, tau) = ([0.1, 0.5, -0.3], [1.0, 2.0, -1.0], [0.5, 0.0, 0.2]);
/// let qdd = dynamics::forward_dynamics_with_friction(&model, &mut data, &q, &v, &tau).unwrap().to_vec();
/// // the same as ABA with the friction torque τ_f = (0, 4 · 2, 0) taken off τ
/// let plain = dynamics::aba(&model, &mut data, &q, &v, &[0.5, -8.0, 0.2]).unwrap();
/// assert!(qdd.iter().zip(plain).all(|(a, b)| (a - b).abs() < 1e-12));
/// ```
pub fn forward_dynamics_with_friction<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'a [f64]> {
    data.check_model(model)?;
    check_vector("tau", tau, model.nv())?;
    super::friction_torque(model, data, v)?;
    let mut net = std::mem::take(&mut data.dynamics.q_scratch);
    for ((n, t), f) in net.iter_mut().zip(tau).zip(&data.dynamics.friction) {
        *n = t - f;
    }
    let r = aba(model, data, q, v, &net).map(|_| ());
    data.dynamics.q_scratch = net;
    r?;
    Ok(&data.dynamics.ddq)
}

/// `q̈ = B_q⁻¹ (τ − n_q)` by Cholesky (non-identity coordinate maps).
fn solve_with_cholesky(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<()> {
    prepare(model, data, q, true)?;
    map_rate(model, "v", v, &mut data.theta_dot)?;
    super::rnea::rnea_theta(model, data, true, false);
    {
        let ws = &mut data.dynamics;
        map_force(model, &ws.tau_theta, &mut ws.nle);
    }
    super::crba::mass_matrix_q_placed(model, data);
    let ws = &mut data.dynamics;
    factor_mass_matrix(model, ws)?;
    for ((x, t), n) in ws.ddq.iter_mut().zip(tau).zip(&ws.nle) {
        *x = t - n;
    }
    super::cholesky_solve(&ws.coords.chol, &mut ws.ddq);
    Ok(())
}

/// The 6×6 world inertia as an articulated-inertia seed.
#[inline(always)]
pub(super) fn seed(i: &WorldInertia) -> Matrix6<f64> {
    i.matrix()
}

/// `m ← m − u uᵀ / d` (symmetric rank-one update), as `m − (u/d) uᵀ`.
#[inline(always)]
pub(super) fn rank_one_down(m: &mut Matrix6<f64>, u: &[f64; 6], d_inv: f64) {
    let s = m.as_mut_slice();
    for c in 0..6 {
        let k = u[c] * d_inv;
        for r in 0..6 {
            s[6 * c + r] -= u[r] * k;
        }
    }
}

/// ABA in θ (identity map) after [`prepare`] and the velocity map.
fn aba_theta(model: &Model, data: &mut Data, tau: &[f64]) -> Result<()> {
    let ws = &mut data.dynamics;
    let nb = model.n_bodies();
    for b in 1..nb {
        let i = b - 1;
        let p = model.joints[i].parent;
        let vj = ws.s[i].scaled(data.theta_dot[i]);
        let v = if p == 0 { vj } else { ws.v[p].add(&vj) };
        ws.v[b] = v;
        ws.aba.bias[b] = v.cross(&vj);
        let inertia = &ws.inertia[b];
        ws.aba.articulated[b] = seed(inertia);
        ws.f[b] = v.cross_force(&inertia.apply(&v));
    }
    for b in (1..nb).rev() {
        scalar_backward(model, ws, b, b - 1, tau[b - 1])?;
    }
    let a0 = Motion {
        lin: -model.gravity,
        ang: Vector3::zeros(),
    };
    for b in 1..nb {
        let p = model.joints[b - 1].parent;
        let ap = if p == 0 { a0 } else { ws.a[p] };
        scalar_forward(ws, b, b - 1, &ap);
    }
    Ok(())
}

/// Pass 2 of the module docs for body `b` on a 1-DoF joint (velocity column `c`, torque
/// `tau_c`): `U_b`, `D_b⁻¹` and `u_b` into the work, `I^a` and the bias force onto the parent.
#[inline(always)]
fn scalar_backward(
    model: &Model,
    ws: &mut Workspace,
    b: usize,
    c: usize,
    tau_c: f64,
) -> Result<()> {
    let joint = &model.joints[b - 1];
    let s = ws.s[c];
    let ia = &ws.aba.articulated[b];
    let u = mat6_apply(ia, &s);
    let d = s.dot(&u) + joint.armature;
    if !pivot_ok(d, ia[(0, 0)] + ia[(3, 3)] + ia[(4, 4)] + ia[(5, 5)]) {
        return Err(singular_joint(model, b, d));
    }
    let d_inv = 1.0 / d;
    let us = tau_c - s.dot(&ws.f[b]);
    ws.aba.u[b] = u;
    ws.aba.d_inv[b] = d_inv;
    ws.aba.u_scalar[b] = us;
    let p = joint.parent;
    if p > 0 {
        let mut ia = ws.aba.articulated[b];
        let u6: [f64; 6] = u.to6().into();
        rank_one_down(&mut ia, &u6, d_inv);
        let c = ws.aba.bias[b];
        let pa = ws.f[b].add(&mat6_apply(&ia, &c)).add_scaled(&u, us * d_inv);
        ws.aba.articulated[p] += ia;
        ws.f[p] = ws.f[p].add(&pa);
    }
    Ok(())
}

/// Pass 3 of the module docs for body `b` on a 1-DoF joint (velocity column `c`), from the
/// parent's acceleration `ap`: `θ̈_c` into `ddq`, `a_b`.
#[inline(always)]
fn scalar_forward(ws: &mut Workspace, b: usize, c: usize, ap: &Motion) {
    let a1 = ap.add(&ws.aba.bias[b]);
    let qdd = (ws.aba.u_scalar[b] - a1.dot(&ws.aba.u[b])) * ws.aba.d_inv[b];
    ws.ddq[c] = qdd;
    ws.a[b] = a1.add_scaled(&ws.s[c], qdd);
}

/// The lower Cholesky factor `l` of a joint's block `D = Sᵀ U + I_a` (`s`, `u`: its `k`
/// columns `S` and `U = I^A S`), and `W = U L⁻ᵀ` into `w`. `Err(pivot)` for a pivot that
/// is not positive (relative to `scale`).
#[inline(always)]
pub(super) fn block_factor(
    s: &[Motion],
    u: &[Force],
    (armature, scale): (f64, f64),
    l: &mut [[f64; 6]; 6],
    w: &mut [Force],
) -> std::result::Result<(), f64> {
    for (r, sr) in s.iter().enumerate() {
        for c in 0..=r {
            let mut x = sr.dot(&u[c]);
            for m in 0..c {
                x -= l[r][m] * l[c][m];
            }
            if r == c {
                x += armature;
                if !pivot_ok(x, scale) {
                    return Err(x);
                }
                l[r][r] = x.sqrt();
            } else {
                l[r][c] = x / l[c][c];
            }
        }
        // W Lᵀ = U, column r: (U_r − Σ_{m<r} W_m L_rm) / L_rr
        let mut wr = u[r];
        for m in 0..r {
            wr = wr.add_scaled(&w[m], -l[r][m]);
        }
        w[r] = Force::zero().add_scaled(&wr, 1.0 / l[r][r]);
    }
    Ok(())
}

/// `x ← L⁻ᵀ x` for the lower factor `l` of a `k × k` block (`k = x.len()`).
#[inline(always)]
pub(crate) fn back_substitute(l: &[[f64; 6]; 6], x: &mut [f64]) {
    for j in (0..x.len()).rev() {
        let mut t = x[j];
        for m in j + 1..x.len() {
            t -= l[m][j] * x[m];
        }
        x[j] = t / l[j][j];
    }
}

/// Solves `L y = x` in place for the joint block's factor `L` (the leading `x.len()` rows
/// of `l`): `y_j = (x_j − Σ_{m<j} l_jm y_m) / l_jj`.
#[inline(always)]
pub(crate) fn forward_substitute(l: &[[f64; 6]; 6], x: &mut [f64]) {
    for j in 0..x.len() {
        let mut t = x[j];
        for m in 0..j {
            t -= l[j][m] * x[m];
        }
        x[j] = t / l[j][j];
    }
}

/// ABA with multi-DoF joints (identity map, after [`prepare`] and the velocity map): the
/// block form of the module docs, joint by joint with `k = nv` columns.
fn aba_blocks(model: &Model, data: &mut Data, tau: &[f64]) -> Result<()> {
    let ws = &mut data.dynamics;
    let nb = model.n_bodies();
    for b in 1..nb {
        let joint = &model.joints[b - 1];
        let (c0, k) = (joint.idx_v, joint.model.nv());
        let vj = if k == 1 {
            ws.s[c0].scaled(data.theta_dot[c0])
        } else {
            let mut vj = Motion::zero();
            for c in c0..c0 + k {
                vj = vj.add_scaled(&ws.s[c], data.theta_dot[c]);
            }
            vj
        };
        let p = joint.parent;
        let v = if p == 0 { vj } else { ws.v[p].add(&vj) };
        ws.v[b] = v;
        ws.aba.bias[b] = v.cross(&vj);
        let inertia = &ws.inertia[b];
        ws.aba.articulated[b] = seed(inertia);
        ws.f[b] = v.cross_force(&inertia.apply(&v));
    }
    for b in (1..nb).rev() {
        let joint = &model.joints[b - 1];
        let (c0, k) = (joint.idx_v, joint.model.nv());
        if k == 1 {
            // the scalar (one-column) path of the fixed-base kernel
            scalar_backward(model, ws, b, c0, tau[c0])?;
            continue;
        }
        let cols = c0..c0 + k;
        let mut ia = ws.aba.articulated[b];
        let mut u = [Force::zero(); 6];
        for (uj, sj) in u.iter_mut().zip(&ws.s[cols.clone()]) {
            *uj = mat6_apply(&ia, sj);
        }
        let scale = ia[(0, 0)] + ia[(3, 3)] + ia[(4, 4)] + ia[(5, 5)];
        let l = &mut ws.aba.chol[b];
        block_factor(
            &ws.s[cols.clone()],
            &u[..k],
            (joint.armature, scale),
            l,
            &mut ws.aba.w[cols.clone()],
        )
        .map_err(|d| singular_joint(model, b, d))?;
        // y = L⁻¹ (τ − Sᵀ p^A)
        let y = &mut ws.aba.y[cols.clone()];
        for ((yj, sj), tj) in y
            .iter_mut()
            .zip(&ws.s[cols.clone()])
            .zip(&tau[cols.clone()])
        {
            *yj = tj - sj.dot(&ws.f[b]);
        }
        forward_substitute(l, y);
        let p = joint.parent;
        if p > 0 {
            let mut pa = ws.f[b];
            for c in cols {
                let w = &ws.aba.w[c];
                rank_one_down(&mut ia, &w.to6().into(), 1.0);
                pa = pa.add_scaled(w, ws.aba.y[c]);
            }
            let pa = pa.add(&mat6_apply(&ia, &ws.aba.bias[b]));
            ws.aba.articulated[p] += ia;
            ws.f[p] = ws.f[p].add(&pa);
        }
    }
    let a0 = Motion {
        lin: -model.gravity,
        ang: Vector3::zeros(),
    };
    for b in 1..nb {
        let joint = &model.joints[b - 1];
        let (c0, k) = (joint.idx_v, joint.model.nv());
        let p = joint.parent;
        let ap = if p == 0 { a0 } else { ws.a[p] };
        if k == 1 {
            scalar_forward(ws, b, c0, &ap);
            continue;
        }
        let a1 = ap.add(&ws.aba.bias[b]);
        let x = &mut ws.ddq[c0..c0 + k];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj = ws.aba.y[c0 + j] - a1.dot(&ws.aba.w[c0 + j]);
        }
        back_substitute(&ws.aba.chol[b], x);
        let mut a = a1;
        for (j, xj) in x.iter().enumerate() {
            a = a.add_scaled(&ws.s[c0 + j], *xj);
        }
        ws.a[b] = a;
    }
    Ok(())
}
