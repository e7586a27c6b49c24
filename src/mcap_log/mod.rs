//! MCAP episode logs: one self-contained `.mcap` file per simulated episode,
//! written with standard schemas so that Rerun, Foxglove and the `mcap`
//! tools read them without anything from this crate.
//!
//! [`RunLog::write`] writes a whole episode in one call, from the scenario,
//! the plan and the episode's trace; [`EpisodeWriter`] writes zstd-compressed chunks of about 64 KiB, each
//! closed at a step boundary and handed to the OS at once, and finishes the
//! file (summary, indexes, footer) when the episode ends. A run killed at any
//! moment (SIGKILL included) thus loses at most the episode in progress,
//! which is left truncated: an MCAP reader recovers its complete chunks
//! (`deltalane logs check`, `rerun mcap convert --recover`).
//!
//! Everything spatial is in one frame, [`FRAME_ID`] (`"world"`, metres, `x`
//! along the road, `y` across it, `z = 0`), and every log time is the
//! episode's simulation time `t` in nanoseconds. Point clouds carry `x`, `y`
//! as float64, `z` as float32 (Rerun draws a cloud only with all three) and
//! an RGBA colour per point. The channels (see [`topics`]):
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/episode/meta` | JSON (`deltalane.EpisodeMeta`) | [`EpisodeMeta`], also the MCAP metadata record `episode` |
//! | `/world/road` | `foxglove.PointCloud` | lane boundaries (optional, [`EpisodeWriter::log_road`]) |
//! | `/world/plan` | `foxglove.PointCloud` | the planned trajectory, sampled, fields `t` and `knot` |
//! | `/world/expected_paths/<obstacle>` | `foxglove.PointCloud` | expected obstacle centre path |
//! | `/world/ego`, `/world/vehicles/<name>` | `foxglove.PointCloud` | footprint outlines at every step (points at most [`OUTLINE_SPACING`] apart) |
//! | `/world/contours/<obstacle>` | `foxglove.PointCloud` | samples of the obstacle's Δ_j-contour at the current time |
//! | `/metrics/risk_bound/<obstacle>` | `std_msgs/msg/Float64MultiArray` | Cantelli risk bound |
//! | `/metrics/clearance/<obstacle>` | `std_msgs/msg/Float64MultiArray` | footprint clearance \[m\] |
//! | `/metrics/delta` | `std_msgs/msg/Float64MultiArray` | the risk bound Δ (reference series) |
//! | `/metrics/delta/<obstacle>` | `std_msgs/msg/Float64MultiArray` | the obstacle's Δ_j, only when some Δ_j differs from Δ (`allocation = "total"`, an obstacle's own `delta`) |
//! | `/events` | `foxglove.Log` | plan result, collisions, fallbacks |

mod cdr;
mod channels;
mod chunks;
mod episode;
mod error;
mod level;
mod meta;
mod pointcloud;
mod scene;
pub mod topics;
mod writer;

pub use crate::sim::Footprint;
pub use episode::{EpisodeInfo, Event, RunLog, CONTOUR_RAYS};
pub use error::McapLogError;
pub use level::Level;
pub use meta::{EpisodeMeta, RoadGeometry};
pub use writer::{EpisodeWriter, OUTLINE_SPACING, VEHICLE_PALETTE};

/// The frame of reference of every spatial message.
pub const FRAME_ID: &str = "world";
/// The ego's frame (`/tf` places it in [`FRAME_ID`] at every step), for
/// views that follow the ego.
pub const EGO_FRAME_ID: &str = "ego";
