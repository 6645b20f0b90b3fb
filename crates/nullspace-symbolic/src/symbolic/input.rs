//! What a derivation reads ([`DerivationInput`]): the model (its description keeps the
//! parameters' names, so that `l1`, `m2`, `d` stay symbols), the named parameters, the task
//! stack, the holonomic constraints, and — per task and constraint — the numbers that were
//! written as expressions ([`SymbolicTerms`]), so that `x = k` is derived as `x − k`, not `x − 1`.
//!
//! It is typed and owned, with no file format: the scenario composes one in
//! `nullspace::io::derive_input`, and a program builds one in code:
//!
//! ```
//! use nullspace::constraints::{Constraint, ConstraintKind};
//! use nullspace::model::description::Scalar;
//! use nullspace::symbolic::{DerivationConstraint, DerivationInput, Derivation, Options, SymbolicTerms};
//! // the RP robot with its end effector held on the line x = a, a = 0.6 a parameter of
//! // the input (the constraint holds its value)
//! let model = nullspace::builtin::load("rp-line").unwrap();
//! let on_line = ConstraintKind::PointCoordinate {
//!     frame: "ee".into(),
//!     point: nalgebra::Vector3::zeros(),
//!     component: 0,
//!     value: 0.6,
//! };
//! let input = DerivationInput::new(model)
//!     .with_parameter("a", 0.6)
//!     .with_constraint(DerivationConstraint::new(Constraint::new("x", on_line)).with_terms(SymbolicTerms {
//!         value: Some(Scalar::from("a")),
//!         ..SymbolicTerms::default()
//!     }));
//! let d = Derivation::new(&input, &Options::default()).unwrap();
//! let text = nullspace::symbolic::output::quantity_text(&d, d.quantity("h").unwrap(), 100);
//! assert_eq!(text, "  h[x] = q2 c1 - a\n");
//! ```

use crate::constraints::Constraint;
use crate::model::Model;
use crate::model::description::{Scalar, Vec3};
use crate::tasks::Stack;
use std::collections::BTreeMap;

/// The numbers of one task or constraint that were written as expressions over the
/// parameters (e.g. `value = "k"`, `point = ["l3", 0, 0]`). A field left `None` takes the
/// number of the task or constraint itself. Where one is given, the number of the task or
/// constraint must be its value (checked by [`super::Derivation::new`]).
///
/// Which fields apply: a position task reads `point`; the constraints read `value` (point
/// coordinate, joint value, linear), `point` (point constraints), `through` (the plane's
/// or line's point), `position` (point at position), `point_a` and `point_b` (point to
/// point).
///
/// ```
/// use nullspace::model::description::Scalar;
/// use nullspace::symbolic::SymbolicTerms;
/// let t = SymbolicTerms { value: Some(Scalar::from("k")), ..SymbolicTerms::default() };
/// assert!(t.point.is_none() && t.value == Some(Scalar::Expr("k".into())));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SymbolicTerms {
    /// A scalar value (`value`).
    pub value: Option<Scalar>,
    /// The point on the frame (`point`).
    pub point: Option<Vec3>,
    /// The point a plane or line goes through (`through`).
    pub through: Option<Vec3>,
    /// The world position a point is held at (`position`).
    pub position: Option<Vec3>,
    /// The first point of a point-to-point constraint (`point_a`).
    pub point_a: Option<Vec3>,
    /// The second point of a point-to-point constraint (`point_b`).
    pub point_b: Option<Vec3>,
}

/// One holonomic constraint of a derivation: the constraint and the expressions of its
/// numbers.
///
/// ```
/// use nullspace::constraints::{Constraint, ConstraintKind};
/// use nullspace::symbolic::DerivationConstraint;
/// let c = Constraint::new("q1", ConstraintKind::JointValue { coordinate: 0, value: 0.5 });
/// let input = DerivationConstraint::new(c);
/// assert_eq!(input.constraint.name, "q1");
/// assert!(input.terms.value.is_none()); // the number 0.5
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DerivationConstraint {
    /// The constraint (its numbers are the values of `terms` at the parameters' values).
    pub constraint: Constraint,
    /// Its numbers written as expressions.
    pub terms: SymbolicTerms,
}

impl DerivationConstraint {
    /// A constraint whose numbers are numbers (no expressions).
    ///
    /// ```
    /// use nullspace::constraints::{Constraint, ConstraintKind};
    /// let c = Constraint::new("sum", ConstraintKind::Linear { coefficients: vec![1.0, 1.0], value: 0.0 });
    /// assert_eq!(nullspace::symbolic::DerivationConstraint::new(c).terms, Default::default());
    /// ```
    pub fn new(constraint: Constraint) -> Self {
        DerivationConstraint {
            constraint,
            terms: SymbolicTerms::default(),
        }
    }

