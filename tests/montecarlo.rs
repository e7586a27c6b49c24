//! Specifications of the Monte Carlo risk validator (`deltalane::montecarlo`).

mod common;

use std::path::Path;

use deltalane::montecarlo::{
    clopper_pearson, validate_plan, validate_trajectory, CompiledTrajectory, MonteCarloError,
    StoppedBy, ValidationReport, ValidationSettings, Verdict, DEFAULT_TIME_LIMIT_S,
    TIME_CHECK_SAMPLES,
};
use deltalane::planner::{plan, PlanOptions, PlanStatus, PlannerKind};
use deltalane::scenario::Scenario;
use deltalane::trajectory::Trajectory;
use deltalane::uncertainty::{CounterSampler, Distribution};

// ---------------------------------------------------------------- helpers

/// A scenario on t ∈ [0, 1] with the given `[parameters]` lines and obstacles.
fn scenario(params: &str, obstacles: &[(&str, &str)]) -> Scenario {
    let mut text = String::from(
        "name = \"test\"\n[horizon]\nt0 = 0.0\ntf = 1.0\n[ego]\nstart = [0.0, 0.0]\ngoal = [2.0, 1.0]\n\
         [planner]\ndelta = 0.05\nsegments = 4\n[parameters]\n",
    );
    text.push_str(params);
    text.push('\n');
    for (name, expr) in obstacles {
        text.push_str(&format!(
            "[[obstacle]]\nname = \"{name}\"\nexpr = \"{expr}\"\n"
        ));
    }
    Scenario::from_toml_str(&text, Path::new("test.toml")).expect("test scenario is valid")
}

/// The seed's static disk of uncertain radius r ~ Uniform[0.3, 0.5].
fn disk() -> Scenario {
    scenario(
        "r = { dist = \"uniform\", low = 0.3, high = 0.5 }",
        &[("disk", "r^2 - x1^2 - x2^2")],
    )
}

/// The seed's §6.1 lane change: two moving uncertain disks.
fn lane_change() -> Scenario {
    scenario(
        "eta1 = { dist = \"uniform\", low = -0.1, high = 0.1 }\neta2 = { dist = \"normal\", mean = 0.0, std = 0.1 }",
        &[
            ("lead", "eta1^2 + eta2^2 - (x1 - (t + 0.4 + eta1))^2 - x2^2"),
            ("adjacent", "eta1^2 + eta2^2 - (x1 - (2*t + 0.6 + eta1))^2 - (x2 - 1)^2"),
        ],
    )
}

/// `n` uniform numbers in [lo, hi], the k-th draw of `seed`.
fn uniforms(seed: u64, k: u64, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    CounterSampler::new(seed).sample(k, &vec![Distribution::Uniform { low: lo, high: hi }; n])
}

/// `P_j(x, t, η)` by direct evaluation of the obstacle polynomial.
fn value(s: &Scenario, j: usize, x: [f64; 2], t: f64, eta: &[f64]) -> f64 {
    let mut vars = vec![x[0], x[1], t];
    vars.extend_from_slice(eta);
    s.obstacles[j]
        .polys
        .iter()
        .map(|p| p.eval(&vars))
        .fold(f64::INFINITY, f64::min)
}

/// Where the trajectory is at local time τ of piece i, and when.
fn on_piece(traj: &Trajectory, i: usize, tau: f64) -> ([f64; 2], f64) {
    let (a, b) = (traj.waypoints[i], traj.waypoints[i + 1]);
    let (t0, t1) = (traj.times[i], traj.times[i + 1]);
    (
        [a[0] + tau * (b[0] - a[0]), a[1] + tau * (b[1] - a[1])],
        t0 + tau * (t1 - t0),
    )
}

/// A random trajectory of `pieces` pieces in [-1, 1]² over random
/// increasing times from 0 to 1.
fn random_trajectory(seed: u64, k: u64, pieces: usize) -> Trajectory {
    let u = uniforms(seed, k, 3 * pieces + 2, -1.0, 1.0);
    let waypoints = (0..=pieces).map(|i| [u[2 * i], u[2 * i + 1]]).collect();
    let mut gaps: Vec<f64> = (0..pieces)
        .map(|i| 0.2 + (u[2 * pieces + 2 + i] + 1.0))
        .collect();
    let total: f64 = gaps.iter().sum();
    gaps.iter_mut().for_each(|g| *g /= total);
    let mut times = vec![0.0];
    for g in &gaps {
        times.push(times.last().unwrap() + g);
    }
    *times.last_mut().unwrap() = 1.0;
    Trajectory { times, waypoints }
}

/// The k-th seeded random quadratic in (x1, x2, t, a, b), shifted so that it
/// is negative at the trajectory's start for η = 0 (so contacts happen both
/// at the start and inside pieces).
fn random_quadratic_expr(seed: u64, k: u64) -> String {
    let names = ["x1", "x2", "t", "a", "b"];
    let u = uniforms(seed, k, 32, -1.0, 1.0);
    let mut terms = vec![format!("{:+.6}", u[0])];
    let mut c = 1;
    for i in 0..5 {
        terms.push(format!("{:+.6}*{}", u[c], names[i]));
        c += 1;
        for j in i..5 {
            terms.push(format!("{:+.6}*{}*{}", u[c], names[i], names[j]));
            c += 1;
        }
    }
    terms.join(" ")
}

const AB: &str = "a = { dist = \"uniform\", low = -0.2, high = 0.2 }\nb = { dist = \"normal\", mean = 0.0, std = 0.1 }";

