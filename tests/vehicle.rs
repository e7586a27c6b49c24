//! `[[vehicle]]` obstacles contain the footprint collision set: whenever the
//! ego's rotated rectangle (heading within the bound) overlaps a sampled
//! vehicle's rectangle, the ego centre is in `{P ≥ 0}` (checked by sampling).

use std::path::Path;

use deltalane::scenario::Scenario;
use deltalane::uncertainty::CounterSampler;

/// Separating-axis test for two rectangles (centre, half-extents, heading).
fn rects_overlap(
    c1: [f64; 2],
    h1: [f64; 2],
    th1: f64,
    c2: [f64; 2],
    h2: [f64; 2],
    th2: f64,
) -> bool {
    let axes = |th: f64| [[th.cos(), th.sin()], [-th.sin(), th.cos()]];
    let (a1, a2) = (axes(th1), axes(th2));
    let d = [c2[0] - c1[0], c2[1] - c1[1]];
    for ax in a1.iter().chain(a2.iter()) {
        let proj = |a: &[[f64; 2]; 2], h: [f64; 2]| {
            h[0] * (a[0][0] * ax[0] + a[0][1] * ax[1]).abs()
                + h[1] * (a[1][0] * ax[0] + a[1][1] * ax[1]).abs()
        };
        let dist = (d[0] * ax[0] + d[1] * ax[1]).abs();
        if dist > proj(&a1, h1) + proj(&a2, h2) {
            return false;
        }
    }
    true
}

fn highway(shape: &str) -> Scenario {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/highway_lane_change.toml"),
    )
    .unwrap()
    .replace("[[vehicle]]", &format!("[[vehicle]]\nshape = \"{shape}\""));
    Scenario::from_toml_str(&text, Path::new("highway.toml")).unwrap()
}

#[test]
fn vehicle_obstacles_contain_every_footprint_overlap() {
    for shape in ["ellipse", "circle"] {
        let sc = highway(shape);
        let dists = sc.dists();
        let sampler = CounterSampler::new(3);
        let (el, ew) = (sc.ego.length, sc.ego.width);
        let hmax = sc.ego.heading_max.unwrap();
        let mut overlaps = 0;
        for k in 0..20_000u64 {
            let eta = sampler.sample(k, &dists);
            let mut rng = sampler.rng(1_000_000 + k);
            use rand::RngExt;
            let t: f64 = rng.random_range(sc.t0..sc.tf);
            let th: f64 = rng.random_range(-hmax..hmax);
            for ob in &sc.obstacles {
                let v = ob.vehicle().unwrap();
                let mut vars = vec![0.0, 0.0, t];
                vars.extend_from_slice(&eta);
                let c = v.centre(&vars, t);
                let (l, w) = v.size(&vars);
                let x = [
                    c.0 + rng.random_range(-12.0..12.0),
                    c.1 + rng.random_range(-4.0..4.0),
                ];
                if rects_overlap(
                    x,
                    [el / 2.0, ew / 2.0],
                    th,
                    [c.0, c.1],
                    [l / 2.0, w / 2.0],
                    0.0,
                ) {
                    overlaps += 1;
                    assert!(
                        ob.contains(x, t, &eta),
                        "{shape}: overlap at {x:?} (t={t}, θ={th}) outside {{P ≥ 0}}"
                    );
                }
            }
        }
        assert!(
            overlaps > 1000,
            "the test must exercise overlaps, got {overlaps}"
        );
    }
}

/// The ellipse is much tighter than the director circle laterally: for
/// 5 m × 2 m vehicles the circle covers the neighbouring lane centre, the
/// ellipse does not.
#[test]
fn ellipse_leaves_the_neighbouring_lane_free() {
    let eta_mean = |sc: &Scenario| sc.params.iter().map(|p| p.dist.mean()).collect::<Vec<_>>();
    for (shape, covers) in [("circle", true), ("ellipse", false)] {
        let sc = highway(shape);
        let ob = &sc.obstacles[0]; // the leader, lane 0
        let eta = eta_mean(&sc);
        let mut vars = vec![0.0, 0.0, 0.0];
        vars.extend_from_slice(&eta);
        let c = ob.vehicle().unwrap().centre(&vars, 0.0);
        assert_eq!(ob.contains([c.0, c.1 + 4.0], 0.0, &eta), covers, "{shape}");
    }
}

