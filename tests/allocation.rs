//! Choosing the Δ_j under `allocation = "total"` (iterative risk
//! allocation, `planner::allocation`): the plan keeps Σ Δ_j ≤ Δ, is
//! shorter than with the even split, verifies at its own Δ_j, keeps its
//! Monte Carlo risk below each of them, and a plan whose Δ_j break the
//! rule is rejected.

use deltalane::montecarlo::{validate_plan, ValidationSettings};
use deltalane::planner::allocation::next_deltas;
use deltalane::planner::verify::verify;
use deltalane::planner::{plan, Plan, PlanOptions, PlanStatus, PlannerKind};
use deltalane::scenario::Scenario;
use proptest::prelude::*;

/// The highway lane change with `allocation = "total"` at Δ, optionally
/// with the follower's own Δ.
fn highway_total(delta: f64, follower_own: Option<f64>) -> Scenario {
    let mut text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/highway_lane_change.toml"),
    )
    .unwrap()
    .replacen(
        "segments = 6\n",
        "segments = 6\nallocation = \"total\"\n",
        1,
    )
    .replacen("delta = 0.05\n", &format!("delta = {delta}\n"), 1);
    if let Some(d) = follower_own {
        text = text.replacen(
            "name = \"follower\"        # faster vehicle behind in the target lane\n",
            &format!("name = \"follower\"\ndelta = {d}\n"),
            1,
        );
    }
    Scenario::from_toml_str(&text, std::path::Path::new("highway_total.toml")).unwrap()
}

fn deltas(p: &Plan) -> Vec<f64> {
    p.obstacles.iter().map(|o| o.delta).collect()
}

fn even_split(sc: &Scenario) -> Plan {
    let opts = PlanOptions {
        reallocate: false,
        ..PlanOptions::default()
    };
    plan(sc, PlannerKind::Sos, &opts)
}

#[test]
fn the_chosen_allocation_sums_to_delta_at_most_and_shortens_the_even_splits_path() {
    for delta in [0.05, 0.01, 1e-3] {
        let sc = highway_total(delta, None);
        let even = even_split(&sc);
        let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
        assert_eq!(
            even.status,
            PlanStatus::Certified,
            "Δ = {delta}: {}",
            even.message
        );
        assert_eq!(
            p.status,
            PlanStatus::Certified,
            "Δ = {delta}: {}",
            p.message
        );
        let d = deltas(&p);
        assert!(d.iter().sum::<f64>() <= delta, "Δ = {delta}: {d:?}");
        assert!(d.iter().all(|&x| x > 0.0), "Δ = {delta}: {d:?}");
        assert!(deltas(&even).iter().all(|&x| x == delta / 3.0));
        // The follower is the tight obstacle: it receives what the others do
        // not use, down to a tenth of their even share.
        assert!(d[1] > delta / 3.0, "Δ = {delta}: {d:?}");
        assert!(
            d[0] >= 0.1 * delta / 3.0 * (1.0 - 1e-12) && d[2] >= 0.1 * delta / 3.0 * (1.0 - 1e-12),
            "{d:?}"
        );
        assert!(
            p.length < even.length,
            "Δ = {delta}: {} ≥ {}",
            p.length,
            even.length
        );
        for o in &p.obstacles {
            assert!(
                o.max_risk_bound <= o.delta * (1.0 + 1e-9),
                "{}: {}",
                o.name,
                o.max_risk_bound
            );
        }
        let v = verify(&p, &sc);
        assert!(v.problems.is_empty(), "Δ = {delta}: {:?}", v.problems);
    }
}

#[test]
fn an_obstacles_own_delta_is_kept_and_the_others_share_the_rest() {
    let sc = highway_total(0.01, Some(0.002));
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    let d = deltas(&p);
    assert_eq!(d[1], 0.002);
    assert!(d.iter().sum::<f64>() <= 0.01, "{d:?}");
    assert!(verify(&p, &sc).problems.is_empty());
}

#[test]
fn a_plan_whose_delta_j_break_the_rule_or_its_certificate_is_rejected() {
    let sc = highway_total(0.01, None);
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    // More than Δ in all.
    let mut over = p.clone();
    over.obstacles[0].delta += 0.005;
    let problems = verify(&over, &sc).problems;
    assert!(
        problems.iter().any(|m| m.contains("sum to")),
        "{problems:?}"
    );
    // Within Δ, but the follower's share below what the path uses.
    let mut moved = p.clone();
    let f = moved.obstacles[1].delta;
    moved.obstacles[1].delta = f / 2.0;
    moved.obstacles[0].delta += f / 2.0;
    let problems = verify(&moved, &sc).problems;
    assert!(!problems.is_empty(), "moved Δ_j accepted");
}

/// Soundness by Monte Carlo (4·10⁵ samples, seed 21): at each obstacle's
/// chosen Δ_j, the upper 95 % Clopper–Pearson bound of its largest
/// per-instant collision frequency is at most Δ_j.
#[test]
fn the_reallocated_plan_keeps_each_obstacles_monte_carlo_risk_below_its_delta_j() {
    let sc = highway_total(0.05, None);
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    let settings = ValidationSettings {
        samples: 400_000,
        seed: 21,
        ..ValidationSettings::default()
    };
    let r = validate_plan(&sc, &p, None, &settings).unwrap();
    for (o, planned) in r.per_obstacle.iter().zip(&p.obstacles) {
        assert_eq!(o.delta, planned.delta);
        assert!(
            o.pointwise_max.hi <= o.delta,
            "{}: {:?} > Δ_j = {}",
            o.name,
            o.pointwise_max,
            o.delta
        );
        assert!(o.bound_max <= o.delta * (1.0 + 1e-9), "{}", o.name);
    }
}

proptest! {
    /// A round never exceeds Δ, never lowers an active Δ_j or raises an
    /// inactive one, keeps every Δ_j at or above its bound and its floor
    /// (if it was), and leaves the obstacles with their own Δ alone.
    #[test]
    fn a_round_keeps_the_rule(
        delta in 1e-6f64..0.5,
        parts in prop::collection::vec((0.01f64..1.0, 0.0f64..1.0, any::<bool>()), 2..6),
    ) {
        let total: f64 = parts.iter().map(|p| p.0).sum();
        let d: Vec<f64> = parts.iter().map(|p| p.0 / total * delta * 0.999).collect();
        let b: Vec<f64> = parts.iter().zip(&d).map(|(p, &dj)| p.1 * dj).collect();
        let free: Vec<bool> = parts.iter().map(|p| p.2).collect();
        let floor: Vec<f64> = d.iter().map(|x| 0.1 * x).collect();
        if let Some(next) = next_deltas(delta, &d, &b, &free, &floor) {
            prop_assert!(next.iter().sum::<f64>() <= delta);
            for j in 0..d.len() {
                prop_assert!(next[j] >= b[j] * (1.0 - 1e-12));
                prop_assert!(next[j] >= floor[j] * (1.0 - 1e-12));
                if !free[j] {
                    prop_assert_eq!(next[j], d[j]);
                } else if b[j] >= 0.9 * d[j] {
                    prop_assert!(next[j] >= d[j] * (1.0 - 1e-12));
                } else {
                    prop_assert!(next[j] <= d[j]);
                }
            }
        }
    }
}
