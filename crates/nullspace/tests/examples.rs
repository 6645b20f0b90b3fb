//! Every Rust example in `examples/` runs to completion: each is compiled here as a module and
//! its `main` called.

#![allow(missing_docs, clippy::unwrap_used)]

#[path = "../../../examples/closed_forms.rs"]
mod closed_forms;
#[path = "../../../examples/constrained_simulation.rs"]
mod constrained_simulation;
#[path = "../../../examples/dynamics.rs"]
mod dynamics;
#[path = "../../../examples/fk_jacobians_urdf.rs"]
mod fk_jacobians_urdf;
#[path = "../../../examples/four_bar.rs"]
mod four_bar;
#[path = "../../../examples/singularity_scan.rs"]
mod singularity_scan;
#[path = "../../../examples/task_priority_loop.rs"]
mod task_priority_loop;

#[test]
fn every_example_runs() {
    fk_jacobians_urdf::main().unwrap();
    task_priority_loop::main().unwrap();
    singularity_scan::main().unwrap();
    dynamics::main().unwrap();
    constrained_simulation::main().unwrap();
    four_bar::main().unwrap();
    closed_forms::main().unwrap();
}
