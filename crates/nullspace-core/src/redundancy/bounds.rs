//! Joint limits as the box a control step may use.
//!
//! A controller that commands q̇ (or q̈) for one sample time T must keep the joints inside
//! their position, velocity and acceleration limits. The limits become a box on the command:
//!
//! * **Velocity level** (Flacco, De Luca & Khatib, ICRA 2012, eq. (3)): with position limits
//!   `[q_min, q_max]` and velocity limits `[q̇_min, q̇_max]`,
//!
//!   ```text
//!   max(q̇_min, (q_min − q)/T) ≤ q̇ ≤ min(q̇_max, (q_max − q)/T)
//!   ```
//!
//!   so that `q + q̇ T` stays inside the position limits.
//! * **Acceleration level** (Flacco, De Luca & Khatib, *Control of redundant robots under hard
//!   joint constraints: Saturation in the Null Space*, IEEE T-RO 31(3), 2015, §II): with
//!   acceleration limits `[−A, A]`, the velocity is further bounded so that the joint can
//!   still stop before its position limit braking at A. The paper writes this in continuous
//!   time as `q̇ ≤ √(2A(q_max − q))`, `q̇ ≥ −√(2A(q − q_min))`; imposed on the state of the next
//!   sample, `q⁺ = q + q̇T + q̈T²/2`, `q̇⁺ = q̇ + q̈T` (exact for a constant q̈ over the step),
//!   `q̇⁺² ≤ 2A(q⁺ − q_min)` solves to
//!
//!   ```text
//!   V̄_min = max(q̇_min, (AT − √(A²T² + 8A(q − q_min + q̇T/2))) / 2)
//!   V̄_max = min(q̇_max, (√(A²T² + 8A(q_max − q − q̇T/2)) − AT) / 2)
//!   ```
//!
//!   (with the paper's continuous-time form, a joint braking at A from one sample to the next
//!   overshoots the bound of the next sample and the box below becomes empty; with this form
//!   braking at A always satisfies it, so a state that satisfies it stays viable). The
//!   acceleration box combines the three levels (`q⁺` inside the position limits, `q̇⁺` inside
//!   `[V̄_min, V̄_max]`, q̈ inside ±A):
//!
//!   ```text
//!   max(2(q_min − q − q̇T)/T², (V̄_min − q̇)/T, −A) ≤ q̈ ≤ min(2(q_max − q − q̇T)/T², (V̄_max − q̇)/T, A)
//!   ```
//!
//! Infinite limits are allowed (a continuous joint has no position limit: pass ±∞; an
//! infinite acceleration limit A drops the braking bound, `V̄ = q̇_max`, and the ±A clamp).
//! When a
//! state is already outside what the limits allow (a joint beyond its position limit, or too
//! fast to stop), the two bounds cross; the box then collapses to the single value that moves
//! the joint back hardest (the violated side's bound, clamped to the velocity or
//! acceleration limit), and the number of such joints is returned so that the caller can
//! report it. Neither function allocates.

use crate::error::{check_finite, check_length};
use crate::{Error, Model, Result};

/// Position and velocity (and optional acceleration) limits of n joints, as plain slices.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::bounds::JointLimitsView;
/// let limits = JointLimitsView {
///     q_min: &[-1.0], q_max: &[1.0], v_min: &[-2.0], v_max: &[2.0], a_max: Some(&[10.0]),
/// };
/// assert_eq!(limits.len(), 1);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct JointLimitsView<'a> {
    /// Lower position limits (−∞ for none).
    pub q_min: &'a [f64],
    /// Upper position limits (+∞ for none).
    pub q_max: &'a [f64],
    /// Lower velocity limits (≤ 0).
    pub v_min: &'a [f64],
    /// Upper velocity limits (≥ 0).
    pub v_max: &'a [f64],
    /// Acceleration limits A (the box ±A), needed by [`acceleration_box`].
    pub a_max: Option<&'a [f64]>,
}

