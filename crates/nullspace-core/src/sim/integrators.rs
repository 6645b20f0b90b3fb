//! Integrators for `ẋ = f(t, x)`, allocation-free once built:
//!
//! * [`Rk4`]: the classical fixed-step fourth-order Runge–Kutta method;
//! * [`SemiImplicitEuler`]: symplectic Euler for mechanical states `x = [q; v]`:
//!   `v ← v + Δt a(t, q, v)`, then `q ← q + Δt v` (with the new v), first order but with
//!   bounded energy error on conservative systems;
//! * [`DormandPrince`]: the adaptive embedded 5(4) pair of Dormand & Prince (1980)
//!   (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5), with the error
//!   `‖e‖ = rms(e_i / (atol + rtol·max(|x_i|, |x_i,new|)))`, steps accepted when ‖e‖ ≤ 1 and
//!   the step size controlled by `h ← h · min(5, max(0.2, 0.9 ‖e‖^{−1/5}))`.
//!
//! The right-hand side may fail (return an error); the integrators pass it on. A non-finite
//! derivative or state, or an adaptive step that cannot be kept, is the numerical outcome
//! [`crate::NumericError::Diverged`] naming the time, never a silent NaN.
//!
//! # Examples
//!
//! ```
//! use nullspace::sim::OdeSystem;
//! /// The harmonic oscillator q̈ = −q as x = [q; v].
//! struct Spring;
//! impl OdeSystem for Spring {
//!     fn dim(&self) -> usize { 2 }
//!     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
//!         dx[0] = x[1];
//!         dx[1] = -x[0];
//!         Ok(())
//!     }
//! }
//! use nullspace::sim::{DormandPrince, Tolerances};
//! let mut dp = DormandPrince::new(2, Tolerances::default(), 1e-3).unwrap();
//! let (mut t, mut x) = (0.0, [1.0, 0.0]);
//! dp.advance(&mut Spring, &mut t, &mut x, std::f64::consts::PI).unwrap();
//! assert_eq!(t, std::f64::consts::PI);
//! assert!((x[0] + 1.0).abs() < 1e-7 && x[1].abs() < 1e-7); // half a period: q = −1
//! ```

use crate::{Error, NumericError, Result};

/// A first-order system `ẋ = f(t, x)` of fixed dimension.
///
/// # Examples
///
/// ```
/// use nullspace::sim::OdeSystem;
/// /// The harmonic oscillator q̈ = −q as x = [q; v].
/// struct Spring;
/// impl OdeSystem for Spring {
///     fn dim(&self) -> usize { 2 }
///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
///         dx[0] = x[1];
///         dx[1] = -x[0];
///         Ok(())
///     }
/// }
/// let mut dx = [0.0; 2];
/// Spring.derivative(0.0, &[1.0, 2.0], &mut dx).unwrap();
/// assert_eq!((Spring.dim(), dx), (2, [2.0, -1.0]));
/// ```
pub trait OdeSystem {
    /// Dimension of x (example on the trait).
    fn dim(&self) -> usize;
    /// Writes f(t, x) into `dx` (example on the trait).
    ///
    /// # Errors
    ///
    /// Whatever the system reports; the integrators pass it on.
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()>;
}

fn check(what: &str, t: f64, v: &[f64]) -> Result<()> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(NumericError::Diverged {
            what: what.to_string(),
            time: t,
            message: format!("entry {i} is not finite at t = {t} s (the simulation diverged)"),
        }
        .into());
    }
    Ok(())
}

