//! What a drawing of a scenario can show of its tasks and constraints, decided here by one
//! exhaustive match per question (so that a new kind cannot be silently left out of a plot):
//! the frames and points they are attached to, the world coordinates a task's rows are
//! (to place its target), and the locus a constraint holds a point on.
//!
//! ```
//! use nullspace::tasks::{Task, TaskKind};
//! let t = Task::new("p", TaskKind::Joint { coordinates: vec![0] });
//! assert!(t.world_rows().is_none()); // joint values are not drawn as a point
//! ```

use crate::constraints::{Constraint, ConstraintKind};
use crate::model::{FrameId, Model};
use crate::tasks::{Task, TaskKind};
use nalgebra::Vector3;

/// The set of world points a constraint holds a point on.
///
/// ```
/// use nullspace::feature::draw::ConstraintLocus;
/// let l = ConstraintLocus::Plane { point: nalgebra::Vector3::zeros(), normal: nalgebra::Vector3::z() };
/// assert!(matches!(l, ConstraintLocus::Plane { .. }));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum ConstraintLocus {
    /// Some world coordinates fixed (the plane `x = k`, the line `x = a, y = b`).
    Fixing([Option<f64>; 3]),
    /// A line through `point` along `direction`.
    Line {
        /// A point of it.
        point: Vector3<f64>,
        /// Its direction.
        direction: Vector3<f64>,
    },
    /// A plane through `point` with normal `normal`.
    Plane {
        /// A point of it.
        point: Vector3<f64>,
        /// Its normal.
        normal: Vector3<f64>,
    },
    /// One world point.
    Point(Vector3<f64>),
}

impl Task {
    /// The frames and points (frame coordinates) the task is attached to.
    ///
    /// ```
    /// use nullspace::tasks::{Task, TaskKind};
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// let t = Task::new("o", TaskKind::Orientation { frame: model.frame_id("tool0").unwrap() });
    /// assert_eq!(t.attached_points(&model).len(), 1);
    /// assert!(Task::new("j", TaskKind::Joint { coordinates: vec![0] }).attached_points(&model).is_empty());
    /// ```
    pub fn attached_points(&self, model: &Model) -> Vec<(FrameId, Vector3<f64>)> {
        match &self.kind {
            TaskKind::Position { frame, point, .. } => vec![(*frame, *point)],
            TaskKind::Orientation { frame } | TaskKind::Pose { frame } => {
                vec![(*frame, Vector3::zeros())]
            }
            TaskKind::Joint { .. } | TaskKind::CenterOfMass { .. } | TaskKind::Linear { .. } => {
                Vec::new()
            }
            TaskKind::Feature(spec) => spec.attached_points(model, model.parameters()),
        }
    }

    /// For each row, the world component (0 = x, 1 = y, 2 = z) of the point it is (the
    /// first rows of a pose), when the task's rows are a point's world coordinates: where a
    /// drawing places its target. `None` otherwise.
    ///
    /// ```
    /// use nullspace::tasks::{Task, TaskKind};
    /// let t = Task::new("c", TaskKind::CenterOfMass { components: vec![2, 0] });
    /// assert_eq!(t.world_rows(), Some(vec![2, 0]));
    /// ```
    pub fn world_rows(&self) -> Option<Vec<usize>> {
        match &self.kind {
            TaskKind::Position { components, .. } | TaskKind::CenterOfMass { components } => {
                Some(components.clone())
            }
            TaskKind::Pose { .. } => Some(vec![0, 1, 2]),
            TaskKind::Orientation { .. } | TaskKind::Joint { .. } | TaskKind::Linear { .. } => None,
            TaskKind::Feature(spec) => spec.world_rows(),
        }
    }
}

impl Constraint {
    /// The frames (by name) and points (frame coordinates) the constraint is attached to.
    ///
    /// ```
    /// use nullspace::constraints::{Constraint, ConstraintKind};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let c = Constraint::new("x", ConstraintKind::PointCoordinate { frame: "ee".into(), point: nalgebra::Vector3::zeros(), component: 0, value: 0.8 });
    /// assert_eq!(c.attached_points(&model).len(), 1);
    /// ```
    pub fn attached_points(&self, model: &Model) -> Vec<(FrameId, Vector3<f64>)> {
        let at = |frame: &String, point: &Vector3<f64>| {
            model.frame_id(frame).ok().map(|id| (id, *point))
        };
        match &self.kind {
            ConstraintKind::PointOnLine { frame, point, .. }
            | ConstraintKind::PointOnPlane { frame, point, .. }
            | ConstraintKind::PointAtPosition { frame, point, .. }
            | ConstraintKind::PointCoordinate { frame, point, .. } => {
                at(frame, point).into_iter().collect()
            }
            ConstraintKind::PointToPoint {
                frame_a,
                point_a,
                frame_b,
                point_b,
                ..
            } => [at(frame_a, point_a), at(frame_b, point_b)]
                .into_iter()
                .flatten()
                .collect(),
            ConstraintKind::Weld { .. }
            | ConstraintKind::JointValue { .. }
            | ConstraintKind::Linear { .. }
            | ConstraintKind::Formula { .. } => Vec::new(),
            ConstraintKind::Feature { feature, .. } => {
                feature.attached_points(model, model.parameters())
            }
        }
    }

    /// The locus the constraint holds a point on, when it is one a drawing can show.
    ///
    /// ```
    /// use nullspace::constraints::{Constraint, ConstraintKind};
    /// use nullspace::feature::draw::ConstraintLocus;
    /// let c = Constraint::new("x", ConstraintKind::PointCoordinate { frame: "ee".into(), point: nalgebra::Vector3::zeros(), component: 0, value: 0.8 });
    /// assert_eq!(c.locus(), Some(ConstraintLocus::Fixing([Some(0.8), None, None])));
    /// ```
    pub fn locus(&self) -> Option<ConstraintLocus> {
        match &self.kind {
            ConstraintKind::PointCoordinate {
                component, value, ..
            } => {
                let mut coords = [None; 3];
                *coords.get_mut(*component)? = Some(*value);
                Some(ConstraintLocus::Fixing(coords))
            }
            ConstraintKind::PointOnLine {
                line_point,
                direction,
                ..
            } => Some(ConstraintLocus::Line {
                point: *line_point,
                direction: *direction,
            }),
            ConstraintKind::PointOnPlane {
                plane_point,
                normal,
                ..
            } => Some(ConstraintLocus::Plane {
                point: *plane_point,
                normal: *normal,
            }),
            ConstraintKind::PointAtPosition { position, .. } => {
                Some(ConstraintLocus::Point(*position))
            }
            ConstraintKind::Feature { feature, reference } => {
                // a point's world coordinates held: those coordinates fixed
                let rows = feature.world_rows()?;
                let mut coords = [None; 3];
                for (&c, r) in rows.iter().zip(reference) {
                    *coords.get_mut(c)? = Some(*r);
                }
                matches!(feature, crate::feature::FeatureSpec::Point(_))
                    .then_some(ConstraintLocus::Fixing(coords))
            }
            ConstraintKind::PointToPoint { .. }
            | ConstraintKind::Weld { .. }
            | ConstraintKind::JointValue { .. }
            | ConstraintKind::Linear { .. }
            | ConstraintKind::Formula { .. } => None,
        }
    }
}
