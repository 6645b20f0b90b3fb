//! Task-priority inverse differential kinematics.
//!
//! The recursive scheme (Siciliano & Slotine 1991; Baerlocher & Boulic 2004), over levels
//! k = 1…K with Jacobians `J_k` and right-hand sides `b_k`:
//!
//! ```text
//! q̇_0 = 0,  P_0 = I
//! q̇_k = q̇_{k−1} + (J_k P_{k−1})^# (b_k − J_k q̇_{k−1})
//! P_k = P_{k−1} − (J_k P_{k−1})⁺ (J_k P_{k−1})
//! ```
//!
//! For two levels and the exact pseudoinverse this is the exam's eq. (4):
//! `q̇ = J1⁺ v_d + (J2 (I − J1⁺J1))⁺ (ẏ_d − J2 J1⁺ v_d)`. The same recursion solves the
//! acceleration level with `b_k = ẍ_k − J̇_k q̇` (and q̈ in place of q̇):
//! [`PrioritySolver::load_stack_acceleration`].
//!
//! # Inverses
//!
//! * **Exact** (`Method::Exact`): the Moore–Penrose pseudoinverse, singular values `σ ≤
//!   rank_tolerance` treated as zero. When `J_k P_{k−1} = 0` the level contributes nothing.
//! * **Damped least squares** (`Method::Damped`): `σ / (σ² + λ²)` in place of `1/σ`, with the
//!   variable damping of Maciejewski & Klein (1988) / Chiaverini (1997):
//!   `λ² = 0` when `σ_min ≥ ε`, else `λ² = (1 − (σ_min/ε)²) λ_max²`, with σ_min the smallest
//!   singular value of the level's projected Jacobian, ε = `damping_threshold` and λ_max =
//!   `max_damping`. The projector is always built from the *exact* (rank-truncated)
//!   pseudoinverse, so it stays a projector (symmetric, idempotent) when the inverse is damped.
//! * **Weighted** (`weights`): with joint weights W = diag(w), the pseudoinverses are
//!   `W⁻¹Jᵀ(J W⁻¹ Jᵀ)⁻¹`, minimising `q̇ᵀ W q̇`; computed by the change of variables
//!   q̇ = W^{-1/2} z.
//!
//! # Speed
//!
//! [`PrioritySolver::new`] sizes every buffer; [`PrioritySolver::solve`] does not allocate.
//! The solver keeps orthonormal rows W spanning what the levels solved so far took
//! (P = I − WᵀW), so that `J̄_k = J_k P = J_k − (J_k Wᵀ) W` costs m·|W| dot products, and each
//! level appends its own orthonormal rows.
//!
//! A level whose Gram matrix `G = J̄ J̄ᵀ` is certified well conditioned goes through a
//! Cholesky factorisation (its new rows of W are `L⁻¹ J̄`): with `L Lᵀ = G`, `1 / tr(G⁻¹) ≤ σ_min² ≤
//! m / tr(G⁻¹)` and `tr(G⁻¹) = ‖L⁻¹‖²_F`, so the test `1/tr(G⁻¹) ≥ (fast_path_ratio)²·tr(G)`
//! (and `≥ ε²` for the damped method) proves that the level has full rank and needs no
//! damping. Any other level takes a one-sided Jacobi SVD ([`crate::linalg`]), which decides
//! the rank with high relative accuracy: of the rows of J̄ when m ≤ r (r = freedom left,
//! n − |W|), or, for a level with more rows than freedom (a posture task at the bottom), of
//! `(J_k Z)ᵀ` with Z a basis of the null space of W (Householder QR). σ_min of a level is the
//! smallest of its min(m, r) largest singular values
//! ([`crate::singularity::level_sigma_min`]), the number the singularity analysis reports.
//! On the Cholesky path `solve` reports the certified lower bound `1/√tr(G⁻¹)` (σ_min lies
//! between it and √m times it; the damping law does not need more there) and keeps L;
//! [`PrioritySolver::refine_sigma_min`] replaces the bound by the exact value, the Jacobi SVD
//! of the m×m factor L (σ(L) = σ(J̄), since L Lᵀ = J̄ J̄ᵀ), outside the hot path. CLIK runs
//! call it at every recorded step, so every CSV and plot shows the exact σ_min.

pub mod bounds;
pub mod clik;
pub mod hqp;
mod hqp_factor;
pub mod hqp_tasks;
pub mod ik;
pub mod problems;
pub mod sns;

use crate::linalg::{
    backward_substitute, cholesky_in_place, cholesky_inverse_trace, forward_substitute,
    jacobi_svd_rows,
};
use crate::singularity::level_sigma_min;
use crate::tasks::{Stack, StackState};
use crate::{Error, Result};

/// How each level is inverted (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::{Method, PrioritySettings};
/// assert_eq!(PrioritySettings::default().method, Method::Exact);
/// assert_eq!(Method::Damped.as_str(), "damped");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Moore–Penrose pseudoinverse with a rank tolerance (the exam's eq. (4)).
    #[default]
    Exact,
    /// Damped least squares with singular-value-based variable damping.
    Damped,
}

impl Method {
    /// `exact` or `damped` (as in scenario files, see `nullspace::io::scenario::parse_method`).
    ///
    /// ```
    /// use nullspace::redundancy::Method;
    /// assert_eq!(nullspace::io::scenario::parse_method(Method::Exact.as_str()).unwrap(), Method::Exact);
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Damped => "damped",
        }
    }
}

