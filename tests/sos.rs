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
