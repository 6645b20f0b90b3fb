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
//! acceleration level with `b_k = ẍ_k − J̇_k q̇` (and q̈ in place of q̇).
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
//! A level whose Gram matrix `G = J̄ J̄ᵀ` (J̄ = J_k P_{k−1}) is certified well conditioned
//! goes through a Cholesky factorisation: with `L Lᵀ = G`, `1 / tr(G⁻¹) ≤ σ_min² ≤
//! m / tr(G⁻¹)` and `tr(G⁻¹) = ‖L⁻¹‖²_F`, so the test `1/tr(G⁻¹) ≥ (fast_path_ratio)²·tr(G)`
//! (and `≥ ε²` for the damped method) proves that the level has full rank and needs no
//! damping. Any other level takes a one-sided Jacobi SVD ([`crate::linalg`]), which decides
//! the rank with high relative accuracy.

use crate::linalg::{backward_substitute, cholesky_in_place, forward_substitute, jacobi_svd_rows};
use crate::{Error, Result};

/// How each level is inverted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Moore–Penrose pseudoinverse with a rank tolerance (the exam's eq. (4)).
    #[default]
    Exact,
    /// Damped least squares with singular-value-based variable damping.
    Damped,
}

impl Method {
    /// `exact` or `damped`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Damped => "damped",
        }
    }
}

/// Settings of the priority solver.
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
    /// Checks every field: tolerances positive and finite, weights positive.
    pub fn validate(&self, nv: usize) -> Result<()> {
        let bad = |what: &str, message: String| {
            Err(Error::InvalidArgument {
                what: what.into(),
                message,
            })
        };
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

/// How a level was inverted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factorization {
    /// Certified well conditioned: Cholesky of J̄J̄ᵀ.
    Cholesky,
    /// One-sided Jacobi SVD.
    Svd,
}

/// What one level achieved.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelReport {
    /// Rows of the level.
    pub dim: usize,
    /// Rank of the projected Jacobian J_k P_{k−1} used.
    pub rank: usize,
    /// σ_min of the projected Jacobian (with the Cholesky path: a certified lower bound).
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
/// let (j1, b1) = solver.level_mut(0);
/// j1.copy_from_slice(&[-q[0].sin(), -q[1].sin(), -q[2].sin(), q[0].cos(), q[1].cos(), q[2].cos()]);
/// b1.copy_from_slice(&[0.1, -0.2]);
/// let (j2, b2) = solver.level_mut(1);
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
    /// Per level: J (row-major m×n) and b.
    jac: Vec<Vec<f64>>,
    rhs: Vec<Vec<f64>>,
    /// Column scaling W^{-1/2}.
    scale: Vec<f64>,
    weighted: bool,
    // workspace
    p: Vec<f64>,
    p_is_identity: bool,
    jbar: Vec<f64>,
    jw: Vec<f64>,
    gram: Vec<f64>,
    u: Vec<f64>,
    sigma: Vec<f64>,
    r: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    linv: Vec<f64>,
    reports: Vec<LevelReport>,
}

