//! Dynamics: against Pinocchio 4.1.0 (rnea, crba, nle, gravity, aba on panda, ur5, planar3r)
//! and the exam's RP robot (60-digit B and c), then identities between the algorithms on
//! random trees with fixed seeds.

use crate::common::*;
use nalgebra::{DMatrix, DVector};
use nullspace::model::description::{CoordinatesDescription, Scalar};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Error, Model, builtin, dynamics};

/// 1e-10 relative to the size of the reference value (absolute below 1).
#[track_caller]
fn assert_rel(what: &str, got: &[f64], want: &[f64]) {
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    assert_close(what, got, want, 1e-10 * scale);
}

fn check_pinocchio(file: &str) {
    let fx = fixture(file);
    for entry in fx["models"].as_array().unwrap() {
        let name = entry["name"].as_str().unwrap();
        let model = model_for(entry);
        let mut data = Data::new(&model);
        let cases = entry["cases"].as_array().unwrap();
        assert!(!cases.is_empty());
        for case in cases {
            let id = format!("{name}/{}", case["id"]);
            let (q, v, a, tau) = (
                vecf(&case["q"]),
                vecf(&case["v"]),
                vecf(&case["a"]),
                vecf(&case["tau"]),
            );
            let got = dynamics::rnea(&model, &mut data, &q, &v, &a).unwrap();
            assert_rel(&format!("{id} rnea"), got, &vecf(&case["rnea"]));
            let b = dynamics::crba(&model, &mut data, &q).unwrap();
            let want = matf(&case["crba"]);
            assert_rel(&format!("{id} crba"), b.as_slice(), want.as_slice());
            let got = dynamics::nonlinear_effects(&model, &mut data, &q, &v).unwrap();
            assert_rel(&format!("{id} nle"), got, &vecf(&case["nle"]));
            let got = dynamics::gravity_torque(&model, &mut data, &q).unwrap();
            assert_rel(
                &format!("{id} gravity"),
                got,
                &vecf(&case["gravity_torque"]),
            );
            let got = dynamics::aba(&model, &mut data, &q, &v, &tau).unwrap();
            assert_rel(&format!("{id} aba"), got, &vecf(&case["aba"]));
        }
    }
}

#[test]
fn panda_dynamics_match_pinocchio() {
    check_pinocchio("urdf_cases_panda.json");
}

#[test]
fn ur5_dynamics_match_pinocchio() {
    check_pinocchio("urdf_cases_ur5.json");
}

#[test]
fn planar3r_dynamics_match_pinocchio() {
    // both entries: gravity out of the plane and in the plane (planar3r_vertical_plane)
    check_pinocchio("urdf_cases_planar3r.json");
}

/// The exam's exercise 2: B and c of the RP robot for the three parameter sets.
#[test]
fn exam_rp_inertia_and_coriolis() {
    let fx = fixture("seed_ex2_rp_constrained.json");
    let sets = fx["parameter_sets"].as_array().unwrap();
    assert_eq!(sets.len(), 3);
    for set in sets {
        let p = &set["params"];
        let mut loaded = builtin::description("rp-line").unwrap();
        for name in ["I1", "I2", "m2", "d", "k"] {
            loaded
                .description
                .set_parameter(name, p[name].as_f64().unwrap())
                .unwrap();
        }
        let model = loaded.build().unwrap();
        let mut data = Data::new(&model);
        for state in set["states"].as_array().unwrap() {
            let id = state["id"].as_str().unwrap();
            let (q, v) = (vecf(&state["q"]), vecf(&state["qdot"]));
            let b = dynamics::crba(&model, &mut data, &q).unwrap();
            assert_mat_close(&format!("{id} B"), b, &matf(&state["B"]), 1e-12);
            let n = dynamics::nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap()
                .to_vec();
            assert_close(&format!("{id} c"), &n, &vecf(&state["c"]), 1e-12);
            let c = dynamics::coriolis_matrix(&model, &mut data, &q, &v).unwrap();
            let cv = c * DVector::from_column_slice(&v);
            assert_close(
                &format!("{id} C q̇"),
                cv.as_slice(),
                &vecf(&state["c"]),
                1e-12,
            );
        }
    }
}

