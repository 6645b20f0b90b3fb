//! The output arrays of the per-call kernels (`rnea`, `crba`, `frame_jacobian`, …): a
//! small pool of float64 arrays kept in `Data`, handed out again once Python has let go of
//! them.
//!
//! Making a numpy array and freeing it costs about 700 instructions per call
//! (`PyArray_NewFromDescr`, numpy's memory handler, the deallocation), a tenth of an rnea
//! call from Python. A call instead takes an array of the pool that *nothing but the pool
//! references* (reference count 1, no weak reference, no base, an exact `numpy.ndarray`
//! with the shape, strides, flags and dtype it was made with), writes the result into it
//! and returns it; when every slot is still held by the caller, it makes a new array and
//! keeps that one in place of the oldest. Two slots serve both common loops: a result
//! dropped before the next call (`f(ns.rnea(...))`), and one held by a variable until the
//! next call's result replaces it (`tau = ns.rnea(...)`).
//!
//! Nothing is aliased: an array is reused only when no Python object refers to it (views,
//! memoryviews, `ctypes` and buffer exports all hold a reference to it), so no caller can
//! tell a reused array from a new one, as no one can tell a freed object's memory reused by
//! the next allocation. The GIL is held for the whole call, so the check and the write
//! cannot interleave with Python code.

use numpy::npyffi::{self, NPY_TYPES, PY_ARRAY_API};
use numpy::{PyArrayDescrMethods, PyUntypedArray, dtype};
use pyo3::prelude::*;

/// How many arrays a `Data` keeps (see the module docs: two cover both usual loops).
const SLOTS: usize = 2;

/// The pool: arrays made by [`Outputs::write`], the last `SLOTS` ones.
#[derive(Default)]
pub(crate) struct Outputs {
    slots: [Option<Py<PyUntypedArray>>; SLOTS],
    /// The slot replaced when no array is free (the oldest).
    next: usize,
}

/// The strides of a float64 array of `shape` in F order (column-major; C order for 1-D).
fn f_strides(shape: &[usize]) -> [isize; 2] {
    let item = std::mem::size_of::<f64>() as isize;
    [item, item * shape.first().copied().unwrap_or(0) as isize]
}

/// Whether `array` (of the pool) can be handed out again for `shape`: see the module docs.
#[allow(unsafe_code)]
fn is_free(py: Python<'_>, array: &Py<PyUntypedArray>, shape: &[usize]) -> bool {
    let ptr = array.as_ptr();
    // SAFETY: `ptr` is a live numpy array (the pool holds a reference), read under the GIL;
    // `dimensions` and `strides` have `nd` entries, read only once `nd` matches.
    unsafe {
        if pyo3::ffi::Py_REFCNT(ptr) != 1
            || pyo3::ffi::Py_TYPE(ptr)
                != npyffi::get_type_object(py, npyffi::NpyTypes::PyArray_Type)
        {
            return false;
        }
        let a = &(*ptr.cast::<npyffi::PyArrayObject>()).fields;
        let wanted = npyffi::NPY_ARRAY_OWNDATA
            | npyffi::NPY_ARRAY_WRITEABLE
            | npyffi::NPY_ARRAY_ALIGNED
            | npyffi::NPY_ARRAY_F_CONTIGUOUS;
        if a.nd as usize != shape.len()
            || a.flags & wanted != wanted
            || !a.base.is_null()
            || !a.weakreflist.is_null()
            || a.data.is_null()
            || a.descr.is_null()
        {
            return false;
        }
        let d = &(*a.descr).fields;
        if d.type_num != NPY_TYPES::NPY_DOUBLE as std::os::raw::c_int
            || d.byteorder == b'>' as std::os::raw::c_char
        {
            return false;
        }
        let strides = f_strides(shape);
        shape.iter().enumerate().all(|(k, &n)| {
            *a.dimensions.add(k) == n as npyffi::npy_intp
                && (n <= 1 || *a.strides.add(k) == strides[k] as npyffi::npy_intp)
        })
    }
}

/// A new float64 array of `shape` (1-D or 2-D, F order), uninitialised.
#[allow(unsafe_code)]
fn new_array<'py>(py: Python<'py>, shape: &[usize]) -> PyResult<Bound<'py, PyUntypedArray>> {
    let mut dims = [0 as npyffi::npy_intp; 2];
    for (d, &n) in dims.iter_mut().zip(shape) {
        *d = n as npyffi::npy_intp;
    }
    // SAFETY: the C-API call with a valid dtype (whose reference it steals), `shape.len()`
    // ≤ 2 dimensions in `dims`, no strides and no data (numpy allocates), F order; the
    // result is a new reference or null with an exception set.
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            crate::convert::array_type(py),
            dtype::<f64>(py).into_dtype_ptr(),
            shape.len() as std::os::raw::c_int,
            dims.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            1,
            std::ptr::null_mut(),
        );
        Ok(Bound::from_owned_ptr_or_err(py, ptr)?.cast_into_unchecked())
    }
}

impl Outputs {
    /// A float64 array of `shape` (1-D, or 2-D in F order) holding `values` (column-major,
    /// `values.len()` the product of `shape`): an array of the pool that nothing else
    /// references, else a new one (kept in the pool).
    #[allow(unsafe_code)]
    pub(crate) fn write<'py>(
        &mut self,
        py: Python<'py>,
        shape: &[usize],
        values: &[f64],
    ) -> PyResult<Bound<'py, PyAny>> {
        debug_assert!(shape.len() <= 2 && shape.iter().product::<usize>() == values.len());
        let free = self
            .slots
            .iter()
            .position(|s| s.as_ref().is_some_and(|a| is_free(py, a, shape)));
        let array = match free {
            Some(k) => self.slots[k].as_ref().map(|a| a.bind(py).clone()),
            None => None,
        };
        let array = match array {
            Some(a) => a,
            None => {
                let a = new_array(py, shape)?;
                let old = self.slots[self.next].replace(a.clone().unbind());
                // dropped as a `Bound`: a decrement now (the GIL is held), never deferred
                drop(old.map(|o| o.into_bound(py)));
                self.next = (self.next + 1) % SLOTS;
                a
            }
        };
        // SAFETY: `array` is a float64 array of `values.len()` contiguous elements in
        // column-major order (made so, or checked by `is_free`), owned by the pool and
        // referenced by no Python object but the pool and `array` itself.
        unsafe {
            let a = &(*array.as_ptr().cast::<npyffi::PyArrayObject>()).fields;
            std::ptr::copy_nonoverlapping(values.as_ptr(), a.data.cast::<f64>(), values.len());
        }
        Ok(array.into_any())
    }
}
