//! Constrained forward dynamics in one call, [`ConstrainedSolver::forward_dynamics`]: from
//! `(q, q̇, u)` to `q̈` and `λ` of the [module equations](super).
//!
//! The equations are in the [module docs](super), "Forward dynamics from the state".

use super::{ConstrainedReport, ConstrainedSolver, certified_cholesky};
use crate::constraints::ConstraintSet;
use crate::data::Data;
use crate::dynamics::{back_substitute, forward_substitute};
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
    /// articulated-body path of the [module docs](super) (a fraction of the cost). Does not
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

    /// The articulated-body path of the [module docs](super), steps 1–5.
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
        match rows.m {
            1 => self.point_rows::<1>(model, data, set, &rows)?,
            2 => self.point_rows::<2>(model, data, set, &rows)?,
            _ => self.point_rows::<3>(model, data, set, &rows)?,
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

    /// Steps 2–5 for `M` rows (after the ABA of step 1 in `data`).
    fn point_rows<const M: usize>(
        &mut self,
        model: &Model,
        data: &Data,
        set: &mut ConstraintSet,
        rows: &PointRows,
    ) -> Result<()> {
        let ws = &data.dynamics;
        let (body, p) = (rows.body, rows.p);
        let unit: [Force; M] = std::array::from_fn(|r| rows.unit[r]);
        // 2. r = A q̈₀ + Ȧq̇ from the point's classical acceleration
        let mut r = [0.0; M];
        if body != 0 {
            let (vb, ab) = (&ws.v[body], &ws.a[body]);
            let pd = vb.lin + vb.ang.cross(&p);
            let acc = ab.lin + model.gravity + ab.ang.cross(&p) + vb.ang.cross(&pd);
            for (x, f) in r.iter_mut().zip(&unit) {
                *x = f.lin.dot(&acc);
            }
        }
        let (hs, a, drift) = set.rows_mut();
        hs.copy_from_slice(&rows.h[..M]);
        // A is column-major: row r of column c at c M + r
        let a = a.as_mut_slice();
        // 3. S from the point to the root; A's columns on the way, and A q̈₀
        let mut s = [[0.0; M]; M];
        let mut passed = unit;
        let mut aq = [0.0; M];
        let mut b = body;
        while b != 0 {
            let joint = &model.joints[b - 1];
            let (c0, k) = (joint.idx_v, joint.model.nv());
            if k == 1 {
                let (sc, uc, d_inv, qdd0) = (&ws.s[c0], &ws.aba.u[b], ws.aba.d_inv[b], ws.ddq[c0]);
                let col = &mut a[c0 * M..c0 * M + M];
                let mut l = [0.0; M];
                for i in 0..M {
                    let x = sc.dot(&unit[i]);
                    col[i] = x;
                    aq[i] += x * qdd0;
                    l[i] = sc.dot(&passed[i]);
                    passed[i] = passed[i].add_scaled(uc, -l[i] * d_inv);
                }
                for i in 0..M {
                    let li = l[i] * d_inv;
                    for j in 0..=i {
                        s[i][j] += li * l[j];
                    }
                }
            } else {
                for c in c0..c0 + k {
                    let (sc, qdd0) = (&ws.s[c], ws.ddq[c]);
                    for (i, e) in unit.iter().enumerate() {
                        let x = sc.dot(e);
                        a[c * M + i] = x;
                        aq[i] += x * qdd0;
                    }
                }
                let chol = &ws.aba.chol[b];
                let mut y = [[0.0; 6]; M];
                for (yr, f) in y.iter_mut().zip(&mut passed) {
                    for c in 0..k {
                        yr[c] = ws.s[c0 + c].dot(f);
                    }
                    forward_substitute(chol, &mut yr[..k]);
                    for (w, yc) in ws.aba.w[c0..c0 + k].iter().zip(&yr[..k]) {
                        *f = f.add_scaled(w, -yc);
                    }
                }
                for i in 0..M {
                    for j in 0..=i {
                        s[i][j] += (0..k).map(|c| y[i][c] * y[j][c]).sum::<f64>();
                    }
                }
            }
            b = joint.parent;
        }
        for (d, (x, y)) in drift.iter_mut().zip(r.iter().zip(&aq)) {
            *d = x - y;
        }
        for i in 0..M {
            for j in 0..=i {
                self.s[i * M + j] = s[i][j];
                self.s[j * M + i] = s[i][j];
            }
        }
        // 4. λ = −S⁻¹ r: Cholesky when certified as in `invert_s`, else its decision
        if let Some(lower) = certified_cholesky(&self.s, M, &mut self.s_work, &mut self.s_u) {
            self.report = ConstrainedReport {
                rank: M,
                rows: M,
                sigma_min: lower,
                inverse: super::SchurInverse::Cholesky,
            };
            // S⁻¹ = L⁻ᵀ L⁻¹, L⁻¹ in s_u (row-major)
            let linv = &self.s_u;
            let mut y = [0.0; M];
            for i in 0..M {
                y[i] = (0..=i).map(|k| linv[i * M + k] * r[k]).sum();
            }
            for j in 0..M {
                self.lam[j] = -(j..M).map(|i| linv[i * M + j] * y[i]).sum::<f64>();
            }
        } else {
            self.invert_s()?;
            for (x, y) in self.r.iter_mut().zip(&r) {
                *x = -y;
            }
            self.multipliers_from_residual();
        }
        // 5. q̈ = q̈₀ + B⁻¹ Aᵀ λ: the force at the point down to the root, then pass 3
        let mut lam = [0.0; M];
        lam.copy_from_slice(&self.lam[..M]);
        let mut f = Force::zero();
        for (l, e) in lam.iter().zip(&unit) {
            f = f.add_scaled(e, *l);
        }
        self.du.iter_mut().for_each(|x| *x = 0.0);
        self.force.iter_mut().for_each(|x| *x = 0.0);
        let mut b = body;
        while b != 0 {
            let joint = &model.joints[b - 1];
            let (c0, k) = (joint.idx_v, joint.model.nv());
            for c in c0..c0 + k {
                let col = &a[c * M..c * M + M];
                self.force[c] = (0..M).map(|i| col[i] * lam[i]).sum();
            }
            if k == 1 {
                let x = ws.s[c0].dot(&f);
                self.du[c0] = x;
                f = f.add_scaled(&ws.aba.u[b], -x * ws.aba.d_inv[b]);
            } else {
                for c in c0..c0 + k {
                    self.du[c] = ws.s[c].dot(&f);
                }
                forward_substitute(&ws.aba.chol[b], &mut self.du[c0..c0 + k]);
                for (w, yc) in ws.aba.w[c0..c0 + k].iter().zip(&self.du[c0..c0 + k]) {
                    f = f.add_scaled(w, -yc);
                }
            }
            b = joint.parent;
        }
        self.increments_forward(model, data);
        Ok(())
    }

    /// Pass 3 of the ABA on the increments: `Δθ̈ = D⁻¹ (Δu − Uᵀ Δa_parent)`,
    /// `Δa = Δa_parent + S Δθ̈` over every body, `q̈ = q̈₀ + Δθ̈`.
    fn increments_forward(&mut self, model: &Model, data: &Data) {
        let ws = &data.dynamics;
        for bb in 1..model.n_bodies() {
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
                back_substitute(chol, &mut x[..k]);
                let mut da = dap;
                for (j, xj) in x[..k].iter().enumerate() {
                    self.qdd[c0 + j] = ws.ddq[c0 + j] + xj;
                    da = da.add_scaled(&ws.s[c0 + j], *xj);
                }
                self.da[bb] = da;
            }
        }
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
