use std::time::Duration;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes};

use super::args_py::{arg, arg_f64, arg_f64_where, arg_int, opt};
use super::scenario_py::PyScenario;
use super::trajectory_py::PyTrajectory;
use super::{guard, scenario_err, DeltalaneError};
use crate::planner::{certify_trajectory, plan, Plan, PlanOptions, PlannerKind, EXTERNAL};
use crate::scenario::{Scenario, MAX_SEGMENTS};

/// A planned trajectory (see `deltalane.plan`).
#[pyclass(name = "Plan", module = "deltalane._core", frozen)]
pub struct PyPlan {
    pub(crate) inner: Plan,
}

#[pymethods]
impl PyPlan {
    /// Whether this plan's planner certifies (`sos`, `rrt-sos`) or is a
    /// baseline (`mean`, `grid`); False for a planner this build does not know.
    #[getter]
    fn certifies(&self) -> bool {
        PlannerKind::parse(&self.inner.planner).is_some_and(|k| k.certifies())
    }
    /// The whole plan, certificate included, as bytes (CBOR): every float
    /// exact, infinities and NaN included; what pickling sends.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.to_bytes())
    }
    /// Reads `to_bytes`.
    #[staticmethod]
    fn from_bytes(data: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard("Plan.from_bytes", || {
            let data: Vec<u8> = arg("data", data, "bytes from Plan.to_bytes")?;
            let inner =
                Plan::from_bytes(&data).map_err(|e| DeltalaneError::new_err(e.to_string()))?;
            Ok(PyPlan { inner })
        })
    }
    /// Pickled through `to_bytes` (exact; JSON writes infinities as null).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let from_bytes = slf.get_type().getattr("from_bytes")?;
        Ok((from_bytes, (slf.get().to_bytes(slf.py()),)))
    }
    /// Equal to another plan when every field is, certificate included
    /// (floats bit for bit; NaN equals NaN).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> Py<PyAny> {
        eq_or_not_implemented(other, |o: &PyPlan| self.inner == o.inner)
    }
    #[getter]
    fn planner(&self) -> &str {
        &self.inner.planner
    }
    /// "Certified", "Infeasible", "NotCertified", "MaxIterations", "SolverError" or "TimeLimit".
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status.as_str()
    }
    #[getter]
    fn certified(&self) -> bool {
        self.inner.is_certified()
    }
    /// How Δ was shared: "per_obstacle" or "total" (its Δ_j are in `obstacles`).
    #[getter]
    fn allocation(&self) -> &'static str {
        self.inner.allocation.as_str()
    }
    #[getter]
    fn message(&self) -> &str {
        &self.inner.message
    }
    /// s + 1 waypoints `[x1, x2]`.
    #[getter]
    fn waypoints(&self) -> Vec<[f64; 2]> {
        self.inner.waypoints.clone()
    }
    #[getter]
    fn times(&self) -> Vec<f64> {
        self.inner.times.clone()
    }
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length
    }
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }
    #[getter]
    fn solve_time_s(&self) -> f64 {
        self.inner.solve_time_s
    }
    #[getter]
    fn delta(&self) -> f64 {
        self.inner.delta
    }
    #[getter]
    fn accepted_by_planner(&self) -> bool {
        self.inner.accepted_by_planner
    }
    /// Per obstacle, the bound it was planned with and the largest value
    /// of that bound along the path.
    #[getter]
    fn obstacles(&self) -> Vec<PyObstacleReport> {
        self.inner
            .obstacles
            .iter()
            .map(|o| PyObstacleReport { inner: o.clone() })
            .collect()
    }
    /// Largest bound on the collision probability along the path (the
    /// certified value), per obstacle name.
    #[getter]
    fn max_risk_bound(&self) -> Vec<(String, f64)> {
        self.inner
            .obstacles
            .iter()
            .map(|o| (o.name.clone(), o.max_risk_bound))
            .collect()
    }
    /// The plan's trajectory (its knot times and waypoints).
    #[getter]
    fn trajectory(&self) -> PyTrajectory {
        PyTrajectory {
            inner: self.inner.trajectory(),
        }
    }
    /// Position at time `t`.
    fn position(&self, t: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
        Ok(self.inner.trajectory().position(arg_f64("t", t)?))
    }
    /// Reads a plan written by `to_json` (`source` names it in errors).
    #[staticmethod]
    #[pyo3(signature = (text, source = None))]
    fn from_json(text: &Bound<'_, PyAny>, source: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        guard("Plan.from_json", || {
            let text: String = arg("text", text, "a str")?;
            let source: String =
                opt(source, |s| arg("source", s, "a str"))?.unwrap_or_else(|| "<string>".into());
            let inner = Plan::from_json(&text, &source)
                .map_err(|e| DeltalaneError::new_err(e.to_string()))?;
            Ok(PyPlan { inner })
        })
    }
    /// The plan as JSON (`certificate=True` adds every Gram matrix).
    #[pyo3(signature = (certificate = None))]
    fn to_json(&self, certificate: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
        let certificate = opt(certificate, |c| arg("certificate", c, "a bool"))?;
        Ok(self.inner.to_json(certificate.unwrap_or(false)))
    }
    // --- the piecewise-linear trajectory ------------------------------------
    /// The knot times t_0 … t_s [s] (the same as `times`).
    #[getter]
    fn knot_times(&self) -> Vec<f64> {
        self.inner.times.clone()
    }
    /// The piece driven at time `t` [s]: the last one starting at or before
    /// `t` (a knot inside the horizon belongs to the piece it starts), 0
    /// before t_0, the last piece from t_s on.
    fn piece(&self, t: &Bound<'_, PyAny>) -> PyResult<usize> {
        Ok(self.inner.trajectory().piece_at(arg_f64("t", t)?))
    }
    /// The velocity `[v1, v2]` [m/s] at time `t` [s]: that of the piece driven at `t` (see `piece`).
    fn velocity(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let [v1, v2] = self.inner.trajectory().velocity_at(arg_f64("t", t)?);
        Ok((v1, v2))
    }
    fn __repr__(&self) -> String {
        format!(
            "Plan(planner={:?}, status={}, length={:.4}, solve_time_s={:.4})",
            self.inner.planner,
            self.inner.status.as_str(),
            self.inner.length,
            self.inner.solve_time_s
        )
    }
}

