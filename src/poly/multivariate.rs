use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Exponents of one monomial, one entry per variable.
pub type Monomial = Vec<u8>;

/// `(variables, exponents)` of the power table [`Poly::eval`] keeps on the stack.
const POWERS: (usize, usize) = (8, 12);

/// A sparse multivariate polynomial `Σ p_α x^α` (seed §2) over `nvars`
/// indexed variables. Zero coefficients are never stored.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    nvars: usize,
    terms: BTreeMap<Monomial, f64>,
}

impl Poly {
    /// The zero polynomial.
    pub fn zero(nvars: usize) -> Self {
        Self {
            nvars,
            terms: BTreeMap::new(),
        }
    }

    /// A constant.
    pub fn constant(nvars: usize, c: f64) -> Self {
        let mut p = Self::zero(nvars);
        p.add_term(vec![0; nvars], c);
        p
    }

    /// The variable with index `var`.
    pub fn var(nvars: usize, var: usize) -> Self {
        let mut e = vec![0; nvars];
        e[var] = 1;
        let mut p = Self::zero(nvars);
        p.add_term(e, 1.0);
        p
    }

    pub fn nvars(&self) -> usize {
        self.nvars
    }

    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The terms, in graded-lexicographic order of their exponent vectors.
    pub fn terms(&self) -> impl Iterator<Item = (&Monomial, f64)> {
        self.terms.iter().map(|(m, c)| (m, *c))
    }

    pub fn n_terms(&self) -> usize {
        self.terms.len()
    }

    /// Adds `c · x^e`.
    pub fn add_term(&mut self, e: Monomial, c: f64) {
        debug_assert_eq!(e.len(), self.nvars);
        if c == 0.0 {
            return;
        }
        let entry = self.terms.entry(e);
        match entry {
            std::collections::btree_map::Entry::Vacant(v) => {
                v.insert(c);
            }
            std::collections::btree_map::Entry::Occupied(mut o) => {
                let s = *o.get() + c;
                if s == 0.0 {
                    o.remove();
                } else {
                    *o.get_mut() = s;
                }
            }
        }
    }

    /// Total degree (0 for the zero polynomial).
    pub fn degree(&self) -> usize {
        self.terms
            .keys()
            .map(|e| e.iter().map(|&k| k as usize).sum())
            .max()
            .unwrap_or(0)
    }

    /// Highest power of variable `var`.
    pub fn degree_in(&self, var: usize) -> usize {
        self.terms
            .keys()
            .map(|e| e[var] as usize)
            .max()
            .unwrap_or(0)
    }

    /// Whether variable `var` occurs.
    pub fn uses(&self, var: usize) -> bool {
        self.degree_in(var) > 0
    }

    pub fn scale(&self, k: f64) -> Self {
        let mut out = Self::zero(self.nvars);
        for (e, c) in &self.terms {
            out.add_term(e.clone(), c * k);
        }
        out
    }

    pub fn add(&self, other: &Self) -> Self {
        assert_eq!(
            self.nvars, other.nvars,
            "polynomials over different variables"
        );
        let mut out = self.clone();
        for (e, c) in &other.terms {
            out.add_term(e.clone(), *c);
        }
        out
    }

    pub fn sub(&self, other: &Self) -> Self {
        self.add(&other.scale(-1.0))
    }

    /// Adds `k · other` in place (no copy of `self`).
    pub fn add_scaled(&mut self, other: &Self, k: f64) {
        assert_eq!(
            self.nvars, other.nvars,
            "polynomials over different variables"
        );
        for (e, c) in &other.terms {
            self.add_term(e.clone(), c * k);
        }
    }

    pub fn mul(&self, other: &Self) -> Self {
        assert_eq!(
            self.nvars, other.nvars,
            "polynomials over different variables"
        );
        let mut out = Self::zero(self.nvars);
        for (ea, ca) in &self.terms {
            for (eb, cb) in &other.terms {
                let e: Monomial = ea.iter().zip(eb).map(|(a, b)| a + b).collect();
                out.add_term(e, ca * cb);
            }
        }
        out
    }

    pub fn pow(&self, k: u32) -> Self {
        let mut out = Self::constant(self.nvars, 1.0);
        let mut base = self.clone();
        let mut k = k;
        while k > 0 {
            if k & 1 == 1 {
                out = out.mul(&base);
            }
            k >>= 1;
            if k > 0 {
                base = base.mul(&base);
            }
        }
        out
    }

