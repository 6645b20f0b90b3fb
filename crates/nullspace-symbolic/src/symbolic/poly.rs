//! Polynomials in the generalized coordinates, their rates, the model's parameters and the
//! sines and cosines of linear forms in the angles — the canonical form of every derived
//! expression.
//!
//! A [`Poly`] is a sum of monomials `k · Π aᵢ^eᵢ` with floating-point coefficients `k`.
//! Atoms ([`Atom`]) are a coordinate `qᵢ`, a rate `q̇ᵢ`, a parameter, or `sin φ` / `cos φ`
//! for a linear form `φ = Σ aⱼ xⱼ` over coordinates and parameters. Parameters may carry
//! negative exponents (`m/l` is `m l⁻¹`); nothing else may.
//!
//! **Canonical form.** The algebra expands sines and cosines of sums into products of
//! *elementary* forms (one variable each, positive coefficient: `sin(q2 − q1)` becomes
//! `s2 c1 − c2 s1`) and reduces every `sin² φ` to `1 − cos² φ`. Because the pairs
//! `(sin φ, cos φ)` of distinct elementary forms are algebraically independent apart from
//! `sin² + cos² = 1`, and the reduction `s² → 1 − c²` is a Gröbner basis of those
//! relations, two expressions are equal as functions exactly when their canonical forms
//! are equal: like terms collect, and `c1² + s1² − 1` is the zero polynomial. The display
//! forms (angle sums, factored products) are built from it by [`super::simplify`].
//!
//! Coefficients are `f64`. A sum whose value cancels to within 1e-12 of its operands is
//! dropped, so rounding residues do not survive as terms.
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::poly::{Poly, Symbols};
//! let mut symbols = Symbols::new(2, &[]);
//! // sin(q2 − q1) expands into the elementary forms of q1 and q2: s2 c1 − c2 s1
//! let (s21, _) = symbols.sin_cos(&[(0, -1.0), (2, 1.0)], 0.0);
//! let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
//! let (s2, c2) = symbols.sin_cos(&[(2, 1.0)], 0.0);
//! assert_eq!(s21, s2.mul(&c1).sub(&c2.mul(&s1)));
//! // sin² + cos² − 1 is the zero polynomial: equality is decided exactly
//! assert!(s1.mul(&s1).add(&c1.mul(&c1)).sub(&Poly::constant(1.0)).is_zero());
//! ```

use crate::{Error, Result};
use std::collections::{BTreeMap, HashMap};
use std::time::Instant;

/// Index of an atom: the low two bits are its kind (0 coordinate, 1 rate, 2 parameter,
/// 3 trigonometric), the rest its index; a trigonometric index is `2·form + (0 sin | 1 cos)`.
///
/// `id = 4·index + kind`, so ids sort coordinates, rates, parameters and trigonometric atoms
/// of the same index together, and a sine and its cosine differ in bit 2 only.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, AtomId};
/// let q2: AtomId = Atom::Coordinate(1).id();
/// assert_eq!(q2, 4); // index 1, kind 0
/// assert_eq!(Atom::Rate(1).id(), 5);
/// assert_eq!(Atom::Parameter(1).id(), 6);
/// assert_eq!((Atom::Sin(0).id(), Atom::Cos(0).id()), (3, 7)); // 4·(2·0 + 0|1) + 3
/// ```
pub type AtomId = u32;

/// A variable of an angle: a coordinate (even) or a parameter (odd), `2·index + kind`.
///
/// Coordinate `qᵢ₊₁` is `2·i`, parameter `j` is `2·j + 1`.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{AngleVar, Point, Symbols};
/// let mut symbols = Symbols::new(2, &[("alpha".to_string(), 0.5)]);
/// let (q2, alpha): (AngleVar, AngleVar) = (2 * 1, 2 * 0 + 1);
/// // cos(q2 + alpha) at q2 = 0.25
/// let (_, c) = symbols.sin_cos(&[(q2, 1.0), (alpha, 1.0)], 0.0);
/// let point = Point { q: vec![0.0, 0.25], v: vec![0.0; 2], parameters: vec![0.5] };
/// assert!((symbols.eval(&c, &point) - 0.75f64.cos()).abs() < 1e-15);
/// ```
pub type AngleVar = u32;

/// A linear form `Σ aⱼ xⱼ` over angle variables, sorted by variable, no zero coefficient.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Form, Symbols};
/// let mut symbols = Symbols::new(2, &[]);
/// let q2_minus_q1: Form = vec![(0, -1.0), (2, 1.0)];
/// let (index, sign) = symbols.intern(q2_minus_q1.clone());
/// assert_eq!((symbols.form(index), sign), (&q2_minus_q1, 1.0));
/// ```
pub type Form = Vec<(AngleVar, f64)>;

