use numpy::{Ix1, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::args_py::{arg, arg_array, arg_delta, arg_f64, arg_f64_where, arg_int, finite, opt};
use super::{guard, scenario_err, DeltalaneError};
use crate::contour::RiskContour;
use crate::obstacle::ObstacleSource;
use crate::obstacle::VehicleModel;
use crate::scenario::{Goal, Road, Scenario};

/// The range of `rays` of `contour_points`.
const MIN_RAYS: usize = 3;
const MAX_RAYS: usize = 4096;

/// Two float arrays returned together.
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A validated scenario with its compiled obstacles and risk contours
/// (built once, by the scenario, on first use).
#[pyclass(name = "Scenario", module = "deltalane._core", frozen)]
pub struct PyScenario {
    pub(crate) inner: Scenario,
}

impl PyScenario {
    pub(crate) fn new(inner: Scenario) -> Self {
        Self { inner }
    }

    /// Argument `name` as a scenario.
    pub(crate) fn arg<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, Self>> {
        arg(name, obj, "a deltalane.Scenario")
    }

    /// The `obstacle` argument: an index below the number of obstacles.
    fn obstacle_arg(&self, obstacle: &Bound<'_, PyAny>) -> PyResult<usize> {
        let n = self.inner.obstacles.len();
        if n == 0 {
            return Err(DeltalaneError::new_err(
                "obstacle: the scenario has no obstacles",
            ));
        }
        arg_int("obstacle", obstacle, 0..=n - 1)
    }

    /// The `eta` argument: one finite value per parameter, in the order of
    /// `params()`.
    pub(crate) fn eta_arg(&self, eta: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let eta: Vec<f64> = arg("eta", eta, "a sequence of parameter values")?;
        let expected = self.inner.params.len();
        if eta.len() != expected {
            let e = crate::montecarlo::MonteCarloError::EtaLength {
                expected,
                found: eta.len(),
            };
            return Err(DeltalaneError::new_err(e.to_string()));
        }
        finite("eta", &eta)?;
        Ok(eta)
    }

    /// The centre contours are drawn from (see `expected_centre`).
    fn centre(&self, j: usize, t: f64) -> [f64; 2] {
        match self.inner.obstacles[j].vehicle() {
            Some(v) => v.expected_centre(t),
            None => self.inner.contours()[j].centre(t),
        }
    }

    fn contour(
        &self,
        obstacle: &Bound<'_, PyAny>,
        delta: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<RiskContour> {
        let (c, d) = self.stored_contour(obstacle, delta)?;
        Ok(if d == c.delta {
            c.clone()
        } else {
            c.at_delta(d)
        })
    }

    /// The stored contour of obstacle `obstacle` (an argument) and the Δ
    /// to use: `delta` if given (an argument in (0, 1)), else the
    /// obstacle's own.
    fn stored_contour(
        &self,
        obstacle: &Bound<'_, PyAny>,
        delta: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(&RiskContour, f64)> {
        let c = &self.inner.contours()[self.obstacle_arg(obstacle)?];
        let delta = opt(delta, |d| arg_delta("delta", d))?;
        Ok((c, delta.unwrap_or(c.delta)))
    }
}

/// Loads and validates a scenario file.
#[pyfunction]
pub fn load_scenario(path: &Bound<'_, PyAny>) -> PyResult<PyScenario> {
    guard("load_scenario", || {
        let path: std::path::PathBuf = arg("path", path, "a path (str or os.PathLike)")?;
        Ok(PyScenario::new(
            Scenario::load(&path).map_err(scenario_err)?,
        ))
    })
}

/// Parses a scenario from TOML text; `name` labels it in error messages.
#[pyfunction]
#[pyo3(signature = (text, name = None))]
pub fn scenario_from_str(
    text: &Bound<'_, PyAny>,
    name: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyScenario> {
    guard("scenario_from_str", || {
        let text: String = arg("text", text, "the TOML text as a str")?;
        let name: String =
            opt(name, |n| arg("name", n, "a str"))?.unwrap_or_else(|| "<string>".into());
        Ok(PyScenario::new(
            Scenario::from_toml_str(&text, std::path::Path::new(&name)).map_err(scenario_err)?,
        ))
    })
}

/// `value` as a risk bound Δ, checked by the one rule (`Delta::new`) and
/// named `name` in the error: for the front ends that take a Δ themselves
/// (`--delta`, a sweep's list of Δ).
#[pyfunction]
pub fn check_delta(name: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    guard("check_delta", || arg_delta(name, value))
}

/// A contiguous array of finite values.
fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    let s = a.as_slice().map_err(|_| {
        DeltalaneError::new_err(format!("{name}: expected a contiguous 1-D float64 array"))
    })?;
    finite(name, s)?;
    Ok(s)
}

#[pymethods]
impl PyScenario {
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }
    #[getter]
    fn path(&self) -> String {
        self.inner.path.display().to_string()
    }
    #[getter]
    fn hash(&self) -> String {
        format!("{:016x}", self.inner.hash)
    }
    #[getter]
    fn t0(&self) -> f64 {
        self.inner.t0
    }
    #[getter]
    fn tf(&self) -> f64 {
        self.inner.tf
    }
    #[getter]
    fn delta(&self) -> f64 {
        self.inner.planner.delta
    }
    #[getter]
    fn segments(&self) -> usize {
        self.inner.planner.segments
    }
    #[getter]
    fn allocation(&self) -> &'static str {
        self.inner.planner.allocation.as_str()
    }
    #[getter]
    fn start(&self) -> [f64; 2] {
        self.inner.ego.start
    }
    /// The goal point (for a goal lane: the window's centre on the lane).
    #[getter]
    fn goal(&self) -> [f64; 2] {
        self.inner.goal_point()
    }
    /// The goal at tf (a `Goal`: a point, or a lane with an x1 window).
    fn goal_spec(&self) -> PyGoal {
        PyGoal {
            inner: self.inner.ego.goal,
        }
    }
    /// Ego footprint and speed: `{"length", "width", "speed", "heading_max", "tracking_margin"}`.
    fn ego<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.inner.ego;
        let d = PyDict::new(py);
        d.set_item("length", e.length)?;
        d.set_item("width", e.width)?;
        d.set_item("speed", e.speed)?;
        d.set_item("heading_max", e.heading_max)?;
        d.set_item("tracking_margin", e.tracking_margin)?;
        Ok(d)
    }
    /// The road (a `Road`; `None` for scenarios of the plane, without `[road]`).
    fn road(&self) -> Option<PyRoad> {
        self.inner.road.clone().map(|inner| PyRoad { inner })
    }
    /// Environment bounds from `[limits]`: `(x1 or None, x2 or None)`.
    fn bounds(&self) -> (Option<[f64; 2]>, Option<[f64; 2]>) {
        (self.inner.limits.x1, self.inner.limits.x2)
    }
    /// Variable names: x1, x2, t, then the parameters.
    fn var_names(&self) -> Vec<String> {
        self.inner.var_names()
    }
    /// The parameters: list of `{"name", "distribution", "mean", "variance"}`.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for p in &self.inner.params {
            let d = PyDict::new(py);
            d.set_item("name", &p.name)?;
            d.set_item("distribution", p.dist.describe())?;
            d.set_item("mean", p.dist.mean())?;
            d.set_item("variance", p.dist.variance())?;
            out.append(d)?;
        }
        Ok(out)
    }
    /// The obstacles: list of dicts with `name`, `kind` ("expr"/"vehicle"),
    /// `delta`, `static`, `P`, `E[P]`, `E[P^2]` (as text; a list for an
    /// obstacle of several polynomials), `bound` (its kind) and `bounds`
    /// (per polynomial, with the moment order) and, for vehicles, `lane`,
    /// `x1`, `speed`, `length`, `width` (means), `shape` and, for a box,
    /// `sides` (the side the ego is on when clear of each polynomial).
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let names = self.inner.var_names();
        let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let out = PyList::empty(py);
        for (o, c) in self.inner.obstacles.iter().zip(self.inner.contours()) {
            let d = PyDict::new(py);
            d.set_item("name", &o.name)?;
            d.set_item("delta", o.delta)?;
            d.set_item("static", o.is_static())?;
            let texts = |f: &dyn Fn(usize) -> String| -> Vec<String> {
                (0..o.polys.len()).map(f).collect()
            };
            let one_or_list = |v: Vec<String>| -> PyResult<Bound<'py, PyAny>> {
                if v.len() == 1 {
                    Ok(v[0].clone().into_pyobject(py)?.into_any())
                } else {
                    Ok(v.into_pyobject(py)?.into_any())
                }
            };
            d.set_item("P", one_or_list(texts(&|i| o.polys[i].display(&refs)))?)?;
            d.set_item(
                "E[P]",
                one_or_list(texts(&|i| {
                    c.factors[i].moments.mean.prune(1e-14).display(&refs)
                }))?,
            )?;
            d.set_item(
                "E[P^2]",
                one_or_list(texts(&|i| {
                    c.factors[i].moments.second.prune(1e-14).display(&refs)
                }))?,
            )?;
            let bounds: Vec<String> = c
                .factors
                .iter()
                .map(|f| {
                    let (k, n) = f.describe();
                    format!("{k}({n})")
                })
                .collect();
            d.set_item("bound", o.bound.as_str())?;
            d.set_item("bounds", bounds)?;
            match &o.source {
                ObstacleSource::Expr(e) => {
                    d.set_item("kind", "expr")?;
                    d.set_item("expr", one_or_list(e.clone())?)?;
                }
                ObstacleSource::Vehicle(v) => {
                    d.set_item("kind", "vehicle")?;
                    if v.shape == crate::obstacle::VehicleShape::Box {
                        // The side the ego is on when clear of each polynomial.
                        d.set_item("sides", crate::obstacle::BOX_SIDES.to_vec())?;
                    }
                    d.set_item("lane", v.lane)?;
                    d.set_item("x1", v.x1 + v.offset.mean())?;
                    d.set_item("speed", v.speed.mean())?;
                    d.set_item("length", v.length.mean())?;
                    d.set_item("width", v.width.mean())?;
                    d.set_item(
                        "shape",
                        match v.shape {
                            crate::obstacle::VehicleShape::Box => "box",
                            crate::obstacle::VehicleShape::Circle => "circle",
                            crate::obstacle::VehicleShape::Ellipse => "ellipse",
                        },
                    )?;
                }
            }
            out.append(d)?;
        }
        Ok(out)
    }
    /// `E[P]` and `E[P²]` of obstacle `obstacle`'s first polynomial at points `(x1[i], x2[i])` and time `t`.
    fn moments_at<'py>(
        &self,
        py: Python<'py>,
        obstacle: &Bound<'py, PyAny>,
        x1: &Bound<'py, PyAny>,
        x2: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<ArrayPair<'py>> {
        guard("moments_at", || {
            let (c, _) = self.stored_contour(obstacle, None)?;
            let (x1, x2) = arrays(x1, x2)?;
            let (xs, ys) = points(&x1, &x2)?;
            let t = arg_f64("t", t)?;
            let c = &c.factors[0];
            let n = c.g1.nvars();
            let eval = |p: &crate::poly::Poly| -> Vec<f64> {
                xs.iter()
                    .zip(ys)
                    .map(|(&a, &b)| {
                        let mut v = vec![0.0; n];
                        v[0] = a;
                        v[1] = b;
                        v[2] = t;
                        p.eval(&v)
                    })
                    .collect()
            };
            Ok((
                PyArray1::from_vec(py, eval(&c.moments.mean)),
                PyArray1::from_vec(py, eval(&c.moments.second)),
            ))
        })
    }
    /// The bound on the collision probability with obstacle `obstacle`
    /// (the smallest of its polynomials' bounds: Cantelli `Var/(Var + E²)`,
    /// or the moment bound) at points `(x1[i], x2[i])` and time `t` — one
    /// time for all points, or an array with one time per point — (1 where
    /// every `E[P] ≥ 0`), evaluated in parallel.
    fn risk_bound<'py>(
        &self,
        py: Python<'py>,
        obstacle: &Bound<'py, PyAny>,
        x1: &Bound<'py, PyAny>,
        x2: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard("risk_bound", || {
            let (c, _) = self.stored_contour(obstacle, None)?;
            let (x1, x2) = arrays(x1, x2)?;
            let (xs, ys) = points(&x1, &x2)?;
            // One time for all points, or an array of one per point.
            let ts = match t.cast::<numpy::PyUntypedArray>() {
                Err(_) => {
                    let expected = "a finite time, or a 1-D float64 array of one per point";
                    vec![arg_f64_where("t", t, |_| true, expected)?; xs.len()]
                }
                Ok(_) => {
                    let ts = arg_array::<Ix1>("t", t)?;
                    let ts = slice(&ts, "t")?;
                    if ts.len() != xs.len() {
                        return Err(DeltalaneError::new_err(format!(
                            "t has {} times for {} points: expected one time or one per point",
                            ts.len(),
                            xs.len()
                        )));
                    }
                    ts.to_vec()
                }
            };
            let out = py.detach(|| c.bound_grid(xs, ys, &ts));
            Ok(PyArray1::from_vec(py, out))
        })
    }
    /// Whether each point is in the inner approximation of the Δ-risk
    /// contour of obstacle `obstacle` at time `t` (seed eq. (8)/(10)).
    #[pyo3(signature = (obstacle, x1, x2, t, delta = None))]
    fn in_contour<'py>(
        &self,
        py: Python<'py>,
        obstacle: &Bound<'py, PyAny>,
        x1: &Bound<'py, PyAny>,
        x2: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
        delta: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        guard("in_contour", || {
            let c = self.contour(obstacle, delta)?;
            let (x1, x2) = arrays(x1, x2)?;
            let (xs, ys) = points(&x1, &x2)?;
            let t = arg_f64("t", t)?;
            let out: Vec<bool> = py.detach(|| {
                use rayon::prelude::*;
                (0..xs.len())
                    .into_par_iter()
                    .map(|i| c.contains([xs[i], ys[i]], t))
                    .collect()
            });
            Ok(PyArray1::from_vec(py, out))
        })
    }
    /// The expected centre of obstacle `obstacle` at each time: a vehicle's
    /// centre with its quantities at their means, else the maximiser of its
    /// first polynomial's `E[P](·, t)` (exact for obstacles quadratic in x).
    fn expected_centre(
        &self,
        obstacle: &Bound<'_, PyAny>,
        times: &Bound<'_, PyAny>,
    ) -> PyResult<Vec<[f64; 2]>> {
        guard("expected_centre", || {
            let j = self.obstacle_arg(obstacle)?;
            let times: Vec<f64> = arg("times", times, "a sequence of times")?;
            finite("times", &times)?;
            Ok(times.iter().map(|&t| self.centre(j, t)).collect())
        })
    }
    /// Points on the boundary of obstacle `obstacle`'s inner Δ-contour at
    /// time `t` (at its own Δ unless `delta` is given), one per ray from the
    /// expected centre (seed eq. (8)/(10)), computed from the stored moments
    /// without building the contour at `delta`.
    #[pyo3(signature = (obstacle, t, delta = None, rays = None))]
    fn contour_points(
        &self,
        obstacle: &Bound<'_, PyAny>,
        t: &Bound<'_, PyAny>,
        delta: Option<&Bound<'_, PyAny>>,
        rays: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<[f64; 2]>> {
        guard("contour_points", || {
            let c = self.contour(obstacle, delta)?;
            let t = arg_f64("t", t)?;
            let rays = opt(rays, |r| arg_int("rays", r, MIN_RAYS..=MAX_RAYS))?.unwrap_or(32);
            let centre = self.centre(self.obstacle_arg(obstacle)?, t);
            Ok(c.boundary(centre, t, rays))
        })
    }
    /// Sample `k` of the uncertain parameters for `seed` (the same
    /// counter-based draw as the Monte Carlo validator): `{"eta": {name: value},
    /// "vehicles": [{"name", "lane", "x1", "x2", "speed", "lateral_speed", "length", "width"}]}`
    /// with each vehicle's centre at t0.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        seed: &Bound<'py, PyAny>,
        k: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guard("sample", || {
            let seed = arg_int("seed", seed, 0..=u64::MAX)?;
            let k = arg_int("k", k, 0..=u64::MAX)?;
            let sc = &self.inner;
            let eta = crate::uncertainty::CounterSampler::new(seed).sample(k, &sc.dists());
            let out = PyDict::new(py);
            let etad = PyDict::new(py);
            for (p, v) in sc.params.iter().zip(&eta) {
                etad.set_item(&p.name, v)?;
            }
            out.set_item("eta", etad)?;
            let mut vars = vec![0.0, 0.0, sc.t0];
            vars.extend_from_slice(&eta);
            let vehicles = PyList::empty(py);
            for o in &sc.obstacles {
                if let Some(v) = o.vehicle() {
                    let d = PyDict::new(py);
                    let (c1, c2) = v.centre(&vars, sc.t0);
                    let (l, w) = v.size(&vars);
                    d.set_item("name", &o.name)?;
                    d.set_item("lane", v.lane)?;
                    d.set_item("x1", c1)?;
                    d.set_item("x2", c2)?;
                    d.set_item("speed", v.speed_of(&vars))?;
                    d.set_item("lateral_speed", v.lateral_speed_of(&vars))?;
                    d.set_item("length", l)?;
                    d.set_item("width", w)?;
                    vehicles.append(d)?;
                }
            }
            out.set_item("vehicles", vehicles)?;
            Ok(out)
        })
    }
    /// Whether `x` is inside obstacle `obstacle` at time `t` for the sampled
    /// parameters `eta` (values in the order of `params()`).
    fn contains(
        &self,
        obstacle: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        t: &Bound<'_, PyAny>,
        eta: &Bound<'_, PyAny>,
    ) -> PyResult<bool> {
        guard("contains", || {
            let o = &self.inner.obstacles[self.obstacle_arg(obstacle)?];
            let x: [f64; 2] = arg("x", x, "a point [x1, x2]")?;
            finite("x", &x)?;
            let t = arg_f64("t", t)?;
            let eta = self.eta_arg(eta)?;
            Ok(o.contains(x, t, &eta))
        })
    }
    // Pickling and equality.
    //
    // A scenario is pickled as its file's path (absolute, to load it from
    // any working folder, and as it was given, which the unpickled scenario
    // keeps) and hash, and loaded again from that file when unpickled
    // (refused, naming the file, if its hash changed): the compiled model (expressions, moments) has no
    // serialised form to check, while the file is what every reader of a run
    // (workers, `resume`, `verify`) already loads and checks by hash. A
    // scenario made from text (`scenario_from_str`) has no file and cannot be
    // pickled. Overrides of Δ or the pieces are arguments of the planners
    // (`deltalane.plan(…, delta=…)`), not part of a `Scenario`.

    /// Loads the scenario file at `path`, refusing it unless its hash is
    /// `hash`; `given` (default `path`) is the path the scenario reports.
    #[staticmethod]
    #[pyo3(signature = (path, hash, given = None))]
    fn load_unchanged(
        path: &Bound<'_, PyAny>,
        hash: &Bound<'_, PyAny>,
        given: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard("Scenario.load_unchanged", || {
            let path: std::path::PathBuf = arg("path", path, "a path (str or os.PathLike)")?;
            let hash: String = arg("hash", hash, "a scenario hash (16 hex digits)")?;
            let given = opt(given, |g| arg("given", g, "a path (str or os.PathLike)"))?;
            let mut inner = Scenario::load(&path).map_err(scenario_err)?;
            if let Some(given) = given {
                inner.path = given;
            }
            let sc = PyScenario::new(inner);
            let found = sc.hash();
            if found != hash {
                return Err(DeltalaneError::new_err(format!(
                    "{}: changed since the scenario was pickled (hash {found}, expected {hash})",
                    path.display()
                )));
            }
            Ok(sc)
        })
    }
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (std::path::PathBuf, String, std::path::PathBuf),
    )> {
        let sc = slf.get();
        let path = std::path::absolute(&sc.inner.path)
            .ok()
            .filter(|p| p.is_file())
            .ok_or_else(|| {
                DeltalaneError::new_err(format!(
                    "scenario {:?} (path {}): not loaded from a file, so it cannot be pickled",
                    sc.inner.name,
                    sc.inner.path.display()
                ))
            })?;
        let load = slf.get_type().getattr("load_unchanged")?;
        Ok((load, (path, sc.hash(), sc.inner.path.clone())))
    }
    /// Equal to another scenario when the compiled scenarios are (path included).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> Py<PyAny> {
        super::plan_py::eq_or_not_implemented(other, |o: &PyScenario| self.inner == o.inner)
    }
    // --- scenario facts: lanes, the goal, the vehicles' model motion --------
    /// The road's lane width [m]; `None` without `[road]`.
    #[getter]
    fn lane_width(&self) -> Option<f64> {
        self.inner.lane_width()
    }
    /// The lane of the lateral position `x2` [m] (see `Road.lane_of`);
    /// `None` without `[road]`.
    fn lane_of(&self, x2: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
        Ok(self.inner.lane_of(arg_f64("x2", x2)?))
    }
    /// The lane the ego must reach: the goal lane, or the lane of a point
    /// goal's x2 (`None` for a point goal without `[road]`).
    fn goal_lane(&self) -> Option<usize> {
        self.inner.goal_lane()
    }
    /// Whether the ego's centre `x = [x1, x2]` at tf reaches the goal (see `Goal.reached`).
    fn goal_reached(&self, x: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(self.inner.goal_reached(point_arg(x)?))
    }
    /// The model motion of vehicle `vehicle` (its index among the scenario's
    /// vehicles, the order of `sample()["vehicles"]`) for the sampled
    /// parameters `eta` (values in the order of `params()`).
    fn vehicle_motion(
        &self,
        vehicle: &Bound<'_, PyAny>,
        eta: &Bound<'_, PyAny>,
    ) -> PyResult<PyVehicleMotion> {
        guard("vehicle_motion", || {
            let mut vehicles: Vec<_> = self
                .inner
                .obstacles
                .iter()
                .filter_map(|o| o.vehicle().map(|v| (o.name.clone(), v.clone())))
                .collect();
            if vehicles.is_empty() {
                return Err(DeltalaneError::new_err(
                    "vehicle: the scenario has no vehicles",
                ));
            }
            let j = arg_int("vehicle", vehicle, 0..=vehicles.len() - 1)?;
            let eta = self.eta_arg(eta)?;
            let mut vars = vec![0.0, 0.0, self.inner.t0];
            vars.extend_from_slice(&eta);
            let (name, model) = vehicles.swap_remove(j);
            Ok(PyVehicleMotion {
                name,
                model,
                vars,
                t0: self.inner.t0,
            })
        })
    }
    /// The kinematic limits of `[limits]` (a `Limits`).
    fn limits(&self) -> super::replan_py::PyLimits {
        super::replan_py::PyLimits {
            inner: self.inner.limits.clone(),
        }
    }
    /// `planner.replan_every` [s], None when the scenario plans once.
    #[getter]
    fn replan_every(&self) -> Option<f64> {
        self.inner.replan_every
    }
    /// The observations of the true vehicle states `truth` (a sequence of
    /// `Observation`) at replan `index` of sample `k` of `seed`: `x1` and
    /// speed plus the `[sensor]` noises, drawn from a generator keyed by
    /// `(seed, k, index)` alone.
    fn observe(
        &self,
        seed: &Bound<'_, PyAny>,
        k: &Bound<'_, PyAny>,
        index: &Bound<'_, PyAny>,
        truth: &Bound<'_, PyAny>,
    ) -> PyResult<Vec<super::replan_py::PyObservation>> {
        super::replan_py::observe(&self.inner, seed, k, index, truth)
    }
    /// The scenario the ego plans from at time `t` [s], at `ego_position`
    /// [m] with `ego_velocity` [m/s], from `observations` (one
    /// `Observation` per vehicle): never the sampled truth (see
    /// `src/scenario/replan.rs` for the rules).
    fn replanned(
        &self,
        t: &Bound<'_, PyAny>,
        ego_position: &Bound<'_, PyAny>,
        ego_velocity: &Bound<'_, PyAny>,
        observations: &Bound<'_, PyAny>,
    ) -> PyResult<PyScenario> {
        super::replan_py::replanned(&self.inner, t, ego_position, ego_velocity, observations)
            .map(PyScenario::new)
    }
    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, obstacles={}, params={}, delta={})",
            self.inner.name,
            self.inner.obstacles.len(),
            self.inner.params.len(),
            self.inner.planner.delta
        )
    }
}

