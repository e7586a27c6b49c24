"""A Monte Carlo campaign: plan once per planner, then play N sampled episodes each, in K processes.

Planning happens once per planner at t0, from the scenario's distributions
only (``deltalane.plan`` never sees the sampled truth); episode k plays
sample k of the seed (``run_episode(…, seed, k)``) for every planner, so
the planners are compared on identical traffic. See
:mod:`deltalane.harness.output` for the files written and
:mod:`deltalane.harness.summary` for the statistics.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from deltalane._core import DeltalaneError, Plan, __version__, clopper_pearson_interval
from deltalane.commands._args import U64_MAX, check_integer
from deltalane.harness.baseline import MOBIL, MOBIL_STATUS
from deltalane.harness.output import JsonlAppender, new_run_dir, write_json_atomic, write_jsonl_atomic
from deltalane.harness.summary import summarise
from deltalane.harness.workers import EpisodeRunner, RunSpec, init_worker, run_in_worker
from deltalane.planning import as_scenario
from deltalane.planning import plan as make_plan
from deltalane.planning import planners as core_planners
from deltalane.sim.tracking import TRACKINGS
from deltalane.sim.vehicles import BEHAVIOURS

__all__ = ["Campaign", "CampaignResult", "PLANNERS", "available_planners", "default_workers", "run_campaign"]

PLANNERS = (*core_planners(), MOBIL)
"""Planners the runner knows: the Rust planners (``deltalane.planners()``) and ``mobil``."""

EPISODES_PER_WORKER = 200
"""Default number of workers: one per this many episodes (all planners), at most the CPU count.

One worker plays in this process. More are forked from a fork server that imports
highway-env once (about a second of wall time, as long as ~200–300 logged episodes take);
each worker then loads the scenario (the plans come with the run) before its first episode."""

MAX_EPISODES = 100_000
"""At most this many episodes per planner in one run (checked before anything is planned or
written): a run keeps its rows in memory, about 5 kB each, to order and summarise them. A larger
campaign is several runs with different seeds."""

SUMMARY_EVERY_S = 5.0
"""[s] how often ``summary.json`` is refreshed during a run (and always at the end)."""


def available_planners() -> list[str]:
    """The planners this build can run: the Rust planners and ``mobil``."""
    return list(PLANNERS)


@dataclass
class Campaign:
    """What to run (the arguments of ``deltalane run``).

    :param scenario: the scenario TOML file (it needs a ``[road]``).
    :param episodes: episodes per planner (samples k = 0 … episodes − 1).
    :param delta: the risk bound Δ to plan with and compare to; None: the scenario's.
    :param planners: planners to compare on the same samples (see :func:`available_planners`).
    :param vehicles: ``scripted`` | ``idm`` surrounding vehicles.
    :param tracking: ``ideal`` | ``controller`` tracking of the plan (``mobil`` drives itself).
    :param seed: the sampler seed (a non-negative integer).
    :param workers: worker processes (1: in this process); None: one per :data:`EPISODES_PER_WORKER`
        episodes of all planners together, at most the CPU count.
    :param out: the run folder; None: ``logs/<scenario>-<YYYYmmdd-HHMMSS>``. Never overwritten.
    :param logs: which episodes get an MCAP log under ``<run>/episodes/``: ``all`` (True),
        ``events`` (those with a collision, footprint overlap, model-set entry, containment
        violation or fallback: the ones worth replaying) or ``none`` (False).
    :param confidence: of the Clopper–Pearson intervals.
    :param progress: show a progress bar on stderr.
    :param executor: ``local`` (this process or a process pool) | ``ray`` (Ray tasks in batches, see
        :mod:`deltalane.harness.ray_executor`; ``workers`` CPUs for a local Ray runtime).
    :param address: with ``ray``: the cluster to connect to; None: start a local Ray runtime.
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


LOG_MODES = ("all", "events", "none")
"""The choices of ``deltalane run --logs``."""

EXECUTORS = ("local", "ray")
"""The executors of ``deltalane run --executor``."""


@dataclass
class CampaignResult:
    """A finished (or interrupted) campaign: its folder, summary document and rows in (planner, k) order."""

    run_dir: Path
    summary: dict[str, Any]
    rows: list[dict[str, Any]] = field(default_factory=list)
    interrupted: bool = False
    plans: dict[str, Plan] = field(default_factory=dict)
    """The run's plans by planner (those its episodes played)."""
    worker_plans: dict[int, int] = field(default_factory=dict)
    """Plans made by each local worker process (by pid) as it last reported: none, since the
    plans travel with the :class:`~deltalane.harness.workers.RunSpec`; empty without worker processes."""

    @property
    def done(self) -> int:
        """Episodes finished, all planners together."""
        return len(self.rows)


