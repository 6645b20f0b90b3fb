//! The library's integration tests: one binary, one module per topic.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
mod constraints;
mod derive_trust;
mod dynamics;
mod hostile_input;
mod identities;
mod ik;
mod ik_scenario;
mod loading;
mod outputs_runs;
mod priority;
mod reference;
mod robustness;
mod simulation;
mod singularity_labels;
mod sns;
mod sns_acc;
mod symbolic;
mod vendor_loading;
