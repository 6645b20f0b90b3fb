//! Constrained forward and inverse dynamics for holonomic constraints `h(q) = 0` with
//! Jacobian `A = ∂h/∂q` (m×n) and drift `Ȧq̇`:
//!
//! ```text
//! B(q) q̈ + n(q, q̇) = u + Aᵀ λ,      A q̈ + γ = 0,    γ = Ȧq̇ (+ 2α A q̇ + β² h, Baumgarte)
//! ```
//!
//! with `n = c + g` (the sign of λ: the constraint force `Aᵀλ` is added to the applied
//! forces u). Two methods, exposed separately, agree to rounding:
//!
//! * **Projection** (the exam's exercise 2; Aghili 2005, De Luca's lecture notes): with the
//!   dynamically consistent pseudoinverse `A_B^# = B⁻¹Aᵀ(A B⁻¹Aᵀ)⁻¹` and the projection
//!   `N = I − Aᵀ (A_B^#)ᵀ`, `B q̈ = N (u − n) − B A_B^# γ`;
//! * **KKT by the Schur complement**: `S = A B⁻¹ Aᵀ`, `λ = −S⁻¹ (A B⁻¹ (u − n) + γ)`,
//!   `q̈ = B⁻¹ (u − n + Aᵀ λ)`.
//!
//! **Redundant constraints** (A rank-deficient, S singular) use the pseudoinverse of S with a
//! relative tolerance: λ is then the minimum-norm multiplier, q̈ is still unique, and the
//! outcome reports the rank. Nothing is ever NaN: a B that is not positive definite is an
//! error naming the problem.
//!
//! **Constrained inverse dynamics**: for an admissible q̈ (`A q̈ + γ = 0`), the minimum-norm
//! input is `u = (I − Aᵀ(AAᵀ)⁺A)(B q̈ + n)`, with `λ = (AAᵀ)⁺ A (B q̈ + n)`.
//!
//! [`ConstrainedSolver::new`] allocates; the solves do not.
//!
//! # Forward dynamics from the state
//!
//! [`ConstrainedSolver::forward_dynamics`] goes from `(q, q̇, u)` to `q̈` and `λ` in one call.
//!
//! **One point held along directions** (the set is a single `PointAtPosition`,
//! `PointOnPlane`, `PointOnLine` or `PointCoordinate`, or such a point feature; m ≤ 3 rows
//! `A = Eᵀ J_p`, with `E = [d_1 … d_m]` and `J_p` the point's linear Jacobian) on a model
//! with q = θ: no joint-space inertia matrix is formed. In world coordinates (no transforms
//! between bodies, see [`crate::dynamics::aba`]):
//!
//! 1. the articulated-body algorithm gives the unconstrained `q̈₀ = B⁻¹ (u − n)`, the body
//!    accelerations and, per joint, `U = I^A S`, `D = Sᵀ U` (`L Lᵀ = D`, `W = U L⁻ᵀ` for a
//!    multi-DoF joint);
//! 2. the point's classical acceleration under `q̈₀` gives the residual
//!    `r = A q̈₀ + Ȧq̇ = Eᵀ (a_b + α_b × p + ω_b × ṗ)` (the body's spatial acceleration
//!    without the gravity offset, `ṗ = v_b + ω_b × p`);
//! 3. `S = A B⁻¹ Aᵀ` (the inverse operational-space inertia of the point, m × m) by the
//!    recursion of Wensing, Featherstone & Orin ("A reduced-order recursive algorithm for the
//!    computation of the operational-space inertia matrix", ICRA 2012) from the point down to
//!    the root: with the rows `R_r` of A as unit forces `(d_r, p × d_r)` at the point, at each
//!    joint on the way `ℓ_r = Sᵀ R_r`,
//!
//!    ```text
//!    S += ℓᵀ D⁻¹ ℓ,        R_r ← R_r − U D⁻¹ ℓ_r      (the force passed on to the parent)
//!    ```
//!
//!    (a k-DoF joint: `y_r = L⁻¹ ℓ_r`, `S += yᵀ y`, `R_r ← R_r − W y_r`);
//! 4. `λ = −S⁻¹ r` (Cholesky, or the pseudoinverse for a rank-deficient S, as
//!    [`ConstrainedSolver::solve_kkt`]);
//! 5. `q̈ = q̈₀ + B⁻¹ Aᵀ λ`: the force `F = Σ λ_r R_r` at the point passed down the same way,
//!    `Δu = Sᵀ F`, `F ← F − U D⁻¹ Δu`, then the third ABA pass on the increments
//!    (`Δθ̈ = D⁻¹ (Δu − Uᵀ Δa_parent)`, `Δa = Δa_parent + S Δθ̈`) over every body
//!    (Featherstone 2008, §7.3: an external force enters the articulated-body bias forces).
//!
//! The cost is one ABA plus a few operations per joint between the point and the root,
//! instead of CRBA, the nonlinear effects, the joint Jacobians and the factorisation of B.
//! The set's `h`, `A` and `Ȧq̇` are filled as by
//! [`crate::constraints::ConstraintSet::evaluate`] (to rounding;
//! `Ȧq̇ = r − A q̈₀`).
//!
//! **Any other set** (or a non-identity coordinate map):
//! [`crate::constraints::ConstraintSet::evaluate`],
//! [`crate::dynamics::mass_matrix_and_nonlinear_effects`] (its forward kinematics skipped
//! when the set left the placements of q) and [`ConstrainedSolver::solve_kkt`].
//!
//! # Examples
//!
//! The exam's exercise 2: the RP robot with its end-effector on the line x = k.
//!
//! ```
//! use nalgebra::Vector3;
//! use nullspace::constrained::ConstrainedSolver;
//! use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
//! use nullspace::{builtin, dynamics, Data};
//! let model = builtin::load("rp-line").unwrap();
//! let mut data = Data::new(&model);
//! let on_line = ConstraintKind::PointCoordinate { frame: "ee".into(), point: Vector3::zeros(), component: 0, value: 0.8 };
//! let mut set = ConstraintSet::new(&model, vec![Constraint::new("x_k", on_line)]).unwrap();
//! let (q, v, u) = ([0.3, 0.8 / 0.3f64.cos()], [0.2, 0.8 * 0.3f64.tan() / 0.3f64.cos() * 0.2], [0.05, -0.3]);
//! set.evaluate(&model, &mut data, &q, &v).unwrap();
//! let (b, n) = dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v).unwrap();
//! let (b, n) = (b.clone(), n.to_vec());
//! let mut solver = ConstrainedSolver::new(2, 1);
//! solver.solve_projection(&b, &n, set.jacobian(), set.adot_qdot(), &u).unwrap();
//! let (qdd, lambda) = (solver.qdd().to_vec(), solver.lambda().to_vec());
//! solver.solve_kkt(&b, &n, set.jacobian(), set.adot_qdot(), &u).unwrap();
//! assert!((qdd[0] - solver.qdd()[0]).abs() < 1e-12 && (lambda[0] - solver.lambda()[0]).abs() < 1e-12);
//! // the motion stays on the line: A q̈ + Ȧq̇ = 0
//! let a = set.jacobian();
//! assert!((a[(0, 0)] * qdd[0] + a[(0, 1)] * qdd[1] + set.adot_qdot()[0]).abs() < 1e-12);
//! ```