/// Settings of the priority solver (defaults: exact, rank tolerance 1e-9, ε = λ_max = 0.05,
/// no weights, fast-path ratio 1e-2).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::{Method, PrioritySettings};
/// let damped = PrioritySettings { method: Method::Damped, max_damping: 0.1, ..Default::default() };
/// assert!(damped.validate(3).is_ok());
/// assert_eq!((damped.rank_tolerance, damped.damping_threshold, damped.fast_path_ratio), (1e-9, 0.05, 1e-2));
/// assert!(damped.weights.is_none());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PrioritySettings {
    /// Exact or damped inverses.
    pub method: Method,
    /// Singular values at or below this are zero (rank decisions), in the units of J.
    /// Too small: noise counts as rank (huge joint velocities at singularities); too large:
    /// a real but small singular value is discarded. Default 1e-9.
    pub rank_tolerance: f64,
    /// ε: the damped method starts damping a level when its smallest singular value falls
    /// below this. Default 0.05.
    pub damping_threshold: f64,
    /// λ_max: the damping factor at a singularity (σ_min = 0). Default 0.05.
    pub max_damping: f64,
    /// Positive joint weights w (length nv): the solution minimises Σ w_i q̇_i². `None`:
    /// all 1.
    pub weights: Option<Vec<f64>>,
    /// A level uses the Cholesky fast path only when its certified σ_min/σ_max ratio is at
    /// least this: the normal equations lose about cond(G) = (σ_max/σ_min)² in accuracy, so a
    /// ratio of 1e-2 keeps the residual near 1e-12. Default 1e-2.
    pub fast_path_ratio: f64,
}

impl Default for PrioritySettings {
    fn default() -> Self {
        PrioritySettings {
            method: Method::Exact,
            rank_tolerance: 1e-9,
            damping_threshold: 0.05,
            max_damping: 0.05,
            weights: None,
            fast_path_ratio: 1e-2,
        }
    }
}

impl PrioritySettings {
    /// Checks every field: tolerances finite and ≥ 0 (ε > 0 for the damped method), weights
    /// (when given) `nv` of them, positive and finite.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] naming the field, [`Error::Dimension`] for weights of the
    /// wrong length.
    ///
    /// ```
    /// use nullspace::redundancy::PrioritySettings;
    /// let s = PrioritySettings { weights: Some(vec![1.0, -2.0]), ..Default::default() };
    /// assert!(s.validate(2).is_err() && s.validate(3).is_err());
    /// ```
    pub fn validate(&self, nv: usize) -> Result<()> {
        let bad = |what: &str, message: String| Err(Error::out_of_range(what, message));
        for (name, v) in [
            ("rank_tolerance", self.rank_tolerance),
            ("damping_threshold", self.damping_threshold),
            ("max_damping", self.max_damping),
            ("fast_path_ratio", self.fast_path_ratio),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, format!("{v}: must be a finite number ≥ 0"));
            }
        }
        if self.damping_threshold == 0.0 && self.method == Method::Damped {
            return bad(
                "damping_threshold",
                "must be > 0 for the damped method".into(),
            );
        }
        if let Some(w) = &self.weights {
            if w.len() != nv {
                return Err(Error::Dimension {
                    what: "weights".into(),
                    expected: nv,
                    got: w.len(),
                });
            }
            if let Some(x) = w.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return bad(
                    "weights",
                    format!("{x}: every weight must be positive and finite"),
                );
            }
        }
        Ok(())
    }
}

/// How a level was inverted (the fast path and its certificate are in the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
/// // level 1: q̇1 = 1; level 2: q̇1 + q̇2 = 0, in the null space of level 1
/// let mut solver = PrioritySolver::new(3, &[1, 1], PrioritySettings::default()).unwrap();
/// let (j, b) = solver.level_mut(0).unwrap();
/// j.copy_from_slice(&[1.0, 0.0, 0.0]);
/// b[0] = 1.0;
/// let (j, b) = solver.level_mut(1).unwrap();
/// j.copy_from_slice(&[1.0, 1.0, 0.0]);
/// b[0] = 0.0;
/// let mut qdot = [0.0; 3];
/// solver.solve(&mut qdot).unwrap();
/// use nullspace::redundancy::Factorization;
/// // a unit row is perfectly conditioned: the Cholesky fast path
/// assert_eq!(solver.reports()[0].factorization, Factorization::Cholesky);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factorization {
    /// Certified well conditioned: Cholesky of J̄J̄ᵀ.
    Cholesky,
    /// One-sided Jacobi SVD.
    Svd,
}

/// What one level achieved.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
/// // level 1: q̇1 = 1; level 2: q̇1 + q̇2 = 0, in the null space of level 1
/// let mut solver = PrioritySolver::new(3, &[1, 1], PrioritySettings::default()).unwrap();
/// let (j, b) = solver.level_mut(0).unwrap();
/// j.copy_from_slice(&[1.0, 0.0, 0.0]);
/// b[0] = 1.0;
/// let (j, b) = solver.level_mut(1).unwrap();
/// j.copy_from_slice(&[1.0, 1.0, 0.0]);
/// b[0] = 0.0;
/// let mut qdot = [0.0; 3];
/// solver.solve(&mut qdot).unwrap();
/// assert_eq!(qdot, [1.0, -1.0, 0.0]);
/// let second = &solver.reports()[1];
/// assert_eq!((second.dim, second.rank, second.damping), (1, 1, 0.0));
/// assert!((second.sigma_min - 1.0).abs() < 1e-12); // J2 P1 = (0, 1, 0)
/// assert!(second.achieved[0].abs() < 1e-15 && second.residual[0].abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LevelReport {
    /// Rows of the level.
    pub dim: usize,
    /// Rank of the projected Jacobian J_k P_{k−1} used.
    pub rank: usize,
    /// σ_min of the projected Jacobian, [`crate::singularity::level_sigma_min`]: the smallest
    /// of its min(m, r) largest singular values, r the freedom left (0 when r = 0) — the same
    /// number the singularity analysis reports (of the weighted J W^{-1/2} P with weights).
    /// On the Cholesky path, a certified lower bound until
    /// [`PrioritySolver::refine_sigma_min`] makes it exact.
    pub sigma_min: f64,
    /// λ used (0 for the exact method).
    pub damping: f64,
    /// Cholesky or SVD.
    pub factorization: Factorization,
    /// J_k q̇ (or J_k q̈) of the final solution.
    pub achieved: Vec<f64>,
    /// b_k − J_k q̇ of the final solution (0 where the level is executed exactly).
    pub residual: Vec<f64>,
}

