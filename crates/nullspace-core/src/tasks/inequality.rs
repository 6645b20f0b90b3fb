//! Inequality task rows from geometry, at the velocity level, for the hierarchical QP
//! ([`crate::redundancy::hqp`]).
//!
//! A task value `f(q)` that must stay in `[f_min, f_max]` becomes, for one control step, a row
//! `lo ≤ J q̇ ≤ hi` with `J = ∂f/∂q` and, for a gain K > 0 (1/s),
//!
//! ```text
//! K (f_min − f(q)) ≤ J q̇ ≤ K (f_max − f(q))
//! ```
//!
//! so that `d/dt (f − f_min) ≥ −K (f − f_min)`: the value may approach its bound at most
//! exponentially and, when it is outside, the row asks it back at rate K (the velocity
//! damper of Faverjon & Tournassoud, ICRA 1987, and the inequality tasks of Kanoun,
//! Lamiraux & Wieber, T-RO 2011; with K = 1/T, T the sample time, it is the one-step
//! linearised `f(q + q̇ T) ≥ f_min`, the same form as the velocity box of
//! [`crate::redundancy::bounds`]). An infinite `f_min` or `f_max` gives an infinite side.
//!
//! Every inequality row is a feature ([`crate::feature`]) with bounds, evaluated by
//! [`BoundedRows`]; the HQP's task kinds ([`crate::redundancy::hqp_tasks`]) are these
//! features:
//!
//! | task | feature f(q) | bounds | J |
//! |---|---|---|---|
//! | plane | a point along the unit normal, `n̂ · p(q)` ([`crate::feature::projected`]) | `[c, +∞)` | `n̂ᵀ J_p` |
//! | distance | `‖p(q) − c‖`, c a fixed world point ([`crate::feature::distance`]) | `[d_min, d_max]` | `uᵀ J_p`, u = (p − c)/‖p − c‖ |
//! | position bounds | chosen world components of `p(q)` ([`crate::feature::point`]) | the box `[lower, upper]` | rows of `J_p` |
//! | joint limits | every coordinate `q_i` ([`crate::feature::joint`]) | `[q_min,i + m, q_max,i − m]` | rows of the identity |
//! | CoM polygon | `a_i · c(q)` per edge, the CoM along the edges' outward normals `(a_i, 0)` | `(−∞, b_i]` | `a_iᵀ J_com,xy` |
//!
//! The support polygon lies in the world's horizontal plane (z up, gravity along −z): the CoM
//! c is inside it when its ground projection `c_xy = (c_x, c_y)` is on the inner side of every
//! edge, `a_i · c_xy ≤ b_i` with `a_i` the unit outward normal of edge i (vertices v_i, v_{i+1})
//! and `b_i = a_i · v_i` — the static-balance condition of a robot standing on flat ground
//! (the CoM inside the support polygon; e.g. Kajita et al., *Introduction to Humanoid
//! Robotics*, Springer 2014, §3.2). Its rows use the CoM Jacobian
//! ([`crate::kinematics::center_of_mass_jacobian`], `J_com = (1/M) Σ_b m_b J_b(c_b)`).
//!
//! `J_p` is the linear part of the point's LOCAL_WORLD_ALIGNED Jacobian
//! ([`crate::kinematics::point_jacobian`]); the rows need a prior
//! [`crate::kinematics::compute_joint_jacobians`] at q. Their evaluation does not allocate.
//!
//! # Examples
//!
//! ```
//! use nalgebra::Vector3;
//! use nullspace::feature::{FeatureKind, point::Point, projected::{Projected, Selection}};
//! use nullspace::tasks::inequality::BoundedRows;
//! use nullspace::{builtin, kinematics, Data};
//! let model = builtin::load("planar3r-absolute").unwrap();
//! let mut data = Data::new(&model);
//! kinematics::compute_joint_jacobians(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
//! let tip = Point::new(&model, model.frame_id("ee").unwrap(), Vector3::zeros());
//! let along_x = Selection::Directions { directions: vec![Vector3::x()], origin: Vector3::zeros() };
//! let plane = Projected::new(&model, FeatureKind::Point(tip), along_x);
//! let mut rows = BoundedRows::new(&model, FeatureKind::Projected(plane));
//! // stretched along x the tip is at x = 3; keep it at x ≥ 3.5 with K = 2: ẋ ≥ 2 (3.5 − 3)
//! rows.evaluate(&model, &mut data, &[0.0; 3], &[3.5], &[f64::INFINITY], 2.0).unwrap();
//! let (_, b) = rows.row(0).unwrap();
//! assert!((b.value - 3.0).abs() < 1e-12 && (b.lo - 1.0).abs() < 1e-12 && b.hi == f64::INFINITY);
//! ```

