//! The stopping rule, checked between batches on the trajectory-level risk.

use serde::{Deserialize, Serialize};

use super::{Estimate, ValidationSettings};

/// Which rule ended a validation run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StoppedBy {
    /// The upper confidence bound of the trajectory-level risk fell below
    /// `settings.stop_below`.
    BelowTarget,
    /// The half-width of the trajectory-level interval fell below
    /// `settings.half_width`.
    HalfWidth,
    /// `settings.samples` samples were drawn.
    MaxSamples,
    /// The wall-clock budget `settings.time_limit_s` was spent first: the
    /// report holds the samples drawn until then (`0 .. samples`, not
    /// necessarily a whole number of batches), and its intervals are those
    /// of these samples. Checked after the rules above.
    TimeLimit,
}

impl StoppedBy {
    /// The name in reports: `below_target`, `half_width`, `max_samples` or
    /// `time_limit` (as serialised).
    pub fn as_str(&self) -> &'static str {
        match self {
            StoppedBy::BelowTarget => "below_target",
            StoppedBy::HalfWidth => "half_width",
            StoppedBy::MaxSamples => "max_samples",
            StoppedBy::TimeLimit => "time_limit",
        }
    }
}

/// The rule that stops the run after a batch with trajectory-level
/// estimate `risk`, if any, in the order: target Δ, half-width, sample limit.
///
/// Checking an interval after every batch and stopping on it is a
/// sequential test: the stopped interval's coverage is then not exactly
/// the nominal confidence.
pub fn stopping_rule(settings: &ValidationSettings, risk: &Estimate) -> Option<StoppedBy> {
    if settings.stop_below.is_some_and(|d| risk.hi < d) {
        Some(StoppedBy::BelowTarget)
    } else if settings.half_width.is_some_and(|e| risk.half_width() < e) {
        Some(StoppedBy::HalfWidth)
    } else if risk.n >= settings.samples {
        Some(StoppedBy::MaxSamples)
    } else {
        None
    }
}
