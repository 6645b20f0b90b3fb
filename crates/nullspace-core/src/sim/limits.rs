//! Joint-limit reporting: which joints a run took outside their position or velocity
//! limits, when, and by how much. Limits are not enforced (a later issue); a run that leaves
//! them says so.
//!
//! Limits are the URDF/TOML `<limit>` of each joint, in joint coordinates θ: a run in
//! generalized coordinates q is mapped by `θ = T q + θ0`, `θ̇ = T q̇` (see
//! [`crate::model::CoordinateMap`]), so mimic followers and absolute angles are checked on
//! the joint they move. A sample violates
//!
//! * the lower limit when `θ_i < lower_i − tol`, the upper when `θ_i > upper_i + tol`,
//! * the velocity limit when `|θ̇_i| > velocity_i + tol`,
//!
//! with `tol` = [`LIMIT_SLACK`] (a run that ends exactly on a limit is not reported).
//!
//! # Examples
//!
//! ```
//! use nullspace::sim::limits::{LimitKind, LimitMonitor};
//! let model = nullspace::builtin::load("rp-line").unwrap(); // the slide has lower = 0
//! let mut monitor = LimitMonitor::new(&model);
//! monitor.check(&model, 0.0, &[0.3, 0.5], None).unwrap();
//! monitor.check(&model, 0.1, &[0.3, -0.1], None).unwrap();
//! monitor.check(&model, 0.2, &[0.3, -0.25], None).unwrap();
//! let v = monitor.violations();
//! assert_eq!(v.len(), 1);
//! assert_eq!((v[0].joint.as_str(), v[0].kind), ("joint2", LimitKind::Lower));
//! assert_eq!((v[0].first_t, v[0].worst_t, v[0].samples), (0.1, 0.2, 2));
//! assert!((v[0].excess - 0.25).abs() < 1e-15);
//! ```

use crate::{Error, Model, Result};

/// Values within this distance of a limit (rad, m, rad/s or m/s) are inside it: a run held at
/// a limit (CLIK or task-space control inside the joint box) may cross it by round-off or, in
/// the Runge–Kutta stages between two control updates, by about 1e-8, which is not a violation.
///
/// ```
/// assert_eq!(nullspace::sim::limits::LIMIT_SLACK, 1e-6);
/// ```
pub const LIMIT_SLACK: f64 = 1e-6;

/// Which limit a joint left.
///
/// ```
/// use nullspace::sim::limits::LimitKind;
/// assert_eq!(LimitKind::Velocity.as_str(), "velocity");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitKind {
    /// Below the lower position limit.
    Lower,
    /// Above the upper position limit.
    Upper,
    /// |θ̇| above the velocity limit.
    Velocity,
}

impl LimitKind {
    /// `lower`, `upper` or `velocity`.
    ///
    /// ```
    /// assert_eq!(nullspace::sim::limits::LimitKind::Lower.as_str(), "lower");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            LimitKind::Lower => "lower",
            LimitKind::Upper => "upper",
            LimitKind::Velocity => "velocity",
        }
    }
}

/// One joint outside one of its limits during a run.
///
/// ```
/// use nullspace::sim::limits::LimitMonitor;
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let mut m = LimitMonitor::new(&model);
/// m.check(&model, 1.5, &[0.0, -0.1], None).unwrap();
/// let v = &m.violations()[0];
/// assert_eq!((v.limit, v.worst_value), (0.0, -0.1));
/// assert!(v.to_string().contains("joint2 below its lower limit 0"), "{v}");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    /// The joint's name.
    pub joint: String,
    /// Which limit.
    pub kind: LimitKind,
    /// The limit's value (rad, m, rad/s or m/s; a velocity limit as its absolute value).
    pub limit: f64,
    /// The first sample outside, s.
    pub first_t: f64,
    /// The sample farthest outside, s.
    pub worst_t: f64,
    /// θ (or θ̇) at that sample.
    pub worst_value: f64,
    /// How far outside at worst (> 0): `lower − θ`, `θ − upper` or `|θ̇| − velocity`.
    pub excess: f64,
    /// Number of samples outside.
    pub samples: usize,
}

