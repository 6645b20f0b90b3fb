//! Joints as types: each kind of joint knows its configuration size `nq`, its velocity size
//! `nv`, its placement and motion subspace for a configuration, and the operations of its
//! configuration space (a Lie group): `integrate`, `difference`, `neutral`, `random`
//! (Pinocchio's `JointModel` and `LieGroup`, `joint-model-base.hpp`, `liegroup-base.hpp`).
//!
//! # Kinds
//!
//! | kind | q | v | placement `M_J(q)` | motion subspace `S` (joint frame, rows `[lin; ang]`) |
//! |---|---|---|---|---|
//! | revolute about `a` | θ | θ̇ | rotation by θ about `a` | `[0; a]` |
//! | prismatic along `a` | x | ẋ | translation `a x` | `[a; 0]` |
//! | spherical | unit quaternion `(qx, qy, qz, qw)` | ω in the child frame | `R(q)` | `[0; I₃]` |
//! | free-flyer | `(x, y, z, qx, qy, qz, qw)` | body twist `(v, ω)` in the child frame | `(R(q), p)` | `I₆` |
//! | planar | `(x, y, cos θ, sin θ)` | `(vx, vy, ω)` in the child frame | `(Rz(θ), (x, y, 0))` | `[e_x e_y 0; 0 0 e_z]` |
//!
//! The revolute and prismatic kinds keep a variant per coordinate axis (`RevoluteX`, …), so
//! that the kernels skip the general rotation: a `match` on a `Copy` enum, no dynamic
//! dispatch. The spherical joint uses Pinocchio's layout, so that states can be exchanged with
//! Pinocchio unchanged: `q = (qx, qy, qz, qw)`, `v` the angular velocity of the child in the
//! child frame. Its configuration space is SO(3):
//!
//! ```text
//! integrate(q, v)    = q ⊗ exp(v)            (right, local: Pinocchio's convention)
//! difference(q0, q1) = log(q0⁻¹ ⊗ q1)        (so integrate(q0, difference(q0, q1)) = q1)
//! ```
//!
//! with `exp(v) = (sin(|v|/2) v/|v|, cos(|v|/2))` and `log` its inverse on the shortest arc
//! (Solà, Deray, Atchuthan, *A micro Lie theory for state estimation in robotics*, 2018, §4).
//! The free-flyer's configuration space is SE(3), `integrate(q, v) = M(q) exp6(v)` and
//! `difference(q0, q1) = log6(M(q0)⁻¹ M(q1))` (Pinocchio's `SpecialEuclideanOperation`).
//! The planar joint's is SE(2) in the same way (`planar.rs`), with Pinocchio's layout
//! `q = (x, y, cos θ, sin θ)` (nq 4, nv 3), so that a mobile base's state is exchanged with
//! Pinocchio unchanged.
//! Because `S` is constant in the child frame, the world-frame columns move with the child
//! (`Ṡ = v × S`) and the joint adds no bias acceleration (`c_J = 0`), as for 1-DoF joints: the
//! recursions of the kernels are unchanged, they loop over `nv` columns.
//!
//! # Examples
//!
//! ```
//! use nullspace::model::JointModel;
//! let s = JointModel::Spherical;
//! assert_eq!((s.nq(), s.nv()), (4, 3));
//! let mut q = [0.0; 4];
//! s.neutral(&mut q);
//! assert_eq!(q, [0.0, 0.0, 0.0, 1.0]);
//! let mut q1 = [0.0; 4];
//! s.integrate(&q, &[0.0, 0.0, std::f64::consts::FRAC_PI_2], &mut q1); // a quarter turn about z
//! let r = s.placement(&q1).rotation;
//! assert!((r[(1, 0)] - 1.0).abs() < 1e-15); // x is carried onto y
//! let mut v = [0.0; 3];
//! s.difference(&q, &q1, &mut v);
//! assert!((v[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
//! ```

pub(crate) mod free_flyer;
pub(crate) mod planar;
pub(crate) mod spherical;

use crate::spatial::{Transform, rotation_about_axis, sin_cos};
use nalgebra::{Matrix3, Vector3};

