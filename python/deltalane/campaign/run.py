"""A Monte Carlo campaign: plan once per planner, then play N sampled episodes each, in K processes.

Planning happens once per planner at t0, from the scenario's distributions
only (``deltalane.plan`` never sees the sampled truth); episode k plays
sample k of the seed (``run_episode(…, seed, k)``) for every planner, so
the planners are compared on identical traffic. See
:mod:`deltalane.campaign.output` for the files written and
:mod:`deltalane.campaign.summary` for the statistics.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from deltalane._core import DeltalaneError, EpisodeLog, Plan, __version__
from deltalane.campaign.cost_model import WorkerCount, probe
from deltalane.campaign.episode_log import run_started
from deltalane.campaign.local import run_in_pool, run_in_process
from deltalane.campaign.output import new_run_dir, write_json_atomic
from deltalane.campaign.recorder import Progress, Recorder
from deltalane.campaign.spec import Campaign, check_campaign, log_mode
from deltalane.campaign.summary import summarise
from deltalane.campaign.workers import EpisodeRunner, RunSpec
from deltalane.planning import as_scenario
from deltalane.plugins import plan_all as plugin_plans
from deltalane.sim.mobil import MOBIL, MOBIL_STATUS
from deltalane.sim.play import RUN_OUT_S, check_run_out

__all__ = ["CampaignResult", "execute", "plan_all", "run_campaign", "run_doc", "run_spec", "summary_maker"]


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
    plans travel with the :class:`~deltalane.campaign.workers.RunSpec`; empty without worker processes."""

    @property
    def done(self) -> int:
        """Episodes finished, all planners together."""
        return len(self.rows)


def plan_all(scenario: Any, names: list[str], delta: float, replanning: bool = False) -> dict[str, Plan]:
    """The plans of the open-loop planners among ``names`` at ``delta``, by planner, each with its
    certificate status (``mobil`` and policies decide while driving): :func:`deltalane.plugins.plan_all`.

    A replanning run keeps the scenario's Δ_j throughout (its replans re-observe the traffic, and
    Δ_j chosen for the prior at t0 would not suit them), so its plans do not choose their own."""
    return plugin_plans(scenario, names, delta, reallocate=not replanning)


def run_doc(
    c: Campaign,
    scenario: Any,
    names: list[str],
    delta: float,
    plans: dict[str, Plan],
    workers: int | None,
    started: str,
    run_out: float = RUN_OUT_S,
) -> dict:
    """The ``run.json`` document: the run's settings and its plans (without certificates);
    ``workers`` None: chosen by the cost model (:mod:`deltalane.campaign.cost_model`)."""
    return {
        "deltalane_version": __version__,
        "started": started,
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
        "run_out": run_out,
        "replan_every": replan_every(c, scenario),
        "plans": {p: json.loads(plan.to_json(certificate=False)) for p, plan in plans.items()},
    }


def run_campaign(
    c: Campaign, echo: Callable[[str], Any] = print, run_out: float = RUN_OUT_S
) -> CampaignResult:
    """Plans, runs every episode, writes the run folder; returns the result (also when interrupted).

    ``run_out`` [s]: how long each episode goes on after tf (:mod:`deltalane.sim.play`).

    ``echo`` receives the progress messages (the plans, the run folder). Ctrl-C
    stops handing out episodes: the finished ones are in ``episodes.jsonl`` and
    ``summary.json``, and ``result.interrupted`` is True. Other errors propagate
    after the same files are written.
    """
    names = check_campaign(c)
    run_out = check_run_out("--run-out", run_out)
    scenario = as_scenario(c.scenario)
    if scenario.road() is None:
        raise DeltalaneError(
            f"scenario {scenario.name!r}: `deltalane run` needs a [road] (the highway-env loop)"
        )
    tasks = [(p, k) for k in range(c.episodes) for p in names]  # by k: an interrupted run stays balanced
    workers = worker_count(c, len(tasks))
    if ((workers.asked or 1) > 1 or c.executor == "ray") and not scenario.path:
        raise DeltalaneError(
            "--workers > 1 and --executor ray need a scenario loaded from a file (workers load it by path)"
        )
    delta = float(c.delta if c.delta is not None else scenario.delta)
    plans = plan_all(scenario, names, delta, replan_every(c, scenario) is not None)
    for name, p in plans.items():
        ms = p.solve_time_s * 1e3
        echo(f"plan {name:7} {p.status:13} length {p.length:8.2f} m  {ms:7.1f} ms  {p.message}")
    if MOBIL in names:
        echo(f"plan {MOBIL:7} {MOBIL_STATUS:13} highway-env's IDM/MOBIL ego, deciding while driving")

    started = run_started()  # before the run folder is made: SOURCE_DATE_EPOCH may be refused
    run_dir = new_run_dir(c.out, scenario.name)
    echo(f"run folder {run_dir}")
    write_json_atomic(
        run_dir / "run.json", run_doc(c, scenario, names, delta, plans, workers.asked, started, run_out)
    )
    spec = run_spec(c, scenario, delta, plans, run_dir, run_out)
    summary_of = summary_maker(c, scenario, names, delta, workers, len(tasks), run_out, plans)
    record = Recorder(
        run_dir, summary_of, Progress(len(tasks), names, scenario.name, c.confidence, c.progress)
    )
    return execute(c, spec, workers, tasks, record, names, run_dir)


