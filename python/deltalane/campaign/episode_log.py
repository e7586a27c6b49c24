"""One MCAP log per episode from its trace (``EpisodeTrace``), with ``deltalane._core.EpisodeLog``.

The log holds the road, the plan (if any), the obstacles' expected paths, per
step the footprints of the ego and of every vehicle with the Cantelli risk
bound of each vehicle obstacle at the ego's centre, the footprint clearance
[m] and the obstacle's Δ_j-contour (at the Δ_j the planner enforced), and the
episode's events (plan, fallback, collisions, overlaps, containment
violations). Times are simulation seconds (must be ≥ 0); a log's times are
stamped after its run's start (``run.json``'s ``started``, see
:func:`run_started`), so that viewers show when the run was made. The whole log is
written by one call into Rust, which computes the risk bounds and contours
from the scenario and the trace; ``deltalane replay`` and ``deltalane logs``
read it back.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

from deltalane._core import DeltalaneError, EpisodeLog, EpisodeTrace, Plan, Scenario
from deltalane.sim.replan import chosen_deltas

__all__ = ["RUN_LOG", "EpisodeLogger", "run_started", "started_of", "time_origin_ns"]

RUN_LOG = "run_log.mcap"
"""The run-level log in a run folder: the road, the expected paths and the Δ_j-contours at every
step time, which every episode of the run shares, written once (``deltalane replay`` reads it
with each episode's log)."""

#: The format of ``run.json``'s ``started`` (local time with its UTC offset, to the second).
STARTED_FORMAT = "%Y-%m-%dT%H:%M:%S%z"


def run_started() -> str:
    """A run's start, now, as ``run.json`` records it; ``SOURCE_DATE_EPOCH`` (seconds since the
    Unix epoch, the reproducible-builds convention) replaces the clock when it is set, so that two
    runs of a seed write identical logs."""
    fixed = os.environ.get("SOURCE_DATE_EPOCH")
    if fixed is None:
        return time.strftime(STARTED_FORMAT)
    try:
        when = int(fixed)
    except ValueError:
        raise DeltalaneError(
            f"SOURCE_DATE_EPOCH = {fixed!r}: expected an integer number of seconds since 1970"
        ) from None
    if not 0 <= when < 4_000_000_000:
        raise DeltalaneError(f"SOURCE_DATE_EPOCH = {fixed!r}: expected seconds between 0 and 4e9")
    return time.strftime(STARTED_FORMAT, time.localtime(when))


def started_of(run_dir: str | Path) -> str:
    """The start of the run in ``run_dir``, as its ``run.json`` records it."""
    path = Path(run_dir) / "run.json"
    try:
        return str(json.loads(path.read_text())["started"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise DeltalaneError(f"{path}: cannot read the run's start (field 'started'): {e}") from None


def time_origin_ns(started: str) -> int:
    """The log time of simulation time 0 [ns since the Unix epoch] of a run ``started`` then."""
    return int(datetime.strptime(started, STARTED_FORMAT).timestamp()) * 1_000_000_000


class EpisodeLogger:
    """Writes episode logs for one scenario; built once per worker.

    It keeps one :class:`deltalane._core.EpisodeLog` per Δ, which computes the
    expected paths and contours (they depend on the distribution only) once
    and reuses them for every episode.

    :param scenario: the scenario the episodes play.
    :param road_x: the x1 range [m] over which the lanes are drawn.
    :param started: the run's start (``run.json``'s ``started``): simulation time 0 of every log.
    :param run_dir: the run folder: what the episodes share goes once into its :data:`RUN_LOG`
        (written by the first logged episode of each worker that finds it missing, atomically;
        the episodes of a run share their step times, the horizon's) and the episodes' logs leave
        it out. None: every episode's log holds everything.
    """

    def __init__(
        self, scenario: Scenario, road_x: tuple[float, float], started: str, run_dir: str | Path | None = None
    ) -> None:
        self.scenario = scenario
        self.road_x = (float(road_x[0]), float(road_x[1]))
        self.time_origin_ns = time_origin_ns(started)
        self.run_dir = None if run_dir is None else Path(run_dir)
        self._logs: dict[tuple[float, tuple[float, ...] | None], EpisodeLog] = {}
        self._run_written = False

    def _log(self, delta: float, chosen: tuple[float, ...] | None) -> EpisodeLog:
        """The episode log writer at ``delta``, at the scenario's Δ_j or at a plan's ``chosen``."""
        key = (delta, chosen)
        if key not in self._logs:
            self._logs[key] = EpisodeLog(
                self.scenario,
                delta,
                self.road_x,
                time_origin_ns=self.time_origin_ns,
                run_file=self.run_dir is not None and chosen is None,
                deltas=chosen,
            )
        return self._logs[key]

    def write(
        self,
        path: str | Path,
        episode: dict[str, Any],
        trace: EpisodeTrace,
        plan: Plan | None,
        delta: float,
        replans: Sequence[Plan] = (),
    ) -> Path:
        """Writes the log of ``episode`` (its summary, :func:`deltalane.sim.play.episode_summary`)
        and its ``trace`` to ``path``; the file is complete when this returns. ``replans``: the
        plans the ego followed after replanning, in time order, each published on the plan topic
        at its start (:mod:`deltalane.sim.replan`)."""
        path = Path(path)
        # A plan that chose its own Δ_j (allocation = "total") draws its contours at them, in its
        # own episode logs: the run log's are the scenario's rule.
        log = self._log(float(delta), None)
        chosen = chosen_deltas(plan) if plan is not None and float(plan.delta) == float(delta) else None
        if chosen is not None:
            rule = dict(log.vehicle_deltas)
            if {o.name: float(o.delta) for o in plan.obstacles if o.name in rule} == rule:
                chosen = None
            else:
                log = self._log(float(delta), chosen)
        if self.run_dir is not None and not self._run_written and chosen is None:
            out = self.run_dir / RUN_LOG
            if not out.exists():
                tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
                log.write_run(tmp, seed=int(episode["seed"]), trace=trace)
                os.replace(tmp, out)
            self._run_written = True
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
            replans=list(replans),
        )
        return path


def _simulator_events(ep: dict[str, Any], trace: EpisodeTrace) -> list[tuple[float, str, str]]:
    """The events the trace does not record: the plan's result, a fallback, a simulator collision."""
    t0 = float(trace.row(0)["t"])
    events = [(t0, "info", f"{ep['planner']} plan {ep['plan_status']}")]
    if ep["fallback"]:
        events.append((t0, "warning", f"fallback, the ego keeps its lane: {ep['fallback_reason']}"))
    for r in ep.get("replan_records", ()):
        level = "info" if r["action"] == "adopted" else "warning"
        bound = "no bound" if r["max_bound"] is None else f"max bound {r['max_bound']:.3g}"
        events.append((r["t"], level, f"replan {r['status']} ({bound}): {r['action']}"))
    if ep["sim_collision"]:
        text = f"simulator collision with {ep['sim_collision_vehicle']} ({ep['sim_collision_kind']})"
        events.append((ep["sim_collision_time"], "error", text))
    return events
