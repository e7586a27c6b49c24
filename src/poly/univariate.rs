/// A dense univariate polynomial `Σ_k c[k] τ^k`.
///
/// Its minimum on an interval and its first non-negative point are found
/// exactly, from the real roots of its derivatives (recursive isolation:
/// between two consecutive critical points a polynomial is monotone, so each
/// sign change there brackets exactly one root, refined to machine precision
/// by a Newton-type iteration safeguarded by bisection). Nothing is sampled.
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
        UPoly::new(mul_into(&self.c, &o.c, Vec::new()))
    }

    /// Sum of absolute coefficients: a bound on `|p|` over `[-1, 1]`.
    pub fn abs_sum(&self) -> f64 {
        self.c.iter().map(|c| c.abs()).sum()
    }

    /// All distinct real roots in `[a, b]`, increasing. A root of even
    /// multiplicity (a touch without sign change) is found where the value at
    /// a critical point is zero to within rounding of its evaluation.
    ///
    /// The roots of `p^(n−1)` (linear), …, `p′`, `p` are found in turn, each
    /// derivative's roots splitting `[a, b]` into monotone brackets of the
    /// next. A sign change in a bracket is refined as by bisection to
    /// adjacent floating-point numbers across the computed sign change, but in
    /// a handful of evaluations instead of ~55: the closed form for a
    /// quadratic, otherwise Laguerre's correction of Newton's step
    /// safeguarded by bisection, then a bracket of a few ulps around the last
    /// iterate (see `refine`).
    pub fn roots_in(&self, a: f64, b: f64) -> Vec<f64> {
        let mut out = Vec::new();
        self.roots_into(a, b, &mut out);
        out
    }

    /// [`Self::roots_in`] appended to `out` (whatever `out` already holds):
    /// no allocation up to degree 12 beyond the growth of `out`.
    pub fn roots_into(&self, a: f64, b: f64, out: &mut Vec<f64>) {
        match self.trimmed_degree() {
            0 => {}
            1 => {
                let r = -self.c[0] / self.c[1];
                if r >= a && r <= b {
                    out.push(r);
                }
            }
            n => self.with_derivatives(n, |ders, buf| {
                out.extend_from_slice(isolate(ders, n, a, b, 0, buf));
            }),
        }
    }

    /// Fujiwara's bound `2 max_k |c_{n−k}/c_n|^{1/k}` (with `c_0/2` for
    /// `k = n`) on the moduli of all complex roots (`c_n` the last
    /// coefficient, assumed non-zero; 0 for a constant): unlike Cauchy's
    /// `1 + max |c_k/c_n|` it scales with the roots, which keeps the outermost
    /// bracket of [`Self::roots_in`] on `[0, bound]` short.
    pub fn root_bound(&self) -> f64 {
        let c = &self.c;
        let n = c.len() - 1;
        if n == 0 {
            return 0.0;
        }
        let lead = c[n].abs();
        (1..=n)
            .map(|k| {
                let ck = c[n - k].abs() / lead;
                let ck = if k == n { 0.5 * ck } else { ck };
                match k {
                    1 => ck,
                    2 => ck.sqrt(),
                    _ => ck.powf(1.0 / k as f64),
                }
            })
            .fold(0.0, f64::max)
            * 2.0
    }

    /// The degree without trailing zero coefficients (the fields are public,
    /// so `c` need not be normalised as by [`Self::new`]).
    fn trimmed_degree(&self) -> usize {
        self.c.iter().rposition(|&ci| ci != 0.0).unwrap_or(0)
    }

    /// Runs `f` on the table of `p, p′, …, p^(n−1)` (degree `n ≥ 2`, the
    /// `k`-th derivative at [`level_offset`]) and a scratch buffer for
    /// [`isolate`], both on the stack up to degree [`STACK_DEGREE`] (a
    /// smaller buffer up to degree 4, the common case, so as not to clear
    /// the large one). Each derivative is formed from the previous one as by
    /// [`Self::derivative`].
    fn with_derivatives<R>(&self, n: usize, f: impl FnOnce(&[f64], &mut [f64]) -> R) -> R {
        let need = buffer_len(n);
        if need <= SMALL_LEN {
            self.derivatives_in(n, &mut [0.0; SMALL_LEN][..need], f)
        } else if need <= STACK_LEN {
            self.derivatives_in(n, &mut [0.0; STACK_LEN][..need], f)
        } else {
            self.derivatives_in(n, &mut vec![0.0; need], f)
        }
    }

    fn derivatives_in<R>(
        &self,
        n: usize,
        buf: &mut [f64],
        f: impl FnOnce(&[f64], &mut [f64]) -> R,
    ) -> R {
        let (ders, scratch) = buf.split_at_mut(level_offset(n, n));
        ders[..=n].copy_from_slice(&self.c[..=n]);
        for k in 1..n {
            let (prev, cur) = ders.split_at_mut(level_offset(n, k));
            let prev = &prev[level_offset(n, k - 1)..];
            for j in 0..=n - k {
                cur[j] = prev[j + 1] * (j + 1) as f64;
            }
        }
        f(ders, scratch)
    }

    /// The exact minimum on `[a, b]`: `(value, argmin)`, taken over the end
    /// points and the real roots of the derivative.
    pub fn min_on(&self, a: f64, b: f64) -> (f64, f64) {
        let mut best = (self.eval(a), a);
        let fb = self.eval(b);
        if fb < best.0 {
            best = (fb, b);
        }
        let n = self.trimmed_degree();
        if n >= 2 {
            self.with_derivatives(n, |ders, buf| {
                for &x in isolate(ders, n, a, b, 1, buf) {
                    let fx = self.eval(x);
                    if fx < best.0 {
                        best = (fx, x);
                    }
                }
            });
        }
        best
    }

    /// The exact maximum on `[a, b]`: `(value, argmax)`.
    pub fn max_on(&self, a: f64, b: f64) -> (f64, f64) {
        let (v, x) = self.scale(-1.0).min_on(a, b);
        (-v, x)
    }

    /// The first point of `[a, b]` where `p ≥ 0`, if any: `a` itself, or in
    /// the first monotone piece between critical points that ends
    /// non-negative, the first floating-point number where the computed `p`
    /// is `≥ 0` (its left neighbour evaluates negative).
    pub fn first_nonneg(&self, a: f64, b: f64) -> Option<f64> {
        let fa = self.eval(a);
        if fa >= 0.0 {
            return Some(a);
        }
        let n = self.trimmed_degree();
        if n == 0 {
            return None;
        }
        let c = &self.c[..=n];
        // p is monotone on [l, r], negative at l.
        let scan = |crit: &[f64]| {
            let (mut l, mut fl) = (a, fa);
            for r in crit.iter().copied().filter(|&x| x > a && x < b).chain([b]) {
                let fr = horner(c, r);
                if fr >= 0.0 {
                    return Some(refine(c, [l, r], [fl, fr], false));
                }
                (l, fl) = (r, fr);
            }
            None
        };
        if n == 1 {
            scan(&[])
        } else {
            self.with_derivatives(n, |ders, buf| scan(isolate(ders, n, a, b, 1, buf)))
        }
    }
}