/// What an atom stands for: the variables of a [`Poly`]'s monomials.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Point, Poly, Symbols};
/// let mut symbols = Symbols::new(2, &[("m2".to_string(), 2.0)]);
/// let (s1, _) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// assert_eq!(s1, Poly::atom(Atom::Sin(0))); // sin q1 is form 0's sine
/// let point = Point { q: vec![0.5, 1.5], v: vec![0.1, 0.2], parameters: vec![2.0] };
/// assert_eq!(symbols.atom_value(Atom::Coordinate(1), &point), 1.5);
/// assert_eq!(symbols.atom_value(Atom::Rate(0), &point), 0.1);
/// assert_eq!(symbols.atom_value(Atom::Parameter(0), &point), 2.0);
/// assert_eq!(symbols.atom_value(Atom::Cos(0), &point), 0.5f64.cos());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Atom {
    /// The generalized coordinate `q_{i+1}`.
    Coordinate(usize),
    /// The generalized velocity `q̇_{i+1}`.
    Rate(usize),
    /// A named parameter (index into [`Symbols::parameter_names`]).
    Parameter(usize),
    /// `sin` of a form (index into [`Symbols::form`]).
    Sin(usize),
    /// `cos` of a form.
    Cos(usize),
}

impl Atom {
    /// The atom's id, `4·index + kind` (see [`AtomId`]).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Atom;
    /// assert_eq!(Atom::Coordinate(2).id(), 8);
    /// assert_eq!(Atom::Cos(1).id(), 4 * 3 + 3);
    /// assert_eq!(Atom::of(Atom::Sin(4).id()), Atom::Sin(4));
    /// ```
    pub fn id(self) -> AtomId {
        match self {
            Atom::Coordinate(i) => (i as u32) << 2,
            Atom::Rate(i) => ((i as u32) << 2) | 1,
            Atom::Parameter(i) => ((i as u32) << 2) | 2,
            Atom::Sin(f) => ((2 * f as u32) << 2) | 3,
            Atom::Cos(f) => (((2 * f + 1) as u32) << 2) | 3,
        }
    }

    /// The atom of an id: the inverse of [`Atom::id`].
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Atom;
    /// assert_eq!(Atom::of(5), Atom::Rate(1));
    /// assert_eq!(Atom::of(7), Atom::Cos(0));
    /// use Atom::*;
    /// for a in [Coordinate(3), Rate(0), Parameter(7), Sin(2), Cos(9)] {
    ///     assert_eq!(Atom::of(a.id()), a);
    /// }
    /// ```
    pub fn of(id: AtomId) -> Atom {
        let index = (id >> 2) as usize;
        match id & 3 {
            0 => Atom::Coordinate(index),
            1 => Atom::Rate(index),
            2 => Atom::Parameter(index),
            _ if index % 2 == 0 => Atom::Sin(index / 2),
            _ => Atom::Cos(index / 2),
        }
    }
}

/// The id of the cosine paired with a sine (and vice versa): `sin φ ↔ cos φ`, the same form.
///
/// Only meaningful for trigonometric ids (it flips bit 2).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, trig_partner};
/// assert_eq!(trig_partner(Atom::Sin(3).id()), Atom::Cos(3).id());
/// assert_eq!(trig_partner(Atom::Cos(3).id()), Atom::Sin(3).id());
/// ```
pub fn trig_partner(id: AtomId) -> AtomId {
    id ^ (1 << 2)
}

/// Whether an id is a sine.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, is_sin};
/// assert!(is_sin(Atom::Sin(0).id()));
/// assert!(!is_sin(Atom::Cos(0).id()) && !is_sin(Atom::Coordinate(0).id()));
/// ```
pub fn is_sin(id: AtomId) -> bool {
    matches!(Atom::of(id), Atom::Sin(_))
}

/// The names and forms behind the atoms, and the limits of a derivation.
///
/// A [`Poly`] refers to parameters and angle forms by index; `Symbols` holds the parameter
/// names and values and the interned forms, and does what needs them: building `sin φ` /
/// `cos φ` ([`Symbols::sin_cos`]), differentiation, evaluation, the size and time budgets.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Point, Poly, Symbols};
/// let mut symbols = Symbols::new(2, &[("m2".to_string(), 2.0), ("d".to_string(), 0.25)]);
/// assert_eq!(symbols.parameter("d"), Some(1));
/// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// // ∂(s1² c1)/∂q1 = 2 s1 c1² − s1³, which reduces to 3 s1 c1² − s1 (s1² = 1 − c1²)
/// let p = s1.mul(&s1).mul(&c1);
/// let expected = s1.mul(&c1).mul(&c1).scale(3.0).sub(&s1);
/// assert_eq!(symbols.derivative(&p, 0), expected);
/// let point = Point { q: vec![0.7, 0.0], v: vec![0.0; 2], parameters: vec![2.0, 0.25] };
/// let x = 0.7f64;
/// assert!((symbols.eval(&p, &point) - x.sin().powi(2) * x.cos()).abs() < 1e-14);
/// ```
#[derive(Debug, Clone)]
pub struct Symbols {
    /// Number of generalized coordinates.
    pub nq: usize,
    /// Parameter names, in index order.
    pub parameter_names: Vec<String>,
    /// Parameter values (for numeric checks and generated code defaults).
    pub parameter_values: Vec<f64>,
    /// Parameters replaced by their values in every expression.
    pub fixed: Vec<bool>,
    forms: Vec<Form>,
    form_index: HashMap<Vec<(AngleVar, u64)>, usize>,
    /// Largest number of terms an expression may reach.
    pub max_terms: usize,
    /// When the derivation must stop.
    pub deadline: Option<Instant>,
}

