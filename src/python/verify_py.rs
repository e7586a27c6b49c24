use pyo3::prelude::*;

use super::args_py::arg;
use super::guard;
use super::plan_py::{scenario_with, PyPlan};
use crate::planner::verify::{verify, VerifyReport};

/// What re-verifying a plan against its scenario found (see `deltalane.verify`).
#[pyclass(name = "VerifyReport", module = "deltalane._core", frozen)]
pub struct PyVerifyReport {
    inner: VerifyReport,
}

#[pymethods]
impl PyVerifyReport {
    /// True when no problem was found: the plan is what it states.
    #[getter]
    fn verified(&self) -> bool {
        self.inner.verified()
    }
    #[getter]
    fn planner(&self) -> &str {
        &self.inner.planner
    }
    /// The status the plan states.
    #[getter]
    fn stored_status(&self) -> &'static str {
        self.inner.stored_status.as_str()
    }
    /// What the checks give ("Certified" or "NotCertified"), or None when
    /// the plan's knots are too broken to check.
    #[getter]
    fn checked_status(&self) -> Option<&'static str> {
        self.inner.checked_status.map(|s| s.as_str())
    }
    /// Every inconsistency found, one sentence each.
    #[getter]
    fn problems(&self) -> Vec<String> {
        self.inner.problems.clone()
    }
    /// The limits the waypoints break, one sentence each.
    #[getter]
    fn limit_violations(&self) -> Vec<String> {
        self.inner
            .limit_violations
            .iter()
            .map(|v| v.to_string())
            .collect()
    }
    /// Recomputed certificate entries: (entries, SOS bounds passed, exact minima passed).
    #[getter]
    fn certificate_entries(&self) -> Option<(usize, usize, usize)> {
        self.inner
            .verification
            .map(|v| (v.entries, v.sos_passed, v.exact_passed))
    }
    /// Recomputed largest Cantelli bound per obstacle: (name, bound, Δ_j).
    #[getter]
    fn risk(&self) -> Vec<(String, f64, f64)> {
        self.inner.risk.clone()
    }
    #[getter]
    fn verify_time_s(&self) -> f64 {
        self.inner.verify_time_s
    }
    /// The report as JSON.
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.inner).unwrap_or_default()
    }
    fn __repr__(&self) -> String {
        format!(
            "VerifyReport(planner={:?}, stored_status={}, verified={}, problems={})",
            self.inner.planner,
            self.inner.stored_status.as_str(),
            self.inner.verified(),
            self.inner.problems.len()
        )
    }
}

/// Re-verifies `plan` against `scenario`; `delta` and `segments` are the
/// overrides the plan was made with (as for `plan_scenario`).
#[pyfunction]
#[pyo3(signature = (plan, scenario, delta = None, segments = None))]
pub fn verify_plan(
    py: Python<'_>,
    plan: &Bound<'_, PyAny>,
    scenario: &Bound<'_, PyAny>,
    delta: Option<&Bound<'_, PyAny>>,
    segments: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyVerifyReport> {
    guard("verify", || {
        let plan: Bound<'_, PyPlan> = arg("plan", plan, "a deltalane.Plan")?;
        let sc = scenario_with(scenario, delta, segments)?;
        let plan = &plan.get().inner;
        let inner = py.detach(|| verify(plan, &sc));
        Ok(PyVerifyReport { inner })
    })
}
