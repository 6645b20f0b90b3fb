//! Joint limits in task-space control: the q̈ a simulation's task stack commands is kept
//! inside the acceleration box of the model's limits.
//!
//! At every evaluation of the control (each integrator stage), with the state (q, q̇) and
//! T = the simulation's `dt`, the box `lo ≤ q̈ ≤ hi` is
//! [`acceleration_box`] (Flacco, De Luca &
//! Khatib, T-RO 2015, §II: position, velocity and acceleration limits combined so that the
//! joint can still stop before its position limit; a joint without an acceleration limit
//! drops the braking term). Then:
//!
//! * with `[solver] method = "sns"` or `"osns"`, the stack is solved by SNS at the
//!   acceleration level inside the box ([`SnsSolver::push_level_with_drift`]: level k is
//!   `J_k q̈ = s_k ẍ_k − J̇_k q̇`, with ẍ_k the task's feedback acceleration), and the scale
//!   factors s_1…s_K are recorded;
//! * with the other methods (`exact`, `damped`), the priority solver's q̈ is scaled
//!   uniformly, `q̈ ← α q̈` with the largest α ∈ [0, 1] that keeps it inside the box (the
//!   direction of the joint motion is kept); a joint whose box does not hold 0 (it must
//!   brake now) cannot be served by scaling and is clamped into its box. α is recorded.
//!
//! Where the limits acted (a scale below 1, a clamp, an infeasible level) is summarised in
//! [`TaskLimitReport`]. Nothing here allocates after construction.
//!
//! # Examples
//!
//! ```
//! use nullspace::sim::task_limits::LimitMode;
//! // joint2 of the 3R robot limited to ±0.3 rad, the target needs more
//! let text = "format = \"nullspace-scenario\"\nversion = 1\nname = \"r\"\nmodel = \"builtin:planar3r\"\n\
//!     [limits]\nposition = { joint2 = [-0.3, 0.3] }\nacceleration = 20\n\
//!     [[tasks]]\nname = \"p\"\ntype = \"position\"\nframe = \"ee_link\"\ncomponents = \"xy\"\ntarget = [1.0, 1.5]\ngain = 6.0\n\
//!     [initial]\nq = [0.3, 0.25, 0.2]\n[solver]\nmethod = \"osns\"\n[input]\ntype = \"task\"\n\
//!     [simulation]\ndt = 0.004\nduration = 0.4\nsample_dt = 0.04\n";
//! let sc = nullspace::io::scenario::build(nullspace::io::scenario::parse(text, "r").unwrap(), "r", None, &[]).unwrap();
//! let run = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
//! let limits = run.task_limits.unwrap();
//! assert_eq!(limits.mode, LimitMode::Sns(nullspace::redundancy::sns::SnsVariant::Optimal));
//! assert!(run.samples.iter().all(|s| s.q[1] <= 0.3 + 1e-6 && s.scales.len() == 1));
//! assert!(limits.evaluations > 0);
//! ```

use crate::model::Model;
use crate::redundancy::bounds::{ModelLimits, acceleration_box};
use crate::redundancy::sns::{SnsSolver, SnsVariant};
use crate::tasks::{Stack, StackState};
use crate::{Error, Result};

/// How the task-space control held q̈ inside the box.
///
/// # Examples
///
/// ```
/// use nullspace::sim::task_limits::LimitMode;
/// assert_eq!(LimitMode::UniformScaling.as_str(), "uniform scaling");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitMode {
    /// The SNS solver of this variant, inside the box.
    Sns(SnsVariant),
    /// The priority solver's q̈, scaled uniformly into the box.
    UniformScaling,
}

impl LimitMode {
    /// `sns`, `osns` or `uniform scaling`.
    ///
    /// ```
    /// use nullspace::{redundancy::sns::SnsVariant, sim::task_limits::LimitMode};
    /// assert_eq!(LimitMode::Sns(SnsVariant::Optimal).as_str(), "osns");
    /// ```
    pub fn as_str(&self) -> &'static str {
        match self {
            LimitMode::Sns(v) => v.as_str(),
            LimitMode::UniformScaling => "uniform scaling",
        }
    }
}

