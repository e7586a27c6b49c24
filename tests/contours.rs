//! Risk contours: the seed's Example A polynomials, and Monte Carlo evidence
//! that points on and outside each Δ-contour have collision probability ≤ Δ.

mod common;

use common::scenario;
use deltalane::contour::{boundary_points, FactorContour, RiskContour};
use deltalane::obstacle::MomentPolys;
use deltalane::poly::Poly;
use deltalane::uncertainty::CounterSampler;

fn coef(p: &Poly, e: &[u8]) -> f64 {
    p.terms()
        .find(|(m, _)| m[..] == e[..])
        .map(|(_, c)| c)
        .unwrap_or(0.0)
}

/// Seed Example A: `E[P] = 0.1333 − x1² − x2²` and
/// `E[P²] = x1⁴ + 2x1²x2² − 4x1²/15 + x2⁴ − 4x2²/15 + 0.0184`.
#[test]
fn example_a_moment_polynomials_match_the_seed() {
    let sc = scenario("example_a.toml");
    let c = &sc.contours()[0];
    let (m, s) = (&c.factors[0].moments.mean, &c.factors[0].moments.second);
    // E[η1²] + E[η2²] = 0.37/3 + 0.01 = 0.13333…
    assert!((coef(m, &[0, 0, 0, 0, 0]) - (0.37 / 3.0 + 0.01)).abs() < 1e-12);
    assert!((coef(m, &[0, 0, 0, 0, 0]) - 0.1333).abs() < 5e-5);
    assert_eq!(coef(m, &[2, 0, 0, 0, 0]), -1.0);
    assert_eq!(coef(m, &[0, 2, 0, 0, 0]), -1.0);
    assert_eq!(m.n_terms(), 3);
    assert!((coef(s, &[4, 0, 0, 0, 0]) - 1.0).abs() < 1e-14);
    assert!((coef(s, &[2, 2, 0, 0, 0]) - 2.0).abs() < 1e-14);
    assert!((coef(s, &[0, 4, 0, 0, 0]) - 1.0).abs() < 1e-14);
    assert!((coef(s, &[2, 0, 0, 0, 0]) + 4.0 / 15.0).abs() < 1e-12);
    assert!((coef(s, &[0, 2, 0, 0, 0]) + 4.0 / 15.0).abs() < 1e-12);
    // E[(η1² + η2²)²] = E[η1⁴] + 2E[η1²]E[η2²] + E[η2⁴] = 0.01845…
    let e4 = (0.4f64.powi(5) - 0.3f64.powi(5)) / 0.5 + 2.0 * (0.37 / 3.0) * 0.01 + 3e-4;
    assert!((coef(s, &[0, 0, 0, 0, 0]) - e4).abs() < 1e-12);
    assert!((coef(s, &[0, 0, 0, 0, 0]) - 0.0184).abs() < 1e-4);
    assert_eq!(s.n_terms(), 6);
}

/// The Cantelli bound and the contour constraints agree: a point is in the
/// inner Δ-contour exactly when E[P] ≤ 0 and Var/(Var+E²) ≤ Δ (eq. (8)).
#[test]
fn contour_constraints_agree_with_the_cantelli_bound() {
    let sc = scenario("example_a.toml");
    let c = sc.contours()[0].at_delta(0.1);
    for i in 0..200 {
        let r = 0.3 + 0.005 * i as f64;
        let x = [r * 0.6, r * 0.8];
        let b = c.bound_at(x, 0.0);
        if (b - 0.1).abs() > 1e-9 {
            assert_eq!(c.contains(x, 0.0), b <= 0.1, "r = {r}, bound = {b}");
        }
    }
}

