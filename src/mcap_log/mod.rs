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
//! Everything spatial is in the frame [`FRAME_ID`] (`"world"`, metres, `x`
//! along the road, `y` across it, `z = 0`); `/tf` places the ego's frame
//! [`EGO_FRAME_ID`] in it at every step. Every log time (and message stamp)
//! is [`EpisodeMeta::time_origin_ns`] (nanoseconds since the Unix epoch; a
//! campaign uses its run's start) plus the simulation time `t`. Point clouds
//! carry `x`, `y` as float64 (float32 for contours), `z` as float32 (Rerun
//! draws a cloud only with all three) and an RGBA colour per point; each
//! surrounding vehicle has one colour ([`VEHICLE_PALETTE`]) in every channel.
//! Every schema is protobuf (Foxglove's) or ROS 2 `.msg` with CDR, so the
//! standard decoders of Foxglove and of the `mcap` packages read every
//! message. The channels (see [`topics`]):
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/episode/meta` | `deltalane_msgs/msg/EpisodeMeta` (ROS 2, CDR) | [`EpisodeMeta`], also the MCAP metadata record `episode` |
//! | `/world/road` | `foxglove.PointCloud` | lane boundaries (optional, [`EpisodeWriter::log_road`]) |
//! | `/world/plan` | `foxglove.PointCloud` | the planned trajectory, sampled, fields `t` and `knot` |
//! | `/world/expected_paths/<obstacle>` | `foxglove.PointCloud` | expected obstacle centre path |
//! | `/world/ego`, `/world/vehicles/<name>` | `foxglove.PointCloud` | footprint outlines at every step (points at most [`OUTLINE_SPACING`] apart) |
//! | `/world/contours/<obstacle>` | `foxglove.PointCloud` | samples of the obstacle's Δ_j-contour at the current time |
//! | `/scene/vehicles` | `foxglove.SceneUpdate` | a cube per vehicle (ids `ego` and the names), rotated by its heading, at every step |
//! | `/scene/road`, `/scene/plan` | `foxglove.SceneUpdate` | lane lines and the plan as lines |
//! | `/plan/poses` | `foxglove.PosesInFrame` | the plan's waypoints, each heading along its piece |
//! | `/tf` | `foxglove.FrameTransform` | `world` → `ego` at every step |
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
