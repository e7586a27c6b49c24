//! The scenario the ego plans from when it replans at time `t`
//! (receding-horizon replanning): built from what the ego observes, never
//! from the sampled truth, and compiled through the same validation as a
//! file ([`Scenario::replanned`]).
//!
//! The rules, each from the scenario `S` replanned:
//! - **horizon** `[t, t + (S.tf − S.t0)]`, in the episode's absolute time;
//! - **ego**: starts at its current position with its current 2-D velocity
//!   (`ego.velocity`, so `limits.velocity_change_max` holds for the first
//!   piece against it, checked by the limits check of every plan);
//! - **goal**: the same goal lane; its `goal_x1` window is moved by the ego's
//!   progress `x1(t) − S.ego.start[0]`, so the window stands to the ego as it
//!   stood to its start (a point goal is moved the same way along x1);
//! - **each vehicle** at its observation at `t`: centre
//!   `x1_obs + offset + speed · (t' − t)` with `offset = −position noise`
//!   and `speed = speed_obs − speed noise` (the truth given the measurement),
//!   lane the observed one, and its observed `x2` kept as `lateral_offset`
//!   from that lane's centre (a cut-in is replanned from where it is); length
//!   and width keep their prior; with
//!   `[sensor] acceleration`, plus `acceleration · (t' − t)²/2`.

use std::path::PathBuf;
use std::sync::Arc;

use super::file::{ScenarioFile, SensorFile, VehicleFile};
use super::{Goal, Scenario, ScenarioError};
use crate::obstacle::Quantity;
use crate::uncertainty::{CounterSampler, Distribution};

/// What the ego's sensor measures of one vehicle at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// The vehicle's name in the scenario.
    pub name: String,
    /// Centre `[x1, x2]` [m].
    pub position: [f64; 2],
    /// Speed along x1 [m/s].
    pub speed: f64,
}

/// The ego's state and its observations at the replanning time.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanState {
    /// [s] The replanning time (absolute, the episode's clock).
    pub t: f64,
    /// The ego's centre [m].
    pub ego_position: [f64; 2],
    /// The ego's velocity `[v1, v2]` [m/s].
    pub ego_velocity: [f64; 2],
    /// One observation per vehicle of the scenario.
    pub observations: Vec<Observation>,
}

/// The compiled `[sensor]` table: the noise distributions of a measured
/// centre `x1` [m] and speed [m/s] ([`SensorFile`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    pub position_noise: Distribution,
    pub speed_noise: Distribution,
    /// The observed vehicles' uncertain future acceleration [m/s²], if any.
    pub acceleration: Option<Distribution>,
}

impl Default for Sensor {
    fn default() -> Self {
        let f = SensorFile::default();
        Self {
            position_noise: f.position_noise,
            speed_noise: f.speed_noise,
            acceleration: f.acceleration,
        }
    }
}

impl Sensor {
    /// Checks `[sensor]` (each noise `constant`, `uniform` or `normal`, with
    /// valid parameters), pushing one problem per bad field.
    pub(super) fn compile(f: Option<&SensorFile>, problems: &mut Vec<String>) -> Self {
        let f = f.cloned().unwrap_or_default();
        for (field, d) in [
            ("position_noise", f.position_noise),
            ("speed_noise", f.speed_noise),
        ] {
            for p in d.problems() {
                problems.push(format!("sensor.{field}: {p}"));
            }
            if negated(d).is_none() {
                problems.push(format!(
                    "sensor.{field} = {}: expected a constant, uniform or normal distribution",
                    d.describe()
                ));
            }
        }
        if let Some(d) = f.acceleration {
            for p in d.problems() {
                problems.push(format!("sensor.acceleration: {p}"));
            }
        }
        Self {
            position_noise: f.position_noise,
            speed_noise: f.speed_noise,
            acceleration: f.acceleration,
        }
    }
}

/// `−X` for a noise `X` (None for the kinds not closed under negation).
fn negated(d: Distribution) -> Option<Distribution> {
    match d {
        Distribution::Constant { value } => Some(Distribution::Constant { value: -value }),
        Distribution::Uniform { low, high } => Some(Distribution::Uniform {
            low: -high,
            high: -low,
        }),
        Distribution::Normal { mean, std } => Some(Distribution::Normal { mean: -mean, std }),
        Distribution::Beta { .. } | Distribution::Gamma { .. } => None,
    }
}

/// `c − X` for a measurement `c` and its noise `X`, as a vehicle quantity.
fn truth_given(measured: f64, noise: Distribution) -> Quantity {
    match negated(noise) {
        Some(Distribution::Constant { value }) => Quantity::Fixed(measured + value),
        Some(Distribution::Uniform { low, high }) => Quantity::Uncertain(Distribution::Uniform {
            low: measured + low,
            high: measured + high,
        }),
        Some(Distribution::Normal { mean, std }) => Quantity::Uncertain(Distribution::Normal {
            mean: measured + mean,
            std,
        }),
        // `Sensor::compile` refuses the other kinds.
        _ => Quantity::Fixed(measured),
    }
}

/// Salt of the replans' noise stream (kept apart from the episodes' η).
const OBSERVATION_SALT: u64 = 0x0B5E_12FE_D5EE_D000;

