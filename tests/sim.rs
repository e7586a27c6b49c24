//! The highway-env loop's per-step measurements: a [`StepProbe`] reports
//! exactly the obstacles whose set `{P(x, t, η) ≥ 0}` contains the ego's
//! centre, the footprint geometry agrees with brute force, and a [`Trace`]
//! keeps the steps' contacts and containment and sums them up.

mod common;

use common::scenario;
use deltalane::poly::Poly;
use deltalane::scenario::Scenario;
use deltalane::sim::{
    contact, max_derivatives, time_to_collision, BodyState, Footprint, StepProbe, Trace, TraceError,
};
use deltalane::uncertainty::CounterSampler;

/// A deterministic pseudo-random sequence in [0, 1).
fn uniform(k: u64) -> f64 {
    let x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17) ^ 0xD1B5_4A32_D192_ED03;
    (x.wrapping_mul(0xBF58_476D_1CE4_E5B9) >> 11) as f64 / (1u64 << 53) as f64
}

/// The indices of the obstacles of kind `vehicle`, in scenario order.
fn vehicle_obstacles(sc: &Scenario) -> Vec<usize> {
    (0..sc.obstacles.len())
        .filter(|&j| sc.obstacles[j].vehicle().is_some())
        .collect()
}

fn rect(x: f64, y: f64) -> Footprint {
    Footprint {
        x,
        y,
        heading: 0.0,
        length: 5.0,
        width: 2.0,
    }
}

#[test]
fn fixing_the_parameters_keeps_the_value_of_p() {
    let sc = scenario("highway_lane_change.toml");
    let eta = CounterSampler::new(3).sample(0, &sc.dists());
    for p in sc.obstacles.iter().flat_map(|o| &o.polys) {
        let fixed: Poly = p.fix_tail(&eta);
        assert_eq!(fixed.nvars(), 3);
        for k in 0..50 {
            let x = [
                -40.0 + 120.0 * uniform(3 * k),
                6.0 * uniform(3 * k + 1) - 1.0,
            ];
            let t = sc.t0 + (sc.tf - sc.t0) * uniform(3 * k + 2);
            let mut vars = vec![x[0], x[1], t];
            vars.extend_from_slice(&eta);
            let (full, restricted) = (p.eval(&vars), fixed.eval(&vars[..3]));
            assert!(
                (full - restricted).abs() <= 1e-9 * (1.0 + full.abs()),
                "{full} vs {restricted}"
            );
        }
    }
}

#[test]
fn a_probe_reports_the_obstacles_that_contain_the_ego() {
    let sc = scenario("highway_lane_change.toml");
    let vehicles = vehicle_obstacles(&sc);
    let mut seen_inside = 0;
    for sample in 0..20 {
        let eta = CounterSampler::new(8).sample(sample, &sc.dists());
        let probe = StepProbe::new(&sc, &eta).unwrap();
        assert_eq!(probe.vehicles(), vehicles.len());
        for (i, &j) in vehicles.iter().enumerate() {
            assert_eq!(probe.vehicle_obstacle(i), j);
        }
        for k in 0..200 {
            let (x, y) = (
                -30.0 + 130.0 * uniform(7 * k),
                5.0 * uniform(7 * k + 1) - 0.5,
            );
            let t = sc.t0 + (sc.tf - sc.t0) * uniform(7 * k + 2);
            let mut inside = vec![usize::MAX]; // appended to, whatever it holds
            probe.inside_into(t, x, y, &mut inside);
            let mut expected = vec![usize::MAX];
            expected.extend(
                (0..sc.obstacles.len()).filter(|&j| sc.obstacles[j].contains([x, y], t, &eta)),
            );
            assert_eq!(inside, expected);
            seen_inside += inside.len() - 1;
        }
    }
    assert!(
        seen_inside > 0,
        "no point fell inside an obstacle: the check was not exercised"
    );
    let probe = StepProbe::new(&sc, &[0.0]).unwrap_err();
    assert!(probe.contains("eta has 1 values"), "{probe}");
}

