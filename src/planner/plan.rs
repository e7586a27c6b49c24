use serde::Serialize;

use super::certificate::{Certificate, Verification};
use crate::trajectory::Trajectory;

/// The outcome of planning. Not an error: every planner returns one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PlanStatus {
    /// A trajectory whose certificate passed both independent checks.
    Certified,
    /// No trajectory satisfying the constraints was found (`blocking` says where, if known).
    Infeasible,
    /// A trajectory was found but its certificate does not pass.
    NotCertified,
    /// The iteration limit was reached before convergence.
    MaxIterations,
    /// The conic solver failed.
    SolverError,
}

impl PlanStatus {
    pub fn as_str(&self) -> &'static str {
        match self {
            PlanStatus::Certified => "Certified",
            PlanStatus::Infeasible => "Infeasible",
            PlanStatus::NotCertified => "NotCertified",
            PlanStatus::MaxIterations => "MaxIterations",
            PlanStatus::SolverError => "SolverError",
        }
    }
}

/// Risk figures of one obstacle along the plan.
#[derive(Debug, Clone, Serialize)]
pub struct ObstacleReport {
    pub name: String,
    pub delta: f64,
    /// Largest Cantelli bound `Var/(Var + E²)` along the trajectory (exact).
    pub max_risk_bound: f64,
    pub max_risk_time: f64,
}

/// Where an infeasible problem is blocked.
#[derive(Debug, Clone, Serialize)]
pub struct Blocking {
    pub obstacle: String,
    pub piece: Option<usize>,
}

/// A planned trajectory with its status, figures and certificate.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    pub planner: String,
    pub status: PlanStatus,
    pub message: String,
    pub times: Vec<f64>,
    pub waypoints: Vec<[f64; 2]>,
    pub length: f64,
    pub iterations: usize,
    pub solve_time_s: f64,
    pub delta: f64,
    pub allocation: String,
    /// Whether the planner's own acceptance test passed (for `grid`: the
    /// constraints at its sample times; for `mean`: outside the mean obstacles).
    pub accepted_by_planner: bool,
    pub obstacles: Vec<ObstacleReport>,
    pub blocking: Option<Blocking>,
    pub verification: Option<Verification>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certificate: Option<Certificate>,
}

impl Plan {
    pub fn trajectory(&self) -> Trajectory {
        Trajectory {
            times: self.times.clone(),
            waypoints: self.waypoints.clone(),
        }
    }

    pub fn is_certified(&self) -> bool {
        self.status == PlanStatus::Certified
    }

    /// JSON (without the Gram matrices unless `with_certificate`).
    pub fn to_json(&self, with_certificate: bool) -> String {
        if with_certificate {
            serde_json::to_string_pretty(self).unwrap_or_default()
        } else {
            let mut p = self.clone();
            p.certificate = None;
            serde_json::to_string_pretty(&p).unwrap_or_default()
        }
    }
}
