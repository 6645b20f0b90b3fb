//! A user formula `f(q)` over the generalized coordinates and named parameters.
//!
//! ```text
//! f = f(q)                 (1 row)
//! J = ∇fᵀ                  (symbolic gradient, compiled)
//! J̇ q̇ = q̇ᵀ ∇²f q̇          (symbolic Hessian, upper triangle, compiled)
//! Ȧ = (∇²f q̇)ᵀ
//! ```
//!
//! The expression ([`crate::expr`]) uses `q1 … qn` (1-based) or the coordinate names
//! [`Model::coordinate_names`] (the 1-based aliases win a clash) and named parameters,
//! replaced by their values when it is built. Forming the derivatives shares the budget
//! [`crate::constraints::MAX_FORMULA_WORK`]. On a model with multi-DoF joints it may use the
//! coordinates of one-DoF joints only (`∂f/∂q_c` is the column of `q_c`'s velocity,
//! [`crate::constraints::floating`]); a formula of a quaternion entry is refused, naming the joint.

use super::{Feature, Needs};
use crate::constraints::MAX_FORMULA_WORK;
use crate::data::Data;
use crate::error::Location;
use crate::expr::{Compiled, Expr, excerpt};
use crate::model::Model;
use crate::{Error, Result};
use nalgebra::DMatrixViewMut;
use std::collections::BTreeMap;

fn invalid(name: &str, message: impl Into<String>) -> Error {
    Error::InvalidArgument {
        what: format!("constraint '{name}'"),
        message: message.into(),
    }
}

/// A formula with its compiled gradient and Hessian (upper triangle, the non-zero entries),
/// indexed by the velocity columns of the coordinates ([`super::columns`]; the coordinate
/// indices on one-DoF models).
#[derive(Debug, Clone)]
pub(crate) struct CompiledFormula {
    pub(crate) value: Compiled,
    pub(crate) gradient: Vec<(usize, Compiled)>,
    pub(crate) hessian: Vec<(usize, usize, Compiled)>,
}

/// Parses a formula, checks its names, replaces the parameters by their values and the
/// coordinates' names by the canonical `q1 … qn`, and compiles the value, the gradient and
/// the upper triangle of the Hessian.
pub(crate) fn compile_formula(
    model: &Model,
    name: &str,
    text: &str,
    parameters: &BTreeMap<String, f64>,
) -> Result<CompiledFormula> {
    let expr = Expr::parse(text).map_err(|e| Error::Parse {
        location: Location {
            source: format!("constraint '{name}' formula \"{}\"", excerpt(text)),
            line: None,
            column: Some(e.column),
        },
        message: format!("column {}: {}", e.column, e.message),
    })?;
    let n = model.nq();
    let canonical: Vec<String> = (1..=n).map(|i| format!("q{i}")).collect();
    let coordinate = |s: &str| -> Option<usize> {
        canonical
            .iter()
            .position(|c| c == s)
            .or_else(|| model.coordinate_names().iter().position(|c| c == s))
    };
    for used in expr.names() {
        if coordinate(&used).is_none() && !parameters.contains_key(&used) {
            let mut known = canonical.clone();
            known.extend(model.coordinate_names().iter().cloned());
            known.extend(parameters.keys().cloned());
            return Err(Error::UnknownName {
                kind: "variable or parameter (in a constraint formula)",
                name: used,
                known,
            });
        }
    }
    let expr = expr.replace_names(|s| match coordinate(s) {
        Some(i) => Some(Expr::name(&canonical[i])),
        None => parameters.get(s).map(|v| Expr::number(*v)),
    });
    let vars: Vec<&str> = canonical.iter().map(String::as_str).collect();
    let compile = |e: &Expr| -> Result<Compiled> {
        e.compile(&vars)
            .map_err(|err| invalid(name, err.to_string()))
    };
    let mut used: Vec<usize> = expr
        .names()
        .iter()
        .filter_map(|s| canonical.iter().position(|c| c == s))
        .collect();
    used.sort_unstable();
    if used.is_empty() {
        return Err(invalid(
            name,
            format!(
                "the formula \"{}\" does not depend on the coordinates (q1 … q{n})",
                excerpt(text)
            ),
        ));
    }
    // the velocity column of each coordinate used (= its index on one-DoF models)
    let what = format!("constraint '{name}'");
    let column = |i: usize| super::columns::require_column(model, &what, i);
    for &i in &used {
        column(i)?;
    }
    let mut gradient = Vec::new();
    let mut hessian = Vec::new();
    let mut budget = MAX_FORMULA_WORK;
    let too_large = || Error::OutOfRange {
        what: format!("constraint '{name}'"),
        message: format!(
            "the formula \"{}\" is too large for its symbolic gradient and Hessian: forming them takes more than {MAX_FORMULA_WORK} nodes (nullspace::constraints::MAX_FORMULA_WORK); write it in fewer factors, or as several constraints",
            excerpt(text)
        ),
    };
    for &i in &used {
        let d = expr
            .derivative_within(&canonical[i], &mut budget)
            .ok_or_else(too_large)?;
        if d.as_number() == Some(0.0) {
            continue;
        }
        for &j in used.iter().filter(|&&j| j >= i) {
            let dd = d
                .derivative_within(&canonical[j], &mut budget)
                .ok_or_else(too_large)?;
            if dd.as_number() != Some(0.0) {
                hessian.push((column(i)?, column(j)?, compile(&dd)?));
            }
        }
        gradient.push((column(i)?, compile(&d)?));
    }
    Ok(CompiledFormula {
        value: compile(&expr)?,
        gradient,
        hessian,
    })
}

