//! The derivation of a scenario: every closed form the exam asks for, each checked against
//! the numeric algorithms.
//!
//! | group | quantities |
//! |---|---|
//! | `jacobians` | per task: `f(q)` and `J(q) = ∂f/∂q` |
//! | `det` | `det J_E` of a square stack (`J_E` the tasks' Jacobians stacked); per task with fewer rows than coordinates, its singularity measure `det(J Jᵀ) = Σ (maximal minors)²` (Cauchy–Binet: zero exactly where all minors vanish), and `det J_k` of a square task in a stack of several; each with where it vanishes ([`zero_set`](super::output::zero_set)) |
//! | `projected` | per level k ≥ 2: `J_k P_{k−1}`, `P = I − J_A⁺ J_A` over the higher levels (full row rank), as `(det G · J_k − J_k J_Aᵀ adj(G) J_A) / det G`, `G = J_A J_Aᵀ`, with `det G` shown as its sum of squared minors; with one null direction (J_A of nq − 1 rows), shown as `(J_k n) nᵀ / |n|²`, n the generalized cross product of J_A's rows |
//! | `dynamics` | `B(q)`, the Christoffel symbols, `c(q, q̇)`, `g(q)` |
//! | `constraints` | per constraint: `h(q)`, `A = ∂h/∂q`, `Ȧ = Σₖ ∂A/∂qₖ q̇ₖ`; for the set: `A B⁻¹ Aᵀ = A adj(B) Aᵀ / det B` and `A_B# = B⁻¹ Aᵀ (A B⁻¹ Aᵀ)⁻¹ = adj(B) Aᵀ adj(N) / det N`, `N = A adj(B) Aᵀ` |
//!
//! Every quantity is evaluated at random states (fixed seed) and compared with the numeric
//! algorithm that computes the same thing (forward kinematics and the stack's Jacobians,
//! CRBA, the Christoffel Coriolis matrix, gravity, the constraint set, a Cholesky solve): the
//! report carries the largest relative difference, and [`Derivation::new`] fails when one
//! is above 1e-12.
//!
//! # Examples
//!
//! ```
//! use nullspace::symbolic::{Derivation, Options};
//! use nullspace::symbolic::render::{Style, render};
//! // the exam's exercise 1 with unit lengths: the kinematic quantities
//! let scenario = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
//! let options = Options {
//!     numeric_parameters: vec!["l1".into(), "l2".into(), "l3".into()],
//!     what: nullspace::symbolic::What::parse("jacobians,det").unwrap(),
//!     ..Default::default()
//! };
//! let d = Derivation::new(&scenario, &options).unwrap();
//! let text = |name: &str| -> Vec<String> {
//!     let q = d.quantity(name).unwrap();
//!     q.entries.iter().map(|t| render(t, &d.symbols, Style::Text)).collect()
//! };
//! assert_eq!(text("J1"), ["-s1", "-s2", "-s3", "c1", "c2", "c3"]);
//! assert_eq!(text("det J_E"), ["-c3 sin(q2 - q1)"]);
//! assert!(d.quantities.iter().all(|q| q.check.is_none_or(|e| e <= 1e-12)));
//! ```

use super::chain::{Chain, christoffel, scalar, vec3};
use super::convert::formula;
use super::features::feature_rows;
use super::matrix::{Fraction, Matrix};
use super::output;
use super::poly::{Atom, Point, Poly, Symbols};
use super::readback::{Expr, Locals, parse};
use super::render::Style;
use super::simplify::{Tree, eval_tree, multiply, simplify};
use crate::constraints::{ConstraintKind, ConstraintSet};
use crate::io::scenario::Scenario;
use crate::linalg::stack_rows;
use crate::model::description::Scalar;
use crate::rng::SplitMix64;
use crate::tasks::TaskKind;
use crate::{Data, Error, Result, dynamics};
use nalgebra::DMatrix;
use std::time::{Duration, Instant};

#[path = "derive_passes.rs"]
mod passes;

/// What to derive: the groups of the module's table (`--what` of `nullspace derive`).
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options, What};
/// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let what = What { dynamics: false, ..What::all() };
/// let d = Derivation::new(&scenario, &Options { what, ..Default::default() }).unwrap();
/// assert!(d.quantity("A").is_some() && d.quantity("B").is_none());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct What {
    /// Task functions and Jacobians.
    pub jacobians: bool,
    /// det J_E of a square stack.
    pub det: bool,
    /// Projected Jacobians of the priority stack.
    pub projected: bool,
    /// B, Christoffel symbols, c, g.
    pub dynamics: bool,
    /// h, A, Ȧ, A B⁻¹ Aᵀ, A_B#.
    pub constraints: bool,
}

impl What {
    /// Everything that applies to the scenario (every group on; a group the scenario has
    /// nothing for is skipped).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::What;
    /// let w = What::all();
    /// assert!(w.jacobians && w.det && w.projected && w.dynamics && w.constraints);
    /// assert_eq!(What::parse("all").unwrap(), w);
    /// ```
    pub fn all() -> Self {
        What {
            jacobians: true,
            det: true,
            projected: true,
            dynamics: true,
            constraints: true,
        }
    }

