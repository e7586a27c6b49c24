use std::path::{Path, PathBuf};

use super::{
    ego_extent, Quantity, ScenarioError, ScenarioFile, VehicleFile, VehicleModel, VehicleShape,
};
use crate::obstacle::{Obstacle, ObstacleSource};
use crate::poly::{parse_expr, FIRST_PARAM};
use crate::uncertainty::Distribution;

/// One declared uncertain parameter η_i.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: String,
    pub dist: Distribution,
}

/// The goal at `tf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// `x(tf) = point` (the seed's examples).
    Point([f64; 2]),
    /// `x2(tf) = x2` (a lane centre) and `x1(tf) ∈ [x1_min, x1_max]`.
    Lane {
        lane: i64,
        x2: f64,
        x1_min: f64,
        x1_max: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Ego {
    pub start: [f64; 2],
    pub goal: Goal,
    pub length: f64,
    pub width: f64,
    pub speed: Option<f64>,
    /// Heading bound [rad] enforced by the planner (vehicle obstacles assume it).
    pub heading_max: Option<f64>,
}

/// How Δ is shared between obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Allocation {
    /// Each obstacle gets Δ (seed eq. (5b), (5c)).
    PerObstacle,
    /// Δ / n each, so the union bound gives Δ for all obstacles at once.
    Total,
}

impl Allocation {
    pub fn as_str(&self) -> &'static str {
        match self {
            Allocation::PerObstacle => "per_obstacle",
            Allocation::Total => "total",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    pub delta: f64,
    pub segments: usize,
    pub allocation: Allocation,
}

/// Optional kinematic limits and environment bounds (all convex in the waypoints).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Limits {
    pub speed_max: Option<f64>,
    pub x1_speed_min: Option<f64>,
    pub x1_speed_max: Option<f64>,
    pub lateral_speed_max: Option<f64>,
    pub velocity_change_max: Option<f64>,
    pub x1: Option<[f64; 2]>,
    pub x2: Option<[f64; 2]>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    pub lanes: usize,
    pub lane_width: f64,
    pub length: f64,
}

/// A validated, compiled scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub path: PathBuf,
    pub name: String,
    pub description: String,
    pub t0: f64,
    pub tf: f64,
    pub ego: Ego,
    pub planner: PlannerSettings,
    pub limits: Limits,
    pub road: Option<Road>,
    /// Declared parameters, then the vehicles' own uncertain quantities.
    pub params: Vec<Param>,
    pub obstacles: Vec<Obstacle>,
    /// FNV-1a hash of the file's text (identifies the scenario in logs).
    pub hash: u64,
}

const RESERVED: [&str; 3] = ["x1", "x2", "t"];

fn valid_ident(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_alphanumeric() || ch == '_')
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

impl Scenario {
    /// Reads, validates and compiles a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref().to_path_buf();
        let text = std::fs::read_to_string(&path).map_err(|source| ScenarioError::Io {
            path: path.clone(),
            source,
        })?;
        Self::from_toml_str(&text, &path)
    }

    /// Parses a scenario from TOML text; `path` names it in error messages.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
            path: path.to_path_buf(),
            message: describe_toml_error(&e, text),
        })?;
        compile(file, path, fnv1a(text.as_bytes()))
    }

    /// Variable names: `x1, x2, t`, then the parameters.
    pub fn var_names(&self) -> Vec<String> {
        RESERVED
            .iter()
            .map(|s| s.to_string())
            .chain(self.params.iter().map(|p| p.name.clone()))
            .collect()
    }

    pub fn nvars(&self) -> usize {
        FIRST_PARAM + self.params.len()
    }

    /// The parameters' distributions, in variable order.
    pub fn dists(&self) -> Vec<Distribution> {
        self.params.iter().map(|p| p.dist).collect()
    }

    /// The goal point used to start the planner (the window's centre for lanes).
    pub fn goal_point(&self) -> [f64; 2] {
        match self.ego.goal {
            Goal::Point(p) => p,
            Goal::Lane {
                x2, x1_min, x1_max, ..
            } => [0.5 * (x1_min + x1_max), x2],
        }
    }

    /// The same scenario with a different risk bound Δ (reallocated per obstacle).
    pub fn with_delta(&self, delta: f64) -> Result<Self, ScenarioError> {
        if !(delta > 0.0 && delta < 1.0) {
            return Err(ScenarioError::Invalid {
                path: self.path.clone(),
                problems: vec![format!("delta = {delta}: the risk bound must be in (0, 1)")],
            });
        }
        let mut s = self.clone();
        s.planner.delta = delta;
        let n = s.obstacles.len().max(1) as f64;
        for o in &mut s.obstacles {
            o.delta = match s.planner.allocation {
                Allocation::PerObstacle => delta,
                Allocation::Total => delta / n,
            };
        }
        Ok(s)
    }

    /// The same scenario with a different number of pieces.
    pub fn with_segments(&self, segments: usize) -> Result<Self, ScenarioError> {
        if !(1..=MAX_SEGMENTS).contains(&segments) {
            return Err(ScenarioError::Invalid {
                path: self.path.clone(),
                problems: vec![format!(
                    "segments = {segments}: expected 1 to {MAX_SEGMENTS}"
                )],
            });
        }
        let mut s = self.clone();
        s.planner.segments = segments;
        Ok(s)
    }
}

