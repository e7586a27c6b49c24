//! Certificates that a trajectory satisfies every contour constraint on
//! every piece for all τ ∈ [0, 1], and their verification independent of the
//! SDP solver.
//!
//! For each (piece, cell, constraint) with normalised polynomial `p` in the
//! cell's local time (a cell is a span `[τa, τb]` of the piece; the spans
//! of each (piece, obstacle) tile it, `crate::planner::cells`) the
//! certificate holds `γ` and Gram matrices `Q_b` with
//! `p = γ + Σ_b w_b(τ) z_bᵀ Q_b z_b + r(τ)`. Verification recomputes `p`
//! from the trajectory and the scenario, recomputes the residual `r` from the
//! stored Gram matrices, and checks two things:
//! 1. **rigorous SOS bound**: on [0,1], `z_bᵀ Q_b z_b ≥ λ_min(Q_b) ‖z_b‖²`,
//!    `‖z_b‖² ≤ size_b`, `0 ≤ w_b ≤ max w_b` and `|r| ≤ Σ|r_k|` (every basis
//!    polynomial, `τ^k` or `T_k(2τ − 1)`, is bounded by 1 there), so
//!    `p ≥ γ + Σ_b min(0, λ_min) size_b max w_b − Σ|r_k| − rounding =: margin`;
//!    it passes when `margin ≥ 0`;
//! 2. **exact minimum**: the minimum of `p` on [0,1] over the end points and
//!    the real roots of `p'` (no sampling) is ≥ 0.
//!
//! Certified means both pass for every entry.

use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

use super::plan::{nullable_f64, nullable_f64s};

use super::cells::Cells;
use super::conic::{Conic, Row};
use super::constraint::{ConstraintKind, ConstraintSet, PathConstraint};
use super::sos::{
    add_interval_sos, blocks_for_degree, normalisation, reconstruct, Basis, Weight, BASIS,
};
use crate::poly::UPoly;
use crate::trajectory::{Span, Trajectory};

/// The most cells of one (piece, obstacle) a certificate may hold.
pub const MAX_CELLS: usize = 64;

impl CertEntry {
    /// The part of its piece the entry certifies, for a set with `q`
    /// cells per piece.
    pub fn span_in(&self, q: usize) -> Span {
        self.span.unwrap_or_else(|| Span::equal_cell(self.cell, q))
    }
}

/// The certificate of one (piece, constraint).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CertEntry {
    pub piece: usize,
    pub obstacle: usize,
    /// Which of the obstacle's polynomials the entry certifies the ego clear of.
    #[serde(default)]
    pub factor: usize,
    /// The cell of the piece, counted from its start, for this obstacle.
    #[serde(default)]
    pub cell: usize,
    /// The cell's part of the piece ([`Span`]); the cells of each (piece,
    /// obstacle) must tile it. A certificate saved without spans has `q`
    /// equal cells per piece (`q` = the set's `cells`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub span: Option<Span>,
    pub constraint: ConstraintKind,
    /// The moment bound's radius `r` subtracted on this piece (0 otherwise).
    #[serde(default, deserialize_with = "nullable_f64")]
    pub offset: f64,
    /// Normalisation: the certified polynomial is `scale · g(x(τ), t(τ))`.
    pub scale: f64,
    pub gamma: f64,
    /// The basis of `z_b` and of the matched coefficients (a certificate
    /// saved without one is in monomials).
    #[serde(default)]
    pub basis: Basis,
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

/// The constraint polynomial `g − r` on part `span` of piece `i`,
/// normalised by its largest coefficient, and the scale.
fn normalised(g: &PathConstraint, traj: &Trajectory, i: usize, span: Span) -> (UPoly, f64, f64) {
    let mut p = traj.compose_span(&g.g, i, span);
    let (ta, tb) = traj.span_times(i, span);
    let offset = g.offset(ta, tb);
    p.c[0] -= offset;
    let scale = normalisation(&p);
    (
        UPoly {
            c: p.c.iter().map(|c| c * scale).collect(),
        },
        scale,
        offset,
    )
}

