//! The factors the HQP's active-set iterations update instead of recomputing
//! (see [`super::hqp`]): for a working set W of q linearly independent rows in Rⁿ,
//!
//! ```text
//! W = L Y            L (q×q) lower triangular, Y (q×n) orthonormal rows: range(Wᵀ)
//! Z                  (f×n, f = n − q) orthonormal rows: the null space of W, [Y; Z] orthogonal
//! Rᵀ R = Z H Zᵀ + μ I   R (f×f) upper triangular: the regularised reduced Hessian, H = MᵀM
//! ```
//!
//! - **A constraint a enters W**: with u = Z a, Givens rotations G_j of rows (j, j+1) of Z,
//!   j = 0…f−2, move u into its last entry; the last row of GZ is then a's direction in the
//!   null space and becomes the new row of Y (L's new row is `(Y a, ‖u‖)`). The same
//!   rotations act on the reduced Hessian as `G K Gᵀ`: R ← R Gᵀ (a column rotation, which
//!   leaves one entry below the diagonal) followed by a row rotation that removes it; the
//!   last row and column of R then drop out. O(f (n + f)).
//! - **Constraint t leaves W**: row t of L is deleted and Givens rotations of columns of L
//!   (rows of Y) restore its triangle (Golub & Van Loan, *Matrix Computations*, 4th ed.,
//!   §6.5.2); the last row y of Y leaves range(Wᵀ) and is appended to Z; R gains the column
//!   s, ρ with `Rᵀ s = Z H y`, `ρ² = yᵀ H y + μ − ‖s‖²` (a bordered Cholesky factor).
//!   O(q (q + n) + n²).
//! - **An objective row a enters (leaves) M**: H ± a aᵀ and the rank-one Cholesky update
//!   (downdate) of R with Z a (Golub & Van Loan §6.5.4; Gill, Golub, Murray & Saunders,
//!   *Methods for modifying matrix factorizations*, Math. Comp. 1974). O(f² + n²). A downdate
//!   that would lose positive definiteness to rounding refactors R from H instead.
//!
//! This is the null-space active-set method with a TQ-like factorisation of the working set
//! and an updated Cholesky factor of the reduced Hessian of Gill & Murray, *Numerically
//! stable methods for quadratic programming* (Math. Prog. 1978), and of Nocedal & Wright,
//! *Numerical Optimization*, 2nd ed., §16.5 (updating factorisations). The regularisation
//! μ > 0 keeps K positive definite when the level's Hessian is singular (rank-deficient or
//! short levels): the step `p = −Zᵀ K⁻¹ Z g` is then an exact Newton step in every direction
//! of curvature ≫ μ and no step in flat ones (where the gradient of a least-squares
//! objective has no component); the active-set loop repeats it until the reduced gradient
//! vanishes, so μ changes the path, never the optimum.

/// See the [module docs](self). Every buffer is n×n, row-major with stride n.
#[derive(Debug, Clone)]
pub(crate) struct NullSpaceFactor {
    n: usize,
    /// Null-space dimension f = n − q.
    pub(crate) f: usize,
    /// Rows in the working set.
    pub(crate) q: usize,
    zt: Vec<f64>,
    y: Vec<f64>,
    l: Vec<f64>,
    r: Vec<f64>,
    h: Vec<f64>,
    mu: f64,
    /// Keep R (false: the objective is ½‖x‖², K = I).
    hessian: bool,
    /// R is not built yet (between [`reset`](Self::reset) and
    /// [`refactor`](Self::refactor)): the initial working set skips its updates.
    deferred: bool,
    u: Vec<f64>,
    t1: Vec<f64>,
    w0: Vec<f64>,
    work: Vec<f64>,
}

/// A constraint whose component in the null space is below this (relative to its norm)
/// counts as dependent on the working set.
const DEPENDENT_TOL: f64 = 1e-12;

