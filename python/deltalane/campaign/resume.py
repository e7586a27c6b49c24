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
from deltalane.campaign.output import numbered_rows, type_problem, write_json_atomic, write_jsonl_atomic
from deltalane.campaign.recorder import Progress, Recorder
from deltalane.campaign.run import (
    CampaignResult,
    execute,
    plan_all,
    replan_every,
    run_spec,
    summary_maker,
    worker_count,
)
from deltalane.campaign.spec import Campaign, check_campaign
from deltalane.campaign.summary import row_problem
from deltalane.commands._args import in_range
from deltalane.planning import as_scenario
from deltalane.sim.play import check_run_out

__all__ = ["RUN_KEYS", "finished_rows", "read_run_doc", "resume_campaign"]


RUN_KEYS: dict[str, tuple[type, ...]] = {
    "scenario_path": (str,),
    "scenario_hash": (str,),
    "episodes": (int,),
    "delta": (int, float),
    "planners": (list,),
    "vehicles": (str,),
    "tracking": (str,),
    "seed": (int,),
    "workers": (int, type(None)),
    "logs": (str,),
    "confidence": (int, float),
    "plans": (dict,),
}
"""The keys of ``run.json`` a resume reads (as :func:`~deltalane.campaign.run.run_campaign`
writes them), and their JSON types."""


def read_run_doc(run_dir: Path) -> dict[str, Any]:
    """``run_dir/run.json``, checked for the keys a resume needs."""
    path = run_dir / "run.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DeltalaneError(f"--resume={str(run_dir)!r}: no run.json there (not a run folder)") from None
    except (OSError, UnicodeDecodeError) as e:
        raise DeltalaneError(f"{path}: cannot be read ({e}); expected the run's settings") from None
    except json.JSONDecodeError as e:
        raise DeltalaneError(
            f"{path}: not JSON ({e.msg} at line {e.lineno}, column {e.colno}); expected the run's settings"
        ) from None
    if not isinstance(doc, dict):
        raise DeltalaneError(f"{path}: a JSON {type(doc).__name__}; expected an object (the run's settings)")
    for key, types in RUN_KEYS.items():
        if key not in doc:
            raise DeltalaneError(f"{path}: no {key!r}; expected the settings `deltalane run` writes")
        problem = type_problem(key, doc[key], types)
        if problem is not None:
            raise DeltalaneError(f"{path}: {problem}")
    if not all(isinstance(p, str) for p in doc["planners"]):
        raise DeltalaneError(f"{path}: planners={doc['planners']!r}: expected a list of planner names")
    if not all(isinstance(p, dict) for p in doc["plans"].values()):
        raise DeltalaneError(f"{path}: plans: expected an object of plans by planner")
    if not isinstance(doc.get("resumed", []), list):
        raise DeltalaneError(f"{path}: resumed={doc['resumed']!r}: expected a list of earlier resumes")
    return doc


def finished_rows(path: Path, c: Campaign, names: list[str]) -> list[dict[str, Any]]:
    """The rows of ``episodes.jsonl`` (none if it is missing), each checked to be an episode of this run.

    Rows from elsewhere are refused rather than skipped: a planner the run does not have, a sample
    ``k`` outside ``0 … episodes − 1``, another seed or Δ, an episode given twice, or a row the
    summary cannot read each name the line. Skipping them would report a run as complete, or not,
    from rows that are not its own.
    """
    if not path.exists():
        return []
    first: dict[tuple[str, int], int] = {}
    rows = []
    for line, row in numbered_rows(path):
        where = f"{path}: line {line}"
        planner, k = row.get("planner"), row.get("k")
        if not isinstance(planner, str) or planner not in names:
            raise DeltalaneError(
                f"{where}: planner={planner!r}: expected one of this run's ({', '.join(names)})"
            )
        if not in_range(k, 0, c.episodes - 1):
            raise DeltalaneError(f"{where}: k={k!r}: expected an episode of this run, 0 to {c.episodes - 1}")
        for key, want in (("seed", c.seed), ("delta", c.delta)):
            if row.get(key) != want:
                raise DeltalaneError(f"{where}: {key}={row.get(key)!r}: expected this run's {key}, {want!r}")
        if (planner, k) in first:
            raise DeltalaneError(
                f"{where}: episode k={k} of {planner} again (line {first[planner, k]} has it already)"
            )
        problem = row_problem(row)
        if problem is not None:
            raise DeltalaneError(f"{where}: {problem}; expected an episode row of `deltalane run`")
        first[planner, k] = line
        rows.append(row)
    return rows


