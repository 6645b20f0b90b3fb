//! Constrained dynamics and simulation: the exam's exercise 2 against its 60-digit fixture
//! (every state of every parameter set, and the reference trajectory), and properties.

use crate::common::*;
use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::io::scenario::{self, Integrator};
use nullspace::sim::constrained::SimOutcome;
use nullspace::{Data, builtin, dynamics};

fn line(k: f64) -> Constraint {
    Constraint::new(
        "line",
        ConstraintKind::PointCoordinate {
            frame: "ee".into(),
            point: nalgebra::Vector3::zeros(),
            component: 0,
            value: k,
        },
    )
}

/// Every state of every parameter set: B, c, A, Ȧ, Ȧq̇, A B⁻¹Aᵀ, A_B^#, the projection, q̈ and
/// λ, by both methods.
#[test]
fn exam_exercise_2_on_every_state() {
    let fx = fixture("seed_ex2_rp_constrained.json");
    for set in fx["parameter_sets"].as_array().unwrap() {
        let p = &set["params"];
        let model = rp_line_with(p);
        let k = p["k"].as_f64().unwrap();
        let mut cs = ConstraintSet::new(&model, vec![line(k)]).unwrap();
        let mut data = Data::new(&model);
        let mut solver = ConstrainedSolver::new(2, 1);
        for st in set["states"].as_array().unwrap() {
            let id = format!("{}/{}", p["name"], st["id"]);
            let (q, v, u) = (vecf(&st["q"]), vecf(&st["qdot"]), vecf(&st["u"]));
            cs.evaluate_with_adot(&model, &mut data, &q, &v).unwrap();
            let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
            let c = dynamics::nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap()
                .to_vec();
            assert_mat_close(&format!("{id} B"), &b, &matf(&st["B"]), 1e-12);
            assert_close(&format!("{id} c"), &c, &vecf(&st["c"]), 1e-12);
            assert_mat_close(&format!("{id} A"), cs.jacobian(), &matf(&st["A"]), 1e-12);
            assert_mat_close(&format!("{id} Adot"), cs.adot(), &matf(&st["Adot"]), 1e-12);
            assert_close(
                &format!("{id} Adot qdot"),
                cs.adot_qdot(),
                &[st["Adot_qdot"].as_f64().unwrap()],
                1e-12,
            );
            solver
                .solve_projection(&b, &c, cs.jacobian(), cs.adot_qdot(), &u)
                .unwrap();
            assert_close(
                &format!("{id} A B⁻¹ Aᵀ"),
                &solver.schur()[..1],
                &[st["A_Binv_AT"].as_f64().unwrap()],
                1e-12,
            );
            assert_mat_close(
                &format!("{id} A_B#"),
                solver.a_b_pinv(),
                &matf(&st["A_B_pinv"]),
                1e-12,
            );
            assert_mat_close(
                &format!("{id} projection"),
                solver.projector(),
                &matf(&st["projection"]),
                1e-12,
            );
            assert_close(
                &format!("{id} qdd (projection)"),
                solver.qdd(),
                &vecf(&st["qdd"]),
                1e-12,
            );
            assert_close(
                &format!("{id} lambda (projection)"),
                solver.lambda(),
                &[st["lambda"].as_f64().unwrap()],
                1e-12,
            );
            solver
                .solve_kkt(&b, &c, cs.jacobian(), cs.adot_qdot(), &u)
                .unwrap();
            assert_close(
                &format!("{id} qdd (KKT)"),
                solver.qdd(),
                &vecf(&st["qdd"]),
                1e-12,
            );
            assert_close(
                &format!("{id} lambda (KKT)"),
                solver.lambda(),
                &[st["lambda"].as_f64().unwrap()],
                1e-12,
            );
            // A q̈ + Ȧq̇ = 0
            let aq: f64 = (0..2)
                .map(|i| cs.jacobian()[(0, i)] * solver.qdd()[i])
                .sum::<f64>()
                + cs.adot_qdot()[0];
            assert!(aq.abs() < 1e-12, "{id}: A q̈ + Ȧq̇ = {aq}");
        }
    }
}

