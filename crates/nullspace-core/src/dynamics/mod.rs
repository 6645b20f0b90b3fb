//! Rigid-body dynamics of the tree: inverse dynamics (RNEA), the joint-space inertia matrix
//! (CRBA), its inverse, nonlinear effects, gravity, the Christoffel-consistent Coriolis matrix,
//! forward dynamics (ABA), energies and viscous friction.
//!
//! # The equation of motion
//!
//! ```text
//! B(q) q̈ + C(q, q̇) q̇ + g(q) = τ          (c = C q̇, n = c + g: the nonlinear effects)
//! ```
//!
//! in the generalized coordinates `q` of the model. The algorithms run on the joint
//! coordinates `θ = T q + θ0` (`θ̇ = T q̇`, `θ̈ = T q̈`) and map their results back with the
//! constant `T` ([`crate::model::CoordinateMap`]):
//!
//! ```text
//! B_q = Tᵀ B_θ T,   C_q = Tᵀ C_θ T,   τ_q = Tᵀ τ_θ,   g_q = Tᵀ g_θ,   n_q = Tᵀ n_θ.
//! ```
//!
//! With `T = I` (the default) forward dynamics and `B⁻¹` are the recursive O(n) / O(n²)
//! algorithms ([`aba`], [`minverse`]); otherwise (absolute angles, mimic joints, or a spherical
//! or floating joint) they solve with the Cholesky factor of `B_q` (O(n³), still without
//! allocating).
//!
//! A joint with `nv` degrees of freedom has `nv` motion-subspace columns `S_k` (world axes,
//! [`crate::kinematics`]); each is constant in the child frame, so the recursions below hold
//! column by column with `S_b θ̇_b = Σ_k S_k θ̇_k` and `τ_k = S_kᵀ f_b` (Featherstone 2008,
//! §4.4 and §7.3 on multi-DoF joints; Pinocchio's joint visitors).
//!
//! # Conventions
//!
//! * Every spatial quantity is in world axes at the world origin, rows `[linear; angular]`
//!   (Featherstone 2008; Pinocchio's WORLD convention), so composite and articulated
//!   inertias add without transforms.
//! * Gravity is the model's ([`Model::gravity`]); it enters as the base acceleration `−g`.
//! * **Armature** (rotor inertia `I_a`, [`crate::model::Joint::armature`]) is part of the
//!   model as in Pinocchio: `B_θ ← B_θ + diag(I_a)`, in every kernel.
//! * **Viscous friction** (`d`, [`crate::model::Joint::damping`], URDF `<dynamics damping>`) is
//!   NOT part of `rnea`/`aba` (as in Pinocchio, whose reference values these kernels match):
//!   it is the separate term [`friction_torque`] `τ_f = Tᵀ (d ⊙ θ̇)`, and
//!   [`forward_dynamics_with_friction`] solves `B q̈ + n = τ − τ_f`. Coulomb friction
//!   ([`crate::model::Joint::friction`]) is not modelled.
//!
//! # Errors
//!
//! Sizes and finiteness of every input are checked. Forward dynamics and `B⁻¹` need `B`
//! positive definite: a joint whose subtree carries no mass (nor armature) gives
//! [`Error::InvalidModel`] naming the joint and the links of the bodies it moves
//! ([`check_mass_distribution`] finds every such joint without a configuration); a `B(q)`
//! singular only at this configuration is the numerical outcome
//! [`crate::NumericError::SingularInertia`], and a result that overflows is
//! [`crate::NumericError::Overflow`] (both inside [`Error::Numeric`]).
//!
//! # Examples
//!
//! The identities of the equation of motion on the UR5: `τ = B q̈ + n`, and ABA inverts RNEA.
//!
//! ```
//! use nalgebra::DVector;
//! use nullspace::{builtin, dynamics, Data};
//! let model = builtin::load("ur5").unwrap();
//! let mut data = Data::new(&model);
//! let (q, v, a) = ([0.1, -0.5, 0.8, 0.0, 0.3, 0.0], [0.2, -0.1, 0.4, 0.3, -0.2, 0.1], [0.5; 6]);
//! let tau = DVector::from_column_slice(dynamics::rnea(&model, &mut data, &q, &v, &a).unwrap());
//! let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
//! let n = DVector::from_column_slice(dynamics::nonlinear_effects(&model, &mut data, &q, &v).unwrap());
//! assert!((&b * DVector::from_column_slice(&a) + n - &tau).amax() < 1e-9);
//! let qdd = dynamics::aba(&model, &mut data, &q, &v, tau.as_slice()).unwrap();
//! assert!(qdd.iter().all(|x| (x - 0.5).abs() < 1e-9));
//! ```

