//! Sequential convex programming for the non-convex problem (11)/(12).
//!
//! The contour constraints' coefficients are polynomial in the waypoints, so
//! each iteration linearises them around the current waypoints and solves a
//! convex program: exact path length (second-order cones), the linear limits,
//! an ∞-norm trust region, and each linearised constraint enforced for all
//! τ ∈ [0, 1] by a univariate SOS certificate ([`Enforcement::Sos`]) or only
//! at sample times ([`Enforcement::Samples`], the `grid` baseline). Violations
//! are allowed through penalised slacks (an exact ℓ1 penalty); a step is
//! accepted when the true merit — length plus penalty on the *exact* minimum
//! of each constraint polynomial on its piece — decreases enough relative to
//! the model's prediction and the exact violation does not grow (so a
//! feasible iterate stays feasible). Deterministic: no randomness anywhere.

use std::borrow::Cow;
use std::sync::Arc;

use super::cells::{equal_cell_scales, Cells};
use super::conic::{Conic, Row};
use super::constraint::{with_position_gradient, ConstraintSet, PieceConstraint};
use super::limits::{add_length_objective, add_linear_constraints, wvar};
use super::sos::add_interval_sos;
use crate::poly::{Poly, UPoly};
use crate::scenario::Scenario;
use crate::trajectory::{path_length, Trajectory};

/// How the constraints are enforced inside each piece.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Enforcement {
    /// For all τ ∈ [0, 1], by SOS (no time discretisation).
    Sos,
    /// Only at `K` equally spaced times per cell (end points included; a
    /// piece is one cell, or two where an obstacle has several polynomials).
    Samples(usize),
}

/// SCP settings; every field has a documented default.
#[derive(Debug, Clone)]
pub struct ScpSettings {
    /// Iteration limit (default 80).
    pub max_iterations: usize,
    /// Margin every normalised constraint must keep, `g/scale ≥ margin` (default 1e-5).
    pub margin: f64,
    /// Initial trust radius relative to the start–goal distance (default 0.3).
    pub trust_radius: f64,
    /// Initial ℓ1 penalty relative to the start–goal distance (default 100).
    pub penalty: f64,
    /// Penalty growth limit (default 1e3 × the initial penalty).
    pub max_penalty_growth: f64,
    /// Convergence tolerance, relative to the start–goal distance: on the
    /// step and on the predicted decrease of the merit (default 1e-6).
    pub tolerance: f64,
    /// A (cell, constraint) enters the convex subproblems once its
    /// normalised minimum on the piece drops below this (default 0.05).
    pub activity: f64,
}

impl Default for ScpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 80,
            margin: 1e-5,
            trust_radius: 0.3,
            penalty: 100.0,
            max_penalty_growth: 1e3,
            tolerance: 1e-6,
            activity: 0.05,
        }
    }
}

/// The planning problem at fixed knot times.
pub struct Problem<'a> {
    pub scenario: &'a Scenario,
    pub set: ConstraintSet,
    pub times: Vec<f64>,
    /// `g`, `∂g/∂x1` and `∂g/∂x2` of each constraint.
    polys: Vec<Arc<[Poly; 3]>>,
    /// `scales[c][m]`: the normalisation of constraint `m` on equal cell
    /// `c` (cell `c % q` of piece `c / q`, `q = set.cells`); cell `k` of a
    /// placed split shares half `k`'s.
    pub scales: Vec<Vec<f64>>,
    /// The equal cells (halves where the set has a choice) and the
    /// constraints on them.
    halves: Layout,
    /// Length scale: start–goal distance.
    pub length_scale: f64,
    /// Whether each path's cells are placed ([`Cells::place`]) rather than
    /// the equal halves (false at construction).
    pub placed_cells: bool,
}

/// Each constraint composed with each cell of one path (the halves, or
/// placed by [`Cells::place`]).
#[derive(Clone)]
pub struct Layout {
    /// `pieces[c][m]`: constraint `m` on cell `c` (cell `c % q` of piece
    /// `c / q`, `q = set.cells`, for `m`'s obstacle).
    pieces: Vec<Vec<PieceConstraint>>,
    /// `offsets[c][m]`: the moment bound's radius `r` of constraint `m` on cell `c` (else 0).
    offsets: Vec<Vec<f64>>,
}