    /// Parses `jacobians,det,projected,dynamics,constraints` (any subset, or `all`; `tasks`
    /// is `jacobians`).
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for an unknown group.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::What;
    /// let w = What::parse("det, dynamics").unwrap();
    /// assert!(w.det && w.dynamics && !w.jacobians && !w.projected && !w.constraints);
    /// assert!(What::parse("tasks").unwrap().jacobians);
    /// let err = What::parse("inverse").unwrap_err();
    /// assert!(err.to_string().contains("unknown group 'inverse'"), "{err}");
    /// ```
    pub fn parse(text: &str) -> Result<Self> {
        let mut w = What {
            jacobians: false,
            det: false,
            projected: false,
            dynamics: false,
            constraints: false,
        };
        for part in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match part {
                "all" => w = What::all(),
                "jacobians" | "tasks" => w.jacobians = true,
                "det" => w.det = true,
                "projected" => w.projected = true,
                "dynamics" => w.dynamics = true,
                "constraints" => w.constraints = true,
                other => {
                    return Err(Error::InvalidArgument {
                        what: "--what".into(),
                        message: format!(
                            "unknown group '{other}': expected jacobians, det, projected, dynamics, constraints or all"
                        ),
                    });
                }
            }
        }
        Ok(w)
    }
}

/// Limits of a derivation: what to derive, the time and size budgets, the number of check
/// points, the parameters to take as numbers.
///
/// The default derives everything within 20 s and [`super::poly::DEFAULT_MAX_TERMS`] terms,
/// checked at 5 states, every parameter kept as a name.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::render::{Style, render};
/// use nullspace::symbolic::{Derivation, Options, What};
/// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let default = Options::default();
/// assert_eq!((default.what, default.check_points), (What::all(), 5));
/// // every parameter as its value: B₂₂ = m2 = 2
/// let options = Options { numeric_parameters: vec!["all".into()], ..Default::default() };
/// let d = Derivation::new(&scenario, &options).unwrap();
/// let b = d.quantity("B").unwrap();
/// assert_eq!(render(&b.entries[3], &d.symbols, Style::Text), "2");
/// ```
#[derive(Debug, Clone)]
pub struct Options {
    /// What to derive.
    pub what: What,
    /// Wall-clock budget.
    pub budget: Duration,
    /// Largest number of terms of one expression.
    pub max_terms: usize,
    /// Random states for the numeric check.
    pub check_points: usize,
    /// Parameters to replace by their values (`["all"]` for every one).
    pub numeric_parameters: Vec<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            what: What::all(),
            budget: Duration::from_secs(20),
            max_terms: super::poly::DEFAULT_MAX_TERMS,
            check_points: 5,
            numeric_parameters: Vec::new(),
        }
    }
}

/// The numeric algorithm a quantity is checked against.
#[derive(Debug, Clone)]
enum Numeric {
    TaskValue(usize),
    TaskJacobian(usize),
    DetJe,
    TaskGram(usize),
    TaskDet(usize),
    Projected(usize),
    InertiaMatrix,
    Coriolis,
    Gravity,
    ConstraintH,
    ConstraintA,
    ConstraintAdot,
    ABAt,
    DynamicPinv,
    None,
}

/// One derived quantity: its value as a [`Fraction`] of canonical polynomials, its
/// simplified entries and denominator, and the result of its numeric check.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options};
/// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let mut d = Derivation::new(&scenario, &Options::default()).unwrap();
/// let names: Vec<&str> = d.quantities.iter().map(|q| q.name.as_str()).collect();
/// assert_eq!(names, ["B", "Γ", "c", "g", "h", "A", "Ȧ", "A B⁻¹ Aᵀ", "A_B#"]);
/// let a = d.quantity("A").unwrap();
/// assert_eq!((a.group, a.value.numerator.rows, a.value.numerator.cols), ("constraints", 1, 2));
/// assert!(a.check.unwrap() <= 1e-12 && a.denominator.is_none());
/// // A_B# = adj(B) Aᵀ adj(N) / det N
/// assert!(d.quantity("A_B#").unwrap().denominator.is_some());
/// assert_eq!(d.quantity("Γ").unwrap().labels, ["Γ112", "Γ211"]);
/// ```
#[derive(Debug, Clone)]
pub struct Quantity {
    /// Short name, e.g. `J1`, `B`, `A_B#`.
    pub name: String,
    /// What it is, in a few words.
    pub title: String,
    /// Its group (`jacobians`, `det`, …).
    pub group: &'static str,
    /// The value.
    pub value: Fraction,
    /// Simplified entries (row-major).
    pub entries: Vec<Tree>,
    /// Entry labels when they are not indices (the Christoffel symbols' `Γ112`, …).
    pub labels: Vec<String>,
    /// The simplified common denominator (`None` when 1).
    pub denominator: Option<Tree>,
    /// Largest relative difference to the numeric algorithm over the check points
    /// (`None` when there is no numeric counterpart).
    pub check: Option<f64>,
    numeric: Numeric,
    /// The simplified minors whose squares the value sums (for its zero set).
    pub(crate) square_bases: Vec<Tree>,
}

impl Quantity {
    /// The index in the stack of the task this quantity belongs to (f, J, det(J Jᵀ), det J
    /// of one task), `None` for the others.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::{Derivation, Options};
    /// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    /// let d = Derivation::new(&ex1, &Options::default()).unwrap();
    /// assert_eq!(d.quantity("det(J2 J2ᵀ)").unwrap().task(), Some(1));
    /// assert_eq!(d.quantity("J1").unwrap().task(), Some(0));
    /// assert_eq!(d.quantity("det J_E").unwrap().task(), None);
    /// ```
    pub fn task(&self) -> Option<usize> {
        match self.numeric {
            Numeric::TaskValue(i)
            | Numeric::TaskJacobian(i)
            | Numeric::TaskGram(i)
            | Numeric::TaskDet(i) => Some(i),
            _ => None,
        }
    }
}

