//! Issue 11 §5: runs say what happened — CLIK convergence with the residual per task, and
//! the joints that leave their position or velocity limits, for CLIK runs and simulations.

use nullspace::io::scenario;
use nullspace::redundancy::clik::ClikOutcome;
use nullspace::sim::limits::{LimitKind, LimitMonitor, check_trajectory, locks_outside_limits};

/// The panda asked to put its hand 1.5 m away (out of reach), with a posture task below.
const PANDA_FAR: &str = r#"
format = "nullspace-scenario"
version = 1
name = "panda_far"
model = "builtin:panda"
[model_options]
lock = { panda_finger_joint1 = 0.0 }
[[tasks]]
name = "pos"
type = "position"
frame = "panda_hand_tcp"
target = [1.5, 0.0, 1.2]
gain = 5.0
[[tasks]]
name = "posture"
type = "joint"
gain = 1.0
[solver]
method = "damped"
[initial]
q = [0, -0.5, 0, -2, 0, 1.5, 0.8]
[clik]
duration = 0.3
"#;

/// A planar 3R told to reach a point well inside its workspace.
const PLANAR_NEAR: &str = r#"
format = "nullspace-scenario"
version = 1
name = "planar_near"
model = "builtin:planar3r-absolute"
[[tasks]]
name = "p"
type = "position"
frame = "ee"
components = "xy"
target = [1.2, 1.1]
gain = 10.0
[solver]
method = "damped"
[initial]
q = [0.3, 0.9, 1.4]
[clik]
duration = 2.0
tolerance = 1e-6
"#;

fn build(text: &str) -> scenario::Scenario {
    scenario::build(scenario::parse(text, "test").unwrap(), "test", None, &[]).unwrap()
}

#[test]
fn an_unreachable_target_completes_without_converging() {
    let sc = build(PANDA_FAR);
    let run = nullspace::io::run::clik(&sc, &sc.settings).unwrap();
    assert_eq!(run.outcome, ClikOutcome::Completed);
    let r = run.residuals();
    assert_eq!(r.len(), 2);
    // the hand ends far from the target: this is not convergence
    assert!(r[0] > 0.3, "{r:?}");
    assert!(!run.converged(sc.tolerance));
    assert!(!run.converged(0.1));
    assert!(run.converged(10.0));
    assert_eq!(sc.tolerance, scenario::DEFAULT_CLIK_TOLERANCE);
}

#[test]
fn a_reachable_target_converges_within_the_tolerance_of_the_file() {
    let sc = build(PLANAR_NEAR);
    assert_eq!(sc.tolerance, 1e-6);
    let run = nullspace::io::run::clik(&sc, &sc.settings).unwrap();
    let r = run.residuals();
    assert!(r[0] < 1e-6, "{r:?}");
    assert!(run.converged(sc.tolerance));
    // the same run with a tighter tolerance does not count as converged
    assert!(!run.converged(r[0] / 2.0));
    assert!(run.limits.is_empty(), "{:?}", run.limits);
}

#[test]
fn a_bad_tolerance_is_refused_with_its_name() {
    let text = PLANAR_NEAR.replace("tolerance = 1e-6", "tolerance = -1");
    let err = scenario::build(scenario::parse(&text, "t").unwrap(), "t", None, &[]).unwrap_err();
    assert!(err.to_string().contains("clik.tolerance"), "{err}");
}

