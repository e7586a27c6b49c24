//! Uncertain parameters η: independent scalar random variables with known
//! distributions, their exact raw moments (seed §4.1, Example A and B) and
//! seeded, counter-based sampling.

mod distribution;
mod sampler;

pub use distribution::*;
pub use sampler::*;