/// How a quantity is shown when not by simplifying each entry and the denominator.
#[derive(Default)]
struct Shown {
    /// The (1×1) value as the sum of these minors squared (Cauchy–Binet: det(J Jᵀ) = Σ m²).
    squares: Option<Vec<Poly>>,
    /// Entry (i, j) as the product a_i b_j.
    products: Option<(Vec<Poly>, Vec<Poly>)>,
    /// The denominator as the sum of these minors squared.
    denominator_squares: Option<Vec<Poly>>,
}

/// A scenario's derivation: the quantities, the symbols they refer to, and notes on what
/// was skipped.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::{Derivation, Options};
/// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let mut d = Derivation::new(&scenario, &Options::default()).unwrap();
/// assert_eq!(d.symbols.nq, 2);
/// assert_eq!(d.check_points, 5);
/// assert!(d.notes.is_empty(), "{:?}", d.notes);
/// let text = nullspace::symbolic::output::quantity_text(&d, d.quantity("A").unwrap(), 100);
/// assert_eq!(text, "  A = [ -q2 s1  c1 ]\n");
/// ```
#[derive(Debug, Clone)]
pub struct Derivation {
    /// The atoms' names and forms.
    pub symbols: Symbols,
    /// The quantities, in order.
    pub quantities: Vec<Quantity>,
    /// Names of the generalized coordinates (`q1` is the first).
    pub coordinate_names: Vec<String>,
    /// Notes: what was skipped and why.
    pub notes: Vec<String>,
    /// Check points used.
    pub check_points: usize,
    /// Time taken.
    pub elapsed: Duration,
}

/// The tolerance of the numeric check (relative to max(1, |value|)):
/// `max |closed form − numeric| / max(1, max |numeric|) ≤ 1e-12` at every check point.
///
/// # Examples
///
/// ```
/// use nullspace::symbolic::derive::CHECK_TOLERANCE;
/// use nullspace::symbolic::{Derivation, Options};
/// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// let d = Derivation::new(&scenario, &Options::default()).unwrap();
/// assert!(d.quantities.iter().filter_map(|q| q.check).all(|e| e <= CHECK_TOLERANCE));
/// assert_eq!(CHECK_TOLERANCE, 1e-12);
/// ```
pub const CHECK_TOLERANCE: f64 = 1e-12;

/// Above [`CHECK_TOLERANCE`] but at most this, a closed form is kept with a note: its
/// floating-point coefficients (sums of many products that cancel, as in a projector's
/// adjugate form on a 5-joint tree) leave fewer digits at some state. Above it, the closed
/// form is wrong, which is a bug, and the derivation fails.
///
/// ```
/// use nullspace::symbolic::derive::{CHECK_FAILURE, CHECK_TOLERANCE};
/// use nullspace::symbolic::{Derivation, Options};
/// let ex1 = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
/// let d = Derivation::new(&ex1, &Options::default()).unwrap();
/// // the exam's robot meets the target: no note on precision
/// assert!(d.quantities.iter().filter_map(|q| q.check).all(|e| e <= CHECK_TOLERANCE));
/// assert!(d.notes.iter().all(|n| !n.contains("agrees with the numeric")));
/// assert!(CHECK_TOLERANCE < CHECK_FAILURE);
/// ```
pub const CHECK_FAILURE: f64 = 1e-8;

fn parameters_of(scenario: &Scenario) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = scenario
        .model
        .parameters()
        .iter()
        .map(|(k, v)| (k.clone(), *v))
        .collect();
    for (k, v) in &scenario.parameters {
        if !out.iter().any(|p| &p.0 == k) {
            out.push((k.clone(), *v));
        }
    }
    out
}

impl Derivation {
    /// Derives what `options` asks for: builds the [`Chain`], assembles the quantities of
    /// the module's table, simplifies each, and checks each at `options.check_points`
    /// random states against its numeric algorithm ([`CHECK_TOLERANCE`]).
    ///
    /// # Errors
    ///
    /// An unsupported joint, task, constraint or expression; an unknown name in
    /// `numeric_parameters` ([`Error::UnknownName`]); the budget spent; a derived
    /// expression that disagrees with its numeric algorithm by more than [`CHECK_FAILURE`]
    /// (a bug, reported as such; between [`CHECK_TOLERANCE`] and that, a note says so).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::{Derivation, Options};
    /// use std::time::Duration;
    /// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    /// let d = Derivation::new(&scenario, &Options::default()).unwrap();
    /// assert!(d.quantity("B").unwrap().check.unwrap() <= 1e-12);
    /// let unknown = Options { numeric_parameters: vec!["m7".into()], ..Default::default() };
    /// assert!(Derivation::new(&scenario, &unknown).is_err());
    /// let no_time = Options { budget: Duration::ZERO, ..Default::default() };
    /// let err = Derivation::new(&scenario, &no_time).unwrap_err();
    /// assert!(err.to_string().contains("time budget"), "{err}");
    /// ```
    pub fn new(scenario: &Scenario, options: &Options) -> Result<Self> {
        let start = Instant::now();
        let model = &scenario.model;
        let nq = model.nq();
        let mut symbols = Symbols::new(nq, &parameters_of(scenario));
        symbols.max_terms = options.max_terms;
        symbols.deadline = Some(start + options.budget);
        for name in &options.numeric_parameters {
            if name == "all" {
                symbols.fixed.iter_mut().for_each(|f| *f = true);
                continue;
            }
            let i = symbols.parameter(name).ok_or_else(|| Error::UnknownName {
                kind: "parameter",
                name: name.clone(),
                known: symbols.parameter_names.clone(),
            })?;
            symbols.fixed[i] = true;
        }
        let chain = Chain::new(model, &mut symbols)?;
        let mut passes = passes::Passes {
            scenario,
            w: options.what,
            symbols,
            chain,
            quantities: Vec::new(),
            notes: Vec::new(),
            gamma_labels: Vec::new(),
            h_labels: Vec::new(),
            shown: Default::default(),
        };
        passes.derive_tasks()?;
        let b = passes.derive_dynamics()?;
        passes.derive_constraints(b.as_ref())?;
        passes.explain_missing();
        passes.simplify_all()?;
        let passes::Passes {
            symbols,
            quantities,
            notes,
            ..
        } = passes;
        let mut derivation = Derivation {
            symbols,
            quantities,
            coordinate_names: model.coordinates().names.clone(),
            notes,
            check_points: options.check_points,
            elapsed: Duration::ZERO,
        };
        derivation.check(scenario)?;
        derivation.elapsed = start.elapsed();
        Ok(derivation)
    }

