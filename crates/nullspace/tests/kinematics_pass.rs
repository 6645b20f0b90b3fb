//! The forward-kinematics pass after its speed-up (inline sin/cos, the joint origins' exact
//! zeros skipped, the joint Jacobian columns in the same pass, the frame Jacobian's zeroing
//! off the chain) against a plain reference written here: the standard library's sin and
//! cos, full 3×3 products, `world_from_b = world_from_parent · parent_from_joint · M_J(θ)`
//! (Featherstone 2008, §4.1) and the WORLD columns `[R s_lin + p × R s_ang; R s_ang]` of each
//! joint's motion subspace. Within 1e-14 on random states (fixed seeds) of every shipped
//! model, the example URDFs, the same on a free-flyer root, and random trees whose origins
//! turn about one coordinate axis (or not at all) and move along some axes only.

use crate::common::{random_tree, repo_path};
use nalgebra::{Matrix6xX, Rotation3, Unit, Vector3};
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::model::FrameId;
use nullspace::model::description::{
    FrameDescription, JointDescription, JointType, LinkDescription, ModelDescription,
};
use nullspace::rng::SplitMix64;
use nullspace::spatial::Transform;
use nullspace::{Data, Model, builtin, io};

const TOL: f64 = 1e-14;

/// Placements and WORLD joint Jacobian (θ̇ columns) from θ, with std's sin/cos.
fn reference(model: &Model, theta: &[f64]) -> (Vec<Transform>, Matrix6xX<f64>) {
    let mut world = vec![Transform::identity(); model.joints().len() + 1];
    let nv: usize = model.joints().iter().map(|j| j.model.nv()).sum();
    let mut jac = Matrix6xX::zeros(nv);
    for (i, j) in model.joints().iter().enumerate() {
        let q = &theta[j.idx_q..j.idx_q + j.model.nq()];
        let motion = match j.kind {
            JointType::Revolute | JointType::Continuous => {
                let r = Rotation3::from_axis_angle(&Unit::new_normalize(j.axis), q[0]);
                Transform::new(*r.matrix(), Vector3::zeros())
            }
            JointType::Prismatic => Transform::new(nalgebra::Matrix3::identity(), j.axis * q[0]),
            _ => j.model.placement(q),
        };
        let m = world[j.parent] * j.parent_from_joint * motion;
        for k in 0..j.model.nv() {
            let s = j.model.motion_subspace(k);
            let ang = m.rotation * Vector3::new(s[3], s[4], s[5]);
            let lin = m.rotation * Vector3::new(s[0], s[1], s[2]) + m.translation.cross(&ang);
            let mut col = jac.column_mut(j.idx_v + k);
            col.fixed_rows_mut::<3>(0).copy_from(&lin);
            col.fixed_rows_mut::<3>(3).copy_from(&ang);
        }
        world[i + 1] = m;
    }
    (world, jac)
}

fn max_diff(a: &Transform, b: &Transform) -> f64 {
    (a.rotation - b.rotation)
        .amax()
        .max((a.translation - b.translation).amax())
}

/// FK, the joint Jacobians and every frame's Jacobian in the three conventions against the
/// reference, on `n` random configurations.
fn check(name: &str, model: &Model, n: usize, seed: u64) {
    let mut rng = SplitMix64::new(seed);
    let mut data = Data::new(model);
    let mut theta = vec![0.0; model.joints().iter().map(|j| j.model.nq()).sum()];
    let identity = model.coordinates().is_identity();
    for _ in 0..n {
        let q = model.random_configuration(&mut rng);
        model.joint_positions(&q, &mut theta).unwrap();
        let (world, jac) = reference(model, &theta);
        kinematics::forward_kinematics(model, &mut data, &q).unwrap();
        for (b, (got, want)) in data.body_placements().iter().zip(&world).enumerate() {
            let d = max_diff(got, want);
            assert!(d <= TOL, "{name}: body {b} placement off by {d:e}");
        }
        kinematics::compute_joint_jacobians(model, &mut data, &q).unwrap();
        for (got, want) in data.body_placements().iter().zip(&world) {
            assert!(
                max_diff(got, want) <= TOL,
                "{name}: placements of the Jacobian pass"
            );
        }
        if !identity {
            continue; // J_q = J_θ T: the frame Jacobians below compare θ̇ columns
        }
        for (f, frame) in model.frames().iter().enumerate() {
            let placement = world[frame.body] * frame.body_from_frame;
            let p = placement.translation;
            let rt = placement.rotation.transpose();
            let mut want = Matrix6xX::zeros(model.nv());
            let mut b = frame.body;
            while b != 0 {
                let j = &model.joints()[b - 1];
                for c in j.idx_v..j.idx_v + j.model.nv() {
                    want.set_column(c, &jac.column(c));
                }
                b = j.parent;
            }
            let mut got = Matrix6xX::from_element(model.nv(), f64::NAN);
            for rf in [
                ReferenceFrame::World,
                ReferenceFrame::LocalWorldAligned,
                ReferenceFrame::Local,
            ] {
                kinematics::frame_jacobian(model, &mut data, FrameId(f), rf, &mut got).unwrap();
                let mut w = want.clone();
                if rf != ReferenceFrame::World {
                    for mut col in w.column_iter_mut() {
                        let ang = Vector3::new(col[3], col[4], col[5]);
                        let mut lin = Vector3::new(col[0], col[1], col[2]) - p.cross(&ang);
                        let mut ang = ang;
                        if rf == ReferenceFrame::Local {
                            lin = rt * lin;
                            ang = rt * ang;
                        }
                        col.fixed_rows_mut::<3>(0).copy_from(&lin);
                        col.fixed_rows_mut::<3>(3).copy_from(&ang);
                    }
                }
                let d = (&got - &w).amax();
                assert!(
                    d <= TOL,
                    "{name}: frame {} {rf:?} Jacobian off by {d:e}",
                    frame.name
                );
            }
        }
    }
}

