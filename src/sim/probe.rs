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
        let vars = [ego.x, ego.y, t];
        let inside: Vec<usize> = (0..self.polys.len())
            .filter(|&j| self.polys[j].eval(&vars) >= 0.0)
            .collect();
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
