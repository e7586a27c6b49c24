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
/// Computed without cancellation: every parameter is written as its mean
/// plus a centred variable `ζ`, `Q = P − E[P]` is expanded in the `ζ`, and
/// `E[Q^j]` takes the `ζ`'s central moments (closed forms for the uniform
/// and the normal). The order `n` is the largest even order up to
/// `max_order` whose power `Q^n` keeps at most `max_terms` terms and whose
/// moments are finite.
pub fn central_moments_in_time(
    p: &Poly,
    dists: &[Distribution],
    max_order: usize,
    max_terms: usize,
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
    let table_to = |order: usize| -> Vec<Vec<f64>> {
        let mut table = vec![Vec::new(); nvars];
        for (i, d) in dists.iter().enumerate() {
            let v = FIRST_PARAM + i;
            if v < nvars {
                table[v] = d.central_moments(centred.degree_in(v).max(1) * order);
            }
        }
        table
    };
    let table = table_to(max_order.max(2));
    let q = centred.sub(&centred.expectation(&table));
    let mut out = vec![UPoly::new(vec![1.0]), UPoly::new(vec![0.0])];
    let mut power = q.clone();
    for _ in 2..=max_order {
        power = power.mul(&q);
        if power.n_terms() > max_terms {
            break;
        }
        let mu = power.expectation(&table);
        if mu.uses(X1) || mu.uses(X2) {
            return None;
        }
        let mut c = vec![0.0; mu.degree_in(T) + 1];
        for (e, k) in mu.terms() {
            c[e[T] as usize] += k;
        }
        if !c.iter().all(|x| x.is_finite()) {
            break;
        }
        out.push(UPoly::new(c));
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
    /// The moments of `p`; the central ones up to `max_order` when `central`.
    pub fn of(p: &Poly, dists: &[Distribution], central: bool, max_order: usize) -> Self {
        Self {
            polys: MomentPolys::of(p, dists),
            central: central
                .then(|| central_moments_in_time(p, dists, max_order, MAX_CENTRAL_TERMS))
                .flatten(),
        }
    }
}
