use super::Obstacle;
use crate::poly::Poly;
use crate::uncertainty::Distribution;

/// The moment polynomials of one obstacle, in `(x1, x2, t)` (the parameter
/// variables no longer occur): `E[P]` and `E[P²]` (seed §4.1, the polynomials
/// below eq. (8)).
#[derive(Debug, Clone, PartialEq)]
pub struct MomentPolys {
    pub mean: Poly,
    pub second: Poly,
}

impl MomentPolys {
    /// Computes `E[P]` and `E[P²]` exactly from the raw moments of the
    /// independent parameters `dists` (parameter `i` is variable `3 + i`).
    pub fn of(obstacle: &Obstacle, dists: &[Distribution]) -> Self {
        let p = &obstacle.poly;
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
        let v = crate::poly::FIRST_PARAM + i;
        table[v] = d.raw_moments(poly.degree_in(v).max(1));
    }
    table
}
