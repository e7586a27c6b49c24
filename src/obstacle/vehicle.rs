//! `[[vehicle]]` obstacles: a surrounding vehicle on a straight road,
//! compiled into a polynomial obstacle `{x : P(x, t, η) ≥ 0}` that contains
//! every ego position at which the two footprints overlap.
//!
//! Geometry (SI units, x1 longitudinal, x2 lateral, lane k centred at
//! `x2 = lane_width · k`): the vehicle is an axis-aligned `L × W` rectangle
//! centred at `c(t) = (x1 + offset + speed · τ + acceleration · τ²/2,
//! lane_width · lane + lateral_offset + lateral_speed · τ)` with `τ = t − t_obs`,
//! `t_obs` being the time its position was given (`observed_at`, 0 unless a
//! replan observed it), the acceleration 0 unless given (a replan's `[sensor]
//! acceleration`: `P` is then quadratic in t), `lateral_offset` 0 unless a
//! replan observed the vehicle off its lane's centre, and `lateral_speed` 0
//! by default (a cut-in is a vehicle with one). The ego
//! is an `L_e × W_e` rectangle centred at the planned point `x(t)` with a
//! heading `|θ| ≤ θ_max`, so it lies in the axis-aligned box of extents
//! `E1 = L_e cos θ_max + W_e sin θ_max` and `E2 = L_e sin θ_max + W_e cos θ_max`
//! (valid for `θ_max ≤ atan(W_e / L_e)`, where both extents grow with θ).
//! The footprints overlap only if `|x1 − c1| < a` and `|x2 − c2| < b` with
//! `a = (L + E1)/2`, `b = (W + E2)/2` (Minkowski sum of the boxes). Three
//! shapes contain that box:
//! - `box` (the default): the box itself, as the intersection of its four
//!   half-planes `x1 − c1 + a ≥ 0`, `c1 + a − x1 ≥ 0`, `x2 − c2 + b ≥ 0`,
//!   `c2 + b − x2 ≥ 0` (each linear in the uncertain quantities); the ego is
//!   clear of the vehicle when it is clear of one of them (behind, ahead,
//!   below or above in x2), so the collision probability is at most the
//!   smallest of the four half-planes' probabilities;
//! - `circle`: the seed's director circle of the box (§3, Figure 1),
//!   `P = a² + b² − (x1 − c1)² − (x2 − c2)²`;
//! - `ellipse`: the ellipse with semi-axes `√2 a, √2 b` through the box
//!   corners, multiplied by `a² b²` to stay polynomial in η,
//!   `P = 2 a² b² − b² (x1 − c1)² − a² (x2 − c2)²`.
//!
//! For a 5 m × 2 m pair the circle has radius ≈ 5.4 m and covers the
//! neighbouring lanes; the ellipse reaches ±2.8 m laterally.

use super::Quantity;
use crate::poly::{Poly, T, X1, X2};

/// The obstacle's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VehicleShape {
    Box,
    Circle,
    Ellipse,
}

/// A vehicle obstacle with its parameters resolved to variable indices.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModel {
    pub lane: i64,
    pub lane_width: f64,
    pub x1: f64,
    /// The time [s] at which the centre is at `x1 + offset`.
    pub observed_at: f64,
    pub offset: Quantity,
    pub speed: Quantity,
    /// Constant acceleration along x1 from `observed_at` [m/s²], if any.
    pub acceleration: Option<Quantity>,
    pub length: Quantity,
    pub width: Quantity,
    /// Speed along x2 [m/s] (positive towards higher lanes).
    pub lateral_speed: Quantity,
    /// The centre's `x2` at `observed_at` relative to its lane's centre [m]
    /// (0 unless a replan observed the vehicle between lanes).
    pub lateral_offset: f64,
    pub shape: VehicleShape,
    /// Variable indices of the uncertain offset, speed, length, width and lateral speed.
    pub offset_var: Option<usize>,
    pub speed_var: Option<usize>,
    pub length_var: Option<usize>,
    pub width_var: Option<usize>,
    pub lateral_speed_var: Option<usize>,
    pub acceleration_var: Option<usize>,
    /// Ego footprint extents `(E1, E2)` after the heading enlargement.
    pub ego_extent: (f64, f64),
}

