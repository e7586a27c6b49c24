//! [`validate_trajectory`]: batches of samples until a stopping rule holds,
//! then the report.

use std::time::{Duration, Instant};

use super::collision::CompiledTrajectory;
use super::grid::TimeGrid;
use super::sampling::{count_samples, Counts};
use super::{
    stopping_rule, Estimate, MonteCarloError, ObstacleRisk, PlanSummary, StoppedBy,
    ValidationReport, ValidationSettings,
};
use crate::planner::{Plan, PlanStatus};
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;

/// The most samples drawn between two readings of the clock when the run
/// has a wall-clock budget.
pub const TIME_CHECK_SAMPLES: u64 = 16_384;

/// Estimates the risks of `traj` in `scenario` by sampling the parameters η
/// (sample `k` of `settings.seed`, `k = 0, 1, …`) and testing every sample
/// exactly: the trajectory-level risk (any obstacle, any time) and per
/// obstacle, the pointwise risk curve on the grid times with its maximum,
/// and the Cantelli bound curve, each probability with its
/// Clopper–Pearson interval. Samples are drawn in batches of
/// `settings.batch` until a stopping rule holds (see [`StoppedBy`]), or
/// until the wall-clock budget `settings.time_limit_s` (counted from the
/// call) is spent.
///
/// The report is bit-identical for a given seed and settings whatever the
/// number of rayon threads, unless the budget ends the run.
pub fn validate_trajectory(
    scenario: &Scenario,
    traj: &Trajectory,
    settings: &ValidationSettings,
) -> Result<ValidationReport, MonteCarloError> {
    let started = Instant::now();
    settings.validate()?;
    // A budget too large for a `Duration` is no limit.
    let budget = settings
        .time_limit_s
        .and_then(|s| Duration::try_from_secs_f64(s).ok());
    let over_budget = || budget.is_some_and(|b| started.elapsed() >= b);
    let compiled = CompiledTrajectory::new(scenario, traj)?;
    let grid = TimeGrid::new(traj, settings.grid);
    let mut counts = Counts::zero(compiled.obstacles(), grid.len());
    // Without early stopping the batch boundaries cannot change the result
    // (integer counts), so the samples are processed in one pass.
    let step = if settings.stops_early() {
        settings.batch
    } else {
        settings.samples
    };
    // Under a budget a batch is drawn in slices, so that a large batch
    // cannot outrun the clock.
    let slice = match budget {
        Some(_) => step.min(TIME_CHECK_SAMPLES),
        None => step,
    };
    let stopped_by = 'run: loop {
        let end = counts.n.saturating_add(step).min(settings.samples);
        while counts.n < end {
            let start = counts.n;
            let stop = start.saturating_add(slice).min(end);
            counts.merge(&count_samples(&compiled, &grid, settings.seed, start..stop));
            if counts.n < end && over_budget() {
                break 'run StoppedBy::TimeLimit;
            }
        }
        let risk = Estimate::new(counts.any, counts.n, settings.confidence);
        if let Some(rule) = stopping_rule(settings, &risk) {
            break rule;
        }
        if over_budget() {
            break StoppedBy::TimeLimit;
        }
    };
    Ok(build_report(
        scenario, traj, settings, &grid, &counts, stopped_by,
    ))
}

/// Plan statuses that carry no trajectory to validate.
pub const NO_TRAJECTORY: [PlanStatus; 2] = [PlanStatus::Infeasible, PlanStatus::SolverError];

