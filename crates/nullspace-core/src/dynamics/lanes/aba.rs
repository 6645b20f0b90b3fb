//! ABA on lanes (module docs of [`super`](crate::dynamics::lanes)).

use super::algebra::{M3, S3, Si, Sv, V3};
use super::plan::{LaneJoint, LanePlan, LaneWorkspace};
use super::rnea::{add_joint, cross_joint, joint_component, joint_motion, placement, rigid_apply};
use super::{LANES, V, check_rows, load, rows_of, store};
use crate::{NumericError, Result};

/// The pivot tolerance, as the scalar ABA's: `D ≤ 1e-12 · scale` is singular.
const PIVOT_TOL: f64 = 1e-12;

/// Forward dynamics of every state, [`LANES`] at a time: row i of `qdd` (`N × nq`) is
/// `q̈ = B(q)⁻¹ (τ − c(q, q̇) − g(q))` of rows i of `q`, `v`, `tau` (`N × nq`), as
/// [`crate::dynamics::aba`] gives it (armature included). Does not allocate.
///
/// # Errors
///
/// As [`super::rnea`], and [`crate::NumericError::SingularInertia`] naming the joint and the
/// state where an articulated-inertia pivot is not positive (B(q) singular there; the
/// scalar [`crate::dynamics::aba`] tells a massless model from a singular state).
///
/// # Examples
///
/// ```
/// use nullspace::dynamics::lanes;
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let plan = lanes::LanePlan::new(&model).unwrap();
/// let mut ws = plan.workspace();
/// let (q, v, a) = (vec![0.3; 12], vec![0.2; 12], vec![0.5; 12]); // two states
/// let mut tau = vec![0.0; 12];
/// lanes::rnea(&plan, &mut ws, &q, &v, &a, &mut tau).unwrap();
/// let mut qdd = vec![0.0; 12];
/// lanes::aba(&plan, &mut ws, &q, &v, &tau, &mut qdd).unwrap();
/// assert!(qdd.iter().all(|x| (x - 0.5).abs() < 1e-9)); // ABA inverts RNEA
/// ```
pub fn aba(
    plan: &LanePlan,
    ws: &mut LaneWorkspace,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<()> {
    ws.check(plan)?;
    let nq = plan.nq();
    let n = rows_of("q", q, nq)?;
    check_rows("v", v, n, nq)?;
    check_rows("tau", tau, n, nq)?;
    check_rows("qdd", qdd, n, nq)?;
    for r0 in (0..n).step_by(LANES) {
        let rows = (n - r0).min(LANES);
        load("q", q, r0, rows, nq, &mut ws.q)?;
        load("v", v, r0, rows, nq, &mut ws.qd)?;
        load("tau", tau, r0, rows, nq, &mut ws.qdd)?;
        aba_block(plan, ws)
            .map_err(|(i, lane, d)| singular(plan, i, r0 + lane.min(rows - 1), d))?;
        store("aba", &ws.out, r0, rows, nq, qdd)?;
    }
    Ok(())
}

/// The error for a pivot `d` of joint `i` that is not positive at state `row`.
#[cold]
fn singular(plan: &LanePlan, i: usize, row: usize, d: f64) -> crate::Error {
    let name = plan.names.get(i).map_or("?", String::as_str);
    NumericError::SingularInertia {
        element: format!("joint '{name}' (state {row})"),
        index: i,
        message: format!(
            "the dynamics are undefined: the articulated inertia about the joint is {d:e} at \
             this state (B(q) is singular); dynamics::aba names the bodies it moves"
        ),
    }
    .into()
}

/// The rigid inertia of a joint's body as an articulated-inertia seed.
#[inline(always)]
fn seed(j: &LaneJoint) -> Si {
    let m = V::splat(j.mass);
    let [hx, hy, hz] = [V::splat(j.h[0]), V::splat(j.h[1]), V::splat(j.h[2])];
    let z = V::default();
    // H = −[h]×: columns (0, −hz, hy), (hz, 0, −hx), (−hy, hx, 0)
    Si {
        m: S3 {
            xx: m,
            xy: z,
            xz: z,
            yy: m,
            yz: z,
            zz: m,
        },
        h: M3 {
            c: [
                V3 {
                    x: z,
                    y: -hz,
                    z: hy,
                },
                V3 {
                    x: hz,
                    y: z,
                    z: -hx,
                },
                V3 { x: -hy, y: hx, z },
            ],
        },
        j: S3::splat(&j.io),
    }
}

/// `U = I^A S` and `Sᵀ U` of a joint.
#[inline(always)]
fn column(j: &LaneJoint, ia: &Si) -> (Sv, V) {
    if j.prismatic {
        let u = Sv {
            l: V3 {
                x: ia.m.xz,
                y: ia.m.yz,
                z: ia.m.zz,
            },
            w: V3 {
                x: ia.h.c[0].z,
                y: ia.h.c[1].z,
                z: ia.h.c[2].z,
            },
        };
        (u, ia.m.zz)
    } else {
        let u = Sv {
            l: ia.h.c[2],
            w: V3 {
                x: ia.j.xz,
                y: ia.j.yz,
                z: ia.j.zz,
            },
        };
        (u, ia.j.zz)
    }
}

/// One block of [`LANES`] states from `ws.q`, `ws.qd` and τ in `ws.qdd` into `ws.out`; a
/// pivot that is not positive fails with `(joint, lane, pivot)`.
fn aba_block(
    plan: &LanePlan,
    ws: &mut LaneWorkspace,
) -> std::result::Result<(), (usize, usize, f64)> {
    for (i, j) in plan.joints.iter().enumerate() {
        let b = i + 1;
        let x = placement(j, ws.q[i]);
        let qd = ws.qd[i];
        let (v, c) = if j.parent == 0 {
            (joint_motion(j, qd), Sv::default())
        } else {
            let v = add_joint(j, x.motion_in(ws.v[j.parent]), qd);
            (v, cross_joint(j, v, qd))
        };
        ws.x[b] = x;
        ws.v[b] = v;
        ws.c[b] = c;
        ws.ia[b] = seed(j);
        ws.f[b] = v.cross_force(rigid_apply(j, v));
    }
    for (i, j) in plan.joints.iter().enumerate().rev() {
        let b = i + 1;
        let ia = ws.ia[b];
        let (u, sd) = column(j, &ia);
        let d = sd + V::splat(j.armature);
        let scale = ia.m.xx + ia.j.xx + ia.j.yy + ia.j.zz;
        check_pivot(i, d, scale)?;
        let d_inv = V::splat(1.0) / d;
        let us = ws.qdd[i] - joint_component(j, ws.f[b]);
        ws.u[b] = u;
        ws.d_inv[b] = d_inv;
        ws.u_scalar[b] = us;
        if j.parent > 0 {
            let x = ws.x[b];
            let articulated = ia.sub_outer(u, d_inv);
            let pa = ws.f[b]
                .add(articulated.apply(ws.c[b]))
                .add_scaled(u, us * d_inv);
            ws.ia[j.parent] = ws.ia[j.parent].add(&articulated.in_parent(&x));
            ws.f[j.parent] = ws.f[j.parent].add(x.force_out(pa));
        }
    }
    let minus_g = V3::splat(&plan.minus_g);
    for (i, j) in plan.joints.iter().enumerate() {
        let b = i + 1;
        let x = ws.x[b];
        let a1 = if j.parent == 0 {
            Sv {
                l: x.e.tmul(minus_g),
                w: V3::default(),
            }
        } else {
            x.motion_in(ws.a[j.parent]).add(ws.c[b])
        };
        let qdd = (ws.u_scalar[b] - a1.dot(ws.u[b])) * ws.d_inv[b];
        ws.out[i] = qdd;
        ws.a[b] = add_joint(j, a1, qdd);
    }
    Ok(())
}

/// Fails with the first lane whose pivot `d` is not finite or not above `1e-12 · scale`.
#[inline(always)]
fn check_pivot(i: usize, d: V, scale: V) -> std::result::Result<(), (usize, usize, f64)> {
    let (d, scale) = (d.to_array(), scale.to_array());
    for l in 0..LANES {
        let ok = d[l].is_finite() && d[l] > PIVOT_TOL * scale[l].max(f64::MIN_POSITIVE);
        if !ok {
            return Err((i, l, d[l]));
        }
    }
    Ok(())
}
