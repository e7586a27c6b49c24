//! Risk-bounded trajectory planners (seed §5, eq. (11)–(12) with the pieces
//! of eq. (6)), behind one interface: [`plan`] with a [`PlannerKind`].
//!
//! - `sos`: sequential convex programming ([`scp`]) with every contour
//!   constraint enforced on every piece for all t by univariate SOS
//!   ([`sos`]), solved with Clarabel ([`conic`]);
//! - `mean`: the same optimisation around the mean obstacles (no risk bound);
//! - `grid`: the contour constraints only at K sample times per cell (the
//!   usual shortcut; what it misses between samples shows in its certificate).
//!
//! Whatever the planner, the returned trajectory is certified against the
//! Δ-contour constraints ([`certificate`]) and gets the status `Certified`
//! only if both independent checks pass and it keeps every limit of the
//! scenario ([`limits::check`]). [`verify::verify`] re-checks a saved plan.

pub mod allocation;
pub mod cells;
pub mod certificate;
mod certify;
pub mod conic;
pub mod constraint;
pub mod limits;
mod plan;
pub mod risk_along;
pub mod rrt;
pub mod scp;
pub mod sos;
pub mod verify;

use std::time::{Duration, Instant};

pub use certificate::{certify, verify, Certificate, Verification};
pub use certify::{certify_trajectory, EXTERNAL};
pub use constraint::{
    contour_constraints, mean_obstacle_constraints, ConstraintKind, ConstraintSet, Contours,
    PathConstraint,
};
pub use plan::*;
pub use scp::{Enforcement, ScpSettings};

use crate::poly::{Poly, UPoly, T, X1, X2};
use crate::scenario::{Allocation, Goal, Scenario};
use crate::trajectory::{path_length, Trajectory};

/// The planners.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerKind {
    Sos,
    RrtSos,
    Mean,
    Grid,
}

impl PlannerKind {
    pub const ALL: [PlannerKind; 4] = [
        PlannerKind::Sos,
        PlannerKind::RrtSos,
        PlannerKind::Mean,
        PlannerKind::Grid,
    ];

    pub fn as_str(&self) -> &'static str {
        match self {
            PlannerKind::Sos => "sos",
            PlannerKind::RrtSos => "rrt-sos",
            PlannerKind::Mean => "mean",
            PlannerKind::Grid => "grid",
        }
    }

    /// Whether the planner certifies its plans against the Δ-contours:
    /// `sos` and `rrt-sos`; `mean` and `grid` are baselines.
    pub fn certifies(&self) -> bool {
        matches!(self, PlannerKind::Sos | PlannerKind::RrtSos)
    }

    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

/// Planner options; every field has a documented default.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    pub scp: ScpSettings,
    /// Sample times per cell for `grid` (default 5; a piece has one or two cells).
    pub grid_samples: usize,
    /// Starts still tried after the first one that converges feasible
    /// (default 0: the starts are ordered by their exact violation, most
    /// promising first; raise it to trade time for shorter paths).
    pub extra_starts: usize,
    /// Settings of `rrt-sos`.
    pub rrt: rrt::RrtSettings,
    /// Wall-clock budget of one plan (default 60 s), checked before every
    /// SCP iteration and start and every RRT sample. When it runs out the
    /// search stops; the best trajectory so far is certified as usual, and
    /// unless it is `Certified` the status is `TimeLimit` (the best
    /// trajectory from SCP, none from `rrt-sos`). The final certificate
    /// (one SDP) runs after the budget.
    pub time_limit: Duration,
    /// An initial guess tried before the deterministic starts (SCP
    /// planners): typically the previous plan of a replanning ego. It is
    /// resampled at the plan's knot times ([`shifted_guess`]) and projected
    /// onto the linear limits; the other starts follow as usual.
    pub warm_start: Option<Trajectory>,
    /// Under `allocation = "total"`, let `sos` choose the Δ_j by iterative
    /// risk allocation ([`allocation`]; default true). False keeps the even
    /// split of the scenario's rule.
    pub reallocate: bool,
}

