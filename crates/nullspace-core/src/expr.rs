//! Arithmetic expressions over named parameters, as written in model files
//! (`"q2 - d"`, `"-l/2"`, `"m*l^2/12"`).
//!
//! Grammar (usual precedence, `^` binds tightest and is right-associative):
//!
//! ```text
//! expr    := term (('+' | '-') term)*
//! term    := unary (('*' | '/') unary)*
//! unary   := '-' unary | '+' unary | power
//! power   := atom ('^' unary)?
//! atom    := number | name | name '(' expr (',' expr)* ')' | '(' expr ')'
//! ```
//!
//! Names are parameters, or the constant `pi`. Functions: `sin cos tan asin acos atan atan2
//! sqrt abs exp ln log10 min max sign`. The parser keeps the syntax tree, so that an
//! expression can be evaluated many times with different parameter values.
//!
//! # Derivatives and the compiled form
//!
//! [`Expr::derivative`] differentiates symbolically (sum, product, quotient and chain rules;
//! `d(a^b) = b a^(b−1) da` for an exponent free of the variable, else
//! `a^b (db ln a + b da / a)`; `d atan2(y, x) = (x dy − y dx)/(x² + y²)`;
//! `d|a| = sign(a) da`; `min`/`max` through `(a + b ∓ |a − b|)/2`). The result is simplified
//! as it is built: `1·x = x`, `x + 0 = x`, `x^1 = x`, `−(−x) = x`, and constant
//! subexpressions are folded (only when the folded value is finite). Inside a derivative, the
//! structural zero of a term free of the variable cancels its cofactor (`0·x = 0`).
//!
//! # Values: NaN, infinities, limits
//!
//! Simplification ([`Expr::simplified`], [`Expr::replace_names`]) never changes a value, for
//! any finite values of the names: `0·x = 0` is applied only when `x` cannot be infinite or
//! NaN (`0·exp(1000)` stays, and is NaN); `0/x` stays. Zeros are equal whatever their sign,
//! so `atan2` reads −0 as 0. A non-finite intermediate value makes the result NaN (an
//! infinity never comes back finite: `atan(1/0)` and `1/(1/0)` are NaN), so NaN propagates
//! through every function, `min` and `max` included (`max(1, 0/0)` is NaN, not 1), and
//! [`Expr::eval`] reports the result as [`EvalError::NotFinite`]. A literal that is not a finite f64 (`1e999`) is a syntax
//! error, and `Display` writes every number so that it parses back to the same value
//! (a non-finite one built through the API as `(1/0)`, `(-1/0)` or `(0/0)`).
//!
//! Hostile input cannot exhaust the stack: [`Expr::parse`] refuses nesting deeper than
//! [`MAX_DEPTH`] and more than [`MAX_NODES`] operands and operators, with the column; every
//! walk over a tree is iterative, so flat chains up to that size (a sum of 50,000 terms) are
//! evaluated, printed, differentiated, compiled and dropped on a 2 MiB stack.
//! [`Expr::derivative_within`] bounds the work of a derivative.
//!
//! [`Expr::compile`] turns an expression over a list of variables into a [`Compiled`]
//! postfix program: names resolved to slots once, evaluation from a slice with a stack
//! allocated at compile time (no map lookups, no allocation per evaluation).
//!
//! # Examples
//!
//! ```
//! use nullspace::expr::Expr;
//! let h = Expr::parse("q2*cos(q1) - k").unwrap(); // the exam's constraint x = k
//! let grad: Vec<Expr> = ["q1", "q2"].iter().map(|v| h.derivative(v)).collect();
//! let k = h.replace_names(|n| (n == "k").then(|| Expr::number(0.8)));
//! let mut c = k.compile(&["q1", "q2"]).unwrap();
//! assert!((c.eval(&[0.0, 1.0]) - 0.2).abs() < 1e-15);
//! assert_eq!(grad[1].to_string(), "cos(q1)");
//! ```

use std::collections::BTreeMap;
use std::fmt;

/// The deepest nesting [`Expr::parse`] accepts: parentheses, function calls, prefix signs
/// and exponents, counted together (`-(-(x))` is 3 deep, `((x))` is 3). Deeper input is a
/// [`SyntaxError`] at the column where the limit is passed; the parser is recursive descent,
/// and this bound keeps it far inside a 2 MiB thread stack.
///
/// ```
/// use nullspace::expr::{Expr, MAX_DEPTH};
/// let deep = |n: usize| format!("{}x{}", "(".repeat(n), ")".repeat(n));
/// assert!(Expr::parse(&deep(MAX_DEPTH - 1)).is_ok());
/// let err = Expr::parse(&deep(100_000)).unwrap_err();
/// assert!(err.message.contains("nested more than 256 deep"), "{err}");
/// assert_eq!(err.column, MAX_DEPTH + 1);
/// ```
pub const MAX_DEPTH: usize = 256;

/// The most numbers, names and operators an expression may have (so at most this many
/// nodes in its tree). Long flat chains below the limit are fine: every walk over a tree is
/// iterative.
///
/// ```
/// use nullspace::expr::{Expr, MAX_NODES};
/// let sum = |n: usize| vec!["m1"; n].join("+");
/// let e = Expr::parse(&sum(MAX_NODES / 2)).unwrap(); // 50,000 terms, a left-deep tree
/// let m = [("m1".to_string(), 1.0)].into_iter().collect();
/// assert_eq!(e.eval(&m).unwrap(), (MAX_NODES / 2) as f64);
/// assert!(Expr::parse(&sum(MAX_NODES)).unwrap_err().message.contains("more than 100000"));
/// ```
pub const MAX_NODES: usize = 100_000;

/// A parsed expression (the grammar is in the [module docs](self)); `Display` writes it back
/// with the fewest parentheses.
///
/// # Examples
///
/// ```
/// use nullspace::expr::Expr;
/// let e = Expr::parse("2^3^2 - -1").unwrap(); // ^ is right-associative
/// assert_eq!(e.eval(&Default::default()).unwrap(), 513.0);
/// assert_eq!(Expr::parse("(a + b) * c").unwrap().to_string(), "(a + b)*c");
/// assert_eq!(Expr::parse("x*0 + 1*y").unwrap().simplified().to_string(), "y");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    root: Node,
}

/// A node of the syntax tree. Every walk over a tree (evaluation, compilation, display,
/// derivatives, replacement, cloning, comparison and drop) is iterative, through
/// [`Node::fold`] or an explicit stack, so that a long flat chain (`m1 + m1 + …`, a
/// left-deep tree as deep as it is long) cannot overflow the thread's stack. Public for
/// the symbolic engine (`nullspace-symbolic`) only.
#[doc(hidden)]
#[allow(missing_docs)]
pub enum Node {
    Number(f64),
    Name(String),
    Neg(Box<Node>),
    Binary(BinaryOp, Box<Node>, Box<Node>),
    Call(Function, Vec<Node>),
}

impl Node {
    /// The children, left to right.
    pub(crate) fn children(&self) -> impl DoubleEndedIterator<Item = &Node> {
        let (first, second, rest): (Option<&Node>, Option<&Node>, &[Node]) = match self {
            Node::Neg(a) => (Some(a), None, &[]),
            Node::Binary(_, a, b) => (Some(a), Some(b), &[]),
            Node::Call(_, args) => (None, None, args.as_slice()),
            Node::Number(_) | Node::Name(_) => (None, None, &[]),
        };
        first.into_iter().chain(second).chain(rest.iter())
    }

