//! The record of one played episode, step by step, in columns.
//!
//! A [`Trace`] measures each step it records with its [`StepProbe`] and keeps
//! the states and measurements side by side, so that an episode's summary
//! ([`Trace::summary`]) and its log are read from flat arrays rather than
//! from per-step records.

use super::{Contact, Footprint, StepProbe};

/// A simulated body's state at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Centre \[m\].
    pub x: f64,
    /// Centre \[m\].
    pub y: f64,
    /// Heading \[rad\].
    pub heading: f64,
    /// Speed \[m/s\].
    pub speed: f64,
    /// The simulator's crash flag.
    pub crashed: bool,
}

/// The ego at one step: its state and the reference it tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EgoStep {
    pub state: BodyState,
    /// Where the plan (or the fallback) puts the ego at this step \[m\].
    pub reference: [f64; 2],
    /// Distance from the ego's centre to `reference` \[m\].
    pub tracking_error: f64,
}

/// A surrounding vehicle at one step: its state, its contact with the ego,
/// and whether the ego's centre is inside its model set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleStep {
    pub state: BodyState,
    pub contact: Contact,
    pub model_inside: bool,
}

impl VehicleStep {
    /// The footprints overlap while the model says "outside".
    pub fn violation(&self) -> bool {
        self.contact.overlap && !self.model_inside
    }
}

/// What an episode's steps add up to (the per-episode outcome of the
/// highway-env loop).
#[derive(Debug, Clone, PartialEq)]
pub struct TraceSummary {
    /// Per surrounding vehicle: the smallest footprint clearance \[m\]
    /// (infinite for an empty trace).
    pub min_clearance: Vec<f64>,
    /// Steps with a footprint overlap of some vehicle.
    pub overlap_steps: usize,
    /// The time of the first such step \[s\].
    pub first_overlap_time: Option<f64>,
    /// Per surrounding vehicle: the steps (indices) with a footprint
    /// overlap of that vehicle, increasing.
    pub overlap_instants: Vec<Vec<usize>>,
    /// Steps with the ego's centre inside some obstacle's model set.
    pub model_steps: usize,
    /// The first obstacle (index among all obstacles) whose model set
    /// contained the ego's centre.
    pub model_obstacle: Option<usize>,
    /// The time of the first step with the ego inside a model set \[s\].
    pub first_model_time: Option<f64>,
    /// Vehicle-steps with overlap outside the model set.
    pub violations: usize,
    /// The largest tracking error \[m\].
    pub max_tracking_error: f64,
}

/// A mistake in what was recorded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TraceError {
    #[error("{given} vehicle states for {expected} surrounding vehicles")]
    VehicleCount { given: usize, expected: usize },
    #[error("{given} vehicle sizes for {expected} vehicle obstacles")]
    SizeCount { given: usize, expected: usize },
}

/// One episode's steps: the ego, every surrounding vehicle (in scenario
/// order) and the obstacles containing the ego's centre, per step.
#[derive(Debug, Clone)]
pub struct Trace {
    probe: StepProbe,
    ego_size: [f64; 2],
    sizes: Vec<[f64; 2]>,
    t: Vec<f64>,
    ego: Vec<EgoStep>,
    /// Step-major: the vehicles of step `k` are `vehicles[k·m .. (k+1)·m]`.
    vehicles: Vec<VehicleStep>,
    /// The obstacles containing the ego's centre, all steps one after the
    /// other; those of step `k` end at `inside_end[k]`.
    inside: Vec<usize>,
    inside_end: Vec<usize>,
}

impl Trace {
    /// An empty trace for the episode `probe` measures: the ego's and the
    /// surrounding vehicles' `(length, width)` \[m\], which stay fixed.
    pub fn new(
        probe: StepProbe,
        ego_size: [f64; 2],
        sizes: Vec<[f64; 2]>,
    ) -> Result<Self, TraceError> {
        if sizes.len() != probe.vehicles() {
            return Err(TraceError::SizeCount {
                given: sizes.len(),
                expected: probe.vehicles(),
            });
        }
        Ok(Self {
            probe,
            ego_size,
            sizes,
            t: Vec::new(),
            ego: Vec::new(),
            vehicles: Vec::new(),
            inside: Vec::new(),
            inside_end: Vec::new(),
        })
    }

