//! Certificates that a trajectory satisfies every contour constraint on
//! every piece for all τ ∈ [0, 1], and their verification independent of the
//! SDP solver.
//!
//! For each (piece, constraint) with normalised polynomial `p` the
//! certificate holds `γ` and Gram matrices `Q_b` with
//! `p = γ + Σ_b w_b(τ) z_bᵀ Q_b z_b + r(τ)`. Verification recomputes `p`
//! from the trajectory and the scenario, recomputes the residual `r` from the
//! stored Gram matrices, and checks two things:
//! 1. **rigorous SOS bound**: on [0,1], `z_bᵀ Q_b z_b ≥ λ_min(Q_b) ‖z_b‖²`,
//!    `‖z_b‖² ≤ size_b`, `0 ≤ w_b ≤ max w_b` and `|r| ≤ Σ|r_k|`, so
//!    `p ≥ γ + Σ_b min(0, λ_min) size_b max w_b − Σ|r_k| − rounding =: margin`;
//!    it passes when `margin ≥ 0`;
//! 2. **exact minimum**: the minimum of `p` on [0,1] over the end points and
//!    the real roots of `p'` (no sampling) is ≥ 0.
//!
//! Certified means both pass for every entry.

use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

use super::plan::{nullable_f64, nullable_f64s};

use super::conic::{Conic, Row};
use super::constraint::{ConstraintKind, PathConstraint};
use super::sos::{add_interval_sos, blocks_for_degree, reconstruct, Weight};
use crate::poly::UPoly;
use crate::trajectory::Trajectory;

/// The certificate of one (piece, constraint).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CertEntry {
    pub piece: usize,
    pub obstacle: usize,
    pub constraint: ConstraintKind,
    /// Normalisation: the certified polynomial is `scale · g(x(τ), t(τ))`.
    pub scale: f64,
    pub gamma: f64,
    pub blocks: Vec<(usize, Weight)>,
    /// Gram matrices, row-major.
    pub grams: Vec<Vec<f64>>,
    // Filled by verification:
    #[serde(deserialize_with = "nullable_f64")]
    pub residual_l1: f64,
    #[serde(deserialize_with = "nullable_f64s")]
    pub min_eigenvalues: Vec<f64>,
    #[serde(deserialize_with = "nullable_f64")]
    pub margin: f64,
    #[serde(deserialize_with = "nullable_f64")]
    pub exact_min: f64,
    #[serde(deserialize_with = "nullable_f64")]
    pub exact_argmin: f64,
    pub sos_ok: bool,
    pub exact_ok: bool,
}

/// All entries of a trajectory's certificate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Certificate {
    pub entries: Vec<CertEntry>,
}

/// Summary of a verification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    pub entries: usize,
    pub sos_passed: usize,
    pub exact_passed: usize,
    /// Smallest rigorous margin over the entries.
    #[serde(deserialize_with = "nullable_f64")]
    pub min_margin: f64,
    /// Smallest exact minimum over the entries.
    #[serde(deserialize_with = "nullable_f64")]
    pub min_exact: f64,
}

impl Verification {
    pub fn certified(&self) -> bool {
        self.sos_passed == self.entries && self.exact_passed == self.entries
    }
}

fn normalised(g: &PathConstraint, traj: &Trajectory, i: usize) -> (UPoly, f64) {
    let p = traj.compose_piece(&g.g, i);
    let m = p.c.iter().fold(0.0f64, |a, c| a.max(c.abs()));
    let scale = if m > 0.0 && m.is_finite() {
        1.0 / m
    } else {
        1.0
    };
    (
        UPoly {
            c: p.c.iter().map(|c| c * scale).collect(),
        },
        scale,
    )
}