/// Default of [`PlanOptions::time_limit`].
pub const DEFAULT_TIME_LIMIT: Duration = Duration::from_secs(60);

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            scp: ScpSettings::default(),
            grid_samples: 5,
            rrt: rrt::RrtSettings::default(),
            extra_starts: 0,
            time_limit: DEFAULT_TIME_LIMIT,
            warm_start: None,
            reallocate: true,
        }
    }
}

/// Plans with the chosen planner on the scenario's Δ and number of pieces;
/// under `allocation = "total"`, `sos` then chooses the Δ_j
/// ([`PlanOptions::reallocate`]).
pub fn plan(sc: &Scenario, kind: PlannerKind, opts: &PlanOptions) -> Plan {
    plan::count_plan();
    let t = Instant::now();
    // A budget too large for `Instant` is no budget.
    let deadline = t.checked_add(opts.time_limit);
    let mut p = plan_once(sc, kind, opts, deadline);
    if kind == PlannerKind::Sos && opts.reallocate && sc.planner.allocation == Allocation::Total {
        p = allocation::reallocate(sc, p, opts, |at, o| plan_once(at, kind, o, deadline));
    }
    p.solve_time_s = t.elapsed().as_secs_f64();
    p
}

/// One plan at the scenario's own Δ_j.
fn plan_once(
    sc: &Scenario,
    kind: PlannerKind,
    opts: &PlanOptions,
    deadline: Option<Instant>,
) -> Plan {
    let contours = Contours::of(sc);
    let scp_plan = |constraints, enforcement| {
        plan_scp(
            sc,
            &contours,
            kind.as_str(),
            constraints,
            enforcement,
            opts,
            deadline,
        )
    };
    match scp_acceptance(sc, &contours, kind, opts) {
        Some((constraints, enforcement)) => scp_plan(constraints, enforcement),
        None => plan_rrt(sc, &contours, opts, deadline),
    }
}

/// The constraints and their enforcement an SCP planner optimises with and
/// accepts its trajectory on (`None` for `rrt-sos`, which is not SCP).
pub(crate) fn scp_acceptance(
    sc: &Scenario,
    contours: &Contours,
    kind: PlannerKind,
    opts: &PlanOptions,
) -> Option<(ConstraintSet, Enforcement)> {
    match kind {
        PlannerKind::Sos => Some((contours.set.clone(), Enforcement::Sos)),
        PlannerKind::RrtSos => None,
        PlannerKind::Mean => Some((mean_obstacle_constraints(sc), Enforcement::Sos)),
        PlannerKind::Grid => Some((
            contours.set.clone(),
            Enforcement::Samples(opts.grid_samples),
        )),
    }
}

/// Whether an SCP planner's own acceptance test passes on `waypoints` at
/// knot times `times`: every constraint keeps the margin under its
/// enforcement, normalised on this path itself and on its placed cells, as
/// `plan_scp` accepts its result. `None` when the obstacle-free shortest
/// path does not exist (the planner then returns no trajectory).
pub(crate) fn scp_accepts(
    sc: &Scenario,
    constraints: ConstraintSet,
    enforcement: Enforcement,
    times: &[f64],
    waypoints: &[[f64; 2]],
    opts: &PlanOptions,
) -> Option<bool> {
    scp::shortest_without_obstacles(sc, times).ok()?;
    let mut pb = scp::Problem::new(sc, constraints, times.to_vec(), waypoints);
    pb.placed_cells = true;
    Some(pb.violation(waypoints, enforcement, opts.scp.margin).0 == 0.0)
}

/// Whether `deadline` has passed.
pub(crate) fn out_of_time(deadline: Option<Instant>) -> bool {
    deadline.is_some_and(|d| Instant::now() >= d)
}

fn time_limit_message(opts: &PlanOptions) -> String {
    format!(
        "the time limit of {} s ran out",
        opts.time_limit.as_secs_f64()
    )
}

