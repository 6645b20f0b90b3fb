//! The composite-rigid-body algorithm for the joint-space inertia matrix (Featherstone 2008,
//! §6.2; Pinocchio's `crba`, WORLD convention).
//!
//! ```text
//! I^c_b = I_b + Σ_{children k} I^c_k              (world frame: a plain sum)
//! F_b   = I^c_b S_b
//! B_bb  = S_bᵀ F_b + I_a,b,    B_jb = B_bj = S_jᵀ F_b   for every ancestor j of b
//! ```
//!
//! Both triangles are filled (Pinocchio's `crba` fills the upper one only), each entry
//! computed once and stored twice, so that B is exactly symmetric. A joint with several
//! velocities is one `F` per velocity (its own block from one triangle); a free-flyer at the
//! root takes a closed form about its origin instead ([`free_flyer_rows`]): its own 6×6
//! block is the composite inertia seen from the base, and its rows against a descendant's
//! `F = (f, τ)` are `Aᵀ f` and `Aᵀ (τ − p × f)` (body axes `A`, origin `p`). In generalized
//! coordinates `B_q = Tᵀ B_θ T`.

use super::algebra::fma;
use super::{CoordinateWork, CrbaWork, Workspace, check_output, congruence};
use crate::Result;
use crate::data::Data;
use crate::kinematics::fk::forward_kinematics_theta;
use crate::model::{JointModel, Model};
use crate::spatial::packed::{inertia_times, placed10};
use nalgebra::{DMatrix, Vector3};

/// The joint-space inertia matrix `B(q)` (symmetric, positive semi-definite, armature
/// included), `nv × nv`. Result also in [`Data::mass_matrix`]. Does not allocate.
///
/// Composite rigid bodies (Featherstone 2008, §6.2): `I^c_b = I_b + Σ_children I^c_k`,
/// `B_ij = S_iᵀ I^c_i S_j` for j in the support of i, then `B_q = Tᵀ B_θ T`.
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
/// let b = dynamics::crba(&model, &mut data, &[0.3, 1.0]).unwrap();
/// // the exam's B = diag(I1 + I2 + m2 (q2 − d)², m2) with I1 = 0.5, I2 = 0.2, m2 = 2, d = 0.25
/// assert!((b[(0, 0)] - (0.7 + 2.0 * 0.75f64.powi(2))).abs() < 1e-12);
/// assert!((b[(1, 1)] - 2.0).abs() < 1e-12 && b[(0, 1)].abs() < 1e-12);
/// ```
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a DMatrix<f64>> {
    data.check_model(model)?;
    model.check_configuration(q)?;
    model.map_positions(q, &mut data.theta);
    forward_kinematics_theta(model, data);
    mass_matrix_q(model, data);
    let ws = &data.dynamics;
    // |b_ij| ≤ √(b_ii b_jj): a finite diagonal bounds every entry
    let n = ws.mass_matrix.nrows();
    check_output("crba", ws.mass_matrix.as_slice().iter().step_by(n + 1))?;
    Ok(&ws.mass_matrix)
}

/// `B_q` into `mass_matrix` after forward kinematics: directly with the identity map, else
/// `Tᵀ B_θ T`.
#[inline]
pub(super) fn mass_matrix_q(model: &Model, data: &mut Data) {
    mass_matrix_q_with(model, data, false);
}

/// [`mass_matrix_q`] when `prepare` has already placed every body's inertia in the world
/// (the fused B + n, ABA's Cholesky path): CRBA reads those instead of placing them again.
#[inline]
pub(super) fn mass_matrix_q_placed(model: &Model, data: &mut Data) {
    mass_matrix_q_with(model, data, true);
}

#[inline]
fn mass_matrix_q_with(model: &Model, data: &mut Data, placed: bool) {
    if model.coordinates.identity {
        crba_theta(model, data, true, placed);
    } else {
        crba_theta(model, data, false, placed);
        let Workspace {
            coords: CoordinateWork { m_theta, m_tmp, .. },
            mass_matrix,
            ..
        } = &mut data.dynamics;
        congruence(model, m_theta, m_tmp, mass_matrix);
    }
}

