//! `deltalane verify`: a saved plan is re-checked against its scenario.
//! Every untouched plan of the shipped scenarios and planners verifies; each
//! way of tampering with a real plan is caught.

mod common;
use common::scenario;

use deltalane::planner::cells::Cells;
use deltalane::planner::verify::verify;
use deltalane::planner::{plan, risk_along, Contours, Plan, PlanOptions, PlanStatus, PlannerKind};
use deltalane::scenario::Scenario;
use deltalane::trajectory::Span;

/// The plan as `deltalane plan --json` writes it, read back.
fn saved(p: &Plan) -> Plan {
    Plan::from_json(&p.to_json(true), "plan.json").unwrap()
}

fn planned(file: &str, kind: PlannerKind) -> (Scenario, Plan) {
    let sc = scenario(file);
    let p = plan(&sc, kind, &PlanOptions::default());
    (sc, p)
}

/// Asserts `verify` rejects `p` with a problem containing `needle`.
fn rejected(p: &Plan, sc: &Scenario, needle: &str) {
    let r = verify(p, sc);
    assert!(!r.verified(), "accepted a tampered plan");
    assert!(
        r.problems.iter().any(|m| m.contains(needle)),
        "no problem mentions {needle:?}: {:?}",
        r.problems
    );
}

#[test]
fn every_untouched_plan_of_the_shipped_scenarios_verifies() {
    let files = [
        "example_a.toml",
        "example_b.toml",
        "example_c.toml",
        "example_d.toml",
        "highway_lane_change.toml",
        "lane_change.toml",
        "lane_change_paper.toml",
    ];
    for file in files {
        let sc = scenario(file);
        for kind in PlannerKind::ALL {
            let p = saved(&plan(&sc, kind, &PlanOptions::default()));
            let r = verify(&p, &sc);
            assert!(
                r.verified(),
                "{file} {}: {} rejected: {:?}",
                kind.as_str(),
                p.status.as_str(),
                r.problems
            );
            if p.status == PlanStatus::Certified {
                assert_eq!(r.checked_status, Some(PlanStatus::Certified));
                assert!(r.limit_violations.is_empty());
            }
        }
    }
}

#[test]
fn gram_matrices_set_to_minus_1e9_are_rejected() {
    let (sc, mut p) = planned("example_c.toml", PlannerKind::Sos);
    assert_eq!(p.status, PlanStatus::Certified);
    for e in &mut p.certificate.as_mut().unwrap().entries {
        for g in &mut e.grams {
            g.iter_mut().for_each(|x| *x = -1e9);
        }
    }
    rejected(
        &saved(&p),
        &sc,
        "status Certified but the checks give NotCertified",
    );
}

#[test]
fn a_non_symmetric_or_non_finite_gram_matrix_fails_its_entry() {
    let (sc, p) = planned("example_c.toml", PlannerKind::Sos);
    for tamper in [
        |g: &mut Vec<f64>| g[1] += 1e-3,
        |g: &mut Vec<f64>| g[0] = f64::NAN,
        |g: &mut Vec<f64>| g[0] = f64::INFINITY,
    ] {
        let mut p = p.clone();
        let e = &mut p.certificate.as_mut().unwrap().entries[0];
        tamper(&mut e.grams[0]);
        let r = verify(&p, &sc);
        let v = r.verification.unwrap();
        assert_eq!(v.sos_passed, v.entries - 1, "{:?}", r.problems);
        assert!(!r.verified());
    }
}

#[test]
fn an_emptied_certificate_is_rejected() {
    let (sc, mut p) = planned("example_c.toml", PlannerKind::Sos);
    p.certificate.as_mut().unwrap().entries.clear();
    rejected(&saved(&p), &sc, "certificate lacks");
    let mut q = p.clone();
    q.certificate = None;
    rejected(
        &saved(&q),
        &sc,
        "status Certified but the checks give NotCertified",
    );
}

#[test]
fn duplicated_and_foreign_entries_are_rejected() {
    let (sc, mut p) = planned("example_c.toml", PlannerKind::Sos);
    let entries = &mut p.certificate.as_mut().unwrap().entries;
    // A duplicate in place of another entry keeps the count right.
    entries[1] = entries[0].clone();
    rejected(&p, &sc, "a duplicate");
    let (sc, mut p) = planned("example_c.toml", PlannerKind::Sos);
    let mut extra = p.certificate.as_ref().unwrap().entries[0].clone();
    extra.piece = 99;
    p.certificate.as_mut().unwrap().entries.push(extra);
    rejected(&p, &sc, "for no piece");
}

#[test]
fn an_unknown_status_is_an_error_naming_it() {
    let (_, p) = planned("example_c.toml", PlannerKind::Sos);
    let text = p.to_json(true).replace("\"Certified\"", "\"Bogus\"");
    let e = Plan::from_json(&text, "plan.json").unwrap_err().to_string();
    assert!(e.contains("plan.json") && e.contains("Bogus"), "{e}");
}

