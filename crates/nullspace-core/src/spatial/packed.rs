//! The packed form of the one inertia type [`super::SpatialInertia`], the storage the
//! composite-rigid-body algorithm works on (ten scalars, no 3×3 matrices, so that the CRBA
//! keeps its speed):
//!
//! * [`body10`]: a body's constants `[m, c (3), I_c: xx, yy, zz, xy, xz, yz]` in its frame;
//! * [`placed10`]: the same body placed in the world, `[m, h = m c (3), I_o (6)]` about the
//!   world origin, the packed [`super::WorldInertia`];
//! * [`inertia_times`]: `F = I S` for a packed world inertia and a motion 6-vector.

use super::SpatialInertia;
use super::Transform;
use super::motion::{dot3, fma};

/// `F = I S` for the packed inertia `ic` (world, at the origin): `lin = m s_l − h × s_a`,
/// `ang = h × s_l + I_o s_a`.
#[inline(always)]
pub(crate) fn inertia_times(ic: &[f64; 10], s: &[f64; 6]) -> [f64; 6] {
    let [m, hx, hy, hz, oxx, oyy, ozz, oxy, oxz, oyz] = *ic;
    let (sl, sa) = ([s[0], s[1], s[2]], [s[3], s[4], s[5]]);
    [
        fma(m, sl[0], fma(hz, sa[1], -hy * sa[2])),
        fma(m, sl[1], fma(hx, sa[2], -hz * sa[0])),
        fma(m, sl[2], fma(hy, sa[0], -hx * sa[1])),
        fma(hy, sl[2], fma(-hz, sl[1], dot3(&[oxx, oxy, oxz], &sa))),
        fma(hz, sl[0], fma(-hx, sl[2], dot3(&[oxy, oyy, oyz], &sa))),
        fma(hx, sl[1], fma(-hy, sl[0], dot3(&[oxz, oyz, ozz], &sa))),
    ]
}

/// A body's constants `[m, com (3), I_c: xx, yy, zz, xy, xz, yz]`.
pub(crate) fn body10(i: &SpatialInertia) -> [f64; 10] {
    let ic = &i.inertia_com;
    [
        i.mass,
        i.com.x,
        i.com.y,
        i.com.z,
        ic[(0, 0)],
        ic[(1, 1)],
        ic[(2, 2)],
        ic[(0, 1)],
        ic[(0, 2)],
        ic[(1, 2)],
    ]
}

/// [`super::WorldInertia::placed`] in scalars: `[m, h (3), I_o: xx, yy, zz, xy, xz, yz]` with
/// `h = m c`, `I_o = R I_c Rᵀ + m(|c|² 1 − c cᵀ)`, `c = R com + p`. `CHAIN`: the caller is a
/// kernel of one-DoF joints only. [`placed10_split`] (28 products) everywhere except in the
/// general kernel of an AVX build, which takes [`placed10_direct`] (45 products, four wide).
/// Measured (crba, Zen 3, `target-cpu=native`, 2026-12-18): the 28 products take the arms'
/// crba from 397 to 383 ns (panda), 334 → 328 (ur5), 398 → 382 (xArm7), but the general kernel
/// of panda_ff from 502 to 526 ns; on SSE2 builds the 28 products win everywhere.
#[inline(always)]
pub(crate) fn placed10<const CHAIN: bool>(k: &[f64; 10], x: &Transform) -> [f64; 10] {
    if cfg!(target_feature = "avx") && !CHAIN {
        placed10_direct(k, x)
    } else {
        placed10_split(k, x)
    }
}

/// [`placed10`] with `R I_c Rᵀ` as `(R I_c) Rᵀ`, 45 products that AVX runs four wide.
#[inline(always)]
fn placed10_direct(k: &[f64; 10], x: &Transform) -> [f64; 10] {
    let [m, lx, ly, lz, ixx, iyy, izz, ixy, ixz, iyz] = *k;
    let r: [[f64; 3]; 3] = x.rotation.into(); // r[col][row]
    let p = &x.translation;
    let l = [lx, ly, lz];
    let c = [
        dot3(&[r[0][0], r[1][0], r[2][0]], &l) + p.x,
        dot3(&[r[0][1], r[1][1], r[2][1]], &l) + p.y,
        dot3(&[r[0][2], r[1][2], r[2][2]], &l) + p.z,
    ];
    // A = R I_c, row i: a_i = (R_i0, R_i1, R_i2) · I_c
    let row = |i: usize| {
        let ri = [r[0][i], r[1][i], r[2][i]];
        [
            dot3(&ri, &[ixx, ixy, ixz]),
            dot3(&ri, &[ixy, iyy, iyz]),
            dot3(&ri, &[ixz, iyz, izz]),
        ]
    };
    let (a0, a1, a2) = (row(0), row(1), row(2));
    // (A Rᵀ)_ij = a_i · (row j of R)
    let e = |a: &[f64; 3], j: usize| dot3(a, &[r[0][j], r[1][j], r[2][j]]);
    let h = [m * c[0], m * c[1], m * c[2]];
    let cc = dot3(&h, &c);
    [
        m,
        h[0],
        h[1],
        h[2],
        e(&a0, 0) + cc - h[0] * c[0],
        e(&a1, 1) + cc - h[1] * c[1],
        e(&a2, 2) + cc - h[2] * c[2],
        e(&a0, 1) - h[0] * c[1],
        e(&a0, 2) - h[0] * c[2],
        e(&a1, 2) - h[1] * c[2],
    ]
}

