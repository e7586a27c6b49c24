//! The convex part of the planning problem: end points, goal window,
//! kinematic limits, heading bound and environment bounds, all linear in the
//! waypoints `w_0 … w_s` (variables `2i`, `2i+1` of the conic program), and
//! the speed bound `‖w_i − w_{i−1}‖ ≤ v_max h`.
//!
//! [`linear_limits`] is the one statement of these limits: the planners add
//! them to their conic programs ([`add_linear_constraints`]) and [`check`]
//! evaluates the same rows on a finished trajectory, which every planner
//! runs before it may report `Certified`.

use serde::{Deserialize, Serialize};

use super::conic::{Conic, Row};
use crate::scenario::{Goal, Scenario};
use crate::trajectory::Trajectory;

#[inline]
pub fn wvar(i: usize, axis: usize) -> usize {
    2 * i + axis
}

/// Which limit of the scenario a row states (named as in the scenario file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// `ego.start` at `t0`.
    Start,
    /// `ego.goal` (a point) at `tf`.
    Goal,
    /// `ego.goal_lane` and its `goal_x1` window at `tf`.
    GoalLane,
    /// `limits.x1` on every waypoint after the start.
    X1Bound,
    /// `limits.x2` on every waypoint after the start.
    X2Bound,
    X1SpeedMax,
    X1SpeedMin,
    LateralSpeedMax,
    /// `limits.speed_max` on the speed `‖Δw‖/h` of each piece.
    SpeedMax,
    /// `ego.heading_max`: `|Δx2| ≤ tan(θ_max) Δx1`.
    HeadingMax,
    /// `limits.velocity_change_max` between consecutive pieces, and between
    /// the ego's initial velocity and the first piece.
    VelocityChangeMax,
}

impl Limit {
    /// The scenario field the limit comes from.
    pub fn field(&self) -> &'static str {
        match self {
            Limit::Start => "ego.start",
            Limit::Goal => "ego.goal",
            Limit::GoalLane => "ego.goal_lane/goal_x1",
            Limit::X1Bound => "limits.x1",
            Limit::X2Bound => "limits.x2",
            Limit::X1SpeedMax => "limits.x1_speed_max",
            Limit::X1SpeedMin => "limits.x1_speed_min",
            Limit::LateralSpeedMax => "limits.lateral_speed_max",
            Limit::SpeedMax => "limits.speed_max",
            Limit::HeadingMax => "ego.heading_max",
            Limit::VelocityChangeMax => "limits.velocity_change_max",
        }
    }
}

/// One labelled linear row: `Σ a x = rhs` (`equality`) or `Σ a x ≤ rhs`.
/// Reports show `(Σ a x − shift)/per` against `(rhs − shift)/per`: `per` is
/// the piece's duration for rows on displacements (so that speeds show), and
/// for the first velocity change `shift` takes the initial velocity out.
#[derive(Debug, Clone)]
pub struct LinearLimit {
    pub limit: Limit,
    /// The piece (for waypoint limits: the waypoint) the row is about.
    pub index: usize,
    /// What `Σ a x − shift` measures, for reports.
    pub what: &'static str,
    pub equality: bool,
    pub row: Row,
    pub shift: f64,
    pub per: f64,
}

