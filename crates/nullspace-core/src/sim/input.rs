//! The typed inputs of a simulation: the input law u(t, q, v) ([`Input`]), the integrator
//! ([`Integrator`]) and the run's settings ([`SimulationSettings`]). Scenario files build them
//! (`nullspace-io`); a library user writes them directly.

use crate::error::check_length;
use crate::{Error, Result};

/// The longest simulation accepted by default, in steps (rk45: accepted + rejected, where
/// it stops the run with [`crate::sim::constrained::SimOutcome::StepLimit`]);
/// `[simulation] max_steps` (`--max-steps`) raises it.
///
/// ```
/// use nullspace::io::scenario;
/// let (mut file, _) = scenario::read("builtin:ex2").unwrap();
/// file.simulation.get_or_insert_with(Default::default).duration = Some(1e9); // 1e12 steps of 1 ms
/// let err = scenario::build(file, "ex2", None, &[]).unwrap_err();
/// assert!(err.to_string().contains("steps (duration / dt)"), "{err}");
/// assert_eq!(scenario::MAX_SIMULATION_STEPS, 1e8);
/// ```
pub const MAX_SIMULATION_STEPS: f64 = 1e8;

/// A simulation input u(t, q, v).
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario::Input;
/// let steps = Input::Piecewise(vec![(0.0, vec![1.0]), (1.0, vec![2.0])]);
/// let table = Input::Table(vec![(0.0, vec![0.0]), (2.0, vec![4.0])]);
/// let pd = Input::Pd { kp: vec![10.0], kd: vec![1.0], q: vec![1.0], v: vec![0.0], gravity_compensation: false };
/// let mut u = [0.0];
/// steps.evaluate(1.5, &[0.0], &[0.0], &mut u);
/// assert_eq!(u, [2.0]); // zero-order hold
/// table.evaluate(0.5, &[0.0], &[0.0], &mut u);
/// assert_eq!(u, [1.0]); // linear interpolation
/// pd.evaluate(0.0, &[0.8], &[0.5], &mut u);
/// assert!((u[0] - (10.0 * 0.2 - 0.5)).abs() < 1e-12); // kp (q_d − q) + kd (v_d − v)
/// Input::TaskSpace.evaluate(0.0, &[0.0], &[0.0], &mut u);
/// assert_eq!(u, [0.0]); // computed by the simulation from the stack
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// u constant.
    Constant(Vec<f64>),
    /// (t_i, u_i), zero-order hold from each t_i on (sorted; before the first: the first).
    Piecewise(Vec<(f64, Vec<f64>)>),
    /// (t_i, u_i) samples, linear interpolation, held beyond the ends.
    Table(Vec<(f64, Vec<f64>)>),
    /// u = kp (q_d − q) + kd (v_d − v) (+ g(q)).
    Pd {
        /// Stiffness gains.
        kp: Vec<f64>,
        /// Damping gains.
        kd: Vec<f64>,
        /// Target configuration.
        q: Vec<f64>,
        /// Target velocity.
        v: Vec<f64>,
        /// Add the gravity torque.
        gravity_compensation: bool,
    },
    /// Task-space control through the task-priority solver at the acceleration level: per
    /// task `ẍ = K² e + 2K (ẋ_d − J q̇)` (critically damped, K its gain), q̈ from the stack,
    /// and `u = B q̈ + n` (inverse dynamics). With constraints, the constraint forces then act
    /// on top of it.
    TaskSpace,
}

