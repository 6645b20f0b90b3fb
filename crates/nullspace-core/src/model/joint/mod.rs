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
pub(crate) mod prismatic;
pub(crate) mod revolute;
pub(crate) mod spherical;
pub(crate) mod translation;

use crate::spatial::Transform;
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
    /// A translation joint (Pinocchio's `JointModelTranslation`): the child translates in
    /// the joint frame without turning; q = `(x, y, z)`, v = `(ẋ, ẏ, ż)` (nq = nv = 3).
    Translation,
}

/// The axis of a revolute or prismatic joint: a coordinate axis of the joint frame (the
/// kernels' fast paths) or any unit vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Axis {
    X,
    Y,
    Z,
    Other(Vector3<f64>),
}

impl Axis {
    /// The unit vector.
    #[inline(always)]
    pub(crate) fn vector(&self) -> Vector3<f64> {
        match self {
            Axis::X => Vector3::x(),
            Axis::Y => Vector3::y(),
            Axis::Z => Vector3::z(),
            Axis::Other(a) => *a,
        }
    }
}

/// What a joint kind is: one implementation per kind, in its own file (`revolute.rs`,
/// `prismatic.rs`, `spherical.rs`, `free_flyer.rs`, `planar.rs`), reached from
/// [`JointModel`] through the one table of `with_kind!`. The methods are `#[inline(always)]`
/// in the implementations, so that a `match` on the `Copy` enum reaches the per-axis code
/// with no dynamic dispatch. Slices are read with missing entries as 0 (nothing panics).
pub(crate) trait Kind {
    /// The name used in messages and by `info` (`revolute`, `free-flyer`, …).
    const NAME: &'static str;
    /// Configuration size.
    const NQ: usize;
    /// Velocity size.
    const NV: usize;
    /// Suffixes of the names of the configuration entries (`base.qx`); empty when the joint
    /// has one coordinate, named after the joint.
    const Q_NAMES: &'static [&'static str] = &[];
    /// Suffixes of the names of the velocity entries (`base.wx`); empty for one.
    const V_NAMES: &'static [&'static str] = &[];
    /// The unit-norm part of q, `(offset, length, what it is)`.
    const UNIT_PART: Option<(usize, usize, &'static str)> = None;
    /// The joint translates and rotates the child with velocities in the child frame (its
    /// linear axes turn with the child: the drift changes).
    const RIGID_MOTION: bool = false;
    /// The joint has an axis in files (and position limits, mimic, one lock value): the
    /// one-degree-of-freedom fields.
    const HAS_AXIS: bool = false;
    /// `Joint::axis` means something and `info` prints it (the axis; a planar joint's plane
    /// normal); otherwise `info` prints `-`.
    const AXIS_SHOWN: bool = Self::HAS_AXIS;

    /// Velocity `k` rotates the child about the joint origin.
    fn column_is_rotational(&self, k: usize) -> bool;
    /// Column `k` of S in the child frame, `[linear; angular]`.
    fn motion_subspace(&self, k: usize) -> [f64; 6];
    /// `m ← m · M_J(q)` and the world axes of the S columns (see [`JointModel::apply`]).
    fn apply(&self, m: &mut Transform, q: &[f64], axes: &mut [Vector3<f64>]);
    /// [`Kind::apply`] for one coordinate `theta`, returning the world axis; zero (and `m`
    /// unchanged) for a multi-DoF joint.
    #[inline(always)]
    fn apply_1dof(&self, _m: &mut Transform, _theta: f64) -> Vector3<f64> {
        Vector3::zeros()
    }
    /// [`Kind::apply_1dof`] with `sc = (sin θ, cos θ)` already evaluated (a revolute joint
    /// uses them, any other joint only `theta`).
    #[inline(always)]
    fn apply_1dof_sc(&self, m: &mut Transform, theta: f64, _sc: (f64, f64)) -> Vector3<f64> {
        self.apply_1dof(m, theta)
    }
    /// `out = q ⊕ v` (default: the vector space, `q + v`).
    #[inline(always)]
    fn integrate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate().take(Self::NQ) {
            *o = get(q, k) + get(v, k);
        }
    }
    /// `out = q1 ⊖ q0` (default: `q1 − q0`).
    #[inline(always)]
    fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate().take(Self::NV) {
            *o = get(q1, k) - get(q0, k);
        }
    }
    /// The neutral configuration (default: zeros).
    fn neutral(&self, out: &mut [f64]) {
        out.iter_mut().take(Self::NQ).for_each(|x| *x = 0.0);
    }
    /// A random configuration, `[lower, upper]` for the Euclidean entries (default: every
    /// entry uniformly in it).
    fn random(&self, rng: &mut crate::rng::SplitMix64, lower: f64, upper: f64, out: &mut [f64]) {
        for o in out.iter_mut().take(Self::NQ) {
            *o = uniform(rng, lower, upper);
        }
    }
    /// `out = ad_δ v` on the Lie algebra (default: zero, a vector space).
    fn ad(&self, _d: &[f64], _v: &[f64], out: &mut [f64; 6]) {
        *out = [0.0; 6];
    }
}

