//! Binomial proportions with exact (Clopper–Pearson) confidence intervals.

use serde::{Deserialize, Serialize};
use statrs::function::erf::erfc_inv;

use super::binomial::solve_tail;

/// An estimated probability: `hits` successes in `n` samples, the point
/// estimate `p = hits / n` and its two-sided Clopper–Pearson interval
/// `[lo, hi]` at level `confidence`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub hits: u64,
    pub n: u64,
    pub p: f64,
    pub lo: f64,
    pub hi: f64,
    pub confidence: f64,
}

impl Estimate {
    /// The estimate of `hits` in `n` with its Clopper–Pearson interval
    /// (see [`clopper_pearson`]; `p = 0` when `n = 0`).
    pub fn new(hits: u64, n: u64, confidence: f64) -> Self {
        let (lo, hi) = clopper_pearson(hits, n, confidence);
        let p = if n == 0 {
            0.0
        } else {
            hits.min(n) as f64 / n as f64
        };
        Self {
            hits,
            n,
            p,
            lo,
            hi,
            confidence,
        }
    }

    /// Half the interval's width, `(hi − lo) / 2`.
    pub fn half_width(&self) -> f64 {
        0.5 * (self.hi - self.lo)
    }
}

/// The two-sided Clopper–Pearson interval for `k` successes in `n` trials at
/// level `confidence = 1 − α`: the set of `p` for which neither tail of
/// Binomial(n, p) at `k` has probability below `α/2`, i.e. (`X ~ Binomial(n, p)`)
///
/// ```text
///   lo: P(X ≥ k; lo) = α/2   (0 when k = 0)      [= Beta(k, n − k + 1).quantile(α/2)]
///   hi: P(X ≤ k; hi) = α/2   (1 when k = n)      [= Beta(k + 1, n − k).quantile(1 − α/2)]
/// ```
///
/// with the closed forms `hi = 1 − (α/2)^(1/n)` for `k = 0` and
/// `lo = (α/2)^(1/n)` for `k = n`; otherwise the tails are inverted in `p`
/// (see the `binomial` module), for `k > n/2` through the mirror image
/// `(lo, hi)(k) = (1 − hi, 1 − lo)(n − k)`. Without data (`n = 0`) the
/// interval is `[0, 1]`; `k > n` is read as `k = n`; a `confidence` outside
/// (0, 1) gives `(NaN, NaN)`.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    if !(confidence > 0.0 && confidence < 1.0) {
        return (f64::NAN, f64::NAN);
    }
    if n == 0 {
        return (0.0, 1.0);
    }
    let k = k.min(n);
    let half_alpha = 0.5 * (1.0 - confidence);
    let nf = n as f64;
    if k == 0 {
        // 1 − (α/2)^(1/n), without cancellation for large n.
        return (0.0, -(half_alpha.ln() / nf).exp_m1());
    }
    if k == n {
        return (half_alpha.powf(1.0 / nf), 1.0);
    }
    if 2 * k > n {
        let (lo, hi) = clopper_pearson(n - k, n, confidence);
        return (1.0 - hi, 1.0 - lo);
    }
    // Starting points: the Wilson score interval.
    let z = std::f64::consts::SQRT_2 * erfc_inv(2.0 * half_alpha);
    let (kf, z2) = (k as f64, z * z);
    let centre = (kf + 0.5 * z2) / (nf + z2);
    let spread = z / (nf + z2) * (kf * (nf - kf) / nf + 0.25 * z2).sqrt();
    let hi = solve_tail(k, n, half_alpha, centre + spread);
    let lo = solve_tail(k - 1, n, 1.0 - half_alpha, centre - spread);
    (lo, hi)
}
