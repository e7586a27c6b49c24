"""The Ray executor of ``deltalane run --executor ray``: episodes as Ray tasks, in batches.

Each task gets the :class:`~deltalane.campaign.workers.RunSpec`, with the
parent's plans, and a batch of (planner, k) pairs; it builds its worker state
once (loads the scenario by path, as
:func:`~deltalane.campaign.workers.init_worker` does, and plans nothing; a Ray
worker process keeps it for the next batch of the same run) and returns the
batch's rows. The MCAP logs are written by the workers into the run folder (on a
cluster it must be a path shared by every node). The driver waits on the tasks
(``ray.wait``) and hands each row to the campaign's recorder, so the progress
bar, ``episodes.jsonl`` and ``summary.json`` are the local executor's.

Fault tolerance: tasks have ``max_retries``, so the batch of a worker process
that dies runs again on another; the driver records each (planner, k) at most
once. Ray is imported here only, when the executor runs: the core package does
not depend on it (``pip install deltalane[ray]``).
"""

from __future__ import annotations

import dataclasses
import math
import os
import signal
from collections.abc import Callable, Sequence
from typing import Any

from deltalane._core import DeltalaneError
from deltalane.campaign.workers import EpisodeRunner, RunSpec

__all__ = ["MAX_RETRIES", "batches", "join", "run_batch", "run_on_ray"]

MAX_RETRIES = 3
"""How many times the batch of a worker that died is run again (Ray's ``max_retries``)."""

MAX_BATCH = 25
"""At most this many episodes per task (a task's result reaches the driver when its batch is done)."""

_STATE: tuple[RunSpec, EpisodeRunner] | None = None


def batches(tasks: Sequence[tuple[str, int]], workers: int, size: int | None = None) -> list[list]:
    """``tasks`` in consecutive batches, in order; ``size`` None: about 4 batches per worker, ≤ MAX_BATCH."""
    if size is None:
        size = max(1, min(MAX_BATCH, math.ceil(len(tasks) / (4 * workers))))
    return [list(tasks[i : i + size]) for i in range(0, len(tasks), size)]


def run_batch(spec: RunSpec, batch: Sequence[tuple[str, int]]) -> list[dict[str, Any]]:
    """The Ray task: the rows of ``batch``, played by this process's runner of ``spec`` (built once)."""
    global _STATE
    if _STATE is None or _STATE[0] != spec:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's
        _STATE = (spec, EpisodeRunner(spec))
    runner = _STATE[1]
    return [runner.run(planner, k) for planner, k in batch]


def join(ray: Any, address: str) -> None:
    """Connects this process to the Ray cluster at ``address``, with a token when one is at hand.

    Ray sends its token (``RAY_AUTH_TOKEN``, the file ``RAY_AUTH_TOKEN_PATH`` names, or
    ``~/.ray/auth_token``) only with ``RAY_AUTH_MODE=token``, which it sets by itself when it
    finds a token for a cluster started on this machine, not for an address given: here, as for
    that cluster, a token at hand sets it (an explicit ``RAY_AUTH_MODE`` is kept; a cluster without
    token authentication accepts a token too). A cluster that cannot be joined, or refuses the
    token or its absence, is a :class:`~deltalane.DeltalaneError` that says what it needs.
    """
    from ray.exceptions import AuthenticationError

    try:
        from ray._private.authentication.authentication_token_setup import (
            maybe_enable_token_auth_if_token_available as use_token_at_hand,
        )
    except ImportError:  # pragma: no cover - another Ray: its own rules, and the error below
        use_token_at_hand = None
    try:
        if use_token_at_hand is not None:
            use_token_at_hand(warn_if_disabled=False)
        ray.init(address=address, log_to_driver=False)
    except (ConnectionError, RuntimeError, AuthenticationError) as e:
        raise DeltalaneError(
            f"--address {address}: no Ray cluster could be joined there ({e}). Start one with "
            "`ray start --head`; `--address auto` joins the one started on this machine. A cluster "
            "with token authentication needs its token: in RAY_AUTH_TOKEN or in ~/.ray/auth_token "
            "(`ray get-auth-token` prints it on the head node); a token there sets RAY_AUTH_MODE=token, "
            "which an explicit RAY_AUTH_MODE=disabled overrides"
        ) from None


def run_on_ray(
    spec: RunSpec,
    workers: int,
    tasks: list[tuple[str, int]],
    record: Callable[[dict[str, Any]], Any],
    address: str | None = None,
    batch_size: int | None = None,
    max_retries: int = MAX_RETRIES,
) -> None:
    """Runs ``tasks`` as Ray tasks and records every row once, as the batches finish.

    ``address`` None: a local Ray runtime with ``workers`` CPUs is started (and shut down at the
    end), unless this process is already connected to one (then it is used and left running);
    otherwise the cluster at ``address`` is joined. At most two batches per worker are in flight,
    handed out in task order, so an interrupted run has done about a prefix of the tasks. On Ctrl-C
    (or an error) no new batch is started, the ones already finished are recorded, the others are
    cancelled, and the exception is re-raised.
    """
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the installation
        raise DeltalaneError("--executor ray needs Ray: pip install 'deltalane[ray]'") from e

    started_here = False
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        else:
            join(ray, address)
        started_here = True
    try:
        remote = ray.remote(num_cpus=1, max_retries=max_retries, retry_exceptions=False)(run_batch)
        # absolute paths: a Ray worker's working folder need not be the driver's (on a cluster it is not)
        spec = dataclasses.replace(
            spec,
            scenario_path=os.path.abspath(spec.scenario_path),
            run_dir=os.path.abspath(spec.run_dir) if spec.run_dir else None,
        )
        spec_ref = ray.put(spec)
        pending = iter(batches(tasks, workers, batch_size))
        window = 2 * workers
        running: list = []
        seen: set[tuple[str, int]] = set()

        def keep(rows: list[dict[str, Any]]) -> None:
            for row in rows:
                key = (row["planner"], row["k"])
                if key not in seen:  # a retried batch may repeat rows already recorded
                    seen.add(key)
                    record(row)

        def submit(n: int) -> None:
            for _ in range(n):
                batch = next(pending, None)
                if batch is None:
                    return
                running.append(remote.remote(spec_ref, batch))

        try:
            submit(window)
            while running:
                done, running = ray.wait(running, num_returns=1)
                # the others finished by now too, in submission order (deterministic appends)
                more, running = ray.wait(running, num_returns=len(running), timeout=0)
                done += more
                for ref in done:
                    keep(ray.get(ref))
                submit(len(done))
        except BaseException:
            if running:
                ready, rest = ray.wait(running, num_returns=len(running), timeout=0)
                for ref in rest:
                    ray.cancel(ref)
                for ref in ready:
                    try:
                        keep(ray.get(ref))
                    except Exception:
                        continue
            raise
    finally:
        if started_here:
            ray.shutdown()
