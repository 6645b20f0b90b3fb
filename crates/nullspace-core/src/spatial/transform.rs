use super::{rotation_from_rpy, rpy_from_rotation};
use nalgebra::{Matrix3, Vector3};
use std::ops::Mul;

/// A rigid placement `a_from_b`: rotation `R` (axes of `b` in `a`) and translation `p`
/// (origin of `b` in `a`), `x_a = R x_b + p` (Pinocchio's `SE3`; see `docs/conventions.md`).
/// `*` composes, `a_from_c = a_from_b * b_from_c`.
///
/// # Examples
///
/// ```
/// use nalgebra::Vector3;
/// use nullspace::spatial::Transform;
/// let a_from_b = Transform::from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
/// let b_from_c = Transform::from_translation([0.0, 2.0, 0.0]);
/// let a_from_c = a_from_b * b_from_c;
/// // c's origin is 2 m along b's y axis, which is a's −x axis
/// assert!((a_from_c.translation - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
/// assert_eq!(a_from_c, a_from_b.compose(&b_from_c));
/// assert!((a_from_b.rpy()[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// assert_eq!(Transform::default(), Transform::identity());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Rotation matrix; its columns are the axes of the child frame in the parent frame.
    pub rotation: Matrix3<f64>,
    /// Origin of the child frame in the parent frame, m.
    pub translation: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity placement.
    ///
    /// ```
    /// assert!(nullspace::spatial::Transform::identity().is_identity(0.0));
    /// ```
    pub fn identity() -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A placement from a rotation and a translation.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// let t = nullspace::spatial::Transform::new(Matrix3::identity(), Vector3::new(0.0, 0.0, 1.0));
    /// assert_eq!(t, nullspace::spatial::Transform::from_translation([0.0, 0.0, 1.0]));
    /// ```
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Transform {
            rotation,
            translation,
        }
    }

    /// A placement from URDF's `xyz` (m) and `rpy` (rad, `R = Rz(yaw) Ry(pitch) Rx(roll)`).
    ///
    /// ```
    /// use nullspace::spatial::{rotation_from_rpy, Transform};
    /// let t = Transform::from_xyz_rpy([0.1, 0.2, 0.3], [0.4, 0.5, 0.6]);
    /// assert_eq!(t.rotation, rotation_from_rpy(0.4, 0.5, 0.6));
    /// assert_eq!(t.translation.z, 0.3);
    /// ```
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Transform {
            rotation: rotation_from_rpy(rpy[0], rpy[1], rpy[2]),
            translation: Vector3::from(xyz),
        }
    }

    /// A pure translation (m).
    ///
    /// ```
    /// let t = nullspace::spatial::Transform::from_translation([1.0, 2.0, 3.0]);
    /// assert_eq!(t.inverse().translation.x, -1.0);
    /// ```
    pub fn from_translation(xyz: [f64; 3]) -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::from(xyz),
        }
    }

    /// The roll-pitch-yaw angles of the rotation (see [`crate::spatial::rpy_from_rotation`]).
    ///
    /// ```
    /// let t = nullspace::spatial::Transform::from_xyz_rpy([0.0; 3], [0.1, 0.2, 0.3]);
    /// assert!(t.rpy().iter().zip([0.1, 0.2, 0.3]).all(|(a, b)| (a - b).abs() < 1e-12));
    /// ```
    pub fn rpy(&self) -> [f64; 3] {
        rpy_from_rotation(&self.rotation)
    }

    /// The inverse placement `b_from_a = (Rᵀ, −Rᵀ p)`.
    ///
    /// ```
    /// use nullspace::spatial::Transform;
    /// let t = Transform::from_xyz_rpy([1.0, -2.0, 0.5], [0.3, 0.2, -1.0]);
    /// assert!((t.inverse() * t).is_identity(1e-15));
    /// ```
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Transform {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Maps a point given in the child frame to the parent frame: `x_a = R x_b + p`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let t = nullspace::spatial::Transform::from_translation([1.0, 0.0, 0.0]);
    /// assert_eq!(t.transform_point(&Vector3::new(0.0, 1.0, 0.0)), Vector3::new(1.0, 1.0, 0.0));
    /// ```
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        mul_mv(&self.rotation, p) + self.translation
    }

    /// `self * other`, written out for speed: `(R₁R₂, R₁p₂ + p₁)`.
    ///
    /// ```
    /// use nullspace::spatial::Transform;
    /// let a = Transform::from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    /// let b = Transform::from_translation([0.0, 1.0, 0.0]);
    /// assert_eq!(a.compose(&b), &a * &b);
    /// ```
    #[inline(always)]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: mul_mm(&self.rotation, &other.rotation),
            translation: mul_mv(&self.rotation, &other.translation) + self.translation,
        }
    }

    /// True when the rotation is the identity and the translation zero, to `tol` (max-norm
    /// of `R − I` and of `p`).
    ///
    /// ```
    /// let t = nullspace::spatial::Transform::from_translation([1e-10, 0.0, 0.0]);
    /// assert!(t.is_identity(1e-9) && !t.is_identity(1e-11));
    /// ```
    pub fn is_identity(&self, tol: f64) -> bool {
        (self.rotation - Matrix3::identity()).amax() <= tol && self.translation.amax() <= tol
    }
}

impl Mul for Transform {
    type Output = Transform;
    fn mul(self, rhs: Transform) -> Transform {
        self.compose(&rhs)
    }
}

impl Mul<&Transform> for &Transform {
    type Output = Transform;
    fn mul(self, rhs: &Transform) -> Transform {
        self.compose(rhs)
    }
}

