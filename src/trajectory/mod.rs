//! Piecewise-linear continuous-time trajectories (seed eq. (6)) and the one
//! check that waypoints and times form one (`check.rs`).

mod check;
mod piecewise;

pub use check::TrajectoryError;
pub use piecewise::*;