/// Plans on a scenario with the chosen planner; `delta` and `segments`
/// override the scenario's.
#[pyfunction]
#[pyo3(signature = (
    scenario, delta = None, planner = None, segments = None, time_limit = None, warm_start = None,
    deltas = None, reallocate = None
))]
#[allow(clippy::too_many_arguments)]
pub fn plan_scenario(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    delta: Option<&Bound<'_, PyAny>>,
    planner: Option<&Bound<'_, PyAny>>,
    segments: Option<&Bound<'_, PyAny>>,
    time_limit: Option<&Bound<'_, PyAny>>,
    warm_start: Option<&Bound<'_, PyAny>>,
    deltas: Option<&Bound<'_, PyAny>>,
    reallocate: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyPlan> {
    guard("plan", || {
        let sc = scenario_with(scenario, delta, segments)?;
        let sc = with_chosen_deltas(&sc, sc.planner.delta, deltas)?;
        let planner: String = opt(planner, |p| arg("planner", p, "a planner name"))?
            .unwrap_or_else(|| PlannerKind::Sos.as_str().into());
        let planner = planner.as_str();
        let kind = PlannerKind::parse(planner).ok_or_else(|| {
            let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.as_str()).collect();
            DeltalaneError::new_err(format!(
                "unknown planner '{planner}': expected one of {}",
                names.join(", ")
            ))
        })?;
        let time_limit = opt(time_limit, |t| {
            arg_f64_where("time_limit", t, |v| v > 0.0, "a positive number of seconds")
        })?;
        let mut opts = PlanOptions {
            warm_start: opt(warm_start, |w| PyTrajectory::arg("warm_start", w))?,
            ..PlanOptions::default()
        };
        if let Some(r) = opt(reallocate, |r| arg("reallocate", r, "True or False"))? {
            opts.reallocate = r;
        }
        if let Some(t) = time_limit {
            // Past `Duration`'s range (about 585 billion years) means no budget.
            opts.time_limit = Duration::try_from_secs_f64(t).unwrap_or(Duration::MAX);
        }
        let p = py.detach(|| plan(&sc, kind, &opts));
        Ok(PyPlan { inner: p })
    })
}

