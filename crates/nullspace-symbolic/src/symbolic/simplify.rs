//! From the canonical polynomial to a form a person reads.
//!
//! Three rewrites, applied in this order to a canonical [`Poly`]:
//!
//! 1. **Angle sums and differences** (contraction): a pair of terms
//!    `k·r·cos a cos b ∓ k·r·sin a sin b` becomes `k·r·cos(a ± b)`, and
//!    `k·r·sin a cos b ± k·r·cos a sin b` becomes `k·r·sin(a ± b)`, repeated until no pair is
//!    left, so `c1 c2 c3 − s1 s2 c3 − s1 c2 s3 − c1 s2 s3` reads `c123`. Then
//!    `k·r − k·r·cos² a` becomes `k·r·sin² a` (Pythagoras, backwards).
//! 2. **Common factors**: the numeric content and the monomial common to every term are
//!    taken out, then the factor shared by the most terms is collected (`x·Q + R`),
//!    recursively — a greedy multivariate Horner scheme.
//! 3. **Perfect squares**: a sum that is the square of a polynomial (its root taken term by
//!    term in graded lexicographic order, then checked) becomes `k R²`: the exam's
//!    `m2 (q2 − d)²`, or `(m1 + m2 + m3)²`.
//!
//! The result is a [`Tree`]. Its value is the polynomial's: every rewrite is an identity,
//! and the only terms dropped are those below 1e-15 of the largest coefficient (rounding
//! residues, such as products of a URDF's `cos(1.5707963)`). Where simplification stops: no polynomial GCD between a numerator and a
//! denominator (only common monomials cancel), no double-angle formulas, and the greedy
//! collection is not an optimal factorization — long expressions of 6-DoF arms come out as
//! nested sums that evaluate correctly but are not minimal.
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::poly::{Atom, Poly, Symbols};
//! use nullspace::symbolic::render::{Style, render};
//! use nullspace::symbolic::simplify::simplify;
//! let mut symbols = Symbols::new(3, &[]);
//! let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
//! let (s2, c2) = symbols.sin_cos(&[(2, 1.0)], 0.0);
//! let (s3, c3) = symbols.sin_cos(&[(4, 1.0)], 0.0);
//! // c1 c2 c3 − s1 s2 c3 − s1 c2 s3 − c1 s2 s3 = cos(q1 + q2 + q3)
//! let p = c1.mul(&c2).mul(&c3).sub(&s1.mul(&s2).mul(&c3))
//!     .sub(&s1.mul(&c2).mul(&s3)).sub(&c1.mul(&s2).mul(&s3));
//! assert_eq!(render(&simplify(&p, &mut symbols), &symbols, Style::Text), "c123");
//! ```

use super::poly::{Atom, AtomId, Mono, Poly, Symbols, is_sin, mono_mul_atom, trig_partner};
use std::collections::BTreeMap;

/// An expression for display and code generation: the output of [`simplify`], printed by
/// [`super::render::render`], evaluated by [`eval_tree`]. Unlike a [`Poly`] it is not
/// canonical: it keeps the shape chosen for reading (`m2 (q2 − d)²`).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// use nullspace::symbolic::simplify::{Tree, simplify};
/// let mut symbols = Symbols::new(2, &[("m2".to_string(), 2.0), ("d".to_string(), 0.25)]);
/// let (m2, d) = (Poly::atom(Atom::Parameter(0)), Poly::atom(Atom::Parameter(1)));
/// let q2 = Poly::atom(Atom::Coordinate(1));
/// // m2 q2² − 2 m2 d q2 + m2 d² reads m2 (q2 − d)²: a product of an atom and a squared sum
/// let t = simplify(&m2.mul(&q2.sub(&d).pow(2)), &mut symbols);
/// let Tree::Product(factors) = &t else { panic!("{t:?}") };
/// assert_eq!(factors[0], Tree::Atom(Atom::Parameter(0).id(), 1));
/// assert!(matches!(&factors[1], Tree::Power(base, 2) if matches!(**base, Tree::Sum(_))));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Tree {
    /// A number.
    Number(f64),
    /// An atom to an integer power.
    Atom(AtomId, i32),
    /// A product; a numeric coefficient, when present, comes first.
    Product(Vec<Tree>),
    /// A sum.
    Sum(Vec<Tree>),
    /// A sum to an integer power.
    Power(Box<Tree>, i32),
    /// A quotient.
    Quotient(Box<Tree>, Box<Tree>),
}

/// Whether an atom depends on the coordinates or the rates.
fn is_state(id: AtomId) -> bool {
    id & 3 != 2
}

