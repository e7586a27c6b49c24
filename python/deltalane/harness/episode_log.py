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
        self._cache: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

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
            t = np.asarray(times, dtype=float)
            paths, contours = self._of_distribution(t, delta)
            w.log_expected_paths({n: p for n, p in zip(names, paths, strict=True)})
            self._events(w, episode, times[0])
            self._steps(w, trace, t, names, contours)
            model_seen = False
            for row in trace:
                t = row["t"]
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

    def _steps(
        self,
        w: EpisodeWriter,
        trace: list[dict[str, Any]],
        t: np.ndarray,
        names: list[str],
        contours: np.ndarray,
    ) -> None:
        """Every step's footprints, risk bounds, clearances and contours, in one call."""
        n, m = len(trace), len(names)
        length, width = self.ego["length"], self.ego["width"]
        ego = np.array([(r["ego"]["x"], r["ego"]["y"], r["ego"]["heading"], length, width) for r in trace])
        vehicles = np.array(
            [[(v["x"], v["y"], v["heading"], v["length"], v["width"]) for v in r["vehicles"]] for r in trace]
        ).reshape(n, m, 5)
        clearances = np.array([[v["clearance"] for v in r["vehicles"]] for r in trace]).reshape(n, m)
        x1, x2 = ego[:, 0].copy(), ego[:, 1].copy()
        risk = np.array([self.scenario.risk_bound(j, x1, x2, t) for j in self.vehicle_obstacles]).T.reshape(
            n, m
        )
        w.log_steps(t, ego, names, vehicles, np.ascontiguousarray(risk), clearances, contours)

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