/// The centre of a sampled vehicle is the model's `c(t) = (x1 + offset +
/// speed · t, lane_width · lane)`: the highway file's leader (lane 0, x1 = 35,
/// speed 18, Uniform offset) and ahead (lane 1, x1 = 50, speed 24).
#[test]
fn the_vehicle_centre_is_the_model_formula() {
    let sc = highway("ellipse");
    let eta = CounterSampler::new(3).sample(5, &sc.dists());
    let index = |name: &str| sc.params.iter().position(|p| p.name == name).unwrap();
    let mut vars = vec![0.0, 0.0, 0.0];
    vars.extend_from_slice(&eta);
    for (j, (x1, speed, lane)) in [(0, (35.0, 18.0, 0.0)), (2, (50.0, 24.0, 1.0))] {
        let v = sc.obstacles[j].vehicle().unwrap();
        let offset = vars[3 + index(&format!("{}_offset", sc.obstacles[j].name))];
        for t in [0.0, 1.5, 4.0] {
            assert_eq!(v.centre(&vars, t), (x1 + offset + speed * t, 4.0 * lane));
        }
    }
}

/// `track` is the centre after each step, summed from the place at t0 as a
/// simulator steps a vehicle (the scripted vehicles of the highway-env loop).
#[test]
fn the_track_steps_the_centre_from_t0() {
    let sc = highway("ellipse");
    let eta = CounterSampler::new(0).sample(0, &sc.dists());
    let mut vars = vec![0.0, 0.0, 0.0];
    vars.extend_from_slice(&eta);
    let v = sc.obstacles[1].vehicle().unwrap();
    let (t0, dt) = (0.5, 1.0 / 15.0);
    let (track, lateral) = v.track(&vars, t0, dt, 60);
    assert_eq!((track.len(), lateral.len()), (61, 61));
    let start = v.centre(&vars, t0).0;
    for (n, &x1) in track.iter().enumerate() {
        assert_eq!(x1, start + v.speed_of(&vars) * (n as f64 * dt));
        assert!((x1 - v.centre(&vars, t0 + n as f64 * dt).0).abs() < 1e-9);
        assert_eq!(lateral[n], 4.0); // no lateral_speed: x2 stays the lane's centre line
    }
}

/// The highway file with its "ahead" vehicle cutting in: an uncertain
/// `lateral_speed` moving it from lane 1 towards lane 0.
fn cut_in(shape: &str) -> Scenario {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/highway_lane_change.toml"),
    )
    .unwrap()
    .replace(
        "name = \"ahead\"",
        &format!(
            "shape = \"{shape}\"\nlateral_speed = {{ dist = \"uniform\", low = -1.5, high = -0.5 }}\nname = \"ahead\""
        ),
    );
    Scenario::from_toml_str(&text, Path::new("cut_in.toml")).unwrap()
}

