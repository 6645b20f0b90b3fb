//! The batch functions behind the Python package (`nullspace::batch`), and the reference
//! values the Python tests compare with (`crates/nullspace-py/tests/data/reference.json`,
//! checked here to be the library's current outputs; `NULLSPACE_BLESS=1` rewrites it).

use nalgebra::Matrix6xX;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::{Data, ErrorKind, Model, batch, builtin, dynamics};
use serde_json::{Value, json};

fn panda() -> Model {
    builtin::description("panda")
        .unwrap()
        .description
        .lock("panda_finger_joint1", 0.0)
        .lock("panda_finger_joint2", 0.0)
        .build()
        .unwrap()
}

/// N deterministic rows of `width` in [−1.5, 1.5].
fn states(n: usize, width: usize, seed: f64) -> Vec<f64> {
    (0..n * width)
        .map(|i| 1.5 * ((i as f64 + 1.0) * 0.618_034 + seed).sin())
        .collect()
}

#[test]
fn batch_rows_are_the_single_calls_for_any_thread_count() {
    for model in [panda(), builtin::load("ur5").unwrap()] {
        let (nq, nv, n) = (model.nq(), model.nv(), 700);
        let (q, v, a) = (states(n, nq, 0.1), states(n, nv, 0.2), states(n, nv, 0.3));
        let mut data = Data::new(&model);
        let ee = model
            .frame_id(model.frames().last().unwrap().name.as_str())
            .unwrap();
        for threads in [Some(1), Some(2), None] {
            let mut tau = vec![0.0; n * nv];
            batch::rnea(&model, &q, &v, &a, &mut tau, threads).unwrap();
            let mut qdd = vec![0.0; n * nv];
            batch::aba(&model, &q, &v, &tau, &mut qdd, threads).unwrap();
            let mut b = vec![0.0; n * nv * nv];
            batch::crba(&model, &q, &mut b, threads).unwrap();
            let mut x = vec![0.0; n * 16];
            batch::frame_placements(&model, &q, &[ee], &mut x, threads).unwrap();
            for i in [0, 1, 255, 256, 257, 699] {
                let (qi, vi, ai) = (&q[i * nq..][..nq], &v[i * nv..][..nv], &a[i * nv..][..nv]);
                let t = dynamics::rnea(&model, &mut data, qi, vi, ai)
                    .unwrap()
                    .to_vec();
                assert_eq!(&tau[i * nv..][..nv], t.as_slice(), "rnea row {i}");
                let r = dynamics::aba(&model, &mut data, qi, vi, &t).unwrap();
                assert_eq!(&qdd[i * nv..][..nv], r, "aba row {i}");
                // aba undoes rnea: the accelerations come back
                let back: f64 = r
                    .iter()
                    .zip(ai)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                assert!(back < 1e-8, "aba(rnea(a)) row {i}: {back}");
                let bm = dynamics::crba(&model, &mut data, qi).unwrap();
                assert_eq!(&b[i * nv * nv..][..nv * nv], bm.as_slice(), "crba row {i}");
                kinematics::forward_kinematics(&model, &mut data, qi).unwrap();
                let p = kinematics::frame_placement(&model, &data, ee).unwrap();
                let h = &x[i * 16..][..16];
                assert_eq!(
                    (h[3], h[7], h[11]),
                    (p.translation.x, p.translation.y, p.translation.z)
                );
                assert_eq!((h[1], h[4]), (p.rotation[(0, 1)], p.rotation[(1, 0)]));
                assert_eq!(&h[12..], &[0.0, 0.0, 0.0, 1.0]);
            }
        }
    }
}

#[test]
fn batch_errors_name_the_state_and_keep_their_kind() {
    let model = builtin::load("ur5").unwrap();
    let n = 40;
    let mut q = states(n, 6, 0.0);
    q[17 * 6 + 3] = f64::NAN;
    let (v, a) = (vec![0.0; n * 6], vec![0.0; n * 6]);
    let mut tau = vec![0.0; n * 6];
    let e = batch::rnea(&model, &q, &v, &a, &mut tau, Some(2)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Argument);
    assert_eq!(e.to_string(), "q (state 17)[3] is not finite (NaN)");
    // v with a row too few
    let e = batch::rnea(&model, &states(n, 6, 0.0), &v[6..], &a, &mut tau, None).unwrap_err();
    assert_eq!(
        e.to_string(),
        "v (40 rows of 6): expected length 240, got 234"
    );
    let e = batch::crba(&model, &q[..13], &mut [0.0; 36], None).unwrap_err();
    assert!(e.to_string().starts_with("q (rows of 6): "), "{e}");
    let e = batch::rnea(&model, &q, &v, &a, &mut tau, Some(0)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Argument);
    assert!(e.to_string().starts_with("threads: 0"), "{e}");
    // a frame the model does not have
    let mut x = vec![0.0; n * 16];
    let e = batch::frame_placements(&model, &q, &[nullspace::FrameId(99)], &mut x, None);
    assert_eq!(e.unwrap_err().kind(), ErrorKind::Argument);
    // no states: nothing to do
    batch::rnea(&model, &[], &[], &[], &mut [], None).unwrap();
}

