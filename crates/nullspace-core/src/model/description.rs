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
//!
//! # Examples
//!
//! A pendulum built in code: a 2 kg point mass 0.5 m from a revolute pivot, so `B = m r²`.
//!
//! ```
//! use nullspace::model::description::*;
//! let description = ModelDescription::new("pendulum")
//!     .link(LinkDescription::new("base"))
//!     .link(LinkDescription::new("arm").inertial(2.0, [0.5, 0.0, 0.0], [0.0; 6]))
//!     .joint(JointDescription::new("pivot", JointType::Revolute, "base", "arm").axis([0.0, 0.0, 1.0]))
//!     .frame(FrameDescription::new("tip", "arm", [1.0, 0.0, 0.0]));
//! let model = description.gravity([0.0, -9.81, 0.0]).build().unwrap();
//! let mut data = nullspace::Data::new(&model);
//! let b = nullspace::dynamics::crba(&model, &mut data, &[0.0]).unwrap();
//! assert!((b[(0, 0)] - 2.0 * 0.25).abs() < 1e-15);
//! assert_eq!(model.frames().len(), 3); // base, arm, tip
//! ```

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The format tag written at the top of every model file.
///
/// ```
/// assert!(nullspace::builtin::text("rp-line").unwrap().contains(nullspace::model::description::FORMAT));
/// ```
pub const FORMAT: &str = "nullspace-model";
/// The current version of the format.
///
/// ```
/// assert_eq!(nullspace::ModelDescription::new("x").version, nullspace::model::description::VERSION);
/// ```
pub const VERSION: u32 = 1;

/// A number, or an expression over the model's parameters (see [`crate::expr`]), evaluated
/// when the description is built.
///
/// # Examples
///
/// ```
/// use nullspace::model::description::Scalar;
/// assert_eq!(Scalar::from(0.5), Scalar::Number(0.5));
/// assert_eq!(Scalar::from("m*l^2/12"), Scalar::Expr("m*l^2/12".into()));
/// ```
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
///
/// ```
/// use nullspace::model::description::{Scalar, Vec3};
/// let xyz: Vec3 = [0.0.into(), 0.0.into(), "h".into()];
/// assert_eq!(xyz[2], Scalar::Expr("h".into()));
/// ```
pub type Vec3 = [Scalar; 3];

/// Converts three numbers to a [`Vec3`].
///
/// ```
/// use nullspace::model::description::{vec3, Scalar};
/// assert_eq!(vec3([1.0, 2.0, 3.0])[1], Scalar::Number(2.0));
/// ```
pub fn vec3(v: [f64; 3]) -> Vec3 {
    [
        Scalar::Number(v[0]),
        Scalar::Number(v[1]),
        Scalar::Number(v[2]),
    ]
}

/// A whole robot: the schema of our model TOML (`docs/model-format.md`) and the builder of the
/// Rust API. Every builder method returns the description, to chain.
///
/// # Examples
///
/// ```
/// use nullspace::model::description::*;
/// let description = ModelDescription::new("pendulum")
///     .link(LinkDescription::new("base"))
///     .link(LinkDescription::new("arm").inertial(2.0, [0.5, 0.0, 0.0], [0.0; 6]))
///     .joint(JointDescription::new("pivot", JointType::Revolute, "base", "arm").axis([0.0, 0.0, 1.0]))
///     .frame(FrameDescription::new("tip", "arm", [1.0, 0.0, 0.0]));
/// let model = description
///     .parameter("l", 1.0)
///     .gravity([0.0, -9.81, 0.0])
///     .coordinates(CoordinatesDescription::joint())
///     .build()
///     .unwrap();
/// assert_eq!((model.nq(), model.parameters()["l"]), (1, 1.0));
/// assert_eq!(model.gravity().y, -9.81);
/// ```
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
    /// Joints frozen at a whole configuration (`nq` values in the joint's layout, e.g.
    /// `x, y, z, qx, qy, qz, qw` for a floating joint; none for its neutral configuration):
    /// how a multi-DoF joint is locked, as Pinocchio's `buildReducedModel(model, joints, q)`.
    /// A one-DoF joint here takes one value (or none: 0).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub locked_configurations: BTreeMap<String, Vec<f64>>,
    /// Where the description came from (a file path, `builtin:NAME`), for error messages.
    #[serde(skip)]
    pub source: String,
    /// What the build does with a non-physical inertia (default: keep it and warn).
    #[serde(skip)]
    pub inertia_policy: InertiaPolicy,
}

