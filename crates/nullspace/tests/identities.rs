//! Identities on random models with fixed seeds: Jacobians and J̇q̇ against central finite
//! differences of forward kinematics, generalized against joint coordinates, locking
//! against the full model.

use crate::common::*;
use nalgebra::{DMatrix, Matrix6xX, Vector3};
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::model::description::CoordinatesDescription;
use nullspace::rng::SplitMix64;
use nullspace::spatial::log_rotation;
use nullspace::{Data, FrameId, Model, builtin, io};

fn models() -> Vec<Model> {
    let mut out = vec![
        random_tree(10, 1).build().unwrap(),
        random_tree(10, 2).build().unwrap(),
        random_tree(3, 3).build().unwrap(),
        random_tree(1, 4).build().unwrap(),
        builtin::load("planar3r-absolute").unwrap(),
        builtin::load("rp-line").unwrap(),
        io::load_model(&repo_path("examples/urdf/ur5_robot.urdf")).unwrap(),
        // panda with its mimic finger: 8 coordinates, 9 joints
        io::load_model(&repo_path("examples/urdf/panda.urdf")).unwrap(),
    ];
    let mut custom = random_tree(6, 5);
    // a non-trivial custom map θ = T q + θ0 (6 joints, 4 generalized coordinates)
    custom.coordinates = Some(CoordinatesDescription::Map(
        nullspace::model::description::CoordinateMapDescription {
            names: (0..4).map(|i| format!("g{i}")).collect(),
            matrix: vec![
                vec![1.0, 0.0, 0.0, 0.0],
                vec![0.5, 1.0, 0.0, 0.0],
                vec![0.0, -1.0, 2.0, 0.0],
                vec![0.0, 0.0, 0.0, 1.0],
                vec![0.3, 0.0, 0.0, -0.7],
                vec![0.0, 0.0, 1.0, 1.0],
            ],
            offset: Some(vec![0.1, -0.2, 0.3, 0.0, 0.05, -0.4]),
        },
    ));
    out.push(custom.build().unwrap());
    out
}

fn placements(model: &Model, data: &mut Data, q: &[f64]) -> Vec<nullspace::spatial::Transform> {
    kinematics::forward_kinematics(model, data, q).unwrap();
    kinematics::update_frame_placements(model, data).unwrap();
    data.frame_placements().to_vec()
}

fn frame_jac(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    f: FrameId,
    rf: ReferenceFrame,
) -> DMatrix<f64> {
    kinematics::compute_joint_jacobians(model, data, q).unwrap();
    let mut j = Matrix6xX::zeros(model.nv());
    kinematics::frame_jacobian(model, data, f, rf, &mut j).unwrap();
    DMatrix::from_column_slice(6, model.nv(), j.as_slice())
}

/// Central differences of the frame pose: column i = (ṗ; ω) for q̇ = e_i, world axes.
fn fd_jacobian_lwa(model: &Model, data: &mut Data, q: &[f64], f: FrameId) -> DMatrix<f64> {
    let h = 1e-6;
    let mut out = DMatrix::zeros(6, model.nv());
    for i in 0..model.nv() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[i] += h;
        qm[i] -= h;
        let (p, m) = (
            placements(model, data, &qp)[f.0],
            placements(model, data, &qm)[f.0],
        );
        let dp = (p.translation - m.translation) / (2.0 * h);
        let w = log_rotation(&(p.rotation * m.rotation.transpose())) / (2.0 * h);
        for r in 0..3 {
            out[(r, i)] = dp[r];
            out[(r + 3, i)] = w[r];
        }
    }
    out
}

