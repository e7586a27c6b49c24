//! The one check that a list of waypoints and knot times is a
//! piecewise-linear trajectory (seed eq. (6)): used by the Monte Carlo
//! validator and by the Python bindings, whatever the trajectory's source.

use super::Trajectory;

/// Why waypoints and times are not a trajectory: the field (`waypoints` or
/// `times`) and what is wrong, with what is expected instead.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {problem}")]
pub struct TrajectoryError {
    pub field: &'static str,
    pub problem: String,
}

impl Trajectory {
    /// Checks that the trajectory has at least two finite waypoints, one
    /// finite time per waypoint and strictly increasing times; the first
    /// problem found names the waypoint or time.
    pub fn check(&self) -> Result<(), TrajectoryError> {
        let bad = |field: &'static str, problem: String| Err(TrajectoryError { field, problem });
        let (n, m) = (self.waypoints.len(), self.times.len());
        if n < 2 {
            return bad(
                "waypoints",
                format!("{n} waypoints: expected at least 2 waypoints (one piece)"),
            );
        }
        if m != n {
            return bad(
                "times",
                format!("{m} values for {n} waypoints: expected one time per waypoint"),
            );
        }
        if let Some((i, w)) = self
            .waypoints
            .iter()
            .enumerate()
            .find(|(_, w)| !(w[0].is_finite() && w[1].is_finite()))
        {
            return bad(
                "waypoints",
                format!("waypoint {i} = {w:?}: expected finite coordinates"),
            );
        }
        if let Some(i) = self.times.iter().position(|t| !t.is_finite()) {
            return bad(
                "times",
                format!("time {i} = {}: expected a finite time", self.times[i]),
            );
        }
        // All finite by now, so `<=` is the negation of `>`.
        if let Some(i) = self.times.windows(2).position(|w| w[1] <= w[0]) {
            return bad(
                "times",
                format!(
                    "times {i} and {} are {} and {}: expected strictly increasing times",
                    i + 1,
                    self.times[i],
                    self.times[i + 1]
                ),
            );
        }
        Ok(())
    }
}
