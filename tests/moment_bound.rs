//! The higher-order moment bound and the vehicles as boxes: the bound is
//! valid against exact probabilities, it tightens Cantelli's, and the
//! highway lane change is certified down to Δ = 10⁻⁴, in its lane, with a
//! Monte Carlo truth below Δ.

mod common;

use common::{highway_with_vehicle, scenario};
use deltalane::contour::{cantelli, MomentBound};
use deltalane::montecarlo::{validate_plan, ValidationSettings};
use deltalane::obstacle::central_moments_in_time;
use deltalane::planner::{plan, verify, PlanOptions, PlanStatus, PlannerKind};
use deltalane::poly::{parse_expr, Poly, UPoly};
use deltalane::scenario::Scenario;
use deltalane::uncertainty::{CounterSampler, Distribution};

/// `P = η − d` for one parameter: `Prob(P ≥ 0) = Prob(η ≥ d)`.
fn shifted(d: f64) -> Poly {
    let names = ["x1", "x2", "t", "eta"];
    parse_expr(
        &format!("eta - {d}"),
        4,
        &|s| names.iter().position(|n| *n == s),
        &names,
    )
    .unwrap()
}

/// The bound of `P = η − d` at Δ, with the order and shift chosen for Δ.
fn bound_of(dist: Distribution, d: f64, delta: f64) -> (f64, MomentBound) {
    let mu = central_moments_in_time(&shifted(d), &[dist], 24, 20_000).unwrap();
    let b = MomentBound::choose(&mu, delta, 0.0, 1.0).unwrap();
    (b.bound(dist.mean() - d, 0.0), b)
}

#[test]
fn the_moment_bound_never_undercuts_the_exact_tail() {
    // Uniform on [−3, 3]: Prob(η ≥ d) = (3 − d)/6; normal N(0, 1): the tail of erfc.
    for delta in [0.1, 0.01, 1e-3, 1e-4] {
        for k in 1..40 {
            let d = 0.1 * k as f64;
            let (b, _) = bound_of(
                Distribution::Uniform {
                    low: -3.0,
                    high: 3.0,
                },
                d,
                delta,
            );
            let exact = ((3.0 - d) / 6.0).max(0.0);
            assert!(b >= exact, "uniform d = {d}: bound {b} < exact {exact}");
            let (b, _) = bound_of(
                Distribution::Normal {
                    mean: 0.0,
                    std: 1.0,
                },
                d,
                delta,
            );
            let exact = 0.5 * statrs::function::erf::erfc(d / 2f64.sqrt());
            assert!(b >= exact, "normal d = {d}: bound {b} < exact {exact}");
        }
    }
}

#[test]
fn where_the_radius_is_kept_the_bound_is_delta_and_beyond_it_less() {
    for dist in [
        Distribution::Uniform {
            low: -3.0,
            high: 3.0,
        },
        Distribution::Normal {
            mean: 0.0,
            std: 0.5,
        },
        Distribution::Beta { a: 2.0, b: 5.0 },
        Distribution::Gamma {
            shape: 2.0,
            scale: 0.5,
        },
    ] {
        for delta in [0.05, 1e-3] {
            let (_, b) = bound_of(dist, 0.0, delta);
            let r = b.radius(0.0, 1.0);
            // P = η: −E[P] = −m; at −E[P] = r the bound is Δ.
            let at = b.bound(-r, 0.0);
            assert!(
                (at - delta).abs() <= 1e-9 * delta,
                "{dist:?}: {at} vs Δ = {delta}"
            );
            assert!(b.bound(-r - 0.1, 0.0) < delta, "{dist:?}");
        }
    }
}