/// The largest number of terms an expression may have by default ([`Symbols::max_terms`]
/// after [`Symbols::new`]; `--max-terms` of `nullspace derive`).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{DEFAULT_MAX_TERMS, Symbols};
/// assert_eq!(Symbols::new(3, &[]).max_terms, DEFAULT_MAX_TERMS);
/// assert_eq!(DEFAULT_MAX_TERMS, 20_000);
/// ```
pub const DEFAULT_MAX_TERMS: usize = 20_000;

impl Symbols {
    /// Symbols for `nq` coordinates and the given parameters (name, value): no parameter
    /// fixed, no form interned, [`DEFAULT_MAX_TERMS`], no deadline.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Symbols;
    /// let symbols = Symbols::new(2, &[("k".to_string(), 0.8)]);
    /// assert_eq!(symbols.nq, 2);
    /// assert_eq!((symbols.parameter_names[0].as_str(), symbols.parameter_values[0]), ("k", 0.8));
    /// assert_eq!(symbols.fixed, vec![false]);
    /// assert!(symbols.deadline.is_none());
    /// ```
    pub fn new(nq: usize, parameters: &[(String, f64)]) -> Self {
        Symbols {
            nq,
            parameter_names: parameters.iter().map(|p| p.0.clone()).collect(),
            parameter_values: parameters.iter().map(|p| p.1).collect(),
            fixed: vec![false; parameters.len()],
            forms: Vec::new(),
            form_index: HashMap::new(),
            max_terms: DEFAULT_MAX_TERMS,
            deadline: None,
        }
    }

    /// The index of a parameter, `None` for an unknown name.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Symbols;
    /// let symbols = Symbols::new(1, &[("a".to_string(), 1.0), ("b".to_string(), 2.0)]);
    /// assert_eq!((symbols.parameter("b"), symbols.parameter("c")), (Some(1), None));
    /// ```
    pub fn parameter(&self, name: &str) -> Option<usize> {
        self.parameter_names.iter().position(|n| n == name)
    }

    /// The form with this index (as interned by [`Symbols::intern`]).
    ///
    /// # Panics
    ///
    /// When no form has this index.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Symbols;
    /// let mut symbols = Symbols::new(2, &[]);
    /// symbols.sin_cos(&[(0, 1.0), (2, 1.0)], 0.0); // sin/cos(q1 + q2) interns q1 and q2
    /// assert_eq!(symbols.form(0), &vec![(0, 1.0)]);
    /// assert_eq!(symbols.form(1), &vec![(2, 1.0)]);
    /// ```
    pub fn form(&self, index: usize) -> &Form {
        &self.forms[index]
    }

    /// Interns a form; returns its index and the sign it was normalized by (the coefficient
    /// of the last variable is made positive, so that differences read `q2 − q1` as in the
    /// exam: `sin(−φ) = −sin φ`, `cos(−φ) = cos φ`).
    ///
    /// Equal forms (bit for bit) get the same index.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Symbols;
    /// let mut symbols = Symbols::new(2, &[]);
    /// // q1 − q2 is stored as q2 − q1, with sign −1
    /// let (f, sign) = symbols.intern(vec![(0, 1.0), (2, -1.0)]);
    /// assert_eq!((symbols.form(f), sign), (&vec![(0, -1.0), (2, 1.0)], -1.0));
    /// assert_eq!(symbols.intern(vec![(0, -1.0), (2, 1.0)]), (f, 1.0));
    /// ```
    pub fn intern(&mut self, mut form: Form) -> (usize, f64) {
        let sign = if form.last().is_some_and(|t| t.1 < 0.0) {
            for t in form.iter_mut() {
                t.1 = -t.1;
            }
            -1.0
        } else {
            1.0
        };
        let key: Vec<(AngleVar, u64)> = form.iter().map(|&(v, a)| (v, a.to_bits())).collect();
        if let Some(&i) = self.form_index.get(&key) {
            return (i, sign);
        }
        self.forms.push(form);
        self.form_index.insert(key, self.forms.len() - 1);
        (self.forms.len() - 1, sign)
    }

