//! The largest Cantelli bound along a trajectory, found exactly.
//!
//! On a piece, with `E(τ) = E[P](x(τ), t(τ))` and `V(τ) = Var[P](…)`, the
//! bound `V/(V + E²)` is stationary where `E (V′E − 2 V E′) = 0`; its maximum
//! is at an end point or a real root of `V′E − 2VE′`, or is 1 wherever `E ≥ 0`.

use crate::contour::{cantelli, RiskContour};
use crate::trajectory::Trajectory;

/// `(max bound, time)` of one obstacle's contour along `traj`.
pub fn max_risk_bound(contour: &RiskContour, traj: &Trajectory) -> (f64, f64) {
    let var = contour.moments.variance();
    let mut best = (f64::NEG_INFINITY, traj.times[0]);
    for i in 0..traj.pieces() {
        let (ta, tb) = (traj.times[i], traj.times[i + 1]);
        let e = traj.compose_piece(&contour.moments.mean, i);
        let s = traj.compose_piece(&contour.moments.second, i);
        let v = traj.compose_piece(&var, i);
        let abs_time = |tau: f64| ta + (tb - ta) * tau;
        let (emax, emax_at) = e.max_on(0.0, 1.0);
        if emax >= 0.0 {
            return (1.0, abs_time(emax_at));
        }
        let n = v
            .derivative()
            .mul(&e)
            .sub(&v.mul(&e.derivative()).scale(2.0));
        let mut cands = vec![0.0, 1.0];
        cands.extend(n.roots_in(0.0, 1.0));
        for tau in cands {
            let b = cantelli(e.eval(tau), s.eval(tau));
            if b > best.0 {
                best = (b, abs_time(tau));
            }
        }
    }
    best
}
