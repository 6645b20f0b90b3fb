//! The spherical joint's configuration space SO(3), as unit quaternions `(x, y, z, w)`
//! (Pinocchio's layout). Every function takes slices of at least the sizes it needs (4 for a
//! configuration, 3 for a velocity) and reads missing entries as 0, so it never panics.

use nalgebra::Matrix3;

/// Below this rotation angle (rad), `exp` and `log` use their Taylor series.
const SMALL: f64 = 1e-8;

#[inline(always)]
fn get(x: &[f64], i: usize) -> f64 {
    x.get(i).copied().unwrap_or(0.0)
}

#[inline(always)]
fn quat(q: &[f64]) -> [f64; 4] {
    [get(q, 0), get(q, 1), get(q, 2), get(q, 3)]
}

/// The rotation matrix of the quaternion `q = (x, y, z, w)`, normalised first.
#[inline(always)]
pub(crate) fn rotation(q: &[f64]) -> Matrix3<f64> {
    let [x, y, z, w] = quat(q);
    let n2 = x * x + y * y + z * z + w * w;
    let s = if n2 > 0.0 { 2.0 / n2 } else { 0.0 };
    let (xx, yy, zz) = (s * x * x, s * y * y, s * z * z);
    let (xy, xz, yz) = (s * x * y, s * x * z, s * y * z);
    let (wx, wy, wz) = (s * w * x, s * w * y, s * w * z);
    Matrix3::new(
        1.0 - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - xx - yy,
    )
}

/// Hamilton product `a ⊗ b`.
fn mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = *a;
    let [bx, by, bz, bw] = *b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

/// `exp(v)`: the unit quaternion of the rotation vector `v`.
fn exp(v: &[f64]) -> [f64; 4] {
    let (x, y, z) = (get(v, 0), get(v, 1), get(v, 2));
    let t = (x * x + y * y + z * z).sqrt();
    let (s, c) = if t < SMALL {
        // sin(t/2)/t = 1/2 − t²/48, cos(t/2) = 1 − t²/8
        (0.5 - t * t / 48.0, 1.0 - t * t / 8.0)
    } else {
        let (sh, ch) = (0.5 * t).sin_cos();
        (sh / t, ch)
    };
    [s * x, s * y, s * z, c]
}

/// `q0 ⊗ exp(v)`, normalised.
pub(crate) fn integrate(q: &[f64], v: &[f64], out: &mut [f64]) {
    let r = mul(&quat(q), &exp(v));
    let n = r.iter().map(|x| x * x).sum::<f64>().sqrt();
    let n = if n > 0.0 { 1.0 / n } else { 0.0 };
    for (o, x) in out.iter_mut().zip(r) {
        *o = x * n;
    }
}

/// `log(q0⁻¹ ⊗ q1)` on the shortest arc (the result's norm is at most π).
pub(crate) fn difference(q0: &[f64], q1: &[f64], out: &mut [f64]) {
    let [x, y, z, w] = quat(q0);
    let inv = [-x, -y, -z, w];
    let [mut dx, mut dy, mut dz, mut dw] = mul(&inv, &quat(q1));
    if dw < 0.0 {
        (dx, dy, dz, dw) = (-dx, -dy, -dz, -dw);
    }
    let s = (dx * dx + dy * dy + dz * dz).sqrt();
    // angle = 2 atan2(s, w); v = angle · (dx, dy, dz) / s
    let k = if s < SMALL * dw.abs().max(f64::MIN_POSITIVE) {
        // 2 atan2(s, w)/s = (2/w)(1 − s²/(3w²))
        2.0 / dw * (1.0 - s * s / (3.0 * dw * dw))
    } else {
        2.0 * s.atan2(dw) / s
    };
    for (o, d) in out.iter_mut().zip([dx, dy, dz]) {
        *o = k * d;
    }
}

/// A rotation drawn uniformly on SO(3) (Shoemake, *Uniform random rotations*, Graphics Gems
/// III, 1992).
pub(crate) fn random(rng: &mut crate::rng::SplitMix64, out: &mut [f64]) {
    let tau = 2.0 * std::f64::consts::PI;
    let (u1, u2, u3) = (rng.next_f64(), rng.next_f64(), rng.next_f64());
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (s2, c2) = (tau * u2).sin_cos();
    let (s3, c3) = (tau * u3).sin_cos();
    for (o, x) in out.iter_mut().zip([a * s2, a * c2, b * s3, b * c3]) {
        *o = x;
    }
}

/// The spherical joint (a ball joint; Pinocchio's `JointModelSpherical`): `M_J(q) = (R(q), 0)`,
/// `S = [0; I₃]` in the child frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spherical;

impl super::Kind for Spherical {
    const NAME: &'static str = "spherical";
    const NQ: usize = 4;
    const NV: usize = 3;
    const Q_NAMES: &'static [&'static str] = &["qx", "qy", "qz", "qw"];
    const V_NAMES: &'static [&'static str] = &["wx", "wy", "wz"];
    const UNIT_PART: Option<(usize, usize, &'static str)> =
        Some((0, 4, "the quaternion (qx, qy, qz, qw)"));

    #[inline(always)]
    fn column_is_rotational(&self, _k: usize) -> bool {
        true
    }

    fn motion_subspace(&self, k: usize) -> [f64; 6] {
        super::column([0.0; 3], super::unit(k))
    }

    #[inline(always)]
    fn apply(
        &self,
        m: &mut crate::spatial::Transform,
        q: &[f64],
        axes: &mut [nalgebra::Vector3<f64>],
    ) {
        let r = &mut m.rotation;
        *r = crate::spatial::transform::mul_mm(r, &rotation(q));
        super::child_axes(r, 3, axes);
    }

    fn integrate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        integrate(q, v, out);
    }

    fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        difference(q0, q1, out);
    }

    fn neutral(&self, out: &mut [f64]) {
        for (o, x) in out.iter_mut().zip([0.0, 0.0, 0.0, 1.0]) {
            *o = x;
        }
    }

    /// Uniformly on SO(3); the limits are not used.
    fn random(&self, rng: &mut crate::rng::SplitMix64, _lower: f64, _upper: f64, out: &mut [f64]) {
        random(rng, out);
    }

    /// `ad_δ v = δ × v` on so(3).
    fn ad(&self, d: &[f64], v: &[f64], out: &mut [f64; 6]) {
        let v3 = |x: &[f64]| nalgebra::Vector3::new(get(x, 0), get(x, 1), get(x, 2));
        let w = v3(d).cross(&v3(v));
        *out = [w.x, w.y, w.z, 0.0, 0.0, 0.0];
    }
}