/// The linear limits of a scenario at knot times `times`.
pub fn linear_limits(sc: &Scenario, times: &[f64]) -> Vec<LinearLimit> {
    let s = times.len() - 1;
    let l = &sc.limits;
    let mut out = Vec::new();
    let mut push = |limit, index, what, equality, terms, rhs, (shift, per)| {
        out.push(LinearLimit {
            limit,
            index,
            what,
            equality,
            row: Row::new(terms, rhs),
            shift,
            per,
        })
    };
    // Rows on values, and rows on displacements over `h`.
    const AS_IS: (f64, f64) = (0.0, 1.0);
    const AXIS: [&str; 2] = ["x1", "x2"];
    for a in 0..2 {
        push(
            Limit::Start,
            0,
            AXIS[a],
            true,
            vec![(wvar(0, a), 1.0)],
            sc.ego.start[a],
            AS_IS,
        );
    }
    match sc.ego.goal {
        Goal::Point(g) => {
            for a in 0..2 {
                push(
                    Limit::Goal,
                    s,
                    AXIS[a],
                    true,
                    vec![(wvar(s, a), 1.0)],
                    g[a],
                    AS_IS,
                );
            }
        }
        Goal::Lane {
            x2, x1_min, x1_max, ..
        } => {
            push(
                Limit::GoalLane,
                s,
                "x2",
                true,
                vec![(wvar(s, 1), 1.0)],
                x2,
                AS_IS,
            );
            push(
                Limit::GoalLane,
                s,
                "x1",
                false,
                vec![(wvar(s, 0), 1.0)],
                x1_max,
                AS_IS,
            );
            push(
                Limit::GoalLane,
                s,
                "-x1",
                false,
                vec![(wvar(s, 0), -1.0)],
                -x1_min,
                AS_IS,
            );
        }
    }
    // Environment bounds on every waypoint (the pieces stay inside: boxes are convex).
    // x2 keeps the ego on the road: the tracking tube must stay inside too.
    let m = sc.ego.tracking_margin;
    let x2 = l.x2.map(|[lo, hi]| [lo + m, hi - m]);
    for (axis, limit, b) in [(0usize, Limit::X1Bound, l.x1), (1, Limit::X2Bound, x2)] {
        if let Some([lo, hi]) = b {
            for i in 1..=s {
                let (up, down) = [("x1", "-x1"), ("x2", "-x2")][axis];
                push(limit, i, up, false, vec![(wvar(i, axis), 1.0)], hi, AS_IS);
                push(
                    limit,
                    i,
                    down,
                    false,
                    vec![(wvar(i, axis), -1.0)],
                    -lo,
                    AS_IS,
                );
            }
        }
    }
    let tan_h = sc.ego.heading_max.map(|h| h.tan());
    for i in 1..=s {
        let piece = i - 1;
        let h = times[i] - times[i - 1];
        let per_h = (0.0, h);
        // (w_i − w_{i−1}) along `axis`, times `k`.
        let d = |axis: usize, k: f64| vec![(wvar(i, axis), k), (wvar(i - 1, axis), -k)];
        if let Some(v) = l.x1_speed_max {
            push(
                Limit::X1SpeedMax,
                piece,
                "x1 speed",
                false,
                d(0, 1.0),
                v * h,
                per_h,
            );
        }
        if let Some(v) = l.x1_speed_min {
            push(
                Limit::X1SpeedMin,
                piece,
                "-x1 speed",
                false,
                d(0, -1.0),
                -v * h,
                per_h,
            );
        }
        if let Some(v) = l.lateral_speed_max {
            push(
                Limit::LateralSpeedMax,
                piece,
                "x2 speed",
                false,
                d(1, 1.0),
                v * h,
                per_h,
            );
            push(
                Limit::LateralSpeedMax,
                piece,
                "-x2 speed",
                false,
                d(1, -1.0),
                v * h,
                per_h,
            );
        }
        if let Some(th) = tan_h {
            // |Δx2| ≤ tan(θ_max) Δx1 (implies Δx1 ≥ 0).
            for (sign, what) in [
                (1.0, "x2 speed - tan(heading_max) x1 speed"),
                (-1.0, "(-x2 speed) - tan(heading_max) x1 speed"),
            ] {
                let mut t = d(1, sign);
                t.extend(d(0, -th));
                push(Limit::HeadingMax, piece, what, false, t, 0.0, per_h);
            }
        }
        if let Some(dv) = l.velocity_change_max {
            const CHANGE: [[&str; 2]; 2] = [
                ["x1 velocity increase", "x1 velocity decrease"],
                ["x2 velocity increase", "x2 velocity decrease"],
            ];
            for axis in 0..2 {
                let (terms, vel0) = if i >= 2 {
                    let hp = times[i - 1] - times[i - 2];
                    // (w_i − w_{i−1})/h − (w_{i−1} − w_{i−2})/hp
                    let terms = vec![
                        (wvar(i, axis), 1.0 / h),
                        (wvar(i - 1, axis), -1.0 / h - 1.0 / hp),
                        (wvar(i - 2, axis), 1.0 / hp),
                    ];
                    (terms, 0.0)
                } else if let Some(v0) = sc.ego.initial_velocity() {
                    let terms = vec![(wvar(1, axis), 1.0 / h), (wvar(0, axis), -1.0 / h)];
                    (terms, v0[axis])
                } else {
                    continue;
                };
                let neg = terms.iter().map(|&(j, a)| (j, -a)).collect();
                let [up, down] = CHANGE[axis];
                push(
                    Limit::VelocityChangeMax,
                    piece,
                    up,
                    false,
                    terms,
                    dv + vel0,
                    (vel0, 1.0),
                );
                push(
                    Limit::VelocityChangeMax,
                    piece,
                    down,
                    false,
                    neg,
                    dv - vel0,
                    (-vel0, 1.0),
                );
            }
        }
    }
    out
}

/// Adds the end-point, goal, limit and bound constraints at knot times `times`.
pub fn add_linear_constraints(conic: &mut Conic, sc: &Scenario, times: &[f64]) {
    for l in linear_limits(sc, times) {
        if l.equality {
            conic.eq(l.row);
        } else {
            conic.le(l.row);
        }
    }
}