/// Monte Carlo (seed 11, 40 000 samples per point): on and outside the
/// Δ-contour of Examples A and B, the empirical collision frequency stays
/// below Δ. Threshold: Δ + 4 binomial standard errors at p = Δ (a false
/// failure has probability < 1e-4 per point if the bound holds).
#[test]
fn points_outside_each_contour_have_risk_at_most_delta() {
    for (file, times) in [
        ("example_a.toml", vec![0.0]),
        ("example_b.toml", vec![0.0, 0.5, 1.0]),
    ] {
        let sc = scenario(file);
        let ob = &sc.obstacles[0];
        let dists = sc.dists();
        for &delta in &[0.03, 0.1, 0.3] {
            let c = sc.contours()[0].at_delta(delta);
            for &t in &times {
                let centre = centre_of(&sc, 0, &c, t);
                for k in 0..8 {
                    let ang = k as f64 * std::f64::consts::PI / 4.0;
                    let dir = [ang.cos(), ang.sin()];
                    // Boundary along this ray: bisection on contains().
                    let (mut lo, mut hi) = (0.0, 3.0);
                    assert!(c.contains([centre[0] + hi * dir[0], centre[1] + hi * dir[1]], t));
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        if c.contains([centre[0] + mid * dir[0], centre[1] + mid * dir[1]], t) {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    for extra in [0.0, 0.02] {
                        let x = [
                            centre[0] + (hi + extra) * dir[0],
                            centre[1] + (hi + extra) * dir[1],
                        ];
                        let n = 40_000u64;
                        let sampler = CounterSampler::new(11);
                        let hits = (0..n)
                            .filter(|&s| ob.contains(x, t, &sampler.sample(s, &dists)))
                            .count();
                        let p = hits as f64 / n as f64;
                        let se = (delta * (1.0 - delta) / n as f64).sqrt();
                        assert!(
                            p <= delta + 4.0 * se,
                            "{file} Δ={delta} t={t} ray {k} +{extra}: empirical {p} > Δ"
                        );
                    }
                }
            }
        }
    }
}

/// The drawn/logged contour points lie on the contour's boundary: in the
/// contour (risk ≤ Δ) there, out of it 0.1 % closer to the expected centre.
#[test]
fn boundary_points_lie_on_the_contour() {
    for (file, t) in [
        ("example_a.toml", 0.0),
        ("example_b.toml", 0.5),
        ("highway_lane_change.toml", 2.0),
    ] {
        let sc = scenario(file);
        let c = &sc.contours()[0];
        let centre = centre_of(&sc, 0, c, t);
        let pts = c.boundary(centre, t, 24);
        assert_eq!(pts.len(), 24, "{file}");
        for p in pts {
            assert!(c.contains(p, t), "{file}: {p:?}");
            let q = [
                centre[0] + 0.999 * (p[0] - centre[0]),
                centre[1] + 0.999 * (p[1] - centre[1]),
            ];
            assert!(
                !c.contains(q, t),
                "{file}: {q:?} should be inside the risky region"
            );
        }
    }
}

/// Reference for `boundary`: the first contained radius along the ray from
/// `centre` in direction `dir`, by doubling then bisection on
/// `RiskContour::contains` (the previous implementation, bisected to 1e-13
/// of the radius instead of 1e-6); `None` after 60 doublings.
fn bisected_radius(c: &RiskContour, centre: [f64; 2], dir: [f64; 2], t: f64) -> Option<f64> {
    let at = |r: f64| [centre[0] + r * dir[0], centre[1] + r * dir[1]];
    if c.contains(centre, t) {
        return Some(0.0);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut doublings = 0;
    while !c.contains(at(hi), t) {
        lo = hi;
        hi *= 2.0;
        doublings += 1;
        if doublings > 60 {
            return None;
        }
    }
    while hi - lo > 1e-13 * hi {
        let mid = 0.5 * (lo + hi);
        if c.contains(at(mid), t) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The exact boundary points agree with doubling-and-bisection on
/// `contains` to 1e-6 of the radius, ray by ray, and are in the contour, for
/// every obstacle of every scenario with obstacles, at several times and Δ;
/// the free function taking the moments gives the same points as
/// `RiskContour::boundary`.
#[test]
fn boundary_points_match_bisection_on_contains() {
    let rays = 24;
    let mut compared = 0;
    for file in [
        "example_a.toml",
        "example_b.toml",
        "example_c.toml",
        "example_d.toml",
        "lane_change.toml",
        "lane_change_paper.toml",
        "highway_lane_change.toml",
    ] {
        let sc = scenario(file);
        assert!(!sc.obstacles.is_empty(), "{file}");
        let (t0, tf) = (sc.t0, sc.tf);
        for (j, (ob, contour)) in sc.obstacles.iter().zip(sc.contours()).enumerate() {
            for &delta in &[0.01, 0.05, 0.3] {
                let c = contour.at_delta(delta);
                for s in [0.0, 0.3, 0.5, 1.0] {
                    let t = t0 + s * (tf - t0);
                    let centre = centre_of(&sc, j, &c, t);
                    let pts = boundary_points(&c.factors, centre, t, rays);
                    assert_eq!(pts, c.boundary(centre, t, rays), "{file} {}", ob.name);
                    let expected: Vec<(f64, [f64; 2])> = (0..rays)
                        .filter_map(|k| {
                            let a = std::f64::consts::TAU * k as f64 / rays as f64;
                            let dir = [a.cos(), a.sin()];
                            bisected_radius(&c, centre, dir, t).map(|r| (r, dir))
                        })
                        .collect();
                    let what = format!("{file} {} Δ={delta} t={t}", ob.name);
                    assert_eq!(pts.len(), expected.len(), "{what}: rays with a point");
                    for (p, (r, dir)) in pts.iter().zip(&expected) {
                        let d = [p[0] - centre[0], p[1] - centre[1]];
                        let rp = d[0] * dir[0] + d[1] * dir[1];
                        let off = (d[0] * dir[1] - d[1] * dir[0]).abs();
                        let tol = 1e-6 * r.max(1e-9);
                        assert!(off <= tol, "{what}: {p:?} off the ray {dir:?}");
                        assert!(c.contains(*p, t), "{what}: {p:?} not in the contour");
                        assert!(
                            (rp - r).abs() <= tol,
                            "{what}: radius {rp} along {dir:?}, bisection gives {r}"
                        );
                        compared += 1;
                    }
                }
            }
        }
    }
    assert!(compared > 1000, "only {compared} points compared");
}

/// A ray along which the contour is never reached gives no point: here
/// `E[P²]` grows faster than `E[P]²/(1−Δ)`, so `g2 < 0` wherever `E[P] ≤ 0`.
#[test]
fn rays_that_never_reach_the_contour_give_no_point() {
    let x = |v| Poly::var(3, v);
    let r2 = x(0).mul(&x(0)).add(&x(1).mul(&x(1)));
    let mean = Poly::constant(3, 1.0).sub(&r2);
    let second = mean.mul(&mean).add(&r2.mul(&r2).scale(10.0));
    let moments = MomentPolys { mean, second };
    let factor = |m: &MomentPolys| [FactorContour::new(m.clone(), 0.05, None, (0.0, 1.0))];
    assert!(boundary_points(&factor(&moments), [0.0, 0.0], 0.0, 16).is_empty());
    // With a small variance the same shape has a contour at every ray.
    let second = moments
        .mean
        .mul(&moments.mean)
        .add(&Poly::constant(3, 0.01));
    let moments = MomentPolys { second, ..moments };
    let pts = boundary_points(&factor(&moments), [0.0, 0.0], 0.0, 16);
    assert_eq!(pts.len(), 16);
    // g2 = 0.05 E[P]² − 0.0095 ≥ 0 with E[P] = 1 − r² ≤ 0: E[P] ≤ −√0.19.
    let m = -(0.95f64 * 0.01 / 0.05).sqrt();
    let r = (1.0 - m).sqrt();
    for p in pts {
        assert!(
            ((p[0] * p[0] + p[1] * p[1]).sqrt() - r).abs() < 1e-6 * r,
            "{p:?}"
        );
    }
}

/// The scenario builds its moments once and its contours once per set of
/// Δ_j, and the planner, the validator and the bindings read them from it
/// (`Scenario::contours`). A scenario made with another Δ shares the moments
/// (they do not involve Δ) but must not keep the contours of the old Δ: the
/// safety bug this guards against is a plan certified against contours of a
/// larger Δ than the one it reports.
#[test]
fn a_scenario_shares_its_moments_and_never_keeps_contours_of_a_stale_delta() {
    let sc = scenario("lane_change.toml");
    // Built before the derived scenarios are made, so they could inherit it.
    let at_file = sc.contours();
    assert!(at_file.iter().all(|c| c.delta == 0.1));
    // The moments are those of each obstacle on its own (seed §4.1).
    let dists = sc.dists();
    for (ob, m) in sc.obstacles.iter().zip(sc.moments()) {
        for (p, f) in ob.polys.iter().zip(m) {
            assert_eq!(f.polys, MomentPolys::of(p, &dists), "{}", ob.name);
        }
    }

    let wider = sc.with_delta(0.3).unwrap();
    assert!(std::ptr::eq(wider.moments(), sc.moments()));
    for ((c, ob), old) in wider.contours().iter().zip(&wider.obstacles).zip(at_file) {
        assert_eq!(c.delta, 0.3, "{}", ob.name);
        assert_eq!(c.delta, ob.delta, "{}", ob.name);
        assert_eq!(*c, old.at_delta(0.3), "{}", ob.name);
        assert_ne!(c.factors[0].g2, old.factors[0].g2, "{}", ob.name);
    }

    // The same Δ_j, or other pieces: the contours themselves are shared.
    assert!(std::ptr::eq(
        sc.with_delta(0.1).unwrap().contours(),
        at_file
    ));
    assert!(std::ptr::eq(
        sc.with_segments(3).unwrap().contours(),
        at_file
    ));
    assert!(std::ptr::eq(
        deltalane::planner::Contours::of(&sc).risk,
        at_file
    ));
}

/// A scenario made with another Δ before anything was built gets the
/// contours of its own Δ_j, and the original still those of the file's Δ.
#[test]
fn contours_built_after_with_delta_belong_to_each_scenario() {
    let sc = scenario("lane_change.toml");
    let wider = sc.with_delta(0.3).unwrap();
    assert!(wider.contours().iter().all(|c| c.delta == 0.3));
    assert!(sc.contours().iter().all(|c| c.delta == 0.1));
    assert!(std::ptr::eq(wider.moments(), sc.moments()));
}

/// The centre a contour is drawn from: a vehicle's expected centre, else
/// the maximiser of the first polynomial's `E[P]`.
fn centre_of(sc: &deltalane::scenario::Scenario, j: usize, c: &RiskContour, t: f64) -> [f64; 2] {
    match sc.obstacles[j].vehicle() {
        Some(v) => v.expected_centre(t),
        None => c.centre(t),
    }
}
