//! Constrained dynamics and simulation: the exam's exercise 2 against its 60-digit fixture
//! (every state of every parameter set, and the reference trajectory), and properties.

use crate::common::*;
use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::io::scenario::{self, Integrator};
use nullspace::sim::constrained::{SimOutcome, simulate};
use nullspace::{Data, builtin, dynamics};
use serde_json::Value;

fn rp_model(params: &Value) -> nullspace::Model {
    let mut d = builtin::description("rp-line").unwrap();
    for name in ["I1", "I2", "m2", "d", "k"] {
        d.description
            .set_parameter(name, params[name].as_f64().unwrap())
            .unwrap();
    }
    d.build().unwrap()
}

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
        let model = rp_model(p);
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
    let r = simulate(&sc, &mut |_| {}).unwrap();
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
    let r = simulate(&sc, &mut |_| {}).unwrap();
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
    let r = simulate(&sc, &mut |_| {}).unwrap();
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
        simulate(&sc, &mut |_| {}).unwrap().summary.max_h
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
    file.constraints.push(scenario::ConstraintFile {
        name: "angle".into(),
        kind: "joint_value".into(),
        coordinate: Some("q1".into()),
        value: Some(nullspace::model::description::Scalar::Number(
            std::f64::consts::FRAC_PI_2,
        )),
        ..serde_json::from_str::<scenario::ConstraintFile>(r#"{"name": "x", "type": "formula"}"#)
            .unwrap()
    });
    let sc = scenario::build(file, "builtin:ex2", None, &[]).unwrap();
    let e = simulate(&sc, &mut |_| {}).unwrap_err().to_string();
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
    let r = simulate(&sc, &mut |_| {}).unwrap();
    assert!(
        matches!(r.summary.outcome, SimOutcome::Diverged { .. }),
        "{:?}",
        r.summary.outcome
    );
    assert!(r.samples.len() >= 2);
    assert!(r.samples.iter().all(|s| s.q.iter().all(|x| x.is_finite())));
}