def _check(c: Campaign) -> list[str]:
    """Validates the request; the planners without duplicates, in the given order."""

    check_integer("--episodes", c.episodes, 1, MAX_EPISODES)
    check_integer("--seed", c.seed, 0)
    if c.workers is not None:
        check_integer("--workers", c.workers, 1, max_local_workers() if c.executor == "local" else U64_MAX)
    if c.delta is not None and not (isinstance(c.delta, (int, float)) and 0.0 < c.delta < 1.0):
        raise DeltalaneError(f"--delta={c.delta!r}: expected a risk bound in (0, 1)")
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
    if not c.planners:
        raise DeltalaneError("--planner: expected at least one planner")
    for p in c.planners:
        if p not in PLANNERS:
            raise DeltalaneError(f"--planner={p!r}: expected some of {', '.join(PLANNERS)}")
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


def default_workers(tasks: int) -> int:
    """One worker per :data:`EPISODES_PER_WORKER` tasks, at least 1, at most the CPU count."""
    return max(1, min(os.cpu_count() or 1, tasks // EPISODES_PER_WORKER))


def _plan_all(scenario: Any, names: list[str], delta: float) -> dict[str, Plan]:
    return {p: make_plan(scenario, delta=delta, planner=p) for p in names if p != MOBIL}


def _run_doc(
    c: Campaign, scenario: Any, names: list[str], delta: float, plans: dict[str, Plan], workers: int
) -> dict:
    return {
        "deltalane_version": __version__,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "command": sys.argv,
        "scenario": scenario.name,
        "scenario_path": str(scenario.path),
        "scenario_hash": scenario.hash,
        "episodes": c.episodes,
        "delta": delta,
        "planners": names,
        "vehicles": c.vehicles,
        "tracking": c.tracking,
        "seed": c.seed,
        "workers": workers,
        "executor": c.executor,
        "address": c.address,
        "logs": log_mode(c.logs),
        "confidence": c.confidence,
        "plans": {p: json.loads(plan.to_json(certificate=False)) for p, plan in plans.items()},
    }


class _Progress:
    """The progress bar: episodes done; per planner collisions so far and the rate with its interval."""

    def __init__(self, total: int, names: list[str], label: str, confidence: float, enabled: bool) -> None:
        self.names = names
        self.confidence = confidence
        self.n = dict.fromkeys(names, 0)
        self.hits = dict.fromkeys(names, 0)
        self.enabled = enabled
        self.bar = tqdm(
            total=total, desc=label, unit="ep", file=sys.stderr, disable=not enabled, dynamic_ncols=True
        )

    def update(self, row: dict[str, Any]) -> None:
        p = row["planner"]
        self.n[p] += 1
        self.hits[p] += bool(row["sim_collision"])
        if not self.enabled:  # no bar: skip the intervals too
            return
        parts = []
        for name in self.names:
            n, h = self.n[name], self.hits[name]
            if n:
                lo, hi = clopper_pearson_interval(h, n, self.confidence)
                parts.append(f"{name} {h} coll {h / n:.3f} [{lo:.3f},{hi:.3f}]")
        self.bar.set_postfix_str(" | ".join(parts), refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def _run_in_process(spec: RunSpec, tasks: list[tuple[str, int]], record: Callable) -> None:
    runner = EpisodeRunner(spec)
    for planner, k in tasks:
        record(runner.run(planner, k))


THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS")
"""Set to 1 in worker processes: one episode per process, and K processes already fill K cores."""


@contextlib.contextmanager
def single_threaded_children():
    """Worker processes (and the fork server they come from) inherit one thread per numerical
    library (restored afterwards here)."""
    saved = {v: os.environ.get(v) for v in THREAD_VARIABLES}
    os.environ.update({v: "1" for v in THREAD_VARIABLES})
    try:
        yield
    finally:
        for v, old in saved.items():
            if old is None:
                os.environ.pop(v, None)
            else:
                os.environ[v] = old


WORKER_MODULE = "deltalane.harness.workers"
"""Imported once by the fork server that starts the worker processes, so that a worker starts
without importing highway-env again (about 1 s of CPU per worker)."""


def _run_in_pool(
    spec: RunSpec, workers: int, tasks: list[tuple[str, int]], record: Callable, worker_plans: dict[int, int]
) -> None:
    """Runs ``tasks`` in ``workers`` processes, in order, with at most two tasks per worker in
    flight, so an interrupted run has done a prefix of the tasks (plus those in flight).
    ``worker_plans`` receives how many plans each worker process has made (by pid).

    The workers are forked from a fork server (``multiprocessing``'s ``forkserver``): a fresh
    process, started once with one thread per numerical library, that has imported
    :data:`WORKER_MODULE` and no more (no planner threads, nothing planned).

    The first Ctrl-C only stops handing out tasks: those in flight finish and are recorded, in
    order, and then ``KeyboardInterrupt`` is raised (a second Ctrl-C raises it at once). On an
    error no new task is started, the running ones finish and are recorded, and the error is
    re-raised.

    The workers end with this process, also when it is killed (SIGKILL): see
    :func:`~deltalane.harness.workers.die_with`. The fork server and the resource tracker then
    end by themselves (they live while a process holds their pipes).
    """
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([WORKER_MODULE])
    window = 2 * workers
    with (
        single_threaded_children(),
        _first_ctrl_c_stops() as stopped,
        ProcessPoolExecutor(
            workers, mp_context=context, initializer=init_worker, initargs=(spec, os.getpid())
        ) as pool,
    ):
        pending = iter(tasks)
        running: dict[Future, int] = {}  # the task's place in ``tasks``
        submitted = itertools.count()

        def keep(f: Future) -> None:
            result = f.result()
            worker_plans[result.pid] = result.plans_made
            record(result.row)

        def submit(n: int) -> None:
            for p, k in itertools.islice(pending, 0 if stopped() else n):
                running[pool.submit(run_in_worker, p, k)] = next(submitted)

        try:
            submit(window)
            while running:
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for f in sorted(done, key=running.__getitem__):
                    keep(f)
                    del running[f]
                submit(len(done))
        except BaseException:
            # the latest first: a task that starts while this runs is followed only by cancelled
            # ones, so the recorded tasks stay a prefix
            for f in sorted(running, key=running.__getitem__, reverse=True):
                if not f.cancel():
                    try:
                        keep(f)
                    except Exception:
                        continue
            raise
    if stopped():
        raise KeyboardInterrupt


@contextlib.contextmanager
def _first_ctrl_c_stops():
    """Within: the first SIGINT only sets a flag (the yielded callable reads it), the second
    raises ``KeyboardInterrupt``. Off the main thread, where handlers cannot be set, SIGINT
    raises as usual."""
    seen = []

    def on_sigint(signum, frame) -> None:
        if seen:
            raise KeyboardInterrupt
        seen.append(signum)

    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return
    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        yield lambda: bool(seen)
    finally:
        signal.signal(signal.SIGINT, previous)


class _Recorder:
    """Keeps each finished row: appended (and flushed) to ``episodes.jsonl``, counted by the progress
    bar, and ``summary.json`` refreshed every :data:`SUMMARY_EVERY_S` seconds."""

    def __init__(self, run_dir: Path, summary_of: Callable[[list, bool], dict], progress: _Progress) -> None:
        self.run_dir = run_dir
        self.rows: list[dict[str, Any]] = []
        self.summary_of = summary_of
        self.progress = progress
        self.out = JsonlAppender(run_dir / "episodes.jsonl")
        self.last_summary = time.perf_counter()

    def __call__(self, row: dict[str, Any]) -> None:
        self.out.append(row)
        self.rows.append(row)
        self.progress.update(row)
        if time.perf_counter() - self.last_summary >= SUMMARY_EVERY_S:
            write_json_atomic(self.run_dir / "summary.json", self.summary_of(self.rows, False))
            self.last_summary = time.perf_counter()

    def finish(self, order: dict[str, int], interrupted: bool) -> tuple[list[dict[str, Any]], dict]:
        """Rewrites ``episodes.jsonl`` in (planner, k) order and writes ``summary.json``."""
        self.out.close()
        self.progress.close()
        self.rows.sort(key=lambda r: (order[r["planner"]], r["k"]))
        write_jsonl_atomic(self.run_dir / "episodes.jsonl", self.rows)
        summary = self.summary_of(self.rows, interrupted)
        write_json_atomic(self.run_dir / "summary.json", summary)
        return self.rows, summary


def run_campaign(c: Campaign, echo: Callable[[str], Any] = print) -> CampaignResult:
    """Plans, runs every episode, writes the run folder; returns the result (also when interrupted).

    ``echo`` receives the progress messages (the plans, the run folder). Ctrl-C
    stops handing out episodes: the finished ones are in ``episodes.jsonl`` and
    ``summary.json``, and ``result.interrupted`` is True. Other errors propagate
    after the same files are written.
    """
    names = _check(c)
    scenario = as_scenario(c.scenario)
    if scenario.road() is None:
        raise DeltalaneError(
            f"scenario {scenario.name!r}: `deltalane run` needs a [road] (the highway-env loop)"
        )
    tasks = [(p, k) for k in range(c.episodes) for p in names]  # by k: an interrupted run stays balanced
    workers = min(c.workers or default_workers(len(tasks)), len(tasks))
    if (workers > 1 or c.executor == "ray") and not scenario.path:
        raise DeltalaneError(
            "--workers > 1 and --executor ray need a scenario loaded from a file (workers load it by path)"
        )
    delta = float(c.delta if c.delta is not None else scenario.delta)
    plans = _plan_all(scenario, names, delta)
    for name, p in plans.items():
        ms = p.solve_time_s * 1e3
        echo(f"plan {name:7} {p.status:13} length {p.length:8.2f} m  {ms:7.1f} ms  {p.message}")
    if MOBIL in names:
        echo(f"plan {MOBIL:7} {MOBIL_STATUS:13} highway-env's IDM/MOBIL ego, deciding while driving")

    run_dir = new_run_dir(c.out, scenario.name)
    echo(f"run folder {run_dir}")
    write_json_atomic(run_dir / "run.json", _run_doc(c, scenario, names, delta, plans, workers))
    spec = run_spec(c, scenario, delta, plans, run_dir)
    summary_of = summary_maker(c, scenario, names, delta, workers, len(tasks))
    record = _Recorder(
        run_dir, summary_of, _Progress(len(tasks), names, scenario.name, c.confidence, c.progress)
    )
    return execute(c, spec, workers, tasks, record, names, run_dir)


def run_spec(c: Campaign, scenario: Any, delta: float, plans: dict[str, Plan], run_dir: Path) -> RunSpec:
    """What every worker needs to play episodes of this run."""
    return RunSpec(
        scenario_path=str(scenario.path),
        scenario_hash=scenario.hash,
        delta=delta,
        seed=c.seed,
        vehicles=c.vehicles,
        tracking=c.tracking,
        plans=tuple(plans.values()),
        run_dir=str(run_dir) if log_mode(c.logs) != "none" else None,
        logs=log_mode(c.logs),
    )


def summary_maker(
    c: Campaign, scenario: Any, names: list[str], delta: float, workers: int, total: int, **extra: Any
) -> Callable[[list[dict[str, Any]], bool], dict[str, Any]]:
    """The ``summary.json`` document of the rows so far (``extra`` keys are added as they are);
    ``wall_time_s`` counts from this call."""
    started = time.perf_counter()

    def summary_of(rows: list[dict[str, Any]], interrupted: bool) -> dict[str, Any]:
        return {
            "scenario": scenario.name,
            "scenario_path": str(scenario.path),
            "scenario_hash": scenario.hash,
            "delta": delta,
            "confidence": c.confidence,
            "seed": c.seed,
            "vehicles": c.vehicles,
            "tracking": c.tracking,
            "workers": workers,
            "episodes_requested": c.episodes,
            "episodes_done": len(rows),
            "complete": len(rows) == total,
            "interrupted": interrupted,
            "wall_time_s": time.perf_counter() - started,
            **extra,
            "planners": summarise(rows, names, delta, c.confidence),
        }

    return summary_of


def execute(
    c: Campaign,
    spec: RunSpec,
    workers: int,
    tasks: list[tuple[str, int]],
    record: _Recorder,
    names: list[str],
    run_dir: Path,
) -> CampaignResult:
    """Runs ``tasks`` on the chosen executor, recording every row; Ctrl-C ends it cleanly."""
    interrupted = False
    worker_plans: dict[int, int] = {}
    try:
        if not tasks:
            pass
        elif c.executor == "ray":
            from deltalane.harness.ray_executor import run_on_ray  # imports Ray: only when asked

            run_on_ray(spec, workers, tasks, record, address=c.address)
        elif workers == 1:
            _run_in_process(spec, tasks, record)
        else:
            _run_in_pool(spec, workers, tasks, record, worker_plans)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        rows, summary = record.finish({p: i for i, p in enumerate(names)}, interrupted)
    plans = {p.planner: p for p in spec.plans}
    return CampaignResult(run_dir, summary, rows, interrupted, plans, worker_plans)