/// A scenario with one obstacle `expr − shift`, where `shift` makes it
/// `−margin` at the start of `traj` for η = 0.
fn shifted(expr: &str, traj: &Trajectory, margin: f64) -> Scenario {
    let s = scenario(AB, &[("o", expr)]);
    let v0 = value(&s, 0, traj.waypoints[0], traj.times[0], &[0.0, 0.0]);
    let e = format!("{expr} - ({:.17e})", v0 + margin);
    scenario(AB, &[("o", &e)])
}

/// How the exact test and a 20001-point grid per piece compared.
#[derive(Default, Debug)]
struct Agreement {
    both_miss: usize,
    contact_at_start: usize,
    contact_inside: usize,
    graze_missed_by_grid: usize,
}

const GRID: usize = 20_000;

/// Compares the exact first contact on a one-piece trajectory with a fine
/// grid of the directly evaluated obstacle polynomial, and returns the exact
/// contact. Fails if the grid sees a contact that the exact test does not, if
/// a grid point before the exact contact is inside, or if the exact contact
/// point is outside.
fn compare_piece(
    s: &Scenario,
    piece: &Trajectory,
    eta: &[f64],
    agree: &mut Agreement,
) -> Option<f64> {
    let exact = CompiledTrajectory::new(s, piece)
        .unwrap()
        .first_collision(0, eta)
        .unwrap();
    // P with η substituted, evaluated directly at x(τ), t(τ).
    let mut p = s.obstacles[0].polys[0].clone();
    for (v, &e) in eta.iter().enumerate() {
        p = p.fix(3 + v, e);
    }
    let mut vars = vec![0.0; 3 + eta.len()];
    let mut grid_first = None;
    let mut grid_max = f64::NEG_INFINITY;
    let mut inside_before_exact = None;
    for g in 0..=GRID {
        let tau = g as f64 / GRID as f64;
        let (x, t) = on_piece(piece, 0, tau);
        vars[..3].copy_from_slice(&[x[0], x[1], t]);
        let v = p.eval(&vars);
        grid_max = grid_max.max(v);
        if v >= 0.0 && grid_first.is_none() {
            grid_first = Some(tau);
        }
        if let Some(c) = exact {
            if tau < c.tau - 1e-9 && v >= 1e-12 && inside_before_exact.is_none() {
                inside_before_exact = Some((tau, v));
            }
        }
    }
    match (exact, grid_first) {
        (None, None) => agree.both_miss += 1,
        (None, Some(tau)) => {
            panic!("the grid found P ≥ 0 at τ = {tau} that the exact test missed (eta {eta:?})")
        }
        (Some(c), grid) => {
            assert_eq!(c.piece, 0);
            let (x, t) = on_piece(piece, 0, c.tau);
            assert!(
                (t - c.time).abs() < 1e-12,
                "time {t} vs reported {}",
                c.time
            );
            let v = value(s, 0, x, t, eta);
            assert!(
                v >= -1e-12,
                "exact contact at τ = {} has P = {v} < 0",
                c.tau
            );
            assert!(
                inside_before_exact.is_none(),
                "the grid is inside at {:?}, before the exact first contact τ = {}",
                inside_before_exact,
                c.tau
            );
            match grid {
                Some(_) if c.tau == 0.0 => agree.contact_at_start += 1,
                Some(_) => agree.contact_inside += 1,
                None => {
                    assert!(
                        grid_max < 0.0 && grid_max > -1e-6,
                        "grid max {grid_max} is not just below 0"
                    );
                    agree.graze_missed_by_grid += 1;
                }
            }
        }
    }
    exact.map(|c| c.tau)
}

/// Runs [`compare_piece`] on every piece of `traj`, and checks the whole
/// trajectory's first collision is on the first piece with a contact.
fn compare_trajectory(s: &Scenario, traj: &Trajectory, eta: &[f64], agree: &mut Agreement) {
    let mut first = None;
    for i in 0..traj.pieces() {
        let piece = Trajectory {
            times: traj.times[i..i + 2].to_vec(),
            waypoints: traj.waypoints[i..i + 2].to_vec(),
        };
        if let Some(tau) = compare_piece(s, &piece, eta, agree) {
            first = first.or(Some((i, tau)));
        }
    }
    // The same contact, up to the rounding of differently ordered sums.
    let whole = CompiledTrajectory::new(s, traj)
        .unwrap()
        .first_collision(0, eta)
        .unwrap();
    let whole = whole.map(|c| (c.piece, c.tau));
    let same = match (whole, first) {
        (Some((i, a)), Some((k, b))) => i == k && (a - b).abs() < 1e-12,
        (w, f) => w.is_none() && f.is_none(),
    };
    assert!(same, "whole trajectory {whole:?} vs its pieces {first:?}");
}

/// The pieces of a trajectory sharing knots `x1`, at height `x2`, over t ∈ [0, 1].
fn horizontal(x1: &[f64], x2: f64) -> Trajectory {
    Trajectory::uniform(0.0, 1.0, x1.iter().map(|&x| [x, x2]).collect())
}

fn hits_of(p: f64, n: u64) -> u64 {
    (p * n as f64).round() as u64
}

// ------------------------------------------------- (i) exact vs fine grid