/// A task-priority solver for fixed level sizes: fill each level's Jacobian and right-hand
/// side, then [`PrioritySolver::solve`].
///
/// ```
/// use nullspace::redundancy::{PrioritySolver, PrioritySettings};
/// // the exam's robot at q = (π/6, 2π/3, −π/4): J1 (2×3) then J2 (1×3)
/// let q = [std::f64::consts::FRAC_PI_6, 2.0 * std::f64::consts::FRAC_PI_3, -std::f64::consts::FRAC_PI_4];
/// let mut solver = PrioritySolver::new(3, &[2, 1], PrioritySettings::default()).unwrap();
/// let (j1, b1) = solver.level_mut(0).unwrap();
/// j1.copy_from_slice(&[-q[0].sin(), -q[1].sin(), -q[2].sin(), q[0].cos(), q[1].cos(), q[2].cos()]);
/// b1.copy_from_slice(&[0.1, -0.2]);
/// let (j2, b2) = solver.level_mut(1).unwrap();
/// j2.copy_from_slice(&[q[0].cos(), q[1].cos(), 0.0]);
/// b2[0] = 0.3;
/// let mut qdot = [0.0; 3];
/// solver.solve(&mut qdot).unwrap();
/// assert!(solver.reports()[0].residual.iter().all(|r| r.abs() < 1e-12));
/// ```
#[derive(Debug, Clone)]
pub struct PrioritySolver {
    n: usize,
    dims: Vec<usize>,
    settings: PrioritySettings,
    /// Per level: J (row-major m×n: row i is `jac[k][i·n..(i+1)·n]`) and b. Row-major is the
    /// solver's one storage convention: every step works on rows (r = b − J z, the projection
    /// J̄ = J − (J Wᵀ) W of each row against the rows of W, the Gram matrix J̄ J̄ᵀ of rows, the
    /// one-sided Jacobi SVD of rows), so rows are contiguous. Column-major inputs (a
    /// [`crate::tasks::StackState`]'s Jacobians) are transposed once, in `load`; the solve
    /// itself reads J in place (weighted: J W^{-1/2} in `jw`).
    jac: Vec<Vec<f64>>,
    rhs: Vec<Vec<f64>>,
    /// Column scaling W^{-1/2}.
    scale: Vec<f64>,
    weighted: bool,
    /// Orthonormal rows (`used` of them, length n) spanning what the levels solved so far
    /// took: P = I − WᵀW.
    w: Vec<f64>,
    used: usize,
    // workspace
    jw: Vec<f64>,
    jbar: Vec<f64>,
    gram: Vec<f64>,
    linv: Vec<f64>,
    u: Vec<f64>,
    sigma: Vec<f64>,
    sigma_sorted: Vec<f64>,
    basis: Vec<f64>,
    work: Vec<f64>,
    vnorm: Vec<f64>,
    a: Vec<f64>,
    r: Vec<f64>,
    y: Vec<f64>,
    dz: Vec<f64>,
    z: Vec<f64>,
    projector: Vec<f64>,
    /// Per level: the Cholesky factor L of its last fast-path solve (m×m, lower triangle).
    chol: Vec<Vec<f64>>,
    reports: Vec<LevelReport>,
}