fn matrix_json(m: &nalgebra::DMatrix<f64>) -> Value {
    json!(
        m.row_iter()
            .map(|r| r.iter().copied().collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

fn jacobian_json(j: &Matrix6xX<f64>) -> Value {
    json!(
        j.row_iter()
            .map(|r| r.iter().copied().collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

/// The library's outputs for one state, as the Python tests read them.
fn reference_case(model: &Model, frame: &str, seed: f64) -> Value {
    let (nq, nv) = (model.nq(), model.nv());
    let (q, v, a, tau) = (
        states(1, nq, seed),
        states(1, nv, seed + 1.0),
        states(1, nv, seed + 2.0),
        states(1, nv, seed + 3.0),
    );
    let mut d = Data::new(model);
    let f = model.frame_id(frame).unwrap();
    let mut jac = serde_json::Map::new();
    kinematics::compute_joint_jacobians(model, &mut d, &q).unwrap();
    for (name, r) in [
        ("local", ReferenceFrame::Local),
        ("world", ReferenceFrame::World),
        ("local_world_aligned", ReferenceFrame::LocalWorldAligned),
    ] {
        let mut j = Matrix6xX::zeros(nv);
        kinematics::frame_jacobian(model, &mut d, f, r, &mut j).unwrap();
        jac.insert(name.into(), jacobian_json(&j));
    }
    kinematics::forward_kinematics(model, &mut d, &q).unwrap();
    let p = kinematics::frame_placement(model, &d, f).unwrap();
    let com = kinematics::center_of_mass(model, &d).unwrap();
    kinematics::compute_velocities_and_drift(model, &mut d, &q, &v).unwrap();
    let (acc, alpha) = kinematics::frame_drift(model, &d, f).unwrap();
    json!({
        "frame": frame, "q": q, "v": v, "a": a, "tau": tau,
        "rnea": dynamics::rnea(model, &mut d, &q, &v, &a).unwrap(),
        "nle": dynamics::nonlinear_effects(model, &mut d, &q, &v).unwrap(),
        "gravity": dynamics::gravity_torque(model, &mut d, &q).unwrap(),
        "aba": dynamics::aba(model, &mut d, &q, &v, &tau).unwrap(),
        "crba": matrix_json(dynamics::crba(model, &mut d, &q).unwrap()),
        "minverse": matrix_json(dynamics::minverse(model, &mut d, &q).unwrap()),
        "coriolis_matrix": matrix_json(dynamics::coriolis_matrix(model, &mut d, &q, &v).unwrap()),
        "kinetic_energy": dynamics::kinetic_energy(model, &mut d, &q, &v).unwrap(),
        "potential_energy": dynamics::potential_energy(model, &mut d, &q).unwrap(),
        "frame_jacobian": jac,
        "translation": p.translation.as_slice(),
        "rotation": matrix_json(&nalgebra::DMatrix::from_column_slice(3, 3, p.rotation.as_slice())),
        "frame_drift": [acc.x, acc.y, acc.z, alpha.x, alpha.y, alpha.z],
        "center_of_mass": com.as_slice(),
    })
}

#[test]
fn the_python_reference_values_are_the_library_outputs() {
    let cases = json!({
        "panda": [reference_case(&panda(), "panda_hand", 0.0), reference_case(&panda(), "panda_link5", 0.7)],
        "ur5": [reference_case(&builtin::load("ur5").unwrap(), "tool0", 0.0), reference_case(&builtin::load("ur5").unwrap(), "forearm_link", 0.7)],
    });
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../nullspace-py/tests/data/reference.json"
    );
    if std::env::var_os("NULLSPACE_BLESS").is_some() {
        std::fs::write(path, serde_json::to_string_pretty(&cases).unwrap() + "\n").unwrap();
    }
    let stored: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(
        stored, cases,
        "rerun with NULLSPACE_BLESS=1 to rewrite {path}"
    );
}
