//! Saturation in the Null Space (SNS): task-priority redundancy resolution inside a joint box.
//!
//! Levels k = 1…K of `(J_k, ẋ_k)` (highest priority first) and a box `lo ≤ q̇ ≤ hi` (the
//! velocity box of [`super::bounds::velocity_box`], or at the acceleration level the box of
//! [`super::bounds::acceleration_box`] with `ẋ_k = ẍ_k − J̇_k q̇` and q̈ in place of q̇: the
//! algorithm is the same). The solver returns q̇ inside the box, and per level a task scale
//! factor `s_k ∈ [0, 1]`:
//!
//! ```text
//! q̇_0 = clamp(0, lo, hi)
//! level k:  maximise s_k  subject to
//!           J_i q̇_k = J_i q̇_{k−1}                      (i < k: higher levels are kept exactly)
//!           J_k q̇_k = J_k q̇_{k−1} + s_k (ẋ_k − J_k q̇_{k−1})   (least squares when the level
//!                                                             cannot be met in the freedom left)
//!           lo ≤ q̇_k ≤ hi,   0 ≤ s_k ≤ 1
//! ```
//!
//! For the primary level with 0 inside the box this is `J_1 q̇ = s_1 ẋ_1`: the task direction
//! is preserved and only its magnitude is scaled (Flacco, De Luca & Khatib, *Motion control of
//! redundant robots under joint constraints: Saturation in the Null Space*, ICRA 2012).
//! A lower level's saturation never changes what a higher level achieved (the first
//! constraint), as in the multi-task SNS (Flacco, De Luca & Khatib, *Prioritized multi-task
//! motion control of redundant robots under hard joint constraints*, IROS 2012; T-RO 2015).
//!
//! # Variants
//!
//! * [`SnsVariant::Basic`] — Algorithm 1 of the ICRA 2012 paper, per level: solve the level
//!   with the minimum-norm correction of the free joints; if a joint leaves the box, compute
//!   the largest scale the current saturated set allows and keep the best scaled solution,
//!   saturate the most critical joint (the one that limits the scale) at the bound it
//!   crosses, re-solve in the null space of the saturated set (the saturated joints fixed,
//!   the others compensating so that the higher levels are unchanged), repeat until the
//!   level fits (s = 1) or no freedom is left (the best scale found). Its scale can be below
//!   the best possible one (the heuristic never releases a joint). When the level's rows
//!   leave at most one degree of freedom (`r ≥ n − 1`), it takes the optimal variant's
//!   closed form instead (below): there the saturation loop could only find that scale or a
//!   lower one, and the closed form costs one pass over the joints.
//! * [`SnsVariant::Optimal`] — the largest scale factor (the T-RO 2015 paper's optimal SNS):
//!   the linear program above is solved exactly per level by a bounded-variable primal
//!   simplex (Dantzig; Bland's rule against cycling), started at the feasible point
//!   `q̇ = q̇_{k−1}, s = 0`, so its scale *is* the LP optimum. Joints at a bound in the
//!   optimal vertex are the saturated set. When the level's rows leave at most one degree
//!   of freedom (`r ≥ n − 1`: a 6-row task on 7 joints, and every level below the one that
//!   takes the last freedom), the LP is solved in closed form instead: every δ meeting the
//!   equalities is `s a + b + t z` (z spanning the null space), the LP is a polygon in
//!   (s, t), and the largest s is found by Newton's method on the concave room
//!   `min upper(t) − max lower(t)` (exact on a piecewise-linear function; every pair of
//!   lines is eliminated when it does not settle). Among the optimal points it takes the
//!   minimum-norm δ (t closest to 0), so a level that fits the box gets the pseudo-inverse
//!   solution, as the basic variant does.
//!
//! The equalities of a level are written in the orthonormal rows `[W; V_k]`: W spans the
//! rows of the higher levels (as in [`super::PrioritySolver`]), `V_k` the rows of the
//! projected Jacobian `J̄_k = J_k (I − WᵀW)` from modified Gram–Schmidt with pivoting on its
//! rows, `J̄_k = L V_k` (rows whose remainder is below `rank_tolerance · ‖J_k‖_F` are dropped:
//! that part of the level is its least-squares residual). The level's equality becomes
//! `V_k δ = s L⁺ e_k`,
//! `e_k = ẋ_k − J_k q̇_{k−1}`, `W δ = 0`, with `δ = q̇_k − q̇_{k−1}`; the basic variant's
//! minimum-norm correction with saturated set S is `δ_F = R_Fᵀ (R_F R_Fᵀ)⁻¹ (s h − R_S d_S)`.
//!
//! # Speed
//!
//! [`SnsSolver::new`] sizes every buffer; [`SnsSolver::push_level`], [`SnsSolver::set_bounds`]
//! and [`SnsSolver::solve`] never allocate. A first level of n − 1 rows on n ≤ 8 joints (a
//! 6-row task on 7 joints, every sns_ik problem) skips Gram–Schmidt: the LU factorisation
//! with partial pivoting of `J_1ᵀ`, in fixed-size stack arrays with every loop unrolled
//! (`sns_lu.rs`), gives its null vector z and the minimum-norm solutions `a = J_1⁺ e`,
//! `b = J_1⁺ e_fix` in one pass, and the lower levels keep W as the complement of z (its rows
//! are written, by a Householder reflection, only when a lower level needs the simplex).
//! A pivot below `10⁻⁷ max |J_ij|` sends the level to the general path. The closed-form LP
//! builds its lines in one branch-free pass (min and max of the two bounds over z_j; a joint
//! with z_j = 0 redoes it joint by joint), takes the max and min of the lines at s by a tree,
//! looks the active pair up only when s has to move, and takes the interval of t at the
//! optimal s from its last Newton step (no second pass). On the one-level path without a
//! drift, a minimum-norm solution `a = J_1⁺ e` inside the box of δ is returned as it is: it
//! is the LP's optimum (s = 1, t = 0, also in rounding), so the LP is skipped.
//! A joint found at a bound (to 10⁻¹² relative) is set to that bound exactly. Nothing is kept from one solve to the next, so
//! a solver reused for a sequence of problems ("warm") gives exactly the answer of a fresh
//! one.
//!
//! # Examples
//!
//! ```
//! use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
//! // a 1-D task on two joints, q̇1 + q̇2 = 3, with |q̇_i| ≤ 1: only 2/3 of it fits
//! let mut sns = SnsSolver::new(2, 1, 1).unwrap();
//! sns.set_bounds(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
//! sns.push_level(&[1.0, 1.0], &[3.0]).unwrap();
//! let qdot = sns.solve(SnsVariant::Optimal).unwrap();
//! assert!((qdot[0] - 1.0).abs() < 1e-12 && (qdot[1] - 1.0).abs() < 1e-12);
//! let level = sns.reports()[0];
//! assert!((level.scale - 2.0 / 3.0).abs() < 1e-12);
//! assert!(!level.achieved);
//! ```

use crate::error::{check_finite, check_length};
use crate::linalg::{
    backward_substitute, cholesky_in_place, cholesky_in_place_with_floor, forward_substitute,
};

/// Squared Cholesky pivots of a Gram matrix of rows of norm ≤ 1 at or below this are refused (a
/// saturated set that leaves the level without freedom).
const GRAM_PIVOT_FLOOR: f64 = 1e-10;
use crate::{Error, Result};

#[path = "sns_lu.rs"]
mod lu;

/// Which SNS algorithm [`SnsSolver::solve`] runs (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::sns::SnsVariant;
/// assert_eq!(SnsVariant::parse("osns").unwrap(), SnsVariant::Optimal);
/// assert_eq!(SnsVariant::Basic.as_str(), "sns");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SnsVariant {
    /// Saturate the most critical joint, re-solve, keep the best scale (ICRA 2012, Alg. 1).
    #[default]
    Basic,
    /// The largest scale factor per level: the exact optimum of the level's linear program.
    Optimal,
}

impl SnsVariant {
    /// `sns` or `osns`.
    ///
    /// ```
    /// use nullspace::redundancy::sns::SnsVariant;
    /// assert_eq!(SnsVariant::Optimal.as_str(), "osns");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            SnsVariant::Basic => "sns",
            SnsVariant::Optimal => "osns",
        }
    }

    /// `sns` / `basic` → [`SnsVariant::Basic`], `osns` / `optimal` → [`SnsVariant::Optimal`].
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] for any other name.
    ///
    /// ```
    /// use nullspace::redundancy::sns::SnsVariant;
    /// assert_eq!(SnsVariant::parse("basic").unwrap(), SnsVariant::Basic);
    /// assert!(SnsVariant::parse("qp").is_err());
    /// ```
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "sns" | "basic" => Ok(SnsVariant::Basic),
            "osns" | "optimal" => Ok(SnsVariant::Optimal),
            other => Err(Error::UnknownName {
                kind: "SNS variant",
                name: other.into(),
                known: vec!["sns".into(), "osns".into()],
            }),
        }
    }
}

/// What one level achieved in the last [`SnsSolver::solve`].
///
/// # Examples
///
/// ```
/// let r = nullspace::redundancy::sns::SnsLevelReport::default();
/// assert_eq!((r.scale, r.iterations, r.achieved), (0.0, 0, false));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SnsLevelReport {
    /// Rows of the level.
    pub rows: usize,
    /// Rank of the level in the freedom the higher levels left.
    pub rank: usize,
    /// Task scale factor s_k ∈ [0, 1].
    pub scale: f64,
    /// Saturation steps (basic) or simplex iterations (optimal).
    pub iterations: usize,
    /// Joints at a bound after this level (see [`SnsSolver::saturated`]).
    pub saturated: usize,
    /// `‖J_k q̇_k − ẋ_k‖` after this level.
    pub residual: f64,
    /// s_k = 1 and the residual is zero (to 1e-9 relative): the level is met in full.
    pub achieved: bool,
    /// False when the optimal variant's simplex stopped at its iteration cap (50 per
    /// variable; not seen in the tests) instead of at the optimum: the answer is feasible but
    /// its scale may be below the best one.
    pub optimal_certified: bool,
    /// The level cannot be met for any s ∈ [0, 1]: only a level with a drift term
    /// ([`SnsSolver::push_level_with_drift`]) can be infeasible at s = 0. The solution is then
    /// the least-violation point (phase 1 of the simplex: the least 1-norm of the level's
    /// equality residual in its orthonormal coordinates, inside the box) and `scale` is 0.
    pub infeasible: bool,
}

