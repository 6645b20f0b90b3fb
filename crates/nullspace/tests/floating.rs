//! Issue 13 §1, floating-base consequences: the joint-posture task on multi-DoF joints by
//! `difference`, holonomic constraints and constrained dynamics on a floating base (against
//! Pinocchio, `tests/data/joints/floating_contacts.json`), the quadruped standing on four
//! point contacts, PD inputs and IK on multi-DoF models.

use crate::common::{assert_close, assert_mat_close, data_path, fixture, matf, repo_path, vecf};
use crate::joints::load;
use nalgebra::{Matrix3, Vector3};
use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::dynamics;
use nullspace::io::run::simulate;
use nullspace::io::scenario::{self, Input};
use nullspace::kinematics;
use nullspace::model::JointModel;
use nullspace::redundancy::ik::{IkSettings, IkSolver, IkStatus};
use nullspace::rng::SplitMix64;
use nullspace::sim::constrained::SimOutcome;
use nullspace::spatial::Transform;
use nullspace::tasks::joint::{configuration_from_posture, posture_from_configuration};
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, Model, io};

fn step(model: &Model, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let dv: Vec<f64> = v.iter().map(|x| x * t).collect();
    let mut out = vec![0.0; model.nq()];
    model.integrate(q, &dv, &mut out).unwrap();
    out
}

/// The target configuration of a whole-model posture given in posture coordinates.
fn target_configuration(model: &Model, posture: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    for j in model.joints() {
        let (nq, nv) = (j.model.nq(), j.model.nv());
        configuration_from_posture(
            j.model,
            &posture[j.idx_v..j.idx_v + nv],
            &mut q[j.idx_q..j.idx_q + nq],
        );
    }
    q
}

fn posture_error(model: &Model, stack: &Stack, q: &[f64]) -> Vec<f64> {
    let (mut data, mut state) = (Data::new(model), stack.state(model));
    stack
        .evaluate(model, &mut data, &mut state, q, None)
        .unwrap();
    state.errors[0].clone()
}

/// On a free-flyer + spherical tree and on a planar base, the posture error of a joint task
/// selecting every velocity is `difference(q, q_d)`, its Jacobian the identity (nv×nv), its
/// value the posture coordinates of q; along the geodesic `q ⊕ t e` the error is `(1 − t) e`
/// and at the target `∂e/∂v = −J`, both by finite differences on the manifold.
#[test]
fn joint_task_error_is_the_difference_on_multi_dof_joints() {
    for name in ["free_flyer_tree", "planar_tree", "spherical_chain"] {
        let model = load(name);
        assert!(!model.is_euclidean(), "{name}");
        let nv = model.nv();
        let mut rng = SplitMix64::new(7);
        let q = model.random_configuration(&mut rng);
        let posture: Vec<f64> = (0..nv).map(|_| rng.uniform(-0.8, 0.8)).collect();
        let qd = target_configuration(&model, &posture);
        let task = Task::new(
            "posture",
            TaskKind::Joint {
                coordinates: (0..nv).collect(),
            },
        )
        .with_target(posture.clone());
        let stack = Stack::sequential(&model, vec![task]).unwrap();
        let (mut data, mut state) = (Data::new(&model), stack.state(&model));
        stack
            .evaluate(&model, &mut data, &mut state, &q, None)
            .unwrap();
        let mut want = vec![0.0; nv];
        model.difference(&q, &qd, &mut want).unwrap();
        assert_close(&format!("{name} error"), &state.errors[0], &want, 1e-12);
        assert_eq!(
            state.jacobians[0],
            nalgebra::DMatrix::identity(nv, nv),
            "{name}"
        );
        // the value: posture coordinates of q, joint by joint
        for j in model.joints() {
            let mut p = vec![0.0; j.model.nv()];
            posture_from_configuration(j.model, &q[j.idx_q..j.idx_q + j.model.nq()], &mut p);
            assert_close(
                &format!("{name} value of {}", j.name),
                &state.values[0][j.idx_v..j.idx_v + j.model.nv()],
                &p,
                1e-12,
            );
        }
        // along the geodesic toward the target: e(q ⊕ t e) = (1 − t) e, de/dt = −J e
        let e = state.errors[0].clone();
        for t in [0.25, 0.5, 0.9] {
            let et = posture_error(&model, &stack, &step(&model, &q, &e, t));
            let scaled: Vec<f64> = e.iter().map(|x| (1.0 - t) * x).collect();
            assert_close(&format!("{name} geodesic t = {t}"), &et, &scaled, 1e-9);
        }
        // at the target, ∂e/∂v = −J by central differences on the manifold
        let eps = 1e-6;
        for k in 0..nv {
            let mut dv = vec![0.0; nv];
            dv[k] = 1.0;
            let ep = posture_error(&model, &stack, &step(&model, &qd, &dv, eps));
            let em = posture_error(&model, &stack, &step(&model, &qd, &dv, -eps));
            let fd: Vec<f64> = ep
                .iter()
                .zip(&em)
                .map(|(a, b)| (a - b) / (2.0 * eps))
                .collect();
            let minus_j: Vec<f64> = (0..nv).map(|r| -state.jacobians[0][(r, k)]).collect();
            assert_close(&format!("{name} ∂e/∂v column {k}"), &fd, &minus_j, 1e-7);
        }
    }
}

