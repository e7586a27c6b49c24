use rand::{Rng, RngExt};
use rand_distr::{Beta, Distribution as _, Gamma, Normal};
use serde::{Deserialize, Serialize};

/// The distribution of one scalar uncertain parameter.
///
/// Parameter conventions (the seed's notation in brackets):
/// - `Uniform { low, high }` on `[low, high]` (`Uniform[l, u]`);
/// - `Normal { mean, std }`, standard deviation, not variance: the seed's
///   `Normal[0, 0.1]` is mean 0, std 0.1;
/// - `Beta { a, b }` on `[0, 1]` with density ∝ `x^(a-1) (1-x)^(b-1)`;
/// - `Gamma { shape, scale }` with mean `shape·scale`: the seed's
///   `Gamma[0.2, 0.8]` is shape 0.2, scale 0.8 (its moment recursion
///   `y_α = b (a + α − 1) y_{α−1}` is exactly this convention);
/// - `Constant { value }`, a degenerate parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "dist", rename_all = "lowercase", deny_unknown_fields)]
pub enum Distribution {
    Constant { value: f64 },
    Uniform { low: f64, high: f64 },
    Normal { mean: f64, std: f64 },
    Beta { a: f64, b: f64 },
    Gamma { shape: f64, scale: f64 },
}

