//! The highway-env loop's per-step measurements, independent of the
//! simulator's own collision code so that the harness can check it:
//! rectangle footprints ([`Footprint`]), their overlap and clearance
//! ([`contact`]), and the model-level outcome — whether the ego's centre is
//! inside an obstacle's set `{P(x, t, η) ≥ 0}` for the sampled η
//! ([`StepProbe`]); the columnar record of an episode's steps with
//! its summary ([`Trace`]); and what the ego's motion adds up to
//! ([`MotionSummary`]: time-to-collision, lateral acceleration and jerk,
//! the goal lane, the road's edges).

mod contact;
mod footprint;
mod motion;
mod probe;
mod trace;

pub use contact::{contact, Contact};
pub use footprint::Footprint;
pub use motion::{max_derivatives, time_to_collision, MotionSummary};
pub use probe::StepProbe;
pub use trace::{BodyState, EgoStep, Trace, TraceError, TraceSummary, VehicleStep};
