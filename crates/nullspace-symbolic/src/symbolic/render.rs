//! Printing a [`Tree`]: text in the exam's notation, LaTeX, Rust and Python.
//!
//! Notation (text / LaTeX): `q1` / `q_{1}` for the coordinates, `q̇1` / `\dot{q}_{1}` for
//! their rates, `s1 = sin q1`, `c12 = cos(q1 + q2)` (with fewer than 10 coordinates), other
//! angles written out: `sin(q2 - q1)`. Parameters keep their names (`m2` / `m_{2}`).
//! Rust and Python refer to `q[i]`, `qd[i]` and the parameters `p.NAME` / `p["NAME"]`; sines
//! and cosines become local variables defined once per function ([`trig_definitions`]).
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::poly::Symbols;
//! use nullspace::symbolic::render::{Style, render};
//! use nullspace::symbolic::simplify::simplify;
//! let mut symbols = Symbols::new(2, &[]);
//! let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
//! let (s2, c2) = symbols.sin_cos(&[(2, 1.0)], 0.0);
//! let t = simplify(&c1.mul(&c2).sub(&s1.mul(&s2)), &mut symbols); // cos(q1 + q2)
//! assert_eq!(render(&t, &symbols, Style::Text), "c12");
//! assert_eq!(render(&t, &symbols, Style::Latex), "c_{12}");
//! assert_eq!(render(&t, &symbols, Style::Rust), "c12");
//! ```

use super::poly::{Atom, AtomId, Symbols};
use super::simplify::{Tree, small_fraction};
use std::collections::BTreeSet;

/// An output language.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Symbols};
/// use nullspace::symbolic::render::{Style, render};
/// use nullspace::symbolic::simplify::Tree;
/// let symbols = Symbols::new(2, &[]);
/// let q2_sq = Tree::Atom(Atom::Coordinate(1).id(), 2);
/// let out: Vec<String> = [Style::Text, Style::Latex, Style::Rust, Style::Python]
///     .iter().map(|&s| render(&q2_sq, &symbols, s)).collect();
/// assert_eq!(out, ["q2²", "q_{2}^{2}", "q[1].powi(2)", "q[1]**2"]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Plain text in the exam's notation.
    Text,
    /// LaTeX math.
    Latex,
    /// A Rust expression.
    Rust,
    /// A Python expression.
    Python,
}

fn superscript(e: i32) -> String {
    let digits = "⁰¹²³⁴⁵⁶⁷⁸⁹";
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for ch in e.unsigned_abs().to_string().chars() {
        let d = ch.to_digit(10).unwrap_or(0) as usize;
        s.push(digits.chars().nth(d).unwrap_or('?'));
    }
    s
}

/// A LaTeX name for a parameter: trailing digits become a subscript, Greek names a letter.
fn latex_name(name: &str) -> String {
    let split = name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let (base, digits) = name.split_at(split);
    let greek = [
        "alpha", "beta", "gamma", "delta", "epsilon", "theta", "lambda", "mu", "rho", "sigma",
        "tau", "phi", "omega",
    ];
    let base = if greek.contains(&base) {
        format!("\\{base}")
    } else if base.len() > 1 {
        format!("\\mathrm{{{}}}", base.replace('_', "\\_"))
    } else {
        base.to_string()
    };
    if digits.is_empty() {
        base
    } else {
        format!("{base}_{{{digits}}}")
    }
}

/// Whether a form is a plain sum of coordinates (each coefficient 1): `q1 + q2`.
fn coordinate_sum(symbols: &Symbols, f: usize) -> Option<Vec<usize>> {
    if symbols.nq >= 10 {
        return None;
    }
    symbols
        .form(f)
        .iter()
        .map(|&(v, a)| (v % 2 == 0 && a == 1.0).then_some((v / 2) as usize))
        .collect()
}

fn number(k: f64, style: Style) -> String {
    match style {
        Style::Rust | Style::Python => {
            let s = format!("{k:?}");
            if style == Style::Rust && !s.contains(['.', 'e', 'E', 'i', 'N']) {
                format!("{s}.0")
            } else {
                s
            }
        }
        _ => {
            if k == k.round() && k.abs() < 1e15 {
                format!("{}", k as i64)
            } else if let Some((p, q)) = small_fraction(k.abs()).filter(|f| f.1 > 1) {
                let sign = if k < 0.0 { "-" } else { "" };
                if style == Style::Latex {
                    format!("{sign}\\frac{{{p}}}{{{q}}}")
                } else {
                    format!("{sign}{p}/{q}")
                }
            } else if k.abs() < 1e-4 || k.abs() >= 1e6 {
                format!("{k:e}")
            } else {
                format!("{k}")
            }
        }
    }
}

