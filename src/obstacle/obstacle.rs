use super::VehicleModel;
use crate::poly::{Poly, T};

/// Which inequality bounds an obstacle's collision probability from the
/// exact moments of its polynomials (see `crate::contour`); `Moments` unless
/// the scenario says otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundKind {
    /// Cantelli's inequality on `E[P]`, `E[P²]` (seed eq. (10)).
    Cantelli,
    /// Markov's inequality on a shifted even central moment of order up
    /// to [`crate::contour::MAX_ORDER`], the order and shift chosen per
    /// polynomial to make the bound smallest; Cantelli where the central
    /// moments depend on the position.
    #[default]
    Moments,
}

impl BoundKind {
    pub fn as_str(&self) -> &'static str {
        match self {
            BoundKind::Cantelli => "cantelli",
            BoundKind::Moments => "moments",
        }
    }
}

/// Where an obstacle came from.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleSource {
    /// A `[[obstacle]]` with its expressions.
    Expr(Vec<String>),
    /// A `[[vehicle]]` (boxed: it is much larger than the other variant).
    Vehicle(Box<VehicleModel>),
}

/// One uncertain obstacle `{x : P_i(x, t, η) ≥ 0 for every i}`: one
/// polynomial for most expressions (seed eq. (2)), several for a
/// semi-algebraic set such as a vehicle's box (the intersection of four
/// half-planes, one per side).
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    pub name: String,
    /// The `P_i` over the scenario's variables (x1, x2, t, parameters); never empty.
    pub polys: Vec<Poly>,
    /// The risk bound Δ_j this obstacle is planned with.
    pub delta: f64,
    /// The inequality that bounds its collision probability.
    pub bound: BoundKind,
    pub source: ObstacleSource,
}

impl Obstacle {
    /// Static when `t` does not occur in `P`.
    pub fn is_static(&self) -> bool {
        !self.polys.iter().any(|p| p.uses(T))
    }

    /// The vehicle model, for `[[vehicle]]` obstacles.
    pub fn vehicle(&self) -> Option<&VehicleModel> {
        match &self.source {
            ObstacleSource::Vehicle(v) => Some(v.as_ref()),
            ObstacleSource::Expr(_) => None,
        }
    }

    /// Indices of the parameters that occur in `P`.
    pub fn params_used(&self) -> Vec<usize> {
        (crate::poly::FIRST_PARAM..self.nvars())
            .filter(|&v| self.polys.iter().any(|p| p.uses(v)))
            .collect()
    }

    /// Whether `x` is inside the obstacle at time `t` for parameters `eta`
    /// (`eta[i]` is parameter `i`, i.e. variable `3 + i`).
    pub fn contains(&self, x: [f64; 2], t: f64, eta: &[f64]) -> bool {
        let mut vars = Vec::with_capacity(3 + eta.len());
        vars.extend_from_slice(&[x[0], x[1], t]);
        vars.extend_from_slice(eta);
        self.polys.iter().all(|p| p.eval(&vars) >= 0.0)
    }

    /// The number of variables of its polynomials.
    pub fn nvars(&self) -> usize {
        self.polys[0].nvars()
    }
}