/// The most intervals of activity a report keeps (later ones are counted, not kept).
///
/// ```
/// assert_eq!(nullspace::sim::task_limits::MAX_INTERVALS, 32);
/// ```
pub const MAX_INTERVALS: usize = 32;

/// Where and how much the limits acted on a task-space control run.
///
/// # Examples
///
/// ```
/// use nullspace::sim::task_limits::{LimitMode, TaskLimitReport};
/// let r = TaskLimitReport::new(LimitMode::UniformScaling, vec!["a".into(), "b".into()]);
/// assert_eq!((r.evaluations, r.active, r.min_scale), (0, 0, 1.0));
/// assert!(r.intervals.is_empty());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TaskLimitReport {
    /// SNS or uniform scaling.
    pub mode: LimitMode,
    /// Evaluations of the control (integrator stages and samples).
    pub evaluations: usize,
    /// Evaluations where the limits changed q̈ (a scale below 1, a clamp, an infeasible
    /// level).
    pub active: usize,
    /// Time intervals of activity `(from, to)`, s (at most [`MAX_INTERVALS`]).
    pub intervals: Vec<(f64, f64)>,
    /// Intervals of activity beyond [`MAX_INTERVALS`].
    pub more_intervals: usize,
    /// The smallest scale factor (SNS: of any level; uniform: α), and when, and which level
    /// (0-based; 0 for uniform scaling).
    pub min_scale: f64,
    /// When [`TaskLimitReport::min_scale`] happened, s.
    pub min_scale_t: f64,
    /// The level of [`TaskLimitReport::min_scale`].
    pub min_scale_level: usize,
    /// The names of the coordinates (as [`Model::coordinate_names`]).
    pub coordinates: Vec<String>,
    /// Per coordinate: evaluations where it limited the scale (uniform) or sat at a bound of
    /// the box while a level was scaled (SNS).
    pub limiting: Vec<usize>,
    /// Evaluations with a joint whose box had collapsed (outside what its limits allow, or
    /// too fast to stop: the box is the hardest braking).
    pub collapsed: usize,
    /// Uniform scaling: joint-evaluations clamped because their box did not hold 0.
    pub clamped: usize,
    /// SNS: level-evaluations that were infeasible (the box cannot meet `J q̈ = −J̇q̇`).
    pub infeasible: usize,
    last_active: Option<f64>,
}

impl TaskLimitReport {
    /// An empty report for the named coordinates.
    ///
    /// ```
    /// use nullspace::sim::task_limits::{LimitMode, TaskLimitReport};
    /// let r = TaskLimitReport::new(LimitMode::UniformScaling, vec!["q1".into(); 7]);
    /// assert_eq!(r.limiting.len(), 7);
    /// ```
    pub fn new(mode: LimitMode, coordinates: Vec<String>) -> Self {
        let n = coordinates.len();
        TaskLimitReport {
            coordinates,
            mode,
            evaluations: 0,
            active: 0,
            intervals: Vec::with_capacity(MAX_INTERVALS),
            more_intervals: 0,
            min_scale: 1.0,
            min_scale_t: 0.0,
            min_scale_level: 0,
            limiting: vec![0; n],
            collapsed: 0,
            clamped: 0,
            infeasible: 0,
            last_active: None,
        }
    }

    /// Notes an active evaluation at t (merged into the last interval when it follows it
    /// within `gap`).
    fn mark(&mut self, t: f64, gap: f64) {
        self.active += 1;
        let continues = self
            .last_active
            .is_some_and(|l| t >= l - gap && t <= l + gap);
        self.last_active = Some(self.last_active.map_or(t, |l| l.max(t)));
        if !continues {
            if self.intervals.len() < MAX_INTERVALS {
                self.intervals.push((t, t));
            } else {
                self.more_intervals += 1;
            }
        } else if self.more_intervals == 0
            && let Some(last) = self.intervals.last_mut()
        {
            last.1 = last.1.max(t);
        }
    }
}

/// Per-level buffers of the SNS mode.
struct SnsMode {
    solver: SnsSolver,
    variant: SnsVariant,
    jac: Vec<Vec<f64>>,
    target: Vec<Vec<f64>>,
    drift: Vec<Vec<f64>>,
}

