"""What a campaign runs (:class:`Campaign`, the arguments of ``deltalane run``) and its checks.

Every setting is checked by :func:`check_campaign` before anything is planned
or written; the limits (episodes, local workers) live here.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

from deltalane._core import DeltalaneError, check_delta
from deltalane.commands._args import U64_MAX, check_integer
from deltalane.plugins import plugin, registered
from deltalane.sim.replan import check_replan_every
from deltalane.sim.tracking import TRACKINGS
from deltalane.sim.vehicles import BEHAVIOURS

__all__ = [
    "EXECUTORS",
    "LOG_MODES",
    "PLANNERS",
    "Campaign",
    "available_planners",
    "check_campaign",
    "log_mode",
    "max_local_workers",
]

PLANNERS = tuple(registered())
"""Planners registered by name (the entry points of ``deltalane.planners``: the Rust planners,
``mobil`` and any installed plugin); ``--planner module:Name`` selects any other plugin."""

MAX_EPISODES = 100_000
"""At most this many episodes per planner in one run (checked before anything is planned or
written): a run keeps its rows in memory, about 5 kB each, to order and summarise them. A larger
campaign is several runs with different seeds."""


def available_planners() -> list[str]:
    """The planners registered by name (:data:`PLANNERS`); any ``module:Name`` plugin runs too."""
    return list(PLANNERS)


@dataclass
class Campaign:
    """What to run (the arguments of ``deltalane run``).

    :param scenario: the scenario TOML file (it needs a ``[road]``).
    :param episodes: episodes per planner (samples k = 0 … episodes − 1).
    :param delta: the risk bound Δ to plan with and compare to; None: the scenario's.
    :param planners: planners to compare on the same samples: registered names (see
        :func:`available_planners`) or ``module:Name`` plugins (:mod:`deltalane.plugins`).
    :param vehicles: ``scripted`` | ``idm`` surrounding vehicles.
    :param tracking: ``ideal`` | ``controller`` tracking of the plan (``mobil`` drives itself).
    :param seed: the sampler seed (a non-negative integer).
    :param workers: worker processes (1: in this process); None: chosen by the measured cost
        model of :mod:`deltalane.campaign.cost_model` (with Ray: the CPU count).
    :param out: the run folder; None: ``logs/<scenario>-<YYYYmmdd-HHMMSS>``. Never overwritten.
    :param logs: which episodes get an MCAP log under ``<run>/episodes/``: ``all`` (True),
        ``events`` (those with a collision, footprint overlap, model-set entry, containment
        violation or fallback: the ones worth replaying) or ``none`` (False).
    :param confidence: of the Clopper–Pearson intervals.
    :param progress: show a progress bar on stderr.
    :param executor: ``local`` (this process or a process pool) | ``ray`` (Ray tasks in batches, see
        :mod:`deltalane.campaign.ray_executor`; ``workers`` CPUs for a local Ray runtime).
    :param address: with ``ray``: the cluster to connect to; None: start a local Ray runtime.
    :param replan_every: replan every this many seconds during each episode
        (:mod:`deltalane.sim.replan`); None: the scenario's ``[planner] replan_every``, if any.
    """

    scenario: str | os.PathLike[str]
    episodes: int = 100
    delta: float | None = None
    planners: Sequence[str] = ("sos",)
    vehicles: str = "scripted"
    tracking: str = "ideal"
    seed: int = 0
    workers: int | None = None
    out: str | os.PathLike[str] | None = None
    logs: str | bool = "all"
    confidence: float = 0.95
    progress: bool = True
    executor: str = "local"
    address: str | None = None
    replan_every: float | None = None


LOG_MODES = ("all", "events", "none")
"""The choices of ``deltalane run --logs``."""

EXECUTORS = ("local", "ray")
"""The executors of ``deltalane run --executor``."""


def check_campaign(c: Campaign) -> list[str]:
    """Validates the request; the planners without duplicates, in the given order."""

    check_integer("--episodes", c.episodes, 1, MAX_EPISODES)
    check_integer("--seed", c.seed, 0)
    if c.workers is not None:
        check_integer("--workers", c.workers, 1, max_local_workers() if c.executor == "local" else U64_MAX)
    if c.delta is not None:
        check_delta("--delta", c.delta)
    if not 0.0 < c.confidence < 1.0:
        raise DeltalaneError(f"confidence={c.confidence!r}: expected a level in (0, 1)")
    for name, value, allowed in (
        ("--vehicles", c.vehicles, BEHAVIOURS),
        ("--tracking", c.tracking, TRACKINGS),
    ):
        if value not in allowed:
            raise DeltalaneError(f"{name}={value!r}: expected one of {', '.join(allowed)}")
    if log_mode(c.logs) not in LOG_MODES:
        raise DeltalaneError(f"--logs={c.logs!r}: expected one of {', '.join(LOG_MODES)}")
    if c.executor not in EXECUTORS:
        raise DeltalaneError(f"--executor={c.executor!r}: expected one of {', '.join(EXECUTORS)}")
    if c.address is not None:
        if c.executor != "ray":
            raise DeltalaneError(f"--address={c.address!r}: only with --executor ray")
        if not isinstance(c.address, str) or not c.address.strip():
            raise DeltalaneError(f"--address={c.address!r}: expected a Ray cluster address (host:port)")
    if c.replan_every is not None:
        check_replan_every("--replan-every", c.replan_every)
    if not c.planners:
        raise DeltalaneError("--planner: expected at least one planner")
    for p in c.planners:
        plugin(p)  # resolves it (imports a module:Name plugin): a DeltalaneError naming it
    return list(dict.fromkeys(c.planners))


def log_mode(logs: str | bool) -> str:
    """``Campaign.logs`` as one of :data:`LOG_MODES` (True: ``all``, False: ``none``)."""
    if logs is True:
        return "all"
    if logs is False:
        return "none"
    return logs


LOCAL_WORKERS_PER_CPU = 4
"""The local executor starts at most this many worker processes per CPU: more only share the same
cores, and each holds its own highway-env (about 100 MB)."""


def max_local_workers() -> int:
    """The most ``--workers`` the local executor takes (:data:`LOCAL_WORKERS_PER_CPU` per CPU)."""
    return LOCAL_WORKERS_PER_CPU * (os.cpu_count() or 1)
