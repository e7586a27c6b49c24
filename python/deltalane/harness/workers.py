"""Running episodes: one :class:`EpisodeRunner` per process, and the worker-process entry points.

A campaign plans once per planner in the parent (:mod:`deltalane.harness.campaign`).
Plans cannot be pickled, so each worker process loads the scenario and plans
again, once, when it starts; its plans must equal the parent's exactly
(status, waypoints, times — the planners are deterministic), or every episode
of that worker fails with a :class:`~deltalane.DeltalaneError`. An episode's
row then depends only on (scenario, plan, seed, k, vehicles, tracking),
whatever the worker: rows are identical for any number of workers (apart
from the wall-clock ``wall_time``). A worker keeps one environment per
planner and resets it for each episode.

Workers ignore SIGINT: Ctrl-C reaches the parent, which stops handing out
episodes and lets the running ones finish. They end with the campaign's process
(:func:`die_with`), also when it is killed with SIGKILL.
"""

from __future__ import annotations

import os
import select
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from deltalane._core import DeltalaneError, EpisodeTrace, Plan, Scenario, load_scenario
from deltalane.harness.baseline import MOBIL, MobilLaneChangeEnv
from deltalane.harness.episode_log import EpisodeLogger
from deltalane.planning import plan as make_plan
from deltalane.sim import LaneChangeEnv
from deltalane.sim.episode import episode_summary, play

__all__ = [
    "EpisodeRunner",
    "PlanRecord",
    "RunSpec",
    "die_with",
    "episode_row",
    "init_worker",
    "run_in_worker",
]


@dataclass(frozen=True)
class PlanRecord:
    """What a worker's own plan must equal: the parent's plan of ``planner``.

    ``planning_time`` [s] is the parent's (wall clock) and is what every row reports.
    """

    planner: str
    status: str
    waypoints: tuple[tuple[float, float], ...]
    times: tuple[float, ...]
    planning_time: float

    @classmethod
    def of(cls, plan: Plan) -> PlanRecord:
        return cls(
            plan.planner,
            plan.status,
            tuple((float(a), float(b)) for a, b in plan.waypoints),
            tuple(float(t) for t in plan.times),
            float(plan.solve_time_s),
        )

    def matches(self, plan: Plan) -> bool:
        other = PlanRecord.of(plan)
        return (self.status, self.waypoints, self.times) == (other.status, other.waypoints, other.times)


@dataclass(frozen=True)
class RunSpec:
    """Everything a worker needs (picklable).

    ``scenario_path`` is loaded and checked against ``scenario_hash``;
    ``delta`` the Δ planned with; ``run_dir`` the run folder whose ``episodes/``
    receives the MCAP logs (None: no logs).
    """

    scenario_path: str
    scenario_hash: str
    delta: float
    seed: int
    vehicles: str
    tracking: str
    plans: tuple[PlanRecord, ...]
    run_dir: str | None = None
    logs: str = "all"


def _final_lane_and_goal(scenario: Scenario, last: dict[str, Any]) -> tuple[int | None, bool]:
    """The lane of the ego's centre at the end (``Scenario.lane_of``), and whether it ended at the
    goal (``Scenario.goal_reached``)."""
    x, y = last["x"], last["y"]
    return scenario.lane_of(y), scenario.goal_reached((x, y))


def has_events(episode: dict[str, Any]) -> bool:
    """Whether an episode is worth replaying: a simulator collision, a footprint overlap, the ego in
    a model set, a containment violation or a fallback (what ``--logs events`` keeps)."""
    return bool(
        episode["sim_collision"]
        or episode["footprint_overlap_any"]
        or episode["model_collision"]
        or episode["containment_violations"]
        or episode["fallback"]
    )


def episode_row(
    scenario: Scenario,
    episode: dict[str, Any],
    trace: EpisodeTrace,
    delta: float,
    planning_time: float | None,
    log: str | None,
    wall_time: float,
) -> dict[str, Any]:
    """The ``episodes.jsonl`` row of an episode (its summary, and a few more fields).

    Added: ``delta`` (the run's Δ), ``instants`` (trace rows, t0 included: the
    denominator of the per-instant rate), ``final_lane``, ``goal_reached``,
    ``log`` (the MCAP file, relative to the run folder, or None) and
    ``wall_time`` [s] (the episode's, logging included; the only field that
    differs between identical runs). ``planning_time`` [s] is the parent's.
    """
    final_lane, goal_reached = _final_lane_and_goal(scenario, trace.row(-1)["ego"])
    row = {"scenario": episode["scenario"], "seed": episode["seed"], "k": episode["k"], "eta": episode["eta"]}
    row["planner"] = episode["planner"]
    row["delta"] = delta
    for key, value in episode.items():
        if key not in row:
            row[key] = value
    row["planning_time"] = planning_time
    row["instants"] = len(trace)
    row["final_lane"] = final_lane
    row["goal_reached"] = goal_reached
    row["log"] = log
    row["wall_time"] = wall_time
    return row