/// A joint task on part of a multi-DoF joint is refused naming the joint; selecting the
/// joint whole by name in a scenario gives its velocity indices.
#[test]
fn joint_task_selects_multi_dof_joints_whole() {
    let model = load("free_flyer_tree");
    let hip = model.joints().iter().find(|j| j.name == "hip_a").unwrap();
    assert_eq!(hip.model, JointModel::Spherical);
    let part = Task::new(
        "hip",
        TaskKind::Joint {
            coordinates: vec![hip.idx_v, hip.idx_v + 1],
        },
    );
    let e = Stack::sequential(&model, vec![part])
        .unwrap_err()
        .to_string();
    assert!(e.contains("'hip_a'") && e.contains("whole"), "{e}");
    let out_of_range = Task::new(
        "far",
        TaskKind::Joint {
            coordinates: vec![model.nv()],
        },
    );
    let e = Stack::sequential(&model, vec![out_of_range])
        .unwrap_err()
        .to_string();
    assert!(e.contains("out of range") && e.contains("index v"), "{e}");
    let names = ["hip_a".to_string(), "knee_a".to_string()];
    let idx = nullspace::tasks::joint::velocity_indices(&model, Some(&names)).unwrap();
    let knee = model.joints().iter().find(|j| j.name == "knee_a").unwrap();
    assert_eq!(
        idx,
        vec![hip.idx_v, hip.idx_v + 1, hip.idx_v + 2, knee.idx_v]
    );
    let e = nullspace::tasks::joint::velocity_indices(&model, Some(&["hip".to_string()]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("hip_a") && e.contains("root.wz"), "{e}");
}

/// A URDF of `tests/data/joints/` with a free-flyer root.
fn floating(urdf: &str) -> Model {
    let path = data_path(&format!("joints/{urdf}"));
    let loaded = io::load_description(path.to_str().unwrap()).unwrap();
    loaded.description.clone().floating_root().build().unwrap()
}

/// Pinocchio's joint order to ours (Pinocchio orders a URDF's joints its own way): for q
/// and for v, `ours[k] = pinocchio[perm[k]]`.
pub(crate) fn permutations(model: &Model, fx: &serde_json::Value) -> (Vec<usize>, Vec<usize>) {
    let (mut pq, mut pv) = (vec![usize::MAX; model.nq()], vec![usize::MAX; model.nv()]);
    for pj in fx["joints"].as_array().unwrap() {
        let j = &model.joints()[model.joint_index(pj["name"].as_str().unwrap()).unwrap()];
        let (iq, iv) = (
            pj["idx_q"].as_u64().unwrap() as usize,
            pj["idx_v"].as_u64().unwrap() as usize,
        );
        for k in 0..j.model.nq() {
            pq[j.idx_q + k] = iq + k;
        }
        for k in 0..j.model.nv() {
            pv[j.idx_v + k] = iv + k;
        }
    }
    assert!(pq.iter().chain(&pv).all(|&i| i != usize::MAX));
    (pq, pv)
}

pub(crate) fn permuted(x: &[f64], perm: &[usize]) -> Vec<f64> {
    perm.iter().map(|&i| x[i]).collect()
}

/// The frames of a contact fixture held where the sample has them: points at their world
/// positions, or welds to the world frame `universe` at their placements.
fn held_frames(fx: &serde_json::Value, s: &serde_json::Value) -> Vec<Constraint> {
    let weld = fx["kind"] == "weld";
    fx["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let name = f.as_str().unwrap();
            let p = Vector3::from_vec(vecf(&s["frames"][name]["translation"]));
            let r = matf(&s["frames"][name]["rotation"]);
            let kind = if weld {
                ConstraintKind::Weld {
                    frame_a: "universe".into(),
                    frame_b: name.into(),
                    offset: Transform::new(Matrix3::from_fn(|i, j| r[(i, j)]), p),
                }
            } else {
                ConstraintKind::PointAtPosition {
                    frame: name.into(),
                    point: Vector3::zeros(),
                    position: p,
                }
            };
            Constraint::new(name, kind)
        })
        .collect()
}