/// Classical Runge–Kutta, fourth order, fixed step:
/// `k1 = f(t, x)`, `k2 = f(t + h/2, x + h k1/2)`, `k3 = f(t + h/2, x + h k2/2)`,
/// `k4 = f(t + h, x + h k3)`, `x ← x + h (k1 + 2k2 + 2k3 + k4)/6`.
///
/// # Examples
///
/// ```
/// use nullspace::sim::OdeSystem;
/// /// The harmonic oscillator q̈ = −q as x = [q; v].
/// struct Spring;
/// impl OdeSystem for Spring {
///     fn dim(&self) -> usize { 2 }
///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
///         dx[0] = x[1];
///         dx[1] = -x[0];
///         Ok(())
///     }
/// }
/// let mut x = [1.0, 0.0];
/// let mut rk4 = nullspace::sim::Rk4::new(2);
/// rk4.step(&mut Spring, 0.0, &mut x, 0.1).unwrap();
/// // the Taylor series of cos h to h⁴: 1 − h²/2 + h⁴/24
/// assert!((x[0] - (1.0 - 0.005 + 0.0001 / 24.0)).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Buffers for dimension n.
    ///
    /// ```
    /// use nullspace::sim::OdeSystem;
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         (dx[0], dx[1]) = (x[1], -x[0]);
    ///         Ok(())
    ///     }
    /// }
    /// let mut x = [1.0, 0.0];
    /// assert!(nullspace::sim::Rk4::new(2).step(&mut Spring, 0.0, &mut x, 0.1).is_ok());
    /// assert!(nullspace::sim::Rk4::new(3).step(&mut Spring, 0.0, &mut x, 0.1).is_err()); // sized for 3
    /// ```
    pub fn new(n: usize) -> Self {
        Rk4 {
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            tmp: vec![0.0; n],
        }
    }

    /// One step of size `dt` from (t, x), in place.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when `x` is not of the system's (and the buffers') dimension; the
    /// system's errors; [`crate::NumericError::Diverged`] for a non-finite derivative or state.
    ///
    /// ```
    /// use nullspace::sim::OdeSystem;
    /// /// The harmonic oscillator q̈ = −q as x = [q; v].
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         dx[0] = x[1];
    ///         dx[1] = -x[0];
    ///         Ok(())
    ///     }
    /// }
    /// let mut rk4 = nullspace::sim::Rk4::new(2);
    /// assert!(rk4.step(&mut Spring, 0.0, &mut [1.0, 0.0, 0.0], 0.1).is_err()); // wrong length
    /// ```
    pub fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &mut [f64],
        dt: f64,
    ) -> Result<()> {
        self.step_from(sys, t, x, dt, None)
    }

    /// One step, with the first stage `k1 = f(t, x)` given when the caller already has it
    /// (e.g. from recording the state), which saves one evaluation.
    ///
    /// # Errors
    ///
    /// As [`Rk4::step`], and [`Error::Dimension`] for a `k1` of the wrong length.
    ///
    /// ```
    /// use nullspace::sim::OdeSystem;
    /// /// The harmonic oscillator q̈ = −q as x = [q; v].
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         dx[0] = x[1];
    ///         dx[1] = -x[0];
    ///         Ok(())
    ///     }
    /// }
    /// let (mut a, mut b) = ([1.0, 0.0], [1.0, 0.0]);
    /// let mut rk4 = nullspace::sim::Rk4::new(2);
    /// rk4.step(&mut Spring, 0.0, &mut a, 0.1).unwrap();
    /// rk4.step_from(&mut Spring, 0.0, &mut b, 0.1, Some(&[0.0, -1.0])).unwrap(); // k1 = f(0, x)
    /// assert_eq!(a, b);
    /// ```
    pub fn step_from<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &mut [f64],
        dt: f64,
        k1_known: Option<&[f64]>,
    ) -> Result<()> {
        let n = x.len();
        if n != sys.dim() || self.tmp.len() != n {
            return Err(Error::Dimension {
                what: "state".into(),
                expected: sys.dim(),
                got: n,
            });
        }
        let [k1, k2, k3, k4] = &mut self.k;
        match k1_known {
            Some(k) if k.len() == n => k1.copy_from_slice(k),
            _ => sys.derivative(t, x, k1)?,
        }
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * dt * k1[i];
        }
        sys.derivative(t + 0.5 * dt, &self.tmp, k2)?;
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * dt * k2[i];
        }
        sys.derivative(t + 0.5 * dt, &self.tmp, k3)?;
        for i in 0..n {
            self.tmp[i] = x[i] + dt * k3[i];
        }
        sys.derivative(t + dt, &self.tmp, k4)?;
        for i in 0..n {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        check("state", t + dt, x)
    }
}

