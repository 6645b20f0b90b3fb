//! The robot model: a kinematic tree of bodies connected by joints ([`JointModel`]: revolute,
//! prismatic, spherical, free-flyer), named frames, inertias, gravity, and the map from
//! generalized coordinates to joint coordinates.
//!
//! # Indexing
//!
//! Body 0 is the world (the root link and everything fixed to it; a free-flying robot has a
//! `floating` joint from it, [`ModelDescription::floating_root`]). Body `b ≥ 1` is moved by
//! joint `b`, whose parent body is `parent(b) < b` (bodies are numbered depth-first, as in
//! Pinocchio). Joint `b` has the configuration `θ[idx_q .. idx_q + nq]` and the velocity
//! `θ̇[idx_v .. idx_v + nv]` ([`Joint::idx_q`], [`Joint::idx_v`]; `θ[b − 1]` when every joint has
//! one degree of freedom). Fixed joints are merged into their parent body; the links they carry
//! stay addressable as frames.
//!
//! # Generalized coordinates
//!
//! Algorithms take and return quantities in the generalized coordinates `q` (length
//! [`Model::nq`]), related to the joint coordinates `θ` (length [`Model::n_joints`]) by the
//! linear map `θ = T q + θ0` ([`CoordinateMap`]). Velocities map by `θ̇ = T q̇`, Jacobians by
//! `J_q = J_θ T`. By default `T = I`; the exam's 3R robot uses absolute link angles
//! (`θ1 = q1, θi = qi − q(i−1)`); mimic joints make `T` taller than wide. A model with a
//! spherical or floating joint has `nq > nv` and q = θ (the linear map cannot hold a
//! quaternion): step and compare configurations with [`Model::integrate`] and
//! [`Model::difference`].
//!
//! # Examples
//!
//! ```
//! use nullspace::builtin;
//! let panda = builtin::load("panda").unwrap();
//! // 9 movable joints, the second finger mimics the first: 8 generalized coordinates
//! assert_eq!((panda.n_joints(), panda.nq(), panda.n_bodies()), (9, 8, 10));
//! assert_eq!(panda.coordinates().matrix.shape(), (9, 8));
//! let follower = panda.joint_index("panda_finger_joint2").unwrap();
//! assert_eq!(panda.mimic(follower).map(|(leader, k, _)| (leader, k)), Some((follower - 1, 1.0)));
//! ```

mod build;
pub mod description;
pub mod joint;
pub mod limits;
pub mod planar;
pub mod visual;

use crate::spatial::{SpatialInertia, Transform};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

pub use description::ModelDescription;
pub use joint::JointModel;

/// The most links (and joints) a model may have. The coordinate map and the algorithms that
/// use it are dense in the number of joints (nv × nv), so a description far beyond any robot
/// (a 10⁵-link chain) is refused when it is read, with this limit in the message, instead of
/// taking hours.
///
/// ```
/// use nullspace::model::planar::planar_chain;
/// assert!(planar_chain(&"R".repeat(1000), &[0.1; 1000]).unwrap().build().is_ok());
/// let err = planar_chain(&"R".repeat(1001), &[0.1; 1001]).unwrap().build().unwrap_err().to_string();
/// assert!(err.contains("1001 links") && err.contains("1000"), "{err}");
/// ```
pub const MAX_LINKS: usize = 1000;

/// The kind of a joint as model files name it: the file-level [`description::JointType`]
/// (revolute and continuous are told apart here; both are [`JointModel::RevoluteX`], …).
/// One enum, not two: the facts of each kind (nq, nv, placement, motion subspace,
/// configuration space, names) live in [`JointModel`], which
/// [`description::JointType::joint_model`] derives in one place.
///
/// # Examples
///
/// ```
/// use nullspace::model::JointKind;
/// assert!(JointKind::Continuous.is_rotational() && !JointKind::Prismatic.is_rotational());
/// assert_eq!(JointKind::Revolute.as_str(), "revolute");
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// assert_eq!(model.joints()[1].kind, JointKind::Prismatic);
/// ```
pub type JointKind = description::JointType;

