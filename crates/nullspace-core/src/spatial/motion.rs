//! Spatial motion and force vectors (Featherstone, *Rigid Body Dynamics Algorithms*, 2008,
//! ch. 2; Pinocchio's `MotionTpl`/`ForceTpl`), ordered `[linear; angular]`.
//!
//! Both are expressed in some frame `F` at its origin:
//!
//! * a motion `m = (v, ω)`: `v` the velocity of the body point passing through the origin of
//!   `F`, `ω` the angular velocity (a twist, or a spatial acceleration);
//! * a force `f = (n, τ)`: `n` the resultant, `τ` the moment about the origin of `F` (a
//!   wrench, or a momentum).
//!
//! ```text
//! m × m'  = (ω × v' + v × ω',  ω × ω')          motion cross product (crm)
//! m ×* f  = (ω × n,  ω × τ + v × n)            force cross product (crf = −crmᵀ)
//! m · f   = v·n + ω·τ                           power pairing
//! X m     = (R v + p × R ω,  R ω)               change of frame, X = a_from_b = (R, p)
//! X* f    = (R n,  R τ + p × R n)
//! ```
//!
//! with the identities `(X m)·(X* f) = m·f` (power does not depend on the frame) and
//! `m · (m' ×* f) = −(m' × m) · f` (the duality of the two cross products).
//!
//! The dynamics kernels keep every quantity in world axes at the world origin (the WORLD
//! convention), so that composite and articulated inertias add without transforms.
//!
//! # Examples
//!
//! ```
//! use nalgebra::Vector3;
//! use nullspace::spatial::{Force, Motion};
//! // spinning about z at 2 rad/s; a 1 N force along x acting at the origin
//! let m = Motion::new(Vector3::zeros(), Vector3::new(0.0, 0.0, 2.0));
//! let f = Force::new(Vector3::x(), Vector3::zeros());
//! assert_eq!(m.dot(&f), 0.0);
//! // the force rotates with the body: ω × n
//! assert_eq!(m.cross_force(&f).lin, Vector3::new(0.0, 2.0, 0.0));
//! ```

use super::Transform;
use super::transform::mul_mv;
use nalgebra::{Vector3, Vector6};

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

/// A spatial motion `(v, ω)` (twist or spatial acceleration); see the [module docs](self).
///
/// # Examples
///
/// ```
/// use nalgebra::Vector3;
/// use nullspace::spatial::Motion;
/// let m = Motion::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 1.0));
/// assert_eq!(m.to6().as_slice(), &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
/// assert_eq!(m.cross(&m), Motion::zero()); // m × m = 0
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Linear part `v`: velocity of the body point at the frame's origin, m/s (or m/s²).
    pub lin: Vector3<f64>,
    /// Angular part `ω`, rad/s (or rad/s²).
    pub ang: Vector3<f64>,
}

/// A spatial force `(n, τ)` (wrench or momentum); see the [module docs](self).
///
/// # Examples
///
/// ```
/// use nalgebra::{Vector3, Vector6};
/// use nullspace::spatial::Force;
/// let f = Force::from6(&Vector6::new(0.0, 0.0, -9.81, 0.0, 0.0, 0.0));
/// assert_eq!(f.lin, Vector3::new(0.0, 0.0, -9.81));
/// assert_eq!(f.add(&f).to6()[2], -19.62);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Resultant `n`, N.
    pub lin: Vector3<f64>,
    /// Moment `τ` about the frame's origin, N·m.
    pub ang: Vector3<f64>,
}