impl JointLimitsView<'_> {
    /// Number of joints.
    ///
    /// ```
    /// use nullspace::redundancy::bounds::JointLimitsView;
    /// let l = JointLimitsView { q_min: &[0.0; 2], q_max: &[1.0; 2], v_min: &[-1.0; 2], v_max: &[1.0; 2], a_max: None };
    /// assert_eq!(l.len(), 2);
    /// ```
    pub fn len(&self) -> usize {
        self.q_min.len()
    }

    /// True when there are no joints.
    ///
    /// ```
    /// use nullspace::redundancy::bounds::JointLimitsView;
    /// let l = JointLimitsView { q_min: &[], q_max: &[], v_min: &[], v_max: &[], a_max: None };
    /// assert!(l.is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.q_min.is_empty()
    }

    fn check(&self, n: usize) -> Result<()> {
        check_length("q_max", n, self.q_max.len())?;
        check_length("v_min", n, self.v_min.len())?;
        check_length("v_max", n, self.v_max.len())?;
        for j in 0..n {
            let (lo, hi) = (self.q_min[j], self.q_max[j]);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(invalid("position limits", j, "q_min ≤ q_max, not NaN"));
            }
            if !(self.v_min[j] <= 0.0) || !(self.v_max[j] >= 0.0) {
                return Err(invalid("velocity limits", j, "v_min ≤ 0 ≤ v_max"));
            }
        }
        if let Some(a) = self.a_max {
            check_length("a_max", n, a.len())?;
            if let Some(j) = a.iter().position(|x| !(*x > 0.0)) {
                return Err(invalid("acceleration limits", j, "a_max > 0"));
            }
        }
        Ok(())
    }
}

fn invalid(what: &str, joint: usize, need: &str) -> Error {
    Error::out_of_range(format!("{what} of joint {joint}"), format!("need {need}"))
}

fn check_step(t: f64) -> Result<()> {
    if t > 0.0 && t.is_finite() {
        Ok(())
    } else {
        Err(Error::out_of_range(
            "sample time T",
            format!("must be positive and finite, got {t}"),
        ))
    }
}

/// Resolves a crossed box to the value that moves back hardest (see the module docs).
fn resolve(lo: &mut f64, hi: &mut f64, toward_upper_violated: bool, limit_lo: f64, limit_hi: f64) {
    let v = if toward_upper_violated { *hi } else { *lo };
    let v = v.clamp(limit_lo, limit_hi);
    *lo = v;
    *hi = v;
}

/// The velocity box `max(q̇_min, (q_min − q)/T) ≤ q̇ ≤ min(q̇_max, (q_max − q)/T)` (module
/// docs), written into `lo` and `hi`. Returns the number of joints whose box had to be
/// collapsed because q is outside its position limits and cannot return within one step.
///
/// # Errors
///
/// Wrong lengths, non-finite q, T ≤ 0, inconsistent limits.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::bounds::{velocity_box, JointLimitsView};
/// let l = JointLimitsView { q_min: &[-1.0], q_max: &[1.0], v_min: &[-2.0], v_max: &[2.0], a_max: None };
/// let (mut lo, mut hi) = ([0.0], [0.0]);
/// // 0.05 rad from the upper limit, T = 0.1 s: at most 0.5 rad/s upwards
/// velocity_box(&l, &[0.95], 0.1, &mut lo, &mut hi).unwrap();
/// assert_eq!(lo[0], -2.0);
/// assert!((hi[0] - 0.5).abs() < 1e-12);
/// ```
pub fn velocity_box(
    limits: &JointLimitsView<'_>,
    q: &[f64],
    t: f64,
    lo: &mut [f64],
    hi: &mut [f64],
) -> Result<usize> {
    let n = limits.len();
    limits.check(n)?;
    check_length("q", n, q.len())?;
    check_finite("q", q)?;
    check_length("lo", n, lo.len())?;
    check_length("hi", n, hi.len())?;
    check_step(t)?;
    let mut collapsed = 0;
    for j in 0..n {
        lo[j] = limits.v_min[j].max((limits.q_min[j] - q[j]) / t);
        hi[j] = limits.v_max[j].min((limits.q_max[j] - q[j]) / t);
        if lo[j] > hi[j] {
            collapsed += 1;
            let above = q[j] > limits.q_max[j];
            resolve(
                &mut lo[j],
                &mut hi[j],
                above,
                limits.v_min[j],
                limits.v_max[j],
            );
        }
    }
    Ok(collapsed)
}

