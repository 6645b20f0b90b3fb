//! Rigid-body geometry and the one spatial algebra of the library: placements (SE(3),
//! [`Transform`], with [`Transform::act_motion`] / [`Transform::act_force`]), spatial
//! [`Motion`] and [`Force`] vectors with their cross products and power pairing, the one
//! inertia type [`SpatialInertia`] (with `I · m` as [`SpatialInertia::apply`]), and the small
//! rotation helpers the kinematics needs. The dynamics kernels use these same types, in the
//! world frame at the world origin.
//!
//! A [`Transform`] `a_from_b` maps coordinates in frame `b` to frame `a`:
//! `x_a = R x_b + p`, with `R` the axes of `b` written in `a` (its columns) and `p` the origin
//! of `b` in `a`. Composition reads right to left: `a_from_c = a_from_b * b_from_c`.
//!
//! # Examples
//!
//! ```
//! use nalgebra::Vector3;
//! use nullspace::spatial::{rotation_about_axis, Transform};
//! let quarter = std::f64::consts::FRAC_PI_2;
//! let a_from_b = Transform::new(rotation_about_axis(&Vector3::z(), quarter), Vector3::x());
//! // the x axis of b is the y axis of a; the origin of b sits at (1, 0, 0)
//! let x = a_from_b.transform_point(&Vector3::x());
//! assert!((x - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
//! assert!((a_from_b * a_from_b.inverse()).is_identity(1e-15));
//! ```

mod inertia;
pub mod motion;
pub(crate) mod packed;
mod sincos;
pub(crate) use sincos::sin_cos_lanes;
pub(crate) mod transform;

pub(crate) use inertia::WorldInertia;
pub use inertia::{INERTIA_FLOOR, SpatialInertia};
pub use motion::{Force, Motion};
pub use transform::Transform;

use nalgebra::{Matrix3, Vector3};

/// `(sin x, cos x)` in one call, inline: a Cody–Waite reduction to `[−π/4, π/4]` and the
/// Taylor series there, within 1.2·10⁻¹⁶ of the C library's `sincos` (equations and accuracy
/// in `spatial/sincos.rs`); arguments beyond 10⁵ in magnitude, NaN and ±∞ go to
/// [`f64::sin_cos`].
///
/// # Examples
///
/// ```
/// let (s, c) = nullspace::spatial::sin_cos(0.3);
/// assert!((s - 0.3f64.sin()).abs() < 1e-16 && (c - 0.3f64.cos()).abs() < 1e-16);
/// ```
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    sincos::sin_cos(x)
}

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`:
///
/// ```text
///        ⎡  0  −v_z  v_y ⎤
/// [v]× = ⎢ v_z   0  −v_x ⎥
///        ⎣−v_y  v_x   0  ⎦
/// ```
///
/// # Examples
///
/// ```
/// use nalgebra::Vector3;
/// let (v, w) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-0.5, 0.25, 4.0));
/// let k = nullspace::spatial::skew(&v);
/// assert_eq!(k * w, v.cross(&w));
/// assert_eq!(k.transpose(), -k);
/// ```
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation matrix from roll-pitch-yaw (URDF convention: `R = Rz(yaw) Ry(pitch) Rx(roll)`,
/// angles in rad; see `docs/conventions.md`).
///
/// # Examples
///
/// ```
/// use nalgebra::Vector3;
/// use nullspace::spatial::{rotation_about_axis, rotation_from_rpy};
/// let (r, p, y) = (0.1, -0.4, 2.0);
/// let expected = rotation_about_axis(&Vector3::z(), y)
///     * rotation_about_axis(&Vector3::y(), p)
///     * rotation_about_axis(&Vector3::x(), r);
/// assert!((rotation_from_rpy(r, p, y) - expected).amax() < 1e-15);
/// ```
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Roll-pitch-yaw of a rotation matrix, the inverse of [`rotation_from_rpy`] (pitch in
/// [−π/2, π/2]; at pitch = ±π/2 the roll is set to 0).
///
/// `pitch = atan2(−r₂₀, √(r₀₀² + r₁₀²))`, `roll = atan2(r₂₁, r₂₂)`, `yaw = atan2(r₁₀, r₀₀)`.
///
/// # Examples
///
/// ```
/// use nullspace::spatial::{rotation_from_rpy, rpy_from_rotation};
/// let rpy = rpy_from_rotation(&rotation_from_rpy(0.3, -1.2, 2.5));
/// assert!((rpy[0] - 0.3).abs() < 1e-12 && (rpy[1] + 1.2).abs() < 1e-12);
/// assert!((rpy[2] - 2.5).abs() < 1e-12);
/// ```
pub fn rpy_from_rotation(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r[(2, 0)]).atan2((r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt());
    if (r[(0, 0)].abs() + r[(1, 0)].abs()) < 1e-12 {
        // gimbal lock: only roll ± yaw is defined
        let yaw = (-r[(0, 1)]).atan2(r[(1, 1)]);
        [0.0, pitch, yaw]
    } else {
        let roll = r[(2, 1)].atan2(r[(2, 2)]);
        let yaw = r[(1, 0)].atan2(r[(0, 0)]);
        [roll, pitch, yaw]
    }
}

/// Rotation by `angle` (rad) about the unit vector `axis` (Rodrigues' formula):
/// `R = I + sin θ [a]× + (1 − cos θ) [a]×²`.
///
/// # Examples
///
/// ```
/// use nalgebra::Vector3;
/// let r = nullspace::spatial::rotation_about_axis(&Vector3::z(), std::f64::consts::FRAC_PI_2);
/// assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
/// ```
pub fn rotation_about_axis(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = sin_cos(angle);
    rotation_about_axis_sc(axis, s, c)
}

/// [`rotation_about_axis`] from the angle's sine `s` and cosine `c`.
#[inline]
pub(crate) fn rotation_about_axis_sc(axis: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// The rotation vector ω (axis·angle, |ω| ≤ π) with `exp([ω]×) = r`: the log map of SO(3),
/// `θ = acos((tr R − 1)/2)`, `ω = θ/(2 sin θ) (r₂₁ − r₁₂, r₀₂ − r₂₀, r₁₀ − r₀₁)`, with series
/// near θ = 0 and the symmetric part `R + I = 2aaᵀ` near θ = π.
///
/// # Examples
///
/// ```
/// use nalgebra::Vector3;
/// use nullspace::spatial::{log_rotation, rotation_about_axis};
/// let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
/// let w = log_rotation(&rotation_about_axis(&axis, 1.3));
/// assert!((w - axis * 1.3).norm() < 1e-12);
/// ```
pub fn log_rotation(r: &Matrix3<f64>) -> Vector3<f64> {
    let cos_theta = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let theta = cos_theta.acos();
    let w = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    if theta < 1e-6 {
        return w * 0.5 * (1.0 + theta * theta / 6.0);
    }
    if std::f64::consts::PI - theta < 1e-6 {
        // near π: take the axis from the symmetric part, R + I = 2 a aᵀ (θ = π)
        let b = (r + Matrix3::identity()) * 0.5;
        let mut col = 0;
        for i in 1..3 {
            if b[(i, i)] > b[(col, col)] {
                col = i;
            }
        }
        let mut a: Vector3<f64> = b.column(col).into();
        a /= b[(col, col)].max(0.0).sqrt().max(1e-300);
        if a.dot(&w) < 0.0 {
            a = -a;
        }
        return a.normalize() * theta;
    }
    w * (theta / (2.0 * theta.sin()))
}
