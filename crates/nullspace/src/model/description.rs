//! The description of a robot: what a model file says, before it is checked and compiled
//! into a [`Model`](super::Model).
//!
//! This is the schema of our TOML format (version 1, documented in `docs/model-format.md`)
//! and the builder of the Rust API. The URDF reader produces one as well, so that every
//! model goes through the same checks. A `Model` keeps the description it was built from,
//! which makes `Model → TOML → Model` lossless.
//!
//! Numbers may be written as expressions over the model's named `parameters`
//! (`"q2 - d"` is not allowed, but `"-d"`, `"l/2"` and `"m*l^2/12"` are); see
//! [`crate::expr`].

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The format tag written at the top of every model file.
pub const FORMAT: &str = "nullspace-model";
/// The current version of the format.
pub const VERSION: u32 = 1;

/// A number, or an expression over the model's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Scalar {
    /// A plain number.
    Number(f64),
    /// An expression such as `"-d"` or `"m*l^2/12"`.
    Expr(String),
}

impl From<f64> for Scalar {
    fn from(x: f64) -> Self {
        Scalar::Number(x)
    }
}

impl From<&str> for Scalar {
    fn from(s: &str) -> Self {
        Scalar::Expr(s.to_string())
    }
}

/// Three scalars, e.g. `xyz = [0, 0, "h"]`.
pub type Vec3 = [Scalar; 3];

/// Converts three numbers to a [`Vec3`].
pub fn vec3(v: [f64; 3]) -> Vec3 {
    [
        Scalar::Number(v[0]),
        Scalar::Number(v[1]),
        Scalar::Number(v[2]),
    ]
}

/// A whole robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelDescription {
    /// Always `"nullspace-model"`.
    pub format: String,
    /// Format version; this library reads version 1.
    pub version: u32,
    /// The robot's name.
    pub name: String,
    /// Named numeric parameters, usable in any number below and overridable with
    /// `--param NAME=VALUE`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub parameters: BTreeMap<String, f64>,
    /// Gravity in the world frame, m/s²; default (0, 0, −9.81).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<Vec3>,
    /// The generalized coordinates q: `"joint"` (default), `"absolute"` (absolute link
    /// angles of a chain with parallel revolute axes), or a custom linear map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<CoordinatesDescription>,
    /// A planar chain in the xy-plane, expanded into links and joints when built.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planar: Option<PlanarDescription>,
    /// Links (rigid bodies).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkDescription>,
    /// Joints between links.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<JointDescription>,
    /// Named operational frames attached to links.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<FrameDescription>,
    /// Joints frozen at a value (rad or m): they leave q, like Pinocchio's
    /// `buildReducedModel`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub locked: BTreeMap<String, f64>,
    /// Where the description came from (a file path, `builtin:NAME`), for error messages.
    #[serde(skip)]
    pub source: String,
}

impl ModelDescription {
    /// An empty description named `name`.
    pub fn new(name: impl Into<String>) -> Self {
        ModelDescription {
            format: FORMAT.to_string(),
            version: VERSION,
            name: name.into(),
            parameters: BTreeMap::new(),
            gravity: None,
            coordinates: None,
            planar: None,
            links: Vec::new(),
            joints: Vec::new(),
            frames: Vec::new(),
            locked: BTreeMap::new(),
            source: String::new(),
        }
    }

    /// Adds a link.
    pub fn link(mut self, link: LinkDescription) -> Self {
        self.links.push(link);
        self
    }

    /// Adds a joint.
    pub fn joint(mut self, joint: JointDescription) -> Self {
        self.joints.push(joint);
        self
    }

    /// Adds a named frame.
    pub fn frame(mut self, frame: FrameDescription) -> Self {
        self.frames.push(frame);
        self
    }

    /// Sets (or adds) a parameter.
    pub fn parameter(mut self, name: impl Into<String>, value: f64) -> Self {
        self.parameters.insert(name.into(), value);
        self
    }

