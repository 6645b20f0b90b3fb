//! A lexicographic hierarchical quadratic program (HQP): equality and inequality tasks in
//! priority levels, under a hard joint box.
//!
//! Levels k = 1…K hold rows `lo_i ≤ a_i q̇ ≤ hi_i` (an equality row has `lo_i = hi_i = b_i`;
//! either side of an inequality may be ±∞), and an optional box `q̇_min ≤ q̇ ≤ q̇_max` sits above
//! every level. The slack of a row is its distance to its interval,
//! `w_i(q̇) = a_i q̇ − clamp(a_i q̇, lo_i, hi_i)`, and level k solves
//!
//! ```text
//! minimise  ½ ‖w_k‖²                        over q̇ (and the slacks w_k)
//! subject to  q̇_min ≤ q̇ ≤ q̇_max
//!             lo_i ≤ a_i q̇ − w_i ≤ hi_i       (the rows of level k, w_i = a_i q̇ − b_i for equalities)
//!             a_i q̇ = a_i q̇*_j               (rows of a level j < k that are equalities, or
//!                                             inequalities that level j could not satisfy)
//!             lo_i ≤ a_i q̇ ≤ hi_i             (inequalities a level j < k satisfied)
//! ```
//!
//! then a last problem `minimise ½ ‖q̇‖²` under everything frozen (the minimum-norm solution in
//! the freedom the levels left). Since ½‖w‖² is strictly convex in w, the optimal slack of a
//! level is unique, so freezing each row at `a_i q̇*` (rows with nonzero slack) or at its
//! interval (rows with zero slack, to 1e-9 relative) keeps exactly the optimal set of the
//! level: this is the lexicographic order of Kanoun, Lamiraux & Wieber, *Kinematic control of
//! redundant manipulators: generalizing the task-priority framework to inequality task*
//! (IEEE T-RO 2011) and of Escande, Mansard & Wieber, *Hierarchical quadratic programming:
//! fast online humanoid-robot motion generation* (IJRR 2014), and the answer (q̇ of the last
//! problem, the slack of every level) is unique.
//!
//! # The solver
//!
//! Each problem is solved by a dense **primal active-set** method in q̇ alone (Nocedal &
//! Wright, *Numerical Optimization*, 2nd ed., Algorithm 16.3, null-space form of §16.2 and
//! §16.5). A primal method because (1) the Hessian of a level is singular (only the slacks
//! and the equality rows enter the objective, rank-deficient levels are common), which the
//! dual method of Goldfarb & Idnani (1983) cannot take without a regularisation that would
//! change the answer; (2) a feasible start is free: q̇ = the previous level's optimum (or the
//! box-clamped previous answer for level 1); (3) the previous call's working set is a valid
//! warm start whenever its constraints are active at that start.
//!
//! **The slacks are eliminated.** In z = (q̇, w_k) a soft row `lo ≤ a q̇ − w ≤ hi` outside
//! the working set has its slack driven to 0 by the first step (w enters nothing else), and
//! inside it `a q̇ − w = bound` makes w = a q̇ − bound: so a soft row is either a hard
//! constraint `lo ≤ a q̇ ≤ hi` (w = 0) or an objective row `a q̇ ≈ bound` (its slack is the
//! residual), and its multiplier in the second state is −w. The method runs in the n
//! joint velocities with objective `½‖M q̇ − d‖²`, M the level's equality rows and its soft
//! rows in the objective:
//!
//! - the working set W (box, frozen rows of the levels above, none of the soft rows) is kept
//!   as `W = L Y` with Y orthonormal, Z an orthonormal basis of its null space, and the
//!   Cholesky factor R of the reduced Hessian `Z MᵀM Zᵀ + μ I`, μ = `rank_tolerance`
//!   · ‖M_k‖²_F; the step is `p = −Zᵀ (RᵀR)⁻¹ Z ∇f`, with no step along pivots R_ii² < 2μ
//!   (flat directions);
//! - a step cut by a hard constraint adds it to W; cut by a soft row, the row enters the
//!   objective at the bound it reached;
//! - at a minimiser on W (reduced gradient at rounding level, or a step below 10⁻¹³), the
//!   multipliers `Lᵀ λ = Y ∇f` and the soft rows' −w are checked; the most wrong-signed
//!   (normalised) leaves W or the objective; when none is, the KKT conditions of the convex
//!   level hold and it is optimal.
//!
//! Every change to W or M updates the factors in O(n²) by Givens rotations and rank-one
//! Cholesky updates instead of recomputing them (`hqp_factor.rs`, after Gill & Murray,
//! *Numerically stable methods for quadratic programming*, Math. Prog. 1978); an iteration
//! costs O(n² + rows · n). μ > 0 keeps R defined when the level's Hessian is singular;
//! curvature below μ counts as flat (the role the rank tolerance of a truncated SVD plays);
//! repeated steps remove the O(μ/λ) error of a damped step elsewhere, so μ changes the
//! iterates, not the optimum. The final problem has M = I (R is not needed: p = −ZᵀZ q̇).
//! Iterations are capped at [`HqpSolver::max_iterations`] (default `5 (2n + rows) + 20`)
//! per problem (status [`HqpStatus::IterationLimit`]).
//!
//! # Warm start
//!
//! With [`HqpSolver::warm_start`] on (the default), a solve of a problem with the same level
//! sizes as the previous one starts level 1 at the previous q̇ clamped into the box and every
//! level with the previous call's final working set restricted to the constraints active at
//! the start point. The problem solved is the same, so the answer is the same up to rounding
//! (the tests check 1e-9); only the iteration counts change.
//!
//! # Speed
//!
//! [`HqpSolver::new`] sizes every buffer for n joints and `max_rows` rows over all levels;
//! loading levels and [`HqpSolver::solve`] never allocate.
//!
//! # Examples
//!
//! ```
//! use nullspace::redundancy::hqp::{HqpSolver, HqpStatus};
//! // level 1: q̇1 + q̇2 = 3 with |q̇_i| ≤ 1 (cannot be met: least slack 1);
//! // level 2: q̇1 − q̇2 ≥ 0.5 (met inside what level 1 left? level 1 pins q̇ = (1, 1))
//! let mut hqp = HqpSolver::new(2, 2, 2).unwrap();
//! hqp.set_bounds(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
//! hqp.push_equality_level(&[1.0, 1.0], &[3.0]).unwrap();
//! hqp.push_level(&[1.0, -1.0], &[0.5], &[f64::INFINITY]).unwrap();
//! let qdot = hqp.solve().unwrap().to_vec();
//! assert!((qdot[0] - 1.0).abs() < 1e-12 && (qdot[1] - 1.0).abs() < 1e-12);
//! let r = hqp.reports();
//! assert_eq!(r[0].status, HqpStatus::Infeasible);
//! assert!((r[0].slack_norm - 1.0).abs() < 1e-12);
//! assert!((r[1].slack_norm - 0.5).abs() < 1e-12);
//! ```