/// An excess printed with 4 decimals, or in scientific notation when 4 decimals would show 0.
struct Excess(f64);

impl std::fmt::Display for Excess {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.abs() < 5e-5 {
            write!(f, "{:.1e}", self.0)
        } else {
            write!(f, "{:.4}", self.0)
        }
    }
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.kind {
            LimitKind::Lower => "below its lower limit",
            LimitKind::Upper => "above its upper limit",
            LimitKind::Velocity => "faster than its velocity limit",
        };
        write!(
            f,
            "{} {what} {} from t = {:.4} s ({} samples); worst {:.4} at t = {:.4} s, {} beyond",
            self.joint,
            self.limit,
            self.first_t,
            self.samples,
            self.worst_value,
            self.worst_t,
            Excess(self.excess)
        )
    }
}

/// Watches the samples of a run and keeps, per joint and limit, the first and the worst
/// excursion. Sized once by [`LimitMonitor::new`]; [`LimitMonitor::check`] does not allocate
/// except when a joint leaves a limit for the first time.
///
/// ```
/// use nullspace::sim::limits::LimitMonitor;
/// let model = nullspace::builtin::load("panda").unwrap();
/// let mut m = LimitMonitor::new(&model);
/// m.check(&model, 0.0, &vec![0.0; model.nq()], Some(&vec![0.1; model.nv()])).unwrap();
/// // panda_joint4 is limited to [−3.07, −0.07] rad: q4 = 0 is above it
/// assert_eq!(m.violations().len(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct LimitMonitor {
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    /// Per joint: lower, upper, velocity.
    found: Vec<[Option<LimitViolation>; 3]>,
}

impl LimitMonitor {
    /// A monitor for `model`'s joints.
    ///
    /// ```
    /// let model = nullspace::builtin::load("ur5").unwrap();
    /// assert!(nullspace::sim::limits::LimitMonitor::new(&model).violations().is_empty());
    /// ```
    pub fn new(model: &Model) -> Self {
        let n = model.n_joints();
        LimitMonitor {
            theta: vec![0.0; model.nq_theta],
            theta_dot: vec![0.0; model.nv_theta],
            found: vec![[None, None, None]; n],
        }
    }

