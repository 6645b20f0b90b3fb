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

use super::algebra::fma;
use super::{CoordinateWork, CrbaWork, Workspace, check_output, congruence};
use crate::Result;
use crate::data::Data;
use crate::kinematics::fk::forward_kinematics_theta;
use crate::model::Model;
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
/// the entries of joint `i` with its subtree are one contiguous product, `B_ki = F_kᵀ S_i`
/// for `k` in subtree(i). `F_k = I^c_k S_k` is kept by rows (`ag6` read as six rows of
/// `nv_theta` numbers, `F_{c,k}` at `c·nv + k`), so that a column of B is six contiguous
/// `axpy`s over the subtree (vectorised), mirrored into its row after.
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
    let forces = ag.as_flattened_mut();
    for b in (1..nb).rev() {
        let joint = &model.joints[b - 1];
        let placement = &data.world_from_body[b];
        let mut ic = if placed {
            inertia[b].packed()
        } else {
            placed10(&body10[b], placement)
        };
        if subtree_end[b] > b + 1 {
            // the children's sum (a leaf has none)
            for (x, y) in ic.iter_mut().zip(&composite[b]) {
                *x += y;
            }
        }
        let (c0, nvj) = joint.dofs::<E>(b - 1);
        let end = dof_end[b];
        let origin = &placement.translation;
        let p = joint.parent;
        if E || nvj == 1 {
            let s6 = column6(
                joint.model.column_is_rotational(0),
                &data.joint_axis_world[c0],
                origin,
            );
            let f = inertia_times(&ic, &s6);
            for (c, x) in f.iter().enumerate() {
                forces[c * n + c0] = *x;
            }
            fill_column(dst, forces, (n, c0, end), &s6, joint.armature);
        } else {
            let axes = &data.joint_axis_world[c0..c0 + nvj];
            let block = JointBlock {
                joint,
                axes,
                origin,
                store: p > 0,
            };
            fill_joint_block(dst, forces, (n, c0, end), &ic, &block);
        }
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

/// Column and row `i` of B (column-major `dst`, `n × n`) for a 1-DoF joint:
/// `B_ri = S_i · F_r` for the velocities `r = i..end` of its subtree (`forces` by rows, see
/// [`crba_theta`]), the armature on the diagonal. The column is six `axpy`s over contiguous
/// rows (vectorised); the row is its copy, so that B is exactly symmetric.
///
/// Nothing else is written: an entry `B_ij` with neither joint in the other's subtree is a
/// structural zero of the tree, zero in every `Data` since [`Data::new`] and never written
/// (`mass_matrix` and `m_theta` are written only here), so the rows need no zero fill (as in
/// Pinocchio). On a 32-DoF tree that skips most of the `n²` stores.
#[inline(always)]
fn fill_column(
    dst: &mut [f64],
    forces: &[f64],
    (n, i, end): (usize, usize, usize),
    s6: &[f64; 6],
    armature: f64,
) {
    let row = |c: usize| &forces[c * n + i..c * n + end];
    let (f0, f1, f2, f3, f4, f5) = (row(0), row(1), row(2), row(3), row(4), row(5));
    let (head, tail) = dst.split_at_mut((i + 1) * n);
    let column = &mut head[i * n + i..i * n + end];
    let [s0, s1, s2, s3, s4, s5] = *s6;
    for ((((((x, a0), a1), a2), a3), a4), a5) in column
        .iter_mut()
        .zip(f0)
        .zip(f1)
        .zip(f2)
        .zip(f3)
        .zip(f4)
        .zip(f5)
    {
        *x = fma(s0, *a0, fma(s1, *a1, fma(s2, *a2, fma(s3, *a3, fma(s4, *a4, s5 * a5)))));
    }
    // row i right of the diagonal: B_ir = B_ri, r = i + 1..end (column r + 1 of `tail` is r)
    if let Some(below) = column.get(1..) {
        for (x, y) in tail.iter_mut().skip(i).step_by(n).zip(below) {
            *x = *y;
        }
    }
    column[0] += armature;
}

/// A multi-DoF joint for [`fill_joint_block`]: its world axes (one a velocity), its origin,
/// and whether its `F` columns are stored for its ancestors (it has a parent body).
struct JointBlock<'a> {
    joint: &'a crate::model::Joint,
    axes: &'a [Vector3<f64>],
    origin: &'a Vector3<f64>,
    store: bool,
}

