//! Where a piece is split: the cells on which an obstacle with several
//! polynomials may keep another one.
//!
//! An obstacle is avoided on a cell when every constraint of one of its
//! polynomials holds on the whole cell (a disjunction over its polynomials:
//! the ego may be behind a vehicle early in a piece and beside it later). Where
//! a set has a choice, each piece gets two cells per obstacle: the halves
//! where they keep the margin, else they meet where the obstacle's
//! polynomial changes, at the crossing of two of its polynomials'
//! constraints that keeps the ego clear best. A crossing is
//! the right place: if polynomial `A` holds on `[0, α]` and `B` on `[β, 1]`
//! with `β ≤ α`, then `A − B` changes sign on `[β, α]`, where both hold.
//! Obstacles with one polynomial keep equal halves (shorter cells have
//! smaller moment radii `r(I)`).
//!
//! The cells are a function of the path alone ([`Cells::of`]), so the
//! planner's acceptance, the certificate and the risk figures split every
//! path the same way; a saved certificate stores its cells' spans, and any
//! spans that tile each piece are sound (`certificate::verify`).

use super::constraint::ConstraintSet;
use super::scp::ScpSettings;
use super::sos::normalisation;
use crate::poly::UPoly;
use crate::trajectory::{Span, Trajectory};

/// Cells closer to a piece's end than this are not placed (a split there
/// gains nothing over keeping one polynomial on the whole piece).
pub const EDGE: f64 = 1e-3;

/// The halves are kept where they keep this share of the planner's default
/// margin: a path the planner found on the halves keeps its cells.
const KEEP_HALVES: f64 = 0.5;

/// The cells of each (piece, obstacle).
#[derive(Debug, Clone, PartialEq)]
pub struct Cells {
    /// Cells per piece and obstacle: 1, or 2 where the set has a choice
    /// (a set given more keeps them equal).
    q: usize,
    obstacles: usize,
    /// Where cells 0 and 1 of piece `i` meet for obstacle `j`
    /// (`splits[i · obstacles + j]`, local time of the piece).
    splits: Vec<f64>,
}

impl Cells {
    /// Equal cells (the halves where `set` has a choice).
    pub fn equal(set: &ConstraintSet, pieces: usize) -> Self {
        let obstacles = set.alternatives.len();
        Self {
            q: set.cells,
            obstacles,
            splits: vec![0.5; pieces * obstacles],
        }
    }

    /// Cells per piece and obstacle.
    pub fn per_piece(&self) -> usize {
        self.q
    }

    /// Cell `k` of piece `i` for obstacle `j`.
    pub fn span(&self, i: usize, k: usize, j: usize) -> Span {
        if self.q != 2 {
            return Span::equal_cell(k, self.q);
        }
        let s = self.splits[i * self.obstacles + j];
        if k == 0 {
            Span(0.0, s)
        } else {
            Span(s, 1.0)
        }
    }

    /// The cells of `traj` for `set`, normalised on `traj` itself (as the
    /// planner accepts a path): what the certificate and the risk figures
    /// use.
    pub fn of(set: &ConstraintSet, traj: &Trajectory) -> Self {
        if set.cells != 2 {
            return Self::equal(set, traj.pieces());
        }
        Self::place(set, traj, &equal_cell_scales(set, traj))
    }

    /// The cells of `traj` for `set`, with `scales[c][m]` the normalisation
    /// of constraint `m` on equal cell `c` ([`equal_cell_scales`]): for each
    /// obstacle with several polynomials, the halves of each piece where
    /// they keep half the planner's default margin, else the split that
    /// leaves the least total violation on the two cells (each through its
    /// best polynomial), then the largest smallest minimum, among the
    /// halves and the crossings of the obstacle's constraints of different
    /// polynomials ([`best_split`]). Cell `k` of a split is normalised as
    /// half `k`, and each constraint is compared on a cell less its radius
    /// on the cell.
    pub fn place(set: &ConstraintSet, traj: &Trajectory, scales: &[Vec<f64>]) -> Self {
        let mut cells = Self::equal(set, traj.pieces());
        if cells.q != 2 {
            return cells;
        }
        let keep = KEEP_HALVES * ScpSettings::default().margin;
        for i in 0..traj.pieces() {
            let (ta, tb) = (traj.times[i], traj.times[i + 1]);
            for (j, alts) in set.alternatives.iter().enumerate() {
                if alts.len() < 2 {
                    continue;
                }
                // polys[f][c]: constraint c of polynomial f on the whole piece.
                let polys: Vec<Vec<UPoly>> = alts
                    .iter()
                    .map(|ms| {
                        ms.iter()
                            .map(|&m| traj.compose_piece(&set.constraints[m].g, i))
                            .collect()
                    })
                    .collect();
                let scale = |k: usize, f: usize, c: usize| scales[i * 2 + k][alts[f][c]];
                let radius = |f: usize, c: usize, a: f64, b: f64| {
                    let (sa, sb) = Span(a, b).times(ta, tb);
                    set.constraints[alts[f][c]].offset(sa, sb)
                };
                cells.splits[i * cells.obstacles + j] = best_split(&polys, &scale, &radius, keep);
            }
        }
        cells
    }
}