fn ex2_scenario(edit: impl FnOnce(&mut scenario::ScenarioFile)) -> scenario::Scenario {
    let mut file = scenario::parse(builtin::scenario_text("ex2").unwrap(), "builtin:ex2").unwrap();
    edit(&mut file);
    scenario::build(file, "builtin:ex2", None, &[]).unwrap()
}

/// The reference trajectory: RK4 with Δt = 1e-4, no stabilisation, 2 s.
#[test]
fn exam_exercise_2_reference_trajectory() {
    let fx = fixture("seed_ex2_rp_constrained.json");
    let tr = &fx["trajectory"];
    assert_eq!(tr["params"], "P0");
    let sc = ex2_scenario(|f| {
        let s = f.simulation.get_or_insert_with(Default::default);
        s.dt = Some(tr["dt"].as_f64().unwrap());
        s.duration = Some(2.0);
        s.sample_dt = Some(0.1);
        s.project = Some(false);
        s.method = Some("kkt".into());
    });
    assert_close("q0", &sc.initial_q, &vecf(&tr["q0"]), 1e-15);
    assert_close("qdot0", &sc.initial_v, &vecf(&tr["qdot0"]), 1e-15);
    let r = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(r.summary.outcome, SimOutcome::Completed);
    let samples = tr["samples"].as_array().unwrap();
    assert_eq!(r.samples.len(), samples.len());
    for (got, want) in r.samples.iter().zip(samples) {
        let t = want["t"].as_f64().unwrap();
        assert!((got.t - t).abs() < 1e-9);
        // the same method and step: agreement to rounding (estimated_error ≈ 1e-14)
        assert_close(&format!("q at t = {t}"), &got.q, &vecf(&want["q"]), 1e-11);
        assert_close(
            &format!("q̇ at t = {t}"),
            &got.v,
            &vecf(&want["qdot"]),
            1e-11,
        );
        assert_close(
            &format!("λ at t = {t}"),
            &got.lambda,
            &[want["lambda"].as_f64().unwrap()],
            1e-10,
        );
    }
    assert!(
        r.summary.max_h < 1e-12,
        "no stabilisation, RK4 at 1e-4: drift {}",
        r.summary.max_h
    );
}

/// No input, no gravity: energy is conserved over 10 s by RK45 with tight tolerances; with
/// projection the drift of h stays ≤ 1e-10.
#[test]
fn energy_and_constraint_drift_over_ten_seconds() {
    let sc = ex2_scenario(|f| {
        f.input = None;
        let s = f.simulation.get_or_insert_with(Default::default);
        s.integrator = Some("rk45".into());
        s.rtol = Some(1e-11);
        s.atol = Some(1e-13);
        s.duration = Some(10.0);
        s.sample_dt = Some(0.05);
        s.project = Some(false);
    });
    assert!(matches!(sc.simulation.integrator, Integrator::Rk45 { .. }));
    let r = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(r.summary.outcome, SimOutcome::Completed);
    assert!(
        r.summary.energy_drift < 1e-8,
        "relative energy drift {}",
        r.summary.energy_drift
    );
    assert!(r.summary.energy_start > 0.0);
    let sc = ex2_scenario(|f| {
        let s = f.simulation.get_or_insert_with(Default::default);
        s.duration = Some(10.0);
        s.project = Some(true);
        s.dt = Some(1e-3);
    });
    let r = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(r.summary.outcome, SimOutcome::Completed);
    assert!(
        r.summary.max_h <= 1e-10,
        "with projection: max |h| = {}",
        r.summary.max_h
    );
    assert!(
        r.summary.max_a_qdot <= 1e-10,
        "max |A q̇| = {}",
        r.summary.max_a_qdot
    );
    // without projection nor stabilisation the drift is visible at this step, and Baumgarte
    // brings it down
    let drift = |baumgarte: Option<scenario::BaumgarteFile>| {
        let sc = ex2_scenario(|f| {
            let s = f.simulation.get_or_insert_with(Default::default);
            s.integrator = Some("symplectic_euler".into());
            s.duration = Some(10.0);
            s.project = Some(false);
            s.dt = Some(1e-3);
            s.max_constraint_error = Some(1.0);
            s.baumgarte = baumgarte;
        });
        nullspace::io::run::simulate(&sc, &mut |_| {})
            .unwrap()
            .summary
            .max_h
    };
    let free = drift(None);
    let stabilised = drift(Some(scenario::BaumgarteFile {
        alpha: 10.0,
        beta: 10.0,
    }));
    assert!(
        stabilised < 0.1 * free,
        "Baumgarte {stabilised} vs none {free}"
    );
}