/// The clearance of two rectangles is the least distance between sampled
/// points of their boundaries (to within the sampling step).
#[test]
fn clearance_agrees_with_sampled_boundaries() {
    let boundary = |r: &Footprint| -> Vec<[f64; 2]> {
        let k = r.corners();
        (0..4)
            .flat_map(|i| {
                let (a, b) = (k[i], k[(i + 1) % 4]);
                (0..400).map(move |j| {
                    let s = j as f64 / 400.0;
                    [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]
                })
            })
            .collect()
    };
    let (mut apart, mut overlapping) = (0, 0);
    for k in 0..300 {
        let a = Footprint {
            x: 0.0,
            y: 0.0,
            heading: 1.2 * uniform(5 * k) - 0.6,
            length: 3.0 + 4.0 * uniform(5 * k + 1),
            width: 2.0,
        };
        let b = Footprint {
            x: 12.0 * uniform(5 * k + 2) - 6.0,
            y: 8.0 * uniform(5 * k + 3) - 4.0,
            heading: 1.2 * uniform(5 * k + 4) - 0.6,
            length: 5.0,
            width: 1.8,
        };
        let c = contact(&a, &b);
        if c.overlap {
            overlapping += 1;
            assert_eq!(c.clearance, 0.0);
            continue;
        }
        apart += 1;
        let (pa, pb) = (boundary(&a), boundary(&b));
        let brute = pa
            .iter()
            .flat_map(|p| pb.iter().map(move |q| (p[0] - q[0]).hypot(p[1] - q[1])))
            .fold(f64::INFINITY, f64::min);
        assert!(
            c.clearance > 0.0 && c.clearance <= brute + 1e-9,
            "{c:?} vs {brute}"
        );
        assert!(brute - c.clearance <= 0.02, "{c:?} vs {brute}");
    }
    assert!(
        apart > 50 && overlapping > 20,
        "{apart} apart, {overlapping} overlapping"
    );
}

fn body(x: f64, y: f64, speed: f64) -> BodyState {
    BodyState {
        x,
        y,
        heading: 0.0,
        speed,
        crashed: false,
    }
}

/// An ego driving through the vehicles' lane: the trace holds, step by step,
/// the footprint contacts and the obstacles whose model sets contain the
/// ego's centre, and its summary is their plain tally.
#[test]
fn a_trace_records_the_steps_measurements_and_sums_them_up() {
    let sc = scenario("highway_lane_change.toml");
    let eta = CounterSampler::new(2).sample(5, &sc.dists());
    let probe = StepProbe::new(&sc, &eta).unwrap();
    let vehicle_obstacles = vehicle_obstacles(&sc);
    let m = vehicle_obstacles.len();
    let sizes = vec![[5.0, 2.0]; m];
    let mut trace = Trace::new(probe.clone(), [5.0, 2.0], sizes).unwrap();
    let steps = 80;
    let mut expected = (vec![f64::INFINITY; m], 0, None, 0, None, 0, 0.0_f64);
    let mut instants = vec![Vec::new(); m];
    for k in 0..steps {
        let t = sc.t0 + (sc.tf - sc.t0) * k as f64 / steps as f64;
        let ego = body(-20.0 + 2.0 * k as f64, 4.0 * uniform(k), 20.0);
        let others: Vec<BodyState> = (0..m)
            .map(|i| body(30.0 * i as f64 + 0.5 * k as f64, 4.0, 15.0))
            .collect();
        let reference = [ego.x, 2.0];
        trace.record(t, ego, reference, &others).unwrap();

        let inside: Vec<usize> = (0..sc.obstacles.len())
            .filter(|&j| sc.obstacles[j].contains([ego.x, ego.y], t, &eta))
            .collect();
        let contacts: Vec<_> = others
            .iter()
            .map(|v| contact(&rect(ego.x, ego.y), &rect(v.x, v.y)))
            .collect();
        assert_eq!(trace.inside(k as usize), inside.as_slice());
        let recorded = trace.vehicles(k as usize);
        for i in 0..m {
            let model_inside = inside.contains(&vehicle_obstacles[i]);
            assert_eq!(recorded[i].contact, contacts[i]);
            assert_eq!(recorded[i].model_inside, model_inside);
            assert_eq!(recorded[i].state, others[i]);
            expected.0[i] = expected.0[i].min(contacts[i].clearance);
            expected.5 += usize::from(contacts[i].overlap && !model_inside);
            if contacts[i].overlap {
                instants[i].push(k as usize);
            }
        }
        if contacts.iter().any(|c| c.overlap) {
            expected.1 += 1;
            expected.2.get_or_insert(t);
        }
        if let Some(&j) = inside.first() {
            expected.3 += 1;
            expected.4.get_or_insert(j);
        }
        expected.6 = expected.6.max((ego.y - 2.0).abs());
    }
    assert_eq!(trace.len(), steps as usize);
    let s = trace.summary();
    assert_eq!(s.min_clearance, expected.0);
    assert_eq!(
        (s.overlap_steps, s.first_overlap_time),
        (expected.1, expected.2)
    );
    assert_eq!((s.model_steps, s.model_obstacle), (expected.3, expected.4));
    assert_eq!(s.violations, expected.5);
    assert_eq!(s.max_tracking_error, expected.6);
    assert_eq!(s.overlap_instants, instants);
    let total: usize = instants.iter().map(Vec::len).sum();
    assert!(
        total >= s.overlap_steps,
        "each overlap step has a vehicle: {s:?}"
    );
    assert!(
        s.overlap_steps > 0 && s.overlap_steps < steps as usize && s.model_steps > 0,
        "the drive should touch vehicles at some steps only, and enter a model set: {s:?}"
    );

    let wrong = trace.record(sc.t0, body(0.0, 0.0, 0.0), [0.0, 0.0], &[]);
    assert_eq!(
        wrong,
        Err(TraceError::VehicleCount {
            given: 0,
            expected: m
        })
    );
    assert_eq!(
        trace.len(),
        steps as usize,
        "a rejected step is not recorded"
    );
    let sized = Trace::new(probe, [5.0, 2.0], vec![]).unwrap_err();
    assert_eq!(
        sized,
        TraceError::SizeCount {
            given: 0,
            expected: m
        }
    );
}

