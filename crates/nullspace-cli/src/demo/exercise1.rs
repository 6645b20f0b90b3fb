//! The demo's task-priority part of exercise 1: the classification of the exam's special
//! configurations, a CLIK run through an algorithmic singularity (exact against damped), and
//! the singularity map of the exam's robot.

use crate::artifacts::clik::{ClikPair, err_norm, kinematic_files};
use crate::artifacts::singularity_map::SingularityMap;
use crate::render::format::{json_rows, matrix_rows, num, tuple};
use crate::render::plot::{LineChart, Series};
use nalgebra::{DMatrix, Matrix6xX};
use nullspace::builtin;
use nullspace::io::scenario;
use nullspace::io::scenario::Scenario;
use nullspace::kinematics::ReferenceFrame;
use nullspace::model::description::{CoordinatesDescription, Scalar};
use nullspace::redundancy::clik::{ClikOutcome, ClikRun};
use nullspace::redundancy::{PrioritySettings, clik};
use nullspace::{Data, Model, kinematics};
use serde_json::json;
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The exam's special configurations, one per class.
fn special() -> Vec<(&'static str, &'static str, [f64; 3])> {
    vec![
        (
            "regular",
            "(π/6, 2π/3, −π/4)",
            [PI / 6.0, 2.0 * PI / 3.0, -PI / 4.0],
        ),
        (
            "J1 singular: all links on a radial line",
            "(π/4, π/4, 5π/4)",
            [PI / 4.0, PI / 4.0, 5.0 * PI / 4.0],
        ),
        (
            "J2 singular: links 1, 2 folded on the y0 axis",
            "(π/2, −π/2, 0)",
            [PI / 2.0, -PI / 2.0, 0.0],
        ),
        (
            "type 1: third link vertical",
            "(π/6, 2π/3, π/2)",
            [PI / 6.0, 2.0 * PI / 3.0, PI / 2.0],
        ),
        (
            "type 2: first two links aligned",
            "(π/6, π/6, −π/3)",
            [PI / 6.0, PI / 6.0, -PI / 3.0],
        ),
        (
            "types 1 and 2 together",
            "(0, 0, π/2)",
            [0.0, 0.0, PI / 2.0],
        ),
    ]
}

/// The exam's scenario with the CLIK settings of the demo: hold p where it starts, raise
/// y_a at 0.25 m/s; the self-motion that keeps p cannot raise y_a past its maximum, where
/// J2 P1 = 0 (an algorithmic singularity).
pub fn clik_scenario() -> anyhow::Result<Scenario> {
    let mut file = scenario::parse(nullspace::builtin::scenario_text("ex1")?, "builtin:ex1")?;
    file.tasks[0].velocity = Some(vec![Scalar::Number(0.0), Scalar::Number(0.0)]);
    file.tasks[0].gain = Some(Scalar::Number(5.0));
    file.tasks[1].velocity = Some(vec![Scalar::Number(0.25)]);
    file.tasks[1].gain = Some(Scalar::Number(5.0));
    file.clik = Some(scenario::ClikFile {
        dt: Some(1e-3),
        duration: Some(3.0),
        max_joint_speed: Some(50.0),
        tolerance: None,
        limits: None,
    });
    Ok(scenario::build(file, "builtin:ex1 (demo CLIK)", None, &[])?)
}

/// The two-task part of exercise 1, computed once: the text and the numbers (JSON) of the
/// demo, and what its page shows — the CLIK scenario, its exact and damped runs, the map.
pub struct Exercise1 {
    /// The text report.
    pub text: String,
    /// Its numbers.
    pub json: serde_json::Value,
    /// The CLIK scenario ([`clik_scenario`]).
    pub scenario: Scenario,
    /// Its runs.
    pub runs: ClikPair,
    /// The map over (q2, q3), q1 = 0.3.
    pub map: SingularityMap,
}

