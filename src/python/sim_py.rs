use numpy::ndarray::{self, Array2, Array3};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::args_py::{arg, arg_f64, arg_int, finite};
use super::scenario_py::PyScenario;
use super::{guard, DeltalaneError, ARGUMENT_INDEX_ERROR};
use crate::scenario::Road;
use crate::sim::{contact, BodyState, Footprint, StepProbe, Trace, VehicleStep};

/// A footprint from Python: `(x, y, heading, length, width)`.
pub(crate) type PyFootprint = [f64; 5];

/// Argument `name` as a footprint `(x, y, heading, length, width)` of
/// finite numbers.
pub(crate) fn footprint_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Footprint> {
    let f: PyFootprint = arg(name, obj, "a footprint (x, y, heading, length, width)")?;
    finite(name, &f)?;
    Ok(footprint(f))
}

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
pub fn footprint_contact(a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>) -> PyResult<(bool, f64)> {
    guard("footprint_contact", || {
        let c = contact(&footprint_arg("a", a)?, &footprint_arg("b", b)?);
        Ok((c.overlap, c.clearance))
    })
}

/// A body's state from Python: `(x, y, heading, speed, crashed)`.
type PyBody = (f64, f64, f64, f64, bool);

/// Argument `name` as a body state `(x, y, heading, speed, crashed)` of
/// finite numbers.
fn body(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<BodyState> {
    let (x, y, heading, speed, crashed): PyBody =
        arg(name, obj, "a state (x, y, heading, speed, crashed)")?;
    finite(name, &[x, y, heading, speed])?;
    Ok(BodyState {
        x,
        y,
        heading,
        speed,
        crashed,
    })
}

/// Argument `name` as a sequence of finite `(length, width)` sizes.
fn sizes(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 2]>> {
    let sizes: Vec<[f64; 2]> = arg(name, obj, "a sequence of (length, width) pairs")?;
    finite(name, sizes.iter().flatten())?;
    Ok(sizes)
}

fn trace_err(e: impl std::fmt::Display) -> PyErr {
    DeltalaneError::new_err(format!("EpisodeTrace: {e}"))
}

/// One episode's steps, measured and kept in columns (`sim::Trace`): built
/// per episode from a scenario, the sampled η (values in the order of
/// `Scenario.params()`), the ego's `(length, width)` and each surrounding
/// vehicle's, in scenario order.
#[pyclass(name = "EpisodeTrace", module = "deltalane._core")]
pub struct PyEpisodeTrace {
    pub(crate) inner: Trace,
    obstacles: Vec<String>,
    vehicles: Vec<String>,
    /// The scenario's road and goal lane, for the motion summary.
    road: Option<Road>,
    goal_lane: Option<usize>,
}

impl PyEpisodeTrace {
    /// The step argument `k` (negative: from the end) as an index.
    fn step(&self, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
        let k: i64 = arg_int("k", obj, i64::MIN..=i64::MAX)?;
        let n = self.inner.len() as i64;
        let i = if k < 0 { k + n } else { k };
        if (0..n).contains(&i) {
            Ok(i as usize)
        } else {
            Err(ARGUMENT_INDEX_ERROR.err(
                obj.py(),
                format!("EpisodeTrace: step {k} out of range for {n} steps"),
            ))
        }
    }

    fn vehicle_row<'py>(
        &self,
        py: Python<'py>,
        k: usize,
        i: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let VehicleStep {
            state: s,
            contact,
            model_inside,
        } = self.inner.vehicles(k)[i];
        let [length, width] = self.inner.sizes()[i];
        let d = PyDict::new(py);
        d.set_item("name", &self.vehicles[i])?;
        d.set_item("x", s.x)?;
        d.set_item("y", s.y)?;
        d.set_item("heading", s.heading)?;
        d.set_item("speed", s.speed)?;
        d.set_item("length", length)?;
        d.set_item("width", width)?;
        d.set_item("crashed", s.crashed)?;
        d.set_item("overlap", contact.overlap)?;
        d.set_item("clearance", contact.clearance)?;
        d.set_item("model_inside", model_inside)?;
        Ok(d)
    }

    /// The vehicles overlapped outside their model set at step `k`.
    fn violated(&self, k: usize) -> impl Iterator<Item = &str> {
        self.inner
            .vehicles(k)
            .iter()
            .zip(&self.vehicles)
            .filter(|(v, _)| v.violation())
            .map(|(_, name)| name.as_str())
    }

    fn row_at<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyDict>> {
        let e = self.inner.ego(k);
        let [length, width] = self.inner.ego_size();
        let ego = PyDict::new(py);
        ego.set_item("x", e.state.x)?;
        ego.set_item("y", e.state.y)?;
        ego.set_item("heading", e.state.heading)?;
        ego.set_item("speed", e.state.speed)?;
        ego.set_item("length", length)?;
        ego.set_item("width", width)?;
        ego.set_item("crashed", e.state.crashed)?;
        ego.set_item("reference", e.reference.to_vec())?;
        ego.set_item("tracking_error", e.tracking_error)?;
        let vehicles = PyList::empty(py);
        for i in 0..self.inner.vehicle_count() {
            vehicles.append(self.vehicle_row(py, k, i)?)?;
        }
        let inside: Vec<&str> = self
            .inner
            .inside(k)
            .iter()
            .map(|&j| self.obstacles[j].as_str())
            .collect();
        let violations: Vec<&str> = self.violated(k).collect();
        let row = PyDict::new(py);
        row.set_item("t", self.inner.times()[k])?;
        row.set_item("ego", ego)?;
        row.set_item("vehicles", vehicles)?;
        row.set_item("inside", inside)?;
        row.set_item("violations", violations)?;
        Ok(row)
    }
}

