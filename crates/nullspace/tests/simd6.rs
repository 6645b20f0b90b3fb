//! The SIMD lanes (`dynamics::lanes`, issue 16 §3) against the scalar kernels, and the batch
//! dispatch to them.

use crate::common::random_tree;
use nullspace::dynamics::{self, lanes};
use nullspace::model::description::ModelDescription;
use nullspace::rng::SplitMix64;
use nullspace::{Data, Error, Model, batch, builtin};

fn panda() -> Model {
    builtin::description("panda")
        .unwrap()
        .description
        .lock("panda_finger_joint1", 0.0)
        .lock("panda_finger_joint2", 0.0)
        .build()
        .unwrap()
}

fn no_gravity(d: ModelDescription) -> Model {
    d.gravity([0.0, 0.0, 0.0]).build().unwrap()
}

/// A tree of prismatic joints only (general axes), with armature on every other joint.
fn prismatic_tree() -> Model {
    let mut d = random_tree(6, 77);
    for (k, j) in d.joints.iter_mut().enumerate() {
        if j.kind != nullspace::model::JointKind::Fixed {
            j.kind = nullspace::model::JointKind::Prismatic;
            j.limits = None;
            if k % 2 == 0 {
                j.armature = Some(0.05.into());
            }
        }
    }
    d.build().unwrap()
}

/// The models of the tests: panda (fingers locked), ur5, a random 1-DoF tree with general
/// axes and offsets, the same without gravity, a prismatic tree with armature.
fn models() -> Vec<(&'static str, Model)> {
    vec![
        ("panda", panda()),
        ("ur5", builtin::load("ur5").unwrap()),
        ("tree", random_tree(12, 5).build().unwrap()),
        ("tree_no_gravity", no_gravity(random_tree(9, 11))),
        (
            "ur5_no_gravity",
            no_gravity(builtin::description("ur5").unwrap().description),
        ),
        ("prismatic", prismatic_tree()),
    ]
}

fn random_rows(rng: &mut SplitMix64, n: usize, width: usize, scale: f64) -> Vec<f64> {
    (0..n * width).map(|_| rng.uniform(-scale, scale)).collect()
}

fn assert_relative(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-12 * scale,
            "{what}[{k}]: lanes {g} vs scalar {w} (scale {scale})"
        );
    }
}

#[test]
fn lanes_rnea_and_aba_equal_the_scalar_kernels_for_every_model_and_block_size() {
    for (name, model) in models() {
        let plan = lanes::LanePlan::new(&model).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut ws = plan.workspace();
        let nq = model.nq();
        let mut data = Data::new(&model);
        for (seed, n) in [1usize, 3, 4, 5, 17].into_iter().enumerate() {
            let mut rng = SplitMix64::new(100 + seed as u64);
            let q = random_rows(&mut rng, n, nq, 3.0);
            let v = random_rows(&mut rng, n, nq, 2.0);
            let a = random_rows(&mut rng, n, nq, 5.0);
            let mut tau = vec![f64::NAN; n * nq];
            lanes::rnea(&plan, &mut ws, &q, &v, &a, &mut tau).unwrap();
            let mut qdd = vec![f64::NAN; n * nq];
            lanes::aba(&plan, &mut ws, &q, &v, &a, &mut qdd).unwrap();
            for i in 0..n {
                let r = i * nq..(i + 1) * nq;
                let want = dynamics::rnea(
                    &model,
                    &mut data,
                    &q[r.clone()],
                    &v[r.clone()],
                    &a[r.clone()],
                )
                .unwrap();
                assert_relative(&format!("{name} N={n} rnea row {i}"), &tau[r.clone()], want);
                let want = dynamics::aba(
                    &model,
                    &mut data,
                    &q[r.clone()],
                    &v[r.clone()],
                    &a[r.clone()],
                )
                .unwrap();
                assert_relative(&format!("{name} N={n} aba row {i}"), &qdd[r], want);
            }
        }
    }
}

#[test]
fn lanes_refuse_a_floating_base_a_ball_joint_and_mimic_coordinates() {
    let floating = builtin::description("ur5")
        .unwrap()
        .description
        .floating_root()
        .build()
        .unwrap();
    let err = lanes::LanePlan::new(&floating).unwrap_err();
    assert!(matches!(err, Error::Unsupported { .. }), "{err}");
    assert!(err.to_string().contains("free-flyer"), "{err}");
    // the panda's mimic finger: θ = T q with T ≠ I
    let err = lanes::LanePlan::new(&builtin::load("panda").unwrap()).unwrap_err();
    assert!(err.to_string().contains("coordinates"), "{err}");
    // the batch still answers on it, through the scalar kernels
    let model = builtin::load("panda").unwrap();
    let nq = model.nq();
    let q = vec![0.1; 3 * nq];
    let mut tau = vec![0.0; 3 * nq];
    batch::rnea_simd(&model, &q, &q, &q, &mut tau, Some(1)).unwrap();
    let mut data = Data::new(&model);
    let one = dynamics::rnea(&model, &mut data, &q[..nq], &q[..nq], &q[..nq]).unwrap();
    assert_eq!(&tau[..nq], one);
}