    /// Evaluates at `x` (one value per variable).
    pub fn eval(&self, x: &[f64]) -> f64 {
        debug_assert_eq!(x.len(), self.nvars);
        // x_v^k, each computed once (by `powi`, so the value is the same as
        // computing it per term) the first time a term needs it; past the
        // table's size, per term.
        let mut table = [[0.0f64; POWERS.1]; POWERS.0];
        let mut known = [0u8; POWERS.0];
        let mut power = |v: usize, k: u8| -> f64 {
            if v >= POWERS.0 || (k as usize) >= POWERS.1 {
                return x[v].powi(k as i32);
            }
            while known[v] < k {
                known[v] += 1;
                table[v][known[v] as usize] = x[v].powi(known[v] as i32);
            }
            table[v][k as usize]
        };
        self.terms
            .iter()
            .map(|(e, c)| {
                e.iter().enumerate().fold(
                    *c,
                    |acc, (v, &k)| if k == 0 { acc } else { acc * power(v, k) },
                )
            })
            .sum()
    }

    /// Substitutes every variable `i` by `subs[i]` (polynomials over a new
    /// set of variables), returning a polynomial over that new set.
    pub fn compose(&self, subs: &[Poly]) -> Poly {
        assert_eq!(subs.len(), self.nvars);
        let new_n = subs.first().map(|p| p.nvars).unwrap_or(0);
        // Cache powers of each substitute.
        let mut powers: Vec<Vec<Poly>> = subs
            .iter()
            .map(|p| vec![Poly::constant(new_n, 1.0), p.clone()])
            .collect();
        let mut out = Poly::zero(new_n);
        for (e, c) in &self.terms {
            let mut term = Poly::constant(new_n, *c);
            for (i, &k) in e.iter().enumerate() {
                if k == 0 {
                    continue;
                }
                while powers[i].len() <= k as usize {
                    let next = powers[i].last().unwrap().mul(&subs[i]);
                    powers[i].push(next);
                }
                term = term.mul(&powers[i][k as usize]);
            }
            for (e, c) in term.terms {
                out.add_term(e, c); // in place: what `out.add(&term)` gives, without a copy of `out`
            }
        }
        out
    }

    /// Replaces variable `var` by the constant `value`.
    pub fn fix(&self, var: usize, value: f64) -> Poly {
        let mut out = Poly::zero(self.nvars);
        for (e, c) in &self.terms {
            let mut e2 = e.clone();
            let k = e2[var];
            e2[var] = 0;
            out.add_term(e2, c * value.powi(k as i32));
        }
        out
    }

    /// Replaces the last `values.len()` variables by the constants `values`,
    /// giving a polynomial over the leading `nvars − values.len()` variables
    /// (e.g. an obstacle's `P(x, t, η)` at a sampled η, over `(x1, x2, t)`).
    pub fn fix_tail(&self, values: &[f64]) -> Poly {
        assert!(values.len() <= self.nvars, "more values than variables");
        let keep = self.nvars - values.len();
        let mut out = Poly::zero(keep);
        for (e, c) in &self.terms {
            let k = values.iter().zip(&e[keep..]).fold(*c, |acc, (&v, &k)| {
                if k == 0 {
                    acc
                } else {
                    acc * v.powi(k as i32)
                }
            });
            out.add_term(e[..keep].to_vec(), k);
        }
        out
    }

    /// Expectation over independent parameters (seed §4.1): every factor
    /// `η_v^k` of a monomial is replaced by the raw moment `moments[v][k]`.
    /// `moments[v]` is empty for variables that are not random (kept as they are).
    pub fn expectation(&self, moments: &[Vec<f64>]) -> Poly {
        assert_eq!(moments.len(), self.nvars);
        let mut out = Poly::zero(self.nvars);
        for (e, c) in &self.terms {
            let mut e2 = e.clone();
            let mut coef = *c;
            for (v, k) in e2.iter_mut().enumerate() {
                if *k > 0 && !moments[v].is_empty() {
                    let m = moments[v]
                        .get(*k as usize)
                        .copied()
                        .expect("moment order not precomputed");
                    coef *= m;
                    *k = 0;
                }
            }
            out.add_term(e2, coef);
        }
        out
    }