    /// Checks one sample: time `t`, configuration `q` (nq) and, when given, velocity `v` (nv).
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] for a `q` or `v` of the wrong length, [`Error::NonFinite`] for a
    /// non-finite `q`.
    ///
    /// ```
    /// use nullspace::sim::limits::{LimitKind, LimitMonitor};
    /// let model = nullspace::builtin::load("ur5").unwrap(); // 3.15 rad/s on every joint
    /// let mut m = LimitMonitor::new(&model);
    /// m.check(&model, 0.0, &[0.0; 6], Some(&[0.0, 0.0, -4.0, 0.0, 0.0, 0.0])).unwrap();
    /// let v = &m.violations()[0];
    /// assert_eq!((v.joint.as_str(), v.kind), ("elbow_joint", LimitKind::Velocity));
    /// assert!(m.check(&model, 0.0, &[0.0; 5], None).is_err());
    /// ```
    pub fn check(&mut self, model: &Model, t: f64, q: &[f64], v: Option<&[f64]>) -> Result<()> {
        model.joint_positions(q, &mut self.theta)?;
        if let Some(v) = v {
            if v.len() != model.nv() {
                return Err(Error::Dimension {
                    what: "v".into(),
                    expected: model.nv(),
                    got: v.len(),
                });
            }
            model.map_velocities(v, &mut self.theta_dot);
        }
        let euclidean = model.is_euclidean();
        for (i, (joint, found)) in model.joints().iter().zip(&mut self.found).enumerate() {
            // θ = q on a model with a multi-DoF joint: a joint's entries are at idx_q, idx_v
            let (iq, iv) = match (euclidean, joint.model.is_euclidean()) {
                (true, _) => (i, i),
                (false, true) => (joint.idx_q, joint.idx_v),
                (false, false) => continue, // no position or velocity limit
            };
            let (theta, theta_dot) = (
                self.theta.get(iq).copied().unwrap_or(0.0),
                self.theta_dot.get(iv).copied().unwrap_or(0.0),
            );
            let l = &joint.limits;
            let mut candidates = [
                (LimitKind::Lower, l.lower, theta, l.lower - theta),
                (LimitKind::Upper, l.upper, theta, theta - l.upper),
                (
                    LimitKind::Velocity,
                    l.velocity,
                    theta_dot,
                    theta_dot.abs() - l.velocity,
                ),
            ];
            if v.is_none() {
                candidates[2].3 = f64::NEG_INFINITY;
            }
            for ((kind, limit, value, excess), slot) in candidates.into_iter().zip(found) {
                if !(excess > LIMIT_SLACK) {
                    continue;
                }
                match slot {
                    None => {
                        *slot = Some(LimitViolation {
                            joint: joint.name.clone(),
                            kind,
                            limit,
                            first_t: t,
                            worst_t: t,
                            worst_value: value,
                            excess,
                            samples: 1,
                        })
                    }
                    Some(s) => {
                        s.samples += 1;
                        if excess > s.excess {
                            (s.excess, s.worst_t, s.worst_value) = (excess, t, value);
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Every violation seen so far, in joint order (lower, upper, velocity for each joint).
    ///
    /// ```
    /// let model = nullspace::builtin::load("rp-line").unwrap();
    /// let mut m = nullspace::sim::limits::LimitMonitor::new(&model);
    /// m.check(&model, 0.0, &[0.0, 1.0], None).unwrap();
    /// assert!(m.violations().is_empty());
    /// ```
    pub fn violations(&self) -> Vec<LimitViolation> {
        self.found.iter().flatten().flatten().cloned().collect()
    }
}

/// The violations of a whole trajectory: samples `(t, q, v)` (v may be empty when unknown).
///
/// # Errors
///
/// As [`LimitMonitor::check`].
///
/// ```
/// let model = nullspace::builtin::load("rp-line").unwrap();
/// let run = [(0.0, vec![0.0, 0.2], vec![]), (0.5, vec![0.0, -0.05], vec![])];
/// let v = nullspace::sim::limits::check_trajectory(
///     &model,
///     run.iter().map(|(t, q, v)| (*t, q.as_slice(), v.as_slice())),
/// )
/// .unwrap();
/// assert_eq!((v.len(), v[0].first_t), (1, 0.5));
/// ```
pub fn check_trajectory<'a>(
    model: &Model,
    samples: impl IntoIterator<Item = (f64, &'a [f64], &'a [f64])>,
) -> Result<Vec<LimitViolation>> {
    let mut m = LimitMonitor::new(model);
    for (t, q, v) in samples {
        m.check(model, t, q, if v.is_empty() { None } else { Some(v) })?;
    }
    Ok(m.violations())
}

/// The locked joints of a model description whose lock value is outside their position
/// limits: `(joint, value, lower, upper)`. The limits are those of the model built without
/// the locks (so planar shorthands and expressions are resolved as the builder resolves
/// them); a description that does not build without its locks, or a lock naming no joint, is
/// left to the model builder to report.
///
/// ```
/// let mut d = nullspace::builtin::description("rp-line").unwrap().description;
/// d.locked.insert("joint2".into(), -0.2); // the slide's lower limit is 0
/// let out = nullspace::sim::limits::locks_outside_limits(&d);
/// assert_eq!(out, vec![("joint2".to_string(), -0.2, 0.0, f64::INFINITY)]);
/// d.locked.insert("joint2".into(), 0.5);
/// assert!(nullspace::sim::limits::locks_outside_limits(&d).is_empty());
/// ```
pub fn locks_outside_limits(
    description: &crate::model::ModelDescription,
) -> Vec<(String, f64, f64, f64)> {
    if description.locked.is_empty() {
        return Vec::new();
    }
    let mut free = description.clone();
    free.locked.clear();
    let Ok(model) = free.build() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (name, &v) in &description.locked {
        let Some(j) = model.joints().iter().find(|j| &j.name == name) else {
            continue;
        };
        let (lo, hi) = (j.limits.lower, j.limits.upper);
        if v < lo - LIMIT_SLACK || v > hi + LIMIT_SLACK {
            out.push((name.clone(), v, lo, hi));
        }
    }
    out
}
