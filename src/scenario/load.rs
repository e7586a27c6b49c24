use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use super::compile::compile;
use super::{allocate, check_chosen, Delta, ScenarioError, ScenarioFile, Sensor, Source};
use crate::contour::{FactorContour, RiskContour};
use crate::obstacle::{BoundKind, FactorMoments, Obstacle};
use crate::poly::FIRST_PARAM;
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
        /// The road's lane width [m] (a goal lane needs a `[road]`).
        lane_width: f64,
    },
}

impl Goal {
    /// [m] How far from a point goal an end position still reaches it.
    pub const POINT_TOLERANCE: f64 = 1.0;

    /// The goal point: the point, or the goal lane's centre line at the
    /// window's centre (where the planner aims first).
    pub fn point(&self) -> [f64; 2] {
        match *self {
            Goal::Point(p) => p,
            Goal::Lane {
                x2, x1_min, x1_max, ..
            } => [0.5 * (x1_min + x1_max), x2],
        }
    }

    /// Whether an end position `x` (the ego's centre at tf) reaches the goal:
    /// for a point goal, within [`Goal::POINT_TOLERANCE`] of it (Euclidean,
    /// boundary included); for a goal lane, `x2` within half a lane width of
    /// the lane's centre line and `x1` in the window, both boundaries included.
    pub fn reached(&self, x: [f64; 2]) -> bool {
        match *self {
            Goal::Point(g) => (x[0] - g[0]).hypot(x[1] - g[1]) <= Self::POINT_TOLERANCE,
            Goal::Lane {
                x2,
                x1_min,
                x1_max,
                lane_width,
                ..
            } => (x[1] - x2).abs() <= lane_width / 2.0 && x1_min <= x[0] && x[0] <= x1_max,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Ego {
    pub start: [f64; 2],
    pub goal: Goal,
    pub length: f64,
    pub width: f64,
    pub speed: Option<f64>,
    /// `ego.velocity` (see [`Ego::initial_velocity`]).
    pub velocity: Option<[f64; 2]>,
    /// Heading bound [rad] enforced by the planner (vehicle obstacles assume it).
    pub heading_max: Option<f64>,
    /// Tracking tube radius m [m] (`ego.tracking_margin`, default 0): every
    /// motion whose centre stays within m of the plan is certified, because the
    /// vehicle obstacles' ego extents grow by 2m per axis and `limits.x2` shrinks by m.
    pub tracking_margin: f64,
}

impl Ego {
    /// The ego's velocity at t0 [m/s], against which the first piece's
    /// velocity change is limited: `ego.velocity`, else `[ego.speed, 0]`,
    /// None when neither is given.
    pub fn initial_velocity(&self) -> Option<[f64; 2]> {
        self.velocity.or(self.speed.map(|s| [s, 0.0]))
    }
}

/// How Δ is shared between obstacles (`allocation` in a scenario's
/// `[planner]` table: `"per_obstacle"`, the default, or `"total"`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Allocation {
    /// Each obstacle gets Δ (seed eq. (5b), (5c)).
    #[default]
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

/// Straight parallel lanes; lane k is centred on `x2 = k · lane_width`.
#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    pub lanes: usize,
    pub lane_width: f64,
    pub length: f64,
}

impl Road {
    /// The lane whose centre line is nearest to the lateral position `x2`
    /// [m], clamped to the road's lanes `0 … lanes − 1`. A position exactly
    /// on a boundary between two lanes (`x2 / lane_width` half an integer)
    /// goes to the lane of even index (ties to even, as Python's `round`).
    pub fn lane_of(&self, x2: f64) -> usize {
        let k = (x2 / self.lane_width).round_ties_even();
        k.clamp(0.0, self.lanes.saturating_sub(1) as f64) as usize
    }

    /// The centre line `x2` [m] of lane `lane`.
    pub fn lane_centre(&self, lane: usize) -> f64 {
        self.lane_width * lane as f64
    }

    /// The road's lateral edges `(x2_min, x2_max)` [m]: the outer edges of
    /// its first and last lanes (the one rule of the simulator's off-road
    /// test and of the episodes' off-road steps).
    pub fn edges(&self) -> (f64, f64) {
        let half = 0.5 * self.lane_width;
        (
            self.lane_centre(0) - half,
            self.lane_centre(self.lanes.saturating_sub(1)) + half,
        )
    }

    /// Whether the lateral position `x2` [m] is beyond the road's [`Road::edges`].
    pub fn off_road(&self, x2: f64) -> bool {
        let (lo, hi) = self.edges();
        x2 < lo || x2 > hi
    }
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
    /// The Δ_j set in the file (`delta` of an obstacle or vehicle), by
    /// obstacle name: kept by [`Scenario::with_delta`]; the other obstacles
    /// share the scenario's Δ (see [`allocate`]).
    pub own_delta: BTreeMap<String, Delta>,
    /// FNV-1a hash of the file's text (identifies the scenario in logs).
    pub hash: u64,
    /// `[sensor]`: the noise of the observations of a replan.
    pub sensor: Sensor,
    /// `planner.replan_every` [s], None: plan once.
    pub replan_every: Option<f64>,
    /// The file compiled, for [`Scenario::replanned`].
    pub source: Source,
    /// `E[P]`, `E[P²]` of each obstacle ([`Scenario::moments`]): they do
    /// not depend on Δ, so every scenario derived from this one shares them.
    pub(super) moments: Derived<Vec<Vec<FactorMoments>>>,
    /// The Δ_j-contour of each obstacle ([`Scenario::contours`]): shared
    /// while the obstacles' Δ_j stay the same.
    pub(super) contours: Derived<Vec<RiskContour>>,
}

/// A value computed from a scenario's other fields, built once on first
/// use and shared by the clones that keep those fields. Two scenarios with
/// equal fields have equal derived values, so it never makes them unequal.
#[derive(Debug, Default)]
pub(super) struct Derived<T>(Arc<OnceLock<T>>);

impl<T> Derived<T> {
    fn get_or_init(&self, build: impl FnOnce() -> T) -> &T {
        self.0.get_or_init(build)
    }
}

impl<T> Clone for Derived<T> {
    fn clone(&self) -> Self {
        Self(Arc::clone(&self.0))
    }
}

impl<T> PartialEq for Derived<T> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

pub(super) const RESERVED: [&str; 3] = ["x1", "x2", "t"];

pub(super) fn valid_ident(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_alphanumeric() || ch == '_')
}

pub(super) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

impl Scenario {
    /// Reads, validates and compiles a scenario file (at most
    /// [`MAX_FILE_BYTES`], checked before reading it).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref().to_path_buf();
        let io = |source| ScenarioError::Io {
            path: path.clone(),
            source,
        };
        let file = std::fs::File::open(&path).map_err(io)?;
        let too_large = |bytes| ScenarioError::TooLarge {
            path: path.clone(),
            bytes,
        };
        let declared = file.metadata().map_err(io)?.len();
        if declared > MAX_FILE_BYTES as u64 {
            return Err(too_large(declared));
        }
        // The size can change between the check and the read (or not be
        // known, for special files): read at most one byte past the limit.
        let mut text = String::new();
        file.take(MAX_FILE_BYTES as u64 + 1)
            .read_to_string(&mut text)
            .map_err(io)?;
        if text.len() > MAX_FILE_BYTES {
            return Err(too_large(text.len() as u64));
        }
        Self::from_toml_str(&text, &path)
    }