use super::hqp_factor::{NullSpaceFactor, dot};
use crate::error::{check_finite, check_length};
use crate::{Error, Result};

/// How a level (or the final regularisation) ended.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::hqp::HqpStatus;
/// assert_eq!(HqpStatus::Infeasible.as_str(), "infeasible");
/// assert_eq!(HqpStatus::default(), HqpStatus::Optimal);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HqpStatus {
    /// Optimal with zero slack (to 1e-9 relative): every row of the level is met.
    #[default]
    Optimal,
    /// Optimal with a nonzero slack: the level cannot be met under the box and the levels
    /// above; the answer has the least slack ‖w_k‖.
    Infeasible,
    /// The active-set loop stopped at its iteration cap: the point is feasible for the
    /// constraints above but its slack may not be the least one.
    IterationLimit,
}

impl HqpStatus {
    /// `optimal`, `infeasible` or `iteration_limit`.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::hqp::HqpStatus::IterationLimit.as_str(), "iteration_limit");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            HqpStatus::Optimal => "optimal",
            HqpStatus::Infeasible => "infeasible",
            HqpStatus::IterationLimit => "iteration_limit",
        }
    }
}

/// What one level (or the final regularisation) achieved in the last [`HqpSolver::solve`].
///
/// # Examples
///
/// ```
/// let r = nullspace::redundancy::hqp::HqpLevelReport::default();
/// assert_eq!((r.rows, r.slack_norm, r.active, r.iterations), (0, 0.0, 0, 0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HqpLevelReport {
    /// Rows of the level (n for the regularisation).
    pub rows: usize,
    /// ‖w_k‖ at the answer: `√Σ_i (a_i q̇ − clamp(a_i q̇, lo_i, hi_i))²` (0 for the
    /// regularisation).
    pub slack_norm: f64,
    /// Inequality constraints (box, inequality rows of this level and of the levels above)
    /// in the final working set of this level.
    pub active: usize,
    /// Active-set iterations.
    pub iterations: usize,
    /// How the level ended.
    pub status: HqpStatus,
}

/// Where a row (or a joint of the box) ended, from the final q̇.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::hqp::RowState;
/// assert_eq!(RowState::AtUpper.as_str(), "upper");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RowState {
    /// Strictly inside its interval.
    #[default]
    Inactive,
    /// An equality row (met or not: see the level's slack).
    Equality,
    /// At its lower bound (to 1e-9 relative).
    AtLower,
    /// At its upper bound.
    AtUpper,
    /// Below its lower bound (the level could not meet it).
    BelowLower,
    /// Above its upper bound.
    AboveUpper,
}

impl RowState {
    /// `inactive`, `equality`, `lower`, `upper`, `below`, `above`.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::hqp::RowState::BelowLower.as_str(), "below");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            RowState::Inactive => "inactive",
            RowState::Equality => "equality",
            RowState::AtLower => "lower",
            RowState::AtUpper => "upper",
            RowState::BelowLower => "below",
            RowState::AboveUpper => "above",
        }
    }
}

/// The role of a row in the problem being solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// A row of a level below the current one.
    Ignored,
    /// Frozen at `a_i q̇ = target_i`.
    FrozenEq,
    /// Frozen inside `[lo_i, hi_i]`.
    FrozenIneq,
    /// An equality row of the current level: an objective row.
    Objective,
    /// An inequality row of the current level: a hard constraint while `side` is OUT, an
    /// objective row with its target at the bound `side` (LOWER or UPPER) otherwise.
    Soft,
}

/// Working-set side of a constraint (for a soft row: OUT = hard, LOWER/UPPER = objective at
/// that bound).
const OUT: i8 = 0;
const LOWER: i8 = -1;
const UPPER: i8 = 1;
const EQUAL: i8 = 2;