/// Random trees, with armature on some joints, damping on all; and the panda with its mimic
/// finger (a coordinate map T taller than wide: the Cholesky paths of aba and minverse).
fn random_models() -> Vec<Model> {
    let panda = builtin::load("panda").unwrap();
    assert!(!panda.coordinates().is_identity());
    let mut out = vec![panda];
    for (n, seed) in [(1, 11), (3, 12), (6, 13), (9, 14), (12, 15)] {
        let mut d = random_tree(n, seed);
        let mut rng = SplitMix64::new(seed + 1000);
        for j in d.joints.iter_mut() {
            j.damping = Some(Scalar::Number(rng.uniform(0.0, 0.5)));
            if rng.below(2) == 0 {
                j.armature = Some(Scalar::Number(rng.uniform(0.0, 0.2)));
            }
        }
        out.push(d.build().unwrap());
    }
    out
}

fn state(model: &Model, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = model.random_configuration(rng);
    let v = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
    let t = (0..model.nv()).map(|_| rng.uniform(-5.0, 5.0)).collect();
    (q, v, t)
}

fn dm(m: &DMatrix<f64>) -> DMatrix<f64> {
    m.clone()
}

#[test]
fn inertia_columns_are_rnea_of_unit_accelerations() {
    let mut rng = SplitMix64::new(1);
    for model in random_models() {
        let mut data = Data::new(&model);
        let n = model.nv();
        for _ in 0..3 {
            let (q, _, _) = state(&model, &mut rng);
            let b = dm(dynamics::crba(&model, &mut data, &q).unwrap());
            assert_mat_close("B symmetric", &b, &b.transpose(), 1e-12);
            let g = dynamics::gravity_torque(&model, &mut data, &q)
                .unwrap()
                .to_vec();
            for i in 0..n {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                let t = dynamics::rnea(&model, &mut data, &q, &vec![0.0; n], &e).unwrap();
                let col: Vec<f64> = t.iter().zip(&g).map(|(a, b)| a - b).collect();
                assert_close(
                    &format!("{} column {i}", model.name()),
                    &col,
                    b.column(i).as_slice(),
                    1e-10,
                );
            }
        }
    }
}

#[test]
fn aba_inverts_rnea_and_minverse_inverts_crba() {
    let mut rng = SplitMix64::new(2);
    for model in random_models() {
        let mut data = Data::new(&model);
        let n = model.nv();
        for _ in 0..3 {
            let (q, v, tau) = state(&model, &mut rng);
            let qdd = dynamics::aba(&model, &mut data, &q, &v, &tau)
                .unwrap()
                .to_vec();
            let back = dynamics::rnea(&model, &mut data, &q, &v, &qdd).unwrap();
            assert_close(&format!("{} rnea(aba)", model.name()), back, &tau, 1e-9);
            let b = dm(dynamics::crba(&model, &mut data, &q).unwrap());
            let binv = dm(dynamics::minverse(&model, &mut data, &q).unwrap());
            assert_mat_close("Minv symmetric", &binv, &binv.transpose(), 1e-9);
            assert_mat_close(
                &format!("{} B B⁻¹", model.name()),
                &(&b * &binv),
                &DMatrix::identity(n, n),
                1e-9,
            );
        }
    }
}

/// ∂B/∂q_k by central differences (test only).
fn db_dq(model: &Model, data: &mut Data, q: &[f64], k: usize) -> DMatrix<f64> {
    let h = 1e-6;
    let mut qp = q.to_vec();
    qp[k] += h;
    let bp = dm(dynamics::crba(model, data, &qp).unwrap());
    qp[k] -= 2.0 * h;
    let bm = dm(dynamics::crba(model, data, &qp).unwrap());
    (bp - bm) / (2.0 * h)
}

