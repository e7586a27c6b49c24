//! A vehicle's rectangular footprint: the same rectangle as highway-env's
//! `RoadObject.polygon()`, its corners and a sampled outline.

/// A vehicle's rectangular footprint in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Centre \[m\].
    pub x: f64,
    /// Centre \[m\].
    pub y: f64,
    /// Heading \[rad\], counter-clockwise from the `x` axis.
    pub heading: f64,
    /// Extent along the heading \[m\].
    pub length: f64,
    /// Extent across the heading \[m\].
    pub width: f64,
}

impl Footprint {
    /// The four corners: front-left, rear-left, rear-right, front-right
    /// (counter-clockwise).
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let (s, c) = self.heading.sin_cos();
        let (hl, hw) = (0.5 * self.length, 0.5 * self.width);
        let at = |a: f64, b: f64| [self.x + a * c - b * s, self.y + a * s + b * c];
        [at(hl, hw), at(-hl, hw), at(-hl, -hw), at(hl, -hw)]
    }

    /// The closed outline: the corners in [`Footprint::corners`] order, each
    /// followed by points along its edge at most `spacing` apart (the last
    /// corner is not repeated). The first point of every edge is a corner,
    /// and edge `i` has the same number of points as edge `i + 2`.
    pub fn outline(&self, spacing: f64) -> Vec<[f64; 2]> {
        let k = self.corners();
        let along = (self.length / spacing).ceil().max(1.0) as usize;
        let across = (self.width / spacing).ceil().max(1.0) as usize;
        let mut out = Vec::with_capacity(2 * (along + across));
        for i in 0..4 {
            let (a, b) = (k[i], k[(i + 1) % 4]);
            let n = if i % 2 == 0 { along } else { across };
            for j in 0..n {
                let s = j as f64 / n as f64;
                out.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]);
            }
        }
        out
    }

    /// Whether every field is finite and the extents are non-negative.
    pub fn is_valid(&self) -> bool {
        [self.x, self.y, self.heading, self.length, self.width]
            .iter()
            .all(|v| v.is_finite())
            && self.length >= 0.0
            && self.width >= 0.0
    }
}