/// Equal knot times for the scenario's number of pieces.
pub fn knot_times(sc: &Scenario) -> Vec<f64> {
    crate::trajectory::uniform_times(sc.t0, sc.tf, sc.planner.segments)
}

/// Deterministic starting trajectories: the straight line, and two detours
/// (bulges to either side for point goals; an early and a late lane change
/// for lane goals), each projected onto the linear limits.
pub fn initial_guesses(sc: &Scenario, times: &[f64]) -> Result<Vec<Vec<[f64; 2]>>, String> {
    let s = times.len() - 1;
    let a = sc.ego.start;
    let g = sc.goal_point();
    let taus: Vec<f64> = (0..=s).map(|i| i as f64 / s as f64).collect();
    let lerp = |tau: f64| [a[0] + (g[0] - a[0]) * tau, a[1] + (g[1] - a[1]) * tau];
    let mut targets: Vec<Vec<[f64; 2]>> = vec![taus.iter().map(|&t| lerp(t)).collect()];
    match sc.ego.goal {
        Goal::Point(_) => {
            let (d1, d2) = (g[0] - a[0], g[1] - a[1]);
            let l = (d1 * d1 + d2 * d2).sqrt().max(1e-9);
            let n = [-d2 / l, d1 / l];
            for side in [1.0, -1.0] {
                targets.push(
                    taus.iter()
                        .map(|&t| {
                            let p = lerp(t);
                            let b = side * 0.5 * l * (std::f64::consts::PI * t).sin();
                            [p[0] + b * n[0], p[1] + b * n[1]]
                        })
                        .collect(),
                );
            }
        }
        Goal::Lane { x1_min, x1_max, .. } => {
            // Lane changes early and late, and arrivals at either end of the window.
            for (lo, hi, end) in [
                (0.0, 1.0 / 3.0, g[0]),
                (2.0 / 3.0, 1.0, g[0]),
                (0.0, 1.0, x1_min + 0.1 * (x1_max - x1_min)),
                (0.0, 1.0, x1_max - 0.1 * (x1_max - x1_min)),
            ] {
                targets.push(
                    taus.iter()
                        .map(|&t| {
                            let f = ((t - lo) / (hi - lo)).clamp(0.0, 1.0);
                            [a[0] + (end - a[0]) * t, a[1] + (g[1] - a[1]) * f]
                        })
                        .collect(),
                );
            }
        }
    }
    let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
    for t in targets {
        let w = scp::project_to_limits(sc, times, &t)?;
        if !out.iter().any(|o| o == &w) {
            out.push(w);
        }
    }
    Ok(out)
}

/// A previous trajectory as a start at knot times `times`: its positions
/// at those times (before its start, its first point; after its end, its
/// last piece extended at its velocity), the first replaced by `start`.
pub fn shifted_guess(prev: &Trajectory, start: [f64; 2], times: &[f64]) -> Vec<[f64; 2]> {
    let (t0, tf) = (prev.times[0], prev.times[prev.times.len() - 1]);
    let end = prev.waypoints[prev.waypoints.len() - 1];
    let v = prev.velocity(prev.pieces() - 1);
    let mut out: Vec<[f64; 2]> = times
        .iter()
        .map(|&t| {
            if t <= tf {
                prev.position(t.max(t0))
            } else {
                [end[0] + v[0] * (t - tf), end[1] + v[1] * (t - tf)]
            }
        })
        .collect();
    out[0] = start;
    out
}

/// The per-obstacle risk figures of `traj`: the largest bound along it
/// (on each cell, `cells` of [`cells::Cells::of`], the smallest over the
/// obstacle's polynomials, each found exactly) and the bound and order each
/// polynomial uses.
pub(crate) fn report(
    sc: &Scenario,
    contours: &Contours,
    traj: &Trajectory,
    cells: &cells::Cells,
) -> Vec<ObstacleReport> {
    sc.obstacles
        .iter()
        .zip(contours.risk)
        .enumerate()
        .map(|(j, (o, c))| {
            let (b, t) = risk_along::max_bound(c, traj, cells, j);
            let bounds = c
                .factors
                .iter()
                .map(|f| {
                    let (kind, order) = f.describe();
                    format!("{kind}({order})")
                })
                .collect();
            ObstacleReport {
                name: o.name.clone(),
                delta: o.delta,
                max_risk_bound: b,
                max_risk_time: t,
                bounds,
            }
        })
        .collect()
}