/// Symplectic (semi-implicit) Euler for `x = [q; v]` with `q̇ = v`: the system's derivative
/// must return `[v; a]`; only its `a` half is used. `v ← v + Δt a(t, q, v)`, then
/// `q ← q + Δt v` with the new v (Hairer, Lubich & Wanner, *Geometric Numerical
/// Integration*, 2006, ch. I).
///
/// # Examples
///
/// ```
/// use nullspace::sim::OdeSystem;
/// /// The harmonic oscillator q̈ = −q as x = [q; v].
/// struct Spring;
/// impl OdeSystem for Spring {
///     fn dim(&self) -> usize { 2 }
///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
///         dx[0] = x[1];
///         dx[1] = -x[0];
///         Ok(())
///     }
/// }
/// let mut x = [1.0, 0.0];
/// let mut euler = nullspace::sim::SemiImplicitEuler::new(2);
/// euler.step(&mut Spring, 0.0, &mut x, 0.1).unwrap();
/// assert_eq!(x, [1.0 - 0.01, -0.1]); // v = −0.1 first, then q moves with it
/// // symplectic: the energy error stays bounded over many periods
/// for i in 0..10_000 {
///     euler.step(&mut Spring, i as f64 * 0.1, &mut x, 0.1).unwrap();
/// }
/// assert!(((x[0] * x[0] + x[1] * x[1]) - 1.0).abs() < 0.1);
/// ```
#[derive(Debug, Clone)]
pub struct SemiImplicitEuler {
    dx: Vec<f64>,
}

impl SemiImplicitEuler {
    /// Buffers for dimension n = 2·nq.
    ///
    /// ```
    /// use nullspace::sim::OdeSystem;
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         (dx[0], dx[1]) = (x[1], -x[0]);
    ///         Ok(())
    ///     }
    /// }
    /// let mut x = [1.0, 0.0];
    /// assert!(nullspace::sim::SemiImplicitEuler::new(2).step(&mut Spring, 0.0, &mut x, 0.1).is_ok());
    /// assert!(nullspace::sim::SemiImplicitEuler::new(4).step(&mut Spring, 0.0, &mut x, 0.1).is_err());
    /// ```
    pub fn new(n: usize) -> Self {
        SemiImplicitEuler { dx: vec![0.0; n] }
    }

    /// One step of size `dt` from (t, x), in place.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] when `x` is not of the system's dimension or of odd length; the
    /// system's errors; [`crate::NumericError::Diverged`] for a non-finite derivative or state.
    ///
    /// ```
    /// use nullspace::sim::OdeSystem;
    /// /// The harmonic oscillator q̈ = −q as x = [q; v].
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         dx[0] = x[1];
    ///         dx[1] = -x[0];
    ///         Ok(())
    ///     }
    /// }
    /// let mut euler = nullspace::sim::SemiImplicitEuler::new(2);
    /// let mut x = [0.0, 1.0];
    /// euler.step(&mut Spring, 0.0, &mut x, 0.5).unwrap();
    /// assert_eq!(x, [0.5, 1.0]);
    /// ```
    pub fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &mut [f64],
        dt: f64,
    ) -> Result<()> {
        let n = x.len();
        if n != sys.dim() || n % 2 != 0 || self.dx.len() != n {
            return Err(Error::Dimension {
                what: "mechanical state [q; v]".into(),
                expected: sys.dim(),
                got: n,
            });
        }
        let nq = n / 2;
        sys.derivative(t, x, &mut self.dx)?;
        for i in 0..nq {
            x[nq + i] += dt * self.dx[nq + i];
        }
        for i in 0..nq {
            x[i] += dt * x[nq + i];
        }
        check("state", t + dt, x)
    }
}

/// Tolerances of the adaptive integrator (the error norm is in the [module docs](self)).
///
/// # Examples
///
/// ```
/// use nullspace::sim::Tolerances;
/// let t = Tolerances { rtol: 1e-6, max_step: 0.01, ..Default::default() };
/// assert_eq!((t.atol, t.min_step), (1e-10, 1e-12));
/// assert!(t.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance (default 1e-8).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-10).
    pub atol: f64,
    /// Smallest step before giving up, s (default 1e-12).
    pub min_step: f64,
    /// Largest step, s (default ∞).
    pub max_step: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-8,
            atol: 1e-10,
            min_step: 1e-12,
            max_step: f64::INFINITY,
        }
    }
}

