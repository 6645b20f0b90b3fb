//! One module per subcommand, each thin: its arguments, validated, passed to the library,
//! and the results written through [`crate::artifacts`] and [`crate::render`]. No command
//! module imports another (shared pieces live in those two, the demo in [`crate::demo`]).

pub mod analyze;
pub mod bench;
pub mod constrained;
pub mod convert;
pub mod demo;
pub mod derive;
pub mod dynamics;
pub mod eval;
pub mod ik;
pub mod info;
pub mod report;
pub mod simulate;
pub mod singularities;
pub mod solve;
