//! What the report draws of a scenario's tasks and constraints: the frames an animation
//! marks, the loci of the constraints, and the targets of the tasks at each sample.

use crate::render::html::{Animation, Locus, MarkedFrame};
use crate::render::report::thin;
use nalgebra::Vector3;
use nullspace::constraints::ConstraintKind;
use nullspace::io::scenario::Scenario;
use nullspace::redundancy::clik::ClikRun;
use nullspace::tasks::TaskKind;
use nullspace::{Data, Model};

/// The frames an animation marks with axis triads: the frames (and points) of the position,
/// orientation and pose tasks and of the point constraints; without any, the model's
/// operational frames; without those, the farthest frame of the last body (the tip).
pub fn marked_frames(sc: &Scenario) -> Vec<MarkedFrame> {
    let model = &sc.model;
    let mut marked: Vec<MarkedFrame> = Vec::new();
    let mark = |marked: &mut Vec<MarkedFrame>, frame, point: Vector3<f64>| {
        if let Ok(f) = model.frame(frame)
            && !marked
                .iter()
                .any(|m| m.frame == frame && (m.point - point).norm() < 1e-12)
        {
            marked.push(MarkedFrame {
                name: f.name.clone(),
                frame,
                point,
            });
        }
    };
    for t in sc.stack.iter().flat_map(|s| s.tasks()) {
        match &t.kind {
            TaskKind::Position { frame, point, .. } => mark(&mut marked, *frame, *point),
            TaskKind::Orientation { frame } | TaskKind::Pose { frame } => {
                mark(&mut marked, *frame, Vector3::zeros())
            }
            _ => {}
        }
    }
    for c in &sc.constraints {
        let points: Vec<(&String, &Vector3<f64>)> = match &c.kind {
            ConstraintKind::PointOnLine { frame, point, .. }
            | ConstraintKind::PointOnPlane { frame, point, .. }
            | ConstraintKind::PointAtPosition { frame, point, .. }
            | ConstraintKind::PointCoordinate { frame, point, .. } => vec![(frame, point)],
            ConstraintKind::PointToPoint {
                frame_a,
                point_a,
                frame_b,
                point_b,
                ..
            } => vec![(frame_a, point_a), (frame_b, point_b)],
            _ => Vec::new(),
        };
        for (frame, point) in points {
            if let Ok(id) = model.frame_id(frame) {
                mark(&mut marked, id, *point);
            }
        }
    }
    if marked.is_empty() {
        for (i, f) in model.frames().iter().enumerate() {
            if f.kind == nullspace::model::FrameKind::Operational {
                mark(&mut marked, nullspace::FrameId(i), Vector3::zeros());
            }
        }
    }
    if marked.is_empty()
        && let Some(i) = tip_frame(model)
    {
        mark(&mut marked, nullspace::FrameId(i), Vector3::zeros());
    }
    marked
}

/// The frame of the last body farthest from its origin.
fn tip_frame(model: &Model) -> Option<usize> {
    let last = model.n_bodies() - 1;
    let reach = |f: &nullspace::model::Frame| f.body_from_frame.translation.norm();
    model
        .frames()
        .iter()
        .enumerate()
        .filter(|(_, f)| f.body == last)
        .max_by(|a, b| reach(a.1).total_cmp(&reach(b.1)))
        .map(|(i, _)| i)
}

/// The constraints that can be drawn: points on lines, planes and positions, and a point's
/// coordinate held (a plane normal to that axis: the exam's line x = k in the x–y view).
pub fn constraint_loci(sc: &Scenario) -> Vec<Locus> {
    sc.constraints
        .iter()
        .filter_map(|c| match &c.kind {
            ConstraintKind::PointCoordinate {
                component, value, ..
            } => {
                let mut coords = [None; 3];
                coords[*component] = Some(*value);
                Locus::fixing(coords, &c.name)
            }
            ConstraintKind::PointOnLine {
                line_point,
                direction,
                ..
            } => Some(Locus::new("line", *line_point, *direction, &c.name)),
            ConstraintKind::PointOnPlane {
                plane_point,
                normal,
                ..
            } => Some(Locus::new("plane", *plane_point, *normal, &c.name)),
            ConstraintKind::PointAtPosition { position, .. } => {
                Some(Locus::new("point", *position, Vector3::zeros(), &c.name))
            }
            _ => None,
        })
        .collect()
}

/// A CLIK run drawn: the robot, its task frames, and at each sample the targets of its
/// position, pose and centre-of-mass tasks (f(q) + e: the target, or the reference of a
/// task without target).
pub fn clik_animation(sc: &Scenario, run: &ClikRun, name: &str) -> anyhow::Result<Animation> {
    let stack = sc.stack()?;
    let mut data = Data::new(&sc.model);
    let mut state = stack.state(&sc.model);
    let mut anim = Animation::new(name, &sc.model, marked_frames(sc), constraint_loci(sc));
    for s in thin(&run.samples) {
        stack.evaluate(&sc.model, &mut data, &mut state, &s.q, None)?;
        let targets = stack
            .tasks()
            .iter()
            .enumerate()
            .filter_map(|(i, task)| {
                let desired = |r: usize| state.values[i][r] + s.errors[i][r];
                let mut coords = [None; 3];
                match &task.kind {
                    TaskKind::Position { components, .. }
                    | TaskKind::CenterOfMass { components } => {
                        for (r, &c) in components.iter().enumerate() {
                            coords[c] = Some(desired(r));
                        }
                    }
                    TaskKind::Pose { .. } => {
                        for (r, c) in coords.iter_mut().enumerate() {
                            *c = Some(desired(r));
                        }
                    }
                    _ => {}
                }
                Locus::fixing(coords, &task.name)
            })
            .collect();
        anim.push(&sc.model, s.t, &s.q, targets);
    }
    Ok(anim)
}
