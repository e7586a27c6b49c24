//! The planning time budget (`PlanOptions::time_limit`): a budget that runs
//! out gives the status `TimeLimit`, never a hang.

mod common;
use common::scenario;

use std::time::{Duration, Instant};

use deltalane::planner::verify::verify;
use deltalane::planner::{plan, Plan, PlanOptions, PlanStatus, PlannerKind, DEFAULT_TIME_LIMIT};

fn with_budget(budget: Duration) -> PlanOptions {
    PlanOptions {
        time_limit: budget,
        ..PlanOptions::default()
    }
}

#[test]
fn the_default_budget_is_a_minute() {
    assert_eq!(PlanOptions::default().time_limit, DEFAULT_TIME_LIMIT);
    assert_eq!(DEFAULT_TIME_LIMIT, Duration::from_secs(60));
}

#[test]
fn a_tiny_budget_stops_the_scp_iterations_with_time_limit() {
    // No start of the highway scenario keeps every contour, so it needs SCP
    // iterations: with the default budget it is certified after some, with
    // 1 µs it stops before the first. (Where a start is already feasible,
    // e.g. Example C's detours, that start is certified and returned.)
    // Under the seed's Cantelli bound with the vehicles as ellipses.
    let text = std::fs::read_to_string("scenarios/highway_lane_change.toml")
        .unwrap()
        .replace("segments = 6", "segments = 6\nbound = \"cantelli\"")
        .replace("[[vehicle]]", "[[vehicle]]\nshape = \"ellipse\"");
    let sc = deltalane::scenario::Scenario::from_toml_str(
        &text,
        std::path::Path::new("scenarios/highway_lane_change.toml"),
    )
    .unwrap();
    let full = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(full.status, PlanStatus::Certified, "{}", full.message);
    assert!(full.iterations > 0);
    let t = Instant::now();
    let p = plan(
        &sc,
        PlannerKind::Sos,
        &with_budget(Duration::from_micros(1)),
    );
    assert_eq!(p.status, PlanStatus::TimeLimit, "{}", p.message);
    assert_eq!(p.iterations, 0);
    assert!(p.message.contains("time limit"), "{}", p.message);
    assert!(t.elapsed() < Duration::from_secs_f64(full.solve_time_s + 5.0));
    // Saved and re-verified, it is what it states: not certified.
    let saved = Plan::from_json(&p.to_json(true), "plan.json").unwrap();
    let r = verify(&saved, &sc);
    assert!(r.verified(), "{:?}", r.problems);
    assert_eq!(r.checked_status, Some(PlanStatus::NotCertified));
}

#[test]
fn a_tiny_budget_stops_the_rrt_sampling_with_time_limit() {
    let sc = scenario("highway_lane_change.toml");
    let p = plan(
        &sc,
        PlannerKind::RrtSos,
        &with_budget(Duration::from_micros(1)),
    );
    assert_eq!(p.status, PlanStatus::TimeLimit, "{}", p.message);
    assert!(p.certificate.is_none());
    assert!(verify(&p, &sc).verified(), "{:?}", verify(&p, &sc).problems);
}
