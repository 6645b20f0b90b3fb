//! Reading printed formulas back: the check of `nullspace derive` evaluates what it prints.
//!
//! Each style of [`super::render`] is parsed by its documented meaning, independently of the
//! tree it was rendered from:
//!
//! - **text**: `q1`, `q̇1`, `s1 = sin q1`, `c12 = cos(q1 + q2)` (fewer than 10 coordinates),
//!   `sin(…)`, `cos(…)`, parameter names, juxtaposition for products, `x²` / `x⁻¹`, `/`;
//! - **LaTeX**: `q_{1}`, `\dot{q}_{1}`, `s_{12}`, `\sin(…)`, `m_{2}`, `\mathrm{name}`, Greek
//!   letters, `\,`, `^{2}`, `\frac{a}{b}`;
//! - **Rust** / **Python**: `q[i]`, `qd[i]`, `p.NAME` / `p["NAME"]`, `*`, `/`,
//!   `x.powi(e)` / `x**e`, and the trigonometric locals defined by the function's own
//!   `let s1 = (q[0]).sin();` / `s1 = math.sin(q[0])` lines ([`Locals::define`]).
//!
//! Precedence: `+ -` below `* /` and juxtaposition (left to right), below unary minus, below
//! powers. A parameter whose name reads as notation (`s1`, `q2`, `c12`) makes a formula
//! ambiguous: it is an error, as is any name that is neither.
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::poly::{Point, Symbols};
//! use nullspace::symbolic::readback::{Locals, parse};
//! use nullspace::symbolic::render::Style;
//! let symbols = Symbols::new(2, &[("l1".to_string(), 0.5), ("m2".to_string(), 2.0)]);
//! let point = Point { q: vec![0.3, 0.4], v: vec![1.0, -1.0], parameters: vec![0.5, 2.0] };
//! let none = Locals::default();
//! let text = parse("-l1 s1 - m2 (c12 + q̇2²)/4", Style::Text, &symbols, &none).unwrap();
//! let want = -0.5 * 0.3f64.sin() - 2.0 * (0.7f64.cos() + 1.0) / 4.0;
//! assert!((text.eval(&point) - want).abs() < 1e-15);
//! let tex = parse("-l_{1} \\, s_{1} - \\frac{1}{4} \\, m_{2} \\, (c_{12} + \\dot{q}_{2}^{2})",
//!     Style::Latex, &symbols, &none).unwrap();
//! assert!((tex.eval(&point) - want).abs() < 1e-15);
//! let mut locals = Locals::default();
//! locals.define("s1 = math.sin(q[0])", Style::Python, &symbols).unwrap();
//! locals.define("c12 = math.cos(q[0] + q[1])", Style::Python, &symbols).unwrap();
//! let py = parse("-p[\"l1\"] * s1 - 0.25 * p[\"m2\"] * (c12 + qd[1]**2)", Style::Python,
//!     &symbols, &locals).unwrap();
//! assert!((py.eval(&point) - want).abs() < 1e-15);
//! // the signs of a negated sum are part of what is read
//! let wrong = parse("-l1 s1 + m2 c12", Style::Text, &symbols, &none).unwrap();
//! assert!((wrong.eval(&point) - want).abs() > 0.1);
//! assert!(parse("x1 + 1", Style::Text, &symbols, &none).unwrap_err().contains("x1"));
//! ```

use super::poly::{Point, Symbols};
use super::render::Style;
use std::collections::HashMap;

