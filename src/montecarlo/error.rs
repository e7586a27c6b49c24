//! Errors of the Monte Carlo validator, each naming what is wrong and what
//! is expected instead.

use crate::trajectory::TrajectoryError;

/// Why a validation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MonteCarloError {
    /// A field of [`super::ValidationSettings`] is out of range.
    #[error("settings.{field} = {value}: expected {expected}")]
    Setting {
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// The trajectory cannot be validated.
    #[error("trajectory.{field}: {problem}")]
    Trajectory {
        field: &'static str,
        problem: String,
    },
    /// The plan cannot be validated in this scenario.
    #[error("plan: {problem}")]
    Plan { problem: String },
    /// The plan's waypoints and times are not a trajectory.
    #[error("plan.{0}")]
    PlanTrajectory(TrajectoryError),
    /// The scenario's obstacles or parameters do not fit together.
    #[error("scenario: {problem}")]
    Scenario { problem: String },
    /// A parameter vector η of the wrong length was given.
    #[error("eta has {found} values: expected one per scenario parameter, {expected}")]
    EtaLength { expected: usize, found: usize },
    /// An obstacle index past the end.
    #[error("obstacle index {index}: expected an index below {count}")]
    ObstacleIndex { index: usize, count: usize },
}

impl From<TrajectoryError> for MonteCarloError {
    fn from(e: TrajectoryError) -> Self {
        MonteCarloError::Trajectory {
            field: e.field,
            problem: e.problem,
        }
    }
}
