//! Issue 13 §1: joints as types. The spherical joint against Pinocchio fixtures
//! (`tests/data/joints/*.json`, made by `scripts/joints-oracle.py`), the identities of the
//! equation of motion and of the configuration space on random trees mixing revolute,
//! prismatic and spherical joints, and the refusals of what does not support it yet.

use crate::common::{assert_close, assert_mat_close, data_path, fixture, matf, random_tree, vecf};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Matrix6xX, Vector3};
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::model::description::{JointType, ModelDescription};
use nullspace::model::{JointKind, JointModel};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, dynamics, io};
use serde_json::Value;

const TOL: f64 = 1e-9;

pub(crate) fn load(name: &str) -> Model {
    io::load_model(data_path(&format!("joints/{name}.toml")).to_str().unwrap()).unwrap()
}

fn dmat(m: &Matrix6xX<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, m.ncols(), |i, j| m[(i, j)])
}

/// Every value of one Pinocchio sample, for one model.
pub(crate) fn check_sample(model: &Model, data: &mut Data, s: &Value, what: &str) {
    let (q, v, a, tau) = (vecf(&s["q"]), vecf(&s["v"]), vecf(&s["a"]), vecf(&s["tau"]));
    kinematics::compute_joint_jacobians(model, data, &q).unwrap();
    kinematics::update_frame_placements(model, data).unwrap();
    let mut j = Matrix6xX::zeros(model.nv());
    for (name, f) in s["frames"].as_object().unwrap() {
        let id = model.frame_id(name).unwrap();
        let m = data.frame_placements()[id.0];
        let w = format!("{what} frame {name}");
        let r = matf(&f["rotation"]);
        assert_mat_close(
            &format!("{w} rotation"),
            &DMatrix::from_fn(3, 3, |i, k| m.rotation[(i, k)]),
            &r,
            TOL,
        );
        assert_close(
            &format!("{w} translation"),
            m.translation.as_slice(),
            &vecf(&f["translation"]),
            TOL,
        );
        for (key, rf) in [
            ("local", ReferenceFrame::Local),
            ("world", ReferenceFrame::World),
            ("local_world_aligned", ReferenceFrame::LocalWorldAligned),
        ] {
            kinematics::frame_jacobian(model, data, id, rf, &mut j).unwrap();
            assert_mat_close(
                &format!("{w} jacobian {key}"),
                &dmat(&j),
                &matf(&f["jacobian"][key]),
                TOL,
            );
        }
    }
    let com = kinematics::center_of_mass(model, data).unwrap();
    assert_close(
        &format!("{what} com"),
        com.as_slice(),
        &vecf(&s["com"]),
        TOL,
    );
    let mut jc = Matrix3xX::zeros(model.nv());
    kinematics::center_of_mass_jacobian(model, data, &mut jc).unwrap();
    let jc = DMatrix::from_fn(3, model.nv(), |i, k| jc[(i, k)]);
    assert_mat_close(
        &format!("{what} com jacobian"),
        &jc,
        &matf(&s["com_jacobian"]),
        TOL,
    );
    kinematics::compute_velocities_and_drift(model, data, &q, &v).unwrap();
    for (name, f) in s["frames"].as_object().unwrap() {
        let (lin, ang) =
            kinematics::frame_drift(model, data, model.frame_id(name).unwrap()).unwrap();
        assert_close(
            &format!("{what} {name} drift linear"),
            lin.as_slice(),
            &vecf(&f["drift_linear"]),
            TOL,
        );
        assert_close(
            &format!("{what} {name} drift angular"),
            ang.as_slice(),
            &vecf(&f["drift_angular"]),
            TOL,
        );
    }
    let close = |w: &str, got: &[f64], key: &str| {
        assert_close(&format!("{what} {w}"), got, &vecf(&s[key]), TOL)
    };
    close(
        "rnea",
        dynamics::rnea(model, data, &q, &v, &a).unwrap(),
        "rnea",
    );
    close(
        "aba",
        dynamics::aba(model, data, &q, &v, &tau).unwrap(),
        "aba",
    );
    close(
        "nle",
        dynamics::nonlinear_effects(model, data, &q, &v).unwrap(),
        "nle",
    );
    close(
        "gravity",
        dynamics::gravity_torque(model, data, &q).unwrap(),
        "gravity",
    );
    let b = dynamics::crba(model, data, &q).unwrap().clone();
    assert_mat_close(&format!("{what} crba"), &b, &matf(&s["crba"]), TOL);
    let mi = dynamics::minverse(model, data, &q).unwrap().clone();
    assert_mat_close(&format!("{what} minverse"), &mi, &matf(&s["minverse"]), TOL);
    let c = dynamics::coriolis_matrix(model, data, &q, &v)
        .unwrap()
        .clone();
    assert_mat_close(&format!("{what} coriolis"), &c, &matf(&s["coriolis"]), TOL);
    let t = dynamics::kinetic_energy(model, data, &q, &v).unwrap();
    assert!(
        (t - s["kinetic_energy"].as_f64().unwrap()).abs() < TOL,
        "{what} kinetic energy {t}"
    );
    let u = dynamics::potential_energy(model, data, &q).unwrap();
    assert!(
        (u - s["potential_energy"].as_f64().unwrap()).abs() < TOL,
        "{what} potential energy {u}"
    );
    let mut q1 = vec![0.0; model.nq()];
    model.integrate(&q, &vecf(&s["dv"]), &mut q1).unwrap();
    close("integrate", &q1, "integrate");
    let mut dv = vec![0.0; model.nv()];
    model.difference(&q, &q1, &mut dv).unwrap();
    close("difference", &dv, "difference");
}

