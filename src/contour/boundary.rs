//! Boundary points of the inner Δ-contour at one time (seed eq. (8) static,
//! eq. (10) dynamic), exactly, along rays from the expected centre.
//!
//! At a fixed `t` both constraints are bivariate polynomials in `(x1, x2)`;
//! shifted to the expected centre `c` and restricted to the ray
//! `c + r (cos a, sin a)` each becomes a univariate polynomial in `r` whose
//! coefficient of `r^k` is `Σ_{i+j=k} b_ij cos^i a sin^j a` (the `b_ij` of the
//! shifted polynomial, computed once for all rays). The first contained radius
//! is then read off the real roots of the two univariate polynomials.

use super::expected_centre;
use crate::obstacle::MomentPolys;
use crate::poly::UPoly;

/// Relative step towards the contained side of a computed boundary radius:
/// far below the 1e-6 resolution of the former bisection, well above the
/// rounding of the multivariate evaluation in `RiskContour::contains` (about
/// 5e-9 of the radius on the highway scenario at t = 4 s), so a returned
/// point tests as contained.
const INSIDE_MARGIN: f64 = 1e-7;

/// Points on the boundary of the inner Δ-contour `{−E[P] ≥ 0,
/// E[P]² − (1−Δ) E[P²] ≥ 0}` (seed eq. (8) / (10)) at time `t`, one per ray
/// from the expected centre (`rays` equally spaced directions, the first
/// along +x1): along each ray the first radius `r ≥ 0` where the point is in
/// the contour (risk ≤ Δ), also where the contained part of the ray is not
/// one interval, from the real roots of the two constraints restricted to the
/// ray, reported `INSIDE_MARGIN` (relative) on the contained side. Uncertain parameters that survive in the moments are taken as 0, as in
/// `RiskContour::contains`. A ray that never reaches the contour gives no
/// point. For drawing and logging; the planner never uses it.
pub fn boundary_points(moments: &MomentPolys, delta: f64, t: f64, rays: usize) -> Vec<[f64; 2]> {
    let c = expected_centre(&moments.mean, t);
    let mean = Biv::at_time(&moments.mean, t).shifted(c);
    let second = Biv::at_time(&moments.second, t).shifted(c);
    let g1 = mean.scale(-1.0);
    let g2 = mean.mul(&mean).sub_scaled(&second, 1.0 - delta);
    let deg = g1.deg.max(g2.deg);
    let (mut cs, mut sn) = (vec![1.0; deg + 1], vec![1.0; deg + 1]);
    (0..rays)
        .filter_map(|k| {
            let a = std::f64::consts::TAU * k as f64 / rays as f64;
            let d = [a.cos(), a.sin()];
            for i in 1..=deg {
                cs[i] = cs[i - 1] * d[0];
                sn[i] = sn[i - 1] * d[1];
            }
            let r = first_contained(&g1.along(&cs, &sn), &g2.along(&cs, &sn))?;
            Some([c[0] + r * d[0], c[1] + r * d[1]])
        })
        .collect()
}

/// The smallest `r ≥ 0` with `g1(r) ≥ 0` and `g2(r) ≥ 0`, if any. The
/// candidates are 0 and the real roots of both polynomials in `[0, R]` (`R`
/// a bound on all root moduli); between two consecutive candidates neither
/// changes sign, so an interval is contained exactly when its midpoint is
/// (decided away from the roots, where rounding cannot flip a sign), and past
/// the last root when both leading coefficients are non-negative.
fn first_contained(g1: &UPoly, g2: &UPoly) -> Option<f64> {
    let ok = |r: f64| g1.eval(r) >= 0.0 && g2.eval(r) >= 0.0;
    let mut pts = Vec::with_capacity(g1.c.len() + g2.c.len());
    pts.push(0.0);
    for g in [g1, g2] {
        let b = root_bound(&g.c);
        if !b.is_finite() {
            // Degenerate: the root bound overflows, or NaN coefficients.
            return None;
        }
        if b > 0.0 {
            sign_changes(&g.c, 0.0, b, &mut pts);
        }
    }
    pts.sort_unstable_by(f64::total_cmp);
    pts.dedup();
    for w in pts.windows(2) {
        let m = 0.5 * (w[0] + w[1]);
        if m > w[0] && m < w[1] && ok(m) {
            return Some(settle(w[0], m, ok));
        }
    }
    let last = *pts.last().unwrap();
    let lead_ok = |g: &UPoly| *g.c.last().unwrap() >= 0.0;
    if lead_ok(g1) && lead_ok(g2) {
        // Every point past the last root is contained.
        return Some(settle(last, last + last.max(1.0), ok));
    }
    None
}