/// Issue 13 §1: constrained dynamics on a floating base against Pinocchio 4.1 — Solo12 on a
/// free-flyer standing on its four feet (point contacts) and Talos with both soles welded to
/// the ground: A (m×nv), Ȧv, and q̈, λ of the KKT and of the projection solve, to 1e-8.
#[test]
fn constrained_dynamics_on_a_floating_base_match_pinocchio() {
    for (urdf, fixture_name, rows) in [
        ("solo12.urdf", "joints/solo12_points.json", 12),
        ("talos_reduced.urdf", "joints/talos_reduced_welds.json", 12),
    ] {
        let fx = fixture(fixture_name);
        let model = floating(urdf);
        assert_eq!(model.nv(), fx["nv"].as_u64().unwrap() as usize, "{urdf}");
        let mut data = Data::new(&model);
        let mut solver = ConstrainedSolver::new(model.nv(), rows);
        let (pq, pv) = permutations(&model, &fx);
        for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
            let what = |x: &str| format!("{urdf} sample {k} {x}");
            let (q, v, tau) = (
                permuted(&vecf(&s["q"]), &pq),
                permuted(&vecf(&s["v"]), &pv),
                permuted(&vecf(&s["tau"]), &pv),
            );
            let a_pin = matf(&s["constraint_jacobian"]);
            let a_want = nalgebra::DMatrix::from_fn(rows, model.nv(), |i, c| a_pin[(i, pv[c])]);
            let qdd_want = permuted(&vecf(&s["qdd"]), &pv);
            let mut set = ConstraintSet::new(&model, held_frames(&fx, s)).unwrap();
            assert_eq!(set.dim(), rows);
            set.evaluate(&model, &mut data, &q, &v).unwrap();
            assert!(set.h().iter().all(|h| h.abs() < 1e-12), "{}", what("h"));
            assert_mat_close(&what("A"), set.jacobian(), &a_want, 1e-10);
            assert_close(&what("Ȧv"), set.adot_qdot(), &vecf(&s["adot_v"]), 1e-9);
            let (b, nle) =
                dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v).unwrap();
            let (b, nle) = (b.clone(), nle.to_vec());
            for method in ["kkt", "projection"] {
                let a = set.jacobian();
                if method == "kkt" {
                    solver
                        .solve_kkt(&b, &nle, a, set.adot_qdot(), &tau)
                        .unwrap();
                } else {
                    solver
                        .solve_projection(&b, &nle, a, set.adot_qdot(), &tau)
                        .unwrap();
                }
                assert_close(&what(&format!("{method} q̈")), solver.qdd(), &qdd_want, 1e-8);
                assert_close(
                    &what(&format!("{method} λ")),
                    solver.lambda(),
                    &vecf(&s["lambda"]),
                    1e-8,
                );
            }
        }
    }
}

