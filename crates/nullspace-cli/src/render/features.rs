//! What the report draws of a scenario's tasks and constraints: the frames an animation
//! marks, the loci of the constraints, and the targets of the tasks at each sample.

use crate::render::html::{Animation, Locus, MarkedFrame};
use crate::render::report::thin;
use nalgebra::Vector3;
use nullspace::feature::draw::ConstraintLocus;
use nullspace::io::scenario::Scenario;
use nullspace::redundancy::clik::ClikRun;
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
    let tasks = sc.stack.iter().flat_map(|s| s.tasks());
    let points = tasks
        .flat_map(|t| t.attached_points(model))
        .chain(sc.constraints.iter().flat_map(|c| c.attached_points(model)));
    for (frame, point) in points {
        mark(&mut marked, frame, point);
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
        .filter_map(|c| match c.locus()? {
            ConstraintLocus::Fixing(coords) => Locus::fixing(coords, &c.name),
            ConstraintLocus::Line { point, direction } => {
                Some(Locus::new("line", point, direction, &c.name))
            }
            ConstraintLocus::Plane { point, normal } => {
                Some(Locus::new("plane", point, normal, &c.name))
            }
            ConstraintLocus::Point(p) => Some(Locus::new("point", p, Vector3::zeros(), &c.name)),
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
                for (r, c) in task
                    .world_rows()
                    .unwrap_or_default()
                    .into_iter()
                    .enumerate()
                {
                    if let Some(x) = coords.get_mut(c) {
                        *x = Some(desired(r));
                    }
                }
                Locus::fixing(coords, &task.name)
            })
            .collect();
        anim.push(&sc.model, s.t, &s.q, targets);
    }
    Ok(anim)
}