/// A formula read back: evaluated at a [`Point`] by [`Expr::eval`].
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Point, Symbols};
/// use nullspace::symbolic::readback::{Expr, Locals, parse};
/// use nullspace::symbolic::render::Style;
/// let symbols = Symbols::new(1, &[]);
/// let e = parse("2 q1²", Style::Text, &symbols, &Locals::default()).unwrap();
/// let point = Point { q: vec![3.0], v: vec![0.0], parameters: vec![] };
/// assert_eq!(e.eval(&point), 18.0);
/// assert!(matches!(e, Expr::Mul(..)));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Number(f64),
    /// Coordinate `q_{i+1}`.
    Coordinate(usize),
    /// Rate `q̇_{i+1}`.
    Rate(usize),
    /// A parameter (index into [`Symbols::parameter_names`]).
    Parameter(usize),
    /// A sum.
    Add(Box<Expr>, Box<Expr>),
    /// A difference.
    Sub(Box<Expr>, Box<Expr>),
    /// A product.
    Mul(Box<Expr>, Box<Expr>),
    /// A quotient.
    Div(Box<Expr>, Box<Expr>),
    /// A negation.
    Neg(Box<Expr>),
    /// An integer power.
    Pow(Box<Expr>, i32),
    /// A sine.
    Sin(Box<Expr>),
    /// A cosine.
    Cos(Box<Expr>),
}

impl Expr {
    /// The value at a point (coordinates, rates and parameters from `point`).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Point;
    /// use nullspace::symbolic::readback::Expr;
    /// let e = Expr::Sin(Box::new(Expr::Coordinate(0)));
    /// let point = Point { q: vec![0.5], v: vec![], parameters: vec![] };
    /// assert_eq!(e.eval(&point), 0.5f64.sin());
    /// ```
    pub fn eval(&self, point: &Point) -> f64 {
        let get = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        match self {
            Expr::Number(k) => *k,
            Expr::Coordinate(i) => get(&point.q, *i),
            Expr::Rate(i) => get(&point.v, *i),
            Expr::Parameter(i) => get(&point.parameters, *i),
            Expr::Add(a, b) => a.eval(point) + b.eval(point),
            Expr::Sub(a, b) => a.eval(point) - b.eval(point),
            Expr::Mul(a, b) => a.eval(point) * b.eval(point),
            Expr::Div(a, b) => a.eval(point) / b.eval(point),
            Expr::Neg(a) => -a.eval(point),
            Expr::Pow(a, e) => a.eval(point).powi(*e),
            Expr::Sin(a) => a.eval(point).sin(),
            Expr::Cos(a) => a.eval(point).cos(),
        }
    }
}

/// The local variables a generated function defines (its sines and cosines), by name.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::Symbols;
/// use nullspace::symbolic::readback::Locals;
/// use nullspace::symbolic::render::Style;
/// let symbols = Symbols::new(2, &[]);
/// let mut locals = Locals::default();
/// locals.define("let s_f3 = (q[1] - q[0]).sin();", Style::Rust, &symbols).unwrap();
/// assert!(locals.define("let x = q[0];", Style::Rust, &symbols).is_err());
/// ```
#[derive(Debug, Clone, Default)]
pub struct Locals(HashMap<String, Expr>);

