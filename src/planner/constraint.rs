//! The constraints a plan must satisfy at every instant, and their
//! composition with one linear piece.

use std::sync::Arc;

use crate::contour::{FactorBound, MomentBound, RiskContour};
use crate::poly::{Poly, UPoly, X1, X2};
use crate::scenario::Scenario;
use crate::trajectory::{compose_upoly, Span};

/// Which polynomial of an obstacle a constraint is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintKind {
    /// `−E[P] ≥ 0` (seed eq. (8), second condition).
    Mean,
    /// `E[P]² − (1−Δ) E[P²] ≥ 0` (seed eq. (8), first condition).
    Variance,
    /// `−E[P] − r(I) ≥ 0` on each time interval `I`: the moment bound
    /// (`crate::contour::MomentBound`).
    Moment,
    /// `−P(x, t, E[η]) ≥ 0`: outside the mean obstacle (no risk bound).
    MeanObstacle,
}

impl ConstraintKind {
    pub fn as_str(&self) -> &'static str {
        match self {
            ConstraintKind::Mean => "mean",
            ConstraintKind::Variance => "variance",
            ConstraintKind::Moment => "moment",
            ConstraintKind::MeanObstacle => "mean_obstacle",
        }
    }
}

/// One constraint `g(x1, x2, t) − r(I) ≥ 0` that must hold along a time
/// interval `I` of the trajectory, for one polynomial (`factor`) of an
/// obstacle; `r = 0` except for the moment bound.
#[derive(Debug, Clone)]
pub struct PathConstraint {
    pub obstacle: usize,
    pub factor: usize,
    pub kind: ConstraintKind,
    pub g: Poly,
    pub radius: Option<MomentBound>,
}

impl PathConstraint {
    /// `r(I)` for the time interval `[ta, tb]`.
    pub fn offset(&self, ta: f64, tb: f64) -> f64 {
        self.radius.as_ref().map_or(0.0, |b| b.radius(ta, tb))
    }
}

/// The constraints a plan keeps, and how they combine: an obstacle is
/// avoided on a piece when every constraint of one of its polynomials
/// holds on the whole piece (`alternatives[j][i]`: the indices of the
/// constraints of polynomial `i` of obstacle `j`).
#[derive(Debug, Clone)]
pub struct ConstraintSet {
    pub constraints: Vec<PathConstraint>,
    pub alternatives: Vec<Vec<Vec<usize>>>,
    /// Each piece is split into this many cells per obstacle, each free to
    /// keep another of the obstacle's polynomials ([`cells_per_piece`];
    /// where they meet: `crate::planner::cells`).
    pub cells: usize,
}

/// How many cells a piece is split into: 1 when every obstacle has one
/// polynomial (there is no choice to change along a piece), else
/// [`CELLS_WITH_A_CHOICE`].
pub fn cells_per_piece(alternatives: &[Vec<Vec<usize>>]) -> usize {
    if alternatives.iter().any(|a| a.len() > 1) {
        CELLS_WITH_A_CHOICE
    } else {
        1
    }
}

/// Cells per piece where an obstacle has several polynomials: the ego may
/// be clear of a vehicle by being behind it early in a piece and beside it
/// later.
pub const CELLS_WITH_A_CHOICE: usize = 2;

impl ConstraintSet {
    /// The set of `constraints` of `obstacles` obstacles, grouped by polynomial.
    pub fn new(constraints: Vec<PathConstraint>, obstacles: usize) -> Self {
        let mut alternatives: Vec<Vec<Vec<usize>>> = vec![Vec::new(); obstacles];
        for (m, c) in constraints.iter().enumerate() {
            let alts = &mut alternatives[c.obstacle];
            if alts.len() <= c.factor {
                alts.resize(c.factor + 1, Vec::new());
            }
            alts[c.factor].push(m);
        }
        let cells = cells_per_piece(&alternatives);
        Self {
            constraints,
            alternatives,
            cells,
        }
    }

    /// The index of constraint (obstacle, factor, kind), if any.
    pub fn find(&self, obstacle: usize, factor: usize, kind: ConstraintKind) -> Option<usize> {
        self.constraints
            .iter()
            .position(|c| c.obstacle == obstacle && c.factor == factor && c.kind == kind)
    }
}

/// The Δ-contours of a scenario's obstacles (built once, by the scenario:
/// [`Scenario::contours`]) and the constraints a plan takes from them.
#[derive(Debug, Clone)]
pub struct Contours<'a> {
    pub risk: &'a [RiskContour],
    pub set: ConstraintSet,
}

impl<'a> Contours<'a> {
    pub fn of(scenario: &'a Scenario) -> Self {
        let risk = scenario.contours();
        let mut constraints = Vec::new();
        for (j, c) in risk.iter().enumerate() {
            for (i, f) in c.factors.iter().enumerate() {
                let mut push = |kind, g: &Poly, radius| {
                    constraints.push(PathConstraint {
                        obstacle: j,
                        factor: i,
                        kind,
                        g: g.clone(),
                        radius,
                    })
                };
                match &f.bound {
                    FactorBound::Cantelli => {
                        push(ConstraintKind::Mean, &f.g1, None);
                        push(ConstraintKind::Variance, &f.g2, None);
                    }
                    FactorBound::Moments(b) => push(ConstraintKind::Moment, &f.g1, Some(b.clone())),
                }
            }
        }
        Self {
            risk,
            set: ConstraintSet::new(constraints, risk.len()),
        }
    }
}