mod aba;
pub(crate) mod algebra;
mod coriolis;
mod crba;
mod energy;
pub mod lanes;
mod minv;
mod rnea;
pub(crate) mod tree_factor;

pub use aba::{aba, forward_dynamics_with_friction};
pub(crate) use aba::{back_substitute, forward_substitute};
pub use coriolis::coriolis_matrix;
pub use crba::crba;
pub(crate) use energy::potential_energy_at;
pub use energy::{kinetic_energy, potential_energy};
pub use minv::minverse;
pub(crate) use rnea::mass_matrix_and_nonlinear_effects_at;
pub use rnea::{
    friction_torque, gravity_torque, mass_matrix_and_nonlinear_effects, nonlinear_effects, rnea,
};

use crate::data::Data;
use crate::error::check_vector;
use crate::kinematics::fk::forward_kinematics_theta;
use crate::linalg::cholesky;
use crate::model::Model;
use crate::{Error, NumericError, Result};
use algebra::{Force, Motion, WorldInertia};
use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3};

/// The dynamics buffers of a [`Data`], allocated once by [`Data::new`]: the quantities every
/// recursion shares (world inertias, motion subspaces, body velocities, accelerations and
/// forces, the tree's depth-first ranges), the results, and one work struct per algorithm
/// ([`CrbaWork`], [`AbaWork`], [`CoriolisWork`], [`MinvWork`], [`CoordinateWork`]; the
/// articulated-body quantities of [`AbaWork`] are shared by ABA and B⁻¹). A new algorithm adds one struct here.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    /// World inertia of every body (index 0 unused), placed by [`prepare`] for ABA, B⁻¹, the
    /// Coriolis matrix and the kinetic energy; RNEA, nle, gravity and CRBA do without it.
    pub inertia: Vec<WorldInertia>,
    /// Motion subspace (joint axis) of every velocity, world (RNEA and gravity place only
    /// the 1-DoF joints' columns; multi-DoF joints use their world axes directly).
    pub s: Vec<Motion>,
    /// Spatial velocity / acceleration of every body, force on every body.
    pub v: Vec<Motion>,
    pub a: Vec<Motion>,
    pub f: Vec<Force>,
    /// ABA and the recursive B⁻¹: see [`AbaWork`].
    pub aba: AbaWork,
    /// B⁻¹ (recursive): see [`MinvWork`].
    pub minv: MinvWork,
    /// Coriolis matrix: see [`CoriolisWork`].
    pub coriolis_work: CoriolisWork,
    /// CRBA: see [`CrbaWork`].
    pub crba: CrbaWork,
    /// Non-identity coordinate maps: see [`CoordinateWork`].
    pub coords: CoordinateWork,
    /// θ̈ and τ_θ scratch, q-sized scratch.
    pub theta_ddot: Vec<f64>,
    pub tau_theta: Vec<f64>,
    pub q_scratch: Vec<f64>,
    /// Results in q.
    pub tau: Vec<f64>,
    pub nle: Vec<f64>,
    pub gravity: Vec<f64>,
    pub friction: Vec<f64>,
    pub ddq: Vec<f64>,
    pub mass_matrix: DMatrix<f64>,
    pub minverse: DMatrix<f64>,
    pub coriolis: DMatrix<f64>,
    /// One past the last body of the subtree of every body (bodies are depth-first).
    pub subtree_end: Vec<usize>,
    /// For each body: the first joint velocity after its subtree's (nv_theta past the end).
    pub dof_end: Vec<usize>,
    /// True for the last child of its parent in depth-first order.
    pub last_child: Vec<bool>,
    /// For each body: `dof_end` of its ancestor that is a child of the root (the end of the
    /// root subtree it is in); B and B⁻¹ are zero between two root subtrees.
    pub root_dof_end: Vec<usize>,
}

