//! `nullspace.Model` and `nullspace.Data`: a robot model (immutable, shared, picklable) and
//! the workspace the algorithms write into (one per thread).
//!
//! Loading follows the command line: `root` ("fixed", "free-flyer", "planar") adds the root
//! joint first, then `lock` freezes joints (a number for a one-DoF joint, a sequence of its
//! nq values, or an empty sequence for its neutral configuration, for a multi-DoF one), as
//! Pinocchio's `buildReducedModel`. A model pickles as its description written in the
//! model TOML format (`Model.to_toml()`), which reads back as the same model.

use std::sync::Arc;

use nullspace::FrameId;
use nullspace::io::LoadedDescription;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use crate::convert::vec_out;
use crate::errors::{IntoPy, argument, to_py};

/// A robot model: joints, bodies, frames, inertias, limits.
///
/// Immutable once built and shared between threads; make one `Data` per thread with
/// `model.data()`. Load one with `Model.from_urdf`, `Model.from_toml`, `Model.builtin` or
/// `Model.load`. Models pickle (as their TOML description), so they ship to Dask or Ray
/// workers.
#[pyclass(module = "nullspace", frozen)]
pub struct Model {
    /// The library model.
    pub(crate) inner: Arc<nullspace::Model>,
}

/// The workspace of a model: every result and scratch buffer of the algorithms.
///
/// Made by `model.data()` or `Data(model)`; pass it with the model to every function. Not
/// shared between threads (each thread makes its own).
#[pyclass(module = "nullspace")]
pub struct Data {
    /// The library workspace.
    pub(crate) inner: nullspace::Data,
    /// A 6×nv Jacobian buffer (frame Jacobians are written here, then copied out).
    pub(crate) jacobian: nalgebra::Matrix6xX<f64>,
    /// The output arrays handed out again once Python lets go of them (`crate::outputs`).
    pub(crate) outputs: crate::outputs::Outputs,
}

/// `root`, then `lock`, applied to a loaded description (the command line's order).
fn apply_options(
    mut loaded: LoadedDescription,
    lock: Option<&Bound<'_, PyDict>>,
    root: Option<&str>,
) -> PyResult<LoadedDescription> {
    let d = &mut loaded.description;
    match root {
        None | Some("fixed") => {}
        Some(kind @ ("free-flyer" | "planar")) => {
            if let Some(why) = d.root_joint_problem() {
                return Err(to_py(nullspace::Error::unsupported(
                    format!("root '{kind}'"),
                    why,
                )));
            }
            *d = if kind == "planar" {
                d.clone().planar_root()
            } else {
                d.clone().floating_root()
            };
        }
        Some(other) => {
            return Err(argument(format!(
                "root '{other}': expected \"fixed\", \"free-flyer\" or \"planar\""
            )));
        }
    }
    if let Some(lock) = lock {
        for (key, value) in lock.iter() {
            let name: String = key
                .extract()
                .map_err(|_| argument(format!("lock: joint names are strings, got {key}")))?;
            let values: Vec<f64> = match value.extract::<f64>() {
                Ok(v) => vec![v],
                Err(_) => value.extract::<Vec<f64>>().map_err(|_| {
                    argument(format!(
                        "lock['{name}']: expected a number or a sequence of numbers, got {value}"
                    ))
                })?,
            };
            *d = d.clone().lock_configuration(name, values);
        }
    }
    Ok(loaded)
}

fn read_file(path: &str) -> PyResult<String> {
    std::fs::read_to_string(path).map_err(|source| {
        to_py(nullspace::Error::Io {
            path: path.to_string(),
            source,
        })
    })
}

fn build(loaded: LoadedDescription) -> PyResult<Model> {
    Ok(Model {
        inner: Arc::new(loaded.build().py()?),
    })
}

/// The frame `frame` (a name or an index) of `model`.
pub(crate) fn frame_id(model: &nullspace::Model, frame: &Bound<'_, PyAny>) -> PyResult<FrameId> {
    // `cast` tests the type without raising: a failed `extract` builds a Python exception,
    // which costs more than the kernel on a per-call path
    if let Ok(name) = frame.cast::<PyString>() {
        return model.frame_id(name.to_str()?).py();
    }
    match frame.extract::<usize>() {
        Ok(i) => {
            model.frame(FrameId(i)).py()?;
            Ok(FrameId(i))
        }
        Err(_) => Err(argument(format!(
            "frame: expected a frame name or index, got {frame}"
        ))),
    }
}