/// Tolerance on "a joint is at its bound" and on box violations caused by rounding.
const BOUND_TOL: f64 = 1e-12;

/// The SNS solver with every buffer sized once (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
/// let mut sns = SnsSolver::new(3, 2, 2).unwrap();
/// sns.set_bounds(&[-1.0; 3], &[1.0; 3]).unwrap();
/// sns.push_level(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0], &[0.5, 0.2]).unwrap();
/// sns.push_level(&[0.0, 0.0, 1.0], &[5.0]).unwrap(); // wants 5, the box allows 1
/// let qdot = sns.solve(SnsVariant::Basic).unwrap().to_vec();
/// assert!((qdot[0] - 0.5).abs() < 1e-12 && (qdot[2] - 1.0).abs() < 1e-12);
/// assert!(sns.reports()[0].achieved);
/// assert!((sns.reports()[1].scale - 0.2).abs() < 1e-12);
/// assert!(sns.saturated(1)[2]);
/// ```
#[derive(Debug, Clone)]
pub struct SnsSolver {
    n: usize,
    max_rows: usize,
    max_levels: usize,
    /// Singular values of a projected level below `rank_tolerance · ‖J_k‖_F` count as zero.
    pub rank_tolerance: f64,
    jac: Vec<f64>,
    dx: Vec<f64>,
    drift: Vec<f64>,
    has_drift: Vec<bool>,
    rows: Vec<usize>,
    levels: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    qdot: Vec<f64>,
    sat: Vec<bool>,
    reports: Vec<SnsLevelReport>,
    ws: Workspace,
}

/// Buffers of one solve.
#[derive(Debug, Clone)]
struct Workspace {
    w: Vec<f64>,
    w_rows: usize,
    /// The rows of W are not stored: W is the orthogonal complement of `nullv` (the first
    /// level took the fast path of [`one_freedom_first_level`]).
    w_null: bool,
    r: Vec<f64>,
    h: Vec<f64>,
    g: Vec<f64>,
    e_fix: Vec<f64>,
    cost: Vec<f64>,
    jbar: Vec<f64>,
    lmat: Vec<f64>,
    used: Vec<bool>,
    order: Vec<usize>,
    /// Squared norms of the rows of `jbar` not yet used by [`level_rows`].
    nrm: Vec<f64>,
    /// The direction the higher levels leave, when they leave one.
    nullv: Vec<f64>,
    e: Vec<f64>,
    gram: Vec<f64>,
    y1: Vec<f64>,
    y2: Vec<f64>,
    z1: Vec<f64>,
    /// `1/z1` entrywise when the first level's factorisation gave it.
    iz: Vec<f64>,
    z2: Vec<f64>,
    order_s: Vec<usize>,
    da: Vec<f64>,
    db: Vec<f64>,
    d_fix: Vec<f64>,
    sat_cur: Vec<bool>,
    best_sat: Vec<bool>,
    delta: Vec<f64>,
    lo_d: Vec<f64>,
    hi_d: Vec<f64>,
    tab: Vec<f64>,
    basis: Vec<usize>,
    is_basic: Vec<bool>,
    x: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
}

impl Workspace {
    fn new(n: usize, max_rows: usize) -> Self {
        let cols = 2 * n + 1;
        Workspace {
            w: vec![0.0; n * n],
            w_rows: 0,
            w_null: false,
            r: vec![0.0; n * n],
            h: vec![0.0; n],
            g: vec![0.0; n],
            e_fix: vec![0.0; max_rows],
            cost: vec![0.0; cols],
            jbar: vec![0.0; max_rows * n],
            lmat: vec![0.0; max_rows * max_rows],
            used: vec![false; max_rows],
            order: vec![0; max_rows],
            nrm: vec![0.0; max_rows],
            nullv: vec![0.0; n],
            e: vec![0.0; max_rows],
            gram: vec![0.0; n * n],
            y1: vec![0.0; n],
            y2: vec![0.0; n],
            z1: vec![0.0; n],
            iz: vec![0.0; n],
            z2: vec![0.0; n],
            order_s: vec![0; n],
            da: vec![0.0; n],
            db: vec![0.0; n],
            d_fix: vec![0.0; n],
            sat_cur: vec![false; n],
            best_sat: vec![false; n],
            delta: vec![0.0; n],
            lo_d: vec![0.0; n],
            hi_d: vec![0.0; n],
            tab: vec![0.0; n * cols],
            basis: vec![0; n],
            is_basic: vec![false; cols],
            x: vec![0.0; cols],
            lb: vec![0.0; cols],
            ub: vec![0.0; cols],
        }
    }
}

impl SnsSolver {
    /// A solver for n joints, levels of at most `max_rows` rows (≤ n) and at most
    /// `max_levels` levels. The box starts unbounded.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when a size is zero or `max_rows > n`.
    ///
    /// ```
    /// use nullspace::redundancy::sns::SnsSolver;
    /// assert!(SnsSolver::new(7, 6, 3).is_ok());
    /// assert!(SnsSolver::new(7, 8, 3).is_err());
    /// ```
    pub fn new(n: usize, max_rows: usize, max_levels: usize) -> Result<Self> {
        if n == 0 || max_rows == 0 || max_levels == 0 || max_rows > n {
            return Err(Error::OutOfRange {
                what: "SnsSolver::new".into(),
                message: format!(
                    "need n ≥ 1, 1 ≤ max_rows ≤ n and max_levels ≥ 1, got n = {n}, \
                     max_rows = {max_rows}, max_levels = {max_levels}"
                ),
            });
        }
        Ok(SnsSolver {
            n,
            max_rows,
            max_levels,
            rank_tolerance: 1e-10,
            jac: vec![0.0; max_levels * max_rows * n],
            dx: vec![0.0; max_levels * max_rows],
            drift: vec![0.0; max_levels * max_rows],
            has_drift: vec![false; max_levels],
            rows: vec![0; max_levels],
            levels: 0,
            lo: vec![f64::NEG_INFINITY; n],
            hi: vec![f64::INFINITY; n],
            qdot: vec![0.0; n],
            sat: vec![false; max_levels * n],
            reports: vec![SnsLevelReport::default(); max_levels],
            ws: Workspace::new(n, max_rows),
        })
    }

    /// Number of joints.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::sns::SnsSolver::new(7, 6, 3).unwrap().dof(), 7);
    /// ```
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Sets the box `lo ≤ q̇ ≤ hi` (±∞ allowed).
    ///
    /// # Errors
    ///
    /// Wrong lengths, NaN, or `lo_j > hi_j` (named by joint).
    ///
    /// ```
    /// let mut sns = nullspace::redundancy::sns::SnsSolver::new(2, 1, 1).unwrap();
    /// assert!(sns.set_bounds(&[-1.0, -2.0], &[1.0, 2.0]).is_ok());
    /// assert!(sns.set_bounds(&[1.0, -2.0], &[-1.0, 2.0]).is_err());
    /// ```
    pub fn set_bounds(&mut self, lo: &[f64], hi: &[f64]) -> Result<()> {
        super::bounds::check_box(self.n, lo, hi)?;
        self.lo.copy_from_slice(lo);
        self.hi.copy_from_slice(hi);
        Ok(())
    }

    /// Removes every level.
    ///
    /// ```
    /// let mut sns = nullspace::redundancy::sns::SnsSolver::new(2, 1, 1).unwrap();
    /// sns.push_level(&[1.0, 0.0], &[1.0]).unwrap();
    /// sns.clear_levels();
    /// assert_eq!(sns.levels(), 0);
    /// ```
    pub fn clear_levels(&mut self) {
        self.levels = 0;
    }