use crate::data::Data;
use crate::feature::{Feature, FeatureKind};
use crate::model::Model;
use crate::{Error, Result};
use nalgebra::DMatrix;

/// The value and velocity bounds of one inequality row (its Jacobian row is written by the
/// function that returns it).
///
/// # Examples
///
/// ```
/// let b = nullspace::tasks::inequality::RowBounds { value: 1.0, lo: -2.0, hi: f64::INFINITY };
/// assert!(b.lo <= b.hi);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowBounds {
    /// f(q).
    pub value: f64,
    /// `K (f_min − f(q))` (−∞ when unbounded below).
    pub lo: f64,
    /// `K (f_max − f(q))` (+∞ when unbounded above).
    pub hi: f64,
}

/// A value outside its domain (a gain, a bound, a degenerate polygon), naming `what`.
fn invalid(what: &str, message: String) -> Error {
    Error::OutOfRange {
        what: what.into(),
        message,
    }
}

pub(crate) fn check_gain(what: &str, gain: f64) -> Result<()> {
    if gain.is_finite() && gain > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            what,
            format!("the gain must be finite and > 0, got {gain}"),
        ))
    }
}

/// `K (min − v)` and `K (max − v)`, infinite sides kept infinite.
fn damper(value: f64, min: f64, max: f64, gain: f64) -> RowBounds {
    let side = |b: f64| if b.is_finite() { gain * (b - value) } else { b };
    RowBounds {
        value,
        lo: side(min),
        hi: side(max),
    }
}

/// A convex polygon in the world's horizontal plane, as its edges: `a_i · p ≤ b_i` for every
/// edge i, `a_i` the unit outward normal (see the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::tasks::inequality::SupportPolygon;
/// let foot = SupportPolygon::new(&[[-0.1, -0.05], [0.15, -0.05], [0.15, 0.05], [-0.1, 0.05]], "foot").unwrap();
/// assert_eq!(foot.edges(), 4);
/// assert!(foot.contains([0.0, 0.0]) && !foot.contains([0.2, 0.0]));
/// assert!(SupportPolygon::new(&[[0.0, 0.0], [1.0, 0.0]], "foot").is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SupportPolygon {
    /// The vertices as given (counter-clockwise or clockwise).
    pub vertices: Vec<[f64; 2]>,
    /// Unit outward normal of edge i (from vertex i to vertex i + 1).
    pub normals: Vec<[f64; 2]>,
    /// `a_i · v_i` of edge i.
    pub offsets: Vec<f64>,
}

