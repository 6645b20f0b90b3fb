//! A derivation as text, LaTeX, Rust or Python.
//!
//! * text: a header with the notation, then per quantity its title, the numeric check, and
//!   the matrix (laid out as a matrix when its entries are short, else one line per entry,
//!   wrapped at `width` columns);
//! * LaTeX: one `aligned` block per quantity;
//! * Rust / Python: one function per quantity, `f(q, qd, p)`, returning nested arrays
//!   (row-major), with a `Parameters` struct / `PARAMETERS` dict holding the model's values.
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::{Derivation, Options, output};
//! let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
//! let d = Derivation::new(&input, &Options::default()).unwrap();
//! let text = output::text(&d, 100);
//! assert!(text.contains("B — inertia matrix B(q)"), "{text}");
//! assert!(output::latex(&d).contains("\\mathbf{B} &= \\begin{pmatrix}"));
//! assert!(output::rust(&d, "ex2").contains("pub fn inertia_matrix("));
//! assert!(output::python(&d, "ex2").contains("def inertia_matrix(q, qd, p=PARAMETERS):"));
//! ```

use super::derive::{Derivation, Quantity};
use super::poly::{Atom, Point};
use super::render::{Style, render, trig_definitions};
use super::simplify::Tree;

/// A Rust/Python identifier for a quantity: a descriptive name for the dynamics and
/// constraint quantities (`B` → `inertia_matrix`), else the name in lower case with `_` for
/// any other character (`J2P1` → `j2p1`).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let names: Vec<String> = d.quantities.iter().map(output::code_name).collect();
/// assert_eq!(names[0], "inertia_matrix");
/// assert_eq!(names.last().unwrap(), "dynamically_consistent_pinv");
/// ```
pub fn code_name(q: &Quantity) -> String {
    let n = q.name.as_str();
    match n {
        "B" => "inertia_matrix".into(),
        "c" => "coriolis".into(),
        "g" => "gravity".into(),
        "Γ" => "christoffel_symbols".into(),
        "h" => "constraint_h".into(),
        "A" => "constraint_jacobian".into(),
        "Ȧ" => "constraint_jacobian_dot".into(),
        "A B⁻¹ Aᵀ" => "a_binv_at".into(),
        "A_B#" => "dynamically_consistent_pinv".into(),
        "det J_E" => "det_extended_jacobian".into(),
        // det(Jk Jkᵀ) and det Jk (a task's singularity measure)
        other if other.starts_with("det(J") => format!(
            "task_gram_det_{}",
            other
                .trim_start_matches("det(J")
                .split(' ')
                .next()
                .unwrap_or("")
        ),
        other if other.starts_with("det J") => {
            format!("task_det_{}", other.trim_start_matches("det J"))
        }
        other => other
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect(),
    }
}

fn index_label(q: &Quantity, i: usize, j: usize) -> String {
    let m = &q.value.numerator;
    if let Some(l) = q.labels.get(i * m.cols + j) {
        l.clone()
    } else if m.cols == 1 && m.rows == 1 {
        q.name.clone()
    } else if m.cols == 1 {
        format!("{}[{}]", q.name, i + 1)
    } else {
        format!("{}[{},{}]", q.name, i + 1, j + 1)
    }
}

