"""How many local workers a campaign gets when ``--workers`` is not given: a measured cost model.

One worker plays in the campaign's own process and starts nothing. ``W > 1``
workers are forked from a fork server that first imports highway-env, and each
worker then loads the scenario and builds its environments: a fixed start-up
of about :data:`WORKER_START_S` of wall time before the first row, after which
the ``n`` episodes left share the ``W`` cores at :data:`PARALLEL_EFFICIENCY`
each. So, for an episode cost ``c`` [s]::

    wall(1) = n · c
    wall(W) = WORKER_START_S + n · c / (W · PARALLEL_EFFICIENCY)

and the campaign takes the ``W`` (at most the CPU count) with the smallest
predicted wall time. ``c`` is measured on the campaign itself: its first
episodes are played in this process (:data:`PROBE_S` of them, at least one
round of every planner after the first), since an episode's cost depends on
the scenario, the logs and the planners far more than on the machine. The
constants come from ``python/benchmarks/worker_cost.py`` (BENCHMARKS.md).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass

__all__ = [
    "PARALLEL_EFFICIENCY",
    "PROBE_S",
    "WORKER_START_S",
    "WorkerCount",
    "choose_workers",
    "predicted_wall",
    "probe",
]

WORKER_START_S = 1.7
"""[s] Wall time from starting a pool of local workers to their first rows (the fork server's
highway-env import, then each worker's scenario and environments), measured with
``python/benchmarks/worker_cost.py``."""

PARALLEL_EFFICIENCY = 0.95
"""[-] The share of a core each of ``W`` local workers gets for its episodes (the campaign's
process orders and writes the rows meanwhile), measured with the same script."""

PROBE_S = 0.3
"""[s] How long the campaign plays in its own process before it chooses the worker count."""


def predicted_wall(workers: int, episodes: int, episode_s: float) -> float:
    """The cost model's wall time [s] for ``episodes`` of ``episode_s`` [s] each on ``workers``."""
    if workers <= 1:
        return episodes * episode_s
    return WORKER_START_S + episodes * episode_s / (workers * PARALLEL_EFFICIENCY)


def choose_workers(episodes: int, episode_s: float, cpus: int | None = None) -> int:
    """The worker count, 1 to ``cpus`` (default: the CPU count), with the smallest
    :func:`predicted_wall` for ``episodes`` left of ``episode_s`` [s] each (1 on ties)."""
    cpus = max(1, cpus if cpus is not None else (os.cpu_count() or 1))
    walls = [(predicted_wall(w, episodes, episode_s), w) for w in range(1, cpus + 1)]
    return min(walls)[1]


@dataclass
class WorkerCount:
    """A campaign's local worker count: ``asked`` (``--workers``; None: the cost model's choice),
    then ``chosen`` once known, with the measured ``episode_s`` [s] it was chosen from."""

    asked: int | None
    chosen: int | None = None
    episode_s: float | None = None

    def __post_init__(self) -> None:
        if self.asked is not None:
            self.chosen = self.asked

    def summary(self) -> dict:
        """``workers`` and, when chosen by the model, ``worker_model`` (``summary.json``)."""
        doc: dict = {"workers": self.chosen}
        if self.asked is None and self.episode_s is not None:
            doc["worker_model"] = {"episode_s": self.episode_s, "start_s": WORKER_START_S}
        return doc


def probe(
    tasks: list, play: Callable[[object], None], rounds: int, count: WorkerCount, cpus: int | None = None
) -> list:
    """Plays the first ``tasks`` with ``play`` (in this process) until :data:`PROBE_S` have passed
    after the first ``rounds`` tasks (one per planner: each planner's first episode builds its
    environment), sets ``count.chosen`` from the measured cost of the later ones, and returns the
    tasks left."""
    done, timed, started = 0, 0, None
    for task in tasks:
        if done == rounds:
            started = time.perf_counter()
        play(task)
        done += 1
        if started is not None:
            timed += 1
            elapsed = time.perf_counter() - started
            if elapsed >= PROBE_S and timed >= rounds:
                break
    left = tasks[done:]
    if started is None or not left:
        count.chosen = 1
        return left
    count.episode_s = (time.perf_counter() - started) / timed
    count.chosen = choose_workers(len(left), count.episode_s, cpus)
    return left