/// A row counts as satisfied (zero slack) below this, relative to `1 + |a_i q̇|`.
const SLACK_TOL: f64 = 1e-9;
/// Ratio test: rows with |r·p| ≤ this · ‖r‖ ‖p‖ do not block.
const BLOCK_TOL: f64 = 1e-11;
/// The reduced gradient counts as zero below this · ‖M‖_F ‖M q̇ − d‖ (rounding of Mᵀ r).
const STATIONARY_TOL: f64 = 1e-14;

/// Buffers of one solve: vectors of n, the factors (n×n each), flags per row.
#[derive(Debug, Clone)]
struct Workspace {
    x: Vec<f64>,
    p: Vec<f64>,
    g: Vec<f64>,
    row: Vec<f64>,
    lam: Vec<f64>,
    wlist: Vec<usize>,
    side: Vec<i8>,
    role: Vec<Role>,
    target: Vec<f64>,
    /// ‖a_i‖ of every row (set by each solve).
    norms: Vec<f64>,
    /// `a_i q̇` of the rows of the levels so far, updated along each step.
    vals: Vec<f64>,
    /// `a_i p` along the current step.
    aps: Vec<f64>,
    /// Rows of the levels so far (the others are ignored).
    active_rows: usize,
    reg: bool,
    factor: NullSpaceFactor,
}

impl Workspace {
    fn new(n: usize, max_rows: usize) -> Self {
        Workspace {
            x: vec![0.0; n],
            p: vec![0.0; n],
            g: vec![0.0; n],
            row: vec![0.0; n],
            lam: vec![0.0; n],
            wlist: vec![0; n],
            side: vec![OUT; max_rows + n],
            role: vec![Role::Ignored; max_rows],
            target: vec![0.0; max_rows],
            norms: vec![0.0; max_rows],
            vals: vec![0.0; max_rows],
            aps: vec![0.0; max_rows],
            active_rows: 0,
            reg: false,
            factor: NullSpaceFactor::new(n),
        }
    }
}

/// The hierarchical QP solver with every buffer sized once (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::hqp::HqpSolver;
/// // level 1: x + y + z = 1; level 2: z ≤ −1 (met); the rest minimum norm
/// let mut hqp = HqpSolver::new(3, 2, 2).unwrap();
/// hqp.push_equality_level(&[1.0, 1.0, 1.0], &[1.0]).unwrap();
/// hqp.push_level(&[0.0, 0.0, 1.0], &[f64::NEG_INFINITY], &[-1.0]).unwrap();
/// let q = hqp.solve().unwrap().to_vec();
/// assert!((q[0] - 1.0).abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12 && (q[2] + 1.0).abs() < 1e-12);
/// assert!(hqp.reports().iter().all(|r| r.slack_norm < 1e-12));
/// ```
#[derive(Debug, Clone)]
pub struct HqpSolver {
    n: usize,
    max_rows: usize,
    max_levels: usize,
    /// Regularisation of the reduced Hessian, relative: `μ = rank_tolerance · ‖M_k‖²_F` (all
    /// rows of level k). Directions of the level's objective with curvature ≪ μ count as
    /// flat; μ changes the iterates, never the optimum (see the [module docs](self)).
    /// Default 1e-12.
    pub rank_tolerance: f64,
    /// Cap on the active-set iterations of each problem (a level or the final one); `None`
    /// (the default): `5 (2n + rows) + 20`. A problem that hits it reports
    /// [`HqpStatus::IterationLimit`].
    pub max_iterations: Option<usize>,
    /// Start from the previous call's answer and working sets when the level sizes match.
    pub warm_start: bool,
    jac: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    level_end: Vec<usize>,
    levels: usize,
    rows: usize,
    box_lo: Vec<f64>,
    box_hi: Vec<f64>,
    qdot: Vec<f64>,
    reports: Vec<HqpLevelReport>,
    regularisation: HqpLevelReport,
    states: Vec<RowState>,
    box_states: Vec<RowState>,
    warm_side: Vec<i8>,
    warm_end: Vec<usize>,
    warm_levels: usize,
    warm_valid: bool,
    ws: Workspace,
}

impl HqpSolver {
    /// A solver for n joints, at most `max_rows` rows over all levels and at most
    /// `max_levels` levels. The box starts unbounded.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when a size is zero.
    ///
    /// ```
    /// use nullspace::redundancy::hqp::HqpSolver;
    /// assert!(HqpSolver::new(7, 30, 3).is_ok());
    /// assert!(HqpSolver::new(0, 30, 3).is_err());
    /// ```
    pub fn new(n: usize, max_rows: usize, max_levels: usize) -> Result<Self> {
        if n == 0 || max_rows == 0 || max_levels == 0 {
            return Err(Error::OutOfRange {
                what: "HqpSolver::new".into(),
                message: format!(
                    "need n ≥ 1, max_rows ≥ 1 and max_levels ≥ 1, got n = {n}, \
                     max_rows = {max_rows}, max_levels = {max_levels}"
                ),
            });
        }
        let constraints = max_rows + n;
        Ok(HqpSolver {
            n,
            max_rows,
            max_levels,
            rank_tolerance: 1e-12,
            max_iterations: None,
            warm_start: true,
            jac: vec![0.0; max_rows * n],
            lo: vec![0.0; max_rows],
            hi: vec![0.0; max_rows],
            level_end: vec![0; max_levels],
            levels: 0,
            rows: 0,
            box_lo: vec![f64::NEG_INFINITY; n],
            box_hi: vec![f64::INFINITY; n],
            qdot: vec![0.0; n],
            reports: vec![HqpLevelReport::default(); max_levels],
            regularisation: HqpLevelReport::default(),
            states: vec![RowState::Inactive; max_rows],
            box_states: vec![RowState::Inactive; n],
            warm_side: vec![OUT; (max_levels + 1) * constraints],
            warm_end: vec![0; max_levels],
            warm_levels: 0,
            warm_valid: false,
            ws: Workspace::new(n, max_rows),
        })
    }