/// CRBA in θ after forward kinematics; writes `mass_matrix` (identity map) or `m_theta`.
///
/// One backward pass, in scalars (`[m, h, I_o]` packed in ten numbers): each body's world
/// inertia and joint axis are formed where they are used,
/// `I^c_b = I_b + (the children's sum, accumulated in `composite10`)`. As Pinocchio does,
/// the entries of joint velocity `i` with its subtree are one contiguous product,
/// `B_ki = F_kᵀ S_i` for `k ≥ i` in subtree(i) (`F_k = I^c_k S_k`, kept in `ag6`), written
/// to both triangles ([`fill_column`]). A multi-DoF joint is one such column per velocity,
/// each from its own velocity on, so that its own block is computed once per pair.
#[inline]
pub(super) fn crba_theta(model: &Model, data: &mut Data, into_result: bool, placed: bool) {
    if model.is_euclidean() {
        crba_with::<true>(model, data, into_result, placed);
    } else {
        crba_with::<false>(model, data, into_result, placed);
    }
}

/// [`crba_theta`]; `E`: every joint has one degree of freedom
/// ([`crate::model::Joint::dofs`]).
#[inline(always)]
fn crba_with<const E: bool>(model: &Model, data: &mut Data, into_result: bool, placed: bool) {
    let Workspace {
        inertia,
        crba:
            CrbaWork {
                composite10: composite,
                ag6: ag,
                body10,
            },
        mass_matrix,
        coords: CoordinateWork { m_theta, .. },
        subtree_end,
        dof_end,
        last_child,
        ..
    } = &mut data.dynamics;
    let out = if into_result { mass_matrix } else { m_theta };
    let n = model.nv_theta;
    let nb = model.n_bodies();
    let dst = out.as_mut_slice();
    for b in (1..nb).rev() {
        let joint = &model.joints[b - 1];
        let placement = &data.world_from_body[b];
        let (c0, nvj) = joint.dofs::<E>(b - 1);
        let end = dof_end[b];
        let origin = &placement.translation;
        // a root free-flyer takes its own body in its frame, not placed in the world
        let free_root =
            !(E || nvj == 1) && joint.parent == 0 && matches!(joint.model, JointModel::FreeFlyer);
        let local = (free_root && !placed).then_some(&body10[b]);
        let mut ic = if placed {
            inertia[b].packed()
        } else if local.is_some() {
            [0.0; 10]
        } else {
            placed10::<E>(&body10[b], placement)
        };
        if subtree_end[b] > b + 1 {
            // the children's sum (a leaf has none)
            for (x, y) in ic.iter_mut().zip(&composite[b]) {
                *x += y;
            }
        }
        if E || nvj == 1 {
            let s6 = column6(
                joint.model.column_is_rotational(0),
                &data.joint_axis_world[c0],
                origin,
            );
            ag[c0] = inertia_times(&ic, &s6);
            fill_row(dst, (n, c0), &s6, &ag[c0..end], joint.armature);
        } else if free_root {
            // a root free-flyer: no ancestor needs its `F`
            let axes = &data.joint_axis_world[c0..c0 + 3];
            free_flyer_rows(
                dst,
                &ag[c0 + 6..end],
                (n, c0),
                (&ic, local),
                axes,
                origin,
                joint.armature,
            );
        } else {
            multi_dof_columns(
                dst,
                ag,
                (n, c0, end),
                &ic,
                joint,
                &data.joint_axis_world,
                origin,
            );
        }
        let p = joint.parent;
        if p > 0 {
            // the first child seen (the last in depth-first order) starts the sum
            if last_child[b] {
                composite[p] = ic;
            } else {
                for (x, y) in composite[p].iter_mut().zip(&ic) {
                    *x += y;
                }
            }
        }
    }
}

