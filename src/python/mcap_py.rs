use std::path::PathBuf;

use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::args_py::{self, arg_f64, arg_int, opt};
use super::plan_py::PyPlan;
use super::scenario_py::PyScenario;
use super::sim_py::{footprint, PyEpisodeTrace, PyFootprint};
use super::{guard, scenario_err, DeltalaneError};
use crate::mcap_log::{
    EpisodeInfo, EpisodeMeta, EpisodeWriter, Event, Footprint, Level, McapLogError, RoadGeometry,
    RunLog,
};
use crate::planner::Plan;

/// The latest time origin accepted \[ns since the Unix epoch\] (the year
/// 2096): MCAP stamps count seconds in 32 bits.
const MAX_TIME_ORIGIN_NS: u64 = 4_000_000_000 * 1_000_000_000;

fn err(e: McapLogError) -> PyErr {
    DeltalaneError::new_err(e.to_string())
}

/// Argument `name` of `method` read as `expected`; an error names the file,
/// the method and the argument.
fn arg<'py, T: FromPyObjectOwned<'py>>(
    w: &EpisodeWriter,
    method: &str,
    name: &str,
    obj: &Bound<'py, PyAny>,
    expected: &str,
) -> PyResult<T> {
    args_py::arg(&named(w, method, name), obj, expected)
}

/// `file: method: argument`, the name of an argument in messages.
fn named(w: &EpisodeWriter, method: &str, name: &str) -> String {
    format!("{}: {method}: {name}", w.path().display())
}

/// A time argument [s]; the writer checks it is finite and ≥ 0.
fn time(w: &EpisodeWriter, method: &str, t: &Bound<'_, PyAny>) -> PyResult<f64> {
    arg(w, method, "t", t, "a time in seconds")
}

/// Argument `name`: `(name, value)` pairs from a dict (in its order) or a
/// sequence of pairs.
fn pairs<'py, T: FromPyObjectOwned<'py>>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Vec<(String, T)>> {
    let items = match obj.cast::<PyDict>() {
        Ok(d) => d.items().into_any(),
        Err(_) => obj.clone(),
    };
    args_py::arg(name, &items, "a dict or a list of (name, value) pairs")
}

/// Writes one episode to an MCAP file (see `deltalane.replay` and the
/// `mcap_log` module of the crate): standard Foxglove and ROS 2 schemas,
/// zstd chunks, one frame `"world"`, log times = `time_origin_ns` (ns since
/// the Unix epoch of simulation time 0; default 0) + simulation time.
/// Footprints are `(x, y, heading, length, width)`. Use it as a context
/// manager or call `finish()`; an unfinished writer is finished when
/// garbage-collected.
#[pyclass(name = "EpisodeWriter", module = "deltalane._core")]
pub struct PyEpisodeWriter {
    inner: EpisodeWriter,
}

