//! `[ego] tracking_margin` m: the tube around the plan that the certificate
//! covers. The vehicle obstacles' ego extents grow by 2m per axis and
//! `limits.x2` shrinks by m, so any ego whose centre stays within m of a
//! certified plan (heading within `heading_max`) is covered: its footprint
//! overlaps a vehicle only when the planned point is in the model set.

mod common;

use std::path::Path;

use deltalane::planner::{plan, verify::verify, PlanOptions, PlanStatus, PlannerKind};
use deltalane::scenario::Scenario;
use deltalane::uncertainty::CounterSampler;
use rand::RngExt;

fn text(file: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(file),
    )
    .unwrap()
}

/// The highway scenario with `tracking_margin = margin` (a TOML literal).
fn with_margin(margin: &str) -> String {
    text("highway_lane_change.toml").replace(
        "heading_max = 0.15",
        &format!("tracking_margin = {margin}\nheading_max = 0.15"),
    )
}

fn load(text: &str) -> Result<Scenario, deltalane::scenario::ScenarioError> {
    Scenario::from_toml_str(text, Path::new("scenarios/tube.toml"))
}

/// Separating-axis test for two rectangles (centre, half-extents, heading).
fn rects_overlap(c1: [f64; 2], h1: [f64; 2], th1: f64, c2: [f64; 2], h2: [f64; 2]) -> bool {
    let axes = |th: f64| [[th.cos(), th.sin()], [-th.sin(), th.cos()]];
    let (a1, a2) = (axes(th1), axes(0.0));
    let d = [c2[0] - c1[0], c2[1] - c1[1]];
    for ax in a1.iter().chain(a2.iter()) {
        let proj = |a: &[[f64; 2]; 2], h: [f64; 2]| {
            h[0] * (a[0][0] * ax[0] + a[0][1] * ax[1]).abs()
                + h[1] * (a[1][0] * ax[0] + a[1][1] * ax[1]).abs()
        };
        if (d[0] * ax[0] + d[1] * ax[1]).abs() > proj(&a1, h1) + proj(&a2, h2) {
            return false;
        }
    }
    true
}

#[test]
fn a_negative_or_non_finite_margin_is_a_named_error() {
    for bad in ["-0.1", "nan", "inf", "-inf"] {
        let msg = load(&with_margin(bad)).unwrap_err().to_string();
        assert!(msg.starts_with("scenarios/tube.toml"), "{msg}");
        assert!(
            msg.contains("ego.tracking_margin") && msg.contains("expected a finite distance >= 0"),
            "{bad}: {msg}"
        );
    }
    // limits.x2 = [-1, 5] shrunk by 3.5 m on each side is empty.
    let msg = load(&with_margin("3.5")).unwrap_err().to_string();
    assert!(
        msg.contains("ego.tracking_margin = 3.5") && msg.contains("empty"),
        "{msg}"
    );
}

#[test]
fn the_margin_defaults_to_zero_and_keeps_todays_obstacles() {
    let plain = load(&text("highway_lane_change.toml")).unwrap();
    let zero = load(&with_margin("0.0")).unwrap();
    assert_eq!(plain.ego.tracking_margin, 0.0);
    for (a, b) in plain.obstacles.iter().zip(&zero.obstacles) {
        assert_eq!(
            a.vehicle().unwrap().ego_extent,
            b.vehicle().unwrap().ego_extent
        );
    }
}