/// The text of an angle form: `q2 - q1`, `2 q1`, `q1 + alpha`.
fn form_text(symbols: &Symbols, f: usize, style: Style) -> String {
    let mut terms: Vec<(f64, String)> = symbols
        .form(f)
        .iter()
        .map(|&(v, a)| {
            let name = if v % 2 == 0 {
                atom_name(symbols, Atom::Coordinate((v / 2) as usize).id(), style)
            } else {
                atom_name(symbols, Atom::Parameter((v / 2) as usize).id(), style)
            };
            (a, name)
        })
        .collect();
    terms.sort_by_key(|t| t.0 < 0.0);
    let mul = if matches!(style, Style::Rust | Style::Python) {
        " * "
    } else {
        " "
    };
    let mut s = String::new();
    for (i, (a, name)) in terms.iter().enumerate() {
        let mag = a.abs();
        if i == 0 {
            if *a < 0.0 {
                s.push('-');
            }
        } else {
            s.push_str(if *a < 0.0 { " - " } else { " + " });
        }
        if mag != 1.0 {
            s.push_str(&number(mag, style));
            s.push_str(mul);
        }
        s.push_str(name);
    }
    s
}

/// The name of an atom in a style: `q1` / `q_{1}` / `q[0]`, `q̇1` / `\dot{q}_{1}` /
/// `qd[0]`, a parameter's name (`m_{2}` in LaTeX, `p.m2`, `p["m2"]`), `s1`, `c12` for sums
/// of coordinates, else `sin(q2 - q1)` (text, LaTeX) or a local `s_f3` (code).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Symbols};
/// use nullspace::symbolic::render::{Style, atom_name};
/// let mut symbols = Symbols::new(2, &[("m2".to_string(), 2.0)]);
/// let (s, _) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// assert_eq!(atom_name(&symbols, Atom::Rate(1).id(), Style::Text), "q̇2");
/// assert_eq!(atom_name(&symbols, Atom::Rate(1).id(), Style::Rust), "qd[1]");
/// assert_eq!(atom_name(&symbols, Atom::Parameter(0).id(), Style::Latex), "m_{2}");
/// assert_eq!(atom_name(&symbols, Atom::Parameter(0).id(), Style::Python), "p[\"m2\"]");
/// assert_eq!(atom_name(&symbols, Atom::Sin(0).id(), Style::Text), "s1");
/// let (f, _) = symbols.intern(vec![(0, -1.0), (2, 1.0)]); // q2 − q1
/// assert_eq!(atom_name(&symbols, Atom::Cos(f).id(), Style::Text), "cos(q2 - q1)");
/// assert_eq!(atom_name(&symbols, Atom::Cos(f).id(), Style::Latex), "\\cos(q_{2} - q_{1})");
/// ```
pub fn atom_name(symbols: &Symbols, id: AtomId, style: Style) -> String {
    match (Atom::of(id), style) {
        (Atom::Coordinate(i), Style::Text) => format!("q{}", i + 1),
        (Atom::Coordinate(i), Style::Latex) => format!("q_{{{}}}", i + 1),
        (Atom::Coordinate(i), _) => format!("q[{i}]"),
        (Atom::Rate(i), Style::Text) => format!("q̇{}", i + 1),
        (Atom::Rate(i), Style::Latex) => format!("\\dot{{q}}_{{{}}}", i + 1),
        (Atom::Rate(i), _) => format!("qd[{i}]"),
        (Atom::Parameter(i), style) => {
            let name = &symbols.parameter_names[i];
            match style {
                Style::Text => name.clone(),
                Style::Latex => latex_name(name),
                Style::Rust => format!("p.{name}"),
                Style::Python => format!("p[\"{name}\"]"),
            }
        }
        (Atom::Sin(f) | Atom::Cos(f), style) => {
            let sin = matches!(Atom::of(id), Atom::Sin(_));
            let short = if sin { "s" } else { "c" };
            match (coordinate_sum(symbols, f), style) {
                (Some(idx), Style::Text) => format!(
                    "{short}{}",
                    idx.iter().map(|i| (i + 1).to_string()).collect::<String>()
                ),
                (Some(idx), Style::Latex) => format!(
                    "{short}_{{{}}}",
                    idx.iter().map(|i| (i + 1).to_string()).collect::<String>()
                ),
                (Some(idx), _) => format!(
                    "{short}{}",
                    idx.iter().map(|i| (i + 1).to_string()).collect::<String>()
                ),
                (None, Style::Text) => {
                    format!(
                        "{}({})",
                        if sin { "sin" } else { "cos" },
                        form_text(symbols, f, style)
                    )
                }
                (None, Style::Latex) => format!(
                    "\\{}({})",
                    if sin { "sin" } else { "cos" },
                    form_text(symbols, f, style)
                ),
                (None, _) => format!("{short}_f{f}"),
            }
        }
    }
}

