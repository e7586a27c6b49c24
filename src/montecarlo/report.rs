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
    pub cantelli_max: f64,
    /// The first grid time where the Cantelli bound is largest.
    pub cantelli_max_time: f64,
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
    /// `cantelli[j][g]`: the Cantelli bound of obstacle j at `(x(t_g), t_g)`.
    pub cantelli: Vec<Vec<f64>>,
    pub stopped_by: StoppedBy,
}