mod articulated;

use crate::dynamics::tree_factor::{self, TreePattern};
use crate::linalg::{
    backward_substitute, cholesky_in_place, cholesky_inverse_trace, forward_substitute,
    jacobi_svd_rows,
};
use crate::{Error, NumericError, Result};
use nalgebra::DMatrix;

/// How S = A B⁻¹ Aᵀ (or A Aᵀ) was inverted.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// use nullspace::constrained::ConstrainedSolver;
/// // two masses 1 and 2 kg on a line, tied by q1 + q2 = const (A = [1, 1]), pushed by u = (1, 0)
/// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
/// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let mut solver = ConstrainedSolver::new(2, 1);
/// use nullspace::constrained::SchurInverse;
/// assert_eq!(solver.solve_kkt(&b, &[0.0; 2], &a, &[0.0], &[1.0, 0.0]).unwrap().inverse, SchurInverse::Cholesky);
/// // the same row twice: redundant, S singular
/// let a2 = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
/// let mut two = ConstrainedSolver::new(2, 2);
/// assert_eq!(two.solve_kkt(&b, &[0.0; 2], &a2, &[0.0; 2], &[1.0, 0.0]).unwrap().inverse, SchurInverse::Pseudoinverse);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SchurInverse {
    /// Cholesky: S positive definite and well conditioned.
    Cholesky,
    /// Pseudoinverse by Jacobi SVD (ill-conditioned or redundant constraints).
    Pseudoinverse,
}

/// The outcome of a constrained forward-dynamics solve.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// use nullspace::constrained::ConstrainedSolver;
/// let b = DMatrix::<f64>::identity(2, 2);
/// let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 2.0, 2.0]); // the second row is twice the first
/// let mut solver = ConstrainedSolver::new(2, 2);
/// let report = solver.solve_kkt(&b, &[0.0; 2], &a, &[0.0; 2], &[1.0, 0.0]).unwrap();
/// assert_eq!((report.rank, report.rows), (1, 2));
/// assert!(report.redundant() && report.sigma_min < 1e-9);
/// // q̈ is still unique: (½, −½)
/// assert!((solver.qdd()[0] - 0.5).abs() < 1e-12 && (solver.qdd()[1] + 0.5).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedReport {
    /// Rank of S (m when the constraints are independent).
    pub rank: usize,
    /// Rows m.
    pub rows: usize,
    /// Smallest singular value of S = A B⁻¹ Aᵀ (with the Cholesky path: a certified lower
    /// bound).
    pub sigma_min: f64,
    /// How S was inverted.
    pub inverse: SchurInverse,
}

impl ConstrainedReport {
    /// True when some constraint rows are redundant (S rank-deficient).
    ///
    /// ```
    /// use nalgebra::DMatrix;
    /// use nullspace::constrained::ConstrainedSolver;
    /// // two masses 1 and 2 kg on a line, tied by q1 + q2 = const (A = [1, 1]), pushed by u = (1, 0)
    /// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
    /// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    /// let mut solver = ConstrainedSolver::new(2, 1);
    /// assert!(!solver.solve_kkt(&b, &[0.0; 2], &a, &[0.0], &[1.0, 0.0]).unwrap().redundant());
    /// ```
    pub fn redundant(&self) -> bool {
        self.rank < self.rows
    }
}

/// Workspace for constrained dynamics with n coordinates and m constraint rows (the
/// equations are in the [module docs](self)). Results stay in it until the next solve.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// use nullspace::constrained::ConstrainedSolver;
/// // two masses 1 and 2 kg on a line, tied by q1 + q2 = const (A = [1, 1]), pushed by u = (1, 0)
/// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
/// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let mut solver = ConstrainedSolver::new(2, 1);
/// solver.solve_kkt(&b, &[0.0; 2], &a, &[0.0], &[1.0, 0.0]).unwrap();
/// // S = A B⁻¹ Aᵀ = 1.5, λ = −S⁻¹ A B⁻¹ u = −2/3, q̈ = B⁻¹ (u + Aᵀλ) = (1/3, −1/3)
/// assert!((solver.schur()[0] - 1.5).abs() < 1e-15);
/// assert!((solver.lambda()[0] + 2.0 / 3.0).abs() < 1e-15);
/// assert!((solver.qdd()[0] - 1.0 / 3.0).abs() < 1e-15 && (solver.qdd()[1] + 1.0 / 3.0).abs() < 1e-15);
/// assert!((solver.constraint_force()[1] + 2.0 / 3.0).abs() < 1e-15); // Aᵀλ
/// assert_eq!(solver.report().rows, 1);
/// assert_eq!(solver.rank_tolerance, 1e-10);
/// ```
#[derive(Debug, Clone)]
pub struct ConstrainedSolver {
    n: usize,
    m: usize,
    /// Relative tolerance of rank decisions on S (σ ≤ tol·σ_max is zero). Default 1e-10.
    pub rank_tolerance: f64,
    lb: Vec<f64>,
    x: Vec<f64>,
    s: Vec<f64>,
    s_work: Vec<f64>,
    s_u: Vec<f64>,
    s_sigma: Vec<f64>,
    y: Vec<f64>,
    r: Vec<f64>,
    lam: Vec<f64>,
    qdd: Vec<f64>,
    force: Vec<f64>,
    /// A_B^# (n×m), after [`ConstrainedSolver::projection_matrices`].
    a_b_pinv: DMatrix<f64>,
    /// N = I − Aᵀ (A_B^#)ᵀ (n×n), after [`ConstrainedSolver::projection_matrices`].
    projector: DMatrix<f64>,
    report: ConstrainedReport,
    /// The ancestors of each velocity when B is a kinematic tree's
    /// ([`ConstrainedSolver::for_model`]); empty: B is factorised dense.
    tree: TreePattern,
    /// Torque increments `Sᵀ F` of [`ConstrainedSolver::forward_dynamics`] (n).
    du: Vec<f64>,
    /// Body acceleration increments of [`ConstrainedSolver::forward_dynamics`] (one per body).
    da: Vec<crate::spatial::Motion>,
}