/// On a floating base, the constraints that read q as a vector are refused naming the
/// free-flyer; the drift Ȧv of the foot contacts equals the finite difference of A v along
/// the motion on the manifold.
#[test]
fn floating_base_constraints_refuse_q_vector_kinds_and_have_exact_drift() {
    let model = floating("solo12.urdf");
    // q[8] is a leg joint and may be held (issue 13 §3); q[4] is a quaternion entry
    let kind = ConstraintKind::JointValue {
        coordinate: 4,
        value: 0.0,
    };
    let e = ConstraintSet::new(&model, vec![Constraint::new("knee", kind)])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'knee'") && e.contains("free-flyer joint 'root_joint'"),
        "{e}"
    );
    let mut rng = SplitMix64::new(3);
    let q = model.random_configuration(&mut rng);
    let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let mut data = Data::new(&model);
    let feet = ["FL_FOOT", "HR_FOOT"].map(|f| {
        let kind = ConstraintKind::PointAtPosition {
            frame: f.into(),
            point: Vector3::new(0.01, 0.0, -0.02),
            position: Vector3::zeros(),
        };
        Constraint::new(f, kind)
    });
    let weld = Constraint::new(
        "base",
        ConstraintKind::Weld {
            frame_a: "universe".into(),
            frame_b: "base_link".into(),
            offset: Transform::identity(),
        },
    );
    let mut constraints = feet.to_vec();
    constraints.push(weld);
    let mut set = ConstraintSet::new(&model, constraints).unwrap();
    let av = |set: &mut ConstraintSet, data: &mut Data, q: &[f64]| {
        set.evaluate(&model, data, q, &v).unwrap();
        let a = set.jacobian();
        (0..set.dim())
            .map(|i| (0..v.len()).map(|k| a[(i, k)] * v[k]).sum::<f64>())
            .collect::<Vec<f64>>()
    };
    let eps = 1e-6;
    let (p, m) = (
        av(&mut set, &mut data, &step(&model, &q, &v, eps)),
        av(&mut set, &mut data, &step(&model, &q, &v, -eps)),
    );
    let fd: Vec<f64> = p
        .iter()
        .zip(&m)
        .map(|(a, b)| (a - b) / (2.0 * eps))
        .collect();
    set.evaluate_with_adot(&model, &mut data, &q, &v).unwrap();
    assert_close("Ȧv by finite differences", set.adot_qdot(), &fd, 1e-6);
    // and ḣ = A v: h along the motion
    let h = |set: &mut ConstraintSet, data: &mut Data, q: &[f64]| {
        set.evaluate(&model, data, q, &v).unwrap();
        set.h().to_vec()
    };
    let (hp, hm) = (
        h(&mut set, &mut data, &step(&model, &q, &v, eps)),
        h(&mut set, &mut data, &step(&model, &q, &v, -eps)),
    );
    let hd: Vec<f64> = hp
        .iter()
        .zip(&hm)
        .map(|(a, b)| (a - b) / (2.0 * eps))
        .collect();
    let a_v = av(&mut set, &mut data, &q);
    assert_close("ḣ = A v", &a_v, &hd, 1e-6);
}

fn feet_positions(model: &Model, data: &mut Data, q: &[f64]) -> Vec<[f64; 3]> {
    kinematics::forward_kinematics(model, data, q).unwrap();
    ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
        .iter()
        .map(|f| {
            let m = kinematics::frame_placement(model, data, model.frame_id(f).unwrap()).unwrap();
            [m.translation.x, m.translation.y, m.translation.z]
        })
        .collect()
}

