//! Boundary points of the inner Δ-contour at one time (seed eq. (8) static,
//! eq. (10) dynamic), exactly, along rays from the expected centre.
//!
//! At a fixed `t` both constraints are bivariate polynomials in `(x1, x2)`;
//! shifted to the expected centre `c` and restricted to the ray
//! `c + r (cos a, sin a)` each becomes a univariate polynomial in `r` whose
//! coefficient of `r^k` is `Σ_{i+j=k} b_ij cos^i a sin^j a` (the `b_ij` of the
//! shifted polynomial, computed once for all rays). The first contained radius
//! is then read off the real roots of the two univariate polynomials.

use super::{FactorBound, FactorContour};
use crate::poly::UPoly;

/// Relative step towards the contained side of a computed boundary radius:
/// far below the 1e-6 resolution of the former bisection, well above the
/// rounding of the multivariate evaluation in `RiskContour::contains` (about
/// 5e-9 of the radius on the highway scenario at t = 4 s), so a returned
/// point tests as contained.
const INSIDE_MARGIN: f64 = 1e-7;

/// Points on the boundary of an obstacle's inner Δ-contour at time `t`: for
/// each of its polynomials `{−E[P] ≥ 0, E[P]² − (1−Δ) E[P²] ≥ 0}` (Cantelli,
/// seed eq. (8) / (10)) or `{−E[P] ≥ r(t)}` (moments), and a point is in the
/// obstacle's contour when it is in one polynomial's. One point per ray
/// from `centre` (`rays` equally spaced directions, the first
/// along +x1): along each ray the first radius `r ≥ 0` where the point is in
/// the contour (risk ≤ Δ), also where the contained part of the ray is not
/// one interval, from the real roots of the two constraints restricted to the
/// ray, reported `INSIDE_MARGIN` (relative) on the contained side. Uncertain parameters that survive in the moments are taken as 0, as in
/// `RiskContour::contains`. A ray that never reaches the contour gives no
/// point. For drawing and logging; the planner never uses it.
pub fn boundary_points(
    factors: &[FactorContour],
    centre: [f64; 2],
    t: f64,
    rays: usize,
) -> Vec<[f64; 2]> {
    let c = centre;
    // Per polynomial, the constraints of its contour at time t, shifted to c.
    let cons: Vec<(Biv, Biv)> = factors
        .iter()
        .map(|f| {
            let mean = Biv::at_time(&f.moments.mean, t).shifted(c);
            match &f.bound {
                FactorBound::Cantelli => {
                    let second = Biv::at_time(&f.moments.second, t).shifted(c);
                    let g2 = mean.mul(&mean).sub_scaled(&second, 1.0 - f.delta);
                    (mean.scale(-1.0), g2)
                }
                FactorBound::Moments(b) => {
                    let r = b.radius(t, t);
                    (mean.scale(-1.0).plus_constant(-r), Biv::constant(1.0))
                }
            }
        })
        .collect();
    let deg = cons
        .iter()
        .map(|(a, b)| a.deg.max(b.deg))
        .max()
        .unwrap_or(0);
    let (mut cs, mut sn) = (vec![1.0; deg + 1], vec![1.0; deg + 1]);
    (0..rays)
        .filter_map(|k| {
            let a = std::f64::consts::TAU * k as f64 / rays as f64;
            let d = [a.cos(), a.sin()];
            for i in 1..=deg {
                cs[i] = cs[i - 1] * d[0];
                sn[i] = sn[i - 1] * d[1];
            }
            let r = cons
                .iter()
                .filter_map(|(g1, g2)| first_contained(&g1.along(&cs, &sn), &g2.along(&cs, &sn)))
                .min_by(f64::total_cmp)?;
            Some([c[0] + r * d[0], c[1] + r * d[1]])
        })
        .collect()
}

/// The smallest `r ≥ 0` with `g1(r) ≥ 0` and `g2(r) ≥ 0`, if any. The
/// candidates are 0 and the real roots of both polynomials in `[0, R]`
/// ([`UPoly::roots_into`], `R` = [`UPoly::root_bound`] on all root moduli);
/// between two consecutive candidates neither changes sign, so an interval is
/// contained exactly when its midpoint is (decided away from the roots, where
/// rounding cannot flip a sign), and past the last root when both leading
/// coefficients are non-negative. Touches (even-multiplicity roots) among the
/// candidates only split an interval in two with the same answer; a crossing
/// next to a critical point whose value is within rounding of zero is
/// reported at the critical point, from which `settle` steps to the
/// contained side.
fn first_contained(g1: &UPoly, g2: &UPoly) -> Option<f64> {
    let ok = |r: f64| g1.eval(r) >= 0.0 && g2.eval(r) >= 0.0;
    let mut pts = Vec::with_capacity(g1.c.len() + g2.c.len());
    pts.push(0.0);
    for g in [g1, g2] {
        let b = g.root_bound();
        if !b.is_finite() {
            // Degenerate: the root bound overflows, or NaN coefficients.
            return None;
        }
        if b > 0.0 {
            g.roots_into(0.0, b, &mut pts);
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

    fn constant(c: f64) -> Self {
        let mut out = Self::zero(0);
        out.a[0] = c;
        out
    }

    fn plus_constant(mut self, c: f64) -> Self {
        self.a[0] += c;
        self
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
