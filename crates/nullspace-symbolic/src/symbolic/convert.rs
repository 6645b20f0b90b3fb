//! From a parsed [`Expr`] (a model file's `"m*l^2/12"`, a formula constraint's
//! `"q2*cos(q1) - k"`) to a canonical [`Poly`].
//!
//! Supported: numbers, `pi`, coordinates and parameters, `+ − ×`, division by a constant or
//! by a monomial of parameters (`m/l` is `m l⁻¹`), integer powers, and `sin`/`cos` of a linear
//! form in the coordinates and parameters (plus a constant). Any function of a constant
//! subexpression is folded to its value. Anything else (`sqrt(q1)`, `tan(q1)`, `1/q2`) is an
//! error naming the subexpression: the symbolic path works with polynomials in sines and
//! cosines.
//!
//! # Examples
//!
//! ```
//! use nullspace::expr::Expr;
//! use nullspace::symbolic::convert::{Name, to_poly};
//! use nullspace::symbolic::poly::{Atom, Poly, Symbols};
//! let mut symbols = Symbols::new(1, &[("m".to_string(), 2.0), ("l".to_string(), 0.5)]);
//! let resolve = |n: &str| match n {
//!     "q1" => Some(Name::Coordinate(0)),
//!     "m" => Some(Name::Parameter(0)),
//!     "l" => Some(Name::Parameter(1)),
//!     _ => None,
//! };
//! // a model file's inertia of a rod, m l²/12
//! let i = to_poly(&Expr::parse("m*l^2/12").unwrap(), &mut symbols, &resolve).unwrap();
//! let (m, l) = (Poly::atom(Atom::Parameter(0)), Poly::atom(Atom::Parameter(1)));
//! assert_eq!(i, m.mul(&l.pow(2)).scale(1.0 / 12.0));
//! // m/l is m l⁻¹; 1/q1 is outside the symbolic path
//! let ratio = to_poly(&Expr::parse("m/l").unwrap(), &mut symbols, &resolve).unwrap();
//! let m_per_l = vec![(Atom::Parameter(0).id(), 1), (Atom::Parameter(1).id(), -1)];
//! assert_eq!(ratio, Poly::monomial(m_per_l, 1.0));
//! assert!(to_poly(&Expr::parse("1/q1").unwrap(), &mut symbols, &resolve).is_err());
//! ```

use super::poly::{AngleVar, Atom, Mono, Poly, Symbols};
use crate::expr::{BinaryOp, Expr, Function, Node};

/// What a name stands for: the answer of the `resolve` callback of [`to_poly`].
///
/// # Examples
///
/// ```
/// use nullspace::expr::Expr;
/// use nullspace::symbolic::convert::{Name, to_poly};
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let mut symbols = Symbols::new(2, &[("d".to_string(), 0.25)]);
/// let resolve = |n: &str| match n {
///     "q2" => Some(Name::Coordinate(1)),
///     "d" => Some(Name::Parameter(0)),
///     _ => None,
/// };
/// let p = to_poly(&Expr::parse("q2 - d").unwrap(), &mut symbols, &resolve).unwrap();
/// assert_eq!(p, Poly::atom(Atom::Coordinate(1)).sub(&Poly::atom(Atom::Parameter(0))));
/// ```
#[derive(Debug, Clone, Copy)]
pub enum Name {
    /// A generalized coordinate (0-based).
    Coordinate(usize),
    /// A parameter (index into the symbols).
    Parameter(usize),
}

