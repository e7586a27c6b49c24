//! A trajectory compiled against a scenario's obstacles for fast exact
//! collision tests, one sampled parameter vector η at a time.
//!
//! On piece `i` (local time τ ∈ [0, 1]) obstacle `j` is met iff
//! `p_ij(τ) = P_j(x(τ), t(τ), η) ≥ 0` for some τ. Substituting the piece's
//! linear `x1(τ), x2(τ), t(τ)` once gives `p_ij(τ) = Σ_k c_ijk(η) τ^k` with
//! every `c_ijk` a small polynomial in η. These are stored over the
//! obstacle's own list of η-monomials as a dense table
//! `c_ijk(η) = Σ_m A_jmki · η^m`, one row over all `(k, i)` per monomial,
//! so one sample costs one evaluation of the monomials (each a flat list of
//! power-table indices, see `basis`) and one multiply-add per monomial and
//! coefficient.

use serde::{Deserialize, Serialize};

use super::basis::{BasisBuilder, MonomialBasis};
use super::contact::{first_nonneg_unit, meets_unit, quadratic_meets};
use super::MonteCarloError;
use crate::poly::{Poly, UPoly, FIRST_PARAM, T, X1, X2};
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use crate::uncertainty::Distribution;

/// Where a trajectory first meets an obstacle for one η.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Collision {
    /// Index of the piece (0-based).
    pub piece: usize,
    /// Local time on the piece, in [0, 1].
    pub tau: f64,
    /// Absolute time `t_i + τ (t_{i+1} − t_i)`.
    pub time: f64,
}

/// One obstacle on every piece:
/// `c_ijk(η) = Σ_m coef[(m·(D + 1) + k)·S + i] · mono[monomials[m]]`.
#[derive(Debug, Clone, PartialEq)]
struct CompiledObstacle {
    /// Highest power of τ on any piece.
    degree: usize,
    /// Indices into the shared monomial basis.
    monomials: Vec<usize>,
    coef: Vec<f64>,
}

/// Scratch space for one worker: the sampled η, its monomials and the
/// coefficients of one obstacle on every piece. Reused across samples.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) eta: Vec<f64>,
    powers: Vec<f64>,
    mono: Vec<f64>,
    /// `coeffs[k·S + i]`: coefficient of τ^k on piece i of the current obstacle.
    pub(crate) coeffs: Vec<f64>,
    gather: Vec<f64>,
    upoly: UPoly,
    /// The coefficients of every polynomial of a multi-polynomial obstacle.
    multi: Vec<f64>,
    cands: Vec<f64>,
}

/// A trajectory compiled against every obstacle of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledTrajectory {
    times: Vec<f64>,
    dists: Vec<Distribution>,
    basis: MonomialBasis,
    /// One entry per obstacle polynomial.
    factors: Vec<CompiledObstacle>,
    /// The polynomials of obstacle `j`: `factors[groups[j].clone()]` (the
    /// obstacle is where all are ≥ 0).
    groups: Vec<std::ops::Range<usize>>,
}

impl CompiledTrajectory {
    /// Compiles `traj` against the obstacles of `scenario`. The trajectory
    /// needs one strictly increasing, finite time per finite waypoint (at
    /// least two), and the obstacles must be polynomials over
    /// `x1, x2, t` and the scenario's parameters.
    pub fn new(scenario: &Scenario, traj: &Trajectory) -> Result<Self, MonteCarloError> {
        traj.check()?;
        check_scenario(scenario)?;
        let n_params = scenario.params.len();
        let s = traj.pieces();
        let mut builder = BasisBuilder::new(n_params);
        let mut factors = Vec::with_capacity(scenario.obstacles.len());
        let mut groups = Vec::with_capacity(scenario.obstacles.len());
        for o in &scenario.obstacles {
            let first = factors.len();
            for p in &o.polys {
                factors.push(compile_obstacle(p, traj, n_params, s, &mut builder));
            }
            groups.push(first..factors.len());
        }
        Ok(Self {
            times: traj.times.clone(),
            dists: scenario.dists(),
            basis: builder.build(),
            factors,
            groups,
        })
    }

