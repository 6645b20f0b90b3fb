//! Constrained forward dynamics in one call, [`ConstrainedSolver::forward_dynamics`]: from
//! `(q, q̇, u)` to `q̈` and `λ` of the [module equations](super).
//!
//! **One point held along directions** (the set is a single `PointAtPosition`,
//! `PointOnPlane`, `PointOnLine` or `PointCoordinate`, or such a point feature; m ≤ 3 rows
//! `A = Dᵀ J_p`, with `D = [d_1 … d_m]` and `J_p` the point's linear Jacobian) on a model
//! with q = θ: no joint-space inertia matrix is formed. In world coordinates (no transforms
//! between bodies, see [`crate::dynamics::aba`]):
//!
//! 1. the articulated-body algorithm gives the unconstrained `q̈₀ = B⁻¹ (u − n)`, the body
//!    accelerations and, per joint, `U = I^A S`, `D = Sᵀ U` (`L Lᵀ = D`, `W = U L⁻ᵀ` for a
//!    multi-DoF joint);
//! 2. the point's classical acceleration under `q̈₀` gives the residual
//!    `r = A q̈₀ + Ȧq̇ = Dᵀ (a_b + α_b × p + ω_b × ṗ)` (the body's spatial acceleration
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
//! The set's `h`, `A` and `Ȧq̇` are filled as by [`ConstraintSet::evaluate`] (to rounding;
//! `Ȧq̇ = r − A q̈₀`).
//!
//! **Any other set** (or a non-identity coordinate map): [`ConstraintSet::evaluate`],
//! [`crate::dynamics::mass_matrix_and_nonlinear_effects`] (its forward kinematics skipped
//! when the set's left the placements of q) and [`ConstrainedSolver::solve_kkt`].

use super::{ConstrainedReport, ConstrainedSolver};
use crate::constraints::ConstraintSet;
use crate::data::Data;
use crate::error::{NumericError, check_length};
use crate::model::Model;
use crate::spatial::{Force, Motion};
use crate::{Error, Result};
use nalgebra::Vector3;

/// The rows of one point along at most three directions.
struct PointRows {
    m: usize,
    body: usize,
    /// The point, world.
    p: Vector3<f64>,
    /// The rows of A as unit forces `(d_r, p × d_r)` at the point.
    unit: [Force; 3],
    /// `h`.
    h: [f64; 3],
}

impl ConstrainedSolver {
    /// Constrained forward dynamics from the state: `q̈` and `λ` of the
    /// [module equations](super) with `A`, `γ = Ȧq̇` of `set` at `(q, v)` and the inertia
    /// and nonlinear effects of `model`, for the applied forces `u` (length n). Fills the
    /// set's `h`, `A`, `Ȧq̇` too. Results in [`ConstrainedSolver::qdd`],
    /// [`ConstrainedSolver::lambda`] and [`ConstrainedSolver::constraint_force`]; equal (to
    /// rounding) to [`ConstraintSet::evaluate`],
    /// [`crate::dynamics::mass_matrix_and_nonlinear_effects`] and
    /// [`ConstrainedSolver::solve_kkt`] in turn. A point held along directions takes the
    /// articulated-body path of [`articulated`](self) (a fraction of the cost). Does not
    /// allocate (except once, on the first call of a solver made by
    /// [`ConstrainedSolver::new`]).
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when the solver, the set and the model disagree on n or m, or
    /// for inputs of the wrong length; as [`crate::dynamics::aba`] and
    /// [`ConstrainedSolver::solve_kkt`] otherwise.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nullspace::constrained::ConstrainedSolver;
    /// use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    /// use nullspace::{builtin, dynamics, Data};
    /// let model = builtin::load("ur5").unwrap();
    /// let mut data = Data::new(&model);
    /// let held = ConstraintKind::PointAtPosition { frame: "tool0".into(), point: Vector3::zeros(), position: Vector3::zeros() };
    /// let mut set = ConstraintSet::new(&model, vec![Constraint::new("held", held)]).unwrap();
    /// let (q, v, u) = ([0.1, -0.5, 0.8, 0.0, 0.3, 0.0], [0.2; 6], [1.0; 6]);
    /// let mut solver = ConstrainedSolver::for_model(&model, 3);
    /// solver.forward_dynamics(&model, &mut data, &mut set, &q, &v, &u).unwrap();
    /// let (qdd, lambda) = (solver.qdd().to_vec(), solver.lambda().to_vec());
    /// // the same as the three calls
    /// set.evaluate(&model, &mut data, &q, &v).unwrap();
    /// let (b, n) = dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v).unwrap();
    /// solver.solve_kkt(b, n, set.jacobian(), set.adot_qdot(), &u).unwrap();
    /// assert!(qdd.iter().zip(solver.qdd()).all(|(x, y)| (x - y).abs() < 1e-9));
    /// assert!(lambda.iter().zip(solver.lambda()).all(|(x, y)| (x - y).abs() < 1e-9));
    /// ```
    pub fn forward_dynamics(
        &mut self,
        model: &Model,
        data: &mut Data,
        set: &mut ConstraintSet,
        q: &[f64],
        v: &[f64],
        u: &[f64],
    ) -> Result<&ConstrainedReport> {
        check_length("model velocities for this solver", self.n, model.nv())?;
        check_length("constraint rows for this solver", self.m, set.dim())?;
        check_length("u", self.n, u.len())?;
        if model.coordinates.identity && data.check_model(model).is_ok() {
            if let Some(rows) = point_rows(model, set) {
                return self.point_on_tree(model, data, set, rows, (q, v, u));
            }
        }
        set.evaluate(model, data, q, v)?;
        let (b, nle) = crate::dynamics::mass_matrix_and_nonlinear_effects_at(model, data, q, v)?;
        self.solve_kkt(b, nle, set.jacobian(), set.adot_qdot(), u)
    }