    /// Number of levels loaded.
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::sns::SnsSolver::new(2, 1, 1).unwrap().levels(), 0);
    /// ```
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Appends a level of lower priority: `jacobian` is m×n row-major, `target` has m entries.
    ///
    /// # Errors
    ///
    /// Too many levels or rows, wrong lengths, non-finite numbers.
    ///
    /// ```
    /// let mut sns = nullspace::redundancy::sns::SnsSolver::new(2, 1, 1).unwrap();
    /// assert!(sns.push_level(&[1.0, 0.0], &[1.0]).is_ok());
    /// assert!(sns.push_level(&[1.0, 0.0], &[1.0]).is_err()); // one level only
    /// ```
    pub fn push_level(&mut self, jacobian: &[f64], target: &[f64]) -> Result<()> {
        let m = target.len();
        if self.levels >= self.max_levels || m == 0 || m > self.max_rows {
            return Err(Error::WorkspaceMismatch {
                what: format!("level {}", self.levels + 1),
                message: format!(
                    "{m} rows; the solver holds {} levels of 1..={} rows",
                    self.max_levels, self.max_rows
                ),
            });
        }
        check_length("level Jacobian (m·n entries)", m * self.n, jacobian.len())?;
        check_finite("level Jacobian", jacobian)?;
        check_finite("level target", target)?;
        let k = self.levels;
        let base = k * self.max_rows * self.n;
        self.jac[base..base + m * self.n].copy_from_slice(jacobian);
        self.dx[k * self.max_rows..k * self.max_rows + m].copy_from_slice(target);
        self.rows[k] = m;
        self.has_drift[k] = false;
        self.levels += 1;
        Ok(())
    }

    /// Appends a level with a drift term d: the level is `J q = s·target − d` (the
    /// acceleration level `J q̈ + J̇q̇ = s ẍ` with `d = J̇q̇`, as sns_ik's `SnsAccIkBase`): the
    /// scale multiplies the target only, so s = 0 asks `J q = −d`, which the box may not
    /// allow (then the level is reported [`infeasible`](SnsLevelReport::infeasible)).
    ///
    /// # Errors
    ///
    /// As [`push_level`](Self::push_level), and a drift of the wrong length or not finite.
    ///
    /// ```
    /// use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
    /// // q̈1 + q̈2 + 1 = s·3 with |q̈_i| ≤ 1: s = 1 fits (q̈1 + q̈2 = 2)
    /// let mut sns = SnsSolver::new(2, 1, 1).unwrap();
    /// sns.set_bounds(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    /// sns.push_level_with_drift(&[1.0, 1.0], &[3.0], &[1.0]).unwrap();
    /// let ddq = sns.solve(SnsVariant::Optimal).unwrap();
    /// assert!((ddq[0] + ddq[1] - 2.0).abs() < 1e-12);
    /// assert_eq!(sns.reports()[0].scale, 1.0);
    /// ```
    pub fn push_level_with_drift(
        &mut self,
        jacobian: &[f64],
        target: &[f64],
        drift: &[f64],
    ) -> Result<()> {
        check_length("level drift", target.len(), drift.len())?;
        check_finite("level drift", drift)?;
        self.push_level(jacobian, target)?;
        let k = self.levels - 1;
        let m = target.len();
        self.drift[k * self.max_rows..k * self.max_rows + m].copy_from_slice(drift);
        self.has_drift[k] = true;
        Ok(())
    }

    /// The solution of the last [`solve`](Self::solve).
    ///
    /// ```
    /// assert_eq!(nullspace::redundancy::sns::SnsSolver::new(2, 1, 1).unwrap().qdot(), &[0.0, 0.0]);
    /// ```
    pub fn qdot(&self) -> &[f64] {
        &self.qdot
    }

    /// Per-level reports of the last solve (one per loaded level).
    ///
    /// ```
    /// assert!(nullspace::redundancy::sns::SnsSolver::new(2, 1, 1).unwrap().reports().is_empty());
    /// ```
    pub fn reports(&self) -> &[SnsLevelReport] {
        &self.reports[..self.levels]
    }

    /// Which joints are at a bound after level k (0-based) of the last solve (empty slice for
    /// a level that does not exist).
    ///
    /// ```
    /// let sns = nullspace::redundancy::sns::SnsSolver::new(2, 1, 1).unwrap();
    /// assert_eq!(sns.saturated(5), &[] as &[bool]);
    /// ```
    pub fn saturated(&self, k: usize) -> &[bool] {
        if k < self.levels {
            &self.sat[k * self.n..(k + 1) * self.n]
        } else {
            &[]
        }
    }

    /// Solves the loaded levels inside the box; never allocates.
    ///
    /// # Errors
    ///
    /// [`Error::WorkspaceMismatch`] when no level is loaded.
    ///
    /// ```
    /// use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
    /// let mut sns = SnsSolver::new(2, 1, 1).unwrap();
    /// sns.push_level(&[1.0, 1.0], &[1.0]).unwrap();
    /// let qdot = sns.solve(SnsVariant::Basic).unwrap(); // unbounded: the minimum-norm solution
    /// assert!((qdot[0] - 0.5).abs() < 1e-15 && (qdot[1] - 0.5).abs() < 1e-15);
    /// ```
    pub fn solve(&mut self, variant: SnsVariant) -> Result<&[f64]> {
        if self.levels == 0 {
            return Err(Error::WorkspaceMismatch {
                what: "SNS solve".into(),
                message: "no level loaded: push a level before solving".into(),
            });
        }
        // one level of n − 1 rows (sns_base): the whole solve on stack arrays
        if self.levels == 1 && self.rows.first() == Some(&(self.n.wrapping_sub(1))) {
            let done = match self.n {
                7 => self.one_level::<7>(),
                6 => self.one_level::<6>(),
                _ => false,
            };
            if done {
                return Ok(&self.qdot);
            }
        }
        for j in 0..self.n {
            self.qdot[j] = clamp_to(0.0, self.lo[j], self.hi[j]);
        }
        self.ws.w_rows = 0;
        self.ws.w_null = false;
        // n = 7 and n = 6 (the common arms) get a copy with n known at compile time: the
        // row loops unroll and their bounds checks go (same arithmetic, same answer)
        for k in 0..self.levels {
            match self.n {
                7 => self.solve_level::<7>(k, variant),
                6 => self.solve_level::<6>(k, variant),
                _ => self.solve_level::<0>(k, variant),
            }
        }
        Ok(&self.qdot)
    }

    /// One level: its rows in the freedom left, the variant, then W grows by the level's rows.
    fn solve_level<const N: usize>(&mut self, k: usize, variant: SnsVariant) {
        let (n, m) = (dim::<N>(self.n), self.rows[k]);
        let jk = &self.jac[k * self.max_rows * n..(k * self.max_rows + m) * n];
        let xk = &self.dx[k * self.max_rows..k * self.max_rows + m];
        let dk = &self.drift[k * self.max_rows..k * self.max_rows + m];
        let drift = self.has_drift[k];
        let ws = &mut self.ws;
        let wr = ws.w_rows;
        // local slices of length n: no bounds checks, no reloads through `self`
        let (lo, hi, qdot) = (&self.lo[..n], &self.hi[..n], &mut self.qdot[..n]);
        for (j, (l, h)) in ws.lo_d[..n].iter_mut().zip(&mut ws.hi_d[..n]).enumerate() {
            (*l, *h) = delta_box(lo[j], hi[j], qdot[j]);
        }
        let mut certified = true;
        let mut infeasible = false;
        // the first level with n − 1 rows (a 6-row task on 7 joints): elimination instead of
        // Gram–Schmidt, and W kept as its null vector (see `one_freedom_first_level`)
        let fast = if wr == 0 && m + 1 == n {
            one_freedom_first_level::<N>(ws, jk, xk, drift.then_some(dk), qdot, n)
        } else {
            None
        };
        let (rank, scale, iterations) = if let Some(lp) = &fast {
            (m, lp.scale, lp.iterations)
        } else {
            let rank = if wr < n {
                project_level::<N>(
                    ws,
                    jk,
                    xk,
                    drift.then_some(dk),
                    qdot,
                    n,
                    self.rank_tolerance,
                )
            } else {
                0 // no freedom left
            };
            let r = wr + rank;
            let (scale, iterations) = if rank == 0 {
                ws.delta.iter_mut().for_each(|x| *x = 0.0);
                (1.0, 0)
            } else {
                // with at most one freedom left the basic variant shares the optimal one's
                // closed form (see the module docs)
                let basic = match variant {
                    SnsVariant::Basic if r + 1 < n => basic_level(ws, n, r, !drift),
                    _ => None,
                };
                // the optimal variant, and the basic one when its saturation heuristic found
                // no feasible point (only possible with a drift term)
                basic.unwrap_or_else(|| {
                    let lp = optimal_level::<N>(ws, n, wr, r, drift);
                    certified = lp.certified;
                    infeasible = lp.infeasible;
                    (lp.scale, lp.iterations)
                })
            };
            (rank, scale, iterations)
        };
        let r = wr + rank;
        let sat = &mut self.sat[k * n..(k + 1) * n];
        let saturated = settle::<N>(qdot, &ws.delta[..n], lo, hi, sat, n);
        if fast.is_some() {
            ws.nullv[..n].copy_from_slice(&ws.z1[..n]);
            ws.w_null = true;
        } else {
            ws.w[wr * n..r * n].copy_from_slice(&ws.r[wr * n..r * n]);
        }
        ws.w_rows = r;
        let (mut res, mut norm) = (0.0, 0.0);
        for i in 0..m {
            let target = if drift { xk[i] - dk[i] } else { xk[i] };
            let d = dot(&jk[i * n..(i + 1) * n], qdot) - target;
            res += d * d;
            norm += target * target;
        }
        let residual = res.sqrt();
        self.reports[k] = SnsLevelReport {
            rows: m,
            rank,
            scale,
            iterations,
            saturated,
            residual,
            achieved: scale >= 1.0 && residual <= 1e-9 * norm.sqrt().max(1.0),
            optimal_certified: certified,
            infeasible,
        };
    }

    /// The whole solve when the only level has n − 1 rows on n = K joints (a 6-row task on 7
    /// joints, sns_base): the steps of [`Self::solve_level`]'s first-level path (q̇_0, the
    /// box of δ, [`lu::factor_and_solve`], [`polygon_lp`], the clamp, the residual) on stack
    /// arrays, with the same arithmetic in the same order, so the same answer. False, with
    /// nothing written, when the factorisation refuses the level or the LP finds no scale
    /// (the general path then runs).
    fn one_level<const K: usize>(&mut self) -> bool {
        let m = K - 1;
        let (Some(lo), Some(hi), Some(jk), Some(xk), Some(dk), Some(&drift)) = (
            self.lo.get(..K),
            self.hi.get(..K),
            self.jac.get(..m * K),
            self.dx.get(..m),
            self.drift.get(..m),
            self.has_drift.first(),
        ) else {
            return false;
        };
        let (mut q, mut lo_d, mut hi_d) = ([0.0f64; K], [0.0f64; K], [0.0f64; K]);
        for j in 0..K {
            q[j] = clamp_to(0.0, lo[j], hi[j]);
            (lo_d[j], hi_d[j]) = delta_box(lo[j], hi[j], q[j]);
        }
        let mut out = lu::OneFreedom::new();
        // without a drift, a = J⁺ e inside the box of δ is the LP's optimum (s = 1, t = 0:
        // every line leaves t = 0 at s = 1, also in rounding, since lo_d ≤ a ≤ hi_d gives
        // lo_d/z_j − a/z_j ≤ 0 ≤ hi_d/z_j − a/z_j for either sign of z_j) and its δ = 1·a +
        // 0·z is a: the walk, z and 1/z are skipped, with the same answer
        let factored = if drift {
            lu::factor_and_solve::<K, true>(jk, xk, dk, &q, [&[], &[]], &mut out)
        } else {
            lu::factor_and_solve::<K, false>(jk, xk, &[], &q, [&lo_d, &hi_d], &mut out)
        };
        let Some(fits) = factored else {
            return false;
        };
        let mut delta = [0.0; K];
        let lp = if fits {
            delta.copy_from_slice(&out.a[..K]);
            LpOutcome {
                scale: 1.0,
                iterations: 1,
                certified: true,
                infeasible: false,
            }
        } else {
            let (mut lc, mut uc, mut sl) = ([0.0; K], [0.0; K], [0.0; K]);
            let lines = Lines {
                lc: &mut lc,
                uc: &mut uc,
                d: &mut sl,
            };
            let abz: [&[f64]; 3] = [&out.a, &out.b, &out.z];
            let lp = if drift {
                polygon_lp::<K, true>(abz, [&lo_d, &hi_d], lines, &mut delta, K, Some(&out.iz))
            } else {
                polygon_lp::<K, false>(abz, [&lo_d, &hi_d], lines, &mut delta, K, Some(&out.iz))
            };
            let Some(lp) = lp else {
                return false;
            };
            lp
        };
        let (Some(qdot), Some(sat), Some(report)) = (
            self.qdot.get_mut(..K),
            self.sat.get_mut(..K),
            self.reports.first_mut(),
        ) else {
            return false;
        };
        qdot.copy_from_slice(&q);
        let saturated = settle::<K>(qdot, &delta, lo, hi, sat, K);
        // nothing after this level reads W (the next solve starts afresh)
        (self.ws.w_null, self.ws.w_rows) = (false, 0);
        let (residual, norm) = level_residual(jk, xk, drift.then_some(dk), qdot, K);
        *report = SnsLevelReport {
            rows: m,
            rank: m,
            scale: lp.scale,
            iterations: lp.iterations,
            saturated,
            residual,
            achieved: lp.scale >= 1.0 && residual <= 1e-9 * norm.sqrt().max(1.0),
            optimal_certified: true,
            infeasible: false,
        };
        true
    }
}

