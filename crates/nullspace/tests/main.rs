//! The library's integration tests: one binary, one module per topic.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod acc_limits;
mod clik_limits;
mod com_polygon;
mod common;
mod constraints;
mod derive_trust;
mod dynamics;
mod errors;
mod features;
mod floating;
mod hostile_input;
mod hqp;
mod hqp_scenarios;
mod identities;
mod ik;
mod ik_scenario;
mod inequality_tasks;
mod joints;
mod joints2;
mod linalg;
mod loading;
mod manifold;
mod outputs_runs;
mod planar;
mod priority;
mod pycore;
mod reference;
mod robustness;
mod simulation;
mod singularity_labels;
mod sns;
mod sns_acc;
mod sns_speed;
mod spatial_algebra;
mod split;
mod symbolic;
mod vendor_loading;
mod view3d;
