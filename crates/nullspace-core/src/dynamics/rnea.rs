//! Recursive Newton–Euler inverse dynamics (Featherstone 2008, §5.3, in world coordinates),
//! the nonlinear effects, gravity and viscous friction.
//!
//! ```text
//! forward, body b with parent p (v_0 = 0, a_0 = (−g, 0)):
//!   v_b = v_p + S_b θ̇_b
//!   a_b = a_p + S_b θ̈_b + v_b × S_b θ̇_b
//!   f_b = I_b a_b + v_b ×* I_b v_b
//! backward:
//!   τ_b = S_bᵀ f_b + I_a,b θ̈_b,     f_p += f_b
//! ```
//!
//! `S_b` is the joint's motion subspace in the world, `I_b` the body's world inertia and
//! `I_a` the armature. `nle` is `rnea(q, q̇, 0)`, gravity `rnea(q, 0, 0)`, for which the
//! forward pass is trivial (`a_b = −g`, `f_b = (−m_b g, −h_b × g)` with `h_b = m_b c_b`).
//!
//! The world inertia `I_b` is never formed (`R I_c Rᵀ` and the parallel-axis terms would
//! cost more than the two products with it). With `c` the world centre of mass, `R` the
//! body's rotation, `m`, `I_c` its constant mass and rotational inertia about the centre of
//! mass in its own axes, `v_b = (v, ω)` and `a_b = (a, α)`, the force is the Newton–Euler
//! equations of the body about its centre of mass moved to the world origin
//! (Featherstone 2008, §2.13–2.15; Siciliano et al. 2009, §7.5):
//!
//! ```text
//! v_c = v + ω × c,   N = m (a + α × c + ω × v_c)
//! ω' = Rᵀ ω,  α' = Rᵀ α,   f_b = (N, c × N + R (I_c α' + ω' × I_c ω'))
//! ```
//!
//! (`I_b a_b = (m a_c, c × m a_c + R I_c Rᵀ α)` with `a_c = a + α × c`, and by the Jacobi
//! identity `v_b ×* I_b v_b = (ω × m v_c, c × (ω × m v_c) + ω × R I_c Rᵀ ω)`.)

use super::algebra::{Force, Motion, fma};
use super::{check_output, map_force, map_rate, prepare_kinematics};
use crate::Result;
use crate::data::Data;
use crate::model::Model;
use crate::spatial::Transform;
use crate::spatial::motion::dot3 as dot;
use nalgebra::Vector3;

/// Inverse dynamics `τ = B(q) q̈ + c(q, q̇) + g(q)` (armature included, friction not: see
/// [`friction_torque`]). Result also in [`Data::tau`]. Does not allocate.
///
/// The recursion is in the module docs of [`crate::dynamics`] (Featherstone 2008, §5.3).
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
/// let model = builtin::load("ur5").unwrap();
/// let mut data = Data::new(&model);
/// let q = [0.1, -0.5, 0.8, 0.0, 0.3, 0.0];
/// let tau = dynamics::rnea(&model, &mut data, &q, &[0.0; 6], &[0.0; 6]).unwrap().to_vec();
/// let g = dynamics::gravity_torque(&model, &mut data, &q).unwrap();
/// assert!(tau.iter().zip(g).all(|(a, b)| (a - b).abs() < 1e-12));
/// ```
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'a [f64]> {
    data.check_model(model)?;
    prepare_kinematics(model, data, q)?;
    map_rate(model, "v", v, &mut data.theta_dot)?;
    map_rate(model, "a", a, &mut data.dynamics.theta_ddot)?;
    rnea_theta(model, data, true, true);
    let ws = &mut data.dynamics;
    map_force(model, &ws.tau_theta, &mut ws.tau);
    check_output("rnea", &ws.tau)?;
    Ok(&ws.tau)
}

