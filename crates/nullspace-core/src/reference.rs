//! Task references as functions of time: the desired velocity ẋ_d(t), the target x_d(t) and
//! the gain K of each task ([`TaskCommand`]), written as expressions of the time `t` and of
//! named parameters ([`TimeExpr`]).
//!
//! A time expression is compiled once, when it is made: a postfix program
//! ([`crate::expr::Compiled`]) over slots for `t` and for the parameters it reads, whose
//! values are copied into the expression then. Evaluating it inside the CLIK and simulation loops then reads
//! no map and allocates nothing (`tests/no_alloc.rs`); an expression without `t` is a
//! constant. [`TimeExpr::with_parameters`] compiles it again for other parameter values.

use crate::error::Location;
use crate::expr::{Compiled, EvalError, Expr, excerpt};
use crate::model::description::Scalar;
use crate::{Error, NumericError, Result};
use std::collections::BTreeMap;

/// The deepest evaluation stack of a compiled time expression (a postfix program of depth
/// d needs d slots; `a + b*c` needs 3). Deeper expressions are refused when made.
pub const MAX_DEPTH: usize = 64;

/// The most variables of one time expression: t and 15 parameters.
pub const MAX_SLOTS: usize = 16;

/// An expression of the time `t` and of named parameters, compiled once (module docs).
///
/// # Examples
///
/// ```
/// use nullspace::reference::TimeExpr;
/// use std::collections::BTreeMap;
/// let params = BTreeMap::from([("w".to_string(), 2.0)]);
/// let e = TimeExpr::parse("sin(w*t)", &params).unwrap();
/// assert!((e.at(0.25).unwrap() - 0.5f64.sin()).abs() < 1e-15);
/// assert_eq!(TimeExpr::constant(0.1).at(3.0).unwrap(), 0.1);
/// assert_eq!(TimeExpr::parse("2*w", &params).unwrap().as_constant(), Some(4.0));
/// let e = e.with_parameters(&BTreeMap::from([("w".to_string(), 4.0)])).unwrap();
/// assert!((e.at(0.25).unwrap() - 1f64.sin()).abs() < 1e-15);
/// assert!(TimeExpr::parse("v*t", &params).unwrap_err().to_string().contains("unknown parameter 'v'"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TimeExpr {
    /// The source expression (None for a number).
    expr: Option<Expr>,
    /// The value, when it does not depend on t.
    constant: Option<f64>,
    /// The values of the parameters it reads, in the order of its slots 1, 2, … (slot 0 is t).
    values: Vec<f64>,
    /// The program over the slots `[t, parameters…]`.
    program: Option<Compiled>,
}

impl TimeExpr {
    /// The constant `x`.
    ///
    /// ```
    /// assert_eq!(nullspace::reference::TimeExpr::constant(2.5).as_constant(), Some(2.5));
    /// ```
    pub fn constant(x: f64) -> Self {
        TimeExpr {
            expr: None,
            constant: Some(x),
            values: Vec::new(),
            program: None,
        }
    }

    /// Parses and compiles `text` with the parameter values `params` (and `t`).
    ///
    /// # Errors
    ///
    /// [`Error::Parse`] for malformed text or an unknown name (naming the value and its source);
    /// [`Error::OutOfRange`] for a constant that is not finite, or an expression nested deeper
    /// than [`MAX_DEPTH`].
    ///
    /// ```
    /// use nullspace::reference::TimeExpr;
    /// let e = TimeExpr::parse("0.1*t", &Default::default()).unwrap();
    /// assert!((e.at(2.0).unwrap() - 0.2).abs() < 1e-15);
    /// assert!(TimeExpr::parse("0.1*", &Default::default()).is_err());
    /// ```
    pub fn parse(text: &str, params: &BTreeMap<String, f64>) -> Result<Self> {
        Self::new(
            &Scalar::Expr(text.to_string()),
            params,
            "expression",
            "expression",
        )
    }

    /// A scenario value (a number or an expression) compiled with `params`; `what` and
    /// `source` name it in messages.
    ///
    /// # Errors
    ///
    /// As [`TimeExpr::parse`]; the messages name `what` and `source`.
    ///
    /// ```
    /// use nullspace::model::description::Scalar;
    /// use nullspace::reference::TimeExpr;
    /// let params = [("vx".to_string(), 0.1)].into();
    /// let e = TimeExpr::new(&Scalar::Expr("vx + t".into()), &params, "tasks[0].velocity", "s.toml").unwrap();
    /// assert!((e.at(1.0).unwrap() - 1.1).abs() < 1e-15);
    /// let bad = TimeExpr::new(&Scalar::Expr("vy".into()), &params, "tasks[0].velocity", "s.toml");
    /// assert!(bad.unwrap_err().to_string().contains("tasks[0].velocity"));
    /// ```
    pub fn new(
        s: &Scalar,
        params: &BTreeMap<String, f64>,
        what: &str,
        source: &str,
    ) -> Result<Self> {
        match s {
            Scalar::Number(x) => Ok(TimeExpr::constant(*x)),
            Scalar::Expr(text) => {
                let expr = Expr::parse(text).map_err(|e| Error::Parse {
                    location: Location::source(source),
                    message: format!("{what} = \"{}\": {e}", excerpt(text)),
                })?;
                for n in expr.names() {
                    if n != "t" && !params.contains_key(&n) {
                        return Err(Error::Parse {
                            location: Location::source(source),
                            message: format!(
                                "{what} = \"{}\": unknown parameter '{n}' (parameters: {}; and t, the time)",
                                excerpt(text),
                                params.keys().cloned().collect::<Vec<_>>().join(", ")
                            ),
                        });
                    }
                }
                Self::compiled(expr, params, what)
            }
        }
    }

