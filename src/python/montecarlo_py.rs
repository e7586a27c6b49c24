//! The Monte Carlo validator and its report. The report and its parts cross
//! into Python as frozen objects with typed getters; each is picklable and
//! reads back from `to_json` exactly (serde, shortest round-trip floats).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyType;
use serde::{de::DeserializeOwned, Serialize};

use super::args_py::{arg, arg_f64, arg_int, arg_unit, bad_value, opt};
use super::plan_py::PyPlan;
use super::scenario_py::PyScenario;
use super::{guard, DeltalaneError};
use crate::montecarlo::{
    clopper_pearson, validate_plan, validate_trajectory, CompiledTrajectory, Estimate,
    ObstacleRisk, PlanSummary, ValidationReport, ValidationSettings, NO_TRAJECTORY,
};
use crate::trajectory::Trajectory;

/// The statuses of plans that hold no trajectory to validate, as exported
/// to Python (`NO_TRAJECTORY`).
pub fn no_trajectory() -> Vec<&'static str> {
    NO_TRAJECTORY.iter().map(|s| s.as_str()).collect()
}

/// `waypoints` and `times` (or, without times, equal pieces over the
/// scenario's horizon) as a trajectory, checked by `Trajectory::check`,
/// whose message names the argument and the waypoint or time.
fn trajectory(
    waypoints: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    scenario: &crate::scenario::Scenario,
) -> PyResult<Trajectory> {
    let waypoints: Vec<[f64; 2]> = arg("waypoints", waypoints, "a sequence of [x1, x2] pairs")?;
    let times: Option<Vec<f64>> = opt(times, |t| {
        arg("times", t, "a sequence of times, one per waypoint")
    })?;
    let traj = match times {
        Some(times) => Trajectory { times, waypoints },
        None => Trajectory::uniform(scenario.t0, scenario.tf, waypoints),
    };
    traj.check()
        .map_err(|e| DeltalaneError::new_err(e.to_string()))?;
    Ok(traj)
}

fn to_json_text<T: Serialize>(value: &T, indent: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    let indent: Option<usize> = opt(indent, |i| arg_int("indent", i, 0..=16))?;
    let text = match indent {
        None => serde_json::to_string(value),
        Some(n) => {
            let pad = vec![b' '; n];
            let mut out = Vec::new();
            let fmt = serde_json::ser::PrettyFormatter::with_indent(&pad);
            let mut ser = serde_json::Serializer::with_formatter(&mut out, fmt);
            value
                .serialize(&mut ser)
                .map(|()| String::from_utf8(out).expect("serde_json writes UTF-8"))
        }
    };
    text.map_err(|e| DeltalaneError::new_err(e.to_string()))
}

fn from_json_text<T: DeserializeOwned>(what: &str, text: &Bound<'_, PyAny>) -> PyResult<T> {
    let text: String = arg("text", text, "a str holding JSON")?;
    serde_json::from_str(&text)
        .map_err(|e| DeltalaneError::new_err(format!("text: not a {what} ({e})")))
}

/// A frozen Python class around a serde value: `==` on the Rust value,
/// `to_json(indent=None)`, `from_json` (a classmethod, so that pickle finds
/// it by reference) and `__reduce__` through them; then the class's own
/// methods.
macro_rules! report_class {
    ($py_ty:ident, $inner:ty, $name:tt, { $($methods:tt)* }) => {
        #[pyclass(name = $name, module = "deltalane._core", frozen, eq)]
        #[derive(Clone, PartialEq)]
        pub struct $py_ty {
            pub(crate) inner: $inner,
        }

        #[pymethods]
        impl $py_ty {
            /// As JSON (`indent`: pretty-printed with that many spaces);
            /// `from_json` reads it back exactly.
            #[pyo3(signature = (indent = None))]
            fn to_json(&self, indent: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
                to_json_text(&self.inner, indent)
            }
            /// Reads what `to_json` wrote.
            #[classmethod]
            fn from_json(_cls: &Bound<'_, PyType>, text: &Bound<'_, PyAny>) -> PyResult<Self> {
                guard(concat!($name, ".from_json"), || {
                    Ok(Self { inner: from_json_text($name, text)? })
                })
            }
            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> PyResult<(Bound<'py, PyAny>, (String,))> {
                let text = to_json_text(&slf.get().inner, None)?;
                Ok((slf.get_type().getattr("from_json")?, (text,)))
            }
            $($methods)*
        }
    };
}

