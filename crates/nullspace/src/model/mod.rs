//! The robot model: a kinematic tree of bodies connected by one-degree-of-freedom joints,
//! with a fixed base, named frames, inertias, gravity, and the map from generalized
//! coordinates to joint coordinates.
//!
//! # Indexing
//!
//! Body 0 is the world (the root link and everything fixed to it). Body `b ≥ 1` is moved by
//! joint `b`, whose parent body is `parent(b) < b` (bodies are numbered depth-first, as in
//! Pinocchio). Joint `b` has joint coordinate `θ[b − 1]`. Fixed joints are merged into their
//! parent body; the links they carry stay addressable as frames.
//!
//! # Generalized coordinates
//!
//! Algorithms take and return quantities in the generalized coordinates `q` (length
//! [`Model::nq`]), related to the joint coordinates `θ` (length [`Model::n_joints`]) by the
//! linear map `θ = T q + θ0` ([`CoordinateMap`]). Velocities map by `θ̇ = T q̇`, Jacobians by
//! `J_q = J_θ T`. By default `T = I`; the exam's 3R robot uses absolute link angles
//! (`θ1 = q1, θi = qi − q(i−1)`); mimic joints make `T` taller than wide.

mod build;
pub mod description;
pub mod planar;

use crate::spatial::{SpatialInertia, Transform};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

pub use description::ModelDescription;

/// The motion a joint allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within position limits.
    Revolute,
    /// Rotation about the axis, unlimited.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// True for revolute and continuous joints.
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }

    /// The name used in model files.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// Axis of a joint, specialised when it is a coordinate axis (the common case in URDF), so
/// that forward kinematics can skip the general rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AxisKind {
    X,
    Y,
    Z,
    General,
}

/// Position, velocity and effort limits of a joint (±∞ when unlimited).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit, rad or m.
    pub lower: f64,
    /// Upper position limit, rad or m.
    pub upper: f64,
    /// Velocity limit, rad/s or m/s.
    pub velocity: f64,
    /// Effort limit, N·m or N.
    pub effort: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }
}

/// A movable joint (fixed joints are merged away).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name, unique in the model.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    pub(crate) axis_kind: AxisKind,
    /// Parent body (0 = world).
    pub parent: usize,
    /// Placement of the joint frame in the parent body frame at θ = 0.
    pub parent_from_joint: Transform,
    /// Limits.
    pub limits: JointLimits,
    /// Rotor inertia reflected to the joint.
    pub armature: f64,
    /// Viscous friction coefficient.
    pub damping: f64,
    /// Coulomb friction.
    pub friction: f64,
    /// The link this joint moves (the body's first link).
    pub child_link: String,
}

/// A rigid body: the links merged by fixed joints, with their combined inertia.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Combined inertia, in the body (joint) frame.
    pub inertia: SpatialInertia,
    /// The links that make up this body.
    pub links: Vec<String>,
}

/// What a frame stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    /// A link of the description (URDF link).
    Link,
    /// A named operational frame.
    Operational,
}

/// A frame rigidly attached to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Name, unique among frames.
    pub name: String,
    /// Link or operational frame.
    pub kind: FrameKind,
    /// The body it moves with (0 = world).
    pub body: usize,
    /// Its placement in the body frame.
    pub body_from_frame: Transform,
}

/// Index of a frame in [`Model::frames`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// The linear map θ = T q + θ0 from generalized to joint coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateMap {
    /// Names of the generalized coordinates.
    pub names: Vec<String>,
    /// T, `n_joints × nq`.
    pub matrix: DMatrix<f64>,
    /// θ0, `n_joints`.
    pub offset: DVector<f64>,
    /// Which kind of coordinates these are: `joint`, `absolute` or `custom`.
    pub kind: &'static str,
    pub(crate) identity: bool,
}

impl CoordinateMap {
    /// True when q = θ.
    pub fn is_identity(&self) -> bool {
        self.identity
    }
}

/// An immutable robot model. Build it from a [`ModelDescription`], a URDF
/// ([`crate::io::urdf`]) or our TOML format ([`crate::io::toml`]); pair it with a
/// [`Data`](crate::Data) workspace for computations.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) description: ModelDescription,
    pub(crate) joints: Vec<Joint>,
    pub(crate) bodies: Vec<Body>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) coordinates: CoordinateMap,
    pub(crate) parameters: std::collections::BTreeMap<String, f64>,
    pub(crate) notes: Vec<String>,
    /// For each joint coordinate: the mimic leader's joint index, when this joint mimics.
    pub(crate) mimics: Vec<Option<(usize, f64, f64)>>,
}

impl Model {
    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of generalized coordinates (= number of generalized velocities).
    pub fn nq(&self) -> usize {
        self.coordinates.matrix.ncols()
    }

    /// Number of generalized velocities (= [`Model::nq`]: every joint has one degree of
    /// freedom).
    pub fn nv(&self) -> usize {
        self.nq()
    }

