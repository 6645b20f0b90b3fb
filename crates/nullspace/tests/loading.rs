//! Loading models: round trips, locking, mimic joints, and clear errors on bad input.

use crate::common::*;
use nullspace::io;

#[test]
fn placeholder_compiles() {
    let _ = io::load_model(&repo_path("examples/urdf/ur5_robot.urdf")).unwrap();
}