/// What [`ModelDescription::build`] does with a link whose inertia is not physical (not
/// positive semi-definite, triangle inequality violated, rotational inertia without mass;
/// see [`SpatialInertia::validate`](crate::spatial::SpatialInertia::validate), whose
/// absolute floor already accepts round-off). A negative mass or a non-finite value is
/// refused under every policy.
///
/// # Examples
///
/// ```
/// use nullspace::model::description::InertiaPolicy;
/// let urdf = r#"<robot name="r"><link name="base"/>
///   <link name="arm"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>
///   <joint name="j" type="continuous"><parent link="base"/><child link="arm"/></joint></robot>"#;
/// let mut loaded = nullspace::io::urdf::parse(urdf, "r.urdf").unwrap();
/// assert_eq!(loaded.build().unwrap().warnings().len(), 1); // Keep: loads, with a warning
/// loaded.description.inertia_policy = InertiaPolicy::Strict;
/// assert!(loaded.build().is_err());
/// loaded.description.inertia_policy = InertiaPolicy::Project;
/// let projected = loaded.build().unwrap();
/// assert!(projected.bodies()[1].inertia.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InertiaPolicy {
    /// Keep the inertia as given and list a [`ModelWarning`](super::ModelWarning) (what
    /// Pinocchio does, so that results stay comparable).
    #[default]
    Keep,
    /// Refuse the model, naming every link at fault.
    Strict,
    /// Replace it by the nearest physical inertia
    /// ([`SpatialInertia::nearest_physical`](crate::spatial::SpatialInertia::nearest_physical))
    /// and list a warning; the model's description carries the projected numbers.
    Project,
}

