//! The SOS planner: certified plans on the seed's examples and the highway
//! scenario, near-optimal lengths against closed forms, what the `grid`
//! shortcut misses, tampered certificates, and quick infeasibility.

mod common;
use common::scenario;

use std::path::Path;

use deltalane::planner::{
    certify, certify_trajectory, contour_constraints, plan, verify, PlanOptions, PlanStatus,
    PlannerKind,
};
use deltalane::scenario::{Goal, Scenario};
use deltalane::trajectory::Trajectory;

fn sos(sc: &Scenario) -> deltalane::planner::Plan {
    plan(sc, PlannerKind::Sos, &PlanOptions::default())
}

/// Radius of Example A's Δ = 0.1 contour, computed from the moments by hand:
/// with ρ = |x|², `(m − ρ)² − 0.9 (ρ² − 4ρ/15 + e4) = 0`, m = E[η1²]+E[η2²].
fn example_a_contour_radius() -> f64 {
    let m = 0.37 / 3.0 + 0.01;
    let e4 = (0.4f64.powi(5) - 0.3f64.powi(5)) / 0.5 + 2.0 * (0.37 / 3.0) * 0.01 + 3e-4;
    let f = |r2: f64| (m - r2).powi(2) - 0.9 * (r2 * r2 - 4.0 / 15.0 * r2 + e4);
    let (mut lo, mut hi) = (m, 4.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) >= 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    hi.sqrt()
}

#[test]
fn certified_plans_on_every_shipped_planning_scenario() {
    for (file, segments) in [
        ("example_c.toml", None),
        ("example_d.toml", None),
        ("lane_change_paper.toml", None),
        ("lane_change.toml", Some(8)),
        ("highway_lane_change.toml", None),
    ] {
        let mut sc = scenario(file);
        if let Some(s) = segments {
            sc = sc.with_segments(s).unwrap();
        }
        let p = sos(&sc);
        assert_eq!(p.status, PlanStatus::Certified, "{file}: {}", p.message);
        // Independent re-verification of the returned certificate.
        let mut cert = p.certificate.clone().unwrap();
        let v = verify(&mut cert, &contour_constraints(&sc), &p.trajectory());
        assert!(v.certified(), "{file}: {v:?}");
        // One complete set of entries per (piece, obstacle): both Cantelli
        // constraints, or the moment bound's one, of one polynomial.
        let set = contour_constraints(&sc);
        assert!(
            deltalane::planner::certificate::entry_problems(&cert, sc.planner.segments, &set)
                .is_empty()
        );
        assert_eq!(v.entries, cert.entries.len());
        assert!(v.entries >= sc.planner.segments * sc.obstacles.len());
        for o in &p.obstacles {
            assert!(
                o.max_risk_bound <= o.delta + 1e-9,
                "{file} {}: {} > Δ",
                o.name,
                o.max_risk_bound
            );
        }
    }
}

/// Example C, s = 2: the optimum is two segments tangent to the contour
/// circle of radius R, meeting on the bisector at distance c with
/// `c = R√2/√(2 − R²)`; length `2√(c² + 2)`.
#[test]
fn example_c_two_pieces_is_within_half_a_percent_of_the_tangent_optimum() {
    let r = example_a_contour_radius();
    let c = r * 2f64.sqrt() / (2.0 - r * r).sqrt();
    let optimum = 2.0 * (c * c + 2.0).sqrt();
    let p = sos(&scenario("example_c.toml"));
    assert_eq!(p.status, PlanStatus::Certified);
    assert!(
        p.length >= optimum * (1.0 - 1e-9),
        "shorter than the optimum: {} < {optimum}",
        p.length
    );
    assert!(
        p.length <= optimum * 1.005,
        "length {} vs optimum {optimum}",
        p.length
    );
}