impl SupportPolygon {
    /// The polygon with these vertices in order (either orientation); `what` names it in
    /// errors (e.g. `task 'balance' vertices`).
    ///
    /// # Errors
    ///
    /// Fewer than 3 vertices, a non-finite coordinate, two consecutive vertices closer than
    /// 1e-9 m, three consecutive vertices on a line, a polygon that is not convex (turns
    /// both ways, or winds around more than once); each names `what` and the vertex.
    ///
    /// ```
    /// use nullspace::tasks::inequality::SupportPolygon;
    /// // a dart (concave at vertex 4)
    /// let e = SupportPolygon::new(&[[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [0.5, 1.0]], "feet").unwrap_err();
    /// assert!(e.to_string().contains("feet") && e.to_string().contains("convex"), "{e}");
    /// ```
    pub fn new(vertices: &[[f64; 2]], what: &str) -> Result<Self> {
        let n = vertices.len();
        if n < 3 {
            return Err(invalid(
                what,
                format!("a support polygon needs at least 3 vertices [x, y], got {n}"),
            ));
        }
        if let Some((i, v)) = vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !v.iter().all(|x| x.is_finite()))
        {
            return Err(invalid(
                what,
                format!("vertex {}: {v:?} is not finite", i + 1),
            ));
        }
        let vertex = |i: usize| vertices.get(i % n).copied().unwrap_or([0.0; 2]);
        for i in 0..n {
            let (a, b) = (vertex(i), vertex(i + 1));
            if !((b[0] - a[0]).hypot(b[1] - a[1]) > 1e-9) {
                return Err(invalid(
                    what,
                    format!(
                        "vertices {} and {} coincide ({a:?}, {b:?}): a degenerate polygon",
                        i + 1,
                        (i + 1) % n + 1
                    ),
                ));
            }
        }
        let (mut turn, mut winding) = (0.0f64, 0.0f64);
        for i in 0..n {
            let (a, b, c) = (vertex(i), vertex(i + 1), vertex(i + 2));
            let (e1, e2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
            let (l1, l2) = (e1[0].hypot(e1[1]), e2[0].hypot(e2[1]));
            let (cross, dot) = (e1[0] * e2[1] - e1[1] * e2[0], e1[0] * e2[0] + e1[1] * e2[1]);
            if cross.abs() <= 1e-9 * l1 * l2 {
                return Err(invalid(
                    what,
                    format!(
                        "vertices {}, {}, {} are on a line (a degenerate polygon): drop the \
                         middle one",
                        i + 1,
                        (i + 1) % n + 1,
                        (i + 2) % n + 1
                    ),
                ));
            }
            if turn != 0.0 && cross.signum() != turn {
                return Err(invalid(
                    what,
                    format!(
                        "the polygon is not convex: it turns the other way at vertex {}",
                        (i + 1) % n + 1
                    ),
                ));
            }
            turn = cross.signum();
            // the exterior angle at vertex i + 1; a convex polygon's sum to 2π
            winding += cross.atan2(dot).abs();
        }
        if winding > 2.0 * std::f64::consts::PI + 1e-6 {
            return Err(invalid(
                what,
                "the polygon is not convex: its edges wind around more than once (a star)".into(),
            ));
        }
        let mut normals = Vec::with_capacity(n);
        let mut offsets = Vec::with_capacity(n);
        for i in 0..n {
            let (a, b) = (vertex(i), vertex(i + 1));
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy);
            // counter-clockwise (turn > 0): the outward normal is the edge turned clockwise
            let nrm = if turn > 0.0 {
                [dy / len, -dx / len]
            } else {
                [-dy / len, dx / len]
            };
            normals.push(nrm);
            offsets.push(nrm[0] * a[0] + nrm[1] * a[1]);
        }
        Ok(SupportPolygon {
            vertices: vertices.to_vec(),
            normals,
            offsets,
        })
    }

    /// Number of edges (= vertices).
    ///
    /// ```
    /// let t = nullspace::tasks::inequality::SupportPolygon::new(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], "t").unwrap();
    /// assert_eq!(t.edges(), 3);
    /// ```
    pub fn edges(&self) -> usize {
        self.normals.len()
    }

    /// The largest `a_i · p − b_i` over the edges: ≤ 0 inside, the distance outside an edge.
    ///
    /// ```
    /// let t = nullspace::tasks::inequality::SupportPolygon::new(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], "t").unwrap();
    /// assert!((t.violation([0.5, -0.25]) - 0.25).abs() < 1e-12);
    /// ```
    pub fn violation(&self, p: [f64; 2]) -> f64 {
        self.normals
            .iter()
            .zip(&self.offsets)
            .map(|(a, b)| a[0] * p[0] + a[1] * p[1] - b)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// `p` inside or on the boundary.
    ///
    /// ```
    /// let t = nullspace::tasks::inequality::SupportPolygon::new(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], "t").unwrap();
    /// assert!(t.contains([0.2, 0.2]) && !t.contains([1.0, 1.0]));
    /// ```
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.violation(p) <= 0.0
    }
}

