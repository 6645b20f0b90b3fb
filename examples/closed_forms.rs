//! Closed forms of the exam's RP robot: B(q), c(q, q̇), A, Ȧ and the dynamically consistent
//! pseudoinverse A_B# derived symbolically (each checked against the numeric algorithms to
//! 1e-12 while it is derived), printed as text and LaTeX, evaluated at a state, and the
//! exam's printed denominator of A_B# compared with the derived one.
//!
//! `cargo run --example closed_forms`

use nullspace::io::scenario;
use nullspace::symbolic::poly::Point;
use nullspace::symbolic::render::{Style, render};
use nullspace::symbolic::{Derivation, Options, What, output};

/// Runs the example.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sc = scenario::load("builtin:ex2", &[])?;
    let options = Options {
        what: What::parse("dynamics,constraints")?,
        ..Options::default()
    };
    let mut d = Derivation::new(&nullspace::io::derive_input::from_scenario(&sc), &options)?;
    for name in ["B", "c", "A", "Ȧ", "A_B#"] {
        let q = d.quantity(name).ok_or("missing quantity")?;
        print!("{}", output::quantity_text(&d, q, 100));
    }
    // the values at a state on the line x = k
    let point = Point {
        q: sc.initial_q.clone(),
        v: sc.initial_v.clone(),
        parameters: d.symbols.parameter_values.clone(),
    };
    let pinv = d.evaluate(d.quantity("A_B#").ok_or("missing A_B#")?, &point);
    println!("A_B# at q = {:?}: {:?}", sc.initial_q, pinv.as_slice());
    // the exam's printed denominator, against the derived one
    let derived = d
        .quantity("A_B#")
        .ok_or("missing A_B#")?
        .value
        .denominator
        .clone();
    let (diff, tree) = d.difference("I1 + I2 + m2*q2^2 + m2*d*(d - 2*q2)*cos(q1)^2", &derived)?;
    assert!(!diff.is_zero());
    println!(
        "exam's printed denominator − derived = {}",
        render(&tree, &d.symbols, Style::Text)
    );
    let b = d.quantity("B").ok_or("missing B")?;
    println!(
        "B in LaTeX: {}",
        render(&b.entries[0], &d.symbols, Style::Latex)
    );
    Ok(())
}
