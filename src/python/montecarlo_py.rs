use pyo3::prelude::*;

use super::scenario_py::PyScenario;
use super::{guard, DeltalaneError};
use crate::montecarlo::{
    clopper_pearson, validate_trajectory, CompiledTrajectory, ValidationSettings,
};
use crate::trajectory::Trajectory;

fn trajectory(waypoints: Vec<[f64; 2]>, times: Vec<f64>) -> PyResult<Trajectory> {
    if waypoints.len() < 2 || waypoints.len() != times.len() {
        return Err(DeltalaneError::new_err(format!(
            "a trajectory needs at least 2 waypoints and one time per waypoint, got {} waypoints and {} times",
            waypoints.len(),
            times.len()
        )));
    }
    if times.windows(2).any(|w| !(w[1] > w[0])) {
        return Err(DeltalaneError::new_err("times must be strictly increasing"));
    }
    Ok(Trajectory { times, waypoints })
}

/// Two-sided Clopper–Pearson interval `(lo, hi)` for `k` successes in `n` trials.
#[pyfunction]
#[pyo3(signature = (k, n, confidence = 0.95))]
pub fn clopper_pearson_interval(k: u64, n: u64, confidence: f64) -> PyResult<(f64, f64)> {
    guard("clopper_pearson", || {
        if k > n || !(confidence > 0.0 && confidence < 1.0) {
            return Err(DeltalaneError::new_err(format!(
                "expected 0 <= k <= n and confidence in (0, 1), got k = {k}, n = {n}, confidence = {confidence}"
            )));
        }
        Ok(clopper_pearson(k, n, confidence))
    })
}

/// Monte Carlo validation of a trajectory; returns the report as JSON.
#[pyfunction]
#[pyo3(signature = (scenario, waypoints, times, samples = 1_000_000, seed = 0, confidence = 0.95, grid = 101, batch = 4096, stop_below = None, half_width = None))]
#[allow(clippy::too_many_arguments)]
pub fn validate_json(
    py: Python<'_>,
    scenario: &PyScenario,
    waypoints: Vec<[f64; 2]>,
    times: Vec<f64>,
    samples: u64,
    seed: u64,
    confidence: f64,
    grid: usize,
    batch: u64,
    stop_below: Option<f64>,
    half_width: Option<f64>,
) -> PyResult<String> {
    guard("validate", || {
        let traj = trajectory(waypoints, times)?;
        let settings = ValidationSettings {
            samples,
            seed,
            confidence,
            grid,
            batch,
            stop_below,
            half_width,
            time_limit_s: None,
        };
        let report = py
            .detach(|| validate_trajectory(&scenario.inner, &traj, &settings))
            .map_err(|e| DeltalaneError::new_err(e.to_string()))?;
        serde_json::to_string(&report).map_err(|e| DeltalaneError::new_err(e.to_string()))
    })
}

/// For sample `eta` (values in `Scenario.params()` order): the first
/// collision `(time, piece)` of the trajectory with each obstacle, or `None`
/// (the model-level outcome, decided exactly).
#[pyfunction]
pub fn first_collisions(
    scenario: &PyScenario,
    waypoints: Vec<[f64; 2]>,
    times: Vec<f64>,
    eta: Vec<f64>,
) -> PyResult<Vec<Option<(f64, usize)>>> {
    guard("first_collisions", || {
        let traj = trajectory(waypoints, times)?;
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
