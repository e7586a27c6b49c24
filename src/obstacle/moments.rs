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

    /// [`MomentPolys::of`], refused when a coefficient of `E[P]`, `E[P²]` or
    /// of `E[P]²` (which the risk contours take) is not finite: the raw
    /// moments of a parameter grow quickly with their order (up to 2 · 64 for
    /// `E[P²]`), and with a wide distribution they overflow.
    pub fn checked(obstacle: &Obstacle, dists: &[Distribution]) -> Result<Self, MomentError> {
        let m = Self::of(obstacle, dists);
        let order = obstacle.poly.degree().max(1);
        let bad = if !m.mean.is_finite() {
            Some(("E[P]", order))
        } else if !m.second.is_finite() {
            Some(("E[P^2]", 2 * order))
        } else if !m.mean.square_coef_bound().is_finite() {
            Some(("E[P]^2", order))
        } else {
            None
        };
        match bad {
            Some((moment, order)) => Err(MomentError { moment, order }),
            None => Ok(m),
        }
    }

    /// `Var[P] = E[P²] − E[P]²`.
    pub fn variance(&self) -> Poly {
        self.second.sub(&self.mean.mul(&self.mean))
    }
}

/// A moment polynomial with a coefficient that is not finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{moment} has a coefficient that is not finite: the parameters' raw moments \
     up to order {order} overflow; use a lower degree in the parameters or narrower distributions"
)]
pub struct MomentError {
    /// `"E[P]"`, `"E[P^2]"` or `"E[P]^2"`.
    pub moment: &'static str,
    /// The highest order of raw moment involved.
    pub order: usize,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::ObstacleSource;
    use crate::poly::parse_expr;

    fn obstacle(expr: &str) -> Obstacle {
        let names = ["x1", "x2", "t", "eta1"];
        Obstacle {
            name: "o".into(),
            poly: parse_expr(expr, 4, &|s| names.iter().position(|n| *n == s), &names).unwrap(),
            delta: 0.1,
            source: ObstacleSource::Expr(expr.into()),
        }
    }

    #[test]
    fn moments_that_overflow_are_refused() {
        // E[eta1^128] for Normal(0, 100) is 127!! · 100^128 ≈ 10^363: used to
        // come out as NaN (0 · inf in the moment recursion), silently.
        let wide = [Distribution::Normal {
            mean: 0.0,
            std: 100.0,
        }];
        let e = MomentPolys::checked(&obstacle("eta1^64 - x1^2 - x2^2"), &wide).unwrap_err();
        assert_eq!((e.moment, e.order), ("E[P^2]", 128));
        // E[eta1^80] for Normal(0, 10^4) ≈ 79!! · 10^320 overflows too.
        let wider = [Distribution::Normal {
            mean: 0.0,
            std: 1e4,
        }];
        let e = MomentPolys::checked(&obstacle("eta1^40 - x1^2"), &wider).unwrap_err();
        assert_eq!((e.moment, e.order), ("E[P^2]", 80));
        assert!(e
            .to_string()
            .contains("raw moments up to order 80 overflow"));
        // The same obstacles with a narrow parameter are fine.
        let narrow = [Distribution::Normal {
            mean: 0.0,
            std: 0.1,
        }];
        let m = MomentPolys::checked(&obstacle("eta1^64 - x1^2 - x2^2"), &narrow).unwrap();
        assert!(m.mean.is_finite() && m.second.is_finite());
    }
}