fn empty_plan(
    sc: &Scenario,
    planner: &str,
    status: PlanStatus,
    message: String,
    blocking: Option<Blocking>,
) -> Plan {
    let times = knot_times(sc);
    Plan {
        planner: planner.to_string(),
        status,
        message,
        waypoints: vec![sc.ego.start; times.len()],
        times,
        length: 0.0,
        iterations: 0,
        solve_time_s: 0.0,
        delta: sc.planner.delta,
        allocation: sc.planner.allocation,
        accepted_by_planner: false,
        obstacles: Vec::new(),
        blocking,
        verification: None,
        certificate: None,
        scenario_hash: Some(sc.hash),
    }
}

/// Whether some point of the goal lane's window `x1 ∈ [a, b]` (at `x2`,
/// at `tf`) keeps every constraint of one of obstacle `j`'s polynomials.
///
/// Each constraint restricted to the window is a univariate polynomial in
/// x1; a set `{x1 ∈ [a, b] : all g_m(x1) ≥ 0}` is a finite union of closed
/// intervals whose ends are roots or window ends, so it is empty exactly
/// when no window end, root, or point between consecutive ones keeps them
/// all. The test allows a rounding slack, so it only ever answers "no" for
/// a window that is covered.
fn window_clear(sc: &Scenario, set: &ConstraintSet, j: usize, window: [f64; 2], x2: f64) -> bool {
    let (a, b) = (window[0], window[1]);
    let t = sc.tf;
    set.alternatives[j].iter().any(|ms| {
        let polys: Vec<(UPoly, f64)> = ms
            .iter()
            .map(|&m| {
                let c = &set.constraints[m];
                let mut g = c.g.fix(X2, x2).fix(T, t);
                g = g.sub(&Poly::constant(g.nvars(), c.offset(t, t)));
                let coef: Vec<f64> = g
                    .coefficients_in(X1)
                    .iter()
                    .map(|k| k.eval(&vec![0.0; k.nvars()]))
                    .collect();
                let scale = coef.iter().fold(0.0f64, |m, c| m.max(c.abs())).max(1e-300);
                (UPoly::new(coef), scale)
            })
            .collect();
        let mut points = vec![a, b];
        for (g, _) in &polys {
            points.extend(g.roots_in(a, b));
        }
        points.sort_by(f64::total_cmp);
        let mids: Vec<f64> = points.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        points.iter().chain(&mids).any(|&x| {
            polys.iter().all(|(g, scale)| {
                g.eval(x) >= -1e-9 * scale * (1.0 + x.abs()).powi(g.degree() as i32)
            })
        })
    })
}