/// At order 2 and its best shift the bound is Cantelli's: the radius is
/// `σ √((1−Δ)/Δ)`.
#[test]
fn order_two_with_its_best_shift_is_cantelli() {
    let dist = Distribution::Normal {
        mean: 0.0,
        std: 2.0,
    };
    let mu: Vec<UPoly> = central_moments_in_time(&shifted(0.0), &[dist], 2, 100).unwrap();
    assert_eq!(mu.len(), 3);
    for delta in [0.3, 0.05, 1e-3] {
        let b = MomentBound::choose(&mu, delta, 0.0, 1.0).unwrap();
        assert_eq!(b.order, 2);
        let cantelli_radius = 2.0 * ((1.0 - delta) / delta).sqrt();
        let r = b.radius(0.0, 1.0);
        assert!(
            (r - cantelli_radius).abs() <= 1e-6 * cantelli_radius,
            "{r} vs {cantelli_radius}"
        );
        assert!((cantelli(-r, r * r + 4.0) - delta).abs() < 1e-6);
    }
}

/// The central moments of `2 η1 − η2 t + x1` (η1 uniform, η2 normal) in
/// time, against the closed form `E[(2 U − N t)^j]` summed by hand.
#[test]
fn central_moments_in_time_are_exact() {
    let names = ["x1", "x2", "t", "a", "b"];
    let p = parse_expr(
        "2*a - b*t + x1",
        5,
        &|s| names.iter().position(|n| *n == s),
        &names,
    )
    .unwrap();
    let u = Distribution::Uniform {
        low: 1.0,
        high: 2.0,
    };
    let n = Distribution::Normal {
        mean: 3.0,
        std: 0.5,
    };
    let mu = central_moments_in_time(&p, &[u, n], 6, 10_000).unwrap();
    let (cu, cn) = (u.central_moments(6), n.central_moments(6));
    let binom = |n: usize, k: usize| (0..k).fold(1.0, |a, i| a * (n - i) as f64 / (i + 1) as f64);
    for t in [0.0f64, 0.5, 2.0] {
        for (j, m) in mu.iter().enumerate() {
            // E[(2 ζ1 − t ζ2)^j] with independent centred ζ.
            let want: f64 = (0..=j)
                .map(|k| {
                    binom(j, k)
                        * 2f64.powi(k as i32)
                        * cu[k]
                        * (-t).powi((j - k) as i32)
                        * cn[j - k]
                })
                .sum();
            assert!(
                (m.eval(t) - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "j = {j}, t = {t}"
            );
        }
    }
    // A parameter multiplying x1 makes them depend on the position: none.
    let q = parse_expr(
        "a*x1 - b",
        5,
        &|s| names.iter().position(|n| *n == s),
        &names,
    )
    .unwrap();
    assert!(central_moments_in_time(&q, &[u, n], 6, 10_000).is_none());
}

/// Validates `p` with `samples` samples of `seed` and asserts, for every
/// obstacle, that the upper 95 % Clopper–Pearson bound of its largest
/// per-instant collision frequency is at most its Δ_j; the report.
fn assert_sound(
    sc: &Scenario,
    p: &deltalane::planner::Plan,
    samples: u64,
    seed: u64,
    what: &str,
) -> deltalane::montecarlo::ValidationReport {
    let settings = ValidationSettings {
        samples,
        seed,
        ..ValidationSettings::default()
    };
    let r = validate_plan(sc, p, None, &settings).unwrap();
    for o in &r.per_obstacle {
        assert!(
            o.pointwise_max.hi <= o.delta,
            "{what}, {}: {:?} > Δ = {}",
            o.name,
            o.pointwise_max,
            o.delta
        );
    }
    r
}

fn highway_at(delta: f64) -> Scenario {
    scenario("highway_lane_change.toml")
        .with_delta(delta)
        .unwrap()
}

/// The feasibility targets: Certified at Δ = 0.05 … 10⁻⁴, ending
/// within 0.5 m of the target lane's centre, never more than 0.5 m beyond
/// the centre of a lane it uses.
#[test]
fn the_highway_lane_change_is_certified_down_to_delta_1e_4_and_keeps_to_its_lanes() {
    for delta in [0.05, 0.01, 1e-3, 1e-4] {
        let sc = highway_at(delta);
        let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
        assert_eq!(
            p.status,
            PlanStatus::Certified,
            "Δ = {delta}: {}",
            p.message
        );
        let end = p.waypoints.last().unwrap()[1];
        assert!((end - 4.0).abs() <= 0.5, "Δ = {delta}: ends at x2 = {end}");
        for w in &p.waypoints {
            assert!(w[1] >= -0.5 && w[1] <= 4.5, "Δ = {delta}: waypoint {w:?}");
        }
        for o in &p.obstacles {
            assert!(
                o.max_risk_bound <= o.delta * (1.0 + 1e-9),
                "{}: {}",
                o.name,
                o.max_risk_bound
            );
            assert!(
                o.bounds.iter().all(|b| b.starts_with("moments(")),
                "{:?}",
                o.bounds
            );
        }
    }
}

/// Soundness by Monte Carlo (2·10⁶ samples, seed 13): the upper 95 %
/// Clopper–Pearson bound of the largest per-instant collision frequency is
/// below Δ = 0.01 for every vehicle of the certified plan.
#[test]
fn the_certified_highway_plan_at_delta_0_01_keeps_its_monte_carlo_risk_below_delta() {
    let sc = highway_at(0.01);
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    let r = assert_sound(&sc, &p, 2_000_000, 13, "highway");
    for o in &r.per_obstacle {
        // The certified value bounds the truth as well.
        assert!(o.pointwise_max.lo <= o.bound_max + 1e-12, "{}", o.name);
    }
}

/// Lateral separation now counts: at the centre of the adjacent lane, level
/// with a vehicle, the bound is below 10⁻³ (Cantelli's on the old ellipse
/// was 0.019).
#[test]
fn the_centre_of_the_adjacent_lane_level_with_a_vehicle_is_nearly_risk_free() {
    let sc = scenario("highway_lane_change.toml");
    for (o, c) in sc.obstacles.iter().zip(sc.contours()) {
        let v = o.vehicle().unwrap();
        let other = if v.lane == 0 { 4.0 } else { 0.0 };
        for t in [0.0, 2.0, 4.0] {
            let x1 = v.expected_centre(t)[0];
            let b = c.bound_at([x1, other], t);
            assert!(b <= 1e-3, "{} at t = {t}: {b}", o.name);
        }
    }
}

/// Example A at Δ = 0.01: the contour radius under the moment bound removes
/// at least three quarters of Cantelli's excess over the exact radius (the
/// 0.99-quantile of √(η1² + η2²), from 10⁶ samples of seed 5 with an upper
/// 95 % order-statistic bound).
#[test]
fn example_a_moment_radius_removes_three_quarters_of_cantellis_excess() {
    let text = std::fs::read_to_string("scenarios/example_a.toml").unwrap();
    let at = |bound: &str| {
        let t = text
            .replace("delta = 0.1", "delta = 0.01")
            .replace("bound = \"cantelli\"", &format!("bound = \"{bound}\""));
        let sc = Scenario::from_toml_str(&t, std::path::Path::new("example_a.toml")).unwrap();
        let c = &sc.contours()[0];
        let pts = c.boundary(c.centre(0.0), 0.0, 16);
        pts.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max)
    };
    let (r_cantelli, r_moments) = (at("cantelli"), at("moments"));
    assert!((r_cantelli - 0.6155).abs() < 1e-4, "{r_cantelli}");
    let n = 1_000_000usize;
    let dists = [
        Distribution::Uniform {
            low: 0.3,
            high: 0.4,
        },
        Distribution::Normal {
            mean: 0.0,
            std: 0.1,
        },
    ];
    let sampler = CounterSampler::new(5);
    let mut radii: Vec<f64> = (0..n as u64)
        .map(|k| {
            let e = sampler.sample(k, &dists);
            e[0].hypot(e[1])
        })
        .collect();
    radii.sort_by(f64::total_cmp);
    // Upper 95 % bound on the 0.99-quantile: the order statistic at
    // n·0.99 + 1.645 √(n·0.99·0.01).
    let rank = (n as f64 * 0.99 + 1.645 * (n as f64 * 0.99 * 0.01).sqrt()).ceil() as usize;
    let r_exact_hi = radii[rank];
    let removed = (r_cantelli - r_moments) / (r_cantelli - r_exact_hi);
    assert!(
        r_moments >= radii[(n as f64 * 0.99) as usize],
        "the bound cannot beat the truth"
    );
    assert!(
        removed >= 0.75,
        "moments {r_moments}, exact ≤ {r_exact_hi}: {removed}"
    );
}