/// Largest number of pieces accepted.
pub const MAX_SEGMENTS: usize = 64;

fn describe_toml_error(e: &toml::de::Error, text: &str) -> String {
    let msg = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            let col = span.start
                - text[..span.start.min(text.len())]
                    .rfind('\n')
                    .map(|i| i + 1)
                    .unwrap_or(0)
                + 1;
            format!("line {line}, column {col}: {msg}")
        }
        None => msg,
    }
}

fn compile(f: ScenarioFile, path: &Path, hash: u64) -> Result<Scenario, ScenarioError> {
    let mut problems: Vec<String> = Vec::new();
    macro_rules! bad {
        ($e:expr) => {
            problems.push($e)
        };
    }

    if f.name.trim().is_empty() {
        bad!("name: must not be empty".into());
    }
    let (t0, tf) = (f.horizon.t0, f.horizon.tf);
    if !(t0.is_finite() && tf.is_finite()) || t0 >= tf {
        bad!(format!(
            "horizon: expected t0 < tf (finite), got t0 = {t0}, tf = {tf}"
        ));
    }
    let delta = f.planner.delta;
    if !(delta > 0.0 && delta < 1.0) {
        bad!(format!(
            "planner.delta = {delta}: the risk bound must be in (0, 1)"
        ));
    }
    if f.planner.segments < 1 || f.planner.segments as usize > MAX_SEGMENTS {
        bad!(format!(
            "planner.segments = {}: expected 1 to {MAX_SEGMENTS} pieces",
            f.planner.segments
        ));
    }
    let allocation = match f.planner.allocation.as_str() {
        "per_obstacle" => Allocation::PerObstacle,
        "total" => Allocation::Total,
        other => {
            bad!(format!(
                "planner.allocation = \"{other}\": expected \"per_obstacle\" or \"total\""
            ));
            Allocation::PerObstacle
        }
    };

    // Road.
    let road = f.road.as_ref().map(|r| {
        if r.lanes < 1 {
            bad!(format!(
                "road.lanes = {}: expected at least 1 lane",
                r.lanes
            ));
        }
        if !(r.lane_width > 0.0) {
            bad!(format!(
                "road.lane_width = {}: expected a positive width in metres",
                r.lane_width
            ));
        }
        if !(r.length > 0.0) {
            bad!(format!(
                "road.length = {}: expected a positive length in metres",
                r.length
            ));
        }
        Road {
            lanes: r.lanes.max(1) as usize,
            lane_width: r.lane_width,
            length: r.length,
        }
    });
    let lane_ok = |lane: i64| {
        road.as_ref()
            .is_some_and(|r| lane >= 0 && (lane as usize) < r.lanes)
    };
    let lane_range = road
        .as_ref()
        .map(|r| format!("0 to {}", r.lanes - 1))
        .unwrap_or_default();

    // Ego and goal.
    let e = &f.ego;
    if !(e.start[0].is_finite() && e.start[1].is_finite()) {
        bad!(format!(
            "ego.start = {:?}: expected two finite numbers",
            e.start
        ));
    }
    if e.length < 0.0 || e.width < 0.0 {
        bad!(format!(
            "ego.length/width = {}/{}: expected non-negative sizes in metres",
            e.length, e.width
        ));
    }
    let goal = match (e.goal, e.goal_lane, e.goal_x1) {
        (Some(g), None, None) => Goal::Point(g),
        (None, Some(lane), Some(w)) => {
            if road.is_none() {
                bad!("ego.goal_lane: a goal lane needs a [road] table".into());
            } else if !lane_ok(lane) {
                bad!(format!(
                    "ego.goal_lane = {lane}: the road has lanes {lane_range}"
                ));
            }
            if !(w[0] < w[1]) {
                bad!(format!(
                    "ego.goal_x1 = {w:?}: expected [min, max] with min < max"
                ));
            }
            let lw = road.as_ref().map(|r| r.lane_width).unwrap_or(4.0);
            Goal::Lane {
                lane,
                x2: lw * lane as f64,
                x1_min: w[0],
                x1_max: w[1],
            }
        }
        (None, Some(_), None) => {
            bad!(
                "ego.goal_x1: a goal lane needs a longitudinal window goal_x1 = [min, max]".into()
            );
            Goal::Point(e.start)
        }
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            bad!("ego: give either goal = [x1, x2] or goal_lane with goal_x1, not both".into());
            Goal::Point(e.start)
        }
        (None, None, _) => {
            bad!("ego: missing the goal: give goal = [x1, x2], or goal_lane and goal_x1".into());
            Goal::Point(e.start)
        }
    };
    let has_footprint = e.length > 0.0 || e.width > 0.0;
    let heading_max = match e.heading_max {
        Some(h) => {
            let limit = if e.length > 0.0 {
                (e.width / e.length).atan()
            } else {
                std::f64::consts::FRAC_PI_2
            };
            if !(h > 0.0 && h <= limit) {
                bad!(format!(
                    "ego.heading_max = {h}: expected 0 < heading_max <= atan(width/length) = {limit:.4} rad"
                ));
            }
            Some(h)
        }
        None if has_footprint => Some(0.15f64.min(if e.length > 0.0 {
            (e.width / e.length).atan()
        } else {
            0.15
        })),
        None => None,
    };
    let ego = Ego {
        start: e.start,
        goal,
        length: e.length,
        width: e.width,
        speed: e.speed,
        heading_max,
    };

    // Limits.
    let l = &f.limits;
    for (name, v) in [
        ("speed_max", l.speed_max),
        ("lateral_speed_max", l.lateral_speed_max),
        ("velocity_change_max", l.velocity_change_max),
        ("x1_speed_max", l.x1_speed_max),
    ] {
        if let Some(v) = v {
            if !(v > 0.0) {
                bad!(format!("limits.{name} = {v}: expected a positive bound"));
            }
        }
    }
    if let (Some(a), Some(b)) = (l.x1_speed_min, l.x1_speed_max) {
        if a > b {
            bad!(format!(
                "limits: x1_speed_min = {a} is above x1_speed_max = {b}"
            ));
        }
    }
    for (name, v) in [("x1", l.x1), ("x2", l.x2)] {
        if let Some([a, b]) = v {
            if !(a < b) {
                bad!(format!(
                    "limits.{name} = [{a}, {b}]: expected [min, max] with min < max"
                ));
            }
        }
    }
    let limits = Limits {
        speed_max: l.speed_max,
        x1_speed_min: l.x1_speed_min,
        x1_speed_max: l.x1_speed_max,
        lateral_speed_max: l.lateral_speed_max,
        velocity_change_max: l.velocity_change_max,
        x1: l.x1,
        x2: l.x2,
    };

    // Declared parameters.
    let mut params: Vec<Param> = Vec::new();
    for (name, dist) in &f.parameters {
        if !valid_ident(name) || RESERVED.contains(&name.as_str()) {
            bad!(format!(
                "parameters.{name}: not a usable name (letters, digits, _; not x1, x2 or t)"
            ));
        }
        for p in dist.problems() {
            bad!(format!("parameters.{name}: {p}"));
        }
        params.push(Param {
            name: name.clone(),
            dist: *dist,
        });
    }

    // Vehicles add their uncertain quantities as parameters.
    let mut vehicle_models: Vec<(String, VehicleModel, Option<f64>)> = Vec::new();
    let (e1, e2) = ego_extent(e.length, e.width, heading_max.unwrap_or(0.0));
    for (i, v) in f.vehicles.iter().enumerate() {
        let at = format!("vehicle[{i}] '{}'", v.name);
        if road.is_none() {
            bad!(format!("{at}: vehicles need a [road] table (lanes)"));
        } else if !lane_ok(v.lane) {
            bad!(format!(
                "{at}.lane = {}: the road has lanes {lane_range}",
                v.lane
            ));
        }
        let shape = match v.shape.as_str() {
            "ellipse" => VehicleShape::Ellipse,
            "circle" => VehicleShape::Circle,
            other => {
                bad!(format!(
                    "{at}.shape = \"{other}\": expected \"ellipse\" or \"circle\""
                ));
                VehicleShape::Ellipse
            }
        };
        let mut add = |field: &str,
                       q: &Quantity,
                       positive: bool,
                       problems: &mut Vec<String>|
         -> Option<usize> {
            match q {
                Quantity::Fixed(x) => {
                    if !x.is_finite() || (positive && *x <= 0.0) {
                        problems.push(format!(
                            "{at}.{field} = {x}: expected a {}number",
                            if positive { "positive " } else { "finite " }
                        ));
                    }
                    None
                }
                Quantity::Uncertain(d) => {
                    for p in d.problems() {
                        problems.push(format!("{at}.{field}: {p}"));
                    }
                    if positive && d.mean() <= 0.0 {
                        problems.push(format!(
                            "{at}.{field}: the mean {} must be positive",
                            d.mean()
                        ));
                    }
                    params.push(Param {
                        name: format!("{}_{field}", v.name),
                        dist: *d,
                    });
                    Some(FIRST_PARAM + params.len() - 1)
                }
            }
        };
        let VehicleFile {
            offset,
            speed,
            length,
            width,
            ..
        } = v;
        let offset = offset.unwrap_or(Quantity::Fixed(0.0));
        let offset_var = add("offset", &offset, false, &mut problems);
        let speed_var = add("speed", speed, false, &mut problems);
        let length_var = add("length", length, true, &mut problems);
        let width_var = add("width", width, true, &mut problems);
        if !v.x1.is_finite() {
            problems.push(format!(
                "{at}.x1 = {}: expected a finite position in metres",
                v.x1
            ));
        }
        let model = VehicleModel {
            lane: v.lane,
            lane_width: road.as_ref().map(|r| r.lane_width).unwrap_or(4.0),
            x1: v.x1,
            offset,
            speed: *speed,
            length: *length,
            width: *width,
            shape,
            offset_var,
            speed_var,
            length_var,
            width_var,
            ego_extent: (e1, e2),
        };
        vehicle_models.push((v.name.clone(), model, v.delta));
    }

    // Obstacle names must be unique.
    let mut names: Vec<&str> = f.obstacles.iter().map(|o| o.name.as_str()).collect();
    names.extend(f.vehicles.iter().map(|v| v.name.as_str()));
    for (i, n) in names.iter().enumerate() {
        if n.trim().is_empty() {
            problems.push(format!("obstacle/vehicle #{i}: name must not be empty"));
        } else if names[..i].contains(n) {
            problems.push(format!(
                "name '{n}' is used by two obstacles or vehicles; names must be unique"
            ));
        }
    }

    let nvars = FIRST_PARAM + params.len();
    let var_names: Vec<String> = RESERVED
        .iter()
        .map(|s| s.to_string())
        .chain(params.iter().map(|p| p.name.clone()))
        .collect();
    let var_refs: Vec<&str> = var_names.iter().map(|s| s.as_str()).collect();
    let lookup = |s: &str| var_refs.iter().position(|v| *v == s);
    let n_obs = (f.obstacles.len() + f.vehicles.len()).max(1) as f64;
    let alloc = |own: Option<f64>| -> f64 {
        own.unwrap_or(match allocation {
            Allocation::PerObstacle => delta,
            Allocation::Total => delta / n_obs,
        })
    };
    let mut obstacles = Vec::new();
    for (i, o) in f.obstacles.iter().enumerate() {
        let at = format!("obstacle[{i}] '{}'", o.name);
        if let Some(d) = o.delta {
            if !(d > 0.0 && d < 1.0) {
                problems.push(format!(
                    "{at}.delta = {d}: the risk bound must be in (0, 1)"
                ));
            }
        }
        match parse_expr(&o.expr, nvars, &lookup, &var_refs) {
            Ok(poly) => {
                if poly.degree_in(crate::poly::X1) == 0 && poly.degree_in(crate::poly::X2) == 0 {
                    problems.push(format!("{at}.expr: depends on neither x1 nor x2, so it is not a region of the plane"));
                }
                obstacles.push(Obstacle {
                    name: o.name.clone(),
                    poly,
                    delta: alloc(o.delta),
                    source: ObstacleSource::Expr(o.expr.clone()),
                })
            }
            Err(err) => problems.push(format!(
                "{at}.expr, {err}\n      {}\n      {}^",
                o.expr,
                " ".repeat(err.column.saturating_sub(1))
            )),
        }
    }
    for (name, model, own) in vehicle_models {
        if let Some(d) = own {
            if !(d > 0.0 && d < 1.0) {
                problems.push(format!(
                    "vehicle '{name}'.delta = {d}: the risk bound must be in (0, 1)"
                ));
            }
        }
        obstacles.push(Obstacle {
            name,
            poly: model.polynomial(nvars),
            delta: alloc(own),
            source: ObstacleSource::Vehicle(model),
        });
    }

    if !problems.is_empty() {
        return Err(ScenarioError::Invalid {
            path: path.to_path_buf(),
            problems,
        });
    }
    Ok(Scenario {
        path: path.to_path_buf(),
        name: f.name,
        description: f.description,
        t0,
        tf,
        ego,
        planner: PlannerSettings {
            delta,
            segments: f.planner.segments as usize,
            allocation,
        },
        limits,
        road,
        params,
        obstacles,
        hash,
    })
}