#[test]
fn coriolis_matrix_is_christoffel_and_bdot_minus_2c_is_skew() {
    let mut rng = SplitMix64::new(3);
    for model in random_models() {
        let mut data = Data::new(&model);
        let n = model.nv();
        for _ in 0..2 {
            let (q, v, _) = state(&model, &mut rng);
            let name = model.name().to_string();
            let c = dm(dynamics::coriolis_matrix(&model, &mut data, &q, &v).unwrap());
            let nle = dynamics::nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap()
                .to_vec();
            let g = dynamics::gravity_torque(&model, &mut data, &q).unwrap();
            let want: Vec<f64> = nle.iter().zip(g).map(|(a, b)| a - b).collect();
            let cv = &c * DVector::from_column_slice(&v);
            assert_close(
                &format!("{name} C q̇ = nle − g"),
                cv.as_slice(),
                &want,
                1e-10,
            );
            let dbs: Vec<DMatrix<f64>> = (0..n).map(|k| db_dq(&model, &mut data, &q, k)).collect();
            let mut bdot = DMatrix::zeros(n, n);
            for (k, d) in dbs.iter().enumerate() {
                bdot += d * v[k];
            }
            let s = &bdot - &c * 2.0;
            assert_mat_close(&format!("{name} Ḃ − 2C skew"), &s, &(-s.transpose()), 1e-6);
            // the Christoffel combination itself
            let mut chr = DMatrix::zeros(n, n);
            for i in 0..n {
                for j in 0..n {
                    chr[(i, j)] = (0..n)
                        .map(|k| 0.5 * (dbs[k][(i, j)] + dbs[j][(i, k)] - dbs[i][(j, k)]) * v[k])
                        .sum();
                }
            }
            assert_mat_close(&format!("{name} C = Christoffel"), &c, &chr, 1e-6);
        }
    }
}