impl Locals {
    /// Reads one definition line, `let NAME = (ARG).sin();` (Rust) or
    /// `NAME = math.sin(ARG)` (Python), `cos` alike.
    ///
    /// # Errors
    ///
    /// A message when the line is not such a definition or its argument does not parse.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Symbols;
    /// use nullspace::symbolic::readback::Locals;
    /// use nullspace::symbolic::render::Style;
    /// let mut locals = Locals::default();
    /// let symbols = Symbols::new(1, &[]);
    /// assert!(locals.define("c1 = math.cos(q[0])", Style::Python, &symbols).is_ok());
    /// ```
    pub fn define(&mut self, line: &str, style: Style, symbols: &Symbols) -> Result<(), String> {
        let bad = || format!("not a definition of a sine or cosine: {line:?}");
        let (name, rhs) = match style {
            Style::Rust => {
                let body = line
                    .strip_prefix("let ")
                    .and_then(|l| l.strip_suffix(';'))
                    .ok_or_else(bad)?;
                body.split_once(" = ").ok_or_else(bad)?
            }
            _ => line.split_once(" = ").ok_or_else(bad)?,
        };
        let e = parse(rhs, style, symbols, self)?;
        if !matches!(e, Expr::Sin(_) | Expr::Cos(_)) {
            return Err(bad());
        }
        self.0.insert(name.trim().to_string(), e);
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Str(String),
    Symbol(char),
    /// `\name` (LaTeX).
    Command(String),
    /// A superscript exponent (text).
    Super(i32),
}

fn superscript_digit(c: char) -> Option<i32> {
    "⁰¹²³⁴⁵⁶⁷⁸⁹".chars().position(|d| d == c).map(|p| p as i32)
}

fn tokenize(s: &str, style: Style) -> Result<Vec<Token>, String> {
    // LaTeX escapes an underscore in a name (`\_`); a bare one starts a subscript
    let name_char = |d: char| {
        ((d.is_alphanumeric() && superscript_digit(d).is_none()) || d == '\u{307}')
            || (d == '_' && style != Style::Latex)
    };
    let chars: Vec<char> = s.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(&c) = chars.get(i) {
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while chars
                .get(i)
                .is_some_and(|d| d.is_ascii_digit() || *d == '.')
            {
                i += 1;
            }
            if chars.get(i).is_some_and(|e| *e == 'e' || *e == 'E') {
                let mut j = i + 1;
                if chars.get(j).is_some_and(|s| *s == '-' || *s == '+') {
                    j += 1;
                }
                if chars.get(j).is_some_and(|d| d.is_ascii_digit()) {
                    i = j;
                    while chars.get(i).is_some_and(|d| d.is_ascii_digit()) {
                        i += 1;
                    }
                }
            }
            let text: String = chars.get(start..i).unwrap_or_default().iter().collect();
            let k: f64 = text.parse().map_err(|_| format!("bad number {text:?}"))?;
            if !k.is_finite() {
                return Err(format!("number {text:?} is not finite"));
            }
            out.push(Token::Number(k));
        } else if c.is_alphabetic() || (c == '_' && style != Style::Latex) {
            let start = i;
            while chars.get(i).is_some_and(|&d| name_char(d)) {
                i += 1;
            }
            out.push(Token::Name(
                chars.get(start..i).unwrap_or_default().iter().collect(),
            ));
        } else if c == '"' {
            let start = i + 1;
            i += 1;
            while chars.get(i).is_some_and(|d| *d != '"') {
                i += 1;
            }
            out.push(Token::Str(
                chars.get(start..i).unwrap_or_default().iter().collect(),
            ));
            i += 1;
        } else if c == '\\' {
            i += 1;
            let start = i;
            while chars.get(i).is_some_and(|d| d.is_ascii_alphabetic()) {
                i += 1;
            }
            if i == start {
                // `\,` (a thin space: a product), `\_` (an underscore in a name)
                match chars.get(i) {
                    Some(',') => {}
                    Some('_') => out.push(Token::Symbol('_')),
                    other => return Err(format!("unexpected \\{other:?}")),
                }
                i += 1;
            } else {
                out.push(Token::Command(
                    chars.get(start..i).unwrap_or_default().iter().collect(),
                ));
            }
        } else if c == '⁻' || superscript_digit(c).is_some() {
            let negative = c == '⁻';
            if negative {
                i += 1;
            }
            let mut e = 0i32;
            let mut any = false;
            while let Some(d) = chars.get(i).and_then(|&d| superscript_digit(d)) {
                e = e.saturating_mul(10).saturating_add(d);
                any = true;
                i += 1;
            }
            if !any {
                return Err("a superscript minus without digits".into());
            }
            out.push(Token::Super(if negative { -e } else { e }));
        } else if "+-*/^()[]{}.,_".contains(c) {
            out.push(Token::Symbol(c));
            i += 1;
        } else {
            return Err(format!("unexpected character {c:?}"));
        }
    }
    Ok(out)
}

struct Parser<'a> {
    tokens: Vec<Token>,
    pos: usize,
    style: Style,
    symbols: &'a Symbols,
    locals: &'a Locals,
    depth: usize,
}

