"""The local executor: episodes in this process, or in worker processes forked from a fork server.

The workers end with the campaign's process (see
:func:`~deltalane.campaign.workers.die_with`); the first Ctrl-C only stops
handing out episodes.
"""

from __future__ import annotations

import contextlib
import itertools
import multiprocessing
import os
import signal
import threading
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

from deltalane.campaign.workers import EpisodeRunner, RunSpec, init_worker, run_in_worker

__all__ = [
    "THREAD_VARIABLES",
    "WORKER_MODULE",
    "first_ctrl_c_stops",
    "run_in_pool",
    "run_in_process",
    "single_threaded_children",
]


def run_in_process(
    spec: RunSpec, tasks: list[tuple[str, int]], record: Callable, runner: EpisodeRunner | None = None
) -> None:
    """Plays ``tasks`` in this process (with ``runner``, or a new one), recording each row."""
    runner = runner or EpisodeRunner(spec)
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


WORKER_MODULE = "deltalane.campaign.workers"
"""Imported once by the fork server that starts the worker processes, so that a worker starts
without importing highway-env again (about 1 s of CPU per worker)."""


def run_in_pool(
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
    :func:`~deltalane.campaign.workers.die_with`. The fork server and the resource tracker then
    end by themselves (they live while a process holds their pipes).
    """
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([WORKER_MODULE])
    window = 2 * workers
    with (
        single_threaded_children(),
        first_ctrl_c_stops() as stopped,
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
def first_ctrl_c_stops():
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
