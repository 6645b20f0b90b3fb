//! The library's one error type, and the policy of what is an error.
//!
//! # Policy: error or status?
//!
//! * **An [`Error`] is misuse or bad input**: a malformed file, an unknown name, a vector of
//!   the wrong length, a non-finite number, a tolerance out of its domain, a physically
//!   impossible model, an operation the model does not support. The caller must change what
//!   it passes.
//! * **A numerical outcome is a status**, not an error, wherever the algorithm can still
//!   return something meaningful: a singular stack, a saturated task, an infeasible bound,
//!   a stopped iteration come back inside the result of the algorithm that met them, with
//!   diagnostics (e.g. [`crate::singularity::StackAnalysis`], the HQP's
//!   [`crate::redundancy::hqp::HqpStatus`], the IK's [`crate::redundancy::ik::IkStatus`]).
//! * **The few numerical outcomes that leave no result** (forward dynamics with a `B(q)` that is
//!   singular *at this configuration*, an overflow to ±∞, a diverged simulation) are
//!   [`Error::Numeric`] carrying a [`NumericError`]: never a silent NaN, and never confused with
//!   bad input ([`ErrorKind::Numeric`]).
//!
//! Every error belongs to one [`ErrorKind`] ([`Error::kind`]: argument, model, numeric, load,
//! io), the level at which a binding maps errors to exception classes; callers that branch on
//! the cause match the structured variants ([`Error::Dimension`], [`Error::NonFinite`],
//! [`Error::UnknownName`], [`Error::OutOfRange`], [`Error::Unsupported`],
//! [`Error::WorkspaceMismatch`], [`NumericError::SingularInertia`], …). The messages name what
//! is wrong and where; match variants, not message text.
//!
//! # Examples
//!
//! ```
//! use nullspace::{builtin, Error, ErrorKind};
//! // bad input is an error, with a message that names the problem …
//! let err = builtin::load("ur5").unwrap().frame_id("tool").unwrap_err();
//! assert!(matches!(err, Error::UnknownName { kind: "frame", .. }));
//! assert_eq!(err.kind(), ErrorKind::Argument);
//! assert!(err.to_string().starts_with("unknown frame 'tool' (known: "));
//! // … a singular configuration is not: the analysis reports it
//! ```

use std::fmt;

/// Where in an input something went wrong: a file (or other source) and, when known, a line
/// and column (1-based). Displays as `source[:line[:column]]`.
///
/// # Examples
///
/// ```
/// use nullspace::error::Location;
/// let mut at = Location::source("robot.urdf");
/// assert_eq!(at.to_string(), "robot.urdf");
/// at.line = Some(12);
/// at.column = Some(3);
/// assert_eq!(at.to_string(), "robot.urdf:12:3");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    /// File path, `builtin:NAME`, or another label of the input.
    pub source: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
}