/// Issue 13 §1: Solo12 on a free-flyer standing on four holonomic point contacts
/// (`examples/solo12_stand.toml`, Baumgarte, a PD law on the legs by `difference`): over 2 s
/// the feet stay within 1e-6 m of where they are held, the base quaternion stays unit, the
/// contacts carry the weight at the end, and the PD law's Lyapunov function
/// W = T + U + ½ Σ kp e² (e = q_d ⊖ q) never increases (dW/dt = −vᵀ K_d v ≤ 0: the input
/// only dissipates), while the legs rise from the crouch to the stance.
#[test]
fn solo12_stands_on_four_point_contacts() {
    let sc = scenario::load(&repo_path("examples/solo12_stand.toml"), &[]).unwrap();
    let model = &sc.model;
    assert_eq!((model.nq(), model.nv(), sc.constraints.len()), (19, 18, 4));
    let run = simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(run.summary.outcome, SimOutcome::Completed);
    assert!((run.samples.last().unwrap().t - 2.0).abs() < 1e-9);
    let Input::Pd { kp, q: qd, .. } = &sc.input else {
        panic!("a PD input")
    };
    let held = [
        [0.1946, 0.14695, 0.0],
        [0.1946, -0.14695, 0.0],
        [-0.1946, 0.14695, 0.0],
        [-0.1946, -0.14695, 0.0],
    ];
    let mut data = Data::new(model);
    let mut e = vec![0.0; model.nv()];
    let mut last_w = f64::INFINITY;
    let mut drift = 0.0f64;
    for s in &run.samples {
        for (p, want) in feet_positions(model, &mut data, &s.q).iter().zip(&held) {
            for k in 0..3 {
                drift = drift.max((p[k] - want[k]).abs());
            }
        }
        let norm = s.q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            (norm - 1.0).abs() < 1e-12,
            "t = {}: |quaternion| = {norm}",
            s.t
        );
        model.difference(&s.q, qd, &mut e).unwrap();
        let w = s.energy + 0.5 * (0..e.len()).map(|i| kp[i] * e[i] * e[i]).sum::<f64>();
        assert!(
            w <= last_w + 1e-6 * last_w.abs().max(1.0),
            "t = {}: W rose from {last_w} to {w}",
            s.t
        );
        last_w = w;
    }
    assert!(drift < 1e-6, "a foot drifted by {drift:e} m");
    let (first, last) = (&run.samples[0], run.samples.last().unwrap());
    // the legs rose: the knee moved from the crouch to near the target, the base up
    assert!(
        first.q[9] < -1.75 && (last.q[9] + 1.6).abs() < 0.05,
        "knee {} → {}",
        first.q[9],
        last.q[9]
    );
    assert!(
        last.q[2] > first.q[2] + 0.01,
        "base z {} → {}",
        first.q[2],
        last.q[2]
    );
    // at rest at the end, the contacts carry the weight: Σ λ_z = m g
    let weight = model.total_mass() * 9.81;
    let lz: f64 = (0..4).map(|f| last.lambda[3 * f + 2]).sum();
    assert!(
        (lz - weight).abs() < 1e-2 * weight,
        "Σ λz = {lz}, m g = {weight}"
    );
    assert!(last.v.iter().all(|x| x.abs() < 1e-2), "{:?}", last.v);
}