fn energy(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> f64 {
    dynamics::kinetic_energy(model, data, q, v).unwrap()
        + dynamics::potential_energy(model, data, q).unwrap()
}

#[test]
fn energy_balance_with_friction() {
    let mut rng = SplitMix64::new(4);
    for model in random_models() {
        let mut data = Data::new(&model);
        for _ in 0..3 {
            let (q, v, tau) = state(&model, &mut rng);
            let b = dm(dynamics::crba(&model, &mut data, &q).unwrap());
            let t = dynamics::kinetic_energy(&model, &mut data, &q, &v).unwrap();
            let vv = DVector::from_column_slice(&v);
            assert!((t - 0.5 * vv.dot(&(&b * &vv))).abs() < 1e-10 * t.max(1.0));
            let qdd = dynamics::forward_dynamics_with_friction(&model, &mut data, &q, &v, &tau)
                .unwrap()
                .to_vec();
            let fr = dynamics::friction_torque(&model, &mut data, &v)
                .unwrap()
                .to_vec();
            let power: f64 = v
                .iter()
                .zip(&tau)
                .zip(&fr)
                .map(|((w, t), f)| w * (t - f))
                .sum();
            let dissipated: f64 = v.iter().zip(&fr).map(|(w, f)| w * f).sum();
            assert!(dissipated >= 0.0);
            let h = 1e-6;
            let step = |s: f64| -> (Vec<f64>, Vec<f64>) {
                (
                    q.iter().zip(&v).map(|(a, b)| a + s * b).collect(),
                    v.iter().zip(&qdd).map(|(a, b)| a + s * b).collect(),
                )
            };
            let (qp, vp) = step(h);
            let (qm, vm) = step(-h);
            let de = (energy(&model, &mut data, &qp, &vp) - energy(&model, &mut data, &qm, &vm))
                / (2.0 * h);
            assert!(
                (de - power).abs() < 1e-5 * power.abs().max(1.0),
                "{}: dE/dt {de} vs q̇ᵀ(τ − τ_f) {power}",
                model.name()
            );
        }
    }
}

/// The 3R robot in absolute and in relative angles: B_q = Tᵀ B_θ T, τ_q = Tᵀ τ_θ, q̈ and B⁻¹
/// through the Cholesky path agree with the recursive ones mapped by T.
#[test]
fn absolute_and_relative_coordinates_agree() {
    let mut rel = builtin::description("planar3r-absolute").unwrap();
    rel.description.coordinates = Some(CoordinatesDescription::joint());
    let mut abs = builtin::description("planar3r-absolute").unwrap();
    abs.description.coordinates = Some(CoordinatesDescription::absolute());
    // in a vertical plane, so that gravity works
    let (rel, abs) = (
        rel.description.gravity([0.0, -9.81, 0.0]).build().unwrap(),
        abs.description.gravity([0.0, -9.81, 0.0]).build().unwrap(),
    );
    assert!(!abs.coordinates().is_identity());
    let t = abs.coordinates().matrix.clone();
    let (mut dr, mut da) = (Data::new(&rel), Data::new(&abs));
    let mut rng = SplitMix64::new(5);
    for _ in 0..10 {
        let q: Vec<f64> = (0..3).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let v: Vec<f64> = (0..3).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let a: Vec<f64> = (0..3).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let map = |x: &[f64]| (&t * DVector::from_column_slice(x)).as_slice().to_vec();
        let (th, thd, thdd) = (map(&q), map(&v), map(&a));
        let tau_t = dynamics::rnea(&rel, &mut dr, &th, &thd, &thdd)
            .unwrap()
            .to_vec();
        let tau_q = dynamics::rnea(&abs, &mut da, &q, &v, &a).unwrap().to_vec();
        let want = t.transpose() * DVector::from_column_slice(&tau_t);
        assert_close("τ_q = Tᵀ τ_θ", &tau_q, want.as_slice(), 1e-10);
        let b_t = dm(dynamics::crba(&rel, &mut dr, &th).unwrap());
        let b_q = dm(dynamics::crba(&abs, &mut da, &q).unwrap());
        assert_mat_close("B_q = Tᵀ B_θ T", &b_q, &(t.transpose() * &b_t * &t), 1e-10);
        let c_t = dm(dynamics::coriolis_matrix(&rel, &mut dr, &th, &thd).unwrap());
        let c_q = dm(dynamics::coriolis_matrix(&abs, &mut da, &q, &v).unwrap());
        assert_mat_close("C_q = Tᵀ C_θ T", &c_q, &(t.transpose() * &c_t * &t), 1e-10);
        let g_t = dynamics::gravity_torque(&rel, &mut dr, &th)
            .unwrap()
            .to_vec();
        let g_q = dynamics::gravity_torque(&abs, &mut da, &q)
            .unwrap()
            .to_vec();
        let want = t.transpose() * DVector::from_column_slice(&g_t);
        assert_close("g_q = Tᵀ g_θ", &g_q, want.as_slice(), 1e-10);
        // forward dynamics through the Cholesky path: q̈ recovers a
        let qdd = dynamics::aba(&abs, &mut da, &q, &v, &tau_q).unwrap();
        assert_close("aba in absolute angles", qdd, &a, 1e-9);
        let binv = dm(dynamics::minverse(&abs, &mut da, &q).unwrap());
        assert_mat_close("B_q B_q⁻¹", &(&b_q * binv), &DMatrix::identity(3, 3), 1e-9);
        let e_t = dynamics::kinetic_energy(&rel, &mut dr, &th, &thd).unwrap();
        let e_q = dynamics::kinetic_energy(&abs, &mut da, &q, &v).unwrap();
        assert!((e_t - e_q).abs() < 1e-12);
    }
}

/// A massless moving chain makes B singular: forward dynamics and B⁻¹ fail naming the joint
/// and its links; the static check finds it without a configuration.
#[test]
fn massless_chain_is_reported_by_name() {
    let mut d = random_tree(3, 21);
    // strip the mass of the last body and of every body fixed to it
    let last = d.joints.iter().rposition(|j| j.name == "j3").unwrap();
    let child = d.joints[last].child.clone();
    d.joints.retain(|j| j.parent != child);
    for l in d.links.iter_mut().filter(|l| l.name == child) {
        l.mass = None;
        l.inertia = None;
        l.com = None;
    }
    let model = d.build().unwrap();
    let mut data = Data::new(&model);
    let q = vec![0.1; model.nq()];
    let check = |e: Error| {
        let msg = e.to_string();
        assert!(msg.contains("'j3'") && msg.contains(&child), "{msg}");
        assert!(msg.contains("singular"), "{msg}");
    };
    check(dynamics::aba(&model, &mut data, &q, &q, &q).unwrap_err());
    check(dynamics::minverse(&model, &mut data, &q).unwrap_err());
    check(dynamics::check_mass_distribution(&model).unwrap_err());
    // the other algorithms are still defined
    assert!(dynamics::rnea(&model, &mut data, &q, &q, &q).is_ok());
}

#[test]
fn bad_inputs_are_errors() {
    let model = builtin::load("ur5").unwrap();
    let mut data = Data::new(&model);
    let q = [0.1; 6];
    assert!(matches!(
        dynamics::rnea(&model, &mut data, &q[..5], &q, &q),
        Err(Error::Dimension { .. })
    ));
    assert!(matches!(
        dynamics::aba(
            &model,
            &mut data,
            &q,
            &q,
            &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]
        ),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        dynamics::coriolis_matrix(&model, &mut data, &q, &[1.0; 7]),
        Err(Error::Dimension { .. })
    ));
    assert!(matches!(
        dynamics::rnea(&model, &mut data, &q, &[1e200; 6], &q),
        Err(Error::Numeric(nullspace::NumericError::Overflow { .. }))
    ));
    // overflow is reported, never a silent NaN or ∞: b11 = I1 + I2 + m2 (q2 − d)² overflows
    let rp = builtin::load("rp-line").unwrap();
    let mut data = Data::new(&rp);
    let far = [0.1, 1e200];
    assert!(dynamics::crba(&rp, &mut data, &far).is_err());
    assert!(dynamics::minverse(&rp, &mut data, &far).is_err());
    assert!(dynamics::coriolis_matrix(&rp, &mut data, &far, &[1.0, 1.0]).is_err());
    assert!(dynamics::kinetic_energy(&rp, &mut data, &far, &[1.0, 1.0]).is_err());
    assert!(dynamics::crba(&rp, &mut data, &[0.1, 1.0]).is_ok());
}

