//! The convex part of the planning problem: end points, goal window,
//! kinematic limits, heading bound and environment bounds, all linear in the
//! waypoints `w_0 … w_s` (variables `2i`, `2i+1` of the conic program).

use super::conic::{Conic, Row};
use crate::scenario::{Goal, Scenario};

#[inline]
pub fn wvar(i: usize, axis: usize) -> usize {
    2 * i + axis
}

/// Adds the end-point, goal, limit and bound constraints for `s` pieces of
/// duration `h` each (`times` are the knots).
pub fn add_linear_constraints(conic: &mut Conic, sc: &Scenario, times: &[f64]) {
    let s = times.len() - 1;
    let l = &sc.limits;
    // Start.
    for a in 0..2 {
        conic.eq(Row::new(vec![(wvar(0, a), 1.0)], sc.ego.start[a]));
    }
    // Goal.
    match sc.ego.goal {
        Goal::Point(g) => {
            for a in 0..2 {
                conic.eq(Row::new(vec![(wvar(s, a), 1.0)], g[a]));
            }
        }
        Goal::Lane {
            x2, x1_min, x1_max, ..
        } => {
            conic.eq(Row::new(vec![(wvar(s, 1), 1.0)], x2));
            conic.le(Row::new(vec![(wvar(s, 0), 1.0)], x1_max));
            conic.le(Row::new(vec![(wvar(s, 0), -1.0)], -x1_min));
        }
    }
    // Environment bounds on every waypoint (the pieces stay inside: boxes are convex).
    for (axis, b) in [(0usize, l.x1), (1, l.x2)] {
        if let Some([lo, hi]) = b {
            for i in 1..=s {
                conic.le(Row::new(vec![(wvar(i, axis), 1.0)], hi));
                conic.le(Row::new(vec![(wvar(i, axis), -1.0)], -lo));
            }
        }
    }
    let tan_h = sc.ego.heading_max.map(|h| h.tan());
    for i in 1..=s {
        let h = times[i] - times[i - 1];
        let d = |axis: usize, k: f64| vec![(wvar(i, axis), k), (wvar(i - 1, axis), -k)];
        if let Some(v) = l.x1_speed_max {
            conic.le(Row::new(d(0, 1.0), v * h));
        }
        if let Some(v) = l.x1_speed_min {
            conic.le(Row::new(d(0, -1.0), -v * h));
        }
        if let Some(v) = l.lateral_speed_max {
            conic.le(Row::new(d(1, 1.0), v * h));
            conic.le(Row::new(d(1, -1.0), v * h));
        }
        if let Some(th) = tan_h {
            // |Δx2| ≤ tan(θ_max) Δx1 (implies Δx1 ≥ 0).
            for sign in [1.0, -1.0] {
                let mut t = d(1, sign);
                t.extend(d(0, -th));
                conic.le(Row::new(t, 0.0));
            }
        }
        if let Some(dv) = l.velocity_change_max {
            for axis in 0..2 {
                if i >= 2 {
                    let hp = times[i - 1] - times[i - 2];
                    // (w_i − w_{i−1})/h − (w_{i−1} − w_{i−2})/hp
                    let terms = vec![
                        (wvar(i, axis), 1.0 / h),
                        (wvar(i - 1, axis), -1.0 / h - 1.0 / hp),
                        (wvar(i - 2, axis), 1.0 / hp),
                    ];
                    conic.le(Row::new(terms.clone(), dv));
                    conic.le(Row::new(terms.iter().map(|&(j, a)| (j, -a)).collect(), dv));
                } else if let Some(v0) = sc.ego.speed {
                    let vel0 = if axis == 0 { v0 } else { 0.0 };
                    let terms = vec![(wvar(1, axis), 1.0 / h), (wvar(0, axis), -1.0 / h)];
                    conic.le(Row::new(terms.clone(), dv + vel0));
                    conic.le(Row::new(
                        terms.iter().map(|&(j, a)| (j, -a)).collect(),
                        dv - vel0,
                    ));
                }
            }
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
