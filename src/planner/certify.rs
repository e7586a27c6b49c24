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

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::planner::{plan, PlanOptions, PlanStatus, PlannerKind};

    fn highway() -> Scenario {
        let text = include_str!("../../scenarios/highway_lane_change.toml");
        Scenario::from_toml_str(text, Path::new("highway_lane_change.toml")).unwrap()
    }

    #[test]
    fn a_planned_trajectory_gets_the_planners_certificate() {
        let sc = highway();
        for kind in [PlannerKind::Sos, PlannerKind::Mean] {
            let p = plan(&sc, kind, &PlanOptions::default());
            let c = certify_trajectory(&sc, p.trajectory()).unwrap();
            assert_eq!(c.planner, EXTERNAL);
            // Everything but what only the planner knows is the same, bit for bit.
            let c = Plan {
                planner: p.planner.clone(),
                iterations: p.iterations,
                solve_time_s: p.solve_time_s,
                accepted_by_planner: p.accepted_by_planner,
                ..c
            };
            assert!(c == p, "{} differs", kind.as_str());
        }
    }

    #[test]
    fn a_trajectory_through_the_leader_is_not_certified() {
        let sc = highway();
        let traj = Trajectory {
            times: vec![sc.t0, sc.tf],
            waypoints: vec![sc.ego.start, [35.0 + 18.0 * sc.tf, 0.0]],
        };
        let c = certify_trajectory(&sc, traj).unwrap();
        assert_eq!(c.status, PlanStatus::NotCertified);
        assert!(c.obstacles.iter().any(|o| o.max_risk_bound > o.delta));
    }

    #[test]
    fn a_trajectory_off_the_horizon_or_broken_is_refused() {
        let sc = highway();
        let short = Trajectory {
            times: vec![sc.t0, sc.tf / 2.0],
            waypoints: vec![sc.ego.start, [50.0, 0.0]],
        };
        let e = certify_trajectory(&sc, short).unwrap_err();
        assert_eq!(e.field, "times");
        assert!(e.problem.contains("horizon"), "{e}");
        let broken = Trajectory {
            times: vec![sc.t0, sc.tf],
            waypoints: vec![sc.ego.start],
        };
        assert_eq!(
            certify_trajectory(&sc, broken).unwrap_err().field,
            "waypoints"
        );
    }
}
