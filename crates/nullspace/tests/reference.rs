//! Kinematics against the reference fixtures (tests/data/README.md): Pinocchio 4.1.0 on the
//! panda, ur5 and planar3r URDFs, and the exam's exercise 1 in 60-digit arithmetic.

use crate::common::*;
use nalgebra::{DMatrix, Matrix6xX};
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::model::description::CoordinatesDescription;
use nullspace::{Data, Model, builtin, io};

const TOL: f64 = 1e-12;

fn jac(model: &Model, data: &mut Data, frame: &str, rf: ReferenceFrame) -> DMatrix<f64> {
    let id = model.frame_id(frame).unwrap();
    let mut j = Matrix6xX::zeros(model.nv());
    kinematics::frame_jacobian(model, data, id, rf, &mut j).unwrap();
    DMatrix::from_column_slice(6, model.nv(), j.as_slice())
}

fn check_urdf_cases(file: &str) {
    let fx = fixture(file);
    for entry in fx["models"].as_array().unwrap() {
        let name = entry["name"].as_str().unwrap();
        let model = model_for(entry);
        let order: Vec<String> = entry["joint_order"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect();
        assert_eq!(
            model.coordinate_names(),
            order.as_slice(),
            "{name}: joint order"
        );
        assert!(
            (model.total_mass() - entry["total_mass"].as_f64().unwrap()).abs() < 1e-9,
            "{name}: total mass {}",
            model.total_mass()
        );
        let mut data = Data::new(&model);
        for case in entry["cases"].as_array().unwrap() {
            let id = format!("{name}/{}", case["id"]);
            let q = vecf(&case["q"]);
            let v = vecf(&case["v"]);
            kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
            for fb in case["frames"].as_array().unwrap() {
                let frame = fb["frame"].as_str().unwrap();
                let what = |s: &str| format!("{id} {frame} {s}");
                let fid = model.frame_id(frame).unwrap();
                let m = kinematics::frame_placement(&model, &data, fid).unwrap();
                assert_close(
                    &what("translation"),
                    m.translation.as_slice(),
                    &vecf(&fb["oMf"]["translation"]),
                    TOL,
                );
                let r = matf(&fb["oMf"]["rotation"]);
                assert_mat_close(
                    &what("rotation"),
                    &DMatrix::from_column_slice(3, 3, m.rotation.as_slice()),
                    &r,
                    TOL,
                );
                assert_mat_close(
                    &what("J lwa"),
                    &jac(&model, &mut data, frame, ReferenceFrame::LocalWorldAligned),
                    &matf(&fb["J_local_world_aligned"]),
                    TOL,
                );
                assert_mat_close(
                    &what("J world"),
                    &jac(&model, &mut data, frame, ReferenceFrame::World),
                    &matf(&fb["J_world"]),
                    TOL,
                );
                assert_mat_close(
                    &what("J local"),
                    &jac(&model, &mut data, frame, ReferenceFrame::Local),
                    &matf(&fb["J_local"]),
                    TOL,
                );
            }
            kinematics::compute_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
            for fb in case["frames"].as_array().unwrap() {
                let frame = fb["frame"].as_str().unwrap();
                let fid = model.frame_id(frame).unwrap();
                let (lin, ang) = kinematics::frame_drift(&model, &data, fid).unwrap();
                assert_close(
                    &format!("{id} {frame} drift linear"),
                    lin.as_slice(),
                    &vecf(&fb["acc_drift_lwa_linear"]),
                    TOL,
                );
                assert_close(
                    &format!("{id} {frame} drift angular"),
                    ang.as_slice(),
                    &vecf(&fb["acc_drift_lwa_angular"]),
                    TOL,
                );
            }
        }
    }
}

#[test]
fn panda_matches_pinocchio() {
    check_urdf_cases("urdf_cases_panda.json");
}

#[test]
fn ur5_matches_pinocchio() {
    check_urdf_cases("urdf_cases_ur5.json");
}

#[test]
fn planar3r_matches_pinocchio() {
    check_urdf_cases("urdf_cases_planar3r.json");
}

/// The planar3r URDF (relative angles) through the absolute map reproduces the exam's J1, J2.
#[test]
fn planar3r_urdf_seed_relation() {
    let fx = fixture("urdf_cases_planar3r.json");
    let entry = &fx["models"][0];
    let mut loaded = io::load_description(&repo_path("examples/urdf/planar3r.urdf")).unwrap();
    loaded.description.coordinates = Some(CoordinatesDescription::absolute());
    let model = loaded.build().unwrap();
    let mut data = Data::new(&model);
    for case in entry["cases"].as_array().unwrap() {
        let rel = &case["seed_relation"];
        let q = vecf(&rel["q_absolute"]);
        kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
        let j = jac(
            &model,
            &mut data,
            "ee_link",
            ReferenceFrame::LocalWorldAligned,
        );
        assert_mat_close(
            "J1",
            &j.rows(0, 2).into_owned(),
            &matf(&rel["J1_seed"]),
            TOL,
        );
        let j = jac(
            &model,
            &mut data,
            "point_a",
            ReferenceFrame::LocalWorldAligned,
        );
        assert_mat_close(
            "J2",
            &j.rows(1, 1).into_owned(),
            &matf(&rel["J2_seed"]),
            TOL,
        );
    }
}

/// The exam's exercise 1: positions and the Jacobians J1, J2 in absolute angles, and in
/// relative angles through `--coordinates joint`, on all 67 configurations.
#[test]
fn exam_3r_jacobians_absolute_and_relative() {
    let fx = fixture("seed_ex1_planar3r.json");
    let absolute = builtin::load("planar3r-absolute").unwrap();
    let mut rel_desc = builtin::description("planar3r-absolute").unwrap();
    rel_desc.description.coordinates = Some(CoordinatesDescription::joint());
    let relative = rel_desc.build().unwrap();
    let mut da = Data::new(&absolute);
    let mut dr = Data::new(&relative);
    let cases = fx["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 67);
    for case in cases {
        let id = case["id"].as_str().unwrap();
        let q = vecf(&case["q"]);
        kinematics::compute_joint_jacobians(&absolute, &mut da, &q).unwrap();
        kinematics::update_frame_placements(&absolute, &mut da).unwrap();
        let p = da.frame_placements()[absolute.frame_id("ee").unwrap().0].translation;
        assert_close(&format!("{id} p"), &[p.x, p.y], &vecf(&case["p"]), TOL);
        let ya = da.frame_placements()[absolute.frame_id("point_a").unwrap().0]
            .translation
            .y;
        assert_close(
            &format!("{id} y_a"),
            &[ya],
            &[case["y_a"].as_f64().unwrap()],
            TOL,
        );
        let j1 = jac(&absolute, &mut da, "ee", ReferenceFrame::LocalWorldAligned)
            .rows(0, 2)
            .into_owned();
        assert_mat_close(&format!("{id} J1"), &j1, &matf(&case["J1"]), TOL);
        let j2 = jac(
            &absolute,
            &mut da,
            "point_a",
            ReferenceFrame::LocalWorldAligned,
        )
        .rows(1, 1)
        .into_owned();
        assert_mat_close(&format!("{id} J2"), &j2, &matf(&case["J2"]), TOL);

        let rel = &case["relative_angles"];
        let theta = vecf(&rel["theta"]);
        kinematics::compute_joint_jacobians(&relative, &mut dr, &theta).unwrap();
        let j1t = jac(&relative, &mut dr, "ee", ReferenceFrame::LocalWorldAligned)
            .rows(0, 2)
            .into_owned();
        assert_mat_close(
            &format!("{id} J1_theta"),
            &j1t,
            &matf(&rel["J1_theta"]),
            TOL,
        );
        let j2t = jac(
            &relative,
            &mut dr,
            "point_a",
            ReferenceFrame::LocalWorldAligned,
        )
        .rows(1, 1)
        .into_owned();
        assert_mat_close(
            &format!("{id} J2_theta"),
            &j2t,
            &matf(&rel["J2_theta"]),
            TOL,
        );
    }
}