/// Nonlinear effects `n(q, q̇) = c(q, q̇) + g(q)` = `rnea(q, q̇, 0)`. Result also in
/// [`Data::nonlinear_effects`]. Does not allocate.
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
/// let n = dynamics::nonlinear_effects(&model, &mut data, &[0.3, 1.0], &[0.7, -0.4]).unwrap();
/// // the exam's c = (2 m2 (q2 − d) q̇1 q̇2, −m2 (q2 − d) q̇1²), g = 0 (horizontal plane)
/// assert!((n[0] - 2.0 * 2.0 * 0.75 * 0.7 * -0.4).abs() < 1e-12);
/// assert!((n[1] + 2.0 * 0.75 * 0.49).abs() < 1e-12);
/// ```
pub fn nonlinear_effects<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<&'a [f64]> {
    data.check_model(model)?;
    prepare_kinematics(model, data, q)?;
    map_rate(model, "v", v, &mut data.theta_dot)?;
    rnea_theta(model, data, true, false);
    let ws = &mut data.dynamics;
    map_force(model, &ws.tau_theta, &mut ws.nle);
    check_output("nle", &ws.nle)?;
    Ok(&ws.nle)
}

/// Generalized gravity `g(q) = ∂U/∂q` = `rnea(q, 0, 0)`. Result also in
/// [`Data::gravity_torque`]. Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] / [`crate::Error::NonFinite`] for a `q` of the wrong length or
/// not finite.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// // the exam's 3R arm in a vertical plane, stretched horizontally: g_i = 9.81 Σ_{k≥i} m_k x_k
/// let model = builtin::description("planar3r").unwrap().description.gravity([0.0, -9.81, 0.0]).build().unwrap();
/// let mut data = Data::new(&model);
/// let g = dynamics::gravity_torque(&model, &mut data, &[0.0; 3]).unwrap().to_vec();
/// let u = |q: &[f64]| dynamics::potential_energy(&model, &mut Data::new(&model), q).unwrap();
/// let h = 1e-6; // g = ∂U/∂q
/// assert!((g[0] - (u(&[h, 0.0, 0.0]) - u(&[-h, 0.0, 0.0])) / (2.0 * h)).abs() < 1e-6);
/// assert!(g[0] > g[1] && g[1] > g[2] && g[2] > 0.0);
/// ```
pub fn gravity_torque<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a [f64]> {
    data.check_model(model)?;
    prepare_kinematics(model, data, q)?;
    gravity_theta(model, data);
    let ws = &mut data.dynamics;
    map_force(model, &ws.tau_theta, &mut ws.gravity);
    check_output("gravity", &ws.gravity)?;
    Ok(&ws.gravity)
}

/// Viscous friction `τ_f = Tᵀ (d ⊙ θ̇)`, `d` the joints' damping ([`crate::model::Joint::damping`],
/// URDF `<dynamics damping>`). The dissipated power is `q̇ᵀ τ_f ≥ 0`. Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] / [`crate::Error::NonFinite`] for a `v` of the wrong length or
/// not finite.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// let mut description = builtin::description("planar3r").unwrap().description;
/// description.joints[0].damping = Some(0.3.into());
/// let model = description.build().unwrap();
/// let mut data = Data::new(&model);
/// let tf = dynamics::friction_torque(&model, &mut data, &[2.0, 1.0, -1.0]).unwrap();
/// assert!((tf[0] - 0.6).abs() < 1e-15 && tf[1] == 0.0 && tf[2] == 0.0); // d ⊙ θ̇
/// ```
pub fn friction_torque<'a>(model: &Model, data: &'a mut Data, v: &[f64]) -> Result<&'a [f64]> {
    data.check_model(model)?;
    map_rate(model, "v", v, &mut data.theta_dot)?;
    let ws = &mut data.dynamics;
    for j in &model.joints {
        for c in j.idx_v..j.idx_v + j.model.nv() {
            ws.tau_theta[c] = j.damping * data.theta_dot[c];
        }
    }
    map_force(model, &ws.tau_theta, &mut ws.friction);
    Ok(&ws.friction)
}

