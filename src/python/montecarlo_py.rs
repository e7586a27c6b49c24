use pyo3::prelude::*;

use super::args_py::{arg, arg_f64, arg_int, arg_unit, bad_value, opt};
use super::scenario_py::PyScenario;
use super::{guard, DeltalaneError};
use crate::montecarlo::{
    clopper_pearson, validate_trajectory, CompiledTrajectory, ValidationSettings,
};
use crate::trajectory::Trajectory;

/// The `waypoints` and `times` arguments as a trajectory; finiteness and
/// order are checked by the validator, which names the waypoint or time.
fn trajectory(waypoints: &Bound<'_, PyAny>, times: &Bound<'_, PyAny>) -> PyResult<Trajectory> {
    let waypoints: Vec<[f64; 2]> = arg("waypoints", waypoints, "a sequence of [x1, x2] pairs")?;
    let times: Vec<f64> = arg("times", times, "a sequence of times, one per waypoint")?;
    if waypoints.len() < 2 || waypoints.len() != times.len() {
        return Err(DeltalaneError::new_err(format!(
            "a trajectory needs at least 2 waypoints and one time per waypoint, got {} waypoints and {} times",
            waypoints.len(),
            times.len()
        )));
    }
    Ok(Trajectory { times, waypoints })
}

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

/// Monte Carlo validation of a trajectory; returns the report as JSON.
/// The settings are checked by `ValidationSettings::validate`, which names
/// the field; here their Python types and the integers' ranges.
#[pyfunction]
#[pyo3(signature = (
    scenario, waypoints, times, samples = None, seed = None, confidence = None, grid = None,
    batch = None, stop_below = None, half_width = None, time_limit = None
))]
#[allow(clippy::too_many_arguments)]
pub fn validate_json(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    waypoints: &Bound<'_, PyAny>,
    times: &Bound<'_, PyAny>,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    confidence: Option<&Bound<'_, PyAny>>,
    grid: Option<&Bound<'_, PyAny>>,
    batch: Option<&Bound<'_, PyAny>>,
    stop_below: Option<&Bound<'_, PyAny>>,
    half_width: Option<&Bound<'_, PyAny>>,
    time_limit: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    guard("validate", || {
        let scenario = PyScenario::arg("scenario", scenario)?;
        let traj = trajectory(waypoints, times)?;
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
        let sc = &scenario.get().inner;
        let report = py
            .detach(|| validate_trajectory(sc, &traj, &settings))
            .map_err(|e| DeltalaneError::new_err(e.to_string()))?;
        serde_json::to_string(&report).map_err(|e| DeltalaneError::new_err(e.to_string()))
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
        let traj = trajectory(waypoints, times)?;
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