    /// Errors when the time budget is spent (`now > deadline`); `what` names the step in the
    /// message.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] when [`Symbols::deadline`] has passed.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Symbols;
    /// use std::time::{Duration, Instant};
    /// let mut symbols = Symbols::new(1, &[]);
    /// assert!(symbols.check_time("B(q)").is_ok()); // no deadline
    /// symbols.deadline = Some(Instant::now() - Duration::from_millis(1));
    /// let err = symbols.check_time("B(q)").unwrap_err();
    /// assert!(err.to_string().contains("stopped while computing B(q)"), "{err}");
    /// ```
    pub fn check_time(&self, what: &str) -> Result<()> {
        if let Some(d) = self.deadline
            && Instant::now() > d
        {
            return Err(Error::OutOfRange {
                what: "derive".into(),
                message: format!(
                    "stopped while computing {what}: the time budget is spent (raise --budget, or ask for less with --what)"
                ),
            });
        }
        Ok(())
    }

    /// Errors when an expression is over the size budget (more than
    /// [`Symbols::max_terms`] terms), or the time budget is spent.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] naming `what`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let mut symbols = Symbols::new(1, &[]);
    /// let p = Poly::atom(Atom::Coordinate(0)).add(&Poly::constant(1.0)); // q1 + 1
    /// assert!(symbols.check_size(&p, "f").is_ok());
    /// symbols.max_terms = 1;
    /// assert!(symbols.check_size(&p, "f").unwrap_err().to_string().contains("2 terms"));
    /// ```
    pub fn check_size(&self, p: &Poly, what: &str) -> Result<()> {
        if p.terms.len() > self.max_terms {
            return Err(Error::OutOfRange {
                what: "derive".into(),
                message: format!(
                    "stopped while computing {what}: an expression reached {} terms, over the limit of {} (raise --max-terms, or ask for less with --what)",
                    p.terms.len(),
                    self.max_terms
                ),
            });
        }
        self.check_time(what)
    }

    /// The elementary form `a·x` (a ≠ 0) as (sin, cos) polynomials.
    fn elementary(&mut self, var: AngleVar, a: f64) -> (Poly, Poly) {
        let (f, sign) = self.intern(vec![(var, a)]);
        (
            Poly::atom(Atom::Sin(f)).scale(sign),
            Poly::atom(Atom::Cos(f)),
        )
    }

    /// `(sin φ, cos φ)` of `φ = Σ aⱼ xⱼ + offset`, expanded into elementary forms.
    ///
    /// One variable at a time, by the addition formulas
    /// `sin(ψ + a x) = sin ψ cos(a x) + cos ψ sin(a x)`,
    /// `cos(ψ + a x) = cos ψ cos(a x) − sin ψ sin(a x)`, starting from the constant offset
    /// (its sine and cosine [`snap`]ped); each `a x` is an interned elementary form with
    /// `a > 0` (`sin(−x) = −sin x`).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let mut symbols = Symbols::new(2, &[]);
    /// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// assert_eq!((s1.clone(), c1.clone()), (Poly::atom(Atom::Sin(0)), Poly::atom(Atom::Cos(0))));
    /// assert_eq!(s1.mul(&s1).add(&c1.mul(&c1)), Poly::constant(1.0));
    /// // cos(q1 + π/2) = −sin q1
    /// let (_, c) = symbols.sin_cos(&[(0, 1.0)], std::f64::consts::FRAC_PI_2);
    /// assert_eq!(c, s1.scale(-1.0));
    /// ```
    pub fn sin_cos(&mut self, form: &[(AngleVar, f64)], offset: f64) -> (Poly, Poly) {
        let (so, co) = offset.sin_cos();
        let mut s = Poly::constant(snap(so));
        let mut c = Poly::constant(snap(co));
        for &(var, a) in form {
            if a == 0.0 {
                continue;
            }
            let (st, ct) = self.elementary(var, a);
            let s_next = s.mul(&ct).add(&c.mul(&st));
            let c_next = c.mul(&ct).sub(&s.mul(&st));
            s = s_next;
            c = c_next;
        }
        (s, c)
    }

    /// The value of an atom at a point.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Point, Symbols};
    /// let mut symbols = Symbols::new(2, &[]);
    /// symbols.sin_cos(&[(2, 2.0)], 0.0); // form 0 = 2 q2
    /// let point = Point { q: vec![0.1, 0.3], v: vec![-1.0, 0.0], parameters: vec![] };
    /// assert_eq!(symbols.atom_value(Atom::Sin(0), &point), 0.6f64.sin());
    /// assert_eq!(symbols.atom_value(Atom::Rate(0), &point), -1.0);
    /// ```
    pub fn atom_value(&self, atom: Atom, point: &Point) -> f64 {
        match atom {
            Atom::Coordinate(i) => point.q[i],
            Atom::Rate(i) => point.v[i],
            Atom::Parameter(i) => point.parameters[i],
            Atom::Sin(f) => self.form_value(f, point).sin(),
            Atom::Cos(f) => self.form_value(f, point).cos(),
        }
    }

