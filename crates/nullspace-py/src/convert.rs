//! numpy in and out.
//!
//! Inputs: float64 arrays of the right dimension are read in place when their layout allows
//! (a contiguous 1-D vector; a C-ordered (N, n) batch); any other layout (F order, strided
//! views), another dtype (int, float32) or a Python sequence is converted once. A wrong number
//! of dimensions, or something that is no number array, is an `ArgumentError` naming the
//! argument; a wrong length is the library's own `ArgumentError` ("q: expected length 7, got 6").
//!
//! Outputs: new numpy arrays, the only allocation of a call. Matrices come out in F order
//! (the column-major layout of the library's nalgebra matrices, as Pinocchio's Eigen ones):
//! a plain copy, and numpy indexes them as any other array.

// some helpers serve the high-level half of the API only
#![allow(dead_code)]

use nalgebra::{DMatrix, Matrix3, Vector3};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods,
    ToPyArray, npyffi,
};
use pyo3::prelude::*;

use crate::errors::argument;

/// A 1-D float64 input: the caller's values when its array is contiguous, else a copy.
///
/// A `Vector` borrows its argument for the call, and is only read while the calling thread
/// holds the GIL (the single-state functions never release it): no Python code, hence no
/// writer or resizer of the array, runs while its slice is alive. That is why the contiguous
/// case reads the array's memory directly, without numpy's borrow tracking (a process-wide
/// table) or the dtype objects a typed cast builds (about a tenth of a microsecond per
/// argument in all). The batch functions, which release the GIL, take the tracked borrow
/// ([`Batch`]) instead.
pub(crate) enum Vector<'a> {
    /// The caller's contiguous float64 values, read in place.
    Held(&'a [f64]),
    /// A converted copy.
    Owned(Vec<f64>),
}

impl Vector<'_> {
    /// The values.
    pub(crate) fn as_slice(&self) -> &[f64] {
        match self {
            Vector::Held(s) => s,
            Vector::Owned(v) => v,
        }
    }
}

/// The values of `obj` when it is a 1-D, contiguous, aligned, native-endian float64 numpy
/// array (or a subclass), read in place; `None` for anything else. Reads the array's fields
/// directly: no dtype object is made, no reference count changes, nothing raises.
#[allow(unsafe_code)]
fn contiguous_f64<'a>(obj: &'a Bound<'_, PyAny>) -> Option<&'a [f64]> {
    // SAFETY: `obj` is a live object, borrowed (hence alive) for 'a, the GIL held.
    unsafe { contiguous_raw(obj.py(), obj.as_ptr()) }
}

/// [`contiguous_f64`] of a raw object pointer (the fast entries, `crate::fastcall`).
///
/// # Safety
///
/// `ptr` is a live object that stays alive, with the GIL held, for as long as the slice.
#[allow(unsafe_code)]
pub(crate) unsafe fn contiguous_raw<'a>(
    py: Python<'_>,
    ptr: *mut pyo3::ffi::PyObject,
) -> Option<&'a [f64]> {
    // SAFETY: `PyArray_Check` only reads the object's type. Once it holds, `ptr` is a
    // `PyArrayObject` whose `descr` is a valid dtype and whose `dimensions` has `nd`
    // entries; these are plain reads under the GIL. The slice covers `len` aligned f64
    // values of a contiguous (every dimension counted) float64 buffer, that the array
    // owns or keeps alive through its base, for as long as `obj` is borrowed; the GIL is
    // held meanwhile (see [`Vector`]) and nullspace never writes into its inputs.
    unsafe {
        if pyo3::ffi::PyObject_TypeCheck(ptr, array_type(py)) == 0 {
            return None;
        }
        let a = &(*ptr.cast::<npyffi::PyArrayObject>()).fields;
        let wanted = npyffi::NPY_ARRAY_C_CONTIGUOUS | npyffi::NPY_ARRAY_ALIGNED;
        if a.nd != 1 || a.flags & wanted != wanted || a.descr.is_null() {
            return None;
        }
        let d = &(*a.descr).fields;
        let double = npyffi::NPY_TYPES::NPY_DOUBLE as std::os::raw::c_int;
        if d.type_num != double || d.byteorder == b'>' as std::os::raw::c_char {
            return None;
        }
        let len = usize::try_from(*a.dimensions).ok()?;
        if len == 0 || a.data.is_null() {
            return Some(&[]);
        }
        Some(std::slice::from_raw_parts(
            a.data.cast::<f64>().cast_const(),
            len,
        ))
    }
}