/// The result of one SCP run.
#[derive(Debug, Clone)]
pub struct ScpOutcome {
    pub waypoints: Vec<[f64; 2]>,
    pub iterations: usize,
    /// Total normalised violation of the margin (0 when feasible).
    pub violation: f64,
    /// The (cell, constraint) with the largest violation.
    pub worst: Option<(usize, usize)>,
    pub converged: bool,
    pub solver_error: Option<String>,
    /// Stopped because the plan's time budget ran out.
    pub timed_out: bool,
}

impl<'a> Problem<'a> {
    pub fn new(
        scenario: &'a Scenario,
        set: ConstraintSet,
        times: Vec<f64>,
        init: &[[f64; 2]],
    ) -> Self {
        let polys: Vec<_> = set
            .constraints
            .iter()
            .map(|g| with_position_gradient(&g.g))
            .collect();
        let g = scenario.goal_point();
        let st = scenario.ego.start;
        let length_scale = ((g[0] - st[0]).powi(2) + (g[1] - st[1]).powi(2))
            .sqrt()
            .max(1e-6);
        let halves = layout_on(&set, &polys, &times, &Cells::equal(&set, times.len() - 1));
        let mut pb = Self {
            scenario,
            set,
            times,
            polys,
            halves,
            scales: Vec::new(),
            length_scale,
            placed_cells: false,
        };
        pb.normalise_at(init);
        pb
    }

    /// Sets each (cell, constraint)'s normalisation to the reciprocal of its
    /// polynomial's largest Chebyshev coefficient on the path `w` (1 where
    /// that is 0). The search normalises once, on the obstacle-free shortest
    /// path, so that the violations of its starts compare; a returned path is
    /// accepted under its own normalisation (on a path far from the one
    /// normalised at, a constraint's coefficients can be millions of times
    /// larger and the margin vanish against them).
    pub fn normalise_at(&mut self, w: &[[f64; 2]]) {
        self.scales = equal_cell_scales(&self.set, &self.trajectory(w));
    }

    /// The trajectory through `w` at the knot times.
    fn trajectory(&self, w: &[[f64; 2]]) -> Trajectory {
        Trajectory {
            times: self.times.clone(),
            waypoints: w.to_vec(),
        }
    }