    /// With the expressions of its numbers.
    ///
    /// ```
    /// use nullspace::constraints::{Constraint, ConstraintKind};
    /// use nullspace::symbolic::{DerivationConstraint, SymbolicTerms};
    /// let c = Constraint::new("q1", ConstraintKind::JointValue { coordinate: 0, value: 0.5 });
    /// let terms = SymbolicTerms { value: Some("a/2".into()), ..SymbolicTerms::default() };
    /// let input = DerivationConstraint::new(c).with_terms(terms.clone());
    /// assert_eq!(input.terms, terms);
    /// ```
    pub fn with_terms(mut self, terms: SymbolicTerms) -> Self {
        self.terms = terms;
        self
    }
}

/// Everything a [`super::Derivation`] reads (see the [module docs](self)).
///
/// ```
/// use nullspace::symbolic::{DerivationInput, Derivation, Options};
/// // the RP robot alone: its dynamics
/// let input = DerivationInput::new(nullspace::builtin::load("rp-line").unwrap());
/// assert!(input.stack.is_none() && input.constraints.is_empty());
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// assert!(d.quantity("B").is_some() && d.quantity("h").is_none());
/// ```
#[derive(Debug, Clone)]
pub struct DerivationInput {
    /// The model, built from its description (whose parameters stay names; the
    /// generalized-coordinate map θ = T q + θ0 is the model's).
    pub model: Model,
    /// Named parameters beyond the model's own (a model parameter of the same name wins),
    /// with their values.
    pub parameters: BTreeMap<String, f64>,
    /// The task stack (`None`: no tasks).
    pub stack: Option<Stack>,
    /// Per task of the stack, in its order, the expressions of its numbers (missing entries:
    /// numbers).
    pub task_terms: Vec<SymbolicTerms>,
    /// The holonomic constraints h(q) = 0.
    pub constraints: Vec<DerivationConstraint>,
}

impl DerivationInput {
    /// A model alone: no parameters beyond its own, no tasks, no constraints.
    ///
    /// ```
    /// let input = nullspace::symbolic::DerivationInput::new(nullspace::builtin::load("rp-line").unwrap());
    /// assert_eq!((input.model.nq(), input.task_terms.len()), (2, 0));
    /// ```
    pub fn new(model: Model) -> Self {
        DerivationInput {
            model,
            parameters: BTreeMap::new(),
            stack: None,
            task_terms: Vec::new(),
            constraints: Vec::new(),
        }
    }

    /// With a named parameter (e.g. a constraint's `value = "a"`; a model parameter of the
    /// same name keeps the model's value).
    ///
    /// ```
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let input = nullspace::symbolic::DerivationInput::new(model).with_parameter("k", 1.5);
    /// assert_eq!(input.parameters["k"], 1.5);
    /// ```
    pub fn with_parameter(mut self, name: impl Into<String>, value: f64) -> Self {
        self.parameters.insert(name.into(), value);
        self
    }

    /// With a task stack and, per task, the expressions of its numbers (fewer entries than
    /// tasks: the rest are numbers).
    ///
    /// ```
    /// use nullspace::tasks::{Stack, Task, TaskKind};
    /// use nullspace::symbolic::{DerivationInput, Derivation, Options, What};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let q1 = Task::new("q1", TaskKind::Joint { coordinates: vec![0] });
    /// let stack = Stack::sequential(&model, vec![q1]).unwrap();
    /// let input = DerivationInput::new(model).with_stack(stack, Vec::new());
    /// let options = Options { what: What::parse("jacobians").unwrap(), ..Default::default() };
    /// let d = Derivation::new(&input, &options).unwrap();
    /// assert_eq!(d.quantity("J1").unwrap().value.numerator.cols, 2);
    /// ```
    pub fn with_stack(mut self, stack: Stack, task_terms: Vec<SymbolicTerms>) -> Self {
        self.stack = Some(stack);
        self.task_terms = task_terms;
        self
    }

    /// With one more constraint.
    ///
    /// ```
    /// use nullspace::constraints::{Constraint, ConstraintKind};
    /// use nullspace::symbolic::{DerivationConstraint, DerivationInput};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let c = Constraint::new("q1", ConstraintKind::JointValue { coordinate: 0, value: 0.5 });
    /// let input = DerivationInput::new(model).with_constraint(DerivationConstraint::new(c));
    /// assert_eq!(input.constraints.len(), 1);
    /// ```
    pub fn with_constraint(mut self, constraint: DerivationConstraint) -> Self {
        self.constraints.push(constraint);
        self
    }

    /// The expressions of task `i`'s numbers (none when not given).
    pub(crate) fn task_terms(&self, i: usize) -> Option<&SymbolicTerms> {
        self.task_terms.get(i)
    }
}