/// The left end `l` of a contained interval whose interior point `m` is
/// contained, moved `INSIDE_MARGIN` (relative) towards `m`, and further if
/// rounding at the root still leaves it outside.
fn settle(l: f64, m: f64, ok: impl Fn(f64) -> bool) -> f64 {
    if l == 0.0 && ok(0.0) {
        return 0.0;
    }
    let mut step = INSIDE_MARGIN * if l > 0.0 { l } else { m };
    for _ in 0..64 {
        let r = l + step;
        if !(r < m) {
            break;
        }
        if ok(r) {
            return r;
        }
        step *= 4.0;
    }
    m
}

/// Fujiwara's bound `2 max_k |c_{n−k}/c_n|^{1/k}` (with `c_0/2` for `k = n`)
/// on the moduli of all roots of `Σ c[k] r^k` (`c[n] ≠ 0`; 0 for a
/// constant): unlike Cauchy's `1 + max |c_k/c_n|` it scales with the roots,
/// which keeps the outermost bracket of `sign_changes` short.
fn root_bound(c: &[f64]) -> f64 {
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

/// Appends the roots of `Σ c[k] r^k` (`c[n] ≠ 0`) in `[a, b]` where it
/// changes sign, plus any exact zeros at the critical points or ends, in
/// increasing order. Recursive isolation as in `UPoly::roots_in`: between
/// consecutive sign changes of the derivative the polynomial is monotone, so a
/// sign change there brackets exactly one root, refined by Newton's method
/// safeguarded by bisection (a few steps instead of a bisection to machine
/// precision). Degrees 1 and 2 are solved in closed form. A root of even
/// multiplicity (a touch without sign change) is not reported: it neither
/// starts nor ends a contained interval of positive length.
fn sign_changes(c: &[f64], a: f64, b: f64, out: &mut Vec<f64>) {
    let n = c.len() - 1;
    let keep = |r: f64, out: &mut Vec<f64>| {
        if r >= a && r <= b {
            out.push(r);
        }
    };
    match n {
        0 => {}
        1 => keep(-c[0] / c[1], out),
        2 => {
            let disc = c[1] * c[1] - 4.0 * c[2] * c[0];
            if disc > 0.0 {
                // The stable pair: q/c2 and c0/q.
                let q = -0.5 * (c[1] + disc.sqrt().copysign(c[1]));
                let (r1, r2) = (q / c[2], c[0] / q);
                keep(r1.min(r2), out);
                keep(r1.max(r2), out);
            }
        }
        _ => {
            let dc: Vec<f64> = (1..=n).map(|k| c[k] * k as f64).collect();
            let mut pts = Vec::with_capacity(n + 1);
            pts.push(a);
            sign_changes(&dc, a, b, &mut pts);
            pts.push(b);
            let mut fl = horner(c, a);
            for w in pts.windows(2) {
                let (l, r) = (w[0], w[1]);
                let fr = horner(c, r);
                if fl == 0.0 {
                    out.push(l);
                } else if fr != 0.0 && (fl < 0.0) != (fr < 0.0) && r > l {
                    out.push(newton_bisect(c, &dc, [l, r], [fl, fr]));
                }
                fl = fr;
            }
            if fl == 0.0 {
                out.push(b);
            }
        }
    }
}

#[inline]
fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// The root of `Σ c[k] r^k` in `[l, r]`, where it is monotone and changes
/// sign (values `fl`, `fr` at the ends); `dc` is its derivative. Starts from
/// the secant point of the bracket.
fn newton_bisect(c: &[f64], dc: &[f64], [mut l, mut r]: [f64; 2], [fl, fr]: [f64; 2]) -> f64 {
    let neg_left = fl < 0.0;
    let mut x = l - fl * ((r - l) / (fr - fl));
    if !(x > l && x < r) {
        x = 0.5 * (l + r);
    }
    for _ in 0..200 {
        let f = horner(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == neg_left {
            l = x;
        } else {
            r = x;
        }
        let step = f / horner(dc, x);
        if step.abs() <= 2.0 * f64::EPSILON * x.abs() {
            return x;
        }
        let mut next = x - step;
        if !(next > l && next < r) {
            next = 0.5 * (l + r);
            if next <= l || next >= r {
                return next;
            }
        }
        x = next;
    }
    x
}

/// A dense bivariate polynomial `Σ_{i+j ≤ deg} a[i (deg+1) + j] y1^i y2^j`.
#[derive(Debug, Clone)]
struct Biv {
    deg: usize,
    a: Vec<f64>,
}

impl Biv {
    fn zero(deg: usize) -> Self {
        Self {
            deg,
            a: vec![0.0; (deg + 1) * (deg + 1)],
        }
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.a[i * (self.deg + 1) + j]
    }

    #[inline]
    fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.a[i * (self.deg + 1) + j]
    }

    /// `p(x1, x2, t, 0, …)` for a polynomial over `(x1, x2, t, params…)`:
    /// time fixed to `t`, every other variable to 0 (as `RiskContour::contains`
    /// pads its points).
    fn at_time(p: &crate::poly::Poly, t: f64) -> Self {
        let keep = |e: &[u8]| e.iter().skip(crate::poly::T + 1).all(|&k| k == 0);
        let deg = p
            .terms()
            .filter(|(e, _)| keep(e))
            .map(|(e, _)| (e[0] + e[1]) as usize)
            .max()
            .unwrap_or(0);
        let mut out = Self::zero(deg);
        for (e, c) in p.terms().filter(|(e, _)| keep(e)) {
            let tk = e.get(crate::poly::T).map_or(1.0, |&k| t.powi(k as i32));
            *out.at_mut(e[0] as usize, e[1] as usize) += c * tk;
        }
        out
    }

    /// `p(c + y)` as a polynomial in `y`: a Taylor shift in each variable
    /// (Ruffini–Horner, per row then per column).
    fn shifted(&self, c: [f64; 2]) -> Self {
        let n = self.deg;
        let mut out = self.clone();
        // x2 → c2 + y2 for each power i of x1 (degree n − i in x2).
        for i in 0..=n {
            let m = n - i;
            for k in 0..m {
                for j in (k..m).rev() {
                    let v = out.at(i, j + 1);
                    *out.at_mut(i, j) += c[1] * v;
                }
            }
        }
        // x1 → c1 + y1 for each power j of y2 (degree n − j in x1).
        for j in 0..=n {
            let m = n - j;
            for k in 0..m {
                for i in (k..m).rev() {
                    let v = out.at(i + 1, j);
                    *out.at_mut(i, j) += c[0] * v;
                }
            }
        }
        out
    }

    fn scale(&self, s: f64) -> Self {
        Self {
            deg: self.deg,
            a: self.a.iter().map(|&v| v * s).collect(),
        }
    }

    fn mul(&self, o: &Self) -> Self {
        let mut out = Self::zero(self.deg + o.deg);
        for i in 0..=self.deg {
            for j in 0..=self.deg - i {
                let u = self.at(i, j);
                if u == 0.0 {
                    continue;
                }
                for k in 0..=o.deg {
                    for l in 0..=o.deg - k {
                        *out.at_mut(i + k, j + l) += u * o.at(k, l);
                    }
                }
            }
        }
        out
    }

    /// `self − s · o`.
    fn sub_scaled(&self, o: &Self, s: f64) -> Self {
        let mut out = Self::zero(self.deg.max(o.deg));
        for (p, w) in [(self, 1.0), (o, -s)] {
            for i in 0..=p.deg {
                for j in 0..=p.deg - i {
                    *out.at_mut(i, j) += w * p.at(i, j);
                }
            }
        }
        out
    }

    /// The restriction to the ray `y = r (cos a, sin a)`, given the powers
    /// `cs[i] = cos^i a` and `sn[j] = sin^j a`.
    fn along(&self, cs: &[f64], sn: &[f64]) -> UPoly {
        UPoly::new(
            (0..=self.deg)
                .map(|k| (0..=k).map(|i| self.at(i, k - i) * cs[i] * sn[k - i]).sum())
                .collect(),
        )
    }
}
