use super::Transform;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Inertial parameters of a rigid body: mass, centre of mass, and the 3×3 rotational inertia
/// about the centre of mass, all in the body's frame (SI: kg, m, kg·m²). As a 6×6 spatial
/// inertia about the body origin (Featherstone 2008, ch. 2) it is
/// `[m I, −m[c]×; m[c]×, I_c − m[c]×²]` in `[linear; angular]` order.
///
/// # Examples
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use nullspace::spatial::{SpatialInertia, Transform};
/// // two 1 kg point masses 1 m apart: 0.5 kg·m² about any axis through their middle
/// let point = |x: f64| SpatialInertia { mass: 1.0, com: Vector3::new(x, 0.0, 0.0), inertia_com: Matrix3::zeros() };
/// let pair = point(-0.5).combined(&point(0.5));
/// assert_eq!(pair.mass, 2.0);
/// assert!((pair.inertia_com[(1, 1)] - 0.5).abs() < 1e-15 && pair.inertia_com[(0, 0)] == 0.0);
/// assert!(pair.validate().is_ok());
/// assert_eq!(SpatialInertia::default(), SpatialInertia::zero());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body axes, kg·m².
    pub inertia_com: Matrix3<f64>,
}

impl Default for SpatialInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl SpatialInertia {
    /// The inertia of nothing (a massless frame).
    ///
    /// ```
    /// let z = nullspace::spatial::SpatialInertia::zero();
    /// assert_eq!(z.mass, 0.0);
    /// assert!(z.validate().is_ok());
    /// ```
    pub fn zero() -> Self {
        SpatialInertia {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    /// From URDF-style parameters: the six distinct entries `(ixx, ixy, ixz, iyy, iyz, izz)` of
    /// the inertia about the COM, expressed in axes rotated by `com_frame` from the body frame
    /// (URDF's `<inertial><origin>`): `I_c = R I_local Rᵀ`, `c = p`.
    ///
    /// ```
    /// use nullspace::spatial::{SpatialInertia, Transform};
    /// // a body whose principal axes are turned 90° about z: ixx and iyy swap
    /// let frame = Transform::from_xyz_rpy([0.0, 0.0, 0.1], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
    /// let i = SpatialInertia::from_urdf(2.0, &frame, [1.0, 0.0, 0.0, 3.0, 0.0, 3.5]);
    /// assert!((i.inertia_com[(0, 0)] - 3.0).abs() < 1e-12 && (i.inertia_com[(1, 1)] - 1.0).abs() < 1e-12);
    /// assert_eq!(i.com.z, 0.1);
    /// ```
    pub fn from_urdf(mass: f64, com_frame: &Transform, six: [f64; 6]) -> Self {
        let [ixx, ixy, ixz, iyy, iyz, izz] = six;
        let i_local = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let r = com_frame.rotation;
        SpatialInertia {
            mass,
            com: com_frame.translation,
            inertia_com: r * i_local * r.transpose(),
        }
    }

    /// Checks physical validity: finite, mass ≥ 0, inertia symmetric and positive
    /// semi-definite, principal moments satisfying the triangle inequality
    /// (`I1 + I2 ≥ I3` for every permutation). Returns the reason it fails.
    ///
    /// Tolerance: 1e-9 relative to the largest principal moment (URDF files round to a few
    /// digits, so a thin rod with `ixx + iyy = izz` to rounding is accepted).
    ///
    /// # Errors
    ///
    /// The reason, in words, when the parameters are not physical.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::spatial::{SpatialInertia, Transform};
    /// let ok = SpatialInertia::from_urdf(1.0, &Transform::identity(), [1.0, 0.0, 0.0, 1.0, 0.0, 1.0]);
    /// assert!(ok.validate().is_ok());
    /// let bad = SpatialInertia::from_urdf(1.0, &Transform::identity(), [1.0, 0.0, 0.0, 1.0, 0.0, 3.0]);
    /// assert!(bad.validate().unwrap_err().contains("triangle inequality"));
    /// ```
    pub fn validate(&self) -> Result<(), String> {
        let all = std::iter::once(self.mass)
            .chain(self.com.iter().copied())
            .chain(self.inertia_com.iter().copied());
        if all.into_iter().any(|x| !x.is_finite()) {
            return Err("a value is not finite".into());
        }
        if self.mass < 0.0 {
            return Err(format!("negative mass {}", self.mass));
        }
        let i = &self.inertia_com;
        let asym = (i - i.transpose()).amax();
        let scale = i.amax().max(f64::MIN_POSITIVE);
        if asym > 1e-9 * scale {
            return Err("inertia matrix is not symmetric".into());
        }
        let eig = SymmetricEigen::new(*i).eigenvalues;
        let tol = 1e-9 * scale;
        let mut m = [eig[0], eig[1], eig[2]];
        m.sort_by(|a, b| a.total_cmp(b));
        if m[0] < -tol {
            return Err(format!(
                "inertia matrix is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e})",
                m[0], m[1], m[2]
            ));
        }
        if m[0] + m[1] < m[2] - tol {
            return Err(format!(
                "principal moments {:.6e}, {:.6e}, {:.6e} violate the triangle inequality ({:.6e} + {:.6e} < {:.6e})",
                m[0], m[1], m[2], m[0], m[1], m[2]
            ));
        }
        if self.mass == 0.0 && m[2] > tol.max(1e-300) {
            return Err("zero mass with non-zero rotational inertia".into());
        }
        Ok(())
    }

    /// The same body seen from a parent frame: `parent_from_body` maps body coordinates to
    /// parent coordinates: `c' = R c + p`, `I_c' = R I_c Rᵀ`.
    ///
    /// ```
    /// use nullspace::spatial::{SpatialInertia, Transform};
    /// let body = SpatialInertia::from_urdf(1.0, &Transform::from_translation([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0, 2.0, 0.0, 3.0]);
    /// let seen = body.transformed(&Transform::from_xyz_rpy([0.0; 3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]));
    /// assert!((seen.com.y - 1.0).abs() < 1e-15 && (seen.inertia_com[(0, 0)] - 2.0).abs() < 1e-15);
    /// ```
    pub fn transformed(&self, parent_from_body: &Transform) -> Self {
        let r = parent_from_body.rotation;
        SpatialInertia {
            mass: self.mass,
            com: parent_from_body.transform_point(&self.com),
            inertia_com: r * self.inertia_com * r.transpose(),
        }
    }

    /// The inertia of two bodies rigidly joined, both expressed in the same frame
    /// (parallel-axis theorem about the combined COM):
    /// `m = m₁ + m₂`, `c = (m₁c₁ + m₂c₂)/m`, `I = Σ I_k + m_k (|d_k|² I₃ − d_k d_kᵀ)`, `d_k = c_k − c`.
    ///
    /// ```
    /// use nullspace::spatial::{SpatialInertia, Transform};
    /// let a = SpatialInertia::from_urdf(1.0, &Transform::from_translation([0.0, 0.0, 1.0]), [0.0; 6]);
    /// let b = SpatialInertia::from_urdf(3.0, &Transform::identity(), [0.0; 6]);
    /// let ab = a.combined(&b);
    /// assert_eq!(ab.mass, 4.0);
    /// assert!((ab.com.z - 0.25).abs() < 1e-15);
    /// ```
    pub fn combined(&self, other: &SpatialInertia) -> Self {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return SpatialInertia {
                mass: 0.0,
                com: Vector3::zeros(),
                inertia_com: self.inertia_com + other.inertia_com,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &SpatialInertia| {
            let d = b.com - com;
            (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * b.mass
        };
        SpatialInertia {
            mass,
            com,
            inertia_com: self.inertia_com + shift(self) + other.inertia_com + shift(other),
        }
    }
}