/// The two-task part of exercise 1; writes its CSVs and SVGs to `out`.
pub fn exercise1_priority(out: &Path) -> anyhow::Result<Exercise1> {
    let mut s = String::new();
    let sc = scenario::load("builtin:ex1", &[])?;
    let _ = writeln!(
        s,
        "\nExercise 1, the two tasks together (scenario builtin:ex1: p on level 1, y_a on level 2)"
    );
    let _ = writeln!(
        s,
        "  desired v_d = (0.1, −0.2) m/s, ẏ_a,d = 0.3 m/s; q̇ by the exam's eq. (4) (exact pseudoinverses)"
    );
    let configurations = special_configurations(&sc, &mut s)?;

    // the CLIK run
    let csc = clik_scenario()?;
    let runs = ClikPair::run(&csc)?;
    std::fs::create_dir_all(out)?;
    let (written, clik) = clik_figures(&csc, &runs, out, &mut s)?;

    // the singularity map
    let (map, ps, singularity_map) = singularity_map(&sc, out, &mut s)?;
    let mut files = kinematic_files(&csc, &runs, Some(&map), out)?;
    crate::write_file(&ps, &map.svg)?;
    files.extend(written);
    files.push(ps);
    let json = json!({
        "scenario": sc.file.name,
        "desired": {"p": [0.1, -0.2], "y_a": [0.3]},
        "configurations": configurations,
        "clik": clik,
        "singularity_map": singularity_map,
        "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
    });
    let _ = writeln!(s, "\nfiles written:");
    for p in &files {
        let _ = writeln!(s, "  {}", p.display());
    }
    Ok(Exercise1 {
        text: s,
        json,
        scenario: csc,
        runs,
        map,
    })
}

/// The analysis at the special configurations: text to `s`, one JSON object each.
fn special_configurations(sc: &Scenario, s: &mut String) -> anyhow::Result<Vec<serde_json::Value>> {
    let mut configurations = Vec::new();
    for (label, text, q) in special() {
        let desired: Vec<Vec<f64>> = vec![vec![0.1, -0.2], vec![0.3]];
        let a = crate::artifacts::analysis::compute(
            sc,
            &q,
            desired,
            PrioritySettings::default(),
            nullspace::singularity::AnalysisSettings::default().near_singular_ratio,
        )?;
        let an = &a.analysis;
        let _ = writeln!(s, "\n  q = {text} — {label}");
        let _ = writeln!(
            s,
            "    rank J1 = {}, rank J2 = {}, rank J_E = {}, det J_E = {}, σ_min(J2 P1) = {}",
            an.tasks[0].rank,
            an.tasks[1].rank,
            an.extended.rank,
            num(an.extended.det.unwrap_or(0.0), 0, 6),
            num(an.levels[1].projected_sigma_min, 0, 6)
        );
        let _ = writeln!(s, "    {}", an.classification.description);
        let _ = writeln!(
            s,
            "    q̇ = {} rad/s; achieved J1 q̇ = {}, J2 q̇ = {}",
            tuple(&a.qdot, 4),
            tuple(&a.achieved[0], 4),
            tuple(&a.achieved[1], 4)
        );
        configurations.push(json!({
            "label": label,
            "q": q,
            "analysis": crate::artifacts::analysis::to_json(sc, sc.stack()?, &a),
        }));
    }

    Ok(configurations)
}