#[pymethods]
impl PyEpisodeWriter {
    #[new]
    #[pyo3(signature = (
        path, *, scenario_name, scenario_hash, seed, sample, planner, delta, plan_status,
        certificate_summary_json = None, eta = None, time_origin_ns = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        path: &Bound<'_, PyAny>,
        scenario_name: &Bound<'_, PyAny>,
        scenario_hash: &Bound<'_, PyAny>,
        seed: &Bound<'_, PyAny>,
        sample: &Bound<'_, PyAny>,
        planner: &Bound<'_, PyAny>,
        delta: &Bound<'_, PyAny>,
        plan_status: &Bound<'_, PyAny>,
        certificate_summary_json: Option<&Bound<'_, PyAny>>,
        eta: Option<Bound<'_, PyAny>>,
        time_origin_ns: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard("EpisodeWriter", || {
            let path: PathBuf = args_py::arg("path", path, "a path (str or os.PathLike)")?;
            let text = |name: &str, obj: &Bound<'_, PyAny>| -> PyResult<String> {
                args_py::arg(&format!("EpisodeWriter: {name}"), obj, "a str")
            };
            let scenario_name = text("scenario_name", scenario_name)?;
            let scenario_hash = text("scenario_hash", scenario_hash)?;
            let seed = arg_int("EpisodeWriter: seed", seed, 0..=u64::MAX)?;
            let sample = arg_int("EpisodeWriter: sample", sample, 0..=u64::MAX)?;
            let planner = text("planner", planner)?;
            let delta = arg_f64("EpisodeWriter: delta", delta)?;
            let plan_status = text("plan_status", plan_status)?;
            let certificate_summary_json = opt(certificate_summary_json, |c| {
                text("certificate_summary_json", c)
            })?
            .unwrap_or_default();
            let eta = match eta {
                Some(e) => pairs::<f64>(&e, "EpisodeWriter: eta")?,
                None => Vec::new(),
            };
            let time_origin_ns = opt(time_origin_ns, |t| {
                arg_int("EpisodeWriter: time_origin_ns", t, 0..=MAX_TIME_ORIGIN_NS)
            })?
            .unwrap_or(0);
            let meta = EpisodeMeta {
                scenario_name,
                scenario_hash,
                seed,
                sample,
                planner,
                delta,
                plan_status,
                certificate_summary_json,
                eta,
                obstacle_delta: Vec::new(),
                time_origin_ns,
            };
            let inner = EpisodeWriter::create(&path, &meta).map_err(err)?;
            Ok(Self { inner })
        })
    }

    /// The file being written.
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path().to_path_buf()
    }

    /// Whether `finish()` has run.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.is_finished()
    }

    /// Lane boundaries of a straight road (`lanes` lanes centred at
    /// `y = lane_width·k`) drawn from `x_min` to `x_max`.
    fn log_road(
        &mut self,
        lanes: &Bound<'_, PyAny>,
        lane_width: &Bound<'_, PyAny>,
        x_min: &Bound<'_, PyAny>,
        x_max: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeWriter.log_road", || {
            const M: &str = "log_road";
            let w = &self.inner;
            let lanes = arg_int(&named(w, M, "lanes"), lanes, 0..=u32::MAX)?;
            let lane_width = arg(w, M, "lane_width", lane_width, "a width in metres")?;
            let x_min = arg(w, M, "x_min", x_min, "a position in metres")?;
            let x_max = arg(w, M, "x_max", x_max, "a position in metres")?;
            let road = RoadGeometry {
                lanes,
                lane_width,
                x_min,
                x_max,
            };
            self.inner.log_road(&road).map_err(err)
        })
    }

    /// The plan made at time `t`: `waypoints[i] = [x, y]` at `times[i]`.
    fn log_plan(
        &mut self,
        t: &Bound<'_, PyAny>,
        waypoints: &Bound<'_, PyAny>,
        times: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeWriter.log_plan", || {
            const M: &str = "log_plan";
            let w = &self.inner;
            let t = time(w, M, t)?;
            let waypoints: Vec<[f64; 2]> =
                arg(w, M, "waypoints", waypoints, "a sequence of [x, y] pairs")?;
            let times: Vec<f64> = arg(w, M, "times", times, "a sequence of times")?;
            self.inner.log_plan(t, &waypoints, &times).map_err(err)
        })
    }

    /// Expected obstacle paths: `{name: [[x, y], …]}` or `[(name, points), …]`.
    fn log_expected_paths(&mut self, paths: Bound<'_, PyAny>) -> PyResult<()> {
        guard("EpisodeWriter.log_expected_paths", || {
            let name = named(&self.inner, "log_expected_paths", "paths");
            let paths = pairs::<Vec<[f64; 2]>>(&paths, &name)?;
            self.inner.log_expected_paths(&paths).map_err(err)
        })
    }

    /// One step: `ego` and `vehicles = [(name, footprint), …]`, and per
    /// obstacle (in the order of `vehicles`) its risk bound and clearance.
    fn log_step(
        &mut self,
        t: &Bound<'_, PyAny>,
        ego: &Bound<'_, PyAny>,
        vehicles: &Bound<'_, PyAny>,
        risk_bounds: &Bound<'_, PyAny>,
        clearances: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeWriter.log_step", || {
            const M: &str = "log_step";
            let w = &self.inner;
            let t = time(w, M, t)?;
            let ego: PyFootprint = arg(
                w,
                M,
                "ego (x, y, heading, length, width)",
                ego,
                "a footprint of 5 numbers",
            )?;
            let vehicles: Vec<(String, PyFootprint)> = arg(
                w,
                M,
                "vehicles [(name, footprint), …]",
                vehicles,
                "a sequence of (name, footprint) pairs",
            )?;
            let risk_bounds: Vec<f64> =
                arg(w, M, "risk_bounds", risk_bounds, "a sequence of numbers")?;
            let clearances: Vec<f64> =
                arg(w, M, "clearances", clearances, "a sequence of numbers")?;
            let vehicles: Vec<(String, Footprint)> = vehicles
                .into_iter()
                .map(|(n, f)| (n, footprint(f)))
                .collect();
            self.inner
                .log_step(t, footprint(ego), &vehicles, &risk_bounds, &clearances)
                .map_err(err)
        })
    }

    /// Samples `[[x, y], …]` of the Δ-contour of `obstacle` at time `t`.
    fn log_contour(
        &mut self,
        t: &Bound<'_, PyAny>,
        obstacle: &Bound<'_, PyAny>,
        points: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeWriter.log_contour", || {
            const M: &str = "log_contour";
            let w = &self.inner;
            let t = time(w, M, t)?;
            let obstacle: String = arg(w, M, "obstacle", obstacle, "an obstacle name")?;
            let points: Vec<[f64; 2]> = arg(w, M, "points", points, "a sequence of [x, y] pairs")?;
            self.inner.log_contour(t, &obstacle, &points).map_err(err)
        })
    }

    /// An event: `level` is debug, info, warning, error or fatal.
    fn log_event(
        &mut self,
        t: &Bound<'_, PyAny>,
        level: &Bound<'_, PyAny>,
        text: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeWriter.log_event", || {
            const M: &str = "log_event";
            let w = &self.inner;
            let t = time(w, M, t)?;
            let level: String = arg(w, M, "level", level, "a level name")?;
            let text: String = arg(w, M, "text", text, "a str")?;
            let level: Level = level.parse().map_err(|e: String| {
                DeltalaneError::new_err(format!("{}: log_event: {e}", self.inner.path().display()))
            })?;
            self.inner.log_event(t, level, &text).map_err(err)
        })
    }

    /// Writes the summary and index and closes the file (idempotent).
    fn finish(&mut self) -> PyResult<()> {
        guard("EpisodeWriter.finish", || self.inner.finish().map_err(err))
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.finish()?;
        Ok(false)
    }

    fn __repr__(&self) -> String {
        let state = if self.inner.is_finished() {
            "finished"
        } else {
            "open"
        };
        format!(
            "EpisodeWriter({:?}, {state})",
            self.inner.path().display().to_string()
        )
    }
}

