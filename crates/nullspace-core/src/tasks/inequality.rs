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
//! | function | f(q) | J |
//! |---|---|---|
//! | [`point_above_plane`] | `n̂ · p(q)` ≥ c, p a point of a frame, n̂ = n/‖n‖ (world) | `n̂ᵀ J_p` |
//! | [`point_distance`] | `‖p(q) − c‖` in `[d_min, d_max]`, c a fixed world point | `uᵀ J_p`, u = (p − c)/‖p − c‖ |
//! | [`position_bounds`] | `p(q)` in the box `[lower, upper]` (world, per component) | `J_p` (3 rows) |
//! | [`joint_limit_margin`] | `q_i` in `[q_min,i + m, q_max,i − m]` | rows of the identity |
//! | [`com_in_polygon`] | `a_i · c_xy(q)` ≤ `b_i`, one row per edge of a convex [`SupportPolygon`] | `a_iᵀ J_com,xy` |
//!
//! The support polygon lies in the world's horizontal plane (z up, gravity along −z): the CoM
//! c is inside it when its ground projection `c_xy = (c_x, c_y)` is on the inner side of every
//! edge, `a_i · c_xy ≤ b_i` with `a_i` the unit outward normal of edge i (vertices v_i, v_{i+1})
//! and `b_i = a_i · v_i` — the static-balance condition of a robot standing on flat ground
//! (the CoM inside the support polygon; e.g. Kajita et al., *Introduction to Humanoid
//! Robotics*, Springer 2014, §3.2). Its rows use the CoM Jacobian
//! ([`kinematics::center_of_mass_jacobian`], `J_com = (1/M) Σ_b m_b J_b(c_b)`).
//!
//! `J_p` is the linear part of the point's LOCAL_WORLD_ALIGNED Jacobian
//! ([`kinematics::point_jacobian`]); the geometric functions need a prior
//! [`kinematics::compute_joint_jacobians`] at q. None allocates.
//!
//! # Examples
//!
//! ```
//! use nalgebra::{DMatrix, Matrix6xX, Vector3};
//! use nullspace::tasks::inequality::point_above_plane;
//! use nullspace::{builtin, kinematics, Data};
//! let model = builtin::load("planar3r-absolute").unwrap();
//! let mut data = Data::new(&model);
//! kinematics::compute_joint_jacobians(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
//! let ee = model.frame_id("ee").unwrap();
//! let (mut j6, mut row) = (Matrix6xX::zeros(3), [0.0; 3]);
//! // stretched along x the tip is at x = 3; keep it at x ≥ 3.5 with K = 2: ẋ ≥ 2 (3.5 − 3)
//! let b = point_above_plane(&model, &mut data, ee, &Vector3::zeros(), &Vector3::x(), 3.5, 2.0, &mut j6, &mut row).unwrap();
//! assert!((b.value - 3.0).abs() < 1e-12 && (b.lo - 1.0).abs() < 1e-12 && b.hi == f64::INFINITY);
//! ```

use crate::data::Data;
use crate::feature::{Feature, FeatureKind};
use crate::kinematics::{self, ReferenceFrame};
use crate::model::{FrameId, Model};
use crate::{Error, Result};
use nalgebra::{DMatrix, Matrix3xX, Matrix6xX, Vector3};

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

fn invalid(what: &str, message: String) -> Error {
    Error::InvalidArgument {
        what: what.into(),
        message,
    }
}

