//! The largest bound on an obstacle's collision probability along a
//! trajectory, found exactly.
//!
//! On each cell of each piece (`q` cells per piece, as the certificate
//! splits them) the obstacle's bound is the smallest of its polynomials'
//! bounds, and for one polynomial:
//! - Cantelli: with `E(τ) = E[P](x(τ), t(τ))` and `V(τ) = Var[P](…)`, the
//!   bound `V/(V + E²)` is stationary where `E (V′E − 2 V E′) = 0`; its
//!   maximum is at an end point or a real root of `V′E − 2VE′`, or is 1
//!   wherever `E ≥ 0`;
//! - moments: `max M / (min(−E) + s)^{2k}` over the piece (a bound valid at
//!   every instant of it, `MomentBound::bound_on`).

use crate::contour::{cantelli, FactorBound, FactorContour, RiskContour};
use crate::trajectory::Trajectory;

/// `(max bound, time)` of one obstacle's contour along `traj`, with each
/// piece split into `cells` cells.
pub fn max_bound(contour: &RiskContour, traj: &Trajectory, cells: usize) -> (f64, f64) {
    let mut best = (f64::NEG_INFINITY, traj.times[0]);
    for i in 0..traj.pieces() {
        for k in 0..cells {
            let on_cell = contour
                .factors
                .iter()
                .map(|f| factor_max_on_cell(f, traj, i, k, cells))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or((1.0, traj.times[i]));
            if on_cell.0 > best.0 {
                best = on_cell;
            }
        }
    }
    best
}

/// `(max bound, time)` of one polynomial on cell `k` of `q` of piece `i`.
fn factor_max_on_cell(
    f: &FactorContour,
    traj: &Trajectory,
    i: usize,
    k: usize,
    q: usize,
) -> (f64, f64) {
    let (ta, tb) = traj.cell_times(i, k, q);
    let abs_time = |tau: f64| ta + (tb - ta) * tau;
    let e = traj.compose_cell(&f.moments.mean, i, k, q);
    let (emax, emax_at) = e.max_on(0.0, 1.0);
    if emax >= 0.0 {
        return (1.0, abs_time(emax_at));
    }
    if let FactorBound::Moments(b) = &f.bound {
        return (b.bound_on(-emax, ta, tb), abs_time(emax_at));
    }
    let s = traj.compose_cell(&f.moments.second, i, k, q);
    let v = traj.compose_cell(&f.moments.variance(), i, k, q);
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