class EpisodeRunner:
    """Plays episodes of one run in this process.

    :param spec: the run.
    :param plans: the parent's plans by planner; None: plan again here and check them against ``spec.plans``.
    """

    def __init__(self, spec: RunSpec, plans: dict[str, Plan] | None = None) -> None:
        self.spec = spec
        self.scenario = load_scenario(spec.scenario_path)
        if self.scenario.hash != spec.scenario_hash:
            raise DeltalaneError(
                f"scenario {spec.scenario_path!r} changed since the run started "
                f"(hash {self.scenario.hash}, expected {spec.scenario_hash})"
            )
        self.records = {r.planner: r for r in spec.plans}
        if plans is None:
            plans = {}
            for name, record in self.records.items():
                mine = make_plan(self.scenario, delta=spec.delta, planner=name)
                if not record.matches(mine):
                    raise DeltalaneError(
                        f"planner {name!r}: this worker's plan ({mine.status}, {list(mine.waypoints)}) "
                        f"differs from the parent's ({record.status}, {list(record.waypoints)}); the planner "
                        "is not deterministic here: run with --workers 1"
                    )
                plans[name] = mine
        self.plans = plans
        self.run_dir = Path(spec.run_dir) if spec.run_dir else None
        self._envs: dict[str, LaneChangeEnv] = {}
        self.logger = None
        if self.run_dir is not None:
            cfg = LaneChangeEnv.default_config()
            road = self.scenario.road()
            start = float(cfg["road_start"])
            self.logger = EpisodeLogger(self.scenario, (start, start + (road.length if road else 400.0)))

    def env(self, planner: str) -> LaneChangeEnv:
        """This process's environment for ``planner``, made once and reused by its episodes."""
        env = self._envs.get(planner)
        if env is None:
            spec = self.spec
            if planner == MOBIL:
                env = MobilLaneChangeEnv(self.scenario, vehicles=spec.vehicles)
            elif planner in self.plans:
                env = LaneChangeEnv(
                    self.scenario, plan=self.plans[planner], vehicles=spec.vehicles, tracking=spec.tracking
                )
            else:
                raise DeltalaneError(f"planner {planner!r} was not planned for this run")
            self._envs[planner] = env
        return env

    def log_path(self, planner: str, k: int) -> str:
        """The MCAP log of episode ``k`` of ``planner``, relative to the run folder."""
        return f"episodes/{planner}/episode_{k:06d}.mcap"

    def run(self, planner: str, k: int) -> dict[str, Any]:
        """Plays sample ``k`` of the run's seed with ``planner``; its ``episodes.jsonl`` row."""
        spec = self.spec
        start = time.perf_counter()
        env = self.env(planner)
        trace, info = play(env, spec.seed, k)
        episode = episode_summary(env, trace, info, spec.seed, k)
        plan = self.plans.get(planner)
        planning_time = self.records[planner].planning_time if planner in self.records else None
        log = None
        wanted = spec.logs == "all" or (spec.logs == "events" and has_events(episode))
        if wanted and self.logger is not None and self.run_dir is not None:
            log = self.log_path(planner, k)
            self.logger.write(self.run_dir / log, episode, trace, plan, spec.delta)
        wall = time.perf_counter() - start
        return episode_row(self.scenario, episode, trace, spec.delta, planning_time, log, wall)


_RUNNER: EpisodeRunner | None = None
_INIT_ERROR: BaseException | None = None


def die_with(pid: int) -> None:
    """Ends this process as soon as process ``pid`` has ended (at once if it has already).

    A daemon thread waits on a pidfd of ``pid`` (Linux ≥ 5.3; elsewhere it checks every
    :data:`WATCH_EVERY_S` seconds) and calls ``os._exit``: a worker is a child of the fork server,
    not of the campaign, so the campaign's death reaches it no other way; a worker blocked on
    its task queue would otherwise live on, and with it the fork server and the resource tracker.
    """
    try:
        fd: int | None = os.pidfd_open(pid)
    except ProcessLookupError:
        os._exit(DIED_WITH_PARENT)
    except (AttributeError, OSError):  # no pidfds here: poll
        fd = None

    def watch() -> None:
        if fd is not None:
            select.select([fd], [], [])  # readable once the process has ended
        else:
            while _exists(pid):
                time.sleep(WATCH_EVERY_S)
        os._exit(DIED_WITH_PARENT)

    threading.Thread(target=watch, name=f"die-with-{pid}", daemon=True).start()


def _exists(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


WATCH_EVERY_S = 0.5
"""[s] How often :func:`die_with` checks its process where there are no pidfds."""

DIED_WITH_PARENT = 128 + signal.SIGKILL
"""The exit code of a worker ended by :func:`die_with` (that of a process killed by SIGKILL)."""


def init_worker(spec: RunSpec, parent: int | None = None) -> None:
    """Worker-process initialiser: end with ``parent`` (the campaign's process, see :func:`die_with`),
    ignore Ctrl-C, load the scenario, plan (errors are kept for ``run``)."""
    global _RUNNER, _INIT_ERROR
    if parent is not None:
        die_with(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        _RUNNER = EpisodeRunner(spec)
    except Exception as e:  # reported by every task, with its message, rather than a broken pool
        _INIT_ERROR = e


def run_in_worker(planner: str, k: int) -> dict[str, Any]:
    """Worker-process task: the row of episode ``k`` of ``planner``."""
    if _INIT_ERROR is not None:
        raise _INIT_ERROR
    if _RUNNER is None:
        raise DeltalaneError("worker not initialised (init_worker was not run)")
    return _RUNNER.run(planner, k)