    /// Number of joints.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::hqp::HqpSolver::new(7, 20, 3).unwrap().dof(), 7);
    /// ```
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Sets the hard box `lo ≤ q̇ ≤ hi` above every level (±∞ allowed).
    ///
    /// # Errors
    ///
    /// Wrong lengths, NaN, or `lo_j > hi_j` (named by joint).
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(2, 1, 1).unwrap();
    /// assert!(hqp.set_bounds(&[-1.0, -2.0], &[1.0, 2.0]).is_ok());
    /// assert!(hqp.set_bounds(&[1.0, -2.0], &[-1.0, 2.0]).is_err());
    /// ```
    pub fn set_bounds(&mut self, lo: &[f64], hi: &[f64]) -> Result<()> {
        super::bounds::check_box(self.n, lo, hi)?;
        self.box_lo.copy_from_slice(lo);
        self.box_hi.copy_from_slice(hi);
        Ok(())
    }

    /// Removes the box (every joint unbounded).
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(1, 1, 1).unwrap();
    /// hqp.set_bounds(&[0.0], &[0.5]).unwrap();
    /// hqp.clear_bounds();
    /// hqp.push_equality_level(&[1.0], &[2.0]).unwrap();
    /// assert!((hqp.solve().unwrap()[0] - 2.0).abs() < 1e-12);
    /// ```
    pub fn clear_bounds(&mut self) {
        self.box_lo.iter_mut().for_each(|x| *x = f64::NEG_INFINITY);
        self.box_hi.iter_mut().for_each(|x| *x = f64::INFINITY);
    }

    /// Removes every level (the warm start is kept for a problem of the same sizes).
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(2, 1, 1).unwrap();
    /// hqp.push_equality_level(&[1.0, 0.0], &[1.0]).unwrap();
    /// hqp.clear_levels();
    /// assert_eq!(hqp.levels(), 0);
    /// ```
    pub fn clear_levels(&mut self) {
        self.levels = 0;
        self.rows = 0;
    }

    /// Number of levels loaded.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::hqp::HqpSolver::new(2, 1, 1).unwrap().levels(), 0);
    /// ```
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Forgets the previous call's answer and working sets: the next solve starts cold.
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(1, 1, 1).unwrap();
    /// hqp.push_equality_level(&[1.0], &[1.0]).unwrap();
    /// hqp.solve().unwrap();
    /// hqp.reset_warm_start();
    /// assert!((hqp.solve().unwrap()[0] - 1.0).abs() < 1e-12);
    /// ```
    pub fn reset_warm_start(&mut self) {
        self.warm_valid = false;
    }

    /// Appends a level of lower priority with rows `lo_i ≤ a_i q̇ ≤ hi_i`: `jacobian` is m×n
    /// row-major, `lo` and `hi` have m entries (±∞ allowed; `lo_i = hi_i` is an equality row).
    ///
    /// # Errors
    ///
    /// Too many levels or rows, wrong lengths, a non-finite Jacobian, NaN bounds,
    /// `lo_i > hi_i`, or an equality at ±∞.
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(2, 2, 2).unwrap();
    /// assert!(hqp.push_level(&[1.0, 0.0], &[0.0], &[f64::INFINITY]).is_ok());
    /// assert!(hqp.push_level(&[1.0, 0.0], &[1.0], &[0.0]).is_err()); // lo > hi
    /// ```
    pub fn push_level(&mut self, jacobian: &[f64], lo: &[f64], hi: &[f64]) -> Result<()> {
        let m = lo.len();
        let level = self.levels + 1;
        if self.levels >= self.max_levels || m == 0 || self.rows + m > self.max_rows {
            return Err(Error::WorkspaceMismatch {
                what: format!("level {level}"),
                message: format!(
                    "{m} rows on top of {} (capacity {} rows, {} levels, {} loaded)",
                    self.rows, self.max_rows, self.max_levels, self.levels
                ),
            });
        }
        // the names are formatted only on error: loading a level never allocates
        if hi.len() != m {
            check_length(&format!("level {level} upper bounds"), m, hi.len())?;
        }
        if jacobian.len() != m * self.n || jacobian.iter().any(|x| !x.is_finite()) {
            check_length(
                &format!("level {level} Jacobian"),
                m * self.n,
                jacobian.len(),
            )?;
            check_finite(&format!("level {level} Jacobian"), jacobian)?;
        }
        for i in 0..m {
            let (l, h) = (lo[i], hi[i]);
            if l.is_nan() || h.is_nan() || l > h || (l == h && !l.is_finite()) {
                return Err(Error::OutOfRange {
                    what: format!("level {level} row {i}"),
                    message: format!("need lo ≤ hi, finite for an equality, got [{l}, {h}]"),
                });
            }
        }
        let (r0, n) = (self.rows, self.n);
        self.jac[r0 * n..(r0 + m) * n].copy_from_slice(jacobian);
        self.lo[r0..r0 + m].copy_from_slice(lo);
        self.hi[r0..r0 + m].copy_from_slice(hi);
        self.rows += m;
        self.level_end[self.levels] = self.rows;
        self.levels += 1;
        Ok(())
    }

