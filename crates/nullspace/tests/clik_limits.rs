//! Issue 12 §2/§4: CLIK with a solver choice (exact, damped, sns, osns) and the model's
//! joint limits used by default.

use nullspace::io::scenario::{self, Scenario};
use nullspace::redundancy::bounds::{ModelLimits, velocity_box};
use nullspace::redundancy::clik::{
    self, ClikOutcome, ClikSettings, ClikStepper, StackSolverChoice,
};
use nullspace::redundancy::sns::SnsVariant;
use nullspace::redundancy::{Method, PrioritySettings};

/// The panda's hand sent to a point while a second task drives the elbow (joint 4,
/// q4 ∈ [−3.0718, −0.0698]) towards 0.3 rad, beyond its upper limit: with the limits the
/// elbow stops at −0.0698.
const PANDA_ELBOW: &str = r#"
format = "nullspace-scenario"
version = 1
name = "panda_elbow"
model = "builtin:panda"
[model_options]
lock = { panda_finger_joint1 = 0.0 }
[[tasks]]
name = "pos"
type = "position"
frame = "panda_hand_tcp"
target = [0.55, 0.0, 0.45]
gain = 5.0
[[tasks]]
name = "elbow"
type = "joint"
coordinates = ["panda_joint4"]
target = [0.3]
gain = 2.0
[solver]
method = "METHOD"
[initial]
q = [0, -0.3, 0, -1.2, 0, 1.5, 0.8]
[clik]
duration = 1.0
"#;

fn panda(method: &str) -> Scenario {
    let text = PANDA_ELBOW.replace("METHOD", method);
    scenario::build(scenario::parse(&text, "t").unwrap(), "t", None, &[]).unwrap()
}

fn limits(sc: &Scenario) -> ModelLimits {
    ModelLimits::from_model(&sc.model)
}

/// Every sample inside the position limits and its q̇ inside the velocity limits.
fn assert_inside(sc: &Scenario, run: &clik::ClikRun) {
    let l = limits(sc);
    for s in &run.samples {
        for j in 0..sc.model.nv() {
            assert!(
                s.q[j] >= l.q_min[j] - 1e-12 && s.q[j] <= l.q_max[j] + 1e-12,
                "q{j} = {} at t = {}",
                s.q[j],
                s.t
            );
            assert!(
                s.qdot[j] >= l.v_min[j] - 1e-12 && s.qdot[j] <= l.v_max[j] + 1e-12,
                "q̇{j} = {} at t = {}",
                s.qdot[j],
                s.t
            );
        }
    }
    assert!(run.limits.is_empty(), "{:?}", run.limits);
}

#[test]
fn limits_are_on_by_default_and_hold_every_solver_inside_them() {
    for method in ["exact", "damped", "sns", "osns"] {
        let sc = panda(method);
        assert!(sc.limits);
        let run = nullspace::io::run::clik_scenario(&sc).unwrap();
        assert_eq!(run.solver, method);
        assert!(run.limits_used);
        assert_eq!(run.outcome, ClikOutcome::Completed);
        assert_inside(&sc, &run);
        // joint 4 (index 3) reaches its upper limit and is held there
        let l = limits(&sc);
        let last = run.samples.last().unwrap();
        assert!(
            l.q_max[3] - last.q[3] < 1e-3,
            "{method}: q4 = {}",
            last.q[3]
        );
        assert!(
            run.steps_scaled > 0 && run.limited_joints.contains(&3),
            "{method}: {run:?}"
        );
        assert!(
            last.saturated.contains(&3),
            "{method}: {:?}",
            last.saturated
        );
    }
    // at the limit the elbow task pushes q4 further: the exact step is scaled to a standstill
    // (α = 0, the hand stops short), while osns drops only the elbow level (s = [1, 0]) and
    // the hand goes on to its target
    let exact = nullspace::io::run::clik_scenario(&panda("exact")).unwrap();
    let osns = nullspace::io::run::clik_scenario(&panda("osns")).unwrap();
    assert_eq!(exact.samples.last().unwrap().step_scale, 0.0);
    assert_eq!(osns.samples.last().unwrap().scales, vec![1.0, 0.0]);
    let (re, ro) = (exact.residuals()[0], osns.residuals()[0]);
    assert!(ro < 0.5 * re, "osns |e_pos| = {ro}, exact {re}");
}