#[test]
fn spherical_joint_matches_pinocchio() {
    for name in ["spherical_chain", "spherical_tree", "free_flyer_tree"] {
        let fx = fixture(&format!("joints/{name}.json"));
        let model = load(name);
        assert_eq!(
            (model.nq(), model.nv()),
            (
                fx["nq"].as_u64().unwrap() as usize,
                fx["nv"].as_u64().unwrap() as usize
            )
        );
        for (j, want) in model.joints().iter().zip(fx["joints"].as_array().unwrap()) {
            assert_eq!(j.name, want["name"].as_str().unwrap());
            let got = [j.idx_q, j.idx_v, j.model.nq(), j.model.nv()];
            let want: Vec<usize> = ["idx_q", "idx_v", "nq", "nv"]
                .iter()
                .map(|k| want[k].as_u64().unwrap() as usize)
                .collect();
            assert_eq!(got.as_slice(), want.as_slice(), "{name} joint {}", j.name);
        }
        let mut data = Data::new(&model);
        for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
            check_sample(&model, &mut data, s, &format!("{name} sample {k}"));
        }
    }
}

/// Solo12 from example-robot-data with a free-flyer root, against Pinocchio's
/// `buildModelFromUrdf(path, JointModelFreeFlyer())`.
#[test]
fn solo12_with_a_free_flyer_root_matches_pinocchio() {
    let fx = fixture("joints/solo12.json");
    let path = data_path("joints/solo12.urdf");
    let loaded = io::load_description(path.to_str().unwrap()).unwrap();
    let model = loaded.description.clone().floating_root().build().unwrap();
    assert_eq!((model.nq(), model.nv()), (19, 18));
    assert_eq!(model.joints()[0].model, JointModel::FreeFlyer);
    assert_eq!(
        model.coordinate_names()[..3],
        ["root_joint.x", "root_joint.y", "root_joint.z"]
    );
    for (j, want) in model.joints().iter().zip(fx["joints"].as_array().unwrap()) {
        assert_eq!(j.name, want["name"].as_str().unwrap());
        assert_eq!(j.idx_v, want["idx_v"].as_u64().unwrap() as usize);
    }
    let mut data = Data::new(&model);
    for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
        check_sample(&model, &mut data, s, &format!("solo12 sample {k}"));
    }
}