/// Position, velocity, acceleration and effort limits of a joint (±∞ when unlimited, the
/// default). URDF has no acceleration limit: it comes from the TOML format
/// (`limits = { acceleration = … }`), a scenario's `[limits]` or `--limits`
/// ([`limits::LimitOverrides`]).
///
/// # Examples
///
/// ```
/// use nullspace::model::JointLimits;
/// assert_eq!(JointLimits::default().upper, f64::INFINITY);
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let slide = model.joints()[1].limits; // `limits = { lower = 0.0 }`
/// assert_eq!((slide.lower, slide.upper), (0.0, f64::INFINITY));
/// ```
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
    /// Acceleration limit (absolute value), rad/s² or m/s².
    pub acceleration: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
            acceleration: f64::INFINITY,
        }
    }
}

/// A movable joint (fixed joints are merged away). Joint `b` moves body `b`; its motion is
/// `parent_from_joint · M_J(q_J)` ([`JointModel`]): a rotation by θ about `axis`, a
/// translation `axis θ`, or the rotation of a unit quaternion. Its configuration is
/// `θ[idx_q .. idx_q + nq]` and its velocity `θ̇[idx_v .. idx_v + nv]` (the joint coordinates;
/// on a model with a multi-DoF joint they are q and v).
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let shoulder = &model.joints()[0];
/// assert_eq!((shoulder.name.as_str(), shoulder.parent), ("shoulder_pan_joint", 0));
/// assert!((shoulder.axis.norm() - 1.0).abs() < 1e-15);
/// assert_eq!(shoulder.damping, 0.0);
/// assert_eq!(shoulder.child_link, "shoulder_link");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name, unique in the model.
    pub name: String,
    /// The type the file gave (revolute, continuous, prismatic, spherical, floating, planar).
    pub kind: JointKind,
    /// The motion and configuration space, with the per-axis fast paths.
    pub model: JointModel,
    /// Index of the joint's first configuration entry in the joint coordinates θ.
    pub idx_q: usize,
    /// Index of the joint's first velocity entry in the joint velocities θ̇.
    pub idx_v: usize,
    /// Unit axis in the joint frame (x, unused, for a spherical joint).
    pub axis: Vector3<f64>,
    /// Parent body (0 = world).
    pub parent: usize,
    /// Placement of the joint frame in the parent body frame at θ = 0.
    pub parent_from_joint: Transform,
    /// The exact zeros of `parent_from_joint`, for the forward kinematics' product.
    pub(crate) origin_zeros: crate::spatial::transform::ZeroPattern,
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

impl Joint {
    /// `(first velocity index, number of velocities)` of this joint, joint `i` (body `i + 1`).
    /// On a Euclidean model (`E = true`) the constants `(i, 1)`: the kernels are generic over
    /// `E`, so that their per-column loops compile to today's one-column code on such models.
    #[inline(always)]
    pub(crate) fn dofs<const E: bool>(&self, i: usize) -> (usize, usize) {
        if E {
            (i, 1)
        } else {
            (self.idx_v, self.model.nv())
        }
    }
}

/// A rigid body: the links merged by fixed joints, with their combined inertia.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("planar3r").unwrap();
/// let last = model.bodies().last().unwrap();
/// // link3 carries the fixed ee_link and point frames: one body
/// assert_eq!(last.links[0], "link3");
/// assert_eq!(last.inertia.mass, 0.5);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Combined inertia, in the body (joint) frame.
    pub inertia: SpatialInertia,
    /// The links that make up this body.
    pub links: Vec<String>,
}