/// The rows `K (f_min − f) ≤ J q̇ ≤ K (f_max − f)` of any feature ([`crate::feature`]) within
/// bounds, with the feature built once and its workspace (J is stored transposed, one
/// column per row, so that a row is a contiguous slice).
///
/// ```
/// use nullspace::feature::{FeatureKind, joint::Joint};
/// use nullspace::tasks::inequality::BoundedRows;
/// use nullspace::{builtin, Data};
/// let model = builtin::load("rp-line").unwrap();
/// let mut rows = BoundedRows::new(&model, FeatureKind::Joint(Joint { coordinates: vec![1] }));
/// rows.evaluate(&model, &mut Data::new(&model), &[0.0, 0.5], &[0.0], &[1.0], 2.0).unwrap();
/// let (a, b) = rows.row(0).unwrap();
/// assert_eq!((a, b.lo, b.hi), (&[0.0, 1.0][..], -1.0, 1.0));
/// ```
#[derive(Debug, Clone)]
pub struct BoundedRows {
    feature: FeatureKind,
    value: Vec<f64>,
    jacobian: DMatrix<f64>,
    transposed: DMatrix<f64>,
    bounds: Vec<RowBounds>,
}

impl BoundedRows {
    /// Rows of `feature` on `model`.
    ///
    /// ```
    /// use nullspace::feature::{FeatureKind, joint::Joint};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let rows = nullspace::tasks::inequality::BoundedRows::new(&model, FeatureKind::Joint(Joint { coordinates: vec![0, 1] }));
    /// assert_eq!(rows.rows(), 2);
    /// ```
    pub fn new(model: &Model, feature: FeatureKind) -> Self {
        let m = feature.dim();
        let zero = RowBounds {
            value: 0.0,
            lo: 0.0,
            hi: 0.0,
        };
        BoundedRows {
            feature,
            value: vec![0.0; m],
            jacobian: DMatrix::zeros(m, model.nv()),
            transposed: DMatrix::zeros(model.nv(), m),
            bounds: vec![zero; m],
        }
    }

    /// Its number of rows.
    ///
    /// ```
    /// use nullspace::feature::{FeatureKind, joint::Joint};
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// assert_eq!(nullspace::tasks::inequality::BoundedRows::new(&model, FeatureKind::Joint(Joint { coordinates: vec![0] })).rows(), 1);
    /// ```
    pub fn rows(&self) -> usize {
        self.value.len()
    }

    /// Evaluates the rows at q (the joint Jacobians of `data` must be those at q) with
    /// bounds `lower`, `upper` (one per row, ±∞ for open sides) and gain K > 0.
    ///
    /// # Errors
    ///
    /// Bounds of the wrong length, a gain that is not finite and > 0, errors of the feature.
    pub fn evaluate(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        lower: &[f64],
        upper: &[f64],
        gain: f64,
    ) -> Result<()> {
        check_gain("bounded feature", gain)?;
        let m = self.value.len();
        crate::error::check_length("lower bounds", m, lower.len())?;
        crate::error::check_length("upper bounds", m, upper.len())?;
        if lower.iter().chain(upper).any(|x| x.is_nan()) {
            return Err(invalid("bounded feature", "a bound is NaN".into()));
        }
        self.feature.value(model, data, q, &mut self.value)?;
        let shape = self.jacobian.shape();
        self.feature
            .jacobian(model, data, q, self.jacobian.view_mut((0, 0), shape))?;
        self.jacobian.transpose_to(&mut self.transposed);
        for (r, b) in self.bounds.iter_mut().enumerate() {
            *b = damper(self.value[r], lower[r], upper[r], gain);
        }
        Ok(())
    }

    /// Row r of the last evaluation: its Jacobian row (nv entries) and bounds.
    pub fn row(&self, r: usize) -> Option<(&[f64], RowBounds)> {
        let n = self.transposed.nrows();
        let a = self.transposed.as_slice().get(r * n..(r + 1) * n)?;
        Some((a, *self.bounds.get(r)?))
    }
}
