//! Issue 16 §2 (kernels): on a model with a multi-DoF joint, the 1-DoF joints run the scalar
//! (one-column) recursion of the fixed-base ABA and B⁻¹, not the `k × k` block code with
//! `k = 1`.
//!
//! The check: UR5 on the fixed root plus a free body on its own free-flyer, also from the
//! root. The two root subtrees are independent (B⁻¹ is block-diagonal over them), so UR5's
//! part of the mixed model's ABA and B⁻¹ must be, bit for bit, what the all-1-DoF UR5 alone
//! gives (the block code with `k = 1` factors `D = √D √D` and differs in the last bits).

use nullspace::model::description::{JointDescription, JointType, LinkDescription};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, builtin, dynamics};

/// UR5 alone, and UR5 with a free body on a free-flyer from UR5's root link.
fn ur5_and_mixed() -> (Model, Model) {
    let description = builtin::description("ur5").unwrap().description;
    let root = description.links[0].name.clone();
    let mixed = description
        .clone()
        .link(LinkDescription::new("free_body").inertial(
            1.3,
            [0.02, -0.01, 0.05],
            [0.02, 0.001, 0.0, 0.03, -0.002, 0.025],
        ))
        .joint(JointDescription::new(
            "free_root",
            JointType::Floating,
            root,
            "free_body",
        ));
    (description.build().unwrap(), mixed.build().unwrap())
}

#[test]
fn one_dof_joints_beside_a_free_flyer_run_the_scalar_aba_and_minverse() {
    let (ur5, mixed) = ur5_and_mixed();
    assert!(ur5.is_euclidean() && !mixed.is_euclidean());
    assert_eq!(mixed.nv(), ur5.nv() + 6);
    // per UR5 joint: (q, v index in the mixed model), (q, v index in UR5)
    let pairs: Vec<((usize, usize), (usize, usize))> = ur5
        .joints()
        .iter()
        .map(|j| {
            let m = mixed.joints().iter().find(|m| m.name == j.name).unwrap();
            ((m.idx_q, m.idx_v), (j.idx_q, j.idx_v))
        })
        .collect();
    let (mut du, mut dm) = (Data::new(&ur5), Data::new(&mixed));
    let mut rng = SplitMix64::new(26);
    for _ in 0..5 {
        let qm = mixed.random_configuration(&mut rng);
        let vm: Vec<f64> = (0..mixed.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let tm: Vec<f64> = (0..mixed.nv()).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let mut qp = vec![0.0; ur5.nq()];
        let (mut vp, mut tp) = (vec![0.0; ur5.nv()], vec![0.0; ur5.nv()]);
        for &((iq, iv), (jq, jp)) in &pairs {
            qp[jq] = qm[iq];
            vp[jp] = vm[iv];
            tp[jp] = tm[iv];
        }
        let alone = dynamics::aba(&ur5, &mut du, &qp, &vp, &tp)
            .unwrap()
            .to_vec();
        let beside = dynamics::aba(&mixed, &mut dm, &qm, &vm, &tm).unwrap();
        for &((_, iv), (_, jp)) in &pairs {
            assert_eq!(
                beside[iv].to_bits(),
                alone[jp].to_bits(),
                "aba, column {jp}"
            );
        }
        let alone = dynamics::minverse(&ur5, &mut du, &qp).unwrap().clone();
        let beside = dynamics::minverse(&mixed, &mut dm, &qm).unwrap();
        for &((_, r), (_, rp)) in &pairs {
            for &((_, c), (_, cp)) in &pairs {
                assert_eq!(
                    beside[(r, c)].to_bits(),
                    alone[(rp, cp)].to_bits(),
                    "minverse ({rp}, {cp})"
                );
            }
        }
    }
}