/// What a frame stands for.
///
/// # Examples
///
/// ```
/// use nullspace::model::FrameKind;
/// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
/// let ee = model.frame(model.frame_id("ee").unwrap()).unwrap();
/// assert_eq!(ee.kind, FrameKind::Operational);
/// assert_eq!(model.frames()[0].kind, FrameKind::Link);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameKind {
    /// A link of the description (URDF link).
    Link,
    /// A named operational frame.
    Operational,
}

/// A frame rigidly attached to a body: `world_from_frame = world_from_body · body_from_frame`.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
/// let ee = model.frame(model.frame_id("ee").unwrap()).unwrap();
/// assert_eq!(ee.body, 3);
/// assert_eq!(ee.body_from_frame.translation.x, 1.0); // at the tip of the unit link 3
/// ```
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
    /// The exact zeros of `body_from_frame`, for the frame placements' product.
    pub(crate) zeros: crate::spatial::transform::ZeroPattern,
}

/// Index of a frame in [`Model::frames`].
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let id = model.frame_id("tool0").unwrap();
/// assert_eq!(model.frames()[id.0].name, "tool0");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(
    /// The index into [`Model::frames`].
    pub usize,
);

/// The linear map θ = T q + θ0 from generalized to joint coordinates (θ̇ = T q̇, `J_q = J_θ T`;
/// see `docs/conventions.md`).
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
/// let map = model.coordinates();
/// assert_eq!(map.kind, "absolute");
/// assert!(!map.is_identity());
/// // θ2 = q2 − q1
/// assert_eq!((map.matrix[(1, 0)], map.matrix[(1, 1)], map.offset[1]), (-1.0, 1.0, 0.0));
/// assert_eq!(map.names.len(), 3);
/// ```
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
    /// True when q = θ (T = I, θ0 = 0).
    ///
    /// ```
    /// assert!(nullspace::builtin::load("ur5").unwrap().coordinates().is_identity());
    /// ```
    pub fn is_identity(&self) -> bool {
        self.identity
    }
}

/// What a [`ModelWarning`] is about.
///
/// ```
/// use nullspace::model::WarningKind;
/// assert_eq!(WarningKind::NonPhysicalInertia.as_str(), "non_physical_inertia");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WarningKind {
    /// A link's inertia is not physical (not positive semi-definite, triangle inequality
    /// violated, rotational inertia without mass) and was kept as given
    /// ([`InertiaPolicy::Keep`](description::InertiaPolicy::Keep)).
    NonPhysicalInertia,
    /// A link's non-physical inertia was replaced by the nearest physical one
    /// ([`InertiaPolicy::Project`](description::InertiaPolicy::Project)).
    ProjectedInertia,
    /// A generalized coordinate moves only bodies without mass, inertia or armature, so the
    /// inertia matrix B(q) is singular at every q: B⁻¹, forward dynamics and simulation are
    /// undefined (kinematics and inverse dynamics are not affected).
    MasslessBody,
}

impl WarningKind {
    /// The name used in JSON (`non_physical_inertia`, `projected_inertia`, `massless_body`).
    ///
    /// ```
    /// assert_eq!(nullspace::model::WarningKind::MasslessBody.as_str(), "massless_body");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            WarningKind::NonPhysicalInertia => "non_physical_inertia",
            WarningKind::ProjectedInertia => "projected_inertia",
            WarningKind::MasslessBody => "massless_body",
        }
    }
}

