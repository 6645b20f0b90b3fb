//! Closed-form expressions: the formulas the exam asks for, derived for any chain of
//! revolute and prismatic joints in our formats (`nullspace derive`).
//!
//! The pipeline:
//!
//! 1. [`chain`] builds the robot in closed form from the model's description — placements,
//!    Jacobians `∂p/∂q`, `B(q)`, the Christoffel symbols, `g(q)` — as canonical
//!    polynomials ([`poly`]) in the coordinates, their rates, the named parameters and the
//!    sines and cosines of the angles;
//! 2. [`derive`](mod@derive) assembles the quantities of a [`DerivationInput`] ([`input`]:
//!    the typed model, stack and constraints, with the numbers written as expressions):
//!    task Jacobians, `det J_E`, projected Jacobians, dynamics, constraints with `A_B#`,
//!    with division-free [`matrix`]
//!    algebra and checks each one numerically against the library's algorithms to 1e-12;
//! 3. [`simplify`] turns each into a readable form (angle sums, common factors, perfect
//!    squares), and [`output`] prints it as text, LaTeX, Rust or Python.
//!
//! ```
//! use nullspace::symbolic;
//! let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
//! let d = symbolic::Derivation::new(&input, &symbolic::Options::default()).unwrap();
//! let b = d.quantities.iter().find(|q| q.name == "B").unwrap();
//! let text = symbolic::output::quantity_text(&d, b, 100);
//! assert!(text.contains("I1 + I2 + m2 (q2 - d)²"), "{text}");
//! ```
//!
//! Why not an e-graph (egg)? The canonical form already collects like terms and decides
//! equality exactly (`sin² + cos² = 1` is built in), which a node-limited e-graph cannot
//! promise; the display rewrites are few and deterministic. Where simplification stops is
//! stated in [`simplify`].

pub mod chain;
pub mod convert;
pub mod derive;
mod features;
pub mod input;
pub mod matrix;
pub mod output;
pub mod poly;
pub mod readback;
pub mod render;
pub mod simplify;

pub use derive::{Derivation, Options, Quantity, What};
pub use input::{DerivationConstraint, DerivationInput, SymbolicTerms};