report_class!(PyEstimate, Estimate, "Estimate", {
    /// Samples that hit.
    #[getter]
    fn hits(&self) -> u64 {
        self.inner.hits
    }
    /// Samples drawn.
    #[getter]
    fn n(&self) -> u64 {
        self.inner.n
    }
    /// `hits / n`.
    #[getter]
    fn p(&self) -> f64 {
        self.inner.p
    }
    /// Clopper–Pearson lower bound.
    #[getter]
    fn lo(&self) -> f64 {
        self.inner.lo
    }
    /// Clopper–Pearson upper bound.
    #[getter]
    fn hi(&self) -> f64 {
        self.inner.hi
    }
    #[getter]
    fn confidence(&self) -> f64 {
        self.inner.confidence
    }
    /// `(hi − lo) / 2`.
    #[getter]
    fn half_width(&self) -> f64 {
        self.inner.half_width()
    }
    fn __str__(&self) -> String {
        let e = &self.inner;
        format!("{:.5} [{:.5}, {:.5}]", e.p, e.lo, e.hi)
    }
    fn __repr__(&self) -> String {
        let e = &self.inner;
        format!(
            "Estimate(hits={}, n={}, p={:?}, lo={:?}, hi={:?}, confidence={:?})",
            e.hits, e.n, e.p, e.lo, e.hi, e.confidence
        )
    }
});

report_class!(PyObstacleRisk, ObstacleRisk, "ObstacleRisk", {
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    /// The Δ the obstacle was planned with.
    #[getter]
    fn delta(&self) -> f64 {
        self.inner.delta
    }
    /// `Prob(x(t) ∈ obstacle at some t)`.
    #[getter]
    fn trajectory_risk(&self) -> PyEstimate {
        PyEstimate {
            inner: self.inner.trajectory_risk,
        }
    }
    /// The largest pointwise risk over the grid times (its interval holds
    /// for that time alone).
    #[getter]
    fn pointwise_max(&self) -> PyEstimate {
        PyEstimate {
            inner: self.inner.pointwise_max,
        }
    }
    #[getter]
    fn pointwise_max_time(&self) -> f64 {
        self.inner.pointwise_max_time
    }
    /// The largest Cantelli bound over the grid.
    #[getter]
    fn bound_max(&self) -> f64 {
        self.inner.bound_max
    }
    #[getter]
    fn bound_max_time(&self) -> f64 {
        self.inner.bound_max_time
    }
    /// "ok" (pointwise upper bound ≤ Δ at every grid time), "violated"
    /// (lower bound > Δ somewhere) or "inconclusive".
    #[getter]
    fn verdict(&self) -> &'static str {
        self.inner.verdict().as_str()
    }
    fn __repr__(&self) -> String {
        format!(
            "ObstacleRisk(name={:?}, delta={:?}, pointwise_max={:?}, verdict={:?})",
            self.inner.name,
            self.inner.delta,
            self.inner.pointwise_max.p,
            self.inner.verdict().as_str()
        )
    }
});

report_class!(
    PyValidationSettings,
    ValidationSettings,
    "ValidationSettings",
    {
        #[getter]
        fn samples(&self) -> u64 {
            self.inner.samples
        }
        #[getter]
        fn seed(&self) -> u64 {
            self.inner.seed
        }
        #[getter]
        fn confidence(&self) -> f64 {
            self.inner.confidence
        }
        #[getter]
        fn grid(&self) -> usize {
            self.inner.grid
        }
        #[getter]
        fn batch(&self) -> u64 {
            self.inner.batch
        }
        #[getter]
        fn stop_below(&self) -> Option<f64> {
            self.inner.stop_below
        }
        #[getter]
        fn half_width(&self) -> Option<f64> {
            self.inner.half_width
        }
        /// The wall-clock budget [s], or `None` for no limit.
        #[getter]
        fn time_limit_s(&self) -> Option<f64> {
            self.inner.time_limit_s
        }
        fn __repr__(&self) -> String {
            format!("{:?}", self.inner)
        }
    }
);

report_class!(PyPlanSummary, PlanSummary, "PlanSummary", {
    #[getter]
    fn planner(&self) -> &str {
        &self.inner.planner
    }
    #[getter]
    fn status(&self) -> &str {
        &self.inner.status
    }
    #[getter]
    fn delta(&self) -> f64 {
        self.inner.delta
    }
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length
    }
    #[getter]
    fn allocation(&self) -> &str {
        self.inner.allocation.as_str()
    }
    /// The plan file it was read from, if any.
    #[getter]
    fn source(&self) -> Option<&str> {
        self.inner.source.as_deref()
    }
    fn __repr__(&self) -> String {
        format!("{:?}", self.inner)
    }
});