/// Builds the certificate of `traj` for `constraints` with one SDP holding
/// every entry's Gram matrices (entries are independent). Entries whose exact
/// minimum is not positive get no Gram matrices and fail verification.
pub fn certify(constraints: &[PathConstraint], traj: &Trajectory) -> Result<Certificate, String> {
    let mut conic = Conic::new();
    let mut pending = Vec::new();
    let mut entries = Vec::new();
    for i in 0..traj.pieces() {
        for c in constraints {
            let (p, scale) = normalised(c, traj, i);
            let (min, _) = UPoly::new(p.c.clone()).min_on(0.0, 1.0);
            let blocks = blocks_for_degree(p.c.len() - 1);
            let gamma = if min > 0.0 { 0.5 * min } else { 0.0 };
            if min > 0.0 {
                // p − γ = SOS form; target rows are constants.
                let rows: Vec<Row> =
                    p.c.iter()
                        .enumerate()
                        .map(|(k, &ck)| Row::new(vec![], if k == 0 { ck - gamma } else { ck }))
                        .collect();
                let vars = add_interval_sos(&mut conic, &rows);
                pending.push((entries.len(), vars));
            }
            entries.push(CertEntry {
                piece: i,
                obstacle: c.obstacle,
                constraint: c.kind,
                scale,
                gamma,
                blocks: blocks.clone(),
                grams: blocks.iter().map(|(n, _)| vec![0.0; n * n]).collect(),
                residual_l1: f64::INFINITY,
                min_eigenvalues: vec![],
                margin: f64::NEG_INFINITY,
                exact_min: min,
                exact_argmin: 0.0,
                sos_ok: false,
                exact_ok: false,
            });
        }
    }
    if !pending.is_empty() {
        let sol = conic.solve(200)?;
        if !sol.ok() {
            return Err(format!("certificate SDP: {:?}", sol.status));
        }
        for (e, vars) in pending {
            entries[e].grams = vars
                .grams(&sol.x)
                .iter()
                .map(|q| q.transpose().as_slice().to_vec())
                .collect();
        }
    }
    let mut cert = Certificate { entries };
    verify(&mut cert, constraints, traj);
    Ok(cert)
}

/// What is wrong with the set of entries of `cert` for a trajectory of
/// `pieces` pieces and `constraints`: one entry is required per (piece,
/// constraint); entries for other pieces or constraints, and repeated
/// entries, are extra. Empty when the set is exactly the required one.
pub fn entry_problems(
    cert: &Certificate,
    pieces: usize,
    constraints: &[PathConstraint],
) -> Vec<String> {
    let mut problems = Vec::new();
    let (seen, extra) = entry_slots(cert, pieces, constraints);
    for (e, slot) in cert.entries.iter().zip(&extra) {
        if let Some(why) = slot {
            problems.push(format!(
                "certificate entry (piece {}, obstacle {}, {}) is {why}",
                e.piece,
                e.obstacle,
                e.constraint.as_str()
            ));
        }
    }
    let missing = seen.iter().filter(|s| !**s).count();
    if missing > 0 {
        let first = seen.iter().position(|s| !s).unwrap_or(0);
        let c = &constraints[first % constraints.len()];
        problems.push(format!(
            "certificate lacks {missing} of its {} entries (first: piece {}, obstacle {}, {})",
            seen.len(),
            first / constraints.len(),
            c.obstacle,
            c.kind.as_str()
        ));
    }
    problems
}

/// Which required (piece, constraint) slots the entries fill (piece-major),
/// and for each entry why it fills none (`None` when it fills one).
fn entry_slots(
    cert: &Certificate,
    pieces: usize,
    constraints: &[PathConstraint],
) -> (Vec<bool>, Vec<Option<&'static str>>) {
    let mut seen = vec![false; pieces * constraints.len()];
    let extra = cert
        .entries
        .iter()
        .map(|e| {
            let m = constraints
                .iter()
                .position(|c| c.obstacle == e.obstacle && c.kind == e.constraint);
            match m {
                None => Some("for no constraint of the scenario"),
                Some(_) if e.piece >= pieces => Some("for no piece of the trajectory"),
                Some(m) => {
                    let slot = &mut seen[e.piece * constraints.len() + m];
                    if *slot {
                        Some("a duplicate")
                    } else {
                        *slot = true;
                        None
                    }
                }
            }
        })
        .collect();
    (seen, extra)
}