#[pymethods]
impl PyEpisodeTrace {
    #[new]
    fn new(
        scenario: &Bound<'_, PyAny>,
        eta: &Bound<'_, PyAny>,
        ego_size: &Bound<'_, PyAny>,
        sizes: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        guard("EpisodeTrace", || {
            let scenario = PyScenario::arg("scenario", scenario)?;
            let scenario = scenario.get();
            let eta = scenario.eta_arg(eta)?;
            let ego_size: [f64; 2] = arg("ego_size", ego_size, "a (length, width) pair")?;
            finite("ego_size", &ego_size)?;
            let sizes = self::sizes("sizes", sizes)?;
            let sc = &scenario.inner;
            let probe = StepProbe::new(sc, &eta).map_err(trace_err)?;
            let obstacles: Vec<String> = sc.obstacles.iter().map(|o| o.name.clone()).collect();
            let vehicles = (0..probe.vehicles())
                .map(|i| obstacles[probe.vehicle_obstacle(i)].clone())
                .collect();
            let inner = Trace::new(probe, ego_size, sizes).map_err(trace_err)?;
            Ok(Self {
                inner,
                obstacles,
                vehicles,
                road: sc.road.clone(),
                goal_lane: sc.goal_lane(),
            })
        })
    }

    /// Measures and appends the step at time `t` [s]: the ego's and each
    /// surrounding vehicle's `(x, y, heading, speed, crashed)` (scenario
    /// order) and the ego's reference position `(x, y)` [m].
    fn record(
        &mut self,
        t: &Bound<'_, PyAny>,
        ego: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        vehicles: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeTrace.record", || {
            let t = arg_f64("t", t)?;
            let ego = body("ego", ego)?;
            let reference: [f64; 2] = arg("reference", reference, "a point (x, y)")?;
            finite("reference", &reference)?;
            let vehicles: Vec<Bound<'_, PyAny>> =
                arg("vehicles", vehicles, "a sequence of vehicle states")?;
            let states = vehicles
                .iter()
                .enumerate()
                .map(|(i, v)| body(&format!("vehicles[{i}]"), v))
                .collect::<PyResult<Vec<BodyState>>>()?;
            self.inner
                .record(t, ego, reference, &states)
                .map_err(trace_err)
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The surrounding vehicles' names, in scenario order.
    #[getter]
    fn vehicle_names(&self) -> Vec<String> {
        self.vehicles.clone()
    }

    /// Step `k` (negative: from the end) as a dict: `t`, `ego` {x, y,
    /// heading, speed, length, width, crashed, reference, tracking_error},
    /// `vehicles` [{name, x, y, heading, speed, length, width, crashed,
    /// overlap, clearance, model_inside}], `inside` (names of the obstacles
    /// whose model set contains the ego's centre) and `violations` (vehicles
    /// overlapped outside their model set).
    fn row<'py>(&self, py: Python<'py>, k: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        guard("EpisodeTrace.row", || self.row_at(py, self.step(k)?))
    }

