"""Per-step measurements of an episode, independent of the simulator's crash response.

For the ego and each surrounding vehicle at time ``t`` [s]: footprint overlap
and clearance [m] (:mod:`deltalane.sim.footprint`), and whether the ego's
centre is inside the scenario's obstacle set for the sampled η
(``Scenario.contains``). A step where the footprints overlap but the model
says "outside" is a containment violation: with ``scripted`` vehicles and an
ego within ``heading_max`` it is a bug of the model's containment.
"""

from __future__ import annotations

from typing import Any

from deltalane._core import Scenario
from deltalane.sim.footprint import Rect, overlap_and_clearance

__all__ = ["StepProbe", "footprint_of"]


def footprint_of(vehicle: Any) -> Rect:
    """The rectangle of a highway-env vehicle (its ``polygon()``)."""
    x, y = float(vehicle.position[0]), float(vehicle.position[1])
    return Rect(x, y, float(vehicle.heading), float(vehicle.LENGTH), float(vehicle.WIDTH))


class StepProbe:
    """Measures one step; built once per episode for a scenario and a sampled η.

    ``eta`` holds the parameter values in the order of ``scenario.params()``.
    Surrounding vehicle i is the i-th obstacle of kind ``vehicle``; the other
    obstacles (polynomial sets with no simulated body) only count for the
    model-level outcome ``inside``.
    """

    def __init__(self, scenario: Scenario, eta: list[float]) -> None:
        self.scenario = scenario
        self.eta = [float(v) for v in eta]
        obstacles = scenario.obstacles()
        self.names = [o["name"] for o in obstacles]
        self.vehicle_obstacles = [j for j, o in enumerate(obstacles) if o.get("kind") == "vehicle"]
        self.other_obstacles = [j for j, o in enumerate(obstacles) if o.get("kind") != "vehicle"]

    def __call__(self, t: float, ego: Any, vehicles: list[Any]) -> dict[str, Any]:
        """``{"ego", "vehicles", "inside", "violations"}`` at ``t`` [s] (plain Python values)."""
        if len(vehicles) != len(self.vehicle_obstacles):
            raise ValueError(
                f"{len(vehicles)} simulated vehicles for {len(self.vehicle_obstacles)} vehicle obstacles"
            )
        centre = [float(ego.position[0]), float(ego.position[1])]
        ego_box = footprint_of(ego)
        rows, inside, violations = [], [], []
        for j, vehicle in zip(self.vehicle_obstacles, vehicles, strict=True):
            box = footprint_of(vehicle)
            hit, gap = overlap_and_clearance(ego_box, box)
            in_model = bool(self.scenario.contains(j, centre, t, self.eta))
            rows.append(
                {
                    "name": vehicle.name,
                    "x": float(vehicle.position[0]),
                    "y": float(vehicle.position[1]),
                    "heading": float(vehicle.heading),
                    "speed": float(vehicle.speed),
                    "length": float(vehicle.LENGTH),
                    "width": float(vehicle.WIDTH),
                    "crashed": bool(vehicle.crashed),
                    "overlap": hit,
                    "clearance": gap,
                    "model_inside": in_model,
                }
            )
            if in_model:
                inside.append(self.names[j])
            if hit and not in_model:
                violations.append(vehicle.name)
        for j in self.other_obstacles:
            if self.scenario.contains(j, centre, t, self.eta):
                inside.append(self.names[j])
        ego_row = {
            "x": centre[0],
            "y": centre[1],
            "heading": float(ego.heading),
            "speed": float(ego.speed),
            "crashed": bool(ego.crashed),
        }
        return {"ego": ego_row, "vehicles": rows, "inside": inside, "violations": violations}
