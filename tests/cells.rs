//! Cells placed where an obstacle's polynomial changes: a piece on which
//! the ego is clear of a vehicle through one polynomial early and another
//! late is split between them, each cell is certified on its own span, and
//! a split is found whenever one exists (checked by dense sampling, not by
//! the rule's own arithmetic).

mod common;
use common::{highway_with_vehicle, scenario};

use deltalane::montecarlo::{validate_plan, ValidationSettings};
use deltalane::planner::cells::{best_split, Cells, EDGE};
use deltalane::planner::{contour_constraints, plan, verify, PlanOptions, PlanStatus, PlannerKind};
use deltalane::poly::UPoly;
use deltalane::scenario::Scenario;
use deltalane::trajectory::Span;
use proptest::collection::vec;
use proptest::prelude::*;

/// The smallest value of `p` at 2001 points of `[a, b]`.
fn sampled_min(p: &UPoly, a: f64, b: f64) -> f64 {
    (0..=2000)
        .map(|k| p.eval(a + (b - a) * k as f64 / 2000.0))
        .fold(f64::INFINITY, f64::min)
}

/// Whether some polynomial (all its constraints) holds on `[a, b]`, by samples.
fn clear_on(polys: &[Vec<UPoly>], a: f64, b: f64, tol: f64) -> bool {
    polys
        .iter()
        .any(|ps| ps.iter().all(|p| sampled_min(p, a, b) >= -tol))
}

fn polynomials() -> impl Strategy<Value = Vec<Vec<UPoly>>> {
    vec(
        vec(vec(-2.0f64..2.0, 1..5).prop_map(UPoly::new), 1..3),
        2..4,
    )
}

proptest! {
    /// Whenever one of 99 splits in `[EDGE, 1 − EDGE]` leaves both cells
    /// clear (exact minima ≥ 1e-9), the placed split does too.
    #[test]
    fn a_split_that_leaves_both_cells_clear_is_found(polys in polynomials()) {
        let exact = |a: f64, b: f64| polys.iter().any(|ps| ps.iter().all(|p| p.min_on(a, b).0 >= 1e-9));
        let exists = (1..100)
            .map(|k| EDGE + (1.0 - 2.0 * EDGE) * k as f64 / 100.0)
            .any(|s| exact(0.0, s) && exact(s, 1.0));
        prop_assume!(exists);
        let s = best_split(&polys, &|_, _, _| 1.0, &|_, _, _, _| 0.0, 1e-5);
        prop_assert!((EDGE..=1.0 - EDGE).contains(&s));
        prop_assert!(clear_on(&polys, 0.0, s, 1e-12) && clear_on(&polys, s, 1.0, 1e-12), "split {s}");
    }
}

/// The highway with a slow vehicle 20 m ahead in the target lane: the ego
/// changes lanes behind it and stays there, so on some piece it is clear of
/// the vehicle beside it (laterally) early and behind it late.
fn slow_vehicle_ahead_in_the_target_lane() -> Scenario {
    highway_with_vehicle("slow", 1, 20.0, 18.0)
        .with_delta(0.05)
        .unwrap()
        .with_segments(3)
        .unwrap()
}

#[test]
fn a_vehicle_cleared_two_ways_on_one_piece_is_certified_on_placed_cells() {
    let sc = slow_vehicle_ahead_in_the_target_lane();
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    let set = contour_constraints(&sc);
    let traj = p.trajectory();
    let cells = Cells::of(&set, &traj);
    // Some (piece, obstacle) is split away from the halves, and there the
    // halves leave one cell on which no polynomial of the obstacle holds
    // (sampled along the path, each constraint less its radius on the half).
    let obstacles = set.alternatives.len();
    let moved: Vec<(usize, usize)> = (0..traj.pieces())
        .flat_map(|i| (0..obstacles).map(move |j| (i, j)))
        .filter(|&(i, j)| cells.span(i, 0, j) != Span(0.0, 0.5))
        .collect();
    assert!(!moved.is_empty(), "every piece keeps its halves");
    let on = |i: usize, j: usize, span: Span| -> Vec<Vec<UPoly>> {
        let (ta, tb) = traj.span_times(i, span);
        set.alternatives[j]
            .iter()
            .map(|ms| {
                ms.iter()
                    .map(|&m| {
                        let c = &set.constraints[m];
                        let mut q = traj.compose_span(&c.g, i, span);
                        q.c[0] -= c.offset(ta, tb);
                        q
                    })
                    .collect()
            })
            .collect()
    };
    let halves_fail = moved.iter().any(|&(i, j)| {
        [Span(0.0, 0.5), Span(0.5, 1.0)]
            .iter()
            .any(|&h| !clear_on(&on(i, j, h), 0.0, 1.0, 0.0))
    });
    assert!(halves_fail, "the halves would do on {moved:?}");
    for &(i, j) in &moved {
        for k in 0..2 {
            assert!(
                clear_on(&on(i, j, cells.span(i, k, j)), 0.0, 1.0, 0.0),
                "piece {i}, obstacle {j}, cell {k}"
            );
        }
    }
    // The certificate holds the placed spans, survives saving, and the
    // plan's Monte Carlo risk stays below Δ for every vehicle.
    let saved = deltalane::planner::Plan::from_json(&p.to_json(true), "plan.json").unwrap();
    let r = deltalane::planner::verify::verify(&saved, &sc);
    assert!(r.verified(), "{:?}", r.problems);
    let mut cert = saved.certificate.clone().unwrap();
    assert!(cert
        .entries
        .iter()
        .any(|e| e.span.is_some_and(|s| s.1 != 0.5 && s.0 != 0.5)));
    assert!(verify(&mut cert, &set, &traj).certified());
    let settings = ValidationSettings {
        samples: 400_000,
        seed: 5,
        ..ValidationSettings::default()
    };
    let v = validate_plan(&sc, &p, None, &settings).unwrap();
    for o in &v.per_obstacle {
        assert!(
            o.pointwise_max.hi <= o.delta,
            "{}: {:?}",
            o.name,
            o.pointwise_max
        );
    }
}

#[test]
fn a_path_clear_on_the_halves_keeps_them() {
    let sc = scenario("highway_lane_change.toml");
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified);
    let set = contour_constraints(&sc);
    assert_eq!(
        Cells::of(&set, &p.trajectory()),
        Cells::equal(&set, p.waypoints.len() - 1)
    );
}
