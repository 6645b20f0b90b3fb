//! The task-priority loop of the exam's exercise 1: closed-loop inverse kinematics of the 3R
//! robot with the end-effector position on top and the height of link 2's end-point below,
//! by the exact pseudoinverse (the exam's eq. (4)), for one second at 1 kHz.
//!
//! `cargo run --example task_priority_loop`

use nalgebra::Vector3;
use nullspace::redundancy::{PrioritySettings, PrioritySolver};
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
    )
    .with_target(vec![1.2, 1.4]);
    let ya = Task::new(
        "y_a",
        TaskKind::Position {
            frame: model.frame_id("point_a")?,
            point: Vector3::zeros(),
            components: vec![1],
        },
    )
    .with_target(vec![1.6]);
    let stack = Stack::sequential(&model, vec![p, ya])?;
    // built once: nothing below allocates
    let mut data = Data::new(&model);
    let mut state = stack.state(&model);
    let mut solver =
        PrioritySolver::new(model.nv(), &stack.level_dims(), PrioritySettings::default())?;
    let mut q = vec![
        std::f64::consts::FRAC_PI_6,
        2.0 * std::f64::consts::FRAC_PI_3,
        -std::f64::consts::FRAC_PI_4,
    ];
    let mut qdot = vec![0.0; 3];
    let (dt, gain) = (1e-3, 10.0);
    let mut rhs = vec![vec![0.0; 2], vec![0.0; 1]];
    for step in 0..=1000 {
        stack.evaluate(&model, &mut data, &mut state, &q, None)?;
        for (t, r) in rhs.iter_mut().enumerate() {
            for (i, x) in r.iter_mut().enumerate() {
                *x = gain * state.errors[t][i]; // ẋ = K e toward the targets
            }
        }
        solver.load_stack(&stack, &state, &rhs)?;
        solver.solve(&mut qdot)?;
        if step % 250 == 0 {
            solver.refine_sigma_min(); // exact σ_min on the fast path too (outside the loop's budget)
            let reports = solver.reports();
            println!(
                "t = {:.2} s  |e_p| = {:.2e}  e_ya = {:+.2e}  rank(J2 P1) = {}  σ_min = {:.3}",
                step as f64 * dt,
                state.errors[0].iter().map(|e| e * e).sum::<f64>().sqrt(),
                state.errors[1][0],
                reports[1].rank,
                reports[1].sigma_min
            );
        }
        for (qi, v) in q.iter_mut().zip(&qdot) {
            *qi += dt * v;
        }
    }
    Ok(())
}
