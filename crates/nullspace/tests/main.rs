//! The library's integration tests: one binary, one module per topic.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
mod constraints;
mod dynamics;
mod identities;
mod loading;
mod priority;
mod reference;
mod robustness;
mod simulation;
mod sns;
mod symbolic;
mod vendor_loading;