/// `x` clamped to `[lo, hi]` (lo ≤ hi), as `f64::clamp` without its check of the bounds.
#[inline(always)]
fn clamp_to(x: f64, lo: f64, hi: f64) -> f64 {
    let x = if x < lo { lo } else { x };
    if x > hi { hi } else { x }
}

/// The box of δ = q̇ − q from the box of q̇: `(min(lo − q, 0), max(hi − q, 0))` (0 is kept
/// inside it when q is not).
#[inline(always)]
fn delta_box(lo: f64, hi: f64, q: f64) -> (f64, f64) {
    let (l, h) = (lo - q, hi - q);
    (if l < 0.0 { l } else { 0.0 }, if h > 0.0 { h } else { 0.0 })
}

/// q̇ += δ clamped to `[lo, hi]`, a joint within [`BOUND_TOL`] (relative) of a bound set to
/// it exactly and flagged in `sat`; returns the count of flagged joints.
#[inline(always)]
fn settle<const N: usize>(
    qdot: &mut [f64],
    delta: &[f64],
    lo: &[f64],
    hi: &[f64],
    sat: &mut [bool],
    n: usize,
) -> usize {
    let n = dim::<N>(n);
    let (qdot, delta, lo, hi, sat) = (
        &mut qdot[..n],
        &delta[..n],
        &lo[..n],
        &hi[..n],
        &mut sat[..n],
    );
    let mut saturated = 0;
    for j in 0..n {
        let v = clamp_to(qdot[j] + delta[j], lo[j], hi[j]);
        let tol = BOUND_TOL * (1.0 + v.abs());
        let (to_lo, to_hi) = (v - lo[j], hi[j] - v);
        let (at_lo, at_hi) = (to_lo <= tol, to_hi <= tol);
        // a saturated joint sits exactly on its bound (not a rounding away from it); `&`
        // and `|`, not `&&` and `||`: no branches
        let pick_lo = at_lo & (!at_hi | (to_lo <= to_hi));
        qdot[j] = if pick_lo {
            lo[j]
        } else if at_hi {
            hi[j]
        } else {
            v
        };
        let at = at_lo | at_hi;
        sat[j] = at;
        saturated += usize::from(at);
    }
    saturated
}

/// The level's residual `‖J_k q̇ − (ẋ_k − d_k)‖` and the squared norm of its target, the
/// rows of `jk` of length n.
#[inline(always)]
fn level_residual(
    jk: &[f64],
    xk: &[f64],
    drift: Option<&[f64]>,
    qdot: &[f64],
    n: usize,
) -> (f64, f64) {
    let (mut res, mut norm) = (0.0, 0.0);
    for (i, (row, &x)) in jk.chunks_exact(n).zip(xk).enumerate() {
        let target = match drift {
            Some(dk) => x - dk.get(i).copied().unwrap_or(0.0),
            None => x,
        };
        let d = dot(row, qdot) - target;
        res += d * d;
        norm += target * target;
    }
    (res.sqrt(), norm)
}

/// The level's rows in the freedom the higher levels left (`wr < n` rows of W): the
/// projected rows `J̄_k` into `ws.jbar`, their orthonormal rows after W in `ws.r` (by
/// [`level_rows`]), `h = L⁺ e` and, with a drift, `g = L⁺ e_fix`. Returns the rank.
fn project_level<const N: usize>(
    ws: &mut Workspace,
    jk: &[f64],
    xk: &[f64],
    drift: Option<&[f64]>,
    q0: &[f64],
    n: usize,
    rank_tolerance: f64,
) -> usize {
    let n = dim::<N>(n);
    let m = xk.len();
    let wr = ws.w_rows;
    let mut frob = 0.0;
    // the higher levels leave one direction: project onto it instead of off W
    let one_left =
        wr > 0 && wr + 1 == n && (ws.w_null || null_vector::<N>(&ws.w, n, wr, &mut ws.nullv));
    for i in 0..m {
        let row = &jk[i * n..(i + 1) * n];
        // J δ = s·e + e_fix: without drift e = ẋ − J q̇_{k−1}, e_fix = 0; with drift
        // e = ẋ, e_fix = −d − J q_{k−1}
        if let Some(dk) = drift {
            ws.e[i] = xk[i];
            ws.e_fix[i] = -dk[i] - dot(row, q0);
        } else {
            ws.e[i] = xk[i] - dot(row, q0);
        }
        let nn = dot(row, row);
        frob += nn;
        let out = &mut ws.jbar[i * n..(i + 1) * n];
        if one_left {
            // one direction is left: J̄ row = (row · z) z
            let z = &ws.nullv[..n];
            let c = dot(row, z);
            out.iter_mut().zip(z).for_each(|(o, z)| *o = c * z);
            ws.nrm[i] = c * c;
            continue;
        }
        out.copy_from_slice(row);
        // modified Gram–Schmidt against W, twice ("twice is enough", Giraud et al. 2005)
        for _ in 0..2 {
            for p in 0..wr {
                let wp = &ws.w[p * n..(p + 1) * n];
                let c = dot(out, wp);
                out.iter_mut().zip(wp).for_each(|(o, w)| *o -= c * w);
            }
        }
        ws.nrm[i] = if wr > 0 { dot(out, out) } else { nn };
    }
    let tol = rank_tolerance * frob.sqrt().max(f64::MIN_POSITIVE);
    if !ws.w_null {
        ws.r[..wr * n].copy_from_slice(&ws.w[..wr * n]);
    }
    ws.h[..wr].iter_mut().for_each(|x| *x = 0.0);
    let rank = level_rows::<N>(ws, n, m, wr, tol);
    let r = wr + rank;
    ws.g[..r].iter_mut().for_each(|x| *x = 0.0);
    if drift.is_some() && rank > 0 {
        ws.e[..m].copy_from_slice(&ws.e_fix[..m]);
        ws.z1[..rank].copy_from_slice(&ws.h[wr..r]);
        level_rhs(ws, m, wr, rank);
        for t in 0..rank {
            (ws.g[wr + t], ws.h[wr + t]) = (ws.h[wr + t], ws.z1[t]);
        }
    }
    rank
}

/// The joint count: `N` when the caller's copy knows it at compile time (`N > 0`), else `n`.
#[inline(always)]
fn dim<const N: usize>(n: usize) -> usize {
    if N == 0 { n } else { N }
}

#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The level's rows in the freedom left: modified Gram–Schmidt with pivoting on the rows of
/// the projected Jacobian (`ws.jbar`, m×n), `J̄ = L Q` with orthonormal rows Q written after
/// the W rows of `ws.r`, and `h = L⁺ e` (forward substitution when L is square, the normal
/// equations when the level is rank deficient). Rows below `tol` are dropped; returns the
/// rank.
fn level_rows<const N: usize>(
    ws: &mut Workspace,
    n: usize,
    m: usize,
    wr: usize,
    tol: f64,
) -> usize {
    let n = dim::<N>(n);
    // local slices of their used lengths (no bounds checks, no reloads through `ws`)
    let used = &mut ws.used[..m];
    let nrm = &mut ws.nrm[..m];
    let lmat = &mut ws.lmat[..m * m];
    let jbar = &mut ws.jbar[..m * n];
    let order = &mut ws.order[..m];
    used.fill(false);
    lmat.fill(0.0);
    let mut rank = 0;
    while rank < m && wr + rank < n {
        // the pivot by the running squared norms (downdated below), checked exactly
        let mut pick = None;
        let mut best = tol * tol;
        for i in 0..m {
            if !used[i] && nrm[i] > best {
                best = nrm[i];
                pick = Some(i);
            }
        }
        let Some(mut i) = pick else { break };
        let row = &jbar[i * n..(i + 1) * n];
        let mut exact = dot(row, row);
        if exact < 0.5 * best {
            // cancellation in the downdates: recompute every norm and pick again
            pick = None;
            best = tol * tol;
            for k in 0..m {
                let row = &jbar[k * n..(k + 1) * n];
                nrm[k] = dot(row, row);
                if !used[k] && nrm[k] > best {
                    best = nrm[k];
                    pick = Some(k);
                }
            }
            let Some(k) = pick else { break };
            (i, exact) = (k, best);
        }
        if !(exact > tol * tol) {
            break;
        }
        let norm = exact.sqrt();
        let out = (wr + rank) * n;
        let inv = 1.0 / norm;
        let q = &mut ws.r[out..out + n];
        for (d, s) in q.iter_mut().zip(&jbar[i * n..(i + 1) * n]) {
            *d = s * inv;
        }
        let q = &*q;
        used[i] = true;
        order[rank] = i;
        lmat[i * m + rank] = norm;
        for (k, row) in jbar.chunks_exact_mut(n).enumerate() {
            if used[k] {
                continue;
            }
            let c = dot(row, q);
            row.iter_mut().zip(q).for_each(|(a, b)| *a -= c * b);
            lmat[k * m + rank] = c;
            nrm[k] -= c * c;
        }
        rank += 1;
    }
    level_rhs(ws, m, wr, rank);
    rank
}