impl NullSpaceFactor {
    pub(crate) fn new(n: usize) -> Self {
        NullSpaceFactor {
            n,
            f: n,
            q: 0,
            zt: vec![0.0; n * n],
            y: vec![0.0; n * n],
            l: vec![0.0; n * n],
            r: vec![0.0; n * n],
            h: vec![0.0; n * n],
            mu: 0.0,
            hessian: false,
            deferred: true,
            u: vec![0.0; n],
            t1: vec![0.0; n],
            w0: vec![0.0; n],
            work: vec![0.0; n * n],
        }
    }

    /// An empty working set (Z = I) and H = 0; `hessian` false for the objective ½‖x‖².
    /// R is valid only after [`refactor`](Self::refactor).
    pub(crate) fn reset(&mut self, hessian: bool, mu: f64) {
        let n = self.n;
        self.f = n;
        self.q = 0;
        self.hessian = hessian;
        self.deferred = true;
        self.mu = mu;
        self.zt.iter_mut().for_each(|x| *x = 0.0);
        for i in 0..n {
            self.zt[i * n + i] = 1.0;
        }
        self.h.iter_mut().for_each(|x| *x = 0.0);
    }

    /// H += sign · a aᵀ (without touching R).
    pub(crate) fn hessian_rank_one(&mut self, a: &[f64], sign: f64) {
        let n = self.n;
        for i in 0..n {
            let ai = sign * a[i];
            if ai != 0.0 {
                for (h, aj) in self.h[i * n..(i + 1) * n].iter_mut().zip(a) {
                    *h += ai * aj;
                }
            }
        }
    }

    /// R from scratch: the Cholesky factor of Z H Zᵀ + μ I.
    pub(crate) fn refactor(&mut self) {
        self.deferred = false;
        if !self.hessian {
            return;
        }
        let (n, f) = (self.n, self.f);
        // work = Z H (f×n), then K = work Zᵀ into R's upper triangle
        for i in 0..f {
            let zi = &self.zt[i * n..(i + 1) * n];
            let wi = &mut self.work[i * n..(i + 1) * n];
            wi.iter_mut().for_each(|x| *x = 0.0);
            for (k, &zk) in zi.iter().enumerate() {
                if zk != 0.0 {
                    for (w, hk) in wi.iter_mut().zip(&self.h[k * n..(k + 1) * n]) {
                        *w += zk * hk;
                    }
                }
            }
        }
        for i in 0..f {
            for j in i..f {
                let v = dot(&self.work[i * n..(i + 1) * n], &self.zt[j * n..(j + 1) * n]);
                self.r[i * n + j] = v + if i == j { self.mu } else { 0.0 };
            }
        }
        // upper Cholesky K = Rᵀ R in place (row i of R from rows above)
        for i in 0..f {
            let mut d = self.r[i * n + i];
            for k in 0..i {
                d -= self.r[k * n + i] * self.r[k * n + i];
            }
            let d = d.max(self.mu).sqrt();
            self.r[i * n + i] = d;
            for j in i + 1..f {
                let mut s = self.r[i * n + j];
                for k in 0..i {
                    s -= self.r[k * n + i] * self.r[k * n + j];
                }
                self.r[i * n + j] = s / d;
            }
            for j in 0..i {
                self.r[i * n + j] = 0.0;
            }
        }
    }

