//! Artifacts: the report data the commands and the demo share, computed from the library
//! and written as CSV, JSON and text. A command module reads its arguments, calls the
//! library and these; no command imports another.

pub mod analysis;
pub mod clik;
pub mod constrained;
pub mod derivation;
pub mod hqp;
pub mod runs;
pub mod simulation;
pub mod singularity_map;
