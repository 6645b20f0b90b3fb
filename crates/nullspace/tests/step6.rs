//! Issue 16 §2–3: the control step ([`nullspace::control::ControlStep`]) and the batch entry
//! points (`batch::frame_jacobians`, `batch::priority_solve`, `batch::map_with`).

use nalgebra::DMatrix;
use nullspace::control::{ControlStep, Gains};
use nullspace::control_example::{PANDA_READY, panda};
use nullspace::redundancy::bounds::{ModelLimits, acceleration_box};
use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
use nullspace::rng::SplitMix64;
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, ErrorKind, dynamics};

/// Random panda states: q uniform in the position limits, q̇ in [−1, 1].
fn panda_states(n: usize, seed: u64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (model, _) = panda().unwrap();
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let q = model.random_configuration(&mut rng);
            let v = (0..7).map(|_| rng.uniform(-1.0, 1.0)).collect();
            (q, v)
        })
        .collect()
}

/// The step, recomputed from the pieces a user would call by hand: `Stack::evaluate` for the
/// task errors, Jacobians and drifts, the PD law, `acceleration_box`, the SNS fed level by
/// level, `rnea`.
fn by_hand(q: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (model, step) = panda().unwrap();
    let stack = step.stack().clone();
    let gains = [(400.0, 40.0), (100.0, 20.0), (25.0, 10.0)];
    let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    stack
        .evaluate(&model, &mut data, &mut state, q, Some(v))
        .unwrap();
    let limits = ModelLimits::from_model(&model)
        .with_acceleration(vec![15.0; 7])
        .unwrap();
    let (mut lo, mut hi) = (vec![0.0; 7], vec![0.0; 7]);
    acceleration_box(&limits.view(), q, v, 1e-3, &mut lo, &mut hi).unwrap();
    let mut sns = SnsSolver::new(7, 7, 3).unwrap();
    sns.set_bounds(&lo, &hi).unwrap();
    for (i, (kp, kd)) in gains.iter().enumerate() {
        let j: &DMatrix<f64> = &state.jacobians[i];
        let jv = j * nalgebra::DVector::from_column_slice(v);
        let x: Vec<f64> = (0..j.nrows())
            .map(|r| kd * (0.0 - jv[r]) + kp * state.errors[i][r])
            .collect();
        let rows: Vec<f64> = (0..j.nrows())
            .flat_map(|r| (0..7).map(move |c| j[(r, c)]))
            .collect();
        sns.push_level_with_drift(&rows, &x, &state.drifts[i])
            .unwrap();
    }
    let qdd = sns.solve(SnsVariant::Optimal).unwrap().to_vec();
    let tau = dynamics::rnea(&model, &mut data, q, v, &qdd)
        .unwrap()
        .to_vec();
    (qdd, tau)
}

#[test]
fn the_panda_control_step_equals_the_stack_the_box_the_sns_and_rnea_called_by_hand() {
    let (model, mut step) = panda().unwrap();
    let mut bound = 0;
    for (q, v) in panda_states(40, 7) {
        let tau = step.step(&model, &q, &v).unwrap().to_vec();
        let (qdd, tau_ref) = by_hand(&q, &v);
        for (a, b) in step.qdd().iter().zip(&qdd) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "q̈ {a} vs {b}");
        }
        for (a, b) in tau.iter().zip(&tau_ref) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "τ {a} vs {b}");
        }
        let (lo, hi) = step.acceleration_box();
        for j in 0..7 {
            assert!(lo[j] - 1e-9 <= step.qdd()[j] && step.qdd()[j] <= hi[j] + 1e-9);
            if (step.qdd()[j] - hi[j]).abs() < 1e-9 || (step.qdd()[j] - lo[j]).abs() < 1e-9 {
                bound += 1;
            }
        }
        assert!(
            step.reports()
                .iter()
                .all(|r| (0.0..=1.0).contains(&r.scale))
        );
    }
    // random states with 400 1/s² on the hand: the box binds somewhere
    assert!(bound > 0);
}