    /// Adds the constraint row a to W; false (nothing changed) when it is dependent on W.
    pub(crate) fn add_constraint(&mut self, a: &[f64]) -> bool {
        let (n, f, q) = (self.n, self.f, self.q);
        let anorm = dot(a, a).sqrt();
        if f == 0 || !(anorm > 0.0) {
            return false;
        }
        for i in 0..f {
            self.u[i] = dot(&self.zt[i * n..(i + 1) * n], a);
        }
        let unorm = dot(&self.u[..f], &self.u[..f]).sqrt();
        if !(unorm > DEPENDENT_TOL * anorm) {
            return false;
        }
        for j in 0..f - 1 {
            let (uj, uk) = (self.u[j], self.u[j + 1]);
            let rr = norm2(uj, uk);
            if !(rr > 0.0) {
                continue;
            }
            let (c, s) = (uk / rr, uj / rr);
            self.u[j] = 0.0;
            self.u[j + 1] = rr;
            // rows (j, j+1) of Z: new_j = c z_j − s z_{j+1}, new_{j+1} = s z_j + c z_{j+1}
            let (top, rest) = self.zt.split_at_mut((j + 1) * n);
            for (x, y) in top[j * n..].iter_mut().zip(&mut rest[..n]) {
                (*x, *y) = (c * *x - s * *y, s * *x + c * *y);
            }
            if self.hessian && !self.deferred {
                self.rotate_reduced_hessian(j, c, s);
            }
        }
        let last = f - 1;
        let sign = if self.u[last] < 0.0 { -1.0 } else { 1.0 };
        for c in 0..n {
            self.y[q * n + c] = sign * self.zt[last * n + c];
        }
        for t in 0..q {
            self.l[q * n + t] = dot(&self.y[t * n..(t + 1) * n], a);
        }
        self.l[q * n + q] = self.u[last].abs();
        self.q = q + 1;
        self.f = f - 1;
        true
    }

    /// R ← (row rotation) · R Gᵀ for the rotation G of rows (j, j+1) of Z (c, s as in
    /// [`add_constraint`](Self::add_constraint)): R stays upper triangular.
    fn rotate_reduced_hessian(&mut self, j: usize, c: f64, s: f64) {
        let (n, f) = (self.n, self.f);
        let r = &mut self.r;
        // columns j, j+1 (rows 0..=j+1 are the only nonzero ones)
        for i in 0..=j + 1 {
            let (x, y) = (r[i * n + j], r[i * n + j + 1]);
            r[i * n + j] = c * x - s * y;
            r[i * n + j + 1] = s * x + c * y;
        }
        let (x, y) = (r[j * n + j], r[(j + 1) * n + j]);
        let rho = norm2(x, y);
        if !(rho > 0.0) {
            return;
        }
        let (c2, s2) = (x / rho, y / rho);
        for k in j..f {
            let (a, b) = (r[j * n + k], r[(j + 1) * n + k]);
            r[j * n + k] = c2 * a + s2 * b;
            r[(j + 1) * n + k] = c2 * b - s2 * a;
        }
        r[(j + 1) * n + j] = 0.0;
    }

    /// Removes working row t (in insertion order, the later rows shift down).
    pub(crate) fn remove_constraint(&mut self, t: usize) {
        let (n, q) = (self.n, self.q);
        if t >= q {
            return;
        }
        let l = &mut self.l;
        for u in t + 1..q {
            l.copy_within(u * n..u * n + u + 1, (u - 1) * n);
        }
        for j in t..q - 1 {
            let (a, b) = (l[j * n + j], l[j * n + j + 1]);
            let rr = norm2(a, b);
            if !(rr > 0.0) {
                continue;
            }
            let (c, s) = (a / rr, b / rr);
            for i in j..q - 1 {
                let (x, y) = (l[i * n + j], l[i * n + j + 1]);
                l[i * n + j] = c * x + s * y;
                l[i * n + j + 1] = c * y - s * x;
            }
            l[j * n + j + 1] = 0.0;
            let (top, rest) = self.y.split_at_mut((j + 1) * n);
            for (x, y) in top[j * n..].iter_mut().zip(&mut rest[..n]) {
                (*x, *y) = (c * *x + s * *y, c * *y - s * *x);
            }
        }
        // the last row of Y leaves range(Wᵀ): a new null-space direction
        let f = self.f;
        let (yq, zf) = ((q - 1) * n, f * n);
        self.zt[zf..zf + n].copy_from_slice(&self.y[yq..yq + n]);
        self.q = q - 1;
        if self.hessian && !self.deferred {
            self.border_reduced_hessian();
        }
        self.f = f + 1;
    }