/// `h[wr..wr + rank] = L⁺ e` for the factor L of [`level_rows`] (forward substitution when
/// L is square, the normal equations when the level is rank deficient).
fn level_rhs(ws: &mut Workspace, m: usize, wr: usize, rank: usize) {
    if rank == m {
        let (order, e, lmat) = (&ws.order[..m], &ws.e[..m], &ws.lmat[..m * m]);
        let h = &mut ws.h[wr..wr + m];
        for t in 0..m {
            let i = order[t];
            let li = &lmat[i * m..(i + 1) * m];
            let mut y = e[i];
            for u in 0..t {
                y -= li[u] * h[u];
            }
            h[t] = y / li[t];
        }
    } else if rank > 0 {
        for a in 0..rank {
            let mut rhs = 0.0;
            for i in 0..m {
                rhs += ws.lmat[i * m + a] * ws.e[i];
            }
            ws.y1[a] = rhs;
            for b in 0..=a {
                let mut g = 0.0;
                for i in 0..m {
                    g += ws.lmat[i * m + a] * ws.lmat[i * m + b];
                }
                ws.gram[a * rank + b] = g;
            }
        }
        if cholesky_in_place(&mut ws.gram, rank) {
            forward_substitute(&ws.gram, rank, &mut ws.y1[..rank]);
            backward_substitute(&ws.gram, rank, &mut ws.y1[..rank]);
        } else {
            ws.y1[..rank].iter_mut().for_each(|x| *x = 0.0);
        }
        ws.h[wr..wr + rank].copy_from_slice(&ws.y1[..rank]);
    }
}

/// The basic SNS loop of one level (ICRA 2012, Alg. 1); leaves the step in `ws.delta`.
/// `zero_fits`: δ = 0 is known feasible (s = 0 without drift). None when no feasible
/// point was found.
fn basic_level(ws: &mut Workspace, n: usize, r: usize, zero_fits: bool) -> Option<(f64, usize)> {
    ws.sat_cur.iter_mut().for_each(|s| *s = false);
    ws.best_sat.iter_mut().for_each(|s| *s = false);
    ws.delta.iter_mut().for_each(|x| *x = 0.0);
    let mut best = 0.0;
    let mut found = zero_fits;
    let mut iterations = 0;
    for _ in 0..=n {
        iterations += 1;
        if !free_solution(ws, n, r) {
            break;
        }
        let (feasible, critical) = max_scale(ws, n);
        if feasible == Some(1.0) {
            for j in 0..n {
                ws.delta[j] = ws.da[j] + ws.db[j];
            }
            return Some((1.0, iterations));
        }
        if let Some(smax) = feasible
            && (smax > best || !found)
        {
            best = smax;
            found = true;
            for j in 0..n {
                ws.delta[j] = smax * ws.da[j] + ws.db[j];
            }
            ws.best_sat.copy_from_slice(&ws.sat_cur);
        }
        let Some((j, upper)) = critical else { break };
        ws.sat_cur[j] = true;
        ws.d_fix[j] = if upper { ws.hi_d[j] } else { ws.lo_d[j] };
    }
    found.then_some((best, iterations))
}

/// With the saturated set fixed, the minimum-norm correction of the free joints
/// `δ(s) = s·da + db`; false when the free joints cannot carry the level's rows.
///
/// `δ_F = R_Fᵀ y`, `R_F R_Fᵀ y = c`: since the rows of R are orthonormal, `R_F R_Fᵀ = I −
/// R_S R_Sᵀ` and by the Woodbury identity `y = c + R_S M⁻¹ R_Sᵀ c` with the small
/// `M = I − R_Sᵀ R_S` (|S|×|S|). When that fails its certificate (R orthonormal only to
/// rounding), the r×r Gram matrix of the free columns is factorised instead.
fn free_solution(ws: &mut Workspace, n: usize, r: usize) -> bool {
    woodbury_solution(ws, n, r) || gram_solution(ws, n, r)
}

/// `y = c + R_S M⁻¹ R_Sᵀ c` for c = h and c = −R_S d_S (see [`free_solution`]).
fn woodbury_solution(ws: &mut Workspace, n: usize, r: usize) -> bool {
    let mut k = 0;
    for j in 0..n {
        if ws.sat_cur[j] {
            ws.order_s[k] = j;
            k += 1;
        }
    }
    for p in 0..r {
        let row = &ws.r[p * n..(p + 1) * n];
        ws.y1[p] = ws.h[p];
        ws.y2[p] = ws.g[p]
            - (0..k)
                .map(|a| row[ws.order_s[a]] * ws.d_fix[ws.order_s[a]])
                .sum::<f64>();
    }
    if k > 0 {
        for a in 0..k {
            for b in 0..=a {
                let (ja, jb) = (ws.order_s[a], ws.order_s[b]);
                let mut g = if a == b { 1.0 } else { 0.0 };
                for p in 0..r {
                    g -= ws.r[p * n + ja] * ws.r[p * n + jb];
                }
                ws.gram[a * k + b] = g;
            }
        }
        if !cholesky_in_place_with_floor(&mut ws.gram, k, GRAM_PIVOT_FLOOR) {
            return false;
        }
        for a in 0..k {
            let ja = ws.order_s[a];
            let (mut t1, mut t2) = (0.0, 0.0);
            for p in 0..r {
                t1 += ws.r[p * n + ja] * ws.y1[p];
                t2 += ws.r[p * n + ja] * ws.y2[p];
            }
            ws.z1[a] = t1;
            ws.z2[a] = t2;
        }
        for z in [&mut ws.z1, &mut ws.z2] {
            forward_substitute(&ws.gram, k, &mut z[..k]);
            backward_substitute(&ws.gram, k, &mut z[..k]);
        }
        for p in 0..r {
            for a in 0..k {
                let rj = ws.r[p * n + ws.order_s[a]];
                ws.y1[p] += rj * ws.z1[a];
                ws.y2[p] += rj * ws.z2[a];
            }
        }
    }
    free_step(ws, n, r)
}

/// The same solution from the r×r Gram matrix `R_F R_Fᵀ` (see [`free_solution`]).
fn gram_solution(ws: &mut Workspace, n: usize, r: usize) -> bool {
    for p in 0..r {
        let rp = &ws.r[p * n..(p + 1) * n];
        for q in 0..=p {
            let rq = &ws.r[q * n..(q + 1) * n];
            let mut g = 0.0;
            let mut fixed = 0.0;
            for j in 0..n {
                if !ws.sat_cur[j] {
                    g += rp[j] * rq[j];
                }
            }
            ws.gram[p * r + q] = g;
            if q == p {
                for j in 0..n {
                    if ws.sat_cur[j] {
                        fixed += rp[j] * ws.d_fix[j];
                    }
                }
                ws.y1[p] = ws.h[p];
                ws.y2[p] = ws.g[p] - fixed;
            }
        }
    }
    if !cholesky_in_place_with_floor(&mut ws.gram, r, GRAM_PIVOT_FLOOR) {
        return false;
    }

    forward_substitute(&ws.gram, r, &mut ws.y1[..r]);
    backward_substitute(&ws.gram, r, &mut ws.y1[..r]);
    forward_substitute(&ws.gram, r, &mut ws.y2[..r]);
    backward_substitute(&ws.gram, r, &mut ws.y2[..r]);
    free_step(ws, n, r)
}

/// `da = R_Fᵀ y1`, `db = R_Fᵀ y2` (and d_S on the saturated joints), checked.
fn free_step(ws: &mut Workspace, n: usize, r: usize) -> bool {
    for j in 0..n {
        if ws.sat_cur[j] {
            ws.da[j] = 0.0;
            ws.db[j] = ws.d_fix[j];
        } else {
            let (mut a, mut b) = (0.0, 0.0);
            for p in 0..r {
                a += ws.r[p * n + j] * ws.y1[p];
                b += ws.r[p * n + j] * ws.y2[p];
            }
            ws.da[j] = a;
            ws.db[j] = b;
        }
    }
    // the certificate: R·da = h and R·db = g (a nearly singular R_F fails it)
    let scale = 1.0 + ws.h[..r].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (0..r).all(|p| {
        let row = &ws.r[p * n..(p + 1) * n];
        (dot(row, &ws.da) - ws.h[p]).abs() <= 1e-10 * scale
            && (dot(row, &ws.db) - ws.g[p]).abs()
                <= 1e-10 * (1.0 + ws.db.iter().fold(0.0f64, |m, x| m.max(x.abs())))
    })
}