/// A compiled formula `f(q)` (see the [module docs](self)).
///
/// ```
/// use nullspace::feature::{Feature, formula::Formula};
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let f = Formula::new(&model, "f", "q2*cos(q1) - k", model.parameters()).unwrap();
/// assert_eq!(f.dim(), 1);
/// assert!(Formula::new(&model, "f", "k", model.parameters()).is_err()); // no coordinate
/// ```
#[derive(Debug, Clone)]
pub struct Formula {
    pub(crate) compiled: CompiledFormula,
}

impl Formula {
    /// Parses, checks and compiles `text` (named `name` in messages) with `parameters`.
    ///
    /// # Errors
    ///
    /// [`Error::Parse`] for a formula that does not parse, [`Error::UnknownName`] for an
    /// unknown name, [`Error::InvalidArgument`] for a formula without coordinates,
    /// [`Error::OutOfRange`] beyond the derivative budget, [`Error::Unsupported`] for a
    /// formula of a multi-DoF joint's entries.
    ///
    /// ```
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// assert!(nullspace::feature::formula::Formula::new(&model, "f", "q1 +", model.parameters()).is_err());
    /// ```
    pub fn new(
        model: &Model,
        name: &str,
        text: &str,
        parameters: &BTreeMap<String, f64>,
    ) -> Result<Self> {
        Ok(Formula {
            compiled: compile_formula(model, name, text, parameters)?,
        })
    }
}

impl Feature for Formula {
    fn dim(&self) -> usize {
        1
    }
    fn needs(&self) -> Needs {
        Needs::NOTHING
    }
    fn value(&mut self, _model: &Model, _data: &Data, q: &[f64], out: &mut [f64]) -> Result<()> {
        if let Some(o) = out.first_mut() {
            *o = self.compiled.value.eval(q);
        }
        Ok(())
    }
    fn jacobian(
        &mut self,
        _model: &Model,
        _data: &mut Data,
        q: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        out.fill(0.0);
        for (i, g) in self.compiled.gradient.iter_mut() {
            out[(0, *i)] = g.eval(q);
        }
        Ok(())
    }
    fn drift(
        &mut self,
        _model: &Model,
        _data: &Data,
        q: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        let mut sum = 0.0;
        for (i, j, e) in self.compiled.hessian.iter_mut() {
            let (i, j) = (*i, *j);
            let x = e.eval(q);
            sum += if i == j {
                x * v[i] * v[i]
            } else {
                2.0 * x * v[i] * v[j]
            };
        }
        if let Some(o) = out.first_mut() {
            *o = sum;
        }
        Ok(())
    }
    fn jacobian_rate(
        &mut self,
        _model: &Model,
        _data: &mut Data,
        q: &[f64],
        v: &[f64],
        mut out: DMatrixViewMut<'_, f64>,
    ) -> Result<()> {
        out.fill(0.0);
        for (i, j, e) in self.compiled.hessian.iter_mut() {
            let (i, j) = (*i, *j);
            let x = e.eval(q);
            out[(0, j)] += x * v[i];
            if i != j {
                out[(0, i)] += x * v[j];
            }
        }
        Ok(())
    }
}
