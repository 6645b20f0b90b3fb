//! One module per subcommand.

pub mod bench;
pub mod convert;
pub mod demo;
pub mod dynamics;
pub mod eval;
pub mod info;