/// The acceleration box of Flacco, De Luca & Khatib (T-RO 2015, §II; module docs) at the
/// state (q, q̇), written into `lo` and `hi`. Needs `limits.a_max`. Returns the number of
/// joints whose box had to be collapsed (the state cannot stop before its limit).
///
/// # Errors
///
/// Wrong lengths, non-finite state, T ≤ 0, missing or non-positive acceleration limits.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::bounds::{acceleration_box, JointLimitsView};
/// let l = JointLimitsView { q_min: &[-1.0], q_max: &[1.0], v_min: &[-2.0], v_max: &[2.0], a_max: Some(&[10.0]) };
/// let (mut lo, mut hi) = ([0.0], [0.0]);
/// acceleration_box(&l, &[0.0], &[0.0], 0.01, &mut lo, &mut hi).unwrap();
/// assert_eq!((lo[0], hi[0]), (-10.0, 10.0)); // far from every limit: ±A
/// // moving up at 1.9 rad/s, 0.2 rad below the limit: must brake (√(2·10·0.2) = 2 < 1.9 + 10·0.01)
/// acceleration_box(&l, &[0.8], &[1.9], 0.01, &mut lo, &mut hi).unwrap();
/// assert!(hi[0] < 10.0 && hi[0] > -10.0);
/// ```
pub fn acceleration_box(
    limits: &JointLimitsView<'_>,
    q: &[f64],
    qdot: &[f64],
    t: f64,
    lo: &mut [f64],
    hi: &mut [f64],
) -> Result<usize> {
    let n = limits.len();
    limits.check(n)?;
    let Some(a_max) = limits.a_max else {
        return Err(Error::Unsupported {
            what: "acceleration limits".into(),
            message: "the acceleration box needs a_max (see ModelLimits::with_acceleration)".into(),
        });
    };
    for (what, v) in [("q", q), ("qdot", qdot)] {
        check_length(what, n, v.len())?;
        check_finite(what, v)?;
    }
    check_length("lo", n, lo.len())?;
    check_length("hi", n, hi.len())?;
    check_step(t)?;
    let mut collapsed = 0;
    for j in 0..n {
        let a = a_max[j];
        let (qmin, qmax) = (limits.q_min[j], limits.q_max[j]);
        let drift = q[j] + qdot[j] * t;
        // q̇⁺² ≤ 2A(q⁺ − q_min) at the next sample, solved for q̇⁺ (module docs)
        let (v_lo, v_hi) = if a.is_finite() {
            let at = a * t;
            let disc_lo = at * at + 8.0 * a * (q[j] - qmin + 0.5 * qdot[j] * t);
            let disc_hi = at * at + 8.0 * a * (qmax - q[j] - 0.5 * qdot[j] * t);
            (
                limits.v_min[j].max(0.5 * (at - disc_lo.max(0.0).sqrt())),
                limits.v_max[j].min(0.5 * (disc_hi.max(0.0).sqrt() - at)),
            )
        } else {
            // no acceleration limit: any velocity can be stopped within a step
            (limits.v_min[j], limits.v_max[j])
        };
        lo[j] = (2.0 * (qmin - drift) / (t * t))
            .max((v_lo - qdot[j]) / t)
            .max(-a);
        hi[j] = (2.0 * (qmax - drift) / (t * t))
            .min((v_hi - qdot[j]) / t)
            .min(a);
        if lo[j] > hi[j] {
            let scale = if a.is_finite() {
                a
            } else {
                lo[j].abs().max(hi[j].abs()).max(1.0)
            };
            if lo[j] - hi[j] <= 1e-9 * scale {
                // a state exactly on the braking curve, crossed by rounding
                hi[j] = lo[j];
            } else {
                collapsed += 1;
                resolve(&mut lo[j], &mut hi[j], qdot[j] > 0.0, -a, a);
            }
        }
    }
    Ok(collapsed)
}

