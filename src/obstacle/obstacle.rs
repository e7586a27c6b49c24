use super::VehicleModel;
use crate::poly::{Poly, T};

/// Where an obstacle came from.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleSource {
    /// A `[[obstacle]]` with an expression.
    Expr(String),
    /// A `[[vehicle]]`.
    Vehicle(VehicleModel),
}

/// One uncertain obstacle `{x : P(x, t, η) ≥ 0}`.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    pub name: String,
    /// `P` over the scenario's variables (x1, x2, t, parameters).
    pub poly: Poly,
    /// The risk bound Δ_j this obstacle is planned with.
    pub delta: f64,
    pub source: ObstacleSource,
}

impl Obstacle {
    /// Static when `t` does not occur in `P`.
    pub fn is_static(&self) -> bool {
        !self.poly.uses(T)
    }

    /// The vehicle model, for `[[vehicle]]` obstacles.
    pub fn vehicle(&self) -> Option<&VehicleModel> {
        match &self.source {
            ObstacleSource::Vehicle(v) => Some(v),
            ObstacleSource::Expr(_) => None,
        }
    }

    /// Indices of the parameters that occur in `P`.
    pub fn params_used(&self) -> Vec<usize> {
        (crate::poly::FIRST_PARAM..self.poly.nvars())
            .filter(|&v| self.poly.uses(v))
            .collect()
    }

    /// Whether `x` is inside the obstacle at time `t` for parameters `eta`
    /// (`eta[i]` is parameter `i`, i.e. variable `3 + i`).
    pub fn contains(&self, x: [f64; 2], t: f64, eta: &[f64]) -> bool {
        let mut vars = Vec::with_capacity(3 + eta.len());
        vars.extend_from_slice(&[x[0], x[1], t]);
        vars.extend_from_slice(eta);
        self.poly.eval(&vars) >= 0.0
    }
}