impl ModelDescription {
    /// An empty description named `name` (format [`FORMAT`], version [`VERSION`]).
    ///
    /// ```
    /// let d = nullspace::ModelDescription::new("empty");
    /// assert!(d.links.is_empty() && d.build().is_err()); // a model needs a root link
    /// ```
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
            locked_configurations: BTreeMap::new(),
            source: String::new(),
            inertia_policy: InertiaPolicy::Keep,
        }
    }

    /// Adds a link.
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let d = ModelDescription::new("one").link(LinkDescription::new("base"));
    /// assert_eq!(d.links[0].name, "base");
    /// ```
    pub fn link(mut self, link: LinkDescription) -> Self {
        self.links.push(link);
        self
    }

    /// Adds a joint.
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let d = ModelDescription::new("x").joint(JointDescription::new("j", JointType::Prismatic, "a", "b"));
    /// assert_eq!(d.joints[0].kind, JointType::Prismatic);
    /// ```
    pub fn joint(mut self, joint: JointDescription) -> Self {
        self.joints.push(joint);
        self
    }

    /// Adds a named frame.
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let d = ModelDescription::new("x").frame(FrameDescription::new("tcp", "flange", [0.0, 0.0, 0.1]));
    /// assert_eq!(d.frames[0].parent, "flange");
    /// ```
    pub fn frame(mut self, frame: FrameDescription) -> Self {
        self.frames.push(frame);
        self
    }

    /// Sets (or adds) a parameter.
    ///
    /// ```
    /// let d = nullspace::ModelDescription::new("x").parameter("l", 0.3);
    /// assert_eq!(d.parameters["l"], 0.3);
    /// ```
    pub fn parameter(mut self, name: impl Into<String>, value: f64) -> Self {
        self.parameters.insert(name.into(), value);
        self
    }

    /// Changes the value of an existing parameter (what `--param NAME=VALUE` does).
    ///
    /// # Errors
    ///
    /// [`crate::Error::NonFinite`] for a non-finite value, [`crate::Error::UnknownName`] for a
    /// parameter the description does not have.
    ///
    /// ```
    /// let mut d = nullspace::builtin::description("rp-line").unwrap().description;
    /// d.set_parameter("m2", 3.0).unwrap();
    /// assert!(d.set_parameter("m3", 1.0).is_err());
    /// let model = d.build().unwrap();
    /// let mut data = nullspace::Data::new(&model);
    /// let b = nullspace::dynamics::crba(&model, &mut data, &[0.0, 1.0]).unwrap();
    /// assert!((b[(1, 1)] - 3.0).abs() < 1e-12); // B22 = m2
    /// ```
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

    /// Sets the gravity vector, m/s², world axes (default (0, 0, −9.81)).
    ///
    /// ```
    /// let d = nullspace::builtin::description("planar3r").unwrap().description.gravity([0.0, -9.81, 0.0]);
    /// assert_eq!(d.build().unwrap().gravity().y, -9.81);
    /// ```
    pub fn gravity(mut self, g: [f64; 3]) -> Self {
        self.gravity = Some(vec3(g));
        self
    }

    /// Freezes a joint at `value` (rad or m): it leaves q, like Pinocchio's `buildReducedModel`.
    ///
    /// ```
    /// let d = nullspace::builtin::description("ur5").unwrap().description.lock("wrist_3_joint", 0.0);
    /// assert_eq!(d.build().unwrap().nq(), 5);
    /// ```
    pub fn lock(mut self, joint: impl Into<String>, value: f64) -> Self {
        self.locked.insert(joint.into(), value);
        self
    }

    /// Freezes a joint at the configuration `values` (its `nq` values; none for its neutral
    /// configuration), as Pinocchio's `buildReducedModel`: the way to lock a spherical,
    /// floating, planar or translation joint. A joint of this description with one degree
    /// of freedom, or `values` of length 1, goes to [`ModelDescription::locked`] (none: 0),
    /// as [`ModelDescription::lock`].
    ///
    /// ```
    /// let d = nullspace::builtin::description("ur5").unwrap().description.floating_root();
    /// let model = d.lock_configuration("root_joint", vec![0.1, 0.2, 1.0, 0.0, 0.0, 0.0, 1.0]).build().unwrap();
    /// assert_eq!((model.nq(), model.joints()[0].name.as_str()), (6, "shoulder_pan_joint"));
    /// ```
    pub fn lock_configuration(mut self, joint: impl Into<String>, values: Vec<f64>) -> Self {
        let joint = joint.into();
        let multi = self
            .joints
            .iter()
            .any(|j| j.name == joint && j.kind.is_multi_dof());
        match values.as_slice() {
            [v] if !multi => {
                self.locked.insert(joint, *v);
            }
            [] if !multi => {
                self.locked.insert(joint, 0.0);
            }
            _ => {
                self.locked_configurations.insert(joint, values);
            }
        }
        self
    }

    /// Makes the base free-flying: a `floating` joint named `root_joint` from a new world link
    /// `universe` to the root link, first in the joint order, as Pinocchio's
    /// `buildModelFromUrdf(path, JointModelFreeFlyer())`. q gains 7 entries in front
    /// (`x, y, z, qx, qy, qz, qw`) and v 6 (the base twist in the base frame, linear first).
    /// A description without exactly one root link (or the `planar` shorthand) is left as it is;
    /// [`ModelDescription::root_joint_problem`] says why.
    ///
    /// ```
    /// let d = nullspace::builtin::description("ur5").unwrap().description.floating_root();
    /// let model = d.build().unwrap();
    /// assert_eq!((model.nq(), model.nv()), (13, 12));
    /// assert_eq!(model.joints()[0].name, "root_joint");
    /// ```
    pub fn floating_root(self) -> Self {
        self.root_joint(JointType::Floating)
    }

    /// Puts a mobile base under the model: a `planar` joint named `root_joint` from a new
    /// world link `universe` to the root link (x, y in the world's xy-plane, θ about z), as
    /// Pinocchio's `buildModelFromUrdf(path, JointModelPlanar())`. q gains 4 entries in front
    /// (`x, y, cos θ, sin θ`) and v 3 (`vx, vy, ω` in the base frame).
    ///
    /// ```
    /// let d = nullspace::builtin::description("ur5").unwrap().description.planar_root();
    /// let model = d.build().unwrap();
    /// assert_eq!((model.nq(), model.nv()), (10, 9));
    /// assert_eq!(model.neutral()[..4], [0.0, 0.0, 1.0, 0.0]);
    /// ```
    pub fn planar_root(self) -> Self {
        self.root_joint(JointType::Planar)
    }

    /// Why [`ModelDescription::floating_root`] and [`ModelDescription::planar_root`] would
    /// leave this description as it is (`None` when they can add the root joint): a planar-
    /// chain shorthand, or not exactly one root link (a link that is no joint's child).
    ///
    /// ```
    /// let ur5 = nullspace::builtin::description("ur5").unwrap().description;
    /// assert!(ur5.root_joint_problem().is_none());
    /// let rp = nullspace::builtin::description("rp-line").unwrap().description;
    /// assert!(rp.root_joint_problem().unwrap().contains("planar-chain shorthand"));
    /// ```
    pub fn root_joint_problem(&self) -> Option<String> {
        if self.planar.is_some() {
            return Some(
                "the model is written with the planar-chain shorthand ([planar]), which takes no \
                 root joint: write its links and joints out"
                    .into(),
            );
        }
        match self.root_links().as_slice() {
            [_] => None,
            [] => Some("the model has no root link (every link is a joint's child)".into()),
            many => Some(format!(
                "the model has {} root links ({}): a root joint needs exactly one",
                many.len(),
                many.join(", ")
            )),
        }
    }

    /// The links that are no joint's child.
    fn root_links(&self) -> Vec<String> {
        let is_child = |name: &str| self.joints.iter().any(|j| j.child == name);
        self.links
            .iter()
            .filter(|l| !is_child(&l.name))
            .map(|l| l.name.clone())
            .collect()
    }

    /// A `kind` joint named `root_joint` from a new link `universe` to the only root link.
    fn root_joint(mut self, kind: JointType) -> Self {
        let roots = self.root_links();
        if let [root] = roots.as_slice() {
            let world = "universe";
            self.links.insert(0, LinkDescription::new(world));
            let j = JointDescription::new("root_joint", kind, world, root.clone());
            self.joints.insert(0, j);
        }
        self
    }

    /// Chooses the generalized coordinates (θ = T q + θ0, see [`crate::model::CoordinateMap`]).
    ///
    /// ```
    /// use nullspace::model::description::CoordinatesDescription;
    /// let d = nullspace::builtin::description("planar3r").unwrap().description;
    /// let model = d.coordinates(CoordinatesDescription::absolute()).build().unwrap();
    /// assert_eq!(model.coordinates().kind, "absolute");
    /// ```
    pub fn coordinates(mut self, c: CoordinatesDescription) -> Self {
        self.coordinates = Some(c);
        self
    }

    /// Checks and compiles the description into a model: evaluates the expressions, checks
    /// the tree, the axes and the inertias, merges fixed joints, removes locked joints and
    /// builds the coordinate map.
    ///
    /// # Errors
    ///
    /// [`crate::Error::InvalidModel`], [`crate::Error::InvalidInertia`],
    /// [`crate::Error::UnknownName`] or [`crate::Error::Parse`] (an expression), naming the
    /// element at fault.
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let bad = ModelDescription::new("bad")
    ///     .link(LinkDescription::new("base"))
    ///     .joint(JointDescription::new("j", JointType::Revolute, "base", "nowhere"));
    /// assert!(bad.build().is_err());
    /// ```
    pub fn build(&self) -> crate::Result<super::Model> {
        super::build::build(self)
    }
}