/// A model's joint limits in its generalized coordinates q, owned (built once, before a
/// control loop): position and velocity limits from URDF `<limit>` / the TOML format, and
/// acceleration limits given as data (URDF has none: the TOML format's
/// `limits.acceleration`, a scenario's `[limits]`, `--limits`; [`crate::model::limits`]).
///
/// Coordinate i takes the limits of the joint θ_r = q_i (the row of T equal to e_iᵀ, θ0_r =
/// 0): with joint coordinates that is every joint, and a mimic joint's limits are its
/// leader's business (they are not checked). A coordinate no joint equals (absolute link
/// angles, custom maps) has no limits (±∞); [`ModelLimits::unlimited`] lists them.
///
/// # Examples
///
/// ```
/// use nullspace::redundancy::bounds::{velocity_box, ModelLimits};
/// let model = nullspace::builtin::load("panda").unwrap();
/// let limits = ModelLimits::from_model(&model).with_acceleration(vec![15.0; model.nv()]).unwrap();
/// assert_eq!(limits.q_max[0], 2.8973); // panda_joint1 in the URDF
/// assert_eq!(limits.v_max[0], 2.175);
/// let (mut lo, mut hi) = (vec![0.0; model.nv()], vec![0.0; model.nv()]);
/// let q = vec![0.0; model.nq()];
/// velocity_box(&limits.view(), &q, 0.01, &mut lo, &mut hi).unwrap();
/// assert_eq!(hi[0], 2.175);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ModelLimits {
    /// Lower position limits per coordinate (−∞ for none).
    pub q_min: Vec<f64>,
    /// Upper position limits per coordinate (+∞ for none).
    pub q_max: Vec<f64>,
    /// Lower velocity limits (−velocity of the URDF).
    pub v_min: Vec<f64>,
    /// Upper velocity limits.
    pub v_max: Vec<f64>,
    /// Acceleration limits A, when given: from the joints' acceleration limits (TOML
    /// `limits.acceleration`, a scenario's `[limits]`, `--limits`; +∞ for a joint without
    /// one) when any joint has one, or [`ModelLimits::with_acceleration`].
    pub a_max: Option<Vec<f64>>,
    /// Coordinates that no joint equals, left without limits.
    pub unlimited: Vec<usize>,
}

impl ModelLimits {
    /// The limits of `model` in its coordinates q (see the type docs).
    ///
    /// ```
    /// let ur5 = nullspace::builtin::load("ur5").unwrap();
    /// let l = nullspace::redundancy::bounds::ModelLimits::from_model(&ur5);
    /// assert!(l.unlimited.is_empty() && l.q_min.len() == 6);
    /// ```
    pub fn from_model(model: &Model) -> Self {
        if !model.is_euclidean() {
            return Self::per_velocity(model);
        }
        let map = model.coordinates();
        let nq = model.nq();
        let mut out = ModelLimits {
            q_min: vec![f64::NEG_INFINITY; nq],
            q_max: vec![f64::INFINITY; nq],
            v_min: vec![f64::NEG_INFINITY; nq],
            v_max: vec![f64::INFINITY; nq],
            a_max: None,
            unlimited: Vec::new(),
        };
        let mut a_max = vec![f64::INFINITY; nq];
        for i in 0..nq {
            let row = (0..map.matrix.nrows()).find(|&r| {
                map.offset[r] == 0.0
                    && (0..map.matrix.ncols()).all(|c| map.matrix[(r, c)] == f64::from(c == i))
            });
            match row.and_then(|r| model.joints().get(r)) {
                Some(joint) => {
                    let l = &joint.limits;
                    out.q_min[i] = l.lower;
                    out.q_max[i] = l.upper;
                    out.v_min[i] = -l.velocity.abs();
                    out.v_max[i] = l.velocity.abs();
                    a_max[i] = l.acceleration.abs();
                }
                None => out.unlimited.push(i),
            }
        }
        if a_max.iter().any(|a| a.is_finite()) {
            out.a_max = Some(a_max);
        }
        out
    }