/// [`validate_trajectory`] of a plan's trajectory, after checking that the
/// plan holds one and was made for the scenario's obstacles. Each obstacle
/// is compared with the Δ it was planned with; the report records the plan
/// (`source`: the file it was read from, if any).
pub fn validate_plan(
    scenario: &Scenario,
    plan: &Plan,
    source: Option<&str>,
    settings: &ValidationSettings,
) -> Result<ValidationReport, MonteCarloError> {
    if NO_TRAJECTORY.contains(&plan.status) {
        return Err(MonteCarloError::Plan {
            problem: format!(
                "the plan is {}: it holds no trajectory to validate ({})",
                plan.status.as_str(),
                plan.message
            ),
        });
    }
    let names: Vec<&str> = scenario.obstacles.iter().map(|o| o.name.as_str()).collect();
    let planned: Vec<&str> = plan.obstacles.iter().map(|o| o.name.as_str()).collect();
    if !planned.is_empty() && planned != names {
        return Err(MonteCarloError::Plan {
            problem: format!(
                "made for the obstacles {planned:?}, but scenario '{}' has {names:?}",
                scenario.name
            ),
        });
    }
    let traj = plan.trajectory();
    traj.check().map_err(MonteCarloError::PlanTrajectory)?;
    // The bounds are those the plan was made with: the scenario at the plan's Δ.
    let at_delta;
    let scenario = if plan.delta == scenario.planner.delta {
        scenario
    } else {
        at_delta = scenario
            .with_delta(plan.delta)
            .map_err(|e| MonteCarloError::Plan {
                problem: format!("its Δ = {}: {e}", plan.delta),
            })?;
        &at_delta
    };
    // … and at the plan's own Δ_j, when it chose them (`allocation = "total"`).
    let at_chosen = crate::planner::verify::chosen_deltas(plan, scenario)
        .map_err(|problem| MonteCarloError::Plan { problem })?;
    let scenario = at_chosen.as_ref().unwrap_or(scenario);
    let mut report = validate_trajectory(scenario, &traj, settings)?;
    for (o, p) in report.per_obstacle.iter_mut().zip(&plan.obstacles) {
        o.delta = p.delta;
    }
    report.plan = Some(PlanSummary {
        planner: plan.planner.clone(),
        status: plan.status.as_str().to_string(),
        delta: plan.delta,
        length: plan.length,
        allocation: plan.allocation,
        source: source.map(str::to_string),
    });
    Ok(report)
}

fn build_report(
    scenario: &Scenario,
    traj: &Trajectory,
    settings: &ValidationSettings,
    grid: &TimeGrid,
    counts: &Counts,
    stopped_by: StoppedBy,
) -> ValidationReport {
    let (n, conf) = (counts.n, settings.confidence);
    let n_grid = grid.len();
    let positions: Vec<[f64; 2]> = grid.times.iter().map(|&t| traj.position(t)).collect();
    let mut per_obstacle = Vec::with_capacity(scenario.obstacles.len());
    let (mut pointwise, mut pointwise_lo, mut pointwise_hi, mut bounds) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (j, o) in scenario.obstacles.iter().enumerate() {
        let hits = &counts.pointwise[j * n_grid..(j + 1) * n_grid];
        let curve: Vec<Estimate> = hits.iter().map(|&h| Estimate::new(h, n, conf)).collect();
        let contour = &scenario.contours()[j];
        let bound: Vec<f64> = grid
            .times
            .iter()
            .zip(&positions)
            .map(|(&t, &x)| contour.bound_at(x, t))
            .collect();
        let g_pw = first_argmax(hits.iter().map(|&h| h as f64));
        let g_ca = first_argmax(bound.iter().copied());
        per_obstacle.push(ObstacleRisk {
            name: o.name.clone(),
            delta: o.delta,
            trajectory_risk: Estimate::new(counts.per_obstacle[j], n, conf),
            pointwise_max: curve[g_pw],
            pointwise_max_time: grid.times[g_pw],
            bound_max: bound[g_ca],
            bound_max_time: grid.times[g_ca],
        });
        pointwise.push(curve.iter().map(|e| e.p).collect());
        pointwise_lo.push(curve.iter().map(|e| e.lo).collect());
        pointwise_hi.push(curve.iter().map(|e| e.hi).collect());
        bounds.push(bound);
    }
    ValidationReport {
        settings: settings.clone(),
        samples: n,
        trajectory_risk: Estimate::new(counts.any, n, conf),
        per_obstacle,
        grid_times: grid.times.clone(),
        pointwise,
        pointwise_lo,
        pointwise_hi,
        bound: bounds,
        stopped_by,
        scenario: scenario.name.clone(),
        plan: None,
    }
}

/// Index of the first largest value (0 for an empty sequence; NaN never wins).
fn first_argmax(values: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, v) in values.enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}