    /// The cells of the path `w` (placed, or the halves, built once) and
    /// the constraints on them.
    pub fn layout(&self, w: &[[f64; 2]]) -> Cow<'_, Layout> {
        if self.placed_cells {
            let cells = Cells::place(&self.set, &self.trajectory(w), &self.scales);
            Cow::Owned(layout_on(&self.set, &self.polys, &self.times, &cells))
        } else {
            Cow::Borrowed(&self.halves)
        }
    }

    pub fn segments(&self) -> usize {
        self.times.len() - 1
    }

    /// The number of cells, `set.cells` per piece.
    pub fn n_cells(&self) -> usize {
        self.segments() * self.set.cells
    }

    /// The piece cell `c` belongs to.
    pub fn piece_of(&self, c: usize) -> usize {
        c / self.set.cells
    }

    /// The normalised constraint polynomial `m` on cell `c` of `lay` for waypoints `w`.
    pub fn local(&self, w: &[[f64; 2]], lay: &Layout, c: usize, m: usize) -> UPoly {
        let i = self.piece_of(c);
        let mut p = lay.pieces[c][m].eval(w[i], w[i + 1]);
        p.c[0] -= lay.offsets[c][m];
        let s = self.scales[c][m];
        UPoly::new(p.c.iter().map(|x| x * s).collect())
    }

    /// The number of constraints.
    pub fn n_constraints(&self) -> usize {
        self.set.constraints.len()
    }

    /// For each obstacle, the polynomial whose constraints are violated
    /// least on cell `i` at `w` (ties: the largest smallest minimum), that
    /// violation, and the polynomial's constraint of smallest minimum.
    pub fn chosen(
        &self,
        w: &[[f64; 2]],
        lay: &Layout,
        i: usize,
        enforcement: Enforcement,
        margin: f64,
    ) -> Vec<(usize, f64, usize)> {
        self.set
            .alternatives
            .iter()
            .map(|alts| {
                // (polynomial, violation, smallest minimum, its constraint)
                let mut best = (0, f64::INFINITY, f64::NEG_INFINITY, 0);
                for (a, ms) in alts.iter().enumerate() {
                    let (mut viol, mut worst) =
                        (0.0, (f64::INFINITY, ms.first().copied().unwrap_or(0)));
                    for &m in ms {
                        let v = self.local_min(w, lay, i, m, enforcement);
                        viol += (margin - v).max(0.0);
                        if v < worst.0 {
                            worst = (v, m);
                        }
                    }
                    if viol < best.1 || (viol == best.1 && worst.0 > best.2) {
                        best = (a, viol, worst.0, worst.1);
                    }
                }
                (best.0, best.1, best.3)
            })
            .collect()
    }

    /// The (cell, constraint) pairs whose normalised minimum is below `activity`.
    pub fn near_active(
        &self,
        w: &[[f64; 2]],
        lay: &Layout,
        enforcement: Enforcement,
        activity: f64,
    ) -> Vec<Vec<bool>> {
        (0..self.n_cells())
            .map(|i| {
                (0..self.n_constraints())
                    .map(|m| self.local_min(w, lay, i, m, enforcement) < activity)
                    .collect()
            })
            .collect()
    }

    /// Adds every pair violated at `w` to the working set; whether any was added.
    pub fn grow_working_set(
        &self,
        active: &mut [Vec<bool>],
        w: &[[f64; 2]],
        lay: &Layout,
        enforcement: Enforcement,
        margin: f64,
    ) -> bool {
        let mut grew = false;
        for (i, row) in active.iter_mut().enumerate() {
            for (m, a) in row.iter_mut().enumerate() {
                if !*a && self.local_min(w, lay, i, m, enforcement) < margin {
                    *a = true;
                    grew = true;
                }
            }
        }
        grew
    }

    /// Minimum of the normalised constraint `m` on cell `i`: exact for
    /// `Sos`, over the samples for `Samples`.
    pub fn local_min(
        &self,
        w: &[[f64; 2]],
        lay: &Layout,
        i: usize,
        m: usize,
        enforcement: Enforcement,
    ) -> f64 {
        let p = self.local(w, lay, i, m);
        match enforcement {
            Enforcement::Sos => p.min_on(0.0, 1.0).0,
            Enforcement::Samples(k) => sample_taus(k)
                .map(|t| p.eval(t))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Violation of the margin: per (cell, obstacle) the least over the
    /// obstacle's polynomials of the total violation of that polynomial's
    /// constraints (exact minimum over τ ∈ [0, 1] for `Sos`, the minimum
    /// over the samples for `Samples`), summed; and the (cell, constraint)
    /// with the largest violation; on `w`'s own cells.
    pub fn violation(
        &self,
        w: &[[f64; 2]],
        enforcement: Enforcement,
        margin: f64,
    ) -> (f64, Option<(usize, usize)>) {
        self.violation_on(w, &self.layout(w), enforcement, margin)
    }

    /// [`Self::violation`] on the cells of `lay`.
    pub fn violation_on(
        &self,
        w: &[[f64; 2]],
        lay: &Layout,
        enforcement: Enforcement,
        margin: f64,
    ) -> (f64, Option<(usize, usize)>) {
        let mut total = 0.0;
        let mut worst: Option<((usize, usize), f64)> = None;
        for i in 0..self.n_cells() {
            for (_, v, m) in self.chosen(w, lay, i, enforcement, margin) {
                if v <= 0.0 {
                    continue;
                }
                total += v;
                if worst.is_none_or(|(_, wv)| v > wv) {
                    worst = Some(((i, m), v));
                }
            }
        }
        (total, worst.map(|(k, _)| k))
    }
}

/// Each constraint of `set` (`polys`: with its gradient) composed with each
/// of `cells` of the pieces between knot `times`, and its radius there.
fn layout_on(
    set: &ConstraintSet,
    polys: &[Arc<[Poly; 3]>],
    times: &[f64],
    cells: &Cells,
) -> Layout {
    let q = cells.per_piece();
    let (mut pieces, mut offsets) = (Vec::new(), Vec::new());
    for c in 0..(times.len() - 1) * q {
        let (i, k) = (c / q, c % q);
        let (ta, tb) = (times[i], times[i + 1]);
        let (row, off): (Vec<_>, Vec<_>) = polys
            .iter()
            .zip(&set.constraints)
            .map(|(p, g)| {
                let span = cells.span(i, k, g.obstacle);
                let (sa, sb) = span.times(ta, tb);
                (
                    PieceConstraint::on_span(p.clone(), ta, tb, span),
                    g.offset(sa, sb),
                )
            })
            .unzip();
        pieces.push(row);
        offsets.push(off);
    }
    Layout { pieces, offsets }
}

fn sample_taus(k: usize) -> impl Iterator<Item = f64> {
    let k = k.max(2);
    (0..k).map(move |j| j as f64 / (k - 1) as f64)
}

/// The solution of one convex subproblem.
struct Step {
    waypoints: Vec<[f64; 2]>,
    /// The model's value at the solution: length plus penalised slack.
    model: f64,
    /// The slack the solution uses: the linearised violation it keeps.
    slack: f64,
    /// The slack the same constraints need at `wk` itself (no step).
    slack_now: f64,
}

impl Step {
    /// Whether the step leaves less than [`STALL_RATIO`] of the linearised
    /// violation at `wk`.
    fn reduces_violation(&self) -> bool {
        self.slack < STALL_RATIO * self.slack_now
    }
}

/// A path and its cells.
#[derive(Clone, Copy)]
struct Iterate<'x> {
    w: &'x [[f64; 2]],
    lay: &'x Layout,
}

