//! Univariate interval SOS certificates (Markov–Lukács) on known polynomials.

use deltalane::planner::{certify, verify, ConstraintKind, ConstraintSet, PathConstraint};
use deltalane::poly::{parse_expr, UPoly};
use deltalane::trajectory::Trajectory;

/// A constraint g(x1, x2, t) given as text, over x1, x2, t only.
fn constraint(expr: &str) -> PathConstraint {
    let names = ["x1", "x2", "t"];
    let g = parse_expr(expr, 3, &|s| names.iter().position(|n| *n == s), &names).unwrap();
    PathConstraint {
        obstacle: 0,
        factor: 0,
        kind: ConstraintKind::Mean,
        g,
        radius: None,
    }
}

/// A stationary trajectory on [0, 1]: the constraint is then a polynomial in t.
fn still() -> Trajectory {
    Trajectory::uniform(0.0, 1.0, vec![[0.0, 0.0], [0.0, 0.0]])
}

#[test]
fn nonnegative_polynomials_of_every_degree_are_certified() {
    for expr in [
        "(t - 0.5)^2 + 0.01",
        "t + 0.001",
        "(t - 0.3)^2 * (t - 0.8)^2 + 0.001",
        "1.001 - t^3",
        "(t - 0.5)^4 * (t + 2) + 0.0001",
        "0.5",
    ] {
        let cs = ConstraintSet::new(vec![constraint(expr)], 1);
        let mut cert = certify(&cs, &still()).unwrap();
        let v = verify(&mut cert, &cs, &still());
        assert!(v.certified(), "{expr}: {v:?}");
        assert!(v.min_margin > 0.0);
    }
}

#[test]
fn polynomials_negative_somewhere_on_the_interval_are_not() {
    for expr in [
        "(t - 0.5)^2 - 0.0001",
        "t - 0.999",
        "(t - 0.3)^2 * (t - 0.8)^2 - 1e-6",
    ] {
        let cs = ConstraintSet::new(vec![constraint(expr)], 1);
        let mut cert = certify(&cs, &still()).unwrap();
        let v = verify(&mut cert, &cs, &still());
        assert!(!v.certified(), "{expr}");
        assert!(v.min_exact < 0.0, "{expr}: the exact minimum is negative");
    }
}

/// The exact minimum is found from the derivative's roots, not by sampling:
/// a narrow dip between grid points is found.
#[test]
fn exact_minimum_finds_narrow_dips() {
    // 1 − 1.001·exp-like dip approximated by a high-degree polynomial centred at 0.4937.
    let c = 0.4937;
    let p = UPoly::new(vec![1.0]).sub(
        &UPoly::new(vec![1.0, -1.0 / c])
            .mul(&UPoly::new(vec![0.0, 1.0 / c]))
            .scale(4.0 * 0.2501),
    );
    // p(τ) = 1 − 1.0004 τ/c (1 − τ/c): minimum at τ = c/2 … checked against calculus.
    let (m, at) = p.min_on(0.0, 1.0);
    assert!((at - c / 2.0).abs() < 1e-12, "argmin {at}");
    assert!((m - (1.0 - 1.0004 * 0.25)).abs() < 1e-12);
    let q = UPoly::new(vec![0.0, 0.0, 1.0])
        .scale(1e6)
        .add(&UPoly::new(vec![0.0, -2.0 * 0.123456 * 1e6, 0.0]))
        .add(&UPoly::new(vec![0.123456f64.powi(2) * 1e6 - 1e-3]));
    let (m2, at2) = q.min_on(0.0, 1.0);
    assert!((at2 - 0.123456).abs() < 1e-9);
    assert!(m2 < 0.0 && m2 > -2e-3);
}

/// The conic builder passes 1 × 1 and 2 × 2 Gram blocks to Clarabel as the
/// non-negative and second-order cones they are: the optima are those of the
/// PSD constraint, `min a + 4d` over `[a 1; 1 d] ⪰ 0` at `a = 2, d = 1/2`, and
/// `min q` over `[q] ⪰ 0, q ≥ −5` at 0; and a 2 × 2 block with a negative
/// determinant forced is infeasible.
#[test]
fn small_gram_blocks_are_the_psd_cone() {
    use deltalane::planner::conic::{Conic, Row};
    let pair = |fix_b: f64, fix_ad: Option<(f64, f64)>| {
        let mut c = Conic::new();
        let x = c.add_vars(3); // a, √2·b, d
        c.q[x] = 1.0;
        c.q[x + 2] = 4.0;
        c.eq(Row::new(
            vec![(x + 1, 1.0)],
            std::f64::consts::SQRT_2 * fix_b,
        ));
        if let Some((a, d)) = fix_ad {
            c.eq(Row::new(vec![(x, 1.0)], a));
            c.eq(Row::new(vec![(x + 2, 1.0)], d));
        }
        c.psd(2, vec![x, x + 1, x + 2]);
        c.solve(200).unwrap()
    };
    let s = pair(1.0, None);
    assert!(s.ok(), "{:?}", s.status);
    // (The objective is flat to second order at the optimum: the point is only as accurate as its square root.)
    assert!(
        (s.x[0] - 2.0).abs() < 1e-3 && (s.x[2] - 0.5).abs() < 1e-3,
        "{:?}",
        s.x
    );
    assert!((s.objective - 4.0).abs() < 1e-6);
    // [1 1; 1 0.5] has determinant −0.5.
    assert!(!pair(1.0, Some((1.0, 0.5))).ok());
    assert!(pair(1.0, Some((1.0, 1.0))).ok());

    let mut c = Conic::new();
    let q = c.add_vars(1);
    c.q[q] = 1.0;
    c.le(Row::new(vec![(q, -1.0)], 5.0));
    c.psd(1, vec![q]);
    let s = c.solve(200).unwrap();
    assert!(s.ok() && s.x[q].abs() < 1e-6, "{:?} {:?}", s.status, s.x);
}
