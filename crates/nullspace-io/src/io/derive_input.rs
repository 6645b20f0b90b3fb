//! A scenario composed into the typed input of the closed-form derivation
//! ([`nullspace_symbolic::symbolic::DerivationInput`]): its model, parameters, task stack and
//! constraints, and the numbers its file writes as expressions (`value = "k"`,
//! `point = ["l3", 0, 0]`), which the derivation keeps as symbols. The symbolic engine never
//! sees the scenario; this is the only place where the two meet.
//!
//! ```
//! use nullspace::symbolic::{Derivation, Options};
//! let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
//! let input = nullspace::io::derive_input::from_scenario(&ex2);
//! // the constraint x = k keeps k as a name
//! assert_eq!(input.constraints[0].terms.value, Some("k".into()));
//! let d = Derivation::new(&input, &Options::default()).unwrap();
//! assert!(d.quantity("A_B#").is_some());
//! ```

use super::scenario::Scenario;
use super::scenario_schema::ConstraintKindFile;
use crate::Result;
use nullspace_symbolic::symbolic::{DerivationConstraint, DerivationInput, SymbolicTerms};

/// The derivation input of a scenario (see the [module docs](self)). Tasks take their
/// expressions from the file's task of the same name, constraints from the file's
/// constraint at the same place.
///
/// ```
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let input = nullspace::io::derive_input::from_scenario(&ex1);
/// assert_eq!((input.task_terms.len(), input.constraints.len()), (2, 0));
/// assert_eq!(input.model.nq(), 3);
/// ```
pub fn from_scenario(scenario: &Scenario) -> DerivationInput {
    let task_terms = match &scenario.stack {
        Some(stack) => stack
            .tasks()
            .iter()
            .map(|task| SymbolicTerms {
                point: scenario
                    .file
                    .tasks
                    .iter()
                    .find(|t| t.name == task.name)
                    .and_then(|t| t.kind.point().cloned()),
                ..SymbolicTerms::default()
            })
            .collect(),
        None => Vec::new(),
    };
    let constraints = scenario
        .constraints
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let terms = match scenario.file.constraints.get(i).map(|f| &f.kind) {
                Some(kind) => {
                    let (point_a, point_b) = match kind {
                        ConstraintKindFile::PointToPoint(p) => {
                            (p.point_a.clone(), p.point_b.clone())
                        }
                        _ => (None, None),
                    };
                    SymbolicTerms {
                        value: kind.value().cloned(),
                        point: kind.point().cloned(),
                        through: kind.through().cloned(),
                        position: match kind {
                            ConstraintKindFile::PointAt(p) => p.position.clone(),
                            _ => None,
                        },
                        point_a,
                        point_b,
                    }
                }
                None => SymbolicTerms::default(),
            };
            DerivationConstraint::new(c.clone()).with_terms(terms)
        })
        .collect();
    DerivationInput {
        model: scenario.model.clone(),
        parameters: scenario.parameters.clone(),
        stack: scenario.stack.clone(),
        task_terms,
        constraints,
    }
}

/// Loads a scenario ([`super::scenario::load`]) and composes its derivation input.
///
/// # Errors
///
/// As [`super::scenario::load`].
///
/// ```
/// use nullspace::symbolic::{Derivation, Options};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[("k".into(), 0.5)]).unwrap();
/// assert_eq!(input.parameters["k"], 0.5);
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// assert!(d.quantity("h").is_some());
/// ```
pub fn load(spec: &str, overrides: &[(String, f64)]) -> Result<DerivationInput> {
    Ok(from_scenario(&super::scenario::load(spec, overrides)?))
}
