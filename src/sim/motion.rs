//! What the ego's motion in an episode adds up to, besides contact: the
//! least time-to-collision, the largest lateral acceleration and jerk, when
//! it first entered the goal lane, and whether it left the road.

use super::{BodyState, Trace};
use crate::scenario::Road;

/// The ego's motion over an episode's recorded steps ([`Trace::motion`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionSummary {
    /// The least time-to-collision \[s\] over the steps and vehicles
    /// ([`time_to_collision`]), with the vehicle (index among the
    /// surrounding vehicles) and the time of its step \[s\]; None when no
    /// vehicle ever closes in.
    pub min_ttc: Option<(f64, usize, f64)>,
    /// The largest |d²x2/dt²| \[m/s²\] (second differences of the ego's
    /// lateral position at the recorded times); None with fewer than 3 steps.
    pub max_lateral_acceleration: Option<f64>,
    /// The largest |d³x2/dt³| \[m/s³\] (differences of those accelerations);
    /// None with fewer than 4 steps.
    pub max_lateral_jerk: Option<f64>,
    /// The time of the first step with the ego's centre in `goal_lane` (on
    /// the road, nearest that lane's centre) \[s\]; None if never, or
    /// without a road or a goal lane.
    pub goal_lane_time: Option<f64>,
    /// Steps with the ego's centre off the road (beyond the outer edge of
    /// the first or last lane).
    pub off_road_steps: usize,
    /// The time of the first such step \[s\].
    pub first_off_road_time: Option<f64>,
}

/// The time \[s\] until the longitudinal gap between the ego and `other`
/// closes at their current velocities along x1 (`speed · cos heading`), for
/// a vehicle whose lateral extent overlaps the ego's (`|Δx2|` below the half
/// widths' sum: a vehicle in its way); 0 when the two also overlap
/// longitudinally; None when the vehicle is not in its way or the gap does
/// not close. Sizes are `(length, width)` \[m\].
pub fn time_to_collision(
    ego: &BodyState,
    ego_size: [f64; 2],
    other: &BodyState,
    size: [f64; 2],
) -> Option<f64> {
    if (other.y - ego.y).abs() >= 0.5 * (ego_size[1] + size[1]) {
        return None;
    }
    let dx = other.x - ego.x;
    let gap = dx.abs() - 0.5 * (ego_size[0] + size[0]);
    if gap <= 0.0 {
        return Some(0.0);
    }
    let (ve, vo) = (
        ego.speed * ego.heading.cos(),
        other.speed * other.heading.cos(),
    );
    let closing = if dx > 0.0 { ve - vo } else { vo - ve };
    (closing > 0.0).then(|| gap / closing)
}

/// The largest |second| and |third| derivative of `y` over the times `t`,
/// by divided differences: the acceleration at `t[k]` from the velocities
/// of the steps before and after it, the jerk between consecutive
/// accelerations (None when there are too few points).
pub fn max_derivatives(t: &[f64], y: &[f64]) -> (Option<f64>, Option<f64>) {
    let v: Vec<f64> = t
        .windows(2)
        .zip(y.windows(2))
        .map(|(t, y)| (y[1] - y[0]) / (t[1] - t[0]))
        .collect();
    let a: Vec<f64> = v
        .windows(2)
        .zip(t.windows(3))
        .map(|(v, t)| (v[1] - v[0]) / (0.5 * (t[2] - t[0])))
        .collect();
    let j = a
        .windows(2)
        .zip(t.windows(4))
        .map(|(a, t)| (a[1] - a[0]) / (t[2] - t[1]));
    let largest = |it: &mut dyn Iterator<Item = f64>| it.map(f64::abs).reduce(f64::max);
    (largest(&mut a.iter().copied()), largest(&mut { j }))
}

impl Trace {
    /// The ego's motion over every recorded step (see [`MotionSummary`]):
    /// lanes on `road`, the goal lane `goal_lane`.
    pub fn motion(&self, road: Option<&Road>, goal_lane: Option<usize>) -> MotionSummary {
        let mut s = MotionSummary {
            min_ttc: None,
            max_lateral_acceleration: None,
            max_lateral_jerk: None,
            goal_lane_time: None,
            off_road_steps: 0,
            first_off_road_time: None,
        };
        let ego_size = self.ego_size();
        let mut y = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            let (t, ego) = (self.times()[k], self.ego(k).state);
            y.push(ego.y);
            for (i, (v, size)) in self.vehicles(k).iter().zip(self.sizes()).enumerate() {
                if let Some(ttc) = time_to_collision(&ego, ego_size, &v.state, *size) {
                    if s.min_ttc.is_none_or(|(best, _, _)| ttc < best) {
                        s.min_ttc = Some((ttc, i, t));
                    }
                }
            }
            if let Some(road) = road {
                if road.off_road(ego.y) {
                    s.off_road_steps += 1;
                    s.first_off_road_time.get_or_insert(t);
                } else if s.goal_lane_time.is_none() && goal_lane == Some(road.lane_of(ego.y)) {
                    s.goal_lane_time = Some(t);
                }
            }
        }
        (s.max_lateral_acceleration, s.max_lateral_jerk) = max_derivatives(self.times(), &y);
        s
    }
}
