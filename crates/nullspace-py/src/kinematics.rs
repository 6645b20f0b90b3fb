//! Kinematics from Python: forward kinematics, frame placements, frame Jacobians, drifts,
//! centre of mass (the library's `kinematics` module; conventions in its docs).

use numpy::{PyArray2, ToPyArray};
use pyo3::prelude::*;

use crate::convert::vector;
use crate::errors::IntoPy;
use crate::model::{Data, Model, frame_id};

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
    Ok(())
}
