//! Certifying any trajectory, whoever planned it: the same certificate,
//! limits check and status as a trajectory of the built-in planners, through
//! the one path that sets them (`finish_plan`).

use super::verify::MAX_PIECES;
use super::{finish_plan, Contours, Plan};
use crate::scenario::Scenario;
use crate::trajectory::{Trajectory, TrajectoryError};

/// The planner name of a plan made by [`certify_trajectory`] (a front end
/// names it after the planner that made the trajectory).
pub const EXTERNAL: &str = "external";

/// Relative tolerance on the trajectory's first and last knot times against
/// the scenario's horizon.
const HORIZON_TOL: f64 = 1e-9;

/// Certifies `traj` against `sc`'s Δ-contours and limits: a [`Plan`] whose
/// status is `Certified` or `NotCertified` and whose certificate,
/// verification and risk figures are those the planners compute. The
/// trajectory must be one (`Trajectory::check`), span the scenario's horizon
/// `[t0, tf]` and have at most [`MAX_PIECES`] pieces.
pub fn certify_trajectory(sc: &Scenario, traj: Trajectory) -> Result<Plan, TrajectoryError> {
    traj.check()?;
    let pieces = traj.times.len() - 1;
    if pieces > MAX_PIECES {
        return Err(TrajectoryError {
            field: "times",
            problem: format!("{pieces} pieces: expected at most {MAX_PIECES}"),
        });
    }
    let (first, last) = (traj.times[0], traj.times[pieces]);
    let near = |a: f64, b: f64| (a - b).abs() <= HORIZON_TOL * a.abs().max(b.abs()).max(1.0);
    if !near(first, sc.t0) || !near(last, sc.tf) {
        return Err(TrajectoryError {
            field: "times",
            problem: format!(
                "times run from {first} to {last}: expected the scenario's horizon [{}, {}]",
                sc.t0, sc.tf
            ),
        });
    }
    Ok(finish_plan(sc, &Contours::of(sc), EXTERNAL, traj, true, 0))
}