    fn arity(&self) -> usize {
        match self {
            Node::Neg(_) => 1,
            Node::Binary(..) => 2,
            Node::Call(_, args) => args.len(),
            Node::Number(_) | Node::Name(_) => 0,
        }
    }

    /// A post-order walk without recursion: `combine(node, children)` receives the results
    /// of the node's children, left to right, and gives the node's result.
    #[doc(hidden)]
    pub fn fold<T, E>(
        &self,
        mut combine: impl FnMut(&Node, std::vec::Drain<'_, T>) -> Result<T, E>,
    ) -> Result<T, E> {
        let mut pending: Vec<(&Node, bool)> = vec![(self, false)];
        let mut values: Vec<T> = Vec::new();
        while let Some((n, expanded)) = pending.pop() {
            if expanded {
                let start = values.len().saturating_sub(n.arity());
                let v = combine(n, values.drain(start..))?;
                values.push(v);
            } else {
                pending.push((n, true));
                pending.extend(n.children().rev().map(|c| (c, false)));
            }
        }
        match values.pop() {
            Some(v) => Ok(v),
            // not reached: the root always leaves one value
            None => combine(self, Vec::new().drain(..)),
        }
    }

    /// Moves the children that have children of their own into `out` (leaving numbers in
    /// their place), so that dropping `self` recurses no further.
    fn detach_children(&mut self, out: &mut Vec<Node>) {
        let mut detach = |n: &mut Node| {
            if n.arity() > 0 {
                out.push(take(n));
            }
        };
        match self {
            Node::Neg(a) => detach(a),
            Node::Binary(_, a, b) => {
                detach(a);
                detach(b);
            }
            Node::Call(_, args) => args.iter_mut().for_each(detach),
            Node::Number(_) | Node::Name(_) => {}
        }
    }
}

/// The node, leaving the number 0 in its place.
fn take(n: &mut Node) -> Node {
    std::mem::replace(n, Node::Number(0.0))
}

impl Drop for Node {
    fn drop(&mut self) {
        let mut pending = Vec::new();
        self.detach_children(&mut pending);
        while let Some(mut n) = pending.pop() {
            n.detach_children(&mut pending);
        }
    }
}

/// A copy of the node, without any simplification.
fn rebuild(n: &Node, mut children: std::vec::Drain<'_, Node>) -> Node {
    let mut next = || children.next().unwrap_or(Node::Number(f64::NAN));
    match n {
        Node::Number(x) => Node::Number(*x),
        Node::Name(s) => Node::Name(s.clone()),
        Node::Neg(_) => Node::Neg(Box::new(next())),
        Node::Binary(op, ..) => {
            let a = next();
            Node::Binary(*op, Box::new(a), Box::new(next()))
        }
        Node::Call(f, args) => Node::Call(*f, (0..args.len()).map(|_| next()).collect()),
    }
}

impl Clone for Node {
    fn clone(&self) -> Node {
        let copy: Result<Node, std::convert::Infallible> =
            self.fold(|n, children| Ok(rebuild(n, children)));
        match copy {
            Ok(n) => n,
            Err(never) => match never {},
        }
    }
}

impl PartialEq for Node {
    fn eq(&self, other: &Node) -> bool {
        let mut pending = vec![(self, other)];
        while let Some((a, b)) = pending.pop() {
            let same = match (a, b) {
                (Node::Number(x), Node::Number(y)) => x == y,
                (Node::Name(x), Node::Name(y)) => x == y,
                (Node::Neg(_), Node::Neg(_)) => true,
                (Node::Binary(p, ..), Node::Binary(q, ..)) => p == q,
                (Node::Call(f, x), Node::Call(g, y)) => f == g && x.len() == y.len(),
                _ => false,
            };
            if !same {
                return false;
            }
            pending.extend(a.children().zip(b.children()));
        }
        true
    }
}

/// The expression in the syntax [`Expr::parse`] reads (a tree printed by `derive(Debug)`
/// would recurse).
impl fmt::Debug for Node {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Node(")?;
        write_node(self, f)?;
        write!(f, ")")
    }
}

#[doc(hidden)]
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[doc(hidden)]
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Function {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    Sqrt,
    Abs,
    Exp,
    Ln,
    Log10,
    Min,
    Max,
    Sign,
}

impl Function {
    fn from_name(name: &str) -> Option<(Function, usize)> {
        Some(match name {
            "sin" => (Function::Sin, 1),
            "cos" => (Function::Cos, 1),
            "tan" => (Function::Tan, 1),
            "asin" => (Function::Asin, 1),
            "acos" => (Function::Acos, 1),
            "atan" => (Function::Atan, 1),
            "atan2" => (Function::Atan2, 2),
            "sqrt" => (Function::Sqrt, 1),
            "abs" => (Function::Abs, 1),
            "exp" => (Function::Exp, 1),
            "ln" => (Function::Ln, 1),
            "log10" => (Function::Log10, 1),
            "min" => (Function::Min, 2),
            "max" => (Function::Max, 2),
            "sign" => (Function::Sign, 1),
            _ => return None,
        })
    }
}

/// A syntax error: what, and the 1-based column in the expression text.
///
/// # Examples
///
/// ```
/// let err = nullspace::expr::Expr::parse("l/ * 2").unwrap_err();
/// assert_eq!(err.column, 4);
/// assert!(err.to_string().starts_with("column 4: ") && !err.message.is_empty());
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    /// 1-based character column in the expression.
    pub column: usize,
    /// What was expected or found.
    pub message: String,
}

impl fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "column {}: {}", self.column, self.message)
    }
}

/// An evaluation failure: a name that is not defined, or a non-finite result.
///
/// # Examples
///
/// ```
/// use nullspace::expr::{EvalError, Expr};
/// let none = Default::default();
/// assert_eq!(Expr::parse("sqrt(-1)").unwrap().eval(&none), Err(EvalError::NotFinite));
/// assert_eq!(Expr::parse("2*d").unwrap().eval(&none), Err(EvalError::UnknownName("d".into())));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EvalError {
    /// The name is neither a parameter nor `pi`.
    UnknownName(String),
    /// The result is NaN or infinite (e.g. `sqrt(-1)`, `1/0`).
    NotFinite,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::UnknownName(n) => write!(f, "unknown parameter '{n}'"),
            EvalError::NotFinite => write!(f, "the value is not finite"),
        }
    }
}

/// The expression text as error messages quote it: whole when short, else its start and
/// its length (a 300 kB input is not echoed back).
#[doc(hidden)]
pub fn excerpt(text: &str) -> String {
    const SHOWN: usize = 60;
    let count = text.chars().count();
    if count <= SHOWN {
        text.to_string()
    } else {
        let start: String = text.chars().take(SHOWN).collect();
        format!("{start}… ({count} characters)")
    }
}