impl ConstrainedSolver {
    /// [`ConstrainedSolver::new`] for the inertia matrices of `model` (allocates): B is
    /// factorised with the sparsity of the kinematic tree, `B = Lᵀ L` from the last row up
    /// without fill-in (Featherstone 2005; `Σ depth²` instead of `n³/6`, a large saving on a
    /// branched 30–45-DoF robot). The B given to the solves must then be the model's (entries
    /// outside the tree's pattern are not read). A non-identity coordinate map keeps the dense
    /// factorisation.
    ///
    /// ```
    /// use nullspace::constrained::ConstrainedSolver;
    /// use nullspace::{builtin, dynamics, Data};
    /// let model = builtin::load("ur5").unwrap();
    /// let mut data = Data::new(&model);
    /// let (q, v) = ([0.1, -0.5, 0.8, 0.0, 0.3, 0.0], [0.2; 6]);
    /// let (b, n) = dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v).unwrap();
    /// let a = nalgebra::DMatrix::from_row_slice(1, 6, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    /// let (mut tree, mut dense) = (ConstrainedSolver::for_model(&model, 1), ConstrainedSolver::new(6, 1));
    /// tree.solve_kkt(b, n, &a, &[0.0], &[0.0; 6]).unwrap();
    /// dense.solve_kkt(b, n, &a, &[0.0], &[0.0; 6]).unwrap();
    /// assert!(tree.qdd()[0].abs() < 1e-12); // the first joint held
    /// assert!(tree.qdd().iter().zip(dense.qdd()).all(|(x, y)| (x - y).abs() < 1e-9));
    /// ```
    pub fn for_model(model: &crate::model::Model, m: usize) -> Self {
        let mut solver = ConstrainedSolver::new(model.nv(), m);
        if let Some(parents) = crate::dynamics::tree_factor::velocity_parents(model) {
            solver.tree = TreePattern::new(&parents);
            // the packed rows of the factor
            solver.lb = vec![0.0; solver.tree.len()];
        }
        solver.da = vec![crate::spatial::Motion::zero(); model.n_bodies()];
        solver
    }

    /// `x ← B⁻¹ x` with the factor of the last [`ConstrainedSolver::factor`].
    fn solve_b(&self, x: &mut [f64]) {
        if self.tree.is_empty() {
            forward_substitute(&self.lb, self.n, x);
            backward_substitute(&self.lb, self.n, x);
        } else {
            tree_factor::solve(&self.lb, self.n, &self.tree, x);
        }
    }

    /// Buffers for n coordinates and m constraint rows (allocates).
    ///
    /// ```
    /// let solver = nullspace::constrained::ConstrainedSolver::new(7, 3);
    /// assert_eq!(solver.a_b_pinv().shape(), (7, 3));
    /// assert_eq!(solver.projector().shape(), (7, 7));
    /// ```
    pub fn new(n: usize, m: usize) -> Self {
        ConstrainedSolver {
            n,
            m,
            rank_tolerance: 1e-10,
            lb: vec![0.0; n * n],
            x: vec![0.0; n * m],
            s: vec![0.0; m * m],
            s_work: vec![0.0; m * m],
            s_u: vec![0.0; m * m],
            s_sigma: vec![0.0; m],
            y: vec![0.0; n],
            r: vec![0.0; m],
            lam: vec![0.0; m],
            qdd: vec![0.0; n],
            force: vec![0.0; n],
            a_b_pinv: DMatrix::zeros(n, m),
            projector: DMatrix::zeros(n, n),
            report: ConstrainedReport {
                rank: 0,
                rows: m,
                sigma_min: 0.0,
                inverse: SchurInverse::Cholesky,
            },
            tree: TreePattern::default(),
            du: vec![0.0; n],
            da: Vec::new(),
        }
    }

    fn check(
        &self,
        b: &DMatrix<f64>,
        nle: &[f64],
        a: &DMatrix<f64>,
        gamma: &[f64],
        u: &[f64],
    ) -> Result<()> {
        let (n, m) = (self.n, self.m);
        let dim = crate::error::check_length;
        dim("B rows", n, b.nrows())?;
        dim("B columns", n, b.ncols())?;
        dim("n(q, q̇)", n, nle.len())?;
        dim("A rows", m, a.nrows())?;
        dim("A columns", n, a.ncols())?;
        dim("γ = Ȧq̇", m, gamma.len())?;
        dim("u", n, u.len())?;
        for (what, v) in [
            ("B", b.as_slice()),
            ("n(q, q̇)", nle),
            ("A", a.as_slice()),
            ("γ", gamma),
            ("u", u),
        ] {
            crate::error::check_finite(what, v)?;
        }
        Ok(())
    }