/// Tampering: an entry moved to another of the obstacle's polynomials (one
/// the ego is not clear of on that piece) fails verification.
#[test]
fn a_certificate_moved_to_another_polynomial_fails() {
    let sc = highway_at(1e-3);
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    let set = deltalane::planner::contour_constraints(&sc);
    let mut cert = p.certificate.clone().unwrap();
    assert!(verify(&mut cert, &set, &p.trajectory()).certified());
    // The leader on the first piece: the ego is behind it (polynomial 0),
    // and in its lane, so not clear of the half-plane above it (3).
    let e = cert
        .entries
        .iter_mut()
        .find(|e| e.piece == 0 && e.obstacle == 0)
        .unwrap();
    assert_eq!(e.factor, 0);
    e.factor = 3;
    let v = verify(&mut cert, &set, &p.trajectory());
    assert!(!v.certified(), "{v:?}");
}

/// The degree-4 and degree-6 obstacles plan Certified at s = 2, 4 and 8
/// under the moment bound, whose constraint keeps the obstacle's degree;
/// under Cantelli's (degree 8 and 12) the status is never a solver error.
#[test]
fn degree_four_and_six_obstacles_plan_certified_at_two_four_and_eight_pieces() {
    for file in ["quartic_obstacle.toml", "sextic_obstacle.toml"] {
        for s in [2, 4, 8] {
            let sc = scenario(file).with_segments(s).unwrap();
            let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
            assert_eq!(
                p.status,
                PlanStatus::Certified,
                "{file}, s = {s}: {}",
                p.message
            );
            assert_eq!(p.obstacles[0].bounds.len(), 1);
            assert!(p.obstacles[0].bounds[0].starts_with("moments("));
            let text = std::fs::read_to_string(format!("scenarios/{file}"))
                .unwrap()
                .replace(
                    "segments = 2",
                    &format!("segments = {s}\nbound = \"cantelli\""),
                );
            let sc = Scenario::from_toml_str(&text, std::path::Path::new(file)).unwrap();
            let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
            assert_ne!(
                p.status,
                PlanStatus::SolverError,
                "{file}, s = {s}: {}",
                p.message
            );
        }
    }
}