    /// The value `Σ aⱼ xⱼ` of form `f` at a point.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Point, Symbols};
    /// let mut symbols = Symbols::new(2, &[("alpha".to_string(), 0.5)]);
    /// let (f, _) = symbols.intern(vec![(0, -1.0), (1, 2.0)]); // −q1 + 2 alpha
    /// let point = Point { q: vec![0.25, 0.0], v: vec![0.0; 2], parameters: vec![0.5] };
    /// assert_eq!(symbols.form_value(f, &point), 0.75);
    /// ```
    pub fn form_value(&self, f: usize, point: &Point) -> f64 {
        self.forms[f]
            .iter()
            .map(|&(v, a)| {
                a * if v % 2 == 0 {
                    point.q[(v / 2) as usize]
                } else {
                    point.parameters[(v / 2) as usize]
                }
            })
            .sum()
    }

    /// `∂p/∂qᵢ` (`i` 0-based), term by term with the product rule:
    /// `∂qᵢᵉ = e qᵢᵉ⁻¹`, `∂ sin φ = aᵢ cos φ`, `∂ cos φ = −aᵢ sin φ` (aᵢ the coefficient of qᵢ
    /// in φ); the result is reduced.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let mut symbols = Symbols::new(2, &[]);
    /// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// let q2 = Poly::atom(Atom::Coordinate(1));
    /// // ∂(q2 c1)/∂q1 = −q2 s1, ∂(q2 c1)/∂q2 = c1
    /// let x = q2.mul(&c1);
    /// assert_eq!(symbols.derivative(&x, 0), q2.mul(&s1).scale(-1.0));
    /// assert_eq!(symbols.derivative(&x, 1), c1);
    /// ```
    pub fn derivative(&self, p: &Poly, i: usize) -> Poly {
        let mut out = Poly::zero();
        let qi = Atom::Coordinate(i).id();
        for (mono, &k) in &p.terms {
            for (pos, &(id, e)) in mono.iter().enumerate() {
                let factor: Option<(f64, Option<AtomId>)> = if id == qi {
                    Some((e as f64, None))
                } else if id & 3 == 3 {
                    let f = ((id >> 2) / 2) as usize;
                    let a = self.forms[f]
                        .iter()
                        .find(|t| t.0 == 2 * i as u32)
                        .map_or(0.0, |t| t.1);
                    if a == 0.0 {
                        None
                    } else if is_sin(id) {
                        Some((e as f64 * a, Some(trig_partner(id))))
                    } else {
                        Some((-(e as f64) * a, Some(trig_partner(id))))
                    }
                } else {
                    None
                };
                let Some((k2, extra)) = factor else { continue };
                let mut m = mono.clone();
                if e == 1 {
                    m.remove(pos);
                } else {
                    m[pos].1 -= 1;
                }
                if let Some(x) = extra {
                    mono_mul_atom(&mut m, x, 1);
                }
                out.add_reduced(m, k * k2);
            }
        }
        out
    }

    /// `d/dt p = Σᵢ ∂p/∂qᵢ q̇ᵢ` (p a function of q only; the rates' own derivatives are not
    /// taken).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let mut symbols = Symbols::new(2, &[]);
    /// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// let q2 = Poly::atom(Atom::Coordinate(1));
    /// // d/dt (q2 c1) = −q2 s1 q̇1 + c1 q̇2
    /// let expected = q2.mul(&s1).mul(&Poly::atom(Atom::Rate(0))).scale(-1.0)
    ///     .add(&c1.mul(&Poly::atom(Atom::Rate(1))));
    /// assert_eq!(symbols.time_derivative(&q2.mul(&c1)), expected);
    /// ```
    pub fn time_derivative(&self, p: &Poly) -> Poly {
        let mut out = Poly::zero();
        for i in 0..self.nq {
            let d = self.derivative(p, i);
            if !d.is_zero() {
                out = out.add(&d.mul(&Poly::atom(Atom::Rate(i))));
            }
        }
        out
    }

    /// The value `Σ k Π aᵢ^eᵢ` of a polynomial at a point.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Point, Poly, Symbols};
    /// let mut symbols = Symbols::new(2, &[("m2".to_string(), 2.0)]);
    /// let (_, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
    /// // m2 q2² c1 + q̇2
    /// let p = Poly::atom(Atom::Parameter(0)).mul(&Poly::atom(Atom::Coordinate(1)).pow(2)).mul(&c1)
    ///     .add(&Poly::atom(Atom::Rate(1)));
    /// let point = Point { q: vec![0.0, 3.0], v: vec![0.0, 0.5], parameters: vec![2.0] };
    /// assert_eq!(symbols.eval(&p, &point), 2.0 * 9.0 + 0.5);
    /// ```
    pub fn eval(&self, p: &Poly, point: &Point) -> f64 {
        let mut cache: HashMap<AtomId, f64> = HashMap::new();
        let mut sum = 0.0;
        for (mono, &k) in &p.terms {
            let mut t = k;
            for &(id, e) in mono {
                let x = *cache
                    .entry(id)
                    .or_insert_with(|| self.atom_value(Atom::of(id), point));
                t *= x.powi(e);
            }
            sum += t;
        }
        sum
    }
}