    /// Parses a formula over `q1, q2, …` and the parameters (e.g. a closed form printed in a
    /// textbook) into the canonical form.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`]: a syntax error, an unknown name, or an expression outside
    /// the symbolic path.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::{Derivation, Options};
    /// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    /// let mut d = Derivation::new(&scenario, &Options::default()).unwrap();
    /// // the exam's constraint, as printed: h = q2 cos q1 − k
    /// let h = d.parse("q2*cos(q1) - k").unwrap();
    /// assert_eq!(h, d.quantity("h").unwrap().value.numerator.entries[0]);
    /// assert!(d.parse("q3").is_err() && d.parse("tan(q1)").is_err());
    /// ```
    pub fn parse(&mut self, text: &str) -> Result<Poly> {
        formula(text, &mut self.symbols, &self.coordinate_names).map_err(|m| {
            Error::InvalidArgument {
                what: format!("formula \"{text}\""),
                message: m,
            }
        })
    }

    /// `formula − derived`, simplified: zero when a printed formula agrees with a derived
    /// expression, else what it misses.
    ///
    /// # Errors
    ///
    /// As [`Derivation::parse`].
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::render::{Style, render};
    /// use nullspace::symbolic::{Derivation, Options};
    /// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    /// let mut d = Derivation::new(&scenario, &Options::default()).unwrap();
    /// let b11 = d.quantity("B").unwrap().value.numerator.entries[0].clone();
    /// let (p, _) = d.difference("I1 + I2 + m2*(q2 - d)^2", &b11).unwrap();
    /// assert!(p.is_zero());
    /// // a formula that forgets I2 misses exactly I2
    /// let (_, t) = d.difference("I1 + m2*(q2 - d)^2", &b11).unwrap();
    /// assert_eq!(render(&t, &d.symbols, Style::Text), "-I2");
    /// ```
    pub fn difference(&mut self, formula: &str, derived: &Poly) -> Result<(Poly, Tree)> {
        let p = self.parse(formula)?.sub(derived);
        let t = simplify(&p, &mut self.symbols);
        Ok((p, t))
    }

    /// The quantity with this name (`J1`, `det J_E`, `B`, `A_B#`, …).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::{Derivation, Options};
    /// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    /// let d = Derivation::new(&scenario, &Options::default()).unwrap();
    /// let title = &d.quantity("B").unwrap().title;
    /// assert_eq!(title, "inertia matrix B(q), from the kinetic energy T = ½ q̇ᵀ B q̇");
    /// assert!(d.quantity("J1").is_none()); // ex2 has no tasks
    /// ```
    pub fn quantity(&self, name: &str) -> Option<&Quantity> {
        self.quantities.iter().find(|q| q.name == name)
    }

    /// Evaluates a quantity (from its simplified form) at a point: `entries / denominator`.
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::symbolic::poly::Point;
    /// use nullspace::symbolic::{Derivation, Options};
    /// let scenario = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    /// let d = Derivation::new(&scenario, &Options::default()).unwrap();
    /// let parameters = d.symbols.parameter_values.clone();
    /// let point = Point { q: vec![0.3, 1.0], v: vec![0.0; 2], parameters };
    /// let b = d.evaluate(d.quantity("B").unwrap(), &point);
    /// // I1 + I2 + m2 (q2 − d)² = 0.5 + 0.2 + 2 · 0.75²
    /// assert!((b[(0, 0)] - 1.825).abs() < 1e-12 && (b[(1, 1)] - 2.0).abs() < 1e-12);
    /// ```
    pub fn evaluate(&self, q: &Quantity, point: &Point) -> DMatrix<f64> {
        let m = &q.value.numerator;
        let den = match &q.denominator {
            Some(d) => eval_tree(d, &self.symbols, point),
            None => 1.0,
        };
        DMatrix::from_fn(m.rows, m.cols, |i, j| {
            eval_tree(&q.entries[i * m.cols + j], &self.symbols, point) / den
        })
    }

