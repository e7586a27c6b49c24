use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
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

/// A `DeltalaneError` subclass that is also a builtin exception: made once
/// per interpreter with `type(name, (DeltalaneError, builtin), …)`, because
/// an exception class with two bases cannot be declared with
/// `create_exception!`.
pub(crate) struct DualError {
    class: PyOnceLock<Py<PyType>>,
    name: &'static str,
    doc: &'static str,
    builtin: fn(Python<'_>) -> Bound<'_, PyType>,
}

impl DualError {
    /// The class.
    pub(crate) fn class<'py>(&'py self, py: Python<'py>) -> PyResult<&'py Bound<'py, PyType>> {
        self.class
            .get_or_try_init(py, || {
                let bases = (py.get_type::<DeltalaneError>(), (self.builtin)(py));
                let dict = PyDict::new(py);
                dict.set_item("__module__", "deltalane._core")?;
                dict.set_item("__doc__", self.doc)?;
                let class = py.get_type::<PyType>().call1((self.name, bases, dict))?;
                Ok::<_, PyErr>(class.cast_into::<PyType>()?.unbind())
            })
            .map(|c| c.bind(py))
    }

    /// An exception of this class with message `msg`.
    pub(crate) fn err(&self, py: Python<'_>, msg: String) -> PyErr {
        match self.class(py) {
            Ok(class) => PyErr::from_type(class.clone(), msg),
            Err(e) => e,
        }
    }
}

/// `ArgumentTypeError(DeltalaneError, TypeError)`: an argument of the wrong
/// Python type.
pub(crate) static ARGUMENT_TYPE_ERROR: DualError = DualError {
    class: PyOnceLock::new(),
    name: "ArgumentTypeError",
    doc: "An argument of the wrong type: both a DeltalaneError and a TypeError.",
    builtin: |py| py.get_type::<PyTypeError>(),
};

/// `ArgumentIndexError(DeltalaneError, IndexError)`: an index argument out
/// of range.
pub(crate) static ARGUMENT_INDEX_ERROR: DualError = DualError {
    class: PyOnceLock::new(),
    name: "ArgumentIndexError",
    doc: "An index out of range: both a DeltalaneError and an IndexError.",
    builtin: |py| py.get_type::<PyIndexError>(),
};

/// An `ArgumentTypeError` with message `msg`.
pub(crate) fn argument_type_error(py: Python<'_>, msg: String) -> PyErr {
    ARGUMENT_TYPE_ERROR.err(py, msg)
}
