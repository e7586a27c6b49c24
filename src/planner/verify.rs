//! Re-verification of a saved plan against its scenario, trusting nothing
//! the plan says about itself: the certificate's entries are rebuilt from the
//! scenario and the waypoints, its stored Gram matrices re-checked
//! ([`certificate::verify`]), the exact minima, the limits
//! ([`limits::check`]) and the risk figures recomputed, and every stored
//! figure (status, message, the planner's own acceptance, Δ, allocation,
//! knots, scenario hash) compared with what the checks give. A plan that
//! chose its own Δ_j under `allocation = "total"` is checked at them, once
//! they are shown to keep the rule.

use std::time::Instant;

use serde::Serialize;

use super::cells::Cells;
use super::certificate::{self, Verification};
use super::limits::{self, LimitViolation};
use super::{
    knot_times, report, scp_acceptance, scp_accepts, status_of, Contours, Plan, PlanOptions,
    PlanStatus, PlannerKind,
};
use crate::scenario::{check_chosen, Allocation, Delta, Scenario};

/// Relative tolerance for stored figures recomputed by the same code on the
/// same inputs (they agree to the last bit on one machine; the slack allows
/// another machine's libm).
const SAME: f64 = 1e-9;

/// Largest number of pieces a plan may have to be verified (bounded work:
/// the planners make at most `MAX_SEGMENTS` pieces, `rrt-sos` a few dozen).
pub const MAX_PIECES: usize = 4096;

/// What re-verifying a plan found.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyReport {
    pub planner: String,
    /// The status the plan states.
    pub stored_status: PlanStatus,
    /// What the checks give: `Certified` or `NotCertified`; `None` when the
    /// plan's knots are too broken to check.
    pub checked_status: Option<PlanStatus>,
    /// The recomputed certificate summary (`None` without a certificate).
    pub verification: Option<Verification>,
    /// The limits the waypoints break (for a plan without a trajectory, the
    /// start repeated, these are expected).
    pub limit_violations: Vec<LimitViolation>,
    /// Recomputed largest Cantelli bound per obstacle: (name, bound, Δ_j).
    pub risk: Vec<(String, f64, f64)>,
    /// Every inconsistency found; the plan is verified when this is empty.
    pub problems: Vec<String>,
    pub verify_time_s: f64,
}

impl VerifyReport {
    /// The plan is what it states: no problem found.
    pub fn verified(&self) -> bool {
        self.problems.is_empty()
    }
}

fn same(a: f64, b: f64) -> bool {
    if a.is_finite() && b.is_finite() {
        (a - b).abs() <= SAME * a.abs().max(b.abs()).max(1.0)
    } else {
        // Non-finite figures are written as JSON null and read back as NaN.
        !a.is_finite() && !b.is_finite()
    }
}

/// Re-verifies `plan` against `sc` (with the Δ and number of pieces the plan
/// is meant for already applied, see `Scenario::with_delta`).
pub fn verify(plan: &Plan, sc: &Scenario) -> VerifyReport {
    let t = Instant::now();
    let mut problems = Vec::new();
    let mut report_out = VerifyReport {
        planner: plan.planner.clone(),
        stored_status: plan.status,
        checked_status: None,
        verification: None,
        limit_violations: Vec::new(),
        risk: Vec::new(),
        problems: Vec::new(),
        verify_time_s: 0.0,
    };
    let kind = PlannerKind::parse(&plan.planner);
    if kind.is_none() {
        let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.as_str()).collect();
        problems.push(format!(
            "planner '{}' is not one of {}",
            plan.planner,
            names.join(", ")
        ));
    }
    match plan.scenario_hash {
        Some(h) if h == sc.hash => {}
        Some(h) => problems.push(format!(
            "the plan was made for another scenario (scenario_hash {h}, {} has {})",
            sc.path.display(),
            sc.hash
        )),
        None => problems.push("the plan does not name its scenario (no scenario_hash)".into()),
    }
    if plan.delta != sc.planner.delta {
        problems.push(format!(
            "delta = {} but the scenario plans with Δ = {}",
            plan.delta, sc.planner.delta
        ));
    }
    if plan.allocation != sc.planner.allocation {
        problems.push(format!(
            "allocation = \"{}\" but the scenario's is \"{}\"",
            plan.allocation.as_str(),
            sc.planner.allocation.as_str()
        ));
    }
    // A plan under `allocation = "total"` may have chosen its own Δ_j
    // (iterative risk allocation): they must keep the rule, and the
    // certificate is then checked at them.
    let chosen_at;
    let sc = match chosen_deltas(plan, sc) {
        Ok(Some(at)) => {
            chosen_at = at;
            &chosen_at
        }
        Ok(None) => sc,
        Err(p) => {
            problems.push(p);
            sc
        }
    };
    let knots = knot_problems(plan, sc, kind);
    let knots_ok = knots.is_empty();
    problems.extend(knots);
    if knots_ok {
        check_trajectory(plan, sc, kind, &mut report_out, &mut problems);
    }
    report_out.problems = problems;
    report_out.verify_time_s = t.elapsed().as_secs_f64();
    report_out
}