/// With more pieces the length decreases towards the tangent–arc–tangent
/// optimum `2√(|A|² − R²) + R(π − 2 acos(R/|A|))` and never below it.
#[test]
fn example_c_length_decreases_towards_tangent_arc_tangent() {
    let r = example_a_contour_radius();
    let a = 2f64.sqrt();
    let tat = 2.0 * (a * a - r * r).sqrt() + r * (std::f64::consts::PI - 2.0 * (r / a).acos());
    let sc = scenario("example_c.toml");
    let lengths: Vec<f64> = [2usize, 4, 8]
        .iter()
        .map(|&s| sos(&sc.with_segments(s).unwrap()))
        .map(|p| {
            assert_eq!(p.status, PlanStatus::Certified);
            p.length
        })
        .collect();
    for w in lengths.windows(2) {
        assert!(w[1] <= w[0] + 1e-6, "not decreasing: {lengths:?}");
    }
    assert!(lengths[2] >= tat - 1e-9);
    assert!(
        lengths[2] - tat < 0.25 * (lengths[0] - tat),
        "s = 8 should close most of the gap: {lengths:?}, TAT {tat}"
    );
}

/// A thin obstacle between the sample times of `grid` (5 per piece, three
/// pieces): grid accepts the straight line, whose certificate fails; sos
/// returns a certified detour.
#[test]
fn grid_misses_a_thin_obstacle_that_sos_avoids() {
    let text = r#"
name = "thin"
[horizon]
t0 = 0.0
tf = 1.0
[ego]
start = [-1.0, 0.0]
goal = [1.0, 0.0]
[planner]
delta = 0.1
segments = 3
[parameters]
r = { dist = "uniform", low = 0.02, high = 0.04 }
[[obstacle]]
name = "post"
expr = "r^2 - (x1 - 0.25)^2 - (x2 - 0.01)^2"
"#;
    let sc = Scenario::from_toml_str(text, Path::new("thin.toml")).unwrap();
    let g = plan(&sc, PlannerKind::Grid, &PlanOptions::default());
    assert!(g.accepted_by_planner, "grid's own sample check passes");
    assert_eq!(g.status, PlanStatus::NotCertified, "{}", g.message);
    assert!(
        g.obstacles[0].max_risk_bound > 0.1,
        "the grid path crosses the contour"
    );
    let s = sos(&sc);
    assert_eq!(s.status, PlanStatus::Certified, "{}", s.message);
    // The grid trajectory itself fails SOS certification.
    let mut cert = certify(&contour_constraints(&sc), &g.trajectory()).unwrap();
    assert!(!verify(&mut cert, &contour_constraints(&sc), &g.trajectory()).certified());
}

#[test]
fn tampered_certificates_are_rejected() {
    let sc = scenario("example_c.toml");
    let p = sos(&sc);
    let cs = contour_constraints(&sc);
    let traj = p.trajectory();
    // A changed Gram entry breaks the coefficient identity.
    let mut cert = p.certificate.clone().unwrap();
    let e = cert
        .entries
        .iter_mut()
        .max_by(|a, b| a.grams[0].len().cmp(&b.grams[0].len()))
        .unwrap();
    e.grams[0][1] += 0.05;
    e.grams[0][e.blocks[0].0] += 0.05;
    assert!(!verify(&mut cert, &cs, &traj).certified());
    // Gram matrices that are not PSD (negated), with γ moved to keep the
    // constant coefficient: the eigenvalue term breaks the bound.
    let mut cert = p.certificate.clone().unwrap();
    let e = &mut cert.entries[0];
    let q00 = e.grams[0][0];
    e.grams[0].iter_mut().for_each(|x| *x = -*x);
    e.gamma += 2.0 * q00;
    assert!(!verify(&mut cert, &cs, &traj).certified());
    // The same certificate for a trajectory moved into the obstacle.
    let mut cert = p.certificate.clone().unwrap();
    let moved = Trajectory {
        times: traj.times.clone(),
        waypoints: vec![traj.waypoints[0], [0.05, 0.05], traj.waypoints[2]],
    };
    let v = verify(&mut cert, &cs, &moved);
    assert!(!v.certified());
    assert!(
        v.exact_passed < v.entries,
        "the exact check also catches it"
    );
    // A certificate with an entry removed does not cover the trajectory.
    let mut cert = p.certificate.clone().unwrap();
    cert.entries.pop();
    assert!(!verify(&mut cert, &cs, &traj).certified());
}