#[test]
fn the_gamma_central_moments_come_from_its_cumulants() {
    let (k, th) = (2.5, 0.8);
    let m = Distribution::Gamma {
        shape: k,
        scale: th,
    }
    .central_moments(4);
    let want = [
        1.0,
        0.0,
        k * th * th,
        2.0 * k * th.powi(3),
        (3.0 * k * k + 6.0 * k) * th.powi(4),
    ];
    for (a, b) in m.iter().zip(want) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
}

/// A beta with large parameters has tiny central moments that the binomial
/// sum over raw moments cannot resolve: the order is capped where the
/// rounding would exceed 10⁻¹⁰ of a moment, and what is kept is consistent
/// (Lyapunov: `μ_{2k}^{1/2k}` grows with k).
#[test]
fn central_moments_that_rounding_cannot_resolve_cap_the_order() {
    let dist = Distribution::Beta { a: 400.0, b: 400.0 };
    let mu = central_moments_in_time(&shifted(0.0), &[dist], 24, 20_000).unwrap();
    let kept = mu.len() - 1;
    assert!((2..24).contains(&kept), "order {kept}");
    let mut last = 0.0;
    for j in (2..=kept).step_by(2) {
        let v = mu[j].eval(0.0);
        assert!(v > 0.0);
        let root = v.powf(1.0 / j as f64);
        assert!(root >= last * (1.0 - 1e-9), "order {j}: {root} < {last}");
        last = root;
    }
    let uniform = Distribution::Uniform {
        low: -1.0,
        high: 1.0,
    };
    assert_eq!(
        central_moments_in_time(&shifted(0.0), &[uniform], 24, 20_000)
            .unwrap()
            .len(),
        25
    );
}