/// Adds path-length epigraph variables `r_i ≥ ‖w_i − w_{i−1}‖` (seed eq. (11a))
/// with unit cost; with `speed_max`, also `r_i ≤ v_max h`. Returns the first `r`.
pub fn add_length_objective(conic: &mut Conic, sc: &Scenario, times: &[f64]) -> usize {
    let s = times.len() - 1;
    let r0 = conic.add_vars(s);
    for i in 1..=s {
        let r = r0 + i - 1;
        conic.q[r] = 1.0;
        // s = b − A x ∈ SOC: (r, w_i − w_{i−1}).
        conic.soc(vec![
            Row::new(vec![(r, -1.0)], 0.0),
            Row::new(vec![(wvar(i, 0), -1.0), (wvar(i - 1, 0), 1.0)], 0.0),
            Row::new(vec![(wvar(i, 1), -1.0), (wvar(i - 1, 1), 1.0)], 0.0),
        ]);
        if let Some(v) = sc.limits.speed_max {
            conic.le(Row::new(vec![(r, 1.0)], v * (times[i] - times[i - 1])));
        }
    }
    r0
}

/// Relative tolerance of [`check`] for the solvers' round-off: a row
/// `Σ a x ≤ b` passes when `Σ a x − b ≤ TOLERANCE · max(1, |b|, Σ|a x|)`
/// (an equality when `|Σ a x − b|` does). Clarabel's solutions keep their
/// constraints to about 1e-8 relative.
pub const TOLERANCE: f64 = 1e-6;

/// How a broken limit's value stands to its bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Relation {
    /// `value ≤ bound` is required.
    AtMost,
    /// `value ≥ bound` is required.
    AtLeast,
    /// `value = bound` is required.
    Equal,
}

/// A limit a trajectory breaks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitViolation {
    pub limit: Limit,
    /// The piece (for waypoint limits: the waypoint).
    pub index: usize,
    pub what: String,
    pub relation: Relation,
    pub value: f64,
    pub bound: f64,
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let at = match self.limit {
            Limit::Start | Limit::Goal | Limit::GoalLane | Limit::X1Bound | Limit::X2Bound => {
                "waypoint"
            }
            _ => "piece",
        };
        let rel = match self.relation {
            Relation::AtMost => "exceeds",
            Relation::AtLeast => "is below",
            Relation::Equal => "must equal",
        };
        // Six decimals, without trailing zeros: 13.999999999999998 shows as 14.
        let show = |x: f64| {
            let s = format!("{x:.6}");
            let s = s.trim_end_matches('0').trim_end_matches('.');
            if s == "-0" {
                "0".to_string()
            } else {
                s.to_string()
            }
        };
        write!(
            f,
            "{} on {at} {}: {} = {} {rel} {}",
            self.limit.field(),
            self.index,
            self.what,
            show(self.value),
            show(self.bound)
        )
    }
}

/// Every limit of the scenario that `traj` breaks, beyond [`TOLERANCE`]:
/// exactly the rows of [`linear_limits`] at the trajectory's own knot times,
/// and `speed_max` on every piece. Empty when the trajectory keeps them all.
pub fn check(sc: &Scenario, traj: &Trajectory) -> Vec<LimitViolation> {
    let x: Vec<f64> = traj.waypoints.iter().flat_map(|p| [p[0], p[1]]).collect();
    let passes = |value: f64, bound: f64, scale: f64, equality: bool| {
        let gap = value - bound;
        let tol = TOLERANCE * scale.max(bound.abs()).max(1.0);
        if equality {
            gap.abs() <= tol
        } else {
            gap <= tol
        }
    };
    let mut out = Vec::new();
    for l in linear_limits(sc, &traj.times) {
        let value: f64 = l.row.terms.iter().map(|&(j, a)| a * x[j]).sum();
        let scale: f64 = l.row.terms.iter().map(|&(j, a)| (a * x[j]).abs()).sum();
        if !passes(value, l.row.rhs, scale, l.equality) {
            let (value, bound) = ((value - l.shift) / l.per, (l.row.rhs - l.shift) / l.per);
            // A row `−y ≤ −b` is reported as `y` below `b`.
            let (what, relation, value, bound) = match l.what.strip_prefix('-') {
                _ if l.equality => (l.what, Relation::Equal, value, bound),
                Some(y) => (y, Relation::AtLeast, -value, -bound),
                None => (l.what, Relation::AtMost, value, bound),
            };
            out.push(LimitViolation {
                limit: l.limit,
                index: l.index,
                what: what.to_string(),
                relation,
                value,
                bound,
            });
        }
    }
    if let Some(v) = sc.limits.speed_max {
        for i in 0..traj.pieces() {
            let (a, b) = (traj.waypoints[i], traj.waypoints[i + 1]);
            let h = traj.times[i + 1] - traj.times[i];
            let speed = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt() / h;
            if !passes(speed, v, speed, false) {
                out.push(LimitViolation {
                    limit: Limit::SpeedMax,
                    index: i,
                    what: "speed".to_string(),
                    relation: Relation::AtMost,
                    value: speed,
                    bound: v,
                });
            }
        }
    }
    out
}