/// A knot inside the horizon belongs to the piece it starts; the velocity at
/// `t` is that piece's, the finite difference of the position.
#[test]
fn velocity_at_is_the_driven_piece_s() {
    use deltalane::trajectory::Trajectory;
    let tr = Trajectory {
        times: vec![0.0, 1.0, 3.0],
        waypoints: vec![[0.0, 0.0], [10.0, 2.0], [30.0, 2.0]],
    };
    assert_eq!(
        (tr.piece_at(-1.0), tr.piece_at(0.0), tr.piece_at(0.5)),
        (0, 0, 0)
    );
    assert_eq!(
        (tr.piece_at(1.0), tr.piece_at(3.0), tr.piece_at(9.0)),
        (1, 1, 1)
    );
    assert_eq!(tr.velocity_at(0.5), [10.0, 2.0]);
    assert_eq!(tr.velocity_at(1.0), [10.0, 0.0]);
    let h = 1e-6;
    for t in [0.3, 0.9, 1.7, 2.5] {
        let (a, b) = (tr.position(t - h), tr.position(t + h));
        let v = tr.velocity_at(t);
        assert!((0..2).all(|c| ((b[c] - a[c]) / (2.0 * h) - v[c]).abs() < 1e-6));
    }
}

fn moving(x: f64, y: f64, speed: f64) -> BodyState {
    BodyState {
        x,
        y,
        heading: 0.0,
        speed,
        crashed: false,
    }
}