/// Parses a formula printed in `style` (see the module docs); `locals` are the sines and
/// cosines a generated function defined (empty for text and LaTeX).
///
/// # Errors
///
/// A message naming what does not parse: an unknown or ambiguous name, a syntax error.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Point, Symbols};
/// use nullspace::symbolic::readback::{Locals, parse};
/// use nullspace::symbolic::render::Style;
/// let symbols = Symbols::new(2, &[]);
/// let e = parse("q[1].powi(2) / 4.0", Style::Rust, &symbols, &Locals::default()).unwrap();
/// let point = Point { q: vec![0.0, 3.0], v: vec![0.0; 2], parameters: vec![] };
/// assert_eq!(e.eval(&point), 2.25);
/// assert!(parse("q1 +", Style::Text, &symbols, &Locals::default()).is_err());
/// ```
pub fn parse(text: &str, style: Style, symbols: &Symbols, locals: &Locals) -> Result<Expr, String> {
    let mut p = Parser {
        tokens: tokenize(text, style)?,
        pos: 0,
        style,
        symbols,
        locals,
        depth: 0,
    };
    let e = p.sum()?;
    match p.peek() {
        None => Ok(e),
        Some(t) => Err(format!("unexpected {t:?} in {text:?}")),
    }
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn next(&mut self) -> Option<Token> {
        let t = self.tokens.get(self.pos).cloned();
        self.pos += 1;
        t
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Token::Symbol(c)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: char) -> Result<(), String> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(format!("expected '{c}', found {:?}", self.peek()))
        }
    }

    fn sum(&mut self) -> Result<Expr, String> {
        self.depth += 1;
        if self.depth > 200 {
            return Err("nested too deeply".into());
        }
        let mut e = self.product()?;
        loop {
            if self.eat('+') {
                e = Expr::Add(Box::new(e), Box::new(self.product()?));
            } else if self.eat('-') {
                e = Expr::Sub(Box::new(e), Box::new(self.product()?));
            } else {
                break;
            }
        }
        self.depth -= 1;
        Ok(e)
    }

    /// Whether the next token starts a factor written by juxtaposition (text, LaTeX).
    fn juxtaposed(&self) -> bool {
        matches!(self.style, Style::Text | Style::Latex)
            && matches!(
                self.peek(),
                Some(Token::Number(_) | Token::Name(_) | Token::Command(_) | Token::Symbol('('))
            )
    }

    fn product(&mut self) -> Result<Expr, String> {
        let mut e = self.unary()?;
        loop {
            if self.eat('*') {
                e = Expr::Mul(Box::new(e), Box::new(self.unary()?));
            } else if self.eat('/') {
                e = Expr::Div(Box::new(e), Box::new(self.unary()?));
            } else if self.juxtaposed() {
                e = Expr::Mul(Box::new(e), Box::new(self.unary()?));
            } else {
                break;
            }
        }
        Ok(e)
    }

    fn unary(&mut self) -> Result<Expr, String> {
        if self.eat('-') {
            return Ok(Expr::Neg(Box::new(self.unary()?)));
        }
        self.power()
    }

    fn integer(&mut self) -> Result<i32, String> {
        let negative = self.eat('-');
        match self.next() {
            Some(Token::Number(k)) if k == k.round() && k.abs() < 1e6 => {
                Ok(if negative { -(k as i32) } else { k as i32 })
            }
            t => Err(format!("expected an integer exponent, found {t:?}")),
        }
    }

    fn power(&mut self) -> Result<Expr, String> {
        let mut e = self.primary()?;
        loop {
            match (self.peek().cloned(), self.style) {
                (Some(Token::Super(k)), Style::Text) => {
                    self.pos += 1;
                    e = Expr::Pow(Box::new(e), k);
                }
                (Some(Token::Symbol('^')), Style::Latex) => {
                    self.pos += 1;
                    let k = if self.eat('{') {
                        let k = self.integer()?;
                        self.expect('}')?;
                        k
                    } else {
                        self.integer()?
                    };
                    e = Expr::Pow(Box::new(e), k);
                }
                (Some(Token::Symbol('*')), Style::Python)
                    if self.tokens.get(self.pos + 1) == Some(&Token::Symbol('*')) =>
                {
                    self.pos += 2;
                    e = Expr::Pow(Box::new(e), self.integer()?);
                }
                (Some(Token::Symbol('.')), Style::Rust) => {
                    self.pos += 1;
                    let method = self.next();
                    self.expect('(')?;
                    e = match method {
                        Some(Token::Name(m)) if m == "powi" => {
                            let k = self.integer()?;
                            Expr::Pow(Box::new(e), k)
                        }
                        Some(Token::Name(m)) if m == "sin" => Expr::Sin(Box::new(e)),
                        Some(Token::Name(m)) if m == "cos" => Expr::Cos(Box::new(e)),
                        m => return Err(format!("unknown method {m:?}")),
                    };
                    self.expect(')')?;
                }
                _ => break,
            }
        }
        Ok(e)
    }

    fn group(&mut self, open: char, close: char) -> Result<Expr, String> {
        self.expect(open)?;
        let e = self.sum()?;
        self.expect(close)?;
        Ok(e)
    }

    fn primary(&mut self) -> Result<Expr, String> {
        match self.next() {
            Some(Token::Number(k)) => Ok(Expr::Number(k)),
            Some(Token::Symbol('(')) => {
                let e = self.sum()?;
                self.expect(')')?;
                Ok(e)
            }
            Some(Token::Symbol('{')) if self.style == Style::Latex => {
                let e = self.sum()?;
                self.expect('}')?;
                Ok(e)
            }
            Some(Token::Name(n)) => self.name(n),
            Some(Token::Command(c)) if self.style == Style::Latex => self.command(c),
            t => Err(format!("unexpected {t:?}")),
        }
    }

    fn index(&mut self) -> Result<usize, String> {
        self.expect('[')?;
        let i = self.integer()?;
        self.expect(']')?;
        usize::try_from(i).map_err(|_| format!("negative index {i}"))
    }

    /// A LaTeX subscript `_{…}` read as the characters of a name (`m_{2}` is `m2`).
    fn subscript(&mut self) -> Result<String, String> {
        if !self.eat('_') {
            return Ok(String::new());
        }
        self.expect('{')?;
        let mut s = String::new();
        loop {
            match self.next() {
                Some(Token::Symbol('}')) => return Ok(s),
                Some(Token::Number(k)) if k == k.round() && k >= 0.0 => {
                    s.push_str(&format!("{}", k as u64))
                }
                Some(Token::Name(n)) => s.push_str(&n),
                Some(Token::Symbol('_')) => s.push('_'),
                t => return Err(format!("unexpected {t:?} in a subscript")),
            }
        }
    }

    fn command(&mut self, c: String) -> Result<Expr, String> {
        match c.as_str() {
            "frac" => {
                let a = self.group('{', '}')?;
                let b = self.group('{', '}')?;
                Ok(Expr::Div(Box::new(a), Box::new(b)))
            }
            "sin" | "cos" => {
                let a = self.group('(', ')')?;
                Ok(if c == "sin" {
                    Expr::Sin(Box::new(a))
                } else {
                    Expr::Cos(Box::new(a))
                })
            }
            "dot" => {
                self.expect('{')?;
                let q = self.next();
                self.expect('}')?;
                let sub = self.subscript()?;
                match (q, sub.parse::<usize>()) {
                    (Some(Token::Name(n)), Ok(i))
                        if n == "q" && (1..=self.symbols.nq).contains(&i) =>
                    {
                        Ok(Expr::Rate(i - 1))
                    }
                    _ => Err(format!("unknown rate \\dot{{q}}_{{{sub}}}")),
                }
            }
            "mathrm" => {
                self.expect('{')?;
                let mut name = String::new();
                loop {
                    match self.next() {
                        Some(Token::Symbol('}')) => break,
                        Some(Token::Name(n)) => name.push_str(&n),
                        Some(Token::Number(k)) if k == k.round() && k >= 0.0 => {
                            name.push_str(&format!("{}", k as u64))
                        }
                        Some(Token::Symbol('_')) => name.push('_'),
                        t => return Err(format!("unexpected {t:?} in \\mathrm")),
                    }
                }
                let sub = self.subscript()?;
                self.parameter(&format!("{name}{sub}"))
            }
            greek => {
                let sub = self.subscript()?;
                self.parameter(&format!("{greek}{sub}"))
            }
        }
    }

    fn parameter(&self, name: &str) -> Result<Expr, String> {
        self.symbols
            .parameter(name)
            .map(Expr::Parameter)
            .ok_or_else(|| format!("unknown name {name:?}"))
    }

    /// The notation's meaning of a name (`q2`, `q̇2`, `s12`, `c3`), if any.
    fn notation(&self, name: &str) -> Option<Expr> {
        let nq = self.symbols.nq;
        let digits = |s: &str| -> Option<Vec<usize>> {
            (!s.is_empty())
                .then(|| {
                    s.chars()
                        .map(|c| c.to_digit(10).map(|d| d as usize))
                        .collect()
                })
                .flatten()
        };
        let coordinate = |s: &str| -> Option<usize> {
            let i: usize = s.parse().ok()?;
            (digits(s).is_some() && (1..=nq).contains(&i) && !s.starts_with('0')).then_some(i - 1)
        };
        if let Some(rest) = name.strip_prefix("q\u{307}") {
            return coordinate(rest).map(Expr::Rate);
        }
        if let Some(rest) = name.strip_prefix('q') {
            return coordinate(rest).map(Expr::Coordinate);
        }
        let (trig, rest) = name.split_at(name.len().min(1));
        if (trig == "s" || trig == "c") && nq < 10 {
            let idx = digits(rest)?;
            if idx.iter().any(|&d| d == 0 || d > nq) || idx.windows(2).any(|w| w[0] >= w[1]) {
                return None;
            }
            let mut sum = Expr::Coordinate(idx.first()? - 1);
            for &d in idx.get(1..)? {
                sum = Expr::Add(Box::new(sum), Box::new(Expr::Coordinate(d - 1)));
            }
            return Some(if trig == "s" {
                Expr::Sin(Box::new(sum))
            } else {
                Expr::Cos(Box::new(sum))
            });
        }
        None
    }

    fn name(&mut self, n: String) -> Result<Expr, String> {
        match self.style {
            Style::Text | Style::Latex => {
                if n == "sin" || n == "cos" {
                    let a = self.group('(', ')')?;
                    return Ok(if n == "sin" {
                        Expr::Sin(Box::new(a))
                    } else {
                        Expr::Cos(Box::new(a))
                    });
                }
                let full = if self.style == Style::Latex {
                    format!("{n}{}", self.subscript()?)
                } else {
                    n
                };
                match (self.notation(&full), self.symbols.parameter(&full)) {
                    (Some(_), Some(_)) => Err(format!(
                        "ambiguous name {full:?}: a parameter and the notation's {full}"
                    )),
                    (Some(e), None) => Ok(e),
                    (None, Some(i)) => Ok(Expr::Parameter(i)),
                    (None, None) => Err(format!("unknown name {full:?}")),
                }
            }
            Style::Rust | Style::Python => {
                let bounded = |i: usize, e: fn(usize) -> Expr| {
                    if i < self.symbols.nq {
                        Ok(e(i))
                    } else {
                        Err(format!("index {i} out of range"))
                    }
                };
                match n.as_str() {
                    "q" => bounded(self.index()?, Expr::Coordinate),
                    "qd" => bounded(self.index()?, Expr::Rate),
                    "p" if self.style == Style::Rust => {
                        self.expect('.')?;
                        match self.next() {
                            Some(Token::Name(name)) => self.parameter(&name),
                            t => Err(format!("expected a parameter after p., found {t:?}")),
                        }
                    }
                    "p" => {
                        self.expect('[')?;
                        let name = match self.next() {
                            Some(Token::Str(s)) => s,
                            t => return Err(format!("expected p[\"NAME\"], found {t:?}")),
                        };
                        self.expect(']')?;
                        self.parameter(&name)
                    }
                    "math" if self.style == Style::Python => {
                        self.expect('.')?;
                        let f = self.next();
                        let a = self.group('(', ')')?;
                        match f {
                            Some(Token::Name(f)) if f == "sin" => Ok(Expr::Sin(Box::new(a))),
                            Some(Token::Name(f)) if f == "cos" => Ok(Expr::Cos(Box::new(a))),
                            f => Err(format!("unknown function math.{f:?}")),
                        }
                    }
                    local => self
                        .locals
                        .0
                        .get(local)
                        .cloned()
                        .ok_or_else(|| format!("undefined local {local:?}")),
                }
            }
        }
    }
}