/// Contracts angle sums and differences and applies `1 − cos² = sin²` (see the module docs).
/// Polynomials over `limit` terms are returned unchanged (the pairing is quadratic).
///
/// The result has the same value but is no longer canonical (it may hold `sin²`); new
/// angle sums are interned in `symbols`.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// use nullspace::symbolic::simplify::contract;
/// let mut symbols = Symbols::new(2, &[]);
/// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// let (s2, c2) = symbols.sin_cos(&[(2, 1.0)], 0.0);
/// // c1 c2 − s1 s2 = cos(q1 + q2): one term, the cosine of a new form
/// let p = c1.mul(&c2).sub(&s1.mul(&s2));
/// let c = contract(&p, &mut symbols, 100);
/// let (mono, k) = c.terms.iter().next().unwrap();
/// assert_eq!((c.len(), mono.len(), *k), (1, 1, 1.0));
/// let Atom::Cos(f) = Atom::of(mono[0].0) else { panic!("{c:?}") };
/// assert_eq!(symbols.form(f), &vec![(0, 1.0), (2, 1.0)]);
/// // 1 − c1² (the canonical s1²) reads s1² again
/// let s1_sq = contract(&s1.mul(&s1), &mut symbols, 100);
/// assert_eq!(s1_sq.terms.keys().collect::<Vec<_>>(), vec![&vec![(Atom::Sin(0).id(), 2)]]);
/// // over the limit, nothing is done
/// assert_eq!(contract(&p, &mut symbols, 1), p);
/// ```
pub fn contract(p: &Poly, symbols: &mut Symbols, limit: usize) -> Poly {
    let mut p = p.clone();
    if p.len() > limit {
        return p;
    }
    // each pass applies every rewrite it finds on distinct terms; new terms may pair in the
    // next pass
    loop {
        let rewrites = contraction_pass(&p, symbols);
        if rewrites.is_empty() {
            break;
        }
        for (remove, add) in rewrites {
            for m in remove {
                p.terms.remove(&m);
            }
            for (m, k) in add {
                p.add_term(m, k);
            }
        }
        if symbols.check_time("the simplification").is_err() {
            // out of time: the caller's next budget check reports it
            break;
        }
    }
    p
}

type Rewrite = (Vec<Mono>, Vec<(Mono, f64)>);

fn contraction_pass(p: &Poly, symbols: &mut Symbols) -> Vec<Rewrite> {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
    let mut used: std::collections::HashSet<&Mono> = std::collections::HashSet::new();
    let mut rewrites = Vec::new();
    'monos: for (mono, &k1) in &p.terms {
        if used.contains(mono) {
            continue;
        }
        let trig: Vec<usize> = (0..mono.len())
            .filter(|&i| mono[i].0 & 3 == 3 && mono[i].1 == 1)
            .collect();
        for &ia in &trig {
            for &ib in &trig {
                if ia == ib {
                    continue;
                }
                let (a, b) = (mono[ia].0, mono[ib].0);
                let (sa, sb) = (is_sin(a), is_sin(b));
                // handle (cos a, cos b) with a before b, and (sin a, cos b) in any order
                if sb || (!sa && ia > ib) {
                    continue;
                }
                let mut partner: Mono = mono.clone();
                partner[ia].0 = trig_partner(a);
                partner[ib].0 = trig_partner(b);
                partner.sort_by_key(|t| t.0);
                if &partner == mono {
                    // sin a cos a: a double angle, left as it is
                    continue;
                }
                let Some((partner_key, &k2)) = p.terms.get_key_value(&partner) else {
                    continue;
                };
                if used.contains(partner_key) {
                    continue;
                }
                let plus = close(k2, -k1);
                let minus = close(k2, k1);
                if !plus && !minus {
                    continue;
                }
                let fa = (a >> 2) as usize / 2;
                let fb = (b >> 2) as usize / 2;
                // cos a cos b − sin a sin b = cos(a + b); + gives cos(a − b)
                // sin a cos b + cos a sin b = sin(a + b); − gives sin(a − b)
                let sum = if sa { minus } else { plus };
                let form = combine(symbols.form(fa), symbols.form(fb), sum);
                let mut rest: Mono = mono.clone();
                rest.retain(|t| t.0 != a && t.0 != b);
                let mut add = Vec::new();
                if form.is_empty() {
                    // sin 0 = 0, cos 0 = 1
                    if !sa {
                        add.push((rest, k1));
                    }
                } else {
                    let (f, sign) = symbols.intern(form);
                    let (atom, k) = if sa {
                        (Atom::Sin(f), k1 * sign)
                    } else {
                        (Atom::Cos(f), k1)
                    };
                    let mut m = rest;
                    mono_mul_atom(&mut m, atom.id(), 1);
                    add.push((m, k));
                }
                used.insert(mono);
                used.insert(partner_key);
                rewrites.push((vec![mono.clone(), partner], add));
                continue 'monos;
            }
        }
        // k·r·c² − k·r = −k·r·s²
        for (i, &(id, e)) in mono.iter().enumerate() {
            if id & 3 == 3 && !is_sin(id) && e >= 2 {
                let mut rest = mono.clone();
                rest[i].1 -= 2;
                if rest[i].1 == 0 {
                    rest.remove(i);
                }
                if let Some((rest_key, &k0)) = p.terms.get_key_value(&rest)
                    && close(k0, -k1)
                    && !used.contains(rest_key)
                {
                    let mut m = rest.clone();
                    mono_mul_atom(&mut m, trig_partner(id), 2);
                    used.insert(mono);
                    used.insert(rest_key);
                    rewrites.push((vec![mono.clone(), rest], vec![(m, k0)]));
                    continue 'monos;
                }
            }
        }
    }
    rewrites
}