/// `rows` (one per obstacle, each one value per grid time) as an array of
/// shape (obstacles, grid times).
fn curves<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    grid: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), grid])
}

report_class!(PyValidationReport, ValidationReport, "ValidationReport", {
    #[getter]
    fn settings(&self) -> PyValidationSettings {
        PyValidationSettings {
            inner: self.inner.settings.clone(),
        }
    }
    /// Samples drawn.
    #[getter]
    fn samples(&self) -> u64 {
        self.inner.samples
    }
    /// `Prob(x(t) ∈ some obstacle at some t)`.
    #[getter]
    fn trajectory_risk(&self) -> PyEstimate {
        PyEstimate {
            inner: self.inner.trajectory_risk,
        }
    }
    /// One `ObstacleRisk` per obstacle, in the scenario's order.
    #[getter]
    fn per_obstacle(&self) -> Vec<PyObstacleRisk> {
        self.inner
            .per_obstacle
            .iter()
            .map(|o| PyObstacleRisk { inner: o.clone() })
            .collect()
    }
    /// The grid times of the pointwise curves.
    #[getter]
    fn grid_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.grid_times)
    }
    /// Estimated `Prob(x(t_g) ∈ obstacle j)`, shape (obstacles, grid times).
    #[getter]
    fn pointwise<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        curves(py, &self.inner.pointwise, self.inner.grid_times.len())
    }
    /// Clopper–Pearson lower bounds of `pointwise`.
    #[getter]
    fn pointwise_lo<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        curves(py, &self.inner.pointwise_lo, self.inner.grid_times.len())
    }
    /// Clopper–Pearson upper bounds of `pointwise`.
    #[getter]
    fn pointwise_hi<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        curves(py, &self.inner.pointwise_hi, self.inner.grid_times.len())
    }
    /// The Cantelli bound of each obstacle at `(x(t_g), t_g)`.
    #[getter]
    fn bound<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        curves(py, &self.inner.bound, self.inner.grid_times.len())
    }
    /// "max_samples", "below_target", "half_width" or "time_limit".
    #[getter]
    fn stopped_by(&self) -> &'static str {
        self.inner.stopped_by.as_str()
    }
    /// The scenario's name.
    #[getter]
    fn scenario(&self) -> &str {
        &self.inner.scenario
    }
    /// The validated plan, or `None` for bare waypoints.
    #[getter]
    fn plan(&self) -> Option<PyPlanSummary> {
        self.inner.plan.clone().map(|inner| PyPlanSummary { inner })
    }
    /// Whether every obstacle's verdict is "ok".
    #[getter]
    fn ok(&self) -> bool {
        self.inner.ok()
    }
    /// The risks of the obstacle called `name`.
    fn obstacle(&self, name: &Bound<'_, PyAny>) -> PyResult<PyObstacleRisk> {
        let name: String = arg("name", name, "an obstacle name")?;
        match self.inner.obstacle(&name) {
            Some(o) => Ok(PyObstacleRisk { inner: o.clone() }),
            None => {
                let names: Vec<&str> = self
                    .inner
                    .per_obstacle
                    .iter()
                    .map(|o| o.name.as_str())
                    .collect();
                Err(bad_value(
                    "name",
                    format!("{name:?}"),
                    &format!("an obstacle of the scenario: {}", names.join(", ")),
                ))
            }
        }
    }
    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "ValidationReport(scenario={:?}, samples={}, trajectory_risk={:?}, ok={})",
            r.scenario,
            r.samples,
            r.trajectory_risk.p,
            if r.ok() { "True" } else { "False" }
        )
    }
});

/// Two-sided Clopper–Pearson interval `(lo, hi)` for `k` successes in `n` trials.
#[pyfunction]
#[pyo3(signature = (k, n, confidence = None))]
pub fn clopper_pearson_interval(
    k: &Bound<'_, PyAny>,
    n: &Bound<'_, PyAny>,
    confidence: Option<&Bound<'_, PyAny>>,
) -> PyResult<(f64, f64)> {
    guard("clopper_pearson", || {
        let n = arg_int("n", n, 0..=u64::MAX)?;
        let k = arg_int("k", k, 0..=u64::MAX)?;
        if k > n {
            return Err(bad_value("k", k, &format!("at most n = {n}")));
        }
        let confidence = opt(confidence, |c| arg_unit("confidence", c))?.unwrap_or(0.95);
        Ok(clopper_pearson(k, n, confidence))
    })
}