impl PrioritySolver {
    /// A solver for `n` unknowns and levels of the given row counts.
    pub fn new(n: usize, level_dims: &[usize], settings: PrioritySettings) -> Result<Self> {
        if n == 0 {
            return Err(Error::InvalidArgument {
                what: "priority solver".into(),
                message: "no unknowns (nv = 0)".into(),
            });
        }
        if level_dims.is_empty() || level_dims.contains(&0) {
            return Err(Error::InvalidArgument {
                what: "priority solver".into(),
                message: "every level needs at least one row, and there must be a level".into(),
            });
        }
        settings.validate(n)?;
        let mmax = *level_dims.iter().max().unwrap_or(&1);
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
            p: vec![0.0; n * n],
            p_is_identity: true,
            jbar: vec![0.0; mmax * n],
            jw: vec![0.0; mmax * n],
            gram: vec![0.0; mmax * mmax],
            u: vec![0.0; mmax * mmax],
            sigma: vec![0.0; mmax],
            r: vec![0.0; mmax],
            y: vec![0.0; mmax],
            z: vec![0.0; n],
            linv: vec![0.0; mmax * mmax],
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
    pub fn settings(&self) -> &PrioritySettings {
        &self.settings
    }

    /// Number of levels.
    pub fn n_levels(&self) -> usize {
        self.dims.len()
    }

    /// Level k's Jacobian (row-major, m_k × n) and right-hand side b_k, to fill.
    pub fn level_mut(&mut self, k: usize) -> (&mut [f64], &mut [f64]) {
        (&mut self.jac[k], &mut self.rhs[k])
    }

    /// The reports of the last solve, one per level.
    pub fn reports(&self) -> &[LevelReport] {
        &self.reports
    }

    /// The null-space projector P_K after the last solve (n×n row-major; in the weighted
    /// variables z = W^{1/2} q̇ when weights are set).
    pub fn projector(&self) -> &[f64] {
        &self.p
    }

    /// Solves for `out` (length n). Errors only for a wrong length or non-finite inputs;
    /// singular levels are outcomes, visible in [`PrioritySolver::reports`].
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
        self.p_is_identity = true;
        let last = self.dims.len() - 1;
        for k in 0..self.dims.len() {
            self.solve_level(k, k == last);
        }
        for i in 0..n {
            out[i] = self.scale[i] * self.z[i];
        }
        // achieved task values and residuals, in the original variables
        for k in 0..self.dims.len() {
            let m = self.dims[k];
            let rep = &mut self.reports[k];
            for r in 0..m {
                let a: f64 = (0..n).map(|c| self.jac[k][r * n + c] * out[c]).sum();
                rep.achieved[r] = a;
                rep.residual[r] = self.rhs[k][r] - a;
            }
        }
        Ok(())
    }

    fn solve_level(&mut self, k: usize, last: bool) {
        let n = self.n;
        let m = self.dims[k];
        // J_w = J W^{-1/2}
        let jw = &mut self.jw[..m * n];
        for r in 0..m {
            for c in 0..n {
                jw[r * n + c] =
                    self.jac[k][r * n + c] * if self.weighted { self.scale[c] } else { 1.0 };
            }
        }
        // r = b − J_w z
        for r in 0..m {
            let jz: f64 = (0..n).map(|c| jw[r * n + c] * self.z[c]).sum();
            self.r[r] = self.rhs[k][r] - jz;
        }
        // J̄ = J_w P (P symmetric)
        let jbar = &mut self.jbar[..m * n];
        if self.p_is_identity {
            jbar.copy_from_slice(jw);
        } else {
            for r in 0..m {
                for c in 0..n {
                    jbar[r * n + c] = (0..n).map(|l| jw[r * n + l] * self.p[l * n + c]).sum();
                }
            }
        }
        if !self.try_cholesky(k, last) {
            self.svd_level(k, last);
        }
    }