    /// R gains the last row and column for the new null direction z_f (f not yet counted).
    fn border_reduced_hessian(&mut self) {
        let (n, f) = (self.n, self.f);
        let zf = &self.zt[f * n..(f + 1) * n];
        for i in 0..n {
            self.t1[i] = dot(&self.h[i * n..(i + 1) * n], zf);
        }
        let delta = dot(zf, &self.t1[..n]) + self.mu;
        for i in 0..f {
            self.u[i] = dot(&self.zt[i * n..(i + 1) * n], &self.t1[..n]);
        }
        // Rᵀ s = k, s stored in column f of R
        let mut ss = 0.0;
        for i in 0..f {
            let mut v = self.u[i];
            for k in 0..i {
                v -= self.r[k * n + i] * self.r[k * n + f];
            }
            let v = v / self.r[i * n + i];
            self.r[i * n + f] = v;
            ss += v * v;
        }
        for j in 0..f {
            self.r[f * n + j] = 0.0;
        }
        self.r[f * n + f] = (delta - ss).max(self.mu).sqrt();
    }

    /// H ± a aᵀ and the matching rank-one update (downdate) of R.
    pub(crate) fn objective_row(&mut self, a: &[f64], sign: f64) {
        self.hessian_rank_one(a, sign);
        if !self.hessian {
            return;
        }
        let (n, f) = (self.n, self.f);
        for i in 0..f {
            self.u[i] = dot(&self.zt[i * n..(i + 1) * n], a);
        }
        if !self.rank_one_factor(sign) {
            // rounding ate the positive definiteness: start R again from H
            self.refactor();
        }
    }

    /// Rᵀ R ± w wᵀ in place, w = self.u (Golub & Van Loan §6.5.4); false when a downdate
    /// would leave a pivot below √(μ/2) (R is then partly updated: refactor).
    fn rank_one_factor(&mut self, sign: f64) -> bool {
        let (n, f) = (self.n, self.f);
        let (r, w) = (&mut self.r, &mut self.u);
        for k in 0..f {
            let rkk = r[k * n + k];
            let d = rkk * rkk + sign * w[k] * w[k];
            if !(d >= self.mu * 0.5) || !(rkk > 0.0) {
                return false;
            }
            let rho = d.sqrt();
            let (c, s) = (rho / rkk, w[k] / rkk);
            r[k * n + k] = rho;
            for j in k + 1..f {
                let rkj = (r[k * n + j] + sign * s * w[j]) / c;
                w[j] = c * w[j] - s * rkj;
                r[k * n + j] = rkj;
            }
        }
        true
    }

    /// p = −Zᵀ K⁻¹ Z g (K = I without a Hessian), unless the point is already stationary
    /// (judged on ‖Z g‖ and on the truncated step, with no component along flat pivots).
    ///
    /// The step taken is the untruncated one: `(Z H Zᵀ + μ I)⁻¹` tends to the
    /// pseudo-inverse as μ → 0 (Tikhonov), so in the flat directions it is the minimum-norm
    /// step (the truncated solve is a basic one, which wanders further and meets more
    /// bounds), up to rounding amplified by 1/μ (≈ 10⁻⁴ of the step: harmless for a
    /// direction, which is why stationarity is judged on the truncated step). Both are
    /// refined twice against the unregularised K − μI, `y ← y + μ K⁻¹ y`: each refinement
    /// divides the error of the damped step by λ/μ in a direction of curvature λ, so one
    /// step lands on the minimiser of the working set.
    ///
    /// Returns true (p not written) when the point is a minimiser on the working set:
    /// `‖Z g‖ ≤ rg_tol` or the truncated step's length `≤ step_tol`.
    pub(crate) fn step(&mut self, g: &[f64], p: &mut [f64], rg_tol: f64, step_tol: f64) -> bool {
        let (n, f) = (self.n, self.f);
        for i in 0..f {
            self.u[i] = dot(&self.zt[i * n..(i + 1) * n], g);
        }
        let rg = dot(&self.u[..f], &self.u[..f]).sqrt();
        if rg <= rg_tol {
            return true;
        }
        if self.hessian {
            self.w0[..f].copy_from_slice(&self.u[..f]);
            self.refined_solve(true);
            if dot(&self.u[..f], &self.u[..f]).sqrt() <= step_tol {
                return true;
            }
            self.u[..f].copy_from_slice(&self.w0[..f]);
            self.refined_solve(false);
        } else if rg <= step_tol {
            return true;
        }
        p[..n].iter_mut().for_each(|x| *x = 0.0);
        for i in 0..f {
            let yi = self.u[i];
            for (x, z) in p[..n].iter_mut().zip(&self.zt[i * n..(i + 1) * n]) {
                *x -= yi * z;
            }
        }
        false
    }