#[pymethods]
impl Model {
    /// Loads a URDF file.
    ///
    /// `lock`: joints to freeze, ``{"finger_joint1": 0.0}`` (a sequence of nq values, or ``[]``
    /// for the neutral configuration, for a multi-DoF joint); `root`: ``"fixed"`` (the
    /// default), ``"free-flyer"`` or ``"planar"`` (a root joint named ``root_joint``, as
    /// Pinocchio's ``buildModelFromUrdf(path, JointModelFreeFlyer())``).
    ///
    /// Raises ``IoError`` (unreadable file), ``LoadError`` (malformed URDF, naming the line),
    /// ``ModelError`` (not a valid robot), ``ArgumentError`` (unknown joint in `lock`).
    #[staticmethod]
    #[pyo3(signature = (path, lock=None, root=None))]
    fn from_urdf(
        path: std::path::PathBuf,
        lock: Option<&Bound<'_, PyDict>>,
        root: Option<&str>,
    ) -> PyResult<Model> {
        let path = path.to_string_lossy().into_owned();
        let loaded = nullspace::io::urdf::parse(&read_file(&path)?, &path).py()?;
        build(apply_options(loaded, lock, root)?)
    }

    /// Loads a model written in nullspace's TOML format (see ``docs/model-format.md``).
    /// `lock` and `root` as in ``Model.from_urdf``.
    #[staticmethod]
    #[pyo3(signature = (path, lock=None, root=None))]
    fn from_toml(
        path: std::path::PathBuf,
        lock: Option<&Bound<'_, PyDict>>,
        root: Option<&str>,
    ) -> PyResult<Model> {
        let path = path.to_string_lossy().into_owned();
        let description = nullspace::io::toml::parse(&read_file(&path)?, &path).py()?;
        let loaded = LoadedDescription {
            description,
            notes: Vec::new(),
        };
        build(apply_options(loaded, lock, root)?)
    }

    /// Reads a model from the text of a model TOML file (`source` names it in messages).
    #[staticmethod]
    #[pyo3(signature = (text, source="<string>"))]
    fn from_toml_string(text: &str, source: &str) -> PyResult<Model> {
        let description = nullspace::io::toml::parse(text, source).py()?;
        build(LoadedDescription {
            description,
            notes: Vec::new(),
        })
    }

    /// A model built into the library: ``"panda"``, ``"ur5"``, ``"planar3r"``, ``"ex1"``, …
    /// (``nullspace builtins`` lists them). `lock` and `root` as in ``Model.from_urdf``.
    ///
    /// Raises ``ArgumentError`` for an unknown name (the message lists the known ones).
    #[staticmethod]
    #[pyo3(signature = (name, lock=None, root=None))]
    fn builtin(
        name: &str,
        lock: Option<&Bound<'_, PyDict>>,
        root: Option<&str>,
    ) -> PyResult<Model> {
        let loaded = nullspace::builtin::description(name).py()?;
        build(apply_options(loaded, lock, root)?)
    }

    /// Loads a model from a spec as the command line takes it: ``"builtin:NAME"``, a
    /// ``.urdf`` or a ``.toml`` file. `lock` and `root` as in ``Model.from_urdf``.
    #[staticmethod]
    #[pyo3(signature = (spec, lock=None, root=None))]
    fn load(spec: &str, lock: Option<&Bound<'_, PyDict>>, root: Option<&str>) -> PyResult<Model> {
        let loaded = nullspace::io::load_description(spec).py()?;
        build(apply_options(loaded, lock, root)?)
    }

    /// A new workspace for this model (``Data(model)``).
    fn data(&self) -> Data {
        Data {
            inner: nullspace::Data::new(&self.inner),
            jacobian: nalgebra::Matrix6xX::zeros(self.inner.nv()),
            outputs: Default::default(),
        }
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Number of configuration coordinates (length of q).
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq()
    }

