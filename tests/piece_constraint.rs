//! A constraint composed with one cell of a linear piece, as the SCP
//! linearises it: its coefficients are `g` along the cell's line, and its
//! Jacobian is their derivative in the piece's end points (checked against
//! central differences).

use std::sync::Arc;

use deltalane::planner::constraint::{with_position_gradient, PieceConstraint};
use deltalane::poly::{parse_expr, Poly};
use deltalane::trajectory::Span;

fn g(expr: &str) -> Arc<[Poly; 3]> {
    let names = ["x1", "x2", "t"];
    let lookup = |s: &str| names.iter().position(|n| *n == s);
    with_position_gradient(&parse_expr(expr, 3, &lookup, &names).unwrap())
}

const EXPRS: [&str; 3] = [
    "0.3 - (x1 - t - 0.4)^2 - x2^2",
    "(x1^2 + x2^2)^3 - 0.5*x1^6 + t*x1*x2 - 2",
    "x1^3*t^2 - 4*x2*t + x2^4 - 1.5*x1*x2^2*t + 0.25",
];

/// End points `u`, `v`, piece times `ta`, `tb`, and the cell's span.
type Case = ([f64; 2], [f64; 2], f64, f64, Span);

/// Whole pieces, halves, a last third and unequal cells.
fn cases() -> Vec<Case> {
    vec![
        ([0.0, 0.0], [1.0, 0.5], 0.0, 0.25, Span::WHOLE),
        ([-0.7, 1.2], [0.4, -0.3], 0.5, 1.5, Span(0.0, 0.5)),
        ([-0.7, 1.2], [0.4, -0.3], 0.5, 1.5, Span(0.5, 1.0)),
        ([2.0, -1.0], [2.5, 0.8], 3.0, 3.5, Span::equal_cell(2, 3)),
        ([2.0, -1.0], [2.5, 0.8], 3.0, 3.5, Span(0.0, 0.137)),
        ([1.0, 3.0], [-2.0, 0.4], 1.0, 4.0, Span(0.61, 1.0)),
    ]
}

#[test]
fn the_coefficients_are_the_constraint_along_the_cell() {
    for expr in EXPRS {
        let polys = g(expr);
        for (u, v, ta, tb, span) in cases() {
            let pc = PieceConstraint::on_span(polys.clone(), ta, tb, span);
            let p = pc.eval(u, v);
            assert_eq!(p.c.len(), pc.degree() + 1);
            for j in 0..=10 {
                let s = j as f64 / 10.0;
                let tau = span.0 + (span.1 - span.0) * s;
                let x = [
                    u[0] + (v[0] - u[0]) * tau,
                    u[1] + (v[1] - u[1]) * tau,
                    ta + (tb - ta) * tau,
                ];
                let direct = polys[0].eval(&x);
                assert!(
                    (p.eval(s) - direct).abs() <= 1e-10 * (1.0 + direct.abs()),
                    "{expr} on {span:?}, σ = {s}: {} vs {direct}",
                    p.eval(s)
                );
            }
        }
    }
}

#[test]
fn the_jacobian_is_the_derivative_in_the_end_points() {
    let h = 1e-6;
    for expr in EXPRS {
        let polys = g(expr);
        for (u, v, ta, tb, span) in cases() {
            let pc = PieceConstraint::on_span(polys.clone(), ta, tb, span);
            let jac = pc.jacobian(u, v);
            assert_eq!(jac.len(), pc.degree() + 1);
            for d in 0..4 {
                let moved = |e: f64| {
                    let (mut a, mut b) = (u, v);
                    if d < 2 {
                        a[d] += e;
                    } else {
                        b[d - 2] += e;
                    }
                    pc.eval(a, b).c
                };
                let (plus, minus) = (moved(h), moved(-h));
                for (kk, row) in jac.iter().enumerate() {
                    let fd = (plus[kk] - minus[kk]) / (2.0 * h);
                    assert!(
                        (row[d] - fd).abs() <= 1e-5 * (1.0 + fd.abs()),
                        "{expr} on {span:?}: ∂c_{kk}/∂end point {d} = {} vs {fd}",
                        row[d]
                    );
                }
            }
        }
    }
}