/// A random tree of `n` joints where about a third of the movable joints are spherical, and,
/// for odd seeds, the first joint from the base is floating (a free-flyer); for seeds not
/// 1 mod 3, the second movable joint is planar (a mobile base mid-tree); the third is a
/// translation joint (the kind added after the joint redesign).
fn spherical_tree(n: usize, seed: u64) -> Model {
    let mut d: ModelDescription = random_tree(n, seed);
    let mut rng = SplitMix64::new(seed ^ 0x5eed);
    let mut any = false;
    for (k, j) in d
        .joints
        .iter_mut()
        .filter(|j| j.kind != JointType::Fixed)
        .enumerate()
    {
        let kind = if k == 0 && seed % 2 == 1 {
            JointType::Floating
        } else if k == 1 && seed % 3 != 1 {
            JointType::Planar
        } else if k == 2 {
            JointType::Translation
        } else if rng.below(3) == 0 || !any {
            JointType::Spherical
        } else {
            continue;
        };
        j.kind = kind;
        j.axis = None;
        j.limits = None;
        any = true;
    }
    let model = d.build().unwrap();
    let floating = model
        .joints()
        .iter()
        .any(|j| j.model == JointModel::FreeFlyer);
    assert_eq!(floating, seed % 2 == 1);
    let planar = model.joints().iter().any(|j| j.model == JointModel::Planar);
    assert_eq!(planar, seed % 3 != 1);
    model
}

fn random_state(model: &Model, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = model.random_configuration(rng);
    let v = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let a = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
    (q, v, a)
}

fn step(model: &Model, q: &[f64], v: &[f64], eps: f64) -> Vec<f64> {
    let dv: Vec<f64> = v.iter().map(|x| x * eps).collect();
    let mut out = vec![0.0; model.nq()];
    model.integrate(q, &dv, &mut out).unwrap();
    out
}

fn placement(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: nullspace::FrameId,
) -> (Vector3<f64>, Matrix3<f64>) {
    kinematics::forward_kinematics(model, data, q).unwrap();
    let m = kinematics::frame_placement(model, data, frame).unwrap();
    (m.translation, m.rotation)
}

#[test]
fn configuration_space_round_trips_on_random_trees() {
    for seed in 1..6 {
        let model = spherical_tree(6, seed);
        assert!(!model.is_euclidean() && model.nq() > model.nv());
        let mut rng = SplitMix64::new(seed);
        for _ in 0..5 {
            let (q, v, _) = random_state(&model, &mut rng);
            // |v| < π per ball: the difference recovers v exactly
            let q1 = step(&model, &q, &v, 1.0);
            let mut back = vec![0.0; model.nv()];
            model.difference(&q, &q1, &mut back).unwrap();
            assert_close("difference(q, q ⊕ v)", &back, &v, 1e-12);
            // and integrate(q0, difference(q0, q1)) = q1, up to the quaternion's sign
            let q2 = model.random_configuration(&mut rng);
            model.difference(&q, &q2, &mut back).unwrap();
            let q3 = step(&model, &q, &back, 1.0);
            for j in model.joints() {
                let (a, b) = (
                    &q2[j.idx_q..j.idx_q + j.model.nq()],
                    &q3[j.idx_q..j.idx_q + j.model.nq()],
                );
                // the quaternion is the last 4 entries (spherical, free-flyer): q and −q agree
                let k = if j.model.nq() >= 4 {
                    j.model.nq() - 4
                } else {
                    j.model.nq()
                };
                let dot: f64 = a[k..].iter().zip(&b[k..]).map(|(x, y)| x * y).sum();
                let sign = if dot < 0.0 { -1.0 } else { 1.0 };
                let b: Vec<f64> = b
                    .iter()
                    .enumerate()
                    .map(|(i, x)| if i >= k { x * sign } else { *x })
                    .collect();
                assert_close(&format!("seed {seed} joint {}", j.name), &b, a, 1e-12);
            }
            let mut zero = vec![1.0; model.nv()];
            model.difference(&q, &q, &mut zero).unwrap();
            assert!(zero.iter().all(|x| x.abs() < 1e-15));
        }
        let neutral = model.neutral();
        kinematics::forward_kinematics(&model, &mut Data::new(&model), &neutral).unwrap();
    }
}

