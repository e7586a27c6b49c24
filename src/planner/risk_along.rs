//! The largest bound on an obstacle's collision probability along a
//! trajectory, found exactly.
//!
//! On each cell of each piece (as the certificate splits it,
//! `crate::planner::cells`) the obstacle's bound is the smallest of its polynomials'
//! bounds, and for one polynomial:
//! - Cantelli: with `E(τ) = E[P](x(τ), t(τ))` and `V(τ) = Var[P](…)`, the
//!   bound `V/(V + E²)` is stationary where `E (V′E − 2 V E′) = 0`; its
//!   maximum is at an end point or a real root of `V′E − 2VE′`, or is 1
//!   wherever `E ≥ 0`;
//! - moments: `max M / (min(−E) + s)^{2k}` over the piece (a bound valid at
//!   every instant of it, `MomentBound::bound_on`).

use super::cells::Cells;
use crate::contour::{cantelli, FactorBound, FactorContour, RiskContour};
use crate::trajectory::{Span, Trajectory};

/// `(max bound, time)` of obstacle `j`'s contour along `traj`, on its
/// `cells`.
pub fn max_bound(contour: &RiskContour, traj: &Trajectory, cells: &Cells, j: usize) -> (f64, f64) {
    let mut best = (f64::NEG_INFINITY, traj.times[0]);
    for i in 0..traj.pieces() {
        for k in 0..cells.per_piece() {
            let span = cells.span(i, k, j);
            let on_cell = contour
                .factors
                .iter()
                .map(|f| factor_max_on_span(f, traj, i, span))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or((1.0, traj.times[i]));
            if on_cell.0 > best.0 {
                best = on_cell;
            }
        }
    }
    best
}

/// `(max bound, time)` of one polynomial on part `span` of piece `i`.
fn factor_max_on_span(f: &FactorContour, traj: &Trajectory, i: usize, span: Span) -> (f64, f64) {
    let (ta, tb) = traj.span_times(i, span);
    let abs_time = |tau: f64| ta + (tb - ta) * tau;
    let e = traj.compose_span(&f.moments.mean, i, span);
    let (emax, emax_at) = e.max_on(0.0, 1.0);
    if emax >= 0.0 {
        return (1.0, abs_time(emax_at));
    }
    if let FactorBound::Moments(b) = &f.bound {
        return (b.bound_on(-emax, ta, tb), abs_time(emax_at));
    }
    let s = traj.compose_span(&f.moments.second, i, span);
    let v = traj.compose_span(&f.moments.variance(), i, span);
    let n = v
        .derivative()
        .mul(&e)
        .sub(&v.mul(&e.derivative()).scale(2.0));
    let mut cands = vec![0.0, 1.0];
    cands.extend(n.roots_in(0.0, 1.0));
    let mut best = (f64::NEG_INFINITY, ta);
    for tau in cands {
        let b = cantelli(e.eval(tau), s.eval(tau));
        if b > best.0 {
            best = (b, abs_time(tau));
        }
    }
    best
}
