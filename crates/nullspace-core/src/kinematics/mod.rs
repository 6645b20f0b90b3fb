//! Forward kinematics, frame Jacobians and the acceleration drift J̇q̇.
//!
//! # Equations
//!
//! Placements, for body `b` with parent `p` and joint coordinate `θ_b` (Featherstone,
//! *Rigid Body Dynamics Algorithms*, 2008, §4.1):
//!
//! `world_from_b = world_from_p · parent_from_joint_b · motion_b(θ_b)`,
//!
//! with `motion_b` a rotation by `θ_b` about the joint axis `a` (revolute), a translation
//! `a θ_b` (prismatic), the rotation of a unit quaternion (spherical) or a translation then a
//! rotation (free-flyer, planar) ([`crate::model::JointModel`]).
//!
//! A joint with `nv` velocities contributes `nv` Jacobian columns, one per world axis `a_k`
//! (a spherical joint's and a free-flyer's axes are the child frame's, since their velocity is
//! expressed there): `[p_b × a_k; a_k]` for a rotational column, `[a_k; 0]` for a translational
//! one. In the drift below, `a_b θ̇_b` stands for the sum `Σ_k a_k θ̇_k` over the joint's columns
//! of each kind; a free-flyer's or planar joint's translation axes turn with the child, so its linear term is
//! `(ω_p + ω_b) × Σ a_k θ̇_k` instead of `2 ω_p × a_b θ̇_b`.
//!
//! Joint Jacobian columns in the WORLD convention (Pinocchio's `computeJointJacobians`),
//! with `a_b` the joint axis and `p_b` the joint origin in world coordinates:
//! revolute `[p_b × a_b; a_b]`, prismatic `[a_b; 0]`. The Jacobian of a frame `f` with
//! origin `p_f` and rotation `R_f` keeps the columns of the joints that support it:
//!
//! * WORLD: the columns as they are (linear rows: velocity of the body point at the world
//!   origin);
//! * LOCAL_WORLD_ALIGNED: linear rows `v − p_f × ω` (velocity of the frame origin), world axes;
//! * LOCAL: `blockdiag(R_fᵀ, R_fᵀ)` times the LOCAL_WORLD_ALIGNED Jacobian.
//!
//! Rows are `[linear; angular]`. In generalized coordinates `J_q = J_θ T`.
//!
//! The drift `J̇q̇` is the classical acceleration of the frame origin at `q̈ = 0`,
//! propagated outward with `r = p_b − p_p`:
//!
//! ```text
//! ω_b  = ω_p + a_b θ̇_b                       (revolute)
//! v_b  = v_p + ω_p × r + a_b θ̇_b              (the last term for prismatic joints)
//! ω̇_b  = ω̇_p + (ω_p × a_b) θ̇_b               (revolute)
//! v̇_b  = v̇_p + ω̇_p × r + ω_p × (ω_p × r) + 2 (ω_p × a_b) θ̇_b   (the last term prismatic)
//! ```
//!
//! and for a frame at `r_f = p_f − p_b`: `J̇q̇ = [v̇_b + ω̇_b × r_f + ω_b × (ω_b × r_f); ω̇_b]`.
//! Since `T` is constant, `J̇_q q̇ = J̇_θ θ̇`.
//!
//! # Examples
//!
//! The exam's 3R robot in absolute angles, `p = Σ (cos q_i, sin q_i)`: its velocity is
//! `ṗ = J q̇` and its drift `J̇q̇ = −Σ (cos q_i, sin q_i) q̇_i²`.
//!
//! ```
//! use nalgebra::{DVector, Matrix6xX};
//! use nullspace::{builtin, kinematics::{self, ReferenceFrame}, Data};
//! let model = builtin::load("planar3r-absolute").unwrap();
//! let mut data = Data::new(&model);
//! let ee = model.frame_id("ee").unwrap();
//! let (q, v) = ([0.3, 1.2, -0.5], [0.7, -0.2, 1.1]);
//! kinematics::compute_jacobians_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
//! let mut j = Matrix6xX::zeros(model.nv());
//! kinematics::frame_jacobian(&model, &mut data, ee, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
//! let (pdot, omega) = kinematics::frame_velocity(&model, &data, ee).unwrap();
//! let jv = &j * DVector::from_column_slice(&v);
//! assert!((jv.fixed_rows::<3>(0) - pdot).norm() < 1e-12);
//! assert!((omega.z - v[2]).abs() < 1e-12); // ω = q̇3, the absolute angle of link 3
//! let (acc, _) = kinematics::frame_drift(&model, &data, ee).unwrap();
//! let ax: f64 = (0..3).map(|i| -q[i].cos() * v[i] * v[i]).sum();
//! assert!((acc.x - ax).abs() < 1e-12);
//! ```

mod com;
mod drift;
pub(crate) mod fk;
mod jacobian;

pub use com::{center_of_mass, center_of_mass_drift, center_of_mass_jacobian};
pub use drift::{
    compute_jacobians_velocities_and_drift, compute_velocities_and_drift, frame_drift,
    frame_velocity, point_jacobian_time_variation,
};
pub use fk::{forward_kinematics, frame_placement, update_frame_placements};
pub use jacobian::{compute_joint_jacobians, frame_jacobian, point_jacobian};

/// The frame in which a Jacobian (or a velocity) is expressed; the conventions of
/// Pinocchio, rows `[linear; angular]` (table in `docs/conventions.md`).
///
/// # Examples
///
/// With p the frame origin and R its rotation, `J_world = J_lwa + [[p]× J_ω; 0]` and
/// `J_local = blockdiag(Rᵀ, Rᵀ) J_lwa`; checked here on the 3R robot stretched along x.
///
/// ```
/// use nalgebra::Matrix6xX;
/// use nullspace::{builtin, kinematics::{self, ReferenceFrame}, Data};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let mut jac = |rf| {
///     let mut j = Matrix6xX::zeros(model.nv());
///     kinematics::frame_jacobian(&model, &mut data, ee, rf, &mut j).unwrap();
///     j
/// };
/// let (world, lwa, local) = (jac(ReferenceFrame::World), jac(ReferenceFrame::LocalWorldAligned), jac(ReferenceFrame::Local));
/// // stretched along x, tip p = (3, 0, 0): turning link 3 (absolute q3) moves the tip along y
/// assert!((lwa[(1, 2)] - 1.0).abs() < 1e-12 && (lwa[(5, 2)] - 1.0).abs() < 1e-12);
/// assert!((world[(1, 2)] - (1.0 - 3.0)).abs() < 1e-12); // + (p × ω)_y = −3
/// assert!((local - &lwa).amax() < 1e-12); // the frame's axes are the world's at q = 0
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReferenceFrame {
    /// Spatial velocity at the world origin, world axes: angular rows ω, linear rows the
    /// velocity of the body point that coincides with the world origin (`ṗ + p × ω`).
    World,
    /// Body velocity: frame-origin velocity and ω, both in the frame's own axes.
    Local,
    /// Frame-origin velocity `ṗ` and ω, in world axes.
    LocalWorldAligned,
}
