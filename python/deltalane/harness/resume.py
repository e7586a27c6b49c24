"""``deltalane run --resume RUN_DIR``: complete an interrupted campaign in its own folder.

The settings are read from the folder's ``run.json``, the finished (planner, k)
pairs from ``episodes.jsonl`` (a last line cut short is dropped); the other
episodes run through the same recorder as a fresh run, appending to
``episodes.jsonl``, which is rewritten in (planner, k) order at the end with
``summary.json``. The scenario must be unchanged (its hash) and the plans made
again must equal those of ``run.json``, so the resumed rows are those the
uninterrupted run would have written (apart from the wall-clock fields).
``workers``, ``executor`` and ``address`` may be changed for the rest of the run.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from deltalane._core import DeltalaneError
from deltalane.harness.campaign import (
    Campaign,
    CampaignResult,
    _check,
    _plan_all,
    _Progress,
    _Recorder,
    execute,
    run_spec,
    summary_maker,
)
from deltalane.harness.output import read_jsonl, write_json_atomic, write_jsonl_atomic
from deltalane.planning import as_scenario

__all__ = ["resume_campaign"]


def resume_campaign(
    run_dir: str | os.PathLike[str],
    echo: Callable[[str], Any] = print,
    progress: bool = True,
    workers: int | None = None,
    executor: str | None = None,
    address: str | None = None,
) -> CampaignResult:
    """Runs the episodes of ``run_dir`` not in its ``episodes.jsonl`` yet; the result of the whole run.

    ``workers``/``executor``/``address`` None: those of ``run.json``.
    """
    run_dir = Path(run_dir)
    try:
        doc = json.loads((run_dir / "run.json").read_text(encoding="utf-8"))
    except FileNotFoundError as e:
        raise DeltalaneError(f"--resume={str(run_dir)!r}: no run.json there (not a run folder)") from e
    c = Campaign(
        scenario=doc["scenario_path"],
        episodes=doc["episodes"],
        delta=doc["delta"],
        planners=doc["planners"],
        vehicles=doc["vehicles"],
        tracking=doc["tracking"],
        seed=doc["seed"],
        workers=workers if workers is not None else doc["workers"],
        out=run_dir,
        logs=doc["logs"],
        confidence=doc["confidence"],
        progress=progress,
        executor=executor or doc.get("executor", "local"),
        address=address,
    )
    if c.address is None and c.executor == "ray":
        c.address = doc.get("address")  # the run's cluster, unless told otherwise
    names = _check(c)
    scenario = as_scenario(c.scenario)
    if scenario.hash != doc["scenario_hash"]:
        raise DeltalaneError(
            f"--resume: scenario {doc['scenario_path']!r} changed since the run started "
            f"(hash {scenario.hash}, expected {doc['scenario_hash']})"
        )
    delta = float(c.delta)
    plans = _plan_all(scenario, names, delta)
    for name, p in plans.items():
        want = doc["plans"].get(name, {})
        if (p.status, [list(map(float, w)) for w in p.waypoints]) != (
            want.get("status"),
            [list(map(float, w)) for w in want.get("waypoints", [])],
        ):
            raise DeltalaneError(f"--resume: planner {name!r} now gives another plan than run.json's")

    episodes = run_dir / "episodes.jsonl"
    done: dict[tuple[str, int], dict[str, Any]] = {}
    for row in read_jsonl(episodes) if episodes.exists() else []:
        done.setdefault((row["planner"], row["k"]), row)
    prior = list(done.values())
    write_jsonl_atomic(episodes, prior)  # drops a line cut short, so the appends start on a new line
    all_tasks = [(p, k) for k in range(c.episodes) for p in names]
    tasks = [t for t in all_tasks if t not in done]
    echo(f"resuming {run_dir}: {len(prior)} of {len(all_tasks)} episodes done, {len(tasks)} to run")
    workers = max(1, min(c.workers or 1, len(tasks) or 1))
    doc.setdefault("resumed", []).append(
        {"at": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "workers": workers, "executor": c.executor}
    )
    write_json_atomic(run_dir / "run.json", doc)
    spec = run_spec(c, scenario, delta, plans, run_dir)
    # wall_time_s counts this session only.
    summary_of = summary_maker(c, scenario, names, delta, workers, len(all_tasks), resumed=True)
    bar = _Progress(len(all_tasks), names, scenario.name, c.confidence, c.progress)
    record = _Recorder(run_dir, summary_of, bar)
    for row in prior:
        record.rows.append(row)
        bar.update(row)
    return execute(c, spec, plans, workers, tasks, record, names, run_dir)
