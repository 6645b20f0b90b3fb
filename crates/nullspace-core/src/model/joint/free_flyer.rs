//! The free-flyer joint's configuration space SE(3), as `(x, y, z, qx, qy, qz, qw)` with the
//! velocity the body twist in the body frame, linear first (Pinocchio's layout):
//!
//! ```text
//! integrate(q, v)    = M(q) · exp6(v)          exp6(v, ω) = (exp3(ω), V(ω) v)
//! difference(q0, q1) = log6(M(q0)⁻¹ · M(q1))    log6(R, p) = (V(ω)⁻¹ p, ω = log3(R))
//! V(ω) = I + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²,  θ = |ω|
//! V⁻¹(ω) = I − ½ [ω]× + (1 − θ sin θ / (2 (1 − cos θ)))/θ² [ω]×²
//! ```
//!
//! (Solà, Deray, Atchuthan 2018, §10 and appendix D; Pinocchio's `exp6`/`log6`). Slices are
//! read with missing entries as 0, so nothing here panics.

use super::spherical;
use nalgebra::{Matrix3, Vector3};

#[inline(always)]
fn get(x: &[f64], i: usize) -> f64 {
    x.get(i).copied().unwrap_or(0.0)
}

fn vec3(x: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(get(x, i), get(x, i + 1), get(x, i + 2))
}

fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    crate::spatial::skew(w)
}

/// `V(ω)`, the left Jacobian of SO(3), with its Taylor series near 0.
fn v_matrix(w: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (a, b) = if t < 1e-4 {
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        ((1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    let k = skew(w);
    Matrix3::identity() + k * a + k * k * b
}

/// `V(ω)⁻¹`, with its Taylor series near 0.
fn v_inverse(w: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let c = if t < 1e-4 {
        1.0 / 12.0 + t2 / 720.0
    } else {
        (1.0 - t * t.sin() / (2.0 * (1.0 - t.cos()))) / t2
    };
    let k = skew(w);
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// `out = q ⊕ v` on SE(3).
pub(crate) fn integrate(q: &[f64], v: &[f64], out: &mut [f64]) {
    let p0 = vec3(q, 0);
    let r0 = spherical::rotation(q.get(3..).unwrap_or(&[]));
    let (lin, ang) = (vec3(v, 0), vec3(v, 3));
    let p = p0 + r0 * (v_matrix(&ang) * lin);
    for (o, x) in out.iter_mut().zip(p.iter()) {
        *o = *x;
    }
    if let Some(oq) = out.get_mut(3..) {
        spherical::integrate(q.get(3..).unwrap_or(&[]), v.get(3..).unwrap_or(&[]), oq);
    }
}

/// `out = q1 ⊖ q0` on SE(3).
pub(crate) fn difference(q0: &[f64], q1: &[f64], out: &mut [f64]) {
    let mut w = [0.0; 3];
    spherical::difference(
        q0.get(3..).unwrap_or(&[]),
        q1.get(3..).unwrap_or(&[]),
        &mut w,
    );
    let w = Vector3::from(w);
    let r0 = spherical::rotation(q0.get(3..).unwrap_or(&[]));
    let p = r0.transpose() * (vec3(q1, 0) - vec3(q0, 0));
    let lin = v_inverse(&w) * p;
    for (o, x) in out.iter_mut().zip(lin.iter().chain(w.iter())) {
        *o = *x;
    }
}

/// A random configuration: the position uniformly in `[lower, upper]³`, the rotation
/// uniformly on SO(3).
pub(crate) fn random(rng: &mut crate::rng::SplitMix64, lower: f64, upper: f64, out: &mut [f64]) {
    for o in out.iter_mut().take(3) {
        *o = if upper > lower {
            rng.uniform(lower, upper)
        } else {
            lower
        };
    }
    if let Some(oq) = out.get_mut(3..) {
        spherical::random(rng, oq);
    }
}

/// The free-flyer joint (URDF `floating`; Pinocchio's `JointModelFreeFlyer`):
/// `M_J(q) = (R(q), p)`, `S = I₆` in the child frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FreeFlyer;

impl super::Kind for FreeFlyer {
    const NAME: &'static str = "free-flyer";
    const NQ: usize = 7;
    const NV: usize = 6;
    const Q_NAMES: &'static [&'static str] = &["x", "y", "z", "qx", "qy", "qz", "qw"];
    const V_NAMES: &'static [&'static str] = &["vx", "vy", "vz", "wx", "wy", "wz"];
    const UNIT_PART: Option<(usize, usize, &'static str)> =
        Some((3, 4, "the quaternion (qx, qy, qz, qw)"));
    const RIGID_MOTION: bool = true;

    #[inline(always)]
    fn column_is_rotational(&self, k: usize) -> bool {
        k >= 3
    }

    fn motion_subspace(&self, k: usize) -> [f64; 6] {
        if k < 3 {
            super::column(super::unit(k), [0.0; 3])
        } else {
            super::column([0.0; 3], super::unit(k.wrapping_sub(3)))
        }
    }

    #[inline(always)]
    fn apply(&self, m: &mut crate::spatial::Transform, q: &[f64], axes: &mut [Vector3<f64>]) {
        m.translation += crate::spatial::transform::mul_mv(&m.rotation, &vec3(q, 0));
        let r = &mut m.rotation;
        *r = crate::spatial::transform::mul_mm(r, &spherical::rotation(q.get(3..).unwrap_or(&[])));
        // S = I₆ in the child frame: both triples are the child's axes
        super::child_axes(r, 6, axes);
    }

    fn integrate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        integrate(q, v, out);
    }

    fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        difference(q0, q1, out);
    }

    fn neutral(&self, out: &mut [f64]) {
        for (o, x) in out.iter_mut().zip([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]) {
            *o = x;
        }
    }

    fn random(&self, rng: &mut crate::rng::SplitMix64, lower: f64, upper: f64, out: &mut [f64]) {
        random(rng, lower, upper, out);
    }

    /// `ad_δ v = (φ × u + ρ × w, φ × w)` on se(3), `δ = (ρ, φ)`, `v = (u, w)`.
    fn ad(&self, d: &[f64], v: &[f64], out: &mut [f64; 6]) {
        let (rho, phi, u, w) = (vec3(d, 0), vec3(d, 3), vec3(v, 0), vec3(v, 3));
        let lin = phi.cross(&u) + rho.cross(&w);
        let ang = phi.cross(&w);
        *out = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
    }
}