/// Highest degree whose table of derivatives and root lists fit the stack
/// buffer of [`UPoly::with_derivatives`] (higher degrees allocate once).
const STACK_DEGREE: usize = 12;
const STACK_LEN: usize = buffer_len(STACK_DEGREE);
const SMALL_LEN: usize = buffer_len(4);

/// Length of the buffer of [`UPoly::with_derivatives`] for degree `n`: the
/// table of derivatives and two lists of at most `n + 1` roots.
const fn buffer_len(n: usize) -> usize {
    level_offset(n, n) + 2 * (n + 1)
}

/// Offset of the `k`-th derivative (degree `n − k`, `n − k + 1`
/// coefficients) in the table of a degree-`n` polynomial:
/// `Σ_{j<k} (n − j + 1)`.
#[inline]
const fn level_offset(n: usize, k: usize) -> usize {
    k * (n + 1) - k * k.saturating_sub(1) / 2
}

/// The real roots in `[a, b]` of the derivative of order `lowest` (`< n`),
/// from the top down: the `(n−1)`-th derivative is linear, and the roots of
/// each derivative bracket those of the one below ([`level_roots`]).
/// `buf` holds `2 (n + 1)` values; the roots are returned as part of it.
fn isolate<'s>(
    ders: &[f64],
    n: usize,
    a: f64,
    b: f64,
    lowest: usize,
    buf: &'s mut [f64],
) -> &'s [f64] {
    let (mut cur, mut next) = buf.split_at_mut(n + 1);
    let lin = &ders[level_offset(n, n - 1)..][..2];
    let r = -lin[0] / lin[1];
    let mut m = usize::from(r >= a && r <= b);
    cur[0] = r;
    for k in (lowest..n - 1).rev() {
        let c = &ders[level_offset(n, k)..][..n - k + 1];
        m = level_roots(c, a, b, &cur[..m], next);
        std::mem::swap(&mut cur, &mut next);
    }
    &cur[..m]
}