impl Tolerances {
    /// The smallest relative tolerance accepted (about 45 ε of double precision).
    ///
    /// ```
    /// use nullspace::sim::Tolerances;
    /// let at = Tolerances { rtol: Tolerances::MIN_RTOL, ..Default::default() };
    /// assert!(at.validate().is_ok());
    /// assert!(Tolerances { rtol: 1e-15, ..at }.validate().is_err());
    /// ```
    pub const MIN_RTOL: f64 = 1e-14;

    /// Checks the fields: `rtol`, `atol`, `min_step` positive and finite, `rtol` at least
    /// [`Tolerances::MIN_RTOL`], `max_step > min_step`.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] naming the field.
    ///
    /// ```
    /// use nullspace::sim::Tolerances;
    /// assert!(Tolerances { rtol: -1.0, ..Default::default() }.validate().is_err());
    /// let err = Tolerances { rtol: 1e-300, ..Default::default() }.validate().unwrap_err();
    /// assert!(err.to_string().contains("double precision"), "{err}");
    /// ```
    pub fn validate(&self) -> Result<()> {
        if self.rtol < Self::MIN_RTOL && self.rtol > 0.0 {
            return Err(Error::OutOfRange {
                what: "rtol".into(),
                message: format!(
                    "{:e}: below {:e}, a relative error double precision cannot resolve",
                    self.rtol,
                    Self::MIN_RTOL
                ),
            });
        }
        for (name, v) in [
            ("rtol", self.rtol),
            ("atol", self.atol),
            ("min_step", self.min_step),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::OutOfRange {
                    what: name.into(),
                    message: format!("{v}: must be a positive number"),
                });
            }
        }
        if !(self.max_step > self.min_step) {
            return Err(Error::OutOfRange {
                what: "max_step".into(),
                message: "must exceed min_step".into(),
            });
        }
        Ok(())
    }
}

/// Counts of an adaptive run.
///
/// # Examples
///
/// ```
/// use nullspace::sim::OdeSystem;
/// /// The harmonic oscillator q̈ = −q as x = [q; v].
/// struct Spring;
/// impl OdeSystem for Spring {
///     fn dim(&self) -> usize { 2 }
///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
///         dx[0] = x[1];
///         dx[1] = -x[0];
///         Ok(())
///     }
/// }
/// use nullspace::sim::{DormandPrince, StepStats, Tolerances};
/// let mut dp = DormandPrince::new(2, Tolerances::default(), 1.0).unwrap(); // too large a first step
/// let (mut t, mut x) = (0.0, [1.0, 0.0]);
/// dp.advance(&mut Spring, &mut t, &mut x, 1.0).unwrap();
/// assert!(dp.stats.accepted > 1 && dp.stats.rejected >= 1);
/// assert_eq!(StepStats::default().accepted, 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// Dormand–Prince 5(4), adaptive, with first-same-as-last (Dormand & Prince 1980; the
/// tableau of Hairer, Nørsett & Wanner, *Solving ODEs I*, Table II.5.2). Error norm and step
/// control in the [module docs](self).
///
/// # Examples
///
/// ```
/// use nullspace::sim::OdeSystem;
/// /// The harmonic oscillator q̈ = −q as x = [q; v].
/// struct Spring;
/// impl OdeSystem for Spring {
///     fn dim(&self) -> usize { 2 }
///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
///         dx[0] = x[1];
///         dx[1] = -x[0];
///         Ok(())
///     }
/// }
/// use nullspace::sim::{DormandPrince, Tolerances};
/// let mut dp = DormandPrince::new(2, Tolerances { rtol: 1e-10, atol: 1e-12, ..Default::default() }, 1e-3).unwrap();
/// let (mut t, mut x) = (0.0, [1.0, 0.0]);
/// for k in 1..=10 {
///     dp.advance(&mut Spring, &mut t, &mut x, k as f64).unwrap(); // sample at t = 1, 2, …
/// }
/// assert!((x[0] - 10f64.cos()).abs() < 1e-8 && (x[1] + 10f64.sin()).abs() < 1e-8);
/// ```
#[derive(Debug, Clone)]
pub struct DormandPrince {
    tol: Tolerances,
    k: [Vec<f64>; 7],
    y: Vec<f64>,
    y_new: Vec<f64>,
    h: f64,
    fsal_valid: bool,
    step_limit: usize,
    /// Accepted and rejected steps since creation.
    pub stats: StepStats,
}

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights (= the last row of A).
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// Fourth-order (embedded) weights.
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