fn check_gain(what: &str, gain: f64) -> Result<()> {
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

/// The world position of `point` (frame coordinates) and its linear Jacobian in `j6`.
fn point_and_jacobian(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point: &Vector3<f64>,
    j6: &mut Matrix6xX<f64>,
) -> Result<Vector3<f64>> {
    kinematics::point_jacobian(
        model,
        data,
        frame,
        point,
        ReferenceFrame::LocalWorldAligned,
        j6,
    )?;
    Ok(kinematics::frame_placement(model, data, frame)?.transform_point(point))
}

fn check_row(what: &str, model: &Model, row: &[f64]) -> Result<()> {
    if row.len() == model.nv() {
        Ok(())
    } else {
        Err(Error::Dimension {
            what: format!("{what} Jacobian row"),
            expected: model.nv(),
            got: row.len(),
        })
    }
}

/// The row of "the point stays on the side of the plane its normal points to":
/// `n̂ · p(q) ≥ offset`, `J = n̂ᵀ J_p`, `lo = K (offset − n̂·p)`, `hi = +∞`.
/// `row` has nv entries; `j6` is a 6×nv scratch.
///
/// # Errors
///
/// A zero or non-finite normal, a non-finite offset, a gain that is not finite and > 0,
/// wrong sizes, an unknown frame.
///
/// ```
/// use nalgebra::{DMatrix, Matrix6xX, Vector3};
/// use nullspace::{builtin, kinematics, Data, tasks::inequality::point_above_plane};
/// let model = builtin::load("ur5").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0, -1.0, 1.0, 0.0, 1.0, 0.0]).unwrap();
/// let tool = model.frame_id("tool0").unwrap();
/// let (mut j6, mut row) = (Matrix6xX::zeros(6), [0.0; 6]);
/// let b = point_above_plane(&model, &mut data, tool, &Vector3::zeros(), &Vector3::z(), 0.0, 10.0, &mut j6, &mut row).unwrap();
/// assert_eq!(b.hi, f64::INFINITY);
/// assert!(point_above_plane(&model, &mut data, tool, &Vector3::zeros(), &Vector3::zeros(), 0.0, 10.0, &mut j6, &mut row).is_err());
/// ```
#[allow(clippy::too_many_arguments)]
pub fn point_above_plane(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point: &Vector3<f64>,
    normal: &Vector3<f64>,
    offset: f64,
    gain: f64,
    j6: &mut Matrix6xX<f64>,
    row: &mut [f64],
) -> Result<RowBounds> {
    const WHAT: &str = "plane task";
    check_gain(WHAT, gain)?;
    check_row(WHAT, model, row)?;
    let norm = normal.norm();
    if !(norm > 0.0) || !norm.is_finite() || !offset.is_finite() {
        return Err(invalid(
            WHAT,
            format!("need a finite nonzero normal and a finite offset, got {normal:?}, {offset}"),
        ));
    }
    let nhat = normal / norm;
    let p = point_and_jacobian(model, data, frame, point, j6)?;
    for (k, r) in row.iter_mut().enumerate() {
        *r = (0..3).map(|c| nhat[c] * j6[(c, k)]).sum();
    }
    Ok(damper(nhat.dot(&p), offset, f64::INFINITY, gain))
}

/// The row of "the distance from the point to a fixed world point `centre` stays in
/// `[min, max]`" (`min = 0` or −∞ for "at most max", `max = +∞` for "at least min"):
/// `J = uᵀ J_p`, u = (p − c)/‖p − c‖.
///
/// # Errors
///
/// `min > max`, NaN bounds, a non-finite centre, a bad gain, wrong sizes, and the point at
/// the centre (the direction u is undefined there: the error says so).
///
/// ```
/// use nalgebra::{DMatrix, Matrix6xX, Vector3};
/// use nullspace::{builtin, kinematics, Data, tasks::inequality::point_distance};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let (mut j6, mut row) = (Matrix6xX::zeros(3), [0.0; 3]);
/// // the tip (3, 0, 0) is 3 m from the origin; keep it within 2.5 m: hi = K (2.5 − 3)
/// let b = point_distance(&model, &mut data, ee, &Vector3::zeros(), &Vector3::zeros(), f64::NEG_INFINITY, 2.5, 1.0, &mut j6, &mut row).unwrap();
/// assert!((b.value - 3.0).abs() < 1e-12 && (b.hi + 0.5).abs() < 1e-12);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn point_distance(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point: &Vector3<f64>,
    centre: &Vector3<f64>,
    min: f64,
    max: f64,
    gain: f64,
    j6: &mut Matrix6xX<f64>,
    row: &mut [f64],
) -> Result<RowBounds> {
    const WHAT: &str = "distance task";
    check_gain(WHAT, gain)?;
    check_row(WHAT, model, row)?;
    if min.is_nan() || max.is_nan() || min > max || centre.iter().any(|x| !x.is_finite()) {
        return Err(invalid(
            WHAT,
            format!("need min ≤ max and a finite centre, got [{min}, {max}], {centre:?}"),
        ));
    }
    let p = point_and_jacobian(model, data, frame, point, j6)?;
    let d = p - centre;
    let dist = d.norm();
    if !(dist > 1e-12) {
        return Err(invalid(
            WHAT,
            format!(
                "the point is at the centre {centre:?} (distance {dist:e}): the direction \
                 of its gradient is undefined"
            ),
        ));
    }
    let u = d / dist;
    for (k, r) in row.iter_mut().enumerate() {
        *r = (0..3).map(|c| u[c] * j6[(c, k)]).sum();
    }
    Ok(damper(dist, min, max, gain))
}

