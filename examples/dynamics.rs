//! The dynamic model of the exam's RP robot: B(q), c(q, q̇), the Christoffel Coriolis matrix
//! C(q, q̇) (c = C q̇), inverse and forward dynamics, and the energies.
//!
//! `cargo run --example dynamics`

use nullspace::{Data, builtin, dynamics};

/// Runs the example.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = builtin::load("rp-line")?;
    let mut data = Data::new(&model);
    let (q, v, a) = ([0.3, 1.0], [0.7, -0.4], [0.5, 0.1]);
    let b = dynamics::crba(&model, &mut data, &q)?.clone();
    println!("B(q) ={b:.6}");
    let nle = dynamics::nonlinear_effects(&model, &mut data, &q, &v)?.to_vec();
    let g = dynamics::gravity_torque(&model, &mut data, &q)?.to_vec();
    println!(
        "c(q, q̇) = {:.6?} (horizontal plane: g = {:.1?})",
        [nle[0] - g[0], nle[1] - g[1]],
        g
    );
    let c = dynamics::coriolis_matrix(&model, &mut data, &q, &v)?.clone();
    println!("C(q, q̇) ={c:.6}");
    let tau = dynamics::rnea(&model, &mut data, &q, &v, &a)?.to_vec();
    println!("τ = B q̈ + c + g = {tau:.6?}");
    let qdd = dynamics::aba(&model, &mut data, &q, &v, &tau)?.to_vec();
    println!("forward dynamics gives back q̈ = {qdd:.6?}");
    println!(
        "kinetic energy {:.6} J, potential energy {:.6} J",
        dynamics::kinetic_energy(&model, &mut data, &q, &v)?,
        dynamics::potential_energy(&model, &mut data, &q)?
    );
    Ok(())
}
