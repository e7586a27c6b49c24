//! Replanning: `Observation` and what `Scenario.observe` and
//! `Scenario.replanned` read (`src/scenario/replan.rs`).

use pyo3::prelude::*;

use super::args_py::{arg, arg_f64, arg_int, finite};
use super::plan_py::eq_or_not_implemented;
use super::{guard, scenario_err};
use crate::scenario::{Limits, Observation, ReplanState, Scenario};

/// What the ego's sensor measures of one vehicle: its `name`, centre
/// `position = (x1, x2)` [m] and `speed` along x1 [m/s].
#[pyclass(name = "Observation", module = "deltalane._core", frozen)]
#[derive(Clone)]
pub struct PyObservation {
    pub(crate) inner: Observation,
}

#[pymethods]
impl PyObservation {
    #[new]
    fn new(
        name: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        speed: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        guard("Observation", || {
            let name: String = arg("name", name, "a vehicle name (str)")?;
            let position: [f64; 2] = arg("position", position, "a point [x1, x2] [m]")?;
            finite("position", &position)?;
            let speed = arg_f64("speed", speed)?;
            finite("speed", &[speed])?;
            Ok(Self {
                inner: Observation {
                    name,
                    position,
                    speed,
                },
            })
        })
    }
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    #[getter]
    fn position(&self) -> (f64, f64) {
        (self.inner.position[0], self.inner.position[1])
    }
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> Py<PyAny> {
        eq_or_not_implemented::<Self>(other, |o| o.inner == self.inner)
    }
    fn __repr__(&self) -> String {
        let [x1, x2] = self.inner.position;
        format!(
            "Observation(name={:?}, position=({x1}, {x2}), speed={})",
            self.inner.name, self.inner.speed
        )
    }
}

/// Argument `name`: a sequence of `Observation`s.
fn observations(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Observation>> {
    let list: Vec<Bound<'_, PyObservation>> =
        arg(name, obj, "a sequence of deltalane.Observation")?;
    Ok(list.iter().map(|o| o.get().inner.clone()).collect())
}

/// A finite `[a, b]` argument.
fn pair(name: &str, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 2]> {
    let p: [f64; 2] = arg(name, obj, what)?;
    finite(name, &p)?;
    Ok(p)
}

/// `Scenario.observe`: the noisy observations of `truth` at replan `index`
/// of sample `k` of `seed`.
pub(crate) fn observe(
    sc: &Scenario,
    seed: &Bound<'_, PyAny>,
    k: &Bound<'_, PyAny>,
    index: &Bound<'_, PyAny>,
    truth: &Bound<'_, PyAny>,
) -> PyResult<Vec<PyObservation>> {
    guard("observe", || {
        let seed: u64 = arg_int("seed", seed, 0..=u64::MAX)?;
        let k: u64 = arg_int("k", k, 0..=u64::MAX)?;
        let index: u64 = arg_int("index", index, 0..=u64::MAX)?;
        let truth = observations("truth", truth)?;
        Ok(sc
            .observe(seed, k, index, &truth)
            .into_iter()
            .map(|inner| PyObservation { inner })
            .collect())
    })
}

/// `Scenario.replanned`: the scenario the ego plans from at `t`.
pub(crate) fn replanned(
    sc: &Scenario,
    t: &Bound<'_, PyAny>,
    ego_position: &Bound<'_, PyAny>,
    ego_velocity: &Bound<'_, PyAny>,
    obs: &Bound<'_, PyAny>,
) -> PyResult<Scenario> {
    guard("replanned", || {
        let t = arg_f64("t", t)?;
        finite("t", &[t])?;
        let state = ReplanState {
            t,
            ego_position: pair("ego_position", ego_position, "a point [x1, x2] [m]")?,
            ego_velocity: pair("ego_velocity", ego_velocity, "a velocity [v1, v2] [m/s]")?,
            observations: observations("observations", obs)?,
        };
        sc.replanned(&state).map_err(scenario_err)
    })
}

/// A scenario's `[limits]` (each None when not set): speeds [m/s] and the
/// velocity change between consecutive pieces [m/s].
#[pyclass(name = "Limits", module = "deltalane._core", frozen)]
pub struct PyLimits {
    pub(crate) inner: Limits,
}

#[pymethods]
impl PyLimits {
    #[getter]
    fn speed_max(&self) -> Option<f64> {
        self.inner.speed_max
    }
    #[getter]
    fn x1_speed_min(&self) -> Option<f64> {
        self.inner.x1_speed_min
    }
    #[getter]
    fn x1_speed_max(&self) -> Option<f64> {
        self.inner.x1_speed_max
    }
    #[getter]
    fn lateral_speed_max(&self) -> Option<f64> {
        self.inner.lateral_speed_max
    }
    #[getter]
    fn velocity_change_max(&self) -> Option<f64> {
        self.inner.velocity_change_max
    }
}