/// The three rows of "the point stays in the world box `[lower, upper]`" (a component with
/// ±∞ bounds on both sides is a free row): `jac` is 3×nv row-major, `out` the bounds of x, y,
/// z.
///
/// # Errors
///
/// NaN bounds or `lower_c > upper_c`, a bad gain, wrong sizes, an unknown frame.
///
/// ```
/// use nalgebra::{DMatrix, Matrix6xX, Vector3};
/// use nullspace::{builtin, kinematics, Data, tasks::inequality::{position_bounds, RowBounds}};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0, 0.0, 0.0]).unwrap();
/// let ee = model.frame_id("ee").unwrap();
/// let mut j6 = Matrix6xX::zeros(3);
/// let (mut jac, mut out) = ([0.0; 9], [RowBounds { value: 0.0, lo: 0.0, hi: 0.0 }; 3]);
/// let inf = f64::INFINITY;
/// position_bounds(&model, &mut data, ee, &Vector3::zeros(), &Vector3::new(-inf, -1.0, -inf),
///     &Vector3::new(2.0, 1.0, inf), 1.0, &mut j6, &mut jac, &mut out).unwrap();
/// assert!((out[0].hi + 1.0).abs() < 1e-12); // x = 3 is 1 m beyond 2: come back at 1 m/s
/// assert_eq!((out[2].lo, out[2].hi), (-inf, inf));
/// ```
#[allow(clippy::too_many_arguments)]
pub fn position_bounds(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    point: &Vector3<f64>,
    lower: &Vector3<f64>,
    upper: &Vector3<f64>,
    gain: f64,
    j6: &mut Matrix6xX<f64>,
    jac: &mut [f64],
    out: &mut [RowBounds; 3],
) -> Result<()> {
    const WHAT: &str = "position bounds task";
    check_gain(WHAT, gain)?;
    let nv = model.nv();
    if jac.len() != 3 * nv {
        return Err(Error::Dimension {
            what: format!("{WHAT} Jacobian (3 × nv)"),
            expected: 3 * nv,
            got: jac.len(),
        });
    }
    for c in 0..3 {
        if lower[c].is_nan() || upper[c].is_nan() || lower[c] > upper[c] {
            return Err(invalid(
                WHAT,
                format!(
                    "component {c}: need lower ≤ upper, got [{}, {}]",
                    lower[c], upper[c]
                ),
            ));
        }
    }
    let p = point_and_jacobian(model, data, frame, point, j6)?;
    for c in 0..3 {
        for k in 0..nv {
            jac[c * nv + k] = j6[(c, k)];
        }
        out[c] = damper(p[c], lower[c], upper[c], gain);
    }
    Ok(())
}