    /// Number of pieces.
    pub fn pieces(&self) -> usize {
        self.times.len() - 1
    }

    /// Number of obstacles.
    pub fn obstacles(&self) -> usize {
        self.groups.len()
    }

    /// The single compiled polynomial of obstacle `j`, if it has only one.
    #[inline]
    pub(crate) fn single(&self, j: usize) -> Option<usize> {
        let g = &self.groups[j];
        (g.len() == 1).then_some(g.start)
    }

    /// Number of parameters η (the length of every `eta`).
    pub fn params(&self) -> usize {
        self.dists.len()
    }

    /// The parameters' distributions, in `scenario.params` order.
    pub fn dists(&self) -> &[Distribution] {
        &self.dists
    }

    /// The knot times `t_0 … t_s`.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Highest power of τ of obstacle `j` on any piece.
    pub fn degree(&self, j: usize) -> Option<usize> {
        let g = self.groups.get(j)?;
        self.factors[g.clone()].iter().map(|o| o.degree).max()
    }

    /// Scratch space sized for this trajectory (one per thread).
    pub fn workspace(&self) -> Workspace {
        let s = self.pieces();
        let max_coeffs = self
            .factors
            .iter()
            .map(|o| (o.degree + 1) * s)
            .max()
            .unwrap_or(0);
        let max_degree = self.factors.iter().map(|o| o.degree).max().unwrap_or(0);
        let max_multi = self
            .groups
            .iter()
            .map(|g| {
                self.factors[g.clone()]
                    .iter()
                    .map(|o| (o.degree + 1) * s)
                    .sum::<usize>()
            })
            .max()
            .unwrap_or(0);
        Workspace {
            eta: vec![0.0; self.params()],
            powers: vec![0.0; self.basis.n_powers()],
            mono: vec![0.0; self.basis.len()],
            coeffs: vec![0.0; max_coeffs],
            gather: vec![0.0; max_degree + 1],
            upoly: UPoly {
                c: Vec::with_capacity(max_degree + 1),
            },
            multi: vec![0.0; max_multi],
            cands: Vec::new(),
        }
    }

    /// The first collision of the trajectory with obstacle `obstacle` for
    /// the parameter values `eta` (in `scenario.params` order): the first
    /// piece on which `P(x(τ), t(τ), η) ≥ 0` somewhere, and the first such τ.
    pub fn first_collision(
        &self,
        obstacle: usize,
        eta: &[f64],
    ) -> Result<Option<Collision>, MonteCarloError> {
        let mut ws = self.workspace();
        self.first_collision_with(obstacle, eta, &mut ws)
    }

    /// [`Self::first_collision`] with caller-owned scratch space (no allocation
    /// for obstacles of degree ≤ 2 in τ).
    pub fn first_collision_with(
        &self,
        obstacle: usize,
        eta: &[f64],
        ws: &mut Workspace,
    ) -> Result<Option<Collision>, MonteCarloError> {
        if obstacle >= self.obstacles() {
            return Err(MonteCarloError::ObstacleIndex {
                index: obstacle,
                count: self.obstacles(),
            });
        }
        self.load_eta(eta, ws)?;
        Ok(self.first_on_loaded(obstacle, ws))
    }

    /// For every obstacle, its first collision for `eta`, or `None`.
    pub fn first_collisions(&self, eta: &[f64]) -> Result<Vec<Option<Collision>>, MonteCarloError> {
        let mut ws = self.workspace();
        let mut out = vec![None; self.obstacles()];
        self.first_collisions_with(eta, &mut ws, &mut out)?;
        Ok(out)
    }