impl Location {
    /// A location naming only its source.
    ///
    /// ```
    /// let at = nullspace::error::Location::source("builtin:ur5");
    /// assert_eq!((at.source.as_str(), at.line), ("builtin:ur5", None));
    /// ```
    pub fn source(source: impl Into<String>) -> Self {
        Location {
            source: source.into(),
            line: None,
            column: None,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        Ok(())
    }
}

/// Every error the library reports.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, kinematics, Data, Error};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let err = kinematics::forward_kinematics(&model, &mut data, &[0.0]).unwrap_err();
/// assert!(matches!(err, Error::Dimension { expected: 2, got: 1, .. }));
/// let err = kinematics::forward_kinematics(&model, &mut data, &[0.0, f64::NAN]).unwrap_err();
/// assert!(matches!(err, Error::NonFinite { index: 1, .. }));
/// assert!(matches!(builtin::load("kuka"), Err(Error::UnknownName { .. })));
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file that is not well-formed (XML, TOML, JSON) or does not follow its schema.
    #[error("{location}: {message}")]
    Parse {
        /// Where.
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// A model that is well-formed but not a valid robot: a joint whose parent is missing,
    /// a loop in the tree, a zero-length axis, a duplicate name, …
    #[error("{element}: {message}")]
    InvalidModel {
        /// The element at fault, e.g. `joint 'elbow'` or `link 'link2'`, with its source.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// Physically impossible inertial parameters.
    #[error("link '{link}'{}: invalid inertia: {reason}", line_suffix(.line))]
    InvalidInertia {
        /// The link carrying the inertia.
        link: String,
        /// 1-based line of the link in its file, when known.
        line: Option<usize>,
        /// Negative mass, not positive semi-definite, triangle inequality violated, …
        reason: String,
    },
    /// A name (joint, frame, link, parameter) that the model does not have.
    #[error("unknown {kind} '{name}'{}", known_list(.known))]
    UnknownName {
        /// `joint`, `frame`, `link`, `parameter`, …
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The names that exist (possibly truncated), to help the user.
        known: Vec<String>,
    },
    /// A vector or matrix of the wrong size.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// What was passed, e.g. `q` or `v`.
        what: String,
        /// The size the model needs.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A NaN or infinite number where a finite one is needed.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// What was passed, e.g. `q`.
        what: String,
        /// Index of the first offending entry.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A number outside its domain or an index past the end: a negative tolerance, a lower
    /// bound above the upper one, a level the solver does not have.
    #[error("{what}: {message}")]
    OutOfRange {
        /// The argument, e.g. `rank_tolerance` or `bounds of joint 3`.
        what: String,
        /// The value and its domain.
        message: String,
    },
    /// An operation this model (or this kind of joint) does not support, e.g. the symbolic
    /// derivation of a spherical joint.
    #[error("{what}: {message}")]
    Unsupported {
        /// The operation or input, e.g. `symbolic derivation`.
        what: String,
        /// What the model has that the operation does not support.
        message: String,
    },
    /// A workspace or solver sized for another model or problem (a [`crate::Data`] of another
    /// model, a solver built for other level sizes).
    #[error("{what}: {message}")]
    WorkspaceMismatch {
        /// The workspace, e.g. `data` or `priority solver`.
        what: String,
        /// Both shapes, and how to make a matching workspace.
        message: String,
    },
    /// A numerical outcome that leaves no result: see [`NumericError`] and the policy in the
    /// module docs.
    #[error(transparent)]
    Numeric(#[from] NumericError),
    /// Any other invalid argument (an inconsistent combination of options, a call out of
    /// order, …).
    #[error("{what}: {message}")]
    InvalidArgument {
        /// The argument.
        what: String,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
}

/// The category of an [`Error`]: what a caller (or a binding's exception class) does about it.
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data, ErrorKind};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let err = dynamics::rnea(&model, &mut data, &[0.0], &[0.0; 2], &[0.0; 2]).unwrap_err();
/// assert_eq!(err.kind(), ErrorKind::Argument);
/// // b11 = I1 + I2 + m2 (q2 − d)² overflows: a numerical outcome, not bad input
/// let err = dynamics::crba(&model, &mut data, &[0.1, 1e200]).unwrap_err();
/// assert_eq!(err.kind(), ErrorKind::Numeric);
/// assert_eq!(builtin::load("kuka").unwrap_err().kind(), ErrorKind::Argument);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Bad input to a function: a size, a non-finite number, an unknown name, a value out of
    /// its domain, a workspace of another model.
    Argument,
    /// A model that is not a valid robot, or that the operation does not support.
    Model,
    /// A numerical outcome that leaves no result (singular `B(q)` at this configuration,
    /// overflow, a diverged simulation).
    Numeric,
    /// A file that does not parse or does not follow its schema.
    Load,
    /// A file that could not be read or written.
    Io,
}

impl Error {
    /// The category of this error (see the module docs for the policy).
    ///
    /// # Examples
    ///
    /// ```
    /// use nullspace::{Error, ErrorKind};
    /// let e = Error::out_of_range("rank_tolerance", "-1: must be a finite number ≥ 0");
    /// assert_eq!(e.kind(), ErrorKind::Argument);
    /// assert_eq!(e.to_string(), "rank_tolerance: -1: must be a finite number ≥ 0");
    /// ```
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Parse { .. } => ErrorKind::Load,
            Error::InvalidModel { .. }
            | Error::InvalidInertia { .. }
            | Error::Unsupported { .. } => ErrorKind::Model,
            Error::UnknownName { .. }
            | Error::Dimension { .. }
            | Error::NonFinite { .. }
            | Error::OutOfRange { .. }
            | Error::WorkspaceMismatch { .. }
            | Error::InvalidArgument { .. } => ErrorKind::Argument,
            Error::Numeric(_) => ErrorKind::Numeric,
            Error::Io { .. } => ErrorKind::Io,
        }
    }

    /// [`Error::InvalidArgument`] from its two parts.
    ///
    /// ```
    /// let e = nullspace::Error::invalid_argument("SNS solve", "no level loaded");
    /// assert_eq!(e.to_string(), "SNS solve: no level loaded");
    /// ```
    pub fn invalid_argument(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidArgument {
            what: what.into(),
            message: message.into(),
        }
    }

    /// [`Error::OutOfRange`] from its two parts.
    ///
    /// ```
    /// let e = nullspace::Error::out_of_range("max_step", "must exceed min_step");
    /// assert!(matches!(e, nullspace::Error::OutOfRange { .. }));
    /// ```
    pub fn out_of_range(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::OutOfRange {
            what: what.into(),
            message: message.into(),
        }
    }

    /// [`Error::Unsupported`] from its two parts.
    ///
    /// ```
    /// let e = nullspace::Error::unsupported("symbolic derivation", "1-DoF joints only");
    /// assert_eq!(e.kind(), nullspace::ErrorKind::Model);
    /// ```
    pub fn unsupported(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Unsupported {
            what: what.into(),
            message: message.into(),
        }
    }

    /// [`Error::InvalidModel`] from its two parts: the element at fault and what is wrong.
    ///
    /// ```
    /// let e = nullspace::Error::invalid_model("joint 'elbow' (line 12)", "duplicate joint name");
    /// assert_eq!(e.to_string(), "joint 'elbow' (line 12): duplicate joint name");
    /// assert_eq!(e.kind(), nullspace::ErrorKind::Model);
    /// ```
    pub fn invalid_model(element: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidModel {
            element: element.into(),
            message: message.into(),
        }
    }