/// The choice of generalized coordinates.
///
/// # Examples
///
/// ```
/// use nullspace::model::description::{CoordinateMapDescription, CoordinatesDescription};
/// // q = (θ1, θ1 + θ2) for a 2R chain, written as θ = T q: θ1 = q1, θ2 = q2 − q1
/// let map = CoordinatesDescription::Map(CoordinateMapDescription {
///     names: vec!["a".into(), "b".into()],
///     matrix: vec![vec![1.0, 0.0], vec![-1.0, 1.0]],
///     offset: None,
/// });
/// let chain = nullspace::model::planar::planar_chain("RR", &[1.0, 1.0]).unwrap();
/// let model = chain.coordinates(map).build().unwrap();
/// assert_eq!(model.coordinate_names(), &["a".to_string(), "b".to_string()]);
/// assert_eq!(model.coordinates().kind, "custom");
/// ```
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
    ///
    /// ```
    /// let d = nullspace::builtin::description("planar3r-absolute").unwrap().description;
    /// let model = d.coordinates(nullspace::model::description::CoordinatesDescription::joint()).build().unwrap();
    /// assert!(model.coordinates().is_identity());
    /// ```
    pub fn joint() -> Self {
        CoordinatesDescription::Named("joint".into())
    }
    /// Absolute link angles of a chain with parallel revolute axes: `q_i = θ1 + … + θi`.
    ///
    /// ```
    /// use nullspace::model::description::CoordinatesDescription;
    /// assert_eq!(CoordinatesDescription::absolute(), CoordinatesDescription::Named("absolute".into()));
    /// ```
    pub fn absolute() -> Self {
        CoordinatesDescription::Named("absolute".into())
    }
}