    /// Factors B (Cholesky; on the tree's pattern with [`ConstrainedSolver::for_model`]).
    fn factor_b(&mut self, b: &DMatrix<f64>) -> Result<()> {
        let n = self.n;
        let factored = if self.tree.is_empty() {
            for i in 0..n {
                for j in 0..n {
                    self.lb[i * n + j] = b[(i, j)];
                }
            }
            crate::linalg::cholesky::cholesky_rows(&mut self.lb, n, 0.0).map_err(|p| p.index)
        } else {
            tree_factor::factor(&mut self.lb, b.as_slice(), n, &self.tree)
        };
        if let Err(index) = factored {
            return Err(NumericError::SingularInertia {
                element: "inertia matrix B".into(),
                index,
                message: "is not positive definite: some moving bodies have no mass or inertia, so the dynamics are undefined".into(),
            }
            .into());
        }
        Ok(())
    }

    /// Factors B (Cholesky) and forms X = B⁻¹Aᵀ and S = A X.
    fn factor(&mut self, b: &DMatrix<f64>, a: &DMatrix<f64>) -> Result<()> {
        let (n, m) = (self.n, self.m);
        self.factor_b(b)?;
        // X = B⁻¹ Aᵀ, column j from row j of A
        let mut col = std::mem::take(&mut self.y);
        for j in 0..m {
            for i in 0..n {
                col[i] = a[(j, i)];
            }
            self.solve_b(&mut col);
            for i in 0..n {
                self.x[i * m + j] = col[i];
            }
        }
        self.y = col;
        for i in 0..m {
            for j in 0..=i {
                let v: f64 = (0..n).map(|k| a[(i, k)] * self.x[k * m + j]).sum();
                self.s[i * m + j] = v;
                self.s[j * m + i] = v;
            }
        }
        self.invert_s()
    }

    /// Prepares S⁻¹ (Cholesky) or S⁺ (Jacobi SVD) in `s_work`/`s_u`/`s_sigma`. The Cholesky
    /// path is taken when it certifies S well conditioned: with `L Lᵀ = S`,
    /// `1/tr(S⁻¹) ≤ σ_min(S)` and `tr(S⁻¹) = ‖L⁻¹‖²_F` (the report's σ_min is then this lower
    /// bound); otherwise the SVD decides the rank.
    fn invert_s(&mut self) -> Result<()> {
        let m = self.m;
        if m == 0 {
            self.report = ConstrainedReport {
                rank: 0,
                rows: 0,
                sigma_min: 0.0,
                inverse: SchurInverse::Cholesky,
            };
            return Ok(());
        }
        // L⁻¹ into s_u (scratch)
        if let Some(lower) = certified_cholesky(&self.s, m, &mut self.s_work, &mut self.s_u) {
            self.report = ConstrainedReport {
                rank: m,
                rows: m,
                sigma_min: lower,
                inverse: SchurInverse::Cholesky,
            };
            return Ok(());
        }
        self.s_work.copy_from_slice(&self.s);
        jacobi_svd_rows(&mut self.s_work, m, m, &mut self.s_u, &mut self.s_sigma);
        let smax = self.s_sigma.iter().copied().fold(0.0, f64::max);
        let smin = self.s_sigma.iter().copied().fold(f64::INFINITY, f64::min);
        let tol = self.rank_tolerance * smax.max(f64::MIN_POSITIVE);
        let rank = self.s_sigma.iter().filter(|&&s| s > tol).count();
        self.report = ConstrainedReport {
            rank,
            rows: m,
            sigma_min: smin,
            inverse: SchurInverse::Pseudoinverse,
        };
        Ok(())
    }

    /// `λ = S⁻¹ r` (or `S⁺ r`) from the residual held in `r`; `r` is left as scratch.
    fn multipliers_from_residual(&mut self) {
        let mut tmp = std::mem::take(&mut self.lam);
        let mut r = std::mem::take(&mut self.r);
        self.apply_s_inverse(&mut r, &mut tmp);
        self.lam = r;
        self.r = tmp;
    }

    /// The generalized constraint force `Aᵀ λ` into `force`.
    fn store_constraint_force(&mut self, a: &DMatrix<f64>) {
        let (n, m) = (self.n, self.m);
        for i in 0..n {
            self.force[i] = (0..m).map(|j| a[(j, i)] * self.lam[j]).sum();
        }
    }

    /// out = S⁻¹ v (or S⁺ v), in place.
    fn apply_s_inverse(&self, v: &mut [f64], tmp: &mut [f64]) {
        let m = self.m;
        match self.report.inverse {
            SchurInverse::Cholesky => {
                forward_substitute(&self.s_work, m, v);
                backward_substitute(&self.s_work, m, v);
            }
            SchurInverse::Pseudoinverse => {
                // S = U · rows, rows_i = σ_i w_iᵀ; S⁺ v = Σ w_i (u_iᵀ v)/σ_i = Σ row_i (u_iᵀ v)/σ_i²
                let smax = self.s_sigma.iter().copied().fold(0.0, f64::max);
                let tol = self.rank_tolerance * smax.max(f64::MIN_POSITIVE);
                tmp[..m].iter_mut().for_each(|x| *x = 0.0);
                for i in 0..m {
                    let s = self.s_sigma[i];
                    if s <= tol {
                        continue;
                    }
                    let uv: f64 = (0..m).map(|l| self.s_u[l * m + i] * v[l]).sum();
                    for c in 0..m {
                        tmp[c] += self.s_work[i * m + c] * uv / (s * s);
                    }
                }
                v[..m].copy_from_slice(&tmp[..m]);
            }
        }
    }

