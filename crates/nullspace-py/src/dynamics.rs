//! Rigid-body dynamics from Python: `B(q) q̈ + C(q, q̇) q̇ + g(q) = τ` (the library's
//! `dynamics` module; equations and sources in its docs). Each function takes the state,
//! fills `data` and returns a numpy array that no other Python object references: a new
//! one, or one of `data`'s pool that Python has let go of (`crate::outputs`).

use pyo3::prelude::*;

use crate::convert::{Vector, contiguous_raw, vector};
use crate::errors::IntoPy;
use crate::fastcall::{self, fast_entry};
use crate::model::{Data, Model, fast_model_data};
use nullspace::dynamics;
use pyo3::ffi;

/// Reads the state vectors `args` (each with its argument name), then runs `kernel` on the
/// library model, workspace and values: the shared body of every function below.
pub(crate) fn with_state<const N: usize, T>(
    model: &Model,
    data: &mut nullspace::Data,
    args: [(&Bound<'_, PyAny>, &str); N],
    kernel: impl FnOnce(&nullspace::Model, &mut nullspace::Data, [&[f64]; N]) -> nullspace::Result<T>,
) -> PyResult<T> {
    let mut held = [const { Vector::Held(&[]) }; N];
    for (slot, (obj, name)) in held.iter_mut().zip(args) {
        *slot = vector(obj, name)?;
    }
    kernel(&model.inner, data, held.each_ref().map(Vector::as_slice)).py()
}

/// Inverse dynamics by the recursive Newton–Euler algorithm: τ = B(q) a + C(q, v) v + g(q),
/// shape (nv,) (Pinocchio's ``rnea``).
#[pyfunction]
fn rnea<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let args = [(q, "q"), (v, "v"), (a, "a")];
    let Data { inner, outputs, .. } = data;
    with_state(model, inner, args, |m, d, [q, v, a]| {
        dynamics::rnea(m, d, q, v, a).map(|tau| outputs.write(py, &[tau.len()], tau))
    })?
}

/// The fast bodies' reading of `(model, data, x_1, …, x_N)` (`crate::fastcall`): a `Model`,
/// a `Data` not borrowed elsewhere and N contiguous float64 vectors, then `kernel` on
/// them; `None` (the pyo3 function's path) for anything else.
#[allow(unsafe_code)]
pub(crate) fn fast_state<'py, const N: usize>(
    py: Python<'py>,
    args: &[*mut ffi::PyObject],
    kernel: impl FnOnce(&nullspace::Model, &mut Data, [&[f64]; N]) -> PyResult<Bound<'py, PyAny>>,
) -> Option<PyResult<Bound<'py, PyAny>>> {
    let (&[model, data], rest) = (args.get(..2)?, args.get(2..)?) else {
        return None;
    };
    if rest.len() != N {
        return None;
    }
    // SAFETY: the call's arguments, alive (and the GIL held) for the whole call
    let (model, mut data) = unsafe { fast_model_data(py, model, data) }?;
    let mut xs: [&[f64]; N] = [&[]; N];
    for (x, &p) in xs.iter_mut().zip(rest) {
        // SAFETY: as above (the call's arguments)
        *x = unsafe { contiguous_raw(py, p) }?;
    }
    Some(kernel(&model.get().inner, &mut data, xs))
}

/// `rnea`'s fast body (`crate::fastcall`).
fn rnea_fast<'py>(
    py: Python<'py>,
    args: &[*mut ffi::PyObject],
) -> Option<PyResult<Bound<'py, PyAny>>> {
    fast_state(py, args, |m, data, [q, v, a]| {
        let Data { inner, outputs, .. } = data;
        let tau = dynamics::rnea(m, inner, q, v, a).py()?;
        outputs.write(py, &[tau.len()], tau)
    })
}
fast_entry!(rnea_entry, super::rnea_fast);

/// The nonlinear effects C(q, v) v + g(q), shape (nv,) (Pinocchio's ``nonLinearEffects``).
#[pyfunction]
fn nle<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let Data { inner, outputs, .. } = data;
    with_state(model, inner, [(q, "q"), (v, "v")], |m, d, [q, v]| {
        dynamics::nonlinear_effects(m, d, q, v).map(|n| outputs.write(py, &[n.len()], n))
    })?
}

/// The generalized gravity g(q), shape (nv,) (Pinocchio's ``computeGeneralizedGravity``).
#[pyfunction]
fn gravity<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let Data { inner, outputs, .. } = data;
    with_state(model, inner, [(q, "q")], |m, d, [q]| {
        dynamics::gravity_torque(m, d, q).map(|g| outputs.write(py, &[g.len()], g))
    })?
}

