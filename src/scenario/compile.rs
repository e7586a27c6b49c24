//! Compiling a parsed scenario file: one function per table, each pushing
//! the problems it finds so that all are reported at once.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use super::check::{self, Expect};
use super::file::Exprs;
use super::load::{valid_ident, RESERVED};
use super::{
    allocate, Delta, Ego, EgoFile, Goal, Limits, LimitsFile, Param, PlannerSettings, Road,
    RoadFile, Scenario, ScenarioError, ScenarioFile, Sensor, Source, VehicleFile, MAX_LANES,
    MAX_LANE_WIDTH, MAX_OBSTACLES, MAX_OBSTACLE_POLYS, MAX_PARAMETERS, MAX_REPLAN_EVERY,
    MAX_SEGMENTS,
};
use crate::obstacle::{ego_extent, BoundKind, Obstacle, ObstacleSource, Quantity, VehicleModel};
use crate::poly::{parse_expr, FIRST_PARAM};
use crate::uncertainty::Distribution;

/// [m] The lane width compiled into goal lanes and vehicles of a file
/// without a `[road]`: only while its problems are collected, since a goal
/// lane or a vehicle without a road is itself reported and the file rejected.
const NO_ROAD_LANE_WIDTH: f64 = 4.0;

impl Road {
    /// Checks that `field = lane` is one of the road's lanes.
    fn check_lane(&self, field: &str, lane: i64, problems: &mut Vec<String>) {
        if !(lane >= 0 && (lane as usize) < self.lanes) {
            problems.push(format!(
                "{field} = {lane}: the road has lanes 0 to {}",
                self.lanes - 1
            ));
        }
    }
}

fn compile_road(r: &RoadFile, problems: &mut Vec<String>) -> Road {
    if !(1..=MAX_LANES).contains(&r.lanes) {
        problems.push(format!(
            "road.lanes = {}: expected 1 to {MAX_LANES} lanes",
            r.lanes
        ));
    }
    check::number(
        problems,
        "road.lane_width",
        r.lane_width,
        Expect::PositiveUpTo(MAX_LANE_WIDTH),
        "m",
    );
    check::number(problems, "road.length", r.length, Expect::Positive, "m");
    Road {
        lanes: r.lanes.clamp(1, MAX_LANES) as usize,
        lane_width: r.lane_width,
        length: r.length,
    }
}

fn compile_limits(l: &LimitsFile, problems: &mut Vec<String>) -> Limits {
    for (name, v) in [
        ("speed_max", l.speed_max),
        ("lateral_speed_max", l.lateral_speed_max),
        ("velocity_change_max", l.velocity_change_max),
        ("x1_speed_max", l.x1_speed_max),
    ] {
        check::optional(
            problems,
            &format!("limits.{name}"),
            v,
            Expect::Positive,
            "m/s",
        );
    }
    check::optional(
        problems,
        "limits.x1_speed_min",
        l.x1_speed_min,
        Expect::AtLeastZero,
        "m/s",
    );
    if let (Some(a), Some(b)) = (l.x1_speed_min, l.x1_speed_max) {
        if a > b {
            problems.push(format!(
                "limits: x1_speed_min = {a} is above x1_speed_max = {b}"
            ));
        }
    }
    let mut window = |name: &str, w: Option<[f64; 2]>| {
        w.filter(|&w| check::window(problems, &format!("limits.{name}"), w, "m"))
    };
    Limits {
        speed_max: l.speed_max,
        x1_speed_min: l.x1_speed_min,
        x1_speed_max: l.x1_speed_max,
        lateral_speed_max: l.lateral_speed_max,
        velocity_change_max: l.velocity_change_max,
        x1: window("x1", l.x1),
        x2: window("x2", l.x2),
    }
}