/// The polynomial of obstacle `j` the certificate uses on part `span` of
/// piece `i`: the one whose constraints' smallest exact minimum is largest.
fn chosen_factor(set: &ConstraintSet, traj: &Trajectory, i: usize, j: usize, span: Span) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (a, ms) in set.alternatives[j].iter().enumerate() {
        let worst = ms
            .iter()
            .map(|&m| {
                normalised(&set.constraints[m], traj, i, span)
                    .0
                    .min_on(0.0, 1.0)
                    .0
            })
            .fold(f64::INFINITY, f64::min);
        if worst > best.1 {
            best = (a, worst);
        }
    }
    best.0
}

/// Builds the certificate of `traj` for `set` with one SDP holding
/// every entry's Gram matrices (entries are independent): on each piece,
/// for each obstacle, the constraints of one of its polynomials (the one
/// kept best), on each of the piece's cells for that obstacle
/// ([`Cells::of`]). Entries whose exact minimum is not positive get no Gram
/// matrices and fail verification.
pub fn certify(set: &ConstraintSet, traj: &Trajectory) -> Result<Certificate, String> {
    certify_on(set, traj, &Cells::of(set, traj))
}

/// [`certify`] on `cells` (those of [`Cells::of`] for the same path and set).
pub fn certify_on(
    set: &ConstraintSet,
    traj: &Trajectory,
    cells: &Cells,
) -> Result<Certificate, String> {
    let mut conic = Conic::new();
    let mut pending = Vec::new();
    let mut entries = Vec::new();
    for i in 0..traj.pieces() {
        for (j, alts) in set.alternatives.iter().enumerate() {
            for k in 0..cells.per_piece() {
                let span = cells.span(i, k, j);
                for &m in &alts[chosen_factor(set, traj, i, j, span)] {
                    let c = &set.constraints[m];
                    let (p, scale, offset) = normalised(c, traj, i, span);
                    let (min, _) = UPoly::new(p.c.clone()).min_on(0.0, 1.0);
                    let blocks = blocks_for_degree(p.c.len() - 1);
                    let gamma = if min > 0.0 { 0.5 * min } else { 0.0 };
                    if min > 0.0 {
                        // p − γ = SOS form; target rows are constants.
                        let rows: Vec<Row> = p
                            .c
                            .iter()
                            .enumerate()
                            .map(|(k, &ck)| Row::new(vec![], if k == 0 { ck - gamma } else { ck }))
                            .collect();
                        let vars = add_interval_sos(&mut conic, &rows);
                        pending.push((entries.len(), vars));
                    }
                    entries.push(CertEntry {
                        piece: i,
                        obstacle: c.obstacle,
                        factor: c.factor,
                        cell: k,
                        span: Some(span),
                        constraint: c.kind,
                        offset,
                        scale,
                        gamma,
                        basis: BASIS,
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
    verify(&mut cert, set, traj);
    Ok(cert)
}

/// What is wrong with the set of entries of `cert` for a trajectory of
/// `pieces` pieces and the constraints `set`: every (piece, obstacle)
/// needs cells `0, 1, …` whose spans tile the piece in order, and on each
/// cell the entries of exactly one of the obstacle's polynomials (all of
/// that polynomial's constraints, on the cell's one span); entries for
/// other pieces, parts or constraints, repeated entries and entries of a
/// second polynomial or span of a cell are extra. Empty when the set is
/// exactly a required one.
pub fn entry_problems(cert: &Certificate, pieces: usize, set: &ConstraintSet) -> Vec<String> {
    let mut problems = Vec::new();
    let (missing, extra) = entry_slots(cert, pieces, set);
    for (e, slot) in cert.entries.iter().zip(&extra) {
        if let Some(why) = slot {
            problems.push(format!(
                "certificate entry (piece {}, obstacle {}, polynomial {}, cell {}, {}) is {why}",
                e.piece,
                e.obstacle,
                e.factor,
                e.cell,
                e.constraint.as_str()
            ));
        }
    }
    if let Some(&(first_piece, first_obstacle)) = missing.first() {
        problems.push(format!(
            "certificate lacks entries, or cells that tile the piece, for {} (piece, obstacle) pairs (first: piece {first_piece}, obstacle {first_obstacle})",
            missing.len(),
        ));
    }
    problems
}

/// One cell of a (piece, obstacle) as the entries give it: the polynomial
/// and span of its first entry, and which constraints it has.
struct CellEntries {
    factor: usize,
    span: Span,
    seen: Vec<bool>,
}

/// The (piece, obstacle) of every pair whose cells do not tile the piece
/// or are not covered completely, and for each entry why it counts for
/// nothing (`None` when it counts).
fn entry_slots(
    cert: &Certificate,
    pieces: usize,
    set: &ConstraintSet,
) -> (Vec<(usize, usize)>, Vec<Option<&'static str>>) {
    let (n, obstacles) = (set.constraints.len(), set.alternatives.len());
    let mut cells: Vec<Vec<Option<CellEntries>>> =
        (0..pieces * obstacles).map(|_| Vec::new()).collect();
    let extra: Vec<Option<&'static str>> = cert
        .entries
        .iter()
        .map(|e| {
            let Some(m) = set.find(e.obstacle, e.factor, e.constraint) else {
                return Some("for no constraint of the scenario");
            };
            if e.piece >= pieces {
                return Some("for no piece of the trajectory");
            }
            if e.cell >= MAX_CELLS {
                return Some(
                    "for no cell of the piece (beyond the most a certificate may hold, MAX_CELLS)",
                );
            }
            let span = e.span_in(set.cells);
            if !span.is_part() {
                return Some("for no part of the piece (a span [a, b] needs 0 ≤ a < b ≤ 1)");
            }
            let list = &mut cells[e.piece * obstacles + e.obstacle];
            if list.len() <= e.cell {
                list.resize_with(e.cell + 1, || None);
            }
            match &mut list[e.cell] {
                None => {
                    let mut seen = vec![false; n];
                    seen[m] = true;
                    list[e.cell] = Some(CellEntries {
                        factor: e.factor,
                        span,
                        seen,
                    });
                    None
                }
                Some(c) if c.factor != e.factor => Some("for a second polynomial of the obstacle"),
                Some(c) if c.span != span => Some("for a second span of its cell"),
                Some(c) if c.seen[m] => Some("a duplicate"),
                Some(c) => {
                    c.seen[m] = true;
                    None
                }
            }
        })
        .collect();
    let mut missing = Vec::new();
    for (slot, list) in cells.iter().enumerate() {
        let (i, j) = (slot / obstacles.max(1), slot % obstacles.max(1));
        let complete = !list.is_empty()
            && list.iter().enumerate().all(|(k, c)| {
                c.as_ref().is_some_and(|c| {
                    let starts = if k == 0 {
                        c.span.0 == 0.0
                    } else {
                        list[k - 1].as_ref().is_some_and(|p| p.span.1 == c.span.0)
                    };
                    let ends = k + 1 < list.len() || c.span.1 == 1.0;
                    starts && ends && set.alternatives[j][c.factor].iter().all(|&m| c.seen[m])
                })
            });
        if !complete {
            missing.push((i, j));
        }
    }
    (missing, extra)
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
pub fn verify(cert: &mut Certificate, set: &ConstraintSet, traj: &Trajectory) -> Verification {
    let (missing, extra) = entry_slots(cert, traj.pieces(), set);
    let mut v = Verification {
        entries: cert.entries.len() + missing.len(),
        sos_passed: 0,
        exact_passed: 0,
        min_margin: f64::INFINITY,
        min_exact: f64::INFINITY,
    };
    for (e, extra) in cert.entries.iter_mut().zip(extra) {
        e.sos_ok = false;
        e.exact_ok = false;
        let c = set
            .find(e.obstacle, e.factor, e.constraint)
            .map(|m| &set.constraints[m]);
        let (Some(c), None) = (c, extra) else {
            continue;
        };
        // g − r on the piece, r recomputed from the scenario's moments.
        let span = e.span_in(set.cells);
        let mut raw = traj.compose_span(&c.g, e.piece, span);
        let (ta, tb) = traj.span_times(e.piece, span);
        let offset = c.offset(ta, tb);
        raw.c[0] -= offset;
        e.offset = offset;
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
            // r = p − γ − Σ_b w_b z_bᵀ Q_b z_b, in the certificate's basis.
            let mut r = e.basis.from_monomial(&p.c);
            r[0] -= e.gamma;
            for (rk, sk) in r.iter_mut().zip(reconstruct(e.basis, &e.blocks, &grams)) {
                *rk -= sk;
            }
            e.residual_l1 = r.iter().map(|x| x.abs()).sum();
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
