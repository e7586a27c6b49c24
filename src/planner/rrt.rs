//! `rrt-sos`: a sampling-based planner in space–time (seed §4.2, remark
//! after Figure 3, and Figure 6) whose every edge is a linear piece checked
//! against every contour constraint on its whole time interval — the exact
//! minimum of each constraint polynomial on the piece, no time samples — and
//! whose final path is certified by the same SOS certificate as `sos`.
//!
//! Nodes are `(x, t)` with time increasing along every edge; edges respect
//! the linear limits (speed, lateral speed, heading, bounds). Sampling is
//! deterministic (seeded from the scenario's hash), so a scenario always gives
//! the same plan. The path found is shortened greedily (each node connects to
//! the farthest later node it can reach by a valid edge).

use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};

use super::constraint::ConstraintSet;
use crate::scenario::{Goal, Scenario};
use crate::trajectory::Trajectory;

/// RRT settings; every field has a documented default.
#[derive(Debug, Clone)]
pub struct RrtSettings {
    /// Samples before giving up (default 4000).
    pub max_samples: usize,
    /// Probability of sampling the goal (default 0.2).
    pub goal_bias: f64,
    /// Longest edge as a fraction of the horizon (default 0.25).
    pub max_edge_time: f64,
    /// Margin every contour constraint keeps, normalised (default 1e-6).
    pub margin: f64,
}

