//! Piecewise-linear continuous-time trajectories (seed eq. (6)).

mod piecewise;

pub use piecewise::*;
