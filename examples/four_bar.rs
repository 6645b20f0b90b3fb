//! A four-bar linkage as a closed chain: a planar 3R chain (crank, coupler, crank) whose tip
//! is pinned to the ground, swinging under gravity. The loop constraint keeps the coupler
//! parallel to the ground link (a parallelogram); its z row is redundant (the robot is
//! planar), which the constrained solver handles.
//!
//! `cargo run --example four_bar`

use nullspace::constrained::ConstrainedSolver;
use nullspace::constraints::{Constraint, ConstraintKind, ConstraintSet};
use nullspace::model::description::{ModelDescription, PlanarDescription, PlanarLinkDescription};
use nullspace::{Data, dynamics};

/// Runs the example.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (r, l) = (0.5, 1.2);
    let link = |length: f64, mass: f64| PlanarLinkDescription {
        joint: "R".into(),
        length: Some(length.into()),
        mass: Some(mass.into()),
        com: Some((length / 2.0).into()),
        inertia: Some((mass * length * length / 12.0).into()),
        limits: None,
    };
    let mut d = ModelDescription::new("four_bar").gravity([0.0, -9.81, 0.0]);
    d.planar = Some(PlanarDescription {
        links: vec![link(r, 0.8), link(l, 1.5), link(r, 0.8)],
    });
    let model = d.build()?;
    let pin = Constraint::new(
        "pin",
        ConstraintKind::PointAtPosition {
            frame: "ee".into(),
            point: nalgebra::Vector3::zeros(),
            position: nalgebra::Vector3::new(l, 0.0, 0.0),
        },
    );
    let mut set = ConstraintSet::new(&model, vec![pin])?;
    let mut data = Data::new(&model);
    let mut solver = ConstrainedSolver::new(model.nv(), set.dim());
    // crank 0.3 rad off the downward vertical, coupler horizontal, second crank parallel
    let phi = -std::f64::consts::FRAC_PI_2 + 0.3;
    let (mut q, mut v) = (vec![phi, -phi, phi + std::f64::consts::PI], vec![0.0; 3]);
    let (dt, u) = (1e-3, [0.0; 3]);
    for step in 0..=2000 {
        set.evaluate(&model, &mut data, &q, &v)?;
        let (b, nle) = dynamics::mass_matrix_and_nonlinear_effects(&model, &mut data, &q, &v)?;
        let report = solver
            .solve_kkt(b, nle, set.jacobian(), set.adot_qdot(), &u)?
            .clone();
        if step % 400 == 0 {
            println!(
                "t = {:.1} s  crank {:+.4} rad  coupler angle {:+.1e}  |h| = {:.1e}  rank of A B⁻¹Aᵀ {} of {}",
                step as f64 * dt,
                q[0],
                q[0] + q[1],
                set.h().iter().fold(0.0f64, |m, x| m.max(x.abs())),
                report.rank,
                report.rows
            );
        }
        // symplectic Euler (the simulate command offers RK4, RK45 and projection)
        for i in 0..3 {
            v[i] += dt * solver.qdd()[i];
            q[i] += dt * v[i];
        }
    }
    Ok(())
}
