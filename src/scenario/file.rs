//! The raw TOML schema of a scenario file, as written by the user.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::Allocation;
use crate::obstacle::{BoundKind, Quantity, VehicleShape};
use crate::uncertainty::Distribution;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub horizon: HorizonFile,
    pub ego: EgoFile,
    pub planner: PlannerFile,
    #[serde(default)]
    pub limits: LimitsFile,
    #[serde(default)]
    pub road: Option<RoadFile>,
    /// Declared uncertain parameters, by name (kept sorted by name: that is
    /// their variable order and the order in which samples draw them).
    #[serde(default)]
    pub parameters: BTreeMap<String, Distribution>,
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<ObstacleFile>,
    #[serde(default, rename = "vehicle")]
    pub vehicles: Vec<VehicleFile>,
    /// What the ego's sensor measures of the vehicles when it replans
    /// (`[sensor]`; defaults in [`SensorFile`]).
    #[serde(default)]
    pub sensor: Option<SensorFile>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HorizonFile {
    /// Start time [s].
    pub t0: f64,
    /// Final time [s].
    pub tf: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EgoFile {
    /// Start position `[x1, x2]` [m].
    pub start: [f64; 2],
    /// Goal point `[x1, x2]` at `tf` [m]; or use `goal_lane` and `goal_x1`.
    #[serde(default)]
    pub goal: Option<[f64; 2]>,
    /// Goal lane index (highway scenarios), reached at `tf`.
    #[serde(default)]
    pub goal_lane: Option<i64>,
    /// Longitudinal window `[min, max]` for the goal at `tf` [m].
    #[serde(default)]
    pub goal_x1: Option<[f64; 2]>,
    /// Ego footprint length [m] (highway scenarios; 0 = point robot).
    #[serde(default)]
    pub length: f64,
    /// Ego footprint width [m].
    #[serde(default)]
    pub width: f64,
    /// Initial speed along x1 [m/s] (used by the simulator and, with
    /// `limits.velocity_change_max`, by the first piece).
    #[serde(default)]
    pub speed: Option<f64>,
    /// Initial 2-D velocity `[v1, v2]` [m/s] (a replanned scenario's: the
    /// ego's velocity where it replans). With `limits.velocity_change_max`
    /// the first piece's change is taken against it; `speed`, if also
    /// given, must equal `v1`.
    #[serde(default)]
    pub velocity: Option<[f64; 2]>,
    /// Heading bound [rad] under which the vehicle obstacles contain the
    /// footprint collision set; enforced by the planner. Default 0.15 rad
    /// when the ego has a footprint.
    #[serde(default)]
    pub heading_max: Option<f64>,
    /// Stated bound [m] on the distance between the ego's centre and its plan
    /// (the tracking tube): the planner inflates the footprint by it. Default 0.
    #[serde(default)]
    pub tracking_margin: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerFile {
    /// Risk bound Δ in (0, 1).
    pub delta: f64,
    /// Number of linear pieces s ≥ 1 (seed eq. (6)).
    pub segments: i64,
    /// "per_obstacle" (each obstacle gets Δ, as in the seed) or "total"
    /// (the obstacles without their own `delta` share evenly what those
    /// with one leave of Δ, so the union bound gives Δ over all obstacles).
    #[serde(default)]
    pub allocation: Allocation,
    /// The risk bound of every obstacle without its own `bound`:
    /// "moments" (the default: higher-order moments) or "cantelli" (seed
    /// eq. (10), what the seed's scenarios state).
    #[serde(default)]
    pub bound: Option<BoundKind>,
    /// Replan every this many seconds during an episode (`deltalane run
    /// --replan-every`); absent: plan once, at t0.
    #[serde(default)]
    pub replan_every: Option<f64>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsFile {
    /// Bound on the speed `|ẋ|` of every piece [m/s].
    pub speed_max: Option<f64>,
    /// Bounds on the longitudinal speed `ẋ1` [m/s].
    pub x1_speed_min: Option<f64>,
    pub x1_speed_max: Option<f64>,
    /// Bound on the lateral speed `|ẋ2|` [m/s].
    pub lateral_speed_max: Option<f64>,
    /// Bound on the velocity change between consecutive pieces, per axis [m/s].
    pub velocity_change_max: Option<f64>,
    /// Environment bounds `[min, max]` on x1 and x2 [m].
    pub x1: Option<[f64; 2]>,
    pub x2: Option<[f64; 2]>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadFile {
    /// Number of lanes; lane k is centred at `x2 = lane_width · k`.
    pub lanes: i64,
    /// Lane width [m]; highway-env uses 4 m.
    #[serde(default = "default_lane_width")]
    pub lane_width: f64,
    /// Longitudinal length of the road [m].
    #[serde(default = "default_road_length")]
    pub length: f64,
}

fn default_lane_width() -> f64 {
    4.0
}

fn default_road_length() -> f64 {
    1000.0
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    pub name: String,
    /// `P(x1, x2, t, η)`: the obstacle is `{x : P ≥ 0}` (seed eq. (2), (3));
    /// or a list of them, the obstacle then being where all are ≥ 0.
    pub expr: Exprs,
    /// This obstacle's risk bound (see `planner.bound`).
    #[serde(default)]
    pub bound: Option<BoundKind>,
    /// Per-obstacle risk bound: kept whatever `planner.delta` or a run's
    /// `--delta` is.
    #[serde(default)]
    pub delta: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    pub name: String,
    /// Lane index (0-based).
    pub lane: i64,
    /// Initial longitudinal position of the centre [m].
    pub x1: f64,
    /// Uncertain longitudinal offset added to `x1` [m].
    #[serde(default)]
    pub offset: Option<Quantity>,
    /// Speed along x1 [m/s].
    pub speed: Quantity,
    /// The time [s] at which the vehicle's centre is at `x1 + offset`
    /// (default 0): its centre is `x1 + offset + speed · (t − observed_at)`.
    /// A replanned scenario sets it to the observation's time, so the
    /// uncertainty of the speed grows from there.
    #[serde(default)]
    pub observed_at: Option<f64>,
    /// Constant acceleration along x1 from `observed_at` [m/s²] (a number
    /// or a distribution; default none). The simulator's scripted vehicles
    /// follow it in position; their reported speed stays `speed`.
    #[serde(default)]
    pub acceleration: Option<Quantity>,
    /// Length [m].
    pub length: Quantity,
    /// Width [m].
    pub width: Quantity,
    /// Speed along x2 [m/s], positive towards higher lanes (default 0): the
    /// centre's `x2` is `lane_width · lane + lateral_offset + lateral_speed ·
    /// (t − observed_at)` (a cut-in).
    #[serde(default)]
    pub lateral_speed: Option<Quantity>,
    /// The centre's `x2` at `observed_at` relative to its lane's centre [m]
    /// (default 0; a replan sets it for a vehicle observed between lanes).
    #[serde(default)]
    pub lateral_offset: Option<f64>,
    /// "box" (default: the footprints' overlap box, four half-planes),
    /// "ellipse" or "circle" (the seed's director circle).
    #[serde(default = "default_shape")]
    pub shape: VehicleShape,
    /// Per-vehicle risk bound, as for `[[obstacle]]`.
    #[serde(default)]
    pub delta: Option<f64>,
    /// This vehicle's risk bound (see `planner.bound`).
    #[serde(default)]
    pub bound: Option<BoundKind>,
}

/// One expression, or a list of them (a semi-algebraic obstacle).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Exprs {
    One(String),
    All(Vec<String>),
}

impl Exprs {
    pub fn list(&self) -> Vec<&str> {
        match self {
            Exprs::One(s) => vec![s.as_str()],
            Exprs::All(v) => v.iter().map(|s| s.as_str()).collect(),
        }
    }
}

fn default_shape() -> VehicleShape {
    VehicleShape::Box
}

/// `[sensor]`: the noise of the ego's measurements of a vehicle when it
/// replans. The measured centre `x1` is the true one plus `position_noise`
/// [m], the measured speed the true one plus `speed_noise` [m/s], each
/// drawn independently per vehicle and replan. Each is `constant`,
/// `uniform` or `normal` (so that the truth given a measurement, the
/// measurement minus the noise, is again one of them). Default: both
/// Uniform(−0.5, 0.5). `acceleration` (optional, any distribution) is the
/// uncertain future acceleration [m/s²] of an observed vehicle: a replanned
/// scenario's vehicles then move with it from the observation (their
/// obstacle polynomials become quadratic in t).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorFile {
    #[serde(default = "default_position_noise")]
    pub position_noise: Distribution,
    #[serde(default = "default_speed_noise")]
    pub speed_noise: Distribution,
    #[serde(default)]
    pub acceleration: Option<Distribution>,
}

impl Default for SensorFile {
    fn default() -> Self {
        Self {
            position_noise: default_position_noise(),
            speed_noise: default_speed_noise(),
            acceleration: None,
        }
    }
}

fn default_position_noise() -> Distribution {
    Distribution::Uniform {
        low: -0.5,
        high: 0.5,
    }
}

fn default_speed_noise() -> Distribution {
    Distribution::Uniform {
        low: -0.5,
        high: 0.5,
    }
}