#[test]
fn a_not_certified_mean_plan_relabelled_as_a_certified_sos_plan_is_rejected() {
    // The mean planner keeps out of the mean obstacles only: on Example C it
    // passes through the Δ-contour and is not certified.
    let (sc, p) = planned("example_c.toml", PlannerKind::Mean);
    assert_eq!(p.status, PlanStatus::NotCertified, "{}", p.message);
    let forged = Plan {
        planner: "sos".into(),
        status: PlanStatus::Certified,
        message: deltalane::planner::CERTIFIED_MESSAGE.into(),
        ..p
    };
    rejected(
        &saved(&forged),
        &sc,
        "status Certified but the checks give NotCertified",
    );
}

#[test]
fn a_waypoint_nudged_by_a_millimetre_into_the_contour_is_rejected() {
    // Example C at Δ = 0.1 (the scenario's): the certified optimum touches
    // the contour, so moving one waypoint by 0.001 along the direction that
    // raises the risk most lifts the risk bound above Δ. The direction is
    // the largest finite-difference slope over the inner waypoints' axes.
    let (sc, p) = planned("example_c.toml", PlannerKind::Sos);
    assert_eq!(p.status, PlanStatus::Certified);
    let contours = Contours::of(&sc);
    let risk = |q: &Plan| {
        let traj = q.trajectory();
        let cells = Cells::of(&contours.set, &traj);
        contours
            .risk
            .iter()
            .enumerate()
            .map(|(j, c)| risk_along::max_bound(c, &traj, &cells, j).0)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let nudged = |i: usize, a: usize, d: f64| {
        let mut q = p.clone();
        q.waypoints[i][a] += d;
        q
    };
    let inner = 1..p.waypoints.len() - 1;
    let (i, a, d) = inner
        .flat_map(|i| [(i, 0), (i, 1)])
        .flat_map(|(i, a)| [(i, a, 1e-3), (i, a, -1e-3)])
        .max_by(|x, y| risk(&nudged(x.0, x.1, x.2)).total_cmp(&risk(&nudged(y.0, y.1, y.2))))
        .unwrap();
    let q = nudged(i, a, d);
    assert!(risk(&q) > sc.planner.delta, "{} ≤ Δ", risk(&q));
    rejected(
        &saved(&q),
        &sc,
        "status Certified but the checks give NotCertified",
    );
}

#[test]
fn a_changed_delta_is_rejected() {
    let (sc, mut p) = planned("example_c.toml", PlannerKind::Sos);
    p.delta = 0.2;
    rejected(
        &saved(&p),
        &sc,
        "delta = 0.2 but the scenario plans with Δ = 0.1",
    );
}

#[test]
fn a_plan_for_another_scenario_is_rejected() {
    let (_, p) = planned("example_c.toml", PlannerKind::Sos);
    // Example A has the same obstacle and Δ; only the scenario differs.
    let other = scenario("example_a.toml");
    rejected(&saved(&p), &other, "made for another scenario");
}

#[test]
fn times_off_the_scenario_horizon_are_rejected() {
    let (sc, mut p) = planned("example_c.toml", PlannerKind::Sos);
    p.times[1] = p.times[0];
    rejected(&p, &sc, "times must increase");
    let (sc, mut p) = planned("example_c.toml", PlannerKind::Sos);
    p.waypoints[1][0] = f64::NAN;
    rejected(&p, &sc, "not finite");
}

/// The highway plan's certificate: its vehicles have several polynomials,
/// so each piece has two cells per vehicle.
fn highway_plan() -> (Scenario, Plan) {
    let (sc, p) = planned("highway_lane_change.toml", PlannerKind::Sos);
    assert_eq!(p.status, PlanStatus::Certified);
    (sc, p)
}

#[test]
fn cells_that_leave_a_gap_overlap_or_leave_the_piece_are_rejected() {
    let (sc, p) = highway_plan();
    let cell1 = p
        .certificate
        .as_ref()
        .unwrap()
        .entries
        .iter()
        .position(|e| e.cell == 1)
        .unwrap();
    let with_span = |span: Span| {
        let mut q = p.clone();
        q.certificate.as_mut().unwrap().entries[cell1].span = Some(span);
        saved(&q)
    };
    // [0, ½] and [0.6, 1] leave (½, 0.6) uncertified.
    rejected(&with_span(Span(0.6, 1.0)), &sc, "cells that tile the piece");
    // [0, ½] and [0.4, 1] overlap: not a tiling either.
    rejected(&with_span(Span(0.4, 1.0)), &sc, "cells that tile the piece");
    rejected(&with_span(Span(0.5, 1.2)), &sc, "for no part of the piece");
    rejected(&with_span(Span(0.5, 0.5)), &sc, "for no part of the piece");
    // A second entry of the same cell on another span.
    let mut q = p.clone();
    let entries = &mut q.certificate.as_mut().unwrap().entries;
    let mut other = entries[cell1].clone();
    other.span = Some(Span(0.25, 1.0));
    entries.push(other);
    rejected(&saved(&q), &sc, "for a second span of its cell");
}

#[test]
fn a_certificate_saved_without_spans_is_read_as_equal_cells() {
    let (sc, mut p) = highway_plan();
    for e in &mut p.certificate.as_mut().unwrap().entries {
        assert_eq!(e.span, Some(Span::equal_cell(e.cell, 2)));
        e.span = None;
    }
    let text = p.to_json(true);
    assert!(!text.contains("\"span\""));
    let r = verify(&Plan::from_json(&text, "plan.json").unwrap(), &sc);
    assert!(r.verified(), "{:?}", r.problems);
}