fn combine(a: &[(u32, f64)], b: &[(u32, f64)], sum: bool) -> Vec<(u32, f64)> {
    let mut out: BTreeMap<u32, f64> = a.iter().copied().collect();
    for &(v, x) in b {
        *out.entry(v).or_insert(0.0) += if sum { x } else { -x };
    }
    out.into_iter().filter(|t| t.1.abs() > 1e-15).collect()
}

/// The display order of atoms in a product: parameters, coordinates, rates, then sines and
/// cosines.
fn atom_order(id: AtomId) -> (u32, u32) {
    let kind = match id & 3 {
        2 => 0,
        0 => 1,
        1 => 2,
        _ => 3,
    };
    (kind, id >> 2)
}

fn mono_tree(mono: &Mono, k: f64) -> Tree {
    let mut atoms: Vec<(AtomId, i32)> = mono.clone();
    atoms.sort_by_key(|t| atom_order(t.0));
    let mut factors: Vec<Tree> = Vec::new();
    if atoms.is_empty() || k != 1.0 {
        factors.push(Tree::Number(k));
    }
    factors.extend(atoms.into_iter().map(|(id, e)| Tree::Atom(id, e)));
    if factors.len() == 1 {
        factors.pop().unwrap_or(Tree::Number(k))
    } else {
        Tree::Product(factors)
    }
}

/// How a sum's terms are ordered.
type TermKey = (bool, i32, Vec<(u32, u32)>);

/// The sort key of a sum's term: positive terms first, then by ascending degree in the
/// state, then by atoms.
fn term_key(p: &Poly) -> TermKey {
    let negative = p.terms.values().all(|&k| k < 0.0);
    let degree = p
        .terms
        .keys()
        .map(|m| m.iter().filter(|t| is_state(t.0)).map(|t| t.1).sum::<i32>())
        .min()
        .unwrap_or(0);
    let first = p
        .terms
        .keys()
        .next()
        .map(|m| m.iter().map(|t| atom_order(t.0)).collect())
        .unwrap_or_default();
    (negative, degree, first)
}

fn integer_gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a.abs()
    } else {
        integer_gcd(b, a % b)
    }
}

/// A small rational p/q (q ≤ 60) equal to k to rounding.
///
/// ```
/// use nullspace::symbolic::simplify::small_fraction;
/// assert_eq!(small_fraction(1.0 / 12.0), Some((1, 12)));
/// assert_eq!(small_fraction(-0.75), Some((-3, 4)));
/// assert_eq!(small_fraction(0.010164), None); // a measured value, not a fraction
/// ```
pub fn small_fraction(k: f64) -> Option<(i64, i64)> {
    (1..=60).find_map(|q| {
        let p = (k * q as f64).round();
        (p != 0.0 && (k * q as f64 - p).abs() < 1e-12 * p.abs() && p.abs() < 1e9)
            .then_some((p as i64, q))
    })
}

/// The numeric content: −1 when every coefficient is negative, times the GCD of integer
/// coefficients, or, when no coefficient is an integer, their common rational factor
/// (`s3/2 + s23/2` is `(s3 + s23)/2`).
fn content(p: &Poly) -> f64 {
    let sign = if p.terms.values().all(|&k| k < 0.0) {
        -1.0
    } else {
        1.0
    };
    let fractions: Option<Vec<(i64, i64)>> =
        p.terms.values().map(|&k| small_fraction(k.abs())).collect();
    let Some(fractions) = fractions else {
        return sign;
    };
    if fractions.iter().all(|f| f.1 == 1) {
        let g = fractions.iter().fold(0, |g, f| integer_gcd(g, f.0));
        return if g > 1 { sign * g as f64 } else { sign };
    }
    if fractions.iter().any(|f| f.1 == 1) {
        return sign;
    }
    let lcm = fractions
        .iter()
        .fold(1i64, |l, f| l / integer_gcd(l, f.1) * f.1);
    if lcm > 12 {
        // (56 + 54 c2 + …)/60 reads worse than 14/15 + 9 c2/10 + …
        return sign;
    }
    let g = fractions
        .iter()
        .fold(0, |g, f| integer_gcd(g, f.0 * (lcm / f.1)));
    sign * g as f64 / lcm as f64
}

/// The monomial common to every term (positive exponents only).
fn common_monomial(p: &Poly) -> Mono {
    let mut it = p.terms.keys();
    let Some(first) = it.next() else {
        return Vec::new();
    };
    let mut g: Mono = first.iter().filter(|t| t.1 > 0).copied().collect();
    for m in it {
        g.retain_mut(|t| match m.binary_search_by_key(&t.0, |u| u.0) {
            Ok(pos) if m[pos].1 > 0 => {
                t.1 = t.1.min(m[pos].1);
                true
            }
            _ => false,
        });
    }
    g
}

fn divide_mono(m: &Mono, d: &Mono) -> Mono {
    let mut out = m.clone();
    for &(id, e) in d {
        mono_mul_atom(&mut out, id, -e);
    }
    out
}