/// One convex subproblem around the iterate `wk` on its cells.
fn subproblem(
    pb: &Problem,
    at: Iterate,
    rho: f64,
    mu: f64,
    enforcement: Enforcement,
    margin: f64,
    active: &[Vec<bool>],
) -> Result<Step, String> {
    let Iterate { w: wk, lay } = at;
    let s = pb.segments();
    let mut slack_now = 0.0;
    let mut conic = Conic::new();
    conic.add_vars(2 * (s + 1));
    add_linear_constraints(&mut conic, pb.scenario, &pb.times);
    add_length_objective(&mut conic, pb.scenario, &pb.times);
    for (i, wi) in wk.iter().enumerate().skip(1) {
        for a in 0..2 {
            conic.le(Row::new(vec![(wvar(i, a), 1.0)], wi[a] + rho));
            conic.le(Row::new(vec![(wvar(i, a), -1.0)], rho - wi[a]));
            // (shifted below to |δ| ≤ ρ)
        }
    }
    let m_count = pb.n_constraints();
    let n_cells = pb.n_cells();
    // One penalised slack `≥ 0` per constraint in the program.
    let mut slacks = Vec::new();
    for cell in 0..n_cells {
        let i = pb.piece_of(cell);
        let (u, v) = (wk[i], wk[i + 1]);
        let ids = [wvar(i, 0), wvar(i, 1), wvar(i + 1, 0), wvar(i + 1, 1)];
        let x0 = [u[0], u[1], v[0], v[1]];
        // Each obstacle is avoided through the polynomial least violated at wk.
        let mut chosen = vec![false; m_count];
        for (j, (a, _, _)) in pb
            .chosen(wk, lay, cell, enforcement, margin)
            .into_iter()
            .enumerate()
        {
            for &m in &pb.set.alternatives[j][a] {
                chosen[m] = true;
            }
        }
        for m in 0..m_count {
            if !active[cell][m] || !chosen[m] {
                continue;
            }
            let pc = &lay.pieces[cell][m];
            let sc = pb.scales[cell][m];
            slack_now += (margin - pb.local_min(wk, lay, cell, m, enforcement)).max(0.0);
            let mut p0 = pc.eval(u, v);
            p0.c[0] -= lay.offsets[cell][m];
            let jac = pc.jacobian(u, v);
            let slack = conic.add_vars(1);
            conic.q[slack] = mu;
            conic.le(Row::new(vec![(slack, -1.0)], 0.0));
            slacks.push(slack);
            // Coefficient k of the linearised, normalised constraint plus slack minus margin.
            let rows: Vec<Row> = (0..p0.c.len())
                .map(|k| {
                    let mut terms: Vec<(usize, f64)> = Vec::with_capacity(5);
                    let mut c = p0.c[k];
                    for d in 0..4 {
                        if jac[k][d] != 0.0 {
                            terms.push((ids[d], sc * jac[k][d]));
                            c -= jac[k][d] * x0[d];
                        }
                    }
                    let mut c = sc * c;
                    if k == 0 {
                        terms.push((slack, 1.0));
                        c -= margin;
                    }
                    Row::new(terms, c)
                })
                .collect();
            match enforcement {
                Enforcement::Sos => {
                    add_interval_sos(&mut conic, &rows);
                }
                Enforcement::Samples(kk) => {
                    for t in sample_taus(kk) {
                        // Σ_k row_k t^k ≥ 0  ⇔  −Σ a x ≤ Σ c t^k.
                        let mut terms: Vec<(usize, f64)> = Vec::new();
                        let mut c = 0.0;
                        for (k, r) in rows.iter().enumerate() {
                            let tk = t.powi(k as i32);
                            c += r.rhs * tk;
                            terms.extend(r.terms.iter().map(|&(j, a)| (j, -a * tk)));
                        }
                        conic.le(Row::new(terms, c));
                    }
                }
            }
        }
    }
    // Solve for the step δ = w − wk (well scaled whatever the coordinates).
    let offset: Vec<f64> = wk.iter().flat_map(|p| [p[0], p[1]]).collect();
    conic.shift(&offset);
    let cost_scale = mu.max(1.0);
    for c in conic.q.iter_mut() {
        *c /= cost_scale;
    }
    let mut sol = conic.solve_with_tolerance(200, 1e-7)?;
    sol.objective *= cost_scale;
    if !sol.ok() {
        return Err(format!("subproblem: {:?}", sol.status));
    }
    let w = (0..=s)
        .map(|i| [wk[i][0] + sol.x[wvar(i, 0)], wk[i][1] + sol.x[wvar(i, 1)]])
        .collect();
    let slack = slacks.iter().map(|&k| sol.x[k].max(0.0)).sum();
    Ok(Step {
        waypoints: w,
        model: sol.objective,
        slack,
        slack_now,
    })
}

