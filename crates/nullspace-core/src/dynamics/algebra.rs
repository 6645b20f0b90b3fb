//! Spatial vectors in the WORLD convention, for the dynamics kernels.
//!
//! Every spatial quantity here is expressed in world axes at the world origin (Featherstone,
//! *Rigid Body Dynamics Algorithms*, 2008, §2; Pinocchio's `WORLD` convention), ordered
//! `[linear; angular]`:
//!
//! * a motion `m = (v, ω)`: `v` is the velocity of the body point passing through the world
//!   origin, `ω` the angular velocity;
//! * a force `f = (n, τ)`: `n` the resultant, `τ` the moment about the world origin.
//!
//! Cross products: `m × m' = (ω × v' + v × ω', ω × ω')` and
//! `m ×* f = (ω × n, ω × τ + v × n)`; the pairing `m · f = v·n + ω·τ` is the power.
//!
//! Since the frame is fixed, a body's inertia in it changes with the configuration but
//! composite and articulated inertias are plain sums, with no transforms between bodies.

use crate::spatial::transform::{mul_mm, mul_mv};
use crate::spatial::{SpatialInertia, Transform};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// `a b + c`, fused when the target has FMA (a `-C target-cpu=native` build), else plain.
#[inline(always)]
pub(crate) fn fma(a: f64, b: f64, c: f64) -> f64 {
    if cfg!(target_feature = "fma") {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// `a · b` for 3-vectors as arrays, with [`fma`].
#[inline(always)]
pub(crate) fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    fma(a[0], b[0], fma(a[1], b[1], a[2] * b[2]))
}

/// A spatial motion (velocity or acceleration), world convention.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Motion {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

/// A spatial force, world convention.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Force {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

impl Motion {
    #[inline(always)]
    pub fn zero() -> Self {
        Motion {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }

    /// `self · s`.
    #[inline(always)]
    pub fn scaled(&self, s: f64) -> Motion {
        Motion {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }

    /// `self + other · s`.
    #[inline(always)]
    pub fn add_scaled(&self, other: &Motion, s: f64) -> Motion {
        Motion {
            lin: self.lin + other.lin * s,
            ang: self.ang + other.ang * s,
        }
    }

    #[inline(always)]
    pub fn add(&self, other: &Motion) -> Motion {
        Motion {
            lin: self.lin + other.lin,
            ang: self.ang + other.ang,
        }
    }

    /// Motion cross product `self × m`.
    #[inline(always)]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }

    /// Force cross product `self ×* f`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        }
    }

    /// The power pairing `self · f`.
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }

    /// As a 6-vector `[lin; ang]`.
    #[inline(always)]
    pub fn to6(self) -> nalgebra::Vector6<f64> {
        nalgebra::Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }

    /// The motion subspace of a joint in the world: revolute `(p × a, a)`, prismatic
    /// `(a, 0)`, with `a` the world axis and `p` the joint origin.
    #[inline(always)]
    pub fn joint_axis(rotational: bool, axis: &Vector3<f64>, origin: &Vector3<f64>) -> Motion {
        if rotational {
            Motion {
                lin: origin.cross(axis),
                ang: *axis,
            }
        } else {
            Motion {
                lin: *axis,
                ang: Vector3::zeros(),
            }
        }
    }
}

impl Force {
    #[inline(always)]
    pub fn zero() -> Self {
        Force {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }

    #[inline(always)]
    pub fn add(&self, other: &Force) -> Force {
        Force {
            lin: self.lin + other.lin,
            ang: self.ang + other.ang,
        }
    }

    #[inline(always)]
    pub fn add_scaled(&self, other: &Force, s: f64) -> Force {
        Force {
            lin: self.lin + other.lin * s,
            ang: self.ang + other.ang * s,
        }
    }

    #[inline(always)]
    pub fn from6(v: &nalgebra::Vector6<f64>) -> Force {
        Force {
            lin: Vector3::new(v[0], v[1], v[2]),
            ang: Vector3::new(v[3], v[4], v[5]),
        }
    }

    #[inline(always)]
    pub fn to6(self) -> nalgebra::Vector6<f64> {
        nalgebra::Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
}

/// A rigid body's spatial inertia in the world frame at the world origin:
/// `I = [[m 1, −[h]×], [[h]×, I_o]]` with `h = m c` (first moment, `c` the centre of mass)
/// and `I_o = I_c + m([c]×)ᵀ[c]×` the rotational inertia about the world origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WorldInertia {
    pub m: f64,
    pub h: Vector3<f64>,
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
        let hx = crate::spatial::skew(h);
        for i in 0..3 {
            for j in 0..3 {
                out[(i, 3 + j)] = -hx[(i, j)];
                out[(3 + i, j)] = hx[(i, j)];
            }
        }
        out
    }
}

/// `M · s` for a 6×6 matrix and a motion, as a force.
#[inline(always)]
pub(crate) fn mat6_apply(m: &Matrix6<f64>, s: &Motion) -> Force {
    Force::from6(&(m * s.to6()))
}