/// Whether a stored Gram matrix is a finite symmetric `n × n` matrix
/// (row-major); the bound below is only sound for those.
fn gram_ok(g: &[f64], n: usize) -> bool {
    g.len() == n * n
        && g.iter().all(|x| x.is_finite())
        && (0..n).all(|i| {
            (0..i).all(|j| {
                let (a, b) = (g[i * n + j], g[j * n + i]);
                (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
            })
        })
}

/// Verifies a certificate against the trajectory and the constraints,
/// independently of how it was produced; fills the per-entry results.
/// An entry that is extra (see [`entry_problems`]) fails, and every
/// required entry that is missing counts as failed.
pub fn verify(
    cert: &mut Certificate,
    constraints: &[PathConstraint],
    traj: &Trajectory,
) -> Verification {
    let expected = traj.pieces() * constraints.len();
    let (_, extra) = entry_slots(cert, traj.pieces(), constraints);
    let mut v = Verification {
        entries: expected + extra.iter().filter(|x| x.is_some()).count(),
        sos_passed: 0,
        exact_passed: 0,
        min_margin: f64::INFINITY,
        min_exact: f64::INFINITY,
    };
    for (e, extra) in cert.entries.iter_mut().zip(extra) {
        e.sos_ok = false;
        e.exact_ok = false;
        let c = constraints
            .iter()
            .find(|c| c.obstacle == e.obstacle && c.kind == e.constraint);
        let (Some(c), None) = (c, extra) else {
            continue;
        };
        let raw = traj.compose_piece(&c.g, e.piece);
        let p = UPoly {
            c: raw.c.iter().map(|x| x * e.scale).collect(),
        };
        // Exact minimum.
        let (min, arg) = UPoly::new(p.c.clone()).min_on(0.0, 1.0);
        e.exact_min = min;
        e.exact_argmin = arg;
        let scale_ok = e.scale > 0.0 && e.scale.is_finite();
        e.exact_ok = min >= 0.0 && scale_ok;
        // Rigorous SOS bound.
        let blocks_ok = e.blocks == blocks_for_degree(p.c.len() - 1)
            && e.gamma.is_finite()
            && e.grams.len() == e.blocks.len()
            && e.grams
                .iter()
                .zip(&e.blocks)
                .all(|(g, (n, _))| gram_ok(g, *n));
        if !blocks_ok {
            e.residual_l1 = f64::INFINITY;
            e.min_eigenvalues = vec![];
            e.margin = f64::NEG_INFINITY;
        } else {
            let grams: Vec<DMatrix<f64>> = e
                .grams
                .iter()
                .zip(&e.blocks)
                .map(|(g, (n, _))| {
                    let q = DMatrix::from_row_slice(*n, *n, g);
                    (&q + q.transpose()) * 0.5
                })
                .collect();
            let sos = reconstruct(&e.blocks, &grams).add(&UPoly::new(vec![e.gamma]));
            let r = p.sub(&sos);
            e.residual_l1 = r.abs_sum();
            e.min_eigenvalues = grams
                .iter()
                .map(|q| SymmetricEigen::new(q.clone()).eigenvalues.min())
                .collect();
            let eig_term: f64 = e
                .min_eigenvalues
                .iter()
                .zip(&e.blocks)
                .map(|(l, (n, w))| l.min(0.0) * *n as f64 * w.max_on_unit())
                .sum();
            let rounding =
                1e-13 * (1.0 + p.abs_sum() + grams.iter().map(|q| q.abs().sum()).sum::<f64>());
            e.margin = e.gamma + eig_term - e.residual_l1 - rounding;
            e.sos_ok = e.margin >= 0.0 && e.margin.is_finite() && scale_ok;
        }
        v.sos_passed += e.sos_ok as usize;
        v.exact_passed += e.exact_ok as usize;
        v.min_margin = v.min_margin.min(e.margin);
        v.min_exact = v.min_exact.min(e.exact_min);
    }
    v
}