/// A cut-in's centre is `(x1 + offset + speed · t, lane_width · lane + v_lat · t)`
/// with the sampled lateral speed (a parameter of its own), its track steps
/// both coordinates from t0 as a simulator does, bit for bit, and its
/// obstacle (every shape) contains each footprint overlap along that motion.
#[test]
fn a_lateral_speed_moves_the_centre_and_the_obstacle_in_x2() {
    for shape in ["box", "ellipse", "circle"] {
        let sc = cut_in(shape);
        let names: Vec<&str> = sc.params.iter().map(|p| p.name.as_str()).collect();
        let lat = names
            .iter()
            .position(|n| *n == "ahead_lateral_speed")
            .unwrap();
        let j = sc.obstacles.iter().position(|o| o.name == "ahead").unwrap();
        let v = sc.obstacles[j].vehicle().unwrap();
        let sampler = CounterSampler::new(5);
        let (el, ew) = (sc.ego.length, sc.ego.width);
        let mut overlaps = 0;
        for k in 0..5_000u64 {
            let eta = sampler.sample(k, &sc.dists());
            let mut vars = vec![0.0, 0.0, 0.0];
            vars.extend_from_slice(&eta);
            let v_lat = eta[lat];
            assert!((-1.5..=-0.5).contains(&v_lat));
            assert_eq!(v.lateral_speed_of(&vars), v_lat);
            let t = 4.0 * (k as f64 + 0.5) / 5_000.0;
            let c = v.centre(&vars, t);
            assert_eq!(c.1, 4.0 + v_lat * t);
            let mut rng = sampler.rng(1_000_000 + k);
            use rand::RngExt;
            let x = [
                c.0 + rng.random_range(-8.0..8.0),
                c.1 + rng.random_range(-3.0..3.0),
            ];
            let (l, w) = v.size(&vars);
            if rects_overlap(
                x,
                [el / 2.0, ew / 2.0],
                0.0,
                [c.0, c.1],
                [l / 2.0, w / 2.0],
                0.0,
            ) {
                overlaps += 1;
                assert!(
                    sc.obstacles[j].contains(x, t, &eta),
                    "{shape}: {x:?} at t={t}"
                );
            }
        }
        assert!(
            overlaps > 500,
            "{shape}: only {overlaps} overlaps exercised"
        );
        let eta = sampler.sample(0, &sc.dists());
        let mut vars = vec![0.0, 0.0, 0.0];
        vars.extend_from_slice(&eta);
        let (dt, t0) = (1.0 / 15.0, 0.0);
        let (x1s, x2s) = v.track(&vars, t0, dt, 60);
        let (s1, s2) = v.centre(&vars, t0);
        for n in 0..=60 {
            let step = n as f64 * dt;
            assert_eq!(
                (x1s[n], x2s[n]),
                (s1 + v.speed_of(&vars) * step, s2 + eta[lat] * step)
            );
            assert!((x2s[n] - v.centre(&vars, t0 + step).1).abs() < 1e-12);
        }
        assert_eq!(v.expected_centre(2.0)[1], 4.0 - 1.0 * 2.0);
    }
}

/// Lanes of the highway file (2 lanes of 4 m): a centre is in its lane, the
/// boundary x2 = 2 goes to the even lane 0 (ties to even), positions off the
/// road to the nearest outer lane.
#[test]
fn lane_of_is_the_nearest_lane_centre() {
    let sc = highway("ellipse");
    let road = sc.road.as_ref().unwrap();
    assert_eq!((road.lane_of(0.0), road.lane_of(4.0)), (0, 1));
    assert_eq!(
        (road.lane_of(1.999), road.lane_of(2.0), road.lane_of(2.001)),
        (0, 0, 1)
    );
    assert_eq!((road.lane_of(-7.0), road.lane_of(30.0)), (0, 1));
    assert_eq!(sc.lane_of(4.0), Some(1));
    assert_eq!(sc.goal_lane(), Some(1));
}

/// The highway goal: lane 1 (x2 = 4) within half a lane (2 m), x1 in [60, 130].
#[test]
fn the_goal_lane_is_reached_within_half_a_lane_in_the_window() {
    let sc = highway("ellipse");
    assert!(sc.goal_reached([95.0, 4.0]));
    assert!(sc.goal_reached([60.0, 2.0]) && sc.goal_reached([130.0, 6.0]));
    assert!(!sc.goal_reached([59.9, 4.0]) && !sc.goal_reached([95.0, 1.99]));
    assert!(!sc.goal_reached([95.0, 0.0]));
}