fn push_product(factors: &mut Vec<Tree>, t: Tree) {
    match t {
        Tree::Product(inner) => {
            for f in inner {
                push_product(factors, f);
            }
        }
        Tree::Number(k) => match factors.first_mut() {
            Some(Tree::Number(c)) => *c *= k,
            _ => factors.insert(0, Tree::Number(k)),
        },
        other => factors.push(other),
    }
}

fn product(parts: Vec<Tree>) -> Tree {
    let mut factors = Vec::new();
    for p in parts {
        push_product(&mut factors, p);
    }
    if let Some(Tree::Number(k)) = factors.first()
        && *k == 1.0
        && factors.len() > 1
    {
        factors.remove(0);
    }
    // the order: number, atoms, then sums and powers
    let number = match factors.first() {
        Some(Tree::Number(_)) => Some(factors.remove(0)),
        _ => None,
    };
    let (mut atoms, others): (Vec<Tree>, Vec<Tree>) = factors
        .into_iter()
        .partition(|f| matches!(f, Tree::Atom(..)));
    atoms.sort_by_key(|f| match f {
        Tree::Atom(id, _) => atom_order(*id),
        _ => (9, 0),
    });
    let mut out: Vec<Tree> = number.into_iter().collect();
    out.extend(atoms);
    out.extend(others);
    if out.len() == 1 {
        out.pop().unwrap_or(Tree::Number(1.0))
    } else {
        Tree::Product(out)
    }
}

/// A readable tree of a polynomial (already contracted): common factors, collection, squares.
///
/// `p = k · m · rest` with `k` the numeric content and `m` the common monomial; otherwise a
/// square of a polynomial becomes `k R²`; otherwise the atom `x` in the most terms is
/// collected, `p = xᵉ Q + R`, and `Q` and `R` are factored in turn. Contracts first (up to
/// 400 terms).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Poly, Symbols};
/// use nullspace::symbolic::render::{Style, render};
/// use nullspace::symbolic::simplify::factor;
/// let mut symbols = Symbols::new(2, &[("m2".to_string(), 2.0), ("d".to_string(), 0.25)]);
/// let (m2, d) = (Poly::atom(Atom::Parameter(0)), Poly::atom(Atom::Parameter(1)));
/// let (q1, q2) = (Poly::atom(Atom::Coordinate(0)), Poly::atom(Atom::Coordinate(1)));
/// let text = |p: &Poly, symbols: &mut Symbols| render(&factor(p, symbols), symbols, Style::Text);
/// assert_eq!(text(&m2.mul(&q2.sub(&d).pow(2)), &mut symbols), "m2 (q2 - d)²");
/// // 2 q1 q2 + 4 q1: content 2, common monomial q1; terms by ascending degree in q
/// assert_eq!(text(&q1.mul(&q2).scale(2.0).add(&q1.scale(4.0)), &mut symbols), "2 q1 (2 + q2)");
/// ```
pub fn factor(p: &Poly, symbols: &mut Symbols) -> Tree {
    let contracted = contract(p, symbols, 400);
    let p = &contracted;
    match p.len() {
        0 => return Tree::Number(0.0),
        1 => {
            if let Some((m, &k)) = p.terms.iter().next() {
                return mono_tree(m, k);
            }
        }
        _ => {}
    }
    let k = content(p);
    let g = common_monomial(p);
    if k != 1.0 || !g.is_empty() {
        let mut rest = Poly::zero();
        for (m, &c) in &p.terms {
            let q = c / k;
            // a rational content divides exactly: drop the rounding of the division
            let q = if (q - q.round()).abs() < 1e-9 * q.abs().max(1.0) && k.fract() != 0.0 {
                q.round()
            } else {
                q
            };
            rest.add_term(divide_mono(m, &g), q);
        }
        return product(vec![mono_tree(&g, k), factor(&rest, symbols)]);
    }
    if p.len() >= 3
        && let Some(t) = square_of_polynomial(p, symbols)
    {
        return t;
    }
    // collect the factor shared by the most terms
    let mut count: BTreeMap<AtomId, (usize, i32)> = BTreeMap::new();
    for m in p.terms.keys() {
        for &(id, e) in m {
            if e > 0 {
                let c = count.entry(id).or_insert((0, i32::MAX));
                c.0 += 1;
                c.1 = c.1.min(e);
            }
        }
    }
    let best = count
        .iter()
        .filter(|(_, c)| c.0 >= 2)
        .max_by_key(|(id, c)| {
            (
                c.0,
                (**id & 3 == 3) as u8,
                std::cmp::Reverse(atom_order(**id)),
            )
        });
    let Some((&id, &(_, e))) = best else {
        return oriented_difference(p).unwrap_or_else(|| sum_of_terms(p));
    };
    let mut with = Poly::zero();
    let mut without = Poly::zero();
    let d = vec![(id, e)];
    for (m, &c) in &p.terms {
        if m.iter().any(|t| t.0 == id && t.1 >= e) {
            with.add_term(divide_mono(m, &d), c);
        } else {
            without.add_term(m.clone(), c);
        }
    }
    let collected = product(vec![Tree::Atom(id, e), factor(&with, symbols)]);
    let mut parts = vec![(term_key(&with), collected)];
    if !without.is_zero() {
        match factor(&without, symbols) {
            Tree::Sum(items) => {
                // the items of the rest, each keyed by its own terms
                let key = term_key(&without);
                parts.extend(items.into_iter().map(|t| (key.clone(), t)));
            }
            t => parts.push((term_key(&without), t)),
        }
    }
    parts.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
    Tree::Sum(parts.into_iter().map(|p| p.1).collect())
}

