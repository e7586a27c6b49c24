//! How Δ is shared between obstacles: an obstacle's own `delta` in the file
//! is kept by every allocation and by `Scenario::with_delta`; the others
//! share the scenario's Δ (`per_obstacle`: Δ each; `total`: an even share
//! of what the overrides leave).

use std::path::Path;

use deltalane::planner::{plan, PlanOptions, PlanStatus, PlannerKind};
use deltalane::scenario::{Delta, Scenario, ScenarioError};

fn shipped(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap()
}

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml_str(text, Path::new("scenarios/own_delta.toml"))
}

/// `scenarios/example_c.toml` (Δ = 0.1) with its obstacle declared at Δ = 0.01.
fn example_c_own_delta() -> String {
    shipped("example_c.toml").replace("name = \"disk\"\n", "name = \"disk\"\ndelta = 0.01\n")
}

/// Example C with a second, unbounded disk further out, and `extra` lines in `[planner]`.
fn two_disks(extra: &str) -> String {
    format!(
        "{}[[obstacle]]\nname = \"far\"\nexpr = \"eta1^2 - (x1 - 5)^2 - x2^2\"\n",
        example_c_own_delta().replace("segments = 2\n", &format!("segments = 2\n{extra}"))
    )
}

fn deltas(sc: &Scenario) -> Vec<(String, f64)> {
    sc.obstacles
        .iter()
        .map(|o| (o.name.clone(), o.delta))
        .collect()
}

/// The safety bug this pins down: `with_delta` re-allocated Δ by its own
/// copy of the rule and planned the obstacle declared at 0.01 at 0.3 (the
/// plan came back Certified with a risk bound of 0.2999 on it).
#[test]
fn with_delta_keeps_an_obstacles_own_delta() {
    let sc = load(&example_c_own_delta()).unwrap();
    assert_eq!(deltas(&sc), [("disk".to_string(), 0.01)]);
    let at = sc.with_delta(0.3).unwrap();
    assert_eq!(at.planner.delta, 0.3);
    assert_eq!(deltas(&at), [("disk".to_string(), 0.01)]);

    let p = plan(&at, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    assert_eq!(p.obstacles[0].delta, 0.01);
    assert!(
        p.obstacles[0].max_risk_bound <= 0.01 + 1e-9,
        "{}",
        p.obstacles[0].max_risk_bound
    );
}

#[test]
fn per_obstacle_gives_the_others_the_scenarios_delta() {
    let sc = load(&two_disks("")).unwrap();
    assert_eq!(deltas(&sc), [("disk".into(), 0.01), ("far".into(), 0.1)]);
    let at = sc.with_delta(0.3).unwrap();
    assert_eq!(deltas(&at), [("disk".into(), 0.01), ("far".into(), 0.3)]);
}

#[test]
fn total_shares_what_the_overrides_leave() {
    let sc = load(&two_disks("allocation = \"total\"\n")).unwrap();
    // Δ = 0.1, disk keeps 0.01, far gets 0.1 − 0.01.
    assert_eq!(sc.obstacles[0].delta, 0.01);
    assert!(
        (sc.obstacles[1].delta - 0.09).abs() < 1e-15,
        "{:?}",
        deltas(&sc)
    );
    let at = sc.with_delta(0.3).unwrap();
    assert_eq!(at.obstacles[0].delta, 0.01);
    assert!((at.obstacles[1].delta - 0.29).abs() < 1e-15);

    // Without overrides: Δ / n each, as before.
    let even = load(&two_disks("allocation = \"total\"\n").replace("delta = 0.01\n", "")).unwrap();
    assert_eq!(even.obstacles[0].delta, 0.05);
    assert_eq!(even.obstacles[1].delta, 0.05);
}

#[test]
fn total_refuses_overrides_that_use_up_delta() {
    let text = two_disks("allocation = \"total\"\n").replace("delta = 0.01\n", "delta = 0.2\n");
    let e = load(&text).unwrap_err().to_string();
    assert!(e.starts_with("scenarios/own_delta.toml"), "{e}");
    assert!(
        e.contains("planner.allocation = \"total\": the obstacles' own delta ('disk' 0.2) sum to 0.2, leaving nothing of Δ = 0.1 for the 1 other obstacle(s)"),
        "{e}"
    );
    // The same through with_delta: Δ = 0.01 leaves nothing for 'far'.
    let sc = load(&two_disks("allocation = \"total\"\n")).unwrap();
    let e = sc.with_delta(0.01).unwrap_err().to_string();
    assert!(
        e.contains("with delta = 0.01") && e.contains("'disk' 0.01"),
        "{e}"
    );
}

#[test]
fn a_vehicles_own_delta_is_kept_too() {
    let text = shipped("highway_lane_change.toml").replace(
        "name = \"leader\"          # slower vehicle ahead in the ego's lane",
        "name = \"leader\"\ndelta = 0.01",
    );
    let sc = load(&text).unwrap().with_delta(0.2).unwrap();
    assert_eq!(
        deltas(&sc),
        [
            ("leader".into(), 0.01),
            ("follower".into(), 0.2),
            ("ahead".into(), 0.2)
        ]
    );
}

#[test]
fn delta_is_checked_in_one_place() {
    for bad in [0.0, 1.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
        let e = Delta::new(bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("delta = {bad:?}: expected a number in (0, 1)")
        );
    }
    assert_eq!(Delta::new(0.05).unwrap().get(), 0.05);
    let sc = load(&example_c_own_delta()).unwrap();
    let e = sc.with_delta(f64::NAN).unwrap_err().to_string();
    assert!(
        e.contains("delta = NaN: expected a number in (0, 1)"),
        "{e}"
    );
    let e = load(&example_c_own_delta().replace("delta = 0.01", "delta = 1.0")).unwrap_err();
    assert!(
        e.to_string()
            .contains("obstacle[0] 'disk'.delta = 1.0: expected a number in (0, 1)"),
        "{e}"
    );
}
