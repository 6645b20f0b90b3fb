use super::Transform;
use super::motion::{Force, Motion};
use super::transform::{mul_mm, mul_mv};
use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3};

/// The absolute tolerance of [`SpatialInertia::validate`], kg·m²: a principal moment, an
/// asymmetry or a triangle-inequality defect below it is round-off, not a physical error.
/// 1e-12 kg·m² is a 1 g body with a 30 µm radius of gyration: nothing a robot link has.
///
/// ```
/// assert!(nullspace::spatial::INERTIA_FLOOR < 1e-9 && nullspace::spatial::INERTIA_FLOOR > 1e-18);
/// ```
pub const INERTIA_FLOOR: f64 = 1e-12;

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
    /// `I · m`: the momentum of a body moving with `m`, both in the body frame at its
    /// origin: `(m v − h × ω, h × v + I_o ω)` with `h = m c`, `I_o = I_c − m [c]×²`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use nullspace::spatial::{Motion, SpatialInertia};
    /// // 2 kg at 1 m along x, spinning about z at 1 rad/s: p = m ω × c = (0, 2, 0)
    /// let i = SpatialInertia { mass: 2.0, com: Vector3::x(), inertia_com: Matrix3::zeros() };
    /// let f = i.apply(&Motion::new(Vector3::zeros(), Vector3::z()));
    /// assert_eq!(f.lin, Vector3::new(0.0, 2.0, 0.0));
    /// assert_eq!(f.ang, Vector3::new(0.0, 0.0, 2.0)); // m |c|² ω
    /// ```
    pub fn apply(&self, m: &Motion) -> Force {
        WorldInertia::placed(self, &Transform::identity()).apply(m)
    }

    /// The 6×6 matrix `[m 1, −[h]×; [h]×, I_o]` about the body origin, `[linear; angular]`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use nullspace::spatial::{Motion, SpatialInertia};
    /// let i = SpatialInertia { mass: 2.0, com: Vector3::new(0.1, 0.2, 0.3), inertia_com: Matrix3::identity() };
    /// let m = Motion::new(Vector3::new(1.0, -1.0, 0.5), Vector3::new(0.2, 0.0, 1.0));
    /// assert!((i.matrix() * m.to6() - i.apply(&m).to6()).norm() < 1e-15);
    /// assert_eq!(i.matrix(), i.matrix().transpose());
    /// ```
    pub fn matrix(&self) -> Matrix6<f64> {
        WorldInertia::placed(self, &Transform::identity()).matrix()
    }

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
    /// (`I1 + I2 ≥ I3` for every permutation), no rotational inertia without mass. Returns
    /// the reason it fails.
    ///
    /// Tolerance: `max(1e-9 · largest principal moment, INERTIA_FLOOR)`. The relative part
    /// accepts URDF files rounded to a few digits (a thin rod with `ixx + iyy = izz` to
    /// rounding); the absolute floor [`INERTIA_FLOOR`] accepts the round-off-sized entries
    /// (1e-35 … 1e-18 kg·m²) that CAD exporters leave on massless or dummy links.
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
    /// // round-off (iCub's head: ixz = 2.4e-35) is below the floor
    /// let dust = SpatialInertia::from_urdf(1.3, &Transform::identity(), [0.0, 0.0, 2.4e-35, 0.0, 0.0, 0.0]);
    /// assert!(dust.validate().is_ok());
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
        let tol = (1e-9 * i.amax()).max(INERTIA_FLOOR);
        if asym > tol {
            return Err("inertia matrix is not symmetric".into());
        }
        let m = self.principal_moments();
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
        if self.mass == 0.0 && m[2] > tol {
            return Err(format!(
                "zero mass with non-zero rotational inertia (principal moments {:.6e}, {:.6e}, {:.6e})",
                m[0], m[1], m[2]
            ));
        }
        Ok(())
    }

    /// The principal moments of inertia about the COM (eigenvalues of the symmetric part of
    /// `inertia_com`), ascending, kg·m².
    ///
    /// ```
    /// use nullspace::spatial::{SpatialInertia, Transform};
    /// let i = SpatialInertia::from_urdf(1.0, &Transform::identity(), [3.0, 0.0, 0.0, 1.0, 0.0, 2.0]);
    /// let m = i.principal_moments();
    /// assert!((m[0] - 1.0).abs() < 1e-12 && (m[2] - 3.0).abs() < 1e-12);
    /// ```
    pub fn principal_moments(&self) -> [f64; 3] {
        let sym = (self.inertia_com + self.inertia_com.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym).eigenvalues;
        let mut m = [eig[0], eig[1], eig[2]];
        m.sort_by(|a, b| a.total_cmp(b));
        m
    }

    /// The nearest physically consistent inertia, keeping the mass and the COM.
    ///
    /// The rotational inertia about the COM is `I = tr(Σ) 1 − Σ` with `Σ = ∫ r rᵀ dm` the
    /// second moment of the mass distribution, and `I` is physical (positive semi-definite,
    /// triangle inequality) exactly when `Σ ⪰ 0` (Wensing, Kim, Slotine, "Linear matrix
    /// inequalities for physically consistent inertial parameter identification", IEEE RA-L
    /// 2018). The projection takes `Σ = ½ tr(I) 1 − I` of the symmetric part of `I`, clamps
    /// its negative eigenvalues to zero (the Frobenius-nearest positive semi-definite `Σ`)
    /// and maps back. A negative mass becomes 0, and a body without mass keeps no rotational
    /// inertia. A physical inertia is returned unchanged up to round-off.
    ///
    /// ```
    /// use nullspace::spatial::{SpatialInertia, Transform};
    /// // PR2's sensor mount: 1e-3 + 1e-3 < 1e-2
    /// let bad = SpatialInertia::from_urdf(0.05, &Transform::identity(), [1e-3, 0.0, 0.0, 1e-3, 0.0, 1e-2]);
    /// let fixed = bad.nearest_physical();
    /// assert!(bad.validate().is_err() && fixed.validate().is_ok());
    /// assert_eq!((fixed.mass, fixed.com), (bad.mass, bad.com));
    /// ```
    pub fn nearest_physical(&self) -> SpatialInertia {
        let mass = if self.mass > 0.0 { self.mass } else { 0.0 };
        if mass == 0.0 {
            return SpatialInertia {
                mass,
                com: self.com,
                inertia_com: Matrix3::zeros(),
            };
        }
        let sym = (self.inertia_com + self.inertia_com.transpose()) * 0.5;
        let sigma = Matrix3::identity() * (0.5 * sym.trace()) - sym;
        let eig = SymmetricEigen::new(sigma);
        let clamped = eig.eigenvalues.map(|x| x.max(0.0));
        let sigma =
            eig.eigenvectors * Matrix3::from_diagonal(&clamped) * eig.eigenvectors.transpose();
        let inertia = Matrix3::identity() * sigma.trace() - sigma;
        SpatialInertia {
            mass,
            com: self.com,
            inertia_com: (inertia + inertia.transpose()) * 0.5,
        }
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

/// The world form of a [`SpatialInertia`], for the dynamics kernels: the body's spatial
/// inertia in the world frame at the world origin,
/// `I = [[m 1, −[h]×], [[h]×, I_o]]` with `h = m c` (first moment, `c` the centre of mass)
/// and `I_o = I_c + m([c]×)ᵀ[c]×` the rotational inertia about the world origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WorldInertia {
    /// Mass `m`, kg.
    pub m: f64,
    /// First moment `h = m c`, kg·m.
    pub h: Vector3<f64>,
    /// Rotational inertia `I_o` about the world origin, kg·m².
    pub io: Matrix3<f64>,
}