    /// [`Self::first_collisions`] into `out` (one entry per obstacle) with
    /// caller-owned scratch space.
    pub fn first_collisions_with(
        &self,
        eta: &[f64],
        ws: &mut Workspace,
        out: &mut [Option<Collision>],
    ) -> Result<(), MonteCarloError> {
        if out.len() != self.obstacles() {
            return Err(MonteCarloError::ObstacleIndex {
                index: out.len(),
                count: self.obstacles(),
            });
        }
        self.load_eta(eta, ws)?;
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.first_on_loaded(j, ws);
        }
        Ok(())
    }

    /// Copies `eta` into the workspace and evaluates its monomials.
    fn load_eta(&self, eta: &[f64], ws: &mut Workspace) -> Result<(), MonteCarloError> {
        if eta.len() != self.params() {
            return Err(MonteCarloError::EtaLength {
                expected: self.params(),
                found: eta.len(),
            });
        }
        ws.eta.copy_from_slice(eta);
        self.eval_monomials(ws);
        Ok(())
    }

    /// Evaluates the monomials of the η already in `ws.eta`.
    #[inline]
    pub(crate) fn eval_monomials(&self, ws: &mut Workspace) {
        self.basis.eval(&ws.eta, &mut ws.powers, &mut ws.mono);
    }

    /// Fills `ws.coeffs` with the τ-coefficients of compiled polynomial `j`
    /// on every piece for the loaded η; returns the degree.
    #[inline]
    pub(crate) fn eval_coeffs(&self, j: usize, ws: &mut Workspace) -> usize {
        let o = &self.factors[j];
        let len = (o.degree + 1) * self.pieces();
        let out = &mut ws.coeffs[..len];
        // One multiply-add over all (k, i) per monomial.
        let mut rows = o.coef.chunks_exact(len).zip(&o.monomials);
        match rows.next() {
            Some((row, &g)) => {
                let mu = ws.mono[g];
                for (c, a) in out.iter_mut().zip(row) {
                    *c = a * mu;
                }
            }
            None => out.fill(0.0),
        }
        for (row, &g) in rows {
            let mu = ws.mono[g];
            for (c, a) in out.iter_mut().zip(row) {
                *c += a * mu;
            }
        }
        o.degree
    }

    /// Whether piece `i` meets the obstacle whose coefficients are loaded
    /// (degree `degree`), decided exactly.
    #[inline]
    pub(crate) fn piece_meets(&self, i: usize, degree: usize, ws: &mut Workspace) -> bool {
        let s = self.pieces();
        let c = &ws.coeffs;
        match degree {
            0 => c[i] >= 0.0,
            1 => quadratic_meets(c[i], c[s + i], 0.0),
            2 => quadratic_meets(c[i], c[s + i], c[2 * s + i]),
            _ => {
                for k in 0..=degree {
                    ws.gather[k] = c[k * s + i];
                }
                meets_unit(&ws.gather[..=degree], &mut ws.upoly)
            }
        }
    }

    /// Whether any piece meets the obstacle whose coefficients are loaded;
    /// for degree 2 one branch-free pass over the pieces.
    #[inline]
    pub(crate) fn any_piece_meets(&self, degree: usize, ws: &mut Workspace) -> bool {
        let s = self.pieces();
        if degree == 2 {
            let (c0, rest) = ws.coeffs[..3 * s].split_at(s);
            let (c1, c2) = rest.split_at(s);
            let mut any = false;
            for ((&a, &b), &c) in c0.iter().zip(c1).zip(c2) {
                any |= quadratic_meets(a, b, c);
            }
            any
        } else {
            (0..s).any(|i| self.piece_meets(i, degree, ws))
        }
    }

    /// `p_i(τ)` of the loaded obstacle (degree `degree`) on piece `i`, by Horner.
    #[inline]
    pub(crate) fn piece_value(&self, i: usize, degree: usize, tau: f64, ws: &Workspace) -> f64 {
        let s = self.pieces();
        (0..=degree)
            .rev()
            .fold(0.0, |acc, k| acc * tau + ws.coeffs[k * s + i])
    }

    /// The first collision with obstacle `j` for the loaded η.
    fn first_on_loaded(&self, j: usize, ws: &mut Workspace) -> Option<Collision> {
        let (t0s, s) = (&self.times, self.pieces());
        let at = |i: usize, tau: f64| Collision {
            piece: i,
            tau,
            time: t0s[i] + tau * (t0s[i + 1] - t0s[i]),
        };
        let Some(f) = self.single(j) else {
            self.load_group(j, ws);
            return (0..s).find_map(|i| self.group_first(j, i, ws).map(|tau| at(i, tau)));
        };
        let degree = self.eval_coeffs(f, ws);
        if !self.any_piece_meets(degree, ws) {
            return None;
        }
        for i in 0..s {
            if !self.piece_meets(i, degree, ws) {
                continue;
            }
            for k in 0..=degree {
                ws.gather[k] = ws.coeffs[k * s + i];
            }
            let Workspace { gather, upoly, .. } = ws;
            if let Some(tau) = first_nonneg_unit(&gather[..=degree], upoly) {
                return Some(at(i, tau));
            }
        }
        None
    }

    /// Loads the coefficients of every polynomial of obstacle `j` into
    /// `ws.multi`, one block of `(degree + 1) · S` per polynomial.
    pub(crate) fn load_group(&self, j: usize, ws: &mut Workspace) {
        let mut at = 0;
        for f in self.groups[j].clone() {
            let len = (self.eval_coeffs(f, ws) + 1) * self.pieces();
            ws.multi[at..at + len].copy_from_slice(&ws.coeffs[..len]);
            at += len;
        }
    }

    /// The value of every loaded polynomial of obstacle `j` on piece `i` at
    /// `tau` is ≥ 0 (the point is in the obstacle).
    #[inline]
    pub(crate) fn group_contains(&self, j: usize, i: usize, tau: f64, ws: &Workspace) -> bool {
        let s = self.pieces();
        let mut at = 0;
        for f in self.groups[j].clone() {
            let d = self.factors[f].degree;
            let c = &ws.multi[at..at + (d + 1) * s];
            if (0..=d).rev().fold(0.0, |acc, k| acc * tau + c[k * s + i]) < 0.0 {
                return false;
            }
            at += (d + 1) * s;
        }
        true
    }

    /// The first `τ ∈ [0, 1]` of piece `i` inside the loaded obstacle `j`
    /// (every polynomial ≥ 0), decided exactly: for polynomials linear in
    /// τ the intersection of their intervals; otherwise the end points, the
    /// real roots of every polynomial and the points between them.
    pub(crate) fn group_first(&self, j: usize, i: usize, ws: &mut Workspace) -> Option<f64> {
        let s = self.pieces();
        let group = self.groups[j].clone();
        if self.factors[group.clone()].iter().all(|o| o.degree <= 1) {
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            let mut at = 0;
            for f in group {
                let d = self.factors[f].degree;
                let c0 = ws.multi[at + i];
                let c1 = if d == 1 { ws.multi[at + s + i] } else { 0.0 };
                at += (d + 1) * s;
                if c1 == 0.0 {
                    if c0 < 0.0 {
                        return None;
                    }
                } else if c1 > 0.0 {
                    lo = lo.max(-c0 / c1);
                } else {
                    hi = hi.min(-c0 / c1);
                }
            }
            return (lo <= hi).then_some(lo);
        }
        let mut cands = std::mem::take(&mut ws.cands);
        cands.clear();
        cands.extend([0.0, 1.0]);
        let mut at = 0;
        for f in group {
            let d = self.factors[f].degree;
            let p = UPoly::new((0..=d).map(|k| ws.multi[at + k * s + i]).collect());
            p.roots_into(0.0, 1.0, &mut cands);
            at += (d + 1) * s;
        }
        cands.sort_unstable_by(f64::total_cmp);
        cands.dedup();
        let mut first = None;
        for (k, &c) in cands.iter().enumerate() {
            if self.group_contains(j, i, c, ws) {
                first = Some(c);
                break;
            }
            if let Some(&next) = cands.get(k + 1) {
                let m = 0.5 * (c + next);
                if self.group_contains(j, i, m, ws) {
                    first = Some(m);
                    break;
                }
            }
        }
        ws.cands = cands;
        first
    }
}