/// Two scenarios the shipped ones do not cover, certified and checked by
/// Monte Carlo (10⁶ samples, seed 21, upper 95 % bound of the largest
/// per-instant frequency ≤ Δ): a follower with an uncertain speed (its
/// central moments grow with t, so each piece takes the largest on its
/// interval), and a static box written as a list of expressions.
#[test]
fn uncertain_speeds_and_expression_lists_are_certified_and_sound() {
    let highway = std::fs::read_to_string("scenarios/highway_lane_change.toml").unwrap();
    let fast = highway.replacen(
        "speed = 26.0",
        "speed = { dist = \"normal\", mean = 26.0, std = 0.5 }",
        1,
    );
    assert_ne!(fast, highway);
    let boxed = std::fs::read_to_string("scenarios/example_c.toml")
        .unwrap()
        .replace("bound = \"cantelli\"", "bound = \"moments\"");
    let boxed = match boxed.find("[[obstacle]]") {
        Some(i) => format!(
            "{}[[obstacle]]\nname = \"block\"\nexpr = [\"x1 + eta1 - 0.1\", \"eta1 + 0.1 - x1\", \"x2 + 0.3\", \"0.3 - x2\"]\n",
            &boxed[..i]
        ),
        None => panic!("example_c has an obstacle"),
    };
    for (name, text, delta) in [
        ("fast follower", fast, 0.01),
        ("expression box", boxed, 0.05),
    ] {
        let sc = Scenario::from_toml_str(&text, std::path::Path::new("test.toml"))
            .unwrap()
            .with_delta(delta)
            .unwrap();
        let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
        assert_eq!(p.status, PlanStatus::Certified, "{name}: {}", p.message);
        assert_sound(&sc, &p, 1_000_000, 21, name);
    }
}

/// Cells: a vehicle in the target lane, level with the ego at t0 and
/// faster, is cleared by being beside it early in a piece and behind it
/// later. With each piece split in two cells, each keeping its own
/// polynomial, the obstacle-free shortest path at s = 2 is certified as it
/// is; with one polynomial per whole piece the same trajectory is not.
#[test]
fn a_piece_split_in_cells_certifies_beside_then_behind() {
    let sc = highway_with_vehicle("passer", 1, 0.0, 33.0)
        .with_delta(0.01)
        .unwrap()
        .with_segments(2)
        .unwrap();
    let p = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    let mut set = deltalane::planner::contour_constraints(&sc);
    assert_eq!(set.cells, 2);
    let traj = p.trajectory();
    let cert = deltalane::planner::certify(&set, &traj).unwrap();
    // The passer (the first vehicle) on the first piece: the polynomial of each cell.
    let of_cell = |k: usize| -> Vec<usize> {
        let mut f: Vec<usize> = cert
            .entries
            .iter()
            .filter(|e| e.obstacle == 0 && e.piece == 0 && e.cell == k)
            .map(|e| e.factor)
            .collect();
        f.dedup();
        f
    };
    let (first, second) = (of_cell(0), of_cell(1));
    assert!(
        first.len() == 1 && second.len() == 1,
        "{first:?} {second:?}"
    );
    // below it in x2 (its lateral half-plane, 2), then behind it (0)
    assert_eq!((first[0], second[0]), (2, 0));
    set.cells = 1;
    let mut whole = deltalane::planner::certify(&set, &traj).unwrap();
    assert!(!verify(&mut whole, &set, &traj).certified());
}