impl Expr {
    /// Parses an expression.
    ///
    /// # Errors
    ///
    /// A [`SyntaxError`] with the column of the first problem.
    ///
    /// ```
    /// let e = nullspace::expr::Expr::parse("m*l^2/12").unwrap();
    /// let params = [("m".to_string(), 3.0), ("l".to_string(), 2.0)].into_iter().collect();
    /// assert_eq!(e.eval(&params).unwrap(), 1.0);
    /// ```
    pub fn parse(text: &str) -> Result<Expr, SyntaxError> {
        let tokens = tokenize(text)?;
        // every node comes from one number, name or operator token (parentheses and commas
        // make none), so counting those bounds the tree before it is built
        let mut operands = tokens
            .iter()
            .filter(|t| !matches!(t.kind, TokenKind::Op('(' | ')' | ',')));
        if let Some(t) = operands.nth(MAX_NODES) {
            return Err(SyntaxError {
                column: t.column,
                message: format!(
                    "the expression has more than {MAX_NODES} numbers, names and operators (the limit is nullspace::expr::MAX_NODES)"
                ),
            });
        }
        let mut p = Parser {
            tokens,
            pos: 0,
            len: text.chars().count(),
            depth: 0,
        };
        let root = p.expr()?;
        if let Some(t) = p.peek() {
            return Err(SyntaxError {
                column: t.column,
                message: format!("unexpected '{}'", t.kind),
            });
        }
        Ok(Expr { root })
    }

    /// The syntax tree (for the symbolic engine, `nullspace-symbolic`).
    #[doc(hidden)]
    pub fn root(&self) -> &Node {
        &self.root
    }

    /// Evaluates with the given parameter values (`pi` is always defined).
    ///
    /// # Errors
    ///
    /// [`EvalError::UnknownName`] for a name not in `params`, [`EvalError::NotFinite`] for a
    /// NaN or infinite value.
    ///
    /// ```
    /// let e = nullspace::expr::Expr::parse("atan2(1, 1)*4 - pi").unwrap();
    /// assert!(e.eval(&Default::default()).unwrap().abs() < 1e-15);
    /// ```
    pub fn eval(&self, params: &BTreeMap<String, f64>) -> Result<f64, EvalError> {
        let v = eval_node(&self.root, params)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(EvalError::NotFinite)
        }
    }

    /// The parameter names the expression uses, in order of first use.
    ///
    /// ```
    /// let e = nullspace::expr::Expr::parse("b*sin(a) + b/c").unwrap();
    /// assert_eq!(e.names(), vec!["b", "a", "c"]);
    /// ```
    pub fn names(&self) -> Vec<String> {
        let mut out = Vec::new();
        collect_names(&self.root, &mut out);
        out
    }
}

fn collect_names(root: &Node, out: &mut Vec<String>) {
    let mut pending = vec![root];
    while let Some(n) = pending.pop() {
        if let Node::Name(s) = n {
            if s != "pi" && !out.contains(s) {
                out.push(s.clone());
            }
        }
        pending.extend(n.children().rev());
    }
}

fn eval_node(root: &Node, params: &BTreeMap<String, f64>) -> Result<f64, EvalError> {
    root.fold(|n, mut children| {
        let mut next = || children.next().unwrap_or(f64::NAN);
        Ok(match n {
            Node::Number(x) => *x,
            Node::Name(s) => match params.get(s) {
                Some(v) => *v,
                None if s == "pi" => std::f64::consts::PI,
                None => return Err(EvalError::UnknownName(s.clone())),
            },
            Node::Neg(_) => -next(),
            Node::Binary(op, ..) => {
                let a = next();
                op.apply(a, next())
            }
            Node::Call(f, args) => {
                let x = next();
                let y = if args.len() > 1 { next() } else { 0.0 };
                f.apply(x, y)
            }
        })
    })
}

impl BinaryOp {
    #[inline]
    /// `a op b`; NaN when an operand is not finite (an infinity never turns back into a
    /// finite value: `1/(1/0)` is NaN, not 0).
    pub(crate) fn apply(self, a: f64, b: f64) -> f64 {
        if !(a.is_finite() && b.is_finite()) {
            return f64::NAN;
        }
        match self {
            BinaryOp::Add => a + b,
            BinaryOp::Sub => a - b,
            BinaryOp::Mul => a * b,
            BinaryOp::Div => a / b,
            BinaryOp::Pow => a.powf(b),
        }
    }
}

impl Function {
    /// The value at `x` (and `y` for the functions of two arguments; 0 for the others).
    #[inline]
    #[doc(hidden)]
    pub fn apply(self, x: f64, y: f64) -> f64 {
        // as for the operators: no finite value from a non-finite argument (atan(1/0))
        if !(x.is_finite() && y.is_finite()) {
            return f64::NAN;
        }
        match self {
            Function::Sin => x.sin(),
            Function::Cos => x.cos(),
            Function::Tan => x.tan(),
            Function::Asin => x.asin(),
            Function::Acos => x.acos(),
            Function::Atan => x.atan(),
            // −0 is 0 (so that no simplification can move a result across the branch cut:
            // atan2(−0, −1) is π, as atan2(0, −1))
            Function::Atan2 if x == 0.0 => 0.0f64.atan2(y),
            Function::Atan2 => x.atan2(y),
            Function::Sqrt => x.sqrt(),
            Function::Abs => x.abs(),
            Function::Exp => x.exp(),
            Function::Ln => x.ln(),
            Function::Log10 => x.log10(),
            // NaN propagates (checked above: f64::min and f64::max would return the other
            // argument)
            Function::Min => x.min(y),
            Function::Max => x.max(y),
            Function::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    x * 0.0 // 0 stays 0, NaN stays NaN
                }
            }
        }
    }

    fn name(self) -> &'static str {
        match self {
            Function::Sin => "sin",
            Function::Cos => "cos",
            Function::Tan => "tan",
            Function::Asin => "asin",
            Function::Acos => "acos",
            Function::Atan => "atan",
            Function::Atan2 => "atan2",
            Function::Sqrt => "sqrt",
            Function::Abs => "abs",
            Function::Exp => "exp",
            Function::Ln => "ln",
            Function::Log10 => "log10",
            Function::Min => "min",
            Function::Max => "max",
            Function::Sign => "sign",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum TokenKind {
    Number(f64),
    Name(String),
    Op(char),
}

impl fmt::Display for TokenKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TokenKind::Number(x) => write!(f, "{x}"),
            TokenKind::Name(s) => write!(f, "{s}"),
            TokenKind::Op(c) => write!(f, "{c}"),
        }
    }
}

#[derive(Debug, Clone)]
struct Token {
    kind: TokenKind,
    column: usize,
}

fn tokenize(text: &str) -> Result<Vec<Token>, SyntaxError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let s: String = chars[start..i].iter().collect();
            let v: f64 = s.parse().map_err(|_| SyntaxError {
                column,
                message: format!("malformed number '{s}'"),
            })?;
            if !v.is_finite() {
                return Err(SyntaxError {
                    column,
                    message: format!("the number '{s}' is out of range (not a finite f64)"),
                });
            }
            out.push(Token {
                kind: TokenKind::Number(v),
                column,
            });
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Token {
                kind: TokenKind::Name(chars[start..i].iter().collect()),
                column,
            });
        } else if "+-*/^(),".contains(c) {
            out.push(Token {
                kind: TokenKind::Op(c),
                column,
            });
            i += 1;
        } else {
            return Err(SyntaxError {
                column,
                message: format!("unexpected character '{c}'"),
            });
        }
    }
    Ok(out)
}

