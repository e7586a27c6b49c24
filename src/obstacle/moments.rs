use crate::poly::{Poly, UPoly, FIRST_PARAM, T, X1, X2};
use crate::uncertainty::Distribution;

/// The moment polynomials of one obstacle polynomial `P`, in `(x1, x2, t)`
/// (the parameter variables no longer occur): `E[P]` and `E[P²]` (seed
/// §4.1, the polynomials below eq. (8)).
#[derive(Debug, Clone, PartialEq)]
pub struct MomentPolys {
    pub mean: Poly,
    pub second: Poly,
}

impl MomentPolys {
    /// Computes `E[P]` and `E[P²]` exactly from the raw moments of the
    /// independent parameters `dists` (parameter `i` is variable `3 + i`).
    pub fn of(p: &Poly, dists: &[Distribution]) -> Self {
        let p2 = p.mul(p);
        let moments = moment_table(p2.nvars(), dists, &p2);
        Self {
            mean: p.expectation(&moments),
            second: p2.expectation(&moments),
        }
    }

    /// `Var[P] = E[P²] − E[P]²`.
    pub fn variance(&self) -> Poly {
        self.second.sub(&self.mean.mul(&self.mean))
    }
}

/// Raw moments of every parameter up to the order it has in `poly`
/// (empty rows for x1, x2, t).
pub fn moment_table(nvars: usize, dists: &[Distribution], poly: &Poly) -> Vec<Vec<f64>> {
    let mut table = vec![Vec::new(); nvars];
    for (i, d) in dists.iter().enumerate() {
        let v = FIRST_PARAM + i;
        table[v] = d.raw_moments(poly.degree_in(v).max(1));
    }
    table
}

/// The central moments `μ_j(t) = E[(P − E[P])^j]`, `j = 0, 1, …, n`, of an
/// obstacle polynomial as polynomials in the absolute time `t`, when they do
/// not depend on the position (true whenever the uncertain parameters enter
/// `P` only through terms free of x1, x2, as for a vehicle's half-planes or
/// the seed's Example A); `None` otherwise.
///
/// Computed without cancellation where possible: every parameter is written
/// as its mean plus a centred variable `ζ`, `Q = P − E[P]` is expanded in
/// the `ζ`, and `E[Q^j]` takes the `ζ`'s central moments. The order `n` is
/// the largest even order up to `max_order` whose power `Q^n` keeps at most
/// `max_terms` terms and whose moments are finite and accurate: the rounding
/// of the expansion, bounded by a few ulps of the same expansion with every
/// coefficient and moment taken by magnitude (plus the parameters' own
/// moment errors), must stay below [`CENTRAL_ACCURACY`] of the smallest
/// value of every even moment over `[t0, tf]`, so that the bound's
/// allowance for rounding (`crate::contour::MomentBound`, 10⁻⁹) covers it
/// ten times.
pub fn central_moments_in_time(
    p: &Poly,
    dists: &[Distribution],
    max_order: usize,
    max_terms: usize,
) -> Option<Vec<UPoly>> {
    central_moments_over(p, dists, max_order, max_terms, (0.0, 1.0))
}

/// Relative accuracy required of every even central moment (see
/// [`central_moments_in_time`]).
pub const CENTRAL_ACCURACY: f64 = 1e-10;