/// The columns `c0..c0 + k` of a joint with `k > 1` velocities: every `F = I^c S` first (its
/// own block needs them all), then column `c0 + r` from its own velocity on.
#[inline(never)]
fn multi_dof_columns(
    dst: &mut [f64],
    ag: &mut [[f64; 6]],
    (n, c0, end): (usize, usize, usize),
    ic: &[f64; 10],
    joint: &crate::model::Joint,
    axes: &[Vector3<f64>],
    origin: &Vector3<f64>,
) {
    let mut s6s = [[0.0; 6]; 6];
    let nvj = joint.model.nv().min(6);
    for (k, s6) in s6s.iter_mut().enumerate().take(nvj) {
        let rotational = joint.model.column_is_rotational(k);
        *s6 = column6(rotational, &axes[c0 + k], origin);
        ag[c0 + k] = inertia_times(ic, s6);
    }
    for (k, s6) in s6s.iter().enumerate().take(nvj) {
        let r = c0 + k;
        fill_row(dst, (n, r), s6, &ag[r..end], joint.armature);
    }
}

/// The world motion-subspace column `[p × a; a]` (rotational) or `[a; 0]` of the axis `a`
/// at the joint origin `p`.
#[inline(always)]
fn column6(rotational: bool, a: &Vector3<f64>, p: &Vector3<f64>) -> [f64; 6] {
    let (ax, ay, az) = (a.x, a.y, a.z);
    if rotational {
        [
            p.y * az - p.z * ay,
            p.z * ax - p.x * az,
            p.x * ay - p.y * ax,
            ax,
            ay,
            az,
        ]
    } else {
        [ax, ay, az, 0.0, 0.0, 0.0]
    }
}

/// `s · f` for 6-vectors.
#[inline(always)]
fn dot6(s: &[f64; 6], f: &[f64; 6]) -> f64 {
    fma(
        s[0],
        f[0],
        fma(
            s[1],
            f[1],
            fma(s[2], f[2], fma(s[3], f[3], fma(s[4], f[4], s[5] * f[5]))),
        ),
    )
}

/// Row and column `i` of B (column-major `dst`, `n × n`): `S_i · F_r` for the velocities
/// `r = i..i + forces.len()` of the subtree (`forces = ag[i..end]`), both triangles at once
/// (exactly symmetric), the armature on the diagonal.
///
/// Nothing else is written: an entry `B_ij` with neither joint in the other's subtree is a
/// structural zero of the tree, zero in every `Data` since [`Data::new`] and never written
/// (`mass_matrix` and `m_theta` are written only here), so the rows need no zero fill (as in
/// Pinocchio). On a 32-DoF tree that skips most of the `n²` stores.
#[inline(always)]
fn fill_row(
    dst: &mut [f64],
    (n, i): (usize, usize),
    s6: &[f64; 6],
    forces: &[[f64; 6]],
    armature: f64,
) {
    for (r, fk) in (i..).zip(forces) {
        let x = dot6(s6, fk);
        dst[i * n + r] = x;
        dst[r * n + i] = x;
    }
    dst[i * n + i] += armature;
}

