//! Kinematics from Python: forward kinematics, frame placements, frame Jacobians, drifts,
//! centre of mass (the library's `kinematics` module; conventions in its docs).

use nullspace::kinematics::ReferenceFrame;
use numpy::{PyArray1, PyArray2, ToPyArray};
use pyo3::prelude::*;

use crate::convert::{contiguous_raw, vector};
use crate::errors::{IntoPy, argument};
use crate::fastcall::{self, fast_entry};
use crate::model::{Data, Model, fast_model_data, frame_id};
use pyo3::ffi;
use pyo3::types::PyString;

/// Forward kinematics: the placements of every body and frame for the configuration `q`
/// (length nq), stored in `data` (as Pinocchio's ``forwardKinematics`` followed by
/// ``updateFramePlacements``).
#[pyfunction]
fn forward_kinematics(model: &Model, data: &mut Data, q: &Bound<'_, PyAny>) -> PyResult<()> {
    let q = vector(q, "q")?;
    let (m, d) = (&*model.inner, &mut data.inner);
    nullspace::kinematics::forward_kinematics(m, d, q.as_slice()).py()?;
    nullspace::kinematics::update_frame_placements(m, d).py()
}

/// The placement of `frame` (a name or an index) for the configuration `q`: the 4×4
/// homogeneous matrix ``world_from_frame`` (rotation block and translation column), as
/// Pinocchio's ``data.oMf[frame].homogeneous`` after ``framesForwardKinematics``.
#[pyfunction]
fn frame_placement<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = vector(q, "q")?;
    let (m, d) = (&*model.inner, &mut data.inner);
    let f = frame_id(m, frame)?;
    nullspace::kinematics::forward_kinematics(m, d, q.as_slice()).py()?;
    let x = nullspace::kinematics::frame_placement(m, d, f).py()?;
    Ok(homogeneous(py, &x))
}

/// `reference` as the library's [`ReferenceFrame`]: Pinocchio's names, any case.
fn reference_frame(reference: &str) -> PyResult<ReferenceFrame> {
    let is = |name: &str| reference.eq_ignore_ascii_case(name);
    match () {
        _ if is("local") => Ok(ReferenceFrame::Local),
        _ if is("local_world_aligned") => Ok(ReferenceFrame::LocalWorldAligned),
        _ if is("world") => Ok(ReferenceFrame::World),
        _ => Err(argument(format!(
            "reference '{reference}': expected \"world\", \"local\" or \"local_world_aligned\""
        ))),
    }
}

/// The 6×nv Jacobian of `frame` (a name or an index) at `q`, rows ``[linear; angular]``,
/// in the convention `reference` (Pinocchio's ``computeFrameJacobian(model, data, q, frame,
/// reference)``, with the same default ``"local"``):
///
/// * ``"local"``: frame-origin velocity and ω in the frame's axes;
/// * ``"local_world_aligned"``: frame-origin velocity ṗ and ω in world axes;
/// * ``"world"``: spatial velocity at the world origin (linear rows ṗ + p × ω), world axes.
#[pyfunction]
#[pyo3(signature = (model, data, q, frame, reference="local"))]
fn frame_jacobian<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
    reference: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let reference = reference_frame(reference)?;
    let q = vector(q, "q")?;
    let m = &*model.inner;
    let f = frame_id(m, frame)?;
    let Data {
        inner,
        jacobian,
        outputs,
    } = data;
    nullspace::kinematics::compute_joint_jacobians(m, inner, q.as_slice()).py()?;
    nullspace::kinematics::frame_jacobian(m, inner, f, reference, jacobian).py()?;
    outputs.write(py, &[6, jacobian.ncols()], jacobian.as_slice())
}

/// `frame_jacobian`'s fast body (`crate::fastcall`): positional arguments of the exact
/// types (`reference` a string when given), checked in the pyo3 function's order.
#[allow(unsafe_code)]
fn frame_jacobian_fast<'py>(
    py: Python<'py>,
    args: &[*mut ffi::PyObject],
) -> Option<PyResult<Bound<'py, PyAny>>> {
    let (&[model, data, q, frame], reference) = (args.get(..4)?, args.get(4)) else {
        return None;
    };
    if args.len() > 5 {
        return None;
    }
    // SAFETY: the call's arguments, alive (and the GIL held) for the whole call
    let (model, mut data) = unsafe { fast_model_data(py, model, data) }?;
    let reference = match reference {
        None => ReferenceFrame::Local,
        Some(&r) => {
            // SAFETY: as above (the call's arguments)
            let r = unsafe { Bound::from_borrowed_ptr(py, r) }
                .cast_into::<PyString>()
                .ok()?;
            match reference_frame(r.to_str().ok()?) {
                Ok(r) => r,
                Err(e) => return Some(Err(e)),
            }
        }
    };
    // SAFETY: as above (the call's arguments)
    let q = unsafe { contiguous_raw(py, q) }?;
    // SAFETY: as above (the call's arguments)
    let frame = unsafe { Bound::from_borrowed_ptr(py, frame) };
    let m = &*model.get().inner;
    let Data {
        inner,
        jacobian,
        outputs,
    } = &mut *data;
    let mut run = || -> PyResult<Bound<'py, PyAny>> {
        let f = frame_id(m, &frame)?;
        nullspace::kinematics::compute_joint_jacobians(m, inner, q).py()?;
        nullspace::kinematics::frame_jacobian(m, inner, f, reference, jacobian).py()?;
        outputs.write(py, &[6, jacobian.ncols()], jacobian.as_slice())
    };
    Some(run())
}
fast_entry!(frame_jacobian_entry, super::frame_jacobian_fast);