/// The kind of motion a joint allows, with its configuration space.
///
/// # Examples
///
/// ```
/// use nalgebra::Vector3;
/// use nullspace::model::JointModel;
/// assert_eq!(JointModel::revolute(Vector3::z()), JointModel::RevoluteZ);
/// assert_eq!(JointModel::prismatic(Vector3::new(0.0, 0.6, 0.8)).nv(), 1);
/// assert!(JointModel::RevoluteX.is_euclidean() && !JointModel::Spherical.is_euclidean());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointModel {
    /// Rotation about the joint frame's x axis.
    RevoluteX,
    /// Rotation about the joint frame's y axis.
    RevoluteY,
    /// Rotation about the joint frame's z axis.
    RevoluteZ,
    /// Rotation about a unit axis of the joint frame.
    Revolute {
        /// Unit axis, joint frame.
        axis: Vector3<f64>,
    },
    /// Translation along the joint frame's x axis.
    PrismaticX,
    /// Translation along the joint frame's y axis.
    PrismaticY,
    /// Translation along the joint frame's z axis.
    PrismaticZ,
    /// Translation along a unit axis of the joint frame.
    Prismatic {
        /// Unit axis, joint frame.
        axis: Vector3<f64>,
    },
    /// A ball joint: q a unit quaternion `(qx, qy, qz, qw)`, v the angular velocity in the
    /// child frame.
    Spherical,
    /// A floating joint (URDF `floating`, Pinocchio's `JointModelFreeFlyer`): q the position
    /// then a unit quaternion `(x, y, z, qx, qy, qz, qw)`, v the twist of the child in its own
    /// frame, linear first.
    FreeFlyer,
    /// A planar joint (URDF `planar`, Pinocchio's `JointModelPlanar`): the child moves in the
    /// joint frame's xy-plane and turns about its z axis; q = `(x, y, cos θ, sin θ)`, v the
    /// child's twist in its own frame `(vx, vy, ω)`.
    Planar,
}

impl JointModel {
    /// A revolute joint about the unit `axis`, specialised when it is a coordinate axis.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert_eq!(JointModel::revolute(nalgebra::Vector3::x()), JointModel::RevoluteX);
    /// ```
    pub fn revolute(axis: Vector3<f64>) -> Self {
        match axis_kind(&axis) {
            Some(0) => JointModel::RevoluteX,
            Some(1) => JointModel::RevoluteY,
            Some(_) => JointModel::RevoluteZ,
            None => JointModel::Revolute { axis },
        }
    }

    /// A prismatic joint along the unit `axis`, specialised when it is a coordinate axis.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert_eq!(JointModel::prismatic(nalgebra::Vector3::y()), JointModel::PrismaticY);
    /// ```
    pub fn prismatic(axis: Vector3<f64>) -> Self {
        match axis_kind(&axis) {
            Some(0) => JointModel::PrismaticX,
            Some(1) => JointModel::PrismaticY,
            Some(_) => JointModel::PrismaticZ,
            None => JointModel::Prismatic { axis },
        }
    }

    /// Size of the joint's configuration (1, or 4 for the spherical joint).
    ///
    /// ```
    /// assert_eq!(nullspace::model::JointModel::Spherical.nq(), 4);
    /// ```
    #[inline(always)]
    pub fn nq(&self) -> usize {
        match self {
            JointModel::Spherical => 4,
            JointModel::FreeFlyer => 7,
            JointModel::Planar => 4,
            _ => 1,
        }
    }

    /// Size of the joint's velocity (1, or 3 for the spherical joint).
    ///
    /// ```
    /// assert_eq!(nullspace::model::JointModel::RevoluteZ.nv(), 1);
    /// ```
    #[inline(always)]
    pub fn nv(&self) -> usize {
        match self {
            JointModel::Spherical => 3,
            JointModel::FreeFlyer => 6,
            JointModel::Planar => 3,
            _ => 1,
        }
    }

    /// True when the configuration space is a vector space with `nq = nv` (revolute,
    /// continuous and prismatic joints): `integrate` is `q + v`, and the linear coordinate map
    /// θ = T q + θ0 applies.
    ///
    /// ```
    /// assert!(!nullspace::model::JointModel::Spherical.is_euclidean());
    /// ```
    #[inline(always)]
    pub fn is_euclidean(&self) -> bool {
        !matches!(
            self,
            JointModel::Spherical | JointModel::FreeFlyer | JointModel::Planar
        )
    }

