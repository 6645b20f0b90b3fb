//! The hot paths never allocate: the kinematics and dynamics kernels run under a counting global
//! allocator, which must see zero allocations after `Data::new`.
//!
//! This is its own test binary because the global allocator is per binary.

#![allow(clippy::unwrap_used, missing_docs, unsafe_code)]

use nalgebra::Matrix6xX;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::model::description::CoordinatesDescription;
use nullspace::{Data, builtin};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

// per thread, so that tests running in parallel do not count each other's allocations
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note_allocation() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// panda with its mimic finger (a non-identity coordinate map), ur5 (identity map), the 3R
/// robot in absolute angles (a square non-identity map).
fn models() -> Vec<nullspace::Model> {
    let mut absolute = builtin::description("planar3r-absolute").unwrap();
    absolute.description.coordinates = Some(CoordinatesDescription::absolute());
    vec![
        builtin::load("panda").unwrap(),
        builtin::load("ur5").unwrap(),
        absolute.build().unwrap(),
    ]
}

/// The tests of this binary run one at a time: the counter is global, so another test
/// allocating on its own thread would be counted.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn count<F: FnMut()>(mut f: F) -> usize {
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(|a| a.get())
}

/// Every kinematics kernel, ten times.
fn kinematics_calls(model: &nullspace::Model, data: &mut Data, q: &[f64], v: &[f64]) {
    let mut j = Matrix6xX::zeros(model.nv());
    let frame = model
        .frame_id(&model.frames().last().unwrap().name.clone())
        .unwrap();
    let n = count(|| {
        for _ in 0..10 {
            kinematics::forward_kinematics(model, data, q).unwrap();
            kinematics::update_frame_placements(model, data).unwrap();
            kinematics::compute_joint_jacobians(model, data, q).unwrap();
            for rf in [
                ReferenceFrame::World,
                ReferenceFrame::Local,
                ReferenceFrame::LocalWorldAligned,
            ] {
                kinematics::frame_jacobian(model, data, frame, rf, &mut j).unwrap();
            }
            kinematics::point_jacobian(
                model,
                data,
                frame,
                &nalgebra::Vector3::new(0.1, 0.0, 0.0),
                ReferenceFrame::LocalWorldAligned,
                &mut j,
            )
            .unwrap();
            kinematics::compute_velocities_and_drift(model, data, q, v).unwrap();
            std::hint::black_box(kinematics::frame_drift(model, data, frame).unwrap());
            std::hint::black_box(kinematics::frame_velocity(model, data, frame).unwrap());
            kinematics::point_jacobian_time_variation(
                model,
                data,
                frame,
                &nalgebra::Vector3::new(0.1, 0.0, 0.0),
                &mut j,
            )
            .unwrap();
            std::hint::black_box(kinematics::center_of_mass(model, data).unwrap());
        }
    });
    assert_eq!(
        n,
        0,
        "{}: {n} allocations in the kinematics kernels",
        model.name()
    );
}

#[test]
fn kinematics_kernels_do_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for model in models() {
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..model.nq()).map(|i| 0.1 * i as f64 + 0.2).collect();
        let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
        kinematics_calls(&model, &mut data, &q, &v);
        // and the counter works: an allocation is seen
        assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
    }
}

