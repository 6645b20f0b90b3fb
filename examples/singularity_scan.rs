//! A singularity scan of the exam's 3R robot: along q3 with q1, q2 fixed, the classification
//! of the two-task stack changes where the third link turns vertical (cos q3 = 0): regular,
//! near singular, algorithmic singular on the line itself, near singular, regular.
//!
//! `cargo run --example singularity_scan`

use nalgebra::Vector3;
use nullspace::singularity::{self, AnalysisSettings, SingularityKind};
use nullspace::tasks::{Stack, Task, TaskKind};
use nullspace::{Data, builtin};

/// Runs the example.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = builtin::load("planar3r-absolute")?;
    let p = Task::new(
        "p",
        TaskKind::Position {
            frame: model.frame_id("ee")?,
            point: Vector3::zeros(),
            components: vec![0, 1],
        },
    );
    let ya = Task::new(
        "y_a",
        TaskKind::Position {
            frame: model.frame_id("point_a")?,
            point: Vector3::zeros(),
            components: vec![1],
        },
    );
    let stack = Stack::sequential(&model, vec![p, ya])?;
    let (mut data, mut state) = (Data::new(&model), stack.state(&model));
    let (q1, q2) = (
        std::f64::consts::FRAC_PI_6,
        2.0 * std::f64::consts::FRAC_PI_3,
    );
    // the near-singular class (condition number above 1/ρ = 20) shows the locus as a band
    let settings = AnalysisSettings {
        near_singular_ratio: 0.05,
        ..Default::default()
    };
    let mut previous: Option<SingularityKind> = None;
    for k in 0..=360 {
        let q3 = -std::f64::consts::PI + k as f64 * std::f64::consts::PI / 180.0;
        stack.evaluate(&model, &mut data, &mut state, &[q1, q2, q3], None)?;
        let a = singularity::analyze(&stack, &state, &settings)?;
        let kind = a.classification.kind;
        if previous != Some(kind) {
            println!(
                "q3 = {q3:+.3} rad: {} (det J_E = {:+.4})",
                a.classification.description,
                a.extended.det.unwrap_or(0.0)
            );
            previous = Some(kind);
        }
    }
    Ok(())
}