/// The largest s ∈ [0, 1] with `lo_d ≤ s·da + db ≤ hi_d` on the free joints (None when no s
/// in [0, 1] fits), and the critical joint with the side it crosses (true = upper): the
/// joint whose own interval of s ends first (as sns_ik's `getTaskScalingFactor`), or a joint
/// the level does not move that is outside its bounds.
fn max_scale(ws: &Workspace, n: usize) -> (Option<f64>, Option<(usize, bool)>) {
    let (mut smin, mut smax) = (0.0f64, f64::INFINITY);
    let mut critical = None;
    let mut stuck = None;
    for j in 0..n {
        if ws.sat_cur[j] {
            continue;
        }
        let (a, b) = (ws.da[j], ws.db[j]);
        let (l, u) = (ws.lo_d[j] - b, ws.hi_d[j] - b);
        let slack = BOUND_TOL * (1.0 + b.abs());
        if a == 0.0 {
            if l > slack || u < -slack {
                smin = f64::INFINITY;
                stuck = Some((j, u < -slack));
            }
            continue;
        }
        let (from, to, upper) = if a > 0.0 {
            (l / a, u / a, true)
        } else {
            (u / a, l / a, false)
        };
        smin = smin.max(from);
        if to < smax {
            smax = to;
            critical = Some((j, upper));
        }
    }
    let feasible =
        (smin <= smax.min(1.0) + 1e-15 && smax >= 0.0).then(|| smax.min(1.0).max(smin.min(1.0)));
    (feasible, stuck.or(critical))
}

/// What the level's LP gave.
struct LpOutcome {
    scale: f64,
    iterations: usize,
    certified: bool,
    infeasible: bool,
}

/// The level's LP `max s, R δ = s h + g, lo_d ≤ δ ≤ hi_d, 0 ≤ s ≤ 1` by a bounded-variable
/// primal simplex from δ = 0, s = 0 with the artificial basis a = g. Without drift g = 0 and
/// that point is feasible (artificials fixed to zero); with drift, phase 1 first minimises
/// Σ|a_p| (each a_p bounded between 0 and g_p): a positive minimum means no s ∈ [0, 1] fits
/// and δ is the least-violation point. Leaves δ in `ws.delta`.
fn optimal_level<const N: usize>(
    ws: &mut Workspace,
    n: usize,
    wr: usize,
    r: usize,
    drift: bool,
) -> LpOutcome {
    let n = dim::<N>(n);
    if let Some(out) = small_freedom_lp::<N>(ws, n, wr, r) {
        return out;
    }
    if ws.w_null {
        // the simplex needs the rows of W themselves
        complement_rows(&ws.nullv, n, &mut ws.r[..wr * n]);
    }
    // δ0 = Rᵀ g solves R δ0 = g (orthonormal rows); when it is inside the box, δ = δ0 + δ'
    // is the drift-free LP in δ' with the box shifted by δ0 (0 inside it): no phase 1
    if drift && shift_by_minimum_norm_drift(ws, n, r) {
        let out = optimal_level::<N>(ws, n, wr, r, false);
        for j in 0..n {
            ws.delta[j] += ws.z2[j];
        }
        return out;
    }
    let cols = n + 1 + r;
    let s_var = n;
    let max_iterations = 50 * cols;
    let mut iterations = 0;
    for p in 0..r {
        let row = &mut ws.tab[p * cols..(p + 1) * cols];
        row[..n].copy_from_slice(&ws.r[p * n..(p + 1) * n]);
        row[n] = -ws.h[p];
        row[n + 1..].iter_mut().for_each(|x| *x = 0.0);
        row[n + 1 + p] = 1.0;
        ws.basis[p] = n + 1 + p;
    }
    for j in 0..cols {
        ws.x[j] = 0.0;
        ws.is_basic[j] = j > n;
        (ws.lb[j], ws.ub[j]) = if j < n {
            (ws.lo_d[j], ws.hi_d[j])
        } else if j == n {
            (0.0, 1.0)
        } else {
            (0.0, 0.0)
        };
    }
    if drift {
        let (feasible, it) = phase_one(ws, n, r, max_iterations);
        iterations = it;
        if !feasible {
            ws.delta[..n].copy_from_slice(&ws.x[..n]);
            return LpOutcome {
                scale: 0.0,
                iterations,
                certified: iterations < max_iterations,
                infeasible: true,
            };
        }
    }
    let mut optimal = false;
    while iterations < max_iterations {
        let Some((j, dir)) = entering(ws, cols, r, s_var) else {
            optimal = true;
            break;
        };
        iterations += 1;
        simplex_step(ws, cols, r, j, dir);
    }
    ws.delta[..n].copy_from_slice(&ws.x[..n]);
    LpOutcome {
        scale: ws.x[s_var].clamp(0.0, 1.0),
        iterations,
        certified: optimal,
        infeasible: false,
    }
}

/// The level's LP in closed form when the rows leave at most one degree of freedom
/// (`r ≥ n − 1`, the common case of a 6-row task on 7 joints, and of every level below the
/// one that uses the last freedom). With `a = Rᵀh`, `b = Rᵀg` and z a unit vector spanning
/// the null space of R (none when r = n), every δ with `R δ = s h + g` is
/// `δ = s a + b + t z`, and the LP becomes `max s` over the polygon
/// `lo_d ≤ s a + b + t z ≤ hi_d`, `0 ≤ s ≤ 1` in (s, t). Eliminating t (Fourier–Motzkin:
/// every lower bound of t below every upper bound) leaves bounds on s alone, whose
/// smallest upper bound is the optimum. At the optimum, t is the one closest to 0 (the
/// minimum-norm δ: a and b lie in the rows of R, z is orthogonal to them), so a level that
/// fits the box gets the pseudo-inverse solution. None when r < n − 1 or no s ∈ [0, 1]
/// fits (an infeasible drift: the simplex's phase 1 finds the least-violation point).
fn small_freedom_lp<const N: usize>(
    ws: &mut Workspace,
    n: usize,
    wr: usize,
    r: usize,
) -> Option<LpOutcome> {
    let n = dim::<N>(n);
    if r + 1 < n {
        return None;
    }
    // da = Rᵀ h, db = Rᵀ g, row by row (contiguous); the rows of W have h = g = 0
    let (da, db) = (&mut ws.da[..n], &mut ws.db[..n]);
    da.fill(0.0);
    db.fill(0.0);
    for (row, (&hp, &gp)) in ws.r[wr * n..r * n]
        .chunks_exact(n)
        .zip(ws.h[wr..r].iter().zip(&ws.g[wr..r]))
    {
        for ((a, b), &rj) in da.iter_mut().zip(db.iter_mut()).zip(row) {
            *a += rj * hp;
            *b += rj * gp;
        }
    }
    if r < n {
        if !null_vector::<N>(&ws.r, n, r, &mut ws.z1) {
            return None;
        }
    } else {
        ws.z1[..n].iter_mut().for_each(|z| *z = 0.0);
    }
    closed_form_lp::<N>(ws, n, true, false)
}

/// The polygon LP of [`small_freedom_lp`] with `δ = s a + b + t z` given: a, b in
/// `ws.da`, `ws.db`, the unit z (or 0 when no freedom is left) in `ws.z1` and, with `inv_z`,
/// its entrywise inverse in `ws.iz` (else 1/z is taken here); leaves δ in `ws.delta`. None
/// when no s ∈ [0, 1] fits.
fn closed_form_lp<const N: usize>(
    ws: &mut Workspace,
    n: usize,
    drift: bool,
    inv_z: bool,
) -> Option<LpOutcome> {
    let n = dim::<N>(n);
    let iz = inv_z.then_some(&ws.iz[..n]);
    let lines = Lines {
        lc: &mut ws.y1[..n],
        uc: &mut ws.z2[..n],
        d: &mut ws.y2[..n],
    };
    let (da, db, z) = (&ws.da[..n], &ws.db[..n], &ws.z1[..n]);
    let (lo_d, hi_d) = (&ws.lo_d[..n], &ws.hi_d[..n]);
    let delta = &mut ws.delta[..n];
    if drift {
        polygon_lp::<N, true>([da, db, z], [lo_d, hi_d], lines, delta, n, iz)
    } else {
        polygon_lp::<N, false>([da, db, z], [lo_d, hi_d], lines, delta, n, iz)
    }
}

