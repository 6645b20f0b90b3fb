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
//! Each problem is solved by a dense **primal active-set** method (Nocedal & Wright,
//! *Numerical Optimization*, 2nd ed., Algorithm 16.3) in z = (q̇, w_k). A primal method
//! because (1) the Hessian of a level is singular (only the slacks and the equality rows
//! enter the objective, rank-deficient levels are common), which the dual method of
//! Goldfarb & Idnani (1983) cannot take without a regularisation that would change the
//! answer; (2) a feasible start is free: q̇ = the previous level's optimum (or the box-clamped
//! previous answer for level 1) with the slacks that make every soft row feasible; (3) the
//! previous call's working set is a valid warm start whenever its constraints are active at
//! that start.
//!
//! An iteration with working set W (linearly independent active rows, kept as orthonormal
//! rows Q with `N_W = L Q`, L lower triangular, by modified Gram–Schmidt) takes the
//! minimum-norm least-squares step in the null space of W,
//! `p = −(M (I − QᵀQ))⁺ (M z − d)`, where `½‖M z − d‖²` is the objective: with
//! A = M (I − QᵀQ) (m rows) and f = n_z − |W| the freedom left, through a Cholesky factor of
//! `A Aᵀ` when m ≤ f, or of `(AZ)ᵀ(AZ)` with Z an orthonormal basis of the null space of W
//! when m > f, each when `1/tr(G⁻¹) ≥ 10⁻⁴ tr(G)` certifies full rank and
//! σ_min/σ_max ≥ 10⁻²; otherwise through a one-sided Jacobi SVD of A (singular values below
//! `rank_tolerance · ‖M‖_F` dropped); for the final problem (M = I) it is `−(I − QᵀQ) z`.
//! A step that
//! would leave the feasible set is cut at the first blocking constraint, which joins W
//! (it is independent of W since its row is not orthogonal to p). At the minimiser of the
//! working set the multipliers solve `Lᵀ λ = Q ∇f`; a constraint at its lower (upper) bound
//! with λ < 0 (λ > 0) leaves W, the most negative first (a removal updates L and Q by
//! Givens rotations, O(|W|(|W| + n_z)), instead of re-orthogonalising the rest); when none
//! does, the KKT conditions of the convex problem hold and the level is optimal. Iterations
//! are capped at `5 (n_z + constraints) + 20` per problem (status
//! [`HqpStatus::IterationLimit`]).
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

use crate::error::{check_finite, check_length};
use crate::linalg::{
    backward_substitute, cholesky_in_place, cholesky_inverse_trace, forward_substitute,
    jacobi_svd_rows_with_floor,
};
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
    /// An inequality row of the current level, with a slack variable.
    Soft,
}

/// Working-set side of a constraint.
const OUT: i8 = 0;
const LOWER: i8 = -1;
const UPPER: i8 = 1;
const EQUAL: i8 = 2;

/// A row counts as satisfied (zero slack) below this, relative to `1 + |a_i q̇|`.
const SLACK_TOL: f64 = 1e-9;
/// Gram–Schmidt remainder below which a working row counts as dependent (relative).
const DEPENDENT_TOL: f64 = 1e-12;
/// Ratio test: rows with |r·p| ≤ this · ‖r‖ ‖p‖ do not block.
const BLOCK_TOL: f64 = 1e-11;

/// Buffers of one solve (sizes: n_z ≤ n + max_rows variables, m_obj ≤ max(max_rows, n)).
#[derive(Debug, Clone)]
struct Workspace {
    nz: usize,
    z: Vec<f64>,
    p: Vec<f64>,
    g: Vec<f64>,
    row: Vec<f64>,
    lam: Vec<f64>,
    q: Vec<f64>,
    l: Vec<f64>,
    wlist: Vec<usize>,
    wcount: usize,
    side: Vec<i8>,
    a: Vec<f64>,
    b: Vec<f64>,
    u: Vec<f64>,
    sigma: Vec<f64>,
    r: Vec<f64>,
    role: Vec<Role>,
    slot: Vec<usize>,
    target: Vec<f64>,
    soft: Vec<usize>,
    nsoft: usize,
    obj: Vec<usize>,
    nobj: usize,
    reg: bool,
    zb: Vec<f64>,
    nwork: Vec<f64>,
    nvnorm: Vec<f64>,
    hinv: Vec<f64>,
}

