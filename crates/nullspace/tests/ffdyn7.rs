//! Issue 16 (free-flyer dynamics kernels): the recursive B⁻¹ on contiguous rows and the
//! free-flyer RNEA keep their results.
//!
//! * B⁻¹ against the inverse of CRBA's B (an independent O(n³) route) to 1e-10 relative, on
//!   every shipped model with multi-DoF joints (free-flyer, spherical, planar, translation),
//!   Talos and Solo12 on a free-flyer root, and fixed-base trees; exactly symmetric (joint coordinates).
//! * CRBA's B column by column against RNEA (`B e_j = rnea(q, 0, e_j) − rnea(q, 0, 0)`),
//!   exactly symmetric, on the same models.
//! * Nothing is carried over between calls (the bias-force rows are written, not zeroed and
//!   added; B's structural zeros never written): a `Data` used at other configurations gives,
//!   bit for bit, a fresh one's result (B⁻¹, RNEA, B).
//! * RNEA of the free-flyer tree (free-flyer, spherical, revolute, prismatic) against
//!   Pinocchio, and `τ = B q̈ + n` on every model.

use crate::common::{data_path, fixture, repo_path, vecf};
use nalgebra::{DMatrix, DVector};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, builtin, dynamics, io};

pub(crate) fn models() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    for name in [
        "free_flyer_tree",
        "spherical_chain",
        "spherical_tree",
        "planar_tree",
        "translation_chain",
        "free_body",
    ] {
        let path = data_path(&format!("joints/{name}.toml"));
        out.push((name.into(), io::load_model(path.to_str().unwrap()).unwrap()));
    }
    for (name, file) in [
        ("talos_ff", "talos_reduced.urdf"),
        ("solo12_ff", "solo12.urdf"),
    ] {
        let path = data_path(&format!("joints/{file}"));
        let loaded = io::load_description(path.to_str().unwrap()).unwrap();
        out.push((
            name.into(),
            loaded.description.floating_root().build().unwrap(),
        ));
    }
    let talos = data_path("joints/talos_reduced.urdf");
    let talos = io::load_description(talos.to_str().unwrap()).unwrap();
    out.push(("talos".into(), talos.description.build().unwrap()));
    // the benchmark's panda: the URDF with the fingers locked (joint coordinates)
    let panda = io::load_description(&repo_path("examples/urdf/panda.urdf")).unwrap();
    let panda = panda
        .description
        .lock("panda_finger_joint1", 0.0)
        .lock("panda_finger_joint2", 0.0);
    out.push((
        "panda_urdf_ff".into(),
        panda.clone().floating_root().build().unwrap(),
    ));
    out.push(("panda_urdf".into(), panda.build().unwrap()));
    for name in ["panda", "ur5"] {
        let d = builtin::description(name).unwrap().description;
        out.push((
            format!("{name}_ff"),
            d.clone().floating_root().build().unwrap(),
        ));
        out.push((name.into(), d.build().unwrap()));
    }
    out
}

/// The two sequences are equal bit for bit.
fn same_bits<'a>(
    a: impl IntoIterator<Item = &'a f64>,
    b: impl IntoIterator<Item = &'a f64>,
) -> bool {
    a.into_iter()
        .zip(b)
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

fn state(model: &Model, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = model.random_configuration(rng);
    let v = (0..model.nv()).map(|_| rng.uniform(-1.5, 1.5)).collect();
    let a = (0..model.nv()).map(|_| rng.uniform(-3.0, 3.0)).collect();
    (q, v, a)
}

#[test]
fn minverse_is_the_inverse_of_crba_on_every_multi_dof_model() {
    let mut rng = SplitMix64::new(16_07);
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        for k in 0..4 {
            let (q, _, _) = state(&model, &mut rng);
            let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
            let want = b.clone().cholesky().unwrap().inverse();
            let got = dynamics::minverse(&model, &mut data, &q).unwrap().clone();
            let rel = (&got - &want).amax() / want.amax();
            assert!(
                rel < 1e-10,
                "{name} sample {k}: |Minv − B⁻¹| / |B⁻¹| = {rel:e}"
            );
            let id = (&b * &got - DMatrix::<f64>::identity(n, n)).amax();
            assert!(id < 1e-9, "{name} sample {k}: |B Minv − I| = {id:e}");
            // the recursive algorithm (joint coordinates) mirrors one triangle exactly
            let recursive = model.coordinates().matrix == DMatrix::<f64>::identity(n, n);
            for r in 0..n * usize::from(recursive) {
                for c in 0..r {
                    assert_eq!(
                        got[(r, c)].to_bits(),
                        got[(c, r)].to_bits(),
                        "{name} ({r}, {c})"
                    );
                }
            }
        }
    }
}

/// CRBA's B (the root free-flyer's rows in closed form about the base origin, multi-DoF
/// own blocks from one triangle) column by column against RNEA, an independent route:
/// `B e_j = rnea(q, 0, e_j) − rnea(q, 0, 0)` to 1e-11 of max |B|, and exactly symmetric.
#[test]
fn crba_is_the_rnea_columns_and_exactly_symmetric_on_every_multi_dof_model() {
    let mut rng = SplitMix64::new(16_10);
    for (name, model) in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        let zero = vec![0.0; n];
        for k in 0..3 {
            let (q, _, _) = state(&model, &mut rng);
            let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
            for r in 0..n {
                for c in 0..r {
                    assert_eq!(
                        b[(r, c)].to_bits(),
                        b[(c, r)].to_bits(),
                        "{name} ({r}, {c})"
                    );
                }
            }
            let bias = dynamics::rnea(&model, &mut data, &q, &zero, &zero)
                .unwrap()
                .to_vec();
            let scale = b.amax();
            for j in 0..n {
                let mut e = zero.clone();
                e[j] = 1.0;
                let tau = dynamics::rnea(&model, &mut data, &q, &zero, &e).unwrap();
                for (r, (t, g)) in tau.iter().zip(&bias).enumerate() {
                    let err = (t - g - b[(r, j)]).abs() / scale;
                    assert!(err < 1e-11, "{name} sample {k}: B({r}, {j}) off by {err:e}");
                }
            }
        }
    }
}