impl Motion {
    /// The motion `(lin, ang)`.
    ///
    /// ```
    /// let m = nullspace::spatial::Motion::new(nalgebra::Vector3::x(), nalgebra::Vector3::y());
    /// assert_eq!((m.lin.x, m.ang.y), (1.0, 1.0));
    /// ```
    #[inline(always)]
    pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
        Motion { lin, ang }
    }

    /// The zero motion.
    ///
    /// ```
    /// assert_eq!(nullspace::spatial::Motion::zero().to6().norm(), 0.0);
    /// ```
    #[inline(always)]
    pub fn zero() -> Self {
        Motion {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }

    /// From a 6-vector `[lin; ang]`.
    ///
    /// ```
    /// use nalgebra::Vector6;
    /// let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    /// assert_eq!(nullspace::spatial::Motion::from6(&v).to6(), v);
    /// ```
    #[inline(always)]
    pub fn from6(v: &Vector6<f64>) -> Motion {
        Motion {
            lin: Vector3::new(v[0], v[1], v[2]),
            ang: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// `self · s`.
    ///
    /// ```
    /// let m = nullspace::spatial::Motion::new(nalgebra::Vector3::x(), nalgebra::Vector3::z());
    /// assert_eq!(m.scaled(2.0).ang.z, 2.0);
    /// ```
    #[inline(always)]
    pub fn scaled(&self, s: f64) -> Motion {
        Motion {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }

    /// `self + other · s`.
    ///
    /// ```
    /// let m = nullspace::spatial::Motion::new(nalgebra::Vector3::x(), nalgebra::Vector3::z());
    /// assert_eq!(m.add_scaled(&m, -1.0), nullspace::spatial::Motion::zero());
    /// ```
    #[inline(always)]
    pub fn add_scaled(&self, other: &Motion, s: f64) -> Motion {
        Motion {
            lin: self.lin + other.lin * s,
            ang: self.ang + other.ang * s,
        }
    }

    /// `self + other`.
    ///
    /// ```
    /// let m = nullspace::spatial::Motion::new(nalgebra::Vector3::x(), nalgebra::Vector3::z());
    /// assert_eq!(m.add(&m), m.scaled(2.0));
    /// ```
    #[inline(always)]
    pub fn add(&self, other: &Motion) -> Motion {
        Motion {
            lin: self.lin + other.lin,
            ang: self.ang + other.ang,
        }
    }

    /// Motion cross product `self × m = (ω × v' + v × ω', ω × ω')`: the rate of change of
    /// `m` moving with velocity `self`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::spatial::Motion;
    /// let spin = Motion::new(Vector3::zeros(), Vector3::z());
    /// let axis = Motion::new(Vector3::zeros(), Vector3::x());
    /// assert_eq!(spin.cross(&axis).ang, Vector3::y()); // z × x = y
    /// ```
    #[inline(always)]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }

    /// Force cross product `self ×* f = (ω × n, ω × τ + v × n)`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::spatial::{Force, Motion};
    /// let spin = Motion::new(Vector3::zeros(), Vector3::z());
    /// let f = Force::new(Vector3::x(), Vector3::zeros());
    /// assert_eq!(spin.cross_force(&f).lin, Vector3::y());
    /// ```
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        }
    }

    /// The power pairing `self · f = v·n + ω·τ`, W.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::spatial::{Force, Motion};
    /// let m = Motion::new(Vector3::x(), Vector3::z());
    /// assert_eq!(m.dot(&Force::new(Vector3::x() * 3.0, Vector3::z() * 2.0)), 5.0);
    /// ```
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }

    /// As a 6-vector `[lin; ang]`.
    ///
    /// ```
    /// let m = nullspace::spatial::Motion::new(nalgebra::Vector3::x(), nalgebra::Vector3::z());
    /// assert_eq!(m.to6()[5], 1.0);
    /// ```
    #[inline(always)]
    pub fn to6(self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }

    /// The motion subspace of a one-DoF joint: revolute `(p × a, a)`, prismatic `(a, 0)`, with
    /// `a` the unit axis and `p` a point of the axis (both in the frame of the result).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::spatial::Motion;
    /// let s = Motion::joint_axis(true, &Vector3::z(), &Vector3::x());
    /// assert_eq!(s.lin, Vector3::new(0.0, -1.0, 0.0)); // x × z = −y
    /// assert_eq!(Motion::joint_axis(false, &Vector3::z(), &Vector3::x()).lin, Vector3::z());
    /// ```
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
    /// The force `(lin, ang)`.
    ///
    /// ```
    /// let f = nullspace::spatial::Force::new(nalgebra::Vector3::x(), nalgebra::Vector3::y());
    /// assert_eq!((f.lin.x, f.ang.y), (1.0, 1.0));
    /// ```
    #[inline(always)]
    pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
        Force { lin, ang }
    }

    /// The zero force.
    ///
    /// ```
    /// assert_eq!(nullspace::spatial::Force::zero().to6().norm(), 0.0);
    /// ```
    #[inline(always)]
    pub fn zero() -> Self {
        Force {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }

    /// `self + other`.
    ///
    /// ```
    /// let f = nullspace::spatial::Force::new(nalgebra::Vector3::x(), nalgebra::Vector3::y());
    /// assert_eq!(f.add(&f).lin.x, 2.0);
    /// ```
    #[inline(always)]
    pub fn add(&self, other: &Force) -> Force {
        Force {
            lin: self.lin + other.lin,
            ang: self.ang + other.ang,
        }
    }

    /// `self + other · s`.
    ///
    /// ```
    /// let f = nullspace::spatial::Force::new(nalgebra::Vector3::x(), nalgebra::Vector3::y());
    /// assert_eq!(f.add_scaled(&f, -1.0), nullspace::spatial::Force::zero());
    /// ```
    #[inline(always)]
    pub fn add_scaled(&self, other: &Force, s: f64) -> Force {
        Force {
            lin: self.lin + other.lin * s,
            ang: self.ang + other.ang * s,
        }
    }

    /// From a 6-vector `[lin; ang]`.
    ///
    /// ```
    /// use nalgebra::Vector6;
    /// let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    /// assert_eq!(nullspace::spatial::Force::from6(&v).to6(), v);
    /// ```
    #[inline(always)]
    pub fn from6(v: &Vector6<f64>) -> Force {
        Force {
            lin: Vector3::new(v[0], v[1], v[2]),
            ang: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// As a 6-vector `[lin; ang]`.
    ///
    /// ```
    /// let f = nullspace::spatial::Force::new(nalgebra::Vector3::x(), nalgebra::Vector3::z());
    /// assert_eq!(f.to6()[0], 1.0);
    /// ```
    #[inline(always)]
    pub fn to6(self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }
}

impl Transform {
    /// `X m` for `X = self = a_from_b`: a motion written in `b` rewritten in `a`,
    /// `(R v + p × R ω, R ω)`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::spatial::{Motion, Transform};
    /// // spinning about the z axis of b, whose origin is 1 m along x of a
    /// let a_from_b = Transform::new(nalgebra::Matrix3::identity(), Vector3::x());
    /// let m = a_from_b.act_motion(&Motion::new(Vector3::zeros(), Vector3::z()));
    /// assert_eq!(m.lin, Vector3::new(0.0, -1.0, 0.0)); // the point at a's origin moves along −y
    /// ```
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = mul_mv(&self.rotation, &m.ang);
        Motion {
            lin: mul_mv(&self.rotation, &m.lin) + self.translation.cross(&ang),
            ang,
        }
    }

    /// `X* f` for `X = self = a_from_b`: a force written in `b` rewritten in `a`,
    /// `(R n, R τ + p × R n)`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::spatial::{Force, Transform};
    /// // 1 N along y at b's origin, 1 m along x of a: a moment of 1 N·m about z of a
    /// let a_from_b = Transform::new(nalgebra::Matrix3::identity(), Vector3::x());
    /// let f = a_from_b.act_force(&Force::new(Vector3::y(), Vector3::zeros()));
    /// assert_eq!(f.ang, Vector3::z());
    /// ```
    #[inline(always)]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = mul_mv(&self.rotation, &f.lin);
        Force {
            lin,
            ang: mul_mv(&self.rotation, &f.ang) + self.translation.cross(&lin),
        }
    }
}