/// The argument `x`: a finite point `[x1, x2]`.
fn point_arg(x: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
    let x: [f64; 2] = arg("x", x, "a point [x1, x2]")?;
    finite("x", &x)?;
    Ok(x)
}

/// The most steps `VehicleMotion.track` computes in one call (8 MB of values).
const MAX_TRACK_STEPS: usize = 1_000_000;

/// The road of a scenario: `lanes` straight lanes of `lane_width` [m], lane
/// k centred on `x2 = k · lane_width`, `length` [m] long.
#[pyclass(name = "Road", module = "deltalane._core", frozen)]
pub struct PyRoad {
    pub(crate) inner: Road,
}

#[pymethods]
impl PyRoad {
    #[getter]
    fn lanes(&self) -> usize {
        self.inner.lanes
    }
    /// [m]
    #[getter]
    fn lane_width(&self) -> f64 {
        self.inner.lane_width
    }
    /// [m]
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length
    }
    /// The lane whose centre line is nearest to `x2` [m], clamped to
    /// `0 … lanes − 1`; on a boundary between two lanes, the even one.
    fn lane_of(&self, x2: &Bound<'_, PyAny>) -> PyResult<usize> {
        Ok(self.inner.lane_of(arg_f64("x2", x2)?))
    }
    /// The lateral edges `(x2_min, x2_max)` [m]: the outer edges of the
    /// first and last lanes; beyond them a position is off the road.
    #[getter]
    fn edges(&self) -> (f64, f64) {
        self.inner.edges()
    }
    /// The centre line x2 [m] of lane `lane`.
    fn lane_centre(&self, lane: &Bound<'_, PyAny>) -> PyResult<f64> {
        let last = self.inner.lanes.saturating_sub(1);
        Ok(self.inner.lane_centre(arg_int("lane", lane, 0..=last)?))
    }
    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "Road(lanes={}, lane_width={:?}, length={:?})",
            r.lanes, r.lane_width, r.length
        )
    }
}

