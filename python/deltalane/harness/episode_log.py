"""One MCAP log per episode from its trace (``EpisodeTrace``), with ``deltalane._core.EpisodeWriter``.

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

from deltalane._core import EpisodeTrace, EpisodeWriter, Plan, Scenario

__all__ = ["EpisodeLogger"]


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
        self.vehicle_obstacles = [j for j, o in enumerate(scenario.obstacles()) if o.get("kind") == "vehicle"]
        self._cache: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def write(
        self,
        path: str | Path,
        episode: dict[str, Any],
        trace: EpisodeTrace,
        plan: Plan | None,
        delta: float,
    ) -> Path:
        """Writes the log of ``episode`` (its summary, :func:`deltalane.sim.episode.episode_summary`)
        and its ``trace`` to ``path``; the file is complete when this returns."""
        sc, path = self.scenario, Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        columns = trace.columns()
        t = columns["t"]
        t0, tn = float(t[0]), float(t[-1])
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
                w.log_road(self.road.lanes, self.road.lane_width, *self.road_x)
            if plan is not None:
                w.log_plan(t0, [tuple(p) for p in plan.waypoints], list(plan.times))
            names = trace.vehicle_names
            paths, contours = self._of_distribution(t, delta)
            w.log_expected_paths({n: p for n, p in zip(names, paths, strict=True)})
            self._events(w, episode, t0)
            self._steps(w, columns, names, contours)
            if episode["model_collision_time"] is not None:
                w.log_event(
                    episode["model_collision_time"],
                    "warning",
                    f"model set entered: the ego's centre is inside {episode['model_collision_vehicle']}",
                )
            for at, name in trace.violations():
                text = f"containment violation: footprints overlap {name} outside its model set"
                w.log_event(at, "error", text)
            w.log_event(tn, "info", f"episode end after {episode['steps']} steps")
        return path

    def _steps(
        self, w: EpisodeWriter, columns: dict[str, np.ndarray], names: list[str], contours: np.ndarray
    ) -> None:
        """Every step's footprints, risk bounds, clearances and contours, in one call."""
        t, ego = columns["t"], columns["ego"]
        x1, x2 = ego[:, 0].copy(), ego[:, 1].copy()
        risk = np.array([self.scenario.risk_bound(j, x1, x2, t) for j in self.vehicle_obstacles]).T
        risk = np.ascontiguousarray(risk.reshape(len(t), len(names)))
        w.log_steps(t, ego, names, columns["vehicles"], risk, columns["clearances"], contours)

    def _of_distribution(
        self, times: np.ndarray, delta: float
    ) -> tuple[list[list[tuple[float, float]]], np.ndarray]:
        """The expected centre paths of the vehicle obstacles and their Δ-contours at ``times``
        ((steps, vehicles, rays, 2); rays without a boundary point are NaN).

        They depend on the distribution only, not on the sample, so they are
        computed once and reused by every episode whose times they cover.
        """
        n = len(times)
        cached = self._cache.get(float(delta))
        if cached is None or len(cached[0]) < n or not np.array_equal(cached[0][:n], times):
            sc = self.scenario
            paths = np.array(
                [sc.expected_centre(j, times.tolist()) for j in self.vehicle_obstacles], dtype=float
            )
            points = np.full((n, len(self.vehicle_obstacles), CONTOUR_RAYS, 2), np.nan)
            for k, t in enumerate(times.tolist()):
                for i, j in enumerate(self.vehicle_obstacles):
                    found = sc.contour_points(j, t, delta, CONTOUR_RAYS)
                    if found:  # rays without a boundary point stay NaN (left out of the log)
                        points[k, i, : len(found)] = found
            cached = (times.copy(), paths.reshape(len(self.vehicle_obstacles), n, 2), points)
            self._cache[float(delta)] = cached
        _, paths, points = cached
        return [p[:n].tolist() for p in paths], points[:n]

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
