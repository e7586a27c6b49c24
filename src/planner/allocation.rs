//! Choosing the Δ_j under `allocation = "total"`: iterative risk allocation
//! (Ono and Williams, "Iterative risk allocation", AAAI 2008), as an outer
//! loop around the certified planner.
//!
//! The seed splits Δ evenly (eq. (5b), (5c) with Σ Δ_j ≤ Δ); any split
//! with Σ Δ_j ≤ Δ keeps the union bound P(any collision) ≤ Σ Δ_j ≤ Δ. An
//! obstacle the plan keeps far from its Δ_j wastes risk that a tight one
//! could use for a shorter path. Each round
//! 1. marks an obstacle *active* when its bound along the path reaches
//!    [`ACTIVE`] · Δ_j;
//! 2. moves every inactive Δ_j (of an obstacle without its own `delta`) to
//!    `max(α Δ_j + (1 − α) b_j, FLOOR · Δ_j⁰)`, with `b_j` its bound along
//!    the path and `Δ_j⁰` the even split: the path still keeps it, as
//!    `b_j ≤ Δ_j`. The floor keeps every Δ_j within a factor 10 of the
//!    even split, so that a Monte Carlo verdict on it needs at most about
//!    ten times the episodes (a Δ_j near the tiny bound of a distant vehicle
//!    would buy the path almost nothing and make it unverifiable);
//! 3. shares what this frees equally among the active obstacles;
//! 4. plans again, warm-started from the current plan, and keeps the new
//!    plan only when it is `Certified` and shorter.
//!
//! The plan's `iterations` count the SCP iterations of every round.
//!
//! It stops when no obstacle is active, none is inactive, a round does not
//! shorten the path, or after [`ROUNDS`] rounds. The plan's obstacles carry
//! the Δ_j it was certified with; verification and validation take them
//! from the plan and check them against the rule
//! ([`crate::scenario::check_chosen`]).

use super::{Plan, PlanOptions};
use crate::scenario::Scenario;

/// Rounds of reallocation after the even split.
pub const ROUNDS: usize = 3;
/// An obstacle is active when its bound along the path reaches this share of its Δ_j.
pub const ACTIVE: f64 = 0.9;
/// The share of an inactive Δ_j kept in a round (`α`); the rest of its
/// slack above the bound goes to the active obstacles.
pub const ALPHA: f64 = 0.3;
/// An inactive Δ_j is never moved below this share of its even split.
pub const FLOOR: f64 = 0.1;

/// The next Δ_j, or `None` when there is nothing to move: no active or no
/// inactive obstacle above its `floor` among those free to change
/// (`free[j]`, no own `delta`). The result sums to at most `delta` in
/// floating point.
pub fn next_deltas(
    delta: f64,
    deltas: &[f64],
    bounds: &[f64],
    free: &[bool],
    floor: &[f64],
) -> Option<Vec<f64>> {
    let active: Vec<bool> = deltas
        .iter()
        .zip(bounds)
        .zip(free)
        .map(|((&d, &b), &f)| f && b >= ACTIVE * d)
        .collect();
    let n_active = active.iter().filter(|&&a| a).count();
    let movable: Vec<bool> = (0..deltas.len())
        .map(|j| free[j] && !active[j] && deltas[j] > floor[j])
        .collect();
    let n_inactive = movable.iter().filter(|&&m| m).count();
    if n_active == 0 || n_inactive == 0 {
        return None;
    }
    let mut next: Vec<f64> = (0..deltas.len())
        .map(|j| {
            let (d, b) = (deltas[j], bounds[j].max(0.0));
            if movable[j] {
                (ALPHA * d + (1.0 - ALPHA) * b).max(floor[j])
            } else {
                d
            }
        })
        .collect();
    let share = (delta - next.iter().sum::<f64>()) / n_active as f64;
    for (d, _) in next.iter_mut().zip(&active).filter(|(_, &a)| a) {
        *d += share;
    }
    // Rounding may leave the sum an ulp above Δ: take it off the active ones.
    while next.iter().sum::<f64>() > delta {
        for (d, _) in next.iter_mut().zip(&active).filter(|(_, &a)| a) {
            *d = f64::from_bits(d.to_bits() - 1);
        }
    }
    Some(next)
}

/// Reallocates Δ among the obstacles of `sc` starting from `first` (a plan
/// of `sc` at its own Δ_j), planning each round with `plan_at`.
pub(super) fn reallocate(
    sc: &Scenario,
    first: Plan,
    opts: &PlanOptions,
    plan_at: impl Fn(&Scenario, &PlanOptions) -> Plan,
) -> Plan {
    if !first.is_certified() || first.obstacles.len() != sc.obstacles.len() {
        return first;
    }
    let free: Vec<bool> = sc
        .obstacles
        .iter()
        .map(|o| !sc.own_delta.contains_key(&o.name))
        .collect();
    let floor: Vec<f64> = first.obstacles.iter().map(|o| FLOOR * o.delta).collect();
    let mut iterations = first.iterations;
    let mut best = first;
    for _ in 0..ROUNDS {
        let deltas: Vec<f64> = best.obstacles.iter().map(|o| o.delta).collect();
        let bounds: Vec<f64> = best.obstacles.iter().map(|o| o.max_risk_bound).collect();
        let Some(next) = next_deltas(sc.planner.delta, &deltas, &bounds, &free, &floor) else {
            break;
        };
        let Ok(at) = sc.with_deltas(&next) else {
            break;
        };
        let warm = PlanOptions {
            warm_start: Some(best.trajectory()),
            ..opts.clone()
        };
        let p = plan_at(&at, &warm);
        iterations += p.iterations;
        if p.is_certified() && p.length < best.length - 1e-9 {
            best = p;
        } else {
            break;
        }
    }
    // The plan reports the SCP iterations of every round.
    Plan { iterations, ..best }
}