/// The ego, its goal and heading bound; the start and goal must lie inside
/// the environment bounds `limits` (only its valid windows are set).
fn compile_ego(
    e: &EgoFile,
    road: Option<&Road>,
    limits: &Limits,
    problems: &mut Vec<String>,
) -> Ego {
    let start_ok = check::point(problems, "ego.start", e.start);
    let size_ok = check::number(problems, "ego.length", e.length, Expect::AtLeastZero, "m")
        & check::number(problems, "ego.width", e.width, Expect::AtLeastZero, "m");
    check::optional(problems, "ego.speed", e.speed, Expect::AtLeastZero, "m/s");
    if let Some(v) = e.velocity {
        if check::point(problems, "ego.velocity", v) {
            if let Some(s) = e.speed.filter(|s| *s != v[0]) {
                problems.push(format!(
                    "ego.velocity = [{}, {}]: its x1 component must equal ego.speed = {s} [m/s]",
                    v[0], v[1]
                ));
            }
        }
    }
    let goal = match (e.goal, e.goal_lane, e.goal_x1) {
        (Some(g), None, None) => {
            check::point(problems, "ego.goal", g);
            Goal::Point(g)
        }
        (None, Some(lane), Some(w)) => {
            match road {
                None => problems.push("ego.goal_lane: a goal lane needs a [road] table".into()),
                Some(r) => r.check_lane("ego.goal_lane", lane, problems),
            }
            check::window(problems, "ego.goal_x1", w, "m");
            let lw = road.map_or(NO_ROAD_LANE_WIDTH, |r| r.lane_width);
            Goal::Lane {
                lane,
                x2: lw * lane as f64,
                x1_min: w[0],
                x1_max: w[1],
                lane_width: lw,
            }
        }
        (None, Some(_), None) => {
            problems.push(
                "ego.goal_x1: a goal lane needs a longitudinal window goal_x1 = [min, max]".into(),
            );
            Goal::Point(e.start)
        }
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            problems.push(
                "ego: give either goal = [x1, x2] or goal_lane with goal_x1, not both".into(),
            );
            Goal::Point(e.start)
        }
        (None, None, _) => {
            problems.push(
                "ego: missing the goal: give goal = [x1, x2], or goal_lane and goal_x1".into(),
            );
            Goal::Point(e.start)
        }
    };

    // Inside the environment bounds (each field once, when it is finite).
    let mut within = |what: String, lo: f64, hi: f64, axis: &str, bound: Option<[f64; 2]>| {
        if lo.is_finite() && hi.is_finite() && !check::inside(lo, hi, bound) {
            let [a, b] = bound.unwrap_or_default();
            problems.push(format!(
                "{what}: outside limits.{axis} = [{a}, {b}]; the plan could not keep to its bounds"
            ));
        }
    };
    if start_ok {
        let [s1, s2] = e.start;
        within(
            format!("ego.start = [{s1}, {s2}]: x1 = {s1}"),
            s1,
            s1,
            "x1",
            limits.x1,
        );
        within(
            format!("ego.start = [{s1}, {s2}]: x2 = {s2}"),
            s2,
            s2,
            "x2",
            limits.x2,
        );
    }
    match goal {
        Goal::Point([g1, g2]) if e.goal.is_some() => {
            within(
                format!("ego.goal = [{g1}, {g2}]: x1 = {g1}"),
                g1,
                g1,
                "x1",
                limits.x1,
            );
            within(
                format!("ego.goal = [{g1}, {g2}]: x2 = {g2}"),
                g2,
                g2,
                "x2",
                limits.x2,
            );
        }
        Goal::Lane {
            lane,
            x2,
            x1_min,
            x1_max,
            ..
        } if x1_min < x1_max => {
            within(
                format!("ego.goal_x1 = [{x1_min}, {x1_max}]"),
                x1_min,
                x1_max,
                "x1",
                limits.x1,
            );
            within(
                format!("ego.goal_lane = {lane}: its centre x2 = {x2}"),
                x2,
                x2,
                "x2",
                limits.x2,
            );
        }
        _ => {}
    }

    let (length, width) = (e.length, e.width);
    // Both extents of the ego's box grow with the heading up to atan(W/L).
    let limit = if size_ok && length > 0.0 {
        (width / length).atan()
    } else {
        std::f64::consts::FRAC_PI_2
    };
    let has_footprint = size_ok && (length > 0.0 || width > 0.0);
    let heading_max = match e.heading_max {
        Some(h) => {
            if !(h > 0.0 && h <= limit && h < std::f64::consts::FRAC_PI_2) {
                problems.push(format!(
                    "ego.heading_max = {h}: expected 0 < heading_max <= atan(width/length) = {limit:.4} rad, below π/2"
                ));
            }
            Some(h)
        }
        None if has_footprint => Some(0.15f64.min(limit)),
        None => None,
    };
    let tracking_margin = e.tracking_margin.unwrap_or(0.0);
    if !(tracking_margin.is_finite() && tracking_margin >= 0.0) {
        problems.push(format!(
            "ego.tracking_margin = {tracking_margin}: expected a finite distance >= 0 [m]"
        ));
    } else if let Some([lo, hi]) = limits.x2 {
        if lo + tracking_margin > hi - tracking_margin {
            problems.push(format!(
                "ego.tracking_margin = {tracking_margin}: limits.x2 = [{lo}, {hi}] shrunk by it is empty"
            ));
        }
    }
    Ego {
        start: e.start,
        goal,
        length,
        width,
        speed: e.speed,
        velocity: e.velocity,
        heading_max,
        tracking_margin,
    }
}