/// The joint-space inertia (mass) matrix B(q) by the composite-rigid-body algorithm, shape
/// (nv, nv), both triangles filled (Pinocchio's ``crba`` fills the upper one only).
#[pyfunction]
fn crba<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let Data { inner, outputs, .. } = data;
    with_state(model, inner, [(q, "q")], |m, d, [q]| {
        dynamics::crba(m, d, q).map(|b| outputs.write(py, &[b.nrows(), b.ncols()], b.as_slice()))
    })?
}

/// `crba`'s fast body (`crate::fastcall`).
fn crba_fast<'py>(
    py: Python<'py>,
    args: &[*mut ffi::PyObject],
) -> Option<PyResult<Bound<'py, PyAny>>> {
    fast_state(py, args, |m, data, [q]| {
        let Data { inner, outputs, .. } = data;
        let b = dynamics::crba(m, inner, q).py()?;
        outputs.write(py, &[b.nrows(), b.ncols()], b.as_slice())
    })
}
fast_entry!(crba_entry, super::crba_fast);

/// Forward dynamics by the articulated-body algorithm: q̈ = B(q)⁻¹ (τ − C(q, v) v − g(q)),
/// shape (nv,) (Pinocchio's ``aba``). Raises ``NumericError`` when B(q) is singular.
#[pyfunction]
fn aba<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let args = [(q, "q"), (v, "v"), (tau, "tau")];
    let Data { inner, outputs, .. } = data;
    with_state(model, inner, args, |m, d, [q, v, tau]| {
        dynamics::aba(m, d, q, v, tau).map(|qdd| outputs.write(py, &[qdd.len()], qdd))
    })?
}

/// The inverse of the mass matrix B(q)⁻¹, shape (nv, nv), both triangles (Pinocchio's
/// ``computeMinverse``). Raises ``NumericError`` when B(q) is singular.
#[pyfunction]
fn minverse<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let Data { inner, outputs, .. } = data;
    with_state(model, inner, [(q, "q")], |m, d, [q]| {
        dynamics::minverse(m, d, q)
            .map(|mi| outputs.write(py, &[mi.nrows(), mi.ncols()], mi.as_slice()))
    })?
}

/// The Coriolis matrix C(q, v) from the Christoffel symbols of B, with Ḃ − 2C skew, shape
/// (nv, nv) (Pinocchio's ``computeCoriolisMatrix``).
#[pyfunction]
fn coriolis_matrix<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let Data { inner, outputs, .. } = data;
    with_state(model, inner, [(q, "q"), (v, "v")], |m, d, [q, v]| {
        dynamics::coriolis_matrix(m, d, q, v)
            .map(|c| outputs.write(py, &[c.nrows(), c.ncols()], c.as_slice()))
    })?
}

/// The kinetic energy ½ vᵀ B(q) v, J (Pinocchio's ``computeKineticEnergy``).
#[pyfunction]
fn kinetic_energy(
    model: &Model,
    data: &mut Data,
    q: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    with_state(
        model,
        &mut data.inner,
        [(q, "q"), (v, "v")],
        |m, d, [q, v]| dynamics::kinetic_energy(m, d, q, v),
    )
}

/// The potential energy of gravity −Σ mᵢ gᵀ cᵢ(q), J (Pinocchio's
/// ``computePotentialEnergy``).
#[pyfunction]
fn potential_energy(model: &Model, data: &mut Data, q: &Bound<'_, PyAny>) -> PyResult<f64> {
    with_state(model, &mut data.inner, [(q, "q")], |m, d, [q]| {
        dynamics::potential_energy(m, d, q)
    })
}

/// Registers the dynamics functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    fastcall::add(
        m,
        wrap_pyfunction!(rnea, m)?,
        &rnea_entry::SLOW,
        rnea_entry::entry,
    )?;
    m.add_function(wrap_pyfunction!(nle, m)?)?;
    m.add_function(wrap_pyfunction!(gravity, m)?)?;
    fastcall::add(
        m,
        wrap_pyfunction!(crba, m)?,
        &crba_entry::SLOW,
        crba_entry::entry,
    )?;
    m.add_function(wrap_pyfunction!(aba, m)?)?;
    m.add_function(wrap_pyfunction!(minverse, m)?)?;
    m.add_function(wrap_pyfunction!(coriolis_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(kinetic_energy, m)?)?;
    m.add_function(wrap_pyfunction!(potential_energy, m)?)?;
    Ok(())
}
