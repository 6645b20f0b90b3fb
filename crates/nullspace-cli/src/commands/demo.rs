//! `nullspace demo`: the exam's robots, end to end, on built-in models.
//!
//! Exercise 1 (3R planar robot, absolute link angles): forward kinematics and the task
//! Jacobians J1 (end-effector position) and J2 (height of the end-point of link 2) at a few
//! configurations, in absolute angles q and relative angles θ side by side, checked against
//! the exam's closed forms.
//!
//! Exercise 2 (RP robot on a horizontal plane, `builtin:rp-line`): the inertia matrix B(q)
//! (CRBA) and the velocity terms c(q, q̇) (RNEA with q̈ = 0, minus gravity; also C q̇ with the
//! Christoffel Coriolis matrix) next to the exam's closed forms
//! `B = diag(I1 + I2 + m2 (q2 − d)², m2)`, `c = (2 m2 (q2 − d) q̇1 q̇2, −m2 (q2 − d) q̇1²)`.

use crate::render::format::{WIDTH, fit, json_rows, matrix_rows, num, tuple};
use crate::{Failure, Outcome, emit};
use nalgebra::{DMatrix, Matrix6xX};
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::model::description::CoordinatesDescription;
use nullspace::{Data, Model, builtin};
use serde_json::json;
use std::f64::consts::PI;
use std::fmt::Write;

/// Arguments of `demo`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace demo\n  nullspace demo --out exam-report\n  nullspace demo --json"
)]
pub struct Args {
    /// Folder for the files the demo writes (CSV, SVG).
    #[arg(long, default_value = "nullspace-report")]
    out: std::path::PathBuf,
    /// Print the demo's numbers as JSON instead of the text report (the files are written
    /// the same).
    #[arg(long)]
    json: bool,
}

/// The demo's configurations: (label, q as text, q).
fn configurations() -> Vec<(&'static str, &'static str, [f64; 3])> {
    vec![
        (
            "a regular configuration",
            "(π/6, 2π/3, −π/4)",
            [PI / 6.0, 2.0 * PI / 3.0, -PI / 4.0],
        ),
        (
            "third link vertical",
            "(π/6, 2π/3, π/2)",
            [PI / 6.0, 2.0 * PI / 3.0, PI / 2.0],
        ),
        (
            "first two links aligned",
            "(π/6, π/6, −π/3)",
            [PI / 6.0, PI / 6.0, -PI / 3.0],
        ),
        ("all links stretched along x", "(0, 0, 0)", [0.0, 0.0, 0.0]),
    ]
}

/// The exam's two task values and Jacobians at one configuration.
struct TaskValues {
    p: [f64; 2],
    y_a: f64,
    j1: DMatrix<f64>,
    j2: DMatrix<f64>,
}

struct Robot {
    model: Model,
    data: Data,
    j: Matrix6xX<f64>,
}

impl Robot {
    fn new(model: Model) -> Self {
        let data = Data::new(&model);
        let j = Matrix6xX::zeros(model.nv());
        Robot { model, data, j }
    }

    /// p, y_a, J1 and J2 at q.
    fn tasks(&mut self, q: &[f64]) -> Result<TaskValues, nullspace::Error> {
        let m = &self.model;
        kinematics::compute_joint_jacobians(m, &mut self.data, q)?;
        let ee = m.frame_id("ee")?;
        let a = m.frame_id("point_a")?;
        let p = kinematics::frame_placement(m, &self.data, ee)?.translation;
        let ya = kinematics::frame_placement(m, &self.data, a)?.translation.y;
        kinematics::frame_jacobian(
            m,
            &mut self.data,
            ee,
            ReferenceFrame::LocalWorldAligned,
            &mut self.j,
        )?;
        let j1 = DMatrix::from_fn(2, 3, |r, c| self.j[(r, c)]);
        kinematics::frame_jacobian(
            m,
            &mut self.data,
            a,
            ReferenceFrame::LocalWorldAligned,
            &mut self.j,
        )?;
        let j2 = DMatrix::from_fn(1, 3, |_, c| self.j[(1, c)]);
        Ok(TaskValues {
            p: [p.x, p.y],
            y_a: ya,
            j1,
            j2,
        })
    }
}

