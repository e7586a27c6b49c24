//! A whole episode's log in one call, from the scenario, the plan and the
//! episode's [`Trace`].
//!
//! [`RunLog`] holds what the logs of one run share: the road, the run's Δ,
//! each vehicle obstacle's Δ_j (the one the planner enforced, by the
//! scenario's allocation rule, [`Scenario::with_delta`]) and its risk
//! contour, and the drawings that depend on the distribution only (the
//! expected centre paths and the Δ_j-contours at the steps' times), computed
//! once and reused by every episode whose times they cover. With
//! [`RunLog::with_run_file`] they go once into the run-level file
//! ([`RunLog::write_run`]) and the episodes' files leave them out.
//! [`RunLog::write`] computes the rest per step from the trace: the Cantelli
//! risk bound of every vehicle obstacle at the ego's centre, the footprints
//! and clearances, and the events the trace knows (first footprint overlap,
//! model set entered, containment violations, episode end).

use std::path::Path;

use super::{EpisodeMeta, EpisodeWriter, Level, McapLogError, RoadGeometry};
use crate::contour::RiskContour;
use crate::obstacle::VehicleModel;
use crate::planner::Plan;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::Trace;

/// Points per logged Δ_j-contour (one per ray from the obstacle's expected
/// centre; rays that never reach the contour give none).
pub const CONTOUR_RAYS: usize = 24;

/// A vehicle obstacle as the logs draw it.
struct Drawn {
    name: String,
    /// The Δ_j the planner enforced for it.
    delta: f64,
    contour: RiskContour,
    model: VehicleModel,
}

/// The expected centre paths and Δ_j-contours at `times`.
struct OfDistribution {
    times: Vec<f64>,
    /// Per vehicle obstacle, its expected centre at each time.
    paths: Vec<Vec<[f64; 2]>>,
    /// Per time, per vehicle obstacle: the contour's boundary points.
    contours: Vec<Vec<Vec<[f64; 2]>>>,
}

impl OfDistribution {
    fn covers(&self, times: &[f64]) -> bool {
        self.times.get(..times.len()) == Some(times)
    }
}

/// Who played an episode: what the metadata says besides the scenario.
#[derive(Debug, Clone)]
pub struct EpisodeInfo<'a> {
    pub seed: u64,
    pub sample: u64,
    pub planner: &'a str,
    /// `PlanStatus` as a string, or the baseline's own status.
    pub plan_status: &'a str,
    /// The sampled parameters η, by name.
    pub eta: Vec<(String, f64)>,
}

/// An event the trace does not know (the plan's result, a fallback, a
/// collision the simulator reported), logged before the steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub t: f64,
    pub level: Level,
    pub text: String,
}

/// What the episode logs of one run (one scenario, one Δ) share.
pub struct RunLog {
    scenario_name: String,
    scenario_hash: String,
    delta: f64,
    road: Option<RoadGeometry>,
    /// Every obstacle's name (the trace names model sets by index).
    obstacles: Vec<String>,
    vehicles: Vec<Drawn>,
    of_distribution: Option<OfDistribution>,
    /// Log time of simulation time 0 \[ns since the Unix epoch\].
    time_origin_ns: u64,
    /// Whether the road, the expected paths and the contours go to the
    /// run-level file ([`RunLog::write_run`]) instead of every episode's.
    run_file: bool,
}

impl RunLog {
    /// The logs of runs of `scenario` at Δ = `delta`, with the road drawn over
    /// `road_x` = (x_min, x_max) \[m\] when the scenario has one. An error
    /// when `delta` is not a risk bound or the scenario's allocation cannot
    /// share it.
    pub fn new(scenario: &Scenario, delta: f64, road_x: (f64, f64)) -> Result<Self, ScenarioError> {
        let at_delta = scenario.with_delta(delta)?;
        let vehicles = at_delta
            .obstacles
            .iter()
            .zip(at_delta.contours())
            .filter_map(|(o, c)| {
                Some(Drawn {
                    name: o.name.clone(),
                    delta: o.delta,
                    contour: c.clone(),
                    model: o.vehicle()?.clone(),
                })
            })
            .collect();
        let road = scenario.road.as_ref().map(|r| RoadGeometry {
            lanes: u32::try_from(r.lanes).unwrap_or(u32::MAX),
            lane_width: r.lane_width,
            x_min: road_x.0,
            x_max: road_x.1,
        });
        Ok(Self {
            scenario_name: scenario.name.clone(),
            scenario_hash: format!("{:016x}", scenario.hash),
            delta: at_delta.planner.delta,
            road,
            obstacles: scenario.obstacles.iter().map(|o| o.name.clone()).collect(),
            vehicles,
            of_distribution: None,
            time_origin_ns: 0,
            run_file: false,
        })
    }

    /// The same logs with the road, the expected paths and the Δ_j-contours
    /// left out of the episodes' files, for a run that writes them once in
    /// its run-level file ([`RunLog::write_run`]).
    pub fn with_run_file(self, run_file: bool) -> Self {
        Self { run_file, ..self }
    }

