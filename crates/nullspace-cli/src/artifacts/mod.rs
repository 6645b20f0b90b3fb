//! Artifacts: the report data the commands and the demo share, computed from the library
//! and written as CSV, JSON and text (a run's outcome and limits, the hierarchical QP's
//! levels).

pub mod hqp;
pub mod runs;
