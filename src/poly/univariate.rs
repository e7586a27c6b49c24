/// A dense univariate polynomial `Σ_k c[k] τ^k`.
///
/// Its minimum on an interval and its first non-negative point are found
/// exactly, from the real roots of its derivatives (recursive isolation:
/// between two consecutive critical points a polynomial is monotone, so each
/// sign change there brackets exactly one root, refined by bisection to
/// machine precision). Nothing is sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct UPoly {
    pub c: Vec<f64>,
}

impl UPoly {
    pub fn new(mut c: Vec<f64>) -> Self {
        while c.len() > 1 && *c.last().unwrap() == 0.0 {
            c.pop();
        }
        if c.is_empty() {
            c.push(0.0);
        }
        Self { c }
    }

    pub fn degree(&self) -> usize {
        self.c.len() - 1
    }

    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
    }

    pub fn derivative(&self) -> UPoly {
        if self.c.len() <= 1 {
            return UPoly::new(vec![0.0]);
        }
        UPoly::new(
            self.c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, &ci)| ci * k as f64)
                .collect(),
        )
    }

    pub fn add(&self, o: &UPoly) -> UPoly {
        let n = self.c.len().max(o.c.len());
        UPoly::new(
            (0..n)
                .map(|k| self.c.get(k).copied().unwrap_or(0.0) + o.c.get(k).copied().unwrap_or(0.0))
                .collect(),
        )
    }

    pub fn scale(&self, s: f64) -> UPoly {
        UPoly::new(self.c.iter().map(|&c| c * s).collect())
    }

    pub fn sub(&self, o: &UPoly) -> UPoly {
        self.add(&o.scale(-1.0))
    }

    pub fn mul(&self, o: &UPoly) -> UPoly {
        let mut out = vec![0.0; self.c.len() + o.c.len() - 1];
        for (i, a) in self.c.iter().enumerate() {
            for (j, b) in o.c.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        UPoly::new(out)
    }

    /// Sum of absolute coefficients: a bound on `|p|` over `[-1, 1]`.
    pub fn abs_sum(&self) -> f64 {
        self.c.iter().map(|c| c.abs()).sum()
    }

    /// All distinct real roots in `[a, b]`, increasing. A root of even
    /// multiplicity (a touch without sign change) is found where the value at
    /// a critical point is zero to within rounding of its evaluation.
    pub fn roots_in(&self, a: f64, b: f64) -> Vec<f64> {
        let d = self.degree();
        if d == 0 {
            return Vec::new();
        }
        if d == 1 {
            let r = -self.c[0] / self.c[1];
            return if r >= a && r <= b {
                vec![r]
            } else {
                Vec::new()
            };
        }
        let crit = self.derivative().roots_in(a, b);
        let mut pts = Vec::with_capacity(crit.len() + 2);
        pts.push(a);
        pts.extend(crit.iter().copied().filter(|&x| x > a && x < b));
        pts.push(b);
        let scale = self.eval_abs_bound(a, b);
        let tol = 64.0 * f64::EPSILON * scale;
        let mut out: Vec<f64> = Vec::new();
        let push = |x: f64, out: &mut Vec<f64>| {
            if out.last().is_none_or(|&l| x > l) {
                out.push(x);
            }
        };
        for w in pts.windows(2) {
            let (l, r) = (w[0], w[1]);
            let (fl, fr) = (self.eval(l), self.eval(r));
            if fl.abs() <= tol {
                push(l, &mut out);
            }
            if fl.abs() > tol && fr.abs() > tol && (fl < 0.0) != (fr < 0.0) {
                push(self.bisect(l, r, fl), &mut out);
            }
        }
        if self.eval(b).abs() <= tol {
            push(b, &mut out);
        }
        out
    }

    /// A bound on `|p|` evaluation scale over `[a, b]` (for rounding tolerances).
    fn eval_abs_bound(&self, a: f64, b: f64) -> f64 {
        let m = a.abs().max(b.abs()).max(1.0);
        self.c.iter().rev().fold(0.0, |acc, &ci| acc * m + ci.abs())
    }

    /// The root in `[l, r]` where `p` is monotone and changes sign.
    fn bisect(&self, mut l: f64, mut r: f64, fl: f64) -> f64 {
        let neg_left = fl < 0.0;
        for _ in 0..200 {
            let m = 0.5 * (l + r);
            if m <= l || m >= r {
                break;
            }
            let fm = self.eval(m);
            if fm == 0.0 {
                return m;
            }
            if (fm < 0.0) == neg_left {
                l = m;
            } else {
                r = m;
            }
        }
        0.5 * (l + r)
    }

    /// The exact minimum on `[a, b]`: `(value, argmin)`, taken over the end
    /// points and the real roots of the derivative.
    pub fn min_on(&self, a: f64, b: f64) -> (f64, f64) {
        let mut best = (self.eval(a), a);
        let fb = self.eval(b);
        if fb < best.0 {
            best = (fb, b);
        }
        if self.degree() >= 2 {
            for x in self.derivative().roots_in(a, b) {
                let fx = self.eval(x);
                if fx < best.0 {
                    best = (fx, x);
                }
            }
        }
        best
    }

    /// The exact maximum on `[a, b]`: `(value, argmax)`.
    pub fn max_on(&self, a: f64, b: f64) -> (f64, f64) {
        let (v, x) = self.scale(-1.0).min_on(a, b);
        (-v, x)
    }

    /// The first point of `[a, b]` where `p ≥ 0`, if any.
    pub fn first_nonneg(&self, a: f64, b: f64) -> Option<f64> {
        if self.eval(a) >= 0.0 {
            return Some(a);
        }
        let d = self.degree();
        if d == 0 {
            return None;
        }
        let mut pts: Vec<f64> = if d >= 2 {
            self.derivative().roots_in(a, b)
        } else {
            Vec::new()
        };
        pts.retain(|&x| x > a && x < b);
        pts.push(b);
        let mut l = a;
        let mut fl = self.eval(a);
        for r in pts {
            let fr = self.eval(r);
            if fr >= 0.0 {
                // p is monotone on [l, r], negative at l, non-negative at r.
                return Some(self.bisect_first_nonneg(l, r, fl));
            }
            l = r;
            fl = fr;
        }
        None
    }

    fn bisect_first_nonneg(&self, mut l: f64, mut r: f64, _fl: f64) -> f64 {
        for _ in 0..200 {
            let m = 0.5 * (l + r);
            if m <= l || m >= r {
                break;
            }
            if self.eval(m) >= 0.0 {
                r = m;
            } else {
                l = m;
            }
        }
        r
    }
}
