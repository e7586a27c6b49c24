//! Polynomials: a sparse multivariate type over indexed variables
//! ([`Poly`]), a parser for obstacle expressions written as in the seed
//! ([`parse_expr`]), and dense univariate polynomials with exact minimisation
//! on an interval ([`UPoly`]), and the shifted Chebyshev basis on `[0, 1]`
//! that the SOS certificates use ([`chebyshev`]). The limits on expressions
//! are in [`limits`].
//!
//! Variable indices are fixed by the caller; for obstacles the convention is
//! [`X1`], [`X2`], [`T`] followed by the declared uncertain parameters.

pub mod chebyshev;
pub mod limits;
mod multivariate;
mod parse;
mod univariate;

pub use multivariate::*;
pub use parse::*;
pub use univariate::*;

/// Index of the longitudinal position `x1`.
pub const X1: usize = 0;
/// Index of the lateral position `x2`.
pub const X2: usize = 1;
/// Index of time `t`.
pub const T: usize = 2;
/// Index of the first uncertain parameter.
pub const FIRST_PARAM: usize = 3;
