//! Overlap (separating axes) and clearance of two rectangles.

use super::Footprint;

/// How two footprints meet: whether they overlap (touching counts) and the
/// minimum distance between them \[m\] (0 when they overlap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub overlap: bool,
    pub clearance: f64,
}

/// `(cos, sin, half length, half width)` of a footprint.
fn frame(r: &Footprint) -> [f64; 4] {
    let (s, c) = r.heading.sin_cos();
    [c, s, 0.5 * r.length, 0.5 * r.width]
}

/// A gap > 0 on one of the four edge normals: the separating-axis test, with
/// highway-env's convention (touching rectangles are not separated).
fn separated(a: &Footprint, fa: [f64; 4], b: &Footprint, fb: [f64; 4]) -> bool {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let [ca, sa, la, wa] = fa;
    let [cb, sb, lb, wb] = fb;
    [(ca, sa), (-sa, ca), (cb, sb), (-sb, cb)]
        .iter()
        .any(|&(nx, ny)| {
            let ra = la * (ca * nx + sa * ny).abs() + wa * (ca * ny - sa * nx).abs();
            let rb = lb * (cb * nx + sb * ny).abs() + wb * (cb * ny - sb * nx).abs();
            (dx * nx + dy * ny).abs() - ra - rb > 0.0
        })
}

/// The smallest distance \[m\] from a corner of `a` to the rectangle `b`.
fn corner_distance(a: &Footprint, fa: [f64; 4], b: &Footprint, fb: [f64; 4]) -> f64 {
    let [ca, sa, la, wa] = fa;
    let [cb, sb, lb, wb] = fb;
    [(-la, -wa), (la, -wa), (la, wa), (-la, wa)]
        .iter()
        .map(|&(u, v)| {
            let (dx, dy) = (a.x + ca * u - sa * v - b.x, a.y + sa * u + ca * v - b.y);
            let p = (cb * dx + sb * dy).abs() - lb;
            let q = (cb * dy - sb * dx).abs() - wb;
            p.max(0.0).hypot(q.max(0.0))
        })
        .fold(f64::INFINITY, f64::min)
}

/// Overlap and clearance of two footprints. Between disjoint convex polygons
/// the minimum distance is attained at a corner of one of them, so the
/// clearance is the smallest corner-to-rectangle distance both ways.
pub fn contact(a: &Footprint, b: &Footprint) -> Contact {
    let (fa, fb) = (frame(a), frame(b));
    if !separated(a, fa, b, fb) {
        return Contact {
            overlap: true,
            clearance: 0.0,
        };
    }
    Contact {
        overlap: false,
        clearance: corner_distance(a, fa, b, fb).min(corner_distance(b, fb, a, fa)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: f64, y: f64, heading: f64, length: f64, width: f64) -> Footprint {
        Footprint {
            x,
            y,
            heading,
            length,
            width,
        }
    }

    #[test]
    fn aligned_rectangles_have_the_gap_between_their_edges() {
        let a = rect(0.0, 0.0, 0.0, 4.0, 2.0);
        let c = contact(&a, &rect(7.0, 0.0, 0.0, 4.0, 2.0));
        assert!(!c.overlap);
        assert!((c.clearance - 3.0).abs() < 1e-12);
        let diagonal = contact(&a, &rect(7.0, 5.0, 0.0, 4.0, 2.0));
        assert!((diagonal.clearance - (9.0f64 + 9.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn touching_and_overlapping_rectangles_overlap() {
        let a = rect(0.0, 0.0, 0.0, 4.0, 2.0);
        for b in [rect(4.0, 0.0, 0.0, 4.0, 2.0), rect(1.0, 0.5, 0.7, 4.0, 2.0)] {
            assert_eq!(
                contact(&a, &b),
                Contact {
                    overlap: true,
                    clearance: 0.0
                }
            );
        }
    }

    #[test]
    fn a_rotated_corner_is_the_nearest_point() {
        // A square rotated by 45° with its corner pointing at a's right edge.
        let a = rect(0.0, 0.0, 0.0, 2.0, 2.0);
        let b = rect(
            3.0 + 2f64.sqrt(),
            0.0,
            std::f64::consts::FRAC_PI_4,
            2.0,
            2.0,
        );
        let c = contact(&a, &b);
        assert!(!c.overlap);
        assert!((c.clearance - 2.0).abs() < 1e-12, "{c:?}");
    }
}