impl PrioritySolver {
    /// A solver for `n` unknowns and levels of the given row counts (allocates every buffer).
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] for invalid settings (see [`PrioritySettings::validate`]),
    /// no unknowns or no levels.
    ///
    /// ```
    /// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
    /// let solver = PrioritySolver::new(7, &[3, 3, 7], PrioritySettings::default()).unwrap();
    /// assert_eq!(solver.n_levels(), 3);
    /// assert_eq!(solver.settings().rank_tolerance, 1e-9);
    /// ```
    pub fn new(n: usize, level_dims: &[usize], settings: PrioritySettings) -> Result<Self> {
        if n == 0 {
            return Err(Error::out_of_range(
                "priority solver",
                "no unknowns (nv = 0)",
            ));
        }
        if level_dims.is_empty() || level_dims.contains(&0) {
            return Err(Error::out_of_range(
                "priority solver",
                "every level needs at least one row, and there must be a level",
            ));
        }
        settings.validate(n)?;
        let mmax = *level_dims.iter().max().unwrap_or(&1);
        let big = mmax.max(n);
        let scale: Vec<f64> = match &settings.weights {
            Some(w) => w.iter().map(|x| 1.0 / x.sqrt()).collect(),
            None => vec![1.0; n],
        };
        let weighted = settings.weights.is_some();
        Ok(PrioritySolver {
            n,
            dims: level_dims.to_vec(),
            jac: level_dims.iter().map(|m| vec![0.0; m * n]).collect(),
            rhs: level_dims.iter().map(|m| vec![0.0; *m]).collect(),
            scale,
            weighted,
            w: vec![0.0; n * n],
            used: 0,
            jw: vec![0.0; mmax * n],
            jbar: vec![0.0; mmax * n],
            gram: vec![0.0; mmax * mmax],
            linv: vec![0.0; mmax * mmax],
            u: vec![0.0; big * big],
            sigma: vec![0.0; big],
            sigma_sorted: vec![0.0; big],
            basis: vec![0.0; n * n],
            work: vec![0.0; big * big],
            vnorm: vec![0.0; n],
            a: vec![0.0; big * big],
            r: vec![0.0; mmax],
            y: vec![0.0; mmax],
            dz: vec![0.0; n],
            z: vec![0.0; n],
            projector: vec![0.0; n * n],
            chol: level_dims.iter().map(|m| vec![0.0; m * m]).collect(),
            reports: level_dims
                .iter()
                .map(|&m| LevelReport {
                    dim: m,
                    rank: 0,
                    sigma_min: 0.0,
                    damping: 0.0,
                    factorization: Factorization::Svd,
                    achieved: vec![0.0; m],
                    residual: vec![0.0; m],
                })
                .collect(),
            settings,
        })
    }

    /// The settings.
    ///
    /// ```
    /// use nullspace::redundancy::{Method, PrioritySettings, PrioritySolver};
    /// let s = PrioritySettings { method: Method::Damped, ..Default::default() };
    /// assert_eq!(PrioritySolver::new(2, &[1], s).unwrap().settings().method, Method::Damped);
    /// ```
    pub fn settings(&self) -> &PrioritySettings {
        &self.settings
    }

    /// Number of levels.
    ///
    /// ```
    /// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
    /// assert_eq!(PrioritySolver::new(3, &[2, 1], PrioritySettings::default()).unwrap().n_levels(), 2);
    /// ```
    pub fn n_levels(&self) -> usize {
        self.dims.len()
    }

    /// Level k's Jacobian (row-major, m_k × n) and right-hand side b_k, to fill.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when `k` is not a level.
    ///
    /// ```
    /// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
    /// let mut solver = PrioritySolver::new(3, &[2], PrioritySettings::default()).unwrap();
    /// let (j, b) = solver.level_mut(0).unwrap();
    /// assert_eq!((j.len(), b.len()), (6, 2));
    /// assert!(solver.level_mut(1).is_err());
    /// ```
    pub fn level_mut(&mut self, k: usize) -> Result<(&mut [f64], &mut [f64])> {
        let levels = self.jac.len();
        match (self.jac.get_mut(k), self.rhs.get_mut(k)) {
            (Some(j), Some(b)) => Ok((j, b)),
            _ => Err(Error::out_of_range(
                "level_mut",
                format!("level {k} does not exist (the solver has {levels})"),
            )),
        }
    }

    /// Loads the levels of `stack` from an evaluated `state`: the Jacobians, and per task the
    /// right-hand side `rhs[task]` (velocity level: `ẋ_d + K e`).
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when the stack's levels are not the solver's or an `rhs` entry has
    /// the wrong length.
    ///
    /// ```
    /// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("planar3r-absolute").unwrap();
    /// let ee = model.frame_id("ee").unwrap();
    /// let tasks = vec![
    ///     Task::new("p", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] }),
    ///     Task::new("q1", TaskKind::Joint { coordinates: vec![0] }),
    /// ];
    /// let stack = Stack::sequential(&model, tasks).unwrap();
    /// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    /// let mut solver = PrioritySolver::new(model.nv(), &stack.level_dims(), PrioritySettings::default()).unwrap();
    /// stack.evaluate(&model, &mut data, &mut state, &[0.3, 1.2, -0.5], None).unwrap();
    /// solver.load_stack(&stack, &state, &[vec![0.1, -0.2], vec![0.5]]).unwrap();
    /// let mut qdot = [0.0; 3];
    /// solver.solve(&mut qdot).unwrap();
    /// let achieved = &solver.reports()[0].achieved; // J1 q̇ = v_d exactly
    /// assert!((achieved[0] - 0.1).abs() < 1e-12 && (achieved[1] + 0.2).abs() < 1e-12);
    /// ```
    pub fn load_stack(
        &mut self,
        stack: &Stack,
        state: &StackState,
        rhs: &[Vec<f64>],
    ) -> Result<()> {
        self.load(stack, state, rhs, false)
    }

    /// Loads the acceleration-level problem: per task `b = ẍ_task − J̇ q̇`, with the drifts of
    /// `state` (evaluated with velocities). Solving then gives q̈ with `J_k q̈ + J̇_k q̇ = ẍ_k`
    /// on every level the priorities allow.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] when `state` was evaluated without velocities; as
    /// [`PrioritySolver::load_stack`] for sizes.
    ///
    /// ```
    /// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// use nullspace::{builtin, Data};
    /// let model = builtin::load("planar3r-absolute").unwrap();
    /// let ee = model.frame_id("ee").unwrap();
    /// let tasks = vec![
    ///     Task::new("p", TaskKind::Position { frame: ee, point: nalgebra::Vector3::zeros(), components: vec![0, 1] }),
    ///     Task::new("q1", TaskKind::Joint { coordinates: vec![0] }),
    /// ];
    /// let stack = Stack::sequential(&model, tasks).unwrap();
    /// let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    /// let mut solver = PrioritySolver::new(model.nv(), &stack.level_dims(), PrioritySettings::default()).unwrap();
    /// let (q, v) = ([0.3, 1.2, -0.5], [0.7, -0.2, 1.1]);
    /// stack.evaluate(&model, &mut data, &mut state, &q, Some(&v)).unwrap();
    /// let xdd = vec![vec![0.5, 0.0], vec![0.0]];
    /// solver.load_stack_acceleration(&stack, &state, &xdd).unwrap();
    /// let mut qdd = [0.0; 3];
    /// solver.solve(&mut qdd).unwrap();
    /// let achieved = &solver.reports()[0].achieved; // J q̈ = ẍ − J̇q̇
    /// assert!((achieved[0] + state.drifts[0][0] - 0.5).abs() < 1e-12);
    /// ```
    pub fn load_stack_acceleration(
        &mut self,
        stack: &Stack,
        state: &StackState,
        acceleration: &[Vec<f64>],
    ) -> Result<()> {
        if !state.has_drift() {
            return Err(Error::InvalidArgument {
                what: "acceleration-level solve".into(),
                message: "the stack state has no drifts: evaluate it with velocities".into(),
            });
        }
        self.load(stack, state, acceleration, true)
    }

    fn load(
        &mut self,
        stack: &Stack,
        state: &StackState,
        rhs: &[Vec<f64>],
        subtract_drift: bool,
    ) -> Result<()> {
        let n = self.n;
        // the level sizes, compared without allocating (this is the CLIK hot path)
        let same_dims = stack.levels().len() == self.dims.len()
            && stack.levels().iter().zip(&self.dims).all(|(level, &d)| {
                level
                    .iter()
                    .map(|&t| stack.tasks().get(t).map_or(0, |task| task.dim()))
                    .sum::<usize>()
                    == d
            });
        if !same_dims || stack.nv() != n {
            return Err(Error::workspace_mismatch(
                "priority solver",
                "was built for other level sizes than this stack's",
            ));
        }
        if rhs.len() != stack.tasks().len() {
            return Err(Error::Dimension {
                what: "right-hand sides (one per task)".into(),
                expected: stack.tasks().len(),
                got: rhs.len(),
            });
        }
        for (k, level) in stack.levels().iter().enumerate() {
            let mut row = 0;
            for &t in level {
                let jt = &state.jacobians[t];
                let m = jt.nrows();
                if rhs[t].len() != m {
                    return Err(Error::Dimension {
                        what: format!("right-hand side of task '{}'", stack.tasks()[t].name),
                        expected: m,
                        got: rhs[t].len(),
                    });
                }
                for i in 0..m {
                    for c in 0..n {
                        self.jac[k][(row + i) * n + c] = jt[(i, c)];
                    }
                    self.rhs[k][row + i] = rhs[t][i]
                        - if subtract_drift {
                            state.drifts[t][i]
                        } else {
                            0.0
                        };
                }
                row += m;
            }
        }
        Ok(())
    }

    /// The reports of the last solve, one per level (example at [`LevelReport`]).
    pub fn reports(&self) -> &[LevelReport] {
        &self.reports
    }

    /// The null-space projector `P = I − WᵀW` left by the levels above the last one, the one
    /// the last level worked in (n×n row-major; in the weighted variables z = W^{1/2} q̇ when
    /// weights are set). Does not allocate.
    ///
    /// ```
    /// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
    /// // level 1: q̇1 = 1; level 2: q̇1 + q̇2 = 0, in the null space of level 1
    /// let mut solver = PrioritySolver::new(3, &[1, 1], PrioritySettings::default()).unwrap();
    /// let (j, b) = solver.level_mut(0).unwrap();
    /// j.copy_from_slice(&[1.0, 0.0, 0.0]);
    /// b[0] = 1.0;
    /// let (j, b) = solver.level_mut(1).unwrap();
    /// j.copy_from_slice(&[1.0, 1.0, 0.0]);
    /// b[0] = 0.0;
    /// let mut qdot = [0.0; 3];
    /// solver.solve(&mut qdot).unwrap();
    /// // what level 2 worked in: the complement of level 1's row (1, 0, 0)
    /// let p = solver.projector();
    /// assert!(p.iter().zip([0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).all(|(a, b)| (a - b).abs() < 1e-15));
    /// ```
    pub fn projector(&mut self) -> &[f64] {
        let n = self.n;
        for i in 0..n {
            for j in 0..n {
                let d: f64 = (0..self.used)
                    .map(|k| self.w[k * n + i] * self.w[k * n + j])
                    .sum();
                self.projector[i * n + j] = if i == j { 1.0 - d } else { -d };
            }
        }
        &self.projector
    }

    /// Solves for `out` (length n). Errors only for a wrong length or non-finite inputs;
    /// singular levels are outcomes, visible in [`PrioritySolver::reports`].
    ///
    /// The recursion of the [module docs](self):
    /// `q̇_k = q̇_{k−1} + (J_k P_{k−1})^# (b_k − J_k q̇_{k−1})`, `P_k = P_{k−1} − (J_k P_{k−1})⁺ (J_k P_{k−1})`.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when `out` is not of length n, [`Error::NonFinite`] for a
    /// non-finite J or b.
    ///
    /// ```
    /// use nullspace::redundancy::{PrioritySettings, PrioritySolver};
    /// // level 1: q̇1 = 1; level 2: q̇1 + q̇2 = 0, in the null space of level 1
    /// let mut solver = PrioritySolver::new(3, &[1, 1], PrioritySettings::default()).unwrap();
    /// let (j, b) = solver.level_mut(0).unwrap();
    /// j.copy_from_slice(&[1.0, 0.0, 0.0]);
    /// b[0] = 1.0;
    /// let (j, b) = solver.level_mut(1).unwrap();
    /// j.copy_from_slice(&[1.0, 1.0, 0.0]);
    /// b[0] = 0.0;
    /// let mut qdot = [0.0; 3];
    /// solver.solve(&mut qdot).unwrap();
    /// assert_eq!(qdot, [1.0, -1.0, 0.0]);
    /// // a singular level is no error: a zero row has rank 0 and contributes nothing
    /// solver.level_mut(1).unwrap().0.fill(0.0);
    /// solver.solve(&mut qdot).unwrap();
    /// assert_eq!((qdot, solver.reports()[1].rank), ([1.0, 0.0, 0.0], 0));
    /// ```
    pub fn solve(&mut self, out: &mut [f64]) -> Result<()> {
        let n = self.n;
        if out.len() != n {
            return Err(Error::Dimension {
                what: "solution".into(),
                expected: n,
                got: out.len(),
            });
        }
        for k in 0..self.dims.len() {
            if self.jac[k]
                .iter()
                .chain(&self.rhs[k])
                .any(|x| !x.is_finite())
            {
                crate::error::check_finite(&format!("level {} Jacobian", k + 1), &self.jac[k])?;
                crate::error::check_finite(
                    &format!("level {} right-hand side", k + 1),
                    &self.rhs[k],
                )?;
            }
        }
        self.z.iter_mut().for_each(|x| *x = 0.0);
        self.used = 0;
        let last = self.dims.len() - 1;
        for k in 0..self.dims.len() {
            self.solve_level(k, k == last);
        }
        for ((o, z), s) in out.iter_mut().zip(&self.z).zip(&self.scale) {
            *o = s * z;
        }
        // achieved task values and residuals, in the original variables
        for ((rep, jac), rhs) in self.reports.iter_mut().zip(&self.jac).zip(&self.rhs) {
            for (((row, b), ach), res) in jac
                .chunks_exact(n)
                .zip(rhs)
                .zip(rep.achieved.iter_mut())
                .zip(rep.residual.iter_mut())
            {
                let a = dot(row, out);
                *ach = a;
                *res = b - a;
            }
        }
        Ok(())
    }

    fn set_report(
        &mut self,
        k: usize,
        rank: usize,
        sigma_min: f64,
        damping: f64,
        factorization: Factorization,
    ) {
        let rep = &mut self.reports[k];
        rep.rank = rank;
        rep.sigma_min = sigma_min;
        rep.damping = damping;
        rep.factorization = factorization;
    }

    fn solve_level(&mut self, k: usize, last: bool) {
        let n = self.n;
        let m = self.dims[k];
        let free = n - self.used;
        // J_w = J W^{-1/2}; r = b − J_w z
        if self.weighted {
            let jk = &self.jac[k][..m * n];
            let jw = &mut self.jw[..m * n];
            for (dst, src) in jw.chunks_exact_mut(n).zip(jk.chunks_exact(n)) {
                for ((d, s), w) in dst.iter_mut().zip(src).zip(&self.scale) {
                    *d = s * w;
                }
            }
        }
        // unweighted, J_w is J itself: read in place, no copy
        let jw = if self.weighted {
            &self.jw[..m * n]
        } else {
            &self.jac[k][..m * n]
        };
        for ((r, row), b) in self.r[..m]
            .iter_mut()
            .zip(jw.chunks_exact(n))
            .zip(&self.rhs[k])
        {
            *r = b - dot(row, &self.z);
        }
        if free == 0 {
            self.set_report(k, 0, 0.0, 0.0, Factorization::Svd);
            return;
        }
        // J̄ = J_w P = J_w − (J_w Wᵀ) W
        let jbar = &mut self.jbar[..m * n];
        jbar.copy_from_slice(jw);
        if self.used > 0 {
            let w = &self.w[..self.used * n];
            for (jrow, barrow) in jw.chunks_exact(n).zip(jbar.chunks_exact_mut(n)) {
                for wrow in w.chunks_exact(n) {
                    let c = dot(jrow, wrow);
                    for (b, wv) in barrow.iter_mut().zip(wrow) {
                        *b -= c * wv;
                    }
                }
            }
        }
        if m <= free {
            if !self.try_cholesky(k, last) {
                self.svd_rows(k, last);
            }
        } else {
            self.svd_in_null_space(k, last);
        }
        for (z, d) in self.z.iter_mut().zip(&self.dz) {
            *z += d;
        }
    }

    /// The certified fast path; false when the level must go through the SVD. Fills dz (n)
    /// and, unless last, appends the rows L⁻¹ J̄ to W.
    fn try_cholesky(&mut self, k: usize, last: bool) -> bool {
        let (n, m) = (self.n, self.dims[k]);
        let jbar = &self.jbar[..m * n];
        let g = &mut self.gram[..m * m];
        let mut trace = 0.0;
        for i in 0..m {
            let ji = &jbar[i * n..(i + 1) * n];
            for j in 0..=i {
                let d = dot(ji, &jbar[j * n..(j + 1) * n]);
                g[i * m + j] = d;
                g[j * m + i] = d;
            }
            trace += g[i * m + i];
        }
        if !(trace > 0.0) || !cholesky_in_place(g, m) {
            return false;
        }
        // tr(G⁻¹) = ‖L⁻¹‖²_F
        let linv = &mut self.linv[..m * m];
        let tr_inv = cholesky_inverse_trace(g, m, linv);
        let lower_sigma2 = 1.0 / tr_inv;
        let ratio = self.settings.fast_path_ratio;
        let mut needed = ratio * ratio * trace;
        if self.settings.method == Method::Damped {
            needed = needed.max(self.settings.damping_threshold * self.settings.damping_threshold);
        }
        if !(lower_sigma2 >= needed)
            || lower_sigma2 <= self.settings.rank_tolerance * self.settings.rank_tolerance
        {
            return false;
        }
        // dz = J̄ᵀ G⁻¹ r
        let y = &mut self.y[..m];
        y.copy_from_slice(&self.r[..m]);
        forward_substitute(g, m, y);
        backward_substitute(g, m, y);
        let dz = &mut self.dz[..n];
        dz.iter_mut().for_each(|x| *x = 0.0);
        for (row, yi) in jbar.chunks_exact(n).zip(y.iter()) {
            for (d, v) in dz.iter_mut().zip(row) {
                *d += v * yi;
            }
        }
        if !last {
            // new orthonormal rows W_k = L⁻¹ J̄
            let start = self.used * n;
            let wnew = &mut self.w[start..start + m * n];
            for i in 0..m {
                let dst = &mut wnew[i * n..(i + 1) * n];
                dst.iter_mut().for_each(|x| *x = 0.0);
                for l in 0..=i {
                    let f = linv[i * m + l];
                    for (d, v) in dst.iter_mut().zip(&jbar[l * n..(l + 1) * n]) {
                        *d += f * v;
                    }
                }
            }
            self.used += m;
        }
        if let Some(chol) = self.chol.get_mut(k) {
            for (i, row) in chol.chunks_exact_mut(m).enumerate() {
                for (j, x) in row.iter_mut().enumerate() {
                    *x = if j <= i { g[i * m + j] } else { 0.0 };
                }
            }
        }
        self.set_report(k, m, lower_sigma2.sqrt(), 0.0, Factorization::Cholesky);
        true
    }

    /// Makes [`LevelReport::sigma_min`] exact on the levels the last [`solve`](Self::solve)
    /// took through the Cholesky fast path (where it reports a certified lower bound): the
    /// Jacobi SVD of the stored m×m factor L, whose singular values are those of J_k P_{k−1}.
    /// Does not allocate; costs about a microsecond per 3-row level, so it is kept out of
    /// `solve`.
    ///
    /// ```
    /// use nullspace::redundancy::{Factorization, PrioritySettings, PrioritySolver};
    /// let mut solver = PrioritySolver::new(3, &[2], PrioritySettings::default()).unwrap();
    /// let (j, b) = solver.level_mut(0).unwrap();
    /// j.copy_from_slice(&[3.0, 0.0, 0.0, 3.0, 1.0, 0.0]); // σ = (3.85, 0.78)
    /// b.copy_from_slice(&[1.0, 0.0]);
    /// let mut qdot = [0.0; 3];
    /// solver.solve(&mut qdot).unwrap();
    /// let bound = solver.reports()[0].sigma_min;
    /// assert_eq!(solver.reports()[0].factorization, Factorization::Cholesky);
    /// solver.refine_sigma_min();
    /// let exact = solver.reports()[0].sigma_min;
    /// // σ² are the eigenvalues of J Jᵀ = [[9, 9], [9, 10]]
    /// assert!((exact * exact - (19.0 - 325f64.sqrt()) / 2.0).abs() < 1e-12);
    /// assert!(bound <= exact && exact <= 2f64.sqrt() * bound);
    /// ```
    pub fn refine_sigma_min(&mut self) {
        for (k, rep) in self.reports.iter_mut().enumerate() {
            let m = rep.dim;
            if rep.factorization != Factorization::Cholesky || rep.rank != m {
                continue;
            }
            let (Some(l), Some(a)) = (self.chol.get(k), self.a.get_mut(..m * m)) else {
                continue;
            };
            a.copy_from_slice(l);
            jacobi_svd_rows(a, m, m, &mut self.u[..m * m], &mut self.sigma[..m]);
            let sorted = &mut self.sigma_sorted[..m];
            sorted.copy_from_slice(&self.sigma[..m]);
            sorted.sort_unstable_by(|x, y| y.total_cmp(x));
            rep.sigma_min = level_sigma_min(sorted, m, m);
        }
    }

    /// SVD of J̄ by Jacobi rotations of its m rows (m ≤ free).
    fn svd_rows(&mut self, k: usize, last: bool) {
        let (n, m) = (self.n, self.dims[k]);
        let a = &mut self.a[..m * n];
        a.copy_from_slice(&self.jbar[..m * n]);
        jacobi_svd_rows(a, m, n, &mut self.u[..m * m], &mut self.sigma[..m]);
        let sorted = &mut self.sigma_sorted[..m];
        sorted.copy_from_slice(&self.sigma[..m]);
        sorted.sort_unstable_by(|x, y| y.total_cmp(x));
        let sigma_min = level_sigma_min(sorted, m, n - self.used);
        let lambda2 = damping2(&self.settings, sigma_min);
        let tol = self.settings.rank_tolerance;
        let dz = &mut self.dz[..n];
        dz.iter_mut().for_each(|x| *x = 0.0);
        let mut rank = 0;
        for i in 0..m {
            let s = self.sigma[i];
            if s <= tol {
                continue;
            }
            rank += 1;
            // J̄⁺ r = Σ vᵢ σᵢ/(σᵢ² + λ²) uᵢᵀ r, with row i of a = σᵢ vᵢᵀ
            let ur: f64 = (0..m).map(|l| self.u[l * m + i] * self.r[l]).sum();
            let f = ur / (s * s + lambda2);
            let row = &a[i * n..(i + 1) * n];
            for (d, v) in dz.iter_mut().zip(row) {
                *d += v * f;
            }
            if !last {
                let start = self.used * n;
                for (d, v) in self.w[start..start + n].iter_mut().zip(row) {
                    *d = v / s;
                }
                self.used += 1;
            }
        }
        self.set_report(k, rank, sigma_min, lambda2.sqrt(), Factorization::Svd);
    }

    /// A level with more rows than freedom left: work in a basis Z of the null space of W,
    /// A = J_w Z (m × free), Jacobi rotations of the rows of Aᵀ.
    fn svd_in_null_space(&mut self, k: usize, last: bool) {
        let (n, m) = (self.n, self.dims[k]);
        let free = n - self.used;
        // Z (n × free, stride free): the last columns of Q in Wᵀ = Q R
        null_space_of_rows(
            &self.w[..self.used * n],
            self.used,
            n,
            &mut self.work,
            &mut self.vnorm,
            &mut self.basis,
        );
        let z = &self.basis[..n * free];
        // Bᵀ = A = J_w Z; rows of B (free rows of length m)
        let b = &mut self.a[..free * m];
        let jw = if self.weighted {
            &self.jw[..m * n]
        } else {
            &self.jac[k][..m * n]
        };
        for j in 0..free {
            for i in 0..m {
                b[j * m + i] = (0..n).map(|l| jw[i * n + l] * z[l * free + j]).sum();
            }
        }
        jacobi_svd_rows(
            b,
            free,
            m,
            &mut self.u[..free * free],
            &mut self.sigma[..free],
        );
        let sorted = &mut self.sigma_sorted[..free];
        sorted.copy_from_slice(&self.sigma[..free]);
        sorted.sort_unstable_by(|x, y| y.total_cmp(x));
        let sigma_min = level_sigma_min(sorted, m, free);
        let lambda2 = damping2(&self.settings, sigma_min);
        let tol = self.settings.rank_tolerance;
        let dz = &mut self.dz[..n];
        dz.iter_mut().for_each(|x| *x = 0.0);
        let mut rank = 0;
        for i in 0..free {
            let s = self.sigma[i];
            if s <= tol {
                continue;
            }
            rank += 1;
            // the right singular vector of A is column i of U_B; in joint space x = Z U_B[:, i]
            let f = (0..m).map(|l| b[i * m + l] * self.r[l]).sum::<f64>() / (s * s + lambda2);
            let start = self.used * n;
            for c in 0..n {
                let x: f64 = (0..free)
                    .map(|j| z[c * free + j] * self.u[j * free + i])
                    .sum();
                dz[c] += x * f;
                if !last {
                    self.w[start + c] = x;
                }
            }
            if !last {
                self.used += 1;
            }
        }
        self.set_report(k, rank, sigma_min, lambda2.sqrt(), Factorization::Svd);
    }
}