/// The one table from [`JointModel`] to the kinds' implementations: binds `$k` to the kind
/// of `$j` and evaluates `$e`. Adding a joint kind adds one line here (and the compiler lists
/// every exhaustive `match` on `JointModel` elsewhere).
#[rustfmt::skip]
macro_rules! with_kind {
    ($j:expr, $k:ident => $e:expr) => {
        match $j {
            JointModel::RevoluteX => { let $k = revolute::Revolute(Axis::X); $e }
            JointModel::RevoluteY => { let $k = revolute::Revolute(Axis::Y); $e }
            JointModel::RevoluteZ => { let $k = revolute::Revolute(Axis::Z); $e }
            JointModel::Revolute { axis } => { let $k = revolute::Revolute(Axis::Other(*axis)); $e }
            JointModel::PrismaticX => { let $k = prismatic::Prismatic(Axis::X); $e }
            JointModel::PrismaticY => { let $k = prismatic::Prismatic(Axis::Y); $e }
            JointModel::PrismaticZ => { let $k = prismatic::Prismatic(Axis::Z); $e }
            JointModel::Prismatic { axis } => { let $k = prismatic::Prismatic(Axis::Other(*axis)); $e }
            JointModel::Spherical => { let $k = spherical::Spherical; $e }
            JointModel::FreeFlyer => { let $k = free_flyer::FreeFlyer; $e }
            JointModel::Planar => { let $k = planar::Planar; $e }
            JointModel::Translation => { let $k = translation::Translation; $e }
        }
    };
}

/// [`JointModel::for_each_column`] for one kind.
#[inline(always)]
fn each_column<K: Kind>(j: &K, f: &mut impl FnMut(usize, bool)) {
    for k in 0..K::NV {
        f(k, j.column_is_rotational(k));
    }
}

/// The facts of a kind as values, for `with_kind!` (associated constants of `k`'s type).
#[inline(always)]
fn facts<K: Kind>(_: &K) -> Facts {
    Facts {
        name: K::NAME,
        nq: K::NQ,
        nv: K::NV,
        q_names: K::Q_NAMES,
        v_names: K::V_NAMES,
        unit_part: K::UNIT_PART,
        rigid_motion: K::RIGID_MOTION,
        has_axis: K::HAS_AXIS,
        axis_shown: K::AXIS_SHOWN,
    }
}

#[derive(Clone, Copy)]
struct Facts {
    name: &'static str,
    nq: usize,
    nv: usize,
    q_names: &'static [&'static str],
    v_names: &'static [&'static str],
    unit_part: Option<(usize, usize, &'static str)>,
    rigid_motion: bool,
    has_axis: bool,
    axis_shown: bool,
}

#[inline(always)]
pub(crate) fn get(x: &[f64], i: usize) -> f64 {
    x.get(i).copied().unwrap_or(0.0)
}