#[test]
fn task_stack_and_priority_solver_do_not_allocate() {
    use nullspace::redundancy::{Method, PrioritySettings, PrioritySolver};
    use nullspace::tasks::{Stack, Task, TaskKind};
    let model = builtin::load("panda").unwrap();
    let f = model.frame_id("panda_hand_tcp").unwrap();
    let elbow = model.frame_id("panda_link4").unwrap();
    let tasks = vec![
        Task::new(
            "tcp",
            TaskKind::Position {
                frame: f,
                point: nalgebra::Vector3::zeros(),
                components: vec![0, 1, 2],
            },
        )
        .with_target(vec![0.4, 0.1, 0.5]),
        Task::new(
            "elbow_z",
            TaskKind::Position {
                frame: elbow,
                point: nalgebra::Vector3::zeros(),
                components: vec![2],
            },
        ),
        Task::new("orient", TaskKind::Orientation { frame: f }).with_target(vec![3.1, 0.0, 0.0]),
        Task::new(
            "com",
            TaskKind::CenterOfMass {
                components: vec![0, 1],
            },
        ),
        Task::new(
            "posture",
            TaskKind::Joint {
                coordinates: (0..model.nq()).collect(),
            },
        )
        .with_target(vec![0.0; model.nq()]),
    ];
    let stack = Stack::new(&model, tasks, vec![vec![0], vec![1, 2], vec![3], vec![4]]).unwrap();
    let mut data = Data::new(&model);
    let mut state = stack.state(&model);
    let q: Vec<f64> = (0..model.nq()).map(|i| 0.1 * i as f64 + 0.2).collect();
    let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
    for method in [Method::Exact, Method::Damped] {
        let mut solver = PrioritySolver::new(
            model.nv(),
            &stack.level_dims(),
            PrioritySettings {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        let mut qd = vec![0.0; model.nv()];
        let n = count(|| {
            for step in 0..10 {
                stack
                    .evaluate(&model, &mut data, &mut state, &q, Some(&v))
                    .unwrap();
                for (k, level) in stack.levels().iter().enumerate() {
                    let (j, b) = solver.level_mut(k).unwrap();
                    let mut r = 0;
                    for &t in level {
                        let jt = &state.jacobians[t];
                        for i in 0..jt.nrows() {
                            for c in 0..model.nv() {
                                j[(r + i) * model.nv() + c] = jt[(i, c)];
                            }
                            b[r + i] = state.errors[t][i] - state.drifts[t][i] * step as f64;
                        }
                        r += jt.nrows();
                    }
                }
                solver.solve(&mut qd).unwrap();
                solver.refine_sigma_min();
            }
        });
        assert_eq!(
            n, 0,
            "{n} allocations in the stack evaluation and the priority solve"
        );
        assert!(
            solver
                .reports()
                .iter()
                .any(|r| r.factorization == nullspace::redundancy::Factorization::Svd),
            "the SVD path ran too"
        );
    }
}

#[test]
fn constraint_evaluation_does_not_allocate() {
    use nalgebra::Vector3;
    use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    use nullspace::spatial::Transform;
    let model = builtin::load("panda").unwrap();
    let p = Vector3::new(0.1, -0.05, 0.02);
    let kinds = vec![
        ConstraintKind::PointOnLine {
            frame: "panda_hand_tcp".into(),
            point: p,
            line_point: Vector3::new(0.4, 0.0, 0.3),
            direction: Vector3::new(1.0, 2.0, 0.5),
        },
        ConstraintKind::PointOnPlane {
            frame: "panda_link4".into(),
            point: p,
            plane_point: Vector3::zeros(),
            normal: Vector3::z(),
        },
        ConstraintKind::PointAtPosition {
            frame: "panda_link6".into(),
            point: p,
            position: Vector3::new(0.3, 0.1, 0.5),
        },
        ConstraintKind::PointCoordinate {
            frame: "panda_hand_tcp".into(),
            point: Vector3::zeros(),
            component: 0,
            value: 0.5,
        },
        ConstraintKind::PointToPoint {
            frame_a: "panda_leftfinger".into(),
            point_a: p,
            frame_b: "panda_rightfinger".into(),
            point_b: p,
            components: vec![0, 2],
        },
        ConstraintKind::Weld {
            frame_a: "panda_link3".into(),
            frame_b: "panda_hand_tcp".into(),
            offset: Transform::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -0.2, 0.1]),
        },
        ConstraintKind::JointValue {
            coordinate: 3,
            value: -1.2,
        },
        ConstraintKind::Linear {
            coefficients: (0..model.nq()).map(|i| i as f64 - 2.0).collect(),
            value: 0.1,
        },
        ConstraintKind::Formula {
            expression: "q2*cos(q1) - sqrt(1 + q3^2)*atan2(q4, 2) + exp(-q5^2) - 0.3".into(),
        },
    ];
    let constraints = kinds
        .into_iter()
        .enumerate()
        .map(|(i, k)| Constraint::new(format!("c{i}"), k))
        .collect();
    let mut set = ConstraintSet::new(&model, constraints).unwrap();
    let mut data = Data::new(&model);
    let q: Vec<f64> = (0..model.nq()).map(|i| 0.1 * i as f64 + 0.2).collect();
    let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
    let n = count(|| {
        for _ in 0..10 {
            set.evaluate(&model, &mut data, &q, &v).unwrap();
            std::hint::black_box((set.h(), set.jacobian(), set.adot_qdot()));
            set.evaluate_with_adot(&model, &mut data, &q, &v).unwrap();
            std::hint::black_box(set.adot());
        }
    });
    assert_eq!(n, 0, "{n} allocations in ConstraintSet::evaluate");
    assert_eq!(set.dim(), 2 + 1 + 3 + 1 + 2 + 6 + 1 + 1 + 1);
    assert!(set.adot_qdot().iter().any(|x| *x != 0.0));
}

/// Every dynamics kernel, ten times.
fn dynamics_calls(model: &nullspace::Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) {
    use nullspace::dynamics;
    let n = count(|| {
        for _ in 0..10 {
            std::hint::black_box(dynamics::rnea(model, data, q, v, a).unwrap());
            std::hint::black_box(dynamics::crba(model, data, q).unwrap());
            std::hint::black_box(dynamics::nonlinear_effects(model, data, q, v).unwrap());
            std::hint::black_box(dynamics::gravity_torque(model, data, q).unwrap());
            std::hint::black_box(dynamics::coriolis_matrix(model, data, q, v).unwrap());
            std::hint::black_box(dynamics::aba(model, data, q, v, a).unwrap());
            std::hint::black_box(
                dynamics::forward_dynamics_with_friction(model, data, q, v, a).unwrap(),
            );
            std::hint::black_box(dynamics::minverse(model, data, q).unwrap());
            std::hint::black_box(dynamics::friction_torque(model, data, v).unwrap());
            std::hint::black_box(dynamics::kinetic_energy(model, data, q, v).unwrap());
            std::hint::black_box(dynamics::potential_energy(model, data, q).unwrap());
        }
    });
    assert_eq!(
        n,
        0,
        "{}: {n} allocations in the dynamics kernels",
        model.name()
    );
}

#[test]
fn dynamics_kernels_do_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // aba and minverse take the Cholesky path on panda and the absolute 3R robot, the
    // recursive one on ur5
    for model in models() {
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..model.nq()).map(|i| 0.1 * i as f64 + 0.2).collect();
        let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
        let a: Vec<f64> = (0..model.nv()).map(|i| 0.2 * i as f64 - 0.4).collect();
        dynamics_calls(&model, &mut data, &q, &v, &a);
    }
}