#[test]
fn exact_contact_agrees_with_a_fine_grid_on_random_quadratic_obstacles() {
    let mut agree = Agreement::default();
    for trial in 0..24u64 {
        let traj = random_trajectory(11, trial, 3);
        let s = shifted(&random_quadratic_expr(12, trial), &traj, 0.05);
        for k in 0..2 {
            let eta = CounterSampler::new(13 + trial).sample(k, &s.dists());
            compare_trajectory(&s, &traj, &eta, &mut agree);
        }
    }
    // Not vacuous: contacts at the start of a piece, inside, and misses.
    assert!(agree.contact_inside >= 10, "{agree:?}");
    assert!(agree.contact_at_start >= 10, "{agree:?}");
    assert!(agree.both_miss >= 10, "{agree:?}");
}

#[test]
fn exact_contact_agrees_with_a_fine_grid_on_random_moving_disks() {
    let mut agree = Agreement::default();
    for trial in 0..24u64 {
        let traj = random_trajectory(21, trial, 3);
        let u = uniforms(22, trial, 5, -1.0, 1.0);
        let expr = format!(
            "{:.6}^2 - (x1 - ({:.6} + {:.6}*t + a))^2 - (x2 - ({:.6} + b*t))^2",
            0.3 + 0.2 * u[0],
            u[1],
            u[2],
            u[3]
        );
        let s = scenario(AB, &[("o", &expr)]);
        for k in 0..2 {
            let eta = CounterSampler::new(23).sample(trial * 2 + k, &s.dists());
            compare_trajectory(&s, &traj, &eta, &mut agree);
        }
    }
    assert!(agree.contact_inside >= 5, "{agree:?}");
    assert!(agree.both_miss >= 5, "{agree:?}");
}

#[test]
fn exact_contact_agrees_with_a_fine_grid_on_random_quartic_obstacles() {
    // Degree 4 in τ: decided through the roots of the derivative.
    let mut agree = Agreement::default();
    for trial in 0..16u64 {
        let traj = random_trajectory(31, trial, 2);
        let expr = format!(
            "({}) * ({})",
            random_quadratic_expr(32, trial),
            random_quadratic_expr(33, trial)
        );
        let s = shifted(&expr, &traj, 0.05);
        let compiled = CompiledTrajectory::new(&s, &traj).unwrap();
        assert!(
            compiled.degree(0).unwrap() >= 3,
            "the test needs the general path"
        );
        for k in 0..2 {
            let eta = CounterSampler::new(34 + trial).sample(k, &s.dists());
            compare_trajectory(&s, &traj, &eta, &mut agree);
        }
    }
    assert!(agree.contact_inside >= 5, "{agree:?}");
    assert!(agree.both_miss >= 5, "{agree:?}");
}

#[test]
fn exact_contact_finds_a_graze_that_a_fine_grid_misses() {
    // The disk of radius r = 0.4 and a straight pass at distance 0.4 − 1e-11:
    // the chord inside has length 2·sqrt(0.8e-11) ≈ 5.7e-6, a tenth of the
    // grid spacing of a 2-unit piece sampled at 20001 points.
    let s = scenario(
        "r = { dist = \"constant\", value = 0.4 }",
        &[("disk", "r^2 - x1^2 - x2^2")],
    );
    let traj = horizontal(&[-1.0 + 0.3e-5, 1.0 + 0.3e-5], 0.4 - 1e-11);
    let mut agree = Agreement::default();
    compare_trajectory(&s, &traj, &[0.4], &mut agree);
    assert_eq!(agree.graze_missed_by_grid, 1, "{agree:?}");
    // And a pass at 0.4 + 1e-11 is a miss for both.
    let traj = horizontal(&[-1.0, 1.0], 0.4 + 1e-11);
    let mut agree = Agreement::default();
    compare_trajectory(&s, &traj, &[0.4], &mut agree);
    assert_eq!(agree.both_miss, 1, "{agree:?}");
}

// ------------------------------------------------- (ii) closed-form risks

fn settings(samples: u64, confidence: f64) -> ValidationSettings {
    ValidationSettings {
        samples,
        seed: 2024,
        confidence,
        ..ValidationSettings::default()
    }
}

#[test]
fn stationary_point_at_distance_0_4_from_a_uniform_disk_has_risk_one_half() {
    // r ~ U[0.3, 0.5]: P(r ≥ 0.4) = 0.5 exactly.
    let s = disk();
    let traj = horizontal(&[0.4, 0.4, 0.4], 0.0);
    let r = validate_trajectory(&s, &traj, &settings(100_000, 0.999)).unwrap();
    let e = r.trajectory_risk;
    assert_eq!(e.n, 100_000);
    assert!(
        e.lo <= 0.5 && 0.5 <= e.hi,
        "0.5 outside [{}, {}]",
        e.lo,
        e.hi
    );
    assert_eq!(r.stopped_by, StoppedBy::MaxSamples);
    // Static point: inside at every time or at none, so the pointwise curve
    // is flat and equal to the trajectory-level risk.
    let o = &r.per_obstacle[0];
    assert_eq!(o.trajectory_risk.hits, e.hits);
    assert!(
        r.pointwise[0].iter().all(|&p| p == e.p),
        "{:?}",
        r.pointwise[0]
    );
    assert_eq!(o.pointwise_max.hits, e.hits);
}

