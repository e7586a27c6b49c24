use rayon::prelude::*;

use super::boundary_points;
use crate::obstacle::MomentPolys;
use crate::poly::Poly;

/// The two contour constraints of one obstacle at one Δ, as polynomials in
/// `(x1, x2, t)` that must both be non-negative (seed eq. (8) / (10)):
/// `g1 = −E[P]` and `g2 = E[P]² − (1−Δ) E[P²]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RiskContour {
    pub moments: MomentPolys,
    pub delta: f64,
    pub g1: Poly,
    pub g2: Poly,
}

impl RiskContour {
    pub fn new(moments: MomentPolys, delta: f64) -> Self {
        let g1 = moments.mean.scale(-1.0);
        let g2 = moments
            .mean
            .mul(&moments.mean)
            .sub(&moments.second.scale(1.0 - delta));
        Self {
            moments,
            delta,
            g1,
            g2,
        }
    }

    /// The same moments at another Δ.
    pub fn at_delta(&self, delta: f64) -> Self {
        Self::new(self.moments.clone(), delta)
    }

    /// The two constraints, `[g1, g2]`.
    pub fn constraints(&self) -> [&Poly; 2] {
        [&self.g1, &self.g2]
    }

    /// Whether `x` at time `t` is in the inner approximation of the Δ-contour.
    pub fn contains(&self, x: [f64; 2], t: f64) -> bool {
        let v = pad(self.g1.nvars(), x, t);
        self.g1.eval(&v) >= 0.0 && self.g2.eval(&v) >= 0.0
    }

    /// The Cantelli bound `Var/(Var + E²)` on `Prob(x ∈ obstacle at t)`, or 1
    /// where `E[P] ≥ 0`.
    pub fn cantelli_bound(&self, x: [f64; 2], t: f64) -> f64 {
        let v = pad(self.g1.nvars(), x, t);
        cantelli(self.moments.mean.eval(&v), self.moments.second.eval(&v))
    }

    /// Cantelli bounds at many points and times in parallel
    /// (`xs`, `ys`, `ts` of equal length).
    pub fn cantelli_grid(&self, xs: &[f64], ys: &[f64], ts: &[f64]) -> Vec<f64> {
        // The moments no longer involve the parameters: evaluate them over (x1, x2, t) only.
        let n = self.moments.mean.nvars();
        let zeros = vec![0.0; n.saturating_sub(3)];
        let (mean, second) = (
            self.moments.mean.fix_tail(&zeros),
            self.moments.second.fix_tail(&zeros),
        );
        let at = |i: usize| {
            let v = [xs[i], ys[i], ts[i]];
            let v = &v[..n.min(3)];
            cantelli(mean.eval(v), second.eval(v))
        };
        if xs.len() < PARALLEL_FROM {
            return (0..xs.len()).map(at).collect();
        }
        (0..xs.len()).into_par_iter().map(at).collect()
    }
}

/// Below this many points a grid is evaluated on the calling thread: waking
/// the thread pool costs more than a few thousand evaluations.
const PARALLEL_FROM: usize = 4096;

/// `Var/(Var + E²)` from `E[P]` and `E[P²]`; 1 when `E[P] ≥ 0`.
#[inline]
pub fn cantelli(mean: f64, second: f64) -> f64 {
    if mean >= 0.0 {
        return 1.0;
    }
    let var = (second - mean * mean).max(0.0);
    let den = var + mean * mean;
    if den <= 0.0 {
        0.0
    } else {
        var / den
    }
}

fn pad(nvars: usize, x: [f64; 2], t: f64) -> Vec<f64> {
    let mut v = vec![0.0; nvars];
    v[0] = x[0];
    v[1] = x[1];
    if nvars > 2 {
        v[2] = t;
    }
    v
}

/// The maximiser of `E[P](·, t)` over x, found by Newton's method on the
/// gradient from the origin (exact in one step when `E[P]` is quadratic in x,
/// as for every director-circle or ellipse obstacle). Used to draw the
/// expected obstacle path.
pub fn expected_centre(mean: &Poly, t: f64) -> [f64; 2] {
    let n = mean.nvars();
    let g = mean.fix(crate::poly::T, t);
    let (d1, d2) = (g.derivative(0), g.derivative(1));
    let (h11, h12, h22) = (d1.derivative(0), d1.derivative(1), d2.derivative(1));
    let mut x = [0.0, 0.0];
    for _ in 0..50 {
        let mut v = vec![0.0; n];
        v[0] = x[0];
        v[1] = x[1];
        let (g1, g2) = (d1.eval(&v), d2.eval(&v));
        let (a, b, c) = (h11.eval(&v), h12.eval(&v), h22.eval(&v));
        let det = a * c - b * b;
        if det.abs() < 1e-300 {
            break;
        }
        let step = [(c * g1 - b * g2) / det, (a * g2 - b * g1) / det];
        x = [x[0] - step[0], x[1] - step[1]];
        if step[0].abs() + step[1].abs() < 1e-13 * (1.0 + x[0].abs() + x[1].abs()) {
            break;
        }
    }
    x
}

impl RiskContour {
    /// Points on the boundary of the inner Δ-contour at time `t` (seed
    /// eq. (8) / (10)), one per ray from the expected centre (`rays` equally
    /// spaced directions): along each ray the first radius where the point is
    /// back in the contour (risk ≤ Δ), from the real roots of the constraints
    /// restricted to the ray ([`boundary_points`]). For drawing and logging;
    /// the planner never uses it.
    pub fn boundary(&self, t: f64, rays: usize) -> Vec<[f64; 2]> {
        boundary_points(&self.moments, self.delta, t, rays)
    }
}