/// The distinct real roots in `[a, b]` of `Σ c[k] x^k` (degree ≥ 2) into
/// `out`, given the real roots `crit` of its derivative in `[a, b]`
/// (increasing); returns how many. Between consecutive critical points the
/// polynomial is monotone: a sign change there brackets one root
/// ([`refine`]), and a value within rounding of zero at a critical point or
/// an end is a root (a touch, or a root at the end).
fn level_roots(c: &[f64], a: f64, b: f64, crit: &[f64], out: &mut [f64]) -> usize {
    let m = a.abs().max(b.abs()).max(1.0);
    let scale = c.iter().rev().fold(0.0, |acc, &ci| acc * m + ci.abs());
    let tol = 64.0 * f64::EPSILON * scale;
    let mut len = 0;
    let mut push = |x: f64| {
        if len == 0 || x > out[len - 1] {
            out[len] = x;
            len += 1;
        }
    };
    let (mut l, mut fl) = (a, horner(c, a));
    for r in crit.iter().copied().filter(|&x| x > a && x < b).chain([b]) {
        let fr = horner(c, r);
        if fl.abs() <= tol {
            push(l);
        } else if fr.abs() > tol && (fl < 0.0) != (fr < 0.0) {
            push(refine(c, [l, r], [fl, fr], true));
        }
        (l, fl) = (r, fr);
    }
    if fl.abs() <= tol {
        push(b);
    }
    len
}

#[inline]
fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// `(p(x), p′(x), p″(x))` in one Horner pass; `p(x)` is bit for bit [`horner`].
#[inline]
fn horner_d2(c: &[f64], x: f64) -> (f64, f64, f64) {
    let (mut f, mut df, mut d2f) = (0.0, 0.0, 0.0);
    for &ci in c.iter().rev() {
        d2f = d2f * x + df;
        df = df * x + f;
        f = f * x + ci;
    }
    (f, df, 2.0 * d2f)
}