    /// Parses a scenario from TOML text; `path` names it in error messages.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        if text.len() > MAX_FILE_BYTES {
            return Err(ScenarioError::TooLarge {
                path: path.to_path_buf(),
                bytes: text.len() as u64,
            });
        }
        // The toml parser refuses nesting deeper than its own recursion
        // limit (arrays, inline tables, dotted keys) with a syntax error, so
        // no pre-scan is needed (tests/scenario_errors.rs checks it).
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

    /// The moments of each obstacle's polynomials, in the order of
    /// `obstacles`: `E[P]`, `E[P²]` (seed §4.1), and the central moments the
    /// moment bound needs; computed once for this scenario and every
    /// scenario made from it by [`Scenario::with_delta`] or
    /// [`Scenario::with_segments`].
    pub fn moments(&self) -> &[Vec<FactorMoments>] {
        self.moments.get_or_init(|| {
            let dists = self.dists();
            self.obstacles
                .iter()
                .map(|o| {
                    let central = o.bound == BoundKind::Moments;
                    o.polys
                        .iter()
                        .map(|p| {
                            FactorMoments::of(
                                p,
                                &dists,
                                central,
                                crate::contour::MAX_ORDER,
                                (self.t0, self.tf),
                            )
                        })
                        .collect()
                })
                .collect()
        })
    }

    /// The risk contour of each obstacle at its own Δ_j (seed eq. (8) /
    /// (10), or the moment bound), in the order of `obstacles`, built once
    /// from [`Scenario::moments`]: what the planner, the validator and the
    /// bindings all use.
    pub fn contours(&self) -> &[RiskContour] {
        self.contours.get_or_init(|| {
            self.moments()
                .iter()
                .zip(&self.obstacles)
                .map(|(m, o)| {
                    let factors = m
                        .iter()
                        .map(|f| {
                            FactorContour::new(
                                f.polys.clone(),
                                o.delta,
                                f.central.as_deref(),
                                (self.t0, self.tf),
                            )
                        })
                        .collect();
                    RiskContour::new(factors, o.delta)
                })
                .collect()
        })
    }

    /// The goal point used to start the planner (the window's centre for lanes).
    pub fn goal_point(&self) -> [f64; 2] {
        self.ego.goal.point()
    }

    /// The lane width [m] of the road, None without a `[road]`.
    pub fn lane_width(&self) -> Option<f64> {
        self.road.as_ref().map(|r| r.lane_width)
    }

    /// The lane of the lateral position `x2` ([`Road::lane_of`]), None
    /// without a `[road]` (a scenario of the plane has no lanes).
    pub fn lane_of(&self, x2: f64) -> Option<usize> {
        self.road.as_ref().map(|r| r.lane_of(x2))
    }

    /// The lane the ego must reach: the goal lane, or the lane of a point
    /// goal's `x2`; None for a point goal without a `[road]`.
    pub fn goal_lane(&self) -> Option<usize> {
        match self.ego.goal {
            Goal::Lane { lane, .. } => Some(lane as usize),
            Goal::Point(g) => self.lane_of(g[1]),
        }
    }

    /// Whether the ego's centre `x` at the end of the horizon reaches the
    /// goal ([`Goal::reached`]).
    pub fn goal_reached(&self, x: [f64; 2]) -> bool {
        self.ego.goal.reached(x)
    }

    /// The same scenario with a different default risk bound Δ: the
    /// obstacles whose Δ is set in the file keep it, the others are
    /// allocated from the new Δ by the scenario's rule ([`allocate`]). At
    /// the scenario's own Δ it is unchanged, Δ_j included (they may be a
    /// plan's chosen ones, [`Self::with_deltas`]).
    pub fn with_delta(&self, delta: f64) -> Result<Self, ScenarioError> {
        if delta == self.planner.delta {
            return Ok(self.clone());
        }
        let invalid = |problem: String| ScenarioError::Invalid {
            path: self.path.clone(),
            problems: vec![problem],
        };
        let delta = Delta::new(delta).map_err(|e| invalid(e.to_string()))?;
        let names: Vec<&str> = self.obstacles.iter().map(|o| o.name.as_str()).collect();
        let deltas = allocate(delta, self.planner.allocation, &names, &self.own_delta)
            .map_err(|p| invalid(format!("with delta = {delta}: {p}")))?;
        let mut s = self.at_deltas(&deltas);
        s.planner.delta = delta.get();
        Ok(s)
    }

    /// The same scenario with each obstacle's Δ_j set to `deltas` (in the
    /// order of `obstacles`), as a plan that chose its own allocation was
    /// made with; the choice must keep the scenario's rule
    /// ([`check_chosen`]).
    pub fn with_deltas(&self, deltas: &[f64]) -> Result<Self, ScenarioError> {
        let names: Vec<&str> = self.obstacles.iter().map(|o| o.name.as_str()).collect();
        let delta = Delta::new(self.planner.delta).map_err(|e| ScenarioError::Invalid {
            path: self.path.clone(),
            problems: vec![e.to_string()],
        })?;
        check_chosen(
            delta,
            self.planner.allocation,
            &names,
            &self.own_delta,
            deltas,
        )
        .map_err(|p| ScenarioError::Invalid {
            path: self.path.clone(),
            problems: vec![p],
        })?;
        Ok(self.at_deltas(deltas))
    }

    /// The same scenario with these Δ_j (unchecked): the moments stay
    /// shared, the contours are rebuilt when a Δ_j changes.
    fn at_deltas(&self, deltas: &[f64]) -> Self {
        let mut s = self.clone();
        if s.obstacles.iter().zip(deltas).any(|(o, &d)| o.delta != d) {
            s.contours = Derived::default();
        }
        for (o, &d) in s.obstacles.iter_mut().zip(deltas) {
            o.delta = d;
        }
        s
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

/// [s] Largest `planner.replan_every` (a replan a minute is as good as none).
pub const MAX_REPLAN_EVERY: f64 = 60.0;
/// Largest number of pieces accepted.
pub const MAX_SEGMENTS: usize = 64;
/// Largest scenario file read [bytes] (the shipped ones are under 3 KiB).
pub const MAX_FILE_BYTES: usize = 1 << 20;
/// Largest number of declared `[parameters]` (vehicles add up to four
/// each on top of these).
pub const MAX_PARAMETERS: usize = 64;
/// Largest number of obstacles, `[[obstacle]]` and `[[vehicle]]` together.
pub const MAX_OBSTACLES: usize = 32;
/// Largest number of expressions in one `[[obstacle]]`'s `expr` list.
pub const MAX_OBSTACLE_POLYS: usize = 8;
/// Largest number of road lanes (highway-env draws every lane).
pub const MAX_LANES: i64 = 16;
/// Largest lane width [m].
pub const MAX_LANE_WIDTH: f64 = 100.0;

/// Longest quote of the offending line in a syntax error \[chars\].
const QUOTED_LINE_CHARS: usize = 80;

/// `line L, column C: message (in `the line`)`: the quoted line names the
/// key when the message does not (a bad enum value, a wrong type).
fn describe_toml_error(e: &toml::de::Error, text: &str) -> String {
    let msg = e.message().trim().to_string();
    match e.span() {
        Some(span) => {
            let start = span.start.min(text.len());
            let line_start = text[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
            let line = text[..start].matches('\n').count() + 1;
            let col = start - line_start + 1;
            let source = text[line_start..].lines().next().unwrap_or("").trim();
            let mut quoted: String = source.chars().take(QUOTED_LINE_CHARS).collect();
            if quoted.len() < source.len() {
                quoted.push('…');
            }
            if quoted.is_empty() {
                format!("line {line}, column {col}: {msg}")
            } else {
                format!("line {line}, column {col}: {msg} (in `{quoted}`)")
            }
        }
        None => msg,
    }
}