#[test]
fn jacobians_match_finite_differences() {
    let mut rng = SplitMix64::new(42);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..5 {
            let q = model.random_configuration(&mut rng);
            let pl = placements(&model, &mut data, &q);
            for (fi, _) in model.frames().iter().enumerate() {
                let f = FrameId(fi);
                let what = format!("{} frame {}", model.name(), model.frames()[fi].name);
                let lwa = frame_jac(&model, &mut data, &q, f, ReferenceFrame::LocalWorldAligned);
                assert_mat_close(
                    &format!("{what} LWA vs FD"),
                    &lwa,
                    &fd_jacobian_lwa(&model, &mut data, &q, f),
                    1e-7,
                );
                // WORLD: linear rows = ṗ + p × ω; LOCAL: both blocks rotated into the frame
                let (p, r) = (pl[fi].translation, pl[fi].rotation);
                let world = frame_jac(&model, &mut data, &q, f, ReferenceFrame::World);
                let local = frame_jac(&model, &mut data, &q, f, ReferenceFrame::Local);
                for c in 0..model.nv() {
                    let lin = Vector3::new(lwa[(0, c)], lwa[(1, c)], lwa[(2, c)]);
                    let ang = Vector3::new(lwa[(3, c)], lwa[(4, c)], lwa[(5, c)]);
                    let w_lin = lin + p.cross(&ang);
                    let (l_lin, l_ang) = (r.transpose() * lin, r.transpose() * ang);
                    for k in 0..3 {
                        assert!(
                            (world[(k, c)] - w_lin[k]).abs() < 1e-12,
                            "{what}: WORLD column {c}"
                        );
                        assert!(
                            (world[(k + 3, c)] - ang[k]).abs() < 1e-12,
                            "{what}: WORLD column {c}"
                        );
                        assert!(
                            (local[(k, c)] - l_lin[k]).abs() < 1e-12,
                            "{what}: LOCAL column {c}"
                        );
                        assert!(
                            (local[(k + 3, c)] - l_ang[k]).abs() < 1e-12,
                            "{what}: LOCAL column {c}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn point_jacobian_matches_finite_differences() {
    let mut rng = SplitMix64::new(7);
    for model in models() {
        let mut data = Data::new(&model);
        let q = model.random_configuration(&mut rng);
        let point = Vector3::new(0.3, -0.2, 0.15);
        let f = FrameId(model.frames().len() - 1);
        kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
        let mut j = Matrix6xX::zeros(model.nv());
        kinematics::point_jacobian(
            &model,
            &mut data,
            f,
            &point,
            ReferenceFrame::LocalWorldAligned,
            &mut j,
        )
        .unwrap();
        let h = 1e-6;
        for i in 0..model.nv() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let pp = placements(&model, &mut data, &qp)[f.0].transform_point(&point);
            let pm = placements(&model, &mut data, &qm)[f.0].transform_point(&point);
            let d = (pp - pm) / (2.0 * h);
            for k in 0..3 {
                assert!(
                    (j[(k, i)] - d[k]).abs() < 1e-7,
                    "{}: point Jacobian column {i}",
                    model.name()
                );
            }
        }
    }
}

/// J̇q̇ at q̈ = 0 equals d/dt (J(q) q̇) along q(t) = q + t q̇.
#[test]
fn drift_matches_finite_differences() {
    let mut rng = SplitMix64::new(43);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..5 {
            let q = model.random_configuration(&mut rng);
            let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.5, 1.5)).collect();
            let h = 1e-6;
            let along = |s: f64| -> Vec<f64> { q.iter().zip(&v).map(|(a, b)| a + s * b).collect() };
            for fi in 0..model.frames().len() {
                let f = FrameId(fi);
                let jp = frame_jac(
                    &model,
                    &mut data,
                    &along(h),
                    f,
                    ReferenceFrame::LocalWorldAligned,
                );
                let jm = frame_jac(
                    &model,
                    &mut data,
                    &along(-h),
                    f,
                    ReferenceFrame::LocalWorldAligned,
                );
                let vv = nalgebra::DVector::from_column_slice(&v);
                let fd = (jp * &vv - jm * &vv) / (2.0 * h);
                kinematics::compute_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
                let (lin, ang) = kinematics::frame_drift(&model, &data, f).unwrap();
                let got = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
                assert_close(
                    &format!("{} frame {} drift", model.name(), model.frames()[fi].name),
                    &got,
                    fd.as_slice(),
                    2e-6,
                );
                // and the frame velocity is J q̇
                let j = frame_jac(&model, &mut data, &q, f, ReferenceFrame::LocalWorldAligned);
                kinematics::compute_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
                let (pv, w) = kinematics::frame_velocity(&model, &data, f).unwrap();
                let jv = j * &vv;
                assert_close(
                    "frame velocity",
                    &[pv.x, pv.y, pv.z, w.x, w.y, w.z],
                    jv.as_slice(),
                    1e-12,
                );
            }
        }
    }
}

/// Absolute and relative link angles describe the same robot: FK(q) = FK(θ = T q) and
/// J_q = J_θ T.
#[test]
fn absolute_and_relative_coordinates_agree() {
    let absolute = builtin::load("planar3r-absolute").unwrap();
    let mut d = builtin::description("planar3r-absolute").unwrap();
    d.description.coordinates = Some(CoordinatesDescription::joint());
    let relative = d.build().unwrap();
    let t = absolute.coordinates().matrix.clone();
    assert_eq!(
        t,
        DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0, 1.0])
    );
    let (mut da, mut dr) = (Data::new(&absolute), Data::new(&relative));
    let mut rng = SplitMix64::new(9);
    for _ in 0..20 {
        let q: Vec<f64> = (0..3).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let theta: Vec<f64> = (&t * nalgebra::DVector::from_column_slice(&q))
            .iter()
            .copied()
            .collect();
        let (pa, pr) = (
            placements(&absolute, &mut da, &q),
            placements(&relative, &mut dr, &theta),
        );
        for (a, r) in pa.iter().zip(&pr) {
            assert!(
                (a.translation - r.translation).amax() < 1e-12
                    && (a.rotation - r.rotation).amax() < 1e-12
            );
        }
        for f in 0..absolute.frames().len() {
            let ja = frame_jac(
                &absolute,
                &mut da,
                &q,
                FrameId(f),
                ReferenceFrame::LocalWorldAligned,
            );
            let jr = frame_jac(
                &relative,
                &mut dr,
                &theta,
                FrameId(f),
                ReferenceFrame::LocalWorldAligned,
            );
            assert_mat_close("J_q = J_theta T", &ja, &(jr * &t), 1e-12);
        }
    }
}

