use rayon::prelude::*;

use super::{boundary_points, MomentBound};
use crate::obstacle::MomentPolys;
use crate::poly::{Poly, UPoly};

/// Which bound one polynomial of an obstacle is planned with.
#[derive(Debug, Clone, PartialEq)]
pub enum FactorBound {
    /// Cantelli's bound on `E[P]`, `E[P²]` (seed eq. (10)).
    Cantelli,
    /// The shifted higher-order moment bound ([`MomentBound`]).
    Moments(MomentBound),
}

/// The Δ-contour of one of an obstacle's polynomials `P`: where its bound
/// on `Prob(P ≥ 0)` is at most Δ.
#[derive(Debug, Clone, PartialEq)]
pub struct FactorContour {
    pub moments: MomentPolys,
    pub bound: FactorBound,
    pub delta: f64,
    /// `g1 = −E[P]` and `g2 = E[P]² − (1−Δ) E[P²]` (seed eq. (8) / (10)):
    /// under Cantelli the contour is `{g1 ≥ 0, g2 ≥ 0}`.
    pub g1: Poly,
    pub g2: Poly,
    /// What the contour was built from, to rebuild it at another Δ.
    central: Option<Vec<UPoly>>,
    horizon: (f64, f64),
}

impl FactorContour {
    /// `central`: the polynomial's central moments in time, when they do
    /// not depend on the position (then the moment bound is used if it is
    /// asked for); `horizon`: the times the order and shift are chosen over.
    pub fn new(
        moments: MomentPolys,
        delta: f64,
        central: Option<&[UPoly]>,
        horizon: (f64, f64),
    ) -> Self {
        let g1 = moments.mean.scale(-1.0);
        let g2 = moments
            .mean
            .mul(&moments.mean)
            .sub(&moments.second.scale(1.0 - delta));
        let bound = central
            .and_then(|mu| MomentBound::choose(mu, delta, horizon.0, horizon.1))
            .map_or(FactorBound::Cantelli, FactorBound::Moments);
        Self {
            moments,
            bound,
            delta,
            g1,
            g2,
            central: central.map(|c| c.to_vec()),
            horizon,
        }
    }

    /// The same polynomial's contour at another Δ.
    pub fn at_delta(&self, delta: f64) -> Self {
        Self::new(
            self.moments.clone(),
            delta,
            self.central.as_deref(),
            self.horizon,
        )
    }

    /// The bound's name and moment order: `("cantelli", 2)` or `("moments", 2k)`.
    pub fn describe(&self) -> (&'static str, usize) {
        match &self.bound {
            FactorBound::Cantelli => ("cantelli", 2),
            FactorBound::Moments(b) => ("moments", b.order),
        }
    }

    /// The bound on `Prob(P ≥ 0)` at `x`, `t` that the contour is drawn
    /// from: Cantelli's, or the moment bound.
    pub fn bound_at(&self, x: [f64; 2], t: f64) -> f64 {
        let v = pad(self.g1.nvars(), x, t);
        let mean = self.moments.mean.eval(&v);
        match &self.bound {
            FactorBound::Cantelli => cantelli(mean, self.moments.second.eval(&v)),
            FactorBound::Moments(b) => b.bound(mean, t),
        }
    }

    /// Whether `x` at `t` is in this polynomial's contour.
    pub fn contains(&self, x: [f64; 2], t: f64) -> bool {
        let v = pad(self.g1.nvars(), x, t);
        match &self.bound {
            FactorBound::Cantelli => self.g1.eval(&v) >= 0.0 && self.g2.eval(&v) >= 0.0,
            FactorBound::Moments(b) => self.g1.eval(&v) >= b.radius(t, t),
        }
    }
}

/// The Δ-contour of one obstacle `{x : P_i ≥ 0 for every i}`: the
/// collision probability is at most the smallest of the polynomials'
/// bounds, so a point is in the contour (risk ≤ Δ) when it is in one
/// polynomial's contour.
#[derive(Debug, Clone, PartialEq)]
pub struct RiskContour {
    pub delta: f64,
    pub factors: Vec<FactorContour>,
}

impl RiskContour {
    pub fn new(factors: Vec<FactorContour>, delta: f64) -> Self {
        Self { delta, factors }
    }

    /// The same obstacle's contour at another Δ.
    pub fn at_delta(&self, delta: f64) -> Self {
        Self::new(
            self.factors.iter().map(|f| f.at_delta(delta)).collect(),
            delta,
        )
    }

    /// Whether `x` at time `t` is in the inner approximation of the Δ-contour.
    pub fn contains(&self, x: [f64; 2], t: f64) -> bool {
        self.factors.iter().any(|f| f.contains(x, t))
    }

    /// The bound on `Prob(x ∈ obstacle at t)`: the smallest over the
    /// polynomials (1 where every `E[P_i] ≥ 0`).
    pub fn bound_at(&self, x: [f64; 2], t: f64) -> f64 {
        self.factors
            .iter()
            .map(|f| f.bound_at(x, t))
            .fold(1.0, f64::min)
    }

    /// [`RiskContour::bound_at`] at many points and times in parallel
    /// (`xs`, `ys`, `ts` of equal length).
    pub fn bound_grid(&self, xs: &[f64], ys: &[f64], ts: &[f64]) -> Vec<f64> {
        // The moments no longer involve the parameters: evaluate them over (x1, x2, t) only.
        let fixed: Vec<FactorContour> = self
            .factors
            .iter()
            .map(|f| {
                let n = f.moments.mean.nvars();
                let zeros = vec![0.0; n.saturating_sub(3)];
                let mut f = f.clone();
                f.moments.mean = f.moments.mean.fix_tail(&zeros);
                f.moments.second = f.moments.second.fix_tail(&zeros);
                f.g1 = f.moments.mean.scale(-1.0);
                f
            })
            .collect();
        let at = |i: usize| {
            fixed
                .iter()
                .map(|f| f.bound_at([xs[i], ys[i]], ts[i]))
                .fold(1.0, f64::min)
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
    /// eq. (8) / (10)), one per ray from `centre` (`rays` equally
    /// spaced directions): along each ray the first radius where the point is
    /// back in the contour (risk ≤ Δ), from the real roots of the constraints
    /// restricted to the ray ([`boundary_points`]). For drawing and logging;
    /// the planner never uses it.
    pub fn boundary(&self, centre: [f64; 2], t: f64, rays: usize) -> Vec<[f64; 2]> {
        boundary_points(&self.factors, centre, t, rays)
    }

    /// A centre to draw rays from: the maximiser of the first polynomial's
    /// `E[P](·, t)` (exact for every director circle or ellipse). A box has
    /// no such maximiser: its drawers take the vehicle's expected centre
    /// (`VehicleModel::expected_centre`) instead.
    pub fn centre(&self, t: f64) -> [f64; 2] {
        expected_centre(&self.factors[0].moments.mean, t)
    }
}
