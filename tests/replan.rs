//! Replanning (`src/scenario/replan.rs`): the replanned scenario is made of
//! the observation alone, its first piece keeps the velocity-change limit
//! against the ego's 2-D velocity (checked independently of the planner),
//! a warm start is certified, and bad `[sensor]` / `replan_every` values
//! are named errors.

mod common;

use std::path::Path;

use deltalane::planner::{certify_trajectory, plan, PlanOptions, PlanStatus, PlannerKind};
use deltalane::scenario::{Observation, ReplanState, Scenario};

const HIGHWAY: &str = include_str!("../scenarios/highway_lane_change.toml");

fn highway() -> Scenario {
    common::scenario("highway_lane_change.toml")
}

/// The highway scenario with `from` replaced by `to` in its text.
fn highway_with(from: &str, to: &str) -> Result<Scenario, String> {
    assert!(
        HIGHWAY.contains(from),
        "{from:?} is not in the highway scenario"
    );
    Scenario::from_toml_str(&HIGHWAY.replace(from, to), Path::new("highway.toml"))
        .map_err(|e| e.to_string())
}

fn observation(name: &str, x1: f64, x2: f64, speed: f64) -> Observation {
    Observation {
        name: name.into(),
        position: [x1, x2],
        speed,
    }
}

/// The ego at t = 1 s, 25 m along lane 0 at `velocity`, and what it observes.
fn state(velocity: [f64; 2]) -> ReplanState {
    ReplanState {
        t: 1.0,
        ego_position: [25.0, 0.0],
        ego_velocity: velocity,
        observations: vec![
            observation("leader", 53.2, 0.0, 17.6),
            observation("follower", 4.4, 4.0, 26.3),
            observation("ahead", 73.7, 4.0, 24.2),
        ],
    }
}

/// The velocity of piece `i` of a plan's trajectory.
fn piece_velocity(times: &[f64], w: &[[f64; 2]], i: usize) -> [f64; 2] {
    let h = times[i + 1] - times[i];
    [(w[i + 1][0] - w[i][0]) / h, (w[i + 1][1] - w[i][1]) / h]
}

#[test]
fn the_replanned_scenario_is_made_of_the_observation_not_of_the_truth() {
    // Two worlds whose vehicles truly start elsewhere, at other speeds and
    // with other prior offsets: the same observation gives the same scenario.
    let a = highway();
    let b = highway_with(
        "x1 = 35.0\nspeed = 18.0\noffset = { dist = \"uniform\", low = -3.0, high = 3.0 }",
        "x1 = 41.0\nspeed = 15.5\noffset = { dist = \"uniform\", low = -1.0, high = 2.0 }",
    )
    .unwrap();
    let s = state([25.0, 0.0]);
    let (ra, rb) = (a.replanned(&s).unwrap(), b.replanned(&s).unwrap());
    assert_eq!(ra.params, rb.params);
    for (oa, ob) in ra.obstacles.iter().zip(&rb.obstacles) {
        assert_eq!(oa.polys, ob.polys, "obstacle {}", oa.name);
    }
    // … and it stands where the observation says: the leader's expected
    // centre at the replanning time is the observed one.
    let leader = ra.obstacles[0].vehicle().unwrap();
    let [c1, c2] = leader.expected_centre(1.0);
    assert!((c1 - 53.2).abs() < 1e-12 && c2 == 0.0, "{c1}, {c2}");
    // Its speed's uncertainty is the sensor's (default Uniform(−0.5, 0.5)).
    assert_eq!(leader.speed.mean(), 17.6);
    assert_eq!((ra.t0, ra.tf), (1.0, 5.0));
}

#[test]
fn a_changed_observation_changes_the_replanned_scenario() {
    let sc = highway();
    let mut s = state([25.0, 0.0]);
    let before = sc.replanned(&s).unwrap();
    s.observations[0].position[0] += 1.0;
    let after = sc.replanned(&s).unwrap();
    assert_ne!(before.obstacles[0].polys, after.obstacles[0].polys);
}

#[test]
fn the_goal_window_moves_with_the_ego() {
    let sc = highway();
    let r = sc.replanned(&state([25.0, 0.0])).unwrap();
    // goal_x1 = [60, 130] from a start at x1 = 0; the ego is now at 25.
    match r.ego.goal {
        deltalane::scenario::Goal::Lane {
            lane,
            x1_min,
            x1_max,
            ..
        } => assert_eq!((lane, x1_min, x1_max), (1, 85.0, 155.0)),
        g => panic!("expected a goal lane, got {g:?}"),
    }
}

