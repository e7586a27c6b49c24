//! The time grid of the pointwise risk curve, with each grid time placed on
//! its piece in local time τ.

use crate::trajectory::Trajectory;

/// `n` equally spaced times from the trajectory's first to its last knot
/// (both included), grouped by piece: the times of piece `i` are
/// `range(i)`, each with its local time `tau[g] ∈ [0, 1]`. A time on a knot
/// belongs to the earlier piece (the position is the same on both).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TimeGrid {
    pub(crate) times: Vec<f64>,
    pub(crate) tau: Vec<f64>,
    piece_start: Vec<usize>,
}

impl TimeGrid {
    /// The grid of `n ≥ 2` times on a trajectory with increasing knot times.
    pub(crate) fn new(traj: &Trajectory, n: usize) -> Self {
        let knots = &traj.times;
        let s = traj.pieces();
        let (first, last) = (knots[0], knots[s]);
        let times: Vec<f64> = (0..n)
            .map(|g| {
                if g + 1 == n {
                    last
                } else {
                    first + (last - first) * g as f64 / (n - 1) as f64
                }
            })
            .collect();
        let mut tau = Vec::with_capacity(n);
        let mut piece_start = vec![0usize; s + 1];
        let mut i = 0;
        for (g, &t) in times.iter().enumerate() {
            while i + 1 < s && t > knots[i + 1] {
                i += 1;
                piece_start[i] = g;
            }
            tau.push(((t - knots[i]) / (knots[i + 1] - knots[i])).clamp(0.0, 1.0));
        }
        // Pieces after the last one that received a time start at the end.
        for start in &mut piece_start[i + 1..] {
            *start = n;
        }
        Self {
            times,
            tau,
            piece_start,
        }
    }

    /// Number of grid times.
    pub(crate) fn len(&self) -> usize {
        self.times.len()
    }

    /// Indices of the grid times on piece `i`.
    #[inline]
    pub(crate) fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.piece_start[i]..self.piece_start[i + 1]
    }
}
