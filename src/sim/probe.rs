//! One step's measurements for a sampled episode.

use super::{contact, Contact, Footprint};
use crate::poly::Poly;
use crate::scenario::Scenario;

/// Measures the steps of one episode: built for a scenario and a sampled η.
///
/// Surrounding vehicle `i` is the `i`-th obstacle of kind `vehicle`; the
/// other obstacles (polynomial sets with no simulated body) count only for
/// the model-level outcome.
#[derive(Debug, Clone)]
pub struct StepProbe {
    /// Each obstacle's `P` at the sampled η, over `(x1, x2, t)`.
    polys: Vec<Poly>,
    vehicle_obstacles: Vec<usize>,
}

/// What [`StepProbe::measure`] finds at one step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepMeasurement {
    /// Ego against each surrounding vehicle, in scenario order.
    pub contacts: Vec<Contact>,
    /// Per surrounding vehicle: the ego's centre is inside its model set.
    pub model_inside: Vec<bool>,
    /// Indices of every obstacle (vehicles or not) whose model set contains
    /// the ego's centre, increasing.
    pub inside: Vec<usize>,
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
                .map(|o| o.poly.fix_tail(eta))
                .collect(),
            vehicle_obstacles: (0..scenario.obstacles.len())
                .filter(|&j| scenario.obstacles[j].vehicle().is_some())
                .collect(),
        })
    }

    /// The number of surrounding vehicles [`measure`](Self::measure) expects.
    pub fn vehicles(&self) -> usize {
        self.vehicle_obstacles.len()
    }

    /// The index (among all obstacles) of surrounding vehicle `i`'s obstacle.
    pub fn vehicle_obstacle(&self, i: usize) -> usize {
        self.vehicle_obstacles[i]
    }

    /// Appends to `out` the indices, increasing, of the obstacles whose set
    /// `{P(x, t, η) ≥ 0}` contains the point `(x, y)` at time `t` \[s\].
    pub fn inside_into(&self, t: f64, x: f64, y: f64, out: &mut Vec<usize>) {
        let vars = [x, y, t];
        out.extend((0..self.polys.len()).filter(|&j| self.polys[j].eval(&vars) >= 0.0));
    }

    /// Measures the step at time `t` \[s\]: `vehicles` in scenario order
    /// (as many as [`vehicles`](Self::vehicles)).
    pub fn measure(
        &self,
        t: f64,
        ego: &Footprint,
        vehicles: &[Footprint],
    ) -> Result<StepMeasurement, String> {
        if vehicles.len() != self.vehicle_obstacles.len() {
            return Err(format!(
                "{} simulated vehicles for {} vehicle obstacles",
                vehicles.len(),
                self.vehicle_obstacles.len()
            ));
        }
        let mut inside = Vec::new();
        self.inside_into(t, ego.x, ego.y, &mut inside);
        Ok(StepMeasurement {
            contacts: vehicles.iter().map(|v| contact(ego, v)).collect(),
            model_inside: self
                .vehicle_obstacles
                .iter()
                .map(|j| inside.binary_search(j).is_ok())
                .collect(),
            inside,
        })
    }
}
