//! The exact limits check every planner runs before it may report
//! `Certified`, against brute force on hand-made trajectories, and the
//! `rrt-sos` highway plan that used to be `Certified` while breaking
//! `velocity_change_max`.

mod common;
use common::scenario;

use deltalane::planner::limits::{check, Limit, TOLERANCE};
use deltalane::planner::verify::verify;
use deltalane::planner::{plan, PlanOptions, PlanStatus, PlannerKind};
use deltalane::trajectory::Trajectory;

/// Piece velocities of a trajectory, by brute force.
fn velocities(t: &Trajectory) -> Vec<[f64; 2]> {
    (0..t.pieces())
        .map(|i| {
            let h = t.times[i + 1] - t.times[i];
            let (a, b) = (t.waypoints[i], t.waypoints[i + 1]);
            [(b[0] - a[0]) / h, (b[1] - a[1]) / h]
        })
        .collect()
}

fn largest_velocity_change(t: &Trajectory, v0: [f64; 2]) -> f64 {
    let v = velocities(t);
    std::iter::once(v0)
        .chain(v.iter().copied())
        .zip(&v)
        .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn rrt_sos_on_the_highway_keeps_every_limit() {
    // `deltalane plan scenarios/highway_lane_change.toml --planner rrt-sos`
    // used to return Certified (length 108.332) with an x1 speed jump of
    // 25.54 → 32.00 m/s against velocity_change_max = 5: a shortcut that
    // failed fell back to the tree edge without re-checking it.
    let sc = scenario("highway_lane_change.toml");
    let p = plan(&sc, PlannerKind::RrtSos, &PlanOptions::default());
    let traj = p.trajectory();
    let dv = sc.limits.velocity_change_max.unwrap();
    let jump = largest_velocity_change(&traj, [sc.ego.speed.unwrap(), 0.0]);
    match p.status {
        PlanStatus::Certified => {
            assert!(jump <= dv * (1.0 + TOLERANCE), "jump {jump} > {dv}");
            assert!(check(&sc, &traj).is_empty(), "{:?}", check(&sc, &traj));
        }
        PlanStatus::NotCertified => assert!(p.message.contains("velocity_change_max")),
        s => panic!("{}: {}", s.as_str(), p.message),
    }
    assert!(verify(&p, &sc).verified());
}

/// One trajectory per limit of the highway scenario, each breaking exactly
/// that limit once; the check names it, the piece and the brute-force value.
#[test]
fn each_limit_broken_once_is_found_with_its_piece_and_value() {
    let sc = scenario("highway_lane_change.toml");
    // A plan that keeps every limit: 25 m/s straight on, then a lane change
    // at 2 m/s lateral over the last three pieces (6 pieces of 2/3 s).
    let times: Vec<f64> = (0..=6).map(|i| i as f64 * 4.0 / 6.0).collect();
    let h = 4.0 / 6.0;
    let ok: Vec<[f64; 2]> = (0..=6)
        .map(|i| {
            let x2 = if i <= 3 {
                0.0
            } else {
                4.0 * (i - 3) as f64 / 3.0
            };
            [25.0 * h * i as f64, x2]
        })
        .collect();
    let traj = |w: Vec<[f64; 2]>| Trajectory {
        times: times.clone(),
        waypoints: w,
    };
    assert!(
        check(&sc, &traj(ok.clone())).is_empty(),
        "{:?}",
        check(&sc, &traj(ok.clone()))
    );
    let shift_from = |w: &mut Vec<[f64; 2]>, from: usize, axis: usize, d: f64| {
        for p in w.iter_mut().skip(from) {
            p[axis] += d;
        }
    };
    type Tamper = Box<dyn Fn(&mut Vec<[f64; 2]>)>;
    let cases: Vec<(Limit, usize, Tamper)> = vec![
        (Limit::Start, 0, Box::new(|w| w[0][1] = 0.5)),
        (Limit::GoalLane, 6, Box::new(|w| w[6][1] = 3.5)),
        (Limit::X2Bound, 4, Box::new(|w| w[4][1] = 5.5)),
        // One faster piece (x1 speed 33 > 32) in the middle.
        (
            Limit::X1SpeedMax,
            2,
            Box::new(move |w| shift_from(w, 3, 0, 8.0 * h)),
        ),
        (
            Limit::X1SpeedMin,
            2,
            Box::new(move |w| shift_from(w, 3, 0, -10.5 * h)),
        ),
        (
            Limit::LateralSpeedMax,
            5,
            Box::new(move |w| w[6][1] = w[5][1] + 3.5 * h),
        ),
        (
            Limit::HeadingMax,
            5,
            Box::new(move |w| w[6][1] = w[5][1] + 3.9 * h),
        ),
        (
            Limit::VelocityChangeMax,
            0,
            Box::new(move |w| shift_from(w, 1, 0, 5.5 * h)),
        ),
    ];
    for (limit, index, tamper) in cases {
        let mut w = ok.clone();
        tamper(&mut w);
        let t = traj(w);
        let found = check(&sc, &t);
        let v = velocities(&t);
        // Brute force on the same trajectory, straight from the scenario.
        let l = &sc.limits;
        let brute: Vec<(Limit, usize)> = [
            (t.waypoints[0] != sc.ego.start).then_some((Limit::Start, 0)),
            (t.waypoints[6][1] != 4.0 || !(60.0..=130.0).contains(&t.waypoints[6][0]))
                .then_some((Limit::GoalLane, 6)),
        ]
        .into_iter()
        .flatten()
        .chain(
            (1..=6)
                .filter(|&i| !(-1.0..=5.0).contains(&t.waypoints[i][1]))
                .map(|i| (Limit::X2Bound, i)),
        )
        .chain(
            (0..6)
                .filter(|&i| v[i][0] > l.x1_speed_max.unwrap())
                .map(|i| (Limit::X1SpeedMax, i)),
        )
        .chain(
            (0..6)
                .filter(|&i| v[i][0] < l.x1_speed_min.unwrap())
                .map(|i| (Limit::X1SpeedMin, i)),
        )
        .chain(
            (0..6)
                .filter(|&i| v[i][1].abs() > l.lateral_speed_max.unwrap())
                .map(|i| (Limit::LateralSpeedMax, i)),
        )
        .chain(
            (0..6)
                .filter(|&i| v[i][1].abs() > 0.15f64.tan() * v[i][0])
                .map(|i| (Limit::HeadingMax, i)),
        )
        .chain(
            (0..6)
                .filter(|&i| {
                    let p = if i == 0 { [25.0, 0.0] } else { v[i - 1] };
                    (v[i][0] - p[0]).abs() > 5.0 || (v[i][1] - p[1]).abs() > 5.0
                })
                .map(|i| (Limit::VelocityChangeMax, i)),
        )
        .collect();
        let sorted = |mut x: Vec<(Limit, usize)>| {
            x.sort_by_key(|(l, i)| (format!("{l:?}"), *i));
            x.dedup();
            x
        };
        let got = sorted(found.iter().map(|f| (f.limit, f.index)).collect());
        let want = sorted(brute);
        assert_eq!(got, want, "{limit:?}: {found:?}");
        assert!(
            got.contains(&(limit, index)),
            "{limit:?} on {index} not found: {found:?}"
        );
        // The message names the scenario field, the piece and the value.
        let m = found.iter().find(|f| f.limit == limit).unwrap().to_string();
        assert!(
            m.contains(limit.field()) && m.contains(&index.to_string()),
            "{m}"
        );
    }
}

#[test]
fn a_velocity_change_just_inside_the_tolerance_passes_and_just_outside_fails() {
    let sc = scenario("highway_lane_change.toml");
    let times: Vec<f64> = (0..=6).map(|i| i as f64 * 4.0 / 6.0).collect();
    let h = 4.0 / 6.0;
    // The first piece at 25 + 5 + ε m/s against the initial 25 m/s, then on.
    let with = |eps: f64| Trajectory {
        times: times.clone(),
        waypoints: (0..=6)
            .map(|i| [(30.0 + eps) * h * i as f64, 0.0])
            .collect(),
    };
    let v = |t: &Trajectory| {
        check(&sc, t)
            .into_iter()
            .filter(|f| f.limit == Limit::VelocityChangeMax)
            .count()
    };
    assert_eq!(v(&with(0.0)), 0);
    assert!(v(&with(1e-3)) > 0);
}

#[test]
fn messages_give_the_values_in_the_scenarios_units() {
    // Two pieces of 2/3 s: 30.5 m/s after the initial 25 m/s, then 14 m/s.
    let sc = scenario("highway_lane_change.toml")
        .with_segments(2)
        .unwrap();
    let h = 4.0 / 6.0;
    let x1 = [0.0, 30.5 * h, 30.5 * h + 14.0 * h];
    let t = Trajectory {
        times: vec![0.0, h, 2.0 * h],
        waypoints: x1.iter().map(|&x| [x, 0.0]).collect(),
    };
    let messages: Vec<String> = check(&sc, &t).iter().map(|v| v.to_string()).collect();
    let has = |m: &str| messages.iter().any(|x| x.starts_with(m));
    for m in [
        "limits.velocity_change_max on piece 0: x1 velocity increase = 5.5",
        "limits.velocity_change_max on piece 1: x1 velocity decrease = 16.5",
        "limits.x1_speed_min on piece 1: x1 speed = 14",
        "ego.goal_lane/goal_x1 on waypoint 2: x2 = 0 must equal 4",
    ] {
        assert!(has(m), "no {m:?} in {messages:?}");
    }
    assert!(
        messages.iter().any(|m| m.contains("is below 15")),
        "{messages:?}"
    );
}