/// Checks a vehicle quantity; an uncertain one becomes a parameter and its
/// variable index is returned. `size`: a length or width, which must be
/// positive — for a distribution, its mean must be and its support may not
/// reach below 0 where it is bounded (a normal size keeps a negligible
/// chance of a negative draw, as a polynomial in the size the obstacle
/// stays defined).
fn vehicle_quantity(
    vehicle: &str,
    at: &str,
    field: &str,
    q: &Quantity,
    (expect, unit): (Expect, &str),
    params: &mut Vec<Param>,
    problems: &mut Vec<String>,
) -> Option<usize> {
    match q {
        Quantity::Fixed(x) => {
            check::number(problems, &format!("{at}.{field}"), *x, expect, unit);
            None
        }
        Quantity::Uncertain(d) => {
            for p in d.problems() {
                problems.push(format!("{at}.{field}: {p}"));
            }
            let mean = d.mean();
            let (low, _) = d.support();
            let bad_sign = match expect {
                Expect::Finite => false,
                Expect::AtLeastZero => mean < 0.0 || low < 0.0 && low.is_finite(),
                Expect::Positive | Expect::PositiveUpTo(_) => {
                    mean <= 0.0 || low < 0.0 && low.is_finite()
                }
            };
            if bad_sign {
                problems.push(format!(
                    "{at}.{field} = {}: expected a distribution with mean {} and no values below 0",
                    d.describe(),
                    if expect == Expect::AtLeastZero {
                        "≥ 0"
                    } else {
                        "> 0"
                    },
                ));
            }
            params.push(Param {
                name: format!("{vehicle}_{field}"),
                dist: *d,
            });
            Some(FIRST_PARAM + params.len() - 1)
        }
    }
}