/// A step reduces the linearised violation when it leaves less than this
/// share of it; at a stationary point (or a step that does not reduce it)
/// of an iterate that still violates a constraint, the penalty grows only if
/// a program at the largest penalty reduces it (see [`run`]).
const STALL_RATIO: f64 = 0.9;

/// Relative precision of a subproblem's optimal value (the conic solve's
/// tolerance is 1e-7; this leaves a hundredfold allowance).
const MODEL_PRECISION: f64 = 1e-5;

/// Whether the linearised violation at `w` can fall below [`STALL_RATIO`]
/// of itself within the trust radius `rho`: the subproblem solved at the
/// largest penalty, where length hardly counts. When it cannot, `w` is a
/// stationary point of the violation itself (locally infeasible).
fn violation_reducible(
    pb: &Problem,
    at: Iterate,
    rho: f64,
    mu_max: f64,
    enforcement: Enforcement,
    margin: f64,
    active: &[Vec<bool>],
) -> bool {
    // A failed solve says nothing about the violation: the penalty grows
    // (up to its limit) as it did before the probe.
    subproblem(pb, at, rho, mu_max, enforcement, margin, active)
        .map_or(true, |step| step.reduces_violation())
}

/// Runs SCP from `init` (which must satisfy the linear constraints).
///
/// The exact ℓ1 penalty grows tenfold at each stationary point that still
/// violates a constraint, up to `max_penalty_growth`, as long as a
/// subproblem at the largest penalty can reduce the linearised violation
/// ([`violation_reducible`]). When it cannot, the iterate is stationary for
/// the violation itself, and the run reports it (`converged`, violation > 0)
/// instead of spending its iterations. The same test is made, and the
/// penalty grown, wherever a step of an infeasible iterate does not reduce
/// the linearised violation below [`STALL_RATIO`] of itself (steering: such
/// a step only trades length against violation). (A high-degree constraint, normalised,
/// is shallow inside its contour, so one growth may not be enough to leave
/// it: the violation left after a growth does not say the start is stuck.)
pub fn run(
    pb: &Problem,
    init: Vec<[f64; 2]>,
    enforcement: Enforcement,
    set: &ScpSettings,
    deadline: Option<std::time::Instant>,
) -> ScpOutcome {
    let l = pb.length_scale;
    let mut timed_out = false;
    let margin = set.margin;
    let mut w = init;
    let mut mu = set.penalty * l;
    let mu_max = mu * set.max_penalty_growth;
    let mut rho = set.trust_radius * l;
    let tol = set.tolerance * l;
    let mut lay = pb.layout(&w);
    let mut viol = pb.violation_on(&w, &lay, enforcement, margin).0;
    let mut phi = path_length(&w) + mu * viol;
    let mut converged = false;
    let mut solver_error = None;
    let mut failures = 0;
    let mut it = 0;
    // Working set: constraints near activity at the current iterate; grows
    // when a trial step violates one left out (acceptance always uses all).
    let mut active = pb.near_active(&w, &lay, enforcement, set.activity);
    while it < set.max_iterations {
        if super::out_of_time(deadline) {
            timed_out = true;
            break;
        }
        it += 1;
        let (w_new, model, stalled) = match subproblem(
            pb,
            Iterate { w: &w, lay: &lay },
            rho,
            mu,
            enforcement,
            margin,
            &active,
        ) {
            Ok(step) => {
                let stalled = step.slack_now > 0.0 && !step.reduces_violation();
                (step.waypoints, step.model, stalled)
            }
            Err(e) => {
                failures += 1;
                rho *= 0.5;
                if failures > 6 || rho < tol {
                    solver_error = Some(e);
                    break;
                }
                continue;
            }
        };
        failures = 0;
        // Steering: a step that leaves the linearised violation of an
        // infeasible iterate as it is only trades length against it, so the
        // iterate is treated as stationary instead: the penalty grows if a
        // program at the largest penalty can reduce the violation at all,
        // and otherwise the iterate is locally infeasible.
        let mut stationary_point = viol > 0.0 && stalled && mu < mu_max;
        if !stationary_point {
            let pred = phi - model;
            let step = w_new
                .iter()
                .zip(&w)
                .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
                .fold(0.0, f64::max);
            // The trial path is judged on its own cells.
            let lay_new = pb.layout(&w_new);
            let viol_new = pb.violation_on(&w_new, &lay_new, enforcement, margin).0;
            let phi_new = path_length(&w_new) + mu * viol_new;
            let actual = phi - phi_new;
            // The violation never grows: a shorter path that goes deeper into a
            // contour is not a better one, whatever the penalty says (normalised
            // by its largest coefficient, a high-degree constraint is shallow
            // inside its contour, and a deep entry can cost less penalty than
            // the length it saves). A feasible iterate thus stays feasible.
            let monotone = viol_new <= viol;
            // The model's value is only as precise as the conic solve, which
            // is relative to it (and to the penalised slacks, each as small as
            // the solver's tolerance): a predicted decrease within that
            // precision is no decrease.
            let resolution = (set.tolerance * l).max(MODEL_PRECISION * phi);
            stationary_point = pred <= resolution || step <= tol;
            if stationary_point || !monotone {
                if !stationary_point {
                    // A step that adds violation: rejected like a poor one.
                    if pb.grow_working_set(&mut active, &w_new, &lay_new, enforcement, margin) {
                        continue;
                    }
                    rho *= 0.3;
                    if rho >= tol {
                        continue;
                    }
                    stationary_point = true;
                } else if actual > 0.0 && monotone {
                    w = w_new;
                    lay = lay_new;
                    viol = viol_new;
                }
            } else {
                let ratio = actual / pred;
                if ratio <= 0.1
                    && pb.grow_working_set(&mut active, &w_new, &lay_new, enforcement, margin)
                {
                    continue;
                }
                if ratio > 0.1 {
                    w = w_new;
                    lay = lay_new;
                    viol = viol_new;
                    phi = phi_new;
                    let near = pb.near_active(&w, &lay, enforcement, set.activity);
                    for (a, n) in active.iter_mut().zip(near) {
                        for (x, y) in a.iter_mut().zip(n) {
                            *x |= y;
                        }
                    }
                    if ratio > 0.75 && step > 0.9 * rho {
                        rho *= 2.0;
                    }
                } else {
                    rho *= 0.3;
                    stationary_point = rho < tol;
                }
            }
        }
        if stationary_point {
            let settled = viol == 0.0 || mu >= mu_max || {
                it += 1;
                let probe = set.trust_radius * l;
                !violation_reducible(
                    pb,
                    Iterate { w: &w, lay: &lay },
                    probe,
                    mu_max,
                    enforcement,
                    margin,
                    &active,
                )
            };
            if settled {
                converged = true;
                break;
            }
            mu *= 10.0;
            rho = rho.max(set.trust_radius * l * 0.1);
            phi = path_length(&w) + mu * viol;
        }
    }
    let (violation, worst) = pb.violation(&w, enforcement, margin);
    ScpOutcome {
        waypoints: w,
        iterations: it,
        violation,
        worst,
        converged,
        solver_error,
        timed_out,
    }
}