#[test]
fn the_first_piece_keeps_the_velocity_change_limit_against_the_ego_velocity() {
    let sc = highway();
    let dv = sc.limits.velocity_change_max.unwrap();
    for v in [[25.0, 0.0], [22.0, 1.5], [28.0, -1.0]] {
        let r = sc.replanned(&state(v)).unwrap();
        let p = plan(&r, PlannerKind::Sos, &PlanOptions::default());
        assert_eq!(p.status, PlanStatus::Certified, "{v:?}: {}", p.message);
        let first = piece_velocity(&p.times, &p.waypoints, 0);
        for axis in 0..2 {
            assert!(
                (first[axis] - v[axis]).abs() <= dv * (1.0 + 1e-6),
                "{v:?}: first piece {first:?}"
            );
        }
    }
}

#[test]
fn a_path_breaking_the_limit_against_the_lateral_velocity_is_not_certified() {
    let sc = highway();
    let straight = sc.replanned(&state([25.0, 0.0])).unwrap();
    let p = plan(&straight, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    let first = piece_velocity(&p.times, &p.waypoints, 0);
    // The same path for an ego drifting right at 5.5 m/s + its first
    // piece's lateral speed: a change of 5.5 m/s > velocity_change_max.
    let drifting = sc.replanned(&state([25.0, first[1] - 5.5])).unwrap();
    let checked = certify_trajectory(&drifting, p.trajectory()).unwrap();
    assert_eq!(checked.status, PlanStatus::NotCertified);
    assert!(
        checked
            .message
            .contains("limits.velocity_change_max on piece 0"),
        "{}",
        checked.message
    );
}

#[test]
fn a_warm_started_replan_is_certified() {
    let sc = highway();
    let first = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(first.status, PlanStatus::Certified);
    let t = 1.0;
    let at = first.trajectory();
    let s = ReplanState {
        ego_position: at.position(t),
        ego_velocity: at.velocity_at(t),
        ..state([0.0, 0.0])
    };
    let r = sc.replanned(&s).unwrap();
    let opts = PlanOptions {
        warm_start: Some(first.trajectory()),
        ..PlanOptions::default()
    };
    let warm = plan(&r, PlannerKind::Sos, &opts);
    assert_eq!(warm.status, PlanStatus::Certified, "{}", warm.message);
    assert_eq!(warm.times[0], t);
    assert_eq!(warm.waypoints[0], s.ego_position);
}

#[test]
fn observations_must_name_each_vehicle_once() {
    let sc = highway();
    let mut s = state([25.0, 0.0]);
    s.observations.pop();
    s.observations.push(observation("leader", 1.0, 0.0, 1.0));
    s.observations.push(observation("truck", 1.0, 0.0, 1.0));
    let e = sc.replanned(&s).unwrap_err().to_string();
    assert!(e.contains("observations: none of vehicle 'ahead'"), "{e}");
    assert!(e.contains("observations: 2 of vehicle 'leader'"), "{e}");
    assert!(
        e.contains("'truck' is not a vehicle of the scenario"),
        "{e}"
    );
}

#[test]
fn an_ego_outside_the_road_bounds_is_a_named_problem() {
    let sc = highway();
    let s = ReplanState {
        ego_position: [25.0, 6.0],
        ..state([25.0, 0.0])
    };
    let e = sc.replanned(&s).unwrap_err().to_string();
    assert!(e.contains("replanned at t = 1 s"), "{e}");
    assert!(
        e.contains("ego.start = [25, 6]: x2 = 6: outside limits.x2"),
        "{e}"
    );
}

#[test]
fn the_observation_noise_is_keyed_by_seed_sample_and_replan() {
    let sc = highway();
    let truth = state([25.0, 0.0]).observations;
    let a = sc.observe(7, 3, 2, &truth);
    assert_eq!(a, sc.observe(7, 3, 2, &truth));
    assert_ne!(a, sc.observe(7, 3, 1, &truth));
    assert_ne!(a, sc.observe(7, 4, 2, &truth));
    for (o, t) in a.iter().zip(&truth) {
        // Default noise: Uniform(−0.5, 0.5) on x1 and on the speed; x2 exact.
        assert!((o.position[0] - t.position[0]).abs() <= 0.5);
        assert!((o.speed - t.speed).abs() <= 0.5);
        assert_eq!(o.position[1], t.position[1]);
    }
}

#[test]
fn bad_sensor_and_replan_values_are_named() {
    let sensor =
        |table: &str| highway_with("[planner]", &format!("[sensor]\n{table}\n\n[planner]"));
    let e = sensor("speed_noise = { dist = \"gamma\", shape = 2.0, scale = 1.0 }").unwrap_err();
    assert!(
        e.contains("sensor.speed_noise = gamma(shape=2, scale=1)")
            && e.contains("constant, uniform or normal"),
        "{e}"
    );
    let e = sensor("position_noise = { dist = \"uniform\", low = 1.0, high = -1.0 }").unwrap_err();
    assert!(e.contains("sensor.position_noise"), "{e}");
    let e = sensor("noise = 1.0").unwrap_err();
    assert!(e.contains("noise"), "{e}");
    for bad in ["0.0", "-1.0", "61.0", "nan"] {
        let e = highway_with(
            "segments = 6",
            &format!("segments = 6\nreplan_every = {bad}"),
        )
        .unwrap_err();
        assert!(e.contains("planner.replan_every"), "{bad}: {e}");
    }
    let ok = highway_with("segments = 6", "segments = 6\nreplan_every = 0.25").unwrap();
    assert_eq!(ok.replan_every, Some(0.25));
    let e = highway_with("speed = 25.0 ", "speed = 25.0\nvelocity = [24.0, 0.0] ").unwrap_err();
    assert!(
        e.contains("ego.velocity = [24, 0]: its x1 component must equal ego.speed = 25"),
        "{e}"
    );
}

#[test]
fn an_uncertain_acceleration_makes_the_obstacle_quadratic_in_time_and_is_certified() {
    let sc = highway_with(
        "[planner]",
        "[sensor]\nacceleration = { dist = \"uniform\", low = -1.0, high = 1.0 }\n\n[planner]",
    )
    .unwrap();
    let r = sc.replanned(&state([25.0, 0.0])).unwrap();
    let leader = &r.obstacles[0];
    // Behind and ahead (the half-planes in x1) are quadratic in t.
    let degrees: Vec<usize> = leader
        .polys
        .iter()
        .map(|p| p.degree_in(deltalane::poly::T))
        .collect();
    assert_eq!(degrees, [2, 2, 0, 0]);
    let before = highway().replanned(&state([25.0, 0.0])).unwrap();
    let degrees: Vec<usize> = before.obstacles[0]
        .polys
        .iter()
        .map(|p| p.degree_in(deltalane::poly::T))
        .collect();
    assert_eq!(degrees, [1, 1, 0, 0]);
    // The acceleration is a parameter of its own, drawn from the sensor's distribution.
    assert!(r.params.iter().any(|p| p.name == "leader_acceleration"));
    // Its expected centre moves at the observed speed (mean acceleration 0).
    let v = leader.vehicle().unwrap();
    assert!((v.expected_centre(3.0)[0] - (53.2 + 17.6 * 2.0)).abs() < 1e-9);
    // The contours widen with the acceleration's spread; the plan stays certified.
    let p = plan(&r, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
}

#[test]
fn a_vehicle_observed_between_lanes_is_replanned_from_where_it_is() {
    // A cut-in: the vehicle ahead moves towards lane 0 at 1 m/s; observed at x2 = 2.6 (lane 1,
    // 1.4 m off its centre) it must be modelled there, moving on from there.
    let sc = highway_with(
        "name = \"ahead\"           # vehicle ahead in the target lane\nlane = 1",
        "name = \"ahead\"\nlateral_speed = -1.0\nlane = 1",
    )
    .unwrap();
    let mut s = state([25.0, 0.0]);
    s.observations[2] = observation("ahead", 73.7, 2.6, 24.2);
    let r = sc.replanned(&s).unwrap();
    let ahead = r.obstacles[2].vehicle().unwrap();
    for (t, x2) in [(1.0, 2.6), (3.0, 0.6)] {
        let [_, c2] = ahead.expected_centre(t);
        assert!(
            (c2 - x2).abs() < 1e-12,
            "x2 at t = {t}: {c2}, expected {x2}"
        );
    }
    // Its "below in x2" half-plane at the replanning time sits at the observed centre minus
    // the overlap half-width b = (W + E2)/2 (the widths' means), so a point 1 mm below that
    // keeps the half-plane negative in mean.
    let (_, e2) = ahead.ego_extent;
    let b = (ahead.width.mean() + e2) / 2.0;
    let below = &r.obstacles[2].polys[2];
    let mut v = vec![0.0; r.nvars()];
    (v[0], v[1], v[2]) = (73.7, 2.6 - b - 1e-3, 1.0);
    for (i, p) in r.params.iter().enumerate() {
        v[3 + i] = p.dist.mean();
    }
    assert!(
        below.eval(&v) < 0.0 && below.eval(&v) > -2e-3,
        "{}",
        below.eval(&v)
    );
}