/// Issue 13 §1: IK on a floating base. Solo12's front-left foot placed 5 cm forward and 3 cm
/// up while the three other feet stay where they are (one level), with the base lowered by
/// 2 cm and turned by 0.1 rad below: the solver steps q on SE(3) × R¹² (q* in nq
/// coordinates, the quaternion unit), moves base and legs, and converges; from random
/// restarts (`JointModel::random`) too.
#[test]
fn ik_places_a_quadruped_foot_by_moving_base_and_legs() {
    let model = floating("solo12.urdf");
    let mut q0 = model.neutral();
    let stance = [0.8, -1.6, 0.8, -1.6, -0.8, 1.6, -0.8, 1.6];
    for (k, x) in [8, 9, 11, 12, 14, 15, 17, 18].iter().zip(stance) {
        q0[*k] = x;
    }
    q0[2] = 0.223;
    let mut data = Data::new(&model);
    let feet = feet_positions(&model, &mut data, &q0);
    let names = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"];
    let mut targets = feet.clone();
    targets[0][0] += 0.05;
    targets[0][2] += 0.03;
    let tasks: Vec<Task> = names
        .iter()
        .zip(&targets)
        .map(|(f, t)| {
            let kind = TaskKind::Position {
                frame: model.frame_id(f).unwrap(),
                point: Vector3::zeros(),
                components: vec![0, 1, 2],
            };
            Task::new(*f, kind).with_target(t.to_vec())
        })
        .chain(std::iter::once(
            Task::new(
                "base",
                TaskKind::Joint {
                    coordinates: (0..6).collect(),
                },
            )
            .with_target(vec![0.01, 0.0, 0.2, 0.0, 0.0, 0.1]),
        ))
        .collect();
    let stack = Stack::new(&model, tasks, vec![vec![0, 1, 2, 3], vec![4]]).unwrap();
    for (restarts, start) in [(0, q0.clone()), (20, model.neutral())] {
        let settings = IkSettings {
            restarts,
            seed: 5,
            ..IkSettings::default()
        };
        let mut ik = IkSolver::new(&model, stack.clone(), settings, true).unwrap();
        let report = ik.solve(&start).unwrap();
        assert_eq!(
            report.status,
            IkStatus::Converged,
            "restarts {restarts}: {report:?}"
        );
        let q = ik.q().to_vec();
        assert_eq!(q.len(), 19);
        let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "|quaternion| = {norm}");
        for (p, t) in feet_positions(&model, &mut data, &q).iter().zip(&targets) {
            for k in 0..3 {
                assert!(
                    (p[k] - t[k]).abs() < 1e-5,
                    "restarts {restarts}: {p:?} vs {t:?}"
                );
            }
        }
        if restarts == 0 {
            // the base went down and turned (the posture below the feet) and every leg moved
            assert!(q[2] < 0.223 - 0.01 && q[5] > 0.02, "{q:?}");
            for leg in 0..4 {
                let r = 7 + 3 * leg..10 + 3 * leg;
                let moved = q[r.clone()]
                    .iter()
                    .zip(&q0[r])
                    .any(|(a, b)| (a - b).abs() > 1e-3);
                assert!(moved, "leg {leg}: {q:?}");
            }
        }
    }
}

/// Issue 13 §1: task-space control (`[input] type = "task"`) of a ur5 on a free-flyer: the
/// base's posture task (the joint task on `root_joint`, error by `difference`) turns the
/// base by 0.2 rad and holds it at 0.5 m while the tool reaches its target; the acceleration
/// box of the joint limits is formed per velocity.
#[test]
fn task_space_control_drives_a_floating_base_posture_and_the_tool() {
    let text = std::fs::read_to_string(data_path("joints/floating_arm_task.toml")).unwrap();
    let sc = scenario::build(
        scenario::parse(&text, "t.toml").unwrap(),
        "t.toml",
        None,
        &[],
    )
    .unwrap();
    let run = simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(run.summary.outcome, SimOutcome::Completed);
    let q = &run.samples.last().unwrap().q;
    let model = &sc.model;
    let mut want = vec![0.0; model.nq()];
    configuration_from_posture(
        JointModel::FreeFlyer,
        &[0.0, 0.0, 0.5, 0.0, 0.0, 0.2],
        &mut want[..7],
    );
    assert_close("base", &q[..7], &want[..7], 1e-4);
    let mut data = Data::new(model);
    kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let tool = kinematics::frame_placement(model, &data, model.frame_id("tool0").unwrap()).unwrap();
    assert_close("tool", tool.translation.as_slice(), &[0.3, 0.3, 0.9], 1e-4);
    assert!(
        run.samples
            .iter()
            .all(|s| (s.q[3..7].iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12)
    );
}