/// Checks that at the start (at t0) and a point goal (at tf) every
/// obstacle keeps the constraints of one of its polynomials (the moment
/// bound's radius taken at that instant), and that no obstacle covers the
/// whole window of a goal lane at tf.
fn endpoint_check(sc: &Scenario, set: &ConstraintSet) -> Option<(String, Blocking)> {
    if let Goal::Lane {
        lane,
        x2,
        x1_min,
        x1_max,
        ..
    } = sc.ego.goal
    {
        for j in 0..set.alternatives.len() {
            if !window_clear(sc, set, j, [x1_min, x1_max], x2) {
                let ob = &sc.obstacles[j];
                return Some((
                    format!(
                        "the goal window x1 ∈ [{x1_min}, {x1_max}] of lane {lane} at t = {} is inside the Δ = {} risk contour of obstacle '{}'",
                        sc.tf, ob.delta, ob.name
                    ),
                    Blocking {
                        obstacle: ob.name.clone(),
                        piece: Some(sc.planner.segments - 1),
                    },
                ));
            }
        }
    }
    let at = |x: [f64; 2], t: f64| {
        let mut v = vec![0.0; sc.nvars()];
        v[0] = x[0];
        v[1] = x[1];
        v[2] = t;
        v
    };
    let mut checks = vec![("start", sc.ego.start, sc.t0, 0)];
    if let Goal::Point(g) = sc.ego.goal {
        checks.push(("goal", g, sc.tf, sc.planner.segments - 1));
    }
    for (what, x, t, piece) in checks {
        for (j, alts) in set.alternatives.iter().enumerate() {
            let clear = alts.iter().any(|ms| {
                ms.iter().all(|&m| {
                    let c = &set.constraints[m];
                    c.g.eval(&at(x, t)) - c.offset(t, t) >= 0.0
                })
            });
            if clear {
                continue;
            }
            let ob = &sc.obstacles[j];
            let kind = alts
                .first()
                .and_then(|ms| ms.first())
                .map(|&m| set.constraints[m].kind);
            let why = match kind {
                Some(ConstraintKind::MeanObstacle) => "inside the mean obstacle".to_string(),
                _ => format!("inside the Δ = {} risk contour", ob.delta),
            };
            return Some((
                format!(
                    "the {what} {x:?} at t = {t} is {why} of obstacle '{}'",
                    ob.name
                ),
                Blocking {
                    obstacle: ob.name.clone(),
                    piece: Some(piece),
                },
            ));
        }
    }
    None
}