    /// Writes the run-level file to `path` (replacing it): what every
    /// episode of the run shares, the road, each vehicle obstacle's expected
    /// path and its Δ_j-contour at each of `times` (an episode's step times),
    /// on the topics an episode log would use, after a `/episode/meta` with
    /// the run's seed, no planner and the plan status `"run"`.
    pub fn write_run(&mut self, path: &Path, seed: u64, times: &[f64]) -> Result<(), McapLogError> {
        if times.is_empty() {
            return Err(McapLogError::Invalid {
                path: path.to_path_buf(),
                what: "write_run",
                problem: "no step times".into(),
            });
        }
        let meta = EpisodeMeta {
            scenario_name: self.scenario_name.clone(),
            scenario_hash: self.scenario_hash.clone(),
            seed,
            sample: 0,
            planner: String::new(),
            delta: self.delta,
            plan_status: "run".into(),
            certificate_summary_json: String::new(),
            eta: Vec::new(),
            obstacle_delta: self.vehicle_deltas(),
            time_origin_ns: self.time_origin_ns,
        };
        let mut w = EpisodeWriter::create(path, &meta)?;
        self.write_shared(&mut w, times)?;
        let drawn = of_distribution(&mut self.of_distribution, &self.vehicles, times);
        for (k, &t) in times.iter().enumerate() {
            for (v, points) in self.vehicles.iter().zip(&drawn.contours[k]) {
                w.log_contour(t, &v.name, points)?;
            }
        }
        w.finish()
    }

    /// The road and the expected paths at `times`.
    fn write_shared(&mut self, w: &mut EpisodeWriter, times: &[f64]) -> Result<(), McapLogError> {
        if let Some(road) = &self.road {
            w.log_road(road)?;
        }
        let drawn = of_distribution(&mut self.of_distribution, &self.vehicles, times);
        let paths: Vec<(&str, &[[f64; 2]])> = self
            .vehicles
            .iter()
            .zip(&drawn.paths)
            .map(|(v, p)| (v.name.as_str(), &p[..times.len()]))
            .collect();
        w.log_expected_paths(&paths)
    }

    /// The same logs with simulation time 0 at `ns` nanoseconds since the
    /// Unix epoch (a campaign passes its run's start; 0 by default).
    pub fn with_time_origin(self, ns: u64) -> Self {
        Self {
            time_origin_ns: ns,
            ..self
        }
    }

    /// The run's Δ.
    pub fn delta(&self) -> f64 {
        self.delta
    }

    /// Each vehicle obstacle's name and Δ_j, in scenario order.
    pub fn vehicle_deltas(&self) -> Vec<(String, f64)> {
        self.vehicles
            .iter()
            .map(|v| (v.name.clone(), v.delta))
            .collect()
    }

    /// Writes the log of one episode to `path` (replacing it): the road,
    /// `plan` (if any, made at the first step's time), the expected paths,
    /// `events`, then every step of `trace` with its risk bounds,
    /// clearances and contours, then the events the trace records. The file
    /// is complete when this returns.
    pub fn write(
        &mut self,
        path: &Path,
        episode: &EpisodeInfo<'_>,
        plan: Option<&Plan>,
        trace: &Trace,
        events: &[Event],
    ) -> Result<(), McapLogError> {
        self.write_replanned(path, episode, plan, &[], trace, events)
    }

