//! The demo's constrained part of exercise 2: the matrices at a state on the line, the
//! computed A_B^# next to the exam's printed closed form and the corrected one, and a 2 s
//! simulation with |h| and the constraint force plotted.

use crate::render::format::{json_rows, matrix_rows, tuple};
use crate::render::plot::{LineChart, Series};
use nalgebra::DMatrix;
use nullspace::Data;
use nullspace::builtin;
use nullspace::io::run::simulate as run_simulation;
use nullspace::io::scenario;
use nullspace::io::scenario::Scenario;
use nullspace::sim::constrained::{SimOutcome, SimResult};
use serde_json::json;
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The constrained part of exercise 2, computed once: the text and the numbers (JSON) of the
/// demo, and what its page shows — the scenario and its simulation.
pub struct Exercise2 {
    /// The text report.
    pub text: String,
    /// Its numbers.
    pub json: serde_json::Value,
    /// `builtin:ex2`.
    pub scenario: Scenario,
    /// Its simulation.
    pub result: SimResult,
}

/// The constrained part of exercise 2; writes the simulation's files to `out/ex2-simulation`.
pub fn exercise2_constrained(out: &Path) -> anyhow::Result<Exercise2> {
    let sc = scenario::load("builtin:ex2", &[])?;
    let p = |name: &str| sc.parameters.get(name).copied().unwrap_or(f64::NAN);
    let (i1, i2, m2, d, k) = (p("I1"), p("I2"), p("m2"), p("d"), p("k"));
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nExercise 2, constrained on the line x = k = {k} m (scenario builtin:ex2): h(q) = q2 cos q1 − k"
    );
    let mut u0 = vec![0.0; 2];
    sc.input
        .evaluate(0.0, &sc.initial_q, &sc.initial_v, &mut u0)?;
    let st = crate::artifacts::constrained::compute(&sc, &sc.initial_q, &sc.initial_v, &u0)?;
    let (q1, q2) = (st.q[0], st.q[1]);
    let _ = writeln!(
        s,
        "  at q = {}, q̇ = {}, u = {}:",
        tuple(&st.q, 4),
        tuple(&st.v, 4),
        tuple(&st.u, 3)
    );
    let show = |s: &mut String, name: &str, m: &nalgebra::DMatrix<f64>| {
        for (i, row) in matrix_rows(m, 11, 6).iter().enumerate() {
            let _ = writeln!(s, "    {:<36}{row}", if i == 0 { name } else { "" });
        }
    };
    show(&mut s, "A = [−q2 s1, c1]", &st.a);
    show(&mut s, "Ȧ = [−q̇2 s1 − q2 c1 q̇1, −s1 q̇1]", &st.adot);
    show(&mut s, "A_B^# (computed)", &st.a_b_pinv);
    // the exam's printed closed form, and the corrected one (shared/reference README §2)
    let (s1, c1) = q1.sin_cos();
    let b11 = i1 + i2 + m2 * (q2 - d).powi(2);
    let printed_den = i1 + i2 + m2 * q2 * q2 + m2 * d * (d - 2.0 * q2) * c1 * c1;
    let corrected_den = (i1 + i2) * c1 * c1 + m2 * q2 * q2 + m2 * d * (d - 2.0 * q2) * c1 * c1;
    let closed = |den: f64| {
        nalgebra::DMatrix::from_column_slice(
            2,
            1,
            &[
                m2 * b11 / den * (-q2 * s1 / b11),
                m2 * b11 / den * (c1 / m2),
            ],
        )
    };
    let (printed, corrected) = (closed(printed_den), closed(corrected_den));
    show(&mut s, "exam's printed closed form", &printed);
    show(&mut s, "with the corrected denominator", &corrected);
    let dev_printed = (&printed - &st.a_b_pinv).amax();
    let dev_corrected = (&corrected - &st.a_b_pinv).amax();
    let _ = writeln!(
        s,
        "    max |difference| from the computed A_B^#: printed form {dev_printed:.3e}, corrected form {dev_corrected:.1e}.\n    \
         The printed denominator I1 + I2 + m2 q2² + m2 d (d − 2 q2) cos² q1 differs from the true one,\n    \
         (I1 + I2) cos² q1 + m2 q2² + m2 d (d − 2 q2) cos² q1, by (I1 + I2) sin² q1 = {:.6}: the two agree only at sin q1 = 0.",
        (i1 + i2) * s1 * s1
    );
    show(&mut s, "N = I − Aᵀ (A_B^#)ᵀ", &st.projector);
    let _ = writeln!(
        s,
        "    q̈ = {}, λ = {} (B q̈ + c = u + Aᵀλ), KKT agrees to {:.1e}",
        tuple(&st.qdd, 6),
        tuple(&st.lambda, 6),
        st.kkt_difference
    );

    // the 2 s simulation
    let (r, files, last) = simulation(&sc, out, &mut s)?;
    let _ = writeln!(s, "\nfiles written:");
    for f in &files {
        let _ = writeln!(s, "  {}", f.display());
    }
    let json = serde_json::json!({
        "scenario": sc.file.name,
        "parameters": {"I1": i1, "I2": i2, "m2": m2, "d": d, "k": k},
        "state": crate::artifacts::constrained::to_json(&sc, &st),
        "A_B_pinv_exam_printed": json_rows(&printed),
        "A_B_pinv_corrected": json_rows(&corrected),
        "printed_max_difference": dev_printed,
        "corrected_max_difference": dev_corrected,
        "simulation": crate::artifacts::simulation::summary_json(&sc, &r),
        "final": {"x_ee": last.0[1] * last.0[0].cos(), "lambda": last.1},
        "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
    });
    Ok(Exercise2 {
        text: s,
        json,
        scenario: sc,
        result: r,
    })
}