/// The point of the linear constraints nearest (ℓ1) to `target`, or `None`
/// when the limits themselves are infeasible.
pub fn project_to_limits(
    sc: &Scenario,
    times: &[f64],
    target: &[[f64; 2]],
) -> Result<Vec<[f64; 2]>, String> {
    let s = times.len() - 1;
    let mut conic = Conic::new();
    conic.add_vars(2 * (s + 1));
    add_linear_constraints(&mut conic, sc, times);
    let flat: Vec<f64> = target.iter().flat_map(|p| [p[0], p[1]]).collect();
    if conic.satisfied(&flat, 1e-12) {
        return Ok(target.to_vec());
    }
    let e0 = conic.add_vars(2 * (s + 1));
    for i in 0..=s {
        for a in 0..2 {
            let e = e0 + wvar(i, a);
            conic.q[e] = 1.0;
            conic.le(Row::new(vec![(wvar(i, a), 1.0), (e, -1.0)], target[i][a]));
            conic.le(Row::new(vec![(wvar(i, a), -1.0), (e, -1.0)], -target[i][a]));
        }
    }
    solve_waypoints(&conic, s)
}

/// The shortest path under the linear limits alone (no obstacles).
pub fn shortest_without_obstacles(sc: &Scenario, times: &[f64]) -> Result<Vec<[f64; 2]>, String> {
    let s = times.len() - 1;
    let mut conic = Conic::new();
    conic.add_vars(2 * (s + 1));
    add_linear_constraints(&mut conic, sc, times);
    add_length_objective(&mut conic, sc, times);
    solve_waypoints(&conic, s)
}

/// Solves a program whose first variables are the waypoints `w_0 … w_s`.
fn solve_waypoints(conic: &Conic, s: usize) -> Result<Vec<[f64; 2]>, String> {
    let sol = conic.solve(200)?;
    if !sol.ok() {
        return Err(format!("{:?}", sol.status));
    }
    Ok((0..=s)
        .map(|i| [sol.x[wvar(i, 0)], sol.x[wvar(i, 1)]])
        .collect())
}