    /// Number of movable joints (joint coordinates θ).
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// Number of bodies including the world (body 0).
    pub fn n_bodies(&self) -> usize {
        self.joints.len() + 1
    }

    /// The movable joints; joint `b` (1-based body index) is `joints()[b − 1]`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Bodies; index 0 is the world.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Parent body of body `b ≥ 1`.
    #[inline]
    pub fn parent(&self, b: usize) -> usize {
        self.joints[b - 1].parent
    }

    /// All frames (every link, then the named operational frames).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame with this name.
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .map(FrameId)
            .ok_or_else(|| Error::UnknownName {
                kind: "frame",
                name: name.to_string(),
                known: self.frames.iter().map(|f| f.name.clone()).collect(),
            })
    }

    /// The frame at `id`.
    pub fn frame(&self, id: FrameId) -> Result<&Frame> {
        self.frames.get(id.0).ok_or_else(|| Error::InvalidArgument {
            what: "frame id".into(),
            message: format!(
                "{} is out of range (the model has {} frames)",
                id.0,
                self.frames.len()
            ),
        })
    }

    /// The index (into [`Model::joints`]) of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Result<usize> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "joint",
                name: name.to_string(),
                known: self.joints.iter().map(|j| j.name.clone()).collect(),
            })
    }

    /// Gravity in the world frame, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The coordinate map θ = T q + θ0.
    pub fn coordinates(&self) -> &CoordinateMap {
        &self.coordinates
    }

    /// Names of the generalized coordinates, in the order of q.
    pub fn coordinate_names(&self) -> &[String] {
        &self.coordinates.names
    }

    /// The named parameters and the values the model was built with.
    pub fn parameters(&self) -> &std::collections::BTreeMap<String, f64> {
        &self.parameters
    }

    /// The mimic coupling of joint `i`: `(leader, multiplier, offset)` when it follows
    /// another joint.
    pub fn mimic(&self, i: usize) -> Option<(usize, f64, f64)> {
        self.mimics.get(i).copied().flatten()
    }

    /// Things the loader wants the user to know (ignored URDF elements, merged joints, …).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The description this model was built from, with every override (parameters, locks,
    /// gravity, coordinates) applied.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// Total mass of the moving bodies, kg (the world body excluded).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().skip(1).map(|b| b.inertia.mass).sum()
    }

    /// Joint coordinates from generalized coordinates: θ = T q + θ0.
    pub fn joint_positions(&self, q: &[f64], theta: &mut [f64]) -> Result<()> {
        crate::error::check_vector("q", q, self.nq())?;
        if theta.len() != self.n_joints() {
            return Err(Error::Dimension {
                what: "theta".into(),
                expected: self.n_joints(),
                got: theta.len(),
            });
        }
        self.map_positions(q, theta);
        Ok(())
    }

    #[inline]
    pub(crate) fn map_positions(&self, q: &[f64], theta: &mut [f64]) {
        let c = &self.coordinates;
        if c.identity {
            theta.copy_from_slice(q);
        } else {
            map_linear(&c.matrix, q, theta);
            for (t, o) in theta.iter_mut().zip(c.offset.iter()) {
                *t += o;
            }
        }
    }

    #[inline]
    pub(crate) fn map_velocities(&self, v: &[f64], theta_dot: &mut [f64]) {
        let c = &self.coordinates;
        if c.identity {
            theta_dot.copy_from_slice(v);
        } else {
            map_linear(&c.matrix, v, theta_dot);
        }
    }

    /// A configuration drawn uniformly within the position limits (revolute joints within
    /// [−π, π] at most, unlimited prismatic joints within [−1, 1] m), in generalized
    /// coordinates. Without an identity coordinate map, every q is drawn from [−π, π].
    pub fn random_configuration(&self, rng: &mut crate::rng::SplitMix64) -> Vec<f64> {
        if !self.coordinates.identity {
            return (0..self.nq())
                .map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
                .collect();
        }
        self.joints
            .iter()
            .map(|j| {
                let (lo, hi) = if j.kind.is_rotational() {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                } else {
                    (-1.0, 1.0)
                };
                let lo = if j.limits.lower.is_finite() {
                    j.limits.lower.max(lo)
                } else {
                    lo
                };
                let hi = if j.limits.upper.is_finite() {
                    j.limits.upper.min(hi)
                } else {
                    hi
                };
                if hi > lo { rng.uniform(lo, hi) } else { lo }
            })
            .collect()
    }
}

/// out = m · x, for a dense matrix, without allocating.
#[inline]
fn map_linear(m: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for (c, xc) in x.iter().enumerate() {
        if *xc == 0.0 {
            continue;
        }
        let col = m.column(c);
        for (o, mij) in out.iter_mut().zip(col.iter()) {
            *o += mij * xc;
        }
    }
}