/// Exercise 2: B(q) and c(q, q̇) of the RP robot against the exam's closed forms; the text
/// and its numbers.
pub fn exam_dynamics() -> anyhow::Result<(String, serde_json::Value)> {
    use nullspace::dynamics;
    let model = builtin::load("rp-line")?;
    let mut data = Data::new(&model);
    let p = |name: &str| model.parameters().get(name).copied().unwrap_or(f64::NAN);
    let (i1, i2, m2, d) = (p("I1"), p("I2"), p("m2"), p("d"));
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nExercise 2: RP robot on a horizontal plane (builtin:rp-line)"
    );
    let _ = writeln!(
        s,
        "  q1 = angle of link 1, q2 = end-effector distance along link 2\n  I1 = {i1}, I2 = {i2} kg m², m2 = {m2} kg, d = {d} m"
    );
    let _ = writeln!(
        s,
        "  exam: B = diag(I1 + I2 + m2 (q2 − d)², m2), c = (2 m2 (q2 − d) q̇1 q̇2, −m2 (q2 − d) q̇1²)"
    );
    let states: [([f64; 2], [f64; 2]); 3] = [
        ([0.0, 0.8], [-1.2, 0.0]),
        ([PI / 6.0, 1.0], [0.7, -0.4]),
        ([-0.9, 1.5], [1.5, 2.0]),
    ];
    let mut worst: f64 = 0.0;
    let mut rows = Vec::new();
    for (q, v) in states {
        let b = dynamics::crba(&model, &mut data, &q)?.clone();
        let g = dynamics::gravity_torque(&model, &mut data, &q)?.to_vec();
        let n = dynamics::nonlinear_effects(&model, &mut data, &q, &v)?.to_vec();
        let c: Vec<f64> = n.iter().zip(&g).map(|(n, g)| n - g).collect();
        let cm = dynamics::coriolis_matrix(&model, &mut data, &q, &v)?;
        let cv = cm * nalgebra::DVector::from_column_slice(&v);
        let r = q[1] - d;
        let b_exam = DMatrix::from_row_slice(2, 2, &[i1 + i2 + m2 * r * r, 0.0, 0.0, m2]);
        let c_exam = [2.0 * m2 * r * v[0] * v[1], -m2 * r * v[0] * v[0]];
        let db = (&b - &b_exam).amax();
        let dc = (0..2)
            .map(|k| (c[k] - c_exam[k]).abs().max((cv[k] - c_exam[k]).abs()))
            .fold(0.0, f64::max);
        worst = worst.max(db).max(dc);
        rows.push(json!({
            "q": q,
            "v": v,
            "B": json_rows(&b),
            "B_exam": json_rows(&b_exam),
            "c": c,
            "C_qdot": cv.as_slice(),
            "c_exam": c_exam,
            "g": g,
            "max_difference_B": db,
            "max_difference_c": dc,
        }));
        let _ = writeln!(s, "\n  q = {} (rad, m), q̇ = {}", tuple(&q, 4), tuple(&v, 4));
        let _ = writeln!(s, "    {:<10}{:<28}exam", "", "computed (CRBA)");
        for (k, (a, e)) in matrix_rows(&b, 10, 5)
            .iter()
            .zip(matrix_rows(&b_exam, 10, 5))
            .enumerate()
        {
            let _ = writeln!(s, "    {:<10}{a:<28}{e}", if k == 0 { "B" } else { "" });
        }
        let _ = writeln!(
            s,
            "    {:<10}{:<28}{}",
            "c",
            tuple(&c, 5),
            tuple(&c_exam, 5)
        );
        let _ = writeln!(
            s,
            "    gravity g = {} (horizontal plane)\n    max |difference| B {db:.1e}, c (RNEA and C q̇) {dc:.1e}",
            tuple(&g, 5)
        );
    }
    let _ = writeln!(
        s,
        "\n  B and c agree with the exam's closed forms to {worst:.1e}"
    );
    let json = json!({
        "model": "builtin:rp-line",
        "parameters": {"I1": i1, "I2": i2, "m2": m2, "d": d},
        "states": rows,
        "max_difference_from_exam": worst,
    });
    Ok((s, json))
}