/// The episode logs of one run: a scenario played at Δ = `delta`, its road
/// drawn over `road_x = (x_min, x_max)` [m]. Each vehicle obstacle's contour
/// is drawn at its own Δ_j, the one the planner enforced (the scenario's
/// allocation of `delta`, and an obstacle's own `delta`). Built once per
/// worker: the expected paths and contours, which depend on the
/// distribution only, are computed once and reused by every episode.
/// `time_origin_ns` (ns since the Unix epoch, default 0) is the log time of
/// simulation time 0: a campaign passes its run's start. With `run_file=True`
/// the episodes' files leave out the road, the expected paths and the
/// contours, which `write_run` writes once for the run.
#[pyclass(name = "EpisodeLog", module = "deltalane._core")]
pub struct PyEpisodeLog {
    inner: RunLog,
}

#[pymethods]
impl PyEpisodeLog {
    #[new]
    #[pyo3(signature = (scenario, delta, road_x, *, time_origin_ns = None, run_file = None, deltas = None))]
    fn new(
        scenario: &Bound<'_, PyAny>,
        delta: &Bound<'_, PyAny>,
        road_x: &Bound<'_, PyAny>,
        time_origin_ns: Option<&Bound<'_, PyAny>>,
        run_file: Option<&Bound<'_, PyAny>>,
        deltas: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard("EpisodeLog", || {
            let scenario = PyScenario::arg("EpisodeLog: scenario", scenario)?;
            let sc = scenario.get();
            let delta = arg_f64("EpisodeLog: delta", delta)?;
            let road_x: (f64, f64) =
                args_py::arg("EpisodeLog: road_x", road_x, "an (x_min, x_max) pair")?;
            let origin = opt(time_origin_ns, |t| {
                arg_int("EpisodeLog: time_origin_ns", t, 0..=MAX_TIME_ORIGIN_NS)
            })?
            .unwrap_or(0);
            let run_file: bool = opt(run_file, |r| {
                args_py::arg("EpisodeLog: run_file", r, "True or False")
            })?
            .unwrap_or(false);
            let at = super::plan_py::with_chosen_deltas(&sc.inner, delta, deltas)?;
            let inner = RunLog::new(&at, delta, road_x)
                .map_err(scenario_err)?
                .with_time_origin(origin)
                .with_run_file(run_file);
            Ok(Self { inner })
        })
    }

    /// The run's Δ.
    #[getter]
    fn delta(&self) -> f64 {
        self.inner.delta()
    }

    /// Each vehicle obstacle's Δ_j, by name, in scenario order.
    #[getter]
    fn vehicle_deltas(&self) -> Vec<(String, f64)> {
        self.inner.vehicle_deltas()
    }

