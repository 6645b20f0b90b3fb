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
//! sqrt abs exp ln log10 min max`. The parser keeps the syntax tree, so that an expression
//! can be evaluated many times with different parameter values.

use std::collections::BTreeMap;
use std::fmt;

/// A parsed expression.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    root: Node,
}

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Number(f64),
    Name(String),
    Neg(Box<Node>),
    Binary(BinaryOp, Box<Node>, Box<Node>),
    Call(Function, Vec<Node>),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Function {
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
            _ => return None,
        })
    }
}

/// A syntax error: what, and the 1-based column in the expression text.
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

impl Expr {
    /// Parses an expression.
    ///
    /// ```
    /// let e = nullspace::expr::Expr::parse("m*l^2/12").unwrap();
    /// let params = [("m".to_string(), 3.0), ("l".to_string(), 2.0)].into_iter().collect();
    /// assert_eq!(e.eval(&params).unwrap(), 1.0);
    /// ```
    pub fn parse(text: &str) -> Result<Expr, SyntaxError> {
        let tokens = tokenize(text)?;
        let mut p = Parser {
            tokens,
            pos: 0,
            len: text.chars().count(),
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

    /// Evaluates with the given parameter values.
    pub fn eval(&self, params: &BTreeMap<String, f64>) -> Result<f64, EvalError> {
        let v = eval_node(&self.root, params)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(EvalError::NotFinite)
        }
    }

    /// The parameter names the expression uses, in order of first use.
    pub fn names(&self) -> Vec<String> {
        let mut out = Vec::new();
        collect_names(&self.root, &mut out);
        out
    }
}

fn collect_names(n: &Node, out: &mut Vec<String>) {
    match n {
        Node::Number(_) => {}
        Node::Name(s) => {
            if s != "pi" && !out.contains(s) {
                out.push(s.clone());
            }
        }
        Node::Neg(a) => collect_names(a, out),
        Node::Binary(_, a, b) => {
            collect_names(a, out);
            collect_names(b, out);
        }
        Node::Call(_, args) => args.iter().for_each(|a| collect_names(a, out)),
    }
}

fn eval_node(n: &Node, params: &BTreeMap<String, f64>) -> Result<f64, EvalError> {
    Ok(match n {
        Node::Number(x) => *x,
        Node::Name(s) => match params.get(s) {
            Some(v) => *v,
            None if s == "pi" => std::f64::consts::PI,
            None => return Err(EvalError::UnknownName(s.clone())),
        },
        Node::Neg(a) => -eval_node(a, params)?,
        Node::Binary(op, a, b) => {
            let (a, b) = (eval_node(a, params)?, eval_node(b, params)?);
            match op {
                BinaryOp::Add => a + b,
                BinaryOp::Sub => a - b,
                BinaryOp::Mul => a * b,
                BinaryOp::Div => a / b,
                BinaryOp::Pow => a.powf(b),
            }
        }
        Node::Call(f, args) => {
            let x = eval_node(&args[0], params)?;
            let y = || eval_node(&args[1], params);
            match f {
                Function::Sin => x.sin(),
                Function::Cos => x.cos(),
                Function::Tan => x.tan(),
                Function::Asin => x.asin(),
                Function::Acos => x.acos(),
                Function::Atan => x.atan(),
                Function::Atan2 => x.atan2(y()?),
                Function::Sqrt => x.sqrt(),
                Function::Abs => x.abs(),
                Function::Exp => x.exp(),
                Function::Ln => x.ln(),
                Function::Log10 => x.log10(),
                Function::Min => x.min(y()?),
                Function::Max => x.max(y()?),
            }
        }
    })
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
}