/// `d − q2` reads `−(q2 − d)`: a difference of two unit terms is written with its
/// state-dependent term positive, as the exam writes `−m2 (q2 − d) q̇1²`.
fn oriented_difference(p: &Poly) -> Option<Tree> {
    if p.len() != 2 {
        return None;
    }
    let terms: Vec<(&Mono, f64)> = p.terms.iter().map(|(m, &k)| (m, k)).collect();
    let degree = |m: &Mono| m.iter().filter(|t| is_state(t.0)).map(|t| t.1).sum::<i32>();
    let (pos, neg) = if terms[0].1 > 0.0 {
        (terms[0], terms[1])
    } else {
        (terms[1], terms[0])
    };
    if pos.1 != 1.0 || neg.1 != -1.0 || degree(neg.0) <= degree(pos.0) {
        return None;
    }
    Some(product(vec![
        Tree::Number(-1.0),
        Tree::Sum(vec![mono_tree(neg.0, 1.0), mono_tree(pos.0, -1.0)]),
    ]))
}

fn sum_of_terms(p: &Poly) -> Tree {
    let mut items: Vec<(TermKey, Tree)> = p
        .terms
        .iter()
        .map(|(m, &k)| (term_key(&Poly::monomial(m.clone(), k)), mono_tree(m, k)))
        .collect();
    items.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
    Tree::Sum(items.into_iter().map(|t| t.1).collect())
}

fn mono_sqrt(m: &Mono) -> Option<Mono> {
    m.iter()
        .map(|&(id, e)| (e % 2 == 0 && e > 0).then_some((id, e / 2)))
        .collect()
}

/// Graded lexicographic order of monomials (total degree, then the larger exponent of the
/// smaller atom): compatible with multiplication, so a product's leading term is the
/// product of the leading terms.
fn grlex(a: &Mono, b: &Mono) -> std::cmp::Ordering {
    let degree = |m: &Mono| m.iter().map(|t| t.1).sum::<i32>();
    degree(a).cmp(&degree(b)).then_with(|| {
        let (mut i, mut j) = (0, 0);
        loop {
            match (a.get(i), b.get(j)) {
                (None, None) => return std::cmp::Ordering::Equal,
                (Some(_), None) => return std::cmp::Ordering::Greater,
                (None, Some(_)) => return std::cmp::Ordering::Less,
                (Some(x), Some(y)) => match x.0.cmp(&y.0) {
                    std::cmp::Ordering::Less => return std::cmp::Ordering::Greater,
                    std::cmp::Ordering::Greater => return std::cmp::Ordering::Less,
                    std::cmp::Ordering::Equal => {
                        if x.1 != y.1 {
                            return x.1.cmp(&y.1);
                        }
                        i += 1;
                        j += 1;
                    }
                },
            }
        }
    })
}

fn leading(p: &Poly) -> Option<(&Mono, f64)> {
    p.terms
        .iter()
        .max_by(|a, b| grlex(a.0, b.0))
        .map(|(m, &k)| (m, k))
}

/// `p = k R²` for a polynomial R of at least two terms (the square root taken term by term
/// from the leading one, as for numbers), e.g. `m1² + 2 m1 m2 + … + m3²` = `(m1 + m2 + m3)²`.
/// Accepted only when `k R²` reproduces p exactly.
fn square_of_polynomial(p: &Poly, symbols: &mut Symbols) -> Option<Tree> {
    if p.len() > 64 {
        return None;
    }
    let (lm, lk) = leading(p)?;
    if lk <= 0.0 {
        return None;
    }
    let first = mono_sqrt(lm)?;
    let lead_k = lk.sqrt();
    let mut root = Poly::monomial(first.clone(), lead_k);
    for _ in 0..p.len() {
        let rest = p.sub(&root.mul(&root));
        let Some((m, c)) = leading(&rest) else {
            break;
        };
        // the next term: (leading term of the rest) / (2 · leading term of the root)
        let t = divide_mono(m, &first);
        if t.iter().any(|&(id, e)| e < 0 && id & 3 != 2)
            || grlex(&t, &first) != std::cmp::Ordering::Less
        {
            return None;
        }
        root.add_term(t, c / (2.0 * lead_k));
    }
    if root.len() < 2 || !p.sub(&root.mul(&root)).is_zero() {
        return None;
    }
    // k R² with R's leading coefficient 1, written with its state-dependent term positive
    let k = lk;
    let mut r = root.scale(1.0 / lead_k);
    let state_degree = |m: &Mono| m.iter().filter(|t| is_state(t.0)).map(|t| t.1).sum::<i32>();
    if let Some((_, &c)) = r.terms.iter().max_by_key(|(m, _)| state_degree(m))
        && c < 0.0
    {
        r = r.scale(-1.0);
    }
    let base = factor(&r, symbols);
    Some(product(vec![
        Tree::Number(k),
        Tree::Power(Box::new(base), 2),
    ]))
}