    /// Changes the value of an existing parameter (what `--param NAME=VALUE` does).
    pub fn set_parameter(&mut self, name: &str, value: f64) -> crate::Result<()> {
        if !value.is_finite() {
            return Err(crate::Error::NonFinite {
                what: format!("parameter {name}"),
                index: 0,
                value,
            });
        }
        match self.parameters.get_mut(name) {
            Some(v) => {
                *v = value;
                Ok(())
            }
            None => Err(crate::Error::UnknownName {
                kind: "parameter",
                name: name.to_string(),
                known: self.parameters.keys().cloned().collect(),
            }),
        }
    }

    /// Sets the gravity vector, m/s².
    pub fn gravity(mut self, g: [f64; 3]) -> Self {
        self.gravity = Some(vec3(g));
        self
    }

    /// Freezes a joint at `value`.
    pub fn lock(mut self, joint: impl Into<String>, value: f64) -> Self {
        self.locked.insert(joint.into(), value);
        self
    }

    /// Chooses the generalized coordinates.
    pub fn coordinates(mut self, c: CoordinatesDescription) -> Self {
        self.coordinates = Some(c);
        self
    }

    /// Checks and compiles the description into a model.
    pub fn build(&self) -> crate::Result<super::Model> {
        super::build::build(self)
    }
}

/// The choice of generalized coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CoordinatesDescription {
    /// `"joint"` or `"absolute"`.
    Named(String),
    /// θ = T q + θ0 over the model's independent joints (in tree order).
    Map(CoordinateMapDescription),
}

impl CoordinatesDescription {
    /// Joint coordinates (q = θ).
    pub fn joint() -> Self {
        CoordinatesDescription::Named("joint".into())
    }
    /// Absolute link angles.
    pub fn absolute() -> Self {
        CoordinatesDescription::Named("absolute".into())
    }
}

/// A custom linear coordinate map θ = T q + θ0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinateMapDescription {
    /// Names of the generalized coordinates (nq of them).
    pub names: Vec<String>,
    /// T, rows = independent joints in tree order, columns = generalized coordinates.
    pub matrix: Vec<Vec<f64>>,
    /// θ0, one per independent joint; default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<Vec<f64>>,
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LinkDescription {
    /// Unique name; every link is also a frame of the model.
    pub name: String,
    /// Mass, kg (default 0: a massless link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Scalar>,
    /// Centre of mass in the link frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<Vec3>,
    /// Orientation of the axes in which `inertia` is given (URDF `<inertial><origin rpy>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_rpy: Option<Vec3>,
    /// Inertia about the COM, `[ixx, ixy, ixz, iyy, iyz, izz]`, kg·m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<[Scalar; 6]>,
    /// 1-based line in the source file, when known (URDF), for error messages.
    #[serde(skip)]
    pub line: Option<usize>,
}

impl LinkDescription {
    /// A massless link.
    pub fn new(name: impl Into<String>) -> Self {
        LinkDescription {
            name: name.into(),
            ..Default::default()
        }
    }

    /// Sets the inertial parameters: mass, COM and inertia `[ixx, ixy, ixz, iyy, iyz, izz]`
    /// about the COM in link axes.
    pub fn inertial(mut self, mass: f64, com: [f64; 3], inertia: [f64; 6]) -> Self {
        self.mass = Some(mass.into());
        self.com = Some(vec3(com));
        self.inertia = Some(inertia.map(Scalar::Number));
        self
    }
}

/// The kinds of joint a file may name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    /// Rotation about `axis`, with position limits.
    Revolute,
    /// Rotation about `axis`, without position limits.
    Continuous,
    /// Translation along `axis`.
    Prismatic,
    /// No motion: merged into the parent body.
    Fixed,
}

/// A joint: the child link's frame is `parent_from_child = origin · motion(θ)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDescription {
    /// Unique name.
    pub name: String,
    /// Kind of motion.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Parent link.
    pub parent: String,
    /// Child link.
    pub child: String,
    /// Joint frame origin in the parent link frame, m (URDF `<origin xyz>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xyz: Option<Vec3>,
    /// Joint frame orientation in the parent link frame (URDF `<origin rpy>`), rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<Vec3>,
    /// Axis in the joint frame (normalised when built); default (1, 0, 0) as in URDF.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Vec3>,
    /// Position, velocity and effort limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsDescription>,
    /// This joint follows another: θ = multiplier · θ_leader + offset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mimic: Option<MimicDescription>,
    /// Rotor inertia reflected to the joint, kg·m² or kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub armature: Option<Scalar>,
    /// Viscous friction coefficient, N·m·s/rad or N·s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Scalar>,
    /// Coulomb friction, N·m or N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<Scalar>,
    /// 1-based line in the source file, when known (URDF), for error messages.
    #[serde(skip)]
    pub line: Option<usize>,
}

