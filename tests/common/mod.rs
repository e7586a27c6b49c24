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
