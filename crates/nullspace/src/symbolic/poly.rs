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

use crate::{Error, Result};
use std::collections::{BTreeMap, HashMap};
use std::time::Instant;

/// Index of an atom: the low two bits are its kind (0 coordinate, 1 rate, 2 parameter,
/// 3 trigonometric), the rest its index; a trigonometric index is `2·form + (0 sin | 1 cos)`.
pub type AtomId = u32;

/// A variable of an angle: a coordinate (even) or a parameter (odd), `2·index + kind`.
pub type AngleVar = u32;

/// A linear form `Σ aⱼ xⱼ` over angle variables, sorted by variable, no zero coefficient.
pub type Form = Vec<(AngleVar, f64)>;

/// What an atom stands for.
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
    /// The atom's id.
    pub fn id(self) -> AtomId {
        match self {
            Atom::Coordinate(i) => (i as u32) << 2,
            Atom::Rate(i) => ((i as u32) << 2) | 1,
            Atom::Parameter(i) => ((i as u32) << 2) | 2,
            Atom::Sin(f) => ((2 * f as u32) << 2) | 3,
            Atom::Cos(f) => (((2 * f + 1) as u32) << 2) | 3,
        }
    }

    /// The atom of an id.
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

/// The id of the cosine paired with a sine (and vice versa).
pub fn trig_partner(id: AtomId) -> AtomId {
    id ^ (1 << 2)
}

/// Whether an id is a sine.
pub fn is_sin(id: AtomId) -> bool {
    matches!(Atom::of(id), Atom::Sin(_))
}

/// The names and forms behind the atoms, and the limits of a derivation.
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

/// The largest number of terms an expression may have by default.
pub const DEFAULT_MAX_TERMS: usize = 20_000;

impl Symbols {
    /// Symbols for `nq` coordinates and the given parameters (name, value).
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

    /// The index of a parameter.
    pub fn parameter(&self, name: &str) -> Option<usize> {
        self.parameter_names.iter().position(|n| n == name)
    }

    /// The form with this index.
    pub fn form(&self, index: usize) -> &Form {
        &self.forms[index]
    }

    /// Interns a form; returns its index and the sign it was normalized by (the coefficient
    /// of the last variable is made positive, so that differences read `q2 − q1` as in the
    /// exam: `sin(−φ) = −sin φ`, `cos(−φ) = cos φ`).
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

    /// Errors when the time budget is spent.
    pub fn check_time(&self, what: &str) -> Result<()> {
        if let Some(d) = self.deadline
            && Instant::now() > d
        {
            return Err(Error::InvalidArgument {
                what: "derive".into(),
                message: format!(
                    "stopped while computing {what}: the time budget is spent (raise --budget, or ask for less with --what)"
                ),
            });
        }
        Ok(())
    }

    /// Errors when an expression is over the size budget.
    pub fn check_size(&self, p: &Poly, what: &str) -> Result<()> {
        if p.terms.len() > self.max_terms {
            return Err(Error::InvalidArgument {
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
    pub fn atom_value(&self, atom: Atom, point: &Point) -> f64 {
        match atom {
            Atom::Coordinate(i) => point.q[i],
            Atom::Rate(i) => point.v[i],
            Atom::Parameter(i) => point.parameters[i],
            Atom::Sin(f) => self.form_value(f, point).sin(),
            Atom::Cos(f) => self.form_value(f, point).cos(),
        }
    }

    /// The value of a form at a point.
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

    /// `∂p/∂qᵢ`.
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

    /// `d/dt p = Σᵢ ∂p/∂qᵢ q̇ᵢ`.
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

    /// The value of a polynomial at a point.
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
pub type Mono = Vec<(AtomId, i32)>;

fn mono_mul_atom(m: &mut Mono, id: AtomId, e: i32) {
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

/// A polynomial in canonical form (see the module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Poly {
    /// Monomial → coefficient; no zero coefficient.
    pub terms: BTreeMap<Mono, f64>,
}

impl Poly {
    /// 0.
    pub fn zero() -> Self {
        Poly::default()
    }

    /// A constant.
    pub fn constant(k: f64) -> Self {
        let mut p = Poly::zero();
        if k != 0.0 {
            p.terms.insert(Vec::new(), k);
        }
        p
    }

    /// One atom.
    pub fn atom(a: Atom) -> Self {
        let mut p = Poly::zero();
        p.terms.insert(vec![(a.id(), 1)], 1.0);
        p
    }

    /// A monomial with a coefficient (reduced).
    pub fn monomial(mono: Mono, k: f64) -> Self {
        let mut p = Poly::zero();
        p.add_reduced(mono, k);
        p
    }

    /// Whether this is the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value when constant.
    pub fn as_constant(&self) -> Option<f64> {
        match self.terms.len() {
            0 => Some(0.0),
            1 => self.terms.get(&Vec::new()).copied(),
            _ => None,
        }
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Whether there are no terms (same as [`Poly::is_zero`]).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Adds `k·mono` without reduction (the monomial must already be reduced).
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

    /// Adds `k·mono`, reducing every `sin^e` with e ≥ 2 through `sin² = 1 − cos²`.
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
    pub fn add(&self, other: &Poly) -> Poly {
        let mut out = self.clone();
        for (m, &k) in &other.terms {
            out.add_term(m.clone(), k);
        }
        out
    }

    /// `self − other`.
    pub fn sub(&self, other: &Poly) -> Poly {
        let mut out = self.clone();
        for (m, &k) in &other.terms {
            out.add_term(m.clone(), -k);
        }
        out
    }

    /// `k·self`.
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

    /// `self·other`.
    pub fn mul(&self, other: &Poly) -> Poly {
        let mut out = Poly::zero();
        for (ma, &ka) in &self.terms {
            for (mb, &kb) in &other.terms {
                out.add_reduced(mono_mul(ma, mb), ka * kb);
            }
        }
        out
    }

    /// `self·other`, within the budget of `symbols`.
    pub fn mul_checked(&self, other: &Poly, symbols: &Symbols, what: &str) -> Result<Poly> {
        if self.len().saturating_mul(other.len()) > 50 * symbols.max_terms {
            return Err(Error::InvalidArgument {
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

    /// `self^n`.
    pub fn pow(&self, n: u32) -> Poly {
        let mut out = Poly::constant(1.0);
        for _ in 0..n {
            out = out.mul(self);
        }
        out
    }

    /// The largest absolute coefficient.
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