    fn check(&mut self, scenario: &Scenario) -> Result<()> {
        let model = &scenario.model;
        let nq = model.nq();
        let mut data = Data::new(model);
        let mut rng = SplitMix64::new(0x5EED_DE12);
        let mut set = if scenario.constraints.is_empty() {
            None
        } else {
            let parameters: std::collections::BTreeMap<String, f64> = self
                .symbols
                .parameter_names
                .iter()
                .cloned()
                .zip(self.symbols.parameter_values.iter().copied())
                .collect();
            Some(ConstraintSet::with_parameters(
                model,
                scenario.constraints.clone(),
                &parameters,
            )?)
        };
        let readings: Vec<Vec<Reading>> = self
            .quantities
            .iter()
            .map(|q| read_back(self, q))
            .collect::<Result<_>>()?;
        let mut worst = vec![0.0f64; self.quantities.len()];
        let mut worst_style = vec![Style::Text; self.quantities.len()];
        let mut checked = vec![0usize; self.quantities.len()];
        // a state where a denominator nearly cancels or the matrix inverted is ill-conditioned
        // (close to a singularity) loses digits in both the closed form and the numeric
        // algorithm: that quantity is checked at further random states instead (up to four
        // times as many in all)
        let mut skipped = vec![false; self.quantities.len()];
        let mut attempts = 0;
        while attempts < self.check_points
            || (attempts < 4 * self.check_points
                && (0..self.quantities.len()).any(|i| skipped[i] && checked[i] < self.check_points))
        {
            attempts += 1;
            let q: Vec<f64> = (0..nq).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let v: Vec<f64> = (0..nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let point = Point {
                q: q.clone(),
                v: v.clone(),
                parameters: self.symbols.parameter_values.clone(),
            };
            let mut numeric = Numerics::new(scenario, &mut data, set.as_mut(), &q, &v)?;
            for (qi, quantity) in self.quantities.iter().enumerate() {
                if attempts > self.check_points && !(skipped[qi] && checked[qi] < self.check_points)
                {
                    continue;
                }
                if cancellation(&self.symbols, &quantity.value.denominator, &point) > 1e4
                    || numeric.conditioning(&quantity.numeric) > 1e3
                {
                    skipped[qi] = true;
                    continue;
                }
                let Some(expected) = numeric.get(&quantity.numeric)? else {
                    continue;
                };
                let scale = expected.amax().max(1.0);
                // the rounding of the closed form's own evaluation at this state: entries whose
                // terms are 10³ times the result's scale leave too few digits for 1e-12
                let den = self.symbols.eval(&quantity.value.denominator, &point).abs();
                let spread = quantity
                    .value
                    .numerator
                    .entries
                    .iter()
                    .map(|e| term_sum(&self.symbols, e, &point))
                    .fold(0.0, f64::max)
                    / den
                    / scale;
                if spread > 1e3 {
                    skipped[qi] = true;
                    continue;
                }
                // what is compared is what is printed: each style's text, read back
                for reading in &readings[qi] {
                    let got = reading.value(&point, expected.nrows(), expected.ncols());
                    let err = (got - &expected).amax() / scale;
                    let err = if err.is_nan() { f64::INFINITY } else { err };
                    if err > worst[qi] {
                        worst[qi] = err;
                        worst_style[qi] = reading.style;
                    }
                }
                checked[qi] += 1;
            }
        }
        for (((quantity, w), n), style) in self
            .quantities
            .iter_mut()
            .zip(worst)
            .zip(checked)
            .zip(worst_style)
        {
            if matches!(quantity.numeric, Numeric::None) || n == 0 {
                continue;
            }
            quantity.check = Some(w);
            if w > CHECK_TOLERANCE && w <= CHECK_FAILURE {
                self.notes.push(format!(
                    "{}: agrees with the numeric algorithm to {w:.1e} only (not 1e-12): its floating-point coefficients cancel at one of the random states",
                    quantity.name
                ));
            } else if w > CHECK_TOLERANCE {
                return Err(Error::InvalidArgument {
                    what: format!("derive {}", quantity.name),
                    message: format!(
                        "the printed closed form ({}) differs from the numeric algorithm by {w:.3e} (relative) at a random state: this is a bug in nullspace, please report it",
                        style_name(style)
                    ),
                });
            }
        }
        Ok(())
    }
}

/// A quantity as printed in one style, read back by [`super::readback`].
struct Reading {
    style: Style,
    entries: Vec<Expr>,
    denominator: Option<Expr>,
}

impl Reading {
    fn value(&self, point: &Point, rows: usize, cols: usize) -> DMatrix<f64> {
        let den = self.denominator.as_ref().map_or(1.0, |d| d.eval(point));
        DMatrix::from_fn(rows, cols, |i, j| {
            self.entries
                .get(i * cols + j)
                .map_or(f64::NAN, |e| e.eval(point) / den)
        })
    }
}

fn style_name(style: Style) -> &'static str {
    match style {
        Style::Text => "text",
        Style::Latex => "LaTeX",
        Style::Rust => "Rust",
        Style::Python => "Python",
    }
}

/// Every printed form of a quantity (text, LaTeX, Rust, Python), parsed back from the very
/// strings the outputs lay out ([`output::code_parts`]). A form that does not read back is
/// a bug, reported as an error.
fn read_back(d: &Derivation, q: &Quantity) -> Result<Vec<Reading>> {
    let bug = |style: Style, m: String| Error::InvalidArgument {
        what: format!("derive {}", q.name),
        message: if m.starts_with("ambiguous") {
            // a parameter named like the notation (s1, c12, q2): the printed form is unreadable
            format!("the printed closed form would be ambiguous: {m}: rename the parameter")
        } else {
            format!(
                "the printed closed form ({}) does not read back: {m}: this is a bug in nullspace, please report it",
                style_name(style)
            )
        },
    };
    [Style::Text, Style::Latex, Style::Rust, Style::Python]
        .into_iter()
        .map(|style| {
            let parts = output::code_parts(d, q, style);
            let mut locals = Locals::default();
            for def in &parts.definitions {
                locals
                    .define(def, style, &d.symbols)
                    .map_err(|m| bug(style, m))?;
            }
            let read = |s: &String| parse(s, style, &d.symbols, &locals).map_err(|m| bug(style, m));
            Ok(Reading {
                style,
                entries: parts.entries.iter().map(read).collect::<Result<_>>()?,
                denominator: parts.denominator.as_ref().map(read).transpose()?,
            })
        })
        .collect()
}

