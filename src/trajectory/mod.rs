//! Piecewise-linear continuous-time trajectories (seed eq. (6)) and the one
//! check that waypoints and times form one (`check.rs`), and the parts of a
//! piece constraints are certified on (`span.rs`).

mod check;
mod piecewise;
mod span;

pub use check::TrajectoryError;
pub use piecewise::*;
pub use span::Span;