    /// The same expression compiled with other parameter values.
    ///
    /// # Errors
    ///
    /// As [`TimeExpr::parse`]; [`Error::UnknownName`] for a name the new parameters lack.
    ///
    /// ```
    /// use nullspace::reference::TimeExpr;
    /// let e = TimeExpr::parse("k", &[("k".to_string(), 1.0)].into()).unwrap();
    /// assert_eq!(e.with_parameters(&[("k".to_string(), 3.0)].into()).unwrap().as_constant(), Some(3.0));
    /// assert!(e.with_parameters(&Default::default()).is_err());
    /// ```
    pub fn with_parameters(&self, params: &BTreeMap<String, f64>) -> Result<Self> {
        match &self.expr {
            None => Ok(self.clone()),
            Some(expr) => Self::compiled(expr.clone(), params, "expression"),
        }
    }

    fn compiled(expr: Expr, params: &BTreeMap<String, f64>, what: &str) -> Result<Self> {
        let names: Vec<String> = expr.names().into_iter().filter(|n| n != "t").collect();
        if names.len() + 1 > MAX_SLOTS {
            return Err(Error::out_of_range(
                what,
                format!(
                    "reads {} parameters, at most {} in one expression",
                    names.len(),
                    MAX_SLOTS - 1
                ),
            ));
        }
        let mut slots = vec!["t"];
        slots.extend(names.iter().map(String::as_str));
        let mut values = Vec::with_capacity(names.len());
        for n in &names {
            match params.get(n) {
                Some(x) => values.push(*x),
                None => {
                    return Err(Error::UnknownName {
                        kind: "parameter",
                        name: n.clone(),
                        known: params.keys().cloned().collect(),
                    });
                }
            }
        }
        let program = expr
            .compile(&slots)
            .map_err(|e| eval_error(what, e, None))?;
        if program.depth() > MAX_DEPTH {
            return Err(Error::out_of_range(
                what,
                format!(
                    "nested too deeply ({} levels, at most {MAX_DEPTH})",
                    program.depth()
                ),
            ));
        }
        let mut e = TimeExpr {
            expr: Some(expr),
            constant: None,
            values,
            program: Some(program),
        };
        if !e.expr.iter().any(|x| x.names().iter().any(|n| n == "t")) {
            e.constant = Some(
                e.evaluate(0.0)
                    .map_err(|_| eval_error(what, EvalError::NotFinite, None))?,
            );
            e.program = None;
        }
        Ok(e)
    }

    /// The value when it does not depend on t.
    ///
    /// ```
    /// use nullspace::reference::TimeExpr;
    /// assert_eq!(TimeExpr::parse("t", &Default::default()).unwrap().as_constant(), None);
    /// ```
    pub fn as_constant(&self) -> Option<f64> {
        self.constant
    }

    /// The value at time t (s). Does not allocate (unless it fails).
    ///
    /// # Errors
    ///
    /// [`crate::NumericError::Overflow`] for a non-finite value.
    ///
    /// ```
    /// use nullspace::reference::TimeExpr;
    /// let e = TimeExpr::parse("1/t", &Default::default()).unwrap();
    /// assert_eq!(e.at(2.0).unwrap(), 0.5);
    /// assert!(e.at(0.0).unwrap_err().to_string().contains("not finite"));
    /// ```
    pub fn at(&self, t: f64) -> Result<f64> {
        match self.constant {
            Some(c) => Ok(c),
            None => self.evaluate(t),
        }
    }

    /// The program at t: slot 0 is t, then the parameters' values.
    fn evaluate(&self, t: f64) -> Result<f64> {
        let mut slots = [0.0f64; MAX_SLOTS];
        slots[0] = t;
        for (s, v) in slots[1..].iter_mut().zip(&self.values) {
            *s = *v;
        }
        let mut stack = [0.0f64; MAX_DEPTH];
        let x = match &self.program {
            Some(p) => p.eval_with(&slots[..=self.values.len().min(MAX_SLOTS - 1)], &mut stack),
            None => f64::NAN,
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(eval_error("expression", EvalError::NotFinite, Some((t, x))))
        }
    }
}

/// The error of a compiled expression: an unknown name, a constant that is not finite, or (with
/// `at = Some((t, value))`) a value at time t that is not.
fn eval_error(what: &str, err: EvalError, at: Option<(f64, f64)>) -> Error {
    match (err, at) {
        (EvalError::UnknownName(n), _) => Error::UnknownName {
            kind: "parameter",
            name: n,
            known: Vec::new(),
        },
        (EvalError::NotFinite, None) => Error::out_of_range(what, "the value is not finite"),
        (EvalError::NotFinite, Some((t, value))) => Error::Numeric(NumericError::Overflow {
            what: what.to_string(),
            index: 0,
            value,
            message: format!("the value at t = {t} is not finite ({value})"),
        }),
    }
}

/// A task's desired velocity, target and gain, as functions of time.
///
/// # Examples
///
/// ```
/// use nullspace::reference::{TaskCommand, TimeExpr};
/// let hold = TaskCommand {
///     velocity: vec![TimeExpr::constant(0.0); 2],
///     target: Some(vec![TimeExpr::constant(1.5), TimeExpr::constant(1.0)]),
///     gain: 4.0,
/// };
/// assert_eq!(hold.velocity.len(), 2);
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let p = &ex1.commands[0];
/// assert_eq!((p.velocity.len(), p.target.is_none(), p.gain), (2, true, 0.0));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TaskCommand {
    /// ẋ_d, one expression per task row.
    pub velocity: Vec<TimeExpr>,
    /// The target, when given.
    pub target: Option<Vec<TimeExpr>>,
    /// K ≥ 0.
    pub gain: f64,
}