impl JointDescription {
    /// A joint of `kind` from `parent` to `child`, at the parent's origin, axis x.
    pub fn new(
        name: impl Into<String>,
        kind: JointType,
        parent: impl Into<String>,
        child: impl Into<String>,
    ) -> Self {
        JointDescription {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            xyz: None,
            rpy: None,
            axis: None,
            limits: None,
            mimic: None,
            armature: None,
            damping: None,
            friction: None,
            line: None,
        }
    }

    /// Sets the joint frame's placement in the parent link.
    pub fn origin(mut self, xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        self.xyz = Some(vec3(xyz));
        self.rpy = Some(vec3(rpy));
        self
    }

    /// Sets the axis.
    pub fn axis(mut self, axis: [f64; 3]) -> Self {
        self.axis = Some(vec3(axis));
        self
    }

    /// Sets the position limits.
    pub fn position_limits(mut self, lower: f64, upper: f64) -> Self {
        let mut l = self.limits.unwrap_or_default();
        l.lower = Some(lower.into());
        l.upper = Some(upper.into());
        self.limits = Some(l);
        self
    }
}

/// Joint limits; an absent one is unlimited.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LimitsDescription {
    /// Lower position limit, rad or m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<Scalar>,
    /// Upper position limit, rad or m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<Scalar>,
    /// Velocity limit (absolute value), rad/s or m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Scalar>,
    /// Effort limit (absolute value), N·m or N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort: Option<Scalar>,
}

/// A mimic coupling: θ = multiplier · θ_leader + offset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MimicDescription {
    /// The leader joint.
    pub joint: String,
    /// Default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multiplier: Option<f64>,
    /// Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

/// A named frame rigidly attached to a link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameDescription {
    /// Unique among frames (links are frames too).
    pub name: String,
    /// The link it is attached to.
    pub parent: String,
    /// Origin in the link frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xyz: Option<Vec3>,
    /// Orientation in the link frame, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<Vec3>,
}

impl FrameDescription {
    /// A frame at `xyz` in link `parent`, axes aligned with the link.
    pub fn new(name: impl Into<String>, parent: impl Into<String>, xyz: [f64; 3]) -> Self {
        FrameDescription {
            name: name.into(),
            parent: parent.into(),
            xyz: Some(vec3(xyz)),
            rpy: None,
        }
    }
}

/// A planar chain in the xy-plane: link i starts at joint i, extends `length` along its own
/// x axis, and joint i+1 sits at its tip. Revolute joints rotate about z; prismatic joints
/// slide along the x axis of the previous link (the direction the chain points in).
///
/// The builder names the links `link1…linkN` (on the base link `base`), the joints
/// `joint1…jointN` and adds a frame `linkI_tip` at each link's tip, and `ee` at the last
/// tip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarDescription {
    /// The links, from the base outwards.
    pub links: Vec<PlanarLinkDescription>,
}

/// One link of a planar chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarLinkDescription {
    /// The joint at the link's base: `revolute` (or `R`) or `prismatic` (or `P`).
    pub joint: String,
    /// Length along the link's x axis, m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<Scalar>,
    /// Mass, kg (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Scalar>,
    /// Position of the COM along the link's x axis, m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<Scalar>,
    /// Moment of inertia about the z axis through the COM, kg·m². The builder completes it
    /// as a lamina in the xy-plane: ixx = iyy = izz/2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Scalar>,
    /// Position limits, rad or m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsDescription>,
}

impl PlanarLinkDescription {
    /// A massless link.
    pub fn new(joint: &str, length: f64) -> Self {
        PlanarLinkDescription {
            joint: joint.to_string(),
            length: Some(length.into()),
            mass: None,
            com: None,
            inertia: None,
            limits: None,
        }
    }
}