/// Breaks a long expression at top-level ` + ` / ` - ` so that lines fit `width`.
fn wrap(prefix: &str, body: &str, width: usize) -> String {
    let indent = " ".repeat(prefix.chars().count());
    let mut out = String::new();
    let mut line = prefix.to_string();
    let mut depth = 0i32;
    let mut piece = String::new();
    let chars: Vec<char> = body.chars().collect();
    let mut i = 0;
    let flush = |line: &mut String, piece: &mut String, out: &mut String| {
        if line.chars().count() + piece.chars().count() > width && line.trim().len() > indent.len()
        {
            out.push_str(line.trim_end());
            out.push('\n');
            *line = indent.clone();
            let p = piece.trim_start().to_string();
            line.push_str(&p);
        } else {
            line.push_str(piece);
        }
        piece.clear();
    };
    while i < chars.len() {
        let c = chars[i];
        if c == '(' {
            depth += 1;
        } else if c == ')' {
            depth -= 1;
        }
        if depth == 0
            && c == ' '
            && i + 2 < chars.len()
            && (chars[i + 1] == '+' || chars[i + 1] == '-')
            && chars[i + 2] == ' '
        {
            flush(&mut line, &mut piece, &mut out);
        }
        piece.push(c);
        i += 1;
    }
    flush(&mut line, &mut piece, &mut out);
    out.push_str(line.trim_end());
    // a piece longer than the width (a long parenthesis) is broken at spaces
    let mut fitted = String::new();
    for (n, l) in out.lines().enumerate() {
        if n > 0 {
            fitted.push('\n');
        }
        let mut rest: Vec<char> = l.chars().collect();
        while rest.len() > width {
            // break at the last space after the line's own indentation, else mid-word: each
            // pass emits at least one character of content, so the loop ends
            let lead = rest.iter().take_while(|c| **c == ' ').count();
            let cut = (lead + 1..width)
                .rev()
                .find(|&i| rest[i] == ' ')
                .unwrap_or(width.max(lead + 1));
            fitted.extend(&rest[..cut]);
            fitted.push('\n');
            let mut next: Vec<char> = indent.chars().chain("  ".chars()).collect();
            next.extend(rest[cut..].iter().skip_while(|c| **c == ' '));
            rest = next;
        }
        fitted.extend(rest);
    }
    fitted
}

/// A list `a, b, c` after `prefix`, broken between items (never inside one) so that lines
/// fit `width` where the items do; continuation lines are indented under the first item.
fn wrap_items(prefix: &str, items: &[String], width: usize) -> String {
    let indent = " ".repeat(prefix.chars().count());
    let mut out = prefix.to_string();
    let mut line_len = out.chars().count();
    for (k, item) in items.iter().enumerate() {
        let piece = if k + 1 < items.len() {
            format!("{item},")
        } else {
            item.clone()
        };
        let len = piece.chars().count();
        if k > 0 {
            if line_len + 1 + len > width {
                out.push('\n');
                out.push_str(&indent);
                line_len = indent.len();
            } else {
                out.push(' ');
                line_len += 1;
            }
        }
        out.push_str(&piece);
        line_len += len;
    }
    out
}

