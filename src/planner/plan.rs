use serde::{Deserialize, Deserializer, Serialize};

use super::certificate::{Certificate, Verification};
use crate::trajectory::Trajectory;

/// The outcome of planning. Not an error: every planner returns one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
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
    /// The wall-clock budget (`PlanOptions::time_limit`) ran out.
    TimeLimit,
}

impl PlanStatus {
    pub const ALL: [PlanStatus; 6] = [
        PlanStatus::Certified,
        PlanStatus::Infeasible,
        PlanStatus::NotCertified,
        PlanStatus::MaxIterations,
        PlanStatus::SolverError,
        PlanStatus::TimeLimit,
    ];

    pub fn as_str(&self) -> &'static str {
        match self {
            PlanStatus::Certified => "Certified",
            PlanStatus::Infeasible => "Infeasible",
            PlanStatus::NotCertified => "NotCertified",
            PlanStatus::MaxIterations => "MaxIterations",
            PlanStatus::SolverError => "SolverError",
            PlanStatus::TimeLimit => "TimeLimit",
        }
    }
}

/// Risk figures of one obstacle along the plan.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ObstacleReport {
    pub name: String,
    pub delta: f64,
    /// Largest Cantelli bound `Var/(Var + E²)` along the trajectory (exact).
    #[serde(deserialize_with = "nullable_f64")]
    pub max_risk_bound: f64,
    pub max_risk_time: f64,
}

/// Where an infeasible problem is blocked.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Blocking {
    pub obstacle: String,
    pub piece: Option<usize>,
}

/// A planned trajectory with its status, figures and certificate.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certificate: Option<Certificate>,
    /// `Scenario::hash` (FNV-1a of the scenario file's text) of the scenario
    /// the plan was made for; absent in plans written before it was recorded.
    #[serde(default)]
    pub scenario_hash: Option<u64>,
}

/// A plan file that cannot be read as a plan.
#[derive(Debug, thiserror::Error)]
#[error("{source_name}: not a plan ({reason})")]
pub struct PlanFileError {
    pub source_name: String,
    pub reason: String,
}

/// `f64` fields that JSON writes as `null` when they are not finite
/// (serde_json's rule) read back as NaN.
pub(crate) fn nullable_f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// As [`nullable_f64`], for lists.
pub(crate) fn nullable_f64s<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|x| x.unwrap_or(f64::NAN))
        .collect())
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

    /// Reads a plan written by [`Plan::to_json`] (with or without its
    /// certificate); `source_name` names the input in the error.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self, PlanFileError> {
        serde_json::from_str(text).map_err(|e| PlanFileError {
            source_name: source_name.to_string(),
            reason: e.to_string(),
        })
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