    /// Measures and appends the step at time `t` \[s\].
    pub fn record(
        &mut self,
        t: f64,
        ego: BodyState,
        reference: [f64; 2],
        vehicles: &[BodyState],
    ) -> Result<(), TraceError> {
        if vehicles.len() != self.sizes.len() {
            return Err(TraceError::VehicleCount {
                given: vehicles.len(),
                expected: self.sizes.len(),
            });
        }
        let ego_footprint = body_footprint(&ego, self.ego_size);
        let start = self.inside.len();
        self.probe.inside_into(t, ego.x, ego.y, &mut self.inside);
        let inside = &self.inside[start..];
        for (i, (v, size)) in vehicles.iter().zip(&self.sizes).enumerate() {
            let contact = super::contact(&ego_footprint, &body_footprint(v, *size));
            let model_inside = inside
                .binary_search(&self.probe.vehicle_obstacle(i))
                .is_ok();
            self.vehicles.push(VehicleStep {
                state: *v,
                contact,
                model_inside,
            });
        }
        self.inside_end.push(self.inside.len());
        self.t.push(t);
        self.ego.push(EgoStep {
            state: ego,
            reference,
            tracking_error: (ego.x - reference[0]).hypot(ego.y - reference[1]),
        });
        Ok(())
    }

    /// Recorded steps.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Surrounding vehicles per step.
    pub fn vehicle_count(&self) -> usize {
        self.sizes.len()
    }

    /// The ego's `(length, width)` \[m\].
    pub fn ego_size(&self) -> [f64; 2] {
        self.ego_size
    }

    /// Each surrounding vehicle's `(length, width)` \[m\].
    pub fn sizes(&self) -> &[[f64; 2]] {
        &self.sizes
    }

    /// The times of the steps \[s\].
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// The ego at step `k`.
    pub fn ego(&self, k: usize) -> &EgoStep {
        &self.ego[k]
    }

    /// The surrounding vehicles at step `k`, in scenario order.
    pub fn vehicles(&self, k: usize) -> &[VehicleStep] {
        let m = self.sizes.len();
        &self.vehicles[k * m..(k + 1) * m]
    }

    /// The obstacles (indices among all obstacles, increasing) whose model
    /// set contains the ego's centre at step `k`.
    pub fn inside(&self, k: usize) -> &[usize] {
        let start = if k == 0 { 0 } else { self.inside_end[k - 1] };
        &self.inside[start..self.inside_end[k]]
    }

    /// The ego's footprint at step `k`.
    pub fn ego_footprint(&self, k: usize) -> Footprint {
        body_footprint(&self.ego[k].state, self.ego_size)
    }

    /// Surrounding vehicle `i`'s footprint at step `k`.
    pub fn vehicle_footprint(&self, k: usize, i: usize) -> Footprint {
        body_footprint(&self.vehicles(k)[i].state, self.sizes[i])
    }

    /// The episode's outcome, from every recorded step.
    pub fn summary(&self) -> TraceSummary {
        let mut s = TraceSummary {
            min_clearance: vec![f64::INFINITY; self.sizes.len()],
            overlap_steps: 0,
            first_overlap_time: None,
            overlap_instants: vec![Vec::new(); self.sizes.len()],
            model_steps: 0,
            model_obstacle: None,
            first_model_time: None,
            violations: 0,
            max_tracking_error: f64::NEG_INFINITY,
        };
        for k in 0..self.len() {
            let vehicles = self.vehicles(k);
            for (i, v) in vehicles.iter().enumerate() {
                s.min_clearance[i] = s.min_clearance[i].min(v.contact.clearance);
                if v.contact.overlap {
                    s.overlap_instants[i].push(k);
                }
            }
            if vehicles.iter().any(|v| v.contact.overlap) {
                s.overlap_steps += 1;
                s.first_overlap_time.get_or_insert(self.t[k]);
            }
            if let Some(&first) = self.inside(k).first() {
                s.model_steps += 1;
                s.model_obstacle.get_or_insert(first);
                s.first_model_time.get_or_insert(self.t[k]);
            }
            s.violations += vehicles.iter().filter(|v| v.violation()).count();
            s.max_tracking_error = s.max_tracking_error.max(self.ego[k].tracking_error);
        }
        s
    }
}

fn body_footprint(b: &BodyState, [length, width]: [f64; 2]) -> Footprint {
    Footprint {
        x: b.x,
        y: b.y,
        heading: b.heading,
        length,
        width,
    }
}