#[test]
fn a_hand_task_inside_the_box_is_met_exactly_with_its_drift() {
    let (model, example) = panda().unwrap();
    // small gains: nothing saturates at the ready pose
    let gains = vec![
        Gains::pd(4.0, 4.0),
        Gains::pd(1.0, 2.0),
        Gains::pd(1.0, 2.0),
    ];
    let limits = ModelLimits::from_model(&model)
        .with_acceleration(vec![15.0; 7])
        .unwrap();
    let mut step = ControlStep::new(&model, example.stack().clone(), gains, limits, 1e-3).unwrap();
    let (q, v) = (PANDA_READY, [0.0, 0.1, 0.0, -0.1, 0.0, 0.1, 0.0]);
    step.step(&model, &q, &v).unwrap();
    assert!(step.errors(0).unwrap().iter().any(|e| e.abs() > 0.05));
    let r = step.reports();
    assert_eq!(r.len(), 3);
    assert!(r[0].achieved, "{:?}", r[0]);
    // J_hand q̈ + J̇q̇ = ẍ_hand
    let (j, drift) = step.jacobian_and_drift(0).unwrap();
    let acc = j * nalgebra::DVector::from_column_slice(step.qdd());
    let cmd = step.commands(0).unwrap();
    for k in 0..6 {
        assert!((acc[k] + drift[k] - cmd[k]).abs() < 1e-8, "row {k}");
    }
}

#[test]
fn a_joint_too_fast_to_stop_before_its_limit_brakes_at_full_acceleration_and_is_counted() {
    let (model, mut step) = panda().unwrap();
    // joint 4 (limits −3.0718 … −0.0698) 1 mrad below its upper limit, moving up at 0.5 rad/s
    let mut q = PANDA_READY;
    q[3] = -0.0708;
    let mut v = [0.0; 7];
    v[3] = 0.5;
    step.step(&model, &q, &v).unwrap();
    // it cannot stop in time: the box collapses to braking at the full 15 rad/s², and says so
    assert_eq!(step.collapsed(), 1);
    assert_eq!(step.acceleration_box().1[3], -15.0);
    assert_eq!(step.qdd()[3], -15.0);
}

#[test]
fn control_step_refuses_bad_input_naming_it() {
    let (model, mut step) = panda().unwrap();
    let mut q = PANDA_READY;
    q[2] = f64::NAN;
    let e = step.step(&model, &q, &[0.0; 7]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Argument);
    assert!(e.to_string().contains('q'), "{e}");
    let e = step.step(&model, &PANDA_READY[..6], &[0.0; 7]).unwrap_err();
    assert!(e.to_string().contains("7"), "{e}");
    assert!(step.set_target(3, &[0.0]).is_err());
    let e = step.set_target(0, &[0.0; 3]).unwrap_err();
    assert!(e.to_string().contains('6'), "{e}");
    let stack = step.stack().clone();
    let limits = ModelLimits::from_model(&model)
        .with_acceleration(vec![15.0; 7])
        .unwrap();
    let e = ControlStep::new(
        &model,
        stack.clone(),
        vec![Gains::pd(1.0, 1.0)],
        limits.clone(),
        1e-3,
    )
    .unwrap_err();
    assert!(e.to_string().contains("gains"), "{e}");
    let e = ControlStep::new(
        &model,
        stack.clone(),
        vec![Gains::pd(1.0, 1.0); 3],
        limits.clone(),
        0.0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("sample time"), "{e}");
    let e =
        ControlStep::new(&model, stack, vec![Gains::pd(-1.0, 1.0); 3], limits, 1e-3).unwrap_err();
    assert!(e.to_string().contains("hand"), "{e}");
    // a level of more rows than joints
    let ur5 = nullspace::builtin::load("ur5").unwrap();
    let all = Task::new(
        "all",
        TaskKind::Joint {
            coordinates: (0..6).collect(),
        },
    );
    let tool = ur5.frame_id("tool0").unwrap();
    let pose = Task::new("pose", TaskKind::Pose { frame: tool });
    let stack = Stack::new(&ur5, vec![all, pose], vec![vec![0, 1]]).unwrap();
    let limits = ModelLimits::from_model(&ur5)
        .with_acceleration(vec![10.0; 6])
        .unwrap();
    let e = ControlStep::new(&ur5, stack, vec![Gains::pd(1.0, 1.0); 2], limits, 1e-3).unwrap_err();
    assert!(e.to_string().contains("12 rows"), "{e}");
}