fn plan_scp(
    sc: &Scenario,
    contours: &Contours,
    name: &str,
    constraints: ConstraintSet,
    enforcement: Enforcement,
    opts: &PlanOptions,
    deadline: Option<Instant>,
) -> Plan {
    if let Some((msg, b)) = endpoint_check(sc, &constraints) {
        return empty_plan(sc, name, PlanStatus::Infeasible, msg, Some(b));
    }
    let times = knot_times(sc);
    let infeasible_limits = |e: String| {
        empty_plan(
            sc,
            name,
            PlanStatus::Infeasible,
            format!("the limits, bounds and goal cannot all be met ({e})"),
            None,
        )
    };
    // The shortest path under the convex limits alone: a lower bound on the
    // length, and when it already keeps every constraint it is globally
    // optimal and no SCP is needed.
    let free = match scp::shortest_without_obstacles(sc, &times) {
        Ok(w) => w,
        Err(e) => return infeasible_limits(e),
    };
    let lower_bound = path_length(&free);
    let mut pb = scp::Problem::new(sc, constraints, times.clone(), &free);
    let shortcut = pb.violation(&free, enforcement, opts.scp.margin).0 == 0.0;
    // The deterministic starts, most promising first (least exact
    // violation, then shortest), without `exclude`.
    let deterministic = |exclude: Option<&Vec<[f64; 2]>>| -> Result<Vec<Vec<[f64; 2]>>, String> {
        let mut inits = initial_guesses(sc, &times)?;
        let key = |w: &Vec<[f64; 2]>| {
            (
                pb.violation(w, enforcement, opts.scp.margin).0,
                path_length(w),
            )
        };
        inits.sort_by(|a, b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        });
        inits.retain(|w| Some(w) != exclude);
        Ok(inits)
    };
    // A warm start is tried first; the deterministic starts are only made
    // when it does not settle the plan.
    let warm = match &opts.warm_start {
        Some(prev) if !shortcut => {
            let guess = shifted_guess(prev, sc.ego.start, &times);
            scp::project_to_limits(sc, &times, &guess).ok()
        }
        _ => None,
    };
    let mut queue: std::collections::VecDeque<Vec<[f64; 2]>> = if shortcut {
        vec![free].into()
    } else if let Some(w) = &warm {
        vec![w.clone()].into()
    } else {
        match deterministic(None) {
            Ok(v) => v.into(),
            Err(e) => return infeasible_limits(e),
        }
    };
    let mut deterministic_pending = warm.is_some();
    let mut extra = opts.extra_starts;
    let mut best: Option<scp::ScpOutcome> = None;
    let mut iterations = 0;
    let mut n_starts = queue.len();
    let mut timed_out = false;
    loop {
        let init = match queue.pop_front() {
            Some(init) => init,
            None if deterministic_pending => {
                deterministic_pending = false;
                match deterministic(warm.as_ref()) {
                    Ok(v) => {
                        n_starts += v.len();
                        queue.extend(v);
                        continue;
                    }
                    Err(e) if best.is_none() => return infeasible_limits(e),
                    Err(_) => break,
                }
            }
            None => break,
        };
        if best.is_some() && out_of_time(deadline) {
            timed_out = true;
            break;
        }
        let out = if shortcut {
            scp::ScpOutcome {
                waypoints: init,
                iterations: 0,
                violation: 0.0,
                worst: None,
                converged: true,
                solver_error: None,
                timed_out: false,
            }
        } else {
            scp::run(&pb, init, enforcement, &opts.scp, deadline)
        };
        iterations += out.iterations;
        timed_out |= out.timed_out;

        let better = match &best {
            None => true,
            Some(b) => {
                let (fb, fo) = (b.violation == 0.0, out.violation == 0.0);
                match (fo, fb) {
                    (true, false) => true,
                    (true, true) => path_length(&out.waypoints) < path_length(&b.waypoints) - 1e-12,
                    (false, false) => out.violation < b.violation,
                    (false, true) => false,
                }
            }
        };
        if better {
            best = Some(out);
        }
        // A feasible start that reaches the obstacle-free lower bound is
        // globally optimal: the other starts cannot do better. Otherwise at
        // most `extra_starts` more are tried after the first feasible one.
        if let Some(b) = &best {
            if b.violation == 0.0 {
                if path_length(&b.waypoints) <= lower_bound * (1.0 + 1e-9) + 1e-12 || extra == 0 {
                    break;
                }
                extra -= 1;
            }
        }
    }
    let mut best = best.expect("at least one initial guess");
    // Where the halves leave every start infeasible, the search goes on
    // from the best one with each path's cells placed where the obstacles'
    // polynomials change (`cells::Cells::place`).
    pb.placed_cells = true;
    if best.violation > 0.0 && pb.set.cells > 1 && !timed_out && best.solver_error.is_none() {
        let out = scp::run(
            &pb,
            best.waypoints.clone(),
            enforcement,
            &opts.scp,
            deadline,
        );
        iterations += out.iterations;
        timed_out |= out.timed_out;
        if out.violation < best.violation {
            best = out;
        }
    }
    let traj = Trajectory {
        times,
        waypoints: best.waypoints.clone(),
    };
    // Accepted when every constraint keeps the margin normalised on the
    // path itself, on its placed cells (what `verify` recomputes from the
    // plan alone).
    pb.normalise_at(&best.waypoints);
    let feasible = pb
        .violation(&best.waypoints, enforcement, opts.scp.margin)
        .0
        == 0.0;
    let plan = finish_plan(sc, contours, name, traj, feasible, iterations);
    if best.violation == 0.0 || plan.is_certified() {
        return plan;
    }
    let (status, message, blocking) = if timed_out {
        (PlanStatus::TimeLimit, time_limit_message(opts), None)
    } else if let Some(e) = &best.solver_error {
        (
            PlanStatus::SolverError,
            format!("conic solver failed: {e}"),
            None,
        )
    } else {
        let blocking = best.worst.map(|(cell, m)| Blocking {
            obstacle: sc.obstacles[pb.set.constraints[m].obstacle].name.clone(),
            piece: Some(pb.piece_of(cell)),
        });
        let status = if best.converged {
            PlanStatus::Infeasible
        } else {
            PlanStatus::MaxIterations
        };
        let msg = match &blocking {
            Some(b) => format!(
                "no trajectory found that keeps out of obstacle '{}' on piece {} (from {n_starts} deterministic starts)",
                b.obstacle,
                b.piece.unwrap_or(0),
            ),
            None => "no feasible trajectory found".to_string(),
        };
        (status, msg, blocking)
    };
    Plan {
        status,
        message,
        blocking,
        ..plan
    }
}