    /// The articulated-body path of the [module docs](self), steps 1–5.
    fn point_on_tree(
        &mut self,
        model: &Model,
        data: &mut Data,
        set: &mut ConstraintSet,
        rows: PointRows,
        (q, v, u): (&[f64], &[f64], &[f64]),
    ) -> Result<&ConstrainedReport> {
        crate::dynamics::aba(model, data, q, v, u)?;
        let mut rows = rows;
        rows.place(data, set);
        let nb = model.n_bodies();
        if self.da.len() != nb {
            self.da = vec![Motion::zero(); nb];
        }
        let m = rows.m;
        let ws = &data.dynamics;
        let PointRows {
            body, p, unit, h, ..
        } = rows;
        // 2. r = A q̈₀ + Ȧq̇ from the point's classical acceleration
        let mut r = [0.0; 3];
        if body != 0 {
            let (vb, ab) = (&ws.v[body], &ws.a[body]);
            let pd = vb.lin + vb.ang.cross(&p);
            let acc = ab.lin + model.gravity + ab.ang.cross(&p) + vb.ang.cross(&pd);
            for (x, f) in r.iter_mut().zip(&unit[..m]) {
                *x = f.lin.dot(&acc);
            }
        }
        let (hs, a, drift) = set.rows_mut();
        hs[..m].copy_from_slice(&h[..m]);
        // 3. S from the point to the root; A's columns on the way, and A q̈₀
        let mut s = [[0.0; 3]; 3];
        let mut passed = unit;
        let mut aq = [0.0; 3];
        let mut b = body;
        while b != 0 {
            let joint = &model.joints[b - 1];
            let (c0, k) = (joint.idx_v, joint.model.nv());
            for c in c0..c0 + k {
                let sc = &ws.s[c];
                for (r_, f) in unit[..m].iter().enumerate() {
                    let x = sc.dot(f);
                    a[(r_, c)] = x;
                    aq[r_] += x * ws.ddq[c];
                }
            }
            if k == 1 {
                let (sc, uc, d_inv) = (&ws.s[c0], &ws.aba.u[b], ws.aba.d_inv[b]);
                let mut l = [0.0; 3];
                for (lr, f) in l.iter_mut().zip(&mut passed[..m]) {
                    *lr = sc.dot(f);
                    *f = f.add_scaled(uc, -*lr * d_inv);
                }
                for i in 0..m {
                    for j in 0..=i {
                        s[i][j] += l[i] * l[j] * d_inv;
                    }
                }
            } else {
                let chol = &ws.aba.chol[b];
                let mut y = [[0.0; 6]; 3];
                for (yr, f) in y.iter_mut().zip(&mut passed[..m]) {
                    for c in 0..k {
                        let mut t = ws.s[c0 + c].dot(f);
                        for (lc, yc) in chol[c][..c].iter().zip(&yr[..c]) {
                            t -= lc * yc;
                        }
                        yr[c] = t / chol[c][c];
                    }
                    for (w, yc) in ws.aba.w[c0..c0 + k].iter().zip(&yr[..k]) {
                        *f = f.add_scaled(w, -yc);
                    }
                }
                for i in 0..m {
                    for j in 0..=i {
                        s[i][j] += (0..k).map(|c| y[i][c] * y[j][c]).sum::<f64>();
                    }
                }
            }
            b = joint.parent;
        }
        for (d, (x, y)) in drift.iter_mut().zip(r.iter().zip(&aq)).take(m) {
            *d = x - y;
        }
        for i in 0..m {
            for j in 0..=i {
                self.s[i * m + j] = s[i][j];
                self.s[j * m + i] = s[i][j];
            }
        }
        // 4. λ = −S⁻¹ r
        self.invert_s()?;
        for (x, y) in self.r.iter_mut().zip(&r) {
            *x = -y;
        }
        self.multipliers_from_residual();
        // 5. q̈ = q̈₀ + B⁻¹ Aᵀ λ: the force at the point down to the root, then pass 3
        let mut f = Force::zero();
        for (l, e) in self.lam.iter().zip(&unit) {
            f = f.add_scaled(e, *l);
        }
        self.du.iter_mut().for_each(|x| *x = 0.0);
        self.force.iter_mut().for_each(|x| *x = 0.0);
        let mut b = body;
        while b != 0 {
            let joint = &model.joints[b - 1];
            let (c0, k) = (joint.idx_v, joint.model.nv());
            for c in c0..c0 + k {
                self.force[c] = (0..m).map(|r_| a[(r_, c)] * self.lam[r_]).sum();
            }
            if k == 1 {
                let x = ws.s[c0].dot(&f);
                self.du[c0] = x;
                f = f.add_scaled(&ws.aba.u[b], -x * ws.aba.d_inv[b]);
            } else {
                let chol = &ws.aba.chol[b];
                for c in 0..k {
                    let mut t = ws.s[c0 + c].dot(&f);
                    for (lc, yc) in chol[c][..c].iter().zip(&self.du[c0..c0 + c]) {
                        t -= lc * yc;
                    }
                    self.du[c0 + c] = t / chol[c][c];
                }
                for (w, yc) in ws.aba.w[c0..c0 + k].iter().zip(&self.du[c0..c0 + k]) {
                    f = f.add_scaled(w, -yc);
                }
            }
            b = joint.parent;
        }
        for bb in 1..nb {
            let joint = &model.joints[bb - 1];
            let (c0, k) = (joint.idx_v, joint.model.nv());
            let dap = match joint.parent {
                0 => Motion::zero(),
                pp => self.da[pp],
            };
            if k == 1 {
                let x = (self.du[c0] - dap.dot(&ws.aba.u[bb])) * ws.aba.d_inv[bb];
                self.qdd[c0] = ws.ddq[c0] + x;
                self.da[bb] = dap.add_scaled(&ws.s[c0], x);
            } else {
                let chol = &ws.aba.chol[bb];
                let mut x = [0.0; 6];
                for (j, xj) in x[..k].iter_mut().enumerate() {
                    *xj = self.du[c0 + j] - dap.dot(&ws.aba.w[c0 + j]);
                }
                for j in (0..k).rev() {
                    let mut t = x[j];
                    for mm in j + 1..k {
                        t -= chol[mm][j] * x[mm];
                    }
                    x[j] = t / chol[j][j];
                }
                let mut da = dap;
                for (j, xj) in x[..k].iter().enumerate() {
                    self.qdd[c0 + j] = ws.ddq[c0 + j] + xj;
                    da = da.add_scaled(&ws.s[c0 + j], *xj);
                }
                self.da[bb] = da;
            }
        }
        if let Some((index, value)) = self
            .qdd
            .iter()
            .chain(&self.lam)
            .enumerate()
            .find(|(_, x)| !x.is_finite())
        {
            return Err(Error::Numeric(NumericError::Overflow {
                what: "constrained forward dynamics (q̈, λ)".into(),
                index,
                value: *value,
                message: "is not finite at this state".into(),
            }));
        }
        Ok(&self.report)
    }
}

/// The rows of `set` when it is one point along at most three directions, at the placements
/// of the last forward kinematics of `data`.
fn point_rows(model: &Model, set: &ConstraintSet) -> Option<PointRows> {
    let sp = set.single_point()?;
    let m = sp.directions.len();
    if m > 3 || sp.reference.len() != m {
        return None;
    }
    let frame = model.frames.get(sp.frame.0)?;
    Some(PointRows {
        m,
        body: frame.body,
        p: frame.body_from_frame.transform_point(&sp.point),
        unit: [Force::zero(); 3],
        h: [0.0; 3],
    })
}

impl PointRows {
    /// The point in world coordinates, the unit forces and `h` once the body is placed.
    fn place(&mut self, data: &Data, set: &ConstraintSet) {
        let Some(sp) = set.single_point() else {
            return;
        };
        self.p = data.world_from_body[self.body].transform_point(&self.p);
        for (r, d) in sp.directions.iter().enumerate().take(self.m) {
            self.unit[r] = Force {
                lin: *d,
                ang: self.p.cross(d),
            };
            self.h[r] = d.dot(&(self.p - sp.origin)) - sp.reference[r];
        }
    }
}
