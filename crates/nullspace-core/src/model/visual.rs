//! Visual geometry: what a link looks like, in the link frame (URDF `<visual>` and
//! `<collision>`). It never enters the kinematics or the dynamics; it is carried by the
//! loaders so that a viewer (the report's 3-D view) can draw the robot from the file's own
//! shapes. Meshes are referenced by file name and read on demand (`nullspace::io::mesh`, in `nullspace-io`).
//!
//! A shape's placement in its link frame is `link_from_shape = (xyz, R)` with
//! `R = Rz(yaw) Ry(pitch) Rx(roll)` (URDF `<origin>`). Boxes and spheres are centred on the
//! shape frame; cylinders are centred too, with their axis along z (URDF).
//!
//! # Examples
//!
//! ```
//! use nullspace::model::visual::{Geometry, Visual};
//! let v = Visual::new(Geometry::Cylinder { radius: 0.05, length: 0.3 }).at([0.0, 0.0, 0.15], [0.0; 3]);
//! assert_eq!(v.xyz[2], 0.15);
//! assert!(matches!(v.geometry, Geometry::Cylinder { .. }));
//! ```

use serde::{Deserialize, Serialize};

/// One shape of a link.
///
/// # Examples
///
/// ```
/// use nullspace::model::visual::{Geometry, Visual};
/// let v = Visual::new(Geometry::Sphere { radius: 0.1 });
/// assert_eq!((v.xyz, v.rpy, v.color), ([0.0; 3], [0.0; 3], None));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Visual {
    /// The shape.
    pub geometry: Geometry,
    /// Position of the shape frame in the link frame, m.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw of the shape frame in the link frame, rad.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Colour, RGBA in [0, 1] (URDF `<material><color rgba>`), when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<[f64; 4]>,
}

impl Visual {
    /// A shape at the link frame's origin, without colour.
    ///
    /// ```
    /// use nullspace::model::visual::{Geometry, Visual};
    /// assert_eq!(Visual::new(Geometry::Box { size: [1.0; 3] }).xyz, [0.0; 3]);
    /// ```
    pub fn new(geometry: Geometry) -> Self {
        Visual {
            geometry,
            xyz: [0.0; 3],
            rpy: [0.0; 3],
            color: None,
        }
    }

    /// The same shape placed at `xyz`, `rpy` in the link frame.
    ///
    /// ```
    /// use nullspace::model::visual::{Geometry, Visual};
    /// let v = Visual::new(Geometry::Sphere { radius: 1.0 }).at([1.0, 2.0, 3.0], [0.0, 0.0, 0.5]);
    /// assert_eq!((v.xyz, v.rpy[2]), ([1.0, 2.0, 3.0], 0.5));
    /// ```
    pub fn at(mut self, xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        self.xyz = xyz;
        self.rpy = rpy;
        self
    }
}

/// A shape (URDF `<geometry>`).
///
/// # Examples
///
/// ```
/// use nullspace::model::visual::Geometry;
/// let m = Geometry::Mesh { filename: "package://robot/meshes/base.stl".into(), scale: [0.001; 3] };
/// assert_eq!(m.kind(), "mesh");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum Geometry {
    /// A box of these side lengths (x, y, z), m, centred.
    Box {
        /// Side lengths, m.
        size: [f64; 3],
    },
    /// A cylinder along z, centred.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along z, m.
        length: f64,
    },
    /// A sphere, centred.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A mesh file (`package://pkg/path`, `file://path`, or a path relative to the model
    /// file), scaled per axis.
    Mesh {
        /// The file as the model names it.
        filename: String,
        /// Scale per axis (default 1).
        #[serde(default = "unit_scale")]
        scale: [f64; 3],
    },
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

impl Geometry {
    /// `box`, `cylinder`, `sphere` or `mesh`.
    ///
    /// ```
    /// assert_eq!(nullspace::model::visual::Geometry::Sphere { radius: 1.0 }.kind(), "sphere");
    /// ```
    pub fn kind(&self) -> &'static str {
        match self {
            Geometry::Box { .. } => "box",
            Geometry::Cylinder { .. } => "cylinder",
            Geometry::Sphere { .. } => "sphere",
            Geometry::Mesh { .. } => "mesh",
        }
    }
}