/// The readable form of a polynomial: contraction, then factoring.
///
/// Terms below `1e-15 · max |k|` are dropped first (rounding residues); [`contract`] runs
/// on up to 3000 terms, and where it stops early the product-to-sum form of a group of
/// terms is taken when shorter (up to 600 terms), then [`factor`]. The tree has the polynomial's value.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Point, Symbols};
/// use nullspace::symbolic::render::{Style, render};
/// use nullspace::symbolic::simplify::{eval_tree, simplify};
/// let mut symbols = Symbols::new(3, &[]);
/// let (s1, c1) = symbols.sin_cos(&[(0, 1.0)], 0.0);
/// let (s2, c2) = symbols.sin_cos(&[(2, 1.0)], 0.0);
/// let (_, c3) = symbols.sin_cos(&[(4, 1.0)], 0.0);
/// // the exam's det J_E = −c3 sin(q2 − q1), expanded: −c3 (s2 c1 − c2 s1)
/// let det = c3.mul(&s2.mul(&c1).sub(&c2.mul(&s1))).scale(-1.0);
/// let t = simplify(&det, &mut symbols);
/// assert_eq!(render(&t, &symbols, Style::Text), "-c3 sin(q2 - q1)");
/// let point = Point { q: vec![0.1, 0.7, -0.4], v: vec![0.0; 3], parameters: vec![] };
/// assert!((eval_tree(&t, &symbols, &point) - symbols.eval(&det, &point)).abs() < 1e-15);
/// ```
pub fn simplify(p: &Poly, symbols: &mut Symbols) -> Tree {
    // terms below rounding of the largest one (products of a URDF's cos(1.5707963) residues)
    let floor = 1e-15 * p.max_coefficient();
    let mut kept = p.clone();
    kept.terms.retain(|_, k| k.abs() >= floor);
    let c = contract(&kept, symbols, 3000);
    let c = if kept.len() <= FOURIER_MAX_TERMS {
        fourier_where_shorter(&kept, c, symbols)
    } else {
        c
    };
    factor(&c, symbols)
}

/// A linear form as a map key: variable and coefficient bits, coefficients near integers
/// snapped, zeros dropped.
type FormKey = Vec<(u32, u64)>;

fn form_key(form: &[(u32, f64)]) -> FormKey {
    form.iter()
        .filter(|t| t.1.abs() > 1e-12)
        .map(|&(v, a)| {
            let a = if (a - a.round()).abs() < 1e-12 {
                a.round()
            } else {
                a
            };
            (v, a.to_bits())
        })
        .collect()
}

/// The largest expression (terms) the product-to-sum form is tried on: a planar 8R's
/// Jacobian entries have 255; a 7-DoF arm's B entries, thousands, would cost seconds.
const FOURIER_MAX_TERMS: usize = 600;

/// The most parts (Σ 2ⁿ over a group's terms) the product-to-sum expansion of one group
/// may create: a planar 8R's f1 needs 128 · 2⁸.
const FOURIER_MAX_PARTS: usize = 40_000;

/// `z e^{iF}`: the angle F (variable → coefficient) and the complex z (re, im).
type Exponential = (Vec<(u32, f64)>, (f64, f64));

/// The most trigonometric factors of one term the product-to-sum expansion takes on
/// (it has 2ⁿ parts).
const FOURIER_MAX_DEGREE: i32 = 10;

