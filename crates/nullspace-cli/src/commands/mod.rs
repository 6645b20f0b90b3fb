//! One module per subcommand.

pub mod analyze;
pub mod bench;
pub mod bench_suites;
pub mod constrained;
pub mod convert;
pub mod demo;
pub mod demo_constrained;
pub mod demo_derive;
pub mod demo_priority;
pub mod derive;
pub mod dynamics;
pub mod eval;
pub mod ik;
pub mod info;
pub mod report;
pub mod simulate;
pub mod singularities;
pub mod solve;
pub mod solve_hqp;