impl DormandPrince {
    /// Buffers for dimension n; `initial_step` seeds the step size.
    ///
    /// # Errors
    ///
    /// [`Error::OutOfRange`] for invalid tolerances or an initial step that is not
    /// positive and finite.
    ///
    /// ```
    /// use nullspace::sim::{DormandPrince, Tolerances};
    /// assert!(DormandPrince::new(6, Tolerances::default(), 1e-3).is_ok());
    /// assert!(DormandPrince::new(6, Tolerances::default(), 0.0).is_err());
    /// ```
    pub fn new(n: usize, tol: Tolerances, initial_step: f64) -> Result<Self> {
        tol.validate()?;
        if !(initial_step > 0.0 && initial_step.is_finite()) {
            return Err(Error::OutOfRange {
                what: "initial step".into(),
                message: format!("{initial_step}: must be positive"),
            });
        }
        Ok(DormandPrince {
            tol,
            k: std::array::from_fn(|_| vec![0.0; n]),
            y: vec![0.0; n],
            y_new: vec![0.0; n],
            h: initial_step,
            fsal_valid: false,
            step_limit: usize::MAX,
            stats: StepStats::default(),
        })
    }

    /// Caps the steps attempted (accepted + rejected, counted since creation): once `limit`
    /// are taken, [`DormandPrince::advance`] stops with an error and
    /// [`DormandPrince::step_limit_reached`] is true. Without a cap, a step size that
    /// collapses without falling below `min_step` could run for hours.
    ///
    /// ```
    /// use nullspace::sim::{DormandPrince, OdeSystem, Tolerances};
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         (dx[0], dx[1]) = (x[1], -x[0]);
    ///         Ok(())
    ///     }
    /// }
    /// let tight = Tolerances { rtol: 1e-12, atol: 1e-14, ..Default::default() };
    /// let mut dp = DormandPrince::new(2, tight, 1e-3).unwrap().with_step_limit(50);
    /// let (mut t, mut x) = (0.0, [1.0, 0.0]);
    /// let err = dp.advance(&mut Spring, &mut t, &mut x, 100.0).unwrap_err();
    /// assert!(dp.step_limit_reached() && err.to_string().contains("50 steps"), "{err}");
    /// assert!(t > 0.0 && t < 100.0); // the state is the last accepted one
    /// ```
    pub fn with_step_limit(mut self, limit: usize) -> Self {
        self.step_limit = limit;
        self
    }

    /// Whether the cap of [`DormandPrince::with_step_limit`] has been reached.
    ///
    /// ```
    /// let dp = nullspace::sim::DormandPrince::new(2, Default::default(), 1e-3).unwrap();
    /// assert!(!dp.step_limit_reached());
    /// ```
    pub fn step_limit_reached(&self) -> bool {
        self.stats.accepted.saturating_add(self.stats.rejected) >= self.step_limit
    }

