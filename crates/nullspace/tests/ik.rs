//! Issue 12 §4: position-level IK (`redundancy::ik`) returns q* inside the limits.

use nullspace::kinematics::{forward_kinematics, frame_placement, update_frame_placements};
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::rng::SplitMix64;
use nullspace::spatial::{log_rotation, rpy_from_rotation};
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, Model, builtin};

fn panda() -> Model {
    builtin::description("panda")
        .unwrap()
        .description
        .lock("panda_finger_joint1", 0.0)
        .build()
        .unwrap()
}

fn pose_solver(model: &Model, frame: &str, settings: IkSettings) -> IkSolver {
    let f = model.frame_id(frame).unwrap();
    let pose = Task::new("pose", TaskKind::Pose { frame: f }).with_target(vec![0.0; 6]);
    IkSolver::new(
        model,
        Stack::sequential(model, vec![pose]).unwrap(),
        settings,
        true,
    )
    .unwrap()
}

fn position_solver(model: &Model, frame: &str, target: [f64; 3], s: IkSettings) -> IkSolver {
    let f = model.frame_id(frame).unwrap();
    let kind = TaskKind::Position {
        frame: f,
        point: nalgebra::Vector3::zeros(),
        components: vec![0, 1, 2],
    };
    let task = Task::new("reach", kind).with_target(target.to_vec());
    IkSolver::new(
        model,
        Stack::sequential(model, vec![task]).unwrap(),
        s,
        true,
    )
    .unwrap()
}

fn placement(model: &Model, frame: &str, q: &[f64]) -> nullspace::spatial::Transform {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    update_frame_placements(model, &mut data).unwrap();
    frame_placement(model, &data, model.frame_id(frame).unwrap()).unwrap()
}

fn assert_within_limits(ik: &IkSolver) {
    let (lo, hi) = ik.position_limits();
    for (j, q) in ik.q().iter().enumerate() {
        assert!(
            *q >= lo[j] - 1e-12 && *q <= hi[j] + 1e-12,
            "joint {j}: {q} not in [{}, {}]",
            lo[j],
            hi[j]
        );
    }
}

/// Targets by FK from random q within the limits (fixed seeds) are reached with restarts; q* is
/// inside the limits and its own FK matches the target to the tolerance.
fn random_targets_are_reached(model: &Model, frame: &str) {
    let settings = IkSettings {
        restarts: 10,
        seed: 7,
        ..IkSettings::default()
    };
    let mut ik = pose_solver(model, frame, settings);
    let (lo, hi) = ik.position_limits();
    let q0: Vec<f64> = lo.iter().zip(hi).map(|(a, b)| 0.5 * (a + b)).collect();
    let mut rng = SplitMix64::new(2026);
    let n = 50;
    let mut converged = 0;
    for _ in 0..n {
        let q = model.random_configuration(&mut rng);
        let x = placement(model, frame, &q);
        let rpy = rpy_from_rotation(&x.rotation);
        let t = [
            x.translation.x,
            x.translation.y,
            x.translation.z,
            rpy[0],
            rpy[1],
            rpy[2],
        ];
        ik.set_target(0, &t).unwrap();
        let report = ik.solve(&q0).unwrap();
        assert_within_limits(&ik);
        if report.status == IkStatus::Converged {
            converged += 1;
            let y = placement(model, frame, ik.q());
            let dp = (y.translation - x.translation).norm();
            let dr = log_rotation(&(x.rotation * y.rotation.transpose())).norm();
            assert!(
                dp <= settings.tolerance && dr <= settings.tolerance,
                "{dp} {dr}"
            );
            let r = ik.residuals()[0];
            assert!((r.position - dp).abs() < 1e-9 && (r.orientation - dr).abs() < 1e-9);
        }
    }
    assert!(converged * 100 >= 95 * n, "{converged}/{n} converged");
}

#[test]
fn panda_random_poses_are_reached_within_limits() {
    random_targets_are_reached(&panda(), "panda_hand");
}

#[test]
fn ur5_random_poses_are_reached_within_limits() {
    random_targets_are_reached(&builtin::load("ur5").unwrap(), "tool0");
}

