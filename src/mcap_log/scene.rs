//! `foxglove.SceneUpdate`, `foxglove.PosesInFrame` and
//! `foxglove.FrameTransform` messages: the vehicles as cubes with their pose
//! and size, lines (lane lines, the plan), the plan's waypoints as poses, and
//! the transform from the world frame to the ego's.

use foxglove::messages::line_primitive::Type as LineType;
use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, LinePrimitive, Point3, Pose, PosesInFrame, Quaternion,
    SceneEntity, SceneUpdate, Timestamp, Vector3,
};

use super::{Footprint, EGO_FRAME_ID, FRAME_ID};

/// Height of the drawn vehicle cubes \[m\] (footprints are 2-D).
pub(crate) const VEHICLE_HEIGHT: f64 = 1.5;

fn color(rgba: [u8; 4]) -> Color {
    let c = |v: u8| v as f64 / 255.0;
    Color {
        r: c(rgba[0]),
        g: c(rgba[1]),
        b: c(rgba[2]),
        a: c(rgba[3]),
    }
}

/// The rotation by `heading` about `z`.
fn yaw(heading: f64) -> Quaternion {
    let (s, c) = (0.5 * heading).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

fn entity(stamp: Timestamp, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp),
        frame_id: FRAME_ID.to_string(),
        id: id.to_string(),
        ..Default::default()
    }
}

/// Sets `update` to one cube per vehicle, `(entity id, footprint, colour)`:
/// centred on the footprint at half [`VEHICLE_HEIGHT`], rotated by its
/// heading. The entities of the previous step are reused (the ids, frames and
/// vectors stay allocated): this runs at every step.
pub(crate) fn set_vehicles<'a>(
    update: &mut SceneUpdate,
    stamp: Timestamp,
    items: impl Iterator<Item = (&'a str, Footprint, [u8; 4])>,
) {
    let mut n = 0;
    for (id, f, rgba) in items {
        if update.entities.len() == n {
            update.entities.push(entity(stamp, id));
        }
        let e = &mut update.entities[n];
        if e.id != id {
            e.id.clear();
            e.id.push_str(id);
        }
        e.timestamp = Some(stamp);
        let cube = CubePrimitive {
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: f.x,
                    y: f.y,
                    z: 0.5 * VEHICLE_HEIGHT,
                }),
                orientation: Some(yaw(f.heading)),
            }),
            size: Some(Vector3 {
                x: f.length,
                y: f.width,
                z: VEHICLE_HEIGHT,
            }),
            color: Some(color(rgba)),
        };
        e.cubes.clear();
        e.cubes.push(cube);
        n += 1;
    }
    update.entities.truncate(n);
}

/// One entity `id` of polylines at `z = 0` (closed when `closed`).
pub(crate) fn lines(
    stamp: Timestamp,
    id: &str,
    polylines: &[Vec<[f64; 2]>],
    rgba: [u8; 4],
    thickness: f64,
    closed: bool,
) -> SceneUpdate {
    let kind = if closed {
        LineType::LineLoop
    } else {
        LineType::LineStrip
    };
    let lines = polylines
        .iter()
        .map(|points| LinePrimitive {
            r#type: kind as i32,
            pose: Some(Pose {
                position: Some(Vector3::default()),
                orientation: Some(yaw(0.0)),
            }),
            thickness,
            scale_invariant: false,
            points: points
                .iter()
                .map(|p| Point3 {
                    x: p[0],
                    y: p[1],
                    z: 0.0,
                })
                .collect(),
            color: Some(color(rgba)),
            colors: Vec::new(),
            indices: Vec::new(),
        })
        .collect();
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            lines,
            ..entity(stamp, id)
        }],
    }
}

/// The pose of the ego frame in the world frame: the ego's centre, rotated
/// by its heading.
pub(crate) fn ego_transform(stamp: Timestamp, ego: Footprint) -> FrameTransform {
    FrameTransform {
        timestamp: Some(stamp),
        parent_frame_id: FRAME_ID.to_string(),
        child_frame_id: EGO_FRAME_ID.to_string(),
        translation: Some(Vector3 {
            x: ego.x,
            y: ego.y,
            z: 0.0,
        }),
        rotation: Some(yaw(ego.heading)),
    }
}

/// The waypoints as poses in the world frame, each heading along the piece
/// it starts (the last along the piece it ends).
pub(crate) fn waypoint_poses(stamp: Timestamp, waypoints: &[[f64; 2]]) -> PosesInFrame {
    let heading = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
    let poses = waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let h = match (waypoints.get(i + 1), i.checked_sub(1)) {
                (Some(&b), _) => heading(*w, b),
                (None, Some(j)) => heading(waypoints[j], *w),
                (None, None) => 0.0,
            };
            Pose {
                position: Some(Vector3 {
                    x: w[0],
                    y: w[1],
                    z: 0.0,
                }),
                orientation: Some(yaw(h)),
            }
        })
        .collect();
    PosesInFrame {
        timestamp: Some(stamp),
        frame_id: FRAME_ID.to_string(),
        poses,
    }
}