def run_spec(
    c: Campaign,
    scenario: Any,
    delta: float,
    plans: dict[str, Plan],
    run_dir: Path,
    run_out: float = RUN_OUT_S,
) -> RunSpec:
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
        run_out=run_out,
        replan_every=replan_every(c, scenario),
    )


def replan_every(c: Campaign, scenario: Any) -> float | None:
    """The run's replanning period [s]: ``--replan-every``, else the scenario's, else None."""
    return c.replan_every if c.replan_every is not None else scenario.replan_every


def vehicle_deltas(scenario: Any, delta: float) -> dict[str, float]:
    """Each vehicle obstacle's Δ_j at the run's Δ (the scenario's allocation and own Δ_j)."""
    return dict(EpisodeLog(scenario, delta, (0.0, 1.0)).vehicle_deltas)


def planner_deltas(plans: dict[str, Plan], rule: dict[str, float]) -> dict[str, dict[str, float]]:
    """The vehicles' Δ_j of each plan that chose its own (``allocation = "total"``, iterative risk
    allocation; its replans keep them), by planner; the others follow ``rule``."""
    out = {}
    for name, p in plans.items():
        chosen = {o.name: float(o.delta) for o in p.obstacles if o.name in rule}
        if p.allocation == "total" and chosen and chosen != rule:
            out[name] = chosen
    return out


def summary_maker(
    c: Campaign,
    scenario: Any,
    names: list[str],
    delta: float,
    workers: WorkerCount,
    total: int,
    run_out: float = RUN_OUT_S,
    plans: dict[str, Plan] | None = None,
    **extra: Any,
) -> Callable[[list[dict[str, Any]], bool], dict[str, Any]]:
    """The ``summary.json`` document of the rows so far (``extra`` keys are added as they are);
    ``wall_time_s`` counts from this call."""
    started = time.perf_counter()
    deltas = vehicle_deltas(scenario, delta)
    chosen = planner_deltas(plans or {}, deltas)

    def summary_of(rows: list[dict[str, Any]], interrupted: bool) -> dict[str, Any]:
        per_planner = summarise(rows, names, delta, c.confidence, deltas, scenario.t0, chosen)
        return {
            "scenario": scenario.name,
            "scenario_path": str(scenario.path),
            "scenario_hash": scenario.hash,
            "delta": delta,
            "vehicle_deltas": deltas,
            "confidence": c.confidence,
            "seed": c.seed,
            "vehicles": c.vehicles,
            "tracking": c.tracking,
            **workers.summary(),
            "run_out": run_out,
            "replan_every": replan_every(c, scenario),
            "episodes_per_planner": c.episodes,
            "episodes_total": total,
            "episodes_done": len(rows),
            "complete": len(rows) == total,
            "interrupted": interrupted,
            "wall_time_s": time.perf_counter() - started,
            **extra,
            "verdicts": {p: s["verdict"] for p, s in per_planner.items()},
            "planners": per_planner,
        }

    return summary_of


def worker_count(c: Campaign, tasks: int) -> WorkerCount:
    """The run's workers: ``--workers`` (at most one per task); for Ray without it, the CPU
    count; for the local executor without it, chosen by the cost model once the first episodes
    have been timed (:func:`execute`)."""
    if c.workers is not None:
        return WorkerCount(max(1, min(c.workers, tasks)))
    if c.executor == "ray":
        return WorkerCount(max(1, min(os.cpu_count() or 1, tasks)))
    return WorkerCount(None)


def execute(
    c: Campaign,
    spec: RunSpec,
    workers: WorkerCount,
    tasks: list[tuple[str, int]],
    record: Recorder,
    names: list[str],
    run_dir: Path,
) -> CampaignResult:
    """Runs ``tasks`` on the chosen executor, recording every row; Ctrl-C ends it cleanly.

    Without a worker count the local executor first plays episodes in this process, for the cost
    model to choose one (:func:`deltalane.campaign.cost_model.probe`); the rows are the same
    whatever it chooses."""
    interrupted = False
    worker_plans: dict[int, int] = {}
    try:
        if not tasks:
            pass
        elif c.executor == "ray":
            from deltalane.campaign.ray_executor import run_on_ray  # imports Ray: only when asked

            run_on_ray(spec, workers.chosen, tasks, record, address=c.address)
        else:
            runner = None
            if workers.chosen is None:
                runner = EpisodeRunner(spec)
                cpus = None if spec.scenario_path else 1  # workers load the scenario by path
                tasks = probe(tasks, lambda t: record(runner.run(*t)), len(names), workers, cpus)
            if workers.chosen == 1:
                run_in_process(spec, tasks, record, runner)
            else:
                run_in_pool(spec, workers.chosen, tasks, record, worker_plans)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        rows, summary = record.finish({p: i for i, p in enumerate(names)}, interrupted)
    plans = {p.planner: p for p in spec.plans}
    return CampaignResult(run_dir, summary, rows, interrupted, plans, worker_plans)
