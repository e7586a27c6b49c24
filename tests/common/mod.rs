//! Shared by the integration tests.

use std::path::Path;

use deltalane::scenario::Scenario;

/// A scenario shipped in `scenarios/`, loaded and validated.
pub fn scenario(name: &str) -> Scenario {
    Scenario::load(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap()
}

/// The shipped highway lane change with one more vehicle, listed first:
/// `name` in `lane` at `x1` (m) and `speed` (m/s), offset Uniform ±1 m,
/// 5 m long and 2 m wide.
#[allow(dead_code)]
pub fn highway_with_vehicle(name: &str, lane: u32, x1: f64, speed: f64) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/highway_lane_change.toml");
    let highway = std::fs::read_to_string(&path).unwrap();
    let i = highway.find("[[vehicle]]").unwrap();
    let text = format!(
        "{}[[vehicle]]\nname = \"{name}\"\nlane = {lane}\nx1 = {x1:?}\nspeed = {speed:?}\noffset = {{ dist = \"uniform\", low = -1.0, high = 1.0 }}\nlength = 5.0\nwidth = 2.0\n\n{}",
        &highway[..i],
        &highway[i..]
    );
    Scenario::from_toml_str(&text, &path).unwrap()
}
