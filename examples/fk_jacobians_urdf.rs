//! Forward kinematics and Jacobians from a URDF: the Franka Emika Panda with its fingers
//! locked, the pose of its tool frame and its 6×7 Jacobian in the three reference frames.
//!
//! `cargo run --example fk_jacobians_urdf`

use nalgebra::Matrix6xX;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::{Data, builtin};

/// Runs the example.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    // the URDF text is built in; io::load_model("path/to/robot.urdf") reads a file
    let mut loaded = builtin::description("panda")?;
    loaded.description = loaded
        .description
        .clone()
        .lock("panda_finger_joint1", 0.0)
        .lock("panda_finger_joint2", 0.0);
    let model = loaded.build()?;
    println!(
        "{}: {} coordinates ({})",
        model.name(),
        model.nq(),
        model.coordinate_names().join(", ")
    );
    let mut data = Data::new(&model); // every buffer, once
    let q = [0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8];
    kinematics::compute_joint_jacobians(&model, &mut data, &q)?;
    let tcp = model.frame_id("panda_hand_tcp")?;
    let pose = kinematics::frame_placement(&model, &data, tcp)?;
    println!("tool position {:.4?} m", pose.translation.as_slice());
    let mut j = Matrix6xX::zeros(model.nv());
    for rf in [
        ReferenceFrame::LocalWorldAligned,
        ReferenceFrame::World,
        ReferenceFrame::Local,
    ] {
        kinematics::frame_jacobian(&model, &mut data, tcp, rf, &mut j)?;
        println!("{rf:?} Jacobian, rows [linear; angular]:{j:.4}");
    }
    Ok(())
}