/// The work of [`crba`]: per body `[m, com, I_c]` (constants), the composite `[m, h, I_o]`,
/// and `F = I^c S` per joint velocity, packed.
#[derive(Debug, Clone)]
pub(crate) struct CrbaWork {
    pub body10: Vec<[f64; 10]>,
    pub composite10: Vec<[f64; 10]>,
    pub ag6: Vec<[f64; 6]>,
}

/// The work of [`aba`] (Featherstone 2008, §7.3), per body: the velocity-product acceleration
/// `c = v × S θ̇`, the articulated inertia `I^A`, `U = I^A S`, `1/D = 1/(Sᵀ U)` and
/// `u = τ − Sᵀ p^A`. The recursive [`minverse`] reuses `articulated`, `u` and `d_inv`.
#[derive(Debug, Clone)]
pub(crate) struct AbaWork {
    pub bias: Vec<Motion>,
    pub articulated: Vec<Matrix6<f64>>,
    pub u: Vec<Force>,
    pub d_inv: Vec<f64>,
    pub u_scalar: Vec<f64>,
    /// Multi-DoF joints (the block recursion, `aba.rs`): per body the lower Cholesky factor
    /// `L` of its `k × k` block `D = Sᵀ U + I_a` (row-major, `l[r][c]`); per velocity
    /// `W = U L⁻ᵀ` (columns) and `y = L⁻¹ u`.
    pub chol: Vec<[[f64; 6]; 6]>,
    pub w: Vec<Force>,
    pub y: Vec<f64>,
}

/// The work of [`coriolis_matrix`]: `Ṡ` per joint velocity; subtree sums of `I`, of `f_l` and
/// of `B_aa` per body (see coriolis.rs).
#[derive(Debug, Clone)]
pub(crate) struct CoriolisWork {
    pub sdot: Vec<Motion>,
    pub cor_inertia: Vec<WorldInertia>,
    pub cor_fl: Vec<Vector3<f64>>,
    pub cor_baa: Vec<Matrix3<f64>>,
}

/// The work of the recursive [`minverse`] (see `minv.rs`).
#[derive(Debug, Clone)]
pub(crate) struct MinvWork {
    /// Models of 1-DoF joints: per body `nv` forces (backward) then accelerations (forward),
    /// `b·nv + k`.
    pub minv_cols: Vec<Force>,
    /// Six rows of `nv` numbers per body (`(6b + r) nv + k`): the bias forces, then the
    /// accelerations.
    pub minv_rows: Vec<f64>,
    /// Per body on a multi-DoF joint: `D⁻¹ Uᵀ` (rows `j < k`).
    pub gain: Vec<[[f64; 6]; 6]>,
}

/// The work of the non-identity coordinate maps: θ-space matrices before the map to q, the
/// `n_joints × nq` product scratch, and the Cholesky factor of `B_q`.
#[derive(Debug, Clone)]
pub(crate) struct CoordinateWork {
    pub m_theta: DMatrix<f64>,
    pub m_tmp: DMatrix<f64>,
    pub chol: DMatrix<f64>,
}

