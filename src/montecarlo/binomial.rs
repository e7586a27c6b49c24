//! Binomial tail probabilities and their inversion in `p`, the two
//! ingredients of the Clopper–Pearson interval.
//!
//! `P(X ≤ j)` for `X ~ Binomial(n, p)` is summed from its terms, starting at
//! `j` and moving away from the mode (where the terms fall off at least
//! geometrically), from one log-probability computed with statrs' `ln_gamma`.
//! This stays accurate for any `n` up to `2^53`; the regularized incomplete
//! beta function of statrs 0.18 does not for very large balanced counts (its
//! continued fraction stops after 140 terms: `I_x(5e8, 5e8 + 1)` near the
//! mean comes out negative), and its beta quantile does not return for e.g.
//! Beta(5, 9999996) at 0.025.

use statrs::function::gamma::ln_gamma;

/// Relative size of the last term kept in a tail sum.
const TAIL_EPS: f64 = 1e-17;

/// `ln P(X = j)` for `X ~ Binomial(n, p)`, `0 < p < 1`.
fn ln_pmf(j: f64, n: f64, p: f64) -> f64 {
    ln_gamma(n + 1.0) - ln_gamma(j + 1.0) - ln_gamma(n - j + 1.0)
        + j * p.ln()
        + (n - j) * (-p).ln_1p()
}

/// `(P(X ≤ j), P(X = j))` for `X ~ Binomial(n, p)`, `0 ≤ j < n`, `0 < p < 1`.
///
/// Below the mode the sum runs `j, j − 1, …` (terms decrease), otherwise the
/// upper tail `j + 1, j + 2, …` is summed and subtracted from 1; either stops
/// once a term is below `1e-17` of the sum.
pub(crate) fn cdf_and_pmf(j: u64, n: u64, p: f64) -> (f64, f64) {
    let (jf, nf) = (j as f64, n as f64);
    let pmf = ln_pmf(jf, nf, p).exp();
    let mode = ((nf + 1.0) * p).floor();
    if jf < mode {
        let ratio = (1.0 - p) / p;
        let (mut term, mut sum) = (1.0, 1.0);
        let mut i = j;
        while i > 0 {
            term *= i as f64 / (n - i + 1) as f64 * ratio;
            sum += term;
            if term < TAIL_EPS * sum {
                break;
            }
            i -= 1;
        }
        ((pmf * sum).min(1.0), pmf)
    } else {
        let ratio = p / (1.0 - p);
        let (mut term, mut sum) = (1.0, 0.0);
        let mut i = j;
        while i < n {
            term *= (n - i) as f64 / (i + 1) as f64 * ratio;
            sum += term;
            if term < TAIL_EPS * sum {
                break;
            }
            i += 1;
        }
        ((1.0 - pmf * sum).max(0.0), pmf)
    }
}

/// The `p ∈ (0, 1)` with `P(X ≤ j) = target` for `X ~ Binomial(n, p)`,
/// `0 ≤ j < n`, `0 < target < 1`: the tail decreases in `p` with slope
/// `−(n − j) P(X = j) / (1 − p)`, so Newton's method from `start` is used,
/// kept inside a bracket that shrinks with every evaluation (a step that
/// leaves it is replaced by bisection, geometric while the bracket is far
/// from 0). At most 200 evaluations.
pub(crate) fn solve_tail(j: u64, n: u64, target: f64, start: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut p = if start > 0.0 && start < 1.0 {
        start
    } else {
        0.5
    };
    for _ in 0..200 {
        let (cdf, pmf) = cdf_and_pmf(j, n, p);
        let g = cdf - target;
        if g == 0.0 {
            return p;
        }
        if g > 0.0 {
            lo = p;
        } else {
            hi = p;
        }
        let slope = -((n - j) as f64) * pmf / (1.0 - p);
        let mut next = p - g / slope;
        if next.is_nan() || next <= lo || next >= hi {
            next = if lo > 0.0 && hi > 4.0 * lo {
                (lo * hi).sqrt()
            } else {
                0.5 * (lo + hi)
            };
        }
        if (next - p).abs() <= 2.0 * f64::EPSILON * p || hi - lo <= 2.0 * f64::EPSILON * hi {
            return next;
        }
        p = next;
    }
    p
}