def resume_campaign(
    run_dir: str | os.PathLike[str],
    echo: Callable[[str], Any] = print,
    progress: bool = True,
    workers: int | None = None,
    executor: str | None = None,
    address: str | None = None,
) -> CampaignResult:
    """Runs the episodes of ``run_dir`` not in its ``episodes.jsonl`` yet; the result of the whole run.

    ``workers``/``executor``/``address`` None: those of ``run.json``. A damaged ``run.json`` or
    ``episodes.jsonl`` (apart from a last line cut short) is a :class:`~deltalane.DeltalaneError`
    naming the file and line, before anything is changed.
    """
    run_dir = Path(run_dir)
    doc = read_run_doc(run_dir)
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
        replan_every=doc.get("replan_every"),
    )
    if c.address is None and c.executor == "ray":
        c.address = doc.get("address")  # the run's cluster, unless told otherwise
    try:
        names = check_campaign(c)
    except DeltalaneError as e:
        raise DeltalaneError(f"{run_dir / 'run.json'}: {e}") from None
    episodes = run_dir / "episodes.jsonl"
    prior = finished_rows(episodes, c, names)
    scenario = as_scenario(c.scenario)
    if scenario.hash != doc["scenario_hash"]:
        raise DeltalaneError(
            f"--resume: scenario {doc['scenario_path']!r} changed since the run started "
            f"(hash {scenario.hash}, expected {doc['scenario_hash']})"
        )
    delta = float(c.delta)
    plans = plan_all(scenario, names, delta, replan_every(c, scenario) is not None)
    for name, p in plans.items():
        want = doc["plans"].get(name, {})
        mine = {"status": p.status, "waypoints": [[float(a), float(b)] for a, b in p.waypoints]}
        if {"status": want.get("status"), "waypoints": want.get("waypoints")} != mine:
            raise DeltalaneError(f"--resume: planner {name!r} now gives another plan than run.json's")

    write_jsonl_atomic(episodes, prior)  # drops a line cut short, so the appends start on a new line
    done = {(row["planner"], row["k"]) for row in prior}
    all_tasks = [(p, k) for k in range(c.episodes) for p in names]
    tasks = [t for t in all_tasks if t not in done]
    echo(f"resuming {run_dir}: {len(prior)} of {len(all_tasks)} episodes done, {len(tasks)} to run")
    workers = worker_count(c, len(tasks) or 1)
    doc.setdefault("resumed", []).append(
        {"at": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "workers": workers.asked, "executor": c.executor}
    )
    write_json_atomic(run_dir / "run.json", doc)
    run_out = check_run_out(f"{run_dir / 'run.json'}: run_out", doc.get("run_out", 0.0))
    spec = run_spec(c, scenario, delta, plans, run_dir, run_out)
    # wall_time_s counts this session only.
    summary_of = summary_maker(
        c, scenario, names, delta, workers, len(all_tasks), run_out, plans, resumed=True
    )
    bar = Progress(len(all_tasks), names, scenario.name, c.confidence, c.progress)
    record = Recorder(run_dir, summary_of, bar)
    for row in prior:
        record.rows.append(row)
        bar.update(row)
    return execute(c, spec, workers, tasks, record, names, run_dir)