/// A custom linear coordinate map θ = T q + θ0 (example at [`CoordinatesDescription`]).
///
/// # Examples
///
/// ```
/// use nullspace::model::description::CoordinateMapDescription;
/// let m = CoordinateMapDescription { names: vec!["q".into()], matrix: vec![vec![2.0]], offset: Some(vec![0.1]) };
/// assert_eq!(m.matrix[0][0], 2.0);
/// ```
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

/// A rigid body (URDF `<link>`).
///
/// # Examples
///
/// ```
/// use nullspace::model::description::{LinkDescription, Scalar};
/// let link = LinkDescription::new("forearm").inertial(1.5, [0.2, 0.0, 0.0], [0.01, 0.0, 0.0, 0.01, 0.0, 0.01]);
/// assert_eq!(link.mass, Some(Scalar::Number(1.5)));
/// assert!(link.inertia_rpy.is_none() && link.line.is_none());
/// ```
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
    /// What the link looks like (URDF `<visual>`), in the link frame; for viewers only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub visuals: Vec<super::visual::Visual>,
    /// The link's collision shapes (URDF `<collision>`), in the link frame; a viewer draws
    /// them where a visual cannot be drawn.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub collisions: Vec<super::visual::Visual>,
    /// 1-based line in the source file, when known (URDF), for error messages.
    #[serde(skip)]
    pub line: Option<usize>,
}

impl LinkDescription {
    /// A massless link.
    ///
    /// ```
    /// assert!(nullspace::model::description::LinkDescription::new("base").mass.is_none());
    /// ```
    pub fn new(name: impl Into<String>) -> Self {
        LinkDescription {
            name: name.into(),
            ..Default::default()
        }
    }

    /// Sets the inertial parameters: mass, COM and inertia `[ixx, ixy, ixz, iyy, iyz, izz]`
    /// about the COM in link axes.
    ///
    /// ```
    /// use nullspace::model::description::LinkDescription;
    /// let link = LinkDescription::new("l").inertial(1.0, [0.0; 3], [1.0, 0.0, 0.0, 2.0, 0.0, 3.0]);
    /// assert!(link.com.is_some() && link.inertia.is_some());
    /// ```
    pub fn inertial(mut self, mass: f64, com: [f64; 3], inertia: [f64; 6]) -> Self {
        self.mass = Some(mass.into());
        self.com = Some(vec3(com));
        self.inertia = Some(inertia.map(Scalar::Number));
        self
    }
}

/// The kinds of joint a file may name (URDF's `type`, lowercase in files).
///
/// # Examples
///
/// ```
/// let d = nullspace::builtin::description("planar3r").unwrap().description;
/// assert_eq!(d.joints.last().unwrap().kind, nullspace::model::description::JointType::Fixed);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    /// Rotation about `axis`, with position limits.
    Revolute,
    /// Rotation about `axis`, without position limits.
    Continuous,
    /// Translation along `axis`.
    Prismatic,
    /// A ball joint (no `axis`, no position limits, no mimic, not lockable): q a unit
    /// quaternion `(qx, qy, qz, qw)`, v the angular velocity in the child frame.
    Spherical,
    /// A free-flying joint (URDF `floating`; Pinocchio's free-flyer; same restrictions as
    /// `spherical`): q = (x, y, z, qx, qy, qz, qw), v the child's twist in its own frame,
    /// linear first.
    Floating,
    /// A planar joint (URDF `planar`; Pinocchio's `JointModelPlanar`; same restrictions as
    /// `spherical`): the child moves in the joint frame's xy-plane (orient it with `rpy`) and
    /// turns about its z axis; q = (x, y, cos θ, sin θ), v = (vx, vy, ω) in the child frame.
    Planar,
    /// A translation joint (Pinocchio's `JointModelTranslation`; no `axis`, no position
    /// limits, as `spherical`): the child translates in the joint frame without turning;
    /// q = (x, y, z), v = (ẋ, ẏ, ż).
    Translation,
    /// No motion: merged into the parent body.
    Fixed,
}

