//! Issue 12 §4: IK of a scenario's whole stack (`redundancy::ik::scenario_stack` and the lower
//! levels of `IkSolver`).

use crate::common::data_path;
use nalgebra::{DMatrix, DVector, Vector3};
use nullspace::io::scenario::{self, Scenario};
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::spatial::{log_rotation, rotation_about_axis, rotation_from_rpy};
use nullspace::tasks::Stack;
use nullspace::{Data, Model};

fn load(name: &str) -> Scenario {
    let path = data_path(&format!("ik/{name}"));
    scenario::load(path.to_str().unwrap(), &[]).unwrap()
}

/// J of task `i` at q (m×nv).
fn jacobian(model: &Model, stack: &Stack, q: &[f64], i: usize) -> DMatrix<f64> {
    let mut data = Data::new(model);
    let mut state = stack.state(model);
    stack
        .evaluate(model, &mut data, &mut state, q, None)
        .unwrap();
    state.jacobians[i].clone()
}

/// The part of `v` in the null space of `j`.
fn null_part(j: &DMatrix<f64>, v: &DVector<f64>) -> DVector<f64> {
    let pinv = j.clone().pseudo_inverse(1e-10).unwrap();
    v - &pinv * (j * v)
}

#[test]
fn a_posture_below_a_pose_is_optimised_in_the_pose_null_space() {
    let sc = load("panda_pose_posture.toml");
    let (stack, targets) = nullspace::io::run::ik_stack(&sc, 0.0).unwrap();
    let mut ik = IkSolver::new(&sc.model, stack.clone(), IkSettings::default(), true).unwrap();
    let report = ik.solve(&sc.initial_q).unwrap();
    assert_eq!(report.status, IkStatus::Converged);
    let hand = ik.residuals()[0];
    assert!(
        hand.position <= 1e-6 && hand.orientation <= 1e-6,
        "{hand:?}"
    );
    let q = ik.q().to_vec();
    let (lo, hi) = ik.position_limits();
    let inside = (0..q.len()).all(|j| q[j] > lo[j] + 1e-6 && q[j] < hi[j] - 1e-6);
    assert!(
        inside,
        "the optimum of this case is inside the limits: {q:?}"
    );
    // stationarity of ½‖q_posture − q‖² on {q : pose(q) = target}: N₁ e₂ = 0
    let e2 = DVector::from_iterator(q.len(), (0..q.len()).map(|j| targets[1][j] - q[j]));
    let j1 = jacobian(&sc.model, &stack, &q, 0);
    let projected = null_part(&j1, &e2);
    assert!(
        projected.norm() <= 1e-3 * e2.norm(),
        "posture gradient left in the null space: {} of {}",
        projected.norm(),
        e2.norm()
    );
    // and the posture is better than where the pose alone ends from the same q0
    let pose_only = Stack::new(&sc.model, vec![stack.tasks()[0].clone()], vec![vec![0]]).unwrap();
    let mut alone = IkSolver::new(&sc.model, pose_only, IkSettings::default(), true).unwrap();
    alone.solve(&sc.initial_q).unwrap();
    let e_alone: f64 = (0..q.len())
        .map(|j| (targets[1][j] - alone.q()[j]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(ik.residuals()[1].position < e_alone - 1e-3);
}

#[test]
fn ex1_velocity_tasks_get_the_value_at_the_time() {
    let ex1 = scenario::load("builtin:ex1", &[]).unwrap();
    let q = &ex1.initial_q;
    let (x0, y0) = (
        q.iter().map(|a| a.cos()).sum::<f64>(),
        q.iter().map(|a| a.sin()).sum::<f64>(),
    );
    let ya0 = q[0].sin() + q[1].sin();
    for t in [0.0, 0.5, 2.0] {
        let (_, targets) = nullspace::io::run::ik_stack(&ex1, t).unwrap();
        let want = [x0 + 0.1 * t, y0 - 0.2 * t];
        assert!((targets[0][0] - want[0]).abs() < 1e-12, "{t}: {targets:?}");
        assert!((targets[0][1] - want[1]).abs() < 1e-12, "{t}: {targets:?}");
        assert!((targets[1][0] - (ya0 + 0.3 * t)).abs() < 1e-12);
    }
    assert!(nullspace::io::run::ik_stack(&ex1, -1.0).is_err());
    assert!(nullspace::io::run::ik_stack(&ex1, f64::NAN).is_err());
}

#[test]
fn ex1_ik_reaches_p_and_the_highest_link_2_end_point() {
    let ex1 = scenario::load("builtin:ex1", &[]).unwrap();
    let (stack, targets) = nullspace::io::run::ik_stack(&ex1, 1.0).unwrap();
    let mut ik = IkSolver::new(&ex1.model, stack, IkSettings::default(), true).unwrap();
    let report = ik.solve(&ex1.initial_q).unwrap();
    assert_eq!(report.status, IkStatus::Converged);
    assert!(ik.residuals()[0].position <= 1e-6);
    // with p fixed the end-point of link 2 lies on the unit circle about p (and within 2 of the
    // base): its height is at most p_y + 1, below the target, so that is the optimum
    let (px, py) = (targets[0][0], targets[0][1]);
    assert!((px * px + (py + 1.0).powi(2)).sqrt() < 2.0);
    let best = targets[1][0] - (py + 1.0);
    assert!(best > 0.1);
    assert!(
        (ik.residuals()[1].position - best).abs() < 1e-4,
        "{} vs {best}",
        ik.residuals()[1].position
    );
}

#[test]
fn time_varying_targets_and_angular_velocities_are_taken_at_the_time() {
    let text = r#"
format = "nullspace-scenario"
version = 1
name = "turn"
model = "builtin:ur5"
[[tasks]]
name = "p"
type = "position"
frame = "tool0"
target = ["0.3 + 0.1*t", "0.2*sin(t)", 0.4]
[[tasks]]
name = "turn"
type = "orientation"
frame = "tool0"
velocity = [0, 0, "0.5"]
[initial]
q = [0.1, -1.0, 1.2, 0.3, 1.0, 0.2]
"#;
    let file = scenario::parse(text, "turn.toml").unwrap();
    let sc = scenario::build(file, "turn.toml", None, &[]).unwrap();
    let t = 1.5;
    let (_, targets) = nullspace::io::run::ik_stack(&sc, t).unwrap();
    assert!((targets[0][0] - 0.45).abs() < 1e-12);
    assert!((targets[0][1] - 0.2 * t.sin()).abs() < 1e-12);
    // R(t) = Rz(0.5 t) R(q0), R(q0) from the task's value log R at q0
    let stack = sc.stack().unwrap();
    let mut data = Data::new(&sc.model);
    let mut state = stack.state(&sc.model);
    stack
        .evaluate(&sc.model, &mut data, &mut state, &sc.initial_q, None)
        .unwrap();
    let w = Vector3::new(state.values[1][0], state.values[1][1], state.values[1][2]);
    let r0 = rotation_about_axis(&w.normalize(), w.norm());
    let want = rotation_about_axis(&Vector3::z(), 0.5 * t) * r0;
    let got = rotation_from_rpy(targets[1][0], targets[1][1], targets[1][2]);
    assert!(log_rotation(&(got * want.transpose())).norm() < 1e-9);
}

fn ur5_pose_solver(restarts: usize) -> (Model, IkSolver) {
    use nullspace::tasks::{Task, TaskKind};
    let model = nullspace::builtin::load("ur5").unwrap();
    let f = model.frame_id("tool0").unwrap();
    let pose = Task::new("pose", TaskKind::Pose { frame: f }).with_target(vec![0.0; 6]);
    let stack = Stack::sequential(&model, vec![pose]).unwrap();
    let settings = IkSettings {
        restarts,
        ..IkSettings::default()
    };
    let ik = IkSolver::new(&model, stack, settings, true).unwrap();
    (model, ik)
}

#[test]
fn a_revolute_joint_at_its_2pi_limit_turns_on_through_it() {
    // shoulder_pan starts 0.1 rad below its +2π limit and the target is 0.4 rad further on:
    // the same placement as 0.4 rad past −0.1, within the limits
    let (model, mut ik) = ur5_pose_solver(0);
    let q_t = [0.3, -1.0, 1.2, 0.3, 1.0, 0.2];
    let mut data = Data::new(&model);
    nullspace::kinematics::forward_kinematics(&model, &mut data, &q_t).unwrap();
    nullspace::kinematics::update_frame_placements(&model, &mut data).unwrap();
    let x = nullspace::kinematics::frame_placement(&model, &data, model.frame_id("tool0").unwrap())
        .unwrap();
    let rpy = nullspace::spatial::rpy_from_rotation(&x.rotation);
    let t = x.translation;
    ik.set_target(0, &[t.x, t.y, t.z, rpy[0], rpy[1], rpy[2]])
        .unwrap();
    let mut q0 = q_t;
    q0[0] = std::f64::consts::TAU - 0.1;
    let report = ik.solve(&q0).unwrap();
    assert_eq!(report.status, IkStatus::Converged, "{report:?}");
    assert_eq!(report.runs, 1);
    let (lo, hi) = ik.position_limits();
    assert!(ik.q()[0] >= lo[0] && ik.q()[0] <= hi[0]);
}

#[test]
fn most_random_ur5_poses_converge_on_the_first_run() {
    // reachable poses (FK of q within the limits) from seeds within the limits, no restart:
    // 38 % converged at the start of issue 12 §5; the 2π wrap and the steepest-descent
    // fallback bring it above 70 % (the Robotics Toolbox's ik_LM: 90 % in one search)
    let (model, mut ik) = ur5_pose_solver(0);
    let problems =
        nullspace::redundancy::problems::random_pose_problems(&model, "tool0", 100, 5).unwrap();
    let mut ok = 0;
    for p in &problems {
        ik.set_target(0, &p.target).unwrap();
        if ik.solve(&p.q0).unwrap().status == IkStatus::Converged {
            ok += 1;
            assert!(ik.residuals()[0].position <= 1e-6 && ik.residuals()[0].orientation <= 1e-6);
        }
    }
    assert!(ok >= 70, "{ok}/100 converged on the first run");
}
