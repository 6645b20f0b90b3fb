//! `nullspace.derive`: the closed forms of a scenario ([`nullspace::symbolic`]: task
//! functions and Jacobians, det J_E and the singularity measures det(J Jᵀ), projected
//! Jacobians, B(q), the Christoffel symbols, c, g, and h, A, Ȧ, A B⁻¹Aᵀ, A_B# of the
//! constraints), each checked against the numeric algorithms at random states (to 1e-12)
//! before it is returned.
//!
//! A `Derivation` gives them as text (the exam's notation), LaTeX and Python source; each
//! `ClosedForm` evaluates in Rust (``form(q, qd)``), and ``derivation.functions()`` compiles
//! the generated Python source (``exec`` in a fresh namespace) into plain Python functions.

use std::sync::Arc;
use std::time::Duration;

use nullspace::symbolic::poly::Point;
use nullspace::symbolic::render::{Style, render};
use nullspace::symbolic::{Derivation as Lib, Options, What, output};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{mat_out, vector};
use crate::errors::{IntoPy, argument};
use crate::scenario::Scenario;

/// The closed forms of a scenario: ``names``, ``text``, ``latex``, ``python_source``,
/// ``notes``; ``derivation["J1"]`` is a ``ClosedForm``; ``functions()`` the generated Python
/// functions by name.
#[pyclass(module = "nullspace", frozen)]
pub struct Derivation {
    inner: Arc<Lib>,
    header: String,
}

/// One derived quantity: ``name``, ``title``, ``group``, ``shape``, ``text`` / ``latex``
/// (the entries, row-major), ``denominator`` (text, or ``None``), ``check`` (the largest
/// relative difference to the numeric algorithm). Call it, ``form(q, qd=None,
/// parameters=None)``, for its value as a numpy array.
#[pyclass(module = "nullspace", frozen)]
pub struct ClosedForm {
    derivation: Arc<Lib>,
    index: usize,
}

impl ClosedForm {
    fn quantity(&self) -> PyResult<&nullspace::symbolic::Quantity> {
        self.derivation
            .quantities
            .get(self.index)
            .ok_or_else(|| argument("closed form: no such quantity"))
    }

    fn entries(&self, style: Style) -> PyResult<Vec<String>> {
        let q = self.quantity()?;
        Ok(q.entries
            .iter()
            .map(|t| render(t, &self.derivation.symbols, style))
            .collect())
    }
}

#[pymethods]
impl ClosedForm {
    /// Short name (``J1``, ``B``, ``A_B#``).
    #[getter]
    fn name(&self) -> PyResult<String> {
        Ok(self.quantity()?.name.clone())
    }

    /// What it is, in a few words.
    #[getter]
    fn title(&self) -> PyResult<String> {
        Ok(self.quantity()?.title.clone())
    }

    /// Its group: ``jacobians``, ``det``, ``projected``, ``dynamics``, ``constraints``.
    #[getter]
    fn group(&self) -> PyResult<&'static str> {
        Ok(self.quantity()?.group)
    }

    /// (rows, cols).
    #[getter]
    fn shape(&self) -> PyResult<(usize, usize)> {
        let m = &self.quantity()?.value.numerator;
        Ok((m.rows, m.cols))
    }

    /// The entries as text, row-major (over the denominator when there is one).
    #[getter]
    fn text(&self) -> PyResult<Vec<String>> {
        self.entries(Style::Text)
    }

    /// The entries as LaTeX, row-major.
    #[getter]
    fn latex(&self) -> PyResult<Vec<String>> {
        self.entries(Style::Latex)
    }

    /// The entries as Python expressions, row-major.
    #[getter]
    fn python(&self) -> PyResult<Vec<String>> {
        self.entries(Style::Python)
    }

    /// The common denominator as text (``None`` when 1).
    #[getter]
    fn denominator(&self) -> PyResult<Option<String>> {
        let q = self.quantity()?;
        Ok(q.denominator
            .as_ref()
            .map(|t| render(t, &self.derivation.symbols, Style::Text)))
    }

    /// The largest relative difference to the numeric algorithm over the check points.
    #[getter]
    fn check(&self) -> PyResult<Option<f64>> {
        Ok(self.quantity()?.check)
    }

    /// The value at (q, qd) with the parameters' values (or `parameters`, one per parameter
    /// in the derivation's order), as a (rows, cols) array.
    #[pyo3(signature = (q, qd=None, parameters=None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: Option<&Bound<'py, PyAny>>,
        parameters: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = &self.derivation;
        let nq = d.symbols.nq;
        let q = vector(q, "q")?.as_slice().to_vec();
        let v = match qd {
            Some(v) => vector(v, "qd")?.as_slice().to_vec(),
            None => vec![0.0; nq],
        };
        let parameters = match parameters {
            Some(p) => vector(p, "parameters")?.as_slice().to_vec(),
            None => d.symbols.parameter_values.clone(),
        };
        for (name, got, expected) in [
            ("q", q.len(), nq),
            ("qd", v.len(), nq),
            (
                "parameters",
                parameters.len(),
                d.symbols.parameter_values.len(),
            ),
        ] {
            if got != expected {
                return Err(crate::errors::to_py(nullspace::Error::Dimension {
                    what: name.into(),
                    expected,
                    got,
                }));
            }
        }
        let point = Point { q, v, parameters };
        Ok(mat_out(py, &d.evaluate(self.quantity()?, &point)))
    }

    fn __repr__(&self) -> PyResult<String> {
        let q = self.quantity()?;
        Ok(output::quantity_text(&self.derivation, q, 100)
            .trim_end()
            .to_string())
    }
}