    /// Partial derivative with respect to `var`.
    pub fn derivative(&self, var: usize) -> Poly {
        let mut out = Poly::zero(self.nvars);
        for (e, c) in &self.terms {
            if e[var] > 0 {
                let mut e2 = e.clone();
                e2[var] -= 1;
                out.add_term(e2, c * e[var] as f64);
            }
        }
        out
    }

    /// The same monomials with every coefficient replaced by its magnitude.
    pub fn abs_coefficients(&self) -> Self {
        let mut out = self.clone();
        for c in out.terms.values_mut() {
            *c = c.abs();
        }
        out
    }

    /// Largest absolute coefficient (0 for the zero polynomial).
    pub fn max_abs_coef(&self) -> f64 {
        self.terms.values().fold(0.0, |m, c| m.max(c.abs()))
    }

    /// Whether every coefficient is finite (neither infinite nor NaN).
    pub fn is_finite(&self) -> bool {
        self.terms.values().all(|c| c.is_finite())
    }

    /// `(Σ |c|)²`, a bound on the magnitude of every coefficient of `self²`.
    pub fn square_coef_bound(&self) -> f64 {
        let sum: f64 = self.terms.values().map(|c| c.abs()).sum();
        sum * sum
    }

    /// Which variables occur, one flag per variable.
    pub fn vars_used(&self) -> Vec<bool> {
        let mut used = vec![false; self.nvars];
        for e in self.terms.keys() {
            for (u, &k) in used.iter_mut().zip(e) {
                *u |= k > 0;
            }
        }
        used
    }

    /// Total degree in the variables `vars` (0 for the zero polynomial).
    pub fn degree_in_vars(&self, vars: std::ops::Range<usize>) -> usize {
        self.terms
            .keys()
            .map(|e| e[vars.clone()].iter().map(|&k| k as usize).sum())
            .max()
            .unwrap_or(0)
    }

    /// Drops coefficients with `|c| <= tol`.
    pub fn prune(&self, tol: f64) -> Poly {
        let mut out = Poly::zero(self.nvars);
        for (e, c) in &self.terms {
            if c.abs() > tol {
                out.add_term(e.clone(), *c);
            }
        }
        out
    }

    /// Splits into coefficients of powers of `var`: `self = Σ_k out[k] · var^k`.
    pub fn coefficients_in(&self, var: usize) -> Vec<Poly> {
        let d = self.degree_in(var);
        let mut out = vec![Poly::zero(self.nvars); d + 1];
        for (e, c) in &self.terms {
            let mut e2 = e.clone();
            let k = e2[var] as usize;
            e2[var] = 0;
            out[k].add_term(e2, *c);
        }
        out
    }

    /// Human-readable form with the given variable names, highest degree first.
    pub fn display(&self, names: &[&str]) -> String {
        if self.terms.is_empty() {
            return "0".to_string();
        }
        let mut terms: Vec<(&Monomial, f64)> = self.terms.iter().map(|(e, c)| (e, *c)).collect();
        terms.sort_by(|a, b| {
            let da: u32 = a.0.iter().map(|&k| k as u32).sum();
            let db: u32 = b.0.iter().map(|&k| k as u32).sum();
            db.cmp(&da).then_with(|| b.0.cmp(a.0))
        });
        let mut s = String::new();
        for (i, (e, c)) in terms.iter().enumerate() {
            let is_const = e.iter().all(|&k| k == 0);
            let sign = if *c < 0.0 { "-" } else { "+" };
            if i == 0 {
                if *c < 0.0 {
                    s.push('-');
                }
            } else {
                let _ = write!(s, " {sign} ");
            }
            let a = c.abs();
            let mut factors: Vec<String> = Vec::new();
            for (v, &k) in e.iter().enumerate() {
                if k == 1 {
                    factors.push(names[v].to_string());
                } else if k > 1 {
                    factors.push(format!("{}^{}", names[v], k));
                }
            }
            if is_const || (a - 1.0).abs() > 1e-15 {
                let _ = write!(s, "{}", fmt_num(a));
                if !is_const {
                    s.push('*');
                }
            }
            s.push_str(&factors.join("*"));
        }
        s
    }
}

/// Formats a coefficient compactly (up to 6 significant digits).
fn fmt_num(a: f64) -> String {
    let s = format!("{a:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "0" && a != 0.0 {
        format!("{a:.3e}")
    } else {
        s.to_string()
    }
}