/// The six rows of a free-flyer (velocities `c0..c0 + 6`; world columns `S_k = (a_k, 0)`,
/// `(p × a_k, a_k)` with `A = (a_0 a_1 a_2)` the body axes, `p` the body origin) and their
/// columns. Its own block is the composite seen from the body (Featherstone 2008, §2.13):
/// with `u = h − m p / 2`,
///
/// ```text
/// h_p = h − m p,   I_p = I_o − 2 (u·p) 1 + u pᵀ + p uᵀ      (the composite about p)
/// B_own = [ m 1       [Aᵀh_p]×ᵀ ]
///         [ [Aᵀh_p]×  Aᵀ I_p A  ]
/// ```
///
/// (`AᵀA = 1`), and for a column `F = (f, τ)` of a descendant `S_kᵀ F` is `a_k · f` and
/// `a_k · (τ − p × f)`, the moment about `p`: 3-products and one shift per column instead
/// of six 6-products. With `local` (the body's own constants `[m, l, I_c]`), `ic` is the
/// children's composite only and the body enters in its own frame,
/// `(m, m l, I_c + m (|l|² 1 − l lᵀ))` added to the block: its world placement, rotated back
/// here, is never formed.
#[inline(never)]
fn free_flyer_rows(
    dst: &mut [f64],
    descendants: &[[f64; 6]],
    (n, c0): (usize, usize),
    (ic, local): (&[f64; 10], Option<&[f64; 10]>),
    axes: &[Vector3<f64>],
    p: &Vector3<f64>,
    armature: f64,
) {
    let [m, hx, hy, hz, oxx, oyy, ozz, oxy, oxz, oyz] = *ic;
    let h = Vector3::new(hx, hy, hz);
    let u = h - p * (0.5 * m);
    let up = u.dot(p);
    let ip = nalgebra::Matrix3::new(
        oxx + 2.0 * (u.x * p.x - up),
        oxy + u.x * p.y + p.x * u.y,
        oxz + u.x * p.z + p.x * u.z,
        oxy + u.x * p.y + p.x * u.y,
        oyy + 2.0 * (u.y * p.y - up),
        oyz + u.y * p.z + p.y * u.z,
        oxz + u.x * p.z + p.x * u.z,
        oyz + u.y * p.z + p.y * u.z,
        ozz + 2.0 * (u.z * p.z - up),
    );
    let a = [axes[0], axes[1], axes[2]];
    let hp = h - p * m;
    let mut hb = Vector3::new(a[0].dot(&hp), a[1].dot(&hp), a[2].dot(&hp));
    let ia = [ip * a[0], ip * a[1], ip * a[2]];
    // the rotational block's upper triangle, then the own block column by column
    let (mut j00, mut j01, mut j02) = (a[0].dot(&ia[0]), a[0].dot(&ia[1]), a[0].dot(&ia[2]));
    let (mut j11, mut j12, mut j22) = (a[1].dot(&ia[1]), a[1].dot(&ia[2]), a[2].dot(&ia[2]));
    let mut d = m + armature;
    if let Some(&[ml, lx, ly, lz, ixx, iyy, izz, ixy, ixz, iyz]) = local {
        // the body itself about its origin in its frame: m l, I_c + m (|l|² 1 − l lᵀ)
        let ll = lx * lx + ly * ly + lz * lz;
        d += ml;
        hb += Vector3::new(lx, ly, lz) * ml;
        j00 += ixx + ml * (ll - lx * lx);
        j11 += iyy + ml * (ll - ly * ly);
        j22 += izz + ml * (ll - lz * lz);
        j01 += ixy - ml * lx * ly;
        j02 += ixz - ml * lx * lz;
        j12 += iyz - ml * ly * lz;
    }
    let (x, y, z) = (hb.x, hb.y, hb.z);
    let own = [
        [d, 0.0, 0.0, 0.0, z, -y],
        [0.0, d, 0.0, -z, 0.0, x],
        [0.0, 0.0, d, y, -x, 0.0],
        [0.0, -z, y, j00 + armature, j01, j02],
        [z, 0.0, -x, j01, j11 + armature, j12],
        [-y, x, 0.0, j02, j12, j22 + armature],
    ];
    for (s, column) in own.iter().enumerate() {
        let at = (c0 + s) * n + c0;
        if let Some(out) = dst.get_mut(at..at + 6) {
            out.copy_from_slice(column);
        }
    }
    for (k, f) in (c0 + 6..).zip(descendants) {
        let lin = Vector3::new(f[0], f[1], f[2]);
        let moment = Vector3::new(f[3], f[4], f[5]) - p.cross(&lin);
        let x = [
            a[0].dot(&lin),
            a[1].dot(&lin),
            a[2].dot(&lin),
            a[0].dot(&moment),
            a[1].dot(&moment),
            a[2].dot(&moment),
        ];
        if let Some(column) = dst.get_mut(k * n + c0..k * n + c0 + 6) {
            column.copy_from_slice(&x);
        }
        for (r, v) in x.iter().enumerate() {
            dst[(c0 + r) * n + k] = *v;
        }
    }
}