/// How much of `p(x)` cancels: `Σ |terms at x| / |p(x)|` (1 without cancellation, ∞ at a
/// zero); evaluating `p` in floating point loses about log10 of this in digits.
fn cancellation(symbols: &Symbols, p: &Poly, point: &Point) -> f64 {
    if p.as_constant().is_some() {
        return 1.0;
    }
    term_sum(symbols, p, point) / symbols.eval(p, point).abs()
}

/// `Σ |terms of p at x|`: what the rounding error of evaluating `p` is proportional to.
fn term_sum(symbols: &Symbols, p: &Poly, point: &Point) -> f64 {
    let mut cache: std::collections::HashMap<super::poly::AtomId, f64> = Default::default();
    let mut total = 0.0;
    for (mono, &k) in &p.terms {
        let mut t = k.abs();
        for &(id, e) in mono {
            let x = *cache
                .entry(id)
                .or_insert_with(|| symbols.atom_value(super::poly::Atom::of(id), point));
            t *= x.abs().powi(e);
        }
        total += t;
    }
    total
}

/// A constraint's values as the scenario file gives them (keeping the parameters' names),
/// over the resolved numbers when the file has none.
struct ConstraintH<'a> {
    name: &'a str,
    file: Option<&'a crate::io::scenario::ConstraintEntry>,
    chain: &'a Chain,
}

impl ConstraintH<'_> {
    /// The constraint's `value`.
    fn value(&self, default: f64, symbols: &mut Symbols) -> Result<Poly> {
        match &self.file.and_then(|f| f.kind.value().cloned()) {
            Some(s) => scalar(s, symbols, &|| format!("constraint '{}' value", self.name)),
            None => Ok(Poly::constant(default)),
        }
    }

    /// A 3-vector of the constraint (its key `what`).
    fn v3(
        &self,
        v: Option<&[Scalar; 3]>,
        fallback: &nalgebra::Vector3<f64>,
        symbols: &mut Symbols,
        what: &str,
    ) -> Result<[Poly; 3]> {
        match v {
            Some(v) => vec3(&Some(v.clone()), symbols, &|| {
                format!("constraint '{}' {what}", self.name)
            }),
            None => Ok([
                Poly::constant(fallback.x),
                Poly::constant(fallback.y),
                Poly::constant(fallback.z),
            ]),
        }
    }

    /// The world position of the constraint's `point` on `frame`.
    fn point(
        &self,
        frame: &str,
        point: &nalgebra::Vector3<f64>,
        symbols: &mut Symbols,
    ) -> Result<[Poly; 3]> {
        let pt = self.v3(
            self.file.and_then(|f| f.kind.point()),
            point,
            symbols,
            "point",
        )?;
        self.chain.point(frame, &pt)
    }

    /// The constraint's `through` point.
    fn through(
        &self,
        fallback: &nalgebra::Vector3<f64>,
        symbols: &mut Symbols,
    ) -> Result<[Poly; 3]> {
        self.v3(
            self.file.and_then(|f| f.kind.through()),
            fallback,
            symbols,
            "through",
        )
    }

    /// A point-to-point constraint's rows: the `components` of point b − point a.
    fn point_to_point(
        &self,
        frame_a: &str,
        point_a: &nalgebra::Vector3<f64>,
        frame_b: &str,
        point_b: &nalgebra::Vector3<f64>,
        components: &[usize],
        symbols: &mut Symbols,
    ) -> Result<Vec<Poly>> {
        let point_to_point = match self.file.map(|f| &f.kind) {
            Some(crate::io::scenario_schema::ConstraintKindFile::PointToPoint(p)) => Some(p),
            _ => None,
        };
        let pa = self.v3(
            point_to_point.and_then(|p| p.point_a.as_ref()),
            point_a,
            symbols,
            "point_a",
        )?;
        let pb = self.v3(
            point_to_point.and_then(|p| p.point_b.as_ref()),
            point_b,
            symbols,
            "point_b",
        )?;
        let a = self.chain.point(frame_a, &pa)?;
        let b = self.chain.point(frame_b, &pb)?;
        Ok(components.iter().map(|&i| b[i].sub(&a[i])).collect())
    }

    /// A feature constraint's rows f − reference (an error when f has a denominator).
    fn feature(
        &self,
        feature: &crate::feature::FeatureSpec,
        reference: &[f64],
        symbols: &mut Symbols,
        coordinate_names: &[String],
    ) -> Result<Vec<Poly>> {
        let what = format!("constraint '{}'", self.name);
        let (f, den) = feature_rows(feature, self.chain, symbols, coordinate_names, &what)?;
        if den.as_constant() != Some(1.0) {
            return Err(Error::InvalidArgument {
                what,
                message: "a centre of mass whose total mass depends on parameters has no polynomial h; fix the masses (--numeric)".into(),
            });
        }
        Ok(f.iter()
            .zip(reference)
            .map(|(p, r)| p.sub(&Poly::constant(*r)))
            .collect())
    }
}

/// `d · (p − o)`.
fn dot(d: &nalgebra::Vector3<f64>, p: &[Poly; 3], o: &[Poly; 3]) -> Poly {
    (0..3).fold(Poly::zero(), |acc, i| {
        acc.add(&p[i].sub(&o[i]).scale(super::poly::snap(d[i])))
    })
}