/// The CLIK run's figures (`clik_qdot.svg`, `clik_errors.svg`, `clik_sigma.svg`, written to
/// `out`) and its text (to `s`); returns the files and the run's JSON.
fn clik_figures(
    csc: &Scenario,
    runs: &ClikPair,
    out: &Path,
    s: &mut String,
) -> anyhow::Result<(Vec<PathBuf>, serde_json::Value)> {
    let (exact, damped) = (&runs.exact, &runs.damped);
    let mut written = Vec::new();
    let mut markers = Vec::new();
    if let ClikOutcome::Diverged { t, .. } = exact.outcome {
        markers.push((t, "exact diverges".to_string()));
    }
    // the algorithmic singularity: where σ_min(J2 P1) is smallest on the damped run
    let (t_sing, s_sing) = damped
        .samples
        .iter()
        .map(|x| (x.t, x.sigma_min[1]))
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    markers.push((
        t_sing,
        "closest to the algorithmic singularity (levels 1, 2)".to_string(),
    ));
    for (name, chart) in clik_charts(exact, damped, markers) {
        let p = out.join(name);
        crate::write_file(&p, &chart.to_svg(820.0, 360.0))?;
        written.push(p);
    }
    let max_speed = |r: &ClikRun| r.samples.iter().map(|x| x.qdot_norm()).fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "\n  CLIK (Δt = 1 ms, 3 s, gains 5/s): hold p at its start, raise y_a at 0.25 m/s from q0 = (π/6, 2π/3, −π/4)."
    );
    let _ = writeln!(
        s,
        "  The self-motion that keeps p cannot lift y_a past its maximum, where J2 P1 = 0: an algorithmic singularity."
    );
    match exact.outcome {
        ClikOutcome::Diverged { t, joint_speed } => {
            let _ = writeln!(
                s,
                "    exact:  diverged at t = {t:.3} s (a joint speed reached {joint_speed:.1} rad/s, limit 50)"
            );
        }
        ClikOutcome::Completed => {
            let _ = writeln!(
                s,
                "    exact:  completed; max |q̇| = {:.2} rad/s",
                max_speed(exact)
            );
        }
    }
    let last = damped
        .samples
        .last()
        .map(|x| (err_norm(&x.errors[0]), err_norm(&x.errors[1])))
        .unwrap_or((0.0, 0.0));
    let _ = writeln!(
        s,
        "    damped: completed; max |q̇| = {:.2} rad/s; σ_min(J2 P1) down to {:.1e} at t = {t_sing:.3} s; final |e_p| = {:.1e} m, |e_ya| = {:.3} m (y_a stays at its reachable maximum)",
        max_speed(damped),
        s_sing,
        last.0,
        last.1
    );
    let outcome = |r: &ClikRun| match r.outcome {
        ClikOutcome::Completed => json!({"completed": true, "max_qdot_norm": max_speed(r)}),
        ClikOutcome::Diverged { t, joint_speed } => {
            json!({"completed": false, "diverged_at": t, "joint_speed": joint_speed})
        }
    };
    let clik = json!({
        "dt": csc.dt,
        "duration": csc.duration,
        "exact": outcome(exact),
        "damped": outcome(damped),
        "closest_to_the_algorithmic_singularity": {"t": t_sing, "sigma_min_level_2": s_sing},
        "damped_final_errors": {"p": last.0, "y_a": last.1},
    });
    Ok((written, clik))
}

