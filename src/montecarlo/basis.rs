//! The parameter monomials `η^m` that occur in the compiled obstacles,
//! evaluated once per sample from a small table of powers.

use std::collections::BTreeMap;

/// A set of monomials in the parameters η, each stored as a flat list of
/// indices into a power table `[η_0^1 … η_0^{e_0}, η_1^1 …]`, so that one
/// sample costs one table fill and a few products, without allocation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MonomialBasis {
    n_params: usize,
    /// Highest power of each parameter that occurs.
    pow_max: Vec<usize>,
    /// Start of each parameter's powers in the table.
    pow_offset: Vec<usize>,
    n_pow: usize,
    /// Monomial `m` multiplies the table entries `factors[start[m]..start[m + 1]]`.
    start: Vec<usize>,
    factors: Vec<usize>,
}

/// Collects distinct monomials (exponent vectors over the parameters) and
/// numbers them in order of first insertion.
#[derive(Debug, Default)]
pub(crate) struct BasisBuilder {
    n_params: usize,
    index: BTreeMap<Vec<u8>, usize>,
    order: Vec<Vec<u8>>,
}

impl BasisBuilder {
    pub(crate) fn new(n_params: usize) -> Self {
        Self {
            n_params,
            ..Self::default()
        }
    }

    /// The index of the monomial with parameter exponents `exps` (one per
    /// parameter), adding it when new.
    pub(crate) fn intern(&mut self, exps: &[u8]) -> usize {
        debug_assert_eq!(exps.len(), self.n_params);
        if let Some(&i) = self.index.get(exps) {
            return i;
        }
        let i = self.order.len();
        self.index.insert(exps.to_vec(), i);
        self.order.push(exps.to_vec());
        i
    }

    pub(crate) fn build(self) -> MonomialBasis {
        let mut pow_max = vec![0usize; self.n_params];
        for m in &self.order {
            for (v, &e) in m.iter().enumerate() {
                pow_max[v] = pow_max[v].max(e as usize);
            }
        }
        let mut pow_offset = Vec::with_capacity(self.n_params);
        let mut n_pow = 0;
        for &p in &pow_max {
            pow_offset.push(n_pow);
            n_pow += p;
        }
        let mut start = vec![0];
        let mut factors = Vec::new();
        for m in &self.order {
            for (v, &e) in m.iter().enumerate() {
                if e > 0 {
                    factors.push(pow_offset[v] + e as usize - 1);
                }
            }
            start.push(factors.len());
        }
        MonomialBasis {
            n_params: self.n_params,
            pow_max,
            pow_offset,
            n_pow,
            start,
            factors,
        }
    }
}

impl MonomialBasis {
    /// Number of monomials.
    pub(crate) fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// Size of the power table [`Self::eval`] needs.
    pub(crate) fn n_powers(&self) -> usize {
        self.n_pow
    }

    /// Fills `out[m] = η^m` for every monomial, using `powers` (of length
    /// [`Self::n_powers`]) as scratch for `η_v^e`.
    #[inline]
    pub(crate) fn eval(&self, eta: &[f64], powers: &mut [f64], out: &mut [f64]) {
        for v in 0..self.n_params {
            let base = eta[v];
            let mut x = 1.0;
            let off = self.pow_offset[v];
            for slot in &mut powers[off..off + self.pow_max[v]] {
                x *= base;
                *slot = x;
            }
        }
        for (m, o) in out.iter_mut().enumerate().take(self.len()) {
            *o = self.factors[self.start[m]..self.start[m + 1]]
                .iter()
                .fold(1.0, |acc, &f| acc * powers[f]);
        }
    }
}
