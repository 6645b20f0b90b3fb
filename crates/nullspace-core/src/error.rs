//! The library's one error type.
//!
//! `Error` is for misuse and bad input: a malformed file, an unknown name, a vector of the
//! wrong length, a non-finite number, a physically impossible inertia. Numerical outcomes
//! (a singular configuration, an infeasible constraint) are never errors: they come back as
//! a status inside the result of the algorithm that met them.
//!
//! # Examples
//!
//! ```
//! use nullspace::{builtin, Error};
//! // bad input is an error, with a message that names the problem …
//! let err = builtin::load("ur5").unwrap().frame_id("tool").unwrap_err();
//! assert!(matches!(err, Error::UnknownName { kind: "frame", .. }));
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
    /// An argument out of its domain (a negative tolerance, an unsupported option, …).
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

/// Checks that every entry of `values` is finite.
pub(crate) fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(Error::NonFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
    }
}
