//! Scenario files: one TOML file per scenario (see the README for an
//! annotated example). [`Scenario::load`] parses, validates (reporting every
//! problem it finds at once) and compiles a file into uncertain polynomial
//! obstacles.

mod check;
mod compile;
mod delta;
mod error;
mod file;
mod load;
mod replan;

pub use delta::*;
pub use error::*;
pub use file::*;
pub use load::*;
pub use replan::{Observation, ReplanState, Sensor, Source};
