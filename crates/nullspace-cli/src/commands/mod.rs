//! One module per subcommand.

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