impl Workspace {
    fn new(n: usize, max_rows: usize) -> Self {
        let nz = n + max_rows;
        let mobj = max_rows.max(n);
        let big = nz.max(mobj);
        Workspace {
            nz: n,
            z: vec![0.0; nz],
            p: vec![0.0; nz],
            g: vec![0.0; nz],
            row: vec![0.0; nz],
            lam: vec![0.0; nz],
            q: vec![0.0; nz * nz],
            l: vec![0.0; nz * nz],
            wlist: vec![0; nz],
            wcount: 0,
            side: vec![OUT; max_rows + n],
            a: vec![0.0; mobj * nz],
            b: vec![0.0; mobj * nz],
            u: vec![0.0; big * big],
            sigma: vec![0.0; big],
            r: vec![0.0; mobj],
            role: vec![Role::Ignored; max_rows],
            slot: vec![0; max_rows],
            target: vec![0.0; max_rows],
            soft: vec![0; max_rows],
            nsoft: 0,
            obj: vec![0; max_rows],
            nobj: 0,
            reg: false,
            zb: vec![0.0; nz * nz],
            nwork: vec![0.0; nz * nz],
            nvnorm: vec![0.0; nz],
            hinv: vec![0.0; nz * nz],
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
    /// Singular values of a projected objective below `rank_tolerance · σ_max` count as zero.
    pub rank_tolerance: f64,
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
            rank_tolerance: 1e-10,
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
            self.ws.z[j] = start.clamp(self.box_lo[j], self.box_hi[j]);
        }
        self.ws.role[..self.rows]
            .iter_mut()
            .for_each(|r| *r = Role::Ignored);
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
            self.qdot[j] = self.ws.z[j].clamp(self.box_lo[j], self.box_hi[j]);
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

    /// Sets the roles, slack slots and start point of problem k (k = levels: the final
    /// regularisation), given that ws.z[..n] holds the start q̇.
    fn setup_problem(&mut self, k: usize) {
        let n = self.n;
        let reg = k == self.levels;
        self.ws.reg = reg;
        self.ws.nsoft = 0;
        self.ws.nobj = 0;
        if !reg {
            let (r0, r1) = self.level_rows(k);
            for i in r0..r1 {
                if self.lo[i] == self.hi[i] {
                    self.ws.role[i] = Role::Objective;
                    self.ws.obj[self.ws.nobj] = i;
                    self.ws.nobj += 1;
                } else {
                    self.ws.role[i] = Role::Soft;
                    let s = self.ws.nsoft;
                    self.ws.slot[i] = s;
                    self.ws.soft[s] = i;
                    self.ws.nsoft += 1;
                    let v = self.row_dot(i, &self.ws.z);
                    self.ws.z[n + s] = v - v.clamp(self.lo[i], self.hi[i]);
                }
            }
        }
        self.ws.nz = n + self.ws.nsoft;
    }

    /// The constraint row of `id` (rows first, then the box) in z, into ws.row.
    fn fill_constraint_row(&mut self, id: usize) {
        let (n, nz) = (self.n, self.ws.nz);
        let row = &mut self.ws.row[..nz];
        row.iter_mut().for_each(|x| *x = 0.0);
        if id < self.rows {
            row[..n].copy_from_slice(&self.jac[id * n..(id + 1) * n]);
            if self.ws.role[id] == Role::Soft {
                row[n + self.ws.slot[id]] = -1.0;
            }
        } else {
            row[id - self.rows] = 1.0;
        }
    }

    fn constraint_value(&self, id: usize, z: &[f64]) -> f64 {
        if id < self.rows {
            let v = self.row_dot(id, z);
            if self.ws.role[id] == Role::Soft {
                v - z[self.n + self.ws.slot[id]]
            } else {
                v
            }
        } else {
            z[id - self.rows]
        }
    }

    /// Bounds of constraint `id`, or None when it is not a constraint of this problem.
    fn constraint_bounds(&self, id: usize) -> Option<(f64, f64)> {
        if id < self.rows {
            match self.ws.role[id] {
                Role::FrozenEq => Some((self.ws.target[id], self.ws.target[id])),
                Role::FrozenIneq | Role::Soft => Some((self.lo[id], self.hi[id])),
                Role::Ignored | Role::Objective => None,
            }
        } else {
            let j = id - self.rows;
            let (l, h) = (self.box_lo[j], self.box_hi[j]);
            (l.is_finite() || h.is_finite()).then_some((l, h))
        }
    }

    /// Tries to add `id` (row in ws.row) to the working set; false when dependent.
    fn add_working(&mut self, id: usize, side: i8) -> bool {
        let nz = self.ws.nz;
        let q = self.ws.wcount;
        let ws = &mut self.ws;
        let norm0 = dot(&ws.row[..nz], &ws.row[..nz]).sqrt();
        if !(norm0 > 0.0) || q >= nz {
            return false;
        }
        let (qm, lm) = (&mut ws.q, &mut ws.l);
        let v = &mut ws.row[..nz];
        let lrow = &mut lm[q * nz..q * nz + nz];
        lrow.iter_mut().for_each(|x| *x = 0.0);
        for _pass in 0..2 {
            for t in 0..q {
                let qt = &qm[t * nz..(t + 1) * nz];
                let c = dot(v, qt);
                lrow[t] += c;
                for (x, y) in v.iter_mut().zip(qt) {
                    *x -= c * y;
                }
            }
        }
        let rem = dot(v, v).sqrt();
        if !(rem > DEPENDENT_TOL * norm0) {
            return false;
        }
        lrow[q] = rem;
        for (dst, x) in qm[q * nz..(q + 1) * nz].iter_mut().zip(v.iter()) {
            *dst = x / rem;
        }
        ws.wlist[q] = id;
        ws.wcount = q + 1;
        ws.side[id] = side;
        true
    }

    /// The objective row o (of ws.nobj equality rows, then the slacks; or the identity for
    /// the regularisation) into ws.row; returns its target d_o.
    fn fill_objective_row(&mut self, o: usize) -> f64 {
        let (n, nz) = (self.n, self.ws.nz);
        let row = &mut self.ws.row[..nz];
        row.iter_mut().for_each(|x| *x = 0.0);
        if self.ws.reg {
            row[o] = 1.0;
            0.0
        } else if o < self.ws.nobj {
            let i = self.ws.obj[o];
            row[..n].copy_from_slice(&self.jac[i * n..(i + 1) * n]);
            self.lo[i]
        } else {
            row[n + o - self.ws.nobj] = 1.0;
            0.0
        }
    }

    fn objective_rows(&self) -> usize {
        if self.ws.reg {
            self.n
        } else {
            self.ws.nobj + self.ws.nsoft
        }
    }

    /// The step p = −(M P)⁺ (M z − d) into ws.p, P = I − QᵀQ.
    fn compute_step(&mut self) {
        let nz = self.ws.nz;
        if self.ws.reg {
            // M = I, d = 0: the step is −P z
            let ws = &mut self.ws;
            ws.p[..nz].copy_from_slice(&ws.z[..nz]);
            for t in 0..ws.wcount {
                let qt = &ws.q[t * nz..(t + 1) * nz];
                let c = dot(qt, &ws.z[..nz]);
                for (x, y) in ws.p[..nz].iter_mut().zip(qt) {
                    *x -= c * y;
                }
            }
            ws.p[..nz].iter_mut().for_each(|x| *x = -*x);
            return;
        }
        let m = self.objective_rows();
        let mut frob2 = 0.0;
        for o in 0..m {
            let d = self.fill_objective_row(o);
            let ws = &mut self.ws;
            ws.r[o] = dot(&ws.row[..nz], &ws.z[..nz]) - d;
            frob2 += dot(&ws.row[..nz], &ws.row[..nz]);
            for t in 0..ws.wcount {
                let qt = &ws.q[t * nz..(t + 1) * nz];
                let c = dot(&ws.row[..nz], qt);
                for (x, y) in ws.row[..nz].iter_mut().zip(qt) {
                    *x -= c * y;
                }
            }
            ws.a[o * nz..(o + 1) * nz].copy_from_slice(&ws.row[..nz]);
        }
        // singular values of M P below rank_tolerance · ‖M‖_F are zero (not relative to
        // M P itself, which is pure rounding when W leaves no freedom)
        let sigma_tol = self.rank_tolerance * frob2.sqrt();
        if m > nz - self.ws.wcount {
            null_space_step(&mut self.ws, m, sigma_tol);
        } else if !cholesky_step(&mut self.ws, m, sigma_tol) {
            min_norm_step(&mut self.ws, m, sigma_tol);
        }
    }

    /// ∇f = Mᵀ (M z − d) into ws.g.
    fn compute_gradient(&mut self) {
        let nz = self.ws.nz;
        self.ws.g[..nz].iter_mut().for_each(|x| *x = 0.0);
        for o in 0..self.objective_rows() {
            let d = self.fill_objective_row(o);
            let ws = &mut self.ws;
            let res = dot(&ws.row[..nz], &ws.z[..nz]) - d;
            for (g, x) in ws.g[..nz].iter_mut().zip(&ws.row[..nz]) {
                *g += res * x;
            }
        }
    }

    /// The ratio test along ws.p: the largest α ≤ 1 keeping every constraint, and the one
    /// that blocks (id, side).
    fn ratio_test(&mut self) -> (f64, Option<(usize, i8)>) {
        let nz = self.ws.nz;
        let pnorm = dot(&self.ws.p[..nz], &self.ws.p[..nz]).sqrt();
        let mut alpha = 1.0;
        let mut block = None;
        for id in 0..self.rows + self.n {
            if self.ws.side[id] != OUT {
                continue;
            }
            let Some((l, h)) = self.constraint_bounds(id) else {
                continue;
            };
            self.fill_constraint_row(id);
            let rn = dot(&self.ws.row[..nz], &self.ws.row[..nz]).sqrt();
            let rp = dot(&self.ws.row[..nz], &self.ws.p[..nz]);
            if rp.abs() <= BLOCK_TOL * rn * pnorm {
                continue;
            }
            let v = self.constraint_value(id, &self.ws.z);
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

    /// Multipliers at the working-set minimiser; the working index of the most wrong-signed
    /// inequality multiplier, if any.
    fn worst_multiplier(&mut self) -> Option<usize> {
        self.compute_gradient();
        let (nz, q) = (self.ws.nz, self.ws.wcount);
        let ws = &mut self.ws;
        let gnorm = ws.g[..nz].iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for t in 0..q {
            ws.lam[t] = dot(&ws.q[t * nz..(t + 1) * nz], &ws.g[..nz]);
        }
        // Lᵀ λ = Q g, L lower triangular with row t = (L_t0 … L_tt)
        for t in (0..q).rev() {
            let mut s = ws.lam[t];
            for u in t + 1..q {
                s -= ws.l[u * nz + t] * ws.lam[u];
            }
            ws.lam[t] = s / ws.l[t * nz + t];
        }
        let tol = 1e-12 * gnorm.max(1e-300);
        let mut worst = None;
        let mut worst_val = -tol;
        for t in 0..q {
            // λ_t ‖r_t‖: the multiplier of the normalised row (‖r_t‖ = ‖row t of L‖)
            let lam = ws.lam[t]
                * dot(&ws.l[t * nz..t * nz + t + 1], &ws.l[t * nz..t * nz + t + 1]).sqrt();
            let signed = match ws.side[ws.wlist[t]] {
                LOWER => lam,
                UPPER => -lam,
                _ => continue,
            };
            if signed < worst_val {
                worst_val = signed;
                worst = Some(t);
            }
        }
        worst
    }

    /// Drops working constraint t, updating the factors instead of rebuilding them
    /// ([`remove_factor_row`]).
    fn remove_working(&mut self, t: usize) {
        let q = self.ws.wcount;
        let id = self.ws.wlist[t];
        self.ws.side[id] = OUT;
        self.ws.wlist.copy_within(t + 1..q, t);
        remove_factor_row(&mut self.ws, t);
    }

    /// The initial working set: frozen equalities, then (warm) the previous call's working
    /// set of this problem where active at the start.
    fn initial_working_set(&mut self, k: usize, warm: bool) {
        self.ws.wcount = 0;
        let total = self.rows + self.n;
        self.ws.side[..total].iter_mut().for_each(|s| *s = OUT);
        for id in 0..self.rows {
            if self.ws.role[id] == Role::FrozenEq {
                self.fill_constraint_row(id);
                self.add_working(id, EQUAL);
            }
        }
        if !warm {
            return;
        }
        let base = k * total;
        for id in 0..total {
            let side = self.warm_side[base + id];
            if side != LOWER && side != UPPER {
                continue;
            }
            let Some((l, h)) = self.constraint_bounds(id) else {
                continue;
            };
            let bound = if side == LOWER { l } else { h };
            let v = self.constraint_value(id, &self.ws.z);
            if bound.is_finite() && (v - bound).abs() <= 1e-12 * (1.0 + bound.abs()) {
                self.fill_constraint_row(id);
                self.add_working(id, side);
            }
        }
    }

    /// Solves problem k (k = levels: the regularisation) from ws.z; leaves the optimum in
    /// ws.z and the final working set in the warm-start store.
    fn solve_problem(&mut self, k: usize, warm: bool) -> HqpLevelReport {
        self.setup_problem(k);
        self.initial_working_set(k, warm);
        let nz = self.ws.nz;
        let constraints = self.rows + self.n;
        let cap = 5 * (nz + constraints) + 20;
        let mut iterations = 0;
        let mut converged = false;
        while iterations < cap {
            iterations += 1;
            self.compute_step();
            let pmax = self.ws.p[..nz].iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let zmax = self.ws.z[..nz].iter().fold(0.0f64, |a, x| a.max(x.abs()));
            if pmax > 1e-13 * (1.0 + zmax) {
                let (alpha, block) = self.ratio_test();
                let ws = &mut self.ws;
                for (z, p) in ws.z[..nz].iter_mut().zip(&ws.p[..nz]) {
                    *z += alpha * p;
                }
                if let Some((id, side)) = block {
                    self.fill_constraint_row(id);
                    self.add_working(id, side);
                    continue;
                }
            }
            match self.worst_multiplier() {
                None => {
                    converged = true;
                    break;
                }
                Some(t) => self.remove_working(t),
            }
        }
        let total = self.rows + self.n;
        let base = k * total;
        self.warm_side[base..base + total].copy_from_slice(&self.ws.side[..total]);
        let active = (0..self.ws.wcount)
            .filter(|&t| matches!(self.ws.side[self.ws.wlist[t]], LOWER | UPPER))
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

    /// ‖w_k‖ at ws.z.
    fn level_slack(&self, k: usize) -> f64 {
        let (r0, r1) = self.level_rows(k);
        (r0..r1)
            .map(|i| self.row_slack(i, &self.ws.z).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// max(1, |a_i q̇|) over the level: the scale of its slack.
    fn level_scale(&self, k: usize) -> f64 {
        let (r0, r1) = self.level_rows(k);
        (r0..r1)
            .map(|i| self.row_dot(i, &self.ws.z).abs())
            .fold(1.0, f64::max)
    }

    /// Freezes the rows of level k at the optimum in ws.z.
    fn freeze_level(&mut self, k: usize) {
        let (r0, r1) = self.level_rows(k);
        for i in r0..r1 {
            let v = self.row_dot(i, &self.ws.z);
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

/// Removes row t of `N_W = L Q` (L lower triangular q×q, Q orthonormal q×n_z rows):
/// deleting row t of L leaves rows t+1… with one entry right of the diagonal; Givens
/// rotations of columns (j, j+1) of L, j = t…q−2, zero them from the left, and the same
/// rotations of rows (j, j+1) of Q keep `L Q` unchanged (`L Q = (L Gᵀ)(G Q)`); the last
/// row of Q then drops out (its column of L is zero). O((q − t)(q + n_z)) instead of
/// re-orthogonalising the remaining rows, O(q² n_z) (Golub & Van Loan, *Matrix
/// Computations*, 4th ed., §6.5.2 on deleting a row or column of a QR factorisation).
fn remove_factor_row(ws: &mut Workspace, t: usize) {
    let (nz, q) = (ws.nz, ws.wcount);
    let l = &mut ws.l[..q * nz];
    for u in t + 1..q {
        l.copy_within(u * nz..u * nz + u + 1, (u - 1) * nz);
    }
    for j in t..q.saturating_sub(1) {
        let (a, b) = (l[j * nz + j], l[j * nz + j + 1]);
        let rr = a.hypot(b);
        if !(rr > 0.0) {
            continue;
        }
        let (c, s) = (a / rr, b / rr);
        for i in j..q - 1 {
            let (x, y) = (l[i * nz + j], l[i * nz + j + 1]);
            l[i * nz + j] = c * x + s * y;
            l[i * nz + j + 1] = c * y - s * x;
        }
        l[j * nz + j + 1] = 0.0;
        let (top, rest) = ws.q.split_at_mut((j + 1) * nz);
        let (qj, qk) = (&mut top[j * nz..], &mut rest[..nz]);
        for (x, y) in qj.iter_mut().zip(qk.iter_mut()) {
            (*x, *y) = (c * *x + s * *y, c * *y - s * *x);
        }
    }
    ws.wcount = q - 1;
}

/// The certified fast path of the step: `p = −Aᵀ (A Aᵀ)⁻¹ r` by a Cholesky factor of
/// G = A Aᵀ when `1/tr(G⁻¹) ≥ 10⁻⁴ tr(G)` (then A has full row rank and σ_min(A)/σ_max(A)
/// ≥ 10⁻², as in [`super::PrioritySolver`]) and `1/tr(G⁻¹) > sigma_tol²` (σ_min(A) above
/// the rank floor: a projected objective that is pure rounding, e.g. a slack the working set
/// pins, is no step); false (nothing written) otherwise.
fn cholesky_step(ws: &mut Workspace, m: usize, sigma_tol: f64) -> bool {
    let nz = ws.nz;
    let (a, g, linv) = (&ws.a[..m * nz], &mut ws.u[..m * m], &mut ws.b[..m * m]);
    let mut trace = 0.0;
    for i in 0..m {
        for j in 0..=i {
            let v = dot(&a[i * nz..(i + 1) * nz], &a[j * nz..(j + 1) * nz]);
            g[i * m + j] = v;
            g[j * m + i] = v;
        }
        trace += g[i * m + i];
    }
    if !(trace > 0.0) || !cholesky_in_place(g, m) {
        return false;
    }
    let tr_inv = cholesky_inverse_trace(g, m, linv);
    if !(1.0 / tr_inv >= 1e-4 * trace && 1.0 / tr_inv > sigma_tol * sigma_tol) {
        return false;
    }
    let y = &mut ws.lam[..m];
    y.copy_from_slice(&ws.r[..m]);
    forward_substitute(g, m, y);
    backward_substitute(g, m, y);
    let p = &mut ws.p[..nz];
    p.iter_mut().for_each(|x| *x = 0.0);
    for (row, yi) in a.chunks_exact(nz).zip(y.iter()) {
        for (x, v) in p.iter_mut().zip(row) {
            *x -= v * yi;
        }
    }
    true
}

/// The fast path of the step for a level with more objective rows than freedom (m > f =
/// n_z − |W|): with Z (n_z × f) an orthonormal basis of the null space of W (Householder QR of
/// Qᵀ), `A_Z = A Z` and `H = A_Zᵀ A_Z`, `p = −Z H⁻¹ A_Zᵀ r` by a Cholesky factor of H when
/// `1/tr(H⁻¹) ≥ 10⁻⁴ tr(H)` (A_Z of full column rank, σ_min/σ_max ≥ 10⁻²), else by a Jacobi
/// SVD of A_Zᵀ (singular values ≤ `sigma_tol` dropped). Since Z is orthonormal, ‖p‖ = ‖u‖:
/// the step is the minimum-norm one.
fn null_space_step(ws: &mut Workspace, m: usize, sigma_tol: f64) {
    let (nz, q) = (ws.nz, ws.wcount);
    let f = nz - q;
    let p = &mut ws.p[..nz];
    p.iter_mut().for_each(|x| *x = 0.0);
    if f == 0 {
        return;
    }
    let zb = &mut ws.zb[..nz * f];
    super::null_space_of_rows(&ws.q[..q * nz], q, nz, &mut ws.nwork, &mut ws.nvnorm, zb);
    let az = &mut ws.b[..m * f];
    for o in 0..m {
        let arow = &ws.a[o * nz..(o + 1) * nz];
        for j in 0..f {
            az[o * f + j] = (0..nz).map(|c| arow[c] * zb[c * f + j]).sum();
        }
    }
    let (h, linv, y) = (&mut ws.u[..f * f], &mut ws.hinv[..f * f], &mut ws.lam[..f]);
    let mut trace = 0.0;
    for i in 0..f {
        for j in 0..=i {
            let v: f64 = (0..m).map(|o| az[o * f + i] * az[o * f + j]).sum();
            h[i * f + j] = v;
            h[j * f + i] = v;
        }
        trace += h[i * f + i];
        y[i] = -(0..m).map(|o| az[o * f + i] * ws.r[o]).sum::<f64>();
    }
    let certified = trace > 0.0 && cholesky_in_place(h, f) && {
        let lambda_min = 1.0 / cholesky_inverse_trace(h, f, linv);
        lambda_min >= 1e-4 * trace && lambda_min > sigma_tol * sigma_tol
    };
    if certified {
        forward_substitute(h, f, y);
        backward_substitute(h, f, y);
    } else {
        // Jacobi SVD of the f rows of A_Zᵀ (cheaper than A's when f < n_z):
        // A_Zᵀ = U S, rows of S = σ_i v_iᵀ, u = −Σ U[:, i] (S_i · r) / σ_i²
        let bt = &mut ws.a[..f * m];
        for o in 0..m {
            for j in 0..f {
                bt[j * m + o] = az[o * f + j];
            }
        }
        let (uu, sigma) = (&mut ws.u[..f * f], &mut ws.sigma[..f]);
        jacobi_svd_rows_with_floor(bt, f, m, uu, sigma, 1e-3 * sigma_tol);
        y.iter_mut().for_each(|x| *x = 0.0);
        for i in 0..f {
            let s = sigma[i];
            if !(s > sigma_tol) {
                continue;
            }
            let c = dot(&bt[i * m..(i + 1) * m], &ws.r[..m]) / (s * s);
            for j in 0..f {
                y[j] -= uu[j * f + i] * c;
            }
        }
    }
    for c in 0..nz {
        p[c] = (0..f).map(|j| zb[c * f + j] * y[j]).sum();
    }
}

/// p = −A⁺ r for A = ws.a (m × nz row-major) and r = ws.r, minimum norm, by a one-sided
/// Jacobi SVD of the rows of A (m ≤ nz) or of Aᵀ; singular values ≤ `sigma_tol` dropped.
fn min_norm_step(ws: &mut Workspace, m: usize, sigma_tol: f64) {
    let nz = ws.nz;
    // rows below this are rounding noise: no rotations for them (they would never converge)
    let floor = 1e-3 * sigma_tol;
    let p = &mut ws.p[..nz];
    p.iter_mut().for_each(|x| *x = 0.0);
    if m == 0 {
        return;
    }
    if m <= nz {
        let a = &mut ws.a[..m * nz];
        jacobi_svd_rows_with_floor(a, m, nz, &mut ws.u[..m * m], &mut ws.sigma[..m], floor);
        for i in 0..m {
            let s = ws.sigma[i];
            if !(s > sigma_tol) {
                continue;
            }
            let ur: f64 = (0..m).map(|l| ws.u[l * m + i] * ws.r[l]).sum();
            let f = ur / (s * s);
            for (x, v) in p.iter_mut().zip(&a[i * nz..(i + 1) * nz]) {
                *x -= f * v;
            }
        }
    } else {
        let b = &mut ws.b[..nz * m];
        for o in 0..m {
            for c in 0..nz {
                b[c * m + o] = ws.a[o * nz + c];
            }
        }
        jacobi_svd_rows_with_floor(b, nz, m, &mut ws.u[..nz * nz], &mut ws.sigma[..nz], floor);
        for i in 0..nz {
            let s = ws.sigma[i];
            if !(s > sigma_tol) {
                continue;
            }
            let f = dot(&b[i * m..(i + 1) * m], &ws.r[..m]) / (s * s);
            for c in 0..nz {
                p[c] -= f * ws.u[c * nz + i];
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