/// The product-to-sum (Fourier) form of terms sharing one non-trigonometric part `rest`:
/// each product of sines and cosines becomes a sum of sines and cosines of sums of angles,
/// `cos a cos b = ½ (cos(a − b) + cos(a + b))`, `sin a cos b = ½ (sin(a + b) + sin(a − b))`,
/// `sin a sin b = ½ (cos(a − b) − cos(a + b))`, collected by angle. This form is unique, so
/// `cos(q1 + q2 + q3 + q4)`, expanded into eight products, comes back as one term wherever
/// the pairwise contraction stops early. `None` when a term has too many factors.
fn fourier_group(terms: &[(Mono, f64)], rest: &Mono, symbols: &mut Symbols) -> Option<Poly> {
    // e^{iF}: key F → complex coefficient
    let mut total: BTreeMap<FormKey, Exponential> = BTreeMap::new();
    let work: usize = terms
        .iter()
        .map(|(m, _)| {
            let degree: i32 = m.iter().filter(|t| t.0 & 3 == 3).map(|t| t.1).sum();
            1usize << degree.clamp(0, 30)
        })
        .sum();
    if work > FOURIER_MAX_PARTS {
        return None;
    }
    for (mono, k) in terms {
        let trig: Vec<(AtomId, i32)> = mono.iter().filter(|t| t.0 & 3 == 3).copied().collect();
        if trig.iter().map(|t| t.1).sum::<i32>() > FOURIER_MAX_DEGREE {
            return None;
        }
        let mut parts: Vec<Exponential> = vec![(Vec::new(), (*k, 0.0))];
        for &(id, e) in &trig {
            let f = ((id >> 2) / 2) as usize;
            let form = symbols.form(f).clone();
            for _ in 0..e.max(0) {
                let mut next = Vec::with_capacity(parts.len() * 2);
                for (angle, (re, im)) in &parts {
                    for sign in [1.0, -1.0] {
                        let mut a = angle.clone();
                        for &(v, x) in &form {
                            match a.binary_search_by_key(&v, |t| t.0) {
                                Ok(i) => a[i].1 += sign * x,
                                Err(i) => a.insert(i, (v, sign * x)),
                            }
                        }
                        // cos: ½ (e^{iθ} + e^{−iθ}); sin: (e^{iθ} − e^{−iθ}) / 2i = −i/2 (…)
                        let z = if is_sin(id) {
                            (sign * im / 2.0, -sign * re / 2.0)
                        } else {
                            (re / 2.0, im / 2.0)
                        };
                        next.push((a, z));
                    }
                }
                parts = next;
            }
        }
        for (angle, (re, im)) in parts {
            let key = form_key(&angle);
            let entry = total.entry(key).or_insert((angle, (0.0, 0.0)));
            entry.1.0 += re;
            entry.1.1 += im;
        }
    }
    let scale = terms.iter().map(|t| t.1.abs()).fold(0.0, f64::max);
    let mut out = Poly::zero();
    for (key, (angle, (re, im))) in total {
        let form: Vec<(u32, f64)> = angle.into_iter().filter(|t| t.1.abs() > 1e-12).collect();
        if key.is_empty() {
            out.add_term(rest.clone(), re);
            continue;
        }
        // F and −F pair up: z e^{iF} + z̄ e^{−iF} = 2 Re z cos F − 2 Im z sin F; take each
        // pair once, at the form whose last coefficient is positive
        if form.last().is_none_or(|t| t.1 < 0.0) {
            continue;
        }
        let (f, _) = symbols.intern(form);
        for (atom, c) in [(Atom::Cos(f), 2.0 * re), (Atom::Sin(f), -2.0 * im)] {
            if c.abs() > 1e-14 * scale {
                let mut m = rest.clone();
                mono_mul_atom(&mut m, atom.id(), 1);
                out.add_term(m, c);
            }
        }
    }
    Some(out)
}

/// `contracted` with each group of terms sharing a non-trigonometric part replaced by its
/// product-to-sum form ([`fourier_group`]) where that has fewer terms. Only groups where the
/// pairwise contraction left a product of three or more sines and cosines are tried (two
/// left, as `c3 sin(q2 - q1)`, are already shorter than their sums).
fn fourier_where_shorter(original: &Poly, contracted: Poly, symbols: &mut Symbols) -> Poly {
    let rest_of = |m: &Mono| -> Mono { m.iter().filter(|t| t.0 & 3 != 3).copied().collect() };
    let trig_degree = |m: &Mono| -> i32 { m.iter().filter(|t| t.0 & 3 == 3).map(|t| t.1).sum() };
    // per group: its size after the contraction, and whether a product is left
    let mut left: BTreeMap<Mono, (usize, bool)> = BTreeMap::new();
    for m in contracted.terms.keys() {
        let e = left.entry(rest_of(m)).or_default();
        e.0 += 1;
        e.1 |= trig_degree(m) >= 3;
    }
    let mut groups: BTreeMap<Mono, Vec<(Mono, f64)>> = BTreeMap::new();
    for (m, &k) in &original.terms {
        let rest = rest_of(m);
        if left
            .get(&rest)
            .is_some_and(|&(n, product)| n >= 2 && product)
        {
            groups.entry(rest).or_default().push((m.clone(), k));
        }
    }
    let mut replaced: BTreeMap<Mono, Poly> = BTreeMap::new();
    for (rest, terms) in groups {
        let now = left.get(&rest).map_or(0, |g| g.0);
        if let Some(f) = fourier_group(&terms, &rest, symbols)
            && f.len() < now
        {
            replaced.insert(rest, f);
        }
    }
    if replaced.is_empty() {
        return contracted;
    }
    let mut out = Poly::zero();
    for (m, k) in contracted.terms {
        if !replaced.contains_key(&rest_of(&m)) {
            out.add_term(m, k);
        }
    }
    for f in replaced.into_values() {
        for (m, k) in f.terms {
            out.add_term(m, k);
        }
    }
    out
}

