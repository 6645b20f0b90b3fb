//! A fixed-count driver for instruction counting: runs one kernel `N` times on `N` random
//! states (cycling through 64) of a model, so that `valgrind --tool=callgrind` gives
//! deterministic instruction counts (`nullspace bench` calibrates its batches by wall time,
//! so its call counts vary). `scripts/callgrind-kernels.sh` runs it twice (N and 2N calls)
//! and prints the instructions per call from the difference, which cancels the set-up.
//!
//! Run: `cargo run --release -p nullspace --example callgrind_kernels KERNEL MODEL N [ROOT]`,
//! with KERNEL one of `fk fk_frames jacobians frame_jacobian drift rnea crba nle gravity aba
//! minv coriolis_matrix energy`, MODEL a URDF, a TOML file or `builtin:NAME`, ROOT `fixed`
//! (the default) or `free-flyer` (the model on a free-flyer root joint).
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model, dynamics};
use std::hint::black_box;

const KERNELS: &[&str] = &[
    "fk",
    "fk_frames",
    "jacobians",
    "frame_jacobian",
    "drift",
    "rnea",
    "crba",
    "nle",
    "gravity",
    "aba",
    "minv",
    "coriolis_matrix",
    "energy",
];

/// One call of `kernel` at state `x = [q (nq), v, a, τ (nv each)]`.
fn call(kernel: &str, m: &Model, d: &mut Data, x: &[f64], j: &mut nalgebra::Matrix6xX<f64>) {
    let (nq, n) = (m.nq(), m.nv());
    let (q, v, a, t) = (
        &x[..nq],
        &x[nq..nq + n],
        &x[nq + n..nq + 2 * n],
        &x[nq + 2 * n..],
    );
    let frame = nullspace::model::FrameId(m.frames().len() - 1);
    let _ = match kernel {
        "fk" => kinematics::forward_kinematics(m, d, q),
        "fk_frames" => kinematics::forward_kinematics(m, d, q)
            .and_then(|_| kinematics::update_frame_placements(m, d)),
        "jacobians" => kinematics::compute_joint_jacobians(m, d, q),
        "frame_jacobian" => kinematics::compute_joint_jacobians(m, d, q).and_then(|_| {
            kinematics::frame_jacobian(m, d, frame, ReferenceFrame::LocalWorldAligned, j)
        }),
        "drift" => kinematics::compute_velocities_and_drift(m, d, q, v),
        "rnea" => dynamics::rnea(m, d, q, v, a).map(|_| ()),
        "crba" => dynamics::crba(m, d, q).map(|_| ()),
        "nle" => dynamics::nonlinear_effects(m, d, q, v).map(|_| ()),
        "gravity" => dynamics::gravity_torque(m, d, q).map(|_| ()),
        "aba" => dynamics::aba(m, d, q, v, t).map(|_| ()),
        "minv" => dynamics::minverse(m, d, q).map(|_| ()),
        "coriolis_matrix" => dynamics::coriolis_matrix(m, d, q, v).map(|_| ()),
        "energy" => dynamics::kinetic_energy(m, d, q, v).map(|_| ()),
        _ => Ok(()),
    };
    black_box(&*d);
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (kernel, model, n, root) = match args.as_slice() {
        [k, m, n] => (k, m, n, "fixed"),
        [k, m, n, r] if r == "fixed" || r == "free-flyer" => (k, m, n, r.as_str()),
        _ => {
            return Err(format!(
                "usage: callgrind_kernels KERNEL MODEL N [fixed|free-flyer] (KERNEL: {})",
                KERNELS.join(" ")
            )
            .into());
        }
    };
    if !KERNELS.contains(&kernel.as_str()) {
        return Err(format!("unknown kernel '{kernel}' (known: {})", KERNELS.join(" ")).into());
    }
    let n: usize = n.parse()?;
    let description = nullspace::io::load_description(model)?.description;
    let m = if root == "free-flyer" {
        description.floating_root().build()?
    } else {
        description.build()?
    };
    let mut rng = SplitMix64::new(1);
    let states: Vec<Vec<f64>> = (0..64)
        .map(|_| {
            let mut x = m.random_configuration(&mut rng);
            x.extend((0..3 * m.nv()).map(|_| rng.uniform(-1.0, 1.0)));
            x
        })
        .collect();
    let mut d = Data::new(&m);
    let mut j = nalgebra::Matrix6xX::zeros(m.nv());
    for k in 0..n {
        call(
            kernel,
            &m,
            &mut d,
            black_box(&states[k % states.len()]),
            &mut j,
        );
    }
    Ok(())
}