/// Time-to-collision: the bumper gap over the closing speed, for vehicles in
/// the ego's way only, 0 once they overlap longitudinally.
#[test]
fn time_to_collision_is_the_gap_over_the_closing_speed_of_a_vehicle_in_the_way() {
    let (ego, size) = (moving(0.0, 0.0, 25.0), [5.0, 2.0]);
    // 20 m between centres, 15 m between bumpers, closing at 7 m/s
    let ahead = moving(20.0, 0.5, 18.0);
    assert_eq!(
        time_to_collision(&ego, size, &ahead, size),
        Some(15.0 / 7.0)
    );
    // behind and faster: it closes in
    let behind = moving(-30.0, -0.5, 30.0);
    assert_eq!(
        time_to_collision(&ego, size, &behind, size),
        Some(25.0 / 5.0)
    );
    // ahead and faster, or in the next lane: nothing closes
    assert_eq!(
        time_to_collision(&ego, size, &moving(20.0, 0.0, 26.0), size),
        None
    );
    assert_eq!(
        time_to_collision(&ego, size, &moving(20.0, 4.0, 0.0), size),
        None
    );
    // lateral extents that only touch are not in the way
    assert_eq!(
        time_to_collision(&ego, size, &moving(20.0, 2.0, 0.0), size),
        None
    );
    assert_eq!(
        time_to_collision(&ego, size, &moving(3.0, 1.0, 40.0), size),
        Some(0.0)
    );
}

/// Divided differences are exact for a cubic: acceleration 6t, jerk 6.
#[test]
fn lateral_acceleration_and_jerk_of_a_cubic_are_exact() {
    let t: Vec<f64> = (0..=30).map(|k| f64::from(k) / 15.0).collect();
    let y: Vec<f64> = t.iter().map(|t| t * t * t).collect();
    let (a, j) = max_derivatives(&t, &y);
    // the largest acceleration is at the last inner point, t = 29/15
    assert!((a.unwrap() - 6.0 * 29.0 / 15.0).abs() < 1e-9, "{a:?}");
    assert!((j.unwrap() - 6.0).abs() < 1e-6, "{j:?}");
    assert_eq!(max_derivatives(&t[..2], &y[..2]), (None, None));
    assert!(max_derivatives(&t[..3], &y[..3]).1.is_none());
}

/// The ego's motion summary over a recorded lane change: the first step in
/// the goal lane, the steps beyond the road's edges, the least TTC.
#[test]
fn the_motion_summary_finds_the_goal_lane_and_the_road_edges() {
    let sc = scenario("highway_lane_change.toml");
    let road = sc.road.clone().unwrap();
    assert!(!road.off_road(-1.99) && road.off_road(-2.01));
    assert!(!road.off_road(5.99) && road.off_road(6.01));
    assert_eq!(road.edges(), (-2.0, 6.0));
    let eta = CounterSampler::new(2).sample(5, &sc.dists());
    let probe = StepProbe::new(&sc, &eta).unwrap();
    let m = vehicle_obstacles(&sc).len();
    let mut trace = Trace::new(probe, [5.0, 2.0], vec![[5.0, 2.0]; m]).unwrap();
    let far: Vec<BodyState> = (0..m)
        .map(|i| moving(500.0 + 50.0 * i as f64, 0.0, 10.0))
        .collect();
    // lateral positions: lane 0, crossing into lane 1 at step 3, off the road at 5 and 6
    for (k, y) in [0.0, 0.5, 1.5, 2.5, 4.0, 7.0, 6.5, 4.0].iter().enumerate() {
        let t = k as f64 * 0.1;
        trace
            .record(t, moving(25.0 * t, *y, 25.0), [0.0, 0.0], &far)
            .unwrap();
    }
    let s = trace.motion(Some(&road), sc.goal_lane());
    assert_eq!(s.goal_lane_time, Some(0.30000000000000004));
    assert_eq!(
        (s.off_road_steps, s.first_off_road_time),
        (5 - 3, Some(0.5))
    );
    // the vehicle in lane 0, 500 m ahead (standing in the trace), closes at 15 m/s while the ego
    // is in lane 0: least at the last such step, t = 0.2
    let (ttc, vehicle, t) = s.min_ttc.unwrap();
    assert_eq!((vehicle, t), (0, 0.2));
    assert!(
        (ttc - (495.0 - 25.0 * t) / 15.0).abs() < 1e-9,
        "{ttc} at {t}"
    );
    assert!(s.max_lateral_acceleration.unwrap() > 100.0 && s.max_lateral_jerk.is_some());
    let no_road = trace.motion(None, None);
    assert_eq!((no_road.goal_lane_time, no_road.off_road_steps), (None, 0));
}