/// The scenario at the plan's own Δ_j, when the plan is under
/// `allocation = "total"` and chose Δ_j other than the even split;
/// `Ok(None)` when the scenario's Δ_j are the plan's (or the plan's
/// obstacles do not match, which the figures check reports).
pub fn chosen_deltas(plan: &Plan, sc: &Scenario) -> Result<Option<Scenario>, String> {
    let same_obstacles = plan.obstacles.len() == sc.obstacles.len()
        && plan
            .obstacles
            .iter()
            .zip(&sc.obstacles)
            .all(|(a, b)| a.name == b.name);
    if sc.planner.allocation != Allocation::Total
        || plan.allocation != Allocation::Total
        || !same_obstacles
        || plan
            .obstacles
            .iter()
            .zip(&sc.obstacles)
            .all(|(a, b)| a.delta == b.delta)
    {
        return Ok(None);
    }
    let chosen: Vec<f64> = plan.obstacles.iter().map(|o| o.delta).collect();
    let names: Vec<&str> = sc.obstacles.iter().map(|o| o.name.as_str()).collect();
    let delta = Delta::new(sc.planner.delta).map_err(|e| e.to_string())?;
    check_chosen(delta, sc.planner.allocation, &names, &sc.own_delta, &chosen)
        .map_err(|p| format!("the plan's Δ_j: {p}"))?;
    sc.with_deltas(&chosen).map(Some).map_err(|e| e.to_string())
}

/// Times and waypoints: finite, as many of each, increasing times from the
/// scenario's `t0` to its `tf`; for every planner but `rrt-sos` (which
/// places its own knots), the scenario's equal pieces.
fn knot_problems(plan: &Plan, sc: &Scenario, kind: Option<PlannerKind>) -> Vec<String> {
    let (t, w) = (&plan.times, &plan.waypoints);
    let mut p = Vec::new();
    if t.len() < 2 || t.len() != w.len() {
        p.push(format!(
            "{} times and {} waypoints: expected as many of each, at least 2",
            t.len(),
            w.len()
        ));
        return p;
    }
    if t.len() - 1 > MAX_PIECES {
        p.push(format!(
            "{} pieces: at most {MAX_PIECES} are verified",
            t.len() - 1
        ));
        return p;
    }
    if let Some(i) = w
        .iter()
        .position(|x| !(x[0].is_finite() && x[1].is_finite()))
    {
        p.push(format!("waypoint {i} {:?} is not finite", w[i]));
    }
    if let Some(i) = t.iter().position(|x| !x.is_finite()) {
        p.push(format!("time {i} ({}) is not finite", t[i]));
    } else if let Some(i) = (1..t.len()).find(|&i| !(t[i] > t[i - 1])) {
        p.push(format!(
            "times must increase: time {i} = {} after {}",
            t[i],
            t[i - 1]
        ));
    }
    if !p.is_empty() {
        return p;
    }
    if !same(t[0], sc.t0) || !same(t[t.len() - 1], sc.tf) {
        p.push(format!(
            "times run from {} to {}: the scenario's horizon is [{}, {}]",
            t[0],
            t[t.len() - 1],
            sc.t0,
            sc.tf
        ));
    } else if kind != Some(PlannerKind::RrtSos) {
        let k = knot_times(sc);
        if k.len() != t.len() {
            p.push(format!(
                "{} pieces but the scenario plans with {}",
                t.len() - 1,
                k.len() - 1
            ));
        } else if let Some(i) = (0..k.len()).find(|&i| !same(k[i], t[i])) {
            p.push(format!(
                "time {i} = {} but the scenario's equal pieces put it at {}",
                t[i], k[i]
            ));
        }
    }
    p
}