/// Uniform in `[lower, upper]` (`lower` when the interval is empty).
pub(crate) fn uniform(rng: &mut crate::rng::SplitMix64, lower: f64, upper: f64) -> f64 {
    if upper > lower {
        rng.uniform(lower, upper)
    } else {
        lower
    }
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

    #[inline(always)]
    fn facts(&self) -> Facts {
        with_kind!(self, k => facts(&k))
    }

    /// Size of the joint's configuration (1; 4 spherical and planar; 7 free-flyer).
    ///
    /// ```
    /// assert_eq!(nullspace::model::JointModel::Spherical.nq(), 4);
    /// ```
    #[inline(always)]
    pub fn nq(&self) -> usize {
        self.facts().nq
    }

    /// Size of the joint's velocity (1; 3 spherical and planar; 6 free-flyer).
    ///
    /// ```
    /// assert_eq!(nullspace::model::JointModel::RevoluteZ.nv(), 1);
    /// ```
    #[inline(always)]
    pub fn nv(&self) -> usize {
        self.facts().nv
    }

    /// True when the joint has one degree of freedom and a linear configuration (revolute,
    /// continuous and prismatic joints): `integrate` is `q + v`, and the linear coordinate
    /// map θ = T q + θ0 applies.
    ///
    /// ```
    /// assert!(!nullspace::model::JointModel::Spherical.is_euclidean());
    /// ```
    #[inline(always)]
    pub fn is_euclidean(&self) -> bool {
        let f = self.facts();
        f.nq == 1 && f.nv == 1
    }

    /// True when the joint has an axis in model files, with the one-degree-of-freedom
    /// fields (`axis`, position limits, `mimic`); `info` prints the axis.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert!(JointModel::PrismaticX.has_axis() && !JointModel::Planar.has_axis());
    /// ```
    pub fn has_axis(&self) -> bool {
        self.facts().has_axis
    }

    /// True when the joint's `axis` means something and is shown (`info`): the axis of a
    /// revolute or prismatic joint, the plane normal of a planar joint.
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert!(JointModel::Planar.shows_axis() && !JointModel::FreeFlyer.shows_axis());
    /// ```
    pub fn shows_axis(&self) -> bool {
        self.facts().axis_shown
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
        self.facts().rigid_motion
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
        self.facts().unit_part.map(|(o, l, _)| (o, l))
    }

    /// What the unit-norm part is, for messages (`the quaternion (qx, qy, qz, qw)`).
    pub(crate) fn unit_part_name(&self) -> &'static str {
        self.facts().unit_part.map_or("", |(_, _, n)| n)
    }

    /// The names of the joint's configuration entries, `name.qx`, … (the joint's name
    /// alone for one coordinate).
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert_eq!(JointModel::Planar.configuration_names("base")[2], "base.cos");
    /// assert_eq!(JointModel::RevoluteZ.configuration_names("j1"), ["j1"]);
    /// ```
    pub fn configuration_names(&self, name: &str) -> Vec<String> {
        names(name, self.facts().q_names)
    }

    /// The names of the joint's velocity entries, `name.vx`, … (the joint's name alone for
    /// one velocity).
    ///
    /// ```
    /// use nullspace::model::JointModel;
    /// assert_eq!(JointModel::Spherical.velocity_names("ball"), ["ball.wx", "ball.wy", "ball.wz"]);
    /// ```
    pub fn velocity_names(&self, name: &str) -> Vec<String> {
        names(name, self.facts().v_names)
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
        with_kind!(self, j => j.column_is_rotational(k))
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
        let mut axes = [Vector3::zeros(); 6];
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
        with_kind!(self, j => j.motion_subspace(k))
    }

    /// Right-multiplies `m` (the joint frame at q = neutral, in the world) by the joint motion
    /// for `q`, and writes the world axes of the joint's `nv` motion-subspace columns into
    /// `axes` (the revolute or prismatic axis; the child frame's axes for a spherical joint).
    /// `q` has at least `nq` entries and `axes` at least `nv`.
    #[inline(always)]
    pub(crate) fn apply(&self, m: &mut Transform, q: &[f64], axes: &mut [Vector3<f64>]) {
        with_kind!(self, j => j.apply(m, q, axes))
    }

    /// Calls `f(k, rotational)` for each velocity `k` of the joint
    /// ([`JointModel::column_is_rotational`]), the loop unrolled per kind.
    #[inline(always)]
    pub(crate) fn for_each_column(&self, mut f: impl FnMut(usize, bool)) {
        with_kind!(self, j => each_column(&j, &mut f))
    }

    /// [`JointModel::apply`] for a one-degree-of-freedom joint at `theta`, returning its
    /// world axis (zero, and `m` unchanged, for a multi-DoF joint), with `sc = (sin θ, cos θ)`
    /// already evaluated (the kinematics pass evaluates them for every coordinate at once).
    #[inline(always)]
    pub(crate) fn apply_1dof_sc(
        &self,
        m: &mut Transform,
        theta: f64,
        sc: (f64, f64),
    ) -> Vector3<f64> {
        with_kind!(self, j => j.apply_1dof_sc(m, theta, sc))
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
        with_kind!(self, j => j.integrate(q, v, out))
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
        with_kind!(self, j => j.difference(q0, q1, out))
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
        with_kind!(self, j => {
            j.ad(d, v, &mut ad1);
            j.ad(d, &ad1, &mut ad2);
        });
        for (k, o) in out.iter_mut().enumerate().take(self.nv()) {
            *o = get(v, k) + 0.5 * get(&ad1, k) + get(&ad2, k) / 12.0;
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
        with_kind!(self, j => j.neutral(out))
    }

    /// A random configuration: Euclidean entries uniformly within `[lower, upper]` (the
    /// caller clips infinite limits), rotations uniformly on SO(3) (Shoemake's method) or
    /// SO(2).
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
        with_kind!(self, j => j.random(rng, lower, upper, out))
    }

    /// The name of the kind (`revolute`, `prismatic`, `spherical`, `free-flyer`, `planar`).
    ///
    /// ```
    /// assert_eq!(nullspace::model::JointModel::PrismaticX.as_str(), "prismatic");
    /// ```
    pub fn as_str(&self) -> &'static str {
        self.facts().name
    }
}

/// `name.suffix` for each suffix, or `name` alone when there are none.
fn names(name: &str, suffixes: &[&str]) -> Vec<String> {
    if suffixes.is_empty() {
        return vec![name.to_string()];
    }
    suffixes.iter().map(|s| format!("{name}.{s}")).collect()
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

/// `e_i` as an array (zero for `i ≥ 3`).
#[inline(always)]
pub(crate) fn unit(i: usize) -> [f64; 3] {
    let mut a = [0.0; 3];
    if let Some(x) = a.get_mut(i) {
        *x = 1.0;
    }
    a
}

/// `[lin; ang]` as one array.
#[inline(always)]
pub(crate) fn column(lin: [f64; 3], ang: [f64; 3]) -> [f64; 6] {
    [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]]
}

/// Writes the first `n` columns of `r` (column `k % 3`) into `axes`: the world axes of a
/// joint whose S columns are the child frame's axes.
#[inline(always)]
pub(crate) fn child_axes(r: &Matrix3<f64>, n: usize, axes: &mut [Vector3<f64>]) {
    for (k, out) in axes.iter_mut().take(n).enumerate() {
        *out = r.column(k % 3).into();
    }
}