impl Distribution {
    /// Problems with the parameters, each as "what is wrong, what is expected".
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let finite = |v: f64, name: &str, out: &mut Vec<String>| {
            if !v.is_finite() {
                out.push(format!("{name} = {v} is not a finite number"));
            }
        };
        match *self {
            Distribution::Constant { value } => finite(value, "value", &mut out),
            Distribution::Uniform { low, high } => {
                finite(low, "low", &mut out);
                finite(high, "high", &mut out);
                if low >= high {
                    out.push(format!(
                        "uniform needs low < high, got low = {low}, high = {high}"
                    ));
                } else if !(high - low).is_finite() {
                    out.push(format!(
                        "uniform needs a finite width high − low, got low = {low}, high = {high}"
                    ));
                }
            }
            Distribution::Normal { mean, std } => {
                finite(mean, "mean", &mut out);
                if !(std > 0.0 && std.is_finite()) {
                    out.push(format!("normal needs std > 0, got std = {std}"));
                } else if !(std * std).is_finite() {
                    out.push(format!(
                        "normal needs a finite variance std², got std = {std:e}"
                    ));
                }
            }
            Distribution::Beta { a, b } => {
                if !(a > 0.0 && a.is_finite() && b > 0.0 && b.is_finite()) {
                    out.push(format!("beta needs a > 0 and b > 0, got a = {a}, b = {b}"));
                }
            }
            Distribution::Gamma { shape, scale } => {
                if !(shape > 0.0 && shape.is_finite() && scale > 0.0 && scale.is_finite()) {
                    out.push(format!(
                        "gamma needs shape > 0 and scale > 0, got shape = {shape}, scale = {scale}"
                    ));
                }
            }
        }
        out
    }

    /// Raw moments `E[η^k]` for `k = 0..=order`, by the closed forms and
    /// recursions of seed §4.1 (Example A: uniform, normal) and Example B
    /// (beta, gamma).
    ///
    /// The normal moments use the recursion `m_k = μ m_{k−1} + (k−1) σ² m_{k−2}`,
    /// which equals the seed's Kummer-U closed form and stays exact for μ = 0.
    pub fn raw_moments(&self, order: usize) -> Vec<f64> {
        let mut m = vec![1.0; order + 1];
        for k in 1..=order {
            let kf = k as f64;
            m[k] = match *self {
                Distribution::Constant { value } => value * m[k - 1],
                Distribution::Uniform { low, high } => {
                    // (u^{k+1} − l^{k+1}) / ((u − l)(k + 1)), summed stably.
                    let mut s = 0.0;
                    for j in 0..=k {
                        s += high.powi(j as i32) * low.powi((k - j) as i32);
                    }
                    s / (kf + 1.0)
                }
                Distribution::Normal { mean, std } => {
                    let prev2 = if k >= 2 { m[k - 2] } else { 0.0 };
                    mean * m[k - 1] + (kf - 1.0) * std * std * prev2
                }
                Distribution::Beta { a, b } => (a + kf - 1.0) / (a + b + kf - 1.0) * m[k - 1],
                Distribution::Gamma { shape, scale } => scale * (shape + kf - 1.0) * m[k - 1],
            };
        }
        m
    }

    /// Central moments `E[(η − E[η])^k]` for `k = 0..=order`: closed forms
    /// for the uniform (`h^k/(k+1)` for even `k`, `h` the half-width) and the
    /// normal (`σ^k (k−1)!!`), the cumulant recursion for the gamma (every
    /// term ≥ 0), where the binomial sum over raw moments would cancel
    /// catastrophically; that sum for the beta. See
    /// [`Distribution::central_moments_with_error`].
    pub fn central_moments(&self, order: usize) -> Vec<f64> {
        self.central_moments_with_error(order).0
    }

    /// [`Distribution::central_moments`] and a bound on the rounding error
    /// of each (for the beta's binomial sum, a few ulps of the sum of the
    /// terms' magnitudes, which is what its cancellation loses).
    pub fn central_moments_with_error(&self, order: usize) -> (Vec<f64>, Vec<f64>) {
        let even = |k: usize, v: f64| if k % 2 == 0 { v } else { 0.0 };
        let ulps = |k: usize, v: f64| 4.0 * (k as f64 + 1.0) * f64::EPSILON * v.abs();
        let exact = |m: Vec<f64>| {
            let e = m.iter().enumerate().map(|(k, &v)| ulps(k, v)).collect();
            (m, e)
        };
        match *self {
            Distribution::Constant { .. } => {
                exact((0..=order).map(|k| even(k, f64::from(k == 0))).collect())
            }
            Distribution::Uniform { low, high } => {
                let h = 0.5 * (high - low);
                exact(
                    (0..=order)
                        .map(|k| even(k, h.powi(k as i32) / (k as f64 + 1.0)))
                        .collect(),
                )
            }
            Distribution::Normal { std, .. } => {
                let mut m = vec![1.0; order + 1];
                for k in 1..=order {
                    let prev2 = if k >= 2 { m[k - 2] } else { 0.0 };
                    m[k] = (k as f64 - 1.0) * std * std * prev2;
                }
                exact(m)
            }
            Distribution::Gamma { shape, scale } => {
                // Cumulants κ_n = shape · scale^n (n−1)!, and
                // μ_n = Σ_{j ≤ n−2} C(n−1, j) κ_{n−j} μ_j (all terms ≥ 0).
                let mut kappa = vec![0.0; order + 1];
                let mut fact = 1.0;
                for (n, k) in kappa.iter_mut().enumerate().skip(1) {
                    if n > 1 {
                        fact *= (n - 1) as f64;
                    }
                    *k = shape * scale.powi(n as i32) * fact;
                }
                let mut m = vec![0.0; order + 1];
                m[0] = 1.0;
                for n in 2..=order {
                    let mut binom = 1.0;
                    let mut sum = 0.0;
                    for j in 0..=n - 2 {
                        sum += binom * kappa[n - j] * m[j];
                        binom = binom * (n - 1 - j) as f64 / (j + 1) as f64;
                    }
                    m[n] = sum;
                }
                let e = m.iter().enumerate().map(|(k, &v)| ulps(k * k, v)).collect();
                (m, e)
            }
            Distribution::Beta { .. } => {
                let raw = self.raw_moments(order);
                let mu = raw[1];
                (0..=order)
                    .map(|k| {
                        if k == 1 {
                            return (0.0, 0.0);
                        }
                        let mut binom = 1.0;
                        let (mut s, mut mag) = (0.0, 0.0);
                        for j in 0..=k {
                            let term = binom * raw[j] * (-mu).powi((k - j) as i32);
                            s += term;
                            mag += term.abs();
                            binom = binom * (k - j) as f64 / (j + 1) as f64;
                        }
                        (s, ulps(k, mag))
                    })
                    .unzip()
            }
        }
    }

    /// Mean `E[η]`.
    pub fn mean(&self) -> f64 {
        self.raw_moments(1)[1]
    }

    /// Variance `Var[η]`.
    pub fn variance(&self) -> f64 {
        let m = self.raw_moments(2);
        (m[2] - m[1] * m[1]).max(0.0)
    }

    /// Support `[lo, hi]` (infinite ends where unbounded).
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Distribution::Constant { value } => (value, value),
            Distribution::Uniform { low, high } => (low, high),
            Distribution::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Distribution::Beta { .. } => (0.0, 1.0),
            Distribution::Gamma { .. } => (0.0, f64::INFINITY),
        }
    }

    /// Draws one value. The distribution must be valid (see [`Self::problems`]).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match *self {
            Distribution::Constant { value } => value,
            Distribution::Uniform { low, high } => low + (high - low) * rng.random::<f64>(),
            Distribution::Normal { mean, std } => Normal::new(mean, std)
                .map(|d| d.sample(rng))
                .unwrap_or(mean),
            Distribution::Beta { a, b } => Beta::new(a, b).map(|d| d.sample(rng)).unwrap_or(0.5),
            Distribution::Gamma { shape, scale } => Gamma::new(shape, scale)
                .map(|d| d.sample(rng))
                .unwrap_or(shape * scale),
        }
    }

    /// A short human-readable form, e.g. `uniform(0.3, 0.4)`.
    pub fn describe(&self) -> String {
        match *self {
            Distribution::Constant { value } => format!("constant({value})"),
            Distribution::Uniform { low, high } => format!("uniform({low}, {high})"),
            Distribution::Normal { mean, std } => format!("normal(mean={mean}, std={std})"),
            Distribution::Beta { a, b } => format!("beta({a}, {b})"),
            Distribution::Gamma { shape, scale } => format!("gamma(shape={shape}, scale={scale})"),
        }
    }
}
