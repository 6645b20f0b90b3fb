//! # nullspace
//!
//! Kinematics, singularity analysis, task-priority inverse kinematics and rigid-body
//! dynamics for redundant robot manipulators.
//!
//! A [`Model`] is immutable once built; a [`Data`] workspace, allocated once by
//! [`Data::new`], holds every result and scratch buffer, so the algorithms never allocate.
//!
//! ```
//! use nullspace::{builtin, kinematics, Data};
//! let model = builtin::load("planar3r-absolute").unwrap();
//! let mut data = Data::new(&model);
//! kinematics::forward_kinematics(&model, &mut data, &[0.0, std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
//! kinematics::update_frame_placements(&model, &mut data).unwrap();
//! let ee = model.frame_id("ee").unwrap();
//! let p = data.frame_placements()[ee.0].translation;
//! assert!((p.x - 2.0).abs() < 1e-12 && (p.y - 1.0).abs() < 1e-12);
//! ```
//!
//! # Conventions (stated once, used everywhere)
//!
//! * **Units**: SI throughout — m, kg, s, N, N·m; angles in radians.
//! * **Placements**: `a_from_b` maps coordinates in `b` to `a`, `x_a = R x_b + p`; the
//!   columns of `R` are the axes of `b` in `a`. `world_from_frame` is a frame's pose.
//! * **Jacobian rows** are `[linear; angular]` (Pinocchio's order), columns follow q.
//! * **Reference frames** ([`kinematics::ReferenceFrame`]), as in Pinocchio:
//!   `World` — spatial velocity at the world origin in world axes (linear rows: the
//!   velocity of the body point passing through the world origin, `ṗ + p × ω`);
//!   `Local` — frame-origin velocity and ω in the frame's axes;
//!   `LocalWorldAligned` — frame-origin velocity ṗ and ω in world axes (the default of
//!   our reports: what a robotics engineer calls "the Jacobian").
//! * **Drift** `J̇q̇` is the classical acceleration (`p̈`, `ω̇`) of the frame origin at
//!   `q̈ = 0`, world axes; it includes the centripetal `ω × (ω × r)` terms.
//! * **Generalized vs joint coordinates**: joint coordinates θ are the joints' own angles
//!   (rad) and displacements (m); generalized coordinates q are what the algorithms take,
//!   with `θ = T q + θ0` ([`model::CoordinateMap`]). By default q = θ. Jacobians are
//!   returned in q: `J_q = J_θ T`.
//! * **Gravity** defaults to (0, 0, −9.81) m/s² in world axes.
//! * **Dynamics** ([`dynamics`]): `B(q) q̈ + C(q, q̇) q̇ + g(q) = τ` in q, with
//!   `B_q = Tᵀ B_θ T`, `τ_q = Tᵀ τ_θ`; C from the Christoffel symbols of B; armature in B,
//!   viscous friction a separate term ([`dynamics::friction_torque`]), as in Pinocchio.
//! * **Sign of λ** (constraint issue): `B q̈ + c = u + Aᵀ λ`.
//!
//! # Crates
//!
//! This crate is a facade over three: `nullspace-core` (the algorithms, typed inputs, no
//! file formats), `nullspace-io` (URDF, model TOML, meshes, built-in models, scenario files
//! and the runs they compose: [`io::run`]) and `nullspace-symbolic` (the closed-form
//! derivation, [`symbolic`]). Cargo forbids cycles between them: the algorithms cannot reach
//! back into the file formats.

//!
//! # The public surface
//!
//! What these docs show is the API, and the rule that decides it is: **a user's program needs
//! it**. That is the model and its data ([`Model`], [`ModelDescription`], [`Data`],
//! [`model`]), the kernels named as in Pinocchio ([`kinematics`], [`dynamics`]), the spatial
//! types ([`spatial`]), the geometric features and the tasks, stacks, constraints and solvers
//! built from them ([`feature`], [`tasks`], [`constraints`], [`constrained`], [`redundancy`],
//! [`singularity`]), time references ([`reference`](mod@reference)), simulation ([`sim`]), loading
//! ([`io`], [`builtin`]), the closed-form derivation ([`symbolic`]), and the errors
//! ([`Error`], [`error`]); [`prelude`] gathers the names most programs use.
//!
//! Everything else is a workspace internal: the expression engine (`expr`, behind
//! [`reference::TimeExpr`] and the formula features), the dense linear algebra kernels
//! (`linalg`, behind the solvers; [`singularity::pseudo_inverse`] is its public face), the
//! seeded generator of the tests and benchmarks (`rng`) and the polynomial machinery of the
//! derivation (`symbolic::{poly, chain, convert, matrix, simplify, readback, render}`). This
//! facade leaves them out of its docs (a `#[doc(hidden)]` glob re-export of the member crates,
//! then the API re-exported by name) but keeps their old paths, because other crates of the
//! workspace use them: the CLI (`bench` draws its problems with `rng`, `derive` prints through
//! `symbolic::render`), the integration tests and benchmarks (seeded models, the linear algebra
//! checked against nalgebra), and `nullspace-io`/`nullspace-symbolic` (which parse with
//! `expr`). They carry no stability promise. Inside `nullspace-core`, items that no other crate
//! needs are `pub(crate)` (the dynamics workspace, the packed inertias, the transforms' kernels).