/// An infeasible initial state is an error, and a diverging run keeps its trajectory.
#[test]
fn infeasible_start_and_divergence_are_reported() {
    // a point on x = 5 with a link that reaches at most... the RP robot reaches any x > 0, so
    // hold the end-effector at a point it cannot reach while its angle is fixed
    let mut file = scenario::parse(builtin::scenario_text("ex2").unwrap(), "builtin:ex2").unwrap();
    file.constraints.push(scenario::ConstraintEntry {
        name: "angle".into(),
        kind: nullspace::io::scenario_schema::ConstraintKindFile::JointValue(
            nullspace::io::scenario_schema::JointValueFile {
                coordinate: Some("q1".into()),
                value: Some(nullspace::model::description::Scalar::Number(
                    std::f64::consts::FRAC_PI_2,
                )),
            },
        ),
    });
    let sc = scenario::build(file, "builtin:ex2", None, &[]).unwrap();
    let e = nullspace::io::run::simulate(&sc, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("infeasible"), "{e}");
    // a huge input with no projection and a tight limit: stops, trajectory kept
    let sc = ex2_scenario(|f| {
        f.input = Some(scenario::InputFile {
            kind: None,
            u: Some(vec![2000.0.into(), 0.0.into()]),
            steps: vec![],
            file: None,
            kp: None,
            kd: None,
            q: None,
            v: None,
            gravity_compensation: None,
        });
        let s = f.simulation.get_or_insert_with(Default::default);
        s.project = Some(false);
        s.dt = Some(0.02);
        s.max_constraint_error = Some(1e-6);
    });
    let r = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    assert!(
        matches!(r.summary.outcome, SimOutcome::Diverged { .. }),
        "{:?}",
        r.summary.outcome
    );
    assert!(r.samples.len() >= 2);
    assert!(r.samples.iter().all(|s| s.q.iter().all(|x| x.is_finite())));
}

