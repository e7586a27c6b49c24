"""One MCAP log per episode from its trace (``EpisodeTrace``), with ``deltalane._core.EpisodeLog``.

The log holds the road, the plan (if any), the obstacles' expected paths, per
step the footprints of the ego and of every vehicle with the Cantelli risk
bound of each vehicle obstacle at the ego's centre, the footprint clearance
[m] and the obstacle's Δ_j-contour (at the Δ_j the planner enforced), and the
episode's events (plan, fallback, collisions, overlaps, containment
violations). Times are simulation seconds (must be ≥ 0). The whole log is
written by one call into Rust, which computes the risk bounds and contours
from the scenario and the trace; ``deltalane replay`` and ``deltalane logs``
read it back.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from deltalane._core import EpisodeLog, EpisodeTrace, Plan, Scenario

__all__ = ["EpisodeLogger"]


class EpisodeLogger:
    """Writes episode logs for one scenario; built once per worker.

    It keeps one :class:`deltalane._core.EpisodeLog` per Δ, which computes the
    expected paths and contours (they depend on the distribution only) once
    and reuses them for every episode.

    :param scenario: the scenario the episodes play.
    :param road_x: the x1 range [m] over which the lanes are drawn.
    """

    def __init__(self, scenario: Scenario, road_x: tuple[float, float]) -> None:
        self.scenario = scenario
        self.road_x = (float(road_x[0]), float(road_x[1]))
        self._logs: dict[float, EpisodeLog] = {}

    def write(
        self,
        path: str | Path,
        episode: dict[str, Any],
        trace: EpisodeTrace,
        plan: Plan | None,
        delta: float,
    ) -> Path:
        """Writes the log of ``episode`` (its summary, :func:`deltalane.sim.play.episode_summary`)
        and its ``trace`` to ``path``; the file is complete when this returns."""
        path = Path(path)
        log = self._logs.get(float(delta))
        if log is None:
            log = self._logs[float(delta)] = EpisodeLog(self.scenario, float(delta), self.road_x)
        log.write_episode(
            path,
            trace=trace,
            plan=plan,
            seed=int(episode["seed"]),
            sample=int(episode["k"]),
            planner=str(episode["planner"]),
            plan_status=str(episode["plan_status"]),
            eta=episode["eta"],
            events=_simulator_events(episode, trace),
        )
        return path


def _simulator_events(ep: dict[str, Any], trace: EpisodeTrace) -> list[tuple[float, str, str]]:
    """The events the trace does not record: the plan's result, a fallback, a simulator collision."""
    t0 = float(trace.row(0)["t"])
    events = [(t0, "info", f"{ep['planner']} plan {ep['plan_status']}")]
    if ep["fallback"]:
        events.append((t0, "warning", f"fallback, the ego keeps its lane: {ep['fallback_reason']}"))
    if ep["sim_collision"]:
        text = f"simulator collision with {ep['sim_collision_vehicle']} ({ep['sim_collision_kind']})"
        events.append((ep["sim_collision_time"], "error", text))
    return events
