use std::path::PathBuf;

use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::{guard, DeltalaneError};
use crate::mcap_log::{EpisodeMeta, EpisodeWriter, Footprint, Level, McapLogError, RoadGeometry};

/// A footprint from Python: `(x, y, heading, length, width)`.
type PyFootprint = [f64; 5];

fn footprint(f: PyFootprint) -> Footprint {
    Footprint {
        x: f[0],
        y: f[1],
        heading: f[2],
        length: f[3],
        width: f[4],
    }
}

fn err(e: McapLogError) -> PyErr {
    DeltalaneError::new_err(e.to_string())
}

/// Extracts an argument, turning a conversion failure into a `DeltalaneError`
/// that names the file, the method and the argument.
fn arg<'py, T: FromPyObjectOwned<'py>>(
    w: &EpisodeWriter,
    method: &str,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<T> {
    obj.extract::<T>().map_err(|e| {
        let e: PyErr = e.into();
        DeltalaneError::new_err(format!("{}: {method}: {name}: {e}", w.path().display()))
    })
}

/// `(name, value)` pairs from a dict (in its order) or a sequence of pairs.
fn pairs<'py, T: FromPyObjectOwned<'py>>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<Vec<(String, T)>> {
    let items = match obj.cast::<PyDict>() {
        Ok(d) => d.items().into_any(),
        Err(_) => obj.clone(),
    };
    items.extract().map_err(|e| {
        DeltalaneError::new_err(format!(
            "{what}: expected a dict or a list of (name, value) pairs: {e}"
        ))
    })
}

/// Writes one episode to an MCAP file (see `deltalane.replay` and the
/// `mcap_log` module of the crate): standard Foxglove and ROS 2 schemas,
/// zstd chunks, one frame `"world"`, log times = simulation seconds.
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
        certificate_summary_json = String::new(), eta = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        path: PathBuf,
        scenario_name: String,
        scenario_hash: String,
        seed: u64,
        sample: u64,
        planner: String,
        delta: f64,
        plan_status: String,
        certificate_summary_json: String,
        eta: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard("EpisodeWriter", || {
            let eta = match eta {
                Some(e) => pairs::<f64>(&e, "EpisodeWriter: eta")?,
                None => Vec::new(),
            };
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
    fn log_road(&mut self, lanes: u32, lane_width: f64, x_min: f64, x_max: f64) -> PyResult<()> {
        guard("EpisodeWriter.log_road", || {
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
        t: f64,
        waypoints: Bound<'_, PyAny>,
        times: Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeWriter.log_plan", || {
            let waypoints: Vec<[f64; 2]> = arg(&self.inner, "log_plan", "waypoints", &waypoints)?;
            let times: Vec<f64> = arg(&self.inner, "log_plan", "times", &times)?;
            self.inner.log_plan(t, &waypoints, &times).map_err(err)
        })
    }

    /// Expected obstacle paths: `{name: [[x, y], …]}` or `[(name, points), …]`.
    fn log_expected_paths(&mut self, paths: Bound<'_, PyAny>) -> PyResult<()> {
        guard("EpisodeWriter.log_expected_paths", || {
            let what = format!("{}: log_expected_paths", self.inner.path().display());
            let paths = pairs::<Vec<[f64; 2]>>(&paths, &what)?;
            self.inner.log_expected_paths(&paths).map_err(err)
        })
    }

    /// One step: `ego` and `vehicles = [(name, footprint), …]`, and per
    /// obstacle (in the order of `vehicles`) its risk bound and clearance.
    fn log_step(
        &mut self,
        t: f64,
        ego: Bound<'_, PyAny>,
        vehicles: Bound<'_, PyAny>,
        risk_bounds: Bound<'_, PyAny>,
        clearances: Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard("EpisodeWriter.log_step", || {
            const M: &str = "log_step";
            let w = &self.inner;
            let ego: PyFootprint = arg(w, M, "ego (x, y, heading, length, width)", &ego)?;
            let vehicles: Vec<(String, PyFootprint)> =
                arg(w, M, "vehicles [(name, footprint), …]", &vehicles)?;
            let risk_bounds: Vec<f64> = arg(w, M, "risk_bounds", &risk_bounds)?;
            let clearances: Vec<f64> = arg(w, M, "clearances", &clearances)?;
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
    fn log_contour(&mut self, t: f64, obstacle: &str, points: Bound<'_, PyAny>) -> PyResult<()> {
        guard("EpisodeWriter.log_contour", || {
            let points: Vec<[f64; 2]> = arg(&self.inner, "log_contour", "points", &points)?;
            self.inner.log_contour(t, obstacle, &points).map_err(err)
        })
    }

    /// An event: `level` is debug, info, warning, error or fatal.
    fn log_event(&mut self, t: f64, level: &str, text: &str) -> PyResult<()> {
        guard("EpisodeWriter.log_event", || {
            let level: Level = level.parse().map_err(|e: String| {
                DeltalaneError::new_err(format!("{}: log_event: {e}", self.inner.path().display()))
            })?;
            self.inner.log_event(t, level, text).map_err(err)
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