    /// Number of velocity coordinates (length of v, a, τ).
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv()
    }

    /// Number of (moving) joints.
    #[getter]
    fn njoints(&self) -> usize {
        self.inner.n_joints()
    }

    /// The joints' names, in order (locked joints are gone).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The names of the configuration coordinates (nq: ``root_joint.x``, …, ``joint1``).
    #[getter]
    fn coordinate_names(&self) -> Vec<String> {
        self.inner.coordinate_names().to_vec()
    }

    /// The names of the velocity coordinates (nv).
    #[getter]
    fn velocity_names(&self) -> Vec<String> {
        self.inner.velocity_names()
    }

    /// The frames' names; a frame is given to functions by name or by its index here.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// The index of the frame `name` (``ArgumentError`` naming the known frames if none).
    fn frame_id(&self, name: &str) -> PyResult<usize> {
        Ok(self.inner.frame_id(name).py()?.0)
    }

    /// Gravity in world axes, m/s².
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        let g = self.inner.gravity();
        vec_out(py, g.as_slice())
    }

    /// Total mass, kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// The neutral configuration (zeros, identity quaternions, cos θ = 1), length nq.
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec_out(py, &self.inner.neutral())
    }

    /// A configuration drawn uniformly within the position limits (deterministic for a
    /// `seed`), length nq.
    #[pyo3(signature = (seed=0))]
    fn random_configuration<'py>(
        &self,
        py: Python<'py>,
        seed: u64,
    ) -> Bound<'py, numpy::PyArray1<f64>> {
        let mut rng = nullspace::rng::SplitMix64::new(seed);
        vec_out(py, &self.inner.random_configuration(&mut rng))
    }

    /// What the loader and the build want the user to know (ignored URDF elements, …).
    #[getter]
    fn notes(&self) -> Vec<String> {
        let mut notes = self.inner.notes().to_vec();
        notes.extend(self.inner.warnings().iter().map(|w| w.to_string()));
        notes
    }

    /// The model written in the model TOML format, with every lock and root joint applied:
    /// ``Model.from_toml_string(model.to_toml())`` is the same model.
    fn to_toml(&self) -> PyResult<String> {
        nullspace::io::toml::model_to_string(&self.inner).py()
    }

    /// Pickling: the model as its TOML description.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let rebuild = py.get_type::<Model>().getattr("from_toml_string")?;
        let args = (
            self.to_toml()?,
            format!("pickled model '{}'", self.inner.name()),
        );
        PyTuple::new(py, [rebuild.into_any(), args.into_pyobject(py)?.into_any()])
    }

    fn __repr__(&self) -> String {
        format!(
            "Model('{}', nq={}, nv={}, frames={})",
            self.inner.name(),
            self.inner.nq(),
            self.inner.nv(),
            self.inner.frames().len()
        )
    }
}

#[pymethods]
impl Data {
    /// A new workspace for `model` (the same as ``model.data()``).
    #[new]
    fn new(model: &Model) -> Data {
        model.data()
    }

    fn __repr__(&self) -> String {
        "Data(...)".to_string()
    }
}

/// The `Model` and the mutably borrowed `Data` of the raw arguments `model`, `data` of a
/// fast entry (`crate::fastcall`); `None` for other types or a `Data` borrowed elsewhere
/// (the pyo3 function then raises its usual error).
///
/// # Safety
///
/// `model` and `data` are live objects, the GIL held.
#[allow(unsafe_code)]
pub(crate) unsafe fn fast_model_data<'py>(
    py: Python<'py>,
    model: *mut pyo3::ffi::PyObject,
    data: *mut pyo3::ffi::PyObject,
) -> Option<(Bound<'py, Model>, PyRefMut<'py, Data>)> {
    // SAFETY: live objects (the caller's arguments), a new reference each
    let (model, data) = unsafe {
        (
            Bound::from_borrowed_ptr(py, model),
            Bound::from_borrowed_ptr(py, data),
        )
    };
    let model = model.cast_into::<Model>().ok()?;
    let data = data.cast_into::<Data>().ok()?.try_borrow_mut().ok()?;
    Some((model, data))
}

/// Registers `Model` and `Data`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Data>()?;
    Ok(())
}
