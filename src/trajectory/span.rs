//! A part of a piece: the one home of the mapping from a cell's local time
//! to the piece's.

use serde::{Deserialize, Serialize};

/// The part `[a, b]` of a piece's local time `τ ∈ [0, 1]` (`Span(a, b)`),
/// in its own local time `σ ∈ [0, 1]`: `τ = a + (b − a) σ`. A constraint
/// certified on each span of a tiling of `[0, 1]` holds on the whole piece.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Span(pub f64, pub f64);

impl Span {
    /// The whole piece.
    pub const WHOLE: Span = Span(0.0, 1.0);

    /// Cell `k` of `q` equal cells: `[k/q, (k+1)/q]`.
    pub fn equal_cell(k: usize, q: usize) -> Self {
        Span(k as f64 / q as f64, (k + 1) as f64 / q as f64)
    }

    /// `τ = a + (b − a) σ` as its two coefficients `[a, b − a]` in σ.
    pub fn tau(&self) -> [f64; 2] {
        [self.0, self.1 - self.0]
    }

    /// `p + (q − p) τ(σ)`, the line from `p` to `q` over the piece, on the
    /// span: its two coefficients in σ.
    pub fn line(&self, p: f64, q: f64) -> [f64; 2] {
        let [a, h] = self.tau();
        [p + (q - p) * a, (q - p) * h]
    }

    /// The span's time interval on the piece `[ta, tb]`.
    pub fn times(&self, ta: f64, tb: f64) -> (f64, f64) {
        let at = |s: f64| ta + (tb - ta) * s;
        (at(self.0), at(self.1))
    }

    /// Whether `0 ≤ a < b ≤ 1` (finite): a part of a piece.
    pub fn is_part(&self) -> bool {
        0.0 <= self.0 && self.0 < self.1 && self.1 <= 1.0
    }
}
