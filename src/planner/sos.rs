//! Univariate sum-of-squares certificates of non-negativity on `[0, 1]`
//! (Markov–Lukács): a polynomial `p` of degree `n` is non-negative on
//! `[0, 1]` iff
//! - `n = 2d`:     `p = z_dᵀ Q0 z_d + τ(1−τ) z_{d−1}ᵀ Q1 z_{d−1}`,
//! - `n = 2d + 1`: `p = τ z_dᵀ Q0 z_d + (1−τ) z_dᵀ Q1 z_d`,
//!
//! with `z_k` a basis of the polynomials of degree `≤ k` and Gram matrices
//! `Q0, Q1 ⪰ 0`. Each piece of a trajectory is mapped to local time
//! `τ ∈ [0, 1]`, so this is the time-varying SOS constraint of seed
//! eq. (11b)/(12b) on that piece.
//!
//! The seed writes `z_k = (1, τ, …, τ^k)`. The certificates here use the
//! shifted Chebyshev polynomials `z_k = (T_0, …, T_k)(2τ − 1)` instead
//! ([`Basis::Chebyshev`], `crate::poly::chebyshev`): the same cone of
//! polynomials, but Gram matrices that stay well conditioned at the degrees
//! of higher-order moment bounds and of Cantelli's bound on a high-degree
//! obstacle, where the monomial (Hilbert-like) ones make the conic solver
//! fail. The coefficient rows are matched in the same basis.

use nalgebra::DMatrix;

use super::conic::{Conic, Row};
use crate::poly::{chebyshev, UPoly};

/// The polynomial basis of a certificate's vectors `z_k` and coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// `τ^k` (the seed's; certificates saved before the Chebyshev basis).
    #[default]
    Monomial,
    /// `T_k(2τ − 1)`: what every new certificate uses.
    Chebyshev,
}

/// The basis [`add_interval_sos`] writes certificates in.
pub const BASIS: Basis = Basis::Chebyshev;

impl Basis {
    /// The coefficients in this basis of the polynomial `Σ_k c_k τ^k`.
    pub fn from_monomial(&self, c: &[f64]) -> Vec<f64> {
        match self {
            Basis::Monomial => c.to_vec(),
            Basis::Chebyshev => chebyshev::from_monomial(c),
        }
    }

    /// The `k`-th basis polynomial, as coefficients.
    fn unit(k: usize) -> Vec<f64> {
        let mut e = vec![0.0; k + 1];
        e[k] = 1.0;
        e
    }
}

/// The factor that normalises a constraint polynomial `p` (in monomials):
/// the reciprocal of its largest coefficient in [`BASIS`] (1 when `p` is 0).
/// In the Chebyshev basis that is within a factor `2(n + 1)` of `p`'s largest
/// value on `[0, 1]`, so a margin relative to it is a margin relative to the
/// polynomial itself; its largest monomial coefficient can be larger by
/// orders of magnitude (`T_n(2τ − 1)`'s is about `2^{2n−1}`).
pub fn normalisation(p: &UPoly) -> f64 {
    let m = BASIS
        .from_monomial(&p.c)
        .iter()
        .fold(0.0f64, |a, c| a.max(c.abs()));
    if m > 0.0 && m.is_finite() {
        1.0 / m
    } else {
        1.0
    }
}

/// The multiplier of one Gram block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Weight {
    One,
    /// `τ(1 − τ)`
    TauOneMinusTau,
    /// `τ`
    Tau,
    /// `1 − τ`
    OneMinusTau,
}

impl Weight {
    /// The weight's coefficients in monomials.
    pub fn monomial(&self) -> Vec<f64> {
        match self {
            Weight::One => vec![1.0],
            Weight::TauOneMinusTau => vec![0.0, 1.0, -1.0],
            Weight::Tau => vec![0.0, 1.0],
            Weight::OneMinusTau => vec![1.0, -1.0],
        }
    }

    /// `max_{τ∈[0,1]} weight(τ)`.
    pub fn max_on_unit(&self) -> f64 {
        match self {
            Weight::TauOneMinusTau => 0.25,
            _ => 1.0,
        }
    }
}

/// The block structure for a polynomial of degree `n`.
pub fn blocks_for_degree(n: usize) -> Vec<(usize, Weight)> {
    if n % 2 == 0 {
        let d = n / 2;
        let mut b = vec![(d + 1, Weight::One)];
        if d >= 1 {
            b.push((d, Weight::TauOneMinusTau));
        }
        b
    } else {
        let d = (n - 1) / 2;
        vec![(d + 1, Weight::Tau), (d + 1, Weight::OneMinusTau)]
    }
}

/// Position of entry `(i, j)`, `i ≤ j`, in Clarabel's scaled upper triangle.
#[inline]
pub fn svec_index(i: usize, j: usize) -> usize {
    j * (j + 1) / 2 + i
}

/// The Gram variables of one certificate inside a conic program.
#[derive(Debug, Clone)]
pub struct SosVars {
    pub blocks: Vec<(usize, Weight, usize)>,
}