/// RNEA in θ from `data.theta_dot` (when `with_v`) and `theta_ddot` (when `with_a`), after
/// forward kinematics; writes the joint axes `s`, `v`, `a`, `f` and `tau_theta`.
#[inline]
pub(super) fn rnea_theta(model: &Model, data: &mut Data, with_v: bool, with_a: bool) {
    if model.is_euclidean() {
        rnea_with::<true>(model, data, with_v, with_a);
    } else {
        rnea_with::<false>(model, data, with_v, with_a);
    }
}

/// [`rnea_theta`]; `E`: every joint has one degree of freedom
/// ([`crate::model::Joint::dofs`]). Otherwise the 1-DoF joints still take the one-column
/// code (their column is `idx_v`), and only the multi-DoF ones loop over their columns.
#[inline(always)]
fn rnea_with<const E: bool>(model: &Model, data: &mut Data, with_v: bool, with_a: bool) {
    let ws = &mut data.dynamics;
    let a0 = Motion {
        lin: -model.gravity,
        ang: Vector3::zeros(),
    };
    let axes = &data.joint_axis_world;
    for b in 1..model.n_bodies() {
        let joint = &model.joints[b - 1];
        let x = &data.world_from_body[b];
        let p = joint.parent;
        let (vp, ap) = if p == 0 {
            (Motion::zero(), a0)
        } else {
            (ws.v[p], ws.a[p])
        };
        let (mut a, vj) = if E || joint.model.nv() == 1 {
            let c = if E { b - 1 } else { joint.idx_v };
            let rotational = joint.model.column_is_rotational(0);
            ws.s[c] = Motion::joint_axis(rotational, &axes[c], &x.translation);
            let s = &ws.s[c];
            let a = if with_a {
                ap.add_scaled(s, ws.theta_ddot[c])
            } else {
                ap
            };
            (a, s.scaled(data.theta_dot[c]))
        } else {
            let o = &x.translation;
            let a = if with_a {
                ap.add(&joint_motion(joint, axes, o, &ws.theta_ddot))
            } else {
                ap
            };
            (a, joint_motion(joint, axes, o, &data.theta_dot))
        };
        let v = if with_v {
            let v = vp.add(&vj);
            a = a.add(&v.cross(&vj));
            v
        } else {
            Motion::zero()
        };
        ws.v[b] = v;
        ws.a[b] = a;
        ws.f[b] = body_force(&ws.crba.body10[b], x, &v, &a);
    }
    backward_torques::<E>(model, ws, axes, &data.world_from_body, with_a);
}

/// `Σ_k S_k x_k` over the columns of a multi-DoF joint, from their world axes `a_k` and the
/// origin `o` of its body: `(u + o × w, w)` with `w = Σ a_k x_k` over the rotational columns
/// and `u = Σ a_k x_k` over the others (the columns of [`Motion::joint_axis`], summed before
/// the one cross product).
#[inline(always)]
fn joint_motion(
    joint: &crate::model::Joint,
    axes: &[Vector3<f64>],
    o: &Vector3<f64>,
    x: &[f64],
) -> Motion {
    let (mut w, mut u) = (Vector3::zeros(), Vector3::zeros());
    let cols = joint.idx_v..joint.idx_v + joint.model.nv();
    let (axes, x) = (
        axes.get(cols.clone()).unwrap_or(&[]),
        x.get(cols).unwrap_or(&[]),
    );
    for (k, (a, xk)) in axes.iter().zip(x).enumerate() {
        if joint.model.column_is_rotational(k) {
            w += a * *xk;
        } else {
            u += a * *xk;
        }
    }
    Motion {
        lin: u + o.cross(&w),
        ang: w,
    }
}