/// λ² of the variable damping law for a level with smallest singular value `sigma_min`.
fn damping2(settings: &PrioritySettings, sigma_min: f64) -> f64 {
    match settings.method {
        Method::Exact => 0.0,
        Method::Damped => {
            let eps = settings.damping_threshold;
            if sigma_min >= eps {
                0.0
            } else {
                (1.0 - (sigma_min / eps).powi(2)) * settings.max_damping.powi(2)
            }
        }
    }
}

/// Dot product with four accumulators (independent chains for the out-of-order core).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut tail = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        tail += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// For `rows` (r orthonormal rows of length n, row-major), writes into `null` (n × (n − r),
/// row-major with stride n − r) an orthonormal basis of their orthogonal complement: the last
/// n − r columns of Q in the Householder QR `Wᵀ = Q R`. `work` (n×r) holds the reflectors.
pub(crate) fn null_space_of_rows(
    rows: &[f64],
    r: usize,
    n: usize,
    work: &mut [f64],
    vnorm2: &mut [f64],
    null: &mut [f64],
) {
    let t = &mut work[..n * r];
    for j in 0..n {
        for i in 0..r {
            t[j * r + i] = rows[i * n + j];
        }
    }
    // reflectors H_k = I − 2 v vᵀ / vᵀv, v in column k, rows k..n
    for k in 0..r {
        let norm: f64 = (k..n)
            .map(|j| t[j * r + k] * t[j * r + k])
            .sum::<f64>()
            .sqrt();
        let x0 = t[k * r + k];
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        t[k * r + k] = x0 - alpha;
        let vv: f64 = (k..n).map(|j| t[j * r + k] * t[j * r + k]).sum();
        vnorm2[k] = vv;
        if vv > 0.0 {
            for c in k + 1..r {
                let d: f64 = (k..n).map(|j| t[j * r + k] * t[j * r + c]).sum::<f64>() * 2.0 / vv;
                for j in k..n {
                    t[j * r + c] -= d * t[j * r + k];
                }
            }
        }
    }
    let cols = n - r;
    for j in 0..n {
        for c in 0..cols {
            null[j * cols + c] = if j == r + c { 1.0 } else { 0.0 };
        }
    }
    // N = H_0 H_1 … H_{r−1} [0; I]
    for k in (0..r).rev() {
        let vv = vnorm2[k];
        if vv == 0.0 {
            continue;
        }
        for c in 0..cols {
            let d: f64 = (k..n)
                .map(|j| t[j * r + k] * null[j * cols + c])
                .sum::<f64>()
                * 2.0
                / vv;
            for j in k..n {
                null[j * cols + c] -= d * t[j * r + k];
            }
        }
    }
}
