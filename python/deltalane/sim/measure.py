"""Per-step measurements of an episode, independent of the simulator's crash response.

For the ego and each surrounding vehicle at time ``t`` [s]: footprint overlap
and clearance [m] (:mod:`deltalane.sim.footprint`), and whether the ego's
centre is inside the scenario's obstacle set for the sampled η. A step where
the footprints overlap but the model says "outside" is a containment
violation: with ``scripted`` vehicles and an ego within ``heading_max`` it is
a bug of the model's containment. The computation is the crate's
``sim::StepProbe`` (``deltalane._core.StepProbe``), one call per step.
"""

from __future__ import annotations

from typing import Any

from deltalane._core import Scenario
from deltalane._core import StepProbe as _Probe

__all__ = ["StepProbe"]


class StepProbe:
    """Measures one step; built once per episode for a scenario and a sampled η.

    ``eta`` holds the parameter values in the order of ``scenario.params()``.
    Surrounding vehicle i is the i-th obstacle of kind ``vehicle``; the other
    obstacles (polynomial sets with no simulated body) only count for the
    model-level outcome ``inside``. ``names``: the obstacles' names, if the
    caller has them already (``Scenario.obstacles()`` is not free).
    """

    def __init__(self, scenario: Scenario, eta: list[float], names: list[str] | None = None) -> None:
        self.names = names if names is not None else [o["name"] for o in scenario.obstacles()]
        self._probe = _Probe(scenario, [float(v) for v in eta])

    def __call__(self, t: float, ego: Any, vehicles: list[Any]) -> dict[str, Any]:
        """``{"ego", "vehicles", "inside", "violations"}`` at ``t`` [s] (plain Python values)."""
        x, y = ego.position.tolist()
        ego_state = (x, y, float(ego.heading), float(ego.LENGTH), float(ego.WIDTH))
        states = [(*v.position.tolist(), float(v.heading), float(v.LENGTH), float(v.WIDTH)) for v in vehicles]
        overlap, clearance, model_inside, inside = self._probe.measure(t, ego_state, states)
        rows = [
            {
                "name": v.name,
                "x": s[0],
                "y": s[1],
                "heading": s[2],
                "speed": float(v.speed),
                "length": s[3],
                "width": s[4],
                "crashed": bool(v.crashed),
                "overlap": hit,
                "clearance": gap,
                "model_inside": in_model,
            }
            for v, s, hit, gap, in_model in zip(
                vehicles, states, overlap, clearance, model_inside, strict=True
            )
        ]
        return {
            "ego": {
                "x": x,
                "y": y,
                "heading": ego_state[2],
                "speed": float(ego.speed),
                "length": ego_state[3],
                "width": ego_state[4],
                "crashed": bool(ego.crashed),
            },
            "vehicles": rows,
            "inside": [self.names[j] for j in inside],
            "violations": [r["name"] for r in rows if r["overlap"] and not r["model_inside"]],
        }
