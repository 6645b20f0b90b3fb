//! A direct `METH_FASTCALL` entry for the hottest per-call functions (`rnea`, `crba`,
//! `frame_jacobian`), in front of their pyo3 functions.
//!
//! pyo3's generated wrapper matches every argument against the signature (names, keywords,
//! defaults), extracts each one through its trait machinery and enters its trampoline
//! (thread-local GIL count, deferred reference counts): about 250 instructions per call,
//! more than the rest of the binding together once the output arrays are pooled
//! (`crate::outputs`). The entry here takes the common call, positional arguments of the
//! exact types (a `Model`, a `Data` not borrowed elsewhere, contiguous float64 vectors, a
//! frame name or index), and runs the kernel on them directly. Any other call (keywords,
//! lists, other dtypes, wrong types or counts) is handed, unchanged, to the pyo3 function,
//! which converts or raises exactly as before: both paths run the same kernel on the same
//! values, so results and errors do not depend on which path ran.
//!
//! The GIL is held by the caller (a C function called by the interpreter). A panic, which
//! the library never raises, is caught and becomes a `RuntimeError` rather than unwinding
//! into the interpreter.

use std::ffi::CString;
use std::os::raw::c_int;
use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::PyRuntimeError;
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyCFunction, PyDict, PyTuple};

/// The fast body of a function: `Some(result)` when it takes these positional arguments,
/// `None` to hand the call to the pyo3 function.
pub(crate) type Fast =
    for<'py> fn(Python<'py>, &[*mut ffi::PyObject]) -> Option<PyResult<Bound<'py, PyAny>>>;

/// The raw entry point of a function: its fast body, else its pyo3 function `slow`.
///
/// # Safety
///
/// Called by the interpreter as a `METH_FASTCALL | METH_KEYWORDS` function: the GIL held,
/// `args` holding `nargs` positional arguments followed by one value per name of
/// `kwnames` (a tuple of strings, or null).
#[allow(unsafe_code)]
pub(crate) unsafe fn dispatch(
    slow: &PyOnceLock<Py<PyAny>>,
    fast: Fast,
    args: *const *mut ffi::PyObject,
    nargs: ffi::Py_ssize_t,
    kwnames: *mut ffi::PyObject,
) -> *mut ffi::PyObject {
    // SAFETY: the interpreter holds the GIL while it calls a C function.
    let py = unsafe { Python::assume_attached() };
    let run = || -> PyResult<Bound<'_, PyAny>> {
        let n = usize::try_from(nargs).unwrap_or(0);
        let keywords = if kwnames.is_null() {
            None
        } else {
            // SAFETY: `kwnames` is a tuple (the calling convention).
            Some(unsafe { Bound::from_borrowed_ptr(py, kwnames) }.cast_into::<PyTuple>()?)
        };
        let total = n + keywords.as_ref().map_or(0, |k| k.len());
        // SAFETY: `args` has `nargs` + len(kwnames) entries (the calling convention).
        let all: &[*mut ffi::PyObject] = if total == 0 {
            &[]
        } else {
            unsafe { std::slice::from_raw_parts(args, total) }
        };
        let (positional, named) = all.split_at(n);
        if keywords.is_none()
            && let Some(result) = fast(py, positional)
        {
            return result;
        }
        // SAFETY: each entry is a live object borrowed for the call.
        let borrow = |p: &*mut ffi::PyObject| unsafe { Bound::from_borrowed_ptr(py, *p) };
        let tuple = PyTuple::new(py, positional.iter().map(borrow))?;
        let kwargs = match &keywords {
            None => None,
            Some(names) => {
                let d = PyDict::new(py);
                for (name, value) in names.iter().zip(named) {
                    d.set_item(name, borrow(value))?;
                }
                Some(d)
            }
        };
        let slow = slow.get(py).ok_or_else(|| {
            PyRuntimeError::new_err("nullspace: a function called before its registration")
        })?;
        slow.bind(py).call(tuple, kwargs.as_ref())
    };
    match catch_unwind(AssertUnwindSafe(run)) {
        Ok(Ok(result)) => result.into_ptr(),
        Ok(Err(e)) => {
            e.restore(py);
            std::ptr::null_mut()
        }
        Err(_) => {
            PyRuntimeError::new_err("nullspace: internal error (a panic), please report it")
                .restore(py);
            std::ptr::null_mut()
        }
    }
}

