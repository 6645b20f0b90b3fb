//! Python exception classes mirroring [`nullspace::ErrorKind`], and the conversion of a
//! library [`nullspace::Error`] into one of them (same message).
//!
//! | `ErrorKind` | exception (all derive from `nullspace.NullspaceError`) |
//! |---|---|
//! | `Argument` | `ArgumentError` (also a `ValueError`) |
//! | `Model` | `ModelError` |
//! | `Numeric` | `NumericError` (also an `ArithmeticError`) |
//! | `Load` | `LoadError` |
//! | `Io` | `IoError` (also an `OSError`) |
//!
//! The classes are made in Python (`python/nullspace/_errors.py`, so that each can also
//! derive from the builtin exception a Python user would catch) and looked up once here.

use nullspace::ErrorKind;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

/// The exception classes, looked up in `nullspace._errors` on first use.
static CLASSES: PyOnceLock<[Py<PyType>; 6]> = PyOnceLock::new();

/// Index of each class in [`CLASSES`].
#[derive(Clone, Copy)]
pub(crate) enum Class {
    /// `NullspaceError`.
    Base = 0,
    /// `ArgumentError`.
    Argument = 1,
    /// `ModelError`.
    Model = 2,
    /// `NumericError`.
    Numeric = 3,
    /// `LoadError`.
    Load = 4,
    /// `IoError`.
    Io = 5,
}

const NAMES: [&str; 6] = [
    "NullspaceError",
    "ArgumentError",
    "ModelError",
    "NumericError",
    "LoadError",
    "IoError",
];

fn classes(py: Python<'_>) -> PyResult<&[Py<PyType>; 6]> {
    CLASSES.get_or_try_init(py, || {
        let module = py.import("nullspace._errors")?;
        let get = |name: &str| -> PyResult<Py<PyType>> {
            Ok(module.getattr(name)?.cast_into::<PyType>()?.unbind())
        };
        Ok([
            get(NAMES[0])?,
            get(NAMES[1])?,
            get(NAMES[2])?,
            get(NAMES[3])?,
            get(NAMES[4])?,
            get(NAMES[5])?,
        ])
    })
}

/// A Python exception of `class` with `message`.
pub(crate) fn new_err(class: Class, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| match classes(py) {
        Ok(all) => PyErr::from_type(all[class as usize].bind(py).clone(), message),
        Err(e) => e,
    })
}

/// An `ArgumentError` with `message` (bad input detected by the bindings themselves: an
/// array of the wrong shape or type).
pub(crate) fn argument(message: impl Into<String>) -> PyErr {
    new_err(Class::Argument, message)
}

/// The exception class of a library error's kind.
pub(crate) fn class_of(kind: ErrorKind) -> Class {
    match kind {
        ErrorKind::Argument => Class::Argument,
        ErrorKind::Model => Class::Model,
        ErrorKind::Numeric => Class::Numeric,
        ErrorKind::Load => Class::Load,
        ErrorKind::Io => Class::Io,
        // `ErrorKind` is non-exhaustive: a new kind is still a NullspaceError
        _ => Class::Base,
    }
}

/// The Python exception for a library error: its kind's class, its message.
pub(crate) fn to_py(e: nullspace::Error) -> PyErr {
    // the library's message, with its Rust advice said the Python way
    let message = e.to_string().replace("Data::new(&model)", "model.data()");
    new_err(class_of(e.kind()), message)
}

/// `From`-style conversion of library results: `result.py()?`.
pub(crate) trait IntoPy<T> {
    /// The value, or the library error as its Python exception.
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for nullspace::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// Nothing to register: the classes live in `nullspace._errors` (pure Python).
pub(crate) fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