/// Monte Carlo validation of a `Plan` or of bare `waypoints` (with `times`,
/// or equal pieces over the scenario's horizon); returns a
/// `ValidationReport`. The settings are checked by
/// `ValidationSettings::validate`, which names the field; here their Python
/// types and the integers' ranges. `source` names the plan's file in the
/// report.
#[pyfunction]
#[pyo3(signature = (
    scenario, trajectory, times = None, samples = None, seed = None, confidence = None,
    grid = None, batch = None, stop_below = None, half_width = None, time_limit = None,
    source = None
))]
#[allow(clippy::too_many_arguments)]
pub fn validate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    trajectory: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    confidence: Option<&Bound<'_, PyAny>>,
    grid: Option<&Bound<'_, PyAny>>,
    batch: Option<&Bound<'_, PyAny>>,
    stop_below: Option<&Bound<'_, PyAny>>,
    half_width: Option<&Bound<'_, PyAny>>,
    time_limit: Option<&Bound<'_, PyAny>>,
    source: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyValidationReport> {
    guard("validate", || {
        let scenario = PyScenario::arg("scenario", scenario)?;
        let sc = &scenario.get().inner;
        let d = ValidationSettings::default();
        let whole = |name, obj, default| -> PyResult<u64> {
            Ok(opt(obj, |o| arg_int(name, o, 0..=u64::MAX))?.unwrap_or(default))
        };
        let real = |name, obj| opt(obj, |o| arg_f64(name, o));
        let settings = ValidationSettings {
            samples: whole("samples", samples, d.samples)?,
            seed: whole("seed", seed, d.seed)?,
            confidence: real("confidence", confidence)?.unwrap_or(d.confidence),
            grid: opt(grid, |o| arg_int("grid", o, 0..=usize::MAX))?.unwrap_or(d.grid),
            batch: whole("batch", batch, d.batch)?,
            stop_below: real("stop_below", stop_below)?,
            half_width: real("half_width", half_width)?,
            // Left out or `None`: no limit (`deltalane.validate` passes
            // its default budget).
            time_limit_s: real("time_limit", time_limit)?,
        };
        let source: Option<String> = opt(source, |s| arg("source", s, "a str"))?;
        let report = if let Ok(plan) = trajectory.cast::<PyPlan>() {
            if times.is_some_and(|t| !t.is_none()) {
                return Err(DeltalaneError::new_err(
                    "times: a plan brings its own times; pass times only with bare waypoints",
                ));
            }
            let plan = &plan.get().inner;
            py.detach(|| validate_plan(sc, plan, source.as_deref(), &settings))
        } else {
            let traj = self::trajectory(trajectory, times, sc)?;
            py.detach(|| validate_trajectory(sc, &traj, &settings))
        };
        let inner = report.map_err(|e| DeltalaneError::new_err(e.to_string()))?;
        Ok(PyValidationReport { inner })
    })
}

/// For sample `eta` (values in `Scenario.params()` order): the first
/// collision `(time, piece)` of the trajectory with each obstacle, or `None`
/// (the model-level outcome, decided exactly).
#[pyfunction]
pub fn first_collisions(
    scenario: &Bound<'_, PyAny>,
    waypoints: &Bound<'_, PyAny>,
    times: &Bound<'_, PyAny>,
    eta: &Bound<'_, PyAny>,
) -> PyResult<Vec<Option<(f64, usize)>>> {
    guard("first_collisions", || {
        let scenario = PyScenario::arg("scenario", scenario)?;
        let scenario = scenario.get();
        let traj = trajectory(waypoints, Some(times), &scenario.inner)?;
        let eta = scenario.eta_arg(eta)?;
        let c = CompiledTrajectory::new(&scenario.inner, &traj)
            .map_err(|e| DeltalaneError::new_err(e.to_string()))?;
        let out = c
            .first_collisions(&eta)
            .map_err(|e| DeltalaneError::new_err(e.to_string()))?;
        Ok(out
            .into_iter()
            .map(|o| o.map(|c| (c.time, c.piece)))
            .collect())
    })
}