    /// [`EpisodeLog::write`] for an episode that replanned: each plan of
    /// `replans` (those the ego followed, in time order) is published on
    /// the plan topic again at its first knot time, just before the step
    /// at that time, so the plan a viewer shows changes over time.
    pub fn write_replanned(
        &mut self,
        path: &Path,
        episode: &EpisodeInfo<'_>,
        plan: Option<&Plan>,
        replans: &[Plan],
        trace: &Trace,
        events: &[Event],
    ) -> Result<(), McapLogError> {
        let invalid = |problem: String| McapLogError::Invalid {
            path: path.to_path_buf(),
            what: "write_episode",
            problem,
        };
        if trace.vehicle_count() != self.vehicles.len() {
            return Err(invalid(format!(
                "the trace has {} surrounding vehicles, the scenario {} vehicle obstacles",
                trace.vehicle_count(),
                self.vehicles.len()
            )));
        }
        let times = trace.times();
        let (Some(&t0), Some(&tn)) = (times.first(), times.last()) else {
            return Err(invalid("the trace has no steps".into()));
        };
        let meta = EpisodeMeta {
            scenario_name: self.scenario_name.clone(),
            scenario_hash: self.scenario_hash.clone(),
            seed: episode.seed,
            sample: episode.sample,
            planner: episode.planner.to_string(),
            delta: self.delta,
            plan_status: episode.plan_status.to_string(),
            certificate_summary_json: plan.map(certificate_summary).unwrap_or_default(),
            eta: episode.eta.clone(),
            obstacle_delta: self.vehicle_deltas(),
            time_origin_ns: self.time_origin_ns,
        };
        let mut w = EpisodeWriter::create(path, &meta)?;
        if !self.run_file {
            self.write_shared(&mut w, times)?;
        }
        if let Some(p) = plan {
            w.log_plan(t0, &p.waypoints, &p.times)?;
        }
        let n = times.len();
        for e in events {
            w.log_event(e.t, e.level, &e.text)?;
        }
        let summary = trace.summary();
        if let Some(t) = summary.first_overlap_time {
            w.log_event(t, Level::Warning, "first footprint overlap")?;
        }
        let risk = risk_bounds(&self.vehicles, trace);
        let drawn = (!self.run_file)
            .then(|| of_distribution(&mut self.of_distribution, &self.vehicles, times));
        let m = self.vehicles.len();
        let mut vehicles = Vec::with_capacity(m);
        let mut clearances = Vec::with_capacity(m);
        let mut next_replan = replans.iter().peekable();
        for (k, &t) in times.iter().enumerate() {
            while let Some(p) = next_replan.next_if(|p| p.times[0] <= t + REPLAN_TIME_SLACK) {
                w.log_plan(p.times[0], &p.waypoints, &p.times)?;
            }
            vehicles.clear();
            vehicles.extend((0..m).map(|i| {
                (
                    self.vehicles[i].name.as_str(),
                    trace.vehicle_footprint(k, i),
                )
            }));
            clearances.clear();
            clearances.extend(trace.vehicles(k).iter().map(|v| v.contact.clearance));
            let r = &risk[k * m..(k + 1) * m];
            w.log_step(t, trace.ego_footprint(k), &vehicles, r, &clearances)?;
            if let Some(drawn) = drawn {
                for (v, points) in self.vehicles.iter().zip(&drawn.contours[k]) {
                    w.log_contour(t, &v.name, points)?;
                }
            }
        }
        if let (Some(t), Some(j)) = (summary.first_model_time, summary.model_obstacle) {
            let name = self.obstacles.get(j).map_or("an obstacle", String::as_str);
            let text = format!("model set entered: the ego's centre is inside {name}");
            w.log_event(t, Level::Warning, &text)?;
        }
        for (k, &t) in times.iter().enumerate() {
            for (v, step) in self.vehicles.iter().zip(trace.vehicles(k)) {
                if step.violation() {
                    let text = format!(
                        "containment violation: footprints overlap {} outside its model set",
                        v.name
                    );
                    w.log_event(t, Level::Error, &text)?;
                }
            }
        }
        let end = format!("episode end after {} steps", n - 1);
        w.log_event(tn, Level::Info, &end)?;
        w.finish()
    }
}

/// [s] A replan made at a step's time is published with that step even if
/// the two times differ by rounding.
const REPLAN_TIME_SLACK: f64 = 1e-9;

/// The Cantelli bound of every vehicle obstacle at the ego's centre,
/// step-major (`[k·m + i]`).
fn risk_bounds(vehicles: &[Drawn], trace: &Trace) -> Vec<f64> {
    let n = trace.len();
    let (xs, ys): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|k| {
            let e = trace.ego_footprint(k);
            (e.x, e.y)
        })
        .unzip();
    let per_vehicle: Vec<Vec<f64>> = vehicles
        .iter()
        .map(|v| v.contour.bound_grid(&xs, &ys, trace.times()))
        .collect();
    (0..n)
        .flat_map(|k| per_vehicle.iter().map(move |r| r[k]))
        .collect()
}

/// The expected paths and contours of `vehicles` at `times`: those in
/// `kept` when they start with these times, else computed (and kept).
fn of_distribution<'a>(
    kept: &'a mut Option<OfDistribution>,
    vehicles: &[Drawn],
    times: &[f64],
) -> &'a OfDistribution {
    let reused = kept.take().filter(|d| d.covers(times));
    kept.insert(reused.unwrap_or_else(|| {
        OfDistribution {
            times: times.to_vec(),
            paths: vehicles
                .iter()
                .map(|v| times.iter().map(|&t| v.model.expected_centre(t)).collect())
                .collect(),
            contours: times
                .iter()
                .map(|&t| {
                    vehicles
                        .iter()
                        .map(|v| {
                            let centre = v.model.expected_centre(t);
                            let mut points = v.contour.boundary(centre, t, CONTOUR_RAYS);
                            points.retain(|p| !(p[0].is_nan() || p[1].is_nan()));
                            points
                        })
                        .collect()
                })
                .collect(),
        }
    }))
}

/// The plan's summary in the metadata: planner, status, whether it is
/// certified and accepted by its planner, length, iterations, the largest
/// risk bound per obstacle and the planner's message.
fn certificate_summary(plan: &Plan) -> String {
    let max_risk: serde_json::Map<String, serde_json::Value> = plan
        .obstacles
        .iter()
        .map(|o| (o.name.clone(), serde_json::json!(o.max_risk_bound)))
        .collect();
    serde_json::json!({
        "planner": plan.planner,
        "status": plan.status.as_str(),
        "certified": plan.is_certified(),
        "accepted_by_planner": plan.accepted_by_planner,
        "length": plan.length,
        "iterations": plan.iterations,
        "max_risk_bound": max_risk,
        "message": plan.message,
    })
    .to_string()
}