/// The rows of "every coordinate stays at least `margin` away from its limits":
/// `K (q_min,i + m − q_i) ≤ q̇_i ≤ K (q_max,i − m − q_i)`, one identity row per coordinate
/// (an infinite limit gives an infinite side). `jac` is n×n row-major, n = `q.len()`.
///
/// # Errors
///
/// Lengths that differ, a non-finite q, a negative or non-finite margin, a bad gain, or
/// limits closer than 2·margin (named by coordinate).
///
/// ```
/// use nullspace::tasks::inequality::{joint_limit_margin, RowBounds};
/// let (mut jac, mut out) = ([0.0; 4], [RowBounds { value: 0.0, lo: 0.0, hi: 0.0 }; 2]);
/// joint_limit_margin(&[0.9, 0.0], &[-1.0, f64::NEG_INFINITY], &[1.0, f64::INFINITY], 0.2, 5.0,
///     &mut jac, &mut out).unwrap();
/// assert!((out[0].hi - 5.0 * (0.8 - 0.9)).abs() < 1e-12); // inside the margin: move back
/// assert_eq!(out[1].lo, f64::NEG_INFINITY);
/// assert_eq!(jac, [1.0, 0.0, 0.0, 1.0]);
/// ```
pub fn joint_limit_margin(
    q: &[f64],
    q_min: &[f64],
    q_max: &[f64],
    margin: f64,
    gain: f64,
    jac: &mut [f64],
    out: &mut [RowBounds],
) -> Result<()> {
    const WHAT: &str = "joint limits task";
    check_gain(WHAT, gain)?;
    let n = q.len();
    if q_min.len() != n || q_max.len() != n || out.len() != n || jac.len() != n * n {
        return Err(invalid(
            WHAT,
            format!(
                "q has {n} entries: need q_min, q_max and the bounds with {n} and the \
                 Jacobian with {} (got {}, {}, {}, {})",
                n * n,
                q_min.len(),
                q_max.len(),
                out.len(),
                jac.len()
            ),
        ));
    }
    if !(margin >= 0.0) || !margin.is_finite() {
        return Err(invalid(
            WHAT,
            format!("the margin must be finite and ≥ 0, got {margin}"),
        ));
    }
    for i in 0..n {
        let (lo, hi) = (q_min[i] + margin, q_max[i] - margin);
        if !q[i].is_finite() || lo.is_nan() || hi.is_nan() || lo > hi {
            return Err(invalid(
                WHAT,
                format!(
                    "coordinate {i}: q = {}, limits [{}, {}] with margin {margin} leave no room",
                    q[i], q_min[i], q_max[i]
                ),
            ));
        }
        for k in 0..n {
            jac[i * n + k] = if i == k { 1.0 } else { 0.0 };
        }
        out[i] = damper(q[i], lo, hi, gain);
    }
    Ok(())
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

/// The rows of "the CoM's ground projection stays inside the support polygon": per edge i,
/// `−∞ ≤ a_iᵀ J_com,xy q̇ ≤ K (b_i − a_i · c_xy)`. `j3` is a 3×nv scratch, `jac` is
/// edges×nv row-major, `out` has one entry per edge. Needs a prior
/// [`kinematics::compute_joint_jacobians`] at q; does not allocate.
///
/// # Errors
///
/// A bad gain, wrong sizes, a model without mass.
///
/// ```
/// use nalgebra::Matrix3xX;
/// use nullspace::{builtin, kinematics, Data};
/// use nullspace::tasks::inequality::{com_in_polygon, RowBounds, SupportPolygon};
/// let model = builtin::load("planar3r-absolute").unwrap();
/// let mut data = Data::new(&model);
/// kinematics::compute_joint_jacobians(&model, &mut data, &[0.0; 3]).unwrap();
/// // the stretched arm's CoM is at x ≈ 1.09 m; a square around the origin does not hold it
/// let square = SupportPolygon::new(&[[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]], "sq").unwrap();
/// let (mut j3, mut jac) = (Matrix3xX::zeros(3), [0.0; 12]);
/// let mut out = [RowBounds { value: 0.0, lo: 0.0, hi: 0.0 }; 4];
/// com_in_polygon(&model, &mut data, &square, 2.0, &mut j3, &mut jac, &mut out).unwrap();
/// assert!(out[1].hi < 0.0); // the edge x ≤ 1 asks the CoM back
/// assert_eq!(out[1].lo, f64::NEG_INFINITY);
/// ```
pub fn com_in_polygon(
    model: &Model,
    data: &mut Data,
    polygon: &SupportPolygon,
    gain: f64,
    j3: &mut Matrix3xX<f64>,
    jac: &mut [f64],
    out: &mut [RowBounds],
) -> Result<()> {
    const WHAT: &str = "com_polygon task";
    check_gain(WHAT, gain)?;
    let (nv, m) = (model.nv(), polygon.edges());
    if jac.len() != m * nv || out.len() != m || j3.ncols() != nv {
        return Err(invalid(
            WHAT,
            format!(
                "{m} edges, nv = {nv}: need a Jacobian of {} entries, {m} bounds and a 3×{nv} \
                 scratch (got {}, {}, 3×{})",
                m * nv,
                jac.len(),
                out.len(),
                j3.ncols()
            ),
        ));
    }
    if !(model.total_mass() > 0.0) {
        return Err(invalid(
            WHAT,
            "the model has no mass: its centre of mass is undefined".into(),
        ));
    }
    kinematics::center_of_mass_jacobian(model, data, j3)?;
    let c = kinematics::center_of_mass(model, data)?;
    let rows = jac.chunks_exact_mut(nv.max(1));
    for (((a, b), o), row) in polygon
        .normals
        .iter()
        .zip(&polygon.offsets)
        .zip(out.iter_mut())
        .zip(rows)
    {
        for (k, x) in row.iter_mut().enumerate() {
            *x = a[0] * j3[(0, k)] + a[1] * j3[(1, k)];
        }
        *o = damper(a[0] * c[0] + a[1] * c[1], f64::NEG_INFINITY, *b, gain);
    }
    Ok(())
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

    /// One entry per inequality task of `layout`: the rows of its feature, for the
    /// [`crate::redundancy::hqp_tasks::InequalityKind::Feature`] ones.
    pub(crate) fn of_layout(
        model: &Model,
        layout: &crate::redundancy::hqp_tasks::HqpLayout,
    ) -> Result<Vec<Option<Self>>> {
        use crate::redundancy::hqp_tasks::InequalityKind;
        layout
            .inequalities
            .iter()
            .map(|t| match &t.kind {
                InequalityKind::Feature(b) => {
                    let what = format!("task '{}'", t.name);
                    check_gain(&what, t.gain)?;
                    let f = b.feature.build(model, model.parameters(), &what)?;
                    if let FeatureKind::Joint(j) = &f {
                        j.check_bounded(model, &what)?;
                    }
                    if b.lower.len() != f.dim() || b.upper.len() != f.dim() {
                        return Err(Error::Dimension {
                            what: format!("{what} bounds"),
                            expected: f.dim(),
                            got: b.lower.len().min(b.upper.len()),
                        });
                    }
                    Ok(Some(BoundedRows::new(model, f)))
                }
                InequalityKind::PositionBounds(_)
                | InequalityKind::Plane(_)
                | InequalityKind::Distance(_)
                | InequalityKind::JointLimits(_)
                | InequalityKind::ComPolygon(_) => Ok(None),
            })
            .collect()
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