/// A chain-and-branch tree whose origins are what URDF files hold: no rotation, a rotation
/// about one coordinate axis (of any angle, π/2 among them), or a general one; offsets along
/// no axis, one, two or three; revolute and prismatic joints on coordinate and general axes,
/// and (with `multi`) a spherical joint in the middle.
fn sparse_tree(n: usize, seed: u64, multi: bool) -> ModelDescription {
    let mut rng = SplitMix64::new(seed);
    let mut d =
        ModelDescription::new(format!("sparse_tree_{n}_{seed}")).link(LinkDescription::new("base"));
    for i in 1..=n {
        let parent = match rng.below(4) {
            0 if i > 2 => format!("l{}", 1 + rng.below(i - 1)),
            _ if i == 1 => "base".to_string(),
            _ => format!("l{}", i - 1),
        };
        let mut rpy = [0.0; 3];
        match rng.below(4) {
            0 => {}
            1 => rpy[rng.below(3)] = std::f64::consts::FRAC_PI_2 * [1.0, -1.0][rng.below(2)],
            2 => rpy[rng.below(3)] = rng.uniform(-3.0, 3.0),
            _ => {
                rpy = [
                    rng.uniform(-3.0, 3.0),
                    rng.uniform(-1.5, 1.5),
                    rng.uniform(-3.0, 3.0),
                ]
            }
        }
        let mut xyz = [0.0; 3];
        for x in &mut xyz {
            if rng.below(2) == 0 {
                *x = rng.uniform(-0.5, 0.5);
            }
        }
        let kind = if multi && i == n / 2 {
            JointType::Spherical
        } else {
            [
                JointType::Revolute,
                JointType::Continuous,
                JointType::Prismatic,
            ][rng.below(3)]
        };
        let mut j =
            JointDescription::new(format!("j{i}"), kind, parent, format!("l{i}")).origin(xyz, rpy);
        if kind != JointType::Spherical {
            let mut a = [0.0; 3];
            if rng.below(3) == 0 {
                a = [
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                ];
            } else {
                a[rng.below(3)] = [1.0, -1.0][rng.below(2)];
            }
            j = j.axis(a);
        }
        if kind == JointType::Revolute {
            j = j.position_limits(-3.0, 3.0);
        }
        d = d
            .joint(j)
            .link(LinkDescription::new(format!("l{i}")).inertial(
                1.0,
                [0.0; 3],
                [0.1, 0.0, 0.0, 0.1, 0.0, 0.1],
            ))
            .frame(FrameDescription::new(
                format!("f{i}"),
                format!("l{i}"),
                [0.1, 0.0, -0.05],
            ));
    }
    d
}

#[test]
fn shipped_models_match_the_reference() {
    for (k, name) in builtin::NAMES.iter().enumerate() {
        let d = builtin::description(name).unwrap().description;
        check(name, &d.build().unwrap(), 20, 11 + k as u64);
        if d.clone().build().unwrap().is_euclidean() {
            check(
                &format!("{name} (free-flyer)"),
                &d.floating_root().build().unwrap(),
                10,
                3,
            );
        }
    }
    for urdf in [
        "panda.urdf",
        "ur5_robot.urdf",
        "solo12.urdf",
        "planar3r.urdf",
    ] {
        let d = io::load_description(&repo_path(&format!("examples/urdf/{urdf}")))
            .unwrap()
            .description;
        let model = d.build().unwrap();
        check(urdf, &model, 20, 5);
        if model.joints().first().is_some_and(|j| j.model.nv() == 1) {
            check(
                &format!("{urdf} (free-flyer)"),
                &d.floating_root().build().unwrap(),
                10,
                6,
            );
        }
    }
}

#[test]
fn random_trees_match_the_reference() {
    for seed in 0..12 {
        let multi = seed % 3 == 2;
        let d = sparse_tree(9, 100 + seed, multi);
        check(&format!("sparse tree {seed}"), &d.build().unwrap(), 8, seed);
        if seed % 2 == 0 {
            check(
                &format!("sparse tree {seed} (free-flyer)"),
                &d.floating_root().build().unwrap(),
                4,
                seed,
            );
        }
        let d = random_tree(8, 200 + seed);
        check(&format!("random tree {seed}"), &d.build().unwrap(), 8, seed);
    }
}