impl JointType {
    /// The joint model of this type with the unit `axis` (used by revolute and prismatic
    /// joints), `None` for a fixed joint: the one place where the file's joint types meet
    /// the kinds of [`JointModel`](crate::model::JointModel), which know the rest.
    ///
    /// ```
    /// use nullspace::model::{JointModel, description::JointType};
    /// let z = nalgebra::Vector3::z();
    /// assert_eq!(JointType::Continuous.joint_model(z), Some(JointModel::RevoluteZ));
    /// assert_eq!(JointType::Floating.joint_model(z), Some(JointModel::FreeFlyer));
    /// assert_eq!(JointType::Fixed.joint_model(z), None);
    /// ```
    pub fn joint_model(self, axis: nalgebra::Vector3<f64>) -> Option<crate::model::JointModel> {
        use crate::model::JointModel;
        Some(match self {
            JointType::Revolute | JointType::Continuous => JointModel::revolute(axis),
            JointType::Prismatic => JointModel::prismatic(axis),
            JointType::Spherical => JointModel::Spherical,
            JointType::Floating => JointModel::FreeFlyer,
            JointType::Planar => JointModel::Planar,
            JointType::Translation => JointModel::Translation,
            JointType::Fixed => return None,
        })
    }

    /// True for the joints with several degrees of freedom (spherical, floating, planar):
    /// no axis, no position limits, no mimic, locked at a whole configuration.
    ///
    /// ```
    /// use nullspace::model::description::JointType;
    /// assert!(JointType::Planar.is_multi_dof() && !JointType::Revolute.is_multi_dof());
    /// ```
    pub fn is_multi_dof(self) -> bool {
        self.joint_model(nalgebra::Vector3::x())
            .is_some_and(|m| !m.has_axis())
    }

    /// True for revolute, continuous and spherical joints (a floating or planar joint both
    /// rotates and translates: false; fixed: false).
    ///
    /// ```
    /// use nullspace::model::description::JointType;
    /// assert!(JointType::Continuous.is_rotational() && !JointType::Floating.is_rotational());
    /// ```
    pub fn is_rotational(self) -> bool {
        self.joint_model(nalgebra::Vector3::x())
            .is_some_and(|m| (0..m.nv()).all(|k| m.column_is_rotational(k)))
    }

    /// True for the joints with one degree of freedom and a linear configuration
    /// (revolute, continuous, prismatic).
    ///
    /// ```
    /// assert!(!nullspace::model::description::JointType::Spherical.is_euclidean());
    /// ```
    pub fn is_euclidean(self) -> bool {
        self.joint_model(nalgebra::Vector3::x())
            .is_some_and(|m| m.is_euclidean())
    }

    /// The name used in model files (`spherical`, `floating`, `planar`, …).
    ///
    /// ```
    /// assert_eq!(nullspace::model::description::JointType::Planar.as_str(), "planar");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Spherical => "spherical",
            JointType::Floating => "floating",
            JointType::Planar => "planar",
            JointType::Translation => "translation",
            JointType::Fixed => "fixed",
        }
    }
}

