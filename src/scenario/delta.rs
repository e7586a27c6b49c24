//! The risk bound Δ and how it is shared between obstacles: the one place
//! where a Δ is checked and where the Δ_j of every obstacle is decided.

use std::collections::BTreeMap;
use std::fmt;

use super::Allocation;

/// A risk bound Δ in the open interval (0, 1).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Delta(f64);

/// A number that is not a risk bound.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("delta = {0:?}: expected {expected}", expected = Delta::EXPECTED)]
pub struct DeltaError(pub f64);

impl Delta {
    /// What a risk bound is, for error messages about a value that is not.
    pub const EXPECTED: &'static str = "a number in (0, 1)";

    /// Checks that `value` is in (0, 1) (so not NaN).
    pub fn new(value: f64) -> Result<Self, DeltaError> {
        if value > 0.0 && value < 1.0 {
            Ok(Self(value))
        } else {
            Err(DeltaError(value))
        }
    }

    pub fn get(self) -> f64 {
        self.0
    }
}

impl fmt::Display for Delta {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The Δ_j of each obstacle, in the order of `names`.
///
/// An obstacle whose Δ is set in the file (`own`, by name) keeps it whatever
/// the scenario's Δ. The others get
/// - `per_obstacle`: Δ each (seed eq. (5b), (5c));
/// - `total`: an even share of what the overrides leave of Δ,
///   `(Δ − Σ own) / (number of the others)`, so that the Δ_j of all
///   obstacles sum to at most Δ (the union bound over obstacles).
///
/// Under `total` it is an error (naming the overridden obstacles) when the
/// overrides already use up Δ: their sum exceeds Δ, or equals it while other
/// obstacles still need a share.
pub fn allocate(
    delta: Delta,
    allocation: Allocation,
    names: &[&str],
    own: &BTreeMap<String, Delta>,
) -> Result<Vec<f64>, String> {
    let own_of = |n: &str| own.get(n).map(|d| d.get());
    let shared = match allocation {
        Allocation::PerObstacle => delta.get(),
        Allocation::Total => {
            let set: Vec<(&str, f64)> = names
                .iter()
                .filter_map(|n| own_of(n).map(|d| (*n, d)))
                .collect();
            let used: f64 = set.iter().map(|(_, d)| d).sum();
            let others = names.len() - set.len();
            let left = delta.get() - used;
            if left < 0.0 || (others > 0 && left <= 0.0) {
                let listed: Vec<String> = set.iter().map(|(n, d)| format!("'{n}' {d}")).collect();
                let what = if others == 0 {
                    format!("more than Δ = {delta}")
                } else {
                    format!("leaving nothing of Δ = {delta} for the {others} other obstacle(s)")
                };
                return Err(format!(
                    "planner.allocation = \"total\": the obstacles' own delta ({}) sum to {used}, {what}",
                    listed.join(", ")
                ));
            }
            if others > 0 {
                left / others as f64
            } else {
                delta.get()
            }
        }
    };
    Ok(names.iter().map(|n| own_of(n).unwrap_or(shared)).collect())
}

/// Whether `chosen` is a Δ_j per obstacle (in the order of `names`) that the
/// rule of `allocation` allows, for a plan that chose its own Δ_j
/// (iterative risk allocation, `planner::allocation`):
/// - `per_obstacle`: exactly [`allocate`]'s;
/// - `total`: an obstacle's own Δ kept, every other Δ_j in (0, 1), and
///   Σ Δ_j ≤ Δ as summed in floating point (the union bound over obstacles).
pub fn check_chosen(
    delta: Delta,
    allocation: Allocation,
    names: &[&str],
    own: &BTreeMap<String, Delta>,
    chosen: &[f64],
) -> Result<(), String> {
    if chosen.len() != names.len() {
        return Err(format!(
            "{} Δ_j for {} obstacles",
            chosen.len(),
            names.len()
        ));
    }
    let rule = allocate(delta, allocation, names, own)?;
    if allocation == Allocation::PerObstacle {
        return match names
            .iter()
            .zip(chosen)
            .zip(&rule)
            .find(|((_, c), r)| c != r)
        {
            Some(((n, c), r)) => Err(format!(
                "obstacle '{n}': Δ_j = {c}, but allocation = \"per_obstacle\" gives {r}"
            )),
            None => Ok(()),
        };
    }
    for (n, &c) in names.iter().zip(chosen) {
        match own.get(*n) {
            Some(d) if c != d.get() => {
                return Err(format!(
                    "obstacle '{n}': Δ_j = {c}, but its own delta is {}",
                    d.get()
                ))
            }
            _ if Delta::new(c).is_err() => {
                return Err(format!(
                    "obstacle '{n}': Δ_j = {c}: expected {}",
                    Delta::EXPECTED
                ))
            }
            _ => {}
        }
    }
    let sum: f64 = chosen.iter().sum();
    if sum > delta.get() {
        return Err(format!(
            "allocation = \"total\": the Δ_j sum to {sum} > Δ = {delta}"
        ));
    }
    Ok(())
}