    /// Every step as `row` gives it.
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        guard("EpisodeTrace.rows", || {
            let out = PyList::empty(py);
            for k in 0..self.inner.len() {
                out.append(self.row_at(py, k)?)?;
            }
            Ok(out)
        })
    }

    /// The episode's outcome: `min_clearance` ({vehicle: [m] or None for no
    /// step}), `overlap_steps`, `first_overlap_time` [s], `overlap_instants`
    /// ({vehicle: the steps with a footprint overlap of it}), `model_steps`,
    /// `model_vehicle` (the first obstacle whose model set contained the
    /// ego's centre), `first_model_time` [s], `violations` (vehicle-steps
    /// with overlap outside the model set), `max_tracking_error` [m]; and the
    /// ego's motion (`sim::MotionSummary`): `min_ttc` [s], `min_ttc_vehicle`,
    /// `min_ttc_time` [s], `max_lateral_acceleration` [m/s²],
    /// `max_lateral_jerk` [m/s³], `goal_lane_time` [s], `off_road_steps`,
    /// `first_off_road_time` [s] (None where there is nothing to report).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard("EpisodeTrace.summary", || {
            let s = self.inner.summary();
            let clearance = PyDict::new(py);
            for (name, c) in self.vehicles.iter().zip(&s.min_clearance) {
                clearance.set_item(name, c.is_finite().then_some(*c))?;
            }
            let d = PyDict::new(py);
            d.set_item("min_clearance", clearance)?;
            d.set_item("overlap_steps", s.overlap_steps)?;
            d.set_item("first_overlap_time", s.first_overlap_time)?;
            let instants = PyDict::new(py);
            for (name, steps) in self.vehicles.iter().zip(&s.overlap_instants) {
                instants.set_item(name, steps)?;
            }
            d.set_item("overlap_instants", instants)?;
            d.set_item("model_steps", s.model_steps)?;
            d.set_item(
                "model_vehicle",
                s.model_obstacle.map(|j| self.obstacles[j].as_str()),
            )?;
            d.set_item("first_model_time", s.first_model_time)?;
            d.set_item("violations", s.violations)?;
            d.set_item(
                "max_tracking_error",
                s.max_tracking_error
                    .is_finite()
                    .then_some(s.max_tracking_error),
            )?;
            let m = self.inner.motion(self.road.as_ref(), self.goal_lane);
            d.set_item("min_ttc", m.min_ttc.map(|(ttc, _, _)| ttc))?;
            d.set_item(
                "min_ttc_vehicle",
                m.min_ttc.map(|(_, i, _)| self.vehicles[i].as_str()),
            )?;
            d.set_item("min_ttc_time", m.min_ttc.map(|(_, _, t)| t))?;
            d.set_item("max_lateral_acceleration", m.max_lateral_acceleration)?;
            d.set_item("max_lateral_jerk", m.max_lateral_jerk)?;
            d.set_item("goal_lane_time", m.goal_lane_time)?;
            d.set_item("off_road_steps", m.off_road_steps)?;
            d.set_item("first_off_road_time", m.first_off_road_time)?;
            Ok(d)
        })
    }

    /// Every containment violation as `(t [s], vehicle)`, in time order.
    fn violations(&self) -> Vec<(f64, String)> {
        (0..self.inner.len())
            .flat_map(|k| {
                let t = self.inner.times()[k];
                self.violated(k).map(move |name| (t, name.to_string()))
            })
            .collect()
    }

    /// The columns a log needs, as numpy float64 arrays: `t` (n), `ego`
    /// (n × 5 footprints `x, y, heading, length, width`), `vehicles`
    /// (n × m × 5) and `clearances` (n × m) [m].
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard("EpisodeTrace.columns", || {
            let tr = &self.inner;
            let (n, m) = (tr.len(), tr.vehicle_count());
            let fp = |f: Footprint| [f.x, f.y, f.heading, f.length, f.width];
            let ego: Vec<f64> = (0..n).flat_map(|k| fp(tr.ego_footprint(k))).collect();
            let vehicles: Vec<f64> = (0..n)
                .flat_map(|k| (0..m).flat_map(move |i| fp(tr.vehicle_footprint(k, i))))
                .collect();
            let clearances: Vec<f64> = (0..n)
                .flat_map(|k| tr.vehicles(k).iter().map(|v| v.contact.clearance))
                .collect();
            let shaped = |e: ndarray::ShapeError| trace_err(format!("columns: {e}"));
            let d = PyDict::new(py);
            d.set_item("t", PyArray1::from_slice(py, tr.times()))?;
            let ego = Array2::from_shape_vec((n, 5), ego).map_err(shaped)?;
            d.set_item("ego", ego.into_pyarray(py))?;
            let vehicles = Array3::from_shape_vec((n, m, 5), vehicles).map_err(shaped)?;
            d.set_item("vehicles", vehicles.into_pyarray(py))?;
            let clearances = Array2::from_shape_vec((n, m), clearances).map_err(shaped)?;
            d.set_item("clearances", clearances.into_pyarray(py))?;
            Ok(d)
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "EpisodeTrace({} steps, {} vehicles)",
            self.inner.len(),
            self.inner.vehicle_count()
        )
    }
}