/// The body of [`closed_form_lp`] on slices of length n: `[a, b, z]`, the box `[lo_d, hi_d]`
/// of δ, the lines' storage, δ out (the one-level path of [`SnsSolver::solve`] calls it on
/// stack arrays), and `1/z` when the caller has it (the factorisation's, see `sns_lu.rs`).
#[inline(always)]
fn polygon_lp<const N: usize, const D: bool>(
    abz: [&[f64]; 3],
    box_d: [&[f64]; 2],
    lines: Lines,
    delta: &mut [f64],
    n: usize,
    inv_z: Option<&[f64]>,
) -> Option<LpOutcome> {
    let n = dim::<N>(n);
    let (da, db, z) = (&abz[0][..n], &abz[1][..n], &abz[2][..n]);
    let (lo_d, hi_d) = (&box_d[0][..n], &box_d[1][..n]);
    // The lines of t, per joint: t ≥ lc + d·s, t ≤ uc + d·s (one slope d per joint; ±∞ for
    // none). With z_j ≠ 0 the two bounds of joint j, divided by z_j, are its lower and upper
    // line in the order the sign of z_j gives: their min and max (an infinite bound gives
    // ±∞ either way), one branch-free pass. Without a drift b = 0 and is not read.
    let mut flat = false;
    for j in 0..n {
        let inv = match inv_z {
            Some(iz) => iz[j],
            None => 1.0 / z[j],
        };
        let (l, u) = if D {
            (lo_d[j] - db[j], hi_d[j] - db[j])
        } else {
            (lo_d[j], hi_d[j])
        };
        let (x1, x2) = (l * inv, u * inv);
        lines.lc[j] = if x1 < x2 { x1 } else { x2 };
        lines.uc[j] = if x1 < x2 { x2 } else { x1 };
        lines.d[j] = -da[j] * inv;
        flat |= z[j] == 0.0;
    }
    // bounds on s alone: [0, 1] and, when some joint is not moved by t (z_j = 0), its own
    // bounds (then the pass is redone per joint, the lines of such a joint none)
    let (mut s_lo, mut s_hi) = ((0.0f64, 1.0f64), (1.0f64, 1.0f64)); // s ≥ / ≤ num/den
    let mut ok = true;
    if flat {
        for j in 0..n {
            let (a, b, z) = (da[j], if D { db[j] } else { 0.0 }, z[j]);
            lines.lc[j] = f64::NEG_INFINITY;
            lines.uc[j] = f64::INFINITY;
            lines.d[j] = 0.0;
            if z == 0.0 {
                // lo ≤ s a + b ≤ hi: c + d s ≥ 0 for (hi − b, −a) and (b − lo, a)
                for (c, d) in [(hi_d[j] - b, -a), (b - lo_d[j], a)] {
                    if c.is_finite() {
                        add_s_bound(c, d, &mut s_lo, &mut s_hi, &mut ok);
                    }
                }
                continue;
            }
            let inv = 1.0 / z;
            let (l, u) = if z > 0.0 {
                (lo_d[j], hi_d[j])
            } else {
                (hi_d[j], lo_d[j])
            };
            lines.d[j] = -a * inv;
            if l.is_finite() {
                lines.lc[j] = (l - b) * inv;
            }
            if u.is_finite() {
                lines.uc[j] = (u - b) * inv;
            }
        }
        if !ok || !(s_hi.0 / s_hi.1 >= s_lo.0 / s_lo.1 - 1e-12) {
            return None;
        }
    }
    let (s_min, s_max) = if flat {
        (s_lo.0 / s_lo.1, s_hi.0 / s_hi.1)
    } else {
        (0.0, 1.0)
    };
    // the walk ends on the interval of t at its s (the lines at s): no second pass
    let (s, t_range) = match largest_feasible_scale::<N>(&lines, n, s_min, s_max) {
        Some(Some(found)) => (found.0.clamp(0.0, 1.0), Some((found.1, found.2))),
        Some(None) => return None,
        None => {
            // the walk did not settle (ties, rounding): every pair of lines
            for j in 0..n {
                let (lc, ld) = (lines.lc[j], lines.d[j]);
                if lc == f64::NEG_INFINITY {
                    continue;
                }
                for k in 0..n {
                    let uc = lines.uc[k];
                    if k == j || uc == f64::INFINITY {
                        continue;
                    }
                    add_s_bound(uc - lc, lines.d[k] - ld, &mut s_lo, &mut s_hi, &mut ok);
                }
            }
            let (lo, hi) = (s_lo.0 / s_lo.1, s_hi.0 / s_hi.1);
            if !ok || !(hi >= lo - 1e-12) || !(hi >= -1e-12) {
                return None;
            }
            (hi.clamp(0.0, 1.0), None)
        }
    };
    // t: the interval the box leaves at s, the point closest to 0
    let (t_lo, t_hi) = t_range.unwrap_or_else(|| {
        let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in 0..n {
            let l = lines.lc[j] + lines.d[j] * s;
            let u = lines.uc[j] + lines.d[j] * s;
            t_lo = t_lo.max(l);
            t_hi = t_hi.min(u);
        }
        (t_lo, t_hi)
    });
    let t = if t_lo <= t_hi {
        0.0f64.clamp(t_lo, t_hi)
    } else {
        0.5 * (t_lo + t_hi) // crossed by rounding at a vertex
    };
    for (j, d) in delta[..n].iter_mut().enumerate() {
        *d = if D {
            s * da[j] + db[j] + t * z[j]
        } else {
            s * da[j] + t * z[j]
        };
    }
    Some(LpOutcome {
        scale: s,
        iterations: 1,
        certified: true,
        infeasible: false,
    })
}

/// The lines of t of [`small_freedom_lp`], per joint: `t ≥ lc + d·s`, `t ≤ uc + d·s`.
struct Lines<'a> {
    lc: &'a mut [f64],
    uc: &'a mut [f64],
    d: &'a mut [f64],
}

/// The largest s in `[s_lo, s_hi]` where the lines of t of [`small_freedom_lp`] (lower
/// `lc + d·s`, upper `uc + d·s`) leave room: `F(s) = min upper − max lower ≥ 0`. F is
/// concave and piecewise linear, so Newton's method from `s_hi` on the active pair of lines
/// moves monotonically to the largest root and lands on it exactly after a few pieces.
/// `Some(Some((s, lower, upper)))`: the optimum, with the interval `[lower, upper]` of t
/// the lines leave at it; `Some(None)`: no s fits; None: not settled (the caller falls back
/// to every pair of lines).
fn largest_feasible_scale<const N: usize>(
    lines: &Lines,
    n: usize,
    s_lo: f64,
    s_hi: f64,
) -> Option<Option<(f64, f64, f64)>> {
    let n = dim::<N>(n);
    let (lc, uc, d) = (&lines.lc[..n], &lines.uc[..n], &lines.d[..n]);
    let mut s = s_hi;
    // n ≤ 8 (every fixed-size copy): the lines at s in arrays of 8, their max and min by a
    // tree (max and min are exact: the same values as a scan), the active lines (the first
    // index attaining each, as a scan picks it) looked up only when s has to move
    let small = n <= 8;
    for _ in 0..2 * n + 2 {
        let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
        if small {
            let (mut l8, mut u8) = ([f64::NEG_INFINITY; 8], [f64::INFINITY; 8]);
            for j in 0..n.min(8) {
                l8[j] = lc[j] + d[j] * s;
                u8[j] = uc[j] + d[j] * s;
            }
            for half in [4, 2, 1] {
                for i in 0..half {
                    l8[i] = if l8[i + half] > l8[i] {
                        l8[i + half]
                    } else {
                        l8[i]
                    };
                    u8[i] = if u8[i + half] < u8[i] {
                        u8[i + half]
                    } else {
                        u8[i]
                    };
                }
            }
            (lower, upper) = (l8[0], u8[0]);
        } else {
            for j in 0..n {
                let l = lc[j] + d[j] * s;
                lower = if l > lower { l } else { lower };
                let u = uc[j] + d[j] * s;
                upper = if u < upper { u } else { upper };
            }
        }
        let room = upper - lower;
        if room >= -1e-12 * (1.0 + lower.abs().min(upper.abs())) || room.is_nan() {
            return (!room.is_nan()).then_some(Some((s, lower, upper)));
        }
        // the active pair: the first line attaining each bound (recomputed: the same values)
        let jl = (0..n).find(|&j| lc[j] + d[j] * s == lower).unwrap_or(n);
        let ku = (0..n).find(|&j| uc[j] + d[j] * s == upper).unwrap_or(n);
        let (Some(&uc), Some(&ud), Some(&lc), Some(&ld)) =
            (uc.get(ku), d.get(ku), lc.get(jl), d.get(jl))
        else {
            return None;
        };
        // the active pair's room c + d·s grows to the left only when d < 0
        let d = ud - ld;
        if !(d < 0.0) {
            return Some(None);
        }
        let next = -(uc - lc) / d;
        if !(next < s) {
            return None;
        }
        if next < s_lo - 1e-12 {
            return Some(None);
        }
        s = next.max(s_lo);
    }
    None
}

/// Adds the bound `c + d·s ≥ 0` to the fractions `s ≥ s_lo.0/s_lo.1`, `s ≤ s_hi.0/s_hi.1`
/// (denominators positive; compared by cross-multiplication, without dividing); a `d = 0`
/// bound that fails clears `ok`.
#[inline]
fn add_s_bound(c: f64, d: f64, s_lo: &mut (f64, f64), s_hi: &mut (f64, f64), ok: &mut bool) {
    if d < 0.0 {
        // s ≤ c/(−d)
        if c * s_hi.1 < s_hi.0 * -d {
            *s_hi = (c, -d);
        }
    } else if d > 0.0 {
        // s ≥ −c/d
        if -c * s_lo.1 > s_lo.0 * d {
            *s_lo = (-c, d);
        }
    } else if c < -1e-12 * (1.0 + c.abs()) {
        *ok = false;
    }
}

/// Orthonormal rows spanning the complement of the unit vector z, into `out` (n − 1 rows):
/// the rows other than k of the Householder reflection `H = I − 2 v vᵀ / vᵀv`,
/// `v = z + sign(z_k) e_k`, k the largest entry of z. H is symmetric and orthogonal and
/// `H e_k = −sign(z_k) z`, so its other rows are orthonormal and orthogonal to z.
fn complement_rows(z: &[f64], n: usize, out: &mut [f64]) {
    let z = &z[..n];
    let mut k = 0;
    for (j, v) in z.iter().enumerate() {
        if v.abs() > z[k].abs() {
            k = j;
        }
    }
    let sign = if z[k] >= 0.0 { 1.0 } else { -1.0 };
    // vᵀv = 2 + 2|z_k| for a unit z
    let c = 2.0 / (2.0 + 2.0 * z[k].abs());
    let v = |j: usize| if j == k { z[j] + sign } else { z[j] };
    for (p, row) in out.chunks_exact_mut(n).enumerate() {
        let i = if p < k { p } else { p + 1 };
        let vi = v(i);
        for (j, x) in row.iter_mut().enumerate() {
            *x = f64::from(u8::from(i == j)) - c * vi * v(j);
        }
    }
}

/// The first level when it has m = n − 1 rows and n ≤ 8 (a 6-row task on 7 joints; W is
/// empty): z, `a = J⁺ e` and `b = J⁺ e_fix` from the fixed-size LU factorisation of `Jᵀ`
/// ([`lu::factor_and_solve`]), then the polygon LP of [`small_freedom_lp`] on
/// `δ = s a + b + t z`. Fewer operations than Gram–Schmidt on the rows (which also needs
/// n − 1 square roots; here one). z is left in `ws.z1`: it is all the lower levels need of
/// this level (`ws.w_null`). None, with nothing the general path reads changed, when n > 8,
/// a pivot is below [`lu::PIVOT_FLOOR`] (a rank-deficient or ill-conditioned J) or the LP
/// has no s ∈ [0, 1] (an infeasible drift: the general path's simplex finds the
/// least-violation point).
fn one_freedom_first_level<const N: usize>(
    ws: &mut Workspace,
    jk: &[f64],
    xk: &[f64],
    drift: Option<&[f64]>,
    q0: &[f64],
    n: usize,
) -> Option<LpOutcome> {
    let n = dim::<N>(n);
    let factored = match n {
        2 => first_level_into::<2>(ws, jk, xk, drift, q0),
        3 => first_level_into::<3>(ws, jk, xk, drift, q0),
        4 => first_level_into::<4>(ws, jk, xk, drift, q0),
        5 => first_level_into::<5>(ws, jk, xk, drift, q0),
        6 => first_level_into::<6>(ws, jk, xk, drift, q0),
        7 => first_level_into::<7>(ws, jk, xk, drift, q0),
        8 => first_level_into::<8>(ws, jk, xk, drift, q0),
        _ => false,
    };
    if !factored {
        return None;
    }
    closed_form_lp::<N>(ws, n, drift.is_some(), true)
}

