//! The exam's exercise 2: the RP robot with its end-effector on the line x = k, simulated for
//! 2 s from the scenario `examples/seed/ex2_rp_line.toml` (built in as `builtin:ex2`).
//!
//! `cargo run --example constrained_simulation`

use nullspace::io::scenario;

/// Runs the example.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    // parameters can be overridden, as --param does on the command line
    let sc = scenario::load("builtin:ex2", &[("k".to_string(), 0.9)])?;
    let result = nullspace::io::run::simulate(&sc, &mut |_| {})?;
    let s = &result.summary;
    println!(
        "{:?}: max |h| = {:.2e}, max |A q̇| = {:.2e}, {} steps",
        s.outcome, s.max_h, s.max_a_qdot, s.steps
    );
    for sample in result.samples.iter().step_by(50) {
        println!(
            "t = {:.2} s  q = ({:+.4}, {:.4})  x_ee = q2 cos q1 = {:.9}  λ = {:+.5}",
            sample.t,
            sample.q[0],
            sample.q[1],
            sample.q[1] * sample.q[0].cos(),
            sample.lambda[0]
        );
    }
    Ok(())
}