#[test]
fn frame_jacobians_match_finite_differences_on_the_manifold() {
    let eps = 1e-6;
    for seed in 1..6 {
        let model = spherical_tree(6, seed);
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(100 + seed);
        let (q, _, _) = random_state(&model, &mut rng);
        let mut j = Matrix6xX::zeros(model.nv());
        for f in model.frames().iter().filter(|f| f.body > 0) {
            let id = model.frame_id(&f.name).unwrap();
            kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
            kinematics::frame_jacobian(
                &model,
                &mut data,
                id,
                ReferenceFrame::LocalWorldAligned,
                &mut j,
            )
            .unwrap();
            for k in 0..model.nv() {
                let mut e = vec![0.0; model.nv()];
                e[k] = 1.0;
                let (p1, r1) = placement(&model, &mut data, &step(&model, &q, &e, eps), id);
                let (p0, r0) = placement(&model, &mut data, &step(&model, &q, &e, -eps), id);
                let lin = (p1 - p0) / (2.0 * eps);
                let d = r1 * r0.transpose();
                let ang = Vector3::new(
                    d[(2, 1)] - d[(1, 2)],
                    d[(0, 2)] - d[(2, 0)],
                    d[(1, 0)] - d[(0, 1)],
                ) / (4.0 * eps);
                let col: Vec<f64> = (0..6).map(|r| j[(r, k)]).collect();
                let fd = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
                assert_close(
                    &format!("seed {seed} frame {} column {k}", f.name),
                    &col,
                    &fd,
                    1e-7,
                );
            }
        }
    }
}

#[test]
fn equation_of_motion_identities_on_random_trees() {
    let eps = 1e-6;
    for seed in 1..6 {
        let model = spherical_tree(7, seed);
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(200 + seed);
        for _ in 0..3 {
            let (q, v, a) = random_state(&model, &mut rng);
            // RNEA ∘ ABA = identity
            let tau = dynamics::rnea(&model, &mut data, &q, &v, &a)
                .unwrap()
                .to_vec();
            let qdd = dynamics::aba(&model, &mut data, &q, &v, &tau).unwrap();
            assert_close(&format!("seed {seed} aba(rnea(a))"), qdd, &a, 1e-9);
            // B a + n = τ; B symmetric positive definite; B B⁻¹ = I
            let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
            let n = DVector::from_column_slice(
                dynamics::nonlinear_effects(&model, &mut data, &q, &v).unwrap(),
            );
            assert_close(
                "B a + n",
                (&b * DVector::from_column_slice(&a) + &n).as_slice(),
                &tau,
                1e-9,
            );
            assert!((&b - b.transpose()).amax() == 0.0, "B is not symmetric");
            assert!(b.clone().cholesky().is_some(), "B is not positive definite");
            let mi = dynamics::minverse(&model, &mut data, &q).unwrap().clone();
            assert!((&b * mi - DMatrix::identity(model.nv(), model.nv())).amax() < 1e-9);
            // T = ½ vᵀ B v
            let vv = DVector::from_column_slice(&v);
            let t = dynamics::kinetic_energy(&model, &mut data, &q, &v).unwrap();
            assert!((t - 0.5 * vv.dot(&(&b * &vv))).abs() < 1e-9);
            // C v = n − g, and Ḃ − 2C skew, with Ḃ by central differences along q ⊕ ε v
            let c = dynamics::coriolis_matrix(&model, &mut data, &q, &v)
                .unwrap()
                .clone();
            let g = DVector::from_column_slice(
                dynamics::gravity_torque(&model, &mut data, &q).unwrap(),
            );
            assert_close("C v", (&c * &vv).as_slice(), (&n - &g).as_slice(), 1e-9);
            let b1 = dynamics::crba(&model, &mut data, &step(&model, &q, &v, eps))
                .unwrap()
                .clone();
            let b0 = dynamics::crba(&model, &mut data, &step(&model, &q, &v, -eps))
                .unwrap()
                .clone();
            let s = (b1 - b0) / (2.0 * eps) - &c * 2.0;
            assert!(
                (&s + s.transpose()).amax() < 1e-6,
                "seed {seed}: Ḃ − 2C is not skew: {}",
                (&s + s.transpose()).amax()
            );
        }
    }
}