use nalgebra::Matrix6xX;
use nullspace::batch;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::redundancy::{PrioritySettings, PrioritySolver};

/// N random configurations of `model`, row-major.
fn configurations(model: &nullspace::Model, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .flat_map(|_| model.random_configuration(&mut rng))
        .collect()
}

#[test]
fn batch_frame_jacobians_equal_the_loop_on_every_reference_and_thread_count() {
    // a chain and a tree with a free-flyer (nq ≠ nv)
    let solo = nullspace::builtin::description("ur5")
        .unwrap()
        .description
        .floating_root()
        .build()
        .unwrap();
    for (model, frame) in [(panda().unwrap().0, "panda_hand"), (solo, "tool0")] {
        let (nq, nv) = (model.nq(), model.nv());
        let f = model.frame_id(frame).unwrap();
        let n = 300; // more than one chunk
        let q = configurations(&model, n, 11);
        let mut data = Data::new(&model);
        let mut j = Matrix6xX::zeros(nv);
        for reference in [
            ReferenceFrame::LocalWorldAligned,
            ReferenceFrame::World,
            ReferenceFrame::Local,
        ] {
            let mut expected = vec![0.0; n * 6 * nv];
            for i in 0..n {
                kinematics::compute_joint_jacobians(&model, &mut data, &q[i * nq..(i + 1) * nq])
                    .unwrap();
                kinematics::frame_jacobian(&model, &mut data, f, reference, &mut j).unwrap();
                for r in 0..6 {
                    for c in 0..nv {
                        expected[(i * 6 + r) * nv + c] = j[(r, c)];
                    }
                }
            }
            for threads in [Some(1), Some(2), None] {
                let mut out = vec![f64::NAN; n * 6 * nv];
                batch::frame_jacobians(&model, &q, f, reference, &mut out, threads).unwrap();
                assert_eq!(out, expected, "{reference:?} on {threads:?} threads");
            }
        }
    }
}

#[test]
fn batch_priority_solve_equals_the_loop_with_a_target_per_state() {
    let (model, step) = panda().unwrap();
    let stack = step.stack().clone();
    let n = 300;
    let q = configurations(&model, n, 5);
    // per state: the hand pose (6), the elbow (3), the posture (7)
    let mut rng = SplitMix64::new(9);
    let width = 16;
    let targets: Vec<f64> = (0..n * width).map(|_| rng.uniform(-0.8, 0.8)).collect();
    let gains = [2.0, 1.0, 0.5];
    let settings = PrioritySettings::default();
    let mut expected = vec![0.0; n * 7];
    let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    let mut solver = PrioritySolver::new(7, &stack.level_dims(), settings.clone()).unwrap();
    for i in 0..n {
        let t = &targets[i * width..(i + 1) * width];
        for (k, range) in [0..6, 6..9, 9..16].into_iter().enumerate() {
            state
                .set_target(k, &stack.tasks()[k].kind, &t[range])
                .unwrap();
        }
        stack
            .evaluate(&model, &mut data, &mut state, &q[i * 7..(i + 1) * 7], None)
            .unwrap();
        let rhs: Vec<Vec<f64>> = state
            .errors
            .iter()
            .zip(gains)
            .map(|(e, g)| e.iter().map(|x| g * x).collect())
            .collect();
        solver.load_stack(&stack, &state, &rhs).unwrap();
        solver.solve(&mut expected[i * 7..(i + 1) * 7]).unwrap();
    }
    for threads in [Some(1), Some(2)] {
        let mut out = vec![f64::NAN; n * 7];
        batch::priority_solve(
            &model,
            &stack,
            &q,
            &targets,
            &gains,
            settings.clone(),
            &mut out,
            threads,
        )
        .unwrap();
        assert_eq!(out, expected, "{threads:?} threads");
    }
    // the targets matter: another row of targets gives another answer
    assert_ne!(expected[..7], expected[7..14]);
}

