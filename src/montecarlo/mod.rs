//! Monte Carlo validation of a planned trajectory: sample the uncertain
//! parameters η, decide exactly for each sample whether and when the
//! trajectory meets each obstacle `{x : P_j(x, t, η) ≥ 0}`, and estimate
//! with Clopper–Pearson intervals
//!
//! - the trajectory-level risk `Prob(∃ t : x(t) ∈ obstacle)` (any obstacle,
//!   and per obstacle),
//! - the pointwise risk `t ↦ Prob(x(t) ∈ obstacle_j)` on a time grid, which
//!   the planner bounds by Δ_j at every instant, with its maximum,
//! - next to it the Cantelli bound the planner certified, on the same grid.
//!
//! The contact test is exact (see [`contact`]): on each linear piece
//! `P_j(x(τ), t(τ), η)` is a univariate polynomial in τ whose maximum on
//! `[0, 1]` is found in closed form up to degree 2 and from the roots of its
//! derivative otherwise; times are never sampled.
//!
//! Sample `k` is always `CounterSampler::new(seed).sample_into(k, …)` and
//! only integer counts are summed, so results are bit-identical whatever the
//! number of threads.

mod basis;
mod binomial;
mod collision;
pub mod contact;
mod error;
mod grid;
mod interval;
mod report;
mod sampling;
mod settings;
mod stopping;
mod validate;

pub use collision::{Collision, CompiledTrajectory, Workspace};
pub use error::MonteCarloError;
pub use interval::{clopper_pearson, Estimate};
pub use report::{ObstacleRisk, PlanSummary, ValidationReport, Verdict};
pub use settings::{ValidationSettings, DEFAULT_TIME_LIMIT_S, MAX_GRID};
pub use stopping::{stopping_rule, StoppedBy};
pub use validate::{validate_plan, validate_trajectory, NO_TRAJECTORY, TIME_CHECK_SAMPLES};