#[test]
fn straight_pass_at_closest_distance_d_has_risk_prob_r_at_least_d() {
    let s = disk();
    let p_ge = |rho: f64| ((0.5 - rho) / 0.2).clamp(0.0, 1.0);
    for d in [0.2, 0.35, 0.45, 0.6] {
        // Closest approach at t = 0.5, inside the middle piece.
        let traj = horizontal(&[-1.0, -1.0 / 3.0, 1.0 / 3.0, 1.0], d);
        let n = 100_000;
        let r = validate_trajectory(&s, &traj, &settings(n, 0.999)).unwrap();
        let truth = p_ge(d);
        let e = r.trajectory_risk;
        assert!(
            e.lo <= truth && truth <= e.hi,
            "d = {d}: {truth} outside [{}, {}]",
            e.lo,
            e.hi
        );
        if truth == 0.0 {
            assert_eq!(e.hits, 0, "d = {d}: the disk never reaches the path");
        }
        if truth == 1.0 {
            assert_eq!(e.hits, n, "d = {d}: the disk always reaches the path");
        }
        // Pointwise curve: P(r ≥ |x(t)|), every grid value inside its
        // Bonferroni-corrected 99.9 % interval, largest at t = 0.5.
        let conf = 1.0 - 1e-3 / r.grid_times.len() as f64;
        for (g, &t) in r.grid_times.iter().enumerate() {
            let x = traj.position(t);
            let truth_t = p_ge(x[0].hypot(x[1]));
            let (lo, hi) = clopper_pearson(hits_of(r.pointwise[0][g], n), n, conf);
            assert!(
                lo <= truth_t && truth_t <= hi,
                "d = {d}, t = {t}: {truth_t} outside [{lo}, {hi}]"
            );
            // The Cantelli bound is an upper bound of the true pointwise risk.
            assert!(
                r.bound[0][g] >= truth_t - 1e-12,
                "d = {d}, t = {t}: Cantelli {} < {truth_t}",
                r.bound[0][g]
            );
        }
        let o = &r.per_obstacle[0];
        if truth > 0.0 && truth < 1.0 {
            assert!(
                (o.pointwise_max_time - 0.5).abs() < 0.06,
                "max at {}",
                o.pointwise_max_time
            );
        }
        // At the closest point the pointwise risk is the trajectory-level one.
        assert!(o.pointwise_max.lo <= truth && truth <= o.pointwise_max.hi);
    }
}

// ------------------------------------------------- (iii) Clopper–Pearson

/// `P(X ≤ k)` for X ~ Binomial(n, p), summed from log-pmfs.
fn binom_cdf(k: u64, n: u64, p: f64) -> f64 {
    // ln P(X = i) by the recurrence ln C(n, i) = ln C(n, i − 1) + ln((n − i + 1) / i).
    let (lp, lq) = (p.ln(), (-p).ln_1p());
    let mut ln_choose = 0.0;
    let mut sum = 0.0;
    for i in 0..=k {
        if i > 0 {
            ln_choose += ((n - i + 1) as f64 / i as f64).ln();
        }
        sum += (ln_choose + i as f64 * lp + (n - i) as f64 * lq).exp();
    }
    sum
}