#[test]
fn without_limits_the_same_run_leaves_them() {
    let mut sc = panda("exact");
    sc.limits = false;
    let run = nullspace::io::run::clik_scenario(&sc).unwrap();
    assert!(!run.limits_used && run.steps_scaled == 0 && run.limited_joints.is_empty());
    assert!(run.samples.iter().all(|s| s.step_scale == 1.0));
    assert!(
        run.limits.iter().any(|v| v.joint == "panda_joint4"),
        "{:?}",
        run.limits
    );
}

#[test]
fn exact_and_damped_steps_are_scaled_uniformly_direction_kept() {
    let mut sc = panda("exact");
    sc.settings.method = Method::Damped;
    let inputs = nullspace::io::run::clik_inputs(&sc).unwrap();
    let on = ClikSettings {
        limits: true,
        ..sc.clik_settings()
    };
    let off = ClikSettings {
        limits: false,
        ..on
    };
    let choice = sc.solver_choice();
    let mut a = ClikStepper::new(&inputs, &on, &choice).unwrap();
    let mut b = ClikStepper::new(&inputs, &off, &choice).unwrap();
    let l = limits(&sc);
    let (mut lo, mut hi) = (vec![0.0; 7], vec![0.0; 7]);
    let mut q = sc.initial_q.clone();
    let mut scaled = 0;
    for step in 0..500 {
        let t = step as f64 * sc.dt;
        a.set_time(t).unwrap();
        b.set_time(t).unwrap();
        a.solve_at(&q).unwrap();
        b.solve_at(&q).unwrap();
        velocity_box(&l.view(), &q, sc.dt, &mut lo, &mut hi).unwrap();
        let (va, vb) = (a.qdot(), b.qdot());
        // va = α vb with one α ∈ [0, 1] for every joint
        let k = (0..7)
            .max_by(|&i, &j| vb[i].abs().total_cmp(&vb[j].abs()))
            .unwrap();
        let alpha = va[k] / vb[k];
        assert!((0.0..=1.0 + 1e-12).contains(&alpha), "α = {alpha}");
        for j in 0..7 {
            assert!(
                (va[j] - alpha * vb[j]).abs() <= 1e-12 * (1.0 + vb[j].abs()),
                "joint {j} at step {step}"
            );
            assert!(va[j] >= lo[j].min(0.0) - 1e-12 && va[j] <= hi[j].max(0.0) + 1e-12);
        }
        if alpha < 1.0 - 1e-12 {
            scaled += 1;
            // the largest α that fits: some joint is at its bound
            assert!((0..7).any(|j| (va[j] - hi[j]).abs() < 1e-9 || (va[j] - lo[j]).abs() < 1e-9));
        }
        a.advance(&mut q);
        // keep b's references in step with a's (both integrate ẋ_d the same way)
        let mut dummy = q.clone();
        b.advance(&mut dummy);
    }
    assert!(scaled > 10, "only {scaled} steps scaled");
}

#[test]
fn sns_scales_are_factors_in_0_1_and_1_when_the_step_fits() {
    for method in ["sns", "osns"] {
        let sc = panda(method);
        let run = nullspace::io::run::clik_scenario(&sc).unwrap();
        let first = &run.samples[0];
        // far from the limits at q0 with the first step's speeds inside the box: s = 1
        let mut sc_free = panda(method);
        sc_free.limits = false;
        let free = nullspace::io::run::clik_scenario(&sc_free).unwrap();
        let l = limits(&sc);
        let fits = (0..7).all(|j| {
            let v = free.samples[0].qdot[j];
            v <= l.v_max[j].min((l.q_max[j] - sc.initial_q[j]) / sc.dt)
                && v >= l.v_min[j].max((l.q_min[j] - sc.initial_q[j]) / sc.dt)
        });
        if fits {
            assert_eq!(first.scales, vec![1.0, 1.0]);
        }
        let mut below_one = false;
        for s in &run.samples {
            assert_eq!(s.scales.len(), 2);
            assert!(
                s.scales.iter().all(|x| (0.0..=1.0).contains(x)),
                "{:?}",
                s.scales
            );
            below_one |= s.scales.iter().any(|x| *x < 1.0);
            assert_eq!(s.step_scale, 1.0);
        }
        assert!(below_one, "{method}: the limit never bound");
    }
}