/// The normalisation of each constraint on each equal cell of `traj`
/// (`[c][m]`, cell `c % q` of piece `c / q`, `q = set.cells`): the
/// reciprocal of the largest Chebyshev coefficient of `g − r` there (1
/// where that is 0). What the planner normalises with, and what the cells
/// are placed with.
pub fn equal_cell_scales(set: &ConstraintSet, traj: &Trajectory) -> Vec<Vec<f64>> {
    let q = set.cells;
    (0..traj.pieces() * q)
        .map(|c| {
            let (i, span) = (c / q, Span::equal_cell(c % q, q));
            let (ta, tb) = traj.span_times(i, span);
            set.constraints
                .iter()
                .map(|g| {
                    let mut p = traj.compose_span(&g.g, i, span);
                    p.c[0] -= g.offset(ta, tb);
                    normalisation(&p)
                })
                .collect()
        })
        .collect()
}

/// The normalisation of constraint `c` of polynomial `f` on cell `k`.
pub type Scale<'a> = dyn Fn(usize, usize, usize) -> f64 + 'a;

/// The radius `r` of constraint `c` of polynomial `f` on the part `[a, b]`
/// of a piece, normalised.
pub type Radius<'a> = dyn Fn(usize, usize, f64, f64) -> f64 + 'a;

/// `(total violation, smallest minimum)` of the best polynomial on cell
/// `k`, `[a, b]`.
fn best_on(
    polys: &[Vec<UPoly>],
    scale: &Scale,
    radius: &Radius,
    k: usize,
    a: f64,
    b: f64,
) -> (f64, f64) {
    polys
        .iter()
        .enumerate()
        .map(|(f, ps)| {
            ps.iter()
                .enumerate()
                .fold((0.0, f64::INFINITY), |(v, w), (c, p)| {
                    let m = scale(k, f, c) * (p.min_on(a, b).0 - radius(f, c, a, b));
                    (v + (-m).max(0.0), w.min(m))
                })
        })
        .fold((f64::INFINITY, f64::NEG_INFINITY), |best, f| {
            if better(f, best) {
                f
            } else {
                best
            }
        })
}

/// Less violation, then a larger smallest minimum.
fn better(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 > b.1)
}

/// The split of `[0, 1]` for polynomials `polys[f]` (each a list of
/// constraints `p − r`, `r` from `radius`, normalised on cell `k` by
/// `scale`): the halves when both keep `keep`, else the best of the halves
/// and the crossings of a constraint of one polynomial on the first cell
/// and one of another on the second (normalised so, with their radii on
/// the whole piece). A crossing nearer an end than [`EDGE`] is moved to
/// it: where polynomial `A` holds on `[0, α]` and `B` on `[β, 1]` with
/// `β < EDGE ≤ α`, so is `EDGE`. Without radii, whenever some split in
/// `[EDGE, 1 − EDGE]` leaves no violation, the split returned leaves none.
pub fn best_split(polys: &[Vec<UPoly>], scale: &Scale, radius: &Radius, keep: f64) -> f64 {
    let score = |s: f64| {
        let (l, r) = (
            best_on(polys, scale, radius, 0, 0.0, s),
            best_on(polys, scale, radius, 1, s, 1.0),
        );
        (l.0 + r.0, l.1.min(r.1))
    };
    let mut best = (0.5, score(0.5));
    if best.1 .0 == 0.0 && best.1 .1 >= keep {
        return 0.5;
    }
    // Constraint c of polynomial f on cell k over the whole piece.
    let whole = |k: usize, f: usize, c: usize| {
        let mut p = polys[f][c].clone();
        p.c[0] -= radius(f, c, 0.0, 1.0);
        p.scale(scale(k, f, c))
    };
    let mut roots = Vec::new();
    for (f, ps) in polys.iter().enumerate() {
        for (g, qs) in polys.iter().enumerate() {
            if f == g {
                continue;
            }
            for c in 0..ps.len() {
                for d in 0..qs.len() {
                    roots.clear();
                    whole(0, f, c)
                        .sub(&whole(1, g, d))
                        .roots_into(0.0, 1.0, &mut roots);
                    for &s in &roots {
                        let s = s.clamp(EDGE, 1.0 - EDGE);
                        let sc = score(s);
                        if better(sc, best.1) {
                            best = (s, sc);
                        }
                    }
                }
            }
        }
    }
    best.0
}