/// One constraint's rows of h(q).
fn constraint_h(
    c: &crate::constraints::Constraint,
    file: Option<&crate::io::scenario::ConstraintEntry>,
    chain: &Chain,
    symbols: &mut Symbols,
    coordinate_names: &[String],
) -> Result<Vec<Poly>> {
    let nq = coordinate_names.len();
    let name = &c.name;
    let h = ConstraintH { name, file, chain };
    Ok(match &c.kind {
        ConstraintKind::PointCoordinate {
            frame,
            point,
            component,
            value,
        } => {
            let p = h.point(frame, point, symbols)?;
            let value = h.value(*value, symbols)?;
            vec![p[*component].sub(&value)]
        }
        ConstraintKind::PointOnPlane {
            frame,
            point,
            plane_point,
            normal,
        } => {
            let p = h.point(frame, point, symbols)?;
            let o = h.through(plane_point, symbols)?;
            vec![dot(&normal.normalize(), &p, &o)]
        }
        ConstraintKind::PointOnLine {
            frame,
            point,
            line_point,
            direction,
        } => {
            let p = h.point(frame, point, symbols)?;
            let o = h.through(line_point, symbols)?;
            let [u1, u2] = crate::constraints::line_normals(&direction.normalize());
            vec![dot(&u1, &p, &o), dot(&u2, &p, &o)]
        }
        ConstraintKind::PointAtPosition {
            frame,
            point,
            position,
        } => {
            let p = h.point(frame, point, symbols)?;
            let o = h.v3(
                match file.map(|f| &f.kind) {
                    Some(crate::io::scenario_schema::ConstraintKindFile::PointAt(p)) => {
                        p.position.as_ref()
                    }
                    _ => None,
                },
                position,
                symbols,
                "position",
            )?;
            (0..3).map(|i| p[i].sub(&o[i])).collect()
        }
        ConstraintKind::PointToPoint {
            frame_a,
            point_a,
            frame_b,
            point_b,
            components,
        } => h.point_to_point(frame_a, point_a, frame_b, point_b, components, symbols)?,
        ConstraintKind::JointValue { coordinate, value } => {
            let value = h.value(*value, symbols)?;
            vec![Poly::atom(Atom::Coordinate(*coordinate)).sub(&value)]
        }
        ConstraintKind::Linear {
            coefficients,
            value,
        } => {
            let value = h.value(*value, symbols)?;
            let lhs = (0..nq).fold(Poly::zero(), |acc, k| {
                acc.add(&Poly::atom(Atom::Coordinate(k)).scale(coefficients[k]))
            });
            vec![lhs.sub(&value)]
        }
        ConstraintKind::Formula { expression } => {
            vec![formula(expression, symbols, coordinate_names).map_err(|m| {
                Error::InvalidArgument {
                    what: format!("constraint '{name}'"),
                    message: format!("\"{expression}\": {m}"),
                }
            })?]
        }
        ConstraintKind::Feature { feature, reference } => {
            h.feature(feature, reference, symbols, coordinate_names)?
        }
        ConstraintKind::Weld { .. } => {
            return Err(Error::InvalidArgument {
                what: format!("constraint '{name}'"),
                message: "a weld's orientation error (a rotation log) has no polynomial closed form; derive supports the point, joint, linear and formula constraints".into(),
            });
        }
    })
}

/// The numeric values the quantities are checked against, at one state.
struct Numerics<'a> {
    scenario: &'a Scenario,
    nv: usize,
    values: Vec<Vec<f64>>,
    jacobians: Vec<DMatrix<f64>>,
    b: DMatrix<f64>,
    c: Vec<f64>,
    g: Vec<f64>,
    h: Option<(Vec<f64>, DMatrix<f64>, DMatrix<f64>)>,
}

impl<'a> Numerics<'a> {
    fn new(
        scenario: &'a Scenario,
        data: &mut Data,
        set: Option<&mut ConstraintSet>,
        q: &[f64],
        v: &[f64],
    ) -> Result<Self> {
        let model = &scenario.model;
        let (values, jacobians) = match &scenario.stack {
            Some(stack) => {
                let mut state = stack.state(model);
                stack.evaluate(model, data, &mut state, q, None)?;
                (state.values, state.jacobians)
            }
            None => (Vec::new(), Vec::new()),
        };
        let b = dynamics::crba(model, data, q)?.clone();
        let cm = dynamics::coriolis_matrix(model, data, q, v)?.clone();
        let c = (cm * nalgebra::DVector::from_column_slice(v))
            .as_slice()
            .to_vec();
        let g = dynamics::gravity_torque(model, data, q)?.to_vec();
        let h = match set {
            Some(set) => {
                set.evaluate_with_adot(model, data, q, v)?;
                Some((set.h().to_vec(), set.jacobian().clone(), set.adot().clone()))
            }
            None => None,
        };
        Ok(Numerics {
            scenario,
            nv: model.nv(),
            values,
            jacobians,
            b,
            c,
            g,
            h,
        })
    }

    fn levels(&self) -> Vec<DMatrix<f64>> {
        let Some(stack) = &self.scenario.stack else {
            return Vec::new();
        };
        stack
            .levels()
            .iter()
            .map(|l| stack_rows(l.iter().map(|&t| &self.jacobians[t]), self.nv))
            .collect()
    }

    /// The condition number of the matrix a quantity inverts at this state (J_A of a
    /// projector), 1 for the others.
    fn conditioning(&self, n: &Numeric) -> f64 {
        match n {
            Numeric::Projected(k) => {
                let ja = stack_rows(self.levels()[..*k].iter(), self.nv);
                let sv = ja.singular_values();
                let (hi, lo) = (sv.max(), sv.min());
                if lo > 0.0 { hi / lo } else { f64::INFINITY }
            }
            _ => 1.0,
        }
    }