    /// The certified fast path; false when the level must go through the SVD.
    fn try_cholesky(&mut self, k: usize, last: bool) -> bool {
        let (n, m) = (self.n, self.dims[k]);
        let jbar = &self.jbar[..m * n];
        let g = &mut self.gram[..m * m];
        let mut trace = 0.0;
        for i in 0..m {
            for j in 0..=i {
                let d: f64 = (0..n).map(|c| jbar[i * n + c] * jbar[j * n + c]).sum();
                g[i * m + j] = d;
                g[j * m + i] = d;
            }
            trace += g[i * m + i];
        }
        if !(trace > 0.0) || !cholesky_in_place(g, m) {
            return false;
        }
        // L⁻¹ column by column; tr(G⁻¹) = ‖L⁻¹‖²_F
        let linv = &mut self.linv[..m * m];
        let mut tr_inv = 0.0;
        for c in 0..m {
            for i in 0..m {
                let mut s = if i == c { 1.0 } else { 0.0 };
                for l in c..i {
                    s -= g[i * m + l] * linv[l * m + c];
                }
                let v = if i < c { 0.0 } else { s / g[i * m + i] };
                linv[i * m + c] = v;
                tr_inv += v * v;
            }
        }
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
        // z += J̄ᵀ G⁻¹ r
        let y = &mut self.y[..m];
        y.copy_from_slice(&self.r[..m]);
        forward_substitute(g, m, y);
        backward_substitute(g, m, y);
        for c in 0..n {
            self.z[c] += (0..m).map(|r| jbar[r * n + c] * y[r]).sum::<f64>();
        }
        if !last {
            // P ← P − J̄ᵀ G⁻¹ J̄ = P − Wᵀ W with W = L⁻¹ J̄
            let w = &mut self.jw[..m * n];
            for i in 0..m {
                for c in 0..n {
                    w[i * n + c] = (0..=i).map(|l| linv[i * m + l] * jbar[l * n + c]).sum();
                }
            }
            self.subtract_gram_from_projector(m);
        }
        let rep = &mut self.reports[k];
        rep.rank = m;
        rep.sigma_min = lower_sigma2.sqrt();
        rep.damping = 0.0;
        rep.factorization = Factorization::Cholesky;
        true
    }

    fn svd_level(&mut self, k: usize, last: bool) {
        let (n, m) = (self.n, self.dims[k]);
        // rows of jw ← Uᵀ J̄ = Σ Vᵀ
        let a = &mut self.jw[..m * n];
        a.copy_from_slice(&self.jbar[..m * n]);
        jacobi_svd_rows(a, m, n, &mut self.u[..m * m], &mut self.sigma[..m]);
        let sigma_min = self.sigma[..m]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let tol = self.settings.rank_tolerance;
        let lambda2 = match self.settings.method {
            Method::Exact => 0.0,
            Method::Damped => {
                let eps = self.settings.damping_threshold;
                if sigma_min >= eps {
                    0.0
                } else {
                    (1.0 - (sigma_min / eps).powi(2)) * self.settings.max_damping.powi(2)
                }
            }
        };
        let mut rank = 0;
        for i in 0..m {
            let s = self.sigma[i];
            if s <= tol {
                continue;
            }
            rank += 1;
            // uᵢᵀ r
            let ur: f64 = (0..m).map(|l| self.u[l * m + i] * self.r[l]).sum();
            // z += vᵢ · σ/(σ² + λ²) · uᵢᵀr, with row i of a = σ vᵢᵀ
            let f = ur / (s * s + lambda2);
            for c in 0..n {
                self.z[c] += a[i * n + c] * f;
            }
        }
        if !last && rank > 0 {
            // P ← P − Σ vᵢ vᵢᵀ over σᵢ > tol: scale the kept rows to unit length, zero the others
            for i in 0..m {
                let s = self.sigma[i];
                let f = if s > tol { 1.0 / s } else { 0.0 };
                for c in 0..n {
                    a[i * n + c] *= f;
                }
            }
            self.subtract_gram_from_projector(m);
        }
        let rep = &mut self.reports[k];
        rep.rank = rank;
        rep.sigma_min = sigma_min;
        rep.damping = lambda2.sqrt();
        rep.factorization = Factorization::Svd;
    }

    /// P ← P − Wᵀ W with W the first m rows of `jw`.
    fn subtract_gram_from_projector(&mut self, m: usize) {
        let n = self.n;
        if self.p_is_identity {
            self.p.iter_mut().for_each(|x| *x = 0.0);
            for i in 0..n {
                self.p[i * n + i] = 1.0;
            }
            self.p_is_identity = false;
        }
        let w = &self.jw[..m * n];
        for i in 0..n {
            for j in 0..=i {
                let d: f64 = (0..m).map(|r| w[r * n + i] * w[r * n + j]).sum();
                self.p[i * n + j] -= d;
                if i != j {
                    self.p[j * n + i] -= d;
                }
            }
        }
    }
}