    /// KKT forward dynamics by the Schur complement: q̈ and λ. `gamma` is Ȧq̇ (plus the
    /// Baumgarte terms when stabilising): `S = A B⁻¹ Aᵀ`, `λ = −S⁻¹ (A B⁻¹ (u − n) + γ)`,
    /// `q̈ = B⁻¹ (u − n + Aᵀ λ)`. Does not allocate.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] for inputs not of the solver's sizes, [`Error::NonFinite`] for
    /// non-finite input, [`crate::NumericError::SingularInertia`] when B is not positive definite.
    ///
    /// ```
    /// use nalgebra::DMatrix;
    /// use nullspace::constrained::ConstrainedSolver;
    /// // two masses 1 and 2 kg on a line, tied by q1 + q2 = const (A = [1, 1]), pushed by u = (1, 0)
    /// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
    /// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    /// let mut solver = ConstrainedSolver::new(2, 1);
    /// let report = solver.solve_kkt(&b, &[0.0; 2], &a, &[0.0], &[1.0, 0.0]).unwrap();
    /// assert_eq!(report.rank, 1);
    /// assert!((solver.qdd()[0] + solver.qdd()[1]).abs() < 1e-15); // A q̈ = −γ = 0
    /// ```
    pub fn solve_kkt(
        &mut self,
        b: &DMatrix<f64>,
        nle: &[f64],
        a: &DMatrix<f64>,
        gamma: &[f64],
        u: &[f64],
    ) -> Result<&ConstrainedReport> {
        self.check(b, nle, a, gamma, u)?;
        if !self.tree.is_empty() {
            self.kkt_on_tree(b, nle, a, gamma, u)?;
            return Ok(&self.report);
        }
        self.factor(b, a)?;
        let (n, m) = (self.n, self.m);
        // y = B⁻¹ (u − n)
        for i in 0..n {
            self.y[i] = u[i] - nle[i];
        }
        let mut y = std::mem::take(&mut self.y);
        self.solve_b(&mut y);
        self.y = y;
        // λ = −S⁻¹ (A y + γ)
        for i in 0..m {
            self.r[i] = -((0..n).map(|k| a[(i, k)] * self.y[k]).sum::<f64>() + gamma[i]);
        }
        self.multipliers_from_residual();
        // q̈ = y + X λ
        for i in 0..n {
            self.qdd[i] = self.y[i] + (0..m).map(|j| self.x[i * m + j] * self.lam[j]).sum::<f64>();
        }
        self.store_constraint_force(a);
        Ok(&self.report)
    }

    /// [`ConstrainedSolver::solve_kkt`] with B factorised on the tree's pattern, `B = Lᵀ L`
    /// (see [`crate::dynamics::tree_factor`]): with `Z = L⁻ᵀ Aᵀ` (held in `x`; zero off the
    /// ancestors of the constrained bodies) and `w = L⁻ᵀ (u − n)`, `S = Zᵀ Z`,
    /// `λ = −S⁻¹ (Zᵀ w + γ)` and `q̈ = L⁻¹ (w + Z λ)`: two half solves on full vectors
    /// instead of m + 1 full ones.
    fn kkt_on_tree(
        &mut self,
        b: &DMatrix<f64>,
        nle: &[f64],
        a: &DMatrix<f64>,
        gamma: &[f64],
        u: &[f64],
    ) -> Result<()> {
        let (n, m) = (self.n, self.m);
        self.factor_b(b)?;
        let a_cols = a.as_slice();
        let mut col = std::mem::take(&mut self.y);
        for j in 0..m {
            for (i, c) in col.iter_mut().enumerate() {
                *c = a_cols[i * m + j];
            }
            tree_factor::solve_lt(&self.lb, n, &self.tree, &mut col);
            for (i, c) in col.iter().enumerate() {
                self.x[i * m + j] = *c;
            }
        }
        for i in 0..m {
            for j in 0..=i {
                let v: f64 = (0..n).map(|k| self.x[k * m + i] * self.x[k * m + j]).sum();
                self.s[i * m + j] = v;
                self.s[j * m + i] = v;
            }
        }
        let inverted = self.invert_s();
        // w = L⁻ᵀ (u − n)
        for i in 0..n {
            col[i] = u[i] - nle[i];
        }
        tree_factor::solve_lt(&self.lb, n, &self.tree, &mut col);
        self.y = col;
        inverted?;
        // λ = −S⁻¹ (Zᵀ w + γ)
        for i in 0..m {
            self.r[i] = -((0..n).map(|k| self.x[k * m + i] * self.y[k]).sum::<f64>() + gamma[i]);
        }
        self.multipliers_from_residual();
        // q̈ = L⁻¹ (w + Z λ)
        for i in 0..n {
            self.qdd[i] = self.y[i] + (0..m).map(|j| self.x[i * m + j] * self.lam[j]).sum::<f64>();
        }
        tree_factor::solve_l(&self.lb, n, &self.tree, &mut self.qdd);
        self.store_constraint_force(a);
        Ok(())
    }

    /// Forms A_B^# = X S⁻¹ and N = I − Aᵀ (A_B^#)ᵀ (after a factorisation).
    fn form_projection(&mut self, a: &DMatrix<f64>) {
        let (n, m) = (self.n, self.m);
        let mut col = vec_take(&mut self.r);
        let mut tmp = vec_take(&mut self.lam);
        for j in 0..m {
            // column j of S⁻¹
            col.iter_mut().for_each(|x| *x = 0.0);
            col[j] = 1.0;
            self.apply_s_inverse(&mut col, &mut tmp);
            for i in 0..n {
                self.a_b_pinv[(i, j)] = (0..m).map(|k| self.x[i * m + k] * col[k]).sum();
            }
        }
        self.r = col;
        self.lam = tmp;
        for i in 0..n {
            for j in 0..n {
                let v: f64 = (0..m).map(|k| a[(k, i)] * self.a_b_pinv[(j, k)]).sum();
                self.projector[(i, j)] = if i == j { 1.0 - v } else { -v };
            }
        }
    }