    /// Advances (t, x) to exactly `t_end`, with as many adaptive steps as needed. The state
    /// is only changed by accepted steps.
    ///
    /// # Errors
    ///
    /// [`Error::Dimension`] for a state of the wrong length, the system's errors,
    /// [`crate::NumericError::Diverged`] for a non-finite derivative or when the step falls
    /// below `min_step` or the step budget is spent.
    ///
    /// ```
    /// use nullspace::sim::OdeSystem;
    /// /// The harmonic oscillator q̈ = −q as x = [q; v].
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         dx[0] = x[1];
    ///         dx[1] = -x[0];
    ///         Ok(())
    ///     }
    /// }
    /// use nullspace::sim::{DormandPrince, Tolerances};
    /// let mut dp = DormandPrince::new(2, Tolerances::default(), 1e-2).unwrap();
    /// let (mut t, mut x) = (0.0, [0.0, 1.0]);
    /// dp.advance(&mut Spring, &mut t, &mut x, 0.5).unwrap();
    /// assert!((x[0] - 0.5f64.sin()).abs() < 1e-8);
    /// ```
    pub fn advance<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
    ) -> Result<()> {
        let n = x.len();
        if n != sys.dim() || self.y.len() != n {
            return Err(Error::Dimension {
                what: "state".into(),
                expected: sys.dim(),
                got: n,
            });
        }
        while *t < t_end {
            if self.step_limit_reached() {
                return Err(NumericError::Diverged {
                    what: "adaptive step".into(),
                    time: *t,
                    message: format!(
                        "stopped at t = {} s after {} steps (accepted + rejected), the limit of this run",
                        *t, self.step_limit
                    ),
                }
                .into());
            }
            let mut h = self.h.min(self.tol.max_step);
            let last = *t + h >= t_end;
            if last {
                h = t_end - *t;
            }
            if !self.fsal_valid {
                sys.derivative(*t, x, &mut self.k[0])?;
                check("derivative", *t, &self.k[0])?;
                self.fsal_valid = true;
            }
            for s in 1..7 {
                for i in 0..n {
                    let mut acc = x[i];
                    for j in 0..s {
                        acc += h * A[s][j] * self.k[j][i];
                    }
                    self.y[i] = acc;
                }
                sys.derivative(*t + C[s] * h, &self.y, &mut self.k[s])?;
            }
            // y (after stage 7) is the fifth-order solution (FSAL: k[6] = f(t + h, y5))
            let mut err2 = 0.0;
            for i in 0..n {
                let y5: f64 = x[i] + h * (0..7).map(|j| B5[j] * self.k[j][i]).sum::<f64>();
                let y4: f64 = x[i] + h * (0..7).map(|j| B4[j] * self.k[j][i]).sum::<f64>();
                self.y_new[i] = y5;
                let sc = self.tol.atol + self.tol.rtol * x[i].abs().max(y5.abs());
                let e = (y5 - y4) / sc;
                err2 += e * e;
            }
            let mut err = (err2 / n.max(1) as f64).sqrt();
            if !err.is_finite() && self.y_new.iter().all(|y| y.is_finite()) {
                // a finite step whose error overflowed the tolerance scale: far too large
                err = f64::MAX;
            }
            if !err.is_finite() {
                return Err(NumericError::Diverged {
                    what: "state".into(),
                    time: *t,
                    message: format!("not finite at t = {t} s (the simulation diverged)", t = *t),
                }
                .into());
            }
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                *t = if last { t_end } else { *t + h };
                x.copy_from_slice(&self.y_new);
                let (first, rest) = self.k.split_at_mut(6);
                first[0].copy_from_slice(&rest[0]);
                self.stats.accepted += 1;
                if !last {
                    self.h = h * factor;
                }
            } else {
                self.stats.rejected += 1;
                self.h = h * factor.min(1.0);
                if self.h < self.tol.min_step {
                    return Err(NumericError::Diverged {
                        what: "adaptive step".into(),
                        time: *t,
                        message: format!(
                            "the step fell below {} s at t = {} s: the problem is too stiff or diverges",
                            self.tol.min_step, *t
                        ),
                    }
                    .into());
                }
            }
        }
        Ok(())
    }

    /// Forget the stored derivative (call after changing x from outside, e.g. a projection).
    ///
    /// ```
    /// use nullspace::sim::OdeSystem;
    /// /// The harmonic oscillator q̈ = −q as x = [q; v].
    /// struct Spring;
    /// impl OdeSystem for Spring {
    ///     fn dim(&self) -> usize { 2 }
    ///     fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> nullspace::Result<()> {
    ///         dx[0] = x[1];
    ///         dx[1] = -x[0];
    ///         Ok(())
    ///     }
    /// }
    /// use nullspace::sim::{DormandPrince, Tolerances};
    /// let mut dp = DormandPrince::new(2, Tolerances::default(), 1e-2).unwrap();
    /// let (mut t, mut x) = (0.0, [1.0, 0.0]);
    /// dp.advance(&mut Spring, &mut t, &mut x, 0.5).unwrap();
    /// x = [1.0, 0.0]; // restart from outside: the stored f(t, x) is stale
    /// dp.reset();
    /// dp.advance(&mut Spring, &mut t, &mut x, 1.0).unwrap();
    /// assert!((x[0] - 0.5f64.cos()).abs() < 1e-8);
    /// ```
    pub fn reset(&mut self) {
        self.fsal_valid = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The harmonic oscillator ẍ = −ω² x as [x; v].
    struct Oscillator {
        w2: f64,
        calls: usize,
    }

    impl OdeSystem for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
            self.calls += 1;
            dx[0] = x[1];
            dx[1] = -self.w2 * x[0];
            Ok(())
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |dt: f64| {
            let mut sys = Oscillator { w2: 4.0, calls: 0 };
            let mut rk = Rk4::new(2);
            let mut x = [1.0, 0.0];
            let steps = (2.0 / dt).round() as usize;
            for k in 0..steps {
                rk.step(&mut sys, k as f64 * dt, &mut x, dt).unwrap();
            }
            (x[0] - (2.0f64 * 2.0).cos()).abs()
        };
        let (e1, e2) = (err(0.01), err(0.005));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.2, "observed order {order}");
    }

    #[test]
    fn dormand_prince_meets_its_tolerance_and_counts_steps() {
        let mut sys = Oscillator { w2: 1.0, calls: 0 };
        let tol = Tolerances {
            rtol: 1e-10,
            atol: 1e-12,
            ..Default::default()
        };
        let mut dp = DormandPrince::new(2, tol, 0.1).unwrap();
        let (mut t, mut x) = (0.0, [1.0, 0.0]);
        for k in 1..=10 {
            dp.advance(&mut sys, &mut t, &mut x, k as f64).unwrap();
            assert_eq!(t, k as f64);
        }
        assert!((x[0] - 10f64.cos()).abs() < 1e-8, "{}", x[0] - 10f64.cos());
        assert!((x[1] + 10f64.sin()).abs() < 1e-8);
        assert!(dp.stats.accepted > 10);
        // a far too large first step is rejected, then recovered
        let mut dp = DormandPrince::new(2, tol, 5.0).unwrap();
        let (mut t, mut x) = (0.0, [1.0, 0.0]);
        dp.advance(&mut sys, &mut t, &mut x, 1.0).unwrap();
        assert!(dp.stats.rejected > 0);
        assert!((x[0] - 1f64.cos()).abs() < 1e-8);
    }

    #[test]
    fn semi_implicit_euler_keeps_energy_bounded() {
        let mut sys = Oscillator { w2: 1.0, calls: 0 };
        let mut se = SemiImplicitEuler::new(2);
        let mut x = [1.0, 0.0];
        let dt = 0.05;
        let mut max_dev: f64 = 0.0;
        for k in 0..20000 {
            se.step(&mut sys, k as f64 * dt, &mut x, dt).unwrap();
            let e = 0.5 * (x[0] * x[0] + x[1] * x[1]);
            max_dev = max_dev.max((e - 0.5).abs());
        }
        // 1000 s of oscillation: bounded, O(dt) energy error, no drift
        assert!(max_dev < 0.05, "{max_dev}");
    }

    #[test]
    fn divergence_is_reported() {
        struct Blow;
        impl OdeSystem for Blow {
            fn dim(&self) -> usize {
                1
            }
            fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
                dx[0] = x[0] * x[0];
                Ok(())
            }
        }
        let mut rk = Rk4::new(1);
        let mut x = [1.0];
        let mut failed = false;
        for k in 0..2000 {
            if rk.step(&mut Blow, k as f64 * 0.01, &mut x, 0.01).is_err() {
                failed = true;
                break;
            }
        }
        assert!(failed, "x = 1/(1 − t) blows up at t = 1");
    }
}