    /// The limits of a model with a multi-DoF joint, one per velocity (nv): a 1-DoF joint's
    /// own limits, none (listed in `unlimited`) for the velocities of a spherical, floating
    /// or planar joint. The position limits apply to the values of
    /// [`Model::joint_values_per_velocity`].
    fn per_velocity(model: &Model) -> Self {
        let nv = model.nv();
        let mut out = ModelLimits {
            q_min: vec![f64::NEG_INFINITY; nv],
            q_max: vec![f64::INFINITY; nv],
            v_min: vec![f64::NEG_INFINITY; nv],
            v_max: vec![f64::INFINITY; nv],
            a_max: None,
            unlimited: Vec::new(),
        };
        let mut a_max = vec![f64::INFINITY; nv];
        for j in model.joints() {
            if !j.model.is_euclidean() {
                out.unlimited.extend(j.idx_v..j.idx_v + j.model.nv());
                continue;
            }
            let (i, l) = (j.idx_v, &j.limits);
            if let (Some(a), Some(b), Some(c), Some(d), Some(e)) = (
                out.q_min.get_mut(i),
                out.q_max.get_mut(i),
                out.v_min.get_mut(i),
                out.v_max.get_mut(i),
                a_max.get_mut(i),
            ) {
                (*a, *b, *c, *d, *e) = (
                    l.lower,
                    l.upper,
                    -l.velocity.abs(),
                    l.velocity.abs(),
                    l.acceleration.abs(),
                );
            }
        }
        if a_max.iter().any(|a| a.is_finite()) {
            out.a_max = Some(a_max);
        }
        out
    }

    /// Sets the acceleration limits (one per coordinate, positive).
    ///
    /// # Errors
    ///
    /// Wrong length or a limit that is not positive (named by coordinate).
    ///
    /// ```
    /// let ur5 = nullspace::builtin::load("ur5").unwrap();
    /// let l = nullspace::redundancy::bounds::ModelLimits::from_model(&ur5);
    /// assert!(l.clone().with_acceleration(vec![10.0; 6]).is_ok());
    /// assert!(l.with_acceleration(vec![0.0; 6]).is_err());
    /// ```
    pub fn with_acceleration(mut self, a_max: Vec<f64>) -> Result<Self> {
        check_length("acceleration limits", self.q_min.len(), a_max.len())?;
        if let Some(j) = a_max.iter().position(|a| !(*a > 0.0)) {
            return Err(invalid("acceleration limits", j, "a_max > 0"));
        }
        self.a_max = Some(a_max);
        Ok(self)
    }

    /// The limits as the slices [`velocity_box`] and [`acceleration_box`] take.
    ///
    /// ```
    /// let ur5 = nullspace::builtin::load("ur5").unwrap();
    /// let l = nullspace::redundancy::bounds::ModelLimits::from_model(&ur5);
    /// assert_eq!(l.view().len(), 6);
    /// ```
    pub fn view(&self) -> JointLimitsView<'_> {
        JointLimitsView {
            q_min: &self.q_min,
            q_max: &self.q_max,
            v_min: &self.v_min,
            v_max: &self.v_max,
            a_max: self.a_max.as_deref(),
        }
    }
}

/// Checks a joint box `lo ≤ q̇ ≤ hi` given to a solver: both of length n, no NaN, `lo_j ≤ hi_j`
/// (±∞ allowed).
///
/// # Errors
///
/// A wrong length, or the first joint whose bounds are NaN or crossed, by index.
///
/// ```
/// use nullspace::redundancy::bounds::check_box;
/// assert!(check_box(2, &[-1.0, f64::NEG_INFINITY], &[1.0, 2.0]).is_ok());
/// assert!(check_box(2, &[1.0, -2.0], &[-1.0, 2.0]).is_err());
/// assert!(check_box(2, &[0.0], &[1.0, 2.0]).is_err());
/// ```
pub fn check_box(n: usize, lo: &[f64], hi: &[f64]) -> Result<()> {
    check_length("lower bounds", n, lo.len())?;
    check_length("upper bounds", n, hi.len())?;
    for j in 0..n {
        if lo[j].is_nan() || hi[j].is_nan() || lo[j] > hi[j] {
            return Err(Error::out_of_range(
                format!("bounds of joint {j}"),
                format!("need lo ≤ hi, got [{}, {}]", lo[j], hi[j]),
            ));
        }
    }
    Ok(())
}