impl Workspace {
    pub(crate) fn new(model: &Model) -> Self {
        let nb = model.n_bodies();
        let nt = model.nv_theta;
        let nq = model.nv();
        let dof_end: Vec<usize> = (0..nb)
            .map(|b| {
                let e = if b == 0 { nb } else { subtree_end(model, b) };
                model.joints.get(e.wrapping_sub(1)).map_or(nt, |j| j.idx_v)
            })
            .collect();
        Workspace {
            inertia: vec![WorldInertia::default(); nb],
            s: vec![Motion::zero(); nt],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            aba: AbaWork {
                bias: vec![Motion::zero(); nb],
                articulated: vec![Matrix6::zeros(); nb],
                u: vec![Force::zero(); nb],
                d_inv: vec![0.0; nb],
                u_scalar: vec![0.0; nb],
                chol: vec![[[0.0; 6]; 6]; nb],
                w: vec![Force::zero(); nt],
                y: vec![0.0; nt],
            },
            minv: MinvWork {
                minv_cols: if model.is_euclidean() {
                    vec![Force::zero(); nb * nt]
                } else {
                    Vec::new()
                },
                minv_rows: if model.is_euclidean() {
                    Vec::new()
                } else {
                    vec![0.0; 6 * nb * nt]
                },
                gain: vec![[[0.0; 6]; 6]; nb],
            },
            coriolis_work: CoriolisWork {
                sdot: vec![Motion::zero(); nt],
                cor_inertia: vec![WorldInertia::default(); nb],
                cor_fl: vec![Vector3::zeros(); nb],
                cor_baa: vec![Matrix3::zeros(); nb],
            },
            crba: CrbaWork {
                body10: model
                    .bodies
                    .iter()
                    .map(|b| crate::spatial::packed::body10(&b.inertia))
                    .collect(),
                composite10: vec![[0.0; 10]; nb],
                ag6: vec![[0.0; 6]; nt],
            },
            coords: CoordinateWork {
                m_theta: DMatrix::zeros(nt, nt),
                m_tmp: DMatrix::zeros(nt, nq),
                chol: DMatrix::zeros(nq, nq),
            },
            theta_ddot: vec![0.0; nt],
            tau_theta: vec![0.0; nt],
            q_scratch: vec![0.0; nq],
            tau: vec![0.0; nq],
            nle: vec![0.0; nq],
            gravity: vec![0.0; nq],
            friction: vec![0.0; nq],
            ddq: vec![0.0; nq],
            mass_matrix: DMatrix::zeros(nq, nq),
            minverse: DMatrix::zeros(nq, nq),
            coriolis: DMatrix::zeros(nq, nq),
            subtree_end: (0..nb)
                .map(|b| if b == 0 { nb } else { subtree_end(model, b) })
                .collect(),
            last_child: (0..nb)
                .map(|b| b > 0 && ((b + 1)..nb).all(|k| model.parent(k) != model.parent(b)))
                .collect(),
            root_dof_end: (0..nb)
                .map(|b| {
                    let mut a = b;
                    while a > 0 && model.parent(a) != 0 {
                        a = model.parent(a);
                    }
                    dof_end[a]
                })
                .collect(),
            dof_end,
        }
    }
}

/// The results of the dynamics algorithms, kept in [`Data`] until the next call of the same
/// algorithm (each returns a borrow of the same buffer).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let (q, v) = ([0.3, 1.0], [0.7, -0.4]);
/// dynamics::rnea(&model, &mut data, &q, &v, &[1.0, 0.0]).unwrap();
/// dynamics::nonlinear_effects(&model, &mut data, &q, &v).unwrap();
/// dynamics::gravity_torque(&model, &mut data, &q).unwrap();
/// dynamics::crba(&model, &mut data, &q).unwrap();
/// dynamics::minverse(&model, &mut data, &q).unwrap();
/// dynamics::coriolis_matrix(&model, &mut data, &q, &v).unwrap();
/// dynamics::aba(&model, &mut data, &q, &v, &[0.0, 0.0]).unwrap();
/// // τ − n = B q̈ = first column of B for q̈ = (1, 0)
/// assert!((data.tau()[0] - data.nonlinear_effects()[0] - data.mass_matrix()[(0, 0)]).abs() < 1e-12);
/// assert_eq!(data.gravity_torque(), &[0.0, 0.0]); // horizontal plane
/// assert!(((data.mass_matrix() * data.minverse())[(0, 0)] - 1.0).abs() < 1e-12);
/// assert_eq!(data.coriolis_matrix().shape(), (2, 2));
/// // with τ = 0 the arm only feels n: q̈ = −B⁻¹ n
/// assert!((data.ddq()[1] + data.nonlinear_effects()[1] / 2.0).abs() < 1e-12);
/// ```
impl Data {
    /// τ of the last [`rnea`].
    pub fn tau(&self) -> &[f64] {
        &self.dynamics.tau
    }
    /// `n = c + g` of the last [`nonlinear_effects`].
    pub fn nonlinear_effects(&self) -> &[f64] {
        &self.dynamics.nle
    }
    /// `g` of the last [`gravity_torque`].
    pub fn gravity_torque(&self) -> &[f64] {
        &self.dynamics.gravity
    }
    /// `q̈` of the last [`aba`] / [`forward_dynamics_with_friction`].
    pub fn ddq(&self) -> &[f64] {
        &self.dynamics.ddq
    }
    /// `B(q)` (symmetric, nv × nv) of the last [`crba`].
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.dynamics.mass_matrix
    }
    /// `B(q)⁻¹` (symmetric) of the last [`minverse`].
    pub fn minverse(&self) -> &DMatrix<f64> {
        &self.dynamics.minverse
    }
    /// `C(q, q̇)` of the last [`coriolis_matrix`].
    pub fn coriolis_matrix(&self) -> &DMatrix<f64> {
        &self.dynamics.coriolis
    }
}