    /// Writes the whole log of one episode to `path`: the road, `plan` (a
    /// `deltalane.Plan` or None), the expected paths, `events` (`(t, level,
    /// text)` that the trace does not know: the plan's result, a fallback, a
    /// simulator collision), every step of `trace` (an `EpisodeTrace`) with
    /// its footprints, risk bounds, clearances and contours, and the events
    /// the trace records. The file is complete when this returns.
    /// `replans`: the plans the ego followed after replanning (a sequence of
    /// `Plan`, in time order), each published again on the plan topic at its
    /// first knot time.
    #[pyo3(signature = (path, *, trace, plan, seed, sample, planner, plan_status, eta, events, replans = None))]
    #[allow(clippy::too_many_arguments)]
    fn write_episode(
        &mut self,
        path: &Bound<'_, PyAny>,
        trace: &Bound<'_, PyAny>,
        plan: Option<&Bound<'_, PyAny>>,
        seed: &Bound<'_, PyAny>,
        sample: &Bound<'_, PyAny>,
        planner: &Bound<'_, PyAny>,
        plan_status: &Bound<'_, PyAny>,
        eta: &Bound<'_, PyAny>,
        events: &Bound<'_, PyAny>,
        replans: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        guard("EpisodeLog.write_episode", || {
            let at = |name: &str| format!("EpisodeLog.write_episode: {name}");
            let path: PathBuf = args_py::arg(&at("path"), path, "a path (str or os.PathLike)")?;
            let trace: Bound<'_, PyEpisodeTrace> =
                args_py::arg(&at("trace"), trace, "a deltalane.EpisodeTrace")?;
            let plan: Option<Bound<'_, PyPlan>> = opt(plan.filter(|p| !p.is_none()), |p| {
                args_py::arg(&at("plan"), p, "a deltalane.Plan or None")
            })?;
            let seed = arg_int(&at("seed"), seed, 0..=u64::MAX)?;
            let sample = arg_int(&at("sample"), sample, 0..=u64::MAX)?;
            let planner: String = args_py::arg(&at("planner"), planner, "a str")?;
            let plan_status: String = args_py::arg(&at("plan_status"), plan_status, "a str")?;
            let eta = pairs::<f64>(eta, &at("eta"))?;
            let events: Vec<(f64, String, String)> = args_py::arg(
                &at("events"),
                events,
                "a sequence of (t, level, text) triples",
            )?;
            let events = events
                .into_iter()
                .map(|(t, level, text)| {
                    let level: Level = level.parse().map_err(|e: String| {
                        DeltalaneError::new_err(format!("{}: {e}", at("events")))
                    })?;
                    Ok(Event { t, level, text })
                })
                .collect::<PyResult<Vec<Event>>>()?;
            let episode = EpisodeInfo {
                seed,
                sample,
                planner: &planner,
                plan_status: &plan_status,
                eta,
            };
            let replans: Vec<Bound<'_, PyPlan>> = opt(replans, |r| {
                args_py::arg(&at("replans"), r, "a sequence of deltalane.Plan")
            })?
            .unwrap_or_default();
            let replans: Vec<Plan> = replans.iter().map(|p| p.get().inner.clone()).collect();
            if replans.windows(2).any(|w| w[1].times[0] < w[0].times[0]) {
                return Err(DeltalaneError::new_err(format!(
                    "{}: expected the plans in time order",
                    at("replans")
                )));
            }
            let trace = trace.borrow();
            let plan = plan.as_ref().map(|p| &p.get().inner);
            self.inner
                .write_replanned(&path, &episode, plan, &replans, &trace.inner, &events)
                .map_err(err)
        })
    }

    /// Writes the run-level file to `path` (replacing it): the road, the
    /// expected paths and each vehicle obstacle's Δ_j-contour at every step
    /// time of `trace` (an `EpisodeTrace` of the run), after a
    /// `/episode/meta` with the run's `seed` and the plan status `"run"`.
    #[pyo3(signature = (path, *, seed, trace))]
    fn write_run(
        &mut self,
        path: &Bound<'_, PyAny>,
        seed: &Bound<'_, PyAny>,
        trace: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeLog.write_run", || {
            let at = |name: &str| format!("EpisodeLog.write_run: {name}");
            let path: PathBuf = args_py::arg(&at("path"), path, "a path (str or os.PathLike)")?;
            let seed = arg_int(&at("seed"), seed, 0..=u64::MAX)?;
            let trace: Bound<'_, PyEpisodeTrace> =
                args_py::arg(&at("trace"), trace, "a deltalane.EpisodeTrace")?;
            let trace = trace.borrow();
            self.inner
                .write_run(&path, seed, trace.inner.times())
                .map_err(err)
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "EpisodeLog(delta={}, vehicles={})",
            self.inner.delta(),
            self.inner.vehicle_deltas().len()
        )
    }
}