/// The limiter of a task-space control (see the [module docs](self)).
pub(crate) struct TaskLimiter {
    limits: ModelLimits,
    dt: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    sns: Option<SnsMode>,
    /// On a model with a multi-DoF joint: the index into q of each velocity's 1-DoF joint
    /// (None for a multi-DoF joint's velocities, whose box is unlimited), and q per velocity.
    per_velocity: Option<(Vec<Option<usize>>, Vec<f64>)>,
    /// The scale factors of the last evaluation (SNS: one per level; uniform: α).
    pub scales: Vec<f64>,
    /// What happened so far.
    pub report: TaskLimitReport,
}

impl TaskLimiter {
    /// A limiter for `stack` on `model` with the sample time `dt`; `sns` selects the mode.
    pub fn new(model: &Model, stack: &Stack, dt: f64, sns: Option<SnsVariant>) -> Result<Self> {
        let n = model.nv();
        let mut limits = ModelLimits::from_model(model);
        if limits.a_max.is_none() {
            limits.a_max = Some(vec![f64::INFINITY; limits.q_min.len()]);
        }
        if limits.q_min.len() != n {
            return Err(Error::Unsupported {
                what: "task-space control with limits".into(),
                message: format!(
                    "needs one coordinate per velocity, got nq = {}, nv = {n}",
                    limits.q_min.len()
                ),
            });
        }
        let dims = stack.level_dims();
        let levels = dims.len();
        let sns = match sns {
            None => None,
            Some(variant) => {
                let max_rows = dims.iter().copied().max().unwrap_or(1).max(1);
                if max_rows > n {
                    return Err(Error::Unsupported {
                        what: "[solver] method sns".into(),
                        message: format!(
                            "a level has {max_rows} rows, more than the {n} joints (SNS needs m ≤ n per level)"
                        ),
                    });
                }
                Some(SnsMode {
                    solver: SnsSolver::new(n, max_rows, levels.max(1))?,
                    variant,
                    jac: dims.iter().map(|m| vec![0.0; m * n]).collect(),
                    target: dims.iter().map(|m| vec![0.0; *m]).collect(),
                    drift: dims.iter().map(|m| vec![0.0; *m]).collect(),
                })
            }
        };
        let mode = sns
            .as_ref()
            .map_or(LimitMode::UniformScaling, |s| LimitMode::Sns(s.variant));
        let scales = vec![1.0; if sns.is_some() { levels } else { 1 }];
        Ok(TaskLimiter {
            limits,
            dt,
            lo: vec![0.0; n],
            hi: vec![0.0; n],
            sns,
            per_velocity: (!model.is_euclidean()).then(|| {
                let mut index = vec![None; n];
                for j in model.joints().iter().filter(|j| j.model.is_euclidean()) {
                    if let Some(i) = index.get_mut(j.idx_v) {
                        *i = Some(j.idx_q);
                    }
                }
                (index, vec![0.0; n])
            }),
            scales,
            report: TaskLimitReport::new(mode, model.velocity_names()),
        })
    }

    /// True when the stack is solved by SNS (else the caller solves and calls
    /// [`TaskLimiter::scale_into_box`]).
    pub fn solves(&self) -> bool {
        self.sns.is_some()
    }

    /// Computes the box at (q, q̇); notes a collapsed box.
    fn update_box(&mut self, q: &[f64], v: &[f64]) -> Result<()> {
        let q = match &mut self.per_velocity {
            None => q,
            Some((index, q_v)) => {
                for (x, i) in q_v.iter_mut().zip(index.iter()) {
                    *x = i.and_then(|i| q.get(i)).copied().unwrap_or(0.0);
                }
                q_v
            }
        };
        let collapsed = acceleration_box(
            &self.limits.view(),
            q,
            v,
            self.dt,
            &mut self.lo,
            &mut self.hi,
        )?;
        self.report.evaluations += 1;
        if collapsed > 0 {
            self.report.collapsed += 1;
        }
        Ok(())
    }