    /// u ← K⁻¹ u refined twice against K − μI (see [`step`](Self::step)).
    fn refined_solve(&mut self, truncate: bool) {
        let f = self.f;
        self.solve_reduced(truncate);
        for _ in 0..2 {
            self.t1[..f].copy_from_slice(&self.u[..f]);
            for i in 0..f {
                self.u[i] *= self.mu;
            }
            self.solve_reduced(truncate);
            for i in 0..f {
                self.u[i] += self.t1[i];
            }
        }
    }

    /// u ← K⁻¹ u through R (f×f); `truncate`: no component along a pivot R_ii² < 2μ, a flat
    /// direction (curvature below μ), the truncated solve of a semidefinite system (a
    /// least-squares gradient has no component there but rounding, which 1/R_ii would
    /// amplify).
    fn solve_reduced(&mut self, truncate: bool) {
        let (n, f) = (self.n, self.f);
        let flat = if truncate { 2.0 * self.mu } else { 0.0 };
        let (r, y) = (&self.r, &mut self.u);
        for i in 0..f {
            let d = r[i * n + i];
            if d * d < flat {
                y[i] = 0.0;
                continue;
            }
            let mut v = y[i];
            for k in 0..i {
                v -= r[k * n + i] * y[k];
            }
            y[i] = v / d;
        }
        for i in (0..f).rev() {
            let d = r[i * n + i];
            if d * d < flat {
                y[i] = 0.0;
                continue;
            }
            let mut v = y[i];
            for k in i + 1..f {
                v -= r[i * n + k] * y[k];
            }
            y[i] = v / d;
        }
    }

    /// The multipliers of the working rows at a minimiser on W: `Lᵀ λ = Y g`, each scaled by
    /// its row's norm (the multiplier of the normalised row).
    pub(crate) fn multipliers(&self, g: &[f64], lam: &mut [f64]) {
        let (n, q) = (self.n, self.q);
        for t in 0..q {
            lam[t] = dot(&self.y[t * n..(t + 1) * n], g);
        }
        for t in (0..q).rev() {
            let mut s = lam[t];
            for u in t + 1..q {
                s -= self.l[u * n + t] * lam[u];
            }
            lam[t] = s / self.l[t * n + t];
        }
        for t in 0..q {
            let lt = &self.l[t * n..t * n + t + 1];
            lam[t] *= dot(lt, lt).sqrt();
        }
    }
}

/// √(a² + b²) for a Givens rotation (the entries are rows of unit or moderate norm, far
/// from overflow; libm's `hypot` costs several times more).
fn norm2(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// `a · b` over the shorter length, with four partial sums (the compiler vectorises it; a
/// single running sum is one dependent add per entry).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for ((s, x), y) in acc.iter_mut().zip(x).zip(y) {
            *s += x * y;
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}