/// Checks `q`, maps it to θ and runs forward kinematics, then fills the world inertias and
/// joint axes of every body.
#[inline]
fn prepare(model: &Model, data: &mut Data, q: &[f64], with_inertia: bool) -> Result<()> {
    prepare_kinematics(model, data, q)?;
    prepare_placed(model, data, with_inertia);
    Ok(())
}

/// The part of [`prepare`] before the dynamics quantities: checks `q`, maps it to θ and runs
/// forward kinematics (RNEA and gravity place the joint axes in their own pass and need no
/// world inertia).
#[inline]
fn prepare_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_configuration(q)?;
    model.map_positions(q, &mut data.theta);
    forward_kinematics_theta(model, data);
    Ok(())
}

/// The part of [`prepare`] after forward kinematics (placements in `data` current).
fn prepare_placed(model: &Model, data: &mut Data, with_inertia: bool) {
    if model.is_euclidean() {
        prepare_placed_with::<true>(model, data, with_inertia);
    } else {
        prepare_placed_with::<false>(model, data, with_inertia);
    }
}

/// [`prepare_placed`]; `E`: every joint has one degree of freedom
/// ([`crate::model::Joint::dofs`]).
#[inline(always)]
fn prepare_placed_with<const E: bool>(model: &Model, data: &mut Data, with_inertia: bool) {
    let ws = &mut data.dynamics;
    for (i, joint) in model.joints.iter().enumerate() {
        let b = i + 1;
        let m = &data.world_from_body[b];
        place_axes::<E>(joint, i, &m.translation, &data.joint_axis_world, &mut ws.s);
        if with_inertia {
            ws.inertia[b] = WorldInertia::placed(&model.bodies[b].inertia, m);
        }
    }
}

/// The world motion subspace `S_k = (o × a_k, a_k)` (revolute) or `(a_k, 0)` (prismatic) of
/// every column of joint `i`, from its world axes `a_k` and the origin `o` of its body.
#[inline(always)]
fn place_axes<const E: bool>(
    joint: &crate::model::Joint,
    i: usize,
    origin: &Vector3<f64>,
    axis_world: &[Vector3<f64>],
    s: &mut [Motion],
) {
    if E || joint.model.nv() == 1 {
        // the one-column code (column `idx_v`) for every 1-DoF joint
        let c = if E { i } else { joint.idx_v };
        let rotational = joint.model.column_is_rotational(0);
        s[c] = Motion::joint_axis(rotational, &axis_world[c], origin);
    } else {
        let (c0, nv) = (joint.idx_v, joint.model.nv());
        for (k, c) in (c0..c0 + nv).enumerate() {
            let rotational = joint.model.column_is_rotational(k);
            s[c] = Motion::joint_axis(rotational, &axis_world[c], origin);
        }
    }
}

/// Checks a velocity-like input and maps it to θ-space (`out = T x`).
#[inline]
fn map_rate(model: &Model, what: &str, x: &[f64], out: &mut [f64]) -> Result<()> {
    check_vector(what, x, model.nv())?;
    model.map_velocities(x, out);
    Ok(())
}