/// A target 2 m away: not reachable, and the closest point is reached: no configuration of a
/// dense random sample within the limits is closer.
#[test]
fn unreachable_target_returns_the_closest_point() {
    for (model, frame, q0) in [
        (
            builtin::load("ur5").unwrap(),
            "tool0",
            vec![0.0, -1.0, 1.0, 0.0, 1.0, 0.0],
        ),
        (
            panda(),
            "panda_hand",
            vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0],
        ),
    ] {
        let start = placement(&model, frame, &q0).translation;
        let target = [start.x + 2.0, start.y, start.z];
        let s = IkSettings {
            restarts: 10,
            seed: 3,
            ..IkSettings::default()
        };
        let mut ik = position_solver(&model, frame, target, s);
        let report = ik.solve(&q0).unwrap();
        assert_eq!(report.status, IkStatus::NotReachable, "{frame}");
        assert!(report.iterations < IkSettings::default().max_iterations);
        assert_within_limits(&ik);
        let t = nalgebra::Vector3::from(target);
        let reached = (placement(&model, frame, ik.q()).translation - t).norm();
        assert!((reached - ik.residuals()[0].position).abs() < 1e-12);
        let mut rng = SplitMix64::new(5);
        let best_sampled = (0..3000)
            .map(|_| {
                (placement(&model, frame, &model.random_configuration(&mut rng)).translation - t)
                    .norm()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            reached <= best_sampled + 1e-3,
            "{frame}: {reached} vs sampled {best_sampled}"
        );
        assert!(reached > 1.0, "{frame}: {reached}");
    }
}

/// A target that only a joint beyond its limit reaches: the run stops at the limit and names it.
/// The panda with every joint but panda_joint4 locked (panda_joint2 = 0.3, panda_joint6 = 1.5):
/// the hand's height z(q4) is at most 1.03 m on the joint's range [−3.0718, −0.0698] and
/// 1.063 m at q4 = +0.6, where the target is made.
#[test]
fn a_blocking_joint_limit_is_named() {
    let mut d = builtin::description("panda")
        .unwrap()
        .description
        .lock("panda_finger_joint1", 0.0);
    for j in [1, 2, 3, 5, 6, 7] {
        let value = [0.0, 0.3, 0.0, 0.0, 0.0, 1.5, 0.0][j - 1];
        d = d.lock(format!("panda_joint{j}"), value);
    }
    let model = d.build().unwrap();
    let z = placement(&model, "panda_hand", &[0.6]).translation.z;
    let f = model.frame_id("panda_hand").unwrap();
    let kind = TaskKind::Position {
        frame: f,
        point: nalgebra::Vector3::zeros(),
        components: vec![2],
    };
    let stack =
        Stack::sequential(&model, vec![Task::new("height", kind).with_target(vec![z])]).unwrap();
    let mut ik = IkSolver::new(&model, stack.clone(), IkSettings::default(), true).unwrap();
    let report = ik.solve(&[-0.5]).unwrap();
    assert_eq!(report.status, IkStatus::NotReachable);
    assert_within_limits(&ik);
    assert!(ik.at_limit()[0], "q* = {:?}", ik.q());
    assert!((ik.q()[0] - ik.position_limits().1[0]).abs() < 1e-9);
    assert!(ik.residuals()[0].position > 0.02);
    // without limits the same start converges
    let mut free = IkSolver::new(&model, stack, IkSettings::default(), false).unwrap();
    assert_eq!(free.solve(&[-0.5]).unwrap().status, IkStatus::Converged);
    assert!(!free.at_limit()[0]);
}

#[test]
fn settings_are_bounded_and_checked() {
    let bad = [
        IkSettings {
            max_iterations: 0,
            ..IkSettings::default()
        },
        IkSettings {
            max_iterations: 10_000_000,
            ..IkSettings::default()
        },
        IkSettings {
            restarts: 1_000_000,
            ..IkSettings::default()
        },
        IkSettings {
            tolerance: f64::NAN,
            ..IkSettings::default()
        },
        IkSettings {
            gain: 2.0,
            ..IkSettings::default()
        },
    ];
    let model = builtin::load("ur5").unwrap();
    for s in bad {
        let f = model.frame_id("tool0").unwrap();
        let pose = Task::new("pose", TaskKind::Pose { frame: f }).with_target(vec![0.0; 6]);
        let stack = Stack::sequential(&model, vec![pose]).unwrap();
        let e = IkSolver::new(&model, stack, s, true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("IK setting"), "{e}");
    }
    let mut ik = pose_solver(&model, "tool0", IkSettings::default());
    assert!(ik.solve(&[f64::NAN; 6]).is_err());
}

/// A small stall cap: a far reachable target ends as stalled, not as converged.
#[test]
fn iteration_cap_gives_stalled() {
    let model = builtin::load("ur5").unwrap();
    let s = IkSettings {
        max_iterations: 2,
        ..IkSettings::default()
    };
    let mut ik = position_solver(&model, "tool0", [0.3, -0.4, 0.2], s);
    let report = ik.solve(&[0.0, -1.0, 1.0, 0.0, 1.0, 0.0]).unwrap();
    assert_eq!(report.status, IkStatus::Stalled);
    assert_eq!(report.iterations, 2);
}