struct Parser {
    tokens: Vec<Token>,
    pos: usize,
    len: usize,
    /// Active `unary` calls: every nesting (parentheses, function arguments, prefix signs,
    /// exponents) goes through one, so this is the parser's recursion depth.
    depth: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn eat_op(&mut self, op: char) -> bool {
        if matches!(self.peek(), Some(Token { kind: TokenKind::Op(c), .. }) if *c == op) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn end_column(&self) -> usize {
        self.len + 1
    }

    fn expect_op(&mut self, op: char) -> Result<(), SyntaxError> {
        if self.eat_op(op) {
            return Ok(());
        }
        Err(match self.peek() {
            Some(t) => SyntaxError {
                column: t.column,
                message: format!("expected '{op}', found '{}'", t.kind),
            },
            None => SyntaxError {
                column: self.end_column(),
                message: format!("expected '{op}' before the end"),
            },
        })
    }

    fn expr(&mut self) -> Result<Node, SyntaxError> {
        let mut lhs = self.term()?;
        loop {
            let op = if self.eat_op('+') {
                BinaryOp::Add
            } else if self.eat_op('-') {
                BinaryOp::Sub
            } else {
                return Ok(lhs);
            };
            let rhs = self.term()?;
            lhs = Node::Binary(op, Box::new(lhs), Box::new(rhs));
        }
    }

    fn term(&mut self) -> Result<Node, SyntaxError> {
        let mut lhs = self.unary()?;
        loop {
            let op = if self.eat_op('*') {
                BinaryOp::Mul
            } else if self.eat_op('/') {
                BinaryOp::Div
            } else {
                return Ok(lhs);
            };
            let rhs = self.unary()?;
            lhs = Node::Binary(op, Box::new(lhs), Box::new(rhs));
        }
    }

    fn unary(&mut self) -> Result<Node, SyntaxError> {
        if self.depth >= MAX_DEPTH {
            return Err(SyntaxError {
                column: self.peek().map_or(self.end_column(), |t| t.column),
                message: format!(
                    "the expression is nested more than {MAX_DEPTH} deep (parentheses, function calls, signs and exponents; the limit is nullspace::expr::MAX_DEPTH)"
                ),
            });
        }
        self.depth += 1;
        let result = self.unary_inner();
        self.depth -= 1;
        result
    }

    fn unary_inner(&mut self) -> Result<Node, SyntaxError> {
        if self.eat_op('-') {
            return Ok(Node::Neg(Box::new(self.unary()?)));
        }
        if self.eat_op('+') {
            return self.unary();
        }
        self.power()
    }

    fn power(&mut self) -> Result<Node, SyntaxError> {
        let base = self.atom()?;
        if self.eat_op('^') {
            let exponent = self.unary()?;
            return Ok(Node::Binary(
                BinaryOp::Pow,
                Box::new(base),
                Box::new(exponent),
            ));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Node, SyntaxError> {
        let Some(tok) = self.peek().cloned() else {
            return Err(SyntaxError {
                column: self.end_column(),
                message: "unexpected end of expression".into(),
            });
        };
        self.pos += 1;
        match tok.kind {
            TokenKind::Number(x) => Ok(Node::Number(x)),
            TokenKind::Name(name) => {
                if self.eat_op('(') {
                    let Some((f, arity)) = Function::from_name(&name) else {
                        return Err(SyntaxError {
                            column: tok.column,
                            message: format!("unknown function '{name}'"),
                        });
                    };
                    let mut args = vec![self.expr()?];
                    while self.eat_op(',') {
                        args.push(self.expr()?);
                    }
                    self.expect_op(')')?;
                    if args.len() != arity {
                        return Err(SyntaxError {
                            column: tok.column,
                            message: format!(
                                "{name} takes {arity} argument(s), got {}",
                                args.len()
                            ),
                        });
                    }
                    Ok(Node::Call(f, args))
                } else {
                    Ok(Node::Name(name))
                }
            }
            TokenKind::Op('(') => {
                let inner = self.expr()?;
                self.expect_op(')')?;
                Ok(inner)
            }
            TokenKind::Op(c) => Err(SyntaxError {
                column: tok.column,
                message: format!("unexpected '{c}'"),
            }),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Symbolic differentiation, simplification, display and the compiled form.

impl Expr {
    /// The constant `x`.
    ///
    /// ```
    /// assert_eq!(nullspace::expr::Expr::number(2.5).as_number(), Some(2.5));
    /// ```
    pub fn number(x: f64) -> Expr {
        Expr {
            root: Node::Number(x),
        }
    }

    /// The name `name` (a parameter or variable).
    ///
    /// ```
    /// use nullspace::expr::Expr;
    /// assert_eq!(Expr::name("q1"), Expr::parse("q1").unwrap());
    /// ```
    pub fn name(name: &str) -> Expr {
        Expr {
            root: Node::Name(name.to_string()),
        }
    }

    /// The constant value, when the expression is a single number.
    ///
    /// ```
    /// use nullspace::expr::Expr;
    /// assert_eq!(Expr::parse("2*3").unwrap().simplified().as_number(), Some(6.0));
    /// assert_eq!(Expr::parse("x").unwrap().as_number(), None);
    /// ```
    pub fn as_number(&self) -> Option<f64> {
        match self.root {
            Node::Number(x) => Some(x),
            _ => None,
        }
    }

    /// The exact derivative with respect to the name `var` (every other name is a
    /// constant), simplified as it is built (see the module docs).
    ///
    /// ```
    /// use nullspace::expr::Expr;
    /// let e = Expr::parse("q2*cos(q1) - k").unwrap();
    /// assert_eq!(e.derivative("q2").to_string(), "cos(q1)");
    /// assert_eq!(e.derivative("q1").to_string(), "-(q2*sin(q1))");
    /// ```
    pub fn derivative(&self, var: &str) -> Expr {
        let mut unbounded = usize::MAX;
        Expr {
            root: derivative(&self.root, var, &mut unbounded).unwrap_or(Node::Number(f64::NAN)),
        }
    }

    /// [`Expr::derivative`] within a budget of work: `budget` is decreased by one for each
    /// node built and each node copied, and `None` is returned as soon as it would go below
    /// zero (the product rule makes the derivatives of long products grow quadratically, and
    /// second derivatives cubically). Share one budget between the derivatives of a
    /// gradient and a Hessian to bound their formation as a whole.
    ///
    /// ```
    /// use nullspace::expr::Expr;
    /// let mut budget = 1000;
    /// let d = Expr::parse("x^2*sin(x)").unwrap().derivative_within("x", &mut budget).unwrap();
    /// assert_eq!(d, Expr::parse("x^2*sin(x)").unwrap().derivative("x"));
    /// assert!(budget < 1000);
    /// let product = vec!["sin(x)"; 300].join("*"); // d/dx has 300 terms of 300 factors
    /// assert_eq!(Expr::parse(&product).unwrap().derivative_within("x", &mut 10_000), None);
    /// ```
    pub fn derivative_within(&self, var: &str, budget: &mut usize) -> Option<Expr> {
        derivative(&self.root, var, budget).map(|root| Expr { root })
    }

    /// The same expression rebuilt with the simplifications of the module docs.
    ///
    /// ```
    /// let e = nullspace::expr::Expr::parse("-(-x)^1 + 0").unwrap();
    /// assert_eq!(e.simplified().to_string(), "x");
    /// ```
    pub fn simplified(&self) -> Expr {
        self.replace_names(|_| None)
    }

    /// Replaces every name for which `f` gives an expression (e.g. a parameter by its
    /// value, an alias by a canonical name), then simplifies. `pi` is offered to `f` too.
    ///
    /// ```
    /// use nullspace::expr::Expr;
    /// let e = Expr::parse("shoulder + 2*l").unwrap();
    /// let r = e.replace_names(|n| match n {
    ///     "l" => Some(Expr::number(0.5)),
    ///     "shoulder" => Some(Expr::name("q1")),
    ///     _ => None,
    /// });
    /// assert_eq!(r.to_string(), "q1 + 1");
    /// ```
    pub fn replace_names<F: FnMut(&str) -> Option<Expr>>(&self, mut f: F) -> Expr {
        Expr {
            root: replace(&self.root, &mut f),
        }
    }

    /// Compiles the expression over `variables`: variable `i` is read from `values[i]` by
    /// [`Compiled::eval`]. Every name must be a variable or `pi`; the first other name is
    /// returned as [`EvalError::UnknownName`].
    ///
    /// # Errors
    ///
    /// [`EvalError::UnknownName`] for a name that is neither a variable nor `pi`.
    ///
    /// ```
    /// use nullspace::expr::Expr;
    /// let mut c = Expr::parse("q2*cos(q1) - 0.5").unwrap().compile(&["q1", "q2"]).unwrap();
    /// assert!((c.eval(&[0.0, 2.0]) - 1.5).abs() < 1e-15);
    /// ```
    pub fn compile(&self, variables: &[&str]) -> Result<Compiled, EvalError> {
        let mut code = Vec::new();
        let mut depth = 0;
        let mut max_depth = 0;
        self.root
            .fold(|n, _| emit(n, variables, &mut code, &mut depth, &mut max_depth))?;
        Ok(Compiled {
            code,
            stack: vec![0.0; max_depth.max(1)],
        })
    }
}

fn is_number(n: &Node, x: f64) -> bool {
    matches!(n, Node::Number(v) if *v == x)
}

/// Whether the node's value is finite whatever the (finite) values of the names: so that
/// `0·x = 0` does not change a value (`0·exp(1000)` is NaN). Sums and products are not
/// known finite (they can overflow).
fn known_finite(n: &Node) -> bool {
    let mut pending = vec![n];
    while let Some(n) = pending.pop() {
        match n {
            Node::Number(x) if !x.is_finite() => return false,
            Node::Number(_) | Node::Name(_) => {}
            Node::Neg(a) => pending.push(a),
            Node::Call(
                Function::Sin
                | Function::Cos
                | Function::Atan
                | Function::Atan2
                | Function::Abs
                | Function::Sign
                | Function::Min
                | Function::Max,
                args,
            ) => pending.extend(args.iter()),
            Node::Call(..) | Node::Binary(..) => return false,
        }
    }
    true
}

/// Folds `value` into a number when it is finite, else keeps `node`.
fn folded(value: f64, node: impl FnOnce() -> Node) -> Node {
    if value.is_finite() {
        Node::Number(value)
    } else {
        node()
    }
}

fn num(x: f64) -> Node {
    Node::Number(x)
}

fn neg(mut a: Node) -> Node {
    match a {
        Node::Number(x) => Node::Number(-x),
        Node::Neg(ref mut inner) => take(inner),
        a => Node::Neg(Box::new(a)),
    }
}

/// A binary node with the simplifications of the module docs, none of which changes a value
/// (`x + 0 = x`, `1·x = x`, `x^1 = x` hold for every f64, zeros being equal whatever their
/// sign; `0·x = 0` and `x^0 = 1` only for an `x` that is [known finite](known_finite), as a
/// non-finite operand makes the result NaN).
fn binary(op: BinaryOp, mut a: Node, mut b: Node) -> Node {
    if let (Node::Number(x), Node::Number(y)) = (&a, &b) {
        let v = op.apply(*x, *y);
        return folded(v, || Node::Binary(op, Box::new(a), Box::new(b)));
    }
    match op {
        BinaryOp::Add if is_number(&a, 0.0) => b,
        BinaryOp::Add | BinaryOp::Sub if is_number(&b, 0.0) => a,
        BinaryOp::Sub if is_number(&a, 0.0) => neg(b),
        BinaryOp::Mul if is_number(&a, 0.0) && known_finite(&b) => num(0.0),
        BinaryOp::Mul if is_number(&b, 0.0) && known_finite(&a) => num(0.0),
        BinaryOp::Mul if is_number(&a, 1.0) => b,
        BinaryOp::Mul | BinaryOp::Div if is_number(&b, 1.0) => a,
        BinaryOp::Mul if is_number(&a, -1.0) => neg(b),
        BinaryOp::Mul | BinaryOp::Div if is_number(&b, -1.0) => neg(a),
        BinaryOp::Pow if is_number(&b, 0.0) && known_finite(&a) => num(1.0),
        BinaryOp::Pow if is_number(&b, 1.0) => a,
        // pull signs out of products and quotients: a·(−b) = −(a·b)
        BinaryOp::Mul | BinaryOp::Div => match (&mut a, &mut b) {
            (Node::Neg(x), Node::Neg(y)) => binary(op, take(x), take(y)),
            (Node::Neg(x), _) => neg(binary(op, take(x), b)),
            (_, Node::Neg(y)) => neg(binary(op, a, take(y))),
            _ => Node::Binary(op, Box::new(a), Box::new(b)),
        },
        _ => Node::Binary(op, Box::new(a), Box::new(b)),
    }
}

fn add(a: Node, b: Node) -> Node {
    binary(BinaryOp::Add, a, b)
}
fn sub(a: Node, b: Node) -> Node {
    binary(BinaryOp::Sub, a, b)
}
fn mul(a: Node, b: Node) -> Node {
    binary(BinaryOp::Mul, a, b)
}
fn div(a: Node, b: Node) -> Node {
    binary(BinaryOp::Div, a, b)
}
fn pow(a: Node, b: Node) -> Node {
    binary(BinaryOp::Pow, a, b)
}

fn call(f: Function, args: Vec<Node>) -> Node {
    if let [Node::Number(x), rest @ ..] = args.as_slice() {
        let y = match rest {
            [] => Some(0.0),
            [Node::Number(y)] => Some(*y),
            _ => None,
        };
        if let Some(y) = y {
            let v = f.apply(*x, y);
            return folded(v, || Node::Call(f, args));
        }
    }
    Node::Call(f, args)
}

fn call1(f: Function, a: Node) -> Node {
    call(f, vec![a])
}

fn replace(root: &Node, f: &mut dyn FnMut(&str) -> Option<Expr>) -> Node {
    let result: Result<Node, std::convert::Infallible> = root.fold(|n, mut children| {
        let mut next = || children.next().unwrap_or(Node::Number(f64::NAN));
        Ok(match n {
            Node::Number(x) => num(*x),
            Node::Name(s) => match f(s) {
                Some(e) => e.root,
                None => Node::Name(s.clone()),
            },
            Node::Neg(_) => neg(next()),
            Node::Binary(op, ..) => {
                let a = next();
                binary(*op, a, next())
            }
            Node::Call(func, args) => call(*func, (0..args.len()).map(|_| next()).collect()),
        })
    });
    match result {
        Ok(n) => n,
        Err(never) => match never {},
    }
}

/// The derivatives' bookkeeping: copies of subtrees charged to a budget of work.
struct Work<'a> {
    budget: &'a mut usize,
}

impl Work<'_> {
    /// Charges `n` units; `None` when the budget is spent.
    fn charge(&mut self, n: usize) -> Option<()> {
        *self.budget = self.budget.checked_sub(n)?;
        Some(())
    }

    /// A copy of `n`, charged (after the copy, by its size: one walk).
    fn copy(&mut self, n: &Node) -> Option<Node> {
        let mut size = 0;
        let copy: Result<Node, std::convert::Infallible> = n.fold(|n, children| {
            size += 1;
            Ok(rebuild(n, children))
        });
        self.charge(size)?;
        copy.ok()
    }
}

fn is_zero(n: &Node) -> bool {
    is_number(n, 0.0)
}

/// `d·x` for a derivative `d`: zero when `d` is the structural zero of a term free of the
/// variable (the derivative of a function is taken where the function is finite, so `x` is).
fn times(d: Node, x: &Node, work: &mut Work) -> Option<Node> {
    if is_zero(&d) {
        return Some(num(0.0));
    }
    Some(mul(d, work.copy(x)?))
}

/// `x·d`, as [`times`].
fn times_left(x: &Node, d: Node, work: &mut Work) -> Option<Node> {
    if is_zero(&d) {
        return Some(num(0.0));
    }
    Some(mul(work.copy(x)?, d))
}

fn derivative(root: &Node, var: &str, budget: &mut usize) -> Option<Node> {
    let mut work = Work { budget };
    root.fold(|n, children| derivative_step(n, children, var, &mut work).ok_or(()))
        .ok()
}

/// The derivative of `n` from its children's (`children`).
fn derivative_step(
    n: &Node,
    mut children: std::vec::Drain<'_, Node>,
    var: &str,
    work: &mut Work,
) -> Option<Node> {
    work.charge(1)?;
    let mut next = || children.next().unwrap_or(Node::Number(f64::NAN));
    Some(match n {
        Node::Number(_) => num(0.0),
        Node::Name(s) => num(if s == var { 1.0 } else { 0.0 }),
        Node::Neg(_) => neg(next()),
        Node::Binary(op, a, b) => {
            let da = next();
            derivative_of_binary(*op, a, b, da, next(), work)?
        }
        Node::Call(f, args) => {
            let da = next();
            let db = next();
            let a = args.first()?;
            match (f, args.get(1)) {
                (Function::Atan2 | Function::Min | Function::Max, Some(b)) => {
                    derivative_of_binary_function(*f, a, b, da, db, work)?
                }
                _ if is_zero(&da) => num(0.0),
                _ => mul(outer_derivative(*f, work.copy(a)?), da),
            }
        }
    })
}

/// `d(a op b)` from `da` and `db`.
fn derivative_of_binary(
    op: BinaryOp,
    a: &Node,
    b: &Node,
    da: Node,
    db: Node,
    work: &mut Work,
) -> Option<Node> {
    Some(match op {
        BinaryOp::Add => add(da, db),
        BinaryOp::Sub => sub(da, db),
        BinaryOp::Mul => add(times(da, b, work)?, times_left(a, db, work)?),
        BinaryOp::Div if is_zero(&da) && is_zero(&db) => num(0.0),
        BinaryOp::Div if is_zero(&db) => div(da, work.copy(b)?),
        BinaryOp::Div => {
            // (da b − a db) / b²
            let first = if is_zero(&da) {
                num(0.0)
            } else {
                div(da, work.copy(b)?)
            };
            let square = pow(work.copy(b)?, num(2.0));
            sub(first, div(mul(work.copy(a)?, db), square))
        }
        BinaryOp::Pow if is_zero(&da) && is_zero(&db) => num(0.0),
        // exponent free of var: d(a^b) = b a^(b-1) da
        BinaryOp::Pow if is_zero(&db) => {
            let lowered = pow(work.copy(a)?, sub(work.copy(b)?, num(1.0)));
            mul(mul(work.copy(b)?, lowered), da)
        }
        // general: d(a^b) = a^b (db ln a + b da / a)
        BinaryOp::Pow => {
            let whole = pow(work.copy(a)?, work.copy(b)?);
            let log_part = mul(db, call1(Function::Ln, work.copy(a)?));
            let base_part = if is_zero(&da) {
                num(0.0)
            } else {
                div(mul(work.copy(b)?, da), work.copy(a)?)
            };
            mul(whole, add(log_part, base_part))
        }
    })
}

/// `f'(a)` for the functions of one argument.
fn outer_derivative(f: Function, a: Node) -> Node {
    let one_minus_square = |a: Node| sub(num(1.0), pow(a, num(2.0)));
    match f {
        Function::Sin => call1(Function::Cos, a),
        Function::Cos => neg(call1(Function::Sin, a)),
        Function::Tan => div(num(1.0), pow(call1(Function::Cos, a), num(2.0))),
        Function::Asin => div(num(1.0), call1(Function::Sqrt, one_minus_square(a))),
        Function::Acos => neg(div(num(1.0), call1(Function::Sqrt, one_minus_square(a)))),
        Function::Atan => div(num(1.0), add(num(1.0), pow(a, num(2.0)))),
        Function::Sqrt => div(num(1.0), mul(num(2.0), call1(Function::Sqrt, a))),
        Function::Abs => call1(Function::Sign, a),
        Function::Exp => call1(Function::Exp, a),
        Function::Ln => div(num(1.0), a),
        Function::Log10 => div(num(1.0), mul(a, num(std::f64::consts::LN_10))),
        // sign is piecewise constant; atan2, min and max take two arguments
        Function::Sign | Function::Atan2 | Function::Min | Function::Max => num(0.0),
    }
}

/// Derivatives of `atan2(a, b)`, `min(a, b)`, `max(a, b)`, given `da` and `db`.
fn derivative_of_binary_function(
    f: Function,
    a: &Node,
    b: &Node,
    da: Node,
    db: Node,
    work: &mut Work,
) -> Option<Node> {
    if is_zero(&da) && is_zero(&db) {
        return Some(num(0.0));
    }
    let (a, b) = (work.copy(a)?, work.copy(b)?);
    Some(match f {
        // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
        Function::Atan2 => {
            let numerator = sub(times_left(&b, da, work)?, times_left(&a, db, work)?);
            div(numerator, add(pow(b, num(2.0)), pow(a, num(2.0))))
        }
        // min, max = (a + b ∓ |a − b|) / 2
        _ => {
            let sign = if f == Function::Min { -1.0 } else { 1.0 };
            let half_sum = div(add(work.copy(&da)?, work.copy(&db)?), num(2.0));
            let jump = mul(call1(Function::Sign, sub(a, b)), div(sub(da, db), num(2.0)));
            add(half_sum, mul(num(sign), jump))
        }
    })
}

/// Binding strength for display: sums 1, products 2, negation 3, powers 4, atoms 5.
fn precedence(n: &Node) -> u8 {
    match n {
        Node::Binary(BinaryOp::Add | BinaryOp::Sub, ..) => 1,
        Node::Binary(BinaryOp::Mul | BinaryOp::Div, ..) => 2,
        Node::Neg(_) => 3,
        // −0 too: "-0^-1.5" would read back as −(0^−1.5)
        Node::Number(x) if x.is_sign_negative() && !x.is_nan() => 3,
        Node::Binary(BinaryOp::Pow, ..) => 4,
        _ => 5,
    }
}

/// A number as `parse` reads it back: finite values in Rust's shortest round-trip form,
/// the others as the quotients that make them.
fn write_number(x: f64, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    if x.is_nan() {
        write!(f, "(0/0)")
    } else if x == f64::INFINITY {
        write!(f, "(1/0)")
    } else if x == f64::NEG_INFINITY {
        write!(f, "(-1/0)")
    } else {
        write!(f, "{x}")
    }
}

/// Writes `root` with the fewest parentheses, from an explicit stack.
fn write_node(root: &Node, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    enum Item<'a> {
        Node(&'a Node, u8),
        Text(&'static str),
    }
    let mut pending = vec![Item::Node(root, 0)];
    while let Some(item) = pending.pop() {
        let (n, min_precedence) = match item {
            Item::Text(t) => {
                f.write_str(t)?;
                continue;
            }
            Item::Node(n, p) => (n, p),
        };
        if precedence(n) < min_precedence {
            f.write_str("(")?;
            pending.push(Item::Text(")"));
        }
        match n {
            Node::Number(x) => write_number(*x, f)?,
            Node::Name(s) => f.write_str(s)?,
            Node::Neg(a) => {
                f.write_str("-")?;
                pending.push(Item::Node(a, 4));
            }
            Node::Binary(op, a, b) => {
                let (symbol, left, right) = match op {
                    BinaryOp::Add => (" + ", 1, 2),
                    BinaryOp::Sub => (" - ", 1, 2),
                    BinaryOp::Mul => ("*", 2, 3),
                    BinaryOp::Div => ("/", 2, 3),
                    BinaryOp::Pow => ("^", 5, 3),
                };
                pending.push(Item::Node(b, right));
                pending.push(Item::Text(symbol));
                pending.push(Item::Node(a, left));
            }
            Node::Call(func, args) => {
                f.write_str(func.name())?;
                f.write_str("(")?;
                pending.push(Item::Text(")"));
                for (i, a) in args.iter().enumerate().rev() {
                    pending.push(Item::Node(a, 0));
                    if i > 0 {
                        pending.push(Item::Text(", "));
                    }
                }
            }
        }
    }
    Ok(())
}

/// Writes the expression in the syntax [`Expr::parse`] reads back.
impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_node(&self.root, f)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Instruction {
    Constant(f64),
    Variable(usize),
    Neg,
    Binary(BinaryOp),
    Call1(Function),
    Call2(Function),
}

/// Emits the instruction of one node, its children's being emitted already (a post-order
/// walk gives the postfix program); `depth` tracks the values on the stack.
fn emit(
    n: &Node,
    variables: &[&str],
    code: &mut Vec<Instruction>,
    depth: &mut usize,
    max_depth: &mut usize,
) -> Result<(), EvalError> {
    let (instruction, pops) = match n {
        Node::Number(x) => (Instruction::Constant(*x), 0),
        Node::Name(s) => match variables.iter().position(|v| v == s) {
            Some(i) => (Instruction::Variable(i), 0),
            None if s == "pi" => (Instruction::Constant(std::f64::consts::PI), 0),
            None => return Err(EvalError::UnknownName(s.clone())),
        },
        Node::Neg(_) => (Instruction::Neg, 1),
        Node::Binary(op, ..) => (Instruction::Binary(*op), 2),
        Node::Call(f, args) if args.len() == 2 => (Instruction::Call2(*f), 2),
        Node::Call(f, _) => (Instruction::Call1(*f), 1),
    };
    code.push(instruction);
    *depth = depth.saturating_sub(pops) + 1;
    *max_depth = (*max_depth).max(*depth);
    Ok(())
}

/// An expression compiled by [`Expr::compile`]: a postfix program over numbered variables,
/// with its evaluation stack allocated once.
///
/// # Examples
///
/// ```
/// use nullspace::expr::Expr;
/// let mut c = Expr::parse("x^2 + y").unwrap().compile(&["x", "y"]).unwrap();
/// assert_eq!((c.eval(&[3.0, 1.0]), c.eval(&[-1.0, 0.5])), (10.0, 1.5));
/// assert!(c.eval(&[3.0]).is_nan()); // a missing variable reads as NaN
/// assert_eq!(c.as_constant(), None);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Compiled {
    code: Vec<Instruction>,
    stack: Vec<f64>,
}

impl Compiled {
    /// The value for the variable values `values` (in the order given to
    /// [`Expr::compile`]; a missing variable reads as NaN). Does not allocate. The result may
    /// be non-finite (e.g. `sqrt(-1)`): check it where that matters.
    ///
    /// ```
    /// let mut c = nullspace::expr::Expr::parse("sqrt(x)").unwrap().compile(&["x"]).unwrap();
    /// assert_eq!(c.eval(&[4.0]), 2.0);
    /// assert!(c.eval(&[-4.0]).is_nan());
    /// ```
    pub fn eval(&mut self, values: &[f64]) -> f64 {
        let Compiled { code, stack } = self;
        run(code, values, stack)
    }

    /// The stack slots [`Compiled::eval_with`] needs.
    ///
    /// ```
    /// let c = nullspace::expr::Expr::parse("a + b*c").unwrap().compile(&["a", "b", "c"]).unwrap();
    /// assert_eq!(c.depth(), 3);
    /// ```
    pub fn depth(&self) -> usize {
        self.stack.len()
    }

    /// As [`Compiled::eval`] on the caller's stack (at least [`Compiled::depth`] slots; a
    /// shorter one gives NaN), so that a shared program evaluates through `&self`.
    ///
    /// ```
    /// let c = nullspace::expr::Expr::parse("x^2 + y").unwrap().compile(&["x", "y"]).unwrap();
    /// let mut stack = [0.0; 8];
    /// assert_eq!(c.eval_with(&[3.0, 1.0], &mut stack), 10.0);
    /// assert!(c.eval_with(&[3.0, 1.0], &mut [0.0; 1]).is_nan());
    /// ```
    pub fn eval_with(&self, values: &[f64], stack: &mut [f64]) -> f64 {
        if stack.len() < self.stack.len() {
            return f64::NAN;
        }
        run(&self.code, values, stack)
    }

    /// The value, when the program is a single constant (it then does not depend on the
    /// variables).
    ///
    /// ```
    /// use nullspace::expr::Expr;
    /// let c = Expr::parse("2*3 - 1").unwrap().simplified().compile(&["q1"]).unwrap();
    /// assert_eq!(c.as_constant(), Some(5.0));
    /// // `pi` is a name, not folded: a program that reads no variable but is no constant
    /// assert_eq!(Expr::parse("2*pi").unwrap().compile(&["q1"]).unwrap().as_constant(), None);
    /// ```
    pub fn as_constant(&self) -> Option<f64> {
        match self.code.as_slice() {
            [Instruction::Constant(x)] => Some(*x),
            _ => None,
        }
    }
}

/// Runs a postfix program on `s` (at least its depth long).
fn run(code: &[Instruction], values: &[f64], s: &mut [f64]) -> f64 {
    let mut top = 0; // number of values on the stack
    for ins in code {
        match *ins {
            Instruction::Constant(x) => {
                s[top] = x;
                top += 1;
            }
            Instruction::Variable(i) => {
                s[top] = values.get(i).copied().unwrap_or(f64::NAN);
                top += 1;
            }
            Instruction::Neg => s[top - 1] = -s[top - 1],
            Instruction::Binary(op) => {
                top -= 1;
                s[top - 1] = op.apply(s[top - 1], s[top]);
            }
            Instruction::Call1(f) => s[top - 1] = f.apply(s[top - 1], 0.0),
            Instruction::Call2(f) => {
                top -= 1;
                s[top - 1] = f.apply(s[top - 1], s[top]);
            }
        }
    }
    s[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(s: &str, p: &[(&str, f64)]) -> f64 {
        let params = p.iter().map(|(k, v)| (k.to_string(), *v)).collect();
        Expr::parse(s).unwrap().eval(&params).unwrap()
    }

    #[test]
    fn precedence_and_functions() {
        assert_eq!(eval("1 + 2*3", &[]), 7.0);
        assert_eq!(eval("-2^2", &[]), -4.0);
        assert_eq!(eval("2^3^2", &[]), 512.0);
        assert_eq!(eval("(1+2)*3", &[]), 9.0);
        assert_eq!(eval("q2 - d", &[("q2", 1.5), ("d", 0.25)]), 1.25);
        assert!((eval("cos(pi)", &[]) + 1.0).abs() < 1e-15);
        assert_eq!(eval("max(1, 2e1)", &[]), 20.0);
        assert_eq!(eval("1.5e-3*2", &[]), 3e-3);
    }

    #[test]
    fn errors_name_the_column() {
        let e = Expr::parse("1 + * 2").unwrap_err();
        assert_eq!(e.column, 5);
        let e = Expr::parse("sin(1").unwrap_err();
        assert_eq!(e.column, 6);
        let e = Expr::parse("foo(1)").unwrap_err();
        assert!(e.message.contains("unknown function"));
        let e = Expr::parse("2 $ 3").unwrap_err();
        assert_eq!(e.column, 3);
        let p = BTreeMap::new();
        assert_eq!(
            Expr::parse("k + 1").unwrap().eval(&p),
            Err(EvalError::UnknownName("k".into()))
        );
        assert_eq!(
            Expr::parse("1/0").unwrap().eval(&p),
            Err(EvalError::NotFinite)
        );
    }

    fn at(e: &Expr, x: f64, y: f64) -> f64 {
        let params = [("x".to_string(), x), ("y".to_string(), y)]
            .into_iter()
            .collect();
        e.eval(&params).unwrap()
    }

    /// Formulas exercising every rule: product, quotient, chain rule through each function,
    /// powers with constant and variable exponents.
    const FORMULAS: [&str; 16] = [
        "x*y^2 - 3*x",
        "sin(x*y)/(1 + x^2)",
        "cos(x)^3*exp(y)",
        "sqrt(x^2 + y^2 + 1)",
        "ln(2 + sin(x)) * y",
        "x^y",
        "2^(x*y)",
        "atan2(y, x) + atan(x/y)",
        "tan(x/3) - log10(3 + y^2)",
        "asin(x/3) * acos(y/4)",
        "abs(x - y)^2",
        "min(x, y) * max(x^2, y)",
        "-x/(y^3) + (-(x))^2",
        "exp(-x^2/2) * cos(3*y) / sqrt(1 + y^2)",
        "(x - 1)^(-2) + y^0.5",
        "pi*x - sign(y)*y",
    ];

    #[test]
    fn derivatives_match_finite_differences() {
        let points = [(1.3, 2.1), (2.2, 0.7), (1.7, 1.1), (2.9, 2.6)];
        for text in FORMULAS {
            let e = Expr::parse(text).unwrap();
            for (x, y) in points {
                let h = 1e-6;
                for (var, dx, dy) in [("x", h, 0.0), ("y", 0.0, h)] {
                    let d = e.derivative(var);
                    let fd = (at(&e, x + dx, y + dy) - at(&e, x - dx, y - dy)) / (2.0 * h);
                    let got = at(&d, x, y);
                    assert!(
                        (got - fd).abs() <= 1e-6 * (1.0 + fd.abs()),
                        "d/d{var} {text} at ({x}, {y}): {got} vs {fd} (derivative {d})"
                    );
                    // second derivatives: of the derivative, by differences again
                    for (var2, dx2, dy2) in [("x", h, 0.0), ("y", 0.0, h)] {
                        let dd = d.derivative(var2);
                        let fd2 = (at(&d, x + dx2, y + dy2) - at(&d, x - dx2, y - dy2)) / (2.0 * h);
                        let got2 = at(&dd, x, y);
                        assert!(
                            (got2 - fd2).abs() <= 1e-5 * (1.0 + fd2.abs()),
                            "d2/d{var}d{var2} {text} at ({x}, {y}): {got2} vs {fd2}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn compiled_form_and_display_agree_with_the_tree() {
        for text in FORMULAS {
            let e = Expr::parse(text).unwrap();
            let mut c = e.compile(&["x", "y"]).unwrap();
            let d = e.derivative("x").derivative("y");
            let mut cd = d.compile(&["x", "y"]).unwrap();
            // the display parses back to the same function (negative numbers come back as
            // negations, so compare values)
            let (e2, d2) = (
                Expr::parse(&e.to_string()).unwrap(),
                Expr::parse(&d.to_string()).unwrap(),
            );
            for (x, y) in [(1.3, 2.1), (2.2, 0.7)] {
                assert_eq!(at(&e2, x, y), at(&e, x, y), "{text} -> {e}");
                assert_eq!(at(&d2, x, y), at(&d, x, y), "{d}");
                assert_eq!(c.eval(&[x, y]), at(&e, x, y), "{text}");
                assert_eq!(cd.eval(&[x, y]), at(&d, x, y), "{d}");
            }
        }
        // names other than the variables and pi are refused when compiling
        let e = Expr::parse("x + k*pi").unwrap();
        assert_eq!(e.compile(&["x"]), Err(EvalError::UnknownName("k".into())));
        let mut c = e
            .replace_names(|n| (n == "k").then(|| Expr::number(2.0)))
            .compile(&["x"])
            .unwrap();
        assert!((c.eval(&[1.0]) - (1.0 + 2.0 * std::f64::consts::PI)).abs() < 1e-15);
        // a missing variable reads as NaN rather than panicking
        assert!(
            Expr::parse("x*y")
                .unwrap()
                .compile(&["x", "y"])
                .unwrap()
                .eval(&[1.0])
                .is_nan()
        );
    }

    #[test]
    fn simplification_rules() {
        let s = |t: &str| Expr::parse(t).unwrap().simplified().to_string();
        assert_eq!(s("0*x + 1*y"), "y");
        assert_eq!(s("x + 0 - 0"), "x");
        assert_eq!(s("2*3 + x^1"), "6 + x");
        assert_eq!(s("x^0 + 0/2"), "1");
        // value-preserving: 0/y is NaN at y = 0, 0*exp(1000) is NaN
        assert_eq!(s("0/y"), "0/y");
        assert_eq!(s("max(-1, 0*exp(1000))"), "max(-1, 0*exp(1000))");
        assert_eq!(s("0*sin(x) + y"), "y");
        assert_eq!(s("-(-x)"), "x");
        assert_eq!(s("sqrt(4)*x"), "2*x");
        // folding keeps what would not be finite
        assert_eq!(s("1/0 + x"), "1/0 + x");
        let d = |t: &str, v: &str| Expr::parse(t).unwrap().derivative(v).to_string();
        assert_eq!(d("3*x + 5*y", "x"), "3");
        assert_eq!(d("x^2", "x"), "2*x");
        assert_eq!(d("k*sin(x)", "x"), "k*cos(x)");
        assert_eq!(d("y*cos(x)", "y"), "cos(x)");
        assert_eq!(d("y*cos(x)", "z"), "0");
        assert_eq!(Expr::parse("2*pi").unwrap().simplified().as_number(), None);
    }
}