impl Default for WorldInertia {
    fn default() -> Self {
        WorldInertia {
            m: 0.0,
            h: Vector3::zeros(),
            io: Matrix3::zeros(),
        }
    }
}

impl WorldInertia {
    /// The inertia of a body placed at `world_from_body`:
    /// `I_o = R I_c Rᵀ + m (|c|² 1 − c cᵀ)`, `h = m c`, `c = R com + p`; the symmetric
    /// product is formed from its six distinct entries.
    #[inline(always)]
    pub fn placed(inertia: &SpatialInertia, world_from_body: &Transform) -> Self {
        let rot = &world_from_body.rotation;
        let c = world_from_body.transform_point(&inertia.com);
        let m = inertia.mass;
        // A = R I_c, then (A Rᵀ)_ij = Σ_k A_ik R_jk (row i of A with row j of R)
        let a = mul_mm(rot, &inertia.inertia_com);
        let row = |x: &Matrix3<f64>, i: usize| Vector3::new(x[(i, 0)], x[(i, 1)], x[(i, 2)]);
        let (a0, a1, a2) = (row(&a, 0), row(&a, 1), row(&a, 2));
        let (r0, r1, r2) = (row(rot, 0), row(rot, 1), row(rot, 2));
        let h = c * m;
        let cc = c.dot(&c) * m;
        let xx = a0.dot(&r0) + cc - h.x * c.x;
        let yy = a1.dot(&r1) + cc - h.y * c.y;
        let zz = a2.dot(&r2) + cc - h.z * c.z;
        let xy = a0.dot(&r1) - h.x * c.y;
        let xz = a0.dot(&r2) - h.x * c.z;
        let yz = a1.dot(&r2) - h.y * c.z;
        WorldInertia {
            m,
            h,
            io: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }

    /// The packed form `[m, h (3), I_o: xx, yy, zz, xy, xz, yz]` (see [`super::packed`]).
    #[inline(always)]
    pub fn packed(&self) -> [f64; 10] {
        let (h, io) = (&self.h, &self.io);
        [
            self.m,
            h.x,
            h.y,
            h.z,
            io[(0, 0)],
            io[(1, 1)],
            io[(2, 2)],
            io[(0, 1)],
            io[(0, 2)],
            io[(1, 2)],
        ]
    }

    /// `I · x`, the momentum of motion `x`.
    #[inline(always)]
    pub fn apply(&self, x: &Motion) -> Force {
        Force {
            lin: x.lin * self.m - self.h.cross(&x.ang),
            ang: self.h.cross(&x.lin) + mul_mv(&self.io, &x.ang),
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, other: &WorldInertia) {
        self.m += other.m;
        self.h += other.h;
        self.io += other.io;
    }

    /// The 6×6 matrix.
    #[inline(always)]
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        let h = &self.h;
        for i in 0..3 {
            out[(i, i)] = self.m;
            for j in 0..3 {
                out[(3 + i, 3 + j)] = self.io[(i, j)];
            }
        }
        // top-right −[h]×, bottom-left [h]×
        let hx = super::skew(h);
        for i in 0..3 {
            for j in 0..3 {
                out[(i, 3 + j)] = -hx[(i, j)];
                out[(3 + i, j)] = hx[(i, j)];
            }
        }
        out
    }
}