impl Default for RrtSettings {
    fn default() -> Self {
        Self {
            max_samples: 4000,
            goal_bias: 0.2,
            max_edge_time: 0.25,
            margin: 1e-6,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Node {
    x: [f64; 2],
    t: f64,
    parent: Option<usize>,
}

/// The space–time search.
pub struct Rrt<'a> {
    sc: &'a Scenario,
    constraints: &'a ConstraintSet,
    set: RrtSettings,
    v_max: f64,
    lo: [f64; 2],
    hi: [f64; 2],
}

/// Why a search stopped without a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stopped {
    /// `max_samples` were drawn.
    MaxSamples,
    /// The plan's time budget ran out.
    TimeLimit,
}

/// What the search returns.
pub struct RrtOutcome {
    pub waypoints: Vec<[f64; 2]>,
    pub times: Vec<f64>,
    pub samples: usize,
}

impl<'a> Rrt<'a> {
    pub fn new(sc: &'a Scenario, constraints: &'a ConstraintSet, set: RrtSettings) -> Self {
        let g = sc.goal_point();
        let s = sc.ego.start;
        let dur = sc.tf - sc.t0;
        let dist = ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2)).sqrt();
        let l = &sc.limits;
        let v_max = l
            .speed_max
            .or(l.x1_speed_max.map(|v| v * 1.2))
            .unwrap_or(3.0 * dist / dur)
            .max(1e-9);
        let span = dist.max(1e-6);
        let mut lo = [s[0].min(g[0]) - 0.75 * span, s[1].min(g[1]) - 0.75 * span];
        let mut hi = [s[0].max(g[0]) + 0.75 * span, s[1].max(g[1]) + 0.75 * span];
        if let Goal::Lane { x1_max, .. } = sc.ego.goal {
            hi[0] = hi[0].max(x1_max);
        }
        for (axis, b) in [(0, l.x1), (1, l.x2)] {
            if let Some([a, bb]) = b {
                lo[axis] = a;
                hi[axis] = bb;
            }
        }
        Self {
            sc,
            constraints,
            set,
            v_max,
            lo,
            hi,
        }
    }

    /// Whether the straight piece `(a, ta) → (b, tb)` keeps every limit and
    /// every contour constraint on its whole interval (exact minima).
    pub fn edge_ok(
        &self,
        a: [f64; 2],
        ta: f64,
        b: [f64; 2],
        tb: f64,
        prev_vel: Option<[f64; 2]>,
    ) -> bool {
        let h = tb - ta;
        if !(h > 0.0) {
            return false;
        }
        let v = [(b[0] - a[0]) / h, (b[1] - a[1]) / h];
        let l = &self.sc.limits;
        let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
        if l.speed_max.is_some_and(|m| speed > m)
            || l.x1_speed_max.is_some_and(|m| v[0] > m)
            || l.x1_speed_min.is_some_and(|m| v[0] < m)
            || l.lateral_speed_max.is_some_and(|m| v[1].abs() > m)
            || self
                .sc
                .ego
                .heading_max
                .is_some_and(|th| v[1].abs() > th.tan() * v[0])
        {
            return false;
        }
        if let (Some(dv), Some(p)) = (l.velocity_change_max, prev_vel) {
            if (v[0] - p[0]).abs() > dv || (v[1] - p[1]).abs() > dv {
                return false;
            }
        }
        for (axis, bnd) in [(0, l.x1), (1, l.x2)] {
            if let Some([lo, hi]) = bnd {
                if b[axis] < lo || b[axis] > hi {
                    return false;
                }
            }
        }
        let piece = Trajectory {
            times: vec![ta, tb],
            waypoints: vec![a, b],
        };
        // Every obstacle: all the constraints of one of its polynomials.
        let set = self.constraints;
        set.alternatives.iter().all(|alts| {
            alts.iter().any(|ms| {
                ms.iter().all(|&m| {
                    let c = &set.constraints[m];
                    let mut p = piece.compose_piece(&c.g, 0);
                    p.c[0] -= c.offset(ta, tb);
                    let scale = p.c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    p.min_on(0.0, 1.0).0 >= self.set.margin * scale
                })
            })
        })
    }

    /// The velocity nearest to `v` (axis by axis) that keeps the speed
    /// limits, the heading bound and the velocity change from `prev`.
    fn clip_velocity(&self, v: [f64; 2], prev: Option<[f64; 2]>) -> [f64; 2] {
        let l = &self.sc.limits;
        let mut v = v;
        if let (Some(dv), Some(p)) = (l.velocity_change_max, prev) {
            v = [
                v[0].clamp(p[0] - dv, p[0] + dv),
                v[1].clamp(p[1] - dv, p[1] + dv),
            ];
        }
        let (lo1, hi1) = (
            l.x1_speed_min.unwrap_or(f64::NEG_INFINITY),
            l.x1_speed_max.unwrap_or(f64::INFINITY),
        );
        v[0] = v[0].clamp(lo1, hi1);
        let mut lat = l.lateral_speed_max.unwrap_or(f64::INFINITY);
        if let Some(th) = self.sc.ego.heading_max {
            lat = lat.min(th.tan() * v[0].max(0.0));
        }
        v[1] = v[1].clamp(-lat, lat);
        let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
        if speed > self.v_max {
            v = [v[0] * self.v_max / speed, v[1] * self.v_max / speed];
        }
        v
    }

    /// The goal point to connect `node` to: for a goal lane, the point of
    /// the lane the node reaches at `tf` keeping its velocity's `x1`
    /// component `vel` (clamped into the goal's `x1` range), so that the
    /// connecting edge keeps the velocity-change limit when it can.
    fn goal_from(&self, node: Node, vel: Option<[f64; 2]>, rng: &mut SmallRng) -> [f64; 2] {
        match (self.sc.ego.goal, vel) {
            (
                Goal::Lane {
                    x2, x1_min, x1_max, ..
                },
                Some(v),
            ) => {
                let x1 = node.x[0] + v[0] * (self.sc.tf - node.t);
                [x1.clamp(x1_min, x1_max), x2]
            }
            _ => self.goal_sample(rng),
        }
    }

    fn goal_sample(&self, rng: &mut SmallRng) -> [f64; 2] {
        match self.sc.ego.goal {
            Goal::Point(g) => g,
            Goal::Lane {
                x2, x1_min, x1_max, ..
            } => [rng.random_range(x1_min..=x1_max), x2],
        }
    }

    /// Velocity of the edge into node `i` (`None` at the root).
    fn velocity(nodes: &[Node], i: usize) -> Option<[f64; 2]> {
        let n = nodes[i];
        let q = nodes[n.parent?];
        let h = n.t - q.t;
        Some([(n.x[0] - q.x[0]) / h, (n.x[1] - q.x[1]) / h])
    }

    /// Runs the search until a path is found, `max_samples` are drawn or
    /// `deadline` passes (checked before every sample).
    pub fn search(&self, deadline: Option<std::time::Instant>) -> Result<RrtOutcome, Stopped> {
        let sc = self.sc;
        let mut rng = SmallRng::seed_from_u64(sc.hash ^ 0x0005_EED0_FA11);
        let v0 = sc.ego.initial_velocity();
        let mut nodes = vec![Node {
            x: sc.ego.start,
            t: sc.t0,
            parent: None,
        }];
        let max_dt = self.set.max_edge_time * (sc.tf - sc.t0);
        let prev = |nodes: &[Node], i: usize| {
            if nodes[i].parent.is_none() {
                v0
            } else {
                Self::velocity(nodes, i)
            }
        };
        for it in 0..self.set.max_samples {
            if super::out_of_time(deadline) {
                return Err(Stopped::TimeLimit);
            }
            // Try the goal from the newest node first.
            let last = nodes.len() - 1;
            let goal = self.goal_from(nodes[last], prev(&nodes, last), &mut rng);
            if self.edge_ok(
                nodes[last].x,
                nodes[last].t,
                goal,
                sc.tf,
                prev(&nodes, last),
            ) {
                nodes.push(Node {
                    x: goal,
                    t: sc.tf,
                    parent: Some(last),
                });
                return Ok(self.finish(&nodes, nodes.len() - 1, it + 1, v0));
            }
            let (target, tt) = if rng.random::<f64>() < self.set.goal_bias {
                (goal, sc.tf)
            } else {
                (
                    [
                        rng.random_range(self.lo[0]..=self.hi[0]),
                        rng.random_range(self.lo[1]..=self.hi[1]),
                    ],
                    rng.random_range(sc.t0..sc.tf),
                )
            };
            // Nearest earlier node, in distance plus speed-scaled time.
            let mut best: Option<(usize, f64)> = None;
            for (i, n) in nodes.iter().enumerate() {
                if n.t >= tt {
                    continue;
                }
                let d = ((target[0] - n.x[0]).powi(2) + (target[1] - n.x[1]).powi(2)).sqrt()
                    + self.v_max * (tt - n.t) * 0.1;
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((i, d));
                }
            }
            let Some((i, _)) = best else { continue };
            let n = nodes[i];
            // Steer: at most max_dt long and within the speed bound.
            let mut t_new = tt.min(n.t + max_dt);
            if t_new >= sc.tf {
                t_new = sc.tf - 1e-9 * (sc.tf - sc.t0);
            }
            let h = t_new - n.t;
            let v = self.clip_velocity(
                [
                    (target[0] - n.x[0]) / (tt - n.t),
                    (target[1] - n.x[1]) / (tt - n.t),
                ],
                prev(&nodes, i),
            );
            let x_new = [n.x[0] + h * v[0], n.x[1] + h * v[1]];
            if self.edge_ok(n.x, n.t, x_new, t_new, prev(&nodes, i)) {
                nodes.push(Node {
                    x: x_new,
                    t: t_new,
                    parent: Some(i),
                });
            }
        }
        Err(Stopped::MaxSamples)
    }

    /// The path to `goal`, shortened greedily: from each kept node, the
    /// farthest later node of the path reachable by an edge that keeps every
    /// limit with the velocity the node is entered with, *and* from which
    /// the path's own next edge still keeps the velocity-change limit with
    /// the shortcut's velocity. The path's own edge `i → i+1` always
    /// qualifies when `i` is entered with the path's velocity, so every kept
    /// node has a valid way on and the returned path keeps every limit
    /// (a shortcut that only checked its own edge could leave the next edge
    /// breaking `velocity_change_max`: the highway scenario once had a jump
    /// of 6.46 m/s against a limit of 5).
    fn finish(
        &self,
        nodes: &[Node],
        goal: usize,
        samples: usize,
        v0: Option<[f64; 2]>,
    ) -> RrtOutcome {
        let mut path = vec![goal];
        while let Some(p) = nodes[*path.last().unwrap()].parent {
            path.push(p);
        }
        path.reverse();
        let pts: Vec<([f64; 2], f64)> = path.iter().map(|&i| (nodes[i].x, nodes[i].t)).collect();
        let vel_of = |i: usize, j: usize| {
            let h = pts[j].1 - pts[i].1;
            [
                (pts[j].0[0] - pts[i].0[0]) / h,
                (pts[j].0[1] - pts[i].0[1]) / h,
            ]
        };
        let last = pts.len() - 1;
        let edge =
            |i: usize, j: usize, vel| self.edge_ok(pts[i].0, pts[i].1, pts[j].0, pts[j].1, vel);
        let mut out = vec![pts[0]];
        let mut i = 0;
        let mut vel = v0;
        while i < last {
            let mut j = last;
            while j > i + 1
                && !(edge(i, j, vel) && (j == last || edge(j, j + 1, Some(vel_of(i, j)))))
            {
                j -= 1;
            }
            vel = Some(vel_of(i, j));
            out.push(pts[j]);
            i = j;
        }
        RrtOutcome {
            waypoints: out.iter().map(|p| p.0).collect(),
            times: out.iter().map(|p| p.1).collect(),
            samples,
        }
    }
}