#[pymethods]
impl Derivation {
    /// The quantities' names, in order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner
            .quantities
            .iter()
            .map(|q| q.name.clone())
            .collect()
    }

    /// Every closed form as text (what ``nullspace derive`` prints).
    #[getter]
    fn text(&self) -> String {
        output::text(&self.inner, 100)
    }

    /// Every closed form as LaTeX.
    #[getter]
    fn latex(&self) -> String {
        output::latex(&self.inner)
    }

    /// Python source defining one function per quantity, ``f(q, qd, p=PARAMETERS)``
    /// returning a list of rows (what ``nullspace derive --format python`` writes).
    #[getter]
    fn python_source(&self) -> String {
        output::python(&self.inner, &self.header)
    }

    /// What was skipped and why.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.inner.notes.clone()
    }

    /// The parameter names and values (the order ``ClosedForm(..., parameters=)`` takes).
    #[getter]
    fn parameters(&self) -> Vec<(String, f64)> {
        let s = &self.inner.symbols;
        s.parameter_names
            .iter()
            .cloned()
            .zip(s.parameter_values.iter().copied())
            .collect()
    }

    /// The generated Python source compiled with ``exec`` in a fresh namespace: a dict
    /// ``{quantity name: function(q, qd, p=PARAMETERS)}``.
    fn functions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let namespace = PyDict::new(py);
        let source = std::ffi::CString::new(self.python_source())
            .map_err(|e| argument(format!("generated source: {e}")))?;
        py.run(&source, Some(&namespace), None)?;
        let out = PyDict::new(py);
        for q in &self.inner.quantities {
            if let Some(f) = namespace.get_item(output::code_name(q))? {
                out.set_item(&q.name, f)?;
            }
        }
        Ok(out)
    }

    fn __getitem__(&self, name: &str) -> PyResult<ClosedForm> {
        let index = self
            .inner
            .quantities
            .iter()
            .position(|q| q.name == name)
            .ok_or_else(|| {
                crate::errors::to_py(nullspace::Error::UnknownName {
                    kind: "closed form",
                    name: name.into(),
                    known: self.names(),
                })
            })?;
        Ok(ClosedForm {
            derivation: self.inner.clone(),
            index,
        })
    }

    fn __len__(&self) -> usize {
        self.inner.quantities.len()
    }

    fn __repr__(&self) -> String {
        format!("Derivation({})", self.names().join(", "))
    }
}

/// Derives the closed forms of `scenario` (a ``Scenario``). `what`: the groups
/// (``"jacobians,det,projected,dynamics,constraints"``, default all); `numeric`: parameter
/// names to replace by their values (``["all"]`` for every one); `budget`: seconds. The GIL
/// is released while it runs. Raises ``ArgumentError`` for what cannot be derived (naming
/// it) or a spent budget.
#[pyfunction]
#[pyo3(signature = (scenario, what=None, numeric=None, budget=20.0))]
pub(crate) fn derive(
    py: Python<'_>,
    scenario: &Scenario,
    what: Option<&str>,
    numeric: Option<Vec<String>>,
    budget: f64,
) -> PyResult<Derivation> {
    let what = match what {
        Some(w) => What::parse(w).py()?,
        None => What::all(),
    };
    if !(budget.is_finite() && budget >= 0.0) {
        return Err(argument(format!(
            "budget: expected seconds ≥ 0, got {budget}"
        )));
    }
    let options = Options {
        what,
        budget: Duration::from_secs_f64(budget),
        numeric_parameters: numeric.unwrap_or_default(),
        ..Options::default()
    };
    let sc = &scenario.inner;
    let input = nullspace::io::derive_input::from_scenario(sc);
    let inner = py.detach(|| Lib::new(&input, &options)).py()?;
    let header = format!(
        "Closed forms of scenario '{}' (model '{}'), nullspace {}",
        sc.file.name,
        sc.model.name(),
        env!("CARGO_PKG_VERSION")
    );
    Ok(Derivation {
        inner: Arc::new(inner),
        header,
    })
}

/// Registers `derive`, `Derivation` and `ClosedForm`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Derivation>()?;
    m.add_class::<ClosedForm>()?;
    m.add_function(wrap_pyfunction!(derive, m)?)?;
    Ok(())
}