    /// Appends a level of equality rows `J q̇ = b`.
    ///
    /// # Errors
    ///
    /// As [`push_level`](Self::push_level); a non-finite `b`.
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(2, 1, 1).unwrap();
    /// hqp.push_equality_level(&[1.0, 1.0], &[2.0]).unwrap();
    /// let q = hqp.solve().unwrap();
    /// assert!((q[0] - 1.0).abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12);
    /// ```
    pub fn push_equality_level(&mut self, jacobian: &[f64], b: &[f64]) -> Result<()> {
        if b.iter().any(|x| !x.is_finite()) {
            check_finite(&format!("level {} targets", self.levels + 1), b)?;
        }
        self.push_level(jacobian, b, b)
    }

    /// The last answer q̇ (zeros before the first solve).
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::hqp::HqpSolver::new(2, 1, 1).unwrap().qdot(), &[0.0, 0.0]);
    /// ```
    pub fn qdot(&self) -> &[f64] {
        &self.qdot
    }

    /// One report per loaded level, from the last solve.
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(1, 1, 1).unwrap();
    /// hqp.push_equality_level(&[1.0], &[1.0]).unwrap();
    /// hqp.solve().unwrap();
    /// assert_eq!(hqp.reports().len(), 1);
    /// ```
    pub fn reports(&self) -> &[HqpLevelReport] {
        &self.reports[..self.levels]
    }

    /// The report of the final minimum-norm problem (its `slack_norm` is 0).
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(2, 1, 1).unwrap();
    /// hqp.push_equality_level(&[1.0, 0.0], &[1.0]).unwrap();
    /// hqp.solve().unwrap();
    /// assert_eq!(hqp.regularisation().rows, 2);
    /// ```
    pub fn regularisation(&self) -> HqpLevelReport {
        self.regularisation
    }

    /// Where each row (all levels, in order) ended at the answer.
    ///
    /// ```
    /// use nullspace::redundancy::hqp::{HqpSolver, RowState};
    /// let mut hqp = HqpSolver::new(1, 1, 1).unwrap();
    /// hqp.push_level(&[1.0], &[1.0], &[2.0]).unwrap(); // q̇ ≥ 1: minimum norm puts it at 1
    /// hqp.solve().unwrap();
    /// assert_eq!(hqp.row_states(), &[RowState::AtLower]);
    /// ```
    pub fn row_states(&self) -> &[RowState] {
        &self.states[..self.rows]
    }

    /// Where each joint ended in the box ([`RowState::AtLower`], [`RowState::AtUpper`] or
    /// [`RowState::Inactive`]).
    ///
    /// ```
    /// use nullspace::redundancy::hqp::{HqpSolver, RowState};
    /// let mut hqp = HqpSolver::new(1, 1, 1).unwrap();
    /// hqp.set_bounds(&[-1.0], &[1.0]).unwrap();
    /// hqp.push_equality_level(&[1.0], &[5.0]).unwrap();
    /// hqp.solve().unwrap();
    /// assert_eq!(hqp.box_states(), &[RowState::AtUpper]);
    /// ```
    pub fn box_states(&self) -> &[RowState] {
        &self.box_states
    }

    /// Solves the hierarchy (see the [module docs](self)) and returns q̇. Never allocates.
    ///
    /// # Errors
    ///
    /// [`Error::WorkspaceMismatch`] when no level is loaded.
    ///
    /// ```
    /// let mut hqp = nullspace::redundancy::hqp::HqpSolver::new(1, 1, 1).unwrap();
    /// assert!(hqp.solve().is_err());
    /// ```
    pub fn solve(&mut self) -> Result<&[f64]> {
        if self.levels == 0 {
            return Err(Error::WorkspaceMismatch {
                what: "HqpSolver::solve".into(),
                message: "no level loaded: push a level before solving".into(),
            });
        }
        let warm = self.warm_start
            && self.warm_valid
            && self.warm_levels == self.levels
            && self.warm_end[..self.levels] == self.level_end[..self.levels];
        let n = self.n;
        for j in 0..n {
            let start = if warm { self.qdot[j] } else { 0.0 };
            self.ws.x[j] = start.clamp(self.box_lo[j], self.box_hi[j]);
        }
        self.ws.role[..self.rows]
            .iter_mut()
            .for_each(|r| *r = Role::Ignored);
        for i in 0..self.rows {
            let a = &self.jac[i * n..(i + 1) * n];
            self.ws.norms[i] = dot(a, a).sqrt();
        }
        for k in 0..=self.levels {
            let rep = self.solve_problem(k, warm);
            if k < self.levels {
                self.reports[k] = rep;
                self.freeze_level(k);
            } else {
                self.regularisation = rep;
            }
        }
        for j in 0..n {
            // rounding guard: the ratio test ignores rows nearly orthogonal to the step
            self.qdot[j] = self.ws.x[j].clamp(self.box_lo[j], self.box_hi[j]);
        }
        self.finish_reports();
        self.warm_end[..self.levels].copy_from_slice(&self.level_end[..self.levels]);
        self.warm_levels = self.levels;
        self.warm_valid = true;
        Ok(&self.qdot)
    }

    /// First and one-past-last row of level k.
    fn level_rows(&self, k: usize) -> (usize, usize) {
        let start = if k == 0 {
            0
        } else {
            self.level_end.get(k - 1).copied().unwrap_or(0)
        };
        (start, self.level_end.get(k).copied().unwrap_or(start))
    }

    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let n = self.n;
        dot(&self.jac[i * n..(i + 1) * n], &x[..n])
    }

    /// Sets the roles of problem k (k = levels: the final regularisation).
    fn setup_problem(&mut self, k: usize) {
        self.ws.reg = k == self.levels;
        self.ws.active_rows = self.level_rows(k.min(self.levels.saturating_sub(1))).1;
        for i in 0..self.ws.active_rows {
            self.ws.vals[i] = self.row_dot(i, &self.ws.x);
        }
        if !self.ws.reg {
            let (r0, r1) = self.level_rows(k);
            for i in r0..r1 {
                self.ws.role[i] = if self.lo[i] == self.hi[i] {
                    Role::Objective
                } else {
                    Role::Soft
                };
            }
        }
    }

    /// The constraint row of `id` (rows first, then the box) into ws.row.
    fn fill_constraint_row(&mut self, id: usize) {
        let n = self.n;
        let row = &mut self.ws.row[..n];
        if id < self.rows {
            row.copy_from_slice(&self.jac[id * n..(id + 1) * n]);
        } else {
            row.iter_mut().for_each(|x| *x = 0.0);
            row[id - self.rows] = 1.0;
        }
    }

    /// `r_id · v` for constraint `id`.
    fn constraint_dot(&self, id: usize, v: &[f64]) -> f64 {
        if id < self.rows {
            self.row_dot(id, v)
        } else {
            v[id - self.rows]
        }
    }

    /// Bounds of constraint `id`, or None when it is not a hard constraint of this problem
    /// (a row of a lower level, an objective row, a soft row in the objective).
    fn constraint_bounds(&self, id: usize) -> Option<(f64, f64)> {
        if id < self.rows {
            match self.ws.role[id] {
                Role::FrozenEq => Some((self.ws.target[id], self.ws.target[id])),
                Role::FrozenIneq => Some((self.lo[id], self.hi[id])),
                Role::Soft if self.ws.side[id] == OUT => Some((self.lo[id], self.hi[id])),
                Role::Soft | Role::Ignored | Role::Objective => None,
            }
        } else {
            let j = id - self.rows;
            let (l, h) = (self.box_lo[j], self.box_hi[j]);
            (l.is_finite() || h.is_finite()).then_some((l, h))
        }
    }

    /// Tries to add hard constraint `id` to the working set; false when dependent.
    fn add_working(&mut self, id: usize, side: i8) -> bool {
        self.fill_constraint_row(id);
        let q = self.ws.factor.q;
        if !self.ws.factor.add_constraint(&self.ws.row[..self.n]) {
            return false;
        }
        self.ws.wlist[q] = id;
        self.ws.side[id] = side;
        true
    }

    /// Drops working constraint t.
    fn remove_working(&mut self, t: usize) {
        let q = self.ws.factor.q;
        let id = self.ws.wlist[t];
        self.ws.side[id] = OUT;
        self.ws.wlist.copy_within(t + 1..q, t);
        self.ws.factor.remove_constraint(t);
    }

    /// Soft row i joins (sign +1, at bound `side`) or leaves (−1) the objective.
    fn switch_soft(&mut self, i: usize, side: i8, sign: f64) {
        let n = self.n;
        self.ws.side[i] = side;
        self.ws
            .factor
            .objective_row(&self.jac[i * n..(i + 1) * n], sign);
    }

    /// The target of objective row i (an equality, or a soft row at its bound).
    fn objective_target(&self, i: usize) -> Option<f64> {
        match (self.ws.role[i], self.ws.side[i]) {
            (Role::Objective, _) | (Role::Soft, LOWER) => Some(self.lo[i]),
            (Role::Soft, UPPER) => Some(self.hi[i]),
            _ => None,
        }
    }

    /// The initial working set and objective of problem k at ws.x: frozen equalities, then
    /// (warm) the previous call's hard constraints active at the start; soft rows outside
    /// their interval (or, warm, at the bound they were in the objective at) in the
    /// objective; then R from scratch.
    fn initial_working_set(&mut self, k: usize, warm: bool) {
        let (n, total) = (self.n, self.rows + self.n);
        let base = k * total;
        let mu = if self.ws.reg {
            0.0
        } else {
            let (r0, r1) = self.level_rows(k);
            let frob2: f64 = self.jac[r0 * n..r1 * n].iter().map(|x| x * x).sum();
            self.rank_tolerance * frob2.max(f64::MIN_POSITIVE)
        };
        self.ws.factor.reset(!self.ws.reg, mu);
        self.ws.side[..total].iter_mut().for_each(|s| *s = OUT);
        for id in 0..self.rows {
            if self.ws.role[id] == Role::FrozenEq {
                self.add_working(id, EQUAL);
            }
        }
        for id in 0..total {
            let old = if warm { self.warm_side[base + id] } else { OUT };
            if id < self.rows && self.ws.role[id] == Role::Soft {
                let v = self.row_dot(id, &self.ws.x);
                let (l, h) = (self.lo[id], self.hi[id]);
                let at = |b: f64| (v - b).abs() <= 1e-12 * (1.0 + b.abs());
                let side = if v < l || (old == LOWER && at(l)) {
                    LOWER
                } else if v > h || (old == UPPER && at(h)) {
                    UPPER
                } else {
                    OUT
                };
                self.ws.side[id] = side;
                if side != OUT {
                    self.ws
                        .factor
                        .hessian_rank_one(&self.jac[id * n..(id + 1) * n], 1.0);
                }
                continue;
            }
            if id < self.rows && self.ws.role[id] == Role::Objective {
                self.ws
                    .factor
                    .hessian_rank_one(&self.jac[id * n..(id + 1) * n], 1.0);
                continue;
            }
            if old != LOWER && old != UPPER {
                continue;
            }
            let Some((l, h)) = self.constraint_bounds(id) else {
                continue;
            };
            let bound = if old == LOWER { l } else { h };
            let v = self.constraint_dot(id, &self.ws.x);
            if bound.is_finite() && (v - bound).abs() <= 1e-12 * (1.0 + bound.abs()) {
                self.add_working(id, old);
            }
        }
        self.ws.factor.refactor();
    }

    /// ∇f = Mᵀ (M q̇ − d) into ws.g (q̇ for the regularisation); returns ‖M‖_F ‖M q̇ − d‖,
    /// the scale of its rounding.
    fn compute_gradient(&mut self, k: usize) -> f64 {
        let n = self.n;
        if self.ws.reg {
            self.ws.g.copy_from_slice(&self.ws.x);
            return dot(&self.ws.x, &self.ws.x).sqrt();
        }
        self.ws.g.iter_mut().for_each(|x| *x = 0.0);
        let (r0, r1) = self.level_rows(k);
        let (mut frob2, mut res2) = (0.0, 0.0);
        for i in r0..r1 {
            let Some(d) = self.objective_target(i) else {
                continue;
            };
            let a = &self.jac[i * n..(i + 1) * n];
            let res = self.ws.vals[i] - d;
            frob2 += dot(a, a);
            res2 += res * res;
            for (g, x) in self.ws.g.iter_mut().zip(a) {
                *g += res * x;
            }
        }
        (frob2 * res2).sqrt()
    }

    /// The ratio test along ws.p: the largest α ≤ 1 keeping every hard constraint, and the
    /// one that blocks (id, side).
    fn ratio_test(&mut self) -> (f64, Option<(usize, i8)>) {
        let n = self.n;
        for i in 0..self.ws.active_rows {
            self.ws.aps[i] = dot(&self.jac[i * n..(i + 1) * n], &self.ws.p);
        }
        let pnorm = dot(&self.ws.p, &self.ws.p).sqrt();
        let mut alpha = 1.0;
        let mut block = None;
        for id in 0..self.rows + self.n {
            if self.ws.side[id] != OUT {
                continue;
            }
            let Some((l, h)) = self.constraint_bounds(id) else {
                continue;
            };
            let (rn, rp, v) = if id < self.rows {
                (self.ws.norms[id], self.ws.aps[id], self.ws.vals[id])
            } else {
                let j = id - self.rows;
                (1.0, self.ws.p[j], self.ws.x[j])
            };
            if rp.abs() <= BLOCK_TOL * rn * pnorm {
                continue;
            }
            let (a, side) = if rp > 0.0 {
                ((h - v) / rp, UPPER)
            } else {
                ((l - v) / rp, LOWER)
            };
            if !a.is_finite() {
                continue;
            }
            let a = a.max(0.0);
            if a < alpha {
                alpha = a;
                block = Some((id, if l == h { EQUAL } else { side }));
            }
        }
        (alpha, block)
    }

    /// The gradient and the step at ws.x (into ws.g, ws.p); true when the point is a
    /// minimiser on the working set (reduced gradient at rounding level, or a step below
    /// 10⁻¹³ relative).
    fn evaluate_step(&mut self, k: usize) -> bool {
        let scale = self.compute_gradient(k);
        let ws = &mut self.ws;
        let xmax = ws.x.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        ws.factor.step(
            &ws.g,
            &mut ws.p,
            STATIONARY_TOL * scale,
            1e-13 * (1.0 + xmax),
        )
    }

    /// At a minimiser on the working set: the most wrong-signed multiplier (normalised), a
    /// working index `Ok(t)` or a soft row in the objective `Err(i)`, if any.
    fn worst_multiplier(&mut self, k: usize) -> Option<std::result::Result<usize, usize>> {
        let q = self.ws.factor.q;
        let gnorm = self.ws.g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        self.ws.factor.multipliers(&self.ws.g, &mut self.ws.lam);
        let tol = 1e-12 * gnorm.max(1e-300);
        let mut worst = None;
        let mut worst_val = -tol;
        for t in 0..q {
            let lam = self.ws.lam[t];
            let signed = match self.ws.side[self.ws.wlist[t]] {
                LOWER => lam,
                UPPER => -lam,
                _ => continue,
            };
            if signed < worst_val {
                worst_val = signed;
                worst = Some(Ok(t));
            }
        }
        if !self.ws.reg {
            // a soft row in the objective has multiplier −w (w = a q̇ − bound, the slack):
            // at its lower bound it belongs there while a q̇ ≤ lo, at its upper while ≥ hi
            let (r0, r1) = self.level_rows(k);
            for i in r0..r1 {
                if self.ws.role[i] != Role::Soft {
                    continue;
                }
                let w = match self.ws.side[i] {
                    LOWER => self.lo[i] - self.ws.vals[i],
                    UPPER => self.ws.vals[i] - self.hi[i],
                    _ => continue,
                };
                let signed = w * (1.0 + self.ws.norms[i].powi(2)).sqrt();
                if signed < worst_val {
                    worst_val = signed;
                    worst = Some(Err(i));
                }
            }
        }
        worst
    }

    /// Solves problem k (k = levels: the regularisation) from ws.x; leaves the optimum in
    /// ws.x and the final working set in the warm-start store.
    fn solve_problem(&mut self, k: usize, warm: bool) -> HqpLevelReport {
        self.setup_problem(k);
        self.initial_working_set(k, warm);
        let n = self.n;
        let constraints = self.rows + n;
        let cap = self
            .max_iterations
            .unwrap_or(5 * (n + constraints) + 20)
            .max(1);
        let mut iterations = 0;
        let mut converged = false;
        // the step at the current point is fresh after an unblocked step (evaluated there to
        // decide whether it landed on the minimiser of the working set)
        let mut fresh = false;
        while iterations < cap {
            iterations += 1;
            let stationary = !fresh && self.evaluate_step(k);
            if !stationary {
                let (alpha, block) = self.ratio_test();
                let ws = &mut self.ws;
                for (x, p) in ws.x.iter_mut().zip(&ws.p) {
                    *x += alpha * p;
                }
                for (v, ap) in ws.vals[..ws.active_rows].iter_mut().zip(&ws.aps) {
                    *v += alpha * ap;
                }
                match block {
                    Some((id, side)) if id < self.rows && self.ws.role[id] == Role::Soft => {
                        self.switch_soft(id, side, 1.0);
                    }
                    Some((id, side)) => {
                        self.add_working(id, side);
                    }
                    None if !self.evaluate_step(k) => {
                        fresh = true;
                    }
                    None => fresh = false,
                }
                if block.is_some() || fresh {
                    continue;
                }
            }
            fresh = false;
            match self.worst_multiplier(k) {
                None => {
                    converged = true;
                    break;
                }
                Some(Ok(t)) => self.remove_working(t),
                Some(Err(i)) => self.switch_soft(i, OUT, -1.0),
            }
        }
        let total = self.rows + self.n;
        let base = k * total;
        self.warm_side[base..base + total].copy_from_slice(&self.ws.side[..total]);
        let active = self.ws.side[..total]
            .iter()
            .filter(|&&s| matches!(s, LOWER | UPPER))
            .count();
        let (rows, slack_norm) = if self.ws.reg {
            (self.n, 0.0)
        } else {
            let (r0, r1) = self.level_rows(k);
            (r1 - r0, self.level_slack(k))
        };
        let status = if !converged {
            HqpStatus::IterationLimit
        } else if slack_norm > SLACK_TOL * (1.0 + self.level_scale(k)) {
            HqpStatus::Infeasible
        } else {
            HqpStatus::Optimal
        };
        HqpLevelReport {
            rows,
            slack_norm,
            active,
            iterations,
            status,
        }
    }

    fn row_slack(&self, i: usize, x: &[f64]) -> f64 {
        let v = self.row_dot(i, x);
        v - v.clamp(self.lo[i], self.hi[i])
    }

    /// ‖w_k‖ at ws.x.
    fn level_slack(&self, k: usize) -> f64 {
        let (r0, r1) = self.level_rows(k);
        (r0..r1)
            .map(|i| self.row_slack(i, &self.ws.x).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// max(1, |a_i q̇|) over the level: the scale of its slack.
    fn level_scale(&self, k: usize) -> f64 {
        let (r0, r1) = self.level_rows(k);
        (r0..r1)
            .map(|i| self.row_dot(i, &self.ws.x).abs())
            .fold(1.0, f64::max)
    }

    /// Freezes the rows of level k at the optimum in ws.x.
    fn freeze_level(&mut self, k: usize) {
        let (r0, r1) = self.level_rows(k);
        for i in r0..r1 {
            let v = self.row_dot(i, &self.ws.x);
            let w = v - v.clamp(self.lo[i], self.hi[i]);
            if self.lo[i] == self.hi[i] || w.abs() > SLACK_TOL * (1.0 + v.abs()) {
                self.ws.role[i] = Role::FrozenEq;
                self.ws.target[i] = v;
            } else {
                self.ws.role[i] = Role::FrozenIneq;
            }
        }
    }

    /// Row and box states at the answer.
    fn finish_reports(&mut self) {
        for i in 0..self.rows {
            let v = self.row_dot(i, &self.qdot);
            self.states[i] = if self.lo[i] == self.hi[i] {
                RowState::Equality
            } else {
                interval_state(v, self.lo[i], self.hi[i])
            };
        }
        for j in 0..self.n {
            self.box_states[j] = interval_state(self.qdot[j], self.box_lo[j], self.box_hi[j]);
        }
    }
}

fn interval_state(v: f64, lo: f64, hi: f64) -> RowState {
    let tol = |b: f64| SLACK_TOL * (1.0 + b.abs());
    if v < lo - tol(lo) {
        RowState::BelowLower
    } else if v > hi + tol(hi) {
        RowState::AboveUpper
    } else if v <= lo + tol(lo) {
        RowState::AtLower
    } else if v >= hi - tol(hi) {
        RowState::AtUpper
    } else {
        RowState::Inactive
    }
}