/// A locked joint behaves as the full model with that joint held at its value.
#[test]
fn locking_equals_holding_the_joint() {
    let full = io::load_model(&repo_path("examples/urdf/ur5_robot.urdf")).unwrap();
    let mut d = io::load_description(&repo_path("examples/urdf/ur5_robot.urdf")).unwrap();
    d.description = d
        .description
        .clone()
        .lock("elbow_joint", 0.7)
        .lock("wrist_2_joint", -1.1);
    let reduced = d.build().unwrap();
    assert_eq!(reduced.nq(), full.nq() - 2);
    let keep: Vec<usize> = full
        .coordinate_names()
        .iter()
        .enumerate()
        .filter(|(_, n)| *n != "elbow_joint" && *n != "wrist_2_joint")
        .map(|(i, _)| i)
        .collect();
    let (mut df, mut dr) = (Data::new(&full), Data::new(&reduced));
    let mut rng = SplitMix64::new(11);
    for _ in 0..10 {
        let qr = reduced.random_configuration(&mut rng);
        let mut qf = vec![0.0; full.nq()];
        qf[full.joint_index("elbow_joint").unwrap()] = 0.7;
        qf[full.joint_index("wrist_2_joint").unwrap()] = -1.1;
        for (k, &i) in keep.iter().enumerate() {
            qf[i] = qr[k];
        }
        let tool = full.frame_id("tool0").unwrap();
        let tool_r = reduced.frame_id("tool0").unwrap();
        let (pf, pr) = (
            placements(&full, &mut df, &qf)[tool.0],
            placements(&reduced, &mut dr, &qr)[tool_r.0],
        );
        assert!(
            (pf.translation - pr.translation).amax() < 1e-12
                && (pf.rotation - pr.rotation).amax() < 1e-12
        );
        let jf = frame_jac(&full, &mut df, &qf, tool, ReferenceFrame::LocalWorldAligned);
        let jr = frame_jac(
            &reduced,
            &mut dr,
            &qr,
            tool_r,
            ReferenceFrame::LocalWorldAligned,
        );
        assert_mat_close("locked Jacobian", &jr, &jf.select_columns(&keep), 1e-12);
    }
}