impl SosVars {
    /// The Gram matrices from a solution vector.
    pub fn grams(&self, x: &[f64]) -> Vec<DMatrix<f64>> {
        self.blocks
            .iter()
            .map(|&(n, _, first)| {
                let mut q = DMatrix::zeros(n, n);
                for j in 0..n {
                    for i in 0..=j {
                        let v = x[first + svec_index(i, j)];
                        let v = if i == j {
                            v
                        } else {
                            v / std::f64::consts::SQRT_2
                        };
                        q[(i, j)] = v;
                        q[(j, i)] = v;
                    }
                }
                q
            })
            .collect()
    }
}

/// The terms `(k, c)` of `weight(τ) · b_i(τ) · b_j(τ)` in `basis` (`b_i`,
/// `b_j` the basis polynomials of a Gram entry), through `f(k, c)`; a term
/// may come more than once (their sum is the coefficient).
fn gram_terms(basis: Basis, weight: Weight, i: usize, j: usize, mut f: impl FnMut(usize, f64)) {
    match basis {
        Basis::Monomial => {
            for (k, w) in weight.monomial().into_iter().enumerate() {
                if w != 0.0 {
                    f(i + j + k, w);
                }
            }
        }
        Basis::Chebyshev => {
            // T_i T_j = (T_{i+j} + T_{|i−j|}) / 2, then × the weight's T_k terms alike.
            let w: &[(usize, f64)] = match weight {
                Weight::One => &[(0, 1.0)],
                Weight::TauOneMinusTau => &[(0, 0.125), (2, -0.125)],
                Weight::Tau => &[(0, 0.5), (1, 0.5)],
                Weight::OneMinusTau => &[(0, 0.5), (1, -0.5)],
            };
            for m in [i + j, i.abs_diff(j)] {
                for &(k, c) in w {
                    f(k + m, 0.25 * c);
                    f(k.abs_diff(m), 0.25 * c);
                }
            }
        }
    }
}

/// Adds the constraint "`target` is SOS on [0,1] in Markov–Lukács form",
/// where `target[k]` is the affine expression (`Σ a x + rhs`) of the
/// coefficient of `τ^k` and `degree = target.len() − 1`. The Gram matrices
/// and the matched coefficients are in [`BASIS`].
pub fn add_interval_sos(conic: &mut Conic, target: &[Row]) -> SosVars {
    let n = target.len() - 1;
    let mut blocks = Vec::new();
    // The target's coefficients in the basis: row j = Σ_k m_jk target_k.
    let columns: Vec<Vec<f64>> = (0..=n)
        .map(|k| BASIS.from_monomial(&Basis::unit(k)))
        .collect();
    // Coefficient rows: Σ gram contributions − Σ a x = rhs.
    let mut rows: Vec<Row> = (0..=n)
        .map(|j| {
            let mut terms: Vec<(usize, f64)> = Vec::new();
            let mut rhs = 0.0;
            for (k, r) in target.iter().enumerate() {
                let m = columns[k].get(j).copied().unwrap_or(0.0);
                if m == 0.0 {
                    continue;
                }
                rhs += m * r.rhs;
                for &(var, a) in &r.terms {
                    match terms.iter_mut().find(|(v, _)| *v == var) {
                        Some(t) => t.1 -= m * a,
                        None => terms.push((var, -m * a)),
                    }
                }
            }
            Row::new(terms, rhs)
        })
        .collect();
    for (size, weight) in blocks_for_degree(n) {
        let first = conic.add_vars(size * (size + 1) / 2);
        for j in 0..size {
            for i in 0..=j {
                let var = first + svec_index(i, j);
                // Q_ij and Q_ji, one variable: × 2 / √2 off the diagonal.
                let f = if i == j {
                    1.0
                } else {
                    std::f64::consts::SQRT_2
                };
                gram_terms(BASIS, weight, i, j, |k, c| match rows[k].terms.last_mut() {
                    Some(t) if t.0 == var => t.1 += f * c,
                    _ => rows[k].terms.push((var, f * c)),
                });
            }
        }
        conic.psd(size, (first..first + size * (size + 1) / 2).collect());
        blocks.push((size, weight, first));
    }
    for r in rows {
        // Σ f·gram − Σ a x = constant part of the target.
        conic.eq(Row::new(r.terms, r.rhs));
    }
    SosVars { blocks }
}

/// `Σ_b weight_b(τ) · z_bᵀ Q_b z_b`, as coefficients in `basis` (of length
/// `degree + 1`, the degree the blocks are for).
pub fn reconstruct(basis: Basis, blocks: &[(usize, Weight)], grams: &[DMatrix<f64>]) -> Vec<f64> {
    let degree = blocks
        .iter()
        .map(|(size, w)| 2 * (size - 1) + w.monomial().len() - 1)
        .max()
        .unwrap_or(0);
    let mut out = vec![0.0; degree + 1];
    for ((size, weight), q) in blocks.iter().zip(grams) {
        for i in 0..*size {
            for j in 0..*size {
                gram_terms(basis, *weight, i, j, |k, c| out[k] += q[(i, j)] * c);
            }
        }
    }
    out
}
