use super::Span;
use crate::poly::{mul_into, Poly, UPoly};

/// A piecewise-linear trajectory `x_i(t) = a_i + b_i t` on `t ∈ [t_{i−1}, t_i]`
/// (seed eq. (6)), continuous at the knots, stored by its waypoints
/// `w_0 … w_s` at the knot times `t_0 … t_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub times: Vec<f64>,
    pub waypoints: Vec<[f64; 2]>,
}

impl Trajectory {
    /// Equal pieces on `[t0, tf]` through `waypoints` (s + 1 of them).
    pub fn uniform(t0: f64, tf: f64, waypoints: Vec<[f64; 2]>) -> Self {
        let times = uniform_times(t0, tf, waypoints.len().saturating_sub(1).max(1));
        Self { times, waypoints }
    }

    /// Number of pieces s.
    pub fn pieces(&self) -> usize {
        self.waypoints.len() - 1
    }

    /// The piece driven at time `t`: the last one starting at or before `t`
    /// (so a knot `t_i` inside the horizon belongs to the piece it starts),
    /// piece 0 before `t_0` and the last piece from `t_s` on.
    pub fn piece_at(&self, t: f64) -> usize {
        let s = self.pieces();
        self.times.partition_point(|&ti| ti <= t).clamp(1, s) - 1
    }

    /// Position at time `t` (clamped to the horizon).
    pub fn position(&self, t: f64) -> [f64; 2] {
        let s = self.pieces();
        let t = t.clamp(self.times[0], self.times[s]);
        let i = self.piece_at(t);
        let (a, b) = (self.waypoints[i], self.waypoints[i + 1]);
        let h = self.times[i + 1] - self.times[i];
        let tau = if h > 0.0 {
            (t - self.times[i]) / h
        } else {
            0.0
        };
        [a[0] + tau * (b[0] - a[0]), a[1] + tau * (b[1] - a[1])]
    }

    /// Velocity `b_i` of piece `i`.
    pub fn velocity(&self, i: usize) -> [f64; 2] {
        let h = self.times[i + 1] - self.times[i];
        let (a, b) = (self.waypoints[i], self.waypoints[i + 1]);
        [(b[0] - a[0]) / h, (b[1] - a[1]) / h]
    }

    /// Velocity at time `t`: that of the piece driven at `t` ([`Self::piece_at`]).
    pub fn velocity_at(&self, t: f64) -> [f64; 2] {
        self.velocity(self.piece_at(t))
    }

    /// Path length `∫ ‖ẋ‖ dt` (seed eq. (5a)).
    pub fn length(&self) -> f64 {
        path_length(&self.waypoints)
    }

    /// `g(x(τ), t(τ))` on piece `i` in local time τ ∈ [0, 1], for a polynomial
    /// `g` in `(x1, x2, t)` whose other variables do not occur.
    pub fn compose_piece(&self, g: &Poly, i: usize) -> UPoly {
        self.compose_span(g, i, Span::WHOLE)
    }

    /// Part `span` of piece `i` in its own local time σ ∈ [0, 1]
    /// ([`Span`]): `x(σ)`, `t(σ)` as polynomials in σ.
    pub fn span_local(&self, i: usize, span: Span) -> [UPoly; 3] {
        let (a, b) = (self.waypoints[i], self.waypoints[i + 1]);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        [
            UPoly::new(span.line(a[0], b[0]).to_vec()),
            UPoly::new(span.line(a[1], b[1]).to_vec()),
            UPoly::new(span.line(t0, t1).to_vec()),
        ]
    }

    /// `g(x(σ), t(σ))` on part `span` of piece `i` ([`Self::span_local`]).
    pub fn compose_span(&self, g: &Poly, i: usize, span: Span) -> UPoly {
        compose_upoly(g, &self.span_local(i, span))
    }

    /// The time interval of part `span` of piece `i`.
    pub fn span_times(&self, i: usize, span: Span) -> (f64, f64) {
        span.times(self.times[i], self.times[i + 1])
    }
}

/// The knot times of `s` equal pieces on `[t0, tf]` (seed eq. (6)).
pub fn uniform_times(t0: f64, tf: f64, s: usize) -> Vec<f64> {
    (0..=s)
        .map(|i| t0 + (tf - t0) * i as f64 / s as f64)
        .collect()
}

/// Length of the polyline through `waypoints` (seed eq. (5a) for a
/// piecewise-linear trajectory, whatever its timing).
pub fn path_length(waypoints: &[[f64; 2]]) -> f64 {
    waypoints
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum()
}

/// Substitutes univariate polynomials for `x1, x2, t` in `g` (other
/// variables must not occur), giving a univariate polynomial.
pub fn compose_upoly(g: &Poly, subs: &[UPoly; 3]) -> UPoly {
    let degree = g
        .terms()
        .map(|(e, _)| {
            (0..3)
                .map(|v| e[v] as usize * subs[v].degree())
                .sum::<usize>()
        })
        .max()
        .unwrap_or(0);
    // pows[v][k]: subs[v]^k, each computed once.
    let mut pows: [Vec<Vec<f64>>; 3] = [vec![vec![1.0]], vec![vec![1.0]], vec![vec![1.0]]];
    let mut out = vec![0.0; degree + 1];
    let (mut term, mut next) = (
        Vec::with_capacity(degree + 1),
        Vec::with_capacity(degree + 1),
    );
    for (e, c) in g.terms() {
        debug_assert!(
            e[3..].iter().all(|&k| k == 0),
            "compose_upoly: parameters must be eliminated first"
        );
        term.clear();
        term.push(c);
        for v in 0..3 {
            let k = e[v] as usize;
            if k == 0 {
                continue;
            }
            while pows[v].len() <= k {
                let last = pows[v].last().unwrap();
                let p = mul_into(last, &subs[v].c, Vec::new());
                pows[v].push(p);
            }
            next = mul_into(&term, &pows[v][k], next);
            std::mem::swap(&mut term, &mut next);
        }
        for (o, t) in out.iter_mut().zip(&term) {
            *o += t;
        }
    }
    UPoly::new(out)
}