/// The rows of a multi-DoF joint (velocities `c0..c0 + k`) and their columns, about the
/// joint origin `p` instead of the world origin. With the composite moved to `p`,
///
/// ```text
/// h_p = h − m p,   I_p = I_o + (m |p|² − 2 h·p) 1 + h pᵀ + p hᵀ − m p pᵀ
/// ```
///
/// (parallel axes, Featherstone 2008 §2.13), a column with axis `a` has `S = (0, a)`
/// (rotational) or `(a, 0)` at `p` and `F = I^c S` is `(a × h_p, I_p a)` or
/// `(m a, h_p × a)`; an entry is the 3-product `B_rs = a_r · τ_p,s` (rotational row) or
/// `a_r · f_s` with the moment about `p` of a descendant's world force
/// `τ_p = τ_o − p × f`. For a free-flyer that is `Sᵀ F` in 3 + 3 products instead of six
/// 6-vector ones per entry. Written to both triangles, the joint's own block from its upper
/// half (exactly symmetric); the world `F = (f, τ_p + p × f)` of its own columns is stored
/// for the ancestors.
#[inline(never)]
fn fill_joint_block(
    dst: &mut [f64],
    forces: &mut [f64],
    (n, c0, end): (usize, usize, usize),
    ic: &[f64; 10],
    block: &JointBlock<'_>,
) {
    let [m, hx, hy, hz, oxx, oyy, ozz, oxy, oxz, oyz] = *ic;
    let p = block.origin;
    let (px, py, pz) = (p.x, p.y, p.z);
    let hp = Vector3::new(hx - m * px, hy - m * py, hz - m * pz);
    let hdp = hx * px + hy * py + hz * pz;
    let d = m * (px * px + py * py + pz * pz) - 2.0 * hdp;
    let ip = nalgebra::Matrix3::new(
        oxx + d + 2.0 * hx * px - m * px * px,
        oxy + hx * py + px * hy - m * px * py,
        oxz + hx * pz + px * hz - m * px * pz,
        oxy + hx * py + px * hy - m * px * py,
        oyy + d + 2.0 * hy * py - m * py * py,
        oyz + hy * pz + py * hz - m * py * pz,
        oxz + hx * pz + px * hz - m * px * pz,
        oyz + hy * pz + py * hz - m * py * pz,
        ozz + d + 2.0 * hz * pz - m * pz * pz,
    );
    let k = block.axes.len();
    let mut rotational = [false; 6];
    // (f, τ_p) of the joint's own columns
    let mut own = [(Vector3::zeros(), Vector3::zeros()); 6];
    for (s, a) in block.axes.iter().enumerate() {
        let rot = block.joint.model.column_is_rotational(s);
        rotational[s] = rot;
        own[s] = if rot {
            (a.cross(&hp), ip * a)
        } else {
            (a * m, hp.cross(a))
        };
        if block.store {
            let (f, t) = &own[s];
            let t = t + p.cross(f);
            for (c, x) in [f.x, f.y, f.z, t.x, t.y, t.z].into_iter().enumerate() {
                forces[c * n + c0 + s] = x;
            }
        }
    }
    let entry = |r: usize, (f, t): &(Vector3<f64>, Vector3<f64>)| {
        let a = &block.axes[r];
        if rotational[r] { a.dot(t) } else { a.dot(f) }
    };
    for s in 0..k {
        for r in 0..=s {
            let x = entry(r, &own[s]);
            dst[(c0 + s) * n + c0 + r] = x;
            dst[(c0 + r) * n + c0 + s] = x;
        }
        dst[(c0 + s) * n + c0 + s] += block.joint.armature;
    }
    for col in c0 + k..end {
        let f = Vector3::new(forces[col], forces[n + col], forces[2 * n + col]);
        let t = Vector3::new(forces[3 * n + col], forces[4 * n + col], forces[5 * n + col]);
        let ft = (f, t - p.cross(&f));
        for r in 0..k {
            let x = entry(r, &ft);
            dst[col * n + c0 + r] = x;
            dst[(c0 + r) * n + col] = x;
        }
    }
}