/// The singularity map over (q2, q3) at q1 = 0.3 (121 × 121), its text (to `s`), the path its
/// SVG goes to in `out`, and its JSON.
fn singularity_map(
    sc: &Scenario,
    out: &Path,
    s: &mut String,
) -> anyhow::Result<(SingularityMap, PathBuf, serde_json::Value)> {
    let ps = out.join("singularities.svg");
    let base = crate::artifacts::singularity_map::base_configuration(sc, &["q1=0.3".to_string()])?;
    let sw = crate::artifacts::singularity_map::sweep(
        sc,
        [1, 2],
        &base,
        [(-PI, PI); 2],
        121,
        crate::artifacts::singularity_map::MAP_RATIO,
        false,
    )?;
    let map = SingularityMap::new(sc, &sw, "q1 = 0.3")?;
    use crate::artifacts::singularity_map::Near;
    let count = |a: Near, b: Near| sw.points.iter().filter(|p| p.3 == a || p.3 == b).count();
    let (near_task, near_alg) = (
        count(Near::Task, Near::TaskSingular),
        count(Near::Algorithmic, Near::AlgorithmicSingular),
    );
    let _ = writeln!(
        s,
        "\n  singularity map over (q2, q3) ∈ [−π, π]², q1 = 0.3, 121×121 points: {near_task} near a task singularity, {near_alg} near an algorithmic one (condition number > {})",
        1.0 / crate::artifacts::singularity_map::MAP_RATIO
    );
    let _ = writeln!(
        s,
        "    the algorithmic loci are the lines q3 = ±π/2 (type 1) and q2 = q1, q1 − π (type 2); J1 is singular at the isolated points where also sin(q3 − q2) = 0."
    );
    let json = json!({
        "axes": ["q2", "q3"],
        "fixed": {"q1": 0.3},
        "grid": 121,
        "near_singular_ratio": crate::artifacts::singularity_map::MAP_RATIO,
        "near_task_singularity": near_task,
        "near_algorithmic_singularity": near_alg,
    });
    Ok((map, ps, json))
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

/// Exercise 1's kinematics: the text and its numbers.
pub fn exam_kinematics() -> anyhow::Result<(String, serde_json::Value)> {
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
        let (d, row) = kinematics_at(
            &mut absolute,
            &mut relative,
            t.clone(),
            (label, text, q),
            &mut s,
        )?;
        worst = worst.max(d);
        rows.push(row);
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

/// Exercise 1's kinematics at one configuration (label, q as text, q), in absolute and
/// relative angles, against the exam's closed forms: the text (to `s`), the largest
/// difference and the JSON row.
fn kinematics_at(
    absolute: &mut Robot,
    relative: &mut Robot,
    t: DMatrix<f64>,
    (label, text, q): (&str, &str, [f64; 3]),
    s: &mut String,
) -> anyhow::Result<(f64, serde_json::Value)> {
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
    let mut je = DMatrix::zeros(3, 3);
    je.view_mut((0, 0), (2, 3)).copy_from(&j1);
    je.view_mut((2, 0), (1, 3)).copy_from(&j2);
    let row = json!({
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
    });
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
    Ok((d, row))
}

/// The CLIK run's three charts, with their file names: |q̇|, the task errors and σ_min per
/// level, exact against damped, with the `markers`.
fn clik_charts(
    exact: &ClikRun,
    damped: &ClikRun,
    markers: Vec<(f64, String)>,
) -> [(&'static str, LineChart); 3] {
    let series = |run: &ClikRun, name: &str, f: &dyn Fn(&clik::ClikSample) -> f64| Series {
        name: name.to_string(),
        x: run.samples.iter().map(|x| x.t).collect(),
        y: run.samples.iter().map(f).collect(),
    };
    let chart = LineChart {
        title: "CLIK through an algorithmic singularity: joint-velocity norm".into(),
        x_label: "t (s)".into(),
        y_label: "|q̇| (rad/s)".into(),
        series: vec![
            series(exact, "exact (eq. 4)", &|x| x.qdot_norm()),
            series(damped, "damped least squares", &|x| x.qdot_norm()),
        ],
        log_y: true,
        markers: markers.clone(),
    };
    let errors = LineChart {
        title: "task errors".into(),
        x_label: "t (s)".into(),
        y_label: "|e| (m)".into(),
        series: vec![
            series(exact, "p, exact", &|x| err_norm(&x.errors[0])),
            series(exact, "y_a, exact", &|x| err_norm(&x.errors[1])),
            series(damped, "p, damped", &|x| err_norm(&x.errors[0])),
            series(damped, "y_a, damped", &|x| err_norm(&x.errors[1])),
        ],
        log_y: false,
        markers: markers.clone(),
    };
    let sigma = LineChart {
        title: "σ_min of the projected Jacobian per level".into(),
        x_label: "t (s)".into(),
        y_label: "σ_min".into(),
        series: vec![
            series(exact, "level 1 (J1), exact", &|x| x.sigma_min[0]),
            series(exact, "level 2 (J2 P1), exact", &|x| x.sigma_min[1]),
            series(damped, "level 1 (J1), damped", &|x| x.sigma_min[0]),
            series(damped, "level 2 (J2 P1), damped", &|x| x.sigma_min[1]),
        ],
        log_y: true,
        markers,
    };
    [
        ("clik_qdot.svg", chart),
        ("clik_errors.svg", errors),
        ("clik_sigma.svg", sigma),
    ]
}