    /// True when the joint both translates and rotates the child with velocities in the
    /// child frame (free-flyer, planar): its linear axes turn with the child, which changes
    /// the drift ([`crate::kinematics`]).
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert!(JointModel::Planar.is_rigid_motion() && !JointModel::Spherical.is_rigid_motion());
    /// ```
    #[inline(always)]
    pub fn is_rigid_motion(&self) -> bool {
        matches!(self, JointModel::FreeFlyer | JointModel::Planar)
    }

    /// The part of the configuration that must have unit norm, `(offset in q_j, length)`: the
    /// quaternion of a spherical or free-flyer joint, `(cos θ, sin θ)` of a planar joint.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert_eq!(JointModel::Planar.unit_part(), Some((2, 2)));
    /// assert_eq!(JointModel::RevoluteZ.unit_part(), None);
    /// ```
    pub fn unit_part(&self) -> Option<(usize, usize)> {
        match self {
            JointModel::Spherical => Some((0, 4)),
            JointModel::FreeFlyer => Some((3, 4)),
            JointModel::Planar => Some((2, 2)),
            _ => None,
        }
    }

    /// True when velocity `k` of the joint rotates the child about the joint origin
    /// (revolute, spherical, the free-flyer's last three): its world motion-subspace column is
    /// `[p × a; a]` with `a` a world axis; otherwise (prismatic, the free-flyer's first three)
    /// `[a; 0]`.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert!(JointModel::Spherical.column_is_rotational(0));
    /// assert!(!JointModel::FreeFlyer.column_is_rotational(2) && JointModel::FreeFlyer.column_is_rotational(3));
    /// ```
    #[inline(always)]
    pub fn column_is_rotational(&self, k: usize) -> bool {
        match self {
            JointModel::PrismaticX
            | JointModel::PrismaticY
            | JointModel::PrismaticZ
            | JointModel::Prismatic { .. } => false,
            JointModel::FreeFlyer => k >= 3,
            JointModel::Planar => k >= 2,
            _ => true,
        }
    }

    /// The joint's motion `M_J(q)` (child joint frame in the parent joint frame) for its
    /// configuration `q` (length [`JointModel::nq`]; a spherical joint's quaternion is
    /// normalised).
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// let m = JointModel::PrismaticZ.placement(&[0.3]);
    /// assert_eq!(m.translation.z, 0.3);
    /// ```
    pub fn placement(&self, q: &[f64]) -> Transform {
        let mut m = Transform::identity();
        let mut axes = [Vector3::zeros(); 3];
        self.apply(&mut m, q, &mut axes);
        m
    }