    /// The exam's projection method: `B q̈ = N (u − n) − B A_B^# γ`, then λ from
    /// `Aᵀλ = B q̈ + n − u` (λ = (A_B^#)ᵀ (B q̈ + n − u)). Agrees with
    /// [`ConstrainedSolver::solve_kkt`] to rounding. Does not allocate.
    ///
    /// # Errors
    ///
    /// As [`ConstrainedSolver::solve_kkt`].
    ///
    /// ```
    /// use nalgebra::DMatrix;
    /// use nullspace::constrained::ConstrainedSolver;
    /// // two masses 1 and 2 kg on a line, tied by q1 + q2 = const (A = [1, 1]), pushed by u = (1, 0)
    /// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
    /// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    /// let mut solver = ConstrainedSolver::new(2, 1);
    /// solver.solve_projection(&b, &[0.0; 2], &a, &[0.0], &[1.0, 0.0]).unwrap();
    /// assert!((solver.qdd()[0] - 1.0 / 3.0).abs() < 1e-15 && (solver.lambda()[0] + 2.0 / 3.0).abs() < 1e-15);
    /// ```
    pub fn solve_projection(
        &mut self,
        b: &DMatrix<f64>,
        nle: &[f64],
        a: &DMatrix<f64>,
        gamma: &[f64],
        u: &[f64],
    ) -> Result<&ConstrainedReport> {
        self.check(b, nle, a, gamma, u)?;
        self.factor(b, a)?;
        self.form_projection(a);
        let (n, m) = (self.n, self.m);
        // rhs = N (u − n) − B A_B^# γ
        for i in 0..n {
            let nu: f64 = (0..n)
                .map(|k| self.projector[(i, k)] * (u[k] - nle[k]))
                .sum();
            let bag: f64 = (0..n)
                .map(|k| {
                    b[(i, k)]
                        * (0..m)
                            .map(|j| self.a_b_pinv[(k, j)] * gamma[j])
                            .sum::<f64>()
                })
                .sum();
            self.y[i] = nu - bag;
        }
        let mut y = std::mem::take(&mut self.y);
        self.solve_b(&mut y);
        self.y = y;
        self.qdd.copy_from_slice(&self.y);
        // λ = (A_B^#)ᵀ (B q̈ + n − u)
        for i in 0..n {
            self.force[i] = (0..n).map(|k| b[(i, k)] * self.qdd[k]).sum::<f64>() + nle[i] - u[i];
        }
        for j in 0..m {
            self.lam[j] = (0..n).map(|i| self.a_b_pinv[(i, j)] * self.force[i]).sum();
        }
        self.store_constraint_force(a);
        Ok(&self.report)
    }

    /// A_B^# = B⁻¹Aᵀ(A B⁻¹Aᵀ)⁻¹ and N = I − Aᵀ (A_B^#)ᵀ for (B, A), without solving.
    ///
    /// # Errors
    ///
    /// As [`ConstrainedSolver::solve_kkt`].
    ///
    /// ```
    /// use nalgebra::DMatrix;
    /// use nullspace::constrained::ConstrainedSolver;
    /// // two masses 1 and 2 kg on a line, tied by q1 + q2 = const (A = [1, 1]), pushed by u = (1, 0)
    /// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
    /// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    /// let mut solver = ConstrainedSolver::new(2, 1);
    /// let (pinv, projector) = solver.projection_matrices(&b, &a).unwrap();
    /// assert!(((&a * pinv)[(0, 0)] - 1.0).abs() < 1e-15); // A A_B^# = I
    /// assert!((projector * a.transpose()).amax() < 1e-15); // N Aᵀ = 0: no work on constraint forces
    /// ```
    pub fn projection_matrices(
        &mut self,
        b: &DMatrix<f64>,
        a: &DMatrix<f64>,
    ) -> Result<(&DMatrix<f64>, &DMatrix<f64>)> {
        let zeros_n = vec![0.0; self.n];
        let zeros_m = vec![0.0; self.m];
        self.check(b, &zeros_n, a, &zeros_m, &zeros_n)?;
        self.factor(b, a)?;
        self.form_projection(a);
        Ok((&self.a_b_pinv, &self.projector))
    }

    /// The B-weighted least-squares correction `out = B⁻¹Aᵀ S⁺ r = A_B^# r` (n), for (B, A):
    /// the smallest step in the kinetic-energy metric with `A out = r` (projections onto the
    /// constraint manifold). Does not allocate.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when `r` is not of length m or `out` of length n; as
    /// [`ConstrainedSolver::solve_kkt`] for B and A.
    ///
    /// ```
    /// use nalgebra::DMatrix;
    /// use nullspace::constrained::ConstrainedSolver;
    /// // two masses 1 and 2 kg on a line, tied by q1 + q2 = const (A = [1, 1]), pushed by u = (1, 0)
    /// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
    /// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    /// let mut solver = ConstrainedSolver::new(2, 1);
    /// let mut step = [0.0; 2];
    /// solver.weighted_correction(&b, &a, &[0.3], &mut step).unwrap();
    /// // A step = r, and the light mass moves twice as far: B⁻¹Aᵀ S⁻¹ r = (0.2, 0.1)
    /// assert!((step[0] - 0.2).abs() < 1e-15 && (step[1] - 0.1).abs() < 1e-15);
    /// ```
    pub fn weighted_correction(
        &mut self,
        b: &DMatrix<f64>,
        a: &DMatrix<f64>,
        r: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        if r.len() != self.m || out.len() != self.n {
            return Err(Error::Dimension {
                what: "correction".into(),
                expected: self.m,
                got: r.len(),
            });
        }
        self.factor(b, a)?;
        let mut v = std::mem::take(&mut self.r);
        let mut tmp = std::mem::take(&mut self.lam);
        v.copy_from_slice(r);
        self.apply_s_inverse(&mut v, &mut tmp);
        for (i, o) in out.iter_mut().enumerate() {
            *o = (0..self.m).map(|j| self.x[i * self.m + j] * v[j]).sum();
        }
        self.r = v;
        self.lam = tmp;
        Ok(())
    }

    /// S = A B⁻¹ Aᵀ (m×m, row-major) of the last solve (the accessors are exercised in the
    /// example of [`ConstrainedSolver`]).
    pub fn schur(&self) -> &[f64] {
        &self.s
    }

    /// q̈ of the last solve.
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// λ of the last solve.
    pub fn lambda(&self) -> &[f64] {
        &self.lam
    }