/// The vehicles' models (with their own Δ, if set); their uncertain
/// quantities are appended to `params`.
fn compile_vehicles(
    f: &ScenarioFile,
    road: Option<&Road>,
    ego: &Ego,
    params: &mut Vec<Param>,
    problems: &mut Vec<String>,
) -> Vec<(String, VehicleModel, Option<f64>)> {
    let (e1, e2) = ego_extent(ego.length, ego.width, ego.heading_max.unwrap_or(0.0));
    // The tube: any centre within the margin of the plan is covered.
    let m = ego.tracking_margin;
    let (e1, e2) = (e1 + 2.0 * m, e2 + 2.0 * m);
    let mut models = Vec::new();
    for (i, v) in f.vehicles.iter().enumerate() {
        let at = format!("vehicle[{i}] '{}'", v.name);
        match road {
            None => problems.push(format!("{at}: vehicles need a [road] table (lanes)")),
            Some(r) => r.check_lane(&format!("{at}.lane"), v.lane, problems),
        }
        let VehicleFile {
            offset,
            speed,
            length,
            width,
            lateral_speed,
            ..
        } = v;
        let offset = offset.unwrap_or(Quantity::Fixed(0.0));
        let lateral_speed = lateral_speed.unwrap_or(Quantity::Fixed(0.0));
        let mut add = |field: &str, q: &Quantity, expect: (Expect, &str)| {
            vehicle_quantity(&v.name, &at, field, q, expect, params, problems)
        };
        let offset_var = add("offset", &offset, (Expect::Finite, "m"));
        let speed_var = add("speed", speed, (Expect::AtLeastZero, "m/s"));
        let length_var = add("length", length, (Expect::Positive, "m"));
        let width_var = add("width", width, (Expect::Positive, "m"));
        let lateral_speed_var = add("lateral_speed", &lateral_speed, (Expect::Finite, "m/s"));
        let acceleration_var = v
            .acceleration
            .as_ref()
            .and_then(|q| add("acceleration", q, (Expect::Finite, "m/s²")));
        check::optional(
            problems,
            &format!("{at}.lateral_offset"),
            v.lateral_offset,
            Expect::Finite,
            "m",
        );
        check::number(problems, &format!("{at}.x1"), v.x1, Expect::Finite, "m");
        check::optional(
            problems,
            &format!("{at}.observed_at"),
            v.observed_at,
            Expect::Finite,
            "s",
        );
        let model = VehicleModel {
            lane: v.lane,
            lane_width: road.map_or(NO_ROAD_LANE_WIDTH, |r| r.lane_width),
            x1: v.x1,
            observed_at: v.observed_at.unwrap_or(0.0),
            offset,
            speed: *speed,
            acceleration: v.acceleration,
            length: *length,
            width: *width,
            lateral_speed,
            lateral_offset: v.lateral_offset.unwrap_or(0.0),
            shape: v.shape,
            offset_var,
            speed_var,
            length_var,
            width_var,
            lateral_speed_var,
            acceleration_var,
            ego_extent: (e1, e2),
        };
        models.push((v.name.clone(), model, v.delta));
    }
    models
}

/// Every coefficient of `P`, `E[P]` and `E[P²]` must be finite: huge
/// parameters (a normal with mean 1e300) or positions make the moments
/// overflow, and the contours built from them would mean nothing.
///
/// Checked by a bound instead of by computing `E[P²]` (which needs `P²`,
/// the costly part of building the contours): with `P = Σ c_α x^β η^γ`
/// and independent parameters, Cauchy–Schwarz gives for every coefficient
/// `|E[P]|, |E[P²]| ≤ S²` (and `≤ S`) where
/// `S = Σ |c_α| Π_v √E[η_v^(2 γ_v)]`; a finite `2 S²` keeps both finite.
fn check_moments(
    at: &str,
    obstacle: &Obstacle,
    params: &[Param],
    dists: &[Distribution],
    problems: &mut Vec<String>,
) {
    for p in &obstacle.polys {
        check_poly_moments(at, obstacle, p, params, dists, problems);
    }
}

fn check_poly_moments(
    at: &str,
    obstacle: &Obstacle,
    p: &crate::poly::Poly,
    params: &[Param],
    dists: &[Distribution],
    problems: &mut Vec<String>,
) {
    if !p.terms().all(|(_, c)| c.is_finite()) {
        problems.push(format!(
            "{at}: P has a coefficient that is not a finite number; expected positions and sizes small enough to square"
        ));
        return;
    }
    // Raw moments up to the order each parameter takes in P².
    let moments: Vec<Vec<f64>> = (0..params.len())
        .map(|i| dists[i].raw_moments(2 * p.degree_in(FIRST_PARAM + i)))
        .collect();
    let s: f64 = p
        .terms()
        .map(|(e, c)| {
            e[FIRST_PARAM..]
                .iter()
                .zip(&moments)
                .fold(c.abs(), |acc, (&k, m)| acc * m[2 * k as usize].sqrt())
        })
        .sum();
    if (2.0 * s * s).is_finite() {
        return;
    }
    let overflowing: Vec<String> = obstacle
        .params_used()
        .iter()
        .map(|&v| (&params[v - FIRST_PARAM], &moments[v - FIRST_PARAM]))
        .filter(|(_, m)| m.iter().any(|m| !m.is_finite()))
        .map(|(p, m)| {
            format!(
                "{} ({}: E[{}^{}] overflows)",
                p.name,
                p.dist.describe(),
                p.name,
                m.len() - 1
            )
        })
        .collect();
    let which = if overflowing.is_empty() {
        let used: Vec<String> = obstacle
            .params_used()
            .iter()
            .map(|&v| params[v - FIRST_PARAM].name.clone())
            .collect();
        format!(
            "its coefficients times the moments of its parameters ({})",
            used.join(", ")
        )
    } else {
        format!("parameter {}", overflowing.join(", "))
    };
    problems.push(format!(
        "{at}: E[P] or E[P²] would have coefficients beyond the floating-point range because of {which}; \
         expected parameters and coefficients whose moments up to order {} are finite",
        2 * p.degree()
    ));
}