/// The certificate, limits, risk figures and acceptance of a plan whose
/// knots are sound.
fn check_trajectory(
    plan: &Plan,
    sc: &Scenario,
    kind: Option<PlannerKind>,
    out: &mut VerifyReport,
    problems: &mut Vec<String>,
) {
    let traj = plan.trajectory();
    let contours = Contours::of(sc);
    let verification = plan.certificate.as_ref().map(|c| {
        problems.extend(certificate::entry_problems(c, traj.pieces(), &contours.set));
        let mut c = c.clone();
        certificate::verify(&mut c, &contours.set, &traj)
    });
    let broken = limits::check(sc, &traj);
    let (status, message) = status_of(verification.as_ref(), None, &broken);
    // Plans that stop before a trajectory (the start repeated) carry no
    // certificate and no figures.
    let has_trajectory = !plan.obstacles.is_empty()
        || plan.certificate.is_some()
        || matches!(
            plan.status,
            PlanStatus::Certified | PlanStatus::NotCertified
        );
    if (status == PlanStatus::Certified) != (plan.status == PlanStatus::Certified) {
        problems.push(format!(
            "status {} but the checks give {}: {message}",
            plan.status.as_str(),
            status.as_str()
        ));
    } else if (plan.status == PlanStatus::Certified
        || (plan.status == PlanStatus::NotCertified && plan.certificate.is_some()))
        && plan.message != message
    {
        problems.push(format!(
            "message \"{}\" but the checks say \"{message}\"",
            plan.message
        ));
    }
    match (&plan.verification, &verification) {
        (Some(a), Some(b)) => {
            if (a.entries, a.sos_passed, a.exact_passed)
                != (b.entries, b.sos_passed, b.exact_passed)
                || !same(a.min_margin, b.min_margin)
                || !same(a.min_exact, b.min_exact)
            {
                problems.push(format!(
                    "stored verification {a:?} but the certificate gives {b:?}"
                ));
            }
        }
        (None, None) => {}
        (a, b) => problems.push(format!(
            "stored verification {a:?} but the certificate gives {b:?}"
        )),
    }
    let figures = report(sc, &contours, &traj, &Cells::of(&contours.set, &traj));
    out.risk = figures
        .iter()
        .map(|o| (o.name.clone(), o.max_risk_bound, o.delta))
        .collect();
    if has_trajectory {
        if !same(plan.length, traj.length()) {
            problems.push(format!(
                "length = {} but the waypoints give {}",
                plan.length,
                traj.length()
            ));
        }
        if plan.obstacles.len() != figures.len() {
            problems.push(format!(
                "{} obstacle figures but the scenario has {} obstacles",
                plan.obstacles.len(),
                figures.len()
            ));
        }
        for (a, b) in plan.obstacles.iter().zip(&figures) {
            if a.name != b.name || !same(a.delta, b.delta) {
                problems.push(format!(
                    "obstacle '{}' with Δ = {}: the scenario has '{}' with Δ = {}",
                    a.name, a.delta, b.name, b.delta
                ));
            } else if !same(a.max_risk_bound, b.max_risk_bound)
                || !same(a.max_risk_time, b.max_risk_time)
            {
                problems.push(format!(
                    "obstacle '{}': stored risk bound {} at t = {}, recomputed {} at t = {}",
                    a.name, a.max_risk_bound, a.max_risk_time, b.max_risk_bound, b.max_risk_time
                ));
            }
        }
    }
    // The planner's own acceptance test (at the default settings, which
    // every front end plans with): `rrt-sos` accepts every path it returns.
    let accepted = match kind.filter(|_| has_trajectory) {
        Some(k) => match scp_acceptance(sc, &contours, k, &PlanOptions::default()) {
            Some((constraints, enforcement)) => scp_accepts(
                sc,
                constraints,
                enforcement,
                &plan.times,
                &plan.waypoints,
                &PlanOptions::default(),
            ),
            None => Some(true),
        },
        None => None,
    };
    if let Some(a) = accepted.filter(|&a| a != plan.accepted_by_planner) {
        problems.push(format!(
            "accepted_by_planner = {} but the {} planner's own test gives {a}",
            plan.accepted_by_planner, plan.planner
        ));
    }
    if plan.status == PlanStatus::Certified {
        for o in &figures {
            if !(o.max_risk_bound <= o.delta + SAME) {
                problems.push(format!(
                    "certified, but the risk bound of obstacle '{}' reaches {} > Δ = {} at t = {}",
                    o.name, o.max_risk_bound, o.delta, o.max_risk_time
                ));
            }
        }
    }
    out.checked_status = Some(status);
    out.verification = verification;
    out.limit_violations = broken;
}