    /// The constraint force Aᵀλ of the last solve.
    pub fn constraint_force(&self) -> &[f64] {
        &self.force
    }

    /// A_B^# of the last projection solve (or [`ConstrainedSolver::projection_matrices`]).
    ///
    /// ```
    /// use nalgebra::DMatrix;
    /// let mut solver = nullspace::constrained::ConstrainedSolver::new(2, 1);
    /// let (b, a) = (DMatrix::<f64>::identity(2, 2), DMatrix::from_row_slice(1, 2, &[1.0, 0.0]));
    /// solver.solve_projection(&b, &[0.0; 2], &a, &[0.0], &[0.0; 2]).unwrap();
    /// assert_eq!(solver.a_b_pinv()[(0, 0)], 1.0); // B = I: A_B^# = A⁺ = Aᵀ
    /// ```
    pub fn a_b_pinv(&self) -> &DMatrix<f64> {
        &self.a_b_pinv
    }

    /// N of the last projection solve (or [`ConstrainedSolver::projection_matrices`]).
    ///
    /// ```
    /// use nalgebra::DMatrix;
    /// let mut solver = nullspace::constrained::ConstrainedSolver::new(2, 1);
    /// let (b, a) = (DMatrix::<f64>::identity(2, 2), DMatrix::from_row_slice(1, 2, &[1.0, 0.0]));
    /// solver.solve_projection(&b, &[0.0; 2], &a, &[0.0], &[0.0; 2]).unwrap();
    /// assert_eq!(solver.projector(), &DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0])); // I − AᵀA
    /// ```
    pub fn projector(&self) -> &DMatrix<f64> {
        &self.projector
    }

    /// The report of the last solve.
    pub fn report(&self) -> &ConstrainedReport {
        &self.report
    }
}

fn vec_take(v: &mut Vec<f64>) -> Vec<f64> {
    std::mem::take(v)
}

/// Constrained inverse dynamics: for q̈ (checked admissible: `|A q̈ + γ| ≤ tol·(1 + |γ|)`),
/// the minimum-norm input `u = (I − Aᵀ(AAᵀ)⁺A)(B q̈ + n)` and `λ = (AAᵀ)⁺ A (B q̈ + n)`
/// (so that `B q̈ + n = u + Aᵀλ`). Returns (u, λ, residual |A q̈ + γ|). Allocates.
///
/// # Errors
///
/// [`Error::Dimension`] for inconsistent sizes, [`Error::OutOfRange`] when q̈ is not
/// admissible.
///
/// # Examples
///
/// ```
/// use nalgebra::DMatrix;
/// let b = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0]));
/// let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// // the motion of the example of ConstrainedSolver, q̈ = (1/3, −1/3)
/// let (u, lambda, residual) =
///     nullspace::constrained::inverse_dynamics(&b, &[0.0; 2], &a, &[0.0], &[1.0 / 3.0, -1.0 / 3.0], 1e-9).unwrap();
/// // B q̈ = (1/3, −2/3) = u + Aᵀλ with u ⟂ A: u = (½, −½), λ = −1/6
/// assert!((u[0] - 0.5).abs() < 1e-15 && (u[1] + 0.5).abs() < 1e-15);
/// assert!((lambda[0] + 1.0 / 6.0).abs() < 1e-15 && residual < 1e-15);
/// assert!(nullspace::constrained::inverse_dynamics(&b, &[0.0; 2], &a, &[0.0], &[1.0, 0.0], 1e-9).is_err());
/// ```
pub fn inverse_dynamics(
    b: &DMatrix<f64>,
    nle: &[f64],
    a: &DMatrix<f64>,
    gamma: &[f64],
    qdd: &[f64],
    tol: f64,
) -> Result<(Vec<f64>, Vec<f64>, f64)> {
    let n = b.nrows();
    let m = a.nrows();
    if b.ncols() != n {
        return Err(Error::Dimension {
            what: "B columns (B must be square)".into(),
            expected: n,
            got: b.ncols(),
        });
    }
    if qdd.len() != n || nle.len() != n || gamma.len() != m || a.ncols() != n {
        return Err(Error::Dimension {
            what: "constrained inverse dynamics inputs".into(),
            expected: n,
            got: qdd.len(),
        });
    }
    for (what, values) in [
        ("B", b.as_slice()),
        ("nle", nle),
        ("A", a.as_slice()),
        ("gamma", gamma),
        ("q̈", qdd),
    ] {
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: what.into(),
                index,
                value,
            });
        }
    }
    let qv = nalgebra::DVector::from_column_slice(qdd);
    let res = (a * &qv + nalgebra::DVector::from_column_slice(gamma)).norm();
    let scale = 1.0 + gamma.iter().map(|x| x * x).sum::<f64>().sqrt();
    if res > tol * scale {
        return Err(Error::OutOfRange {
            what: "q̈".into(),
            message: format!(
                "is not admissible: |A q̈ + Ȧq̇| = {res:.3e} (a constrained robot can only have accelerations with A q̈ + Ȧq̇ = 0)"
            ),
        });
    }
    let tau = b * &qv + nalgebra::DVector::from_column_slice(nle);
    let aat = a * a.transpose();
    let pinv = crate::linalg::pseudo_inverse(&aat, 1e-12 * aat.amax().max(f64::MIN_POSITIVE));
    let lambda = &pinv * (a * &tau);
    let u = &tau - a.transpose() * &lambda;
    Ok((
        u.iter().copied().collect(),
        lambda.iter().copied().collect(),
        res,
    ))
}