/// Defines `$name::{SLOW, entry}`: the pyo3 function's slot and the raw entry point that
/// runs `$fast`, else the pyo3 function (see [`dispatch`]). Registered with [`add`].
macro_rules! fast_entry {
    ($name:ident, $fast:path) => {
        pub(crate) mod $name {
            use pyo3::ffi;
            /// The pyo3 function, the path of every call that the fast body does not take.
            pub(crate) static SLOW: pyo3::sync::PyOnceLock<pyo3::Py<pyo3::PyAny>> =
                pyo3::sync::PyOnceLock::new();
            /// The `METH_FASTCALL | METH_KEYWORDS` entry point.
            ///
            /// # Safety
            ///
            /// Called by the interpreter only (see [`crate::fastcall::dispatch`]).
            #[allow(unsafe_code)]
            pub(crate) unsafe extern "C" fn entry(
                _module: *mut ffi::PyObject,
                args: *const *mut ffi::PyObject,
                nargs: ffi::Py_ssize_t,
                kwnames: *mut ffi::PyObject,
            ) -> *mut ffi::PyObject {
                // SAFETY: the interpreter's calling convention (see `dispatch`).
                unsafe { crate::fastcall::dispatch(&SLOW, $fast, args, nargs, kwnames) }
            }
        }
    };
}
pub(crate) use fast_entry;

/// The raw entry point type of [`fast_entry`].
pub(crate) type Entry = unsafe extern "C" fn(
    *mut ffi::PyObject,
    *const *mut ffi::PyObject,
    ffi::Py_ssize_t,
    *mut ffi::PyObject,
) -> *mut ffi::PyObject;

/// Adds `slow` (a pyo3 function) to `m` behind the raw entry `entry`: a builtin function
/// of the same name, docstring and signature, whose calls run the fast body or `slow`.
#[allow(unsafe_code)]
pub(crate) fn add(
    m: &Bound<'_, PyModule>,
    slow: Bound<'_, PyCFunction>,
    slot: &'static PyOnceLock<Py<PyAny>>,
    entry: Entry,
) -> PyResult<()> {
    let py = m.py();
    let name: String = slow.getattr("__name__")?.extract()?;
    let doc: Option<String> = slow.getattr("__doc__")?.extract()?;
    let signature: Option<String> = slow.getattr("__text_signature__")?.extract()?;
    let text = match signature {
        Some(sig) => format!("{name}{sig}\n--\n\n{}", doc.unwrap_or_default()),
        None => doc.unwrap_or_default(),
    };
    let c = |s: String| CString::new(s).map_err(|e| PyRuntimeError::new_err(e.to_string()));
    // the method table entry lives as long as the function, i.e. the process: leaked once
    // per module initialisation
    let def = Box::leak(Box::new(ffi::PyMethodDef {
        ml_name: c(name.clone())?.into_raw(),
        ml_meth: ffi::PyMethodDefPointer {
            PyCFunctionFastWithKeywords: entry,
        },
        ml_flags: ffi::METH_FASTCALL | ffi::METH_KEYWORDS as c_int,
        ml_doc: c(text)?.into_raw(),
    }));
    slot.set(py, slow.into_any().unbind()).ok();
    let module_name = m.name()?;
    // SAFETY: `def` is a valid, never freed method entry; `m` and its name are live
    // objects; the result is a new reference or null with an exception set.
    let function = unsafe {
        Bound::from_owned_ptr_or_err(
            py,
            ffi::PyCFunction_NewEx(def, m.as_ptr(), module_name.as_ptr()),
        )?
    };
    m.add(name.as_str(), function)
}