/// The velocity of `frame` at (q, v): ``[ṗ; ω]`` of the frame origin in world axes, shape (6,)
/// (Pinocchio's ``getFrameVelocity(..., LOCAL_WORLD_ALIGNED)`` after ``forwardKinematics(q, v)``).
#[pyfunction]
fn frame_velocity<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v) = (vector(q, "q")?, vector(v, "v")?);
    let m = &*model.inner;
    let f = frame_id(m, frame)?;
    let d = &mut data.inner;
    nullspace::kinematics::compute_velocities_and_drift(m, d, q.as_slice(), v.as_slice()).py()?;
    let (lin, ang) = nullspace::kinematics::frame_velocity(m, d, f).py()?;
    Ok(six(py, &lin, &ang))
}

/// The drift J̇(q, v) v of `frame`: the classical acceleration ``[p̈; ω̇]`` of the frame
/// origin at q̈ = 0, world axes, shape (6,) (Pinocchio's ``getFrameClassicalAcceleration(...,
/// LOCAL_WORLD_ALIGNED)`` after ``forwardKinematics(q, v, 0)``), so that p̈ = J q̈ + J̇ v.
#[pyfunction]
fn frame_drift<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, v) = (vector(q, "q")?, vector(v, "v")?);
    let m = &*model.inner;
    let f = frame_id(m, frame)?;
    let d = &mut data.inner;
    nullspace::kinematics::compute_velocities_and_drift(m, d, q.as_slice(), v.as_slice()).py()?;
    let (lin, ang) = nullspace::kinematics::frame_drift(m, d, f).py()?;
    Ok(six(py, &lin, &ang))
}

/// The centre of mass at q, world axes, m, shape (3,) (Pinocchio's ``centerOfMass``).
#[pyfunction]
fn center_of_mass<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = vector(q, "q")?;
    let (m, d) = (&*model.inner, &mut data.inner);
    nullspace::kinematics::forward_kinematics(m, d, q.as_slice()).py()?;
    let c = nullspace::kinematics::center_of_mass(m, d).py()?;
    Ok(PyArray1::from_slice(py, c.as_slice()))
}

/// The 3×nv Jacobian of the centre of mass at q, world axes (Pinocchio's
/// ``jacobianCenterOfMass``).
#[pyfunction]
fn center_of_mass_jacobian<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = vector(q, "q")?;
    let m = &*model.inner;
    let d = &mut data.inner;
    nullspace::kinematics::compute_joint_jacobians(m, d, q.as_slice()).py()?;
    let mut out = nalgebra::Matrix3xX::zeros(m.nv());
    nullspace::kinematics::center_of_mass_jacobian(m, d, &mut out).py()?;
    Ok(out.to_pyarray(py))
}

/// ``[linear; angular]`` as a new (6,) array.
fn six<'py>(
    py: Python<'py>,
    lin: &nalgebra::Vector3<f64>,
    ang: &nalgebra::Vector3<f64>,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, &[lin.x, lin.y, lin.z, ang.x, ang.y, ang.z])
}

/// A placement as a new 4×4 homogeneous matrix.
pub(crate) fn homogeneous<'py>(
    py: Python<'py>,
    x: &nullspace::spatial::Transform,
) -> Bound<'py, PyArray2<f64>> {
    let mut h = nalgebra::Matrix4::identity();
    h.fixed_view_mut::<3, 3>(0, 0).copy_from(&x.rotation);
    h.fixed_view_mut::<3, 1>(0, 3).copy_from(&x.translation);
    h.to_pyarray(py)
}

/// Registers the kinematics functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(frame_placement, m)?)?;
    fastcall::add(
        m,
        wrap_pyfunction!(frame_jacobian, m)?,
        &frame_jacobian_entry::SLOW,
        frame_jacobian_entry::entry,
    )?;
    m.add_function(wrap_pyfunction!(frame_velocity, m)?)?;
    m.add_function(wrap_pyfunction!(frame_drift, m)?)?;
    m.add_function(wrap_pyfunction!(center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(center_of_mass_jacobian, m)?)?;
    Ok(())
}
