//! From a parsed [`Expr`] (a model file's `"m*l^2/12"`, a formula constraint's
//! `"q2*cos(q1) - k"`) to a canonical [`Poly`].
//!
//! Supported: numbers, `pi`, coordinates and parameters, `+ − ×`, division by a constant or
//! by a monomial of parameters (`m/l` is `m l⁻¹`), integer powers, and `sin`/`cos` of a linear
//! form in the coordinates and parameters (plus a constant). Any function of a constant
//! subexpression is folded to its value. Anything else (`sqrt(q1)`, `tan(q1)`, `1/q2`) is an
//! error naming the subexpression: the symbolic path works with polynomials in sines and
//! cosines.

use super::poly::{AngleVar, Atom, Mono, Poly, Symbols};
use crate::expr::{BinaryOp, Expr, Function, Node};

/// What a name stands for.
#[derive(Debug, Clone, Copy)]
pub enum Name {
    /// A generalized coordinate (0-based).
    Coordinate(usize),
    /// A parameter (index into the symbols).
    Parameter(usize),
}

/// Converts an expression; `resolve` maps names to atoms (`pi` is built in).
pub fn to_poly(
    e: &Expr,
    symbols: &mut Symbols,
    resolve: &dyn Fn(&str) -> Option<Name>,
) -> std::result::Result<Poly, String> {
    node(e.root(), symbols, resolve)
}

fn unsupported(what: &str) -> String {
    format!(
        "{what} is not supported by the symbolic path (it handles polynomials in the coordinates and parameters, and sin/cos of linear forms)"
    )
}

fn node(
    n: &Node,
    symbols: &mut Symbols,
    resolve: &dyn Fn(&str) -> Option<Name>,
) -> std::result::Result<Poly, String> {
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
        Node::Neg(a) => node(a, symbols, resolve)?.scale(-1.0),
        Node::Binary(op, a, b) => {
            let x = node(a, symbols, resolve)?;
            let y = node(b, symbols, resolve)?;
            match op {
                BinaryOp::Add => x.add(&y),
                BinaryOp::Sub => x.sub(&y),
                BinaryOp::Mul => x.mul(&y),
                BinaryOp::Div => match (x.as_constant(), y.as_constant()) {
                    (Some(u), Some(v)) => Poly::constant(u / v),
                    (_, Some(v)) if v != 0.0 => x.scale(1.0 / v),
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
                    } else if k >= 0.0 && k == k.round() && k <= 16.0 {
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
            for a in args {
                values.push(node(a, symbols, resolve)?);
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

/// `(Σ aⱼ xⱼ, offset)` when p is linear in coordinates and parameters.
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
