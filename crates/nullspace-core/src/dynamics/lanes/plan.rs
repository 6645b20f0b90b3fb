//! The per-model plan of the lanes (constants, built once) and their workspace.

use super::V;
use super::algebra::{Si, Sv, Xf};
use crate::model::{JointModel, Model};
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// One joint of a [`LanePlan`]: its lane-frame constants (module docs of
/// [`super`](crate::dynamics::lanes)).
#[derive(Debug, Clone)]
pub(super) struct LaneJoint {
    /// Parent body (0 = world).
    pub parent: usize,
    /// Prismatic (along z of the lane frame) rather than revolute (about it).
    pub prismatic: bool,
    /// Columns of `R_t` (the lane frame before the joint motion, in the parent's).
    pub rt: [[f64; 3]; 3],
    /// `p_t`, the joint origin in the parent's lane frame.
    pub pt: [f64; 3],
    /// Mass, first moment `h = m c` and rotational inertia about the origin
    /// (`xx, xy, xz, yy, yz, zz`), lane frame.
    pub mass: f64,
    pub h: [f64; 3],
    pub io: [f64; 6],
    /// Rotor inertia.
    pub armature: f64,
}

/// What the lanes need of a model, laid out for them: per joint the constant part of the
/// placement, the body inertia in its lane frame (constant: the kernels work in body
/// coordinates), the parent and the kind. Built once by [`LanePlan::new`]; immutable.
///
/// # Examples
///
/// ```
/// use nullspace::dynamics::lanes::LanePlan;
/// let ur5 = nullspace::builtin::load("ur5").unwrap();
/// let plan = LanePlan::new(&ur5).unwrap();
/// assert_eq!((plan.nq(), plan.n_bodies()), (6, 7));
/// // the panda's mimic finger is a non-identity coordinate map: refused
/// let panda = nullspace::builtin::load("panda").unwrap();
/// assert!(matches!(LanePlan::new(&panda), Err(nullspace::Error::Unsupported { .. })));
/// ```
#[derive(Debug, Clone)]
pub struct LanePlan {
    pub(super) joints: Vec<LaneJoint>,
    pub(super) names: Vec<String>,
    /// `−g`, world.
    pub(super) minus_g: [f64; 3],
}

/// The lanes' workspace: per body the placement, velocity, acceleration, force (or bias
/// force), articulated inertia and the ABA quantities, and the input and output lanes; sized
/// once by [`LanePlan::workspace`], so that [`super::rnea`] and [`super::aba`] do not allocate.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("ur5").unwrap();
/// let plan = nullspace::dynamics::lanes::LanePlan::new(&model).unwrap();
/// let ws = plan.workspace();
/// assert_eq!(ws.n_bodies(), 7);
/// ```
#[derive(Debug, Clone)]
pub struct LaneWorkspace {
    pub(super) x: Vec<Xf>,
    pub(super) v: Vec<Sv>,
    pub(super) a: Vec<Sv>,
    pub(super) f: Vec<Sv>,
    pub(super) ia: Vec<Si>,
    pub(super) c: Vec<Sv>,
    pub(super) u: Vec<Sv>,
    pub(super) d_inv: Vec<V>,
    pub(super) u_scalar: Vec<V>,
    pub(super) q: Vec<V>,
    pub(super) qd: Vec<V>,
    pub(super) qdd: Vec<V>,
    pub(super) out: Vec<V>,
}

impl LaneWorkspace {
    /// Bodies it is sized for (joints + 1).
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let plan = nullspace::dynamics::lanes::LanePlan::new(&model).unwrap();
    /// assert_eq!(plan.workspace().n_bodies(), plan.n_bodies());
    /// ```
    pub fn n_bodies(&self) -> usize {
        self.v.len()
    }

    /// Checks that the workspace was made for `plan`.
    pub(super) fn check(&self, plan: &LanePlan) -> Result<()> {
        if self.n_bodies() == plan.n_bodies() {
            Ok(())
        } else {
            Err(Error::workspace_mismatch(
                "lane workspace",
                format!(
                    "sized for {} bodies, the plan has {}: make it with plan.workspace()",
                    self.n_bodies(),
                    plan.n_bodies()
                ),
            ))
        }
    }
}