#[doc(hidden)]
pub use nullspace_core::*;
pub use nullspace_core::{
    Data, Error, ErrorKind, FrameId, Model, ModelDescription, NumericError, Result, constrained,
    constraints, control, dynamics, error, feature, kinematics, model, redundancy, reference, sim,
    singularity, spatial, tasks,
};
pub use nullspace_io::{builtin, io};

/// The closed-form derivation (`nullspace derive`): [`Derivation`](symbolic::Derivation)
/// builds the quantities of a [`DerivationInput`](symbolic::DerivationInput) (a model, its
/// tasks and constraints, with the parameters kept as names) as canonical polynomials, checks them numerically against
/// the kernels and simplifies them, and [`output`](symbolic::output) prints them as text,
/// LaTeX, Rust or Python. The pipeline is described in `nullspace_symbolic::symbolic`.
///
/// ```
/// use nullspace::symbolic;
/// // a scenario's typed input (or build a `DerivationInput` in code, with no file)
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = symbolic::Derivation::new(&input, &symbolic::Options::default()).unwrap();
/// let b = d.quantities.iter().find(|q| q.name == "B").unwrap();
/// assert!(symbolic::output::quantity_text(&d, b, 100).contains("I1 + I2 + m2 (q2 - d)²"));
/// ```
pub mod symbolic {
    #[doc(hidden)]
    pub use nullspace_symbolic::symbolic::*;
    pub use nullspace_symbolic::symbolic::{
        Derivation, DerivationConstraint, DerivationInput, Options, Quantity, SymbolicTerms, What,
        derive, output,
    };
}

pub mod batch;
pub mod control_example;

/// The names most programs use, for `use nullspace::prelude::*;`: the model and its data,
/// kinematics and dynamics, tasks and constraints, the solvers' settings, the typed CLIK,
/// simulation and derivation inputs, and the loaders.
///
/// ```
/// use nullspace::prelude::*;
/// let model: Model = builtin::load("planar3r").unwrap();
/// let ee = model.frame_id("ee_link").unwrap();
/// let reach = Task::new("p", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] });
/// let stack = Stack::new(&model, vec![reach], vec![vec![0]]).unwrap();
/// let command = TaskCommand { velocity: vec![TimeExpr::constant(0.1), TimeExpr::constant(0.0)], target: None, gain: 0.0 };
/// let inputs = ClikInputs { model: &model, stack: &stack, commands: &[command], initial_q: &[0.1, 0.5, 0.5] };
/// let settings = ClikSettings { duration: 0.1, ..Default::default() };
/// let run = nullspace::redundancy::clik::run_with(&inputs, &settings, &StackSolverChoice::Priority(PrioritySettings::default())).unwrap();
/// assert_eq!(run.samples.len(), 101);
/// ```
pub mod prelude {
    pub use nullspace_core::constraints::{Constraint, ConstraintKind, ConstraintSet};
    pub use nullspace_core::kinematics::{self, ReferenceFrame};
    pub use nullspace_core::redundancy::clik::{ClikInputs, ClikSettings, StackSolverChoice};
    pub use nullspace_core::redundancy::{Method, PrioritySettings, PrioritySolver};
    pub use nullspace_core::reference::{TaskCommand, TimeExpr};
    pub use nullspace_core::sim::{
        Input, Integrator, Simulation, SimulationSettings, TaskSpaceControl,
    };
    pub use nullspace_core::tasks::{Stack, Task, TaskKind};
    pub use nullspace_core::{Data, Error, FrameId, Model, ModelDescription, Result, dynamics};
    pub use nullspace_io::builtin;
    pub use nullspace_io::io::load_model;
    pub use nullspace_io::io::scenario::Scenario;
    pub use nullspace_symbolic::symbolic::{
        Derivation, DerivationConstraint, DerivationInput, SymbolicTerms,
    };
}
