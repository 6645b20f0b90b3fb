//! The public spatial algebra (`spatial::{Motion, Force, SpatialInertia, Transform}`): the
//! identities that make it one algebra (Featherstone 2008, ch. 2), on seeded random values,
//! and the dynamics kernels agreeing with it.

use nalgebra::{Matrix3, Vector3};
use nullspace::spatial::{Force, Motion, SpatialInertia, Transform, rotation_about_axis};
use nullspace::{Data, builtin, dynamics, kinematics};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn v3(&mut self) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next())
    }
    fn motion(&mut self) -> Motion {
        Motion::new(self.v3(), self.v3())
    }
    fn force(&mut self) -> Force {
        Force::new(self.v3(), self.v3())
    }
    fn transform(&mut self) -> Transform {
        let axis = self.v3().normalize();
        Transform::new(rotation_about_axis(&axis, 3.0 * self.next()), self.v3())
    }
    fn inertia(&mut self) -> SpatialInertia {
        let a = Matrix3::from_fn(|_, _| self.next());
        SpatialInertia {
            mass: 1.0 + self.next().abs(),
            com: self.v3(),
            inertia_com: a * a.transpose() + Matrix3::identity() * 0.1,
        }
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn cross_products_are_dual_and_power_is_frame_free() {
    let mut r = Rng(0x2545_F491_4F6C_DD1D);
    for _ in 0..200 {
        let (m, m2, f, x) = (r.motion(), r.motion(), r.force(), r.transform());
        // m · (m2 ×* f) = −(m2 × m) · f
        assert!(close(m.dot(&m2.cross_force(&f)), -m2.cross(&m).dot(&f)));
        // m × m = 0, m ×* is a derivation of the pairing
        assert!(m.cross(&m).to6().norm() < 1e-15);
        // power does not depend on the frame: (X m)·(X* f) = m·f
        assert!(close(x.act_motion(&m).dot(&x.act_force(&f)), m.dot(&f)));
        // X (m × m2) = (X m) × (X m2): the cross product is frame-covariant
        let lhs = x.act_motion(&m.cross(&m2)).to6();
        let rhs = x.act_motion(&m).cross(&x.act_motion(&m2)).to6();
        assert!((lhs - rhs).norm() < 1e-12);
        // X⁻¹ X = 1
        let back = x.inverse().act_motion(&x.act_motion(&m)).to6();
        assert!((back - m.to6()).norm() < 1e-12);
        // composition: (X1 X2) m = X1 (X2 m)
        let x2 = r.transform();
        let lhs = (x * x2).act_force(&f).to6();
        let rhs = x.act_force(&x2.act_force(&f)).to6();
        assert!((lhs - rhs).norm() < 1e-12);
    }
}

#[test]
fn inertia_transforms_with_motion_and_force() {
    let mut r = Rng(0x9E37_79B9_7F4A_7C15);
    for _ in 0..200 {
        let (i, m, x) = (r.inertia(), r.motion(), r.transform());
        // X* (I m) = (X I) (X m), with X I the inertia rewritten in the parent frame
        let lhs = x.act_force(&i.apply(&m)).to6();
        let rhs = i.transformed(&x).apply(&x.act_motion(&m)).to6();
        assert!((lhs - rhs).norm() < 1e-11, "{}", (lhs - rhs).norm());
        // the matrix form is the same map, symmetric, and the kinetic energy is positive
        let mat = i.matrix();
        assert!((mat * m.to6() - i.apply(&m).to6()).norm() < 1e-12);
        assert!((mat - mat.transpose()).norm() < 1e-14);
        assert!(m.dot(&i.apply(&m)) > 0.0);
        // inertias add as their maps do
        let j = r.inertia();
        let sum = i.combined(&j).apply(&m).to6();
        assert!((sum - (i.apply(&m).to6() + j.apply(&m).to6())).norm() < 1e-11);
    }
}

/// The kinetic energy of the dynamics equals ½ Σ vᵀ I v computed with the public algebra from
/// the frame velocities the kinematics reports.
#[test]
fn dynamics_energy_matches_the_public_algebra() {
    let model = builtin::load("ur5").unwrap();
    let mut data = Data::new(&model);
    let q = [0.3, -0.7, 1.1, 0.2, -0.4, 0.9];
    let v = [0.5, -0.2, 0.3, 0.8, -0.6, 0.1];
    let t = dynamics::kinetic_energy(&model, &mut data, &q, &v).unwrap();
    kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
    let mut sum = 0.0;
    for b in 1..model.n_bodies() {
        let world_from_body = *data.world_from_body(b).unwrap();
        let body = &model.bodies()[b];
        // body twist in world axes at the world origin, by finite differences of placements
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a - h * b).collect();
        let mut d2 = Data::new(&model);
        kinematics::forward_kinematics(&model, &mut d2, &qp).unwrap();
        let xp = *d2.world_from_body(b).unwrap();
        kinematics::forward_kinematics(&model, &mut d2, &qm).unwrap();
        let xm = *d2.world_from_body(b).unwrap();
        let rdot = (xp.rotation - xm.rotation) / (2.0 * h);
        let w = rdot * world_from_body.rotation.transpose();
        let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        let pdot = (xp.translation - xm.translation) / (2.0 * h);
        // velocity of the body point at the world origin: ṗ − ω × p
        let twist = Motion::new(pdot - omega.cross(&world_from_body.translation), omega);
        let world_inertia = body.inertia.transformed(&world_from_body);
        sum += 0.5 * twist.dot(&world_inertia.apply(&twist));
    }
    assert!((sum - t).abs() < 1e-7 * (1.0 + t), "{sum} vs {t}");
}