impl LanePlan {
    /// The plan of `model`.
    ///
    /// # Errors
    ///
    /// [`Error::Unsupported`] for a model the lanes do not cover: a joint other than revolute,
    /// continuous or prismatic (a floating base, spherical or planar joint), or a
    /// non-identity coordinate map (absolute angles, mimic joints). Use the scalar kernels
    /// of [`crate::dynamics`] for it.
    ///
    /// # Examples
    ///
    /// ```
    /// let model = nullspace::builtin::load("rp-line").unwrap(); // a prismatic joint
    /// assert!(nullspace::dynamics::lanes::LanePlan::new(&model).is_ok());
    /// ```
    pub fn new(model: &Model) -> Result<Self> {
        const WHAT: &str = "SIMD lanes (dynamics::lanes)";
        if !model.coordinates.identity {
            return Err(Error::unsupported(
                WHAT,
                format!(
                    "model '{}' has {} coordinates (a non-identity map θ = T q + θ0); the lanes \
                     cover only q = θ: use dynamics::rnea / dynamics::aba",
                    model.name(),
                    model.coordinates.kind
                ),
            ));
        }
        let mut frames: Vec<Matrix3<f64>> = vec![Matrix3::identity()];
        let mut joints = Vec::with_capacity(model.joints.len());
        for joint in &model.joints {
            let (axis, prismatic) = match joint.model {
                JointModel::RevoluteX => (Vector3::x(), false),
                JointModel::RevoluteY => (Vector3::y(), false),
                JointModel::RevoluteZ => (Vector3::z(), false),
                JointModel::Revolute { axis } => (axis, false),
                JointModel::PrismaticX => (Vector3::x(), true),
                JointModel::PrismaticY => (Vector3::y(), true),
                JointModel::PrismaticZ => (Vector3::z(), true),
                JointModel::Prismatic { axis } => (axis, true),
                other => {
                    return Err(Error::unsupported(
                        WHAT,
                        format!(
                            "joint '{}' is {}; the lanes cover fixed-base trees of revolute and \
                             prismatic joints: use dynamics::rnea / dynamics::aba",
                            joint.name,
                            other.as_str()
                        ),
                    ));
                }
            };
            let qb = axis_frame(&axis);
            let qp = frames
                .get(joint.parent)
                .copied()
                .unwrap_or_else(Matrix3::identity);
            let x = &joint.parent_from_joint;
            let rt = qp.transpose() * x.rotation * qb;
            let pt = qp.transpose() * x.translation;
            let body = model.bodies.get(joints.len() + 1).map(|b| b.inertia);
            let body = body.unwrap_or_default();
            let c = qb.transpose() * body.com;
            let ic = qb.transpose() * body.inertia_com * qb;
            let io = ic + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * body.mass;
            let h = c * body.mass;
            joints.push(LaneJoint {
                parent: joint.parent,
                prismatic,
                rt: [col(&rt, 0), col(&rt, 1), col(&rt, 2)],
                pt: [pt.x, pt.y, pt.z],
                mass: body.mass,
                h: [h.x, h.y, h.z],
                io: [
                    io[(0, 0)],
                    io[(0, 1)],
                    io[(0, 2)],
                    io[(1, 1)],
                    io[(1, 2)],
                    io[(2, 2)],
                ],
                armature: joint.armature,
            });
            frames.push(qb);
        }
        let g = model.gravity;
        Ok(LanePlan {
            joints,
            names: model.joints.iter().map(|j| j.name.clone()).collect(),
            minus_g: [-g.x, -g.y, -g.z],
        })
    }

    /// Configuration (and velocity) size of the model.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert_eq!(nullspace::dynamics::lanes::LanePlan::new(&model).unwrap().nq(), 6);
    /// ```
    pub fn nq(&self) -> usize {
        self.joints.len()
    }

    /// Bodies of the model (joints + 1, the world included).
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert_eq!(nullspace::dynamics::lanes::LanePlan::new(&model).unwrap().n_bodies(), 7);
    /// ```
    pub fn n_bodies(&self) -> usize {
        self.joints.len() + 1
    }

    /// A workspace for this plan (allocates; the kernels then do not).
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let plan = nullspace::dynamics::lanes::LanePlan::new(&model).unwrap();
    /// assert_eq!(plan.workspace().n_bodies(), 7);
    /// ```
    pub fn workspace(&self) -> LaneWorkspace {
        let nb = self.n_bodies();
        let nq = self.nq();
        LaneWorkspace {
            x: vec![Xf::default(); nb],
            v: vec![Sv::default(); nb],
            a: vec![Sv::default(); nb],
            f: vec![Sv::default(); nb],
            ia: vec![Si::default(); nb],
            c: vec![Sv::default(); nb],
            u: vec![Sv::default(); nb],
            d_inv: vec![V::default(); nb],
            u_scalar: vec![V::default(); nb],
            q: vec![V::default(); nq],
            qd: vec![V::default(); nq],
            qdd: vec![V::default(); nq],
            out: vec![V::default(); nq],
        }
    }
}

/// Column `k` of `m`.
fn col(m: &Matrix3<f64>, k: usize) -> [f64; 3] {
    [m[(0, k)], m[(1, k)], m[(2, k)]]
}

/// A rotation `Q` with `Q e_z = a` (a unit): the identity for z, a cyclic permutation for x
/// and y, otherwise `(u, a × u, a)` with `u ⊥ a`.
fn axis_frame(a: &Vector3<f64>) -> Matrix3<f64> {
    if *a == Vector3::z() {
        return Matrix3::identity();
    }
    if *a == Vector3::x() {
        return Matrix3::from_columns(&[Vector3::y(), Vector3::z(), Vector3::x()]);
    }
    if *a == Vector3::y() {
        return Matrix3::from_columns(&[Vector3::z(), Vector3::x(), Vector3::y()]);
    }
    let a = a.normalize();
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = a.cross(&helper).normalize();
    let w = a.cross(&u);
    Matrix3::from_columns(&[u, w, a])
}