/// `f = I a + v ×* I v` of one body from its constants `k = [m, c_body (3), I_c: xx, yy, zz,
/// xy, xz, yz]` ([`crate::spatial::packed::body10`]) and its placement `x`, without the world
/// inertia: the centre-of-mass form of the module docs.
#[inline(always)]
fn body_force(k: &[f64; 10], x: &Transform, v: &Motion, a: &Motion) -> Force {
    let [m, lx, ly, lz, ixx, iyy, izz, ixy, ixz, iyz] = *k;
    let r: [[f64; 3]; 3] = x.rotation.into(); // r[j]: column j, body axis j in the world
    let o = &x.translation;
    let c = [
        fma(r[0][0], lx, fma(r[1][0], ly, fma(r[2][0], lz, o.x))),
        fma(r[0][1], lx, fma(r[1][1], ly, fma(r[2][1], lz, o.y))),
        fma(r[0][2], lx, fma(r[1][2], ly, fma(r[2][2], lz, o.z))),
    ];
    let w = [v.ang.x, v.ang.y, v.ang.z];
    let al = [a.ang.x, a.ang.y, a.ang.z];
    // v_c = v + ω × c, then a + α × c + ω × v_c
    let wc = cross3(&w, &c);
    let vc = [v.lin.x + wc[0], v.lin.y + wc[1], v.lin.z + wc[2]];
    let ac = cross3(&al, &c);
    let wv = cross3(&w, &vc);
    let n = [
        m * (a.lin.x + ac[0] + wv[0]),
        m * (a.lin.y + ac[1] + wv[1]),
        m * (a.lin.z + ac[2] + wv[2]),
    ];
    // body axes: ω' = Rᵀ ω, α' = Rᵀ α
    let wb = [dot(&r[0], &w), dot(&r[1], &w), dot(&r[2], &w)];
    let ab = [dot(&r[0], &al), dot(&r[1], &al), dot(&r[2], &al)];
    let rows = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
    let iw = [dot(&rows[0], &wb), dot(&rows[1], &wb), dot(&rows[2], &wb)];
    let gyro = cross3(&wb, &iw);
    let tb = [
        dot(&rows[0], &ab) + gyro[0],
        dot(&rows[1], &ab) + gyro[1],
        dot(&rows[2], &ab) + gyro[2],
    ];
    // c × N + R τ'
    let cn = cross3(&c, &n);
    let t = |i: usize| {
        fma(
            r[0][i],
            tb[0],
            fma(r[1][i], tb[1], fma(r[2][i], tb[2], cn[i])),
        )
    };
    Force {
        lin: Vector3::new(n[0], n[1], n[2]),
        ang: Vector3::new(t(0), t(1), t(2)),
    }
}

#[inline(always)]
fn cross3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        fma(a[1], b[2], -a[2] * b[1]),
        fma(a[2], b[0], -a[0] * b[2]),
        fma(a[0], b[1], -a[1] * b[0]),
    ]
}

/// The backward pass: `τ_k = S_kᵀ f_b (+ I_a θ̈_k)`, `f_p += f_b`. A 1-DoF joint reads its
/// column `S` (placed by the forward pass); a multi-DoF joint pairs its world axes with the
/// force directly: `S_kᵀ f = a_k · (τ + n × o)` for a rotational column, `a_k · n` otherwise.
#[inline(always)]
fn backward_torques<const E: bool>(
    model: &Model,
    ws: &mut super::Workspace,
    axes: &[Vector3<f64>],
    placements: &[Transform],
    with_a: bool,
) {
    for b in (1..model.n_bodies()).rev() {
        let joint = &model.joints[b - 1];
        let f = ws.f[b];
        if E || joint.model.nv() == 1 {
            let c = if E { b - 1 } else { joint.idx_v };
            let mut t = ws.s[c].dot(&f);
            if with_a {
                t += joint.armature * ws.theta_ddot[c];
            }
            ws.tau_theta[c] = t;
        } else {
            let moment = f.ang + f.lin.cross(&placements[b].translation);
            for k in 0..joint.model.nv() {
                let c = joint.idx_v + k;
                let on = if joint.model.column_is_rotational(k) {
                    &moment
                } else {
                    &f.lin
                };
                let mut t = axes[c].dot(on);
                if with_a {
                    t += joint.armature * ws.theta_ddot[c];
                }
                ws.tau_theta[c] = t;
            }
        }
        if joint.parent > 0 {
            ws.f[joint.parent] = ws.f[joint.parent].add(&f);
        }
    }
}