/// Substitutes piece `i`'s linear functions of τ (carried by variable 0) for
/// `x1, x2, t` in `P`, and tabulates the coefficients of τ^k over η-monomials.
fn compile_obstacle(
    p: &Poly,
    traj: &Trajectory,
    n_params: usize,
    s: usize,
    builder: &mut BasisBuilder,
) -> CompiledObstacle {
    let nvars = p.nvars();
    let linear = |a: f64, b: f64| Poly::constant(nvars, a).add(&Poly::var(nvars, X1).scale(b));
    // per_piece[i][k] = list of (monomial, coefficient).
    let mut per_piece: Vec<Vec<Vec<(usize, f64)>>> = Vec::with_capacity(s);
    let mut exps = vec![0u8; n_params];
    for i in 0..s {
        let (a, b) = (traj.waypoints[i], traj.waypoints[i + 1]);
        let (t0, t1) = (traj.times[i], traj.times[i + 1]);
        let mut subs: Vec<Poly> = (0..nvars).map(|v| Poly::var(nvars, v)).collect();
        subs[X1] = linear(a[0], b[0] - a[0]);
        subs[X2] = linear(a[1], b[1] - a[1]);
        subs[T] = linear(t0, t1 - t0);
        let composed = p.compose(&subs);
        let by_power = composed.coefficients_in(X1);
        let mut rows = Vec::with_capacity(by_power.len());
        for ck in &by_power {
            let mut row = Vec::with_capacity(ck.n_terms());
            for (e, c) in ck.terms() {
                exps.copy_from_slice(&e[FIRST_PARAM..]);
                row.push((builder.intern(&exps), c));
            }
            rows.push(row);
        }
        per_piece.push(rows);
    }
    let degree = per_piece
        .iter()
        .map(|rows| rows.len().saturating_sub(1))
        .max()
        .unwrap_or(0);
    let mut monomials: Vec<usize> = per_piece
        .iter()
        .flatten()
        .flatten()
        .map(|&(m, _)| m)
        .collect();
    monomials.sort_unstable();
    monomials.dedup();
    let mut coef = vec![0.0; (degree + 1) * monomials.len() * s];
    for (i, rows) in per_piece.iter().enumerate() {
        for (k, row) in rows.iter().enumerate() {
            for &(g, c) in row {
                let m = monomials.partition_point(|&x| x < g);
                coef[(m * (degree + 1) + k) * s + i] += c;
            }
        }
    }
    CompiledObstacle {
        degree,
        monomials,
        coef,
    }
}

fn check_scenario(scenario: &Scenario) -> Result<(), MonteCarloError> {
    let nvars = FIRST_PARAM + scenario.params.len();
    for o in &scenario.obstacles {
        if o.nvars() != nvars {
            return Err(MonteCarloError::Scenario {
                problem: format!(
                    "obstacle '{}' is a polynomial in {} variables: expected x1, x2, t and the {} parameters ({nvars})",
                    o.name,
                    o.nvars(),
                    scenario.params.len()
                ),
            });
        }
    }
    for p in &scenario.params {
        if let Some(problem) = p.dist.problems().into_iter().next() {
            return Err(MonteCarloError::Scenario {
                problem: format!("parameter '{}': {problem}", p.name),
            });
        }
    }
    Ok(())
}