/// A parameter's value as a person writes it: plain, or in exponent form when very large or
/// very small (`1e20`, not twenty-one digits).
fn compact_number(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Where a scalar quantity of the `det` group vanishes, in the text notation: for a
/// product, one of its factors that depend on the state (`c3 = 0 or sin(q2 - q1) = 0`); for a
/// sum of squared minors, all of them at once (`sin(q2 - q1) = sin(q3 - q1) = 0`). Constant
/// and parameter factors are left out (taken non-zero). `None` for other quantities, and
/// `Some("nowhere …")` when a minor is a non-zero constant.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, What, output};
/// let ex1 = nullspace::io::derive_input::load("builtin:ex1", &[]).unwrap();
/// let options = Options { what: What::parse("det").unwrap(), ..Default::default() };
/// let d = Derivation::new(&ex1, &options).unwrap();
/// let zero = |name: &str| output::zero_set(&d, d.quantity(name).unwrap()).unwrap();
/// assert_eq!(zero("det J_E"), "c3 = 0 or sin(q2 - q1) = 0");
/// assert_eq!(zero("det(J1 J1ᵀ)"), "sin(q2 - q1) = sin(q3 - q1) = sin(q3 - q2) = 0");
/// assert_eq!(zero("det(J2 J2ᵀ)"), "c1 = c2 = 0");
/// ```
pub fn zero_set(d: &Derivation, q: &Quantity) -> Option<String> {
    zero_set_in(d, q, Style::Text)
}

/// [`zero_set`] in a given notation (LaTeX: `c_{3} = 0 \text{ or } …`).
fn zero_set_in(d: &Derivation, q: &Quantity, style: Style) -> Option<String> {
    if q.group != "det" || q.entries.len() != 1 {
        return None;
    }
    let text = |t: &Tree| render(t, &d.symbols, style);
    let words = |w: &str| match style {
        Style::Latex => format!("\\text{{{w}}}"),
        _ => w.to_string(),
    };
    if matches!(q.entries[0], Tree::Number(x) if x == 0.0) {
        return Some(words("everywhere (identically zero)"));
    }
    if !q.square_bases.is_empty() {
        let mut bases: Vec<String> = Vec::new();
        for b in &q.square_bases {
            if matches!(b, Tree::Number(x) if *x == 0.0) {
                continue;
            }
            let factors = state_factors(b);
            if factors.is_empty() {
                return Some(words("nowhere (a minor is a non-zero constant)"));
            }
            let t = text(&product(factors));
            if !bases.contains(&t) {
                bases.push(t);
            }
        }
        return Some(format!("{} = 0", bases.join(" = ")));
    }
    let factors = state_factors(&q.entries[0]);
    if factors.is_empty() {
        return Some(words("nowhere (a non-zero constant)"));
    }
    let mut parts: Vec<String> = Vec::new();
    for f in factors {
        let t = format!("{} = 0", text(&f));
        if !parts.contains(&t) {
            parts.push(t);
        }
    }
    Some(parts.join(&match style {
        Style::Latex => " \\text{ or } ".to_string(),
        _ => " or ".to_string(),
    }))
}

/// The factors of a tree that depend on the state, each to the first power.
fn state_factors(t: &Tree) -> Vec<Tree> {
    match t {
        Tree::Number(_) => Vec::new(),
        Tree::Atom(id, _) if id & 3 == 2 => Vec::new(),
        Tree::Atom(id, _) => vec![Tree::Atom(*id, 1)],
        Tree::Product(fs) => fs.iter().flat_map(state_factors).collect(),
        Tree::Power(base, _) => state_factors(base),
        Tree::Quotient(a, _) => state_factors(a),
        Tree::Sum(items) if items.iter().all(|i| state_factors(i).is_empty()) => Vec::new(),
        sum @ Tree::Sum(_) => vec![sum.clone()],
    }
}

fn product(mut factors: Vec<Tree>) -> Tree {
    if factors.len() == 1 {
        factors.remove(0)
    } else {
        Tree::Product(factors)
    }
}

/// The parameters the quantities use (index order), in an atom or inside an angle.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, What, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let options = Options { what: What::parse("dynamics").unwrap(), ..Default::default() };
/// let d = Derivation::new(&input, &options).unwrap();
/// // B, c and g use neither m1 (link 1's centre of mass is on the axis) nor k
/// let used: Vec<&str> =
///     output::used_parameters(&d).iter().map(|&i| &*d.symbols.parameter_names[i]).collect();
/// assert_eq!(used, ["I1", "I2", "d", "m2"]);
/// ```
pub fn used_parameters(d: &Derivation) -> Vec<usize> {
    let mut used = std::collections::BTreeSet::new();
    fn walk(t: &Tree, d: &Derivation, used: &mut std::collections::BTreeSet<usize>) {
        match t {
            Tree::Atom(id, _) => match Atom::of(*id) {
                Atom::Parameter(i) => {
                    used.insert(i);
                }
                Atom::Sin(f) | Atom::Cos(f) => {
                    for &(v, _) in d.symbols.form(f) {
                        if v % 2 == 1 {
                            used.insert((v / 2) as usize);
                        }
                    }
                }
                _ => {}
            },
            Tree::Product(f) | Tree::Sum(f) => f.iter().for_each(|x| walk(x, d, used)),
            Tree::Power(b, _) => walk(b, d, used),
            Tree::Quotient(a, b) => {
                walk(a, d, used);
                walk(b, d, used);
            }
            Tree::Number(_) => {}
        }
    }
    for q in &d.quantities {
        for t in all_trees(q) {
            walk(t, d, &mut used);
        }
    }
    used.into_iter().collect()
}

/// The text report: coordinates, notation, the parameters used with their values, then
/// per quantity its title, its numeric check and [`quantity_text`], then the notes; lines
/// wrapped at `width` columns.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let text = output::text(&d, 100);
/// assert!(text.starts_with("coordinates: q1 = "), "{text}");
/// assert!(text.contains("notation: s1 = sin q1, c12 = cos(q1 + q2)"));
/// assert!(text.contains("(matches the numeric algorithm to "));
/// assert!(text.lines().all(|l| l.chars().count() <= 100));
/// ```
pub fn text(d: &Derivation, width: usize) -> String {
    let mut s = String::new();
    let coords: Vec<String> = d
        .coordinate_names
        .iter()
        .enumerate()
        .map(|(i, n)| format!("q{} = {n}", i + 1))
        .collect();
    s.push_str(&wrap_items("coordinates: ", &coords, width));
    s.push('\n');
    s.push_str("notation: s1 = sin q1, c12 = cos(q1 + q2), q̇1 = dq1/dt\n");
    let used = used_parameters(d);
    if !used.is_empty() {
        let params: Vec<String> = used
            .iter()
            .map(|&i| {
                format!(
                    "{} = {}",
                    d.symbols.parameter_names[i],
                    compact_number(d.symbols.parameter_values[i])
                )
            })
            .collect();
        s.push_str(&wrap_items(
            "parameters (values used by the checks): ",
            &params,
            width,
        ));
        s.push('\n');
    }
    for q in &d.quantities {
        s.push('\n');
        s.push_str(&wrap("", &format!("{} — {}", q.name, q.title), width));
        s.push('\n');
        if let Some(e) = q.check {
            s.push_str(&format!(
                "  (matches the numeric algorithm to {e:.1e} at {} random states)\n",
                d.check_points
            ));
        }
        s.push_str(&quantity_text(d, q, width));
        if let Some(z) = zero_set(d, q) {
            s.push_str(&wrap("  zero where ", &z, width));
            s.push('\n');
        }
    }
    if !d.notes.is_empty() {
        s.push_str("\nnotes:\n");
        for n in &d.notes {
            s.push_str(&wrap("  - ", n, width));
            s.push('\n');
        }
    }
    s
}

/// One quantity's text: laid out as a matrix when its entries are short (at most 40
/// characters, the whole within `width`), else one entry per line (`B[1,1] = …`, wrapped at
/// `width`); a common denominator is written `(1/D)` and `D = …`.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let a = output::quantity_text(&d, d.quantity("A").unwrap(), 100);
/// assert_eq!(a, "  A = [ -q2 s1  c1 ]\n");
/// let c = output::quantity_text(&d, d.quantity("c").unwrap(), 100);
/// assert_eq!(c, "  c = [ 2 m2 q̇1 q̇2 (q2 - d) ]\n      [     -m2 q̇1² (q2 - d) ]\n");
/// ```
pub fn quantity_text(d: &Derivation, q: &Quantity, width: usize) -> String {
    let m = &q.value.numerator;
    let CodeParts {
        entries: cells,
        denominator: den,
        ..
    } = code_parts(d, q, Style::Text);
    let widths: Vec<usize> = (0..m.cols)
        .map(|j| {
            (0..m.rows)
                .map(|i| cells[i * m.cols + j].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let prefix = match &den {
        Some(_) => format!("  {} = (1/D) ", q.name),
        None => format!("  {} = ", q.name),
    };
    let total: usize = prefix.chars().count() + widths.iter().map(|w| w + 2).sum::<usize>() + 2;
    let mut s = String::new();
    if total <= width
        && widths.iter().all(|&w| w <= 40)
        && !(m.rows == 1 && m.cols == 1)
        && q.labels.is_empty()
    {
        let pad = " ".repeat(prefix.chars().count());
        for i in 0..m.rows {
            s.push_str(if i == 0 { &prefix } else { &pad });
            s.push('[');
            for j in 0..m.cols {
                let c = &cells[i * m.cols + j];
                s.push_str(&format!(" {:>w$} ", c, w = widths[j]));
            }
            s.push_str("]\n");
        }
    } else {
        for i in 0..m.rows {
            for j in 0..m.cols {
                let label = index_label(q, i, j);
                let body = match &den {
                    Some(_) => format!("{} / D", paren(&cells[i * m.cols + j])),
                    None => cells[i * m.cols + j].clone(),
                };
                s.push_str(&wrap(&format!("  {label} = "), &body, width));
                s.push('\n');
            }
        }
    }
    if let Some(den) = den {
        s.push_str(&wrap("  D = ", &den, width));
        s.push('\n');
    }
    s
}

fn paren(s: &str) -> String {
    if s.contains(" + ") || s.contains(" - ") {
        format!("({s})")
    } else {
        s.to_string()
    }
}

fn latex_title(q: &Quantity) -> String {
    match q.name.as_str() {
        "det J_E" => "\\det \\mathbf{J}_E".into(),
        n if n.starts_with("det(J") => {
            let k = n
                .trim_start_matches("det(J")
                .split(' ')
                .next()
                .unwrap_or("");
            format!("\\det(\\mathbf{{J}}_{{{k}}} \\mathbf{{J}}_{{{k}}}^T)")
        }
        n if n.starts_with("det J") => {
            format!("\\det \\mathbf{{J}}_{{{}}}", n.trim_start_matches("det J"))
        }
        "A_B#" => "\\mathbf{A}_B^{\\#}".into(),
        "Ȧ" => "\\dot{\\mathbf{A}}".into(),
        "A B⁻¹ Aᵀ" => "\\mathbf{A}\\mathbf{B}^{-1}\\mathbf{A}^T".into(),
        "Γ" => "\\Gamma".into(),
        n => {
            let split = n
                .trim_end_matches(|c: char| c.is_ascii_digit() || c == 'P')
                .len();
            let (base, rest) = n.split_at(split.max(1));
            let bold = if base.len() == 1 && base.chars().all(|c| c.is_ascii_alphabetic()) {
                format!("\\mathbf{{{base}}}")
            } else {
                base.to_string()
            };
            if rest.is_empty() {
                bold
            } else {
                format!("{bold}_{{{rest}}}")
            }
        }
    }
}

/// LaTeX: one `aligned` block per quantity, matrices as `pmatrix`, a common denominator as
/// `\frac{1}{D}` with `D` on its own line.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let tex = output::latex(&d);
/// let a = "\\mathbf{A} &= \\begin{pmatrix} -q_{2} \\, s_{1} & c_{1} \\end{pmatrix}";
/// assert!(tex.contains(a), "{tex}");
/// assert_eq!(tex.matches("\\begin{aligned}").count(), d.quantities.len());
/// ```
pub fn latex(d: &Derivation) -> String {
    let mut s = String::from(
        "% generated by nullspace derive; s_{1} = \\sin q_1, c_{12} = \\cos(q_1 + q_2)\n",
    );
    for q in &d.quantities {
        let m = &q.value.numerator;
        s.push_str(&format!("% {} — {}\n\\begin{{aligned}}\n", q.name, q.title));
        let CodeParts {
            entries: cells,
            denominator: den,
            ..
        } = code_parts(d, q, Style::Latex);
        let lhs = latex_title(q);
        let scalar = m.rows == 1 && m.cols == 1;
        let body = if scalar {
            cells[0].clone()
        } else {
            let rows: Vec<String> = (0..m.rows)
                .map(|i| {
                    (0..m.cols)
                        .map(|j| cells[i * m.cols + j].clone())
                        .collect::<Vec<_>>()
                        .join(" & ")
                })
                .collect();
            format!(
                "\\begin{{pmatrix}} {} \\end{{pmatrix}}",
                rows.join(" \\\\ ")
            )
        };
        match den {
            Some(den) => s.push_str(&format!(
                "{lhs} &= \\frac{{1}}{{D}} {body}, \\\\\nD &= {den}\n"
            )),
            None => s.push_str(&format!("{lhs} &= {body}\n")),
        }
        if let Some(z) = zero_set_in(d, q, Style::Latex) {
            // a further row of the aligned block
            s.pop();
            s.push_str(&format!(" \\\\\n&\\quad \\text{{zero where }} {z}\n"));
        }
        s.push_str("\\end{aligned}\n\n");
    }
    s
}

fn all_trees(q: &Quantity) -> Vec<&Tree> {
    let mut t: Vec<&Tree> = q.entries.iter().collect();
    if let Some(d) = &q.denominator {
        t.push(d);
    }
    t
}

/// The printed pieces of one quantity in one style: what [`text`], [`latex`], [`rust`] and
/// [`python`] lay out, and what the derivation's check reads back
/// ([`super::readback`]). `definitions` (the trigonometric locals) are empty for text and
/// LaTeX.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::render::Style;
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let a = output::code_parts(&d, d.quantity("A").unwrap(), Style::Rust);
/// assert_eq!(a.entries, ["-q[1] * s1", "c1"]);
/// assert_eq!(a.definitions, ["let s1 = (q[0]).sin();", "let c1 = (q[0]).cos();"]);
/// assert!(a.denominator.is_none());
/// ```
#[derive(Debug, Clone)]
pub struct CodeParts {
    /// Local definitions (`let s1 = (q[0]).sin();`), code styles only.
    pub definitions: Vec<String>,
    /// The common denominator, if any.
    pub denominator: Option<String>,
    /// The entries, row-major.
    pub entries: Vec<String>,
}

/// The printed pieces of a quantity in a style (see [`CodeParts`]).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::render::Style;
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let a = output::code_parts(&d, d.quantity("A").unwrap(), Style::Text);
/// assert_eq!((a.entries, a.definitions.len()), (vec!["-q2 s1".to_string(), "c1".into()], 0));
/// ```
pub fn code_parts(d: &Derivation, q: &Quantity, style: Style) -> CodeParts {
    let definitions = match style {
        Style::Rust | Style::Python => trig_definitions(&d.symbols, &all_trees(q), style),
        Style::Text | Style::Latex => Vec::new(),
    };
    CodeParts {
        definitions,
        denominator: q.denominator.as_ref().map(|t| render(t, &d.symbols, style)),
        entries: q
            .entries
            .iter()
            .map(|t| render(t, &d.symbols, style))
            .collect(),
    }
}

/// Rust source: a `Parameters` struct (the used parameters, with the model's values as
/// `Default`) and one function per quantity,
/// `fn name(q: &[f64; n], qd: &[f64; n], p: &Parameters) -> [[f64; cols]; rows]`.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let src = output::rust(&d, "the RP robot");
/// assert!(src.starts_with("//! the RP robot\n"));
/// let a = "pub fn constraint_jacobian(q: &[f64; 2], qd: &[f64; 2], p: &Parameters) \
///          -> [[f64; 2]; 1]";
/// assert!(src.contains(a), "{src}");
/// assert!(src.contains("            m2: 2.0,"));
/// ```
pub fn rust(d: &Derivation, header: &str) -> String {
    let n = d.symbols.nq;
    let mut s = format!(
        "//! {header}\n//! Generated by `nullspace derive --format rust`; q, qd: generalized coordinates and rates.\n#![allow(non_snake_case, unused_variables, clippy::all)]\n\n/// The model's parameters.\n#[derive(Debug, Clone, Copy)]\npub struct Parameters {{\n"
    );
    let used = used_parameters(d);
    for &i in &used {
        s.push_str(&format!("    pub {}: f64,\n", d.symbols.parameter_names[i]));
    }
    s.push_str(
        "}\n\nimpl Default for Parameters {\n    fn default() -> Self {\n        Parameters {\n",
    );
    for &i in &used {
        let (name, v) = (&d.symbols.parameter_names[i], d.symbols.parameter_values[i]);
        s.push_str(&format!("            {name}: {v:?},\n"));
    }
    s.push_str("        }\n    }\n}\n");
    for q in &d.quantities {
        let m = &q.value.numerator;
        s.push_str(&format!(
            "\n/// {} — {} ({}×{}, row-major).\npub fn {}(q: &[f64; {n}], qd: &[f64; {n}], p: &Parameters) -> [[f64; {}]; {}] {{\n",
            q.name,
            q.title,
            m.rows,
            m.cols,
            code_name(q),
            m.cols,
            m.rows
        ));
        let code = code_parts(d, q, Style::Rust);
        for def in &code.definitions {
            s.push_str(&format!("    {def}\n"));
        }
        let den = match &code.denominator {
            Some(t) => {
                s.push_str(&format!("    let den = {t};\n"));
                " / den"
            }
            None => "",
        };
        s.push_str("    [\n");
        for i in 0..m.rows {
            let row: Vec<String> = (0..m.cols)
                .map(|j| format!("({}){den}", code.entries[i * m.cols + j]))
                .collect();
            s.push_str(&format!("        [{}],\n", row.join(", ")));
        }
        s.push_str("    ]\n}\n");
    }
    s
}

/// Python source: a `PARAMETERS` dict (every parameter) and one function per quantity,
/// `def name(q, qd, p=PARAMETERS)` returning nested lists (only `math`).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let src = output::python(&d, "the RP robot");
/// assert!(src.contains("    \"m2\": 2.0,\n"));
/// assert!(src.contains("def constraint_jacobian(q, qd, p=PARAMETERS):"), "{src}");
/// assert!(src.contains("s1 = math.sin(q[0])"));
/// ```
pub fn python(d: &Derivation, header: &str) -> String {
    let mut s = format!(
        "\"\"\"{header}\n\nGenerated by `nullspace derive --format python`; q, qd: generalized coordinates and rates.\n\"\"\"\nimport math\n\nPARAMETERS = {{\n"
    );
    for (name, v) in d
        .symbols
        .parameter_names
        .iter()
        .zip(&d.symbols.parameter_values)
    {
        s.push_str(&format!("    \"{name}\": {v:?},\n"));
    }
    s.push_str("}\n");
    for q in &d.quantities {
        let m = &q.value.numerator;
        s.push_str(&format!(
            "\n\ndef {}(q, qd, p=PARAMETERS):\n    \"\"\"{} — {} ({}×{}, row-major).\"\"\"\n",
            code_name(q),
            q.name,
            q.title,
            m.rows,
            m.cols
        ));
        let code = code_parts(d, q, Style::Python);
        for def in &code.definitions {
            s.push_str(&format!("    {def}\n"));
        }
        let den = match &code.denominator {
            Some(t) => {
                s.push_str(&format!("    den = {t}\n"));
                " / den"
            }
            None => "",
        };
        s.push_str("    return [\n");
        for i in 0..m.rows {
            let row: Vec<String> = (0..m.cols)
                .map(|j| format!("({}){den}", code.entries[i * m.cols + j]))
                .collect();
            s.push_str(&format!("        [{}],\n", row.join(", ")));
        }
        s.push_str("    ]\n");
    }
    s
}

/// Every quantity's value at a point, row-major (what generated code must reproduce), named
/// by [`code_name`].
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::Point;
/// use nullspace::symbolic::{Derivation, Options, output};
/// let input = nullspace::io::derive_input::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&input, &Options::default()).unwrap();
/// let parameters = d.symbols.parameter_values.clone();
/// let point = Point { q: vec![0.3, 1.0], v: vec![0.0; 2], parameters };
/// let values = output::values_at(&d, &point);
/// let (name, a) = values.iter().find(|v| v.0 == "constraint_jacobian").unwrap();
/// // A = [−q2 s1, c1]
/// assert_eq!(name, "constraint_jacobian");
/// assert!((a[0] + 0.3f64.sin()).abs() < 1e-15 && (a[1] - 0.3f64.cos()).abs() < 1e-15);
/// ```
pub fn values_at(d: &Derivation, point: &Point) -> Vec<(String, Vec<f64>)> {
    d.quantities
        .iter()
        .map(|q| {
            (
                code_name(q),
                d.evaluate(q, point).transpose().as_slice().to_vec(),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A word longer than the line (a 309-digit number once hung the wrap): it is cut, every
    /// line fits, and no character is lost.
    #[test]
    fn wrap_ends_on_words_longer_than_the_line() {
        let long = "9".repeat(309);
        for prefix in [
            "",
            "parameters (values used by the checks): ",
            &" ".repeat(60),
        ] {
            let body = format!("k = {long} + m2 q2 - d");
            let out = wrap(prefix, &body, 100);
            assert!(out.lines().all(|l| l.chars().count() <= 100), "{out}");
            let digits = out.chars().filter(|c| *c == '9').count();
            assert_eq!(digits, 309, "{out}");
            assert!(out.ends_with("- d"), "{out}");
        }
    }

    #[test]
    fn lists_break_between_items() {
        let items: Vec<String> = (0..30)
            .map(|i| format!("m{i} = {}", i as f64 * 0.25))
            .collect();
        let out = wrap_items("parameters: ", &items, 60);
        assert!(
            out.lines().count() > 1 && out.lines().all(|l| l.chars().count() <= 60),
            "{out}"
        );
        for line in out.lines() {
            // no item is split: each line ends with a comma or the last item
            assert!(line.ends_with(',') || line.ends_with("7.25"), "{line}");
        }
        assert_eq!(wrap_items("p: ", &["a = 1".into()], 60), "p: a = 1");
    }

    #[test]
    fn large_and_small_values_in_exponent_form() {
        assert_eq!(compact_number(1e20), "1e20");
        assert_eq!(compact_number(2.5e-7), "2.5e-7");
        assert_eq!(compact_number(0.25), "0.25");
        assert_eq!(compact_number(0.0), "0");
        assert_eq!(compact_number(-123456.0), "-123456");
    }
}