    fn note_scale(&mut self, t: f64, scale: f64, level: usize) {
        if scale < self.report.min_scale {
            self.report.min_scale = scale;
            self.report.min_scale_t = t;
            self.report.min_scale_level = level;
        }
    }

    /// SNS mode: solves the stack at the acceleration level inside the box at
    /// `(t, q, q̇)`, q̈ into `qdd`.
    pub fn solve_sns(
        &mut self,
        (t, q, v): (f64, &[f64], &[f64]),
        stack: &Stack,
        state: &StackState,
        rhs: &[Vec<f64>],
        qdd: &mut [f64],
    ) -> Result<()> {
        self.update_box(q, v)?;
        let n = qdd.len();
        let Some(sns) = self.sns.as_mut() else {
            return Ok(());
        };
        sns.solver.clear_levels();
        for (k, level) in stack.levels().iter().enumerate() {
            let (Some(jac), Some(target), Some(drift)) = (
                sns.jac.get_mut(k),
                sns.target.get_mut(k),
                sns.drift.get_mut(k),
            ) else {
                continue;
            };
            let mut row = 0;
            for &i in level {
                let (Some(j), Some(x), Some(d)) =
                    (state.jacobians.get(i), rhs.get(i), state.drifts.get(i))
                else {
                    continue;
                };
                for r in 0..j.nrows() {
                    for c in 0..n {
                        jac[(row + r) * n + c] = j[(r, c)];
                    }
                    target[row + r] = x[r];
                    drift[row + r] = d[r];
                }
                row += j.nrows();
            }
            sns.solver.push_level_with_drift(jac, target, drift)?;
        }
        sns.solver.set_bounds(&self.lo, &self.hi)?;
        qdd.copy_from_slice(sns.solver.solve(sns.variant)?);
        let mut active = false;
        let mut worst = (1.0, 0);
        for (k, r) in sns.solver.reports().iter().enumerate() {
            if let Some(s) = self.scales.get_mut(k) {
                *s = r.scale;
            }
            if r.infeasible {
                self.report.infeasible += 1;
            }
            active |= r.scale < 1.0 - 1e-12 || r.infeasible;
            if r.scale < worst.0 {
                worst = (r.scale, k);
            }
        }
        if active {
            let last = sns.solver.levels().saturating_sub(1);
            for (count, sat) in self
                .report
                .limiting
                .iter_mut()
                .zip(sns.solver.saturated(last))
            {
                *count += usize::from(*sat);
            }
            self.note_scale(t, worst.0, worst.1);
            self.report.mark(t, 1.5 * self.dt);
        }
        Ok(())
    }

    /// Uniform mode: scales `qdd` into the box at (q, q̇) (module docs).
    pub fn scale_into_box(&mut self, t: f64, q: &[f64], v: &[f64], qdd: &mut [f64]) -> Result<()> {
        self.update_box(q, v)?;
        let mut alpha = 1.0f64;
        let mut limiting = None;
        for (j, &a) in qdd.iter().enumerate() {
            let (lo, hi) = (self.lo[j], self.hi[j]);
            if !(lo <= 0.0 && hi >= 0.0) {
                continue; // cannot be served by scaling: clamped below
            }
            let s = if a > hi {
                hi / a
            } else if a < lo {
                lo / a
            } else {
                1.0
            };
            if s < alpha {
                alpha = s;
                limiting = Some(j);
            }
        }
        let mut clamped = 0;
        for (j, a) in qdd.iter_mut().enumerate() {
            let scaled = *a * alpha;
            let held = scaled.clamp(self.lo[j], self.hi[j]);
            if held != scaled {
                clamped += 1;
                if let Some(c) = self.report.limiting.get_mut(j) {
                    *c += 1;
                }
            }
            *a = held;
        }
        if let Some(s) = self.scales.first_mut() {
            *s = alpha;
        }
        if let Some(j) = limiting
            && let Some(c) = self.report.limiting.get_mut(j)
        {
            *c += 1;
        }
        self.report.clamped += clamped;
        if alpha < 1.0 || clamped > 0 {
            self.note_scale(t, alpha, 0);
            self.report.mark(t, 1.5 * self.dt);
        }
        Ok(())
    }
}