#[test]
fn batch_entry_points_refuse_bad_shapes_naming_the_state() {
    let (model, step) = panda().unwrap();
    let stack = step.stack().clone();
    let f = model.frame_id("panda_hand").unwrap();
    let q = configurations(&model, 4, 1);
    let mut out = vec![0.0; 4 * 42];
    let e = batch::frame_jacobians(&model, &q[..27], f, ReferenceFrame::Local, &mut out, None)
        .unwrap_err();
    assert!(e.to_string().contains("q (rows of 7)"), "{e}");
    let e = batch::frame_jacobians(&model, &q, f, ReferenceFrame::Local, &mut out[..41], None)
        .unwrap_err();
    assert!(e.to_string().contains("output"), "{e}");
    let e = batch::frame_jacobians(
        &model,
        &q,
        nullspace::FrameId(999),
        ReferenceFrame::Local,
        &mut out,
        None,
    )
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Argument);
    let mut bad = q.clone();
    bad[2 * 7 + 3] = f64::NAN;
    let e = batch::frame_jacobians(&model, &bad, f, ReferenceFrame::Local, &mut out, Some(2))
        .unwrap_err();
    assert!(e.to_string().contains("state 2"), "{e}");
    let targets = vec![0.0; 4 * 16];
    let mut qdot = vec![0.0; 4 * 7];
    let s = PrioritySettings::default();
    let e = batch::priority_solve(
        &model,
        &stack,
        &q,
        &targets[..63],
        &[1.0; 3],
        s.clone(),
        &mut qdot,
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("targets"), "{e}");
    let e = batch::priority_solve(
        &model,
        &stack,
        &q,
        &targets,
        &[1.0; 2],
        s.clone(),
        &mut qdot,
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("gains"), "{e}");
    let e = batch::priority_solve(
        &model,
        &stack,
        &bad,
        &targets,
        &[1.0; 3],
        s,
        &mut qdot,
        Some(0),
    )
    .unwrap_err();
    assert!(e.to_string().contains("threads"), "{e}");
}

#[test]
fn map_with_keeps_the_order_and_each_items_own_outcome() {
    let model = nullspace::builtin::load("ur5").unwrap();
    let n = 1000;
    let mut q = configurations(&model, n, 3);
    q[6 * 500] = f64::INFINITY;
    for threads in [Some(1), Some(2), None] {
        let out: Vec<nullspace::Result<f64>> = batch::map_with(
            n,
            threads,
            || Data::new(&model),
            |data, i| Ok(dynamics::crba(&model, data, &q[6 * i..6 * i + 6])?[(0, 0)]),
        )
        .unwrap();
        assert_eq!(out.len(), n);
        let mut data = Data::new(&model);
        for (i, r) in out.iter().enumerate() {
            match dynamics::crba(&model, &mut data, &q[6 * i..6 * i + 6]) {
                Ok(b) => assert_eq!(*r.as_ref().unwrap(), b[(0, 0)], "item {i}"),
                Err(_) => assert!(r.is_err() && i == 500),
            }
        }
    }
    assert!(batch::map_with(3, Some(0), || (), |_, i| i).is_err());
}