#[test]
fn a_goal_inside_a_contour_is_infeasible_at_once() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/example_c.toml"),
    )
    .unwrap()
    .replace("goal = [-1.0, 1.0]", "goal = [0.2, 0.1]");
    let sc = Scenario::from_toml_str(&text, Path::new("c.toml")).unwrap();
    let p = sos(&sc);
    assert_eq!(p.status, PlanStatus::Infeasible);
    assert_eq!(p.iterations, 0, "decided before any optimisation");
    assert!(
        p.message.contains("goal") && p.message.contains("'disk'"),
        "{}",
        p.message
    );
    assert_eq!(p.blocking.unwrap().obstacle, "disk");
}

/// Without risk bounds the `mean` planner goes through the contour (its
/// Cantelli bound along the path exceeds Δ), which is what the risk bound prevents.
#[test]
fn the_mean_planner_is_not_risk_bounded() {
    let p = plan(
        &scenario("example_c.toml"),
        PlannerKind::Mean,
        &PlanOptions::default(),
    );
    assert!(p.accepted_by_planner);
    assert_eq!(p.status, PlanStatus::NotCertified);
    assert!(p.obstacles[0].max_risk_bound > 0.1);
}

/// Planning is deterministic.
#[test]
fn same_scenario_same_plan() {
    let sc = scenario("example_c.toml");
    assert_eq!(sos(&sc).waypoints, sos(&sc).waypoints);
}

/// `rrt-sos` finds certified paths on the seed's static and lane-change
/// examples and on the highway (a goal lane, reached keeping the velocity
/// limits); its edges have non-uniform durations and each is checked on its
/// whole interval.
#[test]
fn rrt_sos_returns_certified_paths() {
    for file in [
        "example_c.toml",
        "lane_change_paper.toml",
        "lane_change.toml",
        "highway_lane_change.toml",
    ] {
        let sc = scenario(file);
        let p = plan(&sc, PlannerKind::RrtSos, &PlanOptions::default());
        assert_eq!(p.status, PlanStatus::Certified, "{file}: {}", p.message);
        assert_eq!(p.times.first(), Some(&sc.t0));
        assert_eq!(p.times.last(), Some(&sc.tf));
        assert!(p.times.windows(2).all(|w| w[1] > w[0]));
        let end = *p.waypoints.last().unwrap();
        match sc.ego.goal {
            Goal::Point(g) => assert_eq!(end, g, "{file}"),
            Goal::Lane {
                x2, x1_min, x1_max, ..
            } => assert!(
                end[1] == x2 && (x1_min..=x1_max).contains(&end[0]),
                "{file}: ends at {end:?}"
            ),
        }
        // Never shorter than the optimum found by `sos` with its pieces.
        assert!(
            p.length >= sos(&sc).length * (1.0 - 1e-6) || p.times.len() != sc.planner.segments + 1
        );
        assert_eq!(
            p.waypoints,
            plan(&sc, PlannerKind::RrtSos, &PlanOptions::default()).waypoints
        );
    }
}

/// The highway scenario with a `length` m vehicle beside the ego in the target lane (centre at
/// x1 = 40 + U(−1, 1) + 25 t).
fn highway_with_wall(length: f64) -> Scenario {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/highway_lane_change.toml"),
    )
    .unwrap()
        + &format!(
            "\n[[vehicle]]\nname = \"wall\"\nlane = 1\nx1 = 40.0\nspeed = 25.0\n\
             offset = {{ dist = \"uniform\", low = -1.0, high = 1.0 }}\nlength = {length}\nwidth = 2.0\n"
        );
    Scenario::from_toml_str(&text, Path::new("wall.toml")).unwrap()
}