/// Something about a model that was accepted but that the user should know: a non-physical
/// inertia kept as given, an inertia that was projected, a massless moving body. Listed by
/// [`Model::warnings`], all at once, with the element and its line.
///
/// # Examples
///
/// ```
/// let urdf = r#"<robot name="r"><link name="base"/>
///   <link name="arm"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>
///   <joint name="j" type="continuous"><parent link="base"/><child link="arm"/></joint></robot>"#;
/// let model = nullspace::io::urdf::parse(urdf, "r.urdf").unwrap().build().unwrap();
/// let w = &model.warnings()[0];
/// assert_eq!((w.kind, w.element.as_str(), w.line), (nullspace::model::WarningKind::NonPhysicalInertia, "link 'arm'", Some(2)));
/// assert_eq!(w.principal_moments, Some([1.0, 1.0, 3.0]));
/// assert!(w.to_string().starts_with("link 'arm' (line 2): "));
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModelWarning {
    /// What it is about.
    pub kind: WarningKind,
    /// The element, e.g. `link 'base'` or `joint 'finger'`.
    pub element: String,
    /// 1-based line of the element in its file, when known.
    pub line: Option<usize>,
    /// What is wrong and what was done, in words.
    pub message: String,
    /// For inertia warnings: the principal moments about the COM as given, ascending, kg·m².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub principal_moments: Option<[f64; 3]>,
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.element)?;
        if let Some(l) = self.line {
            write!(f, " (line {l})")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// An immutable robot model. Build it from a [`ModelDescription`], a URDF
/// (`nullspace::io::urdf`) or our TOML format (`nullspace::io::toml`), in `nullspace-io`; pair it with a
/// [`Data`](crate::Data) workspace for computations.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
/// assert_eq!(model.name(), "planar3r-absolute");
/// assert_eq!((model.nq(), model.nv(), model.n_joints(), model.n_bodies()), (3, 3, 3, 4));
/// assert_eq!(model.parent(2), 1);
/// assert_eq!(model.joints().len(), 3);
/// assert_eq!(model.bodies().len(), 4);
/// assert_eq!(model.gravity(), nalgebra::Vector3::new(0.0, 0.0, -9.81));
/// assert_eq!(model.coordinate_names().len(), 3);
/// assert_eq!(model.parameters()["l1"], 1.0);
/// assert!(model.notes().is_empty() && model.warnings().is_empty());
/// assert_eq!(model.description().name, "planar3r-absolute");
/// assert!((model.total_mass() - 2.3).abs() < 1e-12);
/// assert_eq!(model.mimic(0), None);
/// ```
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
    pub(crate) warnings: Vec<ModelWarning>,
    /// For each joint coordinate: the mimic leader's joint index, when this joint mimics.
    pub(crate) mimics: Vec<Option<(usize, f64, f64)>>,
    /// Sizes of q and v (generalized coordinates).
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    /// Sizes of the joint coordinates θ and velocities θ̇ (Σ nq and Σ nv of the joints).
    pub(crate) nq_theta: usize,
    pub(crate) nv_theta: usize,
    /// The first joint with more than one degree of freedom or a non-linear configuration
    /// space, if any.
    pub(crate) first_non_euclidean: Option<usize>,
    /// `(first entry in q, length)` of every unit-norm part of q (a quaternion, a planar
    /// joint's `(cos θ, sin θ)`), for [`Model::check_configuration`].
    pub(crate) unit_parts: Vec<(usize, usize)>,
}

impl Model {
    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of generalized coordinates, the length of q (a spherical joint has 4).
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert_eq!(model.nq(), 6);
    /// ```
    #[inline]
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// Number of generalized velocities, the length of v, of τ and of a Jacobian's rows
    /// (a spherical joint has 3). Equal to [`Model::nq`] when every joint is Euclidean.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert_eq!(model.nv(), 6);
    /// ```
    #[inline]
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// True when every joint is revolute, continuous or prismatic (one degree of freedom, a
    /// linear configuration: `nq = nv`, q + v is a configuration, θ = T q + θ0 applies).
    ///
    /// ```
    /// assert!(nullspace::builtin::load("ur5").unwrap().is_euclidean());
    /// ```
    pub fn is_euclidean(&self) -> bool {
        self.first_non_euclidean.is_none()
    }

