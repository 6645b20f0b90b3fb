//! Rigid-body dynamics from Python: `B(q) q̈ + C(q, q̇) q̇ + g(q) = τ` (the library's
//! `dynamics` module; equations and sources in its docs). Each function takes the state,
//! fills `data` and returns a new numpy array (the only allocation of the call).

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{mat_out, vec_out, vector};
use crate::errors::IntoPy;
use crate::model::{Data, Model};
use nullspace::dynamics;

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
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v, a) = (vector(q, "q")?, vector(v, "v")?, vector(a, "a")?);
    let tau = dynamics::rnea(
        &model.inner,
        &mut data.inner,
        q.as_slice(),
        v.as_slice(),
        a.as_slice(),
    )
    .py()?;
    Ok(vec_out(py, tau))
}

/// The nonlinear effects C(q, v) v + g(q), shape (nv,) (Pinocchio's ``nonLinearEffects``).
#[pyfunction]
fn nle<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v) = (vector(q, "q")?, vector(v, "v")?);
    let n = dynamics::nonlinear_effects(&model.inner, &mut data.inner, q.as_slice(), v.as_slice())
        .py()?;
    Ok(vec_out(py, n))
}

/// The generalized gravity g(q), shape (nv,) (Pinocchio's ``computeGeneralizedGravity``).
#[pyfunction]
fn gravity<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = vector(q, "q")?;
    let g = dynamics::gravity_torque(&model.inner, &mut data.inner, q.as_slice()).py()?;
    Ok(vec_out(py, g))
}

/// The joint-space inertia (mass) matrix B(q) by the composite-rigid-body algorithm, shape
/// (nv, nv), both triangles filled (Pinocchio's ``crba`` fills the upper one only).
#[pyfunction]
fn crba<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = vector(q, "q")?;
    let b = dynamics::crba(&model.inner, &mut data.inner, q.as_slice()).py()?;
    Ok(mat_out(py, b))
}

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
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v, tau) = (vector(q, "q")?, vector(v, "v")?, vector(tau, "tau")?);
    let a = dynamics::aba(
        &model.inner,
        &mut data.inner,
        q.as_slice(),
        v.as_slice(),
        tau.as_slice(),
    )
    .py()?;
    Ok(vec_out(py, a))
}

/// The inverse of the mass matrix B(q)⁻¹, shape (nv, nv), both triangles (Pinocchio's
/// ``computeMinverse``). Raises ``NumericError`` when B(q) is singular.
#[pyfunction]
fn minverse<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = vector(q, "q")?;
    let m = dynamics::minverse(&model.inner, &mut data.inner, q.as_slice()).py()?;
    Ok(mat_out(py, m))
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
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (q, v) = (vector(q, "q")?, vector(v, "v")?);
    let c = dynamics::coriolis_matrix(&model.inner, &mut data.inner, q.as_slice(), v.as_slice())
        .py()?;
    Ok(mat_out(py, c))
}

/// The kinetic energy ½ vᵀ B(q) v, J (Pinocchio's ``computeKineticEnergy``).
#[pyfunction]
fn kinetic_energy(
    model: &Model,
    data: &mut Data,
    q: &Bound<'_, PyAny>,
    v: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let (q, v) = (vector(q, "q")?, vector(v, "v")?);
    dynamics::kinetic_energy(&model.inner, &mut data.inner, q.as_slice(), v.as_slice()).py()
}

/// The potential energy of gravity −Σ mᵢ gᵀ cᵢ(q), J (Pinocchio's
/// ``computePotentialEnergy``).
#[pyfunction]
fn potential_energy(model: &Model, data: &mut Data, q: &Bound<'_, PyAny>) -> PyResult<f64> {
    let q = vector(q, "q")?;
    dynamics::potential_energy(&model.inner, &mut data.inner, q.as_slice()).py()
}

/// Registers the dynamics functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rnea, m)?)?;
    m.add_function(wrap_pyfunction!(nle, m)?)?;
    m.add_function(wrap_pyfunction!(gravity, m)?)?;
    m.add_function(wrap_pyfunction!(crba, m)?)?;
    m.add_function(wrap_pyfunction!(aba, m)?)?;
    m.add_function(wrap_pyfunction!(minverse, m)?)?;
    m.add_function(wrap_pyfunction!(coriolis_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(kinetic_energy, m)?)?;
    m.add_function(wrap_pyfunction!(potential_energy, m)?)?;
    Ok(())
}