/// The goal at tf: a point, or a lane with a longitudinal window.
#[pyclass(name = "Goal", module = "deltalane._core", frozen)]
pub struct PyGoal {
    pub(crate) inner: Goal,
}

#[pymethods]
impl PyGoal {
    /// "point" or "lane".
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            Goal::Point(_) => "point",
            Goal::Lane { .. } => "lane",
        }
    }
    /// The goal point, or the goal lane's goal point: its centre line at the window's centre.
    #[getter]
    fn point(&self) -> (f64, f64) {
        let [x1, x2] = self.inner.point();
        (x1, x2)
    }
    /// The goal lane (`None` for a point goal).
    #[getter]
    fn lane(&self) -> Option<i64> {
        match self.inner {
            Goal::Lane { lane, .. } => Some(lane),
            Goal::Point(_) => None,
        }
    }
    /// The goal lane's window `(x1_min, x1_max)` [m] (`None` for a point goal).
    #[getter]
    fn x1_window(&self) -> Option<(f64, f64)> {
        match self.inner {
            Goal::Lane { x1_min, x1_max, .. } => Some((x1_min, x1_max)),
            Goal::Point(_) => None,
        }
    }
    /// [m] How far from a point goal an end position still reaches it.
    #[classattr]
    const POINT_TOLERANCE: f64 = Goal::POINT_TOLERANCE;
    /// Whether the ego's centre `x = [x1, x2]` at tf reaches the goal: within
    /// `POINT_TOLERANCE` of a point goal; for a goal lane, x2 within half a
    /// lane width of its centre line and x1 in the window (boundaries included).
    fn reached(&self, x: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(self.inner.reached(point_arg(x)?))
    }
    fn __repr__(&self) -> String {
        match self.inner {
            Goal::Point([x1, x2]) => format!("Goal(point=({x1:?}, {x2:?}))"),
            Goal::Lane {
                lane,
                x1_min,
                x1_max,
                ..
            } => format!("Goal(lane={lane}, x1_window=({x1_min:?}, {x1_max:?}))"),
        }
    }
}