/// Ego footprint extents for a heading bound (see the module doc).
pub fn ego_extent(length: f64, width: f64, heading_max: f64) -> (f64, f64) {
    let (s, c) = heading_max.sin_cos();
    (length * c + width * s, length * s + width * c)
}

fn quantity_poly(nvars: usize, q: &Quantity, var: Option<usize>) -> Poly {
    match (q, var) {
        (_, Some(v)) => Poly::var(nvars, v),
        (Quantity::Fixed(x), None) => Poly::constant(nvars, *x),
        (Quantity::Uncertain(d), None) => Poly::constant(nvars, d.mean()),
    }
}

/// The names of a box's half-planes, in the order of
/// [`VehicleModel::polynomials`]: the side of the vehicle the ego is on when
/// it is clear of that half-plane.
pub const BOX_SIDES: [&str; 4] = ["behind", "ahead", "below in x2", "above in x2"];

impl VehicleModel {
    /// The obstacle's polynomials `P_i(x1, x2, t, η)` over `nvars` variables
    /// (the obstacle is where all are ≥ 0): the four half-planes of a `box`
    /// ([`BOX_SIDES`]), one polynomial for a `circle` or an `ellipse`.
    pub fn polynomials(&self, nvars: usize) -> Vec<Poly> {
        let (c1, c2, a, b) = self.box_polys(nvars);
        let (x1, x2) = (Poly::var(nvars, X1), Poly::var(nvars, X2));
        if self.shape == VehicleShape::Box {
            return vec![
                x1.sub(&c1).add(&a),
                c1.add(&a).sub(&x1),
                x2.sub(&c2).add(&b),
                c2.add(&b).sub(&x2),
            ];
        }
        let (d1, d2) = (x1.sub(&c1).pow(2), x2.sub(&c2).pow(2));
        let (a2, b2) = (a.pow(2), b.pow(2));
        vec![match self.shape {
            VehicleShape::Circle => a2.add(&b2).sub(&d1).sub(&d2),
            VehicleShape::Ellipse | VehicleShape::Box => {
                a2.mul(&b2).scale(2.0).sub(&b2.mul(&d1)).sub(&a2.mul(&d2))
            }
        }]
    }

    /// The overlap box over `nvars` variables: its centre `(c1(t, η), c2(t, η))`
    /// and half-extents `(a(η), b(η))` (see the module doc).
    fn box_polys(&self, nvars: usize) -> (Poly, Poly, Poly, Poly) {
        let k = |c: f64| Poly::constant(nvars, c);
        let offset = quantity_poly(nvars, &self.offset, self.offset_var);
        let speed = quantity_poly(nvars, &self.speed, self.speed_var);
        let length = quantity_poly(nvars, &self.length, self.length_var);
        let width = quantity_poly(nvars, &self.width, self.width_var);
        let tau = self.elapsed(nvars);
        let mut c1 = k(self.x1).add(&offset).add(&speed.mul(&tau));
        if let Some(q) = &self.acceleration {
            let a = quantity_poly(nvars, q, self.acceleration_var);
            c1 = c1.add(&a.mul(&tau.pow(2)).scale(0.5));
        }
        let lateral = quantity_poly(nvars, &self.lateral_speed, self.lateral_speed_var);
        let c2 =
            k(self.lane_width * self.lane as f64 + self.lateral_offset).add(&lateral.mul(&tau));
        let a = length.add(&k(self.ego_extent.0)).scale(0.5);
        let b = width.add(&k(self.ego_extent.1)).scale(0.5);
        (c1, c2, a, b)
    }