/// Certifies `traj` against the Δ-contour constraints (whatever the planner)
/// and builds the plan: `Certified` when both checks pass, else `NotCertified`.
fn finish_plan(
    sc: &Scenario,
    contours: &Contours,
    name: &str,
    traj: Trajectory,
    accepted: bool,
    iterations: usize,
) -> Plan {
    let contour = &contours.set;
    let cells = cells::Cells::of(contour, &traj);
    let (certificate, verification, cert_err) =
        match certificate::certify_on(contour, &traj, &cells) {
            Ok(mut c) => {
                let v = certificate::verify(&mut c, contour, &traj);
                (Some(c), Some(v), None)
            }
            Err(e) => (None, None, Some(e)),
        };
    let broken = limits::check(sc, &traj);
    let (status, message) = status_of(verification.as_ref(), cert_err.as_deref(), &broken);
    Plan {
        planner: name.to_string(),
        status,
        message,
        length: traj.length(),
        obstacles: report(sc, contours, &traj, &cells),
        times: traj.times,
        waypoints: traj.waypoints,
        iterations,
        solve_time_s: 0.0,
        delta: sc.planner.delta,
        allocation: sc.planner.allocation,
        accepted_by_planner: accepted,
        blocking: None,
        verification,
        certificate,
        scenario_hash: Some(sc.hash),
    }
}

/// What a plan's certificate check and limits check give: `Certified` when
/// the certificate passes and no limit is broken, else `NotCertified`; and the
/// plan's message. The one statement of that rule (`verify` applies it too).
pub fn status_of(
    verification: Option<&Verification>,
    cert_err: Option<&str>,
    broken: &[limits::LimitViolation],
) -> (PlanStatus, String) {
    let certified = verification.is_some_and(|v| v.certified());
    if certified && broken.is_empty() {
        return (PlanStatus::Certified, CERTIFIED_MESSAGE.to_string());
    }
    let mut why = Vec::new();
    if !certified {
        why.push(match (verification, cert_err) {
            (Some(v), _) => format!(
                "certificate fails: {}/{} SOS bounds and {}/{} exact minima pass (smallest exact minimum {:.3e})",
                v.sos_passed, v.entries, v.exact_passed, v.entries, v.min_exact
            ),
            (None, Some(e)) => format!("certificate could not be computed: {e}"),
            (None, None) => "certificate missing".to_string(),
        });
    }
    if !broken.is_empty() {
        let list: Vec<String> = broken.iter().map(|b| b.to_string()).collect();
        why.push(format!("breaks a limit: {}", list.join("; ")));
    }
    (PlanStatus::NotCertified, why.join("; "))
}

/// The message of a `Certified` plan.
pub const CERTIFIED_MESSAGE: &str = "every piece × obstacle certified";

/// `rrt-sos`: space–time RRT with exact edge checks, then the SOS certificate.
fn plan_rrt(
    sc: &Scenario,
    contours: &Contours,
    opts: &PlanOptions,
    deadline: Option<Instant>,
) -> Plan {
    let name = PlannerKind::RrtSos.as_str();
    let constraints = &contours.set;
    if let Some((msg, b)) = endpoint_check(sc, constraints) {
        return empty_plan(sc, name, PlanStatus::Infeasible, msg, Some(b));
    }
    let rrt = rrt::Rrt::new(sc, constraints, opts.rrt.clone());
    match rrt.search(deadline) {
        Err(rrt::Stopped::TimeLimit) => empty_plan(
            sc,
            name,
            PlanStatus::TimeLimit,
            time_limit_message(opts),
            None,
        ),
        Ok(out) => {
            let traj = Trajectory {
                times: out.times,
                waypoints: out.waypoints,
            };
            finish_plan(sc, contours, name, traj, true, out.samples)
        }
        Err(rrt::Stopped::MaxSamples) => empty_plan(
            sc,
            name,
            PlanStatus::MaxIterations,
            format!("no path found within {} samples", opts.rrt.max_samples),
            None,
        ),
    }
}
