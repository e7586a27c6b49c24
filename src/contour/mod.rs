//! Δ-risk contours (seed §4, eq. (8) static and eq. (10) dynamic): the
//! inner approximation `{x : E[P] ≤ 0, E[P]² − (1−Δ) E[P²] ≥ 0}` of the set
//! where `Prob(P(x, t, η) ≥ 0) ≤ Δ`, from the Cantelli-type bound
//! `Prob(P ≥ 0) ≤ Var[P] / (Var[P] + E[P]²)` when `E[P] < 0`.

mod boundary;
mod moment_bound;
mod risk_contour;

pub use boundary::*;
pub use moment_bound::*;
pub use risk_contour::*;