#[inline]
fn gravity_theta(model: &Model, data: &mut Data) {
    if model.is_euclidean() {
        gravity_with::<true>(model, data);
    } else {
        gravity_with::<false>(model, data);
    }
}

/// [`gravity_theta`]; `E` as in [`rnea_with`].
#[inline(always)]
fn gravity_with<const E: bool>(model: &Model, data: &mut Data) {
    let ws = &mut data.dynamics;
    let g = model.gravity;
    for b in 1..model.n_bodies() {
        let joint = &model.joints[b - 1];
        let x = &data.world_from_body[b];
        if E || joint.model.nv() == 1 {
            let c = if E { b - 1 } else { joint.idx_v };
            let rotational = joint.model.column_is_rotational(0);
            ws.s[c] = Motion::joint_axis(rotational, &data.joint_axis_world[c], &x.translation);
        }
        let body = &model.bodies[b].inertia;
        let h = x.transform_point(&body.com) * body.mass;
        ws.f[b] = Force {
            lin: -g * body.mass,
            ang: -h.cross(&g),
        };
    }
    backward_torques::<E>(
        model,
        ws,
        &data.joint_axis_world,
        &data.world_from_body,
        false,
    );
}

/// `B(q)` and `n(q, q̇)` together, with one forward-kinematics pass for both (what a
/// constrained forward-dynamics step needs). Results as [`crba`](super::crba) and
/// [`nonlinear_effects`] give them. Does not allocate.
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
/// let model = builtin::load("panda").unwrap();
/// let (q, v) = (vec![0.2; model.nq()], vec![0.3; model.nv()]);
/// let mut data = Data::new(&model);
/// let (b, n) = dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v).unwrap();
/// let (b, n) = (b.clone(), n.to_vec());
/// let mut other = Data::new(&model);
/// assert!((dynamics::crba(&model, &mut other, &q).unwrap() - b).amax() < 1e-12);
/// let n2 = dynamics::nonlinear_effects(&model, &mut other, &q, &v).unwrap();
/// assert!(n.iter().zip(n2).all(|(a, b)| (a - b).abs() < 1e-12));
/// ```
pub fn mass_matrix_and_nonlinear_effects<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<(&'a nalgebra::DMatrix<f64>, &'a [f64])> {
    data.check_model(model)?;
    prepare_kinematics(model, data, q)?;
    fused_after_kinematics(model, data, v)
}

/// [`mass_matrix_and_nonlinear_effects`], skipping the forward-kinematics pass when the
/// placements of `data` are already those of q ([`Data::placed_at`]: e.g. just computed by a
/// constraint set at the same q). The result is that of q either way: no precondition.
pub(crate) fn mass_matrix_and_nonlinear_effects_at<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<(&'a nalgebra::DMatrix<f64>, &'a [f64])> {
    data.check_model(model)?;
    if !data.placed_at(model, q) {
        prepare_kinematics(model, data, q)?;
    }
    fused_after_kinematics(model, data, v)
}

fn fused_after_kinematics<'a>(
    model: &Model,
    data: &'a mut Data,
    v: &[f64],
) -> Result<(&'a nalgebra::DMatrix<f64>, &'a [f64])> {
    map_rate(model, "v", v, &mut data.theta_dot)?;
    rnea_theta(model, data, true, false);
    {
        let ws = &mut data.dynamics;
        map_force(model, &ws.tau_theta, &mut ws.nle);
        check_output("nle", &ws.nle)?;
    }
    super::crba::mass_matrix_q(model, data);
    let ws = &data.dynamics;
    let n = ws.mass_matrix.nrows();
    check_output("crba", ws.mass_matrix.as_slice().iter().step_by(n + 1))?;
    Ok((&ws.mass_matrix, &ws.nle))
}