#[test]
fn minverse_rnea_and_crba_carry_nothing_over_between_calls() {
    let mut rng = SplitMix64::new(16_08);
    for (name, model) in models() {
        let mut used = Data::new(&model);
        for k in 0..3 {
            let (q, v, a) = state(&model, &mut rng);
            let (q2, v2, a2) = state(&model, &mut rng);
            dynamics::minverse(&model, &mut used, &q2).unwrap();
            dynamics::rnea(&model, &mut used, &q2, &v2, &a2).unwrap();
            dynamics::crba(&model, &mut used, &q2).unwrap();
            let got = dynamics::crba(&model, &mut used, &q).unwrap().clone();
            let want = dynamics::crba(&model, &mut Data::new(&model), &q)
                .unwrap()
                .clone();
            assert!(
                same_bits(got.iter(), want.iter()),
                "{name} sample {k}: crba depends on the previous call"
            );
            let got = dynamics::minverse(&model, &mut used, &q).unwrap().clone();
            let want = dynamics::minverse(&model, &mut Data::new(&model), &q)
                .unwrap()
                .clone();
            assert!(
                same_bits(got.iter(), want.iter()),
                "{name} sample {k}: minverse depends on the previous call"
            );
            let got = dynamics::rnea(&model, &mut used, &q, &v, &a)
                .unwrap()
                .to_vec();
            let want = dynamics::rnea(&model, &mut Data::new(&model), &q, &v, &a)
                .unwrap()
                .to_vec();
            assert!(
                same_bits(&got, &want),
                "{name} sample {k}: rnea depends on the previous call"
            );
        }
    }
}

#[test]
fn rnea_is_the_equation_of_motion_on_every_multi_dof_model() {
    let mut rng = SplitMix64::new(16_09);
    for (name, model) in models() {
        let mut data = Data::new(&model);
        for k in 0..4 {
            let (q, v, a) = state(&model, &mut rng);
            let tau =
                DVector::from_column_slice(dynamics::rnea(&model, &mut data, &q, &v, &a).unwrap());
            let b = dynamics::crba(&model, &mut data, &q).unwrap().clone();
            let nle = dynamics::nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap()
                .to_vec();
            let g = dynamics::gravity_torque(&model, &mut data, &q)
                .unwrap()
                .to_vec();
            let want = &b * DVector::from_column_slice(&a) + DVector::from_column_slice(&nle);
            let scale = 1.0 + want.amax();
            let err = (&tau - &want).amax() / scale;
            assert!(err < 1e-11, "{name} sample {k}: |τ − (B q̈ + n)| = {err:e}");
            let zero = vec![0.0; model.nv()];
            let gr = dynamics::rnea(&model, &mut data, &q, &zero, &zero).unwrap();
            let err = gr
                .iter()
                .zip(&g)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(
                err < 1e-11 * (1.0 + scale),
                "{name} sample {k}: |rnea(q, 0, 0) − g| = {err:e}"
            );
        }
    }
}

/// The free-flyer tree (free-flyer root, a spherical hip, revolute and prismatic joints)
/// against Pinocchio 4.1.0 (`tests/data/joints/free_flyer_tree.json`): RNEA, nle, gravity
/// and B⁻¹.
#[test]
fn free_flyer_tree_rnea_and_minverse_match_pinocchio() {
    let fx = fixture("joints/free_flyer_tree.json");
    let path = data_path("joints/free_flyer_tree.toml");
    let model = io::load_model(path.to_str().unwrap()).unwrap();
    let mut data = Data::new(&model);
    for (k, s) in fx["samples"].as_array().unwrap().iter().enumerate() {
        let (q, v, a) = (vecf(&s["q"]), vecf(&s["v"]), vecf(&s["a"]));
        let close = |what: &str, got: &[f64], want: &[f64]| {
            let err = got
                .iter()
                .zip(want)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-10, "sample {k} {what}: {err:e}");
        };
        close(
            "rnea",
            dynamics::rnea(&model, &mut data, &q, &v, &a).unwrap(),
            &vecf(&s["rnea"]),
        );
        close(
            "nle",
            dynamics::nonlinear_effects(&model, &mut data, &q, &v).unwrap(),
            &vecf(&s["nle"]),
        );
        close(
            "gravity",
            dynamics::gravity_torque(&model, &mut data, &q).unwrap(),
            &vecf(&s["gravity"]),
        );
        let mi = dynamics::minverse(&model, &mut data, &q).unwrap();
        let want: Vec<f64> = s["minverse"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(vecf)
            .collect();
        let got: Vec<f64> = (0..model.nv())
            .flat_map(|r| (0..model.nv()).map(move |c| (r, c)))
            .map(|(r, c)| mi[(r, c)])
            .collect();
        close("minverse", &got, &want);
    }
}
