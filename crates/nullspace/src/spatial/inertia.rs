use super::Transform;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Inertial parameters of a rigid body: mass, centre of mass, and the 3×3 rotational inertia
/// about the centre of mass, all in the body's frame.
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
    pub fn zero() -> Self {
        SpatialInertia {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
        }
    }

    /// From URDF-style parameters: the six distinct entries `(ixx, ixy, ixz, iyy, iyz, izz)` of
    /// the inertia about the COM, expressed in axes rotated by `com_frame` from the body frame.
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
    /// parent coordinates.
    pub fn transformed(&self, parent_from_body: &Transform) -> Self {
        let r = parent_from_body.rotation;
        SpatialInertia {
            mass: self.mass,
            com: parent_from_body.transform_point(&self.com),
            inertia_com: r * self.inertia_com * r.transpose(),
        }
    }

    /// The inertia of two bodies rigidly joined, both expressed in the same frame
    /// (parallel-axis theorem about the combined COM).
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