impl Input {
    /// u at (t, q, v) into `out`, without the gravity compensation (the caller adds g(q)
    /// when [`Input::gravity_compensation`]).
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when `out` (or `q`, `v` for PD) is not of the input's length;
    /// [`Error::InvalidArgument`] for a piecewise or table input without rows.
    ///
    /// ```
    /// let mut u = [0.0; 2];
    /// let input = nullspace::io::scenario::Input::Constant(vec![0.05, -0.3]);
    /// input.evaluate(0.0, &[0.0; 2], &[0.0; 2], &mut u).unwrap();
    /// assert_eq!(u, [0.05, -0.3]);
    /// assert!(input.evaluate(0.0, &[0.0; 2], &[0.0; 2], &mut [0.0; 3]).is_err());
    /// ```
    pub fn evaluate(&self, t: f64, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
        let n = out.len();
        let rows_of = |rows: &[(f64, Vec<f64>)]| {
            if rows.is_empty() {
                Err(Error::InvalidArgument {
                    what: "input".into(),
                    message: "has no rows".into(),
                })
            } else {
                Ok(())
            }
        };
        match self {
            Input::TaskSpace => out.iter_mut().for_each(|o| *o = 0.0),
            Input::Constant(u) => {
                check_length("input u", n, u.len())?;
                out.copy_from_slice(u);
            }
            Input::Piecewise(steps) => {
                rows_of(steps)?;
                let i = steps.iter().rposition(|(ti, _)| *ti <= t).unwrap_or(0);
                check_length("input row", n, steps[i].1.len())?;
                out.copy_from_slice(&steps[i].1);
            }
            Input::Table(rows) => {
                rows_of(rows)?;
                let k = rows
                    .iter()
                    .position(|(ti, _)| *ti > t)
                    .unwrap_or(rows.len());
                if k == 0 || k == rows.len() {
                    let row = &rows[k.min(rows.len() - 1)].1;
                    check_length("input row", n, row.len())?;
                    out.copy_from_slice(row);
                } else {
                    let (t0, u0) = (&rows[k - 1].0, &rows[k - 1].1);
                    let (t1, u1) = (&rows[k].0, &rows[k].1);
                    check_length("input row", n, u0.len())?;
                    check_length("input row", n, u1.len())?;
                    let w = (t - t0) / (t1 - t0);
                    for (o, (a, b)) in out.iter_mut().zip(u0.iter().zip(u1)) {
                        *o = a + w * (b - a);
                    }
                }
            }
            Input::Pd {
                kp,
                kd,
                q: qd,
                v: vd,
                ..
            } => {
                for (what, len) in [
                    ("kp", kp.len()),
                    ("kd", kd.len()),
                    ("PD target q", qd.len()),
                    ("PD target v", vd.len()),
                    ("q", q.len()),
                    ("v", v.len()),
                ] {
                    check_length(what, n, len)?;
                }
                for i in 0..n {
                    out[i] = kp[i] * (qd[i] - q[i]) + kd[i] * (vd[i] - v[i]);
                }
            }
        }
        Ok(())
    }

    /// True for a PD law with gravity compensation.
    ///
    /// ```
    /// use nullspace::io::scenario;
    /// let text = r#"
    /// format = "nullspace-scenario"
    /// version = 1
    /// name = "pd"
    /// model = "builtin:rp-line"
    /// model_options = { gravity = [0.0, -9.81, 0.0], lock = {}, coordinates = "joint" }
    /// [input]
    /// type = "pd"
    /// kp = [10.0, "2*5"]
    /// kd = [1.0, 1.0]
    /// q = [0.5, 1.0]
    /// gravity_compensation = true
    /// [simulation]
    /// integrator = "rk45"
    /// rtol = 1e-6
    /// baumgarte = { alpha = 5.0, beta = 5.0 }
    /// [clik]
    /// dt = 0.01
    /// "#;
    /// let file = scenario::parse(text, "pd.toml").unwrap();
    /// let built = scenario::build(file, "pd.toml", None, &[]).unwrap();
    /// assert!(built.input.gravity_compensation());
    /// ```
    pub fn gravity_compensation(&self) -> bool {
        matches!(
            self,
            Input::Pd {
                gravity_compensation: true,
                ..
            }
        )
    }
}

/// The integrators of a simulation (see [`crate::sim::integrators`]).
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario::Integrator;
/// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
/// assert_eq!(ex2.simulation.integrator, Integrator::Rk4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical Runge–Kutta, fixed step.
    Rk4,
    /// Symplectic (semi-implicit) Euler.
    SymplecticEuler,
    /// Adaptive Dormand–Prince 5(4).
    Rk45 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// Simulation settings, checked (defaults filled in).