/// The trigonometric locals a set of trees uses, as definitions (`let s1 = (q[0]).sin();`),
/// each once, in atom order. `Style::Rust` gives `let` statements, any other style Python
/// assignments with `math`.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::Symbols;
/// use nullspace::symbolic::render::{Style, trig_definitions};
/// use nullspace::symbolic::simplify::simplify;
/// let mut symbols = Symbols::new(2, &[]);
/// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// let (s2, c2) = symbols.sin_cos(&[(2, 1.0)], 0.0);
/// let t = simplify(&c1.mul(&c2).sub(&s1.mul(&s2)).add(&s1), &mut symbols); // s1 + c12
/// assert_eq!(
///     trig_definitions(&symbols, &[&t, &t], Style::Rust),
///     ["let s1 = (q[0]).sin();", "let c12 = (q[0] + q[1]).cos();"]
/// );
/// assert_eq!(
///     trig_definitions(&symbols, &[&t], Style::Python),
///     ["s1 = math.sin(q[0])", "c12 = math.cos(q[0] + q[1])"]
/// );
/// ```
pub fn trig_definitions(symbols: &Symbols, trees: &[&Tree], style: Style) -> Vec<String> {
    let mut used = BTreeSet::new();
    for t in trees {
        collect_trig(t, &mut used);
    }
    used.into_iter()
        .map(|id| {
            let (Atom::Sin(f) | Atom::Cos(f)) = Atom::of(id) else {
                return String::new();
            };
            let sin = matches!(Atom::of(id), Atom::Sin(_));
            let name = atom_name(symbols, id, style);
            let arg = form_text(symbols, f, style);
            match style {
                Style::Rust => format!(
                    "let {name} = ({arg}).{}();",
                    if sin { "sin" } else { "cos" }
                ),
                _ => format!("{name} = math.{}({arg})", if sin { "sin" } else { "cos" }),
            }
        })
        .collect()
}

fn collect_trig(t: &Tree, used: &mut BTreeSet<AtomId>) {
    match t {
        Tree::Atom(id, _) if id & 3 == 3 => {
            used.insert(*id);
        }
        Tree::Product(f) | Tree::Sum(f) => f.iter().for_each(|x| collect_trig(x, used)),
        Tree::Power(b, _) => collect_trig(b, used),
        Tree::Quotient(a, b) => {
            collect_trig(a, used);
            collect_trig(b, used);
        }
        _ => {}
    }
}

/// Whether a tree prints with a leading minus (so a sum writes `a - b`).
fn negative(t: &Tree) -> bool {
    match t {
        Tree::Number(k) => *k < 0.0,
        Tree::Product(f) => matches!(f.first(), Some(Tree::Number(k)) if *k < 0.0),
        _ => false,
    }
}

fn negated(t: &Tree) -> Tree {
    match t {
        Tree::Number(k) => Tree::Number(-k),
        Tree::Product(f) => {
            let mut f = f.clone();
            if let Some(Tree::Number(k)) = f.first_mut() {
                *k = -*k;
                if *k == 1.0 && f.len() > 1 {
                    f.remove(0);
                }
            }
            if f.len() == 1 {
                f.pop().unwrap_or(Tree::Number(1.0))
            } else {
                Tree::Product(f)
            }
        }
        other => Tree::Product(vec![Tree::Number(-1.0), other.clone()]),
    }
}

