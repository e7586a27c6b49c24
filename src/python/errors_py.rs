use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};

pyo3::create_exception!(
    _core,
    DeltalaneError,
    PyValueError,
    "Base class of deltalane's errors."
);
pyo3::create_exception!(
    _core,
    ScenarioError,
    DeltalaneError,
    "A scenario file that cannot be used."
);

/// Runs `f`, turning a panic into a `DeltalaneError` instead of letting it
/// cross into Python.
pub(crate) fn guard<T>(what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(DeltalaneError::new_err(format!(
                "internal error in {what}: {msg}"
            )))
        }
    }
}

pub(crate) fn scenario_err(e: crate::scenario::ScenarioError) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// `ArgumentTypeError(DeltalaneError, TypeError)`: an argument of the wrong
/// Python type. Made once per interpreter with `type(...)`, because an
/// exception class with two bases cannot be declared with
/// `create_exception!`.
static ARGUMENT_TYPE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// The `ArgumentTypeError` class.
pub(crate) fn argument_type_error_class(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    ARGUMENT_TYPE_ERROR
        .get_or_try_init(py, || {
            let bases = (
                py.get_type::<DeltalaneError>(),
                py.get_type::<PyTypeError>(),
            );
            let dict = PyDict::new(py);
            dict.set_item("__module__", "deltalane._core")?;
            dict.set_item(
                "__doc__",
                "An argument of the wrong type: both a DeltalaneError and a TypeError.",
            )?;
            let class = py
                .get_type::<PyType>()
                .call1(("ArgumentTypeError", bases, dict))?;
            Ok::<_, PyErr>(class.cast_into::<PyType>()?.unbind())
        })
        .map(|c| c.bind(py))
}

/// An `ArgumentTypeError` with message `msg`.
pub(crate) fn argument_type_error(py: Python<'_>, msg: String) -> PyErr {
    match argument_type_error_class(py) {
        Ok(class) => PyErr::from_type(class.clone(), msg),
        Err(e) => e,
    }
}