impl Scenario {
    /// The noisy observations of the true vehicle states `truth` at replan
    /// `index` of sample `k` of `seed`: each centre's `x1` plus a draw of
    /// `[sensor] position_noise`, each speed plus one of `speed_noise`
    /// (`x2` exact), drawn from a generator keyed by `(seed, k, index)`
    /// alone, in the order of `truth`: the same whoever computes them.
    pub fn observe(
        &self,
        seed: u64,
        k: u64,
        index: u64,
        truth: &[Observation],
    ) -> Vec<Observation> {
        let key = seed ^ OBSERVATION_SALT.wrapping_mul(index.wrapping_add(1));
        let mut rng = CounterSampler::new(key).rng(k);
        truth
            .iter()
            .map(|o| {
                let dx = self.sensor.position_noise.sample(&mut rng);
                let dv = self.sensor.speed_noise.sample(&mut rng);
                Observation {
                    name: o.name.clone(),
                    position: [o.position[0] + dx, o.position[1]],
                    speed: o.speed + dv,
                }
            })
            .collect()
    }

    /// The scenario the ego plans from at `state.t` (see the module doc):
    /// this scenario's file with the horizon, the ego and the vehicles
    /// replaced, compiled and validated as a file is (every problem named
    /// by its field; the vehicles' by `observations`).
    pub fn replanned(&self, state: &ReplanState) -> Result<Scenario, ScenarioError> {
        let t = state.t;
        let path = PathBuf::from(format!("{} (replanned at t = {t} s)", self.path.display()));
        let invalid = |problems: Vec<String>| ScenarioError::Invalid {
            path: path.clone(),
            problems,
        };
        let mut problems = Vec::new();
        let finite = |what: &str, v: &[f64], problems: &mut Vec<String>| {
            if v.iter().any(|x| !x.is_finite()) {
                problems.push(format!("{what} = {v:?}: expected finite numbers"));
            }
        };
        finite("t", &[t], &mut problems);
        finite("ego_position", &state.ego_position, &mut problems);
        finite("ego_velocity", &state.ego_velocity, &mut problems);
        let mut f: ScenarioFile = (*self.source.0).clone();
        for (i, v) in f.vehicles.iter().enumerate() {
            let seen: Vec<&Observation> = state
                .observations
                .iter()
                .filter(|o| o.name == v.name)
                .collect();
            match seen.as_slice() {
                [o] => {
                    let at = format!("observations[{i}] '{}'", v.name);
                    finite(&format!("{at}.position"), &o.position, &mut problems);
                    finite(&format!("{at}.speed"), &[o.speed], &mut problems);
                }
                [] => problems.push(format!("observations: none of vehicle '{}'", v.name)),
                _ => problems.push(format!(
                    "observations: {} of vehicle '{}', expected one",
                    seen.len(),
                    v.name
                )),
            }
        }
        for o in &state.observations {
            if !f.vehicles.iter().any(|v| v.name == o.name) {
                problems.push(format!(
                    "observations: '{}' is not a vehicle of the scenario",
                    o.name
                ));
            }
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }

        let length = self.tf - self.t0;
        f.horizon.t0 = t;
        f.horizon.tf = t + length;
        let progress = state.ego_position[0] - self.ego.start[0];
        f.ego.start = state.ego_position;
        f.ego.velocity = Some(state.ego_velocity);
        f.ego.speed = Some(state.ego_velocity[0]);
        match self.ego.goal {
            Goal::Lane { x1_min, x1_max, .. } => {
                f.ego.goal_x1 = Some([x1_min + progress, x1_max + progress]);
            }
            Goal::Point([g1, g2]) => f.ego.goal = Some([g1 + progress, g2]),
        }
        let lane_of = |x2: f64| self.lane_of(x2).map(|l| l as i64);
        let lane_width = f.road.as_ref().map(|r| r.lane_width);
        for v in f.vehicles.iter_mut() {
            let o = state
                .observations
                .iter()
                .find(|o| o.name == v.name)
                .expect("checked above");
            let lane = lane_of(o.position[1]).unwrap_or(v.lane);
            // the observed x2, as the lane's centre and the offset from it
            let lateral_offset = lane_width.map(|w| o.position[1] - w * lane as f64);
            *v = VehicleFile {
                lane,
                lateral_offset,
                x1: o.position[0],
                observed_at: Some(t),
                offset: Some(truth_given(0.0, self.sensor.position_noise)),
                speed: truth_given(o.speed, self.sensor.speed_noise),
                acceleration: self.sensor.acceleration.map(|d| match d {
                    Distribution::Constant { value } => Quantity::Fixed(value),
                    d => Quantity::Uncertain(d),
                }),
                ..v.clone()
            };
        }
        // Declared parameters and `[[obstacle]]`s stay as they are.
        let text =
            toml::to_string(&f).map_err(|e| invalid(vec![format!("replanned file: {e}")]))?;
        super::compile::compile(f, &path, super::load::fnv1a(text.as_bytes()))
    }
}

/// The file a scenario was compiled from, kept for [`Scenario::replanned`]
/// (equal whatever it holds: two scenarios with equal compiled fields are
/// the same scenario).
#[derive(Debug, Clone)]
pub struct Source(pub(super) Arc<ScenarioFile>);

impl PartialEq for Source {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