/// `out = Tᵀ x` (θ-space forces to q-space).
#[inline]
fn map_force(model: &Model, x: &[f64], out: &mut [f64]) {
    let c = &model.coordinates;
    if c.identity {
        out.copy_from_slice(x);
        return;
    }
    for (k, o) in out.iter_mut().enumerate() {
        *o = c.matrix.column(k).iter().zip(x).map(|(t, xi)| t * xi).sum();
    }
}

/// `out = Tᵀ m T` for an `n_joints × n_joints` matrix `m`, via `tmp` (`n_joints × nq`).
fn congruence(model: &Model, m: &DMatrix<f64>, tmp: &mut DMatrix<f64>, out: &mut DMatrix<f64>) {
    let t = &model.coordinates.matrix;
    let (nt, nq) = t.shape();
    for c in 0..nq {
        for r in 0..nt {
            let mut s = 0.0;
            for k in 0..nt {
                s += m[(r, k)] * t[(k, c)];
            }
            tmp[(r, c)] = s;
        }
    }
    for c in 0..nq {
        for r in 0..nq {
            let mut s = 0.0;
            for k in 0..nt {
                s += t[(k, r)] * tmp[(k, c)];
            }
            out[(r, c)] = s;
        }
    }
}

/// Bodies in the subtree of body `b` (itself included): `b..end`.
#[inline]
fn subtree_end(model: &Model, b: usize) -> usize {
    let mut e = b + 1;
    while e < model.n_bodies() && is_descendant(model, e, b) {
        e += 1;
    }
    e
}

#[inline]
fn is_descendant(model: &Model, mut e: usize, b: usize) -> bool {
    while e > b {
        e = model.parent(e);
    }
    e == b
}

/// The error for a joint with no inertia to accelerate: names the joint and the links of
/// every body it moves. A model error when the joint moves no mass at all (every
/// configuration is singular, [`check_mass_distribution`]), a [`NumericError`] otherwise
/// (singular at this configuration, or an overflow).
#[cold]
fn singular_joint(model: &Model, b: usize, pivot: f64) -> Error {
    let joint = &model.joints[b - 1];
    if !pivot.is_finite() {
        return NumericError::Overflow {
            what: "q".into(),
            index: joint.idx_v,
            value: pivot,
            message: format!(
                "the articulated inertia of joint '{}' is not finite ({pivot}): the inputs are too large",
                joint.name
            ),
        }
        .into();
    }
    let links = subtree_links(model, b);
    let mass: f64 = (b..subtree_end(model, b))
        .map(|k| model.bodies[k].inertia.mass)
        .sum();
    let why = if mass == 0.0 {
        "carry no mass".to_string()
    } else {
        format!("carry {mass} kg but no inertia about its axis at this configuration")
    };
    let element = format!("joint '{}'", joint.name);
    let message = format!(
        "the dynamics are undefined: the inertia matrix B is singular (pivot {pivot:e}) because \
         the bodies this joint moves (links {}) {why}; give them a mass and inertia, or an armature",
        links.join(", ")
    );
    if massless_joints(model).contains(&b) {
        Error::InvalidModel { element, message }
    } else {
        NumericError::SingularInertia {
            element,
            index: joint.idx_v,
            message,
        }
        .into()
    }
}

/// The pivot tolerance of the recursive algorithms: `D ≤ tol · scale` is singular.
const PIVOT_TOL: f64 = 1e-12;

#[inline]
fn pivot_ok(d: f64, scale: f64) -> bool {
    d.is_finite() && d > PIVOT_TOL * scale.max(f64::MIN_POSITIVE)
}

/// Finds every joint whose subtree carries neither mass, rotational inertia nor armature (so
/// that `B(q)` is singular for every q), and reports them all, naming their links.
///
/// # Errors
///
/// [`Error::InvalidModel`] listing every such joint and the links it moves.
///
/// # Examples
///
/// ```
/// let model = nullspace::builtin::load("ur5").unwrap();
/// assert!(nullspace::dynamics::check_mass_distribution(&model).is_ok());
/// ```
pub fn check_mass_distribution(model: &Model) -> Result<()> {
    let bad = massless_joints(model);
    match bad.first() {
        None => Ok(()),
        Some(&b) if bad.len() == 1 => Err(singular_joint(model, b, 0.0)),
        Some(_) => {
            let names: Vec<String> = bad
                .iter()
                .map(|&b| {
                    let links = subtree_links(model, b);
                    format!(
                        "'{}' (links {})",
                        model.joints[b - 1].name,
                        links.join(", ")
                    )
                })
                .collect();
            Err(Error::InvalidModel {
                element: format!("model '{}'", model.name()),
                message: format!(
                    "the dynamics are undefined: the inertia matrix B is singular because the bodies moved by joints {} carry no mass; give them a mass and inertia, or an armature",
                    names.join(", ")
                ),
            })
        }
    }
}