pub fn run(args: Args) -> Outcome {
    let (mut report, kinematics) = exercise1().map_err(Failure::input)?;
    let ex1 = crate::demo::exercise1::exercise1_priority(&args.out).map_err(Failure::input)?;
    report.push_str(&ex1.text);
    let (text, dynamics) = exercise2().map_err(Failure::input)?;
    report.push_str(&text);
    let ex2 = crate::demo::exercise2::exercise2_constrained(&args.out).map_err(Failure::input)?;
    report.push_str(&ex2.text);
    let formulas = crate::demo::formulas::formulas().map_err(Failure::input)?;
    report.push_str(&formulas.text);
    let page =
        html_report(&args.out, &report, &ex1, &ex2, &formulas.text).map_err(Failure::input)?;
    if args.json {
        let v = json!({
            "nullspace_version": env!("CARGO_PKG_VERSION"),
            "exercise1": {"kinematics": kinematics, "task_priority": ex1.json, "closed_forms": formulas.exercise1},
            "exercise2": {"dynamics": dynamics, "constrained": ex2.json, "closed_forms": formulas.exercise2},
            "report": page.display().to_string(),
        });
        let text = serde_json::to_string_pretty(&v).map_err(Failure::output)?;
        return emit(&(text + "\n"));
    }
    report.push_str(&format!(
        "\nreport (open in a browser): {}\n",
        page.display()
    ));
    emit(&fit(&report, WIDTH))
}

/// The demo's page: the text report, and the CLIK run of exercise 1 and the simulation of
/// exercise 2 that the text reports on, with plots and animations, and the closed forms.
fn html_report(
    out: &std::path::Path,
    text: &str,
    ex1: &crate::demo::exercise1::Exercise1,
    ex2: &crate::demo::exercise2::Exercise2,
    formulas: &str,
) -> anyhow::Result<std::path::PathBuf> {
    use crate::render::report::{dynamic_section, footer, kinematic_section};
    let mut page = crate::render::html::Page::new("nullspace demo: Robotics II, 9 January 2013");
    kinematic_section(&mut page, &ex1.scenario, &ex1.runs, Some(&ex1.map))?;
    dynamic_section(&mut page, &ex2.scenario, &ex2.result);
    page.heading("Closed forms (nullspace derive), with their values at the exercises' states");
    page.pre(formulas.trim_start_matches('\n'));
    page.heading("The text report");
    page.pre(text);
    let p = out.join("index.html");
    crate::write_file(&p, &page.finish(&footer(&[&ex1.scenario, &ex2.scenario])))?;
    Ok(p)
}

