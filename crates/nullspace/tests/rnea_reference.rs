//! RNEA, the nonlinear effects and gravity against a straightforward reference: the
//! recursion of Featherstone 2008 (§5.3) in world coordinates with every body's 6×6 spatial
//! inertia formed explicitly (`SpatialInertia::transformed(world_from_body).matrix()`, about
//! the world origin) and every motion-subspace column carried from the joint frame to the
//! world (`X S`), mapped from and to q with the coordinate map `T`.
//!
//! The kernels never form the world inertia (the centre-of-mass Newton–Euler form of
//! `dynamics/rnea.rs`): they must agree to 1e-12 relative on random states of every shipped
//! model (builtin, example URDFs, the multi-DoF models of `tests/data/joints`, those on a
//! free-flyer root, random trees with armature), whether the `Data` is fresh or reused; the
//! fused `B` and `n` equal `crba` and `nonlinear_effects`.

use crate::common::{assert_close, random_tree, repo_path};
use nalgebra::{DMatrix, DVector, Vector6};
use nullspace::model::description::Scalar;
use nullspace::rng::SplitMix64;
use nullspace::spatial::{Force, Motion};
use nullspace::{Data, Model, builtin, dynamics, io, kinematics};

/// The multi-DoF models of `ffdyn7` (the joint TOMLs, Talos and Solo12 on a free-flyer root,
/// the arms fixed and floating), the other builtin models fixed and floating, the example
/// URDFs, and random trees with armature.
fn models() -> Vec<(String, Model)> {
    let mut out = crate::ffdyn7::models();
    for name in ["planar3r-absolute", "rp-line", "planar3r"] {
        let d = builtin::description(name).unwrap().description;
        out.push((name.to_string(), d.clone().build().unwrap()));
        out.push((format!("{name}_ff"), d.floating_root().build().unwrap()));
    }
    for file in ["ur5_robot.urdf", "solo12.urdf", "planar3r.urdf"] {
        let loaded = io::load_description(&repo_path(&format!("examples/urdf/{file}"))).unwrap();
        out.push((file.to_string(), loaded.description.build().unwrap()));
    }
    for (n, seed) in [(1, 31), (4, 32), (9, 33), (15, 34)] {
        let mut d = random_tree(n, seed);
        let mut rng = SplitMix64::new(seed + 500);
        for j in d.joints.iter_mut() {
            if rng.below(2) == 0 {
                j.armature = Some(Scalar::Number(rng.uniform(0.0, 0.3)));
            }
        }
        out.push((format!("random_tree_{n}"), d.build().unwrap()));
    }
    out
}

/// `θ̇ = T x` (the identity map when the coordinates are the joints' own).
fn to_theta(model: &Model, x: &[f64]) -> Vec<f64> {
    let c = model.coordinates();
    if c.is_identity() {
        x.to_vec()
    } else {
        (&c.matrix * DVector::from_column_slice(x))
            .as_slice()
            .to_vec()
    }
}

fn to6(f: &Force) -> Vector6<f64> {
    Vector6::new(f.lin.x, f.lin.y, f.lin.z, f.ang.x, f.ang.y, f.ang.z)
}

/// The reference `τ = Tᵀ τ_θ` of RNEA at `(q, v, a)`, gravity included.
fn reference(model: &Model, q: &[f64], v: &[f64], a: &[f64]) -> Vec<f64> {
    let mut data = Data::new(model);
    kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let placements = data.body_placements().to_vec();
    let (dth, ddth) = (to_theta(model, v), to_theta(model, a));
    let nb = model.n_bodies();
    let g = model.gravity();
    let mut vel = vec![Motion::new(g * 0.0, g * 0.0); nb];
    let mut acc = vec![Motion::new(-g, g * 0.0); nb];
    let mut force = vec![Force::new(g * 0.0, g * 0.0); nb];
    let mut columns: Vec<Vec<(usize, Motion)>> = vec![Vec::new(); nb];
    for b in 1..nb {
        let joint = &model.joints()[b - 1];
        let x = &placements[b];
        let (mut vb, mut ab) = (vel[joint.parent], acc[joint.parent]);
        let mut vj = Motion::new(g * 0.0, g * 0.0);
        for k in 0..joint.model.nv() {
            let s6 = joint.model.motion_subspace(k);
            let local = Motion::from6(&Vector6::from_column_slice(&s6));
            let s = x.act_motion(&local);
            let c = joint.idx_v + k;
            vj = vj.add(&s.scaled(dth[c]));
            ab = ab.add(&s.scaled(ddth[c]));
            columns[b].push((c, s));
        }
        vb = vb.add(&vj);
        ab = ab.add(&vb.cross(&vj));
        let inertia = model.bodies()[b].inertia.transformed(x).matrix();
        let momentum = Force::from6(&(inertia * vb.to6()));
        force[b] = Force::from6(&(inertia * ab.to6())).add(&vb.cross_force(&momentum));
        vel[b] = vb;
        acc[b] = ab;
    }
    let mut tau_theta = vec![0.0; dth.len()];
    for b in (1..nb).rev() {
        let joint = &model.joints()[b - 1];
        for (c, s) in &columns[b] {
            tau_theta[*c] = s.to6().dot(&to6(&force[b])) + joint.armature * ddth[*c];
        }
        let p = joint.parent;
        force[p] = force[p].add(&force[b]);
    }
    let c = model.coordinates();
    if c.is_identity() {
        tau_theta
    } else {
        let t: &DMatrix<f64> = &c.matrix;
        (t.transpose() * DVector::from_vec(tau_theta))
            .as_slice()
            .to_vec()
    }
}

/// `|got − want| ≤ 1e-12 · max(1, |want|∞)`.
#[track_caller]
fn assert_rel(what: &str, got: &[f64], want: &[f64]) {
    let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    assert_close(what, got, want, 1e-12 * scale);
}

#[test]
fn rnea_nle_and_gravity_match_the_world_inertia_reference_on_every_model() {
    let mut rng = SplitMix64::new(20_261_218);
    for (name, model) in models() {
        let mut reused = Data::new(&model);
        let zero = vec![0.0; model.nv()];
        for k in 0..5 {
            let q = model.random_configuration(&mut rng);
            let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let a: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-4.0, 4.0)).collect();
            let what = |kernel: &str| format!("{name} state {k}: {kernel}");
            let mut fresh = Data::new(&model);
            for data in [&mut fresh, &mut reused] {
                let tau = dynamics::rnea(&model, data, &q, &v, &a).unwrap().to_vec();
                assert_rel(&what("rnea"), &tau, &reference(&model, &q, &v, &a));
                let nle = dynamics::nonlinear_effects(&model, data, &q, &v)
                    .unwrap()
                    .to_vec();
                assert_rel(&what("nle"), &nle, &reference(&model, &q, &v, &zero));
                let grav = dynamics::gravity_torque(&model, data, &q).unwrap().to_vec();
                assert_rel(
                    &what("gravity"),
                    &grav,
                    &reference(&model, &q, &zero, &zero),
                );
                let b = dynamics::crba(&model, data, &q).unwrap().clone();
                let (fused_b, fused_n) =
                    dynamics::mass_matrix_and_nonlinear_effects(&model, data, &q, &v).unwrap();
                assert_rel(&what("fused nle"), fused_n, &nle);
                assert_rel(&what("fused B"), fused_b.as_slice(), b.as_slice());
            }
        }
    }
}
