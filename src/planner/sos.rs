//! Univariate sum-of-squares certificates of non-negativity on `[0, 1]`
//! (Markov–Lukács): a polynomial `p` of degree `n` is non-negative on
//! `[0, 1]` iff
//! - `n = 2d`:     `p = z_dᵀ Q0 z_d + τ(1−τ) z_{d−1}ᵀ Q1 z_{d−1}`,
//! - `n = 2d + 1`: `p = τ z_dᵀ Q0 z_d + (1−τ) z_dᵀ Q1 z_d`,
//!
//! with `z_k = (1, τ, …, τ^k)` and Gram matrices `Q0, Q1 ⪰ 0`. Each piece of
//! a trajectory is mapped to local time `τ ∈ [0, 1]`, so this is the
//! time-varying SOS constraint of seed eq. (11b)/(12b) on that piece.

use nalgebra::DMatrix;

use super::conic::{Conic, Row};
use crate::poly::UPoly;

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
    pub fn poly(&self) -> UPoly {
        match self {
            Weight::One => UPoly::new(vec![1.0]),
            Weight::TauOneMinusTau => UPoly::new(vec![0.0, 1.0, -1.0]),
            Weight::Tau => UPoly::new(vec![0.0, 1.0]),
            Weight::OneMinusTau => UPoly::new(vec![1.0, -1.0]),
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

/// Adds the constraint "`target` is SOS on [0,1] in Markov–Lukács form",
/// where `target[k]` is the affine expression (`Σ a x + rhs`) of the
/// coefficient of `τ^k` and `degree = target.len() − 1`.
pub fn add_interval_sos(conic: &mut Conic, target: &[Row]) -> SosVars {
    let n = target.len() - 1;
    let mut blocks = Vec::new();
    // Coefficient rows: Σ gram contributions − Σ a x = rhs.
    let mut rows: Vec<Row> = target
        .iter()
        .map(|r| Row::new(r.terms.iter().map(|&(j, a)| (j, -a)).collect(), r.rhs))
        .collect();
    for (size, weight) in blocks_for_degree(n) {
        let first = conic.add_vars(size * (size + 1) / 2);
        let w = weight.poly();
        for j in 0..size {
            for i in 0..=j {
                let var = first + svec_index(i, j);
                let f = if i == j {
                    1.0
                } else {
                    std::f64::consts::SQRT_2
                };
                for (k, &wk) in w.c.iter().enumerate() {
                    if wk != 0.0 {
                        rows[i + j + k].terms.push((var, f * wk));
                    }
                }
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

/// `Σ_b weight_b(τ) · z_bᵀ Q_b z_b` as a polynomial.
pub fn reconstruct(blocks: &[(usize, Weight)], grams: &[DMatrix<f64>]) -> UPoly {
    let mut out = UPoly::new(vec![0.0]);
    for ((size, weight), q) in blocks.iter().zip(grams) {
        let mut c = vec![0.0; 2 * size - 1];
        for i in 0..*size {
            for j in 0..*size {
                c[i + j] += q[(i, j)];
            }
        }
        out = out.add(&UPoly::new(c).mul(&weight.poly()));
    }
    out
}