/// Certifies any trajectory (a `Trajectory`, or a `Plan`'s) on a scenario
/// (with `delta` overriding its Δ): a `Plan` named `planner` (default
/// "external") with the certificate, verification, risk figures and status
/// (`Certified` or `NotCertified`) the planners give their own trajectories.
#[pyfunction]
#[pyo3(signature = (scenario, trajectory, delta = None, planner = None))]
pub fn certify(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    trajectory: &Bound<'_, PyAny>,
    delta: Option<&Bound<'_, PyAny>>,
    planner: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyPlan> {
    guard("certify", || {
        let sc = scenario_with(scenario, delta, None)?;
        let traj = PyTrajectory::arg("trajectory", trajectory)?;
        let planner: Option<String> = opt(planner, |p| arg("planner", p, "a str"))?;
        if planner.as_deref().is_some_and(|p| p.trim().is_empty()) {
            return Err(DeltalaneError::new_err(
                "planner = '': expected a planner name",
            ));
        }
        let plan = py
            .detach(|| certify_trajectory(&sc, traj))
            .map_err(|e| DeltalaneError::new_err(format!("trajectory: {e}")))?;
        Ok(PyPlan {
            inner: Plan {
                planner: planner.unwrap_or_else(|| EXTERNAL.to_string()),
                ..plan
            },
        })
    })
}

/// The `scenario` argument with the `delta` and `segments` arguments applied
/// (a plan's overrides, read as `plan_scenario` reads them).
pub(crate) fn scenario_with(
    scenario: &Bound<'_, PyAny>,
    delta: Option<&Bound<'_, PyAny>>,
    segments: Option<&Bound<'_, PyAny>>,
) -> PyResult<Scenario> {
    let scenario = PyScenario::arg("scenario", scenario)?;
    // Δ is checked by the scenario, which names it.
    let delta = opt(delta, |d| arg_f64("delta", d))?;
    let segments = opt(segments, |s| arg_int("segments", s, 1..=MAX_SEGMENTS))?;
    let mut sc = scenario.get().inner.clone();
    if let Some(d) = delta {
        sc = sc.with_delta(d).map_err(scenario_err)?;
    }
    if let Some(s) = segments {
        sc = sc.with_segments(s).map_err(scenario_err)?;
    }
    Ok(sc)
}

/// `sc` at Δ = `delta` with each obstacle's Δ_j set to `deltas` (a
/// sequence of numbers in obstacle order, kept to the scenario's allocation
/// rule), or unchanged when `deltas` is None.
pub(crate) fn with_chosen_deltas(
    sc: &Scenario,
    delta: f64,
    deltas: Option<&Bound<'_, PyAny>>,
) -> PyResult<Scenario> {
    let Some(deltas) = opt(deltas, |d| {
        arg::<Vec<f64>>("deltas", d, "a sequence of Δ_j, one per obstacle")
    })?
    else {
        return Ok(sc.clone());
    };
    sc.with_delta(delta)
        .and_then(|at| at.with_deltas(&deltas))
        .map_err(scenario_err)
}

/// `__eq__` of a pyclass `T` (`NotImplemented` when `other` is not a `T`).
pub(crate) fn eq_or_not_implemented<T: pyo3::PyClass>(
    other: &Bound<'_, PyAny>,
    eq: impl FnOnce(&T) -> bool,
) -> Py<PyAny> {
    let py = other.py();
    match other.cast::<T>() {
        Ok(o) => PyBool::new(py, eq(&o.borrow()))
            .to_owned()
            .into_any()
            .unbind(),
        Err(_) => py.NotImplemented(),
    }
}

/// How many plans this process has made (`deltalane.plan` and every
/// planner run through it).
#[pyfunction]
pub fn plans_made() -> usize {
    crate::planner::plans_made()
}

/// One obstacle's risk figures in a plan: its Δ_j, the bound of each of
/// its polynomials (`cantelli(2)`, `moments(2k)`) and the largest value of
/// the obstacle's bound along the path, with its time.
#[pyclass(name = "ObstacleReport", module = "deltalane._core", frozen)]
pub struct PyObstacleReport {
    inner: crate::planner::ObstacleReport,
}

#[pymethods]
impl PyObstacleReport {
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    #[getter]
    fn delta(&self) -> f64 {
        self.inner.delta
    }
    /// The bound of each polynomial of the obstacle, e.g. `["moments(24)", …]`.
    #[getter]
    fn bounds(&self) -> Vec<String> {
        self.inner.bounds.clone()
    }
    /// The largest bound along the path (the certified value when `Certified`).
    #[getter]
    fn max_bound(&self) -> f64 {
        self.inner.max_risk_bound
    }
    #[getter]
    fn max_bound_time(&self) -> f64 {
        self.inner.max_risk_time
    }
    fn __repr__(&self) -> String {
        format!(
            "ObstacleReport(name={:?}, delta={}, bounds={:?}, max_bound={:e})",
            self.inner.name, self.inner.delta, self.inner.bounds, self.inner.max_risk_bound
        )
    }
}

/// The planner names.
#[pyfunction]
pub fn planners() -> Vec<&'static str> {
    PlannerKind::ALL.iter().map(|k| k.as_str()).collect()
}

/// A planner of `plan`: its `name` and whether it `certifies` (bounds the
/// risk itself, so that its plan is followed only when `Certified`).
#[pyclass(name = "PlannerKind", module = "deltalane._core", frozen)]
pub struct PyPlannerKind {
    kind: PlannerKind,
}

#[pymethods]
impl PyPlannerKind {
    #[getter]
    fn name(&self) -> &'static str {
        self.kind.as_str()
    }
    #[getter]
    fn certifies(&self) -> bool {
        self.kind.certifies()
    }
    fn __repr__(&self) -> String {
        format!(
            "PlannerKind(name={:?}, certifies={})",
            self.kind.as_str(),
            if self.kind.certifies() {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// The planners, in the order of `planners()`.
#[pyfunction]
pub fn planner_kinds() -> Vec<PyPlannerKind> {
    PlannerKind::ALL
        .into_iter()
        .map(|kind| PyPlannerKind { kind })
        .collect()
}