/// A point at which to evaluate: coordinates, rates, parameter values.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Point, Poly, Symbols};
/// let symbols = Symbols::new(1, &[("k".to_string(), 0.8)]);
/// let point = Point { q: vec![1.5], v: vec![0.0], parameters: vec![0.8] };
/// let h = Poly::atom(Atom::Coordinate(0)).sub(&Poly::atom(Atom::Parameter(0))); // q1 − k
/// assert!((symbols.eval(&h, &point) - 0.7).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct Point {
    /// q.
    pub q: Vec<f64>,
    /// q̇.
    pub v: Vec<f64>,
    /// One value per parameter.
    pub parameters: Vec<f64>,
}

/// Model constants within 1e-14 of 0 or ±1 are taken as exact (a URDF's `rpy = 1.5707963…`
/// gives cos = 6e-17, which is rounding, not geometry).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::snap;
/// assert_eq!(snap(std::f64::consts::FRAC_PI_2.cos()), 0.0);
/// assert_eq!(snap(-1.0 + 1e-16), -1.0);
/// assert_eq!(snap(0.5), 0.5);
/// assert_eq!(snap(1e-10), 1e-10); // only rounding-sized residues
/// ```
pub fn snap(x: f64) -> f64 {
    if x.abs() < 1e-14 {
        0.0
    } else if (x - 1.0).abs() < 1e-14 {
        1.0
    } else if (x + 1.0).abs() < 1e-14 {
        -1.0
    } else {
        x
    }
}

/// A monomial: (atom, exponent) sorted by atom, no zero exponent.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Mono, Poly};
/// // q1² q̇2 (ids 0 and 5)
/// let m: Mono = vec![(Atom::Coordinate(0).id(), 2), (Atom::Rate(1).id(), 1)];
/// let p = Poly::monomial(m.clone(), 3.0);
/// assert_eq!(p.terms.get(&m), Some(&3.0));
/// ```
pub type Mono = Vec<(AtomId, i32)>;

/// `m · atom^e` in place (keeps the monomial sorted, drops a zero exponent).
pub(crate) fn mono_mul_atom(m: &mut Mono, id: AtomId, e: i32) {
    match m.binary_search_by_key(&id, |t| t.0) {
        Ok(pos) => {
            m[pos].1 += e;
            if m[pos].1 == 0 {
                m.remove(pos);
            }
        }
        Err(pos) => m.insert(pos, (id, e)),
    }
}

fn mono_mul(a: &Mono, b: &Mono) -> Mono {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].0.cmp(&b[j].0) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                let e = a[i].1 + b[j].1;
                if e != 0 {
                    out.push((a[i].0, e));
                }
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

/// A polynomial in canonical form (see the module docs): `Σ k · Π aᵢ^eᵢ` with like terms
/// collected and no `sinᵉ φ` with `e ≥ 2` (reduced through `sin² = 1 − cos²`), so equal
/// functions have equal `Poly`s.
///
/// Build one from constants and atoms with [`Poly::add`], [`Poly::mul`], …, or from text with
/// [`super::convert::to_poly`]; `sin` / `cos` of an angle come from [`Symbols::sin_cos`].
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// let mut symbols = Symbols::new(2, &[]);
/// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// let q2 = Poly::atom(Atom::Coordinate(1));
/// // (q2 s1)² + (q2 c1)² = q2²
/// let r2 = q2.mul(&s1).pow(2).add(&q2.mul(&c1).pow(2));
/// assert_eq!(r2, q2.pow(2));
/// assert_eq!(r2.len(), 1);
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Poly {
    /// Monomial → coefficient; no zero coefficient.
    pub terms: BTreeMap<Mono, f64>,
}

impl Poly {
    /// The zero polynomial (no terms).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Poly;
    /// assert!(Poly::zero().is_zero());
    /// assert_eq!(Poly::zero().as_constant(), Some(0.0));
    /// ```
    pub fn zero() -> Self {
        Poly::default()
    }

    /// A constant (`constant(0.0)` is the zero polynomial).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Poly;
    /// assert_eq!(Poly::constant(2.5).as_constant(), Some(2.5));
    /// assert_eq!(Poly::constant(0.0), Poly::zero());
    /// ```
    pub fn constant(k: f64) -> Self {
        let mut p = Poly::zero();
        if k != 0.0 {
            p.terms.insert(Vec::new(), k);
        }
        p
    }

    /// One atom, with coefficient 1.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let q1 = Poly::atom(Atom::Coordinate(0));
    /// assert_eq!(q1.terms.get(&vec![(Atom::Coordinate(0).id(), 1)]), Some(&1.0));
    /// assert_eq!(q1.as_constant(), None);
    /// ```
    pub fn atom(a: Atom) -> Self {
        let mut p = Poly::zero();
        p.terms.insert(vec![(a.id(), 1)], 1.0);
        p
    }

    /// A monomial with a coefficient, reduced (`k s²` becomes `k − k c²`); `mono` must be
    /// sorted by atom.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let s1_sq = Poly::monomial(vec![(Atom::Sin(0).id(), 2)], 1.0);
    /// let c1 = Poly::atom(Atom::Cos(0));
    /// assert_eq!(s1_sq, Poly::constant(1.0).sub(&c1.mul(&c1)));
    /// ```
    pub fn monomial(mono: Mono, k: f64) -> Self {
        let mut p = Poly::zero();
        p.add_reduced(mono, k);
        p
    }