    /// `t − t_obs` as a polynomial (just `t` for a vehicle given at 0, so
    /// that its polynomials are those of a plain scenario term for term).
    fn elapsed(&self, nvars: usize) -> Poly {
        let t = Poly::var(nvars, T);
        if self.observed_at == 0.0 {
            t
        } else {
            t.sub(&Poly::constant(nvars, self.observed_at))
        }
    }

    /// Centre of the vehicle at time `t` for a sampled parameter vector
    /// `vars` (all variables, parameters from index 3).
    pub fn centre(&self, vars: &[f64], t: f64) -> (f64, f64) {
        let val = |q: &Quantity, v: Option<usize>| v.map(|i| vars[i]).unwrap_or(q.mean());
        let off = match (self.offset_var, &self.offset) {
            (Some(i), _) => vars[i],
            (None, q) => q.mean(),
        };
        let tau = t - self.observed_at;
        let mut x = self.x1 + off + val(&self.speed, self.speed_var) * tau;
        if let Some(q) = &self.acceleration {
            x += 0.5 * val(q, self.acceleration_var) * tau * tau;
        }
        (x, self.lane_x2() + self.lateral_speed_of(vars) * tau)
    }

    /// The centre's `x2` at `τ = 0`: the lane's centre, moved by `lateral_offset`.
    fn lane_x2(&self) -> f64 {
        self.lane_width * self.lane as f64 + self.lateral_offset
    }

    /// The centre's `x1` and `x2` after each of `steps` steps of `dt` from
    /// `t0`, for a sampled parameter vector: `steps + 1` values each, the
    /// n-th `c1(t0) + speed · (n · dt)` and `c2(t0) + lateral_speed · (n · dt)`
    /// — the model's `c(t0 + n · dt)`, summed as a simulator that steps a
    /// vehicle from its place at `t0` sums it (the same floating-point
    /// operations, so the same bits). With an acceleration, each value is the
    /// model's `c(t0 + n · dt)`.
    pub fn track(&self, vars: &[f64], t0: f64, dt: f64, steps: usize) -> (Vec<f64>, Vec<f64>) {
        if self.acceleration.is_some() {
            return (0..=steps)
                .map(|n| self.centre(vars, t0 + n as f64 * dt))
                .unzip();
        }
        let (start1, start2) = self.centre(vars, t0);
        let (speed, lateral) = (self.speed_of(vars), self.lateral_speed_of(vars));
        (0..=steps)
            .map(|n| {
                let t = n as f64 * dt;
                (start1 + speed * t, start2 + lateral * t)
            })
            .unzip()
    }

    /// The centre at time `t` with every uncertain quantity at its mean.
    pub fn expected_centre(&self, t: f64) -> [f64; 2] {
        let tau = t - self.observed_at;
        let a = self.acceleration.map_or(0.0, |q| q.mean());
        [
            self.x1 + self.offset.mean() + self.speed.mean() * tau + 0.5 * a * tau * tau,
            self.lane_x2() + self.lateral_speed.mean() * tau,
        ]
    }

    /// Length and width for a sampled parameter vector.
    pub fn size(&self, vars: &[f64]) -> (f64, f64) {
        let val = |q: &Quantity, v: Option<usize>| v.map(|i| vars[i]).unwrap_or(q.mean());
        (
            val(&self.length, self.length_var),
            val(&self.width, self.width_var),
        )
    }

    /// Speed for a sampled parameter vector.
    pub fn speed_of(&self, vars: &[f64]) -> f64 {
        self.speed_var.map(|i| vars[i]).unwrap_or(self.speed.mean())
    }

    /// Lateral speed for a sampled parameter vector.
    pub fn lateral_speed_of(&self, vars: &[f64]) -> f64 {
        self.lateral_speed_var
            .map(|i| vars[i])
            .unwrap_or(self.lateral_speed.mean())
    }
}