    /// `Ok` when every joint is Euclidean ([`Model::is_euclidean`]); otherwise an error naming
    /// the first multi-DoF joint and saying that `what` supports only one-degree-of-freedom
    /// joints. Algorithms that treat q as a vector (CLIK, simulation, joint tasks,
    /// constraints, the symbolic derivation) call it first, so that they refuse such a model
    /// instead of misbehaving.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidModel`] naming the joint, its kind, nq and nv.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert!(model.require_euclidean("closed-loop IK").is_ok());
    /// ```
    pub fn require_euclidean(&self, what: &str) -> Result<()> {
        match self.first_non_euclidean.and_then(|i| self.joints.get(i)) {
            None => Ok(()),
            Some(j) => Err(Error::InvalidModel {
                element: format!("joint '{}'", j.name),
                message: format!(
                    "is {} (nq {}, nv {}): {what} supports only one-degree-of-freedom joints \
                     (revolute, continuous, prismatic) so far",
                    j.model.as_str(),
                    j.model.nq(),
                    j.model.nv()
                ),
            }),
        }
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
    ///
    /// ```
    /// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
    /// let names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
    /// assert!(names.contains(&"link1") && names.contains(&"ee"));
    /// ```
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame with this name.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] listing the frames when there is none by that name.
    ///
    /// ```
    /// let model = nullspace::builtin::load("planar3r").unwrap();
    /// assert!(model.frame_id("ee_link").is_ok() && model.frame_id("ee").is_err());
    /// ```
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
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when `id` is out of range.
    ///
    /// ```
    /// let model = nullspace::builtin::load("planar3r").unwrap();
    /// assert_eq!(model.frame(nullspace::FrameId(0)).unwrap().body, 0);
    /// assert!(model.frame(nullspace::FrameId(model.frames().len())).is_err());
    /// ```
    pub fn frame(&self, id: FrameId) -> Result<&Frame> {
        self.frames.get(id.0).ok_or_else(|| Error::OutOfRange {
            what: "frame id".into(),
            message: format!(
                "{} is out of range (the model has {} frames)",
                id.0,
                self.frames.len()
            ),
        })
    }

    /// The index (into [`Model::joints`]) of the joint with this name.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] listing the joints when there is none by that name.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert_eq!(model.joint_index("elbow_joint").unwrap(), 2);
    /// ```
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
    ///
    /// ```
    /// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
    /// assert_eq!(model.coordinates().matrix.shape(), (3, 3));
    /// ```
    pub fn coordinates(&self) -> &CoordinateMap {
        &self.coordinates
    }

    /// Names of the generalized coordinates, in the order of q.
    pub fn coordinate_names(&self) -> &[String] {
        &self.coordinates.names
    }