/// [`central_moments_in_time`] with the accuracy checked over `horizon`.
pub fn central_moments_over(
    p: &Poly,
    dists: &[Distribution],
    max_order: usize,
    max_terms: usize,
    horizon: (f64, f64),
) -> Option<Vec<UPoly>> {
    let nvars = p.nvars();
    let mut subs: Vec<Poly> = (0..nvars).map(|v| Poly::var(nvars, v)).collect();
    for (i, d) in dists.iter().enumerate() {
        let v = FIRST_PARAM + i;
        if v < nvars && p.uses(v) {
            subs[v] = Poly::constant(nvars, d.mean()).add(&Poly::var(nvars, v));
        }
    }
    let centred = p.compose(&subs);
    // The ζ's central moments, and by magnitude (odd ones bounded by
    // Cauchy–Schwarz, E|ζ|^k ≤ √(E ζ^{k−1} E ζ^{k+1})), with their errors.
    let (mut table, mut abs_table) = (vec![Vec::new(); nvars], vec![Vec::new(); nvars]);
    for (i, d) in dists.iter().enumerate() {
        let v = FIRST_PARAM + i;
        if v < nvars {
            let order = centred.degree_in(v).max(1) * max_order.max(2);
            let (m, e) = d.central_moments_with_error(order + 1);
            let mag: Vec<f64> = (0..=order)
                .map(|k| {
                    if k % 2 == 0 {
                        m[k].abs() + e[k]
                    } else {
                        ((m[k - 1].abs() + e[k - 1]) * (m[k + 1].abs() + e[k + 1])).sqrt() + e[k]
                    }
                })
                .collect();
            table[v] = m[..=order].to_vec();
            abs_table[v] = mag;
        }
    }
    let q = centred.sub(&centred.expectation(&table));
    let q_abs = q.abs_coefficients();
    let t_max = horizon.0.abs().max(horizon.1.abs());
    let in_time = |mu: &Poly| -> Option<UPoly> {
        if mu.uses(X1) || mu.uses(X2) {
            return None;
        }
        let mut c = vec![0.0; mu.degree_in(T) + 1];
        for (e, k) in mu.terms() {
            c[e[T] as usize] += k;
        }
        Some(UPoly::new(c))
    };
    let mut out = vec![UPoly::new(vec![1.0]), UPoly::new(vec![0.0])];
    let (mut power, mut power_abs) = (q.clone(), q_abs.clone());
    for j in 2..=max_order {
        power = power.mul(&q);
        power_abs = power_abs.mul(&q_abs);
        if power.n_terms() > max_terms {
            break;
        }
        let mu = in_time(&power.expectation(&table))?;
        if !mu.c.iter().all(|x| x.is_finite()) {
            break;
        }
        if j % 2 == 0 {
            // Nonnegative coefficients: the magnitude expansion is largest at |t| = t_max.
            let Some(mag) = in_time(&power_abs.expectation(&abs_table)) else {
                break;
            };
            let rounding = (8.0 * (power.n_terms() + j) as f64) * f64::EPSILON * mag.eval(t_max);
            let smallest = mu.min_on(horizon.0, horizon.1).0;
            if !(rounding <= CENTRAL_ACCURACY * smallest) {
                break;
            }
        }
        out.push(mu);
    }
    // The highest order kept is even.
    if out.len() % 2 == 0 {
        out.pop();
    }
    (out.len() > 2).then_some(out)
}

/// The moments of one obstacle polynomial: `E[P]`, `E[P²]`, and the
/// central moments in time when they do not depend on the position and the
/// obstacle's bound needs them.
#[derive(Debug, Clone, PartialEq)]
pub struct FactorMoments {
    pub polys: MomentPolys,
    pub central: Option<Vec<UPoly>>,
}

/// Largest number of terms of a power `(P − E[P])^j` expanded for the
/// moment bound (the same budget as `P²` at loading).
pub const MAX_CENTRAL_TERMS: usize = crate::poly::limits::MAX_TERMS;

impl FactorMoments {
    /// The moments of `p`; the central ones up to `max_order` when
    /// `central`, accurate over the time interval `horizon`.
    pub fn of(
        p: &Poly,
        dists: &[Distribution],
        central: bool,
        max_order: usize,
        horizon: (f64, f64),
    ) -> Self {
        Self {
            polys: MomentPolys::of(p, dists),
            central: central
                .then(|| central_moments_over(p, dists, max_order, MAX_CENTRAL_TERMS, horizon))
                .flatten(),
        }
    }
}