/// Converts an expression; `resolve` maps names to atoms (`pi` is built in).
///
/// A parameter marked [`Symbols::fixed`] becomes its value. `sin` / `cos` of a linear form
/// `Σ aⱼ xⱼ + b` are expanded by [`Symbols::sin_cos`]; a function of constants is folded.
///
/// # Errors
///
/// A message naming what is not supported: an unknown name, division by or a negative or
/// fractional power of an expression of `q`, `sin`/`cos` of a non-linear argument, any
/// other function of `q` or of a parameter (`sqrt`, `tan`, …).
///
/// # Examples
///
/// ```
/// use nullspace::expr::Expr;
/// use nullspace::symbolic::convert::{Name, to_poly};
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let mut symbols = Symbols::new(2, &[("k".to_string(), 0.8)]);
/// let resolve = |n: &str| match n {
///     "q1" => Some(Name::Coordinate(0)),
///     "q2" => Some(Name::Coordinate(1)),
///     "k" => Some(Name::Parameter(0)),
///     _ => None,
/// };
/// let parse = |t: &str| Expr::parse(t).unwrap();
/// // the exam's constraint h = q2 cos q1 − k
/// let h = to_poly(&parse("q2*cos(q1) - k"), &mut symbols, &resolve).unwrap();
/// let (_, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// let q2 = Poly::atom(Atom::Coordinate(1));
/// assert_eq!(h, q2.mul(&c1).sub(&Poly::atom(Atom::Parameter(0))));
/// // constants fold; a fixed parameter is its value
/// assert_eq!(to_poly(&parse("cos(pi)"), &mut symbols, &resolve).unwrap(), Poly::constant(-1.0));
/// symbols.fixed[0] = true;
/// assert_eq!(to_poly(&parse("2*k"), &mut symbols, &resolve).unwrap(), Poly::constant(1.6));
/// let err = to_poly(&parse("sqrt(q1)"), &mut symbols, &resolve).unwrap_err();
/// assert!(err.contains("not supported"), "{err}");
/// assert!(to_poly(&parse("x"), &mut symbols, &resolve).unwrap_err().contains("unknown name 'x'"));
/// ```
pub fn to_poly(
    e: &Expr,
    symbols: &mut Symbols,
    resolve: &dyn Fn(&str) -> Option<Name>,
) -> std::result::Result<Poly, String> {
    e.root()
        .fold(|n, children| node(n, children.collect(), symbols, resolve))
}

fn unsupported(what: &str) -> String {
    format!(
        "{what} is not supported by the symbolic path (it handles polynomials in the coordinates and parameters, and sin/cos of linear forms)"
    )
}

/// The polynomial of one node from its children's (`children`, left to right): the step of
/// an iterative post-order walk, so that a long chain of sums cannot overflow the stack.
fn node(
    n: &Node,
    children: Vec<Poly>,
    symbols: &mut Symbols,
    resolve: &dyn Fn(&str) -> Option<Name>,
) -> std::result::Result<Poly, String> {
    let mut children = children.into_iter();
    let mut next = || {
        children
            .next()
            .ok_or_else(|| "internal: a missing operand".to_string())
    };
    Ok(match n {
        Node::Number(x) => Poly::constant(*x),
        Node::Name(s) => match resolve(s) {
            Some(Name::Coordinate(i)) => Poly::atom(Atom::Coordinate(i)),
            Some(Name::Parameter(i)) if symbols.fixed.get(i).copied().unwrap_or(false) => {
                Poly::constant(symbols.parameter_values[i])
            }
            Some(Name::Parameter(i)) => Poly::atom(Atom::Parameter(i)),
            None if s == "pi" => Poly::constant(std::f64::consts::PI),
            None => return Err(format!("unknown name '{s}'")),
        },
        Node::Neg(_) => next()?.scale(-1.0),
        Node::Binary(op, ..) => {
            let x = next()?;
            let y = next()?;
            match op {
                BinaryOp::Add => x.add(&y),
                BinaryOp::Sub => x.sub(&y),
                BinaryOp::Mul => x.mul(&y),
                BinaryOp::Div => match (x.as_constant(), y.as_constant()) {
                    (Some(u), Some(v)) => Poly::constant(u / v),
                    (_, Some(v)) if v != 0.0 => x.scale(1.0 / v),
                    (_, Some(_)) => return Err("division by zero".into()),
                    _ => match inverse_of_parameter_monomial(&y) {
                        Some(inv) => x.mul(&inv),
                        None => return Err(unsupported("division by an expression of q")),
                    },
                },
                BinaryOp::Pow => {
                    let Some(k) = y.as_constant() else {
                        return Err(unsupported("a non-constant exponent"));
                    };
                    if let Some(base) = x.as_constant() {
                        Poly::constant(base.powf(k))
                    } else if k > 16.0 && k == k.round() {
                        return Err(format!(
                            "the exponent {k} is too large for the symbolic path (at most 16)"
                        ));
                    } else if k >= 0.0 && k == k.round() {
                        x.pow(k as u32)
                    } else if k < 0.0 && k == k.round() {
                        match inverse_of_parameter_monomial(&x) {
                            Some(inv) => inv.pow((-k) as u32),
                            None => return Err(unsupported("a negative power of q")),
                        }
                    } else {
                        return Err(unsupported("a fractional power"));
                    }
                }
            }
        }
        Node::Call(f, args) => {
            let mut values = Vec::new();
            for _ in args {
                values.push(next()?);
            }
            let constants: Option<Vec<f64>> = values.iter().map(|v| v.as_constant()).collect();
            if let Some(c) = constants {
                return Ok(Poly::constant(
                    f.apply(c[0], c.get(1).copied().unwrap_or(0.0)),
                ));
            }
            match f {
                Function::Sin | Function::Cos => {
                    let Some((form, offset)) = linear_form(&values[0]) else {
                        return Err(unsupported("sin/cos of a non-linear argument"));
                    };
                    let (s, c) = symbols.sin_cos(&form, offset);
                    if matches!(f, Function::Sin) { s } else { c }
                }
                _ => return Err(unsupported("this function of q or of a parameter")),
            }
        }
    })
}

