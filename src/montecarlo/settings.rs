//! Settings of one Monte Carlo validation run.

use serde::{Deserialize, Serialize};

use super::MonteCarloError;
use crate::scenario::Delta;

/// Largest accepted number of grid times for the pointwise risk curve.
pub const MAX_GRID: usize = 1_000_000;

/// The default wall-clock budget of one validation run [s].
pub const DEFAULT_TIME_LIMIT_S: f64 = 600.0;

/// How a trajectory is validated by sampling the uncertain parameters.
///
/// Samples are processed in batches of `batch` (batch `b` holds samples
/// `b·batch .. (b+1)·batch`); after each batch the optional stopping rules
/// are checked on the trajectory-level risk, and the run ends at `samples`
/// at the latest, or earlier once its wall-clock budget `time_limit_s` is
/// spent (see [`super::StoppedBy::TimeLimit`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationSettings {
    /// The largest number of samples N (≥ 1).
    pub samples: u64,
    /// Seed of the counter-based sampler: sample `k` depends on `(seed, k)` only.
    pub seed: u64,
    /// Two-sided confidence level of every Clopper–Pearson interval, in (0, 1).
    pub confidence: f64,
    /// Number of equally spaced times of the pointwise risk curve (≥ 2),
    /// from the trajectory's first to its last knot time.
    pub grid: usize,
    /// Samples per batch (≥ 1); the stopping rules are checked between batches.
    pub batch: u64,
    /// Stop once the upper confidence bound of the trajectory-level risk is
    /// below this target Δ, in (0, 1).
    pub stop_below: Option<f64>,
    /// Stop once the half-width of the trajectory-level interval is below
    /// this ε, in (0, 0.5].
    pub half_width: Option<f64>,
    /// Wall-clock budget of the run [s], finite and > 0, or `None` for no
    /// limit. The clock is read between slices of at most
    /// [`TIME_CHECK_SAMPLES`](super::TIME_CHECK_SAMPLES) samples; once the
    /// budget is spent the run stops with the samples drawn so far (at
    /// least one slice). A report without the field had no limit.
    #[serde(default)]
    pub time_limit_s: Option<f64>,
}

impl Default for ValidationSettings {
    /// One million samples, seed 0, 95 % intervals, 101 grid times,
    /// batches of 4096, no early stopping, a budget of
    /// [`DEFAULT_TIME_LIMIT_S`] (600 s).
    fn default() -> Self {
        Self {
            samples: 1_000_000,
            seed: 0,
            confidence: 0.95,
            grid: 101,
            batch: 4096,
            stop_below: None,
            half_width: None,
            time_limit_s: Some(DEFAULT_TIME_LIMIT_S),
        }
    }
}

impl ValidationSettings {
    /// Checks every field; the first one out of range is reported with the
    /// range it must be in.
    pub fn validate(&self) -> Result<(), MonteCarloError> {
        let bad = |field: &'static str, value: String, expected: &'static str| {
            Err(MonteCarloError::Setting {
                field,
                value,
                expected,
            })
        };
        if self.samples == 0 {
            return bad("samples", self.samples.to_string(), "at least 1 sample");
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return bad(
                "confidence",
                format!("{:?}", self.confidence),
                "a confidence level strictly between 0 and 1, e.g. 0.95",
            );
        }
        if !(2..=MAX_GRID).contains(&self.grid) {
            return bad(
                "grid",
                self.grid.to_string(),
                "from 2 to 1000000 grid times",
            );
        }
        if self.batch == 0 {
            return bad(
                "batch",
                self.batch.to_string(),
                "at least 1 sample per batch",
            );
        }
        if let Some(d) = self.stop_below {
            if Delta::new(d).is_err() {
                return bad("stop_below", format!("{d:?}"), Delta::EXPECTED);
            }
        }
        if let Some(e) = self.half_width {
            if !(e > 0.0 && e <= 0.5) {
                return bad("half_width", format!("{e:?}"), "a half-width in (0, 0.5]");
            }
        }
        if let Some(s) = self.time_limit_s {
            if !(s > 0.0 && s.is_finite()) {
                return bad(
                    "time_limit_s",
                    format!("{s:?}"),
                    "a finite wall-clock budget in seconds > 0, or none",
                );
            }
        }
        Ok(())
    }

    /// Whether a rule other than the sample limit can end the run early.
    pub fn stops_early(&self) -> bool {
        self.stop_below.is_some() || self.half_width.is_some() || self.time_limit_s.is_some()
    }
}
