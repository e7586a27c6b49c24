"""One MCAP log per episode from its trace, with ``deltalane._core.EpisodeWriter``.

The log holds the road, the plan (if any), the obstacles' expected paths, per
step the footprints of the ego and of every vehicle with the Cantelli risk
bound of each vehicle obstacle at the ego's centre and the footprint clearance
[m], and the episode's events (plan, fallback, collisions, overlaps,
containment violations). Times are simulation seconds (must be ≥ 0).
``deltalane replay`` and ``deltalane logs`` read it back.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from deltalane._core import EpisodeWriter, Plan, Scenario

__all__ = ["EpisodeLogger", "write_episode_log"]


CONTOUR_RAYS = 24
"""Points per logged Δ-contour (one per ray from the obstacle's expected centre)."""


def _certificate_summary(plan: Plan | None) -> str:
    if plan is None:
        return ""
    return json.dumps(
        {
            "planner": plan.planner,
            "status": plan.status,
            "certified": plan.certified,
            "accepted_by_planner": plan.accepted_by_planner,
            "length": plan.length,
            "iterations": plan.iterations,
            "max_risk_bound": dict(plan.max_risk_bound),
            "message": plan.message,
        }
    )


class EpisodeLogger:
    """Writes episode logs for one scenario; built once per worker (it caches the scenario's layout).

    :param scenario: the scenario the episodes play.
    :param road_x: the x1 range [m] over which the lanes are drawn.
    """

    def __init__(self, scenario: Scenario, road_x: tuple[float, float]) -> None:
        self.scenario = scenario
        self.road = scenario.road()
        self.road_x = (float(road_x[0]), float(road_x[1]))
        self.ego = scenario.ego()
        self.vehicle_obstacles = [j for j, o in enumerate(scenario.obstacles()) if o.get("kind") == "vehicle"]

    def write(
        self,
        path: str | Path,
        episode: dict[str, Any],
        trace: list[dict[str, Any]],
        plan: Plan | None,
        delta: float,
    ) -> Path:
        """Writes the log of ``episode`` (a :func:`deltalane.sim.run_episode` dict without its
        ``trace``, given apart) to ``path``; the file is complete when this returns."""
        sc, path = self.scenario, Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        times = [row["t"] for row in trace]
        with EpisodeWriter(
            path,
            scenario_name=sc.name,
            scenario_hash=sc.hash,
            seed=int(episode["seed"]),
            sample=int(episode["k"]),
            planner=str(episode["planner"]),
            delta=float(delta),
            plan_status=str(episode["plan_status"]),
            certificate_summary_json=_certificate_summary(plan),
            eta=episode["eta"],
        ) as w:
            if self.road is not None:
                w.log_road(self.road["lanes"], self.road["lane_width"], *self.road_x)
            if plan is not None:
                w.log_plan(times[0], [tuple(p) for p in plan.waypoints], list(plan.times))
            names = [v["name"] for v in trace[0]["vehicles"]]
            w.log_expected_paths(
                {n: sc.expected_centre(j, times) for n, j in zip(names, self.vehicle_obstacles, strict=True)}
            )
            self._events(w, episode, times[0])
            length, width = self.ego["length"], self.ego["width"]
            model_seen = False
            for row in trace:
                e, t = row["ego"], row["t"]
                x1, x2 = np.array([e["x"]]), np.array([e["y"]])
                w.log_step(
                    t,
                    (e["x"], e["y"], e["heading"], length, width),
                    [
                        (v["name"], (v["x"], v["y"], v["heading"], v["length"], v["width"]))
                        for v in row["vehicles"]
                    ],
                    [float(sc.risk_bound(j, x1, x2, t)[0]) for j in self.vehicle_obstacles],
                    [v["clearance"] for v in row["vehicles"]],
                )
                for name, j in zip(names, self.vehicle_obstacles, strict=True):
                    w.log_contour(t, name, sc.contour_points(j, t, delta, CONTOUR_RAYS))
                if row["inside"] and not model_seen:
                    model_seen = True
                    w.log_event(
                        t, "warning", f"model set entered: the ego's centre is inside {row['inside'][0]}"
                    )
                for name in row["violations"]:
                    w.log_event(
                        t, "error", f"containment violation: footprints overlap {name} outside its model set"
                    )
            w.log_event(times[-1], "info", f"episode end after {episode['steps']} steps")
        return path

    @staticmethod
    def _events(w: EpisodeWriter, ep: dict[str, Any], t0: float) -> None:
        w.log_event(t0, "info", f"{ep['planner']} plan {ep['plan_status']}")
        if ep["fallback"]:
            w.log_event(t0, "warning", f"fallback, the ego keeps its lane: {ep['fallback_reason']}")
        if ep["sim_collision"]:
            w.log_event(
                ep["sim_collision_time"],
                "error",
                f"simulator collision with {ep['sim_collision_vehicle']} ({ep['sim_collision_kind']})",
            )
        if ep["first_overlap_time"] is not None:
            w.log_event(ep["first_overlap_time"], "warning", "first footprint overlap")


def write_episode_log(
    path: str | Path,
    scenario: Scenario,
    episode: dict[str, Any],
    plan: Plan | None,
    delta: float,
    road_x: tuple[float, float] = (-100.0, 300.0),
) -> Path:
    """Writes the MCAP log of a :func:`deltalane.sim.run_episode` dict (``trace`` included) to ``path``."""
    trace = episode["trace"]
    rest = {k: v for k, v in episode.items() if k != "trace"}
    return EpisodeLogger(scenario, road_x).write(path, rest, trace, plan, delta)