/// Armature and damping written in our TOML format reach the dynamics: B gains diag(I_a),
/// the friction term is d ⊙ q̇, and rnea/aba are unchanged by the damping.
#[test]
fn armature_and_damping_from_toml() {
    let base = builtin::load("planar3r").unwrap();
    let text = nullspace::io::toml::model_to_string(&base).unwrap();
    let marked = text.replacen(
        "name = \"joint2\"\n",
        "name = \"joint2\"\narmature = 0.25\ndamping = 0.5\n",
        1,
    );
    assert_ne!(marked, text, "joint2 found in the TOML");
    let model = nullspace::io::toml::parse(&marked, "test")
        .unwrap()
        .build()
        .unwrap();
    let (mut d0, mut d1) = (Data::new(&base), Data::new(&model));
    let (q, v, a) = ([0.3, -0.7, 1.1], [0.4, 0.9, -0.2], [1.0, -2.0, 0.5]);
    let b0 = dm(dynamics::crba(&base, &mut d0, &q).unwrap());
    let b1 = dm(dynamics::crba(&model, &mut d1, &q).unwrap());
    let mut want = b0.clone();
    want[(1, 1)] += 0.25;
    assert_mat_close("B + diag(armature)", &b1, &want, 1e-12);
    let fr = dynamics::friction_torque(&model, &mut d1, &v).unwrap();
    assert_close("friction", fr, &[0.0, 0.45, 0.0], 1e-15);
    let t0 = dynamics::rnea(&base, &mut d0, &q, &v, &a).unwrap().to_vec();
    let t1 = dynamics::rnea(&model, &mut d1, &q, &v, &a)
        .unwrap()
        .to_vec();
    assert_close(
        "rnea: + I_a q̈ only",
        &t1,
        &[t0[0], t0[1] + 0.25 * a[1], t0[2]],
        1e-12,
    );
}

/// The panda URDF's `<dynamics damping="0.003">` is the viscous friction term; the reference
/// rnea/aba (Pinocchio) do not include it, and ours match them (see above).
#[test]
fn urdf_damping_is_the_friction_term() {
    let fx = fixture("urdf_cases_panda.json");
    let model = model_for(&fx["models"][0]);
    let mut data = Data::new(&model);
    let v: Vec<f64> = (0..model.nv()).map(|i| 0.5 - 0.1 * i as f64).collect();
    let want: Vec<f64> = v.iter().map(|w| 0.003 * w).collect();
    let fr = dynamics::friction_torque(&model, &mut data, &v).unwrap();
    assert_close("panda friction", fr, &want, 1e-15);
}

/// The fused B and n equal the separate kernels.
#[test]
fn fused_mass_matrix_and_nonlinear_effects_equal_the_separate_kernels() {
    let mut rng = nullspace::rng::SplitMix64::new(17);
    for seed in 0..3 {
        let model = crate::common::random_tree(8, 300 + seed).build().unwrap();
        let mut data = nullspace::Data::new(&model);
        let q = model.random_configuration(&mut rng);
        let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let b = nullspace::dynamics::crba(&model, &mut data, &q)
            .unwrap()
            .clone();
        let n = nullspace::dynamics::nonlinear_effects(&model, &mut data, &q, &v)
            .unwrap()
            .to_vec();
        let (bf, nf) =
            nullspace::dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap();
        assert!((&b - bf).amax() < 1e-14);
        assert!(n.iter().zip(nf).all(|(a, b)| (a - b).abs() < 1e-14));
    }
}