/// Issue 13 §1: with spherical joints (a tree of every joint kind), the kernels and the
/// configuration-space operations still never allocate.
#[test]
fn simd_lanes_rnea_and_aba_do_not_allocate() {
    use nullspace::dynamics::lanes;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // ur5 and the panda with its fingers locked (both covered by the lanes); N = 9 leaves a tail
    let panda = builtin::description("panda")
        .unwrap()
        .description
        .lock("panda_finger_joint1", 0.0)
        .lock("panda_finger_joint2", 0.0)
        .build()
        .unwrap();
    for model in [builtin::load("ur5").unwrap(), panda] {
        let plan = lanes::LanePlan::new(&model).unwrap();
        let mut ws = plan.workspace();
        let rows = 9 * model.nq();
        let q: Vec<f64> = (0..rows).map(|i| (0.37 * i as f64).sin()).collect();
        let v: Vec<f64> = (0..rows).map(|i| (0.21 * i as f64).cos()).collect();
        let mut tau = vec![0.0; rows];
        let mut qdd = vec![0.0; rows];
        let n = count(|| {
            for _ in 0..10 {
                lanes::rnea(&plan, &mut ws, &q, &v, &q, &mut tau).unwrap();
                lanes::aba(&plan, &mut ws, &q, &v, &tau, &mut qdd).unwrap();
            }
        });
        assert_eq!(n, 0, "{}: {n} allocations in the lanes", model.name());
        assert!(qdd.iter().zip(&q).all(|(x, y)| (x - y).abs() < 1e-8));
    }
}

#[test]
fn kernels_with_spherical_joints_do_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // a spherical tree, and a free-flyer root with a spherical joint (the block B⁻¹ rows)
    for path in [
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/joints/spherical_tree.toml"
        ),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/joints/free_flyer_tree.toml"
        ),
    ] {
        spherical_kernels_do_not_allocate(path);
    }
}

fn spherical_kernels_do_not_allocate(path: &str) {
    let model = nullspace::io::load_model(path).unwrap();
    assert!(!model.is_euclidean());
    let mut data = Data::new(&model);
    let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
    let a: Vec<f64> = (0..model.nv()).map(|i| 0.2 * i as f64 - 0.4).collect();
    let mut q = vec![0.0; model.nq()];
    model.integrate(&model.neutral(), &v, &mut q).unwrap();
    kinematics_calls(&model, &mut data, &q, &v);
    dynamics_calls(&model, &mut data, &q, &v, &a);
    let (mut q1, mut dv) = (vec![0.0; model.nq()], vec![0.0; model.nv()]);
    let n = count(|| {
        model.integrate(&q, &a, &mut q1).unwrap();
        model.difference(&q, &q1, &mut dv).unwrap();
    });
    assert_eq!(n, 0, "{n} allocations in integrate/difference");
}

/// Issue 12 §2: the SNS solvers and the joint boxes never allocate after `SnsSolver::new`.
#[test]
fn sns_solvers_and_boxes_do_not_allocate() {
    use nullspace::redundancy::bounds::{JointLimitsView, acceleration_box, velocity_box};
    use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = nullspace::rng::SplitMix64::new(4);
    let n = 7;
    let levels: Vec<(Vec<f64>, Vec<f64>)> = [6, 3, 1]
        .iter()
        .map(|&m| {
            let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-8.0, 8.0)).collect();
            (j, dx)
        })
        .collect();
    let (q_min, q_max, v_max, a_max) = ([-2.0; 7], [2.0; 7], [1.5; 7], [10.0; 7]);
    let v_min = v_max.map(|v| -v);
    let limits = JointLimitsView {
        q_min: &q_min,
        q_max: &q_max,
        v_min: &v_min,
        v_max: &v_max,
        a_max: Some(&a_max),
    };
    let (q, qdot) = ([1.9; 7], [0.5; 7]);
    let (mut lo, mut hi) = ([0.0; 7], [0.0; 7]);
    let mut sns = SnsSolver::new(n, 6, 3).unwrap();
    let allocations = count(|| {
        for variant in [SnsVariant::Basic, SnsVariant::Optimal] {
            for _ in 0..5 {
                velocity_box(&limits, &q, 0.01, &mut lo, &mut hi).unwrap();
                acceleration_box(&limits, &q, &qdot, 0.01, &mut lo, &mut hi).unwrap();
                velocity_box(&limits, &q, 0.01, &mut lo, &mut hi).unwrap();
                sns.clear_levels();
                sns.set_bounds(&lo, &hi).unwrap();
                for (j, dx) in &levels {
                    sns.push_level(j, dx).unwrap();
                }
                std::hint::black_box(sns.solve(variant).unwrap());
            }
        }
    });
    assert_eq!(allocations, 0, "{allocations} allocations in the SNS solve");
    assert!(sns.reports()[0].scale < 1.0, "the box binds");
}