/// numpy's `ndarray` type object, read from numpy's C-API table once and then kept (a
/// type object lives as long as the interpreter): every per-call type test uses it.
#[allow(unsafe_code)]
pub(crate) fn array_type(py: Python<'_>) -> *mut pyo3::ffi::PyTypeObject {
    use std::sync::atomic::{AtomicPtr, Ordering};
    static TYPE: AtomicPtr<pyo3::ffi::PyTypeObject> = AtomicPtr::new(std::ptr::null_mut());
    let t = TYPE.load(Ordering::Relaxed);
    if !t.is_null() {
        return t;
    }
    // SAFETY: numpy's C-API table, imported on first use (the GIL is held)
    let t = unsafe { npyffi::get_type_object(py, npyffi::NpyTypes::PyArray_Type) };
    TYPE.store(t, Ordering::Relaxed);
    t
}

/// A 2-D float64 input of N rows (states): row-major values, read in place when the caller's
/// array is C-contiguous, else copied row by row.
pub(crate) enum Rows<'py> {
    /// The caller's C-ordered array, read in place.
    View(PyReadonlyArray2<'py, f64>),
    /// A row-major copy.
    Owned(Vec<f64>),
}

/// An N×n batch of states: `values` row-major, `rows` = N, `cols` = n.
pub(crate) struct Batch<'py> {
    data: Rows<'py>,
    /// N.
    pub(crate) rows: usize,
    /// n.
    pub(crate) cols: usize,
}

impl Batch<'_> {
    /// The row-major values (N·n).
    pub(crate) fn values(&self) -> &[f64] {
        match &self.data {
            Rows::View(a) => a.as_slice().unwrap_or(&[]),
            Rows::Owned(v) => v,
        }
    }
}

fn shape_text(shape: &[usize]) -> String {
    let items: Vec<String> = shape.iter().map(usize::to_string).collect();
    if items.len() == 1 {
        format!("({},)", items[0])
    } else {
        format!("({})", items.join(", "))
    }
}

/// `obj` as a float64 numpy array (a conversion for other dtypes and for sequences).
fn as_float_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    np.call_method1("asarray", (obj, "float64")).map_err(|e| {
        argument(format!(
            "{name}: expected an array of numbers, got {} ({e})",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })
}

/// Reads the 1-D float64 vector `obj` (argument `name`): in place when it is a contiguous
/// float64 array, else converted once.
pub(crate) fn vector<'a>(obj: &'a Bound<'_, PyAny>, name: &str) -> PyResult<Vector<'a>> {
    if let Some(values) = contiguous_f64(obj) {
        return Ok(Vector::Held(values));
    }
    let converted = match obj.cast::<PyArray1<f64>>() {
        Ok(a) => a.clone().into_any(),
        Err(_) => as_float_array(obj, name)?,
    };
    let untyped = converted.cast::<PyUntypedArray>()?;
    if untyped.ndim() != 1 {
        return Err(argument(format!(
            "{name}: expected a 1-D array, got shape {}",
            shape_text(untyped.shape())
        )));
    }
    let a = converted.cast::<PyArray1<f64>>()?;
    let view = a
        .try_readonly()
        .map_err(|e| argument(format!("{name}: {e}")))?;
    Ok(Vector::Owned(view.as_array().iter().copied().collect()))
}

/// Reads the (N, n) float64 batch `obj` (argument `name`, one state per row); a 1-D array
/// of length n is one state (N = 1). In place when it is a C-ordered float64 array.
pub(crate) fn batch<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Batch<'py>> {
    let array = match obj.cast::<PyArray2<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let converted = as_float_array(obj, name)?;
            let untyped = converted.cast::<PyUntypedArray>()?;
            match untyped.ndim() {
                2 => converted.cast_into::<PyArray2<f64>>()?,
                1 => converted
                    .call_method1("reshape", ((1, untyped.len()),))?
                    .cast_into::<PyArray2<f64>>()?,
                _ => {
                    return Err(argument(format!(
                        "{name}: expected an (N, n) array (one state per row), got shape {}",
                        shape_text(untyped.shape())
                    )));
                }
            }
        }
    };
    let view = array
        .try_readonly()
        .map_err(|e| argument(format!("{name}: {e}")))?;
    let (rows, cols) = (view.shape()[0], view.shape()[1]);
    let data = if view.is_c_contiguous() {
        Rows::View(view)
    } else {
        Rows::Owned(view.as_array().iter().copied().collect())
    };
    Ok(Batch { data, rows, cols })
}

/// A new 1-D array with `values`.
pub(crate) fn vec_out<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

/// A new (r, c) array (F order) with the values of `m`.
pub(crate) fn mat_out<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    m.to_pyarray(py)
}

/// A new 3-vector.
pub(crate) fn vec3_out<'py>(py: Python<'py>, v: &Vector3<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A new 3×3 matrix (F order).
pub(crate) fn mat3_out<'py>(py: Python<'py>, m: &Matrix3<f64>) -> Bound<'py, PyArray2<f64>> {
    m.to_pyarray(py)
}

/// A new (rows, cols) C-ordered array from row-major `values`.
pub(crate) fn rows_out<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, values)
        .reshape([rows, cols])
        .map_err(|e| argument(format!("output of shape ({rows}, {cols}): {e}")))
}