/// The `p` in (0, 1) with `f(p) = target` for decreasing `f`, by bisection.
fn solve_decreasing(f: impl Fn(f64) -> f64, target: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if f(m) > target {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn clopper_pearson_of_0_in_3000_at_95_percent_has_upper_1_minus_0_025_to_the_1_over_3000() {
    let (lo, hi) = clopper_pearson(0, 3000, 0.95);
    assert_eq!(lo, 0.0);
    assert!(
        (hi - (1.0 - 0.025f64.powf(1.0 / 3000.0))).abs() < 1e-15,
        "{hi}"
    );
    assert!((hi - 0.0012289).abs() < 5e-8, "{hi}");
}

#[test]
fn clopper_pearson_of_n_in_n_mirrors_0_in_n() {
    for n in [1u64, 7, 3000, 1_000_000] {
        let (lo0, hi0) = clopper_pearson(0, n, 0.95);
        let (lo, hi) = clopper_pearson(n, n, 0.95);
        assert_eq!(hi, 1.0);
        assert_eq!(lo0, 0.0);
        assert!(
            (lo - 0.025f64.powf(1.0 / n as f64)).abs() < 1e-15,
            "n = {n}: {lo}"
        );
        assert!((lo - (1.0 - hi0)).abs() < 1e-12, "n = {n}");
    }
}

#[test]
fn clopper_pearson_inverts_the_binomial_cdf_in_mid_cases() {
    for (k, n, conf) in [
        (37u64, 1000u64, 0.95),
        (5, 10, 0.95),
        (1, 50, 0.99),
        (499, 500, 0.9),
        (3, 20_000, 0.999),
        (5, 10_000_000, 0.95),
        (2, 1_000_000, 0.999),
        (50_000, 100_000, 0.95),
        (90_000, 100_000, 0.99),
    ] {
        let half = 0.5 * (1.0 - conf);
        // hi: P(X ≤ k; hi) = α/2;  lo: P(X ≥ k; lo) = α/2, i.e. P(X ≤ k−1; lo) = 1 − α/2.
        let hi_ref = solve_decreasing(|p| binom_cdf(k, n, p), half);
        let lo_ref = solve_decreasing(|p| binom_cdf(k - 1, n, p), 1.0 - half);
        let (lo, hi) = clopper_pearson(k, n, conf);
        assert!(
            (lo - lo_ref).abs() <= 1e-8 * lo_ref,
            "k={k} n={n}: lo {lo} vs {lo_ref}"
        );
        assert!(
            (hi - hi_ref).abs() <= 1e-8 * hi_ref,
            "k={k} n={n}: hi {hi} vs {hi_ref}"
        );
    }
}

#[test]
fn clopper_pearson_for_huge_counts_is_close_to_the_wilson_interval() {
    // For n ≥ 1e8 and k ≥ n/10 the exact interval and the Wilson score
    // interval differ by far less than 1 % of their half-width.
    let z = 1.959963984540054; // 97.5 % normal quantile
    for n in [100_000_000u64, 1_000_000_000, 4_000_000_000] {
        for k in [n / 10, n / 2, n - n / 3] {
            let (lo, hi) = clopper_pearson(k, n, 0.95);
            let (kf, nf) = (k as f64, n as f64);
            let centre = (kf + 0.5 * z * z) / (nf + z * z);
            let spread = z / (nf + z * z) * (kf * (nf - kf) / nf + 0.25 * z * z).sqrt();
            assert!(lo < kf / nf && kf / nf < hi, "k={k} n={n}: [{lo}, {hi}]");
            assert!(
                (lo - (centre - spread)).abs() < 0.01 * spread,
                "k={k} n={n}: lo {lo}"
            );
            assert!(
                (hi - (centre + spread)).abs() < 0.01 * spread,
                "k={k} n={n}: hi {hi}"
            );
        }
    }
}

#[test]
fn clopper_pearson_of_5_in_10_matches_the_published_interval() {
    let (lo, hi) = clopper_pearson(5, 10, 0.95);
    assert!(
        (lo - 0.187086).abs() < 1e-6 && (hi - 0.812914).abs() < 1e-6,
        "[{lo}, {hi}]"
    );
}

#[test]
fn clopper_pearson_without_data_or_with_a_bad_level() {
    assert_eq!(clopper_pearson(0, 0, 0.95), (0.0, 1.0));
    assert!(clopper_pearson(3, 10, 1.0).0.is_nan());
    assert!(clopper_pearson(3, 10, 0.0).1.is_nan());
    assert!(clopper_pearson(3, 10, f64::NAN).0.is_nan());
    // k > n reads as k = n.
    assert_eq!(clopper_pearson(11, 10, 0.95), clopper_pearson(10, 10, 0.95));
}

// ------------------------------------------------- (iv) determinism

fn with_threads(n: usize, f: impl FnOnce() -> ValidationReport + Send) -> ValidationReport {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn same_seed_gives_identical_reports_on_one_and_two_threads() {
    let s = lane_change();
    // A straight lane change through the lead vehicle: a few per cent risk.
    let traj = Trajectory::uniform(
        0.0,
        1.0,
        (0..=8)
            .map(|i| [0.25 * i as f64, 0.125 * i as f64])
            .collect(),
    );
    for st in [
        ValidationSettings {
            samples: 60_000,
            seed: 7,
            batch: 1000,
            half_width: Some(0.003),
            ..Default::default()
        },
        ValidationSettings {
            samples: 30_000,
            seed: 8,
            ..Default::default()
        },
    ] {
        let one = with_threads(1, || validate_trajectory(&s, &traj, &st).unwrap());
        let two = with_threads(2, || validate_trajectory(&s, &traj, &st).unwrap());
        assert!(one.trajectory_risk.hits > 0, "the test needs collisions");
        assert_eq!(one, two);
        assert_eq!(
            serde_json::to_string(&one).unwrap(),
            serde_json::to_string(&two).unwrap()
        );
    }
}

#[test]
fn report_counts_equal_an_independent_per_sample_loop() {
    // validate_trajectory's counts are those of first_collisions (trajectory
    // level) and of Obstacle::contains at the grid times (pointwise).
    let s = lane_change();
    let traj = Trajectory::uniform(
        0.0,
        1.0,
        (0..=8)
            .map(|i| [0.25 * i as f64, 0.125 * i as f64])
            .collect(),
    );
    let st = ValidationSettings {
        samples: 5000,
        seed: 99,
        grid: 21,
        ..Default::default()
    };
    let r = validate_trajectory(&s, &traj, &st).unwrap();
    let compiled = CompiledTrajectory::new(&s, &traj).unwrap();
    let sampler = CounterSampler::new(st.seed);
    let (mut any, mut per) = (0u64, [0u64; 2]);
    let mut pointwise = vec![vec![0u64; st.grid]; 2];
    for k in 0..st.samples {
        let eta = sampler.sample(k, &s.dists());
        let first = compiled.first_collisions(&eta).unwrap();
        any += u64::from(first.iter().any(Option::is_some));
        for (j, c) in first.iter().enumerate() {
            per[j] += u64::from(c.is_some());
            for (g, &t) in r.grid_times.iter().enumerate() {
                pointwise[j][g] += u64::from(s.obstacles[j].contains(traj.position(t), t, &eta));
            }
        }
    }
    assert_eq!(r.trajectory_risk.hits, any);
    for j in 0..2 {
        assert_eq!(
            r.per_obstacle[j].trajectory_risk.hits, per[j],
            "obstacle {j}"
        );
        let got: Vec<u64> = r.pointwise[j]
            .iter()
            .map(|&p| hits_of(p, st.samples))
            .collect();
        assert_eq!(got, pointwise[j], "obstacle {j}");
    }
    assert!(any > 0 && any < st.samples);
}

#[test]
fn risks_are_ordered_pointwise_then_per_obstacle_then_any() {
    let s = lane_change();
    let traj = Trajectory::uniform(
        0.0,
        1.0,
        (0..=8)
            .map(|i| [0.25 * i as f64, 0.125 * i as f64])
            .collect(),
    );
    let r = validate_trajectory(&s, &traj, &settings(20_000, 0.95)).unwrap();
    let mut sum = 0;
    for (j, o) in r.per_obstacle.iter().enumerate() {
        assert!(o.pointwise_max.hits <= o.trajectory_risk.hits);
        assert!(r.pointwise[j].iter().all(|&p| p <= o.trajectory_risk.p));
        assert!(o.trajectory_risk.hits <= r.trajectory_risk.hits);
        sum += o.trajectory_risk.hits;
        assert!(r.pointwise_lo[j]
            .iter()
            .zip(&r.pointwise_hi[j])
            .all(|(lo, hi)| lo <= hi));
    }
    assert!(r.trajectory_risk.hits <= sum);
    assert_eq!(r.grid_times.len(), 101);
    assert_eq!((r.grid_times[0], r.grid_times[100]), (0.0, 1.0));
}

// ------------------------------------------------- stopping rule

#[test]
fn stop_below_ends_after_the_first_batch_whose_upper_bound_is_below_the_target() {
    // Far from the disk: no hit, so after n samples hi = 1 − 0.025^(1/n),
    // which is below 0.01 first for n ≥ 367; with batches of 100 that is 400.
    let s = disk();
    let traj = horizontal(&[-1.0, 1.0], 2.0);
    let st = ValidationSettings {
        batch: 100,
        stop_below: Some(0.01),
        ..settings(1_000_000, 0.95)
    };
    let r = validate_trajectory(&s, &traj, &st).unwrap();
    assert_eq!(r.stopped_by, StoppedBy::BelowTarget);
    assert_eq!(r.samples, 400);
    assert!(r.trajectory_risk.hi < 0.01);
    assert!(clopper_pearson(0, 300, 0.95).1 >= 0.01);
}

#[test]
fn half_width_rule_stops_on_a_batch_boundary() {
    let s = disk();
    let traj = horizontal(&[0.4, 0.4], 0.0); // risk 0.5
    let st = ValidationSettings {
        batch: 512,
        half_width: Some(0.02),
        ..settings(1_000_000, 0.95)
    };
    let r = validate_trajectory(&s, &traj, &st).unwrap();
    assert_eq!(r.stopped_by, StoppedBy::HalfWidth);
    assert_eq!(r.samples % 512, 0);
    assert!(r.trajectory_risk.half_width() < 0.02);
    // The batch before did not satisfy it.
    let before = ValidationSettings {
        samples: r.samples - 512,
        ..st.clone()
    };
    let rb = validate_trajectory(&s, &traj, &before).unwrap();
    assert!(rb.trajectory_risk.half_width() >= 0.02);
    assert_eq!(rb.stopped_by, StoppedBy::MaxSamples);
}

#[test]
fn without_a_rule_the_run_uses_every_sample() {
    let s = disk();
    let traj = horizontal(&[0.4, 0.4], 0.0);
    let r = validate_trajectory(
        &s,
        &traj,
        &ValidationSettings {
            batch: 300,
            ..settings(1000, 0.95)
        },
    )
    .unwrap();
    assert_eq!((r.samples, r.stopped_by), (1000, StoppedBy::MaxSamples));
    // The batch size does not change a run without early stopping.
    let r2 = validate_trajectory(&s, &traj, &settings(1000, 0.95)).unwrap();
    assert_eq!(r.trajectory_risk, r2.trajectory_risk);
}

#[test]
fn a_spent_time_limit_ends_the_run_with_the_samples_drawn() {
    // 10^15 samples would take years; a 1 ms budget stops the run after the
    // first slice of samples that outlasts it.
    let s = disk();
    let traj = horizontal(&[0.4, 0.4], 0.0); // risk 0.5
    let st = ValidationSettings {
        time_limit_s: Some(1e-3),
        batch: 1 << 40,
        ..settings(1_000_000_000_000_000, 0.95)
    };
    let started = std::time::Instant::now();
    let r = validate_trajectory(&s, &traj, &st).unwrap();
    let took = started.elapsed().as_secs_f64();
    assert_eq!(r.stopped_by, StoppedBy::TimeLimit);
    assert!(took < 5.0, "took {took} s");
    // Even the huge batch is drawn in slices that read the clock.
    assert!(r.samples >= TIME_CHECK_SAMPLES && r.samples < st.samples);
    assert_eq!(r.samples % TIME_CHECK_SAMPLES, 0);
    // The intervals are those of the samples drawn.
    let e = r.trajectory_risk;
    assert_eq!(e.n, r.samples);
    assert_eq!((e.lo, e.hi), clopper_pearson(e.hits, r.samples, 0.95));
    // The same samples without a budget give the same counts.
    let exact = validate_trajectory(
        &s,
        &traj,
        &ValidationSettings {
            samples: r.samples,
            time_limit_s: None,
            ..settings(0, 0.95)
        },
    )
    .unwrap();
    assert_eq!(exact.stopped_by, StoppedBy::MaxSamples);
    assert_eq!(exact.trajectory_risk, r.trajectory_risk);
    assert_eq!(exact.pointwise, r.pointwise);
}

#[test]
fn a_budget_that_is_not_spent_changes_nothing() {
    let s = disk();
    let traj = horizontal(&[0.4, 0.4], 0.0);
    let limited = validate_trajectory(&s, &traj, &settings(20_000, 0.95)).unwrap();
    let unlimited = validate_trajectory(
        &s,
        &traj,
        &ValidationSettings {
            time_limit_s: None,
            ..settings(20_000, 0.95)
        },
    )
    .unwrap();
    assert_eq!(
        ValidationSettings::default().time_limit_s,
        Some(DEFAULT_TIME_LIMIT_S)
    );
    assert_eq!(limited.stopped_by, StoppedBy::MaxSamples);
    assert_eq!(limited.trajectory_risk, unlimited.trajectory_risk);
    assert_eq!(limited.pointwise, unlimited.pointwise);
}

// ------------------------------------------------- (v) errors

fn setting_error(st: ValidationSettings) -> (&'static str, String) {
    match st.validate() {
        Err(e @ MonteCarloError::Setting { field, .. }) => (field, e.to_string()),
        other => panic!("expected a settings error, got {other:?}"),
    }
}

#[test]
fn settings_validation_names_the_field_and_what_is_expected() {
    assert!(ValidationSettings::default().validate().is_ok());
    let d = ValidationSettings::default;
    let cases = [
        (ValidationSettings { samples: 0, ..d() }, "samples"),
        (
            ValidationSettings {
                confidence: 0.0,
                ..d()
            },
            "confidence",
        ),
        (
            ValidationSettings {
                confidence: 1.0,
                ..d()
            },
            "confidence",
        ),
        (
            ValidationSettings {
                confidence: f64::NAN,
                ..d()
            },
            "confidence",
        ),
        (ValidationSettings { grid: 1, ..d() }, "grid"),
        (ValidationSettings { batch: 0, ..d() }, "batch"),
        (
            ValidationSettings {
                stop_below: Some(0.0),
                ..d()
            },
            "stop_below",
        ),
        (
            ValidationSettings {
                stop_below: Some(1.5),
                ..d()
            },
            "stop_below",
        ),
        (
            ValidationSettings {
                half_width: Some(-0.1),
                ..d()
            },
            "half_width",
        ),
        (
            ValidationSettings {
                half_width: Some(f64::INFINITY),
                ..d()
            },
            "half_width",
        ),
        (
            ValidationSettings {
                time_limit_s: Some(0.0),
                ..d()
            },
            "time_limit_s",
        ),
        (
            ValidationSettings {
                time_limit_s: Some(f64::NAN),
                ..d()
            },
            "time_limit_s",
        ),
        (
            ValidationSettings {
                time_limit_s: Some(f64::INFINITY),
                ..d()
            },
            "time_limit_s",
        ),
    ];
    for (st, field) in cases {
        let (got, msg) = setting_error(st);
        assert_eq!(got, field);
        assert!(
            msg.starts_with(&format!("settings.{field} = ")) && msg.contains("expected"),
            "{msg}"
        );
    }
    // validate_trajectory refuses them too, before sampling.
    let err = validate_trajectory(
        &disk(),
        &horizontal(&[0.0, 1.0], 0.0),
        &ValidationSettings { grid: 0, ..d() },
    );
    assert!(matches!(
        err,
        Err(MonteCarloError::Setting { field: "grid", .. })
    ));
}

#[test]
fn malformed_trajectories_and_inputs_are_errors_not_panics() {
    let s = disk();
    let st = settings(10, 0.95);
    let bad = [
        (
            Trajectory {
                times: vec![0.0],
                waypoints: vec![[0.0, 0.0]],
            },
            "waypoints",
        ),
        (
            Trajectory {
                times: vec![0.0, 1.0, 2.0],
                waypoints: vec![[0.0, 0.0], [1.0, 0.0]],
            },
            "times",
        ),
        (
            Trajectory {
                times: vec![0.0, 0.0],
                waypoints: vec![[0.0, 0.0], [1.0, 0.0]],
            },
            "times",
        ),
        (
            Trajectory {
                times: vec![0.0, f64::NAN],
                waypoints: vec![[0.0, 0.0], [1.0, 0.0]],
            },
            "times",
        ),
        (
            Trajectory {
                times: vec![0.0, 1.0],
                waypoints: vec![[0.0, f64::INFINITY], [1.0, 0.0]],
            },
            "waypoints",
        ),
    ];
    for (traj, field) in bad {
        match validate_trajectory(&s, &traj, &st) {
            Err(MonteCarloError::Trajectory { field: f, problem }) => {
                assert_eq!(f, field, "{problem}");
                assert!(problem.contains("expected"), "{problem}");
            }
            other => panic!("expected a trajectory error for {traj:?}, got {other:?}"),
        }
    }
    let compiled = CompiledTrajectory::new(&s, &horizontal(&[0.0, 1.0], 0.0)).unwrap();
    assert_eq!(
        compiled.first_collision(0, &[]),
        Err(MonteCarloError::EtaLength {
            expected: 1,
            found: 0
        })
    );
    assert_eq!(
        compiled.first_collision(1, &[0.4]),
        Err(MonteCarloError::ObstacleIndex { index: 1, count: 1 })
    );
}

// ------------------------------------------------- harness API and report

#[test]
fn first_collision_reports_the_entry_time_into_a_disk() {
    // Along x2 = 0 from x1 = −1 at t = 0 to x1 = 1 at t = 1 through a disk of
    // radius r: enters at x1 = −r, i.e. t = (1 − r) / 2.
    let s = disk();
    let traj = horizontal(&[-1.0, 0.0, 1.0], 0.0);
    let compiled = CompiledTrajectory::new(&s, &traj).unwrap();
    for r in [0.3, 0.37, 0.5] {
        let c = compiled
            .first_collision(0, &[r])
            .unwrap()
            .expect("the path crosses the disk");
        assert_eq!(c.piece, 0);
        assert!(
            (c.time - (1.0 - r) / 2.0).abs() < 1e-14,
            "r = {r}: {}",
            c.time
        );
        assert!((c.tau - (1.0 - r)).abs() < 1e-14);
    }
    let far = CompiledTrajectory::new(&s, &horizontal(&[-1.0, 1.0], 0.6)).unwrap();
    assert_eq!(far.first_collisions(&[0.5]).unwrap(), vec![None]);
}

#[test]
fn report_serializes_with_its_documented_fields() {
    let r =
        validate_trajectory(&disk(), &horizontal(&[0.4, 0.4], 0.0), &settings(100, 0.95)).unwrap();
    let v: serde_json::Value = serde_json::to_value(&r).unwrap();
    for key in [
        "samples",
        "trajectory_risk",
        "per_obstacle",
        "grid_times",
        "pointwise",
        "bound",
        "stopped_by",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["stopped_by"], "max_samples");
    let o = &v["per_obstacle"][0];
    for key in [
        "name",
        "delta",
        "trajectory_risk",
        "pointwise_max",
        "pointwise_max_time",
        "bound_max",
        "bound_max_time",
    ] {
        assert!(o.get(key).is_some(), "missing per_obstacle.{key}");
    }
    for key in ["hits", "n", "p", "lo", "hi", "confidence"] {
        assert!(
            v["trajectory_risk"].get(key).is_some(),
            "missing estimate.{key}"
        );
    }
}

#[test]
fn a_report_reads_back_from_its_json_bit_for_bit() {
    // The lane change's two moving disks crossed by a path: intervals and
    // Cantelli bounds with every digit in use, which JSON must carry exactly.
    let s = lane_change();
    let r = validate_trajectory(
        &s,
        &horizontal(&[-0.5, 0.8, 2.0], 0.4),
        &settings(20_000, 0.95),
    )
    .unwrap();
    assert!(r.trajectory_risk.hits > 0);
    let text = serde_json::to_string(&r).unwrap();
    let back: ValidationReport = serde_json::from_str(&text).unwrap();
    assert_eq!(back, r);
    assert_eq!(serde_json::to_string(&back).unwrap(), text);
    assert_eq!(r.scenario, "test");
    // The name a report gives its stopping rule is the serialised one.
    for rule in [
        StoppedBy::BelowTarget,
        StoppedBy::HalfWidth,
        StoppedBy::MaxSamples,
        StoppedBy::TimeLimit,
    ] {
        assert_eq!(serde_json::to_value(rule).unwrap(), rule.as_str());
    }
    assert!(r.plan.is_none());
}

#[test]
fn the_verdict_compares_the_pointwise_interval_with_delta() {
    let mut r = validate_trajectory(
        &disk(),
        &horizontal(&[0.4, 0.4], 0.0),
        &settings(1000, 0.95),
    )
    .unwrap();
    // r ~ U[0.3, 0.5] at distance 0.4: p = 1/2, an interval around it.
    let (lo, hi) = (
        r.per_obstacle[0].pointwise_max.lo,
        r.per_obstacle[0].pointwise_max.hi,
    );
    assert!(lo < 0.5 && 0.5 < hi);
    for (delta, verdict) in [
        (hi, Verdict::Ok),
        (lo, Verdict::Inconclusive),
        (0.5, Verdict::Inconclusive),
        (lo.next_down(), Verdict::Violated),
    ] {
        r.per_obstacle[0].delta = delta;
        assert_eq!(r.per_obstacle[0].verdict(), verdict, "Δ = {delta}");
        assert_eq!(r.ok(), verdict == Verdict::Ok);
    }
}

#[test]
fn a_plan_is_validated_at_its_own_delta_and_recorded() {
    let s = common::scenario("example_c.toml");
    let p = plan(&s, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(p.status, PlanStatus::Certified, "{}", p.message);
    let direct = validate_trajectory(&s, &p.trajectory(), &settings(2000, 0.95)).unwrap();
    let r = validate_plan(&s, &p, Some("plan.json"), &settings(2000, 0.95)).unwrap();
    assert_eq!(r.trajectory_risk, direct.trajectory_risk);
    assert_eq!(r.pointwise, direct.pointwise);
    for (o, planned) in r.per_obstacle.iter().zip(&p.obstacles) {
        assert_eq!(o.delta, planned.delta);
    }
    let summary = r.plan.as_ref().expect("a plan's report records it");
    assert_eq!(summary.status, p.status.as_str());
    assert_eq!(summary.source.as_deref(), Some("plan.json"));
    // A plan without a trajectory, or for other obstacles, is refused by name.
    let mut infeasible = p.clone();
    infeasible.status = PlanStatus::Infeasible;
    let e = validate_plan(&s, &infeasible, None, &settings(10, 0.95)).unwrap_err();
    assert!(e.to_string().contains("the plan is Infeasible"), "{e}");
    let e = validate_plan(&lane_change(), &p, None, &settings(10, 0.95)).unwrap_err();
    assert!(
        e.to_string().starts_with("plan: made for the obstacles"),
        "{e}"
    );
    // Its trajectory goes through the one check, named as the plan's.
    let mut bad = p.clone();
    bad.times.pop();
    let e = validate_plan(&s, &bad, None, &settings(10, 0.95)).unwrap_err();
    assert!(e.to_string().starts_with("plan.times: "), "{e}");
}
