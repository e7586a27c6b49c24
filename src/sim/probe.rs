//! The model-level outcome of a sampled episode: which obstacles' sets
//! contain a point (the ego's centre) at a time.

use crate::poly::Poly;
use crate::scenario::Scenario;

/// The obstacles of one episode with the sampled η fixed in every `P`: built
/// for a scenario and a sampled η; [`super::Trace`] measures each step with it.
///
/// Surrounding vehicle `i` is the `i`-th obstacle of kind `vehicle`; the
/// other obstacles (polynomial sets with no simulated body) count only for
/// the model-level outcome.
#[derive(Debug, Clone)]
pub struct StepProbe {
    /// Each obstacle's polynomials `P_i` at the sampled η, over `(x1, x2, t)`.
    polys: Vec<Vec<Poly>>,
    vehicle_obstacles: Vec<usize>,
}

impl StepProbe {
    /// `eta` holds the parameter values in the order of `scenario.params`.
    pub fn new(scenario: &Scenario, eta: &[f64]) -> Result<Self, String> {
        if eta.len() != scenario.params.len() {
            return Err(format!(
                "eta has {} values, the scenario has {} parameters",
                eta.len(),
                scenario.params.len()
            ));
        }
        Ok(Self {
            polys: scenario
                .obstacles
                .iter()
                .map(|o| o.polys.iter().map(|p| p.fix_tail(eta)).collect())
                .collect(),
            vehicle_obstacles: (0..scenario.obstacles.len())
                .filter(|&j| scenario.obstacles[j].vehicle().is_some())
                .collect(),
        })
    }

    /// The number of surrounding vehicles (vehicle obstacles).
    pub fn vehicles(&self) -> usize {
        self.vehicle_obstacles.len()
    }

    /// The index (among all obstacles) of surrounding vehicle `i`'s obstacle.
    pub fn vehicle_obstacle(&self, i: usize) -> usize {
        self.vehicle_obstacles[i]
    }

    /// Appends to `out` the indices, increasing, of the obstacles whose set
    /// `{P_i(x, t, η) ≥ 0 for every i}` contains the point `(x, y)` at time `t` \[s\].
    pub fn inside_into(&self, t: f64, x: f64, y: f64, out: &mut Vec<usize>) {
        let vars = [x, y, t];
        out.extend(
            (0..self.polys.len()).filter(|&j| self.polys[j].iter().all(|p| p.eval(&vars) >= 0.0)),
        );
    }
}
