//! `deltalane.Trajectory`: a piecewise-linear trajectory (seed eq. (6)) made
//! from Python, checked by `Trajectory::check`; what an open-loop planner
//! plugin returns and `deltalane.certify` certifies.

use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::args_py::{arg, arg_f64};
use super::plan_py::{eq_or_not_implemented, PyPlan};
use super::{guard, DeltalaneError};
use crate::trajectory::Trajectory;

/// Knot times t_0 < … < t_s [s] and waypoints `[x1, x2]` [m], one per time:
/// the trajectory through them, linear between knots.
#[pyclass(name = "Trajectory", module = "deltalane._core", frozen)]
pub struct PyTrajectory {
    pub(crate) inner: Trajectory,
}

impl PyTrajectory {
    /// Argument `name` as a trajectory: a `Trajectory`, or a `Plan`'s.
    pub(crate) fn arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Trajectory> {
        if let Ok(p) = obj.cast::<PyPlan>() {
            return Ok(p.get().inner.trajectory());
        }
        let t: Bound<'_, PyTrajectory> =
            arg(name, obj, "a deltalane.Trajectory or a deltalane.Plan")?;
        Ok(t.get().inner.clone())
    }
}

#[pymethods]
impl PyTrajectory {
    #[new]
    fn new(times: &Bound<'_, PyAny>, waypoints: &Bound<'_, PyAny>) -> PyResult<Self> {
        guard("Trajectory", || {
            let times: Vec<f64> = arg("times", times, "a sequence of knot times [s]")?;
            let waypoints: Vec<[f64; 2]> =
                arg("waypoints", waypoints, "a sequence of [x1, x2] pairs [m]")?;
            let inner = Trajectory { times, waypoints };
            inner
                .check()
                .map_err(|e| DeltalaneError::new_err(e.to_string()))?;
            Ok(PyTrajectory { inner })
        })
    }
    /// The knot times t_0 … t_s [s].
    #[getter]
    fn times(&self) -> Vec<f64> {
        self.inner.times.clone()
    }
    /// The knot times (the same as `times`, as a `Plan` names them).
    #[getter]
    fn knot_times(&self) -> Vec<f64> {
        self.inner.times.clone()
    }
    /// The s + 1 waypoints `[x1, x2]` [m].
    #[getter]
    fn waypoints(&self) -> Vec<[f64; 2]> {
        self.inner.waypoints.clone()
    }
    /// Path length [m].
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }
    /// Position `[x1, x2]` [m] at time `t` [s] (clamped to the knots' span).
    fn position(&self, t: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
        Ok(self.inner.position(arg_f64("t", t)?))
    }
    /// The velocity `(v1, v2)` [m/s] of the piece driven at `t` [s] (see `piece`).
    fn velocity(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let [v1, v2] = self.inner.velocity_at(arg_f64("t", t)?);
        Ok((v1, v2))
    }
    /// The piece driven at `t` [s]: the last one starting at or before `t`.
    fn piece(&self, t: &Bound<'_, PyAny>) -> PyResult<usize> {
        Ok(self.inner.piece_at(arg_f64("t", t)?))
    }
    /// Pickled as its times and waypoints (Python floats: exact).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let t = &slf.get().inner;
        let args = PyTuple::new(
            py,
            [
                t.times.clone().into_pyobject(py)?.into_any(),
                t.waypoints.clone().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((slf.get_type().into_any(), args))
    }
    /// Equal when the times and waypoints are, bit for bit.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> Py<PyAny> {
        eq_or_not_implemented(other, |o: &PyTrajectory| {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let flat = |w: &[[f64; 2]]| w.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            bits(&self.inner.times) == bits(&o.inner.times)
                && flat(&self.inner.waypoints) == flat(&o.inner.waypoints)
        })
    }
    fn __len__(&self) -> usize {
        self.inner.times.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "Trajectory({} knots from t = {} to {}, length={:.4})",
            self.inner.times.len(),
            self.inner.times[0],
            self.inner.times[self.inner.times.len() - 1],
            self.inner.length()
        )
    }
}