    /// Names of the velocities, in the order of v (and of q̈, τ, the Jacobian columns): the
    /// coordinate names on a Euclidean model; a multi-DoF joint's velocities are
    /// `name.wx, name.wy, name.wz` (spherical), `name.vx … name.wz` (free-flyer, linear
    /// first), `name.vx, name.vy, name.w` (planar).
    ///
    /// ```
    /// let d = nullspace::builtin::description("ur5").unwrap().description;
    /// let model = d.planar_root().build().unwrap();
    /// assert_eq!(model.velocity_names()[..3], ["root_joint.vx", "root_joint.vy", "root_joint.w"]);
    /// assert_eq!(model.velocity_names().len(), model.nv());
    /// ```
    pub fn velocity_names(&self) -> Vec<String> {
        if self.first_non_euclidean.is_none() {
            return self.coordinates.names.clone();
        }
        let mut out = Vec::with_capacity(self.nv);
        for j in &self.joints {
            out.extend(j.model.velocity_names(&j.name));
        }
        out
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

    /// The notes, to add to (for the loaders of `nullspace-io`).
    #[doc(hidden)]
    pub fn notes_mut(&mut self) -> &mut Vec<String> {
        &mut self.notes
    }

    /// Things the loader wants the user to know (ignored URDF elements, merged joints, …).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// What was accepted but deserves attention (non-physical inertias kept or projected,
    /// massless moving bodies), every one at once.
    ///
    /// ```
    /// assert!(nullspace::builtin::load("ur5").unwrap().warnings().is_empty());
    /// ```
    pub fn warnings(&self) -> &[ModelWarning] {
        &self.warnings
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
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when `q` is not of length nq or `theta` of length Σ nq of the
    /// joints (n_joints on a Euclidean model), [`Error::NonFinite`] for a non-finite `q`,
    /// [`Error::OutOfRange`] for a spherical joint's quaternion that is not unit.
    ///
    /// ```
    /// let model = nullspace::builtin::load("planar3r-absolute").unwrap();
    /// let mut theta = [0.0; 3];
    /// model.joint_positions(&[0.5, 0.75, 0.25], &mut theta).unwrap();
    /// assert_eq!(theta, [0.5, 0.25, -0.5]); // θ1 = q1, θi = qi − q(i−1)
    /// ```
    pub fn joint_positions(&self, q: &[f64], theta: &mut [f64]) -> Result<()> {
        self.check_configuration(q)?;
        if theta.len() != self.nq_theta {
            return Err(Error::Dimension {
                what: "theta".into(),
                expected: self.nq_theta,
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

    /// Checks a configuration: length nq, finite, and every spherical joint's quaternion of
    /// unit norm within 1e-6 (it is normalised where it is used). Every algorithm that takes
    /// q calls it. Does not allocate unless it fails.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`], [`Error::NonFinite`], or [`Error::OutOfRange`] naming the
    /// joint whose quaternion is not unit.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert!(model.check_configuration(&[0.0; 6]).is_ok());
    /// assert!(model.check_configuration(&[0.0; 5]).is_err());
    /// ```
    #[inline]
    pub fn check_configuration(&self, q: &[f64]) -> Result<()> {
        crate::error::check_vector("q", q, self.nq)?;
        for &(start, len) in &self.unit_parts {
            let qj = q.get(start..start + len).unwrap_or(&[]);
            let norm = qj.iter().map(|x| x * x).sum::<f64>().sqrt();
            let e = (norm - 1.0).abs();
            if e.is_nan() || e > 1e-6 {
                return self.check_quaternions(q);
            }
        }
        Ok(())
    }

    /// The `(start, len)` of the unit-norm parts of q of these joints ([`Model::unit_parts`]).
    pub(crate) fn unit_parts_of(joints: &[Joint]) -> Vec<(usize, usize)> {
        joints
            .iter()
            .filter_map(|j| j.model.unit_part().map(|(o, l)| (j.idx_q + o, l)))
            .collect()
    }

    /// The error for the first unit-norm part of `q` that is not of unit norm (`Ok` if none).
    #[cold]
    #[inline(never)]
    fn check_quaternions(&self, q: &[f64]) -> Result<()> {
        for j in &self.joints {
            let Some((offset, len)) = j.model.unit_part() else {
                continue;
            };
            let start = j.idx_q + offset;
            let qj = q.get(start..start + len).unwrap_or(&[]);
            let norm = qj.iter().map(|x| x * x).sum::<f64>().sqrt();
            let e = (norm - 1.0).abs();
            if e.is_nan() || e > 1e-6 {
                let part = j.model.unit_part_name();
                return Err(Error::OutOfRange {
                    what: format!("q[{}..{}]", start, start + len),
                    message: format!(
                        "{part} of {} joint '{}' has norm {norm} instead of 1 (normalise it, or step with Model::integrate)",
                        j.kind.as_str(),
                        j.name,
                    ),
                });
            }
        }
        Ok(())
    }

    /// `out = q ⊕ v`, the configuration reached from `q` with the velocity `v` in unit time,
    /// joint by joint ([`JointModel::integrate`]; `q + v` on a Euclidean model, in its
    /// generalized coordinates). Pinocchio's `integrate`.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`]/[`Error::NonFinite`] for `q` (length nq), `v` (nv) or `out` (nq).
    ///
    /// ```
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let mut q1 = [0.0; 2];
    /// model.integrate(&[0.5, 0.25], &[0.1, -0.25], &mut q1).unwrap();
    /// assert_eq!(q1, [0.6, 0.0]);
    /// ```
    pub fn integrate(&self, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_configuration(q)?;
        crate::error::check_vector("v", v, self.nv)?;
        crate::error::check_length("out", self.nq, out.len())?;
        if self.first_non_euclidean.is_none() {
            for ((o, a), b) in out.iter_mut().zip(q).zip(v) {
                *o = a + b;
            }
            return Ok(());
        }
        for j in &self.joints {
            let (qj, vj) = (
                j.idx_q..j.idx_q + j.model.nq(),
                j.idx_v..j.idx_v + j.model.nv(),
            );
            if let (Some(qs), Some(vs), Some(os)) = (q.get(qj.clone()), v.get(vj), out.get_mut(qj))
            {
                j.model.integrate(qs, vs, os);
            }
        }
        Ok(())
    }

    /// `q ← q ⊕ dt v` in place, joint by joint (`q += dt v` on a Euclidean model): the
    /// configuration update of CLIK and of the simulation. Does not allocate and does not
    /// check: `q` has nq entries and `v` nv (shorter slices leave the rest of q unchanged).
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap().description().clone().planar_root().build().unwrap();
    /// let mut q = model.neutral();
    /// let mut v = vec![0.0; model.nv()];
    /// v[2] = std::f64::consts::PI; // turn the base by π/2 in 0.5 s
    /// model.integrate_in_place(&mut q, &v, 0.5);
    /// assert!(q[2].abs() < 1e-15 && (q[3] - 1.0).abs() < 1e-15);
    /// ```
    pub fn integrate_in_place(&self, q: &mut [f64], v: &[f64], dt: f64) {
        if self.first_non_euclidean.is_none() {
            for (qi, vi) in q.iter_mut().zip(v) {
                *qi += dt * vi;
            }
            return;
        }
        for j in &self.joints {
            let (nq, nv) = (j.model.nq(), j.model.nv());
            let (mut q0, mut dv) = ([0.0; 7], [0.0; 6]);
            let (Some(qs), Some(vs)) = (
                q.get_mut(j.idx_q..j.idx_q + nq),
                v.get(j.idx_v..j.idx_v + nv),
            ) else {
                continue;
            };
            for (a, b) in q0.iter_mut().zip(qs.iter()) {
                *a = *b;
            }
            for (a, b) in dv.iter_mut().zip(vs) {
                *a = dt * b;
            }
            j.model.integrate(&q0, &dv, qs);
        }
    }

    /// The value of each 1-DoF joint at its velocity index (`out[idx_v] = q[idx_q]`, length
    /// nv), 0 for the velocities of a multi-DoF joint: what per-velocity position limits
    /// apply to. On a Euclidean model, `out = q`. Does not allocate.
    ///
    /// ```
    /// let d = nullspace::builtin::description("ur5").unwrap().description;
    /// let model = d.planar_root().build().unwrap();
    /// let mut out = [9.0; 9];
    /// model.joint_values_per_velocity(&[1.0, 2.0, 1.0, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6], &mut out);
    /// assert_eq!(out, [0.0, 0.0, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    /// ```
    pub fn joint_values_per_velocity(&self, q: &[f64], out: &mut [f64]) {
        for j in &self.joints {
            let nv = j.model.nv();
            let value = match (j.model.is_euclidean(), q.get(j.idx_q)) {
                (true, Some(x)) => *x,
                _ => 0.0,
            };
            if let Some(os) = out.get_mut(j.idx_v..j.idx_v + nv) {
                os.iter_mut().for_each(|o| *o = value);
            }
        }
    }

    /// `out = J_r(δ)⁻¹ v` joint by joint ([`JointModel::local_rate`]): the rate of the local
    /// coordinates δ (length nv) of `q = q_b ⊕ δ` moving with velocity `v`; `out = v` on a
    /// Euclidean model. Does not allocate.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let mut out = [0.0; 6];
    /// model.local_rate(&[0.1; 6], &[1.0; 6], &mut out);
    /// assert_eq!(out, [1.0; 6]);
    /// ```
    pub fn local_rate(&self, d: &[f64], v: &[f64], out: &mut [f64]) {
        if self.first_non_euclidean.is_none() {
            for (o, x) in out.iter_mut().zip(v) {
                *o = *x;
            }
            return;
        }
        for j in &self.joints {
            let r = j.idx_v..j.idx_v + j.model.nv();
            if let (Some(ds), Some(vs), Some(os)) =
                (d.get(r.clone()), v.get(r.clone()), out.get_mut(r))
            {
                j.model.local_rate(ds, vs, os);
            }
        }
    }

    /// `out = q1 ⊖ q0`, the velocity `v` (length nv) with `integrate(q0, v) = q1`, joint by
    /// joint ([`JointModel::difference`]; `q1 − q0` on a Euclidean model). Pinocchio's
    /// `difference`.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`]/[`Error::NonFinite`] for `q0`, `q1` (length nq) or `out` (nv).
    ///
    /// ```
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let mut v = [0.0; 2];
    /// model.difference(&[0.5, 0.25], &[0.75, 0.0], &mut v).unwrap();
    /// assert_eq!(v, [0.25, -0.25]);
    /// ```
    pub fn difference(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_configuration(q0)?;
        self.check_configuration(q1)?;
        crate::error::check_length("out", self.nv, out.len())?;
        if self.first_non_euclidean.is_none() {
            for ((o, a), b) in out.iter_mut().zip(q0).zip(q1) {
                *o = b - a;
            }
            return Ok(());
        }
        for j in &self.joints {
            let (qj, vj) = (
                j.idx_q..j.idx_q + j.model.nq(),
                j.idx_v..j.idx_v + j.model.nv(),
            );
            if let (Some(a), Some(b), Some(os)) = (q0.get(qj.clone()), q1.get(qj), out.get_mut(vj))
            {
                j.model.difference(a, b, os);
            }
        }
        Ok(())
    }

    /// The neutral configuration: zeros, and the identity quaternion `(0, 0, 0, 1)` for a
    /// spherical joint (Pinocchio's `neutral`). On a Euclidean model with a coordinate map it
    /// is q = 0.
    ///
    /// ```
    /// assert_eq!(nullspace::builtin::load("ur5").unwrap().neutral(), vec![0.0; 6]);
    /// ```
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        if self.first_non_euclidean.is_some() {
            for j in &self.joints {
                if let Some(qs) = q.get_mut(j.idx_q..j.idx_q + j.model.nq()) {
                    j.model.neutral(qs);
                }
            }
        }
        q
    }

    /// A configuration drawn uniformly within the position limits (revolute joints within
    /// [−π, π] at most, unlimited prismatic joints within [−1, 1] m, spherical joints
    /// uniformly on SO(3)), in generalized coordinates. Without an identity coordinate map,
    /// every q is drawn from [−π, π].
    ///
    /// ```
    /// use nullspace::rng::SplitMix64;
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let q = model.random_configuration(&mut SplitMix64::new(3));
    /// assert!(q[0].abs() <= std::f64::consts::PI && (0.0..=1.0).contains(&q[1]));
    /// ```
    pub fn random_configuration(&self, rng: &mut crate::rng::SplitMix64) -> Vec<f64> {
        if !self.coordinates.identity {
            return (0..self.nq())
                .map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
                .collect();
        }
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            let (lo, hi) = if j.model.column_is_rotational(0) {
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
            if let Some(qs) = q.get_mut(j.idx_q..j.idx_q + j.model.nq()) {
                j.model.random(rng, lo, hi, qs);
            }
        }
        q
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