/// A sampled vehicle's motion in the scenario model: its centre
/// `(x1 + offset + speed · t, lane_width · lane + lateral_speed · t)` for the
/// sampled parameters.
#[pyclass(name = "VehicleMotion", module = "deltalane._core", frozen)]
pub struct PyVehicleMotion {
    name: String,
    model: VehicleModel,
    /// All variables: x1, x2, t (unused), then the sampled parameters.
    vars: Vec<f64>,
    t0: f64,
}

#[pymethods]
impl PyVehicleMotion {
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    #[getter]
    fn lane(&self) -> i64 {
        self.model.lane
    }
    /// [m/s]
    #[getter]
    fn speed(&self) -> f64 {
        self.model.speed_of(&self.vars)
    }
    /// [m/s] Speed along x2 (0 but for a cut-in).
    #[getter]
    fn lateral_speed(&self) -> f64 {
        self.model.lateral_speed_of(&self.vars)
    }
    /// [s] The scenario's start time, where `track` starts.
    #[getter]
    fn t0(&self) -> f64 {
        self.t0
    }
    /// The centre `(x1, x2)` [m] at time `t` [s].
    fn centre(&self, t: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        Ok(self.model.centre(&self.vars, arg_f64("t", t)?))
    }
    /// The centre's x1 and x2 [m] at t0 and after each of `steps` steps of
    /// `dt` [s]: two lists of `steps + 1` values, the n-th
    /// `x1(t0) + speed · (n · dt)` and `x2(t0) + lateral_speed · (n · dt)`, as
    /// a simulator stepping the vehicle sums them. At most 1,000,000 steps per call.
    fn track(
        &self,
        dt: &Bound<'_, PyAny>,
        steps: &Bound<'_, PyAny>,
    ) -> PyResult<(Vec<f64>, Vec<f64>)> {
        guard("VehicleMotion.track", || {
            let dt = arg_f64_where("dt", dt, |v| v > 0.0, "a positive time step [s]")?;
            let steps = arg_int("steps", steps, 0..=MAX_TRACK_STEPS)?;
            Ok(self.model.track(&self.vars, self.t0, dt, steps))
        })
    }
    fn __repr__(&self) -> String {
        let (x1, x2) = self.model.centre(&self.vars, self.t0);
        format!(
            "VehicleMotion(name={:?}, x1={x1:?}, x2={x2:?}, speed={:?}, lateral_speed={:?})",
            self.name,
            self.model.speed_of(&self.vars),
            self.model.lateral_speed_of(&self.vars)
        )
    }
}

/// The `x1` and `x2` arguments as 1-D float64 arrays.
fn arrays<'py>(
    x1: &Bound<'py, PyAny>,
    x2: &Bound<'py, PyAny>,
) -> PyResult<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)> {
    Ok((arg_array::<Ix1>("x1", x1)?, arg_array::<Ix1>("x2", x2)?))
}

/// The two coordinate arrays, checked to be contiguous, finite and of equal length.
fn points<'a>(
    x1: &'a PyReadonlyArray1<'_, f64>,
    x2: &'a PyReadonlyArray1<'_, f64>,
) -> PyResult<(&'a [f64], &'a [f64])> {
    let (xs, ys) = (slice(x1, "x1")?, slice(x2, "x2")?);
    check_len(xs, ys)?;
    Ok((xs, ys))
}

fn check_len(a: &[f64], b: &[f64]) -> PyResult<()> {
    if a.len() != b.len() {
        return Err(DeltalaneError::new_err(format!(
            "x1 and x2 must have the same length, got {} and {}",
            a.len(),
            b.len()
        )));
    }
    Ok(())
}
