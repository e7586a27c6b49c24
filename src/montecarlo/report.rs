//! The result of validating one trajectory.

use serde::{Deserialize, Serialize};

use super::{Estimate, StoppedBy, ValidationSettings};

/// The risk of one obstacle along the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleRisk {
    pub name: String,
    /// The risk bound Δ_j the obstacle was planned with.
    pub delta: f64,
    /// `Prob(x(t) ∈ obstacle at some t)`.
    pub trajectory_risk: Estimate,
    /// The largest pointwise risk `Prob(x(t_g) ∈ obstacle)` over the grid
    /// times; its interval holds for that grid time alone (not simultaneously
    /// for the whole curve).
    pub pointwise_max: Estimate,
    /// The first grid time where the pointwise risk is largest.
    pub pointwise_max_time: f64,
    /// The largest Cantelli bound `Var[P] / (Var[P] + E[P]²)` over the grid.
    pub bound_max: f64,
    /// The first grid time where the Cantelli bound is largest.
    pub bound_max_time: f64,
}

/// Monte Carlo estimates for one trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationReport {
    /// The settings of the run.
    pub settings: ValidationSettings,
    /// Samples drawn (samples `0 .. samples` of the seed).
    pub samples: u64,
    /// `Prob(x(t) ∈ some obstacle at some t)`.
    pub trajectory_risk: Estimate,
    pub per_obstacle: Vec<ObstacleRisk>,
    /// The grid times of the pointwise curves.
    pub grid_times: Vec<f64>,
    /// `pointwise[j][g]`: estimated `Prob(x(t_g) ∈ obstacle j)`.
    pub pointwise: Vec<Vec<f64>>,
    /// Clopper–Pearson bounds of `pointwise[j][g]`.
    pub pointwise_lo: Vec<Vec<f64>>,
    pub pointwise_hi: Vec<Vec<f64>>,
    /// `bound[j][g]`: obstacle j's bound (the one it is planned with) at `(x(t_g), t_g)`.
    pub bound: Vec<Vec<f64>>,
    pub stopped_by: StoppedBy,
    /// The scenario's name.
    #[serde(default)]
    pub scenario: String,
    /// The validated plan, or `None` for bare waypoints.
    #[serde(default)]
    pub plan: Option<PlanSummary>,
}

/// What a report records of the plan it validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    pub planner: String,
    pub status: String,
    pub delta: f64,
    pub length: f64,
    pub allocation: crate::scenario::Allocation,
    /// The plan file the plan was read from, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// An obstacle's pointwise risk against its Δ, from the Clopper–Pearson
/// interval of the largest pointwise estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The upper confidence bound is ≤ Δ at every grid time.
    Ok,
    /// The lower confidence bound exceeds Δ at some grid time.
    Violated,
    /// Neither: Δ lies inside the interval.
    Inconclusive,
}

impl Verdict {
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Ok => "ok",
            Verdict::Violated => "violated",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

impl ObstacleRisk {
    /// The pointwise risk against Δ (see [`Verdict`]).
    pub fn verdict(&self) -> Verdict {
        if self.pointwise_max.hi <= self.delta {
            Verdict::Ok
        } else if self.pointwise_max.lo > self.delta {
            Verdict::Violated
        } else {
            Verdict::Inconclusive
        }
    }
}

impl ValidationReport {
    /// Whether every obstacle's verdict is [`Verdict::Ok`].
    pub fn ok(&self) -> bool {
        self.per_obstacle.iter().all(|o| o.verdict() == Verdict::Ok)
    }

    /// The risks of the obstacle called `name`.
    pub fn obstacle(&self, name: &str) -> Option<&ObstacleRisk> {
        self.per_obstacle.iter().find(|o| o.name == name)
    }
}