/// The bodies `b ≥ 1` whose joint moves neither mass nor rotational inertia nor armature.
pub(crate) fn massless_joints(model: &Model) -> Vec<usize> {
    let nb = model.n_bodies();
    let mut massive = vec![false; nb];
    for b in (1..nb).rev() {
        let i = &model.bodies[b].inertia;
        let own = i.mass > 0.0 || i.inertia_com.amax() > 0.0;
        massive[b] |= own;
        let p = model.parent(b);
        if p > 0 && massive[b] {
            massive[p] = true;
        }
    }
    (1..nb)
        .filter(|&b| !massive[b] && model.joints[b - 1].armature <= 0.0)
        .collect()
}

/// The links of the bodies joint `b` moves (body `b` and its descendants).
pub(crate) fn subtree_links(model: &Model, b: usize) -> Vec<String> {
    (b..subtree_end(model, b))
        .flat_map(|k| model.bodies[k].links.iter().cloned())
        .collect()
}

/// Solves `L Lᵀ x = x` in place with the factor of [`factor_mass_matrix`].
#[inline]
fn cholesky_solve(l: &DMatrix<f64>, x: &mut [f64]) {
    crate::linalg::cholesky::cholesky_solve(l, x);
}

/// The error for a singular `B_q` found by the Cholesky path (non-identity coordinates): the
/// model error of [`check_mass_distribution`] if B is singular everywhere, otherwise
/// [`NumericError::SingularInertia`] at coordinate `k`.
#[cold]
fn singular_coordinate(model: &Model, k: usize) -> Error {
    if let Err(e) = check_mass_distribution(model) {
        return e;
    }
    NumericError::SingularInertia {
        element: format!("coordinate '{}'", model.coordinates.names[k]),
        index: k,
        message: "the dynamics are undefined: the inertia matrix B(q) is singular in these \
                  coordinates at this configuration"
            .into(),
    }
    .into()
}

/// Factorises `mass_matrix` into `chol`, reporting singularity.
fn factor_mass_matrix(model: &Model, ws: &mut Workspace) -> Result<()> {
    let chol = &mut ws.coords.chol;
    chol.copy_from(&ws.mass_matrix);
    let floor = cholesky::relative_floor(chol, PIVOT_TOL);
    cholesky::cholesky_factor(chol, floor).map_err(|p| singular_coordinate(model, p.index))
}

/// [`check_output`] for a slice, with a branch-free scan first (`x · 0` is 0 for a finite
/// `x` and NaN otherwise; four independent sums so that the scan vectorises).
#[inline]
fn check_output_slice(what: &str, values: &[f64]) -> Result<()> {
    let mut acc = [0.0f64; 4];
    let chunks = values.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for j in 0..4 {
            acc[j] += c[j] * 0.0;
        }
    }
    for (j, x) in tail.iter().enumerate() {
        acc[j] += x * 0.0;
    }
    if acc.iter().all(|a| *a == 0.0) {
        return Ok(());
    }
    check_output(what, values)
}

/// Fails when a result is not finite (overflow): numerical trouble is reported, never a
/// silent NaN.
#[inline]
fn check_output<'a>(what: &str, values: impl IntoIterator<Item = &'a f64>) -> Result<()> {
    match values.into_iter().enumerate().find(|(_, x)| !x.is_finite()) {
        None => Ok(()),
        Some((index, value)) => Err(NumericError::Overflow {
            what: what.to_string(),
            index,
            value: *value,
            message: format!(
                "the result is not finite at index {index} ({value}): the inputs are too large"
            ),
        }
        .into()),
    }
}