/// The Δ-contour constraints of every obstacle (what `sos`, `grid` and
/// `rrt-sos` plan with).
pub fn contour_constraints(scenario: &Scenario) -> ConstraintSet {
    Contours::of(scenario).set
}

/// Outside each obstacle with its parameters at their means (the `mean`
/// planner): outside one of its polynomials.
pub fn mean_obstacle_constraints(scenario: &Scenario) -> ConstraintSet {
    let means: Vec<f64> = scenario.params.iter().map(|p| p.dist.mean()).collect();
    let mut constraints = Vec::new();
    for (j, ob) in scenario.obstacles.iter().enumerate() {
        for (i, p) in ob.polys.iter().enumerate() {
            let mut g = p.scale(-1.0);
            for (k, m) in means.iter().enumerate() {
                g = g.fix(crate::poly::FIRST_PARAM + k, *m);
            }
            constraints.push(PathConstraint {
                obstacle: j,
                factor: i,
                kind: ConstraintKind::MeanObstacle,
                g,
                radius: None,
            });
        }
    }
    ConstraintSet::new(constraints, scenario.obstacles.len())
}

/// A constraint composed with the piece between knots `ta` and `tb` (or
/// with one of its cells), in local time σ ∈ [0, 1], as a function of the
/// piece's end points `u = x(ta)`, `v = x(tb)`:
/// `g(u + (v−u)τ, ta + (tb−ta)τ) = Σ_k c_k(u, v) σ^k` with `τ = τ(σ)` on
/// the cell's [`Span`]. The coefficients and their derivatives in the end
/// points are computed numerically for each `(u, v)`, by composing `g` and
/// `∂g/∂x1`, `∂g/∂x2` with the cell's line (`∂x/∂u = 1 − τ`, `∂x/∂v = τ`).
#[derive(Debug, Clone)]
pub struct PieceConstraint {
    /// `g`, `∂g/∂x1` and `∂g/∂x2`, shared by every cell.
    polys: Arc<[Poly; 3]>,
    /// The cell: the piece's local time on it is `τ(σ)`.
    span: Span,
    /// Time on the cell: `t = time[0] + time[1] σ`.
    time: [f64; 2],
    /// `g`'s total degree: the degree in σ of every composition.
    degree: usize,
}

/// `g` with its partial derivatives in `x1` and `x2`, as
/// [`PieceConstraint::on_span`] takes them.
pub fn with_position_gradient(g: &Poly) -> Arc<[Poly; 3]> {
    Arc::new([g.clone(), g.derivative(X1), g.derivative(X2)])
}

impl PieceConstraint {
    /// On part `span` of the piece `[ta, tb]` ([`Span`]: the piece's local
    /// time is `τ(σ)`, and σ ∈ [0, 1] is the part's).
    pub fn on_span(polys: Arc<[Poly; 3]>, ta: f64, tb: f64, span: Span) -> Self {
        let degree = polys[0].degree();
        Self {
            polys,
            span,
            time: span.line(ta, tb),
            degree,
        }
    }

    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The line `x(σ), t(σ)` of the cell for end points `u`, `v`.
    fn line(&self, u: [f64; 2], v: [f64; 2]) -> [UPoly; 3] {
        let on = |p: f64, q: f64| UPoly {
            c: self.span.line(p, q).to_vec(),
        };
        [
            on(u[0], v[0]),
            on(u[1], v[1]),
            UPoly {
                c: self.time.to_vec(),
            },
        ]
    }

    /// `p` composed with `line`, as `degree + 1` coefficients.
    fn along(&self, p: &Poly, line: &[UPoly; 3]) -> Vec<f64> {
        let mut c = compose_upoly(p, line).c;
        c.resize(self.degree + 1, 0.0);
        c
    }

    /// The univariate polynomial for end points `u`, `v`.
    pub fn eval(&self, u: [f64; 2], v: [f64; 2]) -> UPoly {
        UPoly {
            c: self.along(&self.polys[0], &self.line(u, v)),
        }
    }

    /// Jacobian rows `∂c_k/∂(u1, u2, v1, v2)`.
    pub fn jacobian(&self, u: [f64; 2], v: [f64; 2]) -> Vec<[f64; 4]> {
        let line = self.line(u, v);
        let d1 = self.along(&self.polys[1], &line);
        let d2 = self.along(&self.polys[2], &line);
        // ∂x/∂u = 1 − τ(σ) and ∂x/∂v = τ(σ), τ(σ) = a + bσ.
        let [a, b] = self.span.tau();
        let coef = |d: &[f64], k: usize, w0: f64, w1: f64| {
            w0 * d[k] + if k > 0 { w1 * d[k - 1] } else { 0.0 }
        };
        (0..=self.degree)
            .map(|k| {
                [
                    coef(&d1, k, 1.0 - a, -b),
                    coef(&d2, k, 1.0 - a, -b),
                    coef(&d1, k, a, b),
                    coef(&d2, k, a, b),
                ]
            })
            .collect()
    }
}