    fn get(&mut self, n: &Numeric) -> Result<Option<DMatrix<f64>>> {
        Ok(Some(match n {
            Numeric::TaskValue(i) => {
                DMatrix::from_column_slice(self.values[*i].len(), 1, &self.values[*i])
            }
            Numeric::TaskJacobian(i) => self.jacobians[*i].clone(),
            Numeric::DetJe => {
                let je = stack_rows(self.levels().iter(), self.nv);
                DMatrix::from_element(1, 1, je.determinant())
            }
            Numeric::TaskGram(i) => {
                let j = &self.jacobians[*i];
                DMatrix::from_element(1, 1, (j * j.transpose()).determinant())
            }
            Numeric::TaskDet(i) => DMatrix::from_element(1, 1, self.jacobians[*i].determinant()),
            Numeric::Projected(k) => {
                let levels = self.levels();
                let ja = stack_rows(levels[..*k].iter(), self.nv);
                let pinv =
                    ja.clone()
                        .pseudo_inverse(1e-14)
                        .map_err(|e| Error::InvalidArgument {
                            what: "derive check".into(),
                            message: e.to_string(),
                        })?;
                let n = ja.ncols();
                &levels[*k] * (DMatrix::identity(n, n) - pinv * ja)
            }
            Numeric::InertiaMatrix => self.b.clone(),
            Numeric::Coriolis => DMatrix::from_column_slice(self.c.len(), 1, &self.c),
            Numeric::Gravity => DMatrix::from_column_slice(self.g.len(), 1, &self.g),
            Numeric::ConstraintH
            | Numeric::ConstraintA
            | Numeric::ConstraintAdot
            | Numeric::ABAt
            | Numeric::DynamicPinv => {
                let Some((h, a, adot)) = &self.h else {
                    return Ok(None);
                };
                match n {
                    Numeric::ConstraintH => DMatrix::from_column_slice(h.len(), 1, h),
                    Numeric::ConstraintA => a.clone(),
                    Numeric::ConstraintAdot => adot.clone(),
                    _ => {
                        let chol =
                            self.b
                                .clone()
                                .cholesky()
                                .ok_or_else(|| Error::InvalidArgument {
                                    what: "derive check".into(),
                                    message: "B is not positive definite at a check point".into(),
                                })?;
                        let binv_at = chol.solve(&a.transpose());
                        let m = a * &binv_at;
                        if matches!(n, Numeric::ABAt) {
                            m
                        } else {
                            // a state where A loses rank is no test of A_B#: skip it
                            match m.try_inverse() {
                                Some(minv) if minv.iter().all(|x| x.is_finite()) => binv_at * minv,
                                _ => return Ok(None),
                            }
                        }
                    }
                }
            }
            Numeric::None => return Ok(None),
        }))
    }
}

/// `Π_i (largest coefficient of row i)^power`: the size a determinant of those rows (power 1)
/// or of their Gram matrix (power 2) has when it does not vanish.
fn row_scale(m: &Matrix, power: i32) -> f64 {
    (0..m.rows)
        .map(|i| {
            (0..m.cols)
                .map(|j| m.at(i, j).max_coefficient())
                .fold(0.0, f64::max)
                .powi(power)
        })
        .product()
}

/// A determinant whose every coefficient is below 1e-12 of `scale` is a rounding residue of
/// one that vanishes identically (rows dependent at every configuration, as a point's
/// position on a branch moved by fewer joints than it has rows): it is made exactly zero.
fn rounding_to_zero(p: Poly, scale: f64) -> Poly {
    if p.max_coefficient() <= 1e-12 * scale {
        Poly::zero()
    } else {
        p
    }
}

/// The most maximal minors listed in a Cauchy–Binet sum.
const MAX_MINORS: usize = 70;

/// `n` choose `k`.
fn binomial(n: usize, k: usize) -> usize {
    (0..k).fold(1usize, |acc, i| acc.saturating_mul(n - i) / (i + 1))
}

/// The `r × r` minors of an `r × n` matrix (r ≤ n), over the column sets in lexicographic
/// order, or `None` when there are more than [`MAX_MINORS`].
fn maximal_minors(j: &Matrix, symbols: &Symbols, what: &str) -> Result<Option<Vec<Poly>>> {
    let (r, n) = (j.rows, j.cols);
    if r == 0 || r > n || binomial(n, r) > MAX_MINORS {
        return Ok(None);
    }
    let mut minors = Vec::new();
    let mut cols: Vec<usize> = (0..r).collect();
    loop {
        let sub = Matrix {
            rows: r,
            cols: r,
            entries: (0..r)
                .flat_map(|i| cols.iter().map(move |&c| (i, c)))
                .map(|(i, c)| j.at(i, c).clone())
                .collect(),
        };
        minors.push(rounding_to_zero(sub.det(symbols, what)?, row_scale(j, 1)));
        // the next column set
        let Some(i) = (0..r).rev().find(|&i| cols[i] < n - r + i) else {
            break;
        };
        cols[i] += 1;
        for k in i + 1..r {
            cols[k] = cols[k - 1] + 1;
        }
    }
    Ok(Some(minors))
}

/// `Σ m²` as a tree, from the simplified minors.
fn sum_of_squares(minors: &[Tree]) -> Tree {
    let mut items: Vec<Tree> = minors
        .iter()
        .cloned()
        .map(super::simplify::square)
        .collect();
    if items.len() == 1 {
        items.remove(0)
    } else {
        Tree::Sum(items)
    }
}
