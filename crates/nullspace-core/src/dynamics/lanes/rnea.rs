//! RNEA on lanes (module docs of [`super`](crate::dynamics::lanes)).

use super::algebra::{M3, S3, Sv, V3, Xf};
use super::plan::{LaneJoint, LanePlan, LaneWorkspace};
use super::{LANES, V, check_rows, load, rows_of, store};
use crate::Result;

/// Inverse dynamics of every state, [`LANES`] at a time: row i of `tau` (`N × nq`) is
/// `τ = B(q) q̈ + c(q, q̇) + g(q)` of rows i of `q`, `v`, `a` (`N × nq`), as
/// [`crate::dynamics::rnea`] gives it (armature included). Does not allocate.
///
/// # Errors
///
/// [`crate::Error::Dimension`] for slices that are not `N` rows, [`crate::Error::NonFinite`]
/// naming the state for a NaN or infinite input, [`crate::NumericError::Overflow`] for a result
/// that is not finite, [`crate::Error::WorkspaceMismatch`] for a workspace of another plan.
/// Rows before the failing block are written.
///
/// # Examples
///
/// ```
/// use nullspace::dynamics::lanes;
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let plan = lanes::LanePlan::new(&model).unwrap();
/// let mut ws = plan.workspace();
/// let (q, v, a) = ([0.0, 1.0, 0.5, 2.0], [0.0; 4], [1.0, 0.0, 1.0, 0.0]);
/// let mut tau = [0.0; 4];
/// lanes::rnea(&plan, &mut ws, &q, &v, &a, &mut tau).unwrap();
/// assert!(tau[2] > tau[0]); // τ1 = b11(q2) q̈1, and b11 grows with the extension q2
/// ```
pub fn rnea(
    plan: &LanePlan,
    ws: &mut LaneWorkspace,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: &mut [f64],
) -> Result<()> {
    ws.check(plan)?;
    let nq = plan.nq();
    let n = rows_of("q", q, nq)?;
    check_rows("v", v, n, nq)?;
    check_rows("a", a, n, nq)?;
    check_rows("tau", tau, n, nq)?;
    for r0 in (0..n).step_by(LANES) {
        let rows = (n - r0).min(LANES);
        load("q", q, r0, rows, nq, &mut ws.q)?;
        load("v", v, r0, rows, nq, &mut ws.qd)?;
        load("a", a, r0, rows, nq, &mut ws.qdd)?;
        rnea_block(plan, ws);
        store("rnea", &ws.out, r0, rows, nq, tau)?;
    }
    Ok(())
}

/// The placement `X_b(q)` of a joint's body in its parent's lane frame.
#[inline(always)]
pub(super) fn placement(j: &LaneJoint, q: V) -> Xf {
    let [r0, r1, r2] = [
        V3::splat(&j.rt[0]),
        V3::splat(&j.rt[1]),
        V3::splat(&j.rt[2]),
    ];
    let pt = V3::splat(&j.pt);
    if j.prismatic {
        Xf {
            e: M3 { c: [r0, r1, r2] },
            p: pt.add_scaled(r2, q),
        }
    } else {
        let (s, c) = q.sin_cos();
        Xf {
            e: M3 {
                c: [
                    r0.scale(c).add_scaled(r1, s),
                    r1.scale(c).add_scaled(r0, -s),
                    r2,
                ],
            },
            p: pt,
        }
    }
}

/// `m + S x` (S along or about z).
#[inline(always)]
pub(super) fn add_joint(j: &LaneJoint, mut m: Sv, x: V) -> Sv {
    if j.prismatic {
        m.l.z += x;
    } else {
        m.w.z += x;
    }
    m
}

/// `S x` alone.
#[inline(always)]
pub(super) fn joint_motion(j: &LaneJoint, x: V) -> Sv {
    add_joint(j, Sv::default(), x)
}

/// `v × S q̇`: revolute `(q̇ (v_y, −v_x, 0), q̇ (ω_y, −ω_x, 0))`, prismatic
/// `(q̇ (ω_y, −ω_x, 0), 0)`.
#[inline(always)]
pub(super) fn cross_joint(j: &LaneJoint, v: Sv, qd: V) -> Sv {
    let w = V3 {
        x: v.w.y * qd,
        y: -(v.w.x * qd),
        z: V::default(),
    };
    if j.prismatic {
        Sv {
            l: w,
            w: V3::default(),
        }
    } else {
        Sv {
            l: V3 {
                x: v.l.y * qd,
                y: -(v.l.x * qd),
                z: V::default(),
            },
            w,
        }
    }
}

/// `Sᵀ f`.
#[inline(always)]
pub(super) fn joint_component(j: &LaneJoint, f: Sv) -> V {
    if j.prismatic { f.l.z } else { f.w.z }
}

/// `I x` for the body's rigid inertia `(m, h, I_o)`: `(m v − h × ω, h × v + I_o ω)`.
#[inline(always)]
pub(super) fn rigid_apply(j: &LaneJoint, x: Sv) -> Sv {
    let h = V3::splat(&j.h);
    let m = V::splat(j.mass);
    Sv {
        l: x.l.scale(m).sub(h.cross(x.w)),
        w: h.cross(x.l).add(S3::splat(&j.io).mul(x.w)),
    }
}

/// One block of [`LANES`] states from `ws.q`, `ws.qd`, `ws.qdd` into `ws.out`.
fn rnea_block(plan: &LanePlan, ws: &mut LaneWorkspace) {
    let minus_g = V3::splat(&plan.minus_g);
    for (i, j) in plan.joints.iter().enumerate() {
        let b = i + 1;
        let x = placement(j, ws.q[i]);
        let (qd, qdd) = (ws.qd[i], ws.qdd[i]);
        let (v, a) = if j.parent == 0 {
            // v_p = 0, a_p = (−g, 0): v = S q̇, and v × S q̇ = 0
            let a = Sv {
                l: x.e.tmul(minus_g),
                w: V3::default(),
            };
            (joint_motion(j, qd), add_joint(j, a, qdd))
        } else {
            let v = add_joint(j, x.motion_in(ws.v[j.parent]), qd);
            let a = add_joint(j, x.motion_in(ws.a[j.parent]), qdd).add(cross_joint(j, v, qd));
            (v, a)
        };
        let f = rigid_apply(j, a).add(v.cross_force(rigid_apply(j, v)));
        ws.x[b] = x;
        ws.v[b] = v;
        ws.a[b] = a;
        ws.f[b] = f;
    }
    for (i, j) in plan.joints.iter().enumerate().rev() {
        let b = i + 1;
        let f = ws.f[b];
        ws.out[i] = V::splat(j.armature).mul_add(ws.qdd[i], joint_component(j, f));
        if j.parent > 0 {
            let fp = ws.x[b].force_out(f);
            ws.f[j.parent] = ws.f[j.parent].add(fp);
        }
    }
}
