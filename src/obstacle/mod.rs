//! Uncertain polynomial obstacles `{x : P(x, t, η) ≥ 0}` (seed eq. (2), (3))
//! and their exact moment polynomials `E[P]`, `E[P²]` in `(x1, x2, t)`.

mod moments;
mod obstacle;

pub use moments::*;
pub use obstacle::*;
