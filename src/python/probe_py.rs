use pyo3::prelude::*;

use super::scenario_py::PyScenario;
use super::{guard, DeltalaneError};
use crate::sim::{contact, Footprint, StepProbe};

/// A footprint from Python: `(x, y, heading, length, width)`.
pub(crate) type PyFootprint = [f64; 5];

pub(crate) fn footprint(f: PyFootprint) -> Footprint {
    Footprint {
        x: f[0],
        y: f[1],
        heading: f[2],
        length: f[3],
        width: f[4],
    }
}

/// `(overlap, clearance [m])` of two footprints `(x, y, heading, length,
/// width)`: separating axes (touching counts as overlap), and the minimum
/// distance between them, 0 when they overlap.
#[pyfunction]
pub fn footprint_contact(a: PyFootprint, b: PyFootprint) -> PyResult<(bool, f64)> {
    guard("footprint_contact", || {
        let c = contact(&footprint(a), &footprint(b));
        Ok((c.overlap, c.clearance))
    })
}

/// `(overlap, clearance, model_inside, inside)` of one step (see `measure`).
type PyMeasurement = (Vec<bool>, Vec<f64>, Vec<bool>, Vec<usize>);

/// The per-step measurements of one sampled episode: built from a scenario
/// and the sampled η (values in the order of `Scenario.params()`).
#[pyclass(name = "StepProbe", module = "deltalane._core")]
pub struct PyStepProbe {
    inner: StepProbe,
}

#[pymethods]
impl PyStepProbe {
    #[new]
    fn new(scenario: &PyScenario, eta: Vec<f64>) -> PyResult<Self> {
        guard("StepProbe", || {
            let inner = StepProbe::new(&scenario.inner, &eta)
                .map_err(|e| DeltalaneError::new_err(format!("StepProbe: {e}")))?;
            Ok(Self { inner })
        })
    }

    /// The number of surrounding vehicles `measure` expects.
    #[getter]
    fn vehicles(&self) -> usize {
        self.inner.vehicles()
    }

    /// At time `t` [s], for the ego's and the vehicles' footprints (vehicles
    /// in scenario order): `(overlap, clearance, model_inside, inside)` —
    /// per vehicle, footprint overlap, clearance [m] and whether the ego's
    /// centre is in its model set; and the indices of all obstacles whose
    /// model set contains the ego's centre.
    fn measure(
        &self,
        t: f64,
        ego: PyFootprint,
        vehicles: Vec<PyFootprint>,
    ) -> PyResult<PyMeasurement> {
        guard("StepProbe.measure", || {
            let vehicles: Vec<Footprint> = vehicles.into_iter().map(footprint).collect();
            let m = self
                .inner
                .measure(t, &footprint(ego), &vehicles)
                .map_err(|e| DeltalaneError::new_err(format!("StepProbe.measure: {e}")))?;
            Ok((
                m.contacts.iter().map(|c| c.overlap).collect(),
                m.contacts.iter().map(|c| c.clearance).collect(),
                m.model_inside,
                m.inside,
            ))
        })
    }
}
