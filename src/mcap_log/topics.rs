//! Channel topics of an episode log; the per-obstacle ones end in the
//! obstacle's or vehicle's name.

/// Episode metadata ([`super::EpisodeMeta`]), logged once at `t = 0`.
pub const META: &str = "/episode/meta";
/// Lane boundaries, logged once at `t = 0`.
pub const ROAD: &str = "/world/road";
/// The planned trajectory.
pub const PLAN: &str = "/world/plan";
/// The ego vehicle's outline.
pub const EGO: &str = "/world/ego";
/// Prefix of the surrounding vehicles' outlines.
pub const VEHICLES: &str = "/world/vehicles";
/// Prefix of the expected obstacle paths.
pub const EXPECTED_PATHS: &str = "/world/expected_paths";
/// Prefix of the Δ-contour samples.
pub const CONTOURS: &str = "/world/contours";
/// Prefix of the Cantelli risk bound per obstacle.
pub const RISK_BOUND: &str = "/metrics/risk_bound";
/// Prefix of the footprint clearance per obstacle.
pub const CLEARANCE: &str = "/metrics/clearance";
/// The risk bound Δ, logged at every step as a reference series; also the
/// prefix of each obstacle's Δ_j when some differ from Δ.
pub const DELTA: &str = "/metrics/delta";
/// The vehicles as `foxglove.SceneUpdate` cubes (entity ids `ego` and the
/// vehicles' names), at every step.
pub const SCENE_VEHICLES: &str = "/scene/vehicles";
/// The lane lines as `foxglove.SceneUpdate` lines, at `t = 0`.
pub const SCENE_ROAD: &str = "/scene/road";
/// The plan as a `foxglove.SceneUpdate` line, when it is made.
pub const SCENE_PLAN: &str = "/scene/plan";
/// The Δ_j-contours as `foxglove.SceneUpdate` closed lines (entity ids
/// `contour <obstacle>`), at each time they are drawn.
pub const SCENE_CONTOURS: &str = "/scene/contours";
/// The plan's waypoints as `foxglove.PosesInFrame`, when it is made.
pub const PLAN_POSES: &str = "/plan/poses";
/// `foxglove.FrameTransform` from [`super::FRAME_ID`] to [`super::EGO_FRAME_ID`], at every step.
pub const TF: &str = "/tf";
/// Episode events.
pub const EVENTS: &str = "/events";

/// `prefix/name`, with characters that would split or break a topic
/// (`/`, whitespace, control characters) replaced by `_`.
pub fn child(prefix: &str, name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c == '/' || c.is_whitespace() || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    let clean = if clean.is_empty() { "_".into() } else { clean };
    format!("{prefix}/{clean}")
}
