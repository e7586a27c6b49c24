//! Exact contact tests: does a univariate polynomial `p(τ)` reach `p ≥ 0`
//! somewhere on `τ ∈ [0, 1]`, and where first? Decided from the end points
//! and the critical points, never by sampling τ.

use crate::poly::UPoly;

/// Whether `p(τ) = c0 + c1 τ + c2 τ²` is `≥ 0` somewhere on `[0, 1]`.
///
/// The maximum of a quadratic on `[0, 1]` is at an end point, or, when
/// `c2 < 0` and the vertex `τ* = −c1 / (2 c2)` lies in `(0, 1)`, at the vertex
/// where `p(τ*) = c0 − c1² / (4 c2)`; there `p(τ*) ≥ 0` is the same as the
/// discriminant `c1² − 4 c2 c0 ≥ 0`, which is what is tested (no division).
///
/// Branch-free (`&`, `|` on the comparisons), so that a loop over many
/// pieces vectorises.
#[inline(always)]
pub fn quadratic_meets(c0: f64, c1: f64, c2: f64) -> bool {
    let at_end = (c0 >= 0.0) | (c0 + (c1 + c2) >= 0.0);
    let vertex_inside = (c2 < 0.0) & (c1 > 0.0) & (c1 < -2.0 * c2);
    at_end | (vertex_inside & (c1 * c1 - 4.0 * c2 * c0 >= 0.0))
}

/// The first `τ ∈ [0, 1]` where `c0 + c1 τ + c2 τ² ≥ 0`, if any. It exists
/// exactly when [`quadratic_meets`] holds (same decision): it is 0 when
/// `c0 ≥ 0`, and otherwise the smallest root in `(0, 1]`, from the
/// cancellation-free form of the quadratic formula.
pub fn quadratic_first_nonneg(c0: f64, c1: f64, c2: f64) -> Option<f64> {
    if !quadratic_meets(c0, c1, c2) {
        return None;
    }
    if c0 >= 0.0 {
        return Some(0.0);
    }
    // p(0) < 0: the first non-negative point is the smallest root in (0, 1].
    let vertex_inside = c2 < 0.0 && c1 > 0.0 && c1 < -2.0 * c2;
    // Where p first reaches 0 at the latest: the vertex when the interior
    // maximum is the contact, else the end point.
    let last = if vertex_inside && c1 * c1 - 4.0 * c2 * c0 >= 0.0 {
        -c1 / (2.0 * c2)
    } else {
        1.0
    };
    let root = if c2 == 0.0 {
        // Linear and rising (c1 > 0 since p(0) < 0 ≤ p(1)).
        -c0 / c1
    } else {
        let disc = (c1 * c1 - 4.0 * c2 * c0).max(0.0);
        let q = -0.5 * (c1 + disc.sqrt().copysign(c1));
        let (r1, r2) = (q / c2, if q != 0.0 { c0 / q } else { f64::INFINITY });
        let in_range = |r: f64| r > 0.0 && r <= last;
        match (in_range(r1), in_range(r2)) {
            (true, true) => r1.min(r2),
            (true, false) => r1,
            (false, true) => r2,
            // Only through rounding of a root at the very end of the range.
            (false, false) => last,
        }
    };
    Some(root.clamp(0.0, last))
}

/// The first `τ ∈ [0, 1]` where the polynomial with coefficients `c`
/// (`c[k]` of `τ^k`) is `≥ 0`: closed form up to degree 2, otherwise
/// [`UPoly::first_nonneg`] (end points and the real roots of the
/// derivative). `scratch` is reused to hold the polynomial.
pub fn first_nonneg_unit(c: &[f64], scratch: &mut UPoly) -> Option<f64> {
    let mut d = c.len();
    while d > 1 && c[d - 1] == 0.0 {
        d -= 1;
    }
    match d {
        0 => None,
        1 => (c[0] >= 0.0).then_some(0.0),
        2 => quadratic_first_nonneg(c[0], c[1], 0.0),
        3 => quadratic_first_nonneg(c[0], c[1], c[2]),
        _ => {
            scratch.c.clear();
            scratch.c.extend_from_slice(&c[..d]);
            scratch.first_nonneg(0.0, 1.0)
        }
    }
}

/// Whether the polynomial with coefficients `c` is `≥ 0` somewhere on
/// `[0, 1]`; the same decision as [`first_nonneg_unit`].
#[inline]
pub fn meets_unit(c: &[f64], scratch: &mut UPoly) -> bool {
    match c.len() {
        0 => false,
        1 => c[0] >= 0.0,
        2 => quadratic_meets(c[0], c[1], 0.0),
        3 => quadratic_meets(c[0], c[1], c[2]),
        _ => first_nonneg_unit(c, scratch).is_some(),
    }
}