///
/// # Examples
///
/// ```
/// use nullspace::io::scenario;
/// let text = r#"
/// format = "nullspace-scenario"
/// version = 1
/// name = "pd"
/// model = "builtin:rp-line"
/// model_options = { gravity = [0.0, -9.81, 0.0], lock = {}, coordinates = "joint" }
/// [input]
/// type = "pd"
/// kp = [10.0, "2*5"]
/// kd = [1.0, 1.0]
/// q = [0.5, 1.0]
/// gravity_compensation = true
/// [simulation]
/// integrator = "rk45"
/// rtol = 1e-6
/// baumgarte = { alpha = 5.0, beta = 5.0 }
/// [clik]
/// dt = 0.01
/// "#;
/// let file = scenario::parse(text, "pd.toml").unwrap();
/// use nullspace::io::scenario::Integrator;
/// let sim = scenario::build(file, "pd.toml", None, &[]).unwrap().simulation;
/// assert_eq!(sim.integrator, Integrator::Rk45 { rtol: 1e-6, atol: 1e-10 });
/// assert_eq!((sim.dt, sim.duration, sim.sample_dt), (1e-3, 2.0, 0.01));
/// assert_eq!(sim.baumgarte, Some((5.0, 5.0)));
/// assert!(sim.project && !sim.projection_method && sim.friction);
/// assert_eq!(sim.max_constraint_error, 1e-3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSettings {
    /// The integrator.
    pub integrator: Integrator,
    /// Step (fixed-step integrators) or initial step (rk45), s.
    pub dt: f64,
    /// Duration, s.
    pub duration: f64,
    /// Baumgarte (α, β), 1/s.
    pub baumgarte: Option<(f64, f64)>,
    /// Project q and q̇ onto the constraints after each step.
    pub project: bool,
    /// Use the exam's projection formula instead of the KKT solve.
    pub projection_method: bool,
    /// Output sampling interval, s.
    pub sample_dt: f64,
    /// |h| above this stops the run as diverged.
    pub max_constraint_error: f64,
    /// Apply viscous friction.
    pub friction: bool,
    /// The most integrator steps (rk45: accepted + rejected), given explicitly; `None` is
    /// [`MAX_SIMULATION_STEPS`].
    pub max_steps: Option<f64>,
    /// Task-space control keeps q̈ inside the acceleration box of the model's limits
    /// ([`crate::redundancy::bounds::acceleration_box`] with T = dt).
    pub limits: bool,
}

impl Default for SimulationSettings {
    /// The defaults of a scenario's `[simulation]` table: RK4 at 1 ms for 2 s, sampled every
    /// 10 ms, projection on, KKT solve, no Baumgarte, |h| ≤ 1e-3, friction and limits on.
    ///
    /// ```
    /// let s = nullspace::sim::SimulationSettings::default();
    /// assert_eq!((s.dt, s.duration, s.sample_dt, s.integrator), (1e-3, 2.0, 0.01, nullspace::sim::Integrator::Rk4));
    /// ```
    fn default() -> Self {
        SimulationSettings {
            integrator: Integrator::Rk4,
            dt: 1e-3,
            duration: 2.0,
            baumgarte: None,
            project: true,
            projection_method: false,
            sample_dt: 0.01,
            max_constraint_error: 1e-3,
            friction: true,
            max_steps: None,
            limits: true,
        }
    }
}

impl SimulationSettings {
    /// The step cap of the run: [`SimulationSettings::max_steps`], else
    /// [`MAX_SIMULATION_STEPS`].
    ///
    /// ```
    /// let mut ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    /// assert_eq!(ex2.simulation.step_limit(), 1e8);
    /// ex2.simulation.max_steps = Some(1e9);
    /// assert_eq!(ex2.simulation.step_limit(), 1e9);
    /// ```
    pub fn step_limit(&self) -> f64 {
        self.max_steps.unwrap_or(MAX_SIMULATION_STEPS)
    }

    /// The steps a fixed-step run takes (`duration / dt`); `None` for rk45, which adapts.
    ///
    /// ```
    /// let ex2 = nullspace::io::scenario::load("builtin:ex2", &[]).unwrap();
    /// assert_eq!(ex2.simulation.fixed_steps(), Some(2000.0)); // 2 s of 1 ms
    /// ```
    pub fn fixed_steps(&self) -> Option<f64> {
        match self.integrator {
            Integrator::Rk45 { .. } => None,
            _ => Some((self.duration / self.dt).ceil()),
        }
    }
}
