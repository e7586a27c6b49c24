//! # deltalane
//!
//! Risk-bounded lane-change planning under uncertain obstacles, after the
//! method of the seed paper (`Trajectory Planning in Complex Environments for
//! Static and Moving Obstacles`, referred to as "seed" with its equation
//! numbers).
//!
//! An obstacle is `{x : P(x, t, η) ≥ 0}` with independent uncertain
//! parameters η of known distributions. For a risk bound Δ the planner looks
//! for a piecewise-linear trajectory `x(t)` (eq. (6)) of least length
//! (eq. (11a)) such that for every obstacle and **every** `t ∈ [t0, tf]`
//!
//! ```text
//!   −E[P](x(t), t) ≥ 0   and   E[P]²(x(t), t) − (1−Δ) E[P²](x(t), t) ≥ 0,
//! ```
//!
//! the inner approximation of the Δ-risk contour (eq. (8), (10)), which
//! implies `Prob(x(t) ∈ obstacle) ≤ Δ` by the Cantelli bound. Each
//! constraint composed with a linear piece is a univariate polynomial whose
//! non-negativity on the piece is certified by sum of squares.
//!
//! The data flow, one module per stage:
//! [`scenario`] → [`uncertainty`] and [`obstacle`] (moments) → [`contour`] → planner → Monte Carlo → [`sim`] (per-step measurements of
//! the highway-env loop) → [`mcap_log`].

// Index loops follow the maths (coefficient k, axis a, piece i); negated
// comparisons like `!(x > 0.0)` deliberately reject NaN as well.
#![allow(
    clippy::needless_range_loop,
    clippy::neg_cmp_op_on_partial_ord,
    clippy::module_inception
)]

pub mod contour;
pub mod mcap_log;
pub mod montecarlo;
pub mod obstacle;
pub mod planner;
pub mod poly;
pub mod scenario;
pub mod sim;
pub mod trajectory;
pub mod uncertainty;

#[cfg(feature = "python")]
mod python;