/// Where a fixed placement `b` (a joint origin) has exact zeros, found once. Most joint
/// origins of URDF files turn about one coordinate axis or not at all (their rotation keeps
/// one axis `k`: column `k` is zero off the diagonal and the other two columns are zero in
/// row `k`) and move along one or two axes, so that `a · b` needs about half of the products
/// of the general case: [`ZeroPattern::compose`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ZeroPattern {
    /// The axis `k` the rotation keeps (0, 1, 2), or 3 for a general rotation.
    kept: u8,
    /// Bit `j` set when entry `j` of the translation is non-zero.
    translation: u8,
}

impl Default for ZeroPattern {
    /// No known zero: the general product.
    fn default() -> Self {
        ZeroPattern {
            kept: 3,
            translation: 7,
        }
    }
}

impl ZeroPattern {
    /// The pattern of `b`'s rotation and translation.
    pub(crate) fn of(b: &Transform) -> Self {
        let r = &b.rotation;
        let zero = |i: usize, j: usize| r[(i, j)] == 0.0;
        let kept = (0..3u8)
            .find(|&k| {
                let k = k as usize;
                (0..3).all(|j| j == k || (zero(j, k) && zero(k, j)))
            })
            .unwrap_or(3);
        let p = b.translation;
        let translation = (0..3).fold(0u8, |m, j| if p[j] != 0.0 { m | 1 << j } else { m });
        ZeroPattern { kept, translation }
    }

    /// `a · b` for the `b` of this pattern, the terms of its zero entries left out: the
    /// same sums in the same order as [`Transform::compose`] (two terms may be swapped, an
    /// exact operation), so the same values up to the sign of a zero.
    #[inline(always)]
    pub(crate) fn compose(self, a: &Transform, b: &Transform) -> Transform {
        let rotation = match self.kept {
            0 => keeping::<1, 2, 0>(&a.rotation, &b.rotation),
            1 => keeping::<2, 0, 1>(&a.rotation, &b.rotation),
            2 => keeping::<0, 1, 2>(&a.rotation, &b.rotation),
            _ => mul_mm(&a.rotation, &b.rotation),
        };
        let ra = a.rotation.as_slice();
        let cols = [
            [ra[0], ra[1], ra[2]],
            [ra[3], ra[4], ra[5]],
            [ra[6], ra[7], ra[8]],
        ];
        let p = b.translation;
        let t = combine(self.translation, [p.x, p.y, p.z], &cols);
        Transform {
            rotation,
            translation: Vector3::new(
                t[0] + a.translation.x,
                t[1] + a.translation.y,
                t[2] + a.translation.z,
            ),
        }
    }
}

/// `a · b` for a `b` that keeps axis `K` (columns `I`, `J` in the plane of `I` and `J`):
/// `col_I = a_I b_II + a_J b_JI`, `col_J = a_I b_IJ + a_J b_JJ`, `col_K = a_K b_KK`.
#[inline(always)]
fn keeping<const I: usize, const J: usize, const K: usize>(
    a: &Matrix3<f64>,
    b: &Matrix3<f64>,
) -> Matrix3<f64> {
    let (a, b) = (a.as_slice(), b.as_slice());
    let mut out = [0.0; 9];
    let (bii, bji, bij, bjj, bkk) = (
        b[I + 3 * I],
        b[J + 3 * I],
        b[I + 3 * J],
        b[J + 3 * J],
        b[K + 3 * K],
    );
    for r in 0..3 {
        let (ai, aj) = (a[r + 3 * I], a[r + 3 * J]);
        out[r + 3 * I] = ai * bii + aj * bji;
        out[r + 3 * J] = ai * bij + aj * bjj;
        out[r + 3 * K] = a[r + 3 * K] * bkk;
    }
    Matrix3::from_column_slice(&out)
}

/// `Σ_j w_j cols_j` over the bits `j` of `mask`, in ascending `j`.
#[inline(always)]
fn combine(mask: u8, w: [f64; 3], cols: &[[f64; 3]; 3]) -> [f64; 3] {
    let term = |j: usize| {
        let c = cols[j];
        [w[j] * c[0], w[j] * c[1], w[j] * c[2]]
    };
    let add = |a: [f64; 3], b: [f64; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    match mask & 7 {
        0 => [0.0; 3],
        1 => term(0),
        2 => term(1),
        3 => add(term(0), term(1)),
        4 => term(2),
        5 => add(term(0), term(2)),
        6 => add(term(1), term(2)),
        _ => add(add(term(0), term(1)), term(2)),
    }
}

/// 3×3 product, unrolled (nalgebra's generic product is slower at this size).
#[inline(always)]
pub(crate) fn mul_mm(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    let a = a.as_slice();
    let b = b.as_slice();
    // column-major: a[r + 3c]
    let mut out = [0.0; 9];
    for c in 0..3 {
        let (b0, b1, b2) = (b[3 * c], b[3 * c + 1], b[3 * c + 2]);
        for r in 0..3 {
            out[r + 3 * c] = a[r] * b0 + a[r + 3] * b1 + a[r + 6] * b2;
        }
    }
    Matrix3::from_column_slice(&out)
}

/// 3×3 matrix times vector, unrolled.
#[inline(always)]
pub(crate) fn mul_mv(a: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let a = a.as_slice();
    Vector3::new(
        a[0] * v.x + a[3] * v.y + a[6] * v.z,
        a[1] * v.x + a[4] * v.y + a[7] * v.z,
        a[2] * v.x + a[5] * v.y + a[8] * v.z,
    )
}