/// A formula over the coordinates (`q1 … qn`, or their names, as the constraint set reads
/// them) and the parameters, e.g. a `formula` constraint's `q2*cos(q1) - k`. The error is the
/// syntax or conversion message.
pub(crate) fn formula(
    text: &str,
    symbols: &mut Symbols,
    coordinate_names: &[String],
) -> std::result::Result<Poly, String> {
    let e = Expr::parse(text).map_err(|err| err.to_string())?;
    let params = symbols.parameter_names.clone();
    let resolve = |n: &str| {
        let canonical = n
            .strip_prefix('q')
            .and_then(|i| i.parse::<usize>().ok())
            .filter(|&i| i >= 1 && i <= coordinate_names.len())
            .map(|i| i - 1);
        canonical
            .or_else(|| coordinate_names.iter().position(|c| c == n))
            .map(Name::Coordinate)
            .or_else(|| params.iter().position(|p| p == n).map(Name::Parameter))
    };
    to_poly(&e, symbols, &resolve)
}

/// `1/y` when y is `k·Π pᵢ^eᵢ` over parameters only.
fn inverse_of_parameter_monomial(y: &Poly) -> Option<Poly> {
    if y.len() != 1 {
        return None;
    }
    let (m, &k) = y.terms.iter().next()?;
    if k == 0.0 || m.iter().any(|t| t.0 & 3 != 2) {
        return None;
    }
    let inv: Mono = m.iter().map(|&(id, e)| (id, -e)).collect();
    Some(Poly::monomial(inv, 1.0 / k))
}

/// `(Σ aⱼ xⱼ, offset)` when p is linear in coordinates and parameters (the argument of a
/// `sin` / `cos`), with the form sorted by [`AngleVar`]; `None` otherwise.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::convert::linear_form;
/// use nullspace::symbolic::poly::{Atom, Poly};
/// // 2 q2 − alpha + 0.5 (alpha parameter 0: angle variable 1; q2: 2)
/// let p = Poly::atom(Atom::Coordinate(1)).scale(2.0)
///     .sub(&Poly::atom(Atom::Parameter(0)))
///     .add(&Poly::constant(0.5));
/// assert_eq!(linear_form(&p), Some((vec![(1, -1.0), (2, 2.0)], 0.5)));
/// let q1 = Poly::atom(Atom::Coordinate(0));
/// assert_eq!(linear_form(&q1.mul(&q1)), None);
/// ```
pub fn linear_form(p: &Poly) -> Option<(Vec<(AngleVar, f64)>, f64)> {
    let mut form = Vec::new();
    let mut offset = 0.0;
    for (m, &k) in &p.terms {
        match m.as_slice() {
            [] => offset = k,
            [(id, 1)] => match Atom::of(*id) {
                Atom::Coordinate(i) => form.push((2 * i as u32, k)),
                Atom::Parameter(i) => form.push((2 * i as u32 + 1, k)),
                _ => return None,
            },
            _ => return None,
        }
    }
    form.sort_by_key(|t| t.0);
    Some((form, offset))
}