/// Exercise 1's kinematics: the text and its numbers.
fn exercise1() -> anyhow::Result<(String, serde_json::Value)> {
    let mut absolute = Robot::new(builtin::load("planar3r-absolute")?);
    let mut rel = builtin::description("planar3r-absolute")?;
    rel.description.coordinates = Some(CoordinatesDescription::joint());
    let mut relative = Robot::new(rel.build()?);
    let t = absolute.model.coordinates().matrix.clone();

    let mut s = String::new();
    let _ = writeln!(
        s,
        "nullspace demo: the exam of Robotics II, 9 January 2013\n"
    );
    let _ = writeln!(
        s,
        "Exercise 1: 3R planar robot, unit links (builtin:planar3r-absolute)"
    );
    let _ = writeln!(
        s,
        "  generalized coordinates q = absolute link angles; relative (DH) angles θ = T q with"
    );
    for row in matrix_rows(&t, 5, 0) {
        let _ = writeln!(s, "      {row}");
    }
    let _ = writeln!(
        s,
        "  task 1: end-effector position p = f1(q), J1 = ∂f1/∂q (2×3)"
    );
    let _ = writeln!(
        s,
        "  task 2: height y_a of the end-point of link 2, J2 = ∂f2/∂q (1×3)"
    );
    let _ = writeln!(
        s,
        "  Jacobians: rows of the LOCAL_WORLD_ALIGNED frame Jacobians of frames `ee` and `point_a`."
    );
    let mut worst: f64 = 0.0;
    let mut rows = Vec::new();
    for (label, text, q) in configurations() {
        let theta: Vec<f64> = (&t * nalgebra::DVector::from_column_slice(&q))
            .iter()
            .copied()
            .collect();
        let TaskValues { p, y_a: ya, j1, j2 } = absolute.tasks(&q)?;
        let TaskValues {
            p: pr,
            y_a: yar,
            j1: j1t,
            j2: j2t,
        } = relative.tasks(&theta)?;
        // the exam's closed forms (absolute angles)
        let (s_, c_) = (q.map(f64::sin), q.map(f64::cos));
        let j1_exam = DMatrix::from_row_slice(2, 3, &[-s_[0], -s_[1], -s_[2], c_[0], c_[1], c_[2]]);
        let j2_exam = DMatrix::from_row_slice(1, 3, &[c_[0], c_[1], 0.0]);
        let p_exam = [c_.iter().sum::<f64>(), s_.iter().sum::<f64>()];
        let diff = [
            (&j1 - &j1_exam).amax(),
            (&j2 - &j2_exam).amax(),
            (p[0] - p_exam[0]).abs().max((p[1] - p_exam[1]).abs()),
            (ya - (s_[0] + s_[1])).abs(),
            (&j1t * &t - &j1).amax().max((&j2t * &t - &j2).amax()),
            (pr[0] - p[0])
                .abs()
                .max((pr[1] - p[1]).abs())
                .max((yar - ya).abs()),
        ];
        let d = diff.iter().copied().fold(0.0, f64::max);
        worst = worst.max(d);
        let mut je = DMatrix::zeros(3, 3);
        je.view_mut((0, 0), (2, 3)).copy_from(&j1);
        je.view_mut((2, 0), (1, 3)).copy_from(&j2);
        rows.push(json!({
            "label": label,
            "q": q,
            "theta": theta,
            "p": p,
            "y_a": ya,
            "J1": json_rows(&j1),
            "J2": json_rows(&j2),
            "J1_theta": json_rows(&j1t),
            "J2_theta": json_rows(&j2t),
            "det_JE": je.determinant(),
            "det_JE_exam": -c_[2] * (q[1] - q[0]).sin(),
            "max_difference_from_exam": d,
        }));
        let _ = writeln!(s, "\n  q = {text} rad — {label}");
        let _ = writeln!(s, "    θ = {} rad", tuple(&theta, 4));
        let _ = writeln!(s, "    p = {} m, y_a = {} m", tuple(&p, 4), num(ya, 0, 4));
        let _ = writeln!(
            s,
            "    {:<12}{:<36}relative angles θ (J_θ = J_q T⁻¹)",
            "", "absolute angles q"
        );
        for (k, (a, b)) in matrix_rows(&j1, 9, 4)
            .iter()
            .zip(matrix_rows(&j1t, 9, 4))
            .enumerate()
        {
            let _ = writeln!(s, "    {:<12}{a:<36}{b}", if k == 0 { "J1" } else { "" });
        }
        let _ = writeln!(
            s,
            "    {:<12}{:<36}{}",
            "J2",
            matrix_rows(&j2, 9, 4)[0],
            matrix_rows(&j2t, 9, 4)[0]
        );
        let _ = writeln!(
            s,
            "    det [J1; J2] = {} (exam: −cos q3 sin(q2 − q1) = {})",
            num(je.determinant(), 0, 6),
            num(-c_[2] * (q[1] - q[0]).sin(), 0, 6)
        );
        let _ = writeln!(
            s,
            "    vs the exam's closed forms J1 = [−s1 −s2 −s3; c1 c2 c3], J2 = [c1 c2 0]: max |difference| {d:.1e}"
        );
    }
    let _ = writeln!(
        s,
        "\n  every computed value agrees with the exam's closed forms to {worst:.1e}"
    );
    let json = json!({
        "model": "builtin:planar3r-absolute",
        "T": json_rows(&t),
        "configurations": rows,
        "max_difference_from_exam": worst,
    });
    Ok((s, json))
}

/// Exercise 2: B(q) and c(q, q̇) of the RP robot against the exam's closed forms; the text
/// and its numbers.
fn exercise2() -> anyhow::Result<(String, serde_json::Value)> {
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