    /// Column `k < nv` of the motion subspace `S` in the joint (child) frame, rows
    /// `[linear; angular]`.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert_eq!(JointModel::RevoluteY.motion_subspace(0), [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    /// assert_eq!(JointModel::Spherical.motion_subspace(2), [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    /// ```
    pub fn motion_subspace(&self, k: usize) -> [f64; 6] {
        let unit = |i: usize| {
            let mut a = [0.0; 3];
            if let Some(x) = a.get_mut(i) {
                *x = 1.0;
            }
            a
        };
        let (lin, ang) = match self {
            JointModel::RevoluteX => ([0.0; 3], unit(0)),
            JointModel::RevoluteY => ([0.0; 3], unit(1)),
            JointModel::RevoluteZ => ([0.0; 3], unit(2)),
            JointModel::Revolute { axis } => ([0.0; 3], [axis.x, axis.y, axis.z]),
            JointModel::PrismaticX => (unit(0), [0.0; 3]),
            JointModel::PrismaticY => (unit(1), [0.0; 3]),
            JointModel::PrismaticZ => (unit(2), [0.0; 3]),
            JointModel::Prismatic { axis } => ([axis.x, axis.y, axis.z], [0.0; 3]),
            JointModel::Spherical => ([0.0; 3], unit(k)),
            JointModel::FreeFlyer if k < 3 => (unit(k), [0.0; 3]),
            JointModel::FreeFlyer => ([0.0; 3], unit(k.wrapping_sub(3))),
            JointModel::Planar if k < 2 => (unit(k), [0.0; 3]),
            JointModel::Planar => ([0.0; 3], unit(2)),
        };
        [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]]
    }

    /// Right-multiplies `m` (the joint frame at q = neutral, in the world) by the joint motion
    /// for `q`, and writes the world axes of the joint's `nv` motion-subspace columns into
    /// `axes` (the revolute or prismatic axis; the child frame's axes for a spherical joint).
    /// `q` has at least `nq` entries and `axes` at least `nv`.
    #[inline(always)]
    pub(crate) fn apply(&self, m: &mut Transform, q: &[f64], axes: &mut [Vector3<f64>]) {
        match self {
            JointModel::Spherical => {
                let r = &mut m.rotation;
                *r = mul_mm(r, &spherical::rotation(q));
                for (k, out) in axes.iter_mut().take(3).enumerate() {
                    *out = r.column(k).into();
                }
            }
            JointModel::FreeFlyer => {
                let p = nalgebra::Vector3::new(
                    q.first().copied().unwrap_or(0.0),
                    q.get(1).copied().unwrap_or(0.0),
                    q.get(2).copied().unwrap_or(0.0),
                );
                m.translation += mul_mv(&m.rotation, &p);
                let r = &mut m.rotation;
                *r = mul_mm(r, &spherical::rotation(q.get(3..).unwrap_or(&[])));
                // S = I₆ in the child frame: both triples are the child's axes
                for (k, out) in axes.iter_mut().take(6).enumerate() {
                    *out = r.column(k % 3).into();
                }
            }
            JointModel::Planar => {
                let p = nalgebra::Vector3::new(
                    q.first().copied().unwrap_or(0.0),
                    q.get(1).copied().unwrap_or(0.0),
                    0.0,
                );
                m.translation += mul_mv(&m.rotation, &p);
                let r = &mut m.rotation;
                *r = mul_mm(r, &planar::rotation(q));
                // S = [e_x e_y 0; 0 0 e_z] in the child frame
                for (k, out) in axes.iter_mut().take(3).enumerate() {
                    *out = r.column(k).into();
                }
            }
            _ => {
                let a = self.apply_1dof(m, q.first().copied().unwrap_or(0.0));
                if let Some(out) = axes.first_mut() {
                    *out = a;
                }
            }
        }
    }

    /// [`JointModel::apply`] for a one-degree-of-freedom joint at `theta`, returning its
    /// world axis (zero, and `m` unchanged, for a multi-DoF joint).
    #[inline(always)]
    pub(crate) fn apply_1dof(&self, m: &mut Transform, theta: f64) -> Vector3<f64> {
        let r = &mut m.rotation;
        match self {
            JointModel::RevoluteZ => {
                let (s, c) = sin_cos(theta);
                rotate_columns(r, 0, 1, s, c);
                r.column(2).into()
            }
            JointModel::RevoluteX => {
                let (s, c) = sin_cos(theta);
                rotate_columns(r, 1, 2, s, c);
                r.column(0).into()
            }
            JointModel::RevoluteY => {
                let (s, c) = sin_cos(theta);
                rotate_columns(r, 2, 0, s, c);
                r.column(1).into()
            }
            JointModel::Revolute { axis } => {
                let a = mul_mv(r, axis);
                *r = mul_mm(r, &rotation_about_axis(axis, theta));
                a
            }
            JointModel::PrismaticX | JointModel::PrismaticY | JointModel::PrismaticZ => {
                let a: Vector3<f64> = match self {
                    JointModel::PrismaticX => r.column(0).into(),
                    JointModel::PrismaticY => r.column(1).into(),
                    _ => r.column(2).into(),
                };
                m.translation += a * theta;
                a
            }
            JointModel::Prismatic { axis } => {
                let a = mul_mv(r, axis);
                m.translation += a * theta;
                a
            }
            JointModel::Spherical | JointModel::FreeFlyer | JointModel::Planar => Vector3::zeros(),
        }
    }

    /// `out = q ⊕ v`: the configuration reached from `q` (length nq) moving with velocity `v`
    /// (length nv) for unit time. Euclidean joints: `q + v`; spherical: `q ⊗ exp(v)`.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// let mut out = [0.0];
    /// JointModel::RevoluteX.integrate(&[0.5], &[0.25], &mut out);
    /// assert_eq!(out, [0.75]);
    /// ```
    pub fn integrate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        match self {
            JointModel::Spherical => spherical::integrate(q, v, out),
            JointModel::FreeFlyer => free_flyer::integrate(q, v, out),
            JointModel::Planar => planar::integrate(q, v, out),
            _ => {
                if let (Some(o), Some(q), Some(v)) = (out.first_mut(), q.first(), v.first()) {
                    *o = q + v;
                }
            }
        }
    }

    /// `out = q1 ⊖ q0`, the velocity (length nv) with `integrate(q0, out) = q1`. Euclidean
    /// joints: `q1 − q0`; spherical: `log(q0⁻¹ ⊗ q1)` on the shortest arc.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// let mut v = [0.0];
    /// JointModel::PrismaticZ.difference(&[0.5], &[0.25], &mut v);
    /// assert_eq!(v, [-0.25]);
    /// ```
    pub fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        match self {
            JointModel::Spherical => spherical::difference(q0, q1, out),
            JointModel::FreeFlyer => free_flyer::difference(q0, q1, out),
            JointModel::Planar => planar::difference(q0, q1, out),
            _ => {
                if let (Some(o), Some(a), Some(b)) = (out.first_mut(), q0.first(), q1.first()) {
                    *o = b - a;
                }
            }
        }
    }

    /// `out = J_r(δ)⁻¹ v`: the rate of the local coordinates δ of `q = q_b ⊕ δ` when the joint
    /// moves with velocity `v` (`d/dt (q_b ⊕ δ) = v`), to second order in δ:
    /// `J_r⁻¹(δ) v = v + ½ ad_δ v + (1/12) ad_δ² v + O(|δ|⁴ |v|)` (the ad³ term vanishes;
    /// Hairer, Lubich, Wanner, *Geometric Numerical Integration*, §IV.8, right-trivialised
    /// `dexp⁻¹`). `ad_δ` is `δ ×` on so(3), `(φ × u + ρ × w, φ × w)` on se(3) for `δ = (ρ, φ)`
    /// and `v = (u, w)`, its restriction to the plane on se(2); Euclidean joints: `out = v`.
    /// The simulation integrates δ over a step (so δ = O(Δt)) and then moves `q_b`.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// let mut out = [0.0; 3];
    /// JointModel::Spherical.local_rate(&[0.0, 0.0, 0.2], &[1.0, 0.0, 0.0], &mut out);
    /// // v + ½ δ × v + δ × (δ × v)/12
    /// assert!((out[0] - (1.0 - 0.04 / 12.0)).abs() < 1e-15 && (out[1] - 0.1).abs() < 1e-15);
    /// ```
    pub fn local_rate(&self, d: &[f64], v: &[f64], out: &mut [f64]) {
        let mut ad1 = [0.0; 6];
        let mut ad2 = [0.0; 6];
        let nv = self.nv();
        match self {
            JointModel::Spherical | JointModel::FreeFlyer | JointModel::Planar => {
                self.ad(d, v, &mut ad1);
                self.ad(d, &ad1, &mut ad2);
            }
            _ => {}
        }
        for (k, o) in out.iter_mut().enumerate().take(nv) {
            let at = |x: &[f64]| x.get(k).copied().unwrap_or(0.0);
            *o = at(v) + 0.5 * at(&ad1) + at(&ad2) / 12.0;
        }
    }

    /// `out = ad_δ v` on the joint's Lie algebra (see [`JointModel::local_rate`]); zero for a
    /// Euclidean joint.
    fn ad(&self, d: &[f64], v: &[f64], out: &mut [f64; 6]) {
        let g = |x: &[f64], i: usize| x.get(i).copied().unwrap_or(0.0);
        let v3 = |x: &[f64], i: usize| Vector3::new(g(x, i), g(x, i + 1), g(x, i + 2));
        match self {
            JointModel::Spherical => {
                let w = v3(d, 0).cross(&v3(v, 0));
                out[..3].copy_from_slice(w.as_slice());
            }
            JointModel::FreeFlyer => {
                let (rho, phi, u, w) = (v3(d, 0), v3(d, 3), v3(v, 0), v3(v, 3));
                let lin = phi.cross(&u) + rho.cross(&w);
                out[..3].copy_from_slice(lin.as_slice());
                out[3..].copy_from_slice(phi.cross(&w).as_slice());
            }
            JointModel::Planar => {
                let (rx, ry, phi) = (g(d, 0), g(d, 1), g(d, 2));
                let (ux, uy, w) = (g(v, 0), g(v, 1), g(v, 2));
                out[0] = -phi * uy + ry * w;
                out[1] = phi * ux - rx * w;
                out[2] = 0.0;
            }
            _ => *out = [0.0; 6],
        }
    }

    /// The neutral configuration (0, or the identity quaternion `(0, 0, 0, 1)`).
    ///
    /// ```
    /// let mut q = [7.0];
    /// nullspace::model::JointModel::RevoluteZ.neutral(&mut q);
    /// assert_eq!(q, [0.0]);
    /// ```
    pub fn neutral(&self, out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        let w = match self {
            JointModel::Spherical => out.get_mut(3),
            JointModel::FreeFlyer => out.get_mut(6),
            JointModel::Planar => out.get_mut(2),
            _ => None,
        };
        if let Some(w) = w {
            *w = 1.0;
        }
    }

    /// A random configuration: Euclidean joints uniformly within `[lower, upper]` (the
    /// caller clips infinite limits), the spherical joint uniformly on SO(3) (Shoemake's
    /// method; its limits are not used).
    ///
    /// ```
    /// use nullspace::{model::JointModel, rng::SplitMix64};
    /// let mut q = [0.0; 4];
    /// JointModel::Spherical.random(&mut SplitMix64::new(1), -1.0, 1.0, &mut q);
    /// assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
    /// ```
    pub fn random(
        &self,
        rng: &mut crate::rng::SplitMix64,
        lower: f64,
        upper: f64,
        out: &mut [f64],
    ) {
        match self {
            JointModel::Spherical => spherical::random(rng, out),
            JointModel::FreeFlyer => free_flyer::random(rng, lower, upper, out),
            JointModel::Planar => planar::random(rng, lower, upper, out),
            _ => {
                if let Some(o) = out.first_mut() {
                    *o = if upper > lower {
                        rng.uniform(lower, upper)
                    } else {
                        lower
                    };
                }
            }
        }
    }

    /// The name of the kind (`revolute`, `prismatic`, `spherical`).
    ///
    /// ```
    /// assert_eq!(nullspace::model::JointModel::PrismaticX.as_str(), "prismatic");
    /// ```
    pub fn as_str(&self) -> &'static str {
        match self {
            JointModel::Spherical => "spherical",
            JointModel::FreeFlyer => "free-flyer",
            JointModel::Planar => "planar",
            _ if self.column_is_rotational(0) => "revolute",
            _ => "prismatic",
        }
    }
}

/// `Some(i)` when `axis` is the i-th coordinate axis exactly.
fn axis_kind(axis: &Vector3<f64>) -> Option<usize> {
    if *axis == Vector3::x() {
        Some(0)
    } else if *axis == Vector3::y() {
        Some(1)
    } else if *axis == Vector3::z() {
        Some(2)
    } else {
        None
    }
}

use crate::spatial::transform::{mul_mm, mul_mv};

/// `R ← R · Rot` for a rotation in the plane of columns `i → j` (about the third axis):
/// `col_i' = c col_i + s col_j`, `col_j' = −s col_i + c col_j`.
#[inline(always)]
fn rotate_columns(r: &mut Matrix3<f64>, i: usize, j: usize, s: f64, c: f64) {
    let d = r.as_mut_slice();
    for k in 0..3 {
        let (a, b) = (d[3 * i + k], d[3 * j + k]);
        d[3 * i + k] = c * a + s * b;
        d[3 * j + k] = c * b - s * a;
    }
}