    /// Whether this is the zero polynomial (decides `p = 0` as a function: the form is
    /// canonical).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let (s, c) = (Poly::atom(Atom::Sin(0)), Poly::atom(Atom::Cos(0)));
    /// assert!(s.mul(&s).add(&c.mul(&c)).sub(&Poly::constant(1.0)).is_zero());
    /// assert!(!s.is_zero());
    /// ```
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value when constant, else `None`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let q1 = Poly::atom(Atom::Coordinate(0));
    /// assert_eq!(q1.sub(&q1).add(&Poly::constant(3.0)).as_constant(), Some(3.0));
    /// assert_eq!(q1.as_constant(), None);
    /// ```
    pub fn as_constant(&self) -> Option<f64> {
        match self.terms.len() {
            0 => Some(0.0),
            1 => self.terms.get(&Vec::new()).copied(),
            _ => None,
        }
    }

    /// Number of terms.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let q1 = Poly::atom(Atom::Coordinate(0));
    /// assert_eq!(q1.add(&Poly::constant(1.0)).pow(2).len(), 3); // q1² + 2 q1 + 1
    /// ```
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are no terms (same as [`Poly::is_zero`]).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Poly;
    /// assert!(Poly::zero().is_empty() && !Poly::constant(1.0).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Adds `k·mono` without reduction (the monomial must already be reduced).
    ///
    /// A sum that cancels to within `1e-12 · max(|old|, |k|)` removes the term (a rounding
    /// residue is not kept).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let q1 = vec![(Atom::Coordinate(0).id(), 1)];
    /// let mut p = Poly::zero();
    /// p.add_term(q1.clone(), 0.1 + 0.2);
    /// p.add_term(q1.clone(), 0.5);
    /// assert!((p.terms[&q1] - 0.8).abs() < 1e-15);
    /// p.add_term(q1, -0.8); // 0.1 + 0.2 + 0.5 − 0.8 is 1e-16, not a term
    /// assert!(p.is_zero());
    /// ```
    pub fn add_term(&mut self, mono: Mono, k: f64) {
        if k == 0.0 {
            return;
        }
        match self.terms.get_mut(&mono) {
            Some(old) => {
                let sum = *old + k;
                if sum.abs() <= 1e-12 * old.abs().max(k.abs()) {
                    self.terms.remove(&mono);
                } else {
                    *old = sum;
                }
            }
            None => {
                self.terms.insert(mono, k);
            }
        }
    }

    /// Adds `k·mono`, reducing every `sin^e` with e ≥ 2 through `sin² = 1 − cos²`:
    /// `k r sinᵉ = k r sinᵉ⁻² − k r sinᵉ⁻² cos²`, recursively.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let (s, c) = (Poly::atom(Atom::Sin(0)), Poly::atom(Atom::Cos(0)));
    /// let mut p = Poly::zero();
    /// p.add_reduced(vec![(Atom::Sin(0).id(), 3)], 2.0); // 2 s³ = 2 s − 2 s c²
    /// assert_eq!(p, s.scale(2.0).sub(&s.mul(&c).mul(&c).scale(2.0)));
    /// ```
    pub fn add_reduced(&mut self, mono: Mono, k: f64) {
        let high_sin = mono
            .iter()
            .position(|&(id, e)| e >= 2 && id & 3 == 3 && is_sin(id));
        match high_sin {
            None => self.add_term(mono, k),
            Some(pos) => {
                let id = mono[pos].0;
                let mut lower = mono;
                lower[pos].1 -= 2;
                if lower[pos].1 == 0 {
                    lower.remove(pos);
                }
                let mut with_cos = lower.clone();
                mono_mul_atom(&mut with_cos, trig_partner(id), 2);
                self.add_reduced(lower, k);
                self.add_reduced(with_cos, -k);
            }
        }
    }

    /// `self + other`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let q1 = Poly::atom(Atom::Coordinate(0));
    /// assert_eq!(q1.add(&q1), q1.scale(2.0));
    /// assert!(q1.add(&q1.scale(-1.0)).is_zero());
    /// ```
    pub fn add(&self, other: &Poly) -> Poly {
        let mut out = self.clone();
        for (m, &k) in &other.terms {
            out.add_term(m.clone(), k);
        }
        out
    }

    /// `self − other`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let (q1, one) = (Poly::atom(Atom::Coordinate(0)), Poly::constant(1.0));
    /// assert_eq!(q1.add(&one).sub(&one), q1);
    /// ```
    pub fn sub(&self, other: &Poly) -> Poly {
        let mut out = self.clone();
        for (m, &k) in &other.terms {
            out.add_term(m.clone(), -k);
        }
        out
    }