#[test]
fn lanes_name_the_state_of_a_bad_input_and_check_their_sizes() {
    let model = builtin::load("ur5").unwrap();
    let plan = lanes::LanePlan::new(&model).unwrap();
    let mut ws = plan.workspace();
    let mut q = vec![0.1; 6 * 6];
    q[5 * 6 + 2] = f64::NAN;
    let v = vec![0.0; 36];
    let mut tau = vec![0.0; 36];
    let err = lanes::rnea(&plan, &mut ws, &q, &v, &v, &mut tau).unwrap_err();
    assert_eq!(err.to_string(), "q (state 5)[2] is not finite (NaN)");
    let err = lanes::rnea(&plan, &mut ws, &v, &v[..30], &v, &mut tau).unwrap_err();
    assert!(matches!(err, Error::Dimension { .. }), "{err}");
    let other = lanes::LanePlan::new(&panda()).unwrap();
    let err = lanes::rnea(&other, &mut ws, &q, &v, &v, &mut tau).unwrap_err();
    assert!(matches!(err, Error::WorkspaceMismatch { .. }), "{err}");
}

#[test]
fn batch_rnea_simd_and_aba_simd_take_the_lanes_and_keep_the_scalar_errors() {
    let model = random_tree(10, 3).build().unwrap();
    let nq = model.nq();
    let n = 37;
    let mut rng = SplitMix64::new(9);
    let q = random_rows(&mut rng, n, nq, 3.0);
    let v = random_rows(&mut rng, n, nq, 2.0);
    let a = random_rows(&mut rng, n, nq, 5.0);
    let mut tau = vec![0.0; n * nq];
    batch::rnea_simd(&model, &q, &v, &a, &mut tau, Some(2)).unwrap();
    let plan = lanes::LanePlan::new(&model).unwrap();
    let mut ws = plan.workspace();
    let mut want = vec![0.0; n * nq];
    lanes::rnea(&plan, &mut ws, &q, &v, &a, &mut want).unwrap();
    assert_eq!(tau, want, "batch::rnea_simd is the lanes' result");
    let mut qdd = vec![0.0; n * nq];
    batch::aba_simd(&model, &q, &v, &tau, &mut qdd, None).unwrap();
    lanes::aba(&plan, &mut ws, &q, &v, &tau, &mut want).unwrap();
    assert_eq!(qdd, want, "batch::aba_simd is the lanes' result");
    assert!(qdd.iter().zip(&a).all(|(x, y)| (x - y).abs() < 1e-8));
    // a bad state: the same message as the scalar path gives
    let mut bad = q.clone();
    bad[21 * nq + 4] = f64::INFINITY;
    let err = batch::rnea_simd(&model, &bad, &v, &a, &mut tau, Some(1)).unwrap_err();
    assert_eq!(err.to_string(), "q (state 21)[4] is not finite (inf)");
}

#[test]
fn lanes_aba_reports_a_massless_subtree_as_singular() {
    // the UR5 with a massless last link: B is singular everywhere
    let mut d = builtin::description("ur5").unwrap().description;
    for l in d.links.iter_mut().filter(|l| l.name == "wrist_3_link") {
        (l.mass, l.inertia) = (None, None);
    }
    let model = d.build().unwrap();
    let plan = lanes::LanePlan::new(&model).unwrap();
    let mut ws = plan.workspace();
    let x = vec![0.3; 12];
    let mut qdd = vec![0.0; 12];
    let err = lanes::aba(&plan, &mut ws, &x, &x, &x, &mut qdd).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Numeric(nullspace::NumericError::SingularInertia { .. })
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("joint 'wrist_3_joint' (state 0)"),
        "{err}"
    );
    // the batch gives the scalar kernel's error, which names the links
    let err = batch::aba_simd(&model, &x, &x, &x, &mut qdd, Some(1)).unwrap_err();
    let mut data = Data::new(&model);
    let scalar = dynamics::aba(&model, &mut data, &x[..6], &x[..6], &x[..6]).unwrap_err();
    assert_eq!(err.to_string(), scalar.to_string());
}
