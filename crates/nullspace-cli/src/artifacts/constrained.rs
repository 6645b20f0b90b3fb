//! The constrained dynamics of a scenario at one state (`constrained`, the demo): B, c, A, Ȧ,
//! A_B^#, the projection, q̈ and λ, as text and JSON.

use crate::render::format::{json_rows, matrix_rows, num, tuple};
use anyhow::anyhow;
use nalgebra::DMatrix;
use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::ConstraintSet;
use nullspace::io::scenario::Scenario;
use nullspace::{Data, dynamics};
use serde_json::json;
use std::fmt::Write;

/// Everything `constrained` computes.
pub struct ConstrainedState {
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub u: Vec<f64>,
    pub b: DMatrix<f64>,
    pub c: Vec<f64>,
    pub h: Vec<f64>,
    pub a: DMatrix<f64>,
    pub adot: DMatrix<f64>,
    pub adot_qdot: Vec<f64>,
    pub schur: DMatrix<f64>,
    pub a_b_pinv: DMatrix<f64>,
    pub projector: DMatrix<f64>,
    pub qdd: Vec<f64>,
    pub lambda: Vec<f64>,
    pub force: Vec<f64>,
    pub kkt_difference: f64,
    pub rank: usize,
    pub labels: Vec<String>,
}

/// The constrained dynamics of `sc` at (q, v, u).
pub fn compute(sc: &Scenario, q: &[f64], v: &[f64], u: &[f64]) -> anyhow::Result<ConstrainedState> {
    let model = &sc.model;
    let n = model.nv();
    // q has nq entries, v and u nv (they differ on a floating base)
    let (q_names, v_names) = (model.coordinate_names().to_vec(), model.velocity_names());
    for (what, x, names) in [
        ("--q", q, &q_names),
        ("--v", v, &v_names),
        ("--u", u, &v_names),
    ] {
        if x.len() != names.len() {
            return Err(anyhow!(
                "{what}: expected {} values ({}), got {}",
                names.len(),
                names.join(", "),
                x.len()
            ));
        }
    }
    if sc.constraints.is_empty() {
        return Err(anyhow!(
            "scenario '{}' has no [[constraints]]",
            sc.file.name
        ));
    }
    let mut set = ConstraintSet::with_parameters(model, sc.constraints.clone(), &sc.parameters)?;
    let mut data = Data::new(model);
    set.evaluate_with_adot(model, &mut data, q, v)?;
    let c = dynamics::nonlinear_effects(model, &mut data, q, v)?.to_vec();
    let b = dynamics::crba(model, &mut data, q)?.clone();
    let m = set.dim();
    let mut solver = ConstrainedSolver::new(n, m);
    solver.solve_kkt(&b, &c, set.jacobian(), set.adot_qdot(), u)?;
    let (qk, lk) = (solver.qdd().to_vec(), solver.lambda().to_vec());
    let rank = solver
        .solve_projection(&b, &c, set.jacobian(), set.adot_qdot(), u)?
        .rank;
    let kkt_difference = qk
        .iter()
        .zip(solver.qdd())
        .chain(lk.iter().zip(solver.lambda()))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Ok(ConstrainedState {
        q: q.to_vec(),
        v: v.to_vec(),
        u: u.to_vec(),
        c,
        h: set.h().to_vec(),
        a: set.jacobian().clone(),
        adot: set.adot().clone(),
        adot_qdot: set.adot_qdot().to_vec(),
        schur: DMatrix::from_row_slice(m, m, solver.schur()),
        a_b_pinv: solver.a_b_pinv().clone(),
        projector: solver.projector().clone(),
        qdd: solver.qdd().to_vec(),
        lambda: solver.lambda().to_vec(),
        force: solver.constraint_force().to_vec(),
        kkt_difference,
        rank,
        labels: set.row_labels().to_vec(),
        b,
    })
}

fn block(s: &mut String, name: &str, m: &DMatrix<f64>) {
    for (k, row) in matrix_rows(m, 11, 6).iter().enumerate() {
        let _ = writeln!(s, "  {:<10} {row}", if k == 0 { name } else { "" });
    }
}

/// The human report.
/// The JSON report: every matrix and vector of the text one.
pub fn to_json(sc: &Scenario, st: &ConstrainedState) -> serde_json::Value {
    json!({
        "scenario": sc.file.name,
        "coordinates": sc.model.coordinate_names(),
        "constraint_rows": st.labels,
        "q": st.q,
        "v": st.v,
        "u": st.u,
        "h": st.h,
        "B": json_rows(&st.b),
        "c": st.c,
        "A": json_rows(&st.a),
        "Adot": json_rows(&st.adot),
        "Adot_qdot": st.adot_qdot,
        "A_Binv_AT": json_rows(&st.schur),
        "A_B_pinv": json_rows(&st.a_b_pinv),
        "projector": json_rows(&st.projector),
        "qdd": st.qdd,
        "lambda": st.lambda,
        "constraint_force": st.force,
        "rank": st.rank,
        "kkt_vs_projection_max_difference": st.kkt_difference,
    })
}

pub fn to_text(sc: &Scenario, st: &ConstrainedState) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scenario {} — model {}, constraints: {}",
        sc.file.name,
        sc.model.name(),
        st.labels.join(", ")
    );
    let _ = writeln!(
        s,
        "  q = {}, q̇ = {}, u = {}",
        tuple(&st.q, 6),
        tuple(&st.v, 6),
        tuple(&st.u, 6)
    );
    let _ = writeln!(s, "  h(q) = {}", tuple(&st.h, 3));
    block(&mut s, "B(q)", &st.b);
    let _ = writeln!(s, "  {:<10} {}", "c(q, q̇)", tuple(&st.c, 6));
    block(&mut s, "A(q)", &st.a);
    block(&mut s, "Ȧ(q, q̇)", &st.adot);
    let _ = writeln!(s, "  {:<10} {}", "Ȧ q̇", tuple(&st.adot_qdot, 6));
    block(&mut s, "A B⁻¹ Aᵀ", &st.schur);
    block(&mut s, "A_B^#", &st.a_b_pinv);
    block(&mut s, "N", &st.projector);
    let _ = writeln!(
        s,
        "  B q̈ = N (u − c) − B A_B^# Ȧq̇  ⇒  q̈ = {}",
        tuple(&st.qdd, 6)
    );
    let _ = writeln!(
        s,
        "  λ = {} (B q̈ + c = u + Aᵀλ), constraint force Aᵀλ = {}",
        tuple(&st.lambda, 6),
        tuple(&st.force, 6)
    );
    let aq: Vec<f64> = (0..st.a.nrows())
        .map(|i| {
            (0..st.qdd.len())
                .map(|k| st.a[(i, k)] * st.qdd[k])
                .sum::<f64>()
                + st.adot_qdot[i]
        })
        .collect();
    let _ = writeln!(
        s,
        "  check: A q̈ + Ȧq̇ = {}; KKT vs projection max |difference| {}",
        tuple(&aq, 3),
        num(st.kkt_difference, 0, 3)
    );
    if st.rank < st.a.nrows() {
        let _ = writeln!(
            s,
            "  note: the constraints are redundant (rank {} < {} rows): λ is the minimum-norm multiplier",
            st.rank,
            st.a.nrows()
        );
    }
    s
}