/// The model set of each vehicle is the exact overlap box of the vehicle and
/// the ego's heading-enlarged extents plus 2m per axis, computed here from
/// the scenario's numbers alone.
#[test]
fn the_model_set_is_the_box_with_extents_plus_twice_the_margin() {
    let m = 0.3;
    let sc = load(&with_margin("0.3")).unwrap();
    let (el, ew, h) = (5.0f64, 2.0f64, 0.15f64);
    let (e1, e2) = (
        el * h.cos() + ew * h.sin() + 2.0 * m,
        el * h.sin() + ew * h.cos() + 2.0 * m,
    );
    let sampler = CounterSampler::new(11);
    let mut rng = sampler.rng(99);
    let (mut inside, mut outside) = (0, 0);
    for k in 0..4000u64 {
        let eta = sampler.sample(k, &sc.dists());
        let t: f64 = rng.random_range(sc.t0..sc.tf);
        for ob in &sc.obstacles {
            let v = ob.vehicle().unwrap();
            let mut vars = vec![0.0, 0.0, t];
            vars.extend_from_slice(&eta);
            let c = v.centre(&vars, t);
            let (l, w) = v.size(&vars);
            let x = [
                c.0 + rng.random_range(-8.0..8.0),
                c.1 + rng.random_range(-3.0..3.0),
            ];
            let (g1, g2) = (
                (l + e1) / 2.0 - (x[0] - c.0).abs(),
                (w + e2) / 2.0 - (x[1] - c.1).abs(),
            );
            if g1.abs() < 1e-9 || g2.abs() < 1e-9 {
                continue; // on the boundary: rounding decides
            }
            let expected = g1 > 0.0 && g2 > 0.0;
            assert_eq!(
                ob.contains(x, t, &eta),
                expected,
                "{} at {x:?}, t = {t}",
                ob.name
            );
            if expected {
                inside += 1
            } else {
                outside += 1
            }
        }
    }
    assert!(
        inside > 500 && outside > 500,
        "both sides exercised: {inside}, {outside}"
    );
}

/// Any ego within m of a point (heading within the bound) whose footprint
/// overlaps a sampled vehicle has that point inside the model set.
#[test]
fn every_footprint_overlap_within_the_tube_is_contained() {
    let m = 0.3;
    let sc = load(&with_margin("0.3")).unwrap();
    let hmax = sc.ego.heading_max.unwrap();
    let sampler = CounterSampler::new(5);
    let mut overlaps = 0;
    for k in 0..20_000u64 {
        let eta = sampler.sample(k, &sc.dists());
        let mut rng = sampler.rng(1_000_000 + k);
        let t: f64 = rng.random_range(sc.t0..sc.tf);
        let th: f64 = rng.random_range(-hmax..hmax);
        let (r, phi): (f64, f64) = (
            m * rng.random_range(0.0f64..1.0).sqrt(),
            rng.random_range(0.0..6.3),
        );
        for ob in &sc.obstacles {
            let v = ob.vehicle().unwrap();
            let mut vars = vec![0.0, 0.0, t];
            vars.extend_from_slice(&eta);
            let c = v.centre(&vars, t);
            let (l, w) = v.size(&vars);
            let planned = [
                c.0 + rng.random_range(-6.5..6.5),
                c.1 + rng.random_range(-2.8..2.8),
            ];
            let ego = [planned[0] + r * phi.cos(), planned[1] + r * phi.sin()];
            if rects_overlap(ego, [2.5, 1.0], th, [c.0, c.1], [l / 2.0, w / 2.0]) {
                overlaps += 1;
                assert!(
                    ob.contains(planned, t, &eta),
                    "{}: ego at {ego:?} (θ = {th}) overlaps, planned point {planned:?} outside",
                    ob.name
                );
            }
        }
    }
    assert!(
        overlaps > 2000,
        "the test must exercise overlaps, got {overlaps}"
    );
}

/// The shipped tracked scenario certifies sos plans at Δ = 0.01 and 0.05;
/// verification, which recomputes everything from the scenario, agrees; the
/// waypoints keep the tube on the road (x2 within [−1 + m, 5 − m]).
#[test]
fn the_tracked_highway_scenario_certifies_its_tube() {
    let sc = common::scenario("highway_lane_change_tracked.toml");
    let m = sc.ego.tracking_margin;
    assert!(m > 0.0);
    for delta in [0.01, 0.05] {
        let sc = sc.with_delta(delta).unwrap();
        let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
        assert_eq!(
            p.status,
            PlanStatus::Certified,
            "Δ = {delta}: {}",
            p.message
        );
        let report = verify(&p, &sc);
        assert!(report.verified(), "Δ = {delta}: {:?}", report.problems);
        for w in &p.waypoints[1..] {
            assert!(-1.0 + m - 1e-9 <= w[1] && w[1] <= 5.0 - m + 1e-9, "{w:?}");
        }
    }
}