#[test]
fn a_goal_window_a_vehicle_covers_is_infeasible_at_once() {
    let sc = highway_with_wall(400.0);
    // At tf = 4 the wall's rear is at most 40 + 1 + 100 − 200 = −59 and its front at least
    // 40 − 1 + 100 + 200 = 339, so every point of the goal window [60, 130] in lane 1 overlaps it
    // for every sample: the collision probability there is 1.
    let Goal::Lane { x1_min, x1_max, .. } = sc.ego.goal else {
        panic!("a goal lane")
    };
    assert!(-59.0 < x1_min && x1_max < 339.0);
    let p = sos(&sc);
    assert_eq!(p.status, PlanStatus::Infeasible);
    assert_eq!(p.iterations, 0, "decided before any optimisation");
    assert!(
        p.message.contains("goal window") && p.message.contains("'wall'"),
        "{}",
        p.message
    );
}

#[test]
fn a_goal_window_left_partly_clear_is_not_decided_at_once() {
    // A 120 m wall's rear is at most 40 + 1 + 100 − 60 = 81 at tf: the window's part behind it is
    // clear of the wall, so the window test must leave the question to the optimisation.
    let p = sos(&highway_with_wall(120.0));
    assert!(p.iterations > 0, "{:?}: {}", p.status, p.message);
    assert!(!p.message.contains("goal window"), "{}", p.message);
}

/// The static obstacle `eta1 + eta2 − (x1² + x2²)^k − x1^{2k}/2 ≥ 0` of degree `2k` (the family
/// of `scenarios/sextic_obstacle.toml`) under `bound`, at `delta`, with two pieces from
/// (−1, −1) to (1, 1) in the box [−1.5, 1.5]².
fn polynomial_obstacle(k: u32, bound: &str, delta: f64) -> Scenario {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/sextic_obstacle.toml"),
    )
    .unwrap()
    .replace(
        "segments = 2",
        &format!("segments = 2\nbound = \"{bound}\""),
    )
    .replace("delta = 0.05", &format!("delta = {delta}"))
    .replace(
        "(x1^2 + x2^2)^3 - 0.5*x1^6",
        &format!("(x1^2 + x2^2)^{k} - 0.5*x1^{}", 2 * k),
    );
    Scenario::from_toml_str(&text, Path::new("polynomial_obstacle.toml")).unwrap()
}

/// With two pieces the only free waypoint is the middle one, so a grid over the limits box is a
/// brute-force search of every path the planner could return. Wherever that search finds a
/// certified path, `sos` must return a certified plan too, never `Infeasible`. (For the degree-8
/// obstacle under Cantelli at Δ = 10⁻³, 12 of the 625 middle waypoints of a 25 × 25 grid are
/// certified: a thin region beyond the starts, which the SCP must reach without walking into the
/// contour for the length it saves.)
#[test]
fn sos_certifies_wherever_a_grid_search_finds_a_certified_path() {
    let grid: Vec<f64> = (0..13).map(|i| -1.5 + 0.25 * i as f64).collect();
    let mut cases = 0;
    for k in [2, 3, 4] {
        for bound in ["moments", "cantelli"] {
            for delta in [0.05, 1e-3] {
                let sc = polynomial_obstacle(k, bound, delta);
                let found = grid
                    .iter()
                    .flat_map(|&a| grid.iter().map(move |&b| [a, b]))
                    .filter_map(|mid| {
                        let traj = Trajectory {
                            times: vec![0.0, 0.5, 1.0],
                            waypoints: vec![[-1.0, -1.0], mid, [1.0, 1.0]],
                        };
                        let p = certify_trajectory(&sc, traj).unwrap();
                        p.is_certified().then_some(p.length)
                    })
                    .fold(None, |best: Option<f64>, l| {
                        Some(best.map_or(l, |b| b.min(l)))
                    });
                let Some(grid_length) = found else {
                    continue;
                };
                cases += 1;
                let p = sos(&sc);
                assert_eq!(
                    p.status,
                    PlanStatus::Certified,
                    "degree {}, {bound}, Δ = {delta}: the grid certifies a path of length {grid_length:.4}, sos says {}",
                    2 * k,
                    p.message
                );
            }
        }
    }
    assert_eq!(cases, 12, "the grid certifies a path in every case");
}