/// The Cholesky factor of S (m×m, row-major) into `l` and `L⁻¹` into `linv`, and the
/// certified bound `1/tr(S⁻¹) = 1/‖L⁻¹‖²_F ≤ σ_min(S)`, when S is positive definite and that
/// bound is at least `1e-8 tr(S)` (the test that decides between Cholesky and the SVD);
/// `None` otherwise (`l`, `linv` then hold scratch).
fn certified_cholesky(s: &[f64], m: usize, l: &mut [f64], linv: &mut [f64]) -> Option<f64> {
    let (Some(s), Some(l)) = (s.get(..m * m), l.get_mut(..m * m)) else {
        return None;
    };
    l.copy_from_slice(s);
    let trace: f64 = (0..m).map(|i| s[i * m + i]).sum();
    if !(trace > 0.0 && cholesky_in_place(l, m)) {
        return None;
    }
    let lower = 1.0 / cholesky_inverse_trace(l, m, linv);
    (lower >= 1e-8 * trace).then_some(lower)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn inverse_dynamics_refuses_nan_and_non_square_b() {
        let b = DMatrix::identity(2, 2);
        let a = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let err = inverse_dynamics(&b, &[0.0, 0.0], &a, &[0.0], &[0.0, f64::NAN], 1e-9);
        assert!(matches!(err, Err(Error::NonFinite { .. })), "{err:?}");
        let b3 = DMatrix::identity(2, 3);
        let err = inverse_dynamics(&b3, &[0.0, 0.0], &a, &[0.0], &[0.0, 0.0], 1e-9);
        assert!(matches!(err, Err(Error::Dimension { .. })), "{err:?}");
    }

    fn random_spd(n: usize, rng: &mut SplitMix64) -> DMatrix<f64> {
        let m = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
        &m * m.transpose() + DMatrix::identity(n, n) * 0.5
    }

    #[test]
    fn projection_equals_kkt_and_satisfies_the_constraints() {
        let mut rng = SplitMix64::new(8);
        for (n, m) in [(2, 1), (5, 2), (7, 3)] {
            let b = random_spd(n, &mut rng);
            let a = DMatrix::from_fn(m, n, |_, _| rng.uniform(-1.0, 1.0));
            let nle: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let u: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let g: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let mut s = ConstrainedSolver::new(n, m);
            s.solve_kkt(&b, &nle, &a, &g, &u).unwrap();
            let (q1, l1) = (s.qdd().to_vec(), s.lambda().to_vec());
            s.solve_projection(&b, &nle, &a, &g, &u).unwrap();
            for (x, y) in q1.iter().zip(s.qdd()).chain(l1.iter().zip(s.lambda())) {
                assert!((x - y).abs() < 1e-10);
            }
            let qv = nalgebra::DVector::from_column_slice(&q1);
            let c = &a * &qv + nalgebra::DVector::from_column_slice(&g);
            assert!(c.amax() < 1e-10, "A q̈ + γ = 0");
            // B q̈ + n = u + Aᵀλ
            let lv = nalgebra::DVector::from_column_slice(&l1);
            let r = &b * &qv + nalgebra::DVector::from_column_slice(&nle)
                - nalgebra::DVector::from_column_slice(&u)
                - a.transpose() * lv;
            assert!(r.amax() < 1e-10);
            // A B⁻¹ N = 0
            let binv = b.clone().try_inverse().unwrap();
            let (_, np) = s.projection_matrices(&b, &a).unwrap();
            assert!((&a * &binv * np).amax() < 1e-10);
        }
    }

    #[test]
    fn redundant_constraints_give_a_finite_answer_and_a_diagnostic() {
        let mut rng = SplitMix64::new(9);
        let n = 5;
        let b = random_spd(n, &mut rng);
        let row: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        // the same row twice, and a consistent γ
        let a = DMatrix::from_fn(2, n, |_, c| row[c]);
        let nle = vec![0.3; n];
        let u = vec![-0.1; n];
        let g = vec![0.2, 0.2];
        let mut s = ConstrainedSolver::new(n, 2);
        let rep = s.solve_kkt(&b, &nle, &a, &g, &u).unwrap().clone();
        assert!(rep.redundant() && rep.rank == 1);
        assert!(s.qdd().iter().chain(s.lambda()).all(|x| x.is_finite()));
        let qv = nalgebra::DVector::from_column_slice(s.qdd());
        assert!((&a * &qv + nalgebra::DVector::from_column_slice(&g)).amax() < 1e-10);
        // equal shares of the force (minimum norm)
        assert!((s.lambda()[0] - s.lambda()[1]).abs() < 1e-10);
        // the same as with the single row
        let a1 = DMatrix::from_fn(1, n, |_, c| row[c]);
        let mut s1 = ConstrainedSolver::new(n, 1);
        s1.solve_kkt(&b, &nle, &a1, &[0.2], &u).unwrap();
        for (x, y) in s.qdd().iter().zip(s1.qdd()) {
            assert!((x - y).abs() < 1e-10);
        }
    }

    #[test]
    fn inverse_dynamics_inverts_forward_dynamics() {
        let mut rng = SplitMix64::new(10);
        let (n, m) = (6, 2);
        let b = random_spd(n, &mut rng);
        let a = DMatrix::from_fn(m, n, |_, _| rng.uniform(-1.0, 1.0));
        let nle: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let u: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let g: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut s = ConstrainedSolver::new(n, m);
        s.solve_kkt(&b, &nle, &a, &g, &u).unwrap();
        let (u2, l2, res) = inverse_dynamics(&b, &nle, &a, &g, s.qdd(), 1e-9).unwrap();
        assert!(res < 1e-10);
        // u2 reproduces q̈ through the forward dynamics
        let mut s2 = ConstrainedSolver::new(n, m);
        s2.solve_kkt(&b, &nle, &a, &g, &u2).unwrap();
        for (x, y) in s.qdd().iter().zip(s2.qdd()) {
            assert!((x - y).abs() < 1e-9);
        }
        // and has no component along the constraint forces
        let av = &a * nalgebra::DVector::from_column_slice(&u2);
        assert!(av.amax() < 1e-10);
        assert_eq!(l2.len(), m);
        // an inadmissible q̈ is refused
        assert!(inverse_dynamics(&b, &nle, &a, &g, &vec![1.0; n], 1e-9).is_err());
        // a B that is not positive definite is an error, not NaN
        let bad = DMatrix::zeros(n, n);
        assert!(s.solve_kkt(&bad, &nle, &a, &g, &u).is_err());
    }
}
