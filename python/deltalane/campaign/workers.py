"""Running episodes: one :class:`EpisodeRunner` per process, and the worker-process entry points.

A campaign plans once per planner, in the parent (:mod:`deltalane.campaign.run`);
the plans reach the workers inside the :class:`RunSpec` (a :class:`~deltalane.Plan`
pickles exactly, certificate included), so a worker plans nothing. An episode's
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

from deltalane._core import DeltalaneError, EpisodeTrace, Plan, load_scenario, plans_made
from deltalane.campaign.episode_log import EpisodeLogger, started_of
from deltalane.plugins import plugin
from deltalane.sim import LaneChangeEnv
from deltalane.sim.play import RUN_OUT_S, episode_summary, play
from deltalane.sim.policy import PolicyLaneChangeEnv, play_policy

__all__ = [
    "EpisodeRunner",
    "RunSpec",
    "WorkerResult",
    "die_with",
    "episode_row",
    "init_worker",
    "run_in_worker",
]


@dataclass(frozen=True)
class RunSpec:
    """Everything a worker needs (picklable).

    ``scenario_path`` is loaded and checked against ``scenario_hash``;
    ``delta`` the Δ planned with; ``plans`` the parent's plans, one per open-loop
    planner, built-in or plugin (each row reports its ``solve_time_s`` as ``planning_time``);
    the other planners (``mobil``, policies) are plugins each worker resolves by name
    (:func:`deltalane.plugins.plugin`);
    ``run_dir`` the run folder whose ``episodes/`` receives the MCAP logs
    (None: no logs); ``run_out`` [s] how long each episode goes on after tf.
    """

    scenario_path: str
    scenario_hash: str
    delta: float
    seed: int
    vehicles: str
    tracking: str
    plans: tuple[Plan, ...]
    run_dir: str | None = None
    logs: str = "all"
    run_out: float = RUN_OUT_S
    replan_every: float | None = None
    """[s] The replanning period of every episode (:mod:`deltalane.sim.replan`); None: none."""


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
    episode: dict[str, Any],
    trace: EpisodeTrace,
    delta: float,
    planning_time: float | None,
    log: str | None,
    wall_time: float,
) -> dict[str, Any]:
    """The ``episodes.jsonl`` row of an episode (its summary, and a few more fields).

    Added: ``delta`` (the run's Δ), ``instants`` (trace rows, t0 included, run-out
    included), ``log`` (the MCAP file, relative to the run folder, or None) and
    ``wall_time`` [s] (the episode's, logging included; the only field that
    differs between identical runs). ``planning_time`` [s] is the parent's.
    """
    row = {"scenario": episode["scenario"], "seed": episode["seed"], "k": episode["k"], "eta": episode["eta"]}
    row["planner"] = episode["planner"]
    row["delta"] = delta
    for key, value in episode.items():
        if key not in row:
            row[key] = value
    row["planning_time"] = planning_time
    row["instants"] = len(trace)
    row["log"] = log
    row["wall_time"] = wall_time
    return row


class EpisodeRunner:
    """Plays episodes of one run in this process, with the plans of ``spec``.

    :param spec: the run.
    """

    def __init__(self, spec: RunSpec) -> None:
        self.spec = spec
        self.scenario = load_scenario(spec.scenario_path)
        if self.scenario.hash != spec.scenario_hash:
            raise DeltalaneError(
                f"scenario {spec.scenario_path!r} changed since the run started "
                f"(hash {self.scenario.hash}, expected {spec.scenario_hash})"
            )
        self.plans = {p.planner: p for p in spec.plans}
        self.run_dir = Path(spec.run_dir) if spec.run_dir else None
        self._envs: dict[str, LaneChangeEnv] = {}
        self.logger = None
        if self.run_dir is not None:
            cfg = LaneChangeEnv.default_config()
            road = self.scenario.road()
            start = float(cfg["road_start"])
            road_x = (start, start + (road.length if road else 400.0))
            self.logger = EpisodeLogger(self.scenario, road_x, started_of(self.run_dir), self.run_dir)

    def env(self, planner: str) -> LaneChangeEnv:
        """This process's environment for ``planner``, made once and reused by its episodes."""
        env = self._envs.get(planner)
        if env is None:
            spec = self.spec
            if planner in self.plans:
                env = LaneChangeEnv(
                    self.scenario,
                    plan=self.plans[planner],
                    vehicles=spec.vehicles,
                    tracking=spec.tracking,
                    config={"replan_every": spec.replan_every},
                )
            else:
                p = plugin(planner)
                if p.kind == "self-driving":
                    env = p.obj.make_env(self.scenario, spec.vehicles)
                elif p.kind == "policy":
                    config = getattr(p.obj, "config", None)
                    env = PolicyLaneChangeEnv(self.scenario, planner, vehicles=spec.vehicles, config=config)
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
        if isinstance(env, PolicyLaneChangeEnv):
            # A policy drives to tf; it has no plan whose end a run-out would hold.
            trace, info = play_policy(env, plugin(planner).obj, spec.seed, k)
            episode = episode_summary(env, trace, info, spec.seed, k, 0.0)
        else:
            trace, info = play(env, spec.seed, k, spec.run_out)
            episode = episode_summary(env, trace, info, spec.seed, k, spec.run_out)
        plan = self.plans.get(planner)
        planning_time = plan.solve_time_s if plan is not None else None
        log = None
        wanted = spec.logs == "all" or (spec.logs == "events" and has_events(episode))
        if wanted and self.logger is not None and self.run_dir is not None:
            log = self.log_path(planner, k)
            replanner = getattr(env, "replanner", None)
            replans = replanner.plans if replanner is not None else ()
            self.logger.write(self.run_dir / log, episode, trace, plan, spec.delta, replans)
        wall = time.perf_counter() - start
        return episode_row(episode, trace, spec.delta, planning_time, log, wall)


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
    ignore Ctrl-C, load the scenario (errors are kept for ``run``)."""
    global _RUNNER, _INIT_ERROR
    if parent is not None:
        die_with(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        _RUNNER = EpisodeRunner(spec)
    except Exception as e:  # reported by every task, with its message, rather than a broken pool
        _INIT_ERROR = e


@dataclass(frozen=True)
class WorkerResult:
    """What a worker-process task returns: the episode's ``row``, and, besides it (not in
    ``episodes.jsonl``), the worker's ``pid`` and how many plans it has made (``plans_made``:
    0, since the plans come with the :class:`RunSpec`)."""

    row: dict[str, Any]
    pid: int
    plans_made: int


def run_in_worker(planner: str, k: int) -> WorkerResult:
    """Worker-process task: the row of episode ``k`` of ``planner``."""
    if _INIT_ERROR is not None:
        raise _INIT_ERROR
    if _RUNNER is None:
        raise DeltalaneError("worker not initialised (init_worker was not run)")
    return WorkerResult(_RUNNER.run(planner, k), os.getpid(), plans_made())