#[test]
fn clik_reports_the_joints_that_leave_their_velocity_limits() {
    // with the limits switched off (on by default, they hold the run inside them)
    let mut sc = build(PANDA_FAR);
    sc.limits = false;
    let run = nullspace::io::run::clik(&sc, &sc.settings).unwrap();
    // the panda's velocity limits are 2.175–2.61 rad/s; the run asks for tens of rad/s
    let fast: Vec<_> = run
        .limits
        .iter()
        .filter(|v| v.kind == LimitKind::Velocity)
        .collect();
    assert!(!fast.is_empty(), "{:?}", run.limits);
    for v in &fast {
        let j = sc.model.joints()[sc.model.joint_index(&v.joint).unwrap()].limits;
        assert_eq!(v.limit, j.velocity);
        assert!(v.excess > 1.0 && (v.worst_value.abs() - j.velocity - v.excess).abs() < 1e-9);
        assert!(v.first_t <= v.worst_t && v.samples >= 1);
        // the worst step is one of the run's: its q̇ has that speed on that joint
        let i = sc.model.joint_index(&v.joint).unwrap();
        assert!(v.worst_t <= sc.duration + 1e-12 && i < 7);
    }
}

#[test]
fn a_simulation_reports_a_slide_below_its_lower_limit() {
    // the RP robot without its constraint, the slide pushed inwards: q2 goes below 0
    let text = r#"
format = "nullspace-scenario"
version = 1
name = "rp_push"
model = "builtin:rp-line"
[initial]
q = [0.0, 0.2]
[input]
type = "constant"
u = [0.0, -2.0]
[simulation]
duration = 1.0
"#;
    let sc = build(text);
    let r = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    let last = r.samples.last().unwrap();
    assert!(last.q[1] < -0.1, "{:?}", last.q);
    assert_eq!(r.limits.len(), 1, "{:?}", r.limits);
    let v = &r.limits[0];
    assert_eq!(
        (v.joint.as_str(), v.kind, v.limit),
        ("joint2", LimitKind::Lower, 0.0)
    );
    assert!((v.excess + last.q[1]).abs() < 1e-12, "{v:?}");
    assert!((v.worst_t - last.t).abs() < 1e-12);
    // first crossing: the first sample with q2 < 0
    let first = r.samples.iter().find(|s| s.q[1] < -1e-9).unwrap();
    assert_eq!(v.first_t, first.t);
    assert_eq!(
        v.samples,
        r.samples.iter().filter(|s| s.q[1] < -1e-9).count()
    );
}

#[test]
fn the_exams_runs_stay_within_their_limits() {
    let ex2 = scenario::load("builtin:ex2", &[]).unwrap();
    assert!(
        nullspace::io::run::simulate(&ex2, &mut |_| {})
            .unwrap()
            .limits
            .is_empty()
    );
}

#[test]
fn limits_are_checked_in_joint_coordinates() {
    // T ≠ I: the panda's second finger mimics the first (one coordinate, two joints)
    let model = nullspace::builtin::load("panda").unwrap();
    let mut m = LimitMonitor::new(&model);
    // panda_finger_joint2 mimics joint1 (limits [0, 0.04]): q_finger = 0.05 is above on both
    let mut q = vec![0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.05];
    m.check(&model, 0.0, &q, None).unwrap();
    let v = m.violations();
    let names: Vec<&str> = v.iter().map(|x| x.joint.as_str()).collect();
    assert_eq!(
        names,
        ["panda_finger_joint1", "panda_finger_joint2"],
        "{v:?}"
    );
    assert!(
        v.iter()
            .all(|x| x.kind == LimitKind::Upper && (x.excess - 0.01).abs() < 1e-12)
    );
    q[7] = 0.04; // exactly on the limit: inside
    assert!(
        check_trajectory(&model, [(0.0, q.as_slice(), &[][..])])
            .unwrap()
            .is_empty()
    );
}

#[test]
fn a_lock_outside_the_limits_is_found() {
    let mut d = nullspace::builtin::description("panda")
        .unwrap()
        .description;
    d.locked.insert("panda_joint4".into(), 0.0); // limits [−3.0718, −0.0698]
    d.locked.insert("panda_joint1".into(), 0.0); // inside
    let out = locks_outside_limits(&d);
    assert_eq!(out.len(), 1, "{out:?}");
    assert_eq!(out[0].0, "panda_joint4");
    assert!((out[0].3 - -0.0698).abs() < 1e-12);
}
