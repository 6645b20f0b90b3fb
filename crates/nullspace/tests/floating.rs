//! Issue 13 §1, floating-base consequences: the joint-posture task on multi-DoF joints by
//! `difference`, holonomic constraints and constrained dynamics on a floating base (against
//! Pinocchio, `tests/data/joints/floating_contacts.json`), the quadruped standing on four
//! point contacts, PD inputs and IK on multi-DoF models.

use crate::common::{assert_close, data_path};
use crate::joints::load;
use nullspace::model::JointModel;
use nullspace::rng::SplitMix64;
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
    let _ = (data_path("joints"), io::load_model);
}