/// A joint: the child link's frame is `parent_from_child = origin · motion(θ)` (URDF
/// `<joint>`), with `origin` from `xyz` and `rpy` (`R = Rz(yaw) Ry(pitch) Rx(roll)`).
///
/// # Examples
///
/// ```
/// use nullspace::model::description::*;
/// let j = JointDescription::new("elbow", JointType::Revolute, "upper", "fore")
///     .origin([0.0, 0.0, 0.3], [0.0, 0.0, 0.0])
///     .axis([0.0, 1.0, 0.0])
///     .position_limits(-2.0, 2.0);
/// assert_eq!(j.axis, Some(vec3([0.0, 1.0, 0.0])));
/// assert!(j.mimic.is_none() && j.damping.is_none());
/// ```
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
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let j = JointDescription::new("j", JointType::Continuous, "a", "b");
    /// assert!(j.xyz.is_none() && j.axis.is_none()); // origin, axis (1, 0, 0) when built
    /// ```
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

    /// Sets the joint frame's placement in the parent link: `xyz` in m, `rpy` in rad.
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let j = JointDescription::new("j", JointType::Revolute, "a", "b").origin([1.0, 0.0, 0.0], [0.0; 3]);
    /// assert_eq!(j.xyz, Some(vec3([1.0, 0.0, 0.0])));
    /// ```
    pub fn origin(mut self, xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        self.xyz = Some(vec3(xyz));
        self.rpy = Some(vec3(rpy));
        self
    }

    /// Sets the axis, in the joint frame (normalised when built).
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let j = JointDescription::new("j", JointType::Revolute, "a", "b").axis([0.0, 0.0, 2.0]);
    /// assert_eq!(j.axis, Some(vec3([0.0, 0.0, 2.0])));
    /// ```
    pub fn axis(mut self, axis: [f64; 3]) -> Self {
        self.axis = Some(vec3(axis));
        self
    }

    /// Sets the position limits, rad or m (keeping any velocity or effort limit).
    ///
    /// ```
    /// use nullspace::model::description::*;
    /// let j = JointDescription::new("j", JointType::Revolute, "a", "b").position_limits(-1.0, 1.0);
    /// assert_eq!(j.limits.unwrap().upper, Some(Scalar::Number(1.0)));
    /// ```
    pub fn position_limits(mut self, lower: f64, upper: f64) -> Self {
        let mut l = self.limits.unwrap_or_default();
        l.lower = Some(lower.into());
        l.upper = Some(upper.into());
        self.limits = Some(l);
        self
    }
}

/// Joint limits; an absent one is unlimited.
///
/// # Examples
///
/// ```
/// use nullspace::model::description::LimitsDescription;
/// let l = LimitsDescription { velocity: Some(2.0.into()), ..Default::default() };
/// assert!(l.lower.is_none() && l.effort.is_none());
/// ```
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
    /// Acceleration limit (absolute value), rad/s² or m/s² (not in URDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<Scalar>,
}

/// A mimic coupling: θ = multiplier · θ_leader + offset (URDF `<mimic>`).
///
/// # Examples
///
/// ```
/// let d = nullspace::builtin::description("panda").unwrap().description;
/// let finger = d.joints.iter().find(|j| j.name == "panda_finger_joint2").unwrap();
/// let mimic = finger.mimic.as_ref().unwrap();
/// assert_eq!((mimic.joint.as_str(), mimic.multiplier, mimic.offset), ("panda_finger_joint1", None, None));
/// ```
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
///
/// # Examples
///
/// ```
/// use nullspace::model::description::FrameDescription;
/// let f = FrameDescription { rpy: Some([0.0.into(), 0.0.into(), 1.57.into()]), ..FrameDescription::new("cam", "head", [0.1, 0.0, 0.0]) };
/// assert_eq!(f.name, "cam");
/// ```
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
    /// A frame at `xyz` (m) in link `parent`, axes aligned with the link.
    ///
    /// ```
    /// let f = nullspace::model::description::FrameDescription::new("tcp", "tool0", [0.0, 0.0, 0.1]);
    /// assert!(f.rpy.is_none());
    /// ```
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
///
/// # Examples
///
/// ```
/// use nullspace::model::description::*;
/// let mut d = ModelDescription::new("rp");
/// d.planar = Some(PlanarDescription {
///     links: vec![PlanarLinkDescription::new("R", 0.0), PlanarLinkDescription::new("P", 0.5)],
/// });
/// let model = d.build().unwrap();
/// assert_eq!(model.joints()[1].kind, nullspace::model::JointKind::Prismatic);
/// assert!(model.frame_id("link2_tip").is_ok() && model.frame_id("ee").is_ok());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarDescription {
    /// The links, from the base outwards.
    pub links: Vec<PlanarLinkDescription>,
}

/// One link of a planar chain.
///
/// # Examples
///
/// ```
/// use nullspace::model::description::PlanarLinkDescription;
/// let rod = PlanarLinkDescription { mass: Some(1.0.into()), com: Some("l/2".into()), inertia: Some("l^2/12".into()), ..PlanarLinkDescription::new("R", 1.0) };
/// assert!(rod.limits.is_none());
/// ```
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
    /// A massless link of `length` m with a `joint` (`"R"`/`"revolute"`, `"P"`/`"prismatic"`).
    ///
    /// ```
    /// let l = nullspace::model::description::PlanarLinkDescription::new("P", 0.2);
    /// assert!(l.mass.is_none() && l.length.is_some());
    /// ```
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