/// The last sample's q and λ.
type FinalState = (Vec<f64>, f64);

/// Exercise 2's 2 s simulation: its files (`ex2-simulation/` in `out`, with the constraint
/// force plot), its text (to `s`); returns the run, the files and the final (q, λ).
fn simulation(
    sc: &Scenario,
    out: &Path,
    s: &mut String,
) -> anyhow::Result<(SimResult, Vec<PathBuf>, FinalState)> {
    let r = run_simulation(sc, &mut |_| {})?;
    let dir = out.join("ex2-simulation");
    let mut files = crate::artifacts::simulation::write_outputs(sc, &r, &dir)?;
    let t: Vec<f64> = r.samples.iter().map(|x| x.t).collect();
    let force = LineChart {
        title: "ex2: constraint force Aᵀλ (exerted by the line on the robot)".into(),
        x_label: "t (s)".into(),
        y_label: "N·m (joint 1), N (joint 2)".into(),
        series: vec![
            Series {
                name: "on joint 1".into(),
                x: t.clone(),
                y: r.samples.iter().map(|x| x.constraint_force[0]).collect(),
            },
            Series {
                name: "on joint 2".into(),
                x: t.clone(),
                y: r.samples.iter().map(|x| x.constraint_force[1]).collect(),
            },
        ],
        log_y: false,
        markers: vec![],
    };
    let p = dir.join("constraint_force.svg");
    crate::write_file(&p, &force.to_svg(820.0, 340.0))?;
    files.push(p);
    let _ = writeln!(
        s,
        "\n  simulation, {} s, {:?}, Δt = {} s, projection on h = 0 after each step: {}",
        sc.simulation.duration,
        sc.simulation.integrator,
        sc.simulation.dt,
        match &r.summary.outcome {
            SimOutcome::Completed => "completed".to_string(),
            SimOutcome::Diverged { t, reason } => format!("stopped at t = {t} s ({reason})"),
            SimOutcome::StepLimit { t, steps } => {
                format!("stopped at t = {t} s (the step limit, {steps} steps)")
            }
        }
    );
    s.push_str(&crate::artifacts::simulation::summary_text(&r).replace("  ", "    "));
    let last = r
        .samples
        .last()
        .map(|x| (x.q.clone(), x.lambda[0]))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "    the end-effector stays on x = k: at t = 2 s, q2 cos q1 = {:.12} m; λ(2 s) = {:.6}",
        last.0[1] * last.0[0].cos(),
        last.1
    );
    Ok((r, files, last))
}