#[test]
fn osns_keeps_the_primary_task_direction_when_scaled() {
    let sc = panda("osns");
    let inputs = nullspace::io::run::clik_inputs(&sc).unwrap();
    let settings = sc.clik_settings();
    let mut st = ClikStepper::new(&inputs, &settings, &sc.solver_choice()).unwrap();
    let model = &sc.model;
    let stack = sc.stack().unwrap();
    let mut data = nullspace::Data::new(model);
    let mut state = stack.state(model);
    let mut q = sc.initial_q.clone();
    let mut checked = 0;
    for step in 0..500 {
        st.set_time(step as f64 * sc.dt).unwrap();
        st.solve_at(&q).unwrap();
        stack
            .evaluate(model, &mut data, &mut state, &q, None)
            .unwrap();
        // ẋ_1 = K e (no desired velocity): J_1 q̇ must be parallel to it
        let e = &state.errors[0];
        let j = &state.jacobians[0];
        let v = nalgebra::DVector::from_column_slice(st.qdot());
        let jv = j * &v;
        let x = nalgebra::DVector::from_column_slice(e) * 5.0;
        let s = jv.dot(&x) / x.dot(&x);
        assert!((-1e-9..=1.0 + 1e-9).contains(&s));
        assert!(
            (jv - &x * s).norm() <= 1e-9 * (1.0 + x.norm()),
            "step {step}"
        );
        if s < 1.0 - 1e-6 {
            checked += 1;
        }
        st.advance(&mut q);
    }
    assert!(checked > 0, "the primary task was never scaled");
}

#[test]
fn models_without_limits_run_exactly_as_before() {
    // the exam's planar robot has no limits: limits on or off give the same numbers
    let mut ex1 = scenario::load("builtin:ex1", &[]).unwrap();
    ex1.duration = 1.0;
    let on = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
    ex1.limits = false;
    let off = nullspace::io::run::clik(&ex1, &ex1.settings).unwrap();
    assert!(!on.limits_used);
    assert_eq!(on.samples, off.samples);
}

#[test]
fn scenario_method_names_are_checked_and_listed() {
    assert_eq!(panda("sns").sns, Some(SnsVariant::Basic));
    assert_eq!(panda("osns").sns, Some(SnsVariant::Optimal));
    assert_eq!(panda("damped").sns, None);
    let text = PANDA_ELBOW.replace("METHOD", "qp");
    let err = scenario::build(scenario::parse(&text, "t").unwrap(), "t", None, &[]).unwrap_err();
    let msg = err.to_string();
    for name in ["exact", "damped", "sns", "osns", "qp"] {
        assert!(msg.contains(name), "{msg}");
    }
    // [clik] limits = false switches them off
    let text = PANDA_ELBOW
        .replace("METHOD", "exact")
        .replace("duration = 1.0", "duration = 1.0\nlimits = false");
    let sc = scenario::build(scenario::parse(&text, "t").unwrap(), "t", None, &[]).unwrap();
    assert!(!sc.limits && !sc.clik_settings().limits);
}

#[test]
fn typed_entry_point_matches_the_scenario_wrapper() {
    let sc = panda("exact");
    let via_scenario = nullspace::io::run::clik(&sc, &sc.settings).unwrap();
    let typed = clik::run_with(
        &nullspace::io::run::clik_inputs(&sc).unwrap(),
        &sc.clik_settings(),
        &StackSolverChoice::Priority(PrioritySettings::default()),
    )
    .unwrap();
    assert_eq!(via_scenario, typed);
    let bad = ClikSettings {
        dt: -1.0,
        ..sc.clik_settings()
    };
    let err = clik::run_with(
        &nullspace::io::run::clik_inputs(&sc).unwrap(),
        &bad,
        &sc.solver_choice(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("clik.dt"), "{err}");
}

#[test]
fn sns_refuses_a_level_with_more_rows_than_joints() {
    let ex1 = scenario::load("builtin:ex1", &[]).unwrap();
    // ex1 has 3 joints; a level of p (2 rows) and y_a (1) is fine, add a 3-row joint task
    let text = nullspace::builtin::scenario_text("ex1")
        .unwrap()
        .to_string()
        + "\n[[tasks]]\nname = \"all\"\ntype = \"joint\"\n";
    let mut file = scenario::parse(&text, "t").unwrap();
    file.stack = Some(scenario::StackFile {
        levels: vec![vec!["p".into(), "y_a".into(), "all".into()]],
    });
    let sc = scenario::build(file, "t", None, &[]).unwrap();
    let choice = StackSolverChoice::Sns {
        variant: SnsVariant::Optimal,
        rank_tolerance: 1e-10,
    };
    let err = clik::run_with(
        &nullspace::io::run::clik_inputs(&sc).unwrap(),
        &sc.clik_settings(),
        &choice,
    )
    .unwrap_err();
    assert!(err.to_string().contains("at most 3 rows"), "{err}");
    drop(ex1);
}
