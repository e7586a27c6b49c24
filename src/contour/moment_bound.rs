//! The higher-order moment bound on `Prob(P ≥ 0)` for one obstacle
//! polynomial `P` whose central moments `μ_j` depend on time only.
//!
//! With `m = E[P] < 0`, `Q = P − m` and any shift `s ≥ 0` and order `2k`,
//! `P ≥ 0` implies `Q + s ≥ −m + s > 0`, so Markov's inequality on
//! `(Q + s)^{2k}` gives
//!
//! `Prob(P ≥ 0) ≤ M(t) / (−m + s)^{2k}`,  `M(t) = E[(Q + s)^{2k}] = Σ_j C(2k, j) s^{2k−j} μ_j(t)`.
//!
//! For `k = 1` and the best `s` this is Cantelli's bound (seed eq. (10));
//! higher orders see the tails: a uniform offset of half-width `h` has
//! `μ_{2k} = h^{2k}/(2k+1)`, so the distance needed for a bound `Δ` falls
//! from `h √((1−Δ)/(3Δ))` (Cantelli, 18 h at Δ = 10⁻³) towards `h`.
//!
//! The bound is `≤ Δ` wherever `−m ≥ r` with the *radius*
//! `r = (M/Δ)^{1/2k} − s`, so on a time interval `I` the linear-in-`m`
//! condition `−m(x, t) − r(I) ≥ 0` with `r(I)` from `max_I M` implies it at
//! every instant of `I` (what the planner certifies, `crate::planner`).
//! The order and shift are chosen once per polynomial, to make `r` over the
//! whole horizon smallest.

use crate::poly::UPoly;

/// Highest moment order used (an even number).
pub const MAX_ORDER: usize = 24;

/// Relative allowance for rounding in the computed `max M`: the radius is
/// computed from `M (1 + MOMENT_ROUNDING)`.
const MOMENT_ROUNDING: f64 = 1e-9;

/// One polynomial's moment bound: order `2k`, shift `s` and `M(t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct MomentBound {
    /// The moment order `2k`.
    pub order: usize,
    /// The shift `s ≥ 0`.
    pub shift: f64,
    /// `M(t) = E[(P − E[P] + s)^{2k}]` in absolute time.
    pub m_of_t: UPoly,
    /// The Δ the order and shift were chosen for.
    pub delta: f64,
}

impl MomentBound {
    /// The best order and shift for `delta` over `[t0, tf]`, from the
    /// central moments `mu[j](t)`, `j = 0..=n` (`n` even); `None` when the
    /// moments vanish (a deterministic polynomial).
    pub fn choose(mu: &[UPoly], delta: f64, t0: f64, tf: f64) -> Option<Self> {
        let var = mu.get(2)?.max_on(t0, tf).0;
        if !(var > 0.0 && var.is_finite()) {
            return None;
        }
        let sigma = var.sqrt();
        let mut best: Option<(f64, MomentBound)> = None;
        for order in (2..mu.len()).step_by(2) {
            let radius_at = |s: f64| {
                let m = shifted_moment(mu, order, s);
                radius(&m, order, s, delta, t0, tf)
            };
            // Golden-section search for the shift on [0, 20 σ].
            let (mut a, mut b) = (0.0, 20.0 * sigma);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
            let (mut fc, mut fd) = (radius_at(c), radius_at(d));
            for _ in 0..60 {
                if fc < fd {
                    b = d;
                    d = c;
                    fd = fc;
                    c = b - g * (b - a);
                    fc = radius_at(c);
                } else {
                    a = c;
                    c = d;
                    fc = fd;
                    d = a + g * (b - a);
                    fd = radius_at(d);
                }
            }
            let s = if fc < fd { c } else { d };
            let r = radius_at(s).min(radius_at(0.0));
            let s = if radius_at(0.0) <= radius_at(s) {
                0.0
            } else {
                s
            };
            if r.is_finite() && best.as_ref().is_none_or(|(rb, _)| r < *rb) {
                best = Some((
                    r,
                    MomentBound {
                        order,
                        shift: s,
                        m_of_t: shifted_moment(mu, order, s),
                        delta,
                    },
                ));
            }
        }
        best.map(|(_, b)| b)
    }

    /// The radius `r(I)` for the time interval `[ta, tb]`: `−E[P] ≥ r` on
    /// the interval bounds the risk by Δ there.
    pub fn radius(&self, ta: f64, tb: f64) -> f64 {
        radius(&self.m_of_t, self.order, self.shift, self.delta, ta, tb)
    }

    /// The bound `M(t)/(−m + s)^{2k}` at one point (1 where `m ≥ 0`).
    pub fn bound(&self, mean: f64, t: f64) -> f64 {
        if mean >= 0.0 {
            return 1.0;
        }
        let m = self.m_of_t.eval(t).max(0.0) * (1.0 + MOMENT_ROUNDING);
        (m / (self.shift - mean).powi(self.order as i32)).min(1.0)
    }

    /// A bound valid at every instant of `[ta, tb]` where `−m ≥ min_neg_mean > 0`.
    pub fn bound_on(&self, min_neg_mean: f64, ta: f64, tb: f64) -> f64 {
        if min_neg_mean <= 0.0 {
            return 1.0;
        }
        let m = max_moment(&self.m_of_t, ta, tb);
        (m / (self.shift + min_neg_mean).powi(self.order as i32)).min(1.0)
    }
}

/// `E[(Q + s)^{order}] = Σ_j C(order, j) s^{order−j} μ_j(t)`.
fn shifted_moment(mu: &[UPoly], order: usize, s: f64) -> UPoly {
    let mut out = UPoly::new(vec![0.0]);
    let mut binom = 1.0;
    for (j, m) in mu.iter().enumerate().take(order + 1) {
        out = out.add(&m.scale(binom * s.powi((order - j) as i32)));
        binom = binom * (order - j) as f64 / (j + 1) as f64;
    }
    out
}

/// `max_[ta, tb] M (1 + rounding)`, at least 0.
fn max_moment(m: &UPoly, ta: f64, tb: f64) -> f64 {
    let max = if m.degree() == 0 {
        m.eval(ta)
    } else {
        m.max_on(ta, tb).0
    };
    max.max(0.0) * (1.0 + MOMENT_ROUNDING)
}

fn radius(m: &UPoly, order: usize, s: f64, delta: f64, ta: f64, tb: f64) -> f64 {
    (max_moment(m, ta, tb) / delta).powf(1.0 / order as f64) - s
}