/// `a b` as a tree: numeric coefficients multiplied, products flattened, and powers of the
/// same atom merged (`sin(q2 - q1) · sin(q2 - q1)` is `sin(q2 - q1)²`).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::simplify::{Tree, multiply};
/// let a = Tree::Product(vec![Tree::Number(-1.0), Tree::Atom(4, 1), Tree::Atom(8, 1)]);
/// let b = Tree::Product(vec![Tree::Number(-2.0), Tree::Atom(8, 1)]);
/// assert_eq!(multiply(a, b), Tree::Product(vec![Tree::Number(2.0), Tree::Atom(4, 1), Tree::Atom(8, 2)]));
/// assert_eq!(multiply(Tree::Number(0.0), Tree::Atom(4, 1)), Tree::Number(0.0));
/// assert_eq!(multiply(Tree::Number(1.0), Tree::Atom(4, 1)), Tree::Atom(4, 1));
/// ```
pub fn multiply(a: Tree, b: Tree) -> Tree {
    let mut k = 1.0;
    let mut factors: Vec<Tree> = Vec::new();
    for t in [a, b] {
        let items = match t {
            Tree::Product(fs) => fs,
            other => vec![other],
        };
        for f in items {
            match f {
                Tree::Number(x) => k *= x,
                Tree::Atom(id, e) => {
                    if let Some(Tree::Atom(_, e0)) = factors
                        .iter_mut()
                        .find(|g| matches!(g, Tree::Atom(i, _) if *i == id))
                    {
                        *e0 += e;
                    } else {
                        factors.push(Tree::Atom(id, e));
                    }
                }
                other => factors.push(other),
            }
        }
    }
    if k == 0.0 {
        return Tree::Number(0.0);
    }
    match (k == 1.0, factors.len()) {
        (_, 0) => Tree::Number(k),
        (true, 1) => factors.remove(0),
        (true, _) => Tree::Product(factors),
        (false, _) => {
            factors.insert(0, Tree::Number(k));
            Tree::Product(factors)
        }
    }
}

/// `t²` as a tree: powers of atoms and sums doubled, products squared factor by factor.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::simplify::{Tree, square};
/// let t = Tree::Product(vec![Tree::Number(-2.0), Tree::Atom(4, 1)]);
/// assert_eq!(square(t), Tree::Product(vec![Tree::Number(4.0), Tree::Atom(4, 2)]));
/// let s = Tree::Sum(vec![Tree::Atom(4, 1), Tree::Number(1.0)]);
/// assert_eq!(square(s.clone()), Tree::Power(Box::new(s), 2));
/// ```
pub fn square(t: Tree) -> Tree {
    match t {
        Tree::Number(x) => Tree::Number(x * x),
        Tree::Atom(id, e) => Tree::Atom(id, 2 * e),
        Tree::Product(factors) => Tree::Product(factors.into_iter().map(square).collect()),
        Tree::Power(base, e) => Tree::Power(base, 2 * e),
        Tree::Quotient(a, b) => Tree::Quotient(Box::new(square(*a)), Box::new(square(*b))),
        sum @ Tree::Sum(_) => Tree::Power(Box::new(sum), 2),
    }
}

/// The terms of a tree's top-level sum (for callers that break long sums over lines); any
/// other tree is one term.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::simplify::{Tree, sum_items};
/// let t = Tree::Sum(vec![Tree::Number(1.0), Tree::Atom(0, 1)]);
/// assert_eq!(sum_items(&t), vec![&Tree::Number(1.0), &Tree::Atom(0, 1)]);
/// assert_eq!(sum_items(&Tree::Number(2.0)).len(), 1);
/// ```
pub fn sum_items(t: &Tree) -> Vec<&Tree> {
    match t {
        Tree::Sum(items) => items.iter().collect(),
        other => vec![other],
    }
}

/// Evaluates a tree at a point (checks that display rewrites kept the value).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::poly::{Atom, Point, Symbols};
/// use nullspace::symbolic::simplify::{Tree, eval_tree};
/// let symbols = Symbols::new(2, &[("d".to_string(), 0.25)]);
/// // (q2 − d)² / 2 at q2 = 1.25
/// let base = Tree::Sum(vec![
///     Tree::Atom(Atom::Coordinate(1).id(), 1),
///     Tree::Product(vec![Tree::Number(-1.0), Tree::Atom(Atom::Parameter(0).id(), 1)]),
/// ]);
/// let t = Tree::Quotient(Box::new(Tree::Power(Box::new(base), 2)), Box::new(Tree::Number(2.0)));
/// let point = Point { q: vec![0.0, 1.25], v: vec![0.0; 2], parameters: vec![0.25] };
/// assert_eq!(eval_tree(&t, &symbols, &point), 0.5);
/// ```
pub fn eval_tree(t: &Tree, symbols: &Symbols, point: &super::poly::Point) -> f64 {
    match t {
        Tree::Number(k) => *k,
        Tree::Atom(id, e) => symbols.atom_value(Atom::of(*id), point).powi(*e),
        Tree::Product(f) => f.iter().map(|x| eval_tree(x, symbols, point)).product(),
        Tree::Sum(f) => f.iter().map(|x| eval_tree(x, symbols, point)).sum(),
        Tree::Power(b, e) => eval_tree(b, symbols, point).powi(*e),
        Tree::Quotient(a, b) => eval_tree(a, symbols, point) / eval_tree(b, symbols, point),
    }
}