/// [`placed10`] with the rotation `R I_c Rᵀ` in 28 products instead of the 45 of
/// `(R I_c) Rᵀ`. With `d = I_zz`, `I_c − d 1 = [[a, b, e], [b, c, f], [e, f, 0]]` and the
/// columns `r_0, r_1, r_2` of `R`,
///
/// ```text
/// R (I_c − d 1) Rᵀ = G − [k]×,   G = u r_0ᵀ + w r_1ᵀ,   u = a r_0 + b r_1 + 2e r_2,
///                                                    w = b r_0 + c r_1 + 2f r_2,
///                                                    k = f r_0 − e r_1
/// ```
///
/// (`G − R (I_c − d 1) Rᵀ = e (r_2 r_0ᵀ − r_0 r_2ᵀ) + f (r_2 r_1ᵀ − r_1 r_2ᵀ)`, and
/// `x yᵀ − y xᵀ = [y × x]×` with `r_0 × r_2 = −r_1`, `r_1 × r_2 = r_0`). Only rows 1 and 2 of
/// `u`, `w` are needed: the lower triangle of `G` below the diagonal, `G_11`, `G_22`, and
/// `G_00` from the trace, `a + c`. Then `I_o = R I_c Rᵀ + (h·c) 1 − h cᵀ`, `h = m c`,
/// `c = R l + p` (the parallel-axis theorem, Featherstone 2008, §2.13).
#[inline(always)]
fn placed10_split(k: &[f64; 10], x: &Transform) -> [f64; 10] {
    let [m, lx, ly, lz, ixx, iyy, izz, ixy, ixz, iyz] = *k;
    let [r0, r1, r2]: [[f64; 3]; 3] = x.rotation.into(); // the columns
    let p = &x.translation;
    let c = [
        fma(r0[0], lx, fma(r1[0], ly, r2[0] * lz)) + p.x,
        fma(r0[1], lx, fma(r1[1], ly, r2[1] * lz)) + p.y,
        fma(r0[2], lx, fma(r1[2], ly, r2[2] * lz)) + p.z,
    ];
    let (a, cy, e2, f2) = (ixx - izz, iyy - izz, ixz + ixz, iyz + iyz);
    let u1 = fma(a, r0[1], fma(ixy, r1[1], e2 * r2[1]));
    let u2 = fma(a, r0[2], fma(ixy, r1[2], e2 * r2[2]));
    let w1 = fma(ixy, r0[1], fma(cy, r1[1], f2 * r2[1]));
    let w2 = fma(ixy, r0[2], fma(cy, r1[2], f2 * r2[2]));
    let k0 = fma(iyz, r0[0], -ixz * r1[0]);
    let k1 = fma(iyz, r0[1], -ixz * r1[1]);
    let k2 = fma(iyz, r0[2], -ixz * r1[2]);
    let g11 = fma(u1, r0[1], w1 * r1[1]);
    let g22 = fma(u2, r0[2], w2 * r1[2]);
    let s10 = fma(u1, r0[0], w1 * r1[0]) - k2;
    let s20 = fma(u2, r0[0], w2 * r1[0]) + k1;
    let s21 = fma(u2, r0[1], w2 * r1[1]) - k0;
    let s00 = (a + cy) - g11 - g22;
    let h = [m * c[0], m * c[1], m * c[2]];
    let cc = fma(h[0], c[0], fma(h[1], c[1], h[2] * c[2])) + izz;
    [
        m,
        h[0],
        h[1],
        h[2],
        s00 + cc - h[0] * c[0],
        g11 + cc - h[1] * c[1],
        g22 + cc - h[2] * c[2],
        s10 - h[0] * c[1],
        s20 - h[0] * c[2],
        s21 - h[1] * c[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{Motion, WorldInertia, rotation_about_axis};
    use nalgebra::{Matrix3, Vector3};

    /// The packed and the matrix world forms of one inertia agree, and so do their products
    /// with a motion.
    #[test]
    fn packed_and_world_forms_agree() {
        let i = SpatialInertia {
            mass: 1.7,
            com: Vector3::new(0.1, -0.3, 0.25),
            inertia_com: Matrix3::new(0.4, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.2),
        };
        let x = Transform::new(
            rotation_about_axis(&Vector3::new(1.0, 2.0, -0.5).normalize(), 0.7),
            Vector3::new(0.3, -1.1, 0.4),
        );
        let w = WorldInertia::placed(&i, &x);
        let p = placed10::<false>(&body10(&i), &x);
        let want = w.packed();
        for (a, b) in p.iter().zip(want) {
            assert!((a - b).abs() < 1e-14, "{p:?} vs {want:?}");
        }
        // the 28-product rotation on other axes and angles (the identity included)
        for (n, axis) in [[0.0, 0.0, 1.0], [-0.3, 0.9, 0.2], [1.0, 0.0, 0.0]]
            .iter()
            .enumerate()
        {
            for angle in [0.0, 0.7, -2.9, 3.1] {
                let axis = Vector3::from(*axis).normalize();
                let x = Transform::new(
                    rotation_about_axis(&axis, angle),
                    Vector3::new(0.3, -1.1, 0.4 * n as f64),
                );
                let want = WorldInertia::placed(&i, &x).packed();
                for got in [
                    placed10_split(&body10(&i), &x),
                    placed10_direct(&body10(&i), &x),
                ] {
                    for (a, b) in got.iter().zip(want) {
                        assert!((a - b).abs() < 1e-14, "{got:?} vs {want:?}");
                    }
                }
            }
        }
        let m = Motion::new(Vector3::new(0.2, -0.4, 1.0), Vector3::new(-0.7, 0.1, 0.3));
        let f = w.apply(&m).to6();
        let s = m.to6();
        let g = inertia_times(&p, &[s[0], s[1], s[2], s[3], s[4], s[5]]);
        for k in 0..6 {
            assert!((f[k] - g[k]).abs() < 1e-14);
        }
    }
}