    /// [`Error::WorkspaceMismatch`] from its two parts.
    ///
    /// ```
    /// let e = nullspace::Error::workspace_mismatch("priority solver", "built for other level sizes");
    /// assert_eq!(e.kind(), nullspace::ErrorKind::Argument);
    /// ```
    pub fn workspace_mismatch(what: impl Into<String>, message: impl Into<String>) -> Self {
        Error::WorkspaceMismatch {
            what: what.into(),
            message: message.into(),
        }
    }
}

/// A numerical outcome that leaves an algorithm without a result. Not bad input: the same call
/// succeeds at another configuration or with smaller inputs ([`ErrorKind::Numeric`]).
///
/// # Examples
///
/// ```
/// use nullspace::{builtin, dynamics, Data, Error, NumericError};
/// let model = builtin::load("rp-line").unwrap();
/// let mut data = Data::new(&model);
/// let err = dynamics::crba(&model, &mut data, &[0.1, 1e200]).unwrap_err();
/// assert!(matches!(err, Error::Numeric(NumericError::Overflow { index: 0, .. })), "{err}");
/// assert!(err.to_string().ends_with("the inputs are too large"));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NumericError {
    /// The joint-space inertia matrix `B(q)` is singular at this configuration (the model
    /// itself can be valid: [`crate::dynamics::check_mass_distribution`] passes).
    #[error("{element}: {message}")]
    SingularInertia {
        /// The joint or coordinate whose pivot failed, e.g. `coordinate 'q3'`.
        element: String,
        /// Index of the failed pivot (joint velocity index or generalized coordinate).
        index: usize,
        /// The explanation.
        message: String,
    },
    /// A result (or an intermediate such as an articulated inertia) overflowed to ±∞ or NaN.
    #[error("{what}: {message}")]
    Overflow {
        /// The algorithm or input, e.g. `crba` or `q`.
        what: String,
        /// Index of the first non-finite entry.
        index: usize,
        /// The value found.
        value: f64,
        /// The explanation.
        message: String,
    },
    /// A time integration that left the finite numbers or could not keep its step.
    #[error("{what}: {message}")]
    Diverged {
        /// The quantity, e.g. `state` or `adaptive step`.
        what: String,
        /// The simulation time at which it happened, s.
        time: f64,
        /// The explanation.
        message: String,
    },
}

fn line_suffix(line: &Option<usize>) -> String {
    line.map(|l| format!(" (line {l})")).unwrap_or_default()
}

fn known_list(known: &[String]) -> String {
    if known.is_empty() {
        return String::new();
    }
    const SHOWN: usize = 12;
    let mut s = String::from(" (known: ");
    for (i, k) in known.iter().take(SHOWN).enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        s.push_str(k);
    }
    if known.len() > SHOWN {
        s.push_str(&format!(", … {} more", known.len() - SHOWN));
    }
    s.push(')');
    s
}

/// The library's result type, `Result<T, Error>`.
///
/// # Examples
///
/// ```
/// fn dof(name: &str) -> nullspace::Result<usize> {
///     Ok(nullspace::builtin::load(name)?.nq())
/// }
/// assert_eq!(dof("panda").unwrap(), 8); // 7 arm joints, one finger coordinate (the other mimics it)
/// ```
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks that `values` has `expected` entries, all finite.
#[inline]
pub(crate) fn check_vector(what: &str, values: &[f64], expected: usize) -> Result<()> {
    check_length(what, expected, values.len())?;
    check_finite(what, values)
}

/// [`Error::Dimension`] unless `got == expected`.
#[doc(hidden)]
pub fn check_length(what: &str, expected: usize, got: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::Dimension {
            what: what.to_string(),
            expected,
            got,
        })
    }
}

/// Checks that every entry of `values` is finite. Inline: the few instructions of the
/// test stay in the caller (no call, no saved registers), the search for the entry to
/// report is out of line.
#[inline(always)]
pub(crate) fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    if all_finite(values) {
        Ok(())
    } else {
        first_non_finite(what, values)
    }
}

/// True when every entry is finite: `x · 0` is ±0 for a finite `x` and NaN for ±∞ or NaN,
/// summed in four lanes without a branch per entry. Past four entries the tail is the last
/// four entries (overlapping the last whole chunk: an entry looked at twice changes nothing),
/// so that there is no scalar loop.
#[inline(always)]
fn all_finite(values: &[f64]) -> bool {
    let mut lanes = [0.0f64; 4];
    if let Some(last) = values.last_chunk::<4>() {
        for c in values.chunks_exact(4) {
            for (l, x) in lanes.iter_mut().zip(c) {
                *l += x * 0.0;
            }
        }
        for (l, x) in lanes.iter_mut().zip(last) {
            *l += x * 0.0;
        }
    } else {
        for x in values {
            lanes[0] += x * 0.0;
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) == 0.0
}

/// The error of [`check_finite`] (the index of the first entry that is not finite).
#[cold]
#[inline(never)]
fn first_non_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(Error::NonFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
    }
}
