use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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