/// The floating-point neighbour of `x` (finite) towards `+∞` if `up`,
/// else towards `−∞`.
#[inline]
fn next_float(x: f64, up: bool) -> f64 {
    if x == 0.0 {
        let tiny = f64::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let bits = x.to_bits();
    f64::from_bits(if (x > 0.0) == up { bits + 1 } else { bits - 1 })
}

/// Most steps of each loop of [`refine`] (the Newton–bisection loop at least
/// halves the bracket every other step, so this is not reached on brackets
/// of normal numbers).
const MAX_STEPS: usize = 200;

/// The root in `[l, r]` of `p = Σ c[k] x^k` (degree ≥ 1), monotone there,
/// with `fl = p(l)` non-zero and `fr = p(r)` of the other sign (or zero, when
/// not `exact_zero`). With `g = ±p` negative at `l`, the result is that of
/// bisecting to machine precision: `l` and `r` are moved to adjacent
/// floating-point numbers with `g(l) < 0 ≤ g(r)` and `r` is returned (the
/// first point where the computed `g` is non-negative, for
/// [`UPoly::first_nonneg`]); when `exact_zero` (roots), their midpoint
/// rounded, as bisection gave, or any point where `p` evaluates to exactly 0.
///
/// 1. For a quadratic, the closed form ([`quadratic_root`]). Otherwise,
///    from the secant point of the bracket, Laguerre's step
///    `n p / (p′ + sgn(p′) √((n−1)((n−1) p′² − n p p″)))` (Newton's step
///    `p/p′` corrected by `p″`: cubic near a simple root, and exact for
///    `(x − ρ)^n`, so a start far from the root costs few steps, where
///    Newton's would shrink the distance by only `1 − 1/n` per step),
///    safeguarded as in `rtsafe`: a bisection step whenever it
///    leaves the bracket or is not half the step before last. It stops when
///    the step is below `ε |x|`, or the next correction predicted at
///    quadratic convergence, `δ_k³/δ_{k−1}²`, is.
/// 2. The sign change is bracketed around the last iterate `z` ([`polish`]):
///    `z` is evaluated and becomes one end of the bracket, then points 1, 4,
///    16, … ulps from it towards the other end until the sign changes
///    (usually at the first).
/// 3. Bisection of that bracket to adjacent numbers (usually no step).
fn refine(c: &[f64], [mut l, mut r]: [f64; 2], [fl, fr]: [f64; 2], exact_zero: bool) -> f64 {
    // Whether a value is on the side of l.
    let neg = |f: f64| if fl < 0.0 { f < 0.0 } else { f > 0.0 };
    // 1. The closed form for a quadratic, or Laguerre–bisection.
    if let Some(z) = quadratic_root(c, [l, r]) {
        return polish(c, [l, r], z, neg, exact_zero);
    }
    let mut x = l - fl * ((r - l) / (fr - fl));
    if !(x > l && x < r) {
        x = 0.5 * (l + r);
    }
    let n = (c.len() - 1) as f64;
    // The last two steps, and whether the last was Laguerre's.
    let (mut step, mut step_before, mut was_laguerre) = (r - l, r - l, false);
    let mut z = x;
    for _ in 0..MAX_STEPS {
        let (f, df, d2f) = horner_d2(c, x);
        if narrow(x, f, [&mut l, &mut r], &neg, exact_zero) {
            return x;
        }
        let disc = (n - 1.0) * ((n - 1.0) * df * df - n * f * d2f);
        let delta = n * f / (df + disc.max(0.0).sqrt().copysign(df));
        let (a, tiny) = (delta.abs(), f64::EPSILON * x.abs());
        if a <= tiny || (was_laguerre && a * a * a <= tiny * step * step) {
            z = x - delta;
            break;
        }
        let next = x - delta;
        let use_laguerre = next > l && next < r && 2.0 * a <= step_before.abs();
        step_before = step;
        let mid = 0.5 * (l + r);
        if use_laguerre {
            (step, x, was_laguerre) = (delta, next, true);
        } else if mid > l && mid < r {
            (step, x, was_laguerre) = (x - mid, mid, false);
        } else {
            // l and r are adjacent.
            z = x;
            break;
        }
    }
    polish(c, [l, r], z, neg, exact_zero)
}

/// For `c` of degree 2, the one of the stable pair `q/c2`, `c0/q`
/// (`q = −(c1 + sgn(c1) √disc)/2`) nearest to `[l, r]`, clamped to it (the
/// vertex if rounding made the discriminant negative).
#[inline]
fn quadratic_root(c: &[f64], [l, r]: [f64; 2]) -> Option<f64> {
    let &[c0, c1, c2] = c else {
        return None;
    };
    let disc = c1 * c1 - 4.0 * c2 * c0;
    let x = if disc >= 0.0 {
        let q = -0.5 * (c1 + disc.sqrt().copysign(c1));
        let off = |x: f64| {
            if x.is_nan() {
                f64::INFINITY
            } else {
                (l - x).max(x - r)
            }
        };
        let (x1, x2) = (q / c2, c0 / q);
        if off(x1) <= off(x2) {
            x1
        } else {
            x2
        }
    } else {
        -c1 / (2.0 * c2)
    };
    Some(if x >= l { x.min(r) } else { l })
}

/// One evaluation inside the bracket `[l, r]`: `f = p(y)` moves the end on
/// its side (`neg`: the side of `l`) to `y`. True when `exact_zero` and `f`
/// is exactly 0: `y` is the root to return.
#[inline]
fn narrow(
    y: f64,
    f: f64,
    [l, r]: [&mut f64; 2],
    neg: &impl Fn(f64) -> bool,
    exact_zero: bool,
) -> bool {
    if f == 0.0 && exact_zero {
        return true;
    }
    if neg(f) {
        *l = y;
    } else {
        *r = y;
    }
    false
}

/// Steps 2 and 3 of [`refine`]: from `z` near the sign change in `[l, r]`
/// (`neg` the side of `l`), adjacent floating-point numbers across it.
fn polish(
    c: &[f64],
    [mut l, mut r]: [f64; 2],
    z: f64,
    neg: impl Fn(f64) -> bool,
    exact_zero: bool,
) -> f64 {
    // 2. A bracket of a few ulps around z.
    if z > l && z < r && narrow(z, horner(c, z), [&mut l, &mut r], &neg, exact_zero) {
        return z;
    }
    let from_left = z <= l;
    let from = if from_left { l } else { r };
    let mut d = (next_float(from, from_left) - from).abs();
    for _ in 0..64 {
        let y = if from_left { l + d } else { r - d };
        if !(y > l && y < r) {
            break;
        }
        if narrow(y, horner(c, y), [&mut l, &mut r], &neg, exact_zero) {
            return y;
        }
        if (l == y) != from_left {
            break; // the far end moved: the sign change is bracketed
        }
        d *= 4.0;
    }
    // 3. Bisection to adjacent numbers.
    for _ in 0..MAX_STEPS {
        let m = 0.5 * (l + r);
        if m <= l || m >= r {
            break;
        }
        if narrow(m, horner(c, m), [&mut l, &mut r], &neg, exact_zero) {
            return m;
        }
    }
    if exact_zero {
        0.5 * (l + r)
    } else {
        r
    }
}

/// The coefficients of the product of the polynomials with coefficients `a`
/// and `b`, written into `out` (whose allocation is reused).
pub fn mul_into(a: &[f64], b: &[f64], mut out: Vec<f64>) -> Vec<f64> {
    out.clear();
    out.resize(a.len() + b.len() - 1, 0.0);
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Π (x − r)` for the given roots.
    fn from_roots(roots: &[f64]) -> UPoly {
        roots.iter().fold(UPoly::new(vec![1.0]), |p, &r| {
            p.mul(&UPoly::new(vec![-r, 1.0]))
        })
    }

    /// What bisection to machine precision would return: `x` evaluates to
    /// exactly 0, or one of its neighbours is across the computed sign change.
    fn at_sign_change(p: &UPoly, x: f64) -> bool {
        let f = p.eval(x);
        f == 0.0
            || [false, true]
                .iter()
                .any(|&up| (p.eval(next_float(x, up)) < 0.0) != (f < 0.0))
    }

    #[test]
    fn simple_roots_are_found_to_machine_precision() {
        // Roots, interval, accuracy (limited by the rounding of the
        // coefficients: 9 or 15 equispaced roots are ill-conditioned, and the
        // former bisection was no closer).
        for (roots, [a, b], tol) in [
            (vec![0.25, 0.5, 0.75], [0.0, 1.0], 1e-15),
            (
                vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9],
                [0.0, 1.0],
                1e-10,
            ),
            (vec![-1.5, 0.01, 0.02, 2.5, 3.0], [-2.0, 4.0], 1e-13),
            (vec![1e-3, 0.5, 1e3], [0.0, 2e3], 1e-15),
            // Above the stack degree: the derivative table is allocated.
            ((1..16).map(|k| k as f64 / 16.0).collect(), [0.0, 1.0], 1e-6),
        ] {
            let p = from_roots(&roots);
            let found = p.roots_in(a, b);
            assert_eq!(found.len(), roots.len(), "{roots:?}: {found:?}");
            for (x, r) in found.iter().zip(&roots) {
                assert!((x - r).abs() <= tol * r.abs().max(1.0), "{x} for {r}");
                assert!(at_sign_change(&p, *x), "{x} for {r}");
            }
        }
    }

    #[test]
    fn touches_and_roots_at_the_ends_are_reported() {
        // A double root at 0.5 (a touch), simple roots at the ends.
        let p = from_roots(&[0.0, 0.5, 0.5, 1.0]);
        let found = p.roots_in(0.0, 1.0);
        assert_eq!(found.len(), 3, "{found:?}");
        assert_eq!(found[0], 0.0);
        assert!((found[1] - 0.5).abs() < 1e-7, "{found:?}");
        assert_eq!(found[2], 1.0);
        // No real root: nothing; one outside [a, b]: nothing.
        assert!(UPoly::new(vec![1.0, 0.0, 1.0])
            .roots_in(-5.0, 5.0)
            .is_empty());
        assert!(from_roots(&[2.0, 3.0, 4.0]).roots_in(0.0, 1.0).is_empty());
    }

    #[test]
    fn roots_into_appends_whatever_out_holds() {
        let mut out = vec![7.0];
        from_roots(&[0.2, 0.6, 0.9]).roots_into(0.0, 1.0, &mut out);
        assert_eq!(out.len(), 4);
        assert_eq!(out[0], 7.0);
        assert!((out[1] - 0.2).abs() < 1e-15 && (out[3] - 0.9).abs() < 1e-15);
    }

    #[test]
    fn first_nonneg_is_the_first_float_where_p_is_nonnegative() {
        let p = from_roots(&[0.3, 0.6, 2.0]); // < 0 on [0, 0.3)
        let x = p.first_nonneg(0.0, 1.0).unwrap();
        assert!((x - 0.3).abs() < 1e-15);
        assert!(p.eval(x) >= 0.0 && p.eval(next_float(x, false)) < 0.0);
        // Rises to a maximum below 0 in (0, 1), then to 0 only past b.
        let q = from_roots(&[0.5, 0.5])
            .scale(-1.0)
            .sub(&UPoly::new(vec![1e-3]));
        assert_eq!(q.first_nonneg(0.0, 1.0), None);
        assert_eq!(q.scale(-1.0).first_nonneg(0.0, 1.0), Some(0.0));
    }

    #[test]
    fn root_bound_bounds_every_root() {
        for roots in [
            vec![0.5, -3.0, 7.0],
            vec![1e-3, 2e-3],
            vec![-40.0, 1.0, 1.0, 2.0],
        ] {
            let b = from_roots(&roots).root_bound();
            let m = roots.iter().fold(0.0f64, |m, r| m.max(r.abs()));
            assert!(b >= m && b <= 4.0 * m, "{b} for {roots:?}");
        }
        // x² + 1: roots ±i.
        assert!(UPoly::new(vec![1.0, 0.0, 1.0]).root_bound() >= 1.0);
    }
}