/// The panda's second finger mimics the first: it is not in q, and it moves with it.
#[test]
fn mimic_joint_follows_its_leader() {
    let model = io::load_model(&repo_path("examples/urdf/panda.urdf")).unwrap();
    assert_eq!(model.nq(), 8);
    assert_eq!(model.n_joints(), 9);
    assert!(
        !model
            .coordinate_names()
            .iter()
            .any(|n| n == "panda_finger_joint2")
    );
    let mut data = Data::new(&model);
    let mut q = vec![0.0; 8];
    q[7] = 0.03;
    let pl = placements(&model, &mut data, &q);
    let left = pl[model.frame_id("panda_leftfinger").unwrap().0].translation;
    let right = pl[model.frame_id("panda_rightfinger").unwrap().0].translation;
    assert!(
        ((left - right).norm() - 0.06).abs() < 1e-12,
        "fingers 2 × 0.03 m apart"
    );
    // locking the follower locks the leader as well
    let mut d = io::load_description(&repo_path("examples/urdf/panda.urdf")).unwrap();
    d.description = d.description.clone().lock("panda_finger_joint2", 0.01);
    let locked = d.build().unwrap();
    assert_eq!(locked.nq(), 7);
    assert!(locked.notes().iter().any(|n| n.contains("mimic leader")));
}

/// J̇ of a point against central differences of J along q + s q̇, and J̇ q̇ = the drift.
#[test]
fn jacobian_time_variation_matches_finite_differences() {
    let mut rng = SplitMix64::new(44);
    for model in models() {
        let mut data = Data::new(&model);
        let q = model.random_configuration(&mut rng);
        let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.5, 1.5)).collect();
        let point = Vector3::new(0.1, -0.2, 0.3);
        let h = 1e-6;
        let along = |s: f64| -> Vec<f64> { q.iter().zip(&v).map(|(a, b)| a + s * b).collect() };
        for fi in 0..model.frames().len() {
            let f = FrameId(fi);
            let mut jp = Matrix6xX::zeros(model.nv());
            let mut jm = Matrix6xX::zeros(model.nv());
            kinematics::compute_joint_jacobians(&model, &mut data, &along(h)).unwrap();
            kinematics::point_jacobian(
                &model,
                &mut data,
                f,
                &point,
                ReferenceFrame::LocalWorldAligned,
                &mut jp,
            )
            .unwrap();
            kinematics::compute_joint_jacobians(&model, &mut data, &along(-h)).unwrap();
            kinematics::point_jacobian(
                &model,
                &mut data,
                f,
                &point,
                ReferenceFrame::LocalWorldAligned,
                &mut jm,
            )
            .unwrap();
            let fd = (jp - jm) / (2.0 * h);
            kinematics::compute_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
            let mut jd = Matrix6xX::zeros(model.nv());
            kinematics::point_jacobian_time_variation(&model, &mut data, f, &point, &mut jd)
                .unwrap();
            let fdm = DMatrix::from_column_slice(6, model.nv(), fd.as_slice());
            let jdm = DMatrix::from_column_slice(6, model.nv(), jd.as_slice());
            assert_mat_close(
                &format!("{} J̇ of frame {}", model.name(), model.frames()[fi].name),
                &jdm,
                &fdm,
                2e-6,
            );
            // J̇ q̇ of the frame origin is the drift
            kinematics::point_jacobian_time_variation(
                &model,
                &mut data,
                f,
                &Vector3::zeros(),
                &mut jd,
            )
            .unwrap();
            let jdv = DMatrix::from_column_slice(6, model.nv(), jd.as_slice())
                * nalgebra::DVector::from_column_slice(&v);
            let (lin, ang) = kinematics::frame_drift(&model, &data, f).unwrap();
            assert_close(
                "J̇ q̇ = drift",
                jdv.as_slice(),
                &[lin.x, lin.y, lin.z, ang.x, ang.y, ang.z],
                1e-12,
            );
        }
    }
}