/// Issue 12 (session 6, sns2): the one-level path of `SnsSolver::solve` (one level of n − 1
/// rows, with and without a drift, n = 7 and 6) allocates nothing.
#[test]
fn sns_one_level_path_does_not_allocate() {
    use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = nullspace::rng::SplitMix64::new(26);
    let mut cases = Vec::new();
    for n in [7usize, 6] {
        let j: Vec<f64> = (0..(n - 1) * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let dx: Vec<f64> = (0..n - 1).map(|_| rng.uniform(-8.0, 8.0)).collect();
        let d: Vec<f64> = (0..n - 1).map(|_| rng.uniform(-0.1, 0.1)).collect();
        let (lo, hi) = (vec![-1.0; n], vec![1.0; n]);
        cases.push((lo, hi, j, dx, d, SnsSolver::new(n, n - 1, 1).unwrap()));
    }
    let allocations = count(|| {
        for (lo, hi, j, dx, d, sns) in &mut cases {
            for variant in [SnsVariant::Basic, SnsVariant::Optimal] {
                for drift in [false, true] {
                    sns.clear_levels();
                    sns.set_bounds(lo, hi).unwrap();
                    if drift {
                        sns.push_level_with_drift(j, dx, d).unwrap();
                    } else {
                        sns.push_level(j, dx).unwrap();
                    }
                    std::hint::black_box(sns.solve(variant).unwrap());
                }
            }
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in the one-level SNS solve"
    );
    assert!(cases[0].5.reports()[0].scale < 1.0, "the box binds");
}

/// Issue 12 §4: the IK solver (evaluation, SNS, line search, restarts) allocates nothing after
/// construction.
#[test]
fn ik_solver_does_not_allocate() {
    use nullspace::redundancy::ik::{IkSettings, IkSolver};
    use nullspace::tasks::{Stack, Task, TaskKind};
    let model = builtin::load("ur5").unwrap();
    let f = model.frame_id("tool0").unwrap();
    let pose = Task::new("pose", TaskKind::Pose { frame: f }).with_target(vec![0.0; 6]);
    let stack = Stack::sequential(&model, vec![pose]).unwrap();
    let settings = IkSettings {
        restarts: 3,
        ..IkSettings::default()
    };
    let mut ik = IkSolver::new(&model, stack, settings, true).unwrap();
    let q0 = [0.0, -1.0, 1.0, 0.0, 1.0, 0.0];
    let mut iterations = 0;
    let n = count(|| {
        for target in [
            [0.4, 0.2, 0.3, 3.1, 0.0, 0.0],
            [2.5, 0.0, 0.3, 0.0, 0.0, 0.0],
        ] {
            ik.set_target(0, &target).unwrap();
            iterations += ik.solve(&q0).unwrap().total_iterations;
        }
    });
    assert!(iterations > 10);
    assert_eq!(n, 0, "the IK solver allocated {n} times");
}

/// Issue 12 §4 (`ik SCENARIO`): the lower levels of a stack (a posture below a position)
/// are iterated without allocating either.
#[test]
fn ik_solver_lower_levels_do_not_allocate() {
    use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
    use nullspace::tasks::{Stack, Task, TaskKind};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let model = builtin::load("ur5").unwrap();
    let f = model.frame_id("tool0").unwrap();
    let kind = TaskKind::Position {
        frame: f,
        point: nalgebra::Vector3::zeros(),
        components: vec![0, 1, 2],
    };
    let reach = Task::new("reach", kind).with_target(vec![0.4, 0.2, 0.3]);
    let posture = Task::new(
        "posture",
        TaskKind::Joint {
            coordinates: (0..6).collect(),
        },
    )
    .with_target(vec![0.0, -1.5, 1.5, 0.0, 1.5, 0.0]);
    let stack = Stack::sequential(&model, vec![reach, posture]).unwrap();
    let mut ik = IkSolver::new(&model, stack, IkSettings::default(), true).unwrap();
    let q0 = [0.0, -1.0, 1.0, 0.0, 1.0, 0.0];
    let mut report = None;
    let n = count(|| report = Some(ik.solve(&q0).unwrap()));
    let report = report.unwrap();
    assert_eq!(report.status, IkStatus::Converged);
    assert!(report.iterations > 5 && ik.residuals()[1].position > 1e-3);
    assert_eq!(n, 0, "the IK solver allocated {n} times");
}

/// Issue 12 §2 (acceleration level): levels with a drift term, feasible and infeasible at
/// s = 0 (the simplex's phase 1), never allocate.
#[test]
fn sns_drift_levels_do_not_allocate() {
    use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = nullspace::rng::SplitMix64::new(8);
    let n = 7;
    let j: Vec<f64> = (0..6 * n).map(|_| rng.uniform(-3.0, 3.0)).collect();
    let ddx: Vec<f64> = (0..6).map(|_| rng.uniform(-30.0, 30.0)).collect();
    let small: Vec<f64> = (0..6).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let huge: Vec<f64> = small.iter().map(|d| 100.0 * d).collect();
    let cs = [0.5; 7];
    let eye: Vec<f64> = (0..n * n)
        .map(|i| f64::from(u8::from(i % (n + 1) == 0)))
        .collect();
    let (lo, hi) = ([-2.0; 7], [2.0; 7]);
    let mut sns = SnsSolver::new(n, 7, 2).unwrap();
    let mut infeasible = [false; 2];
    let allocations = count(|| {
        for variant in [SnsVariant::Basic, SnsVariant::Optimal] {
            for (t, drift) in [&small, &huge].into_iter().enumerate() {
                sns.clear_levels();
                sns.set_bounds(&lo, &hi).unwrap();
                sns.push_level_with_drift(&j, &ddx, drift).unwrap();
                sns.push_level(&eye, &cs).unwrap();
                std::hint::black_box(sns.solve(variant).unwrap());
                infeasible[t] = sns.reports()[0].infeasible;
            }
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in the SNS drift solve"
    );
    assert_eq!(
        infeasible,
        [false, true],
        "one feasible and one infeasible drift"
    );
}

/// Issue 12 §2/§4: a CLIK step (stack evaluation, errors, the solver, the velocity box of the
/// limits, the uniform scaling or SNS, the Euler step) allocates nothing, for every solver
/// choice, on the panda whose limits bind.
#[test]
fn clik_steps_with_limits_do_not_allocate() {
    use nullspace::redundancy::clik::ClikStepper;
    use nullspace::redundancy::sns::SnsVariant;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let text = r#"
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
[initial]
q = [0, -0.3, 0, -1.2, 0, 1.5, 0.8]
[clik]
duration = 1.0
"#;
    let mut sc = nullspace::io::scenario::build(
        nullspace::io::scenario::parse(text, "t").unwrap(),
        "t",
        None,
        &[],
    )
    .unwrap();
    for sns in [None, Some(SnsVariant::Basic), Some(SnsVariant::Optimal)] {
        sc.sns = sns;
        let inputs = nullspace::io::run::clik_inputs(&sc).unwrap();
        let mut stepper =
            ClikStepper::new(&inputs, &sc.clik_settings(), &sc.solver_choice()).unwrap();
        let mut q = sc.initial_q.clone();
        stepper.set_time(0.0).unwrap(); // constant commands: set once
        let mut limited = 0;
        let allocations = count(|| {
            for _ in 0..1000 {
                stepper.solve_at(&q).unwrap();
                if stepper.step_scale() < 1.0 || stepper.scales().iter().any(|s| *s < 1.0) {
                    limited += 1;
                }
                stepper.advance(&mut q);
            }
        });
        assert_eq!(
            allocations, 0,
            "{sns:?}: {allocations} allocations in 1000 CLIK steps"
        );
        assert!(
            limited > 0 && q[3] > -0.071,
            "{sns:?}: the limits bind, q4 = {}",
            q[3]
        );
    }
}

/// Issue 12 §3: the hierarchical QP (loading levels, cold and warm solves, feasible and
/// infeasible levels) never allocates after `HqpSolver::new`.
#[test]
fn hqp_solver_does_not_allocate() {
    use nullspace::redundancy::hqp::{HqpSolver, HqpStatus};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = nullspace::rng::SplitMix64::new(12);
    let n = 7;
    let pose: Vec<f64> = (0..6 * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let dx: Vec<f64> = (0..6).map(|_| rng.uniform(-3.0, 3.0)).collect();
    let plane: Vec<f64> = (0..2 * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let eye: Vec<f64> = (0..n * n)
        .map(|i| f64::from(u8::from(i % (n + 1) == 0)))
        .collect();
    let posture = [0.3; 7];
    let (lo, hi) = ([-1.0; 7], [1.0; 7]);
    let mut hqp = HqpSolver::new(n, 6 + 2 + 7, 3).unwrap();
    let mut statuses = [HqpStatus::Optimal; 3];
    let allocations = count(|| {
        for warm in [false, true] {
            hqp.warm_start = warm;
            for scale in [0.5, 1.0, 3.0] {
                let target: [f64; 6] = std::array::from_fn(|i| scale * dx[i]);
                hqp.clear_levels();
                hqp.set_bounds(&lo, &hi).unwrap();
                hqp.push_equality_level(&pose, &target).unwrap();
                hqp.push_level(&plane, &[0.2, f64::NEG_INFINITY], &[f64::INFINITY, 0.5])
                    .unwrap();
                hqp.push_equality_level(&eye, &posture).unwrap();
                std::hint::black_box(hqp.solve().unwrap());
                statuses[0] = hqp.reports()[0].status;
            }
        }
    });
    assert_eq!(allocations, 0, "{allocations} allocations in the HQP solve");
    assert_eq!(
        statuses[0],
        HqpStatus::Infeasible,
        "the box binds at scale 3"
    );
}

/// Issue 12 §3 (session 6): the HQP on n = 50 with 300 rows over three levels (infeasible
/// and degenerate rows: the factor updates, downdates and refactorisations all run), cold
/// and warm, loading included, never allocates after `HqpSolver::new`.
#[test]
fn hqp_on_fifty_joints_and_three_hundred_rows_does_not_allocate() {
    use nullspace::redundancy::hqp::HqpSolver;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = nullspace::rng::SplitMix64::new(61);
    let (n, m) = (50, 100);
    let levels: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..3)
        .map(|_| {
            let mut j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            for r in (10..m).step_by(10) {
                // duplicate rows: a rank-deficient level
                j.copy_within((r - 10) * n..(r - 9) * n, r * n);
            }
            let lo: Vec<f64> = (0..m).map(|_| rng.uniform(-20.0, 20.0)).collect();
            let hi: Vec<f64> = lo
                .iter()
                .enumerate()
                .map(|(i, l)| if i % 3 == 0 { *l } else { l + 1.0 })
                .collect();
            (j, lo, hi)
        })
        .collect();
    let mut hqp = HqpSolver::new(n, 3 * m, 3).unwrap();
    let (lo, hi) = (vec![-1.0; n], vec![1.0; n]);
    let mut iterations = 0;
    let allocations = count(|| {
        for warm in [false, true, true] {
            hqp.warm_start = warm;
            hqp.clear_levels();
            hqp.set_bounds(&lo, &hi).unwrap();
            for (j, l, h) in &levels {
                hqp.push_level(j, l, h).unwrap();
            }
            std::hint::black_box(hqp.solve().unwrap());
            iterations += hqp.reports().iter().map(|r| r.iterations).sum::<usize>();
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in the large HQP solve"
    );
    assert!(
        iterations > 30,
        "{iterations} iterations: the active set did work"
    );
}

/// A task-space control simulation step under the model's limits (issue 12 §4): the
/// acceleration box, the SNS at the acceleration level or the uniform scaling, inverse
/// dynamics, an RK4 step — none allocates.
#[test]
fn task_space_control_under_limits_does_not_allocate() {
    use nullspace::constraints::ConstraintSet;
    use nullspace::sim::{OdeSystem, Rk4, constrained::ConstrainedSystem};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for method in ["osns", "sns", "exact"] {
        let text = format!(
            "format = \"nullspace-scenario\"\nversion = 1\nname = \"up\"\nmodel = \"builtin:panda\"\n\
             [model_options]\nlock = {{ panda_finger_joint1 = 0.0 }}\n[limits]\nacceleration = 15\n\
             [[tasks]]\nname = \"hand\"\ntype = \"position\"\nframe = \"panda_hand\"\ntarget = [0.1, 0.0, 1.15]\ngain = 5.0\n\
             [[tasks]]\nname = \"posture\"\ntype = \"joint\"\ntarget = [0.0, 0.3, 0.0, 0.4, 0.0, 1.6, 0.8]\n\
             [solver]\nmethod = \"{method}\"\n[input]\ntype = \"task\"\n[simulation]\ndt = 0.004\n"
        );
        let sc = nullspace::io::scenario::build(
            nullspace::io::scenario::parse(&text, "up.toml").unwrap(),
            "up.toml",
            None,
            &[],
        )
        .unwrap();
        let set = ConstraintSet::with_parameters(&sc.model, vec![], &sc.parameters).unwrap();
        let control = nullspace::io::run::task_control(&sc).unwrap();
        let mut system = ConstrainedSystem::new(&sc.model, set, &sc.input, &sc.simulation)
            .with_task_control(&control)
            .unwrap();
        let n = sc.model.nv();
        // the elbow 1 mrad below its limit and moving up: the box binds
        let mut x: Vec<f64> = [0.0, 0.2, 0.0, -0.0708, 0.0, 1.6, 0.8]
            .iter()
            .chain(&[0.0, 0.5, 0.0, 0.5, 0.0, 0.0, 0.0])
            .copied()
            .collect();
        let mut dx = vec![0.0; 2 * n];
        let mut rk4 = Rk4::new(2 * n);
        system.derivative(0.0, &x, &mut dx).unwrap(); // warm
        let allocations = count(|| {
            for k in 0..20 {
                let t = k as f64 * 0.004;
                system.derivative(t, &x, &mut dx).unwrap();
                rk4.step(&mut system, t, &mut x, 0.004).unwrap();
            }
        });
        assert_eq!(
            allocations, 0,
            "{method}: {allocations} allocations in the task-space control steps"
        );
        std::hint::black_box(&dx);
    }
}

/// Issue 13 §1: stepping on the manifold: CLIK steps (with the per-velocity limits) on ur5
/// under a planar base and the configuration updates of a free-flyer never allocate.
#[test]
fn manifold_steps_do_not_allocate() {
    use nullspace::redundancy::clik::ClikStepper;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let text = r#"
format = "nullspace-scenario"
version = 1
name = "drive"
model = "builtin:ur5"
model_options = { root = "planar" }
[[tasks]]
name = "tool"
type = "position"
frame = "tool0"
target = [1.2, 1.0, 0.4]
gain = 4.0
[initial]
q = [0, 0, 1, 0, 0, -1.2, 1.2, 0, 0, 0]
"#;
    let sc = nullspace::io::scenario::build(
        nullspace::io::scenario::parse(text, "t").unwrap(),
        "t",
        None,
        &[],
    )
    .unwrap();
    assert!(!sc.model.is_euclidean());
    let inputs = nullspace::io::run::clik_inputs(&sc).unwrap();
    let mut stepper = ClikStepper::new(&inputs, &sc.clik_settings(), &sc.solver_choice()).unwrap();
    let mut q = sc.initial_q.clone();
    stepper.set_time(0.0).unwrap();
    let allocations = count(|| {
        for _ in 0..500 {
            stepper.solve_at(&q).unwrap();
            stepper.advance(&mut q);
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in 500 CLIK steps"
    );
    assert!(q[0].abs() + q[1].abs() > 0.01, "the base moved: {q:?}");
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/joints/free_flyer_tree.toml"
    );
    let model = nullspace::io::load_model(path).unwrap();
    let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
    let (mut q, mut rate) = (model.neutral(), vec![0.0; model.nv()]);
    let n = count(|| {
        model.integrate_in_place(&mut q, &v, 0.01);
        model.local_rate(&v, &v, &mut rate);
    });
    assert_eq!(n, 0, "{n} allocations in integrate_in_place/local_rate");
}

/// Issue 12 §3 (scenario side): CLIK steps of `method = "hqp"` (equality levels, a plane,
/// position bounds, a distance and joint limits, under the joint box, warm-started) never
/// allocate.
#[test]
fn clik_hqp_steps_do_not_allocate() {
    use nullspace::redundancy::clik::ClikStepper;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // the scenario of tests/hqp_scenarios.rs with every inequality kind
    let text = include_str!("data/scenarios/panda_elbow_plane.toml").replace(
        "[stack]\nlevels = [[\"elbow\"], [\"hand\"], [\"posture\"]]",
        include_str!("data/scenarios/panda_inequality_tasks.toml"),
    );
    let text = text.as_str();
    let sc = nullspace::io::scenario::build(
        nullspace::io::scenario::parse(text, "t").unwrap(),
        "t",
        None,
        &[],
    )
    .unwrap();
    let inputs = nullspace::io::run::clik_inputs(&sc).unwrap();
    let mut stepper = ClikStepper::new(&inputs, &sc.clik_settings(), &sc.solver_choice()).unwrap();
    let mut q = sc.initial_q.clone();
    stepper.set_time(0.0).unwrap();
    stepper.solve_at(&q).unwrap(); // the first solve is cold
    let allocations = count(|| {
        for _ in 0..500 {
            stepper.solve_at(&q).unwrap();
            stepper.advance(&mut q);
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in 500 HQP CLIK steps"
    );
    assert!(q.iter().all(|x| x.is_finite()));
    assert!(q != sc.initial_q, "the arm moved");
}

/// Issue 13 §2: references that are time expressions (`vx*cos(w*t)`, a moving target) are
/// compiled once: evaluating them in the CLIK loop (`set_time` every step) and in the
/// task-space simulation's right-hand side clones no parameter map and never allocates.
#[test]
fn time_expression_references_do_not_allocate() {
    use nullspace::constraints::ConstraintSet;
    use nullspace::redundancy::clik::ClikStepper;
    use nullspace::sim::{OdeSystem, Rk4, constrained::ConstrainedSystem};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let text = r#"
format = "nullspace-scenario"
version = 1
name = "moving"
model = "builtin:planar3r"
[parameters]
vx = 0.1
w = 2.0
[[tasks]]
name = "p"
type = "position"
frame = "ee_link"
components = "xy"
velocity = ["vx*cos(w*t)", "-vx*sin(w*t)"]
target = ["1.5 + vx*sin(w*t)/w", "1.0 + vx*(cos(w*t) - 1)/w"]
gain = 4.0
[input]
type = "task"
[initial]
q = [0.1, 0.5, 0.5]
[simulation]
dt = 0.002
limits = false
"#;
    let sc = nullspace::io::scenario::build(
        nullspace::io::scenario::parse(text, "moving.toml").unwrap(),
        "moving.toml",
        None,
        &[],
    )
    .unwrap();
    assert!(
        sc.commands[0].target.as_ref().unwrap()[0]
            .as_constant()
            .is_none()
    );
    let inputs = nullspace::io::run::clik_inputs(&sc).unwrap();
    let mut stepper = ClikStepper::new(&inputs, &sc.clik_settings(), &sc.solver_choice()).unwrap();
    let mut q = sc.initial_q.clone();
    stepper.set_time(0.0).unwrap();
    stepper.solve_at(&q).unwrap();
    let allocations = count(|| {
        for k in 0..1000 {
            stepper.set_time(k as f64 * 1e-3).unwrap();
            stepper.solve_at(&q).unwrap();
            stepper.advance(&mut q);
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in 1000 CLIK steps"
    );
    let set = ConstraintSet::with_parameters(&sc.model, vec![], &sc.parameters).unwrap();
    let control = nullspace::io::run::task_control(&sc).unwrap();
    let mut system = ConstrainedSystem::new(&sc.model, set, &sc.input, &sc.simulation)
        .with_task_control(&control)
        .unwrap();
    let mut x = vec![0.1, 0.5, 0.5, 0.0, 0.0, 0.0];
    let mut dx = vec![0.0; 6];
    let mut rk4 = Rk4::new(6);
    system.derivative(0.0, &x, &mut dx).unwrap(); // warm
    let allocations = count(|| {
        for k in 0..50 {
            let t = k as f64 * 0.002;
            rk4.step(&mut system, t, &mut x, 0.002).unwrap();
        }
    });
    assert_eq!(
        allocations, 0,
        "{allocations} allocations in the simulation steps"
    );
    assert!(x.iter().all(|v| v.is_finite()));
}

/// Issue 13 §1 (floating): on Solo12 with a free-flyer standing on four point contacts
/// (`examples/solo12_stand.toml`), the constrained dynamics with the PD input by
/// `difference` and its projection, a joint-posture task on the base, and IK steps on the
/// manifold never allocate.
#[test]
fn floating_base_contacts_pd_posture_and_ik_do_not_allocate() {
    use nullspace::constraints::ConstraintSet;
    use nullspace::redundancy::ik::{IkSettings, IkSolver};
    use nullspace::sim::constrained::ConstrainedSystem;
    use nullspace::tasks::{Stack, Task, TaskKind};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/solo12_stand.toml"
    );
    let sc = nullspace::io::scenario::load(path, &[]).unwrap();
    let model = &sc.model;
    let set =
        ConstraintSet::with_parameters(model, sc.constraints.clone(), &sc.parameters).unwrap();
    let mut system = ConstrainedSystem::new(model, set, &sc.input, &sc.simulation);
    let (mut q, mut v) = (sc.initial_q.clone(), vec![0.01; model.nv()]);
    let n = count(|| {
        for _ in 0..10 {
            std::hint::black_box(system.accelerations(0.0, &q, &v).unwrap());
            system.project(&mut q, &mut v, 3).unwrap();
        }
    });
    assert_eq!(
        n, 0,
        "{n} allocations in floating-base constrained dynamics"
    );
    let base = Task::new(
        "base",
        TaskKind::Joint {
            coordinates: (0..6).collect(),
        },
    )
    .with_target(vec![0.0, 0.0, 0.2, 0.0, 0.0, 0.1]);
    let foot = TaskKind::Position {
        frame: model.frame_id("FL_FOOT").unwrap(),
        point: nalgebra::Vector3::zeros(),
        components: vec![0, 1, 2],
    };
    let foot = Task::new("foot", foot).with_target(vec![0.25, 0.15, 0.02]);
    let stack = Stack::sequential(model, vec![foot, base]).unwrap();
    let (mut data, mut state) = (Data::new(model), stack.state(model));
    let n = count(|| {
        stack
            .evaluate(model, &mut data, &mut state, &q, Some(&v))
            .unwrap()
    });
    assert_eq!(
        n, 0,
        "{n} allocations evaluating a posture task on a free-flyer"
    );
    let settings = IkSettings {
        restarts: 2,
        ..IkSettings::default()
    };
    let mut ik = IkSolver::new(model, stack, settings, true).unwrap();
    let n = count(|| {
        std::hint::black_box(ik.solve(&q).unwrap());
    });
    assert_eq!(n, 0, "{n} allocations in IK on a free-flyer");
}

/// Issue 16 §2: the panda's control step (FK, task Jacobians and drifts, the acceleration box,
/// the 3-level SNS, rnea) over states near and away from the limits, and a new target each
/// step, as a 1 kHz loop runs it.
#[test]
fn the_control_step_does_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (model, mut step) = nullspace::control_example::panda().unwrap();
    let mut rng = nullspace::rng::SplitMix64::new(3);
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..50)
        .map(|_| {
            let q = model.random_configuration(&mut rng);
            let v = (0..7).map(|_| rng.uniform(-1.0, 1.0)).collect();
            (q, v)
        })
        .collect();
    let target = nullspace::control_example::PANDA_HAND_TARGET;
    step.step(&model, &states[0].0, &states[0].1).unwrap(); // warm
    let n = count(|| {
        for (k, (q, v)) in states.iter().enumerate() {
            let mut t = target;
            t[0] += 1e-3 * k as f64;
            step.set_target(0, &t).unwrap();
            std::hint::black_box(step.step(&model, q, v).unwrap());
        }
    });
    assert_eq!(n, 0, "{n} allocations in 50 control steps");
}

/// Talos (`tests/data/joints/talos_reduced.urdf`) on a free-flyer root.
fn talos_ff() -> nullspace::Model {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/joints/talos_reduced.urdf"
    );
    let loaded = nullspace::io::load_description(path).unwrap();
    loaded.description.clone().floating_root().build().unwrap()
}

/// Issue 16: `constrained_fd_full` by the three calls on a free-flyer (Talos, the left wrist
/// held): the frame Jacobian and drift, B and n, and the KKT solve with the tree factorisation.
#[test]
fn free_flyer_constrained_fd_full_does_not_allocate() {
    use nullspace::constrained::ConstrainedSolver;
    use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let model = talos_ff();
    let kind = ConstraintKind::PointAtPosition {
        frame: "arm_left_7_link".into(),
        point: nalgebra::Vector3::zeros(),
        position: nalgebra::Vector3::zeros(),
    };
    let mut set = ConstraintSet::new(&model, vec![Constraint::new("held", kind)]).unwrap();
    let mut solver = ConstrainedSolver::for_model(&model, set.dim());
    let mut data = Data::new(&model);
    let mut rng = nullspace::rng::SplitMix64::new(16);
    let q = model.random_configuration(&mut rng);
    let v = vec![0.3; model.nv()];
    let tau = vec![1.0; model.nv()];
    let n = count(|| {
        for _ in 0..10 {
            set.evaluate(&model, &mut data, &q, &v).unwrap();
            let (b, nle) =
                nullspace::dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v)
                    .unwrap();
            solver
                .solve_kkt(b, nle, set.jacobian(), set.adot_qdot(), &tau)
                .unwrap();
        }
    });
    assert_eq!(
        n, 0,
        "{n} allocations in constrained_fd_full on a free-flyer"
    );
    assert!(solver.qdd().iter().all(|x| x.is_finite()));
}

/// Issue 16: the fused `ConstrainedSolver::forward_dynamics` (the articulated-body path of a
/// held point, and the general path of a weld) on Talos on a free-flyer.
#[test]
fn constrained_forward_dynamics_does_not_allocate() {
    use nullspace::constrained::ConstrainedSolver;
    use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let model = talos_ff();
    let held = ConstraintKind::PointAtPosition {
        frame: "arm_left_7_link".into(),
        point: nalgebra::Vector3::zeros(),
        position: nalgebra::Vector3::zeros(),
    };
    let weld = ConstraintKind::Weld {
        frame_a: "arm_right_7_link".into(),
        frame_b: "arm_left_7_link".into(),
        offset: nullspace::spatial::Transform::identity(),
    };
    let mut rng = nullspace::rng::SplitMix64::new(16);
    let q = model.random_configuration(&mut rng);
    let v = vec![0.3; model.nv()];
    let tau = vec![1.0; model.nv()];
    for kind in [held, weld] {
        let mut set = ConstraintSet::new(&model, vec![Constraint::new("c", kind)]).unwrap();
        let mut solver = ConstrainedSolver::for_model(&model, set.dim());
        let mut data = Data::new(&model);
        let n = count(|| {
            for _ in 0..10 {
                solver
                    .forward_dynamics(&model, &mut data, &mut set, &q, &v, &tau)
                    .unwrap();
            }
        });
        assert_eq!(
            n,
            0,
            "{n} allocations in forward_dynamics ({} rows)",
            set.dim()
        );
        assert!(solver.qdd().iter().all(|x| x.is_finite()));
    }
}