/// [`lu::factor_and_solve`] for K joints, its z, a, b and 1/z into `ws.z1`, `ws.da`,
/// `ws.db`, `ws.iz`;
/// false (nothing written) when it refuses the level.
fn first_level_into<const K: usize>(
    ws: &mut Workspace,
    jk: &[f64],
    xk: &[f64],
    drift: Option<&[f64]>,
    q0: &[f64],
) -> bool {
    let mut out = lu::OneFreedom::new();
    let factored = match drift {
        Some(d) => lu::factor_and_solve::<K, true>(jk, xk, d, q0, [&[], &[]], &mut out),
        None => lu::factor_and_solve::<K, false>(jk, xk, &[], q0, [&[], &[]], &mut out),
    };
    let (Some(_), Some(z), Some(a), Some(b), Some(iz)) = (
        factored,
        ws.z1.get_mut(..K),
        ws.da.get_mut(..K),
        ws.db.get_mut(..K),
        ws.iz.get_mut(..K),
    ) else {
        return false;
    };
    for (dst, src) in [(z, &out.z), (a, &out.a), (b, &out.b), (iz, &out.iz)] {
        dst.iter_mut().zip(src).for_each(|(d, s)| *d = *s);
    }
    true
}

/// A unit vector spanning the null space of the r = n − 1 orthonormal `rows`, into
/// `out`: `e_k − Rᵀ R e_k` for the coordinate k least in the rows;
/// false when R has no null space to rounding (its rows are not independent).
fn null_vector<const N: usize>(rows: &[f64], n: usize, r: usize, out: &mut [f64]) -> bool {
    let n = dim::<N>(n);
    // the column norms of R, accumulated row by row in `out`
    let out = &mut out[..n];
    out.fill(0.0);
    for row in rows[..r * n].chunks_exact(n) {
        out.iter_mut().zip(row).for_each(|(c, w)| *c += w * w);
    }
    let mut best = (f64::INFINITY, 0);
    for (k, &c) in out.iter().enumerate() {
        if c < best.0 {
            best = (c, k);
        }
    }
    // v = e_k − Σ_p R[p][k] R[p]: its squared norm is 1 − best.0 ≥ 1/n, so one pass is
    // orthogonal to the rows to rounding (a second only where k is nearly in the rows)
    let k = best.1;
    out[..n].iter_mut().for_each(|z| *z = 0.0);
    out[k] = 1.0;
    for p in 0..r {
        let row = &rows[p * n..(p + 1) * n];
        let c = row[k];
        out[..n].iter_mut().zip(row).for_each(|(z, w)| *z -= c * w);
    }
    if best.0 > 0.5 {
        for p in 0..r {
            let row = &rows[p * n..(p + 1) * n];
            let c = dot(row, &out[..n]);
            out[..n].iter_mut().zip(row).for_each(|(z, w)| *z -= c * w);
        }
    }
    let norm = dot(&out[..n], &out[..n]).sqrt();
    if !(norm > 1e-6) {
        return false;
    }
    out[..n].iter_mut().for_each(|z| *z /= norm);
    true
}

/// With δ0 = Rᵀ g in `ws.z2`: when δ0 is inside `[lo_d, hi_d]`, shifts the box by −δ0 and
/// sets g = 0 (returns true); otherwise leaves everything as it was.
fn shift_by_minimum_norm_drift(ws: &mut Workspace, n: usize, r: usize) -> bool {
    for j in 0..n {
        ws.z2[j] = (0..r).map(|p| ws.r[p * n + j] * ws.g[p]).sum();
    }
    let fits = (0..n).all(|j| ws.z2[j] >= ws.lo_d[j] && ws.z2[j] <= ws.hi_d[j]);
    if fits {
        for j in 0..n {
            ws.lo_d[j] = (ws.lo_d[j] - ws.z2[j]).min(0.0);
            ws.hi_d[j] = (ws.hi_d[j] - ws.z2[j]).max(0.0);
        }
        ws.g[..r].iter_mut().for_each(|x| *x = 0.0);
    }
    fits
}

/// Phase 1 of [`optimal_level`]: artificials start at a = g with bounds between 0 and g_p,
/// maximise −Σ sign(g_p) a_p; on success the artificials are fixed at zero. Returns whether
/// the level's LP is feasible, and the iterations.
fn phase_one(ws: &mut Workspace, n: usize, r: usize, max_iterations: usize) -> (bool, usize) {
    let cols = n + 1 + r;
    let mut size = 0.0f64;
    ws.cost[..cols].iter_mut().for_each(|c| *c = 0.0);
    for p in 0..r {
        let (a, g) = (n + 1 + p, ws.g[p]);
        ws.x[a] = g;
        (ws.lb[a], ws.ub[a]) = (g.min(0.0), g.max(0.0));
        ws.cost[a] = if g > 0.0 { -1.0 } else { 1.0 };
        size = size.max(g.abs());
    }
    let mut iterations = 0;
    while iterations < max_iterations {
        let Some((j, dir)) = entering_phase_one(ws, cols, r) else {
            break;
        };
        iterations += 1;
        simplex_step(ws, cols, r, j, dir);
    }
    let violation: f64 = (0..r).map(|p| ws.x[n + 1 + p].abs()).sum();
    if violation > 1e-10 * (1.0 + size) {
        return (false, iterations);
    }
    for p in 0..r {
        let a = n + 1 + p;
        (ws.x[a], ws.lb[a], ws.ub[a]) = (0.0, 0.0, 0.0);
    }
    (true, iterations)
}

/// Bland's rule on the phase-1 objective `ws.cost`.
fn entering_phase_one(ws: &Workspace, cols: usize, r: usize) -> Option<(usize, f64)> {
    for j in 0..cols {
        if ws.is_basic[j] {
            continue;
        }
        let d = ws.cost[j]
            - (0..r)
                .map(|p| ws.cost[ws.basis[p]] * ws.tab[p * cols + j])
                .sum::<f64>();
        if let Some(dir) = improving(ws, j, d) {
            return Some((j, dir));
        }
    }
    None
}

/// The direction in which nonbasic variable j with reduced cost d improves the objective
/// and can still move.
fn improving(ws: &Workspace, j: usize, d: f64) -> Option<f64> {
    if d > 1e-12 && ws.x[j] < ws.ub[j] - BOUND_TOL {
        Some(1.0)
    } else if d < -1e-12 && ws.x[j] > ws.lb[j] + BOUND_TOL {
        Some(-1.0)
    } else {
        None
    }
}

/// Bland's rule: the first nonbasic variable whose move improves s, with its direction.
fn entering(ws: &Workspace, cols: usize, r: usize, s_var: usize) -> Option<(usize, f64)> {
    let s_row = (0..r).find(|&p| ws.basis[p] == s_var);
    for j in 0..cols {
        if ws.is_basic[j] {
            continue;
        }
        let own = if j == s_var { 1.0 } else { 0.0 };
        let d = own - s_row.map_or(0.0, |p| ws.tab[p * cols + j]);
        if let Some(dir) = improving(ws, j, d) {
            return Some((j, dir));
        }
    }
    None
}

/// Moves variable j in direction `dir` as far as the bounds allow (ratio test, ties to the
/// smallest variable index), then pivots or flips its bound.
fn simplex_step(ws: &mut Workspace, cols: usize, r: usize, j: usize, dir: f64) {
    let mut t = if dir > 0.0 {
        ws.ub[j] - ws.x[j]
    } else {
        ws.x[j] - ws.lb[j]
    };
    let mut leave: Option<usize> = None;
    for p in 0..r {
        let alpha = ws.tab[p * cols + j];
        if alpha.abs() <= 1e-11 {
            continue;
        }
        let b = ws.basis[p];
        let rate = -dir * alpha;
        let lim = if rate > 0.0 {
            (ws.ub[b] - ws.x[b]) / rate
        } else {
            (ws.x[b] - ws.lb[b]) / -rate
        }
        .max(0.0);
        let tie = (lim - t).abs() <= 1e-15;
        let better = lim < t - 1e-15 || (tie && leave.is_some_and(|q| b < ws.basis[q]));
        if better {
            t = lim;
            leave = Some(p);
        }
    }
    if !t.is_finite() {
        return;
    }
    ws.x[j] += dir * t;
    for p in 0..r {
        let b = ws.basis[p];
        ws.x[b] -= dir * ws.tab[p * cols + j] * t;
    }
    let Some(p) = leave else { return };
    let b = ws.basis[p];
    // the leaving variable sits exactly at the bound it reached
    ws.x[b] = if (ws.x[b] - ws.ub[b]).abs() < (ws.x[b] - ws.lb[b]).abs() {
        ws.ub[b]
    } else {
        ws.lb[b]
    };
    let pivot = ws.tab[p * cols + j];
    for c in 0..cols {
        ws.tab[p * cols + c] /= pivot;
    }
    for q in 0..r {
        if q == p {
            continue;
        }
        let f = ws.tab[q * cols + j];
        if f != 0.0 {
            for c in 0..cols {
                ws.tab[q * cols + c] -= f * ws.tab[p * cols + c];
            }
        }
    }
    ws.basis[p] = j;
    ws.is_basic[b] = false;
    ws.is_basic[j] = true;
}