pub(super) fn compile(f: ScenarioFile, path: &Path, hash: u64) -> Result<Scenario, ScenarioError> {
    let mut problems: Vec<String> = Vec::new();
    let source = Source(Arc::new(f.clone()));
    let sensor = Sensor::compile(f.sensor.as_ref(), &mut problems);
    check::optional(
        &mut problems,
        "planner.replan_every",
        f.planner.replan_every,
        Expect::PositiveUpTo(MAX_REPLAN_EVERY),
        "s",
    );
    let invalid = |problems| ScenarioError::Invalid {
        path: path.to_path_buf(),
        problems,
    };

    if f.name.trim().is_empty() {
        problems.push("name: must not be empty".into());
    }
    let (t0, tf) = (f.horizon.t0, f.horizon.tf);
    if !(t0.is_finite() && tf.is_finite()) || t0 >= tf {
        problems.push(format!(
            "horizon: expected t0 < tf (finite), got t0 = {t0}, tf = {tf}"
        ));
    }
    let delta = Delta::new(f.planner.delta)
        .map_err(|e| problems.push(format!("planner.{e}")))
        .ok();
    if f.planner.segments < 1 || f.planner.segments as usize > MAX_SEGMENTS {
        problems.push(format!(
            "planner.segments = {}: expected 1 to {MAX_SEGMENTS} pieces",
            f.planner.segments
        ));
    }
    let allocation = f.planner.allocation;
    // The counts bound the work below (expressions, moments): check them first.
    let n_obstacles = f.obstacles.len() + f.vehicles.len();
    if n_obstacles > MAX_OBSTACLES {
        problems.push(format!(
            "{} obstacles and {} vehicles: expected at most {MAX_OBSTACLES} together",
            f.obstacles.len(),
            f.vehicles.len()
        ));
    }
    if f.parameters.len() > MAX_PARAMETERS {
        problems.push(format!(
            "parameters: {} declared, expected at most {MAX_PARAMETERS}",
            f.parameters.len()
        ));
    }
    if n_obstacles > MAX_OBSTACLES || f.parameters.len() > MAX_PARAMETERS {
        return Err(invalid(problems));
    }

    let road = f.road.as_ref().map(|r| compile_road(r, &mut problems));
    let limits = compile_limits(&f.limits, &mut problems);
    let ego = compile_ego(&f.ego, road.as_ref(), &limits, &mut problems);

    // Declared parameters.
    let mut params: Vec<Param> = Vec::new();
    for (name, dist) in &f.parameters {
        if !valid_ident(name) || RESERVED.contains(&name.as_str()) {
            problems.push(format!(
                "parameters.{name}: not a usable name (letters, digits, _; not x1, x2 or t)"
            ));
        }
        for p in dist.problems() {
            problems.push(format!("parameters.{name}: {p}"));
        }
        params.push(Param {
            name: name.clone(),
            dist: *dist,
        });
    }
    // Vehicles add their uncertain quantities as parameters.
    let vehicle_models = compile_vehicles(&f, road.as_ref(), &ego, &mut params, &mut problems);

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

    // Each obstacle's own Δ, if set.
    let mut own_delta = BTreeMap::new();
    let own = f
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| (format!("obstacle[{i}] '{}'", o.name), &o.name, o.delta))
        .chain(
            f.vehicles
                .iter()
                .enumerate()
                .map(|(i, v)| (format!("vehicle[{i}] '{}'", v.name), &v.name, v.delta)),
        );
    for (at, name, d) in own {
        if let Some(d) = d {
            match Delta::new(d) {
                Ok(d) => {
                    own_delta.insert(name.clone(), d);
                }
                Err(e) => problems.push(format!("{at}.{e}")),
            }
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
    let mut obstacles = Vec::new();
    let mut places = Vec::new();
    let bound_of = |own: Option<BoundKind>| own.or(f.planner.bound).unwrap_or_default();
    for (i, o) in f.obstacles.iter().enumerate() {
        let at = format!("obstacle[{i}] '{}'", o.name);
        let exprs = o.expr.list();
        if exprs.is_empty() || exprs.len() > MAX_OBSTACLE_POLYS {
            problems.push(format!(
                "{at}.expr: a list of {} expressions; expected 1 to {MAX_OBSTACLE_POLYS}",
                exprs.len()
            ));
            continue;
        }
        let mut polys = Vec::with_capacity(exprs.len());
        for (k, e) in exprs.iter().enumerate() {
            let here = match &o.expr {
                Exprs::One(_) => format!("{at}.expr"),
                Exprs::All(_) => format!("{at}.expr[{k}]"),
            };
            match parse_expr(e, nvars, &lookup, &var_refs) {
                Ok(poly) => {
                    if poly.degree_in(crate::poly::X1) == 0 && poly.degree_in(crate::poly::X2) == 0
                    {
                        problems.push(format!("{here}: depends on neither x1 nor x2, so it is not a region of the plane"));
                    }
                    polys.push(poly);
                }
                Err(err) => problems.push(format!(
                    "{here}, {err}\n      {e}\n      {}^",
                    " ".repeat(err.column.saturating_sub(1))
                )),
            }
        }
        if polys.len() == exprs.len() {
            let source = ObstacleSource::Expr(exprs.iter().map(|e| e.to_string()).collect());
            obstacles.push(Obstacle {
                name: o.name.clone(),
                polys,
                delta: f.planner.delta,
                bound: bound_of(o.bound),
                source,
            });
            places.push(at);
        }
    }
    for (i, (name, model, _)) in vehicle_models.into_iter().enumerate() {
        places.push(format!("vehicle[{i}] '{name}'"));
        let source = ObstacleSource::Vehicle(Box::new(model.clone()));
        obstacles.push(Obstacle {
            name,
            polys: model.polynomials(nvars),
            delta: f.planner.delta,
            bound: bound_of(f.vehicles[i].bound),
            source,
        });
    }

    if let Some(delta) = delta {
        let names: Vec<&str> = obstacles.iter().map(|o| o.name.as_str()).collect();
        match allocate(delta, allocation, &names, &own_delta) {
            Ok(deltas) => {
                for (o, d) in obstacles.iter_mut().zip(deltas) {
                    o.delta = d;
                }
            }
            Err(p) => problems.push(p),
        }
    }
    // The moments need valid distributions: only then are they computed.
    if problems.is_empty() {
        let dists: Vec<Distribution> = params.iter().map(|p| p.dist).collect();
        for (o, at) in obstacles.iter().zip(&places) {
            check_moments(at, o, &params, &dists, &mut problems);
        }
    }

    if !problems.is_empty() {
        return Err(invalid(problems));
    }
    Ok(Scenario {
        path: path.to_path_buf(),
        name: f.name,
        description: f.description,
        t0,
        tf,
        ego,
        planner: PlannerSettings {
            delta: f.planner.delta,
            segments: f.planner.segments as usize,
            allocation,
        },
        limits,
        road,
        params,
        obstacles,
        own_delta,
        hash,
        sensor,
        replan_every: f.planner.replan_every,
        source,
        moments: Default::default(),
        contours: Default::default(),
    })
}