/// Renders a tree in a style: sums with ` + ` / ` - `, products by juxtaposition (text),
/// `\,` (LaTeX) or ` * ` (code), powers as `x²` / `x^{2}` / `x.powi(2)` / `x**2`, a
/// coefficient that is a small fraction as `/12` (text) or `\frac{1}{12}` (LaTeX).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// use nullspace::symbolic::render::{Style, render};
/// use nullspace::symbolic::simplify::simplify;
/// let mut symbols = Symbols::new(1, &[("m".to_string(), 1.0), ("l".to_string(), 1.0)]);
/// let (m, l) = (Poly::atom(Atom::Parameter(0)), Poly::atom(Atom::Parameter(1)));
/// let t = simplify(&m.mul(&l).mul(&l).scale(1.0 / 12.0), &mut symbols); // a rod's m l²/12
/// assert_eq!(render(&t, &symbols, Style::Text), "m l²/12");
/// assert_eq!(render(&t, &symbols, Style::Latex), "\\frac{1}{12} \\, m \\, l^{2}");
/// assert_eq!(render(&t, &symbols, Style::Python), "0.08333333333333333 * p[\"m\"] * p[\"l\"]**2");
/// ```
pub fn render(t: &Tree, symbols: &Symbols, style: Style) -> String {
    match t {
        Tree::Number(k) => number(*k, style),
        Tree::Atom(id, e) => power(atom_name(symbols, *id, style), *e, style),
        Tree::Power(b, e) => power(format!("({})", render(b, symbols, style)), *e, style),
        Tree::Sum(items) => {
            let mut s = String::new();
            for (i, item) in items.iter().enumerate() {
                if i == 0 {
                    s.push_str(&render(item, symbols, style));
                } else if negative(item) {
                    // a − (b + c): a negated product can be a bare sum, which keeps its
                    // parentheses
                    s.push_str(" - ");
                    let n = negated(item);
                    let body = render(&n, symbols, style);
                    match n {
                        Tree::Sum(items) if items.len() > 1 => s.push_str(&format!("({body})")),
                        _ => s.push_str(&body),
                    }
                } else {
                    s.push_str(" + ");
                    s.push_str(&render(item, symbols, style));
                }
            }
            s
        }
        Tree::Product(factors) => render_product(factors, symbols, style),
        Tree::Quotient(a, b) => {
            let num = render(a, symbols, style);
            let den = render(b, symbols, style);
            match style {
                Style::Latex => format!("\\frac{{{num}}}{{{den}}}"),
                _ => format!("{} / {}", wrap(a, num), wrap(b, den)),
            }
        }
    }
}

fn wrap(t: &Tree, s: String) -> String {
    match t {
        Tree::Sum(items) if items.len() > 1 => format!("({s})"),
        Tree::Product(_) | Tree::Quotient(..) => format!("({s})"),
        Tree::Number(k) if *k < 0.0 => format!("({s})"),
        _ => s,
    }
}

fn power(base: String, e: i32, style: Style) -> String {
    if e == 1 {
        return base;
    }
    match style {
        Style::Text => format!("{base}{}", superscript(e)),
        Style::Latex => format!("{base}^{{{e}}}"),
        Style::Rust => format!("{base}.powi({e})"),
        Style::Python => format!("{base}**{e}"),
    }
}

fn render_product(factors: &[Tree], symbols: &Symbols, style: Style) -> String {
    let code = matches!(style, Style::Rust | Style::Python);
    let (mut k, rest) = match factors.first() {
        Some(Tree::Number(k)) => (*k, &factors[1..]),
        _ => (1.0, factors),
    };
    let mut s = String::new();
    if k < 0.0 {
        s.push('-');
        k = -k;
    }
    let parts: Vec<String> = rest
        .iter()
        .map(|f| match f {
            Tree::Sum(items) if items.len() > 1 => format!("({})", render(f, symbols, style)),
            Tree::Quotient(..) => format!("({})", render(f, symbols, style)),
            _ => render(f, symbols, style),
        })
        .collect();
    if code {
        let mut all = Vec::new();
        if k != 1.0 || parts.is_empty() {
            all.push(number(k, style));
        }
        all.extend(parts);
        s.push_str(&all.join(" * "));
        return s;
    }
    let sep = if style == Style::Latex { " \\, " } else { " " };
    let fraction = if k != 1.0 && k != k.round() {
        small_fraction(k)
    } else {
        None
    };
    match (fraction, style) {
        (Some((p, q)), Style::Latex) => {
            s.push_str(&format!("\\frac{{{p}}}{{{q}}}"));
            s.push_str(sep);
            s.push_str(&parts.join(sep));
        }
        (Some((p, q)), _) => {
            let mut all = Vec::new();
            if p != 1 || parts.is_empty() {
                all.push(p.to_string());
            }
            all.extend(parts);
            s.push_str(&all.join(sep));
            s.push_str(&format!("/{q}"));
        }
        (None, _) => {
            let mut all = Vec::new();
            if k != 1.0 || parts.is_empty() {
                all.push(number(k, style));
            }
            all.extend(parts);
            s.push_str(&all.join(sep));
        }
    }
    s
}