    /// `k·self` (`k = 0` gives the zero polynomial).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let q1 = Poly::atom(Atom::Coordinate(0));
    /// assert_eq!(q1.scale(-2.0).terms[&vec![(0, 1)]], -2.0);
    /// assert!(q1.scale(0.0).is_zero());
    /// ```
    pub fn scale(&self, k: f64) -> Poly {
        if k == 0.0 {
            return Poly::zero();
        }
        Poly {
            terms: self
                .terms
                .iter()
                .map(|(m, &c)| (m.clone(), c * k))
                .collect(),
        }
    }

    /// `self·other`, every product of monomials reduced (`s·s` becomes `1 − c²`).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let (s, c) = (Poly::atom(Atom::Sin(0)), Poly::atom(Atom::Cos(0)));
    /// assert_eq!(s.mul(&s).add(&c.mul(&c)), Poly::constant(1.0));
    /// // (1 + s)(1 − s) = 1 − s² = c²
    /// let one = Poly::constant(1.0);
    /// assert_eq!(one.add(&s).mul(&one.sub(&s)), c.mul(&c));
    /// ```
    pub fn mul(&self, other: &Poly) -> Poly {
        let mut out = Poly::zero();
        for (ma, &ka) in &self.terms {
            for (mb, &kb) in &other.terms {
                out.add_reduced(mono_mul(ma, mb), ka * kb);
            }
        }
        out
    }

    /// `self·other`, within the budget of `symbols`: refused before multiplying when
    /// `len(self)·len(other) > 50 · max_terms`, and after when the product is over
    /// `max_terms` or the time is spent.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] naming `what`, when over the budget.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
    /// let mut symbols = Symbols::new(2, &[]);
    /// let x = Poly::atom(Atom::Coordinate(0)).add(&Poly::atom(Atom::Coordinate(1))); // q1 + q2
    /// assert_eq!(x.mul_checked(&x, &symbols, "x²").unwrap().len(), 3);
    /// symbols.max_terms = 2;
    /// assert!(x.mul_checked(&x, &symbols, "x²").is_err()); // q1² + 2 q1 q2 + q2² has 3 terms
    /// ```
    pub fn mul_checked(&self, other: &Poly, symbols: &Symbols, what: &str) -> Result<Poly> {
        if self.len().saturating_mul(other.len()) > 50 * symbols.max_terms {
            return Err(Error::OutOfRange {
                what: "derive".into(),
                message: format!(
                    "stopped while computing {what}: a product of {} by {} terms is over the size budget (raise --max-terms, or ask for less with --what)",
                    self.len(),
                    other.len()
                ),
            });
        }
        let p = self.mul(other);
        symbols.check_size(&p, what)?;
        Ok(p)
    }

    /// `selfⁿ` by repeated multiplication (`self⁰ = 1`).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let x = Poly::atom(Atom::Coordinate(0)).sub(&Poly::constant(1.0)); // q1 − 1
    /// let cube = x.pow(3); // q1³ − 3 q1² + 3 q1 − 1
    /// assert_eq!(cube.terms[&vec![(0, 2)]], -3.0);
    /// assert_eq!(x.pow(0), Poly::constant(1.0));
    /// ```
    pub fn pow(&self, n: u32) -> Poly {
        let mut out = Poly::constant(1.0);
        for _ in 0..n {
            out = out.mul(self);
        }
        out
    }

    /// The largest absolute coefficient (0 for the zero polynomial).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::{Atom, Poly};
    /// let p = Poly::atom(Atom::Coordinate(0)).scale(-4.0).add(&Poly::constant(3.0));
    /// assert_eq!(p.max_coefficient(), 4.0);
    /// assert_eq!(Poly::zero().max_coefficient(), 0.0);
    /// ```
    pub fn max_coefficient(&self) -> f64 {
        self.terms.values().fold(0.0, |m, k| m.max(k.abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(q: &[f64]) -> Point {
        Point {
            q: q.to_vec(),
            v: vec![0.0; q.len()],
            parameters: vec![],
        }
    }

    #[test]
    fn pythagoras_is_the_zero_polynomial() {
        let mut s = Symbols::new(2, &[]);
        let (s1, c1) = s.sin_cos(&[(0, 1.0)], 0.0);
        let one = s1.mul(&s1).add(&c1.mul(&c1));
        assert_eq!(one, Poly::constant(1.0));
    }

    #[test]
    fn angle_differences_expand_and_evaluate() {
        let mut s = Symbols::new(2, &[]);
        let (sd, cd) = s.sin_cos(&[(0, -1.0), (2, 1.0)], 0.3);
        let p = point(&[0.4, 1.1]);
        assert!((s.eval(&sd, &p) - (1.1f64 - 0.4 + 0.3).sin()).abs() < 1e-15);
        assert!((s.eval(&cd, &p) - (1.1f64 - 0.4 + 0.3).cos()).abs() < 1e-15);
        let d = s.derivative(&sd, 0);
        assert!((s.eval(&d, &p) + (1.1f64 - 0.4 + 0.3).cos()).abs() < 1e-15);
    }
}