/// A parallelogram four-bar linkage, built as a 3R chain whose tip is pinned to the ground
/// (a loop constraint with a redundant z row), moves as the compound pendulum
/// `J φ̈ = −g r (m1 + mc) cos φ` (φ the crank angle from x0, J = 2 (I1 + m1 r²/4) + mc r²),
/// integrated independently here.
#[test]
fn four_bar_linkage_matches_an_independent_one_dof_model() {
    use nullspace::model::description::*;
    let (r, l, m1, mc) = (0.5, 1.2, 0.8, 1.5);
    let i1 = m1 * r * r / 12.0;
    let link = |length: f64, mass: f64, izz: f64| PlanarLinkDescription {
        joint: "R".into(),
        length: Some(length.into()),
        mass: Some(mass.into()),
        com: Some((length / 2.0).into()),
        inertia: Some(izz.into()),
        limits: None,
    };
    let mut d = ModelDescription::new("four_bar").gravity([0.0, -9.81, 0.0]);
    d.planar = Some(PlanarDescription {
        links: vec![
            link(r, m1, i1),
            link(l, mc, mc * l * l / 12.0),
            link(r, m1, i1),
        ],
    });
    let dir = std::env::temp_dir().join(format!("nullspace-four-bar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model_path = dir.join("four_bar.toml");
    std::fs::write(&model_path, nullspace::io::toml::to_string(&d).unwrap()).unwrap();
    let phi0 = -std::f64::consts::FRAC_PI_2 + 0.3;
    let text = format!(
        r#"format = "nullspace-scenario"
version = 1
name = "four_bar"
model = "{}"
[[constraints]]
name = "loop"
type = "point_at"
frame = "ee"
position = [{l}, 0, 0]
[initial]
q = [{phi0}, {}, {}]
[simulation]
integrator = "rk45"
rtol = 1e-11
atol = 1e-13
duration = 3.0
sample_dt = 0.05
project = false
"#,
        model_path.display(),
        -phi0,
        phi0 + std::f64::consts::PI
    );
    let file = scenario::parse(&text, "four_bar.toml").unwrap();
    let sc = scenario::build(file, "four_bar.toml", Some(&dir), &[]).unwrap();
    let res = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(res.summary.outcome, SimOutcome::Completed);
    assert!(res.summary.max_h < 1e-8, "{}", res.summary.max_h);
    // the independent model, RK4 with a fine step
    let j = 2.0 * (i1 + m1 * r * r / 4.0) + mc * r * r;
    let k = 9.81 * r * (m1 + mc);
    let f = |x: [f64; 2]| [x[1], -k / j * x[0].cos()];
    let (mut x, dt) = ([phi0, 0.0], 1e-4_f64);
    let mut t = 0.0;
    let mut crossings = 0;
    for s in &res.samples {
        while t < s.t - 1e-12 {
            let h = dt.min(s.t - t);
            let k1 = f(x);
            let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]]);
            let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]]);
            let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
            x = [
                x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            t += h;
        }
        assert!(
            (s.q[0] - x[0]).abs() < 1e-7,
            "crank angle at t = {}: {} vs {}",
            s.t,
            s.q[0],
            x[0]
        );
        // the coupler stays horizontal: its absolute angle θ1 + θ2 is 0
        assert!((s.q[0] + s.q[1]).abs() < 1e-8);
        if s.t > 0.0 && s.v[0].signum() != res.samples[0].v[0].signum() {
            crossings += 1;
        }
    }
    assert!(crossings > 0, "it swings");
    // the z row is redundant (planar robot): λ stays finite
    assert!(
        res.samples
            .iter()
            .all(|s| s.lambda.iter().all(|x| x.is_finite()))
    );
}

/// Task-space control through the priority solver at the acceleration level: the 3R robot in
/// a vertical plane brings its end-effector to a target and holds it against gravity.
#[test]
fn task_space_input_reaches_its_target() {
    let text = r#"format = "nullspace-scenario"
version = 1
name = "reach"
model = "builtin:planar3r-absolute"
[model_options]
gravity = [0, -9.81, 0]
[[tasks]]
name = "p"
type = "position"
frame = "ee"
components = "xy"
target = [1.5, 1.2]
gain = 6.0
[[tasks]]
name = "posture"
type = "joint"
target = [0.5, 1.0, 1.5]
gain = 2.0
[initial]
q = [0.2, 0.6, 1.0]
[input]
type = "task"
[simulation]
integrator = "rk4"
dt = 0.002
duration = 4.0
sample_dt = 0.05
"#;
    let sc = scenario::build(
        scenario::parse(text, "reach.toml").unwrap(),
        "reach.toml",
        None,
        &[],
    )
    .unwrap();
    let r = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(r.summary.outcome, SimOutcome::Completed);
    let model = &sc.model;
    let mut data = Data::new(model);
    let last = r.samples.last().unwrap();
    nullspace::kinematics::forward_kinematics(model, &mut data, &last.q).unwrap();
    let p = nullspace::kinematics::frame_placement(model, &data, model.frame_id("ee").unwrap())
        .unwrap()
        .translation;
    assert!(
        (p.x - 1.5).abs() < 1e-3 && (p.y - 1.2).abs() < 1e-3,
        "end-effector at ({}, {})",
        p.x,
        p.y
    );
    // it holds the position against gravity: u ≠ 0 and the velocity has died out
    assert!(last.u.iter().any(|u| u.abs() > 1.0), "{:?}", last.u);
    assert!(last.v.iter().all(|v| v.abs() < 5e-2), "{:?}", last.v);
}