#[test]
fn the_joint_model_has_per_axis_variants_and_indices() {
    let model = load("spherical_chain");
    let kinds: Vec<(JointKind, JointModel)> =
        model.joints().iter().map(|j| (j.kind, j.model)).collect();
    assert_eq!(kinds[0], (JointKind::Revolute, JointModel::RevoluteZ));
    assert_eq!(kinds[1], (JointKind::Spherical, JointModel::Spherical));
    assert!(matches!(kinds[2].1, JointModel::Prismatic { .. }));
    let idx: Vec<(usize, usize)> = model.joints().iter().map(|j| (j.idx_q, j.idx_v)).collect();
    assert_eq!(idx, [(0, 0), (1, 1), (5, 4), (6, 5)]);
    assert_eq!((model.nq(), model.nv()), (7, 6));
    assert_eq!(model.neutral(), [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    assert_eq!(
        &model.coordinate_names()[1..5],
        ["ball.qx", "ball.qy", "ball.qz", "ball.qw"]
    );
    let mut rng = SplitMix64::new(5);
    let q = model.random_configuration(&mut rng);
    assert!((q[1..5].iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
    // a Euclidean model keeps nq = nv and q ⊕ v = q + v
    let ur5 = nullspace::builtin::load("ur5").unwrap();
    assert!(ur5.is_euclidean() && ur5.joints().iter().all(|j| j.idx_q == j.idx_v));
}

fn err(r: nullspace::Result<impl Sized>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_spherical_inputs_are_clear_errors() {
    let model = load("spherical_chain");
    let mut data = Data::new(&model);
    // a quaternion that is not unit, named with its joint
    let q = [0.1, 0.5, 0.5, 0.5, 0.9, 0.0, 0.0];
    let e = err(kinematics::forward_kinematics(&model, &mut data, &q));
    assert!(
        e.contains("'ball'") && e.contains("norm") && e.contains("q[1..5]"),
        "{e}"
    );
    let e = err(dynamics::rnea(
        &model, &mut data, &[0.0; 7], &[0.0; 6], &[0.0; 6],
    ));
    assert!(e.contains("'ball'"), "{e}");
    // q of length nv, v of length nq
    let e = err(dynamics::crba(&model, &mut data, &[0.0; 6]));
    assert!(e.contains("expected length 7"), "{e}");
    let q = model.neutral();
    let e = err(dynamics::rnea(&model, &mut data, &q, &[0.0; 7], &[0.0; 6]));
    assert!(e.contains("v: expected length 6"), "{e}");
    let text = std::fs::read_to_string(data_path("joints/spherical_chain.toml")).unwrap();
    let build = |t: &str| io::toml::parse(t, "m.toml").and_then(|d| d.build());
    // fields that do not apply to a ball joint
    let with_axis = text.replace("armature = 0.02", "armature = 0.02\naxis = [0, 0, 1]");
    let e = err(build(&with_axis));
    assert!(e.contains("joint 'ball'") && e.contains("axis"), "{e}");
    let limited = text.replace(
        "armature = 0.02",
        "armature = 0.02\nlimits = { lower = -1 }",
    );
    assert!(err(build(&limited)).contains("limits.lower"));
    // the linear coordinate map cannot hold a quaternion
    let absolute = text.replace(
        "name = \"spherical-chain\"",
        "name = \"c\"\ncoordinates = \"absolute\"",
    );
    let e = err(build(&absolute));
    assert!(
        e.contains("spherical joint 'ball'") && e.contains("coordinates"),
        "{e}"
    );
    // a ball joint cannot be locked at one value
    let d = io::toml::parse(&text, "m.toml").unwrap().lock("ball", 0.0);
    let e = err(d.build());
    assert!(e.contains("joint 'ball'") && e.contains("locked"), "{e}");
    let e = err(model.require_euclidean("closed-loop IK"));
    assert!(
        e.contains("joint 'ball'")
            && e.contains("spherical (nq 4, nv 3)")
            && e.contains("closed-loop IK"),
        "{e}"
    );
}
