//! Uncertain polynomial obstacles `{x : P(x, t, η) ≥ 0}` (seed eq. (2), (3)),
//! their exact moment polynomials `E[P]`, `E[P²]` in `(x1, x2, t)`, and the
//! vehicle obstacle model that `[[vehicle]]` tables compile into.

mod moments;
mod obstacle;
mod quantity;
mod vehicle;

pub use moments::*;
pub use obstacle::*;
pub use quantity::*;
pub use vehicle::*;
